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

use crate::analysis::epsilon_search;
use crate::error::{Error, Result};
use crate::geometry::hull::hull_summary;
use crate::math::{Real, Vec3};
use crate::rng::CachedGaussians;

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
    /// Compute the volume of the L1 wrench space (the full 6-D hull). When off, and no
    /// sampled bound needs the hull's facet normals, the hull is not built and
    /// [`WrenchQuality::volume_l1`] is NaN.
    pub volume: bool,
    /// Find the L-infinity epsilon at all. When off it is [`LinfMethod::NotComputed`]: only
    /// the bracket every force-closure grasp has, `[eps1, nc eps1]`, at no cost.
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
    /// The expanding inner polytope: the L1 epsilon of [`epsilon_l1`], the exact L-infinity
    /// epsilon beyond `linf_max_points`, the exact-cone epsilon to `exact_cone_rtol`.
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
    /// The expanding inner polytope on the sum's support function (the sum is never
    /// formed): `value` is exact (for the linearised cones).
    SupportSearch,
    /// Not force closure: 0.
    NotForceClosure,
    /// Not asked for ([`WrenchOptions::linf`] off): `lower = eps1`, `upper = nc eps1`
    /// (each contact's set lies in the L1 set, so their sum lies in `nc` times it).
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
    /// ([`EpsilonMethod::Search`]); `None` with [`EpsilonMethod::Hull`], which only brackets it.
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
    /// [`WrenchOptions::volume`]).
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
pub(crate) fn resolve_inputs(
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
    // Force closure and the L1 epsilon by the expanding polytope (as the planner and the
    // page's drags find them); the full hull only where its volume or its facet normals
    // (the seeds of the sampled bounds) are wanted.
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

    Ok(WrenchQuality {
        force_closure: fc,
        epsilon_l1: eps1,
        epsilon_linf,
        volume_l1: match (&hull, opts.volume) {
            (Some(h), true) => h.volume,
            _ => Real::NAN,
        },
        exact_cones: exact,
        torque_scale: rho,
        torque_scale_source: src,
        cone_edges: k,
        affine_dim,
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
    if opts.method == EpsilonMethod::Search {
        let r = epsilon_search::epsilon_l1(&w, &search_options(opts))?;
        return Ok((r.force_closure, r.epsilon, rho));
    }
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
    /// Facet normals and offsets.
    normals: Vec<([Real; 6], Real)>,
}

fn epsilon_of_points(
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
    let depth = hull.offsets.iter().copied().fold(Real::INFINITY, Real::min);
    let normals = hull
        .normals
        .iter()
        .zip(&hull.offsets)
        .map(|(n, &o)| {
            let mut a = [0.0; 6];
            a.copy_from_slice(&n[..6]);
            (a, o)
        })
        .collect();
    Ok(HullEpsilon { affine_dim: WRENCH_DIM, depth, volume: hull.volume, normals })
}

/// The normals of the `m` facets nearest the origin (every facet's when `None`), nearest
/// first when chosen.
fn nearest_normals(normals: &[([Real; 6], Real)], m: Option<usize>) -> Vec<[Real; 6]> {
    match m {
        None => normals.iter().map(|n| n.0).collect(),
        Some(m) => {
            let mut by: Vec<&([Real; 6], Real)> = normals.iter().collect();
            by.sort_by(|a, b| a.1.total_cmp(&b.1));
            by.iter().take(m).map(|n| n.0).collect()
        }
    }
}

fn dot6(a: &[Real; 6], b: &[Real; 6]) -> Real {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Minimum over unit directions of a support function `h`, sampled at the given
/// directions, random ones and a local pattern search from the best `starts`: an upper bound
/// of `min_|u|=1 h(u)`.
fn min_support(h: &dyn Fn(&[Real; 6]) -> Real, seeds: &[[Real; 6]], samples: usize, starts: usize, seed: u64) -> Real {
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
    for (v0, u0) in cands.iter().take(starts) {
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

/// The L-infinity Minkowski sum of `nc` contacts with `k` edges each has at most
/// `linf_max_points` points `(k + 1)^nc`: its hull gives the exact value.
fn minkowski_affordable(nc: usize, k: usize, opts: &WrenchOptions) -> bool {
    minkowski_points(nc, k, opts).is_some()
}

fn minkowski_points(nc: usize, k: usize, opts: &WrenchOptions) -> Option<usize> {
    (0..nc).try_fold(1usize, |acc, _| acc.checked_mul(k + 1)).filter(|&c| c <= opts.linf_max_points)
}

fn linf_epsilon(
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
                "the L-infinity search stopped after {} support queries: epsilon_linf is bracketed",
                r.iterations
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
    let h = |u: &[Real; 6]| -> Real {
        (0..nc).map(|i| w[i * k..(i + 1) * k].iter().map(|x| dot6(u, x)).fold(0.0, Real::max)).sum()
    };
    let seeds = nearest_normals(l1_normals, opts.support_seeds);
    let upper = min_support(&h, &seeds, opts.support_samples, opts.support_refine, opts.seed).min(nc as Real * eps1);
    warnings.push(format!(
        "the L-infinity Minkowski sum has {}^{} points (> {}): epsilon_linf is bracketed by eps1 and a sampled support function",
        per, nc, opts.linf_max_points
    ));
    Ok(LinfEpsilon { value: None, lower: eps1, upper: upper.max(eps1), method: LinfMethod::SupportBounds })
}

/// The search's tolerances from the wrench options (the same coplanarity and
/// force-closure tolerances as the hull).
fn search_options(opts: &WrenchOptions) -> epsilon_search::EpsilonOptions {
    epsilon_search::EpsilonOptions {
        coplanar_tol: opts.hull_tol,
        force_closure_tol: opts.force_closure_tol,
        ..Default::default()
    }
}

/// The L1 epsilon of exact circular friction cones of grasp `g` with friction `mu`, by
/// the search on the cones' closed-form support function to `1e-6` relative (`value`
/// when converged, always the bracket `lower..upper`), with the torque scale and contacts
/// [`wrench_quality_of_grasp`] uses; the search's warnings are added to `warnings`.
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
fn exact_cone_search(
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
            "the exact-cone search stopped after {} support queries: its epsilon is bracketed",
            r.iterations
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
fn exact_cone_bracket(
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
