//! Leaky integrate-and-fire action cells (docs/model.md §4) as a struct of arrays.
//!
//! Membrane equation, with the drive written as a voltage (input resistance folded in):
//!
//! `τ_m dV/dt = −(V − V_rest) + μ_i + I_i(t)`,   `τ_syn dI_i/dt = −I_i`,
//!
//! where μ_i is a constant drive per phase (bias current plus, in the generalisation phase, the
//! cue) and I_i the current-based exponential synapses: a presynaptic spike of weight J adds J
//! (mV) to I_i. Between steps both equations are integrated exactly ([`LifParams::step_factors`]);
//! a cell whose V reaches V_θ at the end of a step spikes, is reset to V_reset and held there for
//! t_ref. With constant drive μ the firing rate is the closed-form f–I curve [`LifParams::rate_hz`],
//! whose inverse [`LifParams::drive_for_rate_mv`] gives the bias for a wanted baseline rate and
//! turns evaluation-phase counts back into drive (the Q̂ read-out).

use crate::config::SpikingConfig;
use rand::Rng;

/// Neuron parameters and the exact per-step integration factors derived from them.
#[derive(Debug, Clone, PartialEq)]
pub struct LifParams {
    pub dt_ms: f64,
    pub tau_m_ms: f64,
    pub tau_syn_ms: f64,
    pub v_rest_mv: f64,
    pub v_threshold_mv: f64,
    pub v_reset_mv: f64,
    pub t_ref_ms: f64,
}

impl LifParams {
    pub fn from_config(s: &SpikingConfig) -> Self {
        Self {
            dt_ms: s.dt_ms,
            tau_m_ms: s.tau_m_ms,
            tau_syn_ms: s.tau_syn_ms,
            v_rest_mv: s.v_rest_mv,
            v_threshold_mv: s.v_threshold_mv,
            v_reset_mv: s.v_reset_mv,
            t_ref_ms: s.t_ref_ms,
        }
    }

    /// Exact factors for one step of length dt: `V − V_∞ ← a (V − V_∞) + b I`, `I ← d I`, with
    /// `a = e^{−dt/τ_m}`, `d = e^{−dt/τ_syn}` and `b` the membrane's response to the decaying
    /// current, `τ_syn/(τ_syn − τ_m) (d − a)` (its limit `(dt/τ_m) a` when τ_syn = τ_m).
    pub fn step_factors(&self) -> (f64, f64, f64) {
        let a = (-self.dt_ms / self.tau_m_ms).exp();
        let d = (-self.dt_ms / self.tau_syn_ms).exp();
        let b = if (self.tau_syn_ms - self.tau_m_ms).abs() < 1e-12 * self.tau_m_ms {
            self.dt_ms / self.tau_m_ms * a
        } else {
            self.tau_syn_ms / (self.tau_syn_ms - self.tau_m_ms) * (d - a)
        };
        (a, b, d)
    }

    /// Refractory period in whole steps.
    pub fn refractory_steps(&self) -> u32 {
        (self.t_ref_ms / self.dt_ms).round() as u32
    }

    /// Rheobase: the smallest constant drive (mV) that makes the cell fire, V_θ − V_rest.
    pub fn rheobase_mv(&self) -> f64 {
        self.v_threshold_mv - self.v_rest_mv
    }

    /// Closed-form f–I curve: the rate (Hz) under a constant drive μ (mV),
    /// `f = 1 / (t_ref + τ_m ln((u − V_reset)/(u − V_θ)))` with `u = V_rest + μ`, 0 below rheobase.
    pub fn rate_hz(&self, drive_mv: f64) -> f64 {
        let u = self.v_rest_mv + drive_mv;
        if u <= self.v_threshold_mv {
            return 0.0;
        }
        let t_int = self.tau_m_ms * ((u - self.v_reset_mv) / (u - self.v_threshold_mv)).ln();
        1000.0 / (self.t_ref_ms + t_int)
    }

