//! The run file's layout (docs/model.md §6): every group, dataset and attribute name of a run file,
//! and which field of which typed record ([`crate::task::record`]) each one holds. Models
//! report records and never name a dataset; the writer ([`super::RunFile`]) and the reader
//! ([`super::RunFileReader`]) both take the names from here, so a name has one home and a
//! typo is a compile error. These names are a contract that `analysis/`, experiment summaries
//! and users' own scripts rely on:
//!
//! - root attributes `spikenav_version`, `model` (resolved TOML), `seed`, `run_index`, the
//!   SONATA `magic` / `version`, and for the spiking model [`SPIKING_RUN`];
//! - `/task` attributes ([`task_attributes`]);
//! - `/trials/{trial, latency, censored, start_cm (n×2), optimal_latency, wall_hits}`;
//! - `/steps/{trial, position_cm (n×2), action_rad, greedy_rad, epsilon, reward, delta}`, and
//!   the columns of [`SPIKING_STEP`] (spiking model) and [`SHADOW_STEP`] (`--shadow`);
//! - `/weights/final` (N_AC × N_PC), `/shadow/rate/weights_final`;
//! - `/navigation_map/{x_cm, y_cm, angle_rad}`, `/navigation_map/trial_K/...`,
//!   `/shadow/rate/navigation_map/...`;
//! - `/spikes/{place_cells, action_cells}` in the SONATA layout ([`super::sonata`]);
//! - `/synapses/*` when the run has synapse monitors ([`super::synapses`]).

use crate::config::TaskConfig;
use crate::task::record::{Population, ShadowStepRecord, SpikingRunRecord, SpikingStepRecord};

/// Root attributes.
pub mod root {
    pub const SPIKENAV_VERSION: &str = "spikenav_version";
    /// The resolved model TOML.
    pub const MODEL: &str = "model";
    pub const SEED: &str = "seed";
    pub const RUN_INDEX: &str = "run_index";
    /// SONATA's `magic` and `version`.
    pub const MAGIC: &str = "magic";
    pub const SONATA_VERSION: &str = "version";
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

/// Root attributes of the spiking model's derived constants.
pub const SPIKING_RUN: [Column<SpikingRunRecord>; 6] = [
    ("baseline_drive_mv", |r| &mut r.baseline_drive_mv),
    ("eta_s", |r| &mut r.eta_s),
    ("kappa", |r| &mut r.kappa),
    ("psp_mv_per_weight", |r| &mut r.psp_mv_per_weight),
    ("readout_gain_hz_per_q", |r| &mut r.readout_gain_hz_per_q),
    ("readout_mv_per_q", |r| &mut r.readout_mv_per_q),
];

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

/// The group of the SONATA spike reports.
pub const SPIKES: &str = "spikes";

/// The SONATA population name of `p` (`/spikes/<name>`).
pub fn population(p: Population) -> &'static str {
    match p {
        Population::PlaceCells => "place_cells",
        Population::ActionCells => "action_cells",
    }
}
