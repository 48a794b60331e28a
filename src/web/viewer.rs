//! The 3-D view: turns [`viz::Geometry`] into three-d cylinders, spheres and cones (and
//! the object's mesh) and draws them on the page's WebGL2 canvas. The camera is a
//! [`viz::OrbitView`]; picking a link casts its ray against [`viz::link_lines`].
//!
//! Each kind of shape is one mesh: the unit mesh copied and transformed on the CPU for
//! every instance, so a frame is a handful of draw calls. (Instanced draws cost a software
//! rasteriser such as SwiftShader a draw per instance, and three-d's instanced vertex
//! shader inverts a 4x4 matrix per vertex.)

use std::sync::Arc;

use three_d::{
    AmbientLight, Camera, ClearState, ColorTexture, Context, CopyEffect, CpuMaterial, CpuMesh, DepthTexture2D,
    DirectionalLight, Gm, Indices, InnerSpace, Interpolation, Light, Mat3, Mat4, Matrix, Mesh, MetricSpace, Object,
    PhysicalMaterial, Positions, Quat, Rad, RenderTarget, ScissorBox, SquareMatrix, Srgba, Texture2D, Vec3, Vec4,
    Viewport, Wrapping, WriteMask,
};
use three_d::{
    AxisAlignedBoundingBox, Blend, ColorMapping, DepthTexture, Effect, EffectMaterialId, Geometry, GeometryId, LightId,
    Material, MaterialType, Program, RenderStates, ToneMapping,
};
use wasm_bindgen::{prelude::*, JsCast};

use super::Session;
use crate::scene::Solid;
use crate::viz::{self, Layers, OrbitView, Role};

/// Background of the canvas (sRGB, 0..1).
const BACKGROUND: [f32; 3] = [0.965, 0.968, 0.976];
/// Orbit speed, radians per pixel of drag.
const ORBIT_PER_PIXEL: f64 = 0.01;
/// A click picks a link whose drawn cylinder passes within this many radii of the ray.
const PICK_TOLERANCE: f64 = 2.5;

/// Segments of the unit meshes: around a cylinder, around and along a sphere (three-d's
/// `angle_subdivisions`), around a cone, around and along an ellipsoid.
#[derive(Clone, Copy, PartialEq, Debug)]
struct Tessellation {
    cylinder: u32,
    sphere: u32,
    cone: u32,
    ellipsoid: u32,
}

/// The meshes of a frame at rest.
const FULL: Tessellation = Tessellation { cylinder: 24, sphere: 20, cone: 32, ellipsoid: 40 };
/// The meshes while the user drags (see [`Viewer::set_draft`]): a software rasteriser
/// spends most of a frame on triangles (a ball of `sphere(20)` has 1520, of `sphere(6)`
/// 120), the transparent ones (ellipsoids, ghost hand, cones) most; in a half-size draft
/// these coarse ones are a few pixels per segment.
const DRAFT: Tessellation = Tessellation { cylinder: 10, sphere: 6, cone: 10, ellipsoid: 10 };

/// The colour of each role (sRGB), its opacity, and the words the legend uses for it.
fn style(role: Role) -> ([u8; 3], u8, &'static str) {
    match role {
        Role::Link => ([0x8c, 0xa0, 0xb8], 255, "link"),
        Role::Joint => ([0x2f, 0x3e, 0x50], 255, "joint"),
        Role::Fingertip => ([0xe8, 0x7d, 0x1e], 255, "fingertip"),
        Role::Contact => ([0xd6, 0x27, 0x28], 255, "contact point"),
        Role::Normal => ([0x2c, 0xa0, 0x2c], 255, "contact normal"),
        Role::Force => ([0x94, 0x67, 0xbd], 255, "contact force (best internal forces)"),
        Role::Object => ([0x7f, 0xb3, 0xd5], 110, "object"),
        Role::KinematicEllipsoid => ([0x17, 0xbe, 0xcf], 95, "kinematic manipulability ellipsoid"),
        Role::ForceEllipsoid => ([0xbc, 0xbd, 0x22], 95, "force manipulability ellipsoid"),
        Role::FrictionCone => ([0xe3, 0x77, 0xc2], 70, "friction cone"),
        Role::FrameX => ([0xe4, 0x1a, 0x1c], 255, "frame x"),
        Role::FrameY => ([0x4d, 0xaf, 0x4a], 255, "frame y"),
        Role::FrameZ => ([0x37, 0x7e, 0xb8], 255, "frame z"),
        Role::Ghost => ([0x9a, 0xa5, 0xb1], 90, "reference posture (synergy preview)"),
    }
}

fn color(role: Role) -> Srgba {
    let ([r, g, b], a, _) = style(role);
    Srgba::new(r, g, b, a)
}

fn v3(p: &crate::math::Vec3) -> Vec3 {
    Vec3::new(p.x as f32, p.y as f32, p.z as f32)
}

