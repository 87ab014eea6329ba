//! The trial loop for agents that move themselves (continuous control: an agent acting every
//! 1 ms with its own kinematics and goal schedule, e.g. Brzosko et al. 2017). Such an agent
//! runs a whole trial at a time ([`super::SelfDriven::run_trial`]) and reports its steps itself; this
//! loop does what the step loop does around trials: progress, stop, the divergence check on
//! the weights, the trial table and the final weights. No navigation map: the greedy direction
//! of such an agent is its policy read from the weights, stored as `/weights/final`.

use super::agent::Agent;
use super::record::Recorder;
use super::summary::{Divergence, TrialSummary};

/// [`super::run_trials_until`] for a [`super::SelfDriven`] agent.
pub(crate) fn run_driven_trials(
    agent: &mut dyn Agent,
    n_trials: usize,
    records_spikes: &dyn Fn(usize) -> bool,
    rec: &mut dyn Recorder,
    progress: &mut dyn FnMut(usize),
    stop: &mut dyn FnMut() -> bool,
) -> TrialSummary {
    let mut trials = Vec::with_capacity(n_trials);
    let mut diverged = None;
    for trial in 1..=n_trials {
        let driven = agent.self_driven().expect("run_driven_trials drives a self-driven agent");
        let Some(record) = driven.run_trial(trial, records_spikes(trial), rec, stop) else {
            return TrialSummary {
                trials,
                final_map_error_deg: f64::NAN,
                map_errors_deg: Vec::new(),
                diverged,
                stopped_in_trial: Some(trial),
            };
        };
        rec.trial(&record);
        trials.push(record);
        if let Some(x) = agent.weights().data.iter().find(|w| !w.is_finite()) {
            diverged = Some(Divergence {
                trial,
                step: record.latency as usize,
                what: format!("a weight w_ij = {x} (checked at the end of each trial)"),
                suspects: "the model's learning rates and bounds".into(),
            });
            break;
        }
        progress(trial);
    }
    agent.finish(rec);
    rec.final_weights(&agent.weights());
    TrialSummary { trials, final_map_error_deg: f64::NAN, map_errors_deg: Vec::new(), diverged, stopped_in_trial: None }
}
