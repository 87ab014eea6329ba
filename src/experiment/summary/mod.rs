//! The experiment summary (`DIR/summary.h5`) and its printed table, built from the run files
//! in plan order. Because it reads only finished run files and never depends on which thread,
//! shard or session wrote them, or when, `--jobs 1`, `--jobs N`, shards + merge and an
//! interrupted sweep + `--resume` give identical datasets. It holds no wall times.
//!
//! Layout (one row per run in plan order under `/runs`, one per (model, point) under
//! `/groups`):
//! - root attributes `experiment` (resolved TOML), `spikenav_version`, `confidence`,
//!   `criterion_window`, `criterion_factor`;
//! - `/axes/names`; `/runs/{plan_index, model, model_kind, model_index, point_index,
//!   point_label, replicate, seed, run_index, params, latency, censored, optimal_latency,
//!   map_trials, map_error_deg, final_map_error_deg, trials_to_criterion}` — `model_kind` is
//!   "rate" or "spiking"; `params` is runs × axes (when there are axes) and the same values are
//!   under `/runs/param/KEY` (e.g. `/runs/param/learning.tau_c_ms`); latency, censored and
//!   optimal_latency are runs × trials; map_error_deg is runs × map trials; a NaN
//!   trials_to_criterion means not reached;
//! - `/groups/{model, point_index, point_label, n_runs, blocks (b × 2, first/last trial),
//!   mean_latency, ci95_latency, mean_optimal_latency (groups × b), censored_fraction,
//!   criterion_mean, criterion_ci95 (not reached counted as trials + 1), criterion_reached,
//!   final_map_error_mean, final_map_error_ci95}`;
//! - tuned experiments ([`super::tune`]) only: in the selection stage one group per candidate,
//!   `/groups/tune_factor` and `/groups/tuned_value`; in the report stage `/groups/tuned_value`
//!   (the chosen value per cell) and `/tune/{key, factors, selection_seeds,
//!   selection_first_run_index, switch_margin_se, chosen_index, chosen_factor, chosen_value (groups),
//!   selection_value, selection_criterion_mean, selection_criterion_ci95, selection_reached,
//!   selection_diverged (groups × candidates)}`: the whole selection table; in both stages
//!   `/groups/diverged` and `/runs/diverged_in_trial` (0: did not diverge) for the runs that
//!   diverged, which count as not reached ([`super::diverged`]).

use super::config::tuned_value;
use super::plan::{Plan, PlannedRun};
use crate::config::ModelConfig;
use crate::record::RunFileReader;
use crate::stats::{criterion_value, mean_ci, plural, trials_to_criterion, CONFIDENCE};
use crate::task::record::TrialRecord;
use crate::task::Arena;
use anyhow::{ensure, Result};
use std::path::Path;

pub mod driven;
mod held_back;
mod tune_table;
mod write;

use driven::{DrivenGroup, DrivenRun};

pub use held_back::HeldBack;
pub use tune_table::TuneTable;

/// File name of the summary inside an experiment's output folder.
pub const SUMMARY_FILE: &str = "summary.h5";

/// What the summary keeps of one run, read back from its run file.
#[derive(Debug, Clone, PartialEq)]
pub struct RunResult {
    pub latency: Vec<u32>,
    pub censored: Vec<bool>,
    pub optimal_latency: Vec<u32>,
    /// (trial, error in deg) of the maps recorded after trials.
    pub map_errors_deg: Vec<(usize, f64)>,
    pub final_map_error_deg: f64,
    /// Tuned stages only: the trial the run diverged in ([`super::diverged`]); it never reaches
    /// the criterion and has no map error.
    pub diverged_in_trial: Option<usize>,
    /// A model that moves itself (no step task): its goal, time to the goal and old-goal visits
    /// per trial ([`driven`]); `None` for the 2003 model's kinds.
    pub driven: Option<DrivenRun>,
}

