#!/usr/bin/env python3
"""Fig. 2 of Strösslin & Gerstner (2003) from spikenav run files.

    fig2.py RUN_FILES_OR_DIRS... -o fig2.png [--map-trial K] [--linear] [--title TEXT]

Run files are grouped by their resolved model (the root attribute `model`): the runs of one
model at one point of an experiment's axes form one group, whatever their seeds. A group is
labelled by its model kind and, when several groups share a kind, by the parameters that tell
them apart (e.g. `rate model, learning.gamma = 0.8`). Nothing is pooled across groups.

(a) Escape latency vs trial, one curve per group with its 95 % band, on a logarithmic axis
    (geometric mean, band computed on log latency; `--linear` for arithmetic means on a linear
    axis). The dashed line is the optimal (straight-line) latency of each trial, averaged over
    the runs per trial as the curves are (geometric mean on the log axis): paired seeds share
    start positions, so it varies from trial to trial.
    Censored trials count as the step limit, as in the run file.
(b) Navigation map (greedy direction, `/navigation_map/...`) of the first run of each group (at
    most four groups; with more, the maps are left out and the script says so), as a quiver
    plot in the arena with the goal disc shaded. `--map-trial K` uses the map stored after
    trial K (`/navigation_map/trial_K`); the default is the final map.

A folder argument stands for its run files: `DIR/runs/*.h5` for an experiment folder, or
`DIR/*.h5`.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from spikenav import io as sio  # noqa: E402  (the package: scripts/ensure-venv.sh installs it)


MAX_MAPS = 4


def flatten(d: dict, prefix: str = "") -> dict:
    """A nested TOML dict as {dotted key: value}."""
    out = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(flatten(v, key + "."))
        else:
            out[key] = v
    return out


def group_labels(configs: list[dict]) -> list[str]:
    """Label each group by its kind, plus the parameters that differ among groups of that kind."""
    flat = [flatten(c) for c in configs]
    kinds = [c.get("model", {}).get("kind", "?") for c in configs]
    labels = []
    for i, k in enumerate(kinds):
        same_kind = [f for f, kk in zip(flat, kinds) if kk == k]
        keys = sorted({key for f in same_kind for key in f} - {"model.description", "model.kind"})
        differ = [key for key in keys if len({repr(f.get(key)) for f in same_kind}) > 1]
        extra = ", ".join(f"{key} = {flat[i].get(key, '—')}" for key in differ)
        labels.append(sio.kind_label(k) + (f", {extra}" if extra else ""))
    return labels


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("inputs", nargs="+", help="run files or (experiment) folders")
    ap.add_argument("-o", "--out", required=True, help="output image (png, pdf, svg)")
    ap.add_argument("--map-trial", type=int, default=None,
                    help="navigation map after trial K (default: the final map)")
    ap.add_argument("--linear", action="store_true",
                    help="linear latency axis with arithmetic means (default: logarithmic, geometric means)")
    ap.add_argument("--title", default=None, help="figure title")
    a = ap.parse_args(argv)
    log = not a.linear

    try:
        files = sio.find_run_files(a.inputs)
        by_model: dict[str, list[Path]] = {}
        for p in files:
            by_model.setdefault(sio.model_text(p), []).append(Path(p))
        groups = [[sio.load_run(p, steps=False) for p in ps] for ps in by_model.values()]
    except (sio.LayoutError, OSError) as e:
        sio.die(str(e))
    labels = group_labels([g[0]["model"] for g in groups])
    kinds = [g[0]["kind"] for g in groups]
    one_per_kind = len(set(kinds)) == len(kinds)
    palette = ["#1f5fa8", "#c4421a", "#2a8a3e", "#7b3fa0", "#8a6d1a", "#11807f", "#b0306f", "#555555"]

    def colour(i: int) -> str:
        return sio.kind_colour(kinds[i], i) if one_per_kind else palette[i % len(palette)]

    sio.paper_style()
    import matplotlib.pyplot as plt

    n_maps = len(groups) if len(groups) <= MAX_MAPS else 0
    if not n_maps:
        print(f"fig2.py: {len(groups)} groups; navigation maps are drawn for at most {MAX_MAPS} "
              "(pass the run files of fewer points to see them)")
    fig = plt.figure(figsize=(3.6 + 2.9 * n_maps, 3.1), layout="constrained")
    gs = fig.add_gridspec(1, 1 + n_maps, width_ratios=[1.3] + [1] * n_maps)
    ax = fig.add_subplot(gs[0, 0])

    # (a) latency curves, one per group
    limit = max(float(g[0]["model"].get("task", {}).get("max_steps", 2000)) for g in groups)
    any_band = False
    for i, g in enumerate(groups):
        lat = sio.stack_ragged([sio.latencies(r) for r in g])
        m, lo, hi, _ = sio.latency_ci(lat, log=log)
        lo, hi = np.clip(lo, 1.0, limit), np.clip(hi, 1.0, limit)
        trials = np.arange(1, lat.shape[1] + 1)
        ax.plot(trials, m, color=colour(i), lw=1.4, label=f"{labels[i]} (n = {lat.shape[0]})")
        if lat.shape[0] > 1:
            any_band = True
            ax.fill_between(trials, lo, hi, color=colour(i), alpha=0.2, lw=0)
    opt = sio.stack_ragged([np.asarray(r["trials"]["optimal_latency"], float) for g in groups for r in g])
    # The optimum summarised as the curves are (geometric mean on the log axis), so that a run
    # at its optimum lies on the line.
    opt_curve = np.exp(np.nanmean(np.log(opt), axis=0)) if log else np.nanmean(opt, axis=0)
    ax.plot(np.arange(1, opt.shape[1] + 1), opt_curve, color="k", ls="--", lw=1.0,
            label="optimal (per trial, " + ("geometric " if log else "") + "mean over runs)")
    ax.set_xlabel("trial")
    ax.set_ylabel("escape latency (steps)")
    if log:
        from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

        ax.set_yscale("log")
        ax.set_ylim(bottom=0.7 * float(np.nanmin(opt_curve)))
        # Labels at 1-2-5 steps (5, 10, 20, 50, …) in plain numbers, not only at 10¹ and 10².
        ax.yaxis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
        ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
        ax.yaxis.set_minor_formatter(NullFormatter())
    else:
        ax.set_ylim(bottom=0)
    ax.set_xlim(1, max(2, opt.shape[1]))
    title = ("geometric mean" if log else "mean") + " ± 95 % CI" if any_band else None
    ax.legend(frameon=False, loc="upper right", title=title, title_fontsize=7, fontsize=7)
    sio.panel_label(ax, "a")

    # (b) navigation maps
    for i in range(n_maps):
        axm = fig.add_subplot(gs[0, 1 + i])
        r = groups[i][0]
        if a.map_trial not in r["maps"]:
            have = ", ".join("final" if t is None else f"trial {t}" for t in sorted(
                r["maps"], key=lambda t: -1 if t is None else t))
            which = "final map" if a.map_trial is None else f"map after trial {a.map_trial}"
            sio.die(f"{r['path']}: no {which} (/navigation_map{'' if a.map_trial is None else f'/trial_{a.map_trial}'}); has: {have or 'none'}")
        m = r["maps"][a.map_trial]
        err = sio.map_error_deg(m, r["task"])
        # The map drawn is one seed's; the error the text quotes is the mean over the seeds.
        errs = [sio.map_error_deg(x["maps"][a.map_trial], x["task"]) for x in groups[i] if a.map_trial in x["maps"]]
        when = "final" if a.map_trial is None else f"after trial {a.map_trial}"
        mean = (f"\nerror {np.mean(errs):.1f}° mean of {len(errs)} seeds" if len(errs) > 1 else "")
        sio.draw_map(axm, m, r["task"], colour=colour(i),
                     title=labels[i].replace(", ", "\n", 1) + f", {when}\nshown: seed {r['seed']}, error {err:.1f}°"
                     + mean)
        if i == 0:
            sio.panel_label(axm, "b")
    if a.title:
        fig.suptitle(a.title)
    fig.savefig(a.out)
    print(f"wrote {a.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
