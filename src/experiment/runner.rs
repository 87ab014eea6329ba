//! Running (a shard of) a plan: the output folder, resume, the rayon pool and the progress bar.
//!
//! Output folder `DIR`:
//! - `DIR/experiment.toml`: the resolved experiment (models embedded), written once, atomically;
//!   every later command on `DIR` (another shard, `--resume`, `merge`) must plan the same
//!   experiment, or it stops instead of mixing results;
//! - `DIR/runs/<model>_p<point>_s<replicate>.h5`: one run file per run, written as `*.h5.tmp`
//!   and renamed when complete ([`RunFile`]): a file with the final name is always a finished
//!   run, whenever the process was killed. A left-over `*.h5.tmp` is removed and created anew
//!   by the writer that holds the run's lock when the run is redone ([`crate::record::lock`]);
//! - `DIR/summary.h5`: written only by a command that covers the whole plan, and by `merge`.
//!
//! Without `--resume` a non-empty `DIR` is an error, except for shards (SLURM array tasks
//! share `DIR`): a shard may start in a folder holding the same experiment as long as none
//! of its own runs is there yet. With `--resume`, a run whose final file exists and reads back
//! with the planned model, seed, run index and trial count is skipped; every other run of the
//! slice is (re)done.
//!
//! Two commands into one folder: a command that covers the whole plan (`experiment` without
//! `--shard`, `merge`) holds an exclusive lock on `DIR/.spikenav.lock`; a shard holds it shared
//! and, exclusively, `DIR/.spikenav.shard-I-of-N.lock`. A second command that would collide
//! (the same sweep started twice, `--resume` while it runs, the same shard twice, `merge` while
//! a shard runs) refuses at once with a message; distinct shards of one array run side by side.
//! Shards of *different* layouts (`--shard 0/2` beside `--shard 0/4`) would share run files, so
//! a shard also holds `DIR/.spikenav.layout-N.lock` shared and checks, after taking it, that no
//! other layout's lock is held: the second layout refuses at once (if two start at the same
//! instant both may refuse; neither writes). The locks are `flock`s, released by the kernel
//! when a process ends however it ends, so a killed sweep leaves no stale lock. Each run file
//! also has its own writer lock ([`crate::record::lock`]), so no two processes ever write one.

use super::config::Experiment;
use super::plan::{Plan, PlannedRun, Shard, RUNS_DIR};
use crate::record::RunFile;
use crate::simulation::{build_agent, run_agent};
use crate::task::{run_trials_until, Control, TrialSummary};
use crate::task::{Agent, MemoryRecorder, Recorder};
use anyhow::{anyhow, bail, Context, Result};
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Instant;

/// File name of the stored resolved experiment inside `DIR`.
pub const EXPERIMENT_FILE: &str = "experiment.toml";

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

/// The experiment stored in `DIR`, if any.
pub fn stored_experiment(dir: &Path) -> Result<Option<Experiment>> {
    let path = dir.join(EXPERIMENT_FILE);
    if !path.exists() {
        return Ok(None);
    }
    let text = crate::config::read_input(&path).map_err(|e| anyhow!("reading {e}"))?;
    Ok(Some(Experiment::from_resolved_str(&text).map_err(|e| e.in_file(&path))?))
}

/// Prefix of the lock files in `DIR` (see the module docs); they do not count as contents.
pub const LOCK_PREFIX: &str = ".spikenav.";

fn is_non_empty_dir(dir: &Path) -> Result<bool> {
    if !dir.exists() {
        return Ok(false);
    }
    for entry in std::fs::read_dir(dir).with_context(|| format!("reading {}", dir.display()))? {
        let name = entry?.file_name();
        let name = name.to_string_lossy();
        if !(name.starts_with(LOCK_PREFIX) && name.ends_with(".lock")) {
            return Ok(true);
        }
    }
    Ok(false)
}

/// The locks a command holds on its output folder while it works in it (module docs).
#[derive(Debug)]
pub struct DirLock {
    _files: Vec<std::fs::File>,
}

