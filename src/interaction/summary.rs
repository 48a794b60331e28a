//! What the page's panels show, typed: the controls' state ([`SessionState`]), the
//! analysis panel ([`Summary`]) and the drawing inputs derived once per analysis
//! ([`Derived`]). Numbers are the report's, unrounded. Fields are declared in the JSON's
//! (sorted) key order.

use super::synergy_sliders::SynergyState;
use crate::math::{rotation, translation, Mat, Real, Vec3};
use crate::report::{ser, EpsilonLinfReport, FrictionReport, ManipulabilityReport, QualityReport, Warnings};
use crate::scene::{ContactPlace, HandSpec, ObjectSpec, Scene, Shape, Stiffness};
use crate::viz::{self, AnalysisDrawing, EllipsoidAxes};
use crate::Report;
use serde::Serialize;

/// The wrench-space numbers of the analysis panel.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum WrenchPanel {
    Available(WrenchNumbers),
    Unavailable(WrenchUnavailable),
}

/// Force closure and epsilon ([`crate::report::WrenchSpaceReport`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WrenchNumbers {
    /// Always `true`.
    pub available: bool,
    pub cone_edges: usize,
    /// The L1 epsilon.
    pub epsilon: Real,
    pub epsilon_linf: EpsilonLinfReport,
    /// The L-infinity epsilon found exactly, when the session asks for it (`null` otherwise).
    pub epsilon_linf_exact: Option<EpsilonLinfReport>,
    pub force_closure: bool,
    pub mu: Real,
    pub torque_scale: Real,
    /// The 6-D volume of the L1 grasp wrench space.
    #[serde(serialize_with = "ser::number")]
    pub volume: Real,
}

/// Why there are no wrench-space numbers.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WrenchUnavailable {
    /// Always `false`.
    pub available: bool,
    /// The report's first `wrench_space` warning.
    pub reason: String,
}

impl WrenchPanel {
    fn of(report: &Report) -> WrenchPanel {
        match &report.wrench_space {
            Some(ws) => WrenchPanel::Available(WrenchNumbers {
                available: true,
                cone_edges: ws.cone_edges,
                epsilon: ws.epsilon_l1,
                epsilon_linf: ws.epsilon_linf.clone(),
                epsilon_linf_exact: ws.epsilon_linf_exact.clone(),
                force_closure: ws.force_closure,
                mu: ws.mu,
                torque_scale: ws.torque_scale,
                volume: ws.volume_l1,
            }),
            None => WrenchPanel::Unavailable(WrenchUnavailable {
                available: false,
                reason: report
                    .warnings
                    .of("wrench_space")
                    .first()
                    .cloned()
                    .unwrap_or_else(|| "not in the report".into()),
            }),
        }
    }
}

/// Drawing inputs and wrench-space numbers derived once per analysis.
#[derive(Debug, Clone)]
pub struct Derived {
    pub drawing: AnalysisDrawing,
    pub wrench: WrenchPanel,
}

/// The ellipsoid of a manipulability result (its task directions), skipping the columns
/// whose ratio is infinite; `None` without task directions or with a non-finite entry.
fn manipulability_ellipsoid(m: Option<&ManipulabilityReport>) -> Option<EllipsoidAxes> {
    let m = m?;
    if m.task.nrows() == 0 || !m.task.iter().all(|x| x.is_finite()) {
        return None;
    }
    let keep: Vec<bool> = m.values.iter().map(|v| v.is_some_and(Real::is_finite)).collect();
    viz::ellipsoid_axes(&m.task, &keep)
}

/// The contact forces `lambda` when every entry is finite.
fn finite_lambda(report: &Report) -> Option<Vec<Real>> {
    let cf = report.contact_forces.as_ref()?;
    cf.lambda.iter().all(|x| x.is_finite()).then(|| cf.lambda.as_slice().to_vec())
}

impl Derived {
    /// The drawing inputs of a report: best internal forces, the scene's friction, the two
    /// manipulability ellipsoids (no ghost hand).
    pub fn of(scene: &Scene, report: &Report) -> Derived {
        let drawing = AnalysisDrawing {
            lambda: finite_lambda(report),
            mu: Some(scene.friction.mu),
            kinematic: manipulability_ellipsoid(report.kinematic_manipulability.as_ref()),
            force: manipulability_ellipsoid(report.force_manipulability.as_ref()),
            ghost_q: None,
        };
        Derived { drawing, wrench: WrenchPanel::of(report) }
    }
}

