//! A bump profile aligned on a^x, its Gaussian fit and its shape (V3, `tests/spiking_bump.rs`,
//! `examples/bump_figures`).

use crate::cells::action::{angle_diff, circular_distance};
use std::f64::consts::TAU;

/// The generalisation bump aligned on a^x, accumulated over phases: rates binned by each cell's
/// offset from a^x (one bin per cell spacing), and the centre error of each phase's population
/// vector (180° where it is undefined). V3, `tests/spiking_bump.rs` and `examples/bump_figures`
/// all measure the bump with it.
#[derive(Debug, Clone)]
pub struct BumpProfile {
    sum: Vec<f64>,
    count: Vec<usize>,
    /// Per phase: |centre − a^x| (deg).
    pub centre_err_deg: Vec<f64>,
}

impl BumpProfile {
    pub fn new(n_ac: usize) -> Self {
        Self { sum: vec![0.0; n_ac], count: vec![0; n_ac], centre_err_deg: Vec::new() }
    }

    fn bin_rad(&self) -> f64 {
        TAU / self.sum.len() as f64
    }

    /// Add one phase's rates (Hz per action cell) around `a_x`; returns the bump's centre.
    pub fn add(&mut self, ring: &crate::cells::ActionRing, rates_hz: &[f64], a_x: f64) -> Option<f64> {
        let centre = ring.population_vector(rates_hz);
        self.centre_err_deg.push(centre.map_or(180.0, |c| circular_distance(c, a_x).to_degrees()));
        let (n, bin) = (self.sum.len(), self.bin_rad());
        for (i, &r) in rates_hz.iter().enumerate() {
            let d = angle_diff(ring.preferred(i), a_x);
            let b = (((d + std::f64::consts::PI) / bin).round() as usize) % n;
            self.sum[b] += r;
            self.count[b] += 1;
        }
        centre
    }

    /// Add another profile's phases (same ring).
    pub fn merge(&mut self, other: &BumpProfile) {
        for (a, b) in self.sum.iter_mut().zip(&other.sum) {
            *a += b;
        }
        for (a, b) in self.count.iter_mut().zip(&other.count) {
            *a += b;
        }
    }

    /// The offset (deg) of each bin from a^x.
    pub fn offsets_deg(&self) -> Vec<f64> {
        let bin = self.bin_rad();
        (0..self.sum.len()).map(|b| (b as f64 * bin - std::f64::consts::PI).to_degrees()).collect()
    }

    /// Mean rate (Hz) per bin.
    pub fn profile(&self) -> Vec<f64> {
        self.sum.iter().zip(&self.count).map(|(s, &c)| if c > 0 { s / c as f64 } else { 0.0 }).collect()
    }
}

/// Fit `b + A·exp(−Δ²/2σ²)` to a profile: grid search over σ (0.1° steps), (b, A) by linear
/// least squares. Returns (σ in deg, centre offset in deg from a moment of the fit residual-free
/// peak, b, A).
pub fn fit_gaussian(offsets_deg: &[f64], rates: &[f64]) -> (f64, f64, f64) {
    let mut best = (f64::INFINITY, f64::NAN, 0.0, 0.0);
    let mut sigma = 2.0;
    while sigma <= 120.0 {
        let g: Vec<f64> = offsets_deg.iter().map(|d| (-d * d / (2.0 * sigma * sigma)).exp()).collect();
        // Normal equations for rates ≈ b + A g.
        let n = g.len() as f64;
        let (sg, sgg) = (g.iter().sum::<f64>(), g.iter().map(|x| x * x).sum::<f64>());
        let (sr, sgr) = (rates.iter().sum::<f64>(), g.iter().zip(rates).map(|(a, b)| a * b).sum::<f64>());
        let det = n * sgg - sg * sg;
        if det.abs() > 1e-12 {
            let a = (n * sgr - sg * sr) / det;
            let b = (sr - a * sg) / n;
            let sse: f64 = g.iter().zip(rates).map(|(gi, ri)| (b + a * gi - ri).powi(2)).sum();
            if sse < best.0 {
                best = (sse, sigma, b, a);
            }
        }
        sigma += 0.1;
    }
    (best.1, best.2, best.3)
}

/// The shape of a profile aligned on a^x, beyond a fitted σ: how a flat-topped bump with compact
/// support differs from the Gaussian ²r.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProfileShape {
    /// Second-moment s.d. of the profile (deg): `√(Σ p Δ² / Σ p)`.
    pub sd_deg: f64,
    /// Fraction of the profile's mass more than 60° from a^x.
    pub mass_beyond_60: f64,
    /// The largest |Δ| (deg) where the profile is ≥ 5 % of its peak.
    pub half_width_5pct_deg: f64,
}

/// [`ProfileShape`] of `rates` at `offsets_deg`.
pub fn profile_shape(offsets_deg: &[f64], rates: &[f64]) -> ProfileShape {
    let total: f64 = rates.iter().sum();
    let peak = rates.iter().cloned().fold(0.0, f64::max);
    let pairs = || offsets_deg.iter().zip(rates);
    ProfileShape {
        sd_deg: (pairs().map(|(d, p)| p * d * d).sum::<f64>() / total).sqrt(),
        mass_beyond_60: pairs().filter(|(d, _)| d.abs() > 60.0).map(|(_, p)| p).sum::<f64>() / total,
        half_width_5pct_deg: pairs().filter(|(_, &p)| p >= 0.05 * peak).map(|(d, _)| d.abs()).fold(0.0, f64::max),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// V3's fit recovers a Gaussian with a known non-zero baseline: σ, b and A. Fitted without its
    /// baseline (b forced to 0), the same profile reads ≈ 10 % wider and fails here.
    #[test]
    fn fit_recovers_width_baseline_and_amplitude() {
        let offsets: Vec<f64> = (0..72).map(|k| -180.0 + 5.0 * k as f64).collect();
        for (sigma, b, a) in [(30.0, 12.0, 150.0), (22.0, 4.0, 200.0), (45.0, 20.0, 90.0)] {
            let rates: Vec<f64> = offsets.iter().map(|d| b + a * (-d * d / (2.0 * sigma * sigma)).exp()).collect();
            let (s, fb, fa) = fit_gaussian(&offsets, &rates);
            assert!((s - sigma).abs() < 0.11, "σ {s} vs {sigma}");
            assert!((fb - b).abs() < 0.05 * b, "baseline {fb} vs {b}");
            assert!((fa - a).abs() < 0.01 * a, "amplitude {fa} vs {a}");
        }
    }
}
