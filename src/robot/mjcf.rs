//! MJCF reader (MuJoCo's format, <https://mujoco.readthedocs.io/en/stable/XMLreference.html>).
//!
//! Read as MuJoCo's compiler reads it: `<default>` classes and `childclass` resolved first
//! ([`defaults`]); `<compiler angle>` (degrees unless it says `radian`), `eulerseq`
//! (default `xyz`; lowercase = rotating axes, uppercase = fixed axes), `meshdir`,
//! `assetdir`, `autolimits`; bodies with `pos` and one of `quat` (w x y z), `axisangle`,
//! `euler`, `xyaxes`, `zaxis`; `hinge` and `slide` joints with `pos` (the axis passes
//! through it), `axis` (default z), `range`, `limited`, `ref`; several joints in one body
//! act in document order, each in the frame left by the ones before; `<frame>` elements;
//! `<equality><joint>` couplings. Lengths are metres in the file and millimetres here.
//!
//! Where MuJoCo's compiler refuses a model the reader does too, with the element named:
//! a `range` without `limited` under `autolimits="false"`, a limited joint whose range is
//! not `lower < upper`, two orientation attributes on one element.

mod defaults;
pub mod include;

pub use defaults::Defaults;

use super::{
    numbers, quat_wxyz, rot_x, rot_y, rot_z, vec3, Coupling, Description, Geom, GeomKind, ImportOptions, JointDesc,
    JointKind, LinkDesc, MM_PER_M,
};
use crate::limits;
use crate::math::{homogeneous, Mat3, Mat4, Real, Vec3};
use defaults::{own_orientation, Resolved, MAIN};
use roxmltree::{Document, Node};
use std::collections::HashMap;
use std::f64::consts::PI;

type R<T> = std::result::Result<T, String>;

/// The `<compiler>` settings that change how numbers are read.
#[derive(Debug, Clone)]
pub struct Compiler {
    /// Angles in degrees (MuJoCo's default) or radians.
    pub degrees: bool,
    /// Euler sequence, three of `xyzXYZ`.
    pub eulerseq: [u8; 3],
    pub meshdir: Option<String>,
    pub assetdir: Option<String>,
    /// `limited="auto"` is inferred from `range` (MuJoCo's default true); when false, a
    /// joint with a range must say `limited`.
    pub autolimits: bool,
}

impl Default for Compiler {
    fn default() -> Self {
        Compiler { degrees: true, eulerseq: *b"xyz", meshdir: None, assetdir: None, autolimits: true }
    }
}

impl Compiler {
    fn angle(&self, a: Real) -> Real {
        if self.degrees {
            a.to_radians()
        } else {
            a
        }
    }
}

struct Reader<'a> {
    spliced: &'a include::Spliced,
    opts: &'a ImportOptions<'a>,
    compiler: Compiler,
    defaults: Defaults,
    /// Mesh asset name -> (file, scale).
    meshes: HashMap<String, (String, Vec3)>,
    links: Vec<LinkDesc>,
    joints: Vec<JointDesc>,
    names: HashMap<String, usize>,
    /// Named joints of the hand.
    joint_names: HashMap<String, ()>,
    /// Named joints of the root body (not part of the hand) -> the root body's name.
    root_joints: HashMap<String, String>,
    movable: usize,
    couplings: Option<Vec<Coupling>>,
    warnings: Vec<String>,
    mesh_files: super::files::MeshFiles<'a>,
}

