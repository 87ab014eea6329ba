#!/usr/bin/env python3
"""The traces of one run of a `spikenav protocol --out` file: x, y, e, c, D and w against time.

    protocol.py FILE.h5 -o traces.png [--variant NAME] [--index K] [--all-values] [--brian2 B.npz]

Synapse (0, 0) of variant NAME (default: every variant), swept value K (default 0), or every
swept value with --all-values. Spike and dopamine events are marked on the top panel.
--brian2 overlays c, D and w of `analysis/brian2_izhikevich.py --out B.npz` (dashed) and adds
a bottom panel with the residuals (spikenav − Brian2) of c, D and w, each divided by the largest
|value| of its Brian2 series and drawn on a symmetric log axis, so that the ≈10⁻⁴ agreement (and
where in time it is reached) can be seen; Brian2's sample k + 1 is compared with spikenav's
sample at k·dt, as `brian2_izhikevich.py` aligns them.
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
    n_panels = len(PANELS) + (1 if a.brian2 else 0)
    fig, axes = plt.subplots(n_panels, 1, figsize=(8, 9 + (1.6 if a.brian2 else 0)), sharex=True)
    ours = {}  # the first plotted run's c, D and w: what the residual panel compares
    drawn = set()  # panels with data (the precursor e is NaN for the exponential kernel)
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
                    if "t" not in ours and ds in ("c", "D", "w"):
                        ours[ds] = v
                    if np.all(np.isnan(v)):
                        continue
                    drawn.add(ds)
                    ax.plot(t, v, lw=1, label=label, color=colour)
                ours.setdefault("t", t)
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
        res = axes[-1]
        # Brian2's monitor records a step before that step's updates: its sample k + 1 is the
        # state spikenav reports at time k·dt (the alignment brian2_izhikevich.py checks).
        dt_s = float(b["t"][1] - b["t"][0]) / 1000.0
        idx = np.rint(ours["t"] / dt_s).astype(int) + 1
        for ours_key, ds, colour in [("c", "c", "tab:purple"), ("D", "d", "tab:green"), ("w", "s", "tab:orange")]:
            scale = float(np.max(np.abs(b[ds])))
            r = (ours[ours_key] - b[ds][idx]) / scale
            worst = float(np.nanmax(np.abs(r)))
            res.plot(ours["t"], r, lw=0.8, color=colour, label=f"{ours_key}: max {worst:.1e}")
        res.set_yscale("symlog", linthresh=1e-6)
        res.axhline(0.0, color="k", lw=0.5)
        res.set_ylabel("(spikenav − Brian2)\n/ max |Brian2|", fontsize=8)
        res.legend(fontsize=7, ncol=3, loc="upper left")
    for ax, (ds, lab) in zip(axes, PANELS):
        ax.set_ylabel(lab, fontsize=8)
        if ds not in drawn:
            ax.set_yticks([])
            ax.text(0.5, 0.5, "not a variable of this rule", transform=ax.transAxes, ha="center", va="center",
                    fontsize=8, color="0.4")
    axes[0].set_title(f"{title} (pre | blue, post | red, dopamine ▼)")
    axes[-1].set_xlabel("time (s)")
    axes[3].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(a.out, dpi=110)
    print(f"wrote {a.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
