//! URDF reader (the ROS format, <http://wiki.ros.org/urdf/XML>): `<link>` with its
//! `<visual>`/`<collision>` geometry, `<joint>` with `<origin xyz rpy>` (rpy = fixed-axis
//! roll, pitch, yaw: `R = Rz(yaw) Ry(pitch) Rx(roll)`), `<axis xyz>` (joint frame,
//! normalised, default `1 0 0`), `<limit lower upper>`, `<mimic joint multiplier offset>`;
//! mesh `filename`s relative to the description, `file://` and `package://` (looked for
//! as ROS would find the package, from the description's path: [`super::files::package_dirs`]).
//! Lengths are metres in the file and millimetres here.

use super::{
    numbers, position, rpy, vec3, Coupling, Description, Geom, GeomKind, ImportOptions, JointDesc, JointKind, LinkDesc,
    MM_PER_M,
};
use crate::limits;
use crate::math::{homogeneous, Mat4, Real, Vec3};
use roxmltree::{Document, Node};
use std::collections::HashMap;
use std::f64::consts::PI;

type R<T> = std::result::Result<T, String>;

/// Reads a URDF document into a description (lengths in mm).
pub fn read(text: &str, opts: &ImportOptions) -> R<Description> {
    let file = opts.file;
    let doc = super::parse_xml(text, file)?;
    let robot = doc.root_element();
    if robot.tag_name().name() != "robot" {
        return Err(format!(
            "{}: the root element is <{}>, a URDF's is <robot>",
            position(&doc, robot, file),
            robot.tag_name().name()
        ));
    }
    let name = robot.attribute("name").unwrap_or("robot").to_string();
    let mut warnings = vec![];
    let mut meshes = super::files::MeshFiles::new(opts.files);
    let mut packages = Packages { files: opts.files, base_dir: opts.base_dir, dirs: HashMap::new() };
    let mut links = vec![];
    let mut index: HashMap<String, usize> = HashMap::new();
    for l in robot.children().filter(|n| n.has_tag_name("link")) {
        let at = position(&doc, l, file);
        let lname = l.attribute("name").ok_or_else(|| format!("{at}: a <link> without a name"))?;
        if index.insert(lname.to_string(), links.len()).is_some() {
            return Err(format!("{at}: link '{lname}' is defined twice"));
        }
        if links.len() >= limits::MAX_ROBOT_LINKS {
            return Err(format!("{at}: more than {} links, the most allowed", limits::MAX_ROBOT_LINKS));
        }
        let mut collision = vec![];
        let mut visual = vec![];
        for g in l.children().filter(|n| n.has_tag_name("collision") || n.has_tag_name("visual")) {
            let gat = position(&doc, g, file);
            let what = format!("{gat}: link '{lname}' <{}>", g.tag_name().name());
            let collides = g.has_tag_name("collision");
            let files = (&mut meshes, &mut packages);
            if let Some(geom) = read_geometry(&doc, g, &what, opts, collides, files, &mut warnings)? {
                if collides {
                    if let Err(e) = super::check_collision_size(&geom) {
                        warnings.push(format!("{what}: {e}; the geometry is not used for closing"));
                        continue;
                    }
                    collision.push(geom);
                } else {
                    visual.push(geom);
                }
            }
        }
        links.push(LinkDesc { name: lname.to_string(), collision, visual, virtual_link: false });
    }
    if links.is_empty() {
        return Err(format!("{file}: the robot has no <link>"));
    }
    let mut joints = vec![];
    let mut couplings = vec![];
    let mut names: HashMap<String, ()> = HashMap::new();
    let mut movable = 0;
    for j in robot.children().filter(|n| n.has_tag_name("joint")) {
        let at = position(&doc, j, file);
        let jname = j.attribute("name").ok_or_else(|| format!("{at}: a <joint> without a name"))?;
        let what = format!("{at}: joint '{jname}'");
        if names.insert(jname.to_string(), ()).is_some() {
            return Err(format!("{what} is defined twice"));
        }
        let ty = j.attribute("type").ok_or_else(|| format!("{what} has no type"))?;
        let kind = match ty {
            "revolute" | "continuous" => JointKind::Revolute,
            "prismatic" => JointKind::Prismatic,
            "fixed" => JointKind::Fixed,
            "floating" | "planar" => {
                return Err(format!(
                    "{what}: a {ty} joint is not supported (a hand's joints are revolute, continuous, prismatic or fixed)"
                ))
            }
            other => {
                return Err(format!(
                    "{what}: unknown joint type '{other}' (URDF has revolute, continuous, prismatic, fixed, floating, planar)"
                ))
            }
        };
        let link_of = |tag: &str| -> R<usize> {
            let n = child(j, tag).ok_or_else(|| format!("{what} has no <{tag}>"))?;
            let l = n.attribute("link").ok_or_else(|| format!("{what}: <{tag}> has no link attribute"))?;
            index.get(l).copied().ok_or_else(|| {
                let hint = super::nearest(l, index.keys().map(|s| s.as_str()))
                    .map(|s| format!(" (did you mean '{s}'?)"))
                    .unwrap_or_default();
                format!("{what}: its {tag} link '{l}' is not a <link> of the robot{hint}")
            })
        };
        let parent = link_of("parent")?;
        let child_link = link_of("child")?;
        let origin = read_origin(child(j, "origin"), &what)?;
        let mut axis = Vec3::x();
        if kind != JointKind::Fixed {
            movable += 1;
            if movable > limits::MAX_DESCRIPTION_JOINTS {
                return Err(format!(
                    "{what}: more than {} movable joints, the most allowed in a description",
                    limits::MAX_DESCRIPTION_JOINTS
                ));
            }
            if let Some(a) = child(j, "axis") {
                let v = vec3(&numbers(a.attribute("xyz").unwrap_or("1 0 0"), 3, &format!("{what} <axis xyz>"))?);
                let n = v.norm();
                if n.is_nan() || n <= 1e-12 {
                    return Err(format!("{what}: the axis is zero"));
                }
                axis = v / n;
            }
        }
        let unit = if kind == JointKind::Prismatic { MM_PER_M } else { 1.0 };
        let limits = match (ty, child(j, "limit")) {
            ("continuous", _) | ("fixed", _) => (-PI, PI),
            (_, Some(l)) => {
                let get = |k: &str| -> R<Real> {
                    match l.attribute(k) {
                        None => Ok(0.0),
                        Some(s) => Ok(numbers(s, 1, &format!("{what} <limit {k}>"))?[0] * unit),
                    }
                };
                (get("lower")?, get("upper")?)
            }
            (_, None) => {
                warnings.push(format!("{what}: a {ty} joint without <limit>; its limits are taken as [-pi, pi]"));
                (-PI * unit, PI * unit)
            }
        };
        if let Some(m) = child(j, "mimic") {
            let other = m.attribute("joint").ok_or_else(|| format!("{what}: <mimic> names no joint"))?;
            let mult = match m.attribute("multiplier") {
                Some(s) => numbers(s, 1, &format!("{what} <mimic multiplier>"))?[0],
                None => 1.0,
            };
            let off = match m.attribute("offset") {
                Some(s) => numbers(s, 1, &format!("{what} <mimic offset>"))?[0],
                None => 0.0,
            };
            couplings.push(Coupling {
                joint: jname.to_string(),
                other: Some(other.to_string()),
                multiplier: mult,
                offset: off,
            });
        }
        joints.push(JointDesc {
            name: jname.to_string(),
            kind,
            parent,
            child: child_link,
            origin,
            axis,
            pivot: Vec3::zeros(),
            q_ref: 0.0,
            limits,
            at,
        });
    }
    // The root: the link that is no joint's child (the first such, in document order).
    let mut is_child = vec![false; links.len()];
    for j in &joints {
        is_child[j.child] = true;
    }
    let roots: Vec<usize> = (0..links.len()).filter(|&i| !is_child[i]).collect();
    let root = match roots.as_slice() {
        [] => return Err(format!("{file}: every link is some joint's child: the joints form a cycle")),
        [r] => *r,
        [r, rest @ ..] => {
            if opts.root.is_none() {
                warnings.push(format!(
                    "{file}: links {} are no joint's child; the hand hangs from the first, '{}'",
                    roots.iter().map(|&i| format!("'{}'", links[i].name)).collect::<Vec<_>>().join(", "),
                    links[*r].name
                ));
            }
            let _ = rest;
            *r
        }
    };
    Ok(Description { name, links, joints, couplings, placement: Mat4::identity(), root, warnings })
}

