//! Hands from robot descriptions: URDF (ROS) and MJCF (MuJoCo) files imported into the
//! engine's hand model (`shared/robot-hands.md`).
//!
//! The readers (`urdf`, `mjcf`) turn a document into a [`Description`]: links (bodies) with
//! their geometry and joints, each joint "a fixed transform, then a motion about (along)
//! an axis", everything in millimetres and radians. [`tree`] then builds the
//! [`HandModel`]: fingers are the root-to-leaf chains of movable joints, fixed joints are
//! merged into the transform that follows them (as Pinocchio's URDF reader merges fixed
//! joints into frames), and `q` keeps the document order of the movable joints.
//! [`export`] writes a hand model (the DH hands included) back as URDF or MJCF.

pub mod export;
pub mod files;
pub mod mjcf;
pub mod opened;
pub mod report;
pub mod tree;
pub mod urdf;

use crate::error::{Error, Result};
use crate::kinematics::HandModel;
use crate::math::{Mat3, Mat4, Real, Vec3};
use crate::mesh::climbing_hull::ClimbingHull;

/// Metres (the descriptions' unit) to millimetres (the engine's).
pub const MM_PER_M: Real = 1000.0;

/// The two description formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Urdf,
    Mjcf,
}

impl Format {
    /// The scene field naming a description of this format (`urdf`, `mjcf`).
    pub fn key(self) -> &'static str {
        match self {
            Format::Urdf => "urdf",
            Format::Mjcf => "mjcf",
        }
    }
}

/// A primitive of link geometry.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GeomKind {
    Box,
    Cylinder,
    Sphere,
    Capsule,
    /// MJCF `ellipsoid` (half axes in `size`).
    Ellipsoid,
    Mesh,
}

impl GeomKind {
    pub fn name(self) -> &'static str {
        match self {
            GeomKind::Box => "box",
            GeomKind::Cylinder => "cylinder",
            GeomKind::Sphere => "sphere",
            GeomKind::Capsule => "capsule",
            GeomKind::Ellipsoid => "ellipsoid",
            GeomKind::Mesh => "mesh",
        }
    }
}

/// One piece of a link's collision or visual geometry, in the link's frame, in mm.
///
/// `size` is in one convention for both formats: box = half extents `[x, y, z]`; sphere =
/// `[radius, 0, 0]`; cylinder and capsule = `[radius, half length, 0]` along the geom's z
/// axis (capsule: of the cylindrical part); ellipsoid = half axes `[x, y, z]`; mesh =
/// `[0, 0, 0]` (see `scale`).
#[derive(Debug, Clone, PartialEq)]
pub struct Geom {
    pub kind: GeomKind,
    /// `link_from_geom`.
    pub origin: Mat4,
    pub size: [Real; 3],
    /// The mesh file as the description names it, resolved against the description's
    /// directory and MJCF `meshdir`/`assetdir` (mesh geoms only).
    pub mesh: Option<String>,
    /// The mesh's scale (metres to mm included: a mesh in metres has `scale` 1000).
    pub scale: Vec3,
    /// A collision mesh's convex hull (in the geom's frame, mm, scaled), as MuJoCo collides
    /// mesh geoms; read at import through [`ImportOptions::files`]. `None` for primitives,
    /// visual meshes and a collision mesh that could not be read (a warning of the import;
    /// the link then closes by its segment).
    pub hull: Option<std::sync::Arc<ClimbingHull>>,
}

/// Checks the sizes of a collision primitive (positive, finite); the message says which.
pub(crate) fn check_collision_size(g: &Geom) -> std::result::Result<(), String> {
    let n = match g.kind {
        GeomKind::Box | GeomKind::Ellipsoid => 3,
        GeomKind::Sphere => 1,
        GeomKind::Cylinder | GeomKind::Capsule => 2,
        GeomKind::Mesh => 0,
    };
    let names = match g.kind {
        GeomKind::Cylinder | GeomKind::Capsule => ["radius", "length", ""],
        GeomKind::Sphere => ["radius", "", ""],
        _ => ["size x", "size y", "size z"],
    };
    for (k, name) in names.iter().enumerate().take(n) {
        let x = g.size[k];
        if !(x.is_finite() && x > 0.0) {
            return Err(format!(
                "a {} {} of {} mm (must be positive)",
                g.kind.name(),
                name,
                x * if k == 1 && n == 2 { 2.0 } else { 1.0 }
            ));
        }
    }
    Ok(())
}

