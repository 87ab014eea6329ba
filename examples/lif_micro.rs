//! Micro-benchmark of one LIF population step (development aid).
use spikenav::spiking::lif::{LifParams, LifPopulation};
use std::time::Instant;
fn main() {
    // The action cells of the shipped spiking model, driven at its evaluation baseline.
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/models/spiking.toml");
    let cfg = spikenav::config::ModelConfig::load(std::path::Path::new(path), &[]).expect("models/spiking.toml");
    let s = cfg.spiking.as_ref().expect("a [spiking] section");
    let p = LifParams::from_config(s);
    let n_ac = cfg.action_cells.n_ac;
    let mu = p.drive_for_rate_mv(s.baseline_rate_hz);
    let mut pop = LifPopulation::new(p, n_ac);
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
        total as f64 / n_ac as f64 / (n as f64 * s.dt_ms * 1e-3)
    );
}
