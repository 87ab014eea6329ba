//! V3 of docs/model.md §4 and the ring attractor: the generalisation-phase bump has its centre at a^x
//! and the width σ_AC of the rate model's profile ²r, the ring (not a per-cell current) makes
//! it, and it outlives a brief cue.

mod common;

use spikenav::rng::RunId;
use spikenav::spiking::calibration::Calibration;
use spikenav::spiking::SpikingAgent;
use spikenav::task::Agent;
use spikenav::task::NullRecorder;
use spikenav::validate::{fit_gaussian, profile_shape, BumpProfile};
use std::f64::consts::TAU;

/// What `cycles` generalisation phases at random a^x give: the mean profile aligned on a^x
/// (fitted: width σ deg, baseline, amplitude) and the per-cycle centre errors (deg, sorted).
struct Bump {
    sigma_deg: f64,
    /// Second-moment s.d. of the profile (deg), the width measure that does not assume a shape.
    sd_deg: f64,
    base_hz: f64,
    amp_hz: f64,
    peak_hz: f64,
    /// The amplitude F of σ_AC's Gaussian with the bump's mass, Σ f(Δ) / Σ e^{−Δ²/2σ_AC²} over
    /// the bins: the F for which the tags' matrix sum is κ's (κ takes the bump as F·²r).
    mass_hz: f64,
    centre_err_deg: Vec<f64>,
}

impl Bump {
    fn mean_err(&self) -> f64 {
        self.centre_err_deg.iter().sum::<f64>() / self.centre_err_deg.len() as f64
    }
    fn p95_err(&self) -> f64 {
        self.centre_err_deg[(0.95 * self.centre_err_deg.len() as f64) as usize]
    }
}

fn measure(set: &[&str], cycles: usize) -> Bump {
    let cfg = common::spiking_model(set);
    let mut agent = SpikingAgent::new(&cfg, RunId::new(5, 0));
    agent.set_learning_frozen(true);
    let mut rec = NullRecorder;
    agent.begin_trial(1, false, &mut rec);
    let mut bump = BumpProfile::new(agent.ring().len());
    for k in 0..cycles {
        // Directions between the cells' preferred ones too.
        let a_x = (k as f64 * 0.37).rem_euclid(TAU);
        agent.evaluate([40.0, 40.0], &mut rec);
        agent.act(a_x, &mut rec);
        bump.add(agent.ring(), agent.last_bump_rates(), a_x);
    }
    let mut errs = bump.centre_err_deg.clone();
    errs.sort_by(f64::total_cmp);
    let (offsets, profile) = (bump.offsets_deg(), bump.profile());
    let (sigma_deg, base_hz, amp_hz) = fit_gaussian(&offsets, &profile);
    let peak_hz = profile.iter().cloned().fold(0.0, f64::max);
    let s_ac = cfg.action_cells.sigma_ac_deg;
    let gauss: f64 = offsets.iter().map(|d| (-d * d / (2.0 * s_ac * s_ac)).exp()).sum();
    let mass_hz = profile.iter().sum::<f64>() / gauss;
    let sd_deg = profile_shape(&offsets, &profile).sd_deg;
    let b = Bump { sigma_deg, sd_deg, base_hz, amp_hz, peak_hz, mass_hz, centre_err_deg: errs };
    eprintln!(
        "{set:?}: width {:.1}° (s.d. {:.1}°), baseline {:.1} Hz, amplitude {:.0} Hz, peak {:.0} Hz, mass as F·²r {:.0} Hz, centre error mean {:.2}° p95 {:.1}°",
        b.sigma_deg,
        b.sd_deg,
        b.base_hz,
        b.amp_hz,
        b.peak_hz,
        b.mass_hz,
        b.mean_err(),
        b.p95_err()
    );
    b
}

