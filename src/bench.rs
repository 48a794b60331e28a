//! Benchmarks of the engine, shared by `syngrasp bench` (native) and the page's wasm
//! harness. The clock is passed in (milliseconds as `f64`), because `std::time::Instant`
//! does not exist on `wasm32-unknown-unknown`.

use crate::analysis::{maps, quality, stiffness, Options, Prepared};
use crate::error::Result;
use crate::grasp::Grasp;
use crate::scene::{ContactPlace, ContactSpec, ContactType, HandSpec, Scene, SynergySpec};
use serde_json::{json, Value};

/// The reference scene of the toolbox timing: paradigmatic hand at Santello's mean
/// posture, all 15 Santello synergies, five fingertip hard contacts, unit stiffness
/// (`P_qm_santello_tips5` of the reference cases).
pub fn reference_scene() -> Result<Scene> {
    let (qm, _) = crate::hands::santello()?;
    let mut s = Scene::new(HandSpec::Builtin("paradigmatic".into()));
    s.q = Some(qm);
    s.synergies = SynergySpec::Santello;
    s.contacts =
        (0..5).map(|f| ContactSpec { finger: f, place: ContactPlace::Tip, kind: ContactType::HardFinger }).collect();
    Ok(s)
}

/// Median of `f`'s duration (ms per call) over `reps` samples after `warmup` calls. Each
/// sample times a batch of calls long enough (>= 2 ms) for a coarse clock: browsers round
/// `performance.now()` to 0.1 ms or coarser.
pub fn median_ms(clock: &dyn Fn() -> f64, warmup: usize, reps: usize, f: &mut dyn FnMut()) -> f64 {
    for _ in 0..warmup {
        f();
    }
    let mut batch = 1usize;
    loop {
        let t0 = clock();
        for _ in 0..batch {
            f();
        }
        let dt = clock() - t0;
        if dt >= 2.0 || batch >= 1 << 20 {
            break;
        }
        batch *= if dt <= 0.0 { 8 } else { ((2.0 / dt).ceil() as usize).clamp(2, 8) };
    }
    let mut t: Vec<f64> = (0..reps.max(1).div_ceil(batch).max(3))
        .map(|_| {
            let t0 = clock();
            for _ in 0..batch {
                f();
            }
            (clock() - t0) / batch as f64
        })
        .collect();
    t.sort_by(|a, b| a.total_cmp(b));
    t[t.len() / 2]
}

/// Exactly the toolbox-timed work: the quasi-static maps, the grasp stiffness and the
/// five quality indices of an already built grasp.
pub fn maps_stiffness_quality(g: &Grasp, opts: &Options) -> f64 {
    let prepared = Prepared::new(g);
    let m = maps::quasistatic_maps_of(&prepared, opts).ok();
    let k = stiffness::grasp_stiffness_of(&prepared, opts).ok();
    let q = quality::quality_indices_of(&prepared, opts);
    // Something depending on every result, so nothing is optimised away.
    m.map(|m| m.p[(0, 0)]).unwrap_or(0.0) + k.map(|k| k[(0, 0)]).unwrap_or(0.0) + q.mev.unwrap_or(0.0)
}

/// Median microseconds of [`maps_stiffness_quality`] on [`reference_scene`] over `reps`
/// samples (the toolbox-timed figure).
pub fn maps_stiffness_quality_us(clock: &dyn Fn() -> f64, reps: usize) -> Result<f64> {
    let g = Grasp::from_scene(&reference_scene()?)?;
    let opts = Options::default();
    let mut sink = 0.0;
    let ms = median_ms(clock, reps / 10 + 1, reps.max(1), &mut || sink += maps_stiffness_quality(&g, &opts));
    std::hint::black_box(sink);
    Ok(ms * 1000.0)
}

/// The planner scene of the toolbox timing: three-fingered hand, 50 mm cube at the paper's
/// pose (Roty(-pi/6), centre [-10, 60, -40]).
pub fn planner_scene() -> Scene {
    let (s, c) = (std::f64::consts::PI / 6.0).sin_cos();
    let mut scene = Scene::new(HandSpec::Builtin("three_fingered".into()));
    scene.object = crate::scene::ObjectSpec::Solid(crate::scene::Solid {
        shape: crate::scene::Shape::Cube,
        center: crate::math::Vec3::new(-10.0, 60.0, -40.0),
        size: vec![50.0],
        rotation: crate::math::Mat3::new(c, 0.0, -s, 0.0, 1.0, 0.0, s, 0.0, c),
        mesh: None,
    });
    scene
}

