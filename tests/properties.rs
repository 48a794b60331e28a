//! Property tests of the core: invariants that hold for every hand and posture.
// Native only: it reads files, spawns processes or is too slow for the wasm runner.
#![cfg(not(target_arch = "wasm32"))]

mod common;

use syngrasp::analysis::{maps, quality, stiffness, Options};
use syngrasp::grasp::Grasp;
use syngrasp::kinematics::JacobianConvention;
use syngrasp::math::{rotation, skew, translation, Mat, Mat4, Vec3};
use syngrasp::Scene;

/// A small deterministic generator (xorshift), so the tests are reproducible.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.next()
    }
}

fn random_scene(hand: &str, rng: &mut Rng, kinds: &[&str]) -> Scene {
    let model = syngrasp::hands::builtin(hand).unwrap();
    let q: Vec<f64> = model
        .limits
        .iter()
        .map(|&(a, b)| rng.range(a.min(b) + 0.1 * (b - a).abs(), a.max(b) - 0.1 * (b - a).abs()))
        .collect();
    let contacts: Vec<String> = (0..model.fingers.len())
        .map(|f| {
            let kind = kinds[f % kinds.len()];
            let n = model.fingers[f].n_joints();
            if f % 2 == 0 {
                format!(r#"{{"finger":{f},"tip":true,"type":"{kind}"}}"#)
            } else {
                format!(r#"{{"finger":{f},"link":{},"alpha":{},"type":"{kind}"}}"#, n - 1, rng.range(0.3, 1.0))
            }
        })
        .collect();
    let text = format!(
        r#"{{"version":1,"hand":{{"model":"{hand}"}},"q":{},"contacts":[{}],"stiffness":{{"contact":{},"joint":{},"synergy":{}}}}}"#,
        serde_json::to_string(&q).unwrap(),
        contacts.join(","),
        rng.range(0.5, 20.0),
        rng.range(0.5, 20.0),
        rng.range(0.5, 20.0)
    );
    Scene::from_json(&text).unwrap()
}

fn with_q(scene: &Scene, q: Vec<f64>) -> Scene {
    let mut s = scene.clone();
    s.q = Some(q);
    s
}

#[test]
fn jacobian_matches_finite_differences_of_forward_kinematics() {
    let mut rng = Rng(0x5eed_1234);
    for hand in syngrasp::hands::BUILTIN_NAMES {
        for _ in 0..3 {
            let scene = random_scene(hand, &mut rng, &["hard_finger"]);
            let g = Grasp::from_scene_with(&scene, JacobianConvention::Derivative).unwrap();
            let toolbox = Grasp::from_scene(&scene).unwrap();
            // The toolbox's convention differs only in the sign of the columns of fingers
            // with a reflected base.
            for k in 0..g.nq() {
                let f = g.model.joint_ref(k).unwrap().finger;
                let det = rotation(&g.model.fingers[f].base).determinant().signum();
                assert!((g.j_tilde.column(k) * det - toolbox.j_tilde.column(k)).amax() < 1e-12);
            }
            let nc = g.nc();
            let h = 1e-6;
            for k in 0..g.nq() {
                let mut qp = g.kin.q.clone();
                let mut qm = g.kin.q.clone();
                qp[k] += h;
                qm[k] -= h;
                let gp = Grasp::from_scene(&with_q(&scene, qp)).unwrap();
                let gm = Grasp::from_scene(&with_q(&scene, qm)).unwrap();
                for i in 0..nc {
                    let v_fd = (gp.contacts[i].point - gm.contacts[i].point) / (2.0 * h);
                    let v_j = Vec3::new(g.j_tilde[(3 * i, k)], g.j_tilde[(3 * i + 1, k)], g.j_tilde[(3 * i + 2, k)]);
                    assert!(
                        (v_fd - v_j).norm() <= 1e-5 * (1.0 + v_j.norm()),
                        "{hand} contact {i} joint {k}: fd {v_fd:?} vs J {v_j:?}"
                    );
                    // Angular: R(q+h) R(q-h)' ~ I + [w 2h]x.
                    let c = &g.contacts[i];
                    let fp: Mat4 = gp.kin.link_point_frame(&gp.model, c.finger, c.link, c.alpha).unwrap();
                    let fm: Mat4 = gm.kin.link_point_frame(&gm.model, c.finger, c.link, c.alpha).unwrap();
                    let dr = (rotation(&fp) * rotation(&fm).try_inverse().unwrap() - syngrasp::math::Mat3::identity())
                        / (2.0 * h);
                    let w = Vec3::new(
                        g.j_tilde[(3 * nc + 3 * i, k)],
                        g.j_tilde[(3 * nc + 3 * i + 1, k)],
                        g.j_tilde[(3 * nc + 3 * i + 2, k)],
                    );
                    assert!((dr - skew(&w)).amax() < 1e-5, "{hand} contact {i} joint {k}: angular velocity");
                    let _ = translation(&fp);
                }
            }
        }
    }
}

/// The maps substituted back into eq. (4) give zero residual, for every contact type
/// (the toolbox cannot compute soft-finger or complete contacts at all).
#[test]
fn quasistatic_solution_satisfies_equation_4() {
    let mut rng = Rng(42);
    let opts = Options::default();
    for hand in syngrasp::hands::BUILTIN_NAMES {
        for kinds in
            [&["hard_finger"][..], &["soft_finger", "hard_finger"][..], &["complete", "hard_finger", "soft_finger"][..]]
        {
            let scene = random_scene(hand, &mut rng, kinds);
            let g = Grasp::from_scene(&scene).unwrap();
            let m = maps::quasistatic_maps(&g, &opts).unwrap();
            let dzr: Vec<f64> = (0..g.nz()).map(|_| rng.range(-1.0, 1.0)).collect();
            let s = maps::quasistatic(&g, &m, &dzr);
            let dzr = syngrasp::math::Vector::from_vec(dzr);
            let scale = 1.0 + s.dlambda.amax() + s.dtau.amax() + s.du.amax();
            let res = [
                ("-G dlambda = w", (&g.g * &s.dlambda).amax()),
                ("J' dlambda - dtau", (g.j.transpose() * &s.dlambda - &s.dtau).amax()),
                ("S' dtau - dsigma", (g.s.transpose() * &s.dtau - &s.dsigma).amax()),
                (
                    "dlambda + Kc G' du - Kc J dq",
                    (&s.dlambda + &g.kc * g.g.transpose() * &s.du - &g.kc * &g.j * &s.dq).amax(),
                ),
                ("Kq dq + dtau - Kq S dz", (&g.kq * &s.dq + &s.dtau - &g.kq * &g.s * &s.dz).amax()),
                ("dsigma + Kz dz - Kz dzr", (&s.dsigma + &g.kz * &s.dz - &g.kz * &dzr).amax()),
            ];
            for (row, r) in res {
                assert!(r <= 1e-8 * scale, "{hand} {kinds:?}: row {row} residual {r:e}");
            }
        }
    }
}

#[test]
fn grasp_stiffness_is_symmetric_positive_semidefinite() {
    let mut rng = Rng(7);
    for hand in syngrasp::hands::BUILTIN_NAMES {
        for kinds in [&["hard_finger"][..], &["soft_finger"][..], &["complete", "hard_finger"][..]] {
            let g = Grasp::from_scene(&random_scene(hand, &mut rng, kinds)).unwrap();
            let k = stiffness::grasp_stiffness(&g, &Options::default()).unwrap();
            assert!(syngrasp::math::asymmetry(&k) <= 1e-12 * k.amax());
            let (vals, _) = syngrasp::math::symmetric_eigen(&k).unwrap();
            assert!(vals[0] >= -1e-9 * vals[5], "{hand}: eigenvalues {vals:?}");
        }
    }
}

/// Moving the wrist moves everything rigidly: the indices do not change.
#[test]
fn quality_indices_are_invariant_under_a_change_of_wrist_pose() {
    let mut rng = Rng(99);
    let opts = Options::default();
    for hand in syngrasp::hands::BUILTIN_NAMES {
        let scene = random_scene(hand, &mut rng, &["hard_finger"]);
        let g0 = Grasp::from_scene(&scene).unwrap();
        let q0 = quality::quality_indices(&g0.g, &g0.j, &opts);
        let axis = Vec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0)).normalize();
        let r = syngrasp::math::axis_angle(&axis, rng.range(0.2, 3.0));
        let t = Vec3::new(rng.range(-100.0, 100.0), rng.range(-100.0, 100.0), rng.range(-100.0, 100.0));
        let mut moved = scene.clone();
        moved.pose = syngrasp::math::homogeneous(&r, &t);
        let g1 = Grasp::from_scene(&moved).unwrap();
        let q1 = quality::quality_indices(&g1.g, &g1.j, &opts);
        for idx in quality::QualityIndex::ALL {
            match (q0.get(idx), q1.get(idx)) {
                (Some(a), Some(b)) => {
                    assert!((a - b).abs() <= 1e-8 * a.abs().max(1e-12), "{hand} {}: {a} vs {b} ({q0:?})", idx.name())
                }
                (None, None) => {}
                (a, b) => panic!("{hand} {}: {a:?} vs {b:?}", idx.name()),
            }
        }
        // And the stiffness transforms as a tensor: K1 = Ad' K0 Ad with the rotation R.
        let k0 = stiffness::grasp_stiffness(&g0, &opts).unwrap();
        let k1 = stiffness::grasp_stiffness(&g1, &opts).unwrap();
        let mut rr = Mat::zeros(6, 6);
        rr.view_mut((0, 0), (3, 3)).copy_from(&r);
        rr.view_mut((3, 3), (3, 3)).copy_from(&r);
        let k0w = &rr * k0 * rr.transpose();
        assert!((k0w - &k1).amax() <= 1e-8 * k1.amax(), "{hand}: K does not rotate with the wrist");
    }
}

#[test]
fn grasp_matrix_balances_forces_in_the_null_space() {
    let mut rng = Rng(3);
    for hand in syngrasp::hands::BUILTIN_NAMES {
        let g = Grasp::from_scene(&random_scene(hand, &mut rng, &["hard_finger", "soft_finger"])).unwrap();
        let n = syngrasp::math::null_space_default_tol(&g.g).unwrap();
        assert_eq!(n.ncols(), g.nl() - 6, "{hand}: dim N(G)");
        assert!((&g.g * &n).amax() <= 1e-10 * g.g.amax());
    }
}
