//! Build the agent a model file describes and run it: the one place that knows which struct
//! implements which `model.kind`.

use crate::agent::Agent;
use crate::config::{ModelConfig, ModelKind};
use crate::rate::RateAgent;
use crate::record::Recorder;
use crate::rng::RunId;
use crate::spiking::SpikingAgent;
use crate::task::{run_trials, TrialSummary};

/// The agent for `cfg.model.kind`.
pub fn build_agent(cfg: &ModelConfig, run: RunId) -> anyhow::Result<Box<dyn Agent>> {
    Ok(match cfg.model.kind {
        ModelKind::Rate => Box::new(RateAgent::new(cfg, run)),
        ModelKind::Spiking => Box::new(SpikingAgent::new(cfg, run)),
    })
}

/// Run one agent for `n_trials` trials, reporting to `rec`.
pub fn run_model(
    cfg: &ModelConfig,
    run: RunId,
    n_trials: usize,
    rec: &mut dyn Recorder,
    progress: impl FnMut(usize),
) -> anyhow::Result<TrialSummary> {
    let mut agent = build_agent(cfg, run)?;
    Ok(run_trials(cfg, run, n_trials, agent.as_mut(), rec, progress))
}
