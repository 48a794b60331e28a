//! The meshes of the view: each kind of shape is one mesh per colour, the unit mesh
//! (three-d's cylinder, sphere, cone) copied and transformed on the CPU for every
//! instance, and rewritten in place while only the instances move.

use three_d::{
    AxisAlignedBoundingBox, ColorTexture, Context, CpuMesh, DepthTexture, Effect, Geometry, GeometryId, Gm, Indices,
    InnerSpace, Light, Mat3, Mat4, Material, Matrix, Mesh, MetricSpace, Positions, Program, Quat, RenderStates,
    SquareMatrix, Srgba, Vec3,
};

use super::material::{color, material, ShapeMaterial};
use crate::viz::Role;

/// Segments of the unit meshes: around a cylinder, around and along a sphere (three-d's
/// `angle_subdivisions`), around a cone, around and along an ellipsoid.
#[derive(Clone, Copy, PartialEq, Debug)]
pub(super) struct Tessellation {
    cylinder: u32,
    sphere: u32,
    cone: u32,
    ellipsoid: u32,
}

/// The meshes of a frame at rest.
pub(super) const FULL: Tessellation = Tessellation { cylinder: 24, sphere: 20, cone: 32, ellipsoid: 40 };
/// The meshes while the user drags (see [`super::Viewer::set_draft`]): a software rasteriser
/// spends most of a frame on triangles (a ball of `sphere(20)` has 1520, of `sphere(6)`
/// 120), the transparent ones (ellipsoids, ghost hand, cones) most; in a half-size draft
/// these coarse ones are a few pixels per segment.
pub(super) const DRAFT: Tessellation = Tessellation { cylinder: 10, sphere: 6, cone: 10, ellipsoid: 10 };

pub(super) fn v3(p: &crate::math::Vec3) -> Vec3 {
    Vec3::new(p.x as f32, p.y as f32, p.z as f32)
}

/// A rotation taking `x` onto the unit vector `d`.
pub(super) fn x_onto(d: Vec3) -> Mat4 {
    Mat4::from(Quat::from_arc(Vec3::unit_x(), d, Some(Vec3::unit_z())))
}

/// The unit cylinder of three-d runs from x = 0 to 1 with radius 1: stretch it onto a..b.
pub(super) fn stretch(a: Vec3, b: Vec3, r: f32) -> Mat4 {
    let d = b - a;
    let len = d.magnitude();
    Mat4::from_translation(a) * x_onto(d / len) * Mat4::from_nonuniform_scale(len, r, r)
}

/// The unit cone of three-d has its base (radius 1) at x = 0 and its apex at x = 1:
/// a cone of `height` and base `radius` with its apex at `apex`, base toward `-d`.
pub(super) fn cone_to(apex: Vec3, d: Vec3, height: f32, radius: f32) -> Mat4 {
    Mat4::from_translation(apex - d * height) * x_onto(d) * Mat4::from_nonuniform_scale(height, radius, radius)
}

/// Instances of a shape: transformations of the unit mesh and colours.
#[derive(Default)]
pub(super) struct Batch {
    t: Vec<Mat4>,
    c: Vec<Srgba>,
}

impl Batch {
    pub(super) fn push(&mut self, t: Mat4, role: Role) {
        self.t.push(t);
        self.c.push(color(role));
    }
}

/// A unit mesh of three-d (cylinder, sphere, cone) as arrays.
pub(super) struct Unit {
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    indices: Vec<u32>,
}

impl Unit {
    pub(super) fn new(mut mesh: CpuMesh) -> Unit {
        if mesh.normals.is_none() {
            mesh.compute_normals();
        }
        let positions = mesh.positions.to_f32();
        let indices = mesh.indices.to_u32().unwrap_or_else(|| (0..positions.len() as u32).collect());
        Unit { normals: mesh.normals.unwrap_or_default(), positions, indices }
    }

