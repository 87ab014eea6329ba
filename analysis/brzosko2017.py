#!/usr/bin/env python3
"""The paper's Fig. 4 measures for Brzosko et al. 2017 (experiments/brzosko2017.toml,
docs/brzosko2017.md), spikenav beside the original code's own runs in Octave.

    brzosko2017.py RESULTS_DIR [--original DIR] [-o FIG.png] [--table]

RESULTS_DIR is a `spikenav experiment experiments/brzosko2017.toml --out RESULTS_DIR` folder:
its run files RESULTS_DIR/runs/ach_on_*.h5 and ach_off_*.h5 (per trial /trials/time_to_goal_ms,
NaN when the goal was not reached, and /trials/old_goal_first_ms, NaN without a visit to the
previous goal). --original is a folder of the original's runs as scripts/brzosko-original-runs.sh
writes them (ach1/seed*.csv, ach0/seed*.csv: one row per trial; 0 = not reached / no visit).

Per trial and condition (+ACh, −ACh), each with a 95 % band of the mean over simulations
(normal approximation, mean ± 1.96·s/√n; the paper's bands):
  (a) the fraction of simulations that reach the goal in force;
  (b) the cumulative fraction that have found it at least once (goal 1 from trial 1, goal 2 from
      the move on);
  (c) the mean time to reward over the simulations that reached it (s);
  (d) after the move, the fraction of simulations that enter the previous goal.
--table prints the per-block means (blocks 1–5, 6–20, 21–25, 26–40; a simulation's block mean,
then the mean over simulations with its 95 % Student-t interval), the original's next to
spikenav's, and where spikenav's mean lies against the original's interval (inside, or above /
below it by how much; "–" with fewer than 3 original runs, "– (no spread)" where every original
run has the same block mean), with the count of cells inside, and the judged cells whose
original interval is too wide to tell the conditions apart: it holds spikenav's mean of the
other condition too (with the interval's width), where "inside" says little.
"""

from __future__ import annotations

import argparse
import csv
import math
from pathlib import Path

import warnings

import h5py
import numpy as np
from spikenav.io import t_quantile_975  # noqa: E402  (the package: scripts/ensure-venv.sh installs it)

warnings.filterwarnings("ignore", category=RuntimeWarning)  # means of empty trials are NaN, as meant

TRIALS = 40
MOVE = 21  # first trial of goal 2 (models/brzosko2017.toml)
BLOCKS = [(1, 5), (6, 20), (21, 25), (26, 40)]


def read_run_file(path) -> dict:
    """One brzosko2017 run file (`spikenav run models/brzosko2017.toml --out RUN.h5`) as plain
    arrays, for analysis/to_nwb.py and analysis/replay.py (the layout: docs/brzosko2017.md).

    Keys: path, model (dict), model_text, kind, seed, run_index, version, task (the `/task`
    attributes: half_side_au, start_x_au, start_y_au, wall_push_au, timeout_ms, post_reward_ms),
    trials ({name: array} of `/trials`), trial_units ({name: (units, description)}), motion
    (`/motion`: trial, time_ms, x_au, y_au; empty without positions), position_every_ms,
    centres (place cells × 2, a.u.), headings (action neurons, rad), weights (`/weights/final`,
    action × place), spikes ({population: {timestamps, node_ids, sorting}}, ms on the original's
    run clock), in the shape `spikenav.io`'s spike helpers take.
    """
    import tomllib

    def text(v):
        return v.decode() if isinstance(v, bytes) else str(v)

    path = Path(path)
    with h5py.File(path, "r") as f:
        model_text = text(f.attrs["model"])
        cfg = tomllib.loads(model_text)
        kind = cfg.get("model", {}).get("kind", "?")
        if kind != "brzosko2017":
            raise ValueError(f"{path}: a {kind} run file, not brzosko2017")
        run = {
            "path": path, "model": cfg, "model_text": model_text, "kind": kind,
            "seed": int(f.attrs["seed"]), "run_index": int(f.attrs["run_index"]),
            "version": text(f.attrs.get("spikenav_version", "?")),
            "task": {k: float(v) for k, v in f["task"].attrs.items()},
            "trials": {k: v[()] for k, v in f["trials"].items()},
            "trial_units": {k: (text(v.attrs.get("units", "")), text(v.attrs.get("description", "")))
                            for k, v in f["trials"].items()},
            "motion": {k: v[()] for k, v in f["motion"].items()} if "motion" in f else {},
            "position_every_ms": int(cfg["brzosko"]["recording"].get("position_every_ms", 0)),
            "centres": f["cells/place_cells/centre_au"][()],
            "headings": f["cells/action_cells/heading_rad"][()],
            "weights": f["weights/final"][()] if "weights/final" in f else None,
            "spikes": {},
        }
        for pop, g in (f["spikes"].items() if "spikes" in f else []):
            run["spikes"][pop] = {"timestamps": g["timestamps"][()], "node_ids": g["node_ids"][()],
                                  "sorting": text(g.attrs.get("sorting", ""))}
    return run


