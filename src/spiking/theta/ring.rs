//! `generalisation = "ring"`: the lateral ring makes the bump. The theta reset puts every cell at
//! the resting state of the ring's bias (so the cue, not the last evaluation or a random start,
//! decides where the bump forms), a brief cue at a^x selects it for `cue_ms`, and the ring alone
//! keeps it for the rest of the phase (docs/mechanisms.md, "The bump is made by the ring").

use super::super::network::{Network, Phase};
use crate::cells::ActionRing;
use crate::config::SpikingConfig;
use crate::rng::SimRng;

#[derive(Debug, Clone)]
pub struct RingBump {
    bias_mv: f64,
    cue_mv: f64,
    cue_width_deg: f64,
    reset: bool,
    /// The bump phase split into the cue part and the rest (0 steps when the cue lasts the
    /// whole phase).
    cue_phase: Phase,
    rest_phase: Phase,
    drive_mv: Vec<f64>,
}

impl RingBump {
    /// The bump phase `phase` (its place-cell gating already set), the cue's share `cue_steps`.
    pub fn new(s: &SpikingConfig, phase: Phase, cue_steps: usize) -> Self {
        let cue_steps = cue_steps.min(phase.steps);
        Self {
            bias_mv: s.ring_bias_mv,
            cue_mv: s.cue_mv,
            cue_width_deg: s.cue_width_deg,
            reset: s.reset_at_generalisation,
            cue_phase: Phase { steps: cue_steps, ..phase },
            rest_phase: Phase { steps: phase.steps - cue_steps, ..phase },
            drive_mv: Vec::new(),
        }
    }

    /// One bump phase around a^x.
    pub fn run(&mut self, net: &mut Network, geometry: &ActionRing, a_x: f64, rng: &mut SimRng) {
        if self.reset {
            net.lif.reset_to_rest(self.bias_mv);
        }
        net.lateral.cue_drive(geometry, a_x, self.bias_mv, self.cue_mv, self.cue_width_deg, &mut self.drive_mv);
        net.lif.set_drive(&self.drive_mv);
        net.run_phase(&self.cue_phase, rng);
        if self.rest_phase.steps > 0 {
            net.lif.set_uniform_drive(self.bias_mv);
            net.continue_phase(&self.rest_phase, rng);
        }
    }
}
