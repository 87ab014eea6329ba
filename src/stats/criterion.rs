//! The few statistics a summary needs: means with Student-t confidence intervals (replicates
//! are few, so the normal approximation would be too narrow) and trials to criterion.

/// Confidence level of every interval in tables and summaries.
pub const CONFIDENCE: f64 = 0.95;

/// Mean and half-width of the `CONFIDENCE` interval of the mean (t distribution, n − 1
/// degrees of freedom). The half-width is NaN for fewer than two values.
pub fn mean_ci(xs: &[f64]) -> (f64, f64) {
    let n = xs.len();
    if n == 0 {
        return (f64::NAN, f64::NAN);
    }
    let m = super::mean(xs);
    if n < 2 {
        return (m, f64::NAN);
    }
    let t = t_quantile(0.5 + CONFIDENCE / 2.0, (n - 1) as f64);
    (m, t * (super::variance(xs) / n as f64).sqrt())
}

/// Trials to criterion (1-based): the first trial k such that every window of `window`
/// trials starting at k or later has mean latency ≤ `factor` × its mean optimal latency.
/// `None` when the last window fails or there are fewer trials than `window`.
pub fn trials_to_criterion(latency: &[f64], optimal: &[f64], window: usize, factor: f64) -> Option<usize> {
    let n = latency.len();
    if window == 0 || n < window {
        return None;
    }
    let ok = |j: usize| {
        let lat: f64 = latency[j..j + window].iter().sum();
        let opt: f64 = optimal[j..j + window].iter().sum();
        lat <= factor * opt
    };
    let mut first = None;
    for j in (0..=n - window).rev() {
        if ok(j) {
            first = Some(j + 1);
        } else {
            break;
        }
    }
    first
}

/// Trials to criterion as a number to average: the trial where it was reached, or, for a run
/// of `trials` trials that never reached it, `trials + 1` (experiment summaries and V4 both
/// count it so).
pub fn criterion_value(reached: Option<usize>, trials: usize) -> f64 {
    reached.map_or((trials + 1) as f64, |k| k as f64)
}

/// Quantile of Student's t distribution with `df` degrees of freedom, by bisection on the
/// exact CDF (regularised incomplete beta function).
pub fn t_quantile(p: f64, df: f64) -> f64 {
    if p == 0.5 {
        return 0.0;
    }
    let (target, sign) = if p > 0.5 { (p, 1.0) } else { (1.0 - p, -1.0) };
    let (mut lo, mut hi) = (0.0, 1.0);
    while t_cdf(hi, df) < target {
        hi *= 2.0;
    }
    const BISECTIONS: usize = 200;
    for _ in 0..BISECTIONS {
        let mid = 0.5 * (lo + hi);
        if t_cdf(mid, df) < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    sign * 0.5 * (lo + hi)
}

/// CDF of Student's t at t ≥ 0.
fn t_cdf(t: f64, df: f64) -> f64 {
    let x = df / (df + t * t);
    1.0 - 0.5 * reg_inc_beta(df / 2.0, 0.5, x)
}

/// Regularised incomplete beta I_x(a, b) (continued fraction, Numerical Recipes §6.4).
fn reg_inc_beta(a: f64, b: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let ln_front = ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln();
    if x < (a + 1.0) / (a + b + 2.0) {
        ln_front.exp() * beta_cf(a, b, x) / a
    } else {
        1.0 - ln_front.exp() * beta_cf(b, a, 1.0 - x) / b
    }
}

fn beta_cf(a: f64, b: f64, x: f64) -> f64 {
    const MAX_ITER: usize = 300;
    const EPS: f64 = 1e-15;
    const TINY: f64 = 1e-300;
    let (qab, qap, qam) = (a + b, a + 1.0, a - 1.0);
    let mut c = 1.0;
    let mut d = 1.0 - qab * x / qap;
    if d.abs() < TINY {
        d = TINY;
    }
    d = 1.0 / d;
    let mut h = d;
    for m in 1..=MAX_ITER {
        let m = m as f64;
        let m2 = 2.0 * m;
        let aa = m * (b - m) * x / ((qam + m2) * (a + m2));
        d = 1.0 + aa * d;
        d = if d.abs() < TINY { TINY } else { d };
        c = 1.0 + aa / c;
        c = if c.abs() < TINY { TINY } else { c };
        d = 1.0 / d;
        h *= d * c;
        let aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
        d = 1.0 + aa * d;
        d = if d.abs() < TINY { TINY } else { d };
        c = 1.0 + aa / c;
        c = if c.abs() < TINY { TINY } else { c };
        d = 1.0 / d;
        let del = d * c;
        h *= del;
        if (del - 1.0).abs() < EPS {
            break;
        }
    }
    h
}

/// ln Γ(x) for x > 0 (Lanczos, g = 7, n = 9).
fn ln_gamma(x: f64) -> f64 {
    const G: f64 = 7.0;
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = C[0];
    let t = x + G + 0.5;
    for (i, c) in C.iter().enumerate().skip(1) {
        a += c / (x + i as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn t_quantiles_match_tables() {
        // Two-sided 95 % critical values from any t table.
        for (df, t) in [(1.0, 12.706), (2.0, 4.303), (4.0, 2.776), (19.0, 2.093), (1000.0, 1.962)] {
            assert!((t_quantile(0.975, df) - t).abs() < 1e-3, "df {df}: {}", t_quantile(0.975, df));
        }
    }

    #[test]
    fn criterion_is_the_start_of_the_last_good_stretch() {
        let opt = [10.0; 8];
        let lat = [100.0, 15.0, 15.0, 100.0, 15.0, 15.0, 15.0, 15.0];
        assert_eq!(trials_to_criterion(&lat, &opt, 2, 2.0), Some(5));
        assert_eq!(trials_to_criterion(&lat[..4], &opt[..4], 2, 2.0), None);
        assert_eq!(trials_to_criterion(&lat[..1], &opt[..1], 2, 2.0), None);
    }
}
