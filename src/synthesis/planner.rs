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

use super::close::{close_hand, close_hand_synergies, default_active_joints, CloseOptions, Closure};
use super::rng::Rng;
use crate::analysis::quality::{quality_indices, Better, QualityIndex, QualityIndices};
use crate::analysis::Options;
use crate::error::{Error, Result};
use crate::grasp::{resolve_hand, Grasp};
use crate::json::{mat4_to_json, num, vec3_to_json, vec_to_json};
use crate::kinematics::HandModel;
use crate::limits;
use crate::math::{homogeneous, rotation, translation, Mat, Mat3, Mat4, Real, Vec3};
use crate::scene::{ContactSpec, HandSpec, ObjectSpec, Scene, Solid, SynergySpec};
use crate::wrench_space::{epsilon_l1, WrenchContact, WrenchOptions};
use serde_json::{json, Value};
use std::f64::consts::PI;

/// How the pregrasp offset is applied.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum OffsetMode {
    /// `base_j * T(offset)` for every finger, as the toolbox.
    #[default]
    Toolbox,
    /// No offset.
    None,
}

/// How pregrasp orientations are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Orientations {
    /// `Rx(a) Ry(b) Rz(c)`, angles uniform in `[0, 2 pi)` (toolbox).
    #[default]
    ToolboxEuler,
    /// Uniform on SO(3) (Shoemake's quaternion method).
    Uniform,
}

/// How each pregrasp is closed.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum PlannerClosing {
    /// Joint steps of the closing joints (toolbox).
    #[default]
    Joints,
    /// Along the scene's synergies, `z` advanced by this (nz) every sweep.
    Synergies(Vec<Real>),
}

/// Settings of the planner. `Default` is the toolbox's planner with the fixes listed in
/// the module docs.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannerOptions {
    /// Number of random pregrasps `N` (1..=[`limits::MAX_PREGRASPS`]).
    pub pregrasps: usize,
    /// The index candidates are ranked by.
    pub quality: QualityIndex,
    pub seed: u64,
    /// `D`, the distance added to the object's gauge; `None` = the hand default.
    pub distance: Option<Real>,
    /// Closing joints (nq); `None` = [`default_active_joints`].
    pub active: Option<Vec<bool>>,
    /// Initial posture (nq); `None` = the hand default.
    pub q_init: Option<Vec<Real>>,
    /// `None` = the hand default (see the module docs).
    pub offset: Option<OffsetMode>,
    /// Shift each pregrasp sideways (in the wrist's x-y plane) so that the object lies
    /// under the centroid of the half-closed fingertips instead of on the wrist's z axis;
    /// `None` = the hand default (off for the toolbox's hand types, on for the others).
    pub centering: Option<bool>,
    pub orientations: Orientations,
    /// Explicit pregrasp wrist poses (`world_from_wrist`) instead of the random cloud, e.g.
    /// to replay the toolbox's; `pregrasps` is then ignored.
    pub poses: Option<Vec<Mat4>>,
    pub closing: PlannerClosing,
    pub close: CloseOptions,
    /// Rank force-closure grasps before the others.
    pub force_closure_first: bool,
    /// Friction coefficient of the force-closure test; `None` = the scene's `friction.mu`.
    pub mu: Option<Real>,
    /// Settings of the epsilon (cone edges, torque scale; default torque scale: the
    /// object radius).
    pub wrench: WrenchOptions,
    /// Settings of the quality indices.
    pub analysis: Options,
}

impl Default for PlannerOptions {
    fn default() -> Self {
        PlannerOptions {
            pregrasps: 10,
            quality: QualityIndex::Gii,
            seed: 1,
            distance: None,
            active: None,
            q_init: None,
            offset: None,
            centering: None,
            orientations: Orientations::ToolboxEuler,
            poses: None,
            closing: PlannerClosing::Joints,
            close: CloseOptions::default(),
            force_closure_first: true,
            mu: None,
            wrench: WrenchOptions::default(),
            analysis: Options::default(),
        }
    }
}

