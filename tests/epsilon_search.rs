//! The support-function epsilon search against the full convex hull: force closure and
//! the L1 epsilon of linearised cones (the hull's smallest facet offset), the L-infinity
//! epsilon (the hull of the whole Minkowski sum where it is affordable), the exact-cone
//! epsilon (inside the hull-based bracket, the limit of inscribed polygons), and its
//! invariances.
// Native only: hundreds of 6-D hulls are too slow for the wasm runner.
#![cfg(not(target_arch = "wasm32"))]

use syngrasp::analysis::epsilon_search::*;
use syngrasp::analysis::wrench_space::{
    primitive_wrenches, wrench_quality, EpsilonMethod, WrenchContact, WrenchOptions,
};
use syngrasp::geometry::hull::ConvexHull;
use syngrasp::math::{Mat3, Vec3};
use syngrasp::rng::SplitMix64;

const HULL_TOL: f64 = 1e-10;
const FC_TOL: f64 = 1e-9;

/// The hull-based reference: `(force_closure, epsilon, affine_dim)` as the wrench-space
/// quality decides them (origin interior by more than `FC_TOL * scale`).
fn hull_l1(points: &[Wrench]) -> (bool, f64, usize) {
    let pts: Vec<Vec<f64>> = points.iter().map(|x| x.to_vec()).collect();
    let hull = ConvexHull::new(&pts, 6, HULL_TOL, 1).unwrap();
    let Some(depth) = hull.origin_depth() else { return (false, 0.0, hull.affine_dim) };
    let scale = points.iter().flat_map(|p| p.iter()).fold(0.0f64, |a, b| a.max(b.abs()));
    let fc = depth > FC_TOL * scale;
    (fc, if fc { depth } else { 0.0 }, 6)
}

/// Every sum of one point (0 or an edge wrench) per contact.
fn minkowski_points(w: &[Wrench], k: usize) -> Vec<Wrench> {
    let mut pts = vec![[0.0; 6]];
    for group in w.chunks(k) {
        let mut next = Vec::with_capacity(pts.len() * (k + 1));
        for p in &pts {
            next.push(*p);
            for e in group {
                next.push(std::array::from_fn(|i| p[i] + e[i]));
            }
        }
        pts = next;
    }
    pts
}

struct Case {
    contacts: Vec<WrenchContact>,
    mu: f64,
    label: &'static str,
}

fn unit(rng: &mut SplitMix64) -> Vec3 {
    Vec3::new(rng.gaussian(), rng.gaussian(), rng.gaussian()).normalize()
}