/// A rotation taking `x` onto the unit vector `d`.
fn x_onto(d: Vec3) -> Mat4 {
    Mat4::from(Quat::from_arc(Vec3::unit_x(), d, Some(Vec3::unit_z())))
}

/// The unit cylinder of three-d runs from x = 0 to 1 with radius 1: stretch it onto a..b.
fn stretch(a: Vec3, b: Vec3, r: f32) -> Mat4 {
    let d = b - a;
    let len = d.magnitude();
    Mat4::from_translation(a) * x_onto(d / len) * Mat4::from_nonuniform_scale(len, r, r)
}

/// The unit cone of three-d has its base (radius 1) at x = 0 and its apex at x = 1:
/// a cone of `height` and base `radius` with its apex at `apex`, base toward `-d`.
fn cone_to(apex: Vec3, d: Vec3, height: f32, radius: f32) -> Mat4 {
    Mat4::from_translation(apex - d * height) * x_onto(d) * Mat4::from_nonuniform_scale(height, radius, radius)
}

/// Instances of a shape: transformations of the unit mesh and colours.
#[derive(Default)]
struct Batch {
    t: Vec<Mat4>,
    c: Vec<Srgba>,
}

impl Batch {
    fn push(&mut self, t: Mat4, role: Role) {
        self.t.push(t);
        self.c.push(color(role));
    }
}

/// A unit mesh of three-d (cylinder, sphere, cone) as arrays.
struct Unit {
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    indices: Vec<u32>,
}

impl Unit {
    fn new(mut mesh: CpuMesh) -> Unit {
        if mesh.normals.is_none() {
            mesh.compute_normals();
        }
        let positions = mesh.positions.to_f32();
        let indices = mesh.indices.to_u32().unwrap_or_else(|| (0..positions.len() as u32).collect());
        Unit { normals: mesh.normals.unwrap_or_default(), positions, indices }
    }
}

/// The material of the shapes of one colour: three-d's default lit material with the
/// colour as albedo, or for draft frames ([`Viewer::set_draft`]) the same colour under
/// the same lights, diffuse only ([`DraftMaterial`]).
fn material(context: &Context, colour: Srgba, transparent: bool, draft: bool) -> ShapeMaterial {
    let cpu = CpuMaterial { albedo: colour, roughness: 0.55, metallic: 0.0, ..Default::default() };
    if draft {
        return ShapeMaterial::Draft(DraftMaterial { albedo: colour, transparent });
    }
    ShapeMaterial::Full(Box::new(if transparent {
        PhysicalMaterial::new_transparent(context, &cpu)
    } else {
        PhysicalMaterial::new_opaque(context, &cpu)
    }))
}

/// The material of a mesh in a full or a draft frame.
#[derive(Clone)]
enum ShapeMaterial {
    Full(Box<PhysicalMaterial>),
    Draft(DraftMaterial),
}

impl ShapeMaterial {
    fn inner(&self) -> &dyn Material {
        match self {
            ShapeMaterial::Full(m) => m.as_ref(),
            ShapeMaterial::Draft(m) => m,
        }
    }
}

impl Material for ShapeMaterial {
    fn fragment_shader_source(&self, lights: &[&dyn Light]) -> String {
        self.inner().fragment_shader_source(lights)
    }
    fn id(&self) -> EffectMaterialId {
        self.inner().id()
    }
    fn use_uniforms(&self, program: &Program, viewer: &dyn three_d::Viewer, lights: &[&dyn Light]) {
        self.inner().use_uniforms(program, viewer, lights)
    }
    fn render_states(&self) -> RenderStates {
        self.inner().render_states()
    }
    fn material_type(&self) -> MaterialType {
        self.inner().material_type()
    }
}

/// The material of draft frames: the diffuse part of three-d's lit material under the
/// same ambient and directional lights (no specular highlight), then the same tone and
/// colour mapping. A software rasteriser (SwiftShader, the headless browser's) spends
/// most of a frame in the fragment shader, and three-d's physically based one evaluates
/// a Cook-Torrance specular term per light and pixel.
#[derive(Clone)]
struct DraftMaterial {
    albedo: Srgba,
    transparent: bool,
}

/// Diffuse share of three-d's lit material for a dielectric (`1 - F`, with F0 = 0.04 at
/// normal incidence and the roughness used here), over pi as in its shader.
const DRAFT_DIFFUSE: f32 = 0.96 / std::f32::consts::PI;

impl DraftMaterial {
    /// The lights the shader reads (ambient and shadowless directional ones: the ids
    /// without their feature bit), with their index among `lights` (three-d names a
    /// light's uniforms after it) and whether it is the ambient one.
    fn used_lights(lights: &[&dyn Light]) -> Vec<(usize, bool)> {
        lights
            .iter()
            .enumerate()
            .filter_map(|(i, l)| {
                let id = l.id();
                if id == LightId::AmbientLightBase {
                    Some((i, true))
                } else if id == LightId::DirectionalLightBase {
                    Some((i, false))
                } else {
                    None
                }
            })
            .collect()
    }
}

