//! The kind's random-source seam: everything random in a trial is a uniform draw in [0, 1),
//! consumed in the original's order (per step: one per place cell, then one per action neuron).
//! [`StreamUniforms`] draws them from the run's own xoshiro256++ stream; [`OctaveMt`] replays
//! the draws of the original code run in GNU Octave, from its generator state
//! (tests/brzosko_replay.rs).

use crate::rng::SimRng;
use rand::Rng;

/// A source of uniform draws in [0, 1).
pub trait Uniforms {
    /// Fill `out` with the next draws, in order.
    fn fill(&mut self, out: &mut [f64]);
}

/// The run's own stream (production runs).
pub struct StreamUniforms(pub SimRng);

impl Uniforms for StreamUniforms {
    fn fill(&mut self, out: &mut [f64]) {
        for x in out {
            *x = self.0.gen::<f64>();
        }
    }
}

/// Octave's `rand` (MT19937, 53-bit doubles as `randu53` in liboctave's randmtzig.cc), started
/// from a state `rand("state")` returned: 624 words and the count `left`. It exists to feed
/// spikenav the very draws the original consumed.
#[derive(Clone)]
pub struct OctaveMt {
    mt: [u32; 624],
    /// Index of the next word to output; 624 = regenerate first.
    idx: usize,
}

impl OctaveMt {
    /// From the 625 words of `rand("state")`.
    pub fn from_state(words: &[u32]) -> Self {
        assert_eq!(words.len(), 625, "an Octave generator state has 625 words");
        let mut mt = [0u32; 624];
        mt.copy_from_slice(&words[..624]);
        let left = words[624] as usize;
        assert!((1..=625).contains(&left), "left = {left} is not a state Octave writes");
        Self { mt, idx: 625 - left }
    }

    /// The state as `rand("state")` would return it now.
    pub fn state(&self) -> Vec<u32> {
        let mut s = self.mt.to_vec();
        s.push((625 - self.idx) as u32);
        s
    }

    fn twist(&mut self) {
        const UPPER: u32 = 0x8000_0000;
        const LOWER: u32 = 0x7fff_ffff;
        for k in 0..624 {
            let y = (self.mt[k] & UPPER) | (self.mt[(k + 1) % 624] & LOWER);
            let mag = if y & 1 == 1 { 0x9908_b0df } else { 0 };
            self.mt[k] = self.mt[(k + 397) % 624] ^ (y >> 1) ^ mag;
        }
        self.idx = 0;
    }

    fn next_u32(&mut self) -> u32 {
        if self.idx >= 624 {
            self.twist();
        }
        let mut y = self.mt[self.idx];
        self.idx += 1;
        y ^= y >> 11;
        y ^= (y << 7) & 0x9d2c_5680;
        y ^= (y << 15) & 0xefc6_0000;
        y ^ (y >> 18)
    }

    /// One double as Octave's `rand` makes it.
    pub fn next_f64(&mut self) -> f64 {
        loop {
            let a = self.next_u32() >> 5;
            let b = self.next_u32() >> 6;
            if a != 0 || b != 0 {
                return (a as f64 * 67_108_864.0 + b as f64) / 9_007_199_254_740_992.0;
            }
        }
    }
}

impl Uniforms for OctaveMt {
    fn fill(&mut self, out: &mut [f64]) {
        for x in out {
            *x = self.next_f64();
        }
    }
}
