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
use crate::math::{full_svd, null_space_default_tol, null_spaces_default_tol, Mat, EPS};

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
    let (v, n) = null_spaces_default_tol(&g.j).unwrap_or_else(|| (Mat::zeros(nq, 0), Mat::zeros(nl, 0)));
    InternalForces { e, v, n }
}

/// The SVD of `P` (the force map) and its rank: the singular values above the
/// Basile-Marro tolerance `1e6 eps ||P||_F` of `ima(P)`/`ker(P)`
/// (`SGquasistaticHsolution`, `SGrbMotions`), raised to `subspace_rtol sigma_max` where
/// that is larger. `P = Pq X S Y` is a product with cancellation, and its round-off
/// singular values can reach the toolbox's threshold: in `DLR_grasp_tips3` the largest
/// is at 0.62 of it in the toolbox's own `P` and at 0.94 in ours, so a change of
/// summation order flips the rank (and the dimension of the rigid-body motions), while
/// the genuine ones are 1e8 times above it. The raised tolerance (1e-9 sigma_max, as
/// every other subspace here) leaves a margin of 5x below and ~1e7 above on every
/// reference case. `None` when the SVD fails (non-finite data).
fn svd_and_rank_of_p(p: &Mat, opts: &Options) -> Option<(crate::math::FullSvd, usize)> {
    let svd = full_svd(p)?;
    let smax = svd.sigma.first().copied().unwrap_or(0.0);
    let tol = (opts.basile_marro_tol * EPS * p.norm()).max(opts.subspace_rtol * smax);
    let rank = svd.sigma.iter().filter(|&&s| s > tol).count();
    Some((svd, rank))
}

/// `E_s = R(P)` (nl x nh), eq. (9): the internal forces the synergy references can
/// actually produce, given the compliance. `nh = cols(E_s)`; rank by
/// [`svd_and_rank_of_p`].
pub fn controllable_internal_forces(maps: &QuasistaticMaps, opts: &Options) -> Mat {
    range_and_null_space_of_p(maps, opts).0
}

/// `R(P)` (nl x r) and `N(P)` (nz x (nz - r)) from one SVD and rank of `P`
/// ([`svd_and_rank_of_p`]); both empty when the SVD fails.
fn range_and_null_space_of_p(maps: &QuasistaticMaps, opts: &Options) -> (Mat, Mat) {
    let (nl, nz) = maps.p.shape();
    match svd_and_rank_of_p(&maps.p, opts) {
        Some((svd, r)) => (svd.u.columns(0, r).into_owned(), svd.v.columns(r, nz - r).into_owned()),
        None => (Mat::zeros(nl, 0), Mat::zeros(nz, 0)),
    }
}

/// [`controllable_internal_forces`] and [`rigid_body_motions`] from one SVD of `P` (the
/// report needs both).
pub fn controllable_internal_forces_and_rigid_body_motions(
    maps: &QuasistaticMaps,
    opts: &Options,
) -> (Mat, RigidBodyMotions) {
    let (es, zrb) = range_and_null_space_of_p(maps, opts);
    (es, RigidBodyMotions::of(maps, zrb))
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
    // N(P), with the rank of `controllable_internal_forces`.
    RigidBodyMotions::of(maps, range_and_null_space_of_p(maps, opts).1)
}

impl RigidBodyMotions {
    /// The motions along `zrb` (a basis of `N(P)`, nz x k) through the maps.
    fn of(maps: &QuasistaticMaps, zrb: Mat) -> RigidBodyMotions {
        RigidBodyMotions {
            urb: &maps.v * &zrb,
            qrb: &maps.q * &zrb,
            zarb: &maps.y * &zrb,
            lrb: &maps.p * &zrb,
            trb: &maps.t * &zrb,
            zrb,
        }
    }
}
