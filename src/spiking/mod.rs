//! The spiking implementation (SPEC §4): the same task and algorithm as [`crate::rate`], with
//! Poisson place cells, LIF action cells on a lateral ring, and dopamine-gated STDP tags as the
//! eligibility trace. One module per job:
//!
//! | module | what lives there |
//! |---|---|
//! | [`lif`] | LIF action cells: exact integration, f–I curve and its inverse |
//! | [`poisson`] | place-cell Poisson trains, drawn exactly |
//! | [`ring`] | lateral ring weights and the cue drive of the generalisation bump |
//! | [`plasticity`] | PC→AC weights, STDP tags (the trace), dopamine (δ̂), κ |
//! | [`readout`] | Q̂ from evaluation-phase counts |
//! | [`network`] | one phase of the theta cycle, step by step |
//! | [`agent`] | [`SpikingAgent`]: the theta cycle as an [`crate::agent::Agent`] |

pub mod agent;
pub mod lif;
pub mod network;
pub mod plasticity;
pub mod poisson;
pub mod readout;
pub mod ring;

pub use agent::SpikingAgent;