impl Material for DraftMaterial {
    fn fragment_shader_source(&self, lights: &[&dyn Light]) -> String {
        let mut uniforms = String::new();
        let mut light = String::from("vec3(0.0)");
        for (i, ambient) in Self::used_lights(lights) {
            if ambient {
                uniforms.push_str("uniform vec3 ambientColor;\n");
                light.push_str(" + ambientColor");
            } else {
                uniforms.push_str(&format!("uniform vec3 color{i};\nuniform vec3 direction{i};\n"));
                light.push_str(&format!(" + {DRAFT_DIFFUSE:?} * color{i} * max(0.001, dot(n, -direction{i}))"));
            }
        }
        format!(
            "{uniforms}uniform vec4 albedo;\nin vec3 nor;\nin vec4 col;\nlayout (location = 0) out vec4 outColor;\n{}{}\n\
             void main() {{\n\
             vec3 n = normalize(gl_FrontFacing ? nor : -nor);\n\
             vec4 surface = albedo * col;\n\
             outColor = vec4(color_mapping(tone_mapping(surface.rgb * ({light}))), surface.a);\n\
             }}\n",
            ToneMapping::fragment_shader_source(),
            ColorMapping::fragment_shader_source(),
        )
    }

    fn id(&self) -> EffectMaterialId {
        // In the range three-d leaves to other crates' materials (below 0x5000).
        EffectMaterialId(0x0d00)
    }

    fn use_uniforms(&self, program: &Program, viewer: &dyn three_d::Viewer, lights: &[&dyn Light]) {
        viewer.tone_mapping().use_uniforms(program);
        viewer.color_mapping().use_uniforms(program);
        program.use_uniform("albedo", self.albedo.to_linear_srgb());
        for (i, _) in Self::used_lights(lights) {
            lights[i].use_uniforms(program, i as u32);
        }
    }

    fn render_states(&self) -> RenderStates {
        if self.transparent {
            RenderStates { write_mask: WriteMask::COLOR, blend: Blend::TRANSPARENCY, ..Default::default() }
        } else {
            RenderStates::default()
        }
    }

    fn material_type(&self) -> MaterialType {
        if self.transparent {
            MaterialType::Transparent
        } else {
            MaterialType::Opaque
        }
    }
}

/// A mesh of one shape's instances whose vertices are rewritten in place from frame to
/// frame. (three-d's `Mesh::set_positions` compares the new vertices' number with the
/// mesh's index count, so on an indexed mesh it always fails; the partial update checks
/// against the same count, which is larger, but only ever grows the bounding box, and
/// three-d orders transparent objects by its centre. This keeps the box itself.)
struct ShapeMesh {
    mesh: Mesh,
    /// The number of vertices (three-d's `Mesh::vertex_count` is the number of indices).
    vertices: usize,
    aabb: AxisAlignedBoundingBox,
}

impl ShapeMesh {
    fn new(context: &Context, cpu: &CpuMesh) -> ShapeMesh {
        ShapeMesh { mesh: Mesh::new(context, cpu), vertices: cpu.positions.len(), aabb: cpu.compute_aabb() }
    }

