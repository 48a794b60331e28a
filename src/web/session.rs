//! [`Session`]: the page's engine handle. It holds the current scene and its one
//! analysis ([`crate::Report`]), applies edits (a joint, a synergy, the wrist, the object,
//! the contacts, closing the hand), analyses once per edit, and hands out small JSON
//! views for the panels; the full report is serialised only when asked for. The
//! [`super::Viewer`] draws straight from a session, so nothing is analysed twice.

use serde_json::{json, Value};
use wasm_bindgen::prelude::*;

use super::js_error;
use crate::analysis::Options;
use crate::json::{num, vec3_to_json, vec_to_json};
use crate::math::{homogeneous, rotation, translation, Mat, Real, Vec3};
use crate::scene::{ContactPlace, ObjectSpec, Scene, Shape, SynergySpec};
use crate::synthesis::{close_scene, CloseMode, CloseOptions};
use crate::viz::{self, AnalysisDrawing, EllipsoidAxes};
use crate::Report;

/// Largest joint motion (rad) of one synergy slider's default range.
const SYNERGY_SLIDER_REACH: Real = 1.5;

/// The synergy sliders' state: `q = reference + S z`.
#[derive(Debug, Clone)]
pub(crate) struct SynergyState {
    /// `"identity"`, `"santello"` or `"matrix"`.
    pub kind: &'static str,
    pub s: Mat,
    /// The posture at `z = 0` (Santello's mean posture for `"santello"`; otherwise the
    /// posture when the synergies were last anchored: at load and after a joint edit).
    pub reference: Vec<Real>,
    pub z: Vec<Real>,
    /// `S^+` for `"santello"` (the posture's least-squares activations).
    pinv: Option<Mat>,
}

impl SynergyState {
    fn of(scene: &Scene, report: &Report) -> SynergyState {
        let g = &report.grasp;
        let kind = match scene.synergies {
            SynergySpec::Identity => "identity",
            SynergySpec::Santello => "santello",
            SynergySpec::Matrix(_) => "matrix",
        };
        let mut st =
            SynergyState { kind, s: g.s.clone(), reference: g.q_ref.clone(), z: vec![0.0; g.nz()], pinv: None };
        if kind == "santello" {
            st.pinv = crate::math::pinv(&g.s, 1e-10);
        }
        st.follow(&g.kin.q);
        st
    }

    /// After the posture changed by other means than the synergy sliders: Santello's
    /// activations become the least-squares fit `S^+ (q - qm)`; other synergies are
    /// re-anchored at `q` (`z = 0`), as `SGdefineSynergies(hand, S, hand.q)`.
    fn follow(&mut self, q: &[Real]) {
        match &self.pinv {
            Some(p) => {
                let d = crate::math::Vector::from_iterator(q.len(), q.iter().zip(&self.reference).map(|(a, b)| a - b));
                self.z = (p * d).iter().copied().collect();
            }
            None => {
                self.reference = q.to_vec();
                self.z = vec![0.0; self.s.ncols()];
            }
        }
    }

    /// `|q - (reference + S z)|`: how far the posture is off the synergy subspace.
    fn residual(&self, q: &[Real]) -> Real {
        let z = crate::math::Vector::from_column_slice(&self.z);
        let sz = &self.s * z;
        q.iter().zip(&self.reference).zip(sz.iter()).map(|((q, r), s)| (q - r - s).powi(2)).sum::<Real>().sqrt()
    }

    /// Slider range of each activation: `±1.5 rad / max_i |S_ik|`, widened to hold `z`.
    fn ranges(&self) -> Vec<[Real; 2]> {
        (0..self.s.ncols())
            .map(|k| {
                let m = self.s.column(k).amax();
                let r = if m > 0.0 { SYNERGY_SLIDER_REACH / m } else { 1.0 };
                let z = self.z.get(k).copied().unwrap_or(0.0);
                [(-r).min(z), r.max(z)]
            })
            .collect()
    }
}

/// Drawing inputs and wrench-space numbers derived once per analysis.
#[derive(Debug, Clone, Default)]
pub(crate) struct Derived {
    pub drawing: AnalysisDrawing,
    pub wrench: Value,
}

