//! What a description may hold and how a hand is cut out of it: nesting depth, joints
//! above `hand.root` and the joint limits, equality defaults and unmodelled constraints,
//! generated names, elements and settings that are refused.

use super::*;

#[test]
fn deeply_nested_xml_is_refused_before_parsing() {
    // Ten thousand nested frames (or unknown elements) would exhaust the stack of the
    // recursive parser and readers: a clear error instead, in both formats.
    let deep = |open: &str, close: &str, n: usize| format!("{}{}", open.repeat(n), close.repeat(n));
    let frames = format!(
        "<mujoco><worldbody><body name='p'>{}<body><joint/></body></body></worldbody></mujoco>",
        deep("<frame>", "</frame>", 10_000)
    );
    let e = import(Format::Mjcf, &frames, &ImportOptions::default()).unwrap_err().to_string();
    assert!(e.contains("nested deeper than 512"), "{e}");
    let urdf_text = format!("<robot name='r'><link name='a'>{}</link></robot>", deep("<x a='>'>", "</x>", 30_000));
    let e = import(Format::Urdf, &urdf_text, &ImportOptions::default()).unwrap_err().to_string();
    assert!(e.contains("nested deeper than 512"), "{e}");
    // At the limit, comments, CDATA, self-closing tags and quoted '>' do not count.
    let ok = format!(
        "<mujoco><!-- <a><b> --><worldbody><body name='p'><![CDATA[<c><d>]]>{}<body name='f'><joint name='j' axis='0 0 1'/><geom size='1'/></body></body></worldbody></mujoco>",
        "<frame/>".repeat(5_000)
    );
    assert!(import(Format::Mjcf, &ok, &ImportOptions::default()).is_ok());
    let at_limit = |n: usize| format!("{}{}", "<e q='>'>".repeat(n), "</e>".repeat(n));
    assert_eq!(crate::robot::first_element_deeper_than(&at_limit(512), 512), None);
    assert_eq!(crate::robot::first_element_deeper_than(&at_limit(513), 512), Some(512 * 9));
}

/// A forearm with a wrist joint carrying the palm, which carries two one-joint fingers.
const ARM_AND_HAND_MJCF: &str = r#"<mujoco><compiler angle="radian"/><worldbody>
  <body name="forearm">
    <body name="palm" pos="0 0 0.1"><joint name="wrist" axis="1 0 0"/>
      <body name="f1" pos="0.02 0 0.05"><joint name="j1" axis="0 1 0"/><body name="t1" pos="0 0 0.03"/></body>
      <body name="f2" pos="-0.02 0 0.05"><joint name="j2" axis="0 1 0"/><body name="t2" pos="0 0 0.03"/></body>
    </body>
  </body></worldbody>
  <equality><joint joint1="j2" joint2="wrist" polycoef="0 0.5 0 0 0"/></equality></mujoco>"#;

