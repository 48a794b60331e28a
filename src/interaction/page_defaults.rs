//! Defaults the page proposes: a solid the open hand can close on (chosen when the user
//! picks a shape: [`crate::objects::default_placement`], the one placement policy of the
//! engine), and the fingertip-contact scene of a newly chosen hand.

use serde::{Serialize, Serializer};
use serde_json::{json, Value};

use crate::grasp::resolve_hand;
use crate::math::{euler_deg_from_rotation, Mat3, Real, Vec3};
use crate::report::ser;
use crate::scene::{HandSpec, Scene, Shape};
use crate::{Error, Result};

/// A default solid: `shape`, centre, size (as the scene format's `object.size`) and
/// rotation (`world_from_object`). Serialised as the page's object (as the session's
/// `set_object` takes it): `{"shape", "center", "size", "euler_deg"}`, the scene format's
/// object with the rotation as Euler angles in degrees, x then y then z.
#[derive(Debug, Clone, PartialEq)]
pub struct DefaultSolid {
    pub shape: Shape,
    pub center: Vec3,
    pub size: Vec<Real>,
    pub rotation: Mat3,
}

#[derive(Serialize)]
struct PageObject<'a> {
    shape: &'static str,
    #[serde(serialize_with = "ser::vec3")]
    center: Vec3,
    size: &'a [Real],
    euler_deg: [Real; 3],
}

impl Serialize for DefaultSolid {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        PageObject {
            shape: self.shape.name(),
            center: self.center,
            size: &self.size,
            euler_deg: euler_deg_from_rotation(&self.rotation),
        }
        .serialize(s)
    }
}

/// A solid of `shape` for `scene`'s hand at its posture and wrist pose, placed and sized by
/// [`crate::objects::default_placement`]: centred among the half-closed fingers, as large
/// as the open hand clears, so that closing the hand on it finds contacts. Errors name
/// the scene field (`q`, `object.shape` for a mesh).
pub fn default_solid(shape: Shape, scene: &Scene) -> Result<DefaultSolid> {
    let model = resolve_hand(&scene.hand)?;
    let q = scene.q.clone().unwrap_or_else(|| vec![0.0; model.nq()]);
    let p = crate::objects::default_placement(&model, &scene.pose, &q, shape)?;
    Ok(DefaultSolid { shape, center: p.center, size: p.size, rotation: p.rotation })
}

/// A shape by its scene-format name (`sphere`, `cube`, `cylinder`).
pub fn shape_named(name: &str) -> Result<Shape> {
    [Shape::Sphere, Shape::Cube, Shape::Cylinder].into_iter().find(|s| s.name() == name).ok_or_else(|| {
        Error::field("object.shape", format!("unknown shape '{name}' (expected sphere, cube or cylinder)"))
    })
}

/// The scene the page opens when a hand is chosen: the hand at its default posture, no
/// synergies, and a hard-finger contact at every fingertip (`examples::tips`), so that
/// there is a grasp to analyse at once. Errors name the hand field (`hand.model`,
/// `hand.fingers[1].dh`).
pub fn tips_scene(hand: HandSpec) -> Result<Scene> {
    let n = resolve_hand(&hand)?.fingers.len();
    let mut scene = Scene::new(hand);
    scene.contacts = crate::examples::tips(n);
    Ok(scene)
}

/// The hand of a hand file: a hand (`{"fingers": ...}`) or a scene carrying one (a
/// document with `version`), as the scene's `hand` field (errors name `hand...`).
pub fn hand_of_file(v: &Value) -> Result<HandSpec> {
    let hand = if v.get("version").is_some() { &v["hand"] } else { v };
    Ok(Scene::from_value(&json!({ "version": 1, "hand": hand }))?.hand)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::ContactPlace;

    #[test]
    fn the_default_solid_is_the_engines_placement_and_the_hand_closes_on_it() {
        let mut scene = tips_scene(HandSpec::Builtin("paradigmatic".into())).unwrap();
        scene.contacts.clear();
        let model = resolve_hand(&scene.hand).unwrap();
        let q = vec![0.0; model.nq()];
        for shape in [Shape::Sphere, Shape::Cube, Shape::Cylinder] {
            let d = default_solid(shape, &scene).unwrap();
            let p = crate::objects::default_placement(&model, &scene.pose, &q, shape).unwrap();
            assert_eq!((d.center, &d.size, d.rotation), (p.center, &p.size, p.rotation));
            // The page's object round trips through the scene format and a session closes on it.
            let mut s = crate::interaction::Session::open(scene.clone()).unwrap();
            let o = crate::interaction::ObjectEdit::from_json(&serde_json::to_string(&d).unwrap()).unwrap();
            s.set_object(&o).unwrap();
            let closed = s.close_hand(crate::interaction::CloseHand::Joints).unwrap();
            assert!(closed.fingers_in_contact >= 2, "{shape:?}: {closed:?}");
        }
        assert_eq!(default_solid(Shape::Mesh, &scene).unwrap_err().path(), Some("object.shape"));
    }

    #[test]
    fn tips_scene_puts_a_contact_on_every_fingertip() {
        let s = tips_scene(HandSpec::Builtin("three_fingered".into())).unwrap();
        assert_eq!(s.contacts.len(), 3);
        assert!(s.contacts.iter().enumerate().all(|(f, c)| c.finger == f && c.place == ContactPlace::Tip));
        let r = crate::analyze(&s).unwrap();
        assert_eq!(r.grasp.contacts.len(), 3);
        assert_eq!(tips_scene(HandSpec::Builtin("nope".into())).unwrap_err().path(), Some("hand.model"));
    }

    #[test]
    fn hand_file_is_a_hand_or_a_scene_with_one() {
        let hand = json!({ "name": "gripper", "fingers": [
            { "dh": [[0, 40, 0, 0], [0, 30, 0, 0]], "base": [[1, 0, 0, -20], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]] },
            { "dh": [[0, 40, 0, 0], [0, 30, 0, 0]], "base": [[-1, 0, 0, 20], [0, 1, 0, 0], [0, 0, -1, 0], [0, 0, 0, 1]] }] });
        let a = hand_of_file(&hand).unwrap();
        let b = hand_of_file(&json!({ "version": 1, "hand": hand, "contacts": [] })).unwrap();
        assert_eq!(a, b);
        assert_eq!(tips_scene(a).unwrap().contacts.len(), 2);
        assert!(hand_of_file(&json!([1, 2])).is_err());
        assert_eq!(
            tips_scene(HandSpec::Custom(json!({ "fingers": [{ "dh": "x" }] })))
                .unwrap_err()
                .path()
                .map(|p| p.starts_with("hand")),
            Some(true)
        );
    }

    #[test]
    fn shapes_by_name() {
        assert_eq!(shape_named("cube").unwrap(), Shape::Cube);
        assert_eq!(shape_named("none").unwrap_err().path(), Some("object.shape"));
    }
}
