//! The paper's rate-based model (docs/model.md §3, paper section II), the reference that the spiking
//! model is checked against. Each equation has one function here, named as in the paper:
//!
//! | step | equation | function |
//! |---|---|---|
//! | 1 | `Q_i = Σ_j w_ij r_j` | [`action_values`] |
//! | 2 | a^o = population-vector angle of Q | [`ActionRing::population_vector`] |
//! | 4–5 | `p_ij ← α p_ij + ²r_i r_j` | [`update_trace`] |
//! | 4–5, `rise_decay` | `p ← α p + coupling · e + direct · ²r r`, `e ← α_rise e + ²r r` (docs/model.md §4, §8) | [`update_trace_rise_decay`] |
//! | 7 | `δ = R + γ Q(s', a^o(s')) − Q(s, a^x)` | [`td_error`] |
//! | 8 | `w_ij ← w_ij + η δ p_ij` | [`update_weights`] |
//!
//! With a reward delay D > 0 (docs/model.md §9) step 8 applies δ_t later, with the trace as it stands
//! then: [`delay`].
//!
//! W and p are nalgebra matrices (N_AC × N_PC, nalgebra's column-major layout: the column of
//! one place cell is contiguous), and the three paper equations are BLAS level-1/2 calls:
//! `Q = W r` a gemv, `p ← α p + ²r rᵀ` a rank-1 update (ger), `w ← w + η δ p` an axpy. The
//! layout is chosen so that the sums run in the order of the loops they replaced, and run
//! files stay bit-identical: gemv on a column-major W accumulates `Q_i += w_ij r_j` over j in
//! order, one column at a time, where `W.tr_mul`/`gemv_tr` on the transposed (row-major)
//! layout would use nalgebra's `dot`, which sums in eight interleaved partial sums. ger and
//! axpy are elementwise (no reordering). The read-outs [`RateAgent::trace`] and
//! [`Agent::weights`] give row-major copies, the layout of the spiking model's tags and of
//! `/weights/final`.

pub mod delay;
pub mod trace;

pub use delay::DelayedDopamine;
pub use trace::RateTrace;

use crate::cells::{ActionRing, PlaceCells};
use crate::config::ModelConfig;
use crate::rng::{Purpose, RunId};
use crate::task::{Agent, Outcome, Recorder, WeightsView};
use nalgebra::{DMatrix, DVector, DVectorView, DVectorViewMut};
use std::borrow::Cow;

/// `Q = W r`, `Q_i = Σ_j w_ij r_j` (a gemv; the sum over j in order, see the module docs).
pub fn action_values(w: &DMatrix<f64>, r: &[f64], q: &mut DVector<f64>) {
    if q.len() != w.nrows() {
        *q = DVector::zeros(w.nrows());
    }
    q.gemv(1.0, w, &DVectorView::from_slice(r, r.len()), 0.0);
}

/// Eligibility trace `p ← α p + ²r rᵀ`, `p_ij ← α p_ij + ²r_i r_j`, with ²r the
/// generalisation profile (a rank-1 update).
pub fn update_trace(p: &mut DMatrix<f64>, alpha: f64, profile: &[f64], r: &[f64]) {
    p.ger(1.0, &DVectorView::from_slice(profile, profile.len()), &DVectorView::from_slice(r, r.len()), alpha);
}

/// The second-order trace of the `rise_decay` tag kernel (docs/model.md §4, §8): the input enters a
/// precursor e, which feeds p, and p takes this move's pairs directly as well,
/// `p ← α p + coupling · e + direct · ²r rᵀ`, `e ← α_rise e + ²r rᵀ` (an axpy and two rank-1
/// updates, in this order: p takes e before e takes this step's input). The coefficients are
/// the credit calibration's ([`RateTrace`]): the spiking kernel sampled at the pulse times.
pub fn update_trace_rise_decay(p: &mut DMatrix<f64>, e: &mut DMatrix<f64>, t: &RateTrace, profile: &[f64], r: &[f64]) {
    let (alpha, coupling) = (t.alpha, t.coupling());
    for (pij, &eij) in p.iter_mut().zip(e.iter()) {
        *pij = alpha * *pij + coupling * eij;
    }
    p.ger(t.direct(), &DVectorView::from_slice(profile, profile.len()), &DVectorView::from_slice(r, r.len()), 1.0);
    update_trace(e, t.alpha_rise, profile, r);
}

