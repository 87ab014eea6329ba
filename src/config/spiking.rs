//! `[spiking]`: parameters of the spiking implementation (docs/model.md §4). Shared quantities (N_AC,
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

/// How an STDP event reaches the tag (docs/model.md §8).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum TagKernelKind {
    /// The event adds to c; `dc/dt = −c/τ_c` (docs/model.md §4).
    #[default]
    Exponential,
    /// The event adds to a precursor e; `de/dt = −e/τ_rise`, `dc/dt = e/τ_rise − c/τ_c`.
    RiseDecay,
}

fn default_tau_rise_ms() -> f64 {
    300.0
}

/// What shapes the generalisation-phase activity bump (docs/model.md §4).
/// Which action the agent executes after the bump phase (`[spiking] executed_action`); the
/// engine's side is `spiking::theta::executed`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum ExecutedAction {
    /// The cued a^x (greedy or exploratory), whatever the bump did: the paper's algorithm.
    #[default]
    Cued,
    /// The population vector of the bump's spike counts (Vasilaki et al. 2009, Frémaux et al.
    /// 2013 read the action from the ring): where learned PC→AC drive pulls the bump
    /// (`place_cells_in_generalisation = "current"`), the agent goes there, so the tags credit
    /// the action taken. a^x when the bump phase has no spike.
    Bump,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Generalisation {
    /// The lateral ring makes the bump: a uniform subthreshold bias, a weak broad cue at a^x
    /// that selects where the bump forms, and the ring's Mexican-hat connectivity that makes
    /// its shape and keeps it (an attractor). The default; `"ring"` in model files.
    #[serde(rename = "ring")]
    Lateral,
    /// An *imposed* bump: each cell gets the constant drive that gives it its target rate
    /// `imposed_bump_rate_hz · ²r_i` (inverse f–I curve) minus the ring's mean input; the ring does
    /// no work. Kept as a reference.
    Imposed,
}

/// What the place cells do in the generalisation (bump) phase (`[spiking]
/// place_cells_in_generalisation`); the engine's side is `spiking::theta`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PlaceCellsInGeneralisation {
    /// The paper's theta gating (section II): no place-cell spikes in the bump phase. The pre
    /// traces the evaluation phase left decay through it; tags grow where post spikes of the bump
    /// meet them (causal pairing across the phase boundary).
    Silent,
    /// A device: place cells keep spiking into the pre traces but deliver no current, so pre and
    /// post trains are independent and timing plays no role in the tags.
    SpikesWithoutCurrent,
    /// Place cells spike and their current flows: the learned weights drive the bump too.
    Current,
}

