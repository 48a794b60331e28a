//! Default placement: where a solid given without a centre (or a size) in the scene goes
//! in the hand, and how large it is ([`default_placement`], [`default_size`]).

use crate::error::Result;
use crate::kinematics::{HandKinematics, HandModel};
use crate::math::{rotation, translation, Mat3, Mat4, Real, Vec3};
use crate::scene::{Shape, Solid};
use crate::synthesis::close::{closing_directions, closing_limit, closing_start, half_closed};
use crate::synthesis::collide::PalmHit;
use crate::synthesis::default_active_joints;
use crate::synthesis::planner::hand_size;

/// Where a solid goes, and how large it is, when the scene does not say (see
/// [`default_placement`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Placement {
    /// Centre (world frame, model units).
    pub center: Vec3,
    /// Size in the scene's convention: sphere `[r]`, cube `[a, a, a]`, cylinder `[r, h]`.
    pub size: Vec<Real>,
    /// `world_from_object`: the object's z axis along the hand's mean flexion axis.
    pub rotation: Mat3,
}

impl Placement {
    /// The solid of `shape` so placed and sized.
    pub fn solid(&self, shape: Shape) -> Solid {
        Solid { shape, center: self.center, size: self.size.clone(), rotation: self.rotation, mesh: None }
    }
}

/// The closing joints' axes agree (the fingers curl in parallel planes) when the length of
/// their sign-aligned mean is at least this (1 = all parallel); see [`default_placement`].
pub const AXES_AGREE: Real = 0.9;
/// The open hand must clear a default solid by this fraction of its aperture radius.
const CLEARANCE: Real = 0.02;
/// A default solid that intersects the open hand shrinks by this factor until it clears.
const SHRINK: Real = 0.9;
/// Points tested per link for the clearance.
const LINK_SAMPLES: usize = 16;
/// Steps of the meeting-point search among the fingertips' closing paths.
const CONVERGE_ITERATIONS: usize = 30;
/// A closing path enters a solid whose radius is this times the path's distance from the
/// centre.
const PATH_ENTRY: Real = 1.2;
/// At most this many closing steps per joint are followed (a joint's whole range at
/// the default step is 63).
const MAX_PATH_STEPS: usize = 100;