#[test]
fn joints_above_hand_root_are_not_part_of_the_hand() {
    // With the default root the wrist joint moves both fingers: refused, pointing at hand.root.
    let e = import(Format::Mjcf, ARM_AND_HAND_MJCF, &ImportOptions::default()).unwrap_err().to_string();
    assert!(e.contains("'wrist'") && e.contains("hand.root"), "{e}");
    // With hand.root = palm the wrist (the joint carrying the root) is held fixed, with a
    // warning; j2, coupled to it, is held fixed with it.
    let h =
        import(Format::Mjcf, ARM_AND_HAND_MJCF, &ImportOptions { root: Some("palm"), ..Default::default() }).unwrap();
    assert_eq!(h.model.joint_names, vec!["j1", "j2"]);
    assert!(h.warnings.iter().any(|w| w.contains("'wrist'") && w.contains("not part of the hand")), "{:?}", h.warnings);
    assert!(h.warnings.iter().any(|w| w.contains("'j2'") && w.contains("held fixed")), "{:?}", h.warnings);
    let s = h.model.coupling.clone().expect("the coupling matrix");
    assert_eq!((s.nrows(), s.ncols()), (2, 1));
    assert_eq!((s[(0, 0)], s[(1, 0)]), (1.0, 0.0));
    // The hand's kinematics hang from the palm: the tip of f1 is 50 + 30 mm above it.
    assert!(
        close(&link_pos(&h, &[0.0, 0.0], "t1"), &Vec3::new(20.0, 0.0, 80.0)),
        "{}",
        link_pos(&h, &[0.0, 0.0], "t1")
    );
    // A URDF arm below which the hand hangs: the arm's joints are not part of the hand.
    let urdf_text = r#"<robot name="arm"><link name="base"/><link name="upper"/><link name="palm"/><link name="a"/><link name="b"/>
      <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/><axis xyz="0 0 1"/><limit lower="-1" upper="1"/></joint>
      <joint name="elbow" type="revolute"><parent link="upper"/><child link="palm"/><origin xyz="0 0 0.3"/><axis xyz="0 1 0"/><limit lower="-1" upper="1"/></joint>
      <joint name="fa" type="revolute"><parent link="palm"/><child link="a"/><origin xyz="0.02 0 0.05"/><axis xyz="0 1 0"/><limit lower="0" upper="1"/></joint>
      <joint name="fb" type="revolute"><parent link="palm"/><child link="b"/><origin xyz="-0.02 0 0.05"/><axis xyz="0 1 0"/><limit lower="0" upper="1"/></joint>
    </robot>"#;
    let h = import(Format::Urdf, urdf_text, &ImportOptions { root: Some("palm"), ..Default::default() }).unwrap();
    assert_eq!(h.model.joint_names, vec!["fa", "fb"]);
    assert!(h.warnings.iter().any(|w| w.contains("'shoulder', 'elbow'")), "{:?}", h.warnings);
    // An arm joint that follows a joint of the hand: the coupling is left out, said so.
    let mimic = urdf_text.replace(
        r#"<child link="palm"/><origin xyz="0 0 0.3"/><axis xyz="0 1 0"/><limit lower="-1" upper="1"/>"#,
        r#"<child link="palm"/><origin xyz="0 0 0.3"/><axis xyz="0 1 0"/><limit lower="-1" upper="1"/><mimic joint="fa" multiplier="2"/>"#,
    );
    assert_ne!(mimic, urdf_text);
    let h = import(Format::Urdf, &mimic, &ImportOptions { root: Some("palm"), ..Default::default() }).unwrap();
    assert!(
        h.warnings.iter().any(|w| w.contains("'elbow', which is not part of the hand, follows 'fa'")),
        "{:?}",
        h.warnings
    );
}

