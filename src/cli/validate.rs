//! `spikenav validate [--quick] [--out FILE.h5]`: V1–V5 as a table with tolerances; exit status
//! non-zero when a figure is outside its tolerance.

use crate::api;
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

/// Returns whether every figure passed.
pub fn run(a: ValidateArgs) -> Result<bool> {
    if let Some(out) = &a.out {
        crate::record::lock::check_output_path(out, "--out")?;
    }
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let t0 = Instant::now();
    let outcome = api::validate(&a.model, &a.set, a.quick, threads, |stage| {
        eprintln!("[{:6.1} s] {stage}", t0.elapsed().as_secs_f64())
    })?;
    println!(
        "validation ({}) of {} in {:.1} s",
        if a.quick { "quick" } else { "full" },
        a.model.display(),
        t0.elapsed().as_secs_f64()
    );
    print!("{}", outcome.report.table());
    if let Some(out) = &a.out {
        outcome.save(out)?;
        println!("wrote {}", out.display());
    }
    let ok = outcome.passed();
    println!("{}", if ok { "all figures within tolerance" } else { "SOME FIGURES OUTSIDE TOLERANCE" });
    Ok(ok)
}
