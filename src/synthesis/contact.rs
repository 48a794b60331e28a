//! Contact detection between the links of a finger and a solid (`SGcontactDetection`,
//! `SGlinkIntersection`, `SGintSegSph`, `SGintSegCube`, `SGintSegCyl`).
//!
//! A link is the segment between consecutive joint positions of a finger (`SGjoints`:
//! the base origin, then every DH frame origin; world frame). A link *hits* the solid
//! where the segment first enters it, at `P = p0 + alpha (p1 - p0)`, `alpha` in `(0, 1]`.
//!
//! The solid is enlarged by [`ContactOptions::contact_margin`] on every side before the
//! test, as the toolbox tests a cube enlarged by 3 mm per edge (`dim + 3`, i.e. 1.5 mm
//! per face), so the contact points lie on the enlarged surface. The default margin is
//! the toolbox's: [`TOOLBOX_CUBE_MARGIN`] for a cube, 0 for a sphere or a cylinder.
//!
//! Differences from the toolbox (deliberate):
//! - a sphere hit is the entry point of the segment (the toolbox returns `alpha = 1`
//!   whenever the link end is inside the sphere);
//! - a cylinder is a closed solid (caps included; the toolbox only intersects the lateral
//!   surface and keeps points inside the mesh bounding box);
//! - a cube uses a slab test (no break-out quirk on a face parallel to the link);
//! - a segment that *starts* inside the solid (its previous link already went in) is
//!   reported as [`LinkHit::starts_inside`] with `alpha = 0`: it blocks its joint but is
//!   not a new contact (the toolbox reports its exit point on the far face).
//!
//! A triangle mesh ([`Shape::Mesh`]) is hit where the segment first crosses its surface
//! (a ray cast against its triangles, parry3d-f64), or with a margin where a ball of that
//! radius moved along the segment first touches it (a shape cast); `starts_inside` when the
//! start point is inside the mesh (by its pseudo-normals) or within the margin of it.
//!
//! [`HitSemantics::Toolbox`] reproduces the toolbox's tests instead (for replaying its
//! pregrasps): sphere `alpha = 1` when the link end is inside, else the smaller root in
//! `(0, 1)` or the larger one in `[0, 1]` (discriminant tolerance `1e-4`); cube the
//! smallest face-plane parameter in `(0, 1]` whose point lies in the box (grown by
//! `1e-3`), i.e. the exit point for a segment that starts inside; cylinder the lateral
//! surface only, inside the mesh's bounding box. Every such hit is a contact.

use crate::error::{Error, Result};
use crate::kinematics::HandKinematics;
use crate::math::{Real, Vec3};
use crate::scene::{Shape, Solid};

/// Margin of the toolbox's cube test, per face (`SGlinkIntersection` tests the cube
/// with every edge 3 mm longer).
pub const TOOLBOX_CUBE_MARGIN: Real = 1.5;

/// Which intersection rules the link tests follow (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum HitSemantics {
    /// The entry point of the segment; a segment starting inside blocks without a contact.
    #[default]
    Entry,
    /// The toolbox's `SGintSegSph` / `SGintSegCube` / `SGintSegCyl`.
    Toolbox,
}

/// Settings of contact detection.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ContactOptions {
    /// Distance (model units) by which the solid's surface is pushed outward on every
    /// side for the intersection test. `None`: the toolbox's, [`TOOLBOX_CUBE_MARGIN`]
    /// (1.5 mm, i.e. a 50 mm cube is tested as 53 mm) for a cube and 0 for a sphere or a
    /// cylinder.
    pub contact_margin: Option<Real>,
    /// Intersection rules.
    pub semantics: HitSemantics,
}

impl ContactOptions {
    /// The margin used for `shape`.
    pub fn margin(&self, shape: Shape) -> Real {
        self.contact_margin.unwrap_or(match shape {
            Shape::Cube => TOOLBOX_CUBE_MARGIN,
            Shape::Sphere | Shape::Cylinder | Shape::Mesh => 0.0,
        })
    }

