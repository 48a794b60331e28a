//! The page's sliders: the range and step of a joint slider (the joint's limits, widened
//! to hold its value) and of a synergy slider (the session's activation range).

use serde_json::Value;

use crate::math::Real;
use crate::{Error, Result};

/// How many steps a slider's range is divided into (keyboard and drag resolution).
pub const SLIDER_STEPS: Real = 400.0;

/// The smallest span a joint slider's step is computed from (rad), for equal limits.
pub const MIN_JOINT_SPAN: Real = 1e-6;

/// A slider's range `[min, max]` and step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SliderRange {
    pub min: Real,
    pub max: Real,
    pub step: Real,
}

impl SliderRange {
    /// `[min, max, step]`.
    pub fn to_json(&self) -> Value {
        serde_json::json!([self.min, self.max, self.step])
    }
}

/// A joint slider: the limits `[lo, hi]` (rad), widened to hold the joint value `q` (a
/// posture outside its limits still shows), in [`SLIDER_STEPS`] steps of the limits'
/// span (at least [`MIN_JOINT_SPAN`]).
pub fn joint_slider(lo: Real, hi: Real, q: Real) -> SliderRange {
    let (lo, hi) = (lo.min(hi), lo.max(hi));
    SliderRange { min: lo.min(q), max: hi.max(q), step: (hi - lo).max(MIN_JOINT_SPAN) / SLIDER_STEPS }
}

/// A synergy slider over the session's activation range `[lo, hi]` (which already holds
/// `z`), in [`SLIDER_STEPS`] steps.
pub fn synergy_slider(lo: Real, hi: Real) -> SliderRange {
    SliderRange { min: lo, max: hi, step: (hi - lo) / SLIDER_STEPS }
}

/// Every slider of the page: `joints[i]` for joint `i` (nq), `synergies[k]` for
/// activation `k` (nz; none for identity synergies).
#[derive(Debug, Clone, PartialEq)]
pub struct Sliders {
    pub joints: Vec<SliderRange>,
    pub synergies: Vec<SliderRange>,
}

fn pair(v: &Value, path: &str) -> Result<(Real, Real)> {
    match v.as_array().map(|a| a.as_slice()) {
        Some([a, b]) => match (a.as_f64(), b.as_f64()) {
            (Some(a), Some(b)) => Ok((a, b)),
            _ => Err(Error::field(path, "expected two numbers")),
        },
        _ => Err(Error::field(path, "expected [min, max]")),
    }
}

/// The sliders of the controls' state (the session's `state_json`: `q`,
/// `hand.fingers[].limits` and `joints` (each joint's place in `q`; without it, `q` is
/// finger by finger from `first_joint`), `synergies.kind` and `ranges`). A joint without
/// limits gets `[-3.15, 3.15]`.
pub fn sliders_of_state(state: &Value) -> Result<Sliders> {
    let q = state["q"].as_array().ok_or_else(|| Error::field("q", "expected an array"))?;
    let mut limits = vec![(-3.15, 3.15); q.len()];
    let fingers =
        state["hand"]["fingers"].as_array().ok_or_else(|| Error::field("hand.fingers", "expected an array"))?;
    for (f, finger) in fingers.iter().enumerate() {
        let first = finger["first_joint"].as_u64().unwrap_or(0) as usize;
        let places = finger["joints"].as_array();
        for (k, l) in finger["limits"].as_array().into_iter().flatten().enumerate() {
            let i =
                match places {
                    Some(p) => p.get(k).and_then(Value::as_u64).ok_or_else(|| {
                        Error::field(format!("hand.fingers[{f}].joints[{k}]"), "expected a joint index")
                    })? as usize,
                    None => first + k,
                };
            if let Some(slot) = limits.get_mut(i) {
                *slot = pair(l, &format!("hand.fingers[{f}].limits[{k}]"))?;
            }
        }
    }
    let joints = q
        .iter()
        .zip(&limits)
        .enumerate()
        .map(|(i, (v, &(lo, hi)))| {
            let q = v.as_f64().ok_or_else(|| Error::field(format!("q[{i}]"), "expected a number"))?;
            Ok(joint_slider(lo, hi, q))
        })
        .collect::<Result<_>>()?;
    let synergies = if state["synergies"]["kind"] == "identity" {
        vec![]
    } else {
        let ranges = state["synergies"]["ranges"].as_array().into_iter().flatten();
        ranges
            .enumerate()
            .map(|(k, r)| pair(r, &format!("synergies.ranges[{k}]")).map(|(lo, hi)| synergy_slider(lo, hi)))
            .collect::<Result<_>>()?
    };
    Ok(Sliders { joints, synergies })
}