/// The default placement of a `shape` for the hand `model` with the wrist at `pose`
/// (`world_from_wrist`) and the hand open at posture `q` (nq; rad), placed so that
/// closing the hand joint by joint ([`crate::synthesis::close_hand`] on
/// [`crate::synthesis::default_active_joints`], the page's "Close hand") closes on it.
///
/// - **Half-closed hand**: every closing joint halfway from `q` to its limit in its
///   closing direction ([`crate::synthesis::close::closing_directions`]: the upper limit
///   for a DH hand; for a robot description the one its finger curls towards; the
///   planner's centring posture, [`crate::synthesis::planner::finger_centre`]); the other
///   joints at `q`. A robot description's `q` is first clamped into its limits, as
///   closing clamps it ([`crate::synthesis::close::closing_start`]).
/// - **Centre**: the centroid of the half-closed hand's link frame origins (every DH frame
///   origin after the finger bases, fingertips included): the middle of the cage the
///   curling links form, where they wrap around an object.
/// - **Axis** (`rotation`'s z): when the closing joints' axes agree (their mean, each
///   turned to agree with the sum so far, has length at least [`AXES_AGREE`]), the fingers
///   curl in parallel planes (human-like hands) and the axis is that mean: a cylinder lies
///   across the fingers, in a power grasp. Otherwise the fingers curl towards a common
///   centre (tripod hands) and the axis is the approach direction, from the wrist to the
///   centre. The object's x axis is perpendicular to the axis, towards the centre from the
///   wrist where that is defined.
/// - **Aperture** `r`: the mean distance of the half-closed fingertips from the axis through
///   the centre (the fingertips reach the surface about halfway through their closing).
///   Sphere radius `r`; cube side `2 r`; cylinder radius `r` and height `2 r` plus the
///   fingertips' spread along the axis. A hand whose fingertips do not spread (one finger,
///   no closing joint) gets `r` = 15 % of its reach
///   ([`crate::synthesis::planner::hand_size`]).
/// - **Clearance**: the solid may not touch the open hand (a link that starts inside blocks
///   its joint without a contact): every link at `q`, sampled at [`LINK_SAMPLES`] points,
///   must be outside it by 2 % of `r`, and so must a robot hand's link collision shapes
///   (which closing collides); otherwise the solid shrinks by 10 % until it is (at most
///   60 times: a hand closed around the centre keeps a tiny solid).
/// - **Another axis**: a cube or cylinder that had to shrink below [`SHRUNK`] of the
///   aperture (its axis runs through the open fingers) is tried with each of its other two
///   axes as its axis, and the largest of the three is kept.
/// - **Out of the palm**: a solid in a robot hand's palm shapes (the collision shapes of
///   its links that no joint moves) moves out along its outward normal where it is deepest
///   until it rests on the palm ([`against_palm`]); so does every candidate below.
/// - **Where the fingertips meet**: the hand is closed on that solid; when fewer than
///   three fingers touch it (all the moving ones, with fewer) or it gets fewer than three
///   contacts (a hand whose fingertips pass beside the cage's centroid), the solid moves
///   to where the fingertips' closing paths come nearest each other (or stays at the
///   centroid), sized so that the second, third, ... nearest path enters it
///   ([`PATH_ENTRY`]) and shrunk to clear the open hand, along each of its three axes;
///   the candidate whose closing reaches most (force closure at the default friction,
///   then fingers, then contacts) replaces it when it reaches more. Hands that pass
///   (every built-in hand) keep the centroid placement.
/// - **Against the palm**: when closing on the solid so placed does not reach force
///   closure and the hand has palm collision shapes (a robot description's links that no
///   joint moves), the solid is moved along its outward normal where it is nearest the
///   palm until it rests on it (a cube or cylinder also turned by 45, 22.5 and 67.5
///   degrees about the direction to the palm, then about each of its axes, [`PALM_TURNS`]:
///   which faces and edges the fingers meet decides whether they hold it); the first of
///   those placements whose closing (the palm touching is a contact there) reaches force
///   closure is taken. Fingers that curl towards the palm all push the solid the same
///   way: a power grasp holds it against the palm. Where no turn rests on the palm (the
///   open fingers are in it at every size, as the LEAP MJCF's finger bases), the turns
///   are tried where the solid is, each where the open hand clears it. The built-in hands
///   have no palm shapes.
///
/// Errors: `q` of the wrong length or non-finite (named `q`).
pub fn default_placement(model: &HandModel, pose: &Mat4, q: &[Real], shape: Shape) -> Result<Placement> {
    model.check_q(q, "q")?;
    let q = &closing_start(model, q);
    let h = HalfClosed::of(model, pose, q)?;
    let first = out_of_palm(model, pose, q, shape, h.cage_placement(model, pose, q, shape)?);
    h.converged(model, pose, q, shape, first)
}

/// What closing on a candidate placement reaches, compared in this order: force closure
/// (with the scene format's default friction), fingers in contact, contacts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
struct Reach {
    force_closure: bool,
    fingers: usize,
    contacts: usize,
}

/// Closing on `p` from `q` as the page's "Close hand" does; `None` when closing refuses it
/// (the candidate is then not taken); contacts the wrench space refuses count as not in
/// force closure.
fn reach(model: &HandModel, pose: &Mat4, q: &[Real], active: &[bool], shape: Shape, p: &Placement) -> Option<Reach> {
    use crate::analysis::wrench_space::{epsilon_l1, WrenchContact, WrenchOptions};
    let solid = p.solid(shape);
    let c = crate::synthesis::close_hand(model, pose, q, &solid, active, &crate::synthesis::CloseOptions::default())
        .ok()?;
    let force_closure = c.fingers_in_contact() >= 2 && {
        let cs: Vec<WrenchContact> = c
            .contacts
            .iter()
            .map(|k| WrenchContact { point: k.point, normal: solid.inward_normal(&k.point) })
            .collect();
        let mu = crate::scene::FrictionSpec::default().mu;
        epsilon_l1(&cs, &solid.center, mu, Some(solid.radius()), &WrenchOptions::default()).is_ok_and(|r| r.0)
    };
    Some(Reach { force_closure, fingers: c.fingers_in_contact(), contacts: c.contacts.len() })
}

