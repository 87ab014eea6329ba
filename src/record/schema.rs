//! The run file's layout (docs/model.md §6): every group, dataset and attribute name of a run file,
//! and which field of which typed record ([`crate::task::record`]) each one holds. Models
//! report records and never name a dataset; the writer ([`super::RunFile`]) and the reader
//! ([`super::RunFileReader`]) both take the names from here, so a name has one home and a
//! typo is a compile error. These names are a contract that `analysis/`, experiment summaries
//! and users' own scripts rely on:
//!
//! - root attributes `spikenav_version`, `git_revision`, `model` (resolved TOML), `seed`, `run_index`, the
//!   SONATA `magic` / `version`, and for the spiking model [`SPIKING_RUN`];
//! - `/task` attributes ([`task_attributes`]);
//! - `/trials/{trial, latency, censored, start_cm (n×2), optimal_latency, wall_hits}`;
//! - `/steps/{trial, position_cm (n×2), action_rad, greedy_rad, epsilon, reward, delta}`, and
//!   the columns of [`SPIKING_STEP`] (spiking model) and [`SHADOW_STEP`] (`--shadow`);
//! - `/weights/final` (N_AC × N_PC), `/shadow/rate/weights_final`;
//! - `/navigation_map/{x_cm, y_cm, angle_rad}`, `/navigation_map/trial_K/...`,
//!   `/shadow/rate/navigation_map/...`;
//! - `/spikes/{place_cells, action_cells}` in the SONATA layout ([`super::sonata`]);
//! - `/cells/place_cells/centre_cm` (N_PC × 2), `/cells/action_cells/preferred_rad` (N_AC);
//! - `/synapses/*` when the run has synapse monitors ([`super::synapses`]).
//!
//! Every dataset carries `units`, `description` and `dimensions` attributes from its entry in
//! [`DATASETS`], the one list of what a run file holds.

use crate::config::TaskConfig;
use crate::task::record::{
    DrivenStepRecord, DrivenTrialRecord, Population, ShadowStepRecord, SpikingRunRecord, SpikingStepRecord,
};

/// Root attributes.
pub mod root {
    pub const SPIKENAV_VERSION: &str = "spikenav_version";
    /// The resolved model TOML.
    pub const MODEL: &str = "model";
    pub const SEED: &str = "seed";
    pub const RUN_INDEX: &str = "run_index";
    /// Run files of an experiment folder: the digest of the folder's `experiment.toml`
    /// (`Experiment::digest`), so that `merge` and `--resume` refuse a run of another experiment.
    pub const EXPERIMENT_DIGEST: &str = "experiment_digest";
    /// SONATA's `magic` and `version`.
    pub const MAGIC: &str = "magic";
    pub const SONATA_VERSION: &str = "version";
}

/// The SONATA `sorting` enum of a spike population ([`super::sonata`]), with its member names
/// exactly as the format defines them: here, beside the other names of the file, so that every
/// reader of attributes ([`super::h5`]) knows the one enum spikenav writes.
#[allow(non_camel_case_types)]
#[derive(hdf5::H5Type, Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Sorting {
    none = 0,
    by_id = 1,
    by_time = 2,
}

/// The group of the task attributes.
pub const TASK: &str = "task";

