"""Models: loading by name or path, overrides as nested dicts or dotted keys, and `Model`, a
read-only mapping of a model's parameters by dotted key."""

from __future__ import annotations

import json
import math
import numbers
import re
import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import Any, Iterator

from . import _native
from ._args import short, translated

#: The model, experiment and protocol files shipped inside the package (`pip install` brings
#: them): `load_model("spiking")`, `experiment("fig2", ...)`, `protocol("window")`.
DATA = Path(__file__).resolve().parent / "data"
_KINDS = {"model": "models", "experiment": "experiments", "protocol": "protocols"}

#: A key is a dotted path of identifiers (`learning.tau_c_ms`); anything else is refused, so an
#: override cannot carry `=`, a newline or a comment that would set other keys.
_KEY = re.compile(r"[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*")


def shipped(kind: str) -> list[str]:
    """The names of the shipped files of `kind` ("model", "experiment", "protocol")."""
    folder = DATA / _KINDS[kind]
    return sorted(p.stem for p in folder.glob("*.toml")) if folder.is_dir() else []


def resolve(kind: str, name_or_path: Any, argument: str = "path") -> Path:
    """A file of `kind` by path (as given, when it exists) or by the name of a shipped file
    (`"spiking"`, `"spiking.toml"`, `"models/spiking.toml"` from any folder)."""
    if not isinstance(name_or_path, (str, Path)) and not hasattr(name_or_path, "__fspath__"):
        raise TypeError(f"{argument}={short(name_or_path)}: expected a {kind} name or a path (str or pathlib.Path)")
    p = Path(name_or_path)
    if p.is_file():
        return p
    folder = DATA / _KINDS[kind]
    parts = p.parts
    if len(parts) == 1 or (len(parts) == 2 and parts[0] == _KINDS[kind]):
        stem = p.name.removesuffix(".toml")
        candidate = folder / f"{stem}.toml"
        if candidate.is_file():
            return candidate
    names = ", ".join(repr(n) for n in shipped(kind)) or "none"
    raise FileNotFoundError(f"{argument}={short(str(name_or_path))}: no such {kind} file, and no shipped {kind} of "
                            f"that name (shipped: {names})")


