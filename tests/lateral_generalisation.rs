//! Generalisation in action space comes from the ring's bump (the paper, section II), not from
//! the read-out: with the ring's connections at 0 and a narrow 10° cue, whose brief burst credits
//! only the cells next to a^x (with the same total credit per δ̂: κ is computed from the burst's
//! own spikes), the agent learns measurably worse than with the ring on the same seeds: it is
//! further from the shortest path over trials 11–30. If the
//! read-out spread value across directions (`smooth_q`, which rescues the narrow cue), or if the
//! ring did no work, this test would fail; experiments/lateral.toml is the full-size version
//! (100 paired seeds, each condition at its own tuned η).

mod common;

use spikenav::stats::{mean, mean_ci};

const TRIALS: usize = 30;
/// Paired seeds. At the shipped η the effect is that some seeds learn late or never without the
/// ring (the lateral experiment's selection seeds at η 0.03: 7 of 8 reach the criterion, 12.6
/// trials, against 8 of 8, 9.2, with the ring; an earlier revision's 100 seeds: 65 against 96),
/// so it takes ≈ 40 seeds to see it with a 95 % interval: measured 0.68 [0.21, 1.15] (ring
/// 1.38 × optimal, ring off 2.72 × over trials 11–30).
const SEEDS: std::ops::RangeInclusive<u64> = 1..=40;
/// How far from the shortest path each seed still is over trials 11–30: ln(Σ latency / Σ optimal).
const LATE: std::ops::Range<usize> = 10..30;

fn late_log_ratio_per_seed(set: &[&str]) -> Vec<f64> {
    let base = ["recording.map_trials=[]"];
    let cfg = common::spiking_model(&[&base[..], set].concat());
    common::trials_of_seeds(&cfg, SEEDS, TRIALS)
        .iter()
        .map(|run| {
            let late = &run[LATE];
            let lat: f64 = late.iter().map(|t| t.latency as f64).sum();
            let opt: f64 = late.iter().map(|t| t.optimal_latency as f64).sum();
            (lat / opt).ln()
        })
        .collect()
}

#[test]
fn without_the_ring_a_narrow_cue_learns_worse_than_the_ring_at_the_same_credit() {
    let ring = late_log_ratio_per_seed(&[]);
    let narrow = late_log_ratio_per_seed(&[
        "spiking.ring_excitation_mv=0",
        "spiking.ring_inhibition_mv=0",
        "spiking.cue_width_deg=10",
        // The cue of the ring-off control is a burst (38 mV for 10 ms): the shipped cue only
        // selects (25 mV for 4 ms) and without the ring it would leave a few spikes.
        "spiking.cue_mv=38",
        "spiking.cue_ms=10",
    ]);
    let d: Vec<f64> = narrow.iter().zip(&ring).map(|(a, b)| a - b).collect();
    let (m, h) = mean_ci(&d);
    let geo = |x: &[f64]| mean(x).exp();
    eprintln!(
        "latency / optimal over trials 11-30 (geometric mean over seeds {SEEDS:?}): ring {:.2}, ring off with a 10° cue {:.2}; \
         paired difference of the logs {m:.2} [{:.2}, {:.2}]",
        geo(&ring),
        geo(&narrow),
        m - h,
        m + h
    );
    assert!(
        m - h > 0.0,
        "the ring off with a narrow cue learns no worse than the ring: ln ratio {m:.2} [{:.2}, {:.2}]",
        m - h,
        m + h
    );
}
