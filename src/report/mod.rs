//! `analyze(&Scene) -> Report`: the one code path behind the CLI, the wasm API and the
//! golden tests. The report is typed: one section per group of results (the files of this
//! module), serialised with the keys of `shared/scene-format.md`. The JSON has sorted keys
//! at every level (the order it has always had): [`Wire`] and the sections declare their
//! fields in that order.

mod compliance;
mod forces;
mod grasp_data;
pub mod ser;
mod subspaces;

pub use compliance::{MapsReport, QualityReport, QuasistaticResponse};
pub use forces::{ContactForces, EpsilonLinfReport, ExactConesReport, FrictionReport, WrenchSpaceReport};
pub use grasp_data::{ContactReport, FingerReport, HandReport, Kinematics, Matrices};
pub use subspaces::{
    ControllableInternalForces, GraspAnalysis, HomogeneousSolutionReport, ManipulabilityReport, RigidBodyMotions,
};

use crate::analysis::{
    forces as force_analysis, hsolution, manipulability, maps, quality, stiffness, subspaces as subspace_analysis,
    Options,
};
use crate::error::Result;
use crate::grasp::Grasp;
use crate::math::{Mat, Vec3};
use crate::scene::Scene;
use serde::{Serialize, Serializer};
use std::collections::BTreeMap;

/// The analysis of one scene: the resolved grasp and every result, typed. `None` is a
/// result that is undefined for this grasp (`null` in the JSON), with a warning under its
/// key in [`Report::warnings`].
#[derive(Debug, Clone)]
pub struct Report {
    /// The resolved grasp (matrices, contacts, kinematics).
    pub grasp: Grasp,
    /// Sizes, posture, fingertips, joints, object centre.
    pub kinematics: Kinematics,
    /// The `hand` key.
    pub hand: HandReport,
    /// The resolved contacts.
    pub contacts: Vec<ContactReport>,
    /// `H`, `G`, `J`, `S`.
    pub matrices: Matrices,
    /// The quasi-static maps (`None`: a singular grasp).
    pub maps: Option<MapsReport>,
    /// `grasp_stiffness`: `K` (6 x 6).
    pub grasp_stiffness: Option<Mat>,
    /// Quality indices of `J` (`quality`) and of `J S` (`quality_JS`).
    pub quality: QualityReport,
    pub quality_js: QualityReport,
    /// The response to the scene's `dzr`: `None` when the scene has no `dzr` (the key is
    /// absent), `Some(None)` when the maps are undefined (`null`).
    pub quasistatic: Option<Option<QuasistaticResponse>>,
    /// `SGgraspAnalysis` (`None` without contacts: `internal_forces` is `null` and
    /// `grasp_analysis` absent).
    pub grasp_analysis: Option<GraspAnalysis>,
    pub controllable_internal_forces: Option<ControllableInternalForces>,
    pub rigid_body_motions: Option<RigidBodyMotions>,
    /// The best internal forces within the friction cones.
    pub contact_forces: Option<ContactForces>,
    /// Force closure and epsilon (`None` also when `Options::wrench_space` is off).
    pub wrench_space: Option<WrenchSpaceReport>,
    /// `quasistatic_hsolution`.
    pub hsolution: Option<HomogeneousSolutionReport>,
    pub kinematic_manipulability: Option<ManipulabilityReport>,
    pub force_manipulability: Option<ManipulabilityReport>,
    /// Why results are missing or approximate, by report key.
    pub warnings: Warnings,
}

impl Report {
    /// The report as compact JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).unwrap_or_default()
    }
    /// The report as indented JSON.
    pub fn to_json_pretty(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_else(|_| self.to_json())
    }
    /// The report as a JSON value (for tests and tools that walk it by key).
    pub fn to_value(&self) -> serde_json::Value {
        serde_json::to_value(self).unwrap_or_default()
    }
    /// `internal_forces`: `E`, when there are contacts.
    pub fn internal_forces(&self) -> Option<&Mat> {
        self.grasp_analysis.as_ref().map(|g| &g.e)
    }
}

/// Warnings per report key (sorted by key), in the order they were raised.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Warnings(pub BTreeMap<String, Vec<String>>);

impl Warnings {
    fn add(&mut self, key: &str, msg: impl Into<String>) {
        self.0.entry(key.to_string()).or_default().push(msg.into());
    }
    /// The warnings of one key (empty when none).
    pub fn of(&self, key: &str) -> &[String] {
        self.0.get(key).map(Vec::as_slice).unwrap_or(&[])
    }
}

