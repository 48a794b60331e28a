//! Grasp definition: contacts on the hand, the object through them, and the matrices of
//! section II-C of the paper: selection matrix `H`, grasp matrix `G`, hand Jacobian `J`,
//! the synergy matrix `S` and the stiffnesses `Kc`, `Kq`, `Kz`.
//!
//! A [`Grasp`] is the *data* of one posture, computed from a scene; it is rebuilt (not
//! mutated) when the posture changes.

mod matrices;

pub use matrices::{grasp_matrix_tilde, hand_jacobian_tilde, selection_matrix};

use crate::error::{Error, Result};
use crate::kinematics::{HandKinematics, HandModel, JacobianConvention};
use crate::math::{translation, Mat, Mat4, Real, Vec3};
use crate::scene::{ContactPlace, ContactType, HandSpec, ObjectSpec, Scene, Solid, SynergySpec};

/// A contact resolved on the hand at the current posture.
#[derive(Debug, Clone, PartialEq)]
pub struct Contact {
    pub finger: usize,
    /// Link (0-based) the contact is attached to.
    pub link: usize,
    /// Fraction along the link (1 = link end).
    pub alpha: Real,
    pub kind: ContactType,
    /// Contact point, world frame.
    pub point: Vec3,
    /// The named link of a robot description the contact is on (`{"link": NAME}`
    /// contacts; for a finger-link contact of a robot hand, the link that joint moves).
    pub link_name: Option<String>,
    /// A contact on the palm (a link no joint moves): its rows of `J` are zero and
    /// `finger`, `link` are not used.
    pub palm: bool,
}

/// Everything about one grasp at one posture (all in the world frame).
#[derive(Debug, Clone)]
pub struct Grasp {
    pub model: HandModel,
    /// `world_from_wrist`.
    pub pose: Mat4,
    pub kin: HandKinematics,
    /// Synergy matrix `S` (nq x nz).
    pub s: Mat,
    /// Reference posture of the synergies (`q = q_ref + S z`): Santello's mean posture
    /// for `"santello"`, the scene's `q` otherwise (as `SGdefineSynergies(hand, S, hand.q)`).
    pub q_ref: Vec<Real>,
    pub contacts: Vec<Contact>,
    /// Object centre `o` used for `G`.
    pub center: Vec3,
    /// Unit contact normals pointing into the object; `None` where undefined (a contact at
    /// the centre with default normals).
    pub normals: Vec<Option<Vec3>>,
    /// The solid, when the scene's object is one.
    pub solid: Option<Solid>,
    /// `H` (nl x 6nc).
    pub h: Mat,
    /// `G~` (6 x 6nc).
    pub g_tilde: Mat,
    /// `G = G~ H'` (6 x nl).
    pub g: Mat,
    /// `J~` (6nc x nq).
    pub j_tilde: Mat,
    /// `J = H J~` (nl x nq).
    pub j: Mat,
    /// `Kc` (nl x nl), `Kq` (nq x nq), `Kz` (nz x nz).
    pub kc: Mat,
    pub kq: Mat,
    pub kz: Mat,
    /// Notes about the scene that do not stop the analysis.
    pub warnings: Vec<String>,
}

impl Grasp {
    /// Joints `nq`.
    pub fn nq(&self) -> usize {
        self.model.nq()
    }
    /// Synergies `nz`.
    pub fn nz(&self) -> usize {
        self.s.ncols()
    }
    /// Contacts `nc`.
    pub fn nc(&self) -> usize {
        self.contacts.len()
    }
    /// Constrained contact components `nl`.
    pub fn nl(&self) -> usize {
        self.h.nrows()
    }

    /// Resolves a scene: hand, posture, synergies, contacts, object and stiffness, with
    /// every size checked against the hand.
    pub fn from_scene(scene: &Scene) -> Result<Grasp> {
        Self::from_scene_with(scene, JacobianConvention::Toolbox)
    }