/// `p` moved towards the palm (the collision shapes of the links no joint moves) until it
/// rests on it, `PALM_GAP` away from the nearest shape; `None` when the hand has no palm
/// shapes or the solid does not settle.
fn against_palm(model: &HandModel, pose: &Mat4, shape: Shape, p: &Placement) -> Option<Placement> {
    let gap = PALM_GAP * crate::synthesis::CloseOptions::default().contact_tolerance;
    let mut at = p.clone();
    for _ in 0..PALM_ITERATIONS {
        let nearest = nearest_palm(model, pose, &at.solid(shape))?;
        if (nearest.distance - gap).abs() <= gap {
            return Some(at);
        }
        // Along the object's outward normal where it is nearest the palm.
        at.center -= nearest.normal * (nearest.distance - gap);
    }
    None
}

/// The palm shape's hit nearest `solid` (within twice the hand's reach), by a detector of
/// the palm's shapes only; `None` when the hand has no palm shapes.
fn nearest_palm(model: &HandModel, pose: &Mat4, solid: &Solid) -> Option<PalmHit> {
    let opts = crate::synthesis::CloseOptions::default();
    let detector = crate::synthesis::collide::Detector::palm_only(model, solid, &opts).ok()?;
    detector.palm_hits(pose, 2.0 * hand_size(model)).into_iter().min_by(|a, b| a.distance.total_cmp(&b.distance))
}

/// `p` and, for a cube or a cylinder, `p` turned by the angles of [`PALM_TURNS`] about the
/// direction to the palm, then about each of the solid's axes (a cylinder's own axis
/// left out): which faces and edges the fingers meet decides whether they hold it.
fn palm_turns(model: &HandModel, pose: &Mat4, shape: Shape, p: &Placement) -> Vec<Placement> {
    let mut out = vec![p.clone()];
    if shape == Shape::Sphere || shape == Shape::Mesh {
        return out;
    }
    let Some(toward_palm) = nearest_palm(model, pose, &p.solid(shape)).and_then(|h| h.normal.try_normalize(1e-9))
    else {
        return out;
    };
    // About the direction to the palm first (the face against it stays), then about the
    // cube's own axes (a tilt: an edge or corner towards the palm).
    let axes = [
        toward_palm,
        p.rotation.column(0).into_owned(),
        p.rotation.column(1).into_owned(),
        p.rotation.column(2).into_owned(),
    ];
    let kept = if shape == Shape::Cylinder { &axes[..3] } else { &axes[..] };
    for axis in kept {
        for angle in PALM_TURNS {
            out.push(Placement {
                rotation: crate::math::axis_angle(axis, angle.to_radians()) * p.rotation,
                ..p.clone()
            });
        }
    }
    out
}

/// The turns (degrees) of a cube tried against the palm after its own orientation, about
/// each axis of [`palm_turns`].
const PALM_TURNS: [Real; 3] = [45.0, 22.5, 67.5];

/// `p`, or where [`against_palm`] moves it when it starts in the palm's shapes and the
/// open hand at `q` clears it there ([`clears_open_hand`]).
fn out_of_palm(model: &HandModel, pose: &Mat4, q: &[Real], shape: Shape, p: Placement) -> Placement {
    if !nearest_palm(model, pose, &p.solid(shape)).is_some_and(|h| h.distance < 0.0) {
        return p;
    }
    rest_on_palm(model, pose, q, shape, &p).unwrap_or(p)
}

/// `p` rested on the palm ([`against_palm`]) where the open hand at `q` clears it
/// ([`clears_open_hand`]), shrunk by [`SHRINK`] (at most [`PALM_SHRINKS`] times) while the
/// open fingers are in the way; `None` when no size fits between the palm and them.
fn rest_on_palm(model: &HandModel, pose: &Mat4, q: &[Real], shape: Shape, p: &Placement) -> Option<Placement> {
    let mut size = p.size.clone();
    for _ in 0..=PALM_SHRINKS {
        let sized = Placement { size: size.clone(), ..p.clone() };
        if let Some(rested) = against_palm(model, pose, shape, &sized) {
            if clears_open_hand(model, pose, q, shape, &rested) {
                return Some(rested);
            }
        }
        size.iter_mut().for_each(|x| *x *= SHRINK);
    }
    None
}

/// How many times [`rest_on_palm`] shrinks a solid (by [`SHRINK`]: down to about 0.35 of
/// its size).
const PALM_SHRINKS: usize = 10;

