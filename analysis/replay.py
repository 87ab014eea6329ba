"""Replay one trial of a run, step by step, as an animation or a single frame.

    python analysis/replay.py RUN.h5 --trial K -o replay.mp4     # ffmpeg (scripts/ensure-system.sh ffmpeg)
    python analysis/replay.py RUN.h5 --trial K -o replay.gif     # Pillow
    python analysis/replay.py RUN.h5 --trial K --frame N -o frame.png
    options: --steps A:B (a part of the trial), --fps F (default: the trial lasts ≥ 8 s, at most
    10 frames per second)

One frame per step (frame N = the trial's step N, 1-based):
- the arena: goal disc, the path so far, the agent; the place cells' activity at the agent's
  position (dots at the place-field centres: the step's evaluation-phase spike counts where
  the trial's spikes were recorded, else the Gaussian rates r_j(s)); with synapse monitors
  (`--record-synapses …,field`), the tag field Σ_i c_ij at the end of the step's
  generalisation phase as a heat map;
- the action-cell ring: evaluation-phase rate of each cell (what Q̂ is read from) and the
  generalisation bump, from the recorded spikes, or else the bump profile ²r around a^x from
  `/steps` (σ_AC); the greedy direction a^o and the executed a^x as arrows;
- ε and δ per step, with the current step marked.

A brzosko2017 run file (docs/brzosko2017.md) replays from its positions (`/motion`, every
`brzosko.recording.position_every_ms`) and the trial's spikes where they were recorded:

    python analysis/replay.py RUN.h5 --trial K -o replay.gif [--every MS] [--steps A:B]
    python analysis/replay.py RUN.h5 --trial K --frame MS -o frame.png
    python analysis/replay.py RUN.h5 --paths -o paths.png      # every trial's path, one panel each

One frame every MS ms of the trial (default: at most 300 frames); --steps A:B and --frame are ms
of the trial (1-based). A frame shows the arena [−h, h]² with the goal in force (filled), the
previous goal after the move (dashed), the start, the path so far and the agent; with the
trial's spikes, the place cells that fired in the last 20 ms (dots at their centres), the
action neurons' rates over the last 50 ms on the ring (headings clockwise from +y) and the
action-neuron raster with the time marked; without them, the distance to the goal over time.
"""
from __future__ import annotations

import argparse
import math
import shutil
import sys
from pathlib import Path

import h5py
import numpy as np

from spikenav import io  # noqa: E402  (the package: scripts/ensure-venv.sh installs it)


