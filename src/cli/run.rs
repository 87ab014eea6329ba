//! `spikenav run MODEL.toml`: one agent, one run file.

use super::table::plural;
use crate::api::run::parse_synapse_monitors;
use crate::api::{self, Control, Model, Progress, RunOptions, SpikeTrials};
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
    /// Run file to write; an existing one is refused unless `--force`.
    #[arg(long, default_value = "results/run.h5")]
    pub out: PathBuf,
    /// Replace an existing `--out` (only once the new run is complete: a run that fails or is
    /// stopped leaves the old file as it was).
    #[arg(long)]
    pub force: bool,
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

pub fn run(a: RunArgs) -> Result<()> {
    crate::record::lock::check_output_path(&a.out, "--out")?;
    let model = Model::load(&a.model, &a.set)?;
    // The model's own errors first (they say what to fix in the file), then the output rule.
    api::check_output(&a.out, "--out", a.force)?;
    let record_spikes = a.record_spikes.as_deref().map(SpikeTrials::parse).transpose()?;
    let record_synapses = match &a.record_synapses {
        Some(spec) => {
            Some(parse_synapse_monitors(model.config().recording.synapses.as_ref(), spec, a.synapse_trials.as_deref())?)
        }
        None => None,
    };
    let opts = RunOptions {
        seed: a.seed,
        run_index: a.run_index,
        trials: a.trials,
        shadow: a.shadow,
        record_spikes,
        record_synapses,
    };
    let beyond: Vec<String> =
        model.config().recording.map_trials.iter().filter(|&&k| k > a.trials).map(|k| k.to_string()).collect();
    if !beyond.is_empty() {
        eprintln!(
            "note: recording.map_trials {} of {} are beyond --trials {}: those maps are not stored",
            beyond.join(", "),
            a.model.display(),
            a.trials
        );
    }
    let bar = ProgressBar::new(a.trials as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} trial {pos}/{len} [{elapsed} < {eta}]").expect("valid template"),
    );
    let t0 = Instant::now();
    // Asked before every step; the bar moves once per trial.
    let shown = std::cell::Cell::new(0);
    let progress = |p: Progress| {
        if p.trials_done != shown.replace(p.trials_done) {
            bar.set_position(p.trials_done as u64);
        }
        Control::Continue
    };
    let run = api::run_to_file(&model, &opts, &a.out, a.force, progress);
    bar.finish_and_clear();
    let (summary, path) = run?;
    let cfg = model.config();
    let wall = t0.elapsed().as_secs_f64();
    println!("{} model, seed {}, {} in {:.2} s", model.kind(), a.seed, plural(a.trials, "trial"), wall);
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
            "simulated {sim_s:.1} s ({}) + {map_s:.1} s of map evaluations ({} × {}): {:.0}× real time ({:.0}× \
             counting the closed loop alone)",
            plural(steps as usize, "theta cycle"),
            plural(maps, "map"),
            plural(points, "point"),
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
