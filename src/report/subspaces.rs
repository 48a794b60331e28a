//! Subspaces of the grasp: internal forces (`SGgraspAnalysis`), controllable internal
//! forces and rigid-body motions (from the maps), the homogeneous solution's partition
//! and the two manipulability ellipsoids (eqs. 19-22).

use super::ser;
use crate::analysis::hsolution::{HomogeneousSolution, Part, Unknown};
use crate::analysis::{manipulability, subspaces};
use crate::math::{Mat, Real, Vector};
use serde::Serialize;

/// The `grasp_analysis` key ([`subspaces::InternalForces`]).
#[derive(Debug, Clone, Serialize)]
pub struct GraspAnalysis {
    /// `E` (nl x e): the internal forces the hand can produce (also `internal_forces`).
    #[serde(rename = "E", serialize_with = "ser::matrix")]
    pub e: Mat,
    /// `N(J')` (nl x .): structural forces.
    #[serde(rename = "N", serialize_with = "ser::matrix")]
    pub n: Mat,
    /// `N(J)` (nq x .): joint motions that do not move the contacts.
    #[serde(rename = "V", serialize_with = "ser::matrix")]
    pub v: Mat,
}

impl GraspAnalysis {
    pub(super) fn of(ga: subspaces::InternalForces) -> GraspAnalysis {
        GraspAnalysis { e: ga.e, n: ga.n, v: ga.v }
    }
}

/// The `controllable_internal_forces` key: `Es` (nl x nh), the internal forces the
/// synergies control, and `nh` its number of columns.
#[derive(Debug, Clone, Serialize)]
pub struct ControllableInternalForces {
    #[serde(rename = "Es", serialize_with = "ser::matrix")]
    pub es: Mat,
    pub nh: usize,
}

/// The `rigid_body_motions` key ([`subspaces::RigidBodyMotions`], `k` columns each).
#[derive(Debug, Clone, Serialize)]
pub struct RigidBodyMotions {
    /// `Lrb = P Zrb` (nl x k), ~0.
    #[serde(rename = "Lrb", serialize_with = "ser::matrix")]
    pub lrb: Mat,
    /// `Qrb = Q Zrb` (nq x k): joint motions.
    #[serde(rename = "Qrb", serialize_with = "ser::matrix")]
    pub qrb: Mat,
    /// `Trb = T Zrb` (nq x k), ~0.
    #[serde(rename = "Trb", serialize_with = "ser::matrix")]
    pub trb: Mat,
    /// `Urb = V Zrb` (6 x k): object motions.
    #[serde(rename = "Urb", serialize_with = "ser::matrix")]
    pub urb: Mat,
    /// `Zarb = Y Zrb` (nz x k): actual synergy motions.
    #[serde(rename = "Zarb", serialize_with = "ser::matrix")]
    pub zarb: Mat,
    /// `Zrb = N(P)` (nz x k).
    #[serde(rename = "Zrb", serialize_with = "ser::matrix")]
    pub zrb: Mat,
}

impl RigidBodyMotions {
    pub(super) fn of(rb: subspaces::RigidBodyMotions) -> RigidBodyMotions {
        RigidBodyMotions { lrb: rb.lrb, qrb: rb.qrb, trb: rb.trb, urb: rb.urb, zarb: rb.zarb, zrb: rb.zrb }
    }
}

/// The `quasistatic_hsolution` key: the partition of the homogeneous solution `Gamma`
/// into its co (compatible), h (internal-force) and rb (rigid-body) columns, with the
/// blocks of the object wrench `w`, the synergy forces `s`, the object motion `u` and
/// the synergy references `zr`.
#[derive(Debug, Clone, Serialize)]
pub struct HomogeneousSolutionReport {
    pub n_co: usize,
    pub nh: usize,
    pub nrb: usize,
    #[serde(serialize_with = "ser::matrix")]
    pub sco: Mat,
    #[serde(serialize_with = "ser::matrix")]
    pub sh: Mat,
    /// Rows and columns of `Gamma`.
    pub size: [usize; 2],
    #[serde(serialize_with = "ser::matrix")]
    pub srb: Mat,
    #[serde(serialize_with = "ser::matrix")]
    pub uco: Mat,
    #[serde(serialize_with = "ser::matrix")]
    pub uh: Mat,
    #[serde(serialize_with = "ser::matrix")]
    pub urb: Mat,
    #[serde(serialize_with = "ser::matrix")]
    pub wco: Mat,
    #[serde(serialize_with = "ser::matrix")]
    pub wh: Mat,
    #[serde(serialize_with = "ser::matrix")]
    pub wrb: Mat,
    #[serde(serialize_with = "ser::matrix")]
    pub zrco: Mat,
    #[serde(serialize_with = "ser::matrix")]
    pub zrh: Mat,
    #[serde(serialize_with = "ser::matrix")]
    pub zrrb: Mat,
}