    /// Checks the solid ([`validate_solid`]) and the margin against it (finite; the
    /// enlarged solid must not vanish).
    pub fn validate(&self, solid: &Solid) -> Result<()> {
        validate_solid(solid)?;
        let m = self.margin(solid.shape);
        if solid.shape == Shape::Mesh {
            // A mesh can be grown (a ball cast), not shrunk.
            if !(m.is_finite() && m >= 0.0) {
                return Err(Error::field(
                    "contact_margin",
                    format!("must be a finite, non-negative length for a mesh object, got {m}"),
                ));
            }
            return Ok(());
        }
        let e = solid.half_extents();
        let smallest = e.x.min(e.y).min(e.z);
        if !m.is_finite() || m <= -smallest {
            return Err(Error::field(
                "contact_margin",
                format!("must be a finite length greater than -{smallest} (the solid's smallest half extent), got {m}"),
            ));
        }
        Ok(())
    }
}

/// Checks a solid built in code (the scene parser already guarantees this): `size` has
/// 1 value (or 3 for a cube, 2 for a cylinder), all finite and positive; a finite centre;
/// a rotation matrix. Errors name the field under `object`.
pub fn validate_solid(solid: &Solid) -> Result<()> {
    let ok_len = match solid.shape {
        Shape::Sphere | Shape::Mesh => solid.size.len() == 1,
        Shape::Cube => solid.size.len() == 1 || solid.size.len() == 3,
        Shape::Cylinder => solid.size.len() == 1 || solid.size.len() == 2,
    };
    if !ok_len {
        return Err(Error::field("object.size", format!("has {} values", solid.size.len())));
    }
    if let Some(i) = solid.size.iter().position(|s| !(s.is_finite() && *s > 0.0)) {
        return Err(Error::field(format!("object.size[{i}]"), "must be a positive length"));
    }
    if !solid.center.iter().all(|x| x.is_finite()) {
        return Err(Error::field("object.center", "must be finite"));
    }
    let r = &solid.rotation;
    if !r.iter().all(|x| x.is_finite()) || (r.transpose() * r - crate::math::Mat3::identity()).amax() > 1e-6 {
        return Err(Error::field("object.rotation", "must be a rotation matrix"));
    }
    if solid.shape == Shape::Mesh {
        match &solid.mesh {
            None => return Err(Error::field("object.file", "a mesh object needs its mesh")),
            Some(m) if m.geometry().is_none() => {
                return Err(Error::field(
                    "object.file",
                    format!("{}: the mesh file has not been read (the scene was read without its directory)", m.name()),
                ))
            }
            Some(_) => {}
        }
    }
    Ok(())
}

/// Where a segment meets a solid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentHit {
    /// Segment parameter of the entry point (`0` when `starts_inside`).
    pub alpha: Real,
    /// The segment's start point is already inside the (enlarged) solid.
    pub starts_inside: bool,
}

/// A link of a finger that meets the solid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkHit {
    /// Link index within the finger (0-based; link `j` joins joint positions `j`, `j+1`).
    pub link: usize,
    /// Fraction along the link of the entry point.
    pub alpha: Real,
    /// See [`SegmentHit::starts_inside`].
    pub starts_inside: bool,
    /// The entry point (world frame).
    pub point: Vec3,
}