/// A link (URDF `<link>`, MJCF `<body>`, or the frame between two joints of one MJCF body).
#[derive(Debug, Clone, PartialEq)]
pub struct LinkDesc {
    pub name: String,
    pub collision: Vec<Geom>,
    pub visual: Vec<Geom>,
    /// A frame made by the importer (between two joints of one MJCF body), not a named link.
    pub virtual_link: bool,
}

/// How a joint of a description moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    Fixed,
    Revolute,
    Prismatic,
}

/// A joint: `parent_from_child = origin * motion(q)`; the motion turns about (slides
/// along) `axis` (unit, joint frame) through `pivot` (joint frame, mm), by `q - q_ref`.
#[derive(Debug, Clone, PartialEq)]
pub struct JointDesc {
    pub name: String,
    pub kind: JointKind,
    /// Link indices.
    pub parent: usize,
    pub child: usize,
    pub origin: Mat4,
    pub axis: Vec3,
    pub pivot: Vec3,
    pub q_ref: Real,
    /// `[lower, upper]` (rad or mm).
    pub limits: (Real, Real),
    /// Where the joint is in its file (`file:line:column`), for messages.
    pub at: String,
}

/// A linear coupling `q[joint] = multiplier * q[other] + offset` (URDF `mimic`, MJCF
/// `<equality><joint>`), by joint name, as the file writes it (radians and metres);
/// `other = None` locks the joint at `offset`.
#[derive(Debug, Clone, PartialEq)]
pub struct Coupling {
    pub joint: String,
    pub other: Option<String>,
    pub multiplier: Real,
    pub offset: Real,
}

/// A robot description read from a file, before the tree is built.
#[derive(Debug, Clone, PartialEq)]
pub struct Description {
    pub name: String,
    pub links: Vec<LinkDesc>,
    /// Every joint in document order (movable and fixed).
    pub joints: Vec<JointDesc>,
    pub couplings: Vec<Coupling>,
    /// The root link's frame in the world as the file places it (MJCF: the root body's
    /// placement under `worldbody`; URDF: the identity).
    pub placement: Mat4,
    /// Index of the default root link.
    pub root: usize,
    /// Things that do not stop the import (a missing mesh, an ignored element).
    pub warnings: Vec<String>,
}

/// What the importer needs besides the text.
pub struct ImportOptions<'a> {
    /// The file name used in messages (`allegro_hand_right.urdf`).
    pub file: &'a str,
    /// The description's directory, to resolve mesh files (`""` = relative names kept).
    pub base_dir: &'a str,
    /// Where the files the description names are read (collision meshes, MJCF
    /// `<include>`s; visual meshes are looked for): the file system for the CLI, a map of
    /// names to bytes for the page and tests. `None`: no file is read (meshes are not
    /// checked, collision meshes have no hull, an `<include>` is an error).
    pub files: Option<&'a dyn files::FileSource>,
    /// The link (body) the hand hangs from, instead of the tree's root.
    pub root: Option<&'a str>,
    /// `(finger index or leaf link name, tip link name)`: a finger's tip where it is not
    /// its leaf link's origin.
    pub tips: &'a [(String, String)],
}

impl Default for ImportOptions<'_> {
    fn default() -> Self {
        ImportOptions { file: "description", base_dir: "", files: None, root: None, tips: &[] }
    }
}

/// A hand imported from a description: the model and the notes of the import.
#[derive(Debug, Clone, PartialEq)]
pub struct ImportedHand {
    pub model: HandModel,
    /// The root link's placement in the world given by the file (applied when the scene
    /// has no `pose`).
    pub placement: Mat4,
    pub warnings: Vec<String>,
}

