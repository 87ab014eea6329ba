//! κ, the expected tag per unit of ²r_i · r_j, is computed analytically from the parameters
//! (`StdpParams::expected_tag_per_unit`); here it is checked against the tags one
//! generalisation phase of the agent actually leaves, for each place-cell mode of the bump
//! phase (`spiking.place_cells_in_generalisation`). η_s = η/κ rests on it.
//!
//! The test's κ is its own, from the configured parameters (τ_c, A_+, τ_+, ρ_max, T_eval, T_gen)
//! and the calibration's measured bump (its post spikes weighted as each pairing weighs them) by
//! the formulas below, not the agent's copy: a wrong η_s, a wrong τ_c or a wrong κ in the agent
//! fails here.

mod common;

use spikenav::config::spiking::PlaceCellsInGeneralisation;
use spikenav::rng::RunId;
use spikenav::spiking::SpikingAgent;
use spikenav::task::Agent;
use spikenav::task::NullRecorder;

/// κ for LTP-only tags from the model file, per ms² (the tags count spikes × trace):
///
/// - place cells spiking in the bump phase (independent of the bump: no current, or zero
///   weights): `ρ_max f_bump A_+ τ_+ τ_c (1 − e^{−T_gen/τ_c}) e^{−delay/τ_c}`;
/// - place cells silent: the pre trace the evaluation left, `ρ_max τ_+ (1 − e^{−T_eval/τ_+})`
///   per unit r_j, decays with τ_+ while the post cell fires at `f_bump ²r_i`:
///   `ρ_max f_bump A_+ τ_+ (1 − e^{−T_eval/τ_+}) e^{−(T_gen + delay)/τ_c} (1 − e^{−q T_gen})/q`,
///   `q = 1/τ_+ − 1/τ_c`.
fn kappa_from_config(cfg: &spikenav::config::ModelConfig, silent: bool, delay_ms: f64) -> f64 {
    let s = cfg.spiking.as_ref().unwrap();
    let (tau_c, t_gen, t_eval, tau_p) =
        (cfg.learning.tau_c_ms, cfg.theta.generalisation_ms, cfg.theta.evaluation_ms, s.tau_plus_ms);
    // The bump's rate as each pairing weighs its post spikes: from the start of the phase by the
    // pre trace's decay e^{−q s} (silent), to its end by the tag's decay (independent trains).
    let cal = spikenav::spiking::calibration::Calibration::from_config(cfg);
    let f_bump = if silent {
        cal.bump().weighted_rate_hz(1.0 / tau_p - 1.0 / tau_c, t_gen)
    } else {
        cal.bump().to_end(1.0 / tau_c, t_gen) / spikenav::spiking::calibration::bump::exp_integral(1.0 / tau_c, t_gen)
            * 1000.0
    };
    let rates = cfg.place_cells.rho_max_hz / 1000.0 * f_bump / 1000.0 * s.a_plus;
    if silent {
        let q = 1.0 / tau_p - 1.0 / tau_c;
        let x0 = tau_p * (1.0 - (-t_eval / tau_p).exp());
        rates * x0 * (-(t_gen + delay_ms) / tau_c).exp() * (1.0 - (-q * t_gen).exp()) / q
    } else {
        rates * tau_p * tau_c * (1.0 - (-t_gen / tau_c).exp()) * (-delay_ms / tau_c).exp()
    }
}

fn is_silent(cfg: &spikenav::config::ModelConfig) -> bool {
    cfg.spiking.as_ref().unwrap().place_cells_in_generalisation == PlaceCellsInGeneralisation::Silent
}

/// Σ tags / Σ κ ²r r over 60 bump phases at one position, with κ the test's own for the model's
/// mode (LTP only) or the agent's (with LTD), or the independent-trains κ when `independent_kappa`.
fn measured_over(overrides: &[&str], independent_kappa: bool) -> f64 {
    let cfg = common::spiking_model(overrides);
    let mut agent = SpikingAgent::new(&cfg, RunId::new(11, 0));
    agent.set_learning_frozen(true);
    let mut rec = NullRecorder;
    let pos = [33.0, 47.0];
    let r = agent.place_cells().rates(pos);
    let ltp_only = cfg.spiking.as_ref().unwrap().a_minus == 0.0;
    let kappa = match (independent_kappa, ltp_only) {
        (true, _) => kappa_from_config(&cfg, false, 0.0),
        (false, true) => kappa_from_config(&cfg, is_silent(&cfg), 0.0),
        (false, false) => agent.kappa(0.0),
    };
    let (mut got, mut want) = (0.0, 0.0);
    for k in 0..60 {
        let a_x = k as f64 * 0.61 % std::f64::consts::TAU;
        agent.begin_trial(1, false, &mut rec); // clears the tags
        agent.evaluate(pos, &mut rec);
        agent.act(a_x, &mut rec);
        let profile = agent.ring().profile(a_x);
        let n_pc = r.len();
        let tags = agent.tags();
        for (i, g) in profile.iter().enumerate() {
            for (j, rj) in r.iter().enumerate() {
                got += tags[i * n_pc + j];
                want += kappa * g * rj;
            }
        }
    }
    got / want
}

