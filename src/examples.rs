//! The paper's examples (section III), each a function that builds its scene from the
//! paper's description and returns the numbers the paper prints. The CLI prints them with
//! `syngrasp example NAME` and the page shows them beside the paper's values.

use crate::analysis::{stiffness, Options};
use crate::error::{Error, Result};
use crate::grasp::Grasp;
use crate::math::{Mat, Real, Vec3};
use crate::report::ser;
use crate::scene::{ContactPlace, ContactSpec, ContactType, HandSpec, Scene, Stiffness, SynergySpec};
use serde::Serialize;
use serde_json::Value;
use std::f64::consts::PI;

/// The examples, by CLI name.
pub const NAMES: [&str; 5] = ["tendon", "fourbar", "writing", "mapping", "planner"];

/// Runs an example by name and returns its JSON: our numbers, the paper's where it prints
/// them (`"paper"`), and `"scene"` when the example has a scene to open (the tendon,
/// four-bar and writing hands, the mapping example's human hand, the planner's best
/// grasp). `syngrasp example NAME` prints it and the page shows it.
pub fn run(name: &str) -> Result<Value> {
    match name {
        "tendon" => tendon()?.to_json(),
        "fourbar" => fourbar()?.to_json(),
        "writing" => writing(),
        "mapping" => mapping(),
        "planner" => planner(),
        other => {
            Err(Error::field("example", format!("unknown example '{other}' (expected one of: {})", NAMES.join(", "))))
        }
    }
}

/// A hard-finger contact at the tip of each of the first `n` fingers (`SGaddFtipContact`).
pub fn tips(n: usize) -> Vec<ContactSpec> {
    (0..n).map(|f| ContactSpec { finger: f, place: ContactPlace::Tip, kind: ContactType::HardFinger }).collect()
}

/// Tendon-driven underactuated hand (section III-C): S from the pulley radii.
pub fn tendon_scene() -> Scene {
    let (r1, r2) = (10.0, 10.0);
    let mut s = Mat::zeros(6, 6);
    for f in 0..3 {
        s[(2 * f, f)] = 1.0 / r1;
        s[(2 * f, 3 + f)] = -r2 / r1;
        s[(2 * f + 1, 3 + f)] = 1.0;
    }
    let mut scene = Scene::new(HandSpec::Builtin("underactuated1".into()));
    scene.q = Some([PI / 4.0, PI / 2.0].repeat(3));
    scene.synergies = SynergySpec::Matrix(s);
    scene.contacts = tips(3);
    // The paper's stiffness, commented out in the shipped script: Kc = I (1 N/mm = 1000 N/m),
    // Kq = 100 I (N mm/rad), Kz = diag(ka, ka, ka, kp, kp, kp), ka = 1, kp = 100.
    scene.stiffness.contact = Stiffness::Scalar(1.0);
    scene.stiffness.joint = Stiffness::Scalar(100.0);
    scene.stiffness.synergy =
        Stiffness::Matrix(Mat::from_diagonal(&crate::math::Vector::from_vec(vec![1.0, 1.0, 1.0, 100.0, 100.0, 100.0])));
    scene
}

/// Result of the tendon example.
pub struct Tendon {
    pub scene: Scene,
    /// `K` (6 x 6) in model units (N/mm, N mm/rad).
    pub grasp_stiffness: Mat,
    /// `P` (9 x 6); the paper prints its first three columns.
    pub p: Mat,
}

impl Tendon {
    /// Diagonal of the translational block in N/m (the paper's units).
    pub fn kt_n_per_m(&self) -> [Real; 3] {
        [0, 1, 2].map(|i| self.grasp_stiffness[(i, i)] * 1000.0)
    }
    /// The example's output: `K`, `P`, the translational stiffness in N/m, the paper's
    /// numbers beside them and the scene.
    pub fn to_json(&self) -> Result<Value> {
        #[derive(Serialize)]
        struct PaperTendon {
            #[serde(rename = "Kt_diag_N_per_m")]
            kt_diag_n_per_m: [u32; 3],
            #[serde(rename = "P_first_columns")]
            p_first_columns: [[Real; 3]; 9],
        }
        #[derive(Serialize)]
        struct Out<'a> {
            #[serde(serialize_with = "ser::matrix")]
            grasp_stiffness: &'a Mat,
            #[serde(rename = "P", serialize_with = "ser::matrix")]
            p: &'a Mat,
            #[serde(rename = "Kt_diag_N_per_m", serialize_with = "ser::numbers")]
            kt_diag_n_per_m: [Real; 3],
            paper: PaperTendon,
            scene: Value,
        }
        to_value(
            "tendon",
            &Out {
                grasp_stiffness: &self.grasp_stiffness,
                p: &self.p,
                kt_diag_n_per_m: self.kt_n_per_m(),
                paper: PaperTendon {
                    kt_diag_n_per_m: [1027, 2014, 195],
                    p_first_columns: [
                        [-0.0719, 0.0, -0.0015],
                        [0.0381, 0.0365, -0.0381],
                        [0.0, 0.0, 0.0],
                        [0.0704, 0.0, -0.0704],
                        [0.0, -0.0729, 0.0],
                        [0.0, 0.0, 0.0],
                        [0.0015, 0.0, 0.0719],
                        [-0.0381, 0.0365, 0.0381],
                        [0.0, 0.0, 0.0],
                    ],
                },
                scene: self.scene.to_value(),
            },
        )
    }
}

