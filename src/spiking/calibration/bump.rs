//! The bump as the calibration takes it, measured from the model being run.
//!
//! κ needs to know when and how often the action cells fire in the bump phase: a post spike at
//! time s of the phase meets a pre trace that has decayed by `e^{−s/τ_+}` since the evaluation
//! (silent place cells), and a tag that will decay by `e^{−(T − s)/τ_c}` until the phase ends.
//! Nothing closed-form gives that: the ring's bump starts with a synchronous volley a few ms after
//! the theta reset and rings down to a plateau whose level and width the ring, the cue, the
//! neurons and the background set. So the calibration *simulates* it: the model's own network
//! (its [`SpikingParts`], its [`BumpPhase`]) runs `calibration_bump_phases` theta cycles with zero
//! weights — an evaluation at the baseline (only without the theta reset, which makes the bump
//! phase independent of it), then a bump phase at a random a^x — and counts the
//! action-cell spikes at each step of the bump phase. [`BumpProfile::Measured`]'s `per_step` is that count per
//! phase and per unit of `Σ_i ²r_i(a^x)`, so that `Σ_k per_step[k] g(s_k)` is the expected
//! post-spike sum `Σ_i Σ_spikes g(s)` of one phase per unit of ²r, for any weighting g: the one
//! measurement serves every τ_+, τ_-, τ_c, kernel, dopamine mode and delay, which enter κ in
//! closed form ([`super::kappa`]).
//!
//! Deterministic: the stream comes from the hash of the inputs ([`BumpInputs`]), not from a run's
//! seed, so every run of a model gets the same calibration. Computed once per distinct input set
//! per process ([`profile_for`]): an experiment that sweeps the cue recalibrates per point, one
//! that sweeps τ_c does not. Zero weights are exact for the silent place cells (the bump does
//! not see them) and for spikes without current; with current flowing the learned weights feed
//! the bump, and the calibration is that of the untrained network.

use super::super::build::SpikingParts;
use super::super::network::Phase;
use super::super::theta::BumpPhase;
use crate::config::spiking::Generalisation;
use crate::config::ModelConfig;
use crate::rng::{Purpose, RunId};
use rand::Rng;
use std::collections::HashMap;
use std::fmt::Write as _;
use std::sync::{Arc, Mutex, OnceLock};

/// The bump phase's post spikes as κ takes them.
#[derive(Debug, Clone, PartialEq)]
pub enum BumpProfile {
    /// Measured from the model's network ([`measure`]).
    Measured {
        /// Step of the bump phase (ms): spike k of `per_step` is at `s_k = (k + 1) dt`.
        dt_ms: f64,
        /// Mean action-cell spikes at the end of step k, per phase and per unit of Σ_i ²r_i.
        per_step: Vec<f64>,
    },
    /// A bump firing at `rate_hz · ²r_i` throughout the phase (`calibration_bump_rate_override_hz`,
    /// and the bench's imposed rates), integrated in closed form (a phase of any length, ∞ too).
    Flat { rate_hz: f64 },
}

impl BumpProfile {
    /// `∫_0^T F(s) e^{−a s} ds` in expected spikes per unit of ²r (F in spikes per ms): the
    /// post spikes each weighted by `e^{−a s}`, s from the start of the phase.
    pub fn from_start(&self, a: f64, t_gen_ms: f64) -> f64 {
        match self {
            Self::Measured { dt_ms, per_step } => {
                per_step.iter().enumerate().map(|(k, p)| p * (-a * (k + 1) as f64 * dt_ms).exp()).sum()
            }
            Self::Flat { rate_hz } => rate_hz / 1000.0 * exp_integral(a, t_gen_ms),
        }
    }

    /// `∫_0^T F(s) e^{−a (T − s)} ds`: each post spike weighted by `e^{−a u}`, u the time left
    /// to the end of the phase.
    pub fn to_end(&self, a: f64, t_gen_ms: f64) -> f64 {
        match self {
            Self::Measured { dt_ms, per_step } => {
                let n = per_step.len();
                per_step.iter().enumerate().map(|(k, p)| p * (-a * (n - k - 1) as f64 * dt_ms).exp()).sum()
            }
            Self::Flat { rate_hz } => rate_hz / 1000.0 * exp_integral(a, t_gen_ms),
        }
    }

