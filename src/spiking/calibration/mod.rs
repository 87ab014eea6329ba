//! Calibration by credit (docs/model.md §4 "Calibration by credit"): the one home of κ, of the credit
//! profile k_n, of η_s, and of the rate twin's trace weights.
//!
//! The credit profile k_n is the expected weight change that one dopamine pulse at move t makes
//! on the pairs formed at move t − n (n = 0, 1, 2 …), per unit of δ̂ and of ²r_i·r_j. A pulse
//! `delay_ms` after the end of a bump phase meets the tags that phase left as κ(delay) per unit
//! ([`kappa::expected_tag_per_unit`], over the bump [`bump`] measures); the pairs of move t − n are n cycles T older, so
//!
//! `k_n = η_s(d) · κ(d + n T)` (pulse mode; decaying dopamine weights each kernel component by
//! its τ_dc).
//!
//! The rate model's profile is `η α^n` (α = e^{−T/τ_c}), total `η/(1 − α)`. η_s is chosen so that
//! the spiking model hands out that total:
//!
//! - exponential tag: κ(d + nT) = κ(d) α^n, so `η_s = η/κ(d)` gives `k_n = η α^n` move by move
//!   (the formula of docs/model.md §4 before kernels, operation for operation: run files unchanged);
//! - any other kernel (rise–decay): `η_s = η/(1 − α) / Σ_n κ(d + nT)`, so that Σ_n k_n is the
//!   exponential tag's with the same τ_c. κ taken at the instant of the pulse instead would
//!   weigh a tag that is still rising then (4.2× the credit at τ_c 448 ms, τ_rise 300 ms).
//!   Kernels then differ in the shape of k_n, not in how much credit one δ̂ hands out.
//!
//! The sum is closed form: κ is a sum over the kernel's exponential components, each ∝ e^{−d/τ_m}
//! in the delay, so `Σ_n κ_m(d + nT) = κ_m(d)/(1 − e^{−T/τ_m})` — the existing per-instant κ with
//! a weight per component (`StdpParams::per_unit`).
//!
//! The rate twin (shadow mode) gets the same profile: its trace weights h_n = k_n/η are the
//! kernel sampled at the pulse times of an ordinary move (d = T_eval, the evaluation at s' runs
//! between the bump phase and the pulse), the current move included ([`RateTrace`]).
//!
//! The reward delay D never enters: η_s is that of the move's own pulse time, whatever D is
//! (docs/model.md §9), or the experiment would cancel what it measures.

pub mod bump;
mod disk;
pub mod kappa;

use super::plasticity::{Component, Pairing, StdpParams, TagKernel};
use super::theta::PlaceCellGating;
use crate::config::spiking::DopamineMode;
use crate::config::ModelConfig;
use crate::rate::RateTrace;
use crate::task::record::CalibrationRecord;
use bump::{BumpInputs, BumpProfile};
use std::sync::Arc;

/// The quantities the credit of one pulse depends on.
#[derive(Debug, Clone, PartialEq)]
pub struct Calibration {
    rule: StdpParams,
    /// How pre and post spikes pair in the bump phase (`place_cells_in_generalisation`).
    pairing: Pairing,
    rho_max_hz: f64,
    /// The bump's post spikes as κ takes them: measured from the model's own bump phase, or
    /// the flat override.
    bump: Arc<BumpProfile>,
    /// What the measurement was computed from (`None` with the override).
    inputs: Option<BumpInputs>,
    t_gen_ms: f64,
    /// Time from the end of a bump phase to the pulse of an ordinary move: the evaluation at s'.
    t_eval_ms: f64,
    cycle_ms: f64,
    eta: f64,
    /// The rate model's α = e^{−T/τ_c} for the same τ_c.
    alpha: f64,
}

impl Calibration {
    /// The calibration of a validated spiking model. Panics without a `[spiking]` section.
    pub fn from_config(cfg: &ModelConfig) -> Self {
        let s = cfg.spiking.as_ref().expect("a spiking model has a [spiking] section");
        let cycle_ms = cfg.theta.cycle_ms();
        let pairing = PlaceCellGating::from_config(s.place_cells_in_generalisation, cfg.theta.evaluation_ms).pairing();
        let (bump, inputs) = match s.calibration_bump_rate_override_hz {
            rate_hz if rate_hz > 0.0 => (Arc::new(BumpProfile::Flat { rate_hz }), None),
            _ => {
                let inputs = BumpInputs::of(cfg);
                (bump::profile_for(cfg, &inputs), Some(inputs))
            }
        };
        Self {
            rule: StdpParams::from_config(cfg),
            pairing,
            rho_max_hz: cfg.place_cells.rho_max_hz,
            bump,
            inputs,
            t_gen_ms: cfg.theta.generalisation_ms,
            t_eval_ms: cfg.theta.evaluation_ms,
            cycle_ms,
            eta: cfg.learning.eta,
            alpha: cfg.learning.alpha(cycle_ms),
        }
    }

