//! Shadow mode wires the calibration's trace into the rate twin: a spiking model with the
//! rise–decay tag gets a twin whose trace has the same second order and the same credit per move
//! (`Calibration::rate_trace`), so along the run the twin's trace p follows the spiking tags c as
//! closely as the exponential twin follows exponential tags. Given the paper's exponential
//! p ← α p + ²r r instead, p leads the still-rising tags and the correlation falls.
//!
//! Measured (`/shadow/corr_tag_trace`, mean over the steps of 6 trials, seed 3): exponential
//! 0.880, rise–decay 0.898; with the twin given the exponential trace instead (the shadow
//! wiring broken) 0.820. `tests/credit_profile.rs` checks the calibration itself.

mod common;

use common::{run_ok, s, scratch};

/// Mean tag–trace correlation of a shadow run of the spiking model with `set`.
fn shadow_corr(name: &str, set: &[&str]) -> f64 {
    let out = scratch(name).join("run.h5");
    let mut args = vec!["run", concat!(env!("CARGO_MANIFEST_DIR"), "/models/spiking.toml"), "--shadow"];
    args.extend(["--trials", "6", "--seed", "3", "--force", "--out", s(&out)]);
    for kv in set {
        args.extend(["--set", kv]);
    }
    run_ok(&args);
    let f = hdf5::File::open(&out).unwrap();
    let c: Vec<f64> = f.dataset("shadow/corr_tag_trace").unwrap().read_raw().unwrap();
    let c: Vec<f64> = c.into_iter().filter(|x| x.is_finite()).collect();
    assert!(c.len() > 50, "{name}: {} steps with a correlation", c.len());
    c.iter().sum::<f64>() / c.len() as f64
}

#[test]
fn the_twin_of_a_rise_decay_model_follows_its_tags() {
    let exponential = shadow_corr("shadow-exp", &[]);
    let rise_decay = shadow_corr("shadow-rd", &["spiking.tag_kernel=rise_decay", "spiking.tau_rise_ms=300"]);
    eprintln!("mean tag–trace correlation: exponential {exponential:.3}, rise–decay {rise_decay:.3}");
    assert!(
        rise_decay > exponential - 0.03,
        "rise–decay twin: correlation {rise_decay:.3} against the exponential model's {exponential:.3}: \
         the twin's trace does not follow the kernel"
    );
}
