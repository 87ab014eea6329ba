//! κ: the expected tag c_ij per unit of ²r_i · r_j, `delay_ms` after the end of one
//! generalisation phase of length T = `t_gen_ms`, for the bump's post spikes as the calibration
//! measured them ([`BumpProfile`]) and place cell j doing what `pairing` says. The rule and the
//! pairing enter in closed form; the part of the tag added at time s of the phase has decayed by
//! `e^{−(T + delay − s)/τ_c}` at the dopamine time. Checked against simulated tags in
//! `tests/spiking_kappa.rs` and `tests/credit_profile.rs`.
//!
//! [`Pairing::Independent`] (place cell j fires at `ρ_max r_j` through the phase,
//! independently of i): the pre trace runs through the evaluation phase, so it is stationary,
//! `⟨x⟩ = τ_+ ν_pre`, and each post spike adds `A_+ τ_+ ν_pre`; the post trace restarts at each
//! generalisation phase, so a pre spike at s subtracts `A_- ⟨y(s)⟩`:
//!
//! `κ = ρ_max (A_+ τ_+ ∫F(s) e^{−(T−s)/τ_c} ds − A_- ∫⟨y(s)⟩ e^{−(T−s)/τ_c} ds) e^{−delay/τ_c}`.
//!
//! [`Pairing::Silent`] (the place cells are silent in the phase, theta gating): the pre trace at
//! its start is what an evaluation phase of `t_eval_ms` left, in expectation
//! `X_0 = ρ_max r_j τ_+ (1 − e^{−T_eval/τ_+})` (x jumps by 1 per spike; what earlier cycles left,
//! `e^{−(T_gen + T_eval)/τ_+}` of their traces, is not counted: it credits earlier positions,
//! which the rate twin's trace does not), and then decays with τ_+ while i fires; no pre spike,
//! so no LTD term:
//!
//! `κ = ρ_max A_+ τ_+ (1 − e^{−T_eval/τ_+}) e^{−(T + delay)/τ_c} ∫F(s) e^{−q s} ds`,
//! `q = 1/τ_+ − 1/τ_c`.
//!
//! F(s) is the bump's post-spike rate per unit of ²r, so a bump whose profile is not σ_AC's
//! Gaussian still gives the tags' matrix sum Σ_ij c_ij its rate twin's Σ_ij ²r_i r_j. Each
//! formula is summed over the kernel's exponential components, each with its τ for τ_c and
//! weighted by its amp.

use super::bump::BumpProfile;
use crate::spiking::plasticity::{Component, Pairing, StdpParams};

/// `Σ_m amp_m pair_m · per(c_m)` for the kernel components c_m of `rule`: κ with `per = 1`; the
/// credit calibration weighs the components otherwise ([`super::Calibration`]).
pub fn per_unit(
    rule: &StdpParams,
    pairing: Pairing,
    rho_max_hz: f64,
    bump: &BumpProfile,
    t_gen_ms: f64,
    delay_ms: f64,
    per: impl Fn(&Component) -> f64,
) -> f64 {
    if let BumpProfile::Flat { rate_hz } = *bump {
        return flat_per_unit(rule, pairing, rho_max_hz, rate_hz, t_gen_ms, delay_ms, per);
    }
    let mut sum = 0.0;
    for c in rule.components().as_slice() {
        let inv = c.inv_tau;
        let after = (-delay_ms * inv).exp();
        let pair = match pairing {
            Pairing::Independent => {
                let ltp = rule.a_plus * rule.tau_plus_ms * bump.to_end(inv, t_gen_ms);
                let ltd = if rule.a_minus != 0.0 {
                    rule.a_minus * bump.post_trace_to_end(inv, rule.tau_minus_ms, t_gen_ms)
                } else {
                    0.0
                };
                (ltp - ltd) * after
            }
            Pairing::Silent { t_eval_ms } => {
                let x0 = rule.tau_plus_ms * -(-t_eval_ms / rule.tau_plus_ms).exp_m1();
                let q = 1.0 / rule.tau_plus_ms - inv;
                rule.a_plus * x0 * (-t_gen_ms * inv).exp() * bump.from_start(q, t_gen_ms) * after
            }
        };
        sum += c.amp * pair * per(c);
    }
    sum * rho_max_hz / 1000.0
}