def toml_value(v: Any) -> str:
    """A Python value as a TOML literal (what `--set key=value` takes). A float with an integral
    value is written as an integer, so `np.linspace(100, 300, 3)` can sweep an integer key."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, numbers.Integral):
        return str(int(v))
    if isinstance(v, numbers.Real):
        x = float(v)
        if math.isnan(x):
            return "nan"
        if math.isinf(x):
            return "inf" if x > 0 else "-inf"
        if x.is_integer() and abs(x) < 2**53:
            return str(int(x))
        return repr(x)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, (list, tuple)) or (hasattr(v, "tolist") and hasattr(v, "ndim")):
        items = v.tolist() if hasattr(v, "tolist") else v
        return "[" + ", ".join(toml_value(x) for x in items) + "]"
    raise TypeError(f"override value {short(v)}: expected a bool, number, string or list")


def flatten(overrides: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """Nested dicts and dotted keys as dotted keys: `learning={"tau_c_ms": 5}` and
    `**{"learning.tau_c_ms": 5}` are the same override."""
    out: dict[str, Any] = {}
    for k, v in overrides.items():
        if not isinstance(k, str) or not _KEY.fullmatch(k):
            raise ValueError(f"override key {short(str(k))}: expected a dotted key of names like learning.tau_c_ms")
        key = f"{prefix}{k}"
        if isinstance(v, Mapping):
            if not v:
                raise ValueError(f"override {key}={{}}: an empty table sets nothing")
            out.update(flatten(v, key + "."))
        else:
            out[key] = v
    return out


def assignments(overrides: Mapping[str, Any]) -> list[str]:
    """The overrides as `key=value` assignments (`--set`)."""
    out = []
    for k, v in flatten(overrides).items():
        try:
            out.append(f"{k}={toml_value(v)}")
        except TypeError as e:
            raise TypeError(f"{k}={short(v)}: {e}") from None
    return out


def _leaves(d: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in d.items():
        if isinstance(v, Mapping):
            out.update(_leaves(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out


class Model(Mapping):
    """A validated model: what `spikenav run MODEL.toml --set …` would run.

    A read-only mapping of its parameters by dotted key, as the model file names them::

        m = spikenav.load_model("spiking", learning={"tau_c_ms": 1000})
        m["learning.tau_c_ms"]     # 1000.0
        m["learning"]              # the whole table, as a dict
        list(m.keys())             # every parameter ("arena.size_cm", ...)
        m.overrides                # what differs from the file: {"learning.tau_c_ms": (448.142, 1000.0)}
        m.with_overrides(**{"learning.eta": 0.5})   # a new model, from the same file

    `kind` is "rate" or "spiking"; `source` the file it was loaded from (None for a model from
    a run file); `to_toml()` the resolved model, as a run file stores it.
    """

    def __init__(self, native: Any, assignments_: list[str] | None = None):
        self._native = native
        self._assignments = list(assignments_ or [])
        self._dict = tomllib.loads(native.to_toml())
        self._flat = _leaves(self._dict)
        self._base: dict[str, Any] | None = None

    @property
    def kind(self) -> str:
        return self._native.kind

    @property
    def source(self) -> Path | None:
        s = self._native.source
        return None if s is None else Path(s)

    def to_toml(self) -> str:
        return self._native.to_toml()

    def to_dict(self) -> dict[str, Any]:
        """The parameters as nested dicts (a copy)."""
        return json.loads(json.dumps(self._dict))

    def __getitem__(self, key: str) -> Any:
        if key in self._flat:
            return self._flat[key]
        node: Any = self._dict
        for part in key.split("."):
            if not isinstance(node, dict) or part not in node:
                raise KeyError(f"{key!r}: no such parameter (m.keys() lists them)")
            node = node[part]
        return json.loads(json.dumps(node))

    def __iter__(self) -> Iterator[str]:
        return iter(self._flat)

    def __len__(self) -> int:
        return len(self._flat)

    def __contains__(self, key: object) -> bool:
        try:
            self[key]  # type: ignore[index]
            return True
        except (KeyError, TypeError):
            return False

    @property
    def overrides(self) -> dict[str, tuple[Any, Any]]:
        """{key: (value in the file, value here)} of the parameters that differ from the model
        file (empty without a file)."""
        if self.source is None:
            return {}
        if self._base is None:
            self._base = _leaves(tomllib.loads(_native.load_model(str(self.source), []).to_toml()))
        keys = list(dict.fromkeys([*self._base, *self._flat]))
        return {k: (self._base.get(k), self._flat.get(k)) for k in keys if self._base.get(k) != self._flat.get(k)}

    def with_overrides(self, overrides: Mapping[str, Any] | None = None, /, **more: Any) -> Model:
        """A new model from the same file with these overrides on top of this model's."""
        if self.source is None:
            return _load_text(self.to_toml(), {**(overrides or {}), **more})
        extra = assignments({**(overrides or {}), **more})
        return _load_path(self.source, self._assignments + extra)

    def __repr__(self) -> str:
        where = ""
        if self.source is not None:
            shipped_ = self.source.resolve().parent.parent == DATA.resolve() or self.source.parent.parent == DATA
            where = f" from the shipped {self.source.parent.name}/{self.source.name}" if shipped_ else f" from {self.source}"
        diff = self.overrides
        if not diff:
            return f"<spikenav.Model {self.kind}{where}>"
        items = ", ".join(f"{k}={new!r} (file: {old!r})" for k, (old, new) in diff.items())
        return f"<spikenav.Model {self.kind}{where}; {items}>"


@translated
def _load_path(path: Path, assigns: list[str]) -> Model:
    return Model(_native.load_model(str(path), assigns), assigns)


@translated
def _load_text(text: str, overrides: Mapping[str, Any]) -> Model:
    return Model(_native.model_from_toml(text, assignments(overrides)))


def load_model(path: str | Path, overrides: Mapping[str, Any] | None = None, /, **more: Any) -> Model:
    """Load a model by name (`"spiking"`, `"rate"`: the files shipped in the package, see
    `spikenav.models()`) or by path (`"models/spiking.toml"`), with overrides.

    Overrides are nested dicts or dotted keys, as a dict or as keywords::

        spikenav.load_model("spiking", learning={"tau_c_ms": 1000})
        spikenav.load_model("spiking", {"learning.tau_c_ms": 1000, "task.max_steps": 200})
        spikenav.load_model("spiking", **{"learning.tau_c_ms": 1000})

    each is `spikenav run models/spiking.toml --set learning.tau_c_ms=1000`: the same parsing,
    the same validation. A refused value raises `ModelError` (a `ValueError`) whose `.field`,
    `.value` and `.allowed` name the field, the refused value and the allowed range; an unknown
    key raises it with `.field` set and `.value` None; a missing file `FileNotFoundError`.
    """
    return _load_path(resolve("model", path), assignments({**(overrides or {}), **more}))


def as_model(model: Any, argument: str = "model") -> Model:
    """A `Model`, or a model name / path loaded as one (`run("spiking")`)."""
    if isinstance(model, Model):
        return model
    if isinstance(model, (str, Path)) or hasattr(model, "__fspath__"):
        return load_model(model)
    raise TypeError(f"{argument}={short(model)}: expected a spikenav.Model (spikenav.load_model) or a model name/path")
