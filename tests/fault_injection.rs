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

/// A writer that ignores the lock (a `cp`, another tool) creates the final name after the
/// up-front check, while the run works: the commit's no-replace rename (src/record/rename.rs)
/// leaves that file as it is and the complete run keeps its temporary name; with `--force` the
/// run replaces it.
#[test]
fn a_final_name_that_appears_while_a_run_works_is_never_clobbered_unless_forced() {
    let dir = scratch("fault_racing_writer");
    let spiking = format!("{}/models/spiking.toml", env!("CARGO_MANIFEST_DIR"));
    for force in [false, true] {
        let out = dir.join(format!("run_{force}.h5"));
        let tmp = dir.join(format!("run_{force}.h5.tmp"));
        let mut args = vec!["run", &spiking, "--trials", "20", "--out", s(&out)];
        if force {
            args.push("--force");
        }
        let mut first = spikenav()
            .args(&args)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        stop_while_writing(&mut first, &out);
        std::fs::write(&out, "the racer's file").unwrap();
        signal(&first, "CONT");
        let o = first.wait_with_output().unwrap();
        if force {
            assert!(o.status.success(), "--force replaces it");
            RunFileReader::open(&out).expect("the forced run's file verifies");
            assert!(!tmp.exists());
        } else {
            assert_eq!(o.status.code(), Some(2), "the run must fail rather than clobber");
            assert_eq!(std::fs::read_to_string(&out).unwrap(), "the racer's file", "the racer's file was clobbered");
            let e = String::from_utf8_lossy(&o.stderr);
            assert!(e.contains("appeared while this file was being written") && e.contains("--force"), "{e}");
            assert!(std::fs::metadata(&tmp).unwrap().len() > 100_000, "the .tmp holds the whole run");
        }
        assert!(!lock_path(&out).exists(), "no lock file left");
    }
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

/// The second defence behind the write lock: the temporary file is created exclusively. A
/// name that appeared after the left-over was removed — a file, or a symlink aimed at a
/// victim — is refused, and neither it nor the victim is touched.
#[test]
fn the_temporary_file_is_created_exclusively_never_through_an_existing_name() {
    use spikenav::record::lock::create_new_h5;
    let dir = scratch("fault_excl");
    let victim = dir.join("victim.txt");
    std::fs::write(&victim, b"precious").unwrap();
    let link = dir.join("out.h5.tmp");
    std::os::unix::fs::symlink(&victim, &link).unwrap();
    let Err(e) = create_new_h5(&link) else { panic!("a symlink under the temporary name is refused") };
    assert!(format!("{e:#}").contains("it must not exist"), "{e:#}");
    assert_eq!(std::fs::read(&victim).unwrap(), b"precious", "the symlink's target is untouched");
    let existing = dir.join("other.h5.tmp");
    std::fs::write(&existing, b"another writer's bytes").unwrap();
    assert!(create_new_h5(&existing).is_err(), "an existing file under the temporary name is refused");
    assert_eq!(std::fs::read(&existing).unwrap(), b"another writer's bytes");
    create_new_h5(&dir.join("fresh.h5.tmp")).expect("a new name is created");
}

/// The write path reaches that exclusive creation: every HDF5 file spikenav creates is created
/// through `create_new_h5` (`create_temp_h5` calls it after removing a left-over), and no other
/// source file creates one. The window it defends, between the left-over's removal and the
/// creation, cannot be entered from a test, so a `File::create` there (which truncates through
/// a symlink or another writer's file) would pass every test above: this reads the sources.
#[test]
fn every_hdf5_file_is_created_through_the_exclusive_create() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = common::rust_sources(&root.join("src"));
    files.extend(common::rust_sources(&root.join("bindings")));
    let mut creates = Vec::new();
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        for (i, line) in text.lines().enumerate() {
            let code = line.split("//").next().unwrap();
            for (at, _) in code.match_indices("File::create") {
                let before = &code[..at];
                let ident = before.chars().last().is_some_and(|c| c.is_alphanumeric() || c == '_');
                if !ident && !before.ends_with("fs::") {
                    creates.push(format!("{}:{}: {}", f.strip_prefix(root).unwrap().display(), i + 1, line.trim()));
                }
            }
        }
    }
    assert!(
        creates.len() == 1
            && creates[0].starts_with("src/record/lock.rs:")
            && creates[0].contains("File::create_excl(path)"),
        "HDF5 files must be created only by record::lock::create_new_h5 (File::create_excl); found:\n{}",
        creates.join("\n")
    );
    let lock = std::fs::read_to_string(root.join("src/record/lock.rs")).unwrap();
    let body = lock.split("pub fn create_temp_h5").nth(1).unwrap().split("\n}\n").next().unwrap();
    assert!(body.contains("create_new_h5(tmp)"), "create_temp_h5 does not create through create_new_h5:\n{body}");
}