/// Intersection of the segment `p0 -> p1` (world) with `solid` enlarged by `margin` on
/// every side: the first point where the segment enters it, or `None`. A zero-length
/// segment never hits (the toolbox skips such links).
pub fn segment_hit(p0: &Vec3, p1: &Vec3, solid: &Solid, margin: Real) -> Option<SegmentHit> {
    if solid.shape == Shape::Mesh {
        return mesh_segment_hit(p0, p1, solid, margin);
    }
    let p = solid.to_local(p0);
    let d = solid.rotation.transpose() * (p1 - p0);
    if d.norm_squared() == 0.0 || !d.iter().chain(p.iter()).all(|x| x.is_finite()) {
        return None;
    }
    let e = solid.half_extents() + Vec3::repeat(margin);
    // The interval [t0, t1] of the (infinite) line inside the solid.
    let (t0, t1) = match solid.shape {
        Shape::Mesh => return None,
        Shape::Sphere => {
            let r = e.x;
            let a = d.dot(&d);
            let b = 2.0 * d.dot(&p);
            let c = p.dot(&p) - r * r;
            quadratic_interval(a, b, c)?
        }
        Shape::Cube => {
            let mut lo = Real::NEG_INFINITY;
            let mut hi = Real::INFINITY;
            for k in 0..3 {
                let (a, b) = slab(p[k], d[k], e[k])?;
                lo = lo.max(a);
                hi = hi.min(b);
            }
            (lo, hi)
        }
        Shape::Cylinder => {
            let r = e.x;
            let a = d.x * d.x + d.y * d.y;
            let (lo, hi) = if a == 0.0 {
                if p.x * p.x + p.y * p.y > r * r {
                    return None;
                }
                (Real::NEG_INFINITY, Real::INFINITY)
            } else {
                let b = 2.0 * (d.x * p.x + d.y * p.y);
                let c = p.x * p.x + p.y * p.y - r * r;
                quadratic_interval(a, b, c)?
            };
            let (za, zb) = slab(p.z, d.z, e.z)?;
            (lo.max(za), hi.min(zb))
        }
    };
    if t0 > t1 || t1 < 0.0 || t0 > 1.0 {
        return None;
    }
    if t0 <= 0.0 {
        return Some(SegmentHit { alpha: 0.0, starts_inside: true });
    }
    Some(SegmentHit { alpha: t0, starts_inside: false })
}

/// [`segment_hit`] on a mesh object: the segment in the mesh's file frame and units, the
/// margin divided by the scale ([`crate::mesh::MeshGeometry::segment_hit`]).
fn mesh_segment_hit(p0: &Vec3, p1: &Vec3, solid: &Solid, margin: Real) -> Option<SegmentHit> {
    let g = solid.mesh_geometry()?;
    let s = solid.mesh_scale();
    let local = |p: &Vec3| solid.to_local(p) / s;
    let (alpha, starts_inside) = g.segment_hit(&local(p0), &local(p1), margin.max(0.0) / s)?;
    Some(SegmentHit { alpha, starts_inside })
}

/// Roots of `a t^2 + b t + c = 0` as an interval (`a > 0`), `None` when there are none.
fn quadratic_interval(a: Real, b: Real, c: Real) -> Option<(Real, Real)> {
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return None;
    }
    let s = disc.sqrt();
    // Numerically stable pair of roots.
    let q = -0.5 * (b + if b >= 0.0 { s } else { -s });
    let (r1, r2) = if q == 0.0 { (0.0, 0.0) } else { (q / a, c / q) };
    Some((r1.min(r2), r1.max(r2)))
}

/// The parameter interval where `|p + t d| <= e` along one axis.
fn slab(p: Real, d: Real, e: Real) -> Option<(Real, Real)> {
    if d == 0.0 {
        if p.abs() > e {
            None
        } else {
            Some((Real::NEG_INFINITY, Real::INFINITY))
        }
    } else {
        let a = (-e - p) / d;
        let b = (e - p) / d;
        Some((a.min(b), a.max(b)))
    }
}

