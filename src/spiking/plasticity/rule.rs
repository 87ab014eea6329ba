//! The PC→AC plasticity rule (docs/model.md §4, §8), small and apart from the machinery that applies it
//! to matrices ([`super::PlasticSynapses`]). In the style of NEST's `facilitate_`/`depress_`/
//! `update_weight_` and Auryn's `on_pre`/`on_post`, each function here is one scalar formula:
//!
//! | what | formula | here |
//! |---|---|---|
//! | pre trace x_j, post trace y_i | jump by 1 at a spike, decay with τ_+ / τ_- | [`ExpTrace`] |
//! | LTP on a post spike of i | `c_ij += A_+ x_j` | [`StdpParams::facilitate_scale`] |
//! | LTD on a pre spike of j | `c_ij −= A_- y_i` | [`StdpParams::depress_scale`] |
//! | tag kernel | how c decays between events | [`TagKernel::components`] |
//! | dopamine | `w += η_s δ̂ c` (pulse) or `dw/dt = η_s D c` | [`Dopamine`], [`StdpParams::dopamine_integral`] |
//! | κ, η_s, credit k_n | from the rule and the measured bump, per kernel | [`crate::spiking::calibration`] |
//!
//! A tag kernel is a sum of exponential *components*, `c(t) = Σ_m amp_m ĉ_m e^{−(t − t_0)/τ_m}`,
//! every STDP event adding the same increment to each ĉ_m. The engine knows only components, so
//! a new kernel is a new arm of [`TagKernel::components`] and nothing else.

use crate::config::spiking::{DopamineMode, TagKernelKind};
use crate::config::{ModelConfig, RuleConfig};

/// When `(t − t_0)/τ` exceeds this, a stored quantity is rescaled to the reference time t,
/// keeping e^{±exponent} far inside the f64 range (a numerical guard, not a model parameter).
pub const REBASE_EXPONENT: f64 = 100.0;

/// The most exponential components a tag kernel may have.
pub const MAX_COMPONENTS: usize = 2;

/// A population's exponentially decaying spike traces, `x_k(t) = scaled_k · e^{−(t − t_0)/τ}`.
#[derive(Debug, Clone)]
pub struct ExpTrace {
    pub(super) tau_ms: f64,
    pub(super) t0_ms: f64,
    pub(super) scaled: Vec<f64>,
}

impl ExpTrace {
    pub fn new(n: usize, tau_ms: f64) -> Self {
        Self { tau_ms, t0_ms: 0.0, scaled: vec![0.0; n] }
    }

    /// e^{−(t − t_0)/τ}: multiply `scaled` by it to get the traces at time t.
    #[inline]
    pub fn factor(&self, t_ms: f64) -> f64 {
        (-(t_ms - self.t0_ms) / self.tau_ms).exp()
    }

    /// Trace of cell k at time t.
    pub fn value(&self, k: usize, t_ms: f64) -> f64 {
        self.scaled[k] * self.factor(t_ms)
    }

    /// The stored values; multiply by [`Self::factor`] for the traces.
    pub fn scaled(&self) -> &[f64] {
        &self.scaled
    }

    /// The increment of `scaled` that a spike at time t adds (`x += 1` at t).
    #[inline]
    pub(super) fn increment(&self, t_ms: f64) -> f64 {
        ((t_ms - self.t0_ms) / self.tau_ms).exp()
    }

    /// Whether a spike at t first needs the reference time moved to t ([`REBASE_EXPONENT`]).
    #[inline]
    pub(super) fn needs_rebase(&self, t_ms: f64) -> bool {
        (t_ms - self.t0_ms) / self.tau_ms > REBASE_EXPONENT
    }

    /// A spike of cell k at time t: `x_k += 1`.
    #[inline]
    pub fn spike(&mut self, k: usize, t_ms: f64) {
        if self.needs_rebase(t_ms) {
            let f = self.factor(t_ms);
            self.scaled.iter_mut().for_each(|x| *x *= f);
            self.t0_ms = t_ms;
        }
        self.scaled[k] += self.increment(t_ms);
    }

