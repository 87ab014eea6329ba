//! [`PlasticSynapses`]: the rule of [`super::rule`] applied to N_AC × N_PC matrices, event by
//! event and exact between events (docs/model.md §4: nothing is decayed per dt).
//!
//! Every exponentially decaying quantity is stored relative to a common reference time t_0 of
//! its own (an [`ExpTrace`]'s `scaled` values, the tag matrices): `c_ij(t) = ĉ_ij e^{−(t − t_0)/τ}`
//! per kernel component, so a whole row of tags is brought up to date by one scalar and an
//! increment at time t is added as `Δ · e^{(t − t_0)/τ}`. When that factor grows large the
//! reference is moved to the present ([`REBASE_EXPONENT`]), an O(n) pass that happens about
//! once per τ·REBASE_EXPONENT of simulated time. A post spike therefore costs one multiply-add
//! over its row, a pre spike (with LTD) one over its column, a dopamine pulse one pass over the
//! matrix (per component). In pulse mode without LTD these are deferred per block of place
//! cells (`plasticity/deferred.rs`, where the "same operations, same order" invariant lives).
//!
//! The decaying-dopamine variant is exact too: with `G(t) = ∫ D(s) e^{−(s − t_0)/τ} ds` since
//! the last flush (per component; closed form between events), the effective weight is
//! `w̃_ij + η_s Σ_m amp_m G_m ĉ_ij^{(m)}`; a tag increment Δĉ at time t also subtracts
//! `η_s amp G(t) Δĉ` from w̃ so that it earns dopamine only from then on, and
//! [`PlasticSynapses::flush`] folds G into w̃ at phase boundaries.
//!
//! This file holds the updates; what the synapses show without changing (weights, tags, traces
//! and dopamine at a time) is in `synapses/observe.rs`.

use super::deferred::{Deferred, Matrices, PRE};
use super::rule::{Components, Dopamine, ExpTrace, StdpParams, MAX_COMPONENTS, REBASE_EXPONENT};
use super::simd::{axpy, axpy_transposed, tag_stride};
use crate::config::spiking::DopamineMode;
use crate::spiking::lif::State;

mod observe;

/// Synapse operations performed on the stored state, counted where they are done (eager or
/// replayed; not the replays on copies that views such as [`PlasticSynapses::weights`] make).
/// The bench reports them.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SynapseOps {
    /// Tag increments c_ij += … (STDP on post spikes, and on pre spikes with LTD), per component.
    pub tag_updates: u64,
    /// Weight changes w_ij += η_s δ c_ij by dopamine, per component.
    pub weight_updates: u64,
}

/// N_AC × N_PC weights and tags with their traces. The tags are row-major (a post spike updates
/// one contiguous row), one matrix per kernel component stacked (row `m · n_post + i`); the
/// weights PC-major, `w[j · n_post + i]` (the delivery of a spike of place cell j reads one
/// contiguous row); a dopamine pulse walks both in cache-sized tiles.
#[derive(Debug, Clone)]
pub struct PlasticSynapses {
    rule: StdpParams,
    comps: Components,
    n_post: usize,
    n_pre: usize,
    /// Weights w_ij at `w[j · n_post + i]` (rate-model units; w̃ in the decaying-dopamine mode,
    /// see the module doc).
    w: Vec<f64>,
    /// Row stride of `tag` ([`tag_stride`]; the padding stays 0).
    ld: usize,
    /// Scaled tags ĉ^{(m)}_ij at `tag[(m · n_post + i) · ld + j]`: `c_ij(t) = Σ_m amp_m ĉ^{(m)}_ij
    /// e^{−(t − tag_t0)/τ_m}`, up to date except for the logged post spikes.
    tag: Vec<f64>,
    tag_t0_ms: f64,
    pre: ExpTrace,
    post: ExpTrace,
    /// Keep the post trace even without LTD (observers: the trace lab records y).
    keep_post: bool,
    log: Deferred,
    /// Row-major, unpadded tags for [`Self::tags_at`].
    view: Vec<f64>,
    /// Learning rate η_s of the dopamine update (set by the agent from κ).
    pub eta_s: f64,
    /// Operations performed so far.
    pub ops: SynapseOps,
    /// Decaying dopamine D(t).
    d: Dopamine,
    /// G_m(t) since the last flush, and the time they were brought up to.
    g: [f64; MAX_COMPONENTS],
    g_t_ms: f64,
}

