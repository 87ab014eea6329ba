//! Helpers shared by the integration tests: a scratch folder, a small rate-model experiment,
//! the binary under test and the shipped models.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A fresh, empty scratch folder for one test.
pub fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The repository's rate model (absolute path, so experiment files may live anywhere).
pub fn rate_model() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("models/rate.toml").display().to_string()
}

/// A small experiment: two rate-model variants (the table form of `models`) × two τ_c points
/// × `seeds` replicates × `trials` trials.
pub fn small_experiment(dir: &Path, seeds: usize, trials: usize) -> PathBuf {
    let m = rate_model();
    let text = format!(
        r#"name = "small"
models = [{{ name = "rate", path = "{m}" }}, {{ name = "rate_fast", path = "{m}", set = {{ "learning.eta" = 0.05 }} }}]
seed = 7
seeds = {seeds}
trials = {trials}

[set]
task.max_steps = 500

[recording]
map_trials = [2]
spike_trials = [1]   # the rate model file has no spike_trials key: still accepted

[[axis]]
key = "learning.tau_c_ms"
values = [0, 448.142]

[report]
blocks = [[1, 2], [1, 100]]
criterion_window = 2
"#
    );
    let path = dir.join("small.toml");
    std::fs::write(&path, text).unwrap();
    path
}

pub fn spikenav() -> Command {
    Command::new(env!("CARGO_BIN_EXE_spikenav"))
}

/// Run the binary, panic with its output unless it succeeds.
pub fn run_ok(args: &[&str]) -> Output {
    let out = spikenav().args(args).output().unwrap();
    assert!(out.status.success(), "spikenav {args:?} failed:\n{}\n{}", stdout(&out), stderr(&out));
    out
}

pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Assert that two summary files hold the same datasets and attributes.
pub fn assert_same_summary(a: &Path, b: &Path) {
    let diffs = spikenav::experiment::compare::compare_files(a, b).unwrap();
    assert!(diffs.is_empty(), "{} vs {}:\n{}", a.display(), b.display(), diffs.join("\n"));
}

/// The repository's spiking model with `overrides`.
pub fn spiking_model(overrides: &[&str]) -> spikenav::config::ModelConfig {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/models/spiking.toml");
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    spikenav::config::ModelConfig::load(std::path::Path::new(path), &o).expect("models/spiking.toml loads")
}

/// The repository's rate model with `overrides`, parsed.
pub fn rate_model_config(overrides: &[&str]) -> spikenav::config::ModelConfig {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/models/rate.toml");
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    spikenav::config::ModelConfig::load(std::path::Path::new(path), &o).expect("models/rate.toml loads")
}

/// What a finished command printed, for an assertion message.
pub fn describe(what: &str, out: &Output) -> String {
    format!(
        "{what}: {}\n--- stdout\n{}\n--- stderr\n{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

/// The analysis venv's python: `scripts/ensure-venv.sh` creates it on first use (and
/// reinstalls when `analysis/requirements.txt` changed); asked once per test binary.
pub fn venv_python() -> &'static Path {
    static PY: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    PY.get_or_init(|| {
        let out = Command::new("bash")
            .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/ensure-venv.sh"))
            .output()
            .expect("running scripts/ensure-venv.sh");
        assert!(out.status.success(), "{}", describe("scripts/ensure-venv.sh", &out));
        let py = PathBuf::from(String::from_utf8_lossy(&out.stdout).trim());
        assert!(py.exists(), "ensure-venv.sh printed {}, which does not exist", py.display());
        py
    })
}

/// The trial records of `cfg` run for `trials` trials on each of `seeds` (seeds in parallel,
/// each on its own `RunId`, so the result does not depend on the thread count).
pub fn trials_of_seeds(
    cfg: &spikenav::config::ModelConfig,
    seeds: std::ops::RangeInclusive<u64>,
    trials: usize,
) -> Vec<Vec<spikenav::task::record::TrialRecord>> {
    use rayon::prelude::*;
    use spikenav::simulation::{run_model, Shadow};
    seeds
        .into_par_iter()
        .map(|seed| {
            let mut rec = spikenav::task::MemoryRecorder::new();
            let run = spikenav::rng::RunId::new(seed, 0);
            run_model(cfg, run, trials, Shadow::Off, &mut rec, |_| {}).expect("run").trials
        })
        .collect()
}

/// Summed latency over summed optimal latency of the trials `late` (0-based indices) of every
/// run: how far from the shortest path the agent still is once it has had time to learn.
pub fn late_latency_ratio(runs: &[Vec<spikenav::task::record::TrialRecord>], late: std::ops::Range<usize>) -> f64 {
    let late: Vec<_> = runs.iter().flat_map(|r| &r[late.clone()]).collect();
    let latency: f64 = late.iter().map(|t| t.latency as f64).sum();
    let optimal: f64 = late.iter().map(|t| t.optimal_latency as f64).sum();
    latency / optimal
}

/// Every `.rs` file below `dir` (recursively), in directory order.
pub fn rust_sources(dir: &Path) -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push(p);
            }
        }
    }
    let mut out = Vec::new();
    walk(dir, &mut out);
    out
}
