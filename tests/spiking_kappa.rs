//! κ, the expected tag per unit of ²r_i · r_j, is computed analytically from the parameters
//! (`StdpParams::expected_tag_per_unit`); here it is checked against the tags one
//! generalisation phase of the agent actually leaves. η_s = η/κ rests on it.
//!
//! The test's κ is its own, from the configured parameters (τ_c, A_+, τ_+, ρ_max, the bump
//! rate, T_gen) by the formula of SPEC §4, not the agent's copy: a wrong η_s, a wrong τ_c or a
//! wrong κ in the agent fails here.

mod common;

use spikenav::rng::RunId;
use spikenav::spiking::SpikingAgent;
use spikenav::task::Agent;
use spikenav::task::NullRecorder;

/// κ for LTP-only tags from the model file: `ρ_max f_bump A_+ τ_+ τ_c (1 − e^{−T_gen/τ_c})
/// e^{−delay/τ_c}` (per ms², as the tags count spikes × trace).
fn kappa_from_config(cfg: &spikenav::config::ModelConfig, delay_ms: f64) -> f64 {
    let s = cfg.spiking.as_ref().unwrap();
    let (tau_c, t_gen) = (cfg.learning.tau_c_ms, cfg.theta.generalisation_ms);
    let window = tau_c * (1.0 - (-t_gen / tau_c).exp()) * (-delay_ms / tau_c).exp();
    cfg.place_cells.rho_max_hz / 1000.0 * s.bump_rate_hz / 1000.0 * s.a_plus * s.tau_plus_ms * window
}

fn measured_over_analytic(overrides: &[&str]) -> f64 {
    let cfg = common::spiking_model(overrides);
    let mut agent = SpikingAgent::new(&cfg, RunId::new(11, 0));
    agent.set_learning_frozen(true);
    let mut rec = NullRecorder;
    let pos = [33.0, 47.0];
    let r = agent.place_cells().rates(pos);
    let ltp_only = cfg.spiking.as_ref().unwrap().a_minus == 0.0;
    let kappa = if ltp_only { kappa_from_config(&cfg, 0.0) } else { agent.kappa(0.0) };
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

#[test]
fn analytic_kappa_matches_the_tags_of_a_generalisation_phase() {
    let ratio = measured_over_analytic(&[]);
    eprintln!("measured / analytic tag: {ratio:.3}");
    assert!((ratio - 1.0).abs() < 0.05, "measured tags / κ·²r·r = {ratio:.3}");
}

#[test]
fn analytic_kappa_holds_with_the_ltd_term_and_another_tau_c() {
    let ratio = measured_over_analytic(&["spiking.a_minus=0.3", "learning.tau_c_ms=1000.0"]);
    eprintln!("measured / analytic tag with LTD: {ratio:.3}");
    assert!((ratio - 1.0).abs() < 0.1, "measured tags / κ·²r·r = {ratio:.3}");
}

/// η_s = η/κ with the test's own κ, for a pulse right after the bump phase (goal) and one
/// T_eval later (every other move).
#[test]
fn eta_s_is_eta_over_kappa_of_the_configured_parameters() {
    for set in [&[][..], &["learning.tau_c_ms=1000.0"][..]] {
        let cfg = common::spiking_model(set);
        let agent = SpikingAgent::new(&cfg, RunId::new(11, 0));
        for delay in [0.0, cfg.theta.evaluation_ms] {
            let want = cfg.learning.eta / kappa_from_config(&cfg, delay);
            let got = agent.eta_s(delay);
            assert!((got / want - 1.0).abs() < 1e-9, "{set:?}, delay {delay} ms: η_s {got} vs η/κ {want}");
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
        let want = if scaled { eta / kappa_from_config(&cfg, cfg.theta.evaluation_ms) } else { eta };
        let got = agent.last_eta_s();
        assert!((got / want - 1.0).abs() < 1e-9, "{set:?}: delivered η_s {got}, want {want}");
        assert!(scaled || agent.eta_s(0.0) == eta, "{set:?}: η_s at the goal");
    }
}
