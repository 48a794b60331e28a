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
    let Some(svd) = src.clone().try_svd(true, true, EPS, 10_000) else {
        return full_svd_by_jacobi(a);
    };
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
    let svd = FullSvd { u, sigma, v };
    if decomposes(a, &svd) {
        Some(svd)
    } else {
        full_svd_by_jacobi(a)
    }
}

/// `sqrt(rows cols) max |a_ij|`, an upper bound of `|a|_F` within `sqrt(rows cols)` of it
/// that neither underflows nor overflows where the sum of squares would (entries below
/// ~1e-154 or above ~1e154).
fn frobenius_bound(a: &Mat) -> Real {
    a.amax() * ((a.nrows() * a.ncols()) as Real).sqrt()
}

/// Whether `svd` is an SVD of `a` to working accuracy: `U` and `V` orthonormal and
/// `a v_i = sigma_i u_i` (`0` past `min(rows, cols)`), each to `32 max(rows, cols) eps`
/// relative to [`frobenius_bound`], which a backward-stable SVD meets with room. Together they make it
/// the exact SVD of a matrix near `a`. nalgebra's bidiagonal SVD with vectors fails
/// this on some rank-deficient matrices while reporting success (a rank-one `ones(5, 2)`
/// scaled: `sigma_max` 9% high, `U`'s columns mixed; `ones(11, 10)`: 13.2 for 11).
fn decomposes(a: &Mat, svd: &FullSvd) -> bool {
    let (m, n) = a.shape();
    let k = svd.sigma.len();
    let tol = 32.0 * m.max(n) as Real * EPS;
    let orthonormal = |q: &Mat| {
        let c = q.ncols();
        (q.transpose() * q - Mat::identity(c, c)).iter().all(|x| x.abs() <= tol)
    };
    if !orthonormal(&svd.u) || !orthonormal(&svd.v) {
        return false;
    }
    let bound = tol * frobenius_bound(a);
    let image = a * &svd.v;
    image.column_iter().enumerate().all(|(i, av)| {
        // (Largest entries, not norms: the sums of squares of a matrix far below 1 underflow.)
        let residual = if i < k { (av - svd.u.column(i) * svd.sigma[i]).amax() } else { av.amax() };
        residual <= bound
    })
}

