"""Shared reader for spikenav run files (docs/model.md §6, `src/record/schema.rs`).

A run file is one HDF5 file per run:

- root attributes `spikenav_version`, `model` (resolved model TOML), `seed`, `run_index`,
  SONATA `magic` (u32 0x0A7A) and `version` ([0, 1]);
- `/task` attributes `arena_cm, goal_x_cm, goal_y_cm, goal_radius_cm, step_cm`;
- `/trials/{trial, latency, censored, start_cm (n×2), optimal_latency, wall_hits}`;
- `/steps/{trial, position_cm (n×2), action_rad, greedy_rad, epsilon, reward, delta}` plus any
  other per-step series (e.g. `/steps/eval_start_ms`, `/steps/cycle_end_ms`);
- `/weights/final` (N_AC × N_PC);
- `/navigation_map/{x_cm, y_cm, angle_rad}` (final) and `/navigation_map/trial_K/...`;
- `/spikes/{place_cells, action_cells}/{timestamps, node_ids}` (SONATA).

An experiment folder holds its run files in `DIR/runs/*.h5` and a `DIR/summary.h5`.

Everything here returns plain numpy arrays and dicts; nothing keeps the file open.
"""

from __future__ import annotations

import math
import sys
import tomllib
import warnings
from pathlib import Path

import h5py
import numpy as np


class LayoutError(ValueError):
    """A file does not have a name or shape the scripts rely on (a ValueError)."""


def open_h5(path) -> h5py.File:
    """`h5py.File(path, "r")`, or a LayoutError that names the file when it is missing, truncated,
    corrupted or not HDF5 at all (h5py's own OSError does not say which file)."""
    try:
        return h5py.File(path, "r")
    except OSError as e:
        raise LayoutError(f"{path}: not a readable HDF5 file (missing, truncated or corrupted?): {e}") from None


def find_summary(path) -> Path:
    """An experiment's summary from what a user names: a summary.h5, or a folder holding
    `summary.h5` or (a tuned experiment) `report/summary.h5` — also when the user names the
    missing `DIR/summary.h5` of a tuned folder. Otherwise FileNotFoundError saying where it
    looked and, for a tuned folder whose report stage has not run, what to do."""
    p = Path(path)
    if p.is_file():
        return p
    folder = p if p.is_dir() else p.parent
    for cand in (folder / "summary.h5", folder / "report" / "summary.h5"):
        if cand.is_file():
            return cand
    hint = ""
    if (folder / "selection").is_dir():
        hint = (" — a tuned experiment whose report stage has not finished: run the experiment again with "
                "--resume (Python: resume=True)")
    raise FileNotFoundError(f"{path}: no summary.h5 (looked for {folder / 'summary.h5'} and "
                            f"{folder / 'report' / 'summary.h5'}){hint}")


def die(msg: str, code: int = 2) -> None:
    print(f"error: {msg}", file=sys.stderr)
    raise SystemExit(code)


def require(h5: h5py.Group, name: str, what: str = "dataset"):
    """`h5[name]`, or a LayoutError naming the file and the missing name."""
    if name not in h5:
        raise LayoutError(f"{h5.file.filename}: missing {what} {h5.name.rstrip('/')}/{name.lstrip('/')}")
    return h5[name]


def attr_str(v) -> str:
    if isinstance(v, bytes):
        return v.decode()
    if isinstance(v, np.ndarray) and v.shape == ():
        v = v[()]
        return v.decode() if isinstance(v, bytes) else str(v)
    return str(v)


def require_attr(obj, name: str):
    if name not in obj.attrs:
        raise LayoutError(f"{obj.file.filename}: {obj.name} has no attribute {name!r}")
    return obj.attrs[name]


# ---------------------------------------------------------------------------------------------
# Finding run files


def find_run_files(args) -> list[Path]:
    """Expand command-line arguments into run files.

    A file is taken as is; a folder contributes `DIR/runs/*.h5` when it has a `runs/`
    subfolder (an experiment folder), otherwise `DIR/*.h5` (except `summary.h5`).
    """
    out: list[Path] = []
    for a in args:
        p = Path(a)
        if p.is_dir():
            d = p / "runs" if (p / "runs").is_dir() else p
            files = sorted(f for f in d.glob("*.h5") if f.name != "summary.h5")
            if not files:
                raise LayoutError(f"{p}: no run files in {d}")
            out.extend(files)
        elif p.is_file():
            out.append(p)
        else:
            raise LayoutError(f"{p}: no such file or folder")
    return out