/// The ring's bump is flat-topped with compact support, not Gaussian (docs/mechanisms.md), so its
/// width is judged by its second moment against ²r's (a Gaussian fit reads it ≈ 20 % wider).
#[test]
fn ring_bump_centre_and_width_match_a_x_and_sigma_ac() {
    let cfg = common::spiking_model(&[]);
    let sigma = cfg.action_cells.sigma_ac_deg;
    let b = measure(&[], 300);
    let offsets = BumpProfile::new(cfg.action_cells.n_ac).offsets_deg();
    let r2: Vec<f64> = offsets.iter().map(|d| (-d * d / (2.0 * sigma * sigma)).exp()).collect();
    let target = profile_shape(&offsets, &r2).sd_deg;
    assert!(b.mean_err() < 5.0, "bump centre off a^x by {:.2}° on average", b.mean_err());
    assert!(b.p95_err() < 12.0, "bump centre off a^x by {:.1}° (95th percentile)", b.p95_err());
    assert!((b.sd_deg / target - 1.0).abs() < 0.05, "bump s.d. {:.1}° vs ²r's {target:.1}°", b.sd_deg);
    // κ takes the bump as the calibration measured it: what must match the agent's bumps is
    // its mass, not its peak (the flat-topped bump carries more than peak·²r).
    let want = calibrated_mass_hz(&[]);
    assert!(
        (b.mass_hz - want).abs() < 0.03 * want,
        "bump mass as F·²r {:.0} Hz vs the calibration's {want:.1} Hz (κ uses it; peak {:.0} Hz)",
        b.mass_hz,
        b.peak_hz
    );
}

/// The bump's mass-equivalent rate (Hz) as the calibration of the model measured it.
fn calibrated_mass_hz(set: &[&str]) -> f64 {
    let cfg = common::spiking_model(set);
    Calibration::from_config(&cfg).bump().mass_rate_hz(cfg.theta.generalisation_ms)
}

/// Mutation check: with the ring weights at 0 the cue alone makes no bump. The cue only
/// selects: it brings a few cells at a^x to threshold at its end and leaves a handful of spikes
/// (measured: a tenth of a percent of the ring's mass), so the bump is the ring's work.
#[test]
fn no_ring_no_bump() {
    let on = measure(&[], 100);
    let off = measure(&["spiking.ring_excitation_mv=0", "spiking.ring_inhibition_mv=0"], 100);
    assert!(
        off.mass_hz < 0.05 * on.mass_hz,
        "ring off: the cue alone gives a bump of mass {:.1} Hz (F·²r) against {:.0} Hz with the ring",
        off.mass_hz,
        on.mass_hz
    );
}

/// The bump is the ring's own state: after the shipped 4 ms cue it persists for the rest of a
/// 200 ms phase with the ring, and dies without it.
#[test]
fn bump_persists_after_a_brief_cue() {
    let long = ["theta.generalisation_ms=200"];
    let on = measure(&long, 40);
    let off = measure(&[&long[..], &["spiking.ring_excitation_mv=0", "spiking.ring_inhibition_mv=0"]].concat(), 40);
    let want = calibrated_mass_hz(&[]);
    // Averaged over 200 ms of which 190 ms without the cue.
    assert!(on.peak_hz > 0.5 * want, "bump after a brief cue: peak {:.0} Hz averaged over the phase", on.peak_hz);
    assert!(on.mean_err() < 15.0, "bump drifted {:.1}° from a^x on average", on.mean_err());
    assert!(off.peak_hz < 0.2 * want, "ring off: {:.0} Hz after a brief cue", off.peak_hz);
}

