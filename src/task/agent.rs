//! The one small interface through which the trial loop drives a model. The rate agent, the
//! spiking agent and the shadow pair (spiking with the rate model running alongside) implement
//! it; the loop knows nothing else of them.
//!
//! One step of the loop:
//! 1. [`Agent::evaluate`] at the current position gives the greedy direction a^o
//!    (`None` where the population vector is zero; the loop then draws a random direction).
//! 2. The loop draws the ε-greedy action a^x and calls [`Agent::act`] (generalisation: the
//!    profile ²r around a^x enters the trace or tags).
//! 3. The arena executes the move; [`Agent::learn`] gets the outcome and returns δ.
//!
//! After the last step of a trial the loop calls [`Agent::end_trial`].

use super::record::{Recorder, TrialRecord, WeightsView};

/// What the move of this step did, as the agent needs it to learn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome {
    /// Position after the move (cm): s'.
    pub position: [f64; 2],
    /// Reward R.
    pub reward: f64,
    /// The move reached the goal: s' is terminal, δ has no bootstrap term.
    pub terminal: bool,
    /// A direct reward (goal or wall) was given: the trace / tags are cleared after the update.
    pub direct_reward: bool,
}

pub trait Agent {
    /// Start trial `trial` (1-based). `record_spikes` says whether this trial's spikes go to
    /// the recorder (ignored by models without spikes). Traces and tags restart here.
    fn begin_trial(&mut self, trial: usize, record_spikes: bool, rec: &mut dyn Recorder);

    /// Evaluate the actions at `position`; return the greedy direction a^o (rad).
    fn evaluate(&mut self, position: [f64; 2], rec: &mut dyn Recorder) -> Option<f64>;

    /// Act on the chosen action a^x (rad) of this step; return the action actually executed,
    /// along which the agent moves (a^x itself, except for the spiking model with
    /// `executed_action = "bump"`, which moves where its bump went).
    fn act(&mut self, a_x: f64, rec: &mut dyn Recorder) -> f64;

    /// Learn from the outcome of the move; return the TD error δ (δ̂ for the spiking model).
    /// With a reward delay (docs/model.md §9) the dopamine of δ may reach the weights later.
    fn learn(&mut self, outcome: &Outcome, rec: &mut dyn Recorder) -> f64;

    /// The trial is over (goal or step limit): dopamine still on its way is delivered now, the
    /// agent resting (no new tags), so that maps, weights and the next trial see all of it.
    /// Nothing to do without a reward delay.
    fn end_trial(&mut self, _rec: &mut dyn Recorder) {}

    /// Greedy direction at `position` for a navigation map: no exploration, no learning, no
    /// effect on the agent's later behaviour.
    fn greedy_direction(&mut self, position: [f64; 2]) -> Option<f64>;

    /// The PC→AC weights.
    fn weights(&self) -> WeightsView<'_>;

    /// Called once after the last trial, before the final map and weights are taken
    /// (e.g. to write the shadow model's own map and weights).
    fn finish(&mut self, _rec: &mut dyn Recorder) {}

    /// An agent that moves itself (acting every 1 ms with its own kinematics and goal
    /// schedule) runs whole trials through this; the step loop's methods above are then never
    /// called. `None` (the default): the trial loop drives the agent step by step.
    fn self_driven(&mut self) -> Option<&mut dyn SelfDriven> {
        None
    }
}

/// An agent that drives its own trials.
pub trait SelfDriven {
    /// Run trial `trial` (1-based) to its end, reporting its steps and spikes (`record_spikes`)
    /// to `rec`; `stop` is asked between steps (a `true` ends the trial early: return `None`).
    fn run_trial(
        &mut self,
        trial: usize,
        record_spikes: bool,
        rec: &mut dyn Recorder,
        stop: &mut dyn FnMut() -> bool,
    ) -> Option<TrialRecord>;
}
