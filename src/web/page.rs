//! The page's defaults and lists, computed by [`crate::interaction`] (JSON in, JSON out):
//! the view layers' names and labels, a default solid for the current grasp, the scene
//! of a newly chosen hand (fingertip contacts), and the sliders' ranges. The page calls
//! these instead of recomputing any of it.

use wasm_bindgen::prelude::*;

use super::js_error;
use crate::interaction::{layers, page_defaults, sliders};
use crate::scene::HandSpec;

fn parse(text: &str, what: &str) -> Result<serde_json::Value, JsError> {
    serde_json::from_str(text).map_err(|e| JsError::new(&format!("{what} is not valid JSON: {e}")))
}

/// The view layers in the page's order, as JSON `[{"name", "label"}]` (`layers::LAYERS`).
#[wasm_bindgen]
pub fn layer_list() -> String {
    layers::list_json().to_string()
}

/// A default solid of `shape` (`sphere`, `cube`, `cylinder`) for the scene of
/// `scene_json` (the session's scene): where its open hand can close on it, as large as
/// the open hand clears (`page_defaults::default_solid`, `objects::default_placement`).
/// Returns the object as JSON `{"shape", "center", "size", "euler_deg"}`, for
/// `Session::set_object`.
#[wasm_bindgen]
pub fn default_object(shape: &str, scene_json: &str) -> Result<String, JsError> {
    let shape = page_defaults::shape_named(shape).map_err(js_error)?;
    let scene = crate::scene::Scene::from_json(scene_json).map_err(js_error)?;
    page_defaults::default_solid(shape, &scene).map(|d| d.to_json().to_string()).map_err(js_error)
}

/// The scene (JSON text) of built-in hand `name` with a contact at every fingertip
/// (`page_defaults::tips_scene`).
#[wasm_bindgen]
pub fn builtin_tips_scene(name: &str) -> Result<String, JsError> {
    page_defaults::tips_scene(HandSpec::Builtin(name.into())).map(|s| s.to_json()).map_err(js_error)
}

/// The scene (JSON text) of a hand file's text (a hand, or a scene carrying one) with a
/// contact at every fingertip. Errors name the hand's field.
#[wasm_bindgen]
pub fn hand_file_scene(text: &str) -> Result<String, JsError> {
    let hand = page_defaults::hand_of_file(&parse(text, "the file")?).map_err(js_error)?;
    page_defaults::tips_scene(hand).map(|s| s.to_json()).map_err(js_error)
}

/// The sliders of the controls' state (`Session::state_json`'s text) as JSON
/// `{"joints": [[min, max, step]] (nq), "synergies": [...] (nz, none for identity)}`
/// (`sliders::sliders_of_state`).
#[wasm_bindgen]
pub fn slider_ranges(state_json: &str) -> Result<String, JsError> {
    sliders::sliders_of_state(&parse(state_json, "the state")?).map(|s| s.to_json().to_string()).map_err(js_error)
}
