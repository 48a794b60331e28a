//! The page's interaction logic that is not drawing: pure functions (no wasm, no web-sys)
//! that the page calls through `web::page` instead of recomputing them in JavaScript.
//!
//! - [`layers`]: the view layers by name (the page's check boxes, `Viewer::set_layer`).
//! - [`page_defaults`]: a default solid for the current grasp, fingertip-contact scenes
//!   for a newly chosen hand.
//! - [`sliders`]: the joint and synergy sliders' ranges and steps.

pub mod layers;
pub mod page_defaults;
pub mod sliders;
