//! Hands from robot descriptions: the six built-in hands written as URDF and MJCF and
//! imported back give the built-in hand's report on the reference cases; the Jacobian of
//! every bundled third-party hand is the derivative of its forward kinematics; scenes
//! with `{"urdf": ...}` hands and `{"link": NAME, "point": ...}` contacts analyse.
#![cfg(not(target_arch = "wasm32"))]

mod common;

use serde_json::{json, Value};
use syngrasp::grasp::{resolve_hand, Grasp};
use syngrasp::kinematics::{HandModel, JacobianConvention};
use syngrasp::math::{rotation, translation};
use syngrasp::robot::{export, Format, BUNDLED};
use syngrasp::{analyze, Scene};

/// The scene of a reference case with its hand replaced by `text` (the built-in hand
/// exported) and its link contacts by the same points on the exported named links.
fn exported_scene(doc: &Value, model: &HandModel, format: Format, text: &str) -> Value {
    let mut s = doc.clone();
    s["hand"] = json!({ format.key(): format!("exported.{}", format.key()), "text": text });
    if s.get("synergies") == Some(&json!("santello")) {
        let (_, m) = syngrasp::hands::santello().unwrap();
        s["synergies"] = syngrasp::json::mat_to_json(&m);
    }
    if let Some(cs) = s.get_mut("contacts").and_then(|c| c.as_array_mut()) {
        for c in cs.iter_mut() {
            if c.get("tip") == Some(&json!(true)) || c.get("link").is_none() {
                continue;
            }
            let f = c["finger"].as_u64().unwrap() as usize;
            let k = c["link"].as_u64().unwrap() as usize;
            let alpha = c.get("alpha").and_then(|a| a.as_f64()).unwrap_or(1.0);
            let finger = &model.fingers[f];
            // The point in the frame after joint k's motion; a reflected base is written as
            // base * diag(1, 1, -1), so the exported link frames are the original ones times it.
            let mut p = translation(&finger.links[k].fixed_transform(alpha));
            if rotation(&finger.base).determinant() < 0.0 {
                p.z = -p.z;
            }
            let kind = c.get("type").cloned().unwrap_or(json!("hard_finger"));
            *c = json!({ "link": export::link_name(model, f, k).unwrap(), "point": [p.x, p.y, p.z], "type": kind });
        }
    }
    s
}

/// The keys of the report of `scene-format.md` (the iterative extensions, e.g. the
/// best contact forces, are left out: their iteration counts may change with the last bit).
const KEYS: [&str; 20] = [
    "nq",
    "nz",
    "nc",
    "nl",
    "contacts",
    "object_center",
    "fingertips",
    "joints",
    "H",
    "G",
    "J",
    "S",
    "maps",
    "internal_forces",
    "rigid_body_motions",
    "grasp_stiffness",
    "quality",
    "kinematic_manipulability",
    "force_manipulability",
    "quasistatic",
];

/// The report's keys that do not depend on how the hand is written.
fn comparable(r: &Value) -> Value {
    let mut r = r.clone();
    let o = r.as_object_mut().unwrap();
    o.retain(|k, _| KEYS.contains(&k.as_str()));
    // Principal directions of the manipulability ellipsoids are defined up to sign (and
    // within repeated values): their values are compared.
    for k in ["kinematic_manipulability", "force_manipulability"] {
        if let Some(Value::Object(m)) = o.get_mut(k) {
            m.retain(|k, _| k == "values");
        }
    }
    // The force manipulability goes through the inverse of a nearly singular matrix on
    // some of these postures (values up to 2e12): its values move in the third digit with
    // the last bit of J, so it is left out (J, G, the maps and K are compared).
    o.remove("force_manipulability");
    // The bases of scene-format.md (the report's particular solutions Lrb, Trb are not
    // unique).
    if let Some(Value::Object(m)) = o.get_mut("rigid_body_motions") {
        m.retain(|k, _| ["Zrb", "Urb", "Qrb"].contains(&k.as_str()));
    }
    if let Some(cs) = o.get_mut("contacts").and_then(|c| c.as_array_mut()) {
        for c in cs {
            let co = c.as_object_mut().unwrap();
            for k in ["link", "alpha", "link_name", "finger"] {
                co.remove(k);
            }
        }
    }
    r
}

