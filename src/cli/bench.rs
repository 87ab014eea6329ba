//! `spikenav bench`: the docs/model.md §7 reference workload ([`crate::bench`]).

use crate::bench::closed_loop::ClosedLoopConfig;
use crate::bench::{self, BenchConfig};
use crate::config::ModelConfig;
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Simulated seconds.
    #[arg(long, default_value_t = BenchConfig::default().seconds, allow_negative_numbers = true, value_parser = super::args::positive)]
    pub seconds: f64,
    /// Multiply N_PC and N_AC by K.
    #[arg(long, default_value_t = 1.0, value_name = "K", allow_negative_numbers = true, value_parser = super::args::positive)]
    pub scale: f64,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
    /// Spiking model file for the neuron, synapse and ring parameters (default: the built-in
    /// copy of models/spiking.toml).
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Override a parameter of that model file, e.g. `--set spiking.tau_m_ms=10` (repeatable;
    /// the workload's own place cells, action cells, τ_c and ring stay as they are).
    #[arg(long = "set", value_name = "KEY.PATH=VALUE")]
    pub set: Vec<String>,
    #[arg(long, default_value_t = 1, allow_negative_numbers = true, value_parser = super::args::index)]
    pub seed: u64,
    /// Run the workload this many times (the same work each time) and report the run with the
    /// median wall time: a 20 s workload takes only ~20 ms, so one run is at the mercy of the
    /// machine's other load.
    #[arg(long, default_value_t = 5, allow_negative_numbers = true, value_parser = super::args::count)]
    pub repeat: usize,
    /// Run the closed-loop workload instead: the learning agent of the model on its task,
    /// `--trials` trials on each of `--seeds` (no HDF5; the calibration timed apart).
    #[arg(long)]
    pub closed_loop: bool,
    /// Closed loop: the seeds, one run each.
    #[arg(long, value_delimiter = ',', value_name = "S,…", default_values_t = ClosedLoopConfig::default().seeds)]
    pub seeds: Vec<u64>,
    /// Closed loop: trials per run.
    #[arg(long, default_value_t = ClosedLoopConfig::default().trials, allow_negative_numbers = true, value_parser = super::args::count)]
    pub trials: usize,
    /// Closed loop: also run this other `spikenav` binary (e.g. the previous revision's) side by
    /// side with this one, `BIN run MODEL --seed S --trials N` for every seed, the two
    /// alternating, and report the ratio of their CPU times (all simulated time, HDF5 and
    /// calibration included, as `spikenav run` does it).
    #[arg(long, value_name = "BIN", requires = "closed_loop")]
    pub baseline: Option<PathBuf>,
}

pub fn run(a: BenchArgs) -> Result<()> {
    let model = match &a.model {
        Some(p) => ModelConfig::load(p, &a.set)?,
        None => ModelConfig::from_toml_str(bench::DEFAULT_MODEL, &a.set)?,
    };
    if a.closed_loop {
        let args = super::bench_closed::ClosedLoopArgs {
            seeds: &a.seeds,
            trials: a.trials,
            json: a.json,
            model: a.model.as_deref(),
            set: &a.set,
            baseline: a.baseline.as_deref(),
        };
        return super::bench_closed::run(&args, &model);
    }
    let cfg = BenchConfig { seconds: a.seconds, scale: a.scale, seed: a.seed, ..BenchConfig::default() };
    // bench::run would round a smaller network up to its floor (3 action cells, 1 place cell)
    // and a shorter time up to one segment: refused instead of silently measuring another size.
    let min_scale = (3.0 / cfg.n_ac as f64).max(1.0 / (cfg.n_pc_per_side as f64).powi(2));
    anyhow::ensure!(
        (cfg.n_ac as f64 * a.scale).round() >= 3.0 && (cfg.n_pc_per_side as f64 * a.scale.sqrt()).round() >= 1.0,
        "--scale {} is out of range: allowed ≥ {min_scale:.4} (at least 3 action cells and 1 place cell)",
        a.scale
    );
    let min_s = cfg.segment_ms / 1000.0 / 2.0;
    anyhow::ensure!(
        a.seconds >= min_s,
        "--seconds {} is out of range: allowed ≥ {min_s} (half a {} ms segment of the workload)",
        a.seconds,
        cfg.segment_ms
    );
    // The sizes bench::run derives from --scale, checked before it allocates them; the work of
    // every repeat counts against the ceiling.
    let side = cfg.pc_per_side() as f64;
    let n_ac = cfg.n_ac_scaled() as f64;
    let dt_ms = model.spiking.as_ref().map_or(0.1, |s| s.dt_ms);
    crate::config::budget::check_network(
        side * side,
        n_ac,
        a.repeat as f64 * cfg.seconds * 1000.0 / dt_ms,
        &format!("--scale {} and --seconds {} × --repeat {}", a.scale, a.seconds, a.repeat),
    )?;
    let mut reports = (0..a.repeat).map(|_| bench::run(&cfg, &model)).collect::<Result<Vec<_>>>()?;
    reports.sort_by(|x, y| x.wall_s.total_cmp(&y.wall_s));
    let (fastest, slowest) = (reports[0].realtime_factor, reports[reports.len() - 1].realtime_factor);
    let r = reports.swap_remove(reports.len() / 2);
    if a.json {
        let mut v = serde_json::to_value(&r)?;
        v["repeats"] = a.repeat.into();
        v["realtime_factor_min"] = slowest.into();
        v["realtime_factor_max"] = fastest.into();
        println!("{v}");
    } else {
        println!(
            "spikenav bench (docs/model.md §7): {} place cells, {} action cells, {:.1} s simulated",
            r.n_pc, r.n_ac, r.sim_s
        );
        println!("  wall time           {:.3} s", r.wall_s);
        println!(
            "  sim s per wall s    {:.0}  (median of {}; {slowest:.0}–{fastest:.0})",
            r.realtime_factor,
            super::table::plural(a.repeat, "run")
        );
        println!("  spikes/s            {:.3e}", r.spikes_per_s);
        println!(
            "  synaptic events/s   {:.3e}  ({:.3e} per simulated s)",
            r.synaptic_events_per_s, r.synaptic_events_per_sim_s
        );
        println!("  AC rate             {:.1} Hz  ({:.0} spikes per simulated s)", r.ac_rate_hz, r.ac_spikes_per_sim_s);
        println!("  PC rate             {:.2} Hz  ({:.0} spikes per simulated s)", r.pc_rate_hz, r.pc_spikes_per_sim_s);
        let o = &r.ops;
        println!(
            "  operations          {} LIF updates, {} PC→AC and {} ring PSP deliveries, {} tag updates, \
             {} dopamine weight updates ({} pulses)",
            o.lif_updates,
            o.pc_psp_deliveries,
            o.lateral_psp_deliveries,
            o.tag_updates,
            o.dopamine_weight_updates,
            o.dopamine_pulses
        );
    }
    Ok(())
}
