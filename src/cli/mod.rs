//! The command line: one subcommand per file.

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
    /// Validate the spiking model against the rate model (V1–V5); non-zero exit on failure.
    Validate(validate::ValidateArgs),
}

pub fn main() -> anyhow::Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Command::Run(a) => run::run(a),
        Command::Validate(a) => {
            if !validate::run(a)? {
                std::process::exit(1);
            }
            Ok(())
        }
    }
}
