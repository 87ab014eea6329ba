//! What a run of a `brzosko2017` model will cost, estimated before anything is allocated: the
//! memory it holds at once and the size of its run file, both in the worst case (every trial
//! runs to its timeout), and the synapse work. The house's `budget::check_against` asks for
//! this cost and the parameters that drive it, and refuses an oversized Brzosko run in
//! `spikenav run`, `experiment` and the Python API with the same error as an oversized 2003
//! run. This file imports nothing of the budget (the budget imports it).
//!
//! The byte counts per item are upper estimates of this code's containers (tests/brzosko_budget.rs
//! checks the file estimate against written run files): per synapse the weights, the
//! trial-start weights, the eligibility, its last-update step, the wall mask and the run
//! file's copy of the final weights; per position sample (`/motion`) four f64 columns, doubled
//! in memory for the slack of growing vectors; per spike a time (f64) and a node id (u64). The
//! file size is of the data uncompressed: gzip (`record::h5::compressed`) shrinks the large
//! datasets by what their values allow, so the file is smaller (≈ half with positions).

use super::brzosko::BrzoskoConfig;
use super::{fmt_num, ModelConfig};

/// Bytes per place-cell → action-neuron synapse held in memory (w, w_start, e: 8 each; e's
/// step: 4; mask: 8; the final weights' copy for the run file: 8; rounded up).
pub const BYTES_PER_SYNAPSE: f64 = 48.0;
/// Bytes per action-neuron pair (the fixed lateral ring, f64).
pub const BYTES_PER_AN_PAIR: f64 = 8.0;
/// Bytes per cell of per-cell state (traces, PSP states, filters, centres, wall flags).
pub const BYTES_PER_CELL: f64 = 128.0;
/// Bytes per trial held in memory: the loop's trial record, the driven trial record (eight
/// f64) and the summary's row, with the slack of growing vectors.
pub const BYTES_PER_TRIAL: f64 = 256.0;
/// Bytes per trial in the run file: the shared `/trials` columns (trial, latency, censored,
/// wall hits, start, optimal latency) and the kind's eight (goal, times, old-goal visits).
pub const FILE_BYTES_PER_TRIAL: f64 = 128.0;
/// Bytes per `/motion` sample in the run file: trial, time, x, y (f64 each).
pub const FILE_BYTES_PER_POSITION: f64 = 32.0;
/// Bytes per recorded spike, in memory (one trial's log) and in the file: time (f64), node (u64).
pub const BYTES_PER_SPIKE: f64 = 16.0;
/// What a run file of this kind holds whatever its size: HDF5 headers, the model text, the
/// provenance and digest attributes, `/task`, dataset descriptions (measured ≈ 68 KiB).
pub const FILE_BYTES_FIXED: f64 = 96.0 * 1024.0;

/// What a run of this kind costs, the process's fixed part aside (the house's budget adds it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cost {
    pub n_pc: f64,
    pub n_ac: f64,
    /// Worst-case bytes held at once by the model and its records.
    pub bytes: f64,
    /// Worst-case 1 ms steps (every trial to its timeout).
    pub steps: f64,
    /// Worst-case run-file size, uncompressed (bytes).
    pub file_bytes: f64,
}

/// The cost of a run of `trials` trials of the Brzosko model `b` (its house settings in
/// `cfg.recording`).
pub fn cost(cfg: &ModelConfig, b: &BrzoskoConfig, trials: usize) -> Cost {
    let per_side = (2.0 * b.task.half_side_au / b.place_cells.spacing_au).round() + 1.0;
    let n_pc = per_side * per_side;
    let n_ac = b.action_neurons.n as f64;
    let synapses = n_pc * n_ac;
    let trials_f = trials as f64;
    let timeout = b.task.timeout_ms as f64;
    let steps = trials_f * timeout;
    // Positions every `position_every_ms` steps and at each closing step.
    let every = b.recording.position_every_ms;
    let positions = if every == 0 { 0.0 } else { trials_f * ((timeout / every as f64).floor() + 1.0) };
    // Spikes: the trials asked for; a place cell spikes with probability ≤ peak·dt per step
    // (the largest mean count), an action neuron at most once per step.
    let spike_trials = if cfg.recording.spike_all_trials {
        trials_f
    } else {
        cfg.recording.spike_trials.iter().filter(|&&k| k <= trials).count() as f64
    };
    let pc_per_step = n_pc * (b.place_cells.peak_rate_hz * 1e-3 * b.task.dt_ms).min(1.0);
    let spikes_per_trial = timeout * (pc_per_step + n_ac);
    let spikes = spike_trials * spikes_per_trial;
    // In memory: one trial's spike log before it goes to the file (at most every cell every
    // step), the positions and the trial records until the tables are written.
    let trial_log = if spike_trials > 0.0 { timeout * (n_pc + n_ac) * BYTES_PER_SPIKE } else { 0.0 };
    let bytes = synapses * BYTES_PER_SYNAPSE
        + n_ac * n_ac * BYTES_PER_AN_PAIR
        + (n_pc + n_ac) * BYTES_PER_CELL
        + trials_f * BYTES_PER_TRIAL
        + positions * 2.0 * FILE_BYTES_PER_POSITION
        + trial_log;
    let file = FILE_BYTES_FIXED
        + synapses * 8.0
        + n_pc * 16.0
        + n_ac * 8.0
        + trials_f * FILE_BYTES_PER_TRIAL
        + positions * FILE_BYTES_PER_POSITION
        + spikes * BYTES_PER_SPIKE;
    Cost { n_pc, n_ac, bytes, steps, file_bytes: file }
}

/// The parameters that drive a Brzosko run's cost, for the budget's refusal.
pub fn drivers(cfg: &ModelConfig, b: &BrzoskoConfig, trials: usize, c: &Cost) -> String {
    format!(
        "brzosko.place_cells.spacing_au = {} (N_PC = {}), brzosko.action_neurons.n = {} ({} synapses); trials = \
         {trials} × brzosko.task.timeout_ms = {} (worst case, every trial times out); \
         brzosko.recording.position_every_ms = {}; spikes of {} trials",
        fmt_num(b.place_cells.spacing_au),
        fmt_num(c.n_pc),
        b.action_neurons.n,
        fmt_num(c.n_pc * c.n_ac),
        b.task.timeout_ms,
        b.recording.position_every_ms,
        if cfg.recording.spike_all_trials { "all".to_string() } else { format!("{:?}", cfg.recording.spike_trials) }
    )
}