class Trial:
    """Everything one trial's frames need, read once."""

    def __init__(self, path: str, trial: int, steps: str | None):
        run = io.load_run(path, spikes=True)
        self.file = path
        self.run, self.cfg, self.task = run, run["model"], run["task"]
        st = run["steps"]
        rows = np.flatnonzero(np.asarray(st["trial"]) == trial)
        if rows.size == 0:
            raise io.LayoutError(f"{path}: no steps of trial {trial}")
        if steps:
            a, b = (int(x) if x else None for x in steps.split(":"))
            rows = rows[(a - 1 if a else 0):b]
            if rows.size == 0:
                raise io.LayoutError(f"{path}: --steps {steps} selects no step of trial {trial}")
        self.trial, self.rows = trial, rows
        self.pos = np.asarray(st["position_cm"], float)[rows]
        # The position after the last selected move: the next row's start, or the last move.
        last = rows[-1]
        nxt = np.asarray(st["position_cm"], float)[last + 1] if last + 1 < len(st["trial"]) and st["trial"][last + 1] == trial else None
        step = float(self.task["step_cm"])
        a_last = float(st["action_rad"][last])
        end = nxt if nxt is not None else self.pos[-1] + step * np.array([math.cos(a_last), math.sin(a_last)])
        self.path = np.vstack([self.pos, np.clip(end, 0, self.task["arena_cm"])])
        self.a_x = np.asarray(st["action_rad"], float)[rows]
        self.a_o = np.asarray(st["greedy_rad"], float)[rows]
        self.eps = np.asarray(st["epsilon"], float)[rows]
        self.delta = np.asarray(st["delta"], float)[rows]
        self.centres = io.place_field_centres(self.cfg)
        self.phi = io.preferred_directions(self.cfg)
        self.n_ac = len(self.phi)
        self.eval_counts = self.gen_counts = self.pc_counts = None
        if ("spikes" in run and "eval_start_ms" in st and "generalisation_start_ms" in st
                and self.trial in io.recorded_spike_trials(run)):
            self._counts_from_spikes(st)
        self.tag_field = self._tag_field(path)

    def _counts_from_spikes(self, st):
        t_ac, id_ac = io.trial_spikes(self.run, "action_cells", self.trial)
        if t_ac.size == 0:
            return
        t_pc, id_pc = io.trial_spikes(self.run, "place_cells", self.trial)
        e0 = np.asarray(st["eval_start_ms"], float)[self.rows]
        g0 = np.asarray(st["generalisation_start_ms"], float)[self.rows]
        g1 = np.asarray(st["cycle_end_ms"], float)[self.rows]
        n_pc = len(self.centres)

        def counts(t, ids, a, b, n):
            out = np.zeros((len(a), n))
            for k, (x, y) in enumerate(zip(a, b)):
                sel = (t > x) & (t <= y)
                out[k] = np.bincount(ids[sel].astype(np.int64), minlength=n)
            return out

        ms = float(self.cfg["theta"]["evaluation_ms"]) / 1000.0
        mg = float(self.cfg["theta"]["generalisation_ms"]) / 1000.0
        self.eval_counts = counts(t_ac, id_ac, e0, g0, self.n_ac) / ms  # Hz
        self.gen_counts = counts(t_ac, id_ac, g0, g1, self.n_ac) / mg
        self.pc_counts = counts(t_pc, id_pc, e0, g0, n_pc)

    def _tag_field(self, path):
        """Σ_i c_ij per place cell at the end of each selected step's generalisation phase."""
        with h5py.File(path, "r") as f:
            if "synapses/tag_field" not in f:
                return None
            g = f["synapses"]
            step, boundary, field = g["step"][()], g["boundary"][()], g["tag_field"][()]
        out = np.full((len(self.rows), field.shape[1]), np.nan)
        at_end = boundary == 1
        where = {int(s): k for k, s in enumerate(step) if at_end[k]}
        hit = [where.get(int(r)) for r in self.rows]
        if all(h is None for h in hit):
            return None
        for k, h in enumerate(hit):
            if h is not None:
                out[k] = field[h]
        return out

    def pc_rates(self, k):
        """Place-cell activity at the agent's position in step k: spike counts or r_j(s)."""
        if self.pc_counts is not None:
            return self.pc_counts[k], "evaluation spikes"
        s = float(self.cfg["place_cells"]["sigma_pc_cm"])
        d2 = np.sum((self.centres - self.pos[k]) ** 2, axis=1)
        return np.exp(-d2 / (2 * s * s)), "r_j(s)"

    def bump(self, k):
        if self.gen_counts is not None:
            return self.gen_counts[k], "bump (spikes)"
        s = math.radians(float(self.cfg["action_cells"]["sigma_ac_deg"]))
        d = np.angle(np.exp(1j * (self.phi - self.a_x[k])))
        with h5py.File(self.file, "r") as f:  # the calibration's measured bump (mass-equivalent rate)
            peak = float(f.attrs.get("bump_mass_rate_hz", 1.0))
        label = "bump ²r around $a^x$ (/steps)"
        return peak * np.exp(-d * d / (2 * s * s)), label

    @property
    def spiking(self) -> bool:
        return self.cfg.get("model", {}).get("kind") == "spiking"

    def ring_title(self) -> str:
        """What the ring's radius means: rates in Hz (spiking), or the unitless profile ²r of
        the rate model (which has no firing rates to show)."""
        if self.spiking:
            return "action cells: rate (Hz)"
        return "action cells: profile ²r (rate model, unitless)"