/// Contact `i`'s force: components `3i..3i+3` of `lambda` (the layout of `H`: the three
/// force components of every contact first); zero when `lambda` is shorter.
pub fn contact_force(lambda: &[Real], i: usize) -> Vec3 {
    lambda.get(3 * i..3 * i + 3).map(|s| Vec3::new(s[0], s[1], s[2])).unwrap_or_else(Vec3::zeros)
}

/// The analysis panel's numbers.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// Analyses run by the session.
    pub analyses: u32,
    pub contact_forces: Option<ForcesSummary>,
    /// Columns of `Es`.
    pub controllable_internal_forces: Option<usize>,
    pub force_ellipsoid: Option<EllipsoidSummary>,
    #[serde(serialize_with = "ser::opt_matrix")]
    pub grasp_stiffness: Option<Mat>,
    /// Columns of `E`.
    pub internal_forces: Option<usize>,
    pub kinematic_ellipsoid: Option<EllipsoidSummary>,
    pub nc: usize,
    pub nl: usize,
    pub nq: usize,
    pub nz: usize,
    #[serde(serialize_with = "ser::vec3")]
    pub object_center: Vec3,
    pub quality: QualityReport,
    #[serde(rename = "quality_JS")]
    pub quality_js: QualityReport,
    /// Columns of `Urb`.
    pub rigid_body_motions: Option<usize>,
    pub warnings: Warnings,
    pub wrench: WrenchPanel,
}

/// The best internal forces, per contact.
#[derive(Debug, Clone, Serialize)]
pub struct ForcesSummary {
    pub basis: &'static str,
    pub contacts: Vec<ContactForceSummary>,
    pub cost: Real,
    pub feasible: bool,
    pub fmax: Real,
    pub fmin: Real,
    pub joint_effort: Real,
    pub mu: Real,
}

/// One contact's force and friction check.
#[derive(Debug, Clone, Serialize)]
pub struct ContactForceSummary {
    #[serde(serialize_with = "ser::vec3")]
    pub force: Vec3,
    pub friction: Option<FrictionReport>,
    pub norm: Real,
}

/// A manipulability ellipsoid: semi-axes, their directions and the principal ratios.
#[derive(Debug, Clone, Serialize)]
pub struct EllipsoidSummary {
    #[serde(serialize_with = "ser::vec3s")]
    pub directions: Vec<Vec3>,
    #[serde(serialize_with = "ser::numbers")]
    pub semi_axes: Vec<Real>,
    #[serde(serialize_with = "ser::opt_numbers")]
    pub values: Vec<Option<Real>>,
}

fn ellipsoid_summary(e: &Option<EllipsoidAxes>, m: Option<&ManipulabilityReport>) -> Option<EllipsoidSummary> {
    let e = e.as_ref()?;
    Some(EllipsoidSummary {
        directions: (0..3).map(|k| e.directions.column(k).into_owned()).collect(),
        semi_axes: e.semi_axes.to_vec(),
        values: m.map(|m| m.values.clone()).unwrap_or_default(),
    })
}

/// The analysis panel of a report (`analyses`: the session's count).
pub fn summary(report: &Report, derived: &Derived, analyses: u32) -> Summary {
    let k = &report.kinematics;
    let contact_forces = report.contact_forces.as_ref().map(|cf| {
        let lambda = finite_lambda(report).unwrap_or_default();
        ForcesSummary {
            basis: cf.basis,
            contacts: (0..k.nc)
                .map(|i| {
                    let f = contact_force(&lambda, i);
                    ContactForceSummary { force: f, friction: cf.friction.get(i).copied(), norm: f.norm() }
                })
                .collect(),
            cost: cf.cost,
            feasible: cf.feasible,
            fmax: cf.fmax,
            fmin: cf.fmin,
            joint_effort: cf.joint_effort,
            mu: cf.mu,
        }
    });
    let d = &derived.drawing;
    Summary {
        analyses,
        contact_forces,
        controllable_internal_forces: report.controllable_internal_forces.as_ref().map(|c| c.nh),
        force_ellipsoid: ellipsoid_summary(&d.force, report.force_manipulability.as_ref()),
        grasp_stiffness: report.grasp_stiffness.clone(),
        internal_forces: report.internal_forces().map(ser::json_cols),
        kinematic_ellipsoid: ellipsoid_summary(&d.kinematic, report.kinematic_manipulability.as_ref()),
        nc: k.nc,
        nl: k.nl,
        nq: k.nq,
        nz: k.nz,
        object_center: k.object_center,
        quality: report.quality,
        quality_js: report.quality_js,
        rigid_body_motions: report.rigid_body_motions.as_ref().map(|rb| ser::json_cols(&rb.urb)),
        warnings: report.warnings.clone(),
        wrench: derived.wrench.clone(),
    }
}