/// Reads an MJCF document into a description (lengths in mm).
pub fn read(text: &str, opts: &ImportOptions) -> R<Description> {
    let file = opts.file;
    let spliced = include::splice(text, file, opts.base_dir, opts.files)?;
    let doc = super::parse_xml(&spliced.text, file)?;
    let position = |_: &Document, n: Node, _: &str| spliced.position(n.range().start);
    let root = doc.root_element();
    if root.tag_name().name() != "mujoco" {
        return Err(format!(
            "{}: the root element is <{}>, an MJCF's is <mujoco>",
            position(&doc, root, file),
            root.tag_name().name()
        ));
    }
    let mut compiler = Compiler::default();
    for c in root.children().filter(|n| n.has_tag_name("compiler")) {
        let at = position(&doc, c, file);
        if let Some(a) = c.attribute("angle") {
            compiler.degrees = match a {
                "degree" => true,
                "radian" => false,
                other => return Err(format!("{at}: <compiler angle='{other}'> (expected degree or radian)")),
            };
        }
        if let Some(s) = c.attribute("eulerseq") {
            let b = s.as_bytes();
            if b.len() != 3 || !b.iter().all(|c| b"xyzXYZ".contains(c)) {
                return Err(format!("{at}: <compiler eulerseq='{s}'> (expected three of x y z X Y Z)"));
            }
            compiler.eulerseq = [b[0], b[1], b[2]];
        }
        if let Some(s) = c.attribute("meshdir") {
            compiler.meshdir = Some(s.to_string());
        }
        if let Some(s) = c.attribute("assetdir") {
            compiler.assetdir = Some(s.to_string());
        }
        if let Some(s) = c.attribute("autolimits") {
            compiler.autolimits = match s {
                "true" => true,
                "false" => false,
                other => return Err(format!("{at}: <compiler autolimits='{other}'> (expected true or false)")),
            };
        }
    }
    let defaults = Defaults::read(root, &|n| spliced.position(n.range().start))?;
    let mut r = Reader {
        spliced: &spliced,
        opts,
        compiler,
        defaults,
        meshes: HashMap::new(),
        links: vec![],
        joints: vec![],
        names: HashMap::new(),
        joint_names: HashMap::new(),
        root_joints: HashMap::new(),
        movable: 0,
        couplings: None,
        warnings: vec![],
        mesh_files: super::files::MeshFiles::new(opts.files),
    };
    r.read_assets(root)?;
    let world = root.children().filter(|n| n.has_tag_name("worldbody")).collect::<Vec<_>>();
    let bodies: Vec<Node> = world.iter().flat_map(|w| w.children().filter(|n| n.has_tag_name("body"))).collect();
    let Some(&first) = bodies.first() else {
        return Err(format!("{file}: no <body> under <worldbody>"));
    };
    for extra in &bodies[1..] {
        r.warnings.push(format!(
            "{}: body '{}' under <worldbody> is not part of the hand (the hand is the first body, '{}')",
            position(&doc, *extra, file),
            extra.attribute("name").unwrap_or("?"),
            first.attribute("name").unwrap_or("?")
        ));
    }
    let what = format!("{}: body '{}'", position(&doc, first, file), first.attribute("name").unwrap_or("?"));
    let placement = r.frame(first, MAIN, &what)?;
    let childclass = first.attribute("childclass").unwrap_or(MAIN).to_string();
    let root_link = r.body(first, None, Mat4::identity(), &childclass, 0)?;
    r.read_equality(root)?;
    let couplings = r.couplings.take().unwrap_or_default();
    Ok(Description {
        name: root.attribute("model").unwrap_or("mjcf").to_string(),
        links: r.links,
        joints: r.joints,
        couplings,
        placement,
        root: root_link,
        warnings: r.warnings,
    })
}

impl<'a> Reader<'a> {
    fn at(&self, n: Node) -> String {
        self.spliced.position(n.range().start)
    }

    fn read_assets(&mut self, root: Node) -> R<()> {
        for m in root.children().filter(|n| n.has_tag_name("asset")).flat_map(|a| a.children()) {
            if !m.has_tag_name("mesh") {
                continue;
            }
            let what = format!("{}: <mesh>", self.at(m));
            let el = Resolved::new(m, MAIN, &self.defaults, &what)?;
            let Some(f) = el.attr("file") else { continue };
            let name = match m.attribute("name") {
                Some(n) => n.to_string(),
                None => {
                    let stem = f.rsplit('/').next().unwrap_or(f);
                    stem.rsplit_once('.').map(|(s, _)| s).unwrap_or(stem).to_string()
                }
            };
            let scale = match el.attr("scale") {
                Some(s) => vec3(&numbers(s, 3, &format!("{what} scale"))?) * MM_PER_M,
                None => Vec3::repeat(MM_PER_M),
            };
            let dir = self.compiler.meshdir.as_deref().or(self.compiler.assetdir.as_deref()).unwrap_or("");
            let rel = if dir.is_empty() || f.starts_with('/') {
                f.to_string()
            } else {
                format!("{}/{}", dir.trim_end_matches('/'), f)
            };
            let path = super::urdf::resolve_mesh(&rel, self.opts.base_dir);
            self.meshes.insert(name, (path, scale));
        }
        Ok(())
    }

