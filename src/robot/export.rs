//! Writes a hand model (a DH hand of the toolbox or an imported one) as URDF or MJCF.
//!
//! Each engine link "motion about an axis through `pivot` by `q - q_ref`, then the fixed
//! transform" becomes a joint whose origin is the previous fixed transform (the finger
//! base for the first joint) times `T(pivot) Rot(axis, -q_ref)`, and whose child link
//! carries `T(-pivot)` into the next origin; a DH row `[alpha, a, theta, d]` is the fixed
//! transform `Tz(d) Tx(a) Rx(alpha)`. A fixed joint ends each finger at a tip link, the
//! origin of the finger's last frame (`hand.ftips`). A finger base that is a reflection
//! (determinant -1, as two of `three_fingered`'s) cannot be written as `rpy` or `quat`:
//! it is written as the rotation `base * diag(1, 1, -1)` with every later transform
//! conjugated by the reflection, which leaves every joint and contact position unchanged
//! (the orientation of the last frame and the sign of the toolbox's Jacobian columns of
//! those fingers differ, see `docs/ROBOT-HANDS.md`). Both formats hold rotations only: a
//! finger base that is one only to the precision of its typed entries (the DLR-HIT II's,
//! to 6.5e-7) is written as its nearest rotation, the same in both ([`as_exported`] is
//! the model they describe).
//!
//! URDF joints are written in `q` order, so `q` means the same after an import. MJCF joints
//! are in the body tree's order (finger by finger), which is `q`'s for every DH hand.
//! Geometry is not written. Lengths in metres (the model's mm / 1000), angles in radians,
//! every number as the shortest decimal that reads back as the same `f64`.

use super::{nearest_rotation, rotation_to_quat, rotation_to_rpy, MM_PER_M};
use crate::kinematics::{HandModel, Link, Motion};
use crate::math::{axis_angle, homogeneous, rotation, translation, Mat3, Mat4, Real, Vec3};
use std::fmt::Write;

/// One joint of the export: the origin (parent frame to joint frame) and the motion.
struct Joint {
    name: String,
    q: usize,
    origin: Mat4,
    motion: Motion,
    axis: Vec3,
    limits: (Real, Real),
}

/// A finger as joints (origins in the parent link's frame) and the tip's origin.
struct Chain {
    name: String,
    joints: Vec<Joint>,
    tip: Mat4,
}

/// A map of transforms (the conjugation by a finger's reflection, or the identity).
type Conjugation = Box<dyn Fn(&Mat4) -> Mat4>;

fn reflection() -> Mat4 {
    Mat4::from_diagonal(&nalgebra::Vector4::new(1.0, 1.0, -1.0, 1.0))
}

/// How far from orthonormal (`max |R'R - I|`) a rotation part is written as it is: a
/// product of a few rotations is one to a few ulps, and its nearest rotation would only
/// add round-off of its own.
const ORTHONORMAL_TOL: Real = 1e-14;

/// `t` with its rotation part replaced by the nearest rotation where it is not one to
/// round-off (URDF `rpy` and MJCF `quat` hold nothing else, and each format's conversion
/// would otherwise read different entries of it); `t` itself when it has no nearest
/// rotation (singular, or a reflection, which [`chains`] takes apart first: the parsers
/// give no such base).
fn rigid(t: &Mat4) -> Mat4 {
    let r = rotation(t);
    if (r.transpose() * r - Mat3::identity()).amax() <= ORTHONORMAL_TOL {
        return *t;
    }
    nearest_rotation(&r).map(|n| homogeneous(&n, &translation(t))).unwrap_or(*t)
}

/// A finger's base as the export writes it: its rotation part the nearest rotation (a
/// reflection kept as `rotation * diag(1, 1, -1)`).
fn exported_base(base: &Mat4) -> Mat4 {
    if rotation(base).determinant() < 0.0 {
        let s = reflection();
        rigid(&(base * s)) * s
    } else {
        rigid(base)
    }
}