/// Whether the open hand at `q` leaves the solid `p` resting on the palm free: its links
/// (sampled segments) outside it by [`CLEARANCE`] of its radius, as the clearance step
/// requires, and no finger collision shape in it by more than closing's contact tolerance
/// (a finger's base shapes on the palm, as the LEAP's, may touch a solid on the palm:
/// closing then finds that contact).
fn clears_open_hand(model: &HandModel, pose: &Mat4, q: &[Real], shape: Shape, p: &Placement) -> bool {
    let solid = p.solid(shape);
    let need = CLEARANCE * solid_radius(shape, &p.size);
    let opts = crate::synthesis::CloseOptions::default();
    let Ok(open) = model.kinematics(pose, q) else { return false };
    let Ok(detector) = crate::synthesis::collide::Detector::new(model, &solid, &opts) else { return false };
    clearance(&open, model.fingers.len(), &solid) >= need && !detector.shapes_within(pose, q, -opts.contact_tolerance)
}

/// Moves of [`against_palm`] (one settles a sphere; a cube or cylinder turning its
/// nearest point takes a few).
const PALM_ITERATIONS: usize = 8;

/// [`against_palm`]'s gap from the palm, as a fraction of closing's contact tolerance: the
/// palm then touches within the tolerance.
const PALM_GAP: Real = 0.5;

/// The nearest point to `c` of the polyline `path`.
fn nearest_on(path: &[Vec3], c: &Vec3) -> Vec3 {
    let mut best = path.first().copied().unwrap_or(*c);
    for w in path.windows(2) {
        let d = w[1] - w[0];
        let len2 = d.norm_squared();
        let t = if len2 > 0.0 { ((c - w[0]).dot(&d) / len2).clamp(0.0, 1.0) } else { 0.0 };
        let p = w[0] + d * t;
        if (p - c).norm() < (best - c).norm() {
            best = p;
        }
    }
    best
}

/// Cyclic permutations of a frame's columns (right-handed still): the same frame with its
/// x, then its y axis as the object's axis.
fn turned_frames(r: &Mat3) -> [Mat3; 2] {
    let col = |k: usize| r.column(k).into_owned();
    [Mat3::from_columns(&[col(1), col(2), col(0)]), Mat3::from_columns(&[col(2), col(0), col(1)])]
}

/// A default solid shrunk below this fraction of the hand's aperture to clear the open
/// hand is tried along its other axes too ([`default_placement`]); no solid placed where
/// the closing paths meet starts smaller.
const SHRUNK: Real = 0.25;

/// The radius of a default solid of `size` (sphere and cylinder radius, half a cube's side).
fn solid_radius(shape: Shape, size: &[Real]) -> Real {
    match shape {
        Shape::Cube => 0.5 * size.first().copied().unwrap_or(0.0),
        _ => size.first().copied().unwrap_or(0.0),
    }
}

/// The default size of a `shape` placed at `center` with `rotation` (`world_from_object`)
/// by the hand `model` at `pose`, open at `q`: as [`default_placement`], with the aperture
/// measured about `center` and perpendicular to the object's z axis, and the same
/// clearance from the open hand (a robot description's `q` clamped into its limits first).
/// Errors: `q` of the wrong length or non-finite.
pub fn default_size(
    model: &HandModel,
    pose: &Mat4,
    q: &[Real],
    shape: Shape,
    center: &Vec3,
    rotation: &Mat3,
) -> Result<Vec<Real>> {
    model.check_q(q, "q")?;
    let q = &closing_start(model, q);
    HalfClosed::of(model, pose, q)?.fitted_size(model, pose, q, shape, center, rotation)
}

/// The half-closed hand of [`default_placement`]: its fingertips, link frame origins and
/// mean closing axis.
struct HalfClosed {
    tips: Vec<Vec3>,
    /// Every DH frame origin after the finger bases (fingertips included).
    cage: Vec<Vec3>,
    /// Unit; `None` when the closing axes do not agree (or no joint closes).
    axis: Option<Vec3>,
    /// The closing joints ([`default_active_joints`] at `q`; `q` order).
    active: Vec<bool>,
    /// Each joint's closing direction at `q` (`q` order, [`closing_directions`]).
    directions: Vec<Real>,
}

