//! The grasp scene, format version 1 (`shared/scene-format.md`): what the CLI reads, the
//! app saves and a share link carries. Parsing checks structure and value types and names
//! every bad field by its JSON path; checks that need the hand (lengths of `q`, contact
//! links) happen when the scene is resolved into a [`crate::grasp::Grasp`].

mod compliance;
mod contact;
mod hand;
mod object;

pub use compliance::{FrictionSpec, Stiffness, StiffnessSpec};
pub use contact::{ContactPlace, ContactSpec, ContactType};
pub use hand::{HandSpec, RobotHandSpec};
pub use object::{ObjectSpec, Shape, Solid};

use crate::error::{Error, Result};
use crate::json::{self, index, join};
use crate::limits;
use crate::math::{Mat, Mat4, Real};
use serde_json::{json, Map, Value};

/// The format version this crate reads and writes.
pub const VERSION: u64 = 1;

/// The synergy matrix of the scene.
#[derive(Debug, Clone, PartialEq)]
pub enum SynergySpec {
    /// `S = I` (fully actuated).
    Identity,
    /// Santello et al.'s 15 synergies of the paradigmatic hand.
    Santello,
    /// An explicit `nq x nz` matrix.
    Matrix(Mat),
}

/// A whole scene.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    pub hand: HandSpec,
    /// `world_from_wrist`.
    pub pose: Mat4,
    /// The posture; `None` = zeros.
    pub q: Option<Vec<Real>>,
    pub synergies: SynergySpec,
    pub contacts: Vec<ContactSpec>,
    pub object: ObjectSpec,
    pub stiffness: StiffnessSpec,
    /// External wrench on the object (force, torque).
    pub load: [Real; 6],
    /// Synergy reference variation for the quasi-static solution.
    pub dzr: Option<Vec<Real>>,
    /// Friction model (extension; defaults when absent).
    pub friction: FrictionSpec,
    /// Whether `friction` was given explicitly (kept for round trips).
    pub friction_given: bool,
    /// A free-text name of the scene (optional; kept for round trips, not analysed).
    pub name: Option<String>,
    /// The scene's `object` as given, while a solid without a centre or size waits for the
    /// robot description it is placed for (a `hand.urdf`/`hand.mjcf` path not read yet):
    /// [`Scene::load_files_from`] places it once the hand is read, and
    /// [`Scene::to_value`] writes it back as it was given until then.
    pub object_pending: Option<Value>,
}

const SCENE_KEYS: [&str; 12] =
    ["version", "hand", "pose", "q", "synergies", "contacts", "object", "stiffness", "load", "dzr", "friction", "name"];

impl Scene {
    /// A scene with the given hand and every other field at its default.
    pub fn new(hand: HandSpec) -> Self {
        Scene {
            hand,
            pose: Mat4::identity(),
            q: None,
            synergies: SynergySpec::Identity,
            contacts: vec![],
            object: ObjectSpec::Through { center: None, normals: None },
            stiffness: StiffnessSpec {
                contact: Stiffness::Scalar(1.0),
                joint: Stiffness::Scalar(1.0),
                synergy: Stiffness::Scalar(1.0),
            },
            load: [0.0; 6],
            dzr: None,
            friction: FrictionSpec::default(),
            friction_given: false,
            name: None,
            object_pending: None,
        }
    }

    /// Parses scene JSON text.
    pub fn from_json(text: &str) -> Result<Self> {
        if text.len() > limits::MAX_SCENE_BYTES {
            return Err(Error::parse(format!(
                "scene is {} bytes, at most {} allowed",
                text.len(),
                limits::MAX_SCENE_BYTES
            )));
        }
        let v: Value = json::parse_document(text, "scene")?;
        Self::from_value(&v)
    }

