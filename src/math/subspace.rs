//! SVD-based subspaces with explicit tolerances: the full SVD, rank, null space, range
//! basis, pseudo-inverse and principal angles. The `*_default_tol` variants use Octave's
//! default `max(rows, cols) * sigma_max * eps`, which is what the reference cases used.

use super::{all_finite, Mat, Real, EPS};

/// Singular values and the full right singular basis of `a` (rows x cols).
///
/// nalgebra's SVD is thin; a wide matrix is padded with zero rows to a square one so
/// that `v` is the complete `cols x cols` orthogonal matrix. Singular values are
/// returned in decreasing order, `min(rows, cols)` of them (padding zeros dropped), and
/// the columns of `v` follow that order (the trailing ones span the null space).
pub struct FullSvd {
    /// Left singular vectors, `rows x min(rows, cols)`.
    pub u: Mat,
    /// Singular values, decreasing, length `min(rows, cols)`.
    pub sigma: Vec<Real>,
    /// Right singular vectors, `cols x cols` (complete basis).
    pub v: Mat,
}

/// Full SVD (see [`FullSvd`]). Returns `None` if the decomposition fails to converge
/// or `a` holds a non-finite entry.
pub fn full_svd(a: &Mat) -> Option<FullSvd> {
    if !all_finite(a) {
        return None;
    }
    let (m, n) = a.shape();
    let k = m.min(n);
    if n == 0 {
        return Some(FullSvd { u: Mat::zeros(m, 0), sigma: vec![], v: Mat::zeros(0, 0) });
    }
    let padded;
    let src = if m < n {
        padded = {
            let mut p = Mat::zeros(n, n);
            p.view_mut((0, 0), (m, n)).copy_from(a);
            p
        };
        &padded
    } else {
        a
    };
    let svd = src.clone().try_svd(true, true, EPS, 10_000)?;
    let u_all = svd.u?;
    let vt = svd.v_t?;
    let s = svd.singular_values;
    // Sort decreasing (nalgebra does not promise an order).
    let mut idx: Vec<usize> = (0..s.len()).collect();
    idx.sort_by(|&i, &j| s[j].total_cmp(&s[i]));
    let mut v = Mat::zeros(n, n);
    for (c, &i) in idx.iter().enumerate() {
        v.set_column(c, &vt.row(i).transpose());
    }
    let mut u = Mat::zeros(m, k);
    let mut sigma = Vec::with_capacity(k);
    for (c, &i) in idx.iter().take(k).enumerate() {
        sigma.push(s[i]);
        let col = u_all.column(i);
        u.set_column(c, &col.rows(0, m));
    }
    Some(FullSvd { u, sigma, v })
}

/// Singular values of `a`, decreasing.
pub fn singular_values(a: &Mat) -> Option<Vec<Real>> {
    if !all_finite(a) {
        return None;
    }
    if a.nrows() == 0 || a.ncols() == 0 {
        return Some(vec![]);
    }
    let mut s: Vec<Real> = a.clone().try_svd(false, false, EPS, 10_000)?.singular_values.iter().copied().collect();
    s.sort_by(|a, b| b.total_cmp(a));
    Some(s)
}

/// Octave's default rank tolerance `max(rows, cols) * sigma_max * eps`.
pub fn default_tol(a: &Mat, sigma_max: Real) -> Real {
    // sigma_max * eps first: near the top of the range, max(rows, cols) * sigma_max overflows.
    sigma_max * EPS * a.nrows().max(a.ncols()) as Real
}

/// Number of singular values above `tol`.
pub fn rank(a: &Mat, tol: Real) -> Option<usize> {
    Some(singular_values(a)?.iter().filter(|&&s| s > tol).count())
}

/// Rank with Octave's default tolerance.
pub fn rank_default_tol(a: &Mat) -> Option<usize> {
    let s = singular_values(a)?;
    let tol = default_tol(a, s.first().copied().unwrap_or(0.0));
    Some(s.iter().filter(|&&x| x > tol).count())
}

/// Orthonormal basis (columns, `cols x k`) of the null space of `a` (rows x cols):
/// the right singular vectors whose singular value is `<= tol` (plus those beyond
/// `min(rows, cols)`).
pub fn null_space(a: &Mat, tol: Real) -> Option<Mat> {
    let svd = full_svd(a)?;
    let r = svd.sigma.iter().filter(|&&s| s > tol).count();
    let n = a.ncols();
    Some(svd.v.columns(r, n - r).into_owned())
}

