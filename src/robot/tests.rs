//! Unit tests of the formats' conventions, each with values computed by hand from the
//! specifications (URDF: rpy fixed axes; MJCF: quat w x y z, euler sequences, degrees,
//! defaults and childclass, joint pos), and of the tree (fixed joints merged, q order).

use super::*;
use crate::math::{translation, Vec3};
use std::f64::consts::FRAC_PI_2;

fn urdf(text: &str) -> ImportedHand {
    import(Format::Urdf, text, &ImportOptions::default()).unwrap()
}
fn mjcf_hand(text: &str) -> ImportedHand {
    import(Format::Mjcf, text, &ImportOptions::default()).unwrap()
}
fn close(a: &Vec3, b: &Vec3) -> bool {
    (a - b).norm() < 1e-9
}
/// World position of named link `name` at posture `q` (wrist at the file's placement).
fn link_pos(h: &ImportedHand, q: &[f64], name: &str) -> Vec3 {
    let kin = h.model.kinematics(&h.placement, q).unwrap();
    let i = h.model.link_index(name).unwrap();
    translation(&kin.named_link_frame(&h.model, i).unwrap())
}

const TWO_LINK: &str = r#"<robot name="t">
  <link name="base"/><link name="a"/><link name="b"/><link name="tip"/>
  <joint name="j0" type="revolute"><parent link="base"/><child link="a"/>
    <origin xyz="0 0 0.1" rpy="R P Y"/><axis xyz="AXIS"/><limit lower="-1" upper="1"/></joint>
  <joint name="j1" type="revolute"><parent link="a"/><child link="b"/>
    <origin xyz="0.05 0 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1"/></joint>
  <joint name="t" type="fixed"><parent link="b"/><child link="tip"/><origin xyz="0.02 0 0"/></joint>
</robot>"#;

fn two_link(r: &str, p: &str, y: &str, axis: &str) -> String {
    TWO_LINK.replace("R P Y", &format!("{r} {p} {y}")).replace("AXIS", axis)
}

#[test]
fn urdf_mm_and_fixed_joint_merged_into_the_last_link() {
    let h = urdf(&two_link("0", "0", "0", "0 0 1"));
    assert_eq!(h.model.fingers.len(), 1);
    assert_eq!(h.model.nq(), 2);
    assert_eq!(h.model.joint_names, ["j0", "j1"]);
    // At q = 0 the tip is at (50 + 20, 0, 100) mm.
    assert!(close(&link_pos(&h, &[0.0, 0.0], "tip"), &Vec3::new(70.0, 0.0, 100.0)));
    let kin = h.model.kinematics(&Mat4::identity(), &[0.0, 0.0]).unwrap();
    assert!(close(&kin.fingertips()[0], &Vec3::new(70.0, 0.0, 100.0)));
    // j1 by 90 degrees about z: the 20 mm tip segment turns to +y.
    assert!(close(&link_pos(&h, &[0.0, FRAC_PI_2], "tip"), &Vec3::new(50.0, 20.0, 100.0)));
}

#[test]
fn urdf_rpy_is_fixed_axis_roll_then_pitch_then_yaw() {
    // rpy = (pi/2, 0, pi/2): R = Rz(pi/2) Rx(pi/2). The joint frame's x axis: Rz Rx e_x =
    // Rz e_x = e_y; so the point 50 mm along the joint frame's x (joint j1's origin) lies
    // at (0, 50, 100); its y axis: Rz Rx e_y = Rz e_z = e_z.
    let h = urdf(&two_link("1.5707963267948966", "0", "1.5707963267948966", "0 0 1"));
    assert!(close(&link_pos(&h, &[0.0, 0.0], "b"), &Vec3::new(0.0, 50.0, 100.0)));
    // The other order (Rx Rz) would put it at (0, 0, 150).
    let r = rpy(0.3, -0.4, 1.1);
    assert!((r - rot_z(1.1) * rot_y(-0.4) * rot_x(0.3)).norm() < 1e-15);
    // Round trip of the exporter's inverse.
    let v = rotation_to_rpy(&r);
    assert!((rpy(v[0], v[1], v[2]) - r).norm() < 1e-12);
}

/// Rotations spread over every orientation, and bunched at gimbal lock (pitch within 1e-14
/// to 1e-4 of +-90 degrees, where `asin(-r20)` lost 2e-6 of the matrix).
fn test_rotations() -> Vec<Mat3> {
    let mut seed = 0x1234_5678_9abc_def0u64;
    let mut rnd = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut rots = vec![];
    for _ in 0..2000 {
        let q = [rnd() - 0.5, rnd() - 0.5, rnd() - 0.5, rnd() - 0.5];
        rots.extend(quat_wxyz(q[0], q[1], q[2], q[3]));
    }
    for e in [0.0, 1e-14, 1e-12, 1e-10, 1e-8, 1e-6, 1e-4] {
        for sign in [1.0, -1.0] {
            for _ in 0..50 {
                rots.push(rpy(6.0 * rnd() - 3.0, sign * (FRAC_PI_2 - e), 6.0 * rnd() - 3.0));
            }
        }
    }
    rots
}

#[test]
fn exporter_rotations_read_back_to_round_off_even_at_gimbal_lock() {
    // Through the text the exporters write (the shortest decimal of each f64).
    let text = |x: f64| format!("{x}").parse::<f64>().unwrap();
    for r in test_rotations() {
        let a = rotation_to_rpy(&r).map(text);
        assert!((rpy(a[0], a[1], a[2]) - r).amax() < 4e-15, "rpy {a:?} of {r}");
        let q = rotation_to_quat(&r).map(text);
        assert!(q[0] >= 0.0);
        assert!((quat_wxyz(q[0], q[1], q[2], q[3]).unwrap() - r).amax() < 4e-15, "quat {q:?} of {r}");
    }
}

