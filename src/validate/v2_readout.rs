//! V2: the read-out — the same rate-trained weights frozen into both models.
//!
//! At every point of the navigation-map grid the rate model reads Q from the weights and the
//! spiking model reads Q̂ from one evaluation phase's spike counts; a second spiking
//! realisation (a replica: the same network, spikes of its own) reads the same weights again.
//! What V2 judges is whether the spiking read-out points where the rate read-out points, up to
//! spike noise. With v the population vector Σ_i Q_i (cos φ_i, sin φ_i) of each read-out and u
//! the unit vector perpendicular to the rate model's v_r (the direction an error of the greedy
//! angle lies in), an unbiased read-out has E[((v_s − v_r)·u)²] = σ² and E[((v_s − v_s')·u)²] =
//! 2σ², so the ratio Σ((v_s − v_r)·u)² / (½ Σ((v_s − v_s')·u)²) is 1 at any noise level σ, and
//! exceeds 1 by the squared bias over σ². A read-out gain off 1 (Q̂ = g Q) moves v_s along v_r,
//! not across it; it is reported apart (the least-squares g along v_r). The angle between the
//! two greedy directions is reported beside them: how large the noise is, which depends on the
//! weights' contrast and the number of cells (that is V4's business), not whether the read-out
//! is right. The replica's angle keeps V2's old "count noise must show" check: an analytic
//! Σ w r in place of counts has none.

use super::plan::{jobs, stage_plan, ValidationPlan};
use crate::cells::action::circular_distance;
use crate::config::{ModelConfig, ModelKind};
use crate::experiment::config::RecordingOptions;
use crate::experiment::run_in_memory;
use crate::rate::action_values;
use crate::simulation::spiking_agent;
use crate::spiking::SpikingAgent;
use crate::task::map::sample_points;
use crate::task::{Agent, Arena};
use anyhow::Result;
use nalgebra::{DMatrix, DVector};

/// V2's series, one entry per map point and seed.
#[derive(Debug, Clone, Default)]
pub struct V2Series {
    /// Angle (deg) between the spiking and the rate greedy direction (90 where either is
    /// undefined).
    pub angle_deg: Vec<f64>,
    /// Angle (deg) between the spiking read-out and its replica's (90 where either is undefined).
    pub replica_angle_deg: Vec<f64>,
    /// Across v_r (Q units): (v_s − v_r)·u and (v_s − v_s')·u, points where v_r ≠ 0.
    pub err_across: Vec<f64>,
    pub replica_err_across: Vec<f64>,
    /// Along v_r: v_s·v̂_r and |v_r| (Q units), the same points.
    pub along: Vec<f64>,
    pub rate_norm: Vec<f64>,
}

impl V2Series {
    /// Σ((v_s − v_r)·u)² / (½ Σ((v_s − v_s')·u)²): 1 for a read-out that points as the rate
    /// read-out does, up to its noise.
    pub fn bias_ratio(&self) -> f64 {
        let sq = |x: &[f64]| x.iter().map(|e| e * e).sum::<f64>();
        sq(&self.err_across) / (0.5 * sq(&self.replica_err_across))
    }

    /// The read-out's gain along the rate direction: Σ (v_s·v̂_r)|v_r| / Σ|v_r|² (1: Q̂ in the
    /// rate model's units).
    pub fn gain(&self) -> f64 {
        let num: f64 = self.along.iter().zip(&self.rate_norm).map(|(a, n)| a * n).sum();
        num / self.rate_norm.iter().map(|n| n * n).sum::<f64>()
    }
}

fn angle_deg(a: Option<f64>, b: Option<f64>) -> f64 {
    match (a, b) {
        (Some(a), Some(b)) => circular_distance(a, b).to_degrees(),
        _ => 90.0,
    }
}

