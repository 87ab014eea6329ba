#!/usr/bin/env python3
"""Result tables generated from experiment summaries, kept in the docs as marked blocks.

A generated block in README.md or docs/*.md is its command and its output:

    <!-- generated: tables.py grid docs/results/delay_tau/report.h5 --fixed docs/results/delay_tau/fixed.h5 -->
    | D (ms) \\ τ_c (ms) | 100 | … |
    <!-- end generated -->

    scripts/tables.py --write        rewrite every block of README.md, docs/*.md from its command
    scripts/tables.py --check        exit 1 naming each block (file:line) whose text differs from
                                     what its command prints now, or whose summary was made from
                                     model parameters that differ from today's models/*.toml
    scripts/tables.py KIND ARG…      print one table (the command of a block, without `tables.py`)

Kinds (`scripts/tables.py KIND --help` for the options of each):

    tuned REPORT FIXED…   per cell (model × axis point): trials to criterion at the fixed η and
                          at the tuned η (mean ± 95 % t, reached/N), the paired difference
                          tuned − fixed over the same seeds, and the η chosen; with
                          --holdout HOLDOUT the replication: the chosen η on the held-back seeds
    holdout REPORT HOLDOUT  the selection rule's out-of-sample check per cell: the chosen η and
                          the best η on the held-back seeds (DIR/holdout/summary.h5), and the
                          paired difference chosen − best there
    rules SELECTION HOLDOUT [SELECTION HOLDOUT …]  the selection rule at several margins, each
                          judged on the held-back seeds: cells slower than their best there,
                          and the mean cost in trials; several experiments' pairs pooled
    grid SUMMARY          a rows × columns grid of two axes per model (default D × τ_c):
                          "mean ± ci (reached/N)"; with --fixed FIXED "fixed → tuned, η"; with
                          --holdout HOLDOUT each cell's replication at its chosen η appended
    selection REPORT      the selection table of a tuned experiment (analysis/tune.py --table)
    latency SUMMARY       latency / optimal over a block of trials, mean ± 95 % t per cell

Trials to criterion count a run that never reaches the criterion as trials + 1, as the
summary's `/groups/criterion_mean` does. Paths are relative to the repository root. Run with
the analysis venv's python (`.venv/bin/python scripts/tables.py …`; it needs h5py and numpy).
"""
from __future__ import annotations

import argparse
import difflib
import math
import pathlib
import re
import shlex
import signal
import sys
import tomllib

import h5py
import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "analysis"))
import spikenav_io as sio  # noqa: E402
import tune  # noqa: E402  (analysis/tune.py: the selection table's reader and format)

from docs_pages import DOCS as ALL_DOCS, line_kinds  # noqa: E402  (scripts/docs_pages.py)

DOCS = [p for p in ALL_DOCS if p.parent.name != "analysis"]  # README.md and docs/*.md
BEGIN = re.compile(r"^<!-- generated: tables\.py (.+?) -->\s*$")
END = "<!-- end generated -->"
MINUS = "\u2212"

# How an axis key is written in a table header; any other key is written as itself.
LABELS = {
    "learning.tau_c_ms": "τ_c (ms)",
    "learning.dopamine_delay_ms": "D (ms)",
    "learning.eta": "η",
    "learning.gamma": "γ",
    "spiking.tau_rise_ms": "τ_rise (ms)",
}


class TableError(Exception):
    """A block whose command cannot be run: bad arguments, missing or mismatched summaries."""


# ---------------------------------------------------------------------------------------------
# Reading a summary


