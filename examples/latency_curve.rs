//! Latency curves of one or more model files over many seeds (parallel over seeds):
//! `cargo run --release --example latency_curve -- SEEDS TRIALS MODEL.toml [MODEL.toml ...] [--set k=v ...]`.
//! Prints mean latency at trials 1, 2, 3, 5, 10, 20, 30, the mean optimal latency, the ratio
//! over trials 20–30, censored trials, the final map error and the simulated/wall time.

use rayon::prelude::*;
use spikenav::config::ModelConfig;
use spikenav::rng::RunId;
use spikenav::simulation::{run_model, Shadow};
use spikenav::task::MemoryRecorder;
use std::time::Instant;

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() < 3 {
        eprintln!("usage: cargo run --release --example latency_curve -- SEEDS TRIALS MODEL.toml [MODEL.toml ...] [--set k=v ...]");
        std::process::exit(2);
    }
    let seeds: u64 = args[0].parse().map_err(|e| anyhow::anyhow!("SEEDS = {:?}: {e}", args[0]))?;
    let trials: usize = args[1].parse().map_err(|e| anyhow::anyhow!("TRIALS = {:?}: {e}", args[1]))?;
    let mut models = vec![];
    let mut sets = vec![];
    let mut it = args[2..].iter();
    while let Some(a) = it.next() {
        if a == "--set" {
            sets.push(it.next().expect("--set k=v").clone());
        } else {
            models.push(a.clone());
        }
    }
    let marks = [1usize, 2, 3, 5, 10, 20, 30];
    for m in &models {
        let cfg = ModelConfig::load(std::path::Path::new(m), &sets)?;
        let t0 = Instant::now();
        let runs: Vec<_> = (1..=seeds)
            .into_par_iter()
            .map(|s| {
                let mut rec = MemoryRecorder::new();
                let sum = run_model(&cfg, RunId::new(s, 0), trials, Shadow::Off, &mut rec, |_| {}).expect("run");
                (sum, rec.steps.len())
            })
            .collect();
        let wall = t0.elapsed().as_secs_f64();
        let n = seeds as f64;
        let mean_at = |k: usize| runs.iter().map(|(r, _)| r.trials[k - 1].latency as f64).sum::<f64>() / n;
        let opt_at = |k: usize| runs.iter().map(|(r, _)| r.trials[k - 1].optimal_latency as f64).sum::<f64>() / n;
        print!("{m}:");
        for &k in marks.iter().filter(|&&k| k <= trials) {
            print!("  t{k} {:.1} (opt {:.1})", mean_at(k), opt_at(k));
        }
        println!();
        let block = |lo: usize, hi: usize| {
            let (mut l, mut o) = (0.0, 0.0);
            for (r, _) in &runs {
                for t in &r.trials[lo - 1..hi.min(r.trials.len())] {
                    l += t.latency as f64;
                    o += t.optimal_latency as f64;
                }
            }
            (l, o)
        };
        let (l13, _) = block(1, 3);
        let (l2030, o2030) = block(20, trials);
        let cens: usize = runs.iter().map(|(r, _)| r.trials.iter().filter(|t| t.censored).count()).sum();
        let maps: f64 = runs.iter().map(|(r, _)| r.final_map_error_deg).sum::<f64>() / n;
        let map10: f64 = runs
            .iter()
            .map(|(r, _)| r.map_errors_deg.iter().find(|(k, _)| *k == 10).map_or(f64::NAN, |m| m.1))
            .sum::<f64>()
            / n;
        let steps: usize = runs.iter().map(|(_, s)| s).sum();
        let sim_s = steps as f64 * cfg.theta.cycle_ms() / 1000.0;
        println!(
            "  ratio 20-{trials}: {:.2}x optimal; trials 1-3 / 20-{trials}: {:.1}x; censored {cens}; map error after trial 10 {map10:.1} deg, final {maps:.1} deg; {steps} steps, {sim_s:.0} sim s in {wall:.1} wall s",
            l2030 / o2030,
            (l13 / 3.0) / (l2030 / (trials - 19) as f64),
        );
    }
    Ok(())
}
