"""Progress display of the long calls: one bar (or line) per named stage.

With tqdm installed, `tqdm.auto` (a widget in a notebook when ipywidgets is there, a text bar
in a terminal). Without a bar that can redraw itself in place (no tqdm, or a notebook without
ipywidgets, or stderr not a terminal) one line when a stage starts and one when it ends, never
a flood of `\\r` updates. `progress=False` shows nothing; a callable gets (done, total).
"""

from __future__ import annotations

import sys
import time
from typing import Any, Callable, Sequence


def _in_notebook() -> bool:
    """Running in a Jupyter kernel (not merely with ipykernel imported)."""
    ipython = sys.modules.get("IPython")
    shell = ipython.get_ipython() if ipython is not None and hasattr(ipython, "get_ipython") else None
    return type(shell).__name__ == "ZMQInteractiveShell"


def _tqdm():
    """`tqdm.auto.tqdm` when it can draw in place here, else None."""
    try:
        if _in_notebook():
            import ipywidgets  # noqa: F401, PLC0415
        from tqdm.auto import tqdm  # noqa: PLC0415
    except ImportError:
        return None
    if not _in_notebook() and not sys.stderr.isatty():
        return None
    return tqdm


class Stages:
    """A display called as (stage, done, total): stage i is named `names[i]` (the last name
    repeats). `unit` names what `done` counts."""

    def __init__(self, names: Sequence[str], unit: str = "trial"):
        self.names, self.unit = list(names), unit
        self.stage: int | None = None
        self.bar: Any = None
        self.total = 0
        self.done = 0
        self.t0 = time.monotonic()
        self._tqdm = _tqdm()

    def _name(self, stage: int) -> str:
        return self.names[min(stage, len(self.names) - 1)] if self.names else f"stage {stage + 1}"

    def __call__(self, stage: int, done: int, total: int) -> None:
        if stage != self.stage:
            self._end()
            self.stage, self.total, self.t0 = stage, total, time.monotonic()
            if self._tqdm is not None:
                self.bar = self._tqdm(total=total, desc=self._name(stage), unit=self.unit, leave=True)
            else:
                print(f"{self._name(stage)}: {total} {self.unit}s …", file=sys.stderr, flush=True)
        self.done = done
        if self.bar is not None:
            self.bar.n = done
            self.bar.refresh()

    def _end(self) -> None:
        if self.stage is None:
            return
        if self.bar is not None:
            self.bar.close()
            self.bar = None
        else:
            print(f"{self._name(self.stage)}: {self.done}/{self.total} {self.unit}s in "
                  f"{time.monotonic() - self.t0:.1f} s", file=sys.stderr, flush=True)

    def close(self) -> None:
        self._end()
        self.stage = None


def display(progress: bool | Callable[[int, int], Any], names: Sequence[str]):
    """(the native callback `(stage, done, total)` or None, the display to close or None)."""
    if callable(progress):
        return (lambda stage, done, total: progress(done, total)), None
    if not isinstance(progress, bool):
        raise TypeError(f"progress={progress!r}: expected True, False or a callable(done, total)")
    if progress:
        d = Stages(names)
        return d, d
    return None, None
