//! The spiking agent (docs/model.md §4): one action step is one theta cycle of simulated time.
//!
//! | trait call | what runs |
//! |---|---|
//! | [`Agent::evaluate`] | evaluation phase at s (or the one already run at s' by the last `learn`): Q̂, a^o |
//! | [`Agent::act`] | generalisation phase: ring + cue bump around a^x, tags grow (the trace) |
//! | [`Agent::learn`] | evaluation phase at s' (cached for the next `evaluate`), δ̂, dopamine, tag clearing |
//!
//! `δ̂ = R + γ Q̂(s', a^o(s')) − Q̂(s, a^x)` is [`rate::td_error`] on the read-out values; the
//! bootstrap term is [`rate::greedy_value`] of Q̂(s'). Because dopamine can only follow the
//! evaluation at s', that evaluation (and so the next step's a^o and Q̂(s, a^x)) uses the
//! weights before this step's update, where the rate model recomputes Q after it.
//!
//! Weights are stored in the rate model's units and are signed (one net PC→AC effect); a place
//! -cell spike adds `psp_mv_per_weight · w_ij` (mV) to the synaptic current of action cell i,
//! with `psp_mv_per_weight = m / (ρ_max τ_syn)`, so that the mean drive is `μ_b + m Q_i` and
//! the read-out ([`super::readout`]) returns Q_i. [`SpikingAgent::set_weights`] therefore takes
//! rate-model weights unchanged.
//!
//! Reward delay D (docs/model.md §9, `learning.dopamine_delay_ms`): `learn` schedules the move's
//! dopamine at (time δ̂ is known) + D on the network's [`super::dopamine_delay`] queue; the
//! phases that follow deliver it at that time; [`Agent::end_trial`] rests until all of it has
//! arrived. D = 0 delivers it at once, as before.

use super::build::SpikingParts;
use super::calibration::Calibration;
use super::dopamine_delay::PendingDopamine;
use super::lif::{LifParams, LifPopulation};
use super::monitor::SynapseMonitor;
use super::network::{frozen_evaluation, Network, NetworkOps, Phase};
use super::plasticity::{StdpParams, SynapseOps};
use super::poisson::{Background, PoissonPopulation};
use super::readout::Readout;
use super::theta::executed::Executed;
use super::theta::{BumpPhase, PlaceCellGating};
use crate::cells::{ActionRing, PlaceCells};
use crate::config::spiking::ReadoutMode;
use crate::config::{ModelConfig, SpikingConfig};
use crate::rate;
use crate::rng::{Purpose, RunId, SimRng};
use crate::task::record::{Boundary, Recorder, SpikingRunRecord, SpikingStepRecord};
use crate::task::{Agent, Outcome, WeightsView};
use std::borrow::Cow;

/// An evaluation already run at s' by `learn`, handed to the next `evaluate` at s'.
#[derive(Debug, Clone, Copy)]
struct CachedEvaluation {
    position: [f64; 2],
    a_o: Option<f64>,
    start_ms: f64,
    flatness: (f64, f64),
}

