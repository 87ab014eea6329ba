#!/usr/bin/env python3
"""Generalisation in action space (the `lateral` experiment, experiments/lateral.toml).

    lateral.py DIR/report/summary.h5 -o FIG.png [--reference ring] [--late 21:30] [--table] [--holdout DIR/holdout/summary.h5]

Reads an experiment summary (one row per run under /runs; a tuned experiment's report summary
gives each condition's chosen η under /groups/tuned_value) and compares every condition with the
reference condition (default `ring`) on the same replicates (paired seeds):

(a) latency / optimal latency per trial, mean over replicates, per condition (log axis);
(b) the paired difference condition − reference in trials to criterion (a run that never meets
    it counts as trials + 1), mean with its 95 % t interval, one bar per condition.

--table prints, per condition: trials to criterion (mean ± 95 % t interval, reached/n), the paired
difference from the reference with its interval, the late latency / optimal (--late trials,
1-based inclusive) and the η it ran at. With --holdout (the tuned report's DIR/holdout/summary.h5)
it prints the same table again from the held-back seeds, each condition at the η its report
chose: the replication on seeds that neither chose η nor produced the report.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import h5py
import numpy as np

from spikenav import io as sio  # noqa: E402  (the package: scripts/ensure-venv.sh installs it)

REQUIRED = ["model", "replicate", "latency", "optimal_latency", "trials_to_criterion"]


def t95(n: int) -> float:
    """Student's t quantile 0.975 with n − 1 degrees of freedom (scipy-free)."""
    table = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306, 9: 2.262,
             10: 2.228, 12: 2.179, 15: 2.131, 20: 2.086, 25: 2.060, 30: 2.042, 40: 2.021, 60: 2.000,
             120: 1.980}
    df = n - 1
    if df < 1:
        return math.nan
    keys = sorted(table)
    for k in keys:
        if df <= k:
            return table[k]
    return 1.960


def mean_ci(x: np.ndarray) -> tuple[float, float]:
    n = len(x)
    if n < 2:
        return (float(np.mean(x)) if n else math.nan, math.nan)
    return float(np.mean(x)), t95(n) * float(np.std(x, ddof=1)) / math.sqrt(n)


def load(path: Path) -> dict:
    with h5py.File(path, "r") as f:
        if "runs" not in f:
            hint = ""
            if (path.parent / "report" / "summary.h5").exists():
                hint = f" (a tuned experiment: use {path.parent / 'report' / 'summary.h5'})"
            raise sio.LayoutError(f"{path}: no /runs group (expected an experiment summary.h5){hint}")
        r = f["runs"]
        missing = [f"/runs/{n}" for n in REQUIRED if n not in r]
        if missing:
            raise sio.LayoutError(f"{path}: missing " + "; ".join(missing))
        d = {
            "model": np.array([sio.attr_str(m) for m in r["model"][()]]),
            "rep": np.asarray(r["replicate"][()], int),
            "lat": np.asarray(r["latency"][()], float),
            "opt": np.asarray(r["optimal_latency"][()], float),
            "crit": np.asarray(r["trials_to_criterion"][()], float),
            "eta": {},
        }
        # NaN = never reached: counted as trials + 1, as summaries and V4 count it.
        d["crit"] = np.where(np.isnan(d["crit"]), d["lat"].shape[1] + 1.0, d["crit"])
        g = f.get("groups")
        if g is not None and "tuned_value" in g:
            for m, v in zip(g["model"][()], g["tuned_value"][()]):
                d["eta"][sio.attr_str(m)] = float(v)
    return d


def held_back_at_chosen(report: Path, holdout: Path) -> dict:
    """The held-back stage's runs (DIR/holdout/summary.h5: every candidate on held-back seeds)
    reduced to each condition's chosen candidate of the report (`spikenav.io.held_back_at_chosen`),
    as `load`, with each condition's chosen η."""
    d = load(holdout)
    keep, value = sio.held_back_at_chosen(report, holdout)
    out = {k: v[keep] for k, v in d.items() if k != "eta"}
    out["eta"] = {m: float(v) for m, v in zip(out["model"], value[keep])}
    return out


def conditions(d: dict) -> list[str]:
    seen = []
    for m in d["model"]:
        if m not in seen:
            seen.append(m)
    return seen


