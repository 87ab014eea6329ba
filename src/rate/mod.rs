//! The paper's rate-based model (SPEC §3, paper section II), the reference that the spiking
//! model is checked against. Each equation has one function here, named as in the paper:
//!
//! | step | equation | function |
//! |---|---|---|
//! | 1 | `Q_i = Σ_j w_ij r_j` | [`action_values`] |
//! | 2 | a^o = population-vector angle of Q | [`ActionRing::population_vector`] |
//! | 4–5 | `p_ij ← α p_ij + ²r_i r_j` | [`update_trace`] |
//! | 4–5, `rise_decay` | `p ← α p + k(α − α_rise) e`, `e ← α_rise e + ²r r` (SPEC §8) | [`update_trace_rise_decay`] |
//! | 7 | `δ = R + γ Q(s', a^o(s')) − Q(s, a^x)` | [`td_error`] |
//! | 8 | `w_ij ← w_ij + η δ p_ij` | [`update_weights`] |
//!
//! With a reward delay D > 0 (SPEC §9) step 8 applies δ_t later, with the trace as it stands
//! then: [`delay`].

pub mod delay;

pub use delay::DelayedDopamine;

use crate::cells::{ActionRing, PlaceCells};
use crate::config::ModelConfig;
use crate::rng::{Purpose, RunId};
use crate::task::{Agent, Outcome, Recorder, WeightsView};
use std::borrow::Cow;

/// `Q_i = Σ_j w_ij r_j` for the row-major N_AC × N_PC matrix `w`.
pub fn action_values(w: &[f64], r: &[f64], q: &mut Vec<f64>) {
    let n_pc = r.len();
    q.clear();
    q.extend(w.chunks_exact(n_pc).map(|row| row.iter().zip(r).map(|(a, b)| a * b).sum::<f64>()));
}

/// Eligibility trace `p_ij ← α p_ij + ²r_i r_j`, with ²r the generalisation profile.
pub fn update_trace(p: &mut [f64], alpha: f64, profile: &[f64], r: &[f64]) {
    let n_pc = r.len();
    for (row, &g) in p.chunks_exact_mut(n_pc).zip(profile) {
        for (pij, &rj) in row.iter_mut().zip(r) {
            *pij = alpha * *pij + g * rj;
        }
    }
}

/// The second-order trace of the `rise_decay` tag kernel (SPEC §8): the input enters a
/// precursor e, which feeds p, `p_ij ← α p_ij + coupling · e_ij`, `e_ij ← α_rise e_ij + ²r_i r_j`,
/// with `coupling = k (α − α_rise)` from [`crate::config::SpikingConfig::rise_decay_trace`].
pub fn update_trace_rise_decay(
    p: &mut [f64],
    e: &mut [f64],
    (alpha, alpha_rise, coupling): (f64, f64, f64),
    profile: &[f64],
    r: &[f64],
) {
    let n_pc = r.len();
    for ((row_p, row_e), &g) in p.chunks_exact_mut(n_pc).zip(e.chunks_exact_mut(n_pc)).zip(profile) {
        for ((pij, eij), &rj) in row_p.iter_mut().zip(row_e.iter_mut()).zip(r) {
            *pij = alpha * *pij + coupling * *eij;
            *eij = alpha_rise * *eij + g * rj;
        }
    }
}

/// TD error `δ = R + γ Q(s', a^o(s')) − Q(s, a^x)`; `q_next = None` at the goal (terminal:
/// no bootstrap term).
pub fn td_error(reward: f64, gamma: f64, q_next: Option<f64>, q_taken: f64) -> f64 {
    reward + gamma * q_next.unwrap_or(0.0) - q_taken
}

/// `w_ij ← w_ij + η δ p_ij`.
pub fn update_weights(w: &mut [f64], eta: f64, delta: f64, p: &[f64]) {
    let k = eta * delta;
    for (wij, pij) in w.iter_mut().zip(p) {
        *wij += k * pij;
    }
}

/// Q at the greedy direction of `q`: the interpolated value at a^o, or, where the population
/// vector is zero and the next action would be a uniformly random direction, the mean of Q
/// (its expectation under that random direction).
pub fn greedy_value(ring: &ActionRing, q: &[f64]) -> f64 {
    match ring.population_vector(q) {
        Some(a_o) => ring.interpolate(q, a_o),
        None => q.iter().sum::<f64>() / q.len() as f64,
    }
}