/// The toolbox's planner settings of a hand, or the defaults for other hands.
#[derive(Debug, Clone, PartialEq)]
pub struct HandDefaults {
    /// Closing joints (nq).
    pub active: Vec<bool>,
    /// `D`.
    pub distance: Real,
    /// Initial posture (nq).
    pub q_init: Vec<Real>,
    /// Centre the pregrasps on the fingers ([`PlannerOptions::centering`]).
    pub centering: bool,
    /// The pregrasp offset.
    pub offset: OffsetMode,
    /// Where they come from, e.g. `"toolbox (3Fingered)"` or `"default (10% of hand size)"`.
    pub source: String,
}

/// The largest reach from the wrist: `max_j |p_j| + sum of the finger's link lengths`.
pub fn hand_size(model: &HandModel) -> Real {
    model
        .fingers
        .iter()
        .map(|f| translation(&f.base).norm() + f.links.iter().map(|l| l.length()).sum::<Real>())
        .fold(0.0, Real::max)
}

/// The planner defaults of `model` (see the module docs); `scene_q` is the scene's
/// posture (zeros when `None`).
pub fn hand_defaults(model: &HandModel, scene_q: Option<&[Real]>) -> Result<HandDefaults> {
    let nq = model.nq();
    let mut q_init = match scene_q {
        Some(q) => {
            model.check_q(q, "q")?;
            q.to_vec()
        }
        None => vec![0.0; nq],
    };
    let (distance, source) = match model.kind.as_str() {
        "Paradigmatic" if nq == 20 => {
            q_init = vec![0.0; nq];
            q_init[0] = 2.0 * PI / 3.0;
            q_init[16] = -PI / 12.0;
            (5.0, "toolbox (Paradigmatic)".to_string())
        }
        "3Fingered" => (25.0, "toolbox (3Fingered)".to_string()),
        "DLR" => (10.0, "toolbox (DLR)".to_string()),
        "Modular" => (20.0, "toolbox (Modular)".to_string()),
        _ => (0.1 * hand_size(model), "default (D = 10% of the hand size)".to_string()),
    };
    let active = default_active_joints(model, &Mat4::identity(), &q_init)?;
    // The toolbox's placement for its hand types; for the others (and Modular, whose
    // fingers the toolbox offset moves past the object) no offset and centring.
    let toolbox_placement = matches!(model.kind.as_str(), "Paradigmatic" | "3Fingered" | "DLR");
    let (offset, centering) = if toolbox_placement { (OffsetMode::Toolbox, false) } else { (OffsetMode::None, true) };
    Ok(HandDefaults { active, distance, q_init, centering, offset, source })
}

/// The x-y part (wrist frame) of the mean fingertip of `model` at the half-closed
/// posture: every closing joint halfway from `q_init` to its limit in the closing
/// direction (the sign of `step`).
pub fn finger_centre(model: &HandModel, q_init: &[Real], active: &[bool], step: Real) -> Result<Vec3> {
    let q: Vec<Real> = q_init
        .iter()
        .zip(active)
        .zip(&model.limits)
        .map(|((&q, &a), &(l0, l1))| {
            let (lo, hi) = (l0.min(l1), l0.max(l1));
            if a {
                q + 0.5 * (if step > 0.0 { hi } else { lo } - q)
            } else {
                q
            }
        })
        .collect();
    let tips = model.kinematics(&Mat4::identity(), &q)?.fingertips();
    let c = tips.iter().fold(Vec3::zeros(), |a, b| a + b) / tips.len().max(1) as Real;
    Ok(Vec3::new(c.x, c.y, 0.0))
}

/// `SGevaluateOffset`: the mean of `R_j p_j` over the finger bases (wrist frame).
pub fn evaluate_offset(model: &HandModel) -> Vec3 {
    let n = model.fingers.len().max(1) as Real;
    model.fingers.iter().map(|f| rotation(&f.base) * translation(&f.base)).fold(Vec3::zeros(), |a, b| a + b) / n
}

/// The model with every finger base right-multiplied by `T(offset)`.
pub fn apply_offset(model: &HandModel, offset: &Vec3) -> HandModel {
    let t = homogeneous(&Mat3::identity(), offset);
    let mut m = model.clone();
    for f in &mut m.fingers {
        f.base *= t;
    }
    m
}

