//! Triangle-mesh objects: the OBJ and STL readers and their errors, the scene's mesh
//! objects (inline and by file, relative to the scene), closing the hand on a tessellated
//! sphere against the analytic sphere, inward normals, collision primitives against
//! objects, the planner and the CLI on mesh objects, and a fuzz of the readers.
// Native only: it reads files, spawns processes or is too slow for the wasm runner.
#![cfg(not(target_arch = "wasm32"))]

use std::panic::{self, AssertUnwindSafe};
use std::sync::Arc;
use syngrasp::math::{axis_angle, homogeneous, Mat3, Mat4, Vec3};
use syngrasp::mesh::shapes::{shape_contacts, CollisionShape, PosedShape};
use syngrasp::mesh::{
    icosphere, read_mesh, to_ascii_stl, to_binary_stl, MeshFormat, MeshGeometry, MeshObject, MeshSource, RawMesh,
};
use syngrasp::scene::{ObjectSpec, Shape, Solid};
use syngrasp::synthesis::planner::pregrasp_pose;
use syngrasp::synthesis::*;
use syngrasp::{Error, Scene};

const R: f64 = 40.0;

fn mesh_solid(raw: RawMesh, center: Vec3, scale: f64, rotation: Mat3) -> Solid {
    let g = MeshGeometry::new(raw, "test").unwrap();
    let m = MeshObject::with_geometry(MeshSource::File("test.stl".into()), MeshFormat::Stl, g);
    Solid { shape: Shape::Mesh, center, size: vec![scale], rotation, mesh: Some(Arc::new(m)) }
}

fn sphere(center: Vec3, r: f64) -> Solid {
    Solid { shape: Shape::Sphere, center, size: vec![r], rotation: Mat3::identity(), mesh: None }
}

/// How far the faces of `raw` (vertices on the sphere of radius `r` about the origin) lie
/// inside the sphere, at most: `r` minus the smallest distance of a face's plane.
fn sagitta(raw: &RawMesh, r: f64) -> f64 {
    raw.triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| raw.vertices[i as usize]);
            let n = (b - a).cross(&(c - a)).normalize();
            r - n.dot(&a).abs()
        })
        .fold(0.0, f64::max)
}

/// The largest angle between a face's normal and the direction of one of its vertices.
fn face_angle(raw: &RawMesh) -> f64 {
    raw.triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| raw.vertices[i as usize]);
            let n = (b - a).cross(&(c - a)).normalize();
            [a, b, c].iter().map(|v| n.dot(&v.normalize()).clamp(-1.0, 1.0).acos()).fold(0.0, f64::max)
        })
        .fold(0.0, f64::max)
}

fn cube_obj() -> String {
    // A 20 mm cube about the origin, six quads wound outward.
    "# cube\nv -10 -10 -10\nv 10 -10 -10\nv 10 10 -10\nv -10 10 -10\nv -10 -10 10\nv 10 -10 10\nv 10 10 10\nv -10 10 10\n\
     f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n"
        .to_string()
}

// ---------------------------------------------------------------------------------------
// Readers
// ---------------------------------------------------------------------------------------

#[test]
fn binary_and_ascii_stl_of_one_mesh_give_the_same_object() {
    let raw = icosphere(R, 2);
    let bin = read_mesh(&to_binary_stl(&raw), MeshFormat::Stl, "ball.stl").unwrap();
    let asc = read_mesh(to_ascii_stl(&raw, "ball").as_bytes(), MeshFormat::Stl, "ball.stl").unwrap();
    assert_eq!(bin.triangles.len(), 320);
    assert_eq!(bin.vertices.len(), 162, "the per-triangle vertices are welded");
    assert_eq!(bin, asc);
    // The same vertices as the mesh written, to f32 precision.
    for t in 0..raw.triangles.len() {
        for k in 0..3 {
            let a = raw.vertices[raw.triangles[t][k] as usize];
            let b = bin.vertices[bin.triangles[t][k] as usize];
            assert!((a - b).norm() < 1e-5 * R);
        }
    }
    let (gb, ga) = (MeshGeometry::new(bin, "b").unwrap(), MeshGeometry::new(asc, "a").unwrap());
    assert_eq!(gb.vertices().collect::<Vec<_>>(), ga.vertices().collect::<Vec<_>>());
    assert_eq!(gb.triangles(), ga.triangles());
    assert_eq!(gb.open_edges(), 0);
}

