#!/usr/bin/env python3
"""What spike timing decides in the silent model's tags (docs/mechanisms.md, "Spike timing in the tags").

    timing.py RUN.h5 -o timing.png [--table]

With the place cells silent in the bump phase, the only pairs are pre-before-post across the
phase boundary: a post spike at time s of the bump phase meets the pre trace the evaluation left,
decayed by e^{-s/tau_+}, and the tag it writes then decays with tau_c until the phase ends. So
timing decides how much credit a post spike carries, through the gap s and tau_+; the STDP
window's anti-causal half never acts. Reads a spiking run file's calibration (its measured bump,
/calibration/bump_per_step: mean action-cell spikes per dt step of the bump phase per unit of
sum_i r2_i) and its model (tau_+, tau_c, T_eval, T_gen), and draws

(a) the bump's post spikes through the phase (per ms) and the weight e^{-s/tau_+} each one gets,
    for tau_+ = 5 / 20 / 80 ms and the run's own; their product is where the credit is written;
(b) the credit one pairing delivers against tau_+, relative to the run's tau_+: the closed form
    the calibration uses, tau_+ (1 - e^{-T_eval/tau_+}) sum_k F_k e^{-(1/tau_+ - 1/tau_c) s_k},
    evaluated on the measured bump: what one pairing delivers with η_s held fixed (the
    calibration divides it out of η_s, so the credit per δ̂ stays the rate twin's).

--table prints the share of the credit written in the first 5 / 10 / 20 ms of the phase and the
relative credit at tau_+ = 5 / 10 / 20 / 40 / 80 ms.
"""

from __future__ import annotations

import argparse
import sys
import tomllib
from pathlib import Path

import h5py
import numpy as np

from spikenav import io as sio  # noqa: E402  (the package: scripts/ensure-venv.sh installs it)


def read(path: Path):
    """(dt ms, per-step bump spikes, tau_+ ms, tau_c ms, T_eval ms) of a spiking run file."""
    with h5py.File(path, "r") as f:
        if "calibration" not in f or "bump_per_step" not in f["calibration"]:
            raise SystemExit(f"{path}: no /calibration/bump_per_step (not a spiking run file with a measured bump)")
        g = f["calibration"]
        per_step = np.asarray(g["bump_per_step"][()], dtype=float)
        dt = float(g.attrs["dt_ms"])
        model = tomllib.loads(sio.attr_str(f.attrs["model"]))
    tau_p = float(model["spiking"]["tau_plus_ms"])
    tau_c = float(model["learning"]["tau_c_ms"])
    t_eval = float(model["theta"]["evaluation_ms"])
    return dt, per_step, tau_p, tau_c, t_eval


def credit(per_step: np.ndarray, dt: float, tau_p: float, tau_c: float, t_eval: float) -> float:
    """Expected tag per unit of r2_i r_j and of rho_max A_+ for silent place cells (the
    calibration's closed form on the measured bump): the evaluation's pre trace, decaying through
    the phase, met by each post spike."""
    s = (np.arange(per_step.size) + 1) * dt
    q = 1.0 / tau_p - (1.0 / tau_c if tau_c > 0 else 0.0)
    return tau_p * (1.0 - np.exp(-t_eval / tau_p)) * float(np.sum(per_step * np.exp(-q * s)))


def share_by(per_step: np.ndarray, dt: float, tau_p: float, tau_c: float, until_ms: float) -> float:
    """Share of one pairing's credit written by post spikes in the first `until_ms` of the phase."""
    s = (np.arange(per_step.size) + 1) * dt
    q = 1.0 / tau_p - (1.0 / tau_c if tau_c > 0 else 0.0)
    w = per_step * np.exp(-q * s)
    return float(w[s <= until_ms].sum() / w.sum())


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run", type=Path)
    ap.add_argument("-o", "--out", type=Path, required=True)
    ap.add_argument("--table", action="store_true")
    a = ap.parse_args(argv)
    dt, per_step, tau_p, tau_c, t_eval = read(a.run)
    s = (np.arange(per_step.size) + 1) * dt
    own = credit(per_step, dt, tau_p, tau_c, t_eval)
    taus = np.geomspace(2.0, 100.0, 60)
    rel = np.array([credit(per_step, dt, t, tau_c, t_eval) / own for t in taus])

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(10, 3.8))
    rate = per_step / dt  # spikes per ms per unit of sum r2
    ax.plot(s, rate, color="0.3", lw=1.0, label="bump's post spikes (per ms, per unit of Σ²r)")
    ax.set_xlabel("time s in the bump phase (ms): the gap since the evaluation ended")
    ax.set_ylabel("post spikes per ms")
    ax2 = ax.twinx()
    for t, c in [(5.0, "tab:red"), (20.0, "tab:blue"), (80.0, "tab:green")]:
        ax2.plot(s, np.exp(-s / t), color=c, lw=1.2, ls="--", label=f"pre trace weight e^(−s/τ+), τ+ {t:g} ms")
    ax2.fill_between(s, 0, rate / rate.max() * np.exp(-s / tau_p), color="tab:blue", alpha=0.2,
                     label=f"credit written (τ+ {tau_p:g} ms, scaled)")
    ax2.set_ylim(0, 1.05)
    ax2.set_ylabel("weight of a post spike")
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    ax.legend(h1 + h2, l1 + l2, fontsize=6.5, loc="center right")
    ax.set_title("(a) where in the phase the credit is written", fontsize=9)
    bx.semilogx(taus, rel, color="k")
    bx.axvline(tau_p, color="tab:blue", ls=":", lw=1)
    bx.axhline(1.0, color="0.6", lw=0.8)
    bx.set_xlabel("τ+ (ms)")
    bx.set_ylabel(f"credit per pairing / at τ+ {tau_p:g} ms")
    bx.set_title("(b) credit per pairing against τ+, η_s held fixed", fontsize=9)
    fig.tight_layout()
    fig.savefig(a.out, dpi=150)
    if a.table:
        print(f"{a.run}: τ+ {tau_p:g} ms, τ_c {tau_c:g} ms, T_eval {t_eval:g} ms, bump phase {s[-1]:g} ms")
        print("| credit written by | 5 ms | 10 ms | 20 ms |")
        print("|---|---|---|---|")
        print("| share of one pairing's credit | " + " | ".join(
            f"{share_by(per_step, dt, tau_p, tau_c, u):.2f}" for u in (5.0, 10.0, 20.0)) + " |")
        print("| τ+ (ms) | 5 | 10 | 20 | 40 | 80 |")
        print("|---|---|---|---|---|---|")
        print("| credit / at the run's τ+ | " + " | ".join(
            f"{credit(per_step, dt, t, tau_c, t_eval) / own:.4f}" for t in (5.0, 10.0, 20.0, 40.0, 80.0)) + " |")
    print(f"wrote {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
