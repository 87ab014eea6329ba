//! The reference performance workload (docs/model.md §7), open loop so that any simulator can run it:
//! N_PC Poisson place cells on a grid along a circular path, N_AC LIF action cells with the
//! lateral ring always on, all-to-all plastic PC→AC synapses with STDP tags, and a dopamine
//! pulse of random sign every segment.
//!
//! Every number of the workload is a field of [`BenchConfig`] (its `Default` is docs/model.md §7); the
//! neurons, synapses, STDP and read-out come from a spiking model file (`models/spiking.toml` by
//! default). [`BenchConfig::model`] turns the two into one spiking model (the workload's place
//! cells, action cells, τ_c and its own fixed lateral ring, no background input), and the
//! network is built from it by [`crate::simulation::spiking_network`], the builder of every
//! spiking agent; κ is the rule's own formula ([`crate::spiking::plasticity::StdpParams`]).

pub mod closed_loop;

use crate::config::{ModelConfig, PlaceCellConfig, PlaceCellLayout};
use crate::rng::{stream, Purpose, RunId};
use crate::simulation;
use crate::spiking::build::SpikingParts;
use crate::spiking::calibration::{bump::BumpProfile, kappa};
use crate::spiking::network::Phase;
use crate::spiking::plasticity::Pairing;
use rand::Rng;
use serde::Serialize;
use std::time::Instant;

/// The spiking model whose neurons the workload uses when no other file is given.
pub const DEFAULT_MODEL: &str = include_str!("../models/spiking.toml");

/// docs/model.md §7, with the values it names as defaults.
#[derive(Debug, Clone, PartialEq)]
pub struct BenchConfig {
    /// Simulated time (s).
    pub seconds: f64,
    /// Multiplies N_PC and N_AC: the place-cell grid gets round(√K · 20) cells per side.
    pub scale: f64,
    /// Place cells per side at scale 1 (20 × 20 = 400).
    pub n_pc_per_side: usize,
    /// Side of the square the place-cell grid covers (cm).
    pub arena_cm: f64,
    /// σ_PC of this workload (cm).
    pub sigma_pc_cm: f64,
    /// ρ_max (Hz).
    pub rho_max_hz: f64,
    /// Action cells at scale 1.
    pub n_ac: usize,
    /// Radius of the circular path around the arena centre (cm).
    pub path_radius_cm: f64,
    /// Distance moved along the path per segment (cm).
    pub path_step_cm: f64,
    /// Segment length (ms): the position advances and one dopamine pulse is given per segment.
    pub segment_ms: f64,
    /// Tag time constant τ_c (ms).
    pub tau_c_ms: f64,
    /// |δ| of the random-sign dopamine pulses (rate-model units of reward).
    pub dopamine_delta: f64,
    /// Wanted action-cell rate (Hz), docs/model.md §7: 25–30 Hz; the uniform bias is the inverse f–I
    /// curve of it minus the ring's mean drive at that rate.
    pub ac_rate_hz: f64,
    /// Learning rate η; the pulses use η_s = η/(κ·K) with κ the expected tag per pair at these
    /// rates and K the scale: K times more place cells are active at each position, so the
    /// division keeps the drive's random walk (and with it the AC rate) the same at every scale.
    pub eta: f64,
    /// The lateral ring of this workload (summed excitation and inhibition, mV; width, deg):
    /// fixed here, not taken from the model file, so the workload stays the same work whatever
    /// the learning model's ring becomes (these are the values it had when other simulators
    /// were compared on it).
    pub ring_excitation_mv: f64,
    pub ring_inhibition_mv: f64,
    pub ring_width_deg: f64,
    pub seed: u64,
}

impl Default for BenchConfig {
    fn default() -> Self {
        Self {
            seconds: 20.0,
            scale: 1.0,
            n_pc_per_side: 20,
            arena_cm: 80.0,
            sigma_pc_cm: 5.0,
            rho_max_hz: 100.0,
            n_ac: 72,
            path_radius_cm: 25.0,
            path_step_cm: 5.0,
            segment_ms: 100.0,
            tau_c_ms: 500.0,
            dopamine_delta: 0.1,
            ac_rate_hz: 27.5,
            eta: 0.03,
            ring_excitation_mv: 30.0,
            ring_inhibition_mv: 15.0,
            ring_width_deg: 20.0,
            seed: 1,
        }
    }
}