    /// All traces to 0, with reference time t.
    pub(super) fn restart(&mut self, t_ms: f64) {
        self.scaled.iter_mut().for_each(|y| *y = 0.0);
        self.t0_ms = t_ms;
    }
}

/// One exponential component of a tag kernel: contributes `amp · ĉ · e^{−(t − t_0)/τ}` to c.
/// τ = 0 is the no-trace setting: the component does not decay (the agent clears the tags).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Component {
    pub amp: f64,
    pub tau_ms: f64,
    /// 1/τ (0 for τ = 0).
    pub inv_tau: f64,
}

impl Component {
    fn new(amp: f64, tau_ms: f64) -> Self {
        Self { amp, tau_ms, inv_tau: if tau_ms > 0.0 { 1.0 / tau_ms } else { 0.0 } }
    }

    /// e^{−(t − t_0)/τ}.
    #[inline]
    pub fn factor(&self, t_ms: f64, t0_ms: f64) -> f64 {
        (-(t_ms - t0_ms) * self.inv_tau).exp()
    }
}

/// The components of a kernel (at most [`MAX_COMPONENTS`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Components {
    n: usize,
    c: [Component; MAX_COMPONENTS],
}

impl Components {
    fn of(list: &[Component]) -> Self {
        assert!(!list.is_empty() && list.len() <= MAX_COMPONENTS);
        let mut c = [list[0]; MAX_COMPONENTS];
        c[..list.len()].copy_from_slice(list);
        Self { n: list.len(), c }
    }
    pub fn as_slice(&self) -> &[Component] {
        &self.c[..self.n]
    }
    pub fn len(&self) -> usize {
        self.n
    }
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }
    /// The largest 1/τ: the component that needs rebasing first.
    pub fn max_inv_tau(&self) -> f64 {
        self.as_slice().iter().map(|c| c.inv_tau).fold(0.0, f64::max)
    }
}

/// How an STDP event reaches the tag c and how c decays.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TagKernel {
    /// An event adds to c; `dc/dt = −c/τ_c` (docs/model.md §4).
    Exponential,
    /// An event adds to a precursor e, `de/dt = −e/τ_rise`, `dc/dt = e/τ_rise − c/τ_c` (docs/model.md §8).
    /// A unit event at 0 gives `c(t) = k (e^{−t/τ_c} − e^{−t/τ_rise})`, `k = τ_c/(τ_c − τ_rise)`:
    /// two exponential components with amplitudes k and −k, and `e = ĉ_rise e^{−t/τ_rise}`.
    RiseDecay { tau_rise_ms: f64 },
}

impl TagKernel {
    /// The kernel as exponential components, for tag time constant τ_c.
    pub fn components(&self, tau_c_ms: f64) -> Components {
        match *self {
            TagKernel::Exponential => Components::of(&[Component::new(1.0, tau_c_ms)]),
            TagKernel::RiseDecay { tau_rise_ms } => {
                let k = tau_c_ms / (tau_c_ms - tau_rise_ms);
                Components::of(&[Component::new(k, tau_c_ms), Component::new(-k, tau_rise_ms)])
            }
        }
    }

    /// The precursor e of a kernel that has one, from the component values `amp_m ĉ_m f_m`.
    pub fn precursor(&self, values: &[f64], tau_c_ms: f64) -> Option<f64> {
        match *self {
            TagKernel::Exponential => None,
            // The rise component is −k ĉ e^{−t/τ_rise} = −k e.
            TagKernel::RiseDecay { tau_rise_ms } => Some(-values[1] * (tau_c_ms - tau_rise_ms) / tau_c_ms),
        }
    }

