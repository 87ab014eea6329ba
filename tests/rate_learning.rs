//! End-to-end learning of the rate model with the defaults of docs/model.md, over many seeds, against the
//! figures docs/model.md §3 gives for an independent implementation.

use rayon::prelude::*;
use spikenav::config::ModelConfig;
use spikenav::rng::RunId;
use spikenav::simulation::{run_model, Shadow};
use spikenav::task::NullRecorder;
use spikenav::task::TrialSummary;

const SEEDS: u64 = 50;
const TRIALS: usize = 50;

fn run_seeds(overrides: &[&str], trials: usize) -> Vec<TrialSummary> {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/models/rate.toml")).unwrap();
    let mut cfg = ModelConfig::from_toml_str(&text, &o).unwrap();
    cfg.recording.map_trials = vec![10, 30];
    (0..SEEDS)
        .into_par_iter()
        .map(|r| run_model(&cfg, RunId::new(2003, r), trials, Shadow::Off, &mut NullRecorder, |_| {}).unwrap())
        .collect()
}

/// Mean over seeds and over trials lo..=hi (1-based) of latency and optimal latency.
fn block(runs: &[TrialSummary], lo: usize, hi: usize) -> (f64, f64) {
    let (mut l, mut o, mut n) = (0.0, 0.0, 0.0);
    for r in runs {
        for t in &r.trials[lo - 1..hi] {
            l += t.latency as f64;
            o += t.optimal_latency as f64;
            n += 1.0;
        }
    }
    (l / n, o / n)
}

fn map_error(runs: &[TrialSummary], trial: usize) -> f64 {
    runs.iter().map(|r| r.map_errors_deg.iter().find(|(k, _)| *k == trial).unwrap().1).sum::<f64>() / runs.len() as f64
}

#[test]
fn rate_model_learns_the_task_like_the_paper() {
    let runs = run_seeds(&[], TRIALS);
    for k in [1, 2, 3, 5, 10, 20, 30, 50] {
        let (l, o) = block(&runs, k, k);
        eprintln!("trial {k:>2}: latency {l:7.1}  optimal {o:5.1}  ratio {:5.2}", l / o);
    }
    let (early, _) = block(&runs, 1, 3);
    let (late, late_opt) = block(&runs, 10, 30);
    let (around10, opt10) = block(&runs, 8, 12);
    let (l21, o21) = block(&runs, 21, 30);
    let (m10, m30) = (map_error(&runs, 10), map_error(&runs, 30));
    let censored = runs.iter().flat_map(|r| &r.trials).filter(|t| t.censored).count();
    eprintln!(
        "trials 1-3 {early:.1}; 8-12 {:.2}x opt; 10-30 {:.2}x opt; 21-30 {:.2}x opt; map err {m10:.1}° after 10, {m30:.1}° after 30; censored {censored}/{}",
        around10 / opt10,
        late / late_opt,
        l21 / o21,
        runs.len() * TRIALS
    );
    // The acceptance figures.
    assert!(late <= 2.0 * late_opt, "trials 10-30: {late:.1} > 2 × optimal {late_opt:.1}");
    assert!(early >= 5.0 * late, "trials 1-3 ({early:.1}) not ≥ 5× trials 10-30 ({late:.1})");
    assert!(m30 < 30.0, "map error after 30 trials {m30:.1}° ≥ 30°");
    // docs/model.md §3's independent implementation, within noise: ≈1.5× around trial 10, ≈1.4× over
    // trials 21-30, map ≈28° after 10 and ≈23° after 30, < 1 % censored.
    assert!((1.2..1.9).contains(&(around10 / opt10)), "trials 8-12 ratio {:.2}", around10 / opt10);
    assert!((1.15..1.7).contains(&(l21 / o21)), "trials 21-30 ratio {:.2}", l21 / o21);
    assert!((20.0..36.0).contains(&m10), "map error after 10 trials {m10:.1}°");
    assert!((16.0..30.0).contains(&m30), "map error after 30 trials {m30:.1}°");
    assert!((censored as f64) < 0.01 * (runs.len() * TRIALS) as f64, "{censored} censored trials");
}

#[test]
fn without_a_trace_learning_is_slower() {
    // docs/model.md §3: with α = 0 learning is about 2× slower over trials 1-20.
    let with = run_seeds(&[], 20);
    let without = run_seeds(&["learning.tau_c_ms=0"], 20);
    let (lw, _) = block(&with, 1, 20);
    let (lo, _) = block(&without, 1, 20);
    eprintln!("mean latency trials 1-20: with trace {lw:.1}, without {lo:.1} (ratio {:.2})", lo / lw);
    assert!(lo > 1.4 * lw, "no-trace latency {lo:.1} not clearly above with-trace {lw:.1}");
}