/// `generalisation = "imposed"` (the model before the ring, kept as a control): each cell's
/// drive imposes the profile and the ring's connections are off for the phase, so the bump has
/// σ_AC's width and a^x's centre with the shipped ring, and the ring's weights do no work (at 0
/// the same bump). An earlier revision compensated the ring's mean input instead: with the
/// shipped attractor ring (900/130 mV) that gave a bump up to 77° off a^x, and the imposed
/// agent did not learn (2 of 40 seeds reached the criterion).
#[test]
fn imposed_bump_needs_no_ring() {
    let sigma = common::spiking_model(&[]).action_cells.sigma_ac_deg;
    let imposed = ["spiking.generalisation=imposed"];
    let on = measure(&imposed, 100);
    let off = measure(&[&imposed[..], &["spiking.ring_excitation_mv=0", "spiking.ring_inhibition_mv=0"]].concat(), 100);
    for (b, what) in [(&on, "shipped ring"), (&off, "ring weights 0")] {
        assert!(
            (b.sigma_deg - sigma).abs() < 0.1 * sigma,
            "imposed, {what}: width {:.1}° vs σ_AC {sigma}°",
            b.sigma_deg
        );
        assert!(b.mean_err() < 5.0, "imposed, {what}: centre off a^x by {:.2}°", b.mean_err());
    }
    assert!(
        (off.amp_hz / on.amp_hz - 1.0).abs() < 0.05,
        "imposed: amplitude {:.0} Hz without the ring's weights vs {:.0} Hz with them",
        off.amp_hz,
        on.amp_hz
    );
}

/// Mean cos(a^o − previous a^x) over `cycles` cycles with weights 0: how far the evaluation
/// after a bump points back at it.
fn carry_over(set: &[&str], cycles: usize) -> f64 {
    let cfg = common::spiking_model(set);
    let mut agent = SpikingAgent::new(&cfg, RunId::new(6, 0));
    agent.set_learning_frozen(true);
    let mut rec = NullRecorder;
    agent.begin_trial(1, false, &mut rec);
    let (mut sum, mut n) = (0.0, 0);
    let mut last: Option<f64> = None;
    for k in 0..cycles {
        let a_o = agent.evaluate([40.0, 40.0 + (k % 2) as f64], &mut rec);
        if let (Some(a_o), Some(a_x)) = (a_o, last) {
            sum += (a_o - a_x).cos();
            n += 1;
        }
        let a_x = (k as f64 * 2.39).rem_euclid(TAU);
        agent.act(a_x, &mut rec);
        last = Some(a_x);
    }
    sum / n as f64
}

/// `reset_at_evaluation`: with it (the default) an untrained agent's a^o after a bump is
/// unrelated to the bump's direction; without it the bump's leftover activity (membranes and
/// ring currents) points a^o back at the last action.
#[test]
fn evaluation_reset_removes_the_last_bump() {
    let on = carry_over(&[], 400);
    let off = carry_over(&["spiking.reset_at_evaluation=false"], 400);
    eprintln!("mean cos(a^o − last a^x): reset {on:.3}, no reset {off:.3}");
    // Measured 0.021 and 0.998; an unbiased a^o gives 0 ± 0.035 (s.d. of a mean of 400
    // cosines of a uniform angle): 4 s.d. either side.
    assert!(on.abs() < 0.15, "with the reset a^o still follows the last a^x: mean cos {on:.3}");
    assert!(off > 0.5, "without the reset a^o is unbiased (mean cos {off:.3}): the control sees nothing");
}

/// Fraction of `cycles` cue-less phases (cue_mv = 0) in which some cell fires at ≥ 30 % of
/// the default bump's mass rate: the ring ignited a bump on the background input alone.
fn ignition(set: &[&str], cycles: usize) -> f64 {
    let cfg = common::spiking_model(&[set, &["spiking.cue_mv=0"]].concat());
    let threshold = 0.3 * calibrated_mass_hz(&[]);
    let mut agent = SpikingAgent::new(&cfg, RunId::new(7, 0));
    agent.set_learning_frozen(true);
    let mut rec = NullRecorder;
    agent.begin_trial(1, false, &mut rec);
    let mut ignited = 0;
    for k in 0..cycles {
        agent.evaluate([40.0, 40.0], &mut rec);
        agent.act((k as f64 * 0.37).rem_euclid(TAU), &mut rec);
        if agent.last_bump_rates().iter().any(|&r| r >= threshold) {
            ignited += 1;
        }
    }
    ignited as f64 / cycles as f64
}