/// The model that the URDF and the MJCF export of `model` describe: `model` with each
/// finger base's rotation part replaced by its nearest rotation where it is not one to
/// round-off (the DLR-HIT II's bases are rotations to 6.5e-7 only, their entries typed
/// to six decimals in the toolbox). For every other built-in hand it is `model`.
pub fn as_exported(model: &HandModel) -> HandModel {
    let mut m = model.clone();
    for f in &mut m.fingers {
        f.base = exported_base(&f.base);
    }
    m
}

fn chains(model: &HandModel) -> Vec<Chain> {
    let offsets = model.joint_offsets();
    model
        .fingers
        .iter()
        .enumerate()
        .map(|(f, finger)| {
            let reflected = rotation(&finger.base).determinant() < 0.0;
            let s = reflection();
            let base = exported_base(&finger.base);
            let (mut prev, conj): (Mat4, Conjugation) = if reflected {
                (base * s, Box::new(move |m: &Mat4| s * m * s))
            } else {
                (base, Box::new(|m: &Mat4| *m))
            };
            let fname = sanitize(&format!("f{f}_{}", finger.name));
            let mut joints = vec![];
            for (k, l) in finger.links.iter().enumerate() {
                let (axis, pivot) = if reflected {
                    let sa = rotation(&s) * l.axis;
                    (if l.motion == Motion::Revolute { -sa } else { sa }, rotation(&s) * l.pivot)
                } else {
                    (l.axis, l.pivot)
                };
                let shift = match l.motion {
                    Motion::Revolute => axis_angle(&axis, -l.q_ref),
                    Motion::Prismatic => Mat3::identity(),
                };
                let mut origin = prev * homogeneous(&shift, &pivot);
                if l.motion == Motion::Prismatic {
                    origin *= homogeneous(&Mat3::identity(), &(axis * -l.q_ref));
                }
                let origin = rigid(&origin);
                let e = offsets[f] + k;
                let q = model.q_index(e);
                let name = model.joint_names.get(q).cloned().unwrap_or_else(|| format!("{fname}_j{k}"));
                joints.push(Joint {
                    name: sanitize(&name),
                    q,
                    origin,
                    motion: l.motion,
                    axis,
                    limits: model.limits.get(q).copied().unwrap_or((-std::f64::consts::PI, std::f64::consts::PI)),
                });
                prev = homogeneous(&Mat3::identity(), &-pivot) * conj(&fixed(l));
            }
            Chain { name: fname, joints, tip: rigid(&prev) }
        })
        .collect()
}

fn fixed(l: &Link) -> Mat4 {
    l.fixed_transform(1.0)
}

fn sanitize(s: &str) -> String {
    s.chars().map(|c| if c.is_ascii_alphanumeric() || c == '_' || c == '.' || c == '-' { c } else { '_' }).collect()
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

fn xyz(t: &Mat4) -> String {
    let p = translation(t) / MM_PER_M;
    format!("{} {} {}", p.x, p.y, p.z)
}

fn v3(v: &Vec3) -> String {
    format!("{} {} {}", v.x, v.y, v.z)
}

fn limit_unit(m: Motion) -> Real {
    if m == Motion::Prismatic {
        MM_PER_M
    } else {
        1.0
    }
}

/// The model as a URDF document.
pub fn to_urdf(model: &HandModel) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "<?xml version=\"1.0\"?>\n<robot name=\"{}\">", xml_escape(&model.name));
    let _ = writeln!(out, "  <link name=\"palm\"/>");
    let chains = chains(model);
    let mut joints: Vec<(usize, String)> = vec![];
    for c in &chains {
        let n = c.joints.len();
        for (k, j) in c.joints.iter().enumerate() {
            let _ = writeln!(out, "  <link name=\"{}_l{k}\"/>", c.name);
            let parent = if k == 0 { "palm".to_string() } else { format!("{}_l{}", c.name, k - 1) };
            let rpy = rotation_to_rpy(&rotation(&j.origin));
            let ty = if j.motion == Motion::Prismatic { "prismatic" } else { "revolute" };
            let u = limit_unit(j.motion);
            let text = format!(
                "  <joint name=\"{}\" type=\"{ty}\">\n    <parent link=\"{parent}\"/>\n    <child link=\"{}_l{k}\"/>\n    <origin xyz=\"{}\" rpy=\"{} {} {}\"/>\n    <axis xyz=\"{}\"/>\n    <limit lower=\"{}\" upper=\"{}\" effort=\"1\" velocity=\"1\"/>\n  </joint>",
                j.name,
                c.name,
                xyz(&j.origin),
                rpy[0],
                rpy[1],
                rpy[2],
                v3(&j.axis),
                j.limits.0 / u,
                j.limits.1 / u
            );
            joints.push((j.q, text));
        }
        let _ = writeln!(out, "  <link name=\"{}_tip\"/>", c.name);
        let rpy = rotation_to_rpy(&rotation(&c.tip));
        let tip = format!(
            "  <joint name=\"{0}_tip_joint\" type=\"fixed\">\n    <parent link=\"{0}_l{1}\"/>\n    <child link=\"{0}_tip\"/>\n    <origin xyz=\"{2}\" rpy=\"{3} {4} {5}\"/>\n  </joint>",
            c.name,
            n.saturating_sub(1),
            xyz(&c.tip),
            rpy[0],
            rpy[1],
            rpy[2]
        );
        joints.push((usize::MAX, tip));
    }
    // Movable joints in q order (the importer's q is the document order), fixed ones last.
    joints.sort_by_key(|(q, _)| *q);
    for (_, j) in joints {
        let _ = writeln!(out, "{j}");
    }
    out.push_str("</robot>\n");
    out
}

