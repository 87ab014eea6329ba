//! The closed-loop workload (issue 31): the learning agent of a spiking model (by default
//! `models/spiking.toml`) on its task, `trials` trials per seed on fixed seeds, exactly as
//! `spikenav run` runs it but with an in-memory recorder (no HDF5), so that what is timed is the
//! simulation: every theta cycle of the learning loop and every evaluation phase of the
//! navigation maps. The operations are counted by the code that performs them
//! ([`crate::spiking::agent::AgentOps`]).
//!
//! The calibration (κ from the model's own bump, `calibration_bump_phases` bump phases
//! simulated once per distinct bump parameter set in a process) is done and timed before the
//! runs: every run of an experiment shares it, so it is reported apart from the loop's speed.

use crate::config::{ModelConfig, ModelKind};
use crate::rng::RunId;
use crate::simulation;
use crate::spiking::agent::AgentOps;
use crate::task::memory::MemoryRecorder;
use serde::Serialize;
use std::time::Instant;

/// Which runs the closed-loop bench makes.
#[derive(Debug, Clone, PartialEq)]
pub struct ClosedLoopConfig {
    /// One run per seed (run index 0, as `spikenav run --seed S`).
    pub seeds: Vec<u64>,
    /// Trials per run.
    pub trials: usize,
}

impl Default for ClosedLoopConfig {
    /// Ten 50-trial runs on seeds 1–10 (the runs docs/speed.md has measured since the silent default).
    fn default() -> Self {
        Self { seeds: (1..=10).collect(), trials: 50 }
    }
}

/// One seed's run.
#[derive(Debug, Clone, Serialize)]
pub struct SeedRun {
    pub seed: u64,
    /// Simulated time of the learning loop (s): every theta cycle.
    pub loop_sim_s: f64,
    /// Simulated time of the navigation maps' evaluation phases (s).
    pub map_sim_s: f64,
    pub wall_s: f64,
    /// CPU time of the process while the run ran (s).
    pub cpu_s: f64,
    /// Moves made over all trials.
    pub steps: u64,
}

/// What the closed-loop bench measured: totals over the seeds.
#[derive(Debug, Clone, Serialize)]
pub struct ClosedLoopReport {
    pub trials: usize,
    pub runs: Vec<SeedRun>,
    /// The calibration done before the runs (once per process).
    pub calibration_wall_s: f64,
    pub calibration_cpu_s: f64,
    pub loop_sim_s: f64,
    pub map_sim_s: f64,
    pub wall_s: f64,
    pub cpu_s: f64,
    /// All simulated time (loop and maps) per wall second and per CPU second.
    pub sim_s_per_wall_s: f64,
    pub sim_s_per_cpu_s: f64,
    pub ops: ClosedLoopOps,
}

/// Operations of all runs together, as the agent's code counted them.
#[derive(Debug, Clone, Copy, Default, Serialize, PartialEq, Eq)]
pub struct ClosedLoopOps {
    pub pc_spikes: u64,
    pub ac_spikes: u64,
    /// Membrane updates (cells × steps), learning loop and maps.
    pub lif_updates: u64,
    pub map_lif_updates: u64,
    /// Synaptic-current increments by PC spikes (PC spikes × N_AC), learning loop and maps.
    pub pc_psp_deliveries: u64,
    pub map_pc_psp_deliveries: u64,
    /// Synaptic-current increments by ring spikes (AC spikes × N_AC).
    pub lateral_psp_deliveries: u64,
    /// Background events (one cell each), learning loop and maps.
    pub background_events: u64,
    pub map_background_events: u64,
    /// STDP tag increments and dopamine weight changes.
    pub tag_updates: u64,
    pub dopamine_weight_updates: u64,
    /// Q̂ read-outs: one per evaluation phase of the loop, one per map sample point.
    pub readouts: u64,
    pub map_readouts: u64,
}

impl ClosedLoopOps {
    fn add(&mut self, o: &AgentOps) {
        self.pc_spikes += o.pc_spikes;
        self.ac_spikes += o.ac_spikes;
        self.lif_updates += o.network.lif_updates;
        self.map_lif_updates += o.map_network.lif_updates;
        self.pc_psp_deliveries += o.network.pc_psp_deliveries;
        self.map_pc_psp_deliveries += o.map_network.pc_psp_deliveries;
        self.lateral_psp_deliveries += o.network.lateral_psp_deliveries;
        self.background_events += o.network.background_events;
        self.map_background_events += o.map_network.background_events;
        self.tag_updates += o.synapses.tag_updates;
        self.dopamine_weight_updates += o.synapses.weight_updates;
        self.readouts += o.readouts;
        self.map_readouts += o.map_readouts;
    }
}

/// CPU time of this process (s), user and system, from the kernel's per-process clock.
pub fn process_cpu_s() -> f64 {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: clock_gettime only writes the timespec it is handed.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut ts) };
    if rc != 0 {
        return f64::NAN;
    }
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

/// Run the closed-loop workload of `model` (a spiking model).
pub fn run(cfg: &ClosedLoopConfig, model: &ModelConfig) -> anyhow::Result<ClosedLoopReport> {
    anyhow::ensure!(model.model.kind == ModelKind::Spiking, "the closed-loop bench needs a spiking model");
    anyhow::ensure!(!cfg.seeds.is_empty(), "the closed-loop bench needs at least one seed");
    anyhow::ensure!(cfg.trials >= 1, "--trials {} is out of range: allowed ≥ 1", cfg.trials);
    let dt_s = model.spiking.as_ref().map_or(1e-4, |s| s.dt_ms / 1000.0);
    let (w0, c0) = (Instant::now(), process_cpu_s());
    simulation::calibration(model);
    let (calibration_wall_s, calibration_cpu_s) = (w0.elapsed().as_secs_f64(), process_cpu_s() - c0);
    let mut runs = Vec::with_capacity(cfg.seeds.len());
    let mut ops = ClosedLoopOps::default();
    for &seed in &cfg.seeds {
        let run = RunId::new(seed, 0);
        let (w0, c0) = (Instant::now(), process_cpu_s());
        let mut agent = simulation::spiking_agent(model, run)?;
        let mut rec = MemoryRecorder::new();
        let summary = simulation::run_agent(&mut agent, model, run, cfg.trials, &mut rec, |_| {})?;
        let (wall_s, cpu_s) = (w0.elapsed().as_secs_f64(), process_cpu_s() - c0);
        let o = agent.ops();
        ops.add(&o);
        let n_ac = model.action_cells.n_ac.max(1) as f64;
        runs.push(SeedRun {
            seed,
            loop_sim_s: agent.now_ms() / 1000.0,
            map_sim_s: o.map_network.lif_updates as f64 / n_ac * dt_s,
            wall_s,
            cpu_s,
            steps: summary.trials.iter().map(|t| t.latency as u64).sum(),
        });
    }
    let sum = |f: fn(&SeedRun) -> f64| runs.iter().map(f).sum::<f64>();
    let (loop_sim_s, map_sim_s, wall_s, cpu_s) =
        (sum(|r| r.loop_sim_s), sum(|r| r.map_sim_s), sum(|r| r.wall_s), sum(|r| r.cpu_s));
    Ok(ClosedLoopReport {
        trials: cfg.trials,
        calibration_wall_s,
        calibration_cpu_s,
        loop_sim_s,
        map_sim_s,
        wall_s,
        cpu_s,
        sim_s_per_wall_s: (loop_sim_s + map_sim_s) / wall_s,
        sim_s_per_cpu_s: (loop_sim_s + map_sim_s) / cpu_s,
        ops,
        runs,
    })
}