def read_summary(path: str) -> dict:
    """The parts of an experiment summary (`DIR/summary.h5`, layout in analysis/README.md) the
    tables use: per group (model × point) its statistics, per run its outcome and pairing."""
    p = ROOT / path
    if not p.is_file():
        raise TableError(f"no file {path}")
    try:
        with sio.open_h5(p) as f:
            g, r = sio.require(f, "groups", "group"), sio.require(f, "runs", "group")
            s = {
                "path": path,
                "experiment": sio.attr_str(sio.require_attr(f, "experiment")),
                "axes": [sio.attr_str(x) for x in f["axes/names"][()]] if "axes/names" in f else [],
                "model": [sio.attr_str(x) for x in g["model"][()]],
                "point": np.asarray(g["point_index"][()], int),
                "label": [sio.attr_str(x) for x in g["point_label"][()]],
                "mean": np.asarray(g["criterion_mean"][()], float),
                "ci": np.asarray(g["criterion_ci95"][()], float),
                "reached": np.asarray(g["criterion_reached"][()], int),
                "n": np.asarray(g["n_runs"][()], int),
                "tuned": np.asarray(g["tuned_value"][()], float) if "tuned_value" in g else None,
                "factor": np.asarray(f["tune/chosen_factor"][()], float) if "tune/chosen_factor" in f else None,
                "run_model": np.array([sio.attr_str(x) for x in r["model"][()]]),
                "run_point": np.asarray(r["point_index"][()], int),
                "replicate": np.asarray(r["replicate"][()], int),
                "seed": np.asarray(r["seed"][()], np.uint64),
                "run_index": np.asarray(r["run_index"][()], np.uint64),
                "ttc": np.asarray(r["trials_to_criterion"][()], float),
                "latency": np.asarray(r["latency"][()], float),
                "optimal": np.asarray(r["optimal_latency"][()], float),
                "param": {k: np.asarray(v[()], float) for k, v in r["param"].items()} if "param" in r else {},
            }
    except (sio.LayoutError, KeyError, OSError) as e:
        raise TableError(f"{path}: {e}") from None
    s["trials"] = s["latency"].shape[1]
    s["ttc"] = np.where(np.isfinite(s["ttc"]), s["ttc"], s["trials"] + 1)
    return s


def axis_value(s: dict, point: int, key: str) -> float:
    """The value of axis `key` at grid point `point` (read from the runs of that point)."""
    if key not in s["param"]:
        raise TableError(f"{s['path']}: no axis {key} (axes: {', '.join(s['axes']) or 'none'})")
    return float(s["param"][key][np.flatnonzero(s["run_point"] == point)[0]])


def group(s: dict, model: str, point: int) -> int:
    hit = [i for i, (m, p) in enumerate(zip(s["model"], s["point"])) if m == model and p == point]
    if not hit:
        raise TableError(f"{s['path']}: no group for model {model!r} at point {point}")
    return hit[0]


def runs_of(s: dict, model: str, point: int) -> np.ndarray:
    """Run rows of one cell, ordered by replicate."""
    rows = np.flatnonzero((s["run_model"] == model) & (s["run_point"] == point))
    return rows[np.argsort(s["replicate"][rows])]


def find_cell(s: dict, model: str, label: str):
    """(group index, point) of the cell with this model and point label in another summary."""
    for i, (m, lab) in enumerate(zip(s["model"], s["label"])):
        if m == model and lab == label:
            return i, s["point"][i]
    return None


# ---------------------------------------------------------------------------------------------
# Formatting


def signed(x: float, digits: int = 1) -> str:
    t = f"{x:+.{digits}f}"
    return t.replace("-", MINUS)


def mean_ci_text(mean: float, ci: float, reached: int, n: int, digits: int = 1) -> str:
    half = f"{ci:.{digits}f}" if np.isfinite(ci) else "n/a"
    return f"{mean:.{digits}f} ± {half} ({reached}/{n})"


def label(key: str) -> str:
    return LABELS.get(key, key)


def value_text(v: float, rounded: bool) -> str:
    return f"{v:.0f}" if rounded else f"{v:g}"


