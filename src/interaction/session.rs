//! [`Session`]: a scene being edited and its one analysis. Each edit builds the edited
//! scene, analyses it once and, on success, makes it the session's scene (on an error the
//! session keeps what it had). The page's engine handle (`web::Session`) forwards to it.

use super::summary::{self, CloseSummary, Derived, SessionState, Summary};
use super::synergy_sliders::SynergyState;
use crate::error::{Error, Result};
use crate::math::{homogeneous, Real, Vec3};
use crate::scene::{ObjectSpec, Scene};
use crate::synthesis::{close_scene, CloseMode, CloseOptions};
use crate::viz::AnalysisDrawing;
use crate::Report;
use serde::Serialize;
use serde_json::Value;

/// A scene being edited and its analysis (see the module docs).
#[derive(Debug, Clone)]
pub struct Session {
    pub scene: Scene,
    pub report: Report,
    report_json: Option<String>,
    pub synergies: SynergyState,
    pub derived: Derived,
    analyses: u32,
    /// Every analysis also finds the L-infinity epsilon exactly
    /// (`Options::wrench_space_linf_exact`, as `syngrasp analyze --exact-linf`).
    exact_linf: bool,
}

/// How to close the hand ([`Session::close_hand`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CloseHand {
    /// Joint by joint (the toolbox's).
    Joints,
    /// Along the first synergy, `dz = +step` per sweep.
    Synergy,
    /// Along the first synergy the other way.
    SynergyReverse,
}

impl CloseHand {
    /// `"joints"`, `"synergy"` or `"synergy-"`.
    pub fn parse(mode: &str) -> Result<CloseHand> {
        match mode {
            "joints" => Ok(CloseHand::Joints),
            "synergy" => Ok(CloseHand::Synergy),
            "synergy-" => Ok(CloseHand::SynergyReverse),
            other => Err(Error::field("close", format!("unknown mode '{other}' (joints, synergy, synergy-)"))),
        }
    }
}

/// The object of [`Session::set_object`]: `shape` `"none"` (the object through the
/// contacts: centre at their centroid, normals toward it), `"sphere"`, `"cube"` or
/// `"cylinder"`, with the centre and size as JSON values checked by the scene format
/// (size in the page's convention, [`summary::object_size`]) and angles in degrees.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectEdit {
    pub shape: String,
    pub center: Value,
    pub size: Value,
    pub euler_deg: [Real; 3],
}

impl ObjectEdit {
    /// From JSON text `{"shape", "center", "size", "euler_deg"}` (a missing shape is
    /// `"none"`, missing or malformed angles are zero).
    pub fn from_json(text: &str) -> Result<ObjectEdit> {
        let v = parse(text, "object")?;
        let euler = crate::json::numbers_n(&v["euler_deg"], "object.euler_deg", 3).unwrap_or_else(|_| vec![0.0; 3]);
        Ok(ObjectEdit {
            shape: v["shape"].as_str().unwrap_or("none").to_string(),
            center: v["center"].clone(),
            size: v["size"].clone(),
            euler_deg: [euler[0], euler[1], euler[2]],
        })
    }

    /// The scene format's `object`.
    fn to_value(&self) -> Result<Value> {
        #[derive(Serialize)]
        struct Through {
            center: Option<()>,
            normals: Option<()>,
        }
        #[derive(Serialize)]
        struct Solid<'a> {
            shape: &'a str,
            center: &'a Value,
            size: &'a Value,
            rotation: [[Real; 3]; 3],
        }
        if self.shape == "none" {
            return to_value(&Through { center: None, normals: None });
        }
        let r = crate::math::rotation_from_euler_deg(self.euler_deg);
        let rotation = [0, 1, 2].map(|i| [r[(i, 0)], r[(i, 1)], r[(i, 2)]]);
        to_value(&Solid { shape: &self.shape, center: &self.center, size: &self.size, rotation })
    }
}

