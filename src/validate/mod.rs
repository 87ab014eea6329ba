//! Validation of the spiking model against the rate model it implements (docs/model.md §4, V1–V5).
//! Each figure is computed from real runs, printed beside its tolerance and stored as an
//! attribute of `/validation`, with the curves and per-step series as datasets (layout in
//! `analysis/VALIDATION_LAYOUT.md`).
//!
//! It reaches the models through their public interface only: the [`crate::task::Agent`] trait, the
//! shadow pair and the spiking agent's read-outs (tags, bump rates, frozen weights). Its
//! sweeps (V1's shadow runs, V2's training runs, V4/V5's learning runs) are experiment plans
//! run in memory by the experiment engine ([`crate::experiment::run_in_memory`]); agents
//! outside a sweep (V2's frozen spiking agents, V3's) come from the same builder
//! ([`crate::simulation`]).

pub mod figures;
pub mod output;

pub mod bump_fit;
pub mod learning;
pub mod plan;
pub mod v1_tags;
pub mod v2_readout;
pub mod v3_bump;

pub use bump_fit::{fit_gaussian, profile_shape, BumpProfile, ProfileShape};
pub use figures::{Figure, ValidationReport};
pub use learning::{latency_ratio, v4_learning, v6_blocks, LearningRun, ReadoutTally};
pub use plan::ValidationPlan;
pub use v1_tags::v1_tags_vs_traces;
pub use v2_readout::v2_readout;
pub use v3_bump::v3_bump;

use crate::config::ModelConfig;
use crate::stats::{mean, quantile};
use crate::task::NavigationMap;
use anyhow::Result;
use learning::map_error_after;

/// Per-step and per-point series behind the figures (for `--out` and `analysis/compare.py`).
#[derive(Debug, Clone, Default)]
pub struct ValidationSeries {
    pub v1_corr: Vec<f64>,
    /// Trial number of each V1 step.
    pub v1_trial: Vec<f64>,
    /// The trial after which V5's judged map error is taken.
    pub v5_after_trial: usize,
    pub v2_angle_deg: Vec<f64>,
    /// Mean bump rate (Hz) vs offset from a^x (deg), and the fitted curve.
    pub v3_offset_deg: Vec<f64>,
    pub v3_rate_hz: Vec<f64>,
    pub v3_centre_err_deg: Vec<f64>,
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
    /// Final maps of replicate 0 of each model.
    pub v5_map_rate: Option<NavigationMap>,
    pub v5_map_spiking: Option<NavigationMap>,
}