fn rot_x(a: Real) -> Mat3 {
    let (s, c) = a.sin_cos();
    Mat3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}
fn rot_y(a: Real) -> Mat3 {
    let (s, c) = a.sin_cos();
    Mat3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
}
fn rot_z(a: Real) -> Mat3 {
    let (s, c) = a.sin_cos();
    Mat3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// The toolbox's pregrasp for angles `(ax, ay, az)`: `[Rx(ax) Ry(ay) Rz(az), center] *
/// Tz(distance)` (`SGgenerateCloud`), `world_from_wrist`.
pub fn pregrasp_pose(center: &Vec3, distance: Real, ax: Real, ay: Real, az: Real) -> Mat4 {
    pose_from_rotation(center, distance, &(rot_x(ax) * rot_y(ay) * rot_z(az)))
}

fn pose_from_rotation(center: &Vec3, distance: Real, r: &Mat3) -> Mat4 {
    homogeneous(r, &(center + r * Vec3::new(0.0, 0.0, distance)))
}

/// A uniform random rotation from three uniforms in `[0, 1)` (Shoemake).
fn uniform_rotation(u1: Real, u2: Real, u3: Real) -> Mat3 {
    let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
    let (t1, t2) = (2.0 * PI * u2, 2.0 * PI * u3);
    let q = nalgebra::Quaternion::new(b * t2.cos(), a * t1.sin(), a * t1.cos(), b * t2.sin());
    nalgebra::UnitQuaternion::from_quaternion(q).to_rotation_matrix().into_inner()
}

/// Serialises a hand model as a custom hand of the scene format (`{"name", "kind",
/// "fingers": [{"name", "dh", "base", "axes"?}], "limits"}`), so that
/// `hands::parse_hand` gives the same model back.
pub fn hand_to_json(model: &HandModel) -> Value {
    let fingers: Vec<Value> = model
        .fingers
        .iter()
        .map(|f| {
            let dh: Vec<Value> =
                f.links.iter().map(|l| Value::Array(vec![num(l.alpha), num(l.a), num(0.0), num(l.d)])).collect();
            let mut o = json!({ "name": f.name, "dh": dh, "base": mat4_to_json(&f.base) });
            if f.links.iter().any(|l| l.axis != Vec3::z()) {
                o["axes"] = Value::Array(f.links.iter().map(|l| vec3_to_json(&l.axis)).collect());
            }
            o
        })
        .collect();
    let limits: Vec<Value> = model.limits.iter().map(|&(a, b)| Value::Array(vec![num(a), num(b)])).collect();
    json!({ "name": model.name, "kind": model.kind, "fingers": fingers, "limits": limits })
}

/// A contact of a candidate (hard finger).
#[derive(Debug, Clone, PartialEq)]
pub struct CandidateContact {
    pub finger: usize,
    pub link: usize,
    pub alpha: Real,
    /// World frame.
    pub point: Vec3,
    /// Unit inward normal of the solid at the contact.
    pub normal: Vec3,
}

/// One closed pregrasp.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    /// Pregrasp number (generation order, 0-based).
    pub pregrasp: usize,
    /// `world_from_wrist` of the pregrasp (the closed grasp keeps it).
    pub pose: Mat4,
    /// Closed posture (nq).
    pub q: Vec<Real>,
    pub contacts: Vec<CandidateContact>,
    /// Distinct fingers touching the object.
    pub fingers_in_contact: usize,
    /// The five indices with `(G, J)` of the closed grasp (`None` where undefined).
    pub quality: QualityIndices,
    /// Force closure with the linearised cones and `mu`.
    pub force_closure: bool,
    /// Ferrari–Canny L1 epsilon (0 when not force closure).
    pub epsilon: Real,
    /// Sweeps of the closing.
    pub sweeps: usize,
}

impl Candidate {
    /// The ranking tier (0 best; see the module docs).
    pub fn tier(&self, quality: QualityIndex, force_closure_first: bool) -> u8 {
        if self.quality.get(quality).is_none() {
            2
        } else if force_closure_first && !self.force_closure {
            1
        } else {
            0
        }
    }
}

