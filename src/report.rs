//! `analyze(&Scene) -> Report`: the one code path behind the CLI, the wasm API and the
//! golden tests. The JSON keys are those of `shared/scene-format.md`.

use crate::analysis::hsolution::{self, Part, Unknown};
use crate::analysis::{forces, manipulability, maps, quality, stiffness, subspaces, Options};
use crate::error::Result;
use crate::grasp::Grasp;
use crate::json::{mat_to_json, num, vec3_to_json, vec_to_json};
use crate::scene::Scene;
use serde_json::{json, Map, Value};

/// The analysis of one scene: the grasp data and every result, as JSON-ready values.
#[derive(Debug, Clone)]
pub struct Report {
    /// The resolved grasp (matrices, contacts, kinematics).
    pub grasp: Grasp,
    /// The report object (keys of the scene format).
    pub value: Value,
}

impl Report {
    /// The report as compact JSON.
    pub fn to_json(&self) -> String {
        self.value.to_string()
    }
    /// The report as indented JSON.
    pub fn to_json_pretty(&self) -> String {
        serde_json::to_string_pretty(&self.value).unwrap_or_else(|_| self.to_json())
    }
}

/// Collects warnings per report key.
#[derive(Default)]
struct Warnings(Map<String, Value>);

impl Warnings {
    fn add(&mut self, key: &str, msg: impl Into<String>) {
        let e = self.0.entry(key.to_string()).or_insert_with(|| Value::Array(vec![]));
        if let Value::Array(a) = e {
            a.push(Value::String(msg.into()));
        }
    }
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
/// grasp is not an error: the affected keys are `null` with a warning.
pub fn analyze_with(scene: &Scene, opts: &Options) -> Result<Report> {
    let g = Grasp::from_scene(scene)?;
    let mut w = Warnings::default();
    for msg in &g.warnings {
        w.add("contacts", msg.clone());
    }
    let mut r = Map::new();
    r.insert("nq".into(), json!(g.nq()));
    r.insert("nz".into(), json!(g.nz()));
    r.insert("nc".into(), json!(g.nc()));
    r.insert("nl".into(), json!(g.nl()));
    r.insert(
        "contacts".into(),
        Value::Array(
            g.contacts
                .iter()
                .zip(&g.normals)
                .map(|(c, n)| {
                    json!({
                        "point": vec3_to_json(&c.point),
                        "normal": n.as_ref().map(vec3_to_json).unwrap_or(Value::Null),
                        "finger": c.finger, "link": c.link, "alpha": num(c.alpha), "type": c.kind.name(),
                    })
                })
                .collect(),
        ),
    );
    r.insert("object_center".into(), vec3_to_json(&g.center));
    r.insert("fingertips".into(), Value::Array(g.kin.fingertips().iter().map(vec3_to_json).collect()));
    r.insert(
        "joints".into(),
        Value::Array(
            (0..g.model.fingers.len())
                .map(|f| Value::Array(g.kin.joint_positions(f).iter().map(vec3_to_json).collect()))
                .collect(),
        ),
    );
    r.insert("q".into(), vec_to_json(&g.kin.q));
    let outside = crate::synergies::joints_outside_limits(&g.model, &g.kin.q);
    if !outside.is_empty() {
        w.add("q", format!("joints {outside:?} are outside the hand's joint limits"));
    }
    r.insert("H".into(), mat_to_json(&g.h));
    r.insert("G".into(), mat_to_json(&g.g));
    r.insert("J".into(), mat_to_json(&g.j));
    r.insert("S".into(), mat_to_json(&g.s));
    r.insert("q_ref".into(), vec_to_json(&g.q_ref));
    r.insert(
        "hand".into(),
        json!({
            "name": g.model.name,
            "kind": g.model.kind,
            "fingers": g.model.fingers.iter().map(|f| json!({ "name": f.name, "n_joints": f.n_joints() })).collect::<Vec<_>>(),
            "limits": g.model.limits.iter().map(|&(a, b)| json!([num(a), num(b)])).collect::<Vec<_>>(),
        }),
    );

    // Quasi-static maps.
    let prepared = crate::analysis::Prepared::new(&g);
    let maps = if g.nc() == 0 {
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
    r.insert(
        "maps".into(),
        maps.as_ref()
            .map(|m| {
                json!({
                    "V": mat_to_json(&m.v), "P": mat_to_json(&m.p), "Q": mat_to_json(&m.q), "T": mat_to_json(&m.t), "Y": mat_to_json(&m.y),
                    "Vq": mat_to_json(&m.vq), "X": mat_to_json(&m.x), "Pq": mat_to_json(&m.pq),
                })
            })
            .unwrap_or(Value::Null),
    );

    // Grasp stiffness.
    let k = if g.nc() == 0 {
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
    r.insert("grasp_stiffness".into(), k.as_ref().map(mat_to_json).unwrap_or(Value::Null));

    // Quality indices.
    let qi = quality::quality_indices_of(&prepared, opts);
    for m in &qi.warnings {
        w.add("quality", m.clone());
    }
    r.insert("quality".into(), quality_json(&qi));
    let js = &g.j * &g.s;
    let qjs = quality::quality_indices_with(&prepared, &js, opts);
    for m in &qjs.warnings {
        w.add("quality_JS", format!("with J S: {m}"));
    }
    r.insert("quality_JS".into(), quality_json(&qjs));

    // Quasi-static response to dzr.
    if let Some(dzr) = &scene.dzr {
        match &maps {
            Some(m) => {
                let s = maps::quasistatic(&g, m, dzr);
                r.insert(
                    "quasistatic".into(),
                    json!({
                        "dzr": vec_to_json(dzr),
                        "du": vec_to_json(s.du.as_slice()), "dq": vec_to_json(s.dq.as_slice()), "dz": vec_to_json(s.dz.as_slice()),
                        "dlambda": vec_to_json(s.dlambda.as_slice()), "dtau": vec_to_json(s.dtau.as_slice()),
                        "dsigma": vec_to_json(s.dsigma.as_slice()), "dqr": vec_to_json(s.dqr.as_slice()),
                    }),
                );
            }
            None => {
                w.add("quasistatic", "the quasi-static maps are undefined for this grasp");
                r.insert("quasistatic".into(), Value::Null);
            }
        }
    }
    // Subspaces.
    let mut force_basis: Option<(crate::math::Mat, &str)> = None;
    if g.nc() > 0 {
        let ga = subspaces::internal_forces(&g, opts);
        force_basis = Some((ga.e.clone(), "E"));
        r.insert("internal_forces".into(), mat_to_json(&ga.e));
        r.insert(
            "grasp_analysis".into(),
            json!({ "E": mat_to_json(&ga.e), "V": mat_to_json(&ga.v), "N": mat_to_json(&ga.n) }),
        );
    } else {
        r.insert("internal_forces".into(), Value::Null);
        w.add("internal_forces", "no contacts");
    }
    match &maps {
        Some(m) => {
            let (es, rb) = subspaces::controllable_internal_forces_and_rigid_body_motions(m, opts);
            if es.ncols() > 0 {
                force_basis = Some((es.clone(), "Es"));
            }
            r.insert("controllable_internal_forces".into(), json!({ "Es": mat_to_json(&es), "nh": es.ncols() }));
            r.insert(
                "rigid_body_motions".into(),
                json!({
                    "Zrb": mat_to_json(&rb.zrb), "Urb": mat_to_json(&rb.urb), "Qrb": mat_to_json(&rb.qrb),
                    "Zarb": mat_to_json(&rb.zarb), "Lrb": mat_to_json(&rb.lrb), "Trb": mat_to_json(&rb.trb),
                }),
            );
        }
        None => {
            for k in ["controllable_internal_forces", "rigid_body_motions"] {
                r.insert(k.into(), Value::Null);
                w.add(k, "the quasi-static maps are undefined for this grasp");
            }
        }
    }
    // Why the force analyses (best internal forces, wrench space) cannot run, if they cannot.
    let no_force_model =
        if g.nc() == 0 { "no contacts" } else { "some contact normal is undefined (a contact at the object centre)" };
    // Best internal forces within the friction cones (eq. 9 parametrisation).
    match (&force_basis, g.normals.iter().all(|n| n.is_some())) {
        (Some((e, name)), true) if g.nc() > 0 => {
            let normals: Vec<crate::math::Vec3> = g.normals.iter().flatten().copied().collect();
            let fo = forces::ForceOptions {
                mu: scene.friction.mu,
                fmin: scene.friction.fmin,
                fmax: scene.friction.fmax,
                ..Default::default()
            };
            match forces::best_internal_forces(&g.g, e, &scene.load, &normals, &fo) {
                Some(d) => {
                    if !d.feasible {
                        w.add("contact_forces", "no internal force keeps every contact inside its friction cone and force bounds; the forces shown minimise the violation");
                    }
                    r.insert(
                        "contact_forces".into(),
                        json!({
                            "basis": name, "mu": fo.mu, "fmin": fo.fmin, "fmax": fo.fmax,
                            "y": vec_to_json(d.y.as_slice()), "lambda": vec_to_json(d.lambda.as_slice()),
                            "cost": num(d.cost), "feasible": d.feasible, "iterations": d.iterations,
                            "joint_torques": vec_to_json((g.j.transpose() * &d.lambda).as_slice()),
                            "joint_effort": num(forces::joint_effort(&g.j, &d.lambda, None)),
                            "friction": d.friction.iter().map(|c| json!({
                                "angle": num(c.angle), "normal_force": num(c.normal_force), "tangential_force": num(c.tangential_force),
                                "cone_margin": num(c.cone_margin), "inside_cone": c.inside_cone,
                            })).collect::<Vec<_>>(),
                        }),
                    );
                }
                None => {
                    w.add("contact_forces", "the grasp matrix could not be pseudo-inverted");
                    r.insert("contact_forces".into(), Value::Null);
                }
            }
        }
        _ => null_with_warning(&mut r, &mut w, "contact_forces", no_force_model),
    }
    // Wrench-space quality (force closure, Ferrari-Canny epsilon), hard-finger cones.
    if !opts.wrench_space {
        w.add("wrench_space", "not computed (Options::wrench_space is off)");
        r.insert("wrench_space".into(), Value::Null);
    } else if g.nc() > 0 && g.normals.iter().all(|n| n.is_some()) {
        // The exact L-infinity hull of (k+1)^nc Minkowski points is only affordable for two
        // contacts (81 points); beyond that the report gives its bracket.
        let wo = crate::analysis::wrench_space::WrenchOptions {
            exact_cones: false,
            linf_max_points: 100,
            ..Default::default()
        };
        match crate::analysis::wrench_space::wrench_quality_of_grasp(&g, scene.friction.mu, &wo) {
            Ok(q) => {
                for m in &q.warnings {
                    w.add("wrench_space", m.clone());
                }
                r.insert(
                    "wrench_space".into(),
                    json!({
                        "force_closure": q.force_closure,
                        "epsilon_l1": num(q.epsilon_l1),
                        "epsilon_linf": {
                            "value": q.epsilon_linf.value.map(num).unwrap_or(Value::Null),
                            "lower": num(q.epsilon_linf.lower), "upper": num(q.epsilon_linf.upper),
                            "method": format!("{:?}", q.epsilon_linf.method),
                        },
                        "volume_l1": num(q.volume_l1),
                        "mu": scene.friction.mu,
                        "cone_edges": q.cone_edges,
                        "torque_scale": num(q.torque_scale),
                        "torque_scale_source": q.torque_scale_source.name(),
                        "affine_dim": q.affine_dim,
                    }),
                );
            }
            Err(e) => {
                w.add("wrench_space", e.to_string());
                r.insert("wrench_space".into(), Value::Null);
            }
        }
    } else {
        null_with_warning(&mut r, &mut w, "wrench_space", no_force_model);
    }
    // Homogeneous solution and manipulability.
    // The homogeneous system needs no inverse, so it exists for singular grasps too.
    let gamma = if g.nc() == 0 {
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
    match &gamma {
        Some(h) => {
            let mut o = Map::new();
            o.insert("size".into(), json!([h.gamma.nrows(), h.gamma.ncols()]));
            o.insert("n_co".into(), json!(h.n_co));
            o.insert("nh".into(), json!(h.nh));
            o.insert("nrb".into(), json!(h.nrb));
            for (name, u) in [("w", Unknown::W), ("s", Unknown::Sigma), ("u", Unknown::U), ("zr", Unknown::Zr)] {
                for (pn, p) in [("co", Part::Co), ("h", Part::H), ("rb", Part::Rb)] {
                    o.insert(format!("{name}{pn}"), mat_to_json(&h.block(u, p)));
                }
            }
            r.insert("quasistatic_hsolution".into(), Value::Object(o));
            let wu = crate::math::Mat::identity(6, 6);
            let wz = crate::math::Mat::identity(g.nz(), g.nz());
            let kinematic = manipulability::kinematic(h, &wu, &wz);
            let force = manipulability::force(h, &wu, &wz);
            for (key, result, names, infinite) in [
                (
                    "kinematic_manipulability",
                    kinematic,
                    ("ueig", "zeig"),
                    "object motion direction(s) need no synergy motion (an infinite ratio, shown as null)",
                ),
                (
                    "force_manipulability",
                    force,
                    ("weig", "seig"),
                    "wrench direction(s) need no synergy force (an infinite ratio, shown as null): the structure resists them passively",
                ),
            ] {
                match result {
                    Ok(m) => {
                        let inf = m.values.iter().filter(|v| v.is_none()).count();
                        if inf > 0 {
                            w.add(key, format!("{inf} {infinite}"));
                        }
                        r.insert(key.into(), manip_json(&m, names.0, names.1));
                    }
                    Err(e) => null_with_warning(&mut r, &mut w, key, &e.to_string()),
                }
            }
        }
        None => {
            for k in ["quasistatic_hsolution", "kinematic_manipulability", "force_manipulability"] {
                r.insert(k.into(), Value::Null);
                if g.nc() == 0 {
                    w.add(k, "no contacts");
                } else if k != "quasistatic_hsolution" {
                    w.add(k, "the homogeneous solution is undefined for this grasp");
                }
            }
        }
    }
    r.insert("warnings".into(), Value::Object(w.0));
    Ok(Report { grasp: g, value: Value::Object(r) })
}

/// Sets `key` to `null` and says why in the warnings.
fn null_with_warning(r: &mut Map<String, Value>, w: &mut Warnings, key: &str, why: &str) {
    w.add(key, why);
    r.insert(key.into(), Value::Null);
}

fn manip_json(m: &manipulability::Manipulability, task: &str, input: &str) -> Value {
    let finite: Vec<f64> = m.values.iter().map(|v| v.unwrap_or(f64::INFINITY)).collect();
    let d = crate::math::Mat::from_diagonal(&crate::math::Vector::from_column_slice(&finite));
    let mut o = Map::new();
    o.insert("values".into(), vec_to_json(&finite));
    o.insert("V".into(), mat_to_json(&m.v));
    o.insert("D".into(), mat_to_json(&d));
    o.insert(task.into(), mat_to_json(&m.task));
    o.insert(input.into(), mat_to_json(&m.input));
    Value::Object(o)
}

fn quality_json(q: &quality::QualityIndices) -> Value {
    let f = |x: Option<f64>| x.map(num).unwrap_or(Value::Null);
    json!({ "mev": f(q.mev), "gii": f(q.gii), "msvg": f(q.msvg), "dtsc": f(q.dtsc), "uot": f(q.uot) })
}
