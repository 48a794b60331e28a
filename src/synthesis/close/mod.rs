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

mod contacts;
mod joints;
mod loops;

use super::contact::ContactOptions;
use crate::error::{Error, Result};
use crate::math::{Real, Vec3};
use crate::scene::{ContactPlace, ContactSpec, ContactType, Solid};

pub use joints::{
    closing_directions, closing_limit, closing_start, default_active_joints, half_closed, is_robot_description,
    DECISIVE, PARALLEL_TOL,
};
pub use loops::{close_hand, close_hand_synergies, close_scene, CloseMode};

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