/// Null space with Octave's default tolerance (`cols x k`, orthonormal). The same
/// subspace as Octave's `null`, not necessarily the same basis: see
/// [`null_spaces_default_tol`].
pub fn null_space_default_tol(a: &Mat) -> Option<Mat> {
    match null_spaces_by_qr(a, Side::Right) {
        Some((right, _)) => Some(right),
        None => null_space_of_svd(a),
    }
}

/// `N(a)` (`cols x k`) and `N(a')` (`rows x k'`), orthonormal, with Octave's default
/// tolerance `max(rows, cols) sigma_max eps` and one rank for both (`a` and `a'` share
/// their singular values), so `k' = rows - cols + k`. Both come from one column-pivoted
/// Householder QR of the taller orientation `t = Q R P'` of `a`: the rank from `R`'s
/// diagonal where that settles it (the usual case: a grasp matrix, a hand Jacobian away
/// from singular postures) or else from `R`'s singular values (one-sided Jacobi); then
/// `N(t) = P N(R)` and `N(t') = Q [N(R'); 0] + span(Q's last columns)`, `N(R)` and `N(R')`
/// the trailing right singular vectors of `R` and `R'`, checked against `a`. The subspaces
/// are Octave's; a basis of a null space of dimension above one is any rotation of
/// another, and these are not its SVD's. Where the QR cannot be used (a non-finite entry,
/// Jacobi or an SVD not converged, the check failed) both are the trailing right singular
/// vectors of the full SVDs, as Octave's `null`.
pub fn null_spaces_default_tol(a: &Mat) -> Option<(Mat, Mat)> {
    match null_spaces_by_qr(a, Side::Both) {
        Some(both) => Some(both),
        None => {
            // One rank for both: the right null space's.
            let right = null_space_of_svd(a)?;
            let rank = a.ncols() - right.ncols();
            let left = full_svd(&a.transpose())?.v.columns(rank, a.nrows() - rank).into_owned();
            Some((right, left))
        }
    }
}

/// Which null spaces [`null_spaces_by_qr`] builds (the other is left 0 x 0).
#[derive(Clone, Copy, PartialEq)]
enum Side {
    Right,
    Both,
}

/// `(N(a), N(a'))` by the QR of the taller orientation (see [`null_spaces_default_tol`]);
/// `None` when the QR, Jacobi or an SVD fails, or the null vectors found do not
/// annihilate `a` (the caller takes the SVD of `a`).
fn null_spaces_by_qr(a: &Mat, side: Side) -> Option<(Mat, Mat)> {
    let (m, n) = a.shape();
    let (qr, transposed) = super::singular_values::PivotedQr::of_taller(a)?;
    let (tm, tn) = (qr.rows(), m.min(n));
    // Octave's tolerance relative to sigma_max; R's diagonal usually settles the rank,
    // else the SVD of the small R (which a rank-deficient t needs for its null vectors).
    let rtol = m.max(n) as Real * EPS;
    let (rank, smax) = if qr.full_rank_certified(rtol) {
        (tn, None)
    } else {
        // R's singular values by one-sided Jacobi (accurate where nalgebra's SVD with
        // vectors is not: a triangular R with zero trailing rows, e.g. `ones(6, 3)`).
        let s = qr.singular_values()?;
        let smax = s.first().copied().unwrap_or(0.0);
        (s.iter().filter(|&&x| x > rtol * smax).count(), Some(smax))
    };
    // N(t) (tn x .) and N(t') (tm x .), each only where wanted.
    let want_short = side == Side::Both || !transposed;
    let want_long = side == Side::Both || transposed;
    if rank == tn {
        return Some(orient(
            (Mat::zeros(tn, 0), if want_long { qr.trailing_q() } else { Mat::zeros(0, 0) }),
            transposed,
        ));
    }
    // Rank-deficient: the null vectors of R and R', each as the trailing right singular
    // vectors of its own SVD (the right ones only: nalgebra's left singular vectors of such
    // an R can be wrong), then checked against the matrix.
    let r = qr.r();
    let short =
        if want_short { qr.times_p(&full_svd(&r)?.v.columns(rank, tn - rank).into_owned()) } else { Mat::zeros(0, 0) };
    let long = if want_long {
        let mut x = Mat::zeros(tm, tm - rank);
        x.view_mut((0, 0), (tn, tn - rank)).copy_from(&full_svd(&r.transpose())?.v.columns(rank, tn - rank));
        for c in 0..tm - tn {
            x[(tn + c, tn - rank + c)] = 1.0;
        }
        qr.times_q(x)
    } else {
        Mat::zeros(0, 0)
    };
    let (right, left) = orient((short, long), transposed);
    // Each null vector x must leave |a x| at the level of the rank's tolerance.
    let bound = 8.0 * rtol * smax.unwrap_or(0.0) + 64.0 * EPS * a.norm();
    let annihilates = |b: &Mat, x: &Mat| x.ncols() == 0 || (b * x).column_iter().all(|c| c.norm() <= bound);
    (annihilates(a, &right) && annihilates(&a.transpose(), &left)).then_some((right, left))
}

