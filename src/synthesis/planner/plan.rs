//! The planner's result, its JSON output and the paper's planner example.

use super::{Candidate, OffsetMode, Planner, PlannerOptions};
use crate::analysis::quality::{Better, QualityIndex};
use crate::error::Result;
use crate::json::{mat4_to_json, num, vec3_to_json};
use crate::kinematics::HandModel;
use crate::math::{Mat3, Real, Vec3};
use crate::report::ser;
use crate::scene::{HandSpec, ObjectSpec, Scene, Solid};
use serde::{Serialize, Serializer};
use serde_json::{json, Value};
use std::f64::consts::PI;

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
    /// The distance from the object's centre to every pregrasp's wrist: `gauge + D` (the
    /// toolbox's rule), the grasp point's distance for a robot description
    /// ([`super::grasp_point`]).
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

/// The five indices of a candidate (`null` where undefined), keys sorted.
#[derive(Serialize)]
struct QualityOut {
    #[serde(serialize_with = "ser::opt_number")]
    dtsc: Option<Real>,
    #[serde(serialize_with = "ser::opt_number")]
    gii: Option<Real>,
    #[serde(serialize_with = "ser::opt_number")]
    mev: Option<Real>,
    #[serde(serialize_with = "ser::opt_number")]
    msvg: Option<Real>,
    #[serde(serialize_with = "ser::opt_number")]
    uot: Option<Real>,
}

#[derive(Serialize)]
struct ContactOut<'a> {
    #[serde(serialize_with = "ser::opt_number")]
    alpha: Option<Real>,
    /// `null` for a palm contact (as the report's contacts), as `alpha`.
    finger: Option<usize>,
    link: Option<usize>,
    /// A collision-geometry contact of a robot hand: the named link and the point in its
    /// frame (mm).
    #[serde(skip_serializing_if = "Option::is_none")]
    link_name: Option<&'a str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    link_point: Option<[Real; 3]>,
    #[serde(serialize_with = "ser::vec3")]
    normal: &'a Vec3,
    #[serde(serialize_with = "ser::vec3")]
    point: &'a Vec3,
}

/// A candidate as the planner's output writes it (keys sorted, as every JSON output of
/// the engine).
#[derive(Serialize)]
struct CandidateOut<'a> {
    contacts: Vec<ContactOut<'a>>,
    #[serde(serialize_with = "ser::number")]
    epsilon: Real,
    fingers_in_contact: usize,
    force_closure: bool,
    #[serde(serialize_with = "ser::mat4")]
    pose: &'a crate::math::Mat4,
    pregrasp: usize,
    #[serde(serialize_with = "ser::numbers")]
    q: &'a [Real],
    quality: QualityOut,
    rank: usize,
    sweeps: usize,
    usable: bool,
    warnings: &'a [String],
}

impl<'a> CandidateOut<'a> {
    fn new(c: &'a Candidate, rank: usize, quality: QualityIndex, force_closure_first: bool) -> Self {
        let q = &c.quality;
        CandidateOut {
            contacts: c
                .contacts
                .iter()
                .map(|k| ContactOut {
                    alpha: (!k.palm).then_some(k.alpha),
                    finger: (!k.palm).then_some(k.finger),
                    link: (!k.palm).then_some(k.link),
                    link_name: k.named.as_ref().map(|n| n.0.as_str()),
                    link_point: k.named.as_ref().map(|n| [n.1.x, n.1.y, n.1.z]),
                    normal: &k.normal,
                    point: &k.point,
                })
                .collect(),
            epsilon: c.epsilon,
            fingers_in_contact: c.fingers_in_contact,
            force_closure: c.force_closure,
            pose: &c.pose,
            pregrasp: c.pregrasp,
            q: &c.q,
            quality: QualityOut { dtsc: q.dtsc, gii: q.gii, mev: q.mev, msvg: q.msvg, uot: q.uot },
            rank,
            sweeps: c.sweeps,
            usable: c.tier(quality, force_closure_first) < 2,
            warnings: &q.warnings,
        }
    }
}

/// A candidate as JSON (`rank` is its position in the ranking): `{"rank", "pregrasp",
/// "usable", "quality": {mev, gii, msvg, dtsc, uot}, "q", "pose", "contacts": [{finger,
/// link, alpha, point, normal, link_name?, link_point?}], "fingers_in_contact",
/// "force_closure", "epsilon", "sweeps", "warnings"}` (a palm contact's `finger`, `link`
/// and `alpha` are `null`).
pub fn candidate_to_json(c: &Candidate, rank: usize, quality: QualityIndex, force_closure_first: bool) -> Value {
    serde_json::to_value(CandidateOut::new(c, rank, quality, force_closure_first)).unwrap_or_default()
}