/// Where Q̂ comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ReadoutMode {
    /// From the evaluation-phase spike counts (the model).
    Counts,
    /// A control, not a model: Q̂ = Σ_j w_ij r_j computed from the weights (smoothed as the
    /// counts would be), the spikes of the evaluation phase ignored. Isolates what the
    /// read-out's count noise does to learning (docs/validation.md, V4).
    Analytic,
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
    /// Q̂ from spike counts, or the analytic control.
    pub readout: ReadoutMode,
    /// Zero synaptic currents and redraw membrane phases at the start of each evaluation phase.
    pub reset_at_evaluation: bool,
    /// Zero synaptic currents and redraw each membrane at a random phase of its own bump-rate
    /// firing at the start of each generalisation phase.
    pub reset_at_generalisation: bool,
    /// What the place cells do in the generalisation phase: silent, spikes without current, or
    /// spikes with current.
    pub place_cells_in_generalisation: PlaceCellsInGeneralisation,
    /// What makes the generalisation bump: the ring (attractor) or an imposed profile.
    pub generalisation: Generalisation,
    /// Which action is executed: the cued a^x or the bump's population vector.
    #[serde(default)]
    pub executed_action: ExecutedAction,
    /// Ring mode: uniform drive of every action cell in the bump phase (mV), below rheobase so
    /// that the ring rests without a cue.
    pub ring_bias_mv: f64,
    /// Ring mode: peak of the cue drive at a^x (mV), Gaussian over the preferred directions.
    pub cue_mv: f64,
    /// Ring mode: width of the cue (degrees).
    pub cue_width_deg: f64,
    /// Ring mode: how long the cue is on from the start of the bump phase (ms).
    pub cue_ms: f64,
    /// Background input of the action cells: rate of each of its excitatory and inhibitory
    /// Poisson trains (Hz); 0 = none.
    pub background_rate_hz: f64,
    /// Background input: current jump per event (mV), + for excitatory, − for inhibitory.
    pub background_jump_mv: f64,
    /// Imposed mode: the target peak rate of the imposed bump (Hz), `imposed_bump_rate_hz · ²r_i`
    /// per cell. A parameter of the control, not a measurement: κ takes the bump as the
    /// calibration measures it in either mode.
    pub imposed_bump_rate_hz: f64,
    /// Theta cycles the calibration simulates to measure the bump phase's post spikes
    /// (`spiking::calibration::bump`): its cost, and its precision (the bump's mass varies by
    /// ≈ 8 % from phase to phase, so 1000 phases give κ to ≈ 0.3 %).
    pub calibration_bump_phases: usize,
    /// An override of the measured bump (Hz): κ then takes a bump firing at this rate · ²r_i
    /// throughout the phase, whatever the model's bump does. For reproducing a calibration by
    /// hand; 0 (the shipped models) = the measured bump.
    pub calibration_bump_rate_override_hz: f64,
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
    /// Tag decrement per pre spike, times the post trace (0 = LTP-only tags, as the paper;
    /// negative = potentiation for post-before-pre pairs, an anti-causal control).
    pub a_minus: f64,
    /// η_s = η/κ with κ the analytic expected tag per unit of ²r_i·r_j (true), or η_s = η.
    pub eta_from_kappa: bool,
    pub dopamine: DopamineMode,
    /// Dopamine decay τ_d for `dopamine = "decaying"` (ms).
    pub tau_d_ms: f64,
    /// Tag kernel: `exponential` (default) or `rise_decay` (docs/model.md §8).
    #[serde(default)]
    pub tag_kernel: TagKernelKind,
    /// τ_rise of the `rise_decay` kernel's precursor (ms); unused by `exponential`.
    #[serde(default = "default_tau_rise_ms")]
    pub tau_rise_ms: f64,
    /// Dopamine baseline b of the decaying mode: `dw/dt = η_s (D − b) c` (NEST's
    /// `stdp_dopamine_synapse`); 0 for the pulse mode.
    #[serde(default)]
    pub dopamine_baseline: f64,
    /// Weight bounds `[w_min, w_max]` (rate-model units), or `[]` for none.
    #[serde(default)]
    pub weight_bounds: Vec<f64>,
}

/// The highest rate a LIF cell reaches, 1/t_ref (Hz; infinite without refractoriness): the
/// limit of the f–I curve, which the configured rates must stay below. The one home of this
/// formula ([`crate::spiking::lif::LifParams::max_rate_hz`] is it for a population).
pub fn max_rate_hz(t_ref_ms: f64) -> f64 {
    if t_ref_ms > 0.0 {
        1000.0 / t_ref_ms
    } else {
        f64::INFINITY
    }
}