/// `value` as JSON (the examples' outputs); a failure names the example.
fn to_value<T: Serialize>(example: &str, value: &T) -> Result<Value> {
    serde_json::to_value(value).map_err(|e| Error::numerical(example, e.to_string()))
}

/// Runs the tendon example.
pub fn tendon() -> Result<Tendon> {
    let scene = tendon_scene();
    let g = Grasp::from_scene(&scene)?;
    let opts = Options::default();
    let k = stiffness::grasp_stiffness(&g, &opts).map_err(|e| Error::numerical("tendon", e.to_string()))?;
    let m =
        crate::analysis::maps::quasistatic_maps(&g, &opts).map_err(|e| Error::numerical("tendon", e.to_string()))?;
    Ok(Tendon { scene, grasp_stiffness: k, p: m.p })
}

/// One configuration of the four-bar finger (section III-C, Fig. 9).
#[derive(Debug, Clone, PartialEq)]
pub struct FourBarConfig {
    pub za: Real,
    pub zp: Real,
    /// Joint values `q1 = za + gamma(zp)`, `q2 = alpha + zp - pi`.
    pub q1: Real,
    pub q2: Real,
    /// The non-linear entry of `S`, `d gamma / d zp`.
    pub dgamma_dzp: Real,
}

/// Four-bar linkage lengths of `SGexampleUnderactuatedNL` (mm) and the constant angle alpha.
pub const FOURBAR_LINKS: (Real, Real, Real, Real, Real) = (38.0, 20.0, 35.0, 15.0, 3.0 * PI / 4.0);

/// `gamma = gamma1 + gamma2` and its derivative in `zp`, for links `a1..a4`:
/// `d = sqrt(a1^2 + a4^2 - 2 a1 a4 cos zp)`, `gamma1 = acos((a1^2 + d^2 - a4^2) / (2 a1 d))`,
/// `gamma2 = acos((a2^2 + d^2 - a3^2) / (2 a2 d))`.
pub fn fourbar_gamma(zp: Real) -> Result<(Real, Real)> {
    let (a1, a2, a3, a4, _) = FOURBAR_LINKS;
    let d = (a1 * a1 + a4 * a4 - 2.0 * a1 * a4 * zp.cos()).sqrt();
    let dd = a1 * a4 * zp.sin() / d;
    // acos(u) with u = (x^2 + d^2 - y^2) / (2 x d); du/dd = (d^2 - x^2 + y^2) / (2 x d^2).
    let term = |x: Real, y: Real| -> Result<(Real, Real)> {
        let u = (x * x + d * d - y * y) / (2.0 * x * d);
        if !(-1.0..=1.0).contains(&u) {
            return Err(Error::field("zp", format!("the four-bar linkage cannot close at zp = {zp}")));
        }
        let du = (d * d - x * x + y * y) / (2.0 * x * d * d);
        Ok((u.acos(), -du / (1.0 - u * u).sqrt()))
    };
    let (g1, dg1) = term(a1, a4)?;
    let (g2, dg2) = term(a2, a3)?;
    Ok((g1 + g2, (dg1 + dg2) * dd))
}

/// The four-bar finger's three configurations of Fig. 9.
pub struct FourBar {
    pub configs: Vec<FourBarConfig>,
    /// The hand at the first configuration, with its four-bar synergy matrix.
    pub scene: Scene,
    /// `P` (9 x 3) of the first configuration: contact forces per active input `za`.
    pub p_active: Mat,
}

