//! Small statistics used by tables, experiment summaries and validation: means, quantiles,
//! correlation, Student-t confidence intervals and trials to criterion.

mod criterion;

pub use criterion::{criterion_value, mean_ci, t_quantile, trials_to_criterion, CONFIDENCE};

/// Mean of `x` (NaN for an empty slice).
/// Fewest values a printed confidence interval is given for: with two, the t quantile is 12.7
/// and the "interval" (`942.3 ± 2952.1`) says nothing.
pub const MIN_N_FOR_CI: usize = 3;

/// `n` and `word`, plural after any count but 1: "1 run", "0 runs", "12 runs".
pub fn plural(n: usize, word: &str) -> String {
    if n == 1 {
        format!("1 {word}")
    } else {
        format!("{n} {word}s")
    }
}

/// `mean ± ci` with `decimals` digits, or `mean ± n/a` below [`MIN_N_FOR_CI`] values.
pub fn mean_pm(mean: f64, ci: f64, n: usize, decimals: usize) -> String {
    if n < MIN_N_FOR_CI {
        format!("{mean:.decimals$} ± n/a")
    } else {
        format!("{mean:.decimals$} ± {ci:.decimals$}")
    }
}

pub fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

/// Sample variance (n − 1 in the denominator; 0 for fewer than two values).
pub fn variance(x: &[f64]) -> f64 {
    if x.len() < 2 {
        return 0.0;
    }
    let m = mean(x);
    x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / (x.len() - 1) as f64
}

/// Sample standard deviation (0 for fewer than two values).
pub fn std_dev(x: &[f64]) -> f64 {
    variance(x).sqrt()
}

/// The `q`-quantile (0..=1) by linear interpolation between order statistics, NaNs ignored.
pub fn quantile(x: &[f64], q: f64) -> f64 {
    let mut v: Vec<f64> = x.iter().copied().filter(|a| !a.is_nan()).collect();
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(|a, b| a.total_cmp(b));
    let pos = q.clamp(0.0, 1.0) * (v.len() - 1) as f64;
    let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
    v[lo] + (pos - lo as f64) * (v[hi] - v[lo])
}

/// Pearson correlation of two equally long series (NaN when either is constant).
pub fn correlation(a: &[f64], b: &[f64]) -> f64 {
    let (ma, mb) = (mean(a), mean(b));
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        let (dx, dy) = (x - ma, y - mb);
        sab += dx * dy;
        saa += dx * dx;
        sbb += dy * dy;
    }
    sab / (saa * sbb).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn basic_statistics() {
        let x = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(mean(&x), 2.5);
        assert!((std_dev(&x) - 1.2909944487358056).abs() < 1e-12);
        assert_eq!(quantile(&x, 0.5), 2.5);
        assert_eq!(quantile(&x, 0.0), 1.0);
        assert!((correlation(&x, &[2.0, 4.0, 6.0, 8.0]) - 1.0).abs() < 1e-12);
        assert!((correlation(&x, &[-1.0, -2.0, -3.0, -4.0]) + 1.0).abs() < 1e-12);
    }
}