    /// [`Grasp::from_scene`] with an explicit Jacobian convention for reflected finger bases.
    pub fn from_scene_with(scene: &Scene, convention: JacobianConvention) -> Result<Grasp> {
        let model = resolve_hand(&scene.hand)?;
        if model.fingers.is_empty() {
            return Err(Error::field("hand", "the hand has no finger"));
        }
        let nq = model.nq();
        let q = match &scene.q {
            Some(q) => {
                model.check_q(q, "q")?;
                q.clone()
            }
            None => vec![0.0; nq],
        };
        let kin = model.kinematics(&scene.pose, &q)?;
        let (s, q_ref) = resolve_synergies(&scene.synergies, &scene.hand, &model, &q)?;

        let mut warnings = vec![];
        if let HandSpec::Robot(r) = &scene.hand {
            if let Some(h) = &r.imported {
                warnings.extend(h.warnings.iter().map(|w| format!("hand: {w}")));
            }
        }
        let mut contacts: Vec<Contact> = Vec::with_capacity(scene.contacts.len());
        // Scene index of every kept contact (a repeated contact is dropped).
        let mut kept: Vec<usize> = Vec::with_capacity(scene.contacts.len());
        for (i, c) in scene.contacts.iter().enumerate() {
            let path = format!("contacts[{i}]");
            let finger = model.fingers.get(c.finger).ok_or_else(|| {
                Error::field(
                    format!("{path}.finger"),
                    format!("the hand has {} fingers (0..{})", model.fingers.len(), model.fingers.len() - 1),
                )
            })?;
            let (link, alpha) = match &c.place {
                ContactPlace::Named { link: name, point } => {
                    let contact = named_contact(&model, &kin, name, point, c.kind, &path)?;
                    if contacts
                        .iter()
                        .any(|o| o.link_name == contact.link_name && o.point == contact.point && o.kind == contact.kind)
                    {
                        warnings.push(format!(
                            "{path}: the same contact is already defined; it is not added twice (as SGaddContact)"
                        ));
                        continue;
                    }
                    if contact.palm {
                        warnings.push(format!(
                            "{path}: link '{name}' is moved by no joint (the palm): the contact's finger, link and alpha are null and its rows of J are zero"
                        ));
                    }
                    contacts.push(contact);
                    kept.push(i);
                    continue;
                }
                ContactPlace::Tip => (finger.n_joints() - 1, 1.0),
                &ContactPlace::Link { link, alpha } => {
                    if link >= finger.n_joints() {
                        return Err(Error::field(
                            format!("{path}.link"),
                            format!(
                                "finger {} has {} links (0..{})",
                                c.finger,
                                finger.n_joints(),
                                finger.n_joints() - 1
                            ),
                        ));
                    }
                    (link, alpha)
                }
            };
            let frame = kin
                .link_point_frame(&model, c.finger, link, alpha)
                .ok_or_else(|| Error::field(&path, "contact could not be placed"))?;
            let link_name = model
                .links
                .iter()
                .find(|l| l.attach == Some((c.finger, link)) && l.local == Mat4::identity())
                .map(|l| l.name.clone())
                .or_else(|| {
                    if model.links.is_empty() {
                        crate::robot::export::link_name(&model, c.finger, link)
                    } else {
                        None
                    }
                });
            let contact = Contact {
                finger: c.finger,
                link,
                alpha,
                kind: c.kind,
                point: translation(&frame),
                link_name,
                palm: false,
            };
            if contacts.iter().any(|o| {
                !o.palm
                    && o.finger == contact.finger
                    && o.link == contact.link
                    && o.alpha == contact.alpha
                    && o.kind == contact.kind
            }) {
                warnings.push(format!(
                    "{path}: the same contact is already defined; it is not added twice (as SGaddContact)"
                ));
                continue;
            }
            contacts.push(contact);
            kept.push(i);
        }

        let (center, normals, solid) =
            resolve_object(&scene.object, &contacts, &kept, scene.contacts.len(), &mut warnings)?;
        let h = selection_matrix(&contacts, &normals)?;
        let g_tilde = grasp_matrix_tilde(&contacts, &center);
        let g = &g_tilde * h.transpose();
        let j_tilde = hand_jacobian_tilde(&model, &kin, &contacts, convention);
        for (i, f) in model.fingers.iter().enumerate() {
            let used = contacts.iter().any(|c| !c.palm && c.finger == i);
            if used && crate::math::rotation(&f.base).determinant() < 0.0 && convention == JacobianConvention::Toolbox {
                warnings.push(format!(
                    "finger {i} ({}): its base frame is a reflection (det -1); as in SynGrasp its Jacobian columns turn right-handedly about z, the opposite sign of the derivative of its forward kinematics",
                    f.name
                ));
            }
        }
        let j = &h * &j_tilde;
        let nl = h.nrows();
        let kc = scene.stiffness.contact.matrix(nl, "stiffness.contact").map_err(|e| match e {
            Error::Field { path, message } if kept.len() < scene.contacts.len() => Error::Field {
                path,
                message: format!("{message} (nl counts each repeated contact once; see the warnings)"),
            },
            other => other,
        })?;
        let kq = scene.stiffness.joint.matrix(nq, "stiffness.joint")?;
        let kz = scene.stiffness.synergy.matrix(s.ncols(), "stiffness.synergy")?;
        if let Some(dzr) = &scene.dzr {
            if dzr.len() != s.ncols() {
                return Err(Error::field(
                    "dzr",
                    format!("expected {} values (one per synergy), got {}", s.ncols(), dzr.len()),
                ));
            }
        }
        Ok(Grasp {
            model,
            pose: scene.pose,
            kin,
            s,
            q_ref,
            contacts,
            center,
            normals,
            solid,
            h,
            g_tilde,
            g,
            j_tilde,
            j,
            kc,
            kq,
            kz,
            warnings,
        })
    }
}

/// The hand model of a scene's hand field.
pub fn resolve_hand(spec: &HandSpec) -> Result<HandModel> {
    match spec {
        HandSpec::Builtin(name) => crate::hands::builtin(name),
        HandSpec::Custom(v) => crate::hands::parse_hand(v, "hand", true),
        HandSpec::Robot(r) => match &r.imported {
            Some(h) => Ok(h.model.clone()),
            None => Err(Error::field(
                format!("hand.{}", r.format.key()),
                format!(
                    "the description '{}' was not read (the command-line tool reads it relative to the scene file; elsewhere give hand.text)",
                    r.path.as_deref().unwrap_or("")
                ),
            )),
        },
    }
}

