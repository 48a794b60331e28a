//! The closing joints and their directions: which joints close by default, which way each
//! steps, the posture closing starts from and the half-closed posture.

use crate::error::{Error, Result};
use crate::kinematics::{HandModel, JacobianConvention};
use crate::math::{rotation, translation, Mat4, Real, Vec3};

/// The default closing joints of a hand: a joint closes when its axis is parallel to the
/// axis of an adjacent joint of the same finger (a flexion pair), and a one-joint finger's
/// joint closes; the other joints (abduction/spread/rotation joints, whose axis is
/// perpendicular to their neighbours') keep their value. Axes are taken at the posture
/// `q` with the wrist at `pose`. This reproduces the toolbox's planner masks of the
/// Paradigmatic, 3Fingered, DLR and Modular hands (e.g. `[1 1 0 1 1 0 1 1]` for
/// 3Fingered, `[0 1 1 0 | 0 1 1 1 ...]` for Paradigmatic) and extends them to any hand.
/// The flags are in `q` order (through [`HandModel::q_map`]), as [`close_hand`](super::close_hand) reads them.
pub fn default_active_joints(model: &HandModel, pose: &Mat4, q: &[Real]) -> Result<Vec<bool>> {
    let kin = model.kinematics(pose, q)?;
    let mut active = vec![false; model.nq()];
    let mut e = 0;
    for (fi, f) in model.fingers.iter().enumerate() {
        let frames = kin.frames.get(fi).ok_or_else(|| Error::numerical("closing", "missing finger frames"))?;
        // Normalised: some built-in bases are orthonormal to a few digits only (DLR).
        let axes: Vec<Vec3> = f.links.iter().zip(frames).map(|(l, fr)| (rotation(fr) * l.axis).normalize()).collect();
        let n = axes.len();
        let parallel = |a: &Vec3, b: &Vec3| a.cross(b).norm() <= PARALLEL_TOL;
        for k in 0..n {
            let prev = k > 0 && parallel(&axes[k], &axes[k - 1]);
            let next = k + 1 < n && parallel(&axes[k], &axes[k + 1]);
            if let Some(flag) = active.get_mut(model.q_index(e)) {
                *flag = n == 1 || prev || next;
            }
            e += 1;
        }
    }
    Ok(active)
}

/// Whether `model` is a robot description (imported from URDF or MJCF): it names its
/// joints, which no DH hand does.
pub fn is_robot_description(model: &HandModel) -> bool {
    !model.joint_names.is_empty()
}

/// The posture closing starts from: a robot description's `q` clamped into its joint
/// limits (a description's zero may lie outside them, as the Allegro thumb's rotation,
/// and a joint outside its limits could not move), a DH hand's `q` as given (the
/// toolbox's).
pub fn closing_start(model: &HandModel, q: &[Real]) -> Vec<Real> {
    if !is_robot_description(model) {
        return q.to_vec();
    }
    q.iter()
        .zip(model.limits.iter().map(|&l| Some(ordered(l))).chain(std::iter::repeat(None)))
        .map(|(&x, l)| match l {
            Some((lo, _)) if x < lo => lo,
            Some((_, hi)) if x > hi => hi,
            _ => x,
        })
        .collect()
}

