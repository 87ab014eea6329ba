//! A changed outcome as one agent sees it: the validation's breaks that no model key
//! expresses (`crate::validate::mutations`), applied around an agent ([`Edited`]) or by shadow
//! mode to its spiking side only (`crate::shadow::ShadowAgent`).

use super::{Agent, Outcome, Recorder, WeightsView};

/// A change to how an agent (the spiking agent) is driven, for breaks no model key expresses.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct AgentEdit {
    /// Tell the spiking agent no reward was direct: the agent clears its tags on a direct
    /// reward (goal or wall) and uses the flag for nothing else, so this keeps the tags.
    pub keep_tags_on_direct_reward: bool,
}

impl AgentEdit {
    /// The outcome as the edited agent sees it.
    pub fn outcome(self, o: &Outcome) -> Outcome {
        Outcome { direct_reward: o.direct_reward && !self.keep_tags_on_direct_reward, ..*o }
    }

    /// `agent` seen through this edit.
    pub fn apply<A: Agent>(self, agent: A) -> Edited<A> {
        Edited { agent, edit: self }
    }
}

/// An agent seen through an [`AgentEdit`].
pub struct Edited<A> {
    pub agent: A,
    edit: AgentEdit,
}

impl<A: Agent> Agent for Edited<A> {
    fn begin_trial(&mut self, trial: usize, record_spikes: bool, rec: &mut dyn Recorder) {
        self.agent.begin_trial(trial, record_spikes, rec)
    }
    fn evaluate(&mut self, position: [f64; 2], rec: &mut dyn Recorder) -> Option<f64> {
        self.agent.evaluate(position, rec)
    }
    fn act(&mut self, a_x: f64, rec: &mut dyn Recorder) -> f64 {
        self.agent.act(a_x, rec)
    }
    fn learn(&mut self, outcome: &Outcome, rec: &mut dyn Recorder) -> f64 {
        self.agent.learn(&self.edit.outcome(outcome), rec)
    }
    fn end_trial(&mut self, rec: &mut dyn Recorder) {
        self.agent.end_trial(rec)
    }
    fn greedy_direction(&mut self, position: [f64; 2]) -> Option<f64> {
        self.agent.greedy_direction(position)
    }
    fn weights(&self) -> WeightsView<'_> {
        self.agent.weights()
    }
    fn finish(&mut self, rec: &mut dyn Recorder) {
        self.agent.finish(rec)
    }
}