impl DirLock {
    /// Lock `dir` (created if missing) for a command on `shard`: exclusive for the whole plan,
    /// shared plus the shard's own exclusive lock for a shard. Never waits: an error naming the
    /// folder when another command holds it.
    pub fn acquire(dir: &Path, shard: Shard) -> Result<Self> {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        let open = |name: &str| {
            let path = dir.join(name);
            std::fs::OpenOptions::new()
                .create(true)
                .truncate(false)
                .write(true)
                .open(&path)
                .with_context(|| format!("creating the lock file {}", path.display()))
        };
        let busy = |what: &str| {
            anyhow!(
                "{} is in use: {what} is running into it (lock {}). Two sweeps into one folder would write \
                 the same run files; wait for it to finish (then --resume), or use another --out",
                dir.display(),
                dir.join(format!("{LOCK_PREFIX}lock")).display()
            )
        };
        let folder = open(&format!("{LOCK_PREFIX}lock"))?;
        if shard.is_whole_plan() {
            folder.try_lock().map_err(|_| busy("another spikenav command (an experiment, a shard or a merge)"))?;
            return Ok(Self { _files: vec![folder] });
        }
        folder
            .try_lock_shared()
            .map_err(|_| busy("a spikenav command on the whole plan (an experiment or a merge)"))?;
        let own = open(&format!("{LOCK_PREFIX}shard-{}-of-{}.lock", shard.index, shard.count))?;
        own.try_lock().map_err(|_| busy(&format!("shard {}/{} (started twice?)", shard.index, shard.count)))?;
        let layout = open(&layout_lock_name(shard.count))?;
        layout.try_lock_shared().map_err(|_| busy("a layout check of another shard"))?;
        if let Some(other) = other_layout_running(dir, shard.count)? {
            bail!(
                "{} is in use by shards of another layout (--shard I/{other}); this is --shard {}/{}: shards of \
                 two layouts would write the same run files. Use the same N for every shard of a folder, or \
                 another --out",
                dir.display(),
                shard.index,
                shard.count
            );
        }
        Ok(Self { _files: vec![folder, own, layout] })
    }
}

/// Threads of a pool for `runs` runs when `requested` were asked for (`--jobs`,
/// `$SLURM_CPUS_PER_TASK`): never more than the runs there are, nor more than the CPUs this
/// process may use (`available_parallelism`, which honours affinity masks and cgroup quotas),
/// so `--jobs 10000` starts as fast as `--jobs 2`. More threads than CPUs would only queue.
pub fn pool_size(requested: usize, runs: usize) -> usize {
    let cpus = std::thread::available_parallelism().map_or(1, |n| n.get());
    requested.clamp(1, runs.max(1)).min(cpus)
}

/// The layout lock of shards `I/count` (module docs).
fn layout_lock_name(count: usize) -> String {
    format!("{LOCK_PREFIX}layout-{count}.lock")
}

