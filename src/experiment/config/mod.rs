//! Experiment files (`experiments/*.toml`): which models, which parameter points, how many
//! replicates and trials, what to record and how to report. Parsed with `deny_unknown_fields`
//! and validated with errors that name the field, the value and what is allowed, like model
//! files.
//!
//! Model paths that are not absolute are resolved against the *repository root*, taken to be
//! the parent of the folder that holds the experiment file (`experiments/fig2.toml` →
//! `./`), so experiment files name models as `models/rate.toml` wherever the command is run.
//!
//! ```text
//! name = "tau_sweep"                       # default: the file stem
//! description = "..."
//! models = ["models/rate.toml",            # a path, or a table:
//!           { name = "spiking_100hz", path = "models/spiking.toml",
//!             set = { "spiking.baseline_rate_hz" = 100.0 } },
//!           { name = "shadow", path = "models/spiking.toml", shadow = true }]
//! seed = 2003                              # replicate r runs with RunId(seed, r)
//! seeds = 20                               # replicates per model and point (--seeds)
//! trials = 30                              # trials per run (--trials)
//!
//! [set]                                    # fixed overrides for every model
//! task.max_steps = 2000
//!
//! [recording]                              # map_trials, spike_trials, spike_all_trials
//! map_trials = [10]
//!
//! [[axis]]                                 # one table per axis; points = Cartesian product
//! key = "learning.tau_c_ms"
//! values = [0.0, 448.142, 1949.6]
//! [[axis]]
//! key = "learning.eta"
//! from = 0.01                              # range form: `steps` values, ends included
//! to = 0.1
//! steps = 3
//! scale = "log"                            # or "linear" (default)
//!
//! [report]                                 # defaults shown
//! blocks = [[1, 3], [8, 12], [1, 20], [21, 30]]
//! criterion_window = 5
//! criterion_factor = 2.0
//!
//! [tune]                                   # optional: η chosen per cell (super::tune)
//! key = "learning.eta"
//! factors = [0.25, 0.5, 1.0, 2.0, 4.0]
//! selection_seeds = 6
//! ```
//!
//! [`Experiment::resolve`] reads every model file and embeds its text: the resolved experiment
//! is self-contained. It is stored in the output folder (`experiment.toml`) so that `merge`
//! and `--resume` know the plan without the original files, and so that a changed experiment
//! is detected instead of mixed into old results.
//!
//! This module is the file format (the structs serde reads, the defaults, the parse);
//! `axis.rs` turns an axis into its values, `resolve.rs` embeds the models and validates the
//! whole experiment against them.

mod axis;
mod resolve;

pub use axis::{Axis, Scale, MAX_AXIS_VALUES};
pub use resolve::{tuned_value, Experiment};

use super::tune::TuneOptions;
use crate::config::ConfigError;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Default trial blocks (1-based, inclusive) of the printed table and `/groups/block_*`:
/// the first trials, the paper's "around trial 10", the first 20 and trials 21–30 (docs/model.md §3).
pub const DEFAULT_BLOCKS: [[usize; 2]; 4] = [[1, 3], [8, 12], [1, 20], [21, 30]];
/// Default moving-window length (trials) of the learning criterion.
pub const DEFAULT_CRITERION_WINDOW: usize = 5;
/// Default criterion factor: the windowed mean latency must stay within this multiple of the
/// windowed mean optimal latency.
pub const DEFAULT_CRITERION_FACTOR: f64 = 2.0;

/// Most runs one experiment may plan (models × points × seeds): split a larger sweep into
/// several experiments.
pub const MAX_RUNS: usize = 1_000_000;

/// An experiment file as written by hand.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentFile {
    /// Name shown in tables; defaults to the file stem.
    #[serde(default)]
    pub name: String,
    #[serde(default)]
    pub description: String,
    /// Base experiment seed: replicate r of every model and point uses `RunId::new(seed, r)`.
    pub seed: u64,
    /// Number of replicates (seeds) per model and parameter point.
    pub seeds: usize,
    /// Trials per run.
    pub trials: usize,
    /// Fixed overrides for every model, named as `--set` names them. Dotted keys
    /// (`learning.eta = 0.03`) and quoted keys (`"learning.eta" = 0.03`) both work.
    #[serde(default)]
    pub set: toml::Table,
    #[serde(default)]
    pub recording: RecordingOptions,
    #[serde(default)]
    pub report: ReportOptions,
    /// Parameter axes; the points are their Cartesian product (first axis slowest).
    #[serde(default)]
    pub axis: Vec<Axis>,
    /// A model value chosen per cell on selection seeds ([`super::tune`]); absent: fixed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tune: Option<TuneOptions>,
    /// Models: a path (`"models/rate.toml"`) or a table `{ path, name, set }`; the resolved
    /// form is `{ name, text, set }`.
    pub models: Vec<toml::Value>,
}

