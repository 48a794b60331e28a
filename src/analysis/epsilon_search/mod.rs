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
use std::cmp::Ordering;
use std::collections::BinaryHeap;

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
}

impl Default for EpsilonOptions {
    fn default() -> Self {
        EpsilonOptions {
            coplanar_tol: 1e-10,
            force_closure_tol: 1e-9,
            exact_cone_rtol: 1e-6,
            exact_cone_samples: 8,
            max_iterations: 20_000,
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
    /// The stop criterion was met (false only when `max_iterations` ran out).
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

/// A convex set of the wrench space given by its support function.
pub trait SupportFunction {
    /// `h(u) = max_{w in W} u.w` and a point of `W` where it is attained.
    fn support(&self, u: &Wrench) -> (Real, Wrench);
}

/// The convex hull of points (the L1 set of linearised cones).
pub struct PointHull<'a>(pub &'a [Wrench]);

impl SupportFunction for PointHull<'_> {
    fn support(&self, u: &Wrench) -> (Real, Wrench) {
        let mut best = (Real::NEG_INFINITY, [0.0; D]);
        for w in self.0 {
            let h = dot(u, w);
            if h > best.0 {
                best = (h, *w);
            }
        }
        best
    }
}

/// The Minkowski sum of `conv({0} U group)` over consecutive groups of `per_contact`
/// points (the L-infinity set of linearised cones).
pub struct MinkowskiSum<'a> {
    pub wrenches: &'a [Wrench],
    pub per_contact: usize,
}

impl SupportFunction for MinkowskiSum<'_> {
    fn support(&self, u: &Wrench) -> (Real, Wrench) {
        let mut total = 0.0;
        let mut s = [0.0; D];
        for group in self.wrenches.chunks(self.per_contact.max(1)) {
            let mut best = (0.0, None);
            for w in group {
                let h = dot(u, w);
                if h > best.0 {
                    best = (h, Some(w));
                }
            }
            if let (h, Some(w)) = best {
                total += h;
                add_to(&mut s, w);
            }
        }
        (total, s)
    }
}

/// One exact friction cone in the wrench space: its unit-normal-force section is the
/// ellipse `{normal + a tangent[0] + b tangent[1] : a^2 + b^2 <= 1}` (6 coordinates each,
/// force then torque / `rho`; the tangents carry the friction coefficient).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConeWrench {
    pub normal: Wrench,
    pub tangent: [Wrench; 2],
}

impl ConeWrench {
    /// The cone of a hard-finger contact at `point` with inward `normal` (world frame,
    /// normalised here), friction `mu`, about `center`, torques divided by `rho`: the
    /// wrench of a force `f` is `(f, (point - center) x f / rho)`. Any orthonormal tangent
    /// basis gives the same ellipse.
    pub fn new(point: &Vec3, normal: &Vec3, center: &Vec3, mu: Real, rho: Real) -> ConeWrench {
        let n = normal.normalize();
        let helper = if n.x.abs() <= n.y.abs() && n.x.abs() <= n.z.abs() {
            Vec3::x()
        } else if n.y.abs() <= n.z.abs() {
            Vec3::y()
        } else {
            Vec3::z()
        };
        let t1 = (helper - n * n.dot(&helper)).normalize();
        let t2 = n.cross(&t1);
        let r = point - center;
        let map = |f: Vec3| -> Wrench {
            let t = r.cross(&f) / rho;
            [f.x, f.y, f.z, t.x, t.y, t.z]
        };
        ConeWrench { normal: map(n), tangent: [map(t1 * mu), map(t2 * mu)] }
    }

    /// The ellipse's support value in direction `u` and the point attaining it.
    fn support(&self, u: &Wrench) -> (Real, Wrench) {
        let (a, b) = (dot(u, &self.tangent[0]), dot(u, &self.tangent[1]));
        let r = a.hypot(b);
        let mut p = self.normal;
        if r > 0.0 {
            let (ca, cb) = (a / r, b / r);
            for (i, x) in p.iter_mut().enumerate() {
                *x += ca * self.tangent[0][i] + cb * self.tangent[1][i];
            }
        }
        (dot(u, &self.normal) + r, p)
    }