/// The `/task` attributes of `t`, in the order they are written.
pub fn task_attributes(t: &TaskConfig) -> [(&'static str, f64); 5] {
    [
        ("arena_cm", t.arena_cm),
        ("goal_x_cm", t.goal_x_cm),
        ("goal_y_cm", t.goal_y_cm),
        ("goal_radius_cm", t.goal_radius_cm),
        ("step_cm", t.step_cm),
    ]
}

/// `/trials`: one row per [`crate::task::record::TrialRecord`].
pub mod trials {
    pub const GROUP: &str = "trials";
    pub const TRIAL: &str = "trial";
    pub const LATENCY: &str = "latency";
    pub const CENSORED: &str = "censored";
    /// n × 2.
    pub const START_CM: &str = "start_cm";
    pub const OPTIMAL_LATENCY: &str = "optimal_latency";
    pub const WALL_HITS: &str = "wall_hits";
    /// The dataset read back before a run file gets its final name.
    pub const LATENCY_PATH: &str = "trials/latency";
}

/// `/steps`: one row per [`crate::task::record::StepRecord`].
pub mod steps {
    pub const GROUP: &str = "steps";
    pub const TRIAL: &str = "trial";
    /// n × 2.
    pub const POSITION_CM: &str = "position_cm";
    pub const ACTION_RAD: &str = "action_rad";
    pub const GREEDY_RAD: &str = "greedy_rad";
    pub const EPSILON: &str = "epsilon";
    pub const REWARD: &str = "reward";
    pub const DELTA: &str = "delta";
}

/// One f64 dataset or attribute (its path) and the record field it holds.
pub type Column<R> = (&'static str, fn(&mut R) -> &mut f64);

/// The value of a column in a record.
pub fn get<R: Copy>(column: &Column<R>, record: &R) -> f64 {
    let mut r = *record;
    *(column.1)(&mut r)
}

/// Per-step datasets of the spiking model, one value per step.
pub const SPIKING_STEP: [Column<SpikingStepRecord>; 6] = [
    ("steps/cycle_end_ms", |r| &mut r.cycle_end_ms),
    ("steps/eval_start_ms", |r| &mut r.eval_start_ms),
    ("steps/generalisation_start_ms", |r| &mut r.generalisation_start_ms),
    ("steps/q_taken", |r| &mut r.q_taken),
    ("steps/readout_at_baseline", |r| &mut r.readout_at_baseline),
    ("steps/readout_at_floor_or_ceiling", |r| &mut r.readout_at_floor_or_ceiling),
];

/// Per-step datasets of shadow mode, one value per step.
pub const SHADOW_STEP: [Column<ShadowStepRecord>; 5] = [
    ("shadow/corr_tag_trace", |r| &mut r.corr_tag_trace),
    ("shadow/delta_rate", |r| &mut r.delta_rate),
    ("shadow/greedy_angle_deg", |r| &mut r.greedy_angle_deg),
    ("shadow/q_rate", |r| &mut r.q_rate),
    ("shadow/q_spiking", |r| &mut r.q_spiking),
];

/// Per-trial datasets of an agent that moves itself (Brzosko et al. 2017): the goal schedule,
/// the time to the goal, the visits to the previous goal.
pub const DRIVEN_TRIAL: [Column<DrivenTrialRecord>; 8] = [
    ("trials/goal_index", |r| &mut r.goal_index),
    ("trials/goal_x_au", |r| &mut r.goal_x_au),
    ("trials/goal_y_au", |r| &mut r.goal_y_au),
    ("trials/goal_radius_au", |r| &mut r.goal_radius_au),
    ("trials/time_to_goal_ms", |r| &mut r.time_to_goal_ms),
    ("trials/duration_ms", |r| &mut r.duration_ms),
    ("trials/old_goal_first_ms", |r| &mut r.old_goal_first_ms),
    ("trials/old_goal_ms", |r| &mut r.old_goal_ms),
];

/// Positions of an agent that moves itself, every `brzosko.recording.position_every_ms`.
pub const DRIVEN_STEP: [Column<DrivenStepRecord>; 4] = [
    ("motion/trial", |r| &mut r.trial),
    ("motion/time_ms", |r| &mut r.time_ms),
    ("motion/x_au", |r| &mut r.x_au),
    ("motion/y_au", |r| &mut r.y_au),
];

/// `/cells` of a brzosko2017 run (positions in the model's arbitrary units).
pub mod driven_cells {
    pub const CENTRE_AU: &str = "centre_au";
    pub const HEADING_RAD: &str = "heading_rad";
}

/// Root attributes of the spiking model's derived constants.
pub const SPIKING_RUN: [Column<SpikingRunRecord>; 8] = [
    ("baseline_drive_mv", |r| &mut r.baseline_drive_mv),
    ("bump_credit_rate_hz", |r| &mut r.bump_credit_rate_hz),
    ("bump_mass_rate_hz", |r| &mut r.bump_mass_rate_hz),
    ("eta_s", |r| &mut r.eta_s),
    ("kappa", |r| &mut r.kappa),
    ("psp_mv_per_weight", |r| &mut r.psp_mv_per_weight),
    ("readout_gain_hz_per_q", |r| &mut r.readout_gain_hz_per_q),
    ("readout_mv_per_q", |r| &mut r.readout_mv_per_q),
];

/// The calibration a spiking run used (`/calibration`): its attributes and the bump profile.
pub mod calibration {
    pub const GROUP: &str = "calibration";
    /// `measured` or `override`.
    pub const SOURCE: &str = "source";
    /// The parameters the bump measurement depends on (TOML text).
    pub const INPUTS: &str = "inputs";
    /// FNV-1a of the inputs, 16 hex digits.
    pub const HASH: &str = "hash";
    pub const DT_MS: &str = "dt_ms";
    pub const BUMP_PER_STEP: &str = "calibration/bump_per_step";
}

/// The agent's weights at the end of the run (N_AC × N_PC).
pub const WEIGHTS_FINAL: &str = "weights/final";
/// The shadow rate model's weights at the end of the run.
pub const SHADOW_WEIGHTS_FINAL: &str = "shadow/rate/weights_final";
/// The shadow rate model's final navigation map.
pub const SHADOW_NAVIGATION_MAP: &str = "shadow/rate/navigation_map";

/// A navigation map group.
pub mod map {
    pub const GROUP: &str = "navigation_map";
    pub const X_CM: &str = "x_cm";
    pub const Y_CM: &str = "y_cm";
    pub const ANGLE_RAD: &str = "angle_rad";
    /// Prefix of the group of the map after trial K inside [`GROUP`].
    pub const TRIAL_PREFIX: &str = "trial_";
}

/// The group of the agent's map: the final one (`None`) or the one after trial K.
pub fn map_group(trial: Option<usize>) -> String {
    match trial {
        None => map::GROUP.to_string(),
        Some(k) => format!("{}/{}{k}", map::GROUP, map::TRIAL_PREFIX),
    }
}

/// `/cells`: the geometry of the two populations.
pub mod cells {
    pub const PLACE_CELLS: &str = "cells/place_cells";
    /// N_PC × 2.
    pub const CENTRE_CM: &str = "centre_cm";
    pub const ACTION_CELLS: &str = "cells/action_cells";
    pub const PREFERRED_RAD: &str = "preferred_rad";
}

/// The group of the SONATA spike reports.
pub const SPIKES: &str = "spikes";

/// The SONATA population name of `p` (`/spikes/<name>`).
pub fn population(p: Population) -> &'static str {
    match p {
        Population::PlaceCells => "place_cells",
        Population::ActionCells => "action_cells",
    }
}

/// The attributes that describe each dataset of a run file, written from [`DATASETS`].
pub mod attr {
    /// The unit of the values, in UDUNITS spelling (`1` for a dimensionless quantity).
    pub const UNITS: &str = "units";
    /// One sentence saying what the values are, in ASCII (h5dump prints other characters as
    /// octal escapes): `delta`, `epsilon`, `Q_hat`, `phi_i`, `sum_i`, `->`.
    pub const DESCRIPTION: &str = "description";
    /// One label per axis of the dataset (a string list as long as the dataset's rank).
    pub const DIMENSIONS: &str = "dimensions";
    /// The source revision that wrote the file (root attribute, every output file).
    pub const GIT_REVISION: &str = "git_revision";
}

/// Where to look for the description of a dataset, and what it holds.
#[derive(Debug, Clone, Copy)]
pub struct DatasetDoc {
    /// The dataset's path; `trial_K` stands for the map after any trial K.
    pub path: &'static str,
    pub units: &'static str,
    /// One label per axis.
    pub dimensions: &'static [&'static str],
    pub description: &'static str,
    /// When the dataset is written (`always`, or the option or model that adds it).
    pub when: &'static str,
}

