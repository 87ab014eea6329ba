//! V4–V6: both models learning on paired seeds — trials to criterion, latency, map error and
//! the read-out's flatness.

use super::mutations::AgentEdit;
use super::plan::ValidationPlan;
use crate::config::{ModelConfig, ModelKind};
use crate::rng::RunId;
use crate::simulation::{build_agent, run_agent, spiking_agent, Shadow};
use crate::stats::mean;
use crate::task::Agent;
use crate::task::{MemoryRecorder, NavigationMap, TrialSummary};
use anyhow::Result;
use rayon::prelude::*;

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
    /// Largest |w| of the run's final weights (rate-model units; NaN when none were recorded):
    /// V4 counts the spiking runs whose weights left the rate runs' range.
    pub max_abs_weight: f64,
}

impl ReadoutTally {
    fn from_recorder(rec: &MemoryRecorder, trials: usize) -> Self {
        let mut t = Self {
            evaluations: vec![0.0; trials],
            undefined: vec![0.0; trials],
            at_baseline: vec![0.0; trials],
            floor_or_ceiling: vec![0.0; trials],
            max_abs_weight: rec
                .final_weights
                .as_ref()
                .map_or(f64::NAN, |w| w.data.iter().fold(0.0, |m: f64, x| m.max(x.abs()))),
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
/// of (`plan.seed`, r): paired seeds. The rate model is `cfg` run as a rate model.
pub fn v4_learning(cfg: &ModelConfig, plan: &ValidationPlan) -> Result<(Vec<LearningRun>, Vec<LearningRun>)> {
    v4_learning_against(cfg, cfg, AgentEdit::default(), plan)
}

/// [`v4_learning`] with the rate model taken from `twin` and the spiking agent seen through
/// `edit` (a mutated spiking model against the rate model it should implement). Each run is
/// what `spikenav run` does with its streams (`simulation::run_agent`), on the global pool.
pub fn v4_learning_against(
    cfg: &ModelConfig,
    twin: &ModelConfig,
    edit: AgentEdit,
    plan: &ValidationPlan,
) -> Result<(Vec<LearningRun>, Vec<LearningRun>)> {
    let with_maps = |c: &ModelConfig, kind: ModelKind| {
        let mut c = c.clone();
        c.model.kind = kind;
        c.recording.map_trials = plan.v5_trials.to_vec();
        c.recording.spike_trials = Vec::new();
        c.recording.spike_all_trials = false;
        c.recording.synapses = None;
        c
    };
    let (rate_cfg, spiking_cfg) = (with_maps(twin, ModelKind::Rate), with_maps(cfg, ModelKind::Spiking));
    let trials = plan.v4_trials;
    let one = |spiking: bool, r: u64| -> Result<LearningRun> {
        let run = RunId::new(plan.seed, r);
        let (c, mut agent): (&ModelConfig, Box<dyn Agent>) = if spiking {
            (&spiking_cfg, Box::new(edit.apply(spiking_agent(&spiking_cfg, run)?)))
        } else {
            (&rate_cfg, build_agent(&rate_cfg, run, Shadow::Off)?)
        };
        let mut rec = MemoryRecorder::new();
        let summary = run_agent(agent.as_mut(), c, run, trials, &mut rec, |_| {})?;
        let map = rec.maps.remove(&None).expect("run_trials records the final map");
        let tally = ReadoutTally::from_recorder(&rec, trials);
        Ok((summary, map, tally))
    };
    let runs = |spiking: bool| (0..plan.v4_seeds).into_par_iter().map(|r| one(spiking, r)).collect::<Result<Vec<_>>>();
    Ok((runs(false)?, runs(true)?))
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

/// Per run: mean latency over trials `lo..=hi` (1-based) divided by the mean optimal latency.
pub fn latency_ratio_per_run(runs: &[LearningRun], lo: usize, hi: usize) -> Vec<f64> {
    runs.iter().map(|r| latency_ratio(std::slice::from_ref(r), lo, hi)).collect()
}

/// Per run: the map error (deg) after `trial` (NaN where it was not recorded).
pub fn map_error_per_run(runs: &[LearningRun], trial: usize) -> Vec<f64> {
    runs.iter().map(|(r, _, _)| r.map_errors_deg.iter().find(|(k, _)| *k == trial).map_or(f64::NAN, |x| x.1)).collect()
}
