//! Forces of the grasp: the best internal forces within the friction cones (eq. 9's
//! parametrisation) and the wrench-space quality (force closure, Ferrari-Canny epsilon).

use super::ser;
use crate::analysis::forces;
use crate::analysis::wrench_space::WrenchQuality;
use crate::math::{Real, Vector};
use serde::Serialize;

/// The `contact_forces` key: the best internal forces ([`forces::best_internal_forces`]).
#[derive(Debug, Clone, Serialize)]
pub struct ContactForces {
    /// The internal-force basis used: `"E"` or, when it has columns, `"Es"`.
    pub basis: &'static str,
    #[serde(serialize_with = "ser::number")]
    pub cost: Real,
    /// Whether every contact is inside its friction cone and force bounds.
    pub feasible: bool,
    pub fmax: Real,
    pub fmin: Real,
    /// The friction check of every contact.
    pub friction: Vec<FrictionReport>,
    pub iterations: usize,
    /// `|J' lambda|` ([`forces::joint_effort`], unweighted).
    #[serde(serialize_with = "ser::number")]
    pub joint_effort: Real,
    /// `J' lambda` (nq).
    #[serde(serialize_with = "ser::vector")]
    pub joint_torques: Vector,
    /// Contact forces (nl; the three force components of every contact first).
    #[serde(serialize_with = "ser::vector")]
    pub lambda: Vector,
    pub mu: Real,
    /// Coefficients in the basis.
    #[serde(serialize_with = "ser::vector")]
    pub y: Vector,
}

/// One contact's friction check ([`forces::FrictionCheck`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FrictionReport {
    /// Angle of the force from the normal (rad).
    #[serde(serialize_with = "ser::number")]
    pub angle: Real,
    #[serde(serialize_with = "ser::number")]
    pub cone_margin: Real,
    pub inside_cone: bool,
    #[serde(serialize_with = "ser::number")]
    pub normal_force: Real,
    #[serde(serialize_with = "ser::number")]
    pub tangential_force: Real,
}

impl FrictionReport {
    pub(super) fn of(c: &forces::FrictionCheck) -> FrictionReport {
        FrictionReport {
            angle: c.angle,
            cone_margin: c.cone_margin,
            inside_cone: c.inside_cone,
            normal_force: c.normal_force,
            tangential_force: c.tangential_force,
        }
    }
}

/// The `wrench_space` key ([`WrenchQuality`], hard-finger linearised cones).
#[derive(Debug, Clone, Serialize)]
pub struct WrenchSpaceReport {
    pub affine_dim: usize,
    pub cone_edges: usize,
    #[serde(serialize_with = "ser::number")]
    pub epsilon_l1: Real,
    /// The L1 epsilon of exact circular cones, when asked for
    /// (`Options::wrench_space_exact_cones`; the key is absent otherwise).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub epsilon_exact_cones: Option<ExactConesReport>,
    pub epsilon_linf: EpsilonLinfReport,
    /// The L-infinity epsilon found exactly, when asked for
    /// (`Options::wrench_space_linf_exact`; the key is absent otherwise).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub epsilon_linf_exact: Option<EpsilonLinfReport>,
    pub force_closure: bool,
    pub mu: Real,
    #[serde(serialize_with = "ser::number")]
    pub torque_scale: Real,
    pub torque_scale_source: &'static str,
    #[serde(serialize_with = "ser::number")]
    pub volume_l1: Real,
    /// The 6-D hull's facets the volume was computed on (not serialised): the page draws
    /// the wrench space's sections from them.
    #[serde(skip)]
    pub facets: Option<std::sync::Arc<crate::analysis::wrench_space::WrenchFacets>>,
}

/// The L1 epsilon of exact circular cones: `value` within `rtol` (relative) when the search
/// converged (`null` otherwise), always bracketed by `lower` and `upper`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExactConesReport {
    #[serde(serialize_with = "ser::number")]
    pub lower: Real,
    #[serde(serialize_with = "ser::number")]
    pub rtol: Real,
    #[serde(serialize_with = "ser::number")]
    pub upper: Real,
    #[serde(serialize_with = "ser::opt_number")]
    pub value: Option<Real>,
}

/// The L-infinity epsilon: exact (`value`) or bracketed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EpsilonLinfReport {
    #[serde(serialize_with = "ser::number")]
    pub lower: Real,
    /// `MinkowskiHull`, `SupportSearch`, `SupportBounds`, `NotForceClosure` or
    /// `NotComputed` (`Options::wrench_space_linf` off).
    pub method: String,
    #[serde(serialize_with = "ser::number")]
    pub upper: Real,
    #[serde(serialize_with = "ser::opt_number")]
    pub value: Option<Real>,
}

impl EpsilonLinfReport {
    pub(super) fn of(e: &crate::analysis::wrench_space::LinfEpsilon) -> EpsilonLinfReport {
        EpsilonLinfReport { lower: e.lower, method: format!("{:?}", e.method), upper: e.upper, value: e.value }
    }
}

impl WrenchSpaceReport {
    pub(super) fn of(q: &WrenchQuality, mu: Real) -> WrenchSpaceReport {
        WrenchSpaceReport {
            affine_dim: q.affine_dim,
            cone_edges: q.cone_edges,
            epsilon_l1: q.epsilon_l1,
            epsilon_exact_cones: None,
            epsilon_linf: EpsilonLinfReport::of(&q.epsilon_linf),
            epsilon_linf_exact: None,
            force_closure: q.force_closure,
            mu,
            torque_scale: q.torque_scale,
            torque_scale_source: q.torque_scale_source.name(),
            volume_l1: q.volume_l1,
            facets: q.facets.clone(),
        }
    }
}