    /// Writes new vertices and normals (as many as the mesh was built with); false when
    /// the counts do not match (nothing written).
    fn rewrite(&mut self, positions: &[Vec3], normals: &[Vec3]) -> bool {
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
struct Shape {
    unit: Unit,
    transparent: bool,
    instances: Batch,
    meshes: Vec<Gm<ShapeMesh, ShapeMaterial>>,
    /// The colour groups (colour, instance numbers in drawing order) `meshes` were built
    /// for; `None`: build them again.
    groups: Option<Vec<(Srgba, Vec<usize>)>>,
    /// The instances moved since the meshes' vertices were written.
    moved: bool,
    /// How many meshes have been built (see [`Viewer::mesh_builds`]).
    builds: u32,
}

impl Shape {
    fn new(unit: Unit, transparent: bool) -> Shape {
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

    fn set_instances(&mut self, instances: Batch) {
        self.instances = instances;
        self.moved = true;
    }

    fn set_unit(&mut self, unit: Unit) {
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
    fn update(&mut self, context: &Context, eye: Vec3, draft: bool) -> &[Gm<ShapeMesh, ShapeMaterial>] {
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

impl Unit {
    /// The unit mesh's vertices and normals copied for each of `members` (instance
    /// numbers), transformed.
    fn transformed(&self, instances: &Batch, members: &[usize]) -> (Vec<Vec3>, Vec<Vec3>) {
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
    fn merged(&self, instances: &Batch, members: &[usize]) -> CpuMesh {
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

/// Significant digits for the legend.
fn sig(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let d = (3 - 1 - x.abs().log10().floor() as i32).max(0) as usize;
    format!("{x:.d$}")
}

/// The kinds of shape of a frame: segments, balls, arrow heads (opaque), ghost segments,
/// ghost balls, friction cones, ellipsoids (transparent).
const SHAPES: usize = 7;

/// The unit meshes of the shapes with tessellation `t`.
fn units(t: Tessellation) -> [Unit; SHAPES] {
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

/// The fraction of the drawing buffer's width and height a draft frame is drawn at,
/// unless the page sets another (see [`Viewer::set_draft_scale`]).
const DRAFT_SCALE: f64 = 0.5;

/// Where a draft frame is drawn before it is stretched over the drawing buffer: colour
/// (sampled linearly when stretched) and depth, at the draft resolution. Kept from one
/// draft to the next (made again only when the size changes).
struct Offscreen {
    color: Texture2D,
    depth: DepthTexture2D,
}

impl Offscreen {
    fn new(context: &Context, width: u32, height: u32) -> Offscreen {
        let (linear, clamp) = (Interpolation::Linear, Wrapping::ClampToEdge);
        Offscreen {
            color: Texture2D::new_empty::<[u8; 4]>(context, width, height, linear, linear, None, clamp, clamp),
            depth: DepthTexture2D::new::<f32>(context, width, height, clamp, clamp),
        }
    }

    fn size(&self) -> (u32, u32) {
        (self.color.width(), self.color.height())
    }
}

/// Stretches the colour of `framebuffer` (`from` pixels) over the drawing buffer (`to`
/// pixels), filtered linearly, and deletes the framebuffer. The drawing buffer must not be
/// multisampled.
fn blit_to_screen(context: &Context, framebuffer: three_d::context::Framebuffer, from: (u32, u32), to: (u32, u32)) {
    use three_d::context::{HasContext, COLOR_BUFFER_BIT, DRAW_FRAMEBUFFER, FRAMEBUFFER, LINEAR, READ_FRAMEBUFFER};
    // A blit is clipped by the scissor box, which three-d left at the draft's size.
    context.set_scissor(ScissorBox::new_at_origo(to.0, to.1));
    let [fw, fh, tw, th] = [from.0, from.1, to.0, to.1].map(|n| i32::try_from(n).unwrap_or(i32::MAX));
    // SAFETY: glow marks every GL call unsafe; on WebGL2 the browser validates each one.
    // `framebuffer` is live: three-d made it for this frame and handed it over.
    unsafe {
        context.bind_framebuffer(READ_FRAMEBUFFER, Some(framebuffer));
        context.bind_framebuffer(DRAW_FRAMEBUFFER, None);
        context.blit_framebuffer(0, 0, fw, fh, 0, 0, tw, th, COLOR_BUFFER_BIT, LINEAR);
        context.bind_framebuffer(FRAMEBUFFER, None);
    }
    delete_framebuffer(context, framebuffer);
}

fn delete_framebuffer(context: &Context, framebuffer: three_d::context::Framebuffer) {
    use three_d::context::HasContext;
    // SAFETY: as in `blit_to_screen`; the framebuffer is not used after this.
    unsafe { context.delete_framebuffer(framebuffer) }
}

/// A 3-D view of a scene on a canvas. JavaScript owns the event loop: it calls
/// [`Viewer::render`] after a change (scene, camera, canvas size).
#[wasm_bindgen]
pub struct Viewer {
    /// The page's WebGL2 context (to tell when the browser has lost it) and three-d's on it.
    webgl: web_sys::WebGl2RenderingContext,
    context: Context,
    /// The shapes (see [`SHAPES`]), tessellated as `tessellation`.
    shapes: [Shape; SHAPES],
    tessellation: Tessellation,
    object: Option<(Solid, Gm<Mesh, ShapeMaterial>)>,
    show_object: bool,
    ambient: AmbientLight,
    key: DirectionalLight,
    fill: DirectionalLight,
    /// The current camera and the home view of the current scene (`None` before a scene).
    view: Option<OrbitView>,
    home: Option<OrbitView>,
    /// Legend: roles present in the current geometry, in drawing order, with details.
    legend: Vec<(Role, Option<String>)>,
    /// Size of the last rendered frame (pan drags, picking).
    width: u32,
    height: u32,
    layers: Layers,
    /// The links as drawn, for picking.
    lines: Vec<viz::LinkLine>,
    /// Draft frames are drawn at this fraction of the drawing buffer's size (1: at full size).
    draft_scale: f64,
    /// Whether the drawing buffer was asked to be multisampled.
    antialias: bool,
    /// Draft frames go into the corner of the drawing buffer (see [`Viewer::set_draft_in_place`]).
    draft_in_place: bool,
    offscreen: Option<Offscreen>,
    /// The resolution the last frame was drawn at (smaller than the drawing buffer for a draft).
    drawn: (u32, u32),
}

#[wasm_bindgen]
impl Viewer {
    /// Creates a viewer on `canvas`, with an antialiased WebGL2 context. Fails when WebGL2
    /// is not available. The context does not preserve its drawing buffer (that would cost
    /// a copy of every frame): read the canvas back, or export it, in the same task as a
    /// [`Viewer::render`].
    #[wasm_bindgen(constructor)]
    pub fn new(canvas: web_sys::HtmlCanvasElement) -> Result<Viewer, JsError> {
        Viewer::with_antialias(canvas, true)
    }

    /// [`Viewer::new`] choosing multisample antialiasing (the page turns it off on a
    /// software renderer such as SwiftShader, where it doubles the cost of a frame).
    pub fn with_antialias(canvas: web_sys::HtmlCanvasElement, antialias: bool) -> Result<Viewer, JsError> {
        let options = js_sys::Object::new();
        js_sys::Reflect::set(&options, &"preserveDrawingBuffer".into(), &false.into())
            .map_err(|_| JsError::new("cannot set the WebGL2 context options"))?;
        js_sys::Reflect::set(&options, &"antialias".into(), &antialias.into())
            .map_err(|_| JsError::new("cannot set the WebGL2 context options"))?;
        let gl = canvas
            .get_context_with_context_options("webgl2", &options)
            .ok()
            .flatten()
            .and_then(|c| c.dyn_into::<web_sys::WebGl2RenderingContext>().ok())
            .ok_or_else(|| JsError::new("WebGL2 is not available in this browser"))?;
        let webgl = gl.clone();
        // three-d takes the GL context in an `Arc`; on the web it never leaves this thread.
        #[allow(clippy::arc_with_non_send_sync)]
        let gl = Arc::new(three_d::context::Context::from_webgl2_context(gl));
        let context = Context::from_gl_context(gl)
            .map_err(|e| JsError::new(&format!("cannot start three-d on this WebGL2 context: {e}")))?;
        let mut k = 0;
        let shapes = units(FULL).map(|unit| {
            k += 1;
            Shape::new(unit, k > 3)
        });
        Ok(Viewer {
            webgl,
            shapes,
            tessellation: FULL,
            object: None,
            show_object: false,
            ambient: AmbientLight::new(&context, 0.45, Srgba::WHITE),
            key: DirectionalLight::new(&context, 1.6, Srgba::WHITE, Vec3::new(0.0, 0.0, -1.0)),
            fill: DirectionalLight::new(&context, 0.5, Srgba::WHITE, Vec3::new(0.0, 0.0, -1.0)),
            context,
            view: None,
            home: None,
            legend: Vec::new(),
            width: 1,
            height: 1,
            layers: Layers::default(),
            lines: Vec::new(),
            draft_scale: DRAFT_SCALE,
            antialias,
            draft_in_place: false,
            offscreen: None,
            drawn: (1, 1),
        })
    }

    /// Shows a scene (JSON text), analysing it: the hand, contacts and analysis layers.
    /// The camera moves to the scene's home view, unless `keep_view` and there is a view
    /// already. On an error the viewer keeps the previous scene. (The page uses
    /// [`Viewer::show`] with its [`Session`], which has the analysis already.)
    pub fn set_scene(&mut self, scene_json: &str, keep_view: bool) -> Result<(), JsError> {
        let session = Session::new(scene_json)?;
        self.show(&session, keep_view);
        Ok(())
    }

    /// Shows the session's scene and analysis (no analysis here): links, joints,
    /// fingertips, contacts, the object, and the layers that are on (normals, forces,
    /// friction cones, manipulability ellipsoids at the object centre, frames, the ghost
    /// hand of the synergies' reference posture). Camera as [`Viewer::set_scene`].
    pub fn show(&mut self, session: &Session, keep_view: bool) {
        let g = &session.report.grasp;
        let geo = viz::scene_geometry(g, &session.drawing(), &self.layers);
        let [mut seg, mut ball, mut head, mut gseg, mut gball, mut cone, mut ell] =
            std::array::from_fn(|_| Batch::default());
        for s in geo.segments.iter().filter(|s| (s.b - s.a).norm() > 1e-12) {
            let t = stretch(v3(&s.a), v3(&s.b), s.radius as f32);
            if s.role == Role::Ghost {
                gseg.push(t, s.role);
            } else {
                seg.push(t, s.role);
            }
        }
        for b in &geo.balls {
            let t = Mat4::from_translation(v3(&b.center)) * Mat4::from_scale(b.radius as f32);
            if b.role == Role::Ghost {
                gball.push(t, b.role);
            } else {
                ball.push(t, b.role);
            }
        }
        for a in &geo.arrows {
            let (tail, tip) = (v3(&a.tail), v3(&a.head));
            let len = (tip - tail).magnitude();
            if len <= 1e-9 {
                continue;
            }
            let d = (tip - tail) / len;
            let r = a.radius as f32;
            let head_len = (0.3 * len).min(7.0 * r);
            if len - head_len > 1e-6 {
                seg.push(stretch(tail, tip - d * head_len, r), a.role);
            }
            head.push(cone_to(tip, d, head_len, 2.4 * r), a.role);
        }
        for c in &geo.cones {
            // Apex at the contact, opening along the inward normal: three-d's cone points
            // its apex along x, so aim it back at the contact from the base.
            let n = v3(&c.axis).normalize();
            cone.push(cone_to(v3(&c.apex), -n, c.height as f32, c.base_radius() as f32), c.role);
        }
        for e in &geo.ellipsoids {
            let a = &e.axes;
            let col = |k: usize| {
                let r = e.radii[k] as f32;
                Vec4::new(a[(0, k)] as f32 * r, a[(1, k)] as f32 * r, a[(2, k)] as f32 * r, 0.0)
            };
            let m = Mat4::from_cols(col(0), col(1), col(2), Vec4::new(0.0, 0.0, 0.0, 1.0));
            ell.push(Mat4::from_translation(v3(&e.center)) * m, e.role);
        }
        for (shape, batch) in self.shapes.iter_mut().zip([seg, ball, head, gseg, gball, cone, ell]) {
            shape.set_instances(batch);
        }
        self.show_object = geo.mesh.is_some();
        if let (Some(mesh), Some(solid)) = (&geo.mesh, &g.solid) {
            if self.object.as_ref().is_none_or(|(s, _)| s != solid) {
                let cpu = CpuMesh {
                    positions: Positions::F32(mesh.positions.iter().map(v3).collect()),
                    indices: Indices::U32(mesh.triangles.iter().flatten().copied().collect()),
                    normals: Some(mesh.normals.iter().map(v3).collect()),
                    colors: Some(vec![color(Role::Object); mesh.positions.len()]),
                    ..Default::default()
                };
                let m = material(&self.context, Srgba::WHITE, true, self.is_draft());
                self.object = Some((solid.clone(), Gm::new(Mesh::new(&self.context, &cpu), m)));
            }
        }
        self.legend = geo
            .roles()
            .into_iter()
            .map(|role| {
                let detail = geo.ellipsoids.iter().find(|e| e.role == role).map(|e| {
                    let unit = if role == Role::KinematicEllipsoid { "mm" } else { "N" };
                    format!(
                        "semi-axes {} × {} × {} {unit}, drawn ×{}",
                        sig(e.semi_axes[0]),
                        sig(e.semi_axes[1]),
                        sig(e.semi_axes[2]),
                        sig(e.scale)
                    )
                });
                (role, detail)
            })
            .collect();
        self.lines = viz::link_lines(g);
        // Home: the hand and its contacts, and the object when it is drawn.
        let hand = viz::hand_geometry(g);
        self.home = hand.bounds().map(|(mut lo, mut hi)| {
            if let Some(s) = g.solid.as_ref().filter(|_| self.show_object) {
                let e = crate::math::Vec3::repeat(s.radius());
                lo = lo.inf(&(s.center - e));
                hi = hi.sup(&(s.center + e));
            }
            let margin = hand.balls.iter().map(|b| b.radius).fold(0.0, f64::max);
            OrbitView::framing(lo, hi, margin)
        });
        if !keep_view || self.view.is_none() {
            self.view = self.home;
        }
    }

    /// Turns a layer on or off (a name of `interaction::layers::LAYERS`: `object`,
    /// `normals`, `forces`, `cones`, `kinematic_ellipsoid`, `force_ellipsoid`, `ghost`,
    /// `frames`). Takes effect at the next [`Viewer::show`].
    pub fn set_layer(&mut self, name: &str, on: bool) -> Result<(), JsError> {
        crate::interaction::layers::set(&mut self.layers, name, on).map_err(|e| JsError::new(&e.to_string()))
    }

    /// The layers as JSON `{"object": true, "normals": true, ...}`.
    pub fn layers_json(&self) -> String {
        crate::interaction::layers::to_json(&self.layers).to_string()
    }

    /// The link under pixel `(x, y)` of the last frame (drawing-buffer pixels from the
    /// top-left), as JSON `{"finger", "link", "alpha", "point"}`, or `"null"`.
    pub fn pick(&self, x: f64, y: f64) -> String {
        let Some(view) = self.view else { return "null".into() };
        let (o, d) = view.ray(x, y, f64::from(self.width), f64::from(self.height));
        match viz::pick_link(&self.lines, &o, &d, PICK_TOLERANCE) {
            Some(p) => serde_json::json!({
                "finger": p.id.finger, "link": p.id.link, "alpha": p.alpha,
                "point": crate::json::vec3_to_json(&p.point),
            })
            .to_string(),
            None => "null".into(),
        }
    }

    /// Where a world point `(x, y, z)` appears in the last frame, as JSON `[px, py]`
    /// (drawing-buffer pixels from the top-left), or `"null"` behind the camera.
    pub fn project(&self, x: f64, y: f64, z: f64) -> String {
        let p = crate::math::Vec3::new(x, y, z);
        match self.view.and_then(|v| v.project(&p, f64::from(self.width), f64::from(self.height))) {
            Some((px, py)) => serde_json::json!([px, py]).to_string(),
            None => "null".into(),
        }
    }

    /// Draws a frame on a `width` x `height` pixel drawing buffer (the canvas's `width`
    /// and `height` attributes). A draft frame (see [`Viewer::set_draft`]) is drawn at the
    /// draft scale (see [`Viewer::set_draft_scale`]), either into the lower-left corner of
    /// the drawing buffer, which the page then shows stretched over the canvas (see
    /// [`Viewer::set_draft_in_place`]), or into an offscreen target that is stretched over
    /// the drawing buffer. Either way the drawing buffer keeps its size: resizing it makes
    /// the browser wait for the GPU. With `full_size` this one frame covers the whole
    /// drawing buffer even while drafting (with the meshes of the moment: the page uses it
    /// to export the view). Draws nothing while the browser has lost the WebGL context (three-d
    /// would fail to make the GPU objects a frame may need).
    pub fn render(&mut self, width: u32, height: u32, full_size: bool) {
        let (width, height) = (width.max(1), height.max(1));
        // Set even when nothing is drawn, so that the page does not keep a draft's crop.
        self.drawn = (width, height);
        if self.webgl.is_context_lost() {
            return;
        }
        self.width = width;
        self.height = height;
        let screen = RenderTarget::screen(&self.context, width, height);
        let [r, g, b] = BACKGROUND;
        let background = ClearState::color_and_depth(r, g, b, 1.0, 1.0);
        let Some(mut camera) = self.camera(width, height) else {
            screen.clear(background);
            return;
        };
        let scaled = |n: u32| ((f64::from(n) * self.draft_scale).round() as u32).clamp(1, n);
        let draft = (scaled(width), scaled(height));
        if full_size || !self.is_draft() || draft == (width, height) {
            screen.clear(background);
            self.draw(&screen, &camera);
            return;
        }
        self.drawn = draft;
        camera.set_viewport(Viewport::new_at_origo(draft.0, draft.1));
        if self.draft_in_place {
            screen.clear_partially(ScissorBox::new_at_origo(draft.0, draft.1), background);
            self.draw(&screen, &camera);
            return;
        }
        let offscreen = match self.offscreen.take() {
            Some(o) if o.size() == draft => o,
            _ => Offscreen::new(&self.context, draft.0, draft.1),
        };
        let framebuffer = {
            let target = RenderTarget::new(offscreen.color.as_color_target(None), offscreen.depth.as_depth_target());
            target.clear(background);
            self.draw(&target, &camera);
            target.into_framebuffer()
        };
        match framebuffer.filter(|_| !self.antialias) {
            Some(framebuffer) => blit_to_screen(&self.context, framebuffer, draft, (width, height)),
            None => {
                // A multisampled drawing buffer cannot be blitted into: draw the draft as
                // a textured quad instead.
                if let Some(framebuffer) = framebuffer {
                    delete_framebuffer(&self.context, framebuffer);
                }
                camera.set_viewport(Viewport::new_at_origo(width, height));
                let copy = CopyEffect { write_mask: WriteMask::COLOR, ..Default::default() };
                screen.apply_screen_effect(&copy, &camera, &[], Some(ColorTexture::Single(&offscreen.color)), None);
            }
        }
        self.offscreen = Some(offscreen);
    }

    /// Where draft frames go. `true`: into the lower-left corner of the drawing buffer
    /// ([`Viewer::drawn_width`] by [`Viewer::drawn_height`] pixels), nothing else drawn;
    /// the page shows that corner stretched over the canvas (CSS `object-view-box`), which
    /// costs the GPU nothing.
    /// `false` (the default): drawn offscreen and stretched over the whole drawing buffer
    /// (a blit, or a textured quad with antialiasing), so the canvas always holds the whole
    /// picture; a software rasteriser pays several milliseconds for the stretch.
    pub fn set_draft_in_place(&mut self, on: bool) {
        self.draft_in_place = on;
        if on {
            self.offscreen = None;
        }
    }

    /// The width the last frame was drawn at (pixels): the drawing buffer's, or the draft
    /// scale of it for a draft frame.
    pub fn drawn_width(&self) -> u32 {
        self.drawn.0
    }

    /// The height the last frame was drawn at (see [`Viewer::drawn_width`]).
    pub fn drawn_height(&self) -> u32 {
        self.drawn.1
    }

    /// Draft frames are drawn at `scale` (0 < scale <= 1) of the drawing buffer's width
    /// and height, and shown stretched over it (default 0.5; 1 draws them at full size).
    /// Other values are ignored.
    pub fn set_draft_scale(&mut self, scale: f64) {
        if scale > 0.0 && scale <= 1.0 {
            self.draft_scale = scale;
        }
    }

    /// Draft frames while the user drags a slider or the camera: the spheres, cylinders,
    /// cones and ellipsoids get fewer segments (the page also renders them into a smaller
    /// drawing buffer). `false` goes back to the full meshes; the next
    /// [`Viewer::render`] draws with them.
    pub fn set_draft(&mut self, on: bool) {
        let t = if on { DRAFT } else { FULL };
        if t != self.tessellation {
            for (shape, unit) in self.shapes.iter_mut().zip(units(t)) {
                shape.set_unit(unit);
            }
            self.tessellation = t;
            if let Some((_, gm)) = &mut self.object {
                gm.material = material(&self.context, Srgba::WHITE, true, on);
            }
        }
    }

    /// How many GPU meshes of the hand's shapes the viewer has built so far. For tests
    /// and measurements: a slider move or an orbit rewrites the vertices of the meshes it
    /// has; only a change of the shapes' colours or counts, or of the tessellation, builds
    /// new ones.
    pub fn mesh_builds(&self) -> u32 {
        self.shapes.iter().map(|s| s.builds).sum()
    }

    /// Whether frames are drafts (see [`Viewer::set_draft`]).
    pub fn is_draft(&self) -> bool {
        self.tessellation == DRAFT
    }

    /// Orbits the camera after a drag of `dx`, `dy` pixels (`dy` down the screen).
    pub fn orbit(&mut self, dx: f64, dy: f64) {
        if let Some(v) = &mut self.view {
            v.orbit(-dx * ORBIT_PER_PIXEL, dy * ORBIT_PER_PIXEL);
        }
    }

    /// Multiplies the camera distance by `factor` (< 1 zooms in).
    pub fn zoom(&mut self, factor: f64) {
        if let Some(v) = &mut self.view {
            v.zoom(factor);
        }
    }

    /// Pans the camera so that the scene follows a drag of `dx`, `dy` pixels.
    pub fn pan(&mut self, dx: f64, dy: f64) {
        let height = f64::from(self.height);
        if let Some(v) = &mut self.view {
            v.pan(dx, dy, height);
        }
    }

    /// Back to the home view of the current scene.
    pub fn reset_view(&mut self) {
        self.view = self.home;
    }

    /// The legend of the current scene as JSON text:
    /// `[{"role": "Fingertip", "label": "fingertip", "color": "#e87d1e", "detail": null}, ...]`
    /// (`detail`: the true semi-axes of an ellipsoid and its drawing scale).
    pub fn legend(&self) -> String {
        let entries: Vec<serde_json::Value> = self
            .legend
            .iter()
            .map(|(role, detail)| {
                let ([r, g, b], _, label) = style(*role);
                serde_json::json!({
                    "role": format!("{role:?}"), "label": label,
                    "color": format!("#{r:02x}{g:02x}{b:02x}"), "detail": detail,
                })
            })
            .collect();
        serde_json::Value::Array(entries).to_string()
    }

    /// Releases the GPU resources now (instead of when JavaScript's garbage collector
    /// finalises the handle).
    pub fn destroy(self) {}
}

impl Viewer {
    /// The camera of the current view for a `width` x `height` frame (`None` before a
    /// scene); the lights turn with it.
    fn camera(&mut self, width: u32, height: u32) -> Option<Camera> {
        let view = self.view?;
        let (near, far) = view.clip();
        let camera = Camera::new_perspective(
            Viewport::new_at_origo(width, height),
            v3(&view.eye()),
            v3(&view.target),
            v3(&view.up()),
            Rad(view.fov_y as f32),
            near as f32,
            far as f32,
        );
        // Lights follow the camera: a key light from the upper left, a fill from the right.
        let (d, right, up) = (v3(&view.direction()), v3(&view.right()), v3(&view.up()));
        self.key.direction = -(d + 0.6 * up - 0.5 * right);
        self.fill.direction = -(d - 0.3 * up + 0.8 * right);
        Some(camera)
    }

    /// Draws the scene onto `target` (cleared already) with `camera`.
    fn draw(&mut self, target: &RenderTarget<'_>, camera: &Camera) {
        let (eye, draft) = (camera.position(), self.is_draft());
        let mut objects: Vec<&dyn Object> = Vec::with_capacity(SHAPES + 1);
        for shape in &mut self.shapes {
            objects.extend(shape.update(&self.context, eye, draft).iter().map(|gm| gm as &dyn Object));
        }
        if let Some((_, gm)) = self.object.as_ref().filter(|_| self.show_object) {
            objects.push(gm);
        }
        let lights: [&dyn Light; 3] = [&self.ambient, &self.key, &self.fill];
        target.render(camera, objects, &lights);
    }
}
