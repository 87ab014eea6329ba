"""Results: one run (`Run`) and an experiment's summary (`ExperimentResult`), as numpy arrays
and tidy pandas frames."""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

import numpy as np

from . import _args

#: The spike populations of the spiking model, as the run file names them.
POPULATIONS = ("place_cells", "action_cells")


def _columns(cols: dict[str, np.ndarray], n: int) -> dict[str, np.ndarray]:
    """The columns of length n, a 2-D one split into one column per component:
    `start_cm` (n×2) → `start_x_cm`, `start_y_cm`; others `name_0`, `name_1`, …"""
    out: dict[str, np.ndarray] = {}
    for k, v in cols.items():
        v = np.asarray(v)
        if v.ndim == 0 or len(v) != n:
            continue
        if v.ndim == 1:
            out[k] = v
        elif v.ndim == 2 and v.shape[1] == 2 and k.endswith("_cm"):
            base = k.removesuffix("_cm")
            out[f"{base}_x_cm"], out[f"{base}_y_cm"] = v[:, 0], v[:, 1]
        elif v.ndim == 2:
            for j in range(v.shape[1]):
                out[f"{k}_{j}"] = v[:, j]
    return out


def _pandas():
    try:
        import pandas  # noqa: PLC0415
    except ImportError:
        raise ImportError("the *_frame() methods need pandas: pip install 'spikenav[notebook]'") from None
    return pandas


