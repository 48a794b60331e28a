//! The AVX2/FMA register-blocked product behind [`super::matmul`] on x86-64 CPUs with
//! AVX2 and FMA but without AVX-512, for results of up to a few tens of rows.
//!
//! The result `c = a b` (column-major, `a` m x k, `b` k x n) is formed in panels of up to
//! twelve rows (three 4-wide vectors) by four columns: the twelve accumulators, the
//! panel's column of `a` and one broadcast entry of `b` fill the sixteen vector
//! registers, so every entry of `a` is loaded once per four columns of `c` and nothing is
//! packed (nalgebra's GEMM packs both factors, which at these sizes costs as much as the
//! arithmetic). A panel's last vector is loaded masked to the rows that exist.
//!
//! Every entry is `c_ij = fma(a_i,k-1, b_k-1,j, ... fma(a_i1, b_1j, a_i0 b_0j))`: the
//! sum over `p` in order, one rounding per step, as the AVX-512 kernel, so both give the
//! same bits, and `matmul(a, b)' == matmul(b', a')` exactly (the products commute
//! exactly and are summed in the same order), which [`super::gram`] relies on.

use std::arch::x86_64::*;

/// Vector registers of a panel at most (twelve rows).
const MAX_PANEL: usize = 3;

/// `c = a b` with `a` m x k, `b` k x n, `c` m x n, column-major and exactly sized
/// (`a.len() == m k`, `b.len() == k n`, `c.len() == m n`); `c`'s previous contents are
/// overwritten. Nothing happens when a length does not match.
///
/// # Safety
/// The CPU must support AVX2 and FMA.
#[target_feature(enable = "avx2,fma")]
pub(super) unsafe fn matmul(m: usize, k: usize, n: usize, a: &[f64], b: &[f64], c: &mut [f64]) {
    if a.len() != m * k || b.len() != k * n || c.len() != m * n || m == 0 || n == 0 {
        return;
    }
    if k == 0 {
        c.fill(0.0);
        return;
    }
    let vectors = m.div_ceil(4);
    let mut v0 = 0;
    while v0 < vectors {
        // Panels of three vectors, the remainder split evenly (four vectors as two and
        // two, not three and a lone one: fewer partial panels).
        let take = match vectors - v0 {
            4 => 2,
            left => left.min(MAX_PANEL),
        };
        let i0 = 4 * v0;
        let rows = (m - i0).min(4 * take);
        // SAFETY (of the three calls): the slices have the sizes checked above, the
        // panel's rows i0..i0 + rows are inside 0..m, and AVX2/FMA are the caller's
        // guarantee.
        unsafe {
            match take {
                1 => panel::<1>(m, k, n, i0, rows, a, b, c),
                2 => panel::<2>(m, k, n, i0, rows, a, b, c),
                _ => panel::<3>(m, k, n, i0, rows, a, b, c),
            }
        }
        v0 += take;
    }
}

/// Rows `i0..i0 + rows` of `c` (`RB` vectors: `4 (RB - 1) < rows <= 4 RB`), all columns.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
unsafe fn panel<const RB: usize>(
    m: usize,
    k: usize,
    n: usize,
    i0: usize,
    rows: usize,
    a: &[f64],
    b: &[f64],
    c: &mut [f64],
) {
    let lanes = rows - 4 * (RB - 1);
    // Lane l of the last vector is loaded when l < lanes (the sign bit of each mask lane).
    let mask = _mm256_setr_epi64x(
        if lanes > 0 { -1 } else { 0 },
        if lanes > 1 { -1 } else { 0 },
        if lanes > 2 { -1 } else { 0 },
        if lanes > 3 { -1 } else { 0 },
    );
    let mut j = 0;
    while j < n {
        // SAFETY (of the four calls): columns j..j + cols of c and b exist (cols <= n - j).
        unsafe {
            match n - j {
                1 => block::<RB, 1>(m, k, i0, j, lanes, mask, a, b, c),
                2 => block::<RB, 2>(m, k, i0, j, lanes, mask, a, b, c),
                3 => block::<RB, 3>(m, k, i0, j, lanes, mask, a, b, c),
                _ => block::<RB, 4>(m, k, i0, j, lanes, mask, a, b, c),
            }
        }
        j += (n - j).min(4);
    }
}

