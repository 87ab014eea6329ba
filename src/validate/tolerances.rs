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
//! V2 and V6 keep their tolerances (issue 19: well posed).

/// A two-sided band `[lo, hi]`.
pub type Band = (f64, f64);

/// V1, tag–trace correlation: mean over steps, 5th percentile (at least).
pub const V1_CORR_MEAN: f64 = 0.85;
pub const V1_CORR_P5: f64 = 0.78;
/// V1, mean tag–trace correlation on the steps after a direct reward (at least).
pub const V1_CORR_AFTER_DIRECT_REWARD: f64 = 0.76;
/// V1, credit ratio η_s·ΣΔc / (η·ΣΔp), mean over steps (target 1).
pub const V1_CREDIT_RATIO: Band = (0.97, 1.04);
/// V1, s.d. of the tag increment's action-cell profile / that of ²r (target 1).
pub const V1_PROFILE_WIDTH_RATIO: Band = (0.97, 1.05);
/// V1, |centre| of the aligned tag-increment profile (deg; target 0).
pub const V1_PROFILE_CENTRE_DEG: f64 = 1.6;

/// V2 (unchanged): mean angle two-sided (an analytic read-out gives 0), 95th percentile.
pub const V2_ANGLE_MEAN_DEG: Band = (1.0, 10.0);
pub const V2_ANGLE_P95_DEG: f64 = 30.0;

/// V3's bands were re-derived by the rule of docs/validation.md for the ring that sets its own
/// width (issue 29): its bump is flat-topped with compact support, so a Gaussian fit reads it
/// wider (1.22 σ_AC) and its tails are thinner than ²r's, while its second moment is ²r's.
/// V3, fitted σ / σ_AC (target 1).
pub const V3_WIDTH_RATIO: Band = (0.97, 1.26);
/// V3, second-moment s.d. of the bump / that of ²r (target 1).
pub const V3_SD_RATIO: Band = (0.97, 1.04);
/// V3, mass beyond 60° / that of ²r (target 1; the flat-topped bump has a quarter of it).
pub const V3_MASS_BEYOND_60_RATIO: Band = (0.21, 1.03);
/// V3, half-width at 5 % of the peak / that of ²r (target 1; shipped 60° against 70°, one bin
/// either side).
pub const V3_HALF_WIDTH_5PCT_RATIO: Band = (0.78, 1.08);
/// V3, mean bump centre error (deg).
pub const V3_CENTRE_ERR_DEG: f64 = 3.9;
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