class Run:
    """One run, its columns named as the run file's datasets.

    Attributes (numpy arrays):
      latency                   steps to the goal per trial (`trials/latency`)
      trials                    dict: trial, latency, censored, start_cm (n×2), optimal_latency, wall_hits;
                                a brzosko2017 run adds goal_index, goal_x_au, goal_y_au, goal_radius_au,
                                time_to_goal_ms (NaN: timeout), duration_ms, old_goal_first_ms, old_goal_ms
      motion                    dict (brzosko2017): trial, time_ms, x_au, y_au every position_every_ms
      steps                     dict: trial, position_cm (n×2), action_rad, greedy_rad, epsilon, reward,
                                delta, and for the spiking model cycle_end_ms, eval_start_ms, q_taken, ...
      shadow                    dict (shadow runs): corr_tag_trace, delta_rate, greedy_angle_deg, q_rate, q_spiking
      weights                   final PC→AC weights, N_AC × N_PC (`weights/final`)
      navigation_map            dict: x_cm, y_cm, angle_rad of the final map
      maps                      {trial: map dict} of the maps recorded after trials
      synapses                  dict of the synapse monitors (`synapses/*`: tag, weight, ...), or {}
      datasets                  every dataset by its run-file path, e.g. datasets["trials/latency"]
      attrs                     seed, run_index, model (TOML), kind, the spiking model's constants
      spike_trials              the trials whose spikes were recorded (list; every trial for "all")
    Methods: trials_frame(), steps_frame() (pandas), spikes(population, trial=None),
    trial_window_ms(trial), save(path), to_neo(population, trial=None).
    """

    def __init__(self, native: Any):
        self._native = native
        self.datasets: dict[str, np.ndarray] = dict(native.datasets())
        self.attrs: dict[str, Any] = dict(native.attrs())

    def _group(self, prefix: str) -> dict[str, np.ndarray]:
        p = prefix + "/"
        return {k[len(p):]: v for k, v in self.datasets.items() if k.startswith(p) and "/" not in k[len(p):]}

    @property
    def latency(self) -> np.ndarray:
        return self.datasets["trials/latency"]

    @property
    def trials(self) -> dict[str, np.ndarray]:
        return self._group("trials")

    @property
    def steps(self) -> dict[str, np.ndarray]:
        return self._group("steps")

    @property
    def motion(self) -> dict[str, np.ndarray]:
        return self._group("motion")

    @property
    def shadow(self) -> dict[str, np.ndarray]:
        return self._group("shadow")

    @property
    def weights(self) -> np.ndarray:
        return self.datasets["weights/final"]

    @property
    def navigation_map(self) -> dict[str, np.ndarray]:
        return self._group("navigation_map")

    @property
    def maps(self) -> dict[int, dict[str, np.ndarray]]:
        keys = {k.split("/")[1] for k in self.datasets if k.startswith("navigation_map/trial_")}
        return {int(k.removeprefix("trial_")): self._group(f"navigation_map/{k}") for k in sorted(keys)}

    @property
    def synapses(self) -> dict[str, np.ndarray]:
        return self._group("synapses")

    @property
    def kind(self) -> str:
        return self.attrs["kind"]

    @property
    def spike_trials(self) -> list[int]:
        if self.kind == "rate":
            return []
        rec = tomllib.loads(self.attrs["model"]).get("recording", {})
        n = len(self.latency)
        if rec.get("spike_all_trials"):
            return list(range(1, n + 1))
        return sorted(t for t in rec.get("spike_trials", []) if 1 <= t <= n)

    def trials_frame(self):
        """One row per trial (pandas): trial, latency, censored, start_x_cm, start_y_cm,
        optimal_latency, wall_hits."""
        return _pandas().DataFrame(_columns(self.trials, len(self.latency)))

    def steps_frame(self):
        """One row per step (pandas): trial, position_x_cm, position_y_cm, action_rad, …"""
        steps = self.steps
        return _pandas().DataFrame(_columns(steps, len(steps["trial"])))

    def spikes(self, population: str, trial: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(timestamps in ms, node ids) of "place_cells" or "action_cells", within trial `trial`'s
        window (1-based) when given: (first evaluation, end of the last theta cycle]. A trial
        whose spikes were not recorded raises ValueError naming the trials that were."""
        if population not in POPULATIONS:
            raise ValueError(f"population={_args.short(population)}: allowed 'place_cells' or 'action_cells'")
        recorded = self.spike_trials
        if not recorded:
            why = "a rate model has no spikes" if self.kind == "rate" else "run(..., record_spikes=[1, 50]) records some"
            raise ValueError(f"this run recorded no spikes ({why})")
        if trial is not None:
            _args.integer("trial", trial, 1, len(self.latency))
            if trial not in recorded:
                raise ValueError(f"trial={trial}: its spikes were not recorded; recorded trials: {_ranges(recorded)}")
        return self._native.spikes(population, trial)

    def trial_window_ms(self, trial: int) -> tuple[float, float] | None:
        """(start, stop] of a trial on the spike clock (ms); None for the rate model."""
        return self._native.trial_window_ms(_args.integer("trial", trial, 1, len(self.latency)))

    def save(self, path: str | Path, force: bool = False) -> Path:
        """Write the run file `spikenav run` writes for this run (temporary name, then renamed).
        An existing `path` raises FileExistsError unless `force=True` (`--force`), which replaces
        it once the new file is complete."""
        p = _args.path("path", path)
        force = _args.flag("force", force)
        return Path(_args.translated(self._native.save)(str(p), force))

    def to_neo(self, population: str, trial: int | None = None):
        """Neo SpikeTrains of a population (one per cell, in node-id order); see `spikenav.to_neo`."""
        from . import io  # noqa: PLC0415

        self.spikes(population, trial)  # the same refusals
        return io.neo_spiketrains(self.as_io_dict(), population, trial)

    def as_io_dict(self) -> dict[str, Any]:
        """The run as `spikenav.io.load_run(path, spikes=True)` gives a run file: plain dicts, for
        the file-based helpers of `spikenav.io`."""
        cfg = tomllib.loads(self.attrs["model"])
        spikes = {}
        for pop in POPULATIONS:
            if f"spikes/{pop}/timestamps" in self.datasets:
                t, ids = self._native.spikes(pop, None)
                spikes[pop] = {"timestamps": t, "node_ids": ids, "sorting": "by_time"}
        maps: dict = dict(self.maps.items())
        maps[None] = self.navigation_map
        return {
            "path": f"<in-memory {self.kind} run, seed {self.attrs['seed']}>",
            "model_text": self.attrs["model"],
            "model": cfg,
            "kind": self.kind,
            "seed": self.attrs["seed"],
            "run_index": self.attrs["run_index"],
            "trials": self.trials,
            "steps": self.steps,
            "weights": {"final": self.weights},
            "maps": maps,
            "spikes": spikes,
        }

    def __repr__(self) -> str:
        return f"<spikenav.Run {self.kind}, seed {self.attrs['seed']}, {len(self.latency)} trials>"


def _ranges(xs: list[int]) -> str:
    """[1, 2, 3, 50] → "1-3, 50"."""
    out, i = [], 0
    while i < len(xs):
        j = i
        while j + 1 < len(xs) and xs[j + 1] == xs[j] + 1:
            j += 1
        out.append(str(xs[i]) if i == j else f"{xs[i]}-{xs[j]}")
        i = j + 1
    return ", ".join(out)


def _read_h5_group(g) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in g.items():
        if hasattr(v, "items"):
            out[k] = _read_h5_group(v)
        else:
            a = v[()]
            if a.dtype.kind in "OS":
                a = np.array([x.decode() if isinstance(x, bytes) else x for x in a.ravel()]).reshape(a.shape)
            out[k] = a
    return out


def summary_path(path: str | Path, argument: str = "path") -> Path:
    """The summary of an experiment: `path` itself (a summary.h5), or in the folder `path`
    `summary.h5`, else `report/summary.h5` (a tuned experiment's report stage)."""
    from .io import find_summary  # noqa: PLC0415

    p = _args.path(argument, path)
    try:
        return find_summary(p)
    except FileNotFoundError as e:
        raise FileNotFoundError(f"{argument}={e}") from None


class ExperimentResult:
    """An experiment's summary (`out/summary.h5`, or `out/report/summary.h5` of a tuned one).

    runs    dict of per-run columns in plan order (model, point_label, seed, latency runs×trials,
            final_map_error_deg, trials_to_criterion, param/KEY, ...)
    groups  dict of per-(model, point) columns (mean_latency groups×blocks, criterion_mean, ...)
    table   the table `spikenav experiment` prints
    path    the summary file
    Methods (pandas): runs_frame() one row per run × trial (long form, for seaborn),
    groups_frame() one row per (model, point), blocks_frame() one row per group × block.
    """

    def __init__(self, summary: str | Path, table: str = ""):
        import h5py  # noqa: PLC0415

        self.path = Path(summary)
        self.out = self.path.parent
        self.table: str = table
        with h5py.File(self.path, "r") as f:
            self.runs = _read_h5_group(f["runs"])
            self.groups = _read_h5_group(f["groups"])

    def _run_scalars(self) -> dict[str, np.ndarray]:
        n = len(self.runs["model"])
        cols = {k: v for k, v in self.runs.items() if not isinstance(v, dict)}
        out = {k: v for k, v in cols.items() if np.ndim(v) == 1 and len(v) == n}
        for key, v in self.runs.get("param", {}).items():
            out[key] = v
        return out

    def runs_frame(self):
        """One row per run × trial (long form): the run's columns (model, point_label, replicate,
        seed, the swept parameters by key, final_map_error_deg, trials_to_criterion, …) repeated,
        then trial, latency, optimal_latency, censored. E.g.
        `sns.lineplot(data=r.runs_frame(), x="trial", y="latency", hue="model")`."""
        pd = _pandas()
        lat = np.asarray(self.runs["latency"])
        n_runs, n_trials = lat.shape
        scalars = self._run_scalars()
        cols = {k: np.repeat(v, n_trials) for k, v in scalars.items()}
        cols["trial"] = np.tile(np.arange(1, n_trials + 1), n_runs)
        for k in ("latency", "optimal_latency", "censored"):
            if k in self.runs and np.shape(self.runs[k]) == (n_runs, n_trials):
                cols[k] = np.asarray(self.runs[k]).ravel()
        return pd.DataFrame(cols)

    def groups_frame(self):
        """One row per (model, point): model, point_label, n_runs, criterion_mean,
        censored_fraction, final_map_error_mean, … (the per-block means are in blocks_frame())."""
        n = len(self.groups["model"])
        cols = {k: v for k, v in self.groups.items() if not isinstance(v, dict)}
        return _pandas().DataFrame({k: v for k, v in cols.items() if np.ndim(v) == 1 and len(v) == n})

    def blocks_frame(self):
        """One row per (model, point) × block of trials: model, point_label, block_first,
        block_last (1-based, inclusive), mean_latency, ci95_latency, mean_optimal_latency."""
        pd = _pandas()
        blocks = np.asarray(self.groups["blocks"])
        n, b = len(self.groups["model"]), len(blocks)
        cols: dict[str, Any] = {k: np.repeat(self.groups[k], b) for k in ("model", "point_index", "point_label")
                                if k in self.groups}
        cols["block_first"] = np.tile(blocks[:, 0], n)
        cols["block_last"] = np.tile(blocks[:, 1], n)
        for k, v in self.groups.items():
            if k != "blocks" and not isinstance(v, dict) and np.shape(v) == (n, b):
                cols[k] = np.asarray(v).ravel()
        return pd.DataFrame(cols)

    def __repr__(self) -> str:
        return self.table or f"<spikenav.ExperimentResult {self.path}>"