/// The controls' state.
#[derive(Debug, Clone, Serialize)]
pub struct SessionState {
    pub contacts: Vec<ContactState>,
    pub friction: FrictionState,
    pub hand: HandState,
    /// The hand's size (for display lengths, [`viz::hand_extent`]).
    pub hand_extent: Real,
    pub nc: usize,
    pub nq: usize,
    pub nz: usize,
    pub object: ObjectState,
    #[serde(serialize_with = "ser::vec3")]
    pub object_center: Vec3,
    pub pose: PoseState,
    #[serde(serialize_with = "ser::numbers")]
    pub q: Vec<Real>,
    pub stiffness: StiffnessState,
    pub synergies: SynergySliders,
}

/// One contact as the scene gives it: on a finger's link (a tip is the last link's end),
/// or on a robot hand's link by name, at a point of the link's frame.
#[derive(Debug, Clone, Serialize)]
#[serde(untagged)]
pub enum ContactState {
    Indexed {
        alpha: Real,
        finger: usize,
        link: usize,
        tip: bool,
        #[serde(rename = "type")]
        kind: &'static str,
    },
    Named {
        link_name: String,
        #[serde(serialize_with = "ser::vec3")]
        point: Vec3,
        /// On a link no joint moves (its rows of `J` are zero).
        palm: bool,
        #[serde(rename = "type")]
        kind: &'static str,
    },
}

#[derive(Debug, Clone, Serialize)]
pub struct FrictionState {
    pub fmax: Real,
    pub fmin: Real,
    pub mu: Real,
}

#[derive(Debug, Clone, Serialize)]
pub struct HandState {
    /// Whether the hand is a built-in one.
    pub builtin: bool,
    pub fingers: Vec<FingerState>,
    /// The joint names in `q` order (the report's `hand.joints`).
    pub joint_names: Vec<String>,
    pub kind: String,
    /// The built-in hand's name.
    pub model: Option<String>,
    pub name: String,
    /// A robot description's source (`None` for the DH hands).
    pub robot: Option<super::robot_hands::RobotSource>,
}

#[derive(Debug, Clone, Serialize)]
pub struct FingerState {
    /// Index of its first joint among the chains' joints (finger by finger, joint by
    /// joint; the same as in `q` for every DH hand).
    pub first_joint: usize,
    /// Index in `q` of each of its joints (a robot description's `q` is in the document
    /// order of its joints, which need not follow the fingers).
    pub joints: Vec<usize>,
    /// `[min, max]` per joint (sorted; `[-3.15, 3.15]` where the model has none).
    #[serde(serialize_with = "ser::pairs")]
    pub limits: Vec<[Real; 2]>,
    pub n_joints: usize,
    pub name: String,
}

/// The object's controls.
#[derive(Debug, Clone, Serialize)]
#[serde(untagged)]
pub enum ObjectState {
    /// The object through the contacts (`shape` is `"none"`).
    Through {
        #[serde(serialize_with = "ser::opt_vec3")]
        center: Option<Vec3>,
        normals_given: bool,
        shape: &'static str,
    },
    /// A solid: the size in the page's convention ([`object_size`]).
    Solid {
        #[serde(serialize_with = "ser::vec3")]
        center: Vec3,
        #[serde(serialize_with = "ser::numbers")]
        euler_deg: [Real; 3],
        radius: Real,
        shape: &'static str,
        #[serde(serialize_with = "ser::numbers")]
        size: Vec<Real>,
    },
}

