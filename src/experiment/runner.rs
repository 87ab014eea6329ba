//! Running (a shard of) a plan into its output folder ([`super::folder`]: layout, locks,
//! resume's check): resume, the rayon pool and the progress callback.

use super::folder::{self, DirLock};
use super::plan::{Plan, PlannedRun, Shard};
use crate::record::RunFile;
use crate::simulation::{build_agent, run_agent};
use crate::task::{run_trials_until, Control, TrialSummary};
use crate::task::{Agent, MemoryRecorder, Recorder};
use anyhow::{anyhow, Context, Result};
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Instant;

/// How to run a plan.
#[derive(Debug, Clone)]
pub struct RunOptions {
    pub dir: PathBuf,
    /// Runs in parallel as asked for; the pool has [`pool_size`] threads.
    pub jobs: usize,
    pub shard: Shard,
    pub resume: bool,
}

/// Where a plan is, for a progress callback (called from the worker threads before every
/// simulated step and after every trial: keep it cheap).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PlanProgress {
    /// Trials simulated so far, over all runs of this call.
    pub trials_done: usize,
    /// Trials this call simulates (runs to do × trials per run).
    pub trials: usize,
    pub runs_done: usize,
    /// Runs this call simulates (the slice less the runs `resume` skips).
    pub runs: usize,
}

/// What a call of [`run_plan`] did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunReport {
    /// Runs of the slice.
    pub slice: usize,
    /// Runs skipped because a matching finished file existed (`--resume`).
    pub skipped: usize,
    /// Runs simulated now.
    pub ran: usize,
    pub wall_s: f64,
    /// Worker threads used ([`pool_size`] of the runs to do).
    pub jobs: usize,
}

/// Threads of a pool for `runs` runs when `requested` were asked for (`--jobs`,
/// `$SLURM_CPUS_PER_TASK`): never more than the runs there are, nor more than the CPUs this
/// process may use (`available_parallelism`, which honours affinity masks and cgroup quotas),
/// so `--jobs 10000` starts as fast as `--jobs 2`. More threads than CPUs would only queue.
pub fn pool_size(requested: usize, runs: usize) -> usize {
    let cpus = std::thread::available_parallelism().map_or(1, |n| n.get());
    requested.clamp(1, runs.max(1)).min(cpus)
}

/// Refuse the slice before anything is written when one of its runs would not fit in memory
/// (`concurrent` runs at once) or would exceed a work ceiling ([`crate::config::budget`]).
pub fn check_budget(plan: &Plan, slice: &[&PlannedRun], concurrent: usize) -> Result<()> {
    let mut seen = Vec::new();
    for r in slice {
        if seen.contains(&(r.model, r.point)) {
            continue;
        }
        seen.push((r.model, r.point));
        let cfg = plan.config(r)?;
        let shadow = plan.shadow(r).is_on();
        crate::config::budget::check(&cfg, plan.experiment.file.trials, shadow, concurrent).map_err(|e| {
            anyhow!("model `{}` at {}: {e}", plan.experiment.models[r.model].name, plan.point_label(r.point))
        })?;
    }
    Ok(())
}

/// The least and the most that the runs of `slice` not yet finished in `dir` will write
/// ([`crate::config::disk`]), with what drives the least: one entry per (model, point).
pub fn disk_estimate(plan: &Plan, slice: &[&PlannedRun], dir: &Path) -> Result<(f64, f64, String)> {
    let mut cells: Vec<((usize, usize), usize)> = Vec::new();
    for r in slice {
        if folder::run_path(r, dir).exists() {
            continue;
        }
        match cells.iter_mut().find(|(c, _)| *c == (r.model, r.point)) {
            Some((_, n)) => *n += 1,
            None => cells.push(((r.model, r.point), 1)),
        }
    }
    let (mut least, mut most, mut drivers) = (0.0, 0.0, Vec::new());
    let runs: usize = cells.iter().map(|(_, n)| n).sum();
    for &((m, p), n) in &cells {
        let r = slice.iter().find(|r| (r.model, r.point) == (m, p)).expect("a run of the cell");
        let cfg = plan.config(r)?;
        let e = crate::config::disk::estimate(&cfg, plan.experiment.file.trials);
        least += n as f64 * e.least();
        most += n as f64 * e.most();
        if drivers.len() < 3 {
            drivers.push(format!(
                "model `{}` at {}: {n} runs (--seeds, [axes], models) of ≥ {} each: {}",
                plan.experiment.models[m].name,
                plan.point_label(p),
                crate::config::disk::bytes(e.least()),
                e.drivers(&cfg)
            ));
        }
    }
    if cells.len() > 3 {
        drivers.push(format!("{} more (model, point) cells", cells.len() - 3));
    }
    Ok((least, most, format!("{runs} runs to write; {}", drivers.join("; "))))
}

