//! Closing robot hands with their collision geometry (`synthesis::collide`): contacts on
//! the object's surface with its inward normal, on the named link that touches.
// Native only: too slow for the wasm runner.
#![cfg(not(target_arch = "wasm32"))]

use serde_json::json;
use syngrasp::math::{Mat3, Mat4, Vec3};
use syngrasp::mesh::{icosphere, MeshFormat, MeshGeometry, MeshObject, MeshSource};
use syngrasp::scene::{ContactPlace, ObjectSpec, Shape, Solid};
use syngrasp::synthesis::{close_hand, close_scene, CloseMode, CloseOptions, Closure};
use syngrasp::{analyze, Scene};

const ALLEGRO: &str = "models/hands/allegro_hand_urdf/allegro_hand_right.urdf";

/// One finger: a revolute joint about y at the origin, a 100 mm link along z, a collision
/// sphere of radius `r` mm at the link's end (on link `l1`), and the leaf `tip` there.
fn one_finger_urdf(r: f64) -> String {
    format!(
        r#"<robot name="probe"><link name="palm"/>
        <link name="l1"><collision><origin xyz="0 0 0.1"/><geometry><sphere radius="{}"/></geometry></collision></link>
        <link name="tip"/>
        <joint name="j0" type="revolute"><parent link="palm"/><child link="l1"/><axis xyz="0 1 0"/>
          <limit lower="0" upper="1.5"/></joint>
        <joint name="t" type="fixed"><parent link="l1"/><child link="tip"/><origin xyz="0 0 0.1"/></joint></robot>"#,
        r / 1000.0
    )
}

fn sphere(center: Vec3, radius: f64) -> Solid {
    Solid { shape: Shape::Sphere, center, size: vec![radius], rotation: Mat3::identity(), mesh: None }
}

fn robot_scene(text: &str, q: Vec<f64>, object: serde_json::Value) -> Scene {
    Scene::from_value(&json!({"version": 1, "hand": {"urdf": "probe.urdf", "text": text}, "q": q, "object": object}))
        .unwrap()
}

#[test]
fn a_collision_sphere_touches_the_object_one_radius_before_the_segment() {
    let (r, big_r, theta): (f64, f64, f64) = (10.0, 20.0, 0.8);
    // The object's centre on the circle the link end sweeps, 100 mm from the joint.
    let c = Vec3::new(100.0 * theta.sin(), 0.0, 100.0 * theta.cos());
    let obj = json!({"shape": "sphere", "center": [c.x, c.y, c.z], "size": big_r});
    let scene = robot_scene(&one_finger_urdf(r), vec![0.0], obj);
    let (closed, closure) = close_scene(&scene, &CloseMode::Joints, &CloseOptions::default()).unwrap();
    assert_eq!(closure.contacts.len(), 1, "{closure:?}");
    let contact = &closure.contacts[0];
    let (name, local) = contact.named.clone().expect("a collision-shape contact names its link");
    assert_eq!(name, "l1");
    // The contact on the link (its frame) is on the object's surface, and the link's
    // sphere centre is one collision radius farther out.
    let q = closure.q[0];
    let tip = Vec3::new(100.0 * q.sin(), 0.0, 100.0 * q.cos());
    let tol = 1e-2;
    assert!(((contact.point - c).norm() - big_r).abs() < tol, "{:?}", contact.point);
    assert!(((tip - c).norm() - (big_r + r)).abs() < tol, "tip {tip:?}");
    assert!((local - Vec3::new(0.0, 0.0, 100.0)).norm() - r < tol, "{local:?}");
    // The closed angle: the chord from the object's centre to the sphere centre is R + r.
    let expected = theta - 2.0 * ((big_r + r) / 200.0).asin();
    assert!((q - expected).abs() < 1e-4, "q {q} expected {expected}");
    // The report puts the contact where the closing did, the normal towards the centre.
    let report = analyze(&closed).unwrap();
    let rc = &report.contacts[0];
    assert!((rc.point - contact.point).norm() < 1e-9);
    let towards = (c - rc.point).normalize();
    let n = rc.normal.unwrap();
    assert!((n - towards).norm() < 1e-6, "normal {n:?} towards {towards:?}");
    assert_eq!(closed.contacts[0].place, ContactPlace::Named { link: "l1".into(), point: local });

    // By the segment only (the toolbox's rule, bisected): the link itself reaches the
    // surface, at the angle where the centre is R from the link's line.
    let seg_opts = CloseOptions { collision_geometry: false, refine_bisections: 40, ..Default::default() };
    let (_, seg) = close_scene(&scene, &CloseMode::Joints, &seg_opts).unwrap();
    assert_eq!(seg.contacts.len(), 1);
    assert!(seg.contacts[0].named.is_none());
    let qs = seg.q[0];
    assert!((qs - (theta - (big_r / 100.0).asin())).abs() < 1e-6, "segment q {qs}");
    // At the segment's stop the link's end is about one collision radius deeper in than
    // at the shape's stop.
    let tip_s = Vec3::new(100.0 * qs.sin(), 0.0, 100.0 * qs.cos());
    let gap = (tip - c).norm() - (tip_s - c).norm();
    assert!((gap - r).abs() < 0.2 * r, "gap {gap}");
}