fn child<'a, 'i>(n: Node<'a, 'i>, tag: &str) -> Option<Node<'a, 'i>> {
    n.children().find(|c| c.has_tag_name(tag))
}

/// `<origin xyz rpy>` (both optional, default zero) as `parent_from_joint`, in mm.
fn read_origin(o: Option<Node>, what: &str) -> R<Mat4> {
    let Some(o) = o else { return Ok(Mat4::identity()) };
    let xyz = match o.attribute("xyz") {
        Some(s) => vec3(&numbers(s, 3, &format!("{what} <origin xyz>"))?) * MM_PER_M,
        None => Vec3::zeros(),
    };
    let r = match o.attribute("rpy") {
        Some(s) => {
            let v = numbers(s, 3, &format!("{what} <origin rpy>"))?;
            rpy(v[0], v[1], v[2])
        }
        None => crate::math::Mat3::identity(),
    };
    Ok(homogeneous(&r, &xyz))
}

fn read_geometry(
    doc: &Document,
    g: Node,
    what: &str,
    opts: &ImportOptions,
    collides: bool,
    (meshes, packages): (&mut super::files::MeshFiles, &mut Packages),
    warnings: &mut Vec<String>,
) -> R<Option<Geom>> {
    let origin = read_origin(child(g, "origin"), what)?;
    let Some(geo) = child(g, "geometry") else {
        warnings.push(format!("{what} has no <geometry>; ignored"));
        return Ok(None);
    };
    let Some(shape) = geo.children().find(|c| c.is_element()) else {
        warnings.push(format!("{what}: an empty <geometry>; ignored"));
        return Ok(None);
    };
    let num = |k: &str| -> R<Real> {
        let s = shape.attribute(k).ok_or_else(|| format!("{what}: <{}> has no {k}", shape.tag_name().name()))?;
        Ok(numbers(s, 1, &format!("{what} <{} {k}>", shape.tag_name().name()))?[0])
    };
    let mm = MM_PER_M;
    let geom = |kind, size| Geom { kind, origin, size, mesh: None, scale: Vec3::repeat(mm), hull: None };
    Ok(Some(match shape.tag_name().name() {
        "box" => {
            let s = numbers(shape.attribute("size").unwrap_or(""), 3, &format!("{what} <box size>"))?;
            geom(GeomKind::Box, [s[0] * mm / 2.0, s[1] * mm / 2.0, s[2] * mm / 2.0])
        }
        "cylinder" => geom(GeomKind::Cylinder, [num("radius")? * mm, num("length")? * mm / 2.0, 0.0]),
        "capsule" => geom(GeomKind::Capsule, [num("radius")? * mm, num("length")? * mm / 2.0, 0.0]),
        "sphere" => geom(GeomKind::Sphere, [num("radius")? * mm, 0.0, 0.0]),
        "mesh" => {
            let f = shape.attribute("filename").ok_or_else(|| format!("{what}: <mesh> has no filename"))?;
            let scale = match shape.attribute("scale") {
                Some(s) => vec3(&numbers(s, 3, &format!("{what} <mesh scale>"))?) * mm,
                None => Vec3::repeat(mm),
            };
            let path = packages.resolve(f);
            let hull = if collides {
                meshes.collision(&path, &scale, what, warnings)
            } else {
                meshes.visual(&path, what, warnings);
                None
            };
            Geom { kind: GeomKind::Mesh, origin, size: [0.0; 3], mesh: Some(path), scale, hull }
        }
        other => {
            warnings.push(format!("{}: unknown geometry <{other}>; ignored", position(doc, shape, opts.file)));
            return Ok(None);
        }
    }))
}

