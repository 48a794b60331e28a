//! The grasp scene, format version 1 (`shared/scene-format.md`): what the CLI reads, the
//! app saves and a share link carries. Parsing checks structure and value types and names
//! every bad field by its JSON path; checks that need the hand (lengths of `q`, contact
//! links) happen when the scene is resolved into a [`crate::grasp::Grasp`].

use crate::error::{Error, Result};
use crate::json::{self, index, join};
use crate::limits;
use crate::math::{Mat, Mat3, Mat4, Real, Vec3};
use serde_json::{json, Map, Value};

/// The format version this crate reads and writes.
pub const VERSION: u64 = 1;

/// Which hand: a built-in by name, a custom model (kept as its JSON for round trips) or a
/// robot description (URDF, MJCF).
#[derive(Debug, Clone, PartialEq)]
pub enum HandSpec {
    Builtin(String),
    Custom(Value),
    Robot(Box<RobotHandSpec>),
}

/// A hand from a robot description (`robot-hands.md`): `{"urdf" | "mjcf": path, "text"?,
/// "root"?, "tips"?}`. The description is imported when its text is at hand: inline, a
/// bundled model (`models/hands/...`), or a file the loader reads
/// ([`Scene::load_files`], relative to the scene file).
#[derive(Debug, Clone, PartialEq)]
pub struct RobotHandSpec {
    pub format: crate::robot::Format,
    /// The path (or bundled model path) as the scene gives it.
    pub path: Option<String>,
    /// The description itself, when the scene carries it.
    pub text: Option<String>,
    /// The link (body) the hand hangs from.
    pub root: Option<String>,
    /// `(finger index or leaf link name, tip link name)`.
    pub tips: Vec<(String, String)>,
    /// The imported hand, once the description's text was read.
    pub imported: Option<std::sync::Arc<crate::robot::ImportedHand>>,
    /// Whether the scene gave `pose` (without one the hand keeps its file's placement,
    /// see [`Scene::load_files`]).
    pub pose_given: bool,
}

impl RobotHandSpec {
    /// Imports `text` (read from `file`, whose directory is `base_dir`).
    pub fn import_text(
        &mut self,
        text: &str,
        file: &str,
        base_dir: &str,
        mesh_exists: Option<&dyn Fn(&str) -> bool>,
    ) -> Result<()> {
        let opts =
            crate::robot::ImportOptions { file, base_dir, mesh_exists, root: self.root.as_deref(), tips: &self.tips };
        self.imported = Some(std::sync::Arc::new(crate::robot::import(self.format, text, &opts)?));
        Ok(())
    }

    /// The hand field as JSON.
    pub fn to_value(&self) -> Value {
        let mut m = Map::new();
        m.insert(self.format.key().into(), self.path.as_ref().map(|p| json!(p)).unwrap_or(Value::Null));
        if let Some(t) = &self.text {
            m.insert("text".into(), json!(t));
        }
        if let Some(r) = &self.root {
            m.insert("root".into(), json!(r));
        }
        if !self.tips.is_empty() {
            m.insert("tips".into(), Value::Object(self.tips.iter().map(|(k, v)| (k.clone(), json!(v))).collect()));
        }
        Value::Object(m)
    }
}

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

/// SynGrasp contact types.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ContactType {
    /// Type 1: three force components.
    HardFinger,
    /// Type 2: three forces and the torque about the normal.
    SoftFinger,
    /// Type 3: full wrench.
    Complete,
}

impl ContactType {
    /// Number of constrained components `l_i`.
    pub fn components(self) -> usize {
        match self {
            ContactType::HardFinger => 3,
            ContactType::SoftFinger => 4,
            ContactType::Complete => 6,
        }
    }

