//! Contact detection between posed collision primitives and the object: what a hand whose
//! links carry collision geometry (URDF `<collision>`, MJCF collision geoms: box, cylinder,
//! sphere, capsule, convex mesh) needs to close on an object, through parry3d-f64's
//! contact query.
//!
//! Every shape is posed in the world frame by `world_from_shape` (a rigid 4x4 transform),
//! in millimetres. The object is any [`Solid`]: a sphere, cube, cylinder or triangle mesh.
//! A contact is reported where a shape is within `prediction` of the object's surface or
//! penetrates it: the point on the object's surface, the object's inward normal there and
//! the signed distance (negative when penetrating). Against a mesh, parry tests the shape
//! with the mesh's triangles, so a shape that has gone wholly inside the mesh (touching no
//! triangle) gives no contact; closing in small steps never gets there.

use crate::error::{Error, Result};
use crate::math::{rotation, translation, Mat3, Mat4, Real, Vec3};
use crate::mesh::climbing_hull::ClimbingHull;
use crate::mesh::{from_p, to_p};
use crate::scene::{Shape, Solid};
use parry3d_f64::math::{Mat3 as PMat3, Pose, Rot3, Vector};
use parry3d_f64::query::{DefaultQueryDispatcher, QueryDispatcher};
use parry3d_f64::shape::{Ball, Capsule, Cuboid, Cylinder, Shape as PShape};

/// A collision primitive in its own frame (millimetres). Axes of revolution are the
/// shape's z axis, as URDF and MJCF give cylinders and capsules.
#[derive(Debug, Clone, PartialEq)]
pub enum CollisionShape {
    /// A box of the given half extents about the origin.
    Box { half_extents: Vec3 },
    /// A cylinder along z, centred on the origin: radius and half length.
    Cylinder { radius: Real, half_length: Real },
    /// A sphere about the origin.
    Sphere { radius: Real },
    /// A capsule along z (the segment from `-half_length` to `half_length`, swept by `radius`).
    Capsule { radius: Real, half_length: Real },
    /// The convex hull of these points.
    ConvexMesh { points: Vec<Vec3> },
    /// A convex hull built before (a robot description's collision mesh, built at import).
    Hull(std::sync::Arc<ClimbingHull>),
}

/// A collision shape posed in the world.
#[derive(Debug, Clone, PartialEq)]
pub struct PosedShape {
    pub shape: CollisionShape,
    /// `world_from_shape` (rigid).
    pub pose: Mat4,
}

/// A contact between a posed shape and the object.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShapeContact {
    /// Index of the shape in the list given.
    pub shape: usize,
    /// The contact point on the object's surface (world frame).
    pub point: Vec3,
    /// The point of the shape nearest the object, or deepest in it (world frame).
    pub shape_point: Vec3,
    /// Unit inward normal of the object at `point` (world frame).
    pub normal: Vec3,
    /// Signed distance between the two (negative: penetration depth).
    pub distance: Real,
}

fn check_rotation(r: &Mat3, what: &str) -> Result<()> {
    if !r.iter().all(|x| x.is_finite()) || (r.transpose() * r - Mat3::identity()).amax() > 1e-6 || r.determinant() < 0.0
    {
        return Err(Error::field(what, "must be a rigid transform (a rotation and a translation)"));
    }
    Ok(())
}

fn quat(r: &Mat3) -> Rot3 {
    let c = |j: usize| parry3d_f64::math::Vector::new(r[(0, j)], r[(1, j)], r[(2, j)]);
    Rot3::from_mat3(&PMat3::from_cols(c(0), c(1), c(2))).normalize()
}

