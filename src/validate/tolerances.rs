//! Every judged figure's tolerance, and where it came from (the measurements are in
//! `docs/validation.md`, "How the tolerances were set").
//!
//! The shipped model (`models/spiking.toml`, place cells silent in the bump phase) was validated
//! with the quick plan on six base seeds (`spikenav validate --quick --seed S`, S = 1…5 and 2003; `analysis/validation_spread.py`
//! gives mean m and s.d. s of each figure over them). The rule, the same for every figure:
//! - a figure with a target (1 for a ratio to the rate model or to ²r, 0 for a centre):
//!   the band from the target to the shipped value, widened on both sides by 3·s_eff:
//!   `[min(target, m) − 3 s_eff, max(target, m) + 3 s_eff]`, rounded outward, so "as close to the rate model as
//!   the shipped model, within its seed-to-seed spread" passes and a value beyond, on either
//!   side, fails (two-sided: a value past the target by more than the spread is a shortcut);
//! - a one-sided figure: m ∓ 3·s_eff;
//! - s_eff = max(s, the figure's resolution): 0.01 for a ratio or a correlation, 0.5° for an
//!   angle, one 5° bin for the half-width at 5 % (a measured s of 0 from six seeds is not a
//!   spread the next model change will keep);
//! - V4/V5 (paired differences judged by their 95 % interval): the margin M is the largest
//!   |interval end| over the seeds' mean ± 3 s of that end; the full plan (5× the seeds) from
//!   the quick plan's, its half-width and its seed-to-seed s scaled by √(20/100).
//!
//! V1's correlations and V2's read-out are judged against their noise ceilings (a replica of
//! the spiking network on the same moves or weights), so that they hold wherever the spike
//! noise differs (τ_+, place-cell rates, τ_c, N_AC); V6 keeps its tolerances (issue 19).

/// A two-sided band `[lo, hi]`.
pub type Band = (f64, f64);

/// V1, tag–trace correlation over its noise ceiling, mean corr(c, p) / √(mean corr(c, c'))
/// (target 1; the six seeds: 0.9870, s 0.0006; after a direct reward 0.9784, s 0.008): the
/// mean over steps two-sided, the mean after a direct reward at least. The raw correlation and
/// the per-step ratio's 5th percentile are reported, not judged: their level is set by the
/// spike noise (fewer pre spikes per τ_+ lower them), which the ceiling divides out of the
/// means.
pub const V1_CORR_OVER_CEILING: Band = (0.95, 1.03);
pub const V1_CORR_OVER_CEILING_AFTER_DIRECT_REWARD: f64 = 0.94;
/// V1, credit ratio η_s·ΣΔc / (η·ΣΔp), mean over steps (target 1).
pub const V1_CREDIT_RATIO: Band = (0.97, 1.04);
/// V1, s.d. of the tag increment's action-cell profile / that of ²r (target 1).
pub const V1_PROFILE_WIDTH_RATIO: Band = (0.97, 1.05);
/// V1, |centre| of the aligned tag-increment profile (deg; target 0).
pub const V1_PROFILE_CENTRE_DEG: f64 = 1.6;

/// V2: the spiking read-out's error across the rate direction over its own noise (ratio of
/// squares, target 1: the six seeds 0.9635, s 0.1514, the sampling error of 5 seeds × 78
/// points), and the noise shows (the angle to a replica's read-out, at least V2's old 1°: an
/// analytic read-out reads the same twice, 0°). The angle to the rate read-out is reported,
/// not judged: its size is the noise, set by the weights' contrast and the cell count.
pub const V2_BIAS_RATIO: Band = (0.50, 1.46);
pub const V2_REPLICA_ANGLE_MEAN_DEG: f64 = 1.0;

