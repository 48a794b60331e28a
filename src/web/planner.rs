//! [`PlannerRun`]: the grasp planner ([`crate::synthesis::Planner`]) as a handle the
//! page steps in chunks of a few milliseconds, so that it can show progress, stay
//! responsive and stop.

use serde_json::Value;
use wasm_bindgen::prelude::*;

use super::js_error;
use crate::analysis::quality::QualityIndex;
use crate::synthesis::{Planner, PlannerOptions};
use crate::Scene;

/// A planner run over the hand and the solid object of a scene.
#[wasm_bindgen]
pub struct PlannerRun {
    planner: Planner,
}

#[wasm_bindgen]
impl PlannerRun {
    /// Sets up a run: `scene_json` (its hand, posture, friction and solid object),
    /// `options_json` `{"pregrasps": N, "quality": "gii"|"mev"|"msvg"|"dtsc"|"uot",
    /// "seed": S}` (each optional; defaults 10, gii, 1). Errors name the field (e.g. the
    /// object must be a solid).
    #[wasm_bindgen(constructor)]
    pub fn new(scene_json: &str, options_json: &str) -> Result<PlannerRun, JsError> {
        let scene = Scene::from_json(scene_json).map_err(js_error)?;
        let o: Value = crate::json::parse_text(options_json).map_err(|e| JsError::new(&format!("options: {e}")))?;
        let mut opts = PlannerOptions::default();
        if let Some(n) = o.get("pregrasps").filter(|v| !v.is_null()) {
            opts.pregrasps = crate::json::uint(n, "pregrasps").map_err(js_error)?;
        }
        if let Some(q) = o.get("quality").filter(|v| !v.is_null()) {
            let name = crate::json::string(q, "quality").map_err(js_error)?;
            opts.quality = QualityIndex::parse(name).ok_or_else(|| {
                JsError::new(&format!("quality: unknown index '{name}' (expected mev, gii, msvg, dtsc or uot)"))
            })?;
        }
        if let Some(s) = o.get("seed").filter(|v| !v.is_null()) {
            opts.seed = crate::json::uint(s, "seed").map_err(js_error)? as u64;
        }
        Ok(PlannerRun { planner: Planner::new(&scene, opts).map_err(js_error)? })
    }

    /// Evaluates pregrasps for about `budget_ms` milliseconds (at least one, unless all
    /// are done). Returns `{"done", "total"}` as JSON.
    pub fn step(&mut self, budget_ms: f64) -> Result<String, JsError> {
        let t0 = js_sys::Date::now();
        while !self.planner.is_done() {
            self.planner.step().map_err(js_error)?;
            if js_sys::Date::now() - t0 >= budget_ms {
                break;
            }
        }
        let (done, total) = self.planner.progress();
        Ok(serde_json::to_string(&Progress { done, total }).unwrap_or_default())
    }

    /// Whether every pregrasp has been evaluated.
    pub fn is_done(&self) -> bool {
        self.planner.is_done()
    }

    /// The candidates so far, ranked, with the settings used (`Plan::to_json`).
    pub fn result_json(&self) -> String {
        self.planner.result().to_json().to_string()
    }

    /// The scene (JSON text) of the candidate of pregrasp number `pregrasp`.
    pub fn candidate_scene(&self, pregrasp: usize) -> Result<String, JsError> {
        let c = self
            .planner
            .candidates()
            .iter()
            .find(|c| c.pregrasp == pregrasp)
            .ok_or_else(|| JsError::new(&format!("pregrasp {pregrasp} has not been evaluated")))?;
        Ok(self.planner.candidate_scene(c).to_json())
    }
}

/// The planner's progress, as [`PlannerRun::step`] returns it.
#[derive(serde::Serialize)]
struct Progress {
    done: usize,
    total: usize,
}
