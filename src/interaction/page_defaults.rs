//! Defaults the page proposes: a solid that fits inside the hand at its posture (chosen
//! when the user picks a shape), and the fingertip-contact scene of a newly chosen hand.

use serde_json::{json, Value};

use crate::grasp::{resolve_hand, Grasp};
use crate::math::{Real, Vec3};
use crate::scene::{HandSpec, Scene, Shape};
use crate::{Error, Result};

/// Distance from point `p` to the segment `a`–`b` (world frame, hand units): to the
/// nearest point `a + t (b - a)`, `t` clamped to [0, 1]; to `a` when the segment is a point.
pub fn point_segment_distance(p: &Vec3, a: &Vec3, b: &Vec3) -> Real {
    let ab = b - a;
    let l = ab.norm_squared();
    let t = if l > 0.0 { (ab.dot(&(p - a)) / l).clamp(0.0, 1.0) } else { 0.0 };
    (p - (a + ab * t)).norm()
}

/// The clearance of `c` inside the hand: its smallest distance to a link, the links being
/// the segments between consecutive points of each chain (`chains[f]`: finger `f`'s joint
/// positions, base first). `+inf` when there is no link.
pub fn clearance(c: &Vec3, chains: &[Vec<Vec3>]) -> Real {
    chains
        .iter()
        .flat_map(|pts| pts.windows(2).map(|w| point_segment_distance(c, &w[0], &w[1])))
        .fold(Real::INFINITY, Real::min)
}

/// What a default solid is computed from: the hand at its posture (world frame, hand
/// units).
#[derive(Debug, Clone, PartialEq)]
pub struct HandGeometry {
    /// Number of contacts of the grasp.
    pub contacts: usize,
    /// The object centre of `G` (the contacts' centroid or the scene's centre).
    pub object_center: Vec3,
    /// One point per finger.
    pub fingertips: Vec<Vec3>,
    /// Each finger's joint positions, base first (its links are the segments between them).
    pub chains: Vec<Vec<Vec3>>,
    /// Half the diagonal of the joints' bounding box (`viz::hand_extent`).
    pub hand_extent: Real,
}

impl HandGeometry {
    /// The geometry of an analysed grasp.
    pub fn of_grasp(g: &Grasp) -> HandGeometry {
        HandGeometry {
            contacts: g.contacts.len(),
            object_center: g.center,
            fingertips: g.kin.fingertips(),
            chains: (0..g.model.fingers.len()).map(|f| g.kin.joint_positions(f)).collect(),
            hand_extent: crate::viz::hand_extent(g),
        }
    }

    /// The geometry from a report (`syngrasp analyze`'s JSON: `contacts`, `object_center`,
    /// `fingertips`, `joints`) and the hand's extent (the page's state `hand_extent`).
    pub fn from_report(report: &Value, hand_extent: Real) -> Result<HandGeometry> {
        let point = |v: &Value, path: &str| -> Result<Vec3> {
            let a = v.as_array().filter(|a| a.len() == 3).ok_or_else(|| Error::field(path, "expected 3 numbers"))?;
            let mut p = Vec3::zeros();
            for (k, x) in a.iter().enumerate() {
                p[k] = x.as_f64().ok_or_else(|| Error::field(format!("{path}[{k}]"), "expected a number"))?;
            }
            Ok(p)
        };
        let points = |v: &Value, path: &str| -> Result<Vec<Vec3>> {
            let a = v.as_array().ok_or_else(|| Error::field(path, "expected an array of points"))?;
            a.iter().enumerate().map(|(i, p)| point(p, &format!("{path}[{i}]"))).collect()
        };
        let contacts =
            report["contacts"].as_array().ok_or_else(|| Error::field("contacts", "expected an array"))?.len();
        let chains = report["joints"].as_array().ok_or_else(|| Error::field("joints", "expected an array"))?;
        Ok(HandGeometry {
            contacts,
            object_center: point(&report["object_center"], "object_center")?,
            fingertips: points(&report["fingertips"], "fingertips")?,
            chains: chains
                .iter()
                .enumerate()
                .map(|(f, c)| points(c, &format!("joints[{f}]")))
                .collect::<Result<_>>()?,
            hand_extent,
        })
    }
}