    /// The point at angle `t` on the ellipse's boundary.
    fn at(&self, t: Real) -> Wrench {
        let (s, c) = t.sin_cos();
        let mut p = self.normal;
        for (i, x) in p.iter_mut().enumerate() {
            *x += c * self.tangent[0][i] + s * self.tangent[1][i];
        }
        p
    }

    /// The largest absolute coordinate over the ellipse.
    fn max_abs(&self) -> Real {
        (0..D).map(|i| self.normal[i].abs() + self.tangent[0][i].hypot(self.tangent[1][i])).fold(0.0, Real::max)
    }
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

/// The union of exact cones' sections (the L1 set of exact cones: its hull).
pub struct ExactConesL1<'a>(pub &'a [ConeWrench]);

impl SupportFunction for ExactConesL1<'_> {
    fn support(&self, u: &Wrench) -> (Real, Wrench) {
        let mut best = (Real::NEG_INFINITY, [0.0; D]);
        for c in self.0 {
            let s = c.support(u);
            if s.0 > best.0 {
                best = s;
            }
        }
        best
    }
}

/// The Minkowski sum of `conv({0} U section_i)` (the L-infinity set of exact cones).
pub struct ExactConesLinf<'a>(pub &'a [ConeWrench]);

impl SupportFunction for ExactConesLinf<'_> {
    fn support(&self, u: &Wrench) -> (Real, Wrench) {
        let mut total = 0.0;
        let mut p = [0.0; D];
        for c in self.0 {
            let (h, s) = c.support(u);
            if h > 0.0 {
                total += h;
                add_to(&mut p, &s);
            }
        }
        (total, p)
    }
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

/// The initial simplex: `Ok(indices)` of 7 affinely independent samples, or
/// `Err((affine_dim, normal))` with a unit normal of their affine span when flat.
fn initial_simplex(pts: &[Wrench], tol: Real) -> std::result::Result<[usize; D + 1], (usize, Wrench)> {
    let n = pts.len();
    let unit_normal_of = |basis: &[Wrench]| -> Wrench {
        // The coordinate axis with the largest part outside the span, projected out.
        let mut best = (Real::NEG_INFINITY, [0.0; D]);
        for i in 0..D {
            let mut r = [0.0; D];
            r[i] = 1.0;
            for b in basis {
                let s = dot(&r, b);
                r.iter_mut().zip(b).for_each(|(x, y)| *x -= s * y);
            }
            let nr = dot(&r, &r).sqrt();
            if nr > best.0 {
                best = (nr, r.map(|x| x / nr));
            }
        }
        best.1
    };
    if n == 0 {
        let mut e = [0.0; D];
        e[0] = 1.0;
        return Err((0, e));
    }
    let mut centroid = [0.0; D];
    pts.iter().for_each(|p| add_to(&mut centroid, p));
    centroid.iter_mut().for_each(|x| *x /= n as Real);
    let dist2 = |a: &Wrench| {
        let r = sub(a, &centroid);
        dot(&r, &r)
    };
    // The last of equal maxima, as `Iterator::max_by`.
    let mut first = 0;
    for i in 1..n {
        if dist2(&pts[i]) >= dist2(&pts[first]) {
            first = i;
        }
    }
    let mut simplex = [first; D + 1];
    let mut basis: Vec<Wrench> = Vec::with_capacity(D);
    let p0 = pts[first];
    for (m, slot) in simplex.iter_mut().enumerate().skip(1) {
        let mut best = (0.0, usize::MAX, [0.0; D]);
        for (i, p) in pts.iter().enumerate() {
            let mut r = sub(p, &p0);
            for b in &basis {
                let s = dot(&r, b);
                r.iter_mut().zip(b).for_each(|(x, y)| *x -= s * y);
            }
            let nr = dot(&r, &r).sqrt();
            if nr > best.0 {
                best = (nr, i, r);
            }
        }
        if best.0 <= tol || best.1 == usize::MAX {
            return Err((m - 1, unit_normal_of(&basis)));
        }
        let (nr, i, r) = best;
        basis.push(r.map(|x| x / nr));
        *slot = i;
    }
    Ok(simplex)
}