def markdown(head: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


# ---------------------------------------------------------------------------------------------
# The kinds


def paired_difference(tuned: dict, ti: int, fixed: dict, fi: int, model: str) -> str:
    """tuned − fixed trials to criterion over the same seeds, mean [95 % t interval]."""
    a, b = runs_of(tuned, model, tuned["point"][ti]), runs_of(fixed, model, fixed["point"][fi])
    same = len(a) == len(b) and all(
        np.array_equal(tuned[k][a], fixed[k][b]) for k in ("replicate", "seed", "run_index"))
    if not same:
        raise TableError(f"{tuned['path']} and {fixed['path']}: model {model!r} at "
                         f"{tuned['label'][ti]} is not on the same seeds in both (no paired difference)")
    m, lo, hi, _ = sio.mean_ci(tuned["ttc"][a] - fixed["ttc"][b])
    return f"{signed(m)} [{signed(lo)}, {signed(hi)}]"


def kind_tuned(a) -> str:
    t = read_summary(a.report)
    if t["tuned"] is None or t["factor"] is None:
        raise TableError(f"{a.report}: no /groups/tuned_value or /tune/chosen_factor (not a tuned report)")
    fixed = [read_summary(p) for p in a.fixed]
    models = a.models.split(",") if a.models else list(dict.fromkeys(t["model"]))
    base = {round(v / f, 12) for v, f in zip(t["tuned"], t["factor"])}
    eta = f" {next(iter(base)):g}" if len(base) == 1 else ""
    head = ["model", *(label(k) for k in t["axes"]), f"fixed η{eta}", "tuned", "tuned − fixed", "η chosen"]
    held = read_holdout(a.holdout, t) if a.holdout else None
    if held:
        head.append(f"replication: chosen η, {held['cells'][0].shape[1]} held-back seeds")
    rows = []
    for model in models:
        for i in [i for i, m in enumerate(t["model"]) if m == model]:
            hit = next(((s, c) for s in fixed if (c := find_cell(s, model, t["label"][i]))), None)
            if hit is None:
                raise TableError(f"{model!r} at {t['label'][i]}: in none of the fixed-η summaries "
                                 f"{', '.join(a.fixed)}")
            s, (fi, _) = hit
            diff = "(same runs)" if t["factor"][i] == 1.0 else paired_difference(t, i, s, fi, model)
            rows.append([
                model,
                *(f"{axis_value(t, t['point'][i], k):g}" for k in t["axes"]),
                mean_ci_text(s["mean"][fi], s["ci"][fi], s["reached"][fi], s["n"][fi]),
                mean_ci_text(t["mean"][i], t["ci"][i], t["reached"][i], t["n"][i]),
                diff,
                f"{t['tuned'][i]:.2g}",
            ])
            if held:
                rows[-1].append(held_back_text(held["cells"][i][chosen_in(held, t["factor"][i])], held["trials"]))
    return markdown(head, rows)


def candidate_cells(path: str) -> dict:
    """A selection-stage summary (DIR/selection or DIR/holdout): per cell, trials to criterion
    per candidate and seed, shape (k, n), with the factors, the cells' labels and the margin."""
    s = read_summary(path)
    try:
        with sio.open_h5(ROOT / path) as f:
            factors = np.asarray(f["groups/tune_factor"][()], float)
            plan = np.asarray(f["runs/plan_index"][()], int)
    except (sio.LayoutError, KeyError, OSError) as e:
        raise TableError(f"{path}: {e}") from None
    k = len(np.unique(factors))
    cells, labels = [], []
    for c in range(0, len(s["model"]), k):
        rows = np.flatnonzero((s["run_model"] == s["model"][c]) & (s["run_point"] == s["point"][c]))
        cells.append(s["ttc"][rows[np.argsort(plan[rows])]].reshape(k, -1))
        labels.append((s["model"][c], s["label"][c]))
    return {"factors": factors[:k], "cells": cells, "labels": labels, "run_index": s["run_index"],
            "trials": s["trials"]}


def read_holdout(path: str, report: dict) -> dict:
    """The held-back stage of a tuned experiment (`DIR/holdout/summary.h5`, a selection-stage
    summary: `candidate_cells`), checked to have the report's cells and candidates and none of
    its run indices."""
    h = candidate_cells(path)
    try:
        with sio.open_h5(ROOT / report["path"]) as f:
            k_all = np.asarray(f["tune/factors"][()], float)
    except (sio.LayoutError, KeyError, OSError) as e:
        raise TableError(f"{report['path']}: {e}") from None
    if not np.array_equal(h["factors"], k_all) or len(h["cells"]) != len(report["model"]):
        raise TableError(f"{path}: not the held-back stage of {report['path']} (other cells or candidates)")
    if set(h["run_index"].tolist()) & set(report["run_index"].tolist()):
        raise TableError(f"{path}: shares run indices with {report['path']} (not held-back seeds)")
    for c, cell in enumerate(zip(report["model"], report["label"])):
        if h["labels"][c] != cell:
            raise TableError(f"{path}: cell {c} is {' '.join(h['labels'][c])}, the report's is {' '.join(cell)}")
    return h


def choose(cell: np.ndarray, factors: np.ndarray, margin: float) -> int:
    """src/experiment/tune.rs's rule: the fewest mean replaces ×1 only by more than `margin`
    paired standard errors."""
    best = best_index(cell, factors)
    base = np.flatnonzero(factors == 1.0)
    if len(base) == 0 or best == base[0] or cell.shape[1] < 2:
        return best
    # Summed in order, as tune.rs does, so a difference exactly at the margin falls the same way.
    d = [float(b - a) for b, a in zip(cell[best], cell[base[0]])]
    n = len(d)
    m = sum(d) / n
    se = math.sqrt(sum((x - m) ** 2 for x in d) / (n - 1) / n)
    return best if m < -margin * se else int(base[0])


def kind_rules(a) -> str:
    if len(a.stages) % 2:
        raise TableError("rules: give SELECTION HOLDOUT pairs (an even number of summaries)")
    pairs = []
    for sel_path, held_path in zip(a.stages[::2], a.stages[1::2]):
        sel, held = candidate_cells(sel_path), candidate_cells(held_path)
        if sel["labels"] != held["labels"] or not np.array_equal(sel["factors"], held["factors"]):
            raise TableError(f"{sel_path} and {held_path}: not the same cells and candidates")
        pairs.append((sel, held))
    n_sel = {sel["cells"][0].shape[1] for sel, _ in pairs}
    n_held = {held["cells"][0].shape[1] for _, held in pairs}
    n_cells = sum(len(sel["cells"]) for sel, _ in pairs)
    text = lambda ns: "/".join(str(n) for n in sorted(ns))
    head = [f"rule on {text(n_sel)} selection seeds", f"cells slower than the held-back best (interval clear of 0), of {n_cells}",
            f"chosen − best on {text(n_held)} held-back seeds, mean over cells", "largest"]
    rows = []
    for m in (float(x) for x in a.margins.split(",")):
        worse, regret = 0, []
        for sel, held in pairs:
            for c, h in zip(sel["cells"], held["cells"]):
                ch, hb = choose(c, sel["factors"], m), best_index(h, held["factors"])
                if ch != hb:
                    _, lo, _, _ = sio.mean_ci(h[ch] - h[hb])
                    worse += int(lo > 0)
                regret.append(h[ch].mean() - h[hb].mean())
        rule = "fewest mean" if m == 0 else f"margin {m:g} s.e."
        rows.append([rule, str(worse), f"{np.mean(regret):.2f}", f"{np.max(regret):.1f}"])
    return markdown(head, rows)


def held_back_text(x: np.ndarray, trials: int) -> str:
    m, lo, hi, _ = sio.mean_ci(x)
    return mean_ci_text(m, (hi - lo) / 2, int(np.sum(x <= trials)), len(x))


def best_index(cell: np.ndarray, factors: np.ndarray) -> int:
    """The fewest mean; a tie to the factor nearest 1 (in log), then the smaller (tune.rs's order)."""
    return min(range(len(factors)), key=lambda j: (sum(map(float, cell[j])) / len(cell[j]), abs(np.log(factors[j])), factors[j]))


def kind_holdout(a) -> str:
    t = read_summary(a.report)
    if t["factor"] is None:
        raise TableError(f"{a.report}: no /tune/chosen_factor (not a tuned report)")
    h = read_holdout(a.holdout, t)
    n = h["cells"][0].shape[1]
    head = ["model", *(label(k) for k in t["axes"]), "η chosen", f"chosen η, held-back seeds (n = {n})",
            "best η there", "chosen − best, paired"]
    rows = []
    for i, cell in enumerate(h["cells"]):
        base = t["tuned"][i] / t["factor"][i]
        chosen = chosen_in(h, t["factor"][i])
        best = best_index(cell, h["factors"])
        if best == chosen:
            diff = "(same)"
        else:
            m, lo, hi, _ = sio.mean_ci(cell[chosen] - cell[best])
            diff = f"{signed(m)} [{signed(lo)}, {signed(hi)}]"
        rows.append([t["model"][i], *(f"{axis_value(t, t['point'][i], k):g}" for k in t["axes"]),
                     f"{t['tuned'][i]:.2g}", held_back_text(cell[chosen], h["trials"]),
                     f"{base * h['factors'][best]:.2g}: {held_back_text(cell[best], h['trials'])}", diff])
    return markdown(head, rows)


def grid_cells(s: dict, model: str, rows_key: str, cols_key: str):
    """{(row value, column value): group index} of one model, and the sorted axis values."""
    cells = {}
    for i, (m, p) in enumerate(zip(s["model"], s["point"])):
        if m == model:
            cells[(axis_value(s, p, rows_key), axis_value(s, p, cols_key))] = i
    rv = sorted({k[0] for k in cells})
    cv = sorted({k[1] for k in cells})
    return cells, rv, cv


def grid_table(s: dict, a, cell_text) -> str:
    models = a.models.split(",") if a.models else list(dict.fromkeys(s["model"]))
    rows, cols_seen = [], None
    for model in models:
        cells, rv, cv = grid_cells(s, model, a.rows, a.cols)
        if not cells:
            raise TableError(f"{s['path']}: no model {model!r} (has {', '.join(dict.fromkeys(s['model']))})")
        if cols_seen not in (None, cv):
            raise TableError(f"{s['path']}: models on different {a.cols} axes; use --models")
        cols_seen = cv
        for r in rv:
            texts = [cell_text(model, cells[(r, c)]) if (r, c) in cells else "—" for c in cv]
            rows.append(([model] if len(models) > 1 else []) + [f"{r:g}", *texts])
    corner = f"{label(a.rows)} \\ {label(a.cols)}"
    head = (["model"] if len(models) > 1 else []) + [corner, *(value_text(c, a.round_columns) for c in cols_seen)]
    return markdown(head, rows)


def chosen_in(held: dict, factor: float) -> int:
    """The index, among the held-back stage's candidates, of the factor a report chose."""
    return int(np.flatnonzero(np.isclose(held["factors"], factor))[0])


def held_back_cell(s: dict, held: dict | None, i: int) -> str:
    """`; held back M (r/n)`: cell i's runs on the held-back seeds at its chosen η ('' without them)."""
    if held is None:
        return ""
    x = held["cells"][i][chosen_in(held, s["factor"][i])]
    return f"; held back {x.mean():.1f} ({int(np.sum(x <= held['trials']))}/{len(x)})"


def kind_grid(a) -> str:
    s = read_summary(a.summary)
    held = None
    if a.holdout:
        if s["factor"] is None:
            raise TableError(f"{a.summary}: --holdout needs a tuned report (no /tune/chosen_factor)")
        held = read_holdout(a.holdout, s)
    if a.fixed is None:
        def text(model, i):
            t = mean_ci_text(s["mean"][i], s["ci"][i], s["reached"][i], s["n"][i])
            if a.no_ci:
                t = f"{s['mean'][i]:.1f} ({s['reached'][i]}/{s['n'][i]})"
            if a.eta:
                if s["tuned"] is None:
                    raise TableError(f"{a.summary}: --eta needs a tuned report (no /groups/tuned_value)")
                t += f", η {s['tuned'][i]:.3g}"
            return t + held_back_cell(s, held, i)
        return grid_table(s, a, text)
    f = read_summary(a.fixed)
    if s["tuned"] is None:
        raise TableError(f"{a.summary}: --fixed needs the tuned report first (no /groups/tuned_value)")

    def change(model, i):
        hit = find_cell(f, model, s["label"][i])
        if hit is None:
            raise TableError(f"{a.fixed}: no {model!r} at {s['label'][i]}")
        j, _ = hit
        return (f"{f['mean'][j]:.1f} ({f['reached'][j]}/{f['n'][j]}) → "
                f"{s['mean'][i]:.1f} ({s['reached'][i]}/{s['n'][i]}), η {s['tuned'][i]:.3g}"
                + held_back_cell(s, held, i))
    return grid_table(s, a, change)


def kind_selection(a) -> str:
    p = ROOT / a.report
    if not p.is_file():
        raise TableError(f"no file {a.report}")
    try:
        return tune.table(tune.load(p))
    except (sio.LayoutError, KeyError, OSError) as e:
        raise TableError(f"{a.report}: {e}") from None


def kind_latency(a) -> str:
    s = read_summary(a.summary)
    first, last = (int(x) for x in a.trials.split(":"))
    if not 1 <= first <= last <= s["trials"]:
        raise TableError(f"--trials {a.trials}: allowed 1 ≤ first ≤ last ≤ {s['trials']}")
    ratio = (np.nanmean(s["latency"][:, first - 1:last], axis=1)
             / np.nanmean(s["optimal"][:, first - 1:last], axis=1))

    def text(model, i):
        m, lo, hi, _ = sio.mean_ci(ratio[runs_of(s, model, s["point"][i])])
        return f"{m:.2f} ± {(hi - lo) / 2:.2f}"
    if a.rows and a.cols:
        return grid_table(s, a, text)
    models = a.models.split(",") if a.models else list(dict.fromkeys(s["model"]))
    head = ["model", *(label(k) for k in s["axes"]), f"latency / optimal, trials {first}–{last}"]
    rows = [[m, *(f"{axis_value(s, s['point'][i], k):g}" for k in s["axes"]), text(m, i)]
            for m in models for i in [i for i, x in enumerate(s["model"]) if x == m]]
    return markdown(head, rows)


def parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="tables.py", description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="kind", required=True)
    t = sub.add_parser("tuned", help="fixed vs tuned η per cell, with the paired difference")
    t.add_argument("report", help="the tuned report's summary (DIR/report/summary.h5)")
    t.add_argument("fixed", nargs="+", help="the fixed-η summaries on the same seeds (--fixed-eta runs)")
    t.add_argument("--models", help="comma-separated model names (default: all, in the summary's order)")
    t.add_argument("--holdout", help="the held-back stage's summary (DIR/holdout/summary.h5): a replication column")
    t.set_defaults(run=kind_tuned)
    h = sub.add_parser("holdout", help="the selection rule's out-of-sample check: chosen vs best η on held-back seeds")
    h.add_argument("report", help="the tuned report's summary (DIR/report/summary.h5)")
    h.add_argument("holdout", help="the held-back stage's summary (DIR/holdout/summary.h5)")
    h.set_defaults(run=kind_holdout)
    r = sub.add_parser("rules", help="selection rules (margins) judged on the held-back seeds")
    r.add_argument("stages", nargs="+", metavar="SELECTION HOLDOUT",
                   help="pairs: a selection stage's summary (DIR/selection/summary.h5) and its held-back "
                        "stage's (DIR/holdout/summary.h5); several pairs are judged together")
    r.add_argument("--margins", default="0,0.5,1,2", help="comma-separated margins in paired standard errors")
    r.set_defaults(run=kind_rules)
    for name, fn, what in [("grid", kind_grid, "trials to criterion"), ("latency", kind_latency, "latency / optimal")]:
        g = sub.add_parser(name, help=f"{what} on a rows × columns grid of two axes")
        g.add_argument("summary")
        g.add_argument("--rows", default="learning.dopamine_delay_ms" if name == "grid" else None)
        g.add_argument("--cols", default="learning.tau_c_ms" if name == "grid" else None)
        g.add_argument("--models", help="comma-separated model names (default: all; a model column when several)")
        g.add_argument("--round-columns", action="store_true", help="column values rounded to integers")
        if name == "grid":
            g.add_argument("--fixed", help="fixed-η summary: cells read 'fixed (r/N) → tuned (r/N), η chosen'")
            g.add_argument("--no-ci", action="store_true", help="cells without the ± interval")
            g.add_argument("--eta", action="store_true", help="append the η chosen (a tuned report)")
            g.add_argument("--holdout", help="the held-back stage's summary (DIR/holdout/summary.h5): each cell's "
                           "replication at its chosen η, appended")
        else:
            g.add_argument("--trials", default="21:30", help="the block of trials, FIRST:LAST (1-based)")
        g.set_defaults(run=fn)
    s = sub.add_parser("selection", help="the selection table of a tuned report")
    s.add_argument("report")
    s.set_defaults(run=kind_selection)
    return ap