    /// A body's (geom's, frame's) placement `parent_from_self`: `pos` (mm) and its
    /// orientation attribute. Only geoms take them from a default class (MuJoCo has no
    /// body or frame defaults); the element's own orientation, whichever attribute it
    /// uses, replaces the class's.
    fn frame(&self, n: Node, class_of: &str, what: &str) -> R<Mat4> {
        let pos = self.position(n, class_of, what)?;
        let r = match own_orientation(n, what)? {
            Some((k, v)) => self.orientation(k, v, &format!("{what} {k}"))?,
            None => match self.defaults.orientation("geom", class_of).filter(|_| n.has_tag_name("geom")) {
                Some((c, k, v)) => self.orientation(k, v, &format!("{what} {k} (of default class '{c}')"))?,
                None => Mat3::identity(),
            },
        };
        Ok(homogeneous(&r, &pos))
    }

    /// The `pos` of a body, frame or geom (a geom's may come from its class), in mm.
    fn position(&self, n: Node, class_of: &str, what: &str) -> R<Vec3> {
        let geom = n.has_tag_name("geom");
        let pos = n.attribute("pos").or_else(|| if geom { self.defaults.get("geom", class_of, "pos") } else { None });
        match pos {
            Some(s) => Ok(vec3(&numbers(s, 3, &format!("{what} pos"))?) * MM_PER_M),
            None => Ok(Vec3::zeros()),
        }
    }

    /// The rotation of orientation attribute `k` with value `s`.
    fn orientation(&self, k: &str, s: &str, w: &str) -> R<Mat3> {
        match k {
            "quat" => {
                let v = numbers(s, 4, w)?;
                quat_wxyz(v[0], v[1], v[2], v[3]).ok_or_else(|| format!("{w}: a zero quaternion"))
            }
            "axisangle" => {
                let v = numbers(s, 4, w)?;
                let a = vec3(&v);
                let n = a.norm();
                if n.is_nan() || n <= 1e-12 {
                    return Err(format!("{w}: the axis is zero"));
                }
                Ok(crate::math::axis_angle(&(a / n), self.compiler.angle(v[3])))
            }
            "euler" => {
                let v = numbers(s, 3, w)?;
                Ok(euler(
                    &self.compiler.eulerseq,
                    [self.compiler.angle(v[0]), self.compiler.angle(v[1]), self.compiler.angle(v[2])],
                ))
            }
            "xyaxes" => {
                let v = numbers(s, 6, w)?;
                xyaxes(Vec3::new(v[0], v[1], v[2]), Vec3::new(v[3], v[4], v[5]))
                    .ok_or_else(|| format!("{w}: the axes are zero or parallel"))
            }
            _ => {
                let v = numbers(s, 3, w)?;
                zaxis(vec3(&v)).ok_or_else(|| format!("{w}: the axis is zero"))
            }
        }
    }

    fn add_link(&mut self, name: String, virtual_link: bool, at: &str) -> R<usize> {
        if self.links.len() >= limits::MAX_ROBOT_LINKS {
            return Err(format!("{at}: more than {} bodies, the most allowed", limits::MAX_ROBOT_LINKS));
        }
        if !virtual_link && self.names.insert(name.clone(), self.links.len()).is_some() {
            return Err(format!("{at}: body '{name}' is defined twice"));
        }
        self.links.push(LinkDesc { name, collision: vec![], visual: vec![], virtual_link });
        Ok(self.links.len() - 1)
    }

