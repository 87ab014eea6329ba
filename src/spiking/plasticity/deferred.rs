//! The deferred-update engine: a replay log of post spikes, pre-trace increments and dopamine
//! pulses, applied lazily per block of place cells.
//!
//! **The invariant, enforced here and only here: every synapse sees the same operations, in
//! the same order, as the eager update** (a post spike of i adds `s · x_j` to every tag ĉ_ij of
//! its row, a pulse adds `k · ĉ_ij` to every w_ij, in the order the events happened). Replaying
//! a block applies the log's entries in log order to that block's synapses only, with the
//! block's pre traces rebuilt from the logged increments, so results are bit-identical to
//! running each event at once over the whole matrix (`deferred_updates_equal_eager_bit_for_bit`
//! below). What the deferral buys is memory traffic: in pulse mode without LTD
//! the simulation reads a weight only when its place cell spikes and a tag only through a pulse,
//! so blocks of silent place cells are not touched for many pulses, and the matrices stream
//! through memory once per log, not once per pulse or post spike.
//!
//! Entries: `PRE | j` (the increment of place cell j's scaled pre trace), a tag row index r
//! (post spike; r = m · n_post + i for component m of the kernel, value s), or
//! [`pulse_code`]`(m)` (a pulse `w += k ĉ^{(m)}`, value k).

use super::rule::MAX_COMPONENTS;
use super::simd::{axpy_impl, axpy_transposed};

/// Tag of a log entry that is a place-cell spike (pre-trace increment), not a post spike.
pub(super) const PRE: u32 = 1 << 31;

/// Code of a log entry that is a dopamine pulse on the tags of component m.
#[inline]
pub(super) fn pulse_code(m: usize) -> u32 {
    PRE - 1 - m as u32
}

/// The smallest pulse code; tag rows must stay below it.
const FIRST_PULSE: u32 = PRE - MAX_COMPONENTS as u32;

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

/// The tag and weight matrices a replay works on: tags `tag[r · ld + j]` for the rows r of every
/// component (component m's rows start at `m · n_post`), weights `w[j · n_post + i]`.
pub(super) struct Matrices<'a> {
    pub tag: &'a mut [f64],
    pub ld: usize,
    pub w: Option<&'a mut [f64]>,
    pub n_post: usize,
}

/// Replay log entries over the block `j0..j1` of place cells: `PRE | j` adds to `xb` (the
/// block's scaled pre traces, starting as they were at the first entry), a tag row r adds
/// `s · xb` to its segment, and a pulse adds `k · ĉ^{(m)}` to the block's weights (when `w` is
/// given). The operations of the eager update, per synapse in the same order.
#[inline(always)]
/// Returns the (tag, weight) element updates it made, for [`super::SynapseOps`].
pub(super) fn replay_block(
    codes: &[u32],
    vals: &[f64],
    m: &mut Matrices,
    j0: usize,
    j1: usize,
    xb: &mut [f64],
) -> (u64, u64) {
    let (ld, n_post) = (m.ld, m.n_post);
    let (mut tags, mut weights) = (0u64, 0u64);
    for (&code, &v) in codes.iter().zip(vals) {
        if code & PRE != 0 {
            let j = (code & !PRE) as usize;
            if (j0..j1).contains(&j) {
                xb[j - j0] += v;
            }
        } else if code >= FIRST_PULSE {
            if let Some(w) = m.w.as_deref_mut() {
                let c0 = (pulse_code(0) - code) as usize * n_post * ld;
                axpy_transposed(v, &m.tag[c0..c0 + n_post * ld], w, n_post, ld, j0, j1);
                weights += (n_post * (j1 - j0)) as u64;
            }
        } else {
            let r = code as usize;
            axpy_impl(v, xb, &mut m.tag[r * ld + j0..r * ld + j1]);
            tags += (j1 - j0) as u64;
        }
    }
    (tags, weights)
}

/// The log and, per block of place cells, how far it has been applied.
#[derive(Debug, Clone)]
pub(super) struct Deferred {
    /// Whether events are deferred at all (the rule is [`super::StdpParams::deferrable`]).
    pub on: bool,
    codes: Vec<u32>,
    vals: Vec<f64>,
    /// Log length just after its last pulse (0: none).
    last_pulse_end: usize,
    /// Place cells per block ([`block_width`]).
    block: usize,
    /// Per block of place cells: log entries already applied to it.
    done: Vec<u32>,
    /// Per place cell: its scaled pre trace at its block's `done` entry.
    xc: Vec<f64>,
    n_pre: usize,
}

