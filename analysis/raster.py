#!/usr/bin/env python3
"""Place-cell and action-cell spike rasters of one trial of a spiking run file.

    raster.py RUN.h5 --trial K -o raster.png [--steps A:B]

The trial's time window comes from its steps (`/steps/trial == K`): from the first step's
`/steps/eval_start_ms` to the last step's `/steps/cycle_end_ms`. Each step is one theta cycle:
evaluation phase from `eval_start_ms`, generalisation phase from `generalisation_start_ms`
(both drawn as vertical lines, the generalisation phase lightly shaded). Spikes are read from
`/spikes/{place_cells, action_cells}/{timestamps, node_ids}` (SONATA; only the window is read
when `sorting` = by_time). On the action-cell raster the executed direction of each step
(`/steps/action_rad` → the action cell with the nearest preferred direction 2πi/N_AC) is marked
over its generalisation phase, and the greedy direction (`/steps/greedy_rad`, if defined) over
its evaluation phase.

`--steps A:B` shows only steps A..B of the trial (1-based, inclusive), for long trials.
The trial's spikes must have been recorded (`spikenav run ... --record-spikes K`).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import h5py
import numpy as np

from spikenav import io as sio  # noqa: E402  (the package: scripts/ensure-venv.sh installs it)


def bisect(ds: h5py.Dataset, value: float, lo: int = 0) -> int:
    """First index with ds[i] >= value in a sorted 1-D dataset, reading O(log n) elements."""
    hi = ds.shape[0]
    while hi - lo > 4096:
        mid = (lo + hi) // 2
        if ds[mid] < value:
            lo = mid + 1
        else:
            hi = mid
    block = ds[lo:hi]
    return lo + int(np.searchsorted(block, value, side="left"))


def window_spikes(g: h5py.Group, t0: float, t1: float):
    """Spikes of a SONATA population with t0 <= t < t1."""
    ts = sio.require(g, "timestamps")
    ids = sio.require(g, "node_ids")
    if sio.sorting_name(g) == "by_time":
        a = bisect(ts, t0)
        b = bisect(ts, t1, a)
        return ts[a:b], ids[a:b]
    t = ts[()]
    keep = (t >= t0) & (t < t1)
    return t[keep], ids[()][keep]


def parse_steps(spec: str | None, n: int) -> tuple[int, int]:
    if spec is None:
        return 0, n
    try:
        a, b = spec.split(":")
        a = int(a) if a else 1
        b = int(b) if b else n
    except ValueError:
        sio.die(f"--steps {spec}: expected A:B (1-based step numbers within the trial)")
    if not (1 <= a <= b):
        sio.die(f"--steps {spec}: expected 1 ≤ A ≤ B")
    return a - 1, min(b, n)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run", type=Path)
    ap.add_argument("--trial", type=int, required=True, help="trial number K (as in /trials/trial)")
    ap.add_argument("-o", "--out", required=True)
    ap.add_argument("--steps", default=None, help="A:B, only steps A..B of the trial (1-based)")
    a = ap.parse_args(argv)

    try:
        f = sio.open_h5(a.run)
    except sio.LayoutError as e:
        sio.die(str(e))
    with f:
        try:
            cfg = sio.model_config(a.run)
            n_ac = int(cfg["action_cells"]["n_ac"])
            n_pc = int(cfg["place_cells"]["n_per_side"]) ** 2
            theta = cfg.get("theta", {})
            steps = sio.require(f, "steps", "group")
            trial = sio.require(steps, "trial")[()]
            idx = np.nonzero(trial == a.trial)[0]
            if idx.size == 0:
                sio.die(f"{a.run}: trial {a.trial} has no steps (trials {int(trial.min())}..{int(trial.max())})"
                        if trial.size else f"{a.run}: no steps")
            s0, s1 = parse_steps(a.steps, idx.size)
            idx = idx[s0:s1]
            for name in ("eval_start_ms",):
                if name not in steps:
                    sio.die(f"{a.run}: no /steps/{name}: not a spiking run file (rasters need the "
                            "phase times of each step)")
            ev = steps["eval_start_ms"][()][idx]
            cycle = theta.get("evaluation_ms", 50.0) + theta.get("generalisation_ms", 50.0)
            gen = (steps["generalisation_start_ms"][()][idx] if "generalisation_start_ms" in steps
                   else ev + theta.get("evaluation_ms", 50.0))
            end = steps["cycle_end_ms"][()][idx] if "cycle_end_ms" in steps else ev + cycle
            action = sio.require(steps, "action_rad")[()][idx]
            greedy = steps["greedy_rad"][()][idx] if "greedy_rad" in steps else np.full(idx.size, np.nan)
            t0, t1 = float(ev[0]), float(end[-1])
            spikes = {}
            for pop in ("place_cells", "action_cells"):
                if f"spikes/{pop}" not in f:
                    sio.die(f"{a.run}: no /spikes/{pop}")
                spikes[pop] = window_spikes(f[f"spikes/{pop}"], t0, t1)
        except (sio.LayoutError, KeyError) as e:
            sio.die(f"{a.run}: {e}")
        seed = int(f.attrs.get("seed", -1))

    if spikes["place_cells"][0].size == 0 and spikes["action_cells"][0].size == 0:
        sio.die(f"{a.run}: no spikes in trial {a.trial} ({t0:.0f}–{t1:.0f} ms); was it recorded "
                f"(--record-spikes {a.trial})?")

    sio.paper_style()
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    dur_s = (t1 - t0) / 1000
    width = float(np.clip(2.5 + 1.6 * dur_s, 6.0, 16.0))
    fig, (ax_pc, ax_ac) = plt.subplots(2, 1, sharex=True, figsize=(width, 5.6), layout="constrained",
                                       gridspec_kw={"height_ratios": [1.6, 1]})
    to_s = lambda t: (np.asarray(t, float) - t0) / 1000.0  # noqa: E731

    for ax in (ax_pc, ax_ac):
        for g0, g1 in zip(gen, end):
            ax.axvspan(to_s(g0), to_s(g1), color="#f3dcc4", lw=0, zorder=0)
        for e in ev:
            ax.axvline(to_s(e), color="0.35", lw=0.6, zorder=1)
        for g0 in gen:
            ax.axvline(to_s(g0), color="0.55", lw=0.6, ls=(0, (2, 2)), zorder=1)
        ax.axvline(to_s(end[-1]), color="0.35", lw=0.6, zorder=1)

    ms = 3.0 if dur_s < 5 else 1.8
    t, i = spikes["place_cells"]
    ax_pc.plot(to_s(t), i, "|", color="k", ms=ms, mew=0.5, zorder=2)
    ax_pc.set_ylim(-0.5, n_pc - 0.5)
    ax_pc.set_ylabel("place cell (id)")
    ax_pc.set_title(f"{a.run.name}: trial {a.trial}, steps {s0 + 1}–{s0 + idx.size} (seed {seed}); "
                    f"{t.size} PC and {spikes['action_cells'][0].size} AC spikes")

    t, i = spikes["action_cells"]
    ax_ac.plot(to_s(t), i, "|", color="k", ms=ms, mew=0.5, zorder=4)
    ai = sio.action_index(action, n_ac)
    for g0, g1, k in zip(gen, end, ai):
        ax_ac.plot([to_s(g0), to_s(g1)], [k, k], color="#d62728", lw=3, alpha=0.6, zorder=3,
                   solid_capstyle="butt")
    ok = np.isfinite(greedy)
    gi = sio.action_index(np.where(ok, greedy, 0.0), n_ac)
    for e, g0, k, good in zip(ev, gen, gi, ok):
        if good:
            ax_ac.plot([to_s(e), to_s(g0)], [k, k], color="#1f77b4", lw=3, alpha=0.6, zorder=3,
                       solid_capstyle="butt")
    ax_ac.set_ylim(-0.5, n_ac - 0.5)
    ticks = [d for d in (0, 90, 180, 270) if d / 360 * n_ac < n_ac]
    ax_ac.set_yticks([d / 360 * n_ac for d in ticks], [f"{d}°" for d in ticks])
    ax_ac.set_ylabel("action cell\n(preferred direction)")
    ax_ac.set_xlabel("time since trial start (s)")
    ax_ac.set_xlim(0, to_s(t1))
    handles = [
        Line2D([], [], color="#1f77b4", lw=2.2, label="greedy direction"),
        Line2D([], [], color="#d62728", lw=2.2, label="executed direction aˣ"),
        Line2D([], [], color="0.35", lw=0.8, label="evaluation starts"),
        Line2D([], [], color="0.55", lw=0.8, ls=(0, (2, 2)), label="generalisation starts"),
        Patch(color="#f3dcc4", label="generalisation phase"),
    ]
    fig.legend(handles=handles, loc="outside lower center", ncol=5 if width >= 10 else 3, frameon=False)
    fig.savefig(a.out)
    print(f"wrote {a.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
