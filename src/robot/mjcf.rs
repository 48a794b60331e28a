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
//!
//! **Layout**: this module reads the bodies (their frames, links and the joints each
//! carries) into a [`Description`]; `compiler` holds the `<compiler>` settings and the
//! orientation attributes, `defaults` the default classes, `include` the `<include>`
//! splicing, `joints` the joints and `<equality>` couplings, `geoms` the assets and geoms.

mod compiler;
mod defaults;
mod geoms;
pub mod include;
mod joints;

pub use compiler::{euler, xyaxes, zaxis, Compiler};
pub use defaults::Defaults;

use super::{numbers, vec3, Coupling, Description, ImportOptions, JointDesc, JointKind, LinkDesc, MM_PER_M};
use crate::limits;
use crate::math::{homogeneous, Mat3, Mat4, Vec3};
use defaults::{own_orientation, Resolved, MAIN};
use roxmltree::{Document, Node};
use std::collections::HashMap;

type R<T> = std::result::Result<T, String>;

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
    /// Every `name` of a `<joint>` element in the document (unnamed joints' generated
    /// names avoid them).
    written_joint_names: std::collections::HashSet<String>,
    /// The same for `<body>` elements.
    written_body_names: std::collections::HashSet<String>,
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
    let compiler = Compiler::read(root, &|n| spliced.position(n.range().start))?;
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
        written_joint_names: doc
            .descendants()
            .filter(|n| n.has_tag_name("joint"))
            .filter_map(|n| n.attribute("name").map(str::to_string))
            .collect(),
        written_body_names: doc
            .descendants()
            .filter(|n| n.has_tag_name("body"))
            .filter_map(|n| n.attribute("name").map(str::to_string))
            .collect(),
        root_joints: HashMap::new(),
        movable: 0,
        couplings: None,
        warnings: vec![],
        mesh_files: super::files::MeshFiles::new(opts.files),
    };
    r.read_assets(root)?;
    // The bodies under <worldbody>, directly or inside its <frame>s (whose placements
    // they compose), in document order, each with its placement and class.
    let mut bodies: Vec<(Node, Mat4, String)> = vec![];
    for w in root.children().filter(|n| n.has_tag_name("worldbody")) {
        r.world_bodies(w, Mat4::identity(), MAIN, &mut bodies)?;
    }
    let Some((first, frames, class)) = bodies.first().cloned() else {
        return Err(format!("{file}: no <body> under <worldbody>"));
    };
    for (extra, _, _) in &bodies[1..] {
        r.warnings.push(format!(
            "{}: body '{}' under <worldbody> is not part of the hand (the hand is the first body, '{}')",
            position(&doc, *extra, file),
            extra.attribute("name").unwrap_or("?"),
            first.attribute("name").unwrap_or("?")
        ));
    }
    let what = format!("{}: body '{}'", position(&doc, first, file), first.attribute("name").unwrap_or("?"));
    let placement = frames * r.frame(first, &class, &what)?;
    let childclass = first.attribute("childclass").unwrap_or(&class).to_string();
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

    /// A body's (geom's, frame's) placement `parent_from_self`: `pos` (mm) and its
    /// orientation attribute. Only geoms take them from a default class (MuJoCo has no
    /// body or frame defaults); the element's own orientation, whichever attribute it
    /// uses, replaces the class's.
    fn frame(&self, n: Node, class_of: &str, what: &str) -> R<Mat4> {
        let pos = self.position(n, class_of, what)?;
        let r = match own_orientation(n, what)? {
            Some((k, v)) => self.compiler.orientation(k, v, &format!("{what} {k}"))?,
            None => match self.defaults.orientation("geom", class_of).filter(|_| n.has_tag_name("geom")) {
                Some((c, k, v)) => self.compiler.orientation(k, v, &format!("{what} {k} (of default class '{c}')"))?,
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
            // `body<k>` (its index), made unique against every body name the document
            // writes, as an unnamed joint's.
            None => unused_name(format!("body{}", self.links.len()), |n| {
                self.written_body_names.contains(n) || self.names.contains_key(n)
            }),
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
                // The root body's (a floating base's) is dropped with its other joints.
                "freejoint" if parent.is_none() => joint_nodes.push(j),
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
            // A free or ball joint there (a floating base) is dropped alike, unread.
            let mut dropped = vec![];
            for j in &joint_nodes {
                let jat = self.at(*j);
                let free = j.has_tag_name("freejoint")
                    || matches!(
                        Resolved::new(*j, &class, &self.defaults, &format!("{jat}: joint"))?.attr("type"),
                        Some("free" | "ball")
                    );
                if !free {
                    self.joint(*j, &class)?;
                }
                if let Some(n) = j.attribute("name") {
                    if self.root_joints.insert(n.to_string(), name.clone()).is_some() {
                        return Err(format!("{jat}: joint '{n}' is defined twice"));
                    }
                }
                dropped.push(match j.attribute("name") {
                    Some(n) => format!("'{n}'"),
                    None => format!("(unnamed, {jat})"),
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
            if self.movable > limits::MAX_DESCRIPTION_JOINTS {
                return Err(format!(
                    "{}: joint '{}': more than {} joints, the most allowed in a description",
                    jd.at,
                    jd.name,
                    limits::MAX_DESCRIPTION_JOINTS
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

    /// The bodies among `n`'s children (`n` being <worldbody> or a <frame> in it), with
    /// their frames' placement `world_from_here` composed and the class in force, in
    /// document order.
    fn world_bodies<'n>(
        &self,
        n: Node<'n, 'n>,
        here: Mat4,
        class: &str,
        out: &mut Vec<(Node<'n, 'n>, Mat4, String)>,
    ) -> R<()> {
        for c in n.children().filter(|c| c.is_element()) {
            match c.tag_name().name() {
                "body" => out.push((c, here, class.to_string())),
                "frame" => {
                    let what = format!("{}: frame", self.at(c));
                    let o = here * self.frame(c, class, &what)?;
                    self.world_bodies(c, o, c.attribute("childclass").unwrap_or(class), out)?;
                }
                "replicate" => return Err(replicate_refused(&self.at(c))),
                "attach" => return Err(attach_refused(&self.at(c))),
                _ => {}
            }
        }
        Ok(())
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
                    // A frame is no body: the document's nesting limit bounds frames.
                    self.contents(c, this, o, &cc, depth)?;
                }
                "replicate" => return Err(replicate_refused(&self.at(c))),
                "attach" => return Err(attach_refused(&self.at(c))),
                _ => {}
            }
        }
        Ok(())
    }
}

/// `base` with `_` appended until `taken` refuses it: a generated name that no written
/// name of the document can be mistaken for.
fn unused_name(mut base: String, taken: impl Fn(&str) -> bool) -> String {
    while taken(&base) {
        base.push('_');
    }
    base
}

/// The error for MuJoCo's `<attach>` (a body of another model, `<asset><model>`, grafted
/// in), which this reader does not compose.
fn attach_refused(at: &str) -> String {
    format!("{at}: <attach> is not supported: write the attached model's bodies out (saving the compiled model from MuJoCo gives the composed file)")
}

/// The error for MuJoCo's `<replicate>` (copies of a subtree at rotated or shifted
/// placements, with suffixed names), which this reader does not expand.
fn replicate_refused(at: &str) -> String {
    format!("{at}: <replicate> is not supported: write its copies out (MuJoCo's compiler expands them; saving the compiled model from MuJoCo gives the expanded file)")
}
