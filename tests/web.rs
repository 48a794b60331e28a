//! Browser tests of the wasm API (`syngrasp::web`), run in headless Chromium by
//! `wasm-bindgen-test-runner` (`cargo test --target wasm32-unknown-unknown`, see README).
//! Natively this file compiles to nothing.
#![cfg(target_arch = "wasm32")]

use syngrasp::web::{self, PlannerRun, Session, Viewer};
use wasm_bindgen::{JsCast, JsError, JsValue};
use wasm_bindgen_test::*;
use web_sys::{HtmlCanvasElement, WebGl2RenderingContext as Gl};

wasm_bindgen_test_configure!(run_in_browser);

const DEFAULT_SCENE: &str = r#"{"version":1,"hand":{"model":"paradigmatic"}}"#;
const GRASP_SCENE: &str = r#"{"version":1,"hand":{"model":"paradigmatic"},
  "q":[0.3,0.2,0.2,0.1, 0,0.5,0.4,0.3, 0,0.6,0.4,0.3, 0,0.5,0.5,0.3, 0,0.4,0.4,0.3],
  "contacts":[{"finger":0,"tip":true,"type":"hard_finger"},{"finger":1,"tip":true,"type":"hard_finger"},
              {"finger":2,"tip":true,"type":"hard_finger"},{"finger":3,"link":2,"alpha":0.5,"type":"soft_finger"}]}"#;

fn message(e: JsError) -> String {
    let v: JsValue = e.into();
    v.dyn_into::<js_sys::Error>().map(|e| String::from(e.message())).unwrap_or_else(|v| format!("{v:?}"))
}

fn json(text: &str) -> serde_json::Value {
    serde_json::from_str(text).expect("valid JSON")
}

#[wasm_bindgen_test]
fn analyze_default_scene_gives_nq_20_and_the_paradigmatic_fingertips() {
    let report = json(&web::analyze(DEFAULT_SCENE).map_err(message).unwrap());
    assert_eq!(report["nq"], 20);
    assert_eq!(report["nc"], 0);
    let expected = [[-37.0, 95.0, 0.0], [-24.0, 155.0, 0.0], [-8.0, 165.0, 0.0], [8.0, 155.0, 0.0], [24.0, 135.0, 0.0]];
    let tips = report["fingertips"].as_array().expect("fingertips");
    assert_eq!(tips.len(), expected.len());
    for (tip, want) in tips.iter().zip(expected) {
        for (x, w) in tip.as_array().unwrap().iter().zip(want) {
            assert!((x.as_f64().unwrap() - w).abs() < 1e-9, "fingertip {tip} expected {want:?}");
        }
    }
    assert!(report["warnings"].is_object());
    assert!(!web::has_panicked());
}