fn matrix_of(v: &Value) -> Option<Mat> {
    let rows = v.as_array()?;
    let nr = rows.len();
    let nc = rows.first()?.as_array()?.len();
    let mut m = Mat::zeros(nr, nc);
    for (i, r) in rows.iter().enumerate() {
        let r = r.as_array()?;
        if r.len() != nc {
            return None;
        }
        for (j, x) in r.iter().enumerate() {
            m[(i, j)] = x.as_f64()?;
        }
    }
    Some(m)
}

fn numbers_of(v: &Value) -> Option<Vec<Real>> {
    v.as_array()?.iter().map(|x| x.as_f64()).collect()
}

/// The ellipsoid of a manipulability entry of the report (`task` = `ueig` or `weig`),
/// skipping the columns whose ratio is infinite (`null` in `values`).
fn manipulability_ellipsoid(m: &Value, task: &str) -> Option<EllipsoidAxes> {
    let t = matrix_of(&m[task])?;
    let keep: Vec<bool> = m["values"].as_array()?.iter().map(|v| v.as_f64().is_some_and(f64::is_finite)).collect();
    viz::ellipsoid_axes(&t, &keep)
}

fn derive(scene: &Scene, report: &Report) -> Derived {
    let r = &report.value;
    let drawing = AnalysisDrawing {
        lambda: numbers_of(&r["contact_forces"]["lambda"]),
        mu: Some(scene.friction.mu),
        kinematic: manipulability_ellipsoid(&r["kinematic_manipulability"], "ueig"),
        force: manipulability_ellipsoid(&r["force_manipulability"], "weig"),
        ghost_q: None,
    };
    let ws = &r["wrench_space"];
    let wrench = if ws.is_object() {
        json!({
            "available": true, "force_closure": ws["force_closure"], "epsilon": ws["epsilon_l1"],
            "epsilon_linf": ws["epsilon_linf"], "mu": ws["mu"], "torque_scale": ws["torque_scale"],
            "cone_edges": ws["cone_edges"], "stale": false,
        })
    } else {
        let reason = r["warnings"]["wrench_space"][0].as_str().unwrap_or("not in the report").to_string();
        json!({ "available": false, "reason": reason })
    };
    Derived { drawing, wrench }
}

/// The page's engine handle (see the module docs).
#[wasm_bindgen]
pub struct Session {
    pub(crate) scene: Scene,
    pub(crate) report: Report,
    report_json: Option<String>,
    pub(crate) synergies: SynergyState,
    pub(crate) derived: Derived,
    analyses: u32,
    /// While a slider is dragged: analyses skip the wrench-space hull (a few ms).
    interactive: bool,
    /// The last analysis skipped the wrench space (its numbers are from before).
    partial: bool,
}

impl Session {
    /// Analyses `scene`; on success it becomes the session's scene.
    fn apply(&mut self, scene: Scene) -> Result<(), JsError> {
        let opts = Options { wrench_space: !self.interactive, ..Options::default() };
        let report = crate::report::analyze_with(&scene, &opts).map_err(js_error)?;
        self.analyses += 1;
        let mut derived = derive(&scene, &report);
        if self.interactive {
            // Keep the last wrench-space numbers, marked as from before the drag.
            let mut w = self.derived.wrench.clone();
            if w["available"] == json!(true) {
                w["stale"] = json!(true);
            }
            derived.wrench = w;
        }
        self.derived = derived;
        self.partial = self.interactive;
        self.scene = scene;
        self.report = report;
        self.report_json = None;
        Ok(())
    }

    /// [`Session::apply`] for an edit that keeps the synergies: the activations follow.
    fn apply_posture(&mut self, scene: Scene) -> Result<(), JsError> {
        self.apply(scene)?;
        let q = self.report.grasp.kin.q.clone();
        self.synergies.follow(&q);
        Ok(())
    }

    /// [`Session::apply`] for an edit that changes the synergies or the hand.
    fn apply_structure(&mut self, scene: Scene) -> Result<(), JsError> {
        self.apply(scene)?;
        self.synergies = SynergyState::of(&self.scene, &self.report);
        Ok(())
    }

    /// The scene with one part of its JSON replaced, re-parsed (so every check of the
    /// format applies and errors name the field).
    fn edited(&self, key: &str, value: Value) -> Result<Scene, JsError> {
        let mut v = self.scene.to_value();
        v[key] = value;
        Scene::from_value(&v).map_err(js_error)
    }

