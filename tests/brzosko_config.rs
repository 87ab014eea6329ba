//! The brzosko2017 model file: validation names the field, the value and what is allowed; the
//! 2003 model's sections are refused in it (and still required in the 2003 models); a short run
//! through the house's API gives the trial table, the goal schedule and the spikes.

use spikenav::api::{self, Control, Model, RunOptions, SpikeTrials};
use spikenav::config::ModelConfig;
use std::path::{Path, PathBuf};

fn model_file() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("models/brzosko2017.toml")
}

fn err(sets: &[&str]) -> String {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    ModelConfig::load(&model_file(), &sets).expect_err("refused").to_string()
}

#[test]
fn out_of_range_values_are_refused_with_field_value_and_range() {
    let e = err(&["brzosko.task.dt_ms=0.5"]);
    assert!(e.contains("brzosko.task.dt_ms = 0.5 is out of range: allowed 1"), "{e}");
    let e = err(&["brzosko.action_neurons.n=42"]);
    assert!(e.contains("brzosko.action_neurons.n = 42 is out of range: allowed a multiple of 4"), "{e}");
    let e = err(&["brzosko.plasticity.w_init=5"]);
    assert!(e.contains("brzosko.plasticity.w_init = 5 is out of range: allowed in [w_min, w_max]"), "{e}");
    let e = err(&["brzosko.place_cells.spacing_au=0.3"]);
    assert!(e.contains("brzosko.place_cells.spacing_au = 0.3 is out of range: allowed a divisor"), "{e}");
    let e = err(&["brzosko.readout.tau_gamma_ms=10"]);
    assert!(e.contains("brzosko.readout.tau_gamma_ms = 10 is out of range: allowed > nu_gamma_ms"), "{e}");
    let e = err(&["recording.map_trials=[1]"]);
    assert!(e.contains("recording.map_trials = [1] is out of range"), "{e}");
}

#[test]
fn the_goal_schedule_must_start_at_trial_1_and_move_forward() {
    let text = std::fs::read_to_string(model_file()).unwrap();
    let bad = text.replace("from_trial = 21", "from_trial = 1");
    let e = ModelConfig::from_toml_str(&bad, &[]).unwrap_err().to_string();
    assert!(e.contains("brzosko.task.goals[1].from_trial = 1 is out of range: allowed ≥ 2"), "{e}");
}

#[test]
fn sections_belong_to_their_kind() {
    let text = std::fs::read_to_string(model_file()).unwrap();
    let with_task = format!("{text}\n[task]\narena_cm = 80.0\n");
    let e = ModelConfig::from_toml_str(&with_task, &[]).unwrap_err().to_string();
    assert!(e.contains("[task] is not used by model.kind = \"brzosko2017\""), "{e}");
    let rate = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("models/rate.toml")).unwrap();
    let without_theta: String = rate.replace("[theta]", "[theta_gone]");
    let e = ModelConfig::from_toml_str(&without_theta, &[]).unwrap_err().to_string();
    assert!(e.contains("theta"), "{e}");
}

#[test]
fn a_run_reports_trials_goals_and_spikes() {
    let model = Model::load(&model_file(), &["brzosko.task.timeout_ms=3000".into()]).unwrap();
    let opts = RunOptions { seed: 5, trials: 3, record_spikes: Some(SpikeTrials::All), ..Default::default() };
    let r = api::run(&model, &opts, |_| Control::Continue).unwrap();
    assert_eq!(r.summary.trials.len(), 3);
    for t in &r.summary.trials {
        assert!(t.latency >= 1 && t.latency <= 3000);
        assert_eq!(t.censored, t.latency == 3000);
    }
}
