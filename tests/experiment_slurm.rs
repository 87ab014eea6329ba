//! The cluster path for real: `tests/slurm/run_slurm_test.sh` installs (if needed) and starts
//! a single-node SLURM, runs a reduced tau sweep as a job array, merges it and compares the
//! summary with a local `--jobs 2` run. Needs root (CI is root on Debian with apt).

use std::path::Path;
use std::process::Command;

fn is_root() -> bool {
    Command::new("id").arg("-u").output().is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0")
}

#[test]
fn slurm_array_plus_merge_equals_local_run() {
    if !is_root() {
        eprintln!("skipped: the SLURM test installs packages and starts daemons, which needs root");
        return;
    }
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/slurm/run_slurm_test.sh");
    let out = Command::new("bash")
        .arg(&script)
        .env("SPIKENAV", env!("CARGO_BIN_EXE_spikenav"))
        .output()
        .expect("bash runs the script");
    let (o, e) = (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "SLURM test failed:\n{o}\n{e}");
    assert!(o.contains("PASS") && o.contains("identical datasets"), "{o}");
}