/// Read a finished run file and check that it is the run the plan expects: same resolved
/// model, seed, run index and number of trials. Any mismatch or damage is an error.
pub fn read_run(
    path: &Path,
    cfg: &ModelConfig,
    run: &PlannedRun,
    trials: usize,
    experiment_digest: &str,
) -> Result<RunResult> {
    let f = RunFileReader::open(path)?;
    // A run file of another experiment.toml (the folder's was replaced or edited); a file
    // without the attribute was written before it existed and is checked as before.
    if let Some(d) = f.experiment_digest()? {
        ensure!(
            d == experiment_digest,
            "{}: written for another experiment (its /@experiment_digest {d}; the folder's experiment.toml gives \
             {experiment_digest}): the folder's experiment.toml was replaced or edited after the run",
            path.display()
        );
    }
    ensure!(f.model_text()? == cfg.to_toml_string(), "{}: its model differs from the plan's", path.display());
    let (seed, run_index) = (f.seed()?, f.run_index()?);
    ensure!(
        seed == run.run_id.seed && run_index == run.run_id.run_index,
        "{}: seed {seed} / run index {run_index}, the plan has {} / {}",
        path.display(),
        run.run_id.seed,
        run.run_id.run_index
    );
    let table = f.trials()?;
    ensure!(table.len() == trials, "{}: {} trials, the plan has {trials}", path.display(), table.len());
    let arena = Arena::new(&cfg.task);
    check_trials(path, cfg, &arena, &table)?;
    let mut map_errors_deg = Vec::new();
    for &k in cfg.recording.map_trials.iter().filter(|&&k| k <= trials) {
        map_errors_deg.push((k, f.navigation_map(Some(k))?.error_deg(&arena)));
    }
    // A model that moves itself has no navigation map (its policy is its weights).
    let final_map_error_deg = match cfg.step_task() {
        Some(_) => f.navigation_map(None)?.error_deg(&arena),
        None => f64::NAN,
    };
    let driven = match cfg.step_task() {
        Some(_) => None,
        None => {
            let d = f.driven_trials(trials)?;
            ensure!(d.len() == trials, "{}: no /trials/time_to_goal_ms of a model that moves itself", path.display());
            Some(DrivenRun::new(&d))
        }
    };
    Ok(RunResult {
        latency: table.iter().map(|t| t.latency).collect(),
        censored: table.iter().map(|t| t.censored).collect(),
        optimal_latency: table.iter().map(|t| t.optimal_latency).collect(),
        map_errors_deg,
        final_map_error_deg,
        diverged_in_trial: None,
        driven,
    })
}

/// Consistency of the trial table with the model: the checksums ([`RunFileReader::open`])
/// catch damaged bytes; these checks catch a file that is whole but does not describe a run of
/// this model (an error naming the file instead of a wrong summary). Every latency is in 1..=max_steps, a censored
/// trial took exactly max_steps, and each optimal latency is the one of its start position.
fn check_trials(path: &Path, cfg: &ModelConfig, arena: &Arena, table: &[TrialRecord]) -> Result<()> {
    let max = cfg.trial_limit_steps();
    for (i, t) in table.iter().enumerate() {
        let (k, l, c, o) = (i + 1, t.latency, t.censored, t.optimal_latency);
        ensure!(
            (1..=max).contains(&(l as usize)) && (!c || l as usize == max),
            "{}: trial {k} has latency {l} (censored: {c}) with task.max_steps = {max}: the file is damaged",
            path.display()
        );
        // The same cast as the writer's (`TrialRecord::optimal_latency` is a u32).
        let expected = if cfg.step_task().is_some() { arena.optimal_latency(t.start_cm) as u32 } else { 0 };
        ensure!(
            o == expected,
            "{}: trial {k} has optimal latency {o}, its start position gives {expected}: the file is damaged",
            path.display()
        );
    }
    Ok(())
}

/// Trial blocks of the report that fit `trials`: clipped to the last trial, duplicates and
/// blocks starting after it dropped.
pub fn blocks(plan: &Plan) -> Vec<[usize; 2]> {
    let n = plan.experiment.file.trials;
    let mut out: Vec<[usize; 2]> = Vec::new();
    for b in &plan.experiment.file.report.blocks {
        let c = [b[0], b[1].min(n)];
        if b[0] <= n && !out.contains(&c) {
            out.push(c);
        }
    }
    out
}

/// Per (model, point) reductions, in plan order.
#[derive(Debug, Clone)]
pub struct GroupStats {
    pub model: String,
    pub point: usize,
    /// Selection stage of a tuned experiment: the candidate factor's index.
    pub candidate: Option<usize>,
    pub runs: Vec<usize>,
    pub mean_latency: Vec<f64>,
    pub ci_latency: Vec<f64>,
    pub mean_optimal: Vec<f64>,
    pub censored_fraction: f64,
    pub criterion_mean: f64,
    pub criterion_ci: f64,
    pub criterion_reached: usize,
    /// Runs that diverged (tuned stages only; counted as not reached).
    pub diverged: usize,
    pub map_error_mean: f64,
    pub map_error_ci: f64,
    /// The measures of a model that moves itself, where the criterion and the map errors do
    /// not apply (they are NaN then).
    pub driven: Option<DrivenGroup>,
}

/// The summary of a complete plan: one result per run, in plan order.
pub struct Summary<'a> {
    pub plan: &'a Plan,
    pub results: Vec<RunResult>,
    pub criterion: Vec<Option<usize>>,
    pub groups: Vec<GroupStats>,
    pub blocks: Vec<[usize; 2]>,
    /// Union of the trials after which maps were recorded, sorted.
    pub map_trials: Vec<usize>,
    /// Report stage of a tuned experiment: the selection table it was chosen from.
    pub tune: Option<TuneTable>,
}

