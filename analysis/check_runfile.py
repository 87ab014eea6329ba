#!/usr/bin/env python3
"""Check a spikenav run file against its contract (docs/model.md §6, `src/record/schema.rs`), with h5py.

    check_runfile.py RUN.h5 [RUN.h5 ...] [--quiet]

Checked (every violation is listed; exit status 1 if there is any, 2 if a file cannot be read):

- root attributes: `spikenav_version` (string), `model` (TOML text with `[model] kind`), `seed`
  and `run_index` (integers), `magic` (uint32 = 0x0A7A), `version` (integer array [0, 1]);
- `/task` attributes `arena_cm, goal_x_cm, goal_y_cm, goal_radius_cm, step_cm` (numbers);
- `/trials/{trial, latency, censored, start_cm, optimal_latency, wall_hits}`: all n long,
  `censored` boolean, `start_cm` n×2, trial numbers increasing;
- `/steps/{trial, position_cm, action_rad, greedy_rad, epsilon, reward, delta}` and every other
  dataset directly in `/steps`: all m long, `position_cm` m×2, m = Σ latency, and the steps of
  each trial number as many as its latency; for `kind = "spiking"` also the theta-phase times
  `/steps/{eval_start_ms, generalisation_start_ms, cycle_end_ms}` (float, ms, on the clock of
  the spike timestamps), ordered within each step and across steps;
- `/weights/final`: N_AC × N_PC with N_AC = `action_cells.n_ac` and N_PC = `place_cells.n_per_side`²
  of the model TOML;
- `/navigation_map/{x_cm, y_cm, angle_rad}` (equal length, 1-D) and `/navigation_map/trial_K`
  for every `recording.map_trials` entry K ≤ n;
- `/spikes/{place_cells, action_cells}` (required for `kind = "spiking"`): `timestamps` float64
  with attribute `units` = "ms", `node_ids` uint64 of the same length and below the population
  size, and the group attribute `sorting` an HDF5 enum {none = 0, by_id = 1, by_time = 2};
  with `by_time` the timestamps are non-decreasing (`by_id`: node ids non-decreasing).
"""

from __future__ import annotations

import argparse
import sys
import tomllib
from pathlib import Path

import h5py
import numpy as np

from spikenav.io import LayoutError, attr_str, open_h5  # noqa: E402

SONATA_SORTING = {"none": 0, "by_id": 1, "by_time": 2}
TRIAL_NAMES = ["trial", "latency", "censored", "start_cm", "optimal_latency", "wall_hits"]
STEP_NAMES = ["trial", "position_cm", "action_rad", "greedy_rad", "epsilon", "reward", "delta"]
PHASE_NAMES = ["eval_start_ms", "generalisation_start_ms", "cycle_end_ms"]
TASK_ATTRS = ["arena_cm", "goal_x_cm", "goal_y_cm", "goal_radius_cm", "step_cm"]
CHUNK = 1 << 20