def goals(run: dict) -> list[dict]:
    """The goal schedule of the run's model: [{from_trial, x_au, y_au, radius_au}, …]."""
    return sorted(run["model"]["brzosko"]["task"]["goals"], key=lambda g: g["from_trial"])


def spikenav_runs(folder: Path, condition: str):
    """(time to goal in ms, NaN = not reached; first old-goal entry, NaN = none), sims × trials."""
    t, o = [], []
    for f in sorted((folder / "runs").glob(f"{condition}_*.h5")):
        with h5py.File(f, "r") as h:
            t.append(h["trials/time_to_goal_ms"][:])
            o.append(h["trials/old_goal_first_ms"][:])
    return np.array(t, dtype=float).reshape(-1, TRIALS), np.array(o, dtype=float).reshape(-1, TRIALS)


def original_runs(folder: Path, ach: int):
    t, o = [], []
    for f in sorted((folder / f"ach{ach}").glob("seed*.csv")):
        rows = list(csv.DictReader(open(f)))
        if len(rows) != TRIALS:
            continue
        t.append([float(r["time_to_goal_ms"]) if r["rewarded"] == "1" else math.nan for r in rows])
        o.append([float(r["old_goal_first_ms"]) if float(r["old_goal_first_ms"]) > 0 else math.nan for r in rows])
    return np.array(t, dtype=float).reshape(-1, TRIALS), np.array(o, dtype=float).reshape(-1, TRIALS)


def band(x: np.ndarray):
    """Mean and 95 % half-width over axis 0 (NaNs left out)."""
    n = np.sum(~np.isnan(x), axis=0)
    m = np.nanmean(x, axis=0) if x.size else np.full(x.shape[1:], np.nan)
    s = np.nanstd(x, axis=0, ddof=1) if x.shape[0] > 1 else np.full(x.shape[1:], np.nan)
    return m, 1.96 * s / np.sqrt(np.maximum(n, 1)), n


def measures(t: np.ndarray, o: np.ndarray):
    found = ~np.isnan(t)
    cum = np.zeros_like(found, dtype=float)
    cum[:, : MOVE - 1] = np.maximum.accumulate(found[:, : MOVE - 1], axis=1)
    cum[:, MOVE - 1 :] = np.maximum.accumulate(found[:, MOVE - 1 :], axis=1)
    old = (~np.isnan(o)).astype(float)
    old[:, : MOVE - 1] = np.nan
    return {
        "success": found.astype(float),
        "discovered": cum,
        "time_s": t / 1000.0,
        "old_goal": old,
    }


LABELS = {
    "success": "fraction reaching the goal",
    "discovered": "cumulative first discovery",
    "time_s": "time to reward (s), successful sims",
    "old_goal": "fraction visiting the old goal",
}


def block_stat(x: np.ndarray, a: int, b: int):
    """Per-simulation mean over trials a..b, then mean and 95 % half-width over simulations
    (Student's t interval)."""
    per_sim = np.nanmean(x[:, a - 1 : b], axis=1) if x.size else np.array([])
    per_sim = per_sim[~np.isnan(per_sim)]
    n = len(per_sim)
    if n == 0:
        return math.nan, math.nan, 0
    # Student's t: the original has about ten simulations per condition, where 1.96 is too narrow.
    half = t_quantile_975(n - 1) * per_sim.std(ddof=1) / math.sqrt(n) if n > 1 else math.nan
    return per_sim.mean(), half, n


def where(m: float, mo: float, ho: float, no: int) -> str:
    """Where spikenav's mean m lies against the original's 95 % interval mo ± ho (n = no)."""
    if no < 3 or math.isnan(ho) or math.isnan(m):
        return "–"
    if ho == 0:
        return "– (no spread)"  # every original run alike (e.g. all reached the goal): no interval to judge by
    if abs(m - mo) <= ho:
        return "inside"
    return f"{'above' if m > mo else 'below'} by {abs(m - mo) - ho:.2g}"