#[test]
fn nearest_rotation_is_the_polar_factor() {
    // A rotation comes back to round-off.
    for r in test_rotations().iter().step_by(37) {
        assert!((nearest_rotation(r).unwrap() - r).amax() < 1e-15);
    }
    // The DLR-HIT II's thumb base, typed to six decimals: a rotation to 6.5e-7 only. Its
    // nearest rotation is orthonormal, within that of it, and symmetric against it
    // (R' M = M' R: the polar factor).
    let m = Mat3::new(0.429051, -0.571047, -0.699872, -0.187173, -0.8142, 0.549586, -0.883675, -0.104803, -0.456218);
    assert!((m.transpose() * m - Mat3::identity()).amax() > 1e-7);
    let r = nearest_rotation(&m).unwrap();
    assert!((r.transpose() * r - Mat3::identity()).amax() < 1e-15);
    assert!((r.determinant() - 1.0).abs() < 1e-15);
    assert!((r - m).amax() < 1e-6);
    let s = r.transpose() * m;
    assert!((s - s.transpose()).amax() < 1e-15);
    // No rotation is nearest a reflection or a singular matrix.
    assert!(nearest_rotation(&Mat3::from_diagonal(&Vec3::new(1.0, 1.0, -1.0))).is_none());
    assert!(nearest_rotation(&Mat3::from_diagonal(&Vec3::new(1.0, 1.0, 0.0))).is_none());
    assert!(nearest_rotation(&Mat3::from_element(f64::NAN)).is_none());
}

#[test]
fn exported_dlr_bases_are_their_nearest_rotations_in_both_formats() {
    let dlr = crate::hands::builtin("dlr_hit2").unwrap();
    let rigid = export::as_exported(&dlr);
    for (f, g) in dlr.fingers.iter().zip(&rigid.fingers) {
        let (a, b) = (crate::math::rotation(&f.base), crate::math::rotation(&g.base));
        assert!((b.transpose() * b - Mat3::identity()).amax() < 1e-15);
        assert!((a - b).amax() < 1e-6 && translation(&f.base) == translation(&g.base));
    }
    // Both formats describe that hand: its finger bases read back to round-off.
    for (format, text) in [(Format::Urdf, export::to_urdf(&dlr)), (Format::Mjcf, export::to_mjcf(&dlr))] {
        let h = import(format, &text, &ImportOptions::default()).unwrap();
        for (f, g) in h.model.fingers.iter().zip(&rigid.fingers) {
            assert!((f.base - g.base).amax() < 1e-13, "{format:?}: {} against {}", f.base, g.base);
        }
    }
    // Every other built-in hand's bases are rotations (or reflections) already.
    for name in crate::hands::BUILTIN_NAMES.iter().filter(|n| **n != "dlr_hit2") {
        let m = crate::hands::builtin(name).unwrap();
        assert_eq!(export::as_exported(&m), m, "{name}");
    }
}

#[test]
fn urdf_axis_is_normalised_and_defaults_to_x() {
    let h = urdf(&two_link("0", "0", "0", "0 0 2"));
    assert!(close(&h.model.fingers[0].links[0].axis, &Vec3::z()));
    let no_axis = two_link("0", "0", "0", "0 0 1").replacen("<axis xyz=\"0 0 1\"/>", "", 1);
    let h = urdf(&no_axis);
    assert!(close(&h.model.fingers[0].links[0].axis, &Vec3::x()));
    // About x by 90 degrees: (50, 0, 0) from the joint stays; the joint is at z = 100.
    assert!(close(&link_pos(&h, &[FRAC_PI_2, 0.0], "b"), &Vec3::new(50.0, 0.0, 100.0)));
    let zero = two_link("0", "0", "0", "0 0 0");
    let e = import(Format::Urdf, &zero, &ImportOptions::default()).unwrap_err();
    assert!(e.to_string().contains("joint 'j0'") && e.to_string().contains("axis is zero"), "{e}");
}

#[test]
fn urdf_q_is_document_order_whatever_the_chain_order() {
    // j1 (the second joint of the chain) is written first.
    let text = r#"<robot name="t"><link name="base"/><link name="a"/><link name="b"/>
      <joint name="second" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0.05 0 0"/>
        <axis xyz="0 0 1"/><limit lower="0" upper="2"/></joint>
      <joint name="first" type="revolute"><parent link="base"/><child link="a"/>
        <axis xyz="0 0 1"/><limit lower="-1" upper="1"/></joint></robot>"#;
    let h = urdf(text);
    assert_eq!(h.model.joint_names, ["second", "first"]);
    assert_eq!(h.model.limits, vec![(0.0, 2.0), (-1.0, 1.0)]);
    // q = [second, first] = [0, pi/2]: the first joint turns the 50 mm link to +y.
    assert!(close(&link_pos(&h, &[0.0, FRAC_PI_2], "b"), &Vec3::new(0.0, 50.0, 0.0)));
    let kin = h.model.kinematics(&Mat4::identity(), &[0.0, FRAC_PI_2]).unwrap();
    let cols = kin.point_jacobian_columns(&h.model, 0, 1, &Vec3::new(0.0, 50.0, 0.0));
    // The first chain joint is q[1]: its column is z x (p - 0) = (-50, 0, 0).
    let c = cols.iter().find(|c| c.0 == 1).unwrap();
    assert!(close(&c.1, &Vec3::new(-50.0, 0.0, 0.0)));
}

#[test]
fn urdf_mimic_gives_the_coupling_synergy() {
    let text = r#"<robot name="t"><link name="base"/><link name="a"/><link name="b"/><link name="c"/>
      <joint name="j0" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/><limit lower="-1" upper="1"/></joint>
      <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0.05 0 0"/><axis xyz="0 0 1"/>
        <limit lower="-1" upper="1"/><mimic joint="j0" multiplier="2" offset="0.1"/></joint>
      <joint name="j2" type="revolute"><parent link="b"/><child link="c"/><origin xyz="0.05 0 0"/><axis xyz="0 0 1"/>
        <limit lower="-1" upper="1"/><mimic joint="j1" multiplier="0.5"/></joint></robot>"#;
    let h = urdf(text);
    let s = h.model.coupling.clone().unwrap();
    assert_eq!(s.shape(), (3, 1));
    // j1 = 2 j0, j2 = 0.5 j1 = j0.
    assert_eq!([s[(0, 0)], s[(1, 0)], s[(2, 0)]], [1.0, 2.0, 1.0]);
}