    /// Slope of the f–I curve df/dμ (Hz per mV) at drive μ:
    /// `f² τ_m (1/(u − V_θ) − 1/(u − V_reset))`.
    pub fn rate_slope_hz_per_mv(&self, drive_mv: f64) -> f64 {
        let u = self.v_rest_mv + drive_mv;
        if u <= self.v_threshold_mv {
            return 0.0;
        }
        let f_per_ms = self.rate_hz(drive_mv) / 1000.0;
        1000.0 * f_per_ms * f_per_ms * self.tau_m_ms * (1.0 / (u - self.v_threshold_mv) - 1.0 / (u - self.v_reset_mv))
    }

    /// The highest rate the f–I curve reaches, 1/t_ref (Hz; infinite without refractoriness).
    pub fn max_rate_hz(&self) -> f64 {
        crate::config::spiking::max_rate_hz(self.t_ref_ms)
    }

    /// Inverse f–I curve in closed form: the constant drive (mV) that gives rate `f` (Hz).
    /// With x = T_int/τ_m, `u = (V_θ − V_reset e^{−x}) / (1 − e^{−x})`; f ≤ 0 gives the rheobase.
    /// `f` must be below [`Self::max_rate_hz`].
    pub fn drive_for_rate_mv(&self, rate_hz: f64) -> f64 {
        if rate_hz <= 0.0 {
            return self.rheobase_mv();
        }
        let t_int = 1000.0 / rate_hz - self.t_ref_ms;
        debug_assert!(t_int > 0.0, "rate {rate_hz} Hz at or above 1/t_ref");
        let e = (-t_int / self.tau_m_ms).exp();
        let u = (self.v_threshold_mv - self.v_reset_mv * e) / (1.0 - e);
        u - self.v_rest_mv
    }

    /// Membrane state at phase `u_ms` ∈ [0, 1/f) of the regular firing under constant drive μ
    /// (rate f > 0), counted from the last spike: (V, remaining refractory steps). Drawing the
    /// phase uniformly gives a cell whose spike count in any window has mean exactly f·T.
    pub fn state_at_phase(&self, drive_mv: f64, u_ms: f64) -> (f64, u32) {
        if u_ms < self.t_ref_ms {
            let left = ((self.t_ref_ms - u_ms) / self.dt_ms).ceil() as u32;
            return (self.v_reset_mv, left);
        }
        let v_inf = self.v_rest_mv + drive_mv;
        (v_inf + (self.v_reset_mv - v_inf) * (-(u_ms - self.t_ref_ms) / self.tau_m_ms).exp(), 0)
    }
}

/// Precision of the per-step membrane state. f32 halves the cost of the step (twice the SIMD
/// lanes); its 1e-7 relative rounding is far below anything the model resolves, and all
/// parameters, factors, traces, tags and weights stay f64.
pub type State = f32;

/// A population of LIF cells: membrane potential, synaptic current, refractory counter and the
/// constant drive of the current phase, one `Vec` each.
#[derive(Debug, Clone)]
pub struct LifPopulation {
    pub params: LifParams,
    a: f64,
    b: f64,
    d: f64,
    n_ref: u32,
    /// Membrane potential V (mV).
    pub v: Vec<State>,
    /// Synaptic current I (mV).
    pub i_syn: Vec<State>,
    /// Index of the first step in which the cell integrates again after a spike (it is held at
    /// V_reset before). A whole number in the precision of the state, so the step vectorises and
    /// needs no per-step countdown; counted from `step_index`.
    refractory_until: Vec<State>,
    /// Index of the next step, rebased with `refractory_until` long before it leaves the range
    /// of whole numbers the state's float holds exactly.
    step_index: State,
    /// V_∞ = V_rest + μ_i of the current phase (mV).
    v_inf: Vec<State>,
}

impl LifPopulation {
    pub fn new(params: LifParams, n: usize) -> Self {
        let (a, b, d) = params.step_factors();
        let n_ref = params.refractory_steps();
        Self {
            a,
            b,
            d,
            n_ref,
            v: vec![params.v_rest_mv as State; n],
            i_syn: vec![0.0; n],
            refractory_until: vec![0.0; n],
            step_index: 0.0,
            v_inf: vec![params.v_rest_mv as State; n],
            params,
        }
    }

    pub fn len(&self) -> usize {
        self.v.len()
    }

    pub fn is_empty(&self) -> bool {
        self.v.is_empty()
    }

