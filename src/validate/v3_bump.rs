//! V3: the generalisation bump of the spiking agent, sampled at random positions and a^x.

use super::bump_fit::BumpProfile;
use super::plan::ValidationPlan;
use crate::config::ModelConfig;
use crate::rng::{Purpose, RunId};
use crate::simulation::spiking_agent;
use crate::task::{Agent, Arena, NullRecorder};
use anyhow::Result;
use rand::Rng;
use std::f64::consts::TAU;

/// V3: the generalisation bump. Returns (offsets deg, mean rate Hz per offset bin, per-sample
/// centre errors deg).
pub fn v3_bump(cfg: &ModelConfig, plan: &ValidationPlan) -> Result<(Vec<f64>, Vec<f64>, Vec<f64>)> {
    let run = RunId::new(plan.seed, 2000);
    let mut agent = spiking_agent(cfg, run)?;
    agent.set_learning_frozen(true);
    let mut rng = run.stream(Purpose::Aux);
    let arena = Arena::new(&cfg.task);
    let ring = crate::cells::ActionRing::new(cfg.action_cells.n_ac, cfg.action_cells.sigma_ac_deg);
    let mut bump = BumpProfile::new(ring.len());
    let mut rec = NullRecorder;
    for k in 0..plan.v3_samples {
        agent.begin_trial(k + 1, false, &mut rec);
        let pos = arena.random_start(&mut rng);
        agent.evaluate(pos, &mut rec);
        let a_x = rng.gen::<f64>() * TAU;
        agent.act(a_x, &mut rec);
        bump.add(&ring, agent.last_bump_rates(), a_x);
    }
    Ok((bump.offsets_deg(), bump.profile(), bump.centre_err_deg))
}
