//! # `spikenav::api`: the library face
//!
//! Everything a front end needs, in five calls; the command line (`spikenav run`, …), the
//! Python package (`import spikenav`) and your own Rust programs all enter here, so a run made
//! from any of them is the same run.
//!
//! | call | returns |
//! |---|---|
//! | [`Model::load`]`(path, &["learning.tau_c_ms=1000"])` | a validated [`Model`], or a [`ModelError`] naming field, value and allowed range |
//! | [`run()`]`(&model, &RunOptions, progress)` | a [`RunResult`]: per-trial latencies, the step table, weights, tags, spikes, maps, synapse monitors, in memory; [`RunResult::save`] writes the run file |
//! | [`run_to_file`]`(&model, &RunOptions, path, force, progress)` | the [`TrialSummary`], with the run streamed into a run file (spikes never held in memory) |
//! | [`read_run`]`(path)` | the [`RunResult`] of an existing run file |
//! | [`experiment()`]`(path, &ExperimentOptions, progress)` | an [`ExperimentOutcome`]: what ran and the summary as columns; [`axis`]`("learning.tau_c_ms", &["100", "448"])` in [`ExperimentOptions::axes`] sweeps as `--axis` does |
//! | [`protocol()`]`(path, &overrides)` | a [`ProtocolResult`]: the trace lab's traces and Δw per variant and sweep value |
//! | [`validate()`]`(path, &overrides, quick, threads, stage)` | a [`ValidationOutcome`]: V1–V5 figures with their tolerances |
//!
//! ```no_run
//! use spikenav::api::{self, Control, Model, RunOptions, SpikeTrials};
//! let model = Model::load("models/spiking.toml".as_ref(), &["learning.tau_c_ms=1000".into()])?;
//! let opts = RunOptions { trials: 10, record_spikes: Some(SpikeTrials::List(vec![1, 10])), ..RunOptions::default() };
//! let result = api::run(&model, &opts, |_| Control::Continue)?;
//! println!("latencies {:?}", result.latency());
//! result.save("results/run.h5".as_ref())?;
//! # anyhow::Ok(())
//! ```
//!
//! Rules every call keeps: nothing here prints, draws a progress bar, reads the environment or
//! exits. Recording is declared up front ([`RunOptions`]); results come back owned, their
//! columns named as the run file's datasets ([`RunResult::datasets`]), so a file read back and a
//! run held in memory read alike. Long calls take a progress callback that answers
//! [`Control::Stop`] to give up (the caller decides what a bar or Ctrl-C means); a stopped call
//! returns the error [`Stopped`] and finishes no file. Same model, seed and options give
//! bit-identical results whichever front end asked.

pub mod datasets;
pub mod experiment;
pub mod model;
pub mod protocol;
pub mod run;
pub mod validate;

pub use crate::record::output::{check_output, OutputExists};
pub use crate::record::rename::NameTaken;
pub use crate::task::record::Population;
pub use crate::task::{Control, Stopped, TrialSummary};
pub use datasets::{Dataset, Values};
pub use experiment::{axis, experiment, Axis, ExperimentOptions, ExperimentOutcome, ExperimentProgress};
pub use model::{Model, ModelError};
pub use protocol::{protocol, ProtocolResult};
pub use run::{read_run, run, run_to_file, Progress, RunOptions, RunResult, SpikeTrain, SpikeTrials};
pub use validate::{save_mutations, validate, validate_mutations, validate_seeded, ValidationOutcome};
