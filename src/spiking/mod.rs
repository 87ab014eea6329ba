//! The spiking implementation (docs/model.md §4): the same task and algorithm as [`crate::rate`], with
//! Poisson place cells, LIF action cells on a lateral ring, and dopamine-gated STDP tags as the
//! eligibility trace. One module per job:
//!
//! | module | what lives there |
//! |---|---|
//! | [`lif`] | LIF action cells: exact integration, f–I curve and its inverse |
//! | [`poisson`] | place-cell Poisson trains, drawn exactly; the action cells' background input |
//! | [`lateral`] | lateral ring (Mexican hat) and the drive of the generalisation phase: the cue that selects where the ring's bump forms, or the imposed profile |
//! | [`plasticity`] | PC→AC weights, STDP tags (the trace), dopamine (δ̂), κ |
//! | [`calibration`] | calibration by credit: the credit profile k_n, η_s, the rate twin's trace |
//! | [`dopamine_delay`] | dopamine scheduled D after δ̂ (reward delay, docs/model.md §9) |
//! | [`readout`] | Q̂ from evaluation-phase counts |
//! | [`network`] | one phase of the theta cycle, step by step |
//! | [`theta`] | what the place cells do in the bump phase (silent, spikes without current, current) and the pairing κ is computed for |
//! | [`build`] | the network a model describes, for the agent and the bench |
//! | [`agent`] | [`SpikingAgent`]: the theta cycle as an [`crate::task::Agent`] |
//! | [`monitor`] | synapse monitors: tag and weight of chosen synapses at phase boundaries |

//!
//! docs/model.md §4's list of what a spiking implementation needs, and where each lives (all options of
//! `[spiking]` in `models/spiking.toml`, with their measured figures there):
//!
//! - evaluation baseline ≈100 Hz and gain ≈150 Hz per unit of Q: `baseline_rate_hz`,
//!   `gain_hz_per_q`; the bias is the closed-form inverse f–I curve of the baseline ([`lif`]);
//! - Q̂ by the analytic inverse f–I curve, then σ_AC smoothing: [`readout`], `smooth_q`;
//! - synaptic currents zeroed and membrane phases redrawn at each evaluation:
//!   `reset_at_evaluation` (and `reset_at_generalisation` for the bump phase);
//! - the place cells in the generalisation phase: silent (theta gating; the pre traces of the
//!   evaluation decay through it), spiking without current (a device), or with current:
//!   `place_cells_in_generalisation` ([`theta`]); tags grow only in that phase;
//! - η_s from the credit profile ([`calibration`]; η/κ for the exponential tag, with κ closed
//!   form in the rule over the bump the calibration measures, [`calibration::kappa`]),
//!   checked against simulated tags in `tests/spiking_kappa.rs` and `tests/credit_profile.rs`:
//!   `eta_from_kappa`;
//! - the bump made by the ring (an attractor; weak broad cue, theta reset): `generalisation`,
//!   `ring_*`, `cue_*`; the imposed profile as `generalisation = "imposed"` ([`lateral`]);
//! - background input so counts are noisy rate estimates, not a quantiser: `background_*`
//!   ([`poisson::Background`]); the analytic read-out control `readout = "analytic"`;
//! - signed weights in rate-model units (mapping in [`agent`]); dopamine pulse or decaying
//!   (`dopamine`, `tau_d_ms`); τ_c = 0 gives tags that hold only the current cycle.

/// `$avx2` (a call of a `#[target_feature(enable = "avx2")]` twin, compiled without FMA so its
/// results are bit-identical) when [`avx2_enabled`], else `$fallback`: an `if`/`else`
/// expression, the one place the runtime CPU check lives. Only the transposed dopamine axpy
/// (`plasticity::simd`) holds intrinsics; the other twins compile portable loops for AVX2.
#[cfg(target_arch = "x86_64")]
macro_rules! dispatch_avx2 {
    ($avx2:expr, $fallback:expr) => {{
        if $crate::spiking::avx2_enabled() {
            // SAFETY: the CPU supports AVX2 (`avx2_enabled` checked it).
            unsafe { $avx2 }
        } else {
            $fallback
        }
    }};
}

#[cfg(not(target_arch = "x86_64"))]
macro_rules! dispatch_avx2 {
    ($avx2:expr, $fallback:expr) => {{
        $fallback
    }};
}

/// The environment variable that forces the portable (non-AVX2) kernels when set to anything
/// but `0` or empty: `SPIKENAV_PORTABLE=1 spikenav …`. The test command runs a model both ways
/// and checks that the run files are identical (`tests/portable_path.rs`).
pub const PORTABLE_ENV: &str = "SPIKENAV_PORTABLE";

/// Whether the AVX2 twins run: the CPU has AVX2 and [`PORTABLE_ENV`] does not force the
/// portable path. Decided once per process.
#[cfg(target_arch = "x86_64")]
#[inline]
pub fn avx2_enabled() -> bool {
    use std::sync::atomic::{AtomicU8, Ordering};
    static STATE: AtomicU8 = AtomicU8::new(0); // 0 unknown, 1 AVX2, 2 portable
    match STATE.load(Ordering::Relaxed) {
        1 => true,
        2 => false,
        _ => {
            let forced = std::env::var(PORTABLE_ENV).is_ok_and(|v| !v.is_empty() && v != "0");
            let on = !forced && std::arch::is_x86_feature_detected!("avx2");
            STATE.store(if on { 1 } else { 2 }, Ordering::Relaxed);
            on
        }
    }
}

/// Whether the AVX2 twins run (never off x86-64).
#[cfg(not(target_arch = "x86_64"))]
pub fn avx2_enabled() -> bool {
    false
}

pub mod agent;
pub mod build;
pub mod calibration;
pub mod dopamine_delay;
pub mod lateral;
pub mod lif;
pub mod monitor;
pub mod network;
pub mod plasticity;
pub mod poisson;
pub mod readout;
pub mod theta;

pub use agent::SpikingAgent;
