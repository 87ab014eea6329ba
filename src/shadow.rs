//! Shadow mode (SPEC §4, "run alongside"): the rate model runs on the spiking agent's own
//! experience — the same positions, the same executed actions a^x, the same rewards — and both
//! learn. The spiking agent alone decides what happens (its a^o, its δ̂), so a run with and
//! without the shadow has the same trajectory. Per step it records:
//!
//! - `shadow/corr_tag_trace`: Pearson correlation between the tag matrix c and the trace p,
//!   taken after the generalisation phase (when both have taken up this step's ²r_i r_j);
//! - `shadow/greedy_angle_deg`: angle between the two models' greedy directions (NaN where
//!   either is undefined);
//! - `shadow/q_rate`, `shadow/q_spiking`: both models' Q at the executed action;
//! - `shadow/delta_rate`: the rate model's δ on the same transition.
//!
//! At the end it writes the rate model's weights (`shadow/rate/weights_final`) and map
//! (`shadow/rate/navigation_map`).

use crate::agent::{Agent, Outcome, WeightsView};
use crate::cells::action::circular_distance;
use crate::config::ModelConfig;
use crate::rate::RateAgent;
use crate::record::Recorder;
use crate::rng::RunId;
use crate::spiking::SpikingAgent;
use crate::stats::correlation;
use crate::task::{Arena, NavigationMap};

pub struct ShadowAgent {
    pub spiking: SpikingAgent,
    pub rate: RateAgent,
    rate_greedy: Option<f64>,
    arena: Arena,
    map_n: usize,
}

impl ShadowAgent {
    /// Both agents from one spiking model file: the rate model shares its task, cells,
    /// exploration and learning sections (γ, η, and α = exp(−T_cycle/τ_c)).
    pub fn new(cfg: &ModelConfig, run: RunId) -> Self {
        Self {
            spiking: SpikingAgent::new(cfg, run),
            rate: RateAgent::new(cfg, run),
            rate_greedy: None,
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
        let angle = match (a_s, self.rate_greedy) {
            (Some(a), Some(b)) => circular_distance(a, b).to_degrees(),
            _ => f64::NAN,
        };
        rec.step_value("shadow/greedy_angle_deg", angle);
        a_s
    }

    fn act(&mut self, a_x: f64, rec: &mut dyn Recorder) {
        self.spiking.act(a_x, rec);
        self.rate.act(a_x, rec);
        rec.step_value("shadow/q_rate", self.rate.q_taken());
        rec.step_value("shadow/q_spiking", self.spiking.q_taken());
        let trace = self.rate.trace();
        let corr = correlation(self.spiking.tags(), &trace);
        rec.step_value("shadow/corr_tag_trace", corr);
    }

    fn learn(&mut self, outcome: &Outcome, rec: &mut dyn Recorder) -> f64 {
        let delta = self.spiking.learn(outcome, rec);
        let delta_rate = self.rate.learn(outcome, rec);
        rec.step_value("shadow/delta_rate", delta_rate);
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
        let w = self.rate.weights();
        rec.matrix("shadow/rate/weights_final", w.n_ac, w.n_pc, &w.data);
        let rate = &mut self.rate;
        let map = NavigationMap::compute(&self.arena, self.map_n, |p| rate.greedy_direction(p));
        rec.navigation_map("shadow/rate", None, &map);
    }
}
