//! The grasp planner (`SGgraspPlanner`, paper section III-D): random pregrasps around the
//! object, the hand closed from each, every candidate scored by the five quality indices
//! and by force closure / the Ferrari–Canny epsilon, ranked best first.
//!
//! ## Pregrasps (`SGgenerateCloud`)
//! Pregrasp `i` puts the wrist at `P_i = [R_i, o; 0 0 0 1] * Tz(g)` (`world_from_wrist`),
//! `o` the object centre and `g = gauge + D` the cloud distance, `gauge` the object's
//! bounding radius ([`Solid::radius`]: sphere radius, cube half-diagonal, cylinder
//! `sqrt(r^2 + (h/2)^2)`, as the toolbox). The palm therefore faces the object along the
//! wrist's `-z`. `R_i = Rx(a) Ry(b) Rz(c)` with `a, b, c` uniform in `[0, 2 pi)` as the
//! toolbox ([`Orientations::ToolboxEuler`], not uniform on SO(3)), or a uniform random
//! rotation ([`Orientations::Uniform`]). Three draws per pregrasp from [`Rng`] seeded with
//! [`PlannerOptions::seed`], so a run is reproducible and the first `n` pregrasps of a
//! longer run are those of a shorter one.
//!
//! ## Pregrasp offset (`SGevaluateOffset`) and centring
//! `offset = mean_j R_j p_j` over the finger bases `base_j = [R_j p_j; 0 1]`; with
//! [`OffsetMode::Toolbox`] every finger base becomes `base_j * T(offset)`
//! (right-multiplied, i.e. shifted in its own frame, as the toolbox), so the planned hand
//! is the model with those bases (a custom hand in the exported scenes).
//! [`OffsetMode::None`] keeps the model as it is. With centring
//! ([`PlannerOptions::centering`]) each pregrasp is also shifted in the wrist's x-y plane
//! so that the object lies under the mean fingertip of the half-closed hand
//! ([`finger_centre`]) rather than on the wrist's z axis (not in the toolbox).
//!
//! ## Hand defaults (`SGgraspPlanner`'s switch on `hand.type`)
//! | `kind` | D | initial posture | offset | centring |
//! |---|---|---|---|---|
//! | `Paradigmatic` | 5 | 0 except `q[0] = 2 pi / 3`, `q[16] = -pi / 12` | toolbox | no |
//! | `3Fingered` | 25 | scene `q` | toolbox | no |
//! | `DLR` | 10 | scene `q` | toolbox | no |
//! | `Modular` (modular, underactuated1) | 20 | scene `q` | none | yes |
//! | anything else (human24, custom hands) | 10 % of the hand size | scene `q` | none | yes |
//! | `robot` (URDF, MJCF) | 0 | scene `q` | none | grasp point |
//!
//! A robot description's palm faces wherever its file says, not the wrist's `-z` as the
//! toolbox's hands: its pregrasps put the object's centre at the **grasp point**
//! ([`grasp_point`]), where [`crate::objects::default_placement`] puts a solid of the
//! object's shape in the hand open at the initial posture (between the fingers, against
//! the palm where that holds it), backed off from the wrist by `D` plus the amount by which
//! the object is larger than that solid; each pregrasp turns the hand about the object's
//! centre by its random rotation. Setting [`PlannerOptions::centering`] gives the rule of
//! the other hands instead, with their default `D` (10 % of the hand size). On the
//! bundled hands at the page's default posture (20 pregrasps of the default sphere, cube
//! and cylinder each), force closure was reached in 8 of the 12 hand and object pairs,
//! where the wrist's `-z` rule reached it in none (most pregrasps put the object behind
//! the palm).
//!
//! The first three rows are the toolbox's placement. For `Modular` the toolbox's offset
//! moves the fingers past the object: in our runs (50 pregrasps each of a 35 mm sphere,
//! a 50 mm cube and a 25 x 80 mm cylinder) no grasp of the modular hand or of
//! underactuated1 reached force closure with it, against 11-19 of 50 (modular: cube,
//! cylinder) and 3-50 of 50 (underactuated1) without it; human24 needs the centring to
//! touch with its thumb at all (then 50 of 50 on the sphere). The hand
//! size is the largest reach from the wrist, `max_j (|p_j| + sum of the finger's link
//! lengths)`. The closing joints are [`default_active_joints`] (flexion pairs), which
//! gives the toolbox's masks for its four hand types and works for any hand (the toolbox
//! errors on human24 and on underactuated1's 6 joints).
//!
//! ## Scores
//! Each closed grasp (hard-finger contacts with the solid's inward normals, object centre
//! = the solid's centre, as `SGcontact`) gets the five indices of `(G, J)`
//! ([`quality_indices`], as the toolbox's planner), and force closure and the L1
//! Ferrari–Canny epsilon ([`epsilon_l1`]: `k = 8` cone edges, `mu` = the scene's
//! `friction.mu`, 0.5 by default, torque scale = the solid's radius unless
//! [`WrenchOptions::torque_scale`] is set).
//!
//! ## Running in chunks
//! ```
//! # use syngrasp::synthesis::{Planner, PlannerOptions};
//! # let scene = syngrasp::Scene::from_json(r#"{"version": 1, "hand": {"model": "three_fingered"},
//! #     "object": {"shape": "sphere", "center": [0, 0, 0], "size": 35}}"#).unwrap();
//! let mut planner = Planner::new(&scene, PlannerOptions { pregrasps: 4, ..Default::default() }).unwrap();
//! while !planner.is_done() {
//!     planner.step().unwrap(); // one pregrasp; a page yields to the browser here
//!     let (done, total) = planner.progress();
//!     assert!(done <= total);
//! }
//! let plan = planner.result(); // ranked; plan.to_json() for the page
//! assert!(plan.candidates[0].force_closure);
//! ```
//!
//! ## Ranking (fixed with respect to the toolbox)
//! Candidates are sorted in three tiers: (1) the chosen index is defined and the grasp is
//! force closure (when [`PlannerOptions::force_closure_first`]), (2) the index is defined,
//! (3) the index is undefined (fewer than 3 hard-finger contacts, a singular `G` or `Ho`).
//! Inside a tier, by the index in its own direction ([`QualityIndex::better`]: UOT
//! smaller is better, all others larger), then by pregrasp number. The toolbox keeps the
//! maximum of any index (also UOT) and lets a pregrasp without contacts win with `Inf`.
//!
//! ## Rooms
//! - `options`: [`PlannerOptions`] and its modes;
//! - `pregrasp`: hand defaults, the offset, the finger centre and the pregrasp poses;
//! - `candidate`: one closed and scored pregrasp ([`Candidate`]);
//! - `run`: the [`Planner`] itself;
//! - `plan`: its result ([`Plan`]), the JSON output and the paper's example.

mod candidate;
mod options;
mod plan;
mod pregrasp;
mod run;

pub use candidate::{Candidate, CandidateContact};
pub use options::{OffsetMode, Orientations, PlannerClosing, PlannerOptions};
pub use plan::{candidate_to_json, hand_to_json, paper_example, plan, Plan};
pub use pregrasp::{
    apply_offset, evaluate_offset, finger_centre, grasp_point, hand_defaults, hand_defaults_with, hand_size,
    pregrasp_pose, HandDefaults, PregraspTarget,
};
pub use run::Planner;