    /// Reads a body and its subtree; `parent` = (parent link, `parent_from_body`).
    fn body(&mut self, b: Node, parent: Option<usize>, origin: Mat4, childclass: &str, depth: usize) -> R<usize> {
        let at = self.at(b);
        if depth > limits::MAX_ROBOT_LINKS {
            return Err(format!("{at}: bodies nested too deep"));
        }
        let name = match b.attribute("name") {
            Some(n) => n.to_string(),
            None => format!("body{}", self.links.len()),
        };
        let what = format!("{at}: body '{name}'");
        let class = b.attribute("childclass").unwrap_or(childclass).to_string();
        if !self.defaults.has(&class) {
            return Err(format!("{what}: unknown childclass '{class}'"));
        }
        // Joints of this body, in document order.
        let mut joint_nodes = vec![];
        for j in b.children().filter(|n| n.is_element()) {
            match j.tag_name().name() {
                "freejoint" => {
                    return Err(format!(
                        "{}: body '{name}' has a free joint; a hand's joints are hinges and slides",
                        self.at(j)
                    ))
                }
                "joint" => joint_nodes.push(j),
                _ => {}
            }
        }
        let mut link_parent = parent;
        let mut link_origin = origin;
        let n_joints = joint_nodes.len();
        let mut this = None;
        if parent.is_none() && n_joints > 0 {
            // The root body is the wrist, placed by the scene's pose: its joints (a mobile
            // base, a slide to move the hand) are read and checked but are no joints of
            // the hand, and do not count towards the hand's joint limit.
            let mut dropped = vec![];
            for j in &joint_nodes {
                let jd = self.joint(*j, &class)?;
                if let Some(n) = j.attribute("name") {
                    if self.root_joints.insert(n.to_string(), name.clone()).is_some() {
                        return Err(format!("{}: joint '{n}' is defined twice", jd.at));
                    }
                }
                dropped.push(match j.attribute("name") {
                    Some(n) => format!("'{n}'"),
                    None => format!("(unnamed, {})", jd.at),
                });
            }
            self.warnings.push(format!(
                "{what}: joint{} {} of the root body {} not part of the hand (the root is the fixed wrist, placed by pose)",
                if dropped.len() == 1 { "" } else { "s" },
                dropped.join(", "),
                if dropped.len() == 1 { "is" } else { "are" }
            ));
        }
        for (k, j) in joint_nodes.iter().enumerate() {
            let Some(p) = link_parent else { break };
            let jd = self.joint(*j, &class)?;
            if let Some(n) = j.attribute("name") {
                if self.joint_names.insert(n.to_string(), ()).is_some() || self.root_joints.contains_key(n) {
                    return Err(format!("{}: joint '{n}' is defined twice", jd.at));
                }
            }
            self.movable += 1;
            if self.movable > limits::MAX_ROBOT_JOINTS {
                return Err(format!(
                    "{}: joint '{}': more than {} joints, the most allowed",
                    jd.at,
                    jd.name,
                    limits::MAX_ROBOT_JOINTS
                ));
            }
            let child = if k + 1 == n_joints {
                self.add_link(name.clone(), false, &at)?
            } else {
                self.add_link(format!("{name}#{k}"), true, &at)?
            };
            let mut jd = jd;
            jd.parent = p;
            jd.child = child;
            jd.origin = link_origin;
            self.joints.push(jd);
            link_parent = Some(child);
            link_origin = Mat4::identity();
            this = Some(child);
        }
        let this = match this {
            Some(t) => t,
            None => {
                let t = self.add_link(name.clone(), false, &at)?;
                if let Some(p) = parent {
                    self.joints.push(JointDesc {
                        name: format!("{name} (fixed)"),
                        kind: JointKind::Fixed,
                        parent: p,
                        child: t,
                        origin,
                        axis: Vec3::z(),
                        pivot: Vec3::zeros(),
                        q_ref: 0.0,
                        limits: (0.0, 0.0),
                        at: at.clone(),
                    });
                }
                t
            }
        };
        self.contents(b, this, Mat4::identity(), &class, depth)?;
        Ok(this)
    }

    /// Geoms, frames and child bodies of a body (or frame) at `body_from_here`.
    fn contents(&mut self, n: Node, this: usize, here: Mat4, class: &str, depth: usize) -> R<()> {
        for c in n.children().filter(|c| c.is_element()) {
            match c.tag_name().name() {
                "geom" => self.geom(c, this, &here, class)?,
                "body" => {
                    let what = format!("{}: body '{}'", self.at(c), c.attribute("name").unwrap_or("?"));
                    let o = here * self.frame(c, class, &what)?;
                    self.body(c, Some(this), o, class, depth + 1)?;
                }
                "frame" => {
                    let what = format!("{}: frame", self.at(c));
                    let o = here * self.frame(c, class, &what)?;
                    let cc = c.attribute("childclass").unwrap_or(class).to_string();
                    if let Some(j) = c.children().find(|x| x.has_tag_name("joint") || x.has_tag_name("freejoint")) {
                        return Err(format!("{}: a joint inside a <frame> is not supported", self.at(j)));
                    }
                    self.contents(c, this, o, &cc, depth + 1)?;
                }
                _ => {}
            }
        }
        Ok(())
    }