    /// The format's name.
    pub fn name(self) -> &'static str {
        match self {
            ContactType::HardFinger => "hard_finger",
            ContactType::SoftFinger => "soft_finger",
            ContactType::Complete => "complete",
        }
    }

    fn parse(v: &Value, path: &str) -> Result<Self> {
        match json::string(v, path)? {
            "hard_finger" => Ok(ContactType::HardFinger),
            "soft_finger" => Ok(ContactType::SoftFinger),
            "complete" => Ok(ContactType::Complete),
            other => Err(Error::field(
                path,
                format!("unknown contact type '{other}' (expected hard_finger, soft_finger or complete)"),
            )),
        }
    }
}

/// Where a contact is on the hand.
#[derive(Debug, Clone, PartialEq)]
pub enum ContactPlace {
    /// The fingertip of the finger (`SGaddFtipContact`).
    Tip,
    /// Fraction `alpha` in [0, 1] along link `link` (0-based) (`SGaddContact`).
    Link { link: usize, alpha: Real },
    /// A point fixed to a named link of a robot description, in the link's frame (mm);
    /// the contact's `finger` is not used.
    Named { link: String, point: Vec3 },
}

/// One contact of the scene.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactSpec {
    pub finger: usize,
    pub place: ContactPlace,
    pub kind: ContactType,
}

/// A solid object for contact detection, closing the hand and planning.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shape {
    Sphere,
    Cube,
    Cylinder,
    /// A triangle mesh ([`Solid::mesh`]; `shared/robot-hands.md`, "Objects").
    Mesh,
}

impl Shape {
    pub fn name(self) -> &'static str {
        match self {
            Shape::Sphere => "sphere",
            Shape::Cube => "cube",
            Shape::Cylinder => "cylinder",
            Shape::Mesh => "mesh",
        }
    }
}

/// The solid: shape, centre, size and orientation (world frame).
#[derive(Debug, Clone, PartialEq)]
pub struct Solid {
    pub shape: Shape,
    pub center: Vec3,
    /// As the format gives it (see `Solid::half_extents` for the half sizes): a number (sphere
    /// radius, cube side, cylinder radius) or `[a, b, c]` (cube sides; cylinder radius and height).
    pub size: Vec<Real>,
    /// `world_from_object` rotation.
    pub rotation: Mat3,
    /// The mesh of a [`Shape::Mesh`] object (`size` is then `[scale]`); `None` for the
    /// other shapes.
    pub mesh: Option<std::sync::Arc<crate::mesh::MeshObject>>,
}

/// The grasped object.
#[derive(Debug, Clone, PartialEq)]
pub enum ObjectSpec {
    /// The object through the contacts, as `SGmakeObject(hand, center, normals)`.
    Through { center: Option<Vec3>, normals: Option<Vec<Vec3>> },
    /// A solid shape.
    Solid(Solid),
}

/// A stiffness: `k * I` or a full matrix.
#[derive(Debug, Clone, PartialEq)]
pub enum Stiffness {
    Scalar(Real),
    Matrix(Mat),
}

impl Stiffness {
    /// The matrix of size `n`, checking a full matrix is `n x n`, symmetric and positive
    /// definite. `path` names the field.
    pub fn matrix(&self, n: usize, path: &str) -> Result<Mat> {
        match self {
            Stiffness::Scalar(k) => Ok(Mat::identity(n, n) * *k),
            Stiffness::Matrix(m) => {
                if m.shape() != (n, n) {
                    return Err(Error::field(
                        path,
                        format!("expected a {n}x{n} matrix, got {}x{}", m.nrows(), m.ncols()),
                    ));
                }
                let scale = m.amax().max(1e-300);
                if crate::math::asymmetry(m) > 1e-9 * scale {
                    return Err(Error::field(path, "must be symmetric"));
                }
                if m.clone().cholesky().is_none() {
                    return Err(Error::field(path, "must be positive definite"));
                }
                Ok(m.clone())
            }
        }
    }
}

/// The three stiffnesses of the lumped compliance model (eqs. 1-3).
#[derive(Debug, Clone, PartialEq)]
pub struct StiffnessSpec {
    /// `Kc` (nl x nl), contact.
    pub contact: Stiffness,
    /// `Kq` (nq x nq), joints.
    pub joint: Stiffness,
    /// `Kz` (nz x nz), synergies.
    pub synergy: Stiffness,
}

