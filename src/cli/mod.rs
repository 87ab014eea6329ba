//! The command line: one subcommand per file.

pub mod bench;
pub mod run;
pub mod table;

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
    /// Run the SPEC §7 reference performance workload.
    Bench(bench::BenchArgs),
}

pub fn main() -> anyhow::Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Command::Run(a) => run::run(a),
        Command::Bench(a) => bench::run(a),
    }
}
