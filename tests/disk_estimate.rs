//! Output that cannot fit on its disk is refused up front with the estimate and the option that
//! drives it (src/config/disk.rs), for a run, a sweep and a tuned experiment — on a real small
//! filesystem: a tmpfs of a few MiB mounted for the test (the machines this project runs on,
//! developers' and CI's, run as root; a test that cannot mount says so and fails).

mod common;
use common::*;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// Longest a refusal may take; without the estimate each command below starts simulating for
/// minutes (or fills the disk first).
const PROMPT: Duration = Duration::from_secs(30);

/// A tmpfs of `mib` MiB mounted at a scratch folder, unmounted when dropped.
struct Tmpfs(PathBuf);

impl Tmpfs {
    fn mount(name: &str, mib: usize) -> Self {
        let dir = scratch(name);
        let st = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={mib}m"), "tmpfs", s(&dir)])
            .status()
            .expect("mount(8)");
        assert!(st.success(), "mounting a {mib} MiB tmpfs at {} failed: this test needs root", dir.display());
        Tmpfs(dir)
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        // Lazy, so that a writer killed a moment ago cannot keep it mounted.
        let _ = Command::new("umount").arg("-l").arg(&self.0).status();
    }
}

fn prompt(args: &[&str]) -> Output {
    let t0 = Instant::now();
    let mut child = spikenav().args(args).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap();
    while child.try_wait().unwrap().is_none() {
        if t0.elapsed() > PROMPT {
            let _ = child.kill();
            let _ = child.wait();
            panic!("spikenav {args:?} was not refused within {PROMPT:?}: it started the work");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

fn repo(p: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p).display().to_string()
}

fn assert_refused(out: &Output, needles: &[&str]) {
    let e = stderr(out);
    assert!(!out.status.success(), "not refused: {}", describe("", out));
    for n in needles {
        assert!(e.contains(n), "`{n}` not in: {e}");
    }
}

#[test]
fn a_run_whose_spikes_cannot_fit_is_refused_before_its_file_is_created() {
    let fs = Tmpfs::mount("disk_run", 4);
    let out_file = fs.0.join("a.h5");
    let out = prompt(&[
        "run",
        &repo("models/spiking.toml"),
        "--trials",
        "600",
        "--record-spikes",
        "all",
        "--out",
        s(&out_file),
    ]);
    assert_refused(&out, &["estimated disk use", "--record-spikes", "--trials", "free on the filesystem of --out"]);
    assert_eq!(std::fs::read_dir(&fs.0).unwrap().count(), 0, "nothing may be written");
    // The same run without the spikes fits (3 trials) and is written.
    let small = fs.0.join("b.h5");
    run_ok(&["run", &repo("models/spiking.toml"), "--trials", "3", "--out", s(&small)]);
    assert!(small.exists());
}

#[test]
fn a_sweep_of_too_many_seeds_is_refused_before_its_folder_is_created() {
    let fs = Tmpfs::mount("disk_sweep", 4);
    let exp = small_experiment(&scratch("disk_sweep_file"), 2, 2);
    let dir = fs.0.join("out");
    // 2 models × 2 points × 100 seeds ≥ 400 × 128 kiB = 50 MiB on a 4 MiB disk.
    let out = prompt(&["experiment", s(&exp), "--seeds", "100", "--out", s(&dir)]);
    assert_refused(&out, &["estimated disk use", "400 runs to write", "--seeds"]);
    assert!(!dir.exists(), "the folder was created");
    // Two seeds fit (8 runs of 2 trials ≈ 1 MiB) and run.
    run_ok(&["experiment", s(&exp), "--out", s(&dir)]);
}

#[test]
fn a_tuned_experiment_is_refused_when_its_report_stage_cannot_fit_although_its_selection_can() {
    // experiments/tau_sweep.toml: 512 selection runs (≥ 68 MiB) fit in 100 MiB, with the 800
    // report and 1280 held-back runs (≥ 343 MiB in all) they do not. A check of the selection
    // stage alone would start 512 runs.
    let fs = Tmpfs::mount("disk_tuned", 100);
    let dir = fs.0.join("out");
    let out = prompt(&["experiment", &repo("experiments/tau_sweep.toml"), "--out", s(&dir)]);
    assert_refused(
        &out,
        &[
            "estimated disk use",
            "512 runs to write",
            "800 runs to write",
            "1280 runs to write",
            "experiments/tau_sweep.toml",
        ],
    );
    assert!(!dir.exists(), "the folder was created");
}
