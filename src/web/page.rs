//! The page's defaults and lists, computed by [`crate::interaction`]: the view layers'
//! names and labels, a default solid for the current grasp, the scene of a newly chosen
//! hand (fingertip contacts). The page calls these instead of recomputing any of it.
//! Typed values cross as JS values ([`super::boundary::to_js`]); scenes as JSON text,
//! the scene format.

use wasm_bindgen::prelude::*;

use super::boundary::to_js;
use super::js_error;
use crate::interaction::{layers, page_defaults};
use crate::scene::HandSpec;

fn parse(text: &str, what: &str) -> Result<serde_json::Value, JsError> {
    serde_json::from_str(text).map_err(|e| JsError::new(&format!("{what} is not valid JSON: {e}")))
}

/// The view layers in the page's order, `[{name, label}]` (`layers::LAYERS`).
#[wasm_bindgen]
pub fn layer_list() -> Result<JsValue, JsError> {
    to_js(&layers::list())
}

/// A default solid of `shape` (`sphere`, `cube`, `cylinder`) for the scene of
/// `scene_json` (the session's scene): where its open hand can close on it, as large as
/// the open hand clears (`page_defaults::default_solid`, `objects::default_placement`).
/// Returns the object `{shape, center, size, euler_deg}`, for `Session::set_object`.
#[wasm_bindgen]
pub fn default_object(shape: &str, scene_json: &str) -> Result<JsValue, JsError> {
    let shape = page_defaults::shape_named(shape).map_err(js_error)?;
    let scene = crate::scene::Scene::from_json(scene_json).map_err(js_error)?;
    to_js(&page_defaults::default_solid(shape, &scene).map_err(js_error)?)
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
