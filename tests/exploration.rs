//! ε-greedy exploration (paper §III) in the closed loop of both models: the recorded ε is the
//! schedule's, and the executed action a^x differs from the greedy a^o on a fraction ε of the
//! steps. Both checks are needed: forcing ε to 0 in the trial loop records 0 (and then matches
//! "explored on 0 % of the steps"), bypassing the draw records the schedule but never explores.

mod common;

use rayon::prelude::*;
use spikenav::cells::EpsilonSchedule;
use spikenav::config::ModelConfig;
use spikenav::rng::RunId;
use spikenav::simulation::{run_model, Shadow};
use spikenav::task::record::StepRecord;
use spikenav::task::MemoryRecorder;

/// The steps of `seeds` runs of `trials` trials each.
fn steps(cfg: &ModelConfig, seeds: u64, trials: usize) -> Vec<Vec<StepRecord>> {
    (1..=seeds)
        .into_par_iter()
        .map(|seed| {
            let mut rec = MemoryRecorder::new();
            run_model(cfg, RunId::new(seed, 0), trials, Shadow::Off, &mut rec, |_| {}).expect("run");
            rec.steps
        })
        .collect()
}

/// Every recorded ε equals the schedule's, restarted at each trial.
fn assert_epsilon_is_the_schedule(cfg: &ModelConfig, runs: &[Vec<StepRecord>]) {
    for (r, steps) in runs.iter().enumerate() {
        let mut schedule = EpsilonSchedule::new(&cfg.exploration);
        for (k, s) in steps.iter().enumerate() {
            if k == 0 || s.trial != steps[k - 1].trial {
                schedule.reset();
            }
            assert_eq!(s.epsilon.to_bits(), schedule.epsilon().to_bits(), "run {r}, step {k}: recorded ε");
            schedule.advance();
        }
    }
}

/// Every recorded ε equals the closed form of the paper's schedule, written out here
/// independently of [`EpsilonSchedule`]: at step j of a trial (0-based) ε = min(ε_max,
/// ε_0 · exp((j mod C)/τ_ε)), where ε_max is first reached at k_max (the first k with
/// ε_0 · exp(k/τ_ε) ≥ ε_max) and held for T_explore steps, so one cycle is C = k_max + T_explore
/// steps. An off-by-one in the schedule (a hold one step too long or too short, a cycle that
/// restarts at 1) shifts ε at the cycle's ends. Returns the longest trial seen, in steps.
fn assert_epsilon_is_the_closed_form(cfg: &ModelConfig, runs: &[Vec<StepRecord>]) -> usize {
    let c = &cfg.exploration;
    let at = |k: usize| c.epsilon_0 * (k as f64 / c.tau_epsilon_steps).exp();
    let k_max = (0..).find(|&k| at(k) >= c.epsilon_max).expect("ε_max is reached");
    let cycle = k_max + c.t_explore_steps;
    let mut longest = 0;
    for (r, steps) in runs.iter().enumerate() {
        let mut j = 0;
        for (k, s) in steps.iter().enumerate() {
            if k > 0 && s.trial != steps[k - 1].trial {
                j = 0;
            }
            let expected = at(j % cycle).min(c.epsilon_max);
            assert_eq!(
                s.epsilon.to_bits(),
                expected.to_bits(),
                "run {r}, step {j} of trial {}: recorded ε {} where the schedule gives {expected} (cycle of {cycle} \
                 steps: {k_max} growing, {} held)",
                s.trial,
                s.epsilon,
                c.t_explore_steps
            );
            j += 1;
            longest = longest.max(j);
        }
    }
    longest
}

/// Per block of ε, the number of steps with a^x ≠ a^o against its binomial expectation Σ ε
/// (two-sided, 4 s.d. of Σ ε(1 − ε) plus one step). a^x is a^o itself, bit for bit, when the
/// step does not explore, and a uniform random direction equals a^o with probability 0, so
/// "explored" is exact. Steps where a^o is undefined (a random move whatever ε) are left out.
fn assert_explores_at_rate_epsilon(name: &str, runs: &[Vec<StepRecord>]) {
    let edges = [0.0, 0.1, 0.3, 0.6, 0.9, 1.0 + 1e-12];
    let mut report = String::new();
    let mut failed = false;
    for b in edges.windows(2) {
        let block: Vec<&StepRecord> = runs
            .iter()
            .flatten()
            .filter(|s| s.greedy_rad.is_finite() && s.epsilon >= b[0] && s.epsilon < b[1])
            .collect();
        let expected: f64 = block.iter().map(|s| s.epsilon).sum();
        let var: f64 = block.iter().map(|s| s.epsilon * (1.0 - s.epsilon)).sum();
        let explored = block.iter().filter(|s| s.action_rad.to_bits() != s.greedy_rad.to_bits()).count() as f64;
        let bound = 4.0 * var.sqrt() + 1.0;
        report.push_str(&format!(
            "ε in [{:.1}, {:.1}): {} steps, expected {expected:.1} ± {bound:.1}, explored {explored}\n",
            b[0],
            b[1].min(1.0),
            block.len()
        ));
        failed |= (explored - expected).abs() > bound;
        if b[1] > 0.9 {
            assert!(block.len() >= 200, "{name}: too few steps at ε_max to test it:\n{report}");
        }
    }
    eprint!("{name}:\n{report}");
    assert!(!failed, "{name}: a^x ≠ a^o does not follow ε:\n{report}");
}

#[test]
fn rate_model_explores_as_the_schedule_says() {
    let cfg = common::rate_model_config(&["recording.map_trials=[]"]);
    let runs = steps(&cfg, 20, 5);
    assert_epsilon_is_the_schedule(&cfg, &runs);
    let longest = assert_epsilon_is_the_closed_form(&cfg, &runs);
    let e = &cfg.exploration;
    let cycle = (e.tau_epsilon_steps * (e.epsilon_max / e.epsilon_0).ln()).ceil() as usize + e.t_explore_steps;
    assert!(longest > 2 * cycle, "a trial runs through two restarts of the cycle ({longest} steps, cycle {cycle})");
    assert_explores_at_rate_epsilon("rate", &runs);
}

#[test]
fn spiking_model_explores_as_the_schedule_says() {
    let cfg = common::spiking_model(&["recording.map_trials=[]"]);
    let runs = steps(&cfg, 10, 5);
    assert_epsilon_is_the_schedule(&cfg, &runs);
    assert_epsilon_is_the_closed_form(&cfg, &runs);
    assert_explores_at_rate_epsilon("spiking", &runs);
}

/// ε = 0 (`exploration.epsilon_0 = epsilon_max = 0`, the ε table's "eps0"): every step with a
/// defined a^o executes it.
#[test]
fn epsilon_zero_never_explores_in_either_model() {
    let over = ["recording.map_trials=[]", "exploration.epsilon_0=0", "exploration.epsilon_max=0"];
    for cfg in [common::rate_model_config(&over), common::spiking_model(&over)] {
        let runs = steps(&cfg, 4, 3);
        let greedy: Vec<&StepRecord> = runs.iter().flatten().filter(|s| s.greedy_rad.is_finite()).collect();
        assert!(greedy.len() > 100);
        assert!(greedy.iter().all(|s| s.epsilon == 0.0 && s.action_rad.to_bits() == s.greedy_rad.to_bits()));
    }
}
