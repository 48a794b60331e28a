//! The page's sliders: the range and step of a joint slider (the joint's limits, widened
//! to hold its value) and of a synergy slider (the session's activation range).

use serde::{Serialize, Serializer};

use super::summary::SynergySliders;
use crate::math::Real;
use crate::{Error, Result};

/// How many steps a slider's range is divided into (keyboard and drag resolution).
pub const SLIDER_STEPS: Real = 400.0;

/// The smallest span a joint slider's step is computed from (rad), for equal limits.
pub const MIN_JOINT_SPAN: Real = 1e-6;

/// A slider's range `[min, max]` and step, serialised as `[min, max, step]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SliderRange {
    pub min: Real,
    pub max: Real,
    pub step: Real,
}

impl Serialize for SliderRange {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        [self.min, self.max, self.step].serialize(s)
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

/// Every slider of the page: `joints[i]` for joint `i` of `q` (nq), `synergies[k]` for
/// activation `k` (nz; none for identity synergies). Serialised as
/// `{"joints": [[min, max, step], ...], "synergies": [...]}`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Sliders {
    pub joints: Vec<SliderRange>,
    pub synergies: Vec<SliderRange>,
}

/// The limits of a joint the model gives none for (rad).
pub const UNLIMITED_JOINT: (Real, Real) = (-3.15, 3.15);

/// The sliders of posture `q` (nq, rad) of a hand whose joint limits are `limits` (in `q`
/// order, as [`crate::kinematics::HandModel::limits`]; a missing entry is
/// [`UNLIMITED_JOINT`]) and of the synergy sliders' state. Errors name `q` when `q` and
/// `limits` disagree in length.
pub fn sliders_of(limits: &[(Real, Real)], q: &[Real], synergies: &SynergySliders) -> Result<Sliders> {
    if !limits.is_empty() && limits.len() != q.len() {
        return Err(Error::field("q", format!("expected {} joint values, got {}", limits.len(), q.len())));
    }
    let joints = q
        .iter()
        .enumerate()
        .map(|(i, &v)| {
            let (lo, hi) = limits.get(i).copied().unwrap_or(UNLIMITED_JOINT);
            joint_slider(lo, hi, v)
        })
        .collect();
    let synergies = if synergies.kind == "identity" {
        vec![]
    } else {
        synergies.ranges.iter().map(|&[lo, hi]| synergy_slider(lo, hi)).collect()
    };
    Ok(Sliders { joints, synergies })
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
    fn sliders_follow_the_limits_in_q_order_and_serialise_as_triples() {
        let scene = crate::bench::reference_scene().unwrap();
        let mut session = crate::interaction::Session::open(scene).unwrap();
        let model = session.report.grasp.model.clone();
        let mut q = session.report.grasp.kin.q.clone();
        q[3] = model.limits[3].1 + 0.25;
        session.set_q(q.clone()).unwrap();
        let s = session.sliders().unwrap();
        assert_eq!(s.joints.len(), model.nq());
        assert_eq!(s.joints[3].max, q[3], "widened to hold q[3]");
        for (i, j) in s.joints.iter().enumerate() {
            assert!(j.min <= q[i] && q[i] <= j.max && j.step > 0.0, "joint {i}: {j:?}");
            assert_eq!(*j, joint_slider(model.limits[i].0, model.limits[i].1, q[i]), "joint {i}");
        }
        let state = session.state();
        assert_eq!(state.synergies.kind, "santello");
        assert_eq!(s.synergies.len(), state.synergies.ranges.len());
        assert_eq!(s.synergies[0], synergy_slider(state.synergies.ranges[0][0], state.synergies.ranges[0][1]));
        let v = serde_json::to_value(&s).unwrap();
        assert_eq!(v["joints"][3], json!([s.joints[3].min, s.joints[3].max, s.joints[3].step]));
        assert_eq!(v["synergies"].as_array().map(Vec::len), Some(s.synergies.len()));
        let mut identity = state.synergies.clone();
        identity.kind = "identity";
        assert!(sliders_of(&model.limits, &q, &identity).unwrap().synergies.is_empty());
        assert_eq!(sliders_of(&model.limits, &q[1..], &identity).unwrap_err().path(), Some("q"));
    }

    #[test]
    fn a_robot_hands_sliders_take_each_joints_own_limits() {
        // LEAP's URDF lists its joints in an order that does not follow the fingers: the
        // slider of q[i] must carry joint i's limits, not those of the i-th chain joint.
        let scene = crate::Scene::from_json(
            r#"{"version": 1, "hand": {"urdf": "models/hands/leap_hand_urdf/leap_hand_right.urdf"}}"#,
        )
        .unwrap();
        let model = crate::grasp::resolve_hand(&scene.hand).unwrap();
        assert!(!model.q_map.is_empty(), "LEAP's joints are not finger by finger");
        let q = vec![0.0; model.nq()];
        let none = crate::interaction::summary::SynergySliders {
            kind: "identity",
            ranges: vec![],
            reference: vec![],
            residual: 0.0,
            santello_available: false,
            z: vec![],
        };
        let s = sliders_of(&model.limits, &q, &none).unwrap();
        for (i, j) in s.joints.iter().enumerate() {
            let (lo, hi) = model.limits[i];
            assert_eq!(
                (j.min, j.max),
                (lo.min(hi).min(0.0), lo.max(hi).max(0.0)),
                "joint {i} ({})",
                model.joint_names[i]
            );
        }
        // The page groups the sliders by finger through the state's q indices, and each
        // finger's limits are its own joints' limits.
        let state = crate::interaction::Session::open(scene).unwrap().state();
        let mut seen: Vec<usize> = state.hand.fingers.iter().flat_map(|f| f.joints.iter().copied()).collect();
        let chain_order = seen.clone();
        seen.sort_unstable();
        assert_eq!(seen, (0..model.nq()).collect::<Vec<_>>(), "every q index once");
        assert_ne!(chain_order, seen, "the fingers' joints are not in q order");
        for f in &state.hand.fingers {
            for (k, &i) in f.joints.iter().enumerate() {
                let (lo, hi) = model.limits[i];
                assert_eq!(f.limits[k], [lo.min(hi), lo.max(hi)], "{} joint {k} (q[{i}])", f.name);
            }
        }
    }
}
