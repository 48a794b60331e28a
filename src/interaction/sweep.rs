//! Sweeps of one slider: the session's posture with one synergy activation or one joint
//! moved over `n` evenly spaced values of its slider's range (as the page defines it:
//! [`Session::sliders`]), every other input kept,
//! and each posture analysed for the quality indices of `J` (the report's `quality` key,
//! by the same function), force closure and the L1 epsilon (the expanding inner
//! polytope, [`EpsilonMethod::Search`]: exact, without the hull's volume or the
//! L-infinity epsilon the report adds).
//!
//! Also the singular values of the grasp matrix `G` and the hand Jacobian `J` of the
//! report ([`Spectra`]), for the page's bar charts.

use std::ops::Range;

use serde::Serialize;

use super::session::Session;
use super::sliders::SliderRange;
use crate::analysis::quality::{quality_indices_of, QualityIndices};
use crate::analysis::wrench_space::{contacts_of_grasp, epsilon_l1, EpsilonMethod, WrenchOptions};
use crate::analysis::{Options, Prepared};
use crate::error::{Error, Result};
use crate::grasp::Grasp;
use crate::math::Real;
use crate::scene::Scene;

/// Fewest values of a sweep.
pub const MIN_SWEEP_POINTS: usize = 2;
/// Most values of a sweep.
pub const MAX_SWEEP_POINTS: usize = 200;

/// What a sweep moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SweepTarget {
    /// Synergy activation `z[k]` (`q = reference + S z`, the other activations kept).
    Synergy(usize),
    /// Joint `q[i]` (rad; the other joints kept).
    Joint(usize),
}

impl SweepTarget {
    /// `"synergy"` or `"joint"` with its index (errors name `target`).
    pub fn parse(kind: &str, index: usize) -> Result<SweepTarget> {
        match kind {
            "synergy" => Ok(SweepTarget::Synergy(index)),
            "joint" => Ok(SweepTarget::Joint(index)),
            other => Err(Error::field("target", format!("unknown sweep target '{other}' (synergy, joint)"))),
        }
    }
}

/// The quality indices of `J` along a sweep (one entry per value; `None` where the
/// report's index is `null`: a singular grasp).
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct SweepQuality {
    pub mev: Vec<Option<Real>>,
    pub gii: Vec<Option<Real>>,
    pub msvg: Vec<Option<Real>>,
    pub dtsc: Vec<Option<Real>>,
    pub uot: Vec<Option<Real>>,
}

/// A sweep: the swept values (the activation, or the joint angle in rad), the analysis of
/// each posture, and the slider's current value.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Sweep {
    pub values: Vec<Real>,
    pub quality: SweepQuality,
    /// The L1 Ferrari-Canny epsilon (0 without force closure, and where the wrench space
    /// is undefined: no contacts, an undefined normal).
    pub epsilon_l1: Vec<Real>,
    pub force_closure: Vec<bool>,
    /// The slider's value in the session.
    pub current: Real,
}

/// One posture's numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepPoint {
    pub quality: QualityIndices,
    pub epsilon_l1: Real,
    pub force_closure: bool,
}

/// The wrench-space settings of a sweep: the report's cones and torque scale, the
/// epsilon by the search.
pub fn sweep_wrench_options() -> WrenchOptions {
    WrenchOptions { exact_cones: false, method: EpsilonMethod::Search, ..WrenchOptions::default() }
}

/// The slider of `target` in `session` (the page's range) and the value it has now.
pub fn slider_of(session: &Session, target: SweepTarget) -> Result<(SliderRange, Real)> {
    let sliders = session.sliders()?;
    match target {
        SweepTarget::Synergy(k) => {
            let n = sliders.synergies.len();
            let slider = sliders.synergies.get(k).copied().ok_or_else(|| {
                let why = if n == 0 {
                    "the synergies are the identity: there are no synergy sliders".to_string()
                } else {
                    format!("the hand has {n} synergy sliders")
                };
                Error::field(format!("synergy[{k}]"), why)
            })?;
            Ok((slider, session.synergies.z.get(k).copied().unwrap_or(0.0)))
        }
        SweepTarget::Joint(i) => {
            let n = sliders.joints.len();
            let slider = sliders
                .joints
                .get(i)
                .copied()
                .ok_or_else(|| Error::field(format!("joint[{i}]"), format!("the hand has {n} joints")))?;
            Ok((slider, session.report.grasp.kin.q.get(i).copied().unwrap_or(0.0)))
        }
    }
}