/// Planner timings (seconds, median of `reps` runs): N = 10 and N = 50 pregrasps on
/// [`planner_scene`], seed 1, ranked by GII; and the time per pregrasp against N.
pub fn planner_benchmarks(clock: &dyn Fn() -> f64, reps: usize) -> Result<Value> {
    let scene = planner_scene();
    let mut sink = 0usize;
    let mut run = |n: usize, reps: usize| -> Result<f64> {
        let opts = crate::synthesis::PlannerOptions {
            pregrasps: n,
            seed: 1,
            quality: crate::analysis::quality::QualityIndex::Gii,
            ..Default::default()
        };
        // Fail early (outside the timing) on a bad scene.
        crate::synthesis::planner::plan(&scene, opts.clone())?;
        Ok(median_ms(clock, 0, reps, &mut || {
            if let Ok(p) = crate::synthesis::planner::plan(&scene, opts.clone()) {
                sink += p.candidates.len();
            }
        }) / 1000.0)
    };
    let n10 = run(10, reps)?;
    let n50 = run(50, reps.div_ceil(2))?;
    let mut by_n = vec![];
    for n in [1usize, 5, 10, 20, 50, 100] {
        by_n.push(json!({ "pregrasps": n, "planner_s": run(n, reps.div_ceil(4).max(1))? }));
    }
    Ok(json!({ "planner_n10_s": n10, "planner_n50_s": n50, "planner_by_pregrasps": by_n, "candidates_seen": sink > 0 }))
}

/// The page session's costs on [`reference_scene`] (milliseconds to microseconds): a
/// synergy-slider edit with the analysis panel's summary serialised
/// (`session_set_synergy_us`), and opening a session from scene JSON and serialising its
/// report (`session_open_and_report_json_us`).
pub fn session_benchmarks(clock: &dyn Fn() -> f64, reps: usize) -> Result<Value> {
    let scene = reference_scene()?;
    let mut session = crate::interaction::Session::from_json(&scene.to_json())?;
    let mut k = 0usize;
    let mut err = None;
    let edit = median_ms(clock, 3, reps.max(1), &mut || {
        k += 1;
        let z = 0.2 * ((k as f64) * 0.7).sin();
        if let Err(e) = session.set_synergy(0, z) {
            err = Some(e);
        }
        std::hint::black_box(serde_json::to_string(&session.summary()).map(|s| s.len()).unwrap_or(0));
    });
    if let Some(e) = err {
        return Err(e);
    }
    let report = median_ms(clock, 1, reps.clamp(1, 50), &mut || {
        if let Ok(mut s) = crate::interaction::Session::from_json(&scene.to_json()) {
            std::hint::black_box(s.report_json().len());
        }
    });
    Ok(json!({ "session_set_synergy_us": edit * 1000.0, "session_open_and_report_json_us": report * 1000.0 }))
}

/// Adds the keys of `more` to `v` (both JSON objects).
fn merge(v: &mut Value, more: Value) {
    if let (Some(o), Value::Object(m)) = (v.as_object_mut(), more) {
        o.extend(m);
    }
}

/// The page's benchmarks: [`analysis_benchmarks`], [`session_benchmarks`] and
/// [`planner_benchmarks`] (`reps / 20` runs, 3 to 11), with a note on the clock.
pub fn page_benchmarks(clock: &dyn Fn() -> f64, reps: usize) -> Result<Value> {
    let reps = reps.max(1);
    let mut v = analysis_benchmarks(clock, reps)?;
    let session = session_benchmarks(clock, reps)?;
    let planner = planner_benchmarks(clock, (reps / 20).clamp(3, 11))?;
    merge(&mut v, planner);
    merge(&mut v, session);
    merge(&mut v, json!({ "clock": "performance.now() (browsers coarsen it, e.g. to 0.1 ms or 5 us)" }));
    Ok(v)
}

