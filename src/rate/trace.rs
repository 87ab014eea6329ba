//! The rate twin's trace for a kernel other than the exponential: a second-order recursion
//! whose weights h_n the spiking model's credit calibration gives it
//! (`spiking::calibration::Calibration::rate_trace`), so shadow mode follows the spiking
//! kernel move by move. The rate model itself knows only the numbers.

/// The rate twin's second-order trace: one unit of input at move t gives, at move t + n, the
/// trace weight `h_n = A α^n + B α_rise^n` (h_0 = A + B, the current move's credit). As a
/// recursion over a precursor e: `p ← α p + coupling · e + direct · ²r r`,
/// `e ← α_rise e + ²r r`, with `direct = A + B` and `coupling = −B (α − α_rise)`. The part of p
/// that decays with α_rise is `B e`, so between moves, x steps on (x ≥ 0, fractional too),
/// `p(x) = α^x (p − B e) + α_rise^x B e` ([`Self::advance`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RateTrace {
    pub alpha: f64,
    pub alpha_rise: f64,
    /// A: the weight of the α component.
    pub decay_weight: f64,
    /// B: the weight of the α_rise component (negative for a rising kernel).
    pub rise_weight: f64,
}

impl RateTrace {
    pub fn new(alpha: f64, alpha_rise: f64, decay_weight: f64, rise_weight: f64) -> Self {
        Self { alpha, alpha_rise, decay_weight, rise_weight }
    }
    /// h_0 = A + B: the weight of this move's pairs in this move's update.
    pub fn direct(&self) -> f64 {
        self.decay_weight + self.rise_weight
    }
    /// −B (α − α_rise): how much of e feeds p per move.
    pub fn coupling(&self) -> f64 {
        -self.rise_weight * (self.alpha - self.alpha_rise)
    }
    /// h_n.
    pub fn weight(&self, n: usize) -> f64 {
        self.decay_weight * self.alpha.powi(n as i32) + self.rise_weight * self.alpha_rise.powi(n as i32)
    }
    /// The two coefficients (on p, on e) of the trace x moves on without new pairs:
    /// `p(x) = α^x p + B (α_rise^x − α^x) e`.
    pub fn advance(&self, x: f64) -> (f64, f64) {
        let (a, r) = (self.alpha.powf(x), self.alpha_rise.powf(x));
        (a, self.rise_weight * (r - a))
    }
}
