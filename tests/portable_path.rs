//! The portable (non-AVX2) kernels give the same run files as the AVX2 ones: the binary runs
//! the spiking model twice, once with `SPIKENAV_PORTABLE=1`, and the files are compared dataset
//! by dataset (spikes, tags through shadow mode, weights, maps). Both plasticity paths: the
//! deferred pulse mode (default) and the eager one (decaying dopamine with LTD).

mod common;
use common::*;
use spikenav::experiment::compare::compare_files;

fn run(model_args: &[&str], out: &std::path::Path, portable: bool) {
    let mut cmd = spikenav();
    let model = concat!(env!("CARGO_MANIFEST_DIR"), "/models/spiking.toml");
    cmd.args(["run", model, "--seed", "2", "--trials", "3", "--record-spikes", "1", "--shadow"]);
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