/// The planner: set up once, then [`Planner::step`] evaluates one pregrasp at a time (so
/// a page can run it in chunks, show progress and stop), or [`Planner::run`] does all.
#[derive(Debug, Clone)]
pub struct Planner {
    scene: Scene,
    opts: PlannerOptions,
    model: HandModel,
    hand: HandSpec,
    solid: Solid,
    active: Vec<bool>,
    q_init: Vec<Real>,
    distance: Real,
    cloud_distance: Real,
    offset: Vec3,
    offset_mode: OffsetMode,
    /// Sideways shift of the pregrasps (wrist frame, z = 0).
    lateral: Vec3,
    defaults_source: String,
    synergies: Option<Mat>,
    mu: Real,
    torque_scale: Real,
    rng: Rng,
    total: usize,
    candidates: Vec<Candidate>,
    warnings: Vec<String>,
}

impl PlannerOptions {
    /// Checks the settings against the hand (`nq`); errors name the field.
    pub fn validate(&self, nq: usize, solid: &Solid) -> Result<()> {
        match &self.poses {
            Some(p) => {
                if p.is_empty() || p.len() > limits::MAX_PREGRASPS {
                    return Err(Error::field(
                        "poses",
                        format!("must hold 1..={} poses, got {}", limits::MAX_PREGRASPS, p.len()),
                    ));
                }
                if let Some(i) = p.iter().position(|t| !t.iter().all(|x| x.is_finite())) {
                    return Err(Error::field(format!("poses[{i}]"), "must be finite"));
                }
            }
            None => {
                if self.pregrasps == 0 || self.pregrasps > limits::MAX_PREGRASPS {
                    return Err(Error::field(
                        "pregrasps",
                        format!("must be in 1..={}, got {}", limits::MAX_PREGRASPS, self.pregrasps),
                    ));
                }
            }
        }
        if let Some(d) = self.distance {
            if !d.is_finite() {
                return Err(Error::field("distance", "must be finite"));
            }
        }
        if let Some(a) = &self.active {
            if a.len() != nq {
                return Err(Error::field("active", format!("expected {nq} flags (one per joint), got {}", a.len())));
            }
        }
        if let Some(q) = &self.q_init {
            if q.len() != nq {
                return Err(Error::field("q_init", format!("expected {nq} values, got {}", q.len())));
            }
            if let Some(i) = q.iter().position(|x| !x.is_finite()) {
                return Err(Error::field(format!("q_init[{i}]"), "must be finite"));
            }
        }
        if let Some(mu) = self.mu {
            if !(mu.is_finite() && mu >= 0.0) {
                return Err(Error::field("mu", format!("must be a non-negative number, got {mu}")));
            }
        }
        self.close.validate(solid)?;
        self.wrench.validate()
    }
}