/// Longest STDP trace time constant τ_± accepted (ms): 10 s, 500 times the shipped 20 ms and
/// longer than any theta cycle's phases. The calibration of κ and η_s integrates the STDP
/// window against the theta cycle; a τ beyond every time scale of the cycle only makes those
/// integrals overflow (τ_+ = 1e300 gave NaN weights at step 12), so it is refused by name here.
const MAX_STDP_TAU_MS: f64 = 1.0e4;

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
        let max_rate = max_rate_hz(self.t_ref_ms);
        check(
            "spiking.baseline_rate_hz",
            self.baseline_rate_hz,
            self.baseline_rate_hz > 0.0 && self.baseline_rate_hz < max_rate,
            &format!("in (0, 1000/t_ref_ms = {max_rate})"),
        )?;
        check("spiking.gain_hz_per_q", self.gain_hz_per_q, self.gain_hz_per_q > 0.0, "> 0")?;
        check(
            "spiking.imposed_bump_rate_hz",
            self.imposed_bump_rate_hz,
            self.imposed_bump_rate_hz > 0.0 && self.imposed_bump_rate_hz < max_rate,
            &format!("in (0, 1000/t_ref_ms = {max_rate})"),
        )?;
        let phases = self.calibration_bump_phases as f64;
        check(
            "spiking.calibration_bump_phases",
            phases,
            (100.0..=1e6).contains(&phases),
            "in [100, 1000000] (fewer phases leave κ uncertain by more than 1 %)",
        )?;
        let f = self.calibration_bump_rate_override_hz;
        check(
            "spiking.calibration_bump_rate_override_hz",
            f,
            f >= 0.0 && f < max_rate,
            &format!("in [0, 1000/t_ref_ms = {max_rate}) (0 = the measured bump)"),
        )?;
        check("spiking.cue_width_deg", self.cue_width_deg, self.cue_width_deg > 0.0, "> 0")?;
        check("spiking.cue_mv", self.cue_mv, self.cue_mv >= 0.0, "≥ 0")?;
        check(
            "spiking.cue_ms",
            self.cue_ms,
            self.cue_ms > 0.0 && self.cue_ms <= th.generalisation_ms,
            &format!("in (0, theta.generalisation_ms = {}]", th.generalisation_ms),
        )?;
        let rheo = self.v_threshold_mv - self.v_rest_mv;
        check(
            "spiking.ring_bias_mv",
            self.ring_bias_mv,
            self.ring_bias_mv >= 0.0 && self.ring_bias_mv < rheo,
            &format!("in [0, rheobase v_threshold_mv − v_rest_mv = {rheo}) (the ring must rest without a cue)"),
        )?;
        check("spiking.background_rate_hz", self.background_rate_hz, self.background_rate_hz >= 0.0, "≥ 0")?;
        check("spiking.background_jump_mv", self.background_jump_mv, self.background_jump_mv >= 0.0, "≥ 0")?;
        for (field, tau) in [("spiking.tau_plus_ms", self.tau_plus_ms), ("spiking.tau_minus_ms", self.tau_minus_ms)] {
            check(field, tau, tau > 0.0 && tau <= MAX_STDP_TAU_MS, &format!("in (0, {MAX_STDP_TAU_MS}] ms"))?;
        }
        check("spiking.a_plus", self.a_plus, self.a_plus >= 0.0, "≥ 0")?;
        check("spiking.a_minus", self.a_minus, self.a_minus.is_finite(), "finite (< 0: anti-causal potentiation)")?;
        let rule = super::RuleConfig::of_model(model).expect("validating the [spiking] section of this model");
        rule.validate(&|k| match k {
            "tau_c_ms" => "learning.tau_c_ms".to_string(),
            k => format!("spiking.{k}"),
        })?;
        check(
            "spiking.a_minus",
            self.a_minus,
            self.a_minus * self.tau_minus_ms < self.a_plus * self.tau_plus_ms,
            "< a_plus·tau_plus_ms/tau_minus_ms (the mean tag must grow: κ > 0)",
        )?;
        if self.place_cells_in_generalisation == PlaceCellsInGeneralisation::Silent && self.eta_from_kappa {
            check(
                "spiking.a_plus",
                self.a_plus,
                self.a_plus > 0.0,
                "> 0 with place_cells_in_generalisation = \"silent\" and eta_from_kappa = true (no place-cell \
                 spike in the plastic phase, so only A_+ makes tags: κ > 0)",
            )?;
        }
        let ceiling = th.evaluation_ms / (self.t_ref_ms + self.dt_ms);
        check(
            "spiking.readout_floor_spikes",
            self.readout_floor_spikes,
            self.readout_floor_spikes > 0.0 && self.readout_floor_spikes < ceiling,
            &format!("in (0, theta.evaluation_ms/(t_ref_ms + dt_ms) = {ceiling}), the read-out's count ceiling"),
        )?;
        check("spiking.ring_width_deg", self.ring_width_deg, self.ring_width_deg > 0.0, "> 0")?;
        check("spiking.ring_excitation_mv", self.ring_excitation_mv, self.ring_excitation_mv >= 0.0, "≥ 0")?;
        check("spiking.ring_inhibition_mv", self.ring_inhibition_mv, self.ring_inhibition_mv >= 0.0, "≥ 0")?;
        for (field, v) in [
            ("theta.evaluation_ms", th.evaluation_ms),
            ("theta.generalisation_ms", th.generalisation_ms),
            ("spiking.cue_ms", self.cue_ms),
        ] {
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