impl PlasticSynapses {
    pub fn new(rule: StdpParams, n_post: usize, n_pre: usize) -> Self {
        let comps = rule.components();
        let ld = tag_stride(n_pre);
        let rows = comps.len() * n_post;
        Self {
            pre: ExpTrace::new(n_pre, rule.tau_plus_ms),
            post: ExpTrace::new(n_post, rule.tau_minus_ms),
            keep_post: false,
            log: Deferred::new(rule.deferrable(), n_post, n_pre, rows),
            rule,
            comps,
            n_post,
            n_pre,
            w: vec![0.0; n_post * n_pre],
            ld,
            tag: vec![0.0; rows * ld],
            tag_t0_ms: 0.0,
            view: Vec::new(),
            eta_s: 0.0,
            ops: SynapseOps::default(),
            d: Dopamine::default(),
            g: [0.0; MAX_COMPONENTS],
            g_t_ms: 0.0,
        }
    }

    /// Rows of component m in `tag`.
    #[inline]
    fn rows(&self, m: usize) -> std::ops::Range<usize> {
        m * self.n_post * self.ld..(m + 1) * self.n_post * self.ld
    }

    /// Replace the weights (rate-model units, row-major N_AC × N_PC).
    pub fn set_weights(&mut self, t_ms: f64, w: &[f64]) {
        let (n_post, n_pre) = (self.n_post, self.n_pre);
        assert_eq!(w.len(), n_post * n_pre, "weights: {} values for {n_post} × {n_pre}", w.len());
        self.flush(t_ms);
        self.sync();
        for i in 0..n_post {
            for j in 0..n_pre {
                self.w[j * n_post + i] = w[i * n_pre + j];
            }
        }
    }

    #[inline(always)]
    fn sync_block_impl(&mut self, b: usize) {
        let mut m = Matrices { tag: &mut self.tag, ld: self.ld, w: Some(&mut self.w), n_post: self.n_post };
        let (tags, weights) = self.log.sync_block(b, &mut m, &self.pre.scaled);
        self.ops.tag_updates += tags;
        self.ops.weight_updates += weights;
    }