/// Rows `i0..i0 + 4 (RB - 1) + lanes` by columns `j..j + COLS` of `c`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
unsafe fn block<const RB: usize, const COLS: usize>(
    m: usize,
    k: usize,
    i0: usize,
    j: usize,
    lanes: usize,
    mask: __m256i,
    a: &[f64],
    b: &[f64],
    c: &mut [f64],
) {
    let mut acc = [[_mm256_setzero_pd(); RB]; COLS];
    let (pa, pb) = (a.as_ptr(), b.as_ptr());
    for p in 0..k {
        // SAFETY: column p of a holds rows i0..i0 + 4 (RB - 1) + lanes (<= m); the full
        // vectors end before the last one, which is loaded masked to its `lanes` rows (a
        // masked load touches no memory in the masked-off lanes). b's entries (p, j + cc)
        // exist for cc < COLS.
        unsafe {
            let col = pa.add(p * m + i0);
            let av: [__m256d; RB] = std::array::from_fn(|r| {
                if r + 1 < RB {
                    _mm256_loadu_pd(col.add(4 * r))
                } else {
                    _mm256_maskload_pd(col.add(4 * r), mask)
                }
            });
            for (cc, acc_c) in acc.iter_mut().enumerate() {
                let bv = _mm256_broadcast_sd(&*pb.add((j + cc) * k + p));
                for (acc_cr, &a_r) in acc_c.iter_mut().zip(&av) {
                    *acc_cr = _mm256_fmadd_pd(a_r, bv, *acc_cr);
                }
            }
        }
    }
    for (cc, acc_c) in acc.iter().enumerate() {
        let start = (j + cc) * m + i0;
        let Some(out) = c.get_mut(start..start + 4 * (RB - 1) + lanes) else {
            continue;
        };
        let (full, last) = out.split_at_mut(4 * (RB - 1));
        for (chunk, v) in full.chunks_exact_mut(4).zip(acc_c) {
            // SAFETY: `chunk` is four f64s.
            unsafe { _mm256_storeu_pd(chunk.as_mut_ptr(), *v) };
        }
        store_lanes(last, acc_c[RB - 1]);
    }
}

