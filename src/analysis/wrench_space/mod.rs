//! Wrench-space grasp quality: the force-closure test, the Ferrari–Canny epsilon (radius
//! of the largest origin-centred ball inside the grasp wrench space) in its L1 and
//! L-infinity forms, the volume of the grasp wrench space and the linearisation error of
//! the friction cones. Not part of SynGrasp 2.2 (its quality indices are in
//! [`crate::analysis::quality`]); used to judge the planner's candidates.
//!
//! ## Model
//! Contacts are hard-finger (point contacts with Coulomb friction `mu`; no torsional
//! friction). Contact `i` at `c_i` (world) with the unit inward normal `n_i` can push
//! with any force `f` in its friction cone `{f : |f - (f.n) n| <= mu (f.n)}`. The cone is
//! linearised by `k` edges `f_ij = n_i + mu (cos t_j t1_i + sin t_j t2_i)`,
//! `t_j = 2 pi j / k` (unit normal component; `t1_i` is the unit projection onto the
//! tangent plane of the world axis least aligned with `n_i` — first of x, y, z on ties —
//! and `t2_i = n_i x t1_i`). The primitive wrench of an edge is
//! `w_ij = (f_ij, (c_i - o) x f_ij / rho)` (6, force then torque), `o` the object
//! centre and `rho` the **torque scale** (a length) that makes torques commensurate
//! with forces; every result says which `rho` it used.
//!
//! - **L1 grasp wrench space** (the sum of the normal components of the contact forces is
//!   at most 1): `W1 = conv{w_ij}`.
//! - **L-infinity grasp wrench space** (each normal component at most 1): the Minkowski
//!   sum `Winf = W_1 (+) ... (+) W_nc` with `W_i = conv({0} U {w_ij}_j)`.
//! - **Force closure** (with the linearised cones): the origin is interior to `W1`
//!   (equivalently to `Winf`), i.e. `epsilon > 0`.
//! - **Epsilon** of a convex set `W` containing the origin: `min over facets of the
//!   distance from the origin to the facet hyperplane` (0 when not force closure).
//!   `W1 subset Winf subset nc W1`, so `eps1 <= eps_inf <= nc eps1`.
//! - **Exact circular cones**: the cone `k`-gon is inscribed in the circle, so the
//!   linearised `eps1` is a lower bound of the exact-cone value; the circumscribed
//!   `k`-gon (edge radius `mu / cos(pi / k)`) gives an upper bound. Together with the
//!   analytic support function `h(u) = max_i (g_i.n_i + mu |g_i - (g_i.n_i) n_i|)`,
//!   `g_i = u_f + (u_tau x (c_i - o)) / rho`, sampled on directions, this brackets the
//!   exact value and shows the linearisation error.
//!
//! The hulls are [`crate::geometry::hull::ConvexHull`]'s construction (as
//! [`crate::geometry::hull::hull_summary`]); a hull computed on joggled input says so in
//! the warnings.
//!
//! **Layout**: `options` holds the settings ([`WrenchOptions`]), `results` what a call
//! returns ([`WrenchQuality`] and its parts), `primitives` the contacts, the linearised
//! cones and their primitive wrenches, `l1` force closure and the L1 epsilon (the search's
//! entry point and the hull's), `linf` the L-infinity epsilon, `exact_cones` the epsilon
//! of exact circular cones, and `support` the sampled minimum of a support function that
//! bounds both of those; this module joins them in [`wrench_quality`].

mod exact_cones;
mod l1;
mod linf;
mod options;
mod primitives;
mod results;
mod support;

pub use exact_cones::exact_cone_epsilon_of_grasp;
pub use l1::epsilon_l1;
pub use linf::exact_linf_epsilon_of_grasp;
pub use options::{EpsilonMethod, WrenchOptions};
pub(crate) use primitives::resolve_inputs;
pub use primitives::{cone_edges, contacts_of_grasp, primitive_wrenches, tangent_basis, WrenchContact};
pub use results::{ExactConeEpsilon, LinfEpsilon, LinfMethod, TorqueScaleSource, WrenchFacets, WrenchQuality};

use crate::analysis::epsilon_search;
use crate::error::Result;
use crate::math::{Real, Vec3};
use exact_cones::{exact_cone_bracket, exact_cone_search};
use l1::{epsilon_of_points, wrench_scale};
use linf::{linf_epsilon, minkowski_affordable};
use options::search_options;

