//! `spikenav experiment EXP.toml --out DIR`: run (a shard of) an experiment, then, when the
//! whole plan was covered, write `DIR/summary.h5` and print the table.

use crate::experiment::config::CliOverrides;
use crate::experiment::merge::{collect, merge, selection_table};
use crate::experiment::runner::{check_budget, pool_size};
use crate::experiment::tune::{Stage, REPORT_DIR, SELECTION_DIR};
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
    // The pool asked for; each stage caps it at its slice and the CPUs (`pool_size`).
    let requested = match a.jobs {
        Some(j) => j,
        None => default_jobs()?,
    };
    let opts = RunOptions { dir: a.out.clone(), jobs: requested, shard, resume: a.resume, progress: true };
    if exp.file.tune.as_ref().is_some_and(|t| t.stage.is_none()) {
        return run_tuned(&exp, &opts, &a.experiment);
    }
    let plan = Plan::new(exp)?;
    run_stage(&plan, &opts, &a.experiment)?;
    if shard.is_whole_plan() {
        let summary = merge(&plan, &a.out)?;
        print!("{}", summary.table());
        println!("wrote {}", a.out.join(crate::experiment::summary::SUMMARY_FILE).display());
    } else {
        println!("when every shard is done: spikenav merge {}", a.out.display());
    }
    Ok(())
}

/// Run the slice of one plan into `opts.dir` and say what was done.
fn run_stage(plan: &Plan, opts: &RunOptions, file: &std::path::Path) -> Result<()> {
    // Refuse an over-large run before the output folder is created; then lock the folder for
    // the runs and the summary.
    let slice: Vec<_> = plan.shard(opts.shard).collect();
    let opts = &RunOptions { jobs: pool_size(opts.jobs, slice.len()), ..opts.clone() };
    check_budget(plan, &slice, opts.jobs).map_err(|e| e.context(format!("experiment {}", file.display())))?;
    let lock = DirLock::acquire(&opts.dir, opts.shard)?;
    let report = run_plan_locked(plan, opts, &lock)?;
    println!(
        "{} ({}): shard {}/{}: {} runs in the slice, {} already finished, {} run in {:.1} s with {} jobs",
        plan.experiment.file.name,
        opts.dir.display(),
        opts.shard.index,
        opts.shard.count,
        report.slice,
        report.skipped,
        report.ran,
        report.wall_s,
        opts.jobs
    );
    Ok(())
}

/// A tuned experiment ([`crate::experiment::tune`]): the selection stage into DIR/selection,
/// then, once every selection run is there, the report stage with the chosen factors into
/// DIR/report. A shard runs its slice of the selection; run the same shard command again
/// (with --resume) after every shard's selection is done, and it runs its slice of the report.
fn run_tuned(exp: &Experiment, opts: &RunOptions, file: &std::path::Path) -> Result<()> {
    let sel_opts = RunOptions { dir: opts.dir.join(SELECTION_DIR), ..opts.clone() };
    let sel_plan = Plan::new(exp.stage(Stage::Selection, vec![]))?;
    run_stage(&sel_plan, &sel_opts, file)?;
    let (_, missing) = collect(&sel_plan, &sel_opts.dir);
    if !missing.is_empty() {
        println!(
            "selection stage: {} of {} runs still missing; when every shard is done, run the same shard \
             commands again with --resume for the report stage",
            missing.len(),
            sel_plan.runs.len()
        );
        return Ok(());
    }
    let table = selection_table(&sel_opts.dir)?;
    let rep_plan = Plan::new(exp.stage(Stage::Report, table.chosen_factors()))?;
    let labels: Vec<String> = (0..exp.models.len())
        .flat_map(|m| (0..rep_plan.points.len()).map(move |p| (m, p)))
        .map(|(m, p)| format!("{} {}", exp.models[m].name, rep_plan.point_label(p)))
        .collect();
    print!("{}", table.text(&labels));
    let rep_opts = RunOptions { dir: opts.dir.join(REPORT_DIR), resume: opts.resume, ..opts.clone() };
    run_stage(&rep_plan, &rep_opts, file)?;
    if opts.shard.is_whole_plan() {
        let summary = merge(&rep_plan, &rep_opts.dir)?;
        print!("{}", summary.table());
        println!("wrote {}", rep_opts.dir.join(crate::experiment::summary::SUMMARY_FILE).display());
    } else {
        println!("when every shard is done: spikenav merge {}", rep_opts.dir.display());
    }
    Ok(())
}
