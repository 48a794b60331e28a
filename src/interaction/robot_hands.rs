//! The page's robot hands: the bundled models (`robot::BUNDLED`) as a gallery, the scene a
//! chosen or opened description starts from (a default posture and a contact at every
//! fingertip), the visual meshes a hand's drawing needs, and a mesh object placed where
//! the open hand can close on it. The page calls these through `web::page` instead of
//! recomputing any of it.

use serde::Serialize;
use serde_json::{json, Value};

use crate::grasp::{resolve_hand, Grasp};
use crate::kinematics::HandModel;
use crate::math::Real;
use crate::mesh::{MeshFormat, MeshGeometry};
use crate::robot::{self, Format};
use crate::scene::{HandSpec, Scene, Shape};
use crate::{Error, Result};

/// The fraction of the way from zero (clamped to the limits) to each joint's upper limit
/// that the default posture of a robot hand takes: a slightly flexed hand, so that its
/// fingertips face each other and the fingertip grasp is not singular.
pub const DEFAULT_FLEXION: Real = 0.25;

/// One bundled hand of the gallery.
#[derive(Debug, Clone, Serialize)]
pub struct BundledHand {
    /// The format (`urdf`, `mjcf`).
    pub format: &'static str,
    /// The page's label (`Allegro (URDF)`).
    pub label: String,
    /// `robot::BUNDLED`'s name (`allegro_right`).
    pub name: &'static str,
    /// Movable joints.
    pub nq: usize,
    pub fingers: usize,
    /// The path a scene names it by (`models/hands/...`).
    pub path: &'static str,
}

/// The page's label of a bundled model.
fn label(name: &str, format: Format) -> String {
    let base = match name.split('_').next().unwrap_or(name) {
        "allegro" => "Allegro",
        "barrett" => "Barrett",
        "leap" => "LEAP",
        other => other,
    };
    format!("{base} ({})", format.key().to_uppercase())
}

/// The bundled hands, in `robot::BUNDLED`'s order, with their sizes (each imported once).
pub fn bundled() -> Result<Vec<BundledHand>> {
    robot::BUNDLED
        .iter()
        .map(|&(name, format, path, _)| {
            let model = resolve_hand(&robot_spec(format, Some(path), None)?)?;
            Ok(BundledHand {
                format: format.key(),
                label: label(name, format),
                name,
                nq: model.nq(),
                fingers: model.fingers.len(),
                path,
            })
        })
        .collect()
}

/// The scene format's robot hand `{"urdf" | "mjcf": path, "text"?}`, parsed (imported).
fn robot_spec(format: Format, path: Option<&str>, text: Option<&str>) -> Result<HandSpec> {
    let mut hand = serde_json::Map::new();
    hand.insert(format.key().into(), json!(path));
    if let Some(t) = text {
        hand.insert("text".into(), json!(t));
    }
    Ok(Scene::from_value(&json!({ "version": 1, "hand": hand }))?.hand)
}

/// The default posture of a robot hand: each joint [`DEFAULT_FLEXION`] of the way from
/// zero (clamped to its limits) to its upper limit.
pub fn default_posture(model: &HandModel) -> Vec<Real> {
    model
        .limits
        .iter()
        .map(|&(a, b)| {
            let (lo, hi) = (a.min(b), a.max(b));
            let zero = 0.0_f64.clamp(lo, hi);
            zero + DEFAULT_FLEXION * (hi - zero)
        })
        .collect()
}

/// The scene a robot hand starts from: the hand, its default posture
/// ([`default_posture`]) and a hard-finger contact at every fingertip.
pub fn hand_scene(hand: HandSpec) -> Result<Scene> {
    let model = resolve_hand(&hand)?;
    let mut scene = super::page_defaults::tips_scene(hand)?;
    scene.q = Some(default_posture(&model));
    Ok(scene)
}

/// [`hand_scene`] of bundled model `name` (`robot::BUNDLED`, by name or path).
pub fn bundled_scene(name: &str) -> Result<Scene> {
    let (_, format, path, _) = robot::bundled_by_path(name).ok_or_else(|| {
        let names = robot::BUNDLED.iter().map(|b| b.0).collect::<Vec<_>>().join(", ");
        Error::field("hand", format!("no bundled hand '{name}' (expected one of: {names})"))
    })?;
    hand_scene(robot_spec(format, Some(path), None)?)
}

/// The format of a description by its file name (`.urdf`; `.xml`/`.mjcf`), or by its
/// root element when the name does not tell (`<robot>` is URDF, `<mujoco>` MJCF).
pub fn format_of(file: &str, text: &str) -> Result<Format> {
    let lower = file.to_ascii_lowercase();
    if lower.ends_with(".urdf") {
        return Ok(Format::Urdf);
    }
    if lower.ends_with(".mjcf") {
        return Ok(Format::Mjcf);
    }
    let head: String = text.chars().take(4096).collect();
    match (head.find("<robot"), head.find("<mujoco")) {
        (Some(_), None) => Ok(Format::Urdf),
        (None, Some(_)) => Ok(Format::Mjcf),
        (Some(a), Some(b)) => Ok(if a < b { Format::Urdf } else { Format::Mjcf }),
        (None, None) => Err(Error::field("hand", format!("{file}: neither a URDF (<robot>) nor an MJCF (<mujoco>)"))),
    }
}