    /// The unit mesh's vertices and normals copied for each of `members` (instance
    /// numbers), transformed.
    pub(super) fn transformed(&self, instances: &Batch, members: &[usize]) -> (Vec<Vec3>, Vec<Vec3>) {
        let nv = self.positions.len();
        let mut positions = Vec::with_capacity(nv * members.len());
        let mut normals = Vec::with_capacity(nv * members.len());
        for &k in members {
            let m = instances.t[k];
            // Normals as three-d's instanced shader transforms them: the inverse transpose.
            let m3 = Mat3::from_cols(m.x.truncate(), m.y.truncate(), m.z.truncate());
            let normal_matrix = m3.invert().map_or(m3, |inv| inv.transpose());
            positions.extend(self.positions.iter().map(|p| (m * p.extend(1.0)).truncate()));
            normals.extend(self.normals.iter().map(|v| (normal_matrix * v).normalize()));
        }
        (positions, normals)
    }

    /// [`Unit::transformed`] as a mesh, with the indices.
    pub(super) fn merged(&self, instances: &Batch, members: &[usize]) -> CpuMesh {
        let nv = self.positions.len();
        let (positions, normals) = self.transformed(instances, members);
        let indices = (0..members.len()).flat_map(|i| self.indices.iter().map(move |&j| j + (i * nv) as u32));
        // 16-bit indices when they fit: half the upload.
        let indices = if positions.len() <= usize::from(u16::MAX) + 1 {
            Indices::U16(indices.map(|j| j as u16).collect())
        } else {
            Indices::U32(indices.collect())
        };
        CpuMesh { positions: Positions::F32(positions), indices, normals: Some(normals), ..Default::default() }
    }
}

/// A mesh of one shape's instances whose vertices are rewritten in place from frame to
/// frame. (three-d's `Mesh::set_positions` compares the new vertices' number with the
/// mesh's index count, so on an indexed mesh it always fails; the partial update checks
/// against the same count, which is larger, but only ever grows the bounding box, and
/// three-d orders transparent objects by its centre. This keeps the box itself.)
pub(super) struct ShapeMesh {
    mesh: Mesh,
    /// The number of vertices (three-d's `Mesh::vertex_count` is the number of indices).
    vertices: usize,
    aabb: AxisAlignedBoundingBox,
}

impl ShapeMesh {
    pub(super) fn new(context: &Context, cpu: &CpuMesh) -> ShapeMesh {
        ShapeMesh { mesh: Mesh::new(context, cpu), vertices: cpu.positions.len(), aabb: cpu.compute_aabb() }
    }

    /// Writes new vertices and normals (as many as the mesh was built with); false when
    /// the counts do not match (nothing written).
    pub(super) fn rewrite(&mut self, positions: &[Vec3], normals: &[Vec3]) -> bool {
        if positions.len() != self.vertices || normals.len() != self.vertices {
            return false;
        }
        if self.mesh.set_positions_partially(0, positions).is_err()
            || self.mesh.set_normals_partially(0, normals).is_err()
        {
            return false;
        }
        self.aabb = AxisAlignedBoundingBox::new_with_positions(positions);
        true
    }
}

impl Geometry for ShapeMesh {
    fn draw(&self, viewer: &dyn three_d::Viewer, program: &Program, render_states: RenderStates) {
        self.mesh.draw(viewer, program, render_states)
    }
    fn vertex_shader_source(&self) -> String {
        self.mesh.vertex_shader_source()
    }
    fn id(&self) -> GeometryId {
        self.mesh.id()
    }
    fn render_with_material(&self, material: &dyn Material, viewer: &dyn three_d::Viewer, lights: &[&dyn Light]) {
        self.mesh.render_with_material(material, viewer, lights)
    }
    fn render_with_effect(
        &self,
        effect: &dyn Effect,
        viewer: &dyn three_d::Viewer,
        lights: &[&dyn Light],
        color_texture: Option<ColorTexture>,
        depth_texture: Option<DepthTexture>,
    ) {
        self.mesh.render_with_effect(effect, viewer, lights, color_texture, depth_texture)
    }
    fn aabb(&self) -> AxisAlignedBoundingBox {
        self.aabb
    }
}

/// One kind of shape: its instances, drawn as one mesh per colour built from them
/// (transparent ones back to front from the camera, as three-d orders instances).
pub(super) struct Shape {
    unit: Unit,
    transparent: bool,
    instances: Batch,
    meshes: Vec<Gm<ShapeMesh, ShapeMaterial>>,
    /// The colour groups (colour, instance numbers in drawing order) `meshes` were built
    /// for; `None`: build them again.
    groups: Option<Vec<(Srgba, Vec<usize>)>>,
    /// The instances moved since the meshes' vertices were written.
    moved: bool,
    /// How many meshes have been built (see [`super::Viewer::mesh_builds`]).
    pub(super) builds: u32,
}