/// The project's strict JSON parser (repeated keys refused); errors name `what`.
fn parse(text: &str, what: &str) -> Result<Value> {
    crate::json::parse_text(text).map_err(|e| Error::field(what, e.to_string()))
}

fn to_value<T: Serialize>(v: &T) -> Result<Value> {
    serde_json::to_value(v).map_err(|e| Error::parse(e.to_string()))
}

/// An object of three numbers (the scene format's `friction`, scalar `stiffness`).
fn three(keys: [&str; 3], values: [Real; 3]) -> Result<Value> {
    Ok(Value::Object(keys.into_iter().map(String::from).zip(values.map(crate::json::num)).collect()))
}

/// Explicit normals are one per contact: after a change of the contacts the object
/// through them falls back to the default normals.
fn default_normals(scene: &mut Scene) {
    if let ObjectSpec::Through { center, .. } = &scene.object {
        scene.object = ObjectSpec::Through { center: *center, normals: None };
    }
}

impl Session {
    /// Opens a scene: analyses it.
    pub fn open(scene: Scene) -> Result<Session> {
        let report = crate::analyze(&scene)?;
        let derived = Derived::of(&scene, &report);
        let synergies = SynergyState::of(&scene, &report);
        Ok(Session { scene, report, report_json: None, synergies, derived, analyses: 1, exact_linf: false })
    }

    /// Opens a scene given as JSON text (errors name the field).
    pub fn from_json(scene_json: &str) -> Result<Session> {
        Session::open(Scene::from_json(scene_json)?)
    }

    /// Analyses `scene` in full (a slider drag's every frame too: the report is the CLI's);
    /// on success it becomes the session's scene.
    fn apply(&mut self, scene: Scene) -> Result<()> {
        let report = crate::report::analyze_with(&scene, &self.analysis_options())?;
        self.analyses += 1;
        self.derived = Derived::of(&scene, &report);
        self.scene = scene;
        self.report = report;
        self.report_json = None;
        Ok(())
    }

    /// The options of every analysis: the defaults, `syngrasp analyze`'s, but for the
    /// exact L-infinity epsilon when it is on.
    pub fn analysis_options(&self) -> crate::analysis::Options {
        crate::analysis::Options { wrench_space_linf_exact: self.exact_linf, ..Default::default() }
    }

    /// Whether every analysis also finds the L-infinity epsilon exactly.
    pub fn exact_linf(&self) -> bool {
        self.exact_linf
    }

    /// Turns the exact L-infinity epsilon on or off (`wrench_space.epsilon_linf_exact` of
    /// the report): a change analyses the scene again (the report is then
    /// `syngrasp analyze --exact-linf`'s); on an error the session keeps what it had.
    pub fn set_exact_linf(&mut self, on: bool) -> Result<()> {
        if on == self.exact_linf {
            return Ok(());
        }
        self.exact_linf = on;
        let scene = self.scene.clone();
        self.apply(scene).inspect_err(|_| self.exact_linf = !on)
    }

    /// [`Session::apply`] for an edit that keeps the synergies: the activations follow.
    fn apply_posture(&mut self, scene: Scene) -> Result<()> {
        self.apply(scene)?;
        let q = self.report.grasp.kin.q.clone();
        self.synergies.follow(&q);
        Ok(())
    }

    /// [`Session::apply`] for an edit that changes the synergies or the hand.
    fn apply_structure(&mut self, scene: Scene) -> Result<()> {
        self.apply(scene)?;
        self.synergies = SynergyState::of(&self.scene, &self.report);
        Ok(())
    }

    /// The scene with one key of its JSON replaced, re-parsed (so every check of the
    /// format applies and errors name the field).
    fn edited(&self, key: &str, value: Value) -> Result<Scene> {
        let mut v = self.scene.to_value();
        v[key] = value;
        Scene::from_value(&v)
    }

    fn current_q(&self) -> Vec<Real> {
        self.report.grasp.kin.q.clone()
    }

