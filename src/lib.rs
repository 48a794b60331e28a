//! # syngrasp
//!
//! Grasp analysis for fully actuated, underactuated and compliant hands: a Rust
//! reimplementation of the SynGrasp 2.2 MATLAB toolbox (Malvezzi, Gioioso, Salvietti,
//! Prattichizzo, "SynGrasp: A Matlab Toolbox for Underactuated and Compliant Hands").
//! The same core runs natively (library and the `syngrasp` command-line tool) and in the
//! browser (compiled to WebAssembly; see the `web` module, wasm32 only).
//!
//! ## Conventions (written once, used everywhere)
//! - **Units** are those of the hand model: the built-in hands are in millimetres and
//!   radians, so with `Kc` in N/mm forces are in N, torques in N·mm, stiffness in N/mm.
//! - **Frames**: everything is in the world frame. The wrist is at `pose`
//!   (`world_from_wrist`); finger `i`'s base is `pose * base_i`.
//! - **DH**: rows `[alpha, a, theta, d]`, `A = Rz(theta) Tz(d) Tx(a) Rx(alpha)` (standard
//!   DH as `SGDHMatrix`); `theta` is replaced by the joint value (as `SGmoveHand`).
//! - **Joint vector** `q`: finger by finger, joint by joint. Every index is 0-based.
//! - **Wrenches and twists**: force (or linear velocity) first, then torque (angular).
//! - **Contact force vector** `lambda` (nl): the three force components of every
//!   contact first (contact order), then the moment components of soft-finger (1) and
//!   complete (3) contacts, in the layout of the selection matrix `H`.
//! - **Normals** point into the object.
//!
//! ## Layout
//! `math` -> `kinematics` -> `grasp` -> `analysis` -> `report` (one `analyze(&Scene)`
//! for the CLI, the page and the tests). `web` (wasm32 only) is the only module that
//! names wasm-bindgen, web-sys or three-d.
//!
//! Deliberate differences from the toolbox are listed in `docs/DIFFERENCES.md`.

// Library code returns errors; it never unwraps user data (tests may).
#![cfg_attr(
    not(test),
    deny(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::todo, clippy::unimplemented)
)]

pub mod analysis;
pub mod batch;
pub mod bench;
pub mod error;
pub mod examples;
pub mod geometry;
pub mod grasp;
pub mod hands;
pub mod interaction;
pub mod json;
pub mod kinematics;
pub mod limits;
pub mod mapping;
pub mod math;
pub mod mesh;
pub mod objects;
pub mod report;
pub mod rng;
pub mod robot;
pub mod scene;
pub mod share;
pub mod synergies;
pub mod synthesis;
pub mod viz;

#[cfg(target_arch = "wasm32")]
pub mod web;

pub use error::{Error, Result};
pub use report::{analyze, analyze_json, Report};
pub use scene::Scene;