const NONE: u32 = u32::MAX;

/// A min-heap entry: a facet by its offset.
#[derive(PartialEq)]
struct ByOffset(Real, u32);

impl Eq for ByOffset {}

impl PartialOrd for ByOffset {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for ByOffset {
    fn cmp(&self, other: &Self) -> Ordering {
        // Reversed: the smallest offset on top of the max-heap.
        other.0.total_cmp(&self.0).then(other.1.cmp(&self.1))
    }
}

/// The inner polytope: simplicial facets with sorted vertex ids, the neighbour opposite
/// each vertex, unit outward normal and offset (`{x : normal.x <= offset}`).
struct Polytope {
    pts: Vec<Wrench>,
    verts: Vec<[u32; D]>,
    nbr: Vec<[u32; D]>,
    normal: Vec<Wrench>,
    offset: Vec<Real>,
    alive: Vec<bool>,
    live: usize,
    interior: Wrench,
    tiny: Real,
}

impl Polytope {
    fn height(&self, f: usize, p: &Wrench) -> Real {
        dot(&self.normal[f], p) - self.offset[f]
    }

    /// Adds the facet through `verts` (sorted here), oriented away from the interior point.
    /// `hint`: a candidate normal, used when every vertex lies on its plane to `tiny`
    /// (otherwise, and without one, the plane is fitted to the vertices).
    fn add(&mut self, mut verts: [u32; D], hint: Option<Wrench>) -> std::result::Result<usize, &'static str> {
        verts.sort_unstable();
        let fits = |h: &Wrench| -> Option<Wrench> {
            let n = dot(h, h).sqrt();
            if !(n.is_finite() && n > 0.0) {
                return None;
            }
            let h = h.map(|x| x / n);
            let r0 = dot(&h, &self.pts[verts[0] as usize]);
            verts[1..].iter().all(|&v| (dot(&h, &self.pts[v as usize]) - r0).abs() <= self.tiny).then_some(h)
        };
        let nrm = match hint.as_ref().and_then(fits) {
            Some(h) => h,
            None => hyperplane(&self.pts, &verts, self.tiny).ok_or("degenerate facet")?,
        };
        let mut off = dot(&nrm, &self.pts[verts[0] as usize]);
        let side = dot(&nrm, &self.interior) - off;
        if side.abs() <= self.tiny {
            return Err("interior point on a facet plane");
        }
        let nrm = if side > 0.0 {
            off = -off;
            nrm.map(|x| -x)
        } else {
            nrm
        };
        self.verts.push(verts);
        self.nbr.push([NONE; D]);
        self.normal.push(nrm);
        self.offset.push(off);
        self.alive.push(true);
        self.live += 1;
        Ok(self.offset.len() - 1)
    }
}

/// Unit normal of the hyperplane through the 6 points `verts` (Householder QR of the 6 x 5
/// edge matrix); `None` when they are numerically affinely dependent.
fn hyperplane(pts: &[Wrench], verts: &[u32; D], tiny: Real) -> Option<Wrench> {
    let p0 = pts[verts[0] as usize];
    let mut a = [[0.0; D]; D - 1];
    for (j, col) in a.iter_mut().enumerate() {
        *col = sub(&pts[verts[j + 1] as usize], &p0);
    }
    let mut vs = [[0.0; D]; D - 1];
    for j in 0..D - 1 {
        let nx = (j..D).map(|i| a[j][i] * a[j][i]).sum::<Real>().sqrt();
        if nx <= tiny {
            return None;
        }
        let alpha = if a[j][j] >= 0.0 { -nx } else { nx };
        let mut v = [0.0; D];
        v[j..].copy_from_slice(&a[j][j..]);
        v[j] -= alpha;
        let nv = (j..D).map(|i| v[i] * v[i]).sum::<Real>().sqrt();
        if nv > 0.0 {
            (j..D).for_each(|i| v[i] /= nv);
        }
        for col in a.iter_mut().skip(j) {
            let s: Real = (j..D).map(|i| v[i] * col[i]).sum();
            (j..D).for_each(|i| col[i] -= 2.0 * v[i] * s);
        }
        vs[j] = v;
    }
    let mut y = [0.0; D];
    y[D - 1] = 1.0;
    for v in vs.iter().rev() {
        let s = dot(v, &y);
        y.iter_mut().zip(v).for_each(|(x, vi)| *x -= 2.0 * vi * s);
    }
    let n = dot(&y, &y).sqrt();
    (n.is_finite() && n > 0.0).then(|| y.map(|x| x / n))
}

