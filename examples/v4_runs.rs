//! V4 per run, for the controls of the late-latency difference: both models learn on the same
//! paired seeds as `spikenav validate` (seed 2003, runs 0..SEEDS); one CSV line per run and model
//! with its late latency / optimal (trials 21-30), trials to criterion, the largest |δ| and
//! |w| it reached, and (spiking) the fraction of late read-outs at floor or ceiling.
//!
//! `cargo run --release --example v4_runs -- SEEDS TRIALS [KEY=VALUE ...] > runs.csv`

use rayon::prelude::*;
use spikenav::config::{ModelConfig, ModelKind};
use spikenav::rng::RunId;
use spikenav::simulation::{build_agent, run_agent, Shadow};
use spikenav::task::MemoryRecorder;
use spikenav::validate::figures::trials_to_criterion_per_run;

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let seeds: u64 = args.first().ok_or_else(|| anyhow::anyhow!("SEEDS TRIALS [K=V]"))?.parse()?;
    let trials: usize = args.get(1).ok_or_else(|| anyhow::anyhow!("SEEDS TRIALS [K=V]"))?.parse()?;
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/models/spiking.toml");
    let base = ModelConfig::load(std::path::Path::new(path), &args[2..])?;
    println!("model,run,late_ratio,ttc,max_abs_delta,max_abs_w,late_floor_or_ceiling,first_trial_abs_delta_gt_2");
    for kind in [ModelKind::Rate, ModelKind::Spiking] {
        let mut c = base.clone();
        c.model.kind = kind;
        c.recording.map_trials = vec![trials];
        c.recording.spike_trials = Vec::new();
        c.recording.spike_all_trials = false;
        c.recording.synapses = None;
        let lines: Vec<String> = (0..seeds)
            .into_par_iter()
            .map(|r| -> anyhow::Result<String> {
                let run = RunId::new(2003, r);
                let mut agent = build_agent(&c, run, Shadow::Off)?;
                let mut rec = MemoryRecorder::new();
                let summary = run_agent(agent.as_mut(), &c, run, trials, &mut rec, |_| {})?;
                let late = summary.trials.iter().take(30).skip(20);
                let (l, o) = late.fold((0.0, 0.0), |(l, o), t| (l + t.latency as f64, o + t.optimal_latency as f64));
                let ttc = trials_to_criterion_per_run(std::slice::from_ref(&summary))[0];
                let max_d = rec.steps.iter().map(|s| s.delta.abs()).fold(0.0, f64::max);
                let first = rec.steps.iter().find(|s| s.delta.abs() > 2.0).map_or(0, |s| s.trial);
                let max_w =
                    rec.final_weights.as_ref().map_or(f64::NAN, |w| w.data.iter().map(|x| x.abs()).fold(0.0, f64::max));
                let (mut fl, mut n) = (0.0, 0.0);
                for (k, s) in rec.steps.iter().enumerate() {
                    if (21..=30).contains(&s.trial) {
                        if let Some(sp) = rec.spiking_steps.get(k) {
                            fl += sp.readout_at_floor_or_ceiling;
                            n += 1.0;
                        }
                    }
                }
                let name = if kind == ModelKind::Rate { "rate" } else { "spiking" };
                Ok(format!(
                    "{name},{r},{:.4},{ttc},{max_d:.4},{max_w:.4},{:.4},{first}",
                    l / o,
                    if n > 0.0 { fl / n } else { 0.0 }
                ))
            })
            .collect::<anyhow::Result<_>>()?;
        for l in lines {
            println!("{l}");
        }
    }
    Ok(())
}
