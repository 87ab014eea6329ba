//! One trial of Brzosko et al. 2017, step by step in the original's order (description §1):
//! place-cell spikes from the position before the move; reward and old-goal checks; the action
//! neurons (input: this step's place-cell spikes and last step's action spikes); the motor
//! read-out; the window, eligibility and ACh; the move and the wall push; after the closing
//! step, dopamine.

use super::draws::Uniforms;
use super::place::GridPlaceCells;
use super::plasticity::WindowRule;
use super::readout::MotorReadout;
use super::ring::{headings, lateral_weights};
use super::srm0::Srm0;
use super::task::OpenField;
use crate::config::brzosko::BrzoskoConfig;

/// What a trial gave.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrialOutcome {
    pub trial: u32,
    /// Index (0-based) of the goal in force.
    pub goal_index: u32,
    /// Step (ms, 1-based) at which the position was first inside the goal; `None`: timeout.
    pub time_to_goal_ms: Option<u32>,
    /// Steps simulated, the closing step included (the original's t_rew + 302 when rewarded).
    pub steps: u32,
    /// First step inside the previous goal of the schedule (`None`: no visit or no previous goal).
    pub old_goal_first_ms: Option<u32>,
    /// Steps spent inside the previous goal.
    pub old_goal_steps: u32,
    /// Position (a.u.) at the trial's end.
    pub end_position: [f64; 2],
}

/// What an observer sees after each step.
pub struct StepView<'a> {
    /// Step of the trial (1-based; the closing step is the last).
    pub n: u32,
    /// The original's run clock (ms): (trial − 1)·timeout + n, the closing step at trial·timeout.
    pub clock: f64,
    pub closing: bool,
    /// Position after this step's move and wall push (a.u.).
    pub position: [f64; 2],
    pub pc_spikes: &'a [usize],
    pub an_spikes: &'a [usize],
}

/// Anything that watches a trial step by step (the run's recorder, the replay test).
pub trait StepObserver {
    fn step(&mut self, view: &StepView, model: &BrzoskoModel);
}

impl StepObserver for () {
    fn step(&mut self, _: &StepView, _: &BrzoskoModel) {}
}

pub struct BrzoskoModel {
    pub field: OpenField,
    pub place: GridPlaceCells,
    pub neurons: Srm0,
    pub readout: MotorReadout,
    pub rule: WindowRule,
    /// Row-major N × N lateral weights.
    lateral: Vec<f64>,
    /// Row-major N × N_PC: 0 where a wall cell's synapse points out of its wall.
    mask: Vec<f64>,
    n_an: usize,
    n_pc: usize,
    input: Vec<f64>,
    draws: Vec<f64>,
    pc_spikes: Vec<usize>,
    an_spikes: Vec<usize>,
    an_prev: Vec<usize>,
    pc_flags: Vec<bool>,
}

/// Heading j (1-based) of N points out of a wall (description §3.4; j·4/N compared with the
/// quarter turns, so that headings parallel to the wall stay connected).
fn forbidden(j: usize, n: usize, walls: super::place::OnWalls) -> bool {
    let (q, h, tq) = (n / 4, n / 2, 3 * n / 4);
    (walls.bottom && j > q && j < tq)
        || (walls.top && (j < q || j > tq))
        || (walls.right && j < h)
        || (walls.left && j > h && j < n)
}

impl BrzoskoModel {
    pub fn new(cfg: &BrzoskoConfig) -> Self {
        let dt = cfg.task.dt_ms;
        let place = GridPlaceCells::new(cfg);
        let n_an = cfg.action_neurons.n;
        let n_pc = place.len();
        let th = headings(n_an);
        let mut mask = vec![1.0; n_an * n_pc];
        for j in 0..n_an {
            for i in 0..n_pc {
                if forbidden(j + 1, n_an, place.walls[i]) {
                    mask[j * n_pc + i] = 0.0;
                }
            }
        }
        Self {
            field: OpenField::new(cfg),
            neurons: Srm0::new(&cfg.action_neurons, dt),
            readout: MotorReadout::new(&cfg.readout, &th, dt),
            rule: WindowRule::new(&cfg.plasticity, n_an, n_pc, dt),
            lateral: lateral_weights(cfg),
            mask,
            n_an,
            n_pc,
            input: vec![0.0; n_an],
            draws: vec![0.0; n_pc + n_an],
            pc_spikes: Vec::new(),
            an_spikes: Vec::new(),
            an_prev: Vec::new(),
            pc_flags: vec![false; n_pc],
            place,
        }
    }

