//! The interaction core: what the page decides, in plain Rust (no wasm). A [`Session`]
//! holds a scene and its one analysis and applies edits (a joint, the posture, a synergy
//! slider, the synergies, the wrist pose, the object, the contacts, friction, stiffness,
//! closing and opening the hand), one analysis each; a slider drag skips the wrench space
//! until it ends. [`summary`] gives the panels' views as typed, serialisable structs.
//! `web::Session` converts and forwards to it.

pub mod session;
pub mod summary;
pub mod synergy_sliders;

pub use session::{CloseHand, ObjectEdit, Session};
pub use summary::{CloseSummary, Derived, SessionState, Summary, WrenchPanel};
pub use synergy_sliders::{SynergyKind, SynergyState};
