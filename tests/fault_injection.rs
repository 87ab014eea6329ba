//! Faults a user with two terminals, a cluster and an unlucky disk meets: two writers of one
//! file, shards of two layouts in one folder, a byte flipped inside a finished run file, inputs
//! that used to hang, and a protocol too large to run. Nothing corrupt may end up under a final
//! name, no damage may pass with exit 0, and every refusal is immediate and says why.
//!
//! Overlaps are made deterministic, not timed: the first writer is stopped (SIGSTOP) once it
//! provably holds its lock (its pid is in the lock file and its `.tmp` exists), the second one
//! runs against it, then the first is continued (SIGCONT) and must finish correctly.

mod common;
use common::*;
use spikenav::record::lock::{lock_path, WriteLock};
use spikenav::record::RunFileReader;
use std::path::Path;
use std::process::{Child, Command, Output};
use std::time::{Duration, Instant};

/// Longest a refusal or a capped start may take (the hangs this file guards against never
/// ended; a refusal takes milliseconds).
const PROMPT: Duration = Duration::from_secs(30);
/// Poll interval while waiting for a writer to take its lock.
const POLL: Duration = Duration::from_millis(5);

fn signal(child: &Child, sig: &str) {
    assert!(Command::new("kill").args([&format!("-{sig}"), &child.id().to_string()]).status().unwrap().success());
}

/// Run `cmd` to completion, failing the test if it takes longer than [`PROMPT`].
fn prompt(mut cmd: Command) -> Output {
    let t0 = Instant::now();
    let mut child = cmd.stdout(std::process::Stdio::piped()).stderr(std::process::Stdio::piped()).spawn().unwrap();
    while child.try_wait().unwrap().is_none() {
        if t0.elapsed() > PROMPT {
            let _ = child.kill();
            panic!("{cmd:?} did not finish within {PROMPT:?}");
        }
        std::thread::sleep(POLL);
    }
    child.wait_with_output().unwrap()
}

/// Wait until `child` provably holds the lock of `path`: its pid in `path.lock`, `path.tmp`
/// created; then stop it there.
fn stop_while_writing(child: &mut Child, path: &Path) {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let t0 = Instant::now();
    loop {
        let holder = std::fs::read_to_string(lock_path(path)).unwrap_or_default();
        if holder.trim() == child.id().to_string() && Path::new(&tmp).exists() {
            break;
        }
        assert!(child.try_wait().unwrap().is_none(), "the writer finished before it could be stopped");
        assert!(t0.elapsed() < PROMPT, "{} was never locked by the writer", path.display());
        std::thread::sleep(POLL);
    }
    signal(child, "STOP");
}

#[test]
fn two_runs_on_one_out_exactly_one_succeeds_and_the_file_verifies() {
    let dir = scratch("fault_two_runs");
    let out = dir.join("run.h5");
    let spiking = format!("{}/models/spiking.toml", env!("CARGO_MANIFEST_DIR"));
    let mut first = spikenav()
        .args(["run", &spiking, "--trials", "200", "--record-spikes", "1,2,3", "--out", s(&out)])
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    stop_while_writing(&mut first, &out);
    let tmp = dir.join("run.h5.tmp");
    let tmp_len = std::fs::metadata(&tmp).unwrap().len();
    let mut second = spikenav();
    second.args(["run", &rate_model(), "--trials", "2", "--out", s(&out)]);
    let o = prompt(second);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "the second writer must fail: {e}");
    assert!(e.contains(&format!("being written by process {}", first.id())), "names the other writer: {e}");
    assert_eq!(std::fs::metadata(&tmp).unwrap().len(), tmp_len, "the first writer's .tmp was touched");
    assert!(!out.exists(), "nothing under the final name while the first writer works");
    signal(&first, "CONT");
    assert!(first.wait().unwrap().success(), "the first writer finishes");
    let f = RunFileReader::open(&out).expect("the final file verifies (every dataset's checksum)");
    assert_eq!(f.trials().unwrap().len(), 200, "it is the first writer's run");
    assert!(!tmp.exists() && !lock_path(&out).exists(), "no .tmp or lock file left");

    // A lock held by this process: refused at once naming this pid, for a summary-like file too.
    let held = dir.join("held.h5");
    let lock = WriteLock::acquire(&held).unwrap();
    let mut run = spikenav();
    run.args(["run", &rate_model(), "--trials", "2", "--out", s(&held)]);
    let o = prompt(run);
    assert!(stderr(&o).contains(&format!("process {}", std::process::id())), "{}", stderr(&o));
    assert!(!held.exists() && !dir.join("held.h5.tmp").exists());
    drop(lock);
    assert!(!lock_path(&held).exists(), "the lock file goes with the lock");
}

