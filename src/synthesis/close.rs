//! Closing the hand on a solid (`SGcloseHand`): step the active joints until their
//! links touch the object or reach their limits, and collect the contacts.
//!
//! **Joint closing** (the toolbox's): in each sweep, finger by finger and joint by joint,
//! every active joint `k` is moved by `step` (times its closing direction, see
//! [`closing_directions`]: `+1` for every DH hand). If the new value would leave the joint's
//! limits the joint is deactivated without moving. Otherwise the hand moves and contact
//! detection runs on that finger; when links hit, the joints `0..=m` of the finger are
//! deactivated (`m` the most distal link hit) and every entering hit becomes a
//! hard-finger contact `(finger, link, alpha)` (an identical one is not added twice).
//! The sweeps stop when no joint is active, or after `max_sweeps`.
//!
//! **Synergy closing** (an option): the posture follows `q = q0 + S z` with `z` advanced
//! by `dz` every sweep. A joint stops when a link it moves touches the object (the same
//! "proximal joints of the finger" rule) or when the synergy would take it out of its
//! limits (it stays at the limit); stopped joints keep their value while the others go
//! on following `q0 + S z`, so after the first contact the posture leaves the synergy
//! subspace (as an adaptive/compliant synergy closure does). Stops when every joint has
//! stopped, when no joint moves any more, or after `max_sweeps`.
//!
//! The object is any [`Solid`], a triangle mesh included (`"shape": "mesh"`): the link
//! tests of [`super::contact`] find where a link's segment enters its surface, and the
//! contacts' normals are the mesh's inward surface normals ([`crate::objects::inward_normal`]).
//!
//! Limits: the interval `[min, max]` of each joint is taken in order (an interval given
//! inverted, as two joints of the toolbox's human24, is read as `[max, min]`).
//!
//! **Robot descriptions** (URDF/MJCF, [`is_robot_description`]): the sign of a joint's
//! flexion is the file's choice (the Barrett's fingers close towards negative angles), so
//! each joint closes in the direction that brings its finger towards the grasp
//! ([`closing_directions`]), and closing starts from the posture clamped into the
//! limits ([`closing_start`]). The DH hands close as the toolbox does.
//!
//! **The palm**: the collision shapes of the links no joint moves do not close, but where
//! one touches the object when closing ends (within `contact_tolerance`, or pressed into
//! it) it is a contact too, on that link ([`FoundContact::palm`]; its rows of `J` are
//! zero): a power grasp holds the object between the fingers and the palm.

use super::collide::{Detector, Hit, PalmHit};
use super::contact::ContactOptions;
use crate::error::{Error, Result};
use crate::kinematics::{HandModel, JacobianConvention};
use crate::math::{rotation, translation, Mat, Mat4, Real, Vec3};
use crate::scene::{ContactPlace, ContactSpec, ContactType, Scene, Solid};

/// Settings of closing.
#[derive(Debug, Clone, PartialEq)]
pub struct CloseOptions {
    /// Joint step per sweep (rad; joint closing). Toolbox: 0.1. A negative step closes
    /// the other way.
    pub step: Real,
    /// Upper bound on the sweeps (toolbox: `count <= 1000`, i.e. at most 1001 sweeps).
    pub max_sweeps: usize,
    /// Contact detection (margin).
    pub contact: ContactOptions,
    /// When a step makes a new contact, bisect that step this many times to find the
    /// joint value at which the link just touches (0 = none, as the toolbox, whose links
    /// go up to one step into the object). Segment contacts only: a collision shape's
    /// step is always bisected (see `contact_tolerance`).
    pub refine_bisections: usize,
    /// Close a robot hand's links by their collision geometry where they have it
    /// ([`super::collide`]); `false`: every link by its segment, as the toolbox.
    pub collision_geometry: bool,
    /// The penetration (mm) at which a collision shape's first touch is accepted: the
    /// step that makes it touch is bisected until the shape is in the object by at most
    /// this much (at most 60 bisections).
    pub contact_tolerance: Real,
}

impl Default for CloseOptions {
    fn default() -> Self {
        CloseOptions {
            step: 0.1,
            max_sweeps: 1001,
            contact: ContactOptions::default(),
            refine_bisections: 0,
            collision_geometry: true,
            contact_tolerance: 1e-3,
        }
    }
}

impl CloseOptions {
    /// Checks the settings; errors name the field.
    pub fn validate(&self, solid: &Solid) -> Result<()> {
        if !(self.step.is_finite() && self.step != 0.0 && self.step.abs() <= std::f64::consts::PI) {
            return Err(Error::field("step", format!("must be a non-zero angle of at most pi, got {}", self.step)));
        }
        if self.max_sweeps == 0 || self.max_sweeps > 100_000 {
            return Err(Error::field("max_sweeps", format!("must be in 1..=100000, got {}", self.max_sweeps)));
        }
        if self.refine_bisections > 60 {
            return Err(Error::field("refine_bisections", "at most 60"));
        }
        if !(self.contact_tolerance.is_finite() && self.contact_tolerance > 0.0) {
            return Err(Error::field(
                "contact_tolerance",
                format!("must be a positive length, got {}", self.contact_tolerance),
            ));
        }
        self.contact.validate(solid)
    }
}

