//! The rule with two third factors (description §4): a symmetric STDP window W (pre and post
//! traces, τ 10 ms, a coincidence term) feeds a per-synapse eligibility trace e (τ_e, reset each
//! trial); acetylcholine depresses w by η_ACh·W online (no trace); dopamine, at the end of a
//! rewarded trial, sets w = w_start + η_DA·e. Hard bounds after every update.
//!
//! Event-driven where exact: W is non-zero only in the rows of action neurons and the columns
//! of place cells that spiked in the step, so e is brought up to date (closed-form decay
//! (1 − 1/τ_e)^Δn from its last update) and w depressed and clipped only there. The traces of
//! the 121 + 40 cells are per cell (the original keeps a copy per synapse, all equal).

use crate::config::brzosko::BrzoskoPlasticityConfig;

pub struct WindowRule {
    n_post: usize,
    n_pre: usize,
    /// Pre (place-cell) and post (action-neuron) traces after this step's spikes.
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    /// Eligibility, row-major post × pre, as of step `e_step` of each synapse.
    e: Vec<f64>,
    e_step: Vec<u32>,
    /// Row-major post × pre weights.
    pub w: Vec<f64>,
    w_start: Vec<f64>,
    a_pre: f64,
    a_post: f64,
    tau_pre: f64,
    tau_post: f64,
    tau_e: f64,
    e_factor: f64,
    coincidence: f64,
    ach_rate: f64,
    da_rate: f64,
    w_min: f64,
    w_max: f64,
    /// Step of the trial (1-based) of the last update.
    now: u32,
    pre_old: Vec<f64>,
    post_old: Vec<f64>,
}

impl WindowRule {
    pub fn new(c: &BrzoskoPlasticityConfig, n_post: usize, n_pre: usize, dt_ms: f64) -> Self {
        let n = n_post * n_pre;
        let tau_e = c.tau_e_ms / dt_ms;
        Self {
            n_post,
            n_pre,
            x: vec![0.0; n_pre],
            y: vec![0.0; n_post],
            e: vec![0.0; n],
            e_step: vec![0; n],
            w: vec![c.w_init; n],
            w_start: vec![c.w_init; n],
            a_pre: c.a_pre_post,
            a_post: c.a_post_pre,
            tau_pre: c.tau_pre_post_ms / dt_ms,
            tau_post: c.tau_post_pre_ms / dt_ms,
            tau_e,
            e_factor: 1.0 - 1.0 / tau_e,
            coincidence: (c.a_pre_post + c.a_post_pre) / 2.0,
            ach_rate: if c.ach { c.a_ach * c.eta_ach } else { 0.0 },
            da_rate: c.a_da * c.eta_da,
            w_min: c.w_min,
            w_max: c.w_max,
            now: 0,
            pre_old: vec![0.0; n_pre],
            post_old: vec![0.0; n_post],
        }
    }

    /// Trial start: traces and eligibility cleared, the weights remembered for dopamine.
    pub fn begin_trial(&mut self) {
        self.x.fill(0.0);
        self.y.fill(0.0);
        self.e.fill(0.0);
        self.e_step.fill(0);
        self.now = 0;
        self.w_start.copy_from_slice(&self.w);
    }

    /// Replace the weights (a trial started from a recorded state).
    pub fn set_weights(&mut self, w: &[f64]) {
        self.w.copy_from_slice(w);
    }

    fn clip(&self, w: f64) -> f64 {
        if w > self.w_max {
            self.w_max
        } else if w < self.w_min {
            self.w_min
        } else {
            w
        }
    }

    /// Bring e of synapse `s` to step `n − 1`, then add this step's W.
    fn touch(&mut self, s: usize, n: u32, window: f64) {
        let mut e = self.e[s];
        let gap = n - 1 - self.e_step[s];
        if gap > 0 && e != 0.0 {
            e *= self.e_factor.powi(gap as i32);
        }
        self.e[s] = e + (-e) / self.tau_e + window;
        self.e_step[s] = n;
        if self.ach_rate != 0.0 && window != 0.0 {
            self.w[s] = self.clip(self.w[s] - self.ach_rate * window);
        }
    }

    /// Step `n` of the trial (1-based, consecutive) with this step's spikes.
    #[allow(clippy::needless_range_loop)] // rows and columns of one matrix, indexed alike
    pub fn step(&mut self, n: u32, pre: &[usize], post: &[usize], post_spiked: &[bool], pre_spiked: &[bool]) {
        self.now = n;
        for i in 0..self.n_pre {
            let x = self.x[i];
            let old = x + (-x) / self.tau_pre;
            self.pre_old[i] = old;
            self.x[i] = if pre_spiked[i] { old + 1.0 } else { old };
        }
        for j in 0..self.n_post {
            let y = self.y[j];
            let old = y + (-y) / self.tau_post;
            self.post_old[j] = old;
            self.y[j] = if post_spiked[j] { old + 1.0 } else { old };
        }
        // Rows of spiking action neurons (pre-before-post pairs, and coincidences).
        for &j in post {
            for i in 0..self.n_pre {
                let window = if pre_spiked[i] {
                    self.a_pre * self.pre_old[i] + self.a_post * self.post_old[j] + self.coincidence
                } else {
                    self.a_pre * self.x[i]
                };
                self.touch(j * self.n_pre + i, n, window);
            }
        }
        // Columns of spiking place cells onto silent action neurons (post-before-pre pairs).
        for &i in pre {
            for j in 0..self.n_post {
                if !post_spiked[j] {
                    let window = self.a_post * self.y[j];
                    self.touch(j * self.n_pre + i, n, window);
                }
            }
        }
    }

    /// Eligibility of every synapse at the last step.
    pub fn eligibility(&self) -> Vec<f64> {
        (0..self.e.len()).map(|s| self.eligibility_of(s)).collect()
    }

    fn eligibility_of(&self, s: usize) -> f64 {
        let gap = self.now - self.e_step[s];
        if gap > 0 && self.e[s] != 0.0 {
            self.e[s] * self.e_factor.powi(gap as i32)
        } else {
            self.e[s]
        }
    }

    /// End of trial: dopamine onto the trial-start weights if rewarded, clipped.
    pub fn end_trial(&mut self, rewarded: bool) {
        if rewarded {
            for s in 0..self.w.len() {
                let e = self.eligibility_of(s);
                self.w[s] = self.clip(self.w_start[s] + self.da_rate * e);
            }
        }
    }
}