#[derive(Debug, Clone)]
pub struct SpikingAgent {
    place: PlaceCells,
    geometry: ActionRing,
    net: Network,
    readout: Readout,
    readout_mode: ReadoutMode,
    rng: SimRng,
    /// Navigation-map evaluations: own cells and stream, so maps leave the trajectory alone.
    map_lif: LifPopulation,
    map_pcs: PoissonPopulation,
    map_bg: Background,
    map_rng: SimRng,
    map_counts: Vec<u32>,
    map_q: Vec<f64>,
    rho_max_hz: f64,
    /// The bump phase: how the bump around a^x is made (`generalisation`), one file per variant.
    bump: BumpPhase,
    /// Which action is executed after the bump phase (`executed_action`).
    executed: Executed,
    t_gen_ms: f64,
    /// How pre and post spikes pair in the bump phase (place cells silent or not), for κ.
    gamma: f64,
    eta: f64,
    eta_from_kappa: bool,
    /// κ and η_s (calibration by credit).
    calibration: Calibration,
    /// Reward delay D (ms).
    dopamine_delay_ms: f64,
    reset_at_evaluation: bool,
    /// τ_c = 0: tags hold only the current cycle.
    no_trace: bool,
    eval_phase: Phase,
    q_hat: Vec<f64>,
    q_taken: f64,
    /// (at baseline, at floor or ceiling) fractions of the last evaluation's counts (V6).
    flatness: (f64, f64),
    cached: Option<CachedEvaluation>,
    gen_end_ms: f64,
    recording: bool,
    learning_frozen: bool,
    constants_reported: bool,
    /// This step's [`SpikingStepRecord`]: `evaluate` fills the evaluation's part, `act` the rest
    /// and reports it.
    step_record: SpikingStepRecord,
    bump_rates_hz: Vec<f64>,
    tag_view: Vec<f64>,
    r: Vec<f64>,
    /// Synapse monitors (`[recording.synapses]`): read-only samples at phase boundaries.
    monitor: Option<SynapseMonitor>,
    /// Q̂ read-outs of the learning loop's evaluations and of the navigation maps' points.
    readouts: u64,
    map_readouts: u64,
    /// What the navigation maps' evaluation phases did (their network is not the learning one).
    map_ops: NetworkOps,
}

/// What a spiking agent has done since it was built, counted by the code that does it (the
/// closed-loop bench reports it, [`crate::bench::closed_loop`]).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct AgentOps {
    /// The learning network: evaluation and bump phases.
    pub network: NetworkOps,
    /// Tag and dopamine weight updates of the learning network's synapses.
    pub synapses: SynapseOps,
    pub pc_spikes: u64,
    pub ac_spikes: u64,
    /// Q̂ read-outs of the learning loop (one per evaluation phase).
    pub readouts: u64,
    /// The navigation maps' evaluation phases (their own cells; frozen weights).
    pub map_network: NetworkOps,
    /// Q̂ read-outs of the navigation maps (one per sample point).
    pub map_readouts: u64,
}

/// The neuron parameters of a spiking model.
pub fn lif_params(s: &SpikingConfig) -> LifParams {
    LifParams::from_config(s)
}

/// The STDP/dopamine parameters of a model (τ_c from `[learning]`): [`StdpParams::from_config`].
pub fn stdp_params(cfg: &ModelConfig) -> StdpParams {
    StdpParams::from_config(cfg)
}

fn steps(ms: f64, dt: f64) -> usize {
    (ms / dt).round() as usize
}

