//! Hardening: every malformed scene gives an error that names the offending field
//! by its JSON path and says what was expected; numerically hard but valid scenes give a
//! report with no NaN or infinity, where every undefined value is `null` with a warning.
//!
//! The malformed scenes are a table: each row is one edit of a valid scene, the exact path
//! the error must name (`None` for a parse error) and a phrase its message must contain.
// Native only: it reads files, spawns processes or is too slow for the wasm runner.
#![cfg(not(target_arch = "wasm32"))]

mod common;

use serde_json::{json, Value};
use std::process::Command;
use syngrasp::{analyze, Error, Scene};

// ---------------------------------------------------------------------------------------
// Base scenes and edits
// ---------------------------------------------------------------------------------------

fn identity4() -> Value {
    json!([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])
}

/// A valid paradigmatic scene: 20 joints, 5 fingers of 4 links, 5 fingertip contacts.
fn paradigmatic() -> Value {
    let q: Vec<f64> = (0..20).map(|i| 0.1 + 0.02 * i as f64).collect();
    json!({
        "version": 1,
        "hand": { "model": "paradigmatic" },
        "pose": identity4(),
        "q": q,
        "synergies": "identity",
        "contacts": [
            { "finger": 0, "tip": true, "type": "hard_finger" },
            { "finger": 1, "tip": true, "type": "hard_finger" },
            { "finger": 2, "tip": true, "type": "hard_finger" },
            { "finger": 3, "link": 2, "alpha": 0.5, "type": "hard_finger" },
            { "finger": 4, "tip": true, "type": "hard_finger" }
        ],
        "object": { "center": null, "normals": null },
        "stiffness": { "contact": 1, "joint": 1, "synergy": 1 },
        "load": [0, 0, 0, 0, 0, 0],
        "dzr": null
    })
}

/// A custom two-finger planar gripper (2 + 2 joints), 2 fingertip contacts.
fn gripper_hand() -> Value {
    json!({
        "name": "gripper",
        "fingers": [
            { "dh": [[0, 40, 0, 0], [0, 30, 0, 0]], "base": [[1, 0, 0, -20], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]] },
            { "dh": [[0, 40, 0, 0], [0, 30, 0, 0]], "base": [[-1, 0, 0, 20], [0, -1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]] }
        ]
    })
}

fn gripper() -> Value {
    json!({
        "version": 1,
        "hand": gripper_hand(),
        "q": [0.8, 0.6, -0.8, -0.6],
        "contacts": [ { "finger": 0, "tip": true }, { "finger": 1, "tip": true } ]
    })
}

/// `v` with the value at JSON pointer `ptr` set to `new` (the parent must exist; an
/// object parent gets the key, an array parent gets the element replaced or appended).
fn set(mut v: Value, ptr: &str, new: Value) -> Value {
    let (parent, key) = ptr.rsplit_once('/').expect("pointer");
    let p = if parent.is_empty() { &mut v } else { v.pointer_mut(parent).unwrap_or_else(|| panic!("no {parent}")) };
    match p {
        Value::Object(m) => {
            m.insert(key.to_string(), new);
        }
        Value::Array(a) => {
            let i: usize = key.parse().unwrap();
            if i < a.len() {
                a[i] = new;
            } else {
                a.push(new);
            }
        }
        _ => panic!("{parent} is not a container"),
    }
    v
}

/// `v` without the key (or array element) at `ptr`.
fn del(mut v: Value, ptr: &str) -> Value {
    let (parent, key) = ptr.rsplit_once('/').expect("pointer");
    let p = if parent.is_empty() { &mut v } else { v.pointer_mut(parent).unwrap() };
    match p {
        Value::Object(m) => {
            m.remove(key).unwrap_or_else(|| panic!("no key {ptr}"));
        }
        Value::Array(a) => {
            a.remove(key.parse::<usize>().unwrap());
        }
        _ => panic!(),
    }
    v
}

fn zeros(n: usize) -> Value {
    json!(vec![0.0; n])
}

fn identity(n: usize) -> Value {
    Value::Array(
        (0..n).map(|i| Value::Array((0..n).map(|j| json!(if i == j { 1.0 } else { 0.0 })).collect())).collect(),
    )
}

fn tip(f: usize) -> Value {
    json!({ "finger": f, "tip": true })
}

fn finger(rows: usize) -> Value {
    json!({ "dh": vec![json!([0, 10, 0, 0]); rows] })
}

/// The error of a scene: parsing, then resolving and analysing it.
fn error_of(v: &Value) -> Result<Error, String> {
    match Scene::from_value(v) {
        Err(e) => Ok(e),
        Ok(s) => match analyze(&s) {
            Err(e) => Ok(e),
            Ok(_) => Err("the scene was accepted".into()),
        },
    }
}

struct Case {
    name: &'static str,
    scene: Value,
    path: &'static str,
    phrase: &'static str,
}

fn case(name: &'static str, scene: Value, path: &'static str, phrase: &'static str) -> Case {
    Case { name, scene, path, phrase }
}

