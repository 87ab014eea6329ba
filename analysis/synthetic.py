#!/usr/bin/env python3
"""Synthetic files in the exact spikenav layouts, for testing the analysis scripts.

    synthetic.py spiking-run OUT.h5 [--seed S] [--trials N]   # a spiking run file with spikes
    synthetic.py validation OUT.h5                              # VALIDATION_LAYOUT.md
    synthetic.py summary OUT.h5                                 # tau_sweep.py's summary layout

The numbers are made up (no model runs); only names, shapes and dtypes are real.
"""

from __future__ import annotations

import argparse
import math
import sys

import h5py
import numpy as np

SORTING = h5py.enum_dtype({"none": 0, "by_id": 1, "by_time": 2}, basetype="u1")

MODEL_TOML = """[model]
kind = "{kind}"
description = "synthetic"

[task]
arena_cm = 80.0
goal_x_cm = 60.0
goal_y_cm = 60.0
goal_radius_cm = 8.0
step_cm = 5.0
reward_goal = 1.0
reward_wall = -0.2
max_steps = 2000

[place_cells]
layout = "grid"
n_per_side = {n_side}
spacing_cm = {spacing}
sigma_pc_cm = 6.0
rho_max_hz = 100.0

[action_cells]
n_ac = {n_ac}
sigma_ac_deg = 30.0

[theta]
evaluation_ms = 50.0
generalisation_ms = 50.0

[learning]
gamma = 0.9
eta = 0.03
tau_c_ms = 448.142

[navigation_map]
n_per_side = 9

[recording]
map_trials = [1]
"""

TASK = dict(arena_cm=80.0, goal_x_cm=60.0, goal_y_cm=60.0, goal_radius_cm=8.0, step_cm=5.0)


def write_task(f: h5py.File) -> None:
    t = f.create_group("task")
    for k, v in TASK.items():
        t.attrs[k] = float(v)


def grid_map(rng, noise_deg: float, n: int = 9) -> dict:
    L = TASK["arena_cm"]
    c = (np.arange(n) + 0.5) * L / n
    x, y = np.meshgrid(c, c, indexing="xy")
    x, y = x.ravel(), y.ravel()
    keep = np.hypot(x - TASK["goal_x_cm"], y - TASK["goal_y_cm"]) > TASK["goal_radius_cm"]
    x, y = x[keep], y[keep]
    ang = np.arctan2(TASK["goal_y_cm"] - y, TASK["goal_x_cm"] - x) + np.radians(rng.normal(0, noise_deg, x.size))
    ang = np.mod(ang, 2 * math.pi)
    return {"x_cm": x, "y_cm": y, "angle_rad": ang}


def write_map(g: h5py.Group, m: dict) -> None:
    for k, v in m.items():
        g.create_dataset(k, data=np.asarray(v, dtype=np.float64))