/// `n` evenly spaced values from `min` to `max` (both included; `n` in
/// [`MIN_SWEEP_POINTS`]..=[`MAX_SWEEP_POINTS`], errors name `n`).
pub fn sweep_values(min: Real, max: Real, n: usize) -> Result<Vec<Real>> {
    if !(MIN_SWEEP_POINTS..=MAX_SWEEP_POINTS).contains(&n) {
        return Err(Error::field("n", format!("must be {MIN_SWEEP_POINTS} to {MAX_SWEEP_POINTS}, got {n}")));
    }
    if !(min.is_finite() && max.is_finite() && min <= max) {
        return Err(Error::field("range", format!("[{min}, {max}] is not a finite range")));
    }
    let last = (n - 1) as Real;
    Ok((0..n).map(|i| if i + 1 == n { max } else { min + (max - min) * (i as Real / last) }).collect())
}

/// The posture (nq) of `session` with `target` at `value`.
pub fn posture_at(session: &Session, target: SweepTarget, value: Real) -> Result<Vec<Real>> {
    match target {
        SweepTarget::Synergy(k) => {
            let mut z = session.synergies.z.clone();
            let n = z.len();
            *z.get_mut(k)
                .ok_or_else(|| Error::field(format!("synergy[{k}]"), format!("the hand has {n} synergies")))? = value;
            session.synergies.posture(&z)
        }
        SweepTarget::Joint(i) => {
            let mut q = session.report.grasp.kin.q.clone();
            let n = q.len();
            *q.get_mut(i).ok_or_else(|| Error::field(format!("joint[{i}]"), format!("the hand has {n} joints")))? =
                value;
            Ok(q)
        }
    }
}

/// The numbers of `scene` at posture `q`: the quality indices of `J` as the report
/// computes them, force closure and the L1 epsilon by the search.
pub fn analyse_posture(scene: &Scene, q: Vec<Real>) -> Result<SweepPoint> {
    let mut scene = scene.clone();
    scene.q = Some(q);
    let g = Grasp::from_scene(&scene)?;
    let quality = quality_indices_of(&Prepared::new(&g), &Options::default());
    let (force_closure, epsilon_l1) = if g.nc() > 0 {
        match contacts_of_grasp(&g) {
            Ok(cs) => {
                let radius = g.solid.as_ref().map(|s| s.radius());
                match epsilon_l1(&cs, &g.center, scene.friction.mu, radius, &sweep_wrench_options()) {
                    Ok((fc, eps, _)) => (fc, eps),
                    Err(_) => (false, 0.0),
                }
            }
            Err(_) => (false, 0.0),
        }
    } else {
        (false, 0.0)
    };
    Ok(SweepPoint { quality, epsilon_l1, force_closure })
}

/// The values `range` (indices into the `n` values) of the sweep of `target`: the whole
/// sweep is `sweep_part(.., 0..n)`; a page runs it in parts to stay responsive. Errors
/// name `n`, `synergy[k]` / `joint[i]`, or `start` for a range outside `0..n`.
pub fn sweep_part(session: &Session, target: SweepTarget, n: usize, range: Range<usize>) -> Result<Sweep> {
    let (slider, current) = slider_of(session, target)?;
    let all = sweep_values(slider.min, slider.max, n)?;
    let values = all
        .get(range.clone())
        .ok_or_else(|| Error::field("start", format!("values {range:?} are not within the {n} of the sweep")))?
        .to_vec();
    let mut out = Sweep {
        values: Vec::with_capacity(values.len()),
        quality: SweepQuality::default(),
        epsilon_l1: vec![],
        force_closure: vec![],
        current,
    };
    for v in values {
        let p = analyse_posture(&session.scene, posture_at(session, target, v)?)?;
        let finite = |x: Option<Real>| x.filter(|x| x.is_finite());
        out.values.push(v);
        out.quality.mev.push(finite(p.quality.mev));
        out.quality.gii.push(finite(p.quality.gii));
        out.quality.msvg.push(finite(p.quality.msvg));
        out.quality.dtsc.push(finite(p.quality.dtsc));
        out.quality.uot.push(finite(p.quality.uot));
        out.epsilon_l1.push(p.epsilon_l1);
        out.force_closure.push(p.force_closure);
    }
    Ok(out)
}

/// The whole sweep of `target` over `n` values of its slider's range.
pub fn sweep(session: &Session, target: SweepTarget, n: usize) -> Result<Sweep> {
    sweep_part(session, target, n, 0..n)
}