    /// Set the constant drive μ_i (mV) of each cell for the coming steps.
    pub fn set_drive(&mut self, drive_mv: &[f64]) {
        let rest = self.params.v_rest_mv;
        for (vi, &mu) in self.v_inf.iter_mut().zip(drive_mv) {
            *vi = (rest + mu) as State;
        }
    }

    /// Set the same drive μ (mV) for every cell.
    pub fn set_uniform_drive(&mut self, drive_mv: f64) {
        let v = (self.params.v_rest_mv + drive_mv) as State;
        self.v_inf.iter_mut().for_each(|x| *x = v);
    }

    /// Zero the synaptic currents and redraw every membrane at a uniformly random phase of its
    /// regular firing under drive `drive_mv` (at rest-to-threshold uniformly when that drive is
    /// below rheobase), so that no state carries over from the previous phase.
    pub fn reset_phases<R: Rng>(&mut self, drive_mv: f64, rng: &mut R) {
        self.i_syn.iter_mut().for_each(|x| *x = 0.0);
        for k in 0..self.v.len() {
            self.redraw(k, drive_mv, rng);
        }
    }

    /// [`Self::reset_phases`] with a drive of its own for each cell: each cell starts at a
    /// uniformly random phase of its own firing cycle, so its expected count in a window of
    /// length T is exactly f_i·T (without input).
    pub fn reset_phases_each<R: Rng>(&mut self, drive_mv: &[f64], rng: &mut R) {
        self.i_syn.iter_mut().for_each(|x| *x = 0.0);
        for (k, &mu) in drive_mv.iter().enumerate() {
            self.redraw(k, mu, rng);
        }
    }

    /// Zero the synaptic currents and put every cell at the resting state of a subthreshold
    /// drive μ (`V = V_rest + μ`, not refractory): the same state for all cells, so that the
    /// next phase's inputs alone (cue, ring, noise) decide which cells fire first.
    pub fn reset_to_rest(&mut self, drive_mv: f64) {
        debug_assert!(drive_mv < self.params.rheobase_mv(), "reset_to_rest needs a subthreshold drive");
        self.i_syn.iter_mut().for_each(|x| *x = 0.0);
        let v = (self.params.v_rest_mv + drive_mv) as State;
        self.v.iter_mut().for_each(|x| *x = v);
        let now = self.step_index;
        self.refractory_until.iter_mut().for_each(|r| *r = now);
    }

    fn redraw<R: Rng>(&mut self, k: usize, drive_mv: f64, rng: &mut R) {
        let rate = self.params.rate_hz(drive_mv);
        let p = &self.params;
        if rate > 0.0 {
            let (v, r) = p.state_at_phase(drive_mv, rng.gen::<f64>() * 1000.0 / rate);
            self.v[k] = v as State;
            self.refractory_until[k] = self.step_index + r as State;
        } else {
            self.v[k] = (p.v_reset_mv + rng.gen::<f64>() * (p.v_threshold_mv - p.v_reset_mv)) as State;
            self.refractory_until[k] = self.step_index;
        }
    }

    /// Advance one step dt; indices of the cells that spiked at the end of it go to `spiked`.
    ///
    /// The loop over cells has no branches, so that it vectorises; the (rare) spikes are
    /// collected in a second pass only in steps that have any.
    #[inline]
    pub fn step(&mut self, spiked: &mut Vec<u32>) {
        dispatch_avx2!(self.step_avx2(spiked), self.step_impl::<false>(spiked))
    }