/// A contact found while closing (hard finger).
#[derive(Debug, Clone, PartialEq)]
pub struct FoundContact {
    pub finger: usize,
    pub link: usize,
    /// Fraction along the link's DH `a` (the scene's `alpha`; 0 for a collision shape's).
    pub alpha: Real,
    /// The contact point (world frame) at the final posture.
    pub point: Vec3,
    /// A collision shape's contact: the named link and the point in its frame (mm), the
    /// scene's `{"link": NAME, "point": [..]}`.
    pub named: Option<(String, Vec3)>,
    /// A collision shape's contact: the object's unit inward normal where it touched.
    pub normal: Option<Vec3>,
    /// A collision shape's contact: the shape's index among the hand's shapes.
    pub shape: Option<usize>,
    /// A contact on a link no joint moves (the palm): `finger` and `link` are 0 and mean
    /// nothing, `named` names the link.
    pub palm: bool,
}

/// Why closing stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// Every joint stopped (contact or limit).
    AllStopped,
    /// Synergy closing: no joint moves any more.
    NoMotion,
    /// `max_sweeps` reached.
    MaxSweeps,
}

/// The result of closing.
#[derive(Debug, Clone, PartialEq)]
pub struct Closure {
    /// Final posture (nq).
    pub q: Vec<Real>,
    /// Contacts in the order found.
    pub contacts: Vec<FoundContact>,
    /// Sweeps done.
    pub sweeps: usize,
    pub stop: StopReason,
    /// `(finger, link)` of links that were blocked because they started inside the object
    /// (no contact added for them).
    pub blocked_inside: Vec<(usize, usize)>,
}

impl Closure {
    /// The contacts as scene contacts (hard finger, `link`/`alpha`).
    pub fn contact_specs(&self) -> Vec<ContactSpec> {
        self.contacts
            .iter()
            .map(|c| ContactSpec {
                finger: c.finger,
                place: match &c.named {
                    Some((link, point)) => ContactPlace::Named { link: link.clone(), point: *point },
                    None => ContactPlace::Link { link: c.link, alpha: c.alpha },
                },
                kind: ContactType::HardFinger,
            })
            .collect()
    }

    /// How many distinct fingers touch the object (the palm is none).
    pub fn fingers_in_contact(&self) -> usize {
        let mut f: Vec<usize> = self.contacts.iter().filter(|c| !c.palm).map(|c| c.finger).collect();
        f.sort_unstable();
        f.dedup();
        f.len()
    }
}

/// The default closing joints of a hand: a joint closes when its axis is parallel to the
/// axis of an adjacent joint of the same finger (a flexion pair), and a one-joint finger's
/// joint closes; the other joints (abduction/spread/rotation joints, whose axis is
/// perpendicular to their neighbours') keep their value. Axes are taken at the posture
/// `q` with the wrist at `pose`. This reproduces the toolbox's planner masks of the
/// Paradigmatic, 3Fingered, DLR and Modular hands (e.g. `[1 1 0 1 1 0 1 1]` for
/// 3Fingered, `[0 1 1 0 | 0 1 1 1 ...]` for Paradigmatic) and extends them to any hand.
/// The flags are in `q` order (through [`HandModel::q_map`]), as [`close_hand`] reads them.
pub fn default_active_joints(model: &HandModel, pose: &Mat4, q: &[Real]) -> Result<Vec<bool>> {
    let kin = model.kinematics(pose, q)?;
    let mut active = vec![false; model.nq()];
    let mut e = 0;
    for (fi, f) in model.fingers.iter().enumerate() {
        let frames = kin.frames.get(fi).ok_or_else(|| Error::numerical("closing", "missing finger frames"))?;
        // Normalised: some built-in bases are orthonormal to a few digits only (DLR).
        let axes: Vec<Vec3> = f.links.iter().zip(frames).map(|(l, fr)| (rotation(fr) * l.axis).normalize()).collect();
        let n = axes.len();
        let parallel = |a: &Vec3, b: &Vec3| a.cross(b).norm() <= PARALLEL_TOL;
        for k in 0..n {
            let prev = k > 0 && parallel(&axes[k], &axes[k - 1]);
            let next = k + 1 < n && parallel(&axes[k], &axes[k + 1]);
            if let Some(flag) = active.get_mut(model.q_index(e)) {
                *flag = n == 1 || prev || next;
            }
            e += 1;
        }
    }
    Ok(active)
}

/// Whether `model` is a robot description (imported from URDF or MJCF): it names its
/// joints, which no DH hand does.
pub fn is_robot_description(model: &HandModel) -> bool {
    !model.joint_names.is_empty()
}

