//! The interaction core: what the page decides, in plain Rust (no wasm). A [`Session`]
//! holds a scene and its one analysis and applies edits (a joint, the posture, a synergy
//! slider, the synergies, the wrist pose, the object, the contacts, friction, stiffness,
//! closing and opening the hand), one full analysis each (a slider drag's every frame
//! too). [`summary`] gives the panels' views as typed, serialisable structs.
//! `web::Session` converts and forwards to it.
//!
//! The page's lists and defaults, which it calls through `web::page` instead of
//! recomputing them in JavaScript:
//! - [`layers`]: the view layers by name (the page's check boxes, `Viewer::set_layer`).
//! - [`page_defaults`]: a default solid for the current grasp, fingertip-contact scenes
//!   for a newly chosen hand.
//! - [`sliders`]: the joint and synergy sliders' ranges and steps.
//! - [`robot_hands`]: the bundled robot hands' gallery, the scene of a chosen or opened
//!   description, its visual meshes placed at the posture, a mesh object's placement.
//! - [`sweep`]: one slider swept over its range, each posture's quality indices and
//!   epsilon; the singular values of `G` and `J` for the page's bar charts.

pub mod layers;
pub mod page_defaults;
pub mod robot_hands;
pub mod session;
pub mod sliders;
pub mod summary;
pub mod sweep;
pub mod synergy_sliders;

pub use session::{CloseHand, ObjectEdit, Session};
pub use summary::{CloseSummary, Derived, SessionState, Summary, WrenchPanel};
pub use synergy_sliders::{SynergyKind, SynergyState};