impl Planner {
    /// Sets up a planner for the hand and the solid object of `scene` (its `pose` and
    /// `contacts` are ignored; its `q` is the initial posture unless the hand default or
    /// [`PlannerOptions::q_init`] says otherwise; its friction `mu` is used for force
    /// closure). Errors name the field: the object must be a solid.
    pub fn new(scene: &Scene, opts: PlannerOptions) -> Result<Planner> {
        let solid = match &scene.object {
            ObjectSpec::Solid(s) => s.clone(),
            _ => {
                return Err(Error::field(
                    "object",
                    "the planner needs a solid object ({\"shape\": sphere|cube|cylinder, \"center\", \"size\"} or {\"shape\": \"mesh\", \"file\"})",
                ))
            }
        };
        let base_model = resolve_hand(&scene.hand)?;
        let nq = base_model.nq();
        opts.validate(nq, &solid)?;
        let defaults = hand_defaults(&base_model, scene.q.as_deref())?;
        let q_init = opts.q_init.clone().unwrap_or(defaults.q_init);
        let centering = opts.centering.unwrap_or(defaults.centering);
        let active = match &opts.active {
            Some(a) => a.clone(),
            None => defaults.active,
        };
        let distance = opts.distance.unwrap_or(defaults.distance);
        let cloud_distance = solid.radius() + distance;
        let mut warnings = vec![];
        let offset_mode = opts.offset.unwrap_or(defaults.offset);
        let (offset, model, hand) = match offset_mode {
            OffsetMode::Toolbox => {
                let o = evaluate_offset(&base_model);
                if o.norm() == 0.0 {
                    (o, base_model.clone(), scene.hand.clone())
                } else {
                    let mut m = apply_offset(&base_model, &o);
                    let keep = limits::MAX_NAME_LEN.saturating_sub(20);
                    m.name = format!("{} (pregrasp offset)", base_model.name.chars().take(keep).collect::<String>());
                    let spec = HandSpec::Custom(hand_to_json(&m));
                    (o, m, spec)
                }
            }
            OffsetMode::None => (Vec3::zeros(), base_model.clone(), scene.hand.clone()),
        };
        let synergies = match &opts.closing {
            PlannerClosing::Joints => None,
            PlannerClosing::Synergies(dz) => {
                let mut bare = scene.clone();
                bare.contacts.clear();
                bare.dzr = None;
                let s = Grasp::from_scene(&bare)?.s;
                if dz.len() != s.ncols() {
                    return Err(Error::field(
                        "closing",
                        format!("expected {} synergy steps (one per synergy), got {}", s.ncols(), dz.len()),
                    ));
                }
                Some(s)
            }
        };
        let mut base = scene.clone();
        if matches!(base.synergies, SynergySpec::Santello) && matches!(hand, HandSpec::Custom(_)) {
            let (_, s) = crate::hands::santello()?;
            base.synergies = SynergySpec::Matrix(s);
            warnings.push(
                "the exported scenes carry the Santello matrix explicitly (the offset hand is a custom hand), so their synergy reference posture is the candidate's q".into(),
            );
        }
        let lateral = if centering { finger_centre(&model, &q_init, &active, opts.close.step)? } else { Vec3::zeros() };
        let mu = opts.mu.unwrap_or(scene.friction.mu);
        let torque_scale = opts.wrench.torque_scale.unwrap_or_else(|| solid.radius());
        let total = opts.poses.as_ref().map(|p| p.len()).unwrap_or(opts.pregrasps);
        Ok(Planner {
            scene: base,
            rng: Rng::new(opts.seed),
            opts,
            model,
            hand,
            solid,
            active,
            q_init,
            distance,
            cloud_distance,
            offset,
            offset_mode,
            lateral,
            defaults_source: defaults.source,
            synergies,
            mu,
            torque_scale,
            total,
            candidates: Vec::with_capacity(total),
            warnings,
        })
    }

    /// `(done, total)` pregrasps.
    pub fn progress(&self) -> (usize, usize) {
        (self.candidates.len(), self.total)
    }

    /// Whether every pregrasp has been evaluated.
    pub fn is_done(&self) -> bool {
        self.candidates.len() >= self.total
    }

    /// The candidates evaluated so far, in generation order.
    pub fn candidates(&self) -> &[Candidate] {
        &self.candidates
    }

    /// The hand that is closed (the model with the pregrasp offset applied).
    pub fn model(&self) -> &HandModel {
        &self.model
    }

    /// The next pregrasp's wrist pose (consumes three random numbers).
    fn next_pose(&mut self) -> Mat4 {
        let i = self.candidates.len();
        if let Some(p) = self.opts.poses.as_ref().and_then(|p| p.get(i)) {
            return *p;
        }
        let (u1, u2, u3) = (self.rng.next_f64(), self.rng.next_f64(), self.rng.next_f64());
        let r = match self.opts.orientations {
            Orientations::ToolboxEuler => rot_x(2.0 * PI * u1) * rot_y(2.0 * PI * u2) * rot_z(2.0 * PI * u3),
            Orientations::Uniform => uniform_rotation(u1, u2, u3),
        };
        let mut pose = pose_from_rotation(&self.solid.center, self.cloud_distance, &r);
        let shift = r * self.lateral;
        for i in 0..3 {
            pose[(i, 3)] -= shift[i];
        }
        pose
    }

    /// Evaluates the next pregrasp; `None` when all are done.
    pub fn step(&mut self) -> Result<Option<&Candidate>> {
        if self.is_done() {
            return Ok(None);
        }
        let pose = self.next_pose();
        let c = self.evaluate(self.candidates.len(), &pose)?;
        self.candidates.push(c);
        Ok(self.candidates.last())
    }

