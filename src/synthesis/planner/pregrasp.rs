//! Where the pregrasps are: the hand defaults, the pregrasp offset, the finger centre and
//! the pregrasp poses (`SGgenerateCloud`, `SGevaluateOffset`).

use super::OffsetMode;
use crate::error::Result;
use crate::kinematics::HandModel;
use crate::math::{homogeneous, rot_x, rot_y, rot_z, rotation, translation, Mat3, Mat4, Real, Vec3};
use crate::scene::{Shape, Solid};
use crate::synthesis::close::{closing_directions, closing_start, default_active_joints, half_closed};
use std::f64::consts::PI;

/// Where a pregrasp puts the object's centre before its random turn about it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PregraspTarget {
    /// On the wrist's `-z` at the object's radius plus `D` (the toolbox's rule; its hands'
    /// palms face `-z`), shifted in the wrist's x-y plane to the finger centre when
    /// [`HandDefaults::centering`].
    WristAxis,
    /// At the hand's [`grasp_point`] backed off by `D`: robot descriptions, whose palms
    /// face wherever their authors put them.
    GraspPoint,
}

/// The toolbox's planner settings of a hand, or the defaults for other hands.
#[derive(Debug, Clone, PartialEq)]
pub struct HandDefaults {
    /// Closing joints (nq).
    pub active: Vec<bool>,
    /// Where the pregrasps put the object.
    pub target: PregraspTarget,
    /// `D`, for [`HandDefaults::target`].
    pub distance: Real,
    /// Initial posture (nq).
    pub q_init: Vec<Real>,
    /// Centre the pregrasps on the fingers ([`PlannerOptions::centering`]).
    pub centering: bool,
    /// The pregrasp offset.
    pub offset: OffsetMode,
    /// Where they come from, e.g. `"toolbox (3Fingered)"` or `"default (10% of hand size)"`.
    pub source: String,
}

/// The largest reach from the wrist: `max_j |p_j| + sum of the finger's link lengths`.
pub fn hand_size(model: &HandModel) -> Real {
    model
        .fingers
        .iter()
        .map(|f| translation(&f.base).norm() + f.links.iter().map(|l| l.length()).sum::<Real>())
        .fold(0.0, Real::max)
}

/// The planner defaults of `model` (see the module docs); `scene_q` is the scene's
/// posture (when `None`: zeros, clamped into the joint limits for a robot description).
pub fn hand_defaults(model: &HandModel, scene_q: Option<&[Real]>) -> Result<HandDefaults> {
    hand_defaults_with(model, scene_q, None)
}

/// [`hand_defaults`] when the planner's `centering` is given: on a robot description
/// `Some(_)` asks for the other hands' rule ([`PregraspTarget::WristAxis`] with `D` = 10%
/// of the hand size) instead of its grasp point; on the other hands it only sets
/// [`HandDefaults::centering`].
pub fn hand_defaults_with(
    model: &HandModel,
    scene_q: Option<&[Real]>,
    centering: Option<bool>,
) -> Result<HandDefaults> {
    let nq = model.nq();
    let mut q_init = match scene_q {
        Some(q) => {
            model.check_q(q, "q")?;
            q.to_vec()
        }
        // A robot description's joints may not all reach zero (a thumb's rotation):
        // its open posture is zero clamped into each joint's limits.
        None if model.kind == "robot" => model
            .limits
            .iter()
            .map(|&(lo, hi)| if lo <= hi { 0.0f64.clamp(lo, hi) } else { 0.0 })
            .chain(std::iter::repeat(0.0))
            .take(nq)
            .collect(),
        None => vec![0.0; nq],
    };
    let mut target = PregraspTarget::WristAxis;
    let ten_percent = || (0.1 * hand_size(model), "default (D = 10% of the hand size)".to_string());
    let (distance, source) = match model.kind.as_str() {
        "Paradigmatic" if nq == 20 => {
            q_init = vec![0.0; nq];
            q_init[0] = 2.0 * PI / 3.0;
            q_init[16] = -PI / 12.0;
            (5.0, "toolbox (Paradigmatic)".to_string())
        }
        "3Fingered" => (25.0, "toolbox (3Fingered)".to_string()),
        "DLR" => (10.0, "toolbox (DLR)".to_string()),
        "Modular" => (20.0, "toolbox (Modular)".to_string()),
        "robot" if centering.is_some() => ten_percent(),
        "robot" => {
            target = PregraspTarget::GraspPoint;
            (0.0, "robot description (D = 0: the object where its default placement puts it)".to_string())
        }
        _ => ten_percent(),
    };
    let active = default_active_joints(model, &Mat4::identity(), &q_init)?;
    // The toolbox's placement for its hand types; for the others (and Modular, whose
    // fingers the toolbox offset moves past the object) no offset and centring.
    let toolbox_placement = matches!(model.kind.as_str(), "Paradigmatic" | "3Fingered" | "DLR");
    let (offset, centre) = if toolbox_placement { (OffsetMode::Toolbox, false) } else { (OffsetMode::None, true) };
    let centering = centering.unwrap_or(centre);
    Ok(HandDefaults { active, target, distance, q_init, centering, offset, source })
}