/// V2: the same rate-trained weights frozen into both models (and into a spiking replica) at
/// every point of the navigation-map grid. The training runs are replicates 1000… (streams of
/// their own) of the rate twin `twin`.
pub fn v2_readout(cfg: &ModelConfig, twin: &ModelConfig, plan: &ValidationPlan) -> Result<V2Series> {
    let arena = Arena::new(&cfg.task);
    let points = sample_points(&arena, cfg.navigation_map.n_per_side);
    let stage = stage_plan(
        plan,
        &[("rate", twin, ModelKind::Rate, false)],
        (plan.v2_seeds, plan.v2_training_trials, 1000),
        RecordingOptions::default(),
    )?;
    let per_seed = run_in_memory(&stage, jobs(), |run, out| {
        let rate = out.agent;
        let mut spiking = spiking_agent(cfg, run.run_id)?;
        let mut replica = SpikingAgent::replica(cfg, run.run_id);
        let (n_pc, w) = {
            let w = rate.weights();
            (w.n_pc, w.data.into_owned())
        };
        for s in [&mut spiking, &mut replica] {
            s.set_weights(&w);
            s.set_learning_frozen(true);
        }
        let ring = spiking.ring().clone();
        let w_rate = DMatrix::from_row_slice(ring.len(), n_pc, &w);
        let (mut rates, mut q) = (Vec::new(), DVector::zeros(ring.len()));
        let mut v = V2Series::default();
        for &p in &points {
            // The rate model's read-out at p as `RateAgent::greedy_direction` makes it (the same
            // place cells: the run's layout), kept for its population vector.
            spiking.place_cells().rates_into(p, &mut rates);
            action_values(&w_rate, &rates, &mut q);
            let r = ring.population_vector(q.as_slice());
            let v_r = ring.population_sum(q.as_slice());
            let a = spiking.greedy_direction(p);
            let v_s = ring.population_sum(spiking.map_q_hat());
            let b = replica.greedy_direction(p);
            let v_b = ring.population_sum(replica.map_q_hat());
            v.angle_deg.push(angle_deg(a, r));
            v.replica_angle_deg.push(angle_deg(a, b));
            let norm = v_r.0.hypot(v_r.1);
            if norm > 0.0 {
                let (along, across) = ((v_r.0 / norm, v_r.1 / norm), (-v_r.1 / norm, v_r.0 / norm));
                let dot = |x: (f64, f64), d: (f64, f64)| x.0 * d.0 + x.1 * d.1;
                v.err_across.push(dot(v_s, across));
                v.replica_err_across.push(dot(v_s, across) - dot(v_b, across));
                v.along.push(dot(v_s, along));
                v.rate_norm.push(norm);
            }
        }
        Ok(v)
    })?;
    let mut all = V2Series::default();
    for v in per_seed {
        all.angle_deg.extend(v.angle_deg);
        all.replica_angle_deg.extend(v.replica_angle_deg);
        all.err_across.extend(v.err_across);
        all.replica_err_across.extend(v.replica_err_across);
        all.along.extend(v.along);
        all.rate_norm.extend(v.rate_norm);
    }
    Ok(all)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::{stream, Purpose};
    use rand_distr::{Distribution, Normal};

    /// Read-outs v_s = g v_r + b u + noise (σ per axis) and a replica with its own noise, at
    /// `n` points with v_r along random directions: the ratio estimates 1 + b²/σ², the gain g.
    fn synthetic(bias: f64, gain: f64, sigma: f64, n: usize) -> V2Series {
        let mut rng = stream(11, 0, Purpose::Aux);
        let noise = Normal::new(0.0, sigma).unwrap();
        let mut v = V2Series::default();
        for k in 0..n {
            let (theta, norm) = (k as f64 * 2.399, 1.0 + (k % 5) as f64);
            let (along, across) = ((theta.cos(), theta.sin()), (-theta.sin(), theta.cos()));
            let v_r = (norm * along.0, norm * along.1);
            let mut draw = |b: f64| {
                let (a, c) = (gain * norm + noise.sample(&mut rng), b + noise.sample(&mut rng));
                (a * along.0 + c * across.0, a * along.1 + c * across.1)
            };
            let (v_s, v_b) = (draw(bias), draw(bias));
            let dot = |x: (f64, f64), d: (f64, f64)| x.0 * d.0 + x.1 * d.1;
            v.err_across.push(dot(v_s, across) - dot(v_r, across));
            v.replica_err_across.push(dot(v_s, across) - dot(v_b, across));
            v.along.push(dot(v_s, along));
            v.rate_norm.push(norm);
        }
        v
    }

    #[test]
    fn bias_ratio_is_one_at_any_noise_and_grows_with_a_bias_across_not_a_gain() {
        for sigma in [0.05, 0.3, 1.0] {
            let r = synthetic(0.0, 1.0, sigma, 20_000).bias_ratio();
            assert!((r - 1.0).abs() < 0.05, "unbiased, σ {sigma}: {r}");
        }
        let r = synthetic(0.3, 1.0, 0.3, 20_000).bias_ratio();
        assert!((r - 2.0).abs() < 0.1, "bias = σ: 1 + b²/σ² = 2, got {r}");
        let v = synthetic(0.0, 0.8, 0.3, 20_000);
        assert!((v.bias_ratio() - 1.0).abs() < 0.05, "a gain moves v_s along v_r only: {}", v.bias_ratio());
        assert!((v.gain() - 0.8).abs() < 0.01, "gain {}", v.gain());
    }
}