    fn current_q(&self) -> Vec<Real> {
        self.report.grasp.kin.q.clone()
    }

    /// The ghost hand of the synergy preview: the reference posture when it differs.
    pub(crate) fn drawing(&self) -> AnalysisDrawing {
        let mut d = self.derived.drawing.clone();
        if self.synergies.kind != "identity" {
            d.ghost_q = Some(self.synergies.reference.clone());
        }
        d
    }

    fn opened(scene: Scene) -> Result<Session, JsError> {
        let report = crate::analyze(&scene).map_err(js_error)?;
        let derived = derive(&scene, &report);
        let synergies = SynergyState::of(&scene, &report);
        Ok(Session {
            scene,
            report,
            report_json: None,
            synergies,
            derived,
            analyses: 1,
            interactive: false,
            partial: false,
        })
    }
}

fn object_state(o: &ObjectSpec) -> Value {
    match o {
        ObjectSpec::Through { center, normals } => json!({
            "shape": "none",
            "center": center.as_ref().map(vec3_to_json).unwrap_or(Value::Null),
            "normals_given": normals.is_some(),
        }),
        ObjectSpec::Solid(s) => {
            let size: Vec<Real> = match s.shape {
                Shape::Sphere => vec![s.size[0]],
                Shape::Cube => {
                    if s.size.len() == 3 {
                        s.size.clone()
                    } else {
                        vec![s.size[0]; 3]
                    }
                }
                Shape::Cylinder => {
                    let e = s.half_extents();
                    vec![e.x, 2.0 * e.z]
                }
                // The mesh's scale.
                Shape::Mesh => vec![s.mesh_scale()],
            };
            json!({
                "shape": s.shape.name(),
                "center": vec3_to_json(&s.center),
                "size": vec_to_json(&size),
                "euler_deg": vec_to_json(&viz::euler_deg_from_rotation(&s.rotation)),
                "radius": num(s.radius()),
            })
        }
    }
}

fn cols(v: &Value) -> Option<usize> {
    let rows = v.as_array()?;
    Some(rows.first().and_then(|r| r.as_array()).map(|r| r.len()).unwrap_or(0))
}

#[wasm_bindgen]
impl Session {
    /// Opens a scene (JSON text): parses and analyses it. Errors name the field.
    #[wasm_bindgen(constructor)]
    pub fn new(scene_json: &str) -> Result<Session, JsError> {
        Session::opened(Scene::from_json(scene_json).map_err(js_error)?)
    }

    /// Replaces the scene (JSON text). On an error the session keeps its scene.
    pub fn load(&mut self, scene_json: &str) -> Result<(), JsError> {
        let scene = Scene::from_json(scene_json).map_err(js_error)?;
        self.interactive = false;
        self.apply_structure(scene)
    }

    /// The scene in canonical form (JSON text).
    pub fn scene_json(&self) -> String {
        self.scene.to_json()
    }

    /// The analysis report, as `syngrasp analyze` prints it (JSON text; serialised once
    /// per change, on demand).
    pub fn report_json(&mut self) -> String {
        self.report_json.get_or_insert_with(|| self.report.to_json()).clone()
    }

    /// How many analyses this session has run (one per successful edit).
    pub fn analysis_count(&self) -> u32 {
        self.analyses
    }

    /// Starts a slider drag: until [`Session::end_interaction`], analyses skip the
    /// wrench-space quality (`Options::wrench_space`; force closure and epsilon keep
    /// their last values, marked stale), so that a frame stays short.
    pub fn begin_interaction(&mut self) {
        self.interactive = true;
    }

    /// Ends a slider drag: when an analysis skipped the wrench space, the current scene
    /// is analysed once more in full (then `report()` equals the CLI's). Returns whether
    /// it analysed.
    pub fn end_interaction(&mut self) -> Result<bool, JsError> {
        self.interactive = false;
        if !self.partial {
            return Ok(false);
        }
        let scene = self.scene.clone();
        self.apply(scene)?;
        Ok(true)
    }

    /// Whether analyses currently skip the wrench space.
    pub fn is_interactive(&self) -> bool {
        self.interactive
    }

