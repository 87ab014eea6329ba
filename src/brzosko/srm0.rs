//! SRM0 action neurons with escape noise (description §3.2), in the per-neuron form the
//! original's per-synapse states sum to: two PSP states D (τ_m) and R (τ_s) per neuron, reset
//! (input discarded) in the step after an own spike, a refractory term χ exp(−(t − t̂)/τ_m), and
//! a spike with probability ρ₀ exp((u − θ)/Δu)·dt per step (certain if ≥ 1).

use crate::config::brzosko::Srm0Config;

pub struct Srm0 {
    pub d: Vec<f64>,
    pub r: Vec<f64>,
    /// Membrane potential of the last step (mV).
    pub u: Vec<f64>,
    /// Time of the last own spike on the run clock (ms).
    pub last_spike: Vec<f64>,
    /// Spiked in the last step.
    pub spiked: Vec<bool>,
    tau_m: f64,
    tau_s: f64,
    scale: f64,
    chi: f64,
    rho0: f64,
    theta: f64,
    delta_u: f64,
    reset_last: f64,
}

impl Srm0 {
    pub fn new(c: &Srm0Config, dt_ms: f64) -> Self {
        let n = c.n;
        Self {
            d: vec![0.0; n],
            r: vec![0.0; n],
            u: vec![0.0; n],
            last_spike: vec![c.last_spike_at_reset_ms; n],
            spiked: vec![false; n],
            tau_m: c.tau_m_ms / dt_ms,
            tau_s: c.tau_s_ms / dt_ms,
            scale: c.eps0_mv_ms,
            chi: c.chi_mv,
            rho0: c.rho0_hz * 1e-3 * dt_ms,
            theta: c.theta_mv,
            delta_u: c.delta_u_mv,
            reset_last: c.last_spike_at_reset_ms,
        }
    }

    /// Trial reset: PSPs, spikes and refractoriness cleared.
    pub fn reset(&mut self) {
        self.d.fill(0.0);
        self.r.fill(0.0);
        self.u.fill(0.0);
        self.spiked.fill(false);
        self.last_spike.fill(self.reset_last);
    }

    /// One step at run clock `clock` (ms) with summed input `input[j]` (discarded for a neuron
    /// that spiked in the last step) and one draw per neuron; writes the spiking neurons.
    pub fn step(&mut self, clock: f64, input: &[f64], draws: &[f64], out: &mut Vec<usize>) {
        out.clear();
        let denom = self.tau_m - self.tau_s;
        for j in 0..self.d.len() {
            if self.spiked[j] {
                self.d[j] = 0.0;
                self.r[j] = 0.0;
            } else {
                let (d, r, i) = (self.d[j], self.r[j], input[j]);
                self.d[j] = d + (-d) / self.tau_m + i;
                self.r[j] = r + (-r) / self.tau_s + i;
            }
            let u = self.scale * (self.d[j] - self.r[j]) / denom
                + self.chi * ((-clock + self.last_spike[j]) / self.tau_m).exp();
            self.u[j] = u;
            let rho = self.rho0 * ((u - self.theta) / self.delta_u).exp();
            let spike = draws[j] <= rho;
            self.spiked[j] = spike;
            if spike {
                self.last_spike[j] = clock;
                out.push(j);
            }
        }
    }
}
