//! Running an experiment plan (`experiments/*.toml`: models × parameter axes × replicates) into
//! an output folder, and its summary.

use super::Control;
use crate::experiment::config::CliOverrides;
use crate::experiment::merge::{collect, merge, selection_table};
use crate::experiment::runner::{check_budget, check_disk, pool_size};
use crate::experiment::summary::{GroupStats, HeldBack, RunResult as SummaryRun, SUMMARY_FILE};
use crate::experiment::tune::{Stage, HOLDOUT_DIR, REPORT_DIR, SELECTION_DIR};
use crate::experiment::{run_plan_locked, DirLock, Experiment, Plan, RunOptions, RunReport, Shard};
use anyhow::{ensure, Context, Result};
use std::path::{Path, PathBuf};

pub use crate::experiment::config::Axis;
pub use crate::experiment::PlanProgress as ExperimentProgress;

/// How to run an experiment (the command line's `spikenav experiment` options).
#[derive(Debug, Clone, PartialEq)]
pub struct ExperimentOptions {
    /// Output folder: run files in `out/runs`, `out/experiment.toml`, `out/summary.h5`.
    pub out: PathBuf,
    /// Runs in parallel. The results do not depend on it.
    pub jobs: usize,
    /// The slice of the plan to run (round robin); [`Shard::ALL`] for the whole plan.
    pub shard: Shard,
    /// Continue in an existing folder: skip runs whose finished file matches.
    pub resume: bool,
    /// Override the experiment's number of seeds (replicates) and trials per run.
    pub seeds: Option<usize>,
    pub trials: Option<usize>,
    /// Run only these models of the experiment (by name); empty = all.
    pub models: Vec<String>,
    /// Axes added to the experiment's (`--axis KEY=V1,V2,…`, [`axis`]).
    pub axes: Vec<Axis>,
    /// Ignore the experiment's `[tune]`: the model's η in every cell, one stage into `out`.
    pub fixed_eta: bool,
}

impl ExperimentOptions {
    /// The whole plan into `out` with `jobs` runs in parallel.
    pub fn new(out: impl Into<PathBuf>, jobs: usize) -> Self {
        Self {
            out: out.into(),
            jobs,
            shard: Shard::ALL,
            resume: false,
            seeds: None,
            trials: None,
            models: Vec::new(),
            axes: Vec::new(),
            fixed_eta: false,
        }
    }
}

/// The axis `key` over `values`, each a TOML literal (`100`, `true`, `"silent"`), as
/// `--axis KEY=V1,V2,…` gives it ([`crate::experiment::inline::axis_of_literals`]); add it to
/// [`ExperimentOptions::axes`]. The key and values are checked against every model when the
/// experiment is loaded, as an axis of the file is.
pub fn axis(key: &str, values: &[&str]) -> Result<Axis, super::ModelError> {
    crate::experiment::inline::axis_of_literals(key, values)
}

/// What an experiment call did and, when it covered the whole plan, its summary. For a tuned
/// experiment (`[tune]`) `plan`, `report` and `summary` are those of the report stage
/// (`out/report`), or of the selection stage while that is incomplete (a shard), and `tuning`
/// says how the selection went.
#[derive(Debug, Clone)]
pub struct ExperimentOutcome {
    pub plan: Plan,
    pub report: RunReport,
    /// The summary, when the call covered the whole plan (a shard gets `None`; `merge` later).
    pub summary: Option<ExperimentSummary>,
    /// The selection stage of a tuned experiment; `None` without `[tune]`.
    pub tuning: Option<Tuning>,
}

/// The selection stage of a tuned experiment (`out/selection`).
#[derive(Debug, Clone)]
pub struct Tuning {
    /// Its folder, and what this call ran of it.
    pub dir: PathBuf,
    pub report: RunReport,
    /// Selection runs still missing (other shards); the report stage waits for them.
    pub missing: usize,
    /// The selection table as printed (candidate per cell, the chosen one marked), once the
    /// selection is complete.
    pub table: Option<String>,
    /// The held-back check (`out/holdout`), with `[tune] holdout_seeds`.
    pub held_back: Option<HeldBackStage>,
}

