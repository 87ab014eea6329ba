//! The trial loop (docs/model.md §1): random start outside the goal, ε-greedy steps until the goal or
//! the step limit, the ε cycle and the agent's trace restarted with each trial. It drives any
//! [`Agent`] and reports to any [`Recorder`].
//!
//! Divergence: a learning rate or trace too large for the rewards makes weights, tags, Q and δ
//! grow without bound until they are inf or NaN, and from then on the run is noise that looks
//! like data. The loop checks δ and the greedy direction (which Q̂ enters) at every step — two
//! comparisons — and the weights (which tags enter through every dopamine pulse) once per
//! trial, and stops at the first non-finite value with [`Divergence`]; no further step is
//! simulated. The final map and weights are still reported (what callers expect of a run;
//! the run file keeps them in its `.tmp` for inspection), and [`TrialSummary::into_result`]
//! turns the divergence into the error that keeps a run file from being finished.

use super::agent::{Agent, Outcome};
use super::record::{Recorder, StepRecord, TrialRecord};
pub use super::summary::{Divergence, TrialSummary};
use super::{Arena, NavigationMap};
use crate::cells::EpsilonSchedule;
use crate::config::{fmt_num as n, ModelConfig};
use crate::rng::{Purpose, RunId};
use rand::Rng;
use std::f64::consts::TAU;

/// What a progress callback answers: go on, or stop the run before its next step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Control {
    #[default]
    Continue,
    Stop,
}

impl Control {
    pub fn is_stop(self) -> bool {
        self == Control::Stop
    }
}

/// The error of a run its caller stopped (Ctrl-C in Python, a progress callback that answered
/// stop): no run file is finished for it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("the run was stopped by its caller in trial {trial}")]
pub struct Stopped {
    pub trial: usize,
}

impl TrialSummary {
    /// The summary, or the divergence (or [`Stopped`]) as an error.
    pub fn into_result(self) -> anyhow::Result<Self> {
        if let Some(trial) = self.stopped_in_trial {
            return Err(Stopped { trial }.into());
        }
        match self.diverged {
            Some(d) => Err(anyhow::anyhow!("{d}")),
            None => Ok(self),
        }
    }
}

/// The parameters that usually drive a divergence (η, τ_c, the rewards, the spiking gains).
fn suspects(cfg: &ModelConfig) -> String {
    let (l, t) = (&cfg.learning, &cfg.task);
    let mut s = format!(
        "learning.eta = {}, learning.tau_c_ms = {}, learning.gamma = {}, task.reward_goal = {}, task.reward_wall = {}",
        n(l.eta),
        n(l.tau_c_ms),
        n(l.gamma),
        n(t.reward_goal),
        n(t.reward_wall)
    );
    if let Some(sp) = &cfg.spiking {
        s.push_str(&format!(
            ", spiking.gain_hz_per_q = {}, spiking.a_plus = {}, spiking.tau_m_ms = {}",
            n(sp.gain_hz_per_q),
            n(sp.a_plus),
            n(sp.tau_m_ms)
        ));
    }
    s
}

/// Run `n_trials` trials of `agent` on the task of `cfg`, with the random streams of `run`.
/// `progress` is called after every trial with the number of trials done.
pub fn run_trials(
    cfg: &ModelConfig,
    run: RunId,
    n_trials: usize,
    agent: &mut dyn Agent,
    rec: &mut dyn Recorder,
    progress: impl FnMut(usize),
) -> TrialSummary {
    run_trials_until(cfg, run, n_trials, agent, rec, progress, || false)
}

