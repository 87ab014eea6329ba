//! End-to-end learning of the spiking model (V4 in small), determinism, and the independence
//! of the trajectory from navigation maps.

mod common;

use rayon::prelude::*;
use spikenav::rng::RunId;
use spikenav::simulation::{run_model, Shadow};
use spikenav::task::MemoryRecorder;

#[test]
fn spiking_agent_learns_the_task_over_twenty_seeds() {
    let cfg = common::spiking_model(&["recording.map_trials=[]"]);
    let trials = 30;
    let runs: Vec<_> = (1..=20u64)
        .into_par_iter()
        .map(|seed| {
            let mut rec = MemoryRecorder::new();
            run_model(&cfg, RunId::new(seed, 0), trials, Shadow::Off, &mut rec, |_| {}).expect("run").trials
        })
        .collect();
    let mean = |lo: usize, hi: usize, f: &dyn Fn(&spikenav::task::record::TrialRecord) -> f64| {
        let v: Vec<f64> = runs.iter().flat_map(|r| r[lo - 1..hi].iter().map(f)).collect();
        v.iter().sum::<f64>() / v.len() as f64
    };
    let early = mean(1, 3, &|t| t.latency as f64);
    let late = mean(20, 30, &|t| t.latency as f64);
    let optimal = mean(20, 30, &|t| t.optimal_latency as f64);
    eprintln!("latency trials 1–3: {early:.1}, trials 20–30: {late:.1}, optimal {optimal:.1}");
    // Measured 1.25× (8.5 vs 6.8 steps; silent place cells, the default; 1.34× with
    // spikes_without_current). Without the TD bootstrap (δ̂ := R, the tags alone
    // carrying reward back) 1.38×: in this small arena the τ_c = 448 ms tags reach most of the
    // ≈7 steps to the goal, so learning alone cannot tell the two apart;
    // `delta_hat_is_the_td_error_of_the_count_readout` does. Fixed seeds: deterministic.
    assert!(late <= 1.45 * optimal, "late latency {late:.1} > 1.45 × optimal {optimal:.1}");
    assert!(early >= 4.0 * late, "early latency {early:.1} not ≥ 4 × late {late:.1}");
}

#[test]
fn same_seed_gives_bit_identical_runs_and_maps_do_not_change_the_trajectory() {
    let run = |map_trials: &str| {
        let cfg = common::spiking_model(&[map_trials]);
        let mut rec = MemoryRecorder::new();
        let s = run_model(&cfg, RunId::new(7, 3), 3, Shadow::Off, &mut rec, |_| {}).expect("run");
        (rec, s)
    };
    let (a, sa) = run("recording.map_trials=[1, 2]");
    let (b, sb) = run("recording.map_trials=[1, 2]");
    let (c, _) = run("recording.map_trials=[]");
    // Compared through their printed form: bit-identical, and NaN (undefined a^o) equal to NaN.
    let same = |x: &dyn std::fmt::Debug, y: &dyn std::fmt::Debug| format!("{x:?}") == format!("{y:?}");
    assert!(same(&a.steps, &b.steps));
    assert!(same(&a.spiking_steps, &b.spiking_steps));
    assert_eq!(sa.final_map_error_deg.to_bits(), sb.final_map_error_deg.to_bits());
    assert!(same(&a.final_weights, &b.final_weights));
    // Maps use their own stream and cells: the steps do not change.
    assert!(same(&a.steps, &c.steps));
    assert_eq!(a.final_weights, c.final_weights);
}

#[test]
fn looking_at_the_tags_every_step_changes_nothing() {
    use spikenav::spiking::SpikingAgent;
    use spikenav::task::NullRecorder;
    use spikenav::task::{Agent, Outcome};
    let cfg = common::spiking_model(&[]);
    let steps = |look: bool| {
        let mut a = SpikingAgent::new(&cfg, RunId::new(9, 0));
        let mut rec = NullRecorder;
        a.begin_trial(1, false, &mut rec);
        let mut pos = [20.0, 20.0];
        let mut out = vec![];
        for k in 0..40 {
            let a_o = a.evaluate(pos, &mut rec).unwrap_or(0.0);
            a.act(a_o, &mut rec);
            if look {
                let _ = a.tags().iter().sum::<f64>();
            }
            let next = [pos[0] + 5.0 * a_o.cos(), pos[1] + 5.0 * a_o.sin()];
            let o = Outcome {
                position: next,
                reward: if k % 7 == 0 { -0.2 } else { 0.0 },
                terminal: false,
                direct_reward: k % 7 == 0,
            };
            out.push(a.learn(&o, &mut rec).to_bits());
            pos = [next[0].clamp(1.0, 79.0), next[1].clamp(1.0, 79.0)];
        }
        (out, a.weights().data.to_vec())
    };
    let (d1, w1) = steps(false);
    let (d2, w2) = steps(true);
    assert_eq!(d1, d2);
    assert!(w1.iter().zip(&w2).all(|(a, b)| a.to_bits() == b.to_bits()));
}

