//! Closing the hand on a solid given without a centre or size: the default placement
//! (`objects::default_placement`) puts the object where the open hand closes on it.
// Native only: it reads files, spawns processes or is too slow for the wasm runner.
#![cfg(not(target_arch = "wasm32"))]

use serde_json::json;
use syngrasp::scene::{ObjectSpec, Solid};
use syngrasp::synthesis::{close_scene, CloseMode, CloseOptions};
use syngrasp::{analyze, Scene};

/// One hand and shape: the placed solid, the closed grasp's fingers in contact, contacts
/// and force closure (the report's `wrench_space.force_closure`).
struct Outcome {
    hand: &'static str,
    shape: &'static str,
    solid: Solid,
    fingers: usize,
    contacts: usize,
    /// Links that went into the object past a contact (blocked without a new contact).
    blocked: usize,
    force_closure: bool,
}

/// The hand open as the page's "Open hand" opens it (the planner's initial posture:
/// zeros, or the toolbox's for the paradigmatic hand), a solid of `shape` given without
/// centre or size, closed joint by joint (the page's "Close hand").
fn close_default(hand: &'static str, shape: &'static str) -> Outcome {
    let model = syngrasp::hands::builtin(hand).unwrap();
    let q = syngrasp::synthesis::planner::hand_defaults(&model, None).unwrap().q_init;
    let scene = Scene::from_value(&json!({"version": 1, "hand": {"model": hand}, "q": q, "object": {"shape": shape}}))
        .unwrap_or_else(|e| panic!("{hand} {shape}: {e}"));
    let ObjectSpec::Solid(solid) = scene.object.clone() else { panic!("{hand} {shape}: not a solid") };
    let (closed, closure) = close_scene(&scene, &CloseMode::Joints, &CloseOptions::default()).unwrap();
    let report = analyze(&closed).unwrap_or_else(|e| panic!("{hand} {shape}: {e}"));
    let force_closure = report.wrench_space.as_ref().is_some_and(|w| w.force_closure);
    Outcome {
        hand,
        shape,
        solid,
        fingers: closure.fingers_in_contact(),
        contacts: closure.contacts.len(),
        blocked: closure.blocked_inside.len(),
        force_closure,
    }
}

#[test]
fn default_placement_closes_every_builtin_hand_on_every_shape() {
    let mut outcomes = vec![];
    for hand in syngrasp::hands::BUILTIN_NAMES {
        for shape in ["sphere", "cube", "cylinder"] {
            outcomes.push(close_default(hand, shape));
        }
    }
    eprintln!("| hand | shape | centre | size | fingers in contact | contacts | blocked links | force closure |");
    eprintln!("|---|---|---|---|---|---|---|---|");
    for o in &outcomes {
        let c = o.solid.center;
        eprintln!(
            "| {} | {} | [{:.1}, {:.1}, {:.1}] | {:?} | {} | {} | {} | {} |",
            o.hand,
            o.shape,
            c.x,
            c.y,
            c.z,
            o.solid.size.iter().map(|s| (s * 10.0).round() / 10.0).collect::<Vec<_>>(),
            o.fingers,
            o.contacts,
            o.blocked,
            if o.force_closure { "yes" } else { "no" }
        );
    }
    let few: Vec<String> =
        outcomes.iter().filter(|o| o.fingers < 2).map(|o| format!("{} {} ({})", o.hand, o.shape, o.fingers)).collect();
    assert!(few.is_empty(), "fewer than two fingers in contact: {few:?}");
    let fc = outcomes.iter().filter(|o| o.force_closure).count();
    assert!(fc >= 12, "force closure in {fc} of {} pairs", outcomes.len());
}

fn solid_of(v: serde_json::Value) -> Solid {
    match Scene::from_value(&v).unwrap_or_else(|e| panic!("{v}: {e}")).object {
        ObjectSpec::Solid(s) => s,
        other => panic!("not a solid: {other:?}"),
    }
}