/// Read-back before rename: a temporary file that was written and closed cleanly but does not
/// read back (cut short, as a full disk or a file-size limit can leave it after the writes
/// were accepted; or one byte of a chunk changed) is never renamed to its final name.
#[test]
fn a_file_that_writes_cleanly_but_does_not_read_back_keeps_its_temporary_name() {
    use spikenav::record::h5::{commit, temp_path, write_vec};
    use spikenav::record::lock::{create_temp_h5, WriteLock};
    let dir = scratch("fault_readback");
    for damage in ["truncated", "flipped"] {
        let path = dir.join(format!("{damage}.h5"));
        let tmp = temp_path(&path);
        let lock = WriteLock::acquire(&path).unwrap();
        let f = create_temp_h5(&tmp, &lock).unwrap();
        let data: Vec<f64> = (0..20_000).map(|i| (i as f64).sin()).collect();
        write_vec(&f, "values", &data).unwrap();
        f.close().unwrap();
        // Between the write and the commit (what a lost write leaves behind).
        match damage {
            "truncated" => {
                let len = std::fs::metadata(&tmp).unwrap().len();
                std::fs::OpenOptions::new().write(true).open(&tmp).unwrap().set_len(len * 2 / 3).unwrap();
            }
            _ => flip_a_byte_of(&tmp, "values"),
        }
        let e = commit(&tmp, &path, false)
            .err()
            .unwrap_or_else(|| panic!("{damage}: a file that does not read back was committed"));
        assert!(format!("{e:#}").contains("does not read back after writing"), "{damage}: {e:#}");
        assert!(!path.exists(), "{damage}: nothing under the final name");
        assert!(tmp.exists(), "{damage}: it keeps its temporary name");
        drop(lock);
    }
}

/// One output rule for every writer: an existing final name is refused before any work starts
/// (the file untouched) unless `--force`, which replaces it with a complete file.
#[test]
fn every_writer_refuses_an_existing_out_unless_forced_before_any_work() {
    let dir = scratch("fault_output_rule");
    let protocol = concat!(env!("CARGO_MANIFEST_DIR"), "/protocols/window.toml");
    let model = concat!(env!("CARGO_MANIFEST_DIR"), "/models/spiking.toml");
    let out = dir.join("existing.h5");
    let commands: [Vec<&str>; 3] = [
        vec!["protocol", protocol, "--out", s(&out)],
        vec!["validate", "--quick", "--model", model, "--out", s(&out)],
        vec!["validate", "--quick", "--mutations", "--model", model, "--out", s(&out)],
    ];
    for args in &commands {
        std::fs::write(&out, b"previous results").unwrap();
        let mut cmd = spikenav();
        cmd.args(args);
        let o = prompt(cmd);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        assert!(e.contains("exists") && e.contains("--force"), "{args:?}: {e}");
        assert_eq!(std::fs::read(&out).unwrap(), b"previous results", "{args:?}: untouched");
    }
    let o = run_ok(&["protocol", protocol, "--out", s(&out), "--force"]);
    assert!(stdout(&o).contains("wrote"), "{}", stdout(&o));
    hdf5::File::open(&out).expect("replaced by a complete file");
    // A folder that cannot be written to is refused up front too.
    let ro = dir.join("readonly");
    std::fs::create_dir_all(&ro).unwrap();
    std::fs::set_permissions(&ro, <std::fs::Permissions as std::os::unix::fs::PermissionsExt>::from_mode(0o555))
        .unwrap();
    // (root may write anywhere: then the refusal cannot happen, and the whole validation, a
    // minute of work, is not run in its place.)
    if !is_root() {
        let mut cmd = spikenav();
        cmd.args(["validate", "--quick", "--model", model, "--out", s(&ro.join("v.h5"))]);
        let o = prompt(cmd);
        assert!(stderr(&o).contains("cannot create files in"), "{}", stderr(&o));
    }
    std::fs::set_permissions(&ro, <std::fs::Permissions as std::os::unix::fs::PermissionsExt>::from_mode(0o755))
        .unwrap();
}

