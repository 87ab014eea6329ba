//! The credit profile of the bump phase: how the tags' growth spreads over the action cells
//! around a^x, with the model's settings or `KEY=VALUE` overrides (docs/mechanisms.md, "The ring
//! sets the width").
//!
//! With silent place cells a tag grows where a post spike of the bump meets the pre trace the
//! evaluation left, which has decayed by `e^{−s/τ_+}` at time s of the phase; so each action
//! cell's credit is its post spikes weighted by that decay. This runs the calibration's bump
//! phases (the model's own network, zero weights, a^x at random) and prints the s.d. of that
//! profile aligned on a^x, also counted from later starts S of the phase (the spikes after S,
//! each weighted by `e^{−(s−S)/τ_+}`: what tags that only grew from S on would see), and the
//! profile's shape against ²r (total variation distance, ratios at 0°, 30°, 45°, 60°), and the
//! profile's Fourier (cosine) coefficients over the ring, relative to its mass: a credit kernel
//! with negative coefficients is not positive definite, so a TD update through it drives the
//! value pattern of those angular frequencies the wrong way (²r, a Gaussian, has none;
//! docs/validation.md "V4's late latency").
//!
//! `cargo run --release --example credit_width -- [PHASES] [KEY=VALUE ...]`, e.g.
//! `... -- 1000 spiking.cue_width_deg=90`.

use rand::Rng;
use spikenav::cells::action::angle_diff;
use spikenav::config::ModelConfig;
use spikenav::rng::{Purpose, RunId};
use spikenav::spiking::build::SpikingParts;
use spikenav::spiking::network::Phase;
use spikenav::spiking::theta::BumpPhase;
use spikenav::validate::profile_shape;

/// Starts S (ms) of the counted part of the phase.
const STARTS_MS: [f64; 5] = [0.0, 10.0, 20.0, 30.0, 40.0];

fn main() -> anyhow::Result<()> {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let phases = match args.first().and_then(|a| a.parse::<usize>().ok()) {
        Some(c) => {
            args.remove(0);
            c
        }
        None => 1000,
    };
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/models/spiking.toml");
    let cfg = ModelConfig::load(std::path::Path::new(path), &args)?;
    let s = cfg.spiking.clone().ok_or_else(|| anyhow::anyhow!("not a spiking model"))?;
    let steps = |ms: f64| (ms / s.dt_ms).round() as usize;
    let run = RunId::new(77, 0);
    let SpikingParts { geometry, mut net, .. } = SpikingParts::new(&cfg, run);
    let mut rng = run.stream(Purpose::Calibration);
    let quiet = Phase { steps: 0, pc_spikes: false, pc_current: false, lateral: false, plastic: false };
    let gen = Phase { steps: steps(cfg.theta.generalisation_ms), lateral: true, ..quiet };
    let mut bump = BumpPhase::from_config(&s, gen, steps(s.cue_ms));
    net.log_spikes = true;
    let n = geometry.len();
    let bin_deg = 360.0 / n as f64;
    let mut credit = vec![vec![0.0; n]; STARTS_MS.len()];
    let mut spikes = 0usize;
    for _ in 0..phases {
        let a_x = rng.gen::<f64>() * std::f64::consts::TAU;
        net.log.clear();
        let t0 = net.now_ms;
        bump.run(&mut net, &geometry, a_x, &mut rng);
        for (&t, &id) in net.log.ac_times_ms.iter().zip(&net.log.ac_ids) {
            let u = t - t0;
            let d = angle_diff(geometry.preferred(id as usize), a_x).to_degrees();
            let bin = ((d / bin_deg).round() as i64).rem_euclid(n as i64) as usize;
            for (profile, &start) in credit.iter_mut().zip(&STARTS_MS) {
                if u > start {
                    profile[bin] += (-(u - start) / s.tau_plus_ms).exp();
                }
            }
            spikes += 1;
        }
    }
    let offsets: Vec<f64> = (0..n).map(|b| angle_diff(b as f64 * bin_deg.to_radians(), 0.0).to_degrees()).collect();
    let widths: Vec<String> = STARTS_MS
        .iter()
        .zip(&credit)
        .filter(|(start, _)| **start < cfg.theta.generalisation_ms)
        .map(|(start, p)| format!("from {start} ms {:.1}°", profile_shape(&offsets, p).sd_deg))
        .collect();
    let sigma = cfg.action_cells.sigma_ac_deg;
    let r2: Vec<f64> = offsets.iter().map(|d| (-d * d / (2.0 * sigma * sigma)).exp()).collect();
    let (total, total_r2): (f64, f64) = (credit[0].iter().sum(), r2.iter().sum());
    let tv = credit[0].iter().zip(&r2).map(|(a, b)| (a / total - b / total_r2).abs()).sum::<f64>() / 2.0;
    let ratio_at = |deg: f64| {
        let b = ((deg / bin_deg).round() as usize) % n;
        (credit[0][b] / total) / (r2[b] / total_r2)
    };
    println!(
        "{phases} bump phases {args:?}: {:.1} spikes per phase; credit-profile s.d. {} (²r {:.1}°)",
        spikes as f64 / phases as f64,
        widths.join(", "),
        profile_shape(&offsets, &r2).sd_deg
    );
    println!(
        "shape against ²r (unit mass each): total variation {tv:.3}; credit / ²r at 0° {:.2}, 30° {:.2}, 45° {:.2}, 60° {:.2}",
        ratio_at(0.0),
        ratio_at(30.0),
        ratio_at(45.0),
        ratio_at(60.0)
    );
    let cosine = |p: &[f64], k: usize| {
        let m: f64 = p.iter().sum();
        p.iter().zip(&offsets).map(|(x, d)| x * (k as f64 * d.to_radians()).cos()).sum::<f64>() / m
    };
    let modes = |p: &[f64]| (1..=12).map(|k| format!("{:+.3}", cosine(p, k))).collect::<Vec<_>>().join(" ");
    let most_negative =
        (1..=n / 2).map(|k| (cosine(&credit[0], k), k)).fold((f64::INFINITY, 0), |a, b| if b.0 < a.0 { b } else { a });
    println!("Fourier coefficients k = 1…12 / mass: credit {}", modes(&credit[0]));
    println!("                                    ²r     {}", modes(&r2));
    println!("most negative credit coefficient: {:+.3} at k = {}", most_negative.0, most_negative.1);
    Ok(())
}
