//! Frames of the [`Viewer`]: rendering one (at full size or as a draft, into the drawing
//! buffer's corner or an offscreen target) and the draft mode a drag switches on.

use super::*;

#[wasm_bindgen]
impl Viewer {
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
}

impl Viewer {
    /// Draws the scene onto `target` (cleared already) with `camera`.
    pub(super) fn draw(&mut self, target: &RenderTarget<'_>, camera: &Camera) {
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
