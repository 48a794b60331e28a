//! The camera of the [`Viewer`]: framing, orbiting, zooming, panning and the home view,
//! and what lies under a pixel (picking) or where a point is drawn (projecting).

use super::*;

#[wasm_bindgen]
impl Viewer {
    /// Frames the scene (the hand, its contacts and the drawn object) from the current
    /// direction: moves the target and the distance so that it fills the view
    /// ([`OrbitView::fit`]).
    pub fn frame(&mut self) {
        self.fit(self.canvas_aspect());
    }

    /// What is under pixel `(x, y)` of the last frame (drawing-buffer pixels from the
    /// top-left), as JSON: the nearer along the ray of the point of a robot hand's
    /// collision surface it hits, `{"link_name", "point", "world", "normal"}` (`point` in
    /// the link's frame, as a contact `{"link", "point"}` takes it), and the link whose
    /// drawn cylinder it passes, `{"finger", "link", "alpha", "point"}` (a link without
    /// collision geometry); or `"null"`, also where the drawn object is in front. `session`
    /// is the one shown.
    pub fn pick(&self, session: &Session, x: f64, y: f64) -> String {
        let Some(view) = self.view else { return "null".into() };
        let (o, d) = view.ray(x, y, f64::from(self.width), f64::from(self.height));
        let g = &session.report.grasp;
        let object = g.solid.as_ref().filter(|_| self.show_object);
        match viz::pick(g, &self.lines, &o, &d, PICK_TOLERANCE, object) {
            Some(viz::Picked::Surface(p)) => {
                let name = g.model.links.get(p.link).map_or("", |l| l.name.as_str());
                json_text(&PickedSurface {
                    link_name: name,
                    point: [p.local.x, p.local.y, p.local.z],
                    world: [p.point.x, p.point.y, p.point.z],
                    normal: [p.normal.x, p.normal.y, p.normal.z],
                })
            }
            Some(viz::Picked::Link(p)) => json_text(&PickedLink {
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
}

impl Viewer {
    /// The camera of the current view for a `width` x `height` frame (`None` before a
    /// scene); the lights turn with it.
    pub(super) fn camera(&mut self, width: u32, height: u32) -> Option<Camera> {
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
    pub(super) fn canvas_aspect(&self) -> f64 {
        let (w, h) = (self.webgl.drawing_buffer_width().max(1), self.webgl.drawing_buffer_height().max(1));
        f64::from(w) / f64::from(h)
    }

    /// Fits the current view to the framed points for `aspect` ([`OrbitView::fit`]).
    pub(super) fn fit(&mut self, aspect: f64) {
        if let Some(v) = &mut self.view {
            let (points, margin) = &self.frame_points;
            v.fit(points, *margin, aspect, FRAME_FILL);
            self.fitted = Some((*v, aspect));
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