/// The held-back check of a tuned experiment (`out/holdout`): every candidate on seeds that
/// neither chose nor reported ([`crate::experiment::tune`]).
#[derive(Debug, Clone)]
pub struct HeldBackStage {
    /// Its folder, and what this call ran of it.
    pub dir: PathBuf,
    pub report: RunReport,
    /// The check per cell, once the stage is complete (its summary is `out/holdout/summary.h5`).
    pub check: Option<HeldBack>,
    /// The check as printed.
    pub table: Option<String>,
}

/// The summary of a whole plan, owned; the same numbers as `out/summary.h5`.
#[derive(Debug, Clone)]
pub struct ExperimentSummary {
    /// `out/summary.h5`.
    pub path: PathBuf,
    /// One per run in plan order (latencies, censoring, map errors).
    pub runs: Vec<SummaryRun>,
    /// Trials to criterion per run (`None`: not reached).
    pub criterion: Vec<Option<usize>>,
    /// One per (model, point): block means with 95 % CIs, criterion, final map error.
    pub groups: Vec<GroupStats>,
    /// The table `spikenav experiment` prints.
    pub table: String,
}

/// Run (the slice `opts.shard` of) the experiment file `path` into `opts.out`, then, when the
/// whole plan was covered, write `out/summary.h5` and return the summary. A tuned experiment
/// runs its selection stage into `out/selection` and, once that is complete, its report stage
/// with the chosen values into `out/report` ([`crate::experiment::tune`]). `progress` is called
/// from the worker threads and may answer [`Control::Stop`].
pub fn experiment(
    path: &Path,
    opts: &ExperimentOptions,
    progress: impl Fn(ExperimentProgress) -> Control + Sync,
) -> Result<ExperimentOutcome> {
    let cli = CliOverrides {
        seeds: opts.seeds,
        trials: opts.trials,
        models: opts.models.clone(),
        axes: opts.axes.clone(),
        fixed_eta: opts.fixed_eta,
    };
    let exp = Experiment::load(path, &cli)?;
    ensure!(opts.jobs >= 1, "--jobs {} is out of range: allowed ≥ 1", opts.jobs);
    let run_opts = RunOptions { dir: opts.out.clone(), jobs: opts.jobs, shard: opts.shard, resume: opts.resume };
    // A `[tune]` section with no stage set is a whole tuned experiment: selection, then report.
    let tuned = exp.file.tune.as_ref().is_some_and(|t| t.stage.is_none());
    if !tuned {
        let plan = Plan::new(exp)?;
        let report = run_stage(&plan, &run_opts, path, &progress)?;
        let summary = summarise(&plan, &run_opts)?;
        return Ok(ExperimentOutcome { plan, report, summary, tuning: None });
    }
    let sel_opts = RunOptions { dir: opts.out.join(SELECTION_DIR), ..run_opts.clone() };
    let sel_plan = Plan::new(exp.stage(Stage::Selection, vec![]))?;
    // Both stages' output against the disk before the selection runs: the report stage has as
    // many runs whichever factors are chosen, so it is sized with the first candidate's.
    let cells = sel_plan.experiment.models.len() * sel_plan.points.len();
    let first = exp.file.tune.as_ref().map_or(1.0, |t| t.factors[0]);
    let probe = Plan::new(exp.stage(Stage::Report, vec![first; cells]))
        .context("sizing the report stage for the disk estimate")?;
    let (sel_slice, rep_slice): (Vec<_>, Vec<_>) =
        (sel_plan.shard(sel_opts.shard).collect(), probe.shard(sel_opts.shard).collect());
    let rep_dir = opts.out.join(REPORT_DIR);
    let held_plan = exp.holdout_stage().map(Plan::new).transpose()?;
    let held_dir = opts.out.join(HOLDOUT_DIR);
    let held_slice: Vec<_> = held_plan.iter().flat_map(|p| p.shard(sel_opts.shard)).collect();
    let mut stages: Vec<(&Plan, &[_], &Path)> =
        vec![(&sel_plan, &sel_slice, &sel_opts.dir), (&probe, &rep_slice, &rep_dir)];
    if let Some(p) = &held_plan {
        stages.push((p, &held_slice, &held_dir));
    }
    check_disk(&stages, &opts.out).map_err(|e| e.context(format!("experiment {}", path.display())))?;
    let sel_report = run_stage(&sel_plan, &sel_opts, path, &progress)?;
    let (_, missing) = collect(&sel_plan, &sel_opts.dir);
    if !missing.is_empty() {
        let tuning =
            Tuning { dir: sel_opts.dir, report: sel_report, missing: missing.len(), table: None, held_back: None };
        return Ok(ExperimentOutcome { plan: sel_plan, report: sel_report, summary: None, tuning: Some(tuning) });
    }
    let table = selection_table(&sel_opts.dir)?;
    let rep_plan = Plan::new(exp.stage(Stage::Report, table.chosen_factors()))?;
    let labels: Vec<String> = (0..exp.models.len())
        .flat_map(|m| (0..rep_plan.points.len()).map(move |p| (m, p)))
        .map(|(m, p)| format!("{} {}", exp.models[m].name, rep_plan.point_label(p)))
        .collect();
    let rep_opts = RunOptions { dir: opts.out.join(REPORT_DIR), ..run_opts.clone() };
    let report = run_stage(&rep_plan, &rep_opts, path, &progress)?;
    let summary = summarise(&rep_plan, &rep_opts)?;
    let held_back = match held_plan {
        Some(plan) => {
            let held_opts = RunOptions { dir: held_dir, ..run_opts };
            Some(held_back_stage(&plan, &held_opts, &table, &labels, path, &progress)?)
        }
        None => None,
    };
    let tuning =
        Tuning { dir: sel_opts.dir, report: sel_report, missing: 0, table: Some(table.text(&labels)), held_back };
    Ok(ExperimentOutcome { plan: rep_plan, report, summary, tuning: Some(tuning) })
}