def model_text(path) -> str:
    with open_h5(path) as f:
        return attr_str(require_attr(f, "model"))


def model_config(path) -> dict:
    """The run's model configuration (root attribute `model`, TOML) as a dict."""
    return tomllib.loads(model_text(path))


def model_kind(path) -> str:
    cfg = model_config(path)
    try:
        return cfg["model"]["kind"]
    except KeyError:
        raise LayoutError(f"{path}: model TOML has no [model] kind") from None


def group_by_kind(paths) -> dict[str, list[Path]]:
    """Run files grouped by `[model] kind`, in the order kinds first appear."""
    groups: dict[str, list[Path]] = {}
    for p in paths:
        groups.setdefault(model_kind(p), []).append(Path(p))
    return groups


# ---------------------------------------------------------------------------------------------
# Reading a run


def _read_group(g: h5py.Group) -> dict:
    return {k: v[()] for k, v in g.items() if isinstance(v, h5py.Dataset)}


def read_map(g: h5py.Group) -> dict:
    return {k: np.asarray(require(g, k)[()], dtype=float) for k in ("x_cm", "y_cm", "angle_rad")}


def load_run(path, spikes: bool = False, steps: bool = True) -> dict:
    """Load a run file into plain arrays.

    Returns a dict with keys `path, model (dict), model_text, kind, seed, run_index, version,
    task (dict of floats), trials (dict), steps (dict), weights (dict), maps ({None: final map,
    K: map after trial K}; each {x_cm, y_cm, angle_rad})`, and `spikes` ({population:
    {timestamps, node_ids, sorting}}) when `spikes=True`. `steps=False` skips `/steps`.
    """
    path = Path(path)
    with open_h5(path) as f:
        text = attr_str(require_attr(f, "model"))
        cfg = tomllib.loads(text)
        run = {
            "path": path,
            "model_text": text,
            "model": cfg,
            "kind": cfg.get("model", {}).get("kind", "?"),
            "seed": int(require_attr(f, "seed")),
            "run_index": int(require_attr(f, "run_index")),
            "version": attr_str(f.attrs.get("spikenav_version", "?")),
        }
        task = require(f, "task", "group")
        run["task"] = {
            k: float(require_attr(task, k))
            for k in ("arena_cm", "goal_x_cm", "goal_y_cm", "goal_radius_cm", "step_cm")
        }
        run["trials"] = _read_group(require(f, "trials", "group"))
        run["steps"] = _read_group(require(f, "steps", "group")) if steps else {}
        run["weights"] = _read_group(f["weights"]) if "weights" in f else {}
        maps: dict = {}
        if "navigation_map" in f:
            g = f["navigation_map"]
            if "angle_rad" in g:
                maps[None] = read_map(g)
            for k, v in g.items():
                if k.startswith("trial_") and isinstance(v, h5py.Group):
                    maps[int(k[len("trial_"):])] = read_map(v)
        run["maps"] = maps
        if spikes:
            run["spikes"] = {}
            if "spikes" in f:
                for pop, g in f["spikes"].items():
                    run["spikes"][pop] = {
                        "timestamps": g["timestamps"][()],
                        "node_ids": g["node_ids"][()],
                        "sorting": sorting_name(g),
                    }
    return run


def latencies(run: dict) -> np.ndarray:
    return np.asarray(run["trials"]["latency"], dtype=float)


def sorting_name(g: h5py.Group) -> str | None:
    """A SONATA population's `sorting` attribute as its enum member name (None if absent)."""
    if "sorting" not in g.attrs:
        return None
    aid = h5py.h5a.open(g.id, b"sorting")
    mapping = h5py.check_enum_dtype(aid.dtype)
    value = int(np.asarray(g.attrs["sorting"]).item()) if mapping else None
    if mapping is None:
        return attr_str(g.attrs["sorting"])
    for name, v in mapping.items():
        if v == value:
            return name
    return str(value)


# ---------------------------------------------------------------------------------------------
# Statistics and geometry


