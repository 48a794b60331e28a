//! Grasp analysis (section II-D of the paper): quasi-static maps, subspaces of internal
//! forces and rigid-body motions, grasp stiffness, manipulability, quality indices and
//! contact-force distribution.
//!
//! Every function takes a [`Grasp`](crate::grasp::Grasp) and the explicit [`Options`];
//! a singular grasp gives a [`Singular`] naming the matrix that could not be inverted,
//! which the report turns into `null` plus a warning.

pub mod epsilon_search;
pub mod forces;
pub mod hsolution;
pub mod manipulability;
pub mod maps;
pub mod quality;
pub mod stiffness;
pub mod subspaces;
pub mod wrench_sections;
pub mod wrench_space;

use crate::grasp::Grasp;
use crate::kinematics::JacobianConvention;
use crate::math::{exact_diagonal, Mat, Real, Spd, Vector};
use crate::math::{gram_of_rows, PreparedFactor};
use std::cell::OnceCell;
use std::fmt;

/// A grasp prepared for the quasi-static maps, the grasp stiffness and the quality
/// indices, with what they share worked out once: the hand Jacobian as a factor of
/// products (through its nonzeros where that is faster: a contact moves only its own
/// finger's joints), `G'`, the diagonal of each stiffness that is exactly diagonal (the
/// usual `k I`, whose products are then scalings), and on first use `G G'` with its factor
/// and `Ho`.
pub struct Prepared<'a> {
    /// The grasp (its matrices are read, never changed).
    pub grasp: &'a Grasp,
    // Derived from `grasp` by `new` only, so that they always match it (a diagonal of
    // the wrong length would be an out-of-range index).
    /// `J` (nl x nq) as a factor of products.
    pub(crate) j: PreparedFactor<'a>,
    /// `G'` (nl x 6).
    pub(crate) gt: Mat,
    /// The diagonals of `Kc` (nl), `Kq` (nq) and `Kz` (nz), when diagonal.
    pub(crate) kc_diagonal: Option<Vector>,
    pub(crate) kq_diagonal: Option<Vector>,
    pub(crate) kz_diagonal: Option<Vector>,
    /// `G G'` and its factor, and `Ho` of the hand Jacobian, formed by whichever analysis
    /// needs them first (see [`Prepared::object_gram`], [`Prepared::ho`]).
    pub(crate) object_gram: OnceCell<ObjectGram>,
    pub(crate) ho: OnceCell<Option<Mat>>,
}

impl<'a> Prepared<'a> {
    pub fn new(grasp: &'a Grasp) -> Prepared<'a> {
        Prepared {
            grasp,
            j: PreparedFactor::of(&grasp.j),
            gt: grasp.g.transpose(),
            kc_diagonal: exact_diagonal(&grasp.kc),
            kq_diagonal: exact_diagonal(&grasp.kq),
            kz_diagonal: exact_diagonal(&grasp.kz),
            object_gram: OnceCell::new(),
            ho: OnceCell::new(),
        }
    }

    /// [`ObjectGram`] of `G`, formed on first use: the quality indices with every
    /// Jacobian (`J`, `J S`) and the maps share it.
    pub(crate) fn object_gram(&self) -> &ObjectGram {
        self.object_gram.get_or_init(|| ObjectGram::of(&self.grasp.g))
    }

    /// `Ho = (G G')^-1 G J` (6 x nq) of the hand Jacobian, formed on first use: the
    /// quality indices need it, and when `Kc = k I` the maps' `Vq = (G Kc G')^-1 G Kc J`
    /// is it (the `k` cancels). `None` when `G G'` could not be inverted.
    pub(crate) fn ho(&self) -> Option<&Mat> {
        self.ho.get_or_init(|| self.j.left_mul(&self.grasp.g).and_then(|gj| self.object_gram().solve(&gj))).as_ref()
    }

    /// `k` when `Kc = k I` with `k > 0` (finite).
    pub(crate) fn scalar_contact_stiffness(&self) -> Option<Real> {
        let d = self.kc_diagonal.as_ref()?;
        let k = *d.as_slice().first()?;
        (k > 0.0 && k.is_finite() && d.iter().all(|&x| x == k)).then_some(k)
    }
}

/// The grasp matrix's Gram matrix and its factor.
pub(crate) struct ObjectGram {
    /// `G G'` (6 x 6), exactly symmetric.
    pub ggt: Mat,
    /// Its Cholesky factor, `None` when it is not positive definite.
    pub factor: Option<Spd>,
}

impl ObjectGram {
    /// Of `g` (6 x nl).
    pub(crate) fn of(g: &Mat) -> ObjectGram {
        let ggt = gram_of_rows(g);
        let factor = Spd::new(&ggt, 0.0);
        ObjectGram { ggt, factor }
    }

