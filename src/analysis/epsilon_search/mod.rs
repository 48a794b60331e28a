//! The Ferrari–Canny epsilon by a support-function search: the distance from the origin to
//! the boundary of a convex set `W` in the 6-D wrench space, `eps = min_{|u|=1} h(u)` with
//! `h(u) = max_{w in W} u.w` the support function, found without the whole boundary of `W`.
//!
//! ## Algorithm (an expanding polytope)
//! An inner polytope `P` (a simplicial polytope whose vertices are points of `W`) is grown
//! towards the part of `boundary(W)` nearest the origin:
//!
//! 1. `P` starts as a 6-simplex of sample points of `W` (the given wrenches, or points of
//!    the exact cones): the point farthest from their centroid, then repeatedly the point
//!    farthest from the affine span of those chosen (the same greedy choice, with the same
//!    tolerance, as the incremental convex hull of [`crate::geometry::hull::ConvexHull`]).
//!    When no sample lies farther than `coplanar_tol * scale` from that span, `W` is flat:
//!    not force closure, with `affine_dim < 6`.
//! 2. Repeatedly the facet of `P` with the smallest offset `d` (signed distance from the
//!    origin to its plane; negative when the origin is beyond it) and its unit outward
//!    normal `u` are taken, and the support point `s(u)` is queried:
//!    - `h(u) <= force_closure_tol * scale`: `W` lies (up to that tolerance) in the half
//!      space `u.x <= 0`: **not force closure**, `u` is the separating direction.
//!    - `h(u) - d <= coplanar_tol * scale` (the facet's plane supports `W`), or, for sets
//!      with curved boundaries, `min h - d <= rtol * min h`: **converged**. Then
//!      `d <= eps <= min over the queried u of h(u)` — `P` is inside `W`, so its inradius
//!      `d` is a lower bound, and every unit `u` gives `eps <= h(u)` — and the grasp is
//!      force closure when `d > force_closure_tol * scale`.
//!    - Otherwise `s(u)` lies beyond that facet: it becomes a vertex of `P`. The facets it
//!      sees (a connected set from the popped one, breadth first, heights above
//!      `coplanar_tol * scale`) are removed and the horizon ridges are coned to it.
//!
//! For a polytope `W` (linearised cones) each added point is a vertex of `W` not yet in
//! `P`, so the search ends after finitely many steps with the true nearest facet: the
//! value is the facet distance the full hull gives, up to round-off (and to
//! `coplanar_tol * scale` when a vertex lies that close to the facet plane). For the exact
//! circular cones (curved) it ends when the bounds close to `exact_cone_rtol`.
//! `P` only grows, so its inradius never decreases; facets far from the origin are never
//! refined, which is what makes the search cheaper than the full 6-D hull.
//!
//! ## Support functions
//! - **L1, linearised cones** (`W1 = conv{w_ij}`): `h(u) = max_ij u.w_ij`.
//! - **L-infinity, linearised cones** (`Winf = W_1 (+) ... (+) W_nc`,
//!   `W_i = conv({0} U {w_ij}_j)`): the support function of a Minkowski sum is the sum of
//!   the supports, `h(u) = sum_i max(0, max_j u.w_ij)`, its support point the sum of the
//!   contacts' ones: the `(k+1)^nc` points of the sum are never formed.
//! - **Exact circular cones**: contact `i`'s unit-normal-force disc
//!   `{n_i + mu t : t.n_i = 0, |t| <= 1}` maps to the ellipse
//!   `{c_i + a T1_i + b T2_i : a^2 + b^2 <= 1}` of the wrench space ([`ConeWrench`]), whose
//!   support function is `u.c_i + sqrt((u.T1_i)^2 + (u.T2_i)^2)` (closed form); L1 takes the
//!   max over contacts, L-infinity the sum of the positive parts.
//!
//! Tolerances are in [`EpsilonOptions`]; `scale` is the largest absolute coordinate of the
//! set (of the wrenches for the linearised cones, of the ellipses for the exact ones).

