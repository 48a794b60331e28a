//! Triangle-mesh objects (`shared/robot-hands.md`, "Objects"): any closed triangle mesh (OBJ;
//! STL ASCII or binary) as the grasped object, scaled and placed like the primitive solids,
//! for closing the hand, the planner, picking and the contact normals.
//!
//! - [`read`]: the OBJ/STL readers and their checks (limits, NaN, degenerate triangles).
//! - [`MeshGeometry`]: the mesh in its file's frame and units, with its bounding volume
//!   hierarchy (parry3d-f64's `TriMesh`), for point, ray and ball-cast queries.
//! - [`MeshObject`]: where the mesh comes from (a file or inline text) and its geometry once
//!   read; a [`crate::scene::Solid`] of shape `mesh` holds one.
//! - [`shapes`]: posed collision primitives (box, cylinder, sphere, capsule, convex mesh)
//!   against an object, for hands whose links have collision geometry.
//! - [`climbing_hull`]: a convex mesh for those queries whose support point is found by
//!   climbing its vertex graph.
//!
//! **Placement and units.** A file vertex `v` is at `center + R (scale v)` in the world
//! (`R` the object's `rotation`, `scale` the scene's, e.g. 1000 for a file in metres, since
//! every length of a scene is in millimetres). The file's origin is the object's `center`,
//! the reference point of the grasp matrix, as a solid's centre is.
//!
//! **Orientation.** Inside and outside are told by the angle-weighted pseudo-normals of the
//! mesh (Bærentzen and Aanæs), which needs its triangles wound consistently. Files wound
//! inward (negative enclosed volume) are reversed on reading, so the surface normals point
//! out of the object and [`MeshGeometry::inward_normal`] into it. A mesh that is not closed
//! still works where its surface is, with inside/outside as its pseudo-normals say;
//! [`MeshGeometry::open_edges`] counts the edges that do not have exactly two triangles.

pub mod climbing_hull;
pub mod read;
pub mod shapes;

use crate::error::{Error, Result};
use crate::math::{Real, Vec3};
use parry3d_f64::math::Vector as PVec;
use parry3d_f64::query::{PointQuery, PointQueryWithLocation, Ray, RayCast};
use parry3d_f64::shape::{TriMesh, TriMeshFlags};
use std::collections::HashMap;
use std::sync::Arc;

pub use read::{read_mesh, RawMesh};

/// A mesh file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeshFormat {
    /// Wavefront OBJ (text).
    Obj,
    /// STL, ASCII or binary (told apart by the file's size and first word).
    Stl,
}

impl MeshFormat {
    /// The scene format's name (`"obj"`, `"stl"`).
    pub fn name(self) -> &'static str {
        match self {
            MeshFormat::Obj => "obj",
            MeshFormat::Stl => "stl",
        }
    }

    /// The format of a name (`"obj"`, `"stl"`, any case).
    pub fn from_name(s: &str) -> Option<Self> {
        match s.to_ascii_lowercase().as_str() {
            "obj" => Some(MeshFormat::Obj),
            "stl" => Some(MeshFormat::Stl),
            _ => None,
        }
    }

    /// The format of a file name by its extension (`.obj`, `.stl`, any case).
    pub fn from_path(path: &str) -> Option<Self> {
        Self::from_name(path.rsplit_once('.')?.1)
    }
}

pub(crate) fn to_p(v: &Vec3) -> PVec {
    PVec::new(v.x, v.y, v.z)
}

pub(crate) fn from_p(v: PVec) -> Vec3 {
    Vec3::new(v.x, v.y, v.z)
}

/// A mesh in its file's frame and units, ready for queries.
#[derive(Clone)]
pub struct MeshGeometry {
    mesh: TriMesh,
    radius: Real,
    half_extents: Vec3,
    reversed: bool,
    open_edges: usize,
}

impl std::fmt::Debug for MeshGeometry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MeshGeometry")
            .field("vertices", &self.mesh.vertices().len())
            .field("triangles", &self.mesh.indices().len())
            .field("radius", &self.radius)
            .field("reversed", &self.reversed)
            .field("open_edges", &self.open_edges)
            .finish()
    }
}

/// The closest point of the surface to a query point (file frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Closest {
    pub point: Vec3,
    /// The triangle the point lies on.
    pub triangle: u32,
    /// The query point is inside the mesh (by its pseudo-normals).
    pub inside: bool,
}

