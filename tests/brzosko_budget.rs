//! The budget of the Brzosko et al. 2017 kind (`config::brzosko_budget`): its run-file size
//! estimate bounds the files the kind writes (and is not a blind overestimate where nothing
//! random is in it), and an oversized run is refused up front naming what drives it.

use spikenav::api::{self, Control, Model, RunOptions, SpikeTrials};
use spikenav::config::{budget, ModelConfig};
use std::path::{Path, PathBuf};

fn model_file() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("models/brzosko2017.toml")
}

const GIB: f64 = 1024.0 * 1024.0 * 1024.0;

/// The run file of `trials` trials with `sets`, its size and the estimate's (bytes).
fn written_and_estimated(sets: &[&str], trials: usize, spikes: Option<SpikeTrials>) -> (f64, f64) {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let model = Model::load(&model_file(), &sets).unwrap();
    let dir = std::env::temp_dir().join(format!("spikenav-brzosko-budget-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{}.h5", sets.join("_").replace(['.', '='], "-")));
    let _ = std::fs::remove_file(&path);
    let opts = RunOptions { seed: 7, trials, record_spikes: spikes.clone(), ..Default::default() };
    let (_, written) = api::run_to_file(&model, &opts, &path, false, |_| Control::Continue).unwrap();
    let size = std::fs::metadata(&written).unwrap().len() as f64;
    std::fs::remove_file(&written).unwrap();
    let mut cfg = ModelConfig::load(&model_file(), &sets).unwrap();
    match spikes {
        Some(SpikeTrials::All) => cfg.recording.spike_all_trials = true,
        Some(SpikeTrials::List(l)) => cfg.recording.spike_trials = l,
        _ => {}
    }
    let e = budget::check_against(&cfg, trials, false, 1, 16.0 * GIB).unwrap();
    (size, e.file_bytes.expect("the kind's file size is estimated"))
}

#[test]
fn the_file_estimate_bounds_what_a_run_writes() {
    // The estimate is of the uncompressed data (gzip shrinks large datasets by what their
    // values allow), so it lies above the file, by at most the factor `LOOSE` here.
    const LOOSE: f64 = 2.5;
    // Nothing random in the size but the trial lengths: weights, trials, cells, the fixed part.
    let (size, est) = written_and_estimated(&["brzosko.recording.position_every_ms=0"], 6, None);
    assert!(size <= est && est <= LOOSE * size, "no positions, no spikes: wrote {size} B, estimated {est} B");
    // Positions every ms and every trial's spikes: the worst case (every trial to its timeout,
    // every place cell at its peak rate) lies above what is written.
    let sets = ["brzosko.task.timeout_ms=2000", "brzosko.recording.position_every_ms=1"];
    let (size, est) = written_and_estimated(&sets, 4, Some(SpikeTrials::All));
    assert!(size <= est, "positions and spikes: wrote {size} B, estimated {est} B");
    // Positions alone: a timed-out trial writes timeout + 1 samples, so the estimate is tight
    // for trials that time out (a 200 ms timeout, where the goal is never reached).
    let sets = ["brzosko.task.timeout_ms=200", "brzosko.recording.position_every_ms=1"];
    let (size, est) = written_and_estimated(&sets, 30, None);
    assert!(size <= est && est <= LOOSE * size, "positions: wrote {size} B, estimated {est} B");
}

#[test]
fn an_oversized_run_is_refused_naming_its_drivers() {
    let cfg = ModelConfig::load(&model_file(), &[]).unwrap();
    let e = budget::check_against(&cfg, 10_000_000_000_000_000, false, 1, 16.0 * GIB).unwrap_err().to_string();
    assert!(e.contains("estimated memory") && e.contains("trials = 10000000000000000"), "{e}");
    let e = budget::check_against(&cfg, 40, false, 1, 16.0 * GIB).unwrap();
    assert!(e.bytes < 128.0 * 1024.0 * 1024.0, "40 trials with positions every ms: {} B", e.bytes);
    let e = budget::check_against(&cfg, 400, false, 200, 1.0 * GIB).unwrap_err().to_string();
    assert!(e.contains("× 200 runs at once (--jobs)"), "{e}");
    let big = ModelConfig::load(&model_file(), &["brzosko.action_neurons.n=4096".into()]).unwrap();
    let e = budget::check_against(&big, 10_000, false, 1, 16.0 * GIB).unwrap_err().to_string();
    assert!(e.contains("estimated synapse updates") && e.contains("brzosko.action_neurons.n = 4096"), "{e}");
    let spikes = ModelConfig::load(&model_file(), &["recording.spike_all_trials=true".into()]).unwrap();
    let with = budget::check_against(&spikes, 40, false, 1, 16.0 * GIB).unwrap();
    let without = budget::check_against(&cfg, 40, false, 1, 16.0 * GIB).unwrap();
    let spikes_est = with.file_bytes.unwrap() - without.file_bytes.unwrap();
    // 40 trials × 15 000 steps × (121 × 0.4 + 40) spikes × 16 B.
    let expected = 40.0 * 15000.0 * (121.0 * 0.4 + 40.0) * 16.0;
    assert!((spikes_est / expected - 1.0).abs() < 1e-9, "{spikes_est} vs {expected}");
}
