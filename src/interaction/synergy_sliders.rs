//! The synergy sliders: `q = reference + S z`, and how the activations follow when the
//! posture changes by other means (a joint edit, closing the hand).

use crate::math::{Mat, Real, Vector};
use crate::scene::{Scene, SynergySpec};
use crate::Report;

/// Largest joint motion (rad) of one synergy slider's default range.
pub const SYNERGY_SLIDER_REACH: Real = 1.5;

/// Which synergies the scene has.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SynergyKind {
    /// Fully actuated (`S = I`).
    Identity,
    /// Santello's synergies of the paradigmatic hand.
    Santello,
    /// A matrix given by the scene.
    Matrix,
}

impl SynergyKind {
    /// The scene format's name: `"identity"`, `"santello"` or `"matrix"`.
    pub fn name(self) -> &'static str {
        match self {
            SynergyKind::Identity => "identity",
            SynergyKind::Santello => "santello",
            SynergyKind::Matrix => "matrix",
        }
    }

    fn of(spec: &SynergySpec) -> SynergyKind {
        match spec {
            SynergySpec::Identity => SynergyKind::Identity,
            SynergySpec::Santello => SynergyKind::Santello,
            SynergySpec::Matrix(_) => SynergyKind::Matrix,
        }
    }
}

/// The synergy sliders' state: `q = reference + S z`.
#[derive(Debug, Clone)]
pub struct SynergyState {
    pub kind: SynergyKind,
    /// `S` (nq x nz).
    pub s: Mat,
    /// The posture at `z = 0` (nq): Santello's mean posture for [`SynergyKind::Santello`];
    /// otherwise the posture when the synergies were last anchored (at load and after an
    /// edit of the posture by other means than the sliders).
    pub reference: Vec<Real>,
    /// The activations (nz).
    pub z: Vec<Real>,
    /// `S^+` for Santello's synergies (the posture's least-squares activations).
    pinv: Option<Mat>,
}

impl SynergyState {
    /// The sliders of a scene and its report, following the report's posture.
    pub fn of(scene: &Scene, report: &Report) -> SynergyState {
        let g = &report.grasp;
        let mut kind = SynergyKind::of(&scene.synergies);
        // A robot description's couplings (mimic, equality) are its default synergies.
        if kind == SynergyKind::Identity && g.nz() != g.nq() {
            kind = SynergyKind::Matrix;
        }
        let mut st =
            SynergyState { kind, s: g.s.clone(), reference: g.q_ref.clone(), z: vec![0.0; g.nz()], pinv: None };
        if kind == SynergyKind::Santello {
            st.pinv = crate::math::pinv(&g.s, 1e-10);
        }
        st.follow(&g.kin.q);
        st
    }

    /// After the posture changed by other means than the synergy sliders: Santello's
    /// activations become the least-squares fit `S^+ (q - qm)`; other synergies are
    /// re-anchored at `q` (`z = 0`), as `SGdefineSynergies(hand, S, hand.q)`.
    pub fn follow(&mut self, q: &[Real]) {
        match &self.pinv {
            Some(p) => {
                let d = Vector::from_iterator(q.len(), q.iter().zip(&self.reference).map(|(a, b)| a - b));
                self.z = (p * d).iter().copied().collect();
            }
            None => {
                self.reference = q.to_vec();
                self.z = vec![0.0; self.s.ncols()];
            }
        }
    }

    /// `|q - (reference + S z)|`: how far the posture is off the synergy subspace.
    pub fn residual(&self, q: &[Real]) -> Real {
        let z = Vector::from_column_slice(&self.z);
        let sz = &self.s * z;
        q.iter().zip(&self.reference).zip(sz.iter()).map(|((q, r), s)| (q - r - s).powi(2)).sum::<Real>().sqrt()
    }

    /// Slider range `[min, max]` of each activation: `±1.5 rad / max_i |S_ik|`, widened to
    /// hold `z`.
    pub fn ranges(&self) -> Vec<[Real; 2]> {
        (0..self.s.ncols())
            .map(|k| {
                let m = self.s.column(k).amax();
                let r = if m > 0.0 { SYNERGY_SLIDER_REACH / m } else { 1.0 };
                let z = self.z.get(k).copied().unwrap_or(0.0);
                [(-r).min(z), r.max(z)]
            })
            .collect()
    }

    /// The posture of activations `z`: `reference + S z` (errors name `z`).
    pub fn posture(&self, z: &[Real]) -> crate::Result<Vec<Real>> {
        crate::synergies::activate(&self.reference, &self.s, z, "z")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{ContactPlace, ContactSpec, ContactType, HandSpec};

    fn scene(synergies: SynergySpec) -> Scene {
        let mut s = Scene::new(HandSpec::Builtin("paradigmatic".into()));
        s.q = Some(crate::hands::santello().unwrap().0);
        s.synergies = synergies;
        s.contacts = (0..3)
            .map(|f| ContactSpec { finger: f, place: ContactPlace::Tip, kind: ContactType::HardFinger })
            .collect();
        s
    }

    #[test]
    fn santello_activations_fit_the_posture_and_others_reanchor() {
        let sc = scene(SynergySpec::Santello);
        let r = crate::analyze(&sc).unwrap();
        let mut st = SynergyState::of(&sc, &r);
        assert_eq!(st.kind, SynergyKind::Santello);
        // At the mean posture the fit is z = 0 and the posture is on the subspace.
        assert!(st.z.iter().all(|z| z.abs() < 1e-9), "{:?}", st.z);
        let z: Vec<Real> = (0..st.s.ncols()).map(|k| if k == 0 { 0.3 } else { 0.0 }).collect();
        let q = st.posture(&z).unwrap();
        st.follow(&q);
        assert!((st.z[0] - 0.3).abs() < 1e-9 && st.residual(&q) < 1e-9, "{:?}", &st.z[..2]);
        // Identity synergies re-anchor at the new posture.
        let sc = scene(SynergySpec::Identity);
        let r = crate::analyze(&sc).unwrap();
        let mut st = SynergyState::of(&sc, &r);
        let mut q2 = r.grasp.kin.q.clone();
        q2[3] += 0.2;
        st.follow(&q2);
        assert_eq!(st.reference, q2);
        assert!(st.z.iter().all(|&z| z == 0.0));
        // Ranges: +-1.5 rad over the column's largest entry, widened to hold z.
        st.z[0] = 5.0;
        let ranges = st.ranges();
        assert_eq!(ranges[0], [-1.5, 5.0]);
        assert_eq!(ranges[1], [-1.5, 1.5]);
        assert!(st.posture(&[1.0]).is_err());
    }
}
