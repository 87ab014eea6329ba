"""docs/model.md §7's workload in NEST 3 (benchmarks/workload.py gives every number).

    PYNEST_QUIET=1 .venv-bench/bin/python benchmarks/nest_bench.py [--seconds S]

Prints one JSON line; the wall time is `nest.Simulate` (network construction excluded, one
thread, resolution dt). The network:
- place cells: one `inhomogeneous_poisson_generator` per cell (rate stepped each segment along
  the path) into a `parrot_neuron` (plastic synapses need a neuron as their source);
- action cells: `iaf_psc_exp` (current-based exponential synapses, τ_syn_ex = τ_syn_in = τ_syn,
  exact integration), C_m = 250 pF; spikenav's drive μ_i (mV) is `I_e = μ_i C_m/τ_m` and a jump J
  (mV) of the synaptic current is a weight of `J C_m/τ_m` pA; the ring as `static_synapse`
  AC→AC with the minimal delay (one dt);
- PC→AC: `stdp_dopamine_synapse` with a `volume_transmitter`, A_- = 0, τ_+ and τ_c of the
  workload, signed weights (Wmin = −Wmax, far from both); the volume transmitter hands the
  dopamine spikes to the synapses once per segment (`deliver_interval`), see below.

Dopamine of random sign. NEST's synapse has one dopamine concentration n ≥ 0 (a jump of 1/τ_n
per spike of the neurons feeding the volume transmitter, decaying with τ_n) and changes the
weight by `dw/dt = c (n − b)`. Mapped so: at the end of a segment whose δ is +|δ| the
dopamine neuron (a `spike_generator` into a `parrot_neuron`) fires once, when δ = −|δ| it does
not; the baseline b = 0.5/T_segment is the mean concentration (half of the segments carry a
spike), so n − b has the sign of δ around each pulse and no drift. τ_n = 10 ms (≪ τ_c). A
segment with a spike then moves w by about +½·c, one without by −½·c, so A_+ is scaled to
`2 η_s |δ| psp C_m/τ_m · A_+` (pA) to give spikenav's pulse `w += η_s δ c` in size.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("PYNEST_QUIET", "1")
sys.path.insert(0, str(Path(__file__).resolve().parent))
import numpy as np  # noqa: E402
from workload import Workload  # noqa: E402

C_M_PF = 250.0
TAU_N_MS = 10.0


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=None)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    W = Workload(seed=a.seed, **({"seconds": a.seconds} if a.seconds else {}))
    import nest

    nest.verbosity = nest.VerbosityLevel.ERROR
    nest.ResetKernel()
    nest.resolution = W.dt_ms
    nest.local_num_threads = 1
    nest.rng_seed = a.seed
    seg = W.p["segment_ms"]
    pA_per_mV = C_M_PF / W.tau_m_ms

    rates = W.pc_rates_hz()
    times = np.arange(W.segments) * seg + W.dt_ms  # rate_times must be > 0
    gens = nest.Create("inhomogeneous_poisson_generator", W.n_pc)
    for j, g in enumerate(gens):
        g.set(rate_times=times.tolist(), rate_values=rates[:, j].tolist())
    pcs = nest.Create("parrot_neuron", W.n_pc)
    nest.Connect(gens, pcs, "one_to_one")

    acs = nest.Create("iaf_psc_exp", W.n_ac, params=dict(
        C_m=C_M_PF, tau_m=W.tau_m_ms, tau_syn_ex=W.tau_syn_ms, tau_syn_in=W.tau_syn_ms, t_ref=W.t_ref_ms,
        E_L=W.v_rest_mv, V_th=W.v_th_mv, V_reset=W.v_reset_mv, tau_minus=W.tau_minus_ms))
    rng = np.random.default_rng(a.seed)
    for i, n in enumerate(acs):
        n.set(I_e=float(W.drive_mv[i] * pA_per_mV), V_m=float(rng.uniform(W.v_reset_mv, W.v_th_mv)))
    pre, post = np.nonzero(~np.eye(W.n_ac, dtype=bool))
    gid = np.array(acs.tolist())
    nest.Connect(gid[pre], gid[post], "one_to_one",
                 syn_spec={"synapse_model": "static_synapse", "delay": np.full(len(pre), W.dt_ms),
                           "weight": W.ring_mv[pre, post] * pA_per_mV})

    plus = np.flatnonzero(W.delta > 0)
    dopa_gen = nest.Create("spike_generator", params={"spike_times": ((plus + 1) * seg).tolist()})
    dopa = nest.Create("parrot_neuron")
    nest.Connect(dopa_gen, dopa)
    # Dopamine spikes are handed to the synapses once per segment (deliver_interval in min-delay
    # steps), not every 0.1 ms: the synapses still integrate them at their exact times.
    vt = nest.Create("volume_transmitter", params={"deliver_interval": int(round(seg / W.dt_ms))})
    nest.Connect(dopa, vt)
    a_plus = 2.0 * W.eta_s * W.p["dopamine_delta"] * W.psp_mv_per_weight * pA_per_mV * W.a_plus
    nest.CopyModel("stdp_dopamine_synapse", "spikenav_dopa", {
        "volume_transmitter": vt, "A_plus": a_plus, "A_minus": 0.0, "tau_plus": W.tau_plus_ms,
        "tau_c": W.tau_c_ms, "tau_n": TAU_N_MS, "b": 0.5 / seg, "Wmin": -1e6, "Wmax": 1e6})
    nest.Connect(pcs, acs, "all_to_all", syn_spec={"synapse_model": "spikenav_dopa", "weight": 0.0,
                                                   "delay": W.dt_ms})
    rec_pc = nest.Create("spike_recorder")
    rec_ac = nest.Create("spike_recorder")
    nest.Connect(pcs, rec_pc)
    nest.Connect(acs, rec_ac)
    sim_ms = W.segments * seg
    t0 = time.perf_counter()
    nest.Simulate(sim_ms)
    wall = time.perf_counter() - t0
    print(json.dumps(W.report(f"NEST {nest.__version__}", wall, int(rec_pc.n_events), int(rec_ac.n_events),
                              dopamine="spike when δ > 0, none when δ < 0; b = 0.5/T_segment, τ_n = 10 ms")))
    return 0


if __name__ == "__main__":
    sys.exit(main())
