//! V1: the tags c against the rate model's trace p along the spiking agent's own trajectories
//! (shadow mode).

use super::plan::{jobs, stage_plan, ValidationPlan};
use crate::config::{ModelConfig, ModelKind};
use crate::experiment::config::RecordingOptions;
use crate::experiment::run_in_memory;
use anyhow::Result;

/// V1: correlation of tags and traces along the spiking agent's own trajectories.
/// Returns (correlation, trial) per step with a finite correlation.
pub fn v1_tags_vs_traces(cfg: &ModelConfig, plan: &ValidationPlan) -> Result<(Vec<f64>, Vec<f64>)> {
    let stage = stage_plan(
        cfg,
        plan,
        &[("spiking", ModelKind::Spiking, true)],
        (plan.v1_seeds, plan.v1_trials, 0),
        RecordingOptions::default(),
    )?;
    let per_seed = run_in_memory(&stage, jobs(), |_, out| {
        let rec = &out.recorder;
        Ok(rec
            .shadow_steps
            .iter()
            .zip(&rec.steps)
            .map(|(sh, s)| (sh.corr_tag_trace, s.trial as f64))
            .collect::<Vec<_>>())
    })?;
    Ok(per_seed.into_iter().flatten().filter(|c| c.0.is_finite()).unzip())
}