/// The singular values (descending) of the report's grasp matrix `G` (6 x nl) and hand
/// Jacobian `J` (nl x nq): empty without contacts; `null` entries never occur (a
/// non-finite matrix gives an empty list).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Spectra {
    #[serde(rename = "G")]
    pub g: Vec<Real>,
    #[serde(rename = "J")]
    pub j: Vec<Real>,
}

impl Spectra {
    /// Of the session's report.
    pub fn of(report: &crate::Report) -> Spectra {
        let sv = |m: &crate::math::Mat| crate::math::singular_values(m).unwrap_or_default();
        Spectra { g: sv(&report.grasp.g), j: sv(&report.grasp.j) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn session() -> Session {
        Session::open(crate::bench::reference_scene().unwrap()).unwrap()
    }

    fn close(a: Real, b: Real, rtol: Real) -> bool {
        (a - b).abs() <= rtol * a.abs().max(b.abs()).max(1e-300)
    }

    #[test]
    fn the_sweep_at_the_current_value_is_the_sessions_report() {
        let mut s = session();
        // Move off the mean posture first, so that "current" is not a trivial zero.
        s.set_synergy(1, 0.25).unwrap();
        let (slider, current) = slider_of(&s, SweepTarget::Synergy(1)).unwrap();
        assert_eq!(current, 0.25);
        let q = posture_at(&s, SweepTarget::Synergy(1), current).unwrap();
        assert_eq!(q, s.report.grasp.kin.q, "the sweep's posture at the slider's value is the session's");
        let p = analyse_posture(&s.scene, q).unwrap();
        let r = &s.report.quality;
        assert_eq!(
            [p.quality.mev, p.quality.gii, p.quality.msvg, p.quality.dtsc, p.quality.uot],
            [r.mev, r.gii, r.msvg, r.dtsc, r.uot]
        );
        let ws = s.report.wrench_space.as_ref().unwrap();
        assert_eq!(p.force_closure, ws.force_closure);
        assert!(close(p.epsilon_l1, ws.epsilon_l1, 1e-9), "{} vs {}", p.epsilon_l1, ws.epsilon_l1);
        // A joint sweep through the joint's current value: that point is the report.
        let i = 4;
        let (js, qi) = slider_of(&s, SweepTarget::Joint(i)).unwrap();
        assert_eq!(qi, s.report.grasp.kin.q[i]);
        assert!(js.min <= qi && qi <= js.max);
        // An odd n over a range symmetric about zero has zero at its centre.
        s.set_synergy(1, 0.0).unwrap();
        let (slider0, _) = slider_of(&s, SweepTarget::Synergy(1)).unwrap();
        assert_eq!(slider0.min, -slider0.max);
        let sw = sweep(&s, SweepTarget::Synergy(1), 5).unwrap();
        assert_eq!(sw.values[2], 0.0);
        assert_eq!(sw.quality.gii[2], s.report.quality.gii);
        assert_eq!(sw.quality.mev[2], s.report.quality.mev);
        assert!(close(sw.epsilon_l1[2], s.report.wrench_space.as_ref().unwrap().epsilon_l1, 1e-9));
        assert_eq!(sw.current, 0.0);
        let _ = slider;
    }

    #[test]
    fn a_copy_from_the_scene_anchored_as_the_session_sweeps_identically() {
        // What the page's worker does: a session from the scene's text, its synergy
        // sliders anchored from the page session's state.
        let mut s = session();
        s.set_synergy(1, 0.25).unwrap();
        s.set_joint(6, 0.3).unwrap();
        s.set_synergy(0, -0.4).unwrap();
        let mut copy = Session::from_json(&s.scene.to_json()).unwrap();
        let st = s.state();
        copy.anchor_synergies(st.synergies.reference.clone(), st.synergies.z.clone()).unwrap();
        for t in [SweepTarget::Synergy(0), SweepTarget::Synergy(2), SweepTarget::Joint(6)] {
            let (a, b) = (sweep(&s, t, 5).unwrap(), sweep(&copy, t, 5).unwrap());
            assert_eq!(a.values, b.values, "{t:?}");
            assert_eq!(a.quality.mev, b.quality.mev, "{t:?}");
            assert_eq!(a.epsilon_l1, b.epsilon_l1, "{t:?}");
        }
        let nq = st.synergies.reference.len();
        let err = copy.anchor_synergies(vec![0.0; nq + 1], st.synergies.z.clone()).unwrap_err();
        assert_eq!(err.path(), Some("reference"));
        let mut z = st.synergies.z.clone();
        z[1] = Real::NAN;
        assert_eq!(copy.anchor_synergies(st.synergies.reference.clone(), z).unwrap_err().path(), Some("z[1]"));
    }

    #[test]
    fn values_are_monotone_span_the_range_and_parts_make_the_whole() {
        let s = session();
        let t = SweepTarget::Joint(6);
        let (slider, _) = slider_of(&s, t).unwrap();
        let sw = sweep(&s, t, 7).unwrap();
        assert_eq!(sw.values.len(), 7);
        assert_eq!((sw.values[0], sw.values[6]), (slider.min, slider.max));
        assert!(sw.values.windows(2).all(|w| w[0] < w[1]), "{:?}", sw.values);
        for v in [&sw.quality.mev, &sw.quality.gii, &sw.quality.msvg, &sw.quality.dtsc, &sw.quality.uot] {
            assert_eq!(v.len(), 7);
        }
        assert_eq!((sw.epsilon_l1.len(), sw.force_closure.len()), (7, 7));
        // The postures differ, so the numbers do somewhere along the sweep.
        assert!(sw.quality.mev.windows(2).any(|w| w[0] != w[1]));
        // Parts of the sweep are its slices.
        let a = sweep_part(&s, t, 7, 0..3).unwrap();
        let b = sweep_part(&s, t, 7, 3..7).unwrap();
        assert_eq!([a.values.clone(), b.values.clone()].concat(), sw.values);
        assert_eq!([a.epsilon_l1, b.epsilon_l1].concat(), sw.epsilon_l1);
        assert_eq!([a.quality.gii, b.quality.gii].concat(), sw.quality.gii);
        // A sample point equals a separate analysis of that posture.
        let mut other = s.clone();
        other.set_joint(6, sw.values[4]).unwrap();
        assert_eq!(sw.quality.gii[4], other.report.quality.gii);
        assert_eq!(sw.quality.dtsc[4], other.report.quality.dtsc);
        let ws = other.report.wrench_space.as_ref().unwrap();
        assert_eq!(sw.force_closure[4], ws.force_closure);
        assert!(close(sw.epsilon_l1[4], ws.epsilon_l1, 1e-9));
    }

    #[test]
    fn bad_input_names_the_field() {
        let s = session();
        let path = |e: Error| e.path().map(str::to_string);
        for n in [0, 1, 201] {
            assert_eq!(path(sweep(&s, SweepTarget::Synergy(0), n).unwrap_err()), Some("n".into()), "n = {n}");
        }
        assert_eq!(path(sweep(&s, SweepTarget::Synergy(15), 3).unwrap_err()), Some("synergy[15]".into()));
        assert_eq!(path(sweep(&s, SweepTarget::Joint(20), 3).unwrap_err()), Some("joint[20]".into()));
        assert_eq!(path(sweep_part(&s, SweepTarget::Joint(0), 4, 2..5).unwrap_err()), Some("start".into()));
        assert_eq!(path(SweepTarget::parse("wrist", 0).unwrap_err()), Some("target".into()));
        let mut id = s.clone();
        id.set_synergies("identity").unwrap();
        let e = sweep(&id, SweepTarget::Synergy(0), 3).unwrap_err();
        assert!(e.to_string().contains("identity"), "{e}");
        assert!(sweep_values(1.0, 0.0, 3).is_err());
        assert!(sweep_values(Real::NAN, 0.0, 3).is_err());
    }

    #[test]
    fn spectra_are_the_singular_values_of_g_and_j() {
        let s = session();
        let sp = Spectra::of(&s.report);
        let g = &s.report.grasp.g;
        assert_eq!(sp.g.len(), g.nrows().min(g.ncols()));
        assert_eq!(sp.j.len(), s.report.grasp.j.nrows().min(s.report.grasp.j.ncols()));
        assert!(sp.g.windows(2).all(|w| w[0] >= w[1]));
        // The Frobenius norm is the root of the sum of the squared singular values.
        let f2: Real = sp.g.iter().map(|x| x * x).sum();
        assert!(close(f2.sqrt(), g.norm(), 1e-12));
        // GII is sigma_min / sigma_max of G.
        let gii = sp.g[sp.g.len() - 1] / sp.g[0];
        assert!(close(gii, s.report.quality.gii.unwrap(), 1e-9));
    }
}