#[test]
fn a_binary_stl_whose_header_says_solid_is_read_as_binary() {
    let raw = icosphere(R, 1);
    let mut bytes = to_binary_stl(&raw);
    bytes[..6].copy_from_slice(b"solid ");
    let m = read_mesh(&bytes, MeshFormat::Stl, "exported.stl").unwrap();
    assert_eq!(m.triangles.len(), 80);
}

#[test]
fn obj_faces_of_more_than_three_vertices_become_triangles() {
    let m = read_mesh(cube_obj().as_bytes(), MeshFormat::Obj, "cube.obj").unwrap();
    assert_eq!(m.vertices.len(), 8);
    assert_eq!(m.triangles.len(), 12, "six quads, two triangles each");
    let g = MeshGeometry::new(m, "cube.obj").unwrap();
    assert_eq!(g.open_edges(), 0);
    assert!(!g.reversed());
    assert!(g.contains(&Vec3::zeros()) && !g.contains(&Vec3::new(11.0, 0.0, 0.0)));
    // A pentagon (and negative, relative indices) is a fan of three triangles.
    let pent = "v 0 0 0\nv 2 0 0\nv 3 1 0\nv 1 3 0\nv -1 1 0\nf -5 -4 -3 -2 -1\n";
    assert_eq!(read_mesh(pent.as_bytes(), MeshFormat::Obj, "p.obj").unwrap().triangles.len(), 3);
}

#[test]
fn inward_normals_point_into_the_object_whatever_the_winding() {
    let outward = cube_obj();
    // The same cube wound inward (every face reversed).
    let inward: String = outward
        .lines()
        .map(|l| match l.strip_prefix("f ") {
            Some(f) => format!("f {}\n", f.split_whitespace().rev().collect::<Vec<_>>().join(" ")),
            None => format!("{l}\n"),
        })
        .collect();
    for (text, reversed) in [(outward, false), (inward, true)] {
        let raw = read_mesh(text.as_bytes(), MeshFormat::Obj, "cube.obj").unwrap();
        let g = MeshGeometry::new(raw, "cube.obj").unwrap();
        assert_eq!(g.reversed(), reversed);
        for (p, n) in [
            (Vec3::new(10.0, 1.0, 2.0), Vec3::new(-1.0, 0.0, 0.0)),
            (Vec3::new(-3.0, -10.0, 2.0), Vec3::new(0.0, 1.0, 0.0)),
            (Vec3::new(3.0, 4.0, -10.0), Vec3::new(0.0, 0.0, 1.0)),
            // Off the surface: toward the closest point (here the face's).
            (Vec3::new(3.0, 4.0, 12.0), Vec3::new(0.0, 0.0, -1.0)),
        ] {
            assert!((g.inward_normal(&p) - n).norm() < 1e-12, "{p:?}: {:?}", g.inward_normal(&p));
        }
        assert!(g.contains(&Vec3::new(9.0, 9.0, 9.0)));
        assert!((g.signed_distance(&Vec3::new(0.0, 0.0, 13.0)) - 3.0).abs() < 1e-12);
        assert!((g.signed_distance(&Vec3::new(0.0, 0.0, 7.0)) + 3.0).abs() < 1e-12);
    }
    // Placed and scaled (a file in metres): the normals turn with the object.
    let raw = read_mesh(cube_obj().as_bytes(), MeshFormat::Obj, "cube.obj").unwrap();
    let r = axis_angle(&Vec3::new(1.0, 2.0, 3.0).normalize(), 0.7);
    let s = mesh_solid(raw, Vec3::new(5.0, -7.0, 30.0), 2.5, r);
    let p = s.center + r * Vec3::new(25.0, 3.0, -4.0);
    assert!((s.inward_normal(&p) - r * Vec3::new(-1.0, 0.0, 0.0)).norm() < 1e-9);
    assert!(s.signed_distance(&p).abs() < 1e-9);
    assert!((s.radius() - 2.5 * 10.0 * 3f64.sqrt()).abs() < 1e-9);
}

fn read_err(bytes: &[u8], format: MeshFormat, name: &str) -> String {
    let e = read_mesh(bytes, format, name).unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains(name), "the error names the file: {msg}");
    msg
}