/// Seeded random grasps about the origin: 1..10 contacts near a sphere of radius ~1 with
/// inward normals tilted at random; every few cases a degenerate one (coplanar contacts,
/// duplicates, a single contact, zero friction, antipodal pairs).
fn random_cases(seed: u64, count: usize) -> Vec<Case> {
    let mut rng = SplitMix64::new(seed);
    (0..count)
        .map(|case| {
            let nc = 1 + case % 10;
            let kind = case % 13;
            let planar = kind == 3 || kind == 9;
            let mut contacts: Vec<WrenchContact> = (0..nc)
                .map(|_| {
                    let mut p = unit(&mut rng);
                    if planar {
                        p.z = 0.0;
                        p = p.normalize();
                    }
                    let p = p * (0.5 + rng.next_f64());
                    let tilt = unit(&mut rng) * (0.6 * rng.next_f64());
                    let mut n = -p.normalize() + tilt;
                    if planar && kind == 9 {
                        n.z = 0.0;
                    }
                    WrenchContact { point: p, normal: n.normalize() }
                })
                .collect();
            let mut label = if planar { "coplanar" } else { "random" };
            if kind == 5 && nc >= 2 {
                contacts[1] = contacts[0];
                label = "duplicate";
            }
            if kind == 7 && nc >= 2 {
                contacts[1] = WrenchContact { point: -contacts[0].point, normal: -contacts[0].normal };
                label = "antipodal pair";
            }
            let mu = if kind == 11 {
                label = "frictionless";
                0.0
            } else {
                0.05 + 1.2 * rng.next_f64()
            };
            if nc == 1 {
                label = "single contact";
            }
            Case { contacts, mu, label }
        })
        .collect()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

#[test]
fn l1_epsilon_agrees_with_the_hull_on_random_grasps() {
    let opts = EpsilonOptions::default();
    let (mut fc_count, mut not_count, mut max_rel) = (0, 0, 0.0f64);
    for (i, c) in random_cases(11, 400).iter().enumerate() {
        for k in [4, 8] {
            let w = primitive_wrenches(&c.contacts, &Vec3::zeros(), c.mu, k, 1.0, 1.0);
            let (fc, eps, dim) = hull_l1(&w);
            let r = epsilon_l1(&w, &opts).unwrap();
            let what = format!("case {i} ({}, {} contacts, mu {:.3}, k {k})", c.label, c.contacts.len(), c.mu);
            assert_eq!(r.force_closure, fc, "{what}: force closure {} vs hull {fc} ({r:?})", r.force_closure);
            assert!(r.converged, "{what}");
            if w.len() > 6 {
                assert_eq!(r.affine_dim, dim, "{what}");
            }
            if fc {
                fc_count += 1;
                let d = rel(r.epsilon, eps);
                max_rel = max_rel.max(d);
                assert!(d <= 1e-9, "{what}: epsilon {} vs hull {eps}", r.epsilon);
                assert!(r.lower <= r.epsilon && r.epsilon <= r.upper);
                // The certificate direction: h(direction) is the value.
                let h = w.iter().map(|x| x.iter().zip(&r.direction).map(|(a, b)| a * b).sum::<f64>());
                assert!(rel(h.fold(f64::MIN, f64::max), eps) <= 1e-9, "{what}");
                // Fewer than all facets were needed.
                assert!(r.vertices <= w.len());
            } else {
                not_count += 1;
                assert_eq!(r.epsilon, 0.0);
                // The separating direction: no wrench has a positive component along it
                // beyond the tolerance.
                let h = w.iter().map(|x| x.iter().zip(&r.direction).map(|(a, b)| a * b).sum::<f64>());
                assert!(h.fold(f64::MIN, f64::max) <= 1e-9 * r.scale + 1e-15, "{what}");
            }
        }
    }
    eprintln!("L1: {fc_count} force-closure and {not_count} other grasps, max relative difference {max_rel:.2e}");
    assert!(fc_count >= 200 && not_count >= 100, "{fc_count} / {not_count}");
}

#[test]
fn the_planner_entry_point_agrees() {
    // The wrench-space quality's own L1 epsilon (contacts, torque scale 1).
    let opts = EpsilonOptions::default();
    for c in random_cases(5, 60) {
        let (fc, eps, _) = syngrasp::analysis::wrench_space::epsilon_l1(
            &c.contacts,
            &Vec3::zeros(),
            c.mu,
            Some(1.0),
            &WrenchOptions::default(),
        )
        .unwrap();
        let w = primitive_wrenches(&c.contacts, &Vec3::zeros(), c.mu, 8, 1.0, 1.0);
        let r = epsilon_l1(&w, &opts).unwrap();
        assert_eq!(r.force_closure, fc);
        assert!(rel(r.epsilon, eps) <= 1e-9 || (eps == 0.0 && r.epsilon == 0.0));
    }
}

#[test]
fn linf_epsilon_agrees_with_the_minkowski_hull() {
    let opts = EpsilonOptions::default();
    let (mut fc_count, mut max_rel) = (0, 0.0f64);
    for (i, c) in random_cases(23, 300).iter().enumerate() {
        let nc = c.contacts.len();
        // Sums the hull can afford: (k + 1)^nc <= ~3000 points.
        let k = match nc {
            1 | 2 => 8,
            3 => 6,
            4 => 4,
            _ => continue,
        };
        let w = primitive_wrenches(&c.contacts, &Vec3::zeros(), c.mu, k, 1.0, 1.0);
        let (fc1, eps1, _) = hull_l1(&w);
        let r = epsilon_linf(&w, k, &opts).unwrap();
        let what = format!("case {i} ({}, {nc} contacts, mu {:.3}, k {k})", c.label, c.mu);
        assert_eq!(r.force_closure, fc1, "{what}: L-infinity and L1 decide force closure alike");
        if !fc1 {
            continue;
        }
        fc_count += 1;
        let sum = minkowski_points(&w, k);
        let pts: Vec<Vec<f64>> = sum.iter().map(|x| x.to_vec()).collect();
        let hull = ConvexHull::new(&pts, 6, HULL_TOL, 1).unwrap();
        let einf = hull.origin_depth().unwrap();
        let d = rel(r.epsilon, einf);
        max_rel = max_rel.max(d);
        assert!(d <= 1e-9, "{what}: {} vs Minkowski hull {einf}", r.epsilon);
        // W1 inside Winf inside nc W1.
        assert!(eps1 <= r.epsilon * (1.0 + 1e-12) && r.epsilon <= nc as f64 * eps1 * (1.0 + 1e-12), "{what}");
    }
    eprintln!("L-infinity: {fc_count} force-closure grasps, max relative difference {max_rel:.2e}");
    assert!(fc_count >= 20, "{fc_count}");
}

#[test]
fn linf_epsilon_lies_in_the_support_bracket_of_bigger_sums() {
    // 5..10 contacts with 8 edges: the full sum (9^nc points) is out of reach; the value
    // lies in today's bracket [eps1, sampled support minimum].
    let opts = EpsilonOptions::default();
    let wo =
        WrenchOptions { exact_cones: false, linf_max_points: 0, method: EpsilonMethod::Hull, ..Default::default() };
    let mut checked = 0;
    for c in random_cases(31, 100).iter().filter(|c| c.contacts.len() >= 5) {
        let q = wrench_quality(&c.contacts, &Vec3::zeros(), c.mu, Some(1.0), &wo).unwrap();
        let w = primitive_wrenches(&c.contacts, &Vec3::zeros(), c.mu, 8, 1.0, 1.0);
        let r = epsilon_linf(&w, 8, &opts).unwrap();
        assert_eq!(r.force_closure, q.force_closure);
        if q.force_closure {
            checked += 1;
            let b = &q.epsilon_linf;
            assert!(b.lower <= r.epsilon * (1.0 + 1e-12) && r.epsilon <= b.upper * (1.0 + 1e-12), "{r:?} vs {b:?}");
        }
    }
    assert!(checked >= 10, "{checked}");
}

fn cones_of(c: &Case) -> Vec<ConeWrench> {
    let pn: Vec<(Vec3, Vec3)> = c.contacts.iter().map(|x| (x.point, x.normal)).collect();
    cone_wrenches(&pn, &Vec3::zeros(), c.mu, 1.0).unwrap()
}

#[test]
fn exact_cone_epsilon_is_certified_and_inside_the_bracket() {
    let opts = EpsilonOptions::default();
    let wo =
        WrenchOptions { linf_max_points: 0, support_samples: 200, method: EpsilonMethod::Hull, ..Default::default() };
    let (mut fc_count, mut max_gap) = (0, 0.0f64);
    for (i, c) in random_cases(47, 150).iter().enumerate() {
        let q = wrench_quality(&c.contacts, &Vec3::zeros(), c.mu, Some(1.0), &wo).unwrap();
        let b = q.exact_cones.unwrap();
        let r = epsilon_l1_exact_cones(&cones_of(c), &opts).unwrap();
        let what = format!("case {i} ({}, {} contacts, mu {:.3})", c.label, c.contacts.len(), c.mu);
        assert!(r.converged, "{what}");
        // Inscribed 16-gons inside the exact cones: their force closure implies it.
        if b.lower > 0.0 {
            assert!(r.force_closure, "{what}");
        }
        if !r.force_closure {
            assert!(b.lower == 0.0, "{what}");
            continue;
        }
        fc_count += 1;
        let gap = (r.upper - r.lower) / r.upper;
        max_gap = max_gap.max(gap);
        assert!(gap <= opts.exact_cone_rtol, "{what}: {r:?}");
        assert!(r.lower <= r.epsilon && r.epsilon <= r.upper);
        assert!(b.lower <= r.upper * (1.0 + 1e-9) && r.lower <= b.upper * (1.0 + 1e-9), "{what}: {r:?} vs {b:?}");
    }
    eprintln!("exact cones: {fc_count} force-closure grasps, largest certified relative gap {max_gap:.2e}");
    assert!(fc_count >= 60, "{fc_count}");
}

#[test]
fn inscribed_polygons_converge_to_the_exact_cones() {
    // The linearised epsilon of inscribed k-gons is below the exact value and the
    // circumscribed k-gons' above; both close in as k grows, like 1 - cos(pi / k).
    let opts = EpsilonOptions { exact_cone_rtol: 1e-9, ..Default::default() };
    let mut checked = 0;
    for c in random_cases(3, 40).iter().filter(|c| c.contacts.len() >= 3 && c.mu > 0.0) {
        let exact = epsilon_l1_exact_cones(&cones_of(c), &opts).unwrap();
        if !exact.force_closure {
            continue;
        }
        checked += 1;
        let mut last_err = f64::INFINITY;
        let mut err16 = f64::NAN;
        for k in [8, 16, 32, 64, 128] {
            let inner = primitive_wrenches(&c.contacts, &Vec3::zeros(), c.mu, k, 1.0, 1.0);
            let outer = primitive_wrenches(
                &c.contacts,
                &Vec3::zeros(),
                c.mu,
                k,
                1.0,
                1.0 / (std::f64::consts::PI / k as f64).cos(),
            );
            let lo = epsilon_l1(&inner, &opts).unwrap().epsilon;
            let hi = epsilon_l1(&outer, &opts).unwrap().epsilon;
            assert!(lo <= exact.upper * (1.0 + 1e-9) && exact.lower <= hi * (1.0 + 1e-9), "k {k}: {lo} {exact:?} {hi}");
            let err = (exact.epsilon - lo) / exact.epsilon;
            assert!(err <= last_err + 1e-9, "k {k}: the error grew ({err} after {last_err})");
            if k == 16 {
                err16 = err;
            }
            last_err = err;
        }
        // Second order in the polygon's half angle: eight times k, ~1/64 of the error
        // (at least an eighth: where the touching points fall between the vertices varies).
        assert!(last_err <= err16 / 8.0 && last_err < 0.05, "k 16: {err16}, k 128: {last_err}");
    }
    assert!(checked >= 5, "{checked}");
}

fn rotation(rng: &mut SplitMix64) -> Mat3 {
    let axis = unit(rng);
    let angle = 6.0 * rng.next_f64();
    *nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(axis), angle).matrix()
}

