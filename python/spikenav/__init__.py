"""spikenav from Python: run the Strösslin & Gerstner (2003) navigation model (rate and
spiking) and get numpy arrays and pandas frames back.

    import spikenav
    model = spikenav.load_model("spiking", learning={"tau_c_ms": 1000})
    r = spikenav.run(model, seed=1, trials=50, record_spikes=[1, 50])
    r.latency                      # steps to the goal per trial
    r.trials_frame()               # one row per trial (pandas)
    t, ids = r.spikes("action_cells", trial=50)
    r.save("results/run.h5")       # the run file `spikenav run` writes

Models, experiments and protocols ship inside the package: `spikenav.models()`,
`spikenav.experiments()`, `spikenav.protocols()` list them, and every call takes a name
(`"spiking"`, `"fig2"`, `"window"`) or a path. Every call goes through the Rust library's API
(`spikenav::api`), the same code the `spikenav` command runs, so the same model, seed and
options give bit-identical results either way. Rust runs on a worker thread with the GIL
released; Ctrl-C stops a call within a fraction of a second (KeyboardInterrupt). Wrong
arguments raise TypeError or ValueError naming the argument and its allowed range; a missing
file FileNotFoundError; a refused model parameter `ModelError` (a ValueError).
"""

from __future__ import annotations

import os as _os
import tomllib as _tomllib
from importlib import metadata as _metadata
from pathlib import Path
from typing import Any, Callable, Iterable, Mapping, Sequence

from . import _args, _native, _progress
from ._model import Model, as_model as _as_model, assignments as _assignments, load_model, resolve as _resolve
from ._model import shipped as _shipped, toml_value as _toml_value
from ._native import ModelError
from ._results import POPULATIONS, ExperimentResult, Run, summary_path as _summary_path

try:
    __version__: str = _metadata.version("spikenav")
except _metadata.PackageNotFoundError:  # pragma: no cover - a build not installed by pip
    __version__ = _native.__version__

__all__ = [
    "__version__",
    "POPULATIONS",
    "ModelError",
    "Model",
    "Run",
    "ExperimentResult",
    "load_model",
    "models",
    "experiments",
    "protocols",
    "run",
    "read_run",
    "experiment",
    "read_experiment",
    "protocol",
    "validate",
    "to_neo",
]


def models() -> list[str]:
    """Names of the model files shipped in the package (`load_model(name)`)."""
    return _shipped("model")


def experiments() -> list[str]:
    """Names of the experiment files shipped in the package (`experiment(name, out=...)`)."""
    return _shipped("experiment")


def protocols() -> list[str]:
    """Names of the trace-lab protocol files shipped in the package (`protocol(name)`)."""
    return _shipped("protocol")


