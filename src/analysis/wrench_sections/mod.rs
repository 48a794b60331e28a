//! Three-dimensional sections of the grasp wrench space, for drawing it: the **forces at
//! zero torque** `{f : (f, 0) in W1}` and the **torques at zero force**
//! `{tau : (0, tau) in W1}` of the L1 grasp wrench space `W1` of
//! [`crate::analysis::wrench_space`] (the hull of the primitive wrenches of the
//! linearised friction cones), with its Ferrari–Canny epsilon ball and worst direction.
//!
//! ## Frames and units
//! World frame, about the object centre `o`. Forces are in newtons per unit sum of the
//! normal contact forces (the L1 normalisation of `W1`); torques are `tau / rho` with
//! `rho` the torque scale (a length, the same as [`WrenchQuality::torque_scale`]), so
//! both sections are in the same units as the wrenches and as epsilon.
//!
//! ## Method
//! `W1 = {w : n_i . w <= d_i}` over its facets (unit 6-D normals `n_i`, offsets `d_i`).
//! Restricted to a 3-D coordinate subspace (`x` = the force or the torque part, the other
//! part zero) this is `S = {x : a_i . x <= d_i}`, `a_i` the matching three coordinates of
//! `n_i`. Under force closure every `d_i > 0`, so `S = {x : p_i . x <= 1}` with
//! `p_i = a_i / d_i`: `S` is the polar of `P = conv{p_i}`, whose facets `b . y <= c`
//! (`c > 0`) give the vertices `b / c` of `S`, and whose vertices `p_i` give the faces
//! `p_i . x = 1` of `S`: the face of `p_i` is the polygon of the vertices of the facets of
//! `P` about `p_i`, taken in turn about `p_i`'s direction (the face's outward normal) and
//! cut into a fan of triangles. One 3-D hull is built, of the polar points (one per 6-D
//! facet, a thousand or more, of which the hull keeps tens).
//!
//! That section is checked: a closed outward surface whose faces lie on the halfspaces'
//! planes and whose vertices are within every halfspace is the section (it is convex, lies
//! in `S`, and is the intersection of its faces' halfspaces, which hold `S`). Where it is
//! not (nearly coplanar 6-D facets, e.g. a box's parallel normals perturbed by 1e-9, which
//! the polar hull's tolerance, relative to its largest point, takes for one), the section
//! is cut out of the box `[-scale, scale]^3` by each halfspace in turn instead (`clip`):
//! slower, and exact to a tolerance in the section's own coordinates.
//!
//! The 6-D epsilon ball meets a 3-D subspace through its centre in the 3-D ball of the
//! same radius `epsilon`, so that ball lies inside each section. The worst direction is
//! the unit normal `n*` of the facet nearest the origin: `epsilon n*` is the boundary
//! wrench nearest the origin (force part and torque part given separately; neither need
//! lie in a section).
//!
//! Without force closure (the origin is not interior to `W1`) a section is not bounded
//! by the polar construction (and may be empty or a single point):
//! [`WrenchSections::NotForceClosure`] says so and gives no geometry.

mod clip;

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

use crate::analysis::wrench_space::{
    contacts_of_grasp, primitive_wrenches, resolve_inputs, WrenchContact, WrenchFacets, WrenchOptions, WRENCH_DIM,
};
use crate::error::{Error, Result};
use crate::geometry::hull::{hull_summary, ConvexHull};
use crate::math::{Real, Vec3};

/// Which 3-D section of the wrench space.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SectionKind {
    /// Forces at zero torque: wrench coordinates 0..3.
    Forces,
    /// Torques (over `rho`) at zero force: wrench coordinates 3..6.
    Torques,
}

impl SectionKind {
    /// The first of the three wrench coordinates of the section.
    pub fn offset(self) -> usize {
        match self {
            SectionKind::Forces => 0,
            SectionKind::Torques => 3,
        }
    }

    /// The page's label.
    pub fn label(self) -> &'static str {
        match self {
            SectionKind::Forces => "forces (τ = 0)",
            SectionKind::Torques => "torques (f = 0)",
        }
    }
}

/// One section as a closed convex triangle mesh.
#[derive(Debug, Clone, PartialEq)]
pub struct Section {
    pub kind: SectionKind,
    /// The vertices of the section (each a vertex of the polytope), in wrench units.
    pub vertices: Vec<Vec3>,
    /// Triangles (indices into `vertices`), counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
    /// The unit outward normal of each triangle.
    pub normals: Vec<Vec3>,
}

impl Section {
    /// The facet planes `(unit normal, offset)` of the triangles: the section is
    /// `{x : normal . x <= offset}` for all of them.
    pub fn planes(&self) -> Vec<(Vec3, Real)> {
        self.triangles.iter().zip(&self.normals).map(|(t, n)| (*n, n.dot(&self.vertices[t[0] as usize]))).collect()
    }

    /// The largest distance of a vertex from the origin.
    pub fn radius(&self) -> Real {
        self.vertices.iter().map(|v| v.norm()).fold(0.0, Real::max)
    }
}

/// The worst direction of the wrench space: the unit 6-D normal of the facet nearest the
/// origin, and `epsilon` times its force and torque parts.
#[derive(Debug, Clone, PartialEq)]
pub struct WorstDirection {
    pub normal: [Real; 6],
    /// `epsilon * normal[0..3]` (force units).
    pub force: Vec3,
    /// `epsilon * normal[3..6]` (torque over `rho`).
    pub torque: Vec3,
}

/// The sections of a force-closure grasp.
#[derive(Debug, Clone, PartialEq)]
pub struct ClosureSections {
    pub forces: Section,
    pub torques: Section,
    /// The L1 epsilon: the radius of the ball inside both sections.
    pub epsilon: Real,
    pub worst: WorstDirection,
    /// The torque scale `rho` of the torque coordinates.
    pub torque_scale: Real,
}

/// [`wrench_sections`]' result.
#[derive(Debug, Clone, PartialEq)]
pub enum WrenchSections {
    Closure(Box<ClosureSections>),
    /// The origin is not interior to the wrench space: no sections. `depth` is the
    /// smallest facet offset (negative when the origin is outside; 0 when flat).
    NotForceClosure {
        affine_dim: usize,
        depth: Real,
    },
}

/// Tolerances of the sections. `Default` gives the values the page uses.
#[derive(Debug, Clone, PartialEq)]
pub struct SectionOptions {
    /// Coplanarity tolerance of the 3-D hulls, relative to the largest coordinate.
    pub hull_tol: Real,
    /// Section vertices closer than this (relative to the largest) are one vertex
    /// (the 6-D hull's facets are triangulated, so one face gives several equal ones).
    pub merge_tol: Real,
    /// Seed of a joggle, if a hull needs one.
    pub seed: u64,
}

impl Default for SectionOptions {
    fn default() -> Self {
        SectionOptions { hull_tol: 1e-10, merge_tol: 1e-9, seed: 1 }
    }
}

