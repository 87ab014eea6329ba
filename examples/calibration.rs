//! The calibration spikenav computes for a model: `cargo run --release --example calibration --
//! models/spiking.toml [KEY=VALUE ...]` prints what the bump measurement gave (its mass and
//! credit rates), κ and η_s at the pulse of an ordinary move, the inputs' hash and the cost.

use spikenav::config::ModelConfig;
use spikenav::spiking::calibration::Calibration;
use std::time::Instant;

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let path = args.next().unwrap_or_else(|| "models/spiking.toml".into());
    let set: Vec<String> = args.collect();
    let cfg = ModelConfig::load(std::path::Path::new(&path), &set)?;
    let t = Instant::now();
    let cal = Calibration::from_config(&cfg);
    let cost = t.elapsed();
    let d = cal.pulse_delay_ms();
    let t_gen = cfg.theta.generalisation_ms;
    println!("model {path} {}", set.join(" "));
    println!("hash {}", cal.inputs().map_or("override".into(), |i| i.hash_hex()));
    println!("bump mass rate {:.2} Hz, credit rate {:.2} Hz", cal.bump().mass_rate_hz(t_gen), cal.credit_rate_hz());
    println!("kappa {:.6e}, eta_s {:.6e}", cal.kappa(d), cal.eta_s(d));
    println!("cost {:.1} ms", cost.as_secs_f64() * 1000.0);
    Ok(())
}
