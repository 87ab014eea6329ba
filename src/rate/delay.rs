//! Delayed dopamine in the rate model (docs/model.md §9): δ_t is applied D after it is known, with the
//! trace as it stands then.
//!
//! One action step is one theta cycle T_cycle, so D is `k + f` steps (k whole, 0 ≤ f < 1).
//! The trace jumps at each step's generalisation (`p ← α p + ²r r`) and decays by α per step in
//! between, so at D after step t it is `α^f p_{t+k}`: δ_t is applied at step t + k, after that
//! step's own δ has been computed (its bootstrap term uses the weights before any update of the
//! step, as at D = 0), as `w ← w + η δ_t α^f p_{t+k}`. At D = 0 this is `w ← w + η δ_t p_t`,
//! the paper's update, operation for operation.
//!
//! A direct reward (goal or wall) clears the trace *when its own dopamine has acted*: the trace
//! is cleared so that pairs before the reward are not credited again by later δs, and a delayed
//! reward must still reach the pairs that earned it. Pending δs of earlier steps that arrive
//! between the wall hit and that moment act on the trace as it stands (the pairs of the hit
//! included); those that arrive after act on the new trace.
//!
//! At the end of a trial (goal or step limit) [`DelayedDopamine::rest`] delivers what is still
//! pending: the agent rests, the trace only decays (no new pairs), every δ arrives once.
//!
//! With the `rise_decay` trace (docs/model.md §8; the rate model has it only as the shadow of a spiking
//! model with that kernel) p keeps being fed by the precursor e between steps and while the
//! agent rests: x steps on, the trace is `α^x p + B (α_rise^x − α^x) e`
//! ([`RateTrace::advance`]), for the fractional part of D and for the rest alike.

use super::update_weights;
use super::RateTrace;
use std::collections::VecDeque;

/// A δ on its way to the synapses.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Pending {
    /// The step at which it is applied (its own step + k).
    due_step: u64,
    delta: f64,
    /// It is the δ of a direct reward: the trace is cleared right after it has acted.
    clears_trace: bool,
}

/// The queue of pending δs of one rate agent, and the delay D = (k + f) · T_cycle.
#[derive(Debug, Clone, PartialEq)]
pub struct DelayedDopamine {
    whole_steps: u64,
    frac: f64,
    /// α^f: the trace's decay over the fractional part of the delay.
    alpha_frac: f64,
    alpha: f64,
    /// The rise–decay trace, whose p is fed by e between steps (`None`: p only decays).
    rise: Option<RateTrace>,
    pending: VecDeque<Pending>,
}

impl DelayedDopamine {
    /// The delay `delay_ms` for steps of `cycle_ms`, the trace factor α and the rise–decay
    /// trace, if the model has one.
    pub fn new(delay_ms: f64, cycle_ms: f64, alpha: f64, rise: Option<RateTrace>) -> Self {
        let steps = delay_ms / cycle_ms;
        let whole = steps.floor();
        let frac = steps - whole;
        Self { whole_steps: whole as u64, frac, alpha_frac: alpha.powf(frac), alpha, rise, pending: VecDeque::new() }
    }

    /// `w += η δ p(x)`, with p(x) the trace x steps on without new pairs, given `alpha_x` = α^x:
    /// `α^x p`, plus `B (α_rise^x − α^x) e` for the rise–decay trace.
    #[allow(clippy::too_many_arguments)]
    fn apply(&self, w: &mut [f64], p: &[f64], e: &[f64], eta: f64, delta: f64, x: f64, alpha_x: f64) {
        update_weights(w, eta * alpha_x, delta, p);
        if let Some(t) = self.rise.filter(|_| x > 0.0) {
            update_weights(w, eta * t.advance(x).1, delta, e);
        }
    }

    /// D in steps, `(k, f)`.
    pub fn steps(&self) -> (u64, f64) {
        (self.whole_steps, self.frac)
    }