/// The parry shape of a collision primitive scaled by `1 / s`, with the rotation that takes
/// parry's axis of revolution (y) to the primitive's (z).
fn parry_shape(shape: &CollisionShape, s: Real, path: &str) -> Result<(Box<dyn PShape>, Mat3)> {
    let pos = |x: Real, what: &str| -> Result<Real> {
        if x.is_finite() && x > 0.0 {
            Ok(x / s)
        } else {
            Err(Error::field(format!("{path}.{what}"), format!("must be a positive length, got {x}")))
        }
    };
    let y_to_z = Mat3::new(1.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 1.0, 0.0);
    Ok(match shape {
        CollisionShape::Box { half_extents: e } => (
            Box::new(Cuboid::new(parry3d_f64::math::Vector::new(
                pos(e.x, "half_extents")?,
                pos(e.y, "half_extents")?,
                pos(e.z, "half_extents")?,
            ))),
            Mat3::identity(),
        ),
        CollisionShape::Sphere { radius } => (Box::new(Ball::new(pos(*radius, "radius")?)), Mat3::identity()),
        CollisionShape::Cylinder { radius, half_length } => {
            (Box::new(Cylinder::new(pos(*half_length, "half_length")?, pos(*radius, "radius")?)), y_to_z)
        }
        CollisionShape::Capsule { radius, half_length } => {
            (Box::new(Capsule::new_z(pos(*half_length, "half_length")?, pos(*radius, "radius")?)), Mat3::identity())
        }
        CollisionShape::ConvexMesh { points } => {
            if points.len() > crate::limits::MAX_MESH_TRIANGLES
                || points.iter().any(|p| !p.iter().all(|x| x.is_finite()))
            {
                return Err(Error::field(format!("{path}.points"), "must be finite (and not too many)"));
            }
            let pts: Vec<_> = points.iter().map(|p| to_p(&(p / s))).collect();
            let hull = ClimbingHull::from_points(&pts).map_err(|e| Error::field(format!("{path}.points"), e))?;
            (Box::new(hull), Mat3::identity())
        }
        CollisionShape::Hull(hull) => {
            let hull = hull
                .scaled(1.0 / s)
                .ok_or_else(|| Error::field(format!("{path}.points"), format!("cannot be scaled by 1/{s}")))?;
            (Box::new(hull), Mat3::identity())
        }
    })
}

/// Where the ray `origin + s dir` (world frame, mm; `dir` nonzero) first meets the
/// surface of `shape` posed at `world_from_shape` (rigid), for `0 <= s <= max_s` in units
/// of `|dir|`: `(s, the point, the shape's outward unit normal there)`. `None` when it
/// misses or starts inside the shape; errors name `path` (a
/// shape that cannot be built, such as a flat convex mesh).
pub fn ray_hit(
    shape: &CollisionShape,
    world_from_shape: &Mat4,
    origin: &Vec3,
    dir: &Vec3,
    max_s: Real,
    path: &str,
) -> Result<Option<(Real, Vec3, Vec3)>> {
    check_rotation(&rotation(world_from_shape), &format!("{path}.pose"))?;
    if !(origin.iter().chain(dir.iter()).all(|x| x.is_finite()) && dir.norm() > 0.0) {
        return Err(Error::field(format!("{path}.ray"), "must be a finite point and a nonzero direction"));
    }
    let (parry, turn) = parry_shape(shape, 1.0, path)?;
    let pose = Pose::from_parts(to_p(&translation(world_from_shape)), quat(&(rotation(world_from_shape) * turn)));
    let ray = parry3d_f64::query::Ray::new(to_p(origin), to_p(dir));
    // Solid: a ray from inside a shape meets it at s = 0, with no normal; that is no hit.
    Ok(parry.cast_ray_and_get_normal(&pose, &ray, max_s, true).filter(|hit| hit.time_of_impact > 0.0).map(|hit| {
        let s = hit.time_of_impact;
        (s, origin + dir * s, from_p(hit.normal))
    }))
}

/// A sphere holding `points`: the middle of their bounding box and the largest distance
/// from it (the origin and 0 for no point).
fn bounding_sphere(points: impl Iterator<Item = Vec3> + Clone) -> (Vec3, Real) {
    let lo = points.clone().fold(Vec3::repeat(Real::INFINITY), |m, p| m.inf(&p));
    let hi = points.clone().fold(Vec3::repeat(Real::NEG_INFINITY), |m, p| m.sup(&p));
    if !lo.iter().all(|x| x.is_finite()) {
        return (Vec3::zeros(), 0.0);
    }
    let c = 0.5 * (lo + hi);
    (c, points.map(|p| (p - c).norm()).fold(0.0, Real::max))
}

/// The object's parry shape: owned for a primitive solid, borrowed for a mesh (its
/// triangles and their bounding volume hierarchy are not copied).
enum ObjectShape<'a> {
    Owned(Box<dyn PShape>),
    Mesh(&'a parry3d_f64::shape::TriMesh),
}

/// An object prepared for repeated contact queries: its parry shape built once, in the
/// object's frame divided by its scale (a mesh's `scale`; 1 for the solids).
pub struct PreparedObject<'a> {
    shape: ObjectShape<'a>,
    /// The scale of the parry shape's frame.
    scale: Real,
    /// `world_from_object` rotation and the object's centre (mm).
    rotation: Mat3,
    center: Vec3,
    /// The rotation from the parry shape's frame to the object's.
    pose: Pose,
    /// Radius of a sphere about `center` holding the object (mm).
    radius: Real,
}

