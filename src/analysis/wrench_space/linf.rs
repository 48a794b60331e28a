//! The L-infinity epsilon: exact from the hull of the Minkowski sum when it is small
//! enough, else by the expanding polytope on the sum's support function, or bracketed by
//! the L1 epsilon and a sampled support function (the hull method).

use super::support::{min_support, nearest_normals, LinfSupport};
use super::{contacts_of_grasp, primitive_wrenches, resolve_inputs};
use super::{search_options, EpsilonMethod, LinfEpsilon, LinfMethod, WrenchOptions};
use crate::analysis::epsilon_search;
use crate::error::Result;
use crate::geometry::hull::hull_summary;
use crate::math::Real;

/// The L-infinity Minkowski sum of `nc` contacts with `k` edges each has at most
/// `linf_max_points` points `(k + 1)^nc`: its hull gives the exact value.
pub(super) fn minkowski_affordable(nc: usize, k: usize, opts: &WrenchOptions) -> bool {
    minkowski_points(nc, k, opts).is_some()
}

fn minkowski_points(nc: usize, k: usize, opts: &WrenchOptions) -> Option<usize> {
    (0..nc).try_fold(1usize, |acc, _| acc.checked_mul(k + 1)).filter(|&c| c <= opts.linf_max_points)
}

/// The L-infinity epsilon of grasp `g` (friction `mu`, the contacts and torque scale of
/// [`wrench_quality_of_grasp`](super::wrench_quality_of_grasp)) exactly, whatever
/// `opts.method`: from the hull of the Minkowski sum when it has at most
/// `opts.linf_max_points` points, else by the expanding polytope on the sum's support
/// function, which ends at the sum's nearest facet (bracketed, with a warning, only if it
/// runs out of support queries or of facets, `EpsilonOptions::max_facets`). `force_closure`
/// and `eps1` are the L1 set's, which decide the grasp's force closure for both sets.
pub fn exact_linf_epsilon_of_grasp(
    g: &crate::grasp::Grasp,
    mu: Real,
    opts: &WrenchOptions,
    force_closure: bool,
    eps1: Real,
    warnings: &mut Vec<String>,
) -> Result<LinfEpsilon> {
    if !force_closure {
        return Ok(LinfEpsilon { value: Some(0.0), lower: 0.0, upper: 0.0, method: LinfMethod::NotForceClosure });
    }
    let contacts = contacts_of_grasp(g)?;
    let (cs, rho, _) = resolve_inputs(&contacts, &g.center, mu, g.solid.as_ref().map(|s| s.radius()), opts)?;
    let w = primitive_wrenches(&cs, &g.center, mu, opts.cone_edges, rho, 1.0);
    let search = WrenchOptions { method: EpsilonMethod::Search, ..opts.clone() };
    linf_epsilon(&w, cs.len(), opts.cone_edges, eps1, &[], &search, warnings)
}

pub(super) fn linf_epsilon(
    w: &[[Real; 6]],
    nc: usize,
    k: usize,
    eps1: Real,
    l1_normals: &[([Real; 6], Real)],
    opts: &WrenchOptions,
    warnings: &mut Vec<String>,
) -> Result<LinfEpsilon> {
    let per = k + 1;
    if let Some(count) = minkowski_points(nc, k, opts) {
        // Every sum of one point (0 or an edge wrench) per contact.
        let mut pts: Vec<[Real; 6]> = Vec::with_capacity(count);
        let mut idx = vec![0usize; nc];
        for _ in 0..count {
            let mut p = [0.0; 6];
            for (i, &j) in idx.iter().enumerate() {
                if j > 0 {
                    let wij = &w[i * k + j - 1];
                    p.iter_mut().zip(wij).for_each(|(a, b)| *a += b);
                }
            }
            pts.push(p);
            for d in idx.iter_mut() {
                *d += 1;
                if *d < per {
                    break;
                }
                *d = 0;
            }
        }
        let hull = hull_summary(&pts, opts.hull_tol, opts.seed, false)?;
        if hull.joggle > 0.0 {
            warnings
                .push(format!("the L-infinity hull was computed on input joggled by {:.1e} (relative)", hull.joggle));
        }
        let v = hull.offsets.iter().copied().fold(Real::INFINITY, Real::min).max(0.0);
        return Ok(LinfEpsilon { value: Some(v), lower: v, upper: v, method: LinfMethod::MinkowskiHull });
    }
    if opts.method == EpsilonMethod::Search {
        let r = epsilon_search::epsilon_linf(w, k, &search_options(opts))?;
        if !r.converged {
            warnings.push(format!(
                "the L-infinity search stopped after {} support queries and {} facets: epsilon_linf is bracketed",
                r.iterations, r.facets
            ));
            return Ok(LinfEpsilon {
                value: None,
                lower: r.lower.max(eps1),
                upper: r.upper.max(eps1),
                method: LinfMethod::SupportSearch,
            });
        }
        return Ok(LinfEpsilon {
            value: Some(r.epsilon),
            lower: r.epsilon,
            upper: r.epsilon,
            method: LinfMethod::SupportSearch,
        });
    }
    let support = LinfSupport::new(&w[..nc * k], k);
    let h = |u: &[Real; 6]| support.at(u);
    let seeds = nearest_normals(l1_normals, opts.support_seeds);
    let upper = min_support(&h, &seeds, opts.support_samples, opts.support_refine, opts.seed).min(nc as Real * eps1);
    warnings.push(format!(
        "the L-infinity Minkowski sum has {}^{} points (> {}): epsilon_linf is bracketed by eps1 and a sampled support function",
        per, nc, opts.linf_max_points
    ));
    Ok(LinfEpsilon { value: None, lower: eps1, upper: upper.max(eps1), method: LinfMethod::SupportBounds })
}