#[test]
fn urdf_errors_name_the_element() {
    let bad = |t: &str, needle: &str| {
        let e = import(Format::Urdf, t, &ImportOptions { file: "hand.urdf", ..Default::default() }).unwrap_err();
        assert!(e.to_string().contains(needle), "{e} lacks {needle}");
        assert_eq!(e.path(), Some("hand.urdf"));
    };
    bad("<robot><link name='a'/>", "hand.urdf:1:");
    bad("<robot name='t'><link name='a'/><link name='a'/></robot>", "link 'a' is defined twice");
    bad(
        "<robot name='t'><link name='a'/><joint name='j' type='ball'><parent link='a'/><child link='b'/></joint></robot>",
        "unknown joint type 'ball'",
    );
    bad(
        "<robot name='t'><link name='a'/><link name='b'/><joint name='j' type='floating'><parent link='a'/><child link='b'/></joint></robot>",
        "floating joint is not supported",
    );
    bad(
        "<robot name='t'><link name='base'/><link name='b'/><joint name='j' type='revolute'><parent link='bsae'/><child link='b'/></joint></robot>",
        "did you mean 'base'",
    );
    bad(
        "<robot name='t'><link name='a'/><link name='b'/><joint name='j' type='fixed'><parent link='a'/><child link='b'/></joint><joint name='k' type='fixed'><parent link='b'/><child link='a'/></joint></robot>",
        "cycle",
    );
}

const MJCF_DEG: &str = r#"<mujoco model="m">
  <default>
    <joint axis="0 1 0"/>
    <default class="fing"><joint axis="1 0 0" range="-90 90"/></default>
  </default>
  <worldbody>
    <body name="palm" pos="0 0 0.1" quat="QUAT">
      <body name="a" pos="0.05 0 0" childclass="fing">
        <joint name="j0"/>
        <body name="b" pos="0.03 0 0"><joint name="j1" class="main" pos="0 0 0"/></body>
      </body>
    </body>
  </worldbody>
</mujoco>"#;

#[test]
fn mjcf_quat_is_w_x_y_z_and_angles_are_degrees_by_default() {
    // quat (cos 45, 0, 0, sin 45): 90 degrees about z. Body a at (50, 0, 0) in the palm
    // goes to (0, 50, 0) + the palm at z = 100 mm.
    let h = mjcf_hand(&MJCF_DEG.replace("QUAT", "0.7071067811865476 0 0 0.7071067811865476"));
    assert!(close(&link_pos(&h, &[0.0, 0.0], "a"), &Vec3::new(0.0, 50.0, 100.0)));
    // The range of class fing, in degrees: +-90 degrees = +-pi/2 rad.
    assert!((h.model.limits[0].1 - FRAC_PI_2).abs() < 1e-12);
    // Read as x y z w, the same numbers would be a half turn about a tilted axis.
    let r = quat_wxyz(0.0, 0.0, 0.0, 1.0).unwrap();
    assert!((r - rot_z(std::f64::consts::PI)).norm() < 1e-12);
}

#[test]
fn mjcf_childclass_applies_inside_and_class_main_overrides() {
    let h = mjcf_hand(&MJCF_DEG.replace("QUAT", "1 0 0 0"));
    // j0 takes class fing from its body's childclass (axis x); j1 names class main (axis y).
    assert!(close(&h.model.fingers[0].links[0].axis, &Vec3::x()));
    assert!(close(&h.model.fingers[0].links[1].axis, &Vec3::y()));
    // Limits: j0 limited (range of fing), j1 without range: unlimited.
    assert_eq!(h.model.limits[1], (-std::f64::consts::PI, std::f64::consts::PI));
    // The palm's placement: z = 100 mm.
    assert!(close(&translation(&h.placement), &Vec3::new(0.0, 0.0, 100.0)));
}

#[test]
fn mjcf_radian_compiler_and_euler_sequences() {
    let t = |seq: &str, euler: &str| {
        format!(
            r#"<mujoco><compiler angle="radian" eulerseq="{seq}"/><worldbody><body name="p">
            <body name="a" euler="{euler}"><joint name="j"/><body name="b" pos="0.01 0 0"/></body></body></worldbody></mujoco>"#
        )
    };
    // xyz (rotating): R = Rx(a) Ry(b) Rz(c); XYZ (fixed): R = Rz(c) Ry(b) Rx(a).
    let (a, b, c) = (0.3, -0.5, 0.9);
    let e = format!("{a} {b} {c}");
    let moving = mjcf_hand(&t("xyz", &e));
    let fixed = mjcf_hand(&t("XYZ", &e));
    let bm = rot_x(a) * rot_y(b) * rot_z(c) * Vec3::new(10.0, 0.0, 0.0);
    let bf = rot_z(c) * rot_y(b) * rot_x(a) * Vec3::new(10.0, 0.0, 0.0);
    assert!(close(&link_pos(&moving, &[0.0], "b"), &bm));
    assert!(close(&link_pos(&fixed, &[0.0], "b"), &bf));
    assert!((bm - bf).norm() > 0.1, "the two conventions differ here");
    assert!((mjcf::euler(b"zyx", [c, b, a]) - rot_z(c) * rot_y(b) * rot_x(a)).norm() < 1e-15);
    // Degrees by default: euler "90 0 0" = Rx(pi/2).
    let deg = r#"<mujoco><worldbody><body name="p"><body name="a" euler="90 0 0"><joint name="j"/>
        <body name="b" pos="0 0.01 0"/></body></body></worldbody></mujoco>"#;
    assert!(close(&link_pos(&mjcf_hand(deg), &[0.0], "b"), &Vec3::new(0.0, 0.0, 10.0)));
}

