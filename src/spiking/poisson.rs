//! Place-cell spike trains (SPEC §2): Poisson processes with rate `ρ_max · r_j`, drawn exactly.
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
/// of independent Poisson processes), each event assigned to a uniformly drawn cell and sign:
/// two random numbers per event and no per-cell state beyond the next event time.
#[derive(Debug, Clone)]
pub struct Background {
    n: usize,
    /// Total event rate 2Nν (per ms); 0 = off.
    total_per_ms: f64,
    /// Jump per event (mV).
    pub jump_mv: f64,
    next_ms: f64,
}

impl Background {
    /// `rate_hz` ν per cell and sign, `jump_mv` J; ν = 0 or J = 0 switches it off.
    pub fn new(n: usize, rate_hz: f64, jump_mv: f64) -> Self {
        let on = rate_hz > 0.0 && jump_mv != 0.0 && n > 0;
        Self {
            n,
            total_per_ms: if on { 2.0 * n as f64 * rate_hz / 1000.0 } else { 0.0 },
            jump_mv,
            next_ms: f64::INFINITY,
        }
    }

    pub fn is_on(&self) -> bool {
        self.total_per_ms > 0.0
    }

    /// Start the process afresh at `t_ms` (memoryless: exact at any time).
    pub fn restart<R: Rng>(&mut self, t_ms: f64, rng: &mut R) {
        self.next_ms = if self.is_on() {
            t_ms + <Exp1 as Distribution<f64>>::sample(&Exp1, rng) / self.total_per_ms
        } else {
            f64::INFINITY
        };
    }

    /// Add every event before `t_end_ms` to the synaptic currents `i_syn`; returns how many.
    #[inline]
    pub fn deliver_before<R: Rng>(&mut self, t_end_ms: f64, rng: &mut R, i_syn: &mut [super::lif::State]) -> u64 {
        let mut k = 0;
        while self.next_ms < t_end_ms {
            let u = rng.gen_range(0..2 * self.n);
            let (cell, sign) = (u >> 1, if u & 1 == 0 { 1.0 } else { -1.0 });
            i_syn[cell] += (sign * self.jump_mv) as super::lif::State;
            k += 1;
            self.next_ms += <Exp1 as Distribution<f64>>::sample(&Exp1, rng) / self.total_per_ms;
        }
        k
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
}
