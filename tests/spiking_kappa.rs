//! κ, the expected tag per unit of ²r_i · r_j, is computed analytically from the parameters
//! (`StdpParams::expected_tag_per_unit`); here it is checked against the tags one
//! generalisation phase of the agent actually leaves. η_s = η/κ rests on it.

mod common;

use spikenav::agent::Agent;
use spikenav::record::NullRecorder;
use spikenav::rng::RunId;
use spikenav::spiking::SpikingAgent;

fn measured_over_analytic(overrides: &[&str]) -> f64 {
    let cfg = common::spiking_model(overrides);
    let mut agent = SpikingAgent::new(&cfg, RunId::new(11, 0));
    agent.set_learning_frozen(true);
    let mut rec = NullRecorder;
    let pos = [33.0, 47.0];
    let r = agent.place_cells().rates(pos);
    let kappa = agent.kappa(0.0);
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
