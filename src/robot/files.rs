//! Where the importer reads the files a description names: collision meshes (read into
//! their convex hulls, see [`collision_hull`]), visual meshes (only looked for) and MJCF
//! `<include file>`s.
//!
//! Paths are resolved before the lookup: a name in a description is joined to the
//! directory of the file that names it (URDF `package://pkg/rest` is `rest` in the
//! directory [`package_dirs`] finds for `pkg`, MJCF `meshdir`/`assetdir` apply to
//! meshes); the [`FileSource`] gets the joined path. The
//! command-line tool reads the file system ([`DirFiles`], paths relative to the scene
//! file), the page and the tests an in-memory map ([`MemoryFiles`]), and a bundled model
//! its embedded collision meshes ([`bundled_files`]).

use crate::limits;
use crate::math::Vec3;
use crate::mesh::climbing_hull::ClimbingHull;
use crate::mesh::{read_mesh, MeshFormat};
use std::collections::HashMap;

/// A lookup of files by path.
pub trait FileSource {
    /// The bytes of the file at `path`, at most `limit` bytes (a larger file is an error
    /// saying its size), or why it cannot be read.
    fn read(&self, path: &str, limit: usize) -> std::result::Result<Vec<u8>, String>;

    /// Whether the file exists (visual meshes are only looked for).
    fn exists(&self, path: &str) -> bool;

    /// Whether a file is at `path` itself, not found by a looser match (as
    /// [`MemoryFiles`]' by name): how a `package://` name chooses among the directories it
    /// may be in.
    fn exists_at(&self, path: &str) -> bool {
        self.exists(path)
    }
}

/// Removes `.` segments and folds `dir/..` (so `a/./b/../c` is `a/c`); a leading `/` and
/// leading `..` segments are kept.
pub fn normalize(path: &str) -> String {
    let p = path.replace('\\', "/");
    let absolute = p.starts_with('/');
    let mut out: Vec<&str> = vec![];
    for seg in p.split('/') {
        match seg {
            "" | "." => {}
            ".." if out.last().is_some_and(|s| *s != "..") => {
                out.pop();
            }
            s => out.push(s),
        }
    }
    let joined = out.join("/");
    if absolute {
        format!("/{joined}")
    } else {
        joined
    }
}

/// `name` relative to `dir` (`""`: as it is); an absolute `name` is kept.
pub fn join(dir: &str, name: &str) -> String {
    if dir.is_empty() || name.starts_with('/') {
        normalize(name)
    } else {
        normalize(&format!("{}/{name}", dir.trim_end_matches('/')))
    }
}

/// The directory and its ancestors, nearest first: `a/b` gives `a/b`, `a`, `""`; `/a`
/// gives `/a`, `/`. A leading `..` is not walked past (its parent has no name here).
fn ancestors(dir: &str) -> Vec<String> {
    let d = normalize(dir);
    let absolute = d.starts_with('/');
    let segs: Vec<&str> = d.split('/').filter(|s| !s.is_empty()).collect();
    let fixed = segs.iter().take_while(|s| **s == "..").count();
    (fixed..=segs.len())
        .rev()
        .map(|k| {
            let p = segs[..k].join("/");
            if absolute {
                format!("/{p}")
            } else {
                p
            }
        })
        .collect()
}

/// Package manifests larger than this are not ROS's (a `package.xml` is a few KiB).
const MAX_PACKAGE_XML_BYTES: usize = 256 * 1024;

/// Whether `dir/package.xml` names the package `pkg` (its `<package><name>`).
fn manifest_names(files: &dyn FileSource, dir: &str, pkg: &str) -> bool {
    let path = join(dir, "package.xml");
    if !files.exists_at(&path) {
        return false;
    }
    let Ok(bytes) = files.read(&path, MAX_PACKAGE_XML_BYTES) else { return false };
    let Ok(text) = std::str::from_utf8(&bytes) else { return false };
    let Ok(doc) = super::parse_xml(text, &path) else { return false };
    let root = doc.root_element();
    root.has_tag_name("package")
        && root.children().find(|n| n.has_tag_name("name")).and_then(|n| n.text()).map(str::trim) == Some(pkg)
}

