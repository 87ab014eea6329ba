//! The judged figures of V1–V6 from the series of a validation, each with its tolerance
//! (`super::tolerances`, where each bound comes from).

use super::bump_fit::{fit_gaussian, profile_shape};
use super::figures::{Figure, ValidationReport};
use super::learning::{latency_ratio, map_error_after, v6_blocks, LearningRun};
use super::plan::ValidationPlan;
use super::tolerances as tol;
use super::ValidationSeries;
use crate::config::ModelConfig;
use crate::stats::{mean, mean_ci, quantile, std_dev};

/// The learning runs of V4–V6 and their trials to criterion per seed.
pub struct Learned<'a> {
    pub rate: &'a [LearningRun],
    pub spiking: &'a [LearningRun],
    pub ttc_rate: &'a [f64],
    pub ttc_spiking: &'a [f64],
}

/// The signed centre (deg) of a profile over offsets from a^x: the direction of its population
/// vector.
pub fn profile_centre_deg(offsets_deg: &[f64], values: &[f64]) -> f64 {
    let (mut x, mut y) = (0.0, 0.0);
    for (d, v) in offsets_deg.iter().zip(values) {
        x += v * d.to_radians().cos();
        y += v * d.to_radians().sin();
    }
    y.atan2(x).to_degrees()
}

/// ²r = exp(−Δ²/2σ_AC²) at `offsets_deg`.
fn gaussian(offsets_deg: &[f64], sigma_deg: f64) -> Vec<f64> {
    offsets_deg.iter().map(|d| (-d * d / (2.0 * sigma_deg * sigma_deg)).exp()).collect()
}

/// A figure judged by its 95 % interval: the interval's ends, each inside `[lo, hi]`.
fn interval(key: &str, label: &str, xs: &[f64], lo: f64, hi: f64) -> [Figure; 3] {
    let (m, h) = mean_ci(xs);
    [
        Figure::report(key, label, m),
        Figure::within(&format!("{key}_ci_lo"), &format!("{label}, 95 % low"), m - h, lo, hi),
        Figure::within(&format!("{key}_ci_hi"), &format!("{label}, 95 % high"), m + h, lo, hi),
    ]
}

/// corr(c, p) / √corr(c, c') per step (steps whose replica correlation is not positive have no
/// ceiling and are left out): its spread is mostly the per-step estimate's own noise.
fn over_ceiling(corr: &[f64], replica: &[f64]) -> Vec<f64> {
    corr.iter().zip(replica).filter(|(_, &q)| q > 0.0).map(|(&c, &q)| c / q.sqrt()).collect()
}

/// mean corr(c, p) / √(mean corr(c, c')): the correlation over its noise ceiling, averaged over
/// steps. A ratio of means, because a mean of per-step ratios is biased upwards where the
/// replica correlation is itself noisy (τ_+ 5 ms: 1.12 after a direct reward against 0.98).
pub fn mean_over_ceiling(corr: &[f64], replica: &[f64]) -> f64 {
    mean(corr) / mean(replica).sqrt()
}

pub fn v1(s: &ValidationSeries) -> Vec<Figure> {
    let v = &s.v1;
    let (tag, trace) = (profile_shape(&v.offset_deg, &v.profile_tag), profile_shape(&v.offset_deg, &v.profile_trace));
    let per_step = over_ceiling(&v.corr, &v.corr_replica);
    vec![
        Figure::report("v1_corr_mean", "V1 tag–trace correlation, mean", mean(&v.corr)),
        Figure::report("v1_corr_p5", "V1 tag–trace correlation, 5th percentile", quantile(&v.corr, 0.05)),
        Figure::report(
            "v1_corr_after_direct_reward",
            "V1 correlation after a direct reward, mean",
            mean(&v.corr_after_direct_reward),
        ),
        Figure::report("v1_replica_corr_mean", "V1 tags vs a replica's (ceiling²), mean", mean(&v.corr_replica)),
        Figure::within(
            "v1_corr_over_ceiling_mean",
            "V1 corr(c, p) / its noise ceiling, mean",
            mean_over_ceiling(&v.corr, &v.corr_replica),
            tol::V1_CORR_OVER_CEILING.0,
            tol::V1_CORR_OVER_CEILING.1,
        ),
        Figure::report(
            "v1_corr_over_ceiling_p5",
            "V1 corr(c, p) / √corr(c, c') per step, 5th pct",
            quantile(&per_step, 0.05),
        ),
        Figure::at_least(
            "v1_corr_over_ceiling_after_direct_reward",
            "V1 corr / ceiling after a direct reward, mean",
            mean_over_ceiling(&v.corr_after_direct_reward, &v.corr_replica_after_direct_reward),
            tol::V1_CORR_OVER_CEILING_AFTER_DIRECT_REWARD,
        ),
        Figure::within(
            "v1_credit_ratio_mean",
            "V1 credit η_s·ΣΔc / η·ΣΔp, mean",
            mean(&v.credit_ratio),
            tol::V1_CREDIT_RATIO.0,
            tol::V1_CREDIT_RATIO.1,
        ),
        Figure::report("v1_credit_ratio_sd", "V1 credit ratio, s.d. over steps", std_dev(&v.credit_ratio)),
        Figure::within(
            "v1_profile_width_ratio",
            "V1 increment profile s.d. / ²r's",
            tag.sd_deg / trace.sd_deg,
            tol::V1_PROFILE_WIDTH_RATIO.0,
            tol::V1_PROFILE_WIDTH_RATIO.1,
        ),
        Figure::within(
            "v1_profile_centre_deg",
            "V1 increment profile centre vs a^x (deg)",
            profile_centre_deg(&v.offset_deg, &v.profile_tag),
            -tol::V1_PROFILE_CENTRE_DEG,
            tol::V1_PROFILE_CENTRE_DEG,
        ),
    ]
}