/// [`hand_scene`] of a description the user opened (or the page fetched from `source`,
/// a file name or an `https:` URL): the scene carries the text (`hand.text`), so that a
/// share link carries the hand.
pub fn opened_scene(source: &str, text: &str) -> Result<Scene> {
    let format = format_of(source, text)?;
    hand_scene(robot_spec(format, Some(source), Some(text))?)
}

/// Where a robot hand comes from (the hand panel's note, the page's mesh look-up).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RobotSource {
    /// `robot::BUNDLED`'s name when the description is a bundled model.
    pub bundled: Option<&'static str>,
    pub format: &'static str,
    /// The description's text travels with the scene (an opened or fetched hand).
    pub inline: bool,
    /// The path (file name, `models/hands/...`, or URL) the scene gives.
    pub path: Option<String>,
    /// The visual mesh files the drawing needs (as the description names them, resolved
    /// against its directory), each once, in the order of the links.
    pub visual_meshes: Vec<String>,
}

impl RobotSource {
    /// The source of a robot hand (`None` for the DH hands).
    pub fn of(hand: &HandSpec, g: &Grasp) -> Option<RobotSource> {
        let HandSpec::Robot(spec) = hand else { return None };
        let bundled = match &spec.text {
            None => spec.path.as_deref().and_then(robot::bundled_by_path).map(|b| b.0),
            Some(_) => None,
        };
        Some(RobotSource {
            bundled,
            format: spec.format.key(),
            inline: spec.text.is_some(),
            path: spec.path.clone(),
            visual_meshes: crate::viz::robot::visual_mesh_files(g),
        })
    }
}

/// The mesh file format of a file name (`.obj`, `.stl`).
pub fn mesh_format(file: &str) -> Result<MeshFormat> {
    MeshFormat::from_path(file)
        .ok_or_else(|| Error::field("object.format", format!("{file}: not an OBJ or STL file (by its name)")))
}