    /// Replaces the scene (the synergy sliders start again).
    pub fn load(&mut self, scene: Scene) -> Result<()> {
        self.apply_structure(scene)
    }

    /// [`Session::load`] of JSON text.
    pub fn load_json(&mut self, scene_json: &str) -> Result<()> {
        let scene = Scene::from_json(scene_json)?;
        self.load(scene)
    }

    /// The report as JSON text (serialised once per change, on demand).
    pub fn report_json(&mut self) -> &str {
        self.report_json.get_or_insert_with(|| self.report.to_json())
    }

    /// How many analyses this session has run (one per successful edit).
    pub fn analysis_count(&self) -> u32 {
        self.analyses
    }

    /// The drawing inputs, with the ghost hand of the synergies' reference posture when
    /// the synergies are not the identity.
    pub fn drawing(&self) -> AnalysisDrawing {
        let mut d = self.derived.drawing.clone();
        if self.synergies.kind != super::SynergyKind::Identity {
            d.ghost_q = Some(self.synergies.reference.clone());
        }
        d
    }

    /// The controls' state.
    pub fn state(&self) -> SessionState {
        summary::state(&self.scene, &self.report, &self.synergies)
    }

    /// The ranges and steps of the joint sliders (in `q` order) and the synergy sliders.
    pub fn sliders(&self) -> Result<super::sliders::Sliders> {
        let g = &self.report.grasp;
        super::sliders::sliders_of(&g.model.limits, &g.kin.q, &self.state().synergies)
    }

    /// The analysis panel's numbers.
    pub fn summary(&self) -> Summary {
        summary::summary(&self.report, &self.derived, self.analyses)
    }

    /// Sets joint `i` to `value` (rad).
    pub fn set_joint(&mut self, i: usize, value: Real) -> Result<()> {
        let mut q = self.current_q();
        let n = q.len();
        let slot = q.get_mut(i).ok_or_else(|| Error::field(format!("q[{i}]"), format!("the hand has {n} joints")))?;
        *slot = value;
        self.set_q(q)
    }

    /// Sets the whole posture (nq).
    pub fn set_q(&mut self, q: Vec<Real>) -> Result<()> {
        let mut scene = self.scene.clone();
        scene.q = Some(q);
        self.apply_posture(scene)
    }

    /// [`Session::set_q`] of a JSON array.
    pub fn set_q_json(&mut self, q_json: &str) -> Result<()> {
        let q = crate::json::numbers(&parse(q_json, "q")?, "q", crate::limits::MAX_JOINTS)?;
        self.set_q(q)
    }

    /// Sets synergy activation `k` (`q = reference + S z`).
    pub fn set_synergy(&mut self, k: usize, value: Real) -> Result<()> {
        let mut z = self.synergies.z.clone();
        let n = z.len();
        let slot =
            z.get_mut(k).ok_or_else(|| Error::field(format!("z[{k}]"), format!("the hand has {n} synergies")))?;
        *slot = value;
        self.set_z(z)
    }

    /// Moves the hand to activations `z` (`q = reference + S z`) and keeps `z` when the
    /// analysis succeeded.
    pub fn set_z(&mut self, z: Vec<Real>) -> Result<()> {
        let q = self.synergies.posture(&z)?;
        let mut scene = self.scene.clone();
        scene.q = Some(q);
        self.apply(scene)?;
        self.synergies.z = z;
        Ok(())
    }

    /// [`Session::set_z`] of a JSON array.
    pub fn set_z_json(&mut self, z_json: &str) -> Result<()> {
        let z = crate::json::numbers(&parse(z_json, "z")?, "z", crate::limits::MAX_SYNERGIES)?;
        self.set_z(z)
    }