use crate::error::{Error, Result};
use crate::math::{Real, Vec3};

mod polytope;
mod support;

use polytope::search;
pub use support::{ConeWrench, ExactConesL1, ExactConesLinf, MinkowskiSum, PointHull, SupportFunction};

/// Dimension of the wrench space (force then torque / `rho`).
const D: usize = 6;

/// A wrench `(f, tau / rho)`, or a direction of the wrench space.
pub type Wrench = [Real; D];

/// Numerical settings of the search. `Default` matches the tolerances of
/// [`crate::analysis::wrench_space::WrenchOptions`] (`hull_tol`, `force_closure_tol`).
#[derive(Debug, Clone, PartialEq)]
pub struct EpsilonOptions {
    /// Coplanarity tolerance relative to `scale` (the hull's `hull_tol`): the affine-span
    /// test of the initial simplex, the visibility of a facet from a new point, and the
    /// stop when the support point lies that close to the nearest facet's plane.
    pub coplanar_tol: Real,
    /// Force closure when `eps > force_closure_tol * scale` (as the hull-based test).
    pub force_closure_tol: Real,
    /// Relative gap `(upper - lower) / upper` at which the search of a set with curved
    /// boundary (exact cones) stops. Not used for polytopes, which are searched to their
    /// exact nearest facet.
    pub exact_cone_rtol: Real,
    /// Sample points per exact cone (an inscribed polygon) for the initial simplex.
    pub exact_cone_samples: usize,
    /// Support queries at most; a search that reaches it returns `converged: false` with
    /// the bounds reached.
    pub max_iterations: usize,
    /// Facets the inner polytope may create (about 150 bytes each), stopping as
    /// `max_iterations` does: on nearly degenerate sums (six coplanar contacts on a
    /// hexagon) the polytope grows by thousands of facets a query and would exhaust the
    /// memory (gigabytes) long before the queries run out. The searches of ordinary grasps
    /// create a few thousand.
    pub max_facets: usize,
}

impl Default for EpsilonOptions {
    fn default() -> Self {
        EpsilonOptions {
            coplanar_tol: 1e-10,
            force_closure_tol: 1e-9,
            exact_cone_rtol: 1e-6,
            exact_cone_samples: 8,
            max_iterations: 20_000,
            max_facets: 400_000,
        }
    }
}

impl EpsilonOptions {
    /// Checks the settings; errors name the field.
    pub fn validate(&self) -> Result<()> {
        for (name, v) in [
            ("coplanar_tol", self.coplanar_tol),
            ("force_closure_tol", self.force_closure_tol),
            ("exact_cone_rtol", self.exact_cone_rtol),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::field(name, format!("must be a non-negative number, got {v}")));
            }
        }
        if !(self.exact_cone_rtol > 0.0 && self.exact_cone_rtol < 1.0) {
            return Err(Error::field("exact_cone_rtol", format!("must be in (0, 1), got {}", self.exact_cone_rtol)));
        }
        if !(3..=1024).contains(&self.exact_cone_samples) {
            return Err(Error::field(
                "exact_cone_samples",
                format!("must be in 3..=1024, got {}", self.exact_cone_samples),
            ));
        }
        if self.max_iterations == 0 {
            return Err(Error::field("max_iterations", "must be positive"));
        }
        if self.max_facets == 0 {
            return Err(Error::field("max_facets", "must be positive"));
        }
        Ok(())
    }
}