/// A layout other than `count` whose shards are running in `dir` (its layout lock is held):
/// probed by taking that lock exclusively for an instant.
fn other_layout_running(dir: &Path, count: usize) -> Result<Option<usize>> {
    for entry in std::fs::read_dir(dir).with_context(|| format!("reading {}", dir.display()))? {
        let name = entry?.file_name();
        let Some(n) = name.to_str().and_then(|n| n.strip_prefix(&format!("{LOCK_PREFIX}layout-"))) else {
            continue;
        };
        let Some(other) = n.strip_suffix(".lock").and_then(|n| n.parse::<usize>().ok()) else { continue };
        if other == count {
            continue;
        }
        let f =
            std::fs::File::open(dir.join(&name)).with_context(|| format!("opening {}", dir.join(&name).display()))?;
        match f.try_lock() {
            Ok(()) => f.unlock()?,
            Err(_) => return Ok(Some(other)),
        }
    }
    Ok(None)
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

/// Check `DIR` against the plan (see the module docs) and store the experiment in it.
pub fn prepare_dir(plan: &Plan, opts: &RunOptions) -> Result<()> {
    let dir = &opts.dir;
    if is_non_empty_dir(dir)? {
        match stored_experiment(dir)? {
            Some(stored) if stored == plan.experiment => {}
            // More seeds for a sweep in DIR (super::grow): its experiment.toml is replaced by
            // the larger plan's; the runs already there are kept.
            Some(stored)
                if opts.resume && opts.shard.is_whole_plan() && super::grow::adds_seeds(&stored, &plan.experiment) =>
            {
                let tmp = sibling_temp(&std::fs::canonicalize(dir)?);
                std::fs::write(&tmp, plan.experiment.to_toml_string())
                    .with_context(|| format!("writing {}", tmp.display()))?;
                std::fs::rename(&tmp, dir.join(EXPERIMENT_FILE))
                    .with_context(|| format!("renaming {}", tmp.display()))?;
            }
            Some(_) => bail!(
                "{} holds a different experiment (its {EXPERIMENT_FILE} differs from this one, e.g. other seeds, \
                 trials, axes or model files): use another --out (more seeds alone: --resume --seeds N)",
                dir.display()
            ),
            None => bail!("{} is not empty and holds no {EXPERIMENT_FILE}: use another --out", dir.display()),
        }
        if !opts.resume {
            if opts.shard.is_whole_plan() {
                bail!("{} exists and is not empty: use --resume to continue the experiment in it", dir.display());
            }
            if let Some(r) = plan.shard(opts.shard).find(|r| r.path(dir).exists()) {
                bail!("{} already has run {} of this shard: use --resume to continue", dir.display(), r.name);
            }
        }
    }
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let path = dir.join(EXPERIMENT_FILE);
    if !path.exists() {
        // Written next to DIR under a per-process name, then renamed into it: shards starting
        // together may race here, and DIR must never hold anything but a complete
        // experiment.toml before its runs/ folder exists.
        let tmp = sibling_temp(&std::fs::canonicalize(dir)?);
        std::fs::write(&tmp, plan.experiment.to_toml_string()).with_context(|| format!("writing {}", tmp.display()))?;
        std::fs::rename(&tmp, &path).with_context(|| format!("renaming {}", tmp.display()))?;
    }
    if stored_experiment(dir)?.as_ref() != Some(&plan.experiment) {
        bail!("{} holds a different experiment (written concurrently?): use another --out", dir.display());
    }
    std::fs::create_dir_all(dir.join(RUNS_DIR)).with_context(|| format!("creating {}", dir.display()))?;
    Ok(())
}

/// `<DIR>.experiment.<pid>.tmp`, beside DIR (same file system, so the rename is atomic).
fn sibling_temp(dir: &Path) -> PathBuf {
    let mut name = dir.file_name().map(|n| n.to_os_string()).unwrap_or_else(|| "experiment".into());
    name.push(format!(".{EXPERIMENT_FILE}.{}.tmp", std::process::id()));
    dir.with_file_name(name)
}

/// Whether `run` has a finished, matching run file in `dir`
/// (or, in a tuned stage, a matching divergence marker: [`super::diverged`]).
pub fn is_finished(plan: &Plan, run: &PlannedRun, dir: &Path) -> bool {
    super::merge::read_result(plan, run, dir).is_ok()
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
    let path = run.path(dir);
    // In a tuned stage a divergence is a result ([`super::diverged`]); a marker left from an
    // earlier, different attempt must not outlive this one.
    let tuned = plan.experiment.file.tune.is_some();
    let marker = super::diverged::marker_path(run, dir);
    if tuned && marker.exists() {
        std::fs::remove_file(&marker).with_context(|| format!("removing {}", marker.display()))?;
    }
    let mut file = RunFile::create(&path, &cfg, run.run_id.seed, run.run_id.run_index)?;
    let trials = plan.experiment.file.trials;
    let simulated = build_agent(&cfg, run.run_id, plan.shadow(run))
        .map(|mut agent| run_trials_until(&cfg, run.run_id, trials, agent.as_mut(), &mut file, trial_done, stop));
    let summary = match simulated {
        Ok(summary) if tuned && summary.stopped_in_trial.is_none() && summary.diverged.is_some() => {
            let d = summary.diverged.as_ref().expect("diverged");
            super::diverged::write(run, dir, &cfg, &summary, d)?;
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

/// Run the slice `opts.shard` of the plan into `opts.dir` (after [`prepare_dir`]), holding the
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
    prepare_dir(plan, opts)?;
    let t0 = Instant::now();
    let todo: Vec<&PlannedRun> =
        slice.iter().copied().filter(|r| !(opts.resume && is_finished(plan, r, &opts.dir))).collect();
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
