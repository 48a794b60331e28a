//! The 3-D view: turns [`viz::Geometry`] into three-d cylinders, spheres and cones (and
//! the object's mesh) and draws them on the page's WebGL2 canvas. The camera is a
//! [`viz::OrbitView`]; picking a link casts its ray against [`viz::link_lines`].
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
//! - here: the [`Viewer`] handle JavaScript drives.

mod inset;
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
            let info = viz::wrench_view::wrench_inset(g, session.scene.friction.mu);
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

    /// Frames the scene (the hand, its contacts and the drawn object) from the current
    /// direction: moves the target and the distance so that it fills the view
    /// ([`OrbitView::fit`]).
    pub fn frame(&mut self) {
        self.fit(self.canvas_aspect());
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

    /// Turns a layer on or off (a name of `interaction::layers::LAYERS`: `object`,
    /// `normals`, `forces`, `cones`, `kinematic_ellipsoid`, `force_ellipsoid`, `ghost`,
    /// `frames`, `wrench_space`). Takes effect at the next [`Viewer::show`].
    pub fn set_layer(&mut self, name: &str, on: bool) -> Result<(), JsError> {
        crate::interaction::layers::set(&mut self.layers, name, on).map_err(|e| JsError::new(&e.to_string()))
    }

    /// The wrench-space inset as JSON: `{"on", "force_closure", "epsilon", "torque_scale",
    /// "note", "panels": [{"label", "left", "bottom", "size_x", "size_y"}]}`, the panels'
    /// regions as fractions of the frame's width and height from its lower-left corner
    /// (`on` false and no panels while the `wrench_space` layer is off).
    pub fn wrench_inset_json(&self) -> String {
        #[derive(serde::Serialize)]
        struct Panel {
            label: &'static str,
            left: f64,
            bottom: f64,
            size_x: f64,
            size_y: f64,
        }
        #[derive(serde::Serialize)]
        struct InsetView<'a> {
            on: bool,
            #[serde(skip_serializing_if = "Option::is_none")]
            force_closure: Option<bool>,
            #[serde(skip_serializing_if = "Option::is_none")]
            epsilon: Option<f64>,
            #[serde(skip_serializing_if = "Option::is_none")]
            torque_scale: Option<Option<f64>>,
            #[serde(skip_serializing_if = "Option::is_none")]
            note: Option<&'a Option<String>>,
            panels: Vec<Panel>,
        }
        let Some(inset) = &self.inset else {
            let off = InsetView {
                on: false,
                force_closure: None,
                epsilon: None,
                torque_scale: None,
                note: None,
                panels: vec![],
            };
            return json_text(&off);
        };
        let i = &inset.info;
        let (w, h) = (f64::from(self.width.max(1)), f64::from(self.height.max(1)));
        let regions = inset::Inset::regions(Viewport::new_at_origo(self.width.max(1), self.height.max(1)));
        let panels = i
            .panels
            .iter()
            .zip(regions)
            .map(|(p, [x, y, sx, sy])| Panel {
                label: p.label,
                left: f64::from(x) / w,
                bottom: f64::from(y) / h,
                size_x: f64::from(sx) / w,
                size_y: f64::from(sy) / h,
            })
            .collect();
        json_text(&InsetView {
            on: true,
            force_closure: Some(i.force_closure),
            epsilon: Some(i.epsilon),
            torque_scale: Some(i.torque_scale),
            note: Some(&i.note),
            panels,
        })
    }

    /// Which layers are on, `{object: true, normals: true, ...}` (`layers::LayerStates`).
    pub fn layers(&self) -> Result<JsValue, JsError> {
        crate::web::boundary::to_js(&crate::interaction::layers::LayerStates(self.layers))
    }

    /// What is under pixel `(x, y)` of the last frame (drawing-buffer pixels from the
    /// top-left), as JSON: on a robot hand with collision geometry, the point of its
    /// surface the ray hits first, `{"link_name", "point", "world", "normal"}` (`point` in
    /// the link's frame, as a contact `{"link", "point"}` takes it); otherwise the link
    /// whose drawn cylinder the ray passes, `{"finger", "link", "alpha", "point"}`; or
    /// `"null"`. `session` is the one shown.
    pub fn pick(&self, session: &Session, x: f64, y: f64) -> String {
        let Some(view) = self.view else { return "null".into() };
        let (o, d) = view.ray(x, y, f64::from(self.width), f64::from(self.height));
        let g = &session.report.grasp;
        if let Some(p) = viz::pick_surface(g, &o, &d) {
            let name = g.model.links.get(p.link).map_or("", |l| l.name.as_str());
            return json_text(&PickedSurface {
                link_name: name,
                point: [p.local.x, p.local.y, p.local.z],
                world: [p.point.x, p.point.y, p.point.z],
                normal: [p.normal.x, p.normal.y, p.normal.z],
            });
        }
        match viz::pick_link(&self.lines, &o, &d, PICK_TOLERANCE) {
            Some(p) => json_text(&PickedLink {
                alpha: p.alpha,
                finger: p.id.finger,
                link: p.id.link,
                point: [p.point.x, p.point.y, p.point.z],
            }),
            None => "null".into(),
        }
    }

    /// Where a world point `(x, y, z)` appears in the last frame, as JSON `[px, py]`
    /// (drawing-buffer pixels from the top-left), or `"null"` behind the camera.
    pub fn project(&self, x: f64, y: f64, z: f64) -> String {
        let p = crate::math::Vec3::new(x, y, z);
        match self.view.and_then(|v| v.project(&p, f64::from(self.width), f64::from(self.height))) {
            Some((px, py)) => json_text(&[px, py]),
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
        let [r, g, b] = self.background;
        let background = ClearState::color_and_depth(r, g, b, 1.0, 1.0);
        let aspect = f64::from(width) / f64::from(height);
        if self.fitted.is_some_and(|(v, a)| self.view == Some(v) && a != aspect) {
            self.fit(aspect);
        }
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
            if let Some(i) = self.inset.take() {
                self.inset = Some(inset::Inset::new(&self.context, i.info, on));
            }
            self.visual.set_draft(&self.context, on);
            if let Some((_, gm)) = &mut self.palm {
                gm.material = material(&self.context, Srgba::WHITE, false, on);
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

    /// Back to the home view of the current scene (its direction, framed as
    /// [`Viewer::frame`] frames).
    pub fn reset_view(&mut self) {
        self.view = self.home;
        self.fit(self.canvas_aspect());
    }

    /// The legend of the current scene as JSON text:
    /// `[{"role": "Fingertip", "label": "fingertip", "color": "#e87d1e", "detail": null}, ...]`
    /// (`detail`: the true semi-axes of an ellipsoid and its drawing scale).
    pub fn legend(&self) -> String {
        let entries: Vec<LegendEntry> = self
            .legend
            .iter()
            .map(|(role, detail)| {
                let ([r, g, b], _, label) = style(*role);
                LegendEntry {
                    color: format!("#{r:02x}{g:02x}{b:02x}"),
                    detail: detail.as_deref(),
                    label,
                    role: format!("{role:?}"),
                }
            })
            .collect();
        json_text(&entries)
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

    /// The aspect (width / height) of the canvas's drawing buffer now: what framing fits
    /// for before a frame is drawn (a frame of another size fits again, see `fitted`).
    fn canvas_aspect(&self) -> f64 {
        let (w, h) = (self.webgl.drawing_buffer_width().max(1), self.webgl.drawing_buffer_height().max(1));
        f64::from(w) / f64::from(h)
    }

    /// Fits the current view to the framed points for `aspect` ([`OrbitView::fit`]).
    fn fit(&mut self, aspect: f64) {
        if let Some(v) = &mut self.view {
            let (points, margin) = &self.frame_points;
            v.fit(points, *margin, aspect, FRAME_FILL);
            self.fitted = Some((*v, aspect));
        }
    }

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

    /// Draws the scene onto `target` (cleared already) with `camera`.
    fn draw(&mut self, target: &RenderTarget<'_>, camera: &Camera) {
        let (eye, draft) = (camera.position(), self.is_draft());
        let mut objects: Vec<&dyn Object> = Vec::with_capacity(SHAPES + 1);
        for shape in &mut self.shapes {
            objects.extend(shape.update(&self.context, eye, draft).iter().map(|gm| gm as &dyn Object));
        }
        if let Some((_, gm)) = &self.palm {
            objects.push(gm);
        }
        if let Some((_, gm)) = self.object.as_ref().filter(|_| self.show_object) {
            objects.push(gm);
        }
        let lights: [&dyn Light; 3] = [&self.ambient, &self.key, &self.fill];
        // The opaque hand meshes first, so that the transparent object blends over them.
        self.visual.render(target, camera, &lights);
        target.render(camera, objects, &lights);
        if let (Some(inset), Some(view)) = (&self.inset, &self.view) {
            inset.draw(target, camera.viewport(), view, &lights);
        }
    }
}

/// A picked link, as [`Viewer::pick`] returns it.
#[derive(serde::Serialize)]
struct PickedLink {
    alpha: f64,
    finger: usize,
    link: usize,
    point: [f64; 3],
}

/// [`Viewer::pick`]'s answer on a robot hand's collision surface.
#[derive(serde::Serialize)]
struct PickedSurface<'a> {
    link_name: &'a str,
    point: [f64; 3],
    world: [f64; 3],
    normal: [f64; 3],
}

/// One entry of [`Viewer::legend`].
#[derive(serde::Serialize)]
struct LegendEntry<'a> {
    color: String,
    detail: Option<&'a str>,
    label: &'a str,
    role: String,
}

/// A typed value as JSON text (the page parses it).
fn json_text<T: serde::Serialize + ?Sized>(v: &T) -> String {
    serde_json::to_string(v).unwrap_or_else(|_| "null".into())
}