    fn joint(&mut self, j: Node, class: &str) -> R<JointDesc> {
        let at = self.at(j);
        let jname = j.attribute("name").map(|s| s.to_string()).unwrap_or_else(|| format!("joint{}", self.joints.len()));
        let what = format!("{at}: joint '{jname}'");
        let el = Resolved::new(j, class, &self.defaults, &what)?;
        let limited = match el.attr("limited").unwrap_or("auto") {
            "true" => Some(true),
            "false" => Some(false),
            "auto" => None,
            other => return Err(format!("{what}: limited='{other}' (expected true, false or auto)")),
        };
        let kind = match el.attr("type").unwrap_or("hinge") {
            "hinge" => JointKind::Revolute,
            "slide" => JointKind::Prismatic,
            t @ ("ball" | "free") => {
                return Err(format!("{what}: a {t} joint is not supported (a hand's joints are hinges and slides)"))
            }
            other => return Err(format!("{what}: unknown joint type '{other}' (MJCF has hinge, slide, ball, free)")),
        };
        let axis = vec3(&numbers(el.attr("axis").unwrap_or("0 0 1"), 3, &format!("{what} axis"))?);
        let n = axis.norm();
        if n.is_nan() || n <= 1e-12 {
            return Err(format!("{what}: the axis is zero"));
        }
        let pivot = vec3(&numbers(el.attr("pos").unwrap_or("0 0 0"), 3, &format!("{what} pos"))?) * MM_PER_M;
        let unit = |x: Real| if kind == JointKind::Revolute { self.compiler.angle(x) } else { x * MM_PER_M };
        let q_ref = match el.attr("ref") {
            Some(s) => unit(numbers(s, 1, &format!("{what} ref"))?[0]),
            None => 0.0,
        };
        let range = match el.attr("range") {
            Some(s) => {
                let v = numbers(s, 2, &format!("{what} range"))?;
                (v[0], v[1])
            }
            None => (0.0, 0.0),
        };
        // MuJoCo's rules (user_objects.cc, mjCJoint::Compile): "0 0" is no range; `auto`
        // is limited iff lower < upper, and with autolimits off a range must come with
        // `limited`; a limited joint needs lower < upper.
        let has_range = range != (0.0, 0.0);
        let auto = limited.is_none();
        if auto && has_range && !self.compiler.autolimits {
            return Err(format!(
                "{what}: a range without limited, and <compiler autolimits='false'> (MuJoCo refuses it): give limited='true' or 'false', or remove the range"
            ));
        }
        let limited = limited.unwrap_or(range.0 < range.1);
        if limited && range.0 >= range.1 {
            return Err(if has_range {
                format!(
                    "{what}: limited with the range {} {} (the lower end must be below the upper)",
                    range.0, range.1
                )
            } else {
                format!("{what}: limited='true' without a range")
            });
        }
        if auto && !limited && has_range {
            self.warnings.push(format!(
                "{what}: the range {} {} is empty (lower not below upper): the joint is unlimited, as in MuJoCo",
                range.0, range.1
            ));
        }
        let limits = if limited {
            (unit(range.0), unit(range.1))
        } else if kind == JointKind::Revolute {
            (-PI, PI)
        } else {
            (-MM_PER_M, MM_PER_M)
        };
        Ok(JointDesc {
            name: jname,
            kind,
            parent: 0,
            child: 0,
            origin: Mat4::identity(),
            axis: axis / n,
            pivot,
            q_ref,
            limits,
            at,
        })
    }

