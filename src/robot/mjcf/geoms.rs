//! An MJCF's `<asset>` meshes and its geoms: shapes and sizes (lengths in mm), `fromto`
//! segments, mesh references, and whether a geom collides (`contype`/`conaffinity`) or is
//! only drawn.

use super::compiler::zaxis;
use super::defaults::{own_orientation, Resolved, MAIN};
use super::{Reader, R};
use crate::math::{homogeneous, Mat3, Mat4, Real, Vec3};
use crate::robot::{numbers, vec3, Geom, GeomKind, MM_PER_M};
use roxmltree::Node;

impl Reader<'_> {
    pub(super) fn read_assets(&mut self, root: Node) -> R<()> {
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
            let path = crate::robot::urdf::resolve_mesh(&rel, self.opts.base_dir);
            self.meshes.insert(name, (path, scale));
        }
        Ok(())
    }

    pub(super) fn geom(&mut self, g: Node, this: usize, here: &Mat4, class: &str) -> R<()> {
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
            if let Err(e) = crate::robot::check_collision_size(&geom) {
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
}
