//! V3 of SPEC §4: the generalisation-phase activity bump has its centre at a^x and the width
//! σ_AC of the rate model's profile ²r.

mod common;

use spikenav::agent::Agent;
use spikenav::record::NullRecorder;
use spikenav::rng::RunId;
use spikenav::spiking::SpikingAgent;
use std::f64::consts::TAU;

/// Circular mean (rad) and Gaussian width from the resultant length, σ = √(−2 ln R) (rad),
/// of a rate profile over the ring.
fn centre_and_width(rates: &[f64]) -> (f64, f64) {
    let n = rates.len();
    let (mut c, mut s, mut total) = (0.0, 0.0, 0.0);
    for (i, &f) in rates.iter().enumerate() {
        let phi = TAU * i as f64 / n as f64;
        c += f * phi.cos();
        s += f * phi.sin();
        total += f;
    }
    let r = c.hypot(s) / total;
    (s.atan2(c).rem_euclid(TAU), (-2.0 * r.ln()).sqrt())
}

#[test]
fn bump_centre_and_width_match_a_x_and_sigma_ac() {
    let cfg = common::spiking_model(&[]);
    let sigma = cfg.action_cells.sigma_ac_deg.to_radians();
    let mut agent = SpikingAgent::new(&cfg, RunId::new(5, 0));
    agent.set_learning_frozen(true);
    let mut rec = NullRecorder;
    agent.begin_trial(1, false, &mut rec);
    let n = agent.ring().len();
    let mut aligned = vec![0.0; n];
    let cycles = 120;
    let mut worst_centre = 0.0f64;
    for k in 0..cycles {
        // Directions between the cells' preferred ones too.
        let a_x = (k as f64 * 0.37).rem_euclid(TAU);
        agent.evaluate([40.0, 40.0], &mut rec);
        agent.act(a_x, &mut rec);
        let rates = agent.last_bump_rates().to_vec();
        // Align each profile on a_x (nearest cell) and sum.
        let shift = (a_x / TAU * n as f64).round() as usize % n;
        for i in 0..n {
            aligned[(i + n - shift) % n] += rates[i];
        }
        // Each single-cycle centre within a few degrees of a^x.
        let (c, _) = centre_and_width(&rates);
        let err = spikenav::cells::action::circular_distance(c, a_x).to_degrees();
        worst_centre = worst_centre.max(err);
    }
    assert!(worst_centre < 6.0, "single-cycle bump centre off a^x by up to {worst_centre:.1}°");
    let mean: Vec<f64> = aligned.iter().map(|f| f / cycles as f64).collect();
    let (c, w) = centre_and_width(&mean);
    let centre_err = spikenav::cells::action::circular_distance(c, 0.0).to_degrees();
    // Rounding a^x to the nearest cell spreads the aligned profile by Δφ/√12 in quadrature.
    let dphi = TAU / n as f64;
    let width = (w * w - dphi * dphi / 12.0).sqrt();
    eprintln!(
        "bump: centre error {centre_err:.2}°, width {:.2}° vs σ_AC {:.1}°",
        width.to_degrees(),
        sigma.to_degrees()
    );
    assert!(centre_err < 1.5, "mean bump centre off by {centre_err:.2}°");
    assert!(
        (width - sigma).abs() < 0.08 * sigma,
        "bump width {:.1}° vs σ_AC {:.1}°",
        width.to_degrees(),
        sigma.to_degrees()
    );
    // Peak near bump_rate_hz.
    let peak = mean.iter().cloned().fold(0.0, f64::max);
    let want = cfg.spiking.as_ref().unwrap().bump_rate_hz;
    assert!((peak - want).abs() < 0.15 * want, "bump peak {peak:.0} Hz vs {want} Hz");
}