/// Friction and force bounds for the friction checks and the best internal forces
/// (an extension of format v1; every field optional).
#[derive(Debug, Clone, PartialEq)]
pub struct FrictionSpec {
    /// Coulomb friction coefficient `mu` (tangential / normal).
    pub mu: Real,
    /// Minimum normal force component.
    pub fmin: Real,
    /// Maximum contact force norm.
    pub fmax: Real,
}

impl Default for FrictionSpec {
    fn default() -> Self {
        FrictionSpec { mu: 0.5, fmin: 1.0, fmax: 30.0 }
    }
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
        }
    }

    /// Reads the robot description a scene names by path, relative to `base_dir` (the
    /// scene file's directory), and imports it; mesh files are looked for on disk (a
    /// missing one is a warning). A bundled model's path that is not a file there keeps
    /// the embedded copy. Without a `pose`, the hand takes the file's placement. (In the
    /// page there is no file system: it gives `hand.text` instead.)
    pub fn load_files(&mut self, base_dir: &std::path::Path) -> Result<()> {
        let HandSpec::Robot(spec) = &mut self.hand else { return Ok(()) };
        let pose_given = spec.pose_given;
        let field = format!("hand.{}", spec.format.key());
        if spec.text.is_some() {
            return Ok(());
        }
        let Some(path) = spec.path.clone() else { return Ok(()) };
        let full = base_dir.join(&path);
        if full.is_file() {
            let len = std::fs::metadata(&full).map(|m| m.len() as usize).unwrap_or(0);
            if len > limits::MAX_DESCRIPTION_BYTES {
                return Err(Error::field(
                    field,
                    format!("'{}' is {len} bytes, at most {} allowed", full.display(), limits::MAX_DESCRIPTION_BYTES),
                ));
            }
            let text = std::fs::read_to_string(&full)
                .map_err(|e| Error::field(&field, format!("cannot read '{}': {e}", full.display())))?;
            let dir = full.parent().map(|d| d.to_string_lossy().to_string()).unwrap_or_default();
            let exists = |p: &str| std::path::Path::new(p).is_file();
            spec.import_text(&text, &path, &dir, Some(&exists))?;
        } else if spec.imported.is_none() {
            return Err(Error::field(
                field,
                format!("cannot read '{}' (a path is relative to the scene file)", full.display()),
            ));
        }
        if !pose_given {
            if let Some(h) = &spec.imported {
                self.pose = h.placement;
            }
        }
        Ok(())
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
        let hand = parse_hand_spec(non_null(obj.get("hand")).ok_or_else(|| Error::field("hand", "is required"))?)?;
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
            scene.contacts =
                arr.iter().enumerate().map(|(i, c)| parse_contact(c, &index("contacts", i))).collect::<Result<_>>()?;
        }
        if let Some(o) = non_null(obj.get("object")) {
            // A solid without a centre or size is placed for the hand as parsed so far
            // (hand, pose, q: all read above).
            let object = parse_object(o, "object", &scene)?;
            scene.object = object;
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
                    *slot = parse_stiffness(k, &join("stiffness", key))?;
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
            scene.friction = parse_friction(f, "friction")?;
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
        m.insert("contacts".into(), Value::Array(self.contacts.iter().map(contact_to_json).collect()));
        m.insert("object".into(), object_to_json(&self.object));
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

fn parse_hand_spec(v: &Value) -> Result<HandSpec> {
    let obj = json::object(v, "hand")?;
    if obj.contains_key("urdf") || obj.contains_key("mjcf") {
        return parse_robot_spec(obj).map(|r| HandSpec::Robot(Box::new(r)));
    }
    if let Some(m) = obj.get("model") {
        json::no_unknown_keys(obj, &["model"], "hand")?;
        let name = json::string(m, "hand.model")?;
        if !crate::hands::BUILTIN_NAMES.contains(&name) {
            return Err(Error::field(
                "hand.model",
                format!("unknown hand '{name}' (expected one of: {})", crate::hands::BUILTIN_NAMES.join(", ")),
            ));
        }
        return Ok(HandSpec::Builtin(name.to_string()));
    }
    // Validate now so a bad custom hand fails at parse time with its path.
    crate::hands::parse_hand(v, "hand", true)?;
    Ok(HandSpec::Custom(v.clone()))
}

fn parse_robot_spec(obj: &Map<String, Value>) -> Result<RobotHandSpec> {
    use crate::robot::Format;
    json::no_unknown_keys(obj, &["urdf", "mjcf", "text", "root", "tips"], "hand")?;
    if obj.contains_key("urdf") && obj.contains_key("mjcf") {
        return Err(Error::field("hand.mjcf", "give urdf or mjcf, not both"));
    }
    let format = if obj.contains_key("urdf") { Format::Urdf } else { Format::Mjcf };
    let key = format.key();
    let field = join("hand", key);
    let mut path = match non_null(obj.get(key)) {
        Some(p) => Some(json::string(p, &field)?.to_string()),
        None => None,
    };
    let mut text = match non_null(obj.get("text")) {
        Some(t) => Some(json::string(t, "hand.text")?.to_string()),
        None => None,
    };
    // The description itself in place of a path.
    if text.is_none() && path.as_deref().is_some_and(|p| p.trim_start().starts_with('<')) {
        text = path.take();
    }
    if path.is_none() && text.is_none() {
        return Err(Error::field(&field, "expected a path to the description (or hand.text, the description itself)"));
    }
    if let Some(p) = &path {
        if p.len() > limits::MAX_LINK_CHARS {
            return Err(Error::field(&field, "the path is too long"));
        }
        if (p.starts_with("http:") || p.starts_with("https:")) && text.is_none() {
            return Err(Error::field(&field, "a URL is fetched by the page only; give a file path"));
        }
    }
    let root = match non_null(obj.get("root")) {
        Some(r) => Some(json::string(r, "hand.root")?.to_string()),
        None => None,
    };
    let mut tips = vec![];
    if let Some(t) = non_null(obj.get("tips")) {
        for (k, v) in json::object(t, "hand.tips")? {
            tips.push((k.clone(), json::string(v, &join("hand.tips", k))?.to_string()));
        }
    }
    let mut spec =
        RobotHandSpec { format, path: path.clone(), text: text.clone(), root, tips, imported: None, pose_given: false };
    let file = path.clone().unwrap_or_else(|| "hand.text".into());
    if let Some(t) = &text {
        spec.import_text(t, &file, "", None)?;
    } else if let Some((_, f, full, t)) = path.as_deref().and_then(crate::robot::bundled_by_path) {
        if f != format {
            return Err(Error::field(
                &field,
                format!("'{full}' is not a{} description", if format == Format::Urdf { " URDF" } else { "n MJCF" }),
            ));
        }
        let dir = full.rsplit_once('/').map(|(d, _)| d).unwrap_or("");
        spec.import_text(t, full, dir, None)?;
    }
    Ok(spec)
}

fn parse_contact(v: &Value, path: &str) -> Result<ContactSpec> {
    let obj = json::object(v, path)?;
    if let Some(Value::String(name)) = obj.get("link") {
        json::no_unknown_keys(obj, &["link", "point", "type"], path)?;
        let kind = match non_null(obj.get("type")) {
            Some(t) => ContactType::parse(t, &join(path, "type"))?,
            None => ContactType::HardFinger,
        };
        let point = match non_null(obj.get("point")) {
            Some(p) => json::vec3(p, &join(path, "point"))?,
            None => Vec3::zeros(),
        };
        return Ok(ContactSpec { finger: 0, place: ContactPlace::Named { link: name.clone(), point }, kind });
    }
    json::no_unknown_keys(obj, &["finger", "link", "alpha", "tip", "type"], path)?;
    let finger = json::uint(
        obj.get("finger").ok_or_else(|| Error::field(join(path, "finger"), "is required"))?,
        &join(path, "finger"),
    )?;
    let kind = match non_null(obj.get("type")) {
        Some(t) => ContactType::parse(t, &join(path, "type"))?,
        None => ContactType::HardFinger,
    };
    let tip = match non_null(obj.get("tip")) {
        Some(t) => json::boolean(t, &join(path, "tip"))?,
        None => false,
    };
    let place = if tip {
        if obj.contains_key("link") || obj.contains_key("alpha") {
            return Err(Error::field(join(path, "tip"), "a fingertip contact takes no link or alpha"));
        }
        ContactPlace::Tip
    } else {
        let lp = join(path, "link");
        let link =
            json::uint(obj.get("link").ok_or_else(|| Error::field(&lp, "is required (or \"tip\": true)"))?, &lp)?;
        let ap = join(path, "alpha");
        let alpha = match non_null(obj.get("alpha")) {
            Some(a) => json::number(a, &ap)?,
            None => 1.0,
        };
        if !(0.0..=1.0).contains(&alpha) {
            return Err(Error::field(ap, format!("must be in [0, 1], got {alpha}")));
        }
        ContactPlace::Link { link, alpha }
    };
    Ok(ContactSpec { finger, place, kind })
}

fn contact_to_json(c: &ContactSpec) -> Value {
    match &c.place {
        ContactPlace::Named { link, point } => {
            json!({ "link": link, "point": json::vec3_to_json(point), "type": c.kind.name() })
        }
        ContactPlace::Tip => json!({ "finger": c.finger, "tip": true, "type": c.kind.name() }),
        ContactPlace::Link { link, alpha } => {
            json!({ "finger": c.finger, "link": link, "alpha": alpha, "type": c.kind.name() })
        }
    }
}

/// The hand of `scene` at its posture (zeros when `q` is absent), for placing a solid
/// given without a centre or size ([`crate::objects::default_placement`]).
fn placement_hand(scene: &Scene) -> Result<(crate::kinematics::HandModel, Vec<Real>)> {
    let model = crate::grasp::resolve_hand(&scene.hand)?;
    let q = scene.q.clone().unwrap_or_else(|| vec![0.0; model.nq()]);
    model.check_q(&q, "q")?;
    Ok((model, q))
}

/// `scene` supplies the hand, pose and posture for a solid's default centre and size.
fn parse_object(v: &Value, path: &str, scene: &Scene) -> Result<ObjectSpec> {
    let obj = json::object(v, path)?;
    if obj.get("shape").and_then(Value::as_str) == Some("mesh") {
        return parse_mesh_object(obj, path);
    }
    if let Some(shape) = obj.get("shape") {
        json::no_unknown_keys(obj, &["shape", "center", "size", "rotation"], path)?;
        let sp = join(path, "shape");
        let shape = match json::string(shape, &sp)? {
            "sphere" => Shape::Sphere,
            "cube" => Shape::Cube,
            "cylinder" => Shape::Cylinder,
            other => {
                return Err(Error::field(
                    sp,
                    format!("unknown shape '{other}' (expected sphere, cube, cylinder or mesh)"),
                ))
            }
        };
        let cp = join(path, "center");
        let center = match non_null(obj.get("center")) {
            Some(c) => Some(json::vec3(c, &cp)?),
            None => None,
        };
        let zp = join(path, "size");
        let rotation = match non_null(obj.get("rotation")) {
            Some(r) => Some(json::rotation3(r, &join(path, "rotation"))?),
            None => None,
        };
        let size_v = match non_null(obj.get("size")) {
            Some(z) => z,
            None => {
                // Omitted centre and/or size: the default placement for the hand (the
                // object's rotation too when neither centre nor rotation is given).
                let (model, q) = placement_hand(scene)?;
                let size_of = |center: &Vec3, rotation: &Mat3| {
                    crate::objects::default_size(&model, &scene.pose, &q, shape, center, rotation)
                };
                let (center, size, rotation) = match (center, rotation) {
                    (Some(c), r) => {
                        let r = r.unwrap_or_else(Mat3::identity);
                        (c, size_of(&c, &r)?, r)
                    }
                    (None, r) => {
                        let p = crate::objects::default_placement(&model, &scene.pose, &q, shape)?;
                        match r {
                            None => (p.center, p.size, p.rotation),
                            Some(r) => (p.center, size_of(&p.center, &r)?, r),
                        }
                    }
                };
                return Ok(ObjectSpec::Solid(Solid { shape, center, size, rotation, mesh: None }));
            }
        };
        let size = match size_v {
            Value::Array(_) => {
                let n = match shape {
                    Shape::Sphere => 1,
                    Shape::Cube => 3,
                    Shape::Cylinder => 2,
                    Shape::Mesh => 1,
                };
                json::numbers_n(size_v, &zp, n)?
            }
            _ => vec![json::number(size_v, &zp)?],
        };
        if let Some(i) = size.iter().position(|&s| s <= 0.0) {
            return Err(Error::field(if size.len() > 1 { index(&zp, i) } else { zp }, "must be positive"));
        }
        let (center, rotation) = match center {
            Some(c) => (c, rotation.unwrap_or_else(Mat3::identity)),
            None => {
                // Omitted centre, given size: placed for the hand.
                let (model, q) = placement_hand(scene)?;
                let p = crate::objects::default_placement(&model, &scene.pose, &q, shape)?;
                (p.center, rotation.unwrap_or(p.rotation))
            }
        };
        return Ok(ObjectSpec::Solid(Solid { shape, center, size, rotation, mesh: None }));
    }
    json::no_unknown_keys(obj, &["center", "normals"], path)?;
    let center = match non_null(obj.get("center")) {
        Some(c) => Some(json::vec3(c, &join(path, "center"))?),
        None => None,
    };
    let normals = match non_null(obj.get("normals")) {
        Some(n) => {
            let np = join(path, "normals");
            let arr = json::array(n, &np)?;
            if arr.len() > limits::MAX_CONTACTS {
                return Err(Error::field(
                    &np,
                    format!("has {} rows, at most {} allowed", arr.len(), limits::MAX_CONTACTS),
                ));
            }
            Some(
                arr.iter()
                    .enumerate()
                    .map(|(i, r)| {
                        let p = index(&np, i);
                        let v = json::vec3(r, &p)?;
                        if v.norm() < 1e-12 {
                            return Err(Error::field(p, "a normal must not be zero"));
                        }
                        Ok(v)
                    })
                    .collect::<Result<Vec<_>>>()?,
            )
        }
        None => None,
    };
    Ok(ObjectSpec::Through { center, normals })
}

fn object_to_json(o: &ObjectSpec) -> Value {
    match o {
        ObjectSpec::Through { center, normals } => json!({
            "center": center.as_ref().map(json::vec3_to_json).unwrap_or(Value::Null),
            "normals": normals.as_ref().map(|ns| Value::Array(ns.iter().map(json::vec3_to_json).collect())).unwrap_or(Value::Null),
        }),
        ObjectSpec::Solid(s) if s.shape == Shape::Mesh => mesh_object_to_json(s),
        ObjectSpec::Solid(s) => json!({
            "shape": s.shape.name(),
            "center": json::vec3_to_json(&s.center),
            "size": if s.size.len() == 1 { json::num(s.size[0]) } else { json::vec_to_json(&s.size) },
            "rotation": Value::Array((0..3).map(|i| json::vec_to_json(&[s.rotation[(i, 0)], s.rotation[(i, 1)], s.rotation[(i, 2)]])).collect()),
        }),
    }
}

fn parse_stiffness(v: &Value, path: &str) -> Result<Stiffness> {
    match v {
        Value::Array(_) => {
            let m = json::matrix(
                v,
                path,
                limits::MAX_JOINTS.max(6 * limits::MAX_CONTACTS),
                limits::MAX_JOINTS.max(6 * limits::MAX_CONTACTS),
            )?;
            Ok(Stiffness::Matrix(m))
        }
        Value::Number(_) => {
            let k = json::number(v, path)?;
            if k <= 0.0 {
                return Err(Error::field(path, format!("must be positive, got {k}")));
            }
            Ok(Stiffness::Scalar(k))
        }
        other => Err(Error::field(path, format!("expected a positive number or a matrix, got {}", json::kind(other)))),
    }
}

fn parse_friction(v: &Value, path: &str) -> Result<FrictionSpec> {
    let o = json::object(v, path)?;
    json::no_unknown_keys(o, &["mu", "fmin", "fmax"], path)?;
    let mut f = FrictionSpec::default();
    if let Some(x) = non_null(o.get("mu")) {
        f.mu = json::number(x, &join(path, "mu"))?;
        if f.mu <= 0.0 {
            return Err(Error::field(join(path, "mu"), "must be positive"));
        }
    }
    if let Some(x) = non_null(o.get("fmin")) {
        f.fmin = json::number(x, &join(path, "fmin"))?;
        if f.fmin < 0.0 {
            return Err(Error::field(join(path, "fmin"), "must not be negative"));
        }
    }
    if let Some(x) = non_null(o.get("fmax")) {
        f.fmax = json::number(x, &join(path, "fmax"))?;
    }
    if f.fmax <= f.fmin {
        return Err(Error::field(join(path, "fmax"), format!("must be greater than fmin ({})", f.fmin)));
    }
    Ok(f)
}

// ---------------------------------------------------------------------------------------
// Mesh objects (`shared/robot-hands.md`, "Objects")
// ---------------------------------------------------------------------------------------

const MESH_KEYS: [&str; 7] = ["shape", "file", "text", "format", "scale", "center", "rotation"];

/// `{"shape": "mesh", "file": PATH | "text": TEXT, "format": "obj" | "stl", "scale": s,
/// "center": [..], "rotation": 3x3}`: `file` or `text` (not both); `format` from the
/// file's extension unless given (required with `text`); `scale` default 1; `center`
/// default the origin; `rotation` default identity. Inline text is read now; a file is
/// read by [`Scene::load_meshes`].
fn parse_mesh_object(obj: &Map<String, Value>, path: &str) -> Result<ObjectSpec> {
    use crate::mesh::{MeshFormat, MeshObject, MeshSource};
    json::no_unknown_keys(obj, &MESH_KEYS, path)?;
    let (fp, tp, mp) = (join(path, "file"), join(path, "text"), join(path, "format"));
    let format = match non_null(obj.get("format")) {
        Some(f) => {
            let name = json::string(f, &mp)?;
            Some(
                MeshFormat::from_name(name)
                    .ok_or_else(|| Error::field(&mp, format!("unknown mesh format '{name}' (expected obj or stl)")))?,
            )
        }
        None => None,
    };
    let mesh = match (non_null(obj.get("file")), non_null(obj.get("text"))) {
        (Some(_), Some(_)) => return Err(Error::field(&tp, "give either file or text, not both")),
        (None, None) => return Err(Error::field(&fp, "is required for a mesh (or text: the mesh file's text)")),
        (Some(f), None) => {
            let file = json::string(f, &fp)?;
            if file.is_empty() || file.len() > 4096 {
                return Err(Error::field(&fp, "must be a file path of 1 to 4096 characters"));
            }
            let format = match format.or_else(|| MeshFormat::from_path(file)) {
                Some(f) => f,
                None => {
                    return Err(Error::field(
                        &mp,
                        format!("is required: the extension of '{file}' does not say (obj or stl)"),
                    ))
                }
            };
            MeshObject::unloaded(MeshSource::File(file.to_string()), format)
        }
        (None, Some(t)) => {
            let text = json::string(t, &tp)?;
            let format = format.ok_or_else(|| Error::field(&mp, "is required with text (obj or stl)"))?;
            MeshObject::from_text(text.to_string(), format, "inline").map_err(|e| Error::field(&tp, e.to_string()))?
        }
    };
    let scale = match non_null(obj.get("scale")) {
        Some(s) => {
            let sp = join(path, "scale");
            let x = json::number(s, &sp)?;
            if x <= 0.0 {
                return Err(Error::field(sp, format!("must be positive, got {x}")));
            }
            x
        }
        None => 1.0,
    };
    let center = match non_null(obj.get("center")) {
        Some(c) => json::vec3(c, &join(path, "center"))?,
        None => Vec3::zeros(),
    };
    let rotation = match non_null(obj.get("rotation")) {
        Some(r) => json::rotation3(r, &join(path, "rotation"))?,
        None => Mat3::identity(),
    };
    Ok(ObjectSpec::Solid(Solid {
        shape: Shape::Mesh,
        center,
        size: vec![scale],
        rotation,
        mesh: Some(std::sync::Arc::new(mesh)),
    }))
}

fn mesh_object_to_json(s: &Solid) -> Value {
    use crate::mesh::MeshSource;
    let mut m = Map::new();
    m.insert("shape".into(), json!("mesh"));
    if let Some(mesh) = &s.mesh {
        match &mesh.source {
            MeshSource::File(f) => m.insert("file".into(), json!(f)),
            MeshSource::Text(t) => m.insert("text".into(), json!(t)),
        };
        m.insert("format".into(), json!(mesh.format.name()));
    }
    m.insert("scale".into(), json::num(s.size.first().copied().unwrap_or(1.0)));
    m.insert("center".into(), json::vec3_to_json(&s.center));
    m.insert(
        "rotation".into(),
        Value::Array(
            (0..3).map(|i| json::vec_to_json(&[s.rotation[(i, 0)], s.rotation[(i, 1)], s.rotation[(i, 2)]])).collect(),
        ),
    );
    Value::Object(m)
}

impl Scene {
    /// Reads the file of a mesh object that has not been read yet: `read(path)` gives the
    /// bytes of the scene's `object.file` (the CLI reads it relative to the scene file, the
    /// page from the files the user opened). Errors are at `object.file` and name the file
    /// (and the line or triangle of a bad mesh).
    pub fn load_meshes(&mut self, read: &mut dyn FnMut(&str) -> std::io::Result<Vec<u8>>) -> Result<()> {
        use crate::mesh::{MeshGeometry, MeshObject, MeshSource};
        if let ObjectSpec::Solid(s) = &mut self.object {
            if let Some(m) = &s.mesh {
                if let (MeshSource::File(f), None) = (&m.source, m.geometry()) {
                    let bytes =
                        read(f).map_err(|e| Error::field("object.file", format!("{f}: cannot be read: {e}")))?;
                    if bytes.len() > limits::MAX_MESH_BYTES {
                        return Err(Error::field(
                            "object.file",
                            format!(
                                "{f}: the mesh file is {} bytes, at most {} allowed",
                                bytes.len(),
                                limits::MAX_MESH_BYTES
                            ),
                        ));
                    }
                    let g = MeshGeometry::from_bytes(&bytes, m.format, f)
                        .map_err(|e| Error::field("object.file", e.to_string()))?;
                    let loaded = MeshObject::with_geometry(m.source.clone(), m.format, g);
                    s.mesh = Some(std::sync::Arc::new(loaded));
                }
            }
        }
        Ok(())
    }

    /// [`Scene::load_meshes`] from the file system, paths relative to `dir` (the scene
    /// file's directory) unless absolute.
    pub fn load_meshes_from_dir(&mut self, dir: &std::path::Path) -> Result<()> {
        use std::io::Read;
        self.load_meshes(&mut |f| {
            // At most one byte over the limit, so a huge file is refused without reading it.
            let mut bytes = vec![];
            std::fs::File::open(dir.join(f))?.take(limits::MAX_MESH_BYTES as u64 + 1).read_to_end(&mut bytes)?;
            Ok(bytes)
        })
    }
}
