//! `spikenav bench --closed-loop` (issue 31): the operations it reports are what the learning
//! agent did, counted where it does them, so each must match what the run's own records say it
//! asked for (a broken counter, or an agent that skips work, fails here).

use spikenav::bench::closed_loop::{self, ClosedLoopConfig};
use spikenav::config::ModelConfig;

#[test]
fn closed_loop_counts_the_work_the_runs_asked_for() {
    let model = ModelConfig::from_toml_str(spikenav::bench::DEFAULT_MODEL, &[]).unwrap();
    let cfg = ClosedLoopConfig { seeds: vec![1, 2], trials: 3 };
    let r = closed_loop::run(&cfg, &model).unwrap();
    let s = model.spiking.as_ref().unwrap();
    let (n_ac, n_pc) = (model.action_cells.n_ac as u64, model.place_cells.n_per_side.pow(2) as u64);
    let eval_steps = (model.theta.evaluation_ms / s.dt_ms).round() as u64;
    let cycle_steps = ((model.theta.evaluation_ms + model.theta.generalisation_ms) / s.dt_ms).round() as u64;
    let moves: u64 = r.runs.iter().map(|x| x.steps).sum();
    let o = r.ops;
    // One theta cycle per move: every step integrates every action cell, one read-out per move
    // (the evaluation at s' is the next move's at s), one pulse onto every weight per move.
    assert_eq!(o.lif_updates, moves * cycle_steps * n_ac, "{o:?}");
    assert_eq!(o.readouts, moves, "{o:?}");
    assert_eq!(o.dopamine_weight_updates, moves * n_ac * n_pc, "{o:?}");
    // The learning loop's simulated time is those cycles.
    let dt_s = s.dt_ms / 1000.0;
    assert!((r.loop_sim_s - (moves * cycle_steps) as f64 * dt_s).abs() < 1e-6, "{r:?}");
    // The final map (and none after trials 1, 10, 30 within 3 trials but trial 1): one
    // evaluation phase per sample point, one read-out each.
    let maps = model.recording.map_trials.iter().filter(|&&k| k <= cfg.trials).count() as u64 + 1;
    let points = o.map_readouts / (maps * cfg.seeds.len() as u64);
    assert_eq!(o.map_readouts, points * maps * cfg.seeds.len() as u64, "{o:?}");
    assert!(points > 0 && points <= (model.navigation_map.n_per_side as u64).pow(2), "{o:?}");
    assert_eq!(o.map_lif_updates, o.map_readouts * eval_steps * n_ac, "{o:?}");
    assert!((r.map_sim_s - (o.map_readouts * eval_steps) as f64 * dt_s).abs() < 1e-6, "{r:?}");
    // Spikes flow: PC spikes deliver to every action cell, the ring's to every one, tags grow
    // by whole rows of N_PC, and the background runs in the loop and in the maps.
    assert!(o.pc_spikes > 0 && o.ac_spikes > 0, "{o:?}");
    assert!(o.pc_psp_deliveries > 0 && o.pc_psp_deliveries.is_multiple_of(n_ac), "{o:?}");
    assert!(o.map_pc_psp_deliveries > 0 && o.map_pc_psp_deliveries.is_multiple_of(n_ac), "{o:?}");
    assert!(o.lateral_psp_deliveries > 0 && o.lateral_psp_deliveries.is_multiple_of(n_ac), "{o:?}");
    assert!(o.tag_updates > 0 && o.tag_updates.is_multiple_of(n_pc), "{o:?}");
    assert!(o.background_events > 0 && o.map_background_events > 0, "{o:?}");
    assert!(r.sim_s_per_cpu_s > 0.0 && r.sim_s_per_wall_s > 0.0, "{r:?}");
}
