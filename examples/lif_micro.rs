//! Micro-benchmark of one LIF population step (development aid).
use spikenav::spiking::lif::{LifParams, LifPopulation};
use std::time::Instant;
fn main() {
    let p = LifParams {
        dt_ms: 0.1,
        tau_m_ms: 20.0,
        tau_syn_ms: 5.0,
        v_rest_mv: -70.0,
        v_threshold_mv: -50.0,
        v_reset_mv: -60.0,
        t_ref_ms: 2.0,
    };
    let mu = p.drive_for_rate_mv(100.0);
    let mut pop = LifPopulation::new(p, 72);
    pop.set_uniform_drive(mu);
    let mut rng = spikenav::rng::stream(1, 0, spikenav::rng::Purpose::Aux);
    pop.reset_phases(mu, &mut rng);
    let mut sp = Vec::new();
    let n = 2_000_000;
    let t0 = Instant::now();
    let mut total = 0;
    for _ in 0..n {
        sp.clear();
        pop.step(&mut sp);
        total += sp.len();
    }
    let e = t0.elapsed().as_secs_f64();
    println!(
        "{:.1} ns per step, {} spikes ({:.1} Hz)",
        e / n as f64 * 1e9,
        total,
        total as f64 / 72.0 / (n as f64 * 1e-4)
    );
}
