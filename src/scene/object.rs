//! The object of a scene: through the contacts, or a solid (sphere, cube, cylinder, mesh),
//! its parsing (with the default placement for the hand), writing and mesh loading.

use super::{non_null, Scene};
use crate::error::{Error, Result};
use crate::json::{self, index, join};
use crate::limits;
use crate::math::{Mat3, Real, Vec3};
use serde_json::{json, Map, Value};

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

/// The hand of `scene` at its posture (zeros when `q` is absent), for placing a solid
/// given without a centre or size ([`crate::objects::default_placement`]).
fn placement_hand(scene: &Scene) -> Result<(crate::kinematics::HandModel, Vec<Real>)> {
    let model = crate::grasp::resolve_hand(&scene.hand)?;
    let q = scene.q.clone().unwrap_or_else(|| vec![0.0; model.nq()]);
    model.check_q(&q, "q")?;
    Ok((model, q))
}

/// Whether the object value `v` is a solid (sphere, cube, cylinder) without a centre or
/// without a size: one that [`parse_object`] places for the scene's hand.
pub(super) fn needs_placement(v: &Value) -> bool {
    let Some(obj) = v.as_object() else { return false };
    let solid = matches!(obj.get("shape").and_then(Value::as_str), Some("sphere" | "cube" | "cylinder"));
    solid && (non_null(obj.get("center")).is_none() || non_null(obj.get("size")).is_none())
}

/// `scene` supplies the hand, pose and posture for a solid's default centre and size.
pub(super) fn parse_object(v: &Value, path: &str, scene: &Scene) -> Result<ObjectSpec> {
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

pub(super) fn object_to_json(o: &ObjectSpec) -> Value {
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
