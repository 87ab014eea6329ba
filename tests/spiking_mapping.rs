//! The weight mapping (docs/model.md §4 "V2 read-out" in small): rate-model weights loaded into the
//! spiking agent unchanged give nearly the rate model's Q and greedy directions.

mod common;

use spikenav::cells::action::circular_distance;
use spikenav::rate::RateAgent;
use spikenav::rng::RunId;
use spikenav::spiking::SpikingAgent;
use spikenav::task::Agent;
use spikenav::task::MemoryRecorder;
use spikenav::task::{map::sample_points, run_trials, Arena};

#[test]
fn rate_weights_read_out_by_the_spiking_agent_give_the_rate_directions() {
    let rate_cfg = common::rate_model_config(&["recording.map_trials=[]"]);
    let run = RunId::new(3, 0);
    let mut rate = RateAgent::new(&rate_cfg, run);
    let mut rec = MemoryRecorder::new();
    run_trials(&rate_cfg, run, 30, &mut rate, &mut rec, |_| {});

    let cfg = common::spiking_model(&[]);
    let mut spiking = SpikingAgent::new(&cfg, run);
    spiking.set_weights(&rate.weights().data);
    let arena = Arena::new(&cfg.task);
    let pts = sample_points(&arena, cfg.navigation_map.n_per_side);
    let mut errs = Vec::new();
    for p in &pts {
        let (a, b) = (rate.greedy_direction(*p), spiking.greedy_direction(*p));
        if let (Some(a), Some(b)) = (a, b) {
            errs.push(circular_distance(a, b).to_degrees());
        }
    }
    let mean = errs.iter().sum::<f64>() / errs.len() as f64;
    eprintln!(
        "mean angle between rate and spiking read-out of the same weights: {mean:.1}° over {} points",
        errs.len()
    );
    assert!(errs.len() == pts.len());
    assert!(mean < 15.0, "mean angle {mean:.1}°");
    // Spikes are counted, not Q computed: the read-out cannot agree exactly.
    assert!(
        mean > 1.0,
        "mean angle {mean:.2}°: the spiking read-out matches the rate model too well (no count noise?)"
    );
}

/// Q̂ is a noisy estimate made from spike counts: over repeated evaluations of the same place
/// with the same weights its mean follows the rate model's Q and its spread is that of a count
/// of a few spikes — neither zero (an analytic Σ w r in place of the counts) nor many spikes'
/// worth. Measured: Q̂ ≈ 0.88 Q (the synaptic current starts from 0 at each evaluation and
/// takes ~τ_syn of the 50 ms phase to build up), s.d. ≈ 0.9 spikes' worth.
#[test]
fn q_hat_follows_q_with_the_spread_of_count_noise() {
    let rate_cfg = common::rate_model_config(&["recording.map_trials=[]"]);
    let run = RunId::new(3, 0);
    let mut rate = RateAgent::new(&rate_cfg, run);
    run_trials(&rate_cfg, run, 30, &mut rate, &mut MemoryRecorder::new(), |_| {});
    let cfg = common::spiking_model(&["spiking.smooth_q=false"]);
    let mut spiking = SpikingAgent::new(&cfg, run);
    spiking.set_weights(&rate.weights().data);
    spiking.set_learning_frozen(true);
    let pos = [45.0, 40.0];
    let q = rate.q_at(pos);
    let s = cfg.spiking.as_ref().unwrap();
    // One spike's worth of Q at baseline: 1/(g T_eval).
    let one_spike = 1.0 / (s.gain_hz_per_q * cfg.theta.evaluation_ms / 1000.0);
    let reps = 300;
    let n = q.len();
    let (mut sum, mut sq) = (vec![0.0; n], vec![0.0; n]);
    let mut rec = spikenav::task::NullRecorder;
    spiking.begin_trial(1, false, &mut rec);
    for _ in 0..reps {
        spiking.evaluate(pos, &mut rec);
        for (i, &x) in spiking.q_hat().iter().enumerate() {
            sum[i] += x;
            sq[i] += x * x;
        }
    }
    let mean: Vec<f64> = sum.iter().map(|x| x / reps as f64).collect();
    let sd: Vec<f64> = sq.iter().zip(&mean).map(|(s, m)| (s / reps as f64 - m * m).max(0.0).sqrt()).collect();
    let slope = mean.iter().zip(&q).map(|(a, b)| a * b).sum::<f64>() / q.iter().map(|b| b * b).sum::<f64>();
    let corr = spikenav::stats::correlation(&mean, &q);
    let spread = sd.iter().sum::<f64>() / n as f64 / one_spike;
    eprintln!("Q̂ over {reps} evaluations: mean Q̂ = {slope:.3} Q (r = {corr:.3}), s.d. {spread:.2} spikes' worth");
    assert!((0.8..=1.1).contains(&slope) && corr > 0.95, "mean Q̂ = {slope:.3} Q, r = {corr:.3}");
    assert!((0.2..=1.5).contains(&spread), "Q̂ s.d. {spread:.2} spikes' worth: not count noise");
}