    /// Evaluates every remaining pregrasp.
    pub fn run(&mut self) -> Result<()> {
        while self.step()?.is_some() {}
        Ok(())
    }

    /// Closes the hand with the wrist at `pose` and scores the grasp (does not record it).
    pub fn evaluate(&self, pregrasp: usize, pose: &Mat4) -> Result<Candidate> {
        let closure: Closure = match (&self.opts.closing, &self.synergies) {
            (PlannerClosing::Synergies(dz), Some(s)) => {
                close_hand_synergies(&self.model, pose, &self.q_init, &self.solid, s, dz, &self.opts.close)?
            }
            _ => close_hand(&self.model, pose, &self.q_init, &self.solid, &self.active, &self.opts.close)?,
        };
        let scene = self.scene_of(pose, &closure.q, closure.contact_specs());
        let g = Grasp::from_scene(&scene)?;
        let quality = if g.nc() == 0 {
            QualityIndices {
                warnings: vec!["no contact: the hand closed without touching the object".into()],
                ..Default::default()
            }
        } else {
            quality_indices(&g.g, &g.j, &self.opts.analysis)
        };
        let contacts: Vec<CandidateContact> = g
            .contacts
            .iter()
            .zip(&g.normals)
            .map(|(c, n)| CandidateContact {
                finger: c.finger,
                link: c.link,
                alpha: c.alpha,
                point: c.point,
                normal: n.unwrap_or_else(|| self.solid.inward_normal(&c.point)),
            })
            .collect();
        let (force_closure, epsilon) = if contacts.len() >= 2 {
            let wc: Vec<WrenchContact> =
                contacts.iter().map(|c| WrenchContact { point: c.point, normal: c.normal }).collect();
            let mut wo = self.opts.wrench.clone();
            wo.torque_scale = Some(self.torque_scale);
            let (fc, eps, _) = epsilon_l1(&wc, &self.solid.center, self.mu, Some(self.solid.radius()), &wo)?;
            (fc, eps)
        } else {
            (false, 0.0)
        };
        Ok(Candidate {
            pregrasp,
            pose: *pose,
            q: closure.q.clone(),
            fingers_in_contact: closure.fingers_in_contact(),
            contacts,
            quality,
            force_closure,
            epsilon,
            sweeps: closure.sweeps,
        })
    }

    /// The scene of a closed grasp: the input scene with the planned hand, `pose`, `q`,
    /// the contacts and the solid.
    fn scene_of(&self, pose: &Mat4, q: &[Real], contacts: Vec<ContactSpec>) -> Scene {
        let mut s = self.scene.clone();
        s.hand = self.hand.clone();
        s.pose = *pose;
        s.q = Some(q.to_vec());
        s.contacts = contacts;
        s.object = ObjectSpec::Solid(self.solid.clone());
        s
    }

    /// The scene of a candidate (format v1, analysable with [`crate::analyze`]).
    pub fn candidate_scene(&self, c: &Candidate) -> Scene {
        let contacts = c
            .contacts
            .iter()
            .map(|k| ContactSpec {
                finger: k.finger,
                place: crate::scene::ContactPlace::Link { link: k.link, alpha: k.alpha },
                kind: crate::scene::ContactType::HardFinger,
            })
            .collect();
        self.scene_of(&c.pose, &c.q, contacts)
    }

    /// The candidates evaluated so far, ranked best first (see the module docs).
    pub fn ranked(&self) -> Vec<Candidate> {
        let q = self.opts.quality;
        let fcf = self.opts.force_closure_first;
        let mut v = self.candidates.clone();
        v.sort_by(|a, b| {
            a.tier(q, fcf)
                .cmp(&b.tier(q, fcf))
                .then_with(|| {
                    let (x, y) = (a.quality.get(q).unwrap_or(0.0), b.quality.get(q).unwrap_or(0.0));
                    match q.better() {
                        Better::Larger => y.total_cmp(&x),
                        Better::Smaller => x.total_cmp(&y),
                    }
                })
                .then_with(|| a.pregrasp.cmp(&b.pregrasp))
        });
        v
    }

