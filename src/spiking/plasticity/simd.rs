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

    /// The transposed axpy (AVX2 tiles and scalar edges) equals the plain double loop bit for
    /// bit, for sizes that are and are not multiples of the 4 × 4 tile.
    #[test]
    fn transposed_axpy_equals_plain_loop() {
        for (n_post, n_pre) in [(7, 37), (8, 16), (72, 400), (3, 5)] {
            let ld = tag_stride(n_pre);
            let c = data(n_post * ld, 1);
            let w0 = data(n_post * n_pre, 2);
            let (j0, j1) = (1.min(n_pre), n_pre);
            let mut w = w0.clone();
            axpy_transposed(0.37, &c, &mut w, n_post, ld, j0, j1);
            let mut want = w0.clone();
            for j in j0..j1 {
                for i in 0..n_post {
                    want[j * n_post + i] += 0.37 * c[i * ld + j];
                }
            }
            assert!(w.iter().zip(&want).all(|(a, b)| a.to_bits() == b.to_bits()), "{n_post} × {n_pre}");
        }
    }

    #[test]
    fn axpy_adds_k_x() {
        let x = data(13, 3);
        let mut y = data(13, 4);
        let want: Vec<f64> = y.iter().zip(&x).map(|(y, x)| y + 0.5 * x).collect();
        axpy(0.5, &x, &mut y);
        assert!(y.iter().zip(&want).all(|(a, b)| a.to_bits() == b.to_bits()));
    }

    #[test]
    fn tag_stride_is_an_odd_number_of_cache_lines() {
        for n in [1, 8, 16, 37, 400, 1600] {
            let ld = tag_stride(n);
            assert!(ld >= n && ld.is_multiple_of(8) && !(ld / 8).is_multiple_of(2), "{n} → {ld}");
        }
    }
}