def by_rep(d: dict, model: str, key: str) -> dict[int, np.ndarray]:
    sel = d["model"] == model
    return {int(r): v for r, v in zip(d["rep"][sel], d[key][sel])}


def paired(d: dict, model: str, ref: str) -> np.ndarray:
    a, b = by_rep(d, model, "crit"), by_rep(d, ref, "crit")
    common = sorted(set(a) & set(b))
    return np.array([a[r] - b[r] for r in common])


def late_ratio(d: dict, model: str, late: slice) -> float:
    sel = d["model"] == model
    return float(d["lat"][sel][:, late].sum() / d["opt"][sel][:, late].sum())


def table(d: dict, ref: str, late: slice, late_label: str) -> str:
    trials = d["lat"].shape[1]
    rows = [f"| condition | η | trials to criterion | reached | − {ref}, paired | latency / optimal {late_label} |",
            "|---|---|---|---|---|---|"]
    for m in conditions(d):
        c = d["crit"][d["model"] == m]
        mu, h = mean_ci(c)
        reached = int(np.sum(c <= trials))
        if m == ref:
            diff = "—"
        else:
            pm, ph = mean_ci(paired(d, m, ref))
            diff = f"{pm:+.2f} [{pm - ph:+.2f}, {pm + ph:+.2f}]"
        eta = f"{d['eta'][m]:.4g}" if m in d["eta"] else "model's"
        rows.append(f"| {m} | {eta} | {mu:.2f} ± {h:.2f} | {reached}/{len(c)} | {diff} | {late_ratio(d, m, late):.3f} |")
    return "\n".join(rows)


def figure(d: dict, ref: str, out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    models = conditions(d)
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2))
    for m in models:
        sel = d["model"] == m
        ratio = d["lat"][sel].mean(axis=0) / d["opt"][sel].mean(axis=0)
        a.plot(np.arange(1, len(ratio) + 1), ratio, marker="o", ms=3, label=m)
    a.set_yscale("log")
    a.set_xlabel("trial")
    a.set_ylabel("latency / optimal latency (mean over replicates)")
    a.set_title("(a) learning curves")
    a.axhline(2.0, color="grey", lw=0.8, ls=":")
    a.legend(fontsize=8)
    others = [m for m in models if m != ref]
    means, halves = zip(*[mean_ci(paired(d, m, ref)) for m in others]) if others else ((), ())
    b.barh(range(len(others)), means, xerr=halves, color="tab:blue", alpha=0.7, capsize=4)
    b.set_yticks(range(len(others)), others, fontsize=8)
    b.axvline(0.0, color="black", lw=0.8)
    b.set_xlabel(f"trials to criterion, condition − {ref} (paired, 95 % interval)")
    b.set_title("(b) paired differences")
    fig.tight_layout()
    fig.savefig(out, dpi=120)


def main(argv: list[str]) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("summary", type=Path)
    p.add_argument("-o", "--out", type=Path)
    p.add_argument("--reference", default="ring")
    p.add_argument("--late", default="21:30", help="late trials, 1-based inclusive (default 21:30)")
    p.add_argument("--table", action="store_true")
    p.add_argument("--holdout", type=Path, help="with --table: the tuned report's DIR/holdout/summary.h5; "
                   "the same table from the held-back seeds at each condition's chosen η (the replication)")
    a = p.parse_args(argv)
    try:
        d = load(a.summary)
        held = held_back_at_chosen(a.summary, a.holdout) if a.holdout else None
    except (sio.LayoutError, OSError) as e:
        print(f"lateral.py: {e}", file=sys.stderr)
        return 2
    if a.reference not in conditions(d):
        print(f"lateral.py: --reference {a.reference!r} is not a condition of {a.summary} "
              f"(has: {', '.join(conditions(d))})", file=sys.stderr)
        return 2
    lo, hi = (int(x) for x in a.late.split(":"))
    late = slice(lo - 1, hi)
    if a.table:
        print(table(d, a.reference, late, f"{lo}–{hi}"))
        if held is not None:
            print(f"\nreplication: the held-back seeds ({a.holdout}) at each condition's chosen η\n")
            print(table(held, a.reference, late, f"{lo}–{hi}"))
    if a.out:
        figure(d, a.reference, a.out)
    if not a.table and not a.out:
        print("lateral.py: nothing to do (give -o FIG.png and/or --table)", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