/// The `package://` lookups of one import: each package's candidate directories
/// ([`super::files::package_dirs`]) found once.
struct Packages<'a> {
    files: Option<&'a dyn super::files::FileSource>,
    base_dir: &'a str,
    dirs: HashMap<String, Vec<String>>,
}

impl Packages<'_> {
    /// A URDF mesh file name as a path: `package://pkg/rest` is `rest` in the first of
    /// `pkg`'s candidate directories where that file is (without a file lookup, or when it
    /// is in none of them, the first candidate: the messages name it, and a lookup by
    /// name such as the page's still finds it); `file:///abs` is `/abs`; any other name is
    /// relative to the description's directory.
    fn resolve(&mut self, name: &str) -> String {
        let Some(p) = name.strip_prefix("package://") else { return resolve_mesh(name, self.base_dir) };
        let Some((pkg, rest)) = p.split_once('/') else { return resolve_mesh(name, self.base_dir) };
        let rest = rest.trim_start_matches('/');
        let (files, base_dir) = (self.files, self.base_dir);
        let dirs = self.dirs.entry(pkg.to_string()).or_insert_with(|| super::files::package_dirs(files, base_dir, pkg));
        let paths: Vec<String> = dirs.iter().map(|d| super::files::join(d, rest)).collect();
        match files.and_then(|f| paths.iter().find(|p| f.exists_at(p))) {
            Some(p) => p.clone(),
            None => paths.first().cloned().unwrap_or_else(|| super::files::join(base_dir, rest)),
        }
    }
}

/// A mesh file name against the description's directory (MJCF; a URDF's go through
/// [`Packages::resolve`]); `package://pkg/rest` is `rest` there, `file://` an absolute path.
pub(crate) fn resolve_mesh(name: &str, base_dir: &str) -> String {
    let rel = if let Some(p) = name.strip_prefix("package://") {
        p.split_once('/').map(|(_, rest)| rest).unwrap_or(p)
    } else if let Some(p) = name.strip_prefix("file://") {
        return p.to_string();
    } else {
        name
    };
    super::files::join(base_dir, rel)
}
