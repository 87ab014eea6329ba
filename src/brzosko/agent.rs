//! The Brzosko et al. 2017 model as an agent of the house's trial loop: it moves itself
//! ([`SelfDriven`]), reports per trial the goal schedule, the time to the goal and the visits
//! to the previous goal, per step (every `position_every_ms`) its position, and the spikes of
//! the trials asked for on the original's run clock.

use super::draws::{StreamUniforms, Uniforms};
use super::model::{BrzoskoModel, StepObserver, StepView};
use crate::config::ModelConfig;
use crate::rng::{Purpose, RunId};
use crate::task::record::{DrivenStepRecord, DrivenTrialRecord, Recorder, SpikeLog, TrialRecord, WeightsView};
use crate::task::{Agent, Outcome, SelfDriven};
use std::borrow::Cow;

pub struct BrzoskoAgent {
    model: BrzoskoModel,
    rng: Box<dyn Uniforms>,
    position_every: usize,
}

impl BrzoskoAgent {
    /// The agent of a `brzosko2017` model, its draws from the run's spike stream.
    pub fn new(cfg: &ModelConfig, run: RunId) -> Self {
        Self::with_draws(cfg, Box::new(StreamUniforms(run.stream(Purpose::Spikes))))
    }

    /// The agent drawing from `rng` (the replay of the original's draws).
    pub fn with_draws(cfg: &ModelConfig, rng: Box<dyn Uniforms>) -> Self {
        let b = cfg.brzosko.as_ref().expect("a brzosko2017 model has a [brzosko] section");
        Self { model: BrzoskoModel::new(b), rng, position_every: b.recording.position_every_ms }
    }

    pub fn model(&self) -> &BrzoskoModel {
        &self.model
    }
}

/// Reports a trial's steps to the recorder.
struct Report<'a> {
    rec: &'a mut dyn Recorder,
    trial: u32,
    position_every: usize,
    spikes: bool,
    log: SpikeLog,
    pushes: u32,
    last: [f64; 2],
    stop: &'a mut dyn FnMut() -> bool,
    stopped: bool,
}

impl StepObserver for Report<'_> {
    fn step(&mut self, v: &StepView, model: &BrzoskoModel) {
        if self.position_every > 0 && ((v.n as usize).is_multiple_of(self.position_every) || v.closing) {
            self.rec.driven_step(&DrivenStepRecord {
                trial: self.trial as f64,
                time_ms: v.n as f64,
                x_au: v.position[0],
                y_au: v.position[1],
            });
        }
        if self.spikes {
            self.log.place_cells(v.clock, v.pc_spikes.iter().map(|&i| i as u64));
            self.log.action_cells(v.clock, v.an_spikes.iter().map(|&j| j as u64));
        }
        let h = model.field.half_side;
        if v.position[0].abs() >= h - model.field.wall_push || v.position[1].abs() >= h - model.field.wall_push {
            self.pushes += u32::from(self.last != v.position);
        }
        self.last = v.position;
        self.stopped = self.stopped || (self.stop)();
    }
}

impl SelfDriven for BrzoskoAgent {
    fn run_trial(
        &mut self,
        trial: usize,
        record_spikes: bool,
        rec: &mut dyn Recorder,
        stop: &mut dyn FnMut() -> bool,
    ) -> Option<TrialRecord> {
        let start = self.model.field.start;
        let mut report = Report {
            rec,
            trial: trial as u32,
            position_every: self.position_every,
            spikes: record_spikes,
            log: SpikeLog::default(),
            pushes: 0,
            last: start,
            stop,
            stopped: false,
        };
        let out = self.model.run_trial(trial, self.rng.as_mut(), &mut report);
        if report.stopped {
            return None;
        }
        let rec = report.rec;
        if record_spikes {
            report.log.emit(rec);
        }
        let goal = self.model.field.goal(out.goal_index as usize);
        let opt = |x: Option<u32>| x.map_or(f64::NAN, f64::from);
        rec.driven_trial(&DrivenTrialRecord {
            goal_index: out.goal_index as f64,
            goal_x_au: goal.centre[0],
            goal_y_au: goal.centre[1],
            goal_radius_au: goal.radius,
            time_to_goal_ms: opt(out.time_to_goal_ms),
            duration_ms: out.steps as f64,
            old_goal_first_ms: opt(out.old_goal_first_ms),
            old_goal_ms: out.old_goal_steps as f64,
        });
        Some(TrialRecord {
            trial: trial as u32,
            latency: out.time_to_goal_ms.unwrap_or(out.steps),
            censored: out.time_to_goal_ms.is_none(),
            start_cm: start,
            optimal_latency: 0,
            wall_hits: report.pushes,
        })
    }
}

impl Agent for BrzoskoAgent {
    fn begin_trial(&mut self, _: usize, _: bool, _: &mut dyn Recorder) {}

    fn evaluate(&mut self, position: [f64; 2], _: &mut dyn Recorder) -> Option<f64> {
        self.greedy_direction(position)
    }

    fn act(&mut self, a_x: f64, _: &mut dyn Recorder) -> f64 {
        a_x
    }

    fn learn(&mut self, _: &Outcome, _: &mut dyn Recorder) -> f64 {
        0.0
    }

    /// The policy the weights encode at `position` (the original's `ac` field): the action
    /// vectors weighted by the masked weights of the place cells' rates there; math angle (rad).
    fn greedy_direction(&mut self, position: [f64; 2]) -> Option<f64> {
        let m = &self.model;
        let rates = m.place.rates(position);
        let (n_an, n_pc) = (m.n_action_neurons(), m.n_place_cells());
        let th = super::ring::headings(n_an);
        let mut v = [0.0, 0.0];
        for (j, t) in th.iter().enumerate() {
            let drive: f64 = (0..n_pc).map(|i| rates[i] * m.rule.w[j * n_pc + i] * m.mask(j, i)).sum();
            v[0] += drive * t.sin();
            v[1] += drive * t.cos();
        }
        (v[0] != 0.0 || v[1] != 0.0).then(|| v[1].atan2(v[0]))
    }

    fn weights(&self) -> WeightsView<'_> {
        let m = &self.model;
        WeightsView { n_ac: m.n_action_neurons(), n_pc: m.n_place_cells(), data: Cow::Borrowed(&m.rule.w) }
    }

    fn self_driven(&mut self) -> Option<&mut dyn SelfDriven> {
        Some(self)
    }
}