    /// The rule this calibration is for.
    pub fn rule(&self) -> &StdpParams {
        &self.rule
    }

    /// The delay from the end of a bump phase to the pulse of an ordinary (non-terminal) move.
    pub fn pulse_delay_ms(&self) -> f64 {
        self.t_eval_ms
    }

    /// κ: the expected tag per unit of ²r_i·r_j, `delay_ms` after the end of a bump phase.
    pub fn kappa(&self, delay_ms: f64) -> f64 {
        kappa::expected_tag_per_unit(&self.rule, self.pairing, self.rho_max_hz, &self.bump, self.t_gen_ms, delay_ms)
    }

    /// [`kappa::per_unit`] for this model's rule, pairing and bump.
    fn per_unit(&self, delay_ms: f64, per: impl Fn(&Component) -> f64) -> f64 {
        kappa::per_unit(&self.rule, self.pairing, self.rho_max_hz, &self.bump, self.t_gen_ms, delay_ms, per)
    }

    /// The bump's post spikes as this calibration takes them.
    pub fn bump(&self) -> &BumpProfile {
        &self.bump
    }

    /// What the bump measurement was computed from (`None` with the override).
    pub fn inputs(&self) -> Option<&BumpInputs> {
        self.inputs.as_ref()
    }

    /// What the run file records of this calibration (`/calibration`).
    pub fn record(&self) -> CalibrationRecord {
        match (&self.inputs, &*self.bump) {
            (Some(inputs), BumpProfile::Measured { dt_ms, per_step }) => CalibrationRecord {
                source: "measured".into(),
                inputs: inputs.text().into(),
                hash: inputs.hash_hex(),
                dt_ms: *dt_ms,
                bump_per_step: per_step.clone(),
            },
            (_, bump) => {
                let inputs =
                    format!("spiking.calibration_bump_rate_override_hz = {:?}\n", bump.mass_rate_hz(self.t_gen_ms));
                let hash = BumpInputs::hash_of(&inputs);
                CalibrationRecord {
                    source: "override".into(),
                    inputs,
                    hash: format!("{hash:016x}"),
                    ..Default::default()
                }
            }
        }
    }

    /// The constant bump rate (Hz) that would give this κ at the pulse of an ordinary move: the
    /// measured bump summarised as one number (`bump_credit_rate_hz` of the run file).
    pub fn credit_rate_hz(&self) -> f64 {
        let d = self.pulse_delay_ms();
        let flat = BumpProfile::Flat { rate_hz: 1.0 };
        let one_hz = kappa::expected_tag_per_unit(&self.rule, self.pairing, self.rho_max_hz, &flat, self.t_gen_ms, d);
        self.kappa(d) / one_hz
    }

    /// The weight of one kernel component in the credit per unit of η_s δ̂: 1 for a pulse, τ_dc
    /// for decaying dopamine (one unit of D acts on the component for that long).
    fn dopamine_weight(&self, c: &Component) -> f64 {
        match self.rule.dopamine {
            DopamineMode::Pulse => 1.0,
            DopamineMode::Decaying => self.rule.tau_dc_of(c),
        }
    }

    /// The expected weight change per unit of η_s δ̂ and of ²r_i·r_j, on pairs formed in a bump
    /// phase that ended `delay_ms` before the pulse: k_n/η_s for `delay_ms = d + n T`.
    pub fn weight_per_unit(&self, delay_ms: f64) -> f64 {
        match self.rule.dopamine {
            DopamineMode::Pulse => self.kappa(delay_ms),
            // One component: κ τ_dc, in this order (the formula before kernels, bit for bit).
            DopamineMode::Decaying if self.rule.components().len() == 1 => self.kappa(delay_ms) * self.rule.tau_dc_ms(),
            DopamineMode::Decaying => self.per_unit(delay_ms, |c| self.rule.tau_dc_of(c)),
        }
    }

    /// Σ_n (weight per unit at `delay_ms + n T`), in closed form per component; restricted to
    /// the components `select` weighs (1 for all).
    fn summed_per_unit(&self, delay_ms: f64, select: impl Fn(&Component) -> f64) -> f64 {
        let t = self.cycle_ms;
        self.per_unit(delay_ms, |c| self.dopamine_weight(c) * select(c) / (1.0 - (-t * c.inv_tau).exp()))
    }

    /// Whether the tag at the pulse stands for the whole trace (κ(d + nT) = κ(d) α^n): the
    /// exponential kernel, and no trace at all (τ_c = 0, tags cleared every cycle).
    fn tag_at_pulse_suffices(&self) -> bool {
        self.rule.kernel == TagKernel::Exponential
    }