pub fn v2(s: &ValidationSeries) -> Vec<Figure> {
    let v = &s.v2;
    vec![
        Figure::report("v2_angle_mean_deg", "V2 read-out angle, mean (deg)", mean(&v.angle_deg)),
        Figure::report("v2_angle_p95_deg", "V2 read-out angle, 95th pct (deg)", quantile(&v.angle_deg, 0.95)),
        // Count noise must show: an analytic Σ w r in place of counts reads the same twice.
        Figure::at_least(
            "v2_replica_angle_mean_deg",
            "V2 angle to a replica's read-out, mean (deg)",
            mean(&v.replica_angle_deg),
            tol::V2_REPLICA_ANGLE_MEAN_DEG,
        ),
        Figure::report("v2_gain", "V2 read-out gain along the rate direction", v.gain()),
        Figure::within(
            "v2_bias_ratio",
            "V2 error across v_r / its noise (ratio of squares)",
            v.bias_ratio(),
            tol::V2_BIAS_RATIO.0,
            tol::V2_BIAS_RATIO.1,
        ),
    ]
}

pub fn v3(cfg: &ModelConfig, s: &ValidationSeries) -> Vec<Figure> {
    let sigma_ac = cfg.action_cells.sigma_ac_deg;
    let (sigma, baseline, amplitude) = fit_gaussian(&s.v3_offset_deg, &s.v3_rate_hz);
    let bump = profile_shape(&s.v3_offset_deg, &s.v3_rate_hz);
    let target = profile_shape(&s.v3_offset_deg, &gaussian(&s.v3_offset_deg, sigma_ac));
    let within = |key: &str, label: &str, v: f64, b: tol::Band| Figure::within(key, label, v, b.0, b.1);
    let mut f = vec![
        within("v3_width_ratio", "V3 fitted bump width / σ_AC", sigma / sigma_ac, tol::V3_WIDTH_RATIO),
        Figure::report("v3_fit_baseline_hz", "V3 fit baseline b (Hz)", baseline),
        Figure::report("v3_fit_amplitude_hz", "V3 fit amplitude A (Hz)", amplitude),
        within("v3_sd_ratio", "V3 bump s.d. / ²r's", bump.sd_deg / target.sd_deg, tol::V3_SD_RATIO),
        Figure::report("v3_mass_beyond_60", "V3 bump mass beyond 60°", bump.mass_beyond_60),
        Figure::report("v3_mass_beyond_60_target", "V3 ²r mass beyond 60°", target.mass_beyond_60),
        Figure::at_most(
            "v3_mass_beyond_60_ratio",
            "V3 mass beyond 60°, bump / ²r",
            bump.mass_beyond_60 / target.mass_beyond_60,
            tol::V3_MASS_BEYOND_60_RATIO_MAX,
        ),
        within(
            "v3_half_width_5pct_ratio",
            "V3 half-width at 5 % of peak, bump / ²r",
            bump.half_width_5pct_deg / target.half_width_5pct_deg,
            tol::V3_HALF_WIDTH_5PCT_RATIO,
        ),
        Figure::at_most(
            "v3_centre_err_deg",
            "V3 bump centre error, mean (deg)",
            mean(&s.v3_centre_err_deg),
            tol::V3_CENTRE_ERR_SPACINGS * 360.0 / cfg.action_cells.n_ac as f64,
        ),
    ];
    let reference = s.v3_cue_width_deg.iter().position(|&w| w == cfg_cue_width(cfg)).unwrap_or(1);
    let mut spread: f64 = 0.0;
    for (w, sg) in s.v3_cue_width_deg.iter().zip(&s.v3_cue_sigma_deg) {
        f.push(Figure::report(&format!("v3_cue_{w}_sigma_deg"), &format!("V3 fitted σ with a {w}° cue (deg)"), *sg));
        spread = spread.max((sg / s.v3_cue_sigma_deg[reference] - 1.0).abs());
    }
    f.push(Figure::at_most(
        "v3_cue_width_spread",
        "V3 max |σ(cue)/σ(shipped cue) − 1|",
        spread,
        tol::V3_CUE_WIDTH_SPREAD,
    ));
    f
}

