//! Render-agnostic geometry of a scene and its analysis: plain segments, spheres, arrows,
//! cones, ellipsoids and meshes in the world frame, plus the camera, picking and angle
//! helpers of a 3-D view. The core never draws; the `web` module turns these into three-d
//! objects. Everything here is pure and tested natively.
//!
//! Drawing sizes follow the hand: [`link_scale`] (a fifth of the median link length)
//! sets radii, [`hand_extent`] (half the diagonal of the hand's bounding box) sets the
//! display length of normals, forces, cones and ellipsoids. Quantities that are not
//! lengths (forces, manipulability semi-axes) are drawn scaled to the hand, and the
//! scale is kept with the geometry so that the page can show the true numbers.
//!
//! - `drawables`: the shapes ([`Segment`], [`Ball`], [`Arrow`], [`Cone`], [`Ellipsoid`]),
//!   the [`Geometry`] of a hand and of a whole analysed scene ([`scene_geometry`],
//!   [`Layers`]);
//! - `picking`: rays against the links ([`link_lines`], [`ray_segment`], [`pick_link`]);
//! - `camera`: the orbiting camera ([`OrbitView`]);
//! - [`wrench_view`]: the wrench-space inset (sections, epsilon ball, worst direction);
//! - [`robot`]: a robot hand's visual meshes placed at the posture, and its collision
//!   primitives when the mesh files are not at hand;
//! - `palm`: the palm as the convex polygon through the finger bases ([`hand_palm`]).
//!
//! The page's Euler angles are in [`crate::math::rotation`].

mod camera;
mod drawables;
mod palm;
mod picking;
pub mod robot;
pub mod wrench_view;

pub use camera::OrbitView;
pub use drawables::{
    display_ellipsoid, ellipsoid_axes, frame_axes, ghost_geometry, hand_geometry, scene_geometry, AnalysisDrawing,
    Arrow, Ball, Cone, Ellipsoid, EllipsoidAxes, Geometry, Layers, LinkId, Role, Segment,
};
pub use palm::{framing_points, hand_palm, palm_mesh, palm_polygon, Palm, PalmOptions};
pub use picking::{link_lines, pick, pick_link, pick_surface, ray_segment, LinkLine, Pick, Picked, SurfacePick};

use crate::grasp::Grasp;
use crate::kinematics::HandModel;
use crate::math::Vec3;

/// A typical link length (median), so that drawing sizes follow the hand's units.
pub fn link_scale(g: &Grasp) -> f64 {
    model_link_scale(&g.model)
}

/// [`link_scale`] of a model: a fifth of the median link length (1 without links).
pub fn model_link_scale(model: &HandModel) -> f64 {
    let mut lens: Vec<f64> =
        model.fingers.iter().flat_map(|f| f.links.iter().map(|l| l.length())).filter(|l| *l > 1e-9).collect();
    if lens.is_empty() {
        return 1.0;
    }
    lens.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
    lens[lens.len() / 2] / 5.0
}

/// Half the diagonal of the bounding box of the hand's joint positions at its posture:
/// the length the display sizes of forces, cones and ellipsoids are relative to.
pub fn hand_extent(g: &Grasp) -> f64 {
    let pts: Vec<Vec3> = (0..g.model.fingers.len()).flat_map(|f| g.kin.joint_positions(f)).collect();
    let Some(first) = pts.first().copied() else { return 1.0 };
    let (lo, hi) = pts.iter().fold((first, first), |(lo, hi), p| (lo.inf(p), hi.sup(p)));
    let e = 0.5 * (hi - lo).norm();
    if e > 1e-9 {
        e
    } else {
        5.0 * link_scale(g)
    }
}

/// Scenes shared by the unit tests of the rooms.
#[cfg(test)]
mod test_scenes {
    use crate::grasp::Grasp;

    pub fn grasp(json: &str) -> Grasp {
        Grasp::from_scene(&crate::Scene::from_json(json).unwrap()).unwrap()
    }

    pub const TIPS5: &str = r#"{"version":1,"hand":{"model":"paradigmatic"},"synergies":"santello",
        "q":[0.3,0.2,0.2,0.1, 0,0.5,0.4,0.3, 0,0.6,0.4,0.3, 0,0.5,0.5,0.3, 0,0.4,0.4,0.3],
        "contacts":[{"finger":0,"tip":true},{"finger":1,"tip":true},{"finger":2,"tip":true},{"finger":3,"tip":true},{"finger":4,"tip":true}]}"#;
}
