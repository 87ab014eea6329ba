//! `spikenav experiment EXP.toml --out DIR`: run (a shard of) an experiment, then, when the
//! whole plan was covered, write `DIR/summary.h5` and print the table.

use crate::experiment::config::CliOverrides;
use crate::experiment::merge::merge;
use crate::experiment::runner::{check_budget, pool_size};
use crate::experiment::{run_plan_locked, DirLock, Experiment, Plan, RunOptions, Shard};
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;

/// SLURM's CPUs per task, the default pool size inside a job.
const SLURM_CPUS_PER_TASK: &str = "SLURM_CPUS_PER_TASK";

#[derive(Args, Debug)]
pub struct ExperimentArgs {
    /// Experiment file (experiments/*.toml).
    pub experiment: PathBuf,
    /// Output folder: run files in DIR/runs, DIR/experiment.toml, DIR/summary.h5.
    #[arg(long)]
    pub out: PathBuf,
    /// Runs in parallel (default: $SLURM_CPUS_PER_TASK, else the number of CPUs); capped at the
    /// runs of the slice and at the CPUs this process may use.
    #[arg(long, allow_negative_numbers = true, value_parser = super::args::count)]
    pub jobs: Option<usize>,
    /// Run only slice I of N (0-based, round robin over the plan). Default: from
    /// SLURM_ARRAY_TASK_ID / SLURM_ARRAY_TASK_COUNT when set (submit with --array=0-(N-1)).
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// Continue in an existing DIR: skip runs whose finished file matches, redo the rest.
    #[arg(long)]
    pub resume: bool,
    /// Override the experiment's number of seeds (replicates).
    #[arg(long, allow_negative_numbers = true, value_parser = super::args::count)]
    pub seeds: Option<usize>,
    /// Override the experiment's number of trials per run.
    #[arg(long, allow_negative_numbers = true, value_parser = super::args::count)]
    pub trials: Option<usize>,
    /// Run only this model of the experiment (by name, e.g. `rate`; repeatable).
    #[arg(long = "model", value_name = "NAME")]
    pub models: Vec<String>,
}

/// `$SLURM_CPUS_PER_TASK` when set (an error naming the variable when it is not a count ≥ 1),
/// else the CPUs.
fn default_jobs() -> Result<usize> {
    match std::env::var(SLURM_CPUS_PER_TASK) {
        Ok(s) => super::args::count(&s).map_err(|e| {
            anyhow::anyhow!("{SLURM_CPUS_PER_TASK}={s} (the default of --jobs): {e}; unset it or pass --jobs N")
        }),
        Err(_) => Ok(std::thread::available_parallelism().map_or(1, |n| n.get())),
    }
}

pub fn run(a: ExperimentArgs) -> Result<()> {
    let cli = CliOverrides { seeds: a.seeds, trials: a.trials, models: a.models.clone() };
    let exp = Experiment::load(&a.experiment, &cli)?;
    let shard = match &a.shard {
        Some(s) => Shard::parse(s)?,
        None => Shard::from_env(|k| std::env::var(k).ok())?.unwrap_or(Shard::ALL),
    };
    let plan = Plan::new(exp)?;
    let slice: Vec<_> = plan.shard(shard).collect();
    let jobs = pool_size(
        match a.jobs {
            Some(j) => j,
            None => default_jobs()?,
        },
        slice.len(),
    );
    let opts = RunOptions { dir: a.out.clone(), jobs, shard, resume: a.resume, progress: true };
    // Refuse an over-large run before the output folder is created; then lock the folder for
    // the runs and the summary.
    check_budget(&plan, &slice, jobs).map_err(|e| e.context(format!("experiment {}", a.experiment.display())))?;
    let lock = DirLock::acquire(&opts.dir, shard)?;
    let report = run_plan_locked(&plan, &opts, &lock)?;
    println!(
        "{}: shard {}/{}: {} runs in the slice, {} already finished, {} run in {:.1} s with {} jobs",
        plan.experiment.file.name,
        shard.index,
        shard.count,
        report.slice,
        report.skipped,
        report.ran,
        report.wall_s,
        opts.jobs
    );
    if shard.is_whole_plan() {
        let summary = merge(&plan, &a.out)?;
        print!("{}", summary.table());
        println!("wrote {}", a.out.join(crate::experiment::summary::SUMMARY_FILE).display());
    } else {
        println!("when every shard is done: spikenav merge {}", a.out.display());
    }
    Ok(())
}
