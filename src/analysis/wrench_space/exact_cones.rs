//! The epsilon of exact circular friction cones: by the search on the cones' closed-form
//! support function, or bracketed between inscribed and circumscribed polygonal cones
//! and a sampled exact support function (the hull method).

use super::l1::{epsilon_of_points, wrench_scale};
use super::support::{min_support, nearest_normals};
use super::{contacts_of_grasp, primitive_wrenches, resolve_inputs, search_options};
use super::{ExactConeEpsilon, WrenchContact, WrenchOptions, WRENCH_DIM};
use crate::analysis::epsilon_search;
use crate::error::Result;
use crate::math::{Real, Vec3};

/// The L1 epsilon of exact circular friction cones of grasp `g` with friction `mu`, by
/// the search on the cones' closed-form support function to `1e-6` relative (`value`
/// when converged, always the bracket `lower..upper`), with the torque scale and contacts
/// [`wrench_quality_of_grasp`](super::wrench_quality_of_grasp) uses; the search's warnings
/// are added to `warnings`.
pub fn exact_cone_epsilon_of_grasp(
    g: &crate::grasp::Grasp,
    mu: Real,
    opts: &WrenchOptions,
    warnings: &mut Vec<String>,
) -> Result<ExactConeEpsilon> {
    let contacts = contacts_of_grasp(g)?;
    let (cs, rho, _) = resolve_inputs(&contacts, &g.center, mu, g.solid.as_ref().map(|s| s.radius()), opts)?;
    exact_cone_search(&cs, &g.center, mu, rho, opts, warnings)
}

/// The exact-cone epsilon by the search on the cones' closed-form support function.
pub(super) fn exact_cone_search(
    cs: &[WrenchContact],
    center: &Vec3,
    mu: Real,
    rho: Real,
    opts: &WrenchOptions,
    warnings: &mut Vec<String>,
) -> Result<ExactConeEpsilon> {
    let pairs: Vec<(Vec3, Vec3)> = cs.iter().map(|c| (c.point, c.normal)).collect();
    let cones = epsilon_search::cone_wrenches(&pairs, center, mu, rho)?;
    let r = epsilon_search::epsilon_l1_exact_cones(&cones, &search_options(opts))?;
    if !r.converged {
        warnings.push(format!(
            "the exact-cone search stopped after {} support queries and {} facets: its epsilon is bracketed",
            r.iterations, r.facets
        ));
    }
    Ok(ExactConeEpsilon {
        value: r.converged.then_some(r.epsilon),
        lower: r.lower,
        upper: r.upper.max(r.lower),
        edges: 0,
    })
}

#[allow(clippy::too_many_arguments)]
pub(super) fn exact_cone_bracket(
    cs: &[WrenchContact],
    center: &Vec3,
    mu: Real,
    rho: Real,
    fc: bool,
    l1_normals: &[([Real; 6], Real)],
    opts: &WrenchOptions,
    warnings: &mut Vec<String>,
) -> Result<ExactConeEpsilon> {
    let ke = opts.exact_cone_edges;
    let inner = primitive_wrenches(cs, center, mu, ke, rho, 1.0);
    let in_hull = epsilon_of_points(&inner, opts, false, warnings)?;
    let tol = opts.force_closure_tol * wrench_scale(&inner);
    let lower = if in_hull.affine_dim == WRENCH_DIM && in_hull.depth > tol { in_hull.depth } else { 0.0 };
    let outer = primitive_wrenches(cs, center, mu, ke, rho, 1.0 / (std::f64::consts::PI / ke as Real).cos());
    let out_hull = epsilon_of_points(&outer, opts, false, warnings)?;
    let mut upper = if out_hull.affine_dim == WRENCH_DIM { out_hull.depth.max(0.0) } else { 0.0 };
    if fc || lower > 0.0 {
        let rel: Vec<Vec3> = cs.iter().map(|c| c.point - center).collect();
        let h = |u: &[Real; 6]| -> Real {
            let uf = Vec3::new(u[0], u[1], u[2]);
            let ut = Vec3::new(u[3], u[4], u[5]);
            cs.iter()
                .zip(&rel)
                .map(|(c, r)| {
                    let g = uf + ut.cross(r) / rho;
                    let gn = g.dot(&c.normal);
                    gn + mu * (g - c.normal * gn).norm()
                })
                .fold(Real::NEG_INFINITY, Real::max)
        };
        let mut seeds = nearest_normals(&in_hull.normals, opts.support_seeds);
        seeds.extend(nearest_normals(l1_normals, opts.support_seeds));
        upper = upper.min(min_support(
            &h,
            &seeds,
            opts.support_samples / 4,
            opts.support_refine,
            opts.seed.wrapping_add(1),
        ));
    }
    Ok(ExactConeEpsilon { value: None, lower, upper: upper.max(lower), edges: ke })
}