/// V3's bands were re-derived by the rule of docs/validation.md for the ring that sets its own
/// width (issue 29): its bump is flat-topped with compact support, so a Gaussian fit reads it
/// wider (1.22 σ_AC) and its tails are thinner than ²r's, while its second moment is ²r's.
/// V3, fitted σ / σ_AC (target 1).
pub const V3_WIDTH_RATIO: Band = (0.97, 1.26);
/// V3, second-moment s.d. of the bump / that of ²r (target 1).
pub const V3_SD_RATIO: Band = (0.97, 1.04);
/// V3, mass beyond 60° / that of ²r, at most (a Gaussian imposed on the cells has 1; the
/// flat-topped bump a quarter: shipped 0.2476, s 0.0057, + 1 + 3·0.01). Judged on the upper side
/// only: the tails' share follows the bump's flanks, which legitimate cues and cell counts
/// shape (cue 22.5° 0.190, N_AC 144 0.188, cue 90° 0.349), while a bump that is too narrow or
/// has lost its tails (ring J_e × 0.5: 0.000) fails the s.d. ratio and the half-width at 5 %.
pub const V3_MASS_BEYOND_60_RATIO_MAX: f64 = 1.03;
/// V3, half-width at 5 % of the peak / that of ²r (target 1; shipped 60° against 70°, one bin
/// either side).
pub const V3_HALF_WIDTH_5PCT_RATIO: Band = (0.78, 1.08);
/// V3, mean bump centre error, in units of the action cells' spacing 360°/N_AC (the
/// resolution of a population vector over N_AC cells; the shipped 72 cells: 0.78 × 5° = 3.9°,
/// from m = 2.34° + 3 × 0.5°).
pub const V3_CENTRE_ERR_SPACINGS: f64 = 0.78;
/// V3, the cue widths the bump is measured at, and the largest |σ(cue)/σ(shipped cue) − 1|:
/// the project's ±10 % for "the ring, not the cue, sets the width" (the shipped ring: 0.011).
pub const V3_CUE_WIDTHS_DEG: [f64; 3] = [22.5, 45.0, 90.0];
pub const V3_CUE_WIDTH_SPREAD: f64 = 0.10;

/// V4 is an equivalence test whose margins come from the science, not from the shipped model's
/// spread (docs/model.md §4, V4): on [`V4_GOAL_SEEDS`] paired seeds, the paired spiking − rate
/// difference in trials to criterion has its 95 % interval inside ±[`V4_TTC_GOAL`] (≈ 25 % of
/// the rate model's ≈ 11 trials) and the late latency ratio inside 1 ± [`V4_LATENCY_RATIO_GOAL`].
pub const V4_TTC_GOAL: f64 = 3.0;
pub const V4_LATENCY_RATIO_GOAL: f64 = 0.08;
pub const V4_GOAL_SEEDS: u64 = 400;

/// A V4 goal for a plan of `seeds` paired seeds: the interval of an equivalent model is
/// ∝ 1/√seeds wide, so a plan with fewer seeds gets the goal scaled by √(400/seeds) (the quick
/// plan's 20 seeds: ±13.4 trials, 1 ± 0.36), the same test at its own resolution; never tighter
/// than the goal.
pub fn v4_margin(goal: f64, seeds: u64) -> f64 {
    // Rounded up to 0.01, so that the band prints as it is judged.
    (goal * (V4_GOAL_SEEDS as f64 / seeds as f64).sqrt().max(1.0) * 100.0).ceil() / 100.0
}

/// V5, paired spiking − rate map error (deg) after 10 and after 50 trials: the 95 % interval
/// inside ±margin.
pub const V5_MAP_ERR_MARGIN_DEG_FULL: [f64; 2] = [11.0, 7.0];
pub const V5_MAP_ERR_MARGIN_DEG_QUICK: [f64; 2] = [18.0, 13.0];

/// V6 (unchanged): undefined a^o fraction and read-out at floor or ceiling, at most.
pub const V6_UNDEFINED: f64 = 0.01;
pub const V6_FLOOR_OR_CEILING: f64 = 0.05;