/// [`run_trials`] that asks `stop` before every step whether to give up (a caller's Ctrl-C or
/// cancel button): on `true` the run ends there with [`TrialSummary::stopped_in_trial`] set,
/// without the final map and weights. Asking does not touch any random stream, so a run that
/// is never stopped is bit-identical to [`run_trials`].
pub fn run_trials_until(
    cfg: &ModelConfig,
    run: RunId,
    n_trials: usize,
    agent: &mut dyn Agent,
    rec: &mut dyn Recorder,
    mut progress: impl FnMut(usize),
    mut stop: impl FnMut() -> bool,
) -> TrialSummary {
    if agent.self_driven().is_some() {
        let spikes = |k: usize| cfg.recording.records_spikes(k);
        return super::driven::run_driven_trials(agent, n_trials, &spikes, rec, &mut progress, &mut stop);
    }
    let arena = Arena::new(&cfg.task);
    let mut starts = run.stream(Purpose::Starts);
    let mut policy = run.stream(Purpose::Policy);
    let mut schedule = EpsilonSchedule::new(&cfg.exploration);
    let max_steps = cfg.task.max_steps;
    let mut trials = Vec::with_capacity(n_trials);
    let mut map_errors = Vec::new();
    let mut diverged = None;

    'trials: for trial in 1..=n_trials {
        let start = arena.random_start(&mut starts);
        agent.begin_trial(trial, cfg.recording.records_spikes(trial), rec);
        schedule.reset();
        let (mut pos, mut steps, mut wall_hits, mut reached) = (start, 0usize, 0u32, false);
        while steps < max_steps {
            if stop() {
                return TrialSummary {
                    trials,
                    final_map_error_deg: f64::NAN,
                    map_errors_deg: map_errors,
                    diverged,
                    stopped_in_trial: Some(trial),
                };
            }
            let greedy = agent.evaluate(pos, rec);
            let a_o = greedy.unwrap_or_else(|| policy.gen::<f64>() * TAU);
            let epsilon = schedule.epsilon();
            let a_x = if policy.gen::<f64>() < epsilon { policy.gen::<f64>() * TAU } else { a_o };
            let a_x = agent.act(a_x, rec);
            let mv = arena.step(pos, a_x);
            steps += 1;
            wall_hits += u32::from(mv.hit_wall);
            let outcome = Outcome {
                position: mv.position,
                reward: mv.reward,
                terminal: mv.reached_goal,
                direct_reward: mv.reached_goal || mv.hit_wall,
            };
            let delta = agent.learn(&outcome, rec);
            let bad = if !delta.is_finite() {
                Some(format!("δ = {delta}"))
            } else if greedy.is_some_and(|g| !g.is_finite()) {
                Some("the greedy direction a^o (from Q̂) = NaN".to_string())
            } else {
                None
            };
            if let Some(what) = bad {
                diverged = Some(Divergence { trial, step: steps, what, suspects: suspects(cfg) });
                break 'trials;
            }
            rec.step(&StepRecord {
                trial: trial as u32,
                position_cm: pos,
                action_rad: a_x,
                greedy_rad: greedy.unwrap_or(f64::NAN),
                epsilon,
                reward: mv.reward,
                delta,
            });
            schedule.advance();
            pos = mv.position;
            if mv.reached_goal {
                reached = true;
                break;
            }
        }
        // Pending (delayed) dopamine reaches the weights before the trial is over (docs/model.md §9).
        agent.end_trial(rec);
        let record = TrialRecord {
            trial: trial as u32,
            latency: steps as u32,
            censored: !reached,
            start_cm: start,
            optimal_latency: arena.optimal_latency(start) as u32,
            wall_hits,
        };
        rec.trial(&record);
        trials.push(record);
        if let Some(x) = agent.weights().data.iter().find(|w| !w.is_finite()) {
            let what = format!("a weight w_ij = {x} (checked at the end of each trial)");
            diverged = Some(Divergence { trial, step: steps, what, suspects: suspects(cfg) });
            break;
        }
        if cfg.recording.map_trials.contains(&trial) {
            let map = NavigationMap::compute(&arena, cfg.navigation_map.n_per_side, |p| agent.greedy_direction(p));
            map_errors.push((trial, map.error_deg(&arena)));
            rec.navigation_map(Some(trial), &map);
        }
        progress(trial);
    }
    agent.finish(rec);
    let map = NavigationMap::compute(&arena, cfg.navigation_map.n_per_side, |p| agent.greedy_direction(p));
    rec.navigation_map(None, &map);
    let w = agent.weights();
    rec.final_weights(&w);
    TrialSummary {
        trials,
        final_map_error_deg: map.error_deg(&arena),
        map_errors_deg: map_errors,
        diverged,
        stopped_in_trial: None,
    }
}