/// The epsilon of a convex set with its certificate.
#[derive(Debug, Clone, PartialEq)]
pub struct EpsilonResult {
    /// The origin is interior to the set: `lower > force_closure_tol * scale`.
    pub force_closure: bool,
    /// The Ferrari–Canny epsilon: 0 when not force closure; for a polytope the distance of
    /// the nearest facet (`lower`); for a curved set the midpoint of `[lower, upper]`.
    pub epsilon: Real,
    /// Bounds of `min_{|u|=1} h(u)` when force closure (the inradius of the inner polytope
    /// and the least support value queried); both 0 when not.
    pub lower: Real,
    pub upper: Real,
    /// The unit direction of the last nearest facet: the wrench direction the grasp resists
    /// least (`h(direction) = upper` when force closure); when not force closure a
    /// direction with `h(direction) <= force_closure_tol * scale` (a normal of the set's
    /// affine span when it is flat).
    pub direction: Wrench,
    /// `h(direction)`.
    pub direction_support: Real,
    /// The stop criterion was met (false only when `max_iterations` or `max_facets` ran out).
    pub converged: bool,
    /// Affine dimension of the sample points (6 unless the set is flat).
    pub affine_dim: usize,
    /// The scale of the tolerances (largest absolute coordinate of the set).
    pub scale: Real,
    /// Support queries made, vertices and live facets of the final inner polytope.
    pub iterations: usize,
    pub vertices: usize,
    pub facets: usize,
}

/// The cones of contacts `(point, inward normal)` (world frame) about `center`, friction
/// `mu`, torque scale `rho`. Errors name the contact with a non-finite point or a zero
/// normal, or the bad `mu` / `rho`.
pub fn cone_wrenches(contacts: &[(Vec3, Vec3)], center: &Vec3, mu: Real, rho: Real) -> Result<Vec<ConeWrench>> {
    if !(mu.is_finite() && mu >= 0.0) {
        return Err(Error::field("mu", format!("must be a non-negative number, got {mu}")));
    }
    if !(rho.is_finite() && rho > 0.0) {
        return Err(Error::field("torque_scale", format!("must be a positive length, got {rho}")));
    }
    if !center.iter().all(|x| x.is_finite()) {
        return Err(Error::field("center", "must be finite"));
    }
    contacts
        .iter()
        .enumerate()
        .map(|(i, (p, n))| {
            if !p.iter().all(|x| x.is_finite()) {
                return Err(Error::field(format!("contacts[{i}].point"), "must be finite"));
            }
            let nn = n.norm();
            if !(nn.is_finite() && nn > 1e-12) {
                return Err(Error::field(format!("contacts[{i}].normal"), "must be a finite non-zero vector"));
            }
            Ok(ConeWrench::new(p, n, center, mu, rho))
        })
        .collect()
}

/// L1 Ferrari–Canny epsilon of linearised cones: the distance from the origin to the
/// boundary of `conv(wrenches)` (each `(f, tau / rho)`), 0 when the origin is not strictly
/// inside. Equal to the smallest facet offset of the full hull (when force closure).
pub fn epsilon_l1(wrenches: &[Wrench], opts: &EpsilonOptions) -> Result<EpsilonResult> {
    check_wrenches(wrenches)?;
    opts.validate()?;
    let scale = max_abs(wrenches);
    search(&PointHull(wrenches), wrenches, scale, None, opts)
}

/// L-infinity epsilon of linearised cones: `wrenches` holds `per_contact` edge wrenches per
/// contact, contact after contact (as [`crate::analysis::wrench_space::primitive_wrenches`] returns
/// them); the set is the Minkowski sum of `conv({0} U contact's wrenches)`. The tolerance
/// scale is that of the L1 set (the largest wrench coordinate), so both decide force
/// closure alike.
pub fn epsilon_linf(wrenches: &[Wrench], per_contact: usize, opts: &EpsilonOptions) -> Result<EpsilonResult> {
    check_wrenches(wrenches)?;
    opts.validate()?;
    if per_contact == 0 || !wrenches.len().is_multiple_of(per_contact) {
        return Err(Error::field(
            "per_contact",
            format!("must be positive and divide the {} wrenches, got {per_contact}", wrenches.len()),
        ));
    }
    let mut samples = Vec::with_capacity(wrenches.len() + 1);
    samples.push([0.0; D]);
    samples.extend_from_slice(wrenches);
    search(&MinkowskiSum { wrenches, per_contact }, &samples, max_abs(wrenches), None, opts)
}