/// Without a cue the ring stays silent under the background input: it ignites in ≤ 5 % of
/// 50 ms phases and of 300 ms phases (measured 0 % of 500 and of 100), so the cue selects
/// where the bump forms rather than a bump forming anywhere.
#[test]
fn no_cue_no_bump() {
    let short = ignition(&[], 200);
    let long = ignition(&["theta.generalisation_ms=300"], 40);
    eprintln!("cue-less ignition: {:.1} % of 50 ms phases, {:.1} % of 300 ms phases", 100.0 * short, 100.0 * long);
    assert!(short <= 0.05, "cue-less 50 ms phases ignite a bump in {:.1} %", 100.0 * short);
    assert!(long <= 0.05, "cue-less 300 ms phases ignite a bump in {:.1} %", 100.0 * long);
}

/// The action cells' spike times of each bump phase, relative to its start.
#[derive(Default)]
struct BumpSpikes {
    times_ms: Vec<f64>,
}

impl spikenav::task::record::Recorder for BumpSpikes {
    fn step(&mut self, _: &spikenav::task::record::StepRecord) {}
    fn trial(&mut self, _: &spikenav::task::record::TrialRecord) {}
    fn spikes(&mut self, population: spikenav::task::record::Population, times_ms: &[f64], _: &[u64]) {
        if population == spikenav::task::record::Population::ActionCells {
            self.times_ms.extend_from_slice(times_ms);
        }
    }
}

/// The calibration's bump is what the agent's ring does: the agent's bump-phase post spikes,
/// each weighted by the decay `e^{−s/τ_+}` of the evaluation's pre trace at its time s in the
/// phase, per unit of ²r and of `∫_0^T e^{−s/τ_+} ds` (the silent mode's κ weighs them so), give
/// the calibration's weighted rate. It differs from the phase mean (most of the bump's spikes
/// come in its plateau, after the cue's early volley, when the pre traces have decayed): a κ
/// that took the phase mean would mis-credit by that much.
#[test]
fn trace_weighted_bump_rate_is_the_rings() {
    let cfg = common::spiking_model(&[]);
    let s = cfg.spiking.as_ref().unwrap();
    let (tau_p, t_gen) = (s.tau_plus_ms, cfg.theta.generalisation_ms);
    let mut agent = SpikingAgent::new(&cfg, RunId::new(5, 0));
    agent.set_learning_frozen(true);
    let (mut weighted, mut unit, mut count) = (0.0, 0.0, 0.0);
    for k in 0..300 {
        let a_x = (k as f64 * 0.37).rem_euclid(TAU);
        let mut rec = BumpSpikes::default();
        agent.begin_trial(1, true, &mut rec);
        agent.evaluate([40.0, 40.0], &mut rec);
        let start = agent.now_ms();
        rec.times_ms.clear();
        agent.act(a_x, &mut rec);
        let profile: f64 = agent.ring().profile(a_x).iter().sum();
        weighted += rec.times_ms.iter().map(|t| (-(t - start) / tau_p).exp()).sum::<f64>();
        count += rec.times_ms.len() as f64;
        unit += profile;
    }
    let per_ms = |x: f64| 1000.0 * x / unit;
    let got = per_ms(weighted) / (tau_p * (1.0 - (-t_gen / tau_p).exp()));
    let mean = per_ms(count) / t_gen;
    let want = Calibration::from_config(&cfg).bump().weighted_rate_hz(1.0 / tau_p, t_gen);
    eprintln!("bump rate weighted by the pre trace {got:.1} Hz (calibration {want:.1}), phase mean {mean:.1} Hz");
    assert!((got - want).abs() < 0.03 * want, "trace-weighted bump rate {got:.1} Hz vs the calibration's {want:.1}");
    assert!(
        (got / mean - 1.0).abs() > 0.05,
        "the pre trace's weighting does nothing: trace-weighted {got:.1} Hz vs mean {mean:.1} Hz"
    );
}
