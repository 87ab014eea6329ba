#!/usr/bin/env python3
"""V4's late latency per run: what carries the spiking / rate difference.

Reads the CSVs of `cargo run --release --example v4_runs -- SEEDS TRIALS [KEY=VALUE ...]` (one
line per run and model: late latency / optimal over trials 21-30, trials to criterion, the
largest |δ| and |w| the run reached) and prints, per file, a markdown row:

- the per-seed ratio spiking / rate (V4's judged figure), its mean with a 95 % bootstrap
  interval, and beside it the same statistic for the rate model against itself on shuffled
  seeds (its value for two identical models: a mean of ratios is biased above 1 by Jensen's
  inequality, E[X/Y] > E[X]/E[Y], the more the heavier the tail);
- the geometric mean of the per-seed ratios with its interval (exactly 1 for a model against
  itself on any shuffle of its seeds: no such bias);
- the ratio of the two models' mean late latencies;
- the runs whose weights left the rate model's range (largest |w| above `--w-max`, rate-model
  units; the rate model's largest over 400 runs at η 0.03 is 0.18), per model.

`analysis/v4_runs.py LABEL=runs.csv ... [--w-max 0.5] [--boot 4000]`
"""

import argparse
import csv

import numpy as np


def load(path):
    runs = {"rate": {}, "spiking": {}}
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            runs[row["model"]][int(row["run"])] = row
    keys = sorted(set(runs["rate"]) & set(runs["spiking"]))
    if not keys:
        raise SystemExit(f"{path}: no run with both models")

    def col(model, name):
        return np.array([float(runs[model][k][name]) for k in keys])

    return {
        "late_s": col("spiking", "late_ratio"),
        "late_r": col("rate", "late_ratio"),
        "w_s": col("spiking", "max_abs_w"),
        "w_r": col("rate", "max_abs_w"),
    }


def interval(stat, n, boot, rng):
    vals = np.array([stat(rng.integers(0, n, n)) for _ in range(boot)])
    return np.percentile(vals, [2.5, 97.5])


def row(label, d, w_max, boot, rng):
    s, r = d["late_s"], d["late_r"]
    n = len(s)
    q = s / r
    mean_q = q.mean()
    lo, hi = interval(lambda i: q[i].mean(), n, boot, rng)
    null = np.mean([np.mean(r[rng.permutation(n)] / r) for _ in range(200)])
    geo = np.exp(np.log(q).mean())
    glo, ghi = np.exp(interval(lambda i: np.log(q[i]).mean(), n, boot, rng))
    pooled = s.mean() / r.mean()
    unstable_s, unstable_r = int((d["w_s"] > w_max).sum()), int((d["w_r"] > w_max).sum())
    return (
        f"| {label} | {n} | {r.mean():.3f} / {s.mean():.3f} | {mean_q:.3f} [{lo:.3f}, {hi:.3f}] | {null:.3f} "
        f"| {geo:.3f} [{glo:.3f}, {ghi:.3f}] | {pooled:.3f} | {unstable_r} / {unstable_s} | "
        f"{d['w_r'].max():.2f} / {d['w_s'].max():.3g} |"
    )


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("files", nargs="+", help="LABEL=runs.csv (from examples/v4_runs.rs)")
    ap.add_argument("--w-max", type=float, default=0.5, help="|w| beyond which a run counts as unstable")
    ap.add_argument("--boot", type=int, default=4000, help="bootstrap resamples of the seeds")
    ap.add_argument("--seed", type=int, default=1, help="seed of the bootstrap")
    a = ap.parse_args()
    rng = np.random.default_rng(a.seed)
    print(
        "| condition | paired seeds | late latency / optimal, rate / spiking | per-seed ratio, mean [95 %] "
        "| the same, rate against itself | per-seed ratio, geometric mean [95 %] | ratio of means "
        f"| runs with \\|w\\| > {a.w_max:g}, rate / spiking | largest \\|w\\|, rate / spiking |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for spec in a.files:
        label, _, path = spec.rpartition("=")
        print(row(label or path, load(path), a.w_max, a.boot, rng))


if __name__ == "__main__":
    main()