impl Sliders {
    /// `{"joints": [[min, max, step], ...], "synergies": [...]}`.
    pub fn to_json(&self) -> Value {
        serde_json::json!({
            "joints": self.joints.iter().map(SliderRange::to_json).collect::<Vec<_>>(),
            "synergies": self.synergies.iter().map(SliderRange::to_json).collect::<Vec<_>>(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn joint_slider_holds_the_value_and_steps_over_the_limits() {
        let s = joint_slider(-1.0, 1.0, 0.5);
        assert_eq!((s.min, s.max), (-1.0, 1.0));
        assert!((s.step - 2.0 / 400.0).abs() < 1e-15);
        // Outside the limits: widened, the step still from the limits.
        let s = joint_slider(-1.0, 1.0, 1.7);
        assert_eq!((s.min, s.max), (-1.0, 1.7));
        assert!((s.step - 0.005).abs() < 1e-15);
        // Swapped or equal limits.
        assert_eq!(joint_slider(1.0, -1.0, 0.0), joint_slider(-1.0, 1.0, 0.0));
        assert!(joint_slider(0.3, 0.3, 0.3).step > 0.0);
        let s = synergy_slider(-2.0, 6.0);
        assert_eq!((s.min, s.max, s.step), (-2.0, 6.0, 0.02));
    }

    #[test]
    fn sliders_of_the_page_state() {
        let scene = crate::bench::reference_scene().unwrap();
        let r = crate::analyze(&scene).unwrap();
        let g = &r.grasp;
        let offsets = g.model.joint_offsets();
        let fingers: Vec<Value> = g
            .model
            .fingers
            .iter()
            .zip(&offsets)
            .map(|(f, &o)| {
                json!({ "first_joint": o, "limits": (0..f.n_joints()).map(|k| { let (a, b) = g.model.limits[o + k]; json!([a, b]) }).collect::<Vec<_>>() })
            })
            .collect();
        let mut q = g.kin.q.clone();
        q[3] = g.model.limits[3].1 + 0.25;
        let state = json!({ "q": q, "hand": { "fingers": fingers }, "synergies": { "kind": "santello", "ranges": [[-1, 2], [-3, 3]] } });
        let s = sliders_of_state(&state).unwrap();
        assert_eq!(s.joints.len(), g.nq());
        assert_eq!(s.joints[3].max, q[3], "widened to hold q[3]");
        for (i, j) in s.joints.iter().enumerate() {
            assert!(j.min <= q[i] && q[i] <= j.max && j.step > 0.0, "joint {i}: {j:?}");
        }
        assert_eq!(s.synergies, vec![synergy_slider(-1.0, 2.0), synergy_slider(-3.0, 3.0)]);
        let mut identity = state.clone();
        identity["synergies"]["kind"] = json!("identity");
        assert!(sliders_of_state(&identity).unwrap().synergies.is_empty());
        let mut bad = state;
        bad["hand"]["fingers"][1]["limits"][0] = json!([0, "x"]);
        assert_eq!(sliders_of_state(&bad).unwrap_err().path(), Some("hand.fingers[1].limits[0]"));
    }

    /// LEAP's URDF lists each finger's side joint before its flexion joint, while the
    /// chain from the palm meets them the other way round: `q` (document order) is not
    /// finger by finger, and every slider must take its own joint's limits.
    #[test]
    fn sliders_of_the_leap_urdf_take_each_joints_own_limits() {
        let scene = crate::Scene::from_value(&json!({
            "version": 1, "hand": { "urdf": "models/hands/leap_hand_urdf/leap_hand_right.urdf" } }))
        .unwrap();
        let s = crate::interaction::Session::open(scene).unwrap();
        let model = &s.report.grasp.model;
        assert!(!model.q_map.is_empty(), "LEAP's q is not finger by finger");
        let state = serde_json::to_value(s.state()).unwrap();
        let sliders = sliders_of_state(&state).unwrap();
        assert_eq!(sliders.joints.len(), model.nq());
        for (i, (j, &(lo, hi))) in sliders.joints.iter().zip(&model.limits).enumerate() {
            let want = (lo.min(hi).min(0.0), lo.max(hi).max(0.0));
            assert_eq!((j.min, j.max), want, "joint {i} ({})", model.joint_names[i]);
        }
        // Each finger lists its chain's joints with their own places in q and limits.
        let mut reordered = 0;
        for (f, finger) in state["hand"]["fingers"].as_array().unwrap().iter().enumerate() {
            let o = model.joint_offsets()[f];
            for k in 0..model.fingers[f].n_joints() {
                let i = finger["joints"][k].as_u64().unwrap() as usize;
                assert_eq!(i, model.q_map[o + k]);
                let (lo, hi) = model.limits[i];
                assert_eq!(finger["limits"][k], json!([lo.min(hi), lo.max(hi)]), "finger {f} joint {k}");
                reordered += usize::from(model.limits[o + k] != model.limits[i]);
            }
        }
        assert!(reordered > 0, "limits by chain position would be other joints' limits");
        assert_eq!(state["hand"]["joint_names"].as_array().unwrap().len(), model.nq());
        assert_eq!(state["hand"]["joint_names"][0], json!(model.joint_names[0]));
    }
}