    /// The controls' state as JSON: hand (name, fingers with joint names and limits),
    /// posture, synergies (kind, z, ranges, reference, off-subspace residual), wrist pose
    /// (position, angles in degrees), object, contacts, friction and stiffness.
    pub fn state_json(&self) -> String {
        let g = &self.report.grasp;
        let r = &self.report.value;
        let offsets = g.model.joint_offsets();
        let fingers: Vec<Value> = g
            .model
            .fingers
            .iter()
            .zip(&offsets)
            .map(|(f, &o)| {
                json!({
                    "name": f.name, "n_joints": f.n_joints(), "first_joint": o,
                    "limits": (0..f.n_joints()).map(|k| { let (a, b) = g.model.limits.get(o + k).copied().unwrap_or((-3.15, 3.15)); json!([num(a.min(b)), num(a.max(b))]) }).collect::<Vec<_>>(),
                })
            })
            .collect();
        let q = &g.kin.q;
        let contacts: Vec<Value> = self
            .scene
            .contacts
            .iter()
            .map(|c| {
                let (link, alpha, tip) = match c.place {
                    ContactPlace::Tip => {
                        (g.model.fingers.get(c.finger).map(|f| f.n_joints().saturating_sub(1)).unwrap_or(0), 1.0, true)
                    }
                    ContactPlace::Link { link, alpha } => (link, alpha, false),
                };
                json!({ "finger": c.finger, "link": link, "alpha": num(alpha), "tip": tip, "type": c.kind.name() })
            })
            .collect();
        let stiff = |s: &crate::scene::Stiffness| match s {
            crate::scene::Stiffness::Scalar(k) => num(*k),
            crate::scene::Stiffness::Matrix(_) => Value::Null,
        };
        json!({
            "hand": {
                "name": g.model.name, "kind": g.model.kind,
                "builtin": matches!(self.scene.hand, crate::scene::HandSpec::Builtin(_)),
                "model": match &self.scene.hand { crate::scene::HandSpec::Builtin(n) => json!(n), _ => Value::Null },
                "fingers": fingers,
            },
            "nq": g.nq(), "nz": g.nz(), "nc": g.nc(),
            "q": vec_to_json(q),
            "synergies": {
                "kind": self.synergies.kind,
                "z": vec_to_json(&self.synergies.z),
                "ranges": self.synergies.ranges().iter().map(|r| json!([num(r[0]), num(r[1])])).collect::<Vec<_>>(),
                "reference": vec_to_json(&self.synergies.reference),
                "residual": num(self.synergies.residual(q)),
                "santello_available": matches!(&self.scene.hand, crate::scene::HandSpec::Builtin(n) if n == "paradigmatic"),
            },
            "pose": {
                "position": vec3_to_json(&translation(&self.scene.pose)),
                "euler_deg": vec_to_json(&viz::euler_deg_from_rotation(&rotation(&self.scene.pose))),
            },
            "object": object_state(&self.scene.object),
            "object_center": r["object_center"].clone(),
            "contacts": contacts,
            "friction": { "mu": num(self.scene.friction.mu), "fmin": num(self.scene.friction.fmin), "fmax": num(self.scene.friction.fmax) },
            "stiffness": {
                "contact": stiff(&self.scene.stiffness.contact),
                "joint": stiff(&self.scene.stiffness.joint),
                "synergy": stiff(&self.scene.stiffness.synergy),
            },
            "hand_extent": num(viz::hand_extent(g)),
        })
        .to_string()
    }

