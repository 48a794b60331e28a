//! The page's defaults and lists, computed by [`crate::interaction`]: the view layers'
//! names and labels, a default solid for the current grasp, the scene of a newly chosen
//! hand (fingertip contacts). The page calls these instead of recomputing any of it.
//! Typed values cross as JS values ([`super::boundary::to_js`]); scenes as JSON text,
//! the scene format.

use wasm_bindgen::prelude::*;

use super::boundary::to_js;
use super::js_error;
use crate::interaction::{layers, page_defaults, robot_hands};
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

/// The bundled robot hands of the gallery as JSON `[{"name", "label", "format", "path",
/// "nq", "fingers"}]` (`robot_hands::bundled`).
#[wasm_bindgen]
pub fn bundled_robot_hands() -> Result<String, JsError> {
    robot_hands::bundled().map(|l| serde_json::to_string(&l).unwrap_or_default()).map_err(js_error)
}

/// The scene (JSON text) of bundled robot hand `name` (or its path) at its default
/// posture with a contact at every fingertip (`robot_hands::bundled_scene`).
#[wasm_bindgen]
pub fn bundled_hand_scene(name: &str) -> Result<String, JsError> {
    robot_hands::bundled_scene(name).map(|s| s.to_json()).map_err(js_error)
}

/// The scene (JSON text) of a URDF or MJCF the user opened or the page fetched: `source`
/// is its file name or URL, `text` the description (carried by the scene); default
/// posture and fingertip contacts (`robot_hands::opened_scene`). Errors name the file
/// and the element (`hand.urdf: my.urdf:12:3: ...`).
#[wasm_bindgen]
pub fn opened_hand_scene(source: &str, text: &str) -> Result<String, JsError> {
    robot_hands::opened_scene(source, text).map(|s| s.to_json()).map_err(js_error)
}

/// The scene format's mesh `object` (JSON text) of an OBJ or STL file's bytes, placed and
/// scaled for the scene of `scene_json` by the engine's default placement
/// (`robot_hands::mesh_object`), for `Session::set_object_json`. Errors name the file.
#[wasm_bindgen]
pub fn mesh_object(file: &str, bytes: &[u8], scene_json: &str) -> Result<String, JsError> {
    let scene = crate::scene::Scene::from_json(scene_json).map_err(js_error)?;
    robot_hands::mesh_object(file, bytes, &scene).map(|v| v.to_string()).map_err(js_error)
}

/// Starts the files opened with the robot description `text` named `source` (what
/// `opened_hand_scene` is given), which is at `base_dir` among their paths (a folder's
/// relative paths; `""` for files opened by name): its collision meshes and MJCF includes,
/// added by [`add_hand_file`] before the scene is loaded, are found by every parse of a
/// scene that carries that description (`robot::opened`).
#[wasm_bindgen]
pub fn open_hand_files(source: &str, text: &str, base_dir: &str) {
    crate::robot::opened::open(source, text, base_dir);
}

/// Adds a file opened with the description [`open_hand_files`] started, by its path among
/// the opened files (or its name). A file over the mesh size limit, or beyond the bytes
/// the page keeps of opened files, is refused, naming it.
#[wasm_bindgen]
pub fn add_hand_file(path: &str, bytes: &[u8]) -> Result<(), JsError> {
    if bytes.len() > crate::limits::MAX_MESH_BYTES {
        return Err(JsError::new(&format!(
            "{path} is {} bytes, at most {} allowed",
            bytes.len(),
            crate::limits::MAX_MESH_BYTES
        )));
    }
    crate::robot::opened::add(path, bytes).map_err(|e| JsError::new(&e))
}

/// The size limits of what the page fetches or opens for a robot hand, as JSON
/// `{"description_bytes", "mesh_bytes"}` (`limits`; `robot-hands.md`, "Limits").
#[wasm_bindgen]
pub fn robot_limits() -> String {
    #[derive(serde::Serialize)]
    struct RobotLimits {
        description_bytes: usize,
        mesh_bytes: usize,
    }
    let limits = RobotLimits {
        description_bytes: crate::limits::MAX_DESCRIPTION_BYTES,
        mesh_bytes: crate::limits::MAX_MESH_BYTES,
    };
    serde_json::to_string(&limits).unwrap_or_default()
}
