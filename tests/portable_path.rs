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
    cmd.args(["run", model, "--seed", "2"]);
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

/// 20 trials (seed 2): every place cell's weights have changed from 0 by the end, so a kernel
/// that skipped a place cell (e.g. the last column of a replay block, at scale 1 the corner
/// cell 399) would show in the weights; the portable run must equal the AVX2 one. Place cells
/// spiking into the traces in the bump phase: with the silent default a cell gets a tag only
/// after an evaluation near it, and seed 2 never goes near the corner cells 320–383 in 20
/// trials (the kernels are the same in both modes).
#[test]
fn portable_kernels_reach_every_place_cell() {
    let dir = scratch("portable_every_cell");
    let (a, b) = (dir.join("avx2.h5"), dir.join("portable.h5"));
    let args = [
        "--trials",
        "20",
        "--set",
        "recording.map_trials=[]",
        "--set",
        "spiking.place_cells_in_generalisation=spikes_without_current",
    ];
    run_with(&args, &a, false);
    run_with(&args, &b, true);
    let w = hdf5::File::open(&a).unwrap().dataset("weights/final").unwrap().read_2d::<f64>().unwrap();
    let untouched: Vec<usize> = (0..w.ncols()).filter(|&j| w.column(j).iter().all(|&x| x == 0.0)).collect();
    assert!(untouched.is_empty(), "place cells whose weights never changed: {untouched:?}");
    let diffs = compare_files(&a, &b).unwrap();
    assert!(diffs.is_empty(), "{diffs:?}");
}
