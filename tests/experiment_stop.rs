//! A progress callback that answers stop ends the call within a step, in plain `cargo test`
//! (pytest's Ctrl-C test reaches the same mechanism through Python): `api::run` returns
//! [`Stopped`] in the trial it was asked in, `api::run_to_file` leaves no final name, and
//! `api::experiment` stops its runs in flight (their files keep the temporary name) and
//! `--resume` then gives the summary of an uninterrupted experiment.

mod common;

use common::{assert_same_summary, scratch, small_experiment};
use spikenav::api::{self, Control, ExperimentOptions, Model, RunOptions, Stopped};
use std::sync::atomic::{AtomicUsize, Ordering};

fn rate_model() -> Model {
    Model::load(
        std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/models/rate.toml")),
        &["task.max_steps=200".to_string()],
    )
    .unwrap()
}

#[test]
fn a_run_asked_to_stop_stops_in_that_trial() {
    let model = rate_model();
    let opts = RunOptions { trials: 20, ..RunOptions::default() };
    let (mut asked, mut after_stop) = (0usize, 0usize);
    let e = api::run(&model, &opts, |p| {
        asked += 1;
        if p.trials_done >= 2 {
            after_stop += 1;
            Control::Stop
        } else {
            Control::Continue
        }
    })
    .expect_err("a stopped run is an error");
    let stopped = e.downcast_ref::<Stopped>().unwrap_or_else(|| panic!("not a Stopped error: {e:#}"));
    assert_eq!(stopped.trial, 3, "stopped before the first step of trial 3");
    assert!(after_stop <= 2, "the run went on after stop ({after_stop} calls answered stop)");
    assert!(asked > 2);

    let dir = scratch("stop_run_to_file");
    let path = dir.join("run.h5");
    let e = api::run_to_file(&model, &opts, &path, false, |p| {
        if p.trials_done >= 1 {
            Control::Stop
        } else {
            Control::Continue
        }
    })
    .expect_err("stopped");
    assert!(e.downcast_ref::<Stopped>().is_some(), "{e:#}");
    assert!(!path.exists(), "a stopped run has no file under its final name");
}

#[test]
fn an_experiment_asked_to_stop_stops_its_runs_in_flight_and_resumes_to_the_same_summary() {
    let dir = scratch("stop_experiment");
    let exp = small_experiment(&dir, 2, 4);
    let reference = dir.join("reference");
    api::experiment(&exp, &ExperimentOptions::new(&reference, 2), |_| Control::Continue).unwrap();

    let out = dir.join("out");
    let calls_after = AtomicUsize::new(0);
    let e = api::experiment(&exp, &ExperimentOptions::new(&out, 2), |p| {
        if p.trials_done >= 3 {
            calls_after.fetch_add(1, Ordering::Relaxed);
            Control::Stop
        } else {
            Control::Continue
        }
    })
    .expect_err("a stopped experiment is an error");
    assert!(e.chain().any(|c| c.downcast_ref::<Stopped>().is_some()), "not a Stopped error: {e:#}");
    // Each worker asks once more at most before it sees the stop (2 workers).
    assert!(calls_after.load(Ordering::Relaxed) <= 2, "runs went on after stop");
    let finished = std::fs::read_dir(out.join("runs"))
        .unwrap()
        .filter(|e| e.as_ref().unwrap().file_name().to_string_lossy().ends_with(".h5"))
        .count();
    assert!(finished < 8, "the stop came before the last run finished ({finished} of 8 finished)");
    assert!(!out.join("summary.h5").exists());

    let resume = ExperimentOptions { resume: true, ..ExperimentOptions::new(&out, 2) };
    api::experiment(&exp, &resume, |_| Control::Continue).unwrap();
    assert_same_summary(&reference.join("summary.h5"), &out.join("summary.h5"));
}