def spiking_run(path: str, seed: int = 1, n_trials: int = 3, n_side: int = 10, n_ac: int = 36) -> None:
    """A small spiking-model run file: trials, steps, phase times and SONATA spikes."""
    rng = np.random.default_rng(seed)
    L, gx, gy, gr = TASK["arena_cm"], TASK["goal_x_cm"], TASK["goal_y_cm"], TASK["goal_radius_cm"]
    spacing = L / n_side
    centres = (np.arange(n_side) + 0.5) * spacing
    cx, cy = np.meshgrid(centres, centres, indexing="xy")
    cx, cy = cx.ravel(), cy.ravel()
    n_pc = n_side * n_side
    phi = 2 * math.pi * np.arange(n_ac) / n_ac

    trials, steps = [], []
    pc_t, pc_i, ac_t, ac_i = [], [], [], []
    t0 = 0.0
    for k in range(1, n_trials + 1):
        while True:
            start = rng.uniform(0, L, 2)
            if math.hypot(start[0] - gx, start[1] - gy) > gr:
                break
        pos = start.copy()
        walls = 0
        n = 0
        reached = False
        while n < 400:
            to_goal = math.atan2(gy - pos[1], gx - pos[0])
            greedy = (to_goal + rng.normal(0, 0.5)) % (2 * math.pi)
            eps = 0.05 + 0.3 * (1 - math.exp(-n / 30))
            a = greedy if rng.random() > eps else rng.uniform(0, 2 * math.pi)
            # one theta cycle: evaluation [t0, t0+50), generalisation [t0+50, t0+100)
            r = np.exp(-((cx - pos[0]) ** 2 + (cy - pos[1]) ** 2) / (2 * 6.0**2))
            cnt = rng.poisson(100.0 * r * 0.1)
            for j in np.nonzero(cnt)[0]:
                pc_t.extend(rng.uniform(t0, t0 + 100, cnt[j]))
                pc_i.extend([j] * cnt[j])
            d_eval = np.angle(np.exp(1j * (phi - greedy)))
            rate_eval = 10 + 30 * np.exp(-d_eval**2 / (2 * math.radians(40) ** 2))
            cnt = rng.poisson(rate_eval * 0.05)
            for i in np.nonzero(cnt)[0]:
                ac_t.extend(rng.uniform(t0, t0 + 50, cnt[i]))
                ac_i.extend([i] * cnt[i])
            d_gen = np.angle(np.exp(1j * (phi - a)))
            rate_gen = 120 * np.exp(-d_gen**2 / (2 * math.radians(30) ** 2))
            cnt = rng.poisson(rate_gen * 0.05)
            for i in np.nonzero(cnt)[0]:
                ac_t.extend(rng.uniform(t0 + 50, t0 + 100, cnt[i]))
                ac_i.extend([i] * cnt[i])
            new = pos + TASK["step_cm"] * np.array([math.cos(a), math.sin(a)])
            hit = bool(np.any(new < 0) or np.any(new > L))
            new = np.clip(new, 0, L)
            walls += hit
            reached = math.hypot(new[0] - gx, new[1] - gy) <= gr
            reward = 1.0 if reached else (-0.2 if hit else 0.0)
            steps.append((k, pos[0], pos[1], a, greedy, eps, reward, rng.normal(0, 0.1), t0, t0 + 50, t0 + 100))
            pos = new
            n += 1
            t0 += 100.0
            if reached:
                break
        opt = max(1, math.ceil((math.hypot(start[0] - gx, start[1] - gy) - gr) / TASK["step_cm"]))
        trials.append((k, n, not reached, start[0], start[1], opt, walls))

    st = np.array(steps)
    tr = np.array(trials, dtype=object)
    with h5py.File(path, "w") as f:
        f.attrs["spikenav_version"] = "0.1.0"
        f.attrs["model"] = MODEL_TOML.format(kind="spiking", n_side=n_side, spacing=spacing, n_ac=n_ac)
        f.attrs["seed"] = np.uint64(seed)
        f.attrs["run_index"] = np.uint64(0)
        f.attrs["magic"] = np.uint32(0x0A7A)
        f.attrs["version"] = np.array([0, 1], dtype=np.uint32)
        write_task(f)
        g = f.create_group("trials")
        g["trial"] = tr[:, 0].astype(np.uint32)
        g["latency"] = tr[:, 1].astype(np.uint32)
        g["censored"] = tr[:, 2].astype(bool)
        g["start_cm"] = tr[:, 3:5].astype(np.float64)
        g["optimal_latency"] = tr[:, 5].astype(np.uint32)
        g["wall_hits"] = tr[:, 6].astype(np.uint32)
        s = f.create_group("steps")
        s["trial"] = st[:, 0].astype(np.uint32)
        s["position_cm"] = st[:, 1:3]
        for j, name in enumerate(["action_rad", "greedy_rad", "epsilon", "reward", "delta",
                                  "eval_start_ms", "generalisation_start_ms", "cycle_end_ms"]):
            s[name] = st[:, 3 + j]
        f.create_group("weights")["final"] = rng.normal(0, 0.01, (n_ac, n_pc))
        nm = f.create_group("navigation_map")
        write_map(nm, grid_map(rng, 30))
        write_map(nm.create_group("trial_1"), grid_map(rng, 60))
        sp = f.create_group("spikes")
        for pop, t, i in (("place_cells", pc_t, pc_i), ("action_cells", ac_t, ac_i)):
            t = np.asarray(t, dtype=np.float64)
            i = np.asarray(i, dtype=np.uint64)
            order = np.argsort(t, kind="stable")
            g = sp.create_group(pop)
            g.attrs.create("sorting", 2, dtype=SORTING)
            ts = g.create_dataset("timestamps", data=t[order], maxshape=(None,), chunks=True)
            ts.attrs["units"] = "ms"
            g.create_dataset("node_ids", data=i[order], maxshape=(None,), chunks=True)


