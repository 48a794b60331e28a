//! What the wrench-space quality returns: [`WrenchQuality`] and its parts (the
//! L-infinity and exact-cone epsilons, exact or bracketed) and where the torque scale came
//! from.

use std::sync::Arc;

use crate::math::Real;

/// Where the torque scale came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TorqueScaleSource {
    /// [`WrenchOptions::torque_scale`](super::WrenchOptions::torque_scale).
    Option,
    /// The object radius given by the caller (a solid's bounding radius).
    ObjectRadius,
    /// The largest distance of a contact from the object centre.
    MaxContactDistance,
}

impl TorqueScaleSource {
    pub fn name(self) -> &'static str {
        match self {
            TorqueScaleSource::Option => "option",
            TorqueScaleSource::ObjectRadius => "object_radius",
            TorqueScaleSource::MaxContactDistance => "max_contact_distance",
        }
    }
}

/// How the L-infinity epsilon was obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LinfMethod {
    /// Hull of the whole Minkowski sum: `value` is exact (for the linearised cones).
    MinkowskiHull,
    /// Too many Minkowski points: `lower = eps1`, `upper` = min of `nc eps1` and the
    /// support function `sum_i max(0, max_j u.w_ij)` sampled on directions.
    SupportBounds,
    /// The expanding inner polytope on the sum's support function (the sum is never
    /// formed): `value` is exact (for the linearised cones).
    SupportSearch,
    /// Not force closure: 0.
    NotForceClosure,
    /// Not asked for ([`WrenchOptions::linf`](super::WrenchOptions::linf) off):
    /// `lower = eps1`, `upper = nc eps1` (each contact's set lies in the L1 set, so their sum
    /// lies in `nc` times it).
    NotComputed,
}

/// The L-infinity epsilon: exact or bracketed.
#[derive(Debug, Clone, PartialEq)]
pub struct LinfEpsilon {
    /// The exact value when known.
    pub value: Option<Real>,
    pub lower: Real,
    pub upper: Real,
    pub method: LinfMethod,
}

/// The epsilon (L1) of exact circular friction cones.
#[derive(Debug, Clone, PartialEq)]
pub struct ExactConeEpsilon {
    /// The value, certified to `(upper - lower) <= exact_cone_rtol * upper`
    /// ([`EpsilonMethod::Search`](super::EpsilonMethod::Search)); `None` with
    /// [`EpsilonMethod::Hull`](super::EpsilonMethod::Hull), which only brackets it.
    pub value: Option<Real>,
    /// A lower bound: the inner polytope's inradius (search), or the epsilon of the
    /// inscribed `edges`-gon cones (hull).
    pub lower: Real,
    /// An upper bound: the least exact support value queried (search), or the smallest of
    /// the circumscribed-cone epsilon and the sampled exact support function (hull).
    pub upper: Real,
    /// Edges of the polygons of the hull bracket (0 for the search).
    pub edges: usize,
}

/// Wrench-space quality of a set of contacts.
#[derive(Debug, Clone, PartialEq)]
pub struct WrenchQuality {
    /// Whether the origin is interior to the L1 wrench space (linearised cones).
    pub force_closure: bool,
    /// Ferrari–Canny epsilon of the L1 wrench space (0 when not force closure).
    pub epsilon_l1: Real,
    /// Epsilon of the L-infinity wrench space.
    pub epsilon_linf: LinfEpsilon,
    /// 6-D volume of the L1 wrench space (0 when it is flat; NaN when not asked for,
    /// [`WrenchOptions::volume`](super::WrenchOptions::volume)).
    pub volume_l1: Real,
    /// Exact-cone bracket, when
    /// [`WrenchOptions::exact_cones`](super::WrenchOptions::exact_cones).
    pub exact_cones: Option<ExactConeEpsilon>,
    /// The torque scale `rho` every number above uses, and where it came from.
    pub torque_scale: Real,
    pub torque_scale_source: TorqueScaleSource,
    /// Cone edges `k` of the linearisation.
    pub cone_edges: usize,
    /// Affine dimension of the primitive wrenches (6 unless degenerate).
    pub affine_dim: usize,
    /// Notes (degenerate hull, joggled input, bounds instead of exact values).
    pub warnings: Vec<String>,
    /// The L1 wrench space's facets when its hull was built (for the volume or the
    /// sampled bounds) and is full-dimensional; `None` otherwise.
    pub facets: Option<Arc<WrenchFacets>>,
}

/// The facets of the L1 wrench space's 6-D hull as [`WrenchQuality`] built them, kept so
/// that drawing its sections ([`crate::analysis::wrench_sections::sections_of_wrench_facets`])
/// does not build the same hull again.
#[derive(Clone, PartialEq)]
pub struct WrenchFacets {
    /// Affine dimension of the primitive wrenches (6: the hull is full-dimensional).
    pub affine_dim: usize,
    /// The facets `n . w <= d` (`n` a unit 6-vector, force then torque over `rho`).
    pub planes: Vec<([Real; 6], Real)>,
    /// The largest absolute wrench coordinate, the scale of the relative tolerances.
    pub scale: Real,
}

impl std::fmt::Debug for WrenchFacets {
    /// The counts, not the thousands of planes.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("WrenchFacets")
            .field("affine_dim", &self.affine_dim)
            .field("planes", &self.planes.len())
            .field("scale", &self.scale)
            .finish()
    }
}