def render(command: str) -> str:
    """The table a block's command prints (command without the leading `tables.py`), followed by
    a note for every superseded parameter its data was made with (see SUPERSEDED)."""
    try:
        a = parser().parse_args(shlex.split(command))
    except SystemExit:
        raise TableError(f"bad command: tables.py {command}") from None
    notes = superseded_notes(command)
    return a.run(a) + "".join(f"\n\n{n}" for n in notes)


# Model keys that a later revision removed or changed on purpose, with why. Data made with them
# stays readable, but every block that shows it says so (the note is part of the block, so
# `--check` fails if it is taken out); any other difference from today's models is still drift.
CALIBRATION_NOTE = (
    "the bump rates an earlier revision typed into models/spiking.toml ({settings}); spikenav now measures the "
    "bump of the model being run ([calibration by credit](model.md#calibration-by-credit); at the default the "
    "measured rates, a run file's `bump_mass_rate_hz` and `bump_credit_rate_hz`, are within 0.6 % of these)")
READOUT_NOTE = (
    "the read-out smoothed over neighbouring directions ({settings}), a second route of generalisation in action "
    "space the rate model does not have; the default read-out no longer smooths ([model §4](model.md#4-the-spiking-model))")
IMPOSED_NOTE = (
    "the imposed control's ring compensation ({settings}); the imposed bump now runs with the ring's connections "
    "off ([mechanisms](mechanisms.md#the-bump-is-made-by-the-ring))")