#[test]
fn bad_meshes_are_clear_errors_naming_the_file() {
    let v = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n";
    let m = read_err(format!("{v}f 1 2 9\n").as_bytes(), MeshFormat::Obj, "mug.obj");
    assert!(m.contains("mug.obj:") && m.to_lowercase().contains("index"), "{m}");
    let m = read_err(b"v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", MeshFormat::Obj, "nan.obj");
    assert!(m.contains("finite") || m.contains("float") || m.contains("nan"), "{m}");
    let m = read_err(format!("{v}f 1 2 2\n").as_bytes(), MeshFormat::Obj, "degenerate.obj");
    assert!(m.contains("triangle 0 is degenerate"), "{m}");
    let m = read_err(
        format!("{v}f 1 2 3\nf 1 2 3\nf 1 2 3\nf 1 2 3\nf 2 3 1\nf 1 1 4\n").as_bytes(),
        MeshFormat::Obj,
        "d.obj",
    );
    assert!(m.contains("triangle 5 is degenerate"), "{m}");
    let m = read_err(v.as_bytes(), MeshFormat::Obj, "empty.obj");
    assert!(m.contains("no triangles"), "{m}");
    let m = read_err(b"", MeshFormat::Stl, "empty.stl");
    assert!(!m.is_empty());
    let m = read_err(
        b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\nendfacet\nendsolid x\n",
        MeshFormat::Stl,
        "short.stl",
    );
    assert!(m.contains("short.stl"), "{m}");
    // Over the limit: refused from the count of the face lines, before parsing.
    let big = format!("{v}{}", "f 1 2 3 4 1 2 3 4 1 2 3 4 1 2 3 4 1 2 3 4 1 2\n".repeat(10_001));
    let m = read_err(big.as_bytes(), MeshFormat::Obj, "big.obj");
    assert!(m.contains("200020 triangles, at most 200000"), "{m}");
    let mut bin = vec![0u8; 84 + 50 * 200_001];
    bin[80..84].copy_from_slice(&200_001u32.to_le_bytes());
    let m = read_err(&bin, MeshFormat::Stl, "big.stl");
    assert!(m.contains("200001 triangles"), "{m}");
    // A binary STL cut short.
    let mut b = to_binary_stl(&icosphere(1.0, 0));
    b.truncate(b.len() - 7);
    read_err(&b, MeshFormat::Stl, "cut.stl");
}

// ---------------------------------------------------------------------------------------
// Scenes
// ---------------------------------------------------------------------------------------