#[test]
fn mjcf_axisangle_xyaxes_zaxis() {
    let r = |attr: &str| {
        let t = format!(
            r#"<mujoco><compiler angle="radian"/><worldbody><body name="p"><body name="a" {attr}><joint name="j"/>
            <body name="b" pos="0.01 0 0"/></body></body></worldbody></mujoco>"#
        );
        link_pos(&mjcf_hand(&t), &[0.0], "b")
    };
    // 90 degrees about z: x -> y.
    assert!(close(&r("axisangle=\"0 0 2 1.5707963267948966\""), &Vec3::new(0.0, 10.0, 0.0)));
    // xyaxes: the body's x along world y (y made orthogonal: (1, 1, 0) - its x part).
    assert!(close(&r("xyaxes=\"0 1 0 1 1 0\""), &Vec3::new(0.0, 10.0, 0.0)));
    // zaxis (1 0 0): the minimal rotation takes z to x, about y by +90: x goes to -z.
    assert!(close(&r("zaxis=\"1 0 0\""), &Vec3::new(0.0, 0.0, -10.0)));
    // Within a sine of 1e-7 of -z, MuJoCo's half turn about x (x stays); beyond it the
    // minimal rotation, here about y (x goes to -x).
    assert!(close(&r("zaxis=\"1e-9 0 -1\""), &Vec3::new(10.0, 0.0, 0.0)));
    assert!(close(&r("zaxis=\"1e-7 0 -5\""), &Vec3::new(10.0, 0.0, 0.0)));
    let beyond = r("zaxis=\"1.2e-7 0 -1\"");
    assert!((beyond - Vec3::new(-10.0, 0.0, 0.0)).norm() < 1e-5, "{beyond}");
    // Near +z: the identity, not a turn by the small angle.
    assert!(r("zaxis=\"1e-8 0 1\"") == Vec3::new(10.0, 0.0, 0.0));
}

#[test]
fn mjcf_joint_pos_is_a_point_of_the_axis_and_ref_shifts_q() {
    // Hinge about z through (0.01, 0, 0) in body a; b at (0.02, 0, 0). At q = pi/2 the
    // 10 mm from the pivot to b turn to +y: b at (10, 10, 0).
    let t = r#"<mujoco><compiler angle="radian"/><worldbody><body name="p"><body name="a">
        <joint name="j" pos="0.01 0 0" REF/><body name="b" pos="0.02 0 0"/></body></body></worldbody></mujoco>"#;
    let h = mjcf_hand(&t.replace("REF", ""));
    assert!(close(&link_pos(&h, &[FRAC_PI_2], "b"), &Vec3::new(10.0, 10.0, 0.0)));
    // With ref = pi/2 the file shows the hand at q = ref: q = pi/2 is the drawn posture.
    let h = mjcf_hand(&t.replace("REF", "ref=\"1.5707963267948966\""));
    assert!(close(&link_pos(&h, &[FRAC_PI_2], "b"), &Vec3::new(20.0, 0.0, 0.0)));
    // Jacobian of b's origin: z x (p - pivot) with the pivot at (10, 0, 0).
    let kin = h.model.kinematics(&Mat4::identity(), &[FRAC_PI_2]).unwrap();
    let cols = kin.point_jacobian_columns(&h.model, 0, 0, &Vec3::new(20.0, 0.0, 0.0));
    assert!(close(&cols[0].1, &Vec3::new(0.0, 10.0, 0.0)));
}

#[test]
fn mjcf_two_joints_in_one_body_act_in_order() {
    // Body a: hinge about z, then hinge about y (in the frame the first leaves).
    let t = r#"<mujoco><compiler angle="radian"/><worldbody><body name="p"><body name="a">
        <joint name="jz" axis="0 0 1"/><joint name="jy" axis="0 1 0"/>
        <body name="b" pos="0.01 0 0"/></body></body></worldbody></mujoco>"#;
    let h = mjcf_hand(t);
    assert_eq!(h.model.nq(), 2);
    // jz = pi/2 then jy = pi/2: b = Rz(pi/2) Ry(pi/2) (10, 0, 0) = Rz (0, 0, -10) = (0, 0, -10).
    assert!(close(&link_pos(&h, &[FRAC_PI_2, FRAC_PI_2], "b"), &Vec3::new(0.0, 0.0, -10.0)));
    // jz = pi/2 alone: (0, 10, 0).
    assert!(close(&link_pos(&h, &[FRAC_PI_2, 0.0], "b"), &Vec3::new(0.0, 10.0, 0.0)));
}

#[test]
fn mjcf_equality_joint_couples() {
    let t = r#"<mujoco><worldbody><body name="p"><body name="a"><joint name="j0"/>
        <body name="b" pos="0.01 0 0"><joint name="j1"/><body name="c" pos="0.01 0 0"/></body></body></body></worldbody>
        <equality><joint joint1="j1" joint2="j0" polycoef="0 0.7 0 0 0"/></equality></mujoco>"#;
    let s = mjcf_hand(t).model.coupling.unwrap();
    assert_eq!(s.shape(), (2, 1));
    assert_eq!([s[(0, 0)], s[(1, 0)]], [1.0, 0.7]);
}

/// A coupling between a prismatic and a revolute joint relates the file's units (metres
/// per radian, radians per metre); `q` holds millimetres, so its synergy entry is 1000
/// times (or a thousandth of) the file's multiplier: 0.01 m/rad is 10 mm/rad.
#[test]
fn a_coupling_across_units_is_in_millimetres() {
    let urdf_text = |leader: &str, follower: &str, m: f64| {
        format!(
            r#"<robot name="t"><link name="base"/><link name="a"/><link name="b"/>
          <joint name="j0" type="{leader}"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/><limit lower="-1" upper="1"/></joint>
          <joint name="j1" type="{follower}"><parent link="a"/><child link="b"/><origin xyz="0.05 0 0"/><axis xyz="1 0 0"/>
            <limit lower="-1" upper="1"/><mimic joint="j0" multiplier="{m}"/></joint></robot>"#
        )
    };
    let follower_of = |text: &str| {
        let s = urdf(text).model.coupling.unwrap();
        assert_eq!(s.shape(), (2, 1));
        s[(1, 0)] / s[(0, 0)]
    };
    assert!((follower_of(&urdf_text("revolute", "prismatic", 0.01)) - 10.0).abs() < 1e-12);
    assert!((follower_of(&urdf_text("prismatic", "revolute", 20.0)) - 0.02).abs() < 1e-15);
    assert!((follower_of(&urdf_text("prismatic", "prismatic", 0.5)) - 0.5).abs() < 1e-15);
    let t = r#"<mujoco><worldbody><body name="p"><body name="a"><joint name="h" axis="0 0 1"/>
        <body name="b" pos="0.05 0 0"><joint name="s" type="slide" axis="1 0 0"/><body name="c" pos="0.01 0 0"/></body></body></body></worldbody>
        <equality><joint joint1="s" joint2="h" polycoef="0 0.01 0 0 0"/></equality></mujoco>"#;
    let s = mjcf_hand(t).model.coupling.unwrap();
    assert!((s[(1, 0)] - 10.0).abs() < 1e-12 && s[(0, 0)] == 1.0, "{s}");
}

