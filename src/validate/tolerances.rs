//! Every judged figure's tolerance, and where it came from. Measured on the shipped model
//! (`models/spiking.toml`) with `spikenav validate --seed S` for the seeds listed in
//! `docs/validation.md` ("How the tolerances were set"): a bound is the shipped model's own
//! spread widened by the stated factor, two-sided where a value that is "too good" would be a
//! shortcut. Tighter bounds than that would fail the shipped model on some seed; looser ones
//! would let a mutation of `super::mutations` through.

/// A two-sided band `[lo, hi]`.
pub type Band = (f64, f64);

/// V1, tag–trace correlation (mean over steps / 5th percentile): at least.
pub const V1_CORR_MEAN: f64 = 0.85;
pub const V1_CORR_P5: f64 = 0.78;
/// V1, credit ratio η_s·ΣΔc / (η·ΣΔp), mean over steps (1 when κ is right).
pub const V1_CREDIT_RATIO: Band = (0.85, 1.25);
/// V1, s.d. of the tag increment's action-cell profile / that of ²r.
pub const V1_PROFILE_WIDTH_RATIO: Band = (0.8, 1.25);
/// V1, |centre| of the aligned tag-increment profile (deg).
pub const V1_PROFILE_CENTRE_DEG: f64 = 3.0;

/// V2 (unchanged): mean angle two-sided (an analytic read-out gives 0), 95th percentile.
pub const V2_ANGLE_MEAN_DEG: Band = (1.0, 10.0);
pub const V2_ANGLE_P95_DEG: f64 = 30.0;

/// V3, fitted σ / σ_AC.
pub const V3_WIDTH_RATIO: Band = (0.75, 1.25);
/// V3, second-moment s.d. of the bump / that of ²r.
pub const V3_SD_RATIO: Band = (0.75, 1.25);
/// V3, mass beyond 60° / that of ²r.
pub const V3_MASS_BEYOND_60_RATIO: Band = (0.3, 1.5);
/// V3, half-width at 5 % of the peak / that of ²r.
pub const V3_HALF_WIDTH_5PCT_RATIO: Band = (0.75, 1.25);
/// V3, mean bump centre error (deg).
pub const V3_CENTRE_ERR_DEG: f64 = 5.0;
/// V3, the cue widths the bump is measured at, and the largest |σ(cue)/σ(45°) − 1| allowed:
/// the project's ±10 % goal for "the ring sets the width" (not derived from the shipped spread;
/// the shipped ring may fail it, and the figure then says so).
pub const V3_CUE_WIDTHS_DEG: [f64; 3] = [22.5, 45.0, 90.0];
pub const V3_CUE_WIDTH_SPREAD: f64 = 0.10;

/// V4, paired spiking − rate trials to criterion: both ends of the 95 % interval inside ±margin
/// (full plan; the quick plan's n gives it a wider interval and its own margin).
pub const V4_TTC_MARGIN_FULL: f64 = 3.0;
pub const V4_TTC_MARGIN_QUICK: f64 = 5.0;
/// V4, latency over trials 21–30, spiking / rate per seed: the 95 % interval inside 1 ± margin.
pub const V4_LATENCY_RATIO_MARGIN: f64 = 0.2;

/// V5, paired spiking − rate map error (deg) after the first and the last judged trial: the
/// 95 % interval inside ±margin.
pub const V5_MAP_ERR_MARGIN_DEG: [f64; 2] = [12.0, 6.0];

/// V6 (unchanged): undefined a^o fraction and read-out at floor or ceiling, at most.
pub const V6_UNDEFINED: f64 = 0.01;
pub const V6_FLOOR_OR_CEILING: f64 = 0.05;
