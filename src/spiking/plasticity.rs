//! PC→AC synapses (SPEC §4): signed weights w_ij, dopamine-gated STDP tags c_ij (the
//! eligibility trace) and the pre/post STDP traces, all event-driven and exact.
//!
//! - Pre trace x_j (τ_+) jumps by 1 at each spike of place cell j; post trace y_i (τ_-) by 1 at
//!   each spike of action cell i.
//! - Tag: on a post spike of i, `c_ij += A_+ · x_j` for every j; optionally, on a pre spike of j,
//!   `c_ij −= A_- · y_i` for every i. Between events `dc/dt = −c/τ_c`.
//! - Dopamine: a pulse `w_ij += η_s · δ̂ · c_ij`, or ([`DopamineMode::Decaying`]) a concentration
//!   `D(t)` decaying with τ_d and `dw_ij/dt = η_s · D(t) · c_ij(t)`.
//!
//! Nothing is decayed per dt. Every exponentially decaying quantity is stored relative to a
//! common reference time t_0 of its own (an [`ExpTrace`]'s `scaled` values, the tag matrix):
//! `c_ij(t) = ĉ_ij · e^{−(t − t_0)/τ_c}`, so a whole row of tags is brought up to date by one
//! scalar and an increment at time t is added as `Δ · e^{(t − t_0)/τ_c}`. When that factor
//! grows large the reference is moved to the present ([`REBASE_EXPONENT`]), an O(n) pass that
//! happens about once per τ·REBASE_EXPONENT of simulated time. A post spike therefore costs one
//! multiply-add over its row, a pre spike (with LTD) one over its column, a dopamine pulse
//! one pass over the matrix. In pulse mode without LTD these are deferred and run per block of
//! place cells, in cache ([`PlasticSynapses`]): the same operations, per synapse in the same
//! order, so bit-identical to running them at once.
//!
//! The decaying-dopamine variant is exact too: with `G(t) = ∫ D(s) e^{−(s − t_0)/τ_c} ds` since
//! the last flush (closed form between events), the effective weight is `w̃_ij + η_s G ĉ_ij`;
//! a tag increment Δĉ at time t also subtracts `η_s G(t) Δĉ` from w̃ so that it earns dopamine
//! only from then on, and [`PlasticSynapses::flush`] folds G into w̃ at phase boundaries.

use super::lif::State;
use crate::config::spiking::DopamineMode;

/// When `(t − t_0)/τ` exceeds this, a stored quantity is rescaled to the reference time t,
/// keeping e^{±exponent} far inside the f64 range (a numerical guard, not a model parameter).
pub const REBASE_EXPONENT: f64 = 100.0;

