//! V4–V6: both models learning on paired seeds — trials to criterion, latency, map error and
//! the read-out's flatness.

use super::plan::{jobs, stage_plan, ValidationPlan};
use crate::config::{ModelConfig, ModelKind};
use crate::experiment::config::RecordingOptions;
use crate::experiment::run_in_memory;
use crate::stats::mean;
use crate::task::{MemoryRecorder, NavigationMap, TrialSummary};
use anyhow::Result;

/// One learning run: its trials, its final navigation map and its read-out tallies.
pub type LearningRun = (TrialSummary, NavigationMap, ReadoutTally);

/// Per trial of one run (V6): evaluations, those with an undefined greedy direction, and (spiking)
/// the summed fractions of cells at the baseline count and at floor or ceiling.
#[derive(Debug, Clone, Default)]
pub struct ReadoutTally {
    pub evaluations: Vec<f64>,
    pub undefined: Vec<f64>,
    pub at_baseline: Vec<f64>,
    pub floor_or_ceiling: Vec<f64>,
}

impl ReadoutTally {
    fn from_recorder(rec: &MemoryRecorder, trials: usize) -> Self {
        let mut t = Self {
            evaluations: vec![0.0; trials],
            undefined: vec![0.0; trials],
            at_baseline: vec![0.0; trials],
            floor_or_ceiling: vec![0.0; trials],
        };
        for (k, s) in rec.steps.iter().enumerate() {
            let i = s.trial as usize - 1;
            t.evaluations[i] += 1.0;
            t.undefined[i] += f64::from(u8::from(s.greedy_rad.is_nan()));
            // The rate model reports no spiking part: its read-out has no floor or baseline.
            if let Some(sp) = rec.spiking_steps.get(k) {
                t.at_baseline[i] += sp.readout_at_baseline;
                t.floor_or_ceiling[i] += sp.readout_at_floor_or_ceiling;
            }
        }
        t
    }
}

/// V6 per block of `block` trials over runs: (first trial, undefined fraction, at-baseline
/// fraction, floor-or-ceiling fraction), each the ratio of sums over the block's evaluations.
pub fn v6_blocks(runs: &[LearningRun], trials: usize, block: usize) -> Vec<(f64, f64, f64, f64)> {
    (0..trials.div_ceil(block))
        .map(|b| {
            let (mut n, mut u, mut z, mut e) = (0.0, 0.0, 0.0, 0.0);
            for (_, _, t) in runs {
                for i in b * block..((b + 1) * block).min(trials) {
                    n += t.evaluations[i];
                    u += t.undefined[i];
                    z += t.at_baseline[i];
                    e += t.floor_or_ceiling[i];
                }
            }
            let n = n.max(1.0);
            ((b * block + 1) as f64, u / n, z / n, e / n)
        })
        .collect()
}

/// V4/V5: both models learning over seeds, with maps after the trials of `plan.v5_trials`;
/// each run's final navigation map comes along. Replicate r of both models shares the streams
/// of (`plan.seed`, r): paired seeds.
pub fn v4_learning(cfg: &ModelConfig, plan: &ValidationPlan) -> Result<(Vec<LearningRun>, Vec<LearningRun>)> {
    let recording = RecordingOptions {
        map_trials: Some(plan.v5_trials.to_vec()),
        spike_trials: Some(Vec::new()),
        spike_all_trials: Some(false),
    };
    let models = [("rate", ModelKind::Rate, false), ("spiking", ModelKind::Spiking, false)];
    let stage = stage_plan(cfg, plan, &models, (plan.v4_seeds, plan.v4_trials, 0), recording)?;
    let trials = plan.v4_trials;
    let results = run_in_memory(&stage, jobs(), |run, mut out| {
        let map = out.recorder.maps.remove(&None).expect("run_trials records the final map");
        let tally = ReadoutTally::from_recorder(&out.recorder, trials);
        Ok((run.model == 1, (out.summary, map, tally)))
    })?;
    let (spiking, rate): (Vec<_>, Vec<_>) = results.into_iter().partition(|(s, _)| *s);
    Ok((rate.into_iter().map(|r| r.1).collect(), spiking.into_iter().map(|r| r.1).collect()))
}

/// Mean latency over runs and trials `lo..=hi` (1-based) divided by the mean optimal latency.
pub fn latency_ratio(runs: &[LearningRun], lo: usize, hi: usize) -> f64 {
    let (mut lat, mut opt) = (0.0, 0.0);
    for (r, _, _) in runs {
        for t in r.trials.iter().take(hi).skip(lo - 1) {
            lat += t.latency as f64;
            opt += t.optimal_latency as f64;
        }
    }
    lat / opt
}

/// Mean map error (deg) after `trial` over runs.
pub(crate) fn map_error_after(runs: &[LearningRun], trial: usize) -> f64 {
    mean(
        &runs
            .iter()
            .filter_map(|(r, _, _)| r.map_errors_deg.iter().find(|(k, _)| *k == trial).map(|x| x.1))
            .collect::<Vec<_>>(),
    )
}