    /// 0 where place cell `i` lies on a wall that action neuron `j`'s heading points out of.
    pub fn mask(&self, j: usize, i: usize) -> f64 {
        self.mask[j * self.n_pc + i]
    }

    pub fn n_place_cells(&self) -> usize {
        self.n_pc
    }

    pub fn n_action_neurons(&self) -> usize {
        self.n_an
    }

    /// Run trial `trial` (1-based) drawing from `rng`, showing every step to `obs`.
    pub fn run_trial(&mut self, trial: usize, rng: &mut dyn Uniforms, obs: &mut dyn StepObserver) -> TrialOutcome {
        let timeout = self.field.timeout_steps;
        let pause = self.field.post_reward_steps;
        let (goal, old_goal) = self.field.goals_of(trial);
        let clock0 = ((trial - 1) * timeout) as f64;
        // Reset (description §1: everything but the weights).
        self.neurons.reset();
        self.readout.reset();
        self.rule.begin_trial();
        self.an_prev.clear();
        let mut pos = self.field.start;
        let mut t_rew: Option<u32> = None;
        let (mut old_first, mut old_steps) = (None, 0u32);
        let mut n: u32 = 0;
        loop {
            n += 1;
            // The closing step: the timeout's last step, or the one after the pause. The
            // original runs it with its step index wrapped to 0, so place cells fire again.
            let closing = n as usize == timeout || t_rew.is_some_and(|r| n as usize == r as usize + pause + 2);
            let t = if closing { 0 } else { n };
            let clock = if closing { clock0 + timeout as f64 } else { clock0 + n as f64 };
            rng.fill(&mut self.draws);
            let (pc_draws, an_draws) = self.draws.split_at(self.n_pc);
            let silent = t_rew.is_some_and(|r| t > r);
            self.place.spikes(pos, silent, pc_draws, &mut self.pc_spikes);
            if t_rew.is_none() && goal.contains(pos) {
                t_rew = Some(t);
            }
            if let Some(old) = old_goal {
                if old.contains(pos) {
                    old_steps += 1;
                    old_first.get_or_insert(n);
                }
            }
            // Input at arrival: this step's place-cell spikes through masked weights, last
            // step's action spikes through the ring.
            self.input.fill(0.0);
            for j in 0..self.n_an {
                let row = j * self.n_pc;
                let mut s = 0.0;
                for &i in &self.pc_spikes {
                    s += self.rule.w[row + i] * self.mask[row + i];
                }
                for &k in &self.an_prev {
                    s += self.lateral[j * self.n_an + k];
                }
                self.input[j] = s;
            }
            self.neurons.step(clock, &self.input, an_draws, &mut self.an_spikes);
            let a = self.readout.step(&self.neurons.spiked);
            for &i in &self.pc_spikes {
                self.pc_flags[i] = true;
            }
            self.rule.step(n, &self.pc_spikes, &self.an_spikes, &self.neurons.spiked, &self.pc_flags);
            for &i in &self.pc_spikes {
                self.pc_flags[i] = false;
            }
            pos = [pos[0] + a[0], pos[1] + a[1]];
            self.field.push_back(&mut pos);
            let view =
                StepView { n, clock, closing, position: pos, pc_spikes: &self.pc_spikes, an_spikes: &self.an_spikes };
            obs.step(&view, self);
            std::mem::swap(&mut self.an_prev, &mut self.an_spikes);
            if closing {
                break;
            }
        }
        // A reward found in the closing step itself (t = 0) still brings dopamine, as in the
        // original; its time is then the closing step's.
        let time_to_goal = t_rew.map(|r| if r == 0 { n } else { r });
        self.rule.end_trial(t_rew.is_some());
        TrialOutcome {
            trial: trial as u32,
            goal_index: self.field.goal_index(trial) as u32,
            time_to_goal_ms: time_to_goal,
            steps: n,
            old_goal_first_ms: old_first,
            old_goal_steps: old_steps,
            end_position: pos,
        }
    }
}
