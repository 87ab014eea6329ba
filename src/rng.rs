//! Reproducible random streams. Every run derives its own independent xoshiro256++ streams
//! from (seed, run index, purpose) through SplitMix64, so a run's output depends on nothing
//! else: not on the thread that ran it, the shard it was in, or the runs before it.
//!
//! Purposes are separate streams so that, for example, the start positions of replicate r are
//! the same for the rate and the spiking model (paired comparisons), and recording a
//! navigation map does not change the trajectory that follows it.

use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

/// The generator used everywhere in spikenav.
pub type SimRng = Xoshiro256PlusPlus;

/// What a stream is used for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u64)]
pub enum Purpose {
    /// Random place-cell centres (layout = "random").
    Layout = 1,
    /// Start positions of the trials.
    Starts = 2,
    /// ε-greedy choices and random directions where the population vector is undefined.
    Policy = 3,
    /// Spike generation and membrane initialisation of the spiking model.
    Spikes = 4,
    /// Evaluation phases run only to draw navigation maps (spiking model).
    Map = 5,
    /// Anything a benchmark or validation needs of its own.
    Aux = 6,
    /// The calibration's own simulation of a model's bump phase (seeded by its inputs' hash).
    Calibration = 7,
    /// A second realisation of a spiking run's network (its spikes and map phases), driven
    /// along the first one's moves: validation's noise ceiling for the tags (V1).
    Replica = 8,
}

/// SplitMix64 step: a bijective, well-mixing function of its input.
fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The stream for (seed, run index, purpose).
pub fn stream(seed: u64, run_index: u64, purpose: Purpose) -> SimRng {
    let mut key = splitmix64(seed);
    key = splitmix64(key ^ run_index.wrapping_mul(0xD1B5_4A32_D192_ED03));
    key = splitmix64(key ^ (purpose as u64).wrapping_mul(0xA24B_AED4_963E_E407));
    let mut bytes = [0u8; 32];
    let mut s = key;
    for chunk in bytes.chunks_mut(8) {
        s = splitmix64(s);
        chunk.copy_from_slice(&s.to_le_bytes());
    }
    SimRng::from_seed(bytes)
}

/// Identifies one run: the seed and the replicate (run) index within it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct RunId {
    pub seed: u64,
    pub run_index: u64,
}

impl RunId {
    pub fn new(seed: u64, run_index: u64) -> Self {
        Self { seed, run_index }
    }

    pub fn stream(&self, purpose: Purpose) -> SimRng {
        stream(self.seed, self.run_index, purpose)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;

    #[test]
    fn streams_differ_by_every_component_and_repeat() {
        let a: u64 = stream(1, 0, Purpose::Policy).gen();
        assert_eq!(a, stream(1, 0, Purpose::Policy).gen::<u64>());
        assert_ne!(a, stream(2, 0, Purpose::Policy).gen::<u64>());
        assert_ne!(a, stream(1, 1, Purpose::Policy).gen::<u64>());
        assert_ne!(a, stream(1, 0, Purpose::Starts).gen::<u64>());
    }
}