/// Analysis timings on the reference scene and against the number of contacts and
/// synergies. `reps` repetitions per figure.
pub fn analysis_benchmarks(clock: &dyn Fn() -> f64, reps: usize) -> Result<Value> {
    let scene = reference_scene()?;
    let msq_us = maps_stiffness_quality_us(clock, reps)?;
    let mut sink = 0.0;
    let full = median_ms(clock, reps / 10 + 1, reps, &mut || {
        if let Ok(r) = crate::report::analyze(&scene) {
            sink += r.grasp.g[(0, 0)];
        }
    });
    let no_wrench = Options { wrench_space: false, ..Options::default() };
    let full_no_wrench = median_ms(clock, reps / 10 + 1, reps, &mut || {
        if let Ok(r) = crate::report::analyze_with(&scene, &no_wrench) {
            sink += r.grasp.g[(0, 0)];
        }
    });
    // Cost against the number of contacts: 1..=10 contacts on the paradigmatic hand
    // (tips, then the ends of the middle links).
    let mut by_contacts = vec![];
    for nc in 1..=10usize {
        let mut s = scene.clone();
        s.contacts = (0..nc)
            .map(|i| {
                let f = i % 5;
                let place = if i < 5 { ContactPlace::Tip } else { ContactPlace::Link { link: 2, alpha: 0.5 } };
                ContactSpec { finger: f, place, kind: ContactType::HardFinger }
            })
            .collect();
        let t = median_ms(clock, 2, reps.div_ceil(4), &mut || {
            if let Ok(r) = crate::report::analyze(&s) {
                sink += r.grasp.g[(0, 0)];
            }
        });
        let t2 = median_ms(clock, 2, reps.div_ceil(4), &mut || {
            if let Ok(r) = crate::report::analyze_with(&s, &no_wrench) {
                sink += r.grasp.g[(0, 0)];
            }
        });
        by_contacts
            .push(json!({ "nc": nc, "analysis_us": t * 1000.0, "analysis_without_wrench_space_us": t2 * 1000.0 }));
    }
    let (_, santello) = crate::hands::santello()?;
    let mut by_synergies = vec![];
    for nz in [1usize, 2, 4, 6, 10, 15] {
        let mut s = scene.clone();
        s.synergies = SynergySpec::Matrix(santello.columns(0, nz).into_owned());
        let t = median_ms(clock, 2, reps.div_ceil(4), &mut || {
            if let Ok(r) = crate::report::analyze(&s) {
                sink += r.grasp.g[(0, 0)];
            }
        });
        by_synergies.push(json!({ "nz": nz, "analysis_us": t * 1000.0 }));
    }
    Ok(json!({
        "maps_stiffness_quality_us": msq_us,
        "analysis_us": full * 1000.0,
        "analysis_without_wrench_space_us": full_no_wrench * 1000.0,
        "analysis_by_contacts": by_contacts,
        "analysis_by_synergies": by_synergies,
        "repetitions": reps,
        "toolbox_reference": { "maps_stiffness_quality_us": 1290.0, "planner_n50_s": 28.0, "source": "SynGrasp 2.2 under GNU Octave 7.3, same kind of machine" },
        "checksum": sink.is_finite(),
    }))
}

