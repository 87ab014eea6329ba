//! Build the agent a model file describes and run it: the one place that knows which struct
//! implements which `model.kind`.

use crate::config::{ModelConfig, ModelKind};
use crate::rate::RateAgent;
use crate::rng::RunId;
use crate::spiking::SpikingAgent;
use crate::task::{run_trials, Agent, Recorder, TrialSummary};

/// The agent for `cfg.model.kind`; refused (instead of an allocation abort) when its cells and
/// synapses alone would not fit in memory ([`crate::config::budget`]).
pub fn build_agent(cfg: &ModelConfig, run: RunId) -> anyhow::Result<Box<dyn Agent>> {
    crate::config::budget::check(cfg, 0, false, 1)?;
    Ok(match cfg.model.kind {
        ModelKind::Rate => Box::new(RateAgent::new(cfg, run)),
        ModelKind::Spiking => Box::new(SpikingAgent::new(cfg, run)),
    })
}

/// Run one agent for `n_trials` trials, reporting to `rec`; an error if the run diverged
/// (see [`crate::task::trial`]).
pub fn run_model(
    cfg: &ModelConfig,
    run: RunId,
    n_trials: usize,
    rec: &mut dyn Recorder,
    progress: impl FnMut(usize),
) -> anyhow::Result<TrialSummary> {
    let mut agent = build_agent(cfg, run)?;
    run_trials(cfg, run, n_trials, agent.as_mut(), rec, progress).into_result()
}
