//! The numerical settings of the wrench-space quality ([`WrenchOptions`], with the
//! defaults the planner and the CLI use) and the tolerances they give the epsilon search.

use crate::analysis::epsilon_search;
use crate::error::{Error, Result};
use crate::math::Real;

/// Numerical settings of the wrench-space quality. `Default` gives the values used by
/// the planner and the CLI.
#[derive(Debug, Clone, PartialEq)]
pub struct WrenchOptions {
    /// Edges `k` of each linearised friction cone (at least 3).
    pub cone_edges: usize,
    /// Torque scale `rho` (a length, model units). `None`: the object radius passed to
    /// [`wrench_quality`](super::wrench_quality), or else the largest distance of a contact
    /// from the centre.
    pub torque_scale: Option<Real>,
    /// Coplanarity tolerance of the hull, relative to the largest wrench coordinate.
    pub hull_tol: Real,
    /// The grasp is force closure when `epsilon > force_closure_tol * scale` (`scale` the
    /// largest wrench coordinate).
    pub force_closure_tol: Real,
    /// Also bracket the epsilon of exact circular cones.
    pub exact_cones: bool,
    /// Edges of the inscribed / circumscribed polygons used for that bracket.
    pub exact_cone_edges: usize,
    /// Compute the volume of the L1 wrench space (the full 6-D hull). When off, and no
    /// sampled bound needs the hull's facet normals, the hull is not built and
    /// [`WrenchQuality::volume_l1`](super::WrenchQuality::volume_l1) is NaN.
    pub volume: bool,
    /// Find the L-infinity epsilon at all. When off it is
    /// [`LinfMethod::NotComputed`](super::LinfMethod::NotComputed): only the bracket every
    /// force-closure grasp has, `[eps1, nc eps1]`, at no cost.
    pub linf: bool,
    /// Compute the L-infinity epsilon exactly (hull of the Minkowski sum) only when the
    /// sum has at most this many points `(k + 1)^nc`; otherwise give bounds.
    pub linf_max_points: usize,
    /// Random directions of the support-function bounds (plus the L1 facet normals and a
    /// local refinement).
    pub support_samples: usize,
    /// L1 facet normals tried as directions of the support-function bounds: `None` every
    /// facet's, `Some(m)` those of the `m` facets nearest the origin.
    pub support_seeds: Option<usize>,
    /// Best directions the local refinement of the support-function bounds starts from.
    pub support_refine: usize,
    /// Seed of those directions (and of a joggle, if one is needed).
    pub seed: u64,
    /// How the epsilons are found where the full hull is not needed: by the expanding
    /// inner polytope of [`crate::analysis::epsilon_search`] (exact), or by the hull and
    /// sampled support bounds (the reference the search is tested against).
    pub method: EpsilonMethod,
}

/// See [`WrenchOptions::method`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EpsilonMethod {
    /// The expanding inner polytope: the L1 epsilon of [`epsilon_l1`](super::epsilon_l1), the
    /// exact L-infinity epsilon beyond `linf_max_points`, the exact-cone epsilon to
    /// `exact_cone_rtol`.
    Search,
    /// The full hull, the support-function bracket of L-infinity and of exact cones.
    Hull,
}

impl Default for WrenchOptions {
    fn default() -> Self {
        WrenchOptions {
            cone_edges: 8,
            torque_scale: None,
            hull_tol: 1e-10,
            force_closure_tol: 1e-9,
            exact_cones: true,
            exact_cone_edges: 16,
            volume: true,
            linf: true,
            linf_max_points: 750,
            support_samples: 2000,
            support_seeds: None,
            support_refine: 8,
            seed: 1,
            method: EpsilonMethod::Search,
        }
    }
}

impl WrenchOptions {
    /// Checks the settings; errors name the field.
    pub fn validate(&self) -> Result<()> {
        if self.cone_edges < 3 || self.cone_edges > 1024 {
            return Err(Error::field("cone_edges", format!("must be in 3..=1024, got {}", self.cone_edges)));
        }
        if self.exact_cones && (self.exact_cone_edges < 3 || self.exact_cone_edges > 1024) {
            return Err(Error::field(
                "exact_cone_edges",
                format!("must be in 3..=1024, got {}", self.exact_cone_edges),
            ));
        }
        if let Some(r) = self.torque_scale {
            if !(r.is_finite() && r > 0.0) {
                return Err(Error::field("torque_scale", format!("must be a positive length, got {r}")));
            }
        }
        for (name, v) in [("hull_tol", self.hull_tol), ("force_closure_tol", self.force_closure_tol)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::field(name, format!("must be a non-negative number, got {v}")));
            }
        }
        Ok(())
    }
}

/// The search's tolerances from the wrench options (the same coplanarity and
/// force-closure tolerances as the hull).
pub(super) fn search_options(opts: &WrenchOptions) -> epsilon_search::EpsilonOptions {
    epsilon_search::EpsilonOptions {
        coplanar_tol: opts.hull_tol,
        force_closure_tol: opts.force_closure_tol,
        ..Default::default()
    }
}
