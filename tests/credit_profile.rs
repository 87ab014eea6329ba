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
    measured_credit_both(overrides, REPEATS).0
}

/// Per-move credit (moves 0…10) from the tags of `repeats` bump phases: unconditioned, and
/// conditioned (both from the same simulation, which is deterministic: RunId 17).
///
/// Conditioned: the credit divided by the pre traces the evaluations actually left over their
/// expectation (`Σ_j x_j` on the state's cells at the end of each evaluation, against
/// `ρ_max τ_+ (1 − e^{−T_eval/τ_+}) Σ_j r_j`): the place cells' Poisson count noise (≈ 12 % per
/// evaluation at τ_+ 20 ms, ≈ 40 % at 5 ms, where only the last few ms count) removed, the
/// bump's side and the calibration left to judge. Unconditioned, the pre side's expectation is
/// judged too.
///
/// The credit of the pairing (s, a^x) is read on the place cells of s: the tags of the place
/// cells within 3 σ_PC of s, per unit of `Σ_i ²r_i · Σ_j r_j` over the same cells. Two states
/// 57 cm apart alternate (each recurs after 400 ms), and the evaluation at s' is 40 cm away, so
/// what the pre traces of earlier evaluations leave in a bump phase (`e^{−(T_gen + T_eval)/τ_+}`
/// of them: 0.7 % at τ_+ 20 ms, 29 % at 80 ms) lands on other place cells: it pairs the current
/// action with earlier states, which the rate twin's trace does not do, and the calibration does
/// not count it (`spiking::calibration::kappa`).
fn measured_credit_both(overrides: &[String], repeats: usize) -> (Vec<f64>, Vec<f64>) {
    let set: Vec<&str> = overrides.iter().map(String::as_str).collect();
    let cfg = common::spiking_model(&set);
    let mut agent = SpikingAgent::new(&cfg, RunId::new(17, 0));
    agent.set_learning_frozen(true);
    let mut rec = NullRecorder;
    let states = [([20.0, 20.0], [20.0, 60.0]), ([60.0, 60.0], [60.0, 20.0])];
    let near = 3.0 * cfg.place_cells.sigma_pc_cm;
    let cells: Vec<Vec<usize>> = states
        .iter()
        .map(|(pos, _)| {
            let c = agent.place_cells().centres();
            (0..c.len()).filter(|&j| (c[j][0] - pos[0]).hypot(c[j][1] - pos[1]) < near).collect()
        })
        .collect();
    let n_pc = agent.place_cells().len();
    let eta_s = agent.eta_s(cfg.theta.evaluation_ms);
    let cycle_ms = cfg.theta.cycle_ms();
    let tau_p = cfg.spiking.as_ref().unwrap().tau_plus_ms;
    let x_per_rate = cfg.place_cells.rho_max_hz / 1000.0 * tau_p * -(-cfg.theta.evaluation_ms / tau_p).exp_m1();
    let (mut tags, mut unit, mut x_got, mut x_want) = (vec![0.0; MOVES], 0.0, 0.0, 0.0);
    for k in 0..repeats {
        let a_x = k as f64 * 0.61 % std::f64::consts::TAU;
        let ((pos, elsewhere), cells) = (states[k % 2], &cells[k % 2]);
        let r = agent.place_cells().rates(pos);
        agent.begin_trial(1, false, &mut rec); // clears the tags
        agent.evaluate(pos, &mut rec);
        x_got += cells.iter().map(|&j| agent.pre_trace(j)).sum::<f64>();
        x_want += x_per_rate * cells.iter().map(|&j| r[j]).sum::<f64>();
        agent.act(a_x, &mut rec);
        let profile = agent.ring().profile(a_x);
        unit += profile.iter().sum::<f64>() * cells.iter().map(|&j| r[j]).sum::<f64>();
        agent.evaluate(elsewhere, &mut rec);
        let pulse_ms = agent.now_ms();
        for (n, sum) in tags.iter_mut().enumerate() {
            let c = agent.tags_at(pulse_ms + n as f64 * cycle_ms);
            *sum += c.chunks(n_pc).map(|row| cells.iter().map(|&j| row[j]).sum::<f64>()).sum::<f64>();
        }
        // A bump phase after every evaluation, as in a run.
        agent.act(0.0, &mut rec);
    }
    let credit = |pre: f64| tags.iter().map(|c| eta_s * c / unit * pre).collect();
    (credit(1.0), credit(x_want / x_got))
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

/// The calibration is computed for the model being run: across the parameters that shape the
/// bump (τ_+, the cue, the ring, N_AC, ρ_max) and the trace (τ_c, the kernel), the credit one
/// dopamine pulse hands out in total is the rate twin's within 2 % (conditioned on the pre
/// traces, see [`measured_credit_both`]; the unconditioned figure is printed beside it). The "frozen" column is the
/// same tags with η_s frozen at the default's calibration (a flat bump at the default's credit
/// rate, `calibration_bump_rate_override_hz`), as earlier revisions froze it in two typed
/// constants: off by up to a factor 2 where the bump differs.
#[test]
fn credit_matches_the_twin_across_the_legitimate_range() {
    let grid: &[&[&str]] = &[
        &[],
        &["spiking.tau_plus_ms=5"],
        &["spiking.tau_plus_ms=80"],
        &["spiking.cue_width_deg=22.5"],
        &["spiking.cue_width_deg=90"],
        &["spiking.ring_excitation_mv=600"],
        &["spiking.ring_excitation_mv=2400"],
        &["spiking.ring_excitation_mv=0", "spiking.ring_inhibition_mv=0"],
        &["action_cells.n_ac=36"],
        &["action_cells.n_ac=144"],
        &["place_cells.rho_max_hz=50"],
        &["place_cells.rho_max_hz=200"],
        &["learning.tau_c_ms=100"],
        &["learning.tau_c_ms=1950"],
        &["learning.tau_c_ms=5000"],
        &["spiking.tag_kernel=rise_decay", "spiking.tau_rise_ms=100"],
        &["spiking.tag_kernel=rise_decay", "learning.tau_c_ms=1950", "spiking.tau_rise_ms=1000"],
        &["spiking.tag_kernel=rise_decay", "learning.tau_c_ms=5000", "spiking.tau_rise_ms=300"],
    ];
    let mut bad = Vec::new();
    // The calibration frozen at the default's (a flat bump at its credit rate: exactly its κ).
    let frozen = spikenav::validate::mutations::frozen_credit_rate_hz(&common::spiking_model(&[]));
    eprintln!("| model | credit / twin, computed | unconditioned | frozen at the default ({frozen:.1} Hz flat) |");
    for set in grid {
        let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
        // One simulation gives both figures (it was run twice, once per figure).
        let ((unconditioned, got), want) = (measured_credit_both(&set, 400), twin_credit(&set));
        let ratio = got.iter().sum::<f64>() / want.iter().sum::<f64>();
        let raw = unconditioned.iter().sum::<f64>() / want.iter().sum::<f64>();
        let cfg = common::spiking_model(&set.iter().map(String::as_str).collect::<Vec<_>>());
        let typed = [set.clone(), vec![format!("spiking.calibration_bump_rate_override_hz={frozen}")]].concat();
        let typed_cfg = common::spiking_model(&typed.iter().map(String::as_str).collect::<Vec<_>>());
        let d = cfg.theta.evaluation_ms;
        let typed_ratio =
            ratio * Calibration::from_config(&typed_cfg).eta_s(d) / Calibration::from_config(&cfg).eta_s(d);
        eprintln!(
            "| {} | {ratio:.3} | {raw:.3} | {typed_ratio:.3} |",
            if set.is_empty() { "default".into() } else { set.join(" ") }
        );
        if !(0.98..=1.02).contains(&ratio) {
            bad.push(format!("{set:?}: {ratio:.3}"));
        }
    }
    assert!(bad.is_empty(), "credit / twin outside 0.98–1.02: {bad:?}");
}

/// V1 judges a rise–decay tag's credit over its lifetime against its rate twin's pairing of
/// the move: 1 for every kernel the calibration matches (the grid above), however long the
/// rise. V1 once took the twin's pairing as p − α·p_before, which is the exponential trace's
/// recursion: a rise–decay twin's p also moves by older pairings through its precursor, and
/// V1 read 1.07 at τ_rise 100 ms and 4.0 at τ_rise 1 s for models this file finds matched.
#[test]
fn v1_credits_a_rise_decay_tag_as_its_twin() {
    use spikenav::validate::{mutations::AgentEdit, plan::ValidationPlan, tolerances, v1_tags::v1_tags_vs_traces};
    let (lo, hi) = tolerances::V1_CREDIT_RATIO;
    let sets: [&[&str]; 2] = [
        &["spiking.tag_kernel=rise_decay", "spiking.tau_rise_ms=100"],
        &["spiking.tag_kernel=rise_decay", "learning.tau_c_ms=1950", "spiking.tau_rise_ms=1000"],
    ];
    for set in sets {
        let cfg = common::spiking_model(set);
        let plan = ValidationPlan { v1_seeds: 2, v1_trials: 10, ..ValidationPlan::quick() };
        let s = v1_tags_vs_traces(&cfg, &cfg, AgentEdit::default(), &plan).unwrap();
        let m = s.credit_ratio.iter().sum::<f64>() / s.credit_ratio.len() as f64;
        assert!((lo..=hi).contains(&m), "{set:?}: V1's credit ratio {m:.3} outside {lo}–{hi}");
    }
}

/// The ring, not the cue, sets how credit spreads over neighbouring actions (the paper,
/// section II: the activity profile imposed by lateral connections generalises in action
/// space): V1's increment profile — the tags' growth per action cell, aligned on a^x, which is
/// what a dopamine pulse turns into weight — has the same s.d. within ±10 % for cue widths
/// 22.5° to 90°, and it moves with the ring's excitation width (σ_r 40° → 48°: 27.4° → 33.2°
/// measured, examples/credit_width.rs). With the earlier ring (J_e 900, J_i 130, σ_r 19°, a
/// 38 mV cue for 10 ms) the profile followed the cue (23.6° / 30.5° / 45.0°) and this fails.
#[test]
fn the_credit_profile_width_follows_the_ring_not_the_cue() {
    use spikenav::validate::{mutations::AgentEdit, plan::ValidationPlan, profile_shape, v1_tags::v1_tags_vs_traces};
    let sd = |set: &[&str]| {
        let cfg = common::spiking_model(set);
        let plan = ValidationPlan { v1_seeds: 2, v1_trials: 10, ..ValidationPlan::quick() };
        let s = v1_tags_vs_traces(&cfg, &cfg, AgentEdit::default(), &plan).unwrap();
        profile_shape(&s.offset_deg, &s.profile_tag).sd_deg
    };
    let shipped = sd(&[]);
    let cues: Vec<(f64, f64)> =
        [22.5, 90.0].iter().map(|w| (*w, sd(&[&format!("spiking.cue_width_deg={w}")]))).collect();
    let narrow_ring = sd(&["spiking.ring_width_deg=40"]);
    let wide_ring = sd(&["spiking.ring_width_deg=48"]);
    eprintln!(
        "credit-profile s.d.: shipped {shipped:.1}°; cues {cues:?}; ring width 40° {narrow_ring:.1}°, 48° {wide_ring:.1}°"
    );
    for (w, s) in &cues {
        assert!(
            (s / shipped - 1.0).abs() <= 0.10,
            "a {w}° cue changes the credit profile's s.d. by more than 10 %: {s:.1}° against {shipped:.1}°"
        );
    }
    assert!(
        narrow_ring < shipped && shipped < wide_ring && wide_ring / narrow_ring > 1.1,
        "the credit profile does not follow the ring's width: σ_r 40° {narrow_ring:.1}°, 44° {shipped:.1}°, 48° {wide_ring:.1}°"
    );
}