/// TD error `δ = R + γ Q(s', a^o(s')) − Q(s, a^x)`; `q_next = None` at the goal (terminal:
/// no bootstrap term).
pub fn td_error(reward: f64, gamma: f64, q_next: Option<f64>, q_taken: f64) -> f64 {
    reward + gamma * q_next.unwrap_or(0.0) - q_taken
}

/// `w ← w + η δ p` (an axpy over the matrices' storage, elementwise).
pub fn update_weights(w: &mut [f64], eta: f64, delta: f64, p: &[f64]) {
    let n = w.len();
    DVectorViewMut::from_slice(w, n).axpy(eta * delta, &DVectorView::from_slice(p, n), 1.0);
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
    /// Weights W (N_AC × N_PC), starting at 0.
    w: DMatrix<f64>,
    /// Eligibility trace p, same shape.
    p: DMatrix<f64>,
    /// `rise_decay` kernel (read from `[spiking]`, so shadow mode follows the spiking model):
    /// the trace the credit calibration gives it, and the precursor e, same shape as p (0 × 0
    /// without the kernel).
    rise: Option<RateTrace>,
    e: DMatrix<f64>,
    /// Place-cell rates ¹r^PC at the current position.
    r: Vec<f64>,
    /// Action values Q at the current position.
    q: DVector<f64>,
    /// Q(s, a^x) of the executed action.
    q_taken: f64,
    profile: Vec<f64>,
    /// Place-cell rates at s', computed for the bootstrap term; the next evaluation is at s'
    /// and takes them instead of computing them again.
    scratch_r: Vec<f64>,
    /// The position `scratch_r` belongs to.
    scratch_r_at: Option<[f64; 2]>,
    scratch_q: DVector<f64>,
    /// δs on their way (reward delay D; applied at once when D = 0).
    delayed: DelayedDopamine,
    /// Steps taken since the run began.
    step: u64,
}

impl RateAgent {
    /// The paper's rate model: the exponential trace α^n.
    pub fn new(cfg: &ModelConfig, run: RunId) -> Self {
        Self::with_trace(cfg, run, None)
    }

