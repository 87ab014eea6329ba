//! The bump is the action (`spiking.executed_action = "bump"`): after the bump phase the agent
//! moves along the population vector of the bump's spike counts, not along the cued a^x. With
//! the PC→AC current on in the bump phase (`place_cells_in_generalisation = "current"`) the
//! learned drive pulls the bump away from the cue; moving where the bump went makes the tags
//! credit the move that was made, and learning holds where the cued variant breaks down.

mod common;

use spikenav::rng::RunId;
use spikenav::spiking::SpikingAgent;
use spikenav::task::{Agent, NullRecorder};

/// Peak weight of the drive towards π in the capture check (learned weights of a run that broke
/// down reach this order).
const W_PULL: f64 = 0.5;

/// The executed action is a^x for `cued`, and the population vector of the bump phase's rates
/// for `bump`; with weights that drive the action cells at 180° from the cue and the current
/// on, the bump (and so the executed action) is pulled off a^x.
#[test]
fn the_executed_action_is_the_bumps_population_vector() {
    let mut pulled = 0;
    for mode in ["cued", "bump"] {
        let set =
            ["spiking.place_cells_in_generalisation=current".to_string(), format!("spiking.executed_action={mode}")];
        let set: Vec<&str> = set.iter().map(String::as_str).collect();
        let cfg = common::spiking_model(&set);
        let mut agent = SpikingAgent::new(&cfg, RunId::new(4, 0));
        let (n_ac, n_pc) = (agent.ring().len(), agent.place_cells().len());
        // Strong weights onto the action cells preferring ≈ π (the cue goes to 0).
        let w: Vec<f64> = (0..n_ac * n_pc)
            .map(|k| {
                let phi = agent.ring().preferred(k / n_pc);
                W_PULL * (-(phi - std::f64::consts::PI).powi(2) / 0.2).exp()
            })
            .collect();
        agent.set_weights(&w);
        let mut rec = NullRecorder;
        agent.begin_trial(1, false, &mut rec);
        for step in 0..10 {
            agent.evaluate([50.0, 50.0], &mut rec);
            let a = agent.act(0.0, &mut rec);
            let pv = agent.ring().population_vector(agent.last_bump_rates());
            match mode {
                "cued" => assert_eq!(a, 0.0, "step {step}: cued executes a^x"),
                _ => {
                    assert_eq!(Some(a), pv, "step {step}: the bump's population vector");
                    let off = spikenav::cells::action::circular_distance(a, 0.0);
                    eprintln!("step {step}: executed {:.1}°", off.to_degrees());
                    pulled += usize::from(off > 20f64.to_radians());
                }
            }
        }
    }
    assert!(pulled >= 5, "the learned drive pulls the bump off a^x in {pulled}/10 steps");
}

/// Mean latency over trials 21–30 of seeds 1–8 over the optimal latency, current on in the bump
/// phase (steps capped at 400).
fn late_latency_ratio(mode: &str) -> f64 {
    let exec = format!("spiking.executed_action={mode}");
    let cfg = common::spiking_model(&[
        "recording.map_trials=[]",
        "task.max_steps=400",
        "spiking.place_cells_in_generalisation=current",
        // The regime in which this variant was characterised: a cue that competes with the
        // learned drive (the shipped one only selects: with the current on, the learned drive
        // then decides where every bump forms, so the executed action is the greedy one and
        // exploration is lost; measured 6.7 × optimal late) and the earlier read-out gain (at
        // the shipped 200 Hz the learned drive is a third stronger and the claim reverses:
        // bump 15.4 × optimal late, cued 1.49; docs/mechanisms.md).
        "spiking.cue_mv=38",
        "spiking.cue_ms=10",
        "spiking.gain_hz_per_q=150",
        &exec,
    ]);
    common::late_latency_ratio(&common::trials_of_seeds(&cfg, 1..=8, 30), 20..30)
}

#[test]
fn with_the_current_on_moving_where_the_bump_went_keeps_learning() {
    let bump = late_latency_ratio("bump");
    let cued = late_latency_ratio("cued");
    eprintln!("current on, latency / optimal over trials 21-30: bump {bump:.2}, cued {cued:.2}");
    assert!(bump < 1.8, "executed = bump: latency {bump:.2} × optimal late");
    assert!(cued > 1.5 * bump, "executed = cued: latency {cued:.2} × optimal late, bump {bump:.2}");
}