def print_table(data: dict, counts: dict) -> None:
    """Per measure and block, for +ACh and −ACh: spikenav's mean ± 95 %, the original's mean
    with its 95 % interval, and where spikenav's mean lies against that interval."""
    conds = [("ach_on", "+ACh"), ("ach_off", "−ACh")]
    head = ["measure", "block"]
    for cond, name in conds:
        head.append(f"{name} spikenav (n={counts[('spikenav', cond)]})")
        if ("original", cond) in data:
            head += [f"{name} original (n={counts[('original', cond)]}): mean [95 %]", f"{name}: spikenav"]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    inside = total = 0
    blunt = []  # judged cells whose original interval would hold the other condition's mean too
    for key in LABELS:
        for blk in BLOCKS:
            if key == "old_goal" and blk[1] < MOVE:
                continue
            cells = [LABELS[key], f"{blk[0]}–{blk[1]}"]
            for cond, _ in conds:
                m, h, _ = block_stat(data[("spikenav", cond)][key], *blk)
                cells.append(f"{m:.3g} ± {h:.2g}" if not math.isnan(m) else "–")
                if ("original", cond) in data:
                    mo, ho, no = block_stat(data[("original", cond)][key], *blk)
                    if math.isnan(mo):
                        cells.append("–")
                    elif math.isnan(ho):
                        cells.append(f"{mo:.3g}")
                    else:
                        cells.append(f"{mo:.3g} [{mo - ho:.3g}, {mo + ho:.3g}]")
                    w = where(m, mo, ho, no)
                    cells.append(w)
                    if not w.startswith("–"):
                        total += 1
                        inside += w == "inside"
                        other = [c for c, _ in conds if c != cond][0]
                        mx, _, _ = block_stat(data[("spikenav", other)][key], *blk)
                        if abs(mx - mo) <= ho:
                            blunt.append(f"{LABELS[key]} {blk[0]}–{blk[1]} {dict(conds)[cond]} (width {2 * ho:.2g})")
            print("| " + " | ".join(cells) + " |")
    if total:
        print(f"\nspikenav's mean inside the original's 95 % interval: {inside} of {total} (measure, block, "
              "condition) cells with ≥ 3 original runs")
        print(f"too wide to tell +ACh from −ACh (the original's interval holds spikenav's mean of the other "
              f"condition too): {len(blunt)} of {total}" + (": " + "; ".join(blunt) if blunt else ""))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("results", type=Path)
    ap.add_argument("--original", type=Path)
    ap.add_argument("-o", "--out", type=Path)
    ap.add_argument("--table", action="store_true")
    a = ap.parse_args()
    data = {}
    for cond, ach in [("ach_on", 1), ("ach_off", 0)]:
        data[("spikenav", cond)] = measures(*spikenav_runs(a.results, cond))
        if a.original:
            data[("original", cond)] = measures(*original_runs(a.original, ach))
    counts = {k: v["success"].shape[0] for k, v in data.items()}
    if a.table:
        print_table(data, counts)
    if a.out:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(2, 2, figsize=(11, 7.5), sharex=True)
        trials = np.arange(1, TRIALS + 1)
        colours = {"ach_on": "tab:red", "ach_off": "tab:blue"}
        for ax, key in zip(axes.flat, LABELS):
            for (src, cond), v in data.items():
                m, h, _ = band(v[key])
                name = f"{src} {'+' if cond == 'ach_on' else '−'}ACh (n={counts[(src, cond)]})"
                if src == "spikenav":
                    ax.plot(trials, m, color=colours[cond], label=name)
                    ax.fill_between(trials, m - h, m + h, color=colours[cond], alpha=0.2)
                else:
                    dx = -0.15 if cond == "ach_on" else 0.15  # the two conditions side by side
                    ax.errorbar(trials + dx, m, yerr=h, color=colours[cond], fmt="o", ms=3, alpha=0.6, lw=0.8,
                                label=name)
            ax.axvline(MOVE - 0.5, color="grey", lw=0.8, ls=":")
            ax.set_title(LABELS[key], fontsize=10)
            ax.set_xlabel("trial")
        axes[0, 0].legend(fontsize=7)
        title = "Brzosko et al. 2017, Fig. 4 measures: spikenav (lines, bands: 95 % of the mean)"
        if a.original:
            title += "; the original in Octave (points, 95 % bars)"
        fig.suptitle(title)
        fig.tight_layout()
        fig.savefig(a.out, dpi=120)
        print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