/// Refuse the runs of `slices` (each a plan, its slice and the folder it goes to) before
/// anything is written when even their least output exceeds the free space of the filesystem
/// of `out` ([`crate::config::disk`]); warn (stderr) when their worst case might. A tuned
/// experiment passes both its stages, so that it is refused before its selection runs.
pub fn check_disk(slices: &[(&Plan, &[&PlannedRun], &Path)], out: &Path) -> Result<()> {
    let Some(free) = crate::config::disk::free_bytes(out) else { return Ok(()) };
    let (mut least, mut most, mut drivers) = (0.0, 0.0, Vec::new());
    for (plan, slice, dir) in slices {
        let (l, m, d) = disk_estimate(plan, slice, dir)?;
        least += l;
        most += m;
        drivers.push(d);
    }
    crate::config::disk::check_against(least, free, out, "--out", "the experiment", &drivers.join(" | "))?;
    if let Some(w) = crate::config::disk::warning(most, free, out, "the experiment") {
        eprintln!("{w}");
    }
    Ok(())
}

/// Simulate one run of the plan into `rec`: its model at its point, built by
/// [`crate::simulation::build_agent`] (with the shadow if the model entry asks), for the plan's
/// trials. Returns the summary and the agent as the last trial left it; an error if the run
/// diverged.
pub fn simulate(
    plan: &Plan,
    run: &PlannedRun,
    rec: &mut dyn Recorder,
    progress: impl FnMut(usize),
) -> Result<(TrialSummary, Box<dyn Agent>)> {
    let cfg = plan.config(run)?;
    let mut agent = build_agent(&cfg, run.run_id, plan.shadow(run))?;
    let summary = run_agent(agent.as_mut(), &cfg, run.run_id, plan.experiment.file.trials, rec, progress)?;
    Ok((summary, agent))
}

/// One run simulated in memory: what [`run_in_memory`] hands to its reduction.
pub struct MemoryRun {
    pub summary: TrialSummary,
    pub recorder: MemoryRecorder,
    /// The agent after the last trial (for read-outs such as its weights or greedy directions).
    pub agent: Box<dyn Agent>,
}

/// Every run of the plan on a pool of `jobs` threads, each recorded in memory (no files) and
/// reduced by `reduce` on the thread that ran it; the results in plan order. Validation runs
/// its sweeps so.
pub fn run_in_memory<T: Send>(
    plan: &Plan,
    jobs: usize,
    reduce: impl Fn(&PlannedRun, MemoryRun) -> Result<T> + Sync,
) -> Result<Vec<T>> {
    let runs: Vec<&PlannedRun> = plan.runs.iter().collect();
    let jobs = pool_size(jobs, runs.len());
    check_budget(plan, &runs, jobs)?;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(jobs).build()?;
    pool.install(|| {
        runs.par_iter()
            .map(|r| {
                let mut recorder = MemoryRecorder::new();
                let (summary, agent) =
                    simulate(plan, r, &mut recorder, |_| {}).map_err(|e| e.context(format!("run {}", r.name)))?;
                reduce(r, MemoryRun { summary, recorder, agent })
            })
            .collect()
    })
}

