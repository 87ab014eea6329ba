//! Validation of the spiking model against the rate model it implements (docs/model.md §5,
//! V1–V6; every figure and tolerance in docs/validation.md). Each figure is computed from real
//! runs, printed beside its tolerance (`tolerances`, with where each came from) and stored as an
//! attribute of `/validation`, with the curves and per-step series as datasets (layout in
//! `analysis/VALIDATION_LAYOUT.md`). `mutations` holds the broken models it must tell.
//!
//! It reaches the models through their public interface only: the [`crate::task::Agent`]
//! trait, the spiking agent's read-outs (tags, bump rates, frozen weights, η_s) and the rate
//! agent's trace. V2's training runs are an experiment plan run in memory by the experiment
//! engine ([`crate::experiment::run_in_memory`]); V1's shadow pair (`v1_tags`) and V4's
//! learning runs (`learning`) are driven by the trial loop ([`crate::simulation::run_agent`])
//! with the streams of (seed, r), as `spikenav run` does, so that a mutation can change the
//! spiking side alone; every agent comes from the same builder ([`crate::simulation`]).

pub mod figures;
pub mod output;

pub mod bump_fit;
pub mod learning;
pub mod mutations;
pub mod plan;
pub mod report;
pub mod tolerances;
pub mod v1_tags;
pub mod v2_readout;
pub mod v3_bump;

pub use bump_fit::{fit_gaussian, profile_shape, BumpProfile, ProfileShape};
pub use figures::{Figure, ValidationReport};
pub use learning::{latency_ratio, v4_learning, v4_learning_against, v6_blocks, LearningRun, ReadoutTally};
pub use plan::ValidationPlan;
pub use v1_tags::{v1_tags_vs_traces, V1Series};
pub use v2_readout::{v2_readout, V2Series};
pub use v3_bump::{v3_bump, v3_cue_widths};

use crate::config::ModelConfig;
use crate::task::NavigationMap;
use anyhow::Result;
use mutations::AgentEdit;

/// Per-step and per-point series behind the figures (for `--out` and `analysis/compare.py`).
#[derive(Debug, Clone, Default)]
pub struct ValidationSeries {
    /// V1 per step: correlation, trial, credit ratio, and the aligned increment profiles.
    pub v1: V1Series,
    /// The trial after which V5's judged map error is taken.
    pub v5_after_trial: usize,
    pub v2: V2Series,
    /// Mean bump rate (Hz) vs offset from a^x (deg), and the fitted curve.
    pub v3_offset_deg: Vec<f64>,
    pub v3_rate_hz: Vec<f64>,
    pub v3_centre_err_deg: Vec<f64>,
    /// V3: the cue widths (deg) and the fitted bump σ (deg) at each.
    pub v3_cue_width_deg: Vec<f64>,
    pub v3_cue_sigma_deg: Vec<f64>,
    /// seeds × trials, row-major.
    pub v4_latency_rate: Vec<f64>,
    pub v4_latency_spiking: Vec<f64>,
    pub v4_optimal: Vec<f64>,
    pub v4_shape: (usize, usize),
    /// V6 per block of [`figures::CRITERION_WINDOW`] trials: first trial of the block, the
    /// fraction of evaluations with an undefined greedy direction (rate, spiking), and for the
    /// spiking model the mean fraction of cells at exactly the baseline count and at the
    /// read-out's floor or ceiling.
    pub v6_block_first_trial: Vec<f64>,
    pub v6_undefined_rate: Vec<f64>,
    pub v6_undefined_spiking: Vec<f64>,
    pub v6_at_baseline: Vec<f64>,
    pub v6_floor_or_ceiling: Vec<f64>,
    /// V4 per seed: spiking − rate trials to criterion (paired seeds).
    pub v4_ttc_difference: Vec<f64>,
    /// V4 per seed: latency over trials 21–30, spiking / rate.
    pub v4_latency_ratio: Vec<f64>,
    /// The trials after which V5's maps are compared (`plan.v5_trials`).
    pub v5_trials: [usize; 2],
    /// V5 per seed: spiking − rate map error (deg) after each of `v5_trials`.
    pub v5_map_err_difference: [Vec<f64>; 2],
    /// Final maps of replicate 0 of each model.
    pub v5_map_rate: Option<NavigationMap>,
    pub v5_map_spiking: Option<NavigationMap>,
}

/// Run V1–V6 on the spiking model `cfg` against the rate model it implements (its rate twin
/// shares every shared section).
pub fn validate(
    cfg: &ModelConfig,
    plan: &ValidationPlan,
    progress: impl FnMut(&str),
) -> Result<(ValidationReport, ValidationSeries)> {
    validate_against(cfg, cfg, AgentEdit::default(), plan, false, progress)
}