#[test]
fn phase_boundaries_are_recorded_once_per_step_in_order() {
    let cfg = common::spiking_model(&["recording.map_trials=[]"]);
    let mut rec = MemoryRecorder::new();
    run_model(&cfg, RunId::new(2, 0), 3, Shadow::Off, &mut rec, |_| {}).expect("run");
    let n = rec.steps.len();
    assert_eq!(rec.spiking_steps.len(), n, "one spiking record per step");
    let e: Vec<f64> = rec.spiking_steps.iter().map(|s| s.eval_start_ms).collect();
    let g: Vec<f64> = rec.spiking_steps.iter().map(|s| s.generalisation_start_ms).collect();
    let c: Vec<f64> = rec.spiking_steps.iter().map(|s| s.cycle_end_ms).collect();
    let (t_eval, t_gen) = (cfg.theta.evaluation_ms, cfg.theta.generalisation_ms);
    for k in 0..n {
        assert!((g[k] - e[k] - t_eval).abs() < 1e-6, "step {k}: evaluation lasts T_eval");
        assert!((c[k] - g[k] - t_gen).abs() < 1e-6, "step {k}: generalisation lasts T_gen");
        if k > 0 {
            assert!(e[k] >= c[k - 1] - 1e-9, "step {k} starts after step {} ends", k - 1);
        }
    }
}

/// Tags are the eligibility trace of one trial's path: a direct reward (goal or wall) clears
/// them after its dopamine, an unrewarded move does not.
#[test]
fn tags_are_cleared_on_direct_reward_and_only_then() {
    use spikenav::spiking::SpikingAgent;
    use spikenav::task::NullRecorder;
    use spikenav::task::{Agent, Outcome};
    let cfg = common::spiking_model(&[]);
    let mut a = SpikingAgent::new(&cfg, RunId::new(4, 0));
    let mut rec = NullRecorder;
    a.begin_trial(1, false, &mut rec);
    let total = |a: &mut SpikingAgent| a.tags().iter().map(|c| c.abs()).sum::<f64>();
    let mut pos = [30.0, 30.0];
    for direct in [false, true, false, true] {
        a.evaluate(pos, &mut rec);
        a.act(0.5, &mut rec);
        assert!(total(&mut a) > 0.0, "the bump phase grows tags");
        pos = [pos[0] + 4.4, pos[1] + 2.4];
        let reward = if direct { -0.2 } else { 0.0 };
        a.learn(&Outcome { position: pos, reward, terminal: false, direct_reward: direct }, &mut rec);
        let left = total(&mut a);
        if direct {
            assert_eq!(left, 0.0, "tags survive a direct reward");
        } else {
            assert!(left > 0.0, "tags cleared without a direct reward");
        }
    }
}

/// δ̂ is the TD error of the spike-count read-out, `R + γ Q̂(s', a^o') − Q̂(s, a^x)` (docs/model.md §4),
/// with no bootstrap term at the goal: checked step by step against the agent's own Q̂, with
/// weights that make Q̂ clearly non-zero (so that δ̂ := R, the tags alone carrying reward back,
/// fails it; the learning test above does not separate the two in this small arena).
#[test]
fn delta_hat_is_the_td_error_of_the_count_readout() {
    use spikenav::spiking::SpikingAgent;
    use spikenav::task::{Agent, NullRecorder, Outcome};
    let cfg = common::spiking_model(&[]);
    let gamma = cfg.learning.gamma;
    let mut agent = SpikingAgent::new(&cfg, RunId::new(7, 0));
    let (n_ac, n_pc) = (agent.ring().len(), agent.place_cells().len());
    // Q(s, a) larger towards east: w_ij = 0.4 (1 + cos φ_i).
    let w: Vec<f64> = (0..n_ac)
        .flat_map(|i| {
            let phi = std::f64::consts::TAU * i as f64 / n_ac as f64;
            std::iter::repeat_n(0.4 * (1.0 + phi.cos()), n_pc)
        })
        .collect();
    agent.set_weights(&w);
    let mut rec = NullRecorder;
    agent.begin_trial(1, false, &mut rec);
    let mut pos = [20.0, 30.0];
    let mut bootstraps = 0;
    for (k, reward) in [0.0, -1.0, 0.0, 0.0, 1.0].into_iter().enumerate() {
        agent.evaluate(pos, &mut rec);
        agent.act(0.0, &mut rec);
        let q_taken = agent.q_taken();
        let terminal = k == 4;
        let next = [pos[0] + 2.0, pos[1]];
        let outcome = Outcome { position: next, reward, terminal, direct_reward: reward != 0.0 };
        let delta = agent.learn(&outcome, &mut rec);
        let want = if terminal {
            reward - q_taken
        } else {
            // learn() evaluated s' (the next step reuses it): its Q̂ is the bootstrap.
            let q_next = spikenav::rate::greedy_value(agent.ring(), agent.q_hat());
            assert!(q_next.abs() > 0.1, "step {k}: Q̂(s', a^o) = {q_next}, too small to test");
            bootstraps += 1;
            reward + gamma * q_next - q_taken
        };
        assert!(q_taken.abs() > 0.1, "step {k}: Q̂(s, a^x) = {q_taken}, too small to test");
        assert_eq!(delta.to_bits(), want.to_bits(), "step {k}: δ̂ = {delta}, TD error {want}");
        pos = next;
    }
    assert_eq!(bootstraps, 4);
}
