//! `spikenav run MODEL.toml`: one agent, one run file.

use crate::config::{ModelConfig, ModelKind};
use crate::record::RunFile;
use crate::rng::RunId;
use crate::simulation::{run_model, Shadow};
use crate::task::Arena;
use anyhow::Result;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;
use std::time::Instant;

#[derive(Args, Debug)]
pub struct RunArgs {
    /// Model file (models/*.toml).
    pub model: PathBuf,
    /// Seed of the run's random streams.
    #[arg(long, default_value_t = 1, allow_negative_numbers = true, value_parser = super::args::index)]
    pub seed: u64,
    /// Replicate index: with the seed it names the run's streams (an experiment's run index).
    #[arg(long, default_value_t = 0, allow_negative_numbers = true, value_parser = super::args::index)]
    pub run_index: u64,
    /// Number of trials.
    #[arg(long, default_value_t = 50, allow_negative_numbers = true, value_parser = super::args::count)]
    pub trials: usize,
    /// Run file to write.
    #[arg(long, default_value = "results/run.h5")]
    pub out: PathBuf,
    /// Override a model parameter, e.g. `--set learning.tau_c_ms=1000` (repeatable).
    #[arg(long = "set", value_name = "KEY.PATH=VALUE")]
    pub set: Vec<String>,
    /// Trials whose spikes are recorded: a list such as `1,10,50`, or `all` (spiking model).
    #[arg(long, value_name = "LIST|all")]
    pub record_spikes: Option<String>,
    /// Run the rate model alongside on the spiking agent's own experience (spiking model only)
    /// and record tag–trace correlation, greedy-angle difference and both Q per step.
    #[arg(long)]
    pub shadow: bool,
    /// Synapse monitors (spiking model): `I:J` pairs (action cell I, place cell J, 0-based),
    /// `strongest:K`, `field` (tag field Σ_i c_ij), comma-separated, e.g. `strongest:8,field`.
    /// Sets `[recording.synapses]`; tag and weight at each phase boundary go to `/synapses`.
    #[arg(long, value_name = "I:J,…|strongest:K|field")]
    pub record_synapses: Option<String>,
    /// Trials the synapse monitors record: a list such as `1,10`, or `all` (the default).
    #[arg(long, value_name = "LIST|all", requires = "record_synapses")]
    pub synapse_trials: Option<String>,
}

/// Apply `--record-spikes 1,10,50` / `all` to the model's recording section (model files may
/// leave `recording.spike_*` out, so this is not a `--set` override, which needs the key).
pub fn apply_record_spikes(cfg: &mut ModelConfig, spec: &str) -> Result<()> {
    if spec.trim() == "all" {
        cfg.recording.spike_all_trials = true;
        return Ok(());
    }
    let trials: Vec<usize> = spec
        .split(',')
        .map(|s| s.trim().parse::<usize>())
        .collect::<Result<_, _>>()
        .map_err(|_| anyhow::anyhow!("--record-spikes {spec}: expected trial numbers like 1,10,50 or `all`"))?;
    anyhow::ensure!(trials.iter().all(|&k| k >= 1), "--record-spikes {spec}: trials count from 1");
    cfg.recording.spike_trials = trials;
    Ok(())
}

/// Apply `--record-synapses SPEC` (and `--synapse-trials LIST|all`) to `[recording.synapses]`,
/// then validate the model again (pair indices against the network's size).
pub fn apply_record_synapses(cfg: &mut ModelConfig, spec: &str, trials: Option<&str>) -> Result<()> {
    let bad = |item: &str| {
        anyhow::anyhow!(
            "--record-synapses {spec}: `{item}` is not I:J (action cell I, place cell J), strongest:K or field"
        )
    };
    let mut m = cfg.recording.synapses.clone().unwrap_or_default();
    for item in spec.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        match item.split_once(':') {
            _ if item == "field" => m.tag_field = true,
            Some(("strongest", k)) => m.strongest = k.trim().parse().map_err(|_| bad(item))?,
            Some((i, j)) => {
                m.pairs.push([i.trim().parse().map_err(|_| bad(item))?, j.trim().parse().map_err(|_| bad(item))?])
            }
            None => return Err(bad(item)),
        }
    }
    match trials.map(str::trim) {
        None | Some("all") => {}
        Some(list) => {
            m.trials =
                list.split(',').map(|s| s.trim().parse::<usize>()).collect::<Result<_, _>>().map_err(|_| {
                    anyhow::anyhow!("--synapse-trials {list}: expected trial numbers like 1,10 or `all`")
                })?;
        }
    }
    cfg.recording.synapses = Some(m);
    cfg.validate()?;
    Ok(())
}