const MODES: [&str; 3] = [
    "spiking.place_cells_in_generalisation=silent",
    "spiking.place_cells_in_generalisation=spikes_without_current",
    "spiking.place_cells_in_generalisation=current",
];

/// How far the tags may be from κ in each mode: the bump's profile against `f_bump ²r`
/// (measured 0.99 spiking, 1.01 silent). For the silent mode this holds only because κ weighs
/// the bump's post spikes by the pre trace's decay: with the phase mean rate the tags were
/// 1.11 κ, the early volley meeting the freshest pre trace.
const TOLERANCE: f64 = 0.05;

#[test]
fn analytic_kappa_matches_the_tags_of_a_generalisation_phase_in_every_mode() {
    let ratios: Vec<(&str, f64)> = MODES.iter().map(|m| (*m, measured_over(&[m], false))).collect();
    eprintln!("measured / analytic tag: {ratios:.3?}");
    for (mode, ratio) in ratios {
        assert!((ratio - 1.0).abs() < TOLERANCE, "{mode}: measured tags / κ·²r·r = {ratio:.3}");
    }
}

/// The silent mode's κ is a different integral: the independent-trains κ is ≈ 3× too large for
/// it (the pre trace decays through the bump phase instead of being held by pre spikes).
#[test]
fn silent_place_cells_need_their_own_kappa() {
    let ratio = measured_over(&[MODES[0]], true);
    eprintln!("silent, measured / independent-trains κ: {ratio:.3}");
    assert!(ratio < 0.5, "silent tags / independent κ = {ratio:.3}: the pre trace did not decay through the phase");
}

#[test]
fn analytic_kappa_holds_with_another_tau_c() {
    for (mode, tau_c) in MODES[..2].iter().flat_map(|m| [(m, "100.0"), (m, "1000.0")]) {
        let ratio = measured_over(&[mode, &format!("learning.tau_c_ms={tau_c}")], false);
        eprintln!("{mode}, τ_c {tau_c} ms: measured / analytic tag {ratio:.3}");
        assert!((ratio - 1.0).abs() < TOLERANCE, "{mode}: measured tags / κ·²r·r = {ratio:.3}");
    }
}

#[test]
fn analytic_kappa_holds_with_the_ltd_term_and_another_tau_c() {
    let ratio = measured_over(&[MODES[1], "spiking.a_minus=0.3", "learning.tau_c_ms=1000.0"], false);
    eprintln!("measured / analytic tag with LTD: {ratio:.3}");
    assert!((ratio - 1.0).abs() < 0.1, "measured tags / κ·²r·r = {ratio:.3}");
}

/// η_s = η/κ with the test's own κ, for a pulse right after the bump phase (goal) and one
/// T_eval later (every other move), in the silent and the spiking modes.
#[test]
fn eta_s_is_eta_over_kappa_of_the_configured_parameters() {
    for mode in &MODES[..2] {
        for set in [&[*mode][..], &[*mode, "learning.tau_c_ms=1000.0"][..]] {
            let cfg = common::spiking_model(set);
            let agent = SpikingAgent::new(&cfg, RunId::new(11, 0));
            for delay in [0.0, cfg.theta.evaluation_ms] {
                let want = cfg.learning.eta / kappa_from_config(&cfg, is_silent(&cfg), delay);
                let got = agent.eta_s(delay);
                assert!((got / want - 1.0).abs() < 1e-9, "{set:?}, delay {delay} ms: η_s {got} vs η/κ {want}");
            }
        }
    }
}

/// `eta_from_kappa = false`: the pulses use η itself (the README's "fails, 90× optimal"
/// control), and the default delivers η/κ: both checked on the dopamine the synapses got.
#[test]
fn eta_from_kappa_false_delivers_eta_itself() {
    use spikenav::task::{Agent, NullRecorder, Outcome};
    for (set, scaled) in [(&["spiking.eta_from_kappa=false"][..], false), (&[][..], true)] {
        let cfg = common::spiking_model(set);
        let mut agent = SpikingAgent::new(&cfg, RunId::new(11, 0));
        let mut rec = NullRecorder;
        agent.begin_trial(1, false, &mut rec);
        agent.evaluate([20.0, 20.0], &mut rec);
        agent.act(0.5, &mut rec);
        let moved = Outcome { position: [24.4, 22.4], reward: 0.0, terminal: false, direct_reward: false };
        agent.learn(&moved, &mut rec);
        let eta = cfg.learning.eta;
        let want = if scaled { eta / kappa_from_config(&cfg, is_silent(&cfg), cfg.theta.evaluation_ms) } else { eta };
        let got = agent.last_eta_s();
        assert!((got / want - 1.0).abs() < 1e-9, "{set:?}: delivered η_s {got}, want {want}");
        assert!(scaled || agent.eta_s(0.0) == eta, "{set:?}: η_s at the goal");
    }
}
