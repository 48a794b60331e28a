//! Contact detection for closing: the links of a finger against the object, by their
//! collision geometry where the hand has it, by their segments elsewhere.
//!
//! A robot hand's named links carry collision geometry (URDF `<collision>`, MJCF
//! collision geoms: box, sphere, cylinder, capsule, ellipsoid, and a mesh's convex hull
//! as MuJoCo collides it). A finger link (the chain link moved by joint `k`) that carries
//! at least one usable shape is tested by its shapes, posed at the posture, against the
//! object with parry3d-f64's contact query ([`crate::mesh::shapes::PreparedObject`]); a
//! finger link without shapes (every DH hand's) keeps the toolbox's segment test
//! ([`super::contact::finger_hits`]).
//!
//! A shape touches when its distance to the object is at most `0` (touching or
//! penetrating). Its hit is at the object's surface point, with the object's inward
//! normal there, and records the shape's own witness point in the frame of the named link
//! that carries it: the scene's `{"link": NAME, "point": [x, y, z]}` contact. Closing
//! bisects the step in which a shape first touches until the penetration is at most
//! [`super::CloseOptions::contact_tolerance`], so the link point lies on the object's
//! surface to that tolerance.
//!
//! The links no joint moves (the palm and what is fixed to it) do not close, but a palm
//! shape touching the object at the end of closing is a contact too ([`Detector::palm_hits`]):
//! the power grasps that wrap an object against the palm need it, since fingers alone all
//! push the object the same way, towards the palm.
//!
//! An MJCF ellipsoid is collided as the convex hull of 642 points on it (an icosphere of
//! level 3 scaled by its half axes): inside it by at most about 0.3% of its largest half
//! axis.

use super::contact::{finger_hits, LinkHit};
use super::CloseOptions;
use crate::error::Result;
use crate::kinematics::HandModel;
use crate::math::{Mat4, Real, Vec3};
use crate::mesh::shapes::{CollisionShape, PreparedObject, PreparedShape};
use crate::robot::{Geom, GeomKind};
use crate::scene::Solid;

/// Where a link touches the object.
#[derive(Debug, Clone, PartialEq)]
pub struct Hit {
    /// Link index within the finger.
    pub link: usize,
    /// Segment hits: the fraction along the link; shape hits: 0.
    pub alpha: Real,
    /// Segment hits: the segment starts inside the object; shape hits: the shape was
    /// already inside before the step (set by closing's refinement).
    pub starts_inside: bool,
    /// The contact point (world): a segment's entry point, or the object's surface point.
    pub point: Vec3,
    /// A collision shape's touch.
    pub shape: Option<ShapeHit>,
}

/// The part of a hit that a collision shape adds.
#[derive(Debug, Clone, PartialEq)]
pub struct ShapeHit {
    /// Index of the shape among the hand's prepared shapes (the identity of the contact).
    pub id: usize,
    /// Index of the named link that carries the shape (`HandModel::links`).
    pub named: usize,
    /// The shape's witness point in that link's frame (mm).
    pub link_point: Vec3,
    /// Unit inward normal of the object at `point`.
    pub normal: Vec3,
    /// Penetration depth (mm; `0` when just touching).
    pub depth: Real,
}

impl From<LinkHit> for Hit {
    fn from(h: LinkHit) -> Self {
        Hit { link: h.link, alpha: h.alpha, starts_inside: h.starts_inside, point: h.point, shape: None }
    }
}

/// One shape of a finger link.
struct LinkShape {
    id: usize,
    named: usize,
    /// The named link's frame in the link's moving frame (`NamedLink::local`).
    local: Mat4,
    /// `named_link_from_shape`.
    origin: Mat4,
    shape: PreparedShape,
}

/// One shape of a link no joint moves (the palm).
struct PalmShape {
    id: usize,
    named: usize,
    /// `root_from_named_link` (`NamedLink::local`; the root is at the hand's `pose`).
    local: Mat4,
    /// `named_link_from_shape`.
    origin: Mat4,
    shape: PreparedShape,
}

/// Where a palm shape touches (or comes nearest to) the object.
#[derive(Debug, Clone, PartialEq)]
pub struct PalmHit {
    /// Index of the shape among the hand's prepared shapes (after the finger links').
    pub id: usize,
    /// Index of the named link that carries the shape (`HandModel::links`).
    pub named: usize,
    /// The object's surface point (world).
    pub point: Vec3,
    /// The shape's witness point in the named link's frame (mm).
    pub link_point: Vec3,
    /// Unit inward normal of the object at `point`.
    pub normal: Vec3,
    /// Signed distance (mm): negative when the shape penetrates the object.
    pub distance: Real,
}

