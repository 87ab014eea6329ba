//! The run file's names, types and shapes (issue 2 / docs/model.md §6), read back with the HDF5 library,
//! and the CLI's behaviour on bad input.

mod common;

use common::scratch;
use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_spikenav"))
}

fn model(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("models").join(name)
}

fn shape(f: &hdf5::File, name: &str) -> Vec<usize> {
    f.dataset(name).unwrap_or_else(|e| panic!("missing {name}: {e}")).shape()
}

#[test]
fn rate_run_file_has_every_contracted_name() {
    let dir = scratch("contract-contract");
    let out = dir.join("run.h5");
    let st = bin()
        .args(["run", model("rate.toml").to_str().unwrap(), "--seed", "7", "--trials", "12", "--out"])
        .arg(&out)
        .args(["--set", "recording.map_trials=[1,10]"])
        .output()
        .unwrap();
    assert!(st.status.success(), "{}", String::from_utf8_lossy(&st.stderr));
    assert!(!dir.join("run.h5.tmp").exists(), "temporary file left behind");
    let f = hdf5::File::open(&out).unwrap();
    let s: hdf5::types::VarLenUnicode = f.attr("model").unwrap().read_scalar().unwrap();
    assert!(s.as_str().contains("kind = \"rate\""));
    let _: hdf5::types::VarLenUnicode = f.attr("spikenav_version").unwrap().read_scalar().unwrap();
    assert_eq!(f.attr("seed").unwrap().read_scalar::<u64>().unwrap(), 7);
    let task = f.group("task").unwrap();
    for a in ["arena_cm", "goal_x_cm", "goal_y_cm", "goal_radius_cm", "step_cm"] {
        task.attr(a).unwrap_or_else(|_| panic!("missing /task@{a}")).read_scalar::<f64>().unwrap();
    }
    let n = 12;
    for d in ["latency", "censored", "optimal_latency", "wall_hits"] {
        assert_eq!(shape(&f, &format!("trials/{d}")), vec![n], "/trials/{d}");
    }
    assert_eq!(shape(&f, "trials/start_cm"), vec![n, 2]);
    let latency: Vec<u32> = f.dataset("trials/latency").unwrap().read_raw().unwrap();
    let steps: usize = latency.iter().map(|&l| l as usize).sum();
    for d in ["trial", "action_rad", "greedy_rad", "epsilon", "reward", "delta"] {
        assert_eq!(shape(&f, &format!("steps/{d}")), vec![steps], "/steps/{d}");
    }
    assert_eq!(shape(&f, "steps/position_cm"), vec![steps, 2]);
    assert_eq!(shape(&f, "weights/final"), vec![72, 400]);
    // The optimal latency follows from the start position.
    let starts: Vec<f64> = f.dataset("trials/start_cm").unwrap().read_raw().unwrap();
    let opt: Vec<u32> = f.dataset("trials/optimal_latency").unwrap().read_raw().unwrap();
    for k in 0..n {
        let d = (starts[2 * k] - 60.0).hypot(starts[2 * k + 1] - 60.0) - 8.0;
        assert_eq!(opt[k], (d / 5.0).ceil() as u32);
    }
    for g in ["navigation_map", "navigation_map/trial_1", "navigation_map/trial_10"] {
        let m = shape(&f, &format!("{g}/angle_rad"));
        assert_eq!(m, shape(&f, &format!("{g}/x_cm")));
        assert_eq!(m, shape(&f, &format!("{g}/y_cm")));
        assert_eq!(m, vec![81 - 3], "9×9 grid minus the three points inside the goal");
    }
    // Every reward is R_goal, R_wall or 0 and each trial but a censored one ends at the goal.
    let rewards: Vec<f64> = f.dataset("steps/reward").unwrap().read_raw().unwrap();
    assert!(rewards.iter().all(|&r| r == 0.0 || r == 1.0 || r == -0.2));
    let censored: Vec<bool> = f.dataset("trials/censored").unwrap().read_raw().unwrap();
    let goals = rewards.iter().filter(|&&r| r == 1.0).count();
    assert_eq!(goals, censored.iter().filter(|c| !**c).count());
}

#[test]
fn bad_input_names_the_field_and_leaves_existing_files_alone() {
    let dir = scratch("contract-badinput");
    let out = dir.join("keep.h5");
    std::fs::write(&out, b"previous results").unwrap();
    let st = bin()
        .args(["run", model("rate.toml").to_str().unwrap(), "--out"])
        .arg(&out)
        .args(["--set", "action_cells.n_ac=2"])
        .output()
        .unwrap();
    assert!(!st.status.success());
    let err = String::from_utf8_lossy(&st.stderr);
    assert!(err.contains("action_cells.n_ac") && err.contains('2') && err.contains("≥ 3"), "{err}");
    assert_eq!(std::fs::read(&out).unwrap(), b"previous results");
    let st = bin().args(["run", model("rate.toml").to_str().unwrap(), "--set", "learning.nope=1"]).output().unwrap();
    assert!(String::from_utf8_lossy(&st.stderr).contains("learning.nope"));
}

#[test]
fn same_seed_same_file_contents() {
    let dir = scratch("contract-determinism");
    let read = |p: &Path| -> (Vec<f64>, Vec<f64>) {
        let f = hdf5::File::open(p).unwrap();
        (f.dataset("steps/delta").unwrap().read_raw().unwrap(), f.dataset("weights/final").unwrap().read_raw().unwrap())
    };
    let mut got = vec![];
    for name in ["a.h5", "b.h5"] {
        let out = dir.join(name);
        let st = bin()
            .args(["run", model("rate.toml").to_str().unwrap(), "--seed", "3", "--trials", "5", "--out"])
            .arg(&out)
            .output()
            .unwrap();
        assert!(st.status.success());
        got.push(read(&out));
    }
    assert_eq!(
        got[0].0.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
        got[1].0.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
    );
    assert_eq!(got[0].1, got[1].1);
}
