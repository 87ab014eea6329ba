//! Place cells of Brzosko et al. 2017: a square grid from wall to wall (the outer rows and
//! columns lie on the walls), fields λ̄ exp(−‖x − x_i‖²/σ²) (no factor 2), Bernoulli spikes with
//! probability λ·dt per 1 ms step.

use crate::cells::place::field_into;
use crate::config::brzosko::BrzoskoConfig;

/// Which wall a place cell lies on (for the synapse mask of the action neurons).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct OnWalls {
    pub bottom: bool,
    pub top: bool,
    pub right: bool,
    pub left: bool,
}

pub struct GridPlaceCells {
    /// Centres, x varying fastest (index = i_x + n·i_y), rounded to one tenth of the spacing
    /// unit as the original rounds them, so that wall membership is exact.
    pub centres: Vec<[f64; 2]>,
    pub walls: Vec<OnWalls>,
    /// Peak spike probability per step (λ̄·dt).
    peak_per_step: f64,
    sigma2: f64,
    /// This step's spike probabilities (the buffer [`Self::spikes`] fills).
    p: Vec<f64>,
}

impl GridPlaceCells {
    pub fn new(cfg: &BrzoskoConfig) -> Self {
        let (h, s) = (cfg.task.half_side_au, cfg.place_cells.spacing_au);
        let n = (2.0 * h / s).round() as usize + 1;
        // The original: x = −h + k·s, then round(x·10)/10.
        let coord = |k: usize| ((-h + k as f64 * s) * 10.0).round() / 10.0;
        let mut centres = Vec::with_capacity(n * n);
        let mut walls = Vec::with_capacity(n * n);
        for iy in 0..n {
            for ix in 0..n {
                let c = [coord(ix), coord(iy)];
                walls.push(OnWalls { bottom: c[1] == -h, top: c[1] == h, right: c[0] == h, left: c[0] == -h });
                centres.push(c);
            }
        }
        let sigma = cfg.place_cells.sigma_au;
        Self {
            centres,
            walls,
            peak_per_step: cfg.place_cells.peak_rate_hz * 1e-3 * cfg.task.dt_ms,
            sigma2: sigma * sigma,
            p: Vec::with_capacity(n * n),
        }
    }

    pub fn len(&self) -> usize {
        self.centres.len()
    }

    pub fn is_empty(&self) -> bool {
        self.centres.is_empty()
    }

    /// Spike probability per step of every cell at `pos`, written into `out`.
    pub fn rates_into(&self, pos: [f64; 2], out: &mut Vec<f64>) {
        let (peak, sigma2) = (self.peak_per_step, self.sigma2);
        field_into(&self.centres, pos, |d2| peak * (-d2 / sigma2).exp(), out);
    }

    /// Spike probability per step of every cell at `pos`.
    pub fn rates(&self, pos: [f64; 2]) -> Vec<f64> {
        let mut v = Vec::with_capacity(self.len());
        self.rates_into(pos, &mut v);
        v
    }

    /// Spikes of this step at `pos` from one draw per cell (`silent`: probability 0).
    pub fn spikes(&mut self, pos: [f64; 2], silent: bool, draws: &[f64], out: &mut Vec<usize>) {
        let mut p = std::mem::take(&mut self.p);
        if silent {
            p.clear();
            p.resize(self.len(), 0.0);
        } else {
            self.rates_into(pos, &mut p);
        }
        out.clear();
        out.extend(p.iter().zip(draws).enumerate().filter(|(_, (p, u))| *u <= *p).map(|(i, _)| i));
        self.p = p;
    }
}
