//! Snapshots of `report::analyze`'s JSON: every reference case's scene, the scenes of the
//! paper's examples and a set of built-in scenes (each built-in hand with a contact on
//! every fingertip, soft and complete contacts, Santello synergies with a `dzr`, a solid
//! object, and grasps that leave keys `null` with warnings). Each scene's report is
//! recomputed and compared with `tests/snapshots/reports/<name>.json`:
//!
//! - the same keys, in the same order, at every level (the report's JSON is written with
//!   sorted keys; the order is part of the output);
//! - the same kinds of values (an integer stays an integer, `null` stays `null`);
//! - strings and booleans equal, numbers within `1e-12` relative. Numbers are compared
//!   with a tolerance rather than bitwise because the snapshots are files: the dense
//!   kernels are chosen per CPU at run time (AVX-512, AVX2/FMA or portable), so another
//!   machine sums in another order and differs in the last bits. The tolerance is
//!   relative to `max(|a|, |b|)` and, for entries near zero (round-off noise), to the
//!   largest entry under the same key (the matrix they belong to). On the machine that
//!   wrote the snapshots every number is bitwise equal; the test counts those that are not.
//!
//! `SYNGRASP_UPDATE_SNAPSHOTS=1 cargo test --test report_snapshots` rewrites the files
//! (after a deliberate change of the report: review the diff).
#![cfg(not(target_arch = "wasm32"))]

mod common;

use std::fmt;
use std::path::PathBuf;
use syngrasp::analysis::Options;
use syngrasp::scene::{ContactPlace, ContactSpec, ContactType, HandSpec, ObjectSpec, Shape, Solid, SynergySpec};
use syngrasp::Scene;

const RTOL: f64 = 1e-12;

fn snapshot_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/snapshots/reports")
}

fn tips(n: usize, kind: ContactType) -> Vec<ContactSpec> {
    (0..n).map(|f| ContactSpec { finger: f, place: ContactPlace::Tip, kind }).collect()
}

fn builtin(name: &str) -> Scene {
    Scene::new(HandSpec::Builtin(name.into()))
}

