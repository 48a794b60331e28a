//! The planner's settings.

use crate::analysis::quality::QualityIndex;
use crate::analysis::wrench_space::WrenchOptions;
use crate::analysis::Options;
use crate::error::{Error, Result};
use crate::limits;
use crate::math::{Mat4, Real};
use crate::scene::Solid;
use crate::synthesis::close::CloseOptions;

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
    /// `None` = the hand default (off for the toolbox's hand types, on for the others; a
    /// robot description's pregrasps put the object at its grasp point instead, see
    /// [`super::grasp_point`], unless this is set).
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
