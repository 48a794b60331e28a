//! Numerical aliases and helpers shared by the whole core.
//!
//! Everything is `f64`. Every rank decision takes an explicit tolerance; the
//! `*_default_tol` helpers reproduce Octave's `rank/null/orth/pinv` default
//! `max(rows, cols) * sigma_max * eps`, which is what the reference cases used.

pub mod dense;

use nalgebra::{DMatrix, DVector, Matrix3, Matrix4, Vector3};

/// The scalar of the core.
pub type Real = f64;
/// A dynamically sized matrix (rows x cols).
pub type Mat = DMatrix<Real>;
/// A dynamically sized column vector.
pub type Vector = DVector<Real>;
/// A 3-vector (points, directions).
pub type Vec3 = Vector3<Real>;
/// A 3x3 matrix (rotations, stiffness blocks).
pub type Mat3 = Matrix3<Real>;
/// A 4x4 homogeneous transform.
pub type Mat4 = Matrix4<Real>;

/// Machine epsilon of `Real`.
pub const EPS: Real = f64::EPSILON;

/// The skew-symmetric matrix `[v]x`, so that `skew(a) * b = a x b`.
pub fn skew(v: &Vec3) -> Mat3 {
    Mat3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// Rotation part (3x3) of a homogeneous transform.
pub fn rotation(t: &Mat4) -> Mat3 {
    t.fixed_view::<3, 3>(0, 0).into_owned()
}

/// Translation part of a homogeneous transform.
pub fn translation(t: &Mat4) -> Vec3 {
    Vec3::new(t[(0, 3)], t[(1, 3)], t[(2, 3)])
}

/// Homogeneous transform from a rotation and a translation.
pub fn homogeneous(r: &Mat3, p: &Vec3) -> Mat4 {
    let mut t = Mat4::identity();
    t.fixed_view_mut::<3, 3>(0, 0).copy_from(r);
    t[(0, 3)] = p.x;
    t[(1, 3)] = p.y;
    t[(2, 3)] = p.z;
    t
}

/// Rotation by `angle` (rad) about the unit `axis` (Rodrigues).
pub fn axis_angle(axis: &Vec3, angle: Real) -> Mat3 {
    let k = skew(axis);
    Mat3::identity() + k * angle.sin() + k * k * (1.0 - angle.cos())
}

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
    a.nrows().max(a.ncols()) as Real * sigma_max * EPS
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

/// Null space with Octave's default tolerance.
pub fn null_space_default_tol(a: &Mat) -> Option<Mat> {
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
    let mut out = Mat::zeros(n, m);
    for (i, &s) in svd.sigma.iter().enumerate() {
        if s > tol {
            out += (svd.v.column(i) / s) * svd.u.column(i).transpose();
        }
    }
    Some(out)
}

/// Pseudo-inverse with Octave's default tolerance.
pub fn pinv_default_tol(a: &Mat) -> Option<Mat> {
    let s = singular_values(a)?;
    pinv(a, default_tol(a, s.first().copied().unwrap_or(0.0)))
}

/// Reciprocal condition estimate used to refuse solving with a numerically singular
/// square matrix: `sigma_min / sigma_max` (0 for an empty or zero matrix).
pub fn inverse_condition(a: &Mat) -> Real {
    match singular_values(a) {
        Some(s) if !s.is_empty() && s[0] > 0.0 => s[s.len() - 1] / s[0],
        _ => 0.0,
    }
}

/// Solves `a x = b` for square `a` by LU; `None` when `a` is singular to `rcond_min`
/// (checked as `sigma_min / sigma_max`), not square, or non-finite.
pub fn solve(a: &Mat, b: &Mat, rcond_min: Real) -> Option<Mat> {
    if !a.is_square() || a.nrows() != b.nrows() {
        return None;
    }
    if a.nrows() == 0 {
        return Some(Mat::zeros(0, b.ncols()));
    }
    if inverse_condition(a) <= rcond_min {
        return None;
    }
    let x = a.clone().lu().solve(b)?;
    all_finite(&x).then_some(x)
}

/// A Cholesky factorisation of a symmetric positive definite matrix, refused when its
/// pivots show it numerically singular: `(min L_ii / max L_ii)^2 <= rcond_min` (an upper
/// bound of the reciprocal condition number, cheap compared with an SVD).
pub struct Spd(dense::Cholesky);

impl Spd {
    /// Factorises `a` (its lower triangle is used); `None` when it is not positive
    /// definite to a pivot-based reciprocal condition above `rcond_min`.
    pub fn new(a: &Mat, rcond_min: Real) -> Option<Spd> {
        let f = Spd(dense::Cholesky::new(a)?);
        if f.0.size() > 0 && f.rcond_estimate() <= rcond_min {
            return None;
        }
        Some(f)
    }

    /// `a^-1 b`; `None` if the result is not finite or `b` has the wrong number of rows.
    pub fn solve(&self, b: &Mat) -> Option<Mat> {
        self.0.solve(b).filter(all_finite)
    }

    /// `a^-1 diag(d)`; `None` if the result is not finite or `d` has the wrong length.
    pub fn solve_diagonal(&self, d: &[Real]) -> Option<Mat> {
        self.0.solve_diagonal(d).filter(all_finite)
    }

    /// Order n of the factorised matrix.
    pub fn size(&self) -> usize {
        self.0.size()
    }

    /// `L^-1 b` with `a = L L'`, so that `b' a^-1 b = (L^-1 b)' (L^-1 b)`.
    pub fn solve_lower(&self, b: &Mat) -> Option<Mat> {
        self.0.solve_lower(b).filter(all_finite)
    }

    /// `(min L_ii / max L_ii)^2`, the pivot-based condition estimate.
    pub fn rcond_estimate(&self) -> Real {
        let (lo, hi) = self.0.pivots().fold((Real::INFINITY, 0.0f64), |(lo, hi), x| (lo.min(x.abs()), hi.max(x.abs())));
        if hi > 0.0 {
            (lo / hi).powi(2)
        } else {
            0.0
        }
    }
}

/// Inverse of a square matrix, `None` when singular to `rcond_min`.
pub fn inverse(a: &Mat, rcond_min: Real) -> Option<Mat> {
    solve(a, &Mat::identity(a.nrows(), a.nrows()), rcond_min)
}

/// Eigen-decomposition of a symmetric matrix: eigenvalues ascending and the matching
/// orthonormal eigenvectors as columns. `a` is symmetrised first.
pub fn symmetric_eigen(a: &Mat) -> Option<(Vec<Real>, Mat)> {
    if !a.is_square() || !all_finite(a) {
        return None;
    }
    let n = a.nrows();
    if n == 0 {
        return Some((vec![], Mat::zeros(0, 0)));
    }
    let sym = (a + a.transpose()) * 0.5;
    // nalgebra's implicit QR can return NaN on some finite, badly scaled matrices; the
    // cyclic Jacobi method is slower but always converges for a symmetric matrix.
    let (values, vectors) = match sym.clone().try_symmetric_eigen(EPS, 10_000) {
        Some(e) if e.eigenvalues.iter().chain(e.eigenvectors.iter()).all(|x| x.is_finite()) => {
            (e.eigenvalues.iter().copied().collect::<Vec<_>>(), e.eigenvectors)
        }
        _ => jacobi_eigen(&sym)?,
    };
    let mut idx: Vec<usize> = (0..n).collect();
    idx.sort_by(|&i, &j| values[i].total_cmp(&values[j]));
    let vals = idx.iter().map(|&i| values[i]).collect();
    let mut vecs = Mat::zeros(n, n);
    for (c, &i) in idx.iter().enumerate() {
        vecs.set_column(c, &vectors.column(i));
    }
    Some((vals, vecs))
}

/// Cyclic Jacobi eigenvalue algorithm for a symmetric matrix: `(values, vectors)`,
/// unsorted. `None` if it does not converge in 100 sweeps.
fn jacobi_eigen(a: &Mat) -> Option<(Vec<Real>, Mat)> {
    let n = a.nrows();
    let mut m = a.clone();
    let mut v = Mat::identity(n, n);
    let scale = m.amax().max(Real::MIN_POSITIVE);
    for _ in 0..100 {
        let mut off = 0.0;
        for i in 0..n {
            for j in i + 1..n {
                off += m[(i, j)] * m[(i, j)];
            }
        }
        if off.sqrt() <= EPS * scale {
            let values = (0..n).map(|i| m[(i, i)]).collect();
            return Some((values, v));
        }
        for p in 0..n {
            for q in p + 1..n {
                let apq = m[(p, q)];
                if apq.abs() <= Real::MIN_POSITIVE {
                    continue;
                }
                let theta = (m[(q, q)] - m[(p, p)]) / (2.0 * apq);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..n {
                    let (mkp, mkq) = (m[(k, p)], m[(k, q)]);
                    m[(k, p)] = c * mkp - s * mkq;
                    m[(k, q)] = s * mkp + c * mkq;
                }
                for k in 0..n {
                    let (mpk, mqk) = (m[(p, k)], m[(q, k)]);
                    m[(p, k)] = c * mpk - s * mqk;
                    m[(q, k)] = s * mpk + c * mqk;
                }
                for k in 0..n {
                    let (vkp, vkq) = (v[(k, p)], v[(k, q)]);
                    v[(k, p)] = c * vkp - s * vkq;
                    v[(k, q)] = s * vkp + c * vkq;
                }
            }
        }
    }
    None
}

/// Generalised symmetric-definite eigenproblem `A v = d B v` (`A` symmetric, `B`
/// symmetric positive definite), by the Cholesky reduction `L^-1 A L^-T`.
/// Eigenvalues ascending; eigenvectors `B`-orthonormal (`V' B V = I`), as columns.
/// `None` when `B` is not positive definite.
pub fn generalized_symmetric_eigen(a: &Mat, b: &Mat) -> Option<(Vec<Real>, Mat)> {
    if !a.is_square() || a.shape() != b.shape() {
        return None;
    }
    let n = a.nrows();
    if n == 0 {
        return Some((vec![], Mat::zeros(0, 0)));
    }
    let bs = (b + b.transpose()) * 0.5;
    let chol = bs.cholesky()?;
    let l = chol.l();
    let linv = l.clone().try_inverse()?;
    let c = &linv * a * linv.transpose();
    let (vals, y) = symmetric_eigen(&c)?;
    let v = linv.transpose() * y;
    Some((vals, v))
}

/// The diagonal of `m` when every off-diagonal entry is exactly zero (stiffness given as
/// a scalar or a diagonal), for the fast paths of products and solves.
pub fn exact_diagonal(m: &Mat) -> Option<Vector> {
    if !m.is_square() {
        return None;
    }
    let n = m.nrows();
    let s = m.as_slice();
    let diagonal = Vector::from_iterator(n, (0..n).map(|i| s[i * n + i]));
    // Off-diagonal entries are all zero exactly when the nonzeros are all on the diagonal
    // (a count, which vectorises, instead of a branch per entry).
    let nonzero = |v: &[Real]| v.iter().map(|&x| (x != 0.0) as usize).sum::<usize>();
    (nonzero(s) == nonzero(diagonal.as_slice())).then_some(diagonal)
}

/// `diag(d) a`; `a` unchanged when `d`'s length is not `a`'s number of rows.
pub fn scale_rows(d: &Vector, a: &Mat) -> Mat {
    let mut out = a.clone();
    scale_rows_in_place(d, &mut out);
    out
}

/// `a <- diag(d) a`; `a` unchanged when `d`'s length is not `a`'s number of rows.
pub fn scale_rows_in_place(d: &Vector, a: &mut Mat) {
    if a.nrows() > 0 && d.len() == a.nrows() {
        for col in a.as_mut_slice().chunks_exact_mut(d.len()) {
            for (x, &di) in col.iter_mut().zip(d.as_slice()) {
                *x *= di;
            }
        }
    }
}

/// `a diag(d)`; `a` unchanged when `d`'s length is not `a`'s number of columns.
pub fn scale_cols(a: &Mat, d: &Vector) -> Mat {
    let mut out = a.clone();
    if out.nrows() > 0 && d.len() == out.ncols() {
        for (col, &dj) in out.as_mut_slice().chunks_exact_mut(a.nrows()).zip(d.as_slice()) {
            for x in col.iter_mut() {
                *x *= dj;
            }
        }
    }
    out
}

/// Largest absolute entry (0 for an empty matrix), over the storage slice: nalgebra's
/// `amax` walks a generic iterator, several times slower at these sizes.
pub fn max_abs(a: &[Real]) -> Real {
    a.iter().fold(0.0, |m, &x| m.max(x.abs()))
}

/// Frobenius norm.
pub fn frobenius(a: &Mat) -> Real {
    a.norm()
}

/// True when every entry is finite.
pub fn all_finite(a: &Mat) -> bool {
    // Without the early exit of `all` the check vectorises (it runs on every factorised
    // matrix and every solution of the analysis' hot path).
    a.as_slice().iter().fold(true, |ok, x| ok & x.is_finite())
}

/// Largest absolute entry of `a - a'` (0 for a symmetric matrix).
pub fn asymmetry(a: &Mat) -> Real {
    if !a.is_square() {
        return Real::INFINITY;
    }
    (a - a.transpose()).amax()
}

/// Block-diagonal matrix of the given blocks.
pub fn block_diag(blocks: &[Mat]) -> Mat {
    let r: usize = blocks.iter().map(|b| b.nrows()).sum();
    let c: usize = blocks.iter().map(|b| b.ncols()).sum();
    let mut out = Mat::zeros(r, c);
    let (mut i, mut j) = (0, 0);
    for b in blocks {
        out.view_mut((i, j), b.shape()).copy_from(b);
        i += b.nrows();
        j += b.ncols();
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

    #[test]
    fn pinv_inverts_full_rank_tall() {
        let a = Mat::from_row_slice(3, 2, &[1.0, 2.0, 3.0, 4.0, 5.0, 7.0]);
        let p = pinv_default_tol(&a).unwrap();
        assert!((&p * &a - Mat::identity(2, 2)).amax() < 1e-12);
    }

    #[test]
    fn skew_is_cross_product() {
        let a = Vec3::new(1.0, -2.0, 0.5);
        let b = Vec3::new(0.3, 0.7, -1.1);
        assert!((skew(&a) * b - a.cross(&b)).norm() < 1e-15);
    }

    #[test]
    fn generalized_eigen_satisfies_definition() {
        let a = Mat::from_row_slice(2, 2, &[2.0, 1.0, 1.0, 3.0]);
        let b = Mat::from_row_slice(2, 2, &[4.0, 1.0, 1.0, 2.0]);
        let (d, v) = generalized_symmetric_eigen(&a, &b).unwrap();
        for (i, &di) in d.iter().enumerate() {
            let r = &a * v.column(i) - (&b * v.column(i)) * di;
            assert!(r.amax() < 1e-12);
        }
        assert!(d[0] <= d[1]);
    }

    #[test]
    fn jacobi_matches_the_definition() {
        let a = Mat::from_row_slice(3, 3, &[4.0, 1.0, -2.0, 1.0, 2.0, 0.5, -2.0, 0.5, 3.0]);
        let (vals, v) = jacobi_eigen(&a).unwrap();
        for (i, &d) in vals.iter().enumerate() {
            assert!((&a * v.column(i) - v.column(i) * d).amax() < 1e-12);
        }
        assert!((v.transpose() * &v - Mat::identity(3, 3)).amax() < 1e-12);
    }

    #[test]
    fn solve_refuses_singular() {
        let a = Mat::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 4.0]);
        assert!(solve(&a, &Mat::identity(2, 2), 1e-14).is_none());
    }
}