/// The built-in scenes of the snapshots.
fn builtin_scenes() -> Vec<(String, Scene)> {
    let mut out = vec![];
    for name in syngrasp::hands::BUILTIN_NAMES {
        let nf = syngrasp::hands::builtin(name).unwrap().fingers.len();
        let mut s = builtin(name);
        s.contacts = tips(nf, ContactType::HardFinger);
        out.push((format!("builtin_{name}_tips"), s));
    }
    let (qm, _) = syngrasp::hands::santello().unwrap();
    let paradigmatic_at = |contacts: Vec<ContactSpec>| {
        let mut s = builtin("paradigmatic");
        s.q = Some(qm.clone());
        s.contacts = contacts;
        s
    };
    out.push(("builtin_paradigmatic_soft_tips3".into(), paradigmatic_at(tips(3, ContactType::SoftFinger))));
    out.push(("builtin_paradigmatic_complete_tips2".into(), paradigmatic_at(tips(2, ContactType::Complete))));
    let mut mixed = paradigmatic_at(tips(5, ContactType::HardFinger));
    mixed.contacts[1].kind = ContactType::SoftFinger;
    mixed.contacts[2].kind = ContactType::Complete;
    mixed.contacts.push(ContactSpec {
        finger: 1,
        place: ContactPlace::Link { link: 1, alpha: 0.5 },
        kind: ContactType::HardFinger,
    });
    out.push(("builtin_paradigmatic_mixed_types".into(), mixed));
    let mut santello = paradigmatic_at(tips(5, ContactType::HardFinger));
    santello.synergies = SynergySpec::Santello;
    santello.dzr = Some(vec![0.1, -0.05, 0.0, 0.02, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    santello.load = [0.0, 0.0, -1.0, 0.0, 0.0, 0.0];
    out.push(("builtin_paradigmatic_santello_dzr".into(), santello));
    // A solid object (contacts on its surface's normals) and friction bounds.
    let mut solid = builtin("three_fingered");
    solid.q = Some(vec![0.0, 0.6, 0.6, 0.0, 0.6, 0.6, 0.6, 0.6]);
    solid.contacts = tips(3, ContactType::HardFinger);
    solid.object = ObjectSpec::Solid(Solid {
        shape: Shape::Sphere,
        center: syngrasp::math::Vec3::new(0.0, 60.0, 0.0),
        size: vec![30.0],
        rotation: syngrasp::math::Mat3::identity(),
        mesh: None,
    });
    solid.friction.mu = 0.3;
    solid.friction.fmin = 0.5;
    solid.friction.fmax = 20.0;
    out.push(("builtin_three_fingered_sphere_friction".into(), solid));
    // Singular grasps: every key that cannot be computed is null with a warning.
    out.push(("singular_paradigmatic_no_contacts".into(), builtin("paradigmatic")));
    out.push(("singular_paradigmatic_one_tip".into(), paradigmatic_at(tips(1, ContactType::HardFinger))));
    // A dzr on a singular grasp: `quasistatic` is null (it is absent without a dzr).
    let mut one_dzr = paradigmatic_at(tips(1, ContactType::HardFinger));
    one_dzr.dzr = Some(vec![0.01; 20]);
    out.push(("singular_paradigmatic_one_tip_dzr".into(), one_dzr));
    let mut stretched = builtin("three_fingered");
    stretched.contacts = tips(3, ContactType::HardFinger);
    stretched.object = ObjectSpec::Through { center: Some(syngrasp::math::Vec3::zeros()), normals: None };
    out.push(("singular_three_fingered_stretched_center".into(), stretched));
    let mut at_center = paradigmatic_at(tips(2, ContactType::HardFinger));
    // The object centre on the thumb's tip: that contact's normal is undefined.
    let tip = syngrasp::grasp::Grasp::from_scene(&at_center).unwrap().contacts[0].point;
    at_center.object = ObjectSpec::Through { center: Some(tip), normals: None };
    out.push(("singular_paradigmatic_normal_undefined".into(), at_center));
    let mut without = paradigmatic_at(tips(5, ContactType::HardFinger));
    without.synergies = SynergySpec::Santello;
    out.push((format!("{NO_WRENCH_SPACE}paradigmatic_santello_tips5"), without));
    out
}

/// Snapshots whose name starts with this are analysed with `Options::wrench_space` off.
const NO_WRENCH_SPACE: &str = "options_no_wrench_space_";

/// The scenes of the paper's examples.
fn example_scenes() -> Vec<(String, Scene)> {
    let (human, robot) = syngrasp::examples::mapping_scenes().unwrap();
    let plan = syngrasp::examples::run("planner").unwrap();
    let best = Scene::from_value(&plan["plan"]["best_scene"]).unwrap();
    vec![
        ("example_tendon".into(), syngrasp::examples::tendon_scene()),
        ("example_fourbar".into(), syngrasp::examples::fourbar().unwrap().scene),
        ("example_writing".into(), syngrasp::examples::writing_scene().unwrap()),
        ("example_mapping_human".into(), human),
        ("example_mapping_robot".into(), robot),
        ("example_planner_best".into(), best),
    ]
}

/// Every reference case's scene (`tests/common` finds the cases).
fn case_scenes() -> Vec<(String, Scene)> {
    common::cases()
        .into_iter()
        .map(|(name, doc)| {
            let scene = Scene::from_value(&doc["scene"]).unwrap_or_else(|e| panic!("case {name}: {e}"));
            (format!("case_{name}"), scene)
        })
        .collect()
}

/// A JSON value that keeps its objects' key order and tells integers from floats.
#[derive(Debug, Clone, PartialEq)]
enum J {
    Null,
    Bool(bool),
    Int(i128),
    Float(f64),
    Str(String),
    Arr(Vec<J>),
    Obj(Vec<(String, J)>),
}

impl<'de> serde::Deserialize<'de> for J {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = J;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("JSON")
            }
            fn visit_unit<E>(self) -> Result<J, E> {
                Ok(J::Null)
            }
            fn visit_bool<E>(self, b: bool) -> Result<J, E> {
                Ok(J::Bool(b))
            }
            fn visit_i64<E>(self, i: i64) -> Result<J, E> {
                Ok(J::Int(i.into()))
            }
            fn visit_u64<E>(self, u: u64) -> Result<J, E> {
                Ok(J::Int(u.into()))
            }
            fn visit_f64<E>(self, x: f64) -> Result<J, E> {
                Ok(J::Float(x))
            }
            fn visit_str<E>(self, s: &str) -> Result<J, E> {
                Ok(J::Str(s.into()))
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut a: A) -> Result<J, A::Error> {
                let mut v = vec![];
                while let Some(x) = a.next_element()? {
                    v.push(x);
                }
                Ok(J::Arr(v))
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, mut a: A) -> Result<J, A::Error> {
                let mut v = vec![];
                while let Some((k, x)) = a.next_entry()? {
                    v.push((k, x));
                }
                Ok(J::Obj(v))
            }
        }
        d.deserialize_any(V)
    }
}

fn max_abs(v: &J) -> f64 {
    match v {
        J::Float(x) => x.abs(),
        J::Int(i) => *i as f64,
        J::Arr(a) => a.iter().map(max_abs).fold(0.0, f64::max),
        J::Obj(o) => o.iter().map(|(_, x)| max_abs(x)).fold(0.0, f64::max),
        _ => 0.0,
    }
}

#[derive(Default)]
struct Diff {
    problems: Vec<String>,
    numbers: usize,
    not_bitwise: usize,
}