#[test]
fn links_without_collision_geometry_close_by_their_segment() {
    // Two fingers: one with a collision sphere, one without any geometry.
    let text = r#"<robot name="two"><link name="palm"/>
        <link name="a1"><collision><origin xyz="0 0 0.1"/><geometry><sphere radius="0.01"/></geometry></collision></link>
        <link name="a2"/><link name="b1"/><link name="b2"/>
        <joint name="ja" type="revolute"><parent link="palm"/><child link="a1"/><axis xyz="0 1 0"/><limit lower="0" upper="1.5"/></joint>
        <joint name="ta" type="fixed"><parent link="a1"/><child link="a2"/><origin xyz="0 0 0.1"/></joint>
        <joint name="jb" type="revolute"><parent link="palm"/><child link="b1"/><origin xyz="0 0.05 0"/><axis xyz="0 1 0"/><limit lower="0" upper="1.5"/></joint>
        <joint name="tb" type="fixed"><parent link="b1"/><child link="b2"/><origin xyz="0 0 0.1"/></joint></robot>"#;
    let c = Vec3::new(100.0 * 0.8f64.sin(), 25.0, 100.0 * 0.8f64.cos());
    let obj = json!({"shape": "cube", "center": [c.x, c.y, c.z], "size": [30, 90, 30]});
    let scene = robot_scene(text, vec![0.0, 0.0], obj);
    let (_, closure) = close_scene(&scene, &CloseMode::Joints, &CloseOptions::default()).unwrap();
    assert_eq!(closure.fingers_in_contact(), 2, "{closure:?}");
    let by_finger = |f: usize| closure.contacts.iter().find(|k| k.finger == f).unwrap();
    assert_eq!(by_finger(0).named.as_ref().map(|n| n.0.as_str()), Some("a1"));
    assert!(by_finger(1).named.is_none(), "the bare finger closes by its segment");
    // The sphere finger stops earlier (less closed) than the bare one.
    assert!(closure.q[0] < closure.q[1], "{:?}", closure.q);
}

/// The Allegro hand (bundled, its fingertips' collision mesh embedded), open, above a
/// sphere between its fingers.
fn allegro_on(object: serde_json::Value) -> Scene {
    let q = vec![0.0, 0.2, 0.2, 0.2, 0.0, 0.2, 0.2, 0.2, 0.0, 0.2, 0.2, 0.2, 1.2, 0.3, 0.2, 0.2];
    Scene::from_value(&json!({"version": 1, "hand": {"urdf": ALLEGRO}, "q": q, "object": object})).unwrap()
}

/// The Allegro hand on the sphere the engine places between its fingers
/// (`objects::default_placement`): the scene, the centre and the radius.
fn allegro_sphere() -> (Scene, Vec3, f64) {
    let scene = allegro_on(json!({"shape": "sphere"}));
    let ObjectSpec::Solid(s) = &scene.object else { panic!("not a solid") };
    let (c, r) = (s.center, s.size[0]);
    (scene, c, r)
}

fn closed(scene: &Scene, opts: &CloseOptions) -> Closure {
    close_scene(scene, &CloseMode::Joints, opts).unwrap().1
}