fn check_cases(cases: Vec<Case>) {
    let mut failures = vec![];
    for c in &cases {
        match error_of(&c.scene) {
            Err(e) => failures.push(format!("{}: expected an error at '{}', but {e}", c.name, c.path)),
            Ok(e) => {
                let msg = e.to_string();
                if e.path() != Some(c.path) {
                    failures.push(format!("{}: expected path '{}', got {:?} ({msg})", c.name, c.path, e.path()));
                } else if !msg.contains(c.phrase) {
                    failures.push(format!("{}: message '{msg}' lacks '{}'", c.name, c.phrase));
                } else if !c.path.is_empty() && !msg.starts_with(&format!("{}: ", c.path)) {
                    failures.push(format!("{}: message '{msg}' does not start with its path", c.name));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{} of {} cases failed:\n{}", failures.len(), cases.len(), failures.join("\n"));
}

#[test]
fn base_scenes_are_valid() {
    for v in [paradigmatic(), gripper()] {
        let s = Scene::from_value(&v).unwrap();
        analyze(&s).unwrap();
    }
}

// ---------------------------------------------------------------------------------------
// The table of malformed scenes, one group per field
// ---------------------------------------------------------------------------------------

#[test]
fn top_level_and_version() {
    let p = paradigmatic;
    check_cases(vec![
        case("scene is an array", json!([1, 2]), "", "expected a scene object, got an array"),
        case("scene is a string", json!("scene"), "", "expected a scene object, got a string"),
        case("scene is null", Value::Null, "", "expected a scene object, got null"),
        case("version missing", del(p(), "/version"), "version", "is required"),
        case("version null", set(p(), "/version", Value::Null), "version", "is required"),
        case("version 2", set(p(), "/version", json!(2)), "version", "unsupported version 2"),
        case("version 0", set(p(), "/version", json!(0)), "version", "unsupported version 0"),
        case("version huge", set(p(), "/version", json!(u64::MAX)), "version", "unsupported version"),
        case(
            "version string",
            set(p(), "/version", json!("1")),
            "version",
            "expected a non-negative integer, got a string",
        ),
        case("version negative", set(p(), "/version", json!(-1)), "version", "expected a non-negative integer"),
        case("version fraction", set(p(), "/version", json!(1.5)), "version", "expected a non-negative integer"),
        case("unknown key (typo)", set(p(), "/contact", json!([])), "contact", "unknown field"),
        case(
            "typo suggestion",
            set(del(p(), "/stiffness"), "/stifness", json!({})),
            "stifness",
            "did you mean 'stiffness'",
        ),
        case("unknown key, upper case", set(p(), "/Q", zeros(20)), "Q", "unknown field"),
        case("name not a string", set(p(), "/name", json!(5)), "name", "expected a string, got a number"),
    ]);
}

#[test]
fn hand_field() {
    let p = paradigmatic;
    let g = gripper;
    let four_rows = |n: usize| -> Value { json!(vec![json!([0, 10, 0, 0]); n]) };
    let scaled = json!([[2, 0, 0, 0], [0, 2, 0, 0], [0, 0, 2, 0], [0, 0, 0, 1]]);
    let sheared = json!([[1, 0.1, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]);
    check_cases(vec![
        case("hand missing", del(p(), "/hand"), "hand", "is required"),
        case("hand null", set(p(), "/hand", Value::Null), "hand", "is required"),
        case("hand a string", set(p(), "/hand", json!("paradigmatic")), "hand", "expected an object, got a string"),
        case("hand an array", set(p(), "/hand", json!([])), "hand", "expected an object, got an array"),
        case(
            "unknown model",
            set(p(), "/hand/model", json!("robotiq")),
            "hand.model",
            "unknown hand 'robotiq' (expected one of: paradigmatic",
        ),
        case("model not a string", set(p(), "/hand/model", json!(3)), "hand.model", "expected a string, got a number"),
        case("model with an extra key", set(p(), "/hand/fingers", json!([])), "hand.fingers", "unknown field"),
        case("custom hand without fingers", set(p(), "/hand", json!({"name": "x"})), "hand.fingers", "is required"),
        case("custom hand typo", set(g(), "/hand/fingerz", json!([])), "hand.fingerz", "unknown field"),
        case(
            "fingers not an array",
            set(g(), "/hand/fingers", json!({})),
            "hand.fingers",
            "expected an array, got an object",
        ),
        case("no fingers", set(g(), "/hand/fingers", json!([])), "hand.fingers", "at least one finger"),
        case(
            "too many fingers",
            set(g(), "/hand/fingers", json!(vec![finger(1); 17])),
            "hand.fingers",
            "has 17 fingers, at most 16 allowed",
        ),
        case(
            "too many joints in all",
            set(g(), "/hand/fingers", json!(vec![finger(16); 5])),
            "hand.fingers",
            "has 80 joints in all, at most 64 allowed",
        ),
        case(
            "finger not an object",
            set(g(), "/hand/fingers/1", json!([0])),
            "hand.fingers[1]",
            "expected an object, got an array",
        ),
        case("finger typo", set(g(), "/hand/fingers/1/bsae", identity4()), "hand.fingers[1].bsae", "unknown field"),
        case("dh missing", del(g(), "/hand/fingers/0/dh"), "hand.fingers[0].dh", "is required"),
        case(
            "dh not an array",
            set(g(), "/hand/fingers/0/dh", json!(1)),
            "hand.fingers[0].dh",
            "expected an array, got a number",
        ),
        case("dh empty", set(g(), "/hand/fingers/0/dh", json!([])), "hand.fingers[0].dh", "at least one joint"),
        case(
            "too many joints in a finger",
            set(g(), "/hand/fingers/0/dh", four_rows(17)),
            "hand.fingers[0].dh",
            "has 17 rows, at most 16 allowed",
        ),
        case(
            "dh row of 3",
            set(g(), "/hand/fingers/0/dh/0", json!([0, 1, 0])),
            "hand.fingers[0].dh[0]",
            "expected 4 values [alpha, a, theta, d], got 3",
        ),
        case(
            "dh row of 5",
            set(g(), "/hand/fingers/1/dh/1", json!([0, 1, 0, 0, 0])),
            "hand.fingers[1].dh[1]",
            "expected 4 values [alpha, a, theta, d], got 5",
        ),
        case("dh row empty", set(g(), "/hand/fingers/1/dh/0", json!([])), "hand.fingers[1].dh[0]", "expected 4 values"),
        case(
            "dh row a number",
            set(g(), "/hand/fingers/1/dh/0", json!(4)),
            "hand.fingers[1].dh[0]",
            "expected an array, got a number",
        ),
        case(
            "dh entry a string",
            set(g(), "/hand/fingers/0/dh/1/1", json!("30")),
            "hand.fingers[0].dh[1][1]",
            "expected a number, got a string",
        ),
        case(
            "dh entry null",
            set(g(), "/hand/fingers/0/dh/1/3", Value::Null),
            "hand.fingers[0].dh[1][3]",
            "expected a number, got null",
        ),
        case(
            "base not 4x4",
            set(g(), "/hand/fingers/0/base", identity(3)),
            "hand.fingers[0].base",
            "expected a 4x4 matrix",
        ),
        case(
            "base row short",
            set(g(), "/hand/fingers/0/base/2", json!([0, 0, 1])),
            "hand.fingers[0].base[2]",
            "expected 4 values, got 3",
        ),
        case("base scaled", set(g(), "/hand/fingers/1/base", scaled), "hand.fingers[1].base", "not a rotation"),
        case("base sheared", set(g(), "/hand/fingers/1/base", sheared), "hand.fingers[1].base", "not a rotation"),
        case(
            "base last row",
            set(g(), "/hand/fingers/0/base/3", json!([0, 0, 1, 1])),
            "hand.fingers[0].base[3]",
            "must be [0, 0, 0, 1]",
        ),
        case(
            "axes zero",
            set(g(), "/hand/fingers/0/axes", json!([[0, 0, 1], [0, 0, 0]])),
            "hand.fingers[0].axes[1]",
            "must not be zero",
        ),
        case(
            "axes wrong count",
            set(g(), "/hand/fingers/0/axes", json!([[0, 0, 1]])),
            "hand.fingers[0].axes",
            "expected a 2x3 matrix",
        ),
        case(
            "n_joints disagrees with dh",
            set(g(), "/hand/fingers/0/n_joints", json!(3)),
            "hand.fingers[0].n_joints",
            "expected 2 (the rows of dh), got 3",
        ),
        case(
            "finger name not a string",
            set(g(), "/hand/fingers/0/name", json!(1)),
            "hand.fingers[0].name",
            "expected a string",
        ),
        case(
            "hand name not a string",
            set(g(), "/hand/name", json!([])),
            "hand.name",
            "expected a string, got an array",
        ),
        case("hand name too long", set(g(), "/hand/name", json!("x".repeat(200))), "hand.name", "longer than 128"),
        case("hand_type not a string", set(g(), "/hand/hand_type", json!(1)), "hand.hand_type", "expected a string"),
        case(
            "limits wrong rows",
            set(g(), "/hand/limits", json!([[0, 1]])),
            "hand.limits",
            "expected a 4x2 matrix (4 rows), got 1 rows",
        ),
        case(
            "limits wrong width",
            set(g(), "/hand/limits", json!([[0, 1], [0, 1], [0], [0, 1]])),
            "hand.limits[2]",
            "expected 2 values, got 1",
        ),
        case(
            "limits and joint_limits",
            set(
                set(g(), "/hand/limits", json!(vec![json!([0, 1]); 4])),
                "/hand/joint_limits",
                json!(vec![json!([0, 1]); 4]),
            ),
            "hand.joint_limits",
            "give limits or joint_limits, not both",
        ),
    ]);
}

#[test]
fn pose_field() {
    let p = paradigmatic;
    let reflection = json!([[-1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]);
    let rot45_scaled = json!([[0.8, -0.8, 0, 0], [0.8, 0.8, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]);
    check_cases(vec![
        case("pose not an array", set(p(), "/pose", json!(1)), "pose", "expected an array, got a number"),
        case(
            "pose 3x4",
            set(p(), "/pose", json!([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0]])),
            "pose",
            "expected a 4x4 matrix (4 rows), got 3 rows",
        ),
        case(
            "pose 5 rows",
            set(p(), "/pose/4", json!([0, 0, 0, 1])),
            "pose",
            "expected a 4x4 matrix (4 rows), got 5 rows",
        ),
        case("pose row of 3", set(p(), "/pose/1", json!([0, 1, 0])), "pose[1]", "expected 4 values, got 3"),
        case("pose flat", set(p(), "/pose", json!([1, 0, 0, 0])), "pose[0]", "expected an array, got a number"),
        case(
            "pose entry a string",
            set(p(), "/pose/0/3", json!("10")),
            "pose[0][3]",
            "expected a number, got a string",
        ),
        case("pose last row", set(p(), "/pose/3", json!([0, 0, 0, 2])), "pose[3]", "must be [0, 0, 0, 1]"),
        case(
            "pose last row with perspective",
            set(p(), "/pose/3", json!([0.1, 0, 0, 1])),
            "pose[3]",
            "must be [0, 0, 0, 1]",
        ),
        case("pose scaled rotation", set(p(), "/pose", rot45_scaled), "pose", "not a rotation"),
        case("pose reflection", set(p(), "/pose", reflection), "pose", "not a rotation"),
    ]);
}

#[test]
fn q_field() {
    let p = paradigmatic;
    check_cases(vec![
        case("q short", set(p(), "/q", json!([0.1, 0.2])), "q", "q: expected 20 values, got 2"),
        case("q long", set(p(), "/q", zeros(21)), "q", "expected 20 values, got 21"),
        case("q empty", set(p(), "/q", json!([])), "q", "expected 20 values, got 0"),
        case("q too long for any hand", set(p(), "/q", zeros(65)), "q", "has 65 values, at most 64 allowed"),
        case("q a number", set(p(), "/q", json!(0.5)), "q", "expected an array, got a number"),
        case("q with a string", set(p(), "/q/3", json!("0.2")), "q[3]", "expected a number, got a string"),
        case("q with null", set(p(), "/q/0", Value::Null), "q[0]", "expected a number, got null"),
        case("q with an array", set(p(), "/q/19", json!([0.1])), "q[19]", "expected a number, got an array"),
        case("q with a boolean", set(p(), "/q/7", json!(true)), "q[7]", "expected a number, got a boolean"),
        case("q for the custom hand", set(gripper(), "/q", zeros(20)), "q", "expected 4 values, got 20"),
    ]);
}

#[test]
fn synergies_field() {
    let p = paradigmatic;
    let s3 = json!(vec![json!([1.0, 0.0]); 3]);
    let s20_ragged = set(json!(vec![json!([1.0, 0.0]); 20]), "/5", json!([1.0]));
    check_cases(vec![
        case("unknown name", set(p(), "/synergies", json!("santelo")), "synergies", "unknown synergies 'santelo'"),
        case(
            "a boolean",
            set(p(), "/synergies", json!(true)),
            "synergies",
            "expected \"identity\", \"santello\" or an nq x nz matrix, got a boolean",
        ),
        case("an object", set(p(), "/synergies", json!({})), "synergies", "got an object"),
        case("wrong row count", set(p(), "/synergies", s3), "synergies", "expected 20 rows (one per joint), got 3"),
        case("no columns", set(p(), "/synergies", json!(vec![json!([]); 20])), "synergies", "at least one column"),
        case("ragged rows", set(p(), "/synergies", s20_ragged), "synergies[5]", "expected 2 values (as row 0), got 1"),
        case(
            "entry a string",
            set(p(), "/synergies", set(identity(20), "/2/2", json!("1"))),
            "synergies[2][2]",
            "expected a number, got a string",
        ),
        case(
            "too many columns",
            set(p(), "/synergies", json!(vec![zeros(65); 20])),
            "synergies[0]",
            "has 65 values, at most 64 allowed",
        ),
        case(
            "santello on three_fingered",
            json!({"version": 1, "hand": {"model": "three_fingered"}, "synergies": "santello", "contacts": [tip(0), tip(1)]}),
            "synergies",
            "paradigmatic hand only",
        ),
        case(
            "santello on a custom hand",
            set(gripper(), "/synergies", json!("santello")),
            "synergies",
            "paradigmatic hand only",
        ),
        case(
            "santello with a wrong dzr",
            set(set(p(), "/synergies", json!("santello")), "/dzr", zeros(20)),
            "dzr",
            "expected 15 values (one per synergy), got 20",
        ),
    ]);
}

#[test]
fn contacts_field() {
    let p = paradigmatic;
    check_cases(vec![
        case(
            "not an array",
            set(p(), "/contacts", json!({"finger": 0})),
            "contacts",
            "expected an array, got an object",
        ),
        case(
            "too many",
            set(p(), "/contacts", json!(vec![tip(0); 65])),
            "contacts",
            "has 65 contacts, at most 64 allowed",
        ),
        case("element a number", set(p(), "/contacts/2", json!(2)), "contacts[2]", "expected an object, got a number"),
        case("finger missing", del(p(), "/contacts/1/finger"), "contacts[1].finger", "is required"),
        case(
            "finger out of range",
            set(p(), "/contacts/1/finger", json!(5)),
            "contacts[1].finger",
            "the hand has 5 fingers (0..4)",
        ),
        case(
            "finger far out of range",
            set(p(), "/contacts/1/finger", json!(u64::MAX)),
            "contacts[1].finger",
            "the hand has 5 fingers",
        ),
        case(
            "finger negative",
            set(p(), "/contacts/0/finger", json!(-1)),
            "contacts[0].finger",
            "expected a non-negative integer",
        ),
        case(
            "finger fractional",
            set(p(), "/contacts/0/finger", json!(0.5)),
            "contacts[0].finger",
            "expected a non-negative integer",
        ),
        case(
            "finger a string",
            set(p(), "/contacts/0/finger", json!("0")),
            "contacts[0].finger",
            "expected a non-negative integer, got a string",
        ),
        case(
            "link out of range",
            set(set(p(), "/contacts/3/link", json!(4)), "/contacts/3/finger", json!(1)),
            "contacts[3].link",
            "contacts[3].link: finger 1 has 4 links (0..3)",
        ),
        case(
            "link out of range, custom",
            set(gripper(), "/contacts/1", json!({"finger": 1, "link": 2})),
            "contacts[1].link",
            "finger 1 has 2 links (0..1)",
        ),
        case("link missing", del(p(), "/contacts/3/link"), "contacts[3].link", "is required (or \"tip\": true)"),
        case(
            "link negative",
            set(p(), "/contacts/3/link", json!(-2)),
            "contacts[3].link",
            "expected a non-negative integer",
        ),
        case(
            "alpha above 1",
            set(p(), "/contacts/3/alpha", json!(1.5)),
            "contacts[3].alpha",
            "must be in [0, 1], got 1.5",
        ),
        case("alpha negative", set(p(), "/contacts/3/alpha", json!(-0.01)), "contacts[3].alpha", "must be in [0, 1]"),
        case(
            "alpha a string",
            set(p(), "/contacts/3/alpha", json!("half")),
            "contacts[3].alpha",
            "expected a number, got a string",
        ),
        case(
            "unknown type",
            set(p(), "/contacts/4/type", json!("soft")),
            "contacts[4].type",
            "unknown contact type 'soft' (expected hard_finger, soft_finger or complete)",
        ),
        case(
            "type a number",
            set(p(), "/contacts/4/type", json!(2)),
            "contacts[4].type",
            "expected a string, got a number",
        ),
        case(
            "tip with link",
            set(p(), "/contacts/0/link", json!(3)),
            "contacts[0].tip",
            "a fingertip contact takes no link or alpha",
        ),
        case("tip with alpha", set(p(), "/contacts/0/alpha", json!(1)), "contacts[0].tip", "takes no link or alpha"),
        case(
            "tip not a boolean",
            set(p(), "/contacts/0/tip", json!(1)),
            "contacts[0].tip",
            "expected true or false, got a number",
        ),
        case("contact typo", set(p(), "/contacts/2/fingr", json!(2)), "contacts[2].fingr", "unknown field"),
        case(
            "contact typo suggestion",
            set(p(), "/contacts/2/typ", json!("complete")),
            "contacts[2].typ",
            "did you mean 'type'",
        ),
    ]);
}

#[test]
fn object_field() {
    let p = paradigmatic;
    let sphere = || set(p(), "/object", json!({"shape": "sphere", "center": [0, 40, 30], "size": 20}));
    let cube = || set(p(), "/object", json!({"shape": "cube", "center": [0, 40, 30], "size": [10, 20, 30]}));
    let rot_bad = json!([[1, 0, 0], [0, 1, 0], [0, 0, 2]]);
    check_cases(vec![
        case(
            "object not an object",
            set(p(), "/object", json!([0, 0, 0])),
            "object",
            "expected an object, got an array",
        ),
        case("object typo", set(p(), "/object/centre", json!([0, 0, 0])), "object.centre", "did you mean 'center'"),
        case("center of 2", set(p(), "/object/center", json!([0, 40])), "object.center", "expected 3 values, got 2"),
        case(
            "center of 4",
            set(p(), "/object/center", json!([0, 40, 30, 1])),
            "object.center",
            "expected 3 values, got 4",
        ),
        case(
            "center a string",
            set(p(), "/object/center", json!("origin")),
            "object.center",
            "expected an array, got a string",
        ),
        case(
            "center entry a string",
            set(p(), "/object/center", json!([0, "40", 30])),
            "object.center[1]",
            "expected a number, got a string",
        ),
        case(
            "normals wrong count",
            set(p(), "/object/normals", json!([[1, 0, 0], [0, 1, 0]])),
            "object.normals",
            "expected 5 rows (one per contact), got 2",
        ),
        case(
            "normals not an array",
            set(p(), "/object/normals", json!(1)),
            "object.normals",
            "expected an array, got a number",
        ),
        case(
            "normals row of 2",
            set(p(), "/object/normals", json!([[1, 0, 0], [0, 1]])),
            "object.normals[1]",
            "expected 3 values, got 2",
        ),
        case(
            "normals too many rows",
            set(p(), "/object/normals", json!(vec![json!([1, 0, 0]); 65])),
            "object.normals",
            "has 65 rows, at most 64 allowed",
        ),
        case(
            "zero normal",
            set(p(), "/object/normals", json!(vec![json!([0, 0, 0]); 5])),
            "object.normals[0]",
            "a normal must not be zero",
        ),
        case(
            "overflowing normal",
            set(p(), "/object/normals", json!(vec![json!([1e300, 1e300, 1e300]); 5])),
            "object.normals[0][0]",
            "magnitude at most 1e15",
        ),
        case(
            "unknown shape",
            set(sphere(), "/object/shape", json!("torus")),
            "object.shape",
            "unknown shape 'torus' (expected sphere, cube, cylinder or mesh)",
        ),
        case(
            "shape a number",
            set(sphere(), "/object/shape", json!(1)),
            "object.shape",
            "expected a string, got a number",
        ),
        // Without a centre the solid is placed for the hand at its posture, which must fit.
        case("solid without center, short q", set(del(sphere(), "/object/center"), "/q", zeros(3)), "q", "expected 20"),
        case("solid without size, short q", set(del(sphere(), "/object/size"), "/q", zeros(3)), "q", "expected 20"),
        case(
            "solid without center, bad size",
            set(del(sphere(), "/object/center"), "/object/size", json!(-1)),
            "object.size",
            "must be positive",
        ),
        case(
            "solid without size, bad rotation",
            set(del(sphere(), "/object/size"), "/object/rotation", identity(2)),
            "object.rotation",
            "3x3",
        ),
        case("negative size", set(sphere(), "/object/size", json!(-5)), "object.size", "must be positive"),
        case("zero size", set(sphere(), "/object/size", json!(0)), "object.size", "must be positive"),
        case(
            "size a string",
            set(sphere(), "/object/size", json!("big")),
            "object.size",
            "expected a number, got a string",
        ),
        case("cube size of 2", set(cube(), "/object/size", json!([10, 20])), "object.size", "expected 3 values, got 2"),
        case(
            "cube size negative entry",
            set(cube(), "/object/size/1", json!(-20)),
            "object.size[1]",
            "must be positive",
        ),
        case("bad rotation", set(sphere(), "/object/rotation", rot_bad), "object.rotation", "not a rotation"),
        case(
            "rotation 2x2",
            set(sphere(), "/object/rotation", identity(2)),
            "object.rotation",
            "expected a 3x3 matrix",
        ),
        case("solid with normals", set(sphere(), "/object/normals", Value::Null), "object.normals", "unknown field"),
    ]);
}

#[test]
fn stiffness_field() {
    let p = paradigmatic;
    let mut nonsym = identity(15);
    nonsym[0][1] = json!(0.5);
    let mut indefinite = identity(20);
    indefinite[3][3] = json!(-1.0);
    let singular = json!([[1, 1], [1, 1]]);
    let s2 = || set(p(), "/synergies", json!(vec![json!([1.0, 0.0]); 20]));
    check_cases(vec![
        case(
            "stiffness not an object",
            set(p(), "/stiffness", json!(1)),
            "stiffness",
            "expected an object, got a number",
        ),
        case("stiffness typo", set(p(), "/stiffness/joints", json!(1)), "stiffness.joints", "did you mean 'joint'"),
        case(
            "negative contact",
            set(p(), "/stiffness/contact", json!(-1)),
            "stiffness.contact",
            "must be positive, got -1",
        ),
        case("zero joint", set(p(), "/stiffness/joint", json!(0)), "stiffness.joint", "must be positive, got 0"),
        case(
            "synergy a string",
            set(p(), "/stiffness/synergy", json!("stiff")),
            "stiffness.synergy",
            "expected a positive number or a matrix, got a string",
        ),
        case(
            "contact wrong size",
            set(p(), "/stiffness/contact", identity(3)),
            "stiffness.contact",
            "expected a 15x15 matrix, got 3x3",
        ),
        case(
            "joint wrong size",
            set(p(), "/stiffness/joint", identity(15)),
            "stiffness.joint",
            "expected a 20x20 matrix, got 15x15",
        ),
        case(
            "joint not square",
            set(p(), "/stiffness/joint", json!(vec![zeros(3); 20])),
            "stiffness.joint",
            "expected a 20x20 matrix, got 20x3",
        ),
        case(
            "joint empty",
            set(p(), "/stiffness/joint", json!([])),
            "stiffness.joint",
            "expected a 20x20 matrix, got 0x0",
        ),
        case(
            "contact ragged",
            set(p(), "/stiffness/contact", json!([[1, 0], [0]])),
            "stiffness.contact[1]",
            "expected 2 values (as row 0), got 1",
        ),
        case(
            "contact entry a string",
            set(p(), "/stiffness/contact", json!([[1, "0"], [0, 1]])),
            "stiffness.contact[0][1]",
            "expected a number, got a string",
        ),
        case("contact non-symmetric", set(p(), "/stiffness/contact", nonsym), "stiffness.contact", "must be symmetric"),
        case(
            "joint indefinite",
            set(p(), "/stiffness/joint", indefinite),
            "stiffness.joint",
            "must be positive definite",
        ),
        case(
            "synergy singular",
            set(s2(), "/stiffness/synergy", singular),
            "stiffness.synergy",
            "must be positive definite",
        ),
        case(
            "synergy wrong size",
            set(s2(), "/stiffness/synergy", identity(3)),
            "stiffness.synergy",
            "expected a 2x2 matrix, got 3x3",
        ),
    ]);
}

#[test]
fn load_dzr_friction_fields() {
    let p = paradigmatic;
    check_cases(vec![
        case("load of 3", set(p(), "/load", json!([0, 0, 1])), "load", "expected 6 values, got 3"),
        case("load a number", set(p(), "/load", json!(1)), "load", "expected an array, got a number"),
        case("load entry a string", set(p(), "/load/5", json!("1")), "load[5]", "expected a number, got a string"),
        case("dzr wrong length", set(p(), "/dzr", json!([1, 0])), "dzr", "expected 20 values (one per synergy), got 2"),
        case("dzr too long", set(p(), "/dzr", zeros(65)), "dzr", "has 65 values, at most 64 allowed"),
        case("dzr entry null", set(p(), "/dzr", json!([1, null])), "dzr[1]", "expected a number, got null"),
        case("dzr an object", set(p(), "/dzr", json!({})), "dzr", "expected an array, got an object"),
        case(
            "friction not an object",
            set(p(), "/friction", json!(0.5)),
            "friction",
            "expected an object, got a number",
        ),
        case("friction typo", set(p(), "/friction", json!({"muu": 0.5})), "friction.muu", "did you mean 'mu'"),
        case("mu negative", set(p(), "/friction", json!({"mu": -0.5})), "friction.mu", "must be positive"),
        case("mu zero", set(p(), "/friction", json!({"mu": 0})), "friction.mu", "must be positive"),
        case(
            "mu a string",
            set(p(), "/friction", json!({"mu": "high"})),
            "friction.mu",
            "expected a number, got a string",
        ),
        case("fmin negative", set(p(), "/friction", json!({"fmin": -1})), "friction.fmin", "must not be negative"),
        case(
            "fmax below fmin",
            set(p(), "/friction", json!({"fmin": 5, "fmax": 2})),
            "friction.fmax",
            "must be greater than fmin (5)",
        ),
        case(
            "fmax below default fmin",
            set(p(), "/friction", json!({"fmax": 0.5})),
            "friction.fmax",
            "must be greater than fmin (1)",
        ),
        case(
            "fmax a boolean",
            set(p(), "/friction", json!({"fmax": false})),
            "friction.fmax",
            "expected a number, got a boolean",
        ),
    ]);
}

// ---------------------------------------------------------------------------------------
// Text that is not a (complete) scene
// ---------------------------------------------------------------------------------------

#[test]
fn not_json_is_a_parse_error() {
    let valid = paradigmatic().to_string();
    let texts: Vec<(String, &str)> = vec![
        (String::new(), "not valid JSON"),
        ("hello".into(), "not valid JSON"),
        ("{version: 1}".into(), "not valid JSON"),
        (valid[..valid.len() / 2].to_string(), "not valid JSON"),
        (valid[..valid.len() - 1].to_string(), "not valid JSON"),
        (format!("{valid} {{}}"), "not valid JSON"),
        (format!("{valid},"), "not valid JSON"),
        ("1e400".into(), "number out of range"),
        ("{\"version\": 1, \"hand\": {\"model\": \"paradigmatic\"}, \"q\": [NaN]}".into(), "not valid JSON"),
        ("{\"version\": 1, \"hand\": {\"model\": \"paradigmatic\"}, \"q\": [Infinity]}".into(), "not valid JSON"),
        ("{\"version\": 1, \"version\": 2}".into(), "duplicate field"),
        (format!("{}{}", "[".repeat(200), "]".repeat(200)), "not valid JSON"),
        (format!("{{\"version\": 1, \"name\": \"{}\"}}", "x".repeat(syngrasp::limits::MAX_SCENE_BYTES)), "at most"),
        ("\u{feff}{}".into(), "not valid JSON"),
    ];
    let mut failures = vec![];
    for (t, phrase) in &texts {
        let short: String = t.chars().take(60).collect();
        match Scene::from_json(t) {
            Ok(_) => failures.push(format!("'{short}' was accepted")),
            Err(e @ Error::Parse { .. }) => {
                if !e.to_string().contains(phrase) {
                    failures.push(format!("'{short}': '{e}' lacks '{phrase}'"));
                }
                assert_eq!(e.path(), None);
            }
            Err(e) => failures.push(format!("'{short}': expected a parse error, got {e:?}")),
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// A number beyond the range of `f64` (`1e400`: valid JSON, but no `f64` holds it) is
/// refused naming its field, like every other bad value, not as a bare parse error.
#[test]
fn numbers_out_of_range_name_their_field() {
    let p = paradigmatic;
    // The scene text with the value at `ptr` written as `literal`.
    let text = |v: Value, ptr: &str, literal: &str| set(v, ptr, json!("@@")).to_string().replace("\"@@\"", literal);
    let solid = |size: Value| json!({"shape": "cylinder", "center": [0, 0, 0], "size": size});
    let cases = vec![
        ("q", text(p(), "/q/0", "1e400"), "q[0]"),
        ("q negative", text(p(), "/q/7", "-1e400"), "q[7]"),
        ("pose", text(p(), "/pose/1/3", "1e999"), "pose[1][3]"),
        ("contact alpha", text(p(), "/contacts/3/alpha", "2e308"), "contacts[3].alpha"),
        (
            "object size entry",
            text(set(p(), "/object", solid(json!([20, 40]))), "/object/size/1", "1e400"),
            "object.size[1]",
        ),
        (
            "object size scalar",
            text(
                set(p(), "/object", json!({"shape": "sphere", "center": [0, 0, 0], "size": 1})),
                "/object/size",
                "1e400",
            ),
            "object.size",
        ),
        (
            "object center",
            text(set(p(), "/object", solid(json!([20, 40]))), "/object/center/2", "-1e400"),
            "object.center[2]",
        ),
        ("load", text(p(), "/load/0", "-1e400"), "load[0]"),
        (
            "stiffness matrix",
            text(set(p(), "/stiffness/joint", identity(20)), "/stiffness/joint/3/3", "1e400"),
            "stiffness.joint[3][3]",
        ),
        ("custom hand", text(gripper(), "/hand/fingers/1/dh/0/1", "1e400"), "hand.fingers[1].dh[0][1]"),
    ];
    let mut failures = vec![];
    for (name, t, path) in &cases {
        assert!(t.contains("e400") || t.contains("e999") || t.contains("e308"), "{name}: {t}");
        match Scene::from_json(t) {
            Ok(_) => failures.push(format!("{name}: accepted")),
            Err(e) => {
                let msg = e.to_string();
                if e.path() != Some(*path) {
                    failures.push(format!("{name}: expected path '{path}', got {:?} ({msg})", e.path()));
                } else if !msg.starts_with(&format!("{path}: number out of range at line 1 column ")) {
                    failures.push(format!("{name}: message '{msg}'"));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    // The same scenes with a large but representable number are read, and the value is
    // then refused by its magnitude at the same path.
    let t = text(p(), "/q/0", "1e300");
    let e = match Scene::from_json(&t) {
        Err(e) => e,
        Ok(s) => match analyze(&s) {
            Err(e) => e,
            Ok(_) => panic!("q[0] = 1e300 accepted"),
        },
    };
    assert_eq!(e.path(), Some("q[0]"), "{e}");
    assert!(e.to_string().contains("magnitude at most"), "{e}");
}

/// Values far outside any meaningful range (but finite) are rejected with their path
/// rather than overflowing the analysis into infinities.
#[test]
fn absurd_magnitudes_are_rejected() {
    let p = paradigmatic;
    let g = gripper;
    check_cases(vec![
        case("pose translation", set(p(), "/pose/0/3", json!(1e300)), "pose[0][3]", "magnitude at most"),
        case("q entry", set(p(), "/q/2", json!(-1e200)), "q[2]", "magnitude at most"),
        case(
            "dh length",
            set(g(), "/hand/fingers/0/dh/0/1", json!(1e300)),
            "hand.fingers[0].dh[0][1]",
            "magnitude at most",
        ),
        case(
            "base translation",
            set(g(), "/hand/fingers/1/base/0/3", json!(-1e300)),
            "hand.fingers[1].base[0][3]",
            "magnitude at most",
        ),
        case(
            "object center",
            set(p(), "/object/center", json!([0, 1e300, 0])),
            "object.center[1]",
            "magnitude at most",
        ),
        case("load", set(p(), "/load/0", json!(1e300)), "load[0]", "magnitude at most"),
        case("dzr", set(p(), "/dzr", set(zeros(20), "/4", json!(1e300))), "dzr[4]", "magnitude at most"),
        case(
            "stiffness scalar",
            set(p(), "/stiffness/contact", json!(1e300)),
            "stiffness.contact",
            "magnitude at most",
        ),
        case(
            "stiffness matrix",
            set(p(), "/stiffness/joint", set(identity(20), "/0/0", json!(1e300))),
            "stiffness.joint[0][0]",
            "magnitude at most",
        ),
        case(
            "synergy matrix",
            set(p(), "/synergies", set(identity(20), "/0/0", json!(1e300))),
            "synergies[0][0]",
            "magnitude at most",
        ),
        case(
            "solid size",
            set(p(), "/object", json!({"shape": "sphere", "center": [0, 0, 0], "size": 1e300})),
            "object.size",
            "magnitude at most",
        ),
        case("friction fmax", set(p(), "/friction", json!({"fmax": 1e300})), "friction.fmax", "magnitude at most"),
        case("friction mu", set(p(), "/friction", json!({"mu": 1e300})), "friction.mu", "magnitude at most"),
    ]);
}

// ---------------------------------------------------------------------------------------
// The command-line tool
// ---------------------------------------------------------------------------------------

fn cli(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_syngrasp")).args(args).output().expect("run syngrasp");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

fn temp_file(name: &str, text: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("syngrasp-errors-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn cli_bad_scene_exits_2_naming_the_field() {
    let bad = set(set(paradigmatic(), "/contacts/3/finger", json!(1)), "/contacts/3/link", json!(4));
    let p = temp_file("bad.json", &bad.to_string());
    let (code, out, err) = cli(&["analyze", p.to_str().unwrap()]);
    assert_eq!(code, 2, "stderr: {err}");
    assert!(out.is_empty(), "nothing on stdout: {out}");
    assert!(err.contains("contacts[3].link: finger 1 has 4 links"), "stderr: {err}");

    let p = temp_file("typo.json", &set(paradigmatic(), "/stifness", json!({})).to_string());
    let (code, _, err) = cli(&["analyze", p.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("stifness: unknown field"), "stderr: {err}");

    let p = temp_file("truncated.json", &paradigmatic().to_string()[..100]);
    let (code, _, err) = cli(&["analyze", p.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("not valid JSON"), "stderr: {err}");
}

#[test]
fn cli_good_scene_exits_0() {
    let p = temp_file("good.json", &paradigmatic().to_string());
    let (code, out, err) = cli(&["analyze", p.to_str().unwrap()]);
    assert_eq!(code, 0, "stderr: {err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["nc"], json!(5));
    assert!(
        v["wrench_space"].get("epsilon_linf_exact").is_none() && v["wrench_space"].get("epsilon_exact_cones").is_none()
    );
    // The exact epsilons on request, the rest of the report unchanged.
    let (code, exact_out, err) = cli(&["analyze", "--exact-linf", "--exact-cones", p.to_str().unwrap()]);
    assert_eq!(code, 0, "stderr: {err}");
    let mut exact: Value = serde_json::from_str(&exact_out).unwrap();
    let ws = exact["wrench_space"].as_object_mut().unwrap();
    let linf = ws.remove("epsilon_linf_exact").expect("epsilon_linf_exact");
    assert!(ws.remove("epsilon_exact_cones").is_some());
    assert_eq!(linf["method"], "SupportSearch");
    let value = linf["value"].as_f64().unwrap();
    assert!(value >= v["wrench_space"]["epsilon_linf"]["lower"].as_f64().unwrap());
    assert!(value <= v["wrench_space"]["epsilon_linf"]["upper"].as_f64().unwrap() * (1.0 + 1e-9));
    assert_eq!(exact, v);
}

#[test]
fn cli_missing_file_unknown_command_and_usage() {
    let (code, _, err) = cli(&["analyze", "/nonexistent/syngrasp/scene.json"]);
    assert_eq!(code, 2);
    assert!(err.contains("cannot read /nonexistent/syngrasp/scene.json"), "stderr: {err}");

    let (code, _, err) = cli(&["analyse", "x.json"]);
    assert_eq!(code, 2);
    assert!(err.contains("unknown command 'analyse'") && err.contains("usage:"), "stderr: {err}");

    let (code, _, err) = cli(&[]);
    assert_eq!(code, 2);
    assert!(err.contains("usage:"));

    let (code, _, err) = cli(&["analyze"]);
    assert_eq!(code, 2);
    assert!(err.contains("analyze needs a scene file"), "stderr: {err}");

    let (code, _, err) = cli(&["analyze", "--prety", "x.json"]);
    assert_eq!(code, 2);
    assert!(err.contains("unknown option --prety"), "stderr: {err}");

    let (code, _, err) = cli(&["example", "nonexistent"]);
    assert_eq!(code, 2, "stderr: {err}");
}

// ---------------------------------------------------------------------------------------
// Numerically hard but valid scenes
// ---------------------------------------------------------------------------------------

/// Every path below `v` that holds a null.
fn nulls(v: &Value, path: &str, out: &mut Vec<String>) {
    match v {
        Value::Null => out.push(path.to_string()),
        Value::Array(a) => a.iter().enumerate().for_each(|(i, x)| nulls(x, &format!("{path}[{i}]"), out)),
        Value::Object(m) => m.iter().for_each(|(k, x)| nulls(x, &format!("{path}.{k}"), out)),
        _ => {}
    }
}

/// Paths of numbers that are not finite, or strings that spell one (outside `warnings`).
fn non_finite(v: &Value, path: &str, out: &mut Vec<String>) {
    match v {
        Value::Number(n) if !n.as_f64().is_some_and(f64::is_finite) => out.push(path.to_string()),
        Value::String(s) if ["nan", "inf", "-inf", "infinity", "-infinity"].contains(&s.to_lowercase().as_str()) => {
            out.push(path.to_string())
        }
        Value::Array(a) => a.iter().enumerate().for_each(|(i, x)| non_finite(x, &format!("{path}[{i}]"), out)),
        Value::Object(m) => {
            m.iter().filter(|(k, _)| *k != "warnings").for_each(|(k, x)| non_finite(x, &format!("{path}.{k}"), out))
        }
        _ => {}
    }
}

/// Analyses a valid scene and checks the report: it exists, its text has no NaN or
/// infinity, and every top-level key holding a null has a warning. Returns the report.
fn report_of(v: &Value) -> Value {
    let r = clean_report_of(v);
    assert_nulls_warned(&r);
    r
}

/// A report with no NaN or infinity (its warnings not checked).
fn clean_report_of(v: &Value) -> Value {
    let scene = Scene::from_value(v).unwrap_or_else(|e| panic!("scene rejected: {e}"));
    let report = analyze(&scene).unwrap_or_else(|e| panic!("analysis failed: {e}"));
    let text = report.to_json();
    // JSON has no NaN or infinity: a non-finite number would not even parse back.
    let r: Value = serde_json::from_str(&text).unwrap_or_else(|e| panic!("the report is not JSON: {e}"));
    let mut bad = vec![];
    non_finite(&r, "", &mut bad);
    assert!(bad.is_empty(), "non-finite values in the report: {bad:?}");
    assert!(r["warnings"].is_object(), "a warnings object");
    r
}

/// Every top-level key of the report holding a null somewhere has a warning.
fn assert_nulls_warned(r: &Value) {
    let warnings = r["warnings"].as_object().expect("a warnings object");
    let mut missing = vec![];
    for (k, x) in r.as_object().unwrap() {
        if k == "warnings" {
            continue;
        }
        let mut n = vec![];
        nulls(x, k, &mut n);
        if !n.is_empty() && warnings.get(k).and_then(|w| w.as_array()).is_none_or(|w| w.is_empty()) {
            missing.push(format!("{k} (e.g. {})", n[0]));
        }
    }
    assert!(missing.is_empty(), "null without a warning: {}", missing.join(", "));
}

#[test]
fn single_contact() {
    let v = set(paradigmatic(), "/contacts", json!([tip(1)]));
    let r = report_of(&v);
    assert_eq!(r["nc"], json!(1));
}

#[test]
fn coincident_contacts() {
    // Link 2's end and link 3's start are the same point.
    let c = json!([{"finger": 1, "link": 2, "alpha": 1}, {"finger": 1, "link": 3, "alpha": 0}, tip(0), tip(2)]);
    report_of(&set(paradigmatic(), "/contacts", c));
    // The same contact twice is added once, with a warning.
    let r = report_of(&set(paradigmatic(), "/contacts", json!([tip(0), tip(0), tip(1)])));
    assert_eq!(r["nc"], json!(2));
    assert!(r["warnings"]["contacts"].to_string().contains("already defined"));
}

#[test]
fn stretched_three_fingered() {
    let v =
        json!({"version": 1, "hand": {"model": "three_fingered"}, "q": zeros(8), "contacts": [tip(0), tip(1), tip(2)]});
    report_of(&v);
    report_of(&del(v, "/q"));
}

#[test]
fn huge_and_tiny_stiffness() {
    for k in [1e12, 1e-12] {
        let v = set(paradigmatic(), "/stiffness", json!({"contact": k, "joint": k, "synergy": k}));
        report_of(&v);
        let v = set(paradigmatic(), "/stiffness", json!({"contact": 1, "joint": k, "synergy": 1}));
        report_of(&v);
        let v = set(paradigmatic(), "/stiffness", json!({"contact": k, "joint": 1, "synergy": 1.0 / k}));
        report_of(&v);
    }
}

#[test]
fn zero_contacts() {
    for v in [
        set(paradigmatic(), "/contacts", json!([])),
        del(paradigmatic(), "/contacts"),
        set(gripper(), "/contacts", json!([])),
    ] {
        let r = report_of(&v);
        assert_eq!(r["nc"], json!(0));
        assert!(r["maps"].is_null());
    }
}

#[test]
fn contact_at_the_object_centre() {
    let base = paradigmatic();
    let r = report_of(&base);
    let p0 = r["contacts"][0]["point"].clone();
    let v = set(base, "/object/center", p0);
    let r = report_of(&v);
    assert!(r["contacts"][0]["normal"].is_null());
    assert!(r["warnings"]["contacts"].to_string().contains("centre"));
    // With explicit normals the centre on a contact is fine.
    let v = set(v, "/object/normals", json!(vec![json!([0, 0, 1]); 5]));
    report_of(&v);
    // A single contact defining the centroid is at the centre too.
    report_of(&set(paradigmatic(), "/contacts", json!([{"finger": 2, "link": 0, "alpha": 0}])));
}

#[test]
fn joints_at_limits() {
    for name in syngrasp::hands::BUILTIN_NAMES {
        let model = syngrasp::hands::builtin(name).unwrap();
        let contacts: Vec<Value> = (0..model.fingers.len()).map(tip).collect();
        for pick in [0, 1] {
            let q: Vec<f64> = model.limits.iter().map(|&(a, b)| if pick == 0 { a } else { b }).collect();
            let v = json!({"version": 1, "hand": {"model": name}, "q": q, "contacts": contacts});
            report_of(&v);
        }
    }
}

#[test]
fn one_finger_one_joint_hand() {
    let hand = json!({"name": "stick", "fingers": [{"dh": [[0, 50, 0, 0]]}]});
    for contacts in [json!([tip(0)]), json!([{"finger": 0, "link": 0, "alpha": 0.5, "type": "complete"}]), json!([])] {
        let v = json!({"version": 1, "hand": hand, "q": [0.3], "contacts": contacts, "dzr": [1]});
        report_of(&v);
    }
    // A zero-length link: the contact is at the joint.
    let hand = json!({"fingers": [{"dh": [[0, 0, 0, 0]]}]});
    report_of(&json!({"version": 1, "hand": hand, "contacts": [tip(0)], "object": {"center": [1, 0, 0]}}));
}

#[test]
fn every_contact_type_and_solid_objects() {
    for t in ["hard_finger", "soft_finger", "complete"] {
        let c: Vec<Value> = (0..5).map(|f| json!({"finger": f, "tip": true, "type": t})).collect();
        report_of(&set(paradigmatic(), "/contacts", json!(c)));
    }
    for o in [
        json!({"shape": "sphere", "center": [0, 40, 30], "size": 20}),
        json!({"shape": "cube", "center": [0, 40, 30], "size": [10, 20, 30]}),
        json!({"shape": "cylinder", "center": [0, 40, 30], "size": [10, 50], "rotation": [[0, -1, 0], [1, 0, 0], [0, 0, 1]]}),
        // A contact exactly at the solid's centre.
        json!({"shape": "sphere", "center": [0, 0, 0], "size": 1}),
    ] {
        report_of(&set(paradigmatic(), "/object", o));
    }
}

#[test]
fn reference_scenes_give_clean_reports() {
    let cases = common::cases();
    for (_, doc) in &cases {
        report_of(&doc["scene"]);
    }
    assert!(cases.len() >= 20);
}

#[test]
fn scene_name_round_trips() {
    let v = set(paradigmatic(), "/name", json!("my grasp"));
    let s = Scene::from_value(&v).unwrap();
    assert_eq!(s.name.as_deref(), Some("my grasp"));
    assert_eq!(Scene::from_value(&s.to_value()).unwrap(), s);
    let back = syngrasp::share::decode_fragment(&syngrasp::share::encode_fragment(&s)).unwrap();
    assert_eq!(back.name.as_deref(), Some("my grasp"));
}

/// A repeated contact is dropped (as `SGaddContact`) with a warning; explicit normals are
/// one per listed contact, a full contact stiffness is sized by the contacts kept.
#[test]
fn repeated_contact_with_normals_and_stiffness() {
    let v = set(
        set(paradigmatic(), "/contacts", json!([tip(0), tip(0), tip(1)])),
        "/object/normals",
        json!([[1, 0, 0], [1, 0, 0], [0, 1, 0]]),
    );
    let r = report_of(&v);
    assert_eq!(r["nc"], json!(2));
    let e = error_of(&set(v, "/stiffness/contact", identity(9))).unwrap();
    assert_eq!(e.path(), Some("stiffness.contact"));
    assert!(e.to_string().contains("expected a 6x6 matrix, got 9x9"), "{e}");
}

/// A contact at the centre of a solid sphere has no defined normal: it is either null or
/// comes with a warning.
#[test]
fn contact_at_a_solid_centre_is_warned() {
    let r = report_of(&paradigmatic());
    let p = r["contacts"][0]["point"].clone();
    let v = set(paradigmatic(), "/object", json!({"shape": "sphere", "center": p, "size": 10}));
    let r = report_of(&v);
    assert!(r["contacts"][0]["normal"].is_null() || r["warnings"]["contacts"].to_string().contains("centre"));
}