/// The directories that a URDF's `package://pkg/...` names may be rooted at, in the order
/// they are tried, for a description in `base_dir`. ROS finds a package through its
/// environment; without ROS the description's own path has to tell:
/// 1. each ancestor of `base_dir` (itself first, then up) whose name is `pkg` or whose
///    `package.xml` names `pkg` (the ROS layout: `pkg/urdf/x.urdf`, `pkg/meshes/y.stl`);
/// 2. `base_dir` itself, then its parent (a package directory named otherwise, with no
///    `package.xml`: a clone `repo-main/urdf/x.urdf`);
/// 3. a directory `pkg` in each ancestor of `base_dir`, nearest first (another package of
///    the same workspace, `src/pkg`).
///
/// Without `files` only the names are compared (no manifest is read). Duplicates are
/// left out.
pub fn package_dirs(files: Option<&dyn FileSource>, base_dir: &str, pkg: &str) -> Vec<String> {
    let up = ancestors(base_dir);
    // A name that is a path (or walks up) names no directory of its own.
    let plain = !pkg.is_empty() && pkg != "." && pkg != ".." && !pkg.contains(['/', '\\']);
    let mut out: Vec<String> = vec![];
    if plain {
        for a in &up {
            if a.rsplit('/').next() == Some(pkg) || files.is_some_and(|f| manifest_names(f, a, pkg)) {
                out.push(a.clone());
            }
        }
    }
    out.extend(up.iter().take(2).cloned());
    if plain {
        out.extend(up.iter().map(|a| join(a, pkg)));
    }
    let mut seen = std::collections::HashSet::new();
    out.retain(|d| seen.insert(d.clone()));
    out
}

/// Files held in memory by path (the page: the files the user opened; the tests). A path
/// is looked up as given (normalised), then by its last component, since a file the user
/// opened has only its name.
#[derive(Debug, Clone, Default)]
pub struct MemoryFiles {
    files: HashMap<String, Vec<u8>>,
}

impl MemoryFiles {
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds (replaces) a file.
    pub fn insert(&mut self, path: &str, bytes: impl Into<Vec<u8>>) {
        self.files.insert(normalize(path), bytes.into());
    }

    fn get(&self, path: &str) -> Option<&Vec<u8>> {
        let p = normalize(path);
        self.files.get(&p).or_else(|| {
            let base = p.rsplit('/').next()?;
            let mut hits = self.files.iter().filter(|(k, _)| k.rsplit('/').next() == Some(base));
            let first = hits.next()?;
            // A bare name that two files share is not guessed.
            hits.next().is_none().then_some(first.1)
        })
    }
}

impl FileSource for MemoryFiles {
    fn read(&self, path: &str, limit: usize) -> std::result::Result<Vec<u8>, String> {
        let b = self.get(path).ok_or_else(|| "not found".to_string())?;
        if b.len() > limit {
            return Err(format!("the file is {} bytes, at most {limit} allowed", b.len()));
        }
        Ok(b.clone())
    }

    fn exists(&self, path: &str) -> bool {
        self.get(path).is_some()
    }

    fn exists_at(&self, path: &str) -> bool {
        self.files.contains_key(&normalize(path))
    }
}

/// The file system: paths as given (absolute, or relative to the working directory; the
/// scene loader joins them to the scene file's directory first).
#[derive(Debug, Clone, Copy, Default)]
pub struct DirFiles;

impl FileSource for DirFiles {
    fn read(&self, path: &str, limit: usize) -> std::result::Result<Vec<u8>, String> {
        use std::io::Read;
        let f = std::fs::File::open(path).map_err(|e| e.to_string())?;
        let mut bytes = vec![];
        // At most one byte over the limit, so a huge file is refused without reading it.
        f.take(limit as u64 + 1).read_to_end(&mut bytes).map_err(|e| e.to_string())?;
        if bytes.len() > limit {
            let len = std::fs::metadata(path).map(|m| m.len()).unwrap_or(bytes.len() as u64);
            return Err(format!("the file is {len} bytes, at most {limit} allowed"));
        }
        Ok(bytes)
    }

    fn exists(&self, path: &str) -> bool {
        std::path::Path::new(path).is_file()
    }
}

/// The collision meshes of the bundled models (`models/hands/`), embedded so that a
/// bundled hand closes with its collision geometry in the page too. (The LEAP URDF's
/// fingertip meshes, about 1 MB, are not embedded: those links close by their segments
/// unless the files are at hand.)
pub const BUNDLED_FILES: [(&str, &[u8]); 5] = [
    (
        "models/hands/allegro_hand_urdf/meshes/collision/link_tip.obj",
        include_bytes!("../../models/hands/allegro_hand_urdf/meshes/collision/link_tip.obj"),
    ),
    (
        "models/hands/barrett_hand_urdf/meshes/collision/base_link_cylinder.obj",
        include_bytes!("../../models/hands/barrett_hand_urdf/meshes/collision/base_link_cylinder.obj"),
    ),
    (
        "models/hands/barrett_hand_urdf/meshes/collision/prox_link_cylinder.obj",
        include_bytes!("../../models/hands/barrett_hand_urdf/meshes/collision/prox_link_cylinder.obj"),
    ),
    ("models/hands/leap_hand_mjcf/assets/tip.obj", include_bytes!("../../models/hands/leap_hand_mjcf/assets/tip.obj")),
    (
        "models/hands/leap_hand_mjcf/assets/thumb_tip.obj",
        include_bytes!("../../models/hands/leap_hand_mjcf/assets/thumb_tip.obj"),
    ),
];

