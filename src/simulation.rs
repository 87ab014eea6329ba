//! The one place that builds an agent from a model and runs it: which struct implements which
//! `model.kind`, with or without the rate model in shadow. `run`, `experiment`, `validate` and
//! `bench` all build through here; adding a model kind is one arm of [`build_agent`] (and of
//! [`crate::config::budget`]'s estimate).

use crate::brzosko::BrzoskoAgent;
use crate::config::{ModelConfig, ModelKind};
use crate::rate::RateAgent;
use crate::rng::RunId;
use crate::shadow::ShadowAgent;
use crate::spiking::build::SpikingParts;
use crate::spiking::calibration::Calibration;
use crate::spiking::SpikingAgent;
use crate::task::record::CalibrationRecord;
use crate::task::{run_trials_until, Agent, Recorder, TrialSummary};

/// What to build from a model: the agent alone, or (spiking models only) the agent with the
/// rate model running alongside on its experience ([`ShadowAgent`], docs/model.md §4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Shadow {
    #[default]
    Off,
    On,
}

impl Shadow {
    pub fn from_flag(on: bool) -> Self {
        if on {
            Shadow::On
        } else {
            Shadow::Off
        }
    }

    pub fn is_on(self) -> bool {
        self == Shadow::On
    }
}

/// Refuse what cannot be built before anything is allocated: shadow mode of a non-spiking
/// model, and (instead of an allocation abort) cells and synapses that would not fit in memory
/// ([`crate::config::budget`]).
fn check(cfg: &ModelConfig, shadow: Shadow) -> anyhow::Result<()> {
    anyhow::ensure!(
        !(shadow.is_on() && cfg.model.kind != ModelKind::Spiking),
        "shadow mode runs the rate model alongside a spiking model; this is a {} model",
        cfg.kind_name()
    );
    crate::config::budget::check(cfg, 0, shadow.is_on(), 1)?;
    Ok(())
}

/// The agent for `cfg.model.kind` (with the rate model in shadow when asked).
pub fn build_agent(cfg: &ModelConfig, run: RunId, shadow: Shadow) -> anyhow::Result<Box<dyn Agent>> {
    check(cfg, shadow)?;
    Ok(match (cfg.model.kind, shadow) {
        (ModelKind::Rate, _) => Box::new(RateAgent::new(cfg, run)),
        (ModelKind::Spiking, Shadow::Off) => Box::new(SpikingAgent::new(cfg, run)),
        (ModelKind::Spiking, Shadow::On) => Box::new(ShadowAgent::new(cfg, run)),
        (ModelKind::Brzosko2017, _) => Box::new(BrzoskoAgent::new(cfg, run)),
    })
}

/// The spiking agent of a spiking model, as its own type (validation reads its tags, bump
/// rates and frozen weights).
pub fn spiking_agent(cfg: &ModelConfig, run: RunId) -> anyhow::Result<SpikingAgent> {
    anyhow::ensure!(cfg.model.kind == ModelKind::Spiking, "a spiking agent needs a spiking model");
    check(cfg, Shadow::Off)?;
    Ok(SpikingAgent::new(cfg, run))
}

/// The calibration the runs of a spiking model use (computed from the model, once per distinct
/// bump parameter set in this process), as a run file records it; `None` for other kinds.
pub fn calibration(cfg: &ModelConfig) -> Option<CalibrationRecord> {
    (cfg.model.kind == ModelKind::Spiking).then(|| Calibration::from_config(cfg).record())
}

/// The spiking network a spiking model describes, without the theta cycle around it (the
/// open-loop bench drives it directly): the same parts the spiking agent is built from.
pub fn spiking_network(cfg: &ModelConfig, run: RunId) -> anyhow::Result<SpikingParts> {
    anyhow::ensure!(cfg.model.kind == ModelKind::Spiking, "a spiking network needs a spiking model");
    check(cfg, Shadow::Off)?;
    Ok(SpikingParts::new(cfg, run))
}

/// Drive `agent` for `n_trials` trials, reporting to `rec`; an error if the run diverged
/// (see [`crate::task::trial`]).
pub fn run_agent(
    agent: &mut dyn Agent,
    cfg: &ModelConfig,
    run: RunId,
    n_trials: usize,
    rec: &mut dyn Recorder,
    progress: impl FnMut(usize),
) -> anyhow::Result<TrialSummary> {
    run_agent_until(agent, cfg, run, n_trials, rec, progress, || false)
}

/// [`run_agent`] that asks `stop` before every step whether to give up; a stopped run is the
/// error [`crate::task::Stopped`].
pub fn run_agent_until(
    agent: &mut dyn Agent,
    cfg: &ModelConfig,
    run: RunId,
    n_trials: usize,
    rec: &mut dyn Recorder,
    progress: impl FnMut(usize),
    stop: impl FnMut() -> bool,
) -> anyhow::Result<TrialSummary> {
    run_trials_until(cfg, run, n_trials, agent, rec, progress, stop).into_result()
}

/// Build the agent of `cfg` and run it for `n_trials` trials, reporting to `rec`.
pub fn run_model(
    cfg: &ModelConfig,
    run: RunId,
    n_trials: usize,
    shadow: Shadow,
    rec: &mut dyn Recorder,
    progress: impl FnMut(usize),
) -> anyhow::Result<TrialSummary> {
    let mut agent = build_agent(cfg, run, shadow)?;
    run_agent(agent.as_mut(), cfg, run, n_trials, rec, progress)
}