impl MeshGeometry {
    /// Builds the geometry of a checked mesh ([`read::validate`]); `name` is what errors name.
    /// Reverses every triangle when the mesh encloses a negative volume (wound inward).
    pub fn new(raw: RawMesh, name: &str) -> Result<Self> {
        read::validate(&raw, name)?;
        let RawMesh { vertices, mut triangles } = raw;
        let volume: Real = triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| vertices[i as usize]);
                a.dot(&b.cross(&c)) / 6.0
            })
            .sum();
        let reversed = volume < 0.0;
        if reversed {
            for t in &mut triangles {
                t.swap(1, 2);
            }
        }
        let open_edges = open_edges(&triangles);
        let radius = vertices.iter().map(|v| v.norm()).fold(0.0, Real::max);
        let half_extents = vertices.iter().fold(Vec3::zeros(), |e, v| e.sup(&v.abs()));
        let mesh = TriMesh::with_flags(vertices.iter().map(to_p).collect(), triangles, TriMeshFlags::ORIENTED)
            .map_err(|e| Error::parse(format!("{name}: {e}")))?;
        Ok(MeshGeometry { mesh, radius, half_extents, reversed, open_edges })
    }

    /// Reads and builds a mesh from the bytes of a file ([`read::read_mesh`]).
    pub fn from_bytes(bytes: &[u8], format: MeshFormat, name: &str) -> Result<Self> {
        Self::new(read_mesh(bytes, format, name)?, name)
    }

    /// The parry3d-f64 triangle mesh (file frame and units).
    pub fn trimesh(&self) -> &TriMesh {
        &self.mesh
    }

    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.mesh.indices().len()
    }

    /// The vertices (file frame and units).
    pub fn vertices(&self) -> impl ExactSizeIterator<Item = Vec3> + '_ {
        self.mesh.vertices().iter().map(|v| from_p(*v))
    }

    /// The triangles, wound so that their normals point out of the object.
    pub fn triangles(&self) -> &[[u32; 3]] {
        self.mesh.indices()
    }

    /// Largest distance of a vertex from the file's origin.
    pub fn radius(&self) -> Real {
        self.radius
    }

    /// Largest absolute coordinate of a vertex along each axis (a box about the origin
    /// holding the mesh).
    pub fn half_extents(&self) -> Vec3 {
        self.half_extents
    }

    /// The file's triangles were wound inward and have been reversed.
    pub fn reversed(&self) -> bool {
        self.reversed
    }

    /// Edges that do not have exactly two triangles (0 for a closed mesh).
    pub fn open_edges(&self) -> usize {
        self.open_edges
    }

    /// Whether `p` (file frame) is inside the mesh.
    pub fn contains(&self, p: &Vec3) -> bool {
        self.mesh.contains_local_point(to_p(p))
    }

    /// The closest surface point to `p` (file frame).
    pub fn closest(&self, p: &Vec3) -> Closest {
        let (proj, (triangle, _)) = self.mesh.project_local_point_and_get_location(to_p(p), true);
        Closest { point: from_p(proj.point), triangle, inside: proj.is_inside }
    }

    /// Distance from `p` to the surface (file units), negative inside.
    pub fn signed_distance(&self, p: &Vec3) -> Real {
        let c = self.closest(p);
        let d = (c.point - p).norm();
        if c.inside {
            -d
        } else {
            d
        }
    }

    /// The unit outward normal of triangle `t` (its winding, after the reversal).
    pub fn face_normal(&self, t: u32) -> Vec3 {
        if (t as usize) < self.triangle_count() {
            if let Some(n) = self.mesh.triangle(t).normal() {
                return from_p(n);
            }
        }
        Vec3::z()
    }

    /// The unit inward normal for the point `p` (file frame): on the surface (within
    /// `1e-9` of the mesh's radius) or inside, the inward normal of the nearest triangle;
    /// outside, the direction from `p` to its closest surface point (the inward normal of
    /// the surface offset through `p`, as contacts on a margin-enlarged object are).
    pub fn inward_normal(&self, p: &Vec3) -> Vec3 {
        let c = self.closest(p);
        let v = c.point - p;
        if !c.inside && v.norm() > 1e-9 * self.radius.max(1e-300) {
            v.normalize()
        } else {
            -self.face_normal(c.triangle)
        }
    }

    /// Where the segment `p0 -> p1` (file frame) first meets the mesh grown by `margin`
    /// (file units, `>= 0`): `Some((t, false))` for the entry at `p0 + t (p1 - p0)`,
    /// `Some((0, true))` when `p0` is already inside (or within `margin`), `None` when the
    /// segment stays outside. Margin 0 casts a ray against the triangles; a positive margin
    /// casts a ball of that radius (parry3d's shape cast).
    pub fn segment_hit(&self, p0: &Vec3, p1: &Vec3, margin: Real) -> Option<(Real, bool)> {
        let d = p1 - p0;
        if d.norm_squared() == 0.0 || !p0.iter().chain(d.iter()).all(|x| x.is_finite()) {
            return None;
        }
        // A segment that stays outside the bounding sphere (about the file's origin, grown by
        // the margin) misses: most links, most of the time, at the cost of a dot product.
        let t_near = (-p0.dot(&d) / d.norm_squared()).clamp(0.0, 1.0);
        if (p0 + d * t_near).norm() > self.radius + margin {
            return None;
        }
        let c = self.closest(p0);
        if c.inside || (margin > 0.0 && (c.point - p0).norm() <= margin) {
            return Some((0.0, true));
        }
        let t = if margin > 0.0 {
            use parry3d_f64::math::Pose;
            use parry3d_f64::query::{cast_shapes, ShapeCastOptions};
            use parry3d_f64::shape::Ball;
            let ball = Ball::new(margin);
            let opts = ShapeCastOptions::with_max_time_of_impact(1.0);
            let hit = cast_shapes(
                &Pose::from_translation(to_p(p0)),
                to_p(&d),
                &ball,
                &Pose::IDENTITY,
                PVec::ZERO,
                &self.mesh,
                opts,
            )
            .ok()??;
            hit.time_of_impact
        } else {
            self.mesh.cast_local_ray(&Ray::new(to_p(p0), to_p(&d)), 1.0, false)?
        };
        if !(0.0..=1.0).contains(&t) {
            return None;
        }
        Some(if t <= 0.0 { (0.0, true) } else { (t, false) })
    }

    /// The first point where the ray `origin + s dir` (`s >= 0`, file frame) meets the
    /// surface: `(s, triangle)`.
    pub fn ray_hit(&self, origin: &Vec3, dir: &Vec3) -> Option<(Real, u32)> {
        let ray = Ray::new(to_p(origin), to_p(dir));
        let hit = self.mesh.cast_local_ray_and_get_normal(&ray, Real::MAX, false)?;
        let t = match hit.feature {
            parry3d_f64::shape::FeatureId::Face(f) => f % self.triangle_count().max(1) as u32,
            _ => self.closest(&(origin + dir * hit.time_of_impact)).triangle,
        };
        Some((hit.time_of_impact, t))
    }
}

