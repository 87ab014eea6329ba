//! The trial loop (SPEC §1): random start outside the goal, ε-greedy steps until the goal or
//! the step limit, the ε cycle and the agent's trace restarted with each trial. It drives any
//! [`Agent`] and reports to any [`Recorder`].

use super::{Arena, NavigationMap};
use crate::agent::{Agent, Outcome};
use crate::cells::EpsilonSchedule;
use crate::config::ModelConfig;
use crate::record::{Recorder, StepRecord, TrialRecord};
use crate::rng::{Purpose, RunId};
use rand::Rng;
use std::f64::consts::TAU;

/// What a whole run gave, for tables and summaries.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialSummary {
    pub trials: Vec<TrialRecord>,
    /// Error (deg) of the final navigation map.
    pub final_map_error_deg: f64,
    /// (trial, map error in deg) for the maps recorded after the trials of `recording.map_trials`.
    pub map_errors_deg: Vec<(usize, f64)>,
}

/// Run `n_trials` trials of `agent` on the task of `cfg`, with the random streams of `run`.
/// `progress` is called after every trial with the number of trials done.
pub fn run_trials(
    cfg: &ModelConfig,
    run: RunId,
    n_trials: usize,
    agent: &mut dyn Agent,
    rec: &mut dyn Recorder,
    mut progress: impl FnMut(usize),
) -> TrialSummary {
    let arena = Arena::new(&cfg.task);
    let mut starts = run.stream(Purpose::Starts);
    let mut policy = run.stream(Purpose::Policy);
    let mut schedule = EpsilonSchedule::new(&cfg.exploration);
    let max_steps = cfg.task.max_steps;
    let mut trials = Vec::with_capacity(n_trials);
    let mut map_errors = Vec::new();

    for trial in 1..=n_trials {
        let start = arena.random_start(&mut starts);
        agent.begin_trial(trial, cfg.recording.records_spikes(trial), rec);
        schedule.reset();
        let (mut pos, mut steps, mut wall_hits, mut reached) = (start, 0usize, 0u32, false);
        while steps < max_steps {
            let greedy = agent.evaluate(pos, rec);
            let a_o = greedy.unwrap_or_else(|| policy.gen::<f64>() * TAU);
            let epsilon = schedule.epsilon();
            let a_x = if policy.gen::<f64>() < epsilon { policy.gen::<f64>() * TAU } else { a_o };
            agent.act(a_x, rec);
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
        // Pending (delayed) dopamine reaches the weights before the trial is over (SPEC §9).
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
        if cfg.recording.map_trials.contains(&trial) {
            let map = NavigationMap::compute(&arena, cfg.navigation_map.n_per_side, |p| agent.greedy_direction(p));
            map_errors.push((trial, map.error_deg(&arena)));
            rec.navigation_map("", Some(trial), &map);
        }
        progress(trial);
    }
    agent.finish(rec);
    let map = NavigationMap::compute(&arena, cfg.navigation_map.n_per_side, |p| agent.greedy_direction(p));
    rec.navigation_map("", None, &map);
    let w = agent.weights();
    rec.matrix("weights/final", w.n_ac, w.n_pc, &w.data);
    TrialSummary { trials, final_map_error_deg: map.error_deg(&arena), map_errors_deg: map_errors }
}
