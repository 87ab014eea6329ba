//! The fixed lateral ring of action neurons (description §3.3): w_jk = w₋/N + w₊ f_jk / S,
//! f_jk = exp(ζ cos(θ_j − θ_k)) off the diagonal, S = Σ_k f_k1 (the code's normalisation, not
//! the paper's w₊f/N). Never plastic, never clipped.

use crate::config::brzosko::BrzoskoConfig;

/// Preferred headings θ_j = 2πj/N, j = 1…N (compass: clockwise from +y).
pub fn headings(n: usize) -> Vec<f64> {
    (1..=n).map(|j| 2.0 * std::f64::consts::PI * j as f64 / n as f64).collect()
}

/// Row-major N × N: entry (j, k) is the weight from neuron k onto neuron j.
pub fn lateral_weights(cfg: &BrzoskoConfig) -> Vec<f64> {
    let n = cfg.action_neurons.n;
    let r = &cfg.ring;
    let th = headings(n);
    let f = |j: usize, k: usize| if j == k { 0.0 } else { (r.zeta * (th[k] - th[j]).cos()).exp() };
    let s: f64 = (0..n).map(|j| f(j, 0)).sum();
    let mut w = vec![0.0; n * n];
    for j in 0..n {
        for k in 0..n {
            w[j * n + k] = r.w_minus / n as f64 + r.w_plus * f(j, k) / s;
        }
    }
    w
}