    /// The result so far (ranked candidates and the settings used).
    pub fn result(&self) -> Plan {
        let candidates = self.ranked();
        let best = candidates.first().filter(|c| c.quality.get(self.opts.quality).is_some()).map(|_| 0);
        let best_scene = best.and_then(|i| candidates.get(i)).map(|c| self.candidate_scene(c));
        Plan {
            candidates,
            best,
            best_scene,
            quality: self.opts.quality,
            seed: self.opts.seed,
            pregrasps: self.total,
            distance: self.distance,
            cloud_distance: self.cloud_distance,
            offset: self.offset,
            offset_mode: self.offset_mode,
            active: self.active.clone(),
            q_init: self.q_init.clone(),
            defaults_source: self.defaults_source.clone(),
            mu: self.mu,
            torque_scale: self.torque_scale,
            torque_scale_source: if self.opts.wrench.torque_scale.is_some() { "option" } else { "object_radius" },
            cone_edges: self.opts.wrench.cone_edges,
            force_closure_first: self.opts.force_closure_first,
            hand: self.hand.clone(),
            warnings: self.warnings.clone(),
        }
    }
}

/// The planner's result.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// Ranked best first.
    pub candidates: Vec<Candidate>,
    /// Index in `candidates` of the best grasp (0), `None` when no candidate has a
    /// defined index.
    pub best: Option<usize>,
    /// The best grasp as a scene (format v1).
    pub best_scene: Option<Scene>,
    pub quality: QualityIndex,
    pub seed: u64,
    pub pregrasps: usize,
    /// `D`.
    pub distance: Real,
    /// `gauge + D`.
    pub cloud_distance: Real,
    pub offset: Vec3,
    pub offset_mode: OffsetMode,
    pub active: Vec<bool>,
    pub q_init: Vec<Real>,
    pub defaults_source: String,
    pub mu: Real,
    /// Torque scale of the epsilon and where it came from (`"object_radius"`: the solid's
    /// bounding radius, or `"option"`).
    pub torque_scale: Real,
    pub torque_scale_source: &'static str,
    pub cone_edges: usize,
    pub force_closure_first: bool,
    /// The hand that was closed (with the offset: a custom hand).
    pub hand: HandSpec,
    pub warnings: Vec<String>,
}

/// Runs the planner on `scene` (see [`Planner::new`]).
pub fn plan(scene: &Scene, opts: PlannerOptions) -> Result<Plan> {
    let mut p = Planner::new(scene, opts)?;
    p.run()?;
    Ok(p.result())
}

fn opt_num(x: Option<Real>) -> Value {
    x.map(num).unwrap_or(Value::Null)
}

/// A candidate as JSON (`rank` is its position in the ranking).
pub fn candidate_to_json(c: &Candidate, rank: usize, quality: QualityIndex, force_closure_first: bool) -> Value {
    json!({
        "rank": rank,
        "pregrasp": c.pregrasp,
        "usable": c.tier(quality, force_closure_first) < 2,
        "quality": {
            "mev": opt_num(c.quality.mev),
            "gii": opt_num(c.quality.gii),
            "msvg": opt_num(c.quality.msvg),
            "dtsc": opt_num(c.quality.dtsc),
            "uot": opt_num(c.quality.uot),
        },
        "q": vec_to_json(&c.q),
        "pose": mat4_to_json(&c.pose),
        "contacts": c.contacts.iter().map(|k| json!({
            "finger": k.finger,
            "link": k.link,
            "alpha": num(k.alpha),
            "point": vec3_to_json(&k.point),
            "normal": vec3_to_json(&k.normal),
        })).collect::<Vec<_>>(),
        "fingers_in_contact": c.fingers_in_contact,
        "force_closure": c.force_closure,
        "epsilon": num(c.epsilon),
        "sweeps": c.sweeps,
        "warnings": c.quality.warnings,
    })
}

