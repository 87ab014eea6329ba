//! The validation plan (how much work each figure gets) and its stages as experiment plans.

use crate::config::{ModelConfig, ModelKind};
use crate::experiment::config::{ExperimentFile, ModelEntry, RecordingOptions, ReportOptions};
use crate::experiment::{Experiment, Plan};
use anyhow::Result;

/// How much work each figure gets.
#[derive(Debug, Clone)]
pub struct ValidationPlan {
    /// Base seed; replicate r uses the streams of (seed, r).
    pub seed: u64,
    /// V1: shadow runs (seeds × trials).
    pub v1_seeds: u64,
    pub v1_trials: usize,
    /// V2: rate-trained weight matrices frozen into both models, and the trials that train them.
    pub v2_seeds: u64,
    pub v2_training_trials: usize,
    /// V3: generalisation phases sampled at random positions and actions.
    pub v3_samples: usize,
    /// V4/V5: learning runs per model (seeds × trials); maps after `v5_trials`.
    pub v4_seeds: u64,
    pub v4_trials: usize,
    pub v5_trials: [usize; 2],
}

impl ValidationPlan {
    /// Fits in a minute on two cores; part of the test suite.
    pub fn quick() -> Self {
        Self {
            seed: 2003,
            v1_seeds: 6,
            v1_trials: 15,
            v2_seeds: 5,
            v2_training_trials: 30,
            v3_samples: 1000,
            v4_seeds: 20,
            v4_trials: 50,
            v5_trials: [10, 50],
        }
    }

    /// What docs/validation.md cites (the full plan).
    pub fn full() -> Self {
        Self {
            seed: 2003,
            v1_seeds: 50,
            v1_trials: 50,
            v2_seeds: 20,
            v2_training_trials: 30,
            v3_samples: 10000,
            v4_seeds: 400,
            v4_trials: 50,
            v5_trials: [10, 50],
        }
    }
}

/// One validation stage as an experiment plan: `models` (name, model, the kind it is run as,
/// shadow), replicates r = 0..`seeds` with the streams of (`plan.seed`, `first_run_index` + r),
/// `trials` each, `recording` applied as an experiment's `[recording]`.
pub(crate) fn stage_plan(
    plan: &ValidationPlan,
    models: &[(&str, &ModelConfig, ModelKind, bool)],
    (seeds, trials, first_run_index): (u64, usize, u64),
    recording: RecordingOptions,
) -> Result<Plan> {
    let entries = models.iter().map(|&(name, cfg, kind, shadow)| {
        let mut m = cfg.clone();
        m.model.kind = kind;
        let entry = ModelEntry {
            name: name.into(),
            path: None,
            text: Some(m.to_toml_string()),
            set: toml::Table::new(),
            shadow,
        };
        toml::Value::try_from(entry).expect("a model entry serialises")
    });
    let file = ExperimentFile {
        name: "validate".into(),
        description: String::new(),
        seed: plan.seed,
        seeds: seeds as usize,
        trials,
        set: toml::Table::new(),
        recording,
        report: ReportOptions::default(),
        axis: Vec::new(),
        tune: None,
        models: entries.collect(),
    };
    Ok(Plan::new(Experiment::resolve(file, std::path::Path::new("."))?)?.with_first_run_index(first_run_index))
}

/// Runs in parallel on the global pool's threads (as many as `RAYON_NUM_THREADS` or the CPUs).
pub(crate) fn jobs() -> usize {
    rayon::current_num_threads()
}