/// [`full_svd`] by one-sided Jacobi on the taller orientation (see
/// [`super::singular_values::jacobi_svd`]), the wide case's right basis completed to
/// `cols x cols`.
fn full_svd_by_jacobi(a: &Mat) -> Option<FullSvd> {
    let (m, n) = a.shape();
    if m >= n {
        let (u, sigma, v) = super::singular_values::jacobi_svd(a)?;
        Some(FullSvd { u, sigma, v })
    } else {
        // a' = U_t diag(sigma) V_t', so a = V_t diag(sigma) U_t'.
        let (ut, sigma, vt) = super::singular_values::jacobi_svd(&a.transpose())?;
        Some(FullSvd { u: vt, sigma, v: super::singular_values::orthonormal_completion(&ut, n) })
    }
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
/// the trailing right and left singular vectors of that same Jacobi SVD of `R`, checked
/// against `a`. The subspaces are Octave's; a basis of a null space of dimension above one
/// is any rotation of another, and these are not its SVD's. Where the QR cannot be used (a non-finite entry,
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
    // N(t) (tn x .) and N(t') (tm x .), each only where wanted.
    let want_short = side == Side::Both || !transposed;
    let want_long = side == Side::Both || transposed;
    // Where R's diagonal does not settle full rank, the SVD of the small R by one-sided
    // Jacobi (whose singular values are accurate where a bidiagonal SVD's can be wrong: a
    // triangular R with zero trailing rows, e.g. `ones(6, 3)`) gives the rank and, for a
    // rank-deficient t, both null spaces at once: `N(R)` and `N(R')` are its trailing right
    // and left singular vectors.
    let svd_of_r = if qr.full_rank_certified(rtol) { None } else { Some(qr.svd_of_r()?) };
    let (rank, smax) = match &svd_of_r {
        None => (tn, 0.0),
        Some((s, _, _)) => {
            let smax = s.first().copied().unwrap_or(0.0);
            (s.iter().filter(|&&x| x > rtol * smax).count(), smax)
        }
    };
    let Some((_, left_r, right_r)) = svd_of_r.filter(|_| rank < tn) else {
        return Some(orient(
            (Mat::zeros(tn, 0), if want_long { qr.trailing_q() } else { Mat::zeros(0, 0) }),
            transposed,
        ));
    };
    let short = if want_short { qr.times_p(&right_r.columns(rank, tn - rank).into_owned()) } else { Mat::zeros(0, 0) };
    let long = if want_long {
        let mut x = Mat::zeros(tm, tm - rank);
        x.view_mut((0, 0), (tn, tn - rank)).copy_from(&left_r.columns(rank, tn - rank));
        for c in 0..tm - tn {
            x[(tn + c, tn - rank + c)] = 1.0;
        }
        qr.times_q(x)
    } else {
        Mat::zeros(0, 0)
    };
    let (right, left) = orient((short, long), transposed);
    // Each null vector x must leave |a x| at the level of the rank's tolerance.
    let bound = 8.0 * rtol * smax + 64.0 * EPS * frobenius_bound(a);
    // (Largest entries, not norms: the sums of squares of a matrix far below 1 underflow.)
    let annihilates = |b: &Mat, x: &Mat| x.ncols() == 0 || (b * x).amax() <= bound;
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

    /// Rank-deficient matrices on which nalgebra's SVD with vectors reports success with
    /// wrong singular values and left vectors (the rank-one ones here, and one in
    /// fourteen of a random sweep of such shapes): `full_svd` is an SVD of each (`U`, `V`
    /// orthonormal, `a V = U diag(sigma)`), its singular values Jacobi's, and `orth` and
    /// `pinv` built on it are the range and the Moore-Penrose inverse.
    #[test]
    fn full_svd_decomposes_rank_deficient_matrices() {
        let rank_one = Mat::from_row_slice(
            5,
            2,
            &[
                0.062065694895538565,
                0.09683459166699811,
                0.1340671566709069,
                0.2091709179125929,
                0.022055252089055555,
                0.034410495745692875,
                0.2496525236181787,
                0.38950663847219236,
                0.20475327396019802,
                0.3194550501655948,
            ],
        );
        let mut rng = crate::rng::Rng::new(11);
        let mut cases = vec![rank_one, Mat::from_element(11, 10, 1.0), Mat::from_element(5, 9, 1.0), Mat::zeros(4, 3)];
        for trial in 0..300 {
            let (m, n) = (1 + trial % 12, 1 + (trial / 12) % 12);
            let r = 1 + trial % m.min(n);
            let b = Mat::from_fn(m, r, |_, _| (rng.next_f64() * 2.0).floor());
            let c = Mat::from_fn(r, n, |_, _| rng.next_f64());
            cases.push(b * c);
        }
        // Far from 1 (where the sums of squares of `|a|_F` underflow or overflow).
        for f in [1e-200, 1e200] {
            let scaled: Vec<Mat> = cases[..40].iter().map(|a| a * f).collect();
            cases.extend(scaled);
        }
        for a in &cases {
            let (m, n) = a.shape();
            let svd = full_svd(a).unwrap();
            let scale = frobenius_bound(a).max(1e-300);
            let k = m.min(n);
            assert_eq!((svd.u.shape(), svd.v.shape(), svd.sigma.len()), ((m, k), (n, n), k));
            assert!((svd.u.transpose() * &svd.u - Mat::identity(k, k)).amax() < 1e-13, "{a}");
            assert!((svd.v.transpose() * &svd.v - Mat::identity(n, n)).amax() < 1e-13, "{a}");
            for i in 0..n {
                let want = if i < k { svd.u.column(i) * svd.sigma[i] } else { crate::math::Vector::zeros(m) };
                assert!((a * svd.v.column(i) - want).amax() <= 1e-13 * scale, "column {i} of\n{a}");
            }
            let jacobi = crate::math::singular_values_jacobi(a).unwrap();
            for (s, j) in svd.sigma.iter().zip(&jacobi) {
                assert!((s - j).abs() <= 1e-13 * scale, "{:?} against {jacobi:?}", svd.sigma);
            }
            // The range: orth's columns span a's (a = Q Q' a) and no more (as many as its rank).
            let q = orth_default_tol(a).unwrap();
            assert!((&q * (q.transpose() * a) - a).amax() <= 1e-13 * scale, "{a}");
            assert_eq!(q.ncols(), rank_default_tol(a).unwrap());
            // The four Penrose conditions.
            let x = pinv_default_tol(a).unwrap();
            let (ax, xa) = (a * &x, &x * a);
            assert!((&ax * a - a).amax() <= 1e-12 * scale, "{a}");
            assert!((&xa * &x - &x).amax() <= 1e-12 * frobenius_bound(&x).max(1e-300));
            assert!((&ax - ax.transpose()).amax() <= 1e-12 && (&xa - xa.transpose()).amax() <= 1e-12);
        }
    }

    /// The Jacobi SVD itself: an SVD of tall matrices of full and deficient rank, at
    /// ordinary scale and near both ends of the range, a zero singular value completed to
    /// an orthonormal `U`; wide and non-finite input refused.
    #[test]
    fn the_jacobi_svd_decomposes() {
        let mut rng = crate::rng::Rng::new(5);
        let mut random = |m: usize, n: usize| Mat::from_fn(m, n, |_, _| 2.0 * rng.next_f64() - 1.0);
        let low = random(9, 2) * random(2, 6);
        let mut cases = vec![random(7, 7), random(12, 5), low.clone(), &low * 1e-300, &low * 1e300, Mat::zeros(3, 2)];
        cases.push(Mat::from_element(6, 3, 1.0));
        for t in &cases {
            let (m, n) = t.shape();
            let (u, sigma, v) = super::super::singular_values::jacobi_svd(t).unwrap();
            assert_eq!((u.shape(), v.shape(), sigma.len()), ((m, n), (n, n), n));
            assert!(sigma.windows(2).all(|w| w[0] >= w[1]), "{sigma:?}");
            assert!((u.transpose() * &u - Mat::identity(n, n)).amax() < 1e-14);
            assert!((v.transpose() * &v - Mat::identity(n, n)).amax() < 1e-14);
            let recomposed = &u * Mat::from_diagonal(&crate::math::Vector::from_vec(sigma.clone())) * v.transpose();
            assert!((recomposed - t).amax() <= 1e-14 * t.amax().max(1e-300) * 8.0, "{t}");
        }
        assert!(super::super::singular_values::jacobi_svd(&random(2, 3)).is_none());
        assert!(super::super::singular_values::jacobi_svd(&Mat::from_element(3, 2, f64::NAN)).is_none());
    }

    /// Columns far below the others (their squares subnormal), entries spanning 1e-300 to
    /// 1e235, entries whose squares overflow: an SVD still comes back, `U` and `V` orthonormal,
    /// `a V = U diag(sigma)` to round-off of the largest entry.
    #[test]
    fn full_svd_holds_at_the_ends_of_the_range() {
        let mut tiny_last = Mat::from_element(11, 10, 1.0);
        for i in 0..11 {
            tiny_last[(i, 9)] = 1e-160 * (i + 1) as Real;
        }
        let mut tiny_three = Mat::from_element(11, 10, 1.0);
        for i in 0..11 {
            for j in 7..10 {
                tiny_three[(i, j)] = 1e-160 * ((i * (j + 2)) % 7) as Real - 1e-160;
            }
        }
        let mut rng = crate::rng::Rng::new(3);
        let spread = Mat::from_fn(6, 5, |_, j| (rng.next_f64() - 0.5) * [1e235, 1.0, 1e-235, 1e120, 1e-300][j]);
        let cases = [
            Mat::from_column_slice(2, 2, &[-2e-151, -1e-151, -1e-312, 0.0]),
            tiny_last,
            tiny_three,
            spread.clone(),
            spread.transpose(),
            Mat::from_element(11, 10, 1e160),
        ];
        for a in &cases {
            let (m, n) = a.shape();
            let k = m.min(n);
            let svd = full_svd(a).unwrap_or_else(|| panic!("no SVD of\n{a}"));
            assert!((svd.u.transpose() * &svd.u - Mat::identity(k, k)).amax() < 1e-13, "{a}");
            assert!((svd.v.transpose() * &svd.v - Mat::identity(n, n)).amax() < 1e-13, "{a}");
            for i in 0..k {
                let residual = (a * svd.v.column(i) - svd.u.column(i) * svd.sigma[i]).amax();
                assert!(residual <= 1e-13 * frobenius_bound(a), "column {i}: {residual:e} in\n{a}");
            }
            assert!(singular_values(a).is_some());
        }
        let jacobi = super::super::singular_values::jacobi_svd(&cases[0]).unwrap();
        assert!((jacobi.0.transpose() * &jacobi.0 - Mat::identity(2, 2)).amax() < 1e-15);
        // sqrt(110) 1e160, which the bidiagonal SVD gave as 12.6 1e160.
        let ones = full_svd(&cases[5]).unwrap();
        assert!((ones.sigma[0] / 1e160 - 110f64.sqrt()).abs() < 1e-13);
    }
}
