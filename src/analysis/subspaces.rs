//! Subspaces of a grasp: internal forces (`SGgraspAnalysis`), the controllable internal
//! forces of eq. (9) (`E_s = R(P)`), and the rigid-body motions (`SGrbMotions`).
//!
//! Bases are orthonormal columns. Rank decisions use the explicit tolerances of
//! [`super::Options`]: a singular value counts when it exceeds
//! `subspace_rtol * sigma_max` (Octave's `orth` default, `max(m,n) sigma_max eps`, keeps
//! round-off columns at singular postures: see `3F_stretched` in the reference cases).

use super::maps::QuasistaticMaps;
use super::Options;
use crate::grasp::Grasp;
use crate::math::{full_svd, null_space_default_tol, Mat, EPS};

/// Range basis with a relative tolerance.
pub fn orth_rel(a: &Mat, rtol: f64) -> Mat {
    match full_svd(a) {
        Some(svd) => {
            let smax = svd.sigma.first().copied().unwrap_or(0.0);
            let r = svd.sigma.iter().filter(|&&s| s > rtol * smax && s > 0.0).count();
            svd.u.columns(0, r).into_owned()
        }
        None => Mat::zeros(a.nrows(), 0),
    }
}

/// Null-space basis: right singular vectors with `sigma <= rtol * ||a||_F`
/// (the Basile-Marro `ker` criterion with `rtol = 1e6 eps`).
pub fn null_rel_frobenius(a: &Mat, rtol: f64) -> Mat {
    let n = a.ncols();
    match full_svd(a) {
        Some(svd) => {
            let f = a.norm();
            let r = svd.sigma.iter().filter(|&&s| s > rtol * f).count();
            svd.v.columns(r, n - r).into_owned()
        }
        None => Mat::zeros(n, 0),
    }
}

/// Rank with the Basile-Marro criterion `sigma > rtol ||a||_F`.
pub fn rank_rel_frobenius(a: &Mat, rtol: f64) -> usize {
    let f = a.norm();
    crate::math::singular_values(a).map(|s| s.iter().filter(|&&x| x > rtol * f).count()).unwrap_or(0)
}

/// The outputs of `SGgraspAnalysis`.
#[derive(Debug, Clone)]
pub struct InternalForces {
    /// `E` (nl x e): internal forces `A y` (`A = N(G)`) that the hand can produce through
    /// joint and object motions, `A y = J dq - G' du` (with unit contact stiffness):
    /// `E = orth(A B1)`, `B = N([A, -J, G'])`, `B1` its first `cols(A)` rows.
    pub e: Mat,
    /// `N(J)` (nq x .): joint motions that do not move the contacts.
    pub v: Mat,
    /// `N(J')` (nl x .): contact forces that load no joint ("structural forces").
    pub n: Mat,
}

/// `SGgraspAnalysis` (independent of stiffness and synergies; see [`InternalForces`]).
/// `E = orth(A B1)` spans `R(A) ∩ R([J, G'])`; it is computed as that intersection,
/// `A N(N_M' A)` with `N_M = N([J, G']')`, which avoids the SVD of the wide
/// `[A, -J, G']`. The two agree as subspaces (the golden tests compare them).
pub fn internal_forces(g: &Grasp, opts: &Options) -> InternalForces {
    let nl = g.nl();
    let nq = g.nq();
    let a = null_space_default_tol(&g.g).unwrap_or_else(|| Mat::zeros(nl, 0));
    let mut mt = Mat::zeros(nq + 6, nl);
    mt.view_mut((0, 0), (nq, nl)).copy_from(&g.j.transpose());
    mt.view_mut((nq, 0), (6, nl)).copy_from(&g.g);
    let n_m = null_space_default_tol(&mt).unwrap_or_else(|| Mat::zeros(nl, 0));
    let e = if a.ncols() == 0 {
        Mat::zeros(nl, 0)
    } else if n_m.ncols() == 0 {
        a
    } else {
        let c = n_m.transpose() * &a;
        let keep = null_space_default_tol(&c).unwrap_or_else(|| Mat::zeros(a.ncols(), 0));
        orth_rel(&(&a * keep), opts.subspace_rtol)
    };
    InternalForces {
        e,
        v: null_space_default_tol(&g.j).unwrap_or_else(|| Mat::zeros(nq, 0)),
        n: null_space_default_tol(&g.j.transpose()).unwrap_or_else(|| Mat::zeros(nl, 0)),
    }
}