/// The x-y part (wrist frame) of the mean fingertip of `model` at the half-closed
/// posture: every closing joint halfway from `q_init` (a robot description's clamped
/// into its limits, as closing clamps it) to its limit in the closing direction (the
/// sign of `step` times the joint's [`closing_directions`]).
pub fn finger_centre(model: &HandModel, q_init: &[Real], active: &[bool], step: Real) -> Result<Vec3> {
    model.check_q(q_init, "q")?;
    let q_init = closing_start(model, q_init);
    let directions = closing_directions(model, &Mat4::identity(), &q_init)?;
    let stepped: Vec<Real> = directions.iter().map(|d| d * step.signum()).collect();
    let q = half_closed(model, &q_init, active, &stepped);
    let tips = model.kinematics(&Mat4::identity(), &q)?.fingertips();
    let c = tips.iter().fold(Vec3::zeros(), |a, b| a + b) / tips.len().max(1) as Real;
    Ok(Vec3::new(c.x, c.y, 0.0))
}

/// Where a robot description's pregrasps put the object's centre (wrist frame, mm): where
/// [`crate::objects::default_placement`] puts a solid of the object's shape (a sphere for a
/// mesh) in the hand open at `q_init`, between its fingers and against its palm, backed
/// off from the wrist along the way to that point by `distance` plus the amount by which
/// `solid`'s bounding radius exceeds the placed solid's. The toolbox's rule (the object on
/// the wrist's `-z`) suits its own hands, whose palms face `-z`; a description's palm
/// faces wherever its file says.
pub fn grasp_point(model: &HandModel, q_init: &[Real], solid: &Solid, distance: Real) -> Result<Vec3> {
    let shape = if solid.shape == Shape::Mesh { Shape::Sphere } else { solid.shape };
    let placed = crate::objects::default_placement(model, &Mat4::identity(), q_init, shape)?;
    let away = placed.center.try_normalize(1e-9).unwrap_or_else(|| -Vec3::z());
    let excess = (solid.radius() - placed.solid(shape).radius()).max(0.0);
    Ok(placed.center + away * (distance + excess))
}

/// `SGevaluateOffset`: the mean of `R_j p_j` over the finger bases (wrist frame).
pub fn evaluate_offset(model: &HandModel) -> Vec3 {
    let n = model.fingers.len().max(1) as Real;
    model.fingers.iter().map(|f| rotation(&f.base) * translation(&f.base)).fold(Vec3::zeros(), |a, b| a + b) / n
}

/// The model with every finger base right-multiplied by `T(offset)`.
pub fn apply_offset(model: &HandModel, offset: &Vec3) -> HandModel {
    let t = homogeneous(&Mat3::identity(), offset);
    let mut m = model.clone();
    for f in &mut m.fingers {
        f.base *= t;
    }
    m
}

/// The toolbox's pregrasp for angles `(ax, ay, az)`: `[Rx(ax) Ry(ay) Rz(az), center] *
/// Tz(distance)` (`SGgenerateCloud`), `world_from_wrist`.
pub fn pregrasp_pose(center: &Vec3, distance: Real, ax: Real, ay: Real, az: Real) -> Mat4 {
    pose_from_rotation(center, distance, &(rot_x(ax) * rot_y(ay) * rot_z(az)))
}

pub(super) fn pose_from_rotation(center: &Vec3, distance: Real, r: &Mat3) -> Mat4 {
    homogeneous(r, &(center + r * Vec3::new(0.0, 0.0, distance)))
}

/// A uniform random rotation from three uniforms in `[0, 1)` (Shoemake).
pub(super) fn uniform_rotation(u1: Real, u2: Real, u3: Real) -> Mat3 {
    let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
    let (t1, t2) = (2.0 * PI * u2, 2.0 * PI * u3);
    let q = nalgebra::Quaternion::new(b * t2.cos(), a * t1.sin(), a * t1.cos(), b * t2.sin());
    nalgebra::UnitQuaternion::from_quaternion(q).to_rotation_matrix().into_inner()
}
