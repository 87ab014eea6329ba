#!/usr/bin/env python3
"""The traces of one run of a `spikenav protocol --out` file: x, y, e, c, D and w against time.

    protocol.py FILE.h5 -o traces.png [--variant NAME] [--index K] [--all-values] [--brian2 B.npz]

Synapse (0, 0) of variant NAME (default: every variant), swept value K (default 0), or every
swept value with --all-values. Spike and dopamine events are marked on the top panel.
--brian2 overlays c, D and w of `analysis/brian2_izhikevich.py --out B.npz` (dashed).
"""

from __future__ import annotations

import argparse

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

PANELS = [("x", "pre trace x"), ("y", "post trace y"), ("e", "precursor e"), ("c", "tag c"), ("D", "dopamine D"), ("w", "weight w")]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("file")
    ap.add_argument("-o", "--out", required=True)
    ap.add_argument("--variant")
    ap.add_argument("--index", type=int, default=0)
    ap.add_argument("--all-values", action="store_true")
    ap.add_argument("--brian2", help="npz written by brian2_izhikevich.py --out")
    a = ap.parse_args(argv)
    fig, axes = plt.subplots(len(PANELS), 1, figsize=(8, 9), sharex=True)
    colours = iter(plt.rcParams["axes.prop_cycle"].by_key()["color"])
    with h5py.File(a.file, "r") as f:
        names = list(f["variant_names"].asstr()[:])
        key = f.attrs["sweep_key"]
        values = f["sweep_values"][:]
        for name in [a.variant] if a.variant else names:
            runs = f["runs"][name]
            ks = sorted(runs, key=int) if a.all_values else [str(a.index)]
            for k in ks:
                g = runs[k]
                t = g["time_ms"][:] / 1000.0
                label = name + (f", {key} = {values[int(k)]:g}" if key else "")
                colour = next(colours)
                for ax, (ds, _) in zip(axes, PANELS):
                    v = g[ds][:]
                    v = v[:, 0] if v.ndim == 2 else v[:, 0, 0] if v.ndim == 3 else v
                    if np.all(np.isnan(v)):
                        continue
                    ax.plot(t, v, lw=1, label=label, color=colour)
                ev_t, kind = g["event_ms"][:] / 1000.0, g["event_kind"][:]
                for kd, mk, col in [(1, "|", "tab:blue"), (2, "|", "tab:red"), (0, "v", "k")]:
                    sel = kind == kd
                    axes[0].plot(ev_t[sel], np.full(sel.sum(), 1.05), mk, color=col, ms=6, clip_on=False)
        title = f.attrs["name"]
    if a.brian2:
        b = np.load(a.brian2)
        version = f" {b['brian2_version']}" if "brian2_version" in b.files else ""
        for ax, ds in zip([axes[3], axes[4], axes[5]], ["c", "d", "s"]):
            ax.plot(b["t"] / 1000.0, b[ds], "k--", lw=0.8, label=f"Brian2{version} (Euler, dt 0.1 ms)")
    for ax, (_, lab) in zip(axes, PANELS):
        ax.set_ylabel(lab, fontsize=8)
    axes[0].set_title(f"{title} (pre | blue, post | red, dopamine ▼)")
    axes[-1].set_xlabel("time (s)")
    axes[3].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(a.out, dpi=110)
    print(f"wrote {a.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