/// The rate-based agent.
#[derive(Debug, Clone)]
pub struct RateAgent {
    place: PlaceCells,
    ring: ActionRing,
    alpha: f64,
    gamma: f64,
    eta: f64,
    /// Weights w_ij, row-major N_AC × N_PC, starting at 0.
    w: Vec<f64>,
    /// Eligibility trace p_ij, same layout.
    p: Vec<f64>,
    /// `rise_decay` kernel (read from `[spiking]`, so shadow mode follows the spiking model):
    /// (α_rise, coupling) and the precursor e, same layout as p.
    rise: Option<(f64, f64)>,
    e: Vec<f64>,
    /// Place-cell rates ¹r^PC at the current position.
    r: Vec<f64>,
    /// Action values Q_i at the current position.
    q: Vec<f64>,
    /// Q(s, a^x) of the executed action.
    q_taken: f64,
    profile: Vec<f64>,
    /// Place-cell rates at s', computed for the bootstrap term; the next evaluation is at s'
    /// and takes them instead of computing them again.
    scratch_r: Vec<f64>,
    /// The position `scratch_r` belongs to.
    scratch_r_at: Option<[f64; 2]>,
    scratch_q: Vec<f64>,
    /// δs on their way (reward delay D; applied at once when D = 0).
    delayed: DelayedDopamine,
    /// Steps taken since the run began.
    step: u64,
}

impl RateAgent {
    pub fn new(cfg: &ModelConfig, run: RunId) -> Self {
        let mut layout = run.stream(Purpose::Layout);
        let place = PlaceCells::new(&cfg.place_cells, cfg.task.arena_cm, &mut layout);
        let ring = ActionRing::new(cfg.action_cells.n_ac, cfg.action_cells.sigma_ac_deg);
        let n = ring.len() * place.len();
        let rise = cfg.spiking.as_ref().and_then(|s| s.rise_decay_trace(cfg.learning.tau_c_ms, cfg.theta.cycle_ms()));
        let alpha = cfg.learning.alpha(cfg.theta.cycle_ms());
        Self {
            e: if rise.is_some() { vec![0.0; n] } else { Vec::new() },
            rise,
            delayed: DelayedDopamine::new(cfg.learning.dopamine_delay_ms, cfg.theta.cycle_ms(), alpha),
            step: 0,
            alpha,
            gamma: cfg.learning.gamma,
            eta: cfg.learning.eta,
            w: vec![0.0; n],
            p: vec![0.0; n],
            r: Vec::new(),
            q: Vec::new(),
            q_taken: 0.0,
            profile: Vec::new(),
            scratch_r: Vec::new(),
            scratch_r_at: None,
            scratch_q: Vec::new(),
            place,
            ring,
        }
    }

    pub fn place_cells(&self) -> &PlaceCells {
        &self.place
    }
    pub fn ring(&self) -> &ActionRing {
        &self.ring
    }
    /// The trace factor α = exp(−T_cycle/τ_c).
    pub fn alpha(&self) -> f64 {
        self.alpha
    }
    /// The eligibility trace p (row-major N_AC × N_PC).
    pub fn trace(&self) -> &[f64] {
        &self.p
    }
    /// Q at the current position.
    pub fn q(&self) -> &[f64] {
        &self.q
    }
    /// Q(s, a^x) of the last executed action.
    pub fn q_taken(&self) -> f64 {
        self.q_taken
    }
    /// Number of δs not yet applied (reward delay).
    pub fn pending_dopamine(&self) -> usize {
        self.delayed.len()
    }
    /// Replace the weights (validation: freeze a given weight matrix).
    pub fn set_weights(&mut self, w: &[f64]) {
        self.w.copy_from_slice(w);
    }
    /// Q at `position` with the current weights.
    pub fn q_at(&self, position: [f64; 2]) -> Vec<f64> {
        let (mut r, mut q) = (Vec::new(), Vec::new());
        self.place.rates_into(position, &mut r);
        action_values(&self.w, &r, &mut q);
        q
    }
}

impl Agent for RateAgent {
    fn begin_trial(&mut self, _trial: usize, _record_spikes: bool, rec: &mut dyn Recorder) {
        self.end_trial(rec);
        self.p.iter_mut().for_each(|x| *x = 0.0);
        self.e.iter_mut().for_each(|x| *x = 0.0);
        self.scratch_r_at = None;
    }

