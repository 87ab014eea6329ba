//! The weight mapping (SPEC §4 "V2 read-out" in small): rate-model weights loaded into the
//! spiking agent unchanged give nearly the rate model's Q and greedy directions.

mod common;

use spikenav::agent::Agent;
use spikenav::cells::action::circular_distance;
use spikenav::rate::RateAgent;
use spikenav::record::MemoryRecorder;
use spikenav::rng::RunId;
use spikenav::spiking::SpikingAgent;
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
}
