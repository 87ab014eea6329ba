//! `[spiking]`: parameters of the spiking implementation (SPEC §4). Shared quantities (N_AC,
//! σ_AC, ρ_max, phase lengths, τ_c, γ, η) live in their own sections of the model file.

use super::error::check;
use super::{ConfigError, ModelConfig};
use serde::{Deserialize, Serialize};

/// How the reward-prediction error reaches the synapses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DopamineMode {
    /// One pulse after each move: `w += η_s · δ̂ · c`.
    Pulse,
    /// Dopamine concentration D(t) decaying with τ_d, `dw/dt = η_s · D(t) · c(t)` (Izhikevich 2007).
    Decaying,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpikingConfig {
    /// Integration time step (ms).
    pub dt_ms: f64,
    /// LIF membrane time constant τ_m (ms).
    pub tau_m_ms: f64,
    /// Resting potential (mV).
    pub v_rest_mv: f64,
    /// Spike threshold V_θ (mV).
    pub v_threshold_mv: f64,
    /// Reset potential after a spike (mV).
    pub v_reset_mv: f64,
    /// Absolute refractory period (ms).
    pub t_ref_ms: f64,
    /// Decay of the current-based exponential synapses (ms).
    pub tau_syn_ms: f64,
    /// Evaluation-phase baseline rate of an action cell with zero input (Hz); the bias current
    /// is found from the closed-form f–I curve.
    pub baseline_rate_hz: f64,
    /// Read-out gain: extra evaluation-phase rate per unit of Q at baseline (Hz).
    pub gain_hz_per_q: f64,
    /// Smallest count (spikes) the read-out assumes for a silent cell (the inverse f–I curve is
    /// undefined at 0 Hz).
    pub readout_floor_spikes: f64,
    /// Smooth Q̂ over neighbouring action cells with the σ_AC kernel.
    pub smooth_q: bool,
    /// Zero synaptic currents and redraw membrane phases at the start of each evaluation phase.
    pub reset_at_evaluation: bool,
    /// Zero synaptic currents and redraw each membrane at a random phase of its own bump-rate
    /// firing at the start of each generalisation phase.
    pub reset_at_generalisation: bool,
    /// Whether PC→AC current flows during the generalisation phase (pre traces always run).
    pub pc_current_in_generalisation: bool,
    /// Peak rate of the generalisation bump (Hz).
    pub bump_rate_hz: f64,
    /// Bump cells with a target rate below this (Hz) get no compensation of the ring's mean
    /// drive (see `spiking::ring`).
    pub bump_min_rate_hz: f64,
    /// Lateral ring: peak local excitation, summed over the ring (mV per spike · N_AC).
    pub ring_excitation_mv: f64,
    /// Lateral ring: uniform inhibition, summed over the ring (mV per spike · N_AC).
    pub ring_inhibition_mv: f64,
    /// Width of the ring's local excitation (degrees).
    pub ring_width_deg: f64,
    /// Pre- and postsynaptic STDP trace time constants (ms).
    pub tau_plus_ms: f64,
    pub tau_minus_ms: f64,
    /// Tag increment per post spike, times the pre trace.
    pub a_plus: f64,
    /// Tag decrement per pre spike, times the post trace (0 = LTP-only tags, as the paper).
    pub a_minus: f64,
    /// η_s = η/κ with κ the analytic expected tag per unit of ²r_i·r_j (true), or η_s = η.
    pub eta_from_kappa: bool,
    pub dopamine: DopamineMode,
    /// Dopamine decay τ_d for `dopamine = "decaying"` (ms).
    pub tau_d_ms: f64,
}

