#!/usr/bin/env python3
"""Δw against dopamine delay for each tag kernel, from `spikenav protocol --out` files.

    window.py FILE.h5 [FILE2.h5 ...] -o window.png

One panel per file (protocols/window.toml, protocols/yagishita2014.toml), Δw of synapse (0, 0)
relative to each variant's largest |Δw|, one curve per variant. The experimental window of
docs/model.md §8 is marked: Yagishita et al. 2014 saw spine enlargement for dopamine 0.3–2 s after the
pairing (shaded), significant at 0.6 s and 1 s (filled markers on the axis) and not at −1 s or
5 s (open markers). For the exponential kernel with single-event decaying dopamine the closed
form of docs/model.md §8 is drawn dashed (read from the file's own protocol text).
"""

from __future__ import annotations

import argparse
import tomllib

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def closed_form(proto: dict, delays_ms: np.ndarray):
    """docs/model.md §8: Δw ∝ e^{−D/τ_c} (D ≥ 0), e^{D/τ_d} (D < 0); None where it does not apply."""
    r = proto["rule"]
    burst, pairing = proto.get("dopamine_burst"), proto.get("pairing")
    if not burst or not pairing or burst["n"] != 1 or pairing["n"] != 1 or r["dopamine"] != "decaying" or r["a_minus"] != 0:
        return None
    d = delays_ms
    return np.where(d >= 0, np.exp(-d / r["tau_c_ms"]), np.exp(d / r["tau_d_ms"]))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("files", nargs="+")
    ap.add_argument("-o", "--out", required=True)
    a = ap.parse_args(argv)
    fig, axes = plt.subplots(1, len(a.files), figsize=(5.2 * len(a.files), 3.8), squeeze=False)
    for ax, path in zip(axes[0], a.files):
        with h5py.File(path, "r") as f:
            names = list(f["variant_names"].asstr()[:])
            delays = f["sweep_values"][:] / 1000.0
            dw = f["delta_w"][:, :, 0, 0]
            proto = tomllib.loads(f.attrs["protocol"])
            title = f.attrs["name"]
        ax.axvspan(0.3, 2.0, color="0.9", label="window 0.3–2 s (Yagishita 2014)")
        for k, name in enumerate(names):
            y = dw[k] / np.max(np.abs(dw[k]))
            ax.plot(delays, y, "o-", label=name)
            if name == "exponential":
                cf = closed_form(proto, delays * 1000.0)
                if cf is not None:
                    ax.plot(delays, cf / cf.max(), "k--", lw=1, label="closed form (docs/model.md §8)")
        ax.plot([0.6, 1.0], [-0.08, -0.08], "k*", ms=9, clip_on=False, label="significant (0.6, 1 s)")
        ax.plot([-1.0, 5.0], [-0.08, -0.08], "ko", mfc="none", clip_on=False, label="not significant (−1, 5 s)")
        ax.set_xlabel("dopamine delay D after the pairing (s)")
        ax.set_ylabel("Δw / max Δw")
        ax.set_ylim(-0.12, 1.08)
        ax.set_title(title)
        ax.legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    fig.savefig(a.out, dpi=120)
    print(f"wrote {a.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