const fn ds(
    path: &'static str,
    units: &'static str,
    dimensions: &'static [&'static str],
    when: &'static str,
    description: &'static str,
) -> DatasetDoc {
    DatasetDoc { path, units, dimensions, description, when }
}

/// The axes' labels.
const TRIAL: &[&str] = &["trial"];
const TRIAL_XY: &[&str] = &["trial", "xy"];
const STEP: &[&str] = &["step"];
const STEP_XY: &[&str] = &["step", "xy"];
const MAP_POINT: &[&str] = &["map_point"];
const WEIGHTS: &[&str] = &["action_cell", "place_cell"];
const SPIKE: &[&str] = &["spike"];
const SAMPLE: &[&str] = &["sample"];

/// Every dataset a run file can hold (the spiking and shadow ones only with that model or
/// option). The writer labels each dataset from this list and refuses a dataset missing from
/// it, so the list is complete; `spikenav layout` prints it as the docs' file-layout table.
pub const DATASETS: &[DatasetDoc] = &[
    ds("trials/trial", "1", TRIAL, "always", "trial number (1-based)"),
    ds("trials/latency", "steps", TRIAL, "always", "steps taken to reach the goal (the step limit when censored)"),
    ds("trials/censored", "1", TRIAL, "always", "true when the goal was not reached within the step limit"),
    ds("trials/start_cm", "cm", TRIAL_XY, "always", "start position (x, y)"),
    ds("trials/optimal_latency", "steps", TRIAL, "always", "fewest steps from the start to the goal disc"),
    ds("trials/wall_hits", "1", TRIAL, "always", "moves that hit the wall during the trial"),
    ds("steps/trial", "1", STEP, "always", "trial of the step (1-based)"),
    ds("steps/position_cm", "cm", STEP_XY, "always", "position before the move (x, y)"),
    ds("steps/action_rad", "rad", STEP, "always", "executed direction a^x"),
    ds("steps/greedy_rad", "rad", STEP, "always", "greedy direction a^o (NaN where the population vector was zero)"),
    ds("steps/epsilon", "1", STEP, "always", "exploration probability epsilon at the step"),
    ds("steps/reward", "1", STEP, "always", "reward r received after the move"),
    ds("steps/delta", "1", STEP, "always", "reward-prediction error delta of the transition"),
    ds("steps/cycle_end_ms", "ms", STEP, "spiking", "end of the generalisation phase (the theta cycle), spike clock"),
    ds("steps/eval_start_ms", "ms", STEP, "spiking", "start of the evaluation at s whose a^o the step used"),
    ds("steps/generalisation_start_ms", "ms", STEP, "spiking", "start of the generalisation phase"),
    ds("steps/q_taken", "1", STEP, "spiking", "read-out Q_hat at the executed action a^x"),
    ds("steps/readout_at_baseline", "1", STEP, "spiking", "fraction of action cells at exactly the baseline count"),
    ds(
        "steps/readout_at_floor_or_ceiling",
        "1",
        STEP,
        "spiking",
        "fraction of action cells at the read-out's floor or ceiling",
    ),
    ds("shadow/corr_tag_trace", "1", STEP, "--shadow", "Pearson correlation of the tags c and the trace p"),
    ds("shadow/delta_rate", "1", STEP, "--shadow", "the rate model's delta on the same transition"),
    ds("shadow/greedy_angle_deg", "degree", STEP, "--shadow", "angle between the two models' greedy directions"),
    ds("shadow/q_rate", "1", STEP, "--shadow", "the rate model's Q at the executed action"),
    ds("shadow/q_spiking", "1", STEP, "--shadow", "the spiking model's Q_hat at the executed action"),
    ds("shadow/rate/weights_final", "1", WEIGHTS, "--shadow", "the shadow rate model's weights w_ij at the end"),
    ds("shadow/rate/navigation_map/x_cm", "cm", MAP_POINT, "--shadow", "map sample point x"),
    ds("shadow/rate/navigation_map/y_cm", "cm", MAP_POINT, "--shadow", "map sample point y"),
    ds(
        "shadow/rate/navigation_map/angle_rad",
        "rad",
        MAP_POINT,
        "--shadow",
        "the shadow rate model's greedy direction",
    ),
    ds(
        "calibration/bump_per_step",
        "1",
        &["bump_step"],
        "spiking model",
        "calibration: mean action-cell spikes at the end of each dt step of the bump phase, per phase and per unit of sum_i 2r_i",
    ),
    ds("weights/final", "1", WEIGHTS, "always", "PC->AC weights w_ij at the end of the run (rate-model units)"),
    ds("navigation_map/x_cm", "cm", MAP_POINT, "always", "map sample point x"),
    ds("navigation_map/y_cm", "cm", MAP_POINT, "always", "map sample point y"),
    ds("navigation_map/angle_rad", "rad", MAP_POINT, "always", "greedy direction at the point, end of the run"),
    ds("navigation_map/trial_K/x_cm", "cm", MAP_POINT, "recording.map_trials", "map sample point x"),
    ds("navigation_map/trial_K/y_cm", "cm", MAP_POINT, "recording.map_trials", "map sample point y"),
    ds("navigation_map/trial_K/angle_rad", "rad", MAP_POINT, "recording.map_trials", "greedy direction after trial K"),
    ds("cells/place_cells/centre_cm", "cm", &["place_cell", "xy"], "always", "place-field centre c_j (x, y)"),
    ds("cells/action_cells/preferred_rad", "rad", &["action_cell"], "always", "preferred direction phi_i"),
    ds("spikes/place_cells/timestamps", "ms", SPIKE, "--record-spikes", "spike time, spike clock (SONATA)"),
    ds("spikes/place_cells/node_ids", "1", SPIKE, "--record-spikes", "place cell j of the spike (SONATA)"),
    ds("spikes/action_cells/timestamps", "ms", SPIKE, "--record-spikes", "spike time, spike clock (SONATA)"),
    ds("spikes/action_cells/node_ids", "1", SPIKE, "--record-spikes", "action cell i of the spike (SONATA)"),
    ds("trials/goal_index", "1", TRIAL, "brzosko2017", "goal of the trial in the schedule (0-based)"),
    ds("trials/goal_x_au", "a.u.", TRIAL, "brzosko2017", "centre x of the trial's goal"),
    ds("trials/goal_y_au", "a.u.", TRIAL, "brzosko2017", "centre y of the trial's goal"),
    ds("trials/goal_radius_au", "a.u.", TRIAL, "brzosko2017", "radius of the trial's goal"),
    ds("trials/time_to_goal_ms", "ms", TRIAL, "brzosko2017", "time of the first step inside the goal (NaN: timeout)"),
    ds("trials/duration_ms", "ms", TRIAL, "brzosko2017", "simulated time of the trial, post-reward pause included"),
    ds("trials/old_goal_first_ms", "ms", TRIAL, "brzosko2017", "first step inside the previous goal (NaN: none)"),
    ds("trials/old_goal_ms", "ms", TRIAL, "brzosko2017", "time spent inside the previous goal"),
    ds("motion/trial", "1", STEP, "brzosko2017", "trial of the sample (1-based)"),
    ds("motion/time_ms", "ms", STEP, "brzosko2017", "time in the trial (ms steps, 1-based)"),
    ds("motion/x_au", "a.u.", STEP, "brzosko2017", "position x after the step's move"),
    ds("motion/y_au", "a.u.", STEP, "brzosko2017", "position y after the step's move"),
    ds("cells/place_cells/centre_au", "a.u.", &["place_cell", "xy"], "brzosko2017", "place-field centre (x, y)"),
    ds("cells/action_cells/heading_rad", "rad", &["action_cell"], "brzosko2017", "heading theta_j, clockwise from +y"),
    ds("synapses/pairs", "1", &["synapse", "ij"], "--record-synapses", "(action cell i, place cell j) per monitor"),
    ds("synapses/time_ms", "ms", SAMPLE, "--record-synapses", "time of the sample, spike clock"),
    ds("synapses/boundary", "1", SAMPLE, "--record-synapses", "phase boundary code (attribute `boundaries`)"),
    ds("synapses/trial", "1", SAMPLE, "--record-synapses", "trial of the sample (1-based)"),
    ds("synapses/step", "1", SAMPLE, "--record-synapses", "row of /steps of the sample (0-based)"),
    ds("synapses/tag", "1", &["sample", "synapse"], "--record-synapses", "tag c_ij of each monitored synapse"),
    ds("synapses/weight", "1", &["sample", "synapse"], "--record-synapses", "weight w_ij (rate-model units)"),
    ds("synapses/tag_field", "1", &["sample", "place_cell"], "--record-synapses field", "tag field sum_i c_ij"),
];

/// The entry of [`DATASETS`] describing the dataset at `path` (`/navigation_map/trial_7/x_cm`
/// is described by `navigation_map/trial_K/x_cm`).
pub fn dataset_doc(path: &str) -> Option<&'static DatasetDoc> {
    let key: Vec<&str> = path
        .trim_matches('/')
        .split('/')
        .map(|part| match part.strip_prefix(map::TRIAL_PREFIX) {
            Some(k) if !k.is_empty() && k.bytes().all(|b| b.is_ascii_digit()) => "trial_K",
            _ => part,
        })
        .collect();
    let key = key.join("/");
    DATASETS.iter().find(|d| d.path == key)
}

/// [`DATASETS`] as the Markdown table of the docs (`spikenav layout` prints it).
pub fn layout_table() -> String {
    let mut s = String::from("| dataset | axes | units | written | description |\n|---|---|---|---|---|\n");
    for d in DATASETS {
        s.push_str(&format!(
            "| `/{}` | {} | {} | {} | {} |\n",
            d.path,
            d.dimensions.join(" × "),
            d.units,
            d.when,
            d.description.replace('|', "\\|")
        ));
    }
    s
}
