//! V1's noise ceiling (`src/validate/v1_tags.rs`): the tags' correlation with the rate trace,
//! divided by the ceiling a replica of the spiking network sets (√corr(c, c′)), is the same for
//! two models whose spike noise differs — τ_+ 20 ms (shipped) and 5 ms, where each tag sees a
//! quarter of the pre spikes and the raw correlation falls by more than 0.1 — and inside V1's
//! band for both; tags kept across a direct reward (a pairing the rate model never makes) fall
//! below the bound on the steps after the reward. With the replica's spikes equal to the
//! agent's own the ceiling is 1 and the first assertion fails (checked by hand).

mod common;

use common::spiking_model;
use spikenav::stats::mean;
use spikenav::validate::mutations::AgentEdit;
use spikenav::validate::report::mean_over_ceiling;
use spikenav::validate::tolerances as tol;
use spikenav::validate::{v1_tags_vs_traces, V1Series, ValidationPlan};

fn v1(overrides: &[&str], edit: AgentEdit) -> V1Series {
    let cfg = spiking_model(overrides);
    let plan = ValidationPlan { seed: 4242, ..ValidationPlan::quick() };
    v1_tags_vs_traces(&cfg, &cfg, edit, &plan).expect("V1 runs")
}

#[test]
fn the_ceiling_divides_out_the_spike_noise_and_not_a_wrong_pairing() {
    let (lo, hi) = tol::V1_CORR_OVER_CEILING;
    let shipped = v1(&[], AgentEdit::default());
    let short = v1(&["spiking.tau_plus_ms=5"], AgentEdit::default());
    let (raw_a, raw_b) = (mean(&shipped.corr), mean(&short.corr));
    let a = mean_over_ceiling(&shipped.corr, &shipped.corr_replica);
    let b = mean_over_ceiling(&short.corr, &short.corr_replica);
    eprintln!("raw {raw_a:.3} / {raw_b:.3}; over the ceiling {a:.4} / {b:.4}");
    assert!(raw_a - raw_b > 0.1, "τ_+ 5 ms should see more spike noise: raw {raw_a:.3} vs {raw_b:.3}");
    for (name, x) in [("shipped", a), ("τ_+ 5 ms", b)] {
        assert!((lo..=hi).contains(&x), "{name}: corr / ceiling {x:.4} outside [{lo}, {hi}]");
    }
    assert!((a - b).abs() < 0.02, "the ceiling should divide the noise out: {a:.4} vs {b:.4}");

    let kept = v1(&[], AgentEdit { keep_tags_on_direct_reward: true });
    let after = mean_over_ceiling(&kept.corr_after_direct_reward, &kept.corr_replica_after_direct_reward);
    let ok = mean_over_ceiling(&shipped.corr_after_direct_reward, &shipped.corr_replica_after_direct_reward);
    eprintln!("after a direct reward: shipped {ok:.4}, tags kept {after:.4}");
    assert!(ok >= tol::V1_CORR_OVER_CEILING_AFTER_DIRECT_REWARD, "shipped after a direct reward: {ok:.4}");
    assert!(
        after < tol::V1_CORR_OVER_CEILING_AFTER_DIRECT_REWARD,
        "tags kept across a direct reward pass: {after:.4} ≥ {}",
        tol::V1_CORR_OVER_CEILING_AFTER_DIRECT_REWARD
    );
}
