//! Which action the agent executes after the bump phase (`[spiking] executed_action`).
//!
//! `cued`: the a^x the policy chose and the cue selected — the paper's algorithm, where the
//! bump only makes the generalisation profile. `bump`: the population vector of the bump
//! phase's spike counts (Vasilaki et al. 2009 and Frémaux et al. 2013 read the action from the
//! ring). With the PC→AC current on in the bump phase, learned weights can pull the bump away
//! from the cue; reading the action from the bump makes that capture the action taken, so the
//! tags (made by the bump's spikes) credit the move the agent made instead of another one.
//! Exploration then enters through the cue at a random a^x and the noise.

use crate::cells::ActionRing;
use crate::config::spiking::ExecutedAction;

/// The executed-action rule of a model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Executed {
    Cued,
    Bump,
}

impl Executed {
    pub fn from_config(mode: ExecutedAction) -> Self {
        match mode {
            ExecutedAction::Cued => Self::Cued,
            ExecutedAction::Bump => Self::Bump,
        }
    }

    /// The action executed after a bump phase cued at `a_x` whose cells fired at `bump_rates_hz`
    /// (a^x when the phase had no spike).
    pub fn action(&self, geometry: &ActionRing, bump_rates_hz: &[f64], a_x: f64) -> f64 {
        match self {
            Self::Cued => a_x,
            Self::Bump => geometry.population_vector(bump_rates_hz).unwrap_or(a_x),
        }
    }
}