/// The posture closing starts from: a robot description's `q` clamped into its joint
/// limits (a description's zero may lie outside them, as the Allegro thumb's rotation,
/// and a joint outside its limits could not move), a DH hand's `q` as given (the
/// toolbox's).
pub fn closing_start(model: &HandModel, q: &[Real]) -> Vec<Real> {
    if !is_robot_description(model) {
        return q.to_vec();
    }
    q.iter()
        .zip(model.limits.iter().map(|&l| Some(ordered(l))).chain(std::iter::repeat(None)))
        .map(|(&x, l)| match l {
            Some((lo, _)) if x < lo => lo,
            Some((_, hi)) if x > hi => hi,
            _ => x,
        })
        .collect()
}

/// The direction (`+1` or `-1`, nq values in `q` order) in which each joint closes at the
/// posture `q` with the wrist at `pose`: a joint's step is `direction * step`.
///
/// A DH hand closes every joint by `+step` (the toolbox's convention: its hands flex
/// towards positive angles). A robot description's flexion sign is its file's choice, so
/// the direction is taken from the kinematics. The grasp centre `c` is the centroid of the
/// fingertips and the palm (the mean of the finger bases). The points a joint moves are
/// the frame origins after it in its finger (fingertip included) and the centres of the
/// collision shapes of the links it carries (a finger whose last joint sits at its leaf
/// moves its fingertip's shapes only). The joint closes in the sign that makes them
/// approach `c`, i.e. that decreases `sum |p - c|^2`: the sign of
/// `cos = -sum v(p) . (p - c) / sum |v(p)| |p - c|`, `v(p)` the velocity of `p` per unit
/// of the joint. The centre lies between the fingertips, towards the palm, so this is the
/// sign of curling the finger in whatever sign the file gives its flexion.
///
/// When `|cos|` is below [`DECISIVE`] the points move nearly perpendicular to the way to
/// `c`: a flat open hand (the Barrett's fingers at zero, straight in the palm's plane) is
/// mirror-symmetric about its plane as far as its joint frames go, and they do not tell the
/// palm's side. The joint then closes towards its farther limit from `q` (a finger flexes
/// farther than it extends: the Barrett's `[-2.44, 0]` from 0 closes by `-step`), and by
/// `+step` when both are as far.
pub fn closing_directions(model: &HandModel, pose: &Mat4, q: &[Real]) -> Result<Vec<Real>> {
    model.check_q(q, "q")?;
    let nq = model.nq();
    if !is_robot_description(model) {
        return Ok(vec![1.0; nq]);
    }
    if model.limits.len() != nq {
        return Err(Error::field("hand.limits", format!("expected {nq} joint limits, got {}", model.limits.len())));
    }
    let kin = model.kinematics(pose, q)?;
    let tips = kin.fingertips();
    let bases: Vec<Vec3> = kin.frames.iter().filter_map(|fr| fr.first().map(translation)).collect();
    if tips.is_empty() || bases.is_empty() {
        return Ok(vec![1.0; nq]);
    }
    let palm = bases.iter().fold(Vec3::zeros(), |a, b| a + b) / bases.len() as Real;
    let centre = tips.iter().fold(palm, |a, b| a + b) / (tips.len() + 1) as Real;
    // The moving points, each with the finger link that carries it.
    let mut points: Vec<(usize, usize, Vec3)> = vec![];
    for (f, finger) in model.fingers.iter().enumerate() {
        let origins = kin.joint_positions(f);
        points.extend((1..=finger.n_joints()).filter_map(|i| Some((f, i - 1, *origins.get(i)?))));
    }
    for (i, nl) in model.links.iter().enumerate() {
        let (Some((f, l)), Some(frame)) = (nl.attach, kin.named_link_frame(model, i)) else { continue };
        for g in &nl.collision {
            let local = g
                .hull
                .as_ref()
                .filter(|h| !h.is_empty())
                .map_or(Vec3::zeros(), |h| h.iter().fold(Vec3::zeros(), |a, b| a + b) / h.len() as Real);
            points.push((f, l, (frame * g.origin * local.push(1.0)).xyz()));
        }
    }
    // Per joint: sum of v . (p - c) and of |v| |p - c|.
    let mut score = vec![(0.0, 0.0); nq];
    for (f, link, p) in points {
        let to_p = p - centre;
        for (col, v, _) in kin.point_jacobian_columns_with(model, f, link, &p, JacobianConvention::Derivative) {
            if let Some(s) = score.get_mut(col) {
                s.0 -= v.dot(&to_p);
                s.1 += v.norm() * to_p.norm();
            }
        }
    }
    Ok(score
        .into_iter()
        .zip(q.iter().zip(&model.limits))
        .map(|((s, scale), (&x, &l))| {
            if scale > 0.0 && s.abs() >= DECISIVE * scale {
                s.signum()
            } else {
                let (lo, hi) = ordered(l);
                if x - lo > hi - x {
                    -1.0
                } else {
                    1.0
                }
            }
        })
        .collect())
}

