"""spikenav from Python: run the Strösslin & Gerstner (2003) navigation model (rate and
spiking) and get numpy arrays back.

    import spikenav
    model = spikenav.load_model("models/spiking.toml", **{"learning.tau_c_ms": 1000})
    r = spikenav.run(model, seed=1, trials=50, record_spikes=[1, 50])
    r.latency                      # steps to the goal per trial
    t, ids = r.spikes("action_cells", trial=50)
    r.save("results/run.h5")       # the run file `spikenav run` writes

Every call goes through the Rust library's API (`spikenav::api`), the same code the command
line runs, so the same model, seed and options give bit-identical results either way. Rust runs
with the GIL released; Ctrl-C stops a call within a fraction of a second (KeyboardInterrupt).
Result columns are named as the run file's datasets (`trials/latency`, `steps/delta`, ...).
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path
from typing import Any, Callable, Iterable, Sequence

import numpy as np

from . import _native
from ._native import ModelError, Model

__all__ = [
    "ModelError",
    "Model",
    "Run",
    "load_model",
    "run",
    "read_run",
    "experiment",
    "protocol",
    "validate",
    "to_neo",
]

#: The spike populations of the spiking model, as the run file names them.
POPULATIONS = ("place_cells", "action_cells")


def _toml_value(v: Any) -> str:
    """A Python value as the TOML literal `--set key=value` takes."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        x = float(v)
        if math.isnan(x):
            return "nan"
        if math.isinf(x):
            return "inf" if x > 0 else "-inf"
        return repr(x)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(f"override value {v!r}: expected a bool, number, string or list")


def _assignments(overrides: dict[str, Any]) -> list[str]:
    return [f"{k}={_toml_value(v)}" for k, v in overrides.items()]


def load_model(path: str | Path, **overrides: Any) -> Model:
    """Load a model file (models/*.toml), with overrides by dotted key.

    `spikenav.load_model("models/spiking.toml", **{"learning.tau_c_ms": 1000})` is
    `spikenav run models/spiking.toml --set learning.tau_c_ms=1000`: the same parsing, the same
    validation, the same error text. A refused value raises `ModelError` (a `ValueError`) whose
    `.field`, `.value` and `.allowed` name the field, the refused value and the allowed range;
    an unknown key raises it with `.field` set and `.value` None.
    """
    return _native.load_model(str(path), _assignments(overrides))


