//! An experiment's output folder `DIR`, below the runner (which runs into it) and the merge
//! (which collects from it): creating and locking it, storing and reading its
//! `experiment.toml`, the names of its run files and markers, and the check that a file under a
//! planned name is the run the plan expects.
//!
//! Layout:
//! - `DIR/experiment.toml`: the resolved experiment (models embedded), written once, atomically;
//!   every later command on `DIR` (another shard, `--resume`, `merge`) must plan the same
//!   experiment, or it stops instead of mixing results (two exceptions with `--resume`: more
//!   seeds for a sweep, `super::grow`; another `[tune] switch_margin_se`, which reads the same
//!   runs by another rule);
//! - `DIR/runs/<model>_p<point>_s<replicate>.h5`: one run file per run, written as `*.h5.tmp`
//!   and renamed when complete ([`crate::record::RunFile`]): a file with the final name is always a finished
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
use super::diverged;
use super::plan::{Plan, PlannedRun, Shard};
use super::summary::{read_run, RunResult};
use anyhow::{anyhow, bail, Context, Result};
use std::path::{Path, PathBuf};

/// File name of the stored resolved experiment inside `DIR`.
pub const EXPERIMENT_FILE: &str = "experiment.toml";

/// Folder of the run files inside an experiment's output folder.
pub const RUNS_DIR: &str = "runs";

/// The run's final file `DIR/runs/<name>.h5`.
pub fn run_path(run: &PlannedRun, dir: &Path) -> PathBuf {
    dir.join(RUNS_DIR).join(format!("{}.h5", run.name))
}