#[test]
fn mjcf_equality_defaults_and_unmodelled_constraints() {
    let two = |equality: &str, defaults: &str| {
        format!(
            r#"<mujoco><compiler angle="radian"/>{defaults}<worldbody><body name="p">
              <body name="a" pos="0.02 0 0"><joint name="j0" axis="0 1 0"/><body name="ta" pos="0 0 0.03"/></body>
              <body name="b" pos="-0.02 0 0"><joint name="j1" axis="0 1 0"/><body name="tb" pos="0 0 0.03"/></body>
            </body></worldbody><equality>{equality}</equality></mujoco>"#
        )
    };
    let coupled = |text: &str| mjcf_hand(text).model.coupling.is_some();
    let eq = r#"<joint joint1="j1" joint2="j0" polycoef="0 0.5 0 0 0"/>"#;
    assert!(coupled(&two(eq, "")));
    // <default><equality active="false"/> (main, or the element's class) turns it off, as in MuJoCo.
    assert!(!coupled(&two(eq, r#"<default><equality active="false"/></default>"#)));
    let classed = r#"<joint class="off" joint1="j1" joint2="j0" polycoef="0 0.5 0 0 0"/>"#;
    assert!(!coupled(&two(classed, r#"<default><default class="off"><equality active="false"/></default></default>"#)));
    // The joint defaults do not apply to an equality, and an equality's hold no polycoef.
    assert!(coupled(&two(eq, r#"<default><joint active="false"/></default>"#)));
    let e = import(
        Format::Mjcf,
        &two(eq, r#"<default><equality polycoef="0 2 0 0 0"/></default>"#),
        &ImportOptions::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("<equality polycoef>") && e.contains("only active, solref and solimp"), "{e}");
    // Closed loops and tendon couplings are not modelled: a warning names each.
    let h = mjcf_hand(&two(r#"<connect body1="ta" body2="tb" anchor="0 0 0"/><weld body1="a"/>"#, ""));
    assert!(h.warnings.iter().any(|w| w.contains("<equality><connect> is ignored")), "{:?}", h.warnings);
    assert!(h.warnings.iter().any(|w| w.contains("<equality><weld> is ignored")), "{:?}", h.warnings);
}

#[test]
fn an_unnamed_body_never_takes_a_written_name() {
    // The third body has no name and would be body2... were a body not written so.
    let text = r#"<mujoco><compiler angle="radian"/><worldbody><body name="p">
      <body name="body2" pos="0.02 0 0"><joint name="j0" axis="0 1 0"/><body name="ta" pos="0 0 0.03"/></body>
      <body pos="-0.02 0 0"><joint name="j1" axis="0 1 0"/><body name="tb" pos="0 0 0.03"/></body>
    </body></worldbody></mujoco>"#;
    let h = mjcf_hand(text);
    assert!(h.model.link_index("body2").is_some() && h.model.link_index("body3").is_some());
    assert!(close(&link_pos(&h, &[0.0, 0.0], "body2"), &Vec3::new(20.0, 0.0, 0.0)));
}

#[test]
fn an_unnamed_joint_never_takes_a_written_name() {
    // The joint of body a has no name; body b's is written "joint0" and j2 follows it.
    let text = r#"<mujoco><compiler angle="radian"/><worldbody><body name="p">
      <body name="a" pos="0.02 0 0"><joint axis="0 1 0"/><body name="ta" pos="0 0 0.03"/></body>
      <body name="b" pos="-0.02 0 0"><joint name="joint0" axis="0 1 0"/><body name="tb" pos="0 0 0.03"/></body>
      <body name="c" pos="0 0.02 0"><joint name="j2" axis="0 1 0"/><body name="tc" pos="0 0 0.03"/></body>
    </body></worldbody><equality><joint joint1="j2" joint2="joint0" polycoef="0 0.5 0 0 0"/></equality></mujoco>"#;
    let h = mjcf_hand(text);
    assert_eq!(h.model.joint_names, vec!["joint0_", "joint0", "j2"]);
    let s = h.model.coupling.clone().unwrap();
    // Columns: the independent joints (the unnamed one, joint0); j2 = 0.5 joint0.
    assert_eq!((s[(2, 0)], s[(2, 1)]), (0.0, 0.5));
}

#[test]
fn mjcf_composition_and_global_coordinates_are_refused() {
    let e = mjcf_err(
        "<mujoco><worldbody><body name='p'><attach model='m' body='b' prefix='x'/></body></worldbody></mujoco>",
    );
    assert!(e.contains("<attach> is not supported"), "{e}");
    let e = mjcf_err(
        "<mujoco><compiler coordinate='global'/><worldbody><body name='p'><body><joint/></body></body></worldbody></mujoco>",
    );
    assert!(e.contains("coordinate='global'") && e.contains("only local"), "{e}");
}

#[test]
fn the_joint_limit_is_the_hands_not_the_descriptions() {
    // A 70-joint arm chain, then a palm with two one-joint fingers.
    let n_arm = 70;
    let mut links = String::from(r#"<link name="l0"/>"#);
    let mut joints = String::new();
    for i in 1..=n_arm {
        links.push_str(&format!(r#"<link name="l{i}"/>"#));
        joints.push_str(&format!(
            r#"<joint name="arm{i}" type="revolute"><parent link="l{}"/><child link="l{i}"/><origin xyz="0 0 0.01"/><axis xyz="0 1 0"/><limit lower="-1" upper="1"/></joint>"#,
            i - 1
        ));
    }
    let hand = format!(
        r#"<link name="fa"/><link name="fb"/>
        <joint name="a" type="revolute"><parent link="l{n_arm}"/><child link="fa"/><origin xyz="0.02 0 0.05"/><axis xyz="0 1 0"/><limit lower="0" upper="1"/></joint>
        <joint name="b" type="revolute"><parent link="l{n_arm}"/><child link="fb"/><origin xyz="-0.02 0 0.05"/><axis xyz="0 1 0"/><limit lower="0" upper="1"/></joint>"#
    );
    let text = format!(r#"<robot name="arm">{links}{joints}{hand}</robot>"#);
    let palm = format!("l{n_arm}");
    let h = import(Format::Urdf, &text, &ImportOptions { root: Some(&palm), ..Default::default() }).unwrap();
    assert_eq!(h.model.joint_names, ["a", "b"]);
    // From the arm's base, the hand would have 72 joints (and shared ones): refused.
    assert!(import(Format::Urdf, &text, &ImportOptions::default()).is_err());
    // A hand of 65 fingers' joints is refused by the hand's limit, naming it.
    let fingers: String = (0..=crate::limits::MAX_ROBOT_JOINTS)
        .map(|i| {
            format!(
                r#"<link name="f{i}"/><joint name="j{i}" type="revolute"><parent link="p"/><child link="f{i}"/><origin xyz="0 0 0.01"/><axis xyz="0 1 0"/><limit lower="0" upper="1"/></joint>"#
            )
        })
        .collect();
    let e = import(
        Format::Urdf,
        &format!(r#"<robot name="many"><link name="p"/>{fingers}</robot>"#),
        &ImportOptions::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("65 movable joints, at most 64"), "{e}");
}

/// An MJCF whose elements nest exactly [`crate::limits::MAX_XML_DEPTH`] deep: 254 bodies,
/// each in a frame of its parent, carrying a one-joint finger at the bottom.
fn mjcf_at_the_nesting_limit() -> String {
    let chain = 254;
    let mut text = String::from("<mujoco><worldbody>");
    for k in 0..chain {
        text.push_str(&format!("<body name='b{k}' pos='0 0 0.001'><frame>"));
    }
    text.push_str("<body name='f' pos='0 0 0.01'><joint name='j' axis='0 1 0'/><geom size='0.005'></geom></body>");
    text.push_str(&"</frame></body>".repeat(chain));
    text.push_str("</worldbody></mujoco>");
    text
}

#[test]
fn a_description_nested_to_the_limit_imports() {
    let text = mjcf_at_the_nesting_limit();
    assert_eq!(crate::robot::first_element_deeper_than(&text, crate::limits::MAX_XML_DEPTH), None);
    assert!(crate::robot::first_element_deeper_than(&text, crate::limits::MAX_XML_DEPTH - 1).is_some());
    // On a thread with the stack the engine asks for untrusted input (an unoptimised
    // build needs about 4 MiB here, more than a test thread's 2 MiB).
    let h = std::thread::Builder::new()
        .stack_size(crate::limits::STACK_BYTES)
        .spawn(move || import(Format::Mjcf, &text, &ImportOptions::default()))
        .unwrap()
        .join()
        .unwrap()
        .unwrap();
    assert_eq!(h.model.joint_names, vec!["j"]);
    // 254 bodies 1 mm apart, then the finger's 10 mm.
    assert!(close(&link_pos(&h, &[0.0], "f"), &Vec3::new(0.0, 0.0, 264.0)), "{}", link_pos(&h, &[0.0], "f"));
}
