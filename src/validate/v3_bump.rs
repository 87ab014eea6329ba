//! V3: the generalisation bump of the spiking agent, sampled at random positions and a^x.

use super::bump_fit::{fit_gaussian, BumpProfile};
use super::plan::ValidationPlan;
use crate::config::ModelConfig;
use crate::rng::{Purpose, RunId};
use crate::simulation::spiking_agent;
use crate::task::{Agent, Arena, NullRecorder};
use anyhow::Result;
use rand::Rng;
use rayon::prelude::*;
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

/// V3 across cue widths: the fitted σ (deg) of the mean bump with `spiking.cue_width_deg` at
/// each of `widths_deg` (the ring, not the cue, should set it). Each width is its own V3 run
/// (same streams as [`v3_bump`]).
pub fn v3_cue_widths(cfg: &ModelConfig, plan: &ValidationPlan, widths_deg: &[f64]) -> Result<Vec<f64>> {
    widths_deg
        .par_iter()
        .map(|&w| {
            let mut c = cfg.clone();
            if let Some(s) = c.spiking.as_mut() {
                s.cue_width_deg = w;
            }
            let (off, prof, _) = v3_bump(&c, plan)?;
            Ok(fit_gaussian(&off, &prof).0)
        })
        .collect()
}