impl HalfClosed {
    fn of(model: &HandModel, pose: &Mat4, q: &[Real]) -> Result<Self> {
        model.check_q(q, "q")?;
        let active = default_active_joints(model, pose, q)?;
        let directions = closing_directions(model, pose, q)?;
        let q_half = half_closed(model, q, &active, &directions);
        let kin = model.kinematics(pose, &q_half)?;
        // The mean closing axis, each axis turned to agree with the sum so far.
        let mut axis = Vec3::zeros();
        let mut closing = 0;
        let mut e = 0;
        for (f, finger) in model.fingers.iter().enumerate() {
            for (j, link) in finger.links.iter().enumerate() {
                if active.get(model.q_index(e)).copied().unwrap_or(false) {
                    if let Some(frame) = kin.frames.get(f).and_then(|fr| fr.get(j)) {
                        let a = (rotation(frame) * link.axis).normalize();
                        axis += if axis.dot(&a) < 0.0 { -a } else { a };
                        closing += 1;
                    }
                }
                e += 1;
            }
        }
        // Axes are unit (normalised: some built-in bases are orthonormal to a few digits).
        let agree = closing > 0 && axis.norm() >= AXES_AGREE * closing as Real;
        let axis = if agree { axis.try_normalize(1e-9) } else { None };
        let cage = (0..model.fingers.len()).flat_map(|f| kin.joint_positions(f).into_iter().skip(1)).collect();
        Ok(HalfClosed { tips: kin.fingertips(), cage, axis, active, directions })
    }

    /// The placement from the half-closed cage (see [`default_placement`]).
    fn cage_placement(&self, model: &HandModel, pose: &Mat4, q: &[Real], shape: Shape) -> Result<Placement> {
        let center = self.cage.iter().fold(Vec3::zeros(), |a, b| a + b) / self.cage.len().max(1) as Real;
        let toward = center - translation(pose);
        let z = match self.axis {
            Some(a) => a,
            None => toward.try_normalize(1e-9).unwrap_or_else(|| rotation(pose).column(2).into_owned()),
        };
        let x = (toward - z * z.dot(&toward))
            .try_normalize(1e-9)
            .or_else(|| z.cross(&Vec3::x()).try_normalize(1e-9))
            .unwrap_or_else(|| z.cross(&Vec3::y()).normalize());
        let rotation = Mat3::from_columns(&[x, z.cross(&x), z]);
        let size = self.fitted_size(model, pose, q, shape, &center, &rotation)?;
        // A cylinder or cube along the chosen axis can run through the open fingers
        // themselves (a robot hand whose fingers spread sideways, or whose axes disagree and
        // leave the approach direction) and shrink to almost nothing before it clears them:
        // the object's two other axes are tried as its axis then, and the largest solid is
        // kept.
        if shape != Shape::Sphere && solid_radius(shape, &size) < SHRUNK * self.aperture(model, &center, &z) {
            let (mut best, mut best_size) = (rotation, size);
            for turned in turned_frames(&rotation) {
                let other = self.fitted_size(model, pose, q, shape, &center, &turned)?;
                if solid_radius(shape, &other) > solid_radius(shape, &best_size) {
                    (best, best_size) = (turned, other);
                }
            }
            return Ok(Placement { center, size: best_size, rotation: best });
        }
        Ok(Placement { center, size, rotation })
    }

    /// Each finger's fingertip path while the hand closes on nothing: every closing joint
    /// stepped as [`crate::synthesis::close_hand`] steps it (in its closing direction),
    /// until the step would leave its limits. A finger that no joint moves has a path of
    /// one point.
    fn closing_paths(&self, model: &HandModel, pose: &Mat4, q: &[Real]) -> Result<Vec<Vec<Vec3>>> {
        let step = crate::synthesis::CloseOptions::default().step;
        let steps: Vec<usize> = q
            .iter()
            .zip(self.active.iter().zip(&self.directions))
            .zip(&model.limits)
            .map(|((&x, (&a, &d)), &l)| {
                let room = d * (closing_limit(l, d) - x);
                if a && room >= step {
                    // The step that would leave the limits is not taken.
                    ((room / step).floor() as usize).min(MAX_PATH_STEPS)
                } else {
                    0
                }
            })
            .collect();
        let n = steps.iter().copied().max().unwrap_or(0);
        let mut paths = vec![Vec::with_capacity(n + 1); model.fingers.len()];
        for s in 0..=n {
            let qs: Vec<Real> = q
                .iter()
                .zip(&steps)
                .zip(&self.directions)
                .map(|((&x, &m), &d)| x + d * step * s.min(m) as Real)
                .collect();
            for (path, tip) in paths.iter_mut().zip(model.kinematics(pose, &qs)?.fingertips()) {
                if path.last().is_none_or(|p: &Vec3| (p - tip).norm() > 0.0) {
                    path.push(tip);
                }
            }
        }
        Ok(paths)
    }