/// The direction (`+1` or `-1`, nq values in `q` order) in which each joint closes at the
/// posture `q` with the wrist at `pose`: a joint's step is `direction * step`.
///
/// A DH hand closes every joint by `+step` (the toolbox's convention: its hands flex
/// towards positive angles). A robot description's flexion sign is its file's choice, so
/// the direction is taken from the kinematics. The grasp centre `c` is the centroid of the
/// fingertips and the palm (the mean of the finger bases). The points a joint moves are
/// the frame origins after it in its finger (fingertip included) and the centres of the
/// collision shapes of the links it carries (a finger whose last joint sits at its leaf
/// moves its fingertip's shapes only). The joint closes in the sign that makes them
/// approach `c`, i.e. that decreases `sum |p - c|^2`: the sign of
/// `cos = -sum v(p) . (p - c) / sum |v(p)| |p - c|`, `v(p)` the velocity of `p` per unit
/// of the joint. The centre lies between the fingertips, towards the palm, so this is the
/// sign of curling the finger in whatever sign the file gives its flexion.
///
/// When `|cos|` is below [`DECISIVE`] the points move nearly perpendicular to the way to
/// `c`: a flat open hand (the Barrett's fingers at zero, straight in the palm's plane) is
/// mirror-symmetric about its plane as far as its joint frames go, and they do not tell the
/// palm's side. The joint then closes towards its farther limit from `q` (a finger flexes
/// farther than it extends: the Barrett's `[-2.44, 0]` from 0 closes by `-step`), and by
/// `+step` when both are as far.
pub fn closing_directions(model: &HandModel, pose: &Mat4, q: &[Real]) -> Result<Vec<Real>> {
    model.check_q(q, "q")?;
    let nq = model.nq();
    if !is_robot_description(model) {
        return Ok(vec![1.0; nq]);
    }
    if model.limits.len() != nq {
        return Err(Error::field("hand.limits", format!("expected {nq} joint limits, got {}", model.limits.len())));
    }
    let kin = model.kinematics(pose, q)?;
    let tips = kin.fingertips();
    let bases: Vec<Vec3> = kin.frames.iter().filter_map(|fr| fr.first().map(translation)).collect();
    if tips.is_empty() || bases.is_empty() {
        return Ok(vec![1.0; nq]);
    }
    let palm = bases.iter().fold(Vec3::zeros(), |a, b| a + b) / bases.len() as Real;
    let centre = tips.iter().fold(palm, |a, b| a + b) / (tips.len() + 1) as Real;
    // The moving points, each with the finger link that carries it.
    let mut points: Vec<(usize, usize, Vec3)> = vec![];
    for (f, finger) in model.fingers.iter().enumerate() {
        let origins = kin.joint_positions(f);
        points.extend((1..=finger.n_joints()).filter_map(|i| Some((f, i - 1, *origins.get(i)?))));
    }
    for (i, nl) in model.links.iter().enumerate() {
        let (Some((f, l)), Some(frame)) = (nl.attach, kin.named_link_frame(model, i)) else { continue };
        for g in &nl.collision {
            let local = g.hull.as_ref().filter(|h| !h.points().is_empty()).map_or(Vec3::zeros(), |h| {
                h.points().iter().fold(Vec3::zeros(), |a, b| a + crate::mesh::from_p(*b)) / h.points().len() as Real
            });
            points.push((f, l, (frame * g.origin * local.push(1.0)).xyz()));
        }
    }
    // Per joint: sum of v . (p - c) and of |v| |p - c|.
    let mut score = vec![(0.0, 0.0); nq];
    for (f, link, p) in points {
        let to_p = p - centre;
        for (col, v, _) in kin.point_jacobian_columns_with(model, f, link, &p, JacobianConvention::Derivative) {
            if let Some(s) = score.get_mut(col) {
                s.0 -= v.dot(&to_p);
                s.1 += v.norm() * to_p.norm();
            }
        }
    }
    Ok(score
        .into_iter()
        .zip(q.iter().zip(&model.limits))
        .map(|((s, scale), (&x, &l))| {
            if scale > 0.0 && s.abs() >= DECISIVE * scale {
                s.signum()
            } else {
                let (lo, hi) = ordered(l);
                if x - lo > hi - x {
                    -1.0
                } else {
                    1.0
                }
            }
        })
        .collect())
}

/// The smallest `|cos|` (see [`closing_directions`]) at which the posture decides a
/// robot joint's closing direction: the points' motion at least about 11.5 degrees away
/// from perpendicular to the way to the grasp centre. The bundled hands' closing joints
/// give 0.35-1 where the finger is flexed or bent towards the palm, at most 0.1 where it is
/// straight in the palm's plane (the fingers at zero, the Barrett's middle joints).
pub const DECISIVE: Real = 0.2;

/// Two joint axes count as parallel when the sine of their angle is at most this.
pub const PARALLEL_TOL: Real = 1e-6;

pub(super) fn ordered(l: (Real, Real)) -> (Real, Real) {
    (l.0.min(l.1), l.0.max(l.1))
}

/// The end of the joint interval `limits` (either order) that a joint stepping in
/// `direction` (`+1` or `-1`) closes towards.
pub fn closing_limit(limits: (Real, Real), direction: Real) -> Real {
    let (lo, hi) = ordered(limits);
    if direction > 0.0 {
        hi
    } else {
        lo
    }
}

