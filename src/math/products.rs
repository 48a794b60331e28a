//! Dense products for matrices of a few to a few tens of rows: [`matmul`], register-blocked
//! for up to 24 rows with AVX-512 when the CPU has it, else with AVX2/FMA
//! (`matmul_avx2`), nalgebra's GEMM elsewhere (wasm, older x86), and the exactly
//! symmetric [`gram`] / [`gram_of_rows`].

#[cfg(target_arch = "x86_64")]
use super::isa::{has_avx512, isa, Isa};
use super::{Mat, Real};

/// `a * b` (`a` m x k, `b` k x n; panics on mismatched shapes, as nalgebra's product).
/// On x86-64 CPUs with AVX-512 and up to 24 rows, a register-blocked kernel: the result's
/// columns four at a time, all its rows in up to three 8-wide accumulators each, so
/// every entry of `a` is loaded once per four columns and nothing is packed (nalgebra's
/// GEMM packs both factors, which at these sizes costs as much as the arithmetic).
/// Without AVX-512 but with AVX2/FMA, the same scheme in 4-wide vectors
/// (`matmul_avx2`: the same bits as the AVX-512 kernel) for 6 to 24 rows when every
/// dimension exceeds 5: that is where nalgebra takes matrixmultiply's fused kernel,
/// whose in-order fused sums the AVX2 kernel reproduces bit for bit; with a dimension of
/// 5 or less nalgebra sums unfused, and that product is kept (the report's iterative
/// parts, the best internal forces, turn a changed last bit into changes of ~1e-8).
/// Elsewhere nalgebra's product. The sums run over `k` in order, as nalgebra's.
pub fn matmul(a: &Mat, b: &Mat) -> Mat {
    let (m, k, n) = (a.nrows(), a.ncols(), b.ncols());
    assert_eq!(k, b.nrows(), "matmul: {}x{} times {}x{}", m, k, b.nrows(), n);
    #[cfg(target_arch = "x86_64")]
    if (1..=24).contains(&m) && k > 0 && n > 0 && has_avx512() {
        let mut c = Mat::zeros(m, n);
        let (sa, sb, sc) = (a.as_slice(), b.as_slice(), c.as_mut_slice());
        // SAFETY: AVX-512F was detected; the slices are exactly m x k, k x n and m x n.
        unsafe {
            match m.div_ceil(8) {
                1 => avx512::matmul::<1>(m, k, n, sa, sb, sc),
                2 => avx512::matmul::<2>(m, k, n, sa, sb, sc),
                _ => avx512::matmul::<3>(m, k, n, sa, sb, sc),
            }
        }
        return c;
    }
    #[cfg(target_arch = "x86_64")]
    if (6..=24).contains(&m) && k > 5 && n > 5 && isa() == Isa::Avx2Fma {
        let mut c = Mat::zeros(m, n);
        // SAFETY: AVX2 and FMA were detected; the slices are exactly m x k, k x n and m x n.
        unsafe { super::matmul_avx2::matmul(m, k, n, a.as_slice(), b.as_slice(), c.as_mut_slice()) };
        return c;
    }
    a * b
}

/// Rows up to which [`matmul`] runs its register-blocked kernel for every shape on this
/// CPU, so that dense products may replace the sparse ones and the unfused [`gram`] loop
/// (24 with AVX-512; 0 elsewhere, including AVX2, where the AVX2 kernel only takes the
/// shapes whose bits it keeps).
pub fn blocked_matmul_rows() -> usize {
    #[cfg(target_arch = "x86_64")]
    if has_avx512() {
        return 24;
    }
    0
}

#[cfg(target_arch = "x86_64")]
mod avx512 {
    use std::arch::x86_64::*;

    /// `c = a b` with `a` m x k (`RB` = ceil(m / 8) row blocks), `b` k x n, `c` m x n,
    /// column-major and exactly sized.
    #[target_feature(enable = "avx512f")]
    pub(super) unsafe fn matmul<const RB: usize>(m: usize, k: usize, n: usize, a: &[f64], b: &[f64], c: &mut [f64]) {
        debug_assert!(a.len() == m * k && b.len() == k * n && c.len() == m * n && m.div_ceil(8) == RB);
        // The last row block is masked to the rows that exist (masked loads and stores
        // do not touch the lanes beyond them).
        let masks: [__mmask8; RB] =
            std::array::from_fn(|r| if m >= 8 * (r + 1) { 0xff } else { ((1u16 << (m - 8 * r)) - 1) as __mmask8 });
        let mut j = 0;
        while j < n {
            match n - j {
                1 => block::<RB, 1>(m, k, j, &masks, a, b, c),
                2 => block::<RB, 2>(m, k, j, &masks, a, b, c),
                3 => block::<RB, 3>(m, k, j, &masks, a, b, c),
                _ => block::<RB, 4>(m, k, j, &masks, a, b, c),
            }
            j += (n - j).min(4);
        }
    }

