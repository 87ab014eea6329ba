//! Shadow mode (docs/model.md §4, "run alongside"): the rate model runs on the spiking agent's own
//! experience — the same positions, the same executed actions a^x, the same rewards — and both
//! learn. The spiking agent alone decides what happens (its a^o, its δ̂), so a run with and
//! without the shadow has the same trajectory. Per step it reports a [`ShadowStepRecord`]: the
//! Pearson correlation between the tag matrix c and the trace p, taken after the
//! generalisation phase (when both have taken up this step's ²r_i r_j); the angle between the
//! two models' greedy directions (NaN where either is undefined); both models' Q at the
//! executed action; the rate model's δ on the same transition. At the end it reports the rate
//! model's weights and map ([`ShadowFinalRecord`]). Where they go in a run file:
//! `crate::record::schema`.
//!
//! Validation (V1, `crate::validate::v1_tags`) drives the same pair with a [`ShadowObserver`],
//! which sees both agents around each generalisation phase, and an [`AgentEdit`] applied to the
//! spiking side only (the twin learns from the true outcome). It can add a spiking replica
//! ([`ShadowAgent::with_replica`]: the same network with spikes of its own, driven along the
//! same moves and edited as the spiking agent is), so that the tags of one realisation can be
//! compared with another's: the agreement the spike noise allows, the ceiling of any
//! tag–trace correlation.

use crate::cells::action::circular_distance;
use crate::config::ModelConfig;
use crate::rate::RateAgent;
use crate::rng::RunId;
use crate::spiking::calibration::Calibration;
use crate::spiking::SpikingAgent;
use crate::stats::correlation;
use crate::task::edit::AgentEdit;
use crate::task::record::{NullRecorder, Recorder, ShadowFinalRecord, ShadowStepRecord};
use crate::task::{Agent, Arena, NavigationMap, Outcome, WeightsView};

/// The spiking agent with its rate twin on the same moves; `O` sees each step (`()`: no one).
pub struct ShadowAgent<O: ShadowObserver = ()> {
    pub spiking: SpikingAgent,
    pub rate: RateAgent,
    /// A second realisation of the spiking agent on the same moves (validation only).
    replica: Option<SpikingAgent>,
    /// How the spiking agent is driven (the twin always sees the true outcome).
    edit: AgentEdit,
    pub observer: O,
    rate_greedy: Option<f64>,
    /// This step's [`ShadowStepRecord`], filled phase by phase and reported by `learn`.
    step_record: ShadowStepRecord,
    arena: Arena,
    map_n: usize,
}

/// What a caller sees of a shadow run, step by step (every method does nothing by default).
pub trait ShadowObserver {
    /// Trial `trial` begins.
    fn begin_trial(&mut self, _trial: usize) {}
    /// Before the generalisation phase: both agents as the evaluation phase left them.
    fn before_act(&mut self, _twins: Twins<'_>) {}
    /// After both agents paired with the executed action `a_x`: the twin's trace p
    /// (row-major N_AC × N_PC, as [`RateAgent::trace`]) and the tag–trace correlation the
    /// step reports (`corr_tag_trace`).
    fn after_act(&mut self, _twins: Twins<'_>, _a_x: f64, _trace: &[f64], _corr_tag_trace: f64) {}
    /// The step's outcome, as the twin sees it (before any [`AgentEdit`]).
    fn outcome(&mut self, _outcome: &Outcome) {}
}

impl ShadowObserver for () {}

/// Both agents, read only, for a [`ShadowObserver`].
pub struct Twins<'a> {
    spiking: &'a mut SpikingAgent,
    replica: Option<&'a mut SpikingAgent>,
    pub rate: &'a RateAgent,
}

impl Twins<'_> {
    /// The spiking agent's tags now ([`SpikingAgent::tags`]).
    pub fn tags(&mut self) -> &[f64] {
        self.spiking.tags()
    }
    /// The spiking agent's tags carried to `t_ms` ≥ now ([`SpikingAgent::tags_at`]).
    pub fn tags_at(&mut self, t_ms: f64) -> &[f64] {
        self.spiking.tags_at(t_ms)
    }
    /// The spiking agent's tags' lifetime credit ([`SpikingAgent::lifetime_tag_sum`]).
    pub fn lifetime_tag_sum(&self, t_ms: f64, period_ms: f64) -> f64 {
        self.spiking.lifetime_tag_sum(t_ms, period_ms)
    }
    /// The Pearson correlation of the spiking agent's tags with its replica's, now (`None`
    /// without a replica): how far two realisations of the same experience agree.
    pub fn replica_tag_corr(&mut self) -> Option<f64> {
        let replica = self.replica.as_mut()?;
        Some(correlation(self.spiking.tags(), replica.tags()))
    }
    /// The spiking agent's clock (ms).
    pub fn now_ms(&self) -> f64 {
        self.spiking.now_ms()
    }
    /// The spiking agent's action-cell ring.
    pub fn ring(&self) -> &crate::cells::action::ActionRing {
        self.spiking.ring()
    }
}