/// `DIR/runs/<name>.diverged.toml` of a planned run ([`super::diverged`]).
pub fn marker_path(run: &PlannedRun, dir: &Path) -> PathBuf {
    run_path(run, dir).with_extension("diverged.toml")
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
        let open = |name: &str| crate::record::lock::open_lock_file(&dir.join(name));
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

/// Check `DIR` against the plan (see the module docs) and store the experiment in it.
pub fn prepare_dir(plan: &Plan, dir: &Path, shard: Shard, resume: bool) -> Result<()> {
    if is_non_empty_dir(dir)? {
        match stored_experiment(dir)? {
            Some(stored) if stored == plan.experiment => {}
            // More seeds for a sweep in DIR (super::grow): its experiment.toml is replaced by
            // the larger plan's; the runs already there are kept.
            Some(stored) if resume && shard.is_whole_plan() && super::grow::adds_seeds(&stored, &plan.experiment) => {
                store_experiment(dir, &plan.experiment)?;
            }
            // Another switch margin for a tuned stage in DIR: the same runs read by another rule
            // (the margin is not in a run's digest, `Experiment::digest`); its experiment.toml is
            // replaced, so the choice made from DIR is the new rule's.
            Some(stored)
                if resume && shard.is_whole_plan() && stored.runs_identity() == plan.experiment.runs_identity() =>
            {
                store_experiment(dir, &plan.experiment)?;
            }
            Some(_) => bail!(
                "{} holds a different experiment (its {EXPERIMENT_FILE} differs from this one, e.g. other seeds, \
                 trials, axes or model files): use another --out (more seeds alone: --resume --seeds N)",
                dir.display()
            ),
            None => bail!("{} is not empty and holds no {EXPERIMENT_FILE}: use another --out", dir.display()),
        }
        if !resume {
            if shard.is_whole_plan() {
                bail!("{} exists and is not empty: use --resume to continue the experiment in it", dir.display());
            }
            if let Some(r) = plan.shard(shard).find(|r| run_path(r, dir).exists()) {
                bail!("{} already has run {} of this shard: use --resume to continue", dir.display(), r.name);
            }
        }
    }
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let path = dir.join(EXPERIMENT_FILE);
    if !path.exists() {
        store_experiment(dir, &plan.experiment)?;
    }
    check_no_unplanned_files(plan, dir)?;
    check_experiment_digests(plan, dir)?;
    if stored_experiment(dir)?.as_ref() != Some(&plan.experiment) {
        bail!("{} holds a different experiment (written concurrently?): use another --out", dir.display());
    }
    std::fs::create_dir_all(dir.join(RUNS_DIR)).with_context(|| format!("creating {}", dir.display()))?;
    Ok(())
}

/// Write `DIR/experiment.toml` atomically: next to DIR under a per-process name, then renamed
/// into it. Shards starting together may race here, and DIR must never hold anything but a
/// complete experiment.toml before its runs/ folder exists.
fn store_experiment(dir: &Path, exp: &Experiment) -> Result<()> {
    let tmp = sibling_temp(&std::fs::canonicalize(dir)?);
    std::fs::write(&tmp, exp.to_toml_string()).with_context(|| format!("writing {}", tmp.display()))?;
    std::fs::rename(&tmp, dir.join(EXPERIMENT_FILE)).with_context(|| format!("renaming {}", tmp.display()))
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
    read_result(plan, run, dir).is_ok()
}

/// The plan of the experiment stored in `dir`.
pub fn load_plan(dir: &Path) -> Result<Plan> {
    let Some(exp) = stored_experiment(dir)? else {
        // A tuned experiment's folder holds one ordinary folder per stage: name them.
        let stages: Vec<String> = [super::tune::SELECTION_DIR, super::tune::REPORT_DIR, super::tune::HOLDOUT_DIR]
            .iter()
            .filter(|s| dir.join(s).join(EXPERIMENT_FILE).is_file())
            .map(|s| dir.join(s).display().to_string())
            .collect();
        if !stages.is_empty() {
            bail!(
                "{} is a tuned experiment's folder, one folder per stage: use {} (the experiment's summary is {})",
                dir.display(),
                stages.join(", "),
                dir.join(super::tune::REPORT_DIR).join(super::summary::SUMMARY_FILE).display()
            );
        }
        bail!("{} has no {EXPERIMENT_FILE}: not an experiment output folder", dir.display());
    };
    Ok(Plan::new(exp)?)
}

/// The summary's row of one planned run: its finished run file or, in a tuned stage, its
/// divergence marker ([`super::diverged`]), each checked to be the run the plan expects (its
/// model, seed, run index and trials); an error naming what is missing or wrong.
pub fn read_result(plan: &Plan, run: &PlannedRun, dir: &Path) -> Result<RunResult> {
    let (path, marker) = (run_path(run, dir), marker_path(run, dir));
    let cfg = plan.config(run)?;
    let trials = plan.experiment.file.trials;
    if path.exists() {
        read_run(&path, &cfg, run, trials, &plan.experiment.digest())
    } else if plan.experiment.file.tune.is_some() && marker.exists() {
        diverged::read(&marker, &cfg, run, trials)
    } else {
        Err(anyhow!("no file {}", path.display()))
    }
}

/// The files of `DIR/runs` that no planned run names (a run file or a divergence marker of a
/// run the plan does not have): a folder whose `experiment.toml` was replaced by a smaller
/// experiment (fewer seeds, fewer points) keeps them. Temporary files and locks are not counted.
pub fn unplanned_files(plan: &Plan, dir: &Path) -> Result<Vec<String>> {
    let runs = dir.join(RUNS_DIR);
    if !runs.exists() {
        return Ok(Vec::new());
    }
    let names: std::collections::BTreeSet<&str> = plan.runs.iter().map(|r| r.name.as_str()).collect();
    let mut out = Vec::new();
    for entry in std::fs::read_dir(&runs).with_context(|| format!("reading {}", runs.display()))? {
        let name = entry?.file_name().to_string_lossy().into_owned();
        let stem = name.strip_suffix(".h5").or_else(|| name.strip_suffix(".diverged.toml"));
        if stem.is_some_and(|s| !names.contains(s)) {
            out.push(name);
        }
    }
    out.sort();
    Ok(out)
}

/// Refuse a folder holding a run file written for another experiment than its
/// `experiment.toml` (`/@experiment_digest`, [`Experiment::digest`]), naming the first: the
/// folder's experiment.toml was replaced or edited after the runs, and `--resume` must neither
/// mix them into the summary nor silently redo them. A file that cannot be opened is damaged,
/// which `--resume` redoes; one without the attribute predates it.
pub fn check_experiment_digests(plan: &Plan, dir: &Path) -> Result<()> {
    let digest = plan.experiment.digest();
    for run in &plan.runs {
        let path = run_path(run, dir);
        if !path.exists() {
            continue;
        }
        let Ok(f) = crate::record::RunFileReader::open_unverified(&path) else { continue };
        if let Ok(Some(d)) = f.experiment_digest() {
            if d != digest {
                bail!(
                    "{}: written for another experiment (its /@experiment_digest {d}; {} gives {digest}): the \
                     folder's {EXPERIMENT_FILE} was replaced or edited after the run; use another --out",
                    path.display(),
                    dir.join(EXPERIMENT_FILE).display()
                );
            }
        }
    }
    Ok(())
}

/// Refuse a folder whose runs are not all of its plan ([`unplanned_files`]), naming them.
pub fn check_no_unplanned_files(plan: &Plan, dir: &Path) -> Result<()> {
    let extra = unplanned_files(plan, dir)?;
    if extra.is_empty() {
        return Ok(());
    }
    /// How many of them the error names.
    const LISTED: usize = 5;
    bail!(
        "{} holds {} run file(s) its {EXPERIMENT_FILE} does not plan ({}{}): the experiment stored there no longer \
         matches its runs (was {EXPERIMENT_FILE} replaced?); no summary written",
        dir.join(RUNS_DIR).display(),
        extra.len(),
        extra.iter().take(LISTED).cloned().collect::<Vec<_>>().join(", "),
        if extra.len() > LISTED { ", …" } else { "" }
    )
}
