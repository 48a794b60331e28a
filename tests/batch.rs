//! `syngrasp batch`: records in input order, error records with line numbers and field
//! paths, `--keys`, `--resume`, plan and close jobs; every result compared with the
//! library's own call.

use serde_json::{json, Value};
use std::io::Write;
use std::process::{Command, Stdio};

fn tips(hand: &str, fingers: usize, q: Option<Vec<f64>>) -> Value {
    let mut s = json!({
        "version": 1,
        "hand": {"model": hand},
        "contacts": (0..fingers).map(|f| json!({"finger": f, "tip": true})).collect::<Vec<_>>(),
    });
    if let Some(q) = q {
        s["q"] = json!(q);
    }
    s
}

/// Runs `syngrasp batch ARGS` on `input`; returns stdout's lines as JSON values.
fn batch(args: &[&str], input: &str) -> Vec<Value> {
    let text = batch_text(args, input);
    text.lines().map(|l| serde_json::from_str(l).unwrap()).collect()
}

fn batch_text(args: &[&str], input: &str) -> String {
    let args: Vec<&str> = std::iter::once("batch").chain(args.iter().copied()).collect();
    let out = run_tool(Command::new(env!("CARGO_BIN_EXE_syngrasp")).args(&args), input.as_bytes());
    assert!(out.status.success(), "batch failed: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

/// Runs `command` with `input` on its standard input; its output. The tool may stop
/// reading early (an input over a limit): the broken pipe is not an error here.
fn run_tool(command: &mut Command, input: &[u8]) -> std::process::Output {
    let mut child = command.stdin(Stdio::piped()).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap();
    let _ = child.stdin.take().unwrap().write_all(input);
    child.wait_with_output().unwrap()
}

/// A value as it reads back from its JSON text.
fn reread(v: &Value) -> Value {
    serde_json::from_str(&v.to_string()).unwrap()
}

fn report(scene: &Value) -> Value {
    let s = syngrasp::Scene::from_value(scene).unwrap();
    serde_json::from_str(&syngrasp::analyze(&s).unwrap().to_json()).unwrap()
}

/// Scenes of different cost (hands, postures), so that a parallel run finishes them out
/// of order.
fn scenes() -> Vec<Value> {
    let mut v = vec![];
    for i in 0..12 {
        let x = 0.05 * i as f64;
        v.push(match i % 3 {
            0 => tips("paradigmatic", 5, Some(vec![x; 20])),
            1 => tips("three_fingered", 3, None),
            _ => tips("paradigmatic", 2, Some(vec![-x; 20])),
        });
    }
    v
}

#[test]
fn records_come_in_input_order_and_equal_the_library_reports() {
    let scenes = scenes();
    let mut input = String::new();
    for (i, s) in scenes.iter().enumerate() {
        let line = if i % 2 == 0 { s.clone() } else { json!({"id": format!("s{i}"), "scene": s}) };
        input.push_str(&format!("{line}\n"));
    }
    for jobs in ["1", "2"] {
        let out = batch(&["--jobs", jobs, "--window", "5"], &input);
        assert_eq!(out.len(), scenes.len());
        for (i, (rec, s)) in out.iter().zip(&scenes).enumerate() {
            let id = if i % 2 == 0 { json!(i + 1) } else { json!(format!("s{i}")) };
            assert_eq!(rec["id"], id, "record {i} with --jobs {jobs}");
            assert_eq!(rec["report"], report(s), "record {i} with --jobs {jobs}");
            assert_eq!(rec.as_object().unwrap().len(), 2);
        }
    }
}

#[test]
fn bad_lines_are_error_records_with_their_line_and_field_and_the_batch_goes_on() {
    let good = tips("paradigmatic", 3, None);
    let input = [
        good.to_string(),
        "{not json".into(),
        String::new(),
        json!({"id": "q", "scene": {"version": 1, "hand": {"model": "paradigmatic"}, "q": [1, 2]}}).to_string(),
        json!({"id": 9, "scene": {"version": 1, "hand": {"model": "paradigmatic"}, "contacts": [{"finger": 7, "tip": true}]}}).to_string(),
        json!({"version": 1, "hnad": {}}).to_string(),
        json!({"id": {"a": 1}, "scene": good}).to_string(),
        json!({"id": "p", "plan": {"scene": good, "pregrasps": 0}}).to_string(),
        good.to_string(),
    ]
    .join("\n");
    let out = batch(&[], &input);
    let ids: Vec<Value> = out.iter().map(|r| r["id"].clone()).collect();
    assert_eq!(ids, vec![json!(1), json!(2), json!("q"), json!(9), json!(6), json!(7), json!("p"), json!(9)]);
    let err = |i: usize| &out[i]["error"];
    assert!(out[0]["report"].is_object() && out[7]["report"].is_object());
    assert_eq!(err(1)["line"], 2);
    assert_eq!(err(1)["kind"], "parse");
    assert_eq!((err(2)["line"].clone(), err(2)["field"].clone()), (json!(4), json!("scene.q")));
    assert!(err(2)["message"].as_str().unwrap().starts_with("scene.q: "));
    assert_eq!(err(3)["line"], 5);
    assert!(err(3)["field"].as_str().unwrap().starts_with("scene.contacts[0]"), "{}", err(3));
    assert_eq!((err(4)["line"].clone(), err(4)["field"].clone()), (json!(6), json!("hnad")));
    assert_eq!((err(5)["line"].clone(), err(5)["field"].clone()), (json!(7), json!("id")));
    assert_eq!((err(6)["line"].clone(), err(6)["field"].clone()), (json!(8), json!("plan.pregrasps")));
}

#[test]
fn keys_keep_only_the_paths_asked_for() {
    let s = tips("paradigmatic", 5, None);
    let out = batch(&["--keys", "nq,quality.gii,wrench_space.force_closure,no_such"], &format!("{s}\n"));
    let full = report(&s);
    assert_eq!(
        out[0]["report"],
        json!({
            "nq": full["nq"],
            "quality": {"gii": full["quality"]["gii"]},
            "wrench_space": {"force_closure": full["wrench_space"]["force_closure"]},
            "no_such": null,
        })
    );
}

#[test]
fn resume_skips_the_ids_written_and_cuts_an_interrupted_line() {
    let scenes = scenes();
    let input: String = scenes.iter().map(|s| format!("{s}\n")).collect();
    let full = batch_text(&[], &input);
    let lines: Vec<&str> = full.lines().collect();
    // An output interrupted after 5 records, in the middle of the 6th.
    let dir = std::env::temp_dir().join(format!("syngrasp-batch-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("out.jsonl");
    let partial = format!("{}\n{}", lines[..5].join("\n"), &lines[5][..40]);
    std::fs::write(&out, &partial).unwrap();
    let printed = batch_text(&["--resume", out.to_str().unwrap(), "--jobs", "2", "--window", "3"], &input);
    assert_eq!(printed, "", "records go to the resumed file");
    let resumed = std::fs::read_to_string(&out).unwrap();
    assert_eq!(resumed, full);
    // Resuming a complete output runs nothing.
    batch_text(&["--resume", out.to_str().unwrap()], &input);
    assert_eq!(std::fs::read_to_string(&out).unwrap(), full);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn plan_and_close_jobs_equal_the_library_calls() {
    let mut scene = tips("three_fingered", 0, None);
    scene["object"] = json!({"shape": "sphere", "center": [0, 0, -60], "size": 60});
    let input = format!(
        "{}\n{}\n{}\n",
        json!({"id": "p", "plan": {"scene": scene, "pregrasps": 3, "seed": 4, "quality": "mev"}}),
        json!({"id": "c", "close": scene}),
        json!({"id": "c2", "close": {"scene": scene, "step": 0.05}}),
    );
    let out = batch(&[], &input);
    let s = syngrasp::Scene::from_value(&scene).unwrap();
    let opts = syngrasp::synthesis::PlannerOptions {
        pregrasps: 3,
        seed: 4,
        quality: syngrasp::analysis::quality::QualityIndex::Mev,
        ..Default::default()
    };
    assert_eq!(out[0]["plan"], reread(&syngrasp::synthesis::plan(&s, opts).unwrap().to_json()));
    for (rec, step) in [(&out[1], 0.1), (&out[2], 0.05)] {
        let close = syngrasp::synthesis::CloseOptions { step, ..Default::default() };
        let (closed, _) =
            syngrasp::synthesis::close_scene(&s, &syngrasp::synthesis::CloseMode::Joints, &close).unwrap();
        assert_eq!(rec["scene"], reread(&closed.to_value()));
        assert!(!closed.contacts.is_empty(), "the hand reaches the sphere");
    }
    assert_ne!(out[1]["scene"], out[2]["scene"], "the step reaches the closing");
}

/// Runs `syngrasp ARGS` on `input` and returns (exit code, stderr).
fn run_failing(args: &[&str], input: &[u8]) -> (i32, String) {
    let out = run_tool(Command::new(env!("CARGO_BIN_EXE_syngrasp")).args(args), input);
    (out.status.code().unwrap_or(-1), String::from_utf8_lossy(&out.stderr).into_owned())
}

/// Settings that would exhaust the memory or the stack, and an output that would overwrite
/// its own input, are refused with a message naming them, before any work.
#[test]
fn settings_beyond_the_limits_and_an_output_over_the_input_are_refused() {
    let line = format!("{}\n", tips("three_fingered", 3, None));
    for (args, says) in [
        (vec!["batch", "--window", "18446744073709551615"], "--window: must be from 1 to"),
        (vec!["batch", "--window", "1000000000"], "--window: must be from 1 to"),
        (vec!["batch", "--jobs", "100000"], "--jobs: must be from 1 to"),
        (vec!["bench", "--reps", "18446744073709551615"], "--reps N (a whole number from 1 to"),
    ] {
        let (code, err) = run_failing(&args, line.as_bytes());
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
    }
    // A key path deeper than any report (its records would be nested beyond what the
    // resume reads back, and dropping them recursed off the stack).
    let deep = vec!["a"; 100].join(".");
    let (code, err) = run_failing(&["batch", "--keys", &deep], line.as_bytes());
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("segments, at most 16 allowed"), "{err}");
    // --out and --resume naming the input file.
    let dir = std::env::temp_dir().join(format!("syngrasp-batch-same-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let input = dir.join("in.jsonl");
    std::fs::write(&input, &line).unwrap();
    let path = input.to_str().unwrap();
    let alias = format!("{}/./in.jsonl", dir.to_str().unwrap());
    for flag in ["--out", "--resume"] {
        let (code, err) = run_failing(&["batch", path, flag, &alias], b"");
        assert_eq!(code, 2, "{flag}: {err}");
        assert!(err.contains("is the input file"), "{flag}: {err}");
        assert_eq!(std::fs::read_to_string(&input).unwrap(), line, "{flag} left the input as it was");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A scene read from an endless or huge stream is refused by its size after the limit,
/// not read whole.
#[test]
fn an_oversized_scene_stream_is_refused_by_size() {
    let big = vec![b' '; syngrasp::limits::MAX_SCENE_BYTES + 10];
    let (code, err) = run_failing(&["analyze", "-"], &big);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("the scene is over 1048576 bytes, the most allowed"), "{err}");
}

/// A wrench-space hull that outgrows the memory the process may have is an error of that
/// section (`wrench_space` null, a warning), not an abort of the tool: 64 palm contacts
/// on a ring make a 6-D hull of 512 points that needs about 600 MB, here under a 400 MB
/// limit of the address space.
#[cfg(unix)]
#[test]
fn a_hull_that_outgrows_the_memory_limit_is_a_warning_not_an_abort() {
    let ring: Vec<Value> = (0..64)
        .map(|i| {
            let a = i as f64 * std::f64::consts::TAU / 64.0;
            json!({"link": "palm", "point": [10.0 * a.cos(), 10.0 * a.sin(), 0.0]})
        })
        .collect();
    let urdf = "<robot name=\"r\"><link name=\"palm\"/><link name=\"l0\"/><joint name=\"j0\" type=\"revolute\">\
        <parent link=\"palm\"/><child link=\"l0\"/><origin xyz=\"0 0 0.05\"/><axis xyz=\"1 0 0\"/>\
        <limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint></robot>";
    let scene = json!({"version": 1, "hand": {"urdf": "h.urdf", "text": urdf}, "contacts": ring});
    let limited = format!("ulimit -v 400000 && exec {} analyze -", env!("CARGO_BIN_EXE_syngrasp"));
    let out = run_tool(Command::new("bash").arg("-c").arg(limited), scene.to_string().as_bytes());
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{err}");
    let report: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(report["wrench_space"].is_null(), "{}", report["wrench_space"]);
    let warnings = report["warnings"]["wrench_space"].to_string();
    assert!(warnings.contains("convex hull: out of memory after"), "{warnings}");
    assert_eq!(report["nc"], 64, "the rest of the report is there");
}