/// A mesh object from a file's bytes, for the scene of `scene`: the scene format's
/// `object` `{"shape": "mesh", "text", "format", "scale", "center", "rotation"}`, placed
/// where [`crate::objects::default_placement`] puts a sphere for the hand at its posture
/// and scaled so that the mesh's radius about its file's origin is that sphere's radius.
/// A binary STL is carried as ASCII STL text (the scene format's `text`). Errors name
/// the file (and the line or triangle of a bad mesh).
pub fn mesh_object(file: &str, bytes: &[u8], scene: &Scene) -> Result<Value> {
    let format = mesh_format(file)?;
    let raw = crate::mesh::read::read_mesh(bytes, format, file)?;
    let text = match std::str::from_utf8(bytes) {
        Ok(t) if format == MeshFormat::Obj || t.trim_start().starts_with("solid") => t.to_string(),
        _ => crate::mesh::to_ascii_stl(&raw, file),
    };
    let geometry = MeshGeometry::new(raw, file)?;
    let model = resolve_hand(&scene.hand)?;
    let q = scene.q.clone().unwrap_or_else(|| vec![0.0; model.nq()]);
    let p = crate::objects::default_placement(&model, &scene.pose, &q, Shape::Sphere)?;
    let radius = p.size.first().copied().unwrap_or(1.0);
    let scale = if geometry.radius() > 0.0 { radius / geometry.radius() } else { 1.0 };
    let r = p.rotation;
    let rotation = [0, 1, 2].map(|i| [r[(i, 0)], r[(i, 1)], r[(i, 2)]]);
    Ok(json!({
        "shape": "mesh",
        "text": text,
        "format": format.name(),
        "scale": scale,
        "center": [p.center.x, p.center.y, p.center.z],
        "rotation": rotation,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_gallery_lists_every_bundled_hand_and_its_scene_has_fingertip_contacts() {
        let list = bundled().unwrap();
        assert_eq!(list.len(), robot::BUNDLED.len());
        assert_eq!(list[0].label, "Allegro (URDF)");
        assert_eq!(list[3].label, "LEAP (MJCF)");
        for b in &list {
            let scene = bundled_scene(b.name).unwrap();
            let r = crate::analyze(&scene).unwrap();
            assert_eq!(r.grasp.nq(), b.nq, "{}", b.name);
            assert_eq!(r.grasp.contacts.len(), b.fingers, "{}", b.name);
            let q = scene.q.as_ref().unwrap();
            for (i, (&v, &(lo, hi))) in q.iter().zip(&r.grasp.model.limits).enumerate() {
                assert!(lo.min(hi) <= v && v <= lo.max(hi), "{} joint {i}: {v} outside [{lo}, {hi}]", b.name);
            }
            assert!(q.iter().any(|&v| v != 0.0), "{}: a flexed posture", b.name);
            // The drawing needs the visual meshes the description names, placed by the links.
            let src = RobotSource::of(&scene.hand, &r.grasp).unwrap();
            // The sliders' names are the report's joint names, in q order.
            let session = crate::interaction::Session::open(scene.clone()).unwrap();
            assert_eq!(session.state().hand.joint_names, r.grasp.model.joint_names, "{}", b.name);
            assert_eq!(session.state().hand.robot.as_ref(), Some(&src));
            assert_eq!(src.bundled, Some(b.name));
            assert!(!src.visual_meshes.is_empty(), "{}", b.name);
            for m in &src.visual_meshes {
                assert!(std::path::Path::new(m).is_file(), "{}: {m} is a file of the repository", b.name);
            }
            let placed = crate::viz::robot::placed_visual_meshes(&r.grasp);
            assert!(placed.len() >= src.visual_meshes.len());
        }
        assert!(bundled_scene("shadow").unwrap_err().to_string().contains("allegro_right"));
    }

    #[test]
    fn an_opened_description_and_a_mesh_object() {
        let (_, _, path, text) = robot::BUNDLED[1];
        let s = opened_scene("my_hand.urdf", text).unwrap();
        let r = crate::analyze(&s).unwrap();
        let src = RobotSource::of(&s.hand, &r.grasp).unwrap();
        assert!(src.inline && src.bundled.is_none());
        assert_eq!(src.path.as_deref(), Some("my_hand.urdf"));
        assert!(!path.is_empty());
        assert_eq!(format_of("hand.xml", "<mujoco model='x'/>").unwrap(), Format::Mjcf);
        let e = opened_scene("x.txt", "hello").unwrap_err().to_string();
        assert!(e.contains("x.txt"), "{e}");
        let e = opened_scene("bad.urdf", "<robot name='r'><joint name='j' type='revolute'>").unwrap_err().to_string();
        assert!(e.contains("bad.urdf:"), "the file is named: {e}");
        // A binary STL becomes ASCII text; the object is placed by the engine and analyses.
        let raw = crate::mesh::icosphere(10.0, 1);
        let stl = crate::mesh::to_binary_stl(&raw);
        let obj = mesh_object("ball.stl", &stl, &s).unwrap();
        assert!(obj["text"].as_str().unwrap().starts_with("solid"));
        let p =
            crate::objects::default_placement(&r.grasp.model, &s.pose, s.q.as_ref().unwrap(), Shape::Sphere).unwrap();
        let scale = obj["scale"].as_f64().unwrap();
        assert!((scale * 10.0 - p.size[0]).abs() < 1e-6 * p.size[0], "{scale}");
        let mut v = s.to_value();
        v["object"] = obj;
        assert!(Scene::from_value(&v).is_ok());
        let e = mesh_object("ball.ply", &stl, &s).unwrap_err().to_string();
        assert!(e.contains("ball.ply"), "{e}");
        assert!(mesh_object("bad.obj", b"v 1 2\nf 1 2 3\n", &s).is_err());
    }

    #[test]
    fn a_robot_hand_opens_within_its_limits_and_a_default_solid_clears_its_collision_shapes() {
        use crate::synthesis::collide::Detector;
        use crate::synthesis::CloseOptions;
        for (name, ..) in robot::BUNDLED {
            let scene = bundled_scene(name).unwrap();
            let model = crate::analyze(&scene).unwrap().grasp.model;
            let q = crate::synthesis::planner::hand_defaults(&model, None).unwrap().q_init;
            for (i, (&x, &(lo, hi))) in q.iter().zip(&model.limits).enumerate() {
                assert!(lo <= x && x <= hi, "{name}: q[{i}] = {x} outside [{lo}, {hi}]");
            }
            // A mesh object is placed as the sphere. (A cylinder's length keeps the
            // fingertips' spread along its axis while its radius shrinks, so a hand whose
            // links cross that axis, the Barrett's, can keep touching it.)
            for shape in [Shape::Sphere, Shape::Cube] {
                let p = crate::objects::default_placement(&model, &scene.pose, &q, shape).unwrap();
                let solid = crate::scene::Solid {
                    shape,
                    center: p.center,
                    size: p.size.clone(),
                    rotation: p.rotation,
                    mesh: None,
                };
                let opts = CloseOptions::default();
                let d = Detector::new(&model, &solid, &opts).unwrap();
                assert!(d.has_shapes(), "{name} closes by its collision shapes");
                assert!(!d.shapes_within(&scene.pose, &q, 0.0), "{name}: the default {shape:?} touches the open hand");
            }
        }
    }
}