    /// Peak time t* of the tag after one unit event (0 for the exponential kernel):
    /// `t* = ln(τ_c/τ_rise) τ_c τ_rise/(τ_c − τ_rise)`.
    pub fn peak_ms(&self, tau_c_ms: f64) -> f64 {
        match *self {
            TagKernel::Exponential => 0.0,
            TagKernel::RiseDecay { tau_rise_ms: r } => (tau_c_ms / r).ln() * tau_c_ms * r / (tau_c_ms - r),
        }
    }
}

/// The dopamine concentration of the decaying mode, `D(t) = value · e^{−(t − t_0)/τ_d}`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Dopamine {
    value: f64,
    t0_ms: f64,
}

impl Dopamine {
    /// D(t).
    #[inline]
    pub fn at(&self, t_ms: f64, tau_d_ms: f64) -> f64 {
        self.value * (-(t_ms - self.t0_ms) / tau_d_ms).exp()
    }
    /// `D += amount` at time t.
    pub fn add(&mut self, t_ms: f64, amount: f64, tau_d_ms: f64) {
        self.value = self.at(t_ms, tau_d_ms) + amount;
        self.t0_ms = t_ms;
    }
    /// D = 0 from time t on.
    pub fn clear(&mut self, t_ms: f64) {
        self.value = 0.0;
        self.t0_ms = t_ms;
    }
    pub fn is_zero(&self) -> bool {
        self.value == 0.0
    }
}

/// What the place cells do in the plastic phase, as κ needs it
/// ([`crate::spiking::calibration::kappa`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Pairing {
    /// Place cell j fires at `ρ_max r_j` through the phase, independently of the action cells
    /// (exact for spikes without current; the current-on mode breaks the independence).
    Independent,
    /// The place cells are silent in the phase: the pre trace left by an evaluation phase of
    /// `t_eval_ms` decays through it.
    Silent { t_eval_ms: f64 },
}

/// STDP and dopamine parameters of the PC→AC projection.
#[derive(Debug, Clone, PartialEq)]
pub struct StdpParams {
    pub a_plus: f64,
    pub a_minus: f64,
    pub tau_plus_ms: f64,
    pub tau_minus_ms: f64,
    /// Tag time constant τ_c (ms). 0 = no trace: tags do not decay and the agent clears them at
    /// the start of every generalisation phase (the rate model's α = 0).
    pub tau_c_ms: f64,
    pub kernel: TagKernel,
    pub dopamine: DopamineMode,
    pub tau_d_ms: f64,
    /// Dopamine baseline b (decaying mode): `dw/dt = η_s (D − b) c`.
    pub dopamine_baseline: f64,
    /// `[w_min, w_max]`, applied whenever weights are updated (see [`Self::clip`]).
    pub weight_bounds: Option<[f64; 2]>,
}

impl StdpParams {
    /// The parameters the unit tests of the plasticity engine start from: A_+ = 1, the given
    /// A_-, τ_± = 20 ms, the exponential tag with τ_c, τ_d = 200 ms, no baseline, no bounds.
    #[cfg(test)]
    pub(crate) fn for_tests(tau_c_ms: f64, a_minus: f64, dopamine: DopamineMode) -> Self {
        StdpParams {
            a_plus: 1.0,
            a_minus,
            tau_plus_ms: 20.0,
            tau_minus_ms: 20.0,
            tau_c_ms,
            kernel: TagKernel::Exponential,
            dopamine,
            tau_d_ms: 200.0,
            dopamine_baseline: 0.0,
            weight_bounds: None,
        }
    }

    /// The rule of a validated spiking model (τ_c from `[learning]`, the rest from `[spiking]`).
    /// Panics without a `[spiking]` section.
    pub fn from_config(cfg: &ModelConfig) -> Self {
        Self::from_rule(&RuleConfig::of_model(cfg).expect("a spiking model has a [spiking] section"))
    }

