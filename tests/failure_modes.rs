//! What happens when things go wrong: a run that diverges, damaged files given to `merge` and
//! `--resume`, two sweeps started into one folder, a full disk. In every case: a clear error
//! naming what and where, and no file under a final name that is not a finished run.

mod common;
use common::*;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

fn rate_experiment(dir: &Path, seeds: usize, trials: usize, axis: &str) -> PathBuf {
    let text = format!(
        "name = \"f\"\nmodels = [\"{}\"]\nseed = 11\nseeds = {seeds}\ntrials = {trials}\n[set]\ntask.max_steps = 300\n{axis}",
        rate_model()
    );
    let path = dir.join("f.toml");
    std::fs::write(&path, text).unwrap();
    path
}

fn runs_in(out: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(out.join("runs"))
        .map(|d| d.map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect())
        .unwrap_or_default();
    v.sort();
    v
}

#[test]
fn a_diverging_run_stops_naming_step_trial_and_suspects_and_leaves_only_a_tmp() {
    let dir = scratch("diverge");
    // η = 1e300 makes δ NaN within a few steps (caught by the per-step check); in the spiking
    // model η = 1e307 makes the weights overflow first, to inf or NaN by the trajectory (caught by the once-per-trial check;
    // δ̂ stays finite because the read-out's counts are bounded; in trial 1 or 2, by the trajectory). (τ_c = 1e300 with place cells
    // spiking into the traces used to do it through κ ∝ τ_c(1 − e^{−T/τ_c}) rounding to 0; the
    // calibration over the measured bump keeps κ finite there, as it is.)
    for (model, set, caught) in [
        ("rate.toml", &["learning.eta=1e300"][..], "δ = NaN"),
        ("spiking.toml", &["learning.eta=1e307"][..], "a weight w_ij = "),
    ] {
        let out = dir.join(format!("{model}.h5"));
        let m = format!("{}/models/{model}", env!("CARGO_MANIFEST_DIR"));
        let sets = set.iter().flat_map(|kv| ["--set", kv]);
        let o = spikenav().args(["run", &m, "--trials", "3"]).args(sets).args(["--out", s(&out)]).output().unwrap();
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{model}: {e}");
        for needle in
            [caught, "the run diverged", "at step", "of trial ", "learning.eta", "learning.tau_c_ms", ".h5.tmp"]
        {
            assert!(e.contains(needle), "{model}: `{needle}` missing from: {e}");
        }
        assert!(!out.exists(), "{model}: a diverged run left a file under its final name");
        // The partial file holds what was recorded up to the divergence, for inspection.
        let tmp = PathBuf::from(format!("{}.tmp", out.display()));
        let f = hdf5::File::open(&tmp).unwrap();
        assert!(f.dataset("steps/delta").unwrap().size() >= 1, "{model}: the partial steps are in the .tmp");
    }

    // In an experiment: the other runs finish, the diverged one is not taken as finished by
    // merge or --resume, and no summary is written.
    let exp = rate_experiment(&dir, 2, 2, "[[axis]]\nkey = \"learning.eta\"\nvalues = [0.03, 1e300]\n");
    let out = dir.join("exp");
    let o = spikenav().args(["experiment", s(&exp), "--out", s(&out), "--jobs", "1"]).output().unwrap();
    assert!(!o.status.success());
    assert!(stderr(&o).contains("run rate_p001_s000") && stderr(&o).contains("diverged"), "{}", stderr(&o));
    assert!(!out.join("summary.h5").exists());
    assert!(runs_in(&out).contains(&"rate_p001_s000.h5.tmp".to_string()), "{:?}", runs_in(&out));
    assert!(!runs_in(&out).contains(&"rate_p001_s000.h5".to_string()));
    let o = spikenav().args(["merge", s(&out)]).output().unwrap();
    assert!(!o.status.success() && stderr(&o).contains("rate_p001_s000"), "{}", stderr(&o));
    let o = spikenav().args(["experiment", s(&exp), "--out", s(&out), "--jobs", "1", "--resume"]).output().unwrap();
    assert!(!o.status.success() && stderr(&o).contains("diverged"), "--resume redoes it and diverges again");
    assert!(!out.join("summary.h5").exists());
}