/// Imports a description of either format into a hand model.
pub fn import(format: Format, text: &str, opts: &ImportOptions) -> Result<ImportedHand> {
    let field = format!("hand.{}", format.key());
    if text.len() > crate::limits::MAX_DESCRIPTION_BYTES {
        return Err(Error::field(
            field,
            format!(
                "{}: the description is {} bytes, at most {} allowed",
                opts.file,
                text.len(),
                crate::limits::MAX_DESCRIPTION_BYTES
            ),
        ));
    }
    let desc = match format {
        Format::Urdf => urdf::read(text, opts),
        Format::Mjcf => mjcf::read(text, opts),
    }
    .map_err(|m| Error::field(&field, m))?;
    tree::build(desc, opts).map_err(|m| Error::field(&field, m))
}

/// Parses XML, or says where it is malformed (`file:line:column: message`) or nested
/// deeper than [`crate::limits::MAX_XML_DEPTH`] elements.
pub(crate) fn parse_xml<'a>(text: &'a str, file: &str) -> std::result::Result<roxmltree::Document<'a>, String> {
    if let Some(at) = first_element_deeper_than(text, crate::limits::MAX_XML_DEPTH) {
        let line = text.as_bytes()[..at].iter().filter(|&&b| b == b'\n').count() + 1;
        return Err(format!(
            "{file}:{line}: elements nested deeper than {} (a robot description needs far fewer)",
            crate::limits::MAX_XML_DEPTH
        ));
    }
    let opts = roxmltree::ParsingOptions { allow_dtd: false, nodes_limit: 1 << 20 };
    roxmltree::Document::parse_with_options(text, opts).map_err(|e| {
        let p = e.pos();
        format!("{file}:{}:{}: malformed XML: {e}", p.row, p.col)
    })
}

/// The byte offset of the first start tag at a nesting depth above `limit`, `None` when
/// there is none. The parser and the readers descend recursively, so a deep enough file
/// (ten thousand nested frames fit in 150 KB) would exhaust the stack; this scan is flat.
/// Comments, CDATA sections, processing instructions and declarations are skipped, quoted
/// attribute values may hold `>`; what is malformed is left for the parser to report.
fn first_element_deeper_than(text: &str, limit: usize) -> Option<usize> {
    let b = text.as_bytes();
    let find =
        |from: usize, pat: &[u8]| b[from.min(b.len())..].windows(pat.len()).position(|w| w == pat).map(|k| from + k);
    let mut depth = 0usize;
    let mut i = 0;
    while let Some(k) = b[i..].iter().position(|&c| c == b'<') {
        let p = i + k;
        let rest = &b[p..];
        let skip_to = |end: &[u8]| find(p + 1, end).map(|e| e + end.len());
        let next = if rest.starts_with(b"<!--") {
            skip_to(b"-->")
        } else if rest.starts_with(b"<![CDATA[") {
            skip_to(b"]]>")
        } else if rest.starts_with(b"<?") {
            skip_to(b"?>")
        } else if rest.starts_with(b"<!") {
            skip_to(b">")
        } else if rest.starts_with(b"</") {
            depth = depth.saturating_sub(1);
            skip_to(b">")
        } else {
            // A start tag: its end is the first '>' outside quotes.
            let mut quote = None;
            let mut end = None;
            for (j, &c) in rest.iter().enumerate().skip(1) {
                match (quote, c) {
                    (None, b'"' | b'\'') => quote = Some(c),
                    (Some(q), _) if c == q => quote = None,
                    (None, b'>') => {
                        end = Some(j);
                        break;
                    }
                    _ => {}
                }
            }
            let end = end?;
            if rest[end - 1] != b'/' {
                depth += 1;
                if depth > limit {
                    return Some(p);
                }
            }
            Some(p + end + 1)
        };
        i = next?;
    }
    None
}

/// `file:line:column` of a node.
pub(crate) fn position(doc: &roxmltree::Document, node: roxmltree::Node, file: &str) -> String {
    let p = doc.text_pos_at(node.range().start);
    format!("{file}:{}:{}", p.row, p.col)
}