fn is_root() -> bool {
    // SAFETY: geteuid has no preconditions.
    unsafe { libc::geteuid() == 0 }
}

/// A lock file aimed elsewhere (a symlink to a victim, a hard link to it) is refused: the
/// victim keeps its bytes, and nothing is written. The same for an experiment folder's lock.
#[test]
fn a_lock_file_that_is_a_symlink_or_a_hard_link_is_refused_and_its_target_untouched() {
    let dir = scratch("fault_lock_aim");
    let victim = dir.join("victim.txt");
    let out = dir.join("y.h5");
    let model = concat!(env!("CARGO_MANIFEST_DIR"), "/models/rate.toml");
    for how in ["symlink", "hard link"] {
        std::fs::write(&victim, b"precious").unwrap();
        let lock = lock_path(&out);
        let _ = std::fs::remove_file(&lock);
        match how {
            "symlink" => std::os::unix::fs::symlink(&victim, &lock).unwrap(),
            _ => std::fs::hard_link(&victim, &lock).unwrap(),
        }
        let o = spikenav().args(["run", model, "--trials", "1", "--out", s(&out)]).output().unwrap();
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{how}: {e}");
        assert!(e.contains("lock file") && e.contains("refused"), "{how}: {e}");
        assert_eq!(std::fs::read(&victim).unwrap(), b"precious", "{how}: the victim is untouched");
        assert!(!out.exists(), "{how}: nothing written");
        std::fs::remove_file(&lock).unwrap();
    }
    let exp = eight_runs(&dir);
    let folder = dir.join("sweep");
    std::fs::create_dir_all(&folder).unwrap();
    std::os::unix::fs::symlink(&victim, folder.join(".spikenav.lock")).unwrap();
    let o = spikenav().args(["experiment", s(&exp), "--out", s(&folder)]).output().unwrap();
    assert!(!o.status.success() && stderr(&o).contains("symbolic link"), "{}", stderr(&o));
    assert_eq!(std::fs::read(&victim).unwrap(), b"precious");
}

/// The file is written before anything is printed: with stdout closed at once (`… | true`),
/// `protocol --out` still leaves its file (it used to die printing the table first).
#[test]
fn a_closed_stdout_does_not_lose_the_output_file() {
    let dir = scratch("fault_closed_pipe");
    let out = dir.join("p.h5");
    let protocol = concat!(env!("CARGO_MANIFEST_DIR"), "/protocols/window.toml");
    let mut child =
        spikenav().args(["protocol", protocol, "--out", s(&out)]).stdout(std::process::Stdio::piped()).spawn().unwrap();
    drop(child.stdout.take()); // the reader goes away before the first line
    let status = child.wait().unwrap();
    assert!(out.exists(), "the file is written before the table is printed (exit {status:?})");
    spikenav::record::reader::open_checked(&out).expect("and it is whole");
}

/// Under a file-size limit the write error speaks (SIGXFSZ ignored): exit status 2 with a
/// message naming the file, not a silent death by signal; no final name.
#[test]
fn a_file_size_limit_gives_a_write_error_not_a_silent_signal() {
    use std::os::unix::process::ExitStatusExt;
    let dir = scratch("fault_xfsz");
    let out = dir.join("big.h5");
    let model = concat!(env!("CARGO_MANIFEST_DIR"), "/models/rate.toml");
    let bin = env!("CARGO_BIN_EXE_spikenav");
    // 64 blocks of 512 bytes: far less than a 20-trial run file.
    let script = format!("ulimit -f 64; exec {bin} run {model} --trials 20 --out {}", s(&out));
    let o = Command::new("sh").args(["-c", &script]).output().unwrap();
    assert_eq!(o.status.signal(), None, "killed by a signal: {:?}", o.status);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("big.h5"), "the error names the file: {}", stderr(&o));
    assert!(!out.exists());
}