impl SpikingConfig {
    pub fn validate(&self, model: &ModelConfig) -> Result<(), ConfigError> {
        let tau_m = self.tau_m_ms;
        check("spiking.tau_m_ms", tau_m, tau_m > 0.0, "> 0")?;
        check(
            "spiking.dt_ms",
            self.dt_ms,
            self.dt_ms > 0.0 && self.dt_ms <= tau_m / 10.0,
            &format!("in (0, tau_m_ms/10 = {}]", tau_m / 10.0),
        )?;
        let th = &model.theta;
        check(
            "theta.evaluation_ms",
            th.evaluation_ms,
            th.evaluation_ms >= self.dt_ms,
            &format!("≥ spiking.dt_ms = {}", self.dt_ms),
        )?;
        check(
            "theta.generalisation_ms",
            th.generalisation_ms,
            th.generalisation_ms >= self.dt_ms,
            &format!("≥ spiking.dt_ms = {}", self.dt_ms),
        )?;
        check(
            "spiking.v_threshold_mv",
            self.v_threshold_mv,
            self.v_threshold_mv > self.v_reset_mv && self.v_threshold_mv > self.v_rest_mv,
            "> v_reset_mv and > v_rest_mv",
        )?;
        check("spiking.t_ref_ms", self.t_ref_ms, self.t_ref_ms >= 0.0, "≥ 0")?;
        check("spiking.tau_syn_ms", self.tau_syn_ms, self.tau_syn_ms > 0.0, "> 0")?;
        let max_rate = if self.t_ref_ms > 0.0 { 1000.0 / self.t_ref_ms } else { f64::INFINITY };
        check(
            "spiking.baseline_rate_hz",
            self.baseline_rate_hz,
            self.baseline_rate_hz > 0.0 && self.baseline_rate_hz < max_rate,
            &format!("in (0, 1000/t_ref_ms = {max_rate})"),
        )?;
        check("spiking.gain_hz_per_q", self.gain_hz_per_q, self.gain_hz_per_q > 0.0, "> 0")?;
        check(
            "spiking.bump_rate_hz",
            self.bump_rate_hz,
            self.bump_rate_hz > 0.0 && self.bump_rate_hz < max_rate,
            &format!("in (0, 1000/t_ref_ms = {max_rate})"),
        )?;
        check("spiking.tau_plus_ms", self.tau_plus_ms, self.tau_plus_ms > 0.0, "> 0")?;
        check("spiking.tau_minus_ms", self.tau_minus_ms, self.tau_minus_ms > 0.0, "> 0")?;
        check("spiking.a_plus", self.a_plus, self.a_plus > 0.0, "> 0")?;
        check("spiking.a_minus", self.a_minus, self.a_minus >= 0.0, "≥ 0")?;
        check("spiking.tau_d_ms", self.tau_d_ms, self.tau_d_ms > 0.0, "> 0")?;
        check(
            "spiking.a_minus",
            self.a_minus,
            self.a_minus * self.tau_minus_ms < self.a_plus * self.tau_plus_ms,
            "< a_plus·tau_plus_ms/tau_minus_ms (the mean tag must grow: κ > 0)",
        )?;
        let ceiling = th.evaluation_ms / (self.t_ref_ms + self.dt_ms);
        check(
            "spiking.readout_floor_spikes",
            self.readout_floor_spikes,
            self.readout_floor_spikes > 0.0 && self.readout_floor_spikes < ceiling,
            &format!("in (0, theta.evaluation_ms/(t_ref_ms + dt_ms) = {ceiling}), the read-out's count ceiling"),
        )?;
        check("spiking.bump_min_rate_hz", self.bump_min_rate_hz, self.bump_min_rate_hz >= 0.0, "≥ 0")?;
        check("spiking.ring_width_deg", self.ring_width_deg, self.ring_width_deg > 0.0, "> 0")?;
        check("spiking.ring_excitation_mv", self.ring_excitation_mv, self.ring_excitation_mv >= 0.0, "≥ 0")?;
        check("spiking.ring_inhibition_mv", self.ring_inhibition_mv, self.ring_inhibition_mv >= 0.0, "≥ 0")?;
        for (field, v) in [("theta.evaluation_ms", th.evaluation_ms), ("theta.generalisation_ms", th.generalisation_ms)]
        {
            let steps = v / self.dt_ms;
            check(
                field,
                v,
                (steps - steps.round()).abs() < 1e-6,
                &format!("a whole number of spiking.dt_ms = {}", self.dt_ms),
            )?;
        }
        Ok(())
    }
}
