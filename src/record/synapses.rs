//! What synapse monitors recorded (`/synapses/*` of a run file): tag c_ij and weight w_ij of
//! chosen PC→AC synapses, and optionally the tag field Σ_i c_ij, at each phase boundary.
//!
//! | dataset | shape | meaning |
//! |---|---|---|
//! | `pairs` | (k, 2) u64 | (action cell i, place cell j) of each monitored synapse |
//! | `time_ms` | (m,) f64 | time of each sample, on the spike clock |
//! | `boundary` | (m,) u8 | 0 = generalisation start, 1 = generalisation end, 2 = dopamine |
//! | `trial`, `step` | (m,) u32, u64 | trial (1-based); row of `/steps` (0-based) |
//! | `tag`, `weight` | (m, k) f64 | c_ij and w_ij at the sample (weights in rate-model units) |
//! | `tag_field` | (m, N_PC) f64 | Σ_i c_ij per place cell (only with `tag_field = true`) |
//!
//! The group attribute `selection` says how the pairs were chosen, `boundaries` names the codes.

use super::runfile::{ensure_group, write_str_attr, write_vec};
use anyhow::Result;
use hdf5::File;
use ndarray::Array2;

/// Where in the theta cycle a sample is taken.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum Boundary {
    /// End of the evaluation at s, start of the generalisation phase (after the per-phase
    /// resets: with τ_c = 0 the tags are already cleared).
    GeneralisationStart = 0,
    /// End of the generalisation phase: the tags have grown.
    GeneralisationEnd = 1,
    /// After the dopamine for δ̂ (end of the evaluation at s', or the goal), before a direct
    /// reward clears the tags: the weights include this step's update.
    Dopamine = 2,
}

/// The attribute `boundaries` of `/synapses`.
pub const BOUNDARY_NAMES: &str = "0 = generalisation start (end of the evaluation at s), \
1 = generalisation end, 2 = after the dopamine pulse for delta (end of the evaluation at s'; \
before a direct reward clears the tags)";

/// Everything the monitors of one run recorded.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SynapseRecord {
    /// (action cell i, place cell j) per monitored synapse.
    pub pairs: Vec<[u64; 2]>,
    /// How the pairs were chosen (stored as the attribute `selection`).
    pub selection: String,
    pub time_ms: Vec<f64>,
    pub boundary: Vec<u8>,
    pub trial: Vec<u32>,
    pub step: Vec<u64>,
    /// Row-major samples × pairs.
    pub tag: Vec<f64>,
    pub weight: Vec<f64>,
    /// Row-major samples × N_PC, when the tag field is recorded.
    pub tag_field: Option<Vec<f64>>,
    pub n_pc: usize,
}

impl SynapseRecord {
    pub fn samples(&self) -> usize {
        self.time_ms.len()
    }

    /// Write `/synapses/*` into the run file.
    pub fn write(&self, f: &File) -> Result<()> {
        let g = ensure_group(f, "synapses")?;
        write_str_attr(&g, "selection", &self.selection)?;
        write_str_attr(&g, "boundaries", BOUNDARY_NAMES)?;
        let (m, k) = (self.samples(), self.pairs.len());
        let pairs = Array2::from_shape_vec((k, 2), self.pairs.iter().flatten().copied().collect())?;
        g.new_dataset_builder().with_data(&pairs).create("pairs")?;
        write_vec(&g, "time_ms", &self.time_ms)?;
        write_vec(&g, "boundary", &self.boundary)?;
        write_vec(&g, "trial", &self.trial)?;
        write_vec(&g, "step", &self.step)?;
        for (name, data) in [("tag", &self.tag), ("weight", &self.weight)] {
            let a = Array2::from_shape_vec((m, k), data.clone())?;
            g.new_dataset_builder().with_data(&a).create(name)?;
        }
        if let Some(field) = &self.tag_field {
            let a = Array2::from_shape_vec((m, self.n_pc), field.clone())?;
            g.new_dataset_builder().with_data(&a).create("tag_field")?;
        }
        Ok(())
    }
}