impl Deferred {
    pub fn new(on: bool, n_post: usize, n_pre: usize, tag_rows: usize) -> Self {
        assert!(
            (tag_rows as u64) < FIRST_PULSE as u64 && (n_pre as u64) < PRE as u64,
            "too many cells for the log codes"
        );
        let block = block_width(n_post, n_pre);
        Self {
            on,
            codes: Vec::new(),
            vals: Vec::new(),
            last_pulse_end: 0,
            block,
            done: vec![0; n_pre.div_ceil(block)],
            xc: vec![0.0; n_pre],
            n_pre,
        }
    }

    pub fn is_empty(&self) -> bool {
        self.codes.is_empty()
    }

    /// The log is full: the caller syncs every block before logging more.
    #[inline(always)]
    pub fn is_full(&self) -> bool {
        self.codes.len() >= LOG_CAP
    }

    #[inline(always)]
    pub fn push(&mut self, code: u32, v: f64) {
        debug_assert!(!self.is_full());
        self.codes.push(code);
        self.vals.push(v);
    }

    /// Log a pulse on component m (after the caller made room).
    pub fn push_pulse(&mut self, m: usize, k: f64) {
        self.push(pulse_code(m), k);
        self.last_pulse_end = self.codes.len();
    }

    /// Whether the weights of place cell j lag behind a logged pulse.
    #[inline(always)]
    pub fn weights_stale(&self, j: usize) -> Option<usize> {
        let b = j / self.block;
        ((self.done[b] as usize) < self.last_pulse_end).then_some(b)
    }

    /// Whether every block is up to date with every logged pulse (the weights are current).
    pub fn weights_current(&self, j: usize) -> bool {
        self.done[j / self.block] as usize >= self.last_pulse_end
    }

    pub fn blocks(&self) -> usize {
        self.done.len()
    }

    fn range(&self, b: usize) -> (usize, usize) {
        (b * self.block, ((b + 1) * self.block).min(self.n_pre))
    }

    /// The pre traces as they are now: the starting point of every block's next replay.
    pub fn set_pre(&mut self, pre_scaled: &[f64]) {
        self.xc.copy_from_slice(pre_scaled);
    }

    /// Bring block b up to date with the log (`pre_now`: the current scaled pre traces, which
    /// the replay must reproduce).
    /// Returns the (tag, weight) element updates the replay made.
    #[inline(always)]
    pub fn sync_block(&mut self, b: usize, m: &mut Matrices, pre_now: &[f64]) -> (u64, u64) {
        let from = self.done[b] as usize;
        let to = self.codes.len();
        if from < to {
            let (j0, j1) = self.range(b);
            let xb = &mut self.xc[j0..j1];
            let done = replay_block(&self.codes[from..to], &self.vals[from..to], m, j0, j1, xb);
            debug_assert_eq!(xb, &pre_now[j0..j1]);
            self.done[b] = to as u32;
            return done;
        }
        (0, 0)
    }

    /// Forget the (fully applied) log.
    pub fn clear(&mut self) {
        self.codes.clear();
        self.vals.clear();
        self.last_pulse_end = 0;
        self.done.iter_mut().for_each(|d| *d = 0);
    }

    /// Replay what each block has not seen yet into copies (`m` holds copies of the stored
    /// matrices): reads only, for observers.
    pub fn replay_into(&self, m: &mut Matrices) {
        for b in 0..self.done.len() {
            let (j0, j1) = self.range(b);
            let from = self.done[b] as usize;
            let mut xb = self.xc[j0..j1].to_vec();
            // A view on copies: not counted as work on the synapses.
            let _ = replay_block(&self.codes[from..], &self.vals[from..], m, j0, j1, &mut xb);
        }
    }

    /// Whether any pulse is pending in some block.
    pub fn has_pending_pulse(&self) -> bool {
        self.last_pulse_end > 0
    }
}

#[cfg(test)]
mod tests {
    use crate::config::spiking::DopamineMode;
    use crate::spiking::lif::State;
    use crate::spiking::plasticity::{ExpTrace, PlasticSynapses, StdpParams, REBASE_EXPONENT};

    fn params(tau_c_ms: f64, dopamine: DopamineMode) -> StdpParams {
        StdpParams::for_tests(tau_c_ms, 0.0, dopamine)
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
        assert!(syn.params().deferrable());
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
}