/// The sections of the wrench space whose hull is `hull` (6-D, facets `n . w <= d`, from
/// [`ConvexHull`]'s public facets); see [`sections_of_facets`].
pub fn sections_of_hull(
    hull: &ConvexHull,
    scale: Real,
    force_closure_tol: Real,
    torque_scale: Real,
    opts: &SectionOptions,
) -> Result<WrenchSections> {
    if hull.dim != WRENCH_DIM {
        return Err(Error::field("hull.dim", format!("must be {WRENCH_DIM}, got {}", hull.dim)));
    }
    let facets: Vec<([Real; 6], Real)> = hull
        .facets
        .iter()
        .map(|f| {
            let mut n = [0.0; 6];
            n.copy_from_slice(&f.normal[..WRENCH_DIM]);
            (n, f.offset)
        })
        .collect();
    sections_of_facets(hull.affine_dim, &facets, scale, force_closure_tol, torque_scale, opts)
}

/// The sections of the wrench space of affine dimension `affine_dim` whose hull has the
/// facets `(n, d)` (`n . w <= d`, `n` a unit 6-vector), e.g. a
/// [`crate::geometry::hull::HullSummary`]'s normals and offsets (as [`wrench_sections`]
/// builds them).
/// `force_closure_tol` is relative to `scale` (the largest wrench coordinate) as in
/// [`WrenchOptions::force_closure_tol`]; `torque_scale` is only recorded.
pub fn sections_of_facets(
    affine_dim: usize,
    facets: &[([Real; 6], Real)],
    scale: Real,
    force_closure_tol: Real,
    torque_scale: Real,
    opts: &SectionOptions,
) -> Result<WrenchSections> {
    if affine_dim < WRENCH_DIM || facets.is_empty() {
        return Ok(WrenchSections::NotForceClosure { affine_dim, depth: 0.0 });
    }
    let (mut worst, mut depth) = (0, Real::INFINITY);
    for (i, f) in facets.iter().enumerate() {
        if f.1 < depth {
            depth = f.1;
            worst = i;
        }
    }
    if depth.is_nan() || depth <= force_closure_tol * scale {
        return Ok(WrenchSections::NotForceClosure { affine_dim, depth });
    }
    let normal = facets[worst].0;
    let n = &normal;
    let worst = WorstDirection {
        normal,
        force: Vec3::new(n[0], n[1], n[2]) * depth,
        torque: Vec3::new(n[3], n[4], n[5]) * depth,
    };
    Ok(WrenchSections::Closure(Box::new(ClosureSections {
        forces: section(facets, SectionKind::Forces, scale, opts)?,
        torques: section(facets, SectionKind::Torques, scale, opts)?,
        epsilon: depth,
        worst,
        torque_scale,
    })))
}

/// The sections of `contacts` (points and inward normals, world frame) about `center`
/// with friction `mu`: the primitive wrenches and torque scale of
/// [`crate::analysis::wrench_space::wrench_quality`] with the same `opts` (`cone_edges`,
/// `torque_scale`, `hull_tol`, `force_closure_tol`, `seed`).
pub fn wrench_sections(
    contacts: &[WrenchContact],
    center: &Vec3,
    mu: Real,
    object_radius: Option<Real>,
    opts: &WrenchOptions,
    sopts: &SectionOptions,
) -> Result<WrenchSections> {
    let (cs, rho, _) = resolve_inputs(contacts, center, mu, object_radius, opts)?;
    let w = primitive_wrenches(&cs, center, mu, opts.cone_edges, rho, 1.0);
    if w.len() <= WRENCH_DIM {
        return Ok(WrenchSections::NotForceClosure { affine_dim: w.len().saturating_sub(1), depth: 0.0 });
    }
    let hull = hull_summary(&w, opts.hull_tol, opts.seed, false)?;
    let facets = hull.planes::<WRENCH_DIM>();
    let scale = w.iter().flat_map(|x| x.iter()).fold(0.0, |a: Real, &b| a.max(b.abs())).max(Real::MIN_POSITIVE);
    sections_of_facets(hull.affine_dim, &facets, scale, opts.force_closure_tol, rho, sopts)
}

/// The sections of the wrench space whose facets a [`WrenchQuality`] kept (the same
/// sections as [`wrench_sections`] of its contacts with the same options, without building
/// the hull again).
///
/// [`WrenchQuality`]: crate::analysis::wrench_space::WrenchQuality
pub fn sections_of_wrench_facets(
    facets: &WrenchFacets,
    force_closure_tol: Real,
    torque_scale: Real,
    sopts: &SectionOptions,
) -> Result<WrenchSections> {
    sections_of_facets(facets.affine_dim, &facets.planes, facets.scale, force_closure_tol, torque_scale, sopts)
}

/// [`wrench_sections`] of a resolved grasp about its object centre (the solid's radius as
/// the default torque scale, as [`crate::analysis::wrench_space::wrench_quality_of_grasp`]).
pub fn wrench_sections_of_grasp(
    g: &crate::grasp::Grasp,
    mu: Real,
    opts: &WrenchOptions,
    sopts: &SectionOptions,
) -> Result<WrenchSections> {
    let cs = contacts_of_grasp(g)?;
    wrench_sections(&cs, &g.center, mu, g.solid.as_ref().map(|s| s.radius()), opts, sopts)
}

/// The hash of a `u64` key (a mixed cell key, or a mesh edge's two vertex ids): an xor, a
/// multiply and an xor-shift (SipHash, the default, cost more than the comparisons it
/// saves).
#[derive(Default)]
struct CellHasher(u64);

impl Hasher for CellHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(b as u64);
        }
    }
    fn write_u64(&mut self, x: u64) {
        let h = (self.0 ^ x).wrapping_mul(0x9e37_79b9_7f4a_7c15);
        self.0 = h ^ (h >> 29);
    }
}

/// Points within `tol` (largest coordinate difference) of one already kept are dropped;
/// the first of each cluster is kept, in input order. The kept points are binned in cubes
/// of side `2 tol`, so a point is compared only with those of the 8 cubes nearest it
/// (a 6-D hull has thousands of facets: comparing each with every kept point took most of
/// the inset's time).
fn merged(points: impl ExactSizeIterator<Item = Vec3>, tol: Real) -> Vec<Vec3> {
    merged_indexed(points, tol).0
}