/// Reads `n` whitespace-separated numbers.
pub(crate) fn numbers(s: &str, n: usize, what: &str) -> std::result::Result<Vec<Real>, String> {
    let v: Vec<Real> = s
        .split_whitespace()
        .map(|t| t.parse::<Real>().map_err(|_| format!("{what}: '{t}' is not a number")))
        .collect::<std::result::Result<_, _>>()?;
    if v.len() != n {
        return Err(format!("{what}: expected {n} numbers, got {} ('{s}')", v.len()));
    }
    if let Some(x) = v.iter().find(|x| !x.is_finite() || x.abs() > crate::limits::MAX_MAGNITUDE) {
        return Err(format!("{what}: {x} is not a finite number of a sensible size"));
    }
    Ok(v)
}

pub(crate) fn vec3(v: &[Real]) -> Vec3 {
    Vec3::new(v[0], v[1], v[2])
}

pub(crate) use crate::math::{rot_x, rot_y, rot_z};

/// URDF roll-pitch-yaw: fixed axes x, y, z, `R = Rz(yaw) Ry(pitch) Rx(roll)`.
pub fn rpy(roll: Real, pitch: Real, yaw: Real) -> Mat3 {
    rot_z(yaw) * rot_y(pitch) * rot_x(roll)
}

/// A unit quaternion `w x y z` (normalised; MuJoCo normalises `quat`) as a rotation.
pub fn quat_wxyz(w: Real, x: Real, y: Real, z: Real) -> Option<Mat3> {
    let n = (w * w + x * x + y * y + z * z).sqrt();
    if n.is_nan() || n <= 1e-12 {
        return None;
    }
    let (w, x, y, z) = (w / n, x / n, y / n, z / n);
    Some(Mat3::new(
        1.0 - 2.0 * (y * y + z * z),
        2.0 * (x * y - w * z),
        2.0 * (x * z + w * y),
        2.0 * (x * y + w * z),
        1.0 - 2.0 * (x * x + z * z),
        2.0 * (y * z - w * x),
        2.0 * (x * z - w * y),
        2.0 * (y * z + w * x),
        1.0 - 2.0 * (x * x + y * y),
    ))
}

/// The rotation nearest to `m` (the orthogonal polar factor, closest in the Frobenius
/// norm), for the exporters: URDF `rpy` and MJCF `quat` hold rotations only, and a model's
/// frame may be one only to the precision of its typed entries (the DLR-HIT II's finger
/// bases, to 6.5e-7). Both formats are then written from this same rotation, so the URDF
/// and the MJCF of a hand describe the same kinematics. A matrix that is already a
/// rotation comes back to round-off. `None` when `m` is not finite or is singular (its
/// polar factor is not unique) or is a reflection (`det < 0`: no rotation is near it).
pub fn nearest_rotation(m: &Mat3) -> Option<Mat3> {
    if !m.iter().all(|x| x.is_finite()) || m.determinant() <= 0.0 {
        return None;
    }
    let svd = m.svd(true, true);
    let (u, v_t) = (svd.u?, svd.v_t?);
    let smin = svd.singular_values.iter().fold(Real::INFINITY, |a, &b| a.min(b));
    let smax = svd.singular_values.iter().fold(0.0, |a: Real, &b| a.max(b));
    if smin <= 1e-12 * smax {
        return None;
    }
    let r = u * v_t;
    // One Newton-Schulz step, `R (3I - R'R) / 2`, takes the SVD's round-off in R'R - I
    // (1.3e-15 on the DLR-HIT II's bases) to the last bit.
    let r = r * (Mat3::identity() * 3.0 - r.transpose() * r) * 0.5;
    // det(U V') = sign(det m) > 0 here, up to round-off.
    (r.determinant() > 0.0).then_some(r)
}

