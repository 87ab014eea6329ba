//! The command line: one subcommand per file.

pub mod args;
pub mod bench;
pub mod bench_closed;
pub mod experiment;
pub mod merge;
pub mod protocol;
pub mod run;
pub mod table;
pub mod validate;

use clap::{Parser, Subcommand};

#[derive(Parser, Debug)]
#[command(
    name = "spikenav",
    version,
    about = "Spiking and rate-based RL navigation (Strösslin & Gerstner 2003) with dopamine-gated STDP eligibility traces"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Run one agent on the navigation task and write its run file.
    Run(run::RunArgs),
    /// Run an experiment (experiments/*.toml), or one shard of it, into an output folder.
    Experiment(experiment::ExperimentArgs),
    /// Build DIR/summary.h5 from the run files of a (sharded) experiment; fails if runs are missing.
    Merge(merge::MergeArgs),
    /// Compare two spikenav HDF5 files (summaries, run files) dataset by dataset and attribute by
    /// attribute; non-zero exit on a difference (`--ignore-provenance` for two builds' files).
    CompareSummaries(merge::CompareArgs),
    /// Validate the spiking model against the rate model (V1–V5); non-zero exit on failure.
    Validate(validate::ValidateArgs),
    /// Run the docs/model.md §7 reference performance workload.
    Bench(bench::BenchArgs),
    /// The trace lab (docs/model.md §8): drive a few plastic synapses with a protocol file.
    Protocol(protocol::ProtocolArgs),
    /// Print the run file's layout: every dataset, its axes, units and meaning (Markdown;
    /// docs/file-layout.md holds this table).
    Layout,
}

pub fn main() -> anyhow::Result<()> {
    main_from(std::env::args_os())
}

/// [`main`] with the arguments given (`args[0]` the program name): the Python package's
/// `spikenav` command runs the command line this way, from the same compiled core.
pub fn main_from<I, T>(args: I) -> anyhow::Result<()>
where
    I: IntoIterator<Item = T>,
    T: Into<std::ffi::OsString> + Clone,
{
    let cli = Cli::parse_from(args);
    match cli.command {
        Command::Run(a) => run::run(a),
        Command::Experiment(a) => experiment::run(a),
        Command::Merge(a) => merge::run(a),
        Command::CompareSummaries(a) => merge::compare(a),
        Command::Validate(a) => {
            if !validate::run(a)? {
                std::process::exit(1);
            }
            Ok(())
        }
        Command::Bench(a) => bench::run(a),
        Command::Protocol(a) => protocol::run(a),
        Command::Layout => {
            print!("{}", crate::record::schema::layout_table());
            Ok(())
        }
    }
}