/// The smallest `|cos|` (see [`closing_directions`]) at which the posture decides a
/// robot joint's closing direction: the points' motion at least about 11.5 degrees away
/// from perpendicular to the way to the grasp centre. The bundled hands' closing joints
/// give 0.35-1 where the finger is flexed or bent towards the palm, at most 0.1 where it is
/// straight in the palm's plane (the fingers at zero, the Barrett's middle joints).
pub const DECISIVE: Real = 0.2;

/// Two joint axes count as parallel when the sine of their angle is at most this.
pub const PARALLEL_TOL: Real = 1e-6;

fn ordered(l: (Real, Real)) -> (Real, Real) {
    (l.0.min(l.1), l.0.max(l.1))
}

/// The end of the joint interval `limits` (either order) that a joint stepping in
/// `direction` (`+1` or `-1`) closes towards.
pub fn closing_limit(limits: (Real, Real), direction: Real) -> Real {
    let (lo, hi) = ordered(limits);
    if direction > 0.0 {
        hi
    } else {
        lo
    }
}

/// The half-closed posture: every `active` joint of `q` halfway to its [`closing_limit`]
/// in `directions` (nq each, `q` order), the others as they are. The placement of default
/// objects and the planner's finger centre are taken there.
pub fn half_closed(model: &HandModel, q: &[Real], active: &[bool], directions: &[Real]) -> Vec<Real> {
    q.iter()
        .zip(active.iter().zip(directions))
        .zip(&model.limits)
        .map(|((&x, (&a, &d)), &l)| if a { x + 0.5 * (closing_limit(l, d) - x) } else { x })
        .collect()
}

fn check_inputs(model: &HandModel, q0: &[Real], solid: &Solid, opts: &CloseOptions) -> Result<()> {
    model.check_q(q0, "q")?;
    if model.limits.len() != model.nq() {
        return Err(Error::field(
            "hand.limits",
            format!("expected {} joint limits, got {}", model.nq(), model.limits.len()),
        ));
    }
    opts.validate(solid)
}

/// Whether a hit is new: on a link the step moved (`>= from`), not inside, and not a
/// contact already found (the same shape, or the same link and alpha of a segment).
fn is_fresh(h: &Hit, f: usize, from: usize, contacts: &[FoundContact]) -> bool {
    h.link >= from
        && !h.starts_inside
        && !contacts.iter().any(|c| {
            c.finger == f
                && match &h.shape {
                    Some(s) => c.shape == Some(s.id),
                    None => c.shape.is_none() && c.link == h.link && c.alpha == h.alpha,
                }
        })
}

/// Adds the entering hits as contacts (no duplicates); returns the most distal link hit.
fn record_hits(
    model: &HandModel,
    hits: &[Hit],
    finger: usize,
    tolerance: Real,
    contacts: &mut Vec<FoundContact>,
    blocked: &mut Vec<(usize, usize)>,
) -> Option<usize> {
    let mut m = None;
    for h in hits {
        m = Some(m.map_or(h.link, |x: usize| x.max(h.link)));
        // A shape deeper in than the tolerance that no bisection placed (a link that did
        // not move, in the object from the start) is blocked like a segment inside.
        let deep = h.shape.as_ref().is_some_and(|s| s.depth > tolerance);
        if h.starts_inside || (deep && is_fresh(h, finger, 0, contacts)) {
            if !blocked.contains(&(finger, h.link)) {
                blocked.push((finger, h.link));
            }
            continue;
        }
        if !is_fresh(h, finger, 0, contacts) {
            continue;
        }
        let named = h.shape.as_ref().and_then(|s| Some((model.links.get(s.named)?.name.clone(), s.link_point)));
        contacts.push(FoundContact {
            finger,
            link: h.link,
            alpha: h.alpha,
            point: h.point,
            named,
            normal: h.shape.as_ref().map(|s| s.normal),
            shape: h.shape.as_ref().map(|s| s.id),
            palm: false,
        });
    }
    m
}

/// The palm's contacts where closing ended: every palm shape within `tolerance` of the
/// object or in it ([`Detector::palm_hits`]), at the object's surface point with its
/// inward normal.
fn palm_contacts(model: &HandModel, det: &Detector, pose: &Mat4, tolerance: Real) -> Vec<FoundContact> {
    det.palm_hits(pose, tolerance)
        .into_iter()
        .filter_map(|PalmHit { id, named, point, link_point, normal, .. }| {
            Some(FoundContact {
                finger: 0,
                link: 0,
                alpha: 0.0,
                point,
                named: Some((model.links.get(named)?.name.clone(), link_point)),
                normal: Some(normal),
                shape: Some(id),
                palm: true,
            })
        })
        .collect()
}

/// What [`refine`] needs besides the finger and its move.
#[derive(Clone, Copy)]
struct Refine<'a> {
    det: &'a Detector<'a>,
    pose: &'a Mat4,
    opts: &'a CloseOptions,
    /// Whether segment hits are bisected too (`refine_bisections`; joint closing only).
    segments: bool,
}

