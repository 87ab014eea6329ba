//! The ring's own behaviour, as figures: bump width (Gaussian fit of the profile aligned on
//! a^x), peak, centre error vs a^x, with the model's settings or `KEY=VALUE` overrides.
//!
//! `cargo run --release --example bump_figures -- [CYCLES] [KEY=VALUE ...]`, e.g.
//! `... -- 1000 spiking.ring_excitation_mv=0 spiking.ring_inhibition_mv=0` (ring off) or
//! `... -- 200 theta.generalisation_ms=300 spiking.cue_ms=10` (persistence after a brief cue).

use spikenav::cells::action::angle_diff;
use spikenav::config::ModelConfig;
use spikenav::rng::RunId;
use spikenav::spiking::SpikingAgent;
use spikenav::task::Agent;
use spikenav::task::NullRecorder;
use spikenav::validate::{fit_gaussian, BumpProfile};
use std::f64::consts::TAU;

fn main() -> anyhow::Result<()> {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let cycles = match args.first().and_then(|a| a.parse::<usize>().ok()) {
        Some(c) => {
            args.remove(0);
            c
        }
        None => 1000,
    };
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/models/spiking.toml");
    let cfg = ModelConfig::load(std::path::Path::new(path), &args)?;
    let mut agent = SpikingAgent::new(&cfg, RunId::new(11, 0));
    agent.set_learning_frozen(true);
    let mut rec = NullRecorder;
    agent.begin_trial(1, false, &mut rec);
    let n = agent.ring().len();
    let mut bump = BumpProfile::new(n);
    let mut signed = 0.0;
    for k in 0..cycles {
        let a_x = (k as f64 * 0.37).rem_euclid(TAU);
        agent.evaluate([40.0, 40.0], &mut rec);
        agent.act(a_x, &mut rec);
        if let Some(c) = bump.add(agent.ring(), agent.last_bump_rates(), a_x) {
            signed += angle_diff(c, a_x).to_degrees();
        }
    }
    let mut errs = bump.centre_err_deg.clone();
    errs.sort_by(f64::total_cmp);
    let (offsets, profile) = (bump.offsets_deg(), bump.profile());
    let (sigma, base, amp) = fit_gaussian(&offsets, &profile);
    let peak = profile.iter().cloned().fold(0.0, f64::max);
    let mean_rate = profile.iter().sum::<f64>() / n as f64;
    println!(
        "{cycles} bump phases {args:?}: fitted width {sigma:.1}° (σ_AC {}°), baseline {base:.1} Hz, amplitude {amp:.0} Hz, \
         peak {peak:.0} Hz, mean {mean_rate:.1} Hz; centre error vs a^x mean {:.2}°, median {:.1}°, 95th pct {:.1}°, signed mean {:.2}°",
        cfg.action_cells.sigma_ac_deg,
        errs.iter().sum::<f64>() / errs.len() as f64,
        errs[errs.len() / 2],
        errs[(0.95 * errs.len() as f64) as usize],
        signed / cycles as f64
    );
    Ok(())
}
