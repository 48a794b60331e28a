//! The 3-D view: turns [`viz::Geometry`] into three-d cylinders, spheres and cones (and
//! the object's mesh) and draws them on the page's WebGL2 canvas. The camera is a
//! [`viz::OrbitView`]; picking casts its ray against a robot hand's collision surface
//! ([`viz::pick_surface`]) or the drawn links ([`viz::link_lines`]).
//!
//! Each kind of shape is one mesh: the unit mesh copied and transformed on the CPU for
//! every instance, so a frame is a handful of draw calls. (Instanced draws cost a software
//! rasteriser such as SwiftShader a draw per instance, and three-d's instanced vertex
//! shader inverts a 4x4 matrix per vertex.)
//!
//! - `material`: role colours, the full and the draft (diffuse-only GLSL) materials;
//! - `meshes`: unit meshes, instances and the per-colour meshes rewritten in place;
//! - `offscreen`: the off-screen target of draft frames and its blit;
//! - `inset`: the wrench-space inset (the `wrench_space` layer) in its own viewports;
//! - `robot`: a robot hand's visual meshes;
//! - the [`Viewer`] handle JavaScript drives, by concept: here its construction, what it
//!   shows of a session and how (thickness, background); `camera`: framing, orbit, zoom,
//!   pan, picking and projecting; `frames`: rendering and drafts; `legend`: layers, the
//!   legend and the inset's panels for the page.

mod camera;
mod frames;
mod inset;
mod legend;
mod material;
mod meshes;
mod offscreen;
mod robot;

use std::sync::Arc;

use three_d::{
    AmbientLight, Camera, ClearState, ColorTexture, Context, CopyEffect, CpuMesh, DirectionalLight, Gm, Indices,
    InnerSpace, Light, Mat4, Mesh, Object, Positions, Rad, RenderTarget, ScissorBox, Srgba, Vec3, Vec4, Viewport,
    WriteMask,
};
use wasm_bindgen::{prelude::*, JsCast};

use super::Session;
use crate::scene::Solid;
use crate::viz::{self, Layers, OrbitView, Role};
use material::{color, material, style, ShapeMaterial};
use meshes::{cone_to, stretch, units, v3, Batch, Shape, Tessellation, DRAFT, FULL, SHAPES};
use offscreen::{blit_to_screen, delete_framebuffer, Offscreen};

/// Background of the canvas (sRGB, 0..1), unless set white for an export.
const BACKGROUND: [f32; 3] = [0.965, 0.968, 0.976];
/// Orbit speed, radians per pixel of drag.
const ORBIT_PER_PIXEL: f64 = 0.01;
/// A click picks a link whose drawn cylinder passes within this many radii of the ray.
const PICK_TOLERANCE: f64 = 2.5;
/// The framed scene fills this fraction of the view's half width or half height.
const FRAME_FILL: f64 = 0.92;
/// The colour of the palm surface (sRGB): a neutral grey, lighter than the links.
const PALM_COLOR: [u8; 3] = [0xbf, 0xc4, 0xcb];
/// Roles drawn thicker by [`Viewer::set_link_thickness`]: the hand's skeleton and its contacts.
const THICK_ROLES: [Role; 4] = [Role::Link, Role::Joint, Role::Fingertip, Role::Contact];

/// Significant digits for the legend.
fn sig(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let d = (3 - 1 - x.abs().log10().floor() as i32).max(0) as usize;
    format!("{x:.d$}")
}