impl SpikingAgent {
    /// Build the agent of a validated spiking model. Panics without a `[spiking]` section.
    pub fn new(cfg: &ModelConfig, run: RunId) -> Self {
        let s = cfg.spiking.as_ref().expect("a spiking model has a [spiking] section");
        let SpikingParts { place, geometry, lif, readout, net } = SpikingParts::new(cfg, run);
        let (n_ac, n_pc) = (geometry.len(), place.len());
        let eval_phase = Phase {
            steps: steps(cfg.theta.evaluation_ms, s.dt_ms),
            pc_spikes: true,
            pc_current: true,
            lateral: false,
            plastic: false,
        };
        let gating = PlaceCellGating::from_config(s.place_cells_in_generalisation, cfg.theta.evaluation_ms);
        let gen_phase = gating.bump_phase(steps(cfg.theta.generalisation_ms, s.dt_ms));
        let bump = BumpPhase::from_config(s, gen_phase, steps(s.cue_ms, s.dt_ms));
        Self {
            map_lif: LifPopulation::new(lif, n_ac),
            map_pcs: PoissonPopulation::new(n_pc),
            map_bg: Background::new(n_ac, s.background_rate_hz, s.background_jump_mv),
            map_rng: run.stream(Purpose::Map),
            map_counts: Vec::new(),
            map_q: Vec::new(),
            rng: run.stream(Purpose::Spikes),
            readout_mode: s.readout,
            rho_max_hz: cfg.place_cells.rho_max_hz,
            bump,
            executed: Executed::from_config(s.executed_action),
            t_gen_ms: cfg.theta.generalisation_ms,
            gamma: cfg.learning.gamma,
            eta: cfg.learning.eta,
            eta_from_kappa: s.eta_from_kappa,
            calibration: Calibration::from_config(cfg),
            dopamine_delay_ms: cfg.learning.dopamine_delay_ms,
            reset_at_evaluation: s.reset_at_evaluation,
            no_trace: cfg.learning.tau_c_ms <= 0.0,
            eval_phase,
            q_hat: vec![0.0; n_ac],
            q_taken: 0.0,
            flatness: (0.0, 0.0),
            cached: None,
            gen_end_ms: 0.0,
            recording: false,
            learning_frozen: false,
            constants_reported: false,
            step_record: SpikingStepRecord::default(),
            bump_rates_hz: vec![0.0; n_ac],
            tag_view: Vec::new(),
            r: Vec::new(),
            monitor: cfg.recording.synapses.as_ref().map(|m| SynapseMonitor::new(m, n_pc)),
            readouts: 0,
            map_readouts: 0,
            map_ops: NetworkOps::default(),
            place,
            geometry,
            net,
            readout,
        }
    }

    /// The same agent as [`SpikingAgent::new`] (place-cell layout, calibration, weights) with
    /// spikes of its own ([`Purpose::Replica`]): a second realisation of the run's network.
    /// Driven along the first agent's moves it measures how far two spiking realisations of
    /// the same experience agree, the ceiling for any comparison of one of them with the rate
    /// model (V1, `crate::validate::v1_tags`).
    pub fn replica(cfg: &ModelConfig, run: RunId) -> Self {
        use rand::SeedableRng;
        let mut a = Self::new(cfg, run);
        let mut replica = run.stream(Purpose::Replica);
        a.map_rng = SimRng::from_rng(&mut replica).expect("seeding from a generator cannot fail");
        a.rng = replica;
        a
    }

    /// Q̂ of the last [`Agent::greedy_direction`] (a map evaluation), per action cell.
    pub fn map_q_hat(&self) -> &[f64] {
        &self.map_q
    }