/// The rank of `P` (the force map), from its singular values (descending) and
/// Frobenius norm: those above the Basile-Marro tolerance `1e6 eps ||P||_F` of
/// `ima(P)`/`ker(P)` (`SGquasistaticHsolution`, `SGrbMotions`), raised to
/// `subspace_rtol sigma_max` where that is larger. `P = Pq X S Y` is a product with
/// cancellation, and its round-off singular values can reach the toolbox's threshold:
/// in `DLR_grasp_tips3` the largest is at 0.62 of it in the toolbox's own `P` and at
/// 0.94 in ours, so a change of summation order flips the rank (and the dimension of
/// the rigid-body motions), while the genuine ones are 1e8 times above it. The raised
/// tolerance (1e-9 sigma_max, as every other subspace here) leaves a margin of 5x
/// below and ~1e7 above on every reference case.
fn rank_of_p(sigma: &[f64], frobenius: f64, opts: &Options) -> usize {
    let smax = sigma.first().copied().unwrap_or(0.0);
    let tol = (opts.basile_marro_tol * EPS * frobenius).max(opts.subspace_rtol * smax);
    sigma.iter().filter(|&&s| s > tol).count()
}

/// `E_s = R(P)` (nl x nh), eq. (9): the internal forces the synergy references can
/// actually produce, given the compliance. `nh = cols(E_s)`; rank by [`rank_of_p`].
pub fn controllable_internal_forces(maps: &QuasistaticMaps, opts: &Options) -> Mat {
    let p = &maps.p;
    let f = p.norm();
    match full_svd(p) {
        Some(svd) if f > 0.0 => {
            let r = rank_of_p(svd.sigma.as_slice(), f, opts);
            svd.u.columns(0, r).into_owned()
        }
        _ => Mat::zeros(p.nrows(), 0),
    }
}

/// The outputs of `SGrbMotions`: rigid-body motions, i.e. the synergy reference changes
/// that move hand and object without changing the contact forces (`N(P)`).
#[derive(Debug, Clone)]
pub struct RigidBodyMotions {
    /// `Zrb = N(P)` (nz x k), orthonormal; `k = 0` when `P` has full column rank (the
    /// toolbox then returns one zero column).
    pub zrb: Mat,
    /// `Urb = V Zrb` (6 x k): object motions.
    pub urb: Mat,
    /// `Qrb = Q Zrb` (nq x k): joint motions.
    pub qrb: Mat,
    /// `Zarb = Y Zrb` (nz x k): actual synergy motions.
    pub zarb: Mat,
    /// `Lrb = P Zrb` (nl x k), ~0 by construction.
    pub lrb: Mat,
    /// `Trb = T Zrb` (nq x k), joint torques, ~0.
    pub trb: Mat,
}

/// `SGrbMotions` from the quasi-static maps.
pub fn rigid_body_motions(maps: &QuasistaticMaps, opts: &Options) -> RigidBodyMotions {
    // N(P), with the rank of `controllable_internal_forces` (see `rank_of_p`).
    let (p, n) = (&maps.p, maps.p.ncols());
    let zrb = match full_svd(p) {
        Some(svd) => {
            let r = rank_of_p(svd.sigma.as_slice(), p.norm(), opts);
            svd.v.columns(r, n - r).into_owned()
        }
        None => Mat::zeros(n, 0),
    };
    RigidBodyMotions {
        urb: &maps.v * &zrb,
        qrb: &maps.q * &zrb,
        zarb: &maps.y * &zrb,
        lrb: &maps.p * &zrb,
        trb: &maps.t * &zrb,
        zrb,
    }
}
