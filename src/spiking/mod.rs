//! The spiking implementation (SPEC §4): the same task and algorithm as [`crate::rate`], with
//! Poisson place cells, LIF action cells on a lateral ring, and dopamine-gated STDP tags as the
//! eligibility trace. One module per job:
//!
//! | module | what lives there |
//! |---|---|
//! | [`lif`] | LIF action cells: exact integration, f–I curve and its inverse |
//! | [`poisson`] | place-cell Poisson trains, drawn exactly; the action cells' background input |
//! | [`ring`] | lateral ring (Mexican hat) and the drive of the generalisation phase: the cue that selects where the ring's bump forms, or the imposed profile |
//! | [`plasticity`] | PC→AC weights, STDP tags (the trace), dopamine (δ̂), κ |
//! | [`readout`] | Q̂ from evaluation-phase counts |
//! | [`network`] | one phase of the theta cycle, step by step |
//! | [`agent`] | [`SpikingAgent`]: the theta cycle as an [`crate::agent::Agent`] |

//!
//! SPEC §4's list of what a spiking implementation needs, and where each lives (all options of
//! `[spiking]` in `models/spiking.toml`, with their measured figures there):
//!
//! - evaluation baseline ≈100 Hz and gain ≈150 Hz per unit of Q: `baseline_rate_hz`,
//!   `gain_hz_per_q`; the bias is the closed-form inverse f–I curve of the baseline ([`lif`]);
//! - Q̂ by the analytic inverse f–I curve, then σ_AC smoothing: [`readout`], `smooth_q`;
//! - synaptic currents zeroed and membrane phases redrawn at each evaluation:
//!   `reset_at_evaluation` (and `reset_at_generalisation` for the bump phase);
//! - PC→AC current off in the generalisation phase, pre traces still running:
//!   `pc_current_in_generalisation`; tags grow only in that phase ([`network::Phase`]);
//! - η_s = η/κ with κ analytic ([`plasticity::StdpParams::expected_tag_per_unit`]), checked
//!   against simulated tags in `tests/spiking_kappa.rs`: `eta_from_kappa`;
//! - the bump made by the ring (an attractor; weak broad cue, theta reset): `generalisation`,
//!   `ring_*`, `cue_*`; the imposed profile as `generalisation = "imposed"` ([`ring`]);
//! - background input so counts are noisy rate estimates, not a quantiser: `background_*`
//!   ([`poisson::Background`]); the analytic read-out control `readout = "analytic"`;
//! - signed weights in rate-model units (mapping in [`agent`]); dopamine pulse or decaying
//!   (`dopamine`, `tau_d_ms`); τ_c = 0 gives tags that hold only the current cycle.

/// Run `$avx2` (a call of a `#[target_feature(enable = "avx2")]` twin, compiled without FMA so
/// its results are bit-identical) when the CPU has AVX2, and `$fallback` otherwise. The one
/// place the runtime CPU check lives; it returns from the calling function.
macro_rules! dispatch_avx2 {
    ($avx2:expr, $fallback:expr) => {{
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: the CPU supports AVX2, checked just above.
                return unsafe { $avx2 };
            }
        }
        $fallback
    }};
}

pub mod agent;
pub mod lif;
pub mod network;
pub mod plasticity;
pub mod poisson;
pub mod readout;
pub mod ring;

pub use agent::SpikingAgent;