/// Robot-hand figures (`syngrasp bench --robot`): the import of the Allegro URDF (parse,
/// tree, model, its collision meshes read into their hulls from the embedded copies, its
/// visual meshes looked for), the same with every visual mesh also read into the flat
/// triangles the view draws (when `visual` can read them: the command-line tool's file
/// system, from the repository's `models/hands`), and the whole analysis
/// (`report::analyze`) of a 16-joint robot hand (Allegro, four fingertip contacts) against
/// the paradigmatic hand's with four fingertip contacts, median ms over `reps` samples.
pub fn robot_benchmarks(
    clock: &dyn Fn() -> f64,
    reps: usize,
    visual: Option<&dyn crate::robot::files::FileSource>,
) -> Result<Value> {
    use crate::robot::{files::bundled_files, import, Format, ImportOptions, BUNDLED};
    let (_, _, path, text) = BUNDLED[0];
    let dir = path.rsplit_once('/').map_or("", |(d, _)| d);
    let opts = ImportOptions { file: path, base_dir: dir, files: Some(bundled_files()), ..Default::default() };
    let hand = import(Format::Urdf, text, &opts)?;
    let hulls = hand.model.links.iter().flat_map(|l| &l.collision).filter(|g| g.hull.is_some()).count();
    if hulls == 0 {
        return Err(crate::Error::numerical("bench", "the Allegro's collision meshes were not read"));
    }
    let mut n = 0usize;
    let import_ms = median_ms(clock, 3, reps.max(1), &mut || {
        n += import(Format::Urdf, text, &opts).map(|h| h.model.nq()).unwrap_or(0);
    });
    // The visual meshes as the page reads them to draw, each file once (its files come by
    // fetch instead).
    let mut visual_files: Vec<String> = vec![];
    for f in hand.model.links.iter().flat_map(|l| &l.visual).filter_map(|g| g.mesh.clone()) {
        if !visual_files.contains(&f) {
            visual_files.push(f);
        }
    }
    let read_visual = |files: &dyn crate::robot::files::FileSource| -> Result<usize> {
        let mut triangles = 0;
        for f in &visual_files {
            let bytes =
                files.read(f, crate::limits::MAX_MESH_BYTES).map_err(|e| crate::Error::parse(format!("{f}: {e}")))?;
            let format = crate::interaction::robot_hands::mesh_format(f)?;
            let raw = crate::mesh::read::read_mesh_to_draw(&bytes, format, f)?;
            triangles += crate::viz::robot::flat_mesh(&raw).positions.len() / 3;
        }
        Ok(triangles)
    };
    let with_visual = match visual {
        Some(files) => {
            // Run from the repository's root, where `models/hands` is.
            read_visual(files).map_err(|e| crate::Error::parse(format!("bench --robot reads the visual meshes from the repository's models/hands (run it from the repository's root): {e}")))?;
            let ms = median_ms(clock, 1, reps.clamp(1, 20), &mut || {
                n += import(Format::Urdf, text, &opts).map(|h| h.model.nq()).unwrap_or(0);
                n += read_visual(files).unwrap_or(0);
            });
            Some(ms)
        }
        None => None,
    };
    std::hint::black_box(n);
    let tips: Vec<Value> = ["link_3.0_tip", "link_7.0_tip", "link_11.0_tip", "link_15.0_tip"]
        .iter()
        .map(|l| json!({ "link": l, "point": [0, 0, 0] }))
        .collect();
    let allegro = Scene::from_value(&json!({
        "version": 1,
        "hand": { "urdf": path },
        "q": [0.0, 0.3, 0.3, 0.3, 0.0, 0.3, 0.3, 0.3, 0.0, 0.3, 0.3, 0.3, 0.5, 0.3, 0.3, 0.3],
        "contacts": tips,
    }))?;
    let mut para = Scene::new(HandSpec::Builtin("paradigmatic".into()));
    para.q = Some(vec![0.3; 20]);
    para.contacts =
        (0..4).map(|f| ContactSpec { finger: f, place: ContactPlace::Tip, kind: ContactType::HardFinger }).collect();
    let time = |s: &Scene| -> Result<f64> {
        crate::report::analyze(s)?;
        let mut sink = 0usize;
        let ms = median_ms(clock, 2, reps.max(1), &mut || {
            sink += crate::report::analyze(s).map(|r| r.grasp.nq()).unwrap_or(0);
        });
        std::hint::black_box(sink);
        Ok(ms)
    };
    let allegro_ms = time(&allegro)?;
    let para_ms = time(&para)?;
    let mut out = json!({
        "robot_import_allegro_urdf_ms": import_ms,
        "robot_import_allegro_urdf_with_visual_meshes_ms": with_visual,
        "robot_analyze_allegro_4tips_ms": allegro_ms,
        "robot_analyze_paradigmatic_4tips_ms": para_ms,
    });
    if let (Some(o), Value::Object(c)) = (out.as_object_mut(), robot_closing_benchmarks(clock, reps)?) {
        o.extend(c);
    }
    Ok(out)
}

/// A UV sphere of `radius` about the origin: `n_lon` meridians, `n_lat` parallels bands
/// (`2 n_lon (n_lat - 1)` triangles, wound outward; 100 x 51 gives 10,000).
pub fn uv_sphere(radius: f64, n_lon: usize, n_lat: usize) -> crate::mesh::RawMesh {
    use crate::math::Vec3;
    use std::f64::consts::PI;
    let (n_lon, n_lat) = (n_lon.max(3), n_lat.max(2));
    let mut vertices = vec![Vec3::new(0.0, 0.0, radius)];
    for i in 1..n_lat {
        let th = PI * i as f64 / n_lat as f64;
        for j in 0..n_lon {
            let ph = 2.0 * PI * j as f64 / n_lon as f64;
            vertices.push(Vec3::new(th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos()) * radius);
        }
    }
    vertices.push(Vec3::new(0.0, 0.0, -radius));
    let south = (vertices.len() - 1) as u32;
    let at = |i: usize, j: usize| (1 + (i - 1) * n_lon + j % n_lon) as u32;
    let mut triangles = vec![];
    for j in 0..n_lon {
        triangles.push([0, at(1, j), at(1, j + 1)]);
        triangles.push([south, at(n_lat - 1, j + 1), at(n_lat - 1, j)]);
    }
    for i in 1..n_lat - 1 {
        for j in 0..n_lon {
            triangles.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
            triangles.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
        }
    }
    crate::mesh::RawMesh { vertices, triangles }
}