/// [`merged`], with the index (into the kept points) of each point's representative: the
/// kept point within `tol` of it that the search met first (itself when kept).
fn merged_indexed(points: impl ExactSizeIterator<Item = Vec3>, tol: Real) -> (Vec<Vec3>, Vec<u32>) {
    let n = points.len();
    let mut out: Vec<Vec3> = Vec::with_capacity(n);
    let mut of: Vec<u32> = Vec::with_capacity(n);
    if !(tol.is_finite() && tol > 0.0) {
        for p in points {
            match out.iter().position(|q| (q - p).amax() <= tol) {
                Some(k) => of.push(k as u32),
                None => {
                    of.push(out.len() as u32);
                    out.push(p);
                }
            }
        }
        return (out, of);
    }
    const NONE: u32 = u32::MAX;
    // Cubes of side 2 tol: the points within tol of p lie in the cube of p or in its
    // neighbour towards p's nearer face, along each axis (2 x 2 x 2 cubes).
    let side = 2.0 * tol;
    // Cells far apart may share a key: harmless, the distances decide.
    let key = |c: [i64; 3]| {
        (c[0] as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15)
            ^ (c[1] as u64).wrapping_mul(0xc2b2_ae3d_27d4_eb4f)
            ^ (c[2] as u64).wrapping_mul(0x1656_67b1_9e37_79f9)
    };
    // The kept points of each key as a linked list: its first in `head`, the rest by `next`.
    let mut head: HashMap<u64, u32, BuildHasherDefault<CellHasher>> =
        HashMap::with_capacity_and_hasher(n, Default::default());
    let mut next: Vec<u32> = Vec::with_capacity(n);
    for p in points {
        let scaled = [0, 1, 2].map(|k| p[k] / side);
        let c = scaled.map(|x| x.floor() as i64);
        let toward = [0, 1, 2].map(|k| if scaled[k] - (c[k] as Real) < 0.5 { -1 } else { 1 });
        let mut near = NONE;
        'search: for dx in [0, toward[0]] {
            for dy in [0, toward[1]] {
                for dz in [0, toward[2]] {
                    let mut at = head.get(&key([c[0] + dx, c[1] + dy, c[2] + dz])).copied().unwrap_or(NONE);
                    while at != NONE {
                        if (out[at as usize] - p).amax() <= tol {
                            near = at;
                            break 'search;
                        }
                        at = next[at as usize];
                    }
                }
            }
        }
        if near == NONE {
            let id = out.len() as u32;
            next.push(head.insert(key(c), id).unwrap_or(NONE));
            out.push(p);
            of.push(id);
        } else {
            of.push(near);
        }
    }
    (out, of)
}

/// One section of a force-closure hull (every offset positive). From its polar
/// ([`polar_section`], the fast way) when that checks out: a closed outward surface whose
/// faces lie on planes of the halfspaces and whose vertices are within every halfspace is
/// the section itself (it is convex, within the section, and the intersection of its
/// faces' halfspaces, which hold the section). Otherwise (nearly coplanar 6-D facets
/// that the polar hull's tolerance takes for one) by cutting a box down to it
/// ([`clipped_section`]).
fn section(facets: &[([Real; 6], Real)], kind: SectionKind, scale: Real, opts: &SectionOptions) -> Result<Section> {
    if let Some(s) = polar_section(facets, kind, opts).filter(|s| within_halfspaces(s, facets, opts)) {
        return Ok(s);
    }
    clipped_section(facets, kind, scale, opts)
}

/// Whether every vertex of `s` lies within every halfspace of `facets` restricted to its
/// coordinates, to the merge tolerance times its size.
fn within_halfspaces(s: &Section, facets: &[([Real; 6], Real)], opts: &SectionOptions) -> bool {
    let o = s.kind.offset();
    let r = s.radius();
    let tol = opts.merge_tol * r;
    // The halfspaces a vertex could leave (nothing within the radius reaches a plane
    // farther away), coordinate by coordinate for a loop that vectorises.
    let mut planes: [Vec<Real>; 4] = Default::default();
    for (n, d) in facets {
        let a = Vec3::new(n[o], n[o + 1], n[o + 2]);
        if a.norm() * r > d + tol {
            for (c, x) in planes.iter_mut().zip([a.x, a.y, a.z, d + tol]) {
                c.push(x);
            }
        }
    }
    let [x, y, z, d] = &planes;
    s.vertices.iter().all(|v| {
        let beyond =
            x.iter().zip(y).zip(z).zip(d).fold(false, |out, (((a, b), c), d)| out | (a * v.x + b * v.y + c * v.z > *d));
        !beyond
    })
}

/// One section of a force-closure hull (every offset positive) from its polar: `None`
/// where the polar hull's tolerance gives a section that does not check out (see
/// [`section`]).
fn polar_section(facets: &[([Real; 6], Real)], kind: SectionKind, opts: &SectionOptions) -> Option<Section> {
    let o = kind.offset();
    // The polar points p_i = a_i / d_i (the origin is interior to their hull).
    let polar = facets.iter().map(|(n, d)| Vec3::new(n[o], n[o + 1], n[o + 2]) / *d);
    let polar: Vec<Vec3> = polar.collect();
    let pscale = polar.iter().map(|p| p.amax()).fold(0.0, Real::max);
    let polar: Vec<[Real; 3]> =
        merged(polar.into_iter(), opts.merge_tol * pscale).into_iter().map(|p| [p.x, p.y, p.z]).collect();
    let ph = hull_summary(&polar, opts.hull_tol, opts.seed, false).ok()?;
    if ph.affine_dim < 3 {
        return None;
    }
    // The section's vertices: one per polar facet, those within the merge tolerance (the
    // coplanar facets of one polar face, as the hull triangulates it) merged into one.
    let mut corner = Vec::with_capacity(ph.offsets.len());
    for (n, d) in ph.planes::<3>() {
        if d.is_nan() || d <= 0.0 {
            return None;
        }
        corner.push(Vec3::new(n[0], n[1], n[2]) / d);
    }
    let vscale = corner.iter().map(|p| p.amax()).fold(0.0, Real::max);
    let (vertices, vertex_of) = merged_indexed(corner.into_iter(), opts.merge_tol * vscale);
    // The faces: about each polar point, the vertices of its facets.
    let mut around: Vec<Vec<u32>> = vec![vec![]; polar.len()];
    for (f, vs) in ph.vertices.iter().enumerate() {
        for &i in &vs[..3] {
            let v = vertex_of[f];
            let list = &mut around[i as usize];
            if !list.contains(&v) {
                list.push(v);
            }
        }
    }
    let mut fan = FanMesh::new(vertices.len());
    for (i, ring) in around.iter_mut().enumerate() {
        if ring.len() < 3 {
            continue;
        }
        let p = Vec3::new(polar[i][0], polar[i][1], polar[i][2]);
        let normal = p.normalize();
        // The face lies on its halfspace's plane p . x = 1.
        if ring.iter().any(|&v| (p.dot(&vertices[v as usize]) - 1.0).abs() > 10.0 * opts.merge_tol * p.norm() * vscale)
        {
            return None;
        }
        clip::in_turn(&vertices, ring, &normal);
        fan.add(&vertices, ring, normal);
    }
    let fan = fan.section(kind);
    (fan.triangles.len() >= 4 && is_closed_and_outward(&fan)).then_some(fan)
}

