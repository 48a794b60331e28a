//! The browser entry points (wasm32 only). This module is the only code that names
//! wasm-bindgen, web-sys, js-sys or three-d; it converts, calls the core and maps errors
//! to `JsError` (whose message is the core's `path: message`).
//!
//! - Engine functions: [`analyze`], [`normalize_scene`], [`share_encode`],
//!   [`share_decode`], [`builtin_hands`], [`run_example`], [`bench`]. All take and
//!   return JSON text.
//! - [`Session`]: the page's engine handle, a wrapper of `interaction::Session` (the
//!   scene and its one analysis, the edits, the panels' views, all in plain Rust): it
//!   converts, forwards and returns the views as JSON text.
//! - [`Viewer`]: a handle drawing a session (hand, object, contacts, forces, cones,
//!   ellipsoids, frames, ghost hand) with three-d on the page's own WebGL2 canvas, and
//!   picking links. JavaScript owns the event loop and calls [`Viewer::render`] on change.
//! - [`PlannerRun`]: the grasp planner, stepped in chunks by the page.
//! - A panic hook, installed when the module is initialised: a panic is written to the
//!   console and recorded, so the page can ask [`has_panicked`] / [`panic_message`] and
//!   show a message instead of a dead canvas.

mod boundary;
mod page;
mod planner;
mod session;
mod viewer;

pub use boundary::{bench_boundary, boundary_agreement_of_default_scene};
pub use page::{default_object, layer_list, opened_hand_scene};
pub use planner::PlannerRun;
pub use session::Session;
pub use viewer::Viewer;

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;

use wasm_bindgen::prelude::*;

use crate::{share, Scene};

static PANICKED: AtomicBool = AtomicBool::new(false);
static PANIC_MESSAGE: Mutex<String> = Mutex::new(String::new());

/// Runs once when the wasm module is initialised: installs the panic hook.
#[wasm_bindgen(start)]
pub fn start() {
    std::panic::set_hook(Box::new(|info| {
        let message = info.to_string();
        web_sys::console::error_1(&format!("syngrasp panicked: {message}").into());
        if let Ok(mut m) = PANIC_MESSAGE.lock() {
            *m = message;
        }
        PANICKED.store(true, Ordering::SeqCst);
    }));
}

/// Whether the Rust code has panicked. After a panic the module must not be used any more;
/// the page reloads to recover.
#[wasm_bindgen]
pub fn has_panicked() -> bool {
    PANICKED.load(Ordering::SeqCst)
}

/// The message of the first panic ("" when there was none).
#[wasm_bindgen]
pub fn panic_message() -> String {
    PANIC_MESSAGE.lock().map(|m| m.clone()).unwrap_or_default()
}

fn js_error(e: crate::Error) -> JsError {
    JsError::new(&e.to_string())
}

/// Analyses a scene (JSON text) and returns the report as JSON text (`analyze_json`: the
/// same report as `syngrasp analyze`). Errors name the offending field.
#[wasm_bindgen]
pub fn analyze(scene_json: &str) -> Result<String, JsError> {
    crate::analyze_json(scene_json).map_err(js_error)
}

/// The scene in canonical form (every default filled in), as JSON text.
#[wasm_bindgen]
pub fn normalize_scene(scene_json: &str) -> Result<String, JsError> {
    Scene::from_json(scene_json).map(|s| s.to_json()).map_err(js_error)
}

/// The share-link fragment of a scene (without `#`, starting with `s1.`).
#[wasm_bindgen]
pub fn share_encode(scene_json: &str) -> Result<String, JsError> {
    Scene::from_json(scene_json).map(|s| share::encode_fragment(&s)).map_err(js_error)
}

/// The scene (JSON text) of a share-link fragment (with or without `#`).
#[wasm_bindgen]
pub fn share_decode(fragment: &str) -> Result<String, JsError> {
    share::decode_fragment(fragment).map(|s| s.to_json()).map_err(js_error)
}

/// The names of the built-in hands.
#[wasm_bindgen]
pub fn builtin_hands() -> Vec<String> {
    crate::hands::BUILTIN_NAMES.iter().map(|s| s.to_string()).collect()
}

/// The names of the paper's examples (`examples::NAMES`).
#[wasm_bindgen]
pub fn example_names() -> Vec<String> {
    crate::examples::NAMES.iter().map(|s| s.to_string()).collect()
}

/// Runs one of the paper's examples and returns its JSON (`examples::run`, as
/// `syngrasp example NAME` prints it): our numbers, the paper's where it prints them, and
/// `"scene"` when the example has one to open.
#[wasm_bindgen]
pub fn run_example(name: &str) -> Result<String, JsError> {
    crate::examples::run(name).map(|v| v.to_string()).map_err(js_error)
}

/// The engine benchmarks timed with the page's `performance.now()`, `reps` repetitions
/// per figure (`bench::page_benchmarks`: the analysis, the page session's edit and the
/// planner), as JSON.
#[wasm_bindgen]
pub fn bench(reps: usize) -> Result<String, JsError> {
    let perf = performance()?;
    let clock = move || perf.now();
    crate::bench::page_benchmarks(&clock, reps).map(|v| v.to_string()).map_err(js_error)
}

/// `performance` of the global object, so the benchmarks run in a page and in Node alike.
fn performance() -> Result<web_sys::Performance, JsError> {
    js_sys::Reflect::get(&js_sys::global(), &"performance".into())
        .ok()
        .filter(|p| !p.is_undefined())
        .map(JsCast::unchecked_into)
        .ok_or_else(|| JsError::new("performance.now() is not available"))
}

/// Median microseconds of exactly the toolbox-timed work (`bench::maps_stiffness_quality`
/// on `bench::reference_scene`) over `reps` batches: the quick figure of the wasm bench.
#[wasm_bindgen]
pub fn bench_maps_stiffness_quality(reps: usize) -> Result<f64, JsError> {
    let perf = performance()?;
    crate::bench::maps_stiffness_quality_us(&move || perf.now(), reps).map_err(js_error)
}

/// The scene the page opens with (JSON text): the paradigmatic hand at Santello's mean
/// posture with its 15 synergies and five fingertip contacts (`bench::reference_scene`).
#[wasm_bindgen]
pub fn default_scene() -> Result<String, JsError> {
    crate::bench::reference_scene().map(|s| s.to_json()).map_err(js_error)
}