/// Simulate one run and write its file (temporary name, renamed when complete); `trial_done`
/// after each trial, `stop` before each step.
fn run_one(
    plan: &Plan,
    run: &PlannedRun,
    dir: &Path,
    trial_done: impl FnMut(usize),
    stop: impl FnMut() -> bool,
) -> Result<()> {
    let cfg = plan.config(run)?;
    let path = folder::run_path(run, dir);
    // In a tuned stage a divergence is a result ([`super::diverged`]); a marker left from an
    // earlier, different attempt must not outlive this one.
    let tuned = plan.experiment.file.tune.is_some();
    let marker = folder::marker_path(run, dir);
    if tuned && marker.exists() {
        std::fs::remove_file(&marker).with_context(|| format!("removing {}", marker.display()))?;
    }
    // The folder is locked and its runs are its own (`--resume` redoes a damaged one).
    let mut file = RunFile::create(&path, &cfg, run.run_id.seed, run.run_id.run_index)?.replacing(true);
    file.set_experiment_digest(&plan.experiment.digest())?;
    let trials = plan.experiment.file.trials;
    let simulated = build_agent(&cfg, run.run_id, plan.shadow(run))
        .map(|mut agent| run_trials_until(&cfg, run.run_id, trials, agent.as_mut(), &mut file, trial_done, stop));
    let summary = match simulated {
        Ok(summary) if tuned && summary.stopped_in_trial.is_none() && summary.diverged.is_some() => {
            let d = summary.diverged.as_ref().expect("diverged");
            super::diverged::write(run, &marker, &cfg, &summary, d)?;
            file.abandon();
            return Ok(());
        }
        Ok(summary) => summary.into_result(),
        Err(e) => Err(e),
    };
    if let Err(e) = summary {
        let tmp = file.abandon();
        return Err(e.context(format!("run {} ({} left unfinished)", run.name, tmp.display())));
    }
    file.finish()?;
    Ok(())
}

/// Run the slice `opts.shard` of the plan into `opts.dir` (after [`folder::prepare_dir`]), holding the
/// folder's locks meanwhile. `progress` may answer [`Control::Stop`]: the runs in flight stop
/// before their next step (their files keep the temporary name) and the call returns
/// [`crate::task::Stopped`].
pub fn run_plan(
    plan: &Plan,
    opts: &RunOptions,
    progress: &(dyn Fn(PlanProgress) -> Control + Sync),
) -> Result<RunReport> {
    let slice: Vec<&PlannedRun> = plan.shard(opts.shard).collect();
    check_budget(plan, &slice, pool_size(opts.jobs, slice.len()))?;
    check_disk(&[(plan, &slice, &opts.dir)], &opts.dir)?;
    let lock = DirLock::acquire(&opts.dir, opts.shard)?;
    run_plan_locked(plan, opts, &lock, progress)
}

/// [`run_plan`] for a caller that already holds the folder's locks (e.g. to merge afterwards
/// without letting another command in between) and has called [`check_budget`].
pub fn run_plan_locked(
    plan: &Plan,
    opts: &RunOptions,
    _lock: &DirLock,
    progress: &(dyn Fn(PlanProgress) -> Control + Sync),
) -> Result<RunReport> {
    let slice: Vec<&PlannedRun> = plan.shard(opts.shard).collect();
    folder::prepare_dir(plan, &opts.dir, opts.shard, opts.resume)?;
    let t0 = Instant::now();
    let todo: Vec<&PlannedRun> =
        slice.iter().copied().filter(|r| !(opts.resume && folder::is_finished(plan, r, &opts.dir))).collect();
    let (trials_done, runs_done, stopped) = (AtomicUsize::new(0), AtomicUsize::new(0), AtomicBool::new(false));
    let now = || PlanProgress {
        trials_done: trials_done.load(Ordering::Relaxed),
        trials: todo.len() * plan.experiment.file.trials,
        runs_done: runs_done.load(Ordering::Relaxed),
        runs: todo.len(),
    };
    let ask = || {
        if !stopped.load(Ordering::Relaxed) && progress(now()).is_stop() {
            stopped.store(true, Ordering::Relaxed);
        }
        stopped.load(Ordering::Relaxed)
    };
    let jobs = pool_size(opts.jobs, todo.len());
    let pool = rayon::ThreadPoolBuilder::new().num_threads(jobs).build()?;
    pool.install(|| {
        todo.par_iter().try_for_each(|r| {
            let trial_done = |_| {
                trials_done.fetch_add(1, Ordering::Relaxed);
                ask();
            };
            run_one(plan, r, &opts.dir, trial_done, ask)?;
            runs_done.fetch_add(1, Ordering::Relaxed);
            ask();
            anyhow::Ok(())
        })
    })?;
    Ok(RunReport {
        slice: slice.len(),
        skipped: slice.len() - todo.len(),
        ran: todo.len(),
        wall_s: t0.elapsed().as_secs_f64(),
        jobs,
    })
}