    /// Columns `j..j + COLS` of `c`.
    #[inline(always)]
    unsafe fn block<const RB: usize, const COLS: usize>(
        m: usize,
        k: usize,
        j: usize,
        masks: &[__mmask8; RB],
        a: &[f64],
        b: &[f64],
        c: &mut [f64],
    ) {
        let mut acc = [[_mm512_setzero_pd(); RB]; COLS];
        let (pa, pb) = (a.as_ptr(), b.as_ptr());
        for p in 0..k {
            let av: [__m512d; RB] = std::array::from_fn(|r| _mm512_maskz_loadu_pd(masks[r], pa.add(p * m + 8 * r)));
            for (cc, acc_c) in acc.iter_mut().enumerate() {
                let bv = _mm512_set1_pd(*pb.add((j + cc) * k + p));
                for (acc_cr, &a_r) in acc_c.iter_mut().zip(&av) {
                    *acc_cr = _mm512_fmadd_pd(a_r, bv, *acc_cr);
                }
            }
        }
        let pc = c.as_mut_ptr();
        for (cc, acc_c) in acc.iter().enumerate() {
            for (r, (&acc_cr, &mask)) in acc_c.iter().zip(masks).enumerate() {
                _mm512_mask_storeu_pd(pc.add((j + cc) * m + 8 * r), mask, acc_cr);
            }
        }
    }
}

/// `w' w` (`w` k x n), exactly symmetric: the upper triangle is computed and mirrored,
/// or, where [`matmul`] is register-blocked, `matmul(w', w)`, whose entries `(i, j)` and
/// `(j, i)` are the same products (`w_pi w_pj`, commuted exactly) summed in the same order.
pub fn gram(w: &Mat) -> Mat {
    let (k, n) = w.shape();
    if n <= blocked_matmul_rows() && k > 0 && n > 0 {
        return matmul(&w.transpose(), w);
    }
    let mut out = Mat::zeros(n, n);
    let cols: Vec<&[Real]> = w.as_slice().chunks_exact(k.max(1)).take(n).collect();
    for j in 0..n {
        for i in 0..=j {
            let s: Real = if k == 0 { 0.0 } else { cols[i].iter().zip(cols[j]).map(|(a, b)| a * b).sum() };
            out[(i, j)] = s;
            out[(j, i)] = s;
        }
    }
    out
}

/// `a a'` (`a` n x k), exactly symmetric: [`gram`] of `a'`, without transposing twice
/// where [`matmul`] is register-blocked.
pub fn gram_of_rows(a: &Mat) -> Mat {
    let (n, k) = a.shape();
    if n <= blocked_matmul_rows() && k > 0 && n > 0 {
        return matmul(a, &a.transpose());
    }
    gram(&a.transpose())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::testing::{close, sample};

    #[test]
    fn matmul_matches_nalgebra() {
        // Every row-block count and column remainder of the blocked kernel, the fallback
        // beyond 24 rows, and empty factors.
        for (m, k, n) in [(1, 1, 1), (6, 15, 6), (7, 3, 5), (8, 8, 8), (9, 20, 15), (15, 20, 15), (20, 20, 15)]
            .into_iter()
            .chain([(24, 5, 7), (25, 4, 3), (3, 0, 4), (0, 3, 2), (4, 2, 0)])
        {
            let a = sample(m, k, 11);
            let b = sample(k, n, 12);
            assert!(close(&matmul(&a, &b), &(&a * &b), 1e-14), "{m}x{k} * {k}x{n}");
        }
        assert!(blocked_matmul_rows() == 0 || blocked_matmul_rows() == 24);
        for (k, n) in [(15, 6), (20, 6), (3, 9), (30, 24), (2, 25)] {
            let w = sample(k, n, 13);
            let g = gram(&w);
            assert_eq!(g, g.transpose(), "{k}x{n}: W'W is not exactly symmetric");
            assert!(close(&g, &(w.transpose() * &w), 1e-14));
            let r = gram_of_rows(&w.transpose());
            assert_eq!(r, r.transpose(), "{k}x{n}: W'W by rows is not exactly symmetric");
            assert!(close(&r, &g, 1e-14));
        }
    }
}