    /// Number of δs not yet applied.
    pub fn len(&self) -> usize {
        self.pending.len()
    }

    pub fn is_empty(&self) -> bool {
        self.pending.is_empty()
    }

    /// δ of step `step` is known; `clears_trace` when it is the δ of a direct reward.
    pub fn push(&mut self, step: u64, delta: f64, clears_trace: bool) {
        self.pending.push_back(Pending { due_step: step + self.whole_steps, delta, clears_trace });
    }

    /// Apply the δs due at step `step` (after its trace update and its own δ): `w += η δ α^f p`,
    /// then clear p (and the rise–decay precursor e, empty without that kernel) after a direct
    /// reward's δ.
    pub fn deliver_due(&mut self, step: u64, w: &mut [f64], p: &mut [f64], e: &mut [f64], eta: f64) {
        while let Some(d) = self.pending.front().copied().filter(|d| d.due_step <= step) {
            self.pending.pop_front();
            // α^f is 1 when f = 0, so D = 0 gives η δ p exactly (η · 1 = η).
            self.apply(w, p, e, eta, d.delta, self.frac, self.alpha_frac);
            if d.clears_trace {
                p.iter_mut().for_each(|x| *x = 0.0);
                e.iter_mut().for_each(|x| *x = 0.0);
            }
        }
    }

    /// The rest at the end of a trial whose last step was `step`: every pending δ acts at its
    /// time on the trace of that step carried on without new pairs, x = due − step + f steps:
    /// `α^x p` (and, rise–decay, what e fed p meanwhile).
    pub fn rest(&mut self, step: u64, w: &mut [f64], p: &mut [f64], e: &mut [f64], eta: f64) {
        while let Some(d) = self.pending.pop_front() {
            let x = (d.due_step - step) as f64 + self.frac;
            self.apply(w, p, e, eta, d.delta, x, self.alpha.powf(x));
            if d.clears_trace {
                p.iter_mut().for_each(|x| *x = 0.0);
                e.iter_mut().for_each(|x| *x = 0.0);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_delay_splits_into_whole_and_fractional_steps() {
        let d = DelayedDopamine::new(250.0, 100.0, 0.8, None);
        assert_eq!(d.steps(), (2, 0.5));
        assert!((d.alpha_frac - 0.8f64.sqrt()).abs() < 1e-15);
        assert_eq!(DelayedDopamine::new(0.0, 100.0, 0.8, None).alpha_frac, 1.0);
    }

    /// While the agent rests, the rise–decay trace keeps growing from its precursor: a δ that
    /// arrives x steps after the last step meets h(n + x), the kernel carried on, not α^x h(n).
    #[test]
    fn rest_feeds_the_rise_decay_trace_from_its_precursor() {
        let t = RateTrace::new(0.8, 0.6, 2.0, -1.9);
        for (delay_ms, n_steps) in [(300.0, 1usize), (250.0, 1), (500.0, 3)] {
            let mut d = DelayedDopamine::new(delay_ms, 100.0, 0.8, Some(t));
            // One unit pair at step 0, then n_steps − 1 steps without pairs: p = h_{n−1}, e = α_rise^{n−1}.
            let last = n_steps as u64 - 1;
            let (mut p, mut e) = (vec![t.weight(n_steps - 1)], vec![t.alpha_rise.powi(n_steps as i32 - 1)]);
            let mut w = vec![0.0];
            d.push(last, 1.0, false);
            d.rest(last, &mut w, &mut p, &mut e, 1.0);
            // The kernel h at (n − 1) + D/T steps after the pair.
            let x = last as f64 + delay_ms / 100.0;
            let want = t.decay_weight * 0.8f64.powf(x) + t.rise_weight * 0.6f64.powf(x);
            assert!((w[0] - want).abs() < 1e-12, "D = {delay_ms}: Δw {} vs h({x}) = {want}", w[0]);
        }
    }
}
