//! Hands from robot descriptions: the six built-in hands written as URDF and MJCF and
//! imported back give the built-in hand's report on the reference cases, every key (the
//! exceptions and their reasons: `common::exports`, `docs/DIFFERENCES.md`); the Jacobian of
//! every bundled third-party hand is the derivative of its forward kinematics; scenes
//! with `{"urdf": ...}` hands and `{"link": NAME, "point": ...}` contacts analyse.
#![cfg(not(target_arch = "wasm32"))]

mod common;

use common::exports;
use serde_json::{json, Value};
use syngrasp::grasp::{resolve_hand, Grasp};
use syngrasp::robot::{Format, BUNDLED};
use syngrasp::{analyze, Scene};

/// Every key of the report (`common::exports`: all but the listed exclusions, results
/// that are not unique as what is unique about them, two keys at the wider tolerances of
/// `exports::WIDER`), to 1e-9 of each matrix's scale, or to ten times the report's own
/// precision at the posture where that is coarser (`Reference::noise_floor`: only
/// `DLR_grasp_tips3`, 7.0e-10). Measured: 2.5e-11 at most, `DLR_grasp_tips3` 7.5e-10.
const RTOL: f64 = 1e-9;

/// The DLR-HIT II's export against the unmodified built-in hand: its finger bases are
/// rotations to 6.5e-7 only, which the export writes as their nearest rotations, and the
/// reports then differ by up to 5.3e-6 of a matrix's scale (measured: the best internal
/// forces' tangential components on `DLR_grasp_tips3`; `mev` 1.4e-6, `J` 6.5e-7, `G`
/// 6.4e-7).
const DLR_ROUNDED_RTOL: f64 = 2e-5;

#[test]
fn builtin_hands_exported_and_imported_back_give_the_same_report() {
    let cases = common::cases();
    let mut checked = 0;
    let mut hands = std::collections::BTreeSet::new();
    let mut failures = vec![];
    let mut record: Vec<String> = vec![];
    let mut by_key: std::collections::BTreeMap<String, (f64, String)> = Default::default();
    let mut raw_by_key: std::collections::BTreeMap<String, (f64, String)> = Default::default();
    for (name, doc) in &cases {
        let scene = Scene::from_value(&doc["scene"]).unwrap();
        let model = resolve_hand(&scene.hand).unwrap();
        let builtin = analyze(&scene).unwrap().to_value();
        let reference = exports::Reference::of(&doc["scene"]).unwrap();
        let theirs = reference.report().unwrap().to_value();
        let noise = reference.noise_floor().unwrap();
        let rtol = RTOL.max(10.0 * noise);
        for format in [Format::Urdf, Format::Mjcf] {
            let label = format!("{name} ({}, {})", format.key(), reference.exception.unwrap_or("the built-in hand"));
            let s = Scene::from_value(&exports::inline_exported_scene(&doc["scene"], &model, format))
                .unwrap_or_else(|e| panic!("{label}: {e}"));
            let ours = analyze(&s).unwrap_or_else(|e| panic!("{label}: {e}")).to_value();
            let mut c = exports::Comparison::new(rtol);
            c.reports(&label, &ours, &theirs);
            if exports::reflected(&model) {
                // Against the toolbox's own J (the reference cases'): the same but for the sign
                // of the reflected fingers' columns.
                if let Err(e) = exports::reflected_columns(&ours["J"], &builtin["J"], &model, RTOL) {
                    c.failures.push(format!("{label}: J against the toolbox's: {e}"));
                }
            }
            if exports::rounded_bases(&model) {
                let mut raw = exports::Comparison::new(DLR_ROUNDED_RTOL);
                raw.reports(&format!("{label} against the unmodified built-in hand"), &ours, &builtin);
                failures.extend(raw.failures);
                merge(&mut raw_by_key, &raw.worst_by_key);
            }
            if c.failures.is_empty() {
                checked += 1;
                hands.insert(model.name.clone());
                assert!(c.numbers > 500, "{label}: only {} numbers compared", c.numbers);
            }
            record.push(format!(
                "{label}: {} numbers, largest difference {:.2e} of its scale ({}), noise floor {noise:.2e}",
                c.numbers, c.worst.0, c.worst.1
            ));
            merge(&mut by_key, &c.worst_by_key);
            failures.extend(c.failures);
        }
    }
    // `SYNGRASP_EXPORT_RECORD=1 cargo test --test robot_hands -- --nocapture` prints what was
    // measured (for the numbers in the comments and docs/DIFFERENCES.md, "Exported hands").
    if std::env::var_os("SYNGRASP_EXPORT_RECORD").is_some() {
        println!("{}", record.join("\n"));
        for (what, m) in [("", &by_key), ("DLR-HIT II against the unmodified built-in hand: ", &raw_by_key)] {
            for (k, v) in m {
                println!("{what}{k}: {:.2e} ({})", v.0, v.1);
            }
        }
    }
    assert!(failures.is_empty(), "{} differences:\n{}", failures.len(), failures.join("\n"));
    // Every reference case (24: the six built-in hands and a custom one), in both formats.
    assert_eq!(checked, 2 * cases.len(), "whole reports compared");
    assert!(cases.len() >= 24 && hands.len() == 7, "the six built-in hands and a custom one: {hands:?}");
}

/// The larger of each key's differences.
fn merge(
    into: &mut std::collections::BTreeMap<String, (f64, String)>,
    from: &std::collections::BTreeMap<String, (f64, String)>,
) {
    for (k, v) in from {
        let w = into.entry(k.clone()).or_insert((0.0, String::new()));
        if v.0 > w.0 {
            *w = v.clone();
        }
    }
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