/// The detector of one closing: the object prepared once, each finger link's shapes and
/// the palm's.
pub struct Detector<'a> {
    model: &'a HandModel,
    solid: &'a Solid,
    opts: &'a CloseOptions,
    object: Option<PreparedObject<'a>>,
    /// Per finger, per link.
    shapes: Vec<Vec<Vec<LinkShape>>>,
    palm: Vec<PalmShape>,
}

/// The collision primitive of a geom (`None`: a mesh without its hull).
pub fn collision_shape(g: &Geom) -> Option<CollisionShape> {
    let [a, b, c] = g.size;
    Some(match g.kind {
        GeomKind::Box => CollisionShape::Box { half_extents: Vec3::new(a, b, c) },
        GeomKind::Sphere => CollisionShape::Sphere { radius: a },
        GeomKind::Cylinder => CollisionShape::Cylinder { radius: a, half_length: b },
        GeomKind::Capsule => CollisionShape::Capsule { radius: a, half_length: b },
        GeomKind::Ellipsoid => {
            let raw = crate::mesh::icosphere(1.0, 3);
            CollisionShape::ConvexMesh {
                points: raw.vertices.iter().map(|p| Vec3::new(p.x * a, p.y * b, p.z * c)).collect(),
            }
        }
        GeomKind::Mesh => CollisionShape::Hull(g.hull.clone()?),
    })
}

impl<'a> Detector<'a> {
    /// The detector of `model` closing on `solid` (shapes only when
    /// `opts.collision_geometry`). A shape that cannot be prepared (a degenerate hull) is
    /// left out: its link closes by its segment.
    pub fn new(model: &'a HandModel, solid: &'a Solid, opts: &'a CloseOptions) -> Result<Self> {
        Self::with_shapes(model, solid, opts, true)
    }

    /// A detector of the palm's shapes only ([`Self::palm_hits`]; its fingers close by
    /// nothing): where only the palm is asked about, it skips preparing every finger
    /// shape. Its shape ids are its own.
    pub fn palm_only(model: &'a HandModel, solid: &'a Solid, opts: &'a CloseOptions) -> Result<Self> {
        Self::with_shapes(model, solid, opts, false)
    }

    fn with_shapes(model: &'a HandModel, solid: &'a Solid, opts: &'a CloseOptions, fingers: bool) -> Result<Self> {
        let mut shapes: Vec<Vec<Vec<LinkShape>>> =
            model.fingers.iter().map(|f| f.links.iter().map(|_| vec![]).collect()).collect();
        let wanted = opts.collision_geometry && model.links.iter().any(|l| !l.collision.is_empty());
        let object = if wanted { Some(PreparedObject::new(solid)?) } else { None };
        let mut palm = vec![];
        if let Some(obj) = &object {
            let mut id = 0;
            for (ni, nl) in model.links.iter().enumerate().filter(|_| fingers) {
                let Some((f, k)) = nl.attach else { continue };
                for (gi, g) in nl.collision.iter().enumerate() {
                    let Some(cs) = collision_shape(g) else { continue };
                    let Ok(shape) = obj.prepare(&cs, &format!("{}.collision[{gi}]", nl.name)) else { continue };
                    if let Some(slot) = shapes.get_mut(f).and_then(|fl| fl.get_mut(k)) {
                        slot.push(LinkShape { id, named: ni, local: nl.local, origin: g.origin, shape });
                        id += 1;
                    }
                }
            }
            for (ni, nl) in model.links.iter().enumerate().filter(|(_, l)| l.attach.is_none()) {
                for (gi, g) in nl.collision.iter().enumerate() {
                    let Some(cs) = collision_shape(g) else { continue };
                    let Ok(shape) = obj.prepare(&cs, &format!("{}.collision[{gi}]", nl.name)) else { continue };
                    palm.push(PalmShape { id, named: ni, local: nl.local, origin: g.origin, shape });
                    id += 1;
                }
            }
        }
        Ok(Detector { model, solid, opts, object, shapes, palm })
    }