    fn geom(&mut self, g: Node, this: usize, here: &Mat4, class: &str) -> R<()> {
        let at = self.at(g);
        let what = format!("{at}: geom '{}'", g.attribute("name").unwrap_or("?"));
        let el = Resolved::new(g, class, &self.defaults, &what)?;
        let cls = el.class.clone();
        let ty = el.attr("type").unwrap_or("sphere").to_string();
        let kind = match ty.as_str() {
            "box" => GeomKind::Box,
            "sphere" => GeomKind::Sphere,
            "cylinder" => GeomKind::Cylinder,
            "capsule" => GeomKind::Capsule,
            "ellipsoid" => GeomKind::Ellipsoid,
            "mesh" => GeomKind::Mesh,
            other => {
                self.warnings.push(format!("{what}: a {other} geom is not recorded"));
                return Ok(());
            }
        };
        let size: Vec<Real> = match el.attr("size") {
            Some(s) => s
                .split_whitespace()
                .map(|t| t.parse::<Real>().map_err(|_| format!("{what} size: '{t}' is not a number")))
                .collect::<R<_>>()?,
            None => vec![],
        };
        let sz = |i: usize| size.get(i).copied().unwrap_or(0.0) * MM_PER_M;
        let mut size3 = match kind {
            GeomKind::Box | GeomKind::Ellipsoid => [sz(0), sz(1), sz(2)],
            GeomKind::Sphere => [sz(0), 0.0, 0.0],
            GeomKind::Cylinder | GeomKind::Capsule => [sz(0), sz(1), 0.0],
            GeomKind::Mesh => [0.0; 3],
        };
        let origin;
        if let Some(ft) = el.attr("fromto") {
            // The placement is the segment's; MuJoCo then ignores the orientation
            // attributes (but still refuses two on one element) and refuses a `pos`.
            let w = format!("{what} fromto");
            if !matches!(kind, GeomKind::Capsule | GeomKind::Cylinder | GeomKind::Box | GeomKind::Ellipsoid) {
                return Err(format!("{w}: only a capsule, cylinder, box or ellipsoid takes fromto, not a {ty}"));
            }
            own_orientation(g, &what)?;
            if self.position(g, &cls, &what)? != Vec3::zeros() {
                return Err(format!("{w}: pos and fromto both given (MuJoCo refuses it)"));
            }
            let v = numbers(ft, 6, &w)?;
            let (a, b) = (Vec3::new(v[0], v[1], v[2]) * MM_PER_M, Vec3::new(v[3], v[4], v[5]) * MM_PER_M);
            let half = (b - a).norm() / 2.0;
            // MuJoCo's mjEPS, in metres.
            if half.is_nan() || half < 1e-14 * MM_PER_M {
                return Err(format!("{w}: the two points are the same"));
            }
            // MuJoCo's compiler turns z along `from - to` (mjCGeom::Compile), the reverse
            // of its reference's wording; the shape is the same either way, the frame is
            // MuJoCo's.
            let r = zaxis(a - b).unwrap_or_else(Mat3::identity);
            origin = *here * homogeneous(&r, &((a + b) / 2.0));
            size3 = match kind {
                GeomKind::Box | GeomKind::Ellipsoid => [sz(0), sz(0), half],
                _ => [sz(0), half, 0.0],
            };
        } else {
            origin = *here * self.frame(g, &cls, &what)?;
        }
        let (mut mesh, mut scale) = (None, Vec3::repeat(MM_PER_M));
        if kind == GeomKind::Mesh {
            let m = el.attr("mesh").ok_or_else(|| format!("{what}: a mesh geom without mesh"))?;
            match self.meshes.get(m) {
                Some((p, s)) => {
                    mesh = Some(p.clone());
                    scale = *s;
                }
                None => {
                    self.warnings.push(format!("{what}: mesh '{m}' is not an <asset> mesh; not recorded"));
                    return Ok(());
                }
            }
        }
        let int = |k: &str| el.attr(k).and_then(|s| s.trim().parse::<i64>().ok()).unwrap_or(1);
        let collides = !(int("contype") == 0 && int("conaffinity") == 0);
        let hull = match &mesh {
            Some(p) if collides => self.mesh_files.collision(p, &scale, &what, &mut self.warnings),
            Some(p) => {
                self.mesh_files.visual(p, &what, &mut self.warnings);
                None
            }
            None => None,
        };
        let geom = Geom { kind, origin, size: size3, mesh, scale, hull };
        if collides {
            if let Err(e) = super::check_collision_size(&geom) {
                self.warnings.push(format!("{what}: {e}; the geom is not used for closing"));
                return Ok(());
            }
        }
        let link = &mut self.links[this];
        if collides {
            link.collision.push(geom);
        } else {
            link.visual.push(geom);
        }
        Ok(())
    }