/// Overrides are key = value data: a `--set` holding a newline and another assignment, or a
/// comment, is refused naming it; out-of-range STDP time constants are refused naming the field.
#[test]
fn overrides_cannot_inject_keys_and_stdp_time_constants_are_bounded() {
    let dir = scratch("fault_overrides");
    let out = dir.join("x.h5");
    let rate = concat!(env!("CARGO_MANIFEST_DIR"), "/models/rate.toml");
    let spiking = concat!(env!("CARGO_MANIFEST_DIR"), "/models/spiking.toml");
    for (set, said) in [
        ("learning.eta=0.5\ntask.max_steps=3", "is not one TOML value"),
        ("learning.eta = 0.7 #=1", "is not one TOML value"),
        ("learning.eta #=1", "not a key"),
    ] {
        let o = spikenav().args(["run", rate, "--trials", "1", "--out", s(&out), "--set", set]).output().unwrap();
        assert!(stderr(&o).contains(said), "{set:?}: {}", stderr(&o));
        assert!(!out.exists());
    }
    let o = spikenav()
        .args(["run", spiking, "--trials", "1", "--out", s(&out), "--set", "spiking.tau_plus_ms=1e300"])
        .output()
        .unwrap();
    let e = stderr(&o);
    assert!(e.contains("spiking.tau_plus_ms") && e.contains("1e300") && e.contains("(0, 10000] ms"), "{e}");
}

/// Metadata under checksum: an attribute edited in a finished run file (`/task@goal_x_cm`, the
/// goal the analyses read) is named by merge with the file and redone by `--resume`; an edited
/// summary attribute (`/@confidence`) is named by every reader; a folder whose
/// `experiment.toml` was replaced by one with fewer seeds is refused by merge, the correct
/// summary kept.
#[test]
fn edited_metadata_and_a_replaced_experiment_toml_are_refused_naming_them() {
    let dir = scratch("fault_metadata");
    let exp = small_experiment(&dir, 3, 3);
    let out = dir.join("out");
    run_ok(&["experiment", s(&exp), "--out", s(&out), "--jobs", "1"]);
    let reference = dir.join("reference.h5");
    std::fs::copy(out.join("summary.h5"), &reference).unwrap();

    let victim = out.join("runs/rate_p001_s001.h5");
    hdf5::File::open_rw(&victim)
        .unwrap()
        .group("task")
        .unwrap()
        .attr("goal_x_cm")
        .unwrap()
        .write_scalar(&20.0)
        .unwrap();
    let o = spikenav().args(["merge", s(&out)]).output().unwrap();
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(e.contains(s(&victim)) && e.contains("attribute /task@goal_x_cm does not match its digest"), "{e}");
    assert_same_summary(&out.join("summary.h5"), &reference);
    let o = run_ok(&["experiment", s(&exp), "--out", s(&out), "--jobs", "1", "--resume"]);
    assert!(stdout(&o).contains("11 already finished, 1 run"), "{}", stdout(&o));
    assert_same_summary(&out.join("summary.h5"), &reference);

    let edited = dir.join("edited.h5");
    std::fs::copy(&reference, &edited).unwrap();
    hdf5::File::open_rw(&edited).unwrap().attr("confidence").unwrap().write_scalar(&0.5).unwrap();
    let o = spikenav().args(["compare-summaries", s(&reference), s(&edited)]).output().unwrap();
    assert!(!o.status.success() && stderr(&o).contains("attribute /@confidence does not match"), "{}", stderr(&o));

    // experiment.toml replaced by the same experiment with fewer seeds.
    let fewer = dir.join("fewer");
    run_ok(&["experiment", s(&exp), "--out", s(&fewer), "--jobs", "1", "--seeds", "2"]);
    std::fs::copy(fewer.join("experiment.toml"), out.join("experiment.toml")).unwrap();
    let o = spikenav().args(["merge", s(&out)]).output().unwrap();
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(e.contains("does not plan") && e.contains("rate_p000_s002.h5"), "{e}");
    assert_same_summary(&out.join("summary.h5"), &reference);
}