/// Keys whose values are bases (compared as the subspaces they span).
const BASES: [&str; 2] = ["internal_forces", "rigid_body_motions"];

/// Entry-wise relative to the largest entry (`rtol`); undefined (NaN, null) on both sides
/// is equal.
fn close_numbers(ours: &Value, theirs: &Value, rtol: f64) -> Result<(), String> {
    let (a, b) = (common::flatten(ours), common::flatten(theirs));
    if a.len() != b.len() {
        return Err(format!("length {} != {}", a.len(), b.len()));
    }
    let scale = b.iter().filter(|x| x.is_finite()).fold(1e-12f64, |m, x| m.max(x.abs()));
    for (i, (x, y)) in a.iter().zip(&b).enumerate() {
        if x.is_nan() && y.is_nan() {
            continue;
        }
        let d = (x - y).abs();
        if d.is_nan() || d > rtol * scale {
            return Err(format!("entry {i}: exported {x}, built-in {y} (> {rtol:.0e} * {scale:.3e})"));
        }
    }
    Ok(())
}

fn compare(ours: &Value, theirs: &Value, path: &str, rtol: f64, failures: &mut Vec<String>) {
    match (ours, theirs) {
        (Value::Object(a), Value::Object(b)) => {
            for (k, bv) in b {
                let p = format!("{path}.{k}");
                match a.get(k) {
                    None => failures.push(format!("{p}: missing")),
                    Some(av) if BASES.contains(&k.as_str()) => compare_basis(av, bv, &p, failures),
                    Some(av) => compare(av, bv, &p, rtol, failures),
                }
            }
        }
        (Value::Array(_), Value::Array(_)) | (Value::Number(_), Value::Number(_)) => {
            if let Err(e) = close_numbers(ours, theirs, rtol) {
                failures.push(format!("{path}: {e}"));
            }
        }
        (a, b) if a == b => {}
        (a, b) => failures.push(format!("{path}: {a} != {b}")),
    }
}

fn compare_basis(ours: &Value, theirs: &Value, path: &str, failures: &mut Vec<String>) {
    if let (Value::Object(a), Value::Object(b)) = (ours, theirs) {
        for (k, bv) in b {
            compare_basis(&a[k], bv, &format!("{path}.{k}"), failures);
        }
        return;
    }
    match (common::to_mat(ours), common::to_mat(theirs)) {
        (Some(a), Some(b)) if a.ncols() > 0 && b.ncols() > 0 => {
            if let Err(e) = common::same_subspace(&a, &b, 1e-7) {
                failures.push(format!("{path}: {e}"));
            }
        }
        _ if ours == theirs => {}
        _ => failures.push(format!("{path}: {ours} != {theirs}")),
    }
}