/// `y += k · x`, compiled for AVX2 where the CPU has it (no FMA: bit-identical either way).
/// The dense passes of a dopamine pulse or flush.
pub fn axpy(k: f64, x: &[f64], y: &mut [f64]) {
    dispatch_avx2!(axpy_avx2(k, x, y), axpy_impl(k, x, y))
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn axpy_avx2(k: f64, x: &[f64], y: &mut [f64]) {
    axpy_impl(k, x, y);
}

#[inline(always)]
fn axpy_impl(k: f64, x: &[f64], y: &mut [f64]) {
    for (y, x) in y.iter_mut().zip(x) {
        *y += k * x;
    }
}

/// A population's exponentially decaying spike traces, `x_k(t) = scaled_k · e^{−(t − t_0)/τ}`.
#[derive(Debug, Clone)]
pub struct ExpTrace {
    tau_ms: f64,
    t0_ms: f64,
    scaled: Vec<f64>,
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

    /// A spike of cell k at time t: `x_k += 1`.
    #[inline]
    pub fn spike(&mut self, k: usize, t_ms: f64) {
        if (t_ms - self.t0_ms) / self.tau_ms > REBASE_EXPONENT {
            let f = self.factor(t_ms);
            self.scaled.iter_mut().for_each(|x| *x *= f);
            self.t0_ms = t_ms;
        }
        self.scaled[k] += ((t_ms - self.t0_ms) / self.tau_ms).exp();
    }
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
    pub dopamine: DopamineMode,
    pub tau_d_ms: f64,
}

impl StdpParams {
    /// 1/τ_c (0 for the no-trace setting, whose tags do not decay within a cycle).
    fn inv_tau_c(&self) -> f64 {
        if self.tau_c_ms > 0.0 {
            1.0 / self.tau_c_ms
        } else {
            0.0
        }
    }

    /// τ_dc = 1/(1/τ_d + 1/τ_c): the time constant of D(t)·c(t) when neither is touched.
    pub fn tau_dc_ms(&self) -> f64 {
        1.0 / (1.0 / self.tau_d_ms + self.inv_tau_c())
    }

    /// κ: the expected tag c_ij, per unit of ²r_i · r_j, `delay_ms` after the end of one
    /// generalisation phase of length T = `t_gen_ms` in which place cell j fires at `ρ_max r_j` and
    /// action cell i at `f_bump ²r_i`, independently (the PC→AC current is off there). Analytic,
    /// not calibrated (checked against simulated tags in `tests/spiking_kappa.rs`).
    ///
    /// For independent trains the LTP rate is `A_+ ν_pre ⟨x⟩ = A_+ τ_+ ν_pre ν_post` (the pre
    /// trace runs through the evaluation phase, so it is stationary); the part added at time t
    /// has decayed by `e^{−(t_D − t)/τ_c}` at the dopamine time t_D, which gives the window
    /// `W = τ_c (1 − e^{−T/τ_c}) e^{−delay/τ_c}` (T for τ_c = 0). The post trace restarts at each
    /// generalisation phase ([`PlasticSynapses::restart_post_trace`]), so the LTD term sees
    /// `⟨y(s)⟩ = τ_- ν_post (1 − e^{−s/τ_-})`:
    ///
    /// `κ = ρ_max f_bump · (A_+ τ_+ W − A_- τ_- (W − V))`,
    /// `V = e^{−(T + delay)/τ_c} (1 − e^{−kT})/k`, `k = 1/τ_- − 1/τ_c`.
    pub fn expected_tag_per_unit(&self, rho_max_hz: f64, f_bump_hz: f64, t_gen_ms: f64, delay_ms: f64) -> f64 {
        let inv_c = self.inv_tau_c();
        let w = if self.tau_c_ms > 0.0 {
            self.tau_c_ms * (1.0 - (-t_gen_ms / self.tau_c_ms).exp()) * (-delay_ms / self.tau_c_ms).exp()
        } else {
            t_gen_ms
        };
        let k = 1.0 / self.tau_minus_ms - inv_c;
        let v = (-(t_gen_ms + delay_ms) * inv_c).exp()
            * if k.abs() < 1e-12 { t_gen_ms } else { (1.0 - (-k * t_gen_ms).exp()) / k };
        let pair = self.a_plus * self.tau_plus_ms * w - self.a_minus * self.tau_minus_ms * (w - v);
        pair * (rho_max_hz / 1000.0) * (f_bump_hz / 1000.0)
    }
}

/// Tag of a log entry that is a place-cell spike (pre-trace increment), not a post spike.
const PRE: u32 = 1 << 31;

/// Code of a log entry that is a dopamine pulse `w += k c` (value k).
const PULSE: u32 = PRE - 1;

/// Entries the log holds at most before every block is brought up to date (bounds its size;
/// the results do not depend on it; small in unit tests, to cross it often).
const LOG_CAP: usize = if cfg!(test) { 1000 } else { 1 << 17 };

/// Bytes of tags (N_AC × width) in one block of the deferred replay: small enough to stay in
/// cache, wide enough for the vector loops to run long (256 KiB measured best of 64 KiB–4 MiB
/// at scales 1–16; at scale 1 one block holds every place cell). Tiny in unit tests, so that
/// they cross blocks.
const BLOCK_TAG_BYTES: usize = if cfg!(test) { 512 } else { 1 << 18 };

/// Place cells per block of the deferred replay: the block's tags (N_AC × width) about
/// [`BLOCK_TAG_BYTES`], a multiple of 4 (for the 4 × 4 transposes), at least 4.
fn block_width(n_post: usize, n_pre: usize) -> usize {
    (BLOCK_TAG_BYTES / (8 * n_post.max(1))).clamp(4, n_pre.div_ceil(4) * 4) / 4 * 4
}

/// Replay log entries over the block `j0..j1` of place cells: `PRE | j` adds to `xb` (the
/// block's scaled pre traces, starting as they were at the first entry), a post cell i adds
/// `s · xb` to its tag row segment, and [`PULSE`] adds `k · c` to the block's weights (when `w`
/// is given). The operations of the eager update, per synapse in the same order.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn replay_block(
    ops: &mut SynapseOps,
    codes: &[u32],
    vals: &[f64],
    tag: &mut [f64],
    ld: usize,
    mut w: Option<&mut [f64]>,
    n_post: usize,
    j0: usize,
    j1: usize,
    xb: &mut [f64],
) {
    for (&code, &v) in codes.iter().zip(vals) {
        if code & PRE != 0 {
            let j = (code & !PRE) as usize;
            if (j0..j1).contains(&j) {
                xb[j - j0] += v;
            }
        } else if code == PULSE {
            if let Some(w) = w.as_deref_mut() {
                axpy_transposed(v, tag, w, n_post, ld, j0, j1);
                ops.weight_updates += (n_post * (j1 - j0)) as u64;
            }
        } else {
            let i = code as usize;
            axpy_impl(v, xb, &mut tag[i * ld + j0..i * ld + j1]);
            ops.tag_updates += (j1 - j0) as u64;
        }
    }
}

