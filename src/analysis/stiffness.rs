//! Grasp stiffness, eq. (11) as `SGgraspStiffness` computes it (the paper prints it
//! without the inverses on `Kq` and `Kz`; the code and the physics invert them).

use super::maps::sparse;
use super::{spd_named, spd_solve, AResult, Options, Prepared};
use crate::grasp::Grasp;
use crate::math::{scale_cols, Mat, Vector};

/// `K = G (Kc^-1 + J Kq^-1 J' + J S Kz^-1 S' J')^-1 G'` (6 x 6, object frame axes at the
/// object centre; force rows then torque rows). Symmetric positive semi-definite.
/// Works for every contact type (`Kc` is nl x nl).
///
/// With `C = L L'` (Cholesky) it is formed as `W' W`, `W = L^-1 G'`: symmetric by
/// construction and one triangular solve instead of a full one.
pub fn grasp_stiffness(g: &Grasp, opts: &Options) -> AResult<Mat> {
    grasp_stiffness_of(&Prepared::new(g), opts)
}

/// [`grasp_stiffness`] of a prepared grasp.
pub fn grasp_stiffness_of(prepared: &Prepared, opts: &Options) -> AResult<Mat> {
    let (g, j) = (prepared.grasp, &prepared.j);
    let js = sparse(j.mul(&g.s), "J S")?;
    let jkj = match Compliance::of(&g.kq, prepared.kq_diagonal.as_ref(), opts, "Kq")? {
        Compliance::Diagonal(inv) => sparse(j.scaled_gram(inv.as_slice()), "J Kq^-1 J'")?,
        factor => sparse(j.mul(&factor.times(&g.j)?.transpose()), "J Kq^-1 J'")?,
    };
    // J S Kz^-1, nl x nz
    let jskz = Compliance::of(&g.kz, prepared.kz_diagonal.as_ref(), opts, "Kz")?.times(&js)?;
    let mut c = crate::math::matmul(&jskz, &js.transpose());
    c += jkj;
    match Compliance::of(&g.kc, prepared.kc_diagonal.as_ref(), opts, "Kc")? {
        Compliance::Diagonal(inv) => {
            for (i, v) in inv.iter().enumerate() {
                c[(i, i)] += v;
            }
        }
        Compliance::Factor(f, name) => {
            c += f
                .solve_diagonal(&vec![1.0; f.size()])
                .ok_or_else(|| super::Singular::new(name, "the solution is not finite"))?
        }
    }
    let name = "Kc^-1 + J Kq^-1 J' + J S Kz^-1 S' J'";
    let w = spd_named(&c, name, opts)?
        .solve_lower(&prepared.gt)
        .ok_or_else(|| super::Singular::new(name, "the solution is not finite"))?;
    Ok(crate::math::gram(&w))
}

/// The inverse of a stiffness `k` (n x n): the reciprocals of its diagonal when `k` is
/// diagonal (checked positive), else its Cholesky factor.
enum Compliance {
    Diagonal(Vector),
    Factor(crate::math::Spd, &'static str),
}

impl Compliance {
    /// `diagonal`: `k`'s diagonal when `k` is exactly diagonal.
    fn of(k: &Mat, diagonal: Option<&Vector>, opts: &Options, name: &'static str) -> AResult<Compliance> {
        if let Some(d) = diagonal {
            let (lo, hi) = d.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &x| (lo.min(x), hi.max(x)));
            if !(lo > 0.0 && lo / hi > opts.rcond_min) {
                return Err(super::Singular::new(name, "a diagonal entry is not positive"));
            }
            return Ok(Compliance::Diagonal(d.map(|x| 1.0 / x)));
        }
        Ok(Compliance::Factor(spd_named(k, name, opts)?, name))
    }

    /// `a k^-1` (`a` r x n), as `(k^-1 a')'` for the symmetric `k`.
    fn times(&self, a: &Mat) -> AResult<Mat> {
        match self {
            Compliance::Diagonal(inv) => Ok(scale_cols(a, inv)),
            Compliance::Factor(f, name) => Ok(spd_solve(f, &a.transpose(), name)?.transpose()),
        }
    }
}