#[test]
fn allegro_closes_on_a_sphere_with_its_collision_geometry() {
    let (scene, c, big_r) = allegro_sphere();
    let model = syngrasp::grasp::resolve_hand(&scene.hand).unwrap();
    // The fingertips' collision mesh was read (embedded) into its hull.
    let tip = &model.links[model.link_index("link_3.0_tip").unwrap()];
    assert!(tip.collision.iter().any(|g| g.hull.as_ref().is_some_and(|h| h.points().len() >= 4)));
    let opts = CloseOptions::default();
    let closure = closed(&scene, &opts);
    assert!(closure.fingers_in_contact() >= 3, "{closure:?}");
    let kin = model.kinematics(&scene.pose, &closure.q).unwrap();
    for k in &closure.contacts {
        let (name, local) = k.named.clone().expect("every Allegro link has collision geometry");
        // On the sphere's surface, to the bisection's tolerance (and the hull's facets).
        let frame = kin.named_link_frame(&model, model.link_index(&name).unwrap()).unwrap();
        let w = (frame * local.push(1.0)).xyz();
        assert!((w - k.point).norm() < 1e-9);
        let d = (w - c).norm() - big_r;
        assert!(d.abs() < 0.05, "{name}: {d} mm from the surface");
        let n = k.normal.unwrap();
        assert!((n - (c - w).normalize()).norm() < 1e-3, "{name}: normal {n:?}");
    }
    // By segments only, the links close farther (their thickness does not stop them).
    let seg = closed(&scene, &CloseOptions { collision_geometry: false, refine_bisections: 30, ..opts });
    assert!(seg.contacts.iter().all(|k| k.named.is_none()));
    let total = |c: &Closure| c.q.iter().sum::<f64>();
    assert!(total(&seg) > total(&closure) + 0.1, "segments {} shapes {}", total(&seg), total(&closure));
}

#[test]
fn allegro_on_a_tessellated_sphere_matches_the_analytic_sphere() {
    let (analytic, c, big_r) = allegro_sphere();
    let raw = icosphere(big_r, 5);
    let n_tri = raw.triangles.len();
    let geom = MeshGeometry::new(raw, "icosphere").unwrap();
    let mut mesh_scene = analytic.clone();
    mesh_scene.object = ObjectSpec::Solid(Solid {
        shape: Shape::Mesh,
        center: c,
        size: vec![1.0],
        rotation: Mat3::identity(),
        mesh: Some(std::sync::Arc::new(MeshObject::with_geometry(
            MeshSource::Text(String::new()),
            MeshFormat::Obj,
            geom,
        ))),
    });
    // The faces are inside the sphere by at most R (1 - cos theta), theta the largest angle
    // between a face centre and its vertices (about 1.2 degrees at level 5).
    let eps = big_r * (1.0 - (1.3f64).to_radians().cos());
    let opts = CloseOptions::default();
    let a = closed(&analytic, &opts);
    let m = closed(&mesh_scene, &opts);
    assert!(n_tri > 10_000);
    assert_eq!(a.contacts.len(), m.contacts.len(), "analytic {a:?}\nmesh {m:?}");
    for (x, y) in a.contacts.iter().zip(&m.contacts) {
        assert_eq!(x.named.as_ref().map(|n| &n.0), y.named.as_ref().map(|n| &n.0));
        // A flat face of a link on a facet may touch anywhere on the facet: the points agree
        // to a facet's edge (the icosahedron's 63.4 degree edge split 32 times), the
        // normals to the facets' angle.
        let edge = big_r * (63.44f64 / 32.0).to_radians();
        assert!((x.point - y.point).norm() < edge, "{:?} vs {:?}", x.point, y.point);
        let d = (y.point - c).norm() - big_r;
        assert!(d < 0.05 && d > -eps - 0.05, "mesh contact {d} mm from the analytic surface");
        assert!((x.normal.unwrap() - y.normal.unwrap()).norm() < 0.05);
    }
    for (qa, qm) in a.q.iter().zip(&m.q) {
        assert!((qa - qm).abs() < 0.01, "{:?} vs {:?}", a.q, m.q);
    }
}

#[test]
fn close_hand_takes_the_model_directly() {
    // The library entry point (no scene): the same contact as close_scene.
    let text = one_finger_urdf(5.0);
    let h = syngrasp::robot::import(syngrasp::robot::Format::Urdf, &text, &Default::default()).unwrap();
    let c = Vec3::new(100.0 * 0.9f64.sin(), 0.0, 100.0 * 0.9f64.cos());
    let s = sphere(c, 15.0);
    let cl = close_hand(&h.model, &Mat4::identity(), &[0.0], &s, &[true], &CloseOptions::default()).unwrap();
    assert_eq!(cl.contacts.len(), 1);
    assert!(((cl.contacts[0].point - c).norm() - 15.0).abs() < 1e-2);
}

#[test]
fn a_default_cylinder_that_would_run_through_the_open_fingers_takes_another_axis() {
    // The Allegro at q = 0: its closing axes disagree, so the default axis is the approach
    // direction, along which a cylinder pierces the open fingers and shrank to 0.12 mm.
    let scene =
        Scene::from_value(&json!({"version": 1, "hand": {"urdf": ALLEGRO}, "object": {"shape": "cylinder"}})).unwrap();
    let ObjectSpec::Solid(solid) = &scene.object else { panic!("a solid: {:?}", scene.object) };
    assert!(solid.size[0] > 10.0, "radius {:?} mm", solid.size);
    let (_, closure) = close_scene(&scene, &CloseMode::Joints, &CloseOptions::default()).unwrap();
    assert!(closure.fingers_in_contact() >= 3, "{closure:?}");
}

