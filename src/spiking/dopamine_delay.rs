//! Dopamine on its way to the PC→AC synapses (docs/model.md §9, reward delay D): the pulse of a move (or
//! the onset of decaying dopamine) is scheduled D after δ̂ is known and acts on the tags as they
//! are at that time, inside whatever phase it falls in.
//!
//! The synapses take the time of each event ([`PlasticSynapses::dopamine`] at t): a delivery is
//! made at its exact time, in time order with the spikes of the phase. [`super::network`] calls
//! [`DopamineQueue::deliver_before`] before each place-cell spike and before each step's
//! action-cell spikes, so that every spike at a time ≤ the delivery time comes first (at D = 0
//! the pulse follows the whole evaluation phase, as before).
//!
//! Each entry carries the η_s of its move as computed at D = 0 (κ for the time from the end of
//! the bump phase to the moment δ̂ is known): the delay never enters κ, or normalising by it
//! would cancel what the delay does. A direct reward clears the tags right after its own
//! dopamine has acted (see [`crate::rate::delay`] for why), at that delivery time.

use super::plasticity::PlasticSynapses;
use std::collections::VecDeque;

/// The dopamine of one move.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PendingDopamine {
    /// Simulated time of the delivery (ms): when δ̂ was known, plus D.
    pub due_ms: f64,
    /// δ̂ of the move.
    pub delta: f64,
    /// η_s of the move (calibrated at D = 0).
    pub eta_s: f64,
    /// Learning is on (frozen agents still clear tags, but change no weight).
    pub learn: bool,
    /// The move gave a direct reward: clear the tags after this delivery.
    pub clears_tags: bool,
}

/// Pending dopamine in time order (D is the same for every move, so arrival order is time order).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct DopamineQueue {
    pending: VecDeque<PendingDopamine>,
}

impl DopamineQueue {
    pub fn push(&mut self, d: PendingDopamine) {
        debug_assert!(self.pending.back().is_none_or(|b| b.due_ms <= d.due_ms), "dopamine out of time order");
        self.pending.push_back(d);
    }

    pub fn len(&self) -> usize {
        self.pending.len()
    }

    pub fn is_empty(&self) -> bool {
        self.pending.is_empty()
    }

    /// Time of the next delivery (∞ when nothing is pending).
    #[inline(always)]
    pub fn next_due_ms(&self) -> f64 {
        self.pending.front().map_or(f64::INFINITY, |d| d.due_ms)
    }

    /// Deliver, in order, everything due strictly before `t_ms`.
    #[inline(always)]
    pub fn deliver_before(&mut self, t_ms: f64, syn: &mut PlasticSynapses) {
        while self.next_due_ms() < t_ms {
            self.deliver_next(syn);
        }
    }

    /// Deliver, in order, everything due at or before `t_ms`.
    pub fn deliver_until(&mut self, t_ms: f64, syn: &mut PlasticSynapses) {
        while self.next_due_ms() <= t_ms {
            self.deliver_next(syn);
        }
    }

    /// Deliver everything pending, each at its own time, with nothing else happening in
    /// between (the agent rests: no spikes, no new tags). Returns the time of the last delivery.
    pub fn deliver_all(&mut self, syn: &mut PlasticSynapses) -> Option<f64> {
        let last = self.pending.back().map(|d| d.due_ms);
        while !self.pending.is_empty() {
            self.deliver_next(syn);
        }
        last
    }

    #[cold]
    fn deliver_next(&mut self, syn: &mut PlasticSynapses) {
        let Some(d) = self.pending.pop_front() else { return };
        let t = d.due_ms;
        if d.learn {
            if syn.eta_s != d.eta_s {
                // Decaying dopamine: what acted so far did so with the old η_s (a no-op when
                // nothing has happened since the last flush, as at D = 0).
                syn.flush(t);
            }
            syn.eta_s = d.eta_s;
            syn.dopamine(t, d.delta);
        }
        if d.clears_tags {
            syn.clear_tags(t);
        }
    }
}
