//! The ring's own behaviour, as figures, with the model's settings or `KEY=VALUE` overrides:
//!
//! - the bump: width (Gaussian fit of the profile aligned on a^x), peak, centre error vs a^x,
//!   and its shape against ²r (second-moment s.d., mass beyond 60°, half-width at 5 % of peak);
//! - cue-less ignition: the fraction of phases without a cue (cue_mv = 0) in which some cell
//!   fires at ≥ 30 % of the calibrated bump's mass rate, for 50 ms and 300 ms phases;
//! - the ring's part: with ring weights 0, the peak rate over a 300 ms phase (a cue alone gives a
//!   burst, then silence) against the same with the ring (a bump that persists).
//!
//! `cargo run --release --example bump_figures -- [CYCLES] [KEY=VALUE ...]`, e.g.
//! `... -- 1000 spiking.cue_width_deg=90`.

use spikenav::cells::action::angle_diff;
use spikenav::config::ModelConfig;
use spikenav::rng::RunId;
use spikenav::spiking::SpikingAgent;
use spikenav::task::Agent;
use spikenav::task::NullRecorder;
use spikenav::validate::{fit_gaussian, profile_shape, BumpProfile};
use std::f64::consts::TAU;

/// The cell rates of each of `cycles` bump phases (a^x stepping by 0.37 rad), with their a^x.
fn phases(cfg: &ModelConfig, cycles: usize) -> Vec<(f64, Vec<f64>)> {
    let mut agent = SpikingAgent::new(cfg, RunId::new(11, 0));
    agent.set_learning_frozen(true);
    let mut rec = NullRecorder;
    agent.begin_trial(1, false, &mut rec);
    (0..cycles)
        .map(|k| {
            let a_x = (k as f64 * 0.37).rem_euclid(TAU);
            agent.evaluate([40.0, 40.0], &mut rec);
            agent.act(a_x, &mut rec);
            (a_x, agent.last_bump_rates().to_vec())
        })
        .collect()
}

fn load(sets: &[String], extra: &[&str]) -> anyhow::Result<ModelConfig> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/models/spiking.toml");
    let all: Vec<String> = sets.iter().cloned().chain(extra.iter().map(|s| s.to_string())).collect();
    Ok(ModelConfig::load(std::path::Path::new(path), &all)?)
}

/// Fraction of phases whose most active cell fires at ≥ `hz`.
fn fraction_above(runs: &[(f64, Vec<f64>)], hz: f64) -> f64 {
    runs.iter().filter(|(_, r)| r.iter().cloned().fold(0.0, f64::max) >= hz).count() as f64 / runs.len() as f64
}

/// Mean over phases of the most active cell's rate (Hz).
fn mean_peak(runs: &[(f64, Vec<f64>)]) -> f64 {
    runs.iter().map(|(_, r)| r.iter().cloned().fold(0.0, f64::max)).sum::<f64>() / runs.len() as f64
}

fn main() -> anyhow::Result<()> {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let cycles = match args.first().and_then(|a| a.parse::<usize>().ok()) {
        Some(c) => {
            args.remove(0);
            c
        }
        None => 1000,
    };
    let cfg = load(&args, &[])?;
    let agent = SpikingAgent::new(&cfg, RunId::new(11, 0));
    let n = agent.ring().len();
    let mut bump = BumpProfile::new(n);
    let mut signed = 0.0;
    for (a_x, rates) in phases(&cfg, cycles) {
        if let Some(c) = bump.add(agent.ring(), &rates, a_x) {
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
    // ²r on the same bins: the profile of a^x = 0, offsets from −180° as `offsets`.
    let r2 = agent.ring().profile(0.0);
    let r2_binned: Vec<f64> = offsets
        .iter()
        .map(|d| r2[((d.to_radians().rem_euclid(TAU) / (TAU / n as f64)).round() as usize) % n])
        .collect();
    let (got, want) = (profile_shape(&offsets, &profile), profile_shape(&offsets, &r2_binned));
    println!(
        "shape: second-moment s.d. {:.1}° (²r {:.1}°), mass beyond 60° {:.1} % (²r {:.1} %), half-width at 5 % of peak {:.0}° (²r {:.0}°)",
        got.sd_deg,
        want.sd_deg,
        100.0 * got.mass_beyond_60,
        100.0 * want.mass_beyond_60,
        got.half_width_5pct_deg,
        want.half_width_5pct_deg
    );
    let cal = spikenav::spiking::calibration::Calibration::from_config(&cfg);
    let ignites = 0.3 * cal.bump().mass_rate_hz(cfg.theta.generalisation_ms);
    let quiet_50 = phases(&load(&args, &["spiking.cue_mv=0"])?, cycles);
    let quiet_300 = phases(&load(&args, &["spiking.cue_mv=0", "theta.generalisation_ms=300"])?, cycles / 5);
    println!(
        "cue-less ignition (a cell ≥ {ignites:.0} Hz): {:.1} % of {} 50 ms phases, {:.1} % of {} 300 ms phases",
        100.0 * fraction_above(&quiet_50, ignites),
        quiet_50.len(),
        100.0 * fraction_above(&quiet_300, ignites),
        quiet_300.len()
    );
    let long = ["theta.generalisation_ms=300"];
    let off = ["theta.generalisation_ms=300", "spiking.ring_excitation_mv=0", "spiking.ring_inhibition_mv=0"];
    println!(
        "300 ms phases, mean peak rate: with the ring {:.0} Hz, ring weights 0 {:.0} Hz ({} phases each)",
        mean_peak(&phases(&load(&args, &long)?, cycles / 5)),
        mean_peak(&phases(&load(&args, &off)?, cycles / 5)),
        cycles / 5
    );
    Ok(())
}