impl Plan {
    /// The plan as JSON: `{"candidates": [{"rank", "pregrasp", "quality": {mev, gii, msvg,
    /// dtsc, uot}, "q", "pose", "contacts", "force_closure", "epsilon", ...}], "best",
    /// "best_scene", and the settings used}`.
    pub fn to_json(&self) -> Value {
        let fcf = self.force_closure_first;
        let hand = match &self.hand {
            HandSpec::Builtin(n) => json!({ "model": n }),
            HandSpec::Custom(v) => v.clone(),
            HandSpec::Robot(r) => r.to_value(),
        };
        json!({
            "candidates": self.candidates.iter().enumerate().map(|(i, c)| candidate_to_json(c, i, self.quality, fcf)).collect::<Vec<_>>(),
            "best": self.best,
            "quality": self.quality.name(),
            "better": match self.quality.better() { Better::Larger => "larger", Better::Smaller => "smaller" },
            "seed": self.seed,
            "pregrasps": self.pregrasps,
            "distance": num(self.distance),
            "cloud_distance": num(self.cloud_distance),
            "offset": vec3_to_json(&self.offset),
            "offset_mode": match self.offset_mode { OffsetMode::Toolbox => "toolbox", OffsetMode::None => "none" },
            "active": self.active,
            "q_init": vec_to_json(&self.q_init),
            "defaults": self.defaults_source,
            "mu": num(self.mu),
            "torque_scale": num(self.torque_scale),
            "torque_scale_source": self.torque_scale_source,
            "cone_edges": self.cone_edges,
            "hand": hand,
            "best_scene": self.best_scene.as_ref().map(|s| s.to_value()).unwrap_or(Value::Null),
            "warnings": self.warnings,
        })
    }
}

/// The paper's planner example (Table II): the three-fingered hand, a 50 mm cube at
/// `[Roty(-pi/6), (-10, 60, -40)]`, `n` pregrasps (the paper: 10) with `seed`, ranked by
/// GII. Returns the ranges of the five indices over the candidates touching with all
/// three fingers, the toolbox's ranges for comparison (`shared/reference/README.md`),
/// and the whole plan.
pub fn paper_example(n: usize, seed: u64) -> Result<Value> {
    let (s, c) = (PI / 6.0).sin_cos();
    let solid = Solid {
        shape: crate::scene::Shape::Cube,
        center: Vec3::new(-10.0, 60.0, -40.0),
        size: vec![50.0],
        // Roty(-pi/6).
        rotation: Mat3::new(c, 0.0, -s, 0.0, 1.0, 0.0, s, 0.0, c),
        mesh: None,
    };
    let mut scene = Scene::new(HandSpec::Builtin("three_fingered".into()));
    scene.object = ObjectSpec::Solid(solid);
    let p = plan(&scene, PlannerOptions { pregrasps: n, seed, quality: QualityIndex::Gii, ..Default::default() })?;
    let full: Vec<&Candidate> = p.candidates.iter().filter(|c| c.fingers_in_contact == 3).collect();
    let range = |q: QualityIndex| -> Value {
        let v: Vec<Real> = full.iter().filter_map(|c| c.quality.get(q)).collect();
        if v.is_empty() {
            return Value::Null;
        }
        json!([
            num(v.iter().copied().fold(Real::INFINITY, Real::min)),
            num(v.iter().copied().fold(Real::NEG_INFINITY, Real::max))
        ])
    };
    Ok(json!({
        "example": "planner",
        "description": "SGgraspPlanner: three_fingered, cube 50 mm at [Roty(-pi/6), (-10, 60, -40)], ranked by GII",
        "pregrasps": n,
        "seed": seed,
        "three_finger_candidates": full.len(),
        "ranges_three_fingers": {
            "mev": range(QualityIndex::Mev),
            "gii": range(QualityIndex::Gii),
            "msvg": range(QualityIndex::Msvg),
            "dtsc": range(QualityIndex::Dtsc),
            "uot": range(QualityIndex::Uot),
        },
        "toolbox_ranges": { "mev": [3.56e3, 4.89e3], "gii": [0.0275, 0.0327], "msvg": [1.62, 1.73], "dtsc": [0.19, 0.31], "uot": [103.0, 175.0] },
        "force_closure_candidates": p.candidates.iter().filter(|c| c.force_closure).count(),
        "plan": p.to_json(),
    }))
}
