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

use crate::cells::action::circular_distance;
use crate::config::ModelConfig;
use crate::rate::RateAgent;
use crate::rng::RunId;
use crate::spiking::calibration::Calibration;
use crate::spiking::SpikingAgent;
use crate::stats::correlation;
use crate::task::record::{Recorder, ShadowFinalRecord, ShadowStepRecord};
use crate::task::{Agent, Arena, NavigationMap, Outcome, WeightsView};

pub struct ShadowAgent {
    pub spiking: SpikingAgent,
    pub rate: RateAgent,
    rate_greedy: Option<f64>,
    /// This step's [`ShadowStepRecord`], filled phase by phase and reported by `learn`.
    step_record: ShadowStepRecord,
    arena: Arena,
    map_n: usize,
}

impl ShadowAgent {
    /// Both agents from one spiking model file: the rate model shares its task, cells,
    /// exploration and learning sections (γ, η, and α = exp(−T_cycle/τ_c)); with a tag kernel
    /// other than the exponential it gets that kernel's trace weights from the credit
    /// calibration ([`Calibration::rate_trace`]).
    pub fn new(cfg: &ModelConfig, run: RunId) -> Self {
        Self {
            spiking: SpikingAgent::new(cfg, run),
            rate: RateAgent::with_trace(cfg, run, Calibration::from_config(cfg).rate_trace()),
            rate_greedy: None,
            step_record: ShadowStepRecord::default(),
            arena: Arena::new(&cfg.task),
            map_n: cfg.navigation_map.n_per_side,
        }
    }
}

impl Agent for ShadowAgent {
    fn begin_trial(&mut self, trial: usize, record_spikes: bool, rec: &mut dyn Recorder) {
        self.spiking.begin_trial(trial, record_spikes, rec);
        self.rate.begin_trial(trial, false, rec);
    }

    fn evaluate(&mut self, position: [f64; 2], rec: &mut dyn Recorder) -> Option<f64> {
        let a_s = self.spiking.evaluate(position, rec);
        self.rate_greedy = self.rate.evaluate(position, rec);
        self.step_record.greedy_angle_deg = match (a_s, self.rate_greedy) {
            (Some(a), Some(b)) => circular_distance(a, b).to_degrees(),
            _ => f64::NAN,
        };
        a_s
    }

    fn act(&mut self, a_x: f64, rec: &mut dyn Recorder) {
        self.spiking.act(a_x, rec);
        self.rate.act(a_x, rec);
        let s = &mut self.step_record;
        (s.q_rate, s.q_spiking) = (self.rate.q_taken(), self.spiking.q_taken());
        let trace = self.rate.trace();
        s.corr_tag_trace = correlation(self.spiking.tags(), &trace);
    }

    fn learn(&mut self, outcome: &Outcome, rec: &mut dyn Recorder) -> f64 {
        let delta = self.spiking.learn(outcome, rec);
        self.step_record.delta_rate = self.rate.learn(outcome, rec);
        rec.shadow_step(&self.step_record);
        delta
    }

    fn end_trial(&mut self, rec: &mut dyn Recorder) {
        self.spiking.end_trial(rec);
        self.rate.end_trial(rec);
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