#[test]
fn builtin_hands_exported_and_imported_back_give_the_same_report() {
    let mut checked = 0;
    let mut failures = vec![];
    for (name, doc) in common::cases() {
        let Ok(scene) = Scene::from_value(&doc["scene"]) else { continue };
        let Ok(model) = resolve_hand(&scene.hand) else { continue };
        let Ok(builtin) = analyze(&scene) else { continue };
        let reflected = model.fingers.iter().any(|f| rotation(&f.base).determinant() < 0.0);
        for format in [Format::Urdf, Format::Mjcf] {
            let text = match format {
                Format::Urdf => export::to_urdf(&model),
                Format::Mjcf => export::to_mjcf(&model),
            };
            let s = Scene::from_value(&exported_scene(&doc["scene"], &model, format, &text))
                .unwrap_or_else(|e| panic!("{name} {format:?}: {e}"));
            let label = format!("{name} ({})", format.key());
            if reflected {
                // The toolbox turns a reflected finger's joints right-handedly about z (see
                // JacobianConvention); the exported hand is a proper rotation, so its J is
                // the derivative's: compare with the built-in hand's derivative J.
                let ours = Grasp::from_scene(&s).unwrap();
                let theirs = Grasp::from_scene_with(&scene, JacobianConvention::Derivative).unwrap();
                for (a, b, what) in [(&ours.j, &theirs.j, "J"), (&ours.g, &theirs.g, "G")] {
                    if let Err(e) = common::close(a.as_slice(), b.as_slice(), 1e-9, 1e-12) {
                        failures.push(format!("{label} {what}: {e}"));
                    }
                }
                let pts = |g: &Grasp| {
                    g.contacts.iter().flat_map(|c| c.point.iter().copied().collect::<Vec<_>>()).collect::<Vec<_>>()
                };
                if let Err(e) = common::close(&pts(&ours), &pts(&theirs), 1e-9, 1e-12) {
                    failures.push(format!("{label} contact points: {e}"));
                }
            } else {
                let r = analyze(&s).unwrap_or_else(|e| panic!("{label}: {e}"));
                let before = failures.len();
                // URDF and MJCF describe rotations; the DLR-HIT II's finger bases are
                // rotations to 6.5e-7 only (their entries are rounded), which the export
                // orthonormalises: its reports agree to that precision.
                let rtol = if model.name.to_lowercase().contains("dlr") { 1e-5 } else { 1e-9 };
                compare(&comparable(&r.to_value()), &comparable(&builtin.to_value()), &label, rtol, &mut failures);
                if failures.len() == before {
                    checked += 1;
                }
            }
        }
    }
    assert!(failures.is_empty(), "{} differences:\n{}", failures.len(), failures.join("\n"));
    assert!(checked >= 30, "only {checked} full reports compared");
}

/// A small deterministic generator (xorshift).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.next()
    }
}

/// A scene on a bundled hand: a contact on every named link that a joint moves, at a
/// random point of its frame, and the palm.
fn bundled_scene(path: &str, format: Format, rng: &mut Rng) -> (Scene, usize) {
    let base = Scene::from_value(&json!({ "version": 1, "hand": { format.key(): path } })).unwrap();
    let model = resolve_hand(&base.hand).unwrap();
    let q: Vec<f64> = model.limits.iter().map(|&(a, b)| rng.range(a.min(b), a.max(b))).collect();
    let contacts: Vec<Value> = model
        .links
        .iter()
        .map(|l| json!({ "link": l.name, "point": [rng.range(-20.0, 20.0), rng.range(-20.0, 20.0), rng.range(-20.0, 20.0)] }))
        .collect();
    let n = contacts.len();
    let doc = json!({ "version": 1, "hand": { format.key(): path }, "q": q, "contacts": contacts });
    (Scene::from_value(&doc).unwrap(), n)
}