    /// Parses a scene from a JSON value.
    pub fn from_value(v: &Value) -> Result<Self> {
        let obj =
            v.as_object().ok_or_else(|| Error::field("", format!("expected a scene object, got {}", json::kind(v))))?;
        json::no_unknown_keys(obj, &SCENE_KEYS, "")?;
        let name = match non_null(obj.get("name")) {
            Some(n) => Some(json::string(n, "name")?.to_string()),
            None => None,
        };
        match non_null(obj.get("version")) {
            None => return Err(Error::field("version", "is required (the format version, 1)")),
            Some(ver) => {
                let n = json::uint(ver, "version")?;
                if n as u64 != VERSION {
                    return Err(Error::field(
                        "version",
                        format!("unsupported version {n} (this build reads version {VERSION})"),
                    ));
                }
            }
        }
        let hand =
            hand::parse_hand_spec(non_null(obj.get("hand")).ok_or_else(|| Error::field("hand", "is required"))?)?;
        let mut scene = Scene::new(hand);
        scene.name = name;
        if let Some(p) = non_null(obj.get("pose")) {
            scene.pose = json::pose(p, "pose")?;
            if let HandSpec::Robot(spec) = &mut scene.hand {
                spec.pose_given = true;
            }
        } else if let HandSpec::Robot(spec) = &scene.hand {
            if let Some(h) = &spec.imported {
                scene.pose = h.placement;
            }
        }
        if let Some(q) = non_null(obj.get("q")) {
            scene.q = Some(json::numbers(q, "q", limits::MAX_JOINTS)?);
        }
        if let Some(s) = non_null(obj.get("synergies")) {
            scene.synergies = match s {
                Value::String(name) => match name.as_str() {
                    "identity" => SynergySpec::Identity,
                    "santello" => SynergySpec::Santello,
                    other => {
                        return Err(Error::field(
                            "synergies",
                            format!("unknown synergies '{other}' (expected identity, santello or an nq x nz matrix)"),
                        ))
                    }
                },
                Value::Array(_) => {
                    SynergySpec::Matrix(json::matrix(s, "synergies", limits::MAX_JOINTS, limits::MAX_SYNERGIES)?)
                }
                other => {
                    return Err(Error::field(
                        "synergies",
                        format!("expected \"identity\", \"santello\" or an nq x nz matrix, got {}", json::kind(other)),
                    ))
                }
            };
        }
        if let Some(c) = non_null(obj.get("contacts")) {
            let arr = json::array(c, "contacts")?;
            if arr.len() > limits::MAX_CONTACTS {
                return Err(Error::field(
                    "contacts",
                    format!("has {} contacts, at most {} allowed", arr.len(), limits::MAX_CONTACTS),
                ));
            }
            scene.contacts = arr
                .iter()
                .enumerate()
                .map(|(i, c)| contact::parse_contact(c, &index("contacts", i)))
                .collect::<Result<_>>()?;
        }
        if let Some(o) = non_null(obj.get("object")) {
            // A solid without a centre or size is placed for the hand as parsed so far
            // (hand, pose, q: all read above); for a robot description not read yet, once
            // it is (the fields are checked then).
            let unread = matches!(&scene.hand, HandSpec::Robot(r) if r.imported.is_none() && r.text.is_none());
            if unread && object::needs_placement(o) {
                scene.object_pending = Some(o.clone());
            } else {
                scene.object = object::parse_object(o, "object", &scene)?;
            }
        }
        if let Some(s) = non_null(obj.get("stiffness")) {
            let so = json::object(s, "stiffness")?;
            json::no_unknown_keys(so, &["contact", "joint", "synergy"], "stiffness")?;
            for (key, slot) in [
                ("contact", &mut scene.stiffness.contact),
                ("joint", &mut scene.stiffness.joint),
                ("synergy", &mut scene.stiffness.synergy),
            ] {
                if let Some(k) = non_null(so.get(key)) {
                    *slot = compliance::parse_stiffness(k, &join("stiffness", key))?;
                }
            }
        }
        if let Some(l) = non_null(obj.get("load")) {
            let w = json::numbers_n(l, "load", 6)?;
            scene.load.copy_from_slice(&w);
        }
        if let Some(d) = non_null(obj.get("dzr")) {
            scene.dzr = Some(json::numbers(d, "dzr", limits::MAX_SYNERGIES)?);
        }
        if let Some(f) = non_null(obj.get("friction")) {
            scene.friction = compliance::parse_friction(f, "friction")?;
            scene.friction_given = true;
        }
        Ok(scene)
    }

    /// The scene as format-v1 JSON (defaults written out, so a round trip is exact).
    pub fn to_value(&self) -> Value {
        let mut m = Map::new();
        m.insert("version".into(), json!(VERSION));
        if let Some(n) = &self.name {
            m.insert("name".into(), json!(n));
        }
        m.insert(
            "hand".into(),
            match &self.hand {
                HandSpec::Builtin(n) => json!({ "model": n }),
                HandSpec::Custom(v) => v.clone(),
                HandSpec::Robot(r) => r.to_value(),
            },
        );
        m.insert("pose".into(), json::mat4_to_json(&self.pose));
        if let Some(q) = &self.q {
            m.insert("q".into(), json::vec_to_json(q));
        }
        m.insert(
            "synergies".into(),
            match &self.synergies {
                SynergySpec::Identity => json!("identity"),
                SynergySpec::Santello => json!("santello"),
                SynergySpec::Matrix(s) => json::mat_to_json(s),
            },
        );
        m.insert("contacts".into(), Value::Array(self.contacts.iter().map(contact::contact_to_json).collect()));
        m.insert("object".into(), self.object_pending.clone().unwrap_or_else(|| object::object_to_json(&self.object)));
        let st = |s: &Stiffness| match s {
            Stiffness::Scalar(k) => json::num(*k),
            Stiffness::Matrix(m) => json::mat_to_json(m),
        };
        m.insert(
            "stiffness".into(),
            json!({ "contact": st(&self.stiffness.contact), "joint": st(&self.stiffness.joint), "synergy": st(&self.stiffness.synergy) }),
        );
        m.insert("load".into(), json::vec_to_json(&self.load));
        if let Some(d) = &self.dzr {
            m.insert("dzr".into(), json::vec_to_json(d));
        }
        if self.friction_given {
            m.insert(
                "friction".into(),
                json!({ "mu": self.friction.mu, "fmin": self.friction.fmin, "fmax": self.friction.fmax }),
            );
        }
        Value::Object(m)
    }

    /// The scene as compact JSON text.
    pub fn to_json(&self) -> String {
        self.to_value().to_string()
    }
}

fn non_null(v: Option<&Value>) -> Option<&Value> {
    v.filter(|x| !x.is_null())
}