/// The smallest fraction `t` of a move (`posture(t)`, `t` in `(0, 1]`) at which finger
/// `f` has a fresh hit (`hits` at `t = 1` has one), by bisection: for collision shapes
/// until the fresh shapes penetrate by at most `contact_tolerance` (at most 60 halvings),
/// for segments `refine_bisections` halvings (when `segments`). Returns `t` and the hits there; a fresh shape
/// still deeper than the tolerance at the end was inside before the move (`starts_inside`).
fn refine(
    ctx: &Refine,
    f: usize,
    from: usize,
    contacts: &[FoundContact],
    hits: Vec<Hit>,
    posture: &mut dyn FnMut(Real) -> Vec<Real>,
) -> (Real, Vec<Hit>) {
    let Refine { det, pose, opts, segments } = *ctx;
    let fresh = |hs: &[Hit]| hs.iter().any(|h| is_fresh(h, f, from, contacts));
    let too_deep = |hs: &[Hit]| {
        hs.iter().any(|h| {
            is_fresh(h, f, from, contacts) && h.shape.as_ref().is_some_and(|s| s.depth > opts.contact_tolerance)
        })
    };
    let any_shape = hits.iter().any(|h| h.shape.is_some() && is_fresh(h, f, from, contacts));
    let seg_rounds = if segments { opts.refine_bisections } else { 0 };
    let rounds = if any_shape { seg_rounds.max(60) } else { seg_rounds };
    if rounds == 0 || !fresh(&hits) {
        return (1.0, hits);
    }
    let (mut a, mut b) = (0.0, 1.0);
    let mut best = hits;
    for round in 0..rounds {
        if any_shape && round >= seg_rounds && !too_deep(&best) {
            break;
        }
        let t = 0.5 * (a + b);
        let h = det.finger_hits(pose, &posture(t), f);
        if fresh(&h) {
            b = t;
            best = h;
        } else {
            a = t;
        }
    }
    if too_deep(&best) {
        for h in best.iter_mut().filter(|h| h.shape.as_ref().is_some_and(|s| s.depth > opts.contact_tolerance)) {
            h.starts_inside = true;
        }
    }
    (b, best)
}

/// Closes the hand by joint steps (see the module docs), from posture `q0` (nq; a robot
/// description's clamped into its limits, [`closing_start`]) with the wrist at `pose`
/// (`world_from_wrist`), on `solid`. `active` (nq, `q` order) marks the joints that close
/// (e.g. [`default_active_joints`]); each steps in its [`closing_directions`] at the start.
pub fn close_hand(
    model: &HandModel,
    pose: &Mat4,
    q0: &[Real],
    solid: &Solid,
    active: &[bool],
    opts: &CloseOptions,
) -> Result<Closure> {
    check_inputs(model, q0, solid, opts)?;
    if active.len() != model.nq() {
        return Err(Error::field(
            "active",
            format!("expected {} flags (one per joint), got {}", model.nq(), active.len()),
        ));
    }
    let q0 = &closing_start(model, q0);
    let directions = closing_directions(model, pose, q0)?;
    let offsets = model.joint_offsets();
    let det = Detector::new(model, solid, opts)?;
    let ctx = Refine { det: &det, pose, opts, segments: true };
    let mut q = q0.to_vec();
    let mut active = active.to_vec();
    let mut contacts = vec![];
    let mut blocked = vec![];
    let mut sweeps = 0;
    while active.iter().any(|&a| a) {
        if sweeps >= opts.max_sweeps {
            contacts.extend(palm_contacts(model, &det, pose, opts.contact_tolerance));
            let contacts = refresh_points(model, pose, &q, contacts)?;
            return Ok(Closure { q, contacts, sweeps, stop: StopReason::MaxSweeps, blocked_inside: blocked });
        }
        sweeps += 1;
        for (f, finger) in model.fingers.iter().enumerate() {
            let off = offsets[f];
            for j in 0..finger.n_joints() {
                let k = model.q_index(off + j);
                if !active[k] {
                    continue;
                }
                let (lo, hi) = ordered(model.limits[k]);
                let step = directions[k] * opts.step;
                let old = q[k];
                let new = old + step;
                if !(lo..=hi).contains(&new) {
                    active[k] = false;
                    continue;
                }
                q[k] = new;
                let hits = det.finger_hits(pose, &q, f);
                let mut at = |t: Real| {
                    let mut qt = q.clone();
                    qt[k] = old + t * step;
                    qt
                };
                let (t, hits) = refine(&ctx, f, j, &contacts, hits, &mut at);
                q[k] = old + t * step;
                if let Some(m) = record_hits(model, &hits, f, opts.contact_tolerance, &mut contacts, &mut blocked) {
                    for j in 0..=m {
                        if let Some(flag) = active.get_mut(model.q_index(off + j)) {
                            *flag = false;
                        }
                    }
                }
            }
        }
    }
    contacts.extend(palm_contacts(model, &det, pose, opts.contact_tolerance));
    let contacts = refresh_points(model, pose, &q, contacts)?;
    Ok(Closure { q, contacts, sweeps, stop: StopReason::AllStopped, blocked_inside: blocked })
}