#[test]
fn bundled_hands_jacobian_is_the_derivative_of_their_kinematics() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    for (name, format, path, _) in BUNDLED {
        for _ in 0..5 {
            let (scene, nc) = bundled_scene(path, format, &mut rng);
            let g = Grasp::from_scene(&scene).unwrap();
            assert_eq!(g.nc(), nc, "{name}");
            let q = scene.q.clone().unwrap();
            let h = 1e-6;
            for k in 0..q.len() {
                let at = |d: f64| {
                    let mut s = scene.clone();
                    let mut qq = q.clone();
                    qq[k] += d;
                    s.q = Some(qq);
                    Grasp::from_scene(&s).unwrap()
                };
                let (gp, gm) = (at(h), at(-h));
                for i in 0..nc {
                    let fd = (gp.contacts[i].point - gm.contacts[i].point) / (2.0 * h);
                    for r in 0..3 {
                        let j = g.j_tilde[(3 * i + r, k)];
                        assert!(
                            (j - fd[r]).abs() <= 1e-5 * (1.0 + fd.norm()),
                            "{name}: contact {i} ({:?}) joint {k} row {r}: J {j}, finite difference {}",
                            g.contacts[i].link_name,
                            fd[r]
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn robot_hand_scene_reports_names_units_and_palm_contacts() {
    let doc = json!({
        "version": 1,
        "hand": { "urdf": "third_party/hands/allegro_hand_urdf/allegro_hand_right.urdf" },
        "q": vec![0.2; 16],
        "contacts": [
            { "link": "link_3.0_tip", "point": [0, 0, 0] },
            { "link": "link_7.0_tip", "point": [0, 0, 0] },
            { "link": "link_11.0_tip", "point": [0, 0, 0] },
            { "link": "link_15.0_tip", "point": [0, 0, 0] },
            { "link": "base_link", "point": [0, 0, 0] }
        ]
    });
    let scene = Scene::from_value(&doc).unwrap();
    let r = analyze(&scene).unwrap().to_value();
    assert_eq!(r["units"], "mm");
    assert_eq!(r["hand"]["joints"].as_array().unwrap().len(), 16);
    assert_eq!(r["hand"]["joints"][0], "joint_0.0");
    assert!(r["hand"]["links"].as_array().unwrap().iter().any(|l| l == "palm"));
    assert_eq!(r["contacts"][0]["link_name"], "link_3.0_tip");
    assert_eq!(r["contacts"][4]["finger"], Value::Null);
    // The fingertip contacts equal the fingertips (the tip links are the fingers' leaves).
    for i in 0..4 {
        assert_eq!(r["contacts"][i]["point"], r["fingertips"][i]);
    }
    // The palm contact's rows of J are zero.
    let j = common::to_mat(&r["J"]).unwrap();
    assert!(j.rows(12, 3).amax() == 0.0);
    assert!(j.rows(0, 3).amax() > 1.0, "a fingertip moves with its joints (mm per rad)");
    // Lengths in mm: the Allegro is about 0.2 m long.
    let tip = common::to_mat(&r["fingertips"]).unwrap();
    assert!(tip.amax() > 50.0 && tip.amax() < 300.0);
}

#[test]
fn unknown_link_names_the_field_and_suggests() {
    let doc = json!({
        "version": 1,
        "hand": { "urdf": "models/hands/allegro_hand_urdf/allegro_hand_right.urdf" },
        "contacts": [ { "link": "link_3.0_tips", "point": [0, 0, 0] } ]
    });
    let e = analyze(&Scene::from_value(&doc).unwrap()).unwrap_err();
    assert_eq!(e.path(), Some("contacts[0].link"));
    assert!(e.to_string().contains("did you mean 'link_3.0_tip'"), "{e}");
}

#[test]
fn leap_urdf_q_is_document_order() {
    // LEAP's joint "0" is the index finger's second joint and "1" its first.
    let s =
        Scene::from_value(&json!({"version": 1, "hand": {"urdf": "models/hands/leap_hand_urdf/leap_hand_right.urdf"}}))
            .unwrap();
    let m = resolve_hand(&s.hand).unwrap();
    assert_eq!(m.joint_names[..4], ["0", "1", "2", "3"]);
    assert_eq!(m.q_index(0), 1, "the first joint of the first finger is q[1]");
}

#[test]
fn scene_round_trip_keeps_the_robot_hand() {
    let doc = json!({
        "version": 1,
        "hand": { "mjcf": "models/hands/leap_hand_mjcf/right_hand.xml" },
        "contacts": [
            { "link": "if_ds", "point": [1, 2, 3], "type": "soft_finger" },
            { "link": "th_ds", "point": [0, -30, -10], "type": "soft_finger" }
        ]
    });
    let s = Scene::from_value(&doc).unwrap();
    // No pose: the palm's placement under worldbody (0 0 0.1 m, quat 0 1 0 0).
    assert!((s.pose[(2, 3)] - 100.0).abs() < 1e-12);
    assert!((s.pose[(1, 1)] + 1.0).abs() < 1e-12);
    let mut back = Scene::from_value(&s.to_value()).unwrap();
    // The written scene carries the placement as its pose.
    if let syngrasp::scene::HandSpec::Robot(r) = &mut back.hand {
        assert!(r.pose_given);
        r.pose_given = false;
    }
    assert_eq!(back, s);
    assert_eq!(analyze(&back).unwrap().to_value(), analyze(&s).unwrap().to_value());
}

#[test]
fn a_urdf_mimic_is_the_default_synergy_matrix_of_the_scenes_report() {
    // Two opposed two-joint fingers; a1 follows a0 (x2), b1 follows b0 (x0.5, offset).
    let joint = |name: &str, parent: &str, child: &str, xyz: &str, mimic: &str| {
        format!(
            r#"<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/><origin xyz="{xyz}"/>
            <axis xyz="0 1 0"/><limit lower="-1" upper="1.5"/>{mimic}</joint>"#
        )
    };
    let fixed = |name: &str, parent: &str, child: &str| {
        format!(
            r#"<joint name="{name}" type="fixed"><parent link="{parent}"/><child link="{child}"/><origin xyz="0 0 0.04"/></joint>"#
        )
    };
    let urdf = [
        r#"<robot name="mimic"><link name="palm"/><link name="a0"/><link name="a1"/><link name="a_tip"/>"#.to_string(),
        r#"<link name="b0"/><link name="b1"/><link name="b_tip"/>"#.to_string(),
        joint("ja0", "palm", "a0", "0.03 0 0", ""),
        joint("ja1", "a0", "a1", "0 0 0.05", r#"<mimic joint="ja0" multiplier="2"/>"#),
        fixed("ta", "a1", "a_tip"),
        joint("jb0", "palm", "b0", "-0.03 0 0", ""),
        joint("jb1", "b0", "b1", "0 0 0.05", r#"<mimic joint="jb0" multiplier="0.5" offset="0.1"/>"#),
        fixed("tb", "b1", "b_tip"),
        "</robot>".to_string(),
    ]
    .concat();
    let scene = |synergies: Option<&str>| {
        let mut doc = json!({
            "version": 1,
            "hand": { "urdf": "mimic.urdf", "text": urdf },
            "q": [-0.2, -0.4, 0.2, 0.2],
            "contacts": [
                { "link": "a_tip", "point": [0, 0, 0], "type": "soft_finger" },
                { "link": "b_tip", "point": [0, 0, 0], "type": "soft_finger" }
            ]
        });
        if let Some(s) = synergies {
            doc["synergies"] = json!(s);
        }
        analyze(&Scene::from_value(&doc).unwrap()).unwrap().to_value()
    };
    let r = scene(None);
    assert_eq!(r["hand"]["joints"], json!(["ja0", "ja1", "jb0", "jb1"]));
    assert_eq!((r["nq"].as_u64(), r["nz"].as_u64()), (Some(4), Some(2)));
    // One column per independent joint (ja0, jb0), the coupled rows their multipliers;
    // the offset is not in S (a derivative).
    let s = common::to_mat(&r["S"]).unwrap();
    assert_eq!(s.shape(), (4, 2));
    let expect = [[1.0, 0.0], [2.0, 0.0], [0.0, 1.0], [0.0, 0.5]];
    for (i, row) in expect.iter().enumerate() {
        assert_eq!([s[(i, 0)], s[(i, 1)]], *row, "row {i} of {s}");
    }
    // "identity" is the same default.
    assert_eq!(scene(Some("identity"))["S"], r["S"]);
}
