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
//! The convex hull is an incremental (beneath–beyond / quickhull) hull in any dimension
//! with simplicial (triangulated) facets and a relative coplanarity tolerance; when it
//! meets a numerically degenerate facet it retries on joggled input (and says so).

use crate::error::{Error, Result};
use crate::math::{Real, Vec3};

/// Dimension of the wrench space (force then torque).
pub const WRENCH_DIM: usize = 6;

/// Numerical settings of the wrench-space quality. `Default` gives the values used by
/// the planner and the CLI.
#[derive(Debug, Clone, PartialEq)]
pub struct WrenchOptions {
    /// Edges `k` of each linearised friction cone (at least 3).
    pub cone_edges: usize,
    /// Torque scale `rho` (a length, model units). `None`: the object radius passed to
    /// [`wrench_quality`], or else the largest distance of a contact from the centre.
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
    /// Compute the L-infinity epsilon exactly (hull of the Minkowski sum) only when the
    /// sum has at most this many points `(k + 1)^nc`; otherwise give bounds.
    pub linf_max_points: usize,
    /// Random directions of the support-function bounds (plus the L1 facet normals and a
    /// local refinement).
    pub support_samples: usize,
    /// Seed of those directions (and of a joggle, if one is needed).
    pub seed: u64,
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
            linf_max_points: 750,
            support_samples: 2000,
            seed: 1,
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

/// One contact for the wrench space: point and unit inward normal (world frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WrenchContact {
    pub point: Vec3,
    pub normal: Vec3,
}

/// Where the torque scale came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TorqueScaleSource {
    /// [`WrenchOptions::torque_scale`].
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
    /// Not force closure: 0.
    NotForceClosure,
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

/// Bracket of the epsilon (L1) of exact circular friction cones.
#[derive(Debug, Clone, PartialEq)]
pub struct ExactConeEpsilon {
    /// Epsilon of the inscribed `edges`-gon cones (a lower bound).
    pub lower: Real,
    /// Smallest of the circumscribed-cone epsilon and the sampled exact support function.
    pub upper: Real,
    /// Edges of the polygons used.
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
    /// 6-D volume of the L1 wrench space (0 when it is flat).
    pub volume_l1: Real,
    /// Exact-cone bracket, when [`WrenchOptions::exact_cones`].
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
}

/// The tangent basis `(t1, t2)` of a unit normal (see the module docs).
pub fn tangent_basis(n: &Vec3) -> (Vec3, Vec3) {
    let mut best = 0;
    for k in 1..3 {
        if n[k].abs() < n[best].abs() {
            best = k;
        }
    }
    let mut e = Vec3::zeros();
    e[best] = 1.0;
    let t1 = (e - n * n.dot(&e)).normalize();
    let t2 = n.cross(&t1);
    (t1, t2)
}

/// Edge forces of a linearised cone: `k` vectors `n + r (cos t_j t1 + sin t_j t2)`.
pub fn cone_edges(n: &Vec3, radius: Real, k: usize) -> Vec<Vec3> {
    let (t1, t2) = tangent_basis(n);
    (0..k)
        .map(|j| {
            let th = 2.0 * std::f64::consts::PI * j as Real / k as Real;
            n + (t1 * th.cos() + t2 * th.sin()) * radius
        })
        .collect()
}

/// Primitive wrenches (6 each, force then torque / `rho`): per contact, the `k` edges of
/// its cone with edge radius `mu * radius_factor` (1 for the inscribed polygon). Returned
/// contact by contact.
pub fn primitive_wrenches(
    contacts: &[WrenchContact],
    center: &Vec3,
    mu: Real,
    k: usize,
    rho: Real,
    radius_factor: Real,
) -> Vec<[Real; 6]> {
    let mut out = Vec::with_capacity(contacts.len() * k);
    for c in contacts {
        let r = c.point - center;
        for f in cone_edges(&c.normal, mu * radius_factor, k) {
            let t = r.cross(&f) / rho;
            out.push([f.x, f.y, f.z, t.x, t.y, t.z]);
        }
    }
    out
}

/// Checks the contacts and resolves the torque scale.
fn resolve_inputs(
    contacts: &[WrenchContact],
    center: &Vec3,
    mu: Real,
    object_radius: Option<Real>,
    opts: &WrenchOptions,
) -> Result<(Vec<WrenchContact>, Real, TorqueScaleSource)> {
    opts.validate()?;
    if !(mu.is_finite() && mu >= 0.0) {
        return Err(Error::field("mu", format!("must be a non-negative number, got {mu}")));
    }
    if !(center.iter().all(|x| x.is_finite())) {
        return Err(Error::field("center", "must be finite"));
    }
    if contacts.len() > crate::limits::MAX_CONTACTS {
        return Err(Error::field(
            "contacts",
            format!("has {} contacts, at most {} allowed", contacts.len(), crate::limits::MAX_CONTACTS),
        ));
    }
    let mut cs = Vec::with_capacity(contacts.len());
    for (i, c) in contacts.iter().enumerate() {
        if !c.point.iter().all(|x| x.is_finite()) {
            return Err(Error::field(format!("contacts[{i}].point"), "must be finite"));
        }
        let n = c.normal.norm();
        if !(n.is_finite() && n > 1e-12) {
            return Err(Error::field(format!("contacts[{i}].normal"), "must be a finite non-zero vector"));
        }
        cs.push(WrenchContact { point: c.point, normal: c.normal / n });
    }
    let (rho, src) = if let Some(r) = opts.torque_scale {
        (r, TorqueScaleSource::Option)
    } else if let Some(r) = object_radius.filter(|r| r.is_finite() && *r > 0.0) {
        (r, TorqueScaleSource::ObjectRadius)
    } else {
        let m = cs.iter().map(|c| (c.point - center).norm()).fold(0.0, Real::max);
        (if m > 0.0 { m } else { 1.0 }, TorqueScaleSource::MaxContactDistance)
    };
    Ok((cs, rho, src))
}

