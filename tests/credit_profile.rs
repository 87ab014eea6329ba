//! Calibration by credit (docs/model.md §4): the credit one dopamine pulse gives the pairs of the move
//! n back, measured from the tags the network actually leaves, matches the rate twin's trace
//! move by move, for both tag kernels and τ_c from 100 ms to 1950 ms.
//!
//! Measured: a bump phase of the real agent (learning frozen, so weights stay 0; the model's
//! place-cell mode, silent by default), then the evaluation phase at s' (no plasticity there),
//! at whose end the pulse of move 0 comes; the
//! pairs n moves back are n cycles T older, and without new pairs the tags only decay, as the
//! engine carries them on ([`SpikingAgent::tags_at`]). Credit per unit of δ̂ and ²r_i·r_j at move n:
//! `η_s · Σ_ij c_ij(t_n) / Σ_ij ²r_i r_j`, with the agent's own η_s.
//!
//! Expected: the rate twin's trace after one unit of input and n moves without, times η — the
//! paper's `p ← α p + ²r r` for the exponential tag, the second-order trace the calibration
//! gives the twin ([`spikenav::spiking::calibration::Calibration::rate_trace`]) for rise–decay.
//! Taking κ at the instant of the pulse for rise–decay (the pre-calibration η_s) gives 4.4× the
//! credit at τ_c 448 ms and fails here.

mod common;

use nalgebra::DMatrix;
use spikenav::rate::{update_trace, update_trace_rise_decay};
use spikenav::rng::RunId;
use spikenav::spiking::calibration::Calibration;
use spikenav::spiking::SpikingAgent;
use spikenav::task::{Agent, NullRecorder};

const MOVES: usize = 11;
const REPEATS: usize = 200;

/// Per-move credit (moves 0…10) from simulated tags.
fn measured_credit(overrides: &[String]) -> Vec<f64> {
    let set: Vec<&str> = overrides.iter().map(String::as_str).collect();
    let cfg = common::spiking_model(&set);
    let mut agent = SpikingAgent::new(&cfg, RunId::new(17, 0));
    agent.set_learning_frozen(true);
    let mut rec = NullRecorder;
    let (pos, elsewhere) = ([33.0, 47.0], [70.0, 20.0]);
    let r = agent.place_cells().rates(pos);
    let eta_s = agent.eta_s(cfg.theta.evaluation_ms);
    let cycle_ms = cfg.theta.cycle_ms();
    let (mut tags, mut unit) = (vec![0.0; MOVES], 0.0);
    for k in 0..REPEATS {
        let a_x = k as f64 * 0.61 % std::f64::consts::TAU;
        agent.begin_trial(1, false, &mut rec); // clears the tags
        agent.evaluate(pos, &mut rec);
        agent.act(a_x, &mut rec);
        let profile = agent.ring().profile(a_x);
        unit += profile.iter().sum::<f64>() * r.iter().sum::<f64>();
        agent.evaluate(elsewhere, &mut rec);
        let pulse_ms = agent.now_ms();
        for (n, sum) in tags.iter_mut().enumerate() {
            *sum += agent.tags_at(pulse_ms + n as f64 * cycle_ms).iter().sum::<f64>();
        }
        // A bump phase after every evaluation, as in a run: without it the pre traces of the
        // evaluation at s' (×e^{−T_eval/τ_+} = 8 %) reach the next repeat's bump phase, which
        // the silent place cells' tags would credit (measured +9 % total credit).
        agent.act(0.0, &mut rec);
    }
    tags.iter().map(|c| eta_s * c / unit).collect()
}

/// The rate twin's credit η h_n for moves 0…10: its own trace recursion, one unit of input.
fn twin_credit(overrides: &[String]) -> Vec<f64> {
    let set: Vec<&str> = overrides.iter().map(String::as_str).collect();
    let cfg = common::spiking_model(&set);
    let alpha = cfg.learning.alpha(cfg.theta.cycle_ms());
    let rise = Calibration::from_config(&cfg).rate_trace();
    let (mut p, mut e) = (DMatrix::zeros(1, 1), DMatrix::zeros(1, 1));
    (0..MOVES)
        .map(|n| {
            let input = if n == 0 { 1.0 } else { 0.0 };
            match &rise {
                None => update_trace(&mut p, alpha, &[input], &[1.0]),
                Some(t) => update_trace_rise_decay(&mut p, &mut e, t, &[input], &[1.0]),
            }
            cfg.learning.eta * p[(0, 0)]
        })
        .collect()
}

fn check(kernel: &str, tau_c: f64, tau_rise: f64) {
    let mut set = vec![format!("learning.tau_c_ms={tau_c}"), format!("spiking.tag_kernel={kernel}")];
    if kernel == "rise_decay" {
        set.push(format!("spiking.tau_rise_ms={tau_rise}"));
    }
    let (got, want) = (measured_credit(&set), twin_credit(&set));
    let (sg, sw): (f64, f64) = (got.iter().sum(), want.iter().sum());
    let label = format!("{kernel}, τ_c {tau_c} ms");
    eprintln!("{label}: total {sg:.4} vs twin {sw:.4} ({:+.2} %)", 100.0 * (sg / sw - 1.0));
    assert!((sg / sw - 1.0).abs() < 0.02, "{label}: total credit {sg:.4} vs twin {sw:.4}");
    for (n, (g, w)) in got.iter().zip(&want).enumerate() {
        assert!((g / w - 1.0).abs() < 0.05, "{label}, move {n} back: credit {g:.5} vs twin {w:.5}");
    }
}

#[test]
fn exponential_tag_credits_each_move_as_its_rate_twin() {
    for tau_c in [100.0, 448.142, 949.0, 1950.0] {
        check("exponential", tau_c, 0.0);
    }
}

/// τ_rise 300 ms (docs/model.md §8) where τ_c allows it; 30 ms at τ_c 100 ms (τ_rise must stay below τ_c).
#[test]
fn rise_decay_tag_credits_each_move_as_its_rate_twin() {
    for (tau_c, tau_rise) in [(100.0, 30.0), (448.142, 300.0), (949.0, 300.0), (1950.0, 300.0)] {
        check("rise_decay", tau_c, tau_rise);
    }
}
