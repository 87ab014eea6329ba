//! A run of a tuned experiment ([`super::tune`]) that diverged: a result, not a failure.
//!
//! Tuning tries learning rates up to several times the model's, and the largest can drive the
//! weights to infinity (docs/model.md §4; [`crate::task::trial`] stops the run at the first
//! non-finite value). Outside `[tune]` such a run stops the experiment, as it always has: a
//! model that diverges at its own η is a mistake to fix. In a tuned stage it is a candidate
//! that does not learn, so it must count as "not reached" instead of aborting the cell.
//!
//! The run file stays unfinished (`runs/<name>.h5.tmp`, for inspection) and a marker
//! `runs/<name>.diverged.toml` records the run (model, seed, run index, so `--resume` and
//! `merge` check it like a run file), where it diverged and the trials it completed. In the
//! summary it counts as failing every trial from the one it diverged in on: latency
//! `task.max_steps`, censored, with the optimal latency of that trial's start position (the
//! starts come from their own random stream, so they are known without the agent); it never
//! reaches the criterion and has no map error. `/runs/diverged_in_trial` names such runs.

use super::plan::PlannedRun;
use super::summary::RunResult;
use crate::config::ModelConfig;
use crate::rng::Purpose;
use crate::task::trial::Divergence;
use crate::task::{Arena, TrialSummary};
use anyhow::{ensure, Context, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The marker's contents.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Marker {
    seed: u64,
    run_index: u64,
    /// Trial (1-based) and step where the non-finite value was seen, and which one.
    trial: usize,
    step: usize,
    what: String,
    /// Latency and censoring of the trials completed before it.
    latency: Vec<u32>,
    censored: Vec<bool>,
    /// The resolved model (as in a run file).
    model: String,
}

/// Record that `run` diverged (`summary` is what its trial loop returned, `d` its divergence)
/// in the marker `path` ([`super::folder::marker_path`]): written beside it as `*.tmp`, then
/// renamed, so the marker is always whole.
pub fn write(run: &PlannedRun, path: &Path, cfg: &ModelConfig, summary: &TrialSummary, d: &Divergence) -> Result<()> {
    let done: Vec<_> = summary.trials.iter().filter(|t| (t.trial as usize) < d.trial).collect();
    let m = Marker {
        seed: run.run_id.seed,
        run_index: run.run_id.run_index,
        trial: d.trial,
        step: d.step,
        what: d.what.clone(),
        latency: done.iter().map(|t| t.latency).collect(),
        censored: done.iter().map(|t| t.censored).collect(),
        model: cfg.to_toml_string(),
    };
    let tmp = path.with_extension("toml.tmp");
    std::fs::write(&tmp, toml::to_string(&m)?).with_context(|| format!("writing {}", tmp.display()))?;
    std::fs::rename(&tmp, path).with_context(|| format!("renaming {}", tmp.display()))?;
    Ok(())
}

/// The summary's row of a diverged run from its marker (see the module docs), checked against
/// the plan like a run file: same model, seed, run index, trials within the plan's.
pub fn read(path: &Path, cfg: &ModelConfig, run: &PlannedRun, trials: usize) -> Result<RunResult> {
    let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let m: Marker = toml::from_str(&text).with_context(|| format!("{}: not a divergence marker", path.display()))?;
    ensure!(m.model == cfg.to_toml_string(), "{}: its model differs from the plan's", path.display());
    ensure!(
        m.seed == run.run_id.seed && m.run_index == run.run_id.run_index,
        "{}: seed {} / run index {}, the plan has {} / {}",
        path.display(),
        m.seed,
        m.run_index,
        run.run_id.seed,
        run.run_id.run_index
    );
    ensure!(
        (1..=trials).contains(&m.trial) && m.latency.len() == m.trial - 1 && m.censored.len() == m.trial - 1,
        "{}: diverged in trial {} with {} trials recorded, the plan has {trials} trials: the file is damaged",
        path.display(),
        m.trial,
        m.latency.len()
    );
    let arena = Arena::new(&cfg.task);
    let mut starts = run.run_id.stream(Purpose::Starts);
    let optimal_latency = match cfg.step_task() {
        Some(_) => (0..trials).map(|_| arena.optimal_latency(arena.random_start(&mut starts)) as u32).collect(),
        None => vec![0; trials],
    };
    let failed = trials - m.latency.len();
    let max = cfg.trial_limit_steps() as u32;
    Ok(RunResult {
        latency: m.latency.iter().copied().chain(std::iter::repeat_n(max, failed)).collect(),
        censored: m.censored.iter().copied().chain(std::iter::repeat_n(true, failed)).collect(),
        optimal_latency,
        map_errors_deg: Vec::new(),
        final_map_error_deg: f64::NAN,
        diverged_in_trial: Some(m.trial),
        driven: None,
    })
}
