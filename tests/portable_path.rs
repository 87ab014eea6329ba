//! The portable (non-AVX2) kernels give the same run files as the AVX2 ones: the binary runs
//! the spiking model twice, once with `SPIKENAV_PORTABLE=1`, and the files are compared dataset
//! by dataset (spikes, tags through shadow mode, weights, maps). Both plasticity paths: the
//! deferred pulse mode (default) and the eager one (decaying dopamine with LTD). A 3-trial run
//! leaves some place cells silent (their weights never change), so a longer run, checked to
//! have changed the weights of every place cell, guards the kernels' last columns too.

mod common;
use common::*;
use spikenav::experiment::compare::compare_files;

fn run(model_args: &[&str], out: &std::path::Path, portable: bool) {
    let args = ["--trials", "3", "--record-spikes", "1", "--shadow"];
    run_with(&[&args[..], model_args].concat(), out, portable);
}

fn run_with(model_args: &[&str], out: &std::path::Path, portable: bool) {
    let mut cmd = spikenav();
    let model = concat!(env!("CARGO_MANIFEST_DIR"), "/models/spiking.toml");
    cmd.args(["run", model]);
    if !model_args.contains(&"--seed") {
        cmd.args(["--seed", "2"]);
    }
    cmd.args(model_args).args(["--out", s(out)]);
    if portable {
        cmd.env(spikenav::spiking::PORTABLE_ENV, "1");
    } else {
        cmd.env_remove(spikenav::spiking::PORTABLE_ENV);
    }
    let o = cmd.output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn portable_kernels_give_identical_run_files() {
    let dir = scratch("portable");
    for (name, args) in [
        ("pulse", vec![]),
        ("decaying_ltd", vec!["--set", "spiking.dopamine=decaying", "--set", "spiking.a_minus=0.3"]),
    ] {
        let (a, b) = (dir.join(format!("{name}_avx2.h5")), dir.join(format!("{name}_portable.h5")));
        run(&args, &a, false);
        run(&args, &b, true);
        let diffs = compare_files(&a, &b).unwrap();
        assert!(diffs.is_empty(), "{name}: {diffs:?}");
    }
}

/// 20 trials of two seeds: every place cell's weights have changed from 0 by the end, so a kernel
/// that skipped a place cell (e.g. the last column of a replay block, at scale 1 the corner
/// cell 399) would show in the weights; the portable run must equal the AVX2 one. Place cells
/// spiking into the traces in the bump phase: with the silent default a cell gets a tag only
/// after an evaluation near it (the kernels are the same in both modes). Which cells a run
/// reaches depends on its trajectory, so the agent mostly explores (ε = 0.9) and two seeds are
/// run: a kernel that skips a cell skips it in every run, so every cell must have moved in at
/// least one of them (single seeds missed corner cells as the model changed: seed 3 reached all
/// 400 until the read-out stopped smoothing, then missed the corner behind the goal).
#[test]
fn portable_kernels_reach_every_place_cell() {
    let dir = scratch("portable_every_cell");
    let mut untouched_in_all: Option<Vec<usize>> = None;
    for seed in ["1", "2"] {
        let (a, b) = (dir.join(format!("avx2_{seed}.h5")), dir.join(format!("portable_{seed}.h5")));
        let args = [
            "--seed",
            seed,
            "--trials",
            "20",
            "--set",
            "recording.map_trials=[]",
            "--set",
            "spiking.place_cells_in_generalisation=spikes_without_current",
            "--set",
            "exploration.epsilon_0=0.9",
            "--set",
            "exploration.epsilon_max=0.9",
        ];
        run_with(&args, &a, false);
        run_with(&args, &b, true);
        let w = hdf5::File::open(&a).unwrap().dataset("weights/final").unwrap().read_2d::<f64>().unwrap();
        let untouched: Vec<usize> = (0..w.ncols()).filter(|&j| w.column(j).iter().all(|&x| x == 0.0)).collect();
        untouched_in_all = Some(match untouched_in_all {
            None => untouched,
            Some(prev) => prev.into_iter().filter(|j| untouched.contains(j)).collect(),
        });
        let diffs = compare_files(&a, &b).unwrap();
        assert!(diffs.is_empty(), "seed {seed}: {diffs:?}");
    }
    let never = untouched_in_all.unwrap();
    assert!(never.is_empty(), "place cells whose weights never changed in either run: {never:?}");
}
