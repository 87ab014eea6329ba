//! The network that one theta cycle runs: Poisson place cells → plastic PC→AC synapses → LIF
//! action cells ↔ lateral ring, advanced in steps of dt over one phase at a time.
//!
//! Per step [t, t + dt): the place-cell spikes that fall in it (none when the phase silences
//! the place cells) update the pre traces at their
//! exact times and, when the phase lets PC current flow, add their currents (taking effect from
//! the start of the step); the action cells integrate the step exactly; the cells that crossed
//! threshold spike at t + dt, which updates the post traces, the tags (when the phase is
//! plastic) and, when the ring is on, the lateral currents. The cost of a step is the N_AC
//! membrane updates plus work in proportion to the spikes in it.
//!
//! Delayed dopamine ([`super::dopamine_delay`]) is delivered at its exact time within the
//! phase: after every spike at a time ≤ its time, before every later one.

use super::dopamine_delay::DopamineQueue;
use super::lateral::LateralRing;
use super::lif::LifPopulation;
use super::plasticity::PlasticSynapses;
use super::poisson::{Background, PoissonPopulation};
use crate::task::record::SpikeLog;
use rand::Rng;

/// What a phase switches on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Phase {
    /// Number of steps of dt.
    pub steps: usize,
    /// Place cells spike (into the pre traces, and the current when `pc_current`). Off, the
    /// place cells are silent and their next-spike times go stale: the phase after must set
    /// their rates again (every evaluation does).
    pub pc_spikes: bool,
    /// PC→AC synaptic current flows (place-cell spikes only).
    pub pc_current: bool,
    /// Lateral ring connections are on.
    pub lateral: bool,
    /// STDP updates the tags.
    pub plastic: bool,
}

/// Operations the network performed, counted where they are done (the bench reports them).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct NetworkOps {
    /// Membrane updates: cells × steps integrated.
    pub lif_updates: u64,
    /// Synaptic-current increments of PC→AC spikes (spikes delivered × N_AC).
    pub pc_psp_deliveries: u64,
    /// Synaptic-current increments of ring spikes (AC spikes delivered × N_AC).
    pub lateral_psp_deliveries: u64,
    /// Background events delivered (one cell each).
    pub background_events: u64,
}

#[derive(Debug, Clone)]
pub struct Network {
    pub lif: LifPopulation,
    pub pcs: PoissonPopulation,
    pub syn: PlasticSynapses,
    pub lateral: LateralRing,
    /// Background input of the action cells (off when its rate is 0).
    pub bg: Background,
    /// Operations performed since construction.
    pub ops: NetworkOps,
    /// Current jump (mV) per PC spike per unit of rate-model weight.
    pub psp_mv_per_weight: f64,
    /// Simulated time (ms), continuous across the run.
    pub now_ms: f64,
    /// Spikes per action cell in the last phase.
    pub counts: Vec<u32>,
    /// Totals since construction (benchmarks, statistics).
    pub total_pc_spikes: u64,
    pub total_ac_spikes: u64,
    /// Spikes of the last phase, kept when `log_spikes` is set.
    pub log: SpikeLog,
    pub log_spikes: bool,
    /// Dopamine scheduled for later (reward delay), delivered by the phases it falls in.
    pub dopamine: DopamineQueue,
    pc_buf: Vec<(f64, u32)>,
    spiked: Vec<u32>,
}

impl Network {
    pub fn new(
        lif: LifPopulation,
        pcs: PoissonPopulation,
        syn: PlasticSynapses,
        lateral: LateralRing,
        psp: f64,
    ) -> Self {
        let n_ac = lif.len();
        Self {
            lif,
            pcs,
            syn,
            lateral,
            bg: Background::new(n_ac, 0.0, 0.0),
            ops: NetworkOps::default(),
            psp_mv_per_weight: psp,
            now_ms: 0.0,
            counts: vec![0; n_ac],
            total_pc_spikes: 0,
            total_ac_spikes: 0,
            log: SpikeLog::default(),
            log_spikes: false,
            dopamine: DopamineQueue::default(),
            pc_buf: Vec::new(),
            spiked: Vec::new(),
        }
    }

    /// Run one phase from `now_ms`; afterwards `counts` holds each action cell's spikes.
    pub fn run_phase<R: Rng>(&mut self, phase: &Phase, rng: &mut R) {
        self.counts.iter_mut().for_each(|c| *c = 0);
        self.log.clear();
        self.continue_phase(phase, rng);
    }

