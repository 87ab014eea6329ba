//! The `[brzosko]` section of a `model.kind = "brzosko2017"` model file: every constant of
//! Brzosko, Zannone, Schultz, Clopath & Paulsen (2017) as its original code sets it
//! (docs/brzosko2017.md; the description's table §6), with its unit in its name. Positions and
//! lengths are in the original's arbitrary units (`_au`), times in ms, rates in Hz.

use super::error::check;
use super::ConfigError;
use serde::{Deserialize, Serialize};

/// The whole model of the second kind.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BrzoskoConfig {
    pub task: BrzoskoTaskConfig,
    pub place_cells: BrzoskoPlaceCellConfig,
    pub action_neurons: Srm0Config,
    pub ring: BrzoskoRingConfig,
    pub readout: MotorReadoutConfig,
    pub plasticity: BrzoskoPlasticityConfig,
    #[serde(default)]
    pub recording: BrzoskoRecordingConfig,
}

/// One goal of the schedule: a disc rewarded from trial `from_trial` on (until the next goal's).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GoalConfig {
    pub from_trial: usize,
    pub x_au: f64,
    pub y_au: f64,
    pub radius_au: f64,
}

/// The task: an open square centred on the origin, a fixed start, the goal schedule.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BrzoskoTaskConfig {
    /// Half the side of the square arena [−h, h]² (a.u.).
    pub half_side_au: f64,
    pub start_x_au: f64,
    pub start_y_au: f64,
    /// Push back from a wall, one axis per step, x first (a.u.).
    pub wall_push_au: f64,
    /// Trial timeout (ms).
    pub timeout_ms: usize,
    /// Steps after the reward entry before the trial's closing step (ms; the original's 300).
    pub post_reward_ms: usize,
    /// Time step (ms): the original's loop is 1 ms; only 1 is allowed.
    pub dt_ms: f64,
    /// The goals in order of `from_trial`; the first from trial 1.
    pub goals: Vec<GoalConfig>,
}

/// Place cells on a square grid from −h to h (both walls included), exp(−d²/σ²) fields,
/// Bernoulli spikes with probability rate·dt per step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BrzoskoPlaceCellConfig {
    pub spacing_au: f64,
    /// σ of exp(−d²/σ²) (no factor 2: the original's form).
    pub sigma_au: f64,
    pub peak_rate_hz: f64,
}

/// SRM0 action neurons with escape noise (description §3.2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Srm0Config {
    pub n: usize,
    /// PSP scale ε₀ (mV·ms).
    pub eps0_mv_ms: f64,
    pub tau_m_ms: f64,
    pub tau_s_ms: f64,
    /// Refractory amplitude χ (mV), decaying with τ_m from the last own spike.
    pub chi_mv: f64,
    /// Escape-rate scale ρ₀ (Hz).
    pub rho0_hz: f64,
    pub theta_mv: f64,
    pub delta_u_mv: f64,
    /// "Last spike" time set at each trial reset, on the run's clock (ms): the original's −1000.
    pub last_spike_at_reset_ms: f64,
}

/// The fixed lateral ring w_jk = w₋/N + w₊ exp(ζ cos(θ_j − θ_k)) / Σ_k exp(…).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BrzoskoRingConfig {
    /// Ring sharpness ζ (the original's `psi`).
    pub zeta: f64,
    pub w_minus: f64,
    pub w_plus: f64,
}

/// Motor read-out: rate filter (τ_γ, ν_γ), population vector a = (1/N) Σ_j ρ_j a₀ (sin θ_j, cos θ_j).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotorReadoutConfig {
    /// Length of each neuron's action vector (a.u. per step at one spike per ms).
    pub a0_au: f64,
    pub tau_gamma_ms: f64,
    pub nu_gamma_ms: f64,
}

/// Symmetric STDP window into an eligibility trace; ACh online, DA at a rewarded trial's end.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BrzoskoPlasticityConfig {
    /// Window amplitude on the post-spike side (pre before post).
    pub a_pre_post: f64,
    /// Window amplitude on the pre-spike side (post before pre); the original's +1 potentiates.
    pub a_post_pre: f64,
    pub tau_pre_post_ms: f64,
    pub tau_post_pre_ms: f64,
    /// Eligibility trace τ_e (ms), reset at each trial start.
    pub tau_e_ms: f64,
    /// Dopamine learning rate η_DA (w = w_start + A_DA η_DA e at a rewarded trial's end).
    pub eta_da: f64,
    /// Acetylcholine rate η_ACh per step (w −= A_ACh η_ACh W every step while `ach`).
    pub eta_ach: f64,
    /// Acetylcholine on (+ACh) or off (−ACh).
    pub ach: bool,
    /// Dopamine magnitude A_DA (paper Fig. 4avi; 1 in the original).
    #[serde(default = "one")]
    pub a_da: f64,
    /// Acetylcholine magnitude |A_ACh| (paper Fig. 4bvi; 1 in the original).
    #[serde(default = "one")]
    pub a_ach: f64,
    pub w_init: f64,
    pub w_min: f64,
    pub w_max: f64,
}