/// The report's top-level keys, in the JSON's (sorted) order.
#[derive(Serialize)]
struct Wire<'a> {
    #[serde(rename = "G", serialize_with = "ser::matrix")]
    g: &'a Mat,
    #[serde(rename = "H", serialize_with = "ser::matrix")]
    h: &'a Mat,
    #[serde(rename = "J", serialize_with = "ser::matrix")]
    j: &'a Mat,
    #[serde(rename = "S", serialize_with = "ser::matrix")]
    s: &'a Mat,
    contact_forces: &'a Option<ContactForces>,
    contacts: &'a [ContactReport],
    controllable_internal_forces: &'a Option<ControllableInternalForces>,
    #[serde(serialize_with = "ser::vec3s")]
    fingertips: &'a [Vec3],
    force_manipulability: Option<subspaces::ForceView<'a>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    grasp_analysis: &'a Option<GraspAnalysis>,
    #[serde(serialize_with = "ser::opt_matrix")]
    grasp_stiffness: &'a Option<Mat>,
    hand: &'a HandReport,
    #[serde(serialize_with = "ser::opt_matrix")]
    internal_forces: Option<Mat>,
    #[serde(serialize_with = "ser::vec3_lists")]
    joints: &'a [Vec<Vec3>],
    kinematic_manipulability: Option<subspaces::KinematicView<'a>>,
    maps: &'a Option<MapsReport>,
    nc: usize,
    nl: usize,
    nq: usize,
    nz: usize,
    #[serde(serialize_with = "ser::vec3")]
    object_center: &'a Vec3,
    #[serde(serialize_with = "ser::numbers")]
    q: &'a [f64],
    #[serde(serialize_with = "ser::numbers")]
    q_ref: &'a [f64],
    quality: &'a QualityReport,
    #[serde(rename = "quality_JS")]
    quality_js: &'a QualityReport,
    #[serde(skip_serializing_if = "Option::is_none")]
    quasistatic: &'a Option<Option<QuasistaticResponse>>,
    quasistatic_hsolution: &'a Option<HomogeneousSolutionReport>,
    rigid_body_motions: &'a Option<RigidBodyMotions>,
    /// Length unit of every position, size and stiffness (`robot-hands.md`).
    units: &'static str,
    warnings: &'a Warnings,
    wrench_space: &'a Option<WrenchSpaceReport>,
}

impl Serialize for Report {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        let k = &self.kinematics;
        Wire {
            g: &self.matrices.g,
            h: &self.matrices.h,
            j: &self.matrices.j,
            s: &self.matrices.s,
            contact_forces: &self.contact_forces,
            contacts: &self.contacts,
            controllable_internal_forces: &self.controllable_internal_forces,
            fingertips: &k.fingertips,
            force_manipulability: self.force_manipulability.as_ref().map(subspaces::ForceView::of),
            grasp_analysis: &self.grasp_analysis,
            grasp_stiffness: &self.grasp_stiffness,
            hand: &self.hand,
            internal_forces: self.internal_forces().cloned(),
            joints: &k.joints,
            kinematic_manipulability: self.kinematic_manipulability.as_ref().map(subspaces::KinematicView::of),
            maps: &self.maps,
            nc: k.nc,
            nl: k.nl,
            nq: k.nq,
            nz: k.nz,
            object_center: &k.object_center,
            q: &k.q,
            q_ref: &k.q_ref,
            quality: &self.quality,
            quality_js: &self.quality_js,
            quasistatic: &self.quasistatic,
            quasistatic_hsolution: &self.hsolution,
            rigid_body_motions: &self.rigid_body_motions,
            units: "mm",
            warnings: &self.warnings,
            wrench_space: &self.wrench_space,
        }
        .serialize(s)
    }
}