    /// `first` unless closing on it touches fewer than three fingers (all the moving
    /// fingers of a hand with fewer) or makes fewer than three contacts: then the solid is
    /// centred where the fingertips' closing paths come nearest to each other and sized so
    /// that two, three, ... of those paths enter it (and the open hand clears it), along
    /// `first`'s axis or its other two; the candidate closing reaches most ([`Reach`]) is
    /// kept, `first` when none reaches more. When the one kept is not in force closure
    /// and the hand has palm shapes, the same solid rested on the palm ([`against_palm`])
    /// replaces it if closing on it reaches force closure.
    fn converged(
        &self,
        model: &HandModel,
        pose: &Mat4,
        q: &[Real],
        shape: Shape,
        first: Placement,
    ) -> Result<Placement> {
        let paths: Vec<Vec<Vec3>> = self.closing_paths(model, pose, q)?.into_iter().filter(|p| p.len() > 1).collect();
        if paths.len() < 2 {
            return Ok(first);
        }
        let Some(first_reach) = reach(model, pose, q, &self.active, shape, &first) else { return Ok(first) };
        let passes = first_reach.fingers >= paths.len().min(3) && first_reach.contacts >= 3;
        let (mut best, mut best_reach) = (first.clone(), first_reach);
        if !passes {
            (best, best_reach) = self.where_paths_meet(model, pose, q, shape, &paths, first, first_reach)?;
        }
        if best_reach.force_closure {
            return Ok(best);
        }
        // Fingers that all push the solid the same way (towards the palm) hold it only
        // with the palm behind it: rested on the palm, the candidate is taken when the
        // closing then reaches force closure.
        let turns = palm_turns(model, pose, shape, &best);
        for turned in &turns {
            let Some(rested) = rest_on_palm(model, pose, q, shape, turned) else { continue };
            if let Some(r) = reach(model, pose, q, &self.active, shape, &rested).filter(|r| r.force_closure) {
                if r > best_reach {
                    return Ok(rested);
                }
            }
        }
        // Where it cannot rest on the palm (the LEAP MJCF's finger bases stand in front of
        // it), turned where it is, when the open hand clears it there.
        for turned in turns.iter().skip(1).filter(|t| clears_open_hand(model, pose, q, shape, t)) {
            if let Some(r) = reach(model, pose, q, &self.active, shape, turned).filter(|r| r.force_closure) {
                if r > best_reach {
                    return Ok(turned.clone());
                }
            }
        }
        Ok(best)
    }

    /// The candidates of [`Self::converged`] for a `first` that does not pass: centred
    /// where the closing `paths` come nearest to each other or at `first`'s centre, sized
    /// so that two, three, ... paths enter them, along each of `first`'s axes; the best
    /// by [`Reach`] with what it reaches (`first` and `first_reach` when none reaches more).
    #[allow(clippy::too_many_arguments)]
    fn where_paths_meet(
        &self,
        model: &HandModel,
        pose: &Mat4,
        q: &[Real],
        shape: Shape,
        paths: &[Vec<Vec3>],
        first: Placement,
        first_reach: Reach,
    ) -> Result<(Placement, Reach)> {
        let mut best_reach = first_reach;
        // Where the paths converge: alternately the nearest point of each path and their mean.
        let mut center = first.center;
        for _ in 0..CONVERGE_ITERATIONS {
            let near: Vec<Vec3> = paths.iter().map(|p| nearest_on(p, &center)).collect();
            center = near.iter().fold(Vec3::zeros(), |a, b| a + b) / near.len() as Real;
        }
        let mut d: Vec<Real> = paths.iter().map(|p| (nearest_on(p, &center) - center).norm()).collect();
        d.sort_by(Real::total_cmp);
        let mut frames = vec![first.rotation];
        if shape != Shape::Sphere {
            frames.extend(turned_frames(&first.rotation));
        }
        let first_axis: Vec3 = first.rotation.column(2).into_owned();
        let centers = [center, first.center];
        let mut best = first;
        for (c, &dk) in centers.iter().flat_map(|c| d.iter().skip(1).map(move |dk| (c, dk))) {
            // Paths that meet at the centre itself would leave a speck.
            let r0 = PATH_ENTRY * dk.max(SHRUNK * self.aperture(model, c, &first_axis));
            for rotation in &frames {
                let size = self.fitted_size_from(r0, model, pose, q, shape, c, rotation)?;
                let candidate = out_of_palm(model, pose, q, shape, Placement { center: *c, size, rotation: *rotation });
                if let Some(r) = reach(model, pose, q, &self.active, shape, &candidate) {
                    if r > best_reach {
                        (best, best_reach) = (candidate, r);
                    }
                }
            }
        }
        Ok((best, best_reach))
    }