    pub fn place_cells(&self) -> &PlaceCells {
        &self.place
    }
    pub fn ring(&self) -> &ActionRing {
        &self.geometry
    }
    /// Simulated time (ms) since the start of the run.
    pub fn now_ms(&self) -> f64 {
        self.net.now_ms
    }
    /// The tags c_ij brought up to the current time (row-major N_AC × N_PC), in a buffer of
    /// the agent's (hence `&mut self`): the stored tags are not touched, so a run that looks at
    /// its tags every step (shadow mode) stays bit-identical to one that does not.
    pub fn tags(&mut self) -> &[f64] {
        let t = self.net.now_ms;
        self.net.syn.tags_at_into(t, &mut self.tag_view);
        &self.tag_view
    }
    /// The tags carried on to a later time t ≥ now as the engine decays them between events
    /// (evaluation phases leave them alone), in the buffer of [`Self::tags`]; reads only.
    pub fn tags_at(&mut self, t_ms: f64) -> &[f64] {
        assert!(t_ms >= self.net.now_ms, "tags_at looks forward only");
        self.net.syn.tags_at_into(t_ms, &mut self.tag_view);
        &self.tag_view
    }
    /// `Σ_ij Σ_n c_ij(t + n T)`: the tags' credit over their lifetime to pulses every
    /// `period_ms` from `t_ms` ≥ now, with no new pairing ([`PlasticSynapses::lifetime_tag_sum`]).
    ///
    /// [`PlasticSynapses::lifetime_tag_sum`]: super::plasticity::PlasticSynapses::lifetime_tag_sum
    pub fn lifetime_tag_sum(&self, t_ms: f64, period_ms: f64) -> f64 {
        assert!(t_ms >= self.net.now_ms, "lifetime_tag_sum looks forward only");
        self.net.syn.lifetime_tag_sum(t_ms, period_ms)
    }
    /// The pre (place-cell) STDP trace x_j now.
    pub fn pre_trace(&self, j: usize) -> f64 {
        self.net.syn.pre_trace(j, self.net.now_ms)
    }
    /// Q̂ of the last evaluation phase (the agent's own, not a map's).
    pub fn q_hat(&self) -> &[f64] {
        &self.q_hat
    }
    /// Q̂(s, a^x) of the last executed action.
    pub fn q_taken(&self) -> f64 {
        self.q_taken
    }
    /// Replace the weights, given in rate-model units (used unchanged, see the module doc).
    pub fn set_weights(&mut self, w: &[f64]) {
        let t = self.net.now_ms;
        self.net.syn.set_weights(t, w);
    }
    /// η_s of the last dopamine delivered to the synapses.
    pub fn last_eta_s(&self) -> f64 {
        self.net.syn.eta_s
    }
    /// Number of moves whose dopamine has not arrived yet (reward delay).
    pub fn pending_dopamine(&self) -> usize {
        self.net.dopamine.len()
    }
    /// Freeze (true) or resume learning: frozen, dopamine changes no weight; tags still run.
    pub fn set_learning_frozen(&mut self, frozen: bool) {
        self.learning_frozen = frozen;
    }
    pub fn learning_frozen(&self) -> bool {
        self.learning_frozen
    }
    /// Rate (Hz) of each action cell during the last generalisation phase.
    pub fn last_bump_rates(&self) -> &[f64] {
        &self.bump_rates_hz
    }
    /// The read-out gain g (Hz per unit of Q at the evaluation baseline).
    pub fn readout_gain_hz_per_q(&self) -> f64 {
        self.readout.gain_hz_per_q()
    }
    /// κ for a dopamine pulse `delay_ms` after the end of the generalisation phase.
    pub fn kappa(&self, delay_ms: f64) -> f64 {
        self.calibration.kappa(delay_ms)
    }
    /// η_s for a dopamine pulse `delay_ms` after the end of the generalisation phase: calibrated
    /// by credit ([`Calibration::eta_s`]; η/κ for the exponential tag), or η.
    pub fn eta_s(&self, delay_ms: f64) -> f64 {
        if !self.eta_from_kappa {
            return self.eta;
        }
        self.calibration.eta_s(delay_ms)
    }
    /// The calibration of this agent's rule (credit profile, κ, η_s).
    pub fn calibration(&self) -> &Calibration {
        &self.calibration
    }
    /// The operations performed since the agent was built.
    pub fn ops(&self) -> AgentOps {
        AgentOps {
            network: self.net.ops,
            synapses: self.net.syn.ops,
            pc_spikes: self.net.total_pc_spikes,
            ac_spikes: self.net.total_ac_spikes,
            readouts: self.readouts,
            map_network: self.map_ops,
            map_readouts: self.map_readouts,
        }
    }

    fn emit_spikes(&self, rec: &mut dyn Recorder) {
        if self.recording {
            self.net.log.emit(rec);
        }
    }

