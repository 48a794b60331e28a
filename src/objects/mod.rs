//! Solid objects (sphere, cube, cylinder, as `SGsphere`, `SGcube`, `SGcylinder`): their
//! dimensions, signed distance, inward surface normals and surface meshes for drawing.
//!
//! `size` in the scene: sphere radius; cube side (or `[a, b, c]` along the object's x, y,
//! z); cylinder `[radius, height]` (a single number `r` means radius `r`, height `2r`).
//! The cylinder axis is the object's z axis. Normals point *into* the object, as in SynGrasp.

mod placement;

use crate::math::{Mat3, Real, Vec3};
use crate::scene::{Shape, Solid};

pub use placement::{default_placement, default_size, Placement, AXES_AGREE};

impl Solid {
    /// Half extents along the object axes: sphere `(r, r, r)`, cube `(a/2, b/2, c/2)`,
    /// cylinder `(r, r, h/2)`.
    pub fn half_extents(&self) -> Vec3 {
        match self.shape {
            Shape::Sphere => Vec3::repeat(self.size[0]),
            Shape::Cube => {
                if self.size.len() == 3 {
                    Vec3::new(self.size[0], self.size[1], self.size[2]) / 2.0
                } else {
                    Vec3::repeat(self.size[0] / 2.0)
                }
            }
            Shape::Cylinder => {
                let r = self.size[0];
                let h = if self.size.len() == 2 { self.size[1] } else { 2.0 * r };
                Vec3::new(r, r, h / 2.0)
            }
            Shape::Mesh => self.mesh_geometry().map_or(Vec3::zeros(), |g| g.half_extents() * self.mesh_scale()),
        }
    }

    /// The geometry of a mesh object, once read (`None` for the other shapes).
    pub fn mesh_geometry(&self) -> Option<&crate::mesh::MeshGeometry> {
        self.mesh.as_ref().and_then(|m| m.geometry())
    }

    /// The scale of a mesh object (its `size[0]`; 1 when missing).
    pub fn mesh_scale(&self) -> Real {
        self.size.first().copied().unwrap_or(1.0)
    }

    /// A world point in a mesh object's file frame and units.
    fn to_mesh(&self, p: &Vec3) -> Vec3 {
        self.to_local(p) / self.mesh_scale()
    }

    /// A length scale of the object (radius of its bounding sphere), used as the default
    /// torque scale of wrench-space quality.
    pub fn radius(&self) -> Real {
        if self.shape == Shape::Mesh {
            return self.mesh_geometry().map_or(0.0, |g| g.radius() * self.mesh_scale());
        }
        self.half_extents().norm().min(match self.shape {
            Shape::Sphere => self.size[0],
            _ => Real::INFINITY,
        })
    }

    /// A point from the world frame into the object frame.
    pub fn to_local(&self, p: &Vec3) -> Vec3 {
        self.rotation.transpose() * (p - self.center)
    }

    /// Signed distance of a world point to the surface (negative inside).
    pub fn signed_distance(&self, p: &Vec3) -> Real {
        if self.shape == Shape::Mesh {
            return self
                .mesh_geometry()
                .map_or(Real::INFINITY, |g| g.signed_distance(&self.to_mesh(p)) * self.mesh_scale());
        }
        let l = self.to_local(p);
        let e = self.half_extents();
        match self.shape {
            Shape::Sphere => l.norm() - e.x,
            Shape::Cube => {
                let d = l.abs() - e;
                let outside = Vec3::new(d.x.max(0.0), d.y.max(0.0), d.z.max(0.0)).norm();
                outside + d.x.max(d.y).max(d.z).min(0.0)
            }
            Shape::Cylinder => {
                let dr = (l.x * l.x + l.y * l.y).sqrt() - e.x;
                let dz = l.z.abs() - e.z;
                let outside = (dr.max(0.0).powi(2) + dz.max(0.0).powi(2)).sqrt();
                outside + dr.max(dz).min(0.0)
            }
            Shape::Mesh => Real::INFINITY,
        }
    }

    /// The unit inward normal of the surface feature nearest to the world point `p`:
    /// sphere and cylinder side radial, cube the face whose plane is nearest (as
    /// `SGfaceDetector`), cylinder caps axial; a mesh the inward normal of its nearest
    /// triangle (of the offset surface through `p` when `p` is off the surface, see
    /// [`crate::mesh::MeshGeometry::inward_normal`]).
    pub fn inward_normal(&self, p: &Vec3) -> Vec3 {
        inward_normal(self, p)
    }
}