/// The contact points at the final posture, placed as the scene places them
/// (`SGaddContact`: the link frame with only its DH `a` scaled by `alpha`; a named link's
/// point in its frame). For links with DH `d = 0` (every built-in hand) this is the
/// detected point.
fn refresh_points(
    model: &HandModel,
    pose: &Mat4,
    q: &[Real],
    contacts: Vec<FoundContact>,
) -> Result<Vec<FoundContact>> {
    let kin = model.kinematics(pose, q)?;
    Ok(contacts
        .into_iter()
        .map(|c| {
            let p = match &c.named {
                Some((name, local)) => model
                    .link_index(name)
                    .and_then(|i| kin.named_link_frame(model, i))
                    .map(|t| (t * local.push(1.0)).xyz()),
                None => kin.link_point_frame(model, c.finger, c.link, c.alpha).map(|t| translation(&t)),
            };
            FoundContact { point: p.unwrap_or(c.point), ..c }
        })
        .collect())
}

/// Closes the hand along synergies (see the module docs): `q = q0 + S z`, `z` advanced by
/// `dz` (nz) every sweep; `s` is `nq x nz`. A robot description's `q0` is clamped into its
/// limits ([`closing_start`]); the direction is the synergy's (the sign of `dz`).
pub fn close_hand_synergies(
    model: &HandModel,
    pose: &Mat4,
    q0: &[Real],
    solid: &Solid,
    s: &Mat,
    dz: &[Real],
    opts: &CloseOptions,
) -> Result<Closure> {
    check_inputs(model, q0, solid, opts)?;
    let nq = model.nq();
    if s.nrows() != nq || s.ncols() == 0 {
        return Err(Error::field(
            "synergies",
            format!("expected an {nq} x nz matrix, got {}x{}", s.nrows(), s.ncols()),
        ));
    }
    if dz.len() != s.ncols() {
        return Err(Error::field("dz", format!("expected {} values (one per synergy), got {}", s.ncols(), dz.len())));
    }
    if let Some(i) = dz.iter().position(|x| !x.is_finite()) {
        return Err(Error::field(format!("dz[{i}]"), "must be finite"));
    }
    if dz.iter().all(|&x| x == 0.0) {
        return Err(Error::field("dz", "must not be zero"));
    }
    let q0 = &closing_start(model, q0);
    let offsets = model.joint_offsets();
    let det = Detector::new(model, solid, opts)?;
    let ctx = Refine { det: &det, pose, opts, segments: false };
    let mut z = vec![0.0; s.ncols()];
    let mut q = q0.to_vec();
    let mut stopped = vec![false; nq];
    let mut contacts = vec![];
    let mut blocked = vec![];
    let mut sweeps = 0;
    let stop = loop {
        if stopped.iter().all(|&x| x) {
            break StopReason::AllStopped;
        }
        if sweeps >= opts.max_sweeps {
            break StopReason::MaxSweeps;
        }
        sweeps += 1;
        let prev = q.clone();
        z.iter_mut().zip(dz).for_each(|(a, b)| *a += b);
        let mut moved = false;
        for k in 0..nq {
            if stopped[k] {
                continue;
            }
            let target = q0[k] + (0..s.ncols()).map(|c| s[(k, c)] * z[c]).sum::<Real>();
            let (lo, hi) = ordered(model.limits[k]);
            let v = if target < lo || target > hi {
                stopped[k] = true;
                target.clamp(lo, hi)
            } else {
                target
            };
            if v != q[k] {
                moved = true;
                q[k] = v;
            }
        }
        if !moved {
            break StopReason::NoMotion;
        }
        for (f, finger) in model.fingers.iter().enumerate() {
            let off = offsets[f];
            let hits = det.finger_hits(pose, &q, f);
            // A collision shape's first touch: back along this sweep's move of the finger.
            let idx: Vec<usize> = (0..finger.n_joints()).map(|j| model.q_index(off + j)).collect();
            let mut at = |t: Real| {
                let mut qt = q.clone();
                for &k in &idx {
                    qt[k] = prev[k] + t * (q[k] - prev[k]);
                }
                qt
            };
            let (t, hits) = refine(&ctx, f, 0, &contacts, hits, &mut at);
            if t < 1.0 {
                q = at(t);
            }
            if let Some(m) = record_hits(model, &hits, f, opts.contact_tolerance, &mut contacts, &mut blocked) {
                for j in 0..(m + 1).min(finger.n_joints()) {
                    let Some(flag) = stopped.get_mut(model.q_index(off + j)) else { continue };
                    *flag = true;
                }
            }
        }
    };
    contacts.extend(palm_contacts(model, &det, pose, opts.contact_tolerance));
    let contacts = refresh_points(model, pose, &q, contacts)?;
    Ok(Closure { q, contacts, sweeps, stop, blocked_inside: blocked })
}