RING_NOTE = (
    "the ring whose bump width followed the cue ({settings}); the ring now sets the width within the phase's "
    "first milliseconds, where the tags grow ([mechanisms](mechanisms.md#the-ring-sets-the-width))")
GAIN_NOTE = (
    "the read-out gain of earlier revisions ({settings}); the default is now 200 Hz per unit of Q, against the "
    "count noise of Q̂ ([validation](validation.md))")
SUPERSEDED = {
    "spiking.gain_hz_per_q": GAIN_NOTE,
    "spiking.ring_excitation_mv": RING_NOTE,
    "spiking.ring_inhibition_mv": RING_NOTE,
    "spiking.ring_width_deg": RING_NOTE,
    "spiking.cue_mv": RING_NOTE,
    "spiking.cue_ms": RING_NOTE,
    "spiking.bump_rate_trace_weighted_hz": CALIBRATION_NOTE,
    "spiking.bump_rate_hz": CALIBRATION_NOTE,
    "spiking.smooth_q": READOUT_NOTE,
    "spiking.bump_min_rate_hz": IMPOSED_NOTE,
}


def superseded_settings(command: str) -> dict[str, list[str]]:
    """For each note of SUPERSEDED: the `key = value` of its keys that the data of `command` was
    made with where they differ from today's model, once each."""
    out: dict[str, list[str]] = {}
    for _, _, then in summary_models(command):
        now = tomllib.loads((ROOT / "models" / f"{then.get('model', {}).get('kind')}.toml").read_text()) \
            if (ROOT / "models" / f"{then.get('model', {}).get('kind')}.toml").is_file() else {}
        for key, note in SUPERSEDED.items():
            section, name = key.split(".")
            if name not in then.get(section, {}) or then[section][name] == now.get(section, {}).get(name):
                continue
            v = then[section][name]
            setting = f"`{key} = {str(v).lower() if isinstance(v, bool) else format(v, 'g')}`"
            if setting not in out.setdefault(note, []):
                out[note].append(setting)
    return out


