//! Place cells (docs/model.md §2): Gaussian tuning `r_j = exp(-|x - c_j|² / 2σ_PC²)`.

use crate::config::{PlaceCellConfig, PlaceCellLayout};
use rand::Rng;

/// `field(|x − c_j|²)` for every centre c_j, written into `out`: the one loop over the fields
/// that every model's place cells run. The tuning curve is the model's own (the 2003 model's
/// exp(−d²/2σ²), Brzosko et al.'s λ̄·exp(−d²/σ²) divided as their code divides), passed in
/// whole so that each keeps its arithmetic to the bit.
pub fn field_into(centres: &[[f64; 2]], x: [f64; 2], field: impl Fn(f64) -> f64, out: &mut Vec<f64>) {
    out.clear();
    out.extend(centres.iter().map(|c| {
        let (dx, dy) = (x[0] - c[0], x[1] - c[1]);
        field(dx * dx + dy * dy)
    }));
}

/// A population of place cells with fixed centres (cm).
#[derive(Debug, Clone)]
pub struct PlaceCells {
    centres: Vec<[f64; 2]>,
    sigma_cm: f64,
}

impl PlaceCells {
    /// Build from the model's `[place_cells]`. Random layouts draw their centres from `rng`.
    pub fn new<R: Rng>(cfg: &PlaceCellConfig, arena_cm: f64, rng: &mut R) -> Self {
        let n = cfg.n_per_side;
        let centres = match cfg.layout {
            PlaceCellLayout::Grid => (0..n * n)
                .map(|k| {
                    let (i, j) = (k % n, k / n);
                    [(i as f64 + 0.5) * cfg.spacing_cm, (j as f64 + 0.5) * cfg.spacing_cm]
                })
                .collect(),
            PlaceCellLayout::Random => {
                (0..n * n).map(|_| [rng.gen::<f64>() * arena_cm, rng.gen::<f64>() * arena_cm]).collect()
            }
        };
        Self::from_centres(centres, cfg.sigma_pc_cm)
    }

    pub fn from_centres(centres: Vec<[f64; 2]>, sigma_cm: f64) -> Self {
        Self { centres, sigma_cm }
    }

    pub fn len(&self) -> usize {
        self.centres.len()
    }

    pub fn is_empty(&self) -> bool {
        self.centres.is_empty()
    }

    pub fn centres(&self) -> &[[f64; 2]] {
        &self.centres
    }

    pub fn sigma_cm(&self) -> f64 {
        self.sigma_cm
    }

    /// Normalised rates r_j ∈ (0, 1] at position `x` (cm), written into `out`.
    pub fn rates_into(&self, x: [f64; 2], out: &mut Vec<f64>) {
        let inv = 1.0 / (2.0 * self.sigma_cm * self.sigma_cm);
        field_into(&self.centres, x, |d2| (-d2 * inv).exp(), out);
    }

    /// Normalised rates at `x` as a new vector.
    pub fn rates(&self, x: [f64; 2]) -> Vec<f64> {
        let mut v = Vec::with_capacity(self.len());
        self.rates_into(x, &mut v);
        v
    }
}
