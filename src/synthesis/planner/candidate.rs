//! One closed pregrasp and its scores.

use crate::analysis::quality::{QualityIndex, QualityIndices};
use crate::math::{Mat4, Real, Vec3};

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
    /// A contact of a robot hand's collision geometry: the named link and the point in its
    /// frame (mm), as the scene's `{"link": NAME, "point": [..]}`.
    pub named: Option<(String, Vec3)>,
    /// A contact on a link no joint moves (the palm): `finger` and `link` mean nothing.
    pub palm: bool,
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
