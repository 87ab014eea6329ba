"""Argument checks and error text in Python's terms.

The library's messages are the command line's (`--trials 0 is out of range`); a Python caller
passed `trials=0`. Each public call checks its arguments here first (TypeError for a wrong type,
ValueError for a value out of range, naming the argument and the allowed range) and rewrites
the library's `--flags` in the errors that still come through (`pythonic`).
"""

from __future__ import annotations

import functools
import math
import numbers
import re
from pathlib import Path
from typing import Any, Callable, Iterable

#: Longest piece of a user's input an error message repeats.
MAX_ECHO = 80
#: Longest error message (a megabyte of bad input must not come back as a megabyte of error).
MAX_MESSAGE = 2000

#: Command-line flags and the argument of the Python call that stands for them.
_FLAGS = {
    "--trials": "trials",
    "--seeds": "seeds",
    "--seed": "seed",
    "--run-index": "run_index",
    "--jobs": "jobs",
    "--record-spikes": "record_spikes",
    "--record-synapses": "record_synapses",
    "--synapse-trials": "synapse_trials",
    "--axis": "axes",
    "--model": "models",
    "--out": "out",
    "--set": "an override",
}
#: Switches: `--shadow` is `shadow=True`.
_SWITCHES = {"--shadow": "shadow=True", "--resume": "resume=True", "--force": "force=True", "--quick": "quick=True"}


def short(value: Any, raw: bool = False) -> str:
    """A user's input as an error message repeats it: its repr (the text itself with `raw`),
    at most MAX_ECHO characters, saying how long it was."""
    s = value if raw and isinstance(value, str) else repr(value)
    return s if len(s) <= MAX_ECHO else f"{s[:MAX_ECHO]}… ({len(s)} characters)"


def pythonic(message: str) -> str:
    """A library message in Python's terms: `--trials 0` → `trials=0`, `--shadow` →
    `shadow=True`, long runs of input cut to MAX_ECHO characters."""
    for flag, name in _FLAGS.items():
        if name.startswith("an "):
            message = re.sub(rf"{re.escape(flag)}(?![\w-])[ =]?", "", message)
            continue
        message = re.sub(rf"{re.escape(flag)}(?![\w-])[ =](?=[^\s-])", f"{name}=", message)
        message = re.sub(rf"{re.escape(flag)}(?![\w-])", f"`{name}`", message)
    for flag, text in _SWITCHES.items():
        message = re.sub(rf"{re.escape(flag)}(?![\w-])", text, message)
    message = re.sub(r"\S{%d,}" % (MAX_ECHO + 40), lambda m: short(m.group(0), raw=True), message)
    return message if len(message) <= MAX_MESSAGE else message[:MAX_MESSAGE] + f"… ({len(message)} characters)"


def translated(fn: Callable) -> Callable:
    """Re-raise the library's errors of `fn` with their text in Python's terms (same type, same
    attributes: a ModelError keeps `.field`, `.value`, `.allowed`)."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        try:
            return fn(*args, **kwargs)
        except (ValueError, RuntimeError, OSError) as e:
            if e.args and isinstance(e.args[0], str):
                new = pythonic(e.args[0])
                if new != e.args[0]:
                    e.args = (new, *e.args[1:])
            raise

    return wrapper


def integer(name: str, value: Any, lo: int, hi: int | None = None, allow_none: bool = False) -> int | None:
    """`value` as an int in [lo, hi], else TypeError/ValueError naming `name=value` and the range."""
    if value is None and allow_none:
        return None
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        if isinstance(value, numbers.Real) and float(value).is_integer() and math.isfinite(float(value)):
            value = int(value)
        else:
            raise TypeError(f"{name}={short(value)}: expected an integer")
    value = int(value)
    if value < lo or (hi is not None and value > hi):
        allowed = f"{lo} ≤ {name} ≤ {hi}" if hi is not None else f"{name} ≥ {lo}"
        raise ValueError(f"{name}={value} is out of range: allowed {allowed}")
    return value


def flag(name: str, value: Any) -> bool:
    if not isinstance(value, bool):
        raise TypeError(f"{name}={short(value)}: expected True or False")
    return value


def path(name: str, value: Any) -> Path:
    """A path argument: str or os.PathLike (not None, which would name a file `None`)."""
    if isinstance(value, (str, Path)) or hasattr(value, "__fspath__"):
        p = Path(value)
        if str(p) in ("", "."):
            raise ValueError(f"{name}={short(str(value))}: expected a file name")
        return p
    raise TypeError(f"{name}={short(value)}: expected a path (str or pathlib.Path)")


def trial_list(name: str, value: Any, trials: int) -> list[int] | str | None:
    """None, "all", "1,10" or an iterable of trial numbers, each within 1..trials."""
    if value is None:
        return None
    if isinstance(value, str):
        if value.strip() == "all":
            return "all"
        try:
            items: Iterable[Any] = [int(s) for s in value.split(",") if s.strip()]
        except ValueError:
            raise ValueError(f"{name}={short(value)}: expected trial numbers like [1, 10] or \"all\"") from None
    elif isinstance(value, numbers.Integral) and not isinstance(value, bool):
        items = [value]
    else:
        try:
            items = list(value)
        except TypeError:
            raise TypeError(f"{name}={short(value)}: expected a list of trial numbers or \"all\"") from None
    out = []
    for t in items:
        if isinstance(t, bool) or not isinstance(t, numbers.Integral):
            raise TypeError(f"{name}={short(value)}: {short(t)} is not a trial number (an integer from 1)")
        out.append(int(t))
    beyond = [t for t in out if not 1 <= t <= trials]
    if beyond:
        raise ValueError(
            f"{name}={short(out)}: trial {beyond[0]} is out of range: allowed 1 ≤ trial ≤ {trials} (trials={trials})"
        )
    return out