/// Edges (undirected) not shared by exactly two triangles.
fn open_edges(triangles: &[[u32; 3]]) -> usize {
    let mut count: HashMap<(u32, u32), u32> = HashMap::new();
    for t in triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            *count.entry((a.min(b), a.max(b))).or_insert(0) += 1;
        }
    }
    count.values().filter(|&&n| n != 2).count()
}

/// Where a mesh object's triangles come from.
#[derive(Debug, Clone, PartialEq)]
pub enum MeshSource {
    /// A file: the scene's `file` (CLI: relative to the scene file).
    File(String),
    /// The file's text, inline (the scene's `text`).
    Text(String),
}

/// The mesh of a `"shape": "mesh"` object: its source, its format and, once read, its
/// geometry (a scene read from JSON has the geometry of an inline `text` at once; a `file`
/// is read by [`crate::scene::Scene::load_meshes`]).
#[derive(Clone)]
pub struct MeshObject {
    pub source: MeshSource,
    pub format: MeshFormat,
    geometry: Option<Arc<MeshGeometry>>,
}

impl std::fmt::Debug for MeshObject {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let source = match &self.source {
            MeshSource::File(p) => format!("file {p}"),
            MeshSource::Text(t) => format!("text of {} bytes", t.len()),
        };
        f.debug_struct("MeshObject")
            .field("source", &source)
            .field("format", &self.format)
            .field("geometry", &self.geometry)
            .finish()
    }
}

/// Two mesh objects are equal when they come from the same source in the same format
/// (the geometry follows from them).
impl PartialEq for MeshObject {
    fn eq(&self, other: &Self) -> bool {
        self.format == other.format && self.source == other.source
    }
}

impl MeshObject {
    /// A mesh object whose geometry is not read yet (a file).
    pub fn unloaded(source: MeshSource, format: MeshFormat) -> Self {
        MeshObject { source, format, geometry: None }
    }

    /// A mesh object with its geometry.
    pub fn with_geometry(source: MeshSource, format: MeshFormat, geometry: MeshGeometry) -> Self {
        MeshObject { source, format, geometry: Some(Arc::new(geometry)) }
    }