impl Diff {
    fn compare(&mut self, ours: &J, snap: &J, path: &str, scale: f64) {
        match (ours, snap) {
            (J::Obj(a), J::Obj(b)) => {
                let ka: Vec<&str> = a.iter().map(|(k, _)| k.as_str()).collect();
                let kb: Vec<&str> = b.iter().map(|(k, _)| k.as_str()).collect();
                if ka != kb {
                    self.problems.push(format!("{path}: keys {ka:?}, snapshot {kb:?}"));
                    return;
                }
                for ((k, x), (_, y)) in a.iter().zip(b) {
                    let p = if path.is_empty() { k.clone() } else { format!("{path}.{k}") };
                    self.compare(x, y, &p, max_abs(y));
                }
            }
            (J::Arr(a), J::Arr(b)) => {
                if a.len() != b.len() {
                    self.problems.push(format!("{path}: {} entries, snapshot {}", a.len(), b.len()));
                    return;
                }
                for (i, (x, y)) in a.iter().zip(b).enumerate() {
                    self.compare(x, y, &format!("{path}[{i}]"), scale);
                }
            }
            (J::Float(x), J::Float(y)) => {
                self.numbers += 1;
                if x.to_bits() != y.to_bits() {
                    self.not_bitwise += 1;
                    let tol = RTOL * x.abs().max(y.abs()).max(scale);
                    if (x - y).abs() > tol {
                        self.problems
                            .push(format!("{path}: {x:e}, snapshot {y:e} (|diff| {:.2e} > {tol:.2e})", (x - y).abs()));
                    }
                }
            }
            (a, b) => {
                if a != b {
                    self.problems.push(format!("{path}: {a:?}, snapshot {b:?}"));
                }
            }
        }
    }
}

fn parse(text: &str) -> J {
    serde_json::from_str(text).unwrap()
}

#[test]
fn reports_match_their_snapshots() {
    let update = std::env::var_os("SYNGRASP_UPDATE_SNAPSHOTS").is_some_and(|v| v == "1");
    let dir = snapshot_dir();
    let mut scenes = case_scenes();
    scenes.extend(example_scenes());
    scenes.extend(builtin_scenes());
    let mut names: Vec<&str> = scenes.iter().map(|(n, _)| n.as_str()).collect();
    names.sort();
    names.dedup();
    assert_eq!(names.len(), scenes.len(), "two snapshots with one name");
    if update {
        std::fs::create_dir_all(&dir).unwrap();
    }
    let (mut diff, mut failures, mut identical) = (Diff::default(), vec![], 0usize);
    for (name, scene) in &scenes {
        // A batch whose kept keys show no wrench space skips it.
        let opts = Options { wrench_space: !name.starts_with(NO_WRENCH_SPACE), ..Options::default() };
        let text = syngrasp::report::analyze_with(scene, &opts).unwrap_or_else(|e| panic!("{name}: {e}")).to_json();
        let path = dir.join(format!("{name}.json"));
        if update {
            std::fs::write(&path, &text).unwrap();
            continue;
        }
        let snap = std::fs::read_to_string(&path)
            .unwrap_or_else(|e| panic!("{}: {e} (SYNGRASP_UPDATE_SNAPSHOTS=1 writes it)", path.display()));
        identical += usize::from(text == snap);
        let mut d = Diff::default();
        d.compare(&parse(&text), &parse(&snap), "", 0.0);
        failures.extend(d.problems.iter().take(10).map(|p| format!("{name}: {p}")));
        diff.numbers += d.numbers;
        diff.not_bitwise += d.not_bitwise;
    }
    if update {
        return;
    }
    // No snapshot without its scene (a renamed or dropped scene leaves a stale file).
    for e in std::fs::read_dir(&dir).unwrap() {
        let file = e.unwrap().file_name().to_string_lossy().to_string();
        let stem = file.strip_suffix(".json").unwrap_or(&file).to_string();
        if !scenes.iter().any(|(n, _)| *n == stem) {
            failures.push(format!("{file}: a snapshot of no scene"));
        }
    }
    eprintln!(
        "{} reports ({identical} byte for byte), {} numbers, {} not bitwise equal (within {RTOL:e} relative)",
        scenes.len(),
        diff.numbers,
        diff.not_bitwise
    );
    assert!(failures.is_empty(), "{} differences:\n{}", failures.len(), failures.join("\n"));
}

/// The comparison itself finds what it must: a changed number, a missing key, a changed
/// key order, an integer turned float.
#[test]
fn the_comparison_sees_differences() {
    let base = parse(r#"{"a":[[1.0,2.0]],"b":{"n":3,"x":null}}"#);
    let same = parse(r#"{"a":[[1.0,2.0000000000000004]],"b":{"n":3,"x":null}}"#);
    let mut d = Diff::default();
    d.compare(&same, &base, "", 0.0);
    assert!(d.problems.is_empty(), "{:?}", d.problems);
    assert_eq!(d.not_bitwise, 1);
    for other in [
        r#"{"a":[[1.0,2.1]],"b":{"n":3,"x":null}}"#,
        r#"{"a":[[1.0,2.0]],"b":{"n":3}}"#,
        r#"{"b":{"n":3,"x":null},"a":[[1.0,2.0]]}"#,
        r#"{"a":[[1.0,2.0]],"b":{"n":3.0,"x":null}}"#,
        r#"{"a":[[1.0,2.0]],"b":{"n":3,"x":0.0}}"#,
        r#"{"a":[[1.0]],"b":{"n":3,"x":null}}"#,
    ] {
        let mut d = Diff::default();
        d.compare(&parse(other), &base, "", 0.0);
        assert!(!d.problems.is_empty(), "{other} passed");
    }
}