/// A section's mesh as it is built face by face: the vertices the faces use (renumbered in
/// the order they are met) and each face's fan of triangles.
struct FanMesh {
    index: Vec<u32>,
    kept: Vec<Vec3>,
    triangles: Vec<[u32; 3]>,
    normals: Vec<Vec3>,
}

impl FanMesh {
    /// For faces on `vertex_count` vertices.
    fn new(vertex_count: usize) -> FanMesh {
        FanMesh { index: vec![u32::MAX; vertex_count], kept: vec![], triangles: vec![], normals: vec![] }
    }

    /// The face `ring` (counter-clockwise about its outward `normal`, seen from outside,
    /// at least three vertices) as a fan of triangles.
    fn add(&mut self, vertices: &[Vec3], ring: &[u32], normal: Vec3) {
        let mut id = |v: u32| {
            if self.index[v as usize] == u32::MAX {
                self.index[v as usize] = self.kept.len() as u32;
                self.kept.push(vertices[v as usize]);
            }
            self.index[v as usize]
        };
        let first = id(ring[0]);
        for k in 1..ring.len() - 1 {
            let t = [first, id(ring[k]), id(ring[k + 1])];
            self.triangles.push(t);
            self.normals.push(normal);
        }
    }

    fn section(self, kind: SectionKind) -> Section {
        Section { kind, vertices: self.kept, triangles: self.triangles, normals: self.normals }
    }
}

/// One section of a force-closure hull (every offset positive): the cube
/// `[-scale, scale]^3`, which holds every point of the wrench space (`scale` its largest
/// wrench coordinate), cut by each facet's halfspace restricted to the section's three
/// coordinates, tightest first ([`clip::Polyhedron::cut`]; a halfspace farther than every
/// vertex is skipped). Vertices within the merge tolerance of each other are then one,
/// and each face is cut into a fan of triangles.
fn clipped_section(
    facets: &[([Real; 6], Real)],
    kind: SectionKind,
    scale: Real,
    opts: &SectionOptions,
) -> Result<Section> {
    let o = kind.offset();
    let what = || format!("wrench_sections.{kind:?}");
    // The halfspaces with a unit normal in the section's coordinates (a facet whose normal
    // has no part there bounds nothing in it).
    let mut cuts: Vec<(Vec3, Real)> = facets
        .iter()
        .filter_map(|(n, d)| {
            let a = Vec3::new(n[o], n[o + 1], n[o + 2]);
            let len = a.norm();
            (len > 0.0).then(|| (a / len, d / len))
        })
        .collect();
    // Tightest first; of halfspaces whose normals agree to the merge tolerance (the
    // triangulated facets of one face of the 6-D hull) only the tightest, which keeps the
    // others to within that tolerance times the section's size and cuts no slivers.
    cuts.sort_by(|a, b| a.1.total_cmp(&b.1));
    let (_, first_of) = merged_indexed(cuts.iter().map(|c| c.0), opts.merge_tol);
    let mut seen = vec![false; cuts.len()];
    let tol = 1e-3 * opts.hull_tol * scale;
    let mut poly = clip::Polyhedron::cube(scale);
    let mut radius = poly.radius();
    for ((n, d), &rep) in cuts.iter().zip(&first_of) {
        if std::mem::replace(&mut seen[rep as usize], true) || radius <= *d {
            continue;
        }
        if poly.cut(n, *d, tol).map_err(|e| Error::numerical(what(), e))? {
            radius = poly.radius();
        }
    }
    poly.compact();
    // Vertices within the cut's tolerance are one.
    let (vertices, vertex_of) = merged_indexed(poly.vertices.iter().copied(), tol);
    let mut fan = FanMesh::new(vertices.len());
    for face in &poly.faces {
        let mut ring: Vec<u32> = face.ring.iter().map(|&v| vertex_of[v as usize]).collect();
        ring.dedup();
        while ring.len() > 1 && ring.first() == ring.last() {
            ring.pop();
        }
        if ring.len() >= 3 {
            fan.add(&vertices, &ring, face.normal);
        }
    }
    let fan = fan.section(kind);
    if fan.triangles.len() >= 4 && is_closed_and_outward(&fan) {
        return Ok(fan);
    }
    // A face pinched where vertices within the tolerance became one: the mesh is then the
    // 3-D hull of the section's vertices, closed and outward by construction.
    hull_mesh(kind, &vertices, opts).map_err(|e| Error::numerical(what(), e))
}

/// Whether a triangle mesh is a closed, consistently oriented surface of genus 0 whose
/// triangles face along their normals: every directed edge once and its reverse once,
/// `V - E + F = 2`, no triangle turned against its face's normal (beyond round-off on
/// slivers).
fn is_closed_and_outward(s: &Section) -> bool {
    // A directed edge `a -> b` as one `u64`, `a` in the high half.
    let edge = |a: u32, b: u32| (a as u64) << 32 | b as u64;
    let reverse = |e: u64| e.rotate_left(32);
    let mut edges: HashMap<u64, u8, BuildHasherDefault<CellHasher>> =
        HashMap::with_capacity_and_hasher(3 * s.triangles.len(), Default::default());
    for t in &s.triangles {
        if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
            return false;
        }
        for k in 0..3 {
            let count = edges.entry(edge(t[k], t[(k + 1) % 3])).or_insert(0);
            *count += 1;
            if *count > 1 {
                return false;
            }
        }
    }
    if edges.keys().any(|&e| !edges.contains_key(&reverse(e))) {
        return false;
    }
    let euler = s.vertices.len() as i64 - (edges.len() / 2) as i64 + s.triangles.len() as i64;
    let v = |i: u32| s.vertices[i as usize];
    // A sliver (twice its area at most 1e-12 r^2) may turn either way by round-off.
    let sliver = 1e-12 * s.radius().powi(2);
    euler == 2
        && s.triangles.iter().zip(&s.normals).all(|(t, n)| {
            let c = (v(t[1]) - v(t[0])).cross(&(v(t[2]) - v(t[0])));
            c.dot(n) >= 0.0 || c.norm() <= sliver
        })
}

/// The section as the 3-D hull of its vertices (merged, as the fan's).
fn hull_mesh(kind: SectionKind, vertices: &[Vec3], opts: &SectionOptions) -> std::result::Result<Section, String> {
    let rows: Vec<Vec<Real>> = vertices.iter().map(|p| vec![p.x, p.y, p.z]).collect();
    let vh = ConvexHull::new(&rows, 3, opts.hull_tol, opts.seed).map_err(|e| e.to_string())?;
    if vh.affine_dim < 3 {
        return Err("the section is flat".into());
    }
    // Keep only the vertices on the mesh, renumbered.
    let mut index = vec![u32::MAX; vertices.len()];
    let mut kept = Vec::new();
    let mut triangles = Vec::with_capacity(vh.facets.len());
    let mut normals = Vec::with_capacity(vh.facets.len());
    for f in &vh.facets {
        let mut t = [0u32; 3];
        for (k, &v) in f.vertices.iter().enumerate() {
            if index[v] == u32::MAX {
                index[v] = kept.len() as u32;
                kept.push(vertices[v]);
            }
            t[k] = index[v];
        }
        triangles.push(t);
        normals.push(Vec3::new(f.normal[0], f.normal[1], f.normal[2]));
    }
    orient_along_neighbours(&kept, &mut triangles, &normals);
    Ok(Section { kind, vertices: kept, triangles, normals })
}