    /// [`Self::step_impl`] compiled for AVX2 (no FMA: results are bit-identical to the
    /// baseline build).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn step_avx2(&mut self, spiked: &mut Vec<u32>) {
        self.step_impl::<true>(spiked);
    }

    /// [`Self::step`] without the CPU-feature dispatch, for callers that did it once for a
    /// whole phase (it is then compiled with their features). `AVX2` true only where the CPU has
    /// AVX2 (the caller is compiled for it): the update is then written with its intrinsics
    /// ([`integrate_cells_avx2`]: the same operations in the same order, bit-identical).
    #[inline(always)]
    pub(crate) fn step_impl<const AVX2: bool>(&mut self, spiked: &mut Vec<u32>) {
        // Keep the step counter well inside f32's exact integers (2^24).
        if self.step_index >= REBASE_STEPS {
            let shift = self.step_index;
            self.refractory_until.iter_mut().for_each(|r| *r = (*r - shift).max(0.0));
            self.step_index = 0.0;
        }
        let now = self.step_index;
        let k = StepConstants {
            a: self.a as State,
            b: self.b as State,
            d: self.d as State,
            theta: self.params.v_threshold_mv as State,
            reset: self.params.v_reset_mv as State,
            now,
            until_if_fired: now + self.n_ref as State + 1.0,
        };
        let n = self.v.len();
        #[cfg(target_arch = "x86_64")]
        if AVX2 {
            // SAFETY: `AVX2` is set only by callers compiled for AVX2 on a CPU that has it.
            unsafe {
                integrate_cells_avx2(
                    &mut self.v[..n],
                    &mut self.i_syn[..n],
                    &mut self.refractory_until[..n],
                    &self.v_inf[..n],
                    &k,
                    spiked,
                )
            };
            self.step_index = now + 1.0;
            return;
        }
        let n = self.v.len();
        let fired = integrate_cells(
            &mut self.v[..n],
            &mut self.i_syn[..n],
            &mut self.refractory_until[..n],
            &self.v_inf[..n],
            &k,
        );
        if fired > 0 {
            // A cell fired in this step exactly when it is now held until now + n_ref + 1.
            // In index order, a bit mask per 8 cells (the compare vectorises).
            let until = &self.refractory_until[..n];
            for (c, chunk) in until.chunks(8).enumerate() {
                let mut m = 0u32;
                for (b, &u) in chunk.iter().enumerate() {
                    m |= ((u == k.until_if_fired) as u32) << b;
                }
                while m != 0 {
                    spiked.push((c * 8) as u32 + m.trailing_zeros());
                    m &= m - 1;
                }
            }
        }
        self.step_index = now + 1.0;
    }
}

/// Step counts at which the refractory clock is rebased (2^23).
const REBASE_STEPS: State = 8_388_608.0;

struct StepConstants {
    a: State,
    b: State,
    d: State,
    theta: State,
    reset: State,
    /// Index of this step.
    now: State,
    /// `refractory_until` of a cell that fires in this step.
    until_if_fired: State,
}

/// The branch-free membrane update of one step (separate slices as arguments, so the compiler
/// knows they do not overlap and vectorises without run-time checks). Returns the spike count.
#[inline(always)]
fn integrate_cells(v: &mut [State], isyn: &mut [State], until: &mut [State], vinf: &[State], c: &StepConstants) -> u64 {
    let mut fired = 0u32;
    for (((v, isyn), until), &vinf) in v.iter_mut().zip(isyn.iter_mut()).zip(until.iter_mut()).zip(vinf) {
        let i = *isyn;
        *isyn = i * c.d;
        let vn = vinf + (*v - vinf) * c.a + i * c.b;
        let free = *until <= c.now;
        let fire = free & (vn >= c.theta);
        *v = if free & !fire { vn } else { c.reset };
        // `if fire { until_if_fired } else { *until }`, written as a max that is always
        // stored: the select form compiles to a masked store (`vmaskmovps`), which AMD cores
        // run microcoded at a quarter of this loop's time. Equal bit for bit, since
        // `refractory_until` holds whole numbers ≥ 0 and a cell fires only when
        // `*until ≤ now < until_if_fired`.
        *until = until.max(if fire { c.until_if_fired } else { 0.0 });
        fired += fire as u32;
    }
    fired as u64
}