impl HomogeneousSolutionReport {
    pub(super) fn of(h: &HomogeneousSolution) -> HomogeneousSolutionReport {
        let b = |u, p| h.block(u, p);
        HomogeneousSolutionReport {
            n_co: h.n_co,
            nh: h.nh,
            nrb: h.nrb,
            sco: b(Unknown::Sigma, Part::Co),
            sh: b(Unknown::Sigma, Part::H),
            size: [h.gamma.nrows(), h.gamma.ncols()],
            srb: b(Unknown::Sigma, Part::Rb),
            uco: b(Unknown::U, Part::Co),
            uh: b(Unknown::U, Part::H),
            urb: b(Unknown::U, Part::Rb),
            wco: b(Unknown::W, Part::Co),
            wh: b(Unknown::W, Part::H),
            wrb: b(Unknown::W, Part::Rb),
            zrco: b(Unknown::Zr, Part::Co),
            zrh: b(Unknown::Zr, Part::H),
            zrrb: b(Unknown::Zr, Part::Rb),
        }
    }
}

/// A manipulability ellipsoid ([`manipulability::Manipulability`]): the
/// `kinematic_manipulability` key (task `ueig`, input `zeig`) or the
/// `force_manipulability` key (task `weig`, input `seig`).
#[derive(Debug, Clone)]
pub struct ManipulabilityReport {
    /// Principal ratios, largest first; `None` is an infinite ratio (`null`).
    pub values: Vec<Option<Real>>,
    /// `D = diag(values)` (k x k), infinite entries `null`.
    pub d: Mat,
    /// `V` (k x k): eigenvectors in the coefficient space.
    pub v: Mat,
    /// Task directions (columns): object motions (6 x k) or wrenches.
    pub task: Mat,
    /// Input directions (columns): synergy motions (nz x k) or synergy forces.
    pub input: Mat,
}

impl ManipulabilityReport {
    pub(super) fn of(m: manipulability::Manipulability) -> ManipulabilityReport {
        let finite: Vec<Real> = m.values.iter().map(|v| v.unwrap_or(Real::INFINITY)).collect();
        let d = Mat::from_diagonal(&Vector::from_column_slice(&finite));
        ManipulabilityReport { values: m.values, d, v: m.v, task: m.task, input: m.input }
    }
}

/// [`ManipulabilityReport`] under the kinematic version's names.
#[derive(Serialize)]
pub(super) struct KinematicView<'a> {
    #[serde(rename = "D", serialize_with = "ser::matrix")]
    d: &'a Mat,
    #[serde(rename = "V", serialize_with = "ser::matrix")]
    v: &'a Mat,
    #[serde(serialize_with = "ser::matrix")]
    ueig: &'a Mat,
    #[serde(serialize_with = "ser::opt_numbers")]
    values: &'a [Option<Real>],
    #[serde(serialize_with = "ser::matrix")]
    zeig: &'a Mat,
}

impl<'a> KinematicView<'a> {
    pub(super) fn of(m: &'a ManipulabilityReport) -> Self {
        KinematicView { d: &m.d, v: &m.v, ueig: &m.task, values: &m.values, zeig: &m.input }
    }
}

/// [`ManipulabilityReport`] under the force version's names.
#[derive(Serialize)]
pub(super) struct ForceView<'a> {
    #[serde(rename = "D", serialize_with = "ser::matrix")]
    d: &'a Mat,
    #[serde(rename = "V", serialize_with = "ser::matrix")]
    v: &'a Mat,
    #[serde(serialize_with = "ser::matrix")]
    seig: &'a Mat,
    #[serde(serialize_with = "ser::opt_numbers")]
    values: &'a [Option<Real>],
    #[serde(serialize_with = "ser::matrix")]
    weig: &'a Mat,
}

impl<'a> ForceView<'a> {
    pub(super) fn of(m: &'a ManipulabilityReport) -> Self {
        ForceView { d: &m.d, v: &m.v, seig: &m.input, values: &m.values, weig: &m.task }
    }
}
