//! What a run reports: the typed records of the trial loop and of the models, and the
//! [`Recorder`] they are reported to. This vocabulary sits with the trial loop that drives it,
//! so models and the loop see no storage: the HDF5 run file (`record::RunFile`) is one
//! recorder, [`MemoryRecorder`](super::MemoryRecorder) (tests, validation) another. Where each
//! record goes in a run file, and under which dataset names, is `record::schema`'s
//! business alone.

use super::map::NavigationMap;
use std::borrow::Cow;

/// One action step of the trial loop.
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

/// One trial of the trial loop.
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

/// What an agent that moves itself (continuous control, [`super::SelfDriven`]) adds to each
/// trial: the goal in force (the schedule), the time to it and the visits to the previous goal.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DrivenTrialRecord {
    /// Index (0-based) of the goal of the trial in the schedule.
    pub goal_index: f64,
    pub goal_x_au: f64,
    pub goal_y_au: f64,
    pub goal_radius_au: f64,
    /// Time (ms) at which the agent was first inside the goal; NaN when it never was.
    pub time_to_goal_ms: f64,
    /// Simulated time of the trial (ms), the post-reward pause included.
    pub duration_ms: f64,
    /// First time (ms) inside the previous goal of the schedule; NaN: no visit (or no previous goal).
    pub old_goal_first_ms: f64,
    /// Time (ms) spent inside the previous goal.
    pub old_goal_ms: f64,
}

/// A self-moving agent's position at one time of a trial.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DrivenStepRecord {
    pub trial: f64,
    /// Time in the trial (ms, 1-based steps).
    pub time_ms: f64,
    /// Position after the step's move (a.u. of the model).
    pub x_au: f64,
    pub y_au: f64,
}

/// What the spiking agent adds to each action step (one per theta cycle), reported at the end
/// of the generalisation phase (times on the spike clock, ms).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SpikingStepRecord {
    /// Start of the evaluation at s whose a^o the step used.
    pub eval_start_ms: f64,
    /// Fraction of action cells at exactly the baseline count in that evaluation.
    pub readout_at_baseline: f64,
    /// Fraction of action cells at the read-out's floor or ceiling in that evaluation.
    pub readout_at_floor_or_ceiling: f64,
    /// Q̂ at the executed action a^x.
    pub q_taken: f64,
    pub generalisation_start_ms: f64,
    /// End of the generalisation phase (the theta cycle).
    pub cycle_end_ms: f64,
}

/// What shadow mode (the rate model run alongside the spiking one) adds to each action step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ShadowStepRecord {
    /// Pearson correlation between the tags c and the trace p after the generalisation phase.
    pub corr_tag_trace: f64,
    /// Angle between the two models' greedy directions (NaN where either is undefined).
    pub greedy_angle_deg: f64,
    /// Both models' Q at the executed action.
    pub q_rate: f64,
    pub q_spiking: f64,
    /// The rate model's δ on the same transition.
    pub delta_rate: f64,
}

/// The spiking model's derived constants, reported once per run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SpikingRunRecord {
    pub readout_gain_hz_per_q: f64,
    pub readout_mv_per_q: f64,
    pub baseline_drive_mv: f64,
    pub psp_mv_per_weight: f64,
    pub kappa: f64,
    pub eta_s: f64,
    /// The measured bump's mass-equivalent rate over the phase (Hz; the calibration).
    pub bump_mass_rate_hz: f64,
    /// The constant bump rate that gives the calibration's κ (Hz).
    pub bump_credit_rate_hz: f64,
}

/// The calibration a spiking run used (`spiking::calibration`), reported once per run: what the
/// bump measurement was computed from and what it gave.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CalibrationRecord {
    /// `measured` (the model's own bump phase, simulated) or `override` (a flat bump).
    pub source: String,
    /// The parameters the measurement depends on, as TOML text (the override's one line).
    pub inputs: String,
    /// FNV-1a hash of `inputs`, 16 hex digits (also the seed of the measurement's stream).
    pub hash: String,
    /// Step of the bump profile (ms).
    pub dt_ms: f64,
    /// Mean action-cell spikes at the end of each step of the bump phase, per phase and per
    /// unit of Σ_i ²r_i (empty for the override).
    pub bump_per_step: Vec<f64>,
}

/// Weights of the PC→AC projection as a dense row-major N_AC × N_PC matrix: borrowed where the
/// model stores them so, a copy where it does not (the spiking model stores them PC-major).
/// It lives with the records (the recorder shows it) so that `agent.rs` and `record.rs` do not
/// import each other.
#[derive(Debug, Clone)]
pub struct WeightsView<'a> {
    pub n_ac: usize,
    pub n_pc: usize,
    pub data: Cow<'a, [f64]>,
}

/// The shadow rate model's state at the end of the run: its weights and navigation map.
#[derive(Debug, Clone)]
pub struct ShadowFinalRecord<'a> {
    pub weights: WeightsView<'a>,
    pub map: NavigationMap,
}

