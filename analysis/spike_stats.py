"""Spike-train statistics of a recorded trial with Elephant, on Neo trains from spikenav.io.

    python analysis/spike_stats.py RUN.h5 --trial K -o stats.png [--phase evaluation|generalisation|all]

For each population: the mean firing rate of each cell (`elephant.statistics.mean_firing_rate`)
and the coefficient of variation of its inter-spike intervals (`elephant.statistics.cv` of
`isi`, cells with ≥ 3 spikes), and the cross-correlogram
(`elephant.spike_train_correlation.cross_correlation_histogram`, 1 ms bins, ±50 ms) of the two
most active neighbouring action cells. Prints a table and draws the four panels.

Rates are over the trial's whole window (both theta phases); a Poisson place cell's CV is ≈ 1
within a phase but larger over the trial, since its rate changes as the agent moves.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from spikenav import io  # noqa: E402  (the package: scripts/ensure-venv.sh installs it)


#: Rate resolution (one spike per window) above which the script warns: windows under 0.5 s.
QUANTUM_WARN_HZ = 2.0


def rate_bins(rates: np.ndarray, quantum_hz: float, n: int = 30) -> np.ndarray:
    """Histogram edges for rates that come in multiples of `quantum_hz`: one bin per quantum,
    centred on it, when that is coarser than `n` bins over the range (no empty bins between
    the only values a count can give)."""
    hi = float(np.max(rates)) if rates.size else 1.0
    if hi / n >= quantum_hz:
        return np.linspace(0.0, hi if hi > 0 else 1.0, n + 1)
    k = int(np.ceil(hi / quantum_hz)) + 1
    return (np.arange(k + 1) - 0.5) * quantum_hz


def stats(trains):
    import quantities as pq
    from elephant.statistics import cv, isi, mean_firing_rate

    rates = np.array([float(mean_firing_rate(s).rescale(pq.Hz).magnitude) for s in trains])
    cvs = np.array([cv(isi(s).magnitude) if len(s) >= 3 else np.nan for s in trains])
    return rates, cvs


def most_active_neighbours(trains) -> tuple[int, int]:
    counts = np.array([len(s) for s in trains])
    n = len(trains)
    pair = counts + np.roll(counts, -1)
    i = int(np.argmax(pair))
    return i, (i + 1) % n


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run")
    ap.add_argument("--trial", type=int, required=True)
    ap.add_argument("-o", "--out", required=True)
    a = ap.parse_args(argv)
    import quantities as pq
    from elephant.conversion import BinnedSpikeTrain
    from elephant.spike_train_correlation import cross_correlation_histogram

    try:
        run = io.load_run(a.run, spikes=True)
        trains = {pop: io.neo_spiketrains(run, pop, a.trial) for pop in ("place_cells", "action_cells")}
    except io.LayoutError as e:
        io.die(str(e))
    if sum(len(s) for s in trains["action_cells"]) == 0:
        io.die(f"{a.run}: trial {a.trial} has no recorded action-cell spikes (run with --record-spikes {a.trial})")
    res = {pop: stats(ts) for pop, ts in trains.items()}
    i, j = most_active_neighbours(trains["action_cells"])
    ac = trains["action_cells"]
    bst = [BinnedSpikeTrain(ac[k], bin_size=1 * pq.ms) for k in (i, j)]
    cch, lags = cross_correlation_histogram(bst[0], bst[1], window=[-50, 50], border_correction=False,
                                            binary=False, kernel=None)
    t0, t1 = ac[0].t_start.rescale(pq.s), ac[0].t_stop.rescale(pq.s)
    print(f"{a.run}, trial {a.trial}: window {float(t0):.2f}–{float(t1):.2f} s")
    # A rate is a spike count over the window: its resolution is one spike per window.
    quantum_hz = 1.0 / max(float(t1 - t0), 1e-12)
    if quantum_hz > QUANTUM_WARN_HZ:
        print(f"warning: trial {a.trial}'s window is {float(t1 - t0) * 1e3:.0f} ms, so the rates are counted in "
              f"steps of {quantum_hz:.3g} Hz (one spike per window); a longer trial resolves them better",
              file=sys.stderr)
    print(f"{'population':<14}{'cells':>6}{'spikes':>9}{'mean rate (Hz)':>16}{'max (Hz)':>10}{'median CV':>11}")
    for pop, (rates, cvs) in res.items():
        n_sp = sum(len(s) for s in trains[pop])
        med = np.nanmedian(cvs) if np.any(np.isfinite(cvs)) else float("nan")
        print(f"{pop:<14}{len(rates):>6}{n_sp:>9}{rates.mean():>16.2f}{rates.max():>10.2f}{med:>11.2f}")
    counts = np.asarray(cch.magnitude).ravel()
    print(f"cross-correlogram of action cells {i} and {j}: {int(counts.sum())} pairs within ±50 ms, "
          f"peak at lag {int(lags[np.argmax(counts)])} ms")

    io.paper_style()
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 4, figsize=(13, 3.2), layout="constrained")
    all_rates = np.concatenate([res[p][0] for p in res])
    for pop, c in (("place_cells", "#1f5fa8"), ("action_cells", "#c4421a")):
        rates, cvs = res[pop]
        ax[0].hist(rates, bins=rate_bins(all_rates, quantum_hz), color=c, alpha=0.6, label=pop.replace("_", " "))
        ax[1].hist(cvs[np.isfinite(cvs)], bins=30, color=c, alpha=0.6, label=pop.replace("_", " "))
    ax[0].set_xlabel("mean firing rate (Hz)" + (f"\n(counted in steps of {quantum_hz:.3g} Hz)"
                                                 if quantum_hz > QUANTUM_WARN_HZ else ""))
    ax[0].set_ylabel("cells")
    ax[0].legend(frameon=False)
    ax[1].set_xlabel("CV of ISIs")
    ax[1].axvline(1.0, color="k", ls=":", lw=0.8)
    phi = np.degrees(io.preferred_directions(run["model"]))
    ax[2].plot(phi, res["action_cells"][0], color="#c4421a")
    ax[2].set_xlabel("preferred direction (°)")
    ax[2].set_ylabel("action-cell rate (Hz)")
    ax[3].bar(lags, counts, width=1.0, color="0.3")
    ax[3].set_xlabel("lag (ms)")
    ax[3].set_ylabel("coincidences")
    ax[3].set_title(f"CCH, action cells {i} × {j}", fontsize=9)
    fig.suptitle(f"trial {a.trial}: Elephant statistics of the recorded raster")
    fig.savefig(a.out)
    print(f"wrote {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