def held_back_at_chosen(report, holdout) -> tuple[np.ndarray, np.ndarray]:
    """The runs of a tuned experiment's held-back stage (DIR/holdout/summary.h5, every candidate
    on seeds neither the selection nor the report used) that ran its report's choice: per run
    of the holdout summary (in /runs order) whether its candidate is its cell's chosen one
    (/tune/chosen_factor of DIR/report/summary.h5, cells matched by model and point), and the
    cell's chosen value (/groups/tuned_value; NaN where not kept). The replication of each
    reported cell at its chosen value."""
    with open_h5(report) as f, open_h5(holdout) as h:
        if "tune" not in f or "chosen_factor" not in f["tune"]:
            raise LayoutError(f"{report}: no /tune/chosen_factor (not a tuned report)")
        chosen = {(attr_str(m), int(p)): (float(c), float(v)) for m, p, c, v in zip(
            f["groups/model"][()], f["groups/point_index"][()], f["tune/chosen_factor"][()],
            f["groups/tuned_value"][()])}
        factor = np.repeat(np.asarray(h["groups/tune_factor"][()], float), h["groups/n_runs"][()])
        model = [attr_str(m) for m in h["runs/model"][()]]
        point = np.asarray(h["runs/point_index"][()], int)
        if set(np.asarray(f["runs/run_index"][()]).tolist()) & set(np.asarray(h["runs/run_index"][()]).tolist()):
            raise LayoutError(f"{holdout}: shares run indices with {report} (not held-back seeds)")
    if factor.shape != point.shape:
        raise LayoutError(f"{holdout}: /groups/n_runs does not add up to its runs")
    keep = np.zeros(len(point), bool)
    value = np.full(len(point), np.nan)
    for i, cell in enumerate(zip(model, point)):
        if cell not in chosen:
            raise LayoutError(f"{holdout}: {cell[0]} point {cell[1]} is not a cell of {report}")
        c, v = chosen[cell]
        if math.isclose(factor[i], c, rel_tol=1e-9):
            keep[i], value[i] = True, v
    return keep, value


def t_quantile_975(df: int) -> float:
    """The 97.5 % quantile of Student's t with `df` degrees of freedom (for 95 % CIs)."""
    table = [12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
             2.201, 2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
             2.080, 2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042]
    if df < 1:
        return float("nan")
    if df <= len(table):
        return table[df - 1]
    z = 1.959964
    return z + (z**3 + z) / (4 * df) + (5 * z**5 + 16 * z**3 + 3 * z) / (96 * df**2)