/// Dimension of the wrench space (force then torque).
pub const WRENCH_DIM: usize = 6;

/// [`wrench_quality`] of a resolved grasp about its object centre, with the solid's
/// radius (when the object is a solid) as the default torque scale.
pub fn wrench_quality_of_grasp(g: &crate::grasp::Grasp, mu: Real, opts: &WrenchOptions) -> Result<WrenchQuality> {
    let cs = contacts_of_grasp(g)?;
    wrench_quality(&cs, &g.center, mu, g.solid.as_ref().map(|s| s.radius()), opts)
}

/// The full wrench-space quality of `contacts` (points and inward normals, world frame)
/// about the object centre `center` with friction `mu`. `object_radius` (e.g. a
/// solid's [`crate::scene::Solid::radius`]) is the default torque scale.
pub fn wrench_quality(
    contacts: &[WrenchContact],
    center: &Vec3,
    mu: Real,
    object_radius: Option<Real>,
    opts: &WrenchOptions,
) -> Result<WrenchQuality> {
    let (cs, rho, src) = resolve_inputs(contacts, center, mu, object_radius, opts)?;
    let k = opts.cone_edges;
    let mut warnings = vec![];
    let w = primitive_wrenches(&cs, center, mu, k, rho, 1.0);
    // Force closure and the L1 epsilon by the expanding polytope (as the planner finds
    // them); the full hull only where its volume or its facet normals (the seeds of the
    // sampled bounds) are wanted.
    // Where the polytope fails numerically (a degenerate input the hull survives by
    // joggling), the hull decides.
    let searched = epsilon_search::epsilon_l1(&w, &search_options(opts)).ok();
    let mut hull = None;
    let (fc, eps1, affine_dim) = match &searched {
        Some(l1) => (l1.force_closure, if l1.force_closure { l1.epsilon } else { 0.0 }, l1.affine_dim),
        None => {
            warnings.push("the L1 epsilon search failed numerically: force closure and epsilon by the hull".into());
            let h = epsilon_of_points(&w, opts, opts.volume, &mut warnings)?;
            let fc = h.affine_dim == WRENCH_DIM && h.depth > opts.force_closure_tol * wrench_scale(&w);
            let found = (fc, if fc { h.depth } else { 0.0 }, h.affine_dim);
            hull = Some(h);
            found
        }
    };
    let linf_bounds = fc && opts.linf && !minkowski_affordable(cs.len(), k, opts);
    let seeds_wanted = opts.method == EpsilonMethod::Hull && (opts.exact_cones || linf_bounds);
    if hull.is_none() && (opts.volume || seeds_wanted) {
        hull = Some(epsilon_of_points(&w, opts, opts.volume, &mut warnings)?);
    }
    let normals = hull.as_ref().map_or(&[][..], |h| h.normals.as_slice());

    let epsilon_linf = if !fc {
        LinfEpsilon { value: Some(0.0), lower: 0.0, upper: 0.0, method: LinfMethod::NotForceClosure }
    } else if !opts.linf {
        LinfEpsilon { value: None, lower: eps1, upper: cs.len() as Real * eps1, method: LinfMethod::NotComputed }
    } else {
        linf_epsilon(&w, cs.len(), k, eps1, normals, opts, &mut warnings)?
    };

    let exact = match (opts.exact_cones, opts.method) {
        (false, _) => None,
        (true, EpsilonMethod::Hull) => {
            Some(exact_cone_bracket(&cs, center, mu, rho, fc, normals, opts, &mut warnings)?)
        }
        (true, EpsilonMethod::Search) => Some(exact_cone_search(&cs, center, mu, rho, opts, &mut warnings)?),
    };

    let volume_l1 = match (&hull, opts.volume) {
        (Some(h), true) => h.volume,
        _ => Real::NAN,
    };
    let facets = hull.filter(|h| h.affine_dim == WRENCH_DIM && !h.normals.is_empty()).map(|h| {
        std::sync::Arc::new(WrenchFacets { affine_dim: h.affine_dim, planes: h.normals, scale: wrench_scale(&w) })
    });
    Ok(WrenchQuality {
        force_closure: fc,
        epsilon_l1: eps1,
        epsilon_linf,
        volume_l1,
        exact_cones: exact,
        torque_scale: rho,
        torque_scale_source: src,
        cone_edges: k,
        affine_dim,
        warnings,
        facets,
    })
}