/// The page's size convention of a solid: sphere `[r]`, cube `[a, b, c]`, cylinder
/// `[r, h]` (the scene format also takes one number for a cube's side or a cylinder's
/// radius and height).
pub fn object_size(s: &crate::scene::Solid) -> Vec<Real> {
    match s.shape {
        Shape::Sphere => vec![s.size[0]],
        Shape::Cube => {
            if s.size.len() == 3 {
                s.size.clone()
            } else {
                vec![s.size[0]; 3]
            }
        }
        Shape::Cylinder => {
            let e = s.half_extents();
            vec![e.x, 2.0 * e.z]
        }
        // The mesh's scale.
        Shape::Mesh => vec![s.mesh_scale()],
    }
}

impl ObjectState {
    pub fn of(o: &ObjectSpec) -> ObjectState {
        match o {
            ObjectSpec::Through { center, normals } => {
                ObjectState::Through { center: *center, normals_given: normals.is_some(), shape: "none" }
            }
            ObjectSpec::Solid(s) => ObjectState::Solid {
                center: s.center,
                euler_deg: crate::math::euler_deg_from_rotation(&s.rotation),
                radius: s.radius(),
                shape: s.shape.name(),
                size: object_size(s),
            },
        }
    }
}

#[derive(Debug, Clone, Serialize)]
pub struct PoseState {
    /// `[x, y, z]` in degrees (`Rz Ry Rx`, [`crate::math::rotation_from_euler_deg`]).
    #[serde(serialize_with = "ser::numbers")]
    pub euler_deg: [Real; 3],
    #[serde(serialize_with = "ser::vec3")]
    pub position: Vec3,
}

/// Each stiffness as a scalar `k` (of `k I`); `None` for a full matrix.
#[derive(Debug, Clone, Serialize)]
pub struct StiffnessState {
    pub contact: Option<Real>,
    pub joint: Option<Real>,
    pub synergy: Option<Real>,
}

/// The synergy sliders.
#[derive(Debug, Clone, Serialize)]
pub struct SynergySliders {
    pub kind: &'static str,
    #[serde(serialize_with = "ser::pairs")]
    pub ranges: Vec<[Real; 2]>,
    #[serde(serialize_with = "ser::numbers")]
    pub reference: Vec<Real>,
    /// `|q - (reference + S z)|`.
    pub residual: Real,
    /// Santello's synergies can be chosen (the paradigmatic hand).
    pub santello_available: bool,
    #[serde(serialize_with = "ser::numbers")]
    pub z: Vec<Real>,
}

/// The controls' state of a scene, its report and its synergy sliders.
pub fn state(scene: &Scene, report: &Report, synergies: &SynergyState) -> SessionState {
    let g = &report.grasp;
    let offsets = g.model.joint_offsets();
    let fingers = g
        .model
        .fingers
        .iter()
        .zip(&offsets)
        .map(|(f, &o)| FingerState {
            first_joint: o,
            joints: (0..f.n_joints()).map(|k| g.model.q_index(o + k)).collect(),
            limits: (0..f.n_joints())
                .map(|k| {
                    let (a, b) =
                        g.model.limits.get(g.model.q_index(o + k)).copied().unwrap_or(super::sliders::UNLIMITED_JOINT);
                    [a.min(b), a.max(b)]
                })
                .collect(),
            n_joints: f.n_joints(),
            name: f.name.clone(),
        })
        .collect();
    let contacts = scene
        .contacts
        .iter()
        .map(|c| {
            let (link, alpha, tip) = match &c.place {
                ContactPlace::Named { link, point } => {
                    let palm = g.model.links.iter().any(|l| &l.name == link && l.attach.is_none());
                    return ContactState::Named { link_name: link.clone(), point: *point, palm, kind: c.kind.name() };
                }
                ContactPlace::Tip => {
                    (g.model.fingers.get(c.finger).map(|f| f.n_joints().saturating_sub(1)).unwrap_or(0), 1.0, true)
                }
                &ContactPlace::Link { link, alpha } => (link, alpha, false),
            };
            ContactState::Indexed { alpha, finger: c.finger, link, tip, kind: c.kind.name() }
        })
        .collect();
    let stiff = |s: &Stiffness| match s {
        Stiffness::Scalar(k) => Some(*k),
        Stiffness::Matrix(_) => None,
    };
    let q = &g.kin.q;
    SessionState {
        contacts,
        friction: FrictionState { fmax: scene.friction.fmax, fmin: scene.friction.fmin, mu: scene.friction.mu },
        hand: HandState {
            builtin: matches!(scene.hand, HandSpec::Builtin(_)),
            fingers,
            joint_names: crate::robot::report::joint_names(g),
            kind: g.model.kind.clone(),
            model: match &scene.hand {
                HandSpec::Builtin(n) => Some(n.clone()),
                HandSpec::Custom(_) | HandSpec::Robot(_) => None,
            },
            name: g.model.name.clone(),
            robot: super::robot_hands::RobotSource::of(&scene.hand, g),
        },
        hand_extent: viz::hand_extent(g),
        nc: g.nc(),
        nq: g.nq(),
        nz: g.nz(),
        object: ObjectState::of(&scene.object),
        object_center: report.kinematics.object_center,
        pose: PoseState {
            euler_deg: crate::math::euler_deg_from_rotation(&rotation(&scene.pose)),
            position: translation(&scene.pose),
        },
        q: q.clone(),
        stiffness: StiffnessState {
            contact: stiff(&scene.stiffness.contact),
            joint: stiff(&scene.stiffness.joint),
            synergy: stiff(&scene.stiffness.synergy),
        },
        synergies: SynergySliders {
            kind: synergies.kind.name(),
            ranges: synergies.ranges(),
            reference: synergies.reference.clone(),
            residual: synergies.residual(q),
            santello_available: matches!(&scene.hand, HandSpec::Builtin(n) if n == "paradigmatic"),
            z: synergies.z.clone(),
        },
    }
}