def superseded_notes(command: str) -> list[str]:
    notes = superseded_settings(command)
    if not notes:
        return []
    made = "; ".join(note.format(settings=", ".join(settings)) for note, settings in notes.items())
    return [f"*Made with {made}. These runs have not been re-made with today's model.*"]


# ---------------------------------------------------------------------------------------------
# Data older than the model


def summary_models(command: str):
    """(summary path as the command names it, model entry, its parsed text) for each model of
    each summary a block's command reads (the experiment attribute stores each model's text)."""
    for word in shlex.split(command):
        if not word.endswith(".h5") or not (ROOT / word).is_file():
            continue
        with h5py.File(ROOT / word, "r") as f:
            exp = tomllib.loads(sio.attr_str(f.attrs["experiment"]))
        for m in exp.get("models", []):
            yield word, m, tomllib.loads(m["text"])


def model_drift(command: str) -> list[str]:
    """For each summary a block reads: the models whose recorded text sets a parameter
    differently from today's models/<kind>.toml."""
    out = []
    for word, m, then in summary_models(command):
        kind = then.get("model", {}).get("kind")
        now_path = ROOT / "models" / f"{kind}.toml"
        if not now_path.is_file():
            continue
        now = tomllib.loads(now_path.read_text())
        diffs = [f"{k} = {a} (now {b})" for k, a, b in differences(then, now)
                 if k != "model.description" and k not in SUPERSEDED]
        if diffs:
            out.append(f"{word}: model {m['name']!r} was made from a {kind} model that differs from "
                       f"models/{kind}.toml: " + "; ".join(diffs[:6]) + (" …" if len(diffs) > 6 else ""))
    return out


