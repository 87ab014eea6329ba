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

    /// Angle of the population vector `atan2(Σ v_i sin φ_i, Σ v_i cos φ_i)` in [0, 2π), or
    /// `None` when the vector is zero (undefined direction).
    pub fn population_vector(&self, values: &[f64]) -> Option<f64> {
        debug_assert_eq!(values.len(), self.n);
        let (mut sx, mut sy) = (0.0, 0.0);
        for ((v, c), s) in values.iter().zip(&self.cos).zip(&self.sin) {
            sx += v * c;
            sy += v * s;
        }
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

    /// Generalisation profile ²r_i = exp(-Δφ_i² / 2σ_AC²) around `phi_x`, into `out`.
    pub fn profile_into(&self, phi_x: f64, out: &mut Vec<f64>) {
        let inv = 1.0 / (2.0 * self.sigma_rad * self.sigma_rad);
        out.clear();
        out.extend((0..self.n).map(|i| {
            let d = circular_distance(self.preferred(i), phi_x);
            (-d * d * inv).exp()
        }));
    }

    pub fn profile(&self, phi_x: f64) -> Vec<f64> {
        let mut v = Vec::with_capacity(self.n);
        self.profile_into(phi_x, &mut v);
        v
    }
}
