//! A robot hand's own geometry for drawing: each link's visual meshes placed by the
//! link's pose at the posture ([`placed_visual_meshes`]), the triangles of a visual mesh
//! file with flat normals ([`flat_mesh`]), and, when the mesh files are not at hand, the
//! links' collision primitives as segments and balls ([`collision_geometry`]).

use super::{link_scale, Ball, Ellipsoid, Geometry, Role, Segment};
use crate::grasp::Grasp;
use crate::math::{Mat4, Vec3};
use crate::mesh::RawMesh;
use crate::robot::GeomKind;

/// A visual mesh placed at the current posture: `world_from_mesh` is the link's frame,
/// the geom's origin and its scale (the file's units to mm), for drawing.
#[derive(Debug, Clone, PartialEq)]
pub struct PlacedMesh {
    /// The mesh file as the description names it (resolved against its directory).
    pub file: String,
    /// The index of the named link (`HandModel::links`).
    pub link: usize,
    pub world_from_mesh: Mat4,
}

fn point(m: &Mat4, p: &Vec3) -> Vec3 {
    (m * p.push(1.0)).xyz()
}

/// Every visual mesh of the hand, placed by its link's pose at the grasp's posture, in
/// the order of the links (none for a DH hand).
pub fn placed_visual_meshes(g: &Grasp) -> Vec<PlacedMesh> {
    let mut out = vec![];
    for (i, link) in g.model.links.iter().enumerate() {
        let Some(frame) = g.kin.named_link_frame(&g.model, i) else { continue };
        for geom in &link.visual {
            let Some(file) = &geom.mesh else { continue };
            let scale = Mat4::new_nonuniform_scaling(&geom.scale);
            out.push(PlacedMesh { file: file.clone(), link: i, world_from_mesh: frame * geom.origin * scale });
        }
    }
    out
}

/// The visual mesh files of a hand's links, each once, in the order of the links.
pub fn visual_mesh_files(g: &Grasp) -> Vec<String> {
    let mut out: Vec<String> = vec![];
    for m in g.model.links.iter().flat_map(|l| &l.visual).filter_map(|v| v.mesh.as_ref()) {
        if !out.contains(m) {
            out.push(m.clone());
        }
    }
    out
}

/// A triangle soup with one normal per corner (flat shading): `positions[3t..3t+3]` are
/// triangle `t`'s corners in the file's frame and units, `normals` their face's unit
/// normal (zero for a degenerate triangle).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FlatMesh {
    pub positions: Vec<Vec3>,
    pub normals: Vec<Vec3>,
}

/// The triangles of a mesh file with flat normals (the file's winding: counter-clockwise
/// seen from outside gives outward normals).
pub fn flat_mesh(raw: &RawMesh) -> FlatMesh {
    let mut out = FlatMesh {
        positions: Vec::with_capacity(3 * raw.triangles.len()),
        normals: Vec::with_capacity(3 * raw.triangles.len()),
    };
    for t in &raw.triangles {
        let [Some(a), Some(b), Some(c)] = t.map(|i| raw.vertices.get(i as usize).copied()) else { continue };
        let n = (b - a).cross(&(c - a)).try_normalize(1e-300).unwrap_or_else(Vec3::zeros);
        out.positions.extend([a, b, c]);
        out.normals.extend([n, n, n]);
    }
    out
}