/// [`per_unit`] for a bump firing at `f_bump_hz · ²r_i` through the phase, in closed form (a
/// phase of any length, ∞ too: the bench's unbounded window), operation for operation the
/// formula of the revisions that typed the bump rate into the model file, so that the override
/// reproduces their κ bit for bit.
fn flat_per_unit(
    rule: &StdpParams,
    pairing: Pairing,
    rho_max_hz: f64,
    f_bump_hz: f64,
    t_gen_ms: f64,
    delay_ms: f64,
    per: impl Fn(&Component) -> f64,
) -> f64 {
    // ∫_0^T e^{−a s} ds.
    let integral = |a: f64| if a.abs() < 1e-12 { t_gen_ms } else { (1.0 - (-a * t_gen_ms).exp()) / a };
    let mut sum = 0.0;
    for c in rule.components().as_slice() {
        let (tau, inv) = (c.tau_ms, c.inv_tau);
        let pair = match pairing {
            Pairing::Independent => {
                let w =
                    if tau > 0.0 { tau * (1.0 - (-t_gen_ms / tau).exp()) * (-delay_ms / tau).exp() } else { t_gen_ms };
                let v = (-(t_gen_ms + delay_ms) * inv).exp() * integral(1.0 / rule.tau_minus_ms - inv);
                rule.a_plus * rule.tau_plus_ms * w - rule.a_minus * rule.tau_minus_ms * (w - v)
            }
            Pairing::Silent { t_eval_ms } => {
                let x0 = rule.tau_plus_ms * (1.0 - (-t_eval_ms / rule.tau_plus_ms).exp());
                let q = 1.0 / rule.tau_plus_ms - inv;
                rule.a_plus * x0 * (-(t_gen_ms + delay_ms) * inv).exp() * integral(q)
            }
        };
        sum += c.amp * pair * per(c);
    }
    sum * (rho_max_hz / 1000.0) * (f_bump_hz / 1000.0)
}

/// κ (see the module doc).
pub fn expected_tag_per_unit(
    rule: &StdpParams,
    pairing: Pairing,
    rho_max_hz: f64,
    bump: &BumpProfile,
    t_gen_ms: f64,
    delay_ms: f64,
) -> f64 {
    per_unit(rule, pairing, rho_max_hz, bump, t_gen_ms, delay_ms, |_| 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::spiking::DopamineMode;
    use crate::spiking::plasticity::TagKernel;

    fn rule(a_minus: f64, tau_c_ms: f64, kernel: TagKernel) -> StdpParams {
        StdpParams {
            a_plus: 0.8,
            a_minus,
            tau_plus_ms: 17.0,
            tau_minus_ms: 23.0,
            tau_c_ms,
            kernel,
            dopamine: DopamineMode::Pulse,
            tau_d_ms: 200.0,
            dopamine_baseline: 0.0,
            weight_bounds: None,
        }
    }

    /// A flat bump sampled at a fine step gives the closed forms of the flat profile: the sums
    /// of the measured profile are the integrals they stand for (every pairing, LTD, kernel).
    #[test]
    fn measured_sums_converge_to_the_flat_closed_forms() {
        let (t_gen, dt, rate) = (50.0, 0.001, 211.0);
        let n = (t_gen / dt) as usize;
        let fine = BumpProfile::Measured { dt_ms: dt, per_step: vec![rate / 1000.0 * dt; n] };
        let flat = BumpProfile::Flat { rate_hz: rate };
        for kernel in [TagKernel::Exponential, TagKernel::RiseDecay { tau_rise_ms: 120.0 }] {
            for (a_minus, tau_c) in [(0.0, 448.0), (0.3, 448.0), (0.3, 1950.0), (0.0, 0.0)] {
                if tau_c == 0.0 && kernel != TagKernel::Exponential {
                    continue;
                }
                let r = rule(a_minus, tau_c, kernel);
                for pairing in [Pairing::Independent, Pairing::Silent { t_eval_ms: 50.0 }] {
                    for delay in [0.0, 50.0, 700.0] {
                        let (a, b) = (
                            expected_tag_per_unit(&r, pairing, 100.0, &fine, t_gen, delay),
                            expected_tag_per_unit(&r, pairing, 100.0, &flat, t_gen, delay),
                        );
                        assert!(
                            (a / b - 1.0).abs() < 1e-4,
                            "{kernel:?} A_- {a_minus} τ_c {tau_c} {pairing:?} d {delay}: {a} vs {b}"
                        );
                    }
                }
            }
        }
    }

    /// The silent pairing weighs a post spike at s by e^{−q s}: an early volley counts more than
    /// the same spikes late in the phase, by exactly that factor.
    #[test]
    fn silent_kappa_weighs_spikes_by_the_pre_traces_decay() {
        let r = rule(0.0, 448.0, TagKernel::Exponential);
        let one_at = |k: usize| {
            let mut per_step = vec![0.0; 500];
            per_step[k] = 1.0;
            BumpProfile::Measured { dt_ms: 0.1, per_step }
        };
        let p = Pairing::Silent { t_eval_ms: 50.0 };
        let (early, late) = (
            expected_tag_per_unit(&r, p, 100.0, &one_at(29), 50.0, 0.0),
            expected_tag_per_unit(&r, p, 100.0, &one_at(399), 50.0, 0.0),
        );
        let q: f64 = 1.0 / 17.0 - 1.0 / 448.0;
        assert!((early / late - (q * 37.0).exp()).abs() < 1e-9);
    }
}
