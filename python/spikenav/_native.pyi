"""Type stubs of the compiled module (bindings/python/src/lib.rs). Use the wrappers in
`spikenav` (`spikenav.run`, ...), which add defaults, argument checks, docstrings and a progress
display. Progress callables here take (stage, done, total)."""

from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np

class ModelError(ValueError):
    """A model, experiment or protocol was refused; the message is the command line's."""

    field: str | None
    value: str | None
    allowed: str | None

__version__: str

class Model:
    @property
    def kind(self) -> str: ...
    @property
    def source(self) -> str | None: ...
    def to_toml(self) -> str: ...

class RunResult:
    def datasets(self) -> dict[str, np.ndarray]: ...
    def attrs(self) -> dict[str, Any]: ...
    def spikes(self, population_name: str, trial: int | None = None) -> tuple[np.ndarray, np.ndarray]: ...
    def trial_window_ms(self, trial: int) -> tuple[float, float] | None: ...
    def save(self, path: str | Path, force: bool) -> str: ...

def load_model(path: str | Path, overrides: list[str]) -> Model: ...
def model_from_toml(text: str, overrides: list[str]) -> Model: ...
def cli_main(argv: list[str]) -> int: ...
def run(
    model: Model,
    seed: int,
    run_index: int,
    trials: int,
    shadow: bool,
    record_spikes: Sequence[int] | str | None,
    record_synapses: str | None,
    synapse_trials: str | None,
    progress: Callable[[int, int, int], Any] | None,
) -> RunResult: ...
def read_run(path: str | Path) -> RunResult: ...
def experiment(
    path: str | Path,
    out: str | Path,
    jobs: int,
    resume: bool,
    seeds: int | None,
    trials: int | None,
    models: list[str],
    axes: list[tuple[str, list[str]]],
    progress: Callable[[int, int, int], Any] | None,
) -> dict[str, Any]: ...
def protocol(path: str | Path, overrides: list[str], out: str | Path | None, force: bool) -> dict[str, Any]: ...
def validate(
    model: str | Path,
    overrides: list[str],
    quick: bool,
    out: str | Path | None,
    force: bool,
    stage: Callable[[str], Any] | None,
) -> dict[str, Any]: ...