/// What every run file records, applied to every model as `recording.*` overrides.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RecordingOptions {
    /// Trials after which the navigation map is stored (and its error summarised).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub map_trials: Option<Vec<usize>>,
    /// Trials whose spikes are recorded (spiking model).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spike_trials: Option<Vec<usize>>,
    /// Record the spikes of every trial (spiking model; large).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spike_all_trials: Option<bool>,
}

/// How the summary reduces the runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReportOptions {
    /// Trial blocks `[first, last]` (1-based, inclusive) of mean latency; blocks beyond the
    /// last trial are clipped to it, blocks starting after it dropped.
    #[serde(default = "default_blocks")]
    pub blocks: Vec<[usize; 2]>,
    /// Trials to criterion: the first trial k such that every window of `criterion_window`
    /// trials starting at k or later has mean latency ≤ `criterion_factor` × its mean optimal
    /// latency.
    #[serde(default = "default_window")]
    pub criterion_window: usize,
    #[serde(default = "default_factor")]
    pub criterion_factor: f64,
}

fn default_blocks() -> Vec<[usize; 2]> {
    DEFAULT_BLOCKS.to_vec()
}
fn default_window() -> usize {
    DEFAULT_CRITERION_WINDOW
}
fn default_factor() -> f64 {
    DEFAULT_CRITERION_FACTOR
}

impl Default for ReportOptions {
    fn default() -> Self {
        Self { blocks: default_blocks(), criterion_window: default_window(), criterion_factor: default_factor() }
    }
}

/// A model of a resolved experiment: its name, its file text and its own fixed overrides.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelEntry {
    /// Unique name within the experiment; used in run file names. Defaults to the file stem.
    #[serde(default)]
    pub name: String,
    /// Path of the model file (hand-written form).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub path: Option<String>,
    /// The model file's text (resolved form).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub text: Option<String>,
    /// Overrides for this model only (after the experiment's `set`).
    #[serde(default)]
    pub set: toml::Table,
    /// Run the rate model alongside (shadow mode, spiking models only; `/shadow/*` in each run
    /// file, as `spikenav run --shadow`). Left out of the resolved text when false.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub shadow: bool,
}

/// Command-line changes to an experiment file: `--seeds`, `--trials`, `--model`.
#[derive(Debug, Clone, Default)]
pub struct CliOverrides {
    pub seeds: Option<usize>,
    pub trials: Option<usize>,
    /// Keep only these models (by name); all when empty.
    pub models: Vec<String>,
    /// Drop the file's `[tune]` section: the model's η in every cell, one stage (`--fixed-eta`,
    /// the comparison at a fixed learning rate).
    pub fixed_eta: bool,
    /// Axes added after the file's (`--axis`, [`crate::experiment::inline`]).
    pub axes: Vec<Axis>,
}

/// The name of a hand-written model entry: its `name`, else its file stem.
pub(super) fn entry_name(v: &toml::Value) -> String {
    let stem = |p: &str| Path::new(p).file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    match v {
        toml::Value::String(p) => stem(p),
        toml::Value::Table(t) => match (t.get("name").and_then(|n| n.as_str()), t.get("path").and_then(|p| p.as_str()))
        {
            (Some(n), _) if !n.is_empty() => n.to_string(),
            (_, Some(p)) => stem(p),
            _ => String::new(),
        },
        _ => String::new(),
    }
}

/// Flatten a (possibly nested) table of overrides into `key.path=value` assignments.
pub fn flatten_overrides(table: &toml::Table) -> Vec<String> {
    fn walk(prefix: &str, t: &toml::Table, out: &mut Vec<String>) {
        for (k, v) in t {
            let key = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
            match v {
                toml::Value::Table(sub) => walk(&key, sub, out),
                other => out.push(format!("{key}={other}")),
            }
        }
    }
    let mut out = Vec::new();
    walk("", table, &mut out);
    out
}

/// Parse experiment text: TOML syntax, then the refusal of NaN/±inf anywhere in it (the same
/// deserialisation-level rule as model files), then the structs.
pub(super) fn parse_experiment(text: &str) -> Result<ExperimentFile, ConfigError> {
    let doc: toml::Table = toml::from_str(text).map_err(|e| ConfigError::Parse(e.to_string()))?;
    let doc = toml::Value::Table(doc);
    crate::config::reject_non_finite(&doc)?;
    // From the document, not the text: serde's errors then end "in `report.blocks`", naming
    // the key (the text parser's errors point at a line and column instead).
    doc.try_into().map_err(|e: toml::de::Error| ConfigError::Parse(e.to_string()))
}

/// The repository root for an experiment file: the parent of the folder that holds it.
pub fn repo_root(experiment_path: &Path) -> PathBuf {
    let dir = experiment_path.parent().unwrap_or(Path::new("."));
    let dir = if dir.as_os_str().is_empty() { Path::new(".") } else { dir };
    dir.join("..")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nested_and_quoted_overrides_flatten_alike() {
        let t: toml::Table = toml::from_str("learning.eta = 0.1\n\"task.max_steps\" = 5").unwrap();
        assert_eq!(flatten_overrides(&t), vec!["learning.eta=0.1".to_string(), "task.max_steps=5".to_string()]);
    }
}
