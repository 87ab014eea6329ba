#!/usr/bin/env python3
"""Learning speed vs the trace time constant τ_c, both models (the `tau_sweep` experiment).

    tau_sweep.py DIR/summary.h5 -o tau.png [--param learning.tau_c_ms]

Expected summary layout (one row per run; `runs` = number of run files of the experiment):

/runs/model_kind            (runs,)          string, the run's `[model] kind` ("rate", "spiking")
/runs/param/<key>           (runs,)          float, the swept parameter's value per run, named
                                             by its model-file key, e.g.
                                             /runs/param/learning.tau_c_ms (a dataset whose name
                                             contains the dot); one dataset per swept key
/runs/seed                  (runs,)          integer
/runs/run_index             (runs,)          integer
/runs/latency               (runs, trials)   escape latency per trial (censored = step limit)
/runs/optimal_latency       (runs, trials)   straight-line latency of each trial's start
/runs/trials_to_criterion   (runs,)          float, first trial at which the run meets the
                                             learning criterion, NaN if it never does;
                                             optional string attribute `criterion` describing it

Runs with a different number of trials may be NaN-padded in `latency`/`optimal_latency`.

Draws, per model kind and τ_c, the mean over runs with a 95 % t confidence band:
(a) trials to criterion (a run that never meets it counts as trials + 1, so the mean is a lower
bound there), (b) mean escape latency over all trials, and (c) the percentage of runs that meet
the criterion at all (95 % Wilson interval). The τ_c axis is logarithmic; τ_c = 0 (no trace) is drawn at a separate
position left of the axis break. Another swept key (`--param learning.gamma`) is drawn on the
scale that suits its values (`--scale auto`): logarithmic only when its positive values span
at least a factor 10, otherwise linear with a tick at every value (γ ∈ {0.8, 0.9, 0.95} is not
a log axis whose only tick is "1").
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import h5py
import numpy as np

from spikenav import io as sio  # noqa: E402  (the package: scripts/ensure-venv.sh installs it)

REQUIRED = ["model_kind", "seed", "run_index", "latency", "optimal_latency", "trials_to_criterion"]


def load(path: Path, key: str) -> dict:
    with sio.open_h5(path) as f:
        if "runs" not in f:
            raise sio.LayoutError(f"{path}: no /runs group (expected an experiment summary.h5)")
        r = f["runs"]
        missing = [f"/runs/{n}" for n in REQUIRED if n not in r]
        if "param" not in r or key not in r["param"]:
            have = ", ".join(r["param"].keys()) if "param" in r else "no /runs/param group"
            missing.append(f"/runs/param/{key} (has: {have})")
        if missing:
            raise sio.LayoutError(f"{path}: missing " + "; ".join(missing))
        kinds = [sio.attr_str(k) for k in r["model_kind"][()]]
        d = {
            "kind": np.array(kinds),
            "param": np.asarray(r["param"][key][()], float),
            "latency": np.asarray(r["latency"][()], float),
            "optimal": np.asarray(r["optimal_latency"][()], float),
            "ttc": np.asarray(r["trials_to_criterion"][()], float),
            "criterion": sio.attr_str(r["trials_to_criterion"].attrs["criterion"])
            if "criterion" in r["trials_to_criterion"].attrs else None,
            # A tuned experiment's report: each point ran at its own η, chosen on selection seeds.
            "tuned": (sio.attr_str(f["tune"].attrs["key"]), int(f["tune"].attrs["selection_seeds"]))
            if "tune" in f and "key" in f["tune"].attrs else None,
        }
    n = len(kinds)
    for name in ("param", "ttc"):
        if d[name].shape != (n,):
            raise sio.LayoutError(f"{path}: {name} has shape {d[name].shape}, expected ({n},) like /runs/model_kind")
    for name in ("latency", "optimal"):
        if d[name].ndim != 2 or d[name].shape[0] != n:
            raise sio.LayoutError(f"{path}: /runs/{'latency' if name == 'latency' else 'optimal_latency'} "
                                  f"has shape {d[name].shape}, expected ({n}, trials)")
    return d


def wilson(k: int, n: int, z: float = 1.959964) -> tuple[float, float, float]:
    """Percentage k/n with its 95 % Wilson score interval."""
    if n == 0:
        return (math.nan,) * 3
    p = k / n
    c = (p + z * z / (2 * n)) / (1 + z * z / n)
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return 100 * p, 100 * max(0.0, c - h), 100 * min(1.0, c + h)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("summary", type=Path, help="DIR/summary.h5 (or DIR)")
    ap.add_argument("-o", "--out", required=True)
    ap.add_argument("--param", default="learning.tau_c_ms", help="swept key under /runs/param")
    ap.add_argument("--scale", choices=["auto", "log", "linear"], default="auto",
                    help="x axis: log (τ_c, 0 drawn left of a break), linear, or auto (log when the positive "
                         "values span ≥ 10×, else linear)")
    ap.add_argument("--latency-trials", type=int, default=20,
                    help="panel b: mean latency over trials 1..N (default 20, as the paper's learning-speed measure)")
    a = ap.parse_args(argv)
    try:
        path = sio.find_summary(a.summary)
        d = load(path, a.param)
    except (sio.LayoutError, OSError) as e:
        sio.die(str(e))

    sio.paper_style()
    import matplotlib.pyplot as plt

    values = np.unique(d["param"][np.isfinite(d["param"])])
    pos = values[values > 0]
    has_zero = bool(np.any(values == 0))
    log_x = a.scale == "log" or (
        a.scale == "auto" and pos.size >= 2 and bool(np.all(values >= 0)) and pos.max() >= 10 * pos.min())
    if log_x and pos.size == 0:
        sio.die(f"{path}: /runs/param/{a.param} has no positive values to put on a log axis (try --scale linear)")
    x_zero = pos.min() / 10 ** 0.8 if log_x else 0.0
    span = float(values.max() - values.min()) if values.size > 1 else 1.0
    n_trials = d["latency"].shape[1]
    k = min(a.latency_trials, n_trials)
    mean_lat = np.nanmean(d["latency"][:, :k], axis=1)
    never = ~np.isfinite(d["ttc"])
    ttc = np.where(never, n_trials + 1, d["ttc"])

    is_tau = "tau_c" in a.param
    xlabel = "trace time constant $\\tau_c$ (ms)" if a.param == "learning.tau_c_ms" else a.param
    fig, axs = plt.subplots(1, 3, figsize=(11.5, 3.4), layout="constrained",
                            gridspec_kw={"width_ratios": [1, 1, 0.8]})
    kinds = list(dict.fromkeys(d["kind"].tolist()))
    for ax, y, ylabel in ((axs[0], ttc, "trials to criterion"),
                          (axs[1], mean_lat, f"mean escape latency, trials 1–{k} (steps)"),
                          (axs[2], 100.0 * (~never), "runs reaching the criterion (%)")):
        for i, k in enumerate(kinds):
            c = sio.kind_colour(k, i)
            # Side by side at each value: a factor on the log axis, a fraction of the range on the linear.
            offset = i - (len(kinds) - 1) / 2
            shift = 1.0 + 0.05 * offset
            stats = []
            for v in values:
                sel = (d["kind"] == k) & (d["param"] == v)
                if not sel.any():
                    continue
                if ax is axs[2]:
                    m, lo, hi = wilson(int(np.sum(~never[sel])), int(sel.sum()))
                    n = int(sel.sum())
                else:
                    mm, ll, hh, nn = sio.mean_ci(y[sel][:, None], axis=0)
                    m, lo, hi, n = mm[0], ll[0], hh[0], int(nn[0])
                stats.append((v, m, lo, hi, n))
            if not stats:
                continue
            s = np.array(stats)
            p = s[s[:, 0] > 0] if log_x else s
            xs = p[:, 0] * shift if log_x else p[:, 0] + 0.012 * span * offset
            label = f"{sio.kind_label(k)} (n = {int(np.median(p[:, 4])) if len(p) else int(s[0, 4])} per point)"
            ax.plot(xs, p[:, 1], "o-", color=c, ms=3.5, lw=1.3, label=label)
            ax.fill_between(xs, p[:, 2], p[:, 3], color=c, alpha=0.2, lw=0)
            z = s[s[:, 0] == 0] if log_x else s[:0]
            if len(z):
                # Clipped at 0: at 50/50 the Wilson bound can round a hair below the mean.
                err = np.maximum(0.0, [z[:, 1] - z[:, 2], z[:, 3] - z[:, 1]])
                ax.errorbar([x_zero * shift], z[:, 1], yerr=err,
                            fmt="s", color=c, ms=4, capsize=2.5, lw=1.0)
        if not log_x:
            if values.size <= 12:
                ax.set_xticks(values, [f"{v:g}" for v in values])
            pad = 0.06 * span if span > 0 else 0.5
            ax.set_xlim(values.min() - pad, values.max() + pad)
            ax.set_xlabel(xlabel)
            ax.set_ylabel(ylabel)
            ax.set_ylim(bottom=0)
            continue
        ax.set_xscale("log")
        lo_dec = math.floor(math.log10(pos.min()))
        hi_dec = math.ceil(math.log10(pos.max()))
        ticks = [10.0**e for e in range(lo_dec, hi_dec + 1) if pos.min() / 3 <= 10.0**e <= pos.max() * 3]
        labels = [f"{t:g}" for t in ticks]
        if has_zero:
            ticks = [x_zero] + ticks
            labels = ["0\n(no trace)" if is_tau else "0"] + labels
            brk = math.sqrt(x_zero * pos.min())
            ax.axvline(brk, color="0.6", lw=0.8, ls=(0, (1, 2)))
        ax.set_xticks(ticks, labels)
        ax.minorticks_off()
        left = x_zero / 10**0.25 if has_zero else pos.min() / 10**0.25
        ax.set_xlim(left, pos.max() * 10**0.25)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.set_ylim(bottom=0)
    axs[0].legend(frameon=False, title="mean ± 95 % CI", title_fontsize=8)
    axs[0].set_title("learning speed", fontsize=9)
    axs[1].set_title("mean latency over the run", fontsize=9)
    axs[2].set_title("runs that learn", fontsize=9)
    axs[2].set_ylim(0, 105)
    for ax, letter in zip(axs, "abc"):
        sio.panel_label(ax, letter)
    if d["criterion"]:
        axs[0].set_ylabel(f"trials to criterion\n({d['criterion']})", fontsize=8)
    if d["tuned"]:
        key, n_sel = d["tuned"]
        fig.suptitle(f"each point ran at its own tuned {key} (chosen per point on {n_sel} selection seeds, "
                     "reported on other seeds)", fontsize=8)
    fig.savefig(a.out)
    print(f"wrote {a.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
