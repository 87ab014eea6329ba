//! A sweep killed at any moment (SIGKILL, SIGINT) loses no finished run, leaves no partial
//! file under a final name, and `--resume` completes it to the same summary as an
//! uninterrupted sweep.

mod common;
use common::*;
use spikenav::experiment::config::CliOverrides;
use spikenav::experiment::folder::is_finished;
use spikenav::experiment::{Experiment, Plan};
use std::os::unix::process::CommandExt;
use std::path::Path;
use std::time::{Duration, Instant};

/// Poll interval while waiting for run files to appear.
const POLL: Duration = Duration::from_millis(5);
/// Give up waiting after this long.
const PATIENCE: Duration = Duration::from_secs(120);

fn count(dir: &Path, suffix: &str) -> usize {
    std::fs::read_dir(dir.join("runs"))
        .map(|d| d.filter(|e| e.as_ref().unwrap().file_name().to_string_lossy().ends_with(suffix)).count())
        .unwrap_or(0)
}

/// Start a sweep, wait until `finished` runs are done and another is being written, then send
/// `signal` ("KILL" or "INT").
fn interrupt(exp: &Path, out: &Path, finished: usize, resume: bool, signal: &str) {
    let mut args = vec!["experiment", s(exp), "--out", s(out), "--jobs", "1"];
    if resume {
        args.push("--resume");
    }
    let mut cmd = spikenav();
    cmd.args(&args);
    // A shell without job control starts background commands with SIGINT ignored, and the
    // child would inherit that (`scripts/test.sh &` in a script: the SIGINT below then did
    // nothing and the sweep ran to its end). The test is about what a sweep does when the
    // signal arrives, so the child gets the default action whatever this process inherited.
    // SAFETY: between fork and exec only the async-signal-safe `signal` is called.
    unsafe {
        cmd.pre_exec(|| {
            libc::signal(libc::SIGINT, libc::SIG_DFL);
            Ok(())
        });
    }
    let mut child = cmd.spawn().unwrap();
    let t0 = Instant::now();
    while !(count(out, ".h5") >= finished && count(out, ".h5.tmp") >= 1) {
        assert!(t0.elapsed() < PATIENCE, "no run files appeared");
        assert!(child.try_wait().unwrap().is_none(), "the sweep finished before it could be interrupted");
        std::thread::sleep(POLL);
    }
    let status =
        std::process::Command::new("kill").args([&format!("-{signal}"), &child.id().to_string()]).status().unwrap();
    assert!(status.success());
    let exit = child.wait().unwrap();
    assert!(!exit.success(), "the interrupted sweep must not report success");
}

/// Every file with a final name is a complete run matching the plan; nothing else is final.
fn check_no_partial_final(plan: &Plan, out: &Path) -> usize {
    let mut finished = 0;
    for entry in std::fs::read_dir(out.join("runs")).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().into_owned();
        if let Some(stem) = name.strip_suffix(".h5") {
            let run = plan.runs.iter().find(|r| r.name == stem).expect("a planned run");
            assert!(is_finished(plan, run, out), "{name} has a final name but is not a complete run");
            finished += 1;
        } else if name.ends_with(".h5.lock") {
            // The killed writer's lock file: no longer held (the kernel released the lock).
            let lock = std::fs::File::open(out.join("runs").join(&name)).unwrap();
            assert!(lock.try_lock().is_ok(), "{name} is still held after the kill");
        } else {
            assert!(name.ends_with(".h5.tmp"), "unexpected file {name}");
            assert!(!out.join("runs").join(name.trim_end_matches(".tmp")).exists());
        }
    }
    assert!(!out.join("summary.h5").exists(), "an interrupted sweep wrote a summary");
    finished
}

#[test]
fn killed_sweep_resumes_to_the_same_summary() {
    let dir = scratch("resume");
    // 24 runs of ≈170 ms each (300 trials; `--jobs 1`): the kill lands inside a run, and
    // whenever it lands the sweep still has seconds of runs ahead of it. With 16 runs of
    // ≈55 ms the remaining ≈0.8 s could pass on a loaded machine between the last poll and
    // the signal, the sweep finished first and the test failed ("must not report success").
    let exp_path = small_experiment(&dir, 6, 300);
    let plan = Plan::new(Experiment::load(&exp_path, &CliOverrides::default()).unwrap()).unwrap();
    let total = plan.runs.len();

    let reference = dir.join("reference");
    run_ok(&["experiment", s(&exp_path), "--out", s(&reference), "--jobs", "2"]);

    let out = dir.join("killed");
    interrupt(&exp_path, &out, 2, false, "KILL");
    let after_kill = check_no_partial_final(&plan, &out);
    assert!((2..total).contains(&after_kill), "killed mid-sweep: {after_kill} of {total} finished");

    // Without --resume the folder is refused, and says what to do.
    let refused = spikenav().args(["experiment", s(&exp_path), "--out", s(&out)]).output().unwrap();
    assert!(!refused.status.success());
    assert!(stderr(&refused).contains("--resume"), "{}", stderr(&refused));

    // Interrupt the resumed sweep too, with SIGINT this time.
    interrupt(&exp_path, &out, after_kill + 1, true, "INT");
    let after_int = check_no_partial_final(&plan, &out);
    assert!(after_int > after_kill, "the resumed sweep kept its finished runs");

    let done = run_ok(&["experiment", s(&exp_path), "--out", s(&out), "--jobs", "2", "--resume"]);
    assert!(
        stdout(&done).contains(&format!("{after_int} already finished")),
        "resume skips exactly the finished runs: {}",
        stdout(&done)
    );
    assert_eq!(count(&out, ".h5.tmp"), 0, "every left-over temporary file was redone");
    assert_eq!(count(&out, ".h5.lock"), 0, "every left-over lock file was taken over and removed");
    assert_same_summary(&reference.join("summary.h5"), &out.join("summary.h5"));
}
