//! `spikenav validate [--quick] [--seed S] [--out FILE.h5]`: V1–V6 as a table with tolerances;
//! exit status non-zero when a figure is outside its tolerance. `--mutations`: the mutation
//! table (the shipped model and each broken model of `validate::mutations`); exit status
//! non-zero unless the shipped model passes every figure and every mutation fails one.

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
    /// Base seed of the plan (replicate r uses the streams of (seed, r)); default 2003.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Run the mutation table instead: the model and each broken model through the same plan.
    #[arg(long)]
    pub mutations: bool,
    /// With --mutations: only this mutation (repeatable; default every one).
    #[arg(long = "mutation", value_name = "NAME", requires = "mutations")]
    pub mutation: Vec<String>,
    /// With --mutations: stop each mutation at its first failing stage (cheap stages V2, V3
    /// first, then V1, then V4–V6); the table then says "not run" for the rest.
    #[arg(long, requires = "mutations")]
    pub fail_fast: bool,
    /// Write the figures and series (or the mutation table) to this HDF5 file.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Replace an existing `--out` (only once the new file is complete).
    #[arg(long, requires = "out")]
    pub force: bool,
    /// Override a model parameter (repeatable).
    #[arg(long = "set", value_name = "KEY.PATH=VALUE")]
    pub set: Vec<String>,
}

/// Returns whether every figure passed (with --mutations: whether the table tells every
/// mutation from the shipped model).
pub fn run(a: ValidateArgs) -> Result<bool> {
    if let Some(out) = &a.out {
        api::check_output(out, "--out", a.force)?;
    }
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let t0 = Instant::now();
    let plan = if a.quick { "quick" } else { "full" };
    let progress = |stage: &str| eprintln!("[{:6.1} s] {stage}", t0.elapsed().as_secs_f64());
    if a.mutations {
        let table =
            api::validate_mutations(&a.model, &a.set, a.quick, a.seed, &a.mutation, a.fail_fast, threads, progress)?;
        // Written before anything is printed (a closed pipe ends the process at the first print).
        if let Some(out) = &a.out {
            api::save_mutations(out, &table, &a.model, &a.set, a.quick, a.force)?;
        }
        println!("mutation table ({plan}) of {} in {:.1} s", a.model.display(), t0.elapsed().as_secs_f64());
        print!("{}", table.markdown());
        if let Some(out) = &a.out {
            println!("wrote {}", out.display());
        }
        let ok = table.tells_every_mutation();
        println!(
            "{}",
            if ok {
                "every mutation fails a figure, the model passes all"
            } else {
                "THE TABLE DOES NOT TELL EVERY MUTATION"
            }
        );
        return Ok(ok);
    }
    let outcome = api::validate_seeded(&a.model, &a.set, a.quick, a.seed, threads, progress)?;
    if let Some(out) = &a.out {
        outcome.save_to(out, a.force)?;
    }
    println!("validation ({plan}) of {} in {:.1} s", a.model.display(), t0.elapsed().as_secs_f64());
    print!("{}", outcome.report.table());
    if let Some(out) = &a.out {
        println!("wrote {}", out.display());
    }
    let ok = outcome.passed();
    println!("{}", if ok { "all figures within tolerance" } else { "SOME FIGURES OUTSIDE TOLERANCE" });
    Ok(ok)
}