fn one() -> f64 {
    1.0
}

/// What a run of this kind records besides its trial table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BrzoskoRecordingConfig {
    /// Keep the position every this many ms in `/steps` (1 = every step; 0 = none).
    #[serde(default = "one_usize")]
    pub position_every_ms: usize,
}

fn one_usize() -> usize {
    1
}

impl Default for BrzoskoRecordingConfig {
    fn default() -> Self {
        Self { position_every_ms: 1 }
    }
}

impl BrzoskoConfig {
    /// Check every value against its allowed range (field names as in the model file).
    pub fn validate(&self) -> Result<(), ConfigError> {
        let t = &self.task;
        let pos = |f: &str, v: f64| check(f, v, v > 0.0 && v.is_finite(), "> 0");
        pos("brzosko.task.half_side_au", t.half_side_au)?;
        let h = t.half_side_au;
        for (f, v) in [("brzosko.task.start_x_au", t.start_x_au), ("brzosko.task.start_y_au", t.start_y_au)] {
            check(f, v, v.abs() < h, "inside the arena (−half_side_au, half_side_au)")?;
        }
        check(
            "brzosko.task.wall_push_au",
            t.wall_push_au,
            t.wall_push_au >= 0.0 && t.wall_push_au < h,
            "in [0, half_side_au)",
        )?;
        check(
            "brzosko.task.timeout_ms",
            t.timeout_ms as f64,
            t.timeout_ms >= 2 && t.timeout_ms <= u32::MAX as usize,
            "in [2, 2³²−1]",
        )?;
        check(
            "brzosko.task.dt_ms",
            t.dt_ms,
            t.dt_ms == 1.0,
            "1 (the original's loop is 1 ms; its Euler factors are per step)",
        )?;
        if t.goals.is_empty() {
            return Err(ConfigError::out_of_range(
                "brzosko.task.goals",
                "[]",
                "at least one goal, the first from trial 1",
            ));
        }
        for (k, g) in t.goals.iter().enumerate() {
            let f = |name: &str| format!("brzosko.task.goals[{k}].{name}");
            let first = if k == 0 { 1 } else { t.goals[k - 1].from_trial + 1 };
            let allowed = if k == 0 {
                "1 (the first goal holds from trial 1)".to_string()
            } else {
                format!("≥ {first} (after the previous goal's)")
            };
            check(
                &f("from_trial"),
                g.from_trial as f64,
                if k == 0 { g.from_trial == 1 } else { g.from_trial >= first },
                &allowed,
            )?;
            check(&f("radius_au"), g.radius_au, g.radius_au > 0.0 && g.radius_au < h, "in (0, half_side_au)")?;
            check(&f("x_au"), g.x_au, g.x_au.abs() <= h, "in [−half_side_au, half_side_au]")?;
            check(&f("y_au"), g.y_au, g.y_au.abs() <= h, "in [−half_side_au, half_side_au]")?;
        }
        let p = &self.place_cells;
        pos("brzosko.place_cells.spacing_au", p.spacing_au)?;
        let per_side = (2.0 * h / p.spacing_au).round();
        check(
            "brzosko.place_cells.spacing_au",
            p.spacing_au,
            ((2.0 * h / p.spacing_au) - per_side).abs() < 1e-9 && per_side <= 1000.0,
            "a divisor of 2·half_side_au (the grid's outer cells lie on the walls), at most 1000 intervals",
        )?;
        pos("brzosko.place_cells.sigma_au", p.sigma_au)?;
        check(
            "brzosko.place_cells.peak_rate_hz",
            p.peak_rate_hz,
            p.peak_rate_hz > 0.0 && p.peak_rate_hz <= 1000.0,
            "in (0, 1000] (a probability per 1 ms step)",
        )?;
        let a = &self.action_neurons;
        check(
            "brzosko.action_neurons.n",
            a.n as f64,
            a.n >= 4 && a.n.is_multiple_of(4) && a.n <= 4096,
            "a multiple of 4 in [4, 4096] (walls mask headings by quarter)",
        )?;
        pos("brzosko.action_neurons.eps0_mv_ms", a.eps0_mv_ms)?;
        pos("brzosko.action_neurons.tau_s_ms", a.tau_s_ms)?;
        check(
            "brzosko.action_neurons.tau_m_ms",
            a.tau_m_ms,
            a.tau_m_ms > a.tau_s_ms && a.tau_m_ms.is_finite(),
            "> tau_s_ms",
        )?;
        check(
            "brzosko.action_neurons.tau_s_ms",
            a.tau_s_ms,
            a.tau_s_ms > 1.0,
            "> 1 (an Euler factor 1 − 1/τ per 1 ms step must be positive)",
        )?;
        check(
            "brzosko.action_neurons.chi_mv",
            a.chi_mv,
            a.chi_mv <= 0.0 && a.chi_mv.is_finite(),
            "≤ 0 (refractoriness)",
        )?;
        pos("brzosko.action_neurons.rho0_hz", a.rho0_hz)?;
        check("brzosko.action_neurons.theta_mv", a.theta_mv, a.theta_mv.is_finite(), "a finite number")?;
        pos("brzosko.action_neurons.delta_u_mv", a.delta_u_mv)?;
        check(
            "brzosko.action_neurons.last_spike_at_reset_ms",
            a.last_spike_at_reset_ms,
            a.last_spike_at_reset_ms <= 0.0 && a.last_spike_at_reset_ms.is_finite(),
            "≤ 0 (before the run starts)",
        )?;
        let r = &self.ring;
        check("brzosko.ring.zeta", r.zeta, r.zeta >= 0.0 && r.zeta <= 700.0, "in [0, 700] (exp(ζ) must be finite)")?;
        check("brzosko.ring.w_minus", r.w_minus, r.w_minus.is_finite(), "a finite number")?;
        check("brzosko.ring.w_plus", r.w_plus, r.w_plus.is_finite(), "a finite number")?;
        let m = &self.readout;
        pos("brzosko.readout.a0_au", m.a0_au)?;
        check("brzosko.readout.nu_gamma_ms", m.nu_gamma_ms, m.nu_gamma_ms > 1.0 && m.nu_gamma_ms.is_finite(), "> 1")?;
        check(
            "brzosko.readout.tau_gamma_ms",
            m.tau_gamma_ms,
            m.tau_gamma_ms > m.nu_gamma_ms && m.tau_gamma_ms.is_finite(),
            "> nu_gamma_ms",
        )?;
        let s = &self.plasticity;
        for (f, v) in [
            ("brzosko.plasticity.tau_pre_post_ms", s.tau_pre_post_ms),
            ("brzosko.plasticity.tau_post_pre_ms", s.tau_post_pre_ms),
            ("brzosko.plasticity.tau_e_ms", s.tau_e_ms),
        ] {
            check(f, v, v > 1.0 && v.is_finite(), "> 1 (ms; an Euler factor 1 − 1/τ per step)")?;
        }
        for (f, v) in [("brzosko.plasticity.a_pre_post", s.a_pre_post), ("brzosko.plasticity.a_post_pre", s.a_post_pre)]
        {
            check(f, v, v.is_finite(), "a finite number")?;
        }
        for (f, v) in [
            ("brzosko.plasticity.eta_da", s.eta_da),
            ("brzosko.plasticity.eta_ach", s.eta_ach),
            ("brzosko.plasticity.a_da", s.a_da),
            ("brzosko.plasticity.a_ach", s.a_ach),
        ] {
            check(f, v, v >= 0.0 && v.is_finite(), "≥ 0")?;
        }
        check("brzosko.plasticity.w_min", s.w_min, s.w_min.is_finite(), "a finite number")?;
        check("brzosko.plasticity.w_max", s.w_max, s.w_max >= s.w_min && s.w_max.is_finite(), "≥ w_min")?;
        check("brzosko.plasticity.w_init", s.w_init, s.w_init >= s.w_min && s.w_init <= s.w_max, "in [w_min, w_max]")?;
        Ok(())
    }

    /// Index of the goal in force in trial `trial` (1-based).
    pub fn goal_index(&self, trial: usize) -> usize {
        self.task.goals.iter().rposition(|g| g.from_trial <= trial).unwrap_or(0)
    }
}