#[test]
fn two_shard_layouts_in_one_folder_refuse_at_once_and_damage_nothing() {
    let dir = scratch("fault_layouts");
    let exp = small_experiment(&dir, 4, 30);
    let out = dir.join("out");
    let mut halves = spikenav()
        .args(["experiment", s(&exp), "--out", s(&out), "--shard", "0/2", "--jobs", "1"])
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // Stopped while it writes its first run (plan index 0 is in shard 0 of every layout).
    stop_while_writing(&mut halves, &out.join("runs/rate_p000_s000.h5"));
    let mut quarter = spikenav();
    quarter.args(["experiment", s(&exp), "--out", s(&out), "--shard", "0/4", "--jobs", "1"]);
    let o = prompt(quarter);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(e.contains("shards of another layout (--shard I/2)") && e.contains("--shard 0/4"), "{e}");
    // The same layout still runs beside it.
    let mut other_half = spikenav();
    other_half.args(["experiment", s(&exp), "--out", s(&out), "--shard", "1/2", "--jobs", "1"]);
    let o = prompt(other_half);
    assert!(o.status.success(), "{}", stderr(&o));
    signal(&halves, "CONT");
    assert!(halves.wait().unwrap().success());
    let o = run_ok(&["merge", s(&out)]);
    assert!(stdout(&o).contains("wrote"), "{}", stdout(&o));
    for entry in std::fs::read_dir(out.join("runs")).unwrap() {
        let p = entry.unwrap().path();
        assert!(p.extension().is_some_and(|x| x == "h5"), "left over: {}", p.display());
        RunFileReader::open(&p).unwrap_or_else(|e| panic!("{e:#}"));
    }
}

/// Flip one byte in the middle of the first chunk of the dataset `name` of `path` (located
/// through HDF5's chunk index: the weights are stored compressed, not as their values' bytes).
fn flip_a_byte_of(path: &Path, name: &str) {
    let chunk = hdf5::File::open(path).unwrap().dataset(name).unwrap().chunk_info(0).expect("a chunked dataset");
    let mut bytes = std::fs::read(path).unwrap();
    let at = (chunk.addr + chunk.size / 2) as usize;
    assert!(chunk.size > 8 && at < bytes.len(), "{name}: chunk {chunk:?}");
    bytes[at] ^= 0x40;
    std::fs::write(path, bytes).unwrap();
}

#[test]
fn a_byte_flipped_in_a_finished_run_file_is_named_by_merge_and_redone_by_resume() {
    let dir = scratch("fault_flip");
    let exp = small_experiment(&dir, 2, 5);
    let out = dir.join("out");
    run_ok(&["experiment", s(&exp), "--out", s(&out), "--jobs", "1"]);
    let reference = dir.join("reference.h5");
    std::fs::copy(out.join("summary.h5"), &reference).unwrap();
    let victim = out.join("runs/rate_p001_s001.h5");
    flip_a_byte_of(&victim, "weights/final");

    let o = spikenav().args(["merge", s(&out)]).output().unwrap();
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(e.contains("1 of 8 runs are missing or unreadable"), "{e}");
    assert!(e.contains(s(&victim)) && e.contains("dataset /weights/final is damaged"), "names file and dataset: {e}");
    assert_same_summary(&out.join("summary.h5"), &reference);

    let o = run_ok(&["experiment", s(&exp), "--out", s(&out), "--jobs", "1", "--resume"]);
    assert!(stdout(&o).contains("7 already finished, 1 run"), "--resume redoes the damaged run: {}", stdout(&o));
    RunFileReader::open(&victim).unwrap();
    assert_same_summary(&out.join("summary.h5"), &reference);
}

/// An experiment of 8 quick rate-model runs.
fn eight_runs(dir: &Path) -> std::path::PathBuf {
    let text = format!(
        "name = \"eight\"\nmodels = [\"{}\"]\nseed = 3\nseeds = 8\ntrials = 2\n[set]\ntask.max_steps = 100\n",
        rate_model()
    );
    let path = dir.join("eight.toml");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn inputs_that_used_to_hang_finish_in_seconds_with_a_clear_answer() {
    let dir = scratch("fault_hangs");
    let exp = eight_runs(&dir);
    let cpus = std::thread::available_parallelism().unwrap().get().min(8);
    // A pool far larger than the plan or the machine: capped, and it runs.
    for (k, (flag, env)) in [(Some("10000"), None), (None, Some("100000"))].into_iter().enumerate() {
        let out = dir.join(format!("out{k}"));
        let mut cmd = spikenav();
        cmd.args(["experiment", s(&exp), "--out", s(&out)]);
        if let Some(j) = flag {
            cmd.args(["--jobs", j]);
        }
        match env {
            Some(v) => cmd.env("SLURM_CPUS_PER_TASK", v),
            None => cmd.env_remove("SLURM_CPUS_PER_TASK"),
        };
        let o = prompt(cmd);
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(stdout(&o).contains("8 run in") && stdout(&o).contains(&format!("with {cpus} jobs")), "{}", stdout(&o));
    }
    // A SLURM variable that is not a count is refused naming it.
    for v in ["0", "abc"] {
        let mut cmd = spikenav();
        cmd.args(["experiment", s(&exp), "--out", s(&dir.join("slurm"))]).env("SLURM_CPUS_PER_TASK", v);
        let o = prompt(cmd);
        assert_eq!(o.status.code(), Some(2));
        assert!(stderr(&o).contains(&format!("SLURM_CPUS_PER_TASK={v}")), "{}", stderr(&o));
    }
    // The bench's total work, repeats included, is under the ceiling.
    let mut bench = spikenav();
    bench.args(["bench", "--repeat", "1000000000000"]);
    let o = prompt(bench);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("LIF cell updates") && stderr(&o).contains("--repeat 1000000000000"), "{}", stderr(&o));
    // A FIFO where a run file should be: refused by merge without opening it.
    let out = dir.join("out0");
    let fifo = out.join("runs/rate_p000_s003.h5");
    std::fs::remove_file(&fifo).unwrap();
    assert!(Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    let mut merge = spikenav();
    merge.args(["merge", s(&out)]);
    let o = prompt(merge);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains(&format!("{} is not a regular file", fifo.display())), "{}", stderr(&o));
}