/// What one bench run measured. Rates per wall second unless named per simulated second.
#[derive(Debug, Clone, Serialize)]
pub struct BenchReport {
    pub n_pc: usize,
    pub n_ac: usize,
    pub sim_s: f64,
    pub wall_s: f64,
    /// Simulated seconds per wall-clock second.
    pub realtime_factor: f64,
    /// PC + AC spikes per wall second.
    pub spikes_per_s: f64,
    /// (PC spikes × N_AC + AC spikes × N_PC) per wall second.
    pub synaptic_events_per_s: f64,
    pub synaptic_events_per_sim_s: f64,
    pub pc_spikes_per_sim_s: f64,
    pub ac_spikes_per_sim_s: f64,
    /// Mean rate of one action cell (Hz).
    pub ac_rate_hz: f64,
    /// Mean rate of one place cell (Hz).
    pub pc_rate_hz: f64,
    /// Operations performed, counted by the code that performs them (all deferred work synced
    /// inside the timed window).
    pub ops: BenchOps,
}

/// What the workload did, operation by operation.
#[derive(Debug, Clone, Copy, Serialize, PartialEq, Eq)]
pub struct BenchOps {
    pub steps: u64,
    pub pc_spikes: u64,
    pub ac_spikes: u64,
    pub dopamine_pulses: u64,
    /// Membrane updates (cells × steps).
    pub lif_updates: u64,
    /// Synaptic-current increments by PC spikes (PC spikes × N_AC).
    pub pc_psp_deliveries: u64,
    /// Synaptic-current increments by ring spikes (AC spikes × N_AC).
    /// (The JSON key keeps its old name, `ring_psp_deliveries`, for scripts that read it.)
    #[serde(rename = "ring_psp_deliveries")]
    pub lateral_psp_deliveries: u64,
    /// STDP tag increments.
    pub tag_updates: u64,
    /// Weight changes by dopamine.
    pub dopamine_weight_updates: u64,
}

impl BenchConfig {
    /// Place cells per side at this scale: round(√K · `n_pc_per_side`).
    pub fn pc_per_side(&self) -> usize {
        ((self.n_pc_per_side as f64) * self.scale.sqrt()).round().max(1.0) as usize
    }

    /// Action cells at this scale.
    pub fn n_ac_scaled(&self) -> usize {
        ((self.n_ac as f64) * self.scale).round().max(3.0) as usize
    }

    /// The workload as a spiking model: the neurons, synapses, STDP and read-out of `model`,
    /// with the workload's own place cells (a grid over the square), action cells, τ_c and
    /// lateral ring, no background input and no Q̂ smoothing (the bench reads no Q̂).
    pub fn model(&self, model: &ModelConfig) -> anyhow::Result<ModelConfig> {
        anyhow::ensure!(self.scale > 0.0, "--scale {} is out of range: allowed > 0", self.scale);
        anyhow::ensure!(self.seconds > 0.0, "--seconds {} is out of range: allowed > 0", self.seconds);
        let mut m = model.clone();
        let side = self.pc_per_side();
        m.task.arena_cm = self.arena_cm;
        m.place_cells = PlaceCellConfig {
            layout: PlaceCellLayout::Grid,
            n_per_side: side,
            spacing_cm: self.arena_cm / side as f64,
            sigma_pc_cm: self.sigma_pc_cm,
            rho_max_hz: self.rho_max_hz,
        };
        m.action_cells.n_ac = self.n_ac_scaled();
        m.learning.tau_c_ms = self.tau_c_ms;
        m.recording.synapses = None;
        let s = m.spiking.as_mut().ok_or_else(|| anyhow::anyhow!("the bench needs a spiking model"))?;
        s.ring_excitation_mv = self.ring_excitation_mv;
        s.ring_inhibition_mv = self.ring_inhibition_mv;
        s.ring_width_deg = self.ring_width_deg;
        s.background_rate_hz = 0.0;
        s.background_jump_mv = 0.0;
        s.smooth_q = false;
        m.validate()?;
        Ok(m)
    }
}

