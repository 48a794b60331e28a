//! Linear solves and eigenproblems: LU solves refused below a reciprocal condition, the
//! symmetric eigen-decomposition (with a Jacobi fallback) and the generalised
//! symmetric-definite eigenproblem.

use super::{all_finite, singular_values, Mat, Real, EPS};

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

#[cfg(test)]
mod tests {
    use super::*;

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
