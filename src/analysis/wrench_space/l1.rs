//! Force closure and the L1 epsilon: [`epsilon_l1`] (the expanding polytope, or the
//! hull), and the epsilon, affine dimension, volume and facets of the hull of a set of
//! wrenches that the other parts share.

use super::{primitive_wrenches, resolve_inputs, search_options, EpsilonMethod, WrenchContact};
use super::{WrenchOptions, WRENCH_DIM};
use crate::analysis::epsilon_search;
use crate::error::Result;
use crate::geometry::hull::hull_summary;
use crate::math::{Real, Vec3};

/// Force closure and the L1 epsilon only (the cheap part of
/// [`wrench_quality`](super::wrench_quality)), as the planner uses:
/// `(force_closure, epsilon_l1, torque_scale)`.
pub fn epsilon_l1(
    contacts: &[WrenchContact],
    center: &Vec3,
    mu: Real,
    object_radius: Option<Real>,
    opts: &WrenchOptions,
) -> Result<(bool, Real, Real)> {
    let (cs, rho, _) = resolve_inputs(contacts, center, mu, object_radius, opts)?;
    let w = primitive_wrenches(&cs, center, mu, opts.cone_edges, rho, 1.0);
    if opts.method == EpsilonMethod::Search {
        let r = epsilon_search::epsilon_l1(&w, &search_options(opts))?;
        return Ok((r.force_closure, r.epsilon, rho));
    }
    let mut warnings = vec![];
    let l1 = epsilon_of_points(&w, opts, false, &mut warnings)?;
    let fc = l1.affine_dim == WRENCH_DIM && l1.depth > opts.force_closure_tol * wrench_scale(&w);
    Ok((fc, if fc { l1.depth } else { 0.0 }, rho))
}

/// The volume is given when the bound on its error from the hull's coplanarity tolerance
/// and joggle ([`crate::geometry::hull::HullSummary::volume_uncertainty`]) is at most this
/// fraction of it.
const VOLUME_RESOLVED_RTOL: Real = 1e-2;

/// An unjoggled hull's volume whose bound is above this fraction of it comes with a
/// warning stating the bound (the tolerance alone bounds regular grasps' volumes to
/// ~4e-9; a joggled volume always states its bound).
const VOLUME_STATED_RTOL: Real = 1e-6;

pub(super) fn wrench_scale(w: &[[Real; 6]]) -> Real {
    w.iter().flat_map(|x| x.iter()).fold(0.0, |a: Real, &b| a.max(b.abs())).max(Real::MIN_POSITIVE)
}

pub(super) struct HullEpsilon {
    pub(super) affine_dim: usize,
    /// Min facet offset (distance origin -> facet plane, negative if outside); 0 if flat.
    pub(super) depth: Real,
    pub(super) volume: Real,
    /// Facet normals and offsets.
    pub(super) normals: Vec<([Real; 6], Real)>,
}

pub(super) fn epsilon_of_points(
    w: &[[Real; 6]],
    opts: &WrenchOptions,
    want_volume: bool,
    warnings: &mut Vec<String>,
) -> Result<HullEpsilon> {
    if w.len() <= WRENCH_DIM {
        return Ok(HullEpsilon { affine_dim: w.len().saturating_sub(1), depth: 0.0, volume: 0.0, normals: vec![] });
    }
    let hull = hull_summary(w, opts.hull_tol, opts.seed, want_volume)?;
    if hull.joggle > 0.0 {
        warnings.push(format!("the wrench hull was computed on input joggled by {:.1e} (relative)", hull.joggle));
    }
    if hull.affine_dim < WRENCH_DIM {
        return Ok(HullEpsilon { affine_dim: hull.affine_dim, depth: 0.0, volume: 0.0, normals: vec![] });
    }
    let mut volume = hull.volume;
    if want_volume && hull.volume_uncertainty > VOLUME_RESOLVED_RTOL * hull.volume {
        // A wrench space thinner than the joggle or the coplanarity tolerance: its volume
        // is mostly theirs (6x and 4e8x the exact one in the joggled cases that showed it).
        warnings.push(format!(
            "volume_l1 not resolved: the wrench space is thinner than the hull's {} (volume {:.1e}, uncertainty {:.1e})",
            if hull.joggle > 0.0 { "joggle" } else { "coplanarity tolerance" },
            hull.volume,
            hull.volume_uncertainty
        ));
        volume = Real::NAN;
    } else if want_volume && hull.joggle > 0.0 {
        warnings.push(format!(
            "volume_l1 is the joggled hull's, within {:.1e} (relative) of the exact one",
            hull.volume_uncertainty / hull.volume
        ));
    } else if want_volume && hull.volume_uncertainty > VOLUME_STATED_RTOL * hull.volume {
        warnings.push(format!(
            "volume_l1 is within {:.1e} (relative) of the exact one: the wrench space is thin against the hull's coplanarity tolerance",
            hull.volume_uncertainty / hull.volume
        ));
    }
    let depth = hull.offsets.iter().copied().fold(Real::INFINITY, Real::min);
    Ok(HullEpsilon { affine_dim: WRENCH_DIM, depth, volume, normals: hull.planes::<WRENCH_DIM>() })
}