def draw(tr: Trial, fig):
    """Build the figure's artists; returns update(k) that shows step k (0-based)."""
    import matplotlib.patches as mpatches

    L = tr.task["arena_cm"]
    gs = fig.add_gridspec(2, 2, width_ratios=[1.25, 1], height_ratios=[1.6, 1], wspace=0.25, hspace=0.35,
                          left=0.06, right=0.82)
    ax = fig.add_subplot(gs[:, 0])
    ring = fig.add_subplot(gs[0, 1], projection="polar")
    ts = fig.add_subplot(gs[1, 1])

    ax.add_patch(mpatches.Rectangle((0, 0), L, L, fill=False, lw=1.2, ec="k"))
    ax.add_patch(mpatches.Circle((tr.task["goal_x_cm"], tr.task["goal_y_cm"]), tr.task["goal_radius_cm"],
                                 fc="#9bc99b", ec="#2a7a2a", lw=0.8, alpha=0.7, zorder=1))
    heat = None
    if tr.tag_field is not None:
        n = int(tr.cfg["place_cells"]["n_per_side"])
        sp = float(tr.cfg["place_cells"]["spacing_cm"])
        vmax = np.nanmax(tr.tag_field) or 1.0
        heat = ax.imshow(np.zeros((n, n)), origin="lower", extent=(0, n * sp, 0, n * sp), cmap="magma_r",
                         vmin=0, vmax=vmax, alpha=0.85, zorder=0, interpolation="nearest")
        fig.colorbar(heat, ax=ax, fraction=0.04, pad=0.02, label="tag field Σ_i c_ij")
    r0, pc_label = tr.pc_rates(0)
    dots = ax.scatter(tr.centres[:, 0], tr.centres[:, 1], s=np.zeros(len(tr.centres)), c="#1f5fa8", alpha=0.6,
                      lw=0, zorder=2, label=f"place cells ({pc_label})")
    (path_line,) = ax.plot([], [], "-", color="k", lw=1.0, zorder=3)
    (agent,) = ax.plot([], [], "o", color="#c4421a", ms=7, zorder=4, label="agent")
    ax.set_xlim(-2, L + 2)
    ax.set_ylim(-2, L + 2)
    ax.set_aspect("equal")
    ax.set_xlabel("x (cm)")
    ax.set_ylabel("y (cm)")
    # Below the arena, outside its border (inside, it covered the top wall).
    ax.legend(frameon=False, loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=2, fontsize=7, markerscale=0.8)
    title = ax.set_title("")

    theta = np.append(tr.phi, tr.phi[0])
    lines = {}
    if tr.eval_counts is not None:
        (lines["eval"],) = ring.plot(theta, np.zeros_like(theta), color="#1f5fa8", lw=1.2, label="evaluation rate → Q̂")
    _, bump_label = tr.bump(0)
    (lines["bump"],) = ring.plot(theta, np.zeros_like(theta), color="#e08a1e", lw=1.2, label=bump_label)
    rmax = max(np.nanmax(tr.eval_counts) if tr.eval_counts is not None else 0,
               np.nanmax(tr.gen_counts) if tr.gen_counts is not None else tr.bump(0)[0].max(), 1.0)
    ring.set_ylim(0, rmax * 1.1)
    # A radial scale: three rings labelled in the ring's unit, placed away from the arrows.
    ticks = np.linspace(0, rmax, 4)[1:]
    ring.set_yticks(ticks)
    ring.set_yticklabels([f"{t:.0f} Hz" if tr.spiking else f"{t:.2g}" for t in ticks], fontsize=6.5, color="0.35")
    ring.set_rlabel_position(112.5)
    ao = ring.annotate("", xy=(0, 0), xytext=(0, 0), arrowprops=dict(arrowstyle="->", color="#1f5fa8", lw=2))
    ax_ = ring.annotate("", xy=(0, 0), xytext=(0, 0), arrowprops=dict(arrowstyle="->", color="#c4421a", lw=2))
    ring.plot([], [], color="#1f5fa8", lw=2, label="$a^o$ (greedy)")
    ring.plot([], [], color="#c4421a", lw=2, label="$a^x$ (executed)")
    # Fixed places (never "best"): a legend that moves from frame to frame is unreadable.
    # Right of the ring, clear of its angle labels (it covered 315°).
    ring.legend(frameon=False, fontsize=6.5, loc="center left", bbox_to_anchor=(1.18, 0.5))
    ring.set_title(tr.ring_title(), fontsize=9)

    steps = np.arange(1, len(tr.rows) + 1)
    ts.plot(steps, tr.eps, color="0.4", lw=1, label="ε")
    ts.plot(steps, tr.delta, color="#7b3fa0", lw=1, label="δ")
    ts.axhline(0, color="k", lw=0.5)
    cursor = ts.axvline(1, color="#c4421a", lw=1)
    ts.set_xlabel("step of the trial")
    ts.legend(frameon=False, fontsize=7, ncol=2, loc="upper right")
    ts.set_xlim(0.5, len(steps) + 0.5)

    size_scale = 60.0 / max(np.nanmax(tr.pc_counts) if tr.pc_counts is not None else 1.0, 1.0)

    def update(k):
        path_line.set_data(tr.path[: k + 2, 0], tr.path[: k + 2, 1])
        agent.set_data([tr.pos[k, 0]], [tr.pos[k, 1]])
        r, _ = tr.pc_rates(k)
        dots.set_sizes(r * size_scale)
        if heat is not None:
            n = heat.get_array().shape[0]
            heat.set_data(np.nan_to_num(tr.tag_field[k]).reshape(n, n))
        if "eval" in lines:
            lines["eval"].set_ydata(np.append(tr.eval_counts[k], tr.eval_counts[k][0]))
        b, _ = tr.bump(k)
        lines["bump"].set_ydata(np.append(b, b[0]))
        R = rmax * 1.05
        if np.isfinite(tr.a_o[k]):
            ao.xy = (tr.a_o[k], R)
            ao.set_visible(True)
        else:
            ao.set_visible(False)
        ax_.xy = (tr.a_x[k], R * 0.9)
        cursor.set_xdata([k + 1, k + 1])
        title.set_text(f"trial {tr.trial}, step {k + 1}/{len(tr.rows)}   ε = {tr.eps[k]:.2f}   δ = {tr.delta[k]:+.3f}")
        return [path_line, agent, dots, cursor, title]

    return update


