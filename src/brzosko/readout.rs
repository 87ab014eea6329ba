//! The motor read-out (description §3.5): each action neuron's spikes filtered by the
//! double-exponential γ (Euler states G, H), and the population vector a = (1/N) Σ_j ρ_j a_j,
//! whose length is the speed (a.u. per step). It moves the agent every step.

use crate::config::brzosko::MotorReadoutConfig;

pub struct MotorReadout {
    g: Vec<f64>,
    h: Vec<f64>,
    /// ρ_j of the last step (spikes per ms).
    pub rho: Vec<f64>,
    /// Action vectors a₀ (sin θ_j, cos θ_j).
    vectors: Vec<[f64; 2]>,
    tau: f64,
    nu: f64,
}

impl MotorReadout {
    pub fn new(c: &MotorReadoutConfig, headings: &[f64], dt_ms: f64) -> Self {
        let n = headings.len();
        Self {
            g: vec![0.0; n],
            h: vec![0.0; n],
            rho: vec![0.0; n],
            vectors: headings.iter().map(|t| [c.a0_au * t.sin(), c.a0_au * t.cos()]).collect(),
            tau: c.tau_gamma_ms / dt_ms,
            nu: c.nu_gamma_ms / dt_ms,
        }
    }

    pub fn reset(&mut self) {
        self.g.fill(0.0);
        self.h.fill(0.0);
        self.rho.fill(0.0);
    }

    /// Filter this step's spikes (`spiked[j]`) and return the move a (a.u.).
    #[allow(clippy::needless_range_loop)] // five arrays indexed by neuron
    pub fn step(&mut self, spiked: &[bool]) -> [f64; 2] {
        let n = self.g.len();
        let denom = self.tau - self.nu;
        let mut a = [0.0, 0.0];
        for j in 0..n {
            let y = if spiked[j] { 1.0 } else { 0.0 };
            let (g, h) = (self.g[j], self.h[j]);
            self.g[j] = g + (-g) / self.tau + y;
            self.h[j] = h + (-h) / self.nu + y;
            let rho = (self.g[j] - self.h[j]) / denom;
            self.rho[j] = rho;
            a[0] += rho * self.vectors[j][0];
            a[1] += rho * self.vectors[j][1];
        }
        [a[0] / n as f64, a[1] / n as f64]
    }
}