def differences(then, now, prefix=""):
    """(dotted key, value then, value now) wherever two parsed model files differ. A key that is
    only in today's file is not a difference: a parameter is added with the value that keeps the
    earlier behaviour (run files bit-identical, the project's rule), so data made before it
    existed stands for that value. A key that is gone, or whose value changed, is."""
    if isinstance(then, dict) and isinstance(now, dict):
        for k in sorted(then):
            yield from differences(then[k], now.get(k, "(no such key)"), f"{prefix}{k}.")
    elif then != now:
        yield prefix.rstrip("."), then, now


# ---------------------------------------------------------------------------------------------
# Blocks in the docs


def blocks(path: pathlib.Path):
    """(line of the begin marker, command, first body line index, end line index) per block;
    markers inside code blocks are examples, not blocks."""
    lines = path.read_text().split("\n")
    kinds = [kind for _, _, kind in line_kinds(lines)]
    out, i = [], 0
    while i < len(lines):
        m = BEGIN.match(lines[i]) if kinds[i] == "text" else None
        if m:
            j = next((j for j in range(i + 1, len(lines)) if lines[j].strip() == END), None)
            if j is None:
                raise TableError(f"{path.relative_to(ROOT)}:{i + 1}: no '{END}' after this block")
            out.append((i + 1, m.group(1), i + 1, j))
            i = j
        i += 1
    return lines, out