/// The `wrench_space` section of the report of grasp `g` with friction `mu` (force
/// closure and the Ferrari-Canny epsilons of hard-finger cones), its warnings added to `w`;
/// `None` when `opts.wrench_space` is off or the grasp has no force model.
fn wrench_space_section(
    g: &Grasp,
    mu: crate::math::Real,
    opts: &Options,
    w: &mut Warnings,
) -> Option<WrenchSpaceReport> {
    if !opts.wrench_space {
        w.add("wrench_space", "not computed (Options::wrench_space is off)");
        None
    } else if g.nc() > 0 && g.normals.iter().all(|n| n.is_some()) {
        // The hull of the (k+1)^nc Minkowski points is only affordable for two contacts
        // (81 points); beyond that the report brackets the L-infinity epsilon by support
        // bounds: the exact search on the sum's support function
        // (`EpsilonMethod::Search`) costs 1.5-20 ms at 5-10 contacts, several times the
        // rest of the report. The upper bound is the support function at the normals of
        // the 16 L1 facets nearest the origin, refined locally from the best one (no
        // random directions). Force closure and the L1 epsilon come from the expanding
        // polytope; the L1 hull is built for the volume and those normals.
        let wo = crate::analysis::wrench_space::WrenchOptions {
            exact_cones: false,
            linf_max_points: 100,
            support_samples: 0,
            support_seeds: Some(16),
            support_refine: 1,
            method: crate::analysis::wrench_space::EpsilonMethod::Hull,
            linf: opts.wrench_space_linf,
            volume: opts.wrench_space_volume,
            ..Default::default()
        };
        if !opts.wrench_space_volume {
            w.add("wrench_space", "volume_l1 not computed (Options::wrench_space_volume is off)");
        }
        if !opts.wrench_space_linf {
            w.add(
                "wrench_space",
                "epsilon_linf not computed (Options::wrench_space_linf is off): bracketed by eps1 and nc eps1",
            );
        }
        match crate::analysis::wrench_space::wrench_quality_of_grasp(g, mu, &wo) {
            Ok(q) => {
                for m in &q.warnings {
                    w.add("wrench_space", m.clone());
                }
                let mut section = WrenchSpaceReport::of(&q, mu);
                if opts.wrench_space_exact_cones {
                    let mut found = vec![];
                    let exact = crate::analysis::wrench_space::exact_cone_epsilon_of_grasp(g, mu, &wo, &mut found);
                    found.iter().for_each(|m| w.add("wrench_space", m.clone()));
                    match exact {
                        Ok(e) => {
                            section.epsilon_exact_cones = Some(ExactConesReport {
                                lower: e.lower,
                                rtol: crate::analysis::epsilon_search::EpsilonOptions::default().exact_cone_rtol,
                                upper: e.upper,
                                value: e.value,
                            })
                        }
                        Err(e) => w.add("wrench_space", format!("epsilon_exact_cones: {e}")),
                    }
                }
                if opts.wrench_space_linf_exact {
                    section.epsilon_linf_exact = if q.epsilon_linf.value.is_some() {
                        // Already exact (two contacts' Minkowski hull, or not force closure).
                        Some(section.epsilon_linf.clone())
                    } else {
                        let mut found = vec![];
                        let exact = crate::analysis::wrench_space::exact_linf_epsilon_of_grasp(
                            g,
                            mu,
                            &wo,
                            q.force_closure,
                            q.epsilon_l1,
                            &mut found,
                        );
                        found.iter().for_each(|m| w.add("wrench_space", m.clone()));
                        match exact {
                            Ok(e) => Some(EpsilonLinfReport::of(&e)),
                            Err(e) => {
                                w.add("wrench_space", format!("epsilon_linf_exact: {e}"));
                                None
                            }
                        }
                    };
                }
                Some(section)
            }
            Err(e) => {
                w.add("wrench_space", e.to_string());
                None
            }
        }
    } else {
        let why = if g.nc() == 0 {
            "no contacts"
        } else {
            "some contact normal is undefined (a contact at the object centre)"
        };
        w.add("wrench_space", why);
        None
    }
}

/// The `wrench_space` section alone, as [`analyze_with`] computes it (the same numbers
/// and warnings for that key), without the rest of the report.
pub fn wrench_space_only(scene: &Scene, opts: &Options) -> Result<(Option<WrenchSpaceReport>, Warnings)> {
    let g = Grasp::from_scene(scene)?;
    let mut w = Warnings::default();
    let section = wrench_space_section(&g, scene.friction.mu, opts, &mut w);
    Ok((section, w))
}

/// Analyses a scene with the default [`Options`].
pub fn analyze(scene: &Scene) -> Result<Report> {
    analyze_with(scene, &Options::default())
}

/// Parses scene JSON text and returns the report as JSON text.
pub fn analyze_json(text: &str) -> Result<String> {
    Ok(analyze(&Scene::from_json(text)?)?.to_json())
}

