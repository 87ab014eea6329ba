"""docs/model.md §7's workload in Brian2 (benchmarks/workload.py gives every number).

    .venv-bench/bin/python benchmarks/brian2_bench.py --device runtime|cpp_standalone [--seconds S]

Prints one JSON line (the fields of `spikenav bench --json` that compare). The wall time is
the simulation only: for `runtime`, `run()` after a 100 ms warm-up run that generates and
compiles the code (Cython); for `cpp_standalone`, the binary's own run time
(`device._last_run_time`), compilation excluded. Both build times are reported separately.

The network: PoissonGroup place cells whose rates follow the path (a 2-D TimedArray, one row
per segment); LIF action cells `dv/dt = (−(v − V_rest) + μ_i + I)/τ_m`, `dI/dt = −I/τ_syn`
(current-based exponential synapses, exact integration); the ring as static AC→AC synapses;
PC→AC synapses with `w`, and an STDP tag `c` and pre trace `x` that are event-driven (decayed
in closed form at each pre or post spike, as in spikenav): a pre spike adds `psp·w` to I and 1
to x, a post spike adds `A_+·x` to c; every segment a dopamine pulse `w += η_s δ c(t)`.
"""
from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import numpy as np  # noqa: E402
from workload import Workload  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--device", choices=["runtime", "cpp_standalone"], default="runtime")
    ap.add_argument("--seconds", type=float, default=None)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    W = Workload(seed=a.seed, **({"seconds": a.seconds} if a.seconds else {}))

    import brian2 as b2
    from brian2 import ms, mV, Hz

    b2.prefs.logging.console_log_level = "WARNING"
    build_dir = None
    if a.device == "cpp_standalone":
        build_dir = tempfile.mkdtemp(prefix="brian2-bench-")
        b2.set_device("cpp_standalone", directory=build_dir, build_on_run=False)
    else:
        b2.prefs.codegen.target = "cython"
    b2.defaultclock.dt = W.dt_ms * ms
    b2.seed(a.seed)
    seg = W.p["segment_ms"] * ms
    pc_rate = b2.TimedArray(W.pc_rates_hz() * Hz, dt=seg)
    dop = b2.TimedArray(W.delta, dt=seg)
    pc = b2.PoissonGroup(W.n_pc, rates="pc_rate(t, i)")
    ns = dict(tau_m=W.tau_m_ms * ms, tau_syn=W.tau_syn_ms * ms, v_rest=W.v_rest_mv * mV, v_th=W.v_th_mv * mV,
              v_reset=W.v_reset_mv * mV, tau_c=W.tau_c_ms * ms, tau_plus=W.tau_plus_ms * ms, A_plus=W.a_plus,
              psp=W.psp_mv_per_weight * mV, eta_s=W.eta_s, dop=dop, pc_rate=pc_rate)
    ac = b2.NeuronGroup(W.n_ac, """dv/dt = (-(v - v_rest) + mu + I)/tau_m : volt (unless refractory)
                                   dI/dt = -I/tau_syn : volt
                                   mu : volt (constant)""",
                        threshold="v > v_th", reset="v = v_reset", refractory=W.t_ref_ms * ms,
                        method="exact", namespace=ns)
    ac.mu = W.drive_mv * mV
    ac.v = "v_reset + rand()*(v_th - v_reset)"
    ring = b2.Synapses(ac, ac, "wr : volt (constant)", on_pre="I_post += wr", namespace=ns)
    pre, post = np.nonzero(~np.eye(W.n_ac, dtype=bool))  # explicit pairs: standalone can't read i, j
    ring.connect(i=pre, j=post)
    ring.wr = W.ring_mv[pre, post] * mV
    syn = b2.Synapses(pc, ac, """w : 1
                                 dc/dt = -c/tau_c : 1 (event-driven)
                                 dx/dt = -x/tau_plus : 1 (event-driven)""",
                      on_pre="I_post += psp*w\nx += 1", on_post="c += A_plus*x", namespace=ns)
    syn.connect()
    # The pulse at the end of each segment (k ≥ 1) with the sign drawn for it.
    syn.run_regularly("w += eta_s*dop(t - 0.5*dt)*c*exp(-(t - lastupdate)/tau_c)", dt=seg, when="start",
                      order=-1)
    m_pc = b2.SpikeMonitor(pc, record=False)
    m_ac = b2.SpikeMonitor(ac, record=False)
    net = b2.Network(b2.collect())
    sim = W.segments * seg
    extra = {}
    if a.device == "runtime":
        t0 = time.perf_counter()
        net.run(seg)  # code generation + Cython compilation
        extra["build_s"] = time.perf_counter() - t0
        pc0, ac0 = m_pc.num_spikes, m_ac.num_spikes
        t0 = time.perf_counter()
        net.run(sim - seg)
        wall = time.perf_counter() - t0
        n_pc, n_ac = m_pc.num_spikes - pc0, m_ac.num_spikes - ac0
        wall *= W.segments / (W.segments - 1)  # the warm-up segment counted at the same speed
        n_pc, n_ac = n_pc * W.segments / (W.segments - 1), n_ac * W.segments / (W.segments - 1)
    else:
        net.run(sim)
        t0 = time.perf_counter()
        b2.device.build(directory=build_dir, compile=True, run=False)
        extra["build_s"] = time.perf_counter() - t0
        t0 = time.perf_counter()
        b2.device.run(directory=build_dir, with_output=False)
        outer = time.perf_counter() - t0
        wall = getattr(b2.device, "_last_run_time", None) or outer
        extra["process_s"] = outer
        n_pc, n_ac = m_pc.num_spikes, m_ac.num_spikes
    print(json.dumps(W.report(f"Brian2 {b2.__version__} {a.device}", wall, int(round(n_pc)), int(round(n_ac)),
                              **extra)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