    /// η_s for a pulse `delay_ms` after the end of the bump phase (T_eval for an ordinary move,
    /// 0 at the goal, where no evaluation runs): see the module doc.
    pub fn eta_s(&self, delay_ms: f64) -> f64 {
        if self.tag_at_pulse_suffices() {
            self.eta / self.weight_per_unit(delay_ms)
        } else {
            self.eta / (1.0 - self.alpha) / self.summed_per_unit(delay_ms, |_| 1.0)
        }
    }

    /// k_n: the credit one pulse `delay_ms` after its own bump phase gives the pairs n moves back.
    pub fn credit(&self, n: usize, delay_ms: f64) -> f64 {
        self.eta_s(delay_ms) * self.weight_per_unit(delay_ms + n as f64 * self.cycle_ms)
    }

    /// Σ_n k_n (closed form): η/(1 − α) for every kernel by construction.
    pub fn total_credit(&self, delay_ms: f64) -> f64 {
        self.eta_s(delay_ms) * self.summed_per_unit(delay_ms, |_| 1.0)
    }

    /// The rate twin's trace for this kernel (`None` for the exponential tag, whose twin is the
    /// paper's `p ← α p + ²r r`).
    pub fn rate_trace(&self) -> Option<RateTrace> {
        let TagKernel::RiseDecay { tau_rise_ms } = self.rule.kernel else { return None };
        let d = self.pulse_delay_ms();
        let scale = 1.0 / ((1.0 - self.alpha) * self.summed_per_unit(d, |_| 1.0));
        let is_rise = |c: &Component| c.tau_ms == tau_rise_ms;
        // h_n = A α^n + B α_rise^n: the decay and rise components' credit at the pulse.
        let a = scale * self.per_unit(d, |c| self.dopamine_weight(c) * if is_rise(c) { 0.0 } else { 1.0 });
        let b = scale * self.per_unit(d, |c| self.dopamine_weight(c) * if is_rise(c) { 1.0 } else { 0.0 });
        Some(RateTrace::new(self.alpha, (-self.cycle_ms / tau_rise_ms).exp(), a, b))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spiking(set: &[&str]) -> ModelConfig {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/models/spiking.toml");
        let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
        ModelConfig::load(std::path::Path::new(path), &set).unwrap()
    }

    /// Exponential tag: k_n = η α^n, and η_s is η/κ at the pulse, bit for bit.
    #[test]
    fn exponential_profile_is_eta_alpha_to_the_n() {
        let cfg = spiking(&[]);
        let cal = Calibration::from_config(&cfg);
        let d = cal.pulse_delay_ms();
        assert_eq!(cal.eta_s(d), cfg.learning.eta / cal.kappa(d));
        let alpha = cfg.learning.alpha(cfg.theta.cycle_ms());
        for n in 0..12 {
            let want = cfg.learning.eta * alpha.powi(n as i32);
            assert!((cal.credit(n, d) / want - 1.0).abs() < 1e-12, "n = {n}");
        }
        assert!((cal.total_credit(d) * (1.0 - alpha) / cfg.learning.eta - 1.0).abs() < 1e-12);
    }

    /// Rise–decay: total credit η/(1 − α); the rate twin's trace weights are the spiking k_n/η
    /// move by move, the current move included.
    #[test]
    fn rise_decay_total_matches_the_exponential_and_the_twin_matches_move_by_move() {
        for (tc, tr) in [(448.142, 300.0), (949.0, 300.0), (344.725, 103.417), (1950.0, 300.0)] {
            let (tc_s, tr_s) = (format!("learning.tau_c_ms={tc}"), format!("spiking.tau_rise_ms={tr}"));
            for extra in ["spiking.dopamine=pulse", "spiking.a_minus=0.3"] {
                let cfg = spiking(&["spiking.tag_kernel=rise_decay", &tc_s, &tr_s, extra]);
                let cal = Calibration::from_config(&cfg);
                let d = cal.pulse_delay_ms();
                let alpha = cfg.learning.alpha(cfg.theta.cycle_ms());
                let total: f64 = (0..4000).map(|n| cal.credit(n, d)).sum();
                let want = cfg.learning.eta / (1.0 - alpha);
                assert!((total / want - 1.0).abs() < 1e-9, "τ_c {tc}: Σ k_n {total} vs {want}");
                assert!((cal.total_credit(d) / want - 1.0).abs() < 1e-12);
                let twin = cal.rate_trace().unwrap();
                for n in 0..30 {
                    let (k, h) = (cal.credit(n, d), cfg.learning.eta * twin.weight(n));
                    assert!((k - h).abs() < 1e-12 * want, "τ_c {tc}, n = {n}: spiking {k} vs twin {h}");
                }
                assert!(twin.direct() > 0.0, "the current move gets credit");
            }
        }
    }
}
