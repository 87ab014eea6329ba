"""docs/model.md §7's reference workload, as numbers any simulator can use (Brian2, NEST here).

The workload's own numbers are those of `BenchConfig::default()` in `src/bench.rs` (docs/model.md §7);
neuron and STDP parameters come from `models/spiking.toml`, the ring is the workload's own
(`BenchConfig`'s ring_* fields, fixed whatever the learning model's ring is), and the derived quantities
(the action cells' drive for 27.5 Hz minus the ring's mean, the PSP per unit weight, η_s) are
computed exactly as `src/bench.rs` computes them, so that every simulator runs the same
network at the same operating point. `peers.py` checks N_PC and N_AC against `spikenav bench`.

Dopamine: a pulse of random sign every segment, δ = ±|δ|, `w += η_s δ c` (spikenav, Brian2);
NEST's mapping is in nest_bench.py.
"""
from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent

# BenchConfig::default() in src/bench.rs (docs/model.md §7).
SPEC7 = dict(seconds=20.0, n_pc_per_side=20, arena_cm=80.0, sigma_pc_cm=5.0, rho_max_hz=100.0, n_ac=72,
             path_radius_cm=25.0, path_step_cm=5.0, segment_ms=100.0, tau_c_ms=500.0, dopamine_delta=0.1,
             ac_rate_hz=27.5, eta=0.03, ring_excitation_mv=30.0, ring_inhibition_mv=15.0, ring_width_deg=20.0)


@dataclass
class Workload:
    seconds: float = SPEC7["seconds"]
    seed: int = 1
    model: Path = ROOT / "models" / "spiking.toml"
    p: dict = field(default_factory=dict)

    def __post_init__(self):
        cfg = tomllib.loads(Path(self.model).read_text())
        s = cfg["spiking"]
        w = dict(SPEC7)
        self.p = w
        self.dt_ms = s["dt_ms"]
        self.tau_m_ms, self.tau_syn_ms, self.t_ref_ms = s["tau_m_ms"], s["tau_syn_ms"], s["t_ref_ms"]
        self.v_rest_mv, self.v_th_mv, self.v_reset_mv = s["v_rest_mv"], s["v_threshold_mv"], s["v_reset_mv"]
        self.a_plus, self.a_minus = s["a_plus"], s["a_minus"]
        self.tau_plus_ms, self.tau_minus_ms = s["tau_plus_ms"], s["tau_minus_ms"]
        self.tau_c_ms = w["tau_c_ms"]
        n = w["n_pc_per_side"]
        sp = w["arena_cm"] / n
        k = np.arange(n * n)
        self.centres = np.column_stack([(k % n + 0.5) * sp, (k // n + 0.5) * sp])
        self.n_pc, self.n_ac = n * n, w["n_ac"]
        self.phi = 2 * math.pi * np.arange(self.n_ac) / self.n_ac
        # Ring (src/spiking/ring.rs): w[k → i] = (E e^{−d²/2σ_r²} − I)/N_AC, no self-connection.
        d = np.abs(np.angle(np.exp(1j * (self.phi[:, None] - self.phi[None, :]))))
        inv = 1.0 / (2.0 * math.radians(w["ring_width_deg"]) ** 2)
        ring = (w["ring_excitation_mv"] * np.exp(-d * d * inv) - w["ring_inhibition_mv"]) / self.n_ac
        np.fill_diagonal(ring, 0.0)
        self.ring_mv = ring  # [pre k, post i], a jump of the synaptic current (mV)
        f = w["ac_rate_hz"]
        ring_mean = (f / 1000.0 * self.tau_syn_ms) * ring.sum(axis=0)
        self.drive_mv = self.drive_for_rate_mv(f) - ring_mean  # per action cell, above rest
        # PSP per unit weight: m/(ρ_max τ_syn), m = g / f'(μ_b) at the 100 Hz evaluation baseline.
        mu_b = self.drive_for_rate_mv(s["baseline_rate_hz"])
        mv_per_q = s["gain_hz_per_q"] / self.rate_slope_hz_per_mv(mu_b)
        self.psp_mv_per_weight = mv_per_q / (w["rho_max_hz"] / 1000.0 * self.tau_syn_ms)
        pair = self.a_plus * self.tau_plus_ms - self.a_minus * self.tau_minus_ms
        kappa = pair * w["rho_max_hz"] / 1000.0 * f / 1000.0 * self.tau_c_ms
        self.eta_s = w["eta"] / kappa
        self.segments = int(round(self.seconds * 1000.0 / w["segment_ms"]))
        th = np.arange(self.segments) * (w["path_step_cm"] / w["path_radius_cm"])
        c = w["arena_cm"] / 2
        self.path = np.column_stack([c + w["path_radius_cm"] * np.cos(th), c + w["path_radius_cm"] * np.sin(th)])
        rng = np.random.default_rng(self.seed)
        self.delta = np.where(rng.random(self.segments) < 0.5, w["dopamine_delta"], -w["dopamine_delta"])

    def drive_for_rate_mv(self, rate_hz: float) -> float:
        t_int = 1000.0 / rate_hz - self.t_ref_ms
        e = math.exp(-t_int / self.tau_m_ms)
        return (self.v_th_mv - self.v_reset_mv * e) / (1.0 - e) - self.v_rest_mv

    def rate_hz(self, drive_mv: float) -> float:
        u = self.v_rest_mv + drive_mv
        if u <= self.v_th_mv:
            return 0.0
        return 1000.0 / (self.t_ref_ms + self.tau_m_ms * math.log((u - self.v_reset_mv) / (u - self.v_th_mv)))

    def rate_slope_hz_per_mv(self, drive_mv: float) -> float:
        u = self.v_rest_mv + drive_mv
        f = self.rate_hz(drive_mv) / 1000.0
        return 1000.0 * f * f * self.tau_m_ms * (1.0 / (u - self.v_th_mv) - 1.0 / (u - self.v_reset_mv))

    def pc_rates_hz(self) -> np.ndarray:
        """segments × N_PC: ρ_max e^{−|x − c_j|²/2σ²} along the path."""
        d2 = ((self.path[:, None, :] - self.centres[None, :, :]) ** 2).sum(axis=2)
        return self.p["rho_max_hz"] * np.exp(-d2 / (2 * self.p["sigma_pc_cm"] ** 2))

    def report(self, simulator: str, wall_s: float, pc_spikes: int, ac_spikes: int, **extra) -> dict:
        sim_s = self.segments * self.p["segment_ms"] / 1000.0
        events = pc_spikes * self.n_ac + ac_spikes * self.n_pc
        return dict(simulator=simulator, n_pc=self.n_pc, n_ac=self.n_ac, sim_s=sim_s, wall_s=wall_s,
                    realtime_factor=sim_s / wall_s, pc_spikes_per_sim_s=pc_spikes / sim_s,
                    ac_spikes_per_sim_s=ac_spikes / sim_s, ac_rate_hz=ac_spikes / sim_s / self.n_ac,
                    synaptic_events_per_sim_s=events / sim_s, synaptic_events_per_s=events / wall_s, **extra)