/// The links' collision primitives at the posture, drawn as [`Role::Link`] segments and
/// balls: a sphere as a ball, an ellipsoid as an ellipsoid of its semi-axes, a cylinder as a segment of its radius along its axis (a
/// capsule with balls at its ends), a box as its twelve edges. Mesh collision geoms are
/// left out (their files are what is missing).
pub fn collision_geometry(g: &Grasp) -> Geometry {
    let mut geo = Geometry::default();
    let edge = 0.12 * link_scale(g);
    for (i, link) in g.model.links.iter().enumerate() {
        let Some(frame) = g.kin.named_link_frame(&g.model, i) else { continue };
        for c in &link.collision {
            let m = frame * c.origin;
            let [x, y, z] = c.size;
            match c.kind {
                GeomKind::Sphere => {
                    geo.balls.push(Ball { center: point(&m, &Vec3::zeros()), radius: x, role: Role::Link })
                }
                GeomKind::Cylinder | GeomKind::Capsule => {
                    let (a, b) = (point(&m, &Vec3::new(0.0, 0.0, -y)), point(&m, &Vec3::new(0.0, 0.0, y)));
                    geo.segments.push(Segment { a, b, radius: x, role: Role::Link, link: None });
                    if c.kind == GeomKind::Capsule {
                        geo.balls.extend([a, b].map(|center| Ball { center, radius: x, role: Role::Link }));
                    }
                }
                GeomKind::Box => {
                    let corner = |k: usize| {
                        let s = |bit: usize, h: f64| if k & bit != 0 { h } else { -h };
                        point(&m, &Vec3::new(s(1, x), s(2, y), s(4, z)))
                    };
                    for k in 0..8 {
                        for bit in [1, 2, 4] {
                            if k & bit == 0 {
                                let (a, b) = (corner(k), corner(k | bit));
                                geo.segments.push(Segment { a, b, radius: edge, role: Role::Link, link: None });
                            }
                        }
                    }
                }
                GeomKind::Ellipsoid => {
                    let axes = m.fixed_view::<3, 3>(0, 0).into_owned();
                    geo.ellipsoids.push(Ellipsoid {
                        center: point(&m, &Vec3::zeros()),
                        axes,
                        radii: [x, y, z],
                        semi_axes: [x, y, z],
                        scale: 1.0,
                        role: Role::Link,
                    })
                }
                GeomKind::Mesh => {}
            }
        }
    }
    geo
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::interaction::robot_hands::bundled_scene;

    fn grasp(scene: &crate::Scene) -> Grasp {
        crate::analyze(scene).unwrap().grasp
    }

    #[test]
    fn placed_meshes_follow_their_links_and_the_posture() {
        let scene = bundled_scene("allegro_right").unwrap();
        let a = grasp(&scene);
        let mut moved = scene.clone();
        let mut q = moved.q.clone().unwrap();
        q[1] += 0.4;
        moved.q = Some(q);
        let b = grasp(&moved);
        let (pa, pb) = (placed_visual_meshes(&a), placed_visual_meshes(&b));
        assert_eq!(pa.len(), pb.len());
        assert!(pa.len() >= visual_mesh_files(&a).len());
        let changed = pa.iter().zip(&pb).filter(|(x, y)| (x.world_from_mesh - y.world_from_mesh).amax() > 1e-9).count();
        assert!(changed > 0 && changed < pa.len(), "one finger moves: {changed} of {}", pa.len());
        for p in &pa {
            let frame = a.kin.named_link_frame(&a.model, p.link).unwrap();
            // The mesh's origin is the link's frame moved by the geom's origin.
            let geom = a.model.links[p.link].visual.iter().find(|v| v.mesh.as_ref() == Some(&p.file)).unwrap();
            let want = point(&(frame * geom.origin), &Vec3::zeros());
            assert!((point(&p.world_from_mesh, &Vec3::zeros()) - want).norm() < 1e-9);
        }
        // A DH hand has none.
        let dh = grasp(&crate::bench::reference_scene().unwrap());
        assert!(placed_visual_meshes(&dh).is_empty() && collision_geometry(&dh).segments.is_empty());
    }

    #[test]
    fn every_bundled_visual_mesh_can_be_drawn() {
        for (name, ..) in crate::robot::BUNDLED {
            let g = grasp(&bundled_scene(name).unwrap());
            for file in visual_mesh_files(&g) {
                let bytes = std::fs::read(&file).unwrap();
                let format = crate::mesh::MeshFormat::from_path(&file).unwrap();
                let raw = crate::mesh::read::read_mesh_to_draw(&bytes, format, &file).unwrap();
                assert!(!flat_mesh(&raw).positions.is_empty(), "{file}");
            }
        }
        let e = crate::mesh::read::read_mesh_to_draw(b"v 0 0 0\n", crate::mesh::MeshFormat::Obj, "empty.obj");
        assert!(e.unwrap_err().to_string().starts_with("empty.obj: "));
    }

    #[test]
    fn flat_normals_and_collision_primitives() {
        let raw = crate::mesh::icosphere(5.0, 1);
        let flat = flat_mesh(&raw);
        assert_eq!(flat.positions.len(), 3 * raw.triangles.len());
        for (t, n) in flat.normals.chunks(3).enumerate() {
            let c = (flat.positions[3 * t] + flat.positions[3 * t + 1] + flat.positions[3 * t + 2]) / 3.0;
            assert!((n[0].norm() - 1.0).abs() < 1e-12 && n[0].dot(&c) > 0.0, "outward");
        }
        // Allegro's collision geometry is boxes and spheres: edges and balls, on the hand.
        let g = grasp(&bundled_scene("allegro_right").unwrap());
        let geo = collision_geometry(&g);
        assert!(geo.segments.len() >= 12 && geo.segments.len().is_multiple_of(12), "{}", geo.segments.len());
        let e = super::super::hand_extent(&g);
        let center = g.kin.joint_positions(0)[0];
        for s in &geo.segments {
            assert!((s.a - center).norm() < 4.0 * e, "a collision box edge lies on the hand");
        }
    }
}