    /// The aperture radius about the axis through `center` along unit `z`: the mean
    /// distance of the half-closed fingertips from it (15 % of the hand's reach when they
    /// do not spread).
    fn aperture(&self, model: &HandModel, center: &Vec3, z: &Vec3) -> Real {
        let n = self.tips.len().max(1) as Real;
        let radial = |p: &Vec3| {
            let d = p - center;
            (d - z * z.dot(&d)).norm()
        };
        let r = self.tips.iter().map(radial).sum::<Real>() / n;
        let reach = hand_size(model);
        if r.is_nan() || r <= 0.02 * reach {
            0.15 * reach
        } else {
            r
        }
    }

    /// The aperture-sized solid about `center`, shrunk until the open hand clears it.
    fn fitted_size(
        &self,
        model: &HandModel,
        pose: &Mat4,
        q: &[Real],
        shape: Shape,
        center: &Vec3,
        rotation: &Mat3,
    ) -> Result<Vec<Real>> {
        let r0 = self.aperture(model, center, &rotation.column(2).into_owned());
        self.fitted_size_from(r0, model, pose, q, shape, center, rotation)
    }

    /// The solid of radius `r0` about `center`, shrunk until the open hand clears it.
    #[allow(clippy::too_many_arguments)]
    fn fitted_size_from(
        &self,
        r0: Real,
        model: &HandModel,
        pose: &Mat4,
        q: &[Real],
        shape: Shape,
        center: &Vec3,
        rotation: &Mat3,
    ) -> Result<Vec<Real>> {
        if shape == Shape::Mesh {
            return Err(crate::error::Error::field(
                "object.shape",
                "a mesh object is placed by its center, rotation and scale, not by default",
            ));
        }
        let z: Vec3 = rotation.column(2).into_owned();
        let along: Vec<Real> = self.tips.iter().map(|p| z.dot(&(p - center))).collect();
        let spread = along.iter().fold(Real::NEG_INFINITY, |m, &v| m.max(v))
            - along.iter().fold(Real::INFINITY, |m, &v| m.min(v));
        let mut r = r0;
        let size_of = |r: Real| match shape {
            Shape::Sphere => vec![r],
            Shape::Cube => vec![2.0 * r; 3],
            Shape::Cylinder => vec![r, 2.0 * r + spread.max(0.0)],
            // Refused above.
            Shape::Mesh => vec![1.0],
        };
        let open = model.kinematics(pose, q)?;
        let mut solid = Solid { shape, center: *center, size: size_of(r), rotation: *rotation, mesh: None };
        let need = CLEARANCE * r;
        let close_opts = crate::synthesis::CloseOptions::default();
        // A robot hand's links close by their collision shapes: those must clear it too.
        let shapes_clear = |solid: &Solid| -> Result<bool> {
            let detector = crate::synthesis::collide::Detector::new(model, solid, &close_opts)?;
            Ok(!detector.shapes_within(pose, q, need))
        };
        for _ in 0..60 {
            if clearance(&open, model.fingers.len(), &solid) >= need && shapes_clear(&solid)? {
                break;
            }
            r *= SHRINK;
            solid.size = size_of(r);
        }
        Ok(solid.size)
    }
}

/// The smallest signed distance from `solid` of the links of the hand at `kin`
/// (negative when a link is inside), sampled at [`LINK_SAMPLES`] points per link.
fn clearance(kin: &HandKinematics, fingers: usize, solid: &Solid) -> Real {
    let mut d = Real::INFINITY;
    for f in 0..fingers {
        let pts = kin.joint_positions(f);
        for w in pts.windows(2) {
            for i in 0..=LINK_SAMPLES {
                let t = i as Real / LINK_SAMPLES as Real;
                d = d.min(solid.signed_distance(&(w[0] + (w[1] - w[0]) * t)));
            }
        }
        if let [only] = pts.as_slice() {
            d = d.min(solid.signed_distance(only));
        }
    }
    d
}