/// The plan as its output writes it (keys sorted).
#[derive(Serialize)]
struct PlanOut<'a> {
    active: &'a [bool],
    best: Option<usize>,
    best_scene: Option<Value>,
    better: &'static str,
    candidates: Vec<CandidateOut<'a>>,
    #[serde(serialize_with = "ser::number")]
    cloud_distance: Real,
    cone_edges: usize,
    defaults: &'a str,
    #[serde(serialize_with = "ser::number")]
    distance: Real,
    hand: Value,
    #[serde(serialize_with = "ser::number")]
    mu: Real,
    #[serde(serialize_with = "ser::vec3")]
    offset: &'a Vec3,
    offset_mode: &'static str,
    pregrasps: usize,
    #[serde(serialize_with = "ser::numbers")]
    q_init: &'a [Real],
    quality: &'static str,
    seed: u64,
    #[serde(serialize_with = "ser::number")]
    torque_scale: Real,
    torque_scale_source: &'static str,
    warnings: &'a [String],
}

impl Serialize for Plan {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        let fcf = self.force_closure_first;
        PlanOut {
            active: &self.active,
            best: self.best,
            best_scene: self.best_scene.as_ref().map(|s| s.to_value()),
            better: match self.quality.better() {
                Better::Larger => "larger",
                Better::Smaller => "smaller",
            },
            candidates: self
                .candidates
                .iter()
                .enumerate()
                .map(|(i, c)| CandidateOut::new(c, i, self.quality, fcf))
                .collect(),
            cloud_distance: self.cloud_distance,
            cone_edges: self.cone_edges,
            defaults: &self.defaults_source,
            distance: self.distance,
            hand: match &self.hand {
                HandSpec::Builtin(n) => json!({ "model": n }),
                HandSpec::Custom(v) => v.clone(),
                HandSpec::Robot(r) => r.to_value(),
            },
            mu: self.mu,
            offset: &self.offset,
            offset_mode: match self.offset_mode {
                OffsetMode::Toolbox => "toolbox",
                OffsetMode::None => "none",
            },
            pregrasps: self.pregrasps,
            q_init: &self.q_init,
            quality: self.quality.name(),
            seed: self.seed,
            torque_scale: self.torque_scale,
            torque_scale_source: self.torque_scale_source,
            warnings: &self.warnings,
        }
        .serialize(s)
    }
}

impl Plan {
    /// The plan as JSON: `{"candidates": [{"rank", "pregrasp", "quality": {mev, gii, msvg,
    /// dtsc, uot}, "q", "pose", "contacts", "force_closure", "epsilon", ...}], "best",
    /// "best_scene", and the settings used}` (the serialisation of [`Plan`]).
    pub fn to_json(&self) -> Value {
        serde_json::to_value(self).unwrap_or_default()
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
    let range = |q: QualityIndex| -> Option<Range> {
        let v: Vec<Real> = full.iter().filter_map(|c| c.quality.get(q)).collect();
        (!v.is_empty()).then(|| {
            Range([
                v.iter().copied().fold(Real::INFINITY, Real::min),
                v.iter().copied().fold(Real::NEG_INFINITY, Real::max),
            ])
        })
    };
    let example = PlannerExample {
        description: "SGgraspPlanner: three_fingered, cube 50 mm at [Roty(-pi/6), (-10, 60, -40)], ranked by GII",
        example: "planner",
        force_closure_candidates: p.candidates.iter().filter(|c| c.force_closure).count(),
        pregrasps: n,
        ranges_three_fingers: Ranges {
            dtsc: range(QualityIndex::Dtsc),
            gii: range(QualityIndex::Gii),
            mev: range(QualityIndex::Mev),
            msvg: range(QualityIndex::Msvg),
            uot: range(QualityIndex::Uot),
        },
        seed,
        three_finger_candidates: full.len(),
        toolbox_ranges: Ranges {
            dtsc: Some(Range([0.19, 0.31])),
            gii: Some(Range([0.0275, 0.0327])),
            mev: Some(Range([3.56e3, 4.89e3])),
            msvg: Some(Range([1.62, 1.73])),
            uot: Some(Range([103.0, 175.0])),
        },
        plan: &p,
    };
    serde_json::to_value(example).map_err(|e| crate::Error::numerical("example", e.to_string()))
}

/// An interval `[min, max]` of an index over candidates.
#[derive(Serialize)]
struct Range(#[serde(serialize_with = "ser::numbers")] [Real; 2]);

/// The five indices' ranges (`null` where no candidate defines one), keys sorted.
#[derive(Serialize)]
struct Ranges {
    dtsc: Option<Range>,
    gii: Option<Range>,
    mev: Option<Range>,
    msvg: Option<Range>,
    uot: Option<Range>,
}

/// [`paper_example`]'s output (keys sorted).
#[derive(Serialize)]
struct PlannerExample<'a> {
    description: &'static str,
    example: &'static str,
    force_closure_candidates: usize,
    plan: &'a Plan,
    pregrasps: usize,
    ranges_three_fingers: Ranges,
    seed: u64,
    three_finger_candidates: usize,
    toolbox_ranges: Ranges,
}
