//! Recording. Models report what happened to a [`Recorder`]; they never see HDF5. The run file
//! ([`RunFile`]) is one recorder, [`MemoryRecorder`] (tests, summaries) another.

pub mod memory;
pub mod runfile;
pub mod sonata;
pub mod synapses;

pub use memory::MemoryRecorder;
pub use runfile::RunFile;
pub use synapses::{Boundary, SynapseRecord};

use crate::task::NavigationMap;

/// One action step, as `/steps/*` stores it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepRecord {
    /// Trial number (1-based).
    pub trial: u32,
    /// Position before the move (cm).
    pub position_cm: [f64; 2],
    /// Executed action a^x (rad).
    pub action_rad: f64,
    /// Greedy direction a^o (rad); NaN where the population vector was zero.
    pub greedy_rad: f64,
    pub epsilon: f64,
    pub reward: f64,
    pub delta: f64,
}

/// One trial, as `/trials/*` stores it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrialRecord {
    pub trial: u32,
    /// Steps taken (the step limit when censored).
    pub latency: u32,
    /// The goal was not reached within the step limit.
    pub censored: bool,
    pub start_cm: [f64; 2],
    pub optimal_latency: u32,
    pub wall_hits: u32,
}

/// Which spike population a batch belongs to (SONATA population name).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Population {
    PlaceCells,
    ActionCells,
}

impl Population {
    pub fn name(self) -> &'static str {
        match self {
            Population::PlaceCells => "place_cells",
            Population::ActionCells => "action_cells",
        }
    }
}

/// Sink for everything a run produces. All methods but `step` and `trial` have no-op defaults
/// so a recorder takes only what it needs.
pub trait Recorder {
    fn step(&mut self, step: &StepRecord);
    fn trial(&mut self, trial: &TrialRecord);

    /// A per-step quantity beyond [`StepRecord`], stored as the dataset `path` (for example
    /// `steps/eval_start_ms` or `shadow/corr_tag_trace`): one value per call, in step order.
    fn step_value(&mut self, _path: &str, _value: f64) {}

    /// A batch of spikes of one population, in time order within the batch.
    fn spikes(&mut self, _population: Population, _times_ms: &[f64], _node_ids: &[u64]) {}

    /// A navigation map: the final one (`trial = None`) or the one after trial K.
    /// `prefix` is "" for the agent's own map or e.g. "shadow/rate" for a shadow model's.
    fn navigation_map(&mut self, _prefix: &str, _trial: Option<usize>, _map: &NavigationMap) {}

    /// A dense row-major matrix such as `weights/final`.
    fn matrix(&mut self, _path: &str, _rows: usize, _cols: usize, _data: &[f64]) {}

    /// A scalar attribute of the run (e.g. `readout_gain_hz_per_q` of the spiking model).
    fn attribute(&mut self, _name: &str, _value: f64) {}

    /// What the synapse monitors recorded (`/synapses/*`), once at the end of a run.
    fn synapses(&mut self, _record: &SynapseRecord) {}
}

/// A recorder that keeps nothing (benchmarks, map-only evaluations).
#[derive(Debug, Default)]
pub struct NullRecorder;

impl Recorder for NullRecorder {
    fn step(&mut self, _: &StepRecord) {}
    fn trial(&mut self, _: &TrialRecord) {}
}
