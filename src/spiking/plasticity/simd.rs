//! The dense kernels of the plasticity engine: `y += k x` along a tag row, and the dopamine
//! update from the row-major tags into the PC-major weights. Elementwise `w + k·c`, never a
//! fused multiply-add, so the AVX2 builds and the portable ones give the same bits (checked in
//! the tests below and, on whole run files, in `tests/portable_path.rs`).

/// `y += k · x`, compiled for AVX2 where the CPU has it (no FMA: bit-identical either way).
/// A post spike's tag row, or the dense passes of a dopamine pulse or flush.
pub fn axpy(k: f64, x: &[f64], y: &mut [f64]) {
    dispatch_avx2!(axpy_avx2(k, x, y), axpy_impl(k, x, y))
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn axpy_avx2(k: f64, x: &[f64], y: &mut [f64]) {
    axpy_impl(k, x, y);
}

/// The loop of [`axpy`], inlined into callers that are themselves compiled for AVX2.
#[inline(always)]
pub(super) fn axpy_impl(k: f64, x: &[f64], y: &mut [f64]) {
    for (y, x) in y.iter_mut().zip(x) {
        *y += k * x;
    }
}

/// `w_t[j · n_post + i] += k · c[i · ld + j]` for j in `j0..j1`: the dopamine axpy from the
/// row-major tags (row stride `ld`) into the PC-major weights. Elementwise (`w + k·c`, no FMA),
/// so the order of the walk changes no result: with AVX2, 4 × 4 tiles transposed in registers.
pub(super) fn axpy_transposed(k: f64, c: &[f64], w_t: &mut [f64], n_post: usize, ld: usize, j0: usize, j1: usize) {
    assert!(c.len() >= n_post * ld && w_t.len() >= j1 * n_post && j1 <= ld);
    dispatch_avx2!(
        axpy_transposed_avx2(k, c, w_t, n_post, ld, j0, j1),
        axpy_transposed_portable(k, c, w_t, n_post, ld, j0, j1)
    )
}

/// The portable twin of [`axpy_transposed`]: the scalar walk over every row. The only path on
/// a CPU without AVX2 (or with `SPIKENAV_PORTABLE`), so its own tests call it directly.
#[inline(always)]
fn axpy_transposed_portable(k: f64, c: &[f64], w_t: &mut [f64], n_post: usize, ld: usize, j0: usize, j1: usize) {
    axpy_transposed_scalar(k, c, w_t, n_post, ld, j0, j1, 0)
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

/// The one kernel written with intrinsics (the other AVX2 twins compile portable loops for
/// AVX2): a 4 × 4 register transpose, which the compiler does not find on its own.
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
pub(super) fn tag_stride(n_pre: usize) -> usize {
    let ld = n_pre.div_ceil(8) * 8;
    if (ld / 8).is_multiple_of(2) {
        ld + 8
    } else {
        ld
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn data(n: usize, seed: u64) -> Vec<f64> {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(seed);
        (0..n).map(|_| rng.gen_range(-1.0..1.0)).collect()
    }

    /// The plain double loop that [`axpy_transposed`] computes.
    #[allow(clippy::too_many_arguments)]
    fn transposed_reference(k: f64, c: &[f64], w: &mut [f64], n_post: usize, ld: usize, j0: usize, j1: usize) {
        for j in j0..j1 {
            for i in 0..n_post {
                w[j * n_post + i] += k * c[i * ld + j];
            }
        }
    }

    /// Sizes that are and are not multiples of the 4 × 4 tile (n_post = 72 is the model's
    /// N_AC; 400 its N_PC), and column ranges that are full, ragged at either end, empty,
    /// one column wide, and blocks of 4 or 8 that end at the last column (as the deferred
    /// replay's blocks do).
    fn transposed_cases() -> Vec<(usize, usize, usize, usize)> {
        let mut cases = vec![];
        for (n_post, n_pre) in [(1, 1), (3, 5), (4, 4), (5, 9), (7, 37), (8, 16), (72, 400), (72, 13)] {
            let mut ranges =
                vec![(0, n_pre), (1.min(n_pre), n_pre), (0, n_pre - 1), (n_pre - 1, n_pre), (n_pre, n_pre)];
            for width in [4, 8] {
                ranges.extend((0..n_pre).step_by(width).map(|j0| (j0, (j0 + width).min(n_pre))));
            }
            ranges.extend(cases_from(n_pre));
            cases.extend(ranges.into_iter().map(|(j0, j1)| (n_post, n_pre, j0, j1)));
        }
        cases
    }

    /// Ragged ranges inside `0..n_pre`: every start and length below 6.
    fn cases_from(n_pre: usize) -> Vec<(usize, usize)> {
        (0..n_pre.min(6)).flat_map(|j0| (j0..(j0 + 6).min(n_pre + 1)).map(move |j1| (j0, j1))).collect()
    }

    fn check_transposed(name: &str, kernel: impl Fn(f64, &[f64], &mut [f64], usize, usize, usize, usize)) {
        for (n_post, n_pre, j0, j1) in transposed_cases() {
            let ld = tag_stride(n_pre);
            let c = data(n_post * ld, 1);
            let w0 = data(n_post * n_pre, 2);
            let mut w = w0.clone();
            kernel(0.37, &c, &mut w, n_post, ld, j0, j1);
            let mut want = w0.clone();
            transposed_reference(0.37, &c, &mut want, n_post, ld, j0, j1);
            let bad = w.iter().zip(&want).position(|(a, b)| a.to_bits() != b.to_bits());
            assert!(
                bad.is_none(),
                "{name}: {n_post} × {n_pre}, columns {j0}..{j1}: differs at place cell {}, action cell {}",
                bad.unwrap() / n_post,
                bad.unwrap() % n_post
            );
        }
    }

    /// The portable twin alone (the only path without AVX2) equals the plain loop bit for bit.
    #[test]
    fn portable_transposed_axpy_equals_plain_loop() {
        check_transposed("portable", axpy_transposed_portable);
    }

    /// The dispatched kernel (AVX2 tiles and scalar edges where the CPU has AVX2) too.
    #[test]
    fn transposed_axpy_equals_plain_loop() {
        check_transposed("dispatched", axpy_transposed);
    }

    /// `y += k x`, portable twin and dispatched kernel, every length 0..=33 (ragged against
    /// the 4-wide vectors) and sub-slices that do not start at 0.
    #[test]
    fn axpy_adds_k_x() {
        type Axpy = fn(f64, &[f64], &mut [f64]);
        let kernels: [(&str, Axpy); 2] = [("portable", axpy_impl), ("dispatched", axpy)];
        for (name, kernel) in kernels {
            for n in 0..=33 {
                for off in [0, 1, 3] {
                    let x = data(n + off, 3);
                    let mut y = data(n + off, 4);
                    let want: Vec<f64> = y
                        .iter()
                        .zip(&x)
                        .enumerate()
                        .map(|(q, (y, x))| if q < off { *y } else { y + 0.5 * x })
                        .collect();
                    kernel(0.5, &x[off..], &mut y[off..]);
                    assert!(
                        y.iter().zip(&want).all(|(a, b)| a.to_bits() == b.to_bits()),
                        "{name}: n = {n}, offset {off}"
                    );
                }
            }
        }
    }

    #[test]
    fn tag_stride_is_an_odd_number_of_cache_lines() {
        for n in [1, 8, 16, 37, 400, 1600] {
            let ld = tag_stride(n);
            assert!(ld >= n && ld.is_multiple_of(8) && !(ld / 8).is_multiple_of(2), "{n} → {ld}");
        }
    }
}
