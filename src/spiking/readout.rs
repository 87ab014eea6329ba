//! Q̂ read-out (docs/model.md §4): from the action cells' evaluation-phase spike counts back to action
//! values in the rate model's units.
//!
//! The PC→AC weights are stored in rate-model units and scaled to currents so that the mean
//! drive of action cell i is `μ_i = μ_b + m · Q_i`, with μ_b the bias (baseline rate f_b) and
//! `m = g / F'(μ_b)` mV per unit of Q, g the read-out gain in Hz per unit of Q at baseline
//! (F the closed-form f–I curve). The read-out inverts that chain in closed form:
//!
//! `Q̂_i = (F⁻¹(n_i / T_eval) − μ_b) / m`,
//!
//! with the count clamped to [floor, 1/(t_ref + dt)·T_eval] (the inverse is undefined at 0 and at
//! 1/t_ref). Near baseline this is `(rate − f_b)/g`; away from it the inverse undoes the f–I
//! curve's bend. Optionally Q̂ is then smoothed over neighbouring cells with the normalised σ_AC
//! kernel, which averages the count noise of ~2σ_AC/Δφ cells.

use super::lif::LifParams;
use crate::cells::action::circular_distance;
use crate::cells::ActionRing;

#[derive(Debug, Clone)]
pub struct Readout {
    lif: LifParams,
    t_eval_ms: f64,
    /// μ_b: drive that gives the baseline rate (mV).
    baseline_drive_mv: f64,
    /// m: drive per unit of Q (mV).
    mv_per_q: f64,
    gain_hz_per_q: f64,
    floor_hz: f64,
    ceiling_hz: f64,
    /// Row-normalised σ_AC kernel, N_AC × N_AC, when smoothing.
    kernel: Option<Vec<f64>>,
    raw: Vec<f64>,
}

impl Readout {
    pub fn new(
        lif: &LifParams,
        ring: &ActionRing,
        t_eval_ms: f64,
        baseline_rate_hz: f64,
        gain_hz_per_q: f64,
        floor_spikes: f64,
        smooth: bool,
    ) -> Self {
        let baseline_drive_mv = lif.drive_for_rate_mv(baseline_rate_hz);
        let mv_per_q = gain_hz_per_q / lif.rate_slope_hz_per_mv(baseline_drive_mv);
        let kernel = smooth.then(|| {
            let n = ring.len();
            let mut k = vec![0.0; n * n];
            for i in 0..n {
                for j in 0..n {
                    k[i * n + j] = ring.profile_at(circular_distance(ring.preferred(i), ring.preferred(j)));
                }
                let s: f64 = k[i * n..(i + 1) * n].iter().sum();
                k[i * n..(i + 1) * n].iter_mut().for_each(|x| *x /= s);
            }
            k
        });
        Self {
            lif: lif.clone(),
            t_eval_ms,
            baseline_drive_mv,
            mv_per_q,
            gain_hz_per_q,
            floor_hz: floor_spikes / t_eval_ms * 1000.0,
            ceiling_hz: 1000.0 / (lif.t_ref_ms + lif.dt_ms),
            kernel,
            raw: Vec::new(),
        }
    }

    /// μ_b (mV): the bias drive of the evaluation phase.
    pub fn baseline_drive_mv(&self) -> f64 {
        self.baseline_drive_mv
    }

    /// m (mV per unit of Q).
    pub fn mv_per_q(&self) -> f64 {
        self.mv_per_q
    }

    /// g (Hz per unit of Q at baseline).
    pub fn gain_hz_per_q(&self) -> f64 {
        self.gain_hz_per_q
    }

    /// How flat the counts are (V6): the fractions of cells whose count is exactly the
    /// baseline count f_b·T_eval (no information below one spike: such a cell reads Q̂ = 0
    /// exactly) and at the read-out's floor (0 spikes) or ceiling.
    pub fn flatness(&self, counts: &[u32]) -> (f64, f64) {
        let baseline = self.lif.rate_hz(self.baseline_drive_mv) * self.t_eval_ms / 1000.0;
        let ceiling = self.ceiling_hz * self.t_eval_ms / 1000.0;
        let n = counts.len().max(1) as f64;
        let at_base = counts.iter().filter(|&&c| (c as f64 - baseline).abs() < 1e-9).count() as f64;
        let at_edge = counts.iter().filter(|&&c| c == 0 || c as f64 >= ceiling).count() as f64;
        (at_base / n, at_edge / n)
    }

    /// Q̂ from the evaluation-phase counts, into `q_hat`.
    pub fn q_hat(&mut self, counts: &[u32], q_hat: &mut Vec<f64>) {
        self.raw.clear();
        for &n in counts {
            let f = (n as f64 / self.t_eval_ms * 1000.0).clamp(self.floor_hz, self.ceiling_hz);
            self.raw.push((self.lif.drive_for_rate_mv(f) - self.baseline_drive_mv) / self.mv_per_q);
        }
        self.smooth_into(q_hat);
    }

    /// The analytic control (`readout = "analytic"`): `Q_i = Σ_j w_ij r_j` from the row-major
    /// N_AC × N_PC weights and the place-cell rates, smoothed as [`Self::q_hat`] smooths.
    pub fn q_analytic(&mut self, weights: &[f64], r: &[f64], q_hat: &mut Vec<f64>) {
        self.raw.clear();
        self.raw.extend(weights.chunks_exact(r.len()).map(|row| row.iter().zip(r).map(|(w, x)| w * x).sum::<f64>()));
        self.smooth_into(q_hat);
    }

    fn smooth_into(&self, q_hat: &mut Vec<f64>) {
        q_hat.clear();
        match &self.kernel {
            None => q_hat.extend_from_slice(&self.raw),
            Some(k) => {
                let n = self.raw.len();
                q_hat.extend(k.chunks_exact(n).map(|row| row.iter().zip(&self.raw).map(|(a, b)| a * b).sum::<f64>()));
            }
        }
    }
}
