//! The cluster path for real: `tests/slurm/run_slurm_test.sh` installs (if needed) and starts
//! a single-node SLURM, runs a reduced tau sweep as a job array, merges it and compares the
//! summary with a local `--jobs 2` run. Needs root (CI is root on Debian with apt).
//!
//! Where it cannot run it says so in the test command's output (written straight to the
//! process's stderr, which the test harness does not capture): never a silent pass.

use std::io::Write;
use std::path::Path;
use std::process::Command;

fn is_root() -> bool {
    Command::new("id").arg("-u").output().is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0")
}

fn on_path(tool: &str) -> bool {
    Command::new("sh").args(["-c", &format!("command -v {tool}")]).output().is_ok_and(|o| o.status.success())
}

/// Why the test cannot run here, if it cannot.
fn cannot_run() -> Option<&'static str> {
    if !is_root() {
        return Some("not root: the SLURM test installs packages and starts munged/slurmctld/slurmd");
    }
    if !on_path("slurmctld") && !on_path("apt-get") {
        return Some("SLURM is not installed and there is no apt-get to install it");
    }
    None
}

#[test]
fn slurm_array_plus_merge_equals_local_run() {
    if let Some(why) = cannot_run() {
        // Uncaptured, so `cargo test` shows it even though the test passes as skipped.
        let _ = writeln!(std::io::stderr().lock(), "\nSKIPPED slurm_array_plus_merge_equals_local_run: {why}\n");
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
