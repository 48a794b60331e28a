//! The files a robot description names: MJCF `<include>`s, collision meshes read into
//! their convex hulls, visual meshes looked for; and every bad input of the contract
//! (`shared/robot-hands.md`) named by its element or file.
#![cfg(not(target_arch = "wasm32"))]

use syngrasp::math::Vec3;
use syngrasp::robot::files::MemoryFiles;
use syngrasp::robot::{import, Format, ImportOptions, ImportedHand};

fn mjcf_with(text: &str, files: &MemoryFiles, base_dir: &str) -> Result<ImportedHand, String> {
    let opts = ImportOptions { file: "hand.xml", base_dir, files: Some(files), ..Default::default() };
    import(Format::Mjcf, text, &opts).map_err(|e| e.to_string())
}

fn urdf_with(text: &str, files: &MemoryFiles) -> Result<ImportedHand, String> {
    let opts = ImportOptions { file: "hand.urdf", base_dir: "robots", files: Some(files), ..Default::default() };
    import(Format::Urdf, text, &opts).map_err(|e| e.to_string())
}

const MAIN: &str = r#"<mujoco model="two files">
  <compiler angle="radian"/>
  <include file="defaults.xml"/>
  <worldbody>
    <body name="palm">
      <include file="parts/finger.xml"/>
    </body>
  </worldbody>
</mujoco>"#;

const DEFAULTS: &str = r#"<mujoco><default><joint axis="0 1 0" range="0 1.5"/></default></mujoco>"#;

const FINGER: &str = r#"<mujoco>
  <body name="prox" pos="0.01 0 0">
    <joint name="j0"/>
    <geom type="capsule" fromto="0 0 0 0 0 0.04" size="0.008"/>
    <body name="dist" pos="0 0 0.04">
      <joint name="j1"/>
      <body name="tip" pos="0 0 0.03"/>
    </body>
  </body>
</mujoco>"#;

fn two_files() -> MemoryFiles {
    let mut f = MemoryFiles::new();
    f.insert("models/defaults.xml", DEFAULTS);
    f.insert("models/parts/finger.xml", FINGER);
    f
}

#[test]
fn mjcf_include_splices_the_files_where_they_are_named() {
    let h = mjcf_with(MAIN, &two_files(), "models").unwrap();
    let m = &h.model;
    assert_eq!(m.joint_names, ["j0", "j1"]);
    // The included <default> applies: axis y, range in radians (the main file's compiler).
    assert_eq!(m.limits, vec![(0.0, 1.5), (0.0, 1.5)]);
    assert!((m.fingers[0].links[0].axis - Vec3::y()).norm() < 1e-15);
    // Positions in mm: the tip 10 mm along x and 70 mm up at q = 0.
    let kin = m.kinematics(&h.placement, &[0.0, 0.0]).unwrap();
    let tip = kin.fingertips()[0];
    assert!((tip - Vec3::new(10.0, 0.0, 70.0)).norm() < 1e-9, "{tip:?}");
    // The included capsule is prox's collision geometry.
    let prox = &m.links[m.link_index("prox").unwrap()];
    assert_eq!(prox.collision.len(), 1);
}