/// How [`close_scene`] closes.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum CloseMode {
    /// Joint steps on [`default_active_joints`].
    #[default]
    Joints,
    /// Joint steps on the given joints (nq flags).
    JointsMasked(Vec<bool>),
    /// Along the scene's synergies, `z` advanced by this (nz) every sweep.
    Synergies(Vec<Real>),
}

/// Closes the hand of `scene` from its pose and posture on its solid object and returns
/// the scene with the final `q` and the found contacts (hard finger; the scene's own
/// contacts are replaced), ready for [`crate::analyze`]. Errors name the field: the
/// object must be a solid.
pub fn close_scene(scene: &Scene, mode: &CloseMode, opts: &CloseOptions) -> Result<(Scene, Closure)> {
    let solid = match &scene.object {
        crate::scene::ObjectSpec::Solid(s) => s.clone(),
        _ => {
            return Err(Error::field(
                "object",
                "closing the hand needs a solid object ({\"shape\": sphere|cube|cylinder, \"center\", \"size\"} or {\"shape\": \"mesh\", \"file\"})",
            ))
        }
    };
    let model = crate::grasp::resolve_hand(&scene.hand)?;
    let q0 = match &scene.q {
        Some(q) => q.clone(),
        None => vec![0.0; model.nq()],
    };
    model.check_q(&q0, "q")?;
    let q0 = closing_start(&model, &q0);
    let closure = match mode {
        CloseMode::Joints => {
            let active = default_active_joints(&model, &scene.pose, &q0)?;
            close_hand(&model, &scene.pose, &q0, &solid, &active, opts)?
        }
        CloseMode::JointsMasked(active) => close_hand(&model, &scene.pose, &q0, &solid, active, opts)?,
        CloseMode::Synergies(dz) => {
            let mut bare = scene.clone();
            bare.contacts.clear();
            bare.dzr = None;
            let g = crate::grasp::Grasp::from_scene(&bare)?;
            close_hand_synergies(&model, &scene.pose, &q0, &solid, &g.s, dz, opts)?
        }
    };
    let mut out = scene.clone();
    out.q = Some(closure.q.clone());
    out.contacts = closure.contact_specs();
    Ok((out, closure))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::{import, Format, ImportOptions};
    use crate::scene::Shape;

    fn urdf(text: &str) -> HandModel {
        import(Format::Urdf, text, &ImportOptions::default()).unwrap().model
    }

    fn revolute(name: &str, parent: &str, child: &str, xyz: &str, axis: &str, limits: &str) -> String {
        format!(
            r#"<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>
            <origin xyz="{xyz}"/><axis xyz="{axis}"/><limit {limits}/></joint>"#
        )
    }

    #[test]
    fn active_flags_follow_q_order_when_the_document_order_is_not_the_chains() {
        // One finger: a spread joint (about z) then two flexion joints (about y), with its
        // second joint written first in the file and a one-joint finger after them.
        let lim = r#"lower="-1" upper="1""#;
        let text = format!(
            r#"<robot name="p"><link name="palm"/><link name="a0"/><link name="a1"/><link name="a2"/>
            <link name="atip"/><link name="b0"/><link name="btip"/>{}{}{}{}
            <joint name="at" type="fixed"><parent link="a2"/><child link="atip"/><origin xyz="0 0 0.03"/></joint>
            <joint name="bt" type="fixed"><parent link="b0"/><child link="btip"/><origin xyz="0 0 0.05"/></joint></robot>"#,
            revolute("flex1", "a0", "a1", "0 0 0.01", "0 1 0", lim),
            revolute("spread", "palm", "a0", "0 0 0", "0 0 1", lim),
            revolute("flex2", "a1", "a2", "0 0 0.04", "0 1 0", lim),
            revolute("single", "palm", "b0", "0.05 0 0", "0 1 0", lim),
        );
        let model = urdf(&text);
        assert_eq!(model.joint_names, ["flex1", "spread", "flex2", "single"]);
        assert_eq!(model.q_map, [1, 0, 2, 3], "the chain's spread joint is q[1]");
        let active = default_active_joints(&model, &Mat4::identity(), &[0.0; 4]).unwrap();
        // By name: the flexion joints and the one-joint finger close, the spread does not.
        assert_eq!(active, [true, false, true, true]);
    }

    fn sphere_at(center: Vec3, radius: Real) -> Solid {
        Solid { shape: Shape::Sphere, center, size: vec![radius], rotation: crate::math::Mat3::identity(), mesh: None }
    }

    /// Two opposed fingers (at x = -30 and x = +30 mm, 60 mm long along z, turning about
    /// y), whose files give flexion opposite signs, as a parallel gripper's do.
    fn gripper(left: &str, right: &str) -> HandModel {
        urdf(&format!(
            r#"<robot name="g"><link name="palm"/><link name="l"/><link name="ltip"/><link name="r"/><link name="rtip"/>{}{}
            <joint name="lt" type="fixed"><parent link="l"/><child link="ltip"/><origin xyz="0 0 0.06"/></joint>
            <joint name="rt" type="fixed"><parent link="r"/><child link="rtip"/><origin xyz="0 0 0.06"/></joint></robot>"#,
            revolute("left", "palm", "l", "-0.03 0 0", "0 1 0", left),
            revolute("right", "palm", "r", "0.03 0 0", "0 1 0", right),
        ))
    }

    #[test]
    fn a_robot_description_closes_each_joint_towards_the_grasp_whatever_its_sign() {
        // About +y, +angle moves a tip above its joint towards +x: the left finger closes
        // by +step, the right one by -step.
        let model = gripper(r#"lower="0" upper="1.5""#, r#"lower="-1.5" upper="0""#);
        let pose = Mat4::identity();
        assert_eq!(closing_directions(&model, &pose, &[0.0, 0.0]).unwrap(), [1.0, -1.0]);
        // The same from a flexed start, and for limits that allow both ways.
        assert_eq!(closing_directions(&model, &pose, &[0.3, -0.3]).unwrap(), [1.0, -1.0]);
        let both = gripper(r#"lower="-1.5" upper="1.5""#, r#"lower="-1.5" upper="1.5""#);
        assert_eq!(closing_directions(&both, &pose, &[0.0, 0.0]).unwrap(), [1.0, -1.0]);
        // Closing on a sphere between the fingers: both touch it.
        let solid = sphere_at(Vec3::new(0.0, 0.0, 45.0), 12.0);
        let active = default_active_joints(&model, &pose, &[0.0, 0.0]).unwrap();
        let c = close_hand(&model, &pose, &[0.0, 0.0], &solid, &active, &CloseOptions::default()).unwrap();
        assert_eq!(c.fingers_in_contact(), 2, "{c:?}");
        assert!(c.q[0] > 0.0 && c.q[1] < 0.0, "{:?}", c.q);
    }

    #[test]
    fn a_flat_open_hand_closes_towards_each_joints_farther_limit() {
        // Two fingers straight out from the palm in its plane (z = 0), as the Barrett's at
        // zero: every joint moves its points perpendicular to the way to the centre.
        let text = format!(
            r#"<robot name="flat"><link name="palm"/><link name="l"/><link name="ltip"/><link name="r"/><link name="rtip"/>{}{}
            <joint name="lt" type="fixed"><parent link="l"/><child link="ltip"/><origin xyz="-0.06 0 0"/></joint>
            <joint name="rt" type="fixed"><parent link="r"/><child link="rtip"/><origin xyz="0.06 0 0"/></joint></robot>"#,
            revolute("left", "palm", "l", "-0.03 0 0", "0 1 0", r#"lower="-0.1" upper="2""#),
            revolute("right", "palm", "r", "0.03 0 0", "0 1 0", r#"lower="-2" upper="0""#),
        );
        let model = urdf(&text);
        let pose = Mat4::identity();
        assert_eq!(closing_directions(&model, &pose, &[0.0, 0.0]).unwrap(), [1.0, -1.0]);
        // Both curl up (+z) and meet on a sphere above the palm.
        let solid = sphere_at(Vec3::new(0.0, 0.0, 45.0), 20.0);
        let c = close_hand(&model, &pose, &[0.0, 0.0], &solid, &[true, true], &CloseOptions::default()).unwrap();
        assert_eq!(c.fingers_in_contact(), 2, "{c:?}");
    }

    #[test]
    fn a_robot_start_outside_the_limits_is_clamped_and_dh_hands_close_upwards() {
        let model = gripper(r#"lower="0.2" upper="1.55""#, r#"lower="-1.55" upper="0""#);
        assert_eq!(closing_start(&model, &[0.0, 0.4]), [0.2, 0.0]);
        let far = Solid {
            shape: Shape::Sphere,
            center: Vec3::new(1e6, 0.0, 0.0),
            size: vec![1.0],
            rotation: crate::math::Mat3::identity(),
            mesh: None,
        };
        let c =
            close_hand(&model, &Mat4::identity(), &[0.0, 0.4], &far, &[true, true], &CloseOptions::default()).unwrap();
        // Each finger to the last step inside its closing limit.
        assert!((c.q[0] - 1.5).abs() < 1e-9 && (c.q[1] + 1.5).abs() < 1e-9, "{:?}", c.q);
        // A DH hand: every joint +1 and its posture as given.
        let dh = crate::hands::builtin("three_fingered").unwrap();
        let q = vec![-5.0; dh.nq()];
        assert_eq!(closing_start(&dh, &q), q);
        assert!(closing_directions(&dh, &Mat4::identity(), &q).unwrap().iter().all(|&d| d == 1.0));
        // Bad input is an error, not a panic.
        assert!(closing_directions(&model, &Mat4::identity(), &[0.0]).is_err());
        assert!(closing_directions(&model, &Mat4::identity(), &[0.0, Real::NAN]).is_err());
    }
}
