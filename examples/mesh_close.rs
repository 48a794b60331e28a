//! Benchmark: closing a hand on triangle-mesh objects of 5,000 to 20,000 triangles against
//! the analytic sphere, natively. `cargo run --release --example mesh_close`.
//!
//! Each line: the object, its triangles, the hand, the median time of one closing (ms, over
//! the repetitions), the sweeps and contacts of that closing.

use std::sync::Arc;
use std::time::Instant;
use syngrasp::math::{Mat3, Mat4, Vec3};
use syngrasp::mesh::{icosphere, MeshFormat, MeshGeometry, MeshObject, MeshSource, RawMesh};
use syngrasp::scene::{Shape, Solid};
use syngrasp::synthesis::planner::pregrasp_pose;
use syngrasp::synthesis::{close_hand, default_active_joints, CloseOptions};

/// A torus about the z axis: `n` segments around, `m` around the tube, `2 n m` triangles.
fn torus(big: f64, small: f64, n: u32, m: u32) -> RawMesh {
    let mut vertices = vec![];
    for i in 0..n {
        let u = 2.0 * std::f64::consts::PI * i as f64 / n as f64;
        for j in 0..m {
            let v = 2.0 * std::f64::consts::PI * j as f64 / m as f64;
            let rho = big + small * v.cos();
            vertices.push(Vec3::new(rho * u.cos(), rho * u.sin(), small * v.sin()));
        }
    }
    let id = |i: u32, j: u32| (i % n) * m + (j % m);
    let mut triangles = vec![];
    for i in 0..n {
        for j in 0..m {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
        }
    }
    RawMesh { vertices, triangles }
}

fn mesh_solid(raw: RawMesh, center: Vec3) -> Solid {
    let g = MeshGeometry::new(raw, "bench").unwrap();
    let m = MeshObject::with_geometry(MeshSource::File("bench.stl".into()), MeshFormat::Stl, g);
    Solid { shape: Shape::Mesh, center, size: vec![1.0], rotation: Mat3::identity(), mesh: Some(Arc::new(m)) }
}

fn main() {
    let reps: usize = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(20);
    let center = Vec3::new(5.0, -3.0, 20.0);
    let r = 40.0;
    let objects: Vec<(String, Solid)> = vec![
        (
            "sphere (analytic)".into(),
            Solid { shape: Shape::Sphere, center, size: vec![r], rotation: Mat3::identity(), mesh: None },
        ),
        ("icosphere level 4".into(), mesh_solid(icosphere(r, 4), center)),
        ("torus 100 x 50".into(), mesh_solid(torus(30.0, 15.0, 100, 50), center)),
        ("icosphere level 5".into(), mesh_solid(icosphere(r, 5), center)),
    ];
    for hand in ["three_fingered"] {
        let model = syngrasp::hands::builtin(hand).unwrap();
        let q0 = vec![0.0; model.nq()];
        // The first pose of a fixed list at which the hand closes on the sphere with at
        // least three contacts (the same pose for every object).
        let ball = &objects[0].1;
        let mut pose: Mat4 = pregrasp_pose(&center, r + 30.0, 0.2, 0.3, 0.5);
        'search: for k in 0..200 {
            let a = k as f64 * 0.37;
            for dist in [r + 30.0, r + 10.0, r - 10.0, r - 30.0, r - 50.0, r - 80.0, r - 110.0] {
                let p = pregrasp_pose(&center, dist, a.sin(), (1.3 * a).cos(), a);
                let act = default_active_joints(&model, &p, &q0).unwrap();
                let c = close_hand(&model, &p, &q0, ball, &act, &CloseOptions::default()).unwrap();
                if c.contacts.len() >= 3 {
                    pose = p;
                    break 'search;
                }
            }
        }
        let active = default_active_joints(&model, &pose, &q0).unwrap();
        for refine in [0usize, 30] {
            let opts = CloseOptions { refine_bisections: refine, ..Default::default() };
            for (name, solid) in &objects {
                let tris = solid.mesh_geometry().map_or(0, |g| g.triangle_count());
                let mut times = vec![];
                let mut last = None;
                for _ in 0..reps {
                    let t0 = Instant::now();
                    let c = close_hand(&model, &pose, &q0, solid, &active, &opts).unwrap();
                    times.push(t0.elapsed().as_secs_f64() * 1e3);
                    last = Some(c);
                }
                times.sort_by(|a, b| a.total_cmp(b));
                let c = last.unwrap();
                println!(
                    "{name:20} {tris:6} triangles  {hand:15} bisections {refine:2}: {:8.3} ms  ({} sweeps, {} contacts)",
                    times[times.len() / 2],
                    c.sweeps,
                    c.contacts.len()
                );
            }
        }
    }
}