impl FourBar {
    /// The example's output: the three configurations, `P` of the active inputs, the
    /// paper's numbers beside them and the scene.
    pub fn to_json(&self) -> Result<Value> {
        #[derive(Serialize)]
        struct Config {
            #[serde(serialize_with = "ser::number")]
            za: Real,
            #[serde(serialize_with = "ser::number")]
            zp: Real,
            #[serde(serialize_with = "ser::number")]
            q1: Real,
            #[serde(serialize_with = "ser::number")]
            q2: Real,
            #[serde(serialize_with = "ser::number")]
            dgamma_dzp: Real,
        }
        #[derive(Serialize)]
        struct PaperFourBar {
            dgamma_dzp: [Real; 3],
        }
        #[derive(Serialize)]
        struct Out<'a> {
            configs: Vec<Config>,
            #[serde(rename = "P_active", serialize_with = "ser::matrix")]
            p_active: &'a Mat,
            paper: PaperFourBar,
            scene: Value,
        }
        let configs = self
            .configs
            .iter()
            .map(|c| Config { za: c.za, zp: c.zp, q1: c.q1, q2: c.q2, dgamma_dzp: c.dgamma_dzp })
            .collect();
        to_value(
            "fourbar",
            &Out {
                configs,
                p_active: &self.p_active,
                paper: PaperFourBar { dgamma_dzp: [-0.7369, -0.7647, -0.7435] },
                scene: self.scene.to_value(),
            },
        )
    }
}

/// Runs the four-bar example: `S_i = [[1, dgamma/dzp], [0, 1]]` per finger with columns
/// ordered `[za_1, zp_1, za_2, zp_2, za_3, zp_3]`; the active inputs are the `za`.
pub fn fourbar() -> Result<FourBar> {
    let alpha = FOURBAR_LINKS.4;
    let mut configs = vec![];
    for (za, zp) in [(PI / 10.0, 3.0 * PI / 4.0), (PI / 4.0, 2.0 * PI / 3.0), (0.0, PI / 2.0)] {
        let (gamma, dg) = fourbar_gamma(zp)?;
        configs.push(FourBarConfig { za, zp, q1: za + gamma, q2: alpha + zp - PI, dgamma_dzp: dg });
    }
    let c = &configs[0];
    let mut s = Mat::zeros(6, 6);
    for f in 0..3 {
        s[(2 * f, 2 * f)] = 1.0;
        s[(2 * f, 2 * f + 1)] = c.dgamma_dzp;
        s[(2 * f + 1, 2 * f + 1)] = 1.0;
    }
    let mut scene = Scene::new(HandSpec::Builtin("underactuated1".into()));
    scene.q = Some([c.q1, c.q2].repeat(3));
    scene.synergies = SynergySpec::Matrix(s);
    scene.contacts = tips(3);
    scene.stiffness.joint = Stiffness::Scalar(100.0);
    // Passive inputs stiffer than the active ones (ka = 1, kp = 100), by input.
    scene.stiffness.synergy =
        Stiffness::Matrix(Mat::from_diagonal(&crate::math::Vector::from_vec(vec![1.0, 100.0, 1.0, 100.0, 1.0, 100.0])));
    let g = Grasp::from_scene(&scene)?;
    let m = crate::analysis::maps::quasistatic_maps(&g, &Options::default())
        .map_err(|e| Error::numerical("fourbar", e.to_string()))?;
    let mut p_active = Mat::zeros(m.p.nrows(), 3);
    for f in 0..3 {
        p_active.set_column(f, &m.p.column(2 * f));
    }
    Ok(FourBar { configs, p_active, scene })
}

/// The stylus grasp of the writing example (section III-A): paradigmatic hand in the
/// writing posture, thumb and index tips and the end of the middle finger's third link,
/// the first six Santello synergies, identity stiffness.
pub fn writing_scene() -> Result<Scene> {
    let (_, s) = crate::hands::santello()?;
    let mut scene = Scene::new(HandSpec::Builtin("paradigmatic".into()));
    scene.q = Some(vec![
        PI,
        3.0 * PI / 4.0,
        0.3,
        0.1,
        0.15,
        0.7,
        1.5,
        0.0,
        0.1,
        0.7665,
        1.7598,
        0.0,
        -0.1479,
        1.1946,
        1.4081,
        0.9388,
        -0.3563,
        1.5801,
        1.2122,
        0.8081,
    ]);
    scene.synergies = SynergySpec::Matrix(s.columns(0, 6).into_owned());
    scene.contacts = vec![
        ContactSpec { finger: 0, place: ContactPlace::Tip, kind: ContactType::HardFinger },
        ContactSpec { finger: 1, place: ContactPlace::Tip, kind: ContactType::HardFinger },
        ContactSpec { finger: 2, place: ContactPlace::Link { link: 2, alpha: 1.0 }, kind: ContactType::HardFinger },
    ];
    Ok(scene)
}