    /// Bring block b up to date with the log.
    fn sync_block(&mut self, b: usize) {
        dispatch_avx2!(self.sync_block_avx2(b), self.sync_block_impl(b))
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn sync_block_avx2(&mut self, b: usize) {
        self.sync_block_impl(b);
    }

    /// Apply everything deferred and empty the log. Changes no value, only when the deferred
    /// operations run. [`network::frozen_evaluation`](crate::spiking::network::frozen_evaluation)
    /// needs it.
    pub fn sync(&mut self) {
        if self.log.is_empty() {
            return;
        }
        for b in 0..self.log.blocks() {
            self.sync_block(b);
        }
        self.log.clear();
    }

    /// Nothing is deferred: every weight and tag is stored up to date.
    pub fn is_synced(&self) -> bool {
        self.log.is_empty()
    }

    #[inline(always)]
    fn log(&mut self, code: u32, v: f64) {
        if self.log.is_full() {
            self.sync();
        }
        self.log.push(code, v);
    }

    /// `w += k ĉ^{(m)}` over the whole matrix: logged when deferring, else at once.
    fn dense_axpy(&mut self, m: usize, k: f64) {
        if self.log.on {
            if self.log.is_full() {
                self.sync();
            }
            self.log.push_pulse(m, k);
        } else {
            let rows = self.rows(m);
            axpy_transposed(k, &self.tag[rows], &mut self.w, self.n_post, self.ld, 0, self.n_pre);
            self.ops.weight_updates += (self.n_post * self.n_pre) as u64;
        }
    }

    /// Bring the stored tags to time t (and G into the weights), so that `ĉ = c(t)`.
    fn rebase_tags(&mut self, t_ms: f64) {
        self.flush(t_ms);
        self.sync();
        for (m, c) in self.comps.as_slice().iter().enumerate() {
            let f = c.factor(t_ms, self.tag_t0_ms);
            if f != 1.0 {
                let rows = m * self.n_post * self.ld..(m + 1) * self.n_post * self.ld;
                self.tag[rows].iter_mut().for_each(|c| *c *= f);
            }
        }
        self.tag_t0_ms = t_ms;
    }

    #[inline]
    fn check_rebase(&mut self, t_ms: f64) {
        if (t_ms - self.tag_t0_ms) * self.comps.max_inv_tau() > REBASE_EXPONENT {
            self.rebase_tags(t_ms);
        }
    }

    /// Clear all tags (direct reward, start of a trial). In the decaying mode the dopamine still
    /// in the synapse first acts on the tags as if they stayed frozen, `w += η_s D c τ_dc`, and D
    /// is then zero: the reward that ends a trial reaches the weights before the tags go.
    pub fn clear_tags(&mut self, t_ms: f64) {
        if self.rule.dopamine == DopamineMode::Decaying {
            self.flush(t_ms);
            let d = self.d.at(t_ms, self.rule.tau_d_ms);
            for m in 0..self.comps.len() {
                let c = self.comps.as_slice()[m];
                let k = self.eta_s * d * self.rule.tau_dc_of(&c) * c.factor(t_ms, self.tag_t0_ms) * c.amp;
                if k != 0.0 {
                    self.dense_axpy(m, k);
                }
            }
            self.clip_weights();
            self.d.clear(t_ms);
        }
        self.sync();
        self.tag.iter_mut().for_each(|c| *c = 0.0);
        self.tag_t0_ms = t_ms;
    }

    /// Restart the post traces (y = 0) at time t: the agent does this at the start of each
    /// generalisation phase, so that LTD pairs place-cell spikes only with action-cell spikes
    /// of the phase in which tags may change, not with the evaluation phase's baseline firing.
    pub fn restart_post_trace(&mut self, t_ms: f64) {
        self.post.restart(t_ms);
    }

    /// A spike of place cell j at time t: pre trace, and the LTD tag term when `plastic` and
    /// A_- > 0.
    #[inline(always)]
    pub fn on_pre_spike(&mut self, j: usize, t_ms: f64, plastic: bool) {
        if self.rule.weight_bounds.is_some() && self.rule.dopamine == DopamineMode::Decaying {
            // Bounded weights are updated (and clipped) at each pre spike, as NEST does.
            self.flush(t_ms);
        }
        if plastic && self.rule.a_minus != 0.0 {
            self.check_rebase(t_ms);
            let kw = self.dopamine_correction(t_ms);
            let (n_post, ld, comps) = (self.n_post, self.ld, self.comps);
            self.ops.tag_updates += (comps.len() * n_post) as u64;
            for (m, c) in comps.as_slice().iter().enumerate() {
                let s = self.rule.depress_scale(c, &self.post, t_ms, self.tag_t0_ms);
                let k = kw.map_or(0.0, |kw| kw[m]);
                for i in 0..n_post {
                    let dc = s * self.post.scaled[i];
                    self.tag[(m * n_post + i) * ld + j] += dc;
                    if k != 0.0 {
                        self.w[j * n_post + i] -= k * dc;
                    }
                }
            }
        }
        if self.log.on {
            if self.pre.needs_rebase(t_ms) {
                // The spike rescales every pre trace: apply the log with the old ones first.
                self.sync();
                self.pre.spike(j, t_ms);
                self.log.set_pre(&self.pre.scaled);
            } else {
                // ExpTrace::spike's increment, logged so the replay rebuilds x_j.
                // (Logged first: a full log is applied with the traces it saw.)
                let inc = self.pre.increment(t_ms);
                self.log(PRE | j as u32, inc);
                self.pre.scaled[j] += inc;
            }
        } else {
            self.pre.spike(j, t_ms);
        }
    }

    /// A spike of action cell i at time t: `c_ij += A_+ x_j(t)` for every j when `plastic`
    /// (one row per component, or log entries when deferred), then the post trace.
    #[inline(always)]
    pub fn on_post_spike(&mut self, i: usize, t_ms: f64, plastic: bool) {
        if plastic {
            self.check_rebase(t_ms);
            let kw = self.dopamine_correction(t_ms);
            let (n_post, n_pre, ld, comps) = (self.n_post, self.n_pre, self.ld, self.comps);
            for (m, c) in comps.as_slice().iter().enumerate() {
                let s = self.rule.facilitate_scale(c, &self.pre, t_ms, self.tag_t0_ms);
                let r = m * n_post + i;
                if self.log.on {
                    debug_assert!(kw.is_none());
                    self.log(r as u32, s);
                } else {
                    axpy(s, &self.pre.scaled, &mut self.tag[r * ld..r * ld + n_pre]);
                    self.ops.tag_updates += n_pre as u64;
                    if let Some(kw) = kw {
                        if kw[m] != 0.0 {
                            for (j, x) in self.pre.scaled.iter().enumerate() {
                                self.w[j * n_post + i] -= kw[m] * s * x;
                            }
                        }
                    }
                }
            }
        }
        // The post trace y only serves the LTD term: kept only when A_- > 0 (or asked for).
        // (A_- < 0: the anti-causal control, potentiation for post-before-pre pairs.)
        if self.rule.a_minus != 0.0 || self.keep_post {
            self.post.spike(i, t_ms);
        }
    }

    /// Add the current of a spike of place cell j at time t to the synaptic currents of the
    /// action cells: `I_i += psp_mv_per_weight · w_ij`.
    #[inline(always)]
    pub fn deliver(&mut self, j: usize, t_ms: f64, psp_mv_per_weight: f64, i_syn: &mut [State]) {
        let kw = self.dopamine_correction(t_ms);
        if let Some(b) = self.log.weights_stale(j) {
            self.sync_block(b);
        }
        match kw {
            None => self.deliver_frozen(j, psp_mv_per_weight, 0.0, i_syn),
            Some(kw) => self.deliver_corrected(j, psp_mv_per_weight, &kw, i_syn),
        }
    }

    /// [`Self::deliver`] without touching any state, with the weights as they were at the last
    /// event (`kw` = η_s G of that time, for a one-component kernel; 0 right after a flush).
    /// Used by map evaluations.
    #[inline(always)]
    pub fn deliver_frozen(&self, j: usize, psp_mv_per_weight: f64, kw: f64, i_syn: &mut [State]) {
        debug_assert!(self.log.weights_current(j), "weights of {j} not up to date");
        let n = self.n_post;
        let w = &self.w[j * n..(j + 1) * n];
        if kw == 0.0 {
            for (cur, &w) in i_syn.iter_mut().zip(w) {
                *cur += (psp_mv_per_weight * w) as State;
            }
        } else {
            debug_assert_eq!(self.comps.len(), 1);
            let mut kws = [0.0; MAX_COMPONENTS];
            kws[0] = kw;
            self.deliver_corrected(j, psp_mv_per_weight, &kws, i_syn);
        }
    }

    /// Delivery with the effective weights `w̃ + Σ_m kw_m ĉ^{(m)}` (decaying mode only, where
    /// nothing is deferred).
    #[inline(always)]
    fn deliver_corrected(&self, j: usize, psp_mv_per_weight: f64, kw: &[f64; MAX_COMPONENTS], i_syn: &mut [State]) {
        let (n, ld, k) = (self.n_post, self.ld, self.comps.len());
        let w = &self.w[j * n..(j + 1) * n];
        for (i, (cur, &w)) in i_syn.iter_mut().zip(w).enumerate() {
            let mut we = w + kw[0] * self.tag[i * ld + j];
            for (m, kw) in kw.iter().enumerate().take(k).skip(1) {
                we += kw * self.tag[(m * n + i) * ld + j];
            }
            *cur += (psp_mv_per_weight * we) as State;
        }
    }

    /// η_s amp_m G_m(t) brought up to t (decaying mode; `None` in pulse mode or while no
    /// dopamine acts).
    #[inline]
    fn dopamine_correction(&mut self, t_ms: f64) -> Option<[f64; MAX_COMPONENTS]> {
        if self.rule.dopamine_idle(&self.d) && self.g.iter().all(|&g| g == 0.0) {
            return None;
        }
        self.advance_g(t_ms);
        let mut kw = [0.0; MAX_COMPONENTS];
        for (m, c) in self.comps.as_slice().iter().enumerate() {
            kw[m] = self.eta_s * self.g[m] * c.amp;
        }
        Some(kw)
    }

    /// `G_m += ∫_{g_t}^{t} D(s) e^{−(s − tag_t0)/τ_m} ds`, in closed form.
    fn advance_g(&mut self, t_ms: f64) {
        for (m, c) in self.comps.as_slice().iter().enumerate() {
            self.g[m] += self.rule.dopamine_integral(&self.d, c, self.g_t_ms, t_ms, self.tag_t0_ms);
        }
        self.g_t_ms = self.g_t_ms.max(t_ms);
    }

    /// Fold the dopamine received since the last flush into the stored weights (decaying mode).
    pub fn flush(&mut self, t_ms: f64) {
        if self.rule.dopamine == DopamineMode::Decaying {
            self.advance_g(t_ms);
            for m in 0..self.comps.len() {
                let k = self.eta_s * self.g[m] * self.comps.as_slice()[m].amp;
                if k != 0.0 {
                    self.dense_axpy(m, k);
                }
            }
            self.clip_weights();
            self.g = [0.0; MAX_COMPONENTS];
            self.g_t_ms = t_ms;
        }
    }

    /// Weights into `[w_min, w_max]` (only with bounds, where nothing is deferred).
    fn clip_weights(&mut self) {
        if self.rule.weight_bounds.is_some() {
            debug_assert!(!self.log.on);
            let rule = &self.rule;
            self.w.iter_mut().for_each(|w| *w = rule.clip(*w));
        }
    }

    /// Dopamine for the reward-prediction error δ̂ at time t: a pulse `w += η_s δ̂ c(t)`, or in
    /// the decaying mode `D += δ̂` (acting from t on).
    pub fn dopamine(&mut self, t_ms: f64, delta: f64) {
        match self.rule.dopamine {
            DopamineMode::Pulse => {
                for m in 0..self.comps.len() {
                    let c = self.comps.as_slice()[m];
                    let k = self.eta_s * delta * c.factor(t_ms, self.tag_t0_ms) * c.amp;
                    self.dense_axpy(m, k);
                }
                self.clip_weights();
            }
            DopamineMode::Decaying => {
                if self.rule.weight_bounds.is_some() {
                    self.flush(t_ms);
                }
                self.advance_g(t_ms);
                self.d.add(t_ms, delta, self.rule.tau_d_ms);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spiking::plasticity::TagKernel;

    fn params(tau_c_ms: f64, dopamine: DopamineMode) -> StdpParams {
        StdpParams::for_tests(tau_c_ms, 0.5, dopamine)
    }

    /// Closed-form tags and traces equal a per-dt reference that decays every quantity each step.
    #[test]
    fn closed_form_equals_per_dt_reference() {
        let (n_post, n_pre, dt) = (3, 4, 0.1);
        let p = params(300.0, DopamineMode::Pulse);
        let mut syn = PlasticSynapses::new(p.clone(), n_post, n_pre);
        let (mut x, mut y, mut c) = (vec![0.0; n_pre], vec![0.0; n_post], vec![0.0; n_post * n_pre]);
        let steps = 200_000; // 20 s: crosses trace rebases.
        for k in 1..=steps {
            let t = k as f64 * dt;
            for v in x.iter_mut() {
                *v *= (-dt / p.tau_plus_ms).exp();
            }
            for v in y.iter_mut() {
                *v *= (-dt / p.tau_minus_ms).exp();
            }
            for v in c.iter_mut() {
                *v *= (-dt / p.tau_c_ms).exp();
            }
            if k % 37 == 0 {
                let j = (k / 37) % n_pre;
                for i in 0..n_post {
                    c[i * n_pre + j] -= p.a_minus * y[i];
                }
                x[j] += 1.0;
                syn.on_pre_spike(j, t, true);
            }
            if k % 53 == 0 {
                let i = (k / 53) % n_post;
                for j in 0..n_pre {
                    c[i * n_pre + j] += p.a_plus * x[j];
                }
                y[i] += 1.0;
                syn.on_post_spike(i, t, true);
            }
        }
        let t = steps as f64 * dt;
        let tags = syn.tags_at(t).to_vec();
        for (a, b) in tags.iter().zip(&c) {
            assert!((a - b).abs() < 1e-9 * (1.0 + b.abs()), "{a} vs {b}");
        }
    }

    /// The decaying dopamine integrates `η_s D(t) c(t)` exactly: against a fine per-dt sum.
    #[test]
    fn decaying_dopamine_integrates_d_times_c() {
        let p = params(500.0, DopamineMode::Decaying);
        let mut syn = PlasticSynapses::new(p.clone(), 1, 1);
        syn.eta_s = 0.01;
        let dt = 0.01;
        let (mut x, mut c, mut d, mut w) = (0.0, 0.0, 0.0, 0.0);
        let steps = 100_000;
        for k in 1..=steps {
            let t = k as f64 * dt;
            w += syn.eta_s * d * c * dt;
            x *= (-dt / p.tau_plus_ms).exp();
            c *= (-dt / p.tau_c_ms).exp();
            d *= (-dt / p.tau_d_ms).exp();
            if k % 1000 == 0 {
                x += 1.0;
                syn.on_pre_spike(0, t, false);
            }
            if k % 1300 == 0 {
                c += p.a_plus * x;
                syn.on_post_spike(0, t, true);
            }
            if k % 7000 == 0 {
                d += 1.0;
                syn.dopamine(t, 1.0);
            }
        }
        syn.flush(steps as f64 * dt);
        let got = syn.weights()[0];
        assert!((got - w).abs() < 2e-3 * w.abs(), "{got} vs {w}");
    }

    #[test]
    fn pulse_moves_weights_by_eta_delta_tag() {
        let p = params(500.0, DopamineMode::Pulse);
        let mut syn = PlasticSynapses::new(p, 2, 2);
        syn.eta_s = 0.5;
        syn.on_pre_spike(1, 1.0, false);
        syn.on_post_spike(0, 2.0, true);
        let c = syn.tags_at(10.0).to_vec();
        syn.dopamine(10.0, 2.0);
        for (w, c) in syn.weights().iter().zip(&c) {
            assert!((w - c).abs() < 1e-12);
        }
        assert!(c[1] > 0.0 && c[0] == 0.0 && c[2] == 0.0);
    }

    /// The rise–decay kernel (two components) against an exact per-dt propagation of e and c
    /// (`e ← a_r e`, `c ← a_c c + k (a_c − a_r) e`), with LTP, LTD and rebases.
    #[test]
    fn rise_decay_equals_per_dt_reference() {
        let (n_post, n_pre, dt) = (3, 4, 0.1);
        let mut p = params(300.0, DopamineMode::Pulse);
        p.kernel = TagKernel::RiseDecay { tau_rise_ms: 90.0 };
        let mut syn = PlasticSynapses::new(p.clone(), n_post, n_pre);
        let (tc, tr) = (300.0f64, 90.0f64);
        let (a_c, a_r, k) = ((-dt / tc).exp(), (-dt / tr).exp(), tc / (tc - tr));
        let (mut x, mut y) = (vec![0.0; n_pre], vec![0.0; n_post]);
        let (mut e, mut c) = (vec![0.0; n_post * n_pre], vec![0.0; n_post * n_pre]);
        let steps = 120_000; // 12 s: crosses tag rebases (τ_rise · 100 = 9 s).
        for step in 1..=steps {
            let t = step as f64 * dt;
            x.iter_mut().for_each(|v| *v *= (-dt / p.tau_plus_ms).exp());
            y.iter_mut().for_each(|v| *v *= (-dt / p.tau_minus_ms).exp());
            for (c, e) in c.iter_mut().zip(e.iter_mut()) {
                *c = a_c * *c + k * (a_c - a_r) * *e;
                *e *= a_r;
            }
            if step % 37 == 0 {
                let j = (step / 37) % n_pre;
                for i in 0..n_post {
                    e[i * n_pre + j] -= p.a_minus * y[i];
                }
                x[j] += 1.0;
                syn.on_pre_spike(j, t, true);
            }
            if step % 53 == 0 {
                let i = (step / 53) % n_post;
                for j in 0..n_pre {
                    e[i * n_pre + j] += p.a_plus * x[j];
                }
                y[i] += 1.0;
                syn.on_post_spike(i, t, true);
            }
        }
        let t = steps as f64 * dt;
        let mut tags = Vec::new();
        syn.tags_at_into(t, &mut tags);
        let scale = c.iter().map(|v| v.abs()).fold(0.0, f64::max);
        assert!(scale > 0.1);
        for (a, b) in tags.iter().zip(&c) {
            assert!((a - b).abs() < 1e-9 * scale, "{a} vs {b}");
        }
        for (n, want) in e.iter().enumerate() {
            let parts = syn.tag_components_at(n / n_pre, n % n_pre, t);
            let got = p.kernel.precursor(&parts, tc).unwrap();
            assert!((got - want).abs() < 1e-9 * scale, "e: {got} vs {want}");
        }
    }

    /// Deferred (pulse mode without LTD) and eager updates give the same bits for both kernels:
    /// the eager engine is forced by weight bounds too wide to act.
    #[test]
    fn deferred_equals_eager_for_every_kernel() {
        use rand::{Rng, SeedableRng};
        for kernel in [TagKernel::Exponential, TagKernel::RiseDecay { tau_rise_ms: 15.0 }] {
            let mut p = params(40.0, DopamineMode::Pulse);
            p.a_minus = 0.0;
            p.kernel = kernel;
            let mut eager_p = p.clone();
            eager_p.weight_bounds = Some([-1e300, 1e300]);
            let (n_post, n_pre) = (5, 23);
            let mut lazy = PlasticSynapses::new(p, n_post, n_pre);
            let mut eager = PlasticSynapses::new(eager_p, n_post, n_pre);
            assert!(lazy.log.on && !eager.log.on);
            lazy.eta_s = 0.3;
            eager.eta_s = 0.3;
            let (mut c1, mut c2) = (vec![0.0 as State; n_post], vec![0.0 as State; n_post]);
            let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(3);
            let mut t = 0.0;
            for _ in 0..200_000 {
                t += 0.1;
                match rng.gen_range(0..100) {
                    0..=39 => {
                        let j = rng.gen_range(0..n_pre);
                        for (s, c) in [(&mut lazy, &mut c1), (&mut eager, &mut c2)] {
                            s.on_pre_spike(j, t, true);
                            s.deliver(j, t, 0.7, c);
                        }
                    }
                    40..=79 => {
                        let i = rng.gen_range(0..n_post);
                        lazy.on_post_spike(i, t, true);
                        eager.on_post_spike(i, t, true);
                    }
                    80..=97 => {}
                    _ => {
                        let d = rng.gen_range(-1.0..1.0);
                        lazy.dopamine(t, d);
                        eager.dopamine(t, d);
                    }
                }
            }
            let same = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(a, b)| a.to_bits() == b.to_bits());
            assert!(same(&lazy.weights(), &eager.weights()), "{kernel:?}: weights");
            let (mut ta, mut tb) = (Vec::new(), Vec::new());
            lazy.tags_at_into(t, &mut ta);
            eager.tags_at_into(t, &mut tb);
            assert!(same(&ta, &tb), "{kernel:?}: tags");
            assert!(c1.iter().zip(&c2).all(|(a, b)| a.to_bits() == b.to_bits()), "{kernel:?}: currents");
        }
    }

    /// Decaying dopamine on the rise–decay kernel: `∫ η_s D c dt` against a fine per-dt sum.
    #[test]
    fn decaying_dopamine_on_rise_decay_integrates_d_times_c() {
        let mut p = params(500.0, DopamineMode::Decaying);
        p.kernel = TagKernel::RiseDecay { tau_rise_ms: 150.0 };
        p.a_minus = 0.0;
        let mut syn = PlasticSynapses::new(p.clone(), 1, 1);
        syn.eta_s = 0.01;
        let dt = 0.01;
        let (a_c, a_r, k) = ((-dt / 500.0f64).exp(), (-dt / 150.0f64).exp(), 500.0 / 350.0);
        let (mut x, mut e, mut c, mut d, mut w) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for step in 1..=100_000 {
            let t = step as f64 * dt;
            w += syn.eta_s * d * c * dt;
            x *= (-dt / p.tau_plus_ms).exp();
            c = a_c * c + k * (a_c - a_r) * e;
            e *= a_r;
            d *= (-dt / p.tau_d_ms).exp();
            if step % 1000 == 0 {
                x += 1.0;
                syn.on_pre_spike(0, t, true);
            }
            if step % 1300 == 0 {
                e += p.a_plus * x;
                syn.on_post_spike(0, t, true);
            }
            if step % 7000 == 0 {
                d += 1.0;
                syn.dopamine(t, 1.0);
            }
        }
        syn.flush(100_000.0 * dt);
        let got = syn.weights()[0];
        assert!((got - w).abs() < 2e-3 * w.abs(), "{got} vs {w}");
    }
}
