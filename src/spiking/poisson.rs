//! Place-cell spike trains (docs/model.md §2): Poisson processes with rate `ρ_max · r_j`, drawn exactly.
//!
//! Each cell keeps the time of its next spike, drawn as an exponential inter-spike interval;
//! a binary heap orders those times so the cost is one heap operation and one random number
//! per spike, not per cell per dt. Rates are piecewise constant (the agent stands still during
//! a theta cycle); when they change, every next-spike time is redrawn from the moment of the
//! change, which is exact for a Poisson process (it has no memory).

use rand::Rng;
use rand_distr::{Distribution, Exp1};
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// A spike time as a totally ordered heap key: for non-negative finite floats the IEEE bit
/// pattern orders like the value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
struct Key(u64, u32);

#[derive(Debug, Clone, Default)]
pub struct PoissonPopulation {
    /// Rate per cell (spikes per ms).
    rate_per_ms: Vec<f64>,
    heap: BinaryHeap<Reverse<Key>>,
}

impl PoissonPopulation {
    pub fn new(n: usize) -> Self {
        Self { rate_per_ms: vec![0.0; n], heap: BinaryHeap::with_capacity(n) }
    }

    pub fn len(&self) -> usize {
        self.rate_per_ms.len()
    }

    pub fn is_empty(&self) -> bool {
        self.rate_per_ms.is_empty()
    }

    /// Rates (Hz) from time `t_ms` on: `rates_hz[j] = ρ_max · r_j`. Redraws every next spike.
    pub fn set_rates<R: Rng>(&mut self, t_ms: f64, rates_hz: impl IntoIterator<Item = f64>, rng: &mut R) {
        let mut keys = std::mem::take(&mut self.heap).into_vec();
        keys.clear();
        for (j, (slot, r)) in self.rate_per_ms.iter_mut().zip(rates_hz).enumerate() {
            *slot = r / 1000.0;
            if *slot > 0.0 {
                let next = t_ms + <Exp1 as Distribution<f64>>::sample(&Exp1, rng) / *slot;
                if next.is_finite() {
                    keys.push(Reverse(Key(next.to_bits(), j as u32)));
                }
            }
        }
        // O(n) heapify rather than n pushes.
        self.heap = BinaryHeap::from(keys);
    }

    /// Every spike before `t_end_ms`, in time order, as (time ms, cell) into `out`.
    #[inline]
    pub fn spikes_before<R: Rng>(&mut self, t_end_ms: f64, rng: &mut R, out: &mut Vec<(f64, u32)>) {
        while let Some(&Reverse(Key(bits, j))) = self.heap.peek() {
            let t = f64::from_bits(bits);
            if t >= t_end_ms {
                break;
            }
            out.push((t, j));
            let next = t + <Exp1 as Distribution<f64>>::sample(&Exp1, rng) / self.rate_per_ms[j as usize];
            if next.is_finite() {
                *self.heap.peek_mut().expect("peeked") = Reverse(Key(next.to_bits(), j));
            } else {
                self.heap.pop();
            }
        }
    }
}

/// Background input of the action cells (a model option, `[spiking] background_*`): each cell
/// receives an excitatory and an inhibitory Poisson train of rate ν, each event a jump of ±J
/// (mV) in its synaptic current. Balanced, so the mean drive is unchanged; the membrane
/// fluctuates with variance ≈ ν J² τ_syn²/(τ_m + τ_syn) (shot noise through the synapse and
/// the membrane), which makes the cells fire irregularly, as cortical cells do, so that a
/// count carries information below one spike's worth.
///
/// The 2N trains are drawn as one merged Poisson process of rate 2Nν (exact: a superposition
/// of independent Poisson processes), each event assigned to a uniformly drawn cell and sign.
/// An event acts on the current from the start of the step it falls in (as a place-cell spike
/// does), so only its step matters: [`Background::schedule`] draws a whole phase's events at
/// its start, in one tight loop (two random numbers per event), and
/// [`Background::deliver_step`] adds those of each step: no per-step draw, no per-cell state.
#[derive(Debug, Clone)]
pub struct Background {
    n: usize,
    /// Total event rate 2Nν (per ms); 0 = off.
    total_per_ms: f64,
    /// Jump per event (mV).
    pub jump_mv: f64,
    /// The scheduled events in step order: (step index in the phase, 2 · cell + sign bit).
    events: Vec<(u32, u32)>,
    /// The first event not yet delivered.
    next: usize,
}