    /// Reads inline text (`name` for errors).
    pub fn from_text(text: String, format: MeshFormat, name: &str) -> Result<Self> {
        let g = MeshGeometry::from_bytes(text.as_bytes(), format, name)?;
        Ok(Self::with_geometry(MeshSource::Text(text), format, g))
    }

    /// The geometry, once read.
    pub fn geometry(&self) -> Option<&MeshGeometry> {
        self.geometry.as_deref()
    }

    /// A name for messages: the file's path, or `inline`.
    pub fn name(&self) -> &str {
        match &self.source {
            MeshSource::File(p) => p,
            MeshSource::Text(_) => "inline",
        }
    }
}

/// An icosphere: the icosahedron with every triangle split into four `level` times and its
/// vertices pushed onto the sphere of `radius` about the origin (`20 * 4^level`
/// triangles, wound outward). Every vertex is on the sphere; the faces lie inside it, at
/// most `radius (1 - cos(theta))` from it, `theta` the largest angle between a face's
/// centroid direction and its vertices. For tests and benchmarks of mesh objects against
/// the analytic sphere.
pub fn icosphere(radius: Real, level: u32) -> RawMesh {
    let t = (1.0 + 5.0_f64.sqrt()) / 2.0;
    let mut v: Vec<Vec3> = [
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ]
    .iter()
    .map(|p| Vec3::new(p[0], p[1], p[2]).normalize())
    .collect();
    let mut f: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..level.min(8) {
        let mut mid: HashMap<(u32, u32), u32> = HashMap::new();
        let mut next = Vec::with_capacity(f.len() * 4);
        let mut middle = |a: u32, b: u32, v: &mut Vec<Vec3>| {
            *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                v.push(((v[a as usize] + v[b as usize]) / 2.0).normalize());
                (v.len() - 1) as u32
            })
        };
        for [a, b, c] in f {
            let ab = middle(a, b, &mut v);
            let bc = middle(b, c, &mut v);
            let ca = middle(c, a, &mut v);
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        f = next;
    }
    RawMesh { vertices: v.into_iter().map(|p| p * radius).collect(), triangles: f }
}

/// The mesh as OBJ text (`v` lines with every digit of the coordinates, then `f` lines,
/// 1-based): what the page can put inline (`"text"`, `"format": "obj"`) for a mesh read
/// from a binary file, so a share link carries it.
pub fn to_obj(g: &MeshGeometry) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    for v in g.vertices() {
        let _ = writeln!(s, "v {} {} {}", v.x, v.y, v.z);
    }
    for t in g.triangles() {
        let _ = writeln!(s, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    s
}

/// The mesh as binary STL bytes (80-byte header, count, 50 bytes per triangle with its
/// outward normal), with `f32` coordinates. For tests and for saving a mesh.
pub fn to_binary_stl(raw: &RawMesh) -> Vec<u8> {
    let mut out = vec![0u8; 80];
    out[..12].copy_from_slice(b"syngrasp stl");
    out.extend_from_slice(&(raw.triangles.len() as u32).to_le_bytes());
    for t in &raw.triangles {
        let p = t.map(|i| raw.vertices.get(i as usize).copied().unwrap_or_else(Vec3::zeros));
        let n = (p[1] - p[0]).cross(&(p[2] - p[0]));
        let n = if n.norm() > 0.0 { n.normalize() } else { n };
        for v in std::iter::once(n).chain(p) {
            for k in 0..3 {
                out.extend_from_slice(&(v[k] as f32).to_le_bytes());
            }
        }
        out.extend_from_slice(&[0, 0]);
    }
    out
}

/// The mesh as ASCII STL text, each coordinate written as its `f32` value (so the ASCII
/// and binary files of a mesh read to the same numbers).
pub fn to_ascii_stl(raw: &RawMesh, name: &str) -> String {
    use std::fmt::Write;
    let mut s = format!("solid {name}\n");
    for t in &raw.triangles {
        let p = t.map(|i| raw.vertices.get(i as usize).copied().unwrap_or_else(Vec3::zeros));
        let n = (p[1] - p[0]).cross(&(p[2] - p[0]));
        let n = if n.norm() > 0.0 { n.normalize() } else { n };
        let f = |v: &Vec3| format!("{:e} {:e} {:e}", v.x as f32, v.y as f32, v.z as f32);
        let _ = writeln!(s, "  facet normal {}\n    outer loop", f(&n));
        for v in &p {
            let _ = writeln!(s, "      vertex {}", f(v));
        }
        let _ = writeln!(s, "    endloop\n  endfacet");
    }
    let _ = writeln!(s, "endsolid {name}");
    s
}
