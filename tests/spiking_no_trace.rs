//! τ_c = 0 ("no trace") in the spiking model: tags do not decay at τ_c = 0, so the agent clears
//! them at the start of every generalisation phase (`SpikingAgent::act`) and a tag holds only
//! the current cycle's pairings — the rate model's α = 0. Without that clearing "no trace"
//! would be an endless trace until the next direct reward.

mod common;

use spikenav::config::{ModelConfig, SynapseMonitorConfig};
use spikenav::rng::RunId;
use spikenav::simulation::{run_model, Shadow};
use spikenav::task::record::{Boundary, SynapseRecord};
use spikenav::task::MemoryRecorder;

/// The tag field Σ_i c_ij of every step of `trials` trials, sampled by the synapse monitors.
fn tag_field(tau_c_ms: f64) -> SynapseRecord {
    let mut cfg: ModelConfig =
        common::spiking_model(&["recording.map_trials=[]", &format!("learning.tau_c_ms={tau_c_ms}")]);
    cfg.recording.synapses =
        Some(SynapseMonitorConfig { pairs: vec![], strongest: 0, tag_field: true, trials: vec![] });
    cfg.validate().unwrap();
    let mut rec = MemoryRecorder::new();
    run_model(&cfg, RunId::new(5, 0), 2, Shadow::Off, &mut rec, |_| {}).expect("run");
    rec.synapses.expect("monitors report")
}

/// Σ_j of the tag field at each sample of `boundary`.
fn totals(m: &SynapseRecord, boundary: Boundary) -> Vec<f64> {
    let field = m.tag_field.as_ref().expect("tag field recorded");
    (0..m.samples())
        .filter(|&k| m.boundary[k] == boundary as u8)
        .map(|k| field[k * m.n_pc..(k + 1) * m.n_pc].iter().sum())
        .collect()
}

#[test]
fn at_tau_c_zero_tags_hold_only_the_current_cycle() {
    let m = tag_field(0.0);
    let (start, end) = (totals(&m, Boundary::GeneralisationStart), totals(&m, Boundary::GeneralisationEnd));
    assert!(start.len() > 50 && start.len() == end.len());
    // Every generalisation phase starts from no tags at all, and each one tags synapses anew.
    assert!(start.iter().all(|&s| s == 0.0), "tags left from an earlier cycle at τ_c = 0");
    assert!(end.iter().all(|&e| e > 0.0), "a bump phase that tagged nothing");
    // The control: with a trace, an unrewarded move leaves its tags to the next cycle, so the
    // check above can see leftover tags.
    let m = tag_field(448.142);
    let leftover = totals(&m, Boundary::GeneralisationStart).iter().filter(|&&s| s > 0.0).count();
    assert!(leftover > 50, "with τ_c = 448 ms only {leftover} cycles started with tags");
}

/// Learning without a trace, 20 seeds × 30 trials (≈10 s on 2 loaded cores): late latency
/// within a bound from the measured spread. Measured, latency / optimal over trials 21–30:
/// 1.40 on these seeds; 1.38–1.48 on five other sets of 20 seeds (100 seeds of an experiment,
/// 0–2 censored trials per set). Without the per-cycle clearing (tags accumulate over the
/// whole trial) 21–56 on the same five sets, 40× overall, with 2–27 censored trials per set.
/// With the calibration computed from the model (η_s 0.5 % above the typed constant's) these
/// seeds give 1.48 and 5 censored trials of 600: the censored bound is 8 (1.3 %), below the
/// broken variant's range.
#[test]
fn spiking_model_learns_without_a_trace() {
    let cfg = common::spiking_model(&["recording.map_trials=[]", "learning.tau_c_ms=0"]);
    let runs = common::trials_of_seeds(&cfg, 1..=20, 30);
    let ratio = common::late_latency_ratio(&runs, 20..30);
    let censored = runs.iter().flatten().filter(|t| t.censored).count();
    eprintln!("τ_c = 0: latency / optimal over trials 21–30 = {ratio:.2}, {censored} censored");
    assert!(ratio <= 1.6, "latency / optimal {ratio:.2} over trials 21–30");
    assert!(censored <= 8, "{censored} censored trials");
}
