//! [`Session`]: the page's engine handle, a thin wrapper of the interaction core
//! ([`crate::interaction::Session`]): it converts the page's arguments, forwards, and
//! turns errors into `JsError` and typed views into the JSON text the page reads. The
//! [`super::Viewer`] draws straight from a session (through `Deref` to the core), so
//! nothing is analysed twice.

use std::ops::Deref;

use wasm_bindgen::prelude::*;

use super::js_error;
use crate::interaction::sweep::{self, Spectra, SweepTarget};
use crate::interaction::{self, CloseHand, ObjectEdit};

/// The page's engine handle (see the module docs).
#[wasm_bindgen]
pub struct Session {
    core: interaction::Session,
}

impl Deref for Session {
    type Target = interaction::Session;
    fn deref(&self) -> &interaction::Session {
        &self.core
    }
}

/// A typed result as a JavaScript value (`null` for `None`, plain objects for maps).
fn js_value<T: serde::Serialize>(v: &T) -> Result<JsValue, JsError> {
    serde::Serialize::serialize(v, &serde_wasm_bindgen::Serializer::json_compatible())
        .map_err(|e| JsError::new(&e.to_string()))
}

/// A typed view as JSON text.
fn json_text<T: serde::Serialize>(v: &T) -> String {
    serde_json::to_string(v).unwrap_or_default()
}

#[wasm_bindgen]
impl Session {
    /// Opens a scene (JSON text): parses and analyses it. Errors name the field.
    #[wasm_bindgen(constructor)]
    pub fn new(scene_json: &str) -> Result<Session, JsError> {
        interaction::Session::from_json(scene_json).map(|core| Session { core }).map_err(js_error)
    }

    /// Replaces the scene (JSON text). On an error the session keeps its scene.
    pub fn load(&mut self, scene_json: &str) -> Result<(), JsError> {
        self.core.load_json(scene_json).map_err(js_error)
    }

    /// The scene in canonical form (JSON text).
    pub fn scene_json(&self) -> String {
        self.core.scene.to_json()
    }

    /// The analysis report, as `syngrasp analyze` prints it (JSON text; serialised once
    /// per change, on demand).
    pub fn report_json(&mut self) -> String {
        self.core.report_json().to_string()
    }

    /// How many analyses this session has run (one per successful edit).
    pub fn analysis_count(&self) -> u32 {
        self.core.analysis_count()
    }

    /// The controls' state as JSON (`interaction::SessionState`).
    pub fn state_json(&self) -> String {
        json_text(&self.core.state())
    }

    /// The sliders' ranges `{joints: [[min, max, step]] (nq, in q order), synergies: [...]
    /// (nz, none for identity)}` (`interaction::sliders::sliders_of`).
    pub fn slider_ranges(&self) -> Result<JsValue, JsError> {
        super::boundary::to_js(&self.core.sliders().map_err(js_error)?)
    }

    /// The numbers the analysis panel shows, as JSON (`interaction::Summary`).
    pub fn summary_json(&self) -> String {
        json_text(&self.core.summary())
    }

    /// Sets joint `i` to `value` (rad) and analyses.
    pub fn set_joint(&mut self, i: usize, value: f64) -> Result<(), JsError> {
        self.core.set_joint(i, value).map_err(js_error)
    }

    /// Sets the whole posture (JSON array of nq numbers) and analyses.
    pub fn set_q(&mut self, q_json: &str) -> Result<(), JsError> {
        self.core.set_q_json(q_json).map_err(js_error)
    }

    /// Sets synergy activation `k` to `value` (`q = reference + S z`) and analyses.
    pub fn set_synergy(&mut self, k: usize, value: f64) -> Result<(), JsError> {
        self.core.set_synergy(k, value).map_err(js_error)
    }

    /// Sets every synergy activation (JSON array of nz numbers) and analyses once.
    pub fn set_z(&mut self, z_json: &str) -> Result<(), JsError> {
        self.core.set_z_json(z_json).map_err(js_error)
    }

    /// Anchors the synergy sliders as another session's state has them: JSON
    /// `{"reference": [nq], "z": [nz]}` (the `synergies` of [`Session::state_json`]); the
    /// posture stays. A worker's copy of the page's session sweeps the same sliders.
    pub fn anchor_synergies(&mut self, synergies_json: &str) -> Result<(), JsError> {
        self.core.anchor_synergies_json(synergies_json).map_err(js_error)
    }

    /// Chooses the synergies: `"identity"` or `"santello"` (paradigmatic hand).
    pub fn set_synergies(&mut self, kind: &str) -> Result<(), JsError> {
        self.core.set_synergies(kind).map_err(js_error)
    }

    /// Sets the wrist pose from a position and angles `[x, y, z]` in degrees.
    pub fn set_pose(&mut self, px: f64, py: f64, pz: f64, rx: f64, ry: f64, rz: f64) -> Result<(), JsError> {
        self.core.set_pose([px, py, pz], [rx, ry, rz]).map_err(js_error)
    }