    /// Anchors the synergy sliders at `reference` (nq) with activations `z` (nz), as
    /// another session's [`Session::state`] gives them, so that a copy of a session made
    /// from its scene (a worker's) sweeps and moves the same sliders. The posture stays
    /// the scene's; lengths and finiteness are checked (errors name `reference` or `z`).
    pub fn anchor_synergies(&mut self, reference: Vec<Real>, z: Vec<Real>) -> Result<()> {
        let (nq, nz) = (self.synergies.s.nrows(), self.synergies.s.ncols());
        for (name, v, n) in [("reference", &reference, nq), ("z", &z, nz)] {
            if v.len() != n {
                return Err(Error::field(name, format!("expected {n} numbers, got {}", v.len())));
            }
            if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                return Err(Error::field(format!("{name}[{i}]"), "not a finite number"));
            }
        }
        self.synergies.reference = reference;
        self.synergies.z = z;
        Ok(())
    }

    /// [`Session::anchor_synergies`] of `{"reference": [...], "z": [...]}` (the `synergies`
    /// of the state's JSON carries both).
    pub fn anchor_synergies_json(&mut self, text: &str) -> Result<()> {
        let v = parse(text, "synergies")?;
        let reference = crate::json::numbers(&v["reference"], "reference", crate::limits::MAX_JOINTS)?;
        let z = crate::json::numbers(&v["z"], "z", crate::limits::MAX_SYNERGIES)?;
        self.anchor_synergies(reference, z)
    }

    /// Chooses the synergies by the scene format's name (`"identity"`, `"santello"` for
    /// the paradigmatic hand); the posture is kept.
    pub fn set_synergies(&mut self, kind: &str) -> Result<()> {
        let q = self.current_q();
        let mut scene = self.edited("synergies", Value::String(kind.to_string()))?;
        scene.q = Some(q);
        self.apply_structure(scene)
    }

    /// Sets the wrist pose from a position and angles `[x, y, z]` in degrees (`Rz Ry Rx`,
    /// [`crate::math::rotation_from_euler_deg`]).
    pub fn set_pose(&mut self, position: [Real; 3], euler_deg: [Real; 3]) -> Result<()> {
        let all = [position, euler_deg].concat();
        if let Some(i) = all.iter().position(|x| !x.is_finite()) {
            return Err(Error::field("pose", format!("value {i} is not a finite number")));
        }
        let t = homogeneous(&crate::math::rotation_from_euler_deg(euler_deg), &Vec3::from(position));
        let scene = self.edited("pose", crate::json::mat4_to_json(&t))?;
        self.apply(scene)
    }

    /// Sets the object.
    pub fn set_object(&mut self, object: &ObjectEdit) -> Result<()> {
        let scene = self.edited("object", object.to_value()?)?;
        self.apply(scene)
    }

    /// Sets the object from the scene format's `object` (JSON text; a mesh object, as
    /// `robot_hands::mesh_object` gives it). Errors name the field (`object.text`).
    pub fn set_object_json(&mut self, object_json: &str) -> Result<()> {
        let scene = self.edited("object", parse(object_json, "object")?)?;
        self.apply(scene)
    }

    /// The contacts as the scene format writes them.
    fn contact_list(&self) -> Vec<Value> {
        self.scene.to_value()["contacts"].as_array().cloned().unwrap_or_default()
    }

    /// Appends a contact (JSON of the scene format: `{"finger", "link", "alpha", "type"}`
    /// or `{"finger", "tip": true, "type"}`).
    pub fn add_contact_json(&mut self, contact_json: &str) -> Result<()> {
        let c = parse(contact_json, "contact")?;
        let mut list = self.contact_list();
        list.push(c);
        let scene = self.edited("contacts", Value::Array(list))?;
        self.apply(scene)
    }

    /// Replaces contact `i` (JSON as [`Session::add_contact_json`]).
    pub fn set_contact_json(&mut self, i: usize, contact_json: &str) -> Result<()> {
        let c = parse(contact_json, "contact")?;
        let mut list = self.contact_list();
        let slot = list.get_mut(i).ok_or_else(|| Error::field(format!("contacts[{i}]"), "there is no such contact"))?;
        *slot = c;
        let scene = self.edited("contacts", Value::Array(list))?;
        self.apply(scene)
    }

    /// Removes contact `i`.
    pub fn remove_contact(&mut self, i: usize) -> Result<()> {
        if i >= self.scene.contacts.len() {
            return Err(Error::field(format!("contacts[{i}]"), "there is no such contact"));
        }
        let mut scene = self.scene.clone();
        scene.contacts.remove(i);
        if let ObjectSpec::Through { normals: Some(_), .. } = &scene.object {
            default_normals(&mut scene);
        }
        self.apply(scene)
    }

    /// Removes every contact.
    pub fn clear_contacts(&mut self) -> Result<()> {
        let mut scene = self.edited("contacts", Value::Array(vec![]))?;
        default_normals(&mut scene);
        self.apply(scene)
    }

    /// Sets friction (`mu`) and the force bounds of the best internal forces.
    pub fn set_friction(&mut self, mu: Real, fmin: Real, fmax: Real) -> Result<()> {
        let scene = self.edited("friction", three(["mu", "fmin", "fmax"], [mu, fmin, fmax])?)?;
        self.apply(scene)
    }

    /// The scene's `stiffness` as JSON text, as the scene format gives it.
    pub fn stiffness_json(&self) -> String {
        self.scene.to_value()["stiffness"].to_string()
    }

    /// Sets the stiffness from JSON text in the scene format's `stiffness` form (scalars or
    /// full matrices); the error names what is wrong (`stiffness.joint: ...`).
    pub fn set_stiffness_json(&mut self, text: &str) -> Result<()> {
        let v = crate::json::parse_text(text).map_err(|e| Error::field("stiffness", format!("not JSON ({e})")))?;
        if !v.is_object() {
            return Err(Error::field("stiffness", "expected an object with contact, joint and synergy"));
        }
        let scene = self.edited("stiffness", v)?;
        self.apply(scene)
    }

    /// Sets the three stiffnesses as scalars (`k I`): contact, joint, synergy.
    pub fn set_stiffness(&mut self, contact: Real, joint: Real, synergy: Real) -> Result<()> {
        let v = three(["contact", "joint", "synergy"], [contact, joint, synergy])?;
        let scene = self.edited("stiffness", v)?;
        self.apply(scene)
    }

    /// Closes the hand on the solid object from the current pose and posture (contact
    /// detection replaces the contacts); the synergy activations follow.
    pub fn close_hand(&mut self, mode: CloseHand) -> Result<CloseSummary> {
        let opts = CloseOptions::default();
        let close_mode = match mode {
            CloseHand::Joints => CloseMode::Joints,
            CloseHand::Synergy | CloseHand::SynergyReverse => {
                let mut dz = vec![0.0; self.synergies.s.ncols()];
                if let Some(first) = dz.first_mut() {
                    *first = if mode == CloseHand::Synergy { opts.step } else { -opts.step };
                }
                CloseMode::Synergies(dz)
            }
        };
        let (scene, closure) = close_scene(&self.scene, &close_mode, &opts)?;
        self.apply_posture(scene)?;
        Ok(CloseSummary {
            blocked_inside: closure.blocked_inside.len(),
            contacts: closure.contacts.len(),
            fingers_in_contact: closure.fingers_in_contact(),
            stop: format!("{:?}", closure.stop),
            sweeps: closure.sweeps,
        })
    }

    /// Opens the hand: the planner's initial posture of this hand (zeros, or the
    /// toolbox's for the paradigmatic hand) and no contacts.
    pub fn open_hand(&mut self) -> Result<()> {
        let q = crate::synthesis::planner::hand_defaults(&self.report.grasp.model, None)?.q_init;
        let mut scene = self.edited("contacts", Value::Array(vec![]))?;
        default_normals(&mut scene);
        scene.q = Some(q);
        self.apply_posture(scene)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::interaction::summary::ContactState;
    use crate::interaction::{SynergyKind, WrenchPanel};

    fn session() -> Session {
        Session::open(crate::bench::reference_scene().unwrap()).unwrap()
    }

    #[test]
    fn an_edit_analyses_once_and_a_failed_edit_keeps_the_scene() {
        let mut s = session();
        assert_eq!(s.analysis_count(), 1);
        s.set_joint(3, 0.4).unwrap();
        assert_eq!(s.analysis_count(), 2);
        assert_eq!(s.report.kinematics.q[3], 0.4);
        assert_eq!(s.scene.q.as_ref().unwrap()[3], 0.4);
        let before = s.scene.clone();
        let e = s.set_joint(99, 0.1).unwrap_err().to_string();
        assert_eq!(e, "q[99]: the hand has 20 joints");
        let e = s.set_friction(-1.0, 0.0, 10.0).unwrap_err().to_string();
        assert!(e.starts_with("friction.mu"), "{e}");
        let e = s.set_stiffness_json("[1]").unwrap_err().to_string();
        assert!(e.contains("expected an object"), "{e}");
        assert_eq!(s.scene, before);
        assert_eq!(s.analysis_count(), 2);
        // The cached report text follows the edits.
        let text = s.report_json().to_string();
        s.set_friction(0.3, 0.5, 20.0).unwrap();
        assert_ne!(s.report_json(), text);
        let fresh = crate::analyze(&s.scene).unwrap().to_json();
        assert_eq!(s.report_json(), fresh);
    }

    #[test]
    fn synergy_sliders_move_the_hand_and_follow_joint_edits() {
        let mut s = session();
        assert_eq!(s.synergies.kind, SynergyKind::Santello);
        s.set_synergy(0, 0.3).unwrap();
        assert_eq!(s.synergies.z[0], 0.3);
        let q = s.synergies.posture(&s.synergies.z).unwrap();
        assert_eq!(s.report.kinematics.q, q);
        // A joint edit refits Santello's activations by least squares: S' (q - qm - S z) = 0.
        let z_before = s.synergies.z.clone();
        s.set_joint(5, s.report.kinematics.q[5] + 0.2).unwrap();
        assert_ne!(s.synergies.z, z_before);
        let st = &s.synergies;
        let q = crate::math::Vector::from_column_slice(&s.report.kinematics.q);
        let r = q
            - crate::math::Vector::from_column_slice(&st.reference)
            - &st.s * crate::math::Vector::from_column_slice(&st.z);
        assert!((st.s.transpose() * &r).amax() < 1e-9);
        assert!((s.state().synergies.residual - r.norm()).abs() < 1e-12);
        // Identity synergies are anchored at the posture.
        s.set_synergies("identity").unwrap();
        assert_eq!(s.synergies.kind, SynergyKind::Identity);
        assert_eq!(s.synergies.reference, s.report.kinematics.q);
        assert!(s.drawing().ghost_q.is_none());
        assert!(s.set_z(vec![0.0; 3]).is_err());
    }

    /// With the exact L-infinity epsilon on, every analysis is `syngrasp analyze
    /// --exact-linf`'s (edits and loads included) and the panel has the value; off, the
    /// report is the plain one again.
    #[test]
    fn the_exact_linf_epsilon_follows_every_edit_while_it_is_on() {
        let mut s = session();
        let exact = crate::analysis::Options { wrench_space_linf_exact: true, ..Default::default() };
        let panel_value = |s: &Session| match &s.summary().wrench {
            WrenchPanel::Available(w) => w.epsilon_linf_exact.as_ref().and_then(|e| e.value),
            WrenchPanel::Unavailable(_) => None,
        };
        assert!(panel_value(&s).is_none() && !s.exact_linf());
        s.set_exact_linf(true).unwrap();
        assert_eq!(s.analysis_count(), 2);
        s.set_exact_linf(true).unwrap();
        assert_eq!(s.analysis_count(), 2, "no change, no analysis");
        for z in [0.2, -0.6] {
            s.set_synergy(0, z).unwrap();
            let cli = crate::report::analyze_with(&s.scene, &exact).unwrap();
            assert_eq!(s.report_json(), cli.to_json(), "z = {z}");
            let want = cli.wrench_space.as_ref().unwrap().epsilon_linf_exact.as_ref().unwrap().value;
            assert!(want.is_some() && panel_value(&s) == want, "z = {z}");
        }
        s.load(crate::bench::reference_scene().unwrap()).unwrap();
        assert!(panel_value(&s).is_some(), "a loaded scene keeps the setting");
        s.set_exact_linf(false).unwrap();
        let plain = crate::analyze(&s.scene).unwrap().to_json();
        assert_eq!(s.report_json(), plain);
        assert!(panel_value(&s).is_none());
    }

    /// A slider drag's edits are analysed in full, each as `syngrasp analyze` would, the
    /// wrench space included (force closure, both epsilons, the volume): nothing waits for
    /// the release.
    #[test]
    fn every_slider_edit_analyses_the_wrench_space_in_full() {
        let mut s = session();
        let mut seen = vec![];
        for z in [0.2, -0.6, 1.1] {
            s.set_synergy(0, z).unwrap();
            let cli = crate::analyze(&s.scene).unwrap().to_json();
            assert_eq!(s.report_json(), cli, "z = {z}");
            let ws = s.report.wrench_space.as_ref().expect("the wrench space");
            match &s.summary().wrench {
                WrenchPanel::Available(w) => {
                    assert_eq!(w.force_closure, ws.force_closure, "z = {z}");
                    assert_eq!((w.epsilon, w.volume), (ws.epsilon_l1, ws.volume_l1), "z = {z}");
                    assert_eq!(w.epsilon_linf.upper, ws.epsilon_linf.upper, "z = {z}");
                }
                other => panic!("{other:?}"),
            }
            seen.push((ws.epsilon_l1, ws.volume_l1));
        }
        assert!(seen.windows(2).all(|p| p[0].0 != p[1].0 && p[0].1 != p[1].1), "the edits change both: {seen:?}");
    }

    #[test]
    fn objects_contacts_and_the_close_open_flow() {
        let mut s = session();
        let cyl =
            ObjectEdit::from_json(r#"{"shape":"cylinder","center":[0,60,0],"size":[20,50],"euler_deg":[0,90,0]}"#)
                .unwrap();
        s.set_object(&cyl).unwrap();
        match s.state().object {
            summary::ObjectState::Solid { shape, size, euler_deg, .. } => {
                assert_eq!(shape, "cylinder");
                assert!((size[0] - 20.0).abs() < 1e-12 && (size[1] - 50.0).abs() < 1e-12, "{size:?}");
                assert!((euler_deg[1] - 90.0).abs() < 1e-9, "{euler_deg:?}");
            }
            other => panic!("{other:?}"),
        }
        let e = s.set_object(&ObjectEdit { size: serde_json::json!([-1.0, 2.0]), ..cyl }).unwrap_err();
        assert!(e.to_string().starts_with("object.size"), "{e}");
        s.add_contact_json(r#"{"finger":1,"link":1,"alpha":0.5,"type":"soft_finger"}"#).unwrap();
        assert_eq!(s.report.kinematics.nc, 6);
        s.remove_contact(0).unwrap();
        assert!(matches!(s.state().contacts[4], ContactState::Indexed { kind: "soft_finger", .. }));
        assert!(s.remove_contact(6).is_err());
        s.open_hand().unwrap();
        assert_eq!(s.report.kinematics.nc, 0);
        let closed = s.close_hand(CloseHand::Joints).unwrap();
        assert_eq!(closed.contacts, s.report.kinematics.nc);
        assert!(closed.sweeps > 0);
        assert!(CloseHand::parse("sideways").unwrap_err().to_string().starts_with("close: unknown mode"));
    }
}
