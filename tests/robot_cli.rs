//! The command-line tool on robot scenes: paths relative to the scene file (the
//! description, its collision meshes, a mesh object), `hands`, `export-hand`, and output
//! into a pipe the reader closes early.
#![cfg(not(target_arch = "wasm32"))]

mod common;

use common::exports;
use serde_json::{json, Value};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use syngrasp::robot::{export, Format};

const BIN: &str = env!("CARGO_BIN_EXE_syngrasp");
const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// A fresh directory under the system's temporary directory.
fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("syngrasp-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The Allegro URDF and its collision mesh copied into `dir/hand/` (not a bundled path).
fn copy_allegro(dir: &Path, with_mesh: bool) {
    let src = Path::new(ROOT).join("models/hands/allegro_hand_urdf");
    std::fs::create_dir_all(dir.join("hand/meshes/collision")).unwrap();
    std::fs::copy(src.join("allegro_hand_right.urdf"), dir.join("hand/allegro.urdf")).unwrap();
    if with_mesh {
        std::fs::copy(src.join("meshes/collision/link_tip.obj"), dir.join("hand/meshes/collision/link_tip.obj"))
            .unwrap();
    }
}

const Q: [f64; 16] = [0.0, 0.2, 0.2, 0.2, 0.0, 0.2, 0.2, 0.2, 0.0, 0.2, 0.2, 0.2, 1.2, 0.3, 0.2, 0.2];

fn write_scene(dir: &Path, object: Value) -> PathBuf {
    let tips: Vec<Value> = ["link_3.0_tip", "link_7.0_tip", "link_11.0_tip", "link_15.0_tip"]
        .iter()
        .map(|l| json!({"link": l, "point": [0, 0, 0]}))
        .collect();
    let scene =
        json!({"version": 1, "hand": {"urdf": "hand/allegro.urdf"}, "q": Q, "contacts": tips, "object": object});
    let p = dir.join("scene.json");
    std::fs::write(&p, scene.to_string()).unwrap();
    p
}

/// Runs the tool in `cwd` (not the scene's directory); `(exit code, stdout, stderr)`.
fn run(args: &[&str], cwd: &Path, stdin: Option<&str>) -> (i32, String, String) {
    let mut child = Command::new(BIN)
        .args(args)
        .current_dir(cwd)
        .stdin(if stdin.is_some() { Stdio::piped() } else { Stdio::null() })
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    if let Some(text) = stdin {
        child.stdin.take().unwrap().write_all(text.as_bytes()).unwrap();
    }
    let out = child.wait_with_output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn analyze_close_and_plan_read_paths_relative_to_the_scene_file() {
    let dir = temp_dir("robot-cli");
    copy_allegro(&dir, true);
    // A mesh object beside the scene: an icosphere written as OBJ.
    std::fs::create_dir_all(dir.join("objects")).unwrap();
    let ball = syngrasp::mesh::MeshGeometry::new(syngrasp::mesh::icosphere(30.0, 3), "ball").unwrap();
    std::fs::write(dir.join("objects/ball.obj"), syngrasp::mesh::to_obj(&ball)).unwrap();
    let scene = write_scene(&dir, json!({"shape": "mesh", "file": "objects/ball.obj", "center": [52.0, 7.0, 9.0]}));
    let scene = scene.to_str().unwrap();
    let elsewhere = std::env::temp_dir();

    let (code, out, err) = run(&["analyze", scene], &elsewhere, None);
    assert_eq!(code, 0, "{err}");
    let report: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(report["units"], "mm");
    assert_eq!(report["hand"]["joints"].as_array().unwrap().len(), 16);
    // The collision mesh was found beside the description: no warning about it.
    assert!(!report["warnings"].to_string().contains("collision/link_tip.obj"), "{}", report["warnings"]);

    let (code, out, err) = run(&["close", scene], &elsewhere, None);
    assert_eq!(code, 0, "{err}");
    let closed: Value = serde_json::from_str(&out).unwrap();
    let contacts = closed["contacts"].as_array().unwrap();
    assert!(contacts.len() >= 3, "{out}");
    assert!(contacts.iter().all(|c| c["link"].is_string() && c["point"].is_array()), "{out}");
    // The closed scene analyses where its paths resolve (standard input: the working
    // directory, here the scene's).
    let (code, out, err) = run(&["analyze", "-"], &dir, Some(&out));
    assert_eq!(code, 0, "{err}");
    let report: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(report["nc"].as_u64().unwrap() as usize, contacts.len());

    let (code, out, err) = run(&["plan", scene, "--pregrasps", "2"], &elsewhere, None);
    assert_eq!(code, 0, "{err}");
    let plan: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(plan["candidates"].as_array().map(|c| c.len()), Some(2), "{out}");
    assert_eq!(plan["distance"], 0.0, "a robot description's object starts at its grasp point");
    // `--distance` backs every pregrasp off by that much more.
    let (code, out, err) = run(&["plan", scene, "--pregrasps", "2", "--distance", "12.5"], &elsewhere, None);
    assert_eq!(code, 0, "{err}");
    let backed: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(backed["distance"], 12.5);
    let wrist = |p: &Value, k: usize| -> Vec<f64> {
        let pose = &p["candidates"].as_array().unwrap().iter().find(|c| c["pregrasp"] == k).unwrap()["pose"];
        (0..3).map(|i| pose[i][3].as_f64().unwrap()).collect()
    };
    let (near, far) = (wrist(&plan, 0), wrist(&backed, 0));
    let moved = near.iter().zip(&far).map(|(a, b)| (a - b).powi(2)).sum::<f64>().sqrt();
    assert!((moved - 12.5).abs() < 1e-6, "the wrist moved {moved} mm");
    let (code, _, err) = run(&["plan", scene, "--distance", "far"], &elsewhere, None);
    assert_eq!(code, 2);
    assert!(err.contains("--distance"), "{err}");

    // Without the collision mesh the hand still loads, with a warning naming the file.
    std::fs::remove_file(dir.join("hand/meshes/collision/link_tip.obj")).unwrap();
    let (code, out, err) = run(&["analyze", scene], &elsewhere, None);
    assert_eq!(code, 0, "{err}");
    let report: Value = serde_json::from_str(&out).unwrap();
    assert!(report["warnings"].to_string().contains("hand/meshes/collision/link_tip.obj"), "{}", report["warnings"]);
    let (code, _, err) = run(&["close", scene], &elsewhere, None);
    assert_eq!(code, 0, "{err}");

    // A description that is not there: the field and the path looked for.
    std::fs::remove_file(dir.join("hand/allegro.urdf")).unwrap();
    let (code, _, err) = run(&["analyze", scene], &elsewhere, None);
    assert_eq!(code, 2);
    assert!(err.contains("hand.urdf") && err.contains("hand/allegro.urdf"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn hands_lists_the_builtin_and_bundled_hands() {
    let (code, out, err) = run(&["hands"], Path::new(ROOT), None);
    assert_eq!(code, 0, "{err}");
    for (name, format, path, _) in syngrasp::robot::BUNDLED {
        let line = out.lines().find(|l| l.starts_with(&format!("{name}\t"))).unwrap_or_else(|| panic!("{out}"));
        assert!(line.contains(path) && line.contains(format.key()) && !line.contains("error"), "{line}");
    }
    assert!(out.lines().any(|l| l.starts_with("paradigmatic\t")));
}

/// `export-hand NAME --urdf|--mjcf` for each built-in hand: the description it prints,
/// written beside a reference case's scene that names it as a file, analyses (`analyze`) to
/// the built-in hand's report, every key compared as `tests/robot_hands.rs` compares the
/// in-process exports (`common::exports`: to 1e-9 of each matrix's scale, or ten times the
/// report's own precision at the posture where coarser).
#[test]
fn export_hand_writes_descriptions_that_analyse_as_the_builtin_hands() {
    let dir = temp_dir("export-hand");
    let elsewhere = std::env::temp_dir();
    let cases = common::cases();
    for name in syngrasp::hands::BUILTIN_NAMES {
        let (case, doc) = cases
            .iter()
            .find(|(_, d)| d["scene"]["hand"]["model"] == name)
            .unwrap_or_else(|| panic!("no reference case of {name}"));
        let model = syngrasp::hands::builtin(name).unwrap();
        let reference = exports::Reference::of(&doc["scene"]).unwrap();
        let theirs = reference.report().unwrap().to_value();
        let rtol = 1e-9f64.max(10.0 * reference.noise_floor().unwrap());
        for format in [Format::Urdf, Format::Mjcf] {
            let flag = format!("--{}", format.key());
            let (code, text, err) = run(&["export-hand", name, &flag], &elsewhere, None);
            assert_eq!(code, 0, "export-hand {name} {flag}: {err}");
            let expected = match format {
                Format::Urdf => export::to_urdf(&model),
                Format::Mjcf => export::to_mjcf(&model),
            };
            assert_eq!(text, expected, "export-hand {name} {flag} prints the exporter's document");
            let file = format!("hands/{name}.{}", if format == Format::Urdf { "urdf" } else { "xml" });
            std::fs::create_dir_all(dir.join("hands")).unwrap();
            std::fs::write(dir.join(&file), &text).unwrap();
            let scene = exports::exported_scene(&doc["scene"], &model, json!({ format.key(): file }));
            let path = dir.join(format!("{name}_{}.json", format.key()));
            std::fs::write(&path, scene.to_string()).unwrap();

            let (code, out, err) = run(&["analyze", path.to_str().unwrap()], &elsewhere, None);
            assert_eq!(code, 0, "analyze {}: {err}", path.display());
            let ours: Value = serde_json::from_str(&out).unwrap();
            let label = format!("{case} ({name}, export-hand {flag})");
            let mut c = exports::Comparison::new(rtol);
            c.reports(&label, &ours, &theirs);
            assert!(c.failures.is_empty(), "{} differences:\n{}", c.failures.len(), c.failures.join("\n"));
            assert!(c.numbers > 500, "{label}: only {} numbers compared", c.numbers);
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn export_hand_refuses_an_unknown_hand_or_format() {
    let (code, out, err) = run(&["export-hand", "robotiq", "--urdf"], Path::new(ROOT), None);
    assert_eq!(code, 2);
    assert!(out.is_empty() && err.contains("robotiq") && err.contains("syngrasp hands"), "{err}");
    let (code, _, err) = run(&["export-hand", "paradigmatic"], Path::new(ROOT), None);
    assert_eq!(code, 2);
    assert!(err.contains("--urdf or --mjcf"), "{err}");
    let (code, _, err) = run(&["export-hand", "paradigmatic", "--sdf"], Path::new(ROOT), None);
    assert_eq!(code, 2);
    assert!(err.contains("--sdf"), "{err}");
}

/// Reads a little of the tool's output, closes the pipe and waits: the tool ends with 0
/// and no panic, however much output was left.
fn closes_quietly(args: &[&str], stdin: Option<String>) {
    let mut child = Command::new(BIN)
        .args(args)
        .current_dir(ROOT)
        .stdin(if stdin.is_some() { Stdio::piped() } else { Stdio::null() })
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let feeder = stdin.map(|text| {
        let mut w = child.stdin.take().unwrap();
        std::thread::spawn(move || {
            let _ = w.write_all(text.as_bytes());
        })
    });
    let mut out = child.stdout.take().unwrap();
    let mut first = [0u8; 16];
    out.read_exact(&mut first).unwrap();
    drop(out);
    let mut err = String::new();
    child.stderr.take().unwrap().read_to_string(&mut err).unwrap();
    let status = child.wait().unwrap();
    if let Some(f) = feeder {
        let _ = f.join();
    }
    assert!(!err.contains("panicked") && !err.contains("Broken pipe"), "{args:?}: {err}");
    assert_eq!(status.code(), Some(0), "{args:?}: {err}");
}

#[test]
fn output_into_a_pipe_closed_early_ends_quietly() {
    // More than a pipe holds (64 KiB), so the writes meet the closed pipe.
    let report_len = run(&["analyze", "--pretty", "-"], Path::new(ROOT), Some(&big_scene())).1.len();
    assert!(report_len > 1 << 17, "{report_len} bytes");
    closes_quietly(&["analyze", "--pretty", "-"], Some(big_scene()));
    let lines: String = (0..400).map(|_| format!("{}\n", big_scene())).collect();
    closes_quietly(&["batch"], Some(lines));
}

/// The paradigmatic hand with a contact on every link: a report of a few hundred KiB
/// pretty-printed.
fn big_scene() -> String {
    let mut contacts = vec![];
    for f in 0..5 {
        for l in 0..4 {
            contacts.push(json!({"finger": f, "link": l, "alpha": 0.5}));
        }
    }
    json!({"version": 1, "hand": {"model": "paradigmatic"}, "q": vec![0.3; 20], "contacts": contacts}).to_string()
}

/// A solid without a centre or size is placed for the hand; on a description given by
/// path, once the tool has read it (it was refused as "not read" before), the same as for
/// the same description given inline. Until it is read, the scene writes the object back
/// as it was given.
#[test]
fn a_default_placed_solid_on_a_description_read_from_a_file_is_placed_for_that_hand() {
    let dir = temp_dir("robot-cli-placed");
    copy_allegro(&dir, true);
    let by_path = write_scene(&dir, json!({"shape": "sphere"}));
    let text = std::fs::read_to_string(dir.join("hand/allegro.urdf")).unwrap();
    let mut inline: Value = serde_json::from_str(&std::fs::read_to_string(&by_path).unwrap()).unwrap();
    inline["hand"]["text"] = json!(text);
    let inline_path = dir.join("inline.json");
    std::fs::write(&inline_path, inline.to_string()).unwrap();
    let report = |p: &Path| {
        let (code, out, err) = run(&["analyze", p.to_str().unwrap()], &dir, None);
        assert_eq!(code, 0, "{err}");
        serde_json::from_str::<Value>(&out).unwrap()
    };
    let (a, b) = (report(&by_path), report(&inline_path));
    assert_eq!(a["object_center"], b["object_center"]);
    assert_eq!(a["wrench_space"]["torque_scale_source"], "object_radius", "{}", a["wrench_space"]);
    assert_eq!(a["wrench_space"]["torque_scale"], b["wrench_space"]["torque_scale"]);
    let (code, _, err) = run(&["close", by_path.to_str().unwrap()], &dir, None);
    assert_eq!(code, 0, "{err}");
    let parsed = syngrasp::Scene::from_json(&std::fs::read_to_string(&by_path).unwrap()).unwrap();
    assert_eq!(parsed.to_value()["object"], json!({"shape": "sphere"}));
    let _ = std::fs::remove_dir_all(&dir);
}
