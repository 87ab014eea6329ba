//! V2: the read-out — the same rate-trained weights frozen into both models.

use super::plan::{jobs, stage_plan, ValidationPlan};
use crate::cells::action::circular_distance;
use crate::config::{ModelConfig, ModelKind};
use crate::experiment::config::RecordingOptions;
use crate::experiment::run_in_memory;
use crate::simulation::spiking_agent;
use crate::task::map::sample_points;
use crate::task::{Agent, Arena};
use anyhow::Result;

/// V2: the same rate-trained weights frozen into both models; angle between their greedy
/// directions over the navigation-map grid. The training runs are replicates 1000… (streams
/// of their own) of the rate twin `twin`.
pub fn v2_readout(cfg: &ModelConfig, twin: &ModelConfig, plan: &ValidationPlan) -> Result<Vec<f64>> {
    let arena = Arena::new(&cfg.task);
    let points = sample_points(&arena, cfg.navigation_map.n_per_side);
    let stage = stage_plan(
        plan,
        &[("rate", twin, ModelKind::Rate, false)],
        (plan.v2_seeds, plan.v2_training_trials, 1000),
        RecordingOptions::default(),
    )?;
    let per_seed = run_in_memory(&stage, jobs(), |run, out| {
        let mut rate = out.agent;
        let mut spiking = spiking_agent(cfg, run.run_id)?;
        spiking.set_weights(&rate.weights().data);
        spiking.set_learning_frozen(true);
        Ok(points
            .iter()
            .map(|&p| match (rate.greedy_direction(p), spiking.greedy_direction(p)) {
                (Some(a), Some(b)) => circular_distance(a, b).to_degrees(),
                _ => 90.0,
            })
            .collect::<Vec<_>>())
    })?;
    Ok(per_seed.into_iter().flatten().collect())
}