/// The embedded files of the bundled models, by their repository paths.
#[derive(Debug, Clone, Copy, Default)]
pub struct BundledFiles;

impl FileSource for BundledFiles {
    fn read(&self, path: &str, limit: usize) -> std::result::Result<Vec<u8>, String> {
        let p = normalize(path);
        let (_, b) = BUNDLED_FILES.iter().find(|(k, _)| *k == p).ok_or_else(|| "not embedded".to_string())?;
        if b.len() > limit {
            return Err(format!("the file is {} bytes, at most {limit} allowed", b.len()));
        }
        Ok(b.to_vec())
    }

    fn exists(&self, path: &str) -> bool {
        let p = normalize(path);
        BUNDLED_FILES.iter().any(|(k, _)| *k == p)
    }
}

/// The lookup of the bundled models' embedded files.
pub fn bundled_files() -> &'static dyn FileSource {
    &BundledFiles
}

/// The convex hull of the mesh file at `path`, scaled per axis by `scale` (the file's
/// units to mm), as MuJoCo collides mesh geoms: read through `files` (OBJ or STL, checked
/// as mesh objects are: size and triangle limits, finite coordinates, no degenerate
/// triangle). The error says why, for the importer's warning.
pub fn collision_hull(files: &dyn FileSource, path: &str, scale: &Vec3) -> std::result::Result<ClimbingHull, String> {
    let format = MeshFormat::from_path(path)
        .ok_or_else(|| "not an OBJ or STL file (collision meshes are read from OBJ and STL)".to_string())?;
    let bytes = files.read(path, limits::MAX_MESH_BYTES)?;
    let raw = read_mesh(&bytes, format, path).map_err(|e| e.to_string())?;
    let pts: Vec<_> = raw
        .vertices
        .iter()
        .map(|v| crate::mesh::to_p(&Vec3::new(v.x * scale.x, v.y * scale.y, v.z * scale.z)))
        .collect();
    ClimbingHull::from_points(&pts).map_err(|e| e.replace("the points are", "the mesh is").replace("their", "its"))
}

/// A collision mesh's hull, or why there is none.
type HullResult = std::result::Result<std::sync::Arc<ClimbingHull>, String>;

/// The mesh files of one import: collision meshes read once per file and scale (the
/// Allegro's four fingertips share one file), visual meshes looked for; what cannot be
/// had is a warning naming the element and the file.
pub(crate) struct MeshFiles<'a> {
    files: Option<&'a dyn FileSource>,
    hulls: HashMap<(String, [u64; 3]), HullResult>,
    missing: std::collections::HashSet<String>,
}

impl<'a> MeshFiles<'a> {
    pub(crate) fn new(files: Option<&'a dyn FileSource>) -> Self {
        MeshFiles { files, hulls: HashMap::new(), missing: Default::default() }
    }

    /// The convex hull of a collision mesh, or `None` with a warning (no lookup: `None`,
    /// silently, as without a file system nothing is checked).
    pub(crate) fn collision(
        &mut self,
        path: &str,
        scale: &Vec3,
        what: &str,
        warnings: &mut Vec<String>,
    ) -> Option<std::sync::Arc<ClimbingHull>> {
        let files = self.files?;
        let key = (path.to_string(), [scale.x.to_bits(), scale.y.to_bits(), scale.z.to_bits()]);
        let first = !self.hulls.contains_key(&key);
        let r = self
            .hulls
            .entry(key)
            .or_insert_with(|| collision_hull(files, path, scale).map(std::sync::Arc::new))
            .clone();
        match r {
            Ok(h) => Some(h),
            Err(e) => {
                let seen = if first { "" } else { " (as above)" };
                warnings.push(format!(
                    "{what}: collision mesh '{path}' cannot be used{seen}: {e}; the link closes by its segment"
                ));
                None
            }
        }
    }

    /// Looks for a visual mesh; a warning when it is not there (once per file).
    pub(crate) fn visual(&mut self, path: &str, what: &str, warnings: &mut Vec<String>) {
        if let Some(f) = self.files {
            if !f.exists(path) && self.missing.insert(path.to_string()) {
                warnings.push(format!("{what}: mesh file '{path}' not found; the link is drawn without it"));
            }
        }
    }
}
