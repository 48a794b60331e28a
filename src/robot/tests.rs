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