    /// The post trace's LTD window for pre spikes arriving at a constant rate through the phase:
    /// `∫_0^T ⟨y(s)⟩ e^{−b (T − s)} ds` per unit of ²r, with `⟨y(s)⟩ = ∫_0^s F(u) e^{−(s−u)/τ_-} du`
    /// (the post trace restarts at the phase start) and b the tag's 1/τ.
    pub fn post_trace_to_end(&self, b: f64, tau_minus_ms: f64, t_gen_ms: f64) -> f64 {
        let k = 1.0 / tau_minus_ms - b;
        match self {
            Self::Measured { dt_ms, per_step } => {
                // A post spike at s_k adds e^{−(s − s_k)/τ_-} to y for s > s_k:
                // ∫_{s_k}^T e^{−(s − s_k)/τ_-} e^{−b(T − s)} ds = (e^{−b u} − e^{−u/τ_-})/k, u = T − s_k.
                let n = per_step.len();
                per_step
                    .iter()
                    .enumerate()
                    .map(|(i, p)| {
                        let u = (n - i - 1) as f64 * dt_ms;
                        let w = if k.abs() < 1e-12 {
                            u * (-b * u).exp()
                        } else {
                            ((-b * u).exp() - (-u / tau_minus_ms).exp()) / k
                        };
                        p * w
                    })
                    .sum()
            }
            // F constant: ⟨y(s)⟩ = F τ_- (1 − e^{−s/τ_-}), so the window is
            // F τ_- (W − e^{−bT} ∫_0^T e^{−k s} ds), W = ∫_0^T e^{−b u} du.
            Self::Flat { rate_hz } => {
                let w = exp_integral(b, t_gen_ms);
                let v = if t_gen_ms.is_finite() { (-b * t_gen_ms).exp() * exp_integral(k, t_gen_ms) } else { 0.0 };
                rate_hz / 1000.0 * tau_minus_ms * (w - v)
            }
        }
    }

    /// The bump's mass-equivalent rate (Hz): the amplitude F of the σ_AC Gaussian with the bump's
    /// spikes per phase, averaged over the phase (`bump_mass_rate_hz` of the run file).
    pub fn mass_rate_hz(&self, t_gen_ms: f64) -> f64 {
        match self {
            Self::Measured { per_step, .. } => per_step.iter().sum::<f64>() / t_gen_ms * 1000.0,
            Self::Flat { rate_hz } => *rate_hz,
        }
    }

    /// The mass-equivalent rate weighted by `e^{−a s}` (Hz): the constant rate whose post spikes
    /// would weigh as much, `∫F e^{−as} / ∫e^{−as}` (`bump_credit_rate_hz` of the run file, with
    /// a the silent pairing's q; the typed constant of earlier revisions, 233 Hz at the default).
    pub fn weighted_rate_hz(&self, a: f64, t_gen_ms: f64) -> f64 {
        self.from_start(a, t_gen_ms) / exp_integral(a, t_gen_ms) * 1000.0
    }
}

/// `∫_0^T e^{−a s} ds` (T for a = 0; 1/a for T = ∞).
pub fn exp_integral(a: f64, t_ms: f64) -> f64 {
    if a.abs() < 1e-12 {
        t_ms
    } else if t_ms.is_infinite() {
        1.0 / a
    } else {
        -(-a * t_ms).exp_m1() / a
    }
}

/// Exactly the parameters the bump measurement depends on, as TOML text (`key = value` lines,
/// floats in their shortest round-trip form): the cache key, the run file's record of what the
/// calibration was computed from, and (hashed) the seed of its stream.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct BumpInputs {
    text: String,
}

impl BumpInputs {
    /// The inputs of a validated spiking model's bump measurement.
    pub fn of(cfg: &ModelConfig) -> Self {
        let s = cfg.spiking.as_ref().expect("a spiking model has a [spiking] section");
        let mut text = String::new();
        let mut put = |k: &str, v: &dyn std::fmt::Debug| {
            let _ = writeln!(text, "{k} = {v:?}");
        };
        put("action_cells.n_ac", &cfg.action_cells.n_ac);
        put("action_cells.sigma_ac_deg", &cfg.action_cells.sigma_ac_deg);
        put("theta.evaluation_ms", &cfg.theta.evaluation_ms);
        put("theta.generalisation_ms", &cfg.theta.generalisation_ms);
        put("spiking.dt_ms", &s.dt_ms);
        put("spiking.tau_m_ms", &s.tau_m_ms);
        put("spiking.v_rest_mv", &s.v_rest_mv);
        put("spiking.v_threshold_mv", &s.v_threshold_mv);
        put("spiking.v_reset_mv", &s.v_reset_mv);
        put("spiking.t_ref_ms", &s.t_ref_ms);
        put("spiking.tau_syn_ms", &s.tau_syn_ms);
        put("spiking.baseline_rate_hz", &s.baseline_rate_hz);
        put("spiking.reset_at_evaluation", &s.reset_at_evaluation);
        put("spiking.reset_at_generalisation", &s.reset_at_generalisation);
        put("spiking.background_rate_hz", &s.background_rate_hz);
        put("spiking.background_jump_mv", &s.background_jump_mv);
        match s.generalisation {
            Generalisation::Lateral => {
                put("spiking.generalisation", &"ring");
                put("spiking.ring_excitation_mv", &s.ring_excitation_mv);
                put("spiking.ring_inhibition_mv", &s.ring_inhibition_mv);
                put("spiking.ring_width_deg", &s.ring_width_deg);
                put("spiking.ring_bias_mv", &s.ring_bias_mv);
                put("spiking.cue_mv", &s.cue_mv);
                put("spiking.cue_width_deg", &s.cue_width_deg);
                put("spiking.cue_ms", &s.cue_ms);
            }
            Generalisation::Imposed => {
                put("spiking.generalisation", &"imposed");
                put("spiking.imposed_bump_rate_hz", &s.imposed_bump_rate_hz);
            }
        }
        put("spiking.calibration_bump_phases", &s.calibration_bump_phases);
        Self { text }
    }