/// [`validate`] with the rate twin taken from `twin` and the spiking agent seen through `edit`:
/// a mutation of [`mutations`] changes the spiking model only, and is measured against the rate
/// model it should still implement. The cheap stages (V2, V3) run first; with `fail_fast` the
/// validation stops after the first stage with a figure outside its tolerance and reports only
/// the figures computed so far (the mutation test's shortcut).
pub fn validate_against(
    cfg: &ModelConfig,
    twin: &ModelConfig,
    edit: AgentEdit,
    plan: &ValidationPlan,
    fail_fast: bool,
    mut progress: impl FnMut(&str),
) -> Result<(ValidationReport, ValidationSeries)> {
    let mut s = ValidationSeries { v5_after_trial: plan.v5_trials[1], v5_trials: plan.v5_trials, ..Default::default() };
    let mut so_far = Vec::new();
    let mut stop = |figures: Vec<Figure>| {
        so_far.extend(figures);
        fail_fast && so_far.iter().any(|f| !f.passes())
    };
    progress("V2 read-out");
    s.v2 = v2_readout(cfg, twin, plan)?;
    if stop(report::v2(&s)) {
        return Ok((ValidationReport::new(so_far), s));
    }
    progress("V3 bump");
    (s.v3_offset_deg, s.v3_rate_hz, s.v3_centre_err_deg) = v3_bump(cfg, plan)?;
    s.v3_cue_width_deg = tolerances::V3_CUE_WIDTHS_DEG.to_vec();
    s.v3_cue_sigma_deg = v3_cue_widths(cfg, plan, &s.v3_cue_width_deg)?;
    if stop(report::v3(cfg, &s)) {
        return Ok((ValidationReport::new(so_far), s));
    }
    progress("V1 tags vs traces");
    s.v1 = v1_tags_vs_traces(cfg, twin, edit, plan)?;
    if stop(report::v1(&s)) {
        return Ok((ValidationReport::new(so_far), s));
    }
    progress("V4/V5 learning");
    let (rate, spiking) = v4_learning_against(cfg, twin, edit, plan)?;
    let t = plan.v4_trials;
    s.v4_shape = (rate.len(), t);
    s.v4_latency_rate = rate.iter().flat_map(|r| r.0.trials.iter().map(|x| x.latency as f64)).collect();
    s.v4_latency_spiking = spiking.iter().flat_map(|r| r.0.trials.iter().map(|x| x.latency as f64)).collect();
    s.v4_optimal = spiking.iter().flat_map(|r| r.0.trials.iter().map(|x| x.optimal_latency as f64)).collect();
    let summaries = |runs: &[LearningRun]| runs.iter().map(|r| r.0.clone()).collect::<Vec<_>>();
    let per_rate = figures::trials_to_criterion_per_run(&summaries(&rate));
    let per_spiking = figures::trials_to_criterion_per_run(&summaries(&spiking));
    // Paired by seed: run r of both models shares the run id, hence the start positions.
    s.v4_ttc_difference = per_spiking.iter().zip(&per_rate).map(|(a, b)| a - b).collect();
    let (lr, ls) = (learning::latency_ratio_per_run(&rate, 21, 30), learning::latency_ratio_per_run(&spiking, 21, 30));
    s.v4_latency_ratio = ls.iter().zip(&lr).map(|(a, b)| a / b).collect();
    for (k, &trial) in plan.v5_trials.iter().enumerate() {
        let (er, es) = (learning::map_error_per_run(&rate, trial), learning::map_error_per_run(&spiking, trial));
        s.v5_map_err_difference[k] = es.iter().zip(&er).map(|(a, b)| a - b).collect();
    }
    progress("V6 read-out flatness");
    let blocks_rate = v6_blocks(&rate, t, figures::CRITERION_WINDOW);
    let blocks_spiking = v6_blocks(&spiking, t, figures::CRITERION_WINDOW);
    s.v6_block_first_trial = blocks_rate.iter().map(|b| b.0).collect();
    s.v6_undefined_rate = blocks_rate.iter().map(|b| b.1).collect();
    s.v6_undefined_spiking = blocks_spiking.iter().map(|b| b.1).collect();
    s.v6_at_baseline = blocks_spiking.iter().map(|b| b.2).collect();
    s.v6_floor_or_ceiling = blocks_spiking.iter().map(|b| b.3).collect();
    let learned = report::Learned { rate: &rate, spiking: &spiking, ttc_rate: &per_rate, ttc_spiking: &per_spiking };
    let report = report::figures(cfg, plan, &s, &learned);
    s.v5_map_rate = rate.first().map(|r| r.1.clone());
    s.v5_map_spiking = spiking.first().map(|r| r.1.clone());
    Ok((report, s))
}
