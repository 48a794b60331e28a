//! Grasp stiffness, eq. (11) as `SGgraspStiffness` computes it (the paper prints it
//! without the inverses on `Kq` and `Kz`; the code and the physics invert them).

use super::maps::sparse;
use super::{spd_named, spd_solve, AResult, Options};
use crate::grasp::Grasp;
use crate::math::dense::SparseColumns;
use crate::math::{exact_diagonal, Mat};

/// `K = G (Kc^-1 + J Kq^-1 J' + J S Kz^-1 S' J')^-1 G'` (6 x 6, object frame axes at the
/// object centre; force rows then torque rows). Symmetric positive semi-definite.
/// Works for every contact type (`Kc` is nl x nl).
///
/// With `C = L L'` (Cholesky) it is formed as `W' W`, `W = L^-1 G'`: symmetric by
/// construction and one triangular solve instead of a full one.
pub fn grasp_stiffness(g: &Grasp, opts: &Options) -> AResult<Mat> {
    // The hand Jacobian is mostly structural zeros: its products go through its nonzeros.
    let j = SparseColumns::of(&g.j);
    let js = sparse(j.mul(&g.s), "J S")?;
    let jkj = if exact_diagonal(&g.kq).is_some() {
        let inv = compliance_inverse(&g.kq, None, opts, "Kq")?;
        sparse(j.scaled_gram(inv.diagonal().as_slice()), "J Kq^-1 J'")?
    } else {
        sparse(j.mul(&compliance_inverse(&g.kq, Some(&g.j.transpose()), opts, "Kq")?), "J Kq^-1 J'")?
    };
    let c =
        compliance_inverse(&g.kc, None, opts, "Kc")? + jkj + compliance_times(&js, &g.kz, opts, "Kz")? * js.transpose();
    let name = "Kc^-1 + J Kq^-1 J' + J S Kz^-1 S' J'";
    let w = spd_named(&c, name, opts)?
        .solve_lower(&g.g.transpose())
        .ok_or_else(|| super::Singular::new(name, "the solution is not finite"))?;
    Ok(crate::math::dense::gram(&w))
}

/// `a k^-1` for a stiffness `k` (`a` r x n, `k` n x n), by scaling columns when `k` is
/// diagonal.
fn compliance_times(a: &Mat, k: &Mat, opts: &Options, name: &str) -> AResult<Mat> {
    if exact_diagonal(k).is_some() {
        let inv = compliance_inverse(k, None, opts, name)?;
        return Ok(crate::math::mul_right(a, &inv));
    }
    // (k^-1 a')' = a k^-1 for a symmetric k.
    Ok(compliance_inverse(k, Some(&a.transpose()), opts, name)?.transpose())
}

/// `k^-1 b` (or `k^-1` when `b` is `None`) for a stiffness `k`, by division when `k` is
/// diagonal and by Cholesky otherwise.
fn compliance_inverse(k: &Mat, b: Option<&Mat>, opts: &Options, name: &str) -> AResult<Mat> {
    if let Some(d) = exact_diagonal(k) {
        let (lo, hi) = d.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &x| (lo.min(x), hi.max(x)));
        if !(lo > 0.0 && lo / hi > opts.rcond_min) {
            return Err(super::Singular::new(name, "a diagonal entry is not positive"));
        }
        let inv = d.map(|x| 1.0 / x);
        return Ok(match b {
            Some(b) => crate::math::mul_left(&Mat::from_diagonal(&inv), b),
            None => Mat::from_diagonal(&inv),
        });
    }
    let f = spd_named(k, name, opts)?;
    match b {
        Some(b) => spd_solve(&f, b, name),
        None => spd_solve(&f, &Mat::identity(k.nrows(), k.nrows()), name),
    }
}