impl ShadowAgent {
    /// Both agents from one spiking model file: the rate model shares its task, cells,
    /// exploration and learning sections (γ, η, and α = exp(−T_cycle/τ_c)); with a tag kernel
    /// other than the exponential it gets that kernel's trace weights from the credit
    /// calibration ([`Calibration::rate_trace`]).
    pub fn new(cfg: &ModelConfig, run: RunId) -> Self {
        Self::with_twin(SpikingAgent::new(cfg, run), cfg, run, AgentEdit::default(), ())
    }
}

impl<O: ShadowObserver> ShadowAgent<O> {
    /// `spiking` with the rate twin of the model `twin` (as [`ShadowAgent::new`] builds it from
    /// the spiking model itself: its trace weights from `twin`'s credit calibration), the
    /// spiking agent driven through `edit`, each step shown to `observer`.
    pub fn with_twin(spiking: SpikingAgent, twin: &ModelConfig, run: RunId, edit: AgentEdit, observer: O) -> Self {
        Self {
            spiking,
            rate: RateAgent::with_trace(twin, run, Calibration::from_config(twin).rate_trace()),
            replica: None,
            edit,
            observer,
            rate_greedy: None,
            step_record: ShadowStepRecord::default(),
            arena: Arena::new(&twin.task),
            map_n: twin.navigation_map.n_per_side,
        }
    }
}

impl<O: ShadowObserver> ShadowAgent<O> {
    /// Adds `replica`, a second realisation of the spiking agent (e.g.
    /// [`SpikingAgent::replica`]): it evaluates, pairs with the executed action and learns
    /// (through the same [`AgentEdit`]) at every step as the spiking agent does, records
    /// nothing and decides nothing.
    pub fn with_replica(mut self, replica: SpikingAgent) -> Self {
        self.replica = Some(replica);
        self
    }
}

impl<O: ShadowObserver> Agent for ShadowAgent<O> {
    fn begin_trial(&mut self, trial: usize, record_spikes: bool, rec: &mut dyn Recorder) {
        self.observer.begin_trial(trial);
        self.spiking.begin_trial(trial, record_spikes, rec);
        self.rate.begin_trial(trial, false, rec);
        if let Some(r) = &mut self.replica {
            r.begin_trial(trial, false, &mut NullRecorder);
        }
    }

    fn evaluate(&mut self, position: [f64; 2], rec: &mut dyn Recorder) -> Option<f64> {
        let a_s = self.spiking.evaluate(position, rec);
        if let Some(r) = &mut self.replica {
            r.evaluate(position, &mut NullRecorder);
        }
        self.rate_greedy = self.rate.evaluate(position, rec);
        self.step_record.greedy_angle_deg = match (a_s, self.rate_greedy) {
            (Some(a), Some(b)) => circular_distance(a, b).to_degrees(),
            _ => f64::NAN,
        };
        a_s
    }

    fn act(&mut self, a_x: f64, rec: &mut dyn Recorder) -> f64 {
        let twins = Twins { spiking: &mut self.spiking, replica: self.replica.as_mut(), rate: &self.rate };
        self.observer.before_act(twins);
        // The twin (and the replica) pair with the action the spiking agent executed.
        let a_x = self.spiking.act(a_x, rec);
        self.rate.act(a_x, rec);
        if let Some(r) = &mut self.replica {
            r.act(a_x, &mut NullRecorder);
        }
        let s = &mut self.step_record;
        (s.q_rate, s.q_spiking) = (self.rate.q_taken(), self.spiking.q_taken());
        let trace = self.rate.trace();
        s.corr_tag_trace = correlation(self.spiking.tags(), &trace);
        let corr = s.corr_tag_trace;
        let twins = Twins { spiking: &mut self.spiking, replica: self.replica.as_mut(), rate: &self.rate };
        self.observer.after_act(twins, a_x, &trace, corr);
        a_x
    }

    fn learn(&mut self, outcome: &Outcome, rec: &mut dyn Recorder) -> f64 {
        self.observer.outcome(outcome);
        let delta = self.spiking.learn(&self.edit.outcome(outcome), rec);
        if let Some(r) = &mut self.replica {
            r.learn(&self.edit.outcome(outcome), &mut NullRecorder);
        }
        self.step_record.delta_rate = self.rate.learn(outcome, rec);
        rec.shadow_step(&self.step_record);
        delta
    }

    fn end_trial(&mut self, rec: &mut dyn Recorder) {
        self.spiking.end_trial(rec);
        self.rate.end_trial(rec);
        if let Some(r) = &mut self.replica {
            r.end_trial(&mut NullRecorder);
        }
    }

    fn greedy_direction(&mut self, position: [f64; 2]) -> Option<f64> {
        self.spiking.greedy_direction(position)
    }

    fn weights(&self) -> WeightsView<'_> {
        self.spiking.weights()
    }

    fn finish(&mut self, rec: &mut dyn Recorder) {
        self.spiking.finish(rec);
        let rate = &mut self.rate;
        let map = NavigationMap::compute(&self.arena, self.map_n, |p| rate.greedy_direction(p));
        rec.shadow_final(&ShadowFinalRecord { weights: self.rate.weights(), map });
    }
}