/// See [`Solid::inward_normal`].
pub fn inward_normal(s: &Solid, p: &Vec3) -> Vec3 {
    if s.shape == Shape::Mesh {
        return s.rotation * s.mesh_geometry().map_or(Vec3::z(), |g| g.inward_normal(&s.to_mesh(p)));
    }
    let l = s.to_local(p);
    let e = s.half_extents();
    let local = match s.shape {
        Shape::Sphere => {
            if l.norm() < 1e-12 {
                Vec3::z()
            } else {
                -l.normalize()
            }
        }
        Shape::Cube => {
            // Distance to each face plane (outside positive); the nearest face wins.
            let mut best = 0;
            let mut best_d = Real::INFINITY;
            for k in 0..3 {
                let d = (l[k].abs() - e[k]).abs();
                if d < best_d {
                    best_d = d;
                    best = k;
                }
            }
            let mut n = Vec3::zeros();
            n[best] = if l[best] >= 0.0 { -1.0 } else { 1.0 };
            n
        }
        Shape::Cylinder => {
            let rho = (l.x * l.x + l.y * l.y).sqrt();
            let d_side = (rho - e.x).abs();
            let d_cap = (l.z.abs() - e.z).abs();
            if d_cap < d_side || rho < 1e-12 {
                Vec3::new(0.0, 0.0, if l.z >= 0.0 { -1.0 } else { 1.0 })
            } else {
                Vec3::new(-l.x / rho, -l.y / rho, 0.0)
            }
        }
        Shape::Mesh => Vec3::z(),
    };
    s.rotation * local
}

/// True when the nearest surface feature of `p` is not unique enough to give a normal:
/// `p` at a sphere's centre or on a cylinder's axis (away from its caps), to `1e-9` of
/// the object's size.
pub fn normal_is_ambiguous(s: &Solid, p: &Vec3) -> bool {
    let l = s.to_local(p);
    let e = s.half_extents();
    let tol = 1e-9 * e.max();
    match s.shape {
        Shape::Sphere => l.norm() <= tol,
        Shape::Cylinder => (l.x * l.x + l.y * l.y).sqrt() <= tol && e.z - l.z.abs() > e.x,
        Shape::Cube | Shape::Mesh => false,
    }
}

/// Where the ray `origin + s dir` (`s >= 0`, world frame) first meets the surface of the
/// solid (any shape, a mesh included): `(s in units of |dir|, point)`; `None` when it
/// misses or starts inside. For picking the object, or telling whether the object hides a
/// link behind it ([`crate::viz::pick_link`]'s `depth` is in the same units for a unit `dir`).
pub fn ray_hit(s: &Solid, origin: &Vec3, dir: &Vec3) -> Option<(Real, Vec3)> {
    let n = dir.norm();
    if !(n.is_finite() && n > 0.0) {
        return None;
    }
    let reach = (origin - s.center).norm() + 2.0 * s.radius() + 1.0;
    let end = origin + dir * (reach / n);
    let h = crate::synthesis::contact::segment_hit(origin, &end, s, 0.0)?;
    if h.starts_inside {
        return None;
    }
    let t = h.alpha * reach / n;
    Some((t, origin + dir * t))
}

/// A triangle mesh (world frame) for drawing: positions and triangle indices.
#[derive(Debug, Clone, Default)]
pub struct Mesh {
    pub positions: Vec<Vec3>,
    pub normals: Vec<Vec3>,
    pub triangles: Vec<[u32; 3]>,
}

