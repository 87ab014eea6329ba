//! What the synapses show without changing what they learn: sizes, traces, weights, tags and
//! dopamine at a time, for the agent's read-out, the recorders, the synapse monitors and the
//! trace lab. The updates (spikes, dopamine, flushes) are in the parent file.

use super::{Matrices, PlasticSynapses, StdpParams};
use crate::config::spiking::DopamineMode;
use crate::spiking::plasticity::Component;

impl PlasticSynapses {
    pub fn params(&self) -> &StdpParams {
        &self.rule
    }

    pub fn n_pre(&self) -> usize {
        self.n_pre
    }

    pub fn n_post(&self) -> usize {
        self.n_post
    }

    /// Keep the post traces y even when no LTD term needs them (for observers).
    pub fn keep_post_trace(&mut self, keep: bool) {
        self.keep_post = keep;
    }

    /// The pre trace x_j at t.
    pub fn pre_trace(&self, j: usize, t_ms: f64) -> f64 {
        self.pre.value(j, t_ms)
    }

    /// The post trace y_i at t (kept with LTD or [`Self::keep_post_trace`]).
    pub fn post_trace(&self, i: usize, t_ms: f64) -> f64 {
        self.post.value(i, t_ms)
    }

    /// The weights as stored, row-major N_AC × N_PC (a copy: the storage is PC-major): exact
    /// after [`Self::flush`] (always exact in pulse mode).
    pub fn weights(&self) -> Vec<f64> {
        let (n_post, n_pre) = (self.n_post, self.n_pre);
        let mut w = self.w.clone();
        if self.log.has_pending_pulse() {
            let mut tag = self.tag.clone();
            self.log.replay_into(&mut Matrices { tag: &mut tag, ld: self.ld, w: Some(&mut w), n_post });
        }
        let mut out = vec![0.0; n_post * n_pre];
        for j in 0..n_pre {
            for i in 0..n_post {
                out[i * n_pre + j] = w[j * n_post + i];
            }
        }
        out
    }

    /// Sum the component matrices of `raw` (unpadded, `K · n_post × n_pre`, scaled) into the tags
    /// c at t, in place in its first `n_post × n_pre` values.
    fn combine(&self, t_ms: f64, raw: &mut Vec<f64>) {
        let size = self.n_post * self.n_pre;
        let comps = self.comps.as_slice();
        if comps.len() == 1 {
            let f = comps[0].factor(t_ms, self.tag_t0_ms);
            raw.iter_mut().for_each(|c| *c *= f);
            return;
        }
        let coef: Vec<f64> = comps.iter().map(|c| c.amp * c.factor(t_ms, self.tag_t0_ms)).collect();
        for idx in 0..size {
            let mut v = 0.0;
            for (m, k) in coef.iter().enumerate() {
                v += k * raw[m * size + idx];
            }
            raw[idx] = v;
        }
        raw.truncate(size);
    }

    /// The scaled tags of every component, unpadded, with the deferred post spikes replayed.
    fn raw_tags_into(&self, out: &mut Vec<f64>) {
        let n = self.n_pre;
        out.clear();
        for row in self.tag.chunks_exact(self.ld) {
            out.extend_from_slice(&row[..n]);
        }
        self.log.replay_into(&mut Matrices { tag: out.as_mut_slice(), ld: n, w: None, n_post: self.n_post });
    }

    /// The tags c_ij at time t, row-major N_AC × N_PC, written into `out`. Reads only: the
    /// stored tags keep their reference time (and the deferred post spikes stay deferred), so
    /// observing them changes nothing, not even the rounding of what the agent learns from.
    pub fn tags_at_into(&self, t_ms: f64, out: &mut Vec<f64>) {
        self.raw_tags_into(out);
        self.combine(t_ms, out);
    }

    /// `Σ_ij Σ_{n ≥ 0} c_ij(t + n T)`: what the tags as they stand would hand out over their
    /// lifetime to dopamine pulses every `period_ms` from t on, with no new pairing and no clear —
    /// the credit a pairing delivers, for kernels that deliver it later than at once (rise–decay).
    /// Closed form per component, `amp_m Σ ĉ_m e^{−(t − t_0)/τ_m} / (1 − e^{−T/τ_m})`; a component
    /// that does not decay (τ_c = 0: tags cleared at each bump phase) meets one pulse. Reads only.
    pub fn lifetime_tag_sum(&self, t_ms: f64, period_ms: f64) -> f64 {
        self.per_component(t_ms, |c, raw| {
            let pulses = if c.inv_tau > 0.0 { -1.0 / (-period_ms * c.inv_tau).exp_m1() } else { 1.0 };
            pulses * raw.iter().sum::<f64>()
        })
        .iter()
        .sum()
    }

    /// For each kernel component m: `amp_m e^{−(t − t_0)/τ_m} · f(c_m, ĉ^{(m)})`, with ĉ^{(m)} the
    /// component's scaled tags (row-major N_AC × N_PC, deferred post spikes replayed).
    fn per_component(&self, t_ms: f64, f: impl Fn(&Component, &[f64]) -> f64) -> Vec<f64> {
        let mut raw = Vec::new();
        self.raw_tags_into(&mut raw);
        let size = self.n_post * self.n_pre;
        self.comps
            .as_slice()
            .iter()
            .enumerate()
            .map(|(m, c)| c.amp * c.factor(t_ms, self.tag_t0_ms) * f(c, &raw[m * size..(m + 1) * size]))
            .collect()
    }

    /// Each component's contribution `amp_m ĉ^{(m)}_ij e^{−(t − t_0)/τ_m}` to the tag c_ij at
    /// t (their sum is c_ij; [`crate::spiking::plasticity::TagKernel::precursor`] reads e from them). Reads only.
    pub fn tag_components_at(&self, i: usize, j: usize, t_ms: f64) -> Vec<f64> {
        self.per_component(t_ms, |_, raw| raw[i * self.n_pre + j])
    }

    /// The tags c_ij at time t (rescales the stored tags to t; tests and tools).
    pub fn tags_at(&mut self, t_ms: f64) -> &[f64] {
        self.rebase_tags(t_ms);
        let mut view = std::mem::take(&mut self.view);
        view.clear();
        for row in self.tag.chunks_exact(self.ld) {
            view.extend_from_slice(&row[..self.n_pre]);
        }
        // At the reference time every factor is 1.
        self.combine(self.tag_t0_ms, &mut view);
        self.view = view;
        &self.view
    }

    /// D(t) of the decaying mode.
    pub fn dopamine_at(&self, t_ms: f64) -> f64 {
        self.d.at(t_ms, self.rule.tau_d_ms)
    }

    /// The weights at t as [`Self::weights`] gives them after a flush at t, without flushing
    /// (reads only: a copy is flushed). For observers such as the trace lab.
    pub fn weights_at(&self, t_ms: f64) -> Vec<f64> {
        if self.rule.dopamine == DopamineMode::Decaying {
            let mut copy = self.clone();
            copy.flush(t_ms);
            copy.weights()
        } else {
            self.weights()
        }
    }
}
