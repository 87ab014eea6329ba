//! The shipped read-out does not generalise across actions (issue 29): Q̂_i is read from action
//! cell i's own count, as the rate model's Q_i is its own sum, so the only route by which value
//! spreads to neighbouring directions is the bump of the generalisation phase. `smooth_q`, a
//! control, spreads it with the σ_AC kernel; this test also checks that the control does, so
//! that it cannot pass by reading nothing.

mod common;

use spikenav::rng::RunId;
use spikenav::spiking::build::SpikingParts;

/// Q̂ of the shipped model's read-out for baseline counts with `extra` spikes added to cell `k`.
fn q_hat(overrides: &[&str], k: usize, extra: u32) -> Vec<f64> {
    let cfg = common::spiking_model(overrides);
    let mut parts = SpikingParts::new(&cfg, RunId::new(1, 0));
    let s = cfg.spiking.as_ref().unwrap();
    let base = (s.baseline_rate_hz * cfg.theta.evaluation_ms / 1000.0).round() as u32;
    let mut counts = vec![base; cfg.action_cells.n_ac];
    counts[k] += extra;
    let mut q = Vec::new();
    parts.readout.q_hat(&counts, &mut q);
    q
}

#[test]
fn the_default_read_out_gives_each_direction_its_own_count_only() {
    let (k, n) = (10, 72);
    let flat = q_hat(&[], k, 0);
    let bumped = q_hat(&[], k, 4);
    assert_eq!(flat.len(), n);
    assert!(bumped[k] > flat[k] + 0.1, "cell {k}'s own Q̂ rises with its count: {} → {}", flat[k], bumped[k]);
    let moved: Vec<usize> = (0..n).filter(|&i| i != k && bumped[i] != flat[i]).collect();
    assert!(
        moved.is_empty(),
        "4 extra spikes in cell {k} changed Q̂ of cells {moved:?}: the read-out spreads value across directions"
    );

    // The control: smoothing moves the neighbours (one σ_AC = 6 cells away, by ≈ e^{-1/2} of the
    // centre's change), so a read-out that smoothed would fail above.
    let flat_s = q_hat(&["spiking.smooth_q=true"], k, 0);
    let bumped_s = q_hat(&["spiking.smooth_q=true"], k, 4);
    let (d0, d6) = (bumped_s[k] - flat_s[k], bumped_s[k + 6] - flat_s[k + 6]);
    assert!(
        d0 > 0.0 && (d6 / d0 - (-0.5f64).exp()).abs() < 0.05,
        "smooth_q: neighbour change {d6} against the centre's {d0}"
    );
}