impl Background {
    /// `rate_hz` ν per cell and sign, `jump_mv` J; ν = 0 or J = 0 switches it off.
    pub fn new(n: usize, rate_hz: f64, jump_mv: f64) -> Self {
        let on = rate_hz > 0.0 && jump_mv != 0.0 && n > 0;
        Self {
            n,
            total_per_ms: if on { 2.0 * n as f64 * rate_hz / 1000.0 } else { 0.0 },
            jump_mv,
            events: Vec::new(),
            next: 0,
        }
    }

    pub fn is_on(&self) -> bool {
        self.total_per_ms > 0.0
    }

    /// Draw the events of the next `steps` steps of `dt_ms` (memoryless: exact from any time on;
    /// draws nothing when off). Event times are drawn in units of steps, so that an event at
    /// u steps after the start falls in step ⌊u⌋.
    pub fn schedule<R: Rng>(&mut self, steps: usize, dt_ms: f64, rng: &mut R) {
        self.events.clear();
        self.next = 0;
        if !self.is_on() {
            return;
        }
        // Mean interval between events, in steps.
        let mean_gap = 1.0 / (self.total_per_ms * dt_ms);
        let (end, targets) = (steps as f64, 2 * self.n as u32);
        let mut u = 0.0;
        loop {
            u += <Exp1 as Distribution<f64>>::sample(&Exp1, rng) * mean_gap;
            if u >= end {
                break;
            }
            self.events.push((u as u32, rng.gen_range(0..targets)));
        }
    }

    /// Add the scheduled events of step `k` (steps are delivered in order) to the synaptic
    /// currents `i_syn`; returns how many.
    #[inline(always)]
    pub fn deliver_step(&mut self, k: usize, i_syn: &mut [super::lif::State]) -> u64 {
        let jump = self.jump_mv as super::lif::State;
        let first = self.next;
        while let Some(&(step, target)) = self.events.get(self.next) {
            if step as usize != k {
                break;
            }
            i_syn[(target >> 1) as usize] += if target & 1 == 0 { jump } else { -jump };
            self.next += 1;
        }
        (self.next - first) as u64
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::{stream, Purpose};

    #[test]
    fn spikes_are_ordered_and_counts_match_rates() {
        let mut rng = stream(3, 0, Purpose::Aux);
        let mut p = PoissonPopulation::new(3);
        p.set_rates(0.0, [0.0, 10.0, 100.0], &mut rng);
        let mut out = vec![];
        p.spikes_before(100_000.0, &mut rng, &mut out);
        assert!(out.windows(2).all(|w| w[0].0 <= w[1].0));
        let count = |j| out.iter().filter(|s| s.1 == j).count() as f64;
        assert_eq!(count(0), 0.0);
        // 1000 and 10000 expected; 5 standard deviations.
        assert!((count(1) - 1000.0).abs() < 5.0 * 1000f64.sqrt());
        assert!((count(2) - 10000.0).abs() < 5.0 * 10000f64.sqrt());
    }

    #[test]
    fn background_counts_and_balance_match_the_rates() {
        // 4 cells × 2 signs × 100 Hz over 1000 phases of 500 steps of 0.1 ms (50 s): 40 000
        // events expected, each cell and sign a quarter of an eighth; the jumps sum to ±J.
        let mut rng = stream(5, 0, Purpose::Aux);
        let mut bg = Background::new(4, 100.0, 3.0);
        let (mut i_syn, mut total) = (vec![0.0 as crate::spiking::lif::State; 4], 0u64);
        let mut per_target = [0u64; 8];
        for _ in 0..1000 {
            bg.schedule(500, 0.1, &mut rng);
            assert!(bg.events.windows(2).all(|w| w[0].0 <= w[1].0) && bg.events.iter().all(|e| e.0 < 500));
            bg.events.iter().for_each(|e| per_target[e.1 as usize] += 1);
            for k in 0..500 {
                total += bg.deliver_step(k, &mut i_syn);
            }
            assert_eq!(bg.next, bg.events.len(), "every scheduled event delivered");
        }
        let expect = 40_000.0;
        assert!((total as f64 - expect).abs() < 5.0 * expect.sqrt(), "{total} events");
        for &c in &per_target {
            assert!((c as f64 - expect / 8.0).abs() < 5.0 * (expect / 8.0).sqrt(), "{per_target:?}");
        }
        let net: i64 = (0..4).map(|i| per_target[2 * i] as i64 - per_target[2 * i + 1] as i64).sum();
        let sum: f64 = i_syn.iter().map(|&x| x as f64).sum();
        assert!((sum - 3.0 * net as f64).abs() < 1e-3 * (1.0 + sum.abs()), "{sum} vs {net}");
        // Off: nothing drawn, nothing delivered.
        let mut off = Background::new(4, 0.0, 3.0);
        off.schedule(500, 0.1, &mut rng);
        assert_eq!(off.deliver_step(0, &mut i_syn), 0);
    }
}