#[test]
fn damaged_run_files_are_named_by_merge_and_redone_by_resume() {
    let dir = scratch("damaged");
    let exp = rate_experiment(&dir, 6, 3, "");
    let (out, reference) = (dir.join("out"), dir.join("reference"));
    run_ok(&["experiment", s(&exp), "--out", s(&reference), "--jobs", "1"]);
    run_ok(&["experiment", s(&exp), "--out", s(&out), "--jobs", "1"]);
    let run = |k: usize| out.join(format!("runs/rate_p000_s{k:03}.h5"));
    let len = std::fs::metadata(run(0)).unwrap().len();
    // Truncated, overwritten with noise, emptied, and one byte flipped in the superblock.
    std::fs::OpenOptions::new().write(true).open(run(0)).unwrap().set_len(len / 3).unwrap();
    std::fs::write(run(1), vec![0x5a_u8; 4096]).unwrap();
    std::fs::write(run(2), b"").unwrap();
    let mut bytes = std::fs::read(run(3)).unwrap();
    bytes[0] ^= 0xff;
    std::fs::write(run(3), bytes).unwrap();
    // Damage inside the data, which HDF5 does not notice: one latency and one start position.
    {
        let f = hdf5::File::open_rw(run(4)).unwrap();
        let d = f.dataset("trials/latency").unwrap();
        let mut lat: Vec<u32> = d.read_raw().unwrap();
        lat[1] = lat[1].wrapping_add(1 << 20);
        d.write_raw(&lat).unwrap();
        let f = hdf5::File::open_rw(run(5)).unwrap();
        let d = f.dataset("trials/start_cm").unwrap();
        let mut st: Vec<f64> = d.read_raw().unwrap();
        st[0] = 79.5 - st[0];
        d.write_raw(&st).unwrap();
    }

    let o = spikenav().args(["merge", s(&out)]).output().unwrap();
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(!e.contains("panicked"), "{e}");
    assert!(e.contains("6 of 6 runs are missing or unreadable"), "{e}");
    assert!(e.contains("the file is damaged"), "{e}");
    for k in 0..6 {
        assert!(e.contains(s(&run(k))), "merge names {}: {e}", run(k).display());
    }
    // The earlier summary is never deleted: kept unchanged, and the error says it is older.
    assert!(e.contains("is kept unchanged from an earlier merge"), "{e}");
    assert_same_summary(&out.join("summary.h5"), &reference.join("summary.h5"));

    // --resume redoes exactly the damaged runs, and the summary is the uninterrupted one.
    let o = run_ok(&["experiment", s(&exp), "--out", s(&out), "--jobs", "1", "--resume"]);
    assert!(stdout(&o).contains("0 already finished, 6 run"), "{}", stdout(&o));
    assert_same_summary(&out.join("summary.h5"), &reference.join("summary.h5"));

    // A damaged experiment.toml, a summary or a run file given where a folder is expected,
    // a summary given as a model: errors that name the file.
    std::fs::write(out.join("experiment.toml"), "seeds = [").unwrap();
    for args in [vec!["merge", s(&out)], vec!["experiment", s(&exp), "--out", s(&out), "--resume"]] {
        let o = spikenav().args(&args).output().unwrap();
        assert!(!o.status.success() && stderr(&o).contains("experiment.toml"), "{args:?}: {}", stderr(&o));
    }
    let summary = reference.join("summary.h5");
    for args in [
        vec!["merge".to_string(), s(&summary).to_string()],
        vec!["merge".into(), s(&reference.join("runs/rate_p000_s000.h5")).into()],
        vec!["validate".into(), "--quick".into(), "--model".into(), s(&summary).into()],
        vec!["run".into(), s(&summary).into(), "--out".into(), s(&dir.join("x.h5")).into()],
    ] {
        let o = spikenav().args(&args).output().unwrap();
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        assert!(e.contains(&args[args.len() - 1]) || e.contains(s(&summary)), "{args:?} names the file: {e}");
    }
}

/// Stop or continue a process (SIGSTOP / SIGCONT) by its id.
fn signal(pid: u32, sig: &str) {
    assert!(std::process::Command::new("kill").args([sig, &pid.to_string()]).status().unwrap().success());
}

/// A child that is continued and killed if the test fails while it is stopped.
struct Held(std::process::Child);

impl Drop for Held {
    fn drop(&mut self) {
        if self.0.try_wait().ok().flatten().is_none() {
            let _ = std::process::Command::new("kill").args(["-CONT", &self.0.id().to_string()]).status();
            let _ = self.0.kill();
            let _ = self.0.wait();
        }
    }
}