/// Which spike population a batch belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Population {
    PlaceCells,
    ActionCells,
}

/// Spikes of both populations, each in time order, kept for a recorder: one buffer for every
/// model that records spikes (the 2003 model's phase, a Brzosko trial), so that their spikes
/// reach the run file through the same two calls.
#[derive(Debug, Clone, Default)]
pub struct SpikeLog {
    pub pc_times_ms: Vec<f64>,
    pub pc_ids: Vec<u64>,
    pub ac_times_ms: Vec<f64>,
    pub ac_ids: Vec<u64>,
}

impl SpikeLog {
    pub fn clear(&mut self) {
        self.pc_times_ms.clear();
        self.pc_ids.clear();
        self.ac_times_ms.clear();
        self.ac_ids.clear();
    }

    /// Place cells `ids` spiked at `t_ms`.
    pub fn place_cells(&mut self, t_ms: f64, ids: impl IntoIterator<Item = u64>) {
        Self::push(&mut self.pc_times_ms, &mut self.pc_ids, t_ms, ids);
    }

    /// Action cells `ids` spiked at `t_ms`.
    pub fn action_cells(&mut self, t_ms: f64, ids: impl IntoIterator<Item = u64>) {
        Self::push(&mut self.ac_times_ms, &mut self.ac_ids, t_ms, ids);
    }

    fn push(times: &mut Vec<f64>, out: &mut Vec<u64>, t_ms: f64, ids: impl IntoIterator<Item = u64>) {
        out.extend(ids);
        times.resize(out.len(), t_ms);
    }

    /// Report both populations' spikes to `rec` (place cells first, as the run file groups them).
    pub fn emit(&self, rec: &mut dyn Recorder) {
        rec.spikes(Population::PlaceCells, &self.pc_times_ms, &self.pc_ids);
        rec.spikes(Population::ActionCells, &self.ac_times_ms, &self.ac_ids);
    }
}

/// Where in the theta cycle a synapse monitor takes a sample.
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

/// Everything the synapse monitors of one run recorded: tag c_ij and weight w_ij of chosen
/// PC→AC synapses, and optionally the tag field Σ_i c_ij, at each phase boundary.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SynapseRecord {
    /// (action cell i, place cell j) per monitored synapse.
    pub pairs: Vec<[u64; 2]>,
    /// How the pairs were chosen.
    pub selection: String,
    /// Time of each sample, on the spike clock.
    pub time_ms: Vec<f64>,
    /// The [`Boundary`] of each sample, as its code.
    pub boundary: Vec<u8>,
    /// Trial (1-based) and step (row of the step table, 0-based) of each sample.
    pub trial: Vec<u32>,
    pub step: Vec<u64>,
    /// Row-major samples × pairs (weights in rate-model units).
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
}

/// Sink for everything a run produces. All methods but `step` and `trial` have no-op defaults
/// so a recorder takes only what it needs.
pub trait Recorder {
    fn step(&mut self, step: &StepRecord);
    fn trial(&mut self, trial: &TrialRecord);

    /// The spiking agent's part of the current step (one per step, at the end of its
    /// generalisation phase; the loop's [`StepRecord`] follows after the move).
    fn spiking_step(&mut self, _step: &SpikingStepRecord) {}

    /// Shadow mode's part of the current step.
    fn shadow_step(&mut self, _step: &ShadowStepRecord) {}

    /// A self-moving agent's part of the trial (before [`Recorder::trial`]).
    fn driven_trial(&mut self, _trial: &DrivenTrialRecord) {}

    /// A self-moving agent's position at one time of a trial.
    fn driven_step(&mut self, _step: &DrivenStepRecord) {}

    /// The spiking model's derived constants (once per run).
    fn spiking_run(&mut self, _run: &SpikingRunRecord) {}

    /// The calibration the spiking model used (once per run).
    fn calibration(&mut self, _record: &CalibrationRecord) {}

    /// A batch of spikes of one population, in time order within the batch.
    fn spikes(&mut self, _population: Population, _times_ms: &[f64], _node_ids: &[u64]) {}

    /// The agent's navigation map: the final one (`trial = None`) or the one after trial K.
    fn navigation_map(&mut self, _trial: Option<usize>, _map: &NavigationMap) {}

    /// The agent's PC→AC weights at the end of the run.
    fn final_weights(&mut self, _weights: &WeightsView) {}

    /// The shadow rate model's weights and map at the end of the run.
    fn shadow_final(&mut self, _record: &ShadowFinalRecord) {}

    /// What the synapse monitors recorded, once at the end of a run.
    fn synapses(&mut self, _record: &SynapseRecord) {}
}

/// A recorder that keeps nothing (benchmarks, map-only evaluations).
#[derive(Debug, Default)]
pub struct NullRecorder;

impl Recorder for NullRecorder {
    fn step(&mut self, _: &StepRecord) {}
    fn trial(&mut self, _: &TrialRecord) {}
}