    /// The numbers the analysis panel shows, as JSON (taken from the report without
    /// rounding, so they equal `report()`'s): sizes, `quality`, `quality_JS`, the
    /// wrench-space `wrench` (force closure, L1 epsilon), `grasp_stiffness`, dimensions
    /// of the internal forces (`E` columns, controllable `nh`) and of the rigid-body
    /// motions, `contact_forces` (friction check, best internal forces), the
    /// manipulability ellipsoids' semi-axes and the warnings.
    pub fn summary_json(&self) -> String {
        let r = &self.report.value;
        let d = &self.derived.drawing;
        let ellipsoid = |e: &Option<EllipsoidAxes>, values: &Value| match e {
            Some(e) => json!({
                "semi_axes": vec_to_json(&e.semi_axes),
                "directions": (0..3).map(|k| vec3_to_json(&e.directions.column(k).into_owned())).collect::<Vec<_>>(),
                "values": values.clone(),
            }),
            None => Value::Null,
        };
        let cf = &r["contact_forces"];
        let forces = if cf.is_null() {
            Value::Null
        } else {
            let lambda = numbers_of(&cf["lambda"]).unwrap_or_default();
            let per_contact: Vec<Value> = (0..self.report.grasp.nc())
                .map(|i| {
                    let f =
                        lambda.get(3 * i..3 * i + 3).map(|s| Vec3::new(s[0], s[1], s[2])).unwrap_or_else(Vec3::zeros);
                    json!({ "force": vec3_to_json(&f), "norm": num(f.norm()), "friction": cf["friction"][i].clone() })
                })
                .collect();
            json!({
                "basis": cf["basis"], "mu": cf["mu"], "fmin": cf["fmin"], "fmax": cf["fmax"], "feasible": cf["feasible"],
                "cost": cf["cost"], "joint_effort": cf["joint_effort"], "contacts": per_contact,
            })
        };
        json!({
            "analyses": self.analyses,
            "nq": r["nq"], "nz": r["nz"], "nc": r["nc"], "nl": r["nl"],
            "quality": r["quality"], "quality_JS": r["quality_JS"],
            "wrench": self.derived.wrench,
            "grasp_stiffness": r["grasp_stiffness"],
            "internal_forces": cols(&r["internal_forces"]),
            "controllable_internal_forces": r["controllable_internal_forces"]["nh"],
            "rigid_body_motions": cols(&r["rigid_body_motions"]["Urb"]),
            "contact_forces": forces,
            "kinematic_ellipsoid": ellipsoid(&d.kinematic, &r["kinematic_manipulability"]["values"]),
            "force_ellipsoid": ellipsoid(&d.force, &r["force_manipulability"]["values"]),
            "object_center": r["object_center"],
            "warnings": r["warnings"],
        })
        .to_string()
    }

    /// Sets joint `i` to `value` (rad) and analyses.
    pub fn set_joint(&mut self, i: usize, value: f64) -> Result<(), JsError> {
        let mut q = self.current_q();
        if i >= q.len() {
            return Err(JsError::new(&format!("q[{i}]: the hand has {} joints", q.len())));
        }
        q[i] = value;
        self.set_q_vec(q)
    }

    /// Sets the whole posture (JSON array of nq numbers) and analyses.
    pub fn set_q(&mut self, q_json: &str) -> Result<(), JsError> {
        let v: Value = crate::json::parse_text(q_json).map_err(|e| JsError::new(&format!("q: {e}")))?;
        let q = crate::json::numbers(&v, "q", crate::limits::MAX_JOINTS).map_err(js_error)?;
        self.set_q_vec(q)
    }

    fn set_q_vec(&mut self, q: Vec<Real>) -> Result<(), JsError> {
        let mut scene = self.scene.clone();
        scene.q = Some(q);
        self.apply_posture(scene)
    }

    /// Sets synergy activation `k` to `value` (`q = reference + S z`) and analyses.
    pub fn set_synergy(&mut self, k: usize, value: f64) -> Result<(), JsError> {
        let mut z = self.synergies.z.clone();
        if k >= z.len() {
            return Err(JsError::new(&format!("z[{k}]: the hand has {} synergies", z.len())));
        }
        z[k] = value;
        self.apply_z(z)
    }

    /// Moves the hand to synergy activations `z` (`q = reference + S z`), analyses, and
    /// keeps `z` when that succeeded.
    fn apply_z(&mut self, z: Vec<Real>) -> Result<(), JsError> {
        let q = crate::synergies::activate(&self.synergies.reference, &self.synergies.s, &z, "z").map_err(js_error)?;
        let mut scene = self.scene.clone();
        scene.q = Some(q);
        self.apply(scene)?;
        self.synergies.z = z;
        Ok(())
    }

    /// Sets every synergy activation (JSON array of nz numbers) and analyses once.
    pub fn set_z(&mut self, z_json: &str) -> Result<(), JsError> {
        let v: Value = crate::json::parse_text(z_json).map_err(|e| JsError::new(&format!("z: {e}")))?;
        let z = crate::json::numbers(&v, "z", crate::limits::MAX_SYNERGIES).map_err(js_error)?;
        self.apply_z(z)
    }