/// How a default solid is sized from the clearance `c` of its centre (see
/// [`default_solid`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolidSizing {
    /// The sphere's radius `r` is this fraction of `c`.
    pub fill: Real,
    /// Below this fraction of the hand's extent (or when `c` is not finite: no links),
    /// `r` is `fallback` times the extent instead.
    pub min_fraction: Real,
    pub fallback: Real,
    /// Cube side, in units of `r`.
    pub cube_side: Real,
    /// Cylinder radius and height, in units of `r`.
    pub cylinder_radius: Real,
    pub cylinder_height: Real,
}

impl Default for SolidSizing {
    /// 98 % of the clearance (the solid touches no link, so closing the hand finds
    /// contacts); 15 % of the extent when the centre is on a link.
    fn default() -> Self {
        SolidSizing {
            fill: 0.98,
            min_fraction: 0.02,
            fallback: 0.15,
            cube_side: 1.6,
            cylinder_radius: 0.9,
            cylinder_height: 2.5,
        }
    }
}

/// A default solid: `shape`, centre and size (as the scene format's `object.size`), not
/// rotated.
#[derive(Debug, Clone, PartialEq)]
pub struct DefaultSolid {
    pub shape: Shape,
    pub center: Vec3,
    pub size: Vec<Real>,
}

impl DefaultSolid {
    /// The page's object (as the session's `set_object` takes it): `{"shape", "center",
    /// "size", "euler_deg": [0, 0, 0]}` (the scene format's object plus the rotation in
    /// degrees).
    pub fn to_json(&self) -> Value {
        json!({
            "shape": self.shape.name(),
            "center": [self.center.x, self.center.y, self.center.z],
            "size": self.size,
            "euler_deg": [0.0, 0.0, 0.0],
        })
    }
}

fn round_to(x: Real, digits: i32) -> Real {
    let s = 10f64.powi(digits);
    (x * s).round() / s
}

/// The centre of a default solid: the object centre when the grasp has contacts, else
/// the fingertips' centroid (the origin without fingers).
pub fn default_center(geo: &HandGeometry) -> Vec3 {
    if geo.contacts > 0 || geo.fingertips.is_empty() {
        return geo.object_center;
    }
    geo.fingertips.iter().sum::<Vec3>() / geo.fingertips.len() as Real
}