/// The Allegro hand (bundled) at a slightly flexed posture with the sphere the engine
/// places between its fingers, analytic and as a UV sphere of 10,000 triangles
/// (`uv_sphere(r, 100, 51)`) of the same radius: the scenes of
/// [`robot_closing_benchmarks`].
pub fn allegro_sphere_scenes() -> Result<(Scene, Scene)> {
    use crate::mesh::{MeshFormat, MeshGeometry, MeshObject, MeshSource};
    use crate::scene::{ObjectSpec, Shape, Solid};
    let (_, _, path, _) = crate::robot::BUNDLED[0];
    let q = [0.0, 0.2, 0.2, 0.2, 0.0, 0.2, 0.2, 0.2, 0.0, 0.2, 0.2, 0.2, 1.2, 0.3, 0.2, 0.2];
    let analytic = Scene::from_value(&json!({
        "version": 1, "hand": { "urdf": path }, "q": q, "object": { "shape": "sphere" },
    }))?;
    let ObjectSpec::Solid(sphere) = analytic.object.clone() else {
        return Err(crate::error::Error::numerical("bench", "the default object is not a solid"));
    };
    let geometry = MeshGeometry::new(uv_sphere(sphere.size[0], 100, 51), "uv sphere")?;
    let mut mesh = analytic.clone();
    mesh.object = ObjectSpec::Solid(Solid {
        shape: Shape::Mesh,
        size: vec![1.0],
        mesh: Some(std::sync::Arc::new(MeshObject::with_geometry(
            MeshSource::Text(String::new()),
            MeshFormat::Obj,
            geometry,
        ))),
        ..sphere
    });
    Ok((analytic, mesh))
}

/// Closing the Allegro hand (bundled, collision geometry with its fingertips' hulls) on
/// the sphere the engine places between its fingers: analytic, and as a UV sphere of
/// 10,000 triangles ([`allegro_sphere_scenes`]), by collision geometry and by segments.
pub fn robot_closing_benchmarks(clock: &dyn Fn() -> f64, reps: usize) -> Result<Value> {
    use crate::synthesis::{close_scene, CloseMode, CloseOptions};
    let (analytic, mesh) = allegro_sphere_scenes()?;
    let triangles = match &mesh.object {
        crate::scene::ObjectSpec::Solid(s) => s.mesh_geometry().map_or(0, |g| g.triangle_count()),
        _ => 0,
    };
    let shapes = CloseOptions::default();
    let segments = CloseOptions { collision_geometry: false, ..CloseOptions::default() };
    let reps = (reps / 20).clamp(3, 31);
    let time = |s: &Scene, o: &CloseOptions| -> Result<(f64, usize)> {
        let n = close_scene(s, &CloseMode::Joints, o)?.1.contacts.len();
        let mut sink = 0usize;
        let ms = median_ms(clock, 1, reps, &mut || {
            sink += close_scene(s, &CloseMode::Joints, o).map(|(_, c)| c.contacts.len()).unwrap_or(0);
        });
        std::hint::black_box(sink);
        Ok((ms, n))
    };
    let (mesh_ms, mesh_n) = time(&mesh, &shapes)?;
    let (sphere_ms, sphere_n) = time(&analytic, &shapes)?;
    let (mesh_seg_ms, _) = time(&mesh, &segments)?;
    let (sphere_seg_ms, _) = time(&analytic, &segments)?;
    Ok(json!({
        "robot_close_allegro_mesh_ms": mesh_ms,
        "robot_close_allegro_mesh_triangles": triangles,
        "robot_close_allegro_mesh_contacts": mesh_n,
        "robot_close_allegro_sphere_ms": sphere_ms,
        "robot_close_allegro_sphere_contacts": sphere_n,
        "robot_close_allegro_mesh_segments_ms": mesh_seg_ms,
        "robot_close_allegro_sphere_segments_ms": sphere_seg_ms,
    }))
}
