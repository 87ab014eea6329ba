//! Validating the spiking model against the rate model (V1–V5, docs/model.md §4): figures with their
//! tolerances.

use crate::config::{ModelConfig, ModelKind};
use crate::rng::RunId;
use crate::simulation::{run_model, Shadow};
use crate::task::NullRecorder;
use crate::validate::mutations::{mutation_table, MutationTable};
use crate::validate::{output, ValidationPlan, ValidationReport, ValidationSeries};
use anyhow::Result;
use std::path::Path;

/// Trials of the pre-flight runs of [`preflight`].
const PREFLIGHT_TRIALS: usize = 5;

/// What a validation gave.
#[derive(Debug, Clone)]
pub struct ValidationOutcome {
    pub model: ModelConfig,
    pub quick: bool,
    /// Every figure with its value and tolerance (`report.table()` prints them).
    pub report: ValidationReport,
    /// The series the figures were computed from.
    pub series: ValidationSeries,
}

impl ValidationOutcome {
    /// Every figure within its tolerance.
    pub fn passed(&self) -> bool {
        self.report.all_pass()
    }

    /// Write the figures and series to the new HDF5 file `out`; an existing `out` is refused
    /// ([`Self::save_to`] with `force` replaces it).
    pub fn save(&self, out: &Path) -> Result<()> {
        self.save_to(out, false)
    }

    /// [`Self::save`] under the output rule ([`crate::api::check_output`]).
    pub fn save_to(&self, out: &Path, force: bool) -> Result<()> {
        crate::record::output::check_output(out, "out", force)?;
        output::write(out, &self.report, &self.series, &self.model, self.quick, force)
    }
}

/// One short run of each model (replicate 0) before the plan: a parameter set that makes the
/// models diverge usually does so within a few trials, and then gets the divergence error
/// (step, trial, the usual parameters) instead of figures computed from stopped runs.
fn preflight(cfg: &ModelConfig, trials: usize) -> Result<()> {
    let mut rate = cfg.clone();
    rate.model.kind = ModelKind::Rate;
    for c in [cfg, &rate] {
        run_model(c, RunId::new(2003, 0), trials, Shadow::Off, &mut NullRecorder, |_| {})?;
    }
    Ok(())
}

/// Validate the spiking model file `path` (with `key=value` overrides): the quick plan (about a
/// minute) or the full one. `stage` is told each stage as it starts; `threads` is the pool
/// size the memory budget is checked for.
pub fn validate(
    path: &Path,
    overrides: &[String],
    quick: bool,
    threads: usize,
    stage: impl FnMut(&str),
) -> Result<ValidationOutcome> {
    validate_seeded(path, overrides, quick, None, threads, stage)
}

/// The plan (quick or full), with its base seed replaced by `seed` when given.
fn plan_for(quick: bool, seed: Option<u64>) -> ValidationPlan {
    let mut plan = if quick { ValidationPlan::quick() } else { ValidationPlan::full() };
    if let Some(s) = seed {
        plan.seed = s;
    }
    plan
}

/// The spiking model of `path`, checked against the budget of `plan` and pre-flown.
fn checked_model(path: &Path, overrides: &[String], plan: &ValidationPlan, threads: usize) -> Result<ModelConfig> {
    let cfg = ModelConfig::load(path, overrides)?;
    anyhow::ensure!(
        cfg.model.kind == ModelKind::Spiking,
        "{}: validate needs a spiking model (model.kind = \"spiking\")",
        path.display()
    );
    let trials = plan.v1_trials.max(plan.v2_training_trials).max(plan.v4_trials);
    crate::config::budget::check(&cfg, trials, true, threads).map_err(|e| e.in_file(path))?;
    preflight(&cfg, trials.min(PREFLIGHT_TRIALS)).map_err(|e| e.context(path.display().to_string()))?;
    Ok(cfg)
}

/// [`validate`] with the plan's base seed `seed` (replicate r uses the streams of (seed, r);
/// `None`: the plan's own, 2003). Other seeds measure the figures' spread over replicates.
pub fn validate_seeded(
    path: &Path,
    overrides: &[String],
    quick: bool,
    seed: Option<u64>,
    threads: usize,
    stage: impl FnMut(&str),
) -> Result<ValidationOutcome> {
    let plan = plan_for(quick, seed);
    let cfg = checked_model(path, overrides, &plan, threads)?;
    let (report, series) = crate::validate::validate(&cfg, &plan, stage)?;
    Ok(ValidationOutcome { model: cfg, quick, report, series })
}

/// The mutation table (`crate::validate::mutations`): the model of `path` and each of the
/// mutations `names` (every one when empty) of its spiking side through the same plan; with
/// `fail_fast` each mutation only up to its first failing stage.
#[allow(clippy::too_many_arguments)]
pub fn validate_mutations(
    path: &Path,
    overrides: &[String],
    quick: bool,
    seed: Option<u64>,
    names: &[String],
    fail_fast: bool,
    threads: usize,
    stage: impl FnMut(&str),
) -> Result<MutationTable> {
    let plan = plan_for(quick, seed);
    let cfg = checked_model(path, overrides, &plan, threads)?;
    mutation_table(&cfg, names, &plan, fail_fast, stage)
}

/// Write a mutation table of the model `path` (with `overrides`) to the HDF5 file `out`
/// (layout: `analysis/VALIDATION_LAYOUT.md`).
/// under the output rule ([`crate::api::check_output`]: an existing `out` only with `force`).
pub fn save_mutations(
    out: &Path,
    table: &MutationTable,
    path: &Path,
    overrides: &[String],
    quick: bool,
    force: bool,
) -> Result<()> {
    crate::record::output::check_output(out, "out", force)?;
    let cfg = ModelConfig::load(path, overrides)?;
    output::write_mutations(out, table, &cfg, quick, force)
}