#[test]
fn invariant_under_rotation_and_scaling() {
    // Rotating the world (points, normals, centre) rotates forces and torques alike: the
    // wrench set turns by diag(R, R), an isometry, so every epsilon is unchanged. Scaling
    // the grasp by s with the torque scale s leaves it unchanged too; scaling the
    // wrenches by s scales it by s.
    let opts = EpsilonOptions::default();
    let mut rng = SplitMix64::new(99);
    let mut checked = 0;
    for c in random_cases(77, 60) {
        let rot = rotation(&mut rng);
        let center = Vec3::new(0.3, -0.2, 0.5);
        let s = 0.01 + 10.0 * rng.next_f64();
        let moved: Vec<WrenchContact> = c
            .contacts
            .iter()
            .map(|x| WrenchContact { point: rot * (x.point * s) + center, normal: rot * x.normal })
            .collect();
        let w0 = primitive_wrenches(&c.contacts, &Vec3::zeros(), c.mu, 8, 1.0, 1.0);
        // The polygons' tangent bases follow the world axes, so the rotated polygons are
        // the turned wrenches, not those of the turned contacts.
        let turn = |w: &Wrench| -> Wrench {
            let f = rot * Vec3::new(w[0], w[1], w[2]);
            let t = rot * Vec3::new(w[3], w[4], w[5]);
            [f.x, f.y, f.z, t.x, t.y, t.z]
        };
        let scaled: Vec<WrenchContact> =
            c.contacts.iter().map(|x| WrenchContact { point: x.point * s + center, normal: x.normal }).collect();
        let w1: Vec<Wrench> = primitive_wrenches(&scaled, &center, c.mu, 8, s, 1.0).iter().map(turn).collect();
        let a = epsilon_l1(&w0, &opts).unwrap();
        let b = epsilon_l1(&w1, &opts).unwrap();
        assert_eq!(a.force_closure, b.force_closure, "{} {} {a:?} {b:?}", c.label, c.mu);
        let ws: Vec<Wrench> = w0.iter().map(|x| x.map(|v| v * 3.5)).collect();
        let sc = epsilon_l1(&ws, &opts).unwrap();
        assert_eq!(a.force_closure, sc.force_closure);
        let pn0: Vec<(Vec3, Vec3)> = c.contacts.iter().map(|x| (x.point, x.normal)).collect();
        let pn1: Vec<(Vec3, Vec3)> = moved.iter().map(|x| (x.point, x.normal)).collect();
        let e0 = epsilon_l1_exact_cones(&cone_wrenches(&pn0, &Vec3::zeros(), c.mu, 1.0).unwrap(), &opts).unwrap();
        let e1 = epsilon_l1_exact_cones(&cone_wrenches(&pn1, &center, c.mu, s).unwrap(), &opts).unwrap();
        assert_eq!(e0.force_closure, e1.force_closure);
        if a.force_closure {
            checked += 1;
            assert!(rel(a.epsilon, b.epsilon) <= 1e-9, "{} vs {}", a.epsilon, b.epsilon);
            assert!(rel(sc.epsilon, 3.5 * a.epsilon) <= 1e-12);
            let li0 = epsilon_linf(&w0, 8, &opts).unwrap();
            let li1 = epsilon_linf(&w1, 8, &opts).unwrap();
            assert!(rel(li0.epsilon, li1.epsilon) <= 1e-9, "{} vs {}", li0.epsilon, li1.epsilon);
        }
        if e0.force_closure {
            // Both certified to 1e-6: the brackets overlap.
            assert!(e0.lower <= e1.upper * (1.0 + 1e-12) && e1.lower <= e0.upper * (1.0 + 1e-12), "{e0:?} {e1:?}");
        }
    }
    assert!(checked >= 20, "{checked}");
}