/// The fraction of the drawing buffer's width and height a draft frame is drawn at,
/// unless the page sets another (see [`Viewer::set_draft_scale`]).
const DRAFT_SCALE: f64 = 0.5;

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
    /// The wrench-space inset, while its layer is on.
    inset: Option<inset::Inset>,
    /// A robot hand's visual meshes (the page hands over the files' bytes).
    visual: robot::VisualMeshes,
    /// The clear colour (sRGB, 0..1).
    background: [f32; 3],
    /// Radii of the links, joints, fingertips and contacts are multiplied by this.
    link_thickness: f64,
    /// The palm surface: its corners (to tell when it moved) and its mesh.
    palm: Option<(Vec<crate::math::Vec3>, Gm<Mesh, ShapeMaterial>)>,
    /// What framing shows (the hand, its contacts, the object when drawn) and their largest radius.
    frame_points: (Vec<crate::math::Vec3>, f64),
    /// The view as the last fit left it and the aspect it was fitted for: a frame of
    /// another aspect fits again while the camera has not moved since.
    fitted: Option<(OrbitView, f64)>,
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
            inset: None,
            visual: robot::VisualMeshes::default(),
            background: BACKGROUND,
            link_thickness: 1.0,
            palm: None,
            frame_points: (Vec::new(), 0.0),
            fitted: None,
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
        let mut geo = viz::scene_geometry(g, &session.drawing(), &self.layers);
        if !self.visual.show(g) {
            // Without its visual meshes a robot hand shows its collision primitives.
            let c = viz::robot::collision_geometry(g);
            geo.segments.extend(c.segments);
            geo.balls.extend(c.balls);
        }
        let [mut seg, mut ball, mut head, mut gseg, mut gball, mut cone, mut ell] =
            std::array::from_fn(|_| Batch::default());
        let thick = |role: Role, r: f64| if THICK_ROLES.contains(&role) { r * self.link_thickness } else { r };
        for s in geo.segments.iter().filter(|s| (s.b - s.a).norm() > 1e-12) {
            let t = stretch(v3(&s.a), v3(&s.b), thick(s.role, s.radius) as f32);
            if s.role == Role::Ghost {
                gseg.push(t, s.role);
            } else {
                seg.push(t, s.role);
            }
        }
        for b in &geo.balls {
            let t = Mat4::from_translation(v3(&b.center)) * Mat4::from_scale(thick(b.role, b.radius) as f32);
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
        self.inset = self.layers.wrench_space.then(|| {
            let info = viz::wrench_view::wrench_inset_of_report(&session.report, session.scene.friction.mu);
            inset::Inset::new(&self.context, info, self.is_draft())
        });
        self.show_palm(g);
        // Home: the hand and its contacts, and the object when it is drawn.
        let hand = viz::hand_geometry(g);
        let (mut points, margin) = viz::framing_points(&hand);
        if let Some(s) = g.solid.as_ref().filter(|_| self.show_object) {
            let e = s.radius();
            points.extend((0..8).map(|k| {
                let sign = |bit: usize| if k & bit == 0 { -e } else { e };
                s.center + crate::math::Vec3::new(sign(1), sign(2), sign(4))
            }));
        }
        self.frame_points = (points, margin * self.link_thickness);
        self.home = hand.bounds().map(|(mut lo, mut hi)| {
            for p in &self.frame_points.0 {
                lo = lo.inf(p);
                hi = hi.sup(p);
            }
            OrbitView::framing(lo, hi, self.frame_points.1)
        });
        if !keep_view || self.view.is_none() {
            self.view = self.home;
            self.fit(self.canvas_aspect());
        }
    }

    /// Hands over a visual mesh file of a robot hand (its bytes, OBJ or STL by the name's
    /// extension; `file` as the description names it, see `visual_meshes_json`). Returns
    /// its triangle count; the next [`Viewer::show`] draws the hand's meshes once all of
    /// them are here. Errors name the file.
    pub fn add_visual_mesh(&mut self, file: &str, bytes: &[u8]) -> Result<u32, JsError> {
        let draft = self.is_draft();
        let n = self.visual.add(&self.context, file, bytes, draft).map_err(super::js_error)?;
        Ok(n as u32)
    }

    /// The current hand's visual meshes as JSON `{"needed": [files], "loaded": [files],
    /// "drawn": bool, "triangles": n}` (drawn: every one is loaded and drawn instead of the
    /// collision primitives; triangles: those drawn per frame).
    pub fn visual_meshes_json(&self) -> String {
        self.visual.status_json()
    }

    /// Multiplies the radii of the links, joints, fingertips and contact points by
    /// `factor` (1: as computed from the hand; the page offers thicker links for a
    /// lecture hall). Values outside 0.25..=5 are clamped, non-finite ones ignored. Takes
    /// effect at the next [`Viewer::show`].
    pub fn set_link_thickness(&mut self, factor: f64) {
        if factor.is_finite() {
            self.link_thickness = factor.clamp(0.25, 5.0);
        }
    }

    /// The factor of [`Viewer::set_link_thickness`].
    pub fn link_thickness(&self) -> f64 {
        self.link_thickness
    }

    /// Clears to white (`true`, for a picture on a white page) or to the page's light
    /// grey (`false`, the default), from the next [`Viewer::render`].
    pub fn set_white_background(&mut self, white: bool) {
        self.background = if white { [1.0; 3] } else { BACKGROUND };
    }

    /// How many corners the drawn palm has (0 without one): for tests.
    pub fn palm_corners(&self) -> usize {
        self.palm.as_ref().map_or(0, |(c, _)| c.len())
    }

    /// Releases the GPU resources now (instead of when JavaScript's garbage collector
    /// finalises the handle).
    pub fn destroy(self) {}
}

impl Viewer {
    /// Keeps the palm surface ([`viz::hand_palm`]) in step with the grasp: its mesh is
    /// made again only when its corners moved.
    fn show_palm(&mut self, g: &crate::grasp::Grasp) {
        let Some(palm) = viz::hand_palm(g) else {
            self.palm = None;
            return;
        };
        if self.palm.as_ref().is_some_and(|(c, _)| *c == palm.corners) {
            return;
        }
        let mesh = viz::palm_mesh(&palm, 0.02 * viz::link_scale(g));
        let [r, gr, b] = PALM_COLOR;
        let cpu = CpuMesh {
            positions: Positions::F32(mesh.positions.iter().map(v3).collect()),
            indices: Indices::U32(mesh.triangles.iter().flatten().copied().collect()),
            normals: Some(mesh.normals.iter().map(v3).collect()),
            colors: Some(vec![Srgba::new(r, gr, b, 255); mesh.positions.len()]),
            ..Default::default()
        };
        let m = material(&self.context, Srgba::WHITE, false, self.is_draft());
        self.palm = Some((palm.corners, Gm::new(Mesh::new(&self.context, &cpu), m)));
    }
}

/// A typed value as JSON text (the page parses it).
fn json_text<T: serde::Serialize + ?Sized>(v: &T) -> String {
    serde_json::to_string(v).unwrap_or_else(|_| "null".into())
}