    /// `(G G')^-1 gj` for `gj = G J` (6 x n), through the factor (a general solve when
    /// there is none); `None` when `G G'` cannot be inverted.
    pub(crate) fn solve(&self, gj: &Mat) -> Option<Mat> {
        match &self.factor {
            Some(f) => f.solve(gj),
            None => crate::math::solve(&self.ggt, gj, 0.0),
        }
    }
}

/// Numerical settings of the analysis. `Default` gives the values used everywhere.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// A square matrix with `sigma_min / sigma_max` at or below this is treated as
    /// singular and not inverted.
    pub rcond_min: Real,
    /// Entries of the homogeneous solution with `|x| <= zero_clip` are set to 0, as
    /// `SGquasistaticHsolution` does (`1e-7`, the default, so that blocks such as `uh`
    /// that are zero up to round-off come out exactly zero as in the toolbox). The
    /// clipping moves the force-manipulability extremes by up to ~1e-4 relative; set 0
    /// for the unclipped kernel.
    pub zero_clip: Real,
    /// Relative tolerance of the Basile-Marro `ima`/`ker` rank decisions:
    /// `tol = basile_marro_tol * eps * ||A||_F` (SynGrasp: 1e6).
    pub basile_marro_tol: Real,
    /// Quality indices whose matrix has `sigma_min / sigma_max` below this are reported
    /// as `null` (singular grasp) instead of a meaningless huge or tiny number.
    pub quality_rcond_min: Real,
    /// Relative rank tolerance of computed bases (internal forces): a singular value
    /// counts when above `subspace_rtol * sigma_max`.
    pub subspace_rtol: Real,
    /// Compute the wrench-space quality (force closure, Ferrari-Canny epsilon, the volume)
    /// in the report; most of the report's time (its 6-D convex hull). Batches that only
    /// want the rest turn it off.
    pub wrench_space: bool,
    /// Within the wrench space, find the L-infinity epsilon (its bound costs about half of
    /// the wrench space). Off, it is only bracketed by `[eps1, nc eps1]` (method
    /// `NotComputed`, with a warning); the rest of the report is unchanged.
    pub wrench_space_linf: bool,
    /// Within the wrench space, compute the volume of the L1 wrench space (its full 6-D
    /// hull, most of the rest). Off, `volume_l1` is `null` (with a warning); with the
    /// L-infinity epsilon off too, no hull is built.
    pub wrench_space_volume: bool,
    /// Within the wrench space, also the L1 epsilon of exact circular friction cones (the
    /// Coulomb cones the linearised ones approximate), by the expanding polytope on their
    /// closed-form support function, certified to `1e-6` relative
    /// (`wrench_space.epsilon_exact_cones`; about as long again as the L1 search). Off by
    /// default: the key is then absent.
    pub wrench_space_exact_cones: bool,
    /// Within the wrench space, also the L-infinity epsilon found exactly
    /// (`wrench_space.epsilon_linf_exact`: the expanding polytope on the Minkowski sum's
    /// support function, to the sum's nearest facet) where the report's `epsilon_linf` is a
    /// bracket (beyond two contacts). It costs about as much as the whole report again at
    /// five contacts. Off by default: the key is then absent.
    pub wrench_space_linf_exact: bool,
    /// Compute the report's subspaces: `internal_forces` (`grasp_analysis`),
    /// `controllable_internal_forces` and `rigid_body_motions`. Off, their keys are `null`
    /// with a warning, unless the best internal forces need them as their basis.
    pub subspaces: bool,
    /// Compute the best internal forces (`contact_forces`). Off, the key is `null` with a
    /// warning.
    pub contact_forces: bool,
    /// Compute the homogeneous solution (`quasistatic_hsolution`) and the kinematic and
    /// force manipulability built on it. Off, their keys are `null` with a warning.
    pub homogeneous_solution: bool,
    /// How the hand Jacobian turns the joints of a finger whose base is a reflection
    /// (`three_fingered`'s fingers 1 and 2): as SynGrasp (the reference cases' `J`, the
    /// default) or as the derivative of the forward kinematics, which is what a URDF or MJCF
    /// of the same hand gives (see [`JacobianConvention`]). Every other hand is unaffected.
    pub jacobian: JacobianConvention,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            rcond_min: 1e-13,
            zero_clip: 1e-7,
            basile_marro_tol: 1e6,
            quality_rcond_min: 1e-10,
            subspace_rtol: 1e-9,
            wrench_space: true,
            wrench_space_linf: true,
            wrench_space_volume: true,
            wrench_space_exact_cones: false,
            wrench_space_linf_exact: false,
            subspaces: true,
            contact_forces: true,
            homogeneous_solution: true,
            jacobian: JacobianConvention::Toolbox,
        }
    }
}

/// A matrix that had to be inverted was singular (or the data were not finite).
#[derive(Debug, Clone, PartialEq)]
pub struct Singular {
    /// The matrix, e.g. `G Kc G'`.
    pub matrix: String,
    /// Why, in words.
    pub reason: String,
}

impl Singular {
    pub fn new(matrix: impl Into<String>, reason: impl Into<String>) -> Self {
        Singular { matrix: matrix.into(), reason: reason.into() }
    }
}

impl fmt::Display for Singular {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} is singular: {}", self.matrix, self.reason)
    }
}

/// Result of an analysis step.
pub type AResult<T> = std::result::Result<T, Singular>;

/// Factorises a symmetric positive definite matrix or reports which (`name`) is singular.
pub(crate) fn spd_named(a: &crate::math::Mat, name: &str, opts: &Options) -> AResult<crate::math::Spd> {
    crate::math::Spd::new(a, opts.rcond_min).ok_or_else(|| not_positive_definite(name, opts))
}

/// The [`Singular`] of a matrix `name` that is not positive definite to `opts.rcond_min`.
pub(crate) fn not_positive_definite(name: &str, opts: &Options) -> Singular {
    Singular::new(
        name,
        format!("not positive definite to a reciprocal condition of {:.0e} (Cholesky pivots)", opts.rcond_min),
    )
}

/// `f.solve(b)` or a [`Singular`] naming `name`.
pub(crate) fn spd_solve(f: &crate::math::Spd, b: &crate::math::Mat, name: &str) -> AResult<crate::math::Mat> {
    f.solve(b).ok_or_else(|| Singular::new(name, "the solution is not finite"))
}