#[test]
fn a_second_sweep_into_a_busy_folder_refuses_and_the_first_finishes_correctly() {
    let dir = scratch("two_sweeps");
    let exp = rate_experiment(&dir, 6, 20, "[[axis]]\nkey = \"learning.tau_c_ms\"\nvalues = [0.0, 448.142]\n");
    let (out, reference) = (dir.join("out"), dir.join("reference"));
    run_ok(&["experiment", s(&exp), "--out", s(&reference), "--jobs", "2"]);

    // Sweep A, frozen (SIGSTOP) as soon as it has written its experiment.toml: it holds the
    // folder's lock for as long as it lives, however slowly it runs.
    let mut a = Held(spikenav().args(["experiment", s(&exp), "--out", s(&out), "--jobs", "1"]).spawn().unwrap());
    let t0 = Instant::now();
    while !out.join("experiment.toml").exists() {
        assert!(t0.elapsed() < Duration::from_secs(120), "sweep A did not start");
        std::thread::sleep(Duration::from_millis(1));
    }
    signal(a.0.id(), "-STOP");
    assert!(a.0.try_wait().unwrap().is_none(), "sweep A finished before it could be held");
    for args in [
        vec!["experiment", s(&exp), "--out", s(&out), "--jobs", "1"],
        vec!["experiment", s(&exp), "--out", s(&out), "--jobs", "1", "--resume"],
        vec!["experiment", s(&exp), "--out", s(&out), "--jobs", "1", "--shard", "0/2"],
        vec!["merge", s(&out)],
    ] {
        let o = spikenav().args(&args).output().unwrap();
        let e = stderr(&o);
        assert!(!o.status.success(), "{args:?} ran beside sweep A");
        assert!(e.contains("is in use") && e.contains(s(&out)) && e.contains(".spikenav.lock"), "{args:?}: {e}");
    }
    signal(a.0.id(), "-CONT");
    assert!(a.0.wait().unwrap().success(), "sweep A completes");
    assert_same_summary(&out.join("summary.h5"), &reference.join("summary.h5"));

    // Shards of one array run side by side; the same shard twice does not.
    let sharded = dir.join("sharded");
    let mut s0 = Held(
        spikenav()
            .args(["experiment", s(&exp), "--out", s(&sharded), "--shard", "0/2", "--jobs", "1"])
            .spawn()
            .unwrap(),
    );
    let t0 = Instant::now();
    while !sharded.join(".spikenav.shard-0-of-2.lock").exists() || !sharded.join("experiment.toml").exists() {
        assert!(t0.elapsed() < Duration::from_secs(120), "shard 0 did not start");
        std::thread::sleep(Duration::from_millis(1));
    }
    signal(s0.0.id(), "-STOP");
    assert!(s0.0.try_wait().unwrap().is_none(), "shard 0 finished before it could be held");
    let o =
        spikenav().args(["experiment", s(&exp), "--out", s(&sharded), "--shard", "0/2", "--resume"]).output().unwrap();
    assert!(!o.status.success() && stderr(&o).contains("shard 0/2"), "{}", stderr(&o));
    run_ok(&["experiment", s(&exp), "--out", s(&sharded), "--shard", "1/2", "--jobs", "1"]);
    signal(s0.0.id(), "-CONT");
    assert!(s0.0.wait().unwrap().success());
    run_ok(&["merge", s(&sharded)]);
    assert_same_summary(&sharded.join("summary.h5"), &reference.join("summary.h5"));
}

/// A small tmpfs mounted on `dir` (root only), unmounted when dropped.
struct Tmpfs(PathBuf);

impl Tmpfs {
    fn mount(dir: &Path, size: &str) -> Option<Self> {
        std::fs::create_dir_all(dir).unwrap();
        let ok = std::process::Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs", s(dir)])
            .stderr(std::process::Stdio::null())
            .status()
            .is_ok_and(|st| st.success());
        ok.then(|| Tmpfs(dir.to_path_buf()))
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = std::process::Command::new("umount").arg(&self.0).status();
    }
}

/// Run the binary with output limited to a full disk: a 1 MiB tmpfs when `mount` works (root),
/// else a 1 MiB file-size limit (`ulimit -f`, SIGXFSZ ignored so writes fail with EFBIG).
fn on_full_disk(dir: &Path, args: &[&str]) -> (std::process::Output, &'static str) {
    // SPIKENAV_TEST_NO_TMPFS=1 takes the `ulimit -f` path even as root, to check it.
    let _fs = if std::env::var_os("SPIKENAV_TEST_NO_TMPFS").is_some() { None } else { Tmpfs::mount(dir, "1m") };
    let how = if _fs.is_some() { "tmpfs" } else { "ulimit -f" };
    let bin = env!("CARGO_BIN_EXE_spikenav");
    let out = if _fs.is_some() {
        std::process::Command::new(bin).args(args).output().unwrap()
    } else {
        std::fs::create_dir_all(dir).unwrap();
        let script = "trap '' XFSZ; ulimit -f 1024; exec \"$0\" \"$@\"";
        std::process::Command::new("bash").arg("-c").arg(script).arg(bin).args(args).output().unwrap()
    };
    // What is left on the full disk, copied out before it is unmounted; a file under a final
    // name that does not open is listed as UNREADABLE.
    let names: Vec<String> = files(dir)
        .into_iter()
        .map(|f| if f.ends_with(".h5") && hdf5::File::open(&f).is_err() { format!("UNREADABLE {f}") } else { f })
        .collect();
    std::fs::write(dir.with_extension("listing"), names.join("\n")).unwrap();
    (out, how)
}