/// [`integrate_cells`] and the spike scan in one pass, 8 cells to a register: the same f32
/// operations in the same order (no FMA), so bit-identical; each block's spikes come out of the
/// compare as a bit mask (`movmsk`), with no second pass over the cells. Cells past the last
/// whole block take the scalar update.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn integrate_cells_avx2(
    v: &mut [State],
    isyn: &mut [State],
    until: &mut [State],
    vinf: &[State],
    c: &StepConstants,
    spiked: &mut Vec<u32>,
) {
    use std::arch::x86_64::*;
    let n = v.len();
    assert!(isyn.len() == n && until.len() == n && vinf.len() == n);
    let (a, b, d) = (_mm256_set1_ps(c.a), _mm256_set1_ps(c.b), _mm256_set1_ps(c.d));
    let (theta, reset, now) = (_mm256_set1_ps(c.theta), _mm256_set1_ps(c.reset), _mm256_set1_ps(c.now));
    let until_if_fired = _mm256_set1_ps(c.until_if_fired);
    let blocks = n / 8;
    for blk in 0..blocks {
        let o = blk * 8;
        let (pv, pi, pu, px) =
            (v.as_mut_ptr().add(o), isyn.as_mut_ptr().add(o), until.as_mut_ptr().add(o), vinf.as_ptr().add(o));
        let i = _mm256_loadu_ps(pi);
        _mm256_storeu_ps(pi, _mm256_mul_ps(i, d));
        let x = _mm256_loadu_ps(px);
        // vinf + (v − vinf)·a + i·b, left to right as in `integrate_cells`.
        let vn = _mm256_add_ps(
            _mm256_add_ps(x, _mm256_mul_ps(_mm256_sub_ps(_mm256_loadu_ps(pv), x), a)),
            _mm256_mul_ps(i, b),
        );
        let u = _mm256_loadu_ps(pu);
        let free = _mm256_cmp_ps::<_CMP_LE_OQ>(u, now);
        let fire = _mm256_and_ps(free, _mm256_cmp_ps::<_CMP_GE_OQ>(vn, theta));
        _mm256_storeu_ps(pv, _mm256_blendv_ps(reset, vn, _mm256_andnot_ps(fire, free)));
        // max(until, fire ? until_if_fired : 0): whole numbers ≥ 0, never NaN.
        _mm256_storeu_ps(pu, _mm256_max_ps(u, _mm256_and_ps(fire, until_if_fired)));
        let mut mask = _mm256_movemask_ps(fire) as u32;
        while mask != 0 {
            spiked.push(o as u32 + mask.trailing_zeros());
            mask &= mask - 1;
        }
    }
    let o = blocks * 8;
    let (v, isyn, until, vinf) = (&mut v[o..], &mut isyn[o..], &mut until[o..], &vinf[o..]);
    integrate_cells(v, isyn, until, vinf, c);
    let until = &until[..];
    for (k, &u) in until.iter().enumerate() {
        if u == c.until_if_fired {
            spiked.push((o + k) as u32);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> LifParams {
        LifParams {
            dt_ms: 0.1,
            tau_m_ms: 20.0,
            tau_syn_ms: 5.0,
            v_rest_mv: -70.0,
            v_threshold_mv: -50.0,
            v_reset_mv: -60.0,
            t_ref_ms: 2.0,
        }
    }

    #[test]
    fn inverse_f_i_inverts_f_i() {
        let p = params();
        for f in [5.0, 10.0, 30.0, 100.0, 150.0, 300.0] {
            let mu = p.drive_for_rate_mv(f);
            assert!((p.rate_hz(mu) - f).abs() < 1e-6 * f, "f = {f}");
        }
        assert_eq!(p.rate_hz(p.rheobase_mv() - 1.0), 0.0);
    }

    #[test]
    fn slope_matches_finite_difference() {
        let p = params();
        let mu = p.drive_for_rate_mv(100.0);
        let h = 1e-5;
        let fd = (p.rate_hz(mu + h) - p.rate_hz(mu - h)) / (2.0 * h);
        assert!((p.rate_slope_hz_per_mv(mu) - fd).abs() < 1e-5 * fd);
    }

    #[test]
    fn exact_step_matches_fine_euler_for_decaying_current() {
        let mut p = params();
        p.v_threshold_mv = 1e9; // no spikes
        let (a, b, d) = p.step_factors();
        let (mut v, mut i) = (-70.0_f64, 10.0_f64);
        let v_inf = -70.0 + 15.0;
        let vn = v_inf + (v - v_inf) * a + i * b;
        // Reference: Euler with a tiny step over one dt.
        let n = 100_000;
        let h = p.dt_ms / n as f64;
        for _ in 0..n {
            v += h * (-(v - v_inf) + i) / p.tau_m_ms;
            i -= h * i / p.tau_syn_ms;
        }
        assert!((v - vn).abs() < 1e-6, "{v} vs {vn}");
        assert!((i - 10.0 * d).abs() < 1e-6);
    }
}
