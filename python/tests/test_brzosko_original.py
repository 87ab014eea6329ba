"""analysis/brzosko2017.py on the original's own runs (tests/data/brzosko2017/original/, Octave):
the CSVs are read in the units of spikenav's run files (ms; 0 = not reached / no visit), so a
spikenav folder holding the same simulations gives the same per-block means and lies inside
the original's interval in every cell; a shifted one does not."""

import csv
import math
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

ORIGINAL = Path(__file__).resolve().parents[2] / "tests/data/brzosko2017/original"


def original(ach):
    out = []
    for f in sorted((ORIGINAL / f"ach{ach}").glob("seed*.csv")):
        rows = list(csv.DictReader(open(f)))
        assert len(rows) == 40 and [int(r["trial"]) for r in rows] == list(range(1, 41)), f
        out.append(rows)
    return out


def as_spikenav(folder: Path, shift_ms: float = 0.0):
    """The original's runs written as spikenav experiment run files (the two datasets read)."""
    (folder / "runs").mkdir(parents=True)
    for cond, ach in (("ach_on", 1), ("ach_off", 0)):
        for i, rows in enumerate(original(ach)):
            t = [float(r["time_to_goal_ms"]) + shift_ms if r["rewarded"] == "1" else math.nan for r in rows]
            o = [float(r["old_goal_first_ms"]) if float(r["old_goal_first_ms"]) > 0 else math.nan for r in rows]
            with h5py.File(folder / "runs" / f"{cond}_{i:04d}.h5", "w") as h:
                h["trials/time_to_goal_ms"] = np.array(t)
                h["trials/old_goal_first_ms"] = np.array(o)


def table(root, folder):
    r = subprocess.run([sys.executable, str(root / "analysis/brzosko2017.py"), str(folder), "--original",
                        str(ORIGINAL), "--table"], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    return r.stdout


def test_the_committed_runs_are_complete_and_consistent():
    for ach in (0, 1):
        runs = original(ach)
        assert len(runs) >= 3, f"ach{ach}: {len(runs)} runs"
        for rows in runs:
            for r in rows:
                steps, tg = int(r["steps"]), int(r["time_to_goal_ms"])
                # A rewarded trial lasts t_rew + 302 steps (at most the 15 000 ms timeout).
                assert (r["rewarded"] == "1") == (tg > 0)
                assert steps == (min(tg + 302, 15000) if tg > 0 else 15000), r
                if int(r["trial"]) < 21:
                    assert int(r["old_goal_first_ms"]) == 0


def test_the_same_simulations_lie_inside_the_originals_interval(root, tmp_path):
    as_spikenav(tmp_path / "same")
    out = table(root, tmp_path / "same")
    lines = [ln for ln in out.splitlines() if ln.startswith("| ") and "measure" not in ln]
    assert len(lines) == 14, out
    for ln in lines:
        c = [x.strip() for x in ln.strip("|").split("|")]
        for spk, orig, verdict in ((c[2], c[3], c[4]), (c[5], c[6], c[7])):
            if orig == "–":
                continue
            assert spk.split(" ± ")[0] == orig.split(" [")[0], ln
            assert verdict in ("inside", "–", "– (no spread)"), ln
    assert "inside the original's 95 % interval" in out, out


def test_a_shifted_time_to_reward_lies_outside(root, tmp_path):
    as_spikenav(tmp_path / "late", shift_ms=5000.0)
    out = table(root, tmp_path / "late")
    times = [ln for ln in out.splitlines() if ln.startswith("| time to reward")]
    # Every judged time cell is above the original's interval; none inside.
    assert times and all("inside" not in ln and "below" not in ln for ln in times), out
    assert sum(ln.count("above by") for ln in times) >= 4, out


def test_where_places_a_mean_against_an_interval(root):
    sys.path.insert(0, str(root / "analysis"))
    import brzosko2017 as bz

    assert bz.where(1.5, 1.0, 0.5, 10) == "inside" and bz.where(0.75, 1.0, 0.5, 3) == "inside"
    assert bz.where(1.75, 1.0, 0.5, 10) == "above by 0.25"
    assert bz.where(0.25, 1.0, 0.5, 10) == "below by 0.25"
    assert bz.where(1.0, 1.0, 0.1, 2) == "–" and bz.where(1.0, 1.0, math.nan, 10) == "–"
    assert bz.where(0.9, 1.0, 0.0, 10) == "– (no spread)"
