//! The theta gating of the place cells (`spiking.place_cells_in_generalisation = "silent"`):
//! tags come only from the bump's post spikes meeting the pre traces the evaluation phase left,
//! so timing decides which state gets the credit. A causal window (A_+ = 1, A_- = 0) learns;
//! the anti-causal one (A_+ = 0, A_- = −1), which needs a place-cell spike after the post
//! spike, finds none in the plastic phase and learns nothing. With the place cells spiking
//! into the traces (the `spikes_without_current` device) the two learn alike, which is what
//! this test would see if the place cells were not silenced.

mod common;

/// Mean latency over trials 16–20 of seeds 1–8, over the mean optimal latency (steps capped at
/// 300 so that a window that does not learn costs seconds, not minutes).
fn late_latency_ratio(set: &[&str]) -> f64 {
    let base = ["recording.map_trials=[]", "task.max_steps=300", "spiking.place_cells_in_generalisation=silent"];
    let cfg = common::spiking_model(&[&base[..], set].concat());
    common::late_latency_ratio(&common::trials_of_seeds(&cfg, 1..=8, 20), 15..20)
}

#[test]
fn with_silent_place_cells_the_causal_window_learns_and_the_anti_causal_does_not() {
    let causal = late_latency_ratio(&[]);
    // η_s = η (κ is 0 for this window: no pre spike meets the plastic phase).
    let anti = late_latency_ratio(&["spiking.a_plus=0", "spiking.a_minus=-1", "spiking.eta_from_kappa=false"]);
    eprintln!("latency / optimal, trials 16-20: causal {causal:.2}, anti-causal {anti:.2}");
    assert!(causal < 2.0, "causal window: latency {causal:.2} × optimal late");
    assert!(anti > 3.0 * causal, "anti-causal window: latency {anti:.2} × optimal late, causal {causal:.2}");
}