class Checker:
    def __init__(self, f: h5py.File):
        self.f = f
        self.errors: list[str] = []
        self.notes: list[str] = []

    def err(self, msg: str) -> None:
        self.errors.append(msg)

    def dataset(self, path: str, ndim: int | None = None, cols: int | None = None, kind: str | None = None):
        """The dataset at `path` if it exists with the given rank / columns / dtype kind."""
        if path not in self.f:
            self.err(f"{path}: missing")
            return None
        d = self.f[path]
        if not isinstance(d, h5py.Dataset):
            self.err(f"{path}: is a group, expected a dataset")
            return None
        if ndim is not None and d.ndim != ndim:
            self.err(f"{path}: shape {d.shape}, expected {ndim}-D")
            return None
        if cols is not None and d.shape[1] != cols:
            self.err(f"{path}: shape {d.shape}, expected n×{cols}")
        if kind is not None and d.dtype.kind not in kind:
            self.err(f"{path}: dtype {d.dtype}, expected {describe_kind(kind)}")
        return d

    def length(self, path: str, d, n: int, what: str) -> None:
        if d is not None and d.shape[0] != n:
            self.err(f"{path}: {d.shape[0]} rows, expected {n} ({what})")

    # -----------------------------------------------------------------------------------------

    def root(self) -> dict | None:
        a = self.f.attrs
        for name in ("spikenav_version", "model", "seed", "run_index", "magic", "version"):
            if name not in a:
                self.err(f"root attribute {name!r}: missing")
        cfg = None
        if "model" in a:
            try:
                cfg = tomllib.loads(attr_str(a["model"]))
            except (tomllib.TOMLDecodeError, UnicodeDecodeError) as e:
                self.err(f"root attribute 'model': not TOML ({e})")
            if cfg is not None and not isinstance(cfg.get("model", {}).get("kind"), str):
                self.err("root attribute 'model': no [model] kind")
        if "spikenav_version" in a and not isinstance(a["spikenav_version"], (str, bytes)):
            self.err(f"root attribute 'spikenav_version': {type(a['spikenav_version']).__name__}, expected a string")
        for name in ("seed", "run_index"):
            if name in a and np.asarray(a[name]).dtype.kind not in "iu":
                self.err(f"root attribute {name!r}: dtype {np.asarray(a[name]).dtype}, expected an integer")
        if "magic" in a:
            m = np.asarray(a["magic"])
            if m.dtype != np.uint32 or m.shape not in ((), (1,)) or int(m.ravel()[0]) != 0x0A7A:
                self.err(f"root attribute 'magic': {m!r} ({m.dtype}), expected uint32 0x0A7A")
        if "version" in a:
            v = np.asarray(a["version"])
            if v.dtype.kind not in "iu" or v.tolist() != [0, 1]:
                self.err(f"root attribute 'version': {v.tolist()!r} ({v.dtype}), expected integers [0, 1]")
        if "task" not in self.f:
            self.err("/task: missing")
        else:
            t = self.f["task"].attrs
            for name in TASK_ATTRS:
                if name not in t:
                    self.err(f"/task attribute {name!r}: missing")
                elif np.asarray(t[name]).dtype.kind not in "fiu":
                    self.err(f"/task attribute {name!r}: not a number")
        return cfg

    def trials(self) -> tuple[int, np.ndarray | None, np.ndarray | None]:
        ds = {}
        for name in TRIAL_NAMES:
            p = f"/trials/{name}"
            if name == "start_cm":
                ds[name] = self.dataset(p, ndim=2, cols=2, kind="f")
            elif name == "censored":
                ds[name] = self.dataset(p, ndim=1, kind="b")
            else:
                ds[name] = self.dataset(p, ndim=1, kind="iuf")
        n = ds["latency"].shape[0] if ds["latency"] is not None else None
        if n is None:
            return 0, None, None
        if n == 0:
            self.err("/trials/latency: no trials")
        for name, d in ds.items():
            self.length(f"/trials/{name}", d, n, "trials, as /trials/latency")
        trial_no = ds["trial"][()] if ds["trial"] is not None and ds["trial"].shape[0] == n else None
        if trial_no is not None and n > 1 and np.any(np.diff(trial_no.astype(np.int64)) <= 0):
            self.err("/trials/trial: trial numbers not increasing")
        return n, ds["latency"][()], trial_no

    def steps(self, latency, trial_no) -> int:
        ds = {}
        for name in STEP_NAMES:
            p = f"/steps/{name}"
            if name == "position_cm":
                ds[name] = self.dataset(p, ndim=2, cols=2, kind="f")
            else:
                ds[name] = self.dataset(p, ndim=1, kind="iuf")
        ref = ds["trial"] if ds["trial"] is not None else ds["action_rad"]
        if ref is None:
            return 0
        m = ref.shape[0]
        for name, d in ds.items():
            self.length(f"/steps/{name}", d, m, "steps, as /steps/trial")
        if "steps" in self.f:
            for name, d in self.f["steps"].items():
                if isinstance(d, h5py.Dataset) and name not in ds:
                    if d.ndim < 1 or d.shape[0] != m:
                        self.err(f"/steps/{name}: shape {d.shape}, expected {m} rows (one per step)")
        if latency is not None:
            total = int(np.sum(latency))
            if total != m:
                self.err(f"/steps: {m} steps, but the trials' latencies add up to {total}")
            elif ds["trial"] is not None and trial_no is not None:
                st = ds["trial"][()]
                if np.any(np.diff(st.astype(np.int64)) < 0):
                    self.err("/steps/trial: not non-decreasing")
                expected = np.repeat(trial_no, latency.astype(np.int64))
                if not np.array_equal(st, expected):
                    self.err("/steps/trial: does not match /trials/trial repeated by /trials/latency")
        return m

    def phases(self, cfg: dict | None, m: int) -> None:
        """Spiking runs: per-step theta-phase times, ordered within and across steps."""
        if (cfg or {}).get("model", {}).get("kind") != "spiking":
            return
        ds = [self.dataset(f"/steps/{n}", ndim=1, kind="f") for n in PHASE_NAMES]
        if any(d is None or d.shape[0] != m for d in ds):
            return
        ev, gen, end = (d[()] for d in ds)
        if not (np.all(ev <= gen) and np.all(gen <= end)):
            self.err("/steps: expected eval_start_ms ≤ generalisation_start_ms ≤ cycle_end_ms in every step")
        if m > 1 and np.any(ev[1:] < end[:-1]):
            self.err("/steps/eval_start_ms: a step starts before the previous step's cycle_end_ms")

    def weights(self, cfg: dict | None) -> tuple[int | None, int | None]:
        n_ac = n_pc = None
        if cfg is not None:
            try:
                n_ac = int(cfg["action_cells"]["n_ac"])
            except (KeyError, TypeError, ValueError):
                self.err("model TOML: no action_cells.n_ac")
            pc = cfg.get("place_cells", {})
            if "n_per_side" in pc:
                n_pc = int(pc["n_per_side"]) ** 2
            else:
                self.err("model TOML: no place_cells.n_per_side")
        d = self.dataset("/weights/final", ndim=2, kind="f")
        if d is not None and n_ac is not None and n_pc is not None and d.shape != (n_ac, n_pc):
            self.err(f"/weights/final: shape {d.shape}, expected N_AC × N_PC = ({n_ac}, {n_pc})")
        return n_ac, n_pc

    def maps(self, cfg: dict | None, n_trials: int) -> None:
        def one(g: str) -> None:
            xs = [self.dataset(f"{g}/{k}", ndim=1, kind="f") for k in ("x_cm", "y_cm", "angle_rad")]
            lens = {x.shape[0] for x in xs if x is not None}
            if len(lens) > 1:
                self.err(f"{g}: x_cm, y_cm, angle_rad of different lengths {sorted(lens)}")

        one("/navigation_map")
        want = (cfg or {}).get("recording", {}).get("map_trials", [])
        for k in want:
            if isinstance(k, int) and 1 <= k <= n_trials:
                if f"/navigation_map/trial_{k}" not in self.f:
                    self.err(f"/navigation_map/trial_{k}: missing (recording.map_trials has {k})")
        if "navigation_map" in self.f:
            for name, g in self.f["navigation_map"].items():
                if isinstance(g, h5py.Group) and name.startswith("trial_") and name[6:].isdigit():
                    if int(name[6:]) not in want:
                        self.notes.append(f"/navigation_map/{name} not in recording.map_trials")
                    one(f"/navigation_map/{name}")

    def spikes(self, cfg: dict | None, n_ac, n_pc) -> dict:
        kind = (cfg or {}).get("model", {}).get("kind")
        counts = {}
        if "spikes" not in self.f:
            self.err("/spikes: missing")
            return counts
        sizes = {"place_cells": n_pc, "action_cells": n_ac}
        for pop in ("place_cells", "action_cells"):
            g = f"/spikes/{pop}"
            if g not in self.f:
                if kind == "spiking":
                    self.err(f"{g}: missing (model kind is spiking)")
                continue
            ts = self.dataset(f"{g}/timestamps", ndim=1)
            ids = self.dataset(f"{g}/node_ids", ndim=1)
            if ts is None or ids is None:
                continue
            counts[pop] = ts.shape[0]
            if ts.shape != ids.shape:
                self.err(f"{g}: timestamps {ts.shape} and node_ids {ids.shape} differ in length")
                continue
            grp = self.f[g]
            # Names and types (checked even when empty: they are written at creation).
            if ts.dtype != np.float64:
                self.err(f"{g}/timestamps: dtype {ts.dtype}, expected float64")
            if ids.dtype != np.uint64:
                self.err(f"{g}/node_ids: dtype {ids.dtype}, expected uint64")
            units = ts.attrs.get("units")
            if units is None or attr_str(units) != "ms":
                self.err(f"{g}/timestamps: attribute units = {None if units is None else attr_str(units)!r}, expected 'ms'")
            sorting = None
            if "sorting" not in grp.attrs:
                self.err(f"{g}: attribute 'sorting' missing")
            else:
                aid = h5py.h5a.open(grp.id, b"sorting")
                mapping = h5py.check_enum_dtype(aid.dtype)
                if mapping is None:
                    self.err(f"{g}: attribute 'sorting' is {aid.dtype}, expected an HDF5 enum {SONATA_SORTING}")
                elif dict(mapping) != SONATA_SORTING:
                    self.err(f"{g}: attribute 'sorting' enum members {dict(mapping)}, expected {SONATA_SORTING}")
                else:
                    v = int(np.asarray(grp.attrs["sorting"]).item())
                    sorting = {i: k for k, i in SONATA_SORTING.items()}.get(v)
                    if sorting is None:
                        self.err(f"{g}: attribute 'sorting' = {v}, not a member")
                if mapping is not None and np.dtype(aid.dtype).kind not in "iu":
                    self.err(f"{g}: attribute 'sorting' enum base is not an integer")
            n = ts.shape[0]
            if n == 0:
                continue
            size = sizes[pop]
            last_t = -np.inf
            last_id = -1
            for lo in range(0, n, CHUNK):
                t = ts[lo:lo + CHUNK]
                i = ids[lo:lo + CHUNK]
                if not np.all(np.isfinite(t)):
                    self.err(f"{g}/timestamps: non-finite values")
                    break
                if np.any(t < 0):
                    self.err(f"{g}/timestamps: negative times")
                    break
                if size is not None and np.any(i >= size):
                    self.err(f"{g}/node_ids: id {int(i.max())} ≥ population size {size}")
                    break
                if sorting == "by_time" and (t[0] < last_t or np.any(np.diff(t) < 0)):
                    self.err(f"{g}: sorting = by_time but timestamps decrease (near row {lo})")
                    break
                if sorting == "by_id" and (int(i[0]) < last_id or np.any(np.diff(i.astype(np.int64)) < 0)):
                    self.err(f"{g}: sorting = by_id but node_ids decrease (near row {lo})")
                    break
                last_t, last_id = t[-1], int(i[-1])
        return counts


