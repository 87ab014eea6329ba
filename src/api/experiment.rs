//! Running an experiment plan (`experiments/*.toml`: models × parameter axes × replicates) into
//! an output folder, and its summary.

use super::Control;
use crate::experiment::config::CliOverrides;
use crate::experiment::merge::merge;
use crate::experiment::runner::check_budget;
use crate::experiment::summary::{GroupStats, RunResult as SummaryRun, SUMMARY_FILE};
use crate::experiment::{run_plan_locked, DirLock, Experiment, Plan, RunOptions, RunReport, Shard};
use anyhow::{ensure, Result};
use std::path::{Path, PathBuf};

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
}

impl ExperimentOptions {
    /// The whole plan into `out` with `jobs` runs in parallel.
    pub fn new(out: impl Into<PathBuf>, jobs: usize) -> Self {
        Self { out: out.into(), jobs, shard: Shard::ALL, resume: false, seeds: None, trials: None, models: Vec::new() }
    }
}

/// What an experiment call did and, when it covered the whole plan, its summary.
#[derive(Debug, Clone)]
pub struct ExperimentOutcome {
    pub plan: Plan,
    pub report: RunReport,
    /// The summary, when the call covered the whole plan (a shard gets `None`; `merge` later).
    pub summary: Option<ExperimentSummary>,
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
/// whole plan was covered, write `out/summary.h5` and return the summary. `progress` is called
/// from the worker threads and may answer [`Control::Stop`].
pub fn experiment(
    path: &Path,
    opts: &ExperimentOptions,
    progress: impl Fn(ExperimentProgress) -> Control + Sync,
) -> Result<ExperimentOutcome> {
    let cli = CliOverrides { seeds: opts.seeds, trials: opts.trials, models: opts.models.clone() };
    let plan = Plan::new(Experiment::load(path, &cli)?)?;
    ensure!(opts.jobs >= 1, "--jobs {} is out of range: allowed ≥ 1", opts.jobs);
    let run_opts = RunOptions { dir: opts.out.clone(), jobs: opts.jobs, shard: opts.shard, resume: opts.resume };
    // Refuse an over-large run before the output folder is created; then lock the folder for
    // the runs and the summary.
    let slice: Vec<_> = plan.shard(opts.shard).collect();
    check_budget(&plan, &slice, opts.jobs.min(slice.len().max(1)))?;
    let lock = DirLock::acquire(&opts.out, opts.shard)?;
    let report = run_plan_locked(&plan, &run_opts, &lock, &progress)?;
    let summary = if opts.shard.is_whole_plan() {
        let s = merge(&plan, &opts.out)?;
        Some(ExperimentSummary {
            path: opts.out.join(SUMMARY_FILE),
            table: s.table(),
            runs: s.results,
            criterion: s.criterion,
            groups: s.groups,
        })
    } else {
        None
    };
    Ok(ExperimentOutcome { plan, report, summary })
}