def mean_ci(x: np.ndarray, axis: int = 0):
    """Mean and 95 % t confidence interval along `axis`, ignoring NaN. Returns (mean, lo, hi, n)."""
    x = np.asarray(x, dtype=float)
    n = np.sum(np.isfinite(x), axis=axis)
    with np.errstate(invalid="ignore", divide="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        m = np.nanmean(x, axis=axis) if x.size else np.array([])
        sd = np.nanstd(x, axis=axis, ddof=1)
        t = np.vectorize(lambda k: t_quantile_975(int(k) - 1))(n) if np.size(n) else n
        half = t * sd / np.sqrt(n)
    half = np.where(n > 1, half, np.nan)
    return m, m - half, m + half, n


def stack_ragged(rows) -> np.ndarray:
    """Stack 1-D arrays of different lengths into a NaN-padded matrix."""
    rows = [np.asarray(r, dtype=float) for r in rows]
    width = max((len(r) for r in rows), default=0)
    out = np.full((len(rows), width), np.nan)
    for i, r in enumerate(rows):
        out[i, : len(r)] = r
    return out


def map_error_deg(m: dict, task: dict) -> float:
    """Mean absolute angle between the map and the straight line to the goal (NaN = 90°)."""
    to_goal = np.arctan2(task["goal_y_cm"] - m["y_cm"], task["goal_x_cm"] - m["x_cm"])
    d = np.abs(np.angle(np.exp(1j * (m["angle_rad"] - to_goal))))
    d = np.where(np.isfinite(m["angle_rad"]), np.degrees(d), 90.0)
    return float(np.mean(d)) if d.size else float("nan")


def action_index(angle_rad, n_ac: int) -> np.ndarray:
    """Index of the action cell whose preferred direction 2πi/N_AC is nearest to the angle."""
    a = np.mod(np.asarray(angle_rad, dtype=float), 2 * math.pi)
    return np.mod(np.rint(a / (2 * math.pi / n_ac)), n_ac).astype(int)


# ---------------------------------------------------------------------------------------------
# Figures

KIND_COLOURS = {"rate": "#1f5fa8", "spiking": "#c4421a"}
KIND_LABELS = {"rate": "rate model", "spiking": "spiking model"}


def kind_colour(kind: str, i: int = 0) -> str:
    return KIND_COLOURS.get(kind, ["#2a8a3e", "#7b3fa0", "#8a6d1a"][i % 3])


def kind_label(kind: str) -> str:
    return KIND_LABELS.get(kind, f"{kind} model")


def paper_style() -> None:
    """Non-interactive backend and a compact paper-figure style."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.rcParams.update({
        "font.size": 9,
        "axes.titlesize": 10,
        "axes.labelsize": 9,
        "legend.fontsize": 8,
        "xtick.labelsize": 8,
        "ytick.labelsize": 8,
        "axes.spines.top": False,
        "axes.spines.right": False,
        "savefig.dpi": 200,
        "savefig.bbox": "tight",
        "figure.dpi": 100,
    })


def panel_label(ax, letter: str) -> None:
    ax.text(-0.12, 1.04, letter, transform=ax.transAxes, fontsize=12, fontweight="bold",
            va="bottom", ha="left")


def draw_map(ax, m: dict, task: dict, colour: str = "k", title: str | None = None) -> None:
    """Quiver plot of a navigation map in the arena, goal disc shaded (paper Fig. 2b)."""
    import matplotlib.patches as mpatches

    L = task["arena_cm"]
    ax.add_patch(mpatches.Rectangle((0, 0), L, L, fill=False, lw=1.2, ec="k"))
    ax.add_patch(mpatches.Circle((task["goal_x_cm"], task["goal_y_cm"]), task["goal_radius_cm"],
                                 fc="#9bc99b", ec="#2a7a2a", lw=0.8, alpha=0.8, zorder=0))
    ang = m["angle_rad"]
    ok = np.isfinite(ang)
    xs = np.unique(np.round(m["x_cm"], 6))
    spacing = float(np.min(np.diff(xs))) if len(xs) > 1 else L / 9
    ax.quiver(m["x_cm"][ok], m["y_cm"][ok], np.cos(ang[ok]), np.sin(ang[ok]), color=colour,
              angles="xy", scale_units="xy", scale=1 / (0.7 * spacing), width=0.006,
              headwidth=4, headlength=4.5, headaxislength=4, pivot="middle")
    if np.any(~ok):
        ax.plot(m["x_cm"][~ok], m["y_cm"][~ok], "x", color="0.5", ms=4, label="undefined")
    ax.set_xlim(-2, L + 2)
    ax.set_ylim(-2, L + 2)
    ax.set_aspect("equal")
    ax.set_xlabel("x (cm)")
    ax.set_ylabel("y (cm)")
    ax.spines["top"].set_visible(False)
    if title:
        ax.set_title(title)


def latency_ci(lat: np.ndarray, log: bool = False):
    """Per-trial mean latency with a 95 % band over runs (rows). With `log`, the geometric
    mean and a band computed on log latency (the right summary for a logarithmic axis)."""
    lat = np.asarray(lat, dtype=float)
    if not log:
        m, lo, hi, n = mean_ci(lat, axis=0)
        return m, np.maximum(lo, 0.0), hi, n
    with np.errstate(divide="ignore", invalid="ignore"):
        logs = np.log(np.where(lat > 0, lat, np.nan))
    m, lo, hi, n = mean_ci(logs, axis=0)
    return np.exp(m), np.exp(lo), np.exp(hi), n


def draw_latency_curves(ax, curves, optimal_mean: float | None, limit: float, log: bool = False) -> None:
    """Paper Fig. 2a: escape latency vs trial, one curve per model with its 95 % band.

    `curves` is a list of (kind, latency matrix runs × trials, colour index); `optimal_mean`
    draws the mean straight-line latency dashed; bands are clipped to [1, `limit`] (latency
    lies between one step and the step limit)."""
    any_band = False
    for kind, lat, i in curves:
        m, lo, hi, n = latency_ci(lat, log=log)
        lo, hi = np.clip(lo, 1.0, limit), np.clip(hi, 1.0, limit)
        trials = np.arange(1, lat.shape[1] + 1)
        c = kind_colour(kind, i)
        ax.plot(trials, m, color=c, lw=1.4, label=f"{kind_label(kind)} (n = {lat.shape[0]})")
        if lat.shape[0] > 1:
            any_band = True
            ax.fill_between(trials, lo, hi, color=c, alpha=0.22, lw=0)
    if optimal_mean is not None and np.isfinite(optimal_mean):
        ax.axhline(optimal_mean, color="k", ls="--", lw=1.0, label=f"optimal ({optimal_mean:.1f} steps)")
    ax.set_xlabel("trial")
    ax.set_ylabel("escape latency (steps)")
    if log:
        ax.set_yscale("log")
        ax.set_ylim(bottom=0.8)
    else:
        ax.set_ylim(bottom=0)
    ax.set_xlim(1, max(2, ax.get_xlim()[1]))
    title = ("geometric mean" if log else "mean") + " ± 95 % CI" if any_band else None
    ax.legend(frameon=False, loc="upper right", title=title, title_fontsize=8)


# ---------------------------------------------------------------------------------------------
# Cells, clocks and trials (shared by to_nwb.py, replay.py and the Neo reader)


def cycle_ms(cfg: dict) -> float:
    th = cfg["theta"]
    return float(th["evaluation_ms"]) + float(th["generalisation_ms"])


def place_field_centres(cfg: dict) -> np.ndarray:
    """Place-field centres (N_PC × 2, cm) in node-id order, as `src/cells/place.rs` lays out a
    grid: node k sits at ((k mod n + ½)·spacing, (k div n + ½)·spacing). A random layout is
    drawn from the run's own stream and not stored: LayoutError."""
    pc = cfg["place_cells"]
    if pc.get("layout", "grid") != "grid":
        raise LayoutError(f"place_cells.layout = {pc.get('layout')!r}: only grid centres can be recomputed")
    n, sp = int(pc["n_per_side"]), float(pc["spacing_cm"])
    k = np.arange(n * n)
    return np.column_stack([(k % n + 0.5) * sp, (k // n + 0.5) * sp])


def preferred_directions(cfg: dict) -> np.ndarray:
    """φ_i = 2πi/N_AC (rad) of the action cells, in node-id order."""
    n = int(cfg["action_cells"]["n_ac"])
    return 2 * math.pi * np.arange(n) / n


def step_times_ms(run: dict) -> tuple[np.ndarray, np.ndarray]:
    """(start, end) of each step (ms): the spike clock's `/steps/eval_start_ms` and
    `/steps/cycle_end_ms` where the run has them (spiking), else step index × T_cycle."""
    st = run["steps"]
    if "eval_start_ms" in st and "cycle_end_ms" in st:
        return np.asarray(st["eval_start_ms"], float), np.asarray(st["cycle_end_ms"], float)
    c = cycle_ms(run["model"])
    k = np.arange(len(st["trial"]), dtype=float)
    return k * c, (k + 1) * c


def _brzosko(cfg: dict) -> dict | None:
    """The `[brzosko]` section of a brzosko2017 model (docs/brzosko2017.md), else None."""
    return cfg.get("brzosko") if cfg.get("model", {}).get("kind") == "brzosko2017" else None


def trial_window_ms(run: dict, trial: int) -> tuple[float, float]:
    """(start, stop] of trial K (1-based) on the spike clock: from its first evaluation to the
    end of its last cycle, plus the evaluation at s' that a censored trial's last step still
    runs (a trial ended at the goal has none). A brzosko2017 run: ((K − 1)·timeout, K·timeout],
    the original's run clock."""
    b = _brzosko(run["model"])
    if b is not None:
        t = float(b["task"]["timeout_ms"])
        return (trial - 1) * t, trial * t
    st = run["steps"]
    rows = np.flatnonzero(np.asarray(st["trial"]) == trial)
    if rows.size == 0:
        raise LayoutError(f"{run['path']}: no steps of trial {trial}")
    start, end = step_times_ms(run)
    stop = end[rows[-1]]
    censored = bool(np.asarray(run["trials"]["censored"])[trial - 1])
    if censored:
        stop += float(run["model"]["theta"]["evaluation_ms"])
    return float(start[rows[0]]), float(stop)


def recorded_spike_trials(run: dict) -> list[int]:
    """The trials (1-based) whose spikes the run recorded, from its model's `[recording]`."""
    rec = run["model"].get("recording", {})
    n = len(np.asarray(run["trials"]["latency"]))
    if rec.get("spike_all_trials"):
        return list(range(1, n + 1))
    return sorted(int(t) for t in rec.get("spike_trials", []) if 1 <= int(t) <= n)


def trial_spikes(run: dict, population: str, trial: int | None = None):
    """(timestamps ms, node ids) of a population, within trial K's window when given. A trial
    whose spikes were not recorded is a LayoutError naming the trials that were (an empty
    raster would read as a silent network)."""
    if population not in run.get("spikes", {}):
        raise LayoutError(f"{run['path']}: no spikes of population {population!r}")
    if trial is not None:
        recorded = recorded_spike_trials(run)
        if trial not in recorded:
            shown = ", ".join(map(str, recorded[:20])) + (" …" if len(recorded) > 20 else "")
            raise LayoutError(f"{run['path']}: the spikes of trial {trial} were not recorded "
                              f"(recorded trials: {shown or 'none'})")
    g = run["spikes"][population]
    t, ids = np.asarray(g["timestamps"], float), np.asarray(g["node_ids"], np.uint64)
    if trial is not None:
        a, b = trial_window_ms(run, trial)
        keep = (t > a) & (t <= b)  # a spike is stamped at the end of its dt: (a, b]
        t, ids = t[keep], ids[keep]
    return t, ids


def population_size(cfg: dict, population: str) -> int:
    b = _brzosko(cfg)
    if b is not None and population in ("place_cells", "action_cells"):
        per_side = round(2 * float(b["task"]["half_side_au"]) / float(b["place_cells"]["spacing_au"])) + 1
        return per_side**2 if population == "place_cells" else int(b["action_neurons"]["n"])
    if population == "place_cells":
        return int(cfg["place_cells"]["n_per_side"]) ** 2
    if population == "action_cells":
        return int(cfg["action_cells"]["n_ac"])
    raise LayoutError(f"unknown population {population!r} (place_cells, action_cells)")


def neo_spiketrains(path_or_run, population: str, trial: int | None = None) -> list:
    """Neo `SpikeTrain`s (times in ms) of every cell of `population` ("place_cells" or
    "action_cells") over trial K's window (`trial_window_ms`), or over the whole run.

    One train per node id (silent cells get an empty train), annotated with `population`,
    `node_id`, `trial` and the cell's `preferred_direction_rad` or `place_field_x_cm` /
    `place_field_y_cm`, ready for Elephant."""
    import neo
    import quantities as pq

    run = path_or_run if isinstance(path_or_run, dict) else load_run(path_or_run, spikes=True)
    cfg = run["model"]
    t, ids = trial_spikes(run, population, trial)
    b = _brzosko(cfg)
    if trial is not None:
        t0, t1 = trial_window_ms(run, trial)
    elif b is not None:
        t0, t1 = 0.0, len(np.asarray(run["trials"]["latency"])) * float(b["task"]["timeout_ms"])
    else:
        start, end = step_times_ms(run)
        t0 = float(start[0]) if len(start) else 0.0
        t1 = max(float(end[-1]) if len(end) else 0.0, float(t.max()) if t.size else 0.0)
    n = population_size(cfg, population)
    extra: dict[str, np.ndarray] = {}
    if b is not None:
        pass  # its cells' geometry is in the run file's /cells (centre_au, heading_rad)
    elif population == "action_cells":
        extra["preferred_direction_rad"] = preferred_directions(cfg)
    else:
        try:
            c = place_field_centres(cfg)
            extra["place_field_x_cm"], extra["place_field_y_cm"] = c[:, 0], c[:, 1]
        except LayoutError:
            pass
    order = np.argsort(ids, kind="stable")
    t, ids = t[order], ids[order]
    bounds = np.searchsorted(ids, np.arange(n + 1, dtype=np.uint64))
    trains = []
    for k in range(n):
        ann = {"population": population, "node_id": k, "trial": trial}
        ann.update({name: float(v[k]) for name, v in extra.items()})
        trains.append(neo.SpikeTrain(t[bounds[k]:bounds[k + 1]] * pq.ms, t_start=t0 * pq.ms, t_stop=t1 * pq.ms,
                                     name=f"{population}[{k}]", **ann))
    return trains