/// A collision primitive prepared against one object: its parry shape (scaled by the
/// object's `1 / scale`), the rotation taking parry's axis of revolution to the
/// primitive's, and a sphere holding it (mm, in the shape's frame).
pub struct PreparedShape {
    shape: Box<dyn PShape>,
    rotation: Mat3,
    center: Vec3,
    radius: Real,
}

impl PreparedShape {
    /// Radius (mm) of a sphere that holds the shape, about the middle of the shape's
    /// bounding box (in its own frame).
    pub fn radius(&self) -> Real {
        self.radius
    }
}

impl<'a> PreparedObject<'a> {
    /// Prepares `object` (checked as [`crate::synthesis::contact::validate_solid`]).
    pub fn new(object: &'a Solid) -> Result<Self> {
        crate::synthesis::contact::validate_solid(object)?;
        let e = object.half_extents();
        let (shape, scale, rot) = match object.shape {
            Shape::Sphere => (ObjectShape::Owned(Box::new(Ball::new(e.x))), 1.0, Mat3::identity()),
            Shape::Cube => (ObjectShape::Owned(Box::new(Cuboid::new(to_p(&e)))), 1.0, Mat3::identity()),
            Shape::Cylinder => (
                ObjectShape::Owned(Box::new(Cylinder::new(e.z, e.x))),
                1.0,
                Mat3::new(1.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 1.0, 0.0),
            ),
            Shape::Mesh => {
                let g = object
                    .mesh
                    .as_ref()
                    .and_then(|m| m.geometry())
                    .ok_or_else(|| Error::field("object.file", "the mesh has not been read"))?;
                (ObjectShape::Mesh(g.trimesh()), object.size[0], Mat3::identity())
            }
        };
        let radius = match object.shape {
            Shape::Mesh => object.radius(),
            _ => e.norm(),
        };
        Ok(PreparedObject {
            shape,
            scale,
            rotation: object.rotation,
            center: object.center,
            pose: Pose::from_rotation(quat(&rot)),
            radius,
        })
    }

    /// Prepares a collision primitive for queries against this object; errors name `path`.
    pub fn prepare(&self, shape: &CollisionShape, path: &str) -> Result<PreparedShape> {
        let (p, rotation) = parry_shape(shape, self.scale, path)?;
        let (center, radius) = match shape {
            CollisionShape::Box { half_extents } => (Vec3::zeros(), half_extents.norm()),
            CollisionShape::Sphere { radius } => (Vec3::zeros(), *radius),
            CollisionShape::Cylinder { radius, half_length } => (Vec3::zeros(), radius.hypot(*half_length)),
            CollisionShape::Capsule { radius, half_length } => (Vec3::zeros(), radius + half_length),
            CollisionShape::ConvexMesh { points } => bounding_sphere(points.iter().copied()),
            CollisionShape::Hull(hull) => bounding_sphere(hull.vertices()),
        };
        Ok(PreparedShape { shape: p, rotation, center, radius })
    }

    /// The parry pose of a shape posed at `world_from_shape`, in the object's parry frame;
    /// `None` when the two bounding spheres are more than `margin` (mm) apart.
    fn shape_pose(&self, shape: &PreparedShape, world_from_shape: &Mat4, margin: Real) -> Option<Pose> {
        let center = (world_from_shape * shape.center.push(1.0)).xyz();
        if (center - self.center).norm() > self.radius + shape.radius + margin {
            return None;
        }
        let r = rotation(world_from_shape);
        let t = translation(world_from_shape);
        let back = self.rotation.transpose();
        let local_t = back * (t - self.center) / self.scale;
        let local_r = back * r * shape.rotation;
        Some(Pose::from_parts(to_p(&local_t), quat(&local_r)))
    }