/// Run (the slice of) the held-back stage and, once it is complete, its check against the
/// selection's choice.
fn held_back_stage(
    plan: &Plan,
    opts: &RunOptions,
    selection: &crate::experiment::summary::TuneTable,
    labels: &[String],
    file: &Path,
    progress: &(dyn Fn(ExperimentProgress) -> Control + Sync),
) -> Result<HeldBackStage> {
    let report = run_stage(plan, opts, file, progress)?;
    let (_, missing) = collect(plan, &opts.dir);
    let mut stage = HeldBackStage { dir: opts.dir.clone(), report, check: None, table: None };
    if missing.is_empty() {
        let s = merge(plan, &opts.dir)?;
        let check = HeldBack::new(selection, &s).context("the held-back stage's cells differ from the selection's")?;
        stage.table = Some(check.text(labels));
        stage.check = Some(check);
    }
    Ok(stage)
}

/// Run the slice of one plan into `opts.dir`: the pool capped at the slice and the CPUs
/// ([`pool_size`]), an over-large run refused before the folder is created (naming the
/// experiment file), the folder locked for the runs.
fn run_stage(
    plan: &Plan,
    opts: &RunOptions,
    file: &Path,
    progress: &(dyn Fn(ExperimentProgress) -> Control + Sync),
) -> Result<RunReport> {
    let slice: Vec<_> = plan.shard(opts.shard).collect();
    let opts = RunOptions { jobs: pool_size(opts.jobs, slice.len()), ..opts.clone() };
    check_budget(plan, &slice, opts.jobs).map_err(|e| e.context(format!("experiment {}", file.display())))?;
    check_disk(&[(plan, &slice, &opts.dir)], &opts.dir)
        .map_err(|e| e.context(format!("experiment {}", file.display())))?;
    let lock = DirLock::acquire(&opts.dir, opts.shard)?;
    run_plan_locked(plan, &opts, &lock, progress)
}

/// The summary of a whole plan (`None` for a shard: `merge` later).
fn summarise(plan: &Plan, opts: &RunOptions) -> Result<Option<ExperimentSummary>> {
    if !opts.shard.is_whole_plan() {
        return Ok(None);
    }
    let s = merge(plan, &opts.dir)?;
    Ok(Some(ExperimentSummary {
        path: opts.dir.join(SUMMARY_FILE),
        table: s.table(),
        runs: s.results,
        criterion: s.criterion,
        groups: s.groups,
    }))
}
