//! Grasp synthesis: contact detection against hand-computed intersections, closing the
//! hand, the planner (reproducibility, ranking directions, the paper's Table II
//! magnitudes, force-closure grasps of the three solids), and the `plan` / `close`
//! commands.
// Native only: it reads files, spawns processes or is too slow for the wasm runner.
#![cfg(not(target_arch = "wasm32"))]

use syngrasp::analysis::quality::QualityIndex;
use syngrasp::math::{axis_angle, homogeneous, Mat, Mat3, Mat4, Vec3};
use syngrasp::scene::{ObjectSpec, Shape, Solid};
use syngrasp::synthesis::planner::{apply_offset, evaluate_offset, hand_defaults, pregrasp_pose, Planner};
use syngrasp::synthesis::*;
use syngrasp::Scene;

fn solid(shape: Shape, center: Vec3, size: Vec<f64>, rotation: Mat3) -> Solid {
    Solid { shape, center, size, rotation, mesh: None }
}

fn scene(hand: &str, object: &str) -> Scene {
    Scene::from_json(&format!(r#"{{"version": 1, "hand": {{"model": "{hand}"}}, "object": {object}}}"#)).unwrap()
}

/// The paper's Table II object: a 50 mm cube at [Roty(-pi/6), (-10, 60, -40)].
fn table2_scene() -> Scene {
    scene(
        "three_fingered",
        r#"{"shape": "cube", "center": [-10, 60, -40], "size": 50,
            "rotation": [[0.8660254037844387, 0, -0.49999999999999994], [0, 1, 0],
                         [0.49999999999999994, 0, 0.8660254037844387]]}"#,
    )
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

/// The cube enlarged by the toolbox's 3 mm (`SGlinkIntersection`: `dim + 3`).
fn enlarged(cube: &Solid) -> Solid {
    Solid { size: cube.size.iter().map(|s| s + 3.0).collect(), ..cube.clone() }
}

// ---------------------------------------------------------------------------------------
// Contact detection
// ---------------------------------------------------------------------------------------

#[test]
fn segment_sphere_intersections_match_hand_computation() {
    let s = solid(Shape::Sphere, Vec3::new(1.0, 2.0, 3.0), vec![10.0], Mat3::identity());
    let c = s.center;
    // Along a diameter: entry at x = -10, half way.
    let h = segment_hit(&(c + Vec3::new(-20.0, 0.0, 0.0)), &c, &s, 0.0).unwrap();
    assert!(close(h.alpha, 0.5, 1e-12) && !h.starts_inside);
    // A chord at height 5: entry at x = -sqrt(75).
    let h = segment_hit(&(c + Vec3::new(-20.0, 5.0, 0.0)), &(c + Vec3::new(20.0, 5.0, 0.0)), &s, 0.0).unwrap();
    assert!(close(h.alpha, (20.0 - 75f64.sqrt()) / 40.0, 1e-12));
    // Passing 11 away, and stopping short.
    assert!(segment_hit(&(c + Vec3::new(-20.0, 11.0, 0.0)), &(c + Vec3::new(20.0, 11.0, 0.0)), &s, 0.0).is_none());
    assert!(segment_hit(&(c + Vec3::new(-30.0, 0.0, 0.0)), &(c + Vec3::new(-15.0, 0.0, 0.0)), &s, 0.0).is_none());
    // Starting inside.
    let h = segment_hit(&c, &(c + Vec3::new(20.0, 0.0, 0.0)), &s, 0.0).unwrap();
    assert!(h.starts_inside && h.alpha == 0.0);
    // A margin enlarges the radius: entry at x = -12 of a segment from -20 to 0.
    let h = segment_hit(&(c + Vec3::new(-20.0, 0.0, 0.0)), &c, &s, 2.0).unwrap();
    assert!(close(h.alpha, 0.4, 1e-12));
}

#[test]
fn segment_cube_intersections_use_the_toolbox_margin() {
    let r = axis_angle(&Vec3::z(), std::f64::consts::FRAC_PI_6);
    let s = solid(Shape::Cube, Vec3::new(1.0, 2.0, 3.0), vec![50.0], r);
    let w = |x: f64, y: f64, z: f64| s.center + r * Vec3::new(x, y, z);
    let opts = ContactOptions::default();
    let m = opts.margin(Shape::Cube);
    assert_eq!(m, 1.5, "SGlinkIntersection tests the cube with dim + 3");
    assert_eq!(ContactOptions::default().margin(Shape::Sphere), 0.0);
    assert_eq!(ContactOptions::default().margin(Shape::Cylinder), 0.0);
    // Along the local x axis toward the +x face: the enlarged face is at 26.5.
    let h = segment_hit(&w(40.0, 0.0, 0.0), &w(20.0, 0.0, 0.0), &s, m).unwrap();
    assert!(close(h.alpha, (40.0 - 26.5) / 20.0, 1e-12));
    let p = w(40.0, 0.0, 0.0) + (w(20.0, 0.0, 0.0) - w(40.0, 0.0, 0.0)) * h.alpha;
    assert!(close(s.signed_distance(&p), 1.5, 1e-9), "the hit lies on the enlarged surface");
    // Without margin the face is at 25.
    let h = segment_hit(&w(40.0, 0.0, 0.0), &w(20.0, 0.0, 0.0), &s, 0.0).unwrap();
    assert!(close(h.alpha, 0.75, 1e-12));
    // Passing 26 from the centre hits only the enlarged cube; 27 misses both.
    let h = segment_hit(&w(40.0, 26.0, 0.0), &w(-40.0, 26.0, 0.0), &s, m).unwrap();
    assert!(close(h.alpha, (40.0 - 26.5) / 80.0, 1e-12));
    assert!(segment_hit(&w(40.0, 26.0, 0.0), &w(-40.0, 26.0, 0.0), &s, 0.0).is_none());
    assert!(segment_hit(&w(40.0, 27.0, 0.0), &w(-40.0, 27.0, 0.0), &s, m).is_none());
    // A diagonal entry, computed per slab: x enters at t = 13.5 / 80 = 0.16875, y at
    // t = 13.5 / 40 = 0.3375 (the later one is the entry), z is always inside.
    let (a, b) = (w(40.0, 40.0, 0.0), w(-40.0, 0.0, 0.0));
    let h = segment_hit(&a, &b, &s, m).unwrap();
    assert!(close(h.alpha, (40.0 - 26.5) / 40.0, 1e-12));
}

#[test]
fn segment_cylinder_intersections_include_the_caps() {
    let r = axis_angle(&Vec3::new(1.0, 1.0, 0.0).normalize(), 0.7);
    let s = solid(Shape::Cylinder, Vec3::new(-5.0, 4.0, 2.0), vec![10.0, 40.0], r);
    let w = |x: f64, y: f64, z: f64| s.center + r * Vec3::new(x, y, z);
    // Through the side: radius 10 from 30 to 0.
    let h = segment_hit(&w(30.0, 0.0, 0.0), &w(0.0, 0.0, 0.0), &s, 0.0).unwrap();
    assert!(close(h.alpha, 20.0 / 30.0, 1e-12));
    // Through the top cap at z = 20 (the toolbox tests the lateral surface only).
    let h = segment_hit(&w(3.0, 4.0, 50.0), &w(3.0, 4.0, 0.0), &s, 0.0).unwrap();
    assert!(close(h.alpha, 0.6, 1e-12));
    // Above the cap, and beside the cylinder.
    assert!(segment_hit(&w(30.0, 0.0, 25.0), &w(0.0, 0.0, 25.0), &s, 0.0).is_none());
    assert!(segment_hit(&w(30.0, 11.0, 0.0), &w(-30.0, 11.0, 0.0), &s, 0.0).is_none());
    // A chord at y = 6: entry at x = 8.
    let h = segment_hit(&w(30.0, 6.0, 0.0), &w(-30.0, 6.0, 0.0), &s, 0.0).unwrap();
    assert!(close(h.alpha, 22.0 / 60.0, 1e-12));
}

#[test]
fn toolbox_hit_semantics_for_replays() {
    // SGintSegSph: a link whose end is inside the sphere hits at its end (alpha = 1); the
    // default reports where it enters (x = -10 of a segment from -20 to 5: 0.4).
    let s = solid(Shape::Sphere, Vec3::zeros(), vec![10.0], Mat3::identity());
    let (a, b) = (Vec3::new(-20.0, 0.0, 0.0), Vec3::new(5.0, 0.0, 0.0));
    assert_eq!(segment_hit_toolbox(&a, &b, &s, 0.0), Some(1.0));
    assert!(close(segment_hit(&a, &b, &s, 0.0).unwrap().alpha, 0.4, 1e-12));
    // Both agree on a chord through the sphere.
    let (a, b) = (Vec3::new(-20.0, 5.0, 0.0), Vec3::new(20.0, 5.0, 0.0));
    assert!(close(segment_hit_toolbox(&a, &b, &s, 0.0).unwrap(), segment_hit(&a, &b, &s, 0.0).unwrap().alpha, 1e-12));
    // SGintSegCube on a segment starting inside: the exit point (x = 26.5 of 0 -> 40).
    let c = solid(Shape::Cube, Vec3::zeros(), vec![50.0], Mat3::identity());
    let (a, b) = (Vec3::zeros(), Vec3::new(40.0, 0.0, 0.0));
    assert!(close(segment_hit_toolbox(&a, &b, &c, 1.5).unwrap(), 26.5 / 40.0, 1e-12));
    assert!(segment_hit(&a, &b, &c, 1.5).unwrap().starts_inside);
    // SGintSegCyl tests the lateral surface only: an axial segment through the cap misses.
    let y = solid(Shape::Cylinder, Vec3::zeros(), vec![10.0, 40.0], Mat3::identity());
    let (a, b) = (Vec3::new(3.0, 4.0, 50.0), Vec3::new(3.0, 4.0, 0.0));
    assert_eq!(segment_hit_toolbox(&a, &b, &y, 0.0), None);
    assert!(segment_hit(&a, &b, &y, 0.0).is_some());
    // On the Table II cube the two semantics close the hand identically (no link starts
    // inside the cube there), so replayed toolbox pregrasps give the toolbox's contacts.
    let sc = table2_scene();
    let cube = match &sc.object {
        ObjectSpec::Solid(s) => s.clone(),
        _ => unreachable!(),
    };
    let base = syngrasp::hands::builtin("three_fingered").unwrap();
    let model = apply_offset(&base, &evaluate_offset(&base));
    let active = default_active_joints(&model, &Mat4::identity(), &[0.0; 8]).unwrap();
    let toolbox = CloseOptions {
        contact: ContactOptions { semantics: HitSemantics::Toolbox, ..Default::default() },
        ..Default::default()
    };
    for i in 0..8 {
        let t = i as f64;
        let pose = pregrasp_pose(&cube.center, cube.radius() + 25.0, 0.7 * t, 1.9 * t + 0.3, 2.3 * t);
        let a = close_hand(&model, &pose, &[0.0; 8], &cube, &active, &CloseOptions::default()).unwrap();
        let b = close_hand(&model, &pose, &[0.0; 8], &cube, &active, &toolbox).unwrap();
        assert_eq!(a, b, "pregrasp {i}");
    }
}

#[test]
fn contact_detection_on_the_links_of_a_finger() {
    // three_fingered at q = 0, wrist at the identity: finger 0's joints are (50, 0, 0),
    // (100, 0, 0), (150, 0, 0). A sphere of radius 10 at (125, 0, 0) meets link 1 at
    // x = 115, i.e. alpha = 0.3, and no other link.
    let model = syngrasp::hands::builtin("three_fingered").unwrap();
    let kin = model.kinematics(&Mat4::identity(), &[0.0; 8]).unwrap();
    let s = solid(Shape::Sphere, Vec3::new(125.0, 0.0, 0.0), vec![10.0], Mat3::identity());
    let hits = contact_detection(&kin, 0, &s, &ContactOptions::default());
    assert_eq!(hits.len(), 1);
    assert_eq!(hits[0].link, 1);
    assert!(close(hits[0].alpha, 0.3, 1e-12));
    assert!((hits[0].point - Vec3::new(115.0, 0.0, 0.0)).norm() < 1e-9);
    assert!(contact_detection(&kin, 1, &s, &ContactOptions::default()).is_empty());
    // Moving the sphere onto joint 1 (x = 100): link 0 enters at x = 90 (alpha 0.8) and
    // link 1 starts inside.
    let s = solid(Shape::Sphere, Vec3::new(100.0, 0.0, 0.0), vec![10.0], Mat3::identity());
    let hits = contact_detection(&kin, 0, &s, &ContactOptions::default());
    assert_eq!(hits.len(), 2);
    assert!(hits[0].link == 0 && close(hits[0].alpha, 0.8, 1e-12) && !hits[0].starts_inside);
    assert!(hits[1].link == 1 && hits[1].starts_inside);
}

// ---------------------------------------------------------------------------------------
// Closing
// ---------------------------------------------------------------------------------------

#[test]
fn default_closing_joints_reproduce_the_toolbox_masks() {
    let mask = |name: &str| -> Vec<u8> {
        let m = syngrasp::hands::builtin(name).unwrap();
        hand_defaults(&m, None).unwrap().active.iter().map(|&a| a as u8).collect()
    };
    assert_eq!(mask("three_fingered"), vec![1, 1, 0, 1, 1, 0, 1, 1]);
    let para = vec![0, 1, 1, 0, 0, 1, 1, 1, 0, 1, 1, 1, 0, 1, 1, 1, 0, 1, 1, 1];
    assert_eq!(mask("paradigmatic"), para);
    let dlr = vec![0, 1, 1, 1, 0, 1, 1, 1, 0, 1, 1, 1, 0, 1, 1, 1, 0, 1, 1, 1];
    assert_eq!(mask("dlr_hit2"), dlr);
    assert_eq!(mask("modular"), vec![1; 9]);
    // The toolbox errors on these two; here: every planar joint, and the flexion joints of
    // human24 (not the abduction/rotation joints at the finger roots).
    assert_eq!(mask("underactuated1"), vec![1; 6]);
    let h24 = vec![0, 1, 1, 0, 0, 0, 1, 1, 1, 0, 0, 1, 1, 1, 0, 0, 1, 1, 1, 0, 0, 1, 1, 1];
    assert_eq!(mask("human24"), h24);

    let d = |name: &str| hand_defaults(&syngrasp::hands::builtin(name).unwrap(), None).unwrap();
    assert_eq!(d("three_fingered").distance, 25.0);
    assert_eq!(d("paradigmatic").distance, 5.0);
    assert_eq!(d("dlr_hit2").distance, 10.0);
    assert_eq!(d("modular").distance, 20.0);
    let p = d("paradigmatic").q_init;
    assert!(close(p[0], 2.0 * std::f64::consts::PI / 3.0, 1e-15) && close(p[16], -std::f64::consts::PI / 12.0, 1e-15));
    assert!(close(d("human24").distance, 15.25, 1e-9), "10% of the human24 reach (152.5 mm)");
}

#[test]
fn pregrasp_offset_is_the_mean_of_rotated_base_translations() {
    let m = syngrasp::hands::builtin("three_fingered").unwrap();
    // Finger 0: R p = (50, 0, 0); fingers 1 and 2 have their bases at the wrist.
    assert!((evaluate_offset(&m) - Vec3::new(50.0 / 3.0, 0.0, 0.0)).norm() < 1e-12);
    let shifted = apply_offset(&m, &evaluate_offset(&m));
    // base_j * T(offset): finger 1's base moves by R_1 * offset.
    let r1 = syngrasp::math::rotation(&m.fingers[1].base);
    let moved = syngrasp::math::translation(&shifted.fingers[1].base) - syngrasp::math::translation(&m.fingers[1].base);
    assert!((moved - r1 * Vec3::new(50.0 / 3.0, 0.0, 0.0)).norm() < 1e-12);
}

/// The three-fingered hand (with the planner's pregrasp offset) right above a 50 mm cube.
fn three_fingered_above_cube() -> (syngrasp::kinematics::HandModel, Mat4, Solid) {
    let base = syngrasp::hands::builtin("three_fingered").unwrap();
    let model = apply_offset(&base, &evaluate_offset(&base));
    let cube = solid(Shape::Cube, Vec3::new(10.0, -20.0, 5.0), vec![50.0], axis_angle(&Vec3::z(), 0.3));
    let pose = pregrasp_pose(&cube.center, cube.radius() + 25.0, 0.0, 0.0, 0.3);
    (model, pose, cube)
}

#[test]
fn closing_three_fingered_on_a_cube_touches_with_three_fingers_on_the_enlarged_surface() {
    let (model, pose, cube) = three_fingered_above_cube();
    let active = default_active_joints(&model, &pose, &[0.0; 8]).unwrap();
    let c = close_hand(&model, &pose, &[0.0; 8], &cube, &active, &CloseOptions::default()).unwrap();
    assert_eq!(c.stop, syngrasp::synthesis::close::StopReason::AllStopped);
    assert_eq!(c.fingers_in_contact(), 3, "{:?}", c.contacts);
    for k in &c.contacts {
        // On SGlinkIntersection's dim + 3 cube, i.e. 1.5 mm outside the faces.
        assert!(close(enlarged(&cube).signed_distance(&k.point), 0.0, 1e-9), "{k:?}");
        assert!(cube.signed_distance(&k.point) >= 1.5 - 1e-9);
        assert!(k.alpha > 0.0 && k.alpha <= 1.0);
    }
    // Joints stay in their limits and moved by whole steps of 0.1 rad.
    for (i, &q) in c.q.iter().enumerate() {
        assert!((0.0..=std::f64::consts::FRAC_PI_2).contains(&q));
        assert!(close((q / 0.1).round() * 0.1, q, 1e-12), "joint {i}: {q}");
    }
    // Inactive joints (the spread joints of fingers 1 and 2) never move.
    assert_eq!(c.q[2], 0.0);
    assert_eq!(c.q[5], 0.0);

    // With the margin at 0 the contacts are on the cube itself.
    let opts = CloseOptions {
        contact: ContactOptions { contact_margin: Some(0.0), ..Default::default() },
        ..Default::default()
    };
    let c0 = close_hand(&model, &pose, &[0.0; 8], &cube, &active, &opts).unwrap();
    for k in &c0.contacts {
        assert!(close(cube.signed_distance(&k.point), 0.0, 1e-9));
    }

    // Refining each contact step by bisection puts the links just at the surface.
    let opts = CloseOptions { refine_bisections: 30, ..Default::default() };
    let cr = close_hand(&model, &pose, &[0.0; 8], &cube, &active, &opts).unwrap();
    assert_eq!(cr.fingers_in_contact(), 3);
    let kin = model.kinematics(&pose, &cr.q).unwrap();
    for k in &cr.contacts {
        let j = kin.joint_positions(k.finger);
        // The link's end is (almost) not inside the enlarged cube any more.
        assert!(cube.signed_distance(&j[k.link + 1]) > 1.5 - 1e-3, "{k:?}");
    }
}

#[test]
fn closed_scene_analyses_with_the_solid_normals() {
    let (model, pose, cube) = three_fingered_above_cube();
    let mut sc = Scene::new(syngrasp::scene::HandSpec::Custom(syngrasp::synthesis::planner::hand_to_json(&model)));
    sc.pose = pose;
    sc.object = ObjectSpec::Solid(cube.clone());
    let (closed, closure) = close_scene(&sc, &CloseMode::Joints, &CloseOptions::default()).unwrap();
    assert_eq!(closed.contacts.len(), closure.contacts.len());
    let text = closed.to_json();
    let report = syngrasp::analyze(&Scene::from_json(&text).unwrap()).unwrap();
    assert_eq!(report.kinematics.nc, closure.contacts.len());
    assert!(report.quality.gii.is_some_and(f64::is_finite));
    let g = &report.grasp;
    for (c, n) in g.contacts.iter().zip(&g.normals) {
        let n = n.unwrap();
        // Face normals of the cube, pointing in.
        let local = cube.rotation.transpose() * n;
        assert!(close(local.amax(), 1.0, 1e-12));
        assert!(n.dot(&(cube.center - c.point)) > 0.0);
    }
    // A scene without a solid is refused, naming the field.
    let e = close_scene(&Scene::new(sc.hand.clone()), &CloseMode::Joints, &CloseOptions::default()).unwrap_err();
    assert_eq!(e.path(), Some("object"));
}

#[test]
fn closing_along_a_synergy_stops_fingers_at_contact() {
    let (model, pose, cube) = three_fingered_above_cube();
    // One synergy that closes every flexion joint together.
    let s = Mat::from_column_slice(8, 1, &[1.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0, 1.0]);
    let c = close_hand_synergies(&model, &pose, &[0.0; 8], &cube, &s, &[0.05], &CloseOptions::default()).unwrap();
    assert_eq!(c.fingers_in_contact(), 3, "{:?}", c.contacts);
    for k in &c.contacts {
        assert!(close(enlarged(&cube).signed_distance(&k.point), 0.0, 1e-9));
    }
    assert_eq!(c.q[2], 0.0);
    // Wrong sizes name the field.
    let e = close_hand_synergies(&model, &pose, &[0.0; 8], &cube, &s, &[0.1, 0.2], &CloseOptions::default());
    assert_eq!(e.unwrap_err().path(), Some("dz"));
    let e = close_hand(&model, &pose, &[0.0; 8], &cube, &[true; 3], &CloseOptions::default());
    assert_eq!(e.unwrap_err().path(), Some("active"));
    let e = close_hand(&model, &pose, &[0.0; 8], &cube, &[true; 8], &CloseOptions { step: 0.0, ..Default::default() });
    assert_eq!(e.unwrap_err().path(), Some("step"));
}

// ---------------------------------------------------------------------------------------
// Planner
// ---------------------------------------------------------------------------------------

#[test]
fn planner_is_reproducible_by_seed() {
    let opts = |n, seed| PlannerOptions { pregrasps: n, seed, ..Default::default() };
    let a = plan(&table2_scene(), opts(6, 7)).unwrap();
    let b = plan(&table2_scene(), opts(6, 7)).unwrap();
    assert_eq!(a, b);
    let c = plan(&table2_scene(), opts(6, 8)).unwrap();
    assert_ne!(a.candidates[0].pose, c.candidates[0].pose);
    // The first pregrasps of a longer run are those of a shorter one.
    let mut p = Planner::new(&table2_scene(), opts(9, 7)).unwrap();
    for _ in 0..6 {
        p.step().unwrap();
    }
    assert_eq!(p.progress(), (6, 9));
    let mut first: Vec<_> = p.candidates().to_vec();
    first.sort_by_key(|c| c.pregrasp);
    let mut ranked_a = a.candidates.clone();
    ranked_a.sort_by_key(|c| c.pregrasp);
    assert_eq!(first, ranked_a);
    p.run().unwrap();
    assert!(p.is_done() && p.step().unwrap().is_none());
}

#[test]
fn planner_ranks_each_index_in_its_own_direction() {
    for q in QualityIndex::ALL {
        let p =
            plan(&table2_scene(), PlannerOptions { pregrasps: 10, seed: 3, quality: q, ..Default::default() }).unwrap();
        let tiers: Vec<u8> = p.candidates.iter().map(|c| c.tier(q, true)).collect();
        assert!(tiers.windows(2).all(|w| w[0] <= w[1]), "{q:?}: tiers {tiers:?}");
        for w in p.candidates.windows(2) {
            if w[0].tier(q, true) == w[1].tier(q, true) && w[0].tier(q, true) < 2 {
                let (x, y) = (w[0].quality.get(q).unwrap(), w[1].quality.get(q).unwrap());
                match q {
                    QualityIndex::Uot => assert!(x <= y, "uot: smaller is better"),
                    _ => assert!(x >= y, "{q:?}: larger is better"),
                }
            }
        }
        // Without the force-closure tier, the best is the extreme of the index itself.
        let p = plan(
            &table2_scene(),
            PlannerOptions { pregrasps: 10, seed: 3, quality: q, force_closure_first: false, ..Default::default() },
        )
        .unwrap();
        let vals: Vec<f64> = p.candidates.iter().filter_map(|c| c.quality.get(q)).collect();
        let best = p.candidates[p.best.unwrap()].quality.get(q).unwrap();
        let extreme = match q {
            QualityIndex::Uot => vals.iter().copied().fold(f64::INFINITY, f64::min),
            _ => vals.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        };
        assert_eq!(best, extreme, "{q:?}");
    }
}

#[test]
fn a_pregrasp_without_contacts_ranks_last() {
    // Regression: the toolbox scores a pregrasp without contacts Inf and keeps it as the best.
    let sc = table2_scene();
    let cube = match &sc.object {
        ObjectSpec::Solid(s) => s.clone(),
        _ => unreachable!(),
    };
    let good = pregrasp_pose(&cube.center, cube.radius() + 25.0, 0.0, 0.0, 0.3);
    let far = pregrasp_pose(&cube.center, 1000.0, 0.0, 0.0, 0.0);
    let single = homogeneous(&Mat3::identity(), &(cube.center + Vec3::new(0.0, 0.0, 500.0)));
    for q in QualityIndex::ALL {
        let p = plan(&sc, PlannerOptions { poses: Some(vec![far, good, single]), quality: q, ..Default::default() })
            .unwrap();
        assert_eq!(p.candidates[0].pregrasp, 1, "{q:?}");
        assert_eq!(p.best, Some(0));
        assert!(p.candidates[1..].iter().all(|c| c.contacts.is_empty() && c.quality.get(q).is_none()));
    }
    // No usable candidate at all: no best.
    let p = plan(&sc, PlannerOptions { poses: Some(vec![far]), ..Default::default() }).unwrap();
    assert_eq!(p.best, None);
    assert!(p.best_scene.is_none());
}

#[test]
fn table_ii_magnitudes_for_three_finger_grasps() {
    // Paper Table II (three_fingered, 50 mm cube, N = 10); the toolbox's candidates touching
    // with all three fingers: MEV 3.56e3..4.89e3, GII 0.0275..0.0327, MSVG 1.62..1.73,
    // DTSC 0.19..0.31, UOT 103..175. Our pregrasps come from another generator, so the
    // candidates differ; their magnitudes must not.
    let mut three = 0;
    for seed in 1..=2 {
        let p = plan(&table2_scene(), PlannerOptions { pregrasps: 10, seed, ..Default::default() }).unwrap();
        assert_eq!(p.candidates.len(), 10);
        for c in p.candidates.iter().filter(|c| c.fingers_in_contact == 3) {
            three += 1;
            let q = &c.quality;
            let (mev, gii, msvg, dtsc, uot) =
                (q.mev.unwrap(), q.gii.unwrap(), q.msvg.unwrap(), q.dtsc.unwrap(), q.uot.unwrap());
            assert!((1e3..1e4).contains(&mev), "mev {mev}");
            assert!((0.02..0.04).contains(&gii), "gii {gii}");
            assert!((1.55..1.80).contains(&msvg), "msvg {msvg}");
            assert!((0.1..0.5).contains(&dtsc), "dtsc {dtsc}");
            assert!((50.0..400.0).contains(&uot), "uot {uot}");
            // Hard-finger contacts 1.5 mm outside the faces, as the toolbox's.
            let cube = match &table2_scene().object {
                ObjectSpec::Solid(s) => s.clone(),
                _ => unreachable!(),
            };
            for k in &c.contacts {
                assert!(close(enlarged(&cube).signed_distance(&k.point), 0.0, 1e-9));
            }
        }
    }
    assert!(three >= 10, "most pregrasps touch with all three fingers ({three} of 20)");
    // The exported example agrees.
    let v = syngrasp::synthesis::planner::paper_example(10, 1).unwrap();
    assert!(v["ranges_three_fingers"]["gii"][0].as_f64().unwrap() > 0.02);
}

fn force_closure_found(hand: &str, object: &str, n: usize) -> usize {
    let p = plan(&scene(hand, object), PlannerOptions { pregrasps: n, seed: 1, ..Default::default() }).unwrap();
    let fc = p.candidates.iter().filter(|c| c.force_closure).count();
    if fc > 0 {
        let best = &p.candidates[0];
        assert!(best.force_closure && best.epsilon > 0.0, "{hand}: the best grasp is force closure");
        assert!(best.quality.gii.is_some());
    }
    fc
}

#[test]
fn planner_finds_force_closure_grasps_of_the_three_solids() {
    assert!(force_closure_found("three_fingered", r#"{"shape": "sphere", "center": [5, -3, 20], "size": 35}"#, 5) > 0);
    assert!(force_closure_found("three_fingered", r#"{"shape": "cube", "center": [0, 0, 0], "size": 50}"#, 10) > 0);
    assert!(
        force_closure_found("three_fingered", r#"{"shape": "cylinder", "center": [0, 10, 0], "size": [30, 60]}"#, 10)
            > 0
    );
    assert!(force_closure_found("paradigmatic", r#"{"shape": "sphere", "center": [0, 0, 0], "size": 30}"#, 4) > 0);
}

#[test]
fn planner_works_on_every_builtin_hand() {
    for hand in syngrasp::hands::BUILTIN_NAMES {
        let p = plan(
            &scene(hand, r#"{"shape": "sphere", "center": [0, 0, 0], "size": 40}"#),
            PlannerOptions { pregrasps: 3, ..Default::default() },
        )
        .unwrap();
        assert_eq!(p.candidates.len(), 3, "{hand}");
    }
    // A custom hand (two planar fingers facing each other).
    let custom = r#"{"version": 1, "hand": {"name": "pinch", "fingers": [
        {"dh": [[0, 40, 0, 0], [0, 30, 0, 0]], "base": [[1,0,0,30],[0,0,1,0],[0,-1,0,0],[0,0,0,1]]},
        {"dh": [[0, 40, 0, 0], [0, 30, 0, 0]], "base": [[-1,0,0,-30],[0,0,-1,0],[0,-1,0,0],[0,0,0,1]]}]},
        "object": {"shape": "sphere", "center": [0, 0, 0], "size": 20}}"#;
    let p = plan(&Scene::from_json(custom).unwrap(), PlannerOptions { pregrasps: 4, ..Default::default() }).unwrap();
    assert_eq!(p.defaults_source, "default (D = 10% of the hand size)");
    assert!(close(p.distance, 10.0, 1e-9), "hand size 100 mm");
    assert!(p.candidates.iter().any(|c| !c.contacts.is_empty()));
}

#[test]
fn candidate_scenes_analyse_to_the_same_quality() {
    let mut planner =
        Planner::new(&table2_scene(), PlannerOptions { pregrasps: 3, seed: 11, ..Default::default() }).unwrap();
    planner.run().unwrap();
    for c in planner.candidates() {
        let sc = planner.candidate_scene(c);
        let round = Scene::from_json(&sc.to_json()).unwrap();
        let r = syngrasp::analyze(&round).unwrap();
        if let Some(g) = c.quality.gii {
            assert!(close(r.quality.gii.unwrap(), g, 1e-12 * g.abs()));
            assert!(close(r.quality.mev.unwrap(), c.quality.mev.unwrap(), 1e-9 * c.quality.mev.unwrap()));
        }
        assert_eq!(r.kinematics.nc, c.contacts.len());
    }
}

#[test]
fn planner_input_errors_name_the_field() {
    let e = plan(&Scene::new(syngrasp::scene::HandSpec::Builtin("three_fingered".into())), PlannerOptions::default());
    assert_eq!(e.unwrap_err().path(), Some("object"));
    for n in [0, syngrasp::limits::MAX_PREGRASPS + 1] {
        let e = plan(&table2_scene(), PlannerOptions { pregrasps: n, ..Default::default() });
        assert_eq!(e.unwrap_err().path(), Some("pregrasps"));
    }
    let e = plan(&table2_scene(), PlannerOptions { q_init: Some(vec![0.0; 3]), ..Default::default() });
    assert_eq!(e.unwrap_err().path(), Some("q_init"));
    let e = plan(&table2_scene(), PlannerOptions { poses: Some(vec![]), ..Default::default() });
    assert_eq!(e.unwrap_err().path(), Some("poses"));
}

// ---------------------------------------------------------------------------------------
// Command line
// ---------------------------------------------------------------------------------------

fn run_cli(args: &[&str], stdin: Option<&str>) -> (i32, String, String) {
    use std::io::Write;
    let mut cmd = std::process::Command::new(env!("CARGO_BIN_EXE_syngrasp"));
    cmd.args(args)
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped());
    let mut child = cmd.spawn().unwrap();
    if let Some(s) = stdin {
        // The tool may exit before reading (a bad flag): ignore a broken pipe.
        let _ = child.stdin.take().unwrap().write_all(s.as_bytes());
    } else {
        drop(child.stdin.take());
    }
    let out = child.wait_with_output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

#[test]
fn cli_plan_and_close() {
    let sc = table2_scene().to_json();
    let (code, out, err) = run_cli(&["plan", "-", "--pregrasps", "4", "--quality", "uot", "--seed", "2"], Some(&sc));
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let cands = v["candidates"].as_array().unwrap();
    assert_eq!(cands.len(), 4);
    for (i, c) in cands.iter().enumerate() {
        assert_eq!(c["rank"], i);
        for k in ["mev", "gii", "msvg", "dtsc", "uot"] {
            assert!(c["quality"].get(k).is_some());
        }
        assert_eq!(c["q"].as_array().unwrap().len(), 8);
        assert_eq!(c["pose"].as_array().unwrap().len(), 4);
        assert!(c["epsilon"].is_number() && c["contacts"].is_array());
    }
    assert_eq!(v["best"], 0);
    assert_eq!(v["quality"], "uot");
    // The best scene goes straight into analyze.
    let (code, out, err) = run_cli(&["analyze", "-"], Some(&v["best_scene"].to_string()));
    assert_eq!(code, 0, "{err}");
    let r: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(close(r["quality"]["uot"].as_f64().unwrap(), cands[0]["quality"]["uot"].as_f64().unwrap(), 1e-9));

    // close: the closed scene (format v1) pipes into analyze.
    let (model, pose, cube) = three_fingered_above_cube();
    let mut s = Scene::new(syngrasp::scene::HandSpec::Custom(syngrasp::synthesis::planner::hand_to_json(&model)));
    s.pose = pose;
    s.object = ObjectSpec::Solid(cube);
    let (code, out, err) = run_cli(&["close", "-"], Some(&s.to_json()));
    assert_eq!(code, 0, "{err}");
    let closed: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(closed["version"], 1);
    assert_eq!(closed["contacts"].as_array().unwrap().len(), 3);
    let (code, out, _) = run_cli(&["analyze", "-"], Some(&out));
    assert_eq!(code, 0);
    let r: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(r["nc"], 3);
}

#[test]
fn cli_bad_input_exits_2_naming_the_flag() {
    let sc = table2_scene().to_json();
    for (args, needle) in [
        (vec!["plan", "-", "--pregrasps", "0"], "--pregrasps"),
        (vec!["plan", "-", "--pregrasps", "10001"], "--pregrasps"),
        (vec!["plan", "-", "--pregrasps", "ten"], "--pregrasps"),
        (vec!["plan", "-", "--quality", "best"], "--quality"),
        (vec!["plan", "-", "--seed", "-1"], "--seed"),
        (vec!["plan", "-", "--offset", "sideways"], "--offset"),
        (vec!["close", "-", "--step", "x"], "--step"),
    ] {
        let (code, _, err) = run_cli(&args, Some(&sc));
        assert_eq!(code, 2, "{args:?}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
    let no_solid = r#"{"version": 1, "hand": {"model": "three_fingered"}}"#;
    for cmd in ["plan", "close"] {
        let (code, _, err) = run_cli(&[cmd, "-"], Some(no_solid));
        assert_eq!(code, 2);
        assert!(err.contains("object"), "{err}");
    }
}