    /// Chooses the synergies: `"identity"` (fully actuated) or `"santello"` (paradigmatic
    /// hand); the posture is kept.
    pub fn set_synergies(&mut self, kind: &str) -> Result<(), JsError> {
        let q = self.current_q();
        let scene = self.edited("synergies", json!(kind))?;
        let mut scene = scene;
        scene.q = Some(q);
        self.apply_structure(scene)
    }

    /// Sets the wrist pose from a position and angles `[x, y, z]` in degrees
    /// (`Rz Ry Rx`, see [`viz::rotation_from_euler_deg`]).
    pub fn set_pose(&mut self, px: f64, py: f64, pz: f64, rx: f64, ry: f64, rz: f64) -> Result<(), JsError> {
        let all = [px, py, pz, rx, ry, rz];
        if let Some(i) = all.iter().position(|x| !x.is_finite()) {
            return Err(JsError::new(&format!("pose: value {i} is not a finite number")));
        }
        let t = homogeneous(&viz::rotation_from_euler_deg([rx, ry, rz]), &Vec3::new(px, py, pz));
        let scene = self.edited("pose", crate::json::mat4_to_json(&t))?;
        self.apply(scene)
    }

    /// Sets the object from JSON `{"shape": "none"|"sphere"|"cube"|"cylinder", "center":
    /// [x, y, z], "size": [...], "euler_deg": [x, y, z]}` (size: sphere `[r]`, cube
    /// `[a, b, c]`, cylinder `[r, h]`). `"none"` is the object through the contacts
    /// (centre at their centroid, normals toward it).
    pub fn set_object(&mut self, object_json: &str) -> Result<(), JsError> {
        let v: Value = crate::json::parse_text(object_json).map_err(|e| JsError::new(&format!("object: {e}")))?;
        let shape = v["shape"].as_str().unwrap_or("none");
        let object = if shape == "none" {
            json!({ "center": null, "normals": null })
        } else {
            let euler = crate::json::numbers_n(&v["euler_deg"], "object.euler_deg", 3).unwrap_or_else(|_| vec![0.0; 3]);
            let r = viz::rotation_from_euler_deg([euler[0], euler[1], euler[2]]);
            let rows: Vec<Value> = (0..3).map(|i| json!([r[(i, 0)], r[(i, 1)], r[(i, 2)]])).collect();
            json!({ "shape": shape, "center": v["center"], "size": v["size"], "rotation": rows })
        };
        let scene = self.edited("object", object)?;
        self.apply(scene)
    }

    /// Appends a contact (JSON of the scene format: `{"finger", "link", "alpha", "type"}`
    /// or `{"finger", "tip": true, "type"}`) and analyses.
    pub fn add_contact(&mut self, contact_json: &str) -> Result<(), JsError> {
        let c: Value = crate::json::parse_text(contact_json).map_err(|e| JsError::new(&format!("contact: {e}")))?;
        let mut list = self.scene.to_value()["contacts"].as_array().cloned().unwrap_or_default();
        list.push(c);
        let scene = self.edited("contacts", Value::Array(list))?;
        self.apply(scene)
    }

    /// Replaces contact `i` (JSON as [`Session::add_contact`]) and analyses.
    pub fn set_contact(&mut self, i: usize, contact_json: &str) -> Result<(), JsError> {
        let c: Value = crate::json::parse_text(contact_json).map_err(|e| JsError::new(&format!("contact: {e}")))?;
        let mut list = self.scene.to_value()["contacts"].as_array().cloned().unwrap_or_default();
        let slot = list.get_mut(i).ok_or_else(|| JsError::new(&format!("contacts[{i}]: there is no such contact")))?;
        *slot = c;
        let scene = self.edited("contacts", Value::Array(list))?;
        self.apply(scene)
    }

    /// Removes contact `i` and analyses.
    pub fn remove_contact(&mut self, i: usize) -> Result<(), JsError> {
        if i >= self.scene.contacts.len() {
            return Err(JsError::new(&format!("contacts[{i}]: there is no such contact")));
        }
        let mut scene = self.scene.clone();
        scene.contacts.remove(i);
        if let ObjectSpec::Through { normals: Some(_), center } = &scene.object {
            // Explicit normals are one per contact: fall back to the default normals.
            scene.object = ObjectSpec::Through { center: *center, normals: None };
        }
        self.apply(scene)
    }