#[test]
fn closed_forms_on_the_unit_sphere() {
    // Six contacts on the axes, inward normals, k = 4 or 8 (see tests/wrench_space.rs):
    // eps1 = mu / sqrt(3) (squares), mu sqrt(2/3) (octagons and exact circles).
    let axes = [Vec3::x(), -Vec3::x(), Vec3::y(), -Vec3::y(), Vec3::z(), -Vec3::z()];
    let cs: Vec<WrenchContact> = axes.iter().map(|p| WrenchContact { point: *p, normal: -p }).collect();
    let opts = EpsilonOptions::default();
    for mu in [0.1, 0.3] {
        let w4 = primitive_wrenches(&cs, &Vec3::zeros(), mu, 4, 1.0, 1.0);
        assert!(rel(epsilon_l1(&w4, &opts).unwrap().epsilon, mu / 3f64.sqrt()) < 1e-12);
        let w8 = primitive_wrenches(&cs, &Vec3::zeros(), mu, 8, 1.0, 1.0);
        assert!(rel(epsilon_l1(&w8, &opts).unwrap().epsilon, mu * (2.0f64 / 3.0).sqrt()) < 1e-12);
        let pn: Vec<(Vec3, Vec3)> = cs.iter().map(|x| (x.point, x.normal)).collect();
        let e = epsilon_l1_exact_cones(&cone_wrenches(&pn, &Vec3::zeros(), mu, 1.0).unwrap(), &opts).unwrap();
        assert!(rel(e.epsilon, mu * (2.0f64 / 3.0).sqrt()) < 1e-6, "{e:?}");
    }
    // Three contacts on the equator, L-infinity with octagons: 3 mu / sqrt(5).
    let s = 3f64.sqrt() / 2.0;
    let eq = [Vec3::new(1.0, 0.0, 0.0), Vec3::new(-0.5, s, 0.0), Vec3::new(-0.5, -s, 0.0)];
    let cs: Vec<WrenchContact> = eq.iter().map(|p| WrenchContact { point: *p, normal: -p }).collect();
    for mu in [0.2, 0.5] {
        let w = primitive_wrenches(&cs, &Vec3::zeros(), mu, 8, 1.0, 1.0);
        assert!(rel(epsilon_linf(&w, 8, &opts).unwrap().epsilon, 3.0 * mu / 5f64.sqrt()) < 1e-12);
    }
}

