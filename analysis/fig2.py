#!/usr/bin/env python3
"""Fig. 2 of Strösslin & Gerstner (2003) from spikenav run files.

    fig2.py RUN_FILES_OR_DIRS... -o fig2.png [--map-trial K] [--logy] [--title TEXT]

(a) Escape latency vs trial: mean over run files with a 95 % t confidence band, one curve per
    model kind (`[model] kind` of the root attribute `model`), and the mean optimal latency
    (`/trials/optimal_latency`, straight line to the goal) as a dashed line. Censored trials
    count as the step limit, as in the run file.
(b) Navigation map (greedy direction, `/navigation_map/...`) of the first run file of each
    kind, as a quiver plot in the arena with the goal disc shaded. `--map-trial K` uses the map
    stored after trial K (`/navigation_map/trial_K`); the default is the final map.

A folder argument stands for its run files: `DIR/runs/*.h5` for an experiment folder, or
`DIR/*.h5`.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from spikenav import io as sio  # noqa: E402  (the package: scripts/ensure-venv.sh installs it)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("inputs", nargs="+", help="run files or (experiment) folders")
    ap.add_argument("-o", "--out", required=True, help="output image (png, pdf, svg)")
    ap.add_argument("--map-trial", type=int, default=None,
                    help="navigation map after trial K (default: the final map)")
    ap.add_argument("--logy", action="store_true",
                    help="logarithmic latency axis (curves: geometric mean, band on log latency)")
    ap.add_argument("--title", default=None, help="figure title")
    a = ap.parse_args(argv)

    try:
        files = sio.find_run_files(a.inputs)
        groups = sio.group_by_kind(files)
        runs = {k: [sio.load_run(p, steps=False) for p in ps] for k, ps in groups.items()}
    except (sio.LayoutError, OSError) as e:
        sio.die(str(e))

    sio.paper_style()
    import matplotlib.pyplot as plt

    kinds = list(runs)
    fig = plt.figure(figsize=(3.4 + 2.9 * len(kinds), 3.0), layout="constrained")
    gs = fig.add_gridspec(1, 1 + len(kinds), width_ratios=[1.25] + [1] * len(kinds))
    ax = fig.add_subplot(gs[0, 0])

    # (a) latency curves
    curves, opt_all = [], []
    for i, k in enumerate(kinds):
        curves.append((k, sio.stack_ragged([sio.latencies(r) for r in runs[k]]), i))
        opt_all.extend(np.asarray(r["trials"]["optimal_latency"], float) for r in runs[k])
    limit = max(float(runs[k][0]["model"].get("task", {}).get("max_steps", np.nanmax(c[1]))) for k, c in zip(kinds, curves))
    opt = float(np.mean(np.concatenate(opt_all))) if opt_all else None
    sio.draw_latency_curves(ax, curves, opt, limit, log=a.logy)
    sio.panel_label(ax, "a")

    # (b) navigation maps
    for i, k in enumerate(kinds):
        axm = fig.add_subplot(gs[0, 1 + i])
        r = runs[k][0]
        if a.map_trial not in r["maps"]:
            have = ", ".join("final" if t is None else f"trial {t}" for t in sorted(
                r["maps"], key=lambda t: -1 if t is None else t))
            which = "final map" if a.map_trial is None else f"map after trial {a.map_trial}"
            sio.die(f"{r['path']}: no {which} (/navigation_map{'' if a.map_trial is None else f'/trial_{a.map_trial}'}); has: {have or 'none'}")
        m = r["maps"][a.map_trial]
        err = sio.map_error_deg(m, r["task"])
        when = "final" if a.map_trial is None else f"after trial {a.map_trial}"
        sio.draw_map(axm, m, r["task"], colour=sio.kind_colour(k, i),
                     title=f"{sio.kind_label(k)}, {when}\n(seed {r['seed']}, error {err:.1f}°)")
        if i == 0:
            sio.panel_label(axm, "b")
    if a.title:
        fig.suptitle(a.title)
    fig.savefig(a.out)
    print(f"wrote {a.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
