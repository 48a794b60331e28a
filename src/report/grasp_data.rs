//! The grasp itself: sizes, posture, fingertips and joints, the hand, the contacts, and
//! the matrices `H`, `G`, `J`, `S` (world frame, units of the hand model).

use super::ser;
use crate::grasp::Grasp;
use crate::math::{Mat, Real, Vec3};
use serde::Serialize;

/// Sizes and the posture (`nq`, `nz`, `nc`, `nl`, `q`, `q_ref`, `fingertips`, `joints`,
/// `object_center`).
#[derive(Debug, Clone)]
pub struct Kinematics {
    /// Joints.
    pub nq: usize,
    /// Synergies (columns of `S`).
    pub nz: usize,
    /// Contacts.
    pub nc: usize,
    /// Contact force components (rows of `H`).
    pub nl: usize,
    /// Joint values (nq, rad).
    pub q: Vec<Real>,
    /// Joint reference at `z = 0` (nq).
    pub q_ref: Vec<Real>,
    /// Fingertip positions, one per finger.
    pub fingertips: Vec<Vec3>,
    /// Joint positions, finger by finger.
    pub joints: Vec<Vec<Vec3>>,
    /// The object centre.
    pub object_center: Vec3,
}

impl Kinematics {
    pub(super) fn of(g: &Grasp) -> Kinematics {
        Kinematics {
            nq: g.nq(),
            nz: g.nz(),
            nc: g.nc(),
            nl: g.nl(),
            q: g.kin.q.clone(),
            q_ref: g.q_ref.clone(),
            fingertips: g.kin.fingertips(),
            joints: (0..g.model.fingers.len()).map(|f| g.kin.joint_positions(f)).collect(),
            object_center: g.center,
        }
    }
}

/// The `hand` key: the model's name, kind, fingers and joint limits.
#[derive(Debug, Clone, Serialize)]
pub struct HandReport {
    pub fingers: Vec<FingerReport>,
    /// Joint names in `q` order (`robot-hands.md`): the description's, or
    /// `finger name + index` for a DH hand.
    pub joints: Vec<String>,
    pub kind: String,
    /// `[min, max]` per joint, as the model gives them.
    #[serde(serialize_with = "ser::pairs")]
    pub limits: Vec<[Real; 2]>,
    /// The description's links; for a DH hand the names its URDF/MJCF export gives them.
    pub links: Vec<String>,
    pub name: String,
}

/// One finger of [`HandReport`].
#[derive(Debug, Clone, Serialize)]
pub struct FingerReport {
    pub n_joints: usize,
    pub name: String,
}

impl HandReport {
    pub(super) fn of(g: &Grasp) -> HandReport {
        HandReport {
            fingers: g
                .model
                .fingers
                .iter()
                .map(|f| FingerReport { n_joints: f.n_joints(), name: f.name.clone() })
                .collect(),
            joints: crate::robot::report::joint_names(g),
            kind: g.model.kind.clone(),
            limits: g.model.limits.iter().map(|&(a, b)| [a, b]).collect(),
            links: crate::robot::report::link_names(g),
            name: g.model.name.clone(),
        }
    }
}

/// One entry of `contacts`.
#[derive(Debug, Clone, Serialize)]
pub struct ContactReport {
    /// Fraction along the link (1 = its end); `None` for a palm contact.
    #[serde(serialize_with = "ser::opt_number")]
    pub alpha: Option<Real>,
    /// `None` for a palm contact.
    pub finger: Option<usize>,
    /// Link (0-based); `None` for a palm contact.
    pub link: Option<usize>,
    /// The link's name (`robot-hands.md`).
    pub link_name: Option<String>,
    /// Unit normal into the object; `None` where it is undefined (a contact at the centre).
    #[serde(serialize_with = "ser::opt_vec3")]
    pub normal: Option<Vec3>,
    /// World frame.
    #[serde(serialize_with = "ser::vec3")]
    pub point: Vec3,
    /// `hard_finger`, `soft_finger` or `complete` (the scene format's names).
    #[serde(rename = "type")]
    pub kind: &'static str,
}

impl ContactReport {
    pub(super) fn all(g: &Grasp) -> Vec<ContactReport> {
        g.contacts
            .iter()
            .zip(&g.normals)
            .map(|(c, n)| ContactReport {
                alpha: (!c.palm).then_some(c.alpha),
                finger: (!c.palm).then_some(c.finger),
                link: (!c.palm).then_some(c.link),
                link_name: c.link_name.clone(),
                normal: *n,
                point: c.point,
                kind: c.kind.name(),
            })
            .collect()
    }
}

/// The grasp's matrices.
#[derive(Debug, Clone)]
pub struct Matrices {
    /// `H` (nl x 6nc): selection of the transmitted components.
    pub h: Mat,
    /// `G` (6 x nl): grasp matrix.
    pub g: Mat,
    /// `J` (nl x nq): hand Jacobian.
    pub j: Mat,
    /// `S` (nq x nz): synergy matrix.
    pub s: Mat,
}

impl Matrices {
    pub(super) fn of(g: &Grasp) -> Matrices {
        Matrices { h: g.h.clone(), g: g.g.clone(), j: g.j.clone(), s: g.s.clone() }
    }
}