/// One bundled hand's default closings: its name, the fingers whose tips the closing
/// moves, and per shape the fingers in contact, the contacts and force closure (the
/// report's `wrench_space.force_closure`).
type DefaultClosings = (&'static str, usize, Vec<(Shape, usize, usize, bool)>);

/// Each bundled hand at the page's default posture, closed on every default solid as the
/// page closes it.
fn bundled_default_closings() -> Vec<DefaultClosings> {
    use syngrasp::interaction::{page_defaults::default_solid, robot_hands::bundled_scene};
    syngrasp::robot::BUNDLED
        .iter()
        .map(|&(name, ..)| {
            let mut scene = bundled_scene(name).unwrap();
            scene.contacts.clear();
            let model = syngrasp::grasp::resolve_hand(&scene.hand).unwrap();
            let q = scene.q.clone().unwrap();
            // Closing on nothing: every closing joint to its limit.
            let active = syngrasp::synthesis::default_active_joints(&model, &scene.pose, &q).unwrap();
            let far = sphere(Vec3::new(1e6, 0.0, 0.0), 1.0);
            let free = close_hand(&model, &scene.pose, &q, &far, &active, &CloseOptions::default()).unwrap();
            let tips = |q: &[f64]| model.kinematics(&scene.pose, q).unwrap().fingertips();
            let moving = tips(&q).iter().zip(tips(&free.q)).filter(|(a, b)| (*a - b).norm() > 1.0).count();
            let shapes = [Shape::Sphere, Shape::Cube, Shape::Cylinder]
                .into_iter()
                .map(|shape| {
                    let d = default_solid(shape, &scene).unwrap();
                    let mut s = scene.clone();
                    s.object = ObjectSpec::Solid(Solid {
                        shape,
                        center: d.center,
                        size: d.size,
                        rotation: d.rotation,
                        mesh: None,
                    });
                    let (grasp, c) = close_scene(&s, &CloseMode::Joints, &CloseOptions::default()).unwrap();
                    let fc = c.contacts.len() > 1
                        && analyze(&grasp).unwrap().wrench_space.as_ref().is_some_and(|w| w.force_closure);
                    (shape, c.fingers_in_contact(), c.contacts.len(), fc)
                })
                .collect();
            (name, moving, shapes)
        })
        .collect()
}

#[test]
fn every_finger_pair_the_closing_moves_touches_each_default_solid() {
    let all = bundled_default_closings();
    eprintln!("{all:?}");
    for (name, moving, shapes) in &all {
        // Each joint closes the way its finger curls in, whatever sign its file gives its
        // flexion (the Barrett's are negative): three fingers or more move.
        assert!(*moving >= 3, "{name}: {moving} fingers move");
        for &(shape, fingers, contacts, _) in shapes {
            // Three fingers and three contacts: the solid sits where the closing fingertips
            // meet, not beside their paths.
            assert!(fingers >= 3 && contacts >= 3, "{name} {shape:?}: {fingers} fingers, {contacts} contacts");
        }
    }
    let force_closure = |name: &str, shape: Shape| {
        all.iter().find(|h| h.0 == name).and_then(|h| h.2.iter().find(|s| s.0 == shape)).is_some_and(|s| s.3)
    };
    // Where the fingers alone all push the solid towards the palm (the LEAP URDF), the
    // solid rests on the palm and the palm's touch is a contact; a cube or cylinder is
    // turned (about the direction to the palm, or tilted) until its faces and edges meet
    // the opposing fingers. The LEAP MJCF's open fingers are in any solid resting on its
    // palm at every size tried: its cube and cylinder are turned where they are, and its
    // sphere, which no turn changes, is the one default closing not in force closure.
    for name in ["allegro_right", "barrett", "leap_right_urdf", "leap_right_mjcf"] {
        for shape in [Shape::Sphere, Shape::Cube, Shape::Cylinder] {
            if name == "leap_right_mjcf" && shape == Shape::Sphere {
                continue;
            }
            assert!(force_closure(name, shape), "{name} {shape:?}: {all:?}");
        }
    }
}

#[test]
fn a_solid_against_the_palm_gives_a_palm_contact_with_zero_jacobian_rows() {
    use syngrasp::interaction::{page_defaults::default_solid, robot_hands::bundled_scene};
    let mut scene = bundled_scene("leap_right_urdf").unwrap();
    scene.contacts.clear();
    let d = default_solid(Shape::Sphere, &scene).unwrap();
    let solid = Solid { shape: Shape::Sphere, center: d.center, size: d.size, rotation: d.rotation, mesh: None };
    scene.object = ObjectSpec::Solid(solid.clone());
    let (grasp, closure) = close_scene(&scene, &CloseMode::Joints, &CloseOptions::default()).unwrap();
    let palm: Vec<_> = closure.contacts.iter().filter(|c| c.palm).collect();
    assert!(!palm.is_empty(), "{closure:?}");
    let model = syngrasp::grasp::resolve_hand(&scene.hand).unwrap();
    for c in &palm {
        // On a link no joint moves, on the sphere's surface, pushing towards its centre.
        let (name, _) = c.named.as_ref().unwrap();
        let link = model.links.iter().find(|l| &l.name == name).unwrap();
        assert!(link.attach.is_none(), "{name}");
        assert!(((c.point - solid.center).norm() - solid.size[0]).abs() < 1e-2, "{c:?}");
        let n = c.normal.unwrap();
        assert!(n.dot(&(solid.center - c.point).normalize()) > 0.999, "{c:?}");
    }
    // The palm is not a finger (its placeholder finger 0 is not counted), and its contact
    // rows of J are zero.
    let mut palm_only = closure.clone();
    palm_only.contacts.retain(|c| c.palm);
    assert_eq!(palm_only.fingers_in_contact(), 0);
    let g = syngrasp::grasp::Grasp::from_scene(&grasp).unwrap();
    let i = g.contacts.iter().position(|c| c.palm).unwrap();
    assert!(g.j.rows(3 * i, 3).iter().all(|&x| x == 0.0));
    let r = analyze(&grasp).unwrap();
    assert!(r.wrench_space.as_ref().is_some_and(|w| w.force_closure));
    // The page's contact list tells a palm contact from a finger link's.
    let state = serde_json::to_value(syngrasp::interaction::Session::open(grasp).unwrap().state()).unwrap();
    let listed = state["contacts"].as_array().unwrap();
    assert_eq!(listed.iter().filter(|c| c["palm"] == true).count(), palm.len(), "{listed:?}");
    for c in listed {
        let link = model.links.iter().find(|l| Some(l.name.as_str()) == c["link_name"].as_str()).unwrap();
        assert_eq!(c["palm"] == true, link.attach.is_none(), "{c}");
    }
}

#[test]
fn a_solid_pressed_into_the_palm_gives_no_palm_contact_inside_it() {
    // As a finger link that starts inside: no contact at a point within the object.
    use syngrasp::interaction::{page_defaults::default_solid, robot_hands::bundled_scene};
    let mut scene = bundled_scene("leap_right_urdf").unwrap();
    scene.contacts.clear();
    let d = default_solid(Shape::Sphere, &scene).unwrap();
    let mut solid = Solid { shape: Shape::Sphere, center: d.center, size: d.size, rotation: d.rotation, mesh: None };
    scene.object = ObjectSpec::Solid(solid.clone());
    let (_, rested) = close_scene(&scene, &CloseMode::Joints, &CloseOptions::default()).unwrap();
    let palm = rested.contacts.iter().find(|c| c.palm).expect("a palm contact where the sphere rests");
    // 3 mm further into the palm, along the palm's push.
    solid.center -= palm.normal.unwrap() * 3.0;
    scene.object = ObjectSpec::Solid(solid.clone());
    let (_, pressed) = close_scene(&scene, &CloseMode::Joints, &CloseOptions::default()).unwrap();
    assert!(pressed.contacts.iter().all(|c| !c.palm), "{:?}", pressed.contacts);
    for c in &pressed.contacts {
        assert!((c.point - solid.center).norm() > solid.size[0] - 1e-2, "{c:?}");
    }
}

#[test]
fn a_default_solid_clears_the_palm_and_the_open_fingers() {
    // A default solid starts inside neither the palm nor the open fingers (a solid rested
    // on the palm is kept only where the fingers leave it free): closing blocks no link.
    use syngrasp::interaction::{page_defaults::default_solid, robot_hands::bundled_scene};
    for (name, ..) in syngrasp::robot::BUNDLED {
        let scene = bundled_scene(name).unwrap();
        for shape in [Shape::Sphere, Shape::Cube, Shape::Cylinder] {
            let d = default_solid(shape, &scene).unwrap();
            let solid = Solid { shape, center: d.center, size: d.size, rotation: d.rotation, mesh: None };
            let model = syngrasp::grasp::resolve_hand(&scene.hand).unwrap();
            let opts = CloseOptions::default();
            let det = syngrasp::synthesis::collide::Detector::new(&model, &solid, &opts).unwrap();
            let deepest = det.palm_hits(&scene.pose, 1e3).iter().map(|h| h.distance).fold(f64::INFINITY, f64::min);
            // The palm-only detector the placement uses sees the same palm.
            let palm_only = syngrasp::synthesis::collide::Detector::palm_only(&model, &solid, &opts).unwrap();
            let seen = |d: &syngrasp::synthesis::collide::Detector| {
                d.palm_hits(&scene.pose, 1e3).into_iter().map(|h| (h.named, h.point, h.distance)).collect::<Vec<_>>()
            };
            assert_eq!(seen(&palm_only), seen(&det), "{name} {shape:?}");
            // Resting on the palm (half the contact tolerance away) or clear of it.
            assert!(deepest >= 0.0, "{name} {shape:?}: {deepest} mm");
            // Never inside the open fingers: closing blocks no link.
            assert!(
                !det.shapes_within(&scene.pose, scene.q.as_ref().unwrap(), -opts.contact_tolerance),
                "{name} {shape:?}"
            );
            let mut s = scene.clone();
            s.contacts.clear();
            s.object = ObjectSpec::Solid(solid.clone());
            let (_, closure) = close_scene(&s, &CloseMode::Joints, &opts).unwrap();
            assert!(closure.blocked_inside.is_empty(), "{name} {shape:?}: {:?}", closure.blocked_inside);
        }
    }
}

#[test]
fn closing_a_robot_hand_from_the_scene_default_posture_starts_inside_its_limits() {
    // No `q`: the scene's zeros, where the Allegro thumb's rotation (joint_12.0, limits
    // [0.263, 1.396]) is outside its range. Closing starts from zero clamped into the
    // limits, as the page's "Open hand" does.
    let scene =
        Scene::from_value(&json!({"version": 1, "hand": {"urdf": ALLEGRO}, "object": {"shape": "sphere"}})).unwrap();
    let model = syngrasp::grasp::resolve_hand(&scene.hand).unwrap();
    let (closed, closure) = close_scene(&scene, &CloseMode::Joints, &CloseOptions::default()).unwrap();
    let thumb = model.joint_names.iter().position(|n| n == "joint_12.0").unwrap();
    assert!((closure.q[thumb] - model.limits[thumb].0).abs() < 1e-12, "{:?}", closure.q);
    let q = closed.q.unwrap();
    assert!(q.iter().zip(&model.limits).all(|(&x, &(lo, hi))| (lo..=hi).contains(&x)), "{q:?}");
    assert!(closure.fingers_in_contact() >= 2, "{closure:?}");
    // The Barrett flat open at zero closes its fingers upwards (negative angles) and
    // grasps its default sphere with all three.
    let barrett = Scene::from_value(&json!({"version": 1, "hand": {"urdf": "models/hands/barrett_hand_urdf/bhand_model.urdf"}, "object": {"shape": "sphere"}}))
        .unwrap();
    let model = syngrasp::grasp::resolve_hand(&barrett.hand).unwrap();
    let (_, c) = close_scene(&barrett, &CloseMode::Joints, &CloseOptions::default()).unwrap();
    assert_eq!(c.fingers_in_contact(), 3, "{c:?}");
    for (name, &x) in model.joint_names.iter().zip(&c.q) {
        if !name.ends_with("prox_joint") {
            assert!(x < 0.0, "{name} at {x}");
        }
    }
}

/// The planner on a robot description puts the object where its default placement would
/// (the wrist's `-z`, the toolbox hands' rule, is behind the Allegro's palm): every
/// pregrasp has the object at the same place in the hand, turned, and the sphere, the same
/// in every turn, is held in every one.
#[test]
fn the_planner_puts_the_object_at_a_robot_hands_grasp_point() {
    use syngrasp::synthesis::planner::{grasp_point, hand_defaults, hand_defaults_with, PregraspTarget};
    use syngrasp::synthesis::{Planner, PlannerOptions};
    let scene = allegro_on(json!({"shape": "sphere"}));
    let ObjectSpec::Solid(solid) = &scene.object else { panic!("not a solid") };
    let model = syngrasp::grasp::resolve_hand(&scene.hand).unwrap();
    let defaults = hand_defaults(&model, scene.q.as_deref()).unwrap();
    assert_eq!(defaults.distance, 0.0, "{}", defaults.source);
    assert_eq!(defaults.target, PregraspTarget::GraspPoint);
    let target = grasp_point(&model, &defaults.q_init, solid, 0.0).unwrap();
    // The scene's sphere is placed by the same rule at the identity pose.
    assert!((target - solid.center).norm() < 1e-9, "{target:?} vs {:?}", solid.center);
    let mut planner = Planner::new(&scene, PlannerOptions { pregrasps: 6, ..Default::default() }).unwrap();
    planner.run().unwrap();
    for c in planner.candidates() {
        let inverse = c.pose.try_inverse().unwrap();
        let in_hand = (inverse * solid.center.push(1.0)).xyz();
        assert!((in_hand - target).norm() < 1e-9, "pregrasp {}: {in_hand:?}", c.pregrasp);
        assert!(c.force_closure && c.fingers_in_contact >= 3, "pregrasp {}: {c:?}", c.pregrasp);
    }
    assert!((planner.result().cloud_distance - target.norm()).abs() < 1e-9);
    // `centering` set: the other hands' rule, with their default distance.
    let opts = PlannerOptions { pregrasps: 1, centering: Some(false), ..Default::default() };
    let plan = Planner::new(&scene, opts).unwrap().result();
    let d = 0.1 * syngrasp::synthesis::planner::hand_size(&model);
    assert!((plan.distance - d).abs() < 1e-9 && (plan.cloud_distance - solid.radius() - d).abs() < 1e-9);
    let asked = hand_defaults_with(&model, scene.q.as_deref(), Some(true)).unwrap();
    assert_eq!((asked.target, asked.centering), (PregraspTarget::WristAxis, true));
    assert!((asked.distance - d).abs() < 1e-9, "{}", asked.source);
    // A larger object backs off from the wrist by its excess radius, and `D` adds to it.
    let bigger = Solid { size: vec![solid.size[0] + 10.0], ..solid.clone() };
    let out = grasp_point(&model, &defaults.q_init, &bigger, 5.0).unwrap();
    assert!((out.norm() - target.norm() - 15.0).abs() < 1e-9, "{out:?} vs {target:?}");
}

/// A ray picks the first point of a robot hand's collision surface: on the collision sphere
/// at the link's end, one radius before its centre along the ray, with the outward normal,
/// in the link's frame as a contact `{"link", "point"}` takes it; turned by the joint, the
/// same ray meets the turned sphere; a ray that misses every shape picks nothing.
#[test]
fn a_ray_picks_a_robot_hands_collision_surface_in_the_links_frame() {
    use syngrasp::grasp::Grasp;
    use syngrasp::viz::pick_surface;
    let r = 10.0;
    let scene =
        robot_scene(&one_finger_urdf(r), vec![0.0], json!({"shape": "sphere", "center": [0, 300, 0], "size": 5}));
    let g = Grasp::from_scene(&scene).unwrap();
    let l1 = g.model.links.iter().position(|l| l.name == "l1").unwrap();
    // From +x towards the sphere's centre (100 mm up z), 3 mm off its axis in y.
    let off = 3.0;
    let pick = pick_surface(&g, &Vec3::new(500.0, off, 100.0), &Vec3::new(-2.0, 0.0, 0.0)).expect("a hit");
    assert_eq!(pick.link, l1);
    let x = (r * r - off * off).sqrt();
    assert!((pick.point - Vec3::new(x, off, 100.0)).norm() < 1e-9, "{:?}", pick.point);
    assert!((pick.depth - (500.0 - x)).abs() < 1e-9, "depth {}", pick.depth);
    assert!((pick.normal - Vec3::new(x, off, 0.0) / r).norm() < 1e-9, "{:?}", pick.normal);
    // The link's frame is the joint's (at the palm's origin, q = 0: the world's).
    assert!((pick.local - pick.point).norm() < 1e-9);
    // Turned by 0.5 rad about y: the sphere's centre moves to (100 sin q, 0, 100 cos q);
    // the picked point, taken back to the link's frame, is on the sphere about (0, 0, 100).
    let q = 0.5f64;
    let turned =
        robot_scene(&one_finger_urdf(r), vec![q], json!({"shape": "sphere", "center": [0, 300, 0], "size": 5}));
    let g = Grasp::from_scene(&turned).unwrap();
    let c = Vec3::new(100.0 * q.sin(), 0.0, 100.0 * q.cos());
    let pick = pick_surface(&g, &(c + Vec3::new(0.0, 0.0, 400.0)), &-Vec3::z()).expect("a hit from above");
    assert!((pick.point - (c + Vec3::new(0.0, 0.0, r))).norm() < 1e-9, "{:?}", pick.point);
    assert!(((pick.local - Vec3::new(0.0, 0.0, 100.0)).norm() - r).abs() < 1e-9, "{:?}", pick.local);
    assert!(pick_surface(&g, &(c + Vec3::new(0.0, 2.0 * r, 400.0)), &-Vec3::z()).is_none(), "a ray beside the sphere");
    assert!(pick_surface(&g, &c, &Vec3::zeros()).is_none(), "no direction");
    // A box turned by its geometry's origin (45 degrees about z): the ray meets the turned
    // face, |x| + |y| = 10 sqrt 2 mm about the box's centre, with that face's normal.
    let boxed = one_finger_urdf(r).replace(
        r#"<collision><origin xyz="0 0 0.1"/><geometry><sphere radius="0.01"/></geometry></collision>"#,
        r#"<collision><origin xyz="0 0 0.1" rpy="0 0 0.7853981633974483"/><geometry><box size="0.02 0.02 0.02"/></geometry></collision>"#,
    );
    assert!(boxed.contains("<box"), "the sphere was replaced");
    let g = Grasp::from_scene(&robot_scene(
        &boxed,
        vec![0.0],
        json!({"shape": "sphere", "center": [0, 300, 0], "size": 5}),
    ))
    .unwrap();
    let pick = pick_surface(&g, &Vec3::new(500.0, 2.0, 100.0), &-Vec3::x()).expect("a hit on the box");
    let x = 10.0 * 2f64.sqrt() - 2.0;
    assert!((pick.point - Vec3::new(x, 2.0, 100.0)).norm() < 1e-9, "{:?}", pick.point);
    assert!((pick.normal - Vec3::new(1.0, 1.0, 0.0).normalize()).norm() < 1e-9, "{:?}", pick.normal);
    // From inside the box: no hit.
    assert!(pick_surface(&g, &Vec3::new(0.0, 0.0, 100.0), &-Vec3::x()).is_none(), "the eye inside a shape");
    // A click picks the box; the drawn object in front of it hides it, one behind does not.
    use syngrasp::viz::{link_lines, pick as pick_at, Picked};
    let (eye, ray) = (Vec3::new(500.0, 2.0, 100.0), -Vec3::x());
    let lines = link_lines(&g);
    let at = |x: f64| sphere(Vec3::new(x, 2.0, 100.0), 20.0);
    assert!(matches!(pick_at(&g, &lines, &eye, &ray, 2.5, None), Some(Picked::Surface(_))));
    assert_eq!(pick_at(&g, &lines, &eye, &ray, 2.5, Some(&at(300.0))), None, "the object in front");
    match pick_at(&g, &lines, &eye, &ray, 2.5, Some(&at(-300.0))) {
        Some(Picked::Surface(p)) => assert!((p.point - Vec3::new(x, 2.0, 100.0)).norm() < 1e-9),
        other => panic!("the object behind the hand hides nothing: {other:?}"),
    }
}

/// A description opened with its files (the page's "Load hand…") keeps its collision
/// meshes from parse to parse of its scene, as the bundled copy does: the same hulls, so
/// the same closing; without the files, or for another text, the links have none.
#[test]
fn an_opened_description_finds_the_files_opened_with_it() {
    use syngrasp::robot::opened;
    let dir = std::path::Path::new(ALLEGRO).parent().unwrap();
    let text = std::fs::read_to_string(ALLEGRO).unwrap();
    let hulls = |scene: &Scene| {
        let model = syngrasp::grasp::resolve_hand(&scene.hand).unwrap();
        model.links.iter().flat_map(|l| &l.collision).filter(|g| g.hull.is_some()).count()
    };
    let inline = |text: &str| {
        Scene::from_value(&json!({"version": 1, "hand": {"urdf": "allegro_hand_right.urdf", "text": text}})).unwrap()
    };
    opened::clear();
    assert_eq!(hulls(&inline(&text)), 0, "no files: no hull");
    // Opened as a folder: the paths from the folder's root, the description in `allegro/`.
    opened::open("allegro_hand_right.urdf", &text, "allegro/");
    let collision = dir.join("meshes/collision/link_tip.obj");
    opened::add("allegro/meshes/collision/link_tip.obj", std::fs::read(&collision).unwrap()).unwrap();
    // A file of the same name elsewhere in the folder: the description's own is found by its path.
    opened::add("other/meshes/collision/link_tip.obj", b"not a mesh".to_vec()).unwrap();
    let bundled = hulls(&allegro_on(json!({"shape": "sphere"})));
    assert!(bundled >= 4, "the bundled Allegro has its fingertip hulls ({bundled})");
    let scene = inline(&text);
    assert_eq!(hulls(&scene), bundled, "the opened description has the same hulls");
    // Each edit parses the scene again: it still finds them.
    let again = Scene::from_value(&scene.to_value()).unwrap();
    assert_eq!(hulls(&again), bundled);
    assert_eq!(hulls(&inline(&text.replace("allegro", "allegro "))), 0, "another text does not take them");
    opened::clear();
}