/// `w_t[j · n_post + i] += k · c[i · ld + j]` for j in `j0..j1`: the dopamine axpy from the
/// row-major tags (row stride `ld`) into the PC-major weights. Elementwise (`w + k·c`, no FMA),
/// so the order of the walk changes no result: with AVX2, 4 × 4 tiles transposed in registers.
fn axpy_transposed(k: f64, c: &[f64], w_t: &mut [f64], n_post: usize, ld: usize, j0: usize, j1: usize) {
    assert!(c.len() >= n_post * ld && w_t.len() >= j1 * n_post && j1 <= ld);
    dispatch_avx2!(
        axpy_transposed_avx2(k, c, w_t, n_post, ld, j0, j1),
        axpy_transposed_scalar(k, c, w_t, n_post, ld, j0, j1, 0)
    )
}

/// The scalar walk of [`axpy_transposed`], for rows `i_from..n_post`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn axpy_transposed_scalar(
    k: f64,
    c: &[f64],
    w_t: &mut [f64],
    n_post: usize,
    ld: usize,
    j0: usize,
    j1: usize,
    i_from: usize,
) {
    for j in j0..j1 {
        let w = &mut w_t[j * n_post + i_from..(j + 1) * n_post];
        for (ii, w) in w.iter_mut().enumerate() {
            *w += k * c[(i_from + ii) * ld + j];
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn axpy_transposed_avx2(k: f64, c: &[f64], w_t: &mut [f64], n_post: usize, ld: usize, j0: usize, j1: usize) {
    use std::arch::x86_64::*;
    let kv = _mm256_set1_pd(k);
    let (cp, wp) = (c.as_ptr(), w_t.as_mut_ptr());
    let i4 = n_post / 4 * 4;
    let mut j = j0;
    while j + 4 <= j1 {
        let mut i = 0;
        while i < i4 {
            let r0 = _mm256_loadu_pd(cp.add(i * ld + j));
            let r1 = _mm256_loadu_pd(cp.add((i + 1) * ld + j));
            let r2 = _mm256_loadu_pd(cp.add((i + 2) * ld + j));
            let r3 = _mm256_loadu_pd(cp.add((i + 3) * ld + j));
            let t0 = _mm256_unpacklo_pd(r0, r1);
            let t1 = _mm256_unpackhi_pd(r0, r1);
            let t2 = _mm256_unpacklo_pd(r2, r3);
            let t3 = _mm256_unpackhi_pd(r2, r3);
            let cols = [
                _mm256_permute2f128_pd(t0, t2, 0x20),
                _mm256_permute2f128_pd(t1, t3, 0x20),
                _mm256_permute2f128_pd(t0, t2, 0x31),
                _mm256_permute2f128_pd(t1, t3, 0x31),
            ];
            for (q, col) in cols.into_iter().enumerate() {
                let wq = wp.add((j + q) * n_post + i);
                _mm256_storeu_pd(wq, _mm256_add_pd(_mm256_loadu_pd(wq), _mm256_mul_pd(kv, col)));
            }
            i += 4;
        }
        axpy_transposed_scalar(k, c, w_t, n_post, ld, j, j + 4, i4);
        j += 4;
    }
    axpy_transposed_scalar(k, c, w_t, n_post, ld, j, j1, 0);
}

/// Row stride of the tags: at least n_pre, a whole number of cache lines, and an odd one, so
/// that the rows of a block do not all fall into the same few cache sets.
fn tag_stride(n_pre: usize) -> usize {
    let ld = n_pre.div_ceil(8) * 8;
    if (ld / 8).is_multiple_of(2) {
        ld + 8
    } else {
        ld
    }
}

/// Synapse operations performed on the stored state, counted where they are done (eager or
/// replayed; not the replays on copies that views such as [`PlasticSynapses::weights`] make).
/// The bench reports them.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SynapseOps {
    /// Tag increments c_ij += … (STDP on post spikes, and on pre spikes with LTD).
    pub tag_updates: u64,
    /// Weight changes w_ij += η_s δ c_ij by dopamine.
    pub weight_updates: u64,
}

/// N_AC × N_PC weights and tags with their traces. The tags are row-major (a post spike updates
/// one contiguous row), the weights PC-major, `w[j · n_post + i]` (the delivery of a spike of
/// place cell j reads one contiguous row); a dopamine pulse walks both in cache-sized tiles.
///
/// In pulse mode without LTD (A_- = 0, the default) the simulation reads a weight only when
/// its place cell spikes, and a tag only through a pulse, so both are updated lazily per block
/// of place cells (width: `block_width`): post spikes, place-cell spikes (pre-trace increments) and pulses
/// are logged, and a block replays the entries it has not seen yet (with its pre traces
/// rebuilt from the log) when one of its place cells spikes after a pulse, and every block
/// when the log is full or anything needs all of them (rebases, clears, new weights, maps).
/// Each synapse sees the same operations in the same order as an eager update, so results are
/// bit-identical; blocks of silent place cells are not touched for many pulses, so the
/// matrices stream through memory once per log, not once per pulse or post spike.
#[derive(Debug, Clone)]
pub struct PlasticSynapses {
    p: StdpParams,
    n_post: usize,
    n_pre: usize,
    /// Weights w_ij at `w[j · n_post + i]` (rate-model units; w̃ in the decaying-dopamine mode,
    /// see the module doc).
    w: Vec<f64>,
    /// Row stride of `tag` ([`tag_stride`]; the padding stays 0).
    ld: usize,
    /// Scaled tags ĉ_ij at `tag[i · ld + j]`: `c_ij(t) = ĉ_ij e^{−(t − tag_t0)/τ_c}`, up to
    /// date except for the logged post spikes.
    tag: Vec<f64>,
    tag_t0_ms: f64,
    pre: ExpTrace,
    post: ExpTrace,
    /// Post spikes are deferred (pulse mode, A_- = 0).
    defer: bool,
    /// Log of deferred events in order: post cell i with s (`c_ij += s x_j` for every j),
    /// `PRE | j` with the increment of the scaled pre trace of place cell j, or [`PULSE`] with k.
    log_code: Vec<u32>,
    log_val: Vec<f64>,
    /// Log length just after its last pulse (0: none).
    last_pulse_end: usize,
    /// Place cells per block ([`block_width`]).
    block: usize,
    /// Per block of place cells: log entries already applied to it.
    done: Vec<u32>,
    /// Per place cell: its scaled pre trace at its block's `done` entry.
    xc: Vec<f64>,
    /// Row-major, unpadded tags for [`Self::tags_at`].
    view: Vec<f64>,
    /// Learning rate η_s of the dopamine update (set by the agent from κ).
    pub eta_s: f64,
    /// Operations performed so far.
    pub ops: SynapseOps,
    /// Decaying dopamine: D(d_t0) and its reference time.
    d_value: f64,
    d_t0_ms: f64,
    /// G(t) since the last flush, and the time it was brought up to.
    g: f64,
    g_t_ms: f64,
}

impl PlasticSynapses {
    pub fn new(params: StdpParams, n_post: usize, n_pre: usize) -> Self {
        let defer = params.dopamine == DopamineMode::Pulse && params.a_minus == 0.0;
        Self {
            pre: ExpTrace::new(n_pre, params.tau_plus_ms),
            post: ExpTrace::new(n_post, params.tau_minus_ms),
            p: params,
            n_post,
            n_pre,
            w: vec![0.0; n_post * n_pre],
            ld: tag_stride(n_pre),
            tag: vec![0.0; n_post * tag_stride(n_pre)],
            tag_t0_ms: 0.0,
            defer,
            view: Vec::new(),
            log_code: Vec::new(),
            log_val: Vec::new(),
            last_pulse_end: 0,
            block: block_width(n_post, n_pre),
            done: vec![0; n_pre.div_ceil(block_width(n_post, n_pre))],
            xc: vec![0.0; n_pre],
            eta_s: 0.0,
            ops: SynapseOps::default(),
            d_value: 0.0,
            d_t0_ms: 0.0,
            g: 0.0,
            g_t_ms: 0.0,
        }
    }

    pub fn params(&self) -> &StdpParams {
        &self.p
    }
    pub fn n_pre(&self) -> usize {
        self.n_pre
    }
    pub fn n_post(&self) -> usize {
        self.n_post
    }

    /// The weights as stored, row-major N_AC × N_PC (a copy: the storage is PC-major): exact
    /// after [`Self::flush`] (always exact in pulse mode).
    pub fn weights(&self) -> Vec<f64> {
        let (n_post, n_pre) = (self.n_post, self.n_pre);
        let mut w = self.w.clone();
        if self.last_pulse_end > 0 {
            let mut tag = self.tag.clone();
            for b in 0..self.done.len() {
                let (j0, j1) = (b * self.block, ((b + 1) * self.block).min(n_pre));
                let from = self.done[b] as usize;
                let mut xb = self.xc[j0..j1].to_vec();
                let (codes, vals) = (&self.log_code[from..], &self.log_val[from..]);
                let mut view_ops = SynapseOps::default();
                replay_block(&mut view_ops, codes, vals, &mut tag, self.ld, Some(&mut w), n_post, j0, j1, &mut xb);
            }
        }
        let mut out = vec![0.0; n_post * n_pre];
        for j in 0..n_pre {
            for i in 0..n_post {
                out[i * n_pre + j] = w[j * n_post + i];
            }
        }
        out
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

    /// Bring block b up to date with the log.
    #[inline(always)]
    fn sync_block_impl(&mut self, b: usize) {
        let from = self.done[b] as usize;
        let to = self.log_code.len();
        if from < to {
            let (j0, j1) = (b * self.block, ((b + 1) * self.block).min(self.n_pre));
            let (codes, vals) = (&self.log_code[from..to], &self.log_val[from..to]);
            let xb = &mut self.xc[j0..j1];
            let ops = &mut self.ops;
            replay_block(ops, codes, vals, &mut self.tag, self.ld, Some(&mut self.w), self.n_post, j0, j1, xb);
            debug_assert_eq!(xb, &self.pre.scaled[j0..j1]);
            self.done[b] = to as u32;
        }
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
    /// operations run. [`network::frozen_evaluation`](super::network::frozen_evaluation) needs it.
    pub fn sync(&mut self) {
        if self.log_code.is_empty() {
            return;
        }
        for b in 0..self.done.len() {
            self.sync_block(b);
        }
        self.log_code.clear();
        self.log_val.clear();
        self.last_pulse_end = 0;
        self.done.iter_mut().for_each(|d| *d = 0);
    }

    /// Nothing is deferred: every weight and tag is stored up to date.
    pub fn is_synced(&self) -> bool {
        self.log_code.is_empty()
    }

    #[inline(always)]
    fn log(&mut self, code: u32, v: f64) {
        if self.log_code.len() >= LOG_CAP {
            self.sync();
        }
        self.log_code.push(code);
        self.log_val.push(v);
    }

    /// `w += k c` over the whole matrix: logged when deferring, else at once.
    fn dense_axpy(&mut self, k: f64) {
        if self.defer {
            self.log(PULSE, k);
            self.last_pulse_end = self.log_code.len();
        } else {
            axpy_transposed(k, &self.tag, &mut self.w, self.n_post, self.ld, 0, self.n_pre);
            self.ops.weight_updates += (self.n_post * self.n_pre) as u64;
        }
    }

    /// e^{−(t − tag_t0)/τ_c}.
    #[inline]
    fn tag_factor(&self, t_ms: f64) -> f64 {
        (-(t_ms - self.tag_t0_ms) * self.p.inv_tau_c()).exp()
    }

    /// Bring the stored tags to time t (and G into the weights), so that `ĉ = c(t)`.
    fn rebase_tags(&mut self, t_ms: f64) {
        self.flush(t_ms);
        self.sync();
        let f = self.tag_factor(t_ms);
        if f != 1.0 {
            self.tag.iter_mut().for_each(|c| *c *= f);
        }
        self.tag_t0_ms = t_ms;
    }

    #[inline]
    fn check_rebase(&mut self, t_ms: f64) {
        if (t_ms - self.tag_t0_ms) * self.p.inv_tau_c() > REBASE_EXPONENT {
            self.rebase_tags(t_ms);
        }
    }

    /// The tags c_ij at time t, row-major N_AC × N_PC, written into `out`. Reads only: the
    /// stored tags keep their reference time (and the deferred post spikes stay deferred), so
    /// observing them changes nothing, not even the rounding of what the agent learns from.
    pub fn tags_at_into(&self, t_ms: f64, out: &mut Vec<f64>) {
        let f = self.tag_factor(t_ms);
        let n = self.n_pre;
        out.clear();
        for row in self.tag.chunks_exact(self.ld) {
            out.extend_from_slice(&row[..n]);
        }
        for b in 0..self.done.len() {
            let (j0, j1) = (b * self.block, ((b + 1) * self.block).min(n));
            let from = self.done[b] as usize;
            let mut xb = self.xc[j0..j1].to_vec();
            let (codes, vals) = (&self.log_code[from..], &self.log_val[from..]);
            let mut view_ops = SynapseOps::default();
            replay_block(&mut view_ops, codes, vals, out.as_mut_slice(), n, None, self.n_post, j0, j1, &mut xb);
        }
        out.iter_mut().for_each(|c| *c *= f);
    }

    /// The tags c_ij at time t (rescales the stored tags to t; tests and tools).
    pub fn tags_at(&mut self, t_ms: f64) -> &[f64] {
        self.rebase_tags(t_ms);
        let n = self.n_pre;
        self.view.clear();
        for row in self.tag.chunks_exact(self.ld) {
            self.view.extend_from_slice(&row[..n]);
        }
        &self.view
    }

    /// Clear all tags (direct reward, start of a trial). In the decaying mode the dopamine still
    /// in the synapse first acts on the tags as if they stayed frozen, `w += η_s D c τ_dc`, and D
    /// is then zero: the reward that ends a trial reaches the weights before the tags go.
    pub fn clear_tags(&mut self, t_ms: f64) {
        if self.p.dopamine == DopamineMode::Decaying {
            self.flush(t_ms);
            let k = self.eta_s * self.dopamine_at(t_ms) * self.p.tau_dc_ms() * self.tag_factor(t_ms);
            if k != 0.0 {
                self.dense_axpy(k);
            }
            self.d_value = 0.0;
            self.d_t0_ms = t_ms;
        }
        self.sync();
        self.tag.iter_mut().for_each(|c| *c = 0.0);
        self.tag_t0_ms = t_ms;
    }

    /// Restart the post traces (y = 0) at time t: the agent does this at the start of each
    /// generalisation phase, so that LTD pairs place-cell spikes only with action-cell spikes
    /// of the phase in which tags may change, not with the evaluation phase's baseline firing.
    pub fn restart_post_trace(&mut self, t_ms: f64) {
        self.post.scaled.iter_mut().for_each(|y| *y = 0.0);
        self.post.t0_ms = t_ms;
    }

    /// A spike of place cell j at time t: pre trace, and the LTD tag term when `plastic` and
    /// A_- > 0.
    #[inline(always)]
    pub fn on_pre_spike(&mut self, j: usize, t_ms: f64, plastic: bool) {
        if plastic && self.p.a_minus != 0.0 {
            self.check_rebase(t_ms);
            let s = -self.p.a_minus * self.post.factor(t_ms) / self.tag_factor(t_ms);
            let kw = self.dopamine_correction(t_ms);
            self.ops.tag_updates += self.n_post as u64;
            for i in 0..self.n_post {
                let dc = s * self.post.scaled[i];
                self.tag[i * self.ld + j] += dc;
                if kw != 0.0 {
                    self.w[j * self.n_post + i] -= kw * dc;
                }
            }
        }
        if self.defer {
            if (t_ms - self.pre.t0_ms) / self.pre.tau_ms > REBASE_EXPONENT {
                // The spike rescales every pre trace: apply the log with the old ones first.
                self.sync();
                self.pre.spike(j, t_ms);
                self.xc.copy_from_slice(&self.pre.scaled);
            } else {
                // ExpTrace::spike's increment, logged so the replay rebuilds x_j.
                // (Logged first: a full log is applied with the traces it saw.)
                let inc = ((t_ms - self.pre.t0_ms) / self.pre.tau_ms).exp();
                self.log(PRE | j as u32, inc);
                self.pre.scaled[j] += inc;
            }
        } else {
            self.pre.spike(j, t_ms);
        }
    }

    /// A spike of action cell i at time t: `c_ij += A_+ x_j(t)` for every j when `plastic`
    /// (one row, or a log entry when deferred), then the post trace.
    #[inline(always)]
    pub fn on_post_spike(&mut self, i: usize, t_ms: f64, plastic: bool) {
        if plastic {
            self.check_rebase(t_ms);
            // A_+ · e^{−(t − t_x)/τ_+} · e^{(t − t_c)/τ_c}, as one exponential.
            let s = self.p.a_plus
                * (-(t_ms - self.pre.t0_ms) / self.pre.tau_ms + (t_ms - self.tag_t0_ms) * self.p.inv_tau_c()).exp();
            let kw = self.dopamine_correction(t_ms);
            if self.defer {
                debug_assert_eq!(kw, 0.0);
                self.log(i as u32, s);
            } else {
                axpy(s, &self.pre.scaled, &mut self.tag[i * self.ld..i * self.ld + self.n_pre]);
                self.ops.tag_updates += self.n_pre as u64;
                if kw != 0.0 {
                    for (j, x) in self.pre.scaled.iter().enumerate() {
                        self.w[j * self.n_post + i] -= kw * s * x;
                    }
                }
            }
        }
        // The post trace y only serves the LTD term: kept only when A_- > 0.
        if self.p.a_minus != 0.0 {
            self.post.spike(i, t_ms);
        }
    }

    /// Add the current of a spike of place cell j at time t to the synaptic currents of the
    /// action cells: `I_i += psp_mv_per_weight · w_ij`.
    #[inline(always)]
    pub fn deliver(&mut self, j: usize, t_ms: f64, psp_mv_per_weight: f64, i_syn: &mut [State]) {
        let kw = self.dopamine_correction(t_ms);
        let b = j / self.block;
        if (self.done[b] as usize) < self.last_pulse_end {
            self.sync_block(b);
        }
        self.deliver_frozen(j, psp_mv_per_weight, kw, i_syn);
    }

    /// [`Self::deliver`] without touching any state, with the weights as they were at the last
    /// event (`kw` = η_s G of that time; 0 right after a flush). Used by map evaluations.
    #[inline(always)]
    pub fn deliver_frozen(&self, j: usize, psp_mv_per_weight: f64, kw: f64, i_syn: &mut [State]) {
        debug_assert!(self.done[j / self.block] as usize >= self.last_pulse_end, "weights of {j} not up to date");
        let n = self.n_post;
        let w = &self.w[j * n..(j + 1) * n];
        if kw == 0.0 {
            for (cur, &w) in i_syn.iter_mut().zip(w) {
                *cur += (psp_mv_per_weight * w) as State;
            }
        } else {
            // Decaying mode only, where nothing is deferred.
            for (i, (cur, &w)) in i_syn.iter_mut().zip(w).enumerate() {
                *cur += (psp_mv_per_weight * (w + kw * self.tag[i * self.ld + j])) as State;
            }
        }
    }

    /// η_s G(t) brought up to t (decaying mode; 0 in pulse mode or without dopamine).
    #[inline]
    fn dopamine_correction(&mut self, t_ms: f64) -> f64 {
        if self.p.dopamine == DopamineMode::Pulse || (self.d_value == 0.0 && self.g == 0.0) {
            return 0.0;
        }
        self.advance_g(t_ms);
        self.eta_s * self.g
    }

    /// D(t) of the decaying mode.
    pub fn dopamine_at(&self, t_ms: f64) -> f64 {
        self.d_value * (-(t_ms - self.d_t0_ms) / self.p.tau_d_ms).exp()
    }

    /// `G += ∫_{g_t}^{t} D(s) e^{−(s − tag_t0)/τ_c} ds`, in closed form.
    fn advance_g(&mut self, t_ms: f64) {
        let dt = t_ms - self.g_t_ms;
        if dt > 0.0 && self.d_value != 0.0 {
            let tau_dc = self.p.tau_dc_ms();
            let start = self.dopamine_at(self.g_t_ms) * self.tag_factor(self.g_t_ms);
            self.g += start * tau_dc * (1.0 - (-dt / tau_dc).exp());
        }
        self.g_t_ms = self.g_t_ms.max(t_ms);
    }

    /// Fold the dopamine received since the last flush into the stored weights (decaying mode).
    pub fn flush(&mut self, t_ms: f64) {
        if self.p.dopamine == DopamineMode::Decaying {
            self.advance_g(t_ms);
            let k = self.eta_s * self.g;
            if k != 0.0 {
                self.dense_axpy(k);
            }
            self.g = 0.0;
            self.g_t_ms = t_ms;
        }
    }

    /// Dopamine for the reward-prediction error δ̂ at time t: a pulse `w += η_s δ̂ c(t)`, or in
    /// the decaying mode `D += δ̂` (acting from t on).
    pub fn dopamine(&mut self, t_ms: f64, delta: f64) {
        match self.p.dopamine {
            DopamineMode::Pulse => {
                let k = self.eta_s * delta * self.tag_factor(t_ms);
                self.dense_axpy(k);
            }
            DopamineMode::Decaying => {
                self.advance_g(t_ms);
                self.d_value = self.dopamine_at(t_ms) + delta;
                self.d_t0_ms = t_ms;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params(tau_c_ms: f64, dopamine: DopamineMode) -> StdpParams {
        StdpParams {
            a_plus: 1.0,
            a_minus: 0.5,
            tau_plus_ms: 20.0,
            tau_minus_ms: 20.0,
            tau_c_ms,
            dopamine,
            tau_d_ms: 200.0,
        }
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

    /// The deferred (lazy, per-block) updates of pulse mode give bit for bit what the eager
    /// row-major update gives (the algorithm before deferral, written out here): tags, weights
    /// and delivered currents, across pre-trace and tag rebases and full logs.
    #[test]
    fn deferred_updates_equal_eager_bit_for_bit() {
        use rand::{Rng, SeedableRng};
        let (n_post, n_pre) = (7, 37);
        let mut p = params(40.0, DopamineMode::Pulse);
        p.a_minus = 0.0;
        let mut syn = PlasticSynapses::new(p.clone(), n_post, n_pre);
        assert!(syn.defer);
        syn.eta_s = 0.3;
        // Eager reference.
        let mut pre = ExpTrace::new(n_pre, p.tau_plus_ms);
        let (mut tag, mut w) = (vec![0.0; n_post * n_pre], vec![0.0; n_post * n_pre]);
        let mut tag_t0 = 0.0;
        let inv_c = 1.0 / p.tau_c_ms;
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(7);
        let init: Vec<f64> = (0..n_post * n_pre).map(|_| rng.gen_range(-1.0..1.0)).collect();
        syn.set_weights(0.0, &init);
        w.copy_from_slice(&init);
        let (mut cur, mut cur_ref) = (vec![0.0 as State; n_post], vec![0.0 as State; n_post]);
        let mut t = 0.0;
        for step in 0..400_000 {
            t += 0.1;
            match rng.gen_range(0..100) {
                0..=39 => {
                    let j = rng.gen_range(0..n_pre);
                    syn.on_pre_spike(j, t, true);
                    syn.deliver(j, t, 0.7, &mut cur);
                    pre.spike(j, t);
                    for (i, c) in cur_ref.iter_mut().enumerate() {
                        *c += (0.7 * w[i * n_pre + j]) as State;
                    }
                }
                40..=79 => {
                    let i = rng.gen_range(0..n_post);
                    syn.on_post_spike(i, t, true);
                    if (t - tag_t0) * inv_c > REBASE_EXPONENT {
                        let f = (-(t - tag_t0) * inv_c).exp();
                        tag.iter_mut().for_each(|c| *c *= f);
                        tag_t0 = t;
                    }
                    let s = p.a_plus * (-(t - pre.t0_ms) / pre.tau_ms + (t - tag_t0) * inv_c).exp();
                    for (c, x) in tag[i * n_pre..(i + 1) * n_pre].iter_mut().zip(&pre.scaled) {
                        *c += s * x;
                    }
                }
                80..=97 => {}
                _ => {
                    let delta = rng.gen_range(-1.0..1.0);
                    syn.dopamine(t, delta);
                    let k = syn.eta_s * delta * (-(t - tag_t0) * inv_c).exp();
                    for (w, c) in w.iter_mut().zip(&tag) {
                        *w += k * c;
                    }
                }
            }
            if step % 49_999 == 0 {
                let mut got = Vec::new();
                syn.tags_at_into(t, &mut got);
                let f = (-(t - tag_t0) * inv_c).exp();
                let want: Vec<f64> = tag.iter().map(|c| c * f).collect();
                assert!(got.iter().zip(&want).all(|(a, b)| a.to_bits() == b.to_bits()), "tags at {t}");
                assert!(syn.weights().iter().zip(&w).all(|(a, b)| a.to_bits() == b.to_bits()), "weights at {t}");
            }
        }
        assert!(cur.iter().zip(&cur_ref).all(|(a, b)| a.to_bits() == b.to_bits()));
        assert!(syn.weights().iter().zip(&w).all(|(a, b)| a.to_bits() == b.to_bits()));
        syn.sync();
        assert!(syn.weights().iter().zip(&w).all(|(a, b)| a.to_bits() == b.to_bits()));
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
}
