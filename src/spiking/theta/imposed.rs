//! `generalisation = "imposed"` (a control, the model before the ring): each cell gets the
//! constant drive that gives it the target rate `imposed_bump_rate_hz · ²r_i` (inverse f–I curve),
//! and the phase runs with the ring's connections off, so the profile is imposed and the ring
//! does no work.

use super::super::network::{Network, Phase};
use crate::cells::ActionRing;
use crate::config::SpikingConfig;
use crate::rng::SimRng;

#[derive(Debug, Clone)]
pub struct ImposedBump {
    bump_rate_hz: f64,
    /// Each cell at a random phase of its own bump-rate cycle at the phase start.
    reset: bool,
    phase: Phase,
    target_hz: Vec<f64>,
    drive_mv: Vec<f64>,
}

impl ImposedBump {
    /// The bump phase of `phase` with the ring's connections off (`Phase::lateral`).
    pub fn new(s: &SpikingConfig, mut phase: Phase) -> Self {
        phase.lateral = false;
        Self {
            bump_rate_hz: s.imposed_bump_rate_hz,
            reset: s.reset_at_generalisation,
            phase,
            target_hz: Vec::new(),
            drive_mv: Vec::new(),
        }
    }

    /// One bump phase around a^x.
    pub fn run(&mut self, net: &mut Network, geometry: &ActionRing, a_x: f64, rng: &mut SimRng) {
        net.lateral.bump_drive(
            geometry,
            &net.lif.params,
            a_x,
            self.bump_rate_hz,
            &mut self.target_hz,
            &mut self.drive_mv,
        );
        if self.reset {
            net.lif.reset_phases_each(&self.drive_mv, rng);
        }
        net.lif.set_drive(&self.drive_mv);
        net.run_phase(&self.phase, rng);
    }
}
