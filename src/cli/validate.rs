//! `spikenav validate [--quick] [--out FILE.h5]`: V1–V5 as a table with tolerances; exit status
//! non-zero when a figure is outside its tolerance.

use crate::config::{ModelConfig, ModelKind};
use crate::validate::{output, validate, ValidationPlan};
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;
use std::time::Instant;

#[derive(Args, Debug)]
pub struct ValidateArgs {
    /// The spiking model to validate (its rate twin shares every shared section).
    #[arg(long, default_value = "models/spiking.toml")]
    pub model: PathBuf,
    /// The reduced plan that fits in a minute (part of the test suite).
    #[arg(long)]
    pub quick: bool,
    /// Write the figures and series to this HDF5 file.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Override a model parameter (repeatable).
    #[arg(long = "set", value_name = "KEY.PATH=VALUE")]
    pub set: Vec<String>,
}

/// Trials of the pre-flight runs of [`preflight`].
const PREFLIGHT_TRIALS: usize = 5;

/// One short run of each model (replicate 0) before the plan: a parameter set that makes the
/// models diverge usually does so within a few trials, and then gets the divergence error
/// (step, trial, the usual parameters) instead of figures computed from stopped runs.
fn preflight(cfg: &ModelConfig, trials: usize) -> Result<()> {
    let mut rate = cfg.clone();
    rate.model.kind = ModelKind::Rate;
    for c in [cfg, &rate] {
        crate::simulation::run_model(
            c,
            crate::rng::RunId::new(2003, 0),
            trials,
            crate::simulation::Shadow::Off,
            &mut crate::task::NullRecorder,
            |_| {},
        )?;
    }
    Ok(())
}

/// Returns whether every figure passed.
pub fn run(a: ValidateArgs) -> Result<bool> {
    if let Some(out) = &a.out {
        crate::record::lock::check_output_path(out, "--out")?;
    }
    let cfg = ModelConfig::load(&a.model, &a.set)?;
    anyhow::ensure!(
        cfg.model.kind == ModelKind::Spiking,
        "{}: validate needs a spiking model (model.kind = \"spiking\")",
        a.model.display()
    );
    let plan = if a.quick { ValidationPlan::quick() } else { ValidationPlan::full() };
    let trials = plan.v1_trials.max(plan.v2_training_trials).max(plan.v4_trials);
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    crate::config::budget::check(&cfg, trials, true, threads).map_err(|e| e.in_file(&a.model))?;
    preflight(&cfg, trials.min(PREFLIGHT_TRIALS)).map_err(|e| e.context(a.model.display().to_string()))?;
    let t0 = Instant::now();
    let (report, series) = validate(&cfg, &plan, |stage| eprintln!("[{:6.1} s] {stage}", t0.elapsed().as_secs_f64()))?;
    println!(
        "validation ({}) of {} in {:.1} s",
        if a.quick { "quick" } else { "full" },
        a.model.display(),
        t0.elapsed().as_secs_f64()
    );
    print!("{}", report.table());
    if let Some(out) = &a.out {
        output::write(out, &report, &series, &cfg, a.quick)?;
        println!("wrote {}", out.display());
    }
    let ok = report.all_pass();
    println!("{}", if ok { "all figures within tolerance" } else { "SOME FIGURES OUTSIDE TOLERANCE" });
    Ok(ok)
}
