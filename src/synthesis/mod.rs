//! Grasp synthesis (paper section II-C "grasp definition" by closing the hand on an
//! object, and section III-D "grasp planner"): contact detection between the links and a
//! solid, closing the hand (joint by joint or along synergies) and the random-pregrasp
//! planner with its ranking.
//!
//! - [`contact`]: `SGcontactDetection` / `SGlinkIntersection` (link segment vs solid).
//! - [`close`]: `SGcloseHand`, and [`close::close_scene`] for the CLI's `close`.
//! - [`planner`]: `SGgraspPlanner`, `SGgenerateCloud`, `SGevaluateOffset`; a
//!   [`planner::Planner`] evaluates one pregrasp per [`planner::Planner::step`] so the
//!   page can run it in chunks.
//!
//! Everything is in the world frame and the model's units (mm, rad for the built-in
//! hands). Contacts found here are hard-finger contacts with the solid's inward normals,
//! as the toolbox's `SGcontact`.

pub mod close;
pub mod collide;
pub mod contact;
pub mod planner;

pub use close::{
    close_hand, close_hand_synergies, close_scene, default_active_joints, CloseMode, CloseOptions, Closure,
};
pub use contact::{
    contact_detection, finger_hits, segment_hit, segment_hit_toolbox, ContactOptions, HitSemantics, LinkHit,
    SegmentHit, TOOLBOX_CUBE_MARGIN,
};
pub use planner::{plan, Candidate, OffsetMode, Orientations, Plan, Planner, PlannerClosing, PlannerOptions};