/// A contact `{"link": NAME, "point": p}`: `p` (mm) in the named link's frame.
fn named_contact(
    model: &HandModel,
    kin: &HandKinematics,
    name: &str,
    point: &Vec3,
    kind: ContactType,
    path: &str,
) -> Result<Contact> {
    let i = model.link_index(name).ok_or_else(|| {
        let hint = crate::robot::nearest(name, model.links.iter().map(|l| l.name.as_str()))
            .map(|s| format!(" (did you mean '{s}'?)"))
            .unwrap_or_default();
        let what = if model.links.is_empty() { " (only robot descriptions have named links)" } else { "" };
        Error::field(format!("{path}.link"), format!("the hand has no link '{name}'{hint}{what}"))
    })?;
    let frame = kin.named_link_frame(model, i).ok_or_else(|| Error::field(path, "contact could not be placed"))?;
    let p = (frame * point.push(1.0)).xyz();
    let nl = &model.links[i];
    let (finger, link, palm) = match nl.attach {
        Some((f, k)) => (f, k, false),
        None => (0, 0, true),
    };
    Ok(Contact { finger, link, alpha: 0.0, kind, point: p, link_name: Some(nl.name.clone()), palm })
}

fn resolve_synergies(spec: &SynergySpec, hand: &HandSpec, model: &HandModel, q: &[Real]) -> Result<(Mat, Vec<Real>)> {
    let nq = model.nq();
    match spec {
        SynergySpec::Identity => match &model.coupling {
            // Coupled joints (URDF mimic, MJCF equality): the coupling is the default S.
            Some(s) => Ok((s.clone(), q.to_vec())),
            None => Ok((Mat::identity(nq, nq), q.to_vec())),
        },
        SynergySpec::Santello => {
            if !matches!(hand, HandSpec::Builtin(n) if n == "paradigmatic") {
                return Err(Error::field(
                    "synergies",
                    "\"santello\" is defined for the paradigmatic hand only; give an nq x nz matrix for other hands",
                ));
            }
            let (qm, s) = crate::hands::santello()?;
            Ok((s, qm))
        }
        SynergySpec::Matrix(s) => {
            if s.nrows() != nq {
                return Err(Error::field(
                    "synergies",
                    format!("expected {nq} rows (one per joint), got {}", s.nrows()),
                ));
            }
            if s.ncols() == 0 {
                return Err(Error::field("synergies", "needs at least one column"));
            }
            Ok((s.clone(), q.to_vec()))
        }
    }
}

/// The object centre and the contact normals. Explicit normals are one per *listed*
/// contact (`n_listed`); `kept` maps each resolved contact to its listed index.
fn resolve_object(
    spec: &ObjectSpec,
    contacts: &[Contact],
    kept: &[usize],
    n_listed: usize,
    warnings: &mut Vec<String>,
) -> Result<(Vec3, Vec<Option<Vec3>>, Option<Solid>)> {
    let centroid = || {
        if contacts.is_empty() {
            Vec3::zeros()
        } else {
            contacts.iter().fold(Vec3::zeros(), |a, c| a + c.point) / contacts.len() as Real
        }
    };
    let toward = |center: &Vec3, warnings: &mut Vec<String>| -> Vec<Option<Vec3>> {
        contacts
            .iter()
            .enumerate()
            .map(|(i, c)| {
                let d = center - c.point;
                let n = d.norm();
                let scale = center.norm().max(c.point.norm()).max(1.0);
                if n <= 1e-12 * scale {
                    warnings.push(format!(
                        "contacts[{i}]: the contact is at the object centre, so its default normal is undefined"
                    ));
                    None
                } else {
                    Some(d / n)
                }
            })
            .collect()
    };
    match spec {
        ObjectSpec::Through { center, normals } => {
            let o = center.unwrap_or_else(centroid);
            let ns = match normals {
                Some(ns) => {
                    if ns.len() != n_listed {
                        return Err(Error::field(
                            "object.normals",
                            format!("expected {n_listed} rows (one per contact), got {}", ns.len()),
                        ));
                    }
                    kept.iter().map(|&i| ns.get(i).map(|n| n / n.norm())).collect()
                }
                None => toward(&o, warnings),
            };
            Ok((o, ns, None))
        }
        ObjectSpec::Solid(s) => {
            for (i, c) in contacts.iter().enumerate() {
                if crate::objects::normal_is_ambiguous(s, &c.point) {
                    warnings.push(format!(
                        "contacts[{}]: the contact is at the solid's centre (or on a cylinder's axis), so its surface normal is arbitrary",
                        kept.get(i).copied().unwrap_or(i)
                    ));
                }
            }
            let ns = contacts.iter().map(|c| Some(crate::objects::inward_normal(s, &c.point))).collect();
            Ok((s.center, ns, Some(s.clone())))
        }
    }
}