impl<'a> Summary<'a> {
    pub fn new(plan: &'a Plan, results: Vec<RunResult>) -> Self {
        assert_eq!(results.len(), plan.runs.len(), "one result per planned run");
        let rep = &plan.experiment.file.report;
        let n_trials = plan.experiment.file.trials;
        let criterion: Vec<Option<usize>> = results
            .iter()
            .map(|r| {
                let lat: Vec<f64> = r.latency.iter().map(|&x| x as f64).collect();
                let opt: Vec<f64> = r.optimal_latency.iter().map(|&x| x as f64).collect();
                trials_to_criterion(&lat, &opt, rep.criterion_window, rep.criterion_factor)
                    .filter(|_| r.diverged_in_trial.is_none() && r.driven.is_none())
            })
            .collect();
        let blocks = blocks(plan);
        let mut map_trials: Vec<usize> = results.iter().flat_map(|r| r.map_errors_deg.iter().map(|e| e.0)).collect();
        map_trials.sort_unstable();
        map_trials.dedup();

        let mut groups: Vec<GroupStats> = Vec::new();
        for run in &plan.runs {
            match groups.last_mut() {
                Some(g)
                    if g.point == run.point
                        && g.candidate == run.candidate
                        && g.model == plan.experiment.models[run.model].name =>
                {
                    g.runs.push(run.index)
                }
                _ => groups.push(GroupStats {
                    model: plan.experiment.models[run.model].name.clone(),
                    point: run.point,
                    candidate: run.candidate,
                    runs: vec![run.index],
                    mean_latency: vec![],
                    ci_latency: vec![],
                    mean_optimal: vec![],
                    censored_fraction: f64::NAN,
                    criterion_mean: f64::NAN,
                    criterion_ci: f64::NAN,
                    criterion_reached: 0,
                    diverged: 0,
                    map_error_mean: f64::NAN,
                    map_error_ci: f64::NAN,
                    driven: None,
                }),
            }
        }
        for g in &mut groups {
            let rs: Vec<&RunResult> = g.runs.iter().map(|&i| &results[i]).collect();
            for b in &blocks {
                let per_run = |f: &dyn Fn(&RunResult) -> &[u32]| -> Vec<f64> {
                    rs.iter()
                        .map(|r| {
                            let xs = &f(r)[b[0] - 1..b[1]];
                            xs.iter().map(|&x| x as f64).sum::<f64>() / xs.len() as f64
                        })
                        .collect()
                };
                let (m, ci) = mean_ci(&per_run(&|r| &r.latency));
                g.mean_latency.push(m);
                g.ci_latency.push(ci);
                g.mean_optimal.push(mean_ci(&per_run(&|r| &r.optimal_latency)).0);
            }
            let cens = rs.iter().map(|r| r.censored.iter().filter(|&&c| c).count()).sum::<usize>();
            g.censored_fraction = cens as f64 / (rs.len() * n_trials) as f64;
            let crit: Vec<f64> = g.runs.iter().map(|&i| criterion_value(criterion[i], n_trials)).collect();
            (g.criterion_mean, g.criterion_ci) = mean_ci(&crit);
            g.criterion_reached = g.runs.iter().filter(|&&i| criterion[i].is_some()).count();
            g.diverged = rs.iter().filter(|r| r.diverged_in_trial.is_some()).count();
            let maps: Vec<f64> =
                rs.iter().filter(|r| r.diverged_in_trial.is_none()).map(|r| r.final_map_error_deg).collect();
            (g.map_error_mean, g.map_error_ci) = mean_ci(&maps);
            let driven: Vec<&DrivenRun> = rs.iter().filter_map(|r| r.driven.as_ref()).collect();
            if !driven.is_empty() {
                // No optimal latency to reach a criterion against: the kind's own measures.
                g.driven = Some(DrivenGroup::new(&driven, &blocks));
                (g.criterion_mean, g.criterion_ci) = (f64::NAN, f64::NAN);
            }
        }
        Summary { plan, results, criterion, groups, blocks, map_trials, tune: None }
    }

    /// The value of the tuned key a group ran with (tuned stages only).
    pub fn tuned_value(&self, g: &GroupStats) -> Option<f64> {
        let run = &self.plan.runs[g.runs[0]];
        self.plan.factor(run)?;
        let key = &self.plan.experiment.file.tune.as_ref()?.key;
        self.plan.config(run).ok().and_then(|c| tuned_value(&c, key).ok())
    }

    /// Mean map error (deg) of a group after trial `k`, NaN where not recorded.
    pub fn group_map_error(&self, g: &GroupStats, k: usize) -> f64 {
        let xs: Vec<f64> = g
            .runs
            .iter()
            .filter_map(|&i| self.results[i].map_errors_deg.iter().find(|e| e.0 == k).map(|e| e.1))
            .collect();
        mean_ci(&xs).0
    }

