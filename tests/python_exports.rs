//! The users' tools on a real spiking run: NWB export read back with pynwb (and checked by
//! pynwb's validator and nwbinspector), Neo spike trains equal to the run file's spikes, the
//! Elephant example, and the trial replay (GIF frame count, a PNG frame, MP4 when ffmpeg is
//! there). One short run with spikes and synapse monitors is shared by the tests.

mod common;
use common::{describe, venv_python};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn dir() -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join("python-exports")
}

/// Trials 1 and 3 with spikes, synapse monitors (strongest 6 and the tag field) in trial 3.
fn run_file() -> &'static Path {
    static RUN: OnceLock<PathBuf> = OnceLock::new();
    RUN.get_or_init(|| {
        let d = dir();
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        let out = d.join("run.h5");
        let o = Command::new(env!("CARGO_BIN_EXE_spikenav"))
            .arg("run")
            .arg(repo().join("models/spiking.toml"))
            .args(["--trials", "3", "--seed", "7", "--record-spikes", "1,3", "--set", "task.max_steps=120"])
            .args(["--record-synapses", "strongest:6,field", "--synapse-trials", "3", "--out"])
            .arg(&out)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", describe("spikenav run", &o));
        out
    })
}

fn python(script: &str, args: &[&str]) -> String {
    let o = Command::new(venv_python())
        .arg(repo().join("analysis").join(script))
        .args(args)
        .env("MPLBACKEND", "Agg")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", describe(script, &o));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Latency of trial `k` as the run file has it.
fn latency(k: usize) -> usize {
    let f = hdf5::File::open(run_file()).unwrap();
    let lat: Vec<u32> = f.dataset("trials/latency").unwrap().read_raw().unwrap();
    lat[k - 1] as usize
}

#[test]
fn run_file_with_monitors_meets_the_contract() {
    python("check_runfile.py", &[s(run_file())]);
}

#[test]
fn nwb_export_round_trips_through_pynwb_and_validates() {
    let nwb = dir().join("run.nwb");
    let out = python("to_nwb.py", &[s(run_file()), "-o", s(&nwb)]);
    assert!(out.contains("472 units"), "{out}");
    let out = python("check_nwb.py", &[s(run_file()), s(&nwb)]);
    assert!(out.contains("no errors"), "{out}");
}

#[test]
fn neo_spiketrains_equal_the_run_files_spikes_and_elephant_runs_on_them() {
    let out = python("check_neo.py", &[s(run_file()), "--trial", "1", "--trial", "3", "--complete"]);
    assert!(out.contains("action_cells"), "{out}");
    let png = dir().join("stats.png");
    let out = python("spike_stats.py", &[s(run_file()), "--trial", "3", "-o", s(&png)]);
    assert!(out.contains("median CV") && out.contains("cross-correlogram"), "{out}");
    assert!(std::fs::read(&png).unwrap().starts_with(b"\x89PNG"));
}

#[test]
fn replay_renders_one_frame_per_step() {
    let n = latency(3);
    let steps = n.min(5);
    let gif = dir().join("replay.gif");
    python("replay.py", &[s(run_file()), "--trial", "3", "--steps", &format!("1:{steps}"), "-o", s(&gif)]);
    let count = |code: &str| {
        let o = Command::new(venv_python()).args(["-c", code]).output().unwrap();
        assert!(o.status.success(), "{}", describe("counting frames", &o));
        String::from_utf8_lossy(&o.stdout).trim().parse::<usize>().unwrap()
    };
    let frames = count(&format!("from PIL import Image; print(Image.open({:?}).n_frames)", s(&gif)));
    assert_eq!(frames, steps, "GIF frames of trial 3, steps 1..{steps}");
    let png = dir().join("frame.png");
    python("replay.py", &[s(run_file()), "--trial", "3", "--frame", "2", "-o", s(&png)]);
    assert!(std::fs::metadata(&png).unwrap().len() > 20_000);
    // A trial without recorded spikes (trial 2) replays from /steps.
    let gif2 = dir().join("replay2.gif");
    python("replay.py", &[s(run_file()), "--trial", "2", "--steps", "1:3", "-o", s(&gif2)]);
    assert_eq!(count(&format!("from PIL import Image; print(Image.open({:?}).n_frames)", s(&gif2))), 3);
    if Command::new("ffprobe").arg("-version").output().is_ok_and(|o| o.status.success()) {
        let mp4 = dir().join("replay.mp4");
        python("replay.py", &[s(run_file()), "--trial", "3", "--steps", &format!("1:{steps}"), "-o", s(&mp4)]);
        let o = Command::new("ffprobe")
            .args(["-v", "error", "-count_frames", "-select_streams", "v:0", "-show_entries"])
            .args(["stream=nb_read_frames", "-of", "csv=p=0"])
            .arg(&mp4)
            .output()
            .unwrap();
        assert_eq!(String::from_utf8_lossy(&o.stdout).trim().parse::<usize>().unwrap(), steps, "MP4 frames");
    }
}
