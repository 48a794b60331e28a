//! A robot hand's visual meshes on the GPU: one three-d mesh per file (the page fetches the
//! files and hands their bytes over; `mesh::read_mesh` parses them), drawn once per link
//! that uses it with the link's pose at the posture as its transformation
//! ([`viz::robot::placed_visual_meshes`]), so a slider move changes uniforms only.

use std::collections::HashMap;

use three_d::{Camera, Context, CpuMesh, Gm, Light, Mat4, Mesh, Positions, RenderTarget, Srgba, Vec4};

use super::material::{color, material, ShapeMaterial};
use super::meshes::v3;
use crate::grasp::Grasp;
use crate::viz::robot::{flat_mesh, placed_visual_meshes, visual_mesh_files, PlacedMesh};
use crate::viz::Role;

/// The visual meshes loaded so far, and where the current hand places them.
#[derive(Default)]
pub(super) struct VisualMeshes {
    gpu: HashMap<String, Gm<Mesh, ShapeMaterial>>,
    triangles: HashMap<String, usize>,
    /// The files the current hand needs.
    needed: Vec<String>,
    placed: Vec<PlacedMesh>,
}

/// `m` as three-d's (f32, column-major) matrix.
fn mat4(m: &crate::math::Mat4) -> Mat4 {
    let col = |c: usize| Vec4::new(m[(0, c)] as f32, m[(1, c)] as f32, m[(2, c)] as f32, m[(3, c)] as f32);
    Mat4::from_cols(col(0), col(1), col(2), col(3))
}

impl VisualMeshes {
    /// Parses a mesh file's bytes (the format from its name) and keeps it on the GPU.
    /// Returns its triangle count. Errors name the file.
    pub(super) fn add(&mut self, context: &Context, file: &str, bytes: &[u8], draft: bool) -> crate::Result<usize> {
        let format = crate::interaction::robot_hands::mesh_format(file)?;
        let raw = crate::mesh::read::read_mesh_to_draw(bytes, format, file)?;
        let flat = flat_mesh(&raw);
        let cpu = CpuMesh {
            positions: Positions::F32(flat.positions.iter().map(v3).collect()),
            normals: Some(flat.normals.iter().map(v3).collect()),
            colors: Some(vec![color(Role::Link); flat.positions.len()]),
            ..Default::default()
        };
        let gm = Gm::new(Mesh::new(context, &cpu), material(context, Srgba::WHITE, false, draft));
        self.gpu.insert(file.to_string(), gm);
        self.triangles.insert(file.to_string(), raw.triangles.len());
        Ok(raw.triangles.len())
    }

    /// Follows the grasp's hand and posture. Returns whether every mesh it needs is loaded
    /// (otherwise the view draws the collision primitives instead).
    pub(super) fn show(&mut self, g: &Grasp) -> bool {
        self.needed = visual_mesh_files(g);
        self.placed = placed_visual_meshes(g);
        self.complete()
    }

    /// Whether the current hand has visual meshes and all of them are loaded.
    pub(super) fn complete(&self) -> bool {
        !self.needed.is_empty() && self.needed.iter().all(|f| self.gpu.contains_key(f))
    }

    /// `{"needed": [...], "loaded": [...], "drawn": bool, "triangles": n}` of the current hand.
    pub(super) fn status_json(&self) -> String {
        let loaded: Vec<&String> = self.needed.iter().filter(|f| self.gpu.contains_key(*f)).collect();
        let drawn = self.complete();
        let triangles: usize =
            if drawn { self.placed.iter().filter_map(|p| self.triangles.get(&p.file)).sum() } else { 0 };
        #[derive(serde::Serialize)]
        struct Status<'a> {
            needed: &'a [String],
            loaded: Vec<&'a String>,
            drawn: bool,
            triangles: usize,
        }
        serde_json::to_string(&Status { needed: &self.needed, loaded, drawn, triangles }).unwrap_or_default()
    }

    pub(super) fn set_draft(&mut self, context: &Context, draft: bool) {
        for gm in self.gpu.values_mut() {
            gm.material = material(context, Srgba::WHITE, false, draft);
        }
    }

    /// Draws every placed mesh (when all are loaded), each with its link's pose.
    pub(super) fn render(&mut self, target: &RenderTarget<'_>, camera: &Camera, lights: &[&dyn Light]) {
        if !self.complete() {
            return;
        }
        for p in &self.placed {
            if let Some(gm) = self.gpu.get_mut(&p.file) {
                gm.set_transformation(mat4(&p.world_from_mesh));
                target.render(camera, [&*gm], lights);
            }
        }
    }
}
