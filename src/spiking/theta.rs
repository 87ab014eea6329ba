//! What the place cells do in the generalisation (bump) phase of a theta cycle
//! (`[spiking] place_cells_in_generalisation`), chosen once from the model in
//! [`PlaceCellGating::from_config`]: which place-cell activity the bump phase runs with
//! ([`network::Phase`]) and, from it, how pre and post spikes pair in the tags (the
//! [`Pairing`] that κ is computed for).
//!
//! | mode | place-cell spikes | PC→AC current | pairing (κ) |
//! |---|---|---|---|
//! | `silent` (the default; the paper, section II: theta silences the place cells) | none | none | causal, across the phase boundary: the bump's post spikes meet the pre traces the evaluation phase left (κ at the bump's trace-weighted rate, [`super::calibration`]) |
//! | `spikes_without_current` (a device) | at ρ_max r_j, into the pre traces only | none | independent trains: timing plays no role |
//! | `current` | at ρ_max r_j | on | correlated (the learned weights drive the bump); κ as for independent trains |
//!
//! Only the bump phase is plastic in every mode: the tag records which action cells fired (the
//! bump around the executed a^x) after which place cells (the state s), as the eligibility
//! trace e_ij ∝ ²r_i r_j does. The evaluation phase reads Q̂; its action-cell spikes code
//! values, not the action, and pairing them would tag every action of s (and, anti-causally,
//! credit s′).
//!
//! [`network::Phase`]: super::network::Phase

use super::network::Phase;
use super::plasticity::Pairing;
use crate::config::spiking::PlaceCellsInGeneralisation;

/// The place cells' part of the bump phase.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaceCellGating {
    /// Place cells spike (and update the pre traces).
    spikes: bool,
    /// Their spikes deliver PC→AC current.
    current: bool,
    pairing: Pairing,
}

impl PlaceCellGating {
    /// The gating of `mode`; `t_eval_ms` is the evaluation phase that precedes each bump phase.
    pub fn from_config(mode: PlaceCellsInGeneralisation, t_eval_ms: f64) -> Self {
        use PlaceCellsInGeneralisation as M;
        match mode {
            M::Silent => Self { spikes: false, current: false, pairing: Pairing::Silent { t_eval_ms } },
            M::SpikesWithoutCurrent => Self { spikes: true, current: false, pairing: Pairing::Independent },
            M::Current => Self { spikes: true, current: true, pairing: Pairing::Independent },
        }
    }

    /// The plastic bump phase of `steps` steps (ring on), with this place-cell activity.
    pub fn bump_phase(&self, steps: usize) -> Phase {
        Phase { steps, pc_spikes: self.spikes, pc_current: self.current, lateral: true, plastic: true }
    }

    /// How pre and post spikes pair in the tags, for κ.
    pub fn pairing(&self) -> Pairing {
        self.pairing
    }
}