/// Run the workload with the neurons of `model` (a spiking model), its network built from
/// [`BenchConfig::model`] by the builder every spiking agent is built by.
pub fn run(cfg: &BenchConfig, model: &ModelConfig) -> anyhow::Result<BenchReport> {
    let workload = cfg.model(model)?;
    let SpikingParts { place, lif, mut net, .. } = simulation::spiking_network(&workload, RunId::new(cfg.seed, 0))?;
    let n_ac = net.lif.len();
    // κ at the workload's rates, the formula of docs/model.md §4 with tags that are never cleared (an unbounded
    // accumulation window, no delay): a pulse moves a pair by about η δ ²r r, as in the agent.
    let kappa = kappa::expected_tag_per_unit(
        net.syn.params(),
        Pairing::Independent,
        cfg.rho_max_hz,
        &BumpProfile::Flat { rate_hz: cfg.ac_rate_hz },
        f64::INFINITY,
        0.0,
    );
    net.syn.eta_s = cfg.eta / (kappa * cfg.scale);

    // Every cell at the wanted rate with the lateral ring on (its mean input compensated).
    let (mut scratch, mut drive) = (Vec::new(), Vec::new());
    net.lateral.drive_for_rates(&lif, &vec![cfg.ac_rate_hz; n_ac], Some(0.0), &mut scratch, &mut drive);
    let mu = lif.drive_for_rate_mv(cfg.ac_rate_hz);
    let mut rng = stream(cfg.seed, 0, Purpose::Spikes);
    let mut signs = stream(cfg.seed, 0, Purpose::Aux);
    net.lif.reset_phases(mu, &mut rng);
    net.lif.set_drive(&drive);

    let phase = Phase {
        steps: (cfg.segment_ms / lif.dt_ms).round() as usize,
        pc_spikes: true,
        pc_current: true,
        lateral: true,
        plastic: true,
    };
    let segments = (cfg.seconds * 1000.0 / cfg.segment_ms).round().max(1.0) as usize;
    let centre = cfg.arena_cm / 2.0;
    let dtheta = cfg.path_step_cm / cfg.path_radius_cm;
    let mut r = Vec::new();
    let t0 = Instant::now();
    for k in 0..segments {
        let th = k as f64 * dtheta;
        let pos = [centre + cfg.path_radius_cm * th.cos(), centre + cfg.path_radius_cm * th.sin()];
        place.rates_into(pos, &mut r);
        let now = net.now_ms;
        net.pcs.set_rates(now, r.iter().map(|x| cfg.rho_max_hz * x), &mut rng);
        net.run_phase(&phase, &mut rng);
        let delta = if signs.gen::<bool>() { cfg.dopamine_delta } else { -cfg.dopamine_delta };
        let now = net.now_ms;
        net.syn.dopamine(now, delta);
    }
    // Deferred tag and weight work belongs to the workload: done before the clock stops.
    let now = net.now_ms;
    net.syn.flush(now);
    net.syn.sync();
    let wall_s = t0.elapsed().as_secs_f64();
    let sim_s = net.now_ms / 1000.0;
    let (pc, ac) = (net.total_pc_spikes as f64, net.total_ac_spikes as f64);
    let events = pc * n_ac as f64 + ac * place.len() as f64;
    Ok(BenchReport {
        n_pc: place.len(),
        n_ac,
        sim_s,
        wall_s,
        realtime_factor: sim_s / wall_s,
        spikes_per_s: (pc + ac) / wall_s,
        synaptic_events_per_s: events / wall_s,
        synaptic_events_per_sim_s: events / sim_s,
        pc_spikes_per_sim_s: pc / sim_s,
        ac_spikes_per_sim_s: ac / sim_s,
        ac_rate_hz: ac / sim_s / n_ac as f64,
        pc_rate_hz: pc / sim_s / place.len() as f64,
        ops: BenchOps {
            steps: (segments * phase.steps) as u64,
            pc_spikes: net.total_pc_spikes,
            ac_spikes: net.total_ac_spikes,
            dopamine_pulses: segments as u64,
            lif_updates: net.ops.lif_updates,
            pc_psp_deliveries: net.ops.pc_psp_deliveries,
            lateral_psp_deliveries: net.ops.lateral_psp_deliveries,
            tag_updates: net.syn.ops.tag_updates,
            dopamine_weight_updates: net.syn.ops.weight_updates,
        },
    })
}