/// The half-closed posture: every `active` joint of `q` halfway to its [`closing_limit`]
/// in `directions` (nq each, `q` order), the others as they are. The placement of default
/// objects and the planner's finger centre are taken there.
pub fn half_closed(model: &HandModel, q: &[Real], active: &[bool], directions: &[Real]) -> Vec<Real> {
    q.iter()
        .zip(active.iter().zip(directions))
        .zip(&model.limits)
        .map(|((&x, (&a, &d)), &l)| if a { x + 0.5 * (closing_limit(l, d) - x) } else { x })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::{import, Format, ImportOptions};
    use crate::scene::{Shape, Solid};
    use crate::synthesis::close::{close_hand, CloseOptions};

    fn urdf(text: &str) -> HandModel {
        import(Format::Urdf, text, &ImportOptions::default()).unwrap().model
    }

    fn revolute(name: &str, parent: &str, child: &str, xyz: &str, axis: &str, limits: &str) -> String {
        format!(
            r#"<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>
            <origin xyz="{xyz}"/><axis xyz="{axis}"/><limit {limits}/></joint>"#
        )
    }

    #[test]
    fn active_flags_follow_q_order_when_the_document_order_is_not_the_chains() {
        // One finger: a spread joint (about z) then two flexion joints (about y), with its
        // second joint written first in the file and a one-joint finger after them.
        let lim = r#"lower="-1" upper="1""#;
        let text = format!(
            r#"<robot name="p"><link name="palm"/><link name="a0"/><link name="a1"/><link name="a2"/>
            <link name="atip"/><link name="b0"/><link name="btip"/>{}{}{}{}
            <joint name="at" type="fixed"><parent link="a2"/><child link="atip"/><origin xyz="0 0 0.03"/></joint>
            <joint name="bt" type="fixed"><parent link="b0"/><child link="btip"/><origin xyz="0 0 0.05"/></joint></robot>"#,
            revolute("flex1", "a0", "a1", "0 0 0.01", "0 1 0", lim),
            revolute("spread", "palm", "a0", "0 0 0", "0 0 1", lim),
            revolute("flex2", "a1", "a2", "0 0 0.04", "0 1 0", lim),
            revolute("single", "palm", "b0", "0.05 0 0", "0 1 0", lim),
        );
        let model = urdf(&text);
        assert_eq!(model.joint_names, ["flex1", "spread", "flex2", "single"]);
        assert_eq!(model.q_map, [1, 0, 2, 3], "the chain's spread joint is q[1]");
        let active = default_active_joints(&model, &Mat4::identity(), &[0.0; 4]).unwrap();
        // By name: the flexion joints and the one-joint finger close, the spread does not.
        assert_eq!(active, [true, false, true, true]);
    }

    fn sphere_at(center: Vec3, radius: Real) -> Solid {
        Solid { shape: Shape::Sphere, center, size: vec![radius], rotation: crate::math::Mat3::identity(), mesh: None }
    }

    /// Two opposed fingers (at x = -30 and x = +30 mm, 60 mm long along z, turning about
    /// y), whose files give flexion opposite signs, as a parallel gripper's do.
    fn gripper(left: &str, right: &str) -> HandModel {
        urdf(&format!(
            r#"<robot name="g"><link name="palm"/><link name="l"/><link name="ltip"/><link name="r"/><link name="rtip"/>{}{}
            <joint name="lt" type="fixed"><parent link="l"/><child link="ltip"/><origin xyz="0 0 0.06"/></joint>
            <joint name="rt" type="fixed"><parent link="r"/><child link="rtip"/><origin xyz="0 0 0.06"/></joint></robot>"#,
            revolute("left", "palm", "l", "-0.03 0 0", "0 1 0", left),
            revolute("right", "palm", "r", "0.03 0 0", "0 1 0", right),
        ))
    }

    #[test]
    fn a_robot_description_closes_each_joint_towards_the_grasp_whatever_its_sign() {
        // About +y, +angle moves a tip above its joint towards +x: the left finger closes
        // by +step, the right one by -step.
        let model = gripper(r#"lower="0" upper="1.5""#, r#"lower="-1.5" upper="0""#);
        let pose = Mat4::identity();
        assert_eq!(closing_directions(&model, &pose, &[0.0, 0.0]).unwrap(), [1.0, -1.0]);
        // The same from a flexed start, and for limits that allow both ways.
        assert_eq!(closing_directions(&model, &pose, &[0.3, -0.3]).unwrap(), [1.0, -1.0]);
        let both = gripper(r#"lower="-1.5" upper="1.5""#, r#"lower="-1.5" upper="1.5""#);
        assert_eq!(closing_directions(&both, &pose, &[0.0, 0.0]).unwrap(), [1.0, -1.0]);
        // Closing on a sphere between the fingers: both touch it.
        let solid = sphere_at(Vec3::new(0.0, 0.0, 45.0), 12.0);
        let active = default_active_joints(&model, &pose, &[0.0, 0.0]).unwrap();
        let c = close_hand(&model, &pose, &[0.0, 0.0], &solid, &active, &CloseOptions::default()).unwrap();
        assert_eq!(c.fingers_in_contact(), 2, "{c:?}");
        assert!(c.q[0] > 0.0 && c.q[1] < 0.0, "{:?}", c.q);
    }

    #[test]
    fn a_flat_open_hand_closes_towards_each_joints_farther_limit() {
        // Two fingers straight out from the palm in its plane (z = 0), as the Barrett's at
        // zero: every joint moves its points perpendicular to the way to the centre.
        let text = format!(
            r#"<robot name="flat"><link name="palm"/><link name="l"/><link name="ltip"/><link name="r"/><link name="rtip"/>{}{}
            <joint name="lt" type="fixed"><parent link="l"/><child link="ltip"/><origin xyz="-0.06 0 0"/></joint>
            <joint name="rt" type="fixed"><parent link="r"/><child link="rtip"/><origin xyz="0.06 0 0"/></joint></robot>"#,
            revolute("left", "palm", "l", "-0.03 0 0", "0 1 0", r#"lower="-0.1" upper="2""#),
            revolute("right", "palm", "r", "0.03 0 0", "0 1 0", r#"lower="-2" upper="0""#),
        );
        let model = urdf(&text);
        let pose = Mat4::identity();
        assert_eq!(closing_directions(&model, &pose, &[0.0, 0.0]).unwrap(), [1.0, -1.0]);
        // Both curl up (+z) and meet on a sphere above the palm.
        let solid = sphere_at(Vec3::new(0.0, 0.0, 45.0), 20.0);
        let c = close_hand(&model, &pose, &[0.0, 0.0], &solid, &[true, true], &CloseOptions::default()).unwrap();
        assert_eq!(c.fingers_in_contact(), 2, "{c:?}");
    }

    #[test]
    fn a_robot_start_outside_the_limits_is_clamped_and_dh_hands_close_upwards() {
        let model = gripper(r#"lower="0.2" upper="1.55""#, r#"lower="-1.55" upper="0""#);
        assert_eq!(closing_start(&model, &[0.0, 0.4]), [0.2, 0.0]);
        let far = Solid {
            shape: Shape::Sphere,
            center: Vec3::new(1e6, 0.0, 0.0),
            size: vec![1.0],
            rotation: crate::math::Mat3::identity(),
            mesh: None,
        };
        let c =
            close_hand(&model, &Mat4::identity(), &[0.0, 0.4], &far, &[true, true], &CloseOptions::default()).unwrap();
        // Each finger to the last step inside its closing limit.
        assert!((c.q[0] - 1.5).abs() < 1e-9 && (c.q[1] + 1.5).abs() < 1e-9, "{:?}", c.q);
        // A DH hand: every joint +1 and its posture as given.
        let dh = crate::hands::builtin("three_fingered").unwrap();
        let q = vec![-5.0; dh.nq()];
        assert_eq!(closing_start(&dh, &q), q);
        assert!(closing_directions(&dh, &Mat4::identity(), &q).unwrap().iter().all(|&d| d == 1.0));
        // Bad input is an error, not a panic.
        assert!(closing_directions(&model, &Mat4::identity(), &[0.0]).is_err());
        assert!(closing_directions(&model, &Mat4::identity(), &[0.0, Real::NAN]).is_err());
    }
}