    /// Sets the object from JSON `{"shape", "center", "size", "euler_deg"}`
    /// (`interaction::ObjectEdit`).
    pub fn set_object(&mut self, object_json: &str) -> Result<(), JsError> {
        let edit = ObjectEdit::from_json(object_json).map_err(js_error)?;
        self.core.set_object(&edit).map_err(js_error)
    }

    /// Sets the object from the scene format's `object` (JSON text; a mesh object as
    /// `mesh_object` gives it) and analyses. Errors name the field.
    pub fn set_object_json(&mut self, object_json: &str) -> Result<(), JsError> {
        self.core.set_object_json(object_json).map_err(js_error)
    }

    /// Appends a contact (JSON of the scene format) and analyses.
    pub fn add_contact(&mut self, contact_json: &str) -> Result<(), JsError> {
        self.core.add_contact_json(contact_json).map_err(js_error)
    }

    /// Replaces contact `i` (JSON of the scene format) and analyses.
    pub fn set_contact(&mut self, i: usize, contact_json: &str) -> Result<(), JsError> {
        self.core.set_contact_json(i, contact_json).map_err(js_error)
    }

    /// Removes contact `i` and analyses.
    pub fn remove_contact(&mut self, i: usize) -> Result<(), JsError> {
        self.core.remove_contact(i).map_err(js_error)
    }

    /// Removes every contact and analyses.
    pub fn clear_contacts(&mut self) -> Result<(), JsError> {
        self.core.clear_contacts().map_err(js_error)
    }

    /// Whether every analysis also finds the L-infinity epsilon exactly.
    pub fn exact_linf(&self) -> bool {
        self.core.exact_linf()
    }

    /// Turns the exact L-infinity epsilon on or off (the report's
    /// `wrench_space.epsilon_linf_exact`, as `syngrasp analyze --exact-linf`); a change
    /// analyses again.
    pub fn set_exact_linf(&mut self, on: bool) -> Result<(), JsError> {
        self.core.set_exact_linf(on).map_err(js_error)
    }

    /// Sets friction (`mu`) and the force bounds of the best internal forces.
    pub fn set_friction(&mut self, mu: f64, fmin: f64, fmax: f64) -> Result<(), JsError> {
        self.core.set_friction(mu, fmin, fmax).map_err(js_error)
    }

    /// The scene's `stiffness` as JSON text, as the scene format gives it.
    pub fn stiffness_json(&self) -> String {
        self.core.stiffness_json()
    }

    /// Sets the stiffness from JSON text in the scene format's `stiffness` form.
    pub fn set_stiffness_json(&mut self, text: &str) -> Result<(), JsError> {
        self.core.set_stiffness_json(text).map_err(js_error)
    }

    /// Sets the three stiffnesses as scalars (`k I`): contact, joint, synergy.
    pub fn set_stiffness(&mut self, contact: f64, joint: f64, synergy: f64) -> Result<(), JsError> {
        self.core.set_stiffness(contact, joint, synergy).map_err(js_error)
    }

    /// Closes the hand on the solid object: `mode` `"joints"`, `"synergy"` or
    /// `"synergy-"`. Returns `{"sweeps", "stop", "contacts", "fingers_in_contact",
    /// "blocked_inside"}` as JSON (`interaction::CloseSummary`).
    pub fn close_hand(&mut self, mode: &str) -> Result<String, JsError> {
        let mode = CloseHand::parse(mode).map_err(js_error)?;
        self.core.close_hand(mode).map(|c| json_text(&c)).map_err(js_error)
    }

    /// Opens the hand: the planner's initial posture of this hand and no contacts.
    pub fn open_hand(&mut self) -> Result<(), JsError> {
        self.core.open_hand().map_err(js_error)
    }

    /// Values `start..start + count` of the sweep of `target` (`"synergy"` or `"joint"`)
    /// number `index` over `n` values of its slider's range (`interaction::sweep::sweep_part`)
    /// as `{values, quality: {mev, gii, msvg, dtsc, uot}, epsilon_l1, force_closure,
    /// current}` (arrays of `count` entries, `null` for an undefined index). Errors name
    /// the field (`n`, `synergy[k]`, `joint[i]`, `start`, `target`).
    pub fn sweep(&self, target: &str, index: usize, n: usize, start: usize, count: usize) -> Result<JsValue, JsError> {
        let target = SweepTarget::parse(target, index).map_err(js_error)?;
        let part = sweep::sweep_part(&self.core, target, n, start..start.saturating_add(count)).map_err(js_error)?;
        js_value(&part)
    }

    /// The singular values (descending) of the report's `G` and `J`, as `{G: [...], J: [...]}`.
    pub fn spectra(&self) -> Result<JsValue, JsError> {
        js_value(&Spectra::of(&self.core.report))
    }
}