    fn read_equality(&mut self, root: Node) -> R<()> {
        let mut out = vec![];
        for e in root.children().filter(|n| n.has_tag_name("equality")).flat_map(|e| e.children()) {
            if !e.has_tag_name("joint") {
                continue;
            }
            let what = format!("{}: <equality><joint>", self.at(e));
            let el = Resolved::new(e, MAIN, &self.defaults, &what)?;
            if el.attr("active") == Some("false") {
                continue;
            }
            let j1 = el.attr("joint1").ok_or_else(|| format!("{what} without joint1"))?.to_string();
            let j2 = el.attr("joint2").map(|s| s.to_string());
            let c = numbers(el.attr("polycoef").unwrap_or("0 1 0 0 0"), 5, &format!("{what} polycoef"))?;
            if c[2..].iter().any(|&x| x != 0.0) {
                self.warnings.push(format!(
                    "{what}: polycoef '{}' is not linear; the coupling uses its linear term {} (the slope at the reference posture)",
                    el.attr("polycoef").unwrap_or(""),
                    c[1]
                ));
            }
            for j in std::iter::once(&j1).chain(j2.iter()) {
                if let Some(body) = self.root_joints.get(j) {
                    return Err(format!(
                        "{what}: joint '{j}' is on the root body '{body}', which the hand model treats as the fixed wrist (its joints are not part of the hand)"
                    ));
                }
                if !self.joint_names.contains_key(j) {
                    // Sorted, so a tie gives the same hint every run.
                    let mut names: Vec<&str> = self.joint_names.keys().map(|s| s.as_str()).collect();
                    names.sort_unstable();
                    let hint = super::nearest(j, names.into_iter())
                        .map(|s| format!(" (did you mean '{s}'?)"))
                        .unwrap_or_default();
                    return Err(format!("{what}: '{j}' is not a joint of the hand{hint}"));
                }
            }
            out.push(Coupling {
                joint: j1,
                other: j2.clone(),
                multiplier: if j2.is_some() { c[1] } else { 0.0 },
                offset: c[0],
            });
        }
        self.couplings = Some(out);
        Ok(())
    }
}

/// Euler angles (rad) in MuJoCo's `eulerseq` convention: for each of the three axes in
/// turn, a lowercase letter turns about the rotated (moving) axis, `R = R Rk(a)`, an
/// uppercase one about the fixed axis, `R = Rk(a) R`.
pub fn euler(seq: &[u8; 3], a: [Real; 3]) -> Mat3 {
    let mut r = Mat3::identity();
    for (c, &x) in seq.iter().zip(&a) {
        let rk = match c.to_ascii_lowercase() {
            b'x' => rot_x(x),
            b'y' => rot_y(x),
            _ => rot_z(x),
        };
        r = if c.is_ascii_lowercase() { r * rk } else { rk * r };
    }
    r
}

/// MJCF `xyaxes`: x normalised, y made orthogonal to x and normalised, z = x × y.
pub fn xyaxes(x: Vec3, y: Vec3) -> Option<Mat3> {
    let nx = x.norm();
    if nx.is_nan() || nx <= 1e-12 {
        return None;
    }
    let x = x / nx;
    let y = y - x * x.dot(&y);
    let ny = y.norm();
    if ny.is_nan() || ny <= 1e-12 {
        return None;
    }
    let y = y / ny;
    Some(Mat3::from_columns(&[x, y, x.cross(&y)]))
}

/// MJCF `zaxis`: the smallest rotation taking `(0, 0, 1)` to the given direction.
pub fn zaxis(z: Vec3) -> Option<Mat3> {
    let n = z.norm();
    if n.is_nan() || n <= 1e-12 {
        return None;
    }
    let z = z / n;
    let e = Vec3::z();
    let c = e.cross(&z);
    let s = c.norm();
    let d = e.dot(&z);
    if s < 1e-12 {
        // Parallel: identity, or a half turn about x for -z (as MuJoCo).
        return Some(if d > 0.0 { Mat3::identity() } else { rot_x(PI) });
    }
    Some(crate::math::axis_angle(&(c / s), s.atan2(d)))
}