#[wasm_bindgen_test]
fn analyze_names_the_bad_field() {
    let bad = r#"{"version":1,"hand":{"model":"paradigmatic"},"q":[1,2]}"#;
    let msg = message(web::analyze(bad).unwrap_err());
    assert!(msg.contains("q: expected 20 values, got 2"), "message: {msg}");
    let msg = message(web::analyze(r#"{"version":1,"hand":{"model":"no_such_hand"}}"#).unwrap_err());
    assert!(msg.contains("hand"), "message: {msg}");
    assert!(web::analyze("{").is_err());
    assert!(!web::has_panicked());
}

#[wasm_bindgen_test]
fn share_links_round_trip_and_bad_links_are_errors() {
    let fragment = web::share_encode(GRASP_SCENE).map_err(message).unwrap();
    assert!(fragment.starts_with("s1."), "fragment {fragment}");
    let decoded = web::share_decode(&fragment).map_err(message).unwrap();
    assert_eq!(json(&decoded), json(&web::normalize_scene(GRASP_SCENE).map_err(message).unwrap()));
    assert_eq!(web::analyze(&decoded).map_err(message).unwrap(), web::analyze(GRASP_SCENE).map_err(message).unwrap());
    assert_eq!(
        web::share_decode(&format!("#{fragment}")).map_err(message).unwrap(),
        decoded,
        "a leading # is accepted"
    );

    let msg = message(web::share_decode("s1.garbage!").unwrap_err());
    assert!(msg.contains("share link"), "message: {msg}");
    assert!(web::share_encode(r#"{"version":1}"#).is_err());
}

#[wasm_bindgen_test]
fn normalize_scene_is_idempotent_and_builtin_hands_are_listed() {
    let once = web::normalize_scene(GRASP_SCENE).map_err(message).unwrap();
    assert_eq!(web::normalize_scene(&once).map_err(message).unwrap(), once);
    assert_eq!(json(&once)["q"].as_array().map(Vec::len), Some(20));
    let hands = web::builtin_hands();
    assert_eq!(hands.len(), syngrasp::hands::BUILTIN_NAMES.len());
    assert!(hands.iter().any(|h| h == "paradigmatic"));
}

const W: u32 = 240;
const H: u32 = 180;

fn canvas() -> HtmlCanvasElement {
    let document = web_sys::window().and_then(|w| w.document()).expect("a document");
    let canvas: HtmlCanvasElement = document.create_element("canvas").unwrap().dyn_into().unwrap();
    canvas.set_width(W);
    canvas.set_height(H);
    canvas
}

/// RGBA pixels of the canvas's WebGL2 drawing buffer, read with plain WebGL (not three-d).
fn pixels(canvas: &HtmlCanvasElement) -> Vec<[u8; 3]> {
    let gl: Gl = canvas.get_context("webgl2").unwrap().expect("the viewer's context").dyn_into().unwrap();
    let mut data = vec![0u8; (W * H * 4) as usize];
    gl.read_pixels_with_opt_u8_array(0, 0, W as i32, H as i32, Gl::RGBA, Gl::UNSIGNED_BYTE, Some(&mut data)).unwrap();
    data.chunks(4).map(|p| [p[0], p[1], p[2]]).collect()
}

fn distinct(px: &[[u8; 3]]) -> usize {
    let mut v = px.to_vec();
    v.sort_unstable();
    v.dedup();
    v.len()
}

#[wasm_bindgen_test]
fn viewer_draws_the_hand_and_its_camera_moves_and_resets() {
    let canvas = canvas();
    let mut viewer = Viewer::new(canvas.clone()).map_err(message).unwrap();

    viewer.render(W, H, false);
    let empty = pixels(&canvas);
    assert_eq!(distinct(&empty), 1, "before a scene only the background is drawn");
    assert_eq!(empty[0], [246, 247, 249], "background colour");

    viewer.set_scene(DEFAULT_SCENE, false).map_err(message).unwrap();
    viewer.render(W, H, false);
    let home = pixels(&canvas);
    let drawn = home.iter().filter(|p| **p != empty[0]).count();
    assert!(distinct(&home) >= 20, "{} distinct colours", distinct(&home));
    assert!(drawn * 200 > home.len(), "only {drawn} of {} pixels show the hand", home.len());
    let orange = home.iter().filter(|[r, g, b]| *r > 170 && *g > 70 && *g < 170 && *b < 90).count();
    assert!(orange >= 5, "fingertips are marked ({orange} orange pixels)");

    let legend = json(&viewer.legend());
    let labels: Vec<&str> = legend.as_array().unwrap().iter().map(|e| e["label"].as_str().unwrap()).collect();
    assert_eq!(labels, ["link", "joint", "fingertip"]);

    viewer.orbit(80.0, 20.0);
    viewer.render(W, H, false);
    assert_ne!(pixels(&canvas), home, "orbit moves the camera");
    viewer.reset_view();
    viewer.zoom(0.5);
    viewer.render(W, H, false);
    let zoomed = pixels(&canvas);
    assert!(zoomed.iter().filter(|p| **p != empty[0]).count() > drawn, "zooming in makes the hand larger");
    viewer.reset_view();
    viewer.pan(30.0, 0.0);
    viewer.render(W, H, false);
    assert_ne!(pixels(&canvas), home, "pan moves the camera");
    viewer.reset_view();
    viewer.render(W, H, false);
    assert_eq!(pixels(&canvas), home, "reset_view restores the home view");

    // A bad scene is an error that names the field; the viewer keeps the hand it had.
    let msg =
        message(viewer.set_scene(r#"{"version":1,"hand":{"model":"paradigmatic"},"q":[1,2]}"#, true).unwrap_err());
    assert!(msg.contains("q: expected 20 values, got 2"), "message: {msg}");
    viewer.render(W, H, false);
    assert_eq!(pixels(&canvas), home);

    // Contacts appear in their own colour and in the legend.
    viewer.set_scene(GRASP_SCENE, false).map_err(message).unwrap();
    viewer.render(W, H, false);
    let grasp = pixels(&canvas);
    let red = grasp.iter().filter(|[r, g, b]| *r > 150 && *g < 80 && *b < 80).count();
    assert!(red >= 5, "contacts are drawn ({red} red pixels)");
    assert!(viewer.legend().contains("contact point"));
    viewer.destroy();
    assert!(!web::has_panicked());
}

/// The page's default scene: five fingertips, Santello synergies at the mean posture.
fn session() -> Session {
    Session::new(&web::default_scene().map_err(message).unwrap()).map_err(message).unwrap()
}

fn numbers(v: &serde_json::Value) -> Vec<f64> {
    v.as_array().expect("an array").iter().map(|x| x.as_f64().expect("a number")).collect()
}

#[wasm_bindgen_test]
fn session_stiffness_takes_full_matrices_and_names_a_wrong_size() {
    let mut s = session();
    let before = json(&s.report_json());
    assert_eq!(json(&s.stiffness_json()), serde_json::json!({ "contact": 1.0, "joint": 1.0, "synergy": 1.0 }));
    let kz: Vec<Vec<f64>> = (0..15).map(|i| (0..15).map(|j| if i == j { 3.0 } else { 0.0 }).collect()).collect();
    s.set_stiffness_json(&serde_json::json!({ "contact": 1, "joint": 1, "synergy": kz }).to_string())
        .map_err(message)
        .unwrap();
    let after = json(&s.report_json());
    assert_ne!(after["grasp_stiffness"], before["grasp_stiffness"], "K follows Kz");
    assert_eq!(json(&s.stiffness_json())["synergy"][2][2].as_f64(), Some(3.0));
    let scene = s.scene_json();
    let msg = message(s.set_stiffness_json(r#"{"contact": [[1, 0], [0, 1]], "joint": 1, "synergy": 1}"#).unwrap_err());
    assert!(msg.contains("stiffness.contact"), "message: {msg}");
    assert!(message(s.set_stiffness_json("[1, 2]").unwrap_err()).contains("expected an object"));
    assert!(message(s.set_stiffness_json("{").unwrap_err()).contains("not JSON"));
    assert_eq!(s.scene_json(), scene, "a refused stiffness keeps the scene");
}

#[wasm_bindgen_test]
fn session_edits_analyse_once_and_change_the_report() {
    let mut s = session();
    assert_eq!(s.analysis_count(), 1);
    let before = json(&s.report_json());
    assert_eq!(before["nc"], 5);
    assert_eq!(json(&s.report_json()), before, "the report is cached between edits");

    s.set_joint(5, 0.9).map_err(message).unwrap();
    assert_eq!(s.analysis_count(), 2, "one analysis per edit");
    let after = json(&s.report_json());
    assert_eq!(after["q"][5].as_f64(), Some(0.9));
    assert_ne!(after["fingertips"][1], before["fingertips"][1], "the index fingertip moved");
    assert_ne!(after["quality"], before["quality"], "the quality indices follow the posture");
    // The summary shows the report's numbers, unrounded.
    let summary = json(&s.summary_json());
    assert_eq!(summary["quality"], after["quality"]);
    assert_eq!(summary["nc"], 5);
    assert_eq!(summary["analyses"], 2);

    // Bad edits are errors naming the field; the session keeps its scene.
    let scene = s.scene_json();
    assert!(message(s.set_joint(99, 0.0).unwrap_err()).contains("q[99]"));
    let msg = message(s.add_contact(r#"{"finger": 1, "link": 7, "alpha": 0.5}"#).unwrap_err());
    assert!(msg.contains("contacts[5].link"), "message: {msg}");
    assert!(message(s.add_contact(r#"{"finger": 1, "link": 1, "alpha": 2}"#).unwrap_err()).contains("alpha"));
    assert_eq!(s.scene_json(), scene);
    assert_eq!(s.analysis_count(), 2, "failed edits do not count");

    // Contacts: add, change type, remove.
    s.add_contact(r#"{"finger": 2, "link": 1, "alpha": 0.5, "type": "soft_finger"}"#).map_err(message).unwrap();
    let r = json(&s.report_json());
    assert_eq!((r["nc"].as_u64(), r["nl"].as_u64()), (Some(6), Some(19)), "a soft finger adds 4 components");
    s.set_contact(5, r#"{"finger": 2, "link": 1, "alpha": 0.5, "type": "hard_finger"}"#).map_err(message).unwrap();
    assert_eq!(json(&s.report_json())["nl"], 18);
    s.remove_contact(0).map_err(message).unwrap();
    assert_eq!(json(&s.report_json())["nc"], 5);
    assert!(s.remove_contact(9).is_err());
}

#[wasm_bindgen_test]
fn synergy_sliders_move_the_hand_along_q_ref_plus_s_z() {
    let mut s = session();
    let st = json(&s.state_json());
    assert_eq!(st["synergies"]["kind"], "santello");
    assert!(numbers(&st["synergies"]["z"]).iter().all(|z| z.abs() < 1e-9), "the mean posture is z = 0");
    let reference = numbers(&st["synergies"]["reference"]);
    let report = json(&s.report_json());
    let s_mat: Vec<Vec<f64>> = report["S"].as_array().unwrap().iter().map(numbers).collect();

    s.set_synergy(0, 0.4).map_err(message).unwrap();
    s.set_synergy(2, -0.3).map_err(message).unwrap();
    let q = numbers(&json(&s.report_json())["q"]);
    for i in 0..20 {
        let want = reference[i] + s_mat[i][0] * 0.4 + s_mat[i][2] * -0.3;
        assert!((q[i] - want).abs() < 1e-12, "q[{i}] = {} != q_ref + S z = {want}", q[i]);
    }
    let st = json(&s.state_json());
    assert_eq!(numbers(&st["synergies"]["z"])[0], 0.4);
    assert!(st["synergies"]["residual"].as_f64().unwrap() < 1e-9);
    // A joint moved on its own leaves the subspace: z is the least-squares fit.
    // (Joint 8, the middle finger's abduction, is outside the span of Santello's S.)
    s.set_joint(8, q[8] + 0.2).map_err(message).unwrap();
    let st = json(&s.state_json());
    let residual = st["synergies"]["residual"].as_f64().unwrap();
    assert!(residual > 1e-3, "residual {residual}");
    assert!(s.set_synergy(15, 0.0).is_err(), "15 synergies: z[15] does not exist");
    let n = s.analysis_count();
    s.set_z(&serde_json::to_string(&vec![0.0; 15]).unwrap()).map_err(message).unwrap();
    assert_eq!(s.analysis_count(), n + 1, "all activations in one analysis");
    let q0 = numbers(&json(&s.report_json())["q"]);
    assert!(q0.iter().zip(&reference).all(|(a, b)| (a - b).abs() < 1e-12), "z = 0 is the reference posture");
    assert!(message(s.set_z("[1, 2]").unwrap_err()).contains("z"));

    // Fully actuated: the sliders re-anchor at the posture.
    s.set_synergies("identity").map_err(message).unwrap();
    let st = json(&s.state_json());
    assert_eq!((st["synergies"]["kind"].as_str(), st["nz"].as_u64()), (Some("identity"), Some(20)));
}

#[wasm_bindgen_test]
fn every_slider_edit_is_the_full_analysis() {
    let mut s = session();
    for z in [0.3, 0.5] {
        s.set_synergy(0, z).map_err(message).unwrap();
        let r = json(&s.report_json());
        assert!(r["wrench_space"]["volume_l1"].is_number(), "the wrench space in full: {}", r["wrench_space"]);
        let w = &json(&s.summary_json())["wrench"];
        assert_eq!(w["volume"], r["wrench_space"]["volume_l1"], "the panel shows the report's volume");
        assert_eq!(w["epsilon_linf"]["upper"], r["wrench_space"]["epsilon_linf"]["upper"]);
        assert!(w.get("pending").is_none(), "nothing waits: {w}");
        // ... each exactly the CLI's for the same scene.
        assert_eq!(s.report_json(), web::analyze(&s.scene_json()).map_err(message).unwrap());
    }
    assert_eq!(s.analysis_count(), 3);
}

#[wasm_bindgen_test]
fn manipulability_ellipsoids_are_the_images_of_the_unit_sphere() {
    let mut s = session();
    let summary = json(&s.summary_json());
    let report = json(&s.report_json());
    // Semi-axes = singular values of the translational rows of ueig (all values finite here).
    let ueig: Vec<Vec<f64>> =
        report["kinematic_manipulability"]["ueig"].as_array().unwrap().iter().map(numbers).collect();
    let t = nalgebra::DMatrix::from_fn(3, ueig[0].len(), |i, j| ueig[i][j]);
    let sv = t.svd(false, false).singular_values;
    let mut sv: Vec<f64> = sv.iter().copied().collect();
    sv.sort_by(|a, b| b.partial_cmp(a).unwrap());
    let axes = numbers(&summary["kinematic_ellipsoid"]["semi_axes"]);
    for k in 0..3 {
        assert!((axes[k] - sv[k]).abs() <= 1e-9 * sv[0], "semi-axis {k}: {} vs {}", axes[k], sv[k]);
    }
    assert!(summary["force_ellipsoid"]["semi_axes"].is_array());

    // The viewer draws both and states their true size in the legend.
    let canvas = canvas();
    let mut viewer = Viewer::new(canvas.clone()).map_err(message).unwrap();
    viewer.show(&s, false);
    viewer.render(W, H, false);
    let legend = json(&viewer.legend());
    let entry = |role: &str| legend.as_array().unwrap().iter().find(|e| e["role"] == role).cloned();
    let kin = entry("KinematicEllipsoid").expect("the kinematic ellipsoid is drawn");
    assert!(kin["detail"].as_str().unwrap().contains(&format!("{:.1}", axes[0])), "detail {}", kin["detail"]);
    assert!(entry("ForceEllipsoid").is_some() && entry("FrictionCone").is_some() && entry("Force").is_some());
    let cyan = pixels(&canvas).iter().filter(|[r, g, b]| *b > 150 && *g > 150 && *r < 150).count();
    assert!(cyan > 20, "the kinematic ellipsoid shows ({cyan} cyan pixels)");
    // Off: gone from the picture and the legend.
    viewer.set_layer("kinematic_ellipsoid", false).map_err(message).unwrap();
    viewer.show(&s, true);
    assert!(!viewer.legend().contains("KinematicEllipsoid"));
    assert!(viewer.set_layer("no_such_layer", true).is_err());
    viewer.destroy();
}

#[wasm_bindgen_test]
fn draft_frames_use_coarser_meshes_and_the_frame_at_rest_comes_back_identical() {
    let s = session();
    let canvas = canvas();
    let mut viewer = Viewer::new(canvas.clone()).map_err(message).unwrap();
    viewer.show(&s, false);
    viewer.render(W, H, false);
    let full = pixels(&canvas);
    assert!(!viewer.is_draft());
    viewer.set_draft(true);
    assert!(viewer.is_draft());
    viewer.render(W, H, false);
    let draft = pixels(&canvas);
    assert_ne!(draft, full, "draft meshes are coarser");
    let red = draft.iter().filter(|[r, g, b]| *r > 150 && *g < 80 && *b < 80).count();
    assert!(red >= 5, "a draft still shows the contacts ({red} red pixels)");
    assert_eq!((viewer.drawn_width(), viewer.drawn_height()), (W / 2, H / 2), "a draft is drawn at half size");
    // `full_size`: this one frame covers the whole drawing buffer, still with the draft meshes.
    viewer.render(W, H, true);
    assert_eq!((viewer.drawn_width(), viewer.drawn_height()), (W, H), "full_size draws the whole buffer");
    assert!(viewer.is_draft(), "full_size does not end the draft");
    assert_ne!(pixels(&canvas), full, "with the draft meshes");
    // A drag: the scene changes while drafting; back at rest the full meshes draw the
    // same picture as a viewer that never drafted.
    viewer.orbit(40.0, 10.0);
    viewer.show(&s, true);
    viewer.render(W, H, false);
    viewer.reset_view();
    viewer.set_draft(false);
    assert!(!viewer.is_draft());
    viewer.render(W, H, false);
    assert_eq!((viewer.drawn_width(), viewer.drawn_height()), (W, H));
    assert_eq!(pixels(&canvas), full, "the frame at rest is the full one again");
    viewer.destroy();
}

#[wasm_bindgen_test]
fn orbits_and_slider_moves_rewrite_vertices_without_building_meshes() {
    let mut s = session();
    let view = canvas();
    let mut viewer = Viewer::new(view.clone()).map_err(message).unwrap();
    viewer.set_layer("cones", true).map_err(message).unwrap();
    viewer.show(&s, false);
    viewer.render(W, H, false);
    let built = viewer.mesh_builds();
    assert!(built > 0);
    // Around the transparent friction cones: their back-to-front order changes.
    let orbit = |v: &mut Viewer| {
        for _ in 0..12 {
            v.orbit(60.0, 5.0);
            v.render(W, H, false);
        }
    };
    orbit(&mut viewer);
    assert_eq!(viewer.mesh_builds(), built, "orbits rewrite vertices only");
    // Off the reference posture the ghost hand appears (new shapes, new meshes); moving
    // on only moves them.
    s.set_synergy(0, 0.5).map_err(message).unwrap();
    viewer.show(&s, true);
    viewer.render(W, H, false);
    let built = viewer.mesh_builds();
    s.set_synergy(0, 0.7).map_err(message).unwrap();
    viewer.show(&s, true);
    viewer.render(W, H, false);
    assert_eq!(viewer.mesh_builds(), built, "a slider move rewrites vertices only");
    // The rewritten vertices draw what meshes built afresh for this posture and camera do.
    let fresh_canvas = canvas();
    let mut fresh = Viewer::new(fresh_canvas.clone()).map_err(message).unwrap();
    fresh.set_layer("cones", true).map_err(message).unwrap();
    // The same camera: the home view of the posture at z = 0, orbited as above.
    fresh.show(&session(), false);
    fresh.show(&s, true);
    orbit(&mut fresh);
    assert_eq!(pixels(&view), pixels(&fresh_canvas), "the same picture as meshes built for it");
    fresh.destroy();
    viewer.set_draft(true);
    viewer.render(W, H, false);
    assert!(viewer.mesh_builds() > built, "the draft tessellation builds its meshes");
    viewer.destroy();
}

#[wasm_bindgen_test]
fn picking_a_link_finds_the_link_under_the_pixel() {
    let mut s = session();
    let report = json(&s.report_json());
    let canvas = canvas();
    let mut viewer = Viewer::new(canvas.clone()).map_err(message).unwrap();
    viewer.show(&s, false);
    viewer.render(W, H, false);
    // Middle of the index finger's third link (finger 1: joints[1][3] .. joints[1][4]).
    let j = &report["joints"][1];
    let mid: Vec<f64> = (0..3).map(|k| 0.5 * (j[3][k].as_f64().unwrap() + j[4][k].as_f64().unwrap())).collect();
    let px = json(&viewer.project(mid[0], mid[1], mid[2]));
    let (x, y) = (px[0].as_f64().unwrap(), px[1].as_f64().unwrap());
    assert!((0.0..W as f64).contains(&x) && (0.0..H as f64).contains(&y), "on screen: {px}");
    let pick = json(&viewer.pick(&s, x, y));
    assert_eq!((pick["finger"].as_u64(), pick["link"].as_u64()), (Some(1), Some(3)), "pick {pick}");
    let alpha = pick["alpha"].as_f64().unwrap();
    assert!((alpha - 0.5).abs() < 0.1, "alpha {alpha}");
    // Far from the hand: nothing.
    assert_eq!(viewer.pick(&s, 1.0, 1.0), "null");
    // The picked place becomes a contact.
    s.add_contact(&format!(r#"{{"finger": 1, "link": 3, "alpha": {alpha}}}"#)).map_err(message).unwrap();
    assert_eq!(json(&s.report_json())["nc"], 6);
    viewer.destroy();
}

const SPHERE: &str = r#"{"shape": "sphere", "center": [-9.26, 78.62, -55.35], "size": [18.9]}"#;

#[wasm_bindgen_test]
fn objects_close_the_hand_and_the_wrist_moves_it() {
    let mut s = session();
    s.set_object(SPHERE).map_err(message).unwrap();
    let st = json(&s.state_json());
    assert_eq!(st["object"]["shape"], "sphere");
    assert_eq!(numbers(&st["object"]["size"]), vec![18.9]);
    let info = json(&s.close_hand("joints").map_err(message).unwrap());
    assert!(info["contacts"].as_u64().unwrap() >= 3, "closing found contacts: {info}");
    let r = json(&s.report_json());
    assert_eq!(r["nc"], info["contacts"]);
    assert_eq!(r["object_center"], serde_json::json!([-9.26, 78.62, -55.35]), "the solid's centre");
    assert!(s.close_hand("sideways").is_err());
    s.open_hand().map_err(message).unwrap();
    assert_eq!(json(&s.report_json())["nc"], 0);

    // A rotated cube: its rotation round-trips through the angle inputs.
    s.set_object(r#"{"shape": "cube", "center": [0, 60, -30], "size": [40, 30, 20], "euler_deg": [10, 20, 30]}"#)
        .map_err(message)
        .unwrap();
    let o = &json(&s.state_json())["object"];
    let e = numbers(&o["euler_deg"]);
    assert!((e[0] - 10.0).abs() < 1e-9 && (e[1] - 20.0).abs() < 1e-9 && (e[2] - 30.0).abs() < 1e-9, "{e:?}");
    assert!(s.set_object(r#"{"shape": "cube", "center": [0, 0, 0], "size": [-1, 1, 1]}"#).is_err());
    s.set_object(r#"{"shape": "none"}"#).map_err(message).unwrap();

    let tip = json(&s.report_json())["fingertips"][2].clone();
    s.set_pose(10.0, 0.0, 0.0, 0.0, 0.0, 0.0).map_err(message).unwrap();
    let moved = json(&s.report_json())["fingertips"][2].clone();
    assert!(
        (moved[0].as_f64().unwrap() - tip[0].as_f64().unwrap() - 10.0).abs() < 1e-9,
        "the wrist moved 10 mm along x"
    );
    let st = json(&s.state_json());
    assert_eq!(numbers(&st["pose"]["position"]), vec![10.0, 0.0, 0.0]);
}

#[wasm_bindgen_test]
fn the_planner_runs_in_chunks_and_its_grasps_load() {
    let scene = r#"{"version": 1, "hand": {"model": "three_fingered"},
        "object": {"shape": "cube", "center": [-10, 60, -40], "size": 50}}"#;
    let mut run = PlannerRun::new(scene, r#"{"pregrasps": 4, "quality": "uot", "seed": 3}"#).map_err(message).unwrap();
    let mut steps = 0;
    while !run.is_done() {
        let p = json(&run.step(0.0).map_err(message).unwrap());
        steps += 1;
        assert_eq!(p["done"].as_u64(), Some(steps), "one pregrasp per zero-budget step");
    }
    assert_eq!(steps, 4);
    let plan = json(&run.result_json());
    assert_eq!(plan["candidates"].as_array().unwrap().len(), 4);
    assert_eq!((plan["quality"].as_str(), plan["better"].as_str()), (Some("uot"), Some("smaller")));
    let first = plan["candidates"][0]["pregrasp"].as_u64().unwrap() as usize;
    let cs = run.candidate_scene(first).map_err(message).unwrap();
    let mut s = Session::new(&cs).map_err(message).unwrap();
    assert_eq!(
        json(&s.report_json())["nc"].as_u64(),
        Some(plan["candidates"][0]["contacts"].as_array().unwrap().len() as u64)
    );
    assert!(run.candidate_scene(99).is_err());
    let msg = message(PlannerRun::new(r#"{"version": 1, "hand": {"model": "three_fingered"}}"#, "{}").err().unwrap());
    assert!(msg.starts_with("object"), "message: {msg}");
    assert!(PlannerRun::new(scene, r#"{"quality": "best"}"#).is_err());
}

#[wasm_bindgen_test]
fn the_papers_examples_run_with_their_numbers_and_scenes() {
    for name in web::example_names() {
        let v = json(&web::run_example(&name).map_err(|e| format!("{name}: {}", message(e))).unwrap());
        match name.as_str() {
            "tendon" => {
                let ours = numbers(&v["Kt_diag_N_per_m"]);
                let paper = numbers(&v["paper"]["Kt_diag_N_per_m"]);
                for (a, b) in ours.iter().zip(&paper) {
                    assert!((a - b).abs() < 1.0, "tendon Kt {ours:?} vs paper {paper:?}");
                }
            }
            "fourbar" => assert_eq!(v["paper"]["dgamma_dzp"].as_array().map(Vec::len), Some(3)),
            "planner" => assert!(v["toolbox_ranges"].is_object()),
            _ => {}
        }
        if name != "fourbar" {
            let scene = serde_json::to_string(&v["scene"]).unwrap();
            assert!(Session::new(&scene).is_ok(), "{name}: its scene opens");
        }
    }
    assert!(web::run_example("nope").is_err());
}

#[wasm_bindgen_test]
fn the_bench_harness_times_the_engine_in_the_browser() {
    let b = json(&web::bench(3).map_err(message).unwrap());
    assert!(b["analysis_us"].as_f64().unwrap() > 0.0);
    assert!(b["session_set_synergy_us"].as_f64().is_some());
    assert_eq!(b["analysis_by_contacts"].as_array().map(Vec::len), Some(10));
}

fn stringify(v: &JsValue) -> String {
    js_sys::JSON::stringify(v).map(String::from).expect("a JSON-compatible value")
}

#[wasm_bindgen_test]
fn typed_values_cross_as_json_text_or_js_values_identically() {
    // JSON.parse of the text and serde-wasm-bindgen's value re-serialise to the same text
    // for the report, the summary, the state and the sliders.
    let pairs = web::boundary_agreement_of_default_scene().map_err(message).unwrap();
    assert_eq!(pairs.len(), 8);
    for (k, p) in pairs.chunks(2).enumerate() {
        assert!(p[0].len() > 20, "value {k} is empty: {}", p[0]);
        assert_eq!(p[0], p[1], "value {k} differs between the two crossings");
    }
    // The page's typed values arrive as JS values with the documented shapes.
    let s = session();
    let ranges = json(&stringify(&s.slider_ranges().map_err(message).unwrap()));
    assert_eq!(ranges["joints"].as_array().map(Vec::len), Some(20));
    assert_eq!(ranges["joints"][0].as_array().map(Vec::len), Some(3));
    let layers = json(&stringify(&web::layer_list().map_err(message).unwrap()));
    assert_eq!(layers[0]["name"], "object");
    let object = json(&stringify(&web::default_object("sphere", &s.scene_json()).map_err(message).unwrap()));
    assert_eq!(object["shape"], "sphere");
    assert_eq!(object["center"].as_array().map(Vec::len), Some(3));
    assert!(web::default_object("torus", &s.scene_json()).is_err());
    // Both crossings timed (numbers go to BENCHMARKS.md; nothing is asserted about speed).
    let b = json(&web::bench_boundary(20).map_err(message).unwrap());
    for key in ["report", "summary", "state", "sliders"] {
        assert!(b[key]["bytes"].as_u64().unwrap() > 0, "{key}");
        assert!(b[key]["json_text_us"].as_f64().unwrap() >= 0.0, "{key}");
    }
    web_sys::console::log_1(&format!("boundary: {b}").into());
}

#[wasm_bindgen_test]
fn descriptions_at_the_size_limits_open_and_analyse_within_the_pages_stack() {
    // The readers recurse through the bodies and frames of an MJCF: a document nested to
    // the XML depth limit (254 bodies, each in a frame of its parent) must fit the wasm
    // stack, in the import and in the analysis, which parses the scene's text again.
    let chain = 254;
    let mut mjcf = String::from("<mujoco><worldbody>");
    for k in 0..chain {
        mjcf.push_str(&format!("<body name='b{k}' pos='0 0 0.001'><frame>"));
    }
    mjcf.push_str("<body name='f' pos='0 0 0.01'><joint name='j' axis='0 1 0'/><geom size='0.005'></geom></body>");
    mjcf.push_str(&"</frame></body>".repeat(chain));
    mjcf.push_str("</worldbody></mujoco>");
    let scene = web::opened_hand_scene("deep.xml", &mjcf).map_err(message).unwrap();
    let report = json(&web::analyze(&scene).map_err(message).unwrap());
    assert_eq!(report["nq"], 1);
    let tip = numbers(&report["fingertips"][0]);
    // The root body is the wrist (placed by the scene's pose): 253 bodies of 1 mm below it,
    // then the finger's 10 mm.
    assert!((tip[2] - 263.0).abs() < 1e-9, "{tip:?}");
    // One level deeper is refused by name, not by a stack overflow.
    let deeper = mjcf.replacen("<frame>", "<frame><frame>", 1).replacen("</frame>", "</frame></frame>", 1);
    let msg = message(web::opened_hand_scene("deep.xml", &deeper).unwrap_err());
    assert!(msg.contains("nested deeper than 512"), "{msg}");

    // A URDF chain of the most links allowed, fixed joints but the last.
    let links = syngrasp::limits::MAX_ROBOT_LINKS;
    let mut urdf = String::from("<robot name='chain'>");
    for k in 0..links {
        urdf.push_str(&format!(
            "<link name='l{k}'><collision><geometry><sphere radius='0.005'/></geometry></collision></link>"
        ));
    }
    for k in 1..links {
        let kind = if k + 1 == links { "revolute" } else { "fixed" };
        urdf.push_str(&format!(
            "<joint name='j{k}' type='{kind}'><parent link='l{}'/><child link='l{k}'/><origin xyz='0 0 0.001'/><axis xyz='0 1 0'/><limit lower='-1' upper='1' effort='1' velocity='1'/></joint>",
            k - 1
        ));
    }
    urdf.push_str("</robot>");
    let scene = web::opened_hand_scene("chain.urdf", &urdf).map_err(message).unwrap();
    let report = json(&web::analyze(&scene).map_err(message).unwrap());
    assert_eq!(report["nq"], 1);
    assert!(!web::has_panicked());
}
