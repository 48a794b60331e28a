//! The hand of a scene: a built-in, a custom model or a robot description (URDF, MJCF),
//! its parsing and the loading of a description named by path.

use super::{non_null, Scene};
use crate::error::{Error, Result};
use crate::json::{self, join};
use crate::limits;
use serde_json::{json, Map, Value};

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
    /// Imports `text` (read from `file`, whose directory is `base_dir`); the files it
    /// names (meshes, MJCF includes) are read through `files`.
    pub fn import_text(
        &mut self,
        text: &str,
        file: &str,
        base_dir: &str,
        files: Option<&dyn crate::robot::files::FileSource>,
    ) -> Result<()> {
        let opts = crate::robot::ImportOptions { file, base_dir, files, root: self.root.as_deref(), tips: &self.tips };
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

pub(super) fn parse_hand_spec(v: &Value) -> Result<HandSpec> {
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
        // The files opened with this description (the page's "Load hand…"), if any.
        let opened = path.as_deref().and_then(|p| crate::robot::opened::files_for(p, t));
        let files = opened.as_ref().map(|(f, _)| &**f as &dyn crate::robot::files::FileSource);
        let dir = opened.as_ref().map_or("", |(_, d)| d.as_str());
        spec.import_text(t, &file, dir, files)?;
    } else if let Some((_, f, full, t)) = path.as_deref().and_then(crate::robot::bundled_by_path) {
        if f != format {
            return Err(Error::field(
                &field,
                format!("'{full}' is not a{} description", if format == Format::Urdf { " URDF" } else { "n MJCF" }),
            ));
        }
        let dir = full.rsplit_once('/').map(|(d, _)| d).unwrap_or("");
        spec.import_text(t, full, dir, Some(crate::robot::files::bundled_files()))?;
    }
    Ok(spec)
}

impl Scene {
    /// Reads the robot description a scene names by path, relative to `base_dir` (the
    /// scene file's directory), and imports it; the files it names (meshes, MJCF
    /// includes) are read from disk (a missing mesh is a warning). A bundled model's path
    /// that is not a file there keeps the embedded copy. Without a `pose`, the hand takes
    /// the file's placement. See [`Scene::load_files_from`].
    pub fn load_files(&mut self, base_dir: &std::path::Path) -> Result<()> {
        self.load_files_from(&crate::robot::files::DirFiles, &base_dir.to_string_lossy())
    }

    /// [`Scene::load_files`] through any file lookup (the page: the files the user
    /// opened, by name): the description at `base_dir/path` is read and imported with its
    /// meshes and includes resolved in its directory; a description given as `hand.text`
    /// is imported again with `files`, its names relative to `base_dir`.
    pub fn load_files_from(&mut self, files: &dyn crate::robot::files::FileSource, base_dir: &str) -> Result<()> {
        use crate::robot::files::join;
        let HandSpec::Robot(spec) = &mut self.hand else { return Ok(()) };
        let pose_given = spec.pose_given;
        let field = format!("hand.{}", spec.format.key());
        if let Some(text) = spec.text.clone() {
            let file = spec.path.clone().unwrap_or_else(|| "hand.text".into());
            spec.import_text(&text, &file, base_dir, Some(files))?;
        } else if let Some(path) = spec.path.clone() {
            let full = join(base_dir, &path);
            if files.exists(&full) {
                let bytes = files
                    .read(&full, limits::MAX_DESCRIPTION_BYTES)
                    .map_err(|e| Error::field(&field, format!("cannot read '{full}': {e}")))?;
                let text = String::from_utf8(bytes)
                    .map_err(|_| Error::field(&field, format!("'{full}' is not UTF-8 text")))?;
                let dir = full.rsplit_once('/').map(|(d, _)| d.to_string()).unwrap_or_default();
                let dir = if dir.is_empty() && full.starts_with('/') { "/".to_string() } else { dir };
                spec.import_text(&text, &path, &dir, Some(files))?;
            } else if spec.imported.is_none() {
                return Err(Error::field(
                    field,
                    format!("cannot read '{full}' (a path is relative to the scene file)"),
                ));
            }
        }
        if !pose_given {
            if let Some(h) = &spec.imported {
                self.pose = h.placement;
            }
        }
        if let Some(object) = self.object_pending.take() {
            self.object = super::object::parse_object(&object, "object", self)?;
        }
        Ok(())
    }
}
