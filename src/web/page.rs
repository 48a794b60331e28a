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

/// A default solid of `shape` (`sphere`, `cube`, `cylinder`) for the grasp of
/// `report_json` (the session's report) with the hand's extent `hand_extent` (the
/// state's): centred at the object centre (or the fingertips' centroid), as large as fits
/// inside the hand (`page_defaults::default_solid`). Returns the object as JSON
/// `{"shape", "center", "size", "euler_deg"}`, for `Session::set_object`.
#[wasm_bindgen]
pub fn default_object(shape: &str, report_json: &str, hand_extent: f64) -> Result<String, JsError> {
    let shape = page_defaults::shape_named(shape).map_err(js_error)?;
    let geo =
        page_defaults::HandGeometry::from_report(&parse(report_json, "the report")?, hand_extent).map_err(js_error)?;
    Ok(page_defaults::default_solid(shape, &geo, &Default::default()).to_json().to_string())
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