/// `(N(a), N(a'))` from `(N(t), N(t'))`, `t` being `a` or, when `transposed`, `a'`.
fn orient((short, long): (Mat, Mat), transposed: bool) -> (Mat, Mat) {
    if transposed {
        (long, short)
    } else {
        (short, long)
    }
}

/// The trailing right singular vectors of the full SVD (Octave's `null`).
fn null_space_of_svd(a: &Mat) -> Option<Mat> {
    let svd = full_svd(a)?;
    let tol = default_tol(a, svd.sigma.first().copied().unwrap_or(0.0));
    let r = svd.sigma.iter().filter(|&&s| s > tol).count();
    let n = a.ncols();
    Some(svd.v.columns(r, n - r).into_owned())
}

/// Orthonormal basis (columns, `rows x k`) of the range of `a`: left singular vectors
/// with singular value above `tol`.
pub fn orth(a: &Mat, tol: Real) -> Option<Mat> {
    let svd = full_svd(a)?;
    let r = svd.sigma.iter().filter(|&&s| s > tol).count();
    Some(svd.u.columns(0, r).into_owned())
}

/// Range basis with Octave's default tolerance.
pub fn orth_default_tol(a: &Mat) -> Option<Mat> {
    let svd = full_svd(a)?;
    let tol = default_tol(a, svd.sigma.first().copied().unwrap_or(0.0));
    let r = svd.sigma.iter().filter(|&&s| s > tol).count();
    Some(svd.u.columns(0, r).into_owned())
}

/// Moore-Penrose pseudo-inverse (`cols x rows`), singular values `<= tol` treated as 0.
pub fn pinv(a: &Mat, tol: Real) -> Option<Mat> {
    let (m, n) = a.shape();
    if m == 0 || n == 0 {
        return Some(Mat::zeros(n, m));
    }
    let svd = full_svd(a)?;
    Some(pinv_of_svd(&svd, tol, m, n))
}

/// Pseudo-inverse with Octave's default tolerance.
pub fn pinv_default_tol(a: &Mat) -> Option<Mat> {
    let (m, n) = a.shape();
    if m == 0 || n == 0 {
        return Some(Mat::zeros(n, m));
    }
    let svd = full_svd(a)?;
    let tol = default_tol(a, svd.sigma.first().copied().unwrap_or(0.0));
    Some(pinv_of_svd(&svd, tol, m, n))
}

/// `V diag(1/sigma) U'` over the singular values above `tol` (`n x m` for an `m x n`
/// matrix).
fn pinv_of_svd(svd: &FullSvd, tol: Real, m: usize, n: usize) -> Mat {
    let mut out = Mat::zeros(n, m);
    for (i, &s) in svd.sigma.iter().enumerate() {
        if s > tol {
            let (v, u) = (svd.v.column(i), svd.u.column(i));
            for (c, &uc) in u.iter().enumerate() {
                out.column_mut(c).axpy(uc / s, &v, 1.0);
            }
        }
    }
    out
}