/// The writing example's result: the kinematic manipulability of the stylus rigid-body
/// motions.
#[derive(Serialize)]
struct WritingResult {
    kinematic_manipulability: WritingManipulability,
    scene: Value,
}

#[derive(Serialize)]
struct WritingManipulability {
    /// Object motions `ueig` (6 x k).
    #[serde(serialize_with = "ser::matrix")]
    u_directions: Mat,
    #[serde(serialize_with = "ser::opt_numbers")]
    values: Vec<Option<Real>>,
    /// Synergy motions `zeig` (nz x k).
    #[serde(serialize_with = "ser::matrix")]
    z_directions: Mat,
}

/// The writing example's kinematic manipulability of the stylus rigid-body motions.
pub fn writing() -> Result<Value> {
    let scene = writing_scene()?;
    let r = crate::report::analyze(&scene)?;
    let km = r
        .kinematic_manipulability
        .ok_or_else(|| Error::numerical("writing", "the stylus grasp has no rigid-body motions"))?;
    let out = WritingResult {
        kinematic_manipulability: WritingManipulability {
            u_directions: km.task,
            values: km.values,
            z_directions: km.input,
        },
        scene: scene.to_value(),
    };
    serde_json::to_value(out).map_err(|e| Error::numerical("writing", e.to_string()))
}

/// The mapping example's two scenes: the paradigmatic hand at Santello's mean posture with
/// its 15 synergies and five fingertips, and the modular hand at `[pi/4, pi/3, pi/3]` per
/// finger with three fingertips.
pub fn mapping_scenes() -> Result<(Scene, Scene)> {
    let (qm, _) = crate::hands::santello()?;
    let mut human = Scene::new(HandSpec::Builtin("paradigmatic".into()));
    human.q = Some(qm);
    human.synergies = SynergySpec::Santello;
    human.contacts = tips(5);
    let mut robot = Scene::new(HandSpec::Builtin("modular".into()));
    robot.q = Some([PI / 4.0, PI / 3.0, PI / 3.0].repeat(3));
    robot.contacts = tips(3);
    Ok((human, robot))
}

/// Maps the paradigmatic synergies onto the modular hand (eq. 23).
pub fn mapping() -> Result<Value> {
    let (h, r) = mapping_scenes()?;
    let m = crate::mapping::map_synergies(&Grasp::from_scene(&h)?, &Grasp::from_scene(&r)?)?;
    #[derive(Serialize)]
    struct Sphere {
        #[serde(serialize_with = "ser::vec3")]
        center: Vec3,
        #[serde(serialize_with = "ser::number")]
        radius: Real,
    }
    #[derive(Serialize)]
    struct Out {
        scene: Value,
        scene_robot: Value,
        #[serde(serialize_with = "ser::number")]
        scale_factor: Real,
        #[serde(rename = "Sr", serialize_with = "ser::matrix")]
        sr: Mat,
        human_sphere: Sphere,
        robot_sphere: Sphere,
    }
    let out = Out {
        scene: h.to_value(),
        scene_robot: r.to_value(),
        scale_factor: m.scale_factor,
        sr: m.sr,
        human_sphere: Sphere { center: m.human_sphere.0, radius: m.human_sphere.1 },
        robot_sphere: Sphere { center: m.robot_sphere.0, radius: m.robot_sphere.1 },
    };
    serde_json::to_value(out).map_err(|e| Error::numerical("mapping", e.to_string()))
}

/// The planner example (section III-D, Table II): three-fingered hand, 50 mm cube,
/// N = 10 pregrasps, seed 1, ranked by GII ([`crate::synthesis::planner::paper_example`]).
pub fn planner() -> Result<Value> {
    let mut v = crate::synthesis::planner::paper_example(10, 1)?;
    // The ranked candidates and the index of the best at the top level, and the best
    // grasp's scene as `scene` (the scene the page opens).
    let (candidates, best) = (v["plan"]["candidates"].clone(), v["plan"]["best"].clone());
    let best_scene = v["plan"]["best_scene"].clone();
    if let Some(o) = v.as_object_mut() {
        o.insert("candidates".into(), candidates);
        o.insert("best".into(), best);
        if !best_scene.is_null() {
            o.insert("scene".into(), best_scene);
        }
    }
    Ok(v)
}