    /// Run `phase.steps` more steps, adding to `counts` and the log of the phase in progress
    /// (a phase whose constant drive changes part-way, e.g. a brief cue).
    /// Where the CPU has AVX2 the phase loop (with the tag rows and current deliveries inlined
    /// into it) is compiled for it; without FMA, so the results are bit-identical either way.
    pub fn continue_phase<R: Rng>(&mut self, phase: &Phase, rng: &mut R) {
        dispatch_avx2!(self.run_phase_avx2(phase, rng), self.run_phase_impl::<R, false>(phase, rng))
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn run_phase_avx2<R: Rng>(&mut self, phase: &Phase, rng: &mut R) {
        self.run_phase_impl::<R, true>(phase, rng);
    }

    #[inline(always)]
    fn run_phase_impl<R: Rng, const AVX2: bool>(&mut self, phase: &Phase, rng: &mut R) {
        let dt = self.lif.params.dt_ms;
        let t0 = self.now_ms;
        let n_ac = self.lif.len() as u64;
        // Memoryless: drawing the background afresh at each phase is exact (nothing when off).
        self.bg.schedule(phase.steps, dt, rng);
        let (mut pc_delivered, mut ring_delivered, mut bg_events) = (0u64, 0u64, 0u64);
        for k in 0..phase.steps {
            let t_end = t0 + (k + 1) as f64 * dt;
            self.pc_buf.clear();
            if phase.pc_spikes {
                self.pcs.spikes_before(t_end, rng, &mut self.pc_buf);
            }
            for &(t, j) in &self.pc_buf {
                self.dopamine.deliver_before(t, &mut self.syn);
                self.syn.on_pre_spike(j as usize, t, phase.plastic);
                if phase.pc_current {
                    self.syn.deliver(j as usize, t, self.psp_mv_per_weight, &mut self.lif.i_syn);
                    pc_delivered += 1;
                }
            }
            bg_events += self.bg.deliver_step(k, &mut self.lif.i_syn);
            self.total_pc_spikes += self.pc_buf.len() as u64;
            if self.log_spikes {
                self.log.pc_times_ms.extend(self.pc_buf.iter().map(|s| s.0));
                self.log.pc_ids.extend(self.pc_buf.iter().map(|s| s.1 as u64));
            }
            self.dopamine.deliver_before(t_end, &mut self.syn);
            self.spiked.clear();
            self.lif.step_impl::<AVX2>(&mut self.spiked);
            for &i in &self.spiked {
                let i = i as usize;
                self.counts[i] += 1;
                self.syn.on_post_spike(i, t_end, phase.plastic);
                if phase.lateral {
                    self.lateral.deliver(i, &mut self.lif.i_syn);
                    ring_delivered += 1;
                }
            }
            self.total_ac_spikes += self.spiked.len() as u64;
            if self.log_spikes {
                self.log.action_cells(t_end, self.spiked.iter().map(|&i| i as u64));
            }
        }
        self.now_ms = t0 + phase.steps as f64 * dt;
        self.ops.lif_updates += phase.steps as u64 * n_ac;
        self.ops.pc_psp_deliveries += pc_delivered * n_ac;
        self.ops.lateral_psp_deliveries += ring_delivered * n_ac;
        self.ops.background_events += bg_events;
        self.dopamine.deliver_until(self.now_ms, &mut self.syn);
    }

    /// Deliver all pending dopamine with the network at rest (nothing simulated: no spikes, no
    /// new tags; tags and traces decay in closed form) and move the clock to the last delivery.
    pub fn rest_until_dopamine_delivered(&mut self) {
        if let Some(t) = self.dopamine.deliver_all(&mut self.syn) {
            self.now_ms = self.now_ms.max(t);
        }
    }
}

/// An evaluation phase that changes nothing of the learning network: its own action cells and
/// place cells (`lif`, `pcs`, already set up by the caller), the weights of `syn` as they are
/// (read only; exact after a flush), no ring, no plasticity, its own clock from 0. Counts per
/// action cell go to `counts`, the operations performed are added to `ops`. Navigation maps use it.
#[allow(clippy::too_many_arguments)]
pub fn frozen_evaluation<R: Rng>(
    lif: &mut LifPopulation,
    pcs: &mut PoissonPopulation,
    bg: &mut Background,
    syn: &PlasticSynapses,
    psp_mv_per_weight: f64,
    steps: usize,
    rng: &mut R,
    counts: &mut Vec<u32>,
    ops: &mut NetworkOps,
) {
    assert!(syn.is_synced(), "frozen_evaluation needs the synapses synced (PlasticSynapses::sync)");
    counts.clear();
    counts.resize(lif.len(), 0);
    let dt = lif.params.dt_ms;
    let (mut buf, mut spiked) = (Vec::new(), Vec::new());
    bg.schedule(steps, dt, rng);
    let (mut pc_delivered, mut bg_events) = (0u64, 0u64);
    for k in 0..steps {
        buf.clear();
        let t_end = (k + 1) as f64 * dt;
        pcs.spikes_before(t_end, rng, &mut buf);
        for &(_, j) in &buf {
            syn.deliver_frozen(j as usize, psp_mv_per_weight, 0.0, &mut lif.i_syn);
        }
        pc_delivered += buf.len() as u64;
        bg_events += bg.deliver_step(k, &mut lif.i_syn);
        spiked.clear();
        lif.step(&mut spiked);
        for &i in &spiked {
            counts[i as usize] += 1;
        }
    }
    let n_ac = lif.len() as u64;
    ops.lif_updates += steps as u64 * n_ac;
    ops.pc_psp_deliveries += pc_delivered * n_ac;
    ops.background_events += bg_events;
}
