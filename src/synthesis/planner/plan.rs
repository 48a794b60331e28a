//! The planner's result, its JSON output and the paper's planner example.

use super::{Candidate, OffsetMode, Planner, PlannerOptions};
use crate::analysis::quality::{Better, QualityIndex};
use crate::error::Result;
use crate::json::{mat4_to_json, num, vec3_to_json, vec_to_json};
use crate::kinematics::HandModel;
use crate::math::{Mat3, Real, Vec3};
use crate::scene::{HandSpec, ObjectSpec, Scene, Solid};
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
        "contacts": c.contacts.iter().map(|k| {
            let mut v = json!({
                "finger": k.finger,
                "link": k.link,
                "alpha": num(k.alpha),
                "point": vec3_to_json(&k.point),
                "normal": vec3_to_json(&k.normal),
            });
            if let Some((name, p)) = &k.named {
                v["link_name"] = json!(name);
                v["link_point"] = vec3_to_json(p);
            }
            v
        }).collect::<Vec<_>>(),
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