def _cores() -> int:
    try:
        return len(_os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return _os.cpu_count() or 1


def run(
    model: Model | str | Path,
    seed: int = 1,
    trials: int = 50,
    shadow: bool = False,
    record_spikes: Sequence[int] | str | None = None,
    record_synapses: str | None = None,
    synapse_trials: Sequence[int] | str | None = None,
    run_index: int = 0,
    progress: bool | Callable[[int, int], Any] = True,
) -> Run:
    """Run one agent; returns a `Run` whose fields are numpy arrays.

    model           a `Model` from `load_model`, or a model name or path ("spiking")
    seed, run_index name the run's random streams (0 ≤ seed < 2**64)
    trials          number of trials (≥ 1)
    shadow          run the rate model alongside the spiking agent (spiking models; `shadow/*`)
    record_spikes   trials whose spikes are recorded, e.g. [1, 10, 50], or "all" (spiking, brzosko2017)
    record_synapses synapse monitors, e.g. "strongest:8,field" or "3:120" (spiking; `synapses/*`)
    synapse_trials  trials the monitors record, e.g. [1, 10] (default all)
    progress        True: a progress bar; False: none; or a callable(done, total)

    `spikenav.run(m, seed=1, trials=50, shadow=True, record_spikes=[1, 50]).save("r.h5")` writes
    the same file as `spikenav run MODEL --seed 1 --trials 50 --shadow --record-spikes 1,50
    --out r.h5`. Ctrl-C stops the run before its next step (KeyboardInterrupt).
    """
    m = _as_model(model)
    seed = _args.integer("seed", seed, 0, 2**64 - 1)
    run_index = _args.integer("run_index", run_index, 0, 2**64 - 1)
    trials = _args.integer("trials", trials, 1)
    shadow = _args.flag("shadow", shadow)
    if shadow and m.kind != "spiking":
        raise ValueError(f"shadow=True runs the rate model alongside a spiking model; this model is a {m.kind} model")
    spikes = _args.trial_list("record_spikes", record_spikes, trials)
    if spikes is not None and m.kind == "rate":
        raise ValueError("record_spikes: a rate model has no spikes")
    if record_synapses is not None and not isinstance(record_synapses, str):
        raise TypeError(f"record_synapses={_args.short(record_synapses)}: expected a string like \"strongest:8,field\"")
    syn = _args.trial_list("synapse_trials", synapse_trials, trials)
    if syn is not None and record_synapses is None and m.get("recording.synapses") is None:
        raise ValueError("synapse_trials: no synapse monitors to record (give record_synapses=...)")
    syn_text = None if syn is None else (syn if isinstance(syn, str) else ",".join(map(str, syn)))
    cb, bar = _progress.display(progress, [f"{m.kind} seed {seed}"])
    try:
        native = _args.translated(_native.run)(
            m._native, seed, run_index, trials, shadow, spikes, record_synapses, syn_text, cb
        )
    finally:
        if bar is not None:
            bar.close()
    return Run(native)


def read_run(path: str | Path) -> Run:
    """Read an existing run file (`spikenav run --out`, an experiment's runs/*.h5) into a `Run`."""
    p = _args.path("path", path)
    if not p.is_file():
        raise FileNotFoundError(f"path={_args.short(str(path))}: no such run file")
    return Run(_args.translated(_native.read_run)(str(p)))


def read_experiment(path: str | Path) -> ExperimentResult:
    """The summary of an experiment folder (or of a summary.h5) as an `ExperimentResult`: the
    folder's `summary.h5`, or `report/summary.h5` for a tuned experiment."""
    return ExperimentResult(_summary_path(path))


def _axes(axes: Mapping[str, Iterable[Any]]) -> list[tuple[str, list[str]]]:
    """Each axis as its key and its values as TOML literals (what `--axis KEY=V1,V2` holds).
    Values are a list, a tuple, a `range` or a numpy array; nested dicts name keys as overrides
    do (`{"learning": {"gamma": [0.9]}}`)."""
    if not isinstance(axes, Mapping):
        raise TypeError(f"axes={_args.short(axes)}: expected a dict of key: list of values")
    out = []
    for key, values in _flatten_axes(axes).items():
        if isinstance(values, (str, bytes)) or not isinstance(values, Iterable):
            raise TypeError(f"axes[{key!r}] = {_args.short(values)}: expected a list of values")
        values = list(values.tolist() if hasattr(values, "tolist") else values)
        if not values:
            raise ValueError(f"axes[{key!r}] = []: an axis needs at least one value")
        try:
            out.append((key, [_toml_value(v) for v in values]))
        except TypeError as e:
            raise TypeError(f"axes[{key!r}]: {e}") from None
    return out


def _flatten_axes(d: Mapping[str, Any]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in d.items():
        if isinstance(v, Mapping):
            out.update({f"{k}.{kk}": vv for kk, vv in _flatten_axes(v).items()})
        else:
            out[k] = v
    return out


def _stage_names(path: Path, name: str) -> list[str]:
    """The progress stages of an experiment file: a tuned one (`[tune]`) has two."""
    try:
        doc = _tomllib.loads(path.read_text())
    except (OSError, _tomllib.TOMLDecodeError, UnicodeDecodeError):
        return [name]
    tune = doc.get("tune")
    if isinstance(tune, dict) and "stage" not in tune:
        return [f"{name}: selection runs (tuning η)", f"{name}: report runs"]
    return [name]


def experiment(
    path: str | Path,
    out: str | Path,
    jobs: int | None = None,
    resume: bool = False,
    seeds: int | None = None,
    trials: int | None = None,
    models: Iterable[str] = (),
    axes: Mapping[str, Iterable[Any]] | None = None,
    progress: bool | Callable[[int, int], Any] = True,
) -> ExperimentResult:
    """Run an experiment (a name such as "fig2", see `spikenav.experiments()`, or a path to
    experiments/*.toml; a model name or file is a one-model sweep over `axes`) into the folder `out`, as `spikenav experiment PATH --out OUT`; returns
    its summary (`ExperimentResult`: `.runs_frame()`, `.groups_frame()`, `.blocks_frame()`).

    jobs     runs in parallel (default: every core this process may use); the results do not
             depend on it
    resume   continue in an existing folder: only the missing runs are run
    seeds, trials, models   fewer replicates, trials per run, or only these models (by name)
    axes     `{"learning.tau_c_ms": [100, 448]}` adds axes to the experiment's, as `--axis`
             does (a model file in place of the experiment file is a one-model sweep); values
             may be a list, a range or a numpy array
    progress True: one bar per stage (a tuned experiment has a selection and a report stage);
             False: nothing; or a callable(done, total)

    Ctrl-C stops the runs in flight within a second: their files keep a temporary name and
    `resume=True` later runs only what is missing. A key no model has, or a value out of its
    range, raises `ModelError` naming the key.
    """
    try:
        p = _resolve("experiment", path)
    except FileNotFoundError:
        try:
            p = _resolve("model", path)  # a model file is a one-model sweep
        except FileNotFoundError:
            raise FileNotFoundError(f"path={_args.short(str(path))}: no such experiment or model file, and no "
                                    f"shipped one of that name (experiments: {', '.join(experiments())}; "
                                    f"models: {', '.join(models())})") from None
    out_p = _args.path("out", out)
    jobs = _cores() if jobs is None else _args.integer("jobs", jobs, 1)
    resume = _args.flag("resume", resume)
    seeds = _args.integer("seeds", seeds, 1, allow_none=True)
    trials = _args.integer("trials", trials, 1, allow_none=True)
    if isinstance(models, str):
        models = [models]
    models = list(models)
    if not all(isinstance(m, str) for m in models):
        raise TypeError(f"models={_args.short(models)}: expected model names (strings)")
    ax = _axes(axes or {})
    cb, bar = _progress.display(progress, _stage_names(p, p.stem))
    try:
        info = _args.translated(_native.experiment)(
            str(p), str(out_p), jobs, resume, seeds, trials, models, ax, cb
        )
    finally:
        if bar is not None:
            bar.close()
    if "summary_path" not in info:
        raise RuntimeError(f"experiment {p}: no summary was written (an incomplete tuned selection?)")
    return ExperimentResult(info["summary_path"], info.get("table", ""))


def protocol(
    path: str | Path,
    /,
    out: str | Path | None = None,
    overrides: Mapping[str, Any] | None = None,
    force: bool = False,
    **more: Any,
) -> dict[str, Any]:
    """Run a trace-lab protocol (a name such as "window", see `spikenav.protocols()`, or a path
    to protocols/*.toml), as `spikenav protocol PATH [--out] [--set]`; overrides as in
    `load_model`.

    Returns {"name", "sweep_key", "sweep_values", "variants": [{"name", "traces": [{time_ms, x,
    y, e, c, d, w, delta_w}, one per sweep value]}]} with numpy arrays; `out` also writes the HDF5
    file the command line writes: an existing `out` raises FileExistsError before any work unless
    `force=True` (`--force`). Ctrl-C raises KeyboardInterrupt within a second.
    """
    p = _resolve("protocol", path)
    out_s = None if out is None else str(_args.path("out", out))
    force = _args.flag("force", force)
    return _args.translated(_native.protocol)(str(p), _assignments({**(overrides or {}), **more}), out_s, force)


def validate(
    quick: bool = True,
    model: str | Path = "spiking",
    out: str | Path | None = None,
    progress: bool = True,
    overrides: Mapping[str, Any] | None = None,
    force: bool = False,
    **more: Any,
) -> dict[str, Any]:
    """Validate the spiking model against the rate model (V1–V5), as `spikenav validate
    [--quick]`; `model` a name or path, overrides as in `load_model`. Returns {"passed",
    "table", "figures": [{key, label, value, tolerance, passes}]}. `progress` prints each stage
    as it starts. An existing `out` raises FileExistsError before any work unless `force=True`
    (`--force`). Ctrl-C raises KeyboardInterrupt within a second.
    """
    quick = _args.flag("quick", quick)
    force = _args.flag("force", force)
    p = _resolve("model", model, "model")
    sets = _assignments({**(overrides or {}), **more})
    m = _args.translated(_native.load_model)(str(p), sets)
    if m.kind != "spiking":
        raise ValueError(f"model={_args.short(str(model))}: validate needs a spiking model (model.kind = \"spiking\")")
    out_s = None if out is None else str(_args.path("out", out))
    if not isinstance(progress, bool):
        raise TypeError(f"progress={_args.short(progress)}: expected True or False")
    import sys  # noqa: PLC0415

    stage = (lambda s: print(s, file=sys.stderr, flush=True)) if progress else None
    return _args.translated(_native.validate)(str(p), sets, quick, out_s, force, stage)


def to_neo(run: Run | str | Path, population: str, trial: int | None = None):
    """Neo `SpikeTrain`s of one population of a spiking run, one per cell in node-id order
    (annotated with `population`, `node_id`, `trial` and the cell's preferred direction or place
    field), over trial `trial`'s window (or the whole run): the form Elephant and the other Neo
    tools take. `run` is a `Run` or a run-file path. A trial whose spikes were not recorded
    raises ValueError naming the trials that were."""
    if isinstance(run, Run):
        return run.to_neo(population, trial)
    from . import io  # noqa: PLC0415

    return io.neo_spiketrains(_args.path("run", run), population, trial)


def __dir__() -> list[str]:
    return sorted(__all__ + ["io"])
