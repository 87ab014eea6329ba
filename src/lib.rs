//! spikenav: the navigation model of Strösslin & Gerstner (2003) as a rate model and as a
//! spiking network whose dopamine-gated STDP tags are the eligibility trace.
//!
//! Layout (the arrows point down): `config` describes a model; `task` and `cells` know nothing
//! of either model; `rate` and `spiking` implement [`task::Agent`] and report typed records to a
//! [`task::Recorder`]; `record` stores them in HDF5; `experiment` and `validate` reach the
//! models only through config, the trait and the recorder.
//!
//! Front ends (the command line, the Python package, your programs) enter through [`api`]:
//! load a model, run an agent, an experiment, a protocol, validate — typed results in memory.

pub mod api;
pub mod bench;
pub mod brzosko;
pub mod cells;
pub mod cli;
pub mod config;
pub mod experiment;
pub mod lab;
pub mod rate;
pub mod record;
pub mod rng;
pub mod shadow;
pub mod simulation;
pub mod spiking;
pub mod stats;
pub mod task;
pub mod validate;
