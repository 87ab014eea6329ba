//! V4 alone, for controls: both models learn on the same paired seeds; prints the mean trials
//! to criterion of each, the paired difference spiking − rate with its 95 % interval, the
//! latency / optimal over trials 21-30 of each, and the spiking model's trials to criterion per
//! seed (to pair two spiking variants run on the same seeds).
//!
//! `cargo run --release --example v4_difference -- SEEDS TRIALS [KEY=VALUE ...]`, e.g.
//! `... -- 100 30 spiking.readout=analytic` (the analytic-Q control).

use spikenav::config::ModelConfig;
use spikenav::stats::{mean, mean_ci};
use spikenav::validate::{figures::trials_to_criterion_per_run, latency_ratio, v4_learning, ValidationPlan};

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: cargo run --release --example v4_difference -- SEEDS TRIALS [KEY=VALUE ...]\n\
                 e.g. ... -- 100 30 spiking.readout=analytic (paired seeds, trials per run, --set overrides \
                 of models/spiking.toml)";
    let (Some(seeds), Some(trials)) = (args.first(), args.get(1)) else {
        eprintln!("{usage}");
        std::process::exit(2);
    };
    let seeds: u64 = seeds.parse().map_err(|e| anyhow::anyhow!("SEEDS {seeds:?}: {e}\n{usage}"))?;
    let trials: usize = trials.parse().map_err(|e| anyhow::anyhow!("TRIALS {trials:?}: {e}\n{usage}"))?;
    let sets = &args[2..];
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/models/spiking.toml");
    let cfg = ModelConfig::load(std::path::Path::new(path), sets)?;
    let plan =
        ValidationPlan { v4_seeds: seeds, v4_trials: trials, v5_trials: [trials, trials], ..ValidationPlan::full() };
    let (rate, spiking) = v4_learning(&cfg, &plan)?;
    let r = trials_to_criterion_per_run(&rate.iter().map(|x| x.0.clone()).collect::<Vec<_>>());
    let s = trials_to_criterion_per_run(&spiking.iter().map(|x| x.0.clone()).collect::<Vec<_>>());
    let d: Vec<f64> = s.iter().zip(&r).map(|(a, b)| a - b).collect();
    let (m, h) = mean_ci(&d);
    println!(
        "{sets:?}: {seeds} paired seeds × {trials} trials: trials to criterion rate {:.2}, spiking {:.2}; spiking − rate {m:.2} [{:.2}, {:.2}]",
        mean(&r),
        mean(&s),
        m - h,
        m + h
    );
    println!(
        "  latency / optimal, trials 21-30: rate {:.3}, spiking {:.3}",
        latency_ratio(&rate, 21, 30),
        latency_ratio(&spiking, 21, 30)
    );
    // Per seed, for paired comparisons of two spiking variants run on the same seeds.
    println!("  spiking trials to criterion per seed: {s:?}");
    Ok(())
}
