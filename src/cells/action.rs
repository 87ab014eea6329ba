//! Action-cell geometry (paper II.A): preferred directions φ_i = 2πi/N_AC, the population
//! vector, circular distance, linear interpolation of Q at a continuous angle and the Gaussian
//! generalisation profile ²r_i = exp(-Δφ_i² / 2σ_AC²).

use std::f64::consts::{PI, TAU};

/// Wrap an angle into [0, 2π).
pub fn wrap_angle(phi: f64) -> f64 {
    let w = phi.rem_euclid(TAU);
    if w >= TAU {
        0.0
    } else {
        w
    }
}

/// Signed circular difference a − b in (−π, π].
pub fn angle_diff(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(TAU);
    if d > PI {
        d - TAU
    } else {
        d
    }
}

/// Unsigned circular distance |a − b| in [0, π].
pub fn circular_distance(a: f64, b: f64) -> f64 {
    angle_diff(a, b).abs()
}

/// The ring of N_AC action cells.
#[derive(Debug, Clone)]
pub struct ActionRing {
    n: usize,
    sigma_rad: f64,
    cos: Vec<f64>,
    sin: Vec<f64>,
}

impl ActionRing {
    pub fn new(n_ac: usize, sigma_ac_deg: f64) -> Self {
        let phis: Vec<f64> = (0..n_ac).map(|i| TAU * i as f64 / n_ac as f64).collect();
        Self {
            n: n_ac,
            sigma_rad: sigma_ac_deg.to_radians(),
            cos: phis.iter().map(|p| p.cos()).collect(),
            sin: phis.iter().map(|p| p.sin()).collect(),
        }
    }

    pub fn len(&self) -> usize {
        self.n
    }

    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// σ_AC (rad).
    pub fn sigma_rad(&self) -> f64 {
        self.sigma_rad
    }

    /// Preferred direction φ_i = 2πi/N_AC.
    pub fn preferred(&self, i: usize) -> f64 {
        TAU * i as f64 / self.n as f64
    }

    /// Σ_i v_i (cos φ_i, sin φ_i): the population vector itself, whose angle
    /// [`ActionRing::population_vector`] reads.
    pub fn population_sum(&self, values: &[f64]) -> (f64, f64) {
        debug_assert_eq!(values.len(), self.n);
        let (mut sx, mut sy) = (0.0, 0.0);
        for ((v, c), s) in values.iter().zip(&self.cos).zip(&self.sin) {
            sx += v * c;
            sy += v * s;
        }
        (sx, sy)
    }

    /// Angle of the population vector `atan2(Σ v_i sin φ_i, Σ v_i cos φ_i)` in [0, 2π), or
    /// `None` when the vector is zero (undefined direction).
    pub fn population_vector(&self, values: &[f64]) -> Option<f64> {
        let (sx, sy) = self.population_sum(values);
        let norm: f64 = values.iter().map(|v| v.abs()).sum();
        // Relative threshold: the vector is zero up to rounding of its terms.
        if sx.hypot(sy) <= 1e-12 * norm || (sx == 0.0 && sy == 0.0) {
            None
        } else {
            Some(wrap_angle(sy.atan2(sx)))
        }
    }

    /// Q at a continuous angle: linear interpolation between the two neighbouring cells.
    pub fn interpolate(&self, values: &[f64], phi: f64) -> f64 {
        let pos = wrap_angle(phi) / TAU * self.n as f64;
        let i = (pos.floor() as usize) % self.n;
        let frac = pos - pos.floor();
        let j = (i + 1) % self.n;
        (1.0 - frac) * values[i] + frac * values[j]
    }

    /// The generalisation profile at circular distance `d` (rad): exp(−d² / 2σ_AC²). The one
    /// home of the σ_AC Gaussian; the profile ²r and the read-out's smoothing kernel use it.
    pub fn profile_at(&self, d: f64) -> f64 {
        let inv = 1.0 / (2.0 * self.sigma_rad * self.sigma_rad);
        (-d * d * inv).exp()
    }

    /// Generalisation profile ²r_i = exp(-Δφ_i² / 2σ_AC²) around `phi_x`, into `out`.
    pub fn profile_into(&self, phi_x: f64, out: &mut Vec<f64>) {
        out.clear();
        out.extend((0..self.n).map(|i| self.profile_at(circular_distance(self.preferred(i), phi_x))));
    }

    pub fn profile(&self, phi_x: f64) -> Vec<f64> {
        let mut v = Vec::with_capacity(self.n);
        self.profile_into(phi_x, &mut v);
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn population_vector_recovers_a_known_angle() {
        let ring = ActionRing::new(72, 30.0);
        for deg in [0.0, 3.7, 91.0, 181.5, 359.0] {
            let phi = f64::to_radians(deg);
            // A Gaussian bump of values around phi, plus a constant offset that cancels out.
            let v: Vec<f64> = ring.profile(phi).iter().map(|g| 2.0 * g + 0.3).collect();
            let got = ring.population_vector(&v).unwrap();
            assert!(circular_distance(got, phi) < 1e-9, "{deg}°: got {}°", got.to_degrees());
        }
        assert_eq!(ring.population_vector(&[0.0; 72]), None);
        assert_eq!(ring.population_vector(&[1.0; 72]), None, "a flat profile has no direction");
    }

    #[test]
    fn circular_distance_and_wrap_at_the_seam() {
        assert!((circular_distance(0.1, TAU - 0.1) - 0.2).abs() < 1e-12);
        assert!((angle_diff(0.1, TAU - 0.1) - 0.2).abs() < 1e-12);
        assert!((angle_diff(TAU - 0.1, 0.1) + 0.2).abs() < 1e-12);
        assert!((circular_distance(0.0, PI) - PI).abs() < 1e-12);
        assert!(wrap_angle(-0.5) > 0.0 && (wrap_angle(-0.5) - (TAU - 0.5)).abs() < 1e-12);
        assert_eq!(wrap_angle(TAU), 0.0);
    }

    #[test]
    fn interpolation_is_linear_between_neighbours_and_wraps() {
        let ring = ActionRing::new(4, 30.0); // cells at 0°, 90°, 180°, 270°
        let q = [1.0, 3.0, 5.0, 7.0];
        assert!((ring.interpolate(&q, f64::to_radians(45.0)) - 2.0).abs() < 1e-12);
        assert!((ring.interpolate(&q, f64::to_radians(90.0)) - 3.0).abs() < 1e-12);
        // Between the last cell (270°, 7) and the first (360° = 0°, 1).
        assert!((ring.interpolate(&q, f64::to_radians(315.0)) - 4.0).abs() < 1e-12);
        assert!((ring.interpolate(&q, f64::to_radians(-45.0)) - 4.0).abs() < 1e-12);
    }

    #[test]
    fn profile_is_gaussian_in_circular_distance() {
        let ring = ActionRing::new(72, 30.0);
        let p = ring.profile(f64::to_radians(2.5)); // between cell 0 (0°) and cell 1 (5°)
        assert!((p[0] - p[1]).abs() < 1e-12);
        // Cell 71 (355°) is 7.5° away across the seam.
        let expect = (-(7.5f64.to_radians()).powi(2) / (2.0 * 30f64.to_radians().powi(2))).exp();
        assert!((p[71] - expect).abs() < 1e-12);
    }
}
