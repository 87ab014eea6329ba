//! PC→AC synapses (docs/model.md §4, §8): signed weights w_ij, dopamine-gated STDP tags c_ij (the
//! eligibility trace) and the pre/post STDP traces, all event-driven and exact.
//!
//! - Pre trace x_j (τ_+) jumps by 1 at each spike of place cell j; post trace y_i (τ_-) by 1 at
//!   each spike of action cell i.
//! - Tag: on a post spike of i, `c_ij += A_+ · x_j` for every j; optionally, on a pre spike of j,
//!   `c_ij −= A_- · y_i` for every i. Between events the tag kernel decays c (exponential:
//!   `dc/dt = −c/τ_c`).
//! - Dopamine: a pulse `w_ij += η_s · δ̂ · c_ij`, or ([`DopamineMode::Decaying`]) a concentration
//!   `D(t)` decaying with τ_d and `dw_ij/dt = η_s · D(t) · c_ij(t)`.
//!
//! One file per job:
//!
//! | file | what lives there |
//! |---|---|
//! | [`rule`] | the rule: parameters from the model, traces, tag kernel, dopamine, κ — scalar formulas |
//! | [`synapses`] | [`PlasticSynapses`]: the rule applied to the N_AC × N_PC matrices, exact between events |
//! | `deferred` | the block replay log of pulse mode, and the "same operations, same order" invariant |
//! | `simd` | the dense kernels (AVX2 where the CPU has it, bit-identical to the portable loops) |
//!
//! A new tag kernel or dopamine mode is a change to [`rule`] (and its config key); the engine
//! sees only kernel components and the rule's scalar formulas.

pub(crate) mod deferred;
pub mod rule;
pub(crate) mod simd;
pub mod synapses;

pub use crate::config::spiking::DopamineMode;
pub use rule::{Component, Components, Dopamine, ExpTrace, Pairing, StdpParams, TagKernel, REBASE_EXPONENT};
pub use simd::axpy;
pub use synapses::{PlasticSynapses, SynapseOps};