#[test]
fn a_protocol_beyond_the_machine_is_refused_up_front_with_the_estimate() {
    let dir = scratch("fault_protocol");
    let window = format!("{}/protocols/window.toml", env!("CARGO_MANIFEST_DIR"));
    let values: Vec<String> = (0..10_000).map(|i| format!("{i}.0")).collect();
    let out = dir.join("window.h5");
    let mut cmd = spikenav();
    cmd.args(["protocol", &window, "--out", s(&out), "--set", "record_dt_ms=0.014"])
        .args(["--set", &format!("sweep.values=[{}]", values.join(","))]);
    let o = prompt(cmd);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(e.contains("window.toml") && e.contains("estimated memory"), "{e}");
    assert!(e.contains("10000 sweep value(s) × 1000001 record points"), "names what drives it: {e}");
    assert!(!out.exists() && !dir.join("window.h5.tmp").exists());
}

#[test]
fn saturating_values_spaced_axis_keys_and_unclear_inputs_are_refused_naming_the_cause() {
    let dir = scratch("fault_refusals");
    let out = dir.join("x.h5");
    let spiking = format!("{}/models/spiking.toml", env!("CARGO_MANIFEST_DIR"));
    let big = dir.join("big.toml");
    let text = std::fs::read_to_string(rate_model()).unwrap();
    std::fs::write(&big, format!("{text}\n# {}\n", "x".repeat(2 << 20))).unwrap();
    for (args, needle) in [
        (vec!["run", &rate_model(), "--set", "task.arena_cm=1e300"], "task.arena_cm / task.step_cm = 1e300 / 5"),
        (vec!["run", &rate_model(), "--set", "task.step_cm=1e-300"], "task.arena_cm / task.step_cm = 80 / 1e-300"),
        (vec!["run", &rate_model(), "--set", "learning.eta=1e400"], "the value 1e400 overflows a 64-bit float"),
        (vec!["run", &rate_model(), "--record-spikes", "1"], "is a rate model, which has no spikes"),
        (vec!["run", &spiking, "--trials", "3", "--record-spikes", "99999"], "trial 99999 is out of range"),
        (vec!["run", s(&big)], "too large for a model, experiment or protocol file"),
        (vec!["bench", "--scale", "0.001"], "--scale 0.001 is out of range"),
        (vec!["bench", "--seconds", "1e-300"], "--seconds 0.000"),
    ] {
        let mut cmd = spikenav();
        cmd.args(&args);
        if args[0] == "run" {
            cmd.args(["--out", s(&out)]);
        }
        let o = prompt(cmd);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(needle), "{args:?}: `{needle}` not in {}", stderr(&o));
        assert!(!out.exists());
    }
    // An --out that is a folder or ends in `/`: refused before the run.
    for bad in [s(&dir).to_string(), format!("{}/", dir.display())] {
        let o = prompt({
            let mut c = spikenav();
            c.args(["run", &rate_model(), "--out", &bad]);
            c
        });
        assert_eq!(o.status.code(), Some(2));
        assert!(stderr(&o).contains(&format!("--out {bad}")), "{}", stderr(&o));
    }
    // " learning.eta" and "learning.eta" are one key.
    let exp = dir.join("ax.toml");
    std::fs::write(
        &exp,
        format!(
            "name = \"ax\"\nmodels = [\"{}\"]\nseed = 1\nseeds = 1\ntrials = 1\n[[axis]]\nkey = \" learning.eta\"\n\
             values = [0.01]\n[[axis]]\nkey = \"learning.eta\"\nvalues = [0.02]\n",
            rate_model()
        ),
    )
    .unwrap();
    let o = prompt({
        let mut c = spikenav();
        c.args(["experiment", s(&exp), "--out", s(&dir.join("ax"))]);
        c
    });
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("axis.key = learning.eta is out of range: allowed each key on one axis only"));
}
