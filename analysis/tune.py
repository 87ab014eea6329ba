#!/usr/bin/env python3
"""The selection table of a tuned experiment (`[tune]`, e.g. the learning rate per cell).

    tune.py DIR/report/summary.h5 -o tune.png [--table]

Expected summary layout (the report stage's summary; `cells` = models × grid points,
`k` = candidate factors):

/groups/model                       (cells,)     string, the model's name
/groups/point_label                 (cells,)     string, `key=value …` of the grid point
/tune@key                                        string attribute, the tuned model key
/tune/factors                       (k,)         float, candidates as multiples of the model's value
/tune/selection_value               (cells, k)   float, the key's value of each candidate
/tune/selection_criterion_mean      (cells, k)   float, mean trials to criterion on the selection
                                                 seeds (not reached counted as trials + 1)
/tune/selection_criterion_ci95      (cells, k)   float, its 95 % t interval half-width
/tune/selection_reached             (cells, k)   integer, selection runs that reached the criterion
/tune/selection_diverged            (cells, k)   integer, selection runs that diverged (counted as
                                                 not reached; optional, absent in older summaries)
/tune/chosen_index                  (cells,)     integer, the candidate chosen per cell
/tune@selection_seeds                            integer attribute

Draws one panel per model: mean trials to criterion on the selection seeds against the tuned
value (log axis), one line per grid point, each point labelled with the selection runs that
reached the criterion, the chosen value of each cell marked with a ring; one legend for the grid
points beside the panels. No interval is drawn:
with the few selection seeds a t interval spans the whole axis (it is in the summary and in
the `--table` output's source, `/tune/selection_criterion_ci95`).
"""

from __future__ import annotations

import argparse
import signal
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import spikenav_io as sio  # noqa: E402

NEEDED = [
    "factors",
    "selection_value",
    "selection_criterion_mean",
    "selection_criterion_ci95",
    "selection_reached",
    "chosen_index",
]


def load(path: Path) -> dict:
    with sio.open_h5(path) as f:
        if "tune" not in f:
            raise sio.LayoutError(f"{path}: no /tune group (not the report stage of a tuned experiment)")
        t = f["tune"]
        missing = [f"/tune/{n}" for n in NEEDED if n not in t]
        if missing:
            raise sio.LayoutError(f"{path}: missing " + "; ".join(missing))
        d = {n: t[n][()] for n in NEEDED}
        d["diverged"] = t["selection_diverged"][()] if "selection_diverged" in t else None
        d["key"] = sio.attr_str(sio.require_attr(t, "key"))
        d["seeds"] = int(sio.require_attr(t, "selection_seeds"))
        g = sio.require(f, "groups", "group")
        d["model"] = [sio.attr_str(x) for x in g["model"][()]]
        d["point"] = [sio.attr_str(x) for x in g["point_label"][()]]
    return d


def table(d: dict) -> str:
    head = f"| model | point | " + " | ".join(f"×{f:g}" for f in d["factors"]) + " | chosen |"
    lines = [head, "|" + "---|" * (len(d["factors"]) + 3)]
    for c, (m, p) in enumerate(zip(d["model"], d["point"])):
        cells = []
        for k in range(len(d["factors"])):
            div = d["diverged"][c, k] if d["diverged"] is not None else 0
            div = f", {div} diverged" if div else ""
            s = f"{d['selection_criterion_mean'][c, k]:.1f} ({d['selection_reached'][c, k]}/{d['seeds']}{div})"
            cells.append(f"**{s}**" if k == d["chosen_index"][c] else s)
        chosen = d["selection_value"][c, d["chosen_index"][c]]
        lines.append(f"| {m} | {p} | " + " | ".join(cells) + f" | {chosen:.4g} |")
    return "\n".join(lines)


def legend_names(points: list[str]) -> tuple[str | None, list[str]]:
    """Legend title and entries for grid-point labels `KEY=V KEY2=V2 …`: the keys that vary make
    the title and their values the entries; keys with one value in every point go in brackets
    after the title. Labels of another form (`base`) are kept as they are, untitled."""
    pairs = [[kv.split("=", 1) for kv in p.split()] for p in points]
    if not all(all(len(kv) == 2 for kv in ps) for ps in pairs) or len({len(ps) for ps in pairs}) != 1:
        return None, points
    keys = [k for k, _ in pairs[0]]
    varying = [i for i in range(len(keys)) if len({ps[i][1] for ps in pairs}) > 1]
    if not varying:
        return None, points
    fixed = [f"{keys[i]} = {pairs[0][i][1]}" for i in range(len(keys)) if i not in varying]
    title = ", ".join(keys[i] for i in varying) + (f" ({', '.join(fixed)})" if fixed else "")
    return title, [", ".join(ps[i][1] for i in varying) for ps in pairs]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("summary", type=Path)
    ap.add_argument("-o", "--out", type=Path, default=Path("tune.png"))
    ap.add_argument("--table", action="store_true", help="print the selection table as Markdown")
    a = ap.parse_args()
    signal.signal(signal.SIGPIPE, signal.SIG_DFL)  # `tune.py … --table | head` ends quietly
    try:
        d = load(sio.find_summary(a.summary))
    except (sio.LayoutError, OSError) as e:
        sio.die(str(e))
    if a.table:
        print(table(d))
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sio.paper_style()
    models = list(dict.fromkeys(d["model"]))
    points = list(dict.fromkeys(d["point"]))
    # One colour per grid point across the panels, and one legend beside them (inside a panel it
    # covers the curves).
    title, names = legend_names(points)
    cmap = plt.get_cmap("viridis")
    colour = {p: cmap(i / max(1, len(points) - 1)) for i, p in enumerate(points)}
    fig, axes = plt.subplots(1, len(models), figsize=(4.2 * len(models), 3.4), squeeze=False)
    handles = {}
    for ax, model in zip(axes[0], models):
        cells = [c for c, m in enumerate(d["model"]) if m == model]
        for c in cells:
            col = colour[d["point"][c]]
            x, y = d["selection_value"][c], d["selection_criterion_mean"][c]
            (line,) = ax.plot(x, y, color=col, marker="o", ms=3, lw=1)
            handles.setdefault(d["point"][c], line)
            for xi, yi, n in zip(x, y, d["selection_reached"][c]):
                ax.annotate(f"{n}/{d['seeds']}", (xi, yi), textcoords="offset points", xytext=(3, 3), fontsize=6)
            k = d["chosen_index"][c]
            ax.plot([x[k]], [y[k]], "o", ms=10, mfc="none", mec=col, mew=1.5)
        ax.set_ylim(0, float(np.nanmax(d["selection_criterion_mean"])) + 2)
        ax.set_xscale("log")
        ax.set_xlabel(d["key"])
        ax.set_ylabel(f"trials to criterion (selection, {d['seeds']} seeds)")
        ax.set_title(model)
    fig.tight_layout()
    fig.legend([handles[p] for p in points if p in handles], [n for p, n in zip(points, names) if p in handles],
               loc="center left", bbox_to_anchor=(1.0, 0.5), fontsize=7, frameon=False, title=title,
               title_fontsize=7, ncol=1 if len(handles) <= 20 else 2)
    fig.savefig(a.out, dpi=150, bbox_inches="tight")
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
