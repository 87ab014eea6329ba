//! The spiking network a model describes, built in one place for the spiking agent
//! ([`super::SpikingAgent`]) and the open-loop bench ([`crate::bench`]): place cells, the
//! action cells' geometry and LIF population, the Q̂ read-out (whose gain fixes the PSP scale),
//! the lateral ring, the plastic PC→AC synapses and the background input.
//!
//! Weights are in the rate model's units: a place-cell spike adds `psp_mv_per_weight · w_ij`
//! (mV) to the synaptic current of action cell i, `psp_mv_per_weight = m / (ρ_max τ_syn)` with m
//! the read-out's drive per unit of Q, so the mean evaluation drive is `μ_b + m Q_i`.

use super::lateral::LateralRing;
use super::lif::{LifParams, LifPopulation};
use super::network::Network;
use super::plasticity::{PlasticSynapses, StdpParams};
use super::poisson::{Background, PoissonPopulation};
use super::readout::Readout;
use crate::cells::{ActionRing, PlaceCells};
use crate::config::ModelConfig;
use crate::rng::{Purpose, RunId};

/// The parts of a spiking model's network.
#[derive(Debug, Clone)]
pub struct SpikingParts {
    pub place: PlaceCells,
    pub geometry: ActionRing,
    pub lif: LifParams,
    pub readout: Readout,
    pub net: Network,
}

impl SpikingParts {
    /// Build the network of a validated spiking model (place-cell centres from the run's layout
    /// stream). Panics without a `[spiking]` section.
    pub fn new(cfg: &ModelConfig, run: RunId) -> Self {
        let s = cfg.spiking.as_ref().expect("a spiking model has a [spiking] section");
        let mut layout = run.stream(Purpose::Layout);
        let place = PlaceCells::new(&cfg.place_cells, cfg.task.arena_cm, &mut layout);
        let geometry = ActionRing::new(cfg.action_cells.n_ac, cfg.action_cells.sigma_ac_deg);
        let (n_ac, n_pc) = (geometry.len(), place.len());
        let lif = LifParams::from_config(s);
        let readout = Readout::new(
            &lif,
            &geometry,
            cfg.theta.evaluation_ms,
            s.baseline_rate_hz,
            s.gain_hz_per_q,
            s.readout_floor_spikes,
            s.smooth_q,
        );
        let psp = readout.mv_per_q() / (cfg.place_cells.rho_max_hz / 1000.0 * s.tau_syn_ms);
        let ring = LateralRing::new(&geometry, s.ring_excitation_mv, s.ring_inhibition_mv, s.ring_width_deg);
        let syn = PlasticSynapses::new(StdpParams::from_config(cfg), n_ac, n_pc);
        let mut net = Network::new(LifPopulation::new(lif.clone(), n_ac), PoissonPopulation::new(n_pc), syn, ring, psp);
        net.bg = Background::new(n_ac, s.background_rate_hz, s.background_jump_mv);
        Self { place, geometry, lif, readout, net }
    }
}