    fn evaluate(&mut self, position: [f64; 2], _rec: &mut dyn Recorder) -> Option<f64> {
        if self.scratch_r_at.take() == Some(position) {
            std::mem::swap(&mut self.r, &mut self.scratch_r);
        } else {
            self.place.rates_into(position, &mut self.r);
        }
        action_values(&self.w, &self.r, &mut self.q);
        self.ring.population_vector(&self.q)
    }

    fn act(&mut self, a_x: f64, _rec: &mut dyn Recorder) {
        self.q_taken = self.ring.interpolate(&self.q, a_x);
        self.ring.profile_into(a_x, &mut self.profile);
        match self.rise {
            None => update_trace(&mut self.p, self.alpha, &self.profile, &self.r),
            Some((alpha_rise, coupling)) => {
                let a = (self.alpha, alpha_rise, coupling);
                update_trace_rise_decay(&mut self.p, &mut self.e, a, &self.profile, &self.r)
            }
        }
    }

    fn learn(&mut self, outcome: &Outcome, _rec: &mut dyn Recorder) -> f64 {
        // The bootstrap term uses the weights before this step's update.
        let q_next = if outcome.terminal {
            self.scratch_r_at = None;
            None
        } else {
            self.place.rates_into(outcome.position, &mut self.scratch_r);
            self.scratch_r_at = Some(outcome.position);
            action_values(&self.w, &self.scratch_r, &mut self.scratch_q);
            Some(greedy_value(&self.ring, &self.scratch_q))
        };
        let delta = td_error(outcome.reward, self.gamma, q_next, self.q_taken);
        // `w ← w + η δ p`, then p (and e) cleared after a direct reward: now (D = 0) or D later.
        self.delayed.push(self.step, delta, outcome.direct_reward);
        self.delayed.deliver_due(self.step, &mut self.w, &mut self.p, &mut self.e, self.eta);
        self.step += 1;
        delta
    }

    fn end_trial(&mut self, _rec: &mut dyn Recorder) {
        if !self.delayed.is_empty() {
            self.delayed.rest(self.step - 1, &mut self.w, &mut self.p, &mut self.e, self.eta);
        }
    }

    fn greedy_direction(&mut self, position: [f64; 2]) -> Option<f64> {
        let q = self.q_at(position);
        self.ring.population_vector(&q)
    }