#[test]
fn degenerate_and_bad_input() {
    let opts = EpsilonOptions::default();
    // No wrenches, one, a flat set: not force closure, with the span's dimension.
    assert!(!epsilon_l1(&[], &opts).unwrap().force_closure);
    let one = epsilon_l1(&[[1.0, 0.0, 0.0, 0.0, 0.0, 0.0]], &opts).unwrap();
    assert!(!one.force_closure && one.affine_dim == 0);
    let flat: Vec<Wrench> = (0..20).map(|i| [(i as f64).cos(), (i as f64).sin(), 0.3, 0.0, 0.0, 0.0]).collect();
    let r = epsilon_l1(&flat, &opts).unwrap();
    assert!(!r.force_closure && r.affine_dim == 2 && r.epsilon == 0.0);
    // The cross-polytope: the inradius 1 / sqrt(6).
    let mut cross = vec![];
    for i in 0..6 {
        for s in [-1.0, 1.0] {
            let mut p = [0.0; 6];
            p[i] = s;
            cross.push(p);
        }
    }
    let r = epsilon_l1(&cross, &opts).unwrap();
    assert!(r.force_closure && rel(r.epsilon, 1.0 / 6f64.sqrt()) < 1e-14);
    // Shifted so the origin is on a facet, then outside.
    for (shift, fc) in [(1.0 / 6f64.sqrt(), false), (0.5, false), (0.1, true)] {
        let moved: Vec<Wrench> = cross.iter().map(|p| std::array::from_fn(|i| p[i] - shift / 6f64.sqrt())).collect();
        assert_eq!(epsilon_l1(&moved, &opts).unwrap().force_closure, fc, "shift {shift}");
    }
    // Bad input names the field.
    let mut bad = cross.clone();
    bad[3][2] = f64::NAN;
    assert_eq!(epsilon_l1(&bad, &opts).unwrap_err().path(), Some("wrenches[3]"));
    assert_eq!(epsilon_linf(&cross, 5, &opts).unwrap_err().path(), Some("per_contact"));
    let o = EpsilonOptions { exact_cone_rtol: 0.0, ..Default::default() };
    assert_eq!(epsilon_l1(&cross, &o).unwrap_err().path(), Some("exact_cone_rtol"));
    let e = cone_wrenches(&[(Vec3::x(), Vec3::zeros())], &Vec3::zeros(), 0.5, 1.0).unwrap_err();
    assert_eq!(e.path(), Some("contacts[0].normal"));
    assert_eq!(cone_wrenches(&[], &Vec3::zeros(), -1.0, 1.0).unwrap_err().path(), Some("mu"));
}