/// The outcome of closing the hand.
#[derive(Debug, Clone, Serialize)]
pub struct CloseSummary {
    /// Links blocked because they started inside the object.
    pub blocked_inside: usize,
    /// Contacts found.
    pub contacts: usize,
    pub fingers_in_contact: usize,
    /// Why the closing stopped (`StopReason`'s name).
    pub stop: String,
    pub sweeps: usize,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Solid;

    #[test]
    fn contact_forces_are_sliced_three_by_three() {
        let lambda: Vec<Real> = (0..8).map(Real::from).collect();
        assert_eq!(contact_force(&lambda, 0), Vec3::new(0.0, 1.0, 2.0));
        assert_eq!(contact_force(&lambda, 1), Vec3::new(3.0, 4.0, 5.0));
        // Past the end (a moment block is not a force): zero.
        assert_eq!(contact_force(&lambda, 2), Vec3::zeros());
    }

    #[test]
    fn object_sizes_in_the_page_convention() {
        let solid = |shape, size: Vec<Real>| Solid {
            shape,
            center: Vec3::zeros(),
            size,
            rotation: crate::math::Mat3::identity(),
            mesh: None,
        };
        assert_eq!(object_size(&solid(Shape::Sphere, vec![7.0])), vec![7.0]);
        assert_eq!(object_size(&solid(Shape::Cube, vec![5.0])), vec![5.0; 3]);
        assert_eq!(object_size(&solid(Shape::Cube, vec![1.0, 2.0, 3.0])), vec![1.0, 2.0, 3.0]);
        assert_eq!(object_size(&solid(Shape::Cylinder, vec![4.0, 10.0])), vec![4.0, 10.0]);
    }

    #[test]
    fn the_summary_reads_the_report() {
        let scene = crate::bench::reference_scene().unwrap();
        let r = crate::analyze(&scene).unwrap();
        let d = Derived::of(&scene, &r);
        let s = summary(&r, &d, 7);
        assert_eq!(s.analyses, 7);
        let cf = s.contact_forces.as_ref().unwrap();
        let lambda = &r.contact_forces.as_ref().unwrap().lambda;
        assert_eq!(cf.contacts.len(), 5);
        assert_eq!(cf.contacts[2].force, Vec3::new(lambda[6], lambda[7], lambda[8]));
        assert_eq!(s.internal_forces, Some(r.internal_forces().unwrap().ncols()));
        assert_eq!(s.quality, r.quality);
        assert!(s.kinematic_ellipsoid.is_some());
        let text = serde_json::to_string(&s).unwrap();
        assert!(text.starts_with(r#"{"analyses":7,"contact_forces":{"basis":"#), "{}", &text[..80]);
    }
}