def describe_kind(kind: str) -> str:
    names = {"f": "float", "i": "signed integer", "u": "unsigned integer", "b": "boolean"}
    return " or ".join(names[k] for k in kind)


def check(path: Path) -> tuple[list[str], str]:
    with open_h5(path) as f:
        c = Checker(f)
        cfg = c.root()
        n, latency, trial_no = c.trials()
        m = c.steps(latency, trial_no)
        c.phases(cfg, m)
        n_ac, n_pc = c.weights(cfg)
        c.maps(cfg, n)
        counts = c.spikes(cfg, n_ac, n_pc)
        kind = (cfg or {}).get("model", {}).get("kind", "?")
        spk = ", ".join(f"{k} {v} spikes" for k, v in counts.items()) or "no spikes"
        return c.errors, f"{kind} model, {n} trials, {m} steps, {spk}"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="Check spikenav run files against the run-file contract.")
    ap.add_argument("files", nargs="+", type=Path)
    ap.add_argument("-q", "--quiet", action="store_true", help="print only violations")
    a = ap.parse_args(argv)
    status = 0
    for p in a.files:
        try:
            errors, summary = check(p)
        except (OSError, LayoutError) as e:
            print(f"cannot read: {e}", file=sys.stderr)
            status = max(status, 2)
            continue
        if errors:
            print(f"{p}: {len(errors)} violation(s) of the run-file contract:", file=sys.stderr)
            for e in errors:
                print(f"  - {e}", file=sys.stderr)
            status = max(status, 1)
        elif not a.quiet:
            print(f"{p}: ok ({summary})")
    return status


if __name__ == "__main__":
    raise SystemExit(main())