/// The model as an MJCF document (`compiler angle="radian"`).
pub fn to_mjcf(model: &HandModel) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "<mujoco model=\"{}\">\n  <compiler angle=\"radian\"/>\n  <worldbody>\n    <body name=\"palm\">",
        xml_escape(&model.name)
    );
    for c in chains(model) {
        let mut indent = "      ".to_string();
        for (k, j) in c.joints.iter().enumerate() {
            // The joint's frame is the body's; the origin's shift is already in it.
            let q = rotation_to_quat(&rotation(&j.origin));
            let ty = if j.motion == Motion::Prismatic { "slide" } else { "hinge" };
            let u = limit_unit(j.motion);
            // MuJoCo refuses a limited joint whose range is not lower < upper: a range
            // the toolbox types upper first (human24's, 0 to -30 degrees) is written in
            // order, and a joint held at one value (range 0 0) unlimited, its range kept.
            let (lo, hi) = (j.limits.0.min(j.limits.1), j.limits.0.max(j.limits.1));
            let limited = lo < hi;
            let _ = writeln!(
                out,
                "{indent}<body name=\"{}_l{k}\" pos=\"{}\" quat=\"{} {} {} {}\">\n{indent}  <joint name=\"{}\" type=\"{ty}\" axis=\"{}\" limited=\"{limited}\" range=\"{} {}\"/>",
                c.name,
                xyz(&j.origin),
                q[0],
                q[1],
                q[2],
                q[3],
                j.name,
                v3(&j.axis),
                lo / u,
                hi / u
            );
            indent.push_str("  ");
        }
        let q = rotation_to_quat(&rotation(&c.tip));
        let _ = writeln!(
            out,
            "{indent}<body name=\"{}_tip\" pos=\"{}\" quat=\"{} {} {} {}\"/>",
            c.name,
            xyz(&c.tip),
            q[0],
            q[1],
            q[2],
            q[3]
        );
        for _ in &c.joints {
            indent.truncate(indent.len() - 2);
            let _ = writeln!(out, "{indent}</body>");
        }
    }
    out.push_str("    </body>\n  </worldbody>\n</mujoco>\n");
    out
}

/// The name of the link that joint `k` of finger `f` moves in an export (for contacts
/// `{"link": NAME}` on it).
pub fn link_name(model: &HandModel, f: usize, k: usize) -> Option<String> {
    let finger = model.fingers.get(f)?;
    (k < finger.n_joints()).then(|| format!("{}_l{k}", sanitize(&format!("f{f}_{}", finger.name))))
}