/// The hand's root body may sit in a <frame> under <worldbody> (frames nested too): its
/// placement is the frames' composed with its own, as MuJoCo places it.
#[test]
fn mjcf_root_body_inside_worldbody_frames() {
    let t = r#"<mujoco><worldbody><frame pos="0.2 0 0" euler="0 0 90"><frame pos="0 0.1 0">
        <body name="palm"><body name="a" pos="0.02 0 0"><joint name="h" axis="0 1 0"/>
        <body name="b" pos="0.01 0 0"/></body></body></frame></frame></worldbody></mujoco>"#;
    let h = mjcf_hand(t);
    // palm at (200, 0, 0) + Rz(90) (0, 100, 0) = (100, 0, 0), axes turned by Rz(90); a 20 mm
    // along the palm's x, which is the world's y.
    assert!(close(&link_pos(&h, &[0.0], "a"), &Vec3::new(100.0, 20.0, 0.0)), "{}", link_pos(&h, &[0.0], "a"));
    assert!(close(&link_pos(&h, &[0.0], "b"), &Vec3::new(100.0, 30.0, 0.0)));
}

#[test]
fn mjcf_errors() {
    let bad = |t: &str, needle: &str| {
        let e = import(Format::Mjcf, t, &ImportOptions::default()).unwrap_err();
        assert!(e.to_string().contains(needle), "{e} lacks {needle}");
    };
    bad("<mujoco><worldbody><body name='p'><body><freejoint/></body></body></worldbody></mujoco>", "free joint");
    bad(
        "<mujoco><worldbody><body name='p'><body><joint type='ball'/></body></body></worldbody></mujoco>",
        "ball joint",
    );
    bad(
        "<mujoco><worldbody><body name='p'><replicate count='2' euler='0 0 120'><body><joint/></body></replicate></body></worldbody></mujoco>",
        "<replicate> is not supported",
    );
    bad("<mujoco><worldbody><replicate count='2'><body name='p'/></replicate></worldbody></mujoco>", "<replicate>");
    bad(
        "<mujoco><worldbody><body name='p'><body><joint class='nope'/></body></body></worldbody></mujoco>",
        "unknown default class 'nope'",
    );
    bad(
        "<mujoco><worldbody><body name='p'><body><joint axis='0 0 0'/></body></body></worldbody></mujoco>",
        "axis is zero",
    );
    bad("<mujoco><worldbody><body name='p'/><body name='p'/></worldbody></mujoco>", "no finger");
    bad(
        "<mujoco><worldbody><body name='p'><body name='p'><joint/></body></body></worldbody></mujoco>",
        "defined twice",
    );
    bad("<mujoco><worldbody>", "malformed XML");
}

#[test]
fn bundled_hands_import() {
    for (name, format, path, text) in BUNDLED {
        let h = import(format, text, &ImportOptions { file: path, ..Default::default() }).unwrap();
        let expect = match name {
            "barrett" => (8, 3),
            _ => (16, 4),
        };
        assert_eq!((h.model.nq(), h.model.fingers.len()), expect, "{name}");
        assert_eq!(h.model.joint_names.len(), h.model.nq());
        assert!(bundled_by_path(path).is_some());
    }
    assert!(bundled_by_path("third_party/hands/allegro_hand_urdf/allegro_hand_right.urdf").is_some());
}

fn mjcf_err(text: &str) -> String {
    import(Format::Mjcf, text, &ImportOptions { file: "hand.xml", ..Default::default() }).unwrap_err().to_string()
}
fn rotation_of(t: &Mat4) -> crate::math::Mat3 {
    crate::math::rotation(t)
}

