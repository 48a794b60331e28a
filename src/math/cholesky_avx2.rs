//! The Cholesky factorisation behind [`super::Cholesky::new`] on x86-64 CPUs with AVX2:
//! the left-looking column algorithm nalgebra runs, with each column's rows in 4-wide
//! vectors and the updates from every earlier column applied while they are in registers.
//!
//! Entry `(i, j)` (`i >= j`) goes through exactly nalgebra's operations in its order:
//! `a_ij <- a_ij - l_jk l_ik` for `k = 0..j` (the product rounded, then the difference:
//! no fused multiply-add), then `l_jj = sqrt(a_jj)` and `l_ij = a_ij / l_jj`. So the
//! factor is nalgebra's to the last bit; only the loops are reordered (nalgebra sweeps
//! one earlier column over all rows at a time, loading and storing the column each time).

use std::arch::x86_64::*;

/// Factorises the column-major n x n `a` in place (`a.len() == n n`; its lower triangle
/// is read and replaced by `L`, the strict upper triangle is left as it was). `false`
/// when a pivot is zero, negative or not a number (nalgebra's refusals), or the length
/// does not match; `a` is then partly overwritten.
///
/// # Safety
/// The CPU must support AVX2.
#[target_feature(enable = "avx2")]
pub(super) unsafe fn factor_in_place(n: usize, a: &mut [f64]) -> bool {
    if a.len() != n * n {
        return false;
    }
    for j in 0..n {
        // Rows j..n of column j, updated by columns 0..j: whole vectors of four rows
        // first, up to four vectors at a time (independent chains), then the remaining
        // rows one by one.
        let mut i = j;
        while i + 4 <= n {
            let vectors = ((n - i) / 4).min(4);
            // SAFETY (of the four calls): rows i..i + 4 vectors of every column exist
            // (i + 4 vectors <= n) and AVX2 is the caller's guarantee.
            unsafe {
                match vectors {
                    1 => update_rows::<1>(n, j, i, a),
                    2 => update_rows::<2>(n, j, i, a),
                    3 => update_rows::<3>(n, j, i, a),
                    _ => update_rows::<4>(n, j, i, a),
                }
            }
            i += 4 * vectors;
        }
        for r in i..n {
            let mut s = a[j * n + r];
            for k in 0..j {
                s -= a[k * n + j] * a[k * n + r];
            }
            a[j * n + r] = s;
        }
        let d = a[j * n + j];
        // nalgebra's test: a zero pivot, or one whose square root cannot be taken.
        if d == 0.0 || d.is_nan() || d < 0.0 {
            return false;
        }
        let root = d.sqrt();
        a[j * n + j] = root;
        for x in a[j * n + j + 1..j * n + n].iter_mut() {
            *x /= root;
        }
    }
    true
}

/// Rows `i..i + 4 V` of column `j` less the products of columns `0..j` (row `j` of `L`
/// times their rows), each entry's updates in order of the column.
#[inline(always)]
unsafe fn update_rows<const V: usize>(n: usize, j: usize, i: usize, a: &mut [f64]) {
    let p = a.as_mut_ptr();
    // SAFETY: every address is (column c <= j) * n + (row in i..i + 4 V <= n) or the
    // entry (j, k), inside the n x n slice.
    unsafe {
        let mut acc: [__m256d; V] = std::array::from_fn(|v| _mm256_loadu_pd(p.add(j * n + i + 4 * v)));
        for k in 0..j {
            let f = _mm256_broadcast_sd(&*p.add(k * n + j));
            for (v, acc_v) in acc.iter_mut().enumerate() {
                *acc_v = _mm256_sub_pd(*acc_v, _mm256_mul_pd(f, _mm256_loadu_pd(p.add(k * n + i + 4 * v))));
            }
        }
        for (v, acc_v) in acc.iter().enumerate() {
            _mm256_storeu_pd(p.add(j * n + i + 4 * v), *acc_v);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::testing::sample;
    use crate::math::Mat;
    use crate::rng::SplitMix64;

    fn run(a: &Mat) -> Option<Option<Vec<f64>>> {
        if !std::arch::is_x86_feature_detected!("avx2") {
            return None;
        }
        let mut l = a.as_slice().to_vec();
        // SAFETY: AVX2 was detected.
        let ok = unsafe { factor_in_place(a.nrows(), &mut l) };
        Some(ok.then_some(l))
    }

    fn spd(n: usize, seed: u64, shift: f64) -> Mat {
        let w = sample(n + 2, n, seed);
        w.transpose() * &w + Mat::identity(n, n) * shift
    }

    #[test]
    fn factor_is_nalgebras_bit_for_bit() {
        // Every vector count and remainder of a column (orders 1..=33), with conditions
        // from mild to ~1e12.
        for n in 1..=33 {
            for (seed, shift) in [(1, 1.0), (2, 1e-3), (3, 1e-9)] {
                let a = spd(n, seed + 10 * n as u64, shift);
                let Some(got) = run(&a) else { return };
                let want = a.clone().cholesky().map(|c| c.unpack_dirty());
                match (got, want) {
                    (Some(l), Some(w)) => assert_eq!(l.as_slice(), w.as_slice(), "n = {n}, shift {shift}"),
                    (got, want) => panic!("n = {n}: kernel {} nalgebra {}", got.is_some(), want.is_some()),
                }
            }
        }
    }

    #[test]
    fn reconstructs_random_matrices_and_refuses_indefinite_ones() {
        // Properties on random orders: L L' = A to round-off of the order and the
        // condition, and a matrix with a negative direction is refused as nalgebra does.
        let mut rng = SplitMix64::new(3);
        for trial in 0..100 {
            let n = 1 + (rng.next_u64() % 40) as usize;
            let a = spd(n, 500 + trial, 0.5);
            let Some(Some(l)) = run(&a) else { return };
            let l = Mat::from_fn(n, n, |i, j| if i >= j { l[j * n + i] } else { 0.0 });
            let tol = 8.0 * n as f64 * f64::EPSILON * a.amax();
            assert!((&l * l.transpose() - &a).amax() <= tol, "n = {n}: L L' != A");
            let mut indefinite = a.clone();
            let k = (rng.next_u64() % n as u64) as usize;
            indefinite[(k, k)] = -1.0 - a.amax() * n as f64;
            assert_eq!(run(&indefinite), Some(None), "n = {n}: an indefinite matrix was factorised");
            assert!(indefinite.clone().cholesky().is_none());
        }
        let mut nan = Mat::identity(3, 3);
        nan[(2, 2)] = f64::NAN;
        assert_eq!(run(&nan), Some(None));
        assert_eq!(run(&Mat::zeros(2, 2)), Some(None));
        // SAFETY: the calls above ran, so the CPU has AVX2.
        assert!(!unsafe { factor_in_place(3, &mut [1.0; 8]) }, "a slice of the wrong length was accepted");
    }
}