/// The first `out.len()` (at most four) lanes of `v` into `out`, without touching what
/// follows (a variable-length copy through a stack buffer costs a `memcpy` call).
#[inline(always)]
fn store_lanes(out: &mut [f64], v: __m256d) {
    // SAFETY: each store writes exactly the lanes `out` has room for; the intrinsics need
    // only AVX, which the AVX2 callers have.
    unsafe {
        let p = out.as_mut_ptr();
        let lo = _mm256_castpd256_pd128(v);
        match out.len() {
            4 => _mm256_storeu_pd(p, v),
            3 => {
                _mm_storeu_pd(p, lo);
                _mm_store_sd(p.add(2), _mm256_extractf128_pd::<1>(v));
            }
            2 => _mm_storeu_pd(p, lo),
            1 => _mm_store_sd(p, lo),
            _ => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::testing::sample;
    use crate::math::Mat;
    use crate::rng::SplitMix64;

    /// `a b` summed over `p` in order with one fused multiply-add per step: the kernel's
    /// arithmetic, entry by entry, so the two agree bit for bit.
    fn fused_reference(a: &Mat, b: &Mat) -> Mat {
        Mat::from_fn(a.nrows(), b.ncols(), |i, j| (0..a.ncols()).fold(0.0, |s, p| a[(i, p)].mul_add(b[(p, j)], s)))
    }

    fn run(a: &Mat, b: &Mat) -> Option<Mat> {
        if !(std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")) {
            return None;
        }
        let mut c = Mat::from_element(a.nrows(), b.ncols(), f64::NAN);
        // SAFETY: AVX2 and FMA were detected.
        unsafe { matmul(a.nrows(), a.ncols(), b.ncols(), a.as_slice(), b.as_slice(), c.as_mut_slice()) };
        Some(c)
    }

    /// Largest `|x - y| / (1 + max |y|)`.
    fn relative_error(x: &Mat, y: &Mat) -> f64 {
        (x - y).amax() / (1.0 + y.amax())
    }

    #[test]
    fn matches_nalgebra_and_the_fused_sum_on_every_panel_shape() {
        // Every panel split (1..=7 vectors, with each last-vector fill), every column
        // remainder, inner sizes 1 and odd, and the analysis' shapes.
        let mut shapes = vec![];
        for m in 1..=28 {
            for n in [1, 2, 3, 4, 5, 7, 9] {
                shapes.push((m, [1, 3, 8, 15][m % 4], n));
            }
        }
        shapes.extend([(6, 15, 20), (15, 6, 20), (20, 20, 15), (15, 20, 15), (20, 15, 15), (6, 20, 15), (15, 15, 15)]);
        for (m, k, n) in shapes {
            let (a, b) = (sample(m, k, (m * 31 + k) as u64), sample(k, n, (n * 17 + k) as u64));
            let Some(c) = run(&a, &b) else { return };
            // nalgebra's product may sum or round differently: round-off of k terms.
            let tol = 4.0 * k as f64 * f64::EPSILON;
            assert!(relative_error(&c, &(&a * &b)) <= tol, "{m}x{k} * {k}x{n} against nalgebra");
            assert_eq!(c, fused_reference(&a, &b), "{m}x{k} * {k}x{n}: not the in-order fused sum");
        }
    }

    #[test]
    fn random_shapes_and_scales_satisfy_the_product_identities() {
        // Property checks on random shapes (odd sizes included) and entries spanning
        // magnitudes: (a b)' is b' a' bit for bit, the identity is exact, and the product
        // is linear in b to round-off.
        let mut rng = SplitMix64::new(7);
        let mut dim = |hi: u64| 1 + (rng.next_u64() % hi) as usize;
        for trial in 0..200 {
            let (m, k, n) = (dim(30), dim(40), dim(30));
            let scale = 10f64.powi((trial % 13) - 6);
            let a = sample(m, k, trial as u64) * scale;
            let (b1, b2) = (sample(k, n, 1000 + trial as u64), sample(k, n, 2000 + trial as u64));
            let Some(c1) = run(&a, &b1) else { return };
            let ct = run(&b1.transpose(), &a.transpose()).unwrap();
            assert_eq!(c1.transpose(), ct, "{m}x{k}x{n}: (a b)' != b' a'");
            assert_eq!(run(&Mat::identity(k, k), &b1), Some(b1.clone()), "{k}x{n}: I b != b");
            let (c2, c12) = (run(&a, &b2).unwrap(), run(&a, &(&b1 + &b2)).unwrap());
            let tol = 8.0 * k as f64 * f64::EPSILON * a.amax() * (b1.amax() + b2.amax());
            assert!((&c12 - (&c1 + &c2)).amax() <= tol, "{m}x{k}x{n}: not linear to round-off");
            let want = &a * &b1;
            assert!(relative_error(&c1, &want) <= 4.0 * k as f64 * f64::EPSILON * (1.0 + scale), "{m}x{k}x{n}");
        }
    }

    #[test]
    fn empty_inner_dimension_gives_zeros_and_bad_lengths_are_left_alone() {
        let Some(c) = run(&Mat::zeros(5, 0), &Mat::zeros(0, 3)) else { return };
        assert_eq!(c, Mat::zeros(5, 3));
        let mut out = [f64::NAN; 4];
        // SAFETY: the test ran the kernel above, so the CPU has AVX2 and FMA.
        unsafe { matmul(2, 2, 2, &[1.0; 3], &[1.0; 4], &mut out) };
        assert!(out.iter().all(|x| x.is_nan()), "a factor of the wrong length was read");
    }
}
