#!/usr/bin/env python3
"""Reward delay D × trace time constant τ_c (the `delay_tau` experiment, docs/model.md §9).

    delay_tau.py DIR/summary.h5 [DIR2/summary.h5 ...] -o FIG.png [--final 21:30] [--boot 2000] [--table]

Reads an experiment summary with the axes learning.dopamine_delay_ms and learning.tau_c_ms
(layout: src/experiment/summary.rs; one row per run under /runs) and draws, per model (by its
experiment name, /runs/model, so that several spiking variants get rows of their own; several
summaries, e.g. delay_tau and delay_tau_rise_decay, are read together, each model on the (D, τ_c)
grid of its own runs):

(a) a heat map of trials to criterion over (D, τ_c): mean over paired seeds (a run that never
    meets the criterion counts as trials + 1, so the mean is a lower bound there), with the
    number of runs that reach it; cells where fewer than half do are hatched ("fails");
(b) a heat map of the final latency / optimal latency (mean over runs of the mean latency over
    the --final trials divided by their mean straight-line optimum);
(c) the best τ_c at each D (smallest mean trials to criterion) with a 95 % bootstrap interval:
    replicates (paired seeds) are resampled with replacement, the same resample at every τ_c of
    a D, and the best τ_c recomputed each time.

--table prints the figures as Markdown tables (mean ± 95 % t interval, reached/n). A tuned
experiment's report summary (DIR/report/summary.h5) gives each cell's chosen η
(/groups/tuned_value) beside its count, in the figure and the table.

--holdout H [H ...] (one per summary, in the same order: each tuned report's DIR/holdout/summary.h5)
adds, with --table, the replication: the same tables and best τ_c per D from the held-back seeds,
each cell at the η its report chose (seeds that neither chose η nor produced the report).
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import h5py
import numpy as np

from spikenav import io as sio  # noqa: E402  (the package: scripts/ensure-venv.sh installs it)

D_KEY = "learning.dopamine_delay_ms"
TAU_KEY = "learning.tau_c_ms"
REQUIRED = ["model", "model_kind", "replicate", "latency", "optimal_latency", "trials_to_criterion"]


def load(path: Path) -> dict:
    with h5py.File(path, "r") as f:
        if "runs" not in f:
            raise sio.LayoutError(f"{path}: no /runs group (expected an experiment summary.h5)")
        r = f["runs"]
        missing = [f"/runs/{n}" for n in REQUIRED if n not in r]
        for key in (D_KEY, TAU_KEY):
            if "param" not in r or key not in r["param"]:
                have = ", ".join(r["param"].keys()) if "param" in r else "no /runs/param group"
                missing.append(f"/runs/param/{key} (has: {have})")
        if missing:
            raise sio.LayoutError(f"{path}: missing " + "; ".join(missing))
        d = {
            "model": np.array([sio.attr_str(m) for m in r["model"][()]]),
            "kind": np.array([sio.attr_str(k) for k in r["model_kind"][()]]),
            "rep": np.asarray(r["replicate"][()], int),
            "D": np.asarray(r["param"][D_KEY][()], float),
            "tau": np.asarray(r["param"][TAU_KEY][()], float),
            "latency": np.asarray(r["latency"][()], float),
            "optimal": np.asarray(r["optimal_latency"][()], float),
            "ttc": np.asarray(r["trials_to_criterion"][()], float),
        }
        # A tuned report: each run's η is its group's chosen value (runs are in group order).
        n_runs = len(d["model"])
        d["eta"] = np.full(n_runs, np.nan)
        if "groups" in f and "tuned_value" in f["groups"]:
            per_run = np.repeat(f["groups/tuned_value"][()], f["groups/n_runs"][()])
            if per_run.shape == (n_runs,):
                d["eta"] = np.asarray(per_run, float)
    n = len(d["model"])
    for k in ("kind", "rep", "D", "tau", "ttc"):
        if d[k].shape != (n,):
            raise sio.LayoutError(f"{path}: /runs {k} has shape {d[k].shape}, expected ({n},)")
    for k in ("latency", "optimal"):
        if d[k].ndim != 2 or d[k].shape[0] != n:
            raise sio.LayoutError(f"{path}: /runs {k} has shape {d[k].shape}, expected ({n}, trials)")
    return d


def held_back_at_chosen(report: Path, holdout: Path) -> dict:
    """The held-back stage's runs (`load` of DIR/holdout/summary.h5, every candidate) reduced to
    each cell's chosen candidate of the report, with that cell's η (`spikenav.io.held_back_at_chosen`)."""
    d = load(holdout)
    keep, value = sio.held_back_at_chosen(report, holdout)
    d["eta"] = value
    return {k: x[keep] for k, x in d.items()}


def load_many(paths: list[Path]) -> dict:
    """Several summaries as one: their runs concatenated; a model name may come from one only."""
    ds = [load(p) for p in paths]
    if len(ds) == 1:
        return ds[0]
    seen: dict[str, Path] = {}
    for p, d in zip(paths, ds):
        for m in np.unique(d["model"]):
            if m in seen:
                raise sio.LayoutError(f"{p}: model {m!r} is also in {seen[m]} (one summary per model name)")
            seen[m] = p
    trials = {d["latency"].shape[1] for d in ds}
    if len(trials) != 1:
        raise sio.LayoutError(f"{', '.join(map(str, paths))}: runs of different trial counts {sorted(trials)}")
    return {k: np.concatenate([d[k] for d in ds]) for k in ds[0]}


def grids(d: dict, model: str, first: int, last: int) -> dict:
    """Per (D, τ_c) of one model (on the axes of its own runs): replicate × value matrices and
    their reductions."""
    sel_m = d["model"] == model
    Ds, taus = np.unique(d["D"][sel_m]), np.unique(d["tau"][sel_m])
    reps = np.unique(d["rep"][sel_m])
    n_trials = d["latency"].shape[1]
    ttc = np.full((len(Ds), len(taus), len(reps)), np.nan)
    final = np.full_like(ttc, np.nan)
    lat = np.nanmean(d["latency"][:, first - 1:last], axis=1)
    opt = np.nanmean(d["optimal"][:, first - 1:last], axis=1)
    for i, D in enumerate(Ds):
        for j, tau in enumerate(taus):
            for k, rep in enumerate(reps):
                sel = sel_m & (d["D"] == D) & (d["tau"] == tau) & (d["rep"] == rep)
                if sel.any():
                    row = np.flatnonzero(sel)[0]
                    t = d["ttc"][row]
                    ttc[i, j, k] = t if np.isfinite(t) else n_trials + 1
                    final[i, j, k] = lat[row] / opt[row]
    eta = np.full((len(Ds), len(taus)), np.nan)
    for i, D in enumerate(Ds):
        for j, tau in enumerate(taus):
            e = d["eta"][sel_m & (d["D"] == D) & (d["tau"] == tau)]
            if len(e):
                eta[i, j] = e[0]
    reached = np.sum(ttc <= n_trials, axis=2)
    n = np.sum(np.isfinite(ttc), axis=2)
    m, lo, hi, _ = sio.mean_ci(ttc, axis=2)
    fm, flo, fhi, _ = sio.mean_ci(final, axis=2)
    return {"D": Ds, "tau": taus, "ttc": ttc, "final": final, "reached": reached, "n": n,
            "ttc_mean": m, "ttc_lo": lo, "ttc_hi": hi, "final_mean": fm, "final_lo": flo, "final_hi": fhi,
            "n_trials": n_trials, "eta": eta}


def best_tau(g: dict, boot: int, seed: int = 2003):
    """Best τ_c per D (smallest mean trials to criterion) and its 95 % paired-bootstrap interval.
    Returns rows (D, best, lo, hi, learns) where `learns` says whether any τ_c reaches the
    criterion in at least half of the runs at that D."""
    rng = np.random.default_rng(seed)
    out = []
    n_rep = g["ttc"].shape[2]
    for i, D in enumerate(g["D"]):
        x = g["ttc"][i]  # τ_c × replicates
        ok = np.all(np.isfinite(x), axis=0)
        x = x[:, ok]
        if x.shape[1] == 0:
            continue
        best = g["tau"][int(np.argmin(x.mean(axis=1)))]
        picks = rng.integers(0, x.shape[1], size=(boot, x.shape[1])) if n_rep > 1 else np.zeros((boot, 1), int)
        means = x[:, picks].mean(axis=2)  # τ_c × boot
        bests = g["tau"][np.argmin(means, axis=0)]
        lo, hi = np.exp(np.quantile(np.log(bests), [0.025, 0.975]))
        learns = bool(np.any(g["reached"][i] >= g["n"][i] / 2))
        # The interval of a discrete argmin need not hold the point estimate: widened to it.
        out.append((D, best, min(float(lo), best), max(float(hi), best), learns))
    return out


def label(model: str, kind: str) -> str:
    return sio.kind_label(model) if model in sio.KIND_LABELS else f"{model} ({kind})"


def heat(ax, fig, g, values, title, cmap, fmt, norm, hatch_fail=False, note=None):
    """A (D, τ_c) heat map with each cell's value written in it; hatched where fewer than half
    the runs reach the criterion."""
    import matplotlib.patches as mpatches
    import matplotlib.pyplot as plt

    cm = plt.get_cmap(cmap)
    im = ax.imshow(values, origin="lower", aspect="auto", cmap=cm, norm=norm)
    ax.set_xticks(range(len(g["tau"])), [f"{t:.0f}" for t in g["tau"]], rotation=45)
    ax.set_yticks(range(len(g["D"])), [f"{D:.0f}" for D in g["D"]])
    ax.set_xlabel("trace time constant $\\tau_c$ (ms)")
    ax.set_ylabel("dopamine delay D (ms)")
    ax.set_title(title, fontsize=9)
    for i in range(values.shape[0]):
        for j in range(values.shape[1]):
            v = values[i, j]
            if not np.isfinite(v):
                continue
            r, gr, b, _ = cm(norm(v))
            light = 0.299 * r + 0.587 * gr + 0.114 * b > 0.5
            txt = fmt(v) + (f"\n{note[i, j]}" if note is not None else "")
            ax.text(j, i, txt, ha="center", va="center", fontsize=5.5, color="black" if light else "white")
            if hatch_fail and g["reached"][i, j] < g["n"][i, j] / 2:
                ax.add_patch(mpatches.Rectangle((j - 0.5, i - 0.5), 1, 1, fill=False, hatch="///", ec="0.5", lw=0))
    fig.colorbar(im, ax=ax, shrink=0.85)


def table(model: str, g: dict, bests) -> str:
    lines = [f"\n### {model}: trials to criterion, mean ± 95 % t interval (reached/n); "
             f"a run that never reaches it counts as {g['n_trials'] + 1}\n",
             "| D (ms) \\ τ_c (ms) | " + " | ".join(f"{t:g}" for t in g["tau"]) + " |",
             "|---|" + "---|" * len(g["tau"])]
    for i, D in enumerate(g["D"]):
        cells = [f"{g['ttc_mean'][i, j]:.1f} ± {(g['ttc_hi'][i, j] - g['ttc_mean'][i, j]):.1f} "
                 f"({g['reached'][i, j]}/{g['n'][i, j]})"
                 + (f", η {g['eta'][i, j]:.2g}" if np.isfinite(g['eta'][i, j]) else "") for j in range(len(g["tau"]))]
        lines.append(f"| {D:g} | " + " | ".join(cells) + " |")
    lines += [f"\n{model}: final latency / optimal (mean ± 95 % t)\n",
              "| D (ms) \\ τ_c (ms) | " + " | ".join(f"{t:g}" for t in g["tau"]) + " |",
              "|---|" + "---|" * len(g["tau"])]
    for i, D in enumerate(g["D"]):
        cells = [f"{g['final_mean'][i, j]:.2f} ± {(g['final_hi'][i, j] - g['final_mean'][i, j]):.2f}"
                 for j in range(len(g["tau"]))]
        lines.append(f"| {D:g} | " + " | ".join(cells) + " |")
    lines += [f"\n{model}: best τ_c per D (95 % paired bootstrap)\n", "| D (ms) | best τ_c (ms) | interval | "
              "some τ_c learns in ≥ half the runs |", "|---|---|---|---|"]
    for D, b, lo, hi, learns in bests:
        lines.append(f"| {D:g} | {b:g} | {lo:g}–{hi:g} | {'yes' if learns else 'no'} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("summary", type=Path, nargs="+", help="DIR/summary.h5 (or DIR); several are read together")
    ap.add_argument("-o", "--out", required=True)
    ap.add_argument("--final", default=None, help="trials FIRST:LAST of the final latency (default: last third)")
    ap.add_argument("--boot", type=int, default=2000, help="bootstrap resamples for the best-τ_c interval")
    ap.add_argument("--table", action="store_true", help="print Markdown tables of the figures")
    ap.add_argument("--holdout", type=Path, nargs="+", default=None,
                    help="with --table: each report's DIR/holdout/summary.h5, in the order of the summaries (the replication)")
    a = ap.parse_args(argv)
    try:
        paths = [sio.find_summary(p) for p in a.summary]
        d = load_many(paths)
        held = None
        if a.holdout is not None:
            if not a.table or len(a.holdout) != len(paths):
                sio.die(f"--holdout needs --table and one held-back summary per summary ({len(paths)}), got {len(a.holdout)}")
            parts = [held_back_at_chosen(p, h) for p, h in zip(paths, a.holdout)]
            held = {k: np.concatenate([x[k] for x in parts]) for k in parts[0]}
    except (sio.LayoutError, OSError) as e:
        sio.die(str(e))
    n_trials = d["latency"].shape[1]
    if a.final:
        first, last = (int(x) for x in a.final.split(":"))
    else:
        first, last = n_trials - max(1, n_trials // 3) + 1, n_trials
    if not 1 <= first <= last <= n_trials:
        sio.die(f"--final {first}:{last} is out of range: allowed 1 ≤ FIRST ≤ LAST ≤ {n_trials}")

    sio.paper_style()
    import matplotlib.pyplot as plt

    models = list(dict.fromkeys(d["model"].tolist()))
    kinds = {m: d["kind"][d["model"] == m][0] for m in models}
    gs = {m: grids(d, m, first, last) for m in models}
    bests = {m: best_tau(gs[m], a.boot) for m in models}
    vmax_ttc = n_trials + 1
    finals = np.concatenate([gs[m]["final_mean"].ravel() for m in models])
    vmax_final = float(np.nanmax(finals)) if np.isfinite(finals).any() else 1.0

    from matplotlib.colors import LogNorm, Normalize

    fig = plt.figure(figsize=(13.5, 3.3 * len(models)), layout="constrained")
    grid = fig.add_gridspec(len(models), 3, width_ratios=[1.15, 1.15, 0.9])
    letters = iter("abdefghijklmnopq")
    for r, m in enumerate(models):
        g = gs[m]
        note = np.vectorize(lambda k, n: f"{k}/{n}")(g["reached"], g["n"])
        tuned = np.isfinite(g["eta"]).any()
        if tuned:  # a tuned report: the η each cell ran with
            note = np.vectorize(lambda s_, e: f"{s_}\nη {e:.2g}")(note, g["eta"])
        ax = fig.add_subplot(grid[r, 0])
        at = ", at each cell's chosen η" if tuned else ""
        heat(ax, fig, g, g["ttc_mean"], f"{label(m, kinds[m])}: trials to criterion{at}\n(reached/n; hatched: < half)",
             "viridis", lambda v: f"{v:.1f}", Normalize(1, vmax_ttc), hatch_fail=True, note=note)
        sio.panel_label(ax, next(letters))
        ax = fig.add_subplot(grid[r, 1])
        heat(ax, fig, g, g["final_mean"], f"{label(m, kinds[m])}: latency / optimal, trials {first}–{last}",
             "magma_r", lambda v: f"{v:.2f}" if v < 10 else f"{v:.0f}", LogNorm(1, max(vmax_final, 2.0)))
        sio.panel_label(ax, next(letters))
    ax = fig.add_subplot(grid[:, 2])
    for i, m in enumerate(models):
        rows = bests[m]
        if not rows:
            continue
        # The shipped models by their kind's colour; any other variant (e.g. a second spiking
        # model) a colour of its own, so that the lines stay apart.
        c = sio.kind_colour(m if m in sio.KIND_COLOURS else f"variant {m}", i)
        Ds = np.array([x[0] for x in rows])
        x = Ds * (1 + 0.04 * (i - (len(models) - 1) / 2)) + 0.5 * 100 * (i - (len(models) - 1) / 2)
        b = np.array([x_[1] for x_ in rows])
        lo = np.array([x_[2] for x_ in rows])
        hi = np.array([x_[3] for x_ in rows])
        learns = np.array([x_[4] for x_ in rows])
        ax.errorbar(x, b, yerr=[b - lo, hi - b], fmt="-", color=c, lw=1.2, capsize=3, label=label(m, kinds[m]))
        ax.plot(x[learns], b[learns], "o", color=c, ms=5)
        ax.plot(x[~learns], b[~learns], "o", mfc="white", mec=c, ms=5)
    taus = gs[models[0]]["tau"]
    ax.set_ylim(taus.min() / 1.3, taus.max() * 1.3)
    ax.set_yscale("log")
    ax.set_yticks(taus, [f"{t:.0f}" for t in taus])
    ax.minorticks_off()
    ax.set_xlabel("dopamine delay D (ms)")
    ax.set_ylabel("best $\\tau_c$ (ms): fewest trials to criterion")
    ax.set_title("best $\\tau_c$ vs D, 95 % paired bootstrap\n(open: no $\\tau_c$ learns in ≥ half the runs)",
                 fontsize=9)
    ax.legend(frameon=False, fontsize=8)
    sio.panel_label(ax, "c")
    fig.savefig(a.out)
    print(f"wrote {a.out}")
    if a.table:
        for m in models:
            print(table(m, gs[m], bests[m]))
        if held is not None:
            for m in models:
                g = grids(held, m, first, last)
                print(table(f"{m}, replication on the held-back seeds at each cell's chosen η", g, best_tau(g, a.boot)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