/// The contacts of a resolved grasp (points and inward normals) for the wrench space.
/// Every contact is treated as hard finger. Errors name the contact whose normal is
/// undefined (a contact at the object centre with default normals).
pub fn contacts_of_grasp(g: &crate::grasp::Grasp) -> Result<Vec<WrenchContact>> {
    g.contacts
        .iter()
        .zip(&g.normals)
        .enumerate()
        .map(|(i, (c, n))| {
            n.map(|normal| WrenchContact { point: c.point, normal })
                .ok_or_else(|| Error::field(format!("contacts[{i}]"), "the contact normal is undefined"))
        })
        .collect()
}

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
    let l1 = epsilon_of_points(&w, opts, true, &mut warnings)?;
    let scale = wrench_scale(&w);
    let fc = l1.affine_dim == WRENCH_DIM && l1.depth > opts.force_closure_tol * scale;
    let eps1 = if fc { l1.depth } else { 0.0 };

    let epsilon_linf = if !fc {
        LinfEpsilon { value: Some(0.0), lower: 0.0, upper: 0.0, method: LinfMethod::NotForceClosure }
    } else {
        linf_epsilon(&w, cs.len(), k, eps1, &l1.normals, opts, &mut warnings)?
    };

    let exact = if opts.exact_cones {
        Some(exact_cone_bracket(&cs, center, mu, rho, fc, &l1.normals, opts, &mut warnings)?)
    } else {
        None
    };

    Ok(WrenchQuality {
        force_closure: fc,
        epsilon_l1: eps1,
        epsilon_linf,
        volume_l1: l1.volume,
        exact_cones: exact,
        torque_scale: rho,
        torque_scale_source: src,
        cone_edges: k,
        affine_dim: l1.affine_dim,
        warnings,
    })
}

/// Force closure and the L1 epsilon only (the cheap part of [`wrench_quality`]), as the
/// planner uses: `(force_closure, epsilon_l1, torque_scale)`.
pub fn epsilon_l1(
    contacts: &[WrenchContact],
    center: &Vec3,
    mu: Real,
    object_radius: Option<Real>,
    opts: &WrenchOptions,
) -> Result<(bool, Real, Real)> {
    let (cs, rho, _) = resolve_inputs(contacts, center, mu, object_radius, opts)?;
    let w = primitive_wrenches(&cs, center, mu, opts.cone_edges, rho, 1.0);
    let mut warnings = vec![];
    let l1 = epsilon_of_points(&w, opts, false, &mut warnings)?;
    let fc = l1.affine_dim == WRENCH_DIM && l1.depth > opts.force_closure_tol * wrench_scale(&w);
    Ok((fc, if fc { l1.depth } else { 0.0 }, rho))
}

fn wrench_scale(w: &[[Real; 6]]) -> Real {
    w.iter().flat_map(|x| x.iter()).fold(0.0, |a: Real, &b| a.max(b.abs())).max(Real::MIN_POSITIVE)
}

struct HullEpsilon {
    affine_dim: usize,
    /// Min facet offset (distance origin -> facet plane, negative if outside); 0 if flat.
    depth: Real,
    volume: Real,
    normals: Vec<[Real; 6]>,
}

fn epsilon_of_points(
    w: &[[Real; 6]],
    opts: &WrenchOptions,
    want_volume: bool,
    warnings: &mut Vec<String>,
) -> Result<HullEpsilon> {
    let pts: Vec<Vec<Real>> = w.iter().map(|x| x.to_vec()).collect();
    if pts.len() <= WRENCH_DIM {
        return Ok(HullEpsilon { affine_dim: pts.len().saturating_sub(1), depth: 0.0, volume: 0.0, normals: vec![] });
    }
    let hull = ConvexHull::new(&pts, WRENCH_DIM, opts.hull_tol, opts.seed)?;
    if hull.joggle > 0.0 {
        warnings.push(format!("the wrench hull was computed on input joggled by {:.1e} (relative)", hull.joggle));
    }
    if hull.affine_dim < WRENCH_DIM {
        return Ok(HullEpsilon { affine_dim: hull.affine_dim, depth: 0.0, volume: 0.0, normals: vec![] });
    }
    let depth = hull.facets.iter().map(|f| f.offset).fold(Real::INFINITY, Real::min);
    let normals = hull
        .facets
        .iter()
        .map(|f| {
            let mut a = [0.0; 6];
            a.copy_from_slice(&f.normal[..6]);
            a
        })
        .collect();
    Ok(HullEpsilon { affine_dim: WRENCH_DIM, depth, volume: if want_volume { hull.volume() } else { 0.0 }, normals })
}