/// Run V1–V5 on the spiking model `cfg` (its rate twin shares every shared section).
pub fn validate(
    cfg: &ModelConfig,
    plan: &ValidationPlan,
    mut progress: impl FnMut(&str),
) -> Result<(ValidationReport, ValidationSeries)> {
    let mut s = ValidationSeries::default();
    progress("V1 tags vs traces");
    (s.v1_corr, s.v1_trial) = v1_tags_vs_traces(cfg, plan)?;
    s.v5_after_trial = plan.v5_trials[1];
    progress("V2 read-out");
    s.v2_angle_deg = v2_readout(cfg, plan)?;
    progress("V3 bump");
    let (off, prof, cerr) = v3_bump(cfg, plan)?;
    let (sigma, _, _) = fit_gaussian(&off, &prof);
    s.v3_offset_deg = off;
    s.v3_rate_hz = prof;
    s.v3_centre_err_deg = cerr;
    progress("V4/V5 learning");
    let (rate, spiking) = v4_learning(cfg, plan)?;
    let t = plan.v4_trials;
    s.v4_shape = (rate.len(), t);
    s.v4_latency_rate = rate.iter().flat_map(|r| r.0.trials.iter().map(|x| x.latency as f64)).collect();
    s.v4_latency_spiking = spiking.iter().flat_map(|r| r.0.trials.iter().map(|x| x.latency as f64)).collect();
    s.v4_optimal = spiking.iter().flat_map(|r| r.0.trials.iter().map(|x| x.optimal_latency as f64)).collect();
    let per_rate = figures::trials_to_criterion_per_run(&rate.iter().map(|r| r.0.clone()).collect::<Vec<_>>());
    let per_spiking = figures::trials_to_criterion_per_run(&spiking.iter().map(|r| r.0.clone()).collect::<Vec<_>>());
    let (ttc_rate, ttc_spiking) = (mean(&per_rate), mean(&per_spiking));
    // Paired by seed: run r of both models shares the run id, hence the start positions.
    s.v4_ttc_difference = per_spiking.iter().zip(&per_rate).map(|(a, b)| a - b).collect();
    let (diff, half) = crate::stats::mean_ci(&s.v4_ttc_difference);
    progress("V6 read-out flatness");
    let blocks_rate = v6_blocks(&rate, t, figures::CRITERION_WINDOW);
    let blocks_spiking = v6_blocks(&spiking, t, figures::CRITERION_WINDOW);
    s.v6_block_first_trial = blocks_rate.iter().map(|b| b.0).collect();
    s.v6_undefined_rate = blocks_rate.iter().map(|b| b.1).collect();
    s.v6_undefined_spiking = blocks_spiking.iter().map(|b| b.1).collect();
    s.v6_at_baseline = blocks_spiking.iter().map(|b| b.2).collect();
    s.v6_floor_or_ceiling = blocks_spiking.iter().map(|b| b.3).collect();
    let all = v6_blocks(&spiking, t, t)[0];
    let last = blocks_spiking.len() - 1;
    let [k1, k2] = plan.v5_trials;
    let report = ValidationReport::new(vec![
        Figure::at_least("v1_corr_mean", "V1 tag–trace correlation, mean", mean(&s.v1_corr), 0.9),
        Figure::at_least("v1_corr_p5", "V1 tag–trace correlation, 5th percentile", quantile(&s.v1_corr, 0.05), 0.85),
        // Two-sided: count noise must show (an analytic Σ w r in place of counts gives 0).
        Figure::within("v2_angle_mean_deg", "V2 read-out angle, mean (deg)", mean(&s.v2_angle_deg), 1.0, 10.0),
        Figure::at_most("v2_angle_p95_deg", "V2 read-out angle, 95th pct (deg)", quantile(&s.v2_angle_deg, 0.95), 30.0),
        Figure::within("v3_width_ratio", "V3 bump width / σ_AC", sigma / cfg.action_cells.sigma_ac_deg, 0.75, 1.25),
        Figure::at_most("v3_centre_err_deg", "V3 bump centre error, mean (deg)", mean(&s.v3_centre_err_deg), 5.0),
        Figure::at_most("v4_trials_to_criterion_rate", "V4 trials to criterion, rate", ttc_rate, 15.0),
        Figure::at_most("v4_trials_to_criterion_spiking", "V4 trials to criterion, spiking", ttc_spiking, 15.0),
        Figure::within(
            "v4_criterion_ratio",
            "V4 trials to criterion, spiking / rate",
            ttc_spiking / ttc_rate,
            0.5,
            1.5,
        ),
        Figure::within("v4_ttc_difference", "V4 trials to criterion, spiking − rate", diff, -5.0, 5.0),
        Figure::report("v4_ttc_difference_ci_lo", "V4 spiking − rate, 95 % interval, low", diff - half),
        Figure::report("v4_ttc_difference_ci_hi", "V4 spiking − rate, 95 % interval, high", diff + half),
        Figure::at_most(
            "v4_latency_ratio_rate",
            "V4 latency / optimal, trials 21-30, rate",
            latency_ratio(&rate, 21, 30),
            2.0,
        ),
        Figure::at_most(
            "v4_latency_ratio_spiking",
            "V4 latency / optimal, trials 21-30, spiking",
            latency_ratio(&spiking, 21, 30),
            2.0,
        ),
        Figure::report(
            &format!("v5_map_err_rate_deg_{k1}"),
            &format!("V5 map error after {k1}, rate (deg)"),
            map_error_after(&rate, k1),
        ),
        Figure::report(
            &format!("v5_map_err_spiking_deg_{k1}"),
            &format!("V5 map error after {k1}, spiking (deg)"),
            map_error_after(&spiking, k1),
        ),
        Figure::at_most(
            "v5_map_err_rate_deg",
            &format!("V5 map error after {k2}, rate (deg)"),
            map_error_after(&rate, k2),
            30.0,
        ),
        Figure::at_most(
            "v5_map_err_spiking_deg",
            &format!("V5 map error after {k2}, spiking (deg)"),
            map_error_after(&spiking, k2),
            30.0,
        ),
        Figure::report("v6_undefined_rate_first", "V6 undefined a^o, trials 1-5, rate", s.v6_undefined_rate[0]),
        Figure::at_most(
            "v6_undefined_spiking_first",
            "V6 undefined a^o, trials 1-5, spiking",
            s.v6_undefined_spiking[0],
            0.01,
        ),
        Figure::at_most(
            "v6_undefined_spiking_last",
            &format!("V6 undefined a^o, trials {}-{t}, spiking", s.v6_block_first_trial[last]),
            s.v6_undefined_spiking[last],
            0.01,
        ),
        Figure::report("v6_at_baseline", "V6 cells at exactly baseline count, spiking", all.2),
        Figure::at_most("v6_floor_or_ceiling", "V6 cells at floor or ceiling, spiking", all.3, 0.05),
    ]);
    s.v5_map_rate = rate.first().map(|r| r.1.clone());
    s.v5_map_spiking = spiking.first().map(|r| r.1.clone());
    Ok((report, s))
}