/// Turns the triangles of a closed mesh counter-clockwise about their outward normals:
/// by their own winding where it is sure (twice the area above `1e-9 r^2`), and a sliver,
/// whose cross product could point either way, to run each edge it shares with a triangle
/// already turned the other way from it.
fn orient_along_neighbours(vertices: &[Vec3], triangles: &mut [[u32; 3]], normals: &[Vec3]) {
    let v = |i: u32| vertices[i as usize];
    let winding = |t: &[u32; 3], n: &Vec3| (v(t[1]) - v(t[0])).cross(&(v(t[2]) - v(t[0]))).dot(n);
    let r = vertices.iter().map(|p| p.norm()).fold(0.0, Real::max);
    let sure = 1e-9 * r * r;
    let undirected = |a: u32, b: u32| (a.min(b) as u64) << 32 | a.max(b) as u64;
    let mut by_edge: HashMap<u64, Vec<usize>, BuildHasherDefault<CellHasher>> =
        HashMap::with_capacity_and_hasher(3 * triangles.len(), Default::default());
    for (i, t) in triangles.iter().enumerate() {
        for k in 0..3 {
            by_edge.entry(undirected(t[k], t[(k + 1) % 3])).or_default().push(i);
        }
    }
    let mut done = vec![false; triangles.len()];
    let mut queue = vec![];
    for i in 0..triangles.len() {
        let w = winding(&triangles[i], &normals[i]);
        if w.abs() > sure {
            if w < 0.0 {
                triangles[i].swap(1, 2);
            }
            done[i] = true;
            queue.push(i);
        }
    }
    loop {
        while let Some(a) = queue.pop() {
            let t = triangles[a];
            for k in 0..3 {
                let (x, y) = (t[k], t[(k + 1) % 3]);
                for &b in by_edge.get(&undirected(x, y)).map_or(&[][..], |l| l.as_slice()) {
                    if done[b] {
                        continue;
                    }
                    // `b` runs y -> x.
                    let tb = triangles[b];
                    if (0..3).any(|j| tb[j] == x && tb[(j + 1) % 3] == y) {
                        triangles[b].swap(1, 2);
                    }
                    done[b] = true;
                    queue.push(b);
                }
            }
        }
        // Slivers out of reach of every sure triangle: by their own winding.
        let Some(i) = (0..triangles.len()).find(|&i| !done[i]) else {
            return;
        };
        if winding(&triangles[i], &normals[i]) < 0.0 {
            triangles[i].swap(1, 2);
        }
        done[i] = true;
        queue.push(i);
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_closed_outward_tetrahedron_passes_and_a_flipped_or_missing_face_does_not() {
        use super::{is_closed_and_outward, Section, SectionKind};
        use crate::math::Vec3;
        let vertices = vec![Vec3::zeros(), Vec3::x(), Vec3::y(), Vec3::z()];
        let triangles = vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];
        let v = |i: u32| vertices[i as usize];
        let normals = |ts: &[[u32; 3]]| -> Vec<Vec3> {
            ts.iter().map(|t| (v(t[1]) - v(t[0])).cross(&(v(t[2]) - v(t[0]))).normalize()).collect()
        };
        let mesh = |ts: Vec<[u32; 3]>, ns: Vec<Vec3>| Section {
            kind: SectionKind::Forces,
            vertices: vertices.clone(),
            triangles: ts,
            normals: ns,
        };
        assert!(is_closed_and_outward(&mesh(triangles.clone(), normals(&triangles))));
        // One face turned: its edges run the same way as its neighbours'.
        let mut flipped = triangles.clone();
        flipped[3] = [1, 3, 2];
        assert!(!is_closed_and_outward(&mesh(flipped.clone(), normals(&flipped))));
        // A face missing: edges without their reverse.
        let open = triangles[..3].to_vec();
        assert!(!is_closed_and_outward(&mesh(open.clone(), normals(&open))));
        // Closed, but a triangle's normal against its winding.
        let mut against = normals(&triangles);
        against[0] = -against[0];
        assert!(!is_closed_and_outward(&mesh(triangles.clone(), against)));
    }

    use super::*;
    use crate::rng::SplitMix64;

    /// Six contacts on the axes of a unit sphere, normals inward.
    fn six() -> Vec<WrenchContact> {
        let mut cs = vec![];
        for k in 0..3 {
            for s in [1.0, -1.0] {
                let mut p = Vec3::zeros();
                p[k] = s;
                cs.push(WrenchContact { point: p, normal: -p });
            }
        }
        cs
    }

    /// Three contacts at 120° on the equator, tilted inward, plus one at the pole.
    fn tripod() -> Vec<WrenchContact> {
        let mut cs: Vec<WrenchContact> = (0..3)
            .map(|i| {
                let t = 2.0 * std::f64::consts::PI * i as Real / 3.0 + 0.3;
                let p = Vec3::new(t.cos(), t.sin(), -0.2).normalize();
                WrenchContact { point: p, normal: -p }
            })
            .collect();
        let p = Vec3::new(0.1, -0.05, 1.0).normalize();
        cs.push(WrenchContact { point: p, normal: -p });
        cs
    }

    fn hull_of(cs: &[WrenchContact], mu: Real) -> (ConvexHull, Real) {
        let w = primitive_wrenches(cs, &Vec3::zeros(), mu, 8, 1.0, 1.0);
        let pts: Vec<Vec<Real>> = w.iter().map(|x| x.to_vec()).collect();
        (ConvexHull::new(&pts, 6, 1e-10, 1).unwrap(), 1.0)
    }

    fn closure(cs: &[WrenchContact], mu: Real) -> ClosureSections {
        let opts = WrenchOptions { torque_scale: Some(1.0), ..Default::default() };
        match wrench_sections(cs, &Vec3::zeros(), mu, None, &opts, &SectionOptions::default()).unwrap() {
            WrenchSections::Closure(c) => *c,
            other => panic!("{other:?}"),
        }
    }

    /// The section's halfspaces restricted from the 6-D hull.
    fn restricted(h: &ConvexHull, kind: SectionKind) -> Vec<(Vec3, Real)> {
        let o = kind.offset();
        h.facets.iter().map(|f| (Vec3::new(f.normal[o], f.normal[o + 1], f.normal[o + 2]), f.offset)).collect()
    }

    #[test]
    fn merging_by_cubes_keeps_what_comparing_with_every_kept_point_keeps() {
        let naive = |pts: &[Vec3], tol: Real| {
            let mut out: Vec<Vec3> = Vec::new();
            for p in pts {
                if !out.iter().any(|q| (q - p).amax() <= tol) {
                    out.push(*p);
                }
            }
            out
        };
        let mut rng = SplitMix64::new(7);
        for round in 0..20 {
            // Clusters of near-duplicates (some just inside tol, some just outside) around
            // random centres, including negative coordinates and cube boundaries.
            let tol = 10f64.powi(-(round % 6) - 3);
            let mut pts = vec![];
            for _ in 0..60 {
                let c = Vec3::new(rng.next_f64() - 0.5, rng.next_f64() - 0.5, rng.next_f64() - 0.5) * 4.0;
                for _ in 0..5 {
                    let spread = if rng.next_f64() < 0.5 { 0.9 } else { 3.0 };
                    let d = Vec3::new(rng.next_f64() - 0.5, rng.next_f64() - 0.5, rng.next_f64() - 0.5);
                    pts.push(c + d * (2.0 * spread * tol));
                }
            }
            let fast = merged(pts.iter().copied(), tol);
            assert_eq!(fast, naive(&pts, tol), "round {round}");
            assert!(fast.len() < pts.len() && fast.len() > 60, "round {round}: {} kept", fast.len());
        }
        assert_eq!(merged([Vec3::x(), Vec3::x(), Vec3::y()].into_iter(), 0.0).len(), 2);
    }

    #[test]
    fn every_vertex_is_feasible_and_a_vertex_of_the_halfspaces() {
        for (cs, mu) in [(six(), 0.5), (tripod(), 0.6), (tripod(), 0.3)] {
            let (h, _) = hull_of(&cs, mu);
            let c = closure(&cs, mu);
            for s in [&c.forces, &c.torques] {
                let hs = restricted(&h, s.kind);
                let tol = 1e-9 * s.radius().max(1.0);
                assert!(s.vertices.len() >= 4 && s.triangles.len() >= 4, "{:?}", s.kind);
                for v in &s.vertices {
                    let mut active = vec![];
                    for (a, d) in &hs {
                        let slack = d - a.dot(v);
                        assert!(slack >= -tol, "{:?}: vertex {v:?} violates a facet by {slack}", s.kind);
                        if slack <= tol {
                            active.push(*a);
                        }
                    }
                    // At a vertex the active normals span R^3 (at least 3 independent).
                    let m = crate::math::Mat::from_fn(active.len(), 3, |i, j| active[i][j]);
                    assert!(
                        active.len() >= 3 && crate::math::rank(&m, 1e-7) == Some(3),
                        "{:?}: {v:?} is no vertex",
                        s.kind
                    );
                }
            }
        }
    }

    #[test]
    fn the_mesh_is_closed_and_outward() {
        let c = closure(&tripod(), 0.5);
        for s in [&c.forces, &c.torques] {
            // Every edge is shared by exactly two triangles, once each way round.
            let mut edges = std::collections::HashMap::new();
            for t in &s.triangles {
                for k in 0..3 {
                    *edges.entry((t[k], t[(k + 1) % 3])).or_insert(0) += 1;
                }
            }
            for (&(a, b), &n) in &edges {
                assert_eq!(n, 1, "{:?}: edge {a}-{b} used {n} times", s.kind);
                assert_eq!(edges.get(&(b, a)), Some(&1), "{:?}: edge {a}-{b} is open", s.kind);
            }
            // Normals point away from the origin (inside), and every vertex is beneath.
            for (n, d) in s.planes() {
                assert!((n.norm() - 1.0).abs() < 1e-9 && d > 0.0);
                for v in &s.vertices {
                    assert!(n.dot(v) <= d + 1e-9);
                }
            }
        }
    }

    #[test]
    fn a_centrally_symmetric_grasp_has_a_centrally_symmetric_force_section() {
        // Contacts at +-p with cones mirrored: (f, tau) -> (-f, tau) maps W1 onto itself.
        let c = closure(&six(), 0.4);
        let s = &c.forces;
        let tol = 1e-9 * s.radius();
        for v in &s.vertices {
            assert!(s.vertices.iter().any(|u| (u + v).amax() <= tol), "{v:?} has no opposite vertex");
        }
        // Not trivially: the tripod's force section is not.
        let t = closure(&tripod(), 0.5);
        let tol = 1e-6 * t.forces.radius();
        assert!(t.forces.vertices.iter().any(|v| !t.forces.vertices.iter().any(|u| (u + v).amax() <= tol)));
    }

    #[test]
    fn the_epsilon_ball_fits_and_the_worst_direction_touches_the_boundary() {
        for (cs, mu) in [(six(), 0.5), (tripod(), 0.6)] {
            let (h, _) = hull_of(&cs, mu);
            let c = closure(&cs, mu);
            let eps = h.origin_depth().unwrap();
            assert!((c.epsilon - eps).abs() <= 1e-12 * eps.max(1.0));
            for s in [&c.forces, &c.torques] {
                let inradius = s.planes().iter().map(|p| p.1).fold(Real::INFINITY, Real::min);
                assert!(inradius >= c.epsilon * (1.0 - 1e-9), "{:?}: {inradius} < {}", s.kind, c.epsilon);
            }
            let n = &c.worst.normal;
            assert!((n.iter().map(|x| x * x).sum::<Real>() - 1.0).abs() < 1e-9);
            // epsilon n* is on the boundary: inside every halfspace, on at least one.
            let w: Vec<Real> = n.iter().map(|x| x * c.epsilon).collect();
            let slack: Vec<Real> = h.facets.iter().map(|f| f.offset - dot(&f.normal, &w)).collect();
            assert!(slack.iter().all(|s| *s >= -1e-9) && slack.iter().any(|s| s.abs() <= 1e-9));
            let split: Vec<Real> = c.worst.force.iter().chain(c.worst.torque.iter()).copied().collect();
            assert!(split.iter().zip(&w).all(|(a, b)| (a - b).abs() < 1e-12));
        }
    }

    fn dot(a: &[Real], b: &[Real]) -> Real {
        a.iter().zip(b).map(|(x, y)| x * y).sum()
    }

    #[test]
    fn random_points_agree_with_the_six_dimensional_halfspaces() {
        let mut rng = SplitMix64::new(11);
        for (cs, mu) in [(tripod(), 0.5), (six(), 0.3)] {
            let (h, _) = hull_of(&cs, mu);
            let c = closure(&cs, mu);
            for s in [&c.forces, &c.torques] {
                let hs = restricted(&h, s.kind);
                let planes = s.planes();
                let r = 1.3 * s.radius();
                let band = 1e-7 * r;
                let (mut inside, mut outside) = (0, 0);
                for _ in 0..4000 {
                    let x = Vec3::new(rng.next_f64(), rng.next_f64(), rng.next_f64()).map(|t| (2.0 * t - 1.0) * r);
                    let margin6 = hs.iter().map(|(a, d)| d - a.dot(&x)).fold(Real::INFINITY, Real::min);
                    let margin3 = planes.iter().map(|(n, d)| d - n.dot(&x)).fold(Real::INFINITY, Real::min);
                    if margin6.abs() < band || margin3.abs() < band {
                        continue;
                    }
                    assert_eq!(margin6 > 0.0, margin3 > 0.0, "{:?}: {x:?}", s.kind);
                    if margin6 > 0.0 {
                        inside += 1;
                    } else {
                        outside += 1;
                    }
                }
                assert!(inside > 100 && outside > 100, "{:?}: {inside} in, {outside} out", s.kind);
            }
        }
    }

    #[test]
    fn without_force_closure_there_are_no_sections() {
        // Two contacts pushing the same way.
        let cs = vec![
            WrenchContact { point: Vec3::new(0.0, 0.0, 1.0), normal: Vec3::new(0.0, 0.0, -1.0) },
            WrenchContact { point: Vec3::new(1.0, 0.0, 1.0), normal: Vec3::new(0.0, 0.0, -1.0) },
        ];
        let r = wrench_sections(&cs, &Vec3::zeros(), 0.5, None, &WrenchOptions::default(), &SectionOptions::default());
        assert!(matches!(r.unwrap(), WrenchSections::NotForceClosure { .. }));
        // Full-dimensional but the origin outside: a negative depth.
        let mut cs = tripod();
        cs.pop();
        cs.push(WrenchContact { point: Vec3::new(0.0, 0.0, -1.0), normal: Vec3::new(0.0, 0.0, 1.0) });
        let opts = WrenchOptions { torque_scale: Some(1.0), ..Default::default() };
        let q = crate::analysis::wrench_space::wrench_quality(&cs, &Vec3::zeros(), 0.05, None, &opts).unwrap();
        let r = wrench_sections(&cs, &Vec3::zeros(), 0.05, None, &opts, &SectionOptions::default()).unwrap();
        assert_eq!(matches!(r, WrenchSections::Closure(_)), q.force_closure);
        assert!(!q.force_closure);
        // Bad input names the field.
        let bad = [WrenchContact { point: Vec3::zeros(), normal: Vec3::zeros() }];
        let e = wrench_sections(&bad, &Vec3::zeros(), 0.5, None, &opts, &SectionOptions::default()).unwrap_err();
        assert_eq!(e.path(), Some("contacts[0].normal"));
    }

    #[test]
    fn force_closure_and_epsilon_match_the_wrench_quality() {
        let opts = WrenchOptions { torque_scale: Some(1.0), ..Default::default() };
        let cs = tripod();
        let q = crate::analysis::wrench_space::wrench_quality(&cs, &Vec3::zeros(), 0.5, None, &opts).unwrap();
        let c = closure(&cs, 0.5);
        assert!(q.force_closure);
        assert!((q.epsilon_l1 - c.epsilon).abs() <= 1e-9 * c.epsilon);
        assert_eq!(c.torque_scale, 1.0);
        assert_eq!(SectionKind::Forces.label(), "forces (τ = 0)");
    }
}