#[test]
fn omitted_centre_and_size_are_filled_and_written_back() {
    let scene =
        |object: serde_json::Value| json!({"version": 1, "hand": {"model": "three_fingered"}, "object": object});
    let placed = solid_of(scene(json!({"shape": "sphere"})));
    assert!(placed.center.iter().all(|x| x.is_finite()) && placed.size.len() == 1 && placed.size[0] > 0.0);
    assert!((placed.rotation.transpose() * placed.rotation - syngrasp::math::Mat3::identity()).amax() < 1e-12);
    // null is the same as omitted.
    assert_eq!(solid_of(scene(json!({"shape": "sphere", "center": null, "size": null}))), placed);
    // The scene written back carries the values, and reads back identical.
    let s = Scene::from_value(&scene(json!({"shape": "sphere"}))).unwrap();
    let text = s.to_json();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert!(v["object"]["center"].is_array() && v["object"]["size"].is_number(), "{}", v["object"]);
    assert_eq!(Scene::from_json(&text).unwrap(), s);
    // A given size is kept at the default centre; a given centre is kept with a fitted
    // size and the identity rotation unless one is given.
    let sized = solid_of(scene(json!({"shape": "sphere", "size": 7})));
    assert_eq!((sized.center, sized.size.clone(), sized.rotation), (placed.center, vec![7.0], placed.rotation));
    let at = solid_of(scene(json!({"shape": "cube", "center": [0, 0, 120]})));
    assert_eq!(at.center, syngrasp::math::Vec3::new(0.0, 0.0, 120.0));
    assert_eq!(at.rotation, syngrasp::math::Mat3::identity());
    assert!(at.size.len() == 3 && at.size.iter().all(|&x| x > 0.0 && x == at.size[0]), "{:?}", at.size);
    let turned = json!([[0, -1, 0], [1, 0, 0], [0, 0, 1]]);
    let r = solid_of(scene(json!({"shape": "cylinder", "rotation": turned})));
    assert_eq!(r.center, solid_of(scene(json!({"shape": "cylinder"}))).center);
    assert_eq!(r.rotation[(0, 1)], -1.0);
    // The placement follows the wrist pose: a translated wrist moves the object with it.
    let moved = json!({"version": 1, "hand": {"model": "three_fingered"},
        "pose": [[1, 0, 0, 100], [0, 1, 0, -50], [0, 0, 1, 30], [0, 0, 0, 1]], "object": {"shape": "sphere"}});
    let m = solid_of(moved);
    assert!((m.center - placed.center - syngrasp::math::Vec3::new(100.0, -50.0, 30.0)).norm() < 1e-9);
    assert!((m.size[0] - placed.size[0]).abs() < 1e-9);
}

#[test]
fn default_placement_clears_the_open_hand_and_handles_odd_hands() {
    use syngrasp::objects::default_placement;
    use syngrasp::scene::Shape;
    // A one-finger hand (fingertips do not spread) and a hand at a closed posture.
    let stick = syngrasp::hands::parse_hand(
        &json!({"name": "stick", "fingers": [{"dh": [[0, 50, 0, 0], [0, 30, 0, 0]]}]}),
        "hand",
        true,
    )
    .unwrap();
    let three = syngrasp::hands::builtin("three_fingered").unwrap();
    let closed: Vec<f64> = three.limits.iter().map(|&(a, b)| a.max(b)).collect();
    let pose = syngrasp::math::Mat4::identity();
    for (model, q, open) in [(&stick, vec![0.2, 0.1], true), (&three, vec![0.0; 8], true), (&three, closed, false)] {
        for shape in [Shape::Sphere, Shape::Cube, Shape::Cylinder] {
            let p = default_placement(model, &pose, &q, shape).unwrap();
            assert!(p.size.iter().all(|&s| s.is_finite() && s > 0.0), "{shape:?}: {:?}", p.size);
            if !open {
                // The closed fingers cross the centroid: no size clears them.
                continue;
            }
            let solid = Solid { shape, center: p.center, size: p.size.clone(), rotation: p.rotation, mesh: None };
            let kin = model.kinematics(&pose, &q).unwrap();
            for f in 0..model.fingers.len() {
                let pts = kin.joint_positions(f);
                for w in pts.windows(2) {
                    for i in 0..=10 {
                        let x = w[0] + (w[1] - w[0]) * (i as f64 / 10.0);
                        assert!(solid.signed_distance(&x) > 0.0, "{} {shape:?}: a link is inside", model.name);
                    }
                }
            }
        }
    }
    assert!(default_placement(&three, &pose, &[0.0; 3], Shape::Sphere).unwrap_err().to_string().contains("q"));
}