/// Analyses a scene. Input errors (a wrong length, a bad index) are `Err`; a singular
/// grasp is not an error: the affected results are `None` with a warning.
pub fn analyze_with(scene: &Scene, opts: &Options) -> Result<Report> {
    let g = Grasp::from_scene_with(scene, opts.jacobian)?;
    let mut w = Warnings::default();
    for msg in &g.warnings {
        w.add("contacts", msg.clone());
    }
    if let crate::scene::ObjectSpec::Solid(crate::scene::Solid { mesh: Some(m), .. }) = &scene.object {
        if let Some(open) = m.geometry().map(|g| g.open_edges()).filter(|&n| n > 0) {
            w.add(
                "object_center",
                format!(
                    "the mesh object '{}' is not closed ({open} edges without exactly two triangles): inside and outside near its openings are as its surface normals say",
                    m.name()
                ),
            );
        }
    }
    let outside = crate::synergies::joints_outside_limits(&g.model, &g.kin.q);
    if !outside.is_empty() {
        w.add("q", format!("joints {outside:?} are outside the hand's joint limits"));
    }
    let nc = g.nc();

    // Quasi-static maps.
    let prepared = crate::analysis::Prepared::new(&g);
    let maps = if nc == 0 {
        w.add("maps", "no contacts: there is no grasp to analyse");
        None
    } else {
        match maps::quasistatic_maps_of(&prepared, opts) {
            Ok(m) => Some(m),
            Err(e) => {
                w.add("maps", format!("{e} (a singular grasp: the contacts cannot balance every wrench)"));
                None
            }
        }
    };

    // Grasp stiffness.
    let grasp_stiffness = if nc == 0 {
        w.add("grasp_stiffness", "no contacts");
        None
    } else {
        match stiffness::grasp_stiffness_of(&prepared, opts) {
            Ok(k) => Some(k),
            Err(e) => {
                w.add("grasp_stiffness", e.to_string());
                None
            }
        }
    };

    // Quality indices.
    let qi = quality::quality_indices_of(&prepared, opts);
    for m in &qi.warnings {
        w.add("quality", m.clone());
    }
    let js = &g.j * &g.s;
    let qjs = quality::quality_indices_with(&prepared, &js, opts);
    for m in &qjs.warnings {
        w.add("quality_JS", format!("with J S: {m}"));
    }

    // Quasi-static response to dzr.
    let quasistatic = scene.dzr.as_ref().map(|dzr| match &maps {
        Some(m) => Some(QuasistaticResponse::of(maps::quasistatic(&g, m, dzr), dzr)),
        None => {
            w.add("quasistatic", "the quasi-static maps are undefined for this grasp");
            None
        }
    });

    // Subspaces (also the basis of the best internal forces).
    let subspaces = opts.subspaces || opts.contact_forces;
    if !subspaces {
        for k in ["internal_forces", "controllable_internal_forces", "rigid_body_motions"] {
            w.add(k, "not computed (Options::subspaces is off)");
        }
    }
    let grasp_analysis = if !subspaces {
        None
    } else if nc > 0 {
        Some(GraspAnalysis::of(subspace_analysis::internal_forces(&g, opts)))
    } else {
        w.add("internal_forces", "no contacts");
        None
    };
    let mut force_basis: Option<(&Mat, &'static str)> = grasp_analysis.as_ref().map(|ga| (&ga.e, "E"));
    let (controllable_internal_forces, rigid_body_motions) = match &maps {
        _ if !subspaces => (None, None),
        Some(m) => {
            let (es, rb) = subspace_analysis::controllable_internal_forces_and_rigid_body_motions(m, opts);
            let nh = es.ncols();
            (Some(ControllableInternalForces { es, nh }), Some(RigidBodyMotions::of(rb)))
        }
        None => {
            for k in ["controllable_internal_forces", "rigid_body_motions"] {
                w.add(k, "the quasi-static maps are undefined for this grasp");
            }
            (None, None)
        }
    };
    if let Some(c) = controllable_internal_forces.as_ref().filter(|c| c.nh > 0) {
        force_basis = Some((&c.es, "Es"));
    }

    // Why the force analyses (best internal forces, wrench space) cannot run, if they cannot.
    let normals_defined = g.normals.iter().all(|n| n.is_some());
    let no_force_model =
        if nc == 0 { "no contacts" } else { "some contact normal is undefined (a contact at the object centre)" };

    // Best internal forces within the friction cones (eq. 9 parametrisation).
    let contact_forces = match force_basis {
        _ if !opts.contact_forces => {
            w.add("contact_forces", "not computed (Options::contact_forces is off)");
            None
        }
        Some((e, basis)) if normals_defined && nc > 0 => {
            let normals: Vec<Vec3> = g.normals.iter().flatten().copied().collect();
            let fo = force_analysis::ForceOptions {
                mu: scene.friction.mu,
                fmin: scene.friction.fmin,
                fmax: scene.friction.fmax,
                ..Default::default()
            };
            match force_analysis::best_internal_forces(&g.g, e, &scene.load, &normals, &fo) {
                Some(d) => {
                    if !d.feasible {
                        w.add("contact_forces", "no internal force keeps every contact inside its friction cone and force bounds; the forces shown minimise the violation");
                    }
                    Some(ContactForces {
                        basis,
                        cost: d.cost,
                        feasible: d.feasible,
                        fmax: fo.fmax,
                        fmin: fo.fmin,
                        friction: d.friction.iter().map(FrictionReport::of).collect(),
                        iterations: d.iterations,
                        joint_effort: force_analysis::joint_effort(&g.j, &d.lambda, None),
                        joint_torques: g.j.transpose() * &d.lambda,
                        mu: fo.mu,
                        y: d.y,
                        lambda: d.lambda,
                    })
                }
                None => {
                    w.add("contact_forces", "the grasp matrix could not be pseudo-inverted");
                    None
                }
            }
        }
        _ => {
            w.add("contact_forces", no_force_model);
            None
        }
    };

    let wrench_space = wrench_space_section(&g, scene.friction.mu, opts, &mut w);

    // Homogeneous solution and manipulability.
    // The homogeneous system needs no inverse, so it exists for singular grasps too.
    let gamma = if nc == 0 || !opts.homogeneous_solution {
        None
    } else {
        match hsolution::homogeneous_solution(&g, opts) {
            Ok(h) => Some(h),
            Err(e) => {
                w.add("quasistatic_hsolution", e.to_string());
                None
            }
        }
    };
    let (mut kinematic_manipulability, mut force_manipulability) = (None, None);
    match &gamma {
        Some(h) => {
            let wu = Mat::identity(6, 6);
            let wz = Mat::identity(g.nz(), g.nz());
            for (key, result, slot, infinite) in [
                (
                    "kinematic_manipulability",
                    manipulability::kinematic(h, &wu, &wz),
                    &mut kinematic_manipulability,
                    "object motion direction(s) need no synergy motion (an infinite ratio, shown as null)",
                ),
                (
                    "force_manipulability",
                    manipulability::force(h, &wu, &wz),
                    &mut force_manipulability,
                    "wrench direction(s) need no synergy force (an infinite ratio, shown as null): the structure resists them passively",
                ),
            ] {
                match result {
                    Ok(m) => {
                        let inf = m.values.iter().filter(|v| v.is_none()).count();
                        if inf > 0 {
                            w.add(key, format!("{inf} {infinite}"));
                        }
                        *slot = Some(ManipulabilityReport::of(m));
                    }
                    Err(e) => w.add(key, e.to_string()),
                }
            }
        }
        None => {
            for k in ["quasistatic_hsolution", "kinematic_manipulability", "force_manipulability"] {
                if !opts.homogeneous_solution {
                    w.add(k, "not computed (Options::homogeneous_solution is off)");
                } else if nc == 0 {
                    w.add(k, "no contacts");
                } else if k != "quasistatic_hsolution" {
                    w.add(k, "the homogeneous solution is undefined for this grasp");
                }
            }
        }
    }
    Ok(Report {
        kinematics: Kinematics::of(&g),
        hand: HandReport::of(&g),
        contacts: ContactReport::all(&g),
        matrices: Matrices::of(&g),
        maps: maps.as_ref().map(MapsReport::of),
        grasp_stiffness,
        quality: QualityReport::of(&qi),
        quality_js: QualityReport::of(&qjs),
        quasistatic,
        grasp_analysis,
        controllable_internal_forces,
        rigid_body_motions,
        contact_forces,
        wrench_space,
        hsolution: gamma.as_ref().map(HomogeneousSolutionReport::of),
        kinematic_manipulability,
        force_manipulability,
        warnings: w,
        grasp: g,
    })
}