/// A solid of `shape` for the current grasp: at [`default_center`], as large as fits
/// inside the hand at its posture (`sizing`). The size is rounded to 0.1 and the centre
/// to 0.01 (hand units), so that the page's inputs show short numbers; the rounded
/// radius never exceeds the clearance by more than 0.05.
pub fn default_solid(shape: Shape, geo: &HandGeometry, sizing: &SolidSizing) -> DefaultSolid {
    let c = default_center(geo);
    let mut r = sizing.fill * clearance(&c, &geo.chains);
    if !(r.is_finite() && r > sizing.min_fraction * geo.hand_extent) {
        r = sizing.fallback * geo.hand_extent;
    }
    let size = match shape {
        Shape::Sphere => vec![r],
        Shape::Cube => vec![sizing.cube_side * r; 3],
        Shape::Cylinder => vec![sizing.cylinder_radius * r, sizing.cylinder_height * r],
        Shape::Mesh => vec![1.0],
    };
    DefaultSolid { shape, center: c.map(|x| round_to(x, 2)), size: size.into_iter().map(|x| round_to(x, 1)).collect() }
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

    fn v3(x: Real, y: Real, z: Real) -> Vec3 {
        Vec3::new(x, y, z)
    }

    #[test]
    fn distance_to_a_segment_clamps_to_its_ends() {
        let (a, b) = (v3(0.0, 0.0, 0.0), v3(10.0, 0.0, 0.0));
        // Beside the interior: the perpendicular distance.
        assert!((point_segment_distance(&v3(4.0, 3.0, 4.0), &a, &b) - 5.0).abs() < 1e-12);
        // Beyond either end: the distance to that end.
        assert!((point_segment_distance(&v3(13.0, 4.0, 0.0), &a, &b) - 5.0).abs() < 1e-12);
        assert!((point_segment_distance(&v3(-3.0, 0.0, 4.0), &a, &b) - 5.0).abs() < 1e-12);
        // A segment that is a point.
        assert!((point_segment_distance(&v3(1.0, 2.0, 2.0), &a, &a) - 3.0).abs() < 1e-12);
        assert_eq!(clearance(&a, &[]), Real::INFINITY);
        assert_eq!(clearance(&a, &[vec![b]]), Real::INFINITY, "one point is no link");
        let chains = vec![vec![v3(0.0, 5.0, 0.0), v3(10.0, 5.0, 0.0)], vec![v3(0.0, 0.0, 2.0), v3(0.0, 0.0, 9.0)]];
        assert!((clearance(&v3(5.0, 0.0, 0.0), &chains) - 5.0).abs() < 1e-12);
        assert!((clearance(&v3(0.0, 0.0, 0.0), &chains) - 2.0).abs() < 1e-12);
    }

    fn reference() -> crate::Report {
        crate::analyze(&crate::bench::reference_scene().unwrap()).unwrap()
    }

    #[test]
    fn report_geometry_equals_the_grasp_geometry() {
        let r = reference();
        let g = HandGeometry::of_grasp(&r.grasp);
        let from = HandGeometry::from_report(&r.to_value(), g.hand_extent).unwrap();
        assert_eq!(from.contacts, g.contacts);
        assert_eq!(from.chains.len(), g.chains.len());
        assert!((from.object_center - g.object_center).norm() < 1e-9);
        for (a, b) in from.chains.iter().flatten().zip(g.chains.iter().flatten()) {
            assert!((a - b).norm() < 1e-9);
        }
        let mut bad = r.to_value();
        bad["joints"][1][0] = json!([1, "x", 3]);
        assert_eq!(HandGeometry::from_report(&bad, 1.0).unwrap_err().path(), Some("joints[1][0][1]"));
    }

    #[test]
    fn default_sphere_fits_inside_the_hand() {
        let r = reference();
        let geo = HandGeometry::of_grasp(&r.grasp);
        assert!(geo.contacts > 0);
        let s = default_solid(Shape::Sphere, &geo, &SolidSizing::default());
        let clear = clearance(&s.center, &geo.chains);
        assert!((s.center - geo.object_center).norm() < 0.01, "centred at the object centre");
        assert_eq!(s.size.len(), 1);
        assert!(s.size[0] > 0.02 * geo.hand_extent && s.size[0] <= clear, "radius {} clearance {clear}", s.size[0]);
        assert!(s.size[0] > 0.9 * clear, "as large as fits: radius {} clearance {clear}", s.size[0]);
        let cube = default_solid(Shape::Cube, &geo, &SolidSizing::default());
        assert_eq!(cube.size.len(), 3);
        assert!((cube.size[0] - 1.6 * s.size[0]).abs() <= 0.15, "both rounded to 0.1");
        let cyl = default_solid(Shape::Cylinder, &geo, &SolidSizing::default());
        assert!(cyl.size[1] > cyl.size[0]);
        let o = s.to_json();
        assert_eq!(o["shape"], "sphere");
        assert_eq!(o["euler_deg"], json!([0.0, 0.0, 0.0]));
        let mut scene = crate::bench::reference_scene().unwrap();
        let solid = json!({ "shape": o["shape"], "center": o["center"], "size": o["size"] });
        scene.object = Scene::from_value(&json!({ "version": 1, "hand": {"model": "paradigmatic"}, "object": solid }))
            .unwrap()
            .object;
        crate::analyze(&scene).expect("the default sphere is a valid object");
    }

    #[test]
    fn without_contacts_the_centre_is_the_fingertips_centroid_and_on_a_link_the_size_falls_back() {
        let geo = HandGeometry {
            contacts: 0,
            object_center: v3(100.0, 100.0, 100.0),
            fingertips: vec![v3(0.0, 0.0, 0.0), v3(10.0, 0.0, 0.0)],
            // A link through the centroid (5, 0, 0).
            chains: vec![vec![v3(5.0, -5.0, 0.0), v3(5.0, 5.0, 0.0)]],
            hand_extent: 40.0,
        };
        let s = default_solid(Shape::Sphere, &geo, &SolidSizing::default());
        assert_eq!(s.center, v3(5.0, 0.0, 0.0));
        assert_eq!(s.size, vec![6.0], "15 % of the extent");
        let no_links = HandGeometry { chains: vec![], ..geo };
        assert_eq!(default_solid(Shape::Sphere, &no_links, &SolidSizing::default()).size, vec![6.0]);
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