fn dot6(a: &[Real; 6], b: &[Real; 6]) -> Real {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Minimum over unit directions of a support function `h`, sampled at the given
/// directions, random ones and a local pattern search from the best few: an upper bound
/// of `min_|u|=1 h(u)`.
fn min_support(h: &dyn Fn(&[Real; 6]) -> Real, seeds: &[[Real; 6]], samples: usize, seed: u64) -> Real {
    let mut rng = CachedGaussians::take(seed ^ 0x5eed_5eed);
    let normalize = |u: &mut [Real; 6]| {
        let n = u.iter().map(|x| x * x).sum::<Real>().sqrt();
        if n > 0.0 {
            u.iter_mut().for_each(|x| *x /= n);
        }
    };
    let mut cands: Vec<(Real, [Real; 6])> = Vec::with_capacity(seeds.len() + samples + 12);
    // The coordinate directions (pure forces and pure torques) first.
    for i in 0..12 {
        let mut u = [0.0; 6];
        u[i / 2] = if i % 2 == 0 { 1.0 } else { -1.0 };
        cands.push((h(&u), u));
    }
    for s in seeds {
        let mut u = *s;
        normalize(&mut u);
        cands.push((h(&u), u));
    }
    for _ in 0..samples {
        let mut u = [0.0; 6];
        u.iter_mut().for_each(|x| *x = rng.next());
        normalize(&mut u);
        cands.push((h(&u), u));
    }
    cands.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut best = cands.first().map(|c| c.0).unwrap_or(Real::INFINITY);
    for (v0, u0) in cands.iter().take(8) {
        let (mut v, mut u) = (*v0, *u0);
        let mut sigma = 0.1;
        while sigma > 1e-7 {
            let mut improved = false;
            for _ in 0..24 {
                let mut t = u;
                t.iter_mut().for_each(|x| *x += sigma * rng.next());
                normalize(&mut t);
                let ht = h(&t);
                if ht < v {
                    v = ht;
                    u = t;
                    improved = true;
                }
            }
            if !improved {
                sigma *= 0.5;
            }
        }
        best = best.min(v);
    }
    best
}

fn linf_epsilon(
    w: &[[Real; 6]],
    nc: usize,
    k: usize,
    eps1: Real,
    l1_normals: &[[Real; 6]],
    opts: &WrenchOptions,
    warnings: &mut Vec<String>,
) -> Result<LinfEpsilon> {
    let per = k + 1;
    let count = (0..nc).try_fold(1usize, |acc, _| acc.checked_mul(per)).filter(|&c| c <= opts.linf_max_points);
    if let Some(count) = count {
        // Every sum of one point (0 or an edge wrench) per contact.
        let mut pts: Vec<Vec<Real>> = Vec::with_capacity(count);
        let mut idx = vec![0usize; nc];
        for _ in 0..count {
            let mut p = vec![0.0; 6];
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
        let hull = ConvexHull::new(&pts, WRENCH_DIM, opts.hull_tol, opts.seed)?;
        if hull.joggle > 0.0 {
            warnings
                .push(format!("the L-infinity hull was computed on input joggled by {:.1e} (relative)", hull.joggle));
        }
        let v = hull.facets.iter().map(|f| f.offset).fold(Real::INFINITY, Real::min).max(0.0);
        return Ok(LinfEpsilon { value: Some(v), lower: v, upper: v, method: LinfMethod::MinkowskiHull });
    }
    let h = |u: &[Real; 6]| -> Real {
        (0..nc).map(|i| w[i * k..(i + 1) * k].iter().map(|x| dot6(u, x)).fold(0.0, Real::max)).sum()
    };
    let upper = min_support(&h, l1_normals, opts.support_samples, opts.seed).min(nc as Real * eps1);
    warnings.push(format!(
        "the L-infinity Minkowski sum has {}^{} points (> {}): epsilon_linf is bracketed by eps1 and a sampled support function",
        per, nc, opts.linf_max_points
    ));
    Ok(LinfEpsilon { value: None, lower: eps1, upper: upper.max(eps1), method: LinfMethod::SupportBounds })
}

#[allow(clippy::too_many_arguments)]
fn exact_cone_bracket(
    cs: &[WrenchContact],
    center: &Vec3,
    mu: Real,
    rho: Real,
    fc: bool,
    l1_normals: &[[Real; 6]],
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
        let mut seeds: Vec<[Real; 6]> = in_hull.normals.clone();
        seeds.extend_from_slice(l1_normals);
        upper = upper.min(min_support(&h, &seeds, opts.support_samples / 4, opts.seed.wrapping_add(1)));
    }
    Ok(ExactConeEpsilon { lower, upper: upper.max(lower), edges: ke })
}

// ---------------------------------------------------------------------------------------
// Convex hull in d dimensions
// ---------------------------------------------------------------------------------------

/// A facet of a [`ConvexHull`]: `d` vertex indices (into the input points), the unit
/// outward normal and the offset, so the facet hyperplane is `normal . x = offset` and
/// the hull is `{x : normal . x <= offset}` for every facet. `offset` is the signed
/// distance of the origin below the facet (positive when the origin is on the inner side).
#[derive(Debug, Clone, PartialEq)]
pub struct Facet {
    pub vertices: Vec<usize>,
    pub normal: Vec<Real>,
    pub offset: Real,
}

/// The convex hull of points in `R^d` with simplicial facets (a non-simplicial face
/// comes out triangulated into coplanar simplices).
#[derive(Debug, Clone)]
pub struct ConvexHull {
    pub dim: usize,
    /// Affine dimension of the points; `< dim` means the points are flat and `facets` is
    /// empty.
    pub affine_dim: usize,
    pub facets: Vec<Facet>,
    /// The points used (after a joggle, if any), `dim` coordinates each.
    pub points: Vec<Vec<Real>>,
    /// A point strictly inside (the centroid of the first simplex).
    pub interior: Vec<Real>,
    /// Relative size of the random perturbation applied to the input (0 = none).
    pub joggle: Real,
}

#[derive(Debug)]
enum HullFail {
    /// A facet came out numerically degenerate or the facet graph did not close.
    Numerical(&'static str),
}

impl ConvexHull {
    /// The hull of `points` (each of length `dim`). `tol_rel` is the coplanarity
    /// tolerance relative to the largest absolute coordinate: a point within it of a
    /// facet plane is not "above" that facet. `seed` drives the joggle used if the
    /// plain computation meets a degenerate facet.
    pub fn new(points: &[Vec<Real>], dim: usize, tol_rel: Real, seed: u64) -> Result<ConvexHull> {
        if !(2..=MAX_HULL_DIM).contains(&dim) {
            return Err(Error::field("dim", format!("must be in 2..={MAX_HULL_DIM}, got {dim}")));
        }
        for (i, p) in points.iter().enumerate() {
            if p.len() != dim {
                return Err(Error::field(
                    format!("points[{i}]"),
                    format!("expected {dim} coordinates, got {}", p.len()),
                ));
            }
            if !p.iter().all(|x| x.is_finite()) {
                return Err(Error::field(format!("points[{i}]"), "must be finite"));
            }
        }
        let scale = points.iter().flat_map(|p| p.iter()).fold(0.0, |a: Real, &b| a.max(b.abs()));
        let scale = if scale > 0.0 { scale } else { 1.0 };
        let mut joggle = 0.0;
        let mut rng = SplitMix64::new(seed);
        let mut pts: Vec<Vec<Real>> = points.to_vec();
        for attempt in 0..4 {
            match build(&pts, dim, tol_rel.max(1e-14) * scale) {
                Ok((affine_dim, facets, interior)) => {
                    return Ok(ConvexHull { dim, affine_dim, facets, points: pts, interior, joggle });
                }
                Err(HullFail::Numerical(_)) if attempt < 3 => {
                    joggle = [1e-9, 1e-7, 1e-5][attempt];
                    pts = points
                        .iter()
                        .map(|p| p.iter().map(|x| x + joggle * scale * (2.0 * rng.next_f64() - 1.0)).collect())
                        .collect();
                }
                Err(HullFail::Numerical(why)) => {
                    return Err(Error::numerical("convex hull", format!("failed even on joggled input: {why}")))
                }
            }
        }
        Err(Error::numerical("convex hull", "failed"))
    }

    /// The `dim`-volume of the hull (0 when flat): the sum over facets of the simplices
    /// spanned by the facet and [`Self::interior`].
    pub fn volume(&self) -> Real {
        if self.affine_dim < self.dim {
            return 0.0;
        }
        let d = self.dim;
        let fact: Real = (1..=d).map(|i| i as Real).product();
        let mut m = vec![0.0; d * d];
        let mut total = 0.0;
        for f in &self.facets {
            for (r, &vi) in f.vertices.iter().enumerate() {
                for c in 0..d {
                    m[r * d + c] = self.points[vi][c] - self.interior[c];
                }
            }
            total += det(&mut m, d).abs();
        }
        total / fact
    }

    /// The smallest facet offset: the distance from the origin to the hull boundary when
    /// the origin is inside (negative when it is outside); `None` for a flat hull.
    pub fn origin_depth(&self) -> Option<Real> {
        if self.affine_dim < self.dim {
            return None;
        }
        Some(self.facets.iter().map(|f| f.offset).fold(Real::INFINITY, Real::min))
    }
}

/// Determinant by Gaussian elimination with partial pivoting (destroys `m`, `d x d`
/// row-major).
fn det(m: &mut [Real], d: usize) -> Real {
    let mut sign = 1.0;
    let mut prod = 1.0;
    for col in 0..d {
        let mut piv = col;
        for r in col + 1..d {
            if m[r * d + col].abs() > m[piv * d + col].abs() {
                piv = r;
            }
        }
        let p = m[piv * d + col];
        if p == 0.0 {
            return 0.0;
        }
        if piv != col {
            for c in 0..d {
                m.swap(col * d + c, piv * d + c);
            }
            sign = -sign;
        }
        prod *= p;
        for r in col + 1..d {
            let f = m[r * d + col] / p;
            if f != 0.0 {
                for c in col..d {
                    m[r * d + c] -= f * m[col * d + c];
                }
            }
        }
    }
    sign * prod
}

fn dot(a: &[Real], b: &[Real]) -> Real {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Largest dimension of [`ConvexHull`].
pub const MAX_HULL_DIM: usize = 8;

/// Unit normal of the hyperplane through the `d` points `verts` (Householder QR of the
/// `d x (d-1)` edge matrix, on the stack); `false` when they are (numerically) affinely
/// dependent. The normal is written to `out[..d]`.
fn hyperplane(pts: &[Real], verts: &[u32], d: usize, tiny: Real, out: &mut [Real]) -> bool {
    const M: usize = MAX_HULL_DIM;
    let p0 = &pts[verts[0] as usize * d..verts[0] as usize * d + d];
    let m = d - 1;
    // a[j][i]: column j (edge v_{j+1} - v_0), row i.
    let mut a = [[0.0; M]; M];
    for j in 0..m {
        let o = verts[j + 1] as usize * d;
        for i in 0..d {
            a[j][i] = pts[o + i] - p0[i];
        }
    }
    let mut vs = [[0.0; M]; M];
    for j in 0..m {
        let nx = (j..d).map(|i| a[j][i] * a[j][i]).sum::<Real>().sqrt();
        if nx <= tiny {
            return false;
        }
        let alpha = if a[j][j] >= 0.0 { -nx } else { nx };
        let v = &mut vs[j];
        v[j..d].copy_from_slice(&a[j][j..d]);
        v[j] -= alpha;
        let nv = (j..d).map(|i| v[i] * v[i]).sum::<Real>().sqrt();
        if nv > 0.0 {
            (j..d).for_each(|i| v[i] /= nv);
        }
        let v = vs[j];
        for col in a.iter_mut().take(m).skip(j) {
            let s: Real = (j..d).map(|i| v[i] * col[i]).sum();
            (j..d).for_each(|i| col[i] -= 2.0 * v[i] * s);
        }
    }
    let y = &mut out[..d];
    y.iter_mut().for_each(|x| *x = 0.0);
    y[d - 1] = 1.0;
    for j in (0..m).rev() {
        let v = &vs[j];
        let s: Real = (j..d).map(|i| v[i] * y[i]).sum();
        (j..d).for_each(|i| y[i] -= 2.0 * v[i] * s);
    }
    let n = y.iter().map(|t| t * t).sum::<Real>().sqrt();
    if !(n.is_finite() && n > 0.0) {
        return false;
    }
    y.iter_mut().for_each(|t| *t /= n);
    true
}

type BuildOk = (usize, Vec<Facet>, Vec<Real>);

/// Facets in flat arrays (stride `d`): vertices (sorted), the neighbour opposite each
/// vertex, normal; plus offset, outside set and liveness per facet.
struct Facets {
    d: usize,
    verts: Vec<u32>,
    nbr: Vec<u32>,
    normal: Vec<Real>,
    offset: Vec<Real>,
    outside: Vec<Vec<u32>>,
    alive: Vec<bool>,
}

const NONE: u32 = u32::MAX;

impl Facets {
    fn len(&self) -> usize {
        self.offset.len()
    }
    fn height(&self, f: usize, p: &[Real]) -> Real {
        dot(&self.normal[f * self.d..(f + 1) * self.d], p) - self.offset[f]
    }
    fn verts(&self, f: usize) -> &[u32] {
        &self.verts[f * self.d..(f + 1) * self.d]
    }
    fn nbr(&self, f: usize) -> &[u32] {
        &self.nbr[f * self.d..(f + 1) * self.d]
    }
}

fn build(points: &[Vec<Real>], d: usize, tol: Real) -> std::result::Result<BuildOk, HullFail> {
    let n = points.len();
    let pts: Vec<Real> = points.iter().flat_map(|p| p.iter().copied()).collect();
    let pt = |i: usize| &pts[i * d..(i + 1) * d];
    let centroid: Vec<Real> = (0..d).map(|c| (0..n).map(|i| pt(i)[c]).sum::<Real>() / n.max(1) as Real).collect();
    if n == 0 {
        return Ok((0, vec![], centroid));
    }
    if n >= NONE as usize {
        return Err(HullFail::Numerical("too many points"));
    }
    // Initial simplex: farthest from the centroid, then repeatedly the point farthest
    // from the affine span of those chosen.
    let dist2 = |a: &[Real], b: &[Real]| a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<Real>();
    let first = (0..n).max_by(|&i, &j| dist2(pt(i), &centroid).total_cmp(&dist2(pt(j), &centroid))).unwrap_or(0);
    let mut simplex = vec![first];
    let mut basis: Vec<Vec<Real>> = vec![];
    while simplex.len() < d + 1 {
        let p0 = pt(simplex[0]);
        let mut best = (0.0, usize::MAX, vec![]);
        for i in 0..n {
            let mut r: Vec<Real> = pt(i).iter().zip(p0).map(|(a, b)| a - b).collect();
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
            return Ok((simplex.len() - 1, vec![], centroid));
        }
        let (nr, i, mut r) = best;
        r.iter_mut().for_each(|x| *x /= nr);
        basis.push(r);
        simplex.push(i);
    }
    let interior: Vec<Real> =
        (0..d).map(|c| simplex.iter().map(|&i| pt(i)[c]).sum::<Real>() / (d + 1) as Real).collect();
    let tiny = tol * 1e-3;

    let mut fs =
        Facets { d, verts: vec![], nbr: vec![], normal: vec![], offset: vec![], outside: vec![], alive: vec![] };
    let mut nrm = [0.0; MAX_HULL_DIM];
    // Adds a facet (vertices sorted in place); returns its id.
    // `hint`: a candidate normal (from the two facets of the horizon ridge), used when it
    // fits the vertices to `tiny`; otherwise the normal is computed from the vertices.
    let mut add = |fs: &mut Facets, verts: &mut [u32], hint: Option<&[Real]>| -> std::result::Result<usize, HullFail> {
        // Insertion sort (d is small).
        for i in 1..verts.len() {
            let mut j = i;
            while j > 0 && verts[j - 1] > verts[j] {
                verts.swap(j - 1, j);
                j -= 1;
            }
        }
        let mut ok = false;
        if let Some(h) = hint {
            let nh = dot(h, h).sqrt();
            if nh.is_finite() && nh > 0.0 {
                nrm[..d].iter_mut().zip(h).for_each(|(a, b)| *a = b / nh);
                let v0 = pt(verts[0] as usize);
                let r0 = dot(&nrm[..d], v0);
                ok = verts[1..].iter().all(|&v| (dot(&nrm[..d], pt(v as usize)) - r0).abs() <= tiny);
            }
        }
        if !ok && !hyperplane(&pts, verts, d, tiny, &mut nrm) {
            return Err(HullFail::Numerical("degenerate facet"));
        }
        let nv = &mut nrm[..d];
        let mut off = dot(nv, pt(verts[0] as usize));
        let side = dot(nv, &interior) - off;
        if side.abs() <= tiny {
            return Err(HullFail::Numerical("interior point on a facet plane"));
        }
        if side > 0.0 {
            nv.iter_mut().for_each(|x| *x = -*x);
            off = -off;
        }
        fs.verts.extend_from_slice(verts);
        fs.nbr.extend(std::iter::repeat_n(NONE, d));
        fs.normal.extend_from_slice(nv);
        fs.offset.push(off);
        fs.outside.push(vec![]);
        fs.alive.push(true);
        Ok(fs.len() - 1)
    };
    // Facet i of the simplex omits simplex[i].
    for i in 0..=d {
        let mut verts: Vec<u32> = simplex.iter().enumerate().filter(|&(j, _)| j != i).map(|(_, &v)| v as u32).collect();
        add(&mut fs, &mut verts, None)?;
    }
    for i in 0..=d {
        for k in 0..d {
            let v = fs.verts[i * d + k] as usize;
            let j = simplex.iter().position(|&s| s == v).ok_or(HullFail::Numerical("simplex"))?;
            fs.nbr[i * d + k] = j as u32;
        }
    }
    let mut in_simplex = vec![false; n];
    simplex.iter().for_each(|&i| in_simplex[i] = true);
    for (i, _) in in_simplex.iter().enumerate().filter(|(_, &inside)| !inside) {
        if let Some(f) = (0..fs.len()).find(|&f| fs.height(f, pt(i)) > tol) {
            fs.outside[f].push(i as u32);
        }
    }
    let mut queue: Vec<usize> = (0..fs.len()).collect();
    let mut visit_mark: Vec<u32> = vec![];
    let mut stamp: u32 = 0;
    let max_facets = 2_000_000usize;
    let mut visible: Vec<usize> = vec![];
    let mut horizon: Vec<(usize, usize)> = vec![];
    let mut new_ids: Vec<usize> = vec![];
    let mut ridge_keys: Vec<u32> = vec![];
    let mut ridge_refs: Vec<(usize, usize)> = vec![];
    let mut packed: Vec<(u128, u32)> = vec![];
    let mut order: Vec<usize> = vec![];
    let mut orphans: Vec<u32> = vec![];
    let mut verts_buf: Vec<u32> = vec![0; d];
    let mut hint = [0.0; MAX_HULL_DIM];
    let rk = d - 2;
    while let Some(f0) = queue.pop() {
        if !fs.alive[f0] || fs.outside[f0].is_empty() {
            continue;
        }
        // Farthest outside point of f0.
        let p = {
            let mut best = (Real::NEG_INFINITY, 0usize);
            for &i in &fs.outside[f0] {
                let h = fs.height(f0, pt(i as usize));
                if h > best.0 {
                    best = (h, i as usize);
                }
            }
            best.1
        };
        let pp = pt(p);
        stamp = stamp.wrapping_add(1);
        visit_mark.resize(fs.len(), 0);
        visible.clear();
        horizon.clear();
        visible.push(f0);
        visit_mark[f0] = stamp;
        let mut s = 0;
        while s < visible.len() {
            let f = visible[s];
            s += 1;
            for k in 0..d {
                let g = fs.nbr(f)[k];
                if g == NONE {
                    return Err(HullFail::Numerical("open facet graph"));
                }
                let g = g as usize;
                if visit_mark[g] == stamp {
                    continue;
                }
                if fs.height(g, pp) > tol {
                    visit_mark[g] = stamp;
                    visible.push(g);
                } else {
                    horizon.push((f, k));
                }
            }
        }
        new_ids.clear();
        for &(f, k) in &horizon {
            let g = fs.nbr(f)[k] as usize;
            verts_buf.copy_from_slice(fs.verts(f));
            verts_buf[k] = p as u32;
            // The new plane contains the ridge and p: hf n_g - hg n_f (outward).
            let (hf, hg) = (fs.height(f, pp), fs.height(g, pp));
            for (i, h) in hint.iter_mut().enumerate().take(d) {
                *h = hf * fs.normal[g * d + i] - hg * fs.normal[f * d + i];
            }
            let id = add(&mut fs, &mut verts_buf, Some(&hint[..d]))?;
            let pos_p = fs.verts(id).iter().position(|&v| v == p as u32).ok_or(HullFail::Numerical("apex"))?;
            fs.nbr[id * d + pos_p] = g as u32;
            let slot = fs.nbr(g).iter().position(|&x| x == f as u32).ok_or(HullFail::Numerical("neighbour link"))?;
            fs.nbr[g * d + slot] = id as u32;
            new_ids.push(id);
        }
        // Link the new facets among themselves through their ridges containing p: the
        // key of the ridge opposite vertex k is the facet's vertices without k and p
        // (d - 2 sorted indices, packed into a u128 for d <= 6); each key occurs twice.
        ridge_keys.clear();
        packed.clear();
        ridge_refs.clear();
        for &id in &new_ids {
            for k in 0..d {
                let vk = fs.verts(id)[k];
                if vk == p as u32 {
                    continue;
                }
                let before = ridge_keys.len();
                ridge_keys.extend(fs.verts(id).iter().copied().filter(|&v| v != vk && v != p as u32));
                if ridge_keys.len() - before != rk {
                    return Err(HullFail::Numerical("ridge"));
                }
                if rk <= 4 {
                    let key =
                        ridge_keys[before..].iter().enumerate().fold(0u128, |a, (i, &v)| a | (v as u128) << (32 * i));
                    packed.push((key, ridge_refs.len() as u32));
                }
                ridge_refs.push((id, k));
            }
        }
        order.clear();
        if rk <= 4 {
            packed.sort_unstable();
            order.extend(packed.iter().map(|&(_, i)| i as usize));
        } else {
            order.extend(0..ridge_refs.len());
            order.sort_unstable_by(|&a, &b| ridge_keys[a * rk..(a + 1) * rk].cmp(&ridge_keys[b * rk..(b + 1) * rk]));
        }
        if !order.len().is_multiple_of(2) {
            return Err(HullFail::Numerical("unmatched ridge"));
        }
        for pair in order.chunks(2) {
            let (a, b) = (pair[0], pair[1]);
            if ridge_keys[a * rk..(a + 1) * rk] != ridge_keys[b * rk..(b + 1) * rk] {
                return Err(HullFail::Numerical("unmatched ridge"));
            }
            let ((fa, ka), (fb, kb)) = (ridge_refs[a], ridge_refs[b]);
            fs.nbr[fa * d + ka] = fb as u32;
            fs.nbr[fb * d + kb] = fa as u32;
        }
        // Reassign the outside points of the visible facets.
        orphans.clear();
        for &f in &visible {
            fs.alive[f] = false;
            orphans.append(&mut fs.outside[f]);
        }
        for &i in &orphans {
            if i as usize == p {
                continue;
            }
            let q = pt(i as usize);
            if let Some(&id) = new_ids.iter().find(|&&id| fs.height(id, q) > tol) {
                fs.outside[id].push(i);
            }
        }
        queue.extend(new_ids.iter().copied());
        if fs.len() > max_facets {
            return Err(HullFail::Numerical("too many facets"));
        }
    }
    let out: Vec<Facet> = (0..fs.len())
        .filter(|&f| fs.alive[f])
        .map(|f| Facet {
            vertices: fs.verts(f).iter().map(|&v| v as usize).collect(),
            normal: fs.normal[f * d..(f + 1) * d].to_vec(),
            offset: fs.offset[f],
        })
        .collect();
    Ok((d, out, interior))
}

// ---------------------------------------------------------------------------------------
// A small deterministic generator (directions, joggle).
// ---------------------------------------------------------------------------------------

/// SplitMix64 (Steele, Lea, Flood 2014): a tiny, fast, deterministic 64-bit generator.
#[derive(Debug, Clone)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    pub fn new(seed: u64) -> Self {
        SplitMix64 { state: seed }
    }

    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)` (53 bits).
    pub fn next_f64(&mut self) -> Real {
        (self.next_u64() >> 11) as Real * (1.0 / (1u64 << 53) as Real)
    }

    /// Standard normal (Box–Muller).
    pub fn gaussian(&mut self) -> Real {
        let u1 = 1.0 - self.next_f64();
        let u2 = self.next_f64();
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
}

/// The standard-normal sequence of `SplitMix64::new(seed).gaussian()`, generated once per
/// seed and kept between calls (per thread): the support-function search draws tens of
/// thousands of the same normals on every analysis, and Box-Muller's `ln` and `cos` were
/// half of the wrench-space time. The values, and so the results, are exactly those of
/// drawing them afresh.
struct CachedGaussians {
    kept: KeptGaussians,
    pos: usize,
    /// Values kept at most ([`CachedGaussians::MAX_KEPT`]; smaller in tests).
    cap: usize,
}

/// What the cache holds: the values drawn so far and the generator after them.
struct KeptGaussians {
    seed: u64,
    rng: SplitMix64,
    values: Vec<Real>,
}

thread_local! {
    static GAUSSIANS: std::cell::RefCell<Vec<KeptGaussians>> = const { std::cell::RefCell::new(Vec::new()) };
}

impl CachedGaussians {
    /// Values kept per seed at most (8 bytes each); beyond, they are drawn and dropped.
    const MAX_KEPT: usize = 1 << 18;
    /// Seeds kept at most.
    const MAX_SEEDS: usize = 8;

    fn take(seed: u64) -> CachedGaussians {
        let cached = GAUSSIANS
            .try_with(|c| {
                let mut c = c.try_borrow_mut().ok()?;
                let i = c.iter().position(|g| g.seed == seed)?;
                Some(c.swap_remove(i))
            })
            .ok()
            .flatten();
        let kept = cached.unwrap_or(KeptGaussians { seed, rng: SplitMix64::new(seed), values: Vec::new() });
        CachedGaussians { kept, pos: 0, cap: Self::MAX_KEPT }
    }

    fn next(&mut self) -> Real {
        let k = &mut self.kept;
        if let Some(&v) = k.values.get(self.pos) {
            self.pos += 1;
            return v;
        }
        // Past the kept values (the generator sits at their end until the cap is passed).
        let v = k.rng.gaussian();
        if k.values.len() < self.cap && self.pos == k.values.len() {
            k.values.push(v);
        }
        self.pos += 1;
        v
    }
}

impl Drop for CachedGaussians {
    fn drop(&mut self) {
        if self.pos > self.kept.values.len() {
            // Drawn past the cap: the generator no longer sits at the kept values' end.
            return;
        }
        let kept = KeptGaussians {
            seed: self.kept.seed,
            rng: self.kept.rng.clone(),
            values: std::mem::take(&mut self.kept.values),
        };
        let _ = GAUSSIANS.try_with(|c| {
            if let Ok(mut c) = c.try_borrow_mut() {
                if c.len() < Self::MAX_SEEDS {
                    c.push(kept);
                }
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cached_gaussians_repeat_the_generator_exactly() {
        let mut fresh = SplitMix64::new(42);
        let want: Vec<Real> = (0..1000).map(|_| fresh.gaussian()).collect();
        for round in 0..3 {
            let mut g = CachedGaussians::take(42);
            // Draw a different length each time: the cache extends and is reused.
            let n = 300 + 350 * round;
            let got: Vec<Real> = (0..n).map(|_| g.next()).collect();
            assert_eq!(got, want[..n], "round {round}");
        }
        // Past the cap the sequence goes on from the generator, and the next user starts
        // afresh (the generator no longer sits at the kept values' end).
        for round in 0..2 {
            let mut g = CachedGaussians::take(7);
            g.cap = 100;
            let mut fresh = SplitMix64::new(7);
            for i in 0..400 {
                assert_eq!(g.next(), fresh.gaussian(), "round {round}, draw {i}");
            }
        }
    }

    fn cube_points(d: usize) -> Vec<Vec<Real>> {
        (0..1usize << d).map(|m| (0..d).map(|b| if m >> b & 1 == 1 { 1.0 } else { 0.0 }).collect()).collect()
    }

    #[test]
    fn hull_of_a_hypercube_has_unit_volume() {
        for d in 2..=6 {
            let h = ConvexHull::new(&cube_points(d), d, 1e-10, 1).unwrap();
            assert_eq!(h.affine_dim, d);
            assert!((h.volume() - 1.0).abs() < 1e-9, "d = {d}: volume {}", h.volume());
        }
    }

    #[test]
    fn hull_of_a_cross_polytope() {
        let d = 6;
        let mut pts = vec![];
        for i in 0..d {
            for s in [-1.0, 1.0] {
                let mut p = vec![0.0; d];
                p[i] = s;
                pts.push(p);
            }
        }
        let h = ConvexHull::new(&pts, d, 1e-10, 1).unwrap();
        assert_eq!(h.facets.len(), 64);
        // Volume 2^d / d!, inradius 1 / sqrt(d).
        assert!((h.volume() - 64.0 / 720.0).abs() < 1e-12);
        assert!((h.origin_depth().unwrap() - 1.0 / 6f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn random_points_lie_beneath_every_facet() {
        let mut rng = SplitMix64::new(7);
        let pts: Vec<Vec<Real>> = (0..80).map(|_| (0..6).map(|_| rng.gaussian()).collect()).collect();
        let h = ConvexHull::new(&pts, 6, 1e-10, 1).unwrap();
        for f in &h.facets {
            for p in &pts {
                assert!(dot(&f.normal, p) - f.offset <= 1e-9);
            }
        }
    }

    #[test]
    fn flat_points_are_detected() {
        let pts: Vec<Vec<Real>> = (0..10).map(|i| vec![i as Real, (i * i) as Real, 0.0]).collect();
        let h = ConvexHull::new(&pts, 3, 1e-10, 1).unwrap();
        assert_eq!(h.affine_dim, 2);
        assert_eq!(h.volume(), 0.0);
    }
}