#[test]
fn mjcf_include_errors_name_the_include_and_the_file() {
    // A missing file: the <include> (file, line, column) and the path looked for.
    let mut only_defaults = MemoryFiles::new();
    only_defaults.insert("models/defaults.xml", DEFAULTS);
    let e = mjcf_with(MAIN, &only_defaults, "models").unwrap_err();
    assert!(e.contains("hand.xml:6:") && e.contains("<include>") && e.contains("parts/finger.xml"), "{e}");
    assert!(e.contains("not found"), "{e}");
    // Without a file lookup an include cannot be followed, and says so.
    let opts = ImportOptions { file: "hand.xml", ..Default::default() };
    let e = import(Format::Mjcf, MAIN, &opts).unwrap_err().to_string();
    assert!(e.contains("<include>") && e.contains("defaults.xml") && e.contains("no included file"), "{e}");
    // A cycle: a.xml includes b.xml includes a.xml.
    let mut cyc = MemoryFiles::new();
    cyc.insert("a.xml", r#"<mujoco><include file="b.xml"/></mujoco>"#);
    cyc.insert("b.xml", r#"<mujoco><include file="a.xml"/></mujoco>"#);
    let main = r#"<mujoco><include file="a.xml"/><worldbody><body name="p"/></worldbody></mujoco>"#;
    let e = mjcf_with(main, &cyc, "").unwrap_err();
    assert!(e.contains("includes itself") && e.contains("a.xml"), "{e}");
    // An error inside an included file names that file, line and column.
    let mut bad = two_files();
    bad.insert(
        "models/parts/finger.xml",
        FINGER.replace("<joint name=\"j1\"/>", "<joint name=\"j1\" axis=\"0 0 0\"/>"),
    );
    let e = mjcf_with(MAIN, &bad, "models").unwrap_err();
    assert!(e.contains("models/parts/finger.xml:6:") && e.contains("joint 'j1'") && e.contains("axis is zero"), "{e}");
    // The included file must be an MJCF document.
    let mut not_mjcf = two_files();
    not_mjcf.insert("models/defaults.xml", "<robot/>");
    let e = mjcf_with(MAIN, &not_mjcf, "models").unwrap_err();
    assert!(e.contains("models/defaults.xml:1:1") && e.contains("<mujoco>"), "{e}");
    // Malformed XML in an included file: its line and column.
    let mut broken = two_files();
    broken.insert("models/defaults.xml", "<mujoco>\n  <default>\n</mujoco>");
    let e = mjcf_with(MAIN, &broken, "models").unwrap_err();
    assert!(e.contains("models/defaults.xml:3:") && e.contains("malformed XML"), "{e}");
}

#[test]
fn mjcf_include_chains_are_bounded() {
    // f0 includes f1 includes ... f99: deeper than the nesting limit.
    let mut deep = MemoryFiles::new();
    for i in 0..100 {
        deep.insert(&format!("f{i}.xml"), format!(r#"<mujoco><include file="f{}.xml"/></mujoco>"#, i + 1));
    }
    let main = r#"<mujoco><include file="f0.xml"/><worldbody><body name="p"/></worldbody></mujoco>"#;
    let e = mjcf_with(main, &deep, "").unwrap_err();
    assert!(e.contains("nested more than") && e.contains("<include>"), "{e}");
}

/// A cube of side 20 mm (in metres), centred on the origin, as OBJ.
fn cube_obj() -> String {
    let mut s = String::new();
    for i in 0..8 {
        let c = |b: usize| if i >> b & 1 == 1 { 0.01 } else { -0.01 };
        s.push_str(&format!("v {} {} {}\n", c(0), c(1), c(2)));
    }
    for f in [[1, 3, 4, 2], [5, 6, 8, 7], [1, 2, 6, 5], [3, 7, 8, 4], [1, 5, 7, 3], [2, 4, 8, 6]] {
        s.push_str(&format!("f {} {} {}\nf {} {} {}\n", f[0], f[1], f[2], f[0], f[2], f[3]));
    }
    s
}

fn mesh_finger_urdf(collision: &str, visual: &str) -> String {
    format!(
        r#"<robot name="m"><link name="palm"/>
        <link name="l1">
          <visual><geometry><mesh filename="{visual}"/></geometry></visual>
          <collision><origin xyz="0 0 0.1"/><geometry><mesh filename="{collision}" scale="2 1 1"/></geometry></collision>
        </link>
        <link name="tip"/>
        <joint name="j0" type="revolute"><parent link="palm"/><child link="l1"/><axis xyz="0 1 0"/><limit lower="0" upper="1.5"/></joint>
        <joint name="t" type="fixed"><parent link="l1"/><child link="tip"/><origin xyz="0 0 0.1"/></joint></robot>"#
    )
}

#[test]
fn a_urdf_collision_mesh_is_read_into_its_scaled_convex_hull() {
    let mut files = MemoryFiles::new();
    files.insert("robots/meshes/cube.obj", cube_obj());
    files.insert("robots/meshes/look.obj", cube_obj());
    let h = urdf_with(&mesh_finger_urdf("package://m/meshes/cube.obj", "meshes/look.obj"), &files).unwrap();
    assert!(h.warnings.is_empty(), "{:?}", h.warnings);
    let l1 = &h.model.links[h.model.link_index("l1").unwrap()];
    let hull = l1.collision[0].hull.as_ref().expect("the collision mesh's hull");
    assert_eq!(hull.points().len(), 8);
    // Scaled per axis (x by 2) and to mm: half extents 20, 10, 10.
    let ext = hull.vertices().fold(Vec3::zeros(), |e, p| e.sup(&p.abs()));
    // mesh-loader reads single-precision coordinates.
    assert!((ext - Vec3::new(20.0, 10.0, 10.0)).norm() < 1e-5, "{ext:?}");
    // The visual mesh is only looked for: it has no hull.
    assert!(l1.visual[0].hull.is_none());
}

#[test]
fn a_mesh_that_cannot_be_used_is_a_warning_naming_it_and_the_hand_loads() {
    let cases: [(&str, String, &str); 5] = [
        ("missing.obj", String::new(), "not found"),
        ("nan.obj", cube_obj().replacen("v -0.01 -0.01 -0.01", "v nan 0 0", 1), "not a finite number"),
        ("flat.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n".into(), "flat"),
        ("degenerate.obj", format!("{}f 1 1 2\n", cube_obj()), "degenerate"),
        ("mesh.dae", "<COLLADA/>".into(), "not an OBJ or STL"),
    ];
    for (name, text, needle) in cases {
        let mut files = MemoryFiles::new();
        if !text.is_empty() {
            files.insert(&format!("robots/{name}"), text);
        }
        let h = urdf_with(&mesh_finger_urdf(name, name), &files).unwrap_or_else(|e| panic!("{name}: {e}"));
        let w = h.warnings.join("\n");
        assert!(w.contains(&format!("robots/{name}")) && w.contains(needle), "{name}: {w}");
        assert!(w.contains("link 'l1' <collision>"), "{name}: {w}");
        let l1 = &h.model.links[h.model.link_index("l1").unwrap()];
        assert!(l1.collision[0].hull.is_none(), "{name}");
    }
    // Over the triangle limit: refused with the file and its count.
    let mut big = String::from("v 0 0 0\nv 1 0 0\nv 0 1 0\n");
    big.push_str(&"f 1 2 3\n".repeat(syngrasp::limits::MAX_MESH_TRIANGLES + 1));
    let mut files = MemoryFiles::new();
    files.insert("robots/big.obj", big);
    let h = urdf_with(&mesh_finger_urdf("big.obj", "big.obj"), &files).unwrap();
    let w = h.warnings.join("\n");
    assert!(w.contains("robots/big.obj") && w.contains("200001 triangles, at most 200000"), "{w}");
}

#[test]
fn bad_descriptions_name_the_element() {
    let urdf = |body: &str| format!("<robot name='t'><link name='a'/><link name='b'/>{body}</robot>");
    let cases_urdf = [
        (urdf("<joint name='j' type='revolute'><child link='b'/></joint>"), "joint 'j' has no <parent>"),
        (urdf("<joint name='j'><parent link='a'/><child link='b'/></joint>"), "joint 'j' has no type"),
        (urdf("<joint name='j' type='hinge'><parent link='a'/><child link='b'/></joint>"), "unknown joint type 'hinge'"),
        (
            urdf("<joint name='j' type='revolute'><parent link='a'/><child link='b'/><axis xyz='0 0 0'/></joint>"),
            "joint 'j': the axis is zero",
        ),
        (
            urdf("<joint name='j' type='fixed'><parent link='a'/><child link='b'/></joint><joint name='j' type='fixed'><parent link='b'/><child link='a'/></joint>"),
            "joint 'j' is defined twice",
        ),
        (
            urdf("<joint name='j' type='revolute'><parent link='a'/><child link='b'/><origin xyz='0 nan 0'/></joint>"),
            "<origin xyz>",
        ),
        ("<robot name='t'><link name='a'>".into(), "hand.urdf:1:"),
    ];
    for (t, needle) in &cases_urdf {
        let e = import(Format::Urdf, t, &ImportOptions { file: "hand.urdf", ..Default::default() }).unwrap_err();
        assert!(e.to_string().contains(needle), "{e} lacks {needle}");
        assert!(e.to_string().contains("hand.urdf:"), "{e} names no position");
    }
    let mj = |body: &str| format!("<mujoco><worldbody><body name='p'>{body}</body></worldbody></mujoco>");
    let cases_mjcf = [
        (mj("<body name='a'><joint name='j' type='screw'/></body>"), "unknown joint type 'screw'"),
        (mj("<body name='a'><joint name='j' type='free'/></body>"), "free joint is not supported"),
        (
            mj("<body name='a'><joint name='j'/><body name='b'><joint name='j'/></body></body>"),
            "joint 'j' is defined twice",
        ),
        (mj("<body name='a' quat='0 0 0 0'><joint/></body>"), "zero quaternion"),
        (mj("<body name='a' euler='1 2'><joint/></body>"), "euler"),
    ];
    for (t, needle) in &cases_mjcf {
        let e = import(Format::Mjcf, t, &ImportOptions { file: "hand.xml", ..Default::default() }).unwrap_err();
        assert!(e.to_string().contains(needle), "{e} lacks {needle}");
        assert!(e.to_string().contains("hand.xml:1:"), "{e} names no position");
    }
}

#[test]
fn mjcf_collision_geoms_follow_contype_and_conaffinity() {
    let t = r#"<mujoco><worldbody><body name="p"><body name="a"><joint/>
        <geom type="ellipsoid" size="0.01 0.02 0.03"/>
        <geom type="box" size="0.01 0.01 0.01" contype="0" conaffinity="0"/>
        <geom type="sphere" size="0.005" contype="0" conaffinity="1"/>
        <geom type="sphere"/>
        <body name="b" pos="0 0 0.05"/></body></body></worldbody></mujoco>"#;
    let h = import(Format::Mjcf, t, &ImportOptions::default()).unwrap();
    let a = &h.model.links[h.model.link_index("a").unwrap()];
    let kinds: Vec<&str> = a.collision.iter().map(|g| g.kind.name()).collect();
    // The sphere without a size is not a usable collision geom: a warning names it.
    assert_eq!(kinds, ["ellipsoid", "sphere"]);
    assert_eq!(a.collision[0].size, [10.0, 20.0, 30.0]);
    assert_eq!(a.visual.len(), 1);
    assert!(h.warnings.iter().any(|w| w.contains("sphere radius of 0 mm")), "{:?}", h.warnings);
}

#[test]
fn mjcf_meshdir_takes_precedence_over_assetdir() {
    let t = |compiler: &str| {
        format!(
            r#"<mujoco><compiler {compiler}/><asset><mesh name="m" file="cube.obj"/></asset>
            <worldbody><body name="p"><body name="a"><joint name="j"/><geom type="mesh" mesh="m"/>
            <body name="b" pos="0.05 0 0"/></body></body></worldbody></mujoco>"#
        )
    };
    // Two cubes of one name: 20 mm under meshes/, 40 mm (scaled) under assets/.
    let mut files = MemoryFiles::new();
    files.insert("models/meshes/cube.obj", cube_obj());
    files.insert("models/assets/cube.obj", cube_obj().replace("0.01", "0.02"));
    let extent = |compiler: &str| {
        let h = mjcf_with(&t(compiler), &files, "models").unwrap();
        assert!(h.warnings.is_empty(), "{compiler}: {:?}", h.warnings);
        let a = &h.model.links[h.model.link_index("a").unwrap()];
        let hull = a.collision[0].hull.as_ref().expect("the mesh's hull");
        (a.collision[0].mesh.clone().unwrap(), hull.vertices().fold(0.0f64, |e, p| e.max(p.x.abs())))
    };
    let (path, e) = extent(r#"meshdir="meshes" assetdir="assets""#);
    assert_eq!(path, "models/meshes/cube.obj");
    assert!((e - 10.0).abs() < 1e-5, "{e}");
    let (path, e) = extent(r#"assetdir="assets""#);
    assert_eq!(path, "models/assets/cube.obj");
    assert!((e - 20.0).abs() < 1e-5, "{e}");
}

const PACKAGE_XML: &str = r#"<?xml version="1.0"?>
<package format="3">
  <name>my_hand</name>
  <version>1.0.0</version>
  <description>a hand</description>
</package>"#;

/// Imports `text` as the description at `dir/hand.urdf` through `files`.
fn urdf_in(text: &str, dir: &str, files: &dyn syngrasp::robot::files::FileSource) -> ImportedHand {
    let opts = ImportOptions { file: "hand.urdf", base_dir: dir, files: Some(files), ..Default::default() };
    import(Format::Urdf, text, &opts).unwrap()
}

/// The collision mesh of link `l1`: its path and its hull's half extent along y (10 mm
/// for [`cube_obj`], 20 mm for the decoys, twice as large).
fn l1_mesh(h: &ImportedHand) -> (String, f64) {
    let l1 = &h.model.links[h.model.link_index("l1").unwrap()];
    let g = &l1.collision[0];
    let e = g.hull.as_ref().map(|h| h.vertices().fold(0.0f64, |e, p| e.max(p.y.abs()))).unwrap_or(0.0);
    (g.mesh.clone().unwrap(), e)
}

#[test]
fn package_urls_are_found_in_the_ros_layout_on_disk() {
    use syngrasp::robot::files::DirFiles;
    let root = std::env::temp_dir().join(format!("syngrasp-ros-layout-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let write = |rel: &str, text: &str| {
        let p = root.join(rel);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(p, text).unwrap();
    };
    let big = cube_obj().replace("0.01", "0.02");
    // A package whose directory is named otherwise (a clone), found by its package.xml;
    // a decoy of the same name beside the description is not taken.
    write("ws/src/hand-repo-main/package.xml", PACKAGE_XML);
    write("ws/src/hand-repo-main/urdf/hand.urdf", "");
    write("ws/src/hand-repo-main/meshes/collision/cube.obj", &cube_obj());
    write("ws/src/hand-repo-main/meshes/visual/look.obj", &cube_obj());
    write("ws/src/hand-repo-main/urdf/meshes/collision/cube.obj", &big);
    // A package named by its directory (no package.xml), and another package of the workspace.
    write("ws/src/plain_hand/urdf/hand.urdf", "");
    write("ws/src/plain_hand/meshes/cube.obj", &cube_obj());
    write("ws/src/shared_meshes/meshes/look.obj", &cube_obj());
    // No package.xml and another name: the description's parent directory.
    write("elsewhere/urdf/hand.urdf", "");
    write("elsewhere/meshes/cube.obj", &cube_obj());
    let dir = |rel: &str| root.join(rel).to_string_lossy().to_string();

    let d = dir("ws/src/hand-repo-main/urdf");
    let h = urdf_in(
        &mesh_finger_urdf("package://my_hand/meshes/collision/cube.obj", "package://my_hand/meshes/visual/look.obj"),
        &d,
        &DirFiles,
    );
    assert!(h.warnings.is_empty(), "{:?}", h.warnings);
    let (path, e) = l1_mesh(&h);
    assert_eq!(path, format!("{}/meshes/collision/cube.obj", dir("ws/src/hand-repo-main")));
    assert!((e - 10.0).abs() < 1e-5, "the package's cube, not the decoy: {e}");

    let h = urdf_in(
        &mesh_finger_urdf("package://plain_hand/meshes/cube.obj", "package://shared_meshes/meshes/look.obj"),
        &dir("ws/src/plain_hand/urdf"),
        &DirFiles,
    );
    assert!(h.warnings.is_empty(), "{:?}", h.warnings);
    assert_eq!(l1_mesh(&h).0, format!("{}/meshes/cube.obj", dir("ws/src/plain_hand")));
    let l1 = &h.model.links[h.model.link_index("l1").unwrap()];
    assert_eq!(l1.visual[0].mesh.clone().unwrap(), format!("{}/meshes/look.obj", dir("ws/src/shared_meshes")));

    let h = urdf_in(
        &mesh_finger_urdf("package://unknown/meshes/cube.obj", "../meshes/cube.obj"),
        &dir("elsewhere/urdf"),
        &DirFiles,
    );
    assert!(h.warnings.is_empty(), "{:?}", h.warnings);
    assert_eq!(l1_mesh(&h).0, format!("{}/meshes/cube.obj", dir("elsewhere")));

    // Through a scene on disk, its path relative to the scene file.
    let mut scene = syngrasp::Scene::from_value(&serde_json::json!({
        "version": 1, "hand": { "urdf": "src/hand-repo-main/urdf/hand.urdf" }
    }))
    .unwrap();
    write(
        "ws/src/hand-repo-main/urdf/hand.urdf",
        &mesh_finger_urdf("package://my_hand/meshes/collision/cube.obj", "package://my_hand/meshes/visual/look.obj"),
    );
    scene.load_files(&root.join("ws")).unwrap();
    let syngrasp::scene::HandSpec::Robot(spec) = &scene.hand else { panic!("a robot hand") };
    let h = spec.imported.as_ref().unwrap();
    assert!(h.warnings.is_empty(), "{:?}", h.warnings);
    let (path, e) = l1_mesh(h);
    assert_eq!(path, format!("{}/meshes/collision/cube.obj", dir("ws/src/hand-repo-main")));
    assert!((e - 10.0).abs() < 1e-5, "{e}");

    // Found nowhere: a warning naming the package's directory, and the hand loads.
    let h = urdf_in(
        &mesh_finger_urdf("package://my_hand/meshes/none.obj", "package://my_hand/meshes/none.obj"),
        &d,
        &DirFiles,
    );
    let w = h.warnings.join("\n");
    assert!(w.contains(&format!("{}/meshes/none.obj", dir("ws/src/hand-repo-main"))) && w.contains("not found"), "{w}");
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn package_urls_go_through_the_file_lookup_in_memory_too() {
    let big = cube_obj().replace("0.01", "0.02");
    let text =
        mesh_finger_urdf("package://my_hand/meshes/collision/cube.obj", "package://my_hand/meshes/visual/look.obj");
    // The ROS layout by path: the package root's file, not the same name beside the description.
    let mut files = MemoryFiles::new();
    files.insert("ws/src/hand-repo-main/package.xml", PACKAGE_XML);
    files.insert("ws/src/hand-repo-main/meshes/collision/cube.obj", cube_obj());
    files.insert("ws/src/hand-repo-main/meshes/visual/look.obj", cube_obj());
    files.insert("ws/src/hand-repo-main/urdf/meshes/collision/cube.obj", big.clone());
    let h = urdf_in(&text, "ws/src/hand-repo-main/urdf", &files);
    assert!(h.warnings.is_empty(), "{:?}", h.warnings);
    let (path, e) = l1_mesh(&h);
    assert_eq!(path, "ws/src/hand-repo-main/meshes/collision/cube.obj");
    assert!((e - 10.0).abs() < 1e-5, "{e}");
    // A package.xml naming another package does not make a root; the description's
    // directory comes before its parent.
    let mut other = files.clone();
    other.insert("ws/src/hand-repo-main/package.xml", PACKAGE_XML.replace("my_hand", "not_mine"));
    let (path, e) = l1_mesh(&urdf_in(&text, "ws/src/hand-repo-main/urdf", &other));
    assert_eq!(path, "ws/src/hand-repo-main/urdf/meshes/collision/cube.obj");
    assert!((e - 20.0).abs() < 1e-5, "{e}");
    // The page: files opened by name only, found by their names.
    let mut page = MemoryFiles::new();
    page.insert("cube.obj", cube_obj());
    page.insert("look.obj", cube_obj());
    let h = urdf_in(&text, "", &page);
    assert!(h.warnings.is_empty(), "{:?}", h.warnings);
    assert!((l1_mesh(&h).1 - 10.0).abs() < 1e-5);
}

#[test]
fn a_nested_include_falls_back_to_the_including_files_directory() {
    // main includes parts/a.xml, which includes b.xml: MuJoCo looks in the main file's
    // directory first, then in parts/.
    let main = r#"<mujoco><worldbody><body name="palm"><include file="parts/a.xml"/></body></worldbody></mujoco>"#;
    let a = r#"<mujoco><include file="b.xml"/></mujoco>"#;
    let b = |name: &str| {
        format!(
            r#"<mujoco><body name="{name}" pos="0.01 0 0"><joint name="j0" axis="0 1 0"/><body name="tip" pos="0 0 0.03"/></body></mujoco>"#
        )
    };
    let mut only_beside = MemoryFiles::new();
    only_beside.insert("models/parts/a.xml", a);
    only_beside.insert("models/parts/b.xml", b("in_parts"));
    // Another b.xml elsewhere, so that a lookup by the bare name cannot find it instead.
    only_beside.insert("elsewhere/b.xml", b("elsewhere"));
    let h = mjcf_with(main, &only_beside, "models").unwrap();
    assert!(h.model.link_index("in_parts").is_some());
    // Where both exist, the main file's directory wins.
    let mut both = only_beside;
    both.insert("models/b.xml", b("in_main"));
    let h = mjcf_with(main, &both, "models").unwrap();
    assert!(h.model.link_index("in_main").is_some() && h.model.link_index("in_parts").is_none());
}