/// Surface mesh of a solid with `res` subdivisions around.
pub fn surface_mesh(s: &Solid, res: usize) -> Mesh {
    let res = res.clamp(4, 128);
    let e = s.half_extents();
    let mut m = Mesh::default();
    let r: Mat3 = s.rotation;
    let push = |m: &mut Mesh, p: Vec3, n: Vec3| {
        m.positions.push(s.center + r * p);
        m.normals.push(r * n);
    };
    match s.shape {
        Shape::Mesh => {
            // Flat shading: three vertices of its own per triangle, with the face's normal.
            if let Some(g) = s.mesh_geometry() {
                let sc = s.mesh_scale();
                let v: Vec<Vec3> = g.vertices().collect();
                for (i, t) in g.triangles().iter().enumerate() {
                    let n = g.face_normal(i as u32);
                    let base = m.positions.len() as u32;
                    for &k in t {
                        push(&mut m, v[k as usize] * sc, n);
                    }
                    m.triangles.push([base, base + 1, base + 2]);
                }
            }
        }
        Shape::Sphere => {
            for i in 0..=res {
                let th = std::f64::consts::PI * i as Real / res as Real;
                for j in 0..=res {
                    let ph = 2.0 * std::f64::consts::PI * j as Real / res as Real;
                    let n = Vec3::new(th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos());
                    push(&mut m, n * e.x, n);
                }
            }
            let w = (res + 1) as u32;
            for i in 0..res as u32 {
                for j in 0..res as u32 {
                    let a = i * w + j;
                    m.triangles.push([a, a + w, a + 1]);
                    m.triangles.push([a + 1, a + w, a + w + 1]);
                }
            }
        }
        Shape::Cube => {
            for k in 0..3 {
                for sign in [-1.0, 1.0] {
                    let mut n = Vec3::zeros();
                    n[k] = sign;
                    let (u, v) = ((k + 1) % 3, (k + 2) % 3);
                    let base = m.positions.len() as u32;
                    for (a, b) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                        let mut p = Vec3::zeros();
                        p[k] = sign * e[k];
                        p[u] = a * e[u];
                        p[v] = b * e[v];
                        push(&mut m, p, n);
                    }
                    if sign > 0.0 {
                        m.triangles.push([base, base + 1, base + 2]);
                        m.triangles.push([base, base + 2, base + 3]);
                    } else {
                        m.triangles.push([base, base + 2, base + 1]);
                        m.triangles.push([base, base + 3, base + 2]);
                    }
                }
            }
        }
        Shape::Cylinder => {
            for j in 0..=res {
                let ph = 2.0 * std::f64::consts::PI * j as Real / res as Real;
                let n = Vec3::new(ph.cos(), ph.sin(), 0.0);
                push(&mut m, Vec3::new(n.x * e.x, n.y * e.y, -e.z), n);
                push(&mut m, Vec3::new(n.x * e.x, n.y * e.y, e.z), n);
            }
            for j in 0..res as u32 {
                let a = 2 * j;
                m.triangles.push([a, a + 2, a + 1]);
                m.triangles.push([a + 1, a + 2, a + 3]);
            }
            for (z, nz) in [(-e.z, -1.0), (e.z, 1.0)] {
                let c = m.positions.len() as u32;
                push(&mut m, Vec3::new(0.0, 0.0, z), Vec3::new(0.0, 0.0, nz));
                for j in 0..=res {
                    let ph = 2.0 * std::f64::consts::PI * j as Real / res as Real;
                    push(&mut m, Vec3::new(ph.cos() * e.x, ph.sin() * e.y, z), Vec3::new(0.0, 0.0, nz));
                }
                for j in 0..res as u32 {
                    if nz > 0.0 {
                        m.triangles.push([c, c + 1 + j, c + 2 + j]);
                    } else {
                        m.triangles.push([c, c + 2 + j, c + 1 + j]);
                    }
                }
            }
        }
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube() -> Solid {
        Solid {
            shape: Shape::Cube,
            center: Vec3::new(1.0, 2.0, 3.0),
            size: vec![50.0],
            rotation: Mat3::identity(),
            mesh: None,
        }
    }

    #[test]
    fn cube_normals_point_inward() {
        let c = cube();
        let p = Vec3::new(1.0 + 26.5, 2.0 + 3.0, 3.0 - 4.0);
        assert_eq!(c.inward_normal(&p), Vec3::new(-1.0, 0.0, 0.0));
        assert!((c.signed_distance(&p) - 1.5).abs() < 1e-12);
    }

    #[test]
    fn sphere_distance() {
        let s = Solid {
            shape: Shape::Sphere,
            center: Vec3::zeros(),
            size: vec![10.0],
            rotation: Mat3::identity(),
            mesh: None,
        };
        assert!((s.signed_distance(&Vec3::new(0.0, 12.0, 0.0)) - 2.0).abs() < 1e-12);
        assert!((s.inward_normal(&Vec3::new(0.0, 12.0, 0.0)) - Vec3::new(0.0, -1.0, 0.0)).norm() < 1e-12);
    }
}