    /// The printed table: one line per (model, point).
    pub fn table(&self) -> String {
        let file = &self.plan.experiment.file;
        let pct = (CONFIDENCE * 100.0).round();
        let has_step = self.groups.iter().any(|g| g.driven.is_none());
        let mut s = format!(
            "{}: {} ({} × {}); ",
            file.name,
            plural(self.plan.runs.len(), "run"),
            plural(file.seeds, "seed"),
            plural(file.trials, "trial"),
        );
        if has_step {
            s.push_str(&format!(
                "latency (steps) = mean ± {pct}% CI over seeds (n/a below 3); map errors in degrees; criterion = first \
                 trial from which every {}-trial mean latency ≤ {}× optimal (not reached counted as {})\n",
                file.report.criterion_window,
                file.report.criterion_factor,
                criterion_value(None, file.trials)
            ));
        } else {
            s.push_str(&format!("per block: mean over seeds of each run's block mean ± {pct}% CI (n/a below 3)\n"));
        }
        match &file.tune {
            Some(t) => s.push_str(&format!(
                "{} tuned per cell: {}\n",
                t.key,
                if t.stage == Some(super::tune::Stage::Selection) {
                    "selection stage, one line per candidate"
                } else {
                    "the value chosen on the selection seeds, reported on separate seeds"
                }
            )),
            None => s.push_str("learning rate: the model's, fixed in every cell (no [tune])\n"),
        }
        let tuned = file.tune.is_some();
        let mut head = format!("{:<10} {:<34}", "model", "point");
        if tuned {
            head.push_str(&format!(" {:>12}", "chosen"));
        }
        for b in &self.blocks {
            head.push_str(&format!(" {:>17}", format!("lat {}-{}", b[0], b[1])));
        }
        head.push_str(&format!(" {:>20} {:>8}", "criterion (reached)", "cens %"));
        for k in &self.map_trials {
            head.push_str(&format!(" {:>8}", format!("map@{k}")));
        }
        head.push_str(&format!(" {:>9}\n", "map final"));
        if has_step {
            s.push_str(&head);
        }
        for g in self.groups.iter().filter(|g| g.driven.is_none()) {
            let label = match g.candidate {
                Some(_) => self.plan.cell_label(&self.plan.runs[g.runs[0]]),
                None => self.plan.point_label(g.point),
            };
            let mut line = format!("{:<10} {:<34}", g.model, label);
            if tuned {
                line.push_str(&format!(" {:>12}", self.tuned_value(g).map_or("-".into(), |v| format!("{v:.5}"))));
            }
            for (m, ci) in g.mean_latency.iter().zip(&g.ci_latency) {
                line.push_str(&format!(" {:>17}", crate::stats::mean_pm(*m, *ci, g.runs.len(), 1)));
            }
            let div = if g.diverged > 0 { format!(", {} div", g.diverged) } else { String::new() };
            let crit = format!(
                "{} ({}/{}{div})",
                crate::stats::mean_pm(g.criterion_mean, g.criterion_ci, g.runs.len(), 1),
                g.criterion_reached,
                g.runs.len()
            );
            line.push_str(&format!(" {crit:>20} {:>8.2}", g.censored_fraction * 100.0));
            for &k in &self.map_trials {
                line.push_str(&format!(" {:>8.1}", self.group_map_error(g, k)));
            }
            line.push_str(&format!(" {:>9.1}\n", g.map_error_mean));
            s.push_str(&line);
        }
        s.push_str(&self.driven_table());
        s
    }

    /// The table of the groups of a model that moves itself: per measure of
    /// [`driven::MEASURES`] one line per (model, point), a column per block.
    fn driven_table(&self) -> String {
        let groups: Vec<(&GroupStats, &DrivenGroup)> =
            self.groups.iter().filter_map(|g| g.driven.as_ref().map(|d| (g, d))).collect();
        if groups.is_empty() {
            return String::new();
        }
        let mut s = format!("{:<10} {:<34} {:<20}", "model", "point", "measure");
        for b in &self.blocks {
            s.push_str(&format!(" {:>17}", format!("trials {}-{}", b[0], b[1])));
        }
        s.push('\n');
        for (k, (name, _)) in driven::MEASURES.iter().enumerate() {
            let decimals = if k == 2 { 1 } else { 2 };
            for (g, d) in &groups {
                let mut line = format!("{:<10} {:<34} {:<20}", g.model, self.plan.point_label(g.point), name);
                for c in d.cells(k, decimals) {
                    line.push_str(&format!(" {c:>17}"));
                }
                s.push_str(&line);
                s.push('\n');
            }
        }
        s
    }
}
