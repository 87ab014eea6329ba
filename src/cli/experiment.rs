//! `spikenav experiment EXP.toml --out DIR`: run (a shard of) an experiment, then, when the
//! whole plan was covered, write `DIR/summary.h5` and print the table.

use crate::api::{self, Control, ExperimentOptions, ExperimentOutcome, ExperimentProgress};
use crate::experiment::runner::RunReport;
use crate::experiment::Shard;
use anyhow::Result;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::path::PathBuf;

/// SLURM's CPUs per task, the default pool size inside a job.
const SLURM_CPUS_PER_TASK: &str = "SLURM_CPUS_PER_TASK";

#[derive(Args, Debug)]
pub struct ExperimentArgs {
    /// Experiment file (experiments/*.toml), or a model file (models/*.toml) for a one-model
    /// sweep over `--axis` (5 seeds × 50 trials unless --seeds / --trials).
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
    /// Add an axis to the sweep, e.g. `--axis learning.tau_c_ms=100,448,949` (repeatable; the
    /// points are the product of all axes).
    #[arg(long = "axis", value_name = "KEY=V1,V2,…")]
    pub axes: Vec<String>,
    /// Ignore the experiment's `[tune]` section: the model's learning rate in every cell, one
    /// stage into DIR (the comparison at a fixed η).
    #[arg(long)]
    pub fixed_eta: bool,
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
    let shard = match &a.shard {
        Some(s) => Shard::parse(s)?,
        None => Shard::from_env(|k| std::env::var(k).ok())?.unwrap_or(Shard::ALL),
    };
    let jobs = match a.jobs {
        Some(j) => j,
        None => default_jobs()?,
    };
    let opts = ExperimentOptions {
        out: a.out.clone(),
        jobs,
        shard,
        resume: a.resume,
        seeds: a.seeds,
        trials: a.trials,
        models: a.models.clone(),
        axes: a.axes.iter().map(|s| crate::experiment::inline::parse_axis(s)).collect::<Result<_, _>>()?,
        fixed_eta: a.fixed_eta,
    };
    let bar = progress_bar();
    let progress = |p: ExperimentProgress| {
        bar.set_length(p.trials as u64);
        bar.set_position(p.trials_done as u64);
        bar.set_message(format!("{}/{} runs", p.runs_done, p.runs));
        Control::Continue
    };
    let outcome = api::experiment(&a.experiment, &opts, progress);
    bar.finish_and_clear();
    let ExperimentOutcome { plan, report, summary, tuning } = outcome?;
    let name = &plan.experiment.file.name;
    if let Some(t) = &tuning {
        print_stage(name, &t.dir, shard, &t.report);
        if t.missing > 0 {
            println!(
                "selection stage: {} of {} runs still missing; when every shard is done, run the same shard \
                 commands again with --resume for the report stage",
                t.missing,
                plan.runs.len()
            );
            return Ok(());
        }
        if let Some(table) = &t.table {
            print!("{table}");
        }
    }
    let dir = if tuning.is_some() { a.out.join(crate::experiment::tune::REPORT_DIR) } else { a.out.clone() };
    print_stage(name, &dir, shard, &report);
    match summary {
        Some(s) => {
            print!("{}", s.table);
            println!("wrote {}", s.path.display());
        }
        None => println!("when every shard is done: spikenav merge {}", dir.display()),
    }
    if let Some(h) = tuning.as_ref().and_then(|t| t.held_back.as_ref()) {
        print_stage(name, &h.dir, shard, &h.report);
        match &h.table {
            Some(table) => {
                print!("{table}");
                println!("wrote {}", h.dir.join(crate::experiment::summary::SUMMARY_FILE).display());
            }
            None => println!("when every shard is done: the same commands again with --resume for the check"),
        }
    }
    Ok(())
}

/// What one stage did, in one line.
fn print_stage(name: &str, dir: &std::path::Path, shard: Shard, r: &RunReport) {
    println!(
        "{name} ({}): shard {}/{}: {} in the slice, {} already finished, {} run in {:.1} s with {}",
        dir.display(),
        shard.index,
        shard.count,
        super::table::plural(r.slice, "run"),
        r.skipped,
        r.ran,
        r.wall_s,
        super::table::plural(r.jobs, "job")
    );
}

/// The experiment's progress bar (hidden when stderr is not a terminal).
fn progress_bar() -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(0);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} trials, {msg} [{elapsed} < {eta}]").expect("valid template"),
    );
    bar
}