/// L1 epsilon of exact circular cones, to `opts.exact_cone_rtol` (relative): `lower` and
/// `upper` bracket it with `upper - lower <= exact_cone_rtol * upper` when converged.
pub fn epsilon_l1_exact_cones(cones: &[ConeWrench], opts: &EpsilonOptions) -> Result<EpsilonResult> {
    opts.validate()?;
    let (samples, scale) = cone_samples(cones, opts)?;
    search(&ExactConesL1(cones), &samples, scale, Some(opts.exact_cone_rtol), opts)
}

/// L-infinity epsilon of exact circular cones, to `opts.exact_cone_rtol` (relative).
pub fn epsilon_linf_exact_cones(cones: &[ConeWrench], opts: &EpsilonOptions) -> Result<EpsilonResult> {
    opts.validate()?;
    let (mut samples, scale) = cone_samples(cones, opts)?;
    samples.insert(0, [0.0; D]);
    search(&ExactConesLinf(cones), &samples, scale, Some(opts.exact_cone_rtol), opts)
}

/// The search for any convex set given by its support function `set`, with `samples`
/// points of the set (their affine span must be the set's: they give the initial simplex
/// and the flatness test) and the tolerance `scale`. `rtol`: `None` for a polytope
/// (searched to its exact nearest facet), `Some(r)` for a curved set.
pub fn epsilon_of_support(
    set: &dyn SupportFunction,
    samples: &[Wrench],
    scale: Real,
    rtol: Option<Real>,
    opts: &EpsilonOptions,
) -> Result<EpsilonResult> {
    check_wrenches(samples)?;
    opts.validate()?;
    if !(scale.is_finite() && scale > 0.0) {
        return Err(Error::field("scale", format!("must be a positive number, got {scale}")));
    }
    search(set, samples, scale, rtol, opts)
}

fn check_wrenches(w: &[Wrench]) -> Result<()> {
    for (i, x) in w.iter().enumerate() {
        if !x.iter().all(|v| v.is_finite()) {
            return Err(Error::field(format!("wrenches[{i}]"), "must be finite"));
        }
    }
    if w.len() >= u32::MAX as usize / 2 {
        return Err(Error::field("wrenches", "too many points"));
    }
    Ok(())
}

fn cone_samples(cones: &[ConeWrench], opts: &EpsilonOptions) -> Result<(Vec<Wrench>, Real)> {
    for (i, c) in cones.iter().enumerate() {
        if !(c.normal.iter().chain(c.tangent.iter().flatten()).all(|v| v.is_finite())) {
            return Err(Error::field(format!("cones[{i}]"), "must be finite"));
        }
    }
    let k = opts.exact_cone_samples;
    let samples: Vec<Wrench> = cones
        .iter()
        .flat_map(|c| (0..k).map(move |j| c.at(2.0 * std::f64::consts::PI * j as Real / k as Real)))
        .collect();
    let scale = cones.iter().map(ConeWrench::max_abs).fold(0.0, Real::max);
    Ok((samples, scale))
}

fn max_abs(w: &[Wrench]) -> Real {
    let m = w.iter().flat_map(|x| x.iter()).fold(0.0, |a: Real, &b| a.max(b.abs()));
    if m > 0.0 {
        m
    } else {
        1.0
    }
}

fn dot(a: &Wrench, b: &Wrench) -> Real {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3] + a[4] * b[4] + a[5] * b[5]
}

fn add_to(a: &mut Wrench, b: &Wrench) {
    a.iter_mut().zip(b).for_each(|(x, y)| *x += y);
}

fn sub(a: &Wrench, b: &Wrench) -> Wrench {
    std::array::from_fn(|i| a[i] - b[i])
}