    /// One evaluation phase at `position`: Q̂ into `q_hat`, returns a^o.
    fn evaluation(&mut self, position: [f64; 2], rec: &mut dyn Recorder) -> Option<f64> {
        self.place.rates_into(position, &mut self.r);
        let (rho, t) = (self.rho_max_hz, self.net.now_ms);
        self.net.pcs.set_rates(t, self.r.iter().map(|r| rho * r), &mut self.rng);
        let mu_b = self.readout.baseline_drive_mv();
        if self.reset_at_evaluation {
            self.net.lif.reset_phases(mu_b, &mut self.rng);
        }
        self.net.lif.set_uniform_drive(mu_b);
        self.net.log_spikes = self.recording;
        self.net.run_phase(&self.eval_phase, &mut self.rng);
        self.emit_spikes(rec);
        self.net.syn.flush(self.net.now_ms);
        self.readouts += 1;
        match self.readout_mode {
            ReadoutMode::Counts => self.readout.q_hat(&self.net.counts, &mut self.q_hat),
            ReadoutMode::Analytic => self.readout.q_analytic(&self.net.syn.weights(), &self.r, &mut self.q_hat),
        }
        self.flatness = self.readout.flatness(&self.net.counts);
        self.geometry.population_vector(&self.q_hat)
    }

    /// Let the synapse monitors (if any) sample the synapses now; reads only.
    fn monitor(&mut self, boundary: Boundary) {
        if let Some(m) = &mut self.monitor {
            m.sample(&self.net.syn, self.net.now_ms, boundary);
        }
    }

    fn report_constants(&mut self, rec: &mut dyn Recorder) {
        if self.constants_reported {
            return;
        }
        self.constants_reported = true;
        let t_eval = self.eval_phase.steps as f64 * self.net.lif.params.dt_ms;
        rec.spiking_run(&SpikingRunRecord {
            readout_gain_hz_per_q: self.readout.gain_hz_per_q(),
            readout_mv_per_q: self.readout.mv_per_q(),
            baseline_drive_mv: self.readout.baseline_drive_mv(),
            psp_mv_per_weight: self.net.psp_mv_per_weight,
            kappa: self.kappa(t_eval),
            eta_s: self.eta_s(t_eval),
            bump_mass_rate_hz: self.calibration.bump().mass_rate_hz(self.t_gen_ms),
            bump_credit_rate_hz: self.calibration.credit_rate_hz(),
        });
        rec.calibration(&self.calibration.record());
    }
}

impl Agent for SpikingAgent {
    fn begin_trial(&mut self, trial: usize, record_spikes: bool, rec: &mut dyn Recorder) {
        self.report_constants(rec);
        self.end_trial(rec);
        self.recording = record_spikes;
        self.cached = None;
        let t = self.net.now_ms;
        self.net.syn.clear_tags(t);
        if let Some(m) = &mut self.monitor {
            m.begin_trial(trial);
        }
    }

    fn evaluate(&mut self, position: [f64; 2], rec: &mut dyn Recorder) -> Option<f64> {
        let (a_o, start, flat) = match self.cached.take() {
            Some(c) if c.position == position => (c.a_o, c.start_ms, c.flatness),
            _ => {
                let start = self.net.now_ms;
                (self.evaluation(position, rec), start, self.flatness)
            }
        };
        let s = &mut self.step_record;
        (s.eval_start_ms, s.readout_at_baseline, s.readout_at_floor_or_ceiling) = (start, flat.0, flat.1);
        a_o
    }

    fn act(&mut self, a_x: f64, rec: &mut dyn Recorder) -> f64 {
        self.q_taken = self.geometry.interpolate(&self.q_hat, a_x);
        let t = self.net.now_ms;
        (self.step_record.q_taken, self.step_record.generalisation_start_ms) = (self.q_taken, t);
        if self.no_trace {
            self.net.syn.clear_tags(t);
        }
        self.net.syn.restart_post_trace(t);
        self.monitor(Boundary::GeneralisationStart);
        self.net.log_spikes = self.recording;
        self.bump.run(&mut self.net, &self.geometry, a_x, &mut self.rng);
        self.emit_spikes(rec);
        self.net.syn.flush(self.net.now_ms);
        let per_s = 1000.0 / self.t_gen_ms;
        self.bump_rates_hz.clear();
        self.bump_rates_hz.extend(self.net.counts.iter().map(|&c| c as f64 * per_s));
        let a_exec = self.executed.action(&self.geometry, &self.bump_rates_hz, a_x);
        if a_exec != a_x {
            self.q_taken = self.geometry.interpolate(&self.q_hat, a_exec);
            self.step_record.q_taken = self.q_taken;
        }
        self.gen_end_ms = self.net.now_ms;
        self.step_record.cycle_end_ms = self.gen_end_ms;
        rec.spiking_step(&self.step_record);
        self.monitor(Boundary::GeneralisationEnd);
        a_exec
    }