impl Shape {
    pub(super) fn new(unit: Unit, transparent: bool) -> Shape {
        Shape {
            unit,
            transparent,
            instances: Batch::default(),
            meshes: Vec::new(),
            groups: None,
            moved: false,
            builds: 0,
        }
    }

    pub(super) fn set_instances(&mut self, instances: Batch) {
        self.instances = instances;
        self.moved = true;
    }

    pub(super) fn set_unit(&mut self, unit: Unit) {
        self.unit = unit;
        self.groups = None;
    }

    /// Brings the meshes up to date for a camera at `eye`, in draft frames' material or
    /// not (`draft`; the meshes are built again when it changes, with the tessellation).
    /// When the instances' transforms or drawing order changed but the colours come in the
    /// same order, each with as many instances (a slider move, an orbit around transparent
    /// shapes of one colour), the vertices are rewritten into the existing GPU buffers;
    /// otherwise (e.g. an orbit swapping which of two transparent colours is further back)
    /// the meshes are built again.
    pub(super) fn update(&mut self, context: &Context, eye: Vec3, draft: bool) -> &[Gm<ShapeMesh, ShapeMaterial>] {
        let mut order: Vec<usize> = (0..self.instances.t.len()).collect();
        if self.transparent {
            let d: Vec<f32> = self.instances.t.iter().map(|m| m.w.truncate().distance2(eye)).collect();
            order.sort_by(|a, b| d[*b].partial_cmp(&d[*a]).unwrap_or(std::cmp::Ordering::Equal));
        }
        let mut groups: Vec<(Srgba, Vec<usize>)> = Vec::new();
        for &k in &order {
            let c = self.instances.c[k];
            match groups.iter_mut().find(|(g, _)| *g == c) {
                Some((_, members)) => members.push(k),
                None => groups.push((c, vec![k])),
            }
        }
        // The meshes can be kept when each colour has as many members as when they were
        // built: every member is the same unit mesh, so its triangles' indices stay the
        // same, and only the vertices (their transforms, or their drawing order, which
        // changes as the camera turns around transparent shapes) need rewriting.
        let same_layout = self.meshes.len() == groups.len()
            && self.groups.as_ref().is_some_and(|built| {
                built.len() == groups.len()
                    && built.iter().zip(&groups).all(|((c0, m0), (c1, m1))| c0 == c1 && m0.len() == m1.len())
            });
        let mut rewritten = same_layout;
        if let (true, Some(built)) = (same_layout, &self.groups) {
            for ((gm, (_, members)), (_, was)) in self.meshes.iter_mut().zip(&groups).zip(built) {
                if self.moved || was != members {
                    let (positions, normals) = self.unit.transformed(&self.instances, members);
                    // Same counts as when built, so this does not fail; if it did, the
                    // meshes are built again below rather than left with stale vertices.
                    rewritten &= gm.geometry.rewrite(&positions, &normals);
                }
            }
        }
        if !rewritten {
            self.meshes = groups
                .iter()
                .map(|(colour, members)| {
                    let cpu = self.unit.merged(&self.instances, members);
                    Gm::new(ShapeMesh::new(context, &cpu), material(context, *colour, self.transparent, draft))
                })
                .collect();
            self.builds += self.meshes.len() as u32;
        }
        self.groups = Some(groups);
        self.moved = false;
        &self.meshes
    }
}

/// The kinds of shape of a frame: segments, balls, arrow heads (opaque), ghost segments,
/// ghost balls, friction cones, ellipsoids (transparent).
pub(super) const SHAPES: usize = 7;

/// The unit meshes of the shapes with tessellation `t`.
pub(super) fn units(t: Tessellation) -> [Unit; SHAPES] {
    [
        CpuMesh::cylinder(t.cylinder),
        CpuMesh::sphere(t.sphere),
        CpuMesh::cone(t.cone),
        CpuMesh::cylinder(t.cylinder),
        CpuMesh::sphere(t.sphere),
        CpuMesh::cone(t.cone),
        CpuMesh::sphere(t.ellipsoid),
    ]
    .map(Unit::new)
}