fn cfg_cue_width(cfg: &ModelConfig) -> f64 {
    cfg.spiking.as_ref().map_or(f64::NAN, |s| s.cue_width_deg)
}

/// exp(mean(ln x)); NaN for an empty or non-positive series.
fn geometric_mean(x: &[f64]) -> f64 {
    if x.is_empty() || x.iter().any(|&v| v.is_nan() || v <= 0.0) {
        return f64::NAN;
    }
    (x.iter().map(|v| v.ln()).sum::<f64>() / x.len() as f64).exp()
}

/// The largest final |w| over runs (NaN if any run recorded none).
fn largest_weight(runs: &[LearningRun]) -> f64 {
    runs.iter().map(|r| r.2.max_abs_weight).fold(0.0, |m, w| if w.is_nan() || m.is_nan() { f64::NAN } else { m.max(w) })
}

/// Fraction of runs whose final largest |w| exceeds `bound`: the tail of runs whose learning
/// went unstable (docs/validation.md, "V4's late latency").
fn runs_beyond(runs: &[LearningRun], bound: f64) -> f64 {
    if runs.is_empty() || bound.is_nan() {
        return f64::NAN;
    }
    runs.iter().filter(|r| r.2.max_abs_weight > bound).count() as f64 / runs.len() as f64
}

fn v4_v5(plan: &ValidationPlan, s: &ValidationSeries, l: &Learned) -> Vec<Figure> {
    let quick = plan.v4_seeds < ValidationPlan::full().v4_seeds;
    let map_margin = if quick { tol::V5_MAP_ERR_MARGIN_DEG_QUICK } else { tol::V5_MAP_ERR_MARGIN_DEG_FULL };
    let (m, lm) =
        (tol::v4_margin(tol::V4_TTC_GOAL, plan.v4_seeds), tol::v4_margin(tol::V4_LATENCY_RATIO_GOAL, plan.v4_seeds));
    let mut f = vec![
        Figure::report("v4_trials_to_criterion_rate", "V4 trials to criterion, rate", mean(l.ttc_rate)),
        Figure::report("v4_trials_to_criterion_spiking", "V4 trials to criterion, spiking", mean(l.ttc_spiking)),
    ];
    f.extend(interval("v4_ttc_difference", "V4 trials to criterion, spiking − rate", &s.v4_ttc_difference, -m, m));
    f.push(Figure::report(
        "v4_latency_ratio_rate",
        "V4 latency / optimal, trials 21-30, rate",
        latency_ratio(l.rate, 21, 30),
    ));
    f.push(Figure::report(
        "v4_latency_ratio_spiking",
        "V4 latency / optimal, trials 21-30, spiking",
        latency_ratio(l.spiking, 21, 30),
    ));
    f.extend(interval(
        "v4_latency_spiking_over_rate",
        "V4 latency 21-30, spiking / rate",
        &s.v4_latency_ratio,
        1.0 - lm,
        1.0 + lm,
    ));
    // Reported beside the judged mean of ratios: a mean of per-seed ratios is biased above 1
    // (E[X/Y] > E[X]/E[Y]; 1.022 for the rate model against itself on shuffled seeds), the
    // geometric mean is exactly 1 for a model against itself (docs/validation.md, "V4's late
    // latency: what carries the difference").
    f.push(Figure::report(
        "v4_latency_spiking_over_rate_geomean",
        "V4 latency 21-30, spiking / rate, geometric mean",
        geometric_mean(&s.v4_latency_ratio),
    ));
    f.push(Figure::report(
        "v4_spiking_runs_beyond_rate_weights",
        "V4 spiking runs ending with |w| > 2 × the rate runs' largest",
        runs_beyond(l.spiking, 2.0 * largest_weight(l.rate)),
    ));
    for (k, &trial) in plan.v5_trials.iter().enumerate() {
        let mk = map_margin[k];
        // The last judged trial's keys carry no suffix (the layout's `v5_map_err_rate_deg`).
        let suffix = if k + 1 == plan.v5_trials.len() { String::new() } else { format!("_{trial}") };
        f.push(Figure::report(
            &format!("v5_map_err_rate_deg{suffix}"),
            &format!("V5 map error after {trial}, rate (deg)"),
            map_error_after(l.rate, trial),
        ));
        f.push(Figure::report(
            &format!("v5_map_err_spiking_deg{suffix}"),
            &format!("V5 map error after {trial}, spiking (deg)"),
            map_error_after(l.spiking, trial),
        ));
        f.extend(interval(
            &format!("v5_map_err_difference_deg_{trial}"),
            &format!("V5 map error after {trial}, spiking − rate"),
            &s.v5_map_err_difference[k],
            -mk,
            mk,
        ));
    }
    f
}