    pub fn text(&self) -> &str {
        &self.text
    }

    /// FNV-1a (64 bit) of the text: stable across platforms and releases.
    pub fn hash(&self) -> u64 {
        Self::hash_of(&self.text)
    }

    /// FNV-1a (64 bit) of `text`.
    pub fn hash_of(text: &str) -> u64 {
        text.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3))
    }

    /// The hash as 16 hex digits (the run file's `/calibration@hash`).
    pub fn hash_hex(&self) -> String {
        format!("{:016x}", self.hash())
    }
}

/// Simulate the bump phases of `cfg`'s network and measure its [`BumpProfile`] (see the module
/// doc). Costs `calibration_bump_phases` theta cycles without place-cell spikes.
pub fn measure(cfg: &ModelConfig, inputs: &BumpInputs) -> BumpProfile {
    let s = cfg.spiking.as_ref().expect("a spiking model has a [spiking] section");
    let steps = |ms: f64| (ms / s.dt_ms).round() as usize;
    let run = RunId::new(inputs.hash(), 0);
    let SpikingParts { geometry, readout, mut net, .. } = SpikingParts::new(cfg, run);
    let mut rng = run.stream(Purpose::Calibration);
    // The place cells stay silent in both phases: with zero weights their spikes would deliver
    // no current, and in the bump phase the post spikes are all that is counted.
    let quiet = Phase { steps: 0, pc_spikes: false, pc_current: false, lateral: false, plastic: false };
    let eval = Phase { steps: steps(cfg.theta.evaluation_ms), ..quiet };
    let gen = Phase { steps: steps(cfg.theta.generalisation_ms), lateral: true, ..quiet };
    let mut bump = BumpPhase::from_config(s, gen, steps(s.cue_ms));
    let mu_b = readout.baseline_drive_mv();
    net.log_spikes = true;
    let mut per_step = vec![0.0; gen.steps];
    let mut profile = Vec::new();
    for _ in 0..s.calibration_bump_phases {
        // With the theta reset the bump phase starts from the same state whatever came before
        // (membranes at the ring's rest, currents 0; the background is memoryless), so the
        // evaluation before it is needed only without the reset.
        if !s.reset_at_generalisation {
            if s.reset_at_evaluation {
                net.lif.reset_phases(mu_b, &mut rng);
            }
            net.lif.set_uniform_drive(mu_b);
            net.run_phase(&eval, &mut rng);
        }
        let a_x = rng.gen::<f64>() * std::f64::consts::TAU;
        let t0 = net.now_ms;
        bump.run(&mut net, &geometry, a_x, &mut rng);
        geometry.profile_into(a_x, &mut profile);
        let per_unit = 1.0 / profile.iter().sum::<f64>();
        for &t in &net.log.ac_times_ms {
            let k = ((t - t0) / s.dt_ms).round() as usize;
            per_step[k.clamp(1, gen.steps) - 1] += per_unit;
        }
    }
    let n = s.calibration_bump_phases as f64;
    per_step.iter_mut().for_each(|p| *p /= n);
    BumpProfile::Measured { dt_ms: s.dt_ms, per_step }
}

type Cache = Mutex<HashMap<BumpInputs, Arc<OnceLock<Arc<BumpProfile>>>>>;

/// The measured bump of `cfg`, computed once per distinct [`BumpInputs`] in this process (other
/// threads asking for the same inputs meanwhile wait for the one measurement), and kept on disk
/// between processes (`calibration/disk.rs`: read back bit for bit when this binary's code measured it
/// before).
pub fn profile_for(cfg: &ModelConfig, inputs: &BumpInputs) -> Arc<BumpProfile> {
    static CACHE: OnceLock<Cache> = OnceLock::new();
    let cell = {
        let mut map = CACHE.get_or_init(Default::default).lock().unwrap_or_else(|e| e.into_inner());
        map.entry(inputs.clone()).or_default().clone()
    };
    cell.get_or_init(|| {
        let stored =
            super::disk::load(inputs.text()).map(|(dt_ms, per_step)| BumpProfile::Measured { dt_ms, per_step });
        Arc::new(stored.unwrap_or_else(|| {
            let profile = measure(cfg, inputs);
            if let BumpProfile::Measured { dt_ms, per_step } = &profile {
                super::disk::store(inputs.text(), *dt_ms, per_step);
            }
            profile
        }))
    })
    .clone()
}
