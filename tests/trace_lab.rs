//! The trace lab (docs/model.md §8) against closed forms: the eligibility window of the exponential
//! kernel, the rise–decay kernel's c(t), e(t) and peak time, the dopamine baseline, weight
//! bounds, LTD on pre spikes, the shape result, and strict protocol files. Every run goes
//! through `spikenav::lab`, i.e. the network's `PlasticSynapses`.

use spikenav::lab::{self, window_closed_form, Protocol};
use spikenav::spiking::plasticity::StdpParams;
use std::path::Path;

fn load(name: &str, set: &[&str]) -> Protocol {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("protocols").join(name);
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    Protocol::load(&path, &set).unwrap_or_else(|e| panic!("{name}: {e}")).0
}

/// Δw of synapse (0, 0) per swept value, for variant `name`.
fn window(p: &Protocol, name: &str) -> Vec<f64> {
    let res = lab::run_all(p).unwrap();
    let v = res.iter().find(|v| v.name == name).unwrap();
    v.traces.iter().map(|t| t.delta_w[0]).collect()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// docs/model.md §8's closed form, exponential kernel, every delay of protocols/window.toml: ≤ 1e-9.
#[test]
fn exponential_window_matches_closed_form() {
    let p = load("window.toml", &[]);
    let r = &p.rule;
    let got = window(&p, "exponential");
    let delays = &p.sweep.as_ref().unwrap().values;
    for (&d, &dw) in delays.iter().zip(&got) {
        let want = window_closed_form(r.a_plus, r.tau_plus_ms, r.tau_c_ms, r.tau_d_ms, p.eta_s, 1.0, 10.0, d);
        assert!(rel(dw, want) <= 1e-9, "D = {d}: {dw} vs {want} ({:e})", rel(dw, want));
    }
    // The ratios to D = 0 of docs/model.md §8 (to their printed precision).
    let at0 = got[1];
    for (k, want) in [(0, 0.0067), (2, 0.74), (3, 0.55), (4, 0.37), (5, 0.14), (6, 0.0067)] {
        assert!((got[k] / at0 - want).abs() < 0.006, "D = {}: {} vs {want}", delays[k], got[k] / at0);
    }
}

/// The rise–decay kernel after one unit event: c(t) = k (e^{−t/τ_c} − e^{−t/τ_rise}) and
/// e(t) = e^{−t/τ_rise} on the grid, peak at t* = 0.52 s for τ_rise 0.3 s, τ_c 1 s.
#[test]
fn rise_decay_tag_matches_closed_form_and_peaks_at_t_star() {
    // Pairing with Δt = 0 would be ambiguous; a pre spike at 0 and a post spike at 1000 ms far
    // apart gives a tiny tag, so drive the tag directly: pre at 999.99, post at 1000 (x ≈ 1).
    let p = load(
        "window.toml",
        &["rule.tag_kernel=rise_decay", "pairing.delta_t_ms=0.0", "record_dt_ms=1.0", "dopamine_burst.amount=0.0"],
    );
    let tr = &lab::run(&p.resolve(&p.variant_list()[1], Some(0.0)).unwrap());
    let (tc, tr_) = (p.rule.tau_c_ms, p.rule.tau_rise_ms);
    let k = tc / (tc - tr_);
    let t_event = 1000.0;
    let (mut best, mut best_t) = (f64::MIN, 0.0);
    for (n, &t) in tr.time_ms.iter().enumerate() {
        let s = t - t_event;
        let (c, e) = (tr.c[n], tr.e[n]);
        if s < 0.0 {
            assert_eq!(c, 0.0);
            continue;
        }
        let want_c = k * ((-s / tc).exp() - (-s / tr_).exp());
        let want_e = (-s / tr_).exp();
        assert!((c - want_c).abs() <= 1e-12 * k, "c at {s}: {c} vs {want_c}");
        assert!((e - want_e).abs() <= 1e-12, "e at {s}: {e} vs {want_e}");
        if c > best {
            best = c;
            best_t = s;
        }
    }
    let t_star = (tc / tr_).ln() * tc * tr_ / (tc - tr_);
    assert!((t_star - 516.0).abs() < 1.0, "t* = {t_star}");
    assert!((best_t - t_star).abs() <= 1.0, "peak at {best_t}, t* = {t_star}");
    let kernel = StdpParams::from_rule(&p.resolve(&p.variant_list()[1], None).unwrap().rule).kernel;
    assert!((kernel.peak_ms(tc) - t_star).abs() < 1e-9);
}

/// The shape result of docs/model.md §8 on protocols/window.toml: the exponential Δw is largest at D = 0
/// and falls monotonically; the rise–decay Δw at 0.6 s and 1 s is above its value at D = 0,
/// at least 5× its value at 5 s, and ≈ 0 at −1 s.
#[test]
fn shape_result_exponential_monotone_rise_decay_opens_late() {
    let p = load("window.toml", &[]);
    let d = &p.sweep.as_ref().unwrap().values;
    assert_eq!(d, &[-1000.0, 0.0, 300.0, 600.0, 1000.0, 2000.0, 5000.0]);
    let ex = window(&p, "exponential");
    let max = ex.iter().cloned().fold(f64::MIN, f64::max);
    assert_eq!(ex[1], max, "exponential: largest at D = 0: {ex:?}");
    assert!(ex[1..].windows(2).all(|w| w[1] < w[0]), "exponential: monotone for D ≥ 0: {ex:?}");
    let rd = window(&p, "rise_decay");
    assert!(rd[3] > rd[1] && rd[4] > rd[1], "rise_decay: 0.6 s and 1 s above D = 0: {rd:?}");
    assert!(rd[3] >= 5.0 * rd[6] && rd[4] >= 5.0 * rd[6], "rise_decay: ≥ 5× the value at 5 s: {rd:?}");
    let peak = rd.iter().cloned().fold(f64::MIN, f64::max);
    assert!(rd[0].abs() < 0.01 * peak, "rise_decay: ≈ 0 at −1 s: {rd:?}");
}

/// Baseline b without dopamine: dw/dt = −η_s b c, so one tag c_0 gives Δw = −η_s b c_0 τ_c;
/// and below-baseline dopamine turns an LTD tag (c < 0) into a weight increase (NEST).
#[test]
fn dopamine_baseline_pulls_weights_by_minus_b_c() {
    let b = 0.01;
    let p = load("window.toml", &[&format!("rule.dopamine_baseline={b}"), "dopamine_burst.amount=0.0"]);
    let p = p.resolve(&p.variant_list()[0], Some(0.0)).unwrap();
    let tr = lab::run(&p);
    let c0 = p.rule.a_plus * (-10.0 / p.rule.tau_plus_ms).exp();
    // The tag starts at the post spike (1010 ms) and decays to the end of the run.
    let span = p.duration_ms - 1010.0;
    let want = -p.eta_s * b * c0 * p.rule.tau_c_ms * (1.0 - (-span / p.rule.tau_c_ms).exp());
    assert!(rel(tr.delta_w[0], want) < 1e-9, "{} vs {want}", tr.delta_w[0]);
    // Post first, then pre: an LTD tag; with D = 0 < b the weight grows.
    let p = load(
        "window.toml",
        &[
            &format!("rule.dopamine_baseline={b}"),
            "dopamine_burst.amount=0.0",
            "pairing.delta_t_ms=-10.0",
            "rule.a_minus=0.5",
        ],
    );
    let tr = lab::run(&p.resolve(&p.variant_list()[0], Some(0.0)).unwrap());
    assert!(tr.c.iter().any(|&c| c < 0.0));
    assert!(tr.delta_w[0] > 0.0, "below-baseline dopamine on an LTD tag: Δw = {}", tr.delta_w[0]);
}

/// Weight bounds hold whenever the weight is updated, in both dopamine modes; without bounds
/// the same protocol leaves them.
#[test]
fn weight_bounds_clip_the_weight() {
    for mode in ["decaying", "pulse"] {
        let free = load("window.toml", &[&format!("rule.dopamine=\"{mode}\"")]);
        let free = lab::run(&free.resolve(&free.variant_list()[0], Some(300.0)).unwrap());
        let top = free.delta_w[0] / 2.0;
        assert!(top > 0.0);
        let p =
            load("window.toml", &[&format!("rule.dopamine=\"{mode}\""), &format!("rule.weight_bounds=[-1.0, {top}]")]);
        let tr = lab::run(&p.resolve(&p.variant_list()[0], Some(300.0)).unwrap());
        assert_eq!(tr.delta_w[0], top, "{mode}: Δw clipped at w_max");
        assert!(tr.w.iter().all(|&w| w <= top), "{mode}: recorded w within bounds");
        assert!(free.w.iter().any(|&w| w > top), "{mode}: the free run exceeds the bound");
    }
}

/// LTD on pre spikes: post then pre Δt later gives c = −A_- e^{−Δt/τ_-} (A_+ x adds nothing:
/// the pre trace is 0 at the post spike).
#[test]
fn ltd_on_pre_spikes_matches_closed_form() {
    let p = load("window.toml", &["pairing.delta_t_ms=-15.0", "rule.a_minus=0.4", "record_dt_ms=1.0"]);
    let p = p.resolve(&p.variant_list()[0], Some(2000.0)).unwrap();
    let tr = lab::run(&p);
    // Post at 985, pre at 1000: the record at 1000 ms holds the tag just after the pre spike.
    let n = tr.time_ms.iter().position(|&t| t == 1000.0).unwrap();
    let want = -0.4 * (-15.0f64 / 20.0).exp();
    assert!(rel(tr.c[n], want) < 1e-12, "{} vs {want}", tr.c[n]);
    assert!(tr.y[n] > 0.0 && (tr.x[n] - 1.0).abs() < 1e-12, "y {} x {}", tr.y[n], tr.x[n]);
    // Without A_- the same pairing leaves the tag at 0.
    let p0 = load("window.toml", &["pairing.delta_t_ms=-15.0", "record_dt_ms=1.0"]);
    let tr0 = lab::run(&p0.resolve(&p0.variant_list()[0], Some(2000.0)).unwrap());
    assert!(tr0.c.iter().all(|&c| c == 0.0));
}

/// Protocol files are strict: unknown keys, non-finite numbers and out-of-range values are
/// refused with the field, the value and the allowed range.
#[test]
fn protocol_errors_name_field_value_and_range() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("protocols/window.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let err = |set: &[&str]| {
        let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
        Protocol::from_toml_str(&text, &set).unwrap_err().to_string()
    };
    let e = err(&["rule.tau_c_ms=-5.0"]);
    assert!(e.contains("rule.tau_c_ms") && e.contains("-5") && e.contains("≥ 0"), "{e}");
    let e = err(&["rule.tau_d_ms=inf"]);
    assert!(e.contains("rule.tau_d_ms") && e.contains("inf") && e.contains("finite"), "{e}");
    let e = err(&["w_initial=-inf"]);
    assert!(e.contains("w_initial") && e.contains("-inf") && e.contains("finite"), "{e}");
    let e = err(&["eta_s=nan"]);
    assert!(e.contains("eta_s") && e.contains("NaN"), "{e}");
    let e = err(&["rule.tau_rise_ms=2000.0"]);
    assert!(e.contains("rule.tau_rise_ms") && e.contains("2000") && e.contains("tau_c_ms = 1000"), "{e}");
    let e = err(&["dopamine_burst.delay_ms=-1500.0"]);
    assert!(e.contains("dopamine_burst.delay_ms") && e.contains("-1500"), "{e}");
    let e = err(&["rule.weight_bounds=[1.0, 0.0]"]);
    assert!(e.contains("rule.weight_bounds"), "{e}");
    let e = err(&["rule.dopamine=\"pulse\"", "rule.dopamine_baseline=0.1"]);
    assert!(e.contains("rule.dopamine_baseline") && e.contains("pulse"), "{e}");
    let e = err(&["no_such_key=1"]);
    assert!(e.contains("no_such_key"), "{e}");
    let typo = text.replace("a_minus = 0.0", "a_minuss = 0.0");
    let e = Protocol::from_toml_str(&typo, &[]).unwrap_err().to_string();
    assert!(e.contains("a_minuss"), "{e}");
    // A sweep value out of range is refused before anything runs.
    let e = err(&["sweep.values=[0.0, 1e9]"]);
    assert!(e.contains("dopamine_burst.delay_ms") && e.contains("1000000000"), "{e}");
}