/// Principal angles' cosines between the column spaces of two matrices with
/// orthonormal columns: the singular values of `a' b`. Two equal subspaces give all 1.
pub fn subspace_cosines(a: &Mat, b: &Mat) -> Option<Vec<Real>> {
    singular_values(&(a.transpose() * b))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn null_space_of_wide_matrix_is_complete() {
        let a = Mat::from_row_slice(2, 4, &[1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0]);
        let n = null_space_default_tol(&a).unwrap();
        assert_eq!(n.shape(), (4, 2));
        assert!((&a * &n).amax() < 1e-14);
        assert!((n.transpose() * &n - Mat::identity(2, 2)).amax() < 1e-14);
    }

    /// Both null spaces by the QR agree with the SVD's as subspaces (same dimension,
    /// orthonormal, annihilated), for tall, wide and square matrices of full rank (`R`'s
    /// diagonal) and for rank-deficient, zero and empty ones (the SVD of `R`); a NaN is
    /// refused.
    #[test]
    fn null_spaces_by_qr_are_the_svds() {
        let mut rng = crate::rng::Rng::new(7);
        let mut random = |m: usize, n: usize| Mat::from_fn(m, n, |_, _| 2.0 * rng.next_f64() - 1.0);
        let mut cases = vec![];
        for (m, n) in [(6, 15), (15, 6), (15, 16), (16, 15), (7, 7), (1, 4), (4, 1), (22, 15)] {
            cases.push(random(m, n));
        }
        // Rank 3 in 6 x 9 and 9 x 6; a zero matrix; empty ones.
        let low = random(6, 3) * random(3, 9);
        cases.push(low.transpose());
        cases.push(low);
        cases.push(Mat::zeros(3, 5));
        cases.push(Mat::zeros(0, 4));
        cases.push(Mat::zeros(4, 0));
        for a in &cases {
            let (right, left) = null_spaces_default_tol(a).unwrap();
            // One rank for both: dim N(a') = rows - (cols - dim N(a)).
            assert_eq!(left.ncols() + a.ncols(), a.nrows() + right.ncols());
            for (x, b) in [(&right, a.clone()), (&left, a.transpose())] {
                let svd = null_space_of_svd(&b).unwrap();
                assert_eq!(x.shape(), svd.shape(), "{}x{}", a.nrows(), a.ncols());
                if x.ncols() == 0 {
                    continue;
                }
                assert!((x.transpose() * x - Mat::identity(x.ncols(), x.ncols())).amax() < 1e-13);
                assert!((&b * x).amax() < 1e-13 * b.amax().max(1.0));
                let cos = subspace_cosines(x, &svd).unwrap();
                assert!(cos.iter().all(|c| (c - 1.0).abs() < 1e-12), "{cos:?}");
            }
            assert_eq!(null_space_default_tol(a).unwrap().shape(), right.shape());
        }
        // Cases nalgebra's SVD with vectors gets wrong on the triangular R (its left
        // singular vectors), and a column whose remainder is below 1e-154 of the largest
        // entry (its squares subnormal): both null spaces exact and orthonormal.
        let s = 1e-160;
        for a in [
            Mat::from_element(6, 3, 1.0),
            Mat::from_element(3, 6, 1.0),
            Mat::from_row_slice(3, 2, &[1.0, 0.3 * s, 0.5, -0.7 * s, 0.25, 0.9 * s]),
        ] {
            let (right, left) = null_spaces_default_tol(&a).unwrap();
            for (x, b) in [(&right, a.clone()), (&left, a.transpose())] {
                let svd = null_space_of_svd(&b).unwrap();
                assert_eq!(x.ncols(), svd.ncols(), "{a}");
                assert!((x.transpose() * x - Mat::identity(x.ncols(), x.ncols())).amax() < 1e-13, "{a}");
                assert!((&b * x).amax() < 1e-13 * b.amax(), "{a}: {}", (&b * x).amax());
            }
        }
        // Octave's tolerance near the top of the range (it overflowed to infinity, every
        // singular value below it).
        let huge = random(22, 15) * 1e307;
        assert_eq!(rank_default_tol(&huge), Some(15));
        assert_eq!(null_space_default_tol(&huge).unwrap().ncols(), 0);
        let mut nan = random(3, 5);
        nan[(1, 2)] = f64::NAN;
        assert!(null_spaces_default_tol(&nan).is_none());
        assert!(null_space_default_tol(&nan).is_none());
    }

    #[test]
    fn pinv_inverts_full_rank_tall() {
        let a = Mat::from_row_slice(3, 2, &[1.0, 2.0, 3.0, 4.0, 5.0, 7.0]);
        let p = pinv_default_tol(&a).unwrap();
        assert!((&p * &a - Mat::identity(2, 2)).amax() < 1e-12);
    }
}