#[cfg(test)]
mod mesh_properties {
    use super::*;
    use crate::rng::SplitMix64;
    use std::collections::HashMap;

    fn check(s: &Section, hs: &[(Vec3, Real)], tag: &str) -> Vec<String> {
        let mut bad = vec![];
        let r = s.radius().max(1e-300);
        let tol = 1e-7 * r;
        for (k, t) in s.triangles.iter().enumerate() {
            let (a, b, c) = (s.vertices[t[0] as usize], s.vertices[t[1] as usize], s.vertices[t[2] as usize]);
            let n = (b - a).cross(&(c - a));
            let cen = (a + b + c) / 3.0;
            if n.dot(&cen) <= 0.0 && n.norm() > 1e-12 * r * r {
                bad.push(format!("{tag}: triangle {k} inward: n.c = {:e}, |n| = {:e}", n.dot(&cen), n.norm()));
            }
            if n.norm() > 1e-12 * r * r && n.normalize().dot(&s.normals[k]) < 0.99 {
                bad.push(format!("{tag}: triangle {k} normal off its face's: {}", n.normalize().dot(&s.normals[k])));
            }
            if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
                bad.push(format!("{tag}: triangle {k} degenerate {t:?}"));
            }
        }
        for v in &s.vertices {
            for (a, d) in hs {
                let slack = d - a.dot(v);
                if slack < -tol * a.norm().max(1.0) {
                    bad.push(format!("{tag}: vertex {v:?} violates a facet by {slack:e}"));
                    break;
                }
            }
        }
        let mut edges: HashMap<(u32, u32), i32> = HashMap::new();
        for t in &s.triangles {
            for k in 0..3 {
                *edges.entry((t[k], t[(k + 1) % 3])).or_insert(0) += 1;
            }
        }
        let mut open = 0;
        let mut dup = 0;
        for (&(a, b), &n) in &edges {
            if n != 1 {
                dup += 1;
            }
            if !edges.contains_key(&(b, a)) {
                open += 1;
            }
        }
        if open > 0 || dup > 0 {
            bad.push(format!("{tag}: {open} open directed edges, {dup} repeated"));
        }
        let mut und = std::collections::HashSet::new();
        for &(a, b) in edges.keys() {
            und.insert((a.min(b), a.max(b)));
        }
        let chi = s.vertices.len() as i64 - und.len() as i64 + s.triangles.len() as i64;
        if chi != 2 {
            bad.push(format!(
                "{tag}: V-E+F = {chi} (V {}, E {}, F {})",
                s.vertices.len(),
                und.len(),
                s.triangles.len()
            ));
        }
        // Convex: no vertex above the plane of a triangle (one whose plane its corners fix
        // well: twice its area above 1e-6 r^2). Closed, outward and convex, the mesh is the
        // boundary of the hull of its vertices. (The hull's volume is no reference here:
        // quickhull's coplanarity tolerance passes over points beyond the ridges of the
        // nearly coplanar facets of a section's slivers, one way or the other.)
        for (k, t) in s.triangles.iter().enumerate() {
            let (a, b, c) = (s.vertices[t[0] as usize], s.vertices[t[1] as usize], s.vertices[t[2] as usize]);
            let n = (b - a).cross(&(c - a));
            if n.norm() <= 1e-6 * r * r {
                continue;
            }
            let n = n.normalize();
            let above = s.vertices.iter().map(|v| n.dot(&(v - a))).fold(Real::NEG_INFINITY, Real::max);
            if above > tol {
                bad.push(format!("{tag}: a vertex {above:e} above triangle {k}: not convex"));
                break;
            }
        }
        bad
    }

    fn run(cs: &[WrenchContact], mu: Real, edges: usize, tag: &str, sopts: &SectionOptions) -> (bool, Vec<String>) {
        let opts = crate::analysis::wrench_space::WrenchOptions {
            torque_scale: Some(1.0),
            cone_edges: edges,
            ..Default::default()
        };
        let w = primitive_wrenches(cs, &Vec3::zeros(), mu, edges, 1.0, 1.0);
        let hull = hull_summary(&w, opts.hull_tol, opts.seed, false).unwrap();
        let facets = hull.planes::<6>();
        match wrench_sections(cs, &Vec3::zeros(), mu, None, &opts, sopts) {
            Ok(WrenchSections::Closure(c)) => {
                let mut bad = vec![];
                for s in [&c.forces, &c.torques] {
                    let o = s.kind.offset();
                    let hs: Vec<(Vec3, Real)> =
                        facets.iter().map(|(n, d)| (Vec3::new(n[o], n[o + 1], n[o + 2]), *d)).collect();
                    bad.extend(check(s, &hs, &format!("{tag} {:?}", s.kind)));
                }
                (true, bad)
            }
            Ok(_) => (false, vec![]),
            Err(e) => (true, vec![format!("{tag}: error {e}")]),
        }
    }

    fn unit(rng: &mut SplitMix64) -> Vec3 {
        loop {
            let v = Vec3::new(rng.next_f64(), rng.next_f64(), rng.next_f64()).map(|t| 2.0 * t - 1.0);
            if v.norm() > 0.1 && v.norm() < 1.0 {
                return v.normalize();
            }
        }
    }

    /// Random grasps on a sphere, on a box (parallel normals, exact or perturbed by `noise`:
    /// nearly coplanar 6-D facets), with a duplicated contact, mirrored: every section is a
    /// closed outward surface of genus 0 within the 6-D halfspaces, its volume the hull's.
    fn random_grasps(noise: Real) {
        let mut rng = SplitMix64::new(2024);
        let (mut closed, mut all_bad) = (0, vec![]);
        let sopts = SectionOptions::default();
        for round in 0..120 {
            let n = 3 + (rng.next_f64() * 5.0) as usize;
            let mut cs: Vec<WrenchContact> = (0..n)
                .map(|_| {
                    let p = unit(&mut rng);
                    WrenchContact { point: p, normal: -p }
                })
                .collect();
            // Some rounds: a box (parallel normals), duplicates, symmetric.
            match round % 5 {
                1 => {
                    for c in cs.iter_mut() {
                        let k = c.point.iamax();
                        let mut nn = Vec3::zeros();
                        nn[k] = -c.point[k].signum();
                        c.normal = nn;
                        c.point[k] = c.point[k].signum();
                        c.normal += Vec3::new(rng.next_f64(), rng.next_f64(), rng.next_f64()) * noise;
                        c.normal = c.normal.normalize();
                    }
                }
                2 => {
                    let d = cs[0];
                    cs.push(d);
                }
                3 => {
                    let m: Vec<_> = cs.iter().map(|c| WrenchContact { point: -c.point, normal: -c.normal }).collect();
                    cs.extend(m);
                }
                _ => {}
            }
            let mu = 0.1 + rng.next_f64() * 0.9;
            let edges = [4, 6, 8][(rng.next_f64() * 3.0) as usize];
            let (fc, bad) = run(&cs, mu, edges, &format!("round {round}"), &sopts);
            closed += fc as usize;
            all_bad.extend(bad);
        }
        // The page's test grasps.
        let six: Vec<WrenchContact> = (0..6)
            .map(|i| {
                let mut p = Vec3::zeros();
                p[i / 2] = if i % 2 == 0 { 1.0 } else { -1.0 };
                WrenchContact { point: p, normal: -p }
            })
            .collect();
        for mu in [0.1, 0.3, 0.5, 1.0] {
            for e in [4, 8, 16] {
                let (_, bad) = run(&six, mu, e, &format!("six mu {mu} edges {e}"), &sopts);
                all_bad.extend(bad);
            }
        }
        assert!(closed > 60, "{closed} force-closure rounds");
        assert!(
            all_bad.is_empty(),
            "{} problems (noise {noise}):\n{}",
            all_bad.len(),
            all_bad[..all_bad.len().min(20)].join("\n")
        );
    }

    /// Where the polar construction checks out, cutting the box gives the same section:
    /// the same volume and the same vertices (each within 1e-9 of its size of one of the
    /// other's), on random grasps of 3 to 7 contacts in force closure.
    #[test]
    fn the_clipped_section_is_the_polar_one_where_both_hold() {
        let mut rng = SplitMix64::new(77);
        let sopts = SectionOptions::default();
        let volume = |s: &Section| -> Real {
            let v = |i: u32| s.vertices[i as usize];
            s.triangles.iter().map(|t| v(t[0]).dot(&v(t[1]).cross(&v(t[2]))) / 6.0).sum()
        };
        let near = |a: &Section, b: &Section, tol: Real| {
            a.vertices.iter().all(|p| b.vertices.iter().any(|q| (p - q).norm() <= tol))
        };
        let mut compared = 0;
        for round in 0..40 {
            let cs: Vec<WrenchContact> = (0..3 + round % 5)
                .map(|_| {
                    let p = unit(&mut rng);
                    WrenchContact { point: p, normal: -p }
                })
                .collect();
            let w = primitive_wrenches(&cs, &Vec3::zeros(), 0.6, 8, 1.0, 1.0);
            let hull = hull_summary(&w, 1e-10, 1, false).unwrap();
            if hull.affine_dim < 6 || hull.offsets.iter().any(|&d| d <= 1e-6) {
                continue;
            }
            let facets = hull.planes::<6>();
            let scale = w.iter().flat_map(|x| x.iter()).fold(0.0, |a: Real, &b| a.max(b.abs()));
            for kind in [SectionKind::Forces, SectionKind::Torques] {
                let Some(polar) =
                    polar_section(&facets, kind, &sopts).filter(|s| within_halfspaces(s, &facets, &sopts))
                else {
                    continue;
                };
                let clipped = clipped_section(&facets, kind, scale, &sopts).unwrap();
                let (a, b) = (volume(&polar), volume(&clipped));
                assert!((a - b).abs() <= 1e-9 * a, "round {round} {kind:?}: volume {a} vs {b}");
                let tol = 1e-9 * polar.radius();
                assert!(near(&polar, &clipped, tol) && near(&clipped, &polar, tol), "round {round} {kind:?}");
                compared += 1;
            }
        }
        assert!(compared >= 30, "{compared} sections compared");
    }

    #[test]
    fn sections_of_random_grasps_are_closed_outward_and_within_the_halfspaces() {
        for noise in [0.0, 1e-12, 1e-9, 1e-7, 1e-5] {
            random_grasps(noise);
        }
    }
}