    /// The contact of a prepared shape posed at `world_from_shape` (rigid; not checked)
    /// with the object, when the two are within `prediction` (mm) or penetrate; `shape` of
    /// the result is 0. `None` as well when the shapes' bounding spheres are apart.
    pub fn contact(&self, shape: &PreparedShape, world_from_shape: &Mat4, prediction: Real) -> Option<ShapeContact> {
        let shape_pose = self.shape_pose(shape, world_from_shape, prediction)?;
        let s = self.scale;
        let c = match &self.shape {
            ObjectShape::Mesh(mesh) => {
                mesh_contact(mesh, &self.pose, &shape_pose, shape.shape.as_ref(), prediction / s)?
            }
            ObjectShape::Owned(solid) => parry3d_f64::query::contact(
                &self.pose,
                solid.as_ref(),
                &shape_pose,
                shape.shape.as_ref(),
                prediction / s,
            )
            .ok()??,
        };
        let world = |p: Vec3| self.center + self.rotation * (p * s);
        Some(ShapeContact {
            shape: 0,
            point: world(from_p(c.point1)),
            shape_point: world(from_p(c.point2)),
            normal: -(self.rotation * from_p(c.normal1)),
            distance: c.dist * s,
        })
    }
}

/// The contact of a convex shape at `shape_pose` with a triangle mesh at `mesh_pose`,
/// within `prediction` (all in the mesh's parry units): what parry's composite-shape
/// contact gives (the deepest or nearest of the contacts with the triangles whose boxes
/// meet the shape's, in the order of its bounding volume hierarchy), without asking GJK
/// about the triangles whose bounding box, in the shape's frame, misses the shape's own box
/// (loosened by `prediction`). The shape's box in the mesh's frame, which is all parry's
/// hierarchy is asked, holds hundreds of triangles of a fine mesh where a turned link
/// nears its surface; its own box holds a few.
fn mesh_contact(
    mesh: &parry3d_f64::shape::TriMesh,
    mesh_pose: &Pose,
    shape_pose: &Pose,
    shape: &dyn PShape,
    prediction: Real,
) -> Option<parry3d_f64::query::Contact> {
    let pose12 = mesh_pose.inv_mul(shape_pose);
    let aabb = parry3d_f64::bounding_volume::BoundingVolume::loosened(&shape.compute_aabb(&pose12), prediction);
    let inverse = pose12.inverse();
    let local = shape.compute_local_aabb();
    let (lo, hi) = (local.mins - Vector::splat(prediction), local.maxs + Vector::splat(prediction));
    let mut best: Option<parry3d_f64::query::Contact> = None;
    for id in mesh.bvh().intersect_aabb(&aabb) {
        let triangle = mesh.triangle(id);
        // The triangle's box in the shape's frame against the shape's own (oriented) box.
        let [a, b, c] = [inverse * triangle.a, inverse * triangle.b, inverse * triangle.c];
        if a.min(b).min(c).cmpgt(hi).any() || a.max(b).max(c).cmplt(lo).any() {
            continue;
        }
        let Ok(Some(mut c)) = DefaultQueryDispatcher.contact(&pose12, &triangle, shape, prediction) else {
            continue;
        };
        if best.is_none_or(|b| c.dist < b.dist) {
            c.subshape1 = id;
            best = Some(c);
        }
    }
    // In the frames parry's own query gives: the mesh's point by `mesh_pose`, the shape's
    // by `shape_pose`.
    best.map(|mut c| {
        c.transform_by_mut(mesh_pose, shape_pose);
        c
    })
}

/// Contacts of every posed shape of `shapes` with `object`: those within `prediction`
/// (mm, `>= 0`) of its surface or penetrating it, in the order of `shapes` (at most one
/// per shape: its deepest or nearest point). Errors name the shape (`shapes[i]`).
pub fn shape_contacts(shapes: &[PosedShape], object: &Solid, prediction: Real) -> Result<Vec<ShapeContact>> {
    if !(prediction.is_finite() && prediction >= 0.0) {
        return Err(Error::field("prediction", format!("must be a non-negative length, got {prediction}")));
    }
    let obj = PreparedObject::new(object)?;
    let mut out = vec![];
    for (i, ps) in shapes.iter().enumerate() {
        let path = format!("shapes[{i}]");
        let r = rotation(&ps.pose);
        let t = translation(&ps.pose);
        check_rotation(&r, &format!("{path}.pose"))?;
        if !t.iter().all(|x| x.is_finite()) || ps.pose.row(3).iter().zip([0.0, 0.0, 0.0, 1.0]).any(|(a, b)| *a != b) {
            return Err(Error::field(format!("{path}.pose"), "must be a rigid transform with a finite translation"));
        }
        let shape = obj.prepare(&ps.shape, &path)?;
        if let Some(c) = obj.contact(&shape, &ps.pose, prediction) {
            out.push(ShapeContact { shape: i, ..c });
        }
    }
    Ok(out)
}