class _Bar:
    """A progress display: tqdm when installed (text in a notebook cell or a terminal), else a
    line rewritten on stderr."""

    def __init__(self, desc: str):
        self.desc, self.bar = desc, None
        try:
            from tqdm import tqdm  # noqa: PLC0415

            self._tqdm = tqdm
        except ImportError:
            self._tqdm = None

    def __call__(self, done: int, total: int) -> None:
        if self._tqdm is not None:
            if self.bar is None:
                self.bar = self._tqdm(total=total, desc=self.desc, unit="trial", leave=False)
            self.bar.n = done
            self.bar.refresh()
        else:
            print(f"\r{self.desc}: {done}/{total} trials", end="", file=sys.stderr, flush=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
        elif self._tqdm is None:
            print(file=sys.stderr)


def _progress(progress: bool | Callable[[int, int], Any], desc: str):
    if callable(progress):
        return progress, None
    if progress:
        bar = _Bar(desc)
        return bar, bar
    return None, None


class Run:
    """One run, its columns named as the run file's datasets.

    Attributes (numpy arrays):
      latency                   steps to the goal per trial (`trials/latency`)
      trials                    dict: trial, latency, censored, start_cm (n×2), optimal_latency, wall_hits
      steps                     dict: trial, position_cm (n×2), action_rad, greedy_rad, epsilon, reward,
                                delta, and for the spiking model cycle_end_ms, eval_start_ms, q_taken, ...
      shadow                    dict (shadow runs): corr_tag_trace, delta_rate, greedy_angle_deg, q_rate, q_spiking
      weights                   final PC→AC weights, N_AC × N_PC (`weights/final`)
      navigation_map            dict: x_cm, y_cm, angle_rad of the final map
      maps                      {trial: map dict} of the maps recorded after trials
      synapses                  dict of the synapse monitors (`synapses/*`: tag, weight, ...), or {}
      datasets                  every dataset by its run-file path, e.g. datasets["trials/latency"]
      attrs                     seed, run_index, model (TOML), kind, the spiking model's constants
    Methods: spikes(population, trial=None), trial_window_ms(trial), save(path), to_neo(...).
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

    def spikes(self, population: str, trial: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(timestamps in ms, node ids) of "place_cells" or "action_cells", within trial `trial`'s
        window (1-based) when given: (first evaluation, end of the last theta cycle]."""
        return self._native.spikes(population, trial)

    def trial_window_ms(self, trial: int) -> tuple[float, float] | None:
        """(start, stop] of a trial on the spike clock (ms); None for the rate model."""
        return self._native.trial_window_ms(trial)

    def save(self, path: str | Path) -> Path:
        """Write the run file `spikenav run` writes for this run (temporary name, then renamed)."""
        return Path(self._native.save(str(path)))

    def to_neo(self, population: str, trial: int | None = None):
        """Neo SpikeTrains of a population (one per cell, in node-id order); see `to_neo`."""
        return to_neo(self, population, trial)

    def as_io_dict(self) -> dict[str, Any]:
        """The run as `spikenav.io.load_run(path, spikes=True)` gives a run file: plain dicts, for
        the file-based helpers of `spikenav.io`."""
        import tomllib  # noqa: PLC0415

        cfg = tomllib.loads(self.attrs["model"])
        spikes = {}
        for pop in POPULATIONS:
            if f"spikes/{pop}/timestamps" in self.datasets:
                t, ids = self.spikes(pop)
                spikes[pop] = {"timestamps": t, "node_ids": ids, "sorting": "by_time"}
        maps: dict = {k: v for k, v in self.maps.items()}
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
        return f"<spikenav run: {self.kind}, seed {self.attrs['seed']}, {len(self.latency)} trials>"


def run(
    model: Model,
    seed: int = 1,
    trials: int = 50,
    shadow: bool = False,
    record_spikes: Sequence[int] | str | None = None,
    record_synapses: str | None = None,
    synapse_trials: str | None = None,
    run_index: int = 0,
    progress: bool | Callable[[int, int], Any] = True,
) -> Run:
    """Run one agent; returns a `Run` whose fields are numpy arrays.

    model           a `Model` from `load_model`
    seed, run_index name the run's random streams (`spikenav run --seed --run-index`)
    trials          number of trials
    shadow          run the rate model alongside the spiking agent (spiking models; `shadow/*`)
    record_spikes   trials whose spikes are recorded, e.g. [1, 10, 50], or "all" (spiking)
    record_synapses synapse monitors, e.g. "strongest:8,field" or "3:120" (spiking; `synapses/*`)
    synapse_trials  trials the monitors record, e.g. "1,10" (default all)
    progress        True: a progress bar; False: none; or a callable(done, total)

    `spikenav.run(m, seed=1, trials=50, shadow=True, record_spikes=[1, 50]).save("r.h5")` writes
    the same file as `spikenav run MODEL --seed 1 --trials 50 --shadow --record-spikes 1,50
    --out r.h5`. Ctrl-C stops the run before its next step (KeyboardInterrupt).
    """
    cb, bar = _progress(progress, f"{model.kind} seed {seed}")
    try:
        native = _native.run(
            model, seed, run_index, trials, shadow, record_spikes, record_synapses, synapse_trials, cb
        )
    finally:
        if bar is not None:
            bar.close()
    return Run(native)


def read_run(path: str | Path) -> Run:
    """Read an existing run file (`spikenav run --out`, an experiment's runs/*.h5) into a `Run`."""
    return Run(_native.read_run(str(path)))


def _read_h5_group(g) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in g.items():
        if hasattr(v, "items"):
            out[k] = _read_h5_group(v)
        else:
            a = v[()]
            if a.dtype.kind == "O":
                a = np.array([x.decode() if isinstance(x, bytes) else x for x in a.ravel()]).reshape(a.shape)
            out[k] = a
    return out


class ExperimentResult:
    """An experiment's summary (`out/summary.h5`) as arrays.

    runs    dict of per-run columns in plan order (model, point_label, seed, latency runs×trials,
            final_map_error_deg, trials_to_criterion, param/KEY, ...)
    groups  dict of per-(model, point) columns (mean_latency groups×blocks, criterion_mean, ...)
    table   the table `spikenav experiment` prints
    Methods: runs_frame(), groups_frame() (pandas DataFrames, when pandas is installed).
    """

    def __init__(self, info: dict[str, Any]):
        import h5py  # noqa: PLC0415

        self.info = info
        self.out = Path(info["summary_path"]).parent
        self.table: str = info.get("table", "")
        with h5py.File(info["summary_path"], "r") as f:
            self.runs = _read_h5_group(f["runs"])
            self.groups = _read_h5_group(f["groups"])

    @staticmethod
    def _frame(cols: dict[str, Any]):
        import pandas as pd  # noqa: PLC0415

        flat = {}
        for k, v in cols.items():
            if isinstance(v, dict):
                flat.update({f"{k}.{kk}": vv for kk, vv in v.items()})
            elif isinstance(v, np.ndarray) and v.ndim == 1:
                flat[k] = v
            elif isinstance(v, np.ndarray) and v.ndim == 2:
                flat[k] = list(v)
        n = max(len(v) for v in flat.values())
        return pd.DataFrame({k: v for k, v in flat.items() if len(v) == n})

    def runs_frame(self):
        """One row per run (pandas)."""
        return self._frame(self.runs)

    def groups_frame(self):
        """One row per (model, point) (pandas)."""
        return self._frame(self.groups)

    def __repr__(self) -> str:
        return self.table


def _axes(axes: dict[str, Sequence[Any]]) -> list[tuple[str, list[str]]]:
    """Each axis as its key and its values as TOML literals (what `--axis KEY=V1,V2` holds)."""
    out = []
    for key, values in axes.items():
        if isinstance(values, (str, bytes)) or not isinstance(values, Iterable):
            raise TypeError(f"axes[{key!r}] = {values!r}: expected a list of values")
        try:
            out.append((key, [_toml_value(v) for v in values]))
        except TypeError as e:
            raise TypeError(f"axes[{key!r}]: {e}") from None
    return out


def experiment(
    path: str | Path,
    out: str | Path,
    jobs: int = 2,
    resume: bool = False,
    seeds: int | None = None,
    trials: int | None = None,
    models: Iterable[str] = (),
    axes: dict[str, Sequence[Any]] | None = None,
    progress: bool | Callable[[int, int], Any] = True,
) -> ExperimentResult:
    """Run an experiment file (experiments/*.toml) into the folder `out`, as
    `spikenav experiment PATH --out OUT --jobs JOBS`; returns its summary as arrays
    (`ExperimentResult`; `.runs_frame()` / `.groups_frame()` as pandas DataFrames). The results
    do not depend on `jobs`. Ctrl-C stops the runs in flight (their files keep a temporary name).

    `axes={"learning.tau_c_ms": [100, 448]}` adds axes to the experiment's, as
    `--axis learning.tau_c_ms=100,448` does (the same library call; a model file in place of
    the experiment file is a one-model sweep). A key no model has, or a value out of its range,
    raises `ModelError` naming the key.
    """
    cb, bar = _progress(progress, Path(path).stem)
    try:
        info = _native.experiment(
            str(path), str(out), jobs, resume, seeds, trials, list(models), _axes(axes or {}), cb
        )
    finally:
        if bar is not None:
            bar.close()
    return ExperimentResult(info)


def protocol(path: str | Path, out: str | Path | None = None, **overrides: Any) -> dict[str, Any]:
    """Run a trace-lab protocol (protocols/*.toml), as `spikenav protocol PATH [--out] [--set]`.

    Returns {"name", "sweep_key", "sweep_values", "variants": [{"name", "traces": [{time_ms, x,
    y, e, c, d, w, delta_w}, one per sweep value]}]} with numpy arrays; `out` also writes the HDF5
    file the command line writes.
    """
    return _native.protocol(str(path), _assignments(overrides), None if out is None else str(out))


def validate(
    quick: bool = True,
    model: str | Path = "models/spiking.toml",
    out: str | Path | None = None,
    verbose: bool = True,
    **overrides: Any,
) -> dict[str, Any]:
    """Validate the spiking model against the rate model (V1–V5), as `spikenav validate
    [--quick]`. Returns {"passed", "table", "figures": [{key, label, value, tolerance, passes}]}.
    """
    stage = (lambda s: print(s, file=sys.stderr)) if verbose else None
    return _native.validate(str(model), _assignments(overrides), quick, None if out is None else str(out), stage)


def to_neo(run: Run | str | Path, population: str, trial: int | None = None):
    """Neo `SpikeTrain`s of one population of a spiking run, one per cell in node-id order
    (annotated with `population`, `node_id`, `trial` and the cell's preferred direction or place
    field), over trial `trial`'s window (or the whole run): the form Elephant and the other Neo
    tools take. `run` is a `Run` or a run-file path."""
    from . import io  # noqa: PLC0415

    if isinstance(run, Run):
        return io.neo_spiketrains(run.as_io_dict(), population, trial)
    return io.neo_spiketrains(run, population, trial)