def main() -> int:
    signal.signal(signal.SIGPIPE, signal.SIG_DFL)  # `tables.py … | head` ends quietly
    if len(sys.argv) > 1 and sys.argv[1] not in ("--write", "--check", "-h", "--help"):
        if "-h" in sys.argv or "--help" in sys.argv:
            parser().parse_args(sys.argv[1:])  # prints the subcommand's help and exits 0
        try:
            print(render(shlex.join(sys.argv[1:])))
        except TableError as e:
            print(f"error: {e}", file=sys.stderr)
            return 2
        return 0
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    mode = ap.add_mutually_exclusive_group(required=True)
    mode.add_argument("--write", action="store_true", help="rewrite every block from its command")
    mode.add_argument("--check", action="store_true", help="exit 1 naming each stale block")
    a = ap.parse_args()
    problems, n = [], 0
    for doc in DOCS:
        try:
            lines, found = blocks(doc)
        except TableError as e:
            problems.append(str(e))
            continue
        rel = doc.relative_to(ROOT)
        for line, command, body, end in reversed(found):
            n += 1
            where = f"{rel}:{line}"
            try:
                want = render(command).split("\n")
            except TableError as e:
                problems.append(f"{where}: {e}")
                continue
            have = lines[body:end]
            if a.write:
                lines[body:end] = want
            elif have != want:
                diff = "\n".join(difflib.unified_diff(have, want, "in the docs", "from the data", lineterm="", n=0))
                problems.append(f"{where}: the table differs from `tables.py {command}`:\n{diff}")
            problems += [f"{where}: data older than the model: {d}" for d in model_drift(command)]
        if a.write:
            doc.write_text("\n".join(lines))
    for p in problems:
        print("STALE", p)
    print(f"{n} generated blocks, {len(problems)} problems")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