#[test]
fn urdf_prismatic_moves_along_its_axis_in_mm_and_continuous_has_no_limits() {
    // A slider along z (axis written unnormalised), limits in m; then a continuous joint
    // about z 50 mm along x, and a fixed tip 20 mm further.
    let text = r#"<robot name="t"><link name="base"/><link name="a"/><link name="b"/><link name="tip"/>
      <joint name="slide" type="prismatic"><parent link="base"/><child link="a"/><origin xyz="0 0 0.1"/>
        <axis xyz="0 0 2"/><limit lower="-0.01" upper="0.02"/></joint>
      <joint name="spin" type="continuous"><parent link="a"/><child link="b"/><origin xyz="0.05 0 0"/><axis xyz="0 0 1"/></joint>
      <joint name="t" type="fixed"><parent link="b"/><child link="tip"/><origin xyz="0.02 0 0"/></joint></robot>"#;
    let h = urdf(text);
    assert!(h.warnings.is_empty(), "{:?}", h.warnings);
    // The prismatic limits in mm; a continuous joint takes [-pi, pi].
    assert_eq!(h.model.limits, vec![(-10.0, 20.0), (-std::f64::consts::PI, std::f64::consts::PI)]);
    // q = 15 (mm): the slider lifts a by 15 mm; spin = pi/2 turns the 20 mm tip to +y.
    assert!(close(&link_pos(&h, &[15.0, 0.0], "a"), &Vec3::new(0.0, 0.0, 115.0)));
    assert!(close(&link_pos(&h, &[15.0, 0.0], "tip"), &Vec3::new(70.0, 0.0, 115.0)));
    assert!(close(&link_pos(&h, &[15.0, FRAC_PI_2], "tip"), &Vec3::new(50.0, 20.0, 115.0)));
    // The slider's Jacobian column is its unit axis (mm per mm), the spin's z x (tip - pivot).
    let kin = h.model.kinematics(&Mat4::identity(), &[15.0, FRAC_PI_2]).unwrap();
    let cols = kin.point_jacobian_columns(&h.model, 0, 1, &Vec3::new(50.0, 20.0, 115.0));
    let col = |q: usize| cols.iter().find(|c| c.0 == q).unwrap().1;
    assert!(close(&col(0), &Vec3::z()));
    assert!(close(&col(1), &Vec3::new(-20.0, 0.0, 0.0)));
    // A prismatic joint without <limit>: [-pi, pi] m in mm, with a warning naming it.
    let h = urdf(&text.replace(r#"<limit lower="-0.01" upper="0.02"/>"#, ""));
    assert!((h.model.limits[0].1 - std::f64::consts::PI * 1000.0).abs() < 1e-9);
    assert!(
        h.warnings.iter().any(|w| w.contains("joint 'slide'") && w.contains("without <limit>")),
        "{:?}",
        h.warnings
    );
}

#[test]
fn mjcf_slide_moves_along_its_axis_in_mm_and_its_range_is_not_an_angle() {
    // Degrees by default, which apply to hinges only: the slide's range is in metres.
    let t = r#"<mujoco><worldbody><body name="p"><body name="a" pos="0 0 0.1">
        <joint name="s" type="slide" axis="2 0 0" range="-0.01 0.03" REF/><body name="b" pos="0.02 0 0"/>
        </body></body></worldbody></mujoco>"#;
    let h = mjcf_hand(&t.replace("REF", ""));
    assert_eq!(h.model.limits, vec![(-10.0, 30.0)]);
    // q = 25 mm along x (the axis normalised): b at 20 + 25 mm (MuJoCo: 45, 0, 100).
    assert!(close(&link_pos(&h, &[25.0], "b"), &Vec3::new(45.0, 0.0, 100.0)));
    // ref = 5 mm: the file shows the hand at q = ref, so q = 25 mm slides by 20 mm.
    let h = mjcf_hand(&t.replace("REF", "ref=\"0.005\""));
    assert!(close(&link_pos(&h, &[25.0], "b"), &Vec3::new(40.0, 0.0, 100.0)));
    assert!(close(&link_pos(&h, &[5.0], "b"), &Vec3::new(20.0, 0.0, 100.0)));
}

#[test]
fn mjcf_frames_place_and_turn_what_they_hold_and_nest() {
    // Outer frame: 100 mm up, turned 90 degrees about z; inner frame: 10 mm along x, turned
    // 90 degrees about x. Body a at (0, 20, 0) in the inner frame: F_in (0, 20, 0) =
    // (10, 0, 20), then F_out: Rz (10, 0, 20) + (0, 0, 100) = (0, 10, 120). MuJoCo agrees
    // (a at 0 10 120, b at 0 20 120, and 0 10 130 at q = pi/2; the geom at 10 10 100).
    let t = r#"<mujoco><compiler angle="radian"/><worldbody><body name="p">
      <frame pos="0 0 0.1" euler="0 0 1.5707963267948966">
        <frame pos="0.01 0 0" quat="0.7071067811865476 0.7071067811865476 0 0">
          <geom type="sphere" size="0.005" pos="0 0 0.01"/>
          <body name="a" pos="0 0.02 0"><joint name="j" axis="0 0 1"/><body name="b" pos="0.01 0 0"/></body>
        </frame>
      </frame></body></worldbody></mujoco>"#;
    let h = mjcf_hand(t);
    assert!(close(&link_pos(&h, &[0.0], "a"), &Vec3::new(0.0, 10.0, 120.0)));
    // a's axes: Rz(90) Rx(90); b's 10 mm along a's x lie along world y.
    assert!(close(&link_pos(&h, &[0.0], "b"), &Vec3::new(0.0, 20.0, 120.0)));
    // The hinge turns about a's z, world x: b's offset (0, 10, 0) turns to (0, 0, 10).
    assert!(close(&link_pos(&h, &[FRAC_PI_2], "b"), &Vec3::new(0.0, 10.0, 130.0)));
    // A geom in the frames belongs to the body holding them, placed through both.
    let p = &h.model.links[h.model.link_index("p").unwrap()];
    assert_eq!(p.collision.len(), 1);
    assert!(close(&translation(&p.collision[0].origin), &Vec3::new(10.0, 10.0, 100.0)));
}

#[test]
fn mjcf_fromto_sets_the_position_the_axis_and_the_half_length() {
    let t = r#"<mujoco><worldbody><body name="p"><body name="a"><joint name="j"/>
        <geom type="capsule" fromto="0 0 0 0.1 0 0" size="0.01"/>
        <geom type="cylinder" fromto="0 0 0 0 0 -0.2" size="0.01"/>
        <geom type="box" fromto="0.1 0.2 0.3 0.1 0.2 0.1" size="0.01 0.5 0.7"/>
        <body name="b" pos="0 0 0.05"/></body></body></worldbody></mujoco>"#;
    let h0 = mjcf_hand(t);
    let a = &h0.model.links[h0.model.link_index("a").unwrap()];
    let g: Vec<(Vec3, Vec3, [f64; 3])> = a
        .collision
        .iter()
        .map(|g| (translation(&g.origin), rotation_of(&g.origin).column(2).into_owned(), g.size))
        .collect();
    // Centred between the points; z along from - to, as MuJoCo's compiler puts it (its
    // geom_quat for the capsule is (0.7071, 0, -0.7071, 0): z = -x); half the distance.
    assert!(close(&g[0].0, &Vec3::new(50.0, 0.0, 0.0)) && close(&g[0].1, &-Vec3::x()), "{:?}", g[0]);
    assert_eq!(g[0].2, [10.0, 50.0, 0.0]);
    assert!(close(&g[1].0, &Vec3::new(0.0, 0.0, -100.0)) && close(&g[1].1, &Vec3::z()), "{:?}", g[1]);
    assert_eq!(g[1].2, [10.0, 100.0, 0.0]);
    // A box: both cross half sizes are size[0], the half length along z.
    assert!(close(&g[2].0, &Vec3::new(100.0, 200.0, 200.0)) && close(&g[2].1, &Vec3::z()), "{:?}", g[2]);
    assert!((Vec3::from(g[2].2) - Vec3::new(10.0, 10.0, 100.0)).norm() < 1e-9, "{:?}", g[2].2);
    // What MuJoCo refuses: another type, pos as well, two equal points.
    let with = |geom: &str| t.replacen(r#"<geom type="capsule" fromto="0 0 0 0.1 0 0" size="0.01"/>"#, geom, 1);
    let e = mjcf_err(&with(r#"<geom type="sphere" fromto="0 0 0 0.1 0 0" size="0.01"/>"#));
    assert!(e.contains("hand.xml:2:") && e.contains("fromto") && e.contains("not a sphere"), "{e}");
    let e = mjcf_err(&with(r#"<geom type="capsule" pos="0 0 0.01" fromto="0 0 0 0.1 0 0" size="0.01"/>"#));
    assert!(e.contains("pos and fromto"), "{e}");
    let e = mjcf_err(&with(r#"<geom type="capsule" fromto="0.1 0 0 0.1 0 0" size="0.01"/>"#));
    assert!(e.contains("fromto") && e.contains("the same"), "{e}");
    // The segment's placement replaces any other (MuJoCo ignores them, a zero axis too), but
    // two orientations on the element stay an error.
    let h = mjcf_hand(&with(
        r#"<geom type="capsule" fromto="0 0 0 0.1 0 0" size="0.01" pos="0 0 0" axisangle="0 0 0 1"/>"#,
    ));
    let a = &h.model.links[h.model.link_index("a").unwrap()];
    assert!(
        (a.collision[0].origin - h0.model.links[h0.model.link_index("a").unwrap()].collision[0].origin).norm() < 1e-12
    );
    let e =
        mjcf_err(&with(r#"<geom type="capsule" fromto="0 0 0 0.1 0 0" size="0.01" euler="1 0 0" quat="1 0 0 0"/>"#));
    assert!(e.contains("orientation given twice"), "{e}");
}

#[test]
fn mjcf_axisangle_is_in_the_compilers_unit() {
    let t = r#"<mujoco>COMPILER<worldbody><body name="p"><body name="a" axisangle="0 0 3 90"><joint name="j"/>
        <body name="b" pos="0.01 0 0"/></body></body></worldbody></mujoco>"#;
    // Degrees (the default): 90 degrees about z (the axis normalised), x -> y.
    let h = mjcf_hand(&t.replace("COMPILER", ""));
    assert!(close(&link_pos(&h, &[0.0], "b"), &Vec3::new(0.0, 10.0, 0.0)));
    // angle="radian": the same number is 90 rad (MuJoCo: b at -4.4807, 8.9400, 0).
    let h = mjcf_hand(&t.replace("COMPILER", r#"<compiler angle="radian"/>"#));
    let b = link_pos(&h, &[0.0], "b");
    assert!(close(&b, &Vec3::new(10.0 * 90f64.cos(), 10.0 * 90f64.sin(), 0.0)), "{b:?}");
    assert!((b - Vec3::new(-4.480736, 8.939967, 0.0)).norm() < 1e-5);
}

#[test]
fn mjcf_autolimits_and_limited_follow_mujoco() {
    let t = |compiler: &str, joint: &str| {
        format!(
            r#"<mujoco>{compiler}<default><default class="r"><joint range="-1 1"/></default></default>
            <worldbody><body name="p"><body name="a"><joint name="j" {joint}/><body name="b" pos="0.01 0 0"/></body></body></worldbody></mujoco>"#
        )
    };
    let limits = |compiler: &str, joint: &str| mjcf_hand(&t(compiler, joint)).model.limits[0];
    let free = (-std::f64::consts::PI, std::f64::consts::PI);
    // autolimits defaults to true: a range alone limits the joint (degrees by default).
    assert_eq!(limits("", r#"range="-45 90""#), (-std::f64::consts::FRAC_PI_4, FRAC_PI_2));
    assert_eq!(limits("", r#"limited="auto" range="-45 90""#), (-std::f64::consts::FRAC_PI_4, FRAC_PI_2));
    // "0 0" is no range; limited="false" ignores the range; no range, no limits.
    assert_eq!(limits("", r#"range="0 0""#), free);
    assert_eq!(limits("", r#"limited="false" range="-45 90""#), free);
    assert_eq!(limits("", ""), free);
    // A class's range counts as the joint's.
    assert_eq!(limits(r#"<compiler angle="radian"/>"#, r#"class="r""#), (-1.0, 1.0));
    // auto with lower >= upper: unlimited (MuJoCo's islimited), with a warning.
    let h = mjcf_hand(&t("", r#"range="30 -30""#));
    assert_eq!(h.model.limits[0], free);
    assert!(h.warnings.iter().any(|w| w.contains("joint 'j'") && w.contains("unlimited")), "{:?}", h.warnings);
    // autolimits="false": limited="true" with a range is limited, no range is unlimited...
    let off = r#"<compiler autolimits="false"/>"#;
    assert_eq!(limits(off, r#"limited="true" range="-45 90""#), (-std::f64::consts::FRAC_PI_4, FRAC_PI_2));
    assert_eq!(limits(off, ""), free);
    assert_eq!(limits(off, r#"limited="false" range="-45 90""#), free);
    // ... and a range without limited is MuJoCo's error, the class's range too.
    for joint in [r#"range="-45 90""#, r#"class="r""#, r#"limited="auto" range="-45 90""#] {
        let e = mjcf_err(&t(off, joint));
        assert!(e.contains("hand.xml:2:") && e.contains("joint 'j'") && e.contains("autolimits"), "{joint}: {e}");
    }
    // limited="true" needs lower < upper, whatever autolimits says.
    for compiler in ["", off] {
        let e = mjcf_err(&t(compiler, r#"limited="true""#));
        assert!(e.contains("joint 'j'") && e.contains("without a range"), "{e}");
        let e = mjcf_err(&t(compiler, r#"limited="true" range="30 -30""#));
        assert!(e.contains("joint 'j'") && e.contains("30 -30"), "{e}");
    }
    let e = mjcf_err(&t("", r#"limited="yes" range="-1 1""#));
    assert!(e.contains("joint 'j'") && e.contains("limited='yes'"), "{e}");
    let e = mjcf_err(&t(r#"<compiler autolimits="maybe"/>"#, ""));
    assert!(e.contains("hand.xml:1:") && e.contains("autolimits='maybe'"), "{e}");
}

#[test]
fn mjcf_an_elements_own_orientation_replaces_its_classs() {
    let t = |main: &str, class: &str, own: &str| {
        format!(
            r#"<mujoco><compiler angle="radian"/><default><geom type="sphere" size="0.01" {main}/>
            <default class="c"><geom {class}/></default></default>
            <worldbody><body name="p"><body name="a"><joint name="j"/><geom class="c" pos="0.01 0 0" {own}/>
            <body name="b" pos="0.02 0 0"/></body></body></worldbody></mujoco>"#
        )
    };
    let geom_rot = |main: &str, class: &str, own: &str| {
        let h = mjcf_hand(&t(main, class, own));
        let a = &h.model.links[h.model.link_index("a").unwrap()];
        rotation_of(&a.collision[0].origin)
    };
    let quat_z = r#"quat="0.7071067811865476 0 0 0.7071067811865476""#;
    let euler_x = r#"euler="1.5707963267948966 0 0""#;
    // Each as MuJoCo 3 compiles it (geom_xmat): the nearest source that gives an
    // orientation gives all of it, whichever attribute.
    let near = |a: &crate::math::Mat3, b: &crate::math::Mat3| (a - b).norm() < 1e-12;
    assert!(near(&geom_rot("", quat_z, euler_x), &rot_x(FRAC_PI_2)));
    assert!(near(&geom_rot("", euler_x, quat_z), &rot_z(FRAC_PI_2)));
    assert!(near(&geom_rot(euler_x, r#"zaxis="1 0 0""#, ""), &rot_y(FRAC_PI_2)));
    assert!(near(&geom_rot(r#"zaxis="1 0 0""#, "", ""), &rot_y(FRAC_PI_2)));
    assert!(near(&geom_rot(euler_x, "", quat_z), &rot_z(FRAC_PI_2)));
    // Two on one element (or one class's element) are MuJoCo's error.
    let e = mjcf_err(&t("", "", &format!("{quat_z} {euler_x}")));
    assert!(e.contains("hand.xml:3:") && e.contains("orientation given twice (quat, euler)"), "{e}");
    let e = mjcf_err(&t("", &format!("{quat_z} {euler_x}"), ""));
    assert!(e.contains("hand.xml:2:") && e.contains("default class 'c'") && e.contains("twice"), "{e}");
    // Bodies take no orientation from defaults, and keep refusing two of their own.
    let e = mjcf_err(&t("", "", "").replace(r#"<body name="a">"#, &format!(r#"<body name="a" {quat_z} {euler_x}>"#)));
    assert!(e.contains("body 'a'") && e.contains("twice"), "{e}");
}

#[test]
fn mjcf_joints_of_the_root_body_are_dropped_with_a_warning_that_names_them() {
    let t = |equality: &str| {
        format!(
            r#"<mujoco><worldbody><body name="palm"><joint name="base_yaw"/><joint type="slide"/>
            <body name="a" pos="0.01 0 0"><joint name="j"/><body name="b" pos="0.01 0 0"/></body></body></worldbody>{equality}</mujoco>"#
        )
    };
    let h = mjcf_hand(&t(""));
    assert_eq!(h.model.joint_names, ["j"]);
    let w = h.warnings.join("\n");
    assert!(w.contains("body 'palm'") && w.contains("'base_yaw'") && w.contains("(unnamed, description:1:"), "{w}");
    assert!(w.contains("fixed wrist"), "{w}");
    // The root stays where the file puts it: a at 10 mm, b at 20 mm along x.
    assert!(close(&link_pos(&h, &[0.0], "b"), &Vec3::new(20.0, 0.0, 0.0)));
    // A joint of the hand coupled to one is held fixed with it (a zero row of S), with a
    // warning; a coupling of one is left out.
    let h = mjcf_hand(&t(r#"<equality><joint joint1="j" joint2="base_yaw"/></equality>"#));
    assert_eq!(h.model.coupling.as_ref().map(|s| (s.nrows(), s.ncols())), Some((1, 0)));
    assert!(
        h.warnings.iter().any(|w| w.contains("'j' is coupled to 'base_yaw' of the root body 'palm'")),
        "{:?}",
        h.warnings
    );
    let h = mjcf_hand(&t(r#"<equality><joint joint1="base_yaw" joint2="j"/></equality>"#));
    assert!(h.model.coupling.is_none());
    // A floating base (a free or ball joint of the root body) is dropped alike.
    for free in
        [r#"<freejoint name="float"/>"#, r#"<joint name="float" type="free"/>"#, r#"<joint name="float" type="ball"/>"#]
    {
        let h = mjcf_hand(&t("").replace(r#"<joint name="base_yaw"/>"#, free));
        assert_eq!(h.model.joint_names, ["j"]);
        assert!(h.warnings.join("\n").contains("'float'"), "{:?}", h.warnings);
    }
    // An equality's active must be a boolean.
    let e = mjcf_err(&t(r#"<equality><joint joint1="j" active="maybe"/></equality>"#));
    assert!(e.contains("active='maybe'"), "{e}");
    // Another unknown name gets the nearest joint of the hand.
    let e = mjcf_err(&t(r#"<equality><joint joint1="jj"/></equality>"#));
    assert!(e.contains("'jj' is not a joint of the hand (did you mean 'j'?)"), "{e}");
    // A name on the root and in the hand is one name twice.
    let e = mjcf_err(&t("").replace(r#"<joint name="j"/>"#, r#"<joint name="base_yaw"/>"#));
    assert!(e.contains("joint 'base_yaw' is defined twice"), "{e}");
    // The root's joints do not count towards the hand's joint limit.
    let many: String = (0..=crate::limits::MAX_ROBOT_JOINTS).map(|i| format!(r#"<joint name="r{i}"/>"#)).collect();
    let h = mjcf_hand(&t("").replace(r#"<joint name="base_yaw"/>"#, &many));
    assert_eq!(h.model.nq(), 1);
}

mod scope;
