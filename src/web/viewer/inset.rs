//! The wrench-space inset ([`crate::viz::wrench_view`]): each section in its own square
//! viewport at the lower right of the frame, seen from the main camera's direction
//! (orthographic, framed to the section's outline on the screen), over a lighter
//! background. Per panel three meshes: the translucent section, the translucent epsilon
//! ball, and the worst direction's arrow (inside the ball: its parts are at most epsilon).

use three_d::{
    Camera, ClearState, Context, CpuMesh, Gm, Indices, Light, Mat4, Mesh, Object, Positions, RenderTarget, ScissorBox,
    Srgba, Vec3, Viewport,
};

use super::material::{color, material, ShapeMaterial};
use super::meshes::{cone_to, stretch, v3};
use crate::viz::wrench_view::{inset_regions, SectionPanel, WrenchInset};
use crate::viz::{OrbitView, Role};

/// Background of an inset panel (sRGB, 0..1).
const PANEL_BACKGROUND: [f32; 3] = [0.995, 0.995, 1.0];

struct Panel {
    hull: Gm<Mesh, ShapeMaterial>,
    ball: Gm<Mesh, ShapeMaterial>,
    arrow: Option<Gm<Mesh, ShapeMaterial>>,
    /// The section's vertices and the ball's radius, for the framing.
    vertices: Vec<Vec3>,
    radius: f32,
    /// The largest distance of a vertex from the origin (the depth range).
    reach: f32,
}

impl Panel {
    /// The largest distance of the section from the origin across the line of sight `d`
    /// (unit), at least the ball's radius.
    fn extent_across(&self, d: Vec3) -> f32 {
        self.vertices
            .iter()
            .map(|v| {
                let along = v.x * d.x + v.y * d.y + v.z * d.z;
                let (x, y, z) = (v.x - along * d.x, v.y - along * d.y, v.z - along * d.z);
                (x * x + y * y + z * z).sqrt()
            })
            .fold(self.radius, f32::max)
    }
}

/// The inset's GPU meshes and what it shows.
pub(super) struct Inset {
    panels: Vec<Panel>,
    pub(super) info: WrenchInset,
}

/// Appends `mesh` (positions, normals, indices) transformed by `t`, in `colour`.
fn append(out: &mut CpuMesh, mut mesh: CpuMesh, t: Mat4, colour: Srgba) {
    if mesh.normals.is_none() {
        mesh.compute_normals();
    }
    if mesh.transform(t).is_err() {
        return;
    }
    let base = out.positions.len() as u32;
    let positions = mesh.positions.to_f32();
    let indices = mesh.indices.to_u32().unwrap_or_else(|| (0..positions.len() as u32).collect());
    let (Positions::F32(p), Indices::U32(i)) = (&mut out.positions, &mut out.indices) else { return };
    p.extend(&positions);
    i.extend(indices.iter().map(|j| j + base));
    if let Some(n) = &mut out.normals {
        n.extend(mesh.normals.unwrap_or_default());
    }
    if let Some(c) = &mut out.colors {
        c.extend(std::iter::repeat_n(colour, positions.len()));
    }
}

fn empty() -> CpuMesh {
    CpuMesh {
        positions: Positions::F32(vec![]),
        indices: Indices::U32(vec![]),
        normals: Some(vec![]),
        colors: Some(vec![]),
        ..Default::default()
    }
}

fn panel(context: &Context, p: &SectionPanel, draft: bool) -> Panel {
    let m = &p.mesh;
    let hull = CpuMesh {
        positions: Positions::F32(m.positions.iter().map(v3).collect()),
        indices: Indices::U32(m.triangles.iter().flatten().copied().collect()),
        normals: Some(m.normals.iter().map(v3).collect()),
        colors: Some(vec![color(p.role); m.positions.len()]),
        ..Default::default()
    };
    let mut ball = empty();
    let sphere = if draft { 8 } else { 20 };
    let t = Mat4::from_translation(v3(&p.ball.center)) * Mat4::from_scale(p.ball.radius as f32);
    append(&mut ball, CpuMesh::sphere(sphere), t, color(Role::EpsilonBall));
    let arrow = p.arrow.as_ref().map(|a| {
        let mut marks = empty();
        let (tail, tip) = (v3(&a.tail), v3(&a.head));
        let len = (tip - tail).x.hypot((tip - tail).y).hypot((tip - tail).z);
        let d = (tip - tail) / len;
        let r = a.radius as f32;
        let head = (0.3 * len).min(6.0 * r);
        let c = color(Role::WorstDirection);
        if len - head > 1e-6 {
            append(&mut marks, CpuMesh::cylinder(12), stretch(tail, tip - d * head, r), c);
        }
        append(&mut marks, CpuMesh::cone(12), cone_to(tip, d, head, 2.4 * r), c);
        Gm::new(Mesh::new(context, &marks), material(context, Srgba::WHITE, false, draft))
    });
    Panel {
        hull: Gm::new(Mesh::new(context, &hull), material(context, Srgba::WHITE, true, draft)),
        ball: Gm::new(Mesh::new(context, &ball), material(context, Srgba::WHITE, true, draft)),
        arrow,
        vertices: m.positions.iter().map(v3).collect(),
        radius: p.ball.radius as f32,
        reach: p.extent as f32,
    }
}

impl Inset {
    /// The GPU meshes of `info`'s panels (draft: coarser ball, diffuse-only materials).
    pub(super) fn new(context: &Context, info: WrenchInset, draft: bool) -> Inset {
        let panels = info.panels.iter().map(|p| panel(context, p, draft)).collect();
        Inset { panels, info }
    }

    /// The panels' regions in a frame of `viewport` (pixels from its lower-left corner).
    pub(super) fn regions(viewport: Viewport) -> [[u32; 4]; 2] {
        inset_regions(viewport.width, viewport.height)
    }

    /// Draws the panels into `target` over the frame `viewport`, each cleared first and
    /// seen along the main view's direction.
    pub(super) fn draw(&self, target: &RenderTarget<'_>, viewport: Viewport, view: &OrbitView, lights: &[&dyn Light]) {
        let [r, g, b] = PANEL_BACKGROUND;
        let (dir, up) = (v3(&view.direction()), v3(&view.up()));
        for (p, [x, y, w, h]) in self.panels.iter().zip(Inset::regions(viewport)) {
            let (x, y) = (viewport.x + x as i32, viewport.y + y as i32);
            let scissor = ScissorBox { x, y, width: w, height: h };
            target.clear_partially(scissor, ClearState::color_and_depth(r, g, b, 1.0, 1.0));
            let extent = p.extent_across(dir).max(1e-9);
            let reach = p.reach.max(extent);
            // three-d scales an orthographic camera's height (not its depth range) by
            // its distance to the target: divide it out.
            let distance = 4.0 * reach;
            let eye = -dir * distance;
            let camera = Camera::new_orthographic(
                Viewport { x, y, width: w, height: h },
                eye,
                Vec3::new(0.0, 0.0, 0.0),
                up,
                2.3 * extent / distance,
                0.5 * reach,
                8.0 * reach,
            );
            let mut objects: Vec<&dyn Object> = vec![&p.hull, &p.ball];
            if let Some(a) = &p.arrow {
                objects.push(a);
            }
            target.render_partially(scissor, &camera, objects, lights);
        }
    }
}