fn v6(plan: &ValidationPlan, s: &ValidationSeries, l: &Learned) -> Vec<Figure> {
    let t = plan.v4_trials;
    let all = v6_blocks(l.spiking, t, t)[0];
    let last = s.v6_undefined_spiking.len() - 1;
    vec![
        Figure::report("v6_undefined_rate_first", "V6 undefined a^o, trials 1-5, rate", s.v6_undefined_rate[0]),
        Figure::at_most(
            "v6_undefined_spiking_first",
            "V6 undefined a^o, trials 1-5, spiking",
            s.v6_undefined_spiking[0],
            tol::V6_UNDEFINED,
        ),
        Figure::at_most(
            "v6_undefined_spiking_last",
            &format!("V6 undefined a^o, trials {}-{t}, spiking", s.v6_block_first_trial[last]),
            s.v6_undefined_spiking[last],
            tol::V6_UNDEFINED,
        ),
        Figure::report("v6_at_baseline", "V6 cells at exactly baseline count, spiking", all.2),
        Figure::at_most(
            "v6_floor_or_ceiling",
            "V6 cells at floor or ceiling, spiking",
            all.3,
            tol::V6_FLOOR_OR_CEILING,
        ),
    ]
}

/// Every figure of V1–V6 with its tolerance.
pub fn figures(cfg: &ModelConfig, plan: &ValidationPlan, s: &ValidationSeries, l: &Learned) -> ValidationReport {
    let mut f = v1(s);
    f.extend(v2(s));
    f.extend(v3(cfg, s));
    f.extend(v4_v5(plan, s, l));
    f.extend(v6(plan, s, l));
    ValidationReport::new(f)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Whether V4's two judged intervals pass on the quick plan when its 20 paired seeds give
    /// `ttc` (spiking − rate trials to criterion) and `ratio` (late latency, spiking / rate),
    /// every seed's value that centre ± a small spread.
    fn v4_passes(ttc: f64, ratio: f64) -> (bool, bool) {
        let plan = ValidationPlan::quick();
        let n = plan.v4_seeds as usize;
        let around = |c: f64, d: f64| (0..n).map(|i| c + if i % 2 == 0 { d } else { -d }).collect::<Vec<_>>();
        let s = ValidationSeries {
            v4_ttc_difference: around(ttc, 0.5),
            v4_latency_ratio: around(ratio, 0.005),
            v5_map_err_difference: [vec![0.0; n], vec![0.0; n]],
            ..ValidationSeries::default()
        };
        let l = Learned { rate: &[], spiking: &[], ttc_rate: &[], ttc_spiking: &[] };
        let r = ValidationReport::new(v4_v5(&plan, &s, &l));
        let pass =
            |key: &str| ["_ci_lo", "_ci_hi"].iter().all(|end| r.get(&format!("{key}{end}")).expect(key).passes());
        (pass("v4_ttc_difference"), pass("v4_latency_spiking_over_rate"))
    }

    /// V4's margins are the science's (±3 trials, 1 ± 0.08 on 400 seeds) scaled to the quick
    /// plan's 20 seeds: ±13.42 trials and 1 ± 0.36, written out here. An interval about one
    /// trial (0.06) inside them passes and one as far outside fails, on either side, so margins
    /// doubled or halved (in `v4_margin` or where V4 applies it) fail here.
    /// `tests/validate_mutations.rs`'s δ̂-without-bootstrap row cannot tell: it fails V4 by more
    /// than twice the margin.
    #[test]
    fn v4_judges_by_the_quick_plans_margins() {
        for sign in [1.0, -1.0] {
            assert_eq!(v4_passes(sign * 12.4, 1.0 + sign * 0.30), (true, true), "inside the margins ({sign:+})");
            assert_eq!(v4_passes(sign * 14.4, 1.0 + sign * 0.42), (false, false), "outside the margins ({sign:+})");
        }
    }
}