/// The rotation as a unit quaternion `w x y z` (for the exporters), `w >= 0`, branching on
/// the trace or the largest diagonal entry (as Shepperd's method): the component taken
/// from a square root is at least 1/2 and the others are off-diagonal sums over it, so
/// none is the square root of a difference near 0 (a few ulps for every rotation, where
/// the iterative extraction used before lost 2.2e-15). `r` is taken to be a rotation (the
/// exporter writes [`nearest_rotation`]s).
pub fn rotation_to_quat(r: &Mat3) -> [Real; 4] {
    let q = nalgebra::UnitQuaternion::from_rotation_matrix(&nalgebra::Rotation3::from_matrix_unchecked(*r));
    if q.w < 0.0 {
        [-q.w, -q.i, -q.j, -q.k]
    } else {
        [q.w, q.i, q.j, q.k]
    }
}

/// The rotation as URDF `rpy` (`R = Rz(y) Ry(p) Rx(r)`), well-conditioned everywhere
/// (M. Day, "Extracting Euler angles from a rotation matrix"): the pitch as an `atan2` of
/// `-r20` and `cos(pitch) = |(r00, r10)|` rather than the `asin` of `-r20`, whose error
/// grows as `1 / cos(pitch)` (2e-6 in the matrix near gimbal lock); the yaw from the
/// entries with the computed roll taken out, so roll and yaw stay consistent where only
/// their sum or difference is defined (gimbal lock: the roll comes out 0 or pi there).
/// `r` is taken to be a rotation.
pub fn rotation_to_rpy(r: &Mat3) -> [Real; 3] {
    let roll = r[(2, 1)].atan2(r[(2, 2)]);
    let pitch = (-r[(2, 0)]).atan2(r[(0, 0)].hypot(r[(1, 0)]));
    let (s, c) = roll.sin_cos();
    let yaw = (s * r[(0, 2)] - c * r[(0, 1)]).atan2(c * r[(1, 1)] - s * r[(1, 2)]);
    [roll, pitch, yaw]
}

/// The bundled robot hands (`models/hands/`): `(name, format, path in the repository,
/// text)`. Their texts are embedded, so scenes can name them in the page too.
pub const BUNDLED: [(&str, Format, &str, &str); 4] = [
    (
        "allegro_right",
        Format::Urdf,
        "models/hands/allegro_hand_urdf/allegro_hand_right.urdf",
        include_str!("../../models/hands/allegro_hand_urdf/allegro_hand_right.urdf"),
    ),
    (
        "barrett",
        Format::Urdf,
        "models/hands/barrett_hand_urdf/bhand_model.urdf",
        include_str!("../../models/hands/barrett_hand_urdf/bhand_model.urdf"),
    ),
    (
        "leap_right_urdf",
        Format::Urdf,
        "models/hands/leap_hand_urdf/leap_hand_right.urdf",
        include_str!("../../models/hands/leap_hand_urdf/leap_hand_right.urdf"),
    ),
    (
        "leap_right_mjcf",
        Format::Mjcf,
        "models/hands/leap_hand_mjcf/right_hand.xml",
        include_str!("../../models/hands/leap_hand_mjcf/right_hand.xml"),
    ),
];

/// The bundled description a scene path names: `models/hands/X` or any path ending in
/// `hands/X` (as `third_party/hands/X`), for a bundled `X`.
pub fn bundled_by_path(path: &str) -> Option<(&'static str, Format, &'static str, &'static str)> {
    let p = path.replace('\\', "/");
    let tail = |full: &str| full.strip_prefix("models/hands/").map(|t| t.to_string());
    BUNDLED.iter().copied().find(|(name, _, full, _)| {
        p == *full || p == *name || tail(full).is_some_and(|t| p.ends_with(&format!("hands/{t}")) || p == t)
    })
}

/// The name nearest to `name` among `names` (edit distance), for "did you mean" hints.
pub fn nearest<'a>(name: &str, names: impl Iterator<Item = &'a str>) -> Option<&'a str> {
    let key: Vec<char> = name.chars().take(crate::limits::MAX_NAME_LEN).collect();
    names
        .map(|n| {
            let b: Vec<char> = n.chars().take(crate::limits::MAX_NAME_LEN).collect();
            (crate::json::edit_distance(&key, &b), n)
        })
        .min_by_key(|&(d, _)| d)
        .map(|(_, n)| n)
}

#[cfg(test)]
mod tests;