    fn weights(&self) -> WeightsView<'_> {
        WeightsView { n_ac: self.ring.len(), n_pc: self.place.len(), data: Cow::Borrowed(&self.w) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trace_recursion_matches_a_hand_computed_three_step_example() {
        // 2 action cells × 2 place cells, α = 0.5.
        let mut p = vec![0.0; 4];
        let steps = [([1.0, 0.5], [0.2, 1.0]), ([0.0, 1.0], [1.0, 0.0]), ([0.5, 0.5], [0.4, 0.6])];
        for (g, r) in steps {
            update_trace(&mut p, 0.5, &g, &r);
        }
        // p = 0.25·g1⊗r1 + 0.5·g2⊗r2 + g3⊗r3, by hand:
        // row 0: 0.25·1·[0.2,1] + 0.5·0·[1,0] + 0.5·[0.4,0.6] = [0.25, 0.55]
        // row 1: 0.25·0.5·[0.2,1] + 0.5·1·[1,0] + 0.5·[0.4,0.6] = [0.725, 0.425]
        let expect = [0.25, 0.55, 0.725, 0.425];
        for (a, b) in p.iter().zip(expect) {
            assert!((a - b).abs() < 1e-12, "{p:?}");
        }
    }

    #[test]
    fn delta_has_no_bootstrap_at_the_goal() {
        assert_eq!(td_error(1.0, 0.9, None, 0.25), 0.75);
        assert!((td_error(0.0, 0.9, Some(0.5), 0.25) - 0.2).abs() < 1e-12);
    }

    #[test]
    fn action_values_and_weight_update() {
        let w = vec![1.0, 2.0, 3.0, 4.0];
        let mut q = vec![];
        action_values(&w, &[0.5, 1.0], &mut q);
        assert_eq!(q, vec![2.5, 5.5]);
        let mut w = w;
        update_weights(&mut w, 0.1, -2.0, &[1.0, 0.0, 0.5, 2.0]);
        assert_eq!(w, vec![0.8, 2.0, 2.9, 3.6]);
    }

    fn model() -> ModelConfig {
        let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/models/rate.toml")).unwrap();
        ModelConfig::from_toml_str(&text, &[]).unwrap()
    }

    #[test]
    fn goal_step_uses_no_bootstrap_and_clears_the_trace() {
        let cfg = model();
        let mut agent = RateAgent::new(&cfg, RunId::new(1, 0));
        let mut rec = crate::task::NullRecorder;
        agent.begin_trial(1, false, &mut rec);
        assert_eq!(agent.evaluate([55.0, 60.0], &mut rec), None, "zero weights: no direction");
        agent.act(0.0, &mut rec);
        let terminal = Outcome { position: [60.0, 60.0], reward: 1.0, terminal: true, direct_reward: true };
        assert_eq!(agent.learn(&terminal, &mut rec), 1.0, "δ = R − Q(s,a^x) = 1 with Q = 0");
        assert!(agent.trace().iter().all(|&x| x == 0.0), "trace cleared on direct reward");
        // Learned: Q at s for a^x = 0 is now positive and a^o points that way.
        let a_o = agent.greedy_direction([55.0, 60.0]).unwrap();
        assert!(crate::cells::action::circular_distance(a_o, 0.0) < 1e-6);
        // A non-terminal step next to the goal bootstraps from Q(s', a^o(s')) > 0.
        agent.begin_trial(2, false, &mut rec);
        agent.evaluate([45.0, 60.0], &mut rec);
        agent.act(0.0, &mut rec);
        let q_next = greedy_value(agent.ring(), &agent.q_at([55.0, 60.0]));
        let q_taken = agent.q_taken();
        let step = Outcome { position: [55.0, 60.0], reward: 0.0, terminal: false, direct_reward: false };
        let delta = agent.learn(&step, &mut rec);
        assert!((delta - (0.9 * q_next - q_taken)).abs() < 1e-12 && delta > 0.0);
    }

    /// The rise–decay trace: one unit of input gives p_n = k (α^n − α_rise^n), the spiking
    /// kernel sampled once per cycle (SPEC §8).
    #[test]
    fn rise_decay_trace_samples_the_kernel() {
        let (tc, tr, cycle) = (1000.0f64, 300.0f64, 100.0f64);
        let (alpha, alpha_r) = ((-cycle / tc).exp(), (-cycle / tr).exp());
        let k = tc / (tc - tr);
        let coupling = k * (alpha - alpha_r);
        let (mut p, mut e) = (vec![0.0], vec![0.0]);
        update_trace_rise_decay(&mut p, &mut e, (alpha, alpha_r, coupling), &[1.0], &[1.0]);
        assert_eq!(p[0], 0.0);
        for n in 1..40 {
            update_trace_rise_decay(&mut p, &mut e, (alpha, alpha_r, coupling), &[0.0], &[0.0]);
            let want = k * (alpha.powi(n) - alpha_r.powi(n));
            assert!((p[0] - want).abs() < 1e-12, "n = {n}: {} vs {want}", p[0]);
        }
    }

    /// A spiking model with the rise–decay kernel gives its rate twin (shadow mode) the
    /// second-order trace: after one step the input sits in the precursor, p is still 0, and
    /// one step later p = k (α − α_rise) ²r r.
    #[test]
    fn shadow_rate_model_follows_the_spiking_kernel() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/models/spiking.toml");
        let set = ["spiking.tag_kernel=rise_decay".to_string()];
        let cfg = ModelConfig::load(std::path::Path::new(path), &set).unwrap();
        let mut agent = RateAgent::new(&cfg, RunId::new(1, 0));
        let mut rec = crate::task::NullRecorder;
        agent.begin_trial(1, false, &mut rec);
        agent.evaluate([40.0, 40.0], &mut rec);
        agent.act(0.0, &mut rec);
        assert!(agent.trace().iter().all(|&p| p == 0.0), "rise_decay: the input is in e, not yet in p");
        let step = Outcome { position: [45.0, 40.0], reward: 0.0, terminal: false, direct_reward: false };
        agent.learn(&step, &mut rec);
        let first: Vec<f64> = agent.e.clone();
        agent.evaluate([45.0, 40.0], &mut rec);
        agent.act(0.0, &mut rec);
        let (alpha_rise, coupling) =
            cfg.spiking.as_ref().unwrap().rise_decay_trace(cfg.learning.tau_c_ms, 100.0).unwrap();
        assert!(alpha_rise > 0.0 && coupling > 0.0);
        let n = agent.trace().iter().filter(|&&p| p > 0.0).count();
        assert!(n > 0);
        for (p, e) in agent.trace().iter().zip(&first) {
            assert!((p - coupling * e).abs() <= 1e-15, "{p} vs {}", coupling * e);
        }
    }
}