def latency_curves(rng, seeds: int, trials: int, speed: float) -> np.ndarray:
    k = np.arange(trials)
    base = 12 + 400 * np.exp(-k / speed)
    return np.minimum(2000, base * rng.lognormal(0, 0.5, (seeds, trials)))


def validation(path: str) -> None:
    rng = np.random.default_rng(7)
    with h5py.File(path, "w") as f:
        write_task(f)
        v = f.create_group("validation")
        corr = np.clip(0.9 - 0.3 * np.exp(-np.arange(600) / 50) + rng.normal(0, 0.04, 600), -1, 1)
        ang = np.abs(rng.normal(0, 8, 78))
        ang[3] = np.nan
        lr = latency_curves(rng, 20, 50, 4.0)
        ls = latency_curves(rng, 20, 50, 6.0)
        attrs = dict(v1_corr_mean=float(np.mean(corr)), v1_corr_p5=float(np.percentile(corr, 5)),
                     v2_angle_mean_deg=float(np.nanmean(ang)), v2_angle_p95_deg=float(np.nanpercentile(ang, 95)),
                     v3_width_ratio=1.07, v3_centre_err_deg=2.4,
                     v4_trials_to_criterion_rate=9.0, v4_trials_to_criterion_spiking=13.5,
                     v5_map_err_rate_deg=14.2, v5_map_err_spiking_deg=21.9)
        for k, x in attrs.items():
            v.attrs[k] = float(x)
        v.attrs["v5_after_trial"] = np.int64(10)
        v.attrs["v4_criterion"] = "mean latency of 5 consecutive trials < 2 × optimal"
        v["v1/corr"] = corr
        v["v1/trial"] = np.repeat(np.arange(1, 7), 100).astype(np.uint32)
        v["v2/angle_deg"] = ang
        v["v4/latency_rate"] = lr
        v["v4/latency_spiking"] = ls
        v["v4/optimal_latency"] = rng.uniform(4, 14, (20, 50))
        write_map(v.create_group("v5/map_rate"), grid_map(rng, 15))
        m = grid_map(rng, 25)
        m["angle_rad"][5] = np.nan
        write_map(v.create_group("v5/map_spiking"), m)


def summary(path: str) -> None:
    rng = np.random.default_rng(3)
    taus = [0.0, 100.0, 200.0, 448.142, 1000.0, 2000.0, 5000.0]
    kinds, tau, seed, idx, lat, opt, ttc = [], [], [], [], [], [], []
    n_trials = 40
    i = 0
    for kind in ("rate", "spiking"):
        for t in taus:
            speed = 8.0 if t == 0 else 2.5 + 6 * abs(math.log10(t / 600.0)) + (1.5 if kind == "spiking" else 0)
            curves = latency_curves(rng, 6, n_trials, speed)
            for s, c in enumerate(curves):
                kinds.append(kind)
                tau.append(t)
                seed.append(s + 1)
                idx.append(i)
                i += 1
                lat.append(c)
                o = rng.uniform(4, 14, n_trials)
                opt.append(o)
                ok = np.nonzero(np.convolve(c < 2 * o, np.ones(5), "valid") == 5)[0]
                ttc.append(float(ok[0] + 1) if ok.size else np.nan)
    with h5py.File(path, "w") as f:
        r = f.create_group("runs")
        r.create_dataset("model_kind", data=np.array(kinds, dtype=object), dtype=h5py.string_dtype())
        r["param/learning.tau_c_ms"] = np.array(tau)
        r["seed"] = np.array(seed, dtype=np.uint64)
        r["run_index"] = np.array(idx, dtype=np.uint64)
        r["latency"] = np.array(lat)
        r["optimal_latency"] = np.array(opt)
        r["trials_to_criterion"] = np.array(ttc)
        r["trials_to_criterion"].attrs["criterion"] = "5 consecutive trials with latency < 2 × optimal"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("what", choices=["spiking-run", "validation", "summary"])
    ap.add_argument("out")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--trials", type=int, default=3)
    a = ap.parse_args(argv)
    if a.what == "spiking-run":
        spiking_run(a.out, a.seed, a.trials)
    elif a.what == "validation":
        validation(a.out)
    else:
        summary(a.out)
    print(f"wrote {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