    /// Removes every contact and analyses.
    pub fn clear_contacts(&mut self) -> Result<(), JsError> {
        let scene = self.edited("contacts", json!([]))?;
        let mut scene = scene;
        if let ObjectSpec::Through { center, .. } = &scene.object {
            scene.object = ObjectSpec::Through { center: *center, normals: None };
        }
        self.apply(scene)
    }

    /// Sets friction (`mu`) and the force bounds of the best internal forces.
    pub fn set_friction(&mut self, mu: f64, fmin: f64, fmax: f64) -> Result<(), JsError> {
        let scene = self.edited("friction", json!({ "mu": mu, "fmin": fmin, "fmax": fmax }))?;
        self.apply(scene)
    }

    /// The scene's `stiffness` as JSON text, as the scene format gives it (each of
    /// `contact`, `joint`, `synergy` a scalar or a full matrix).
    pub fn stiffness_json(&self) -> String {
        self.scene.to_value()["stiffness"].to_string()
    }

    /// Sets the stiffness from JSON text in the scene format's `stiffness` form (scalars or
    /// full matrices, e.g. `{"contact": 1000, "joint": [[...], ...], "synergy": 1}`); the
    /// error names what is wrong (`stiffness.joint: ...`), and the scene is kept.
    pub fn set_stiffness_json(&mut self, text: &str) -> Result<(), JsError> {
        // The project's strict parser, as every other JSON input (it refuses repeated keys).
        let v: Value =
            crate::json::parse_text(text).map_err(|e| JsError::new(&format!("stiffness: not JSON ({e})")))?;
        if !v.is_object() {
            return Err(JsError::new("stiffness: expected an object with contact, joint and synergy"));
        }
        let scene = self.edited("stiffness", v)?;
        self.apply(scene)
    }

    /// Sets the three stiffnesses as scalars (`k I`): contact, joint, synergy.
    pub fn set_stiffness(&mut self, contact: f64, joint: f64, synergy: f64) -> Result<(), JsError> {
        let scene = self.edited("stiffness", json!({ "contact": contact, "joint": joint, "synergy": synergy }))?;
        self.apply(scene)
    }

    /// Closes the hand on the solid object from the current pose and posture (contact
    /// detection replaces the contacts): `mode` `"joints"` (joint by joint, the
    /// toolbox's) or `"synergy"` (along the first synergy, `dz = +0.1` per sweep;
    /// `"synergy-"` the other way). Returns `{"sweeps", "stop", "contacts",
    /// "fingers_in_contact", "blocked_inside"}` as JSON.
    pub fn close_hand(&mut self, mode: &str) -> Result<String, JsError> {
        let opts = CloseOptions::default();
        let close_mode = match mode {
            "joints" => CloseMode::Joints,
            "synergy" | "synergy-" => {
                let mut dz = vec![0.0; self.synergies.s.ncols()];
                if let Some(first) = dz.first_mut() {
                    *first = if mode == "synergy" { opts.step } else { -opts.step };
                }
                CloseMode::Synergies(dz)
            }
            other => return Err(JsError::new(&format!("close: unknown mode '{other}' (joints, synergy, synergy-)"))),
        };
        let (scene, closure) = close_scene(&self.scene, &close_mode, &opts).map_err(js_error)?;
        self.apply_posture(scene)?;
        Ok(json!({
            "sweeps": closure.sweeps,
            "stop": format!("{:?}", closure.stop),
            "contacts": closure.contacts.len(),
            "fingers_in_contact": closure.fingers_in_contact(),
            "blocked_inside": closure.blocked_inside.len(),
        })
        .to_string())
    }

    /// Opens the hand: the planner's initial posture of this hand (zeros, or the
    /// toolbox's for the paradigmatic hand) and no contacts.
    pub fn open_hand(&mut self) -> Result<(), JsError> {
        let q = crate::synthesis::planner::hand_defaults(&self.report.grasp.model, None).map_err(js_error)?.q_init;
        let mut scene = self.edited("contacts", json!([]))?;
        if let ObjectSpec::Through { center, .. } = &scene.object {
            scene.object = ObjectSpec::Through { center: *center, normals: None };
        }
        scene.q = Some(q);
        self.apply_posture(scene)
    }
}
