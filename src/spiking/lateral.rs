//! Lateral ring of the action cells (docs/model.md §4, generalisation phase): local excitation and broad
//! inhibition between action cells, on only when the phase gates it on, and the drive of the
//! bump phase.
//!
//! Names: in code, "ring" is the action cells' geometry ([`crate::cells::ActionRing`]: preferred
//! directions on a circle) and "lateral" these connections ([`LateralRing`], `Network::lateral`,
//! `Phase::lateral`). Model-file keys (`ring_excitation_mv`, `generalisation = "ring"`, …) and
//! output names keep their historical `ring` spelling, so old model files and run files stay as
//! they were.
//!
//! Ring weight from cell k to cell i (a jump of i's synaptic current per spike of k, mV):
//! `W_ik = (J_exc e^{−Δφ_ik²/2σ_ring²} − J_inh) / N_AC`, no self-connection: a signed
//! Mexican-hat kernel (one current-based synapse per pair, τ_syn) rather than separate E and I
//! pathways. Dividing by N_AC keeps the mean lateral drive of a given activity profile
//! independent of N_AC.
//!
//! Two ways to drive the bump phase (`[spiking] generalisation`):
//!
//! - **ring** (default, [`LateralRing::cue_drive`]): every cell gets the same subthreshold bias plus a
//!   weak Gaussian cue centred on a^x, broader than σ_AC. Alone (ring weights 0) the cue gives
//!   a low, wide profile; the ring's local excitation recruits the cells near the cue's peak,
//!   its broad inhibition silences the rest, and the bump that results has the width the
//!   connectivity sets (tuned to σ_AC by measurement) and outlives the cue (an attractor: the
//!   bias is subthreshold, so the uniform silent state is stable too and only a cue starts a
//!   bump).
//! - **imposed** ([`LateralRing::bump_drive`]): the bump is asked to have the rates
//!   `f_i = f_bump · ²r_i`; each cell gets the inverse f–I drive μ_i = F⁻¹(f_i), and the ring's
//!   connections are off for the phase. The profile is then imposed cell by cell and the ring
//!   does no work; kept as a reference. (Compensating the ring's mean supply instead, as an
//!   earlier revision did, worked for a weak ring; the attractor ring of the shipped model
//!   amplifies the residue, and the bump then formed up to 77° off a^x and the agent did not
//!   learn.)

use super::lif::{LifParams, State};
use crate::cells::action::circular_distance;
use crate::cells::ActionRing;

#[derive(Debug, Clone)]
pub struct LateralRing {
    n: usize,
    /// W, row k = the targets of cell k (symmetric).
    w: Vec<f64>,
    /// W in the precision of the membrane state, for spike delivery.
    w_state: Vec<State>,
}

impl LateralRing {
    pub fn new(ring: &ActionRing, excitation_mv: f64, inhibition_mv: f64, width_deg: f64) -> Self {
        let n = ring.len();
        let inv = 1.0 / (2.0 * width_deg.to_radians().powi(2));
        let mut w = vec![0.0; n * n];
        for k in 0..n {
            for i in 0..n {
                if i != k {
                    let d = circular_distance(ring.preferred(i), ring.preferred(k));
                    w[k * n + i] = (excitation_mv * (-d * d * inv).exp() - inhibition_mv) / n as f64;
                }
            }
        }
        let w_state = w.iter().map(|&x| x as State).collect();
        Self { n, w, w_state }
    }

    pub fn len(&self) -> usize {
        self.n
    }

    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Add a spike of action cell k to the synaptic currents of the ring.
    #[inline(always)]
    pub fn deliver(&self, k: usize, i_syn: &mut [State]) {
        for (cur, w) in i_syn.iter_mut().zip(&self.w_state[k * self.n..(k + 1) * self.n]) {
            *cur += w;
        }
    }

    /// Mean lateral drive (mV) `Σ_k W_ik f_k τ_syn` of the activity `rates_hz`.
    pub fn mean_drive_mv(&self, rates_hz: &[f64], tau_syn_ms: f64, out: &mut Vec<f64>) {
        out.clear();
        out.resize(self.n, 0.0);
        for (k, &f) in rates_hz.iter().enumerate() {
            let s = f / 1000.0 * tau_syn_ms;
            for (o, w) in out.iter_mut().zip(&self.w[k * self.n..(k + 1) * self.n]) {
                *o += s * w;
            }
        }
    }

    /// Ring mode: the drive (mV) per cell while the cue is on, `bias + cue·e^{−Δφ²/2σ_cue²}`
    /// around `a_x`.
    pub fn cue_drive(
        &self,
        geometry: &ActionRing,
        a_x: f64,
        bias_mv: f64,
        cue_mv: f64,
        cue_width_deg: f64,
        drive_mv: &mut Vec<f64>,
    ) {
        let inv = 1.0 / (2.0 * cue_width_deg.to_radians().powi(2));
        drive_mv.clear();
        drive_mv.extend((0..self.n).map(|i| {
            let d = circular_distance(geometry.preferred(i), a_x);
            bias_mv + cue_mv * (-d * d * inv).exp()
        }));
    }

    /// Imposed mode: constant drive (mV) per cell for a generalisation phase around `a_x` that
    /// runs with the ring's connections off: the bump rates `f_bump · ²r_i` through the inverse
    /// f–I curve. Also returns the target rates in `target_hz`.
    pub fn bump_drive(
        &self,
        geometry: &ActionRing,
        lif: &LifParams,
        a_x: f64,
        f_bump_hz: f64,
        target_hz: &mut Vec<f64>,
        drive_mv: &mut Vec<f64>,
    ) {
        geometry.profile_into(a_x, target_hz);
        target_hz.iter_mut().for_each(|f| *f *= f_bump_hz);
        // No compensation, so no scratch space either (an empty Vec does not allocate).
        self.drive_for_rates(lif, target_hz, None, &mut Vec::new(), drive_mv);
    }

    /// The constant drive (mV) that holds each cell at its target rate with the lateral
    /// connections on: the inverse f–I curve of the rate minus the mean lateral input that the
    /// targets themselves produce (for cells whose target is at least `compensate_from_hz`;
    /// `None`: no lateral input, the inverse f–I alone). The imposed bump (`None`) and the
    /// bench's uniform operating point (compensated) both use it.
    pub fn drive_for_rates(
        &self,
        lif: &LifParams,
        target_hz: &[f64],
        compensate_from_hz: Option<f64>,
        scratch: &mut Vec<f64>,
        drive_mv: &mut Vec<f64>,
    ) {
        drive_mv.clear();
        drive_mv.extend(target_hz.iter().map(|&f| lif.drive_for_rate_mv(f)));
        if let Some(min_rate_hz) = compensate_from_hz {
            self.mean_drive_mv(target_hz, lif.tau_syn_ms, scratch);
            for ((d, r), &f) in drive_mv.iter_mut().zip(scratch.iter()).zip(target_hz.iter()) {
                if f >= min_rate_hz {
                    *d -= r;
                }
            }
        }
    }
}