    /// The rate model with the trace weights `rise` of another kernel (shadow mode's twin of a
    /// spiking model with the rise–decay tag: `Calibration::rate_trace`), or the exponential
    /// trace for `None`.
    pub fn with_trace(cfg: &ModelConfig, run: RunId, rise: Option<RateTrace>) -> Self {
        let mut layout = run.stream(Purpose::Layout);
        let place = PlaceCells::new(&cfg.place_cells, cfg.task.arena_cm, &mut layout);
        let ring = ActionRing::new(cfg.action_cells.n_ac, cfg.action_cells.sigma_ac_deg);
        let (n_ac, n_pc) = (ring.len(), place.len());
        let alpha = cfg.learning.alpha(cfg.theta.cycle_ms());
        Self {
            e: if rise.is_some() { DMatrix::zeros(n_ac, n_pc) } else { DMatrix::zeros(0, 0) },
            rise,
            delayed: DelayedDopamine::new(cfg.learning.dopamine_delay_ms, cfg.theta.cycle_ms(), alpha, rise),
            step: 0,
            alpha,
            gamma: cfg.learning.gamma,
            eta: cfg.learning.eta,
            w: DMatrix::zeros(n_ac, n_pc),
            p: DMatrix::zeros(n_ac, n_pc),
            r: Vec::new(),
            q: DVector::zeros(n_ac),
            q_taken: 0.0,
            profile: Vec::new(),
            scratch_r: Vec::new(),
            scratch_r_at: None,
            scratch_q: DVector::zeros(n_ac),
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
    /// This move's pairing, the input the trace took in `act`: the action-cell profile
    /// ²r(a^x) and the place-cell rates r (its outer product ²r_i r_j). With the exponential
    /// trace it is p − α·p_before; with the rise–decay twin's trace p also moves by older
    /// pairings (its precursor), so V1 reads the pairing itself.
    pub fn pairing(&self) -> (&[f64], &[f64]) {
        (&self.profile, &self.r)
    }
    /// The eligibility trace p as a row-major N_AC × N_PC copy (the layout of the spiking
    /// model's tags, which shadow mode correlates it with).
    pub fn trace(&self) -> Vec<f64> {
        self.p.transpose().as_slice().to_vec()
    }
    /// Q at the current position.
    pub fn q(&self) -> &[f64] {
        self.q.as_slice()
    }
    /// Q(s, a^x) of the last executed action.
    pub fn q_taken(&self) -> f64 {
        self.q_taken
    }
    /// Number of δs not yet applied (reward delay).
    pub fn pending_dopamine(&self) -> usize {
        self.delayed.len()
    }
    /// Replace the weights, given row-major N_AC × N_PC (validation: freeze a given matrix).
    pub fn set_weights(&mut self, w: &[f64]) {
        self.w = DMatrix::from_row_slice(self.w.nrows(), self.w.ncols(), w);
    }
    /// Q at `position` with the current weights.
    pub fn q_at(&self, position: [f64; 2]) -> Vec<f64> {
        let (mut r, mut q) = (Vec::new(), DVector::zeros(self.w.nrows()));
        self.place.rates_into(position, &mut r);
        action_values(&self.w, &r, &mut q);
        q.as_slice().to_vec()
    }
}

impl Agent for RateAgent {
    fn begin_trial(&mut self, _trial: usize, _record_spikes: bool, rec: &mut dyn Recorder) {
        self.end_trial(rec);
        self.p.fill(0.0);
        self.e.fill(0.0);
        self.scratch_r_at = None;
    }

    fn evaluate(&mut self, position: [f64; 2], _rec: &mut dyn Recorder) -> Option<f64> {
        if self.scratch_r_at.take() == Some(position) {
            std::mem::swap(&mut self.r, &mut self.scratch_r);
        } else {
            self.place.rates_into(position, &mut self.r);
        }
        action_values(&self.w, &self.r, &mut self.q);
        self.ring.population_vector(self.q.as_slice())
    }

    fn act(&mut self, a_x: f64, _rec: &mut dyn Recorder) -> f64 {
        self.q_taken = self.ring.interpolate(self.q.as_slice(), a_x);
        self.ring.profile_into(a_x, &mut self.profile);
        match self.rise {
            None => update_trace(&mut self.p, self.alpha, &self.profile, &self.r),
            Some(t) => update_trace_rise_decay(&mut self.p, &mut self.e, &t, &self.profile, &self.r),
        }
        a_x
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
            Some(greedy_value(&self.ring, self.scratch_q.as_slice()))
        };
        let delta = td_error(outcome.reward, self.gamma, q_next, self.q_taken);
        // `w ← w + η δ p`, then p (and e) cleared after a direct reward: now (D = 0) or D later.
        self.delayed.push(self.step, delta, outcome.direct_reward);
        let (w, p, e) = (self.w.as_mut_slice(), self.p.as_mut_slice(), self.e.as_mut_slice());
        self.delayed.deliver_due(self.step, w, p, e, self.eta);
        self.step += 1;
        delta
    }

    fn end_trial(&mut self, _rec: &mut dyn Recorder) {
        if !self.delayed.is_empty() {
            let (w, p, e) = (self.w.as_mut_slice(), self.p.as_mut_slice(), self.e.as_mut_slice());
            self.delayed.rest(self.step - 1, w, p, e, self.eta);
        }
    }

    fn greedy_direction(&mut self, position: [f64; 2]) -> Option<f64> {
        let q = self.q_at(position);
        self.ring.population_vector(&q)
    }

    fn weights(&self) -> WeightsView<'_> {
        // Row-major, as WeightsView and `/weights/final` have it.
        WeightsView {
            n_ac: self.ring.len(),
            n_pc: self.place.len(),
            data: Cow::Owned(self.w.transpose().as_slice().to_vec()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trace_recursion_matches_a_hand_computed_three_step_example() {
        // 2 action cells × 2 place cells, α = 0.5.
        let mut p = DMatrix::zeros(2, 2);
        let steps = [([1.0, 0.5], [0.2, 1.0]), ([0.0, 1.0], [1.0, 0.0]), ([0.5, 0.5], [0.4, 0.6])];
        for (g, r) in steps {
            update_trace(&mut p, 0.5, &g, &r);
        }
        let p = p.transpose().as_slice().to_vec();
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
        let w = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 3.0, 4.0]);
        let mut q = DVector::zeros(0);
        action_values(&w, &[0.5, 1.0], &mut q);
        assert_eq!(q.as_slice(), [2.5, 5.5]);
        let mut w = vec![1.0, 2.0, 3.0, 4.0];
        update_weights(&mut w, 0.1, -2.0, &[1.0, 0.0, 0.5, 2.0]);
        assert_eq!(w, vec![0.8, 2.0, 2.9, 3.6]);
    }

    /// `Q = W r` sums over place cells in order, bit for bit the loop it replaced (so run files
    /// did not change); nalgebra's `dot`-based product on the transposed layout (`tr_mul`) sums
    /// in interleaved partial sums and differs in the last bits, which is why W is column-major.
    #[test]
    fn action_values_sum_in_place_cell_order() {
        use rand::Rng;
        let mut rng = crate::rng::stream(5, 0, Purpose::Aux);
        let (n_ac, n_pc) = (72, 400);
        let rows: Vec<f64> = (0..n_ac * n_pc).map(|_| rng.gen::<f64>() - 0.5).collect();
        let r: Vec<f64> = (0..n_pc).map(|_| rng.gen::<f64>()).collect();
        let w = DMatrix::from_row_slice(n_ac, n_pc, &rows);
        let mut q = DVector::zeros(0);
        action_values(&w, &r, &mut q);
        let looped: Vec<f64> =
            rows.chunks_exact(n_pc).map(|row| row.iter().zip(&r).map(|(a, b)| a * b).sum::<f64>()).collect();
        assert_eq!(q.as_slice(), &looped[..]);
        let wt = DMatrix::from_column_slice(n_pc, n_ac, &rows);
        let dotted = wt.tr_mul(&DVector::from_column_slice(&r));
        assert_ne!(dotted.as_slice(), &looped[..], "dot sums in another order (the test would be vacuous)");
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

    /// The rise–decay trace: one unit of input gives p_n = A α^n + B α_rise^n, the weights the
    /// calibration gives the rate twin (docs/model.md §4), the current move (n = 0) included.
    #[test]
    fn rise_decay_trace_gives_the_calibrated_weights() {
        let t = RateTrace::new(0.9, 0.7, 1.6, -1.2);
        let (mut p, mut e) = (DMatrix::zeros(1, 1), DMatrix::zeros(1, 1));
        update_trace_rise_decay(&mut p, &mut e, &t, &[1.0], &[1.0]);
        assert!((p[(0, 0)] - 0.4).abs() < 1e-15, "h_0 = A + B");
        for n in 1..40 {
            update_trace_rise_decay(&mut p, &mut e, &t, &[0.0], &[0.0]);
            let want = 1.6 * 0.9f64.powi(n) - 1.2 * 0.7f64.powi(n);
            assert!((p[(0, 0)] - want).abs() < 1e-12, "n = {n}: {} vs {want}", p[(0, 0)]);
            assert!((p[(0, 0)] - t.weight(n as usize)).abs() < 1e-12);
        }
    }

    /// A spiking model with the rise–decay kernel gives its rate twin (shadow mode) the
    /// calibrated second-order trace: after one step p = h_0 ²r r and e = ²r r; one step later
    /// p = α h_0 e_1 + coupling e_1 + h_0 ²r r.
    #[test]
    fn shadow_rate_model_follows_the_spiking_kernel() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/models/spiking.toml");
        let set = ["spiking.tag_kernel=rise_decay".to_string()];
        let cfg = ModelConfig::load(std::path::Path::new(path), &set).unwrap();
        let twin = crate::spiking::calibration::Calibration::from_config(&cfg).rate_trace();
        let mut agent = RateAgent::with_trace(&cfg, RunId::new(1, 0), twin);
        let trace = agent.rise.expect("rise_decay gives the twin a second-order trace");
        let mut rec = crate::task::NullRecorder;
        agent.begin_trial(1, false, &mut rec);
        agent.evaluate([40.0, 40.0], &mut rec);
        agent.act(0.0, &mut rec);
        for (p, e) in agent.p.iter().zip(agent.e.iter()) {
            assert!((p - trace.direct() * e).abs() <= 1e-15, "p = h_0 ²r r");
        }
        assert!(agent.e.iter().any(|&e| e > 0.0));
        let step = Outcome { position: [45.0, 40.0], reward: 0.0, terminal: false, direct_reward: false };
        agent.learn(&step, &mut rec);
        let (p1, e1) = (agent.p.clone(), agent.e.clone());
        agent.evaluate([45.0, 40.0], &mut rec);
        agent.act(0.0, &mut rec);
        let fresh = &agent.e - &e1 * trace.alpha_rise;
        for k in 0..p1.len() {
            let want = trace.alpha * p1[k] + trace.coupling() * e1[k] + trace.direct() * fresh[k];
            assert!((agent.p[k] - want).abs() <= 1e-12, "{} vs {want}", agent.p[k]);
        }
    }
}
