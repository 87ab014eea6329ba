#!/usr/bin/env python3
"""Run a spikenav protocol (protocols/izhikevich2007.toml) in Brian2 and compare with spikenav.

The synapse is the one of Brian2's published example examples/frompapers/Izhikevich_2007.py,
run dopamine-modulated throughout (the example's mode 1), with every parameter, spike time and
dopamine event read from the protocol file (nothing typed in here):

    dc/dt = -c/tau_c, dd/dt = -d/tau_d, ds/dt = eta_s c d   (clock-driven, Euler, dt = 0.1 ms)
    on_pre:  Apre += dApre;  c += Apost      (dApre = A_+, dApost = -A_-)
    on_post: Apost += dApost; c += Apre
    dopamine event: d += amount

Pre and post spikes come from SpikeGeneratorGroups at the protocol's times (the example feeds
them through LIF neurons, which fire one step after their input: both trains shift alike).

Usage: brian2_izhikevich.py PROTOCOL.toml SPIKENAV.h5 [--tolerance 1e-3] [--out brian2.npz]
Prints the largest error of c, D and w relative to each series' largest magnitude, and exits 1
if any exceeds the tolerance. spikenav records just after the events at each grid time; Brian2's
monitor records at the start of a step, before that step's events, so spikenav's value at t is
compared with Brian2's at t + dt.
"""
import argparse
import importlib.metadata
import sys
import tomllib

import h5py
import numpy as np


def run_brian2(proto):
    import brian2 as b2

    b2.prefs.codegen.target = "numpy"
    b2.start_scope()
    r = proto["rule"]
    ev = proto["events"]
    step = 0.1 * b2.ms
    b2.defaultclock.dt = step
    assert r["tag_kernel"] == "exponential" and r["dopamine"] == "decaying" and r["dopamine_baseline"] == 0.0
    ns = {
        "tauc": r["tau_c_ms"] * b2.ms,
        "taud": r["tau_d_ms"] * b2.ms,
        "taupre": r["tau_plus_ms"] * b2.ms,
        "taupost": r["tau_minus_ms"] * b2.ms,
        "eta_s": proto["eta_s"] / b2.ms,
        "dApre": r["a_plus"],
        "dApost": -r["a_minus"],
    }
    pre = b2.SpikeGeneratorGroup(1, np.zeros(len(ev["pre_ms"]), int), np.array(ev["pre_ms"]) * b2.ms)
    post = b2.SpikeGeneratorGroup(1, np.zeros(len(ev["post_ms"]), int), np.array(ev["post_ms"]) * b2.ms)
    syn = b2.Synapses(
        pre,
        post,
        model="""dc/dt = -c / tauc : 1 (clock-driven)
                 dd/dt = -d / taud : 1 (clock-driven)
                 ds/dt = eta_s * c * d : 1 (clock-driven)
                 dApre/dt = -Apre / taupre : 1 (event-driven)
                 dApost/dt = -Apost / taupost : 1 (event-driven)""",
        on_pre="""Apre += dApre
                  c += Apost""",
        on_post="""Apost += dApost
                   c += Apre""",
        method="euler",
        namespace=ns,
    )
    syn.connect(i=0, j=0)
    syn.s = proto["w_initial"]
    syn.c = 0.0
    syn.d = 0.0
    amounts = np.array(ev["dopamine_amounts"])
    assert np.all(amounts == amounts[0]), "one dopamine amount (the example's epsilon_dopa)"
    dopa = b2.SpikeGeneratorGroup(1, np.zeros(len(ev["dopamine_ms"]), int), np.array(ev["dopamine_ms"]) * b2.ms)
    reward = b2.Synapses(dopa, syn, on_pre="d_post += eps", namespace={"eps": float(amounts[0])})
    reward.connect()
    mon = b2.StateMonitor(syn, ["c", "d", "s"], record=[0])
    b2.run(proto["duration_ms"] * b2.ms + 2 * step)
    return np.asarray(mon.t / b2.ms), mon.c[0], mon.d[0], mon.s[0], float(step / b2.ms)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("protocol")
    ap.add_argument("spikenav")
    ap.add_argument("--tolerance", type=float, default=1e-3)
    ap.add_argument("--out", help="save Brian2's traces (npz)")
    a = ap.parse_args()
    with open(a.protocol, "rb") as f:
        proto = tomllib.load(f)
    t_b, c_b, d_b, s_b, dt = run_brian2(proto)
    with h5py.File(a.spikenav, "r") as f:
        g = f["runs"][f["variant_names"].asstr()[0]]["0"]
        t = g["time_ms"][:]
        ours = {"c": g["c"][:, 0, 0], "D": g["D"][:], "w": g["w"][:, 0, 0]}
    idx = np.rint(t / dt).astype(int) + 1
    assert np.allclose(t_b[idx] - dt, t, atol=1e-9), "time grids"
    theirs = {"c": c_b[idx], "D": d_b[idx], "w": s_b[idx]}
    worst = 0.0
    for k in ("c", "D", "w"):
        err = np.max(np.abs(ours[k] - theirs[k])) / np.max(np.abs(theirs[k]))
        worst = max(worst, err)
        print(f"{k}: max |spikenav − brian2| / max |brian2| = {err:.3e}")
    print(f"final w: spikenav {ours['w'][-1]:.9e}, brian2 {theirs['w'][-1]:.9e}")
    if a.out:
        np.savez(a.out, t=t_b, c=c_b, d=d_b, s=s_b, brian2_version=np.array(importlib.metadata.version("brian2")))
    sys.exit(0 if worst <= a.tolerance else 1)


if __name__ == "__main__":
    main()