    /// The engine's form of a validated rule description ([`RuleConfig::validate`] checks it).
    pub fn from_rule(r: &RuleConfig) -> Self {
        Self {
            a_plus: r.a_plus,
            a_minus: r.a_minus,
            tau_plus_ms: r.tau_plus_ms,
            tau_minus_ms: r.tau_minus_ms,
            tau_c_ms: r.tau_c_ms,
            kernel: match r.tag_kernel {
                TagKernelKind::Exponential => TagKernel::Exponential,
                TagKernelKind::RiseDecay => TagKernel::RiseDecay { tau_rise_ms: r.tau_rise_ms },
            },
            dopamine: r.dopamine,
            tau_d_ms: r.tau_d_ms,
            dopamine_baseline: r.dopamine_baseline,
            weight_bounds: r.bounds(),
        }
    }

    /// A weight within the bounds (unchanged without bounds). NEST's `stdp_dopamine_synapse`
    /// clips when it updates a weight; so does the engine: after each dopamine pulse, and in
    /// the decaying mode at each flush, which it then runs at every pre spike and dopamine
    /// event (the times NEST updates the weight).
    #[inline]
    pub fn clip(&self, w: f64) -> f64 {
        match self.weight_bounds {
            Some([lo, hi]) => w.clamp(lo, hi),
            None => w,
        }
    }

    /// Whether no dopamine acts: pulse mode, or decaying mode with D = 0 and no baseline.
    #[inline]
    pub fn dopamine_idle(&self, d: &Dopamine) -> bool {
        self.dopamine == DopamineMode::Pulse || (d.is_zero() && self.dopamine_baseline == 0.0)
    }

    /// The tag kernel's components for this τ_c.
    pub fn components(&self) -> Components {
        self.kernel.components(self.tau_c_ms)
    }

    /// Tags change only at post spikes and weights only at dopamine pulses, so that the engine
    /// may defer both per block of place cells (pulse mode without LTD).
    pub fn deferrable(&self) -> bool {
        self.dopamine == DopamineMode::Pulse && self.a_minus == 0.0 && self.weight_bounds.is_none()
    }

    /// facilitate: a post spike at t adds `A_+ x_j(t)` to c_ij, i.e. `s · x̂_j` to the scaled
    /// tag ĉ_ij of component `c`, with `s = A_+ e^{−(t − t_x)/τ_+} e^{(t − t_c)/τ}` (as one
    /// exponential; t_x, t_c the reference times of the pre trace and the tags).
    #[inline]
    pub fn facilitate_scale(&self, c: &Component, pre: &ExpTrace, t_ms: f64, tag_t0_ms: f64) -> f64 {
        self.a_plus * (-(t_ms - pre.t0_ms) / pre.tau_ms + (t_ms - tag_t0_ms) * c.inv_tau).exp()
    }

    /// depress: a pre spike at t adds `−A_- y_i(t)` to c_ij, i.e. `s · ŷ_i` to ĉ_ij.
    #[inline]
    pub fn depress_scale(&self, c: &Component, post: &ExpTrace, t_ms: f64, tag_t0_ms: f64) -> f64 {
        -self.a_minus * post.factor(t_ms) / c.factor(t_ms, tag_t0_ms)
    }

    /// τ_dc = 1/(1/τ_d + 1/τ): the time constant of D(t)·c(t) of component `c` when neither is
    /// touched.
    pub fn tau_dc_of(&self, c: &Component) -> f64 {
        1.0 / (1.0 / self.tau_d_ms + c.inv_tau)
    }

    /// τ_dc of the exponential kernel's one component.
    pub fn tau_dc_ms(&self) -> f64 {
        self.tau_dc_of(&self.components().as_slice()[0])
    }