    /// The palm shapes within `within` (mm) of the object with the hand's root at `pose`,
    /// touching or penetrating included, in the order of the hand's links and shapes.
    pub fn palm_hits(&self, pose: &Mat4, within: Real) -> Vec<PalmHit> {
        let Some(obj) = &self.object else { return vec![] };
        self.palm
            .iter()
            .filter_map(|s| {
                let named = pose * s.local;
                let c = obj.contact(&s.shape, &(named * s.origin), within.max(0.0))?;
                if c.distance > within {
                    return None;
                }
                let inv = named.try_inverse().unwrap_or_else(Mat4::identity);
                Some(PalmHit {
                    id: s.id,
                    named: s.named,
                    point: c.point,
                    link_point: (inv * c.shape_point.push(1.0)).xyz(),
                    normal: c.normal,
                    distance: c.distance,
                })
            })
            .collect()
    }

    /// Whether any link closes by its collision geometry.
    pub fn has_shapes(&self) -> bool {
        self.shapes.iter().flatten().any(|s| !s.is_empty())
    }

    /// The hits of finger `f` at posture `q` (nq, `q` order) with the wrist at `pose`.
    pub fn finger_hits(&self, pose: &Mat4, q: &[Real], f: usize) -> Vec<Hit> {
        let Some(finger) = self.model.fingers.get(f) else { return vec![] };
        let off = self.model.joint_offsets().get(f).copied().unwrap_or(0);
        let qf: Vec<Real> =
            (0..finger.n_joints()).map(|j| q.get(self.model.q_index(off + j)).copied().unwrap_or(0.0)).collect();
        let frames = finger.frames(pose, &qf);
        let joints: Vec<Vec3> = frames.iter().map(crate::math::translation).collect();
        let link_shapes = self.shapes.get(f);
        let by_shape = |k: usize| link_shapes.and_then(|l| l.get(k)).is_some_and(|s| !s.is_empty());
        let mut hits: Vec<Hit> = finger_hits(&joints, self.solid, &self.opts.contact)
            .into_iter()
            .filter(|h| !by_shape(h.link))
            .map(Hit::from)
            .collect();
        let (Some(obj), Some(link_shapes)) = (&self.object, link_shapes) else { return hits };
        for (k, ls) in link_shapes.iter().enumerate() {
            if ls.is_empty() {
                continue;
            }
            let (Some(fr), Some(l), Some(&qk)) = (frames.get(k), finger.links.get(k), qf.get(k)) else { continue };
            let moving = fr * l.joint_transform(qk);
            for s in ls {
                let named = moving * s.local;
                let Some(c) = obj.contact(&s.shape, &(named * s.origin), 0.0) else { continue };
                if c.distance > 0.0 {
                    continue;
                }
                let inv = named.try_inverse().unwrap_or_else(Mat4::identity);
                let link_point = (inv * c.shape_point.push(1.0)).xyz();
                hits.push(Hit {
                    link: k,
                    alpha: 0.0,
                    starts_inside: false,
                    point: c.point,
                    shape: Some(ShapeHit {
                        id: s.id,
                        named: s.named,
                        link_point,
                        normal: c.normal,
                        depth: (-c.distance).max(0.0),
                    }),
                });
            }
        }
        hits.sort_by_key(|h| h.link);
        hits
    }

    /// Whether any finger link's collision shape is within `margin` (scene units) of the
    /// object at posture `q` (nq) with the wrist at `pose`: a solid placed there would
    /// start inside the fingers or against them. A negative `margin` asks for a shape in
    /// the object by more than `-margin`. `false` when no link has shapes.
    pub fn shapes_within(&self, pose: &Mat4, q: &[Real], margin: Real) -> bool {
        let Some(obj) = &self.object else { return false };
        let offsets = self.model.joint_offsets();
        self.model.fingers.iter().enumerate().any(|(f, finger)| {
            let Some(link_shapes) = self.shapes.get(f).filter(|l| l.iter().any(|s| !s.is_empty())) else {
                return false;
            };
            let off = offsets.get(f).copied().unwrap_or(0);
            let qf: Vec<Real> =
                (0..finger.n_joints()).map(|j| q.get(self.model.q_index(off + j)).copied().unwrap_or(0.0)).collect();
            let frames = finger.frames(pose, &qf);
            link_shapes.iter().enumerate().any(|(k, ls)| {
                let (Some(fr), Some(l), Some(&qk)) = (frames.get(k), finger.links.get(k), qf.get(k)) else {
                    return false;
                };
                let named = fr * l.joint_transform(qk);
                ls.iter().any(|s| {
                    obj.contact(&s.shape, &(named * s.local * s.origin), margin.max(0.0))
                        .is_some_and(|c| c.distance <= margin)
                })
            })
        })
    }
}