class BrzoskoTrial:
    """One trial of a brzosko2017 run file: its positions, goals and spikes."""

    def __init__(self, path: str, trial: int, steps: str | None):
        sys.path.insert(0, str(Path(__file__).resolve().parent))
        import brzosko2017 as bz

        run = self.run = bz.read_run_file(path)
        tr, mo = run["trials"], run["motion"]
        n = len(tr["trial"])
        if not 1 <= trial <= n:
            raise io.LayoutError(f"{path}: --trial {trial}: the run has trials 1..{n}")
        if not mo or not len(mo["trial"]):
            raise io.LayoutError(f"{path}: no positions (/motion is empty: brzosko.recording.position_every_ms = 0)")
        rows = np.flatnonzero(np.asarray(mo["trial"]).astype(int) == trial)
        t_ms = np.asarray(mo["time_ms"], float)[rows]
        if steps:
            a, b = (float(x) if x else None for x in steps.split(":"))
            keep = (t_ms >= (a or 1)) & (t_ms <= (b if b is not None else math.inf))
            rows, t_ms = rows[keep], t_ms[keep]
            if rows.size == 0:
                raise io.LayoutError(f"{path}: --steps {steps} selects no position of trial {trial}")
        self.trial, self.t_ms = trial, t_ms
        self.xy = np.column_stack([np.asarray(mo["x_au"], float)[rows], np.asarray(mo["y_au"], float)[rows]])
        self.h = float(run["task"]["half_side_au"])
        self.start = (float(run["task"]["start_x_au"]), float(run["task"]["start_y_au"]))
        i = trial - 1
        self.goal = (float(tr["goal_x_au"][i]), float(tr["goal_y_au"][i]), float(tr["goal_radius_au"][i]))
        gi = int(tr["goal_index"][i])
        sched = bz.goals(run)
        self.old_goal = (sched[gi - 1]["x_au"], sched[gi - 1]["y_au"], sched[gi - 1]["radius_au"]) if gi > 0 else None
        self.time_to_goal = float(tr["time_to_goal_ms"][i])
        self.old_first = float(tr["old_goal_first_ms"][i])
        self.duration = float(tr["duration_ms"][i])
        self.centres, self.headings = run["centres"], run["headings"]
        self.t0 = (trial - 1) * float(run["task"]["timeout_ms"])
        self.spk = None
        if run["spikes"] and trial in io.recorded_spike_trials(run):
            self.spk = {pop: tuple(np.asarray(x) for x in io.trial_spikes(run, pop, trial))
                        for pop in ("place_cells", "action_cells")}

    def title(self) -> str:
        out = f"goal reached at {self.time_to_goal:.0f} ms" if np.isfinite(self.time_to_goal) else "timeout"
        if np.isfinite(self.old_first):
            out += f", old goal entered at {self.old_first:.0f} ms"
        return f"trial {self.trial}: {out}"