pub fn run(a: RunArgs) -> Result<()> {
    crate::record::lock::check_output_path(&a.out, "--out")?;
    let mut cfg = ModelConfig::load(&a.model, &a.set)?;
    if let Some(spec) = &a.record_spikes {
        anyhow::ensure!(
            cfg.spiking.is_some(),
            "--record-spikes {spec}: {} is a {} model, which has no spikes",
            a.model.display(),
            cfg.kind_name()
        );
        apply_record_spikes(&mut cfg, spec)?;
        if let Some(&k) = cfg.recording.spike_trials.iter().find(|&&k| k > a.trials) {
            anyhow::bail!("--record-spikes {spec}: trial {k} is out of range: allowed 1..={} (--trials)", a.trials);
        }
    }
    let beyond: Vec<String> =
        cfg.recording.map_trials.iter().filter(|&&k| k > a.trials).map(|k| k.to_string()).collect();
    if !beyond.is_empty() {
        eprintln!(
            "note: recording.map_trials {} of {} are beyond --trials {}: those maps are not stored",
            beyond.join(", "),
            a.model.display(),
            a.trials
        );
    }
    if let Some(spec) = &a.record_synapses {
        apply_record_synapses(&mut cfg, spec, a.synapse_trials.as_deref())?;
    }
    anyhow::ensure!(a.trials >= 1, "--trials {} is out of range: allowed ≥ 1", a.trials);
    anyhow::ensure!(
        !(a.shadow && cfg.model.kind != ModelKind::Spiking),
        "--shadow runs the rate model alongside a spiking model; {} is a {} model",
        a.model.display(),
        cfg.kind_name()
    );
    crate::config::budget::check(&cfg, a.trials, a.shadow, 1).map_err(|e| e.in_file(&a.model))?;
    let mut file = RunFile::create(&a.out, &cfg, a.seed, a.run_index)?;
    let bar = ProgressBar::new(a.trials as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} trial {pos}/{len} [{elapsed} < {eta}]").expect("valid template"),
    );
    let t0 = Instant::now();
    let run_id = RunId::new(a.seed, a.run_index);
    let progress = |k: usize| bar.set_position(k as u64);
    let summary = run_model(&cfg, run_id, a.trials, Shadow::from_flag(a.shadow), &mut file, progress);
    bar.finish_and_clear();
    let summary = match summary {
        Ok(s) => s,
        Err(e) => {
            let tmp = file.abandon();
            return Err(e.context(format!(
                "{}: no run file written; what was recorded is in {}",
                a.out.display(),
                tmp.display()
            )));
        }
    };
    let wall = t0.elapsed().as_secs_f64();
    let path = file.finish()?;
    println!("{} model, seed {}, {} trials in {:.2} s", cfg.kind_name(), a.seed, a.trials, wall);
    print!("{}", super::table::latency_table(&summary.trials));
    for (k, e) in &summary.map_errors_deg {
        println!("map error after trial {k}: {e:.1}°");
    }
    println!("final map error: {:.1}°", summary.final_map_error_deg);
    if cfg.spiking.is_some() {
        let steps: u64 = summary.trials.iter().map(|t| t.latency as u64).sum();
        let sim_s = steps as f64 * cfg.theta.cycle_ms() / 1000.0;
        // Each navigation map runs one evaluation phase per sample point (the recorded maps and
        // the final one): simulated network time too, outside the closed loop.
        let points = crate::task::map::sample_points(&Arena::new(&cfg.task), cfg.navigation_map.n_per_side).len();
        let maps = summary.map_errors_deg.len() + 1;
        let map_s = (maps * points) as f64 * cfg.theta.evaluation_ms / 1000.0;
        println!(
            "simulated {sim_s:.1} s ({steps} theta cycles) + {map_s:.1} s of map evaluations ({maps} maps × {points} \
             points): {:.0}× real time ({:.0}× counting the closed loop alone)",
            (sim_s + map_s) / wall,
            sim_s / wall
        );
    }
    if let Some(kib) = peak_memory_kib() {
        println!("peak memory {:.1} MiB", kib as f64 / 1024.0);
    }
    println!("wrote {}", path.display());
    Ok(())
}

/// Peak resident memory of this process (Linux `VmHWM`), to show that spike recording streams.
pub fn peak_memory_kib() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}