    fn learn(&mut self, outcome: &Outcome, rec: &mut dyn Recorder) -> f64 {
        let q_next = if outcome.terminal {
            None
        } else {
            let start = self.net.now_ms;
            let a_o = self.evaluation(outcome.position, rec);
            self.cached =
                Some(CachedEvaluation { position: outcome.position, a_o, start_ms: start, flatness: self.flatness });
            Some(rate::greedy_value(&self.geometry, &self.q_hat))
        };
        let delta = rate::td_error(outcome.reward, self.gamma, q_next, self.q_taken);
        let t = self.net.now_ms;
        // The pulse `w += η_s δ̂ c`, then the tags cleared after a direct reward: now (D = 0),
        // or at t + D by the phases that follow (the clear then comes with the delivery). η_s
        // is that of D = 0 (κ for the time from the end of the bump to t), whatever D is.
        let delayed = self.dopamine_delay_ms > 0.0;
        self.net.dopamine.push(PendingDopamine {
            due_ms: t + self.dopamine_delay_ms,
            delta,
            eta_s: self.eta_s(t - self.gen_end_ms),
            learn: !self.learning_frozen,
            clears_tags: outcome.direct_reward && delayed,
        });
        self.net.dopamine.deliver_until(t, &mut self.net.syn);
        self.monitor(Boundary::Dopamine);
        if let Some(m) = &mut self.monitor {
            m.end_step();
        }
        if outcome.direct_reward && !delayed {
            self.net.syn.clear_tags(t);
        }
        delta
    }

    fn end_trial(&mut self, _rec: &mut dyn Recorder) {
        self.net.rest_until_dopamine_delivered();
    }

    fn greedy_direction(&mut self, position: [f64; 2]) -> Option<f64> {
        self.place.rates_into(position, &mut self.r);
        let rho = self.rho_max_hz;
        self.map_pcs.set_rates(0.0, self.r.iter().map(|r| rho * r), &mut self.map_rng);
        let mu_b = self.readout.baseline_drive_mv();
        self.map_lif.reset_phases(mu_b, &mut self.map_rng);
        self.map_lif.set_uniform_drive(mu_b);
        // Map evaluations read the weights of every place cell: nothing may be deferred.
        self.net.syn.sync();
        frozen_evaluation(
            &mut self.map_lif,
            &mut self.map_pcs,
            &mut self.map_bg,
            &self.net.syn,
            self.net.psp_mv_per_weight,
            self.eval_phase.steps,
            &mut self.map_rng,
            &mut self.map_counts,
            &mut self.map_ops,
        );
        self.map_readouts += 1;
        match self.readout_mode {
            ReadoutMode::Counts => self.readout.q_hat(&self.map_counts, &mut self.map_q),
            ReadoutMode::Analytic => self.readout.q_analytic(&self.net.syn.weights(), &self.r, &mut self.map_q),
        }
        self.geometry.population_vector(&self.map_q)
    }

    fn weights(&self) -> WeightsView<'_> {
        WeightsView { n_ac: self.geometry.len(), n_pc: self.place.len(), data: Cow::Owned(self.net.syn.weights()) }
    }

    fn finish(&mut self, rec: &mut dyn Recorder) {
        if let Some(m) = &mut self.monitor {
            m.finish(rec);
        }
    }
}