def draw_arena(ax, tr: BrzoskoTrial, small: bool = False):
    import matplotlib.patches as mpatches

    h = tr.h
    ax.add_patch(mpatches.Rectangle((-h, -h), 2 * h, 2 * h, fill=False, lw=1.0, ec="k"))
    gx, gy, gr = tr.goal
    ax.add_patch(mpatches.Circle((gx, gy), gr, fc="#9bc99b", ec="#2a7a2a", lw=0.8, alpha=0.8, zorder=1,
                                 label="goal in force"))
    if tr.old_goal is not None:
        ox, oy, orad = tr.old_goal
        ax.add_patch(mpatches.Circle((ox, oy), orad, fill=False, ec="0.35", ls="--", lw=0.9, zorder=1,
                                     label="previous goal"))
    ax.plot(*tr.start, "+", color="k", ms=5 if small else 8, zorder=2, label="start")
    ax.set_xlim(-h * 1.03, h * 1.03)
    ax.set_ylim(-h * 1.03, h * 1.03)
    ax.set_aspect("equal")
    if small:
        ax.set_xticks([])
        ax.set_yticks([])
        for spine in ax.spines.values():
            spine.set_visible(False)
    else:
        ax.set_xlabel("x (a.u.)")
        ax.set_ylabel("y (a.u.)")