fn search(
    set: &dyn SupportFunction,
    samples: &[Wrench],
    scale: Real,
    rtol: Option<Real>,
    opts: &EpsilonOptions,
) -> Result<EpsilonResult> {
    let tol = opts.coplanar_tol.max(1e-14) * scale;
    let fc_tol = opts.force_closure_tol * scale;
    let not_closure = |affine_dim: usize, u: Wrench, hu: Real, iterations, vertices, facets, converged| EpsilonResult {
        force_closure: false,
        epsilon: 0.0,
        lower: 0.0,
        upper: 0.0,
        direction: u,
        direction_support: hu,
        converged,
        affine_dim,
        scale,
        iterations,
        vertices,
        facets,
    };
    let simplex = match initial_simplex(samples, tol) {
        Ok(s) => s,
        Err((affine_dim, u)) => {
            // Flat: the side of the span's normal with the smaller support.
            let (hp, _) = set.support(&u);
            let v = u.map(|x| -x);
            let (hm, _) = set.support(&v);
            let (dir, h) = if hp <= hm { (u, hp) } else { (v, hm) };
            return Ok(not_closure(affine_dim, dir, h, 2, 0, 0, true));
        }
    };
    let numerical = |why: &str| Error::numerical("epsilon search", format!("the inner polytope failed: {why}"));
    let mut interior = [0.0; D];
    simplex.iter().for_each(|&i| add_to(&mut interior, &samples[i]));
    interior.iter_mut().for_each(|x| *x /= (D + 1) as Real);
    let mut poly = Polytope {
        pts: simplex.iter().map(|&i| samples[i]).collect(),
        verts: vec![],
        nbr: vec![],
        normal: vec![],
        offset: vec![],
        alive: vec![],
        live: 0,
        interior,
        tiny: tol * 1e-3,
    };
    // Facet i of the simplex omits vertex i; its neighbour opposite vertex v is facet v.
    for i in 0..=D {
        let mut vs = [0u32; D];
        let mut m = 0;
        for v in 0..=D as u32 {
            if v as usize != i {
                vs[m] = v;
                m += 1;
            }
        }
        let id = poly.add(vs, None).map_err(numerical)?;
        poly.nbr[id] = poly.verts[id];
    }
    let mut heap: BinaryHeap<ByOffset> = (0..=D).map(|f| ByOffset(poly.offset[f], f as u32)).collect();
    let mut best_upper = (Real::INFINITY, [0.0; D]);
    let mut iterations = 0;
    let mut visible: Vec<usize> = vec![];
    let mut mark: Vec<u32> = vec![];
    let mut stamp = 0u32;
    let mut horizon: Vec<(usize, usize)> = vec![];
    let mut new_ids: Vec<usize> = vec![];
    let mut ridges: Vec<(u128, u32, u8)> = vec![];
    loop {
        let Some(ByOffset(d, f)) = heap.pop() else {
            return Err(numerical("no facet left"));
        };
        let f = f as usize;
        if !poly.alive[f] {
            continue;
        }
        let u = poly.normal[f];
        if iterations >= opts.max_iterations {
            let fc = d > fc_tol;
            if !fc {
                return Ok(not_closure(D, best_upper.1, best_upper.0, iterations, poly.pts.len(), poly.live, false));
            }
            let upper = best_upper.0.max(d);
            return Ok(EpsilonResult {
                force_closure: true,
                epsilon: 0.5 * (d + upper),
                lower: d,
                upper,
                direction: best_upper.1,
                direction_support: best_upper.0,
                converged: false,
                affine_dim: D,
                scale,
                iterations,
                vertices: poly.pts.len(),
                facets: poly.live,
            });
        }
        let (hu, s) = set.support(&u);
        iterations += 1;
        if !hu.is_finite() {
            return Err(numerical("the support function is not finite"));
        }
        if hu < best_upper.0 {
            best_upper = (hu, u);
        }
        if hu <= fc_tol {
            return Ok(not_closure(D, u, hu, iterations, poly.pts.len(), poly.live, true));
        }
        let touching = hu - d <= tol;
        let closed = rtol.is_some_and(|r| d > 0.0 && best_upper.0 - d <= r * best_upper.0);
        if touching || closed {
            if d <= fc_tol {
                return Ok(not_closure(D, u, hu, iterations, poly.pts.len(), poly.live, true));
            }
            let upper = best_upper.0.max(d);
            return Ok(EpsilonResult {
                force_closure: true,
                epsilon: if rtol.is_some() { 0.5 * (d + upper) } else { d },
                lower: d,
                upper,
                direction: best_upper.1,
                direction_support: best_upper.0,
                converged: true,
                affine_dim: D,
                scale,
                iterations,
                vertices: poly.pts.len(),
                facets: poly.live,
            });
        }
        // Add s: the facets it sees, breadth first from f, and their horizon.
        let p = poly.pts.len() as u32;
        poly.pts.push(s);
        stamp = stamp.wrapping_add(1);
        mark.resize(poly.offset.len(), 0);
        visible.clear();
        horizon.clear();
        visible.push(f);
        mark[f] = stamp;
        let mut at = 0;
        while at < visible.len() {
            let g0 = visible[at];
            at += 1;
            for k in 0..D {
                let g = poly.nbr[g0][k];
                if g == NONE {
                    return Err(numerical("open facet graph"));
                }
                let g = g as usize;
                if mark[g] == stamp {
                    continue;
                }
                if poly.height(g, &s) > tol {
                    mark[g] = stamp;
                    visible.push(g);
                } else {
                    horizon.push((g0, k));
                }
            }
        }
        new_ids.clear();
        for &(g0, k) in &horizon {
            let g = poly.nbr[g0][k] as usize;
            let mut vs = poly.verts[g0];
            vs[k] = p;
            // The plane through the ridge and p: hf n_g - hg n_f vanishes on both facets'
            // common vertices and at p (hf, hg the heights of p above f and g).
            let (hf, hg) = (poly.height(g0, &s), poly.height(g, &s));
            let hint: Wrench = std::array::from_fn(|i| hf * poly.normal[g][i] - hg * poly.normal[g0][i]);
            let id = poly.add(vs, Some(hint)).map_err(numerical)?;
            // p is the largest id: the last vertex after sorting.
            poly.nbr[id][D - 1] = g as u32;
            let slot = poly.nbr[g].iter().position(|&x| x == g0 as u32).ok_or_else(|| numerical("neighbour link"))?;
            poly.nbr[g][slot] = id as u32;
            new_ids.push(id);
        }
        // Link the new facets through their ridges containing p: the key of the ridge
        // opposite vertex k (k < D - 1) is the other four vertex ids; each occurs twice.
        ridges.clear();
        for &id in &new_ids {
            let vs = poly.verts[id];
            for k in 0..D - 1 {
                let key = vs[..D - 1]
                    .iter()
                    .enumerate()
                    .filter(|&(i, _)| i != k)
                    .fold(0u128, |acc, (_, &v)| acc << 32 | v as u128);
                ridges.push((key, id as u32, k as u8));
            }
        }
        ridges.sort_unstable_by_key(|r| r.0);
        if !ridges.len().is_multiple_of(2) {
            return Err(numerical("unmatched ridge"));
        }
        for pair in ridges.chunks(2) {
            let ((ka, fa, sa), (kb, fb, sb)) = (pair[0], pair[1]);
            if ka != kb {
                return Err(numerical("unmatched ridge"));
            }
            poly.nbr[fa as usize][sa as usize] = fb;
            poly.nbr[fb as usize][sb as usize] = fa;
        }
        for &g in &visible {
            poly.alive[g] = false;
        }
        poly.live -= visible.len();
        heap.extend(new_ids.iter().map(|&id| ByOffset(poly.offset[id], id as u32)));
    }
}