fn mesh_scene_json(object: &str) -> String {
    format!(r#"{{"version": 1, "hand": {{"model": "three_fingered"}}, "object": {object}}}"#)
}

#[test]
fn a_mesh_object_in_a_scene_reads_inline_and_by_file_and_round_trips() {
    let obj = cube_obj();
    let text = serde_json::to_string(&obj).unwrap();
    let sc = Scene::from_json(&mesh_scene_json(&format!(
        r#"{{"shape": "mesh", "text": {text}, "format": "obj", "scale": 2, "center": [1, 2, 3]}}"#
    )))
    .unwrap();
    let s = match &sc.object {
        ObjectSpec::Solid(s) => s.clone(),
        _ => panic!("a solid"),
    };
    assert_eq!(s.shape, Shape::Mesh);
    assert_eq!(s.mesh_geometry().unwrap().triangle_count(), 12);
    assert!((s.signed_distance(&Vec3::new(1.0, 2.0, 3.0 + 25.0)) - 5.0).abs() < 1e-12);
    let back = Scene::from_json(&sc.to_json()).unwrap();
    assert_eq!(back, sc);
    // By file, relative to the scene's directory.
    let dir = std::env::temp_dir().join(format!("syngrasp-meshes-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("objs")).unwrap();
    std::fs::write(dir.join("objs/ball.stl"), to_binary_stl(&icosphere(R, 2))).unwrap();
    let mut sc = Scene::from_json(&mesh_scene_json(r#"{"shape": "mesh", "file": "objs/ball.stl"}"#)).unwrap();
    let e = close_scene(&sc, &CloseMode::Joints, &CloseOptions::default()).unwrap_err();
    assert_eq!(e.path(), Some("object.file"), "{e}");
    assert!(e.to_string().contains("has not been read"));
    sc.load_meshes_from_dir(&dir).unwrap();
    match &sc.object {
        ObjectSpec::Solid(s) => assert_eq!(s.mesh_geometry().unwrap().triangle_count(), 320),
        _ => panic!(),
    }
    let mut missing = Scene::from_json(&mesh_scene_json(r#"{"shape": "mesh", "file": "nope.obj"}"#)).unwrap();
    let e = missing.load_meshes_from_dir(&dir).unwrap_err();
    assert!(e.path() == Some("object.file") && e.to_string().contains("nope.obj"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
    // Field errors.
    for (o, path) in [
        (r#"{"shape": "mesh"}"#, "object.file"),
        (r#"{"shape": "mesh", "file": "a.ply"}"#, "object.format"),
        (r#"{"shape": "mesh", "text": "v 0 0 0"}"#, "object.format"),
        (r#"{"shape": "mesh", "file": "a.obj", "text": "x"}"#, "object.text"),
        (r#"{"shape": "mesh", "file": "a.obj", "scale": -1}"#, "object.scale"),
        (r#"{"shape": "mesh", "file": "a.obj", "size": 3}"#, "object.size"),
        (r#"{"shape": "mesh", "text": "v 0 0 0\nf 1 1 1\n", "format": "obj"}"#, "object.text"),
    ] {
        let e = Scene::from_json(&mesh_scene_json(o)).unwrap_err();
        assert_eq!(e.path(), Some(path), "{o}: {e}");
    }
}

// ---------------------------------------------------------------------------------------
// Closing on a tessellated sphere
// ---------------------------------------------------------------------------------------

#[test]
fn closing_on_an_icosphere_gives_the_analytic_spheres_contacts() {
    let raw = icosphere(R, 4);
    assert_eq!(raw.triangles.len(), 5120);
    let eps = sagitta(&raw, R);
    let ang = face_angle(&raw);
    let center = Vec3::new(5.0, -3.0, 20.0);
    let ball = sphere(center, R);
    let mesh = mesh_solid(raw, center, 1.0, Mat3::identity());
    let model = syngrasp::hands::builtin("three_fingered").unwrap();
    let q0 = vec![0.0; model.nq()];
    let active = default_active_joints(&model, &Mat4::identity(), &q0).unwrap();
    let opts = CloseOptions { refine_bisections: 30, ..Default::default() };
    let mut compared = 0;
    let (mut worst_p, mut worst_n) = (0.0f64, 0.0f64);
    for k in 0..12 {
        let a = k as f64 * 0.5;
        let pose = pregrasp_pose(&center, R + 30.0, 0.3 * a.sin(), 0.4 * a.cos(), a);
        let cs = close_hand(&model, &pose, &q0, &ball, &active, &opts).unwrap();
        let cm = close_hand(&model, &pose, &q0, &mesh, &active, &opts).unwrap();
        let key = |c: &Closure| c.contacts.iter().map(|x| (x.finger, x.link)).collect::<Vec<_>>();
        assert_eq!(key(&cs), key(&cm), "pose {k}: the same links touch");
        for (a, b) in cs.contacts.iter().zip(&cm.contacts) {
            let dp = (a.point - b.point).norm();
            let (na, nb) = (ball.inward_normal(&a.point), mesh.inward_normal(&b.point));
            let dn = na.dot(&nb).clamp(-1.0, 1.0).acos();
            worst_p = worst_p.max(dp);
            worst_n = worst_n.max(dn);
            assert!((nb.norm() - 1.0).abs() < 1e-12);
            compared += 1;
        }
    }
    eprintln!(
        "{compared} contacts; sagitta {eps:.4} mm, face angle {:.2} deg; worst point {worst_p:.4} mm, normal {:.2} deg",
        ang.to_degrees(),
        worst_n.to_degrees()
    );
    assert!(compared >= 12, "{compared}");
    // The faces lie within `eps` inside the sphere: a link touches the mesh within about
    // that of where it touches the sphere, and a face's normal is within `ang` of the
    // radial direction at any of its points.
    assert!(worst_p <= 2.0 * eps, "points differ by {worst_p} mm, tessellation {eps} mm");
    assert!(worst_n <= ang, "normals differ by {worst_n} rad, faces span {ang} rad");
}

// ---------------------------------------------------------------------------------------
// Collision primitives
// ---------------------------------------------------------------------------------------

#[test]
fn posed_primitives_touch_a_mesh_where_they_touch_the_analytic_sphere() {
    let raw = icosphere(R, 4);
    let eps = sagitta(&raw, R);
    let center = Vec3::new(10.0, 0.0, 0.0);
    let ball = sphere(center, R);
    let mesh = mesh_solid(raw, center, 1.0, Mat3::identity());
    let dir = Vec3::new(1.0, 2.0, 2.0) / 3.0;
    let rot = axis_angle(&Vec3::new(0.3, -1.0, 0.2).normalize(), 1.1);
    let at = |gap: f64| homogeneous(&rot, &(center + dir * (R + gap)));
    let shapes = vec![
        PosedShape {
            shape: CollisionShape::Sphere { radius: 5.0 },
            pose: homogeneous(&Mat3::identity(), &(center + dir * (R + 4.0))),
        },
        PosedShape {
            shape: CollisionShape::Sphere { radius: 5.0 },
            pose: homogeneous(&Mat3::identity(), &(center + dir * (R + 20.0))),
        },
        PosedShape {
            shape: CollisionShape::Capsule { radius: 3.0, half_length: 10.0 },
            // Axis across `dir`, 1 mm into the sphere.
            pose: {
                let u = dir.cross(&Vec3::z()).normalize();
                homogeneous(&Mat3::from_columns(&[dir, u.cross(&dir), u]), &(center + dir * (R + 2.0)))
            },
        },
        PosedShape { shape: CollisionShape::Box { half_extents: Vec3::new(4.0, 5.0, 6.0) }, pose: at(50.0) },
    ];
    let prediction = 1.0;
    for obj in [&ball, &mesh] {
        let cs = shape_contacts(&shapes, obj, prediction).unwrap();
        let idx: Vec<usize> = cs.iter().map(|c| c.shape).collect();
        assert_eq!(idx, vec![0, 2], "{obj:?}");
        for c in &cs {
            let radial = (center - c.point).normalize();
            assert!(c.normal.dot(&radial) > 0.999, "{:?}", c);
            assert!(((c.point - center).norm() - R).abs() <= eps + 1e-9, "{:?}", c);
        }
        assert!((cs[0].distance + 1.0).abs() <= eps + 1e-6, "{:?}", cs[0]);
        assert!((cs[1].distance + 1.0).abs() <= eps + 1e-6, "{:?}", cs[1]);
    }
    // Errors name the shape.
    let bad = vec![PosedShape { shape: CollisionShape::Sphere { radius: -1.0 }, pose: Mat4::identity() }];
    assert_eq!(shape_contacts(&bad, &ball, 0.0).unwrap_err().path(), Some("shapes[0].radius"));
}

// ---------------------------------------------------------------------------------------
// Planner and CLI
// ---------------------------------------------------------------------------------------

#[test]
fn the_planner_runs_on_a_mesh_object() {
    let raw = icosphere(35.0, 3);
    let text = to_ascii_stl(&raw, "ball");
    let sc = Scene::from_json(&mesh_scene_json(&format!(
        r#"{{"shape": "mesh", "text": {}, "format": "stl", "center": [5, -3, 20]}}"#,
        serde_json::to_string(&text).unwrap()
    )))
    .unwrap();
    let s = match &sc.object {
        ObjectSpec::Solid(s) => s.clone(),
        _ => panic!(),
    };
    let p = plan(&sc, PlannerOptions { pregrasps: 8, seed: 3, ..Default::default() }).unwrap();
    assert_eq!(p.candidates.len(), 8);
    let touching: Vec<_> = p.candidates.iter().filter(|c| !c.contacts.is_empty()).collect();
    assert!(!touching.is_empty());
    for c in touching {
        for k in &c.contacts {
            assert!(s.signed_distance(&k.point).abs() < 1e-6, "on the surface: {k:?}");
            assert!((k.normal - s.inward_normal(&k.point)).norm() < 1e-12);
            assert!(k.normal.dot(&(s.center - k.point)) > 0.0, "inward: {k:?}");
        }
    }
}

#[test]
fn cli_closes_analyses_and_plans_a_scene_with_a_mesh_file() {
    let dir = std::env::temp_dir().join(format!("syngrasp-meshes-cli-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("meshes")).unwrap();
    std::fs::write(dir.join("meshes/ball.stl"), to_binary_stl(&icosphere(35.0, 3))).unwrap();
    let pose = pregrasp_pose(&Vec3::new(5.0, -3.0, 20.0), 60.0, 0.0, 0.3, 0.5);
    let rows: Vec<Vec<f64>> = (0..4).map(|i| (0..4).map(|j| pose[(i, j)]).collect()).collect();
    let scene = format!(
        r#"{{"version": 1, "hand": {{"model": "three_fingered"}}, "pose": {},
            "object": {{"shape": "mesh", "file": "meshes/ball.stl", "center": [5, -3, 20]}}}}"#,
        serde_json::to_string(&rows).unwrap()
    );
    std::fs::write(dir.join("scene.json"), &scene).unwrap();
    let bin = env!("CARGO_BIN_EXE_syngrasp");
    // Run from elsewhere: the mesh is found relative to the scene file.
    let run =
        |args: &[&str]| std::process::Command::new(bin).args(args).current_dir(std::env::temp_dir()).output().unwrap();
    let scene_path = dir.join("scene.json");
    let sp = scene_path.to_str().unwrap();
    let out = run(&["close", sp]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // `close` prints the closed scene: the same mesh file, the contacts found.
    assert_eq!(v["object"]["file"], "meshes/ball.stl");
    let n = v["contacts"].as_array().unwrap().len();
    assert!(n >= 2, "{v}");
    let out = run(&["plan", sp, "--pregrasps", "3"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    // The closed scene, beside the first, analysed: contact normals are the mesh's inward ones.
    std::fs::write(dir.join("closed.json"), v.to_string()).unwrap();
    let out = run(&["analyze", dir.join("closed.json").to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let rep: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let cs = rep["contacts"].as_array().unwrap();
    assert_eq!(cs.len(), n);
    let c = Vec3::new(5.0, -3.0, 20.0);
    for k in cs {
        let f = |key: &str| Vec3::from_iterator(k[key].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()));
        let (p, nrm) = (f("point"), f("normal"));
        assert!(nrm.dot(&(c - p).normalize()) > 0.99, "{k}");
    }
    // A missing mesh: exit 2 naming the field and the file.
    std::fs::write(dir.join("bad.json"), scene.replace("meshes/ball.stl", "meshes/none.stl")).unwrap();
    let out = run(&["analyze", dir.join("bad.json").to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("object.file") && err.contains("none.stl"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

// ---------------------------------------------------------------------------------------
// Fuzz
// ---------------------------------------------------------------------------------------

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

fn mutate(rng: &mut Rng, base: &[u8], tokens: &[&[u8]]) -> Vec<u8> {
    let mut b = base.to_vec();
    for _ in 0..1 + rng.below(6) {
        let i = rng.below(b.len() + 1);
        match rng.below(5) {
            0 if !b.is_empty() => {
                let j = (i + rng.below(16)).min(b.len());
                b.drain(i.min(j)..j);
            }
            1 => b.insert(i.min(b.len()), rng.next() as u8),
            2 => {
                let t = tokens[rng.below(tokens.len())];
                b.splice(i..i, t.iter().copied());
            }
            3 if !b.is_empty() => {
                let k = i.min(b.len() - 1);
                b[k] ^= 1 << rng.below(8);
            }
            _ => b.truncate(i),
        }
    }
    b
}

#[test]
fn fuzzed_mesh_files_never_panic() {
    let iters: usize = std::env::var("SYNGRASP_FUZZ_ITERS").ok().and_then(|s| s.parse().ok()).unwrap_or(6000) / 2;
    let raw = icosphere(10.0, 1);
    let obj = cube_obj().into_bytes();
    let asc = to_ascii_stl(&raw, "b").into_bytes();
    let bin = to_binary_stl(&raw);
    let tokens: &[&[u8]] = &[
        b"f ",
        b"v ",
        b" -1",
        b" 0",
        b"/",
        b"//",
        b" nan",
        b" inf",
        b" 1e308",
        b"\n",
        b"facet normal 0 0 1\n",
        b"vertex 1 2 3\n",
        b"solid ",
        b"endsolid",
        b" 99999999999",
        b"\r\n",
        b"\0",
    ];
    let mut rng = Rng(0x5eed);
    let (mut ok, mut err) = (0, 0);
    for i in 0..iters {
        let (base, format) = match i % 3 {
            0 => (&obj, MeshFormat::Obj),
            1 => (&asc, MeshFormat::Stl),
            _ => (&bin, MeshFormat::Stl),
        };
        let input = mutate(&mut rng, base, tokens);
        let r = panic::catch_unwind(AssertUnwindSafe(|| {
            read_mesh(&input, format, "fuzz").and_then(|m| MeshGeometry::new(m, "fuzz")).map(|g| {
                // Queries on whatever was accepted.
                let _ = g.segment_hit(&Vec3::new(-50.0, 0.1, 0.2), &Vec3::new(50.0, 0.3, -0.1), 0.0);
                let _ = g.segment_hit(&Vec3::new(-50.0, 0.1, 0.2), &Vec3::new(50.0, 0.3, -0.1), 0.5);
                let _ = g.inward_normal(&Vec3::new(1.0, 2.0, 3.0));
            })
        }));
        match r {
            Ok(Ok(())) => ok += 1,
            Ok(Err(e)) => {
                assert!(!e.to_string().is_empty());
                assert!(matches!(e, Error::Parse { .. }), "{e:?}");
                err += 1
            }
            Err(_) => panic!("panic on input {i}: {:?}", String::from_utf8_lossy(&input)),
        }
    }
    eprintln!("mesh fuzz: {iters} inputs, {ok} accepted, {err} rejected");
    assert!(ok > 0 && err > 0);
}

// ---------------------------------------------------------------------------------------
// Picking and drawing
// ---------------------------------------------------------------------------------------

#[test]
fn rays_pick_a_mesh_where_they_pick_the_sphere_and_the_mesh_is_drawn_placed() {
    let raw = icosphere(R, 4);
    let eps = sagitta(&raw, R);
    let center = Vec3::new(-4.0, 9.0, 2.0);
    let rot = axis_angle(&Vec3::new(0.0, 1.0, 1.0).normalize(), 0.4);
    let ball = sphere(center, R);
    let mesh = mesh_solid(raw.clone(), center, 1.0, rot);
    let eye = center + Vec3::new(30.0, -200.0, 55.0);
    for target in [Vec3::zeros(), Vec3::new(10.0, 0.0, 25.0), Vec3::new(-30.0, 0.0, -20.0)] {
        let dir = (center + target - eye).normalize();
        let (sb, pb) = syngrasp::objects::ray_hit(&ball, &eye, &dir).unwrap();
        let (sm, pm) = syngrasp::objects::ray_hit(&mesh, &eye, &dir).unwrap();
        // The mesh is inside the sphere by at most eps: it is hit a little later.
        assert!(sm >= sb - 1e-9, "{sm} {sb}");
        assert!(mesh.signed_distance(&pm).abs() < 1e-9);
        assert!(((pm - center).norm() - R).abs() <= eps + 1e-9);
        // Along the ray, the mesh's hit is behind the sphere's by at most eps over the
        // cosine of the incidence (here at most 60 degrees from the normal).
        let cos = dir.dot(&(center - pb).normalize());
        assert!(cos > 0.5 && sm - sb <= eps / cos + 1e-9, "{sm} {sb} {cos}");
    }
    // A ray that misses, and one from inside.
    assert!(syngrasp::objects::ray_hit(&mesh, &eye, &(eye - center)).is_none());
    assert!(syngrasp::objects::ray_hit(&mesh, &center, &Vec3::x()).is_none());
    // Drawn: three vertices per triangle, at the placed positions, with outward normals.
    let m = syngrasp::objects::surface_mesh(&mesh, 48);
    assert_eq!(m.triangles.len(), raw.triangles.len());
    assert_eq!(m.positions.len(), 3 * raw.triangles.len());
    for (p, n) in m.positions.iter().zip(&m.normals) {
        assert!(((p - center).norm() - R).abs() < 1e-9);
        assert!(n.dot(&(p - center).normalize()) >= face_angle(&raw).cos() - 1e-12);
    }
}

#[test]
fn a_mesh_written_as_obj_reads_back_to_the_same_geometry() {
    let g = MeshGeometry::from_bytes(&to_binary_stl(&icosphere(R, 2)), MeshFormat::Stl, "ball.stl").unwrap();
    let text = syngrasp::mesh::to_obj(&g);
    let back = MeshGeometry::from_bytes(text.as_bytes(), MeshFormat::Obj, "ball.obj").unwrap();
    assert_eq!(back.triangles(), g.triangles());
    // OBJ coordinates are read as f32 by mesh-loader, and the STL's were f32: exact.
    assert_eq!(back.vertices().collect::<Vec<_>>(), g.vertices().collect::<Vec<_>>());
}

#[test]
fn a_contact_margin_grows_a_mesh_like_a_solid() {
    let raw = icosphere(R, 4);
    let eps = sagitta(&raw, R);
    let center = Vec3::new(3.0, 1.0, -2.0);
    let mesh = mesh_solid(raw, center, 2.0, Mat3::identity());
    let ball = sphere(center, 2.0 * R);
    let (a, b) = (center + Vec3::new(-200.0, 10.0, 5.0), center + Vec3::new(0.0, 10.0, 5.0));
    for margin in [0.0, 3.0] {
        let hm = segment_hit(&a, &b, &mesh, margin).unwrap();
        let hb = segment_hit(&a, &b, &ball, margin).unwrap();
        assert!(!hm.starts_inside && !hb.starts_inside);
        let pm = a + (b - a) * hm.alpha;
        // On the grown mesh: `margin` from its surface (the scale doubles the tessellation gap).
        assert!((mesh.signed_distance(&pm) - margin).abs() < 1e-6 * R, "{margin}: {}", mesh.signed_distance(&pm));
        assert!(hm.alpha >= hb.alpha - 1e-12);
        assert!((pm - (a + (b - a) * hb.alpha)).norm() <= 2.0 * 2.0 * eps / 0.9, "{margin}");
    }
    // Starting within the margin blocks; a negative margin is refused for a mesh.
    let near = center + Vec3::new(-2.0 * R - 1.0, 0.0, 0.0);
    assert!(segment_hit(&near, &(near - Vec3::x()), &mesh, 3.0).unwrap().starts_inside);
    let e = ContactOptions { contact_margin: Some(-1.0), ..Default::default() }.validate(&mesh).unwrap_err();
    assert_eq!(e.path(), Some("contact_margin"));
}

#[test]
fn a_share_link_carries_an_inline_mesh() {
    let g = MeshGeometry::from_bytes(&to_binary_stl(&icosphere(R, 3)), MeshFormat::Stl, "ball.stl").unwrap();
    let text = serde_json::to_string(&syngrasp::mesh::to_obj(&g)).unwrap();
    let sc = Scene::from_json(&mesh_scene_json(&format!(
        r#"{{"shape": "mesh", "text": {text}, "format": "obj", "scale": 0.5, "center": [1, 2, 3]}}"#
    )))
    .unwrap();
    let link = syngrasp::share::encode_fragment(&sc);
    let back = syngrasp::share::decode_fragment(&link).unwrap();
    assert_eq!(back, sc);
    match &back.object {
        ObjectSpec::Solid(s) => {
            assert_eq!(s.mesh_geometry().unwrap().triangle_count(), 1280);
            assert!((s.radius() - 0.5 * R).abs() < 1e-4);
        }
        _ => panic!(),
    }
}

/// A mesh object that is not closed analyses, with a warning that says so and how many
/// edges are open; a closed one has none.
#[test]
fn an_open_mesh_object_is_analysed_with_a_warning() {
    let closed = cube_obj();
    // The cube without its last face: four open edges.
    let last_face = closed.lines().rfind(|l| l.starts_with("f ")).unwrap();
    let open: String = closed.lines().filter(|l| *l != last_face).map(|l| format!("{l}\n")).collect();
    let warnings = |obj: &str| {
        let text = serde_json::to_string(obj).unwrap();
        let scene = format!(
            r#"{{"version": 1, "hand": {{"model": "three_fingered"}}, "contacts": [{{"finger": 0, "tip": true}}, {{"finger": 1, "tip": true}}, {{"finger": 2, "tip": true}}], "object": {{"shape": "mesh", "text": {text}, "format": "obj"}}}}"#
        );
        let r = syngrasp::analyze(&Scene::from_json(&scene).unwrap()).unwrap();
        r.warnings.of("object_center").to_vec()
    };
    assert!(warnings(&closed).is_empty(), "{:?}", warnings(&closed));
    let w = warnings(&open);
    assert!(w.iter().any(|m| m.contains("is not closed (4 edges without exactly two triangles)")), "{w:?}");
}