    /// update_weight (decaying mode): `∫_from^to (D(s) − b) e^{−(s − t_c)/τ} ds`, in closed form,
    /// for component `c` of tags with reference time t_c; `η_s amp` times it, times ĉ, is Δw.
    pub fn dopamine_integral(&self, d: &Dopamine, c: &Component, from_ms: f64, to_ms: f64, tag_t0_ms: f64) -> f64 {
        let dt = to_ms - from_ms;
        if dt <= 0.0 {
            return 0.0;
        }
        let mut g = 0.0;
        if !d.is_zero() {
            let tau_dc = self.tau_dc_of(c);
            let start = d.at(from_ms, self.tau_d_ms) * c.factor(from_ms, tag_t0_ms);
            g = start * tau_dc * (1.0 - (-dt / tau_dc).exp());
        }
        let b = self.dopamine_baseline;
        if b != 0.0 {
            let tag_part = if c.inv_tau > 0.0 {
                (c.factor(from_ms, tag_t0_ms) - c.factor(to_ms, tag_t0_ms)) / c.inv_tau
            } else {
                dt
            };
            g -= b * tag_part;
        }
        g
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trace_jumps_by_one_and_decays_with_tau() {
        let mut x = ExpTrace::new(2, 20.0);
        x.spike(1, 5.0);
        x.spike(1, 25.0);
        let want = (-1.0f64).exp() + 1.0;
        assert!((x.value(1, 25.0) - want).abs() < 1e-15);
        assert!((x.value(1, 45.0) - want * (-1.0f64).exp()).abs() < 1e-15);
        assert_eq!(x.value(0, 45.0), 0.0);
        // Far beyond the rebase exponent: still exact.
        x.spike(0, 20.0 * 150.0);
        assert!((x.value(0, 20.0 * 151.0) - (-1.0f64).exp()).abs() < 1e-15);
    }

    #[test]
    fn facilitate_and_depress_scales_are_a_plus_x_and_a_minus_y() {
        let p = StdpParams {
            a_plus: 0.7,
            a_minus: 0.3,
            tau_plus_ms: 20.0,
            tau_minus_ms: 10.0,
            tau_c_ms: 500.0,
            kernel: TagKernel::Exponential,
            dopamine: DopamineMode::Pulse,
            tau_d_ms: 200.0,
            dopamine_baseline: 0.0,
            weight_bounds: None,
        };
        let c = p.components().as_slice()[0];
        let (mut x, mut y) = (ExpTrace::new(1, 20.0), ExpTrace::new(1, 10.0));
        x.spike(0, 3.0);
        y.spike(0, 4.0);
        let (t, t0) = (17.0, 2.0);
        let dc = p.facilitate_scale(&c, &x, t, t0) * x.scaled()[0] * c.factor(t, t0);
        assert!((dc - 0.7 * x.value(0, t)).abs() < 1e-15);
        let dc = p.depress_scale(&c, &y, t, t0) * y.scaled()[0] * c.factor(t, t0);
        assert!((dc + 0.3 * y.value(0, t)).abs() < 1e-15);
    }

    #[test]
    fn dopamine_integral_is_closed_form() {
        let p = StdpParams {
            a_plus: 1.0,
            a_minus: 0.0,
            tau_plus_ms: 20.0,
            tau_minus_ms: 20.0,
            tau_c_ms: 1000.0,
            kernel: TagKernel::Exponential,
            dopamine: DopamineMode::Decaying,
            tau_d_ms: 200.0,
            dopamine_baseline: 0.0,
            weight_bounds: None,
        };
        let c = p.components().as_slice()[0];
        let mut d = Dopamine::default();
        d.add(10.0, 2.0, p.tau_d_ms);
        let (mut sum, dt) = (0.0, 0.001);
        let mut t = 10.0;
        while t < 1510.0 - 1e-9 {
            let s = t + dt / 2.0;
            sum += d.at(s, p.tau_d_ms) * c.factor(s, 0.0) * dt;
            t += dt;
        }
        let got = p.dopamine_integral(&d, &c, 10.0, 1510.0, 0.0);
        assert!((got - sum).abs() < 1e-9 * sum, "{got} vs {sum}");
    }
}