def brzosko_paths(path: str, out: Path) -> int:
    """Every trial's path, one small panel each, with the goal(s)."""
    import matplotlib.pyplot as plt

    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import brzosko2017 as bz

    n = len(bz.read_run_file(path)["trials"]["trial"])
    cols = min(n, 8)
    rows = math.ceil(n / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(1.6 * cols, 1.75 * rows + 0.4), squeeze=False)
    drawn = []
    for k in range(1, n + 1):
        ax = axes.flat[k - 1]
        tr = BrzoskoTrial(path, k, None)
        draw_arena(ax, tr, small=True)
        ax.plot(tr.xy[:, 0], tr.xy[:, 1], "-", color="k", lw=0.5)
        drawn.append(len(tr.xy))
        ok = np.isfinite(tr.time_to_goal)
        ax.set_title(f"{k}: {tr.time_to_goal / 1000:.1f} s" if ok else f"{k}: timeout", fontsize=7,
                     color="k" if ok else "#c4421a")
    for ax in axes.flat[n:]:
        ax.axis("off")
    fig.suptitle(f"{Path(path).name}: the agent's path per trial (goal in force filled, previous goal dashed)",
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(f"wrote {out}: the paths of {len(drawn)} trials, {sum(drawn)} positions")
    return 0


def draw_brzosko(tr: BrzoskoTrial, fig):
    """The brzosko2017 frame's artists; returns update(k) that shows position sample k (0-based)."""
    gs = fig.add_gridspec(2, 2, width_ratios=[1.2, 1], height_ratios=[1.3, 1], wspace=0.3, hspace=0.4,
                          left=0.07, right=0.95, bottom=0.17, top=0.86)
    ax = fig.add_subplot(gs[:, 0])
    draw_arena(ax, tr)
    (path_line,) = ax.plot([], [], "-", color="k", lw=0.8, zorder=3)
    (agent,) = ax.plot([], [], "o", color="#c4421a", ms=7, zorder=4, label="agent")
    dots = None
    if tr.spk is not None:
        dots = ax.scatter(tr.centres[:, 0], tr.centres[:, 1], s=np.zeros(len(tr.centres)), c="#1f5fa8", alpha=0.6,
                          lw=0, zorder=2)
        ax.scatter([], [], s=25, c="#1f5fa8", alpha=0.6, lw=0, label="place cells (spikes, last 20 ms)")
    ax.legend(frameon=False, loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=3, fontsize=7)
    title = ax.set_title("")
    lower = fig.add_subplot(gs[1, 1])
    if tr.spk is not None:
        ring = fig.add_subplot(gs[0, 1], projection="polar")
        ring.set_theta_zero_location("N")
        ring.set_theta_direction(-1)  # headings clockwise from +y
        t_ac, id_ac = tr.spk["action_cells"]
        bars = ring.bar(tr.headings, np.zeros(len(tr.headings)), width=2 * math.pi / len(tr.headings),
                        color="#e08a1e", alpha=0.85, lw=0)
        ring.set_title("action neurons: rate over the last 50 ms (Hz)\n(headings clockwise from +y)", fontsize=8)
        # The scale: the largest 50 ms count of any neuron in the trial.
        n_bins = max(1, int(math.ceil(tr.duration / 50)))
        b = np.floor((t_ac - tr.t0 - 1e-9) / 50).astype(np.int64).clip(0, n_bins - 1)
        peak = np.bincount(b * len(tr.headings) + id_ac.astype(np.int64), minlength=1).max() if len(t_ac) else 1
        ring.set_ylim(0, max(peak, 1) * 20.0 * 1.05)
        ring.tick_params(labelsize=6.5)
        lower.plot((t_ac - tr.t0) / 1000.0, id_ac, "|", color="k", ms=2, mew=0.5)
        lower.set_ylabel("action neuron")
        lower.set_ylim(-0.5, len(tr.headings) - 0.5)
    else:
        bars = None
        d = np.hypot(tr.xy[:, 0] - tr.goal[0], tr.xy[:, 1] - tr.goal[1])
        lower.plot(tr.t_ms / 1000.0, d, color="k", lw=0.8)
        lower.axhline(tr.goal[2], color="#2a7a2a", lw=0.6, ls=":")
        lower.set_ylabel("distance to the goal (a.u.)")
        fig.text(0.75, 0.75, "spikes of this trial not recorded\n(spikenav run --record-spikes K)", ha="center",
                 fontsize=8, color="0.4")
    lower.set_xlabel("time in the trial (s)")
    lower.set_xlim(tr.t_ms[0] / 1000.0 - 0.05, tr.t_ms[-1] / 1000.0 + 0.05)
    cursor = lower.axvline(tr.t_ms[0] / 1000.0, color="#c4421a", lw=1)
    tp = tr.spk["place_cells"][0] - tr.t0 if tr.spk is not None else None

    def update(k):
        path_line.set_data(tr.xy[: k + 1, 0], tr.xy[: k + 1, 1])
        agent.set_data([tr.xy[k, 0]], [tr.xy[k, 1]])
        t = tr.t_ms[k]
        if dots is not None:
            sel = (tp > t - 20) & (tp <= t)
            c = np.bincount(tr.spk["place_cells"][1][sel].astype(np.int64), minlength=len(tr.centres))
            dots.set_sizes(25.0 * c)
        if bars is not None:
            ta, ia = tr.spk["action_cells"]
            sel = (ta - tr.t0 > t - 50) & (ta - tr.t0 <= t)
            r = np.bincount(ia[sel].astype(np.int64), minlength=len(tr.headings)) * (1000.0 / 50)
            for bar, v in zip(bars, r):
                bar.set_height(v)
        cursor.set_xdata([t / 1000.0, t / 1000.0])
        title.set_text(f"{tr.title()}\nt = {t:.0f} ms", )
        return [path_line, agent, cursor, title]

    return update


def brzosko_main(a, out: Path, ext: str) -> int:
    import matplotlib.pyplot as plt
    from matplotlib import animation

    io.paper_style()
    if a.paths:
        if ext not in (".png", ".pdf", ".svg"):
            io.die(f"{out}: --paths writes an image (.png, .pdf, .svg)")
        return brzosko_paths(a.run, out)
    if a.trial is None:
        io.die("give --trial K (or --paths for every trial's path)")
    try:
        tr = BrzoskoTrial(a.run, a.trial, a.steps)
    except io.LayoutError as e:
        io.die(str(e))
    plt.rcParams["savefig.bbox"] = None
    fig = plt.figure(figsize=(10, 5.6), dpi=100)
    update = draw_brzosko(tr, fig)
    if a.frame is not None:
        k = np.flatnonzero(tr.t_ms <= a.frame)
        if not len(k) or a.frame > tr.t_ms[-1]:
            io.die(f"--frame {a.frame}: the trial's positions cover ms {tr.t_ms[0]:.0f}..{tr.t_ms[-1]:.0f}")
        update(int(k[-1]))
        fig.savefig(out, dpi=150)
        print(f"wrote {out} (ms {tr.t_ms[k[-1]]:.0f} of trial {a.trial})")
        return 0
    every_sample = float(np.median(np.diff(tr.t_ms))) if len(tr.t_ms) > 1 else 1.0
    if a.every is not None and a.every <= 0:
        io.die(f"--every {a.every}: must be > 0 ms")
    stride = max(1, round(a.every / every_sample)) if a.every else max(1, math.ceil(len(tr.t_ms) / 300))
    frames = list(range(0, len(tr.t_ms), stride))
    fps = a.fps if a.fps is not None else min(25.0, max(1.0, len(frames) / 8.0))
    if fps <= 0:
        io.die(f"--fps {a.fps}: must be > 0")
    anim = animation.FuncAnimation(fig, update, frames=frames, blit=False)
    save_animation(anim, out, ext, fps)
    print(f"wrote {out}: {len(frames)} frames at {fps:g} per second, one every {stride * every_sample:g} ms "
          f"(trial {a.trial}, ms {tr.t_ms[0]:.0f}..{tr.t_ms[-1]:.0f})")
    return 0


def save_animation(anim, out: Path, ext: str, fps: float) -> None:
    """Write `anim` to `out` (MP4 through ffmpeg, else GIF through Pillow) under a temporary name,
    renamed when complete, so an interrupted write never leaves a truncated final file."""
    from matplotlib import animation

    writer = animation.FFMpegWriter(fps=fps, codec="libx264", extra_args=["-pix_fmt", "yuv420p"]) if ext == ".mp4" \
        else animation.PillowWriter(fps=fps)
    tmp = out.with_name(out.stem + ".tmp" + out.suffix)
    anim.save(str(tmp), writer=writer, dpi=100)
    tmp.replace(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run")
    ap.add_argument("--trial", type=int)
    ap.add_argument("--paths", action="store_true", help="brzosko2017: every trial's path in one image")
    ap.add_argument("--every", type=float, help="brzosko2017: ms of the trial per frame (default: ≤ 300 frames)")
    ap.add_argument("-o", "--out", required=True, help=".mp4 (ffmpeg), .gif (Pillow), or .png with --frame")
    ap.add_argument("--frame", type=int, help="write only this step (1-based) as an image")
    ap.add_argument("--steps", help="A:B, a part of the trial (1-based, inclusive)")
    ap.add_argument("--fps", type=float, default=None,
                    help="frames (steps) per second; default: at most 10, and slow enough that the trial lasts ≥ 8 s")
    a = ap.parse_args(argv)
    out = Path(a.out)
    ext = out.suffix.lower()
    try:
        kind = io.model_kind(a.run)
    except (io.LayoutError, OSError, KeyError) as e:
        io.die(f"{a.run}: {e}")
    if kind == "brzosko2017":
        if a.frame is None and not a.paths and ext not in (".mp4", ".gif"):
            io.die(f"{out}: an animation is .mp4 or .gif (or give --frame MS for an image, --paths for all trials)")
        if ext == ".mp4" and a.frame is None and shutil.which("ffmpeg") is None:
            io.die("MP4 needs ffmpeg: run scripts/ensure-system.sh ffmpeg, or write a .gif")
        return brzosko_main(a, out, ext)
    if a.trial is None:
        io.die("--trial K is required")
    if a.frame is None and ext not in (".mp4", ".gif"):
        io.die(f"{out}: an animation is .mp4 or .gif (or give --frame N for an image)")
    if ext == ".mp4" and a.frame is None and shutil.which("ffmpeg") is None:
        io.die("MP4 needs ffmpeg: run scripts/ensure-system.sh ffmpeg, or write a .gif")
    try:
        tr = Trial(a.run, a.trial, a.steps)
    except io.LayoutError as e:
        io.die(str(e))
    io.paper_style()
    import matplotlib.pyplot as plt
    from matplotlib import animation

    plt.rcParams["savefig.bbox"] = None  # animations need a fixed frame size
    fig = plt.figure(figsize=(10, 5.6), dpi=100)
    update = draw(tr, fig)
    if a.frame is not None:
        if not 1 <= a.frame <= len(tr.rows):
            io.die(f"--frame {a.frame}: the trial has steps 1..{len(tr.rows)}")
        update(a.frame - 1)
        fig.savefig(out, dpi=150)
        print(f"wrote {out} (step {a.frame} of trial {a.trial})")
        return 0
    fps = a.fps if a.fps is not None else min(10.0, max(1.0, len(tr.rows) / 8.0))
    if fps <= 0:
        io.die(f"--fps {a.fps}: must be > 0")
    anim = animation.FuncAnimation(fig, update, frames=len(tr.rows), blit=False)
    save_animation(anim, out, ext, fps)
    print(f"wrote {out}: {len(tr.rows)} frames at {fps:g} per second, {len(tr.rows) / fps:.1f} s "
          f"(trial {a.trial}, steps {tr.rows[0] + 1}..{tr.rows[-1] + 1} of /steps)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