fn files(dir: &Path) -> Vec<String> {
    let mut v = Vec::new();
    if let Ok(rd) = std::fs::read_dir(dir) {
        for e in rd.flatten() {
            let p = e.path();
            if p.is_dir() {
                v.extend(files(&p));
            } else {
                v.push(p.display().to_string());
            }
        }
    }
    v.sort();
    v
}

#[test]
fn a_full_disk_gives_a_clear_error_and_no_finished_file() {
    let dir = scratch("full_disk");
    let spiking = format!("{}/models/spiking.toml", env!("CARGO_MANIFEST_DIR"));
    let disk = dir.join("disk");
    let out = disk.join("run.h5");
    let (o, how) = on_full_disk(&disk, &["run", &spiking, "--trials", "3", "--record-spikes", "all", "--out", s(&out)]);
    let e = stderr(&o);
    println!("full disk by {how}: {e}");
    assert_eq!(o.status.code(), Some(2), "{how}: {e}");
    assert!(e.contains("run.h5.tmp"), "{how}: the error names the file: {e}");
    assert!(e.contains("No space left on device") || e.contains("File too large"), "{how}: {e}");
    let left = std::fs::read_to_string(disk.with_extension("listing")).unwrap();
    assert!(!left.lines().any(|l| l.ends_with(".h5")), "{how}: a finished file on a full disk: {left}");

    // An experiment into a full disk: an error, no summary, no run under a final name that is
    // not complete. (A file-size limit does not fill a disk with small run files: tmpfs only.)
    if how != "tmpfs" {
        println!("no tmpfs here: the experiment on a full disk is not checked");
        return;
    }
    // 200 runs cannot fit even at their least (src/config/disk.rs): refused up front. Seven
    // fit at their least (7 × 136 kiB) but not as written (≈ 300 kB each): the disk fills.
    let big = rate_experiment(&dir, 200, 30, "");
    let (o, _) =
        on_full_disk(&dir.join("disk3"), &["experiment", s(&big), "--out", s(&dir.join("disk3/out")), "--jobs", "1"]);
    assert!(stderr(&o).contains("estimated disk use"), "{}", stderr(&o));
    let exp = rate_experiment(&dir, 7, 30, "");
    let disk = dir.join("disk2");
    let (o, how) = on_full_disk(&disk, &["experiment", s(&exp), "--out", s(&disk.join("out")), "--jobs", "1"]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{how}: {e}");
    assert!(e.contains("No space left on device") || e.contains("File too large"), "{how}: {e}");
    let left = std::fs::read_to_string(disk.with_extension("listing")).unwrap();
    assert!(!left.contains("summary.h5") && !left.contains("UNREADABLE"), "{how}: {left}");
    assert!(left.contains(".h5.tmp"), "{how}: the run that hit the full disk keeps its temporary name: {left}");
}

#[test]
fn analysis_scripts_name_a_damaged_file_without_a_traceback() {
    let dir = scratch("analysis_damaged");
    let exp = rate_experiment(&dir, 1, 2, "");
    let out = dir.join("out");
    run_ok(&["experiment", s(&exp), "--out", s(&out), "--jobs", "1"]);
    let run = out.join("runs/rate_p000_s000.h5");
    let len = std::fs::metadata(&run).unwrap().len();
    std::fs::OpenOptions::new().write(true).open(&run).unwrap().set_len(len / 2).unwrap();
    std::fs::write(out.join("summary.h5"), b"not hdf5").unwrap();
    let png = s(&dir.join("x.png")).to_string();
    let py = venv_python();
    let a = |f: &str| format!("{}/analysis/{f}", env!("CARGO_MANIFEST_DIR"));
    for (args, file) in [
        (vec![a("fig2.py"), s(&run).into(), "-o".into(), png.clone()], s(&run)),
        (vec![a("raster.py"), s(&run).into(), "--trial".into(), "1".into(), "-o".into(), png.clone()], s(&run)),
        (vec![a("check_runfile.py"), s(&run).into()], s(&run)),
        (vec![a("tau_sweep.py"), s(&out).into(), "-o".into(), png.clone()], "summary.h5"),
        (vec![a("compare.py"), s(&out.join("summary.h5")).into(), "-o".into(), png.clone()], "summary.h5"),
    ] {
        let o = std::process::Command::new(py).args(&args).output().unwrap();
        let e = stderr(&o);
        assert!(!o.status.success(), "{args:?} accepted a damaged file");
        assert!(e.contains(file) && !e.contains("Traceback"), "{args:?}: {e}");
    }
}