/// The toolbox's intersection of the segment `p0 -> p1` with `solid` enlarged by
/// `margin` (`SGintSegSph`, `SGintSegCube`, `SGintSegCyl`; see the module docs): the
/// segment parameter of the hit, or `None`.
pub fn segment_hit_toolbox(p0: &Vec3, p1: &Vec3, solid: &Solid, margin: Real) -> Option<Real> {
    const DISC_EPS: Real = 1e-4;
    const BOX_EPS: Real = 1e-3;
    let p = solid.to_local(p0);
    let d = solid.rotation.transpose() * (p1 - p0);
    if d.norm_squared() == 0.0 || !d.iter().chain(p.iter()).all(|x| x.is_finite()) {
        return None;
    }
    let e = solid.half_extents() + Vec3::repeat(margin);
    let in01 = |t: Real| (0.0..=1.0).contains(&t);
    match solid.shape {
        // The toolbox has no meshes: the entry point, nothing for a segment starting inside.
        Shape::Mesh => segment_hit(p0, p1, solid, margin).filter(|h| !h.starts_inside).map(|h| h.alpha),
        Shape::Sphere => {
            let r = e.x;
            if (p + d).norm() <= r {
                return Some(1.0);
            }
            let (a, b, c) = (d.dot(&d), 2.0 * d.dot(&p), p.dot(&p) - r * r);
            let disc = b * b - 4.0 * a * c;
            if disc < 0.0 {
                None
            } else if disc <= DISC_EPS {
                Some(-b / (2.0 * a)).filter(|&t| in01(t))
            } else {
                let t0 = (-b - disc.sqrt()) / (2.0 * a);
                if t0 > 0.0 && t0 < 1.0 {
                    Some(t0)
                } else {
                    Some((-b + disc.sqrt()) / (2.0 * a)).filter(|&t| in01(t))
                }
            }
        }
        Shape::Cube => {
            let mut best: Option<Real> = None;
            for k in 0..3 {
                if d[k] == 0.0 {
                    continue;
                }
                for side in [-1.0, 1.0] {
                    let t = (side * e[k] - p[k]) / d[k];
                    if t <= 0.0 || t > 1.0 {
                        continue;
                    }
                    let x = p + d * t;
                    if (0..3).all(|j| x[j].abs() <= e[j] + BOX_EPS) {
                        best = Some(best.map_or(t, |b: Real| b.min(t)));
                    }
                }
            }
            best
        }
        Shape::Cylinder => {
            let r = e.x;
            let a = d.x * d.x + d.y * d.y;
            let b = 2.0 * (d.x * p.x + d.y * p.y);
            let c = p.x * p.x + p.y * p.y - r * r;
            let disc = b * b - 4.0 * a * c;
            if disc < 0.0 || a == 0.0 {
                return None;
            }
            let t = if disc <= DISC_EPS {
                -b / (2.0 * a)
            } else {
                let t0 = (-b - disc.sqrt()) / (2.0 * a);
                if t0 > 0.0 {
                    t0
                } else {
                    (-b + disc.sqrt()) / (2.0 * a)
                }
            };
            let x = p + d * t;
            let in_box = x.x.abs() <= r && x.y.abs() <= r && x.z.abs() <= e.z;
            (in01(t) && in_box).then_some(t)
        }
    }
}

/// Every link of a finger, given its joint positions (`n + 1` points, world frame, as
/// [`HandKinematics::joint_positions`]), that meets `solid` (enlarged by the margin of
/// `opts`).
pub fn finger_hits(joints: &[Vec3], solid: &Solid, opts: &ContactOptions) -> Vec<LinkHit> {
    let margin = opts.margin(solid.shape);
    joints
        .windows(2)
        .enumerate()
        .filter_map(|(link, w)| {
            let (alpha, starts_inside) = match opts.semantics {
                HitSemantics::Entry => {
                    let h = segment_hit(&w[0], &w[1], solid, margin)?;
                    (h.alpha, h.starts_inside)
                }
                HitSemantics::Toolbox => (segment_hit_toolbox(&w[0], &w[1], solid, margin)?, false),
            };
            Some(LinkHit { link, alpha, starts_inside, point: w[0] + (w[1] - w[0]) * alpha })
        })
        .collect()
}

/// Contact detection of finger `finger` at the posture of `kin` (`SGcontactDetection`):
/// its links that meet the solid, as `(link, alpha)` hits. Requires the forward
/// kinematics of the hand (`HandModel::kinematics`). An unknown finger gives no hits.
pub fn contact_detection(kin: &HandKinematics, finger: usize, solid: &Solid, opts: &ContactOptions) -> Vec<LinkHit> {
    finger_hits(&kin.joint_positions(finger), solid, opts)
}
