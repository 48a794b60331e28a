//! Wrench-space quality against closed forms: force closure and the Ferrari–Canny
//! epsilon of contacts on a unit sphere (inward normals through the centre, torque
//! scale 1), the L-infinity form, the exact-cone bracket, and the convex hull itself.
//!
//! Notation: contact `i` at `c_i` with normal `n_i = -c_i`; a direction `u = (u_f, u_t)`
//! of the wrench space; `g_i = u_f + u_t x c_i`. With cone edges of unit normal
//! component, `u . w_ij = g_i . n_i + mu g_i . t_ij` (`t_ij` the unit tangent edge
//! directions), and epsilon is the minimum over unit `u` of the support function.
// Native only: it reads files, spawns processes or is too slow for the wasm runner.
#![cfg(not(target_arch = "wasm32"))]

use syngrasp::analysis::wrench_space::*;
use syngrasp::geometry::hull::{ConvexHull, HullError};
use syngrasp::math::Vec3;
use syngrasp::rng::SplitMix64;

fn on_sphere(points: &[Vec3]) -> Vec<WrenchContact> {
    points.iter().map(|p| WrenchContact { point: *p, normal: -p.normalize() }).collect()
}

fn quality(points: &[Vec3], mu: f64, opts: &WrenchOptions) -> WrenchQuality {
    wrench_quality(&on_sphere(points), &Vec3::zeros(), mu, Some(1.0), opts).unwrap()
}

fn axes() -> Vec<Vec3> {
    vec![Vec3::x(), -Vec3::x(), Vec3::y(), -Vec3::y(), Vec3::z(), -Vec3::z()]
}

fn equator() -> Vec<Vec3> {
    let s = 3f64.sqrt() / 2.0;
    vec![Vec3::new(1.0, 0.0, 0.0), Vec3::new(-0.5, s, 0.0), Vec3::new(-0.5, -s, 0.0)]
}

fn tetrahedron() -> Vec<Vec3> {
    let a = 1.0 / 3f64.sqrt();
    vec![Vec3::new(a, a, a), Vec3::new(a, -a, -a), Vec3::new(-a, a, -a), Vec3::new(-a, -a, a)]
}

#[test]
fn two_antipodal_contacts_are_not_force_closure() {
    // Every force at +-x has zero torque about the x axis: the wrenches span only 5
    // dimensions, so no ball around the origin fits, whatever mu.
    for mu in [0.2, 0.5, 1.5] {
        let q = quality(&[Vec3::x(), -Vec3::x()], mu, &WrenchOptions::default());
        assert!(!q.force_closure);
        assert_eq!(q.epsilon_l1, 0.0);
        assert_eq!(q.epsilon_linf.value, Some(0.0));
        assert_eq!(q.affine_dim, 5);
        assert_eq!(q.volume_l1, 0.0);
        assert_eq!(q.exact_cones.as_ref().unwrap().upper, 0.0);
    }
}

#[test]
fn six_contacts_on_the_axes() {
    // For the pair at +-x the two normal terms are -u_fx and +u_fx and the torque polygons
    // (c x t_ij) coincide, so each pair contributes s_x(u_t) + |u_fx| and the minimum has
    // u_f = 0: epsilon = mu * (inradius of the hull of the three torque polygons). The
    // polygons are the k-gons of the tangent circles, with vertices on the coordinate axes
    // (t1 is a coordinate axis for an axis normal):
    // - k = 4: three squares -> the octahedron conv{+-e_i}, inradius 1/sqrt(3);
    // - k = 8: squares plus the diagonals (+-1, +-1, 0)/sqrt(2): the facet through
    //   (1,1,0), (1,0,1), (0,1,1) (/sqrt 2) has distance 2 / sqrt(6) = sqrt(2/3), the
    //   nearest one; exact circles give the same: min_u max_i sqrt(1 - u_i^2) = sqrt(2/3).
    // The pure-torque hyperplane passes through six primitive wrenches (two per pair), so
    // these values hold for every mu, not only at first order.
    for mu in [0.1, 0.3] {
        let q8 = quality(&axes(), mu, &WrenchOptions { exact_cones: false, ..Default::default() });
        assert!(q8.force_closure);
        assert!((q8.epsilon_l1 - mu * (2.0f64 / 3.0).sqrt()).abs() < 1e-6, "k=8, mu {mu}: {}", q8.epsilon_l1);
        let q4 = quality(&axes(), mu, &WrenchOptions { cone_edges: 4, ..Default::default() });
        assert!((q4.epsilon_l1 - mu / 3f64.sqrt()).abs() < 1e-6, "k=4, mu {mu}: {}", q4.epsilon_l1);
        let ex = q4.exact_cones.unwrap();
        assert!((ex.lower - mu * (2.0f64 / 3.0).sqrt()).abs() < 1e-6);
        assert!((ex.upper - mu * (2.0f64 / 3.0).sqrt()).abs() < 1e-6);
        // The square cones lose 29% of epsilon to linearisation: visible in the bracket.
        assert!(q4.epsilon_l1 < 0.75 * ex.lower);
        assert_eq!(q8.torque_scale, 1.0);
        assert_eq!(q8.torque_scale_source, TorqueScaleSource::ObjectRadius);
        // 6^9 Minkowski points: the search on the sum's support function gives the exact
        // value; the hull method brackets it, eps1 <= eps_inf <= nc eps1.
        let exact = q8.epsilon_linf.value.unwrap();
        assert_eq!(q8.epsilon_linf.method, LinfMethod::SupportSearch);
        let hull = WrenchOptions { exact_cones: false, method: EpsilonMethod::Hull, ..Default::default() };
        let qh = quality(&axes(), mu, &hull);
        let li = &qh.epsilon_linf;
        assert_eq!(li.method, LinfMethod::SupportBounds);
        assert!(li.lower <= exact * (1.0 + 1e-12) && exact <= li.upper * (1.0 + 1e-12), "{exact} in {li:?}");
        assert!(li.lower >= q8.epsilon_l1 - 1e-12 && li.upper <= 6.0 * q8.epsilon_l1 + 1e-12 && li.lower <= li.upper);
        // The pure torque about z: the four x and y contacts give mu each, so
        // eps_inf <= 4 mu.
        assert!(li.upper <= 4.0 * mu + 1e-9);
        assert!(q8.volume_l1 > 0.0);
    }
    // Frictionless: the six forces span only the force space.
    let q = quality(&axes(), 0.0, &WrenchOptions::default());
    assert!(!q.force_closure && q.affine_dim == 3);
}

#[test]
fn three_contacts_on_the_equator_are_force_closure() {
    // Hard-finger contacts cannot resist a torque about their own normal, but three
    // non-collinear contacts cover each other's: force closure for every mu > 0.
    //
    // L-infinity (sum over contacts of max(0, max_j u.w_ij)), k = 8: the tangent basis of an
    // equatorial normal starts at t1 = e_z, so every cone octagon has the vertices +-e_z.
    // Take u_f = s e_z and u_t = b in the equator plane: g_i = (s + beta_i) e_z with
    // beta_i = (b x c_i)_z, and contact i contributes mu |s + beta_i|. With b = B e_y:
    // beta = (-B, B/2, B/2); at s = -B/2 the sum is mu 3B/2 with s^2 + B^2 = 1, i.e.
    // B = 2/sqrt(5): epsilon_inf = 3 mu / sqrt(5) (the Minkowski hull confirms that this
    // direction is the minimum, for every mu).
    for mu in [0.2, 0.5] {
        let q = quality(&equator(), mu, &WrenchOptions { exact_cones: false, ..Default::default() });
        assert!(q.force_closure, "mu {mu}");
        assert_eq!(q.epsilon_linf.method, LinfMethod::MinkowskiHull);
        let einf = q.epsilon_linf.value.unwrap();
        assert!((einf - 3.0 * mu / 5f64.sqrt()).abs() < 1e-6, "mu {mu}: {einf}");
        assert!(q.epsilon_l1 <= einf && einf <= 3.0 * q.epsilon_l1);
    }
    // The bounds used for bigger sums contain the exact value.
    let b = quality(
        &equator(),
        0.5,
        &WrenchOptions { linf_max_points: 0, exact_cones: false, method: EpsilonMethod::Hull, ..Default::default() },
    );
    let searched =
        quality(&equator(), 0.5, &WrenchOptions { linf_max_points: 0, exact_cones: false, ..Default::default() });
    assert!((searched.epsilon_linf.value.unwrap() - 1.5 / 5f64.sqrt()).abs() < 1e-9);
    let einf = 1.5 / 5f64.sqrt();
    assert!(b.epsilon_linf.lower <= einf + 1e-12 && b.epsilon_linf.upper >= einf - 1e-9);
    assert!(b.epsilon_linf.upper <= einf * 1.01, "the sampled support function comes close");
    // L1 with exact cones, first order in mu: the in-plane force u_f = mu v equalises the
    // three contacts (sum of the n_i = 0), leaving mu mean_i sqrt((s + beta_i)^2 + b_z^2),
    // minimised as above: epsilon_1 = mu / sqrt(5) + O(mu^2).
    let mu = 1e-4;
    let ex = quality(&equator(), mu, &WrenchOptions::default()).exact_cones.unwrap();
    let target = mu / 5f64.sqrt();
    assert!(ex.lower <= target * (1.0 + 1e-3) && ex.upper >= target * (1.0 - 1e-3), "{ex:?}");
    assert!((ex.upper - target).abs() < 2e-3 * target);
    // Frictionless: not force closure.
    assert!(!quality(&equator(), 0.0, &WrenchOptions::default()).force_closure);
}

#[test]
fn four_contacts_at_a_regular_tetrahedron() {
    // Frictionless the four normals pass through the centre: forces only, not closure.
    let q = quality(&tetrahedron(), 0.0, &WrenchOptions::default());
    assert!(!q.force_closure && q.affine_dim == 3);
    // With friction: force closure. First order in mu the forces equalise the normal terms
    // (sum of n_i = 0, the kernel of [n_1 .. n_4] is (1,1,1,1)), leaving
    // epsilon / mu = min_|b|=1 mean_i |b x c_i| = mean_i sqrt(1 - (b.c_i)^2), smallest at
    // b = c_1: (0 + 3 sqrt(8/9)) / 4 = sqrt(2)/2 (exact cones).
    let q = quality(&tetrahedron(), 0.3, &WrenchOptions::default());
    assert!(q.force_closure && q.epsilon_l1 > 0.0);
    let mu = 1e-4;
    let ex = quality(&tetrahedron(), mu, &WrenchOptions::default()).exact_cones.unwrap();
    let target = mu * 2f64.sqrt() / 2.0;
    assert!(ex.lower <= target * (1.0 + 1e-3) && ex.upper >= target * (1.0 - 1e-3), "{ex:?}");
    assert!((ex.upper - target).abs() < 1e-3 * target);
    // The inscribed 16-gon loses at most 1 - cos(pi/16) of it.
    assert!(ex.lower >= target * (std::f64::consts::PI / 16.0).cos() - 1e-12);
}

#[test]
fn torque_scale_is_explicit_and_consistent() {
    // Scaling the object and the contacts by R with rho = R leaves epsilon unchanged.
    let r = 40.0;
    let big: Vec<WrenchContact> =
        on_sphere(&equator()).into_iter().map(|c| WrenchContact { point: c.point * r, ..c }).collect();
    let o = WrenchOptions { exact_cones: false, linf_max_points: 0, support_samples: 100, ..Default::default() };
    let a = wrench_quality(&big, &Vec3::zeros(), 0.4, Some(r), &o).unwrap();
    let b = quality(&equator(), 0.4, &o);
    assert!((a.epsilon_l1 - b.epsilon_l1).abs() < 1e-9);
    assert_eq!(a.torque_scale, r);
    // Without an object radius: the largest contact distance.
    let c = wrench_quality(&big, &Vec3::zeros(), 0.4, None, &o).unwrap();
    assert_eq!(c.torque_scale_source, TorqueScaleSource::MaxContactDistance);
    assert!((c.torque_scale - r).abs() < 1e-12);
    // An explicit scale wins and changes the number (torques weigh more with a smaller rho).
    let d = wrench_quality(&big, &Vec3::zeros(), 0.4, Some(r), &WrenchOptions { torque_scale: Some(1.0), ..o.clone() })
        .unwrap();
    assert_eq!(d.torque_scale_source, TorqueScaleSource::Option);
    assert!((d.epsilon_l1 - a.epsilon_l1).abs() > 1e-3);
    // The epsilon does not depend on where the contacts sit in the world.
    let shift = Vec3::new(100.0, -50.0, 7.0);
    let moved: Vec<WrenchContact> = big.iter().map(|c| WrenchContact { point: c.point + shift, ..*c }).collect();
    let e = wrench_quality(&moved, &shift, 0.4, Some(r), &o).unwrap();
    assert!((e.epsilon_l1 - a.epsilon_l1).abs() < 1e-9);
}

#[test]
fn bad_input_names_the_field() {
    let mut cs = on_sphere(&equator());
    cs[1].normal = Vec3::zeros();
    let e = wrench_quality(&cs, &Vec3::zeros(), 0.5, None, &WrenchOptions::default()).unwrap_err();
    assert_eq!(e.path(), Some("contacts[1].normal"));
    let e = wrench_quality(&on_sphere(&equator()), &Vec3::zeros(), -0.1, None, &WrenchOptions::default()).unwrap_err();
    assert_eq!(e.path(), Some("mu"));
    let e = wrench_quality(
        &on_sphere(&equator()),
        &Vec3::zeros(),
        0.5,
        None,
        &WrenchOptions { cone_edges: 2, ..Default::default() },
    )
    .unwrap_err();
    assert_eq!(e.path(), Some("cone_edges"));
    let e = ConvexHull::new(&[vec![0.0, 1.0], vec![1.0]], 2, 1e-10, 1).unwrap_err();
    assert_eq!(e, HullError::PointLength { point: 1, expected: 2, got: 1 });
    assert_eq!(syngrasp::Error::from(e).path(), Some("points[1]"));
}

#[test]
fn convex_hull_volumes_and_facets() {
    // A simplex with known volume |det| / 6!.
    let v: Vec<Vec<f64>> = vec![
        vec![0.0; 6],
        vec![2.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        vec![0.5, 3.0, 0.0, 0.0, 0.0, 0.0],
        vec![0.1, 0.2, 1.0, 0.0, 0.0, 0.0],
        vec![0.0, 0.0, 0.3, 1.5, 0.0, 0.0],
        vec![0.0, 0.1, 0.0, 0.0, 2.0, 0.0],
        vec![0.2, 0.0, 0.0, 0.4, 0.0, 0.5],
    ];
    let h = ConvexHull::new(&v, 6, 1e-10, 1).unwrap();
    assert_eq!(h.facets.len(), 7);
    assert!((h.volume() - 2.0 * 3.0 * 1.0 * 1.5 * 2.0 * 0.5 / 720.0).abs() < 1e-14);
    // The 6-cube (64 vertices, every facet a 5-cube with 32 coplanar vertices) plus
    // interior and boundary points: unit volume, inradius 1/2 about the centre.
    let mut pts: Vec<Vec<f64>> =
        (0..64usize).map(|m| (0..6).map(|b| if m >> b & 1 == 1 { 0.5 } else { -0.5 }).collect()).collect();
    pts.push(vec![0.0; 6]);
    pts.push(vec![0.5, 0.0, 0.0, 0.1, 0.2, -0.3]);
    pts.push(vec![0.1, -0.2, 0.3, 0.0, 0.0, 0.0]);
    let h = ConvexHull::new(&pts, 6, 1e-10, 1).unwrap();
    assert!((h.volume() - 1.0).abs() < 1e-9);
    assert!((h.origin_depth().unwrap() - 0.5).abs() < 1e-12);
    for f in &h.facets {
        for p in &pts {
            let above: f64 = f.normal.iter().zip(p).map(|(a, b)| a * b).sum::<f64>() - f.offset;
            assert!(above <= 1e-9);
        }
    }
}

#[test]
fn hull_epsilon_agrees_with_the_support_function_on_random_grasps() {
    // For random contact sets (2..6 contacts, some coplanar or repeated, mu in [0, 1]):
    // every primitive wrench lies beneath every facet, every facet touches the wrenches,
    // and epsilon (min facet offset) is below the support function h(u) = max_i u.w_i in
    // every direction and equal to it at the nearest facet's normal.
    let mut rng = SplitMix64::new(2024);
    let mut fc_count = 0;
    for case in 0..40 {
        let nc = 2 + case % 5;
        let planar = case % 7 == 3;
        let mut cs: Vec<WrenchContact> = (0..nc)
            .map(|_| {
                let mut p = Vec3::new(rng.gaussian(), rng.gaussian(), if planar { 0.0 } else { rng.gaussian() });
                p = p.normalize() * (0.5 + rng.next_f64());
                let tilt = Vec3::new(rng.gaussian(), rng.gaussian(), rng.gaussian()) * 0.3;
                WrenchContact { point: p, normal: (-p.normalize() + tilt).normalize() }
            })
            .collect();
        if case % 11 == 5 {
            let c0 = cs[0];
            cs.push(c0);
        }
        let mu = if case % 9 == 0 { 0.0 } else { rng.next_f64() };
        let w = primitive_wrenches(&cs, &Vec3::zeros(), mu, 8, 1.0, 1.0);
        let pts: Vec<Vec<f64>> = w.iter().map(|x| x.to_vec()).collect();
        let hull = ConvexHull::new(&pts, 6, 1e-10, 1).unwrap();
        let (fc, eps, _) = epsilon_l1(&cs, &Vec3::zeros(), mu, Some(1.0), &WrenchOptions::default()).unwrap();
        if hull.affine_dim < 6 {
            assert!(!fc && eps == 0.0, "case {case}");
            continue;
        }
        let h =
            |u: &[f64]| pts.iter().map(|p| p.iter().zip(u).map(|(a, b)| a * b).sum::<f64>()).fold(f64::MIN, f64::max);
        for f in &hull.facets {
            assert!((h(&f.normal) - f.offset).abs() < 1e-9, "case {case}: a facet that does not support the hull");
        }
        let depth = hull.origin_depth().unwrap();
        if fc {
            fc_count += 1;
            assert!((eps - depth).abs() < 1e-12);
            for _ in 0..300 {
                let mut u: Vec<f64> = (0..6).map(|_| rng.gaussian()).collect();
                let n = u.iter().map(|x| x * x).sum::<f64>().sqrt();
                u.iter_mut().for_each(|x| *x /= n);
                assert!(eps <= h(&u) + 1e-12, "case {case}: epsilon above the support function");
            }
        } else {
            assert!(depth <= 1e-9, "case {case}: not force closure but the origin is inside");
        }
    }
    assert!(fc_count >= 5, "the sample has force-closure grasps ({fc_count})");
}

/// The report's exact-cone epsilon (asked for with `Options::wrench_space_exact_cones`)
/// lies between the epsilons of the inscribed and the circumscribed linearised cones
/// (k edges on the circle of radius mu, and on mu / cos(pi / k)), within its tolerance,
/// and the key is absent unless asked for.
#[test]
fn the_reports_exact_cone_epsilon_lies_between_inscribed_and_circumscribed_cones() {
    use syngrasp::analysis::Options;
    let scene = syngrasp::bench::reference_scene().unwrap();
    let plain = syngrasp::analyze(&scene).unwrap();
    assert!(plain.wrench_space.as_ref().unwrap().epsilon_exact_cones.is_none());
    assert!(!plain.to_json().contains("epsilon_exact_cones"));
    let opts = Options { wrench_space_exact_cones: true, ..Options::default() };
    let r = syngrasp::report::analyze_with(&scene, &opts).unwrap();
    let w = r.wrench_space.as_ref().unwrap();
    let exact = w.epsilon_exact_cones.as_ref().unwrap();
    let value = exact.value.expect("the search converges on the reference scene");
    assert!(exact.lower <= value && value <= exact.upper);
    assert!(exact.upper - exact.lower <= exact.rtol * exact.upper);
    let g = &r.grasp;
    let cs = contacts_of_grasp(g).unwrap();
    let k = WrenchOptions::default().cone_edges;
    let eps = |mu: f64| epsilon_l1(&cs, &g.center, mu, None, &WrenchOptions::default()).unwrap();
    let (fc, inscribed, rho) = eps(scene.friction.mu);
    let (_, circumscribed, _) = eps(scene.friction.mu / (std::f64::consts::PI / k as f64).cos());
    assert!(fc && (rho - w.torque_scale).abs() <= 1e-12 * rho);
    assert_eq!(inscribed, w.epsilon_l1);
    assert!(inscribed < exact.lower && exact.upper < circumscribed, "{inscribed} {exact:?} {circumscribed}");
    // The rest of the report is the same.
    assert_eq!(r.wrench_space.as_ref().map(|w| w.epsilon_l1), plain.wrench_space.as_ref().map(|w| w.epsilon_l1));
}

/// The report's exactly found L-infinity epsilon (asked for with
/// `Options::wrench_space_linf_exact`) is the hull of the Minkowski sum's, where that hull
/// is affordable (the reference cases of 3 contacts: 729 points; at 4 contacts the 6,561
/// points' coplanar sums make the hull exceed its facet budget), and lies
/// in the bracket the report gives without it; the key is absent unless asked for, and
/// asking changes nothing else.
#[test]
fn the_reports_exact_linf_epsilon_is_the_minkowski_hulls_and_lies_in_its_bracket() {
    use syngrasp::analysis::Options;
    let opts = Options { wrench_space_linf_exact: true, ..Options::default() };
    let mut compared = 0;
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/reference/cases");
    let mut paths: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    paths.sort();
    for path in paths {
        let case: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        let scene = syngrasp::Scene::from_value(&case["scene"]).unwrap();
        let plain = syngrasp::analyze(&scene).unwrap();
        let Some(pw) = plain.wrench_space.as_ref() else { continue };
        if !pw.force_closure || plain.grasp.nc() != 3 {
            continue;
        }
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        assert!(pw.epsilon_linf_exact.is_none() && !plain.to_json().contains("epsilon_linf_exact"), "{name}");
        let r = syngrasp::report::analyze_with(&scene, &opts).unwrap();
        let w = r.wrench_space.as_ref().unwrap();
        let exact = w.epsilon_linf_exact.as_ref().expect("asked for");
        assert_eq!(exact.method, "SupportSearch", "{name}");
        let value = exact.value.expect("the search ends at the nearest facet");
        assert_eq!((exact.lower, exact.upper), (value, value), "{name}");
        let bracket = &pw.epsilon_linf;
        assert!(bracket.value.is_none(), "{name}: beyond two contacts the report brackets it");
        let slack = 1e-9 * bracket.upper;
        assert!(bracket.lower - slack <= value && value <= bracket.upper + slack, "{name}: {value} {bracket:?}");
        let hull_opts = WrenchOptions {
            linf_max_points: 10_000,
            exact_cones: false,
            volume: false,
            method: EpsilonMethod::Hull,
            ..WrenchOptions::default()
        };
        let reference = wrench_quality_of_grasp(&r.grasp, scene.friction.mu, &hull_opts).unwrap().epsilon_linf;
        assert_eq!(reference.method, LinfMethod::MinkowskiHull, "{name}");
        let want = reference.value.unwrap();
        assert!((value - want).abs() <= 1e-9 * want, "{name}: search {value}, Minkowski hull {want}");
        // Nothing else of the report moves.
        let mut without = r.clone();
        without.wrench_space.as_mut().unwrap().epsilon_linf_exact = None;
        assert_eq!(without.to_json(), plain.to_json(), "{name}");
        compared += 1;
    }
    assert!(compared >= 8, "force-closure reference cases of 3 contacts: {compared}");
}

/// A scene of point fingers (one zero-length DH link each, at `tips`) touching an object
/// at `center` with explicit inward `normals`.
fn point_contacts_scene(tips: &[[f64; 3]], normals: &[[f64; 3]], center: [f64; 3], mu: f64) -> syngrasp::Scene {
    let fingers: Vec<serde_json::Value> = tips
        .iter()
        .map(|p| {
            serde_json::json!({"dh": [[0, 0, 0, 0]],
                "base": [[1, 0, 0, p[0]], [0, 1, 0, p[1]], [0, 0, 1, p[2]], [0, 0, 0, 1]]})
        })
        .collect();
    let contacts: Vec<serde_json::Value> =
        (0..tips.len()).map(|f| serde_json::json!({"finger": f, "tip": true})).collect();
    syngrasp::Scene::from_value(&serde_json::json!({
        "version": 1, "hand": {"name": "points", "fingers": fingers}, "contacts": contacts,
        "object": {"center": center, "normals": normals}, "friction": {"mu": mu}}))
    .unwrap()
}

/// The relative bound a volume warning states: the number after `prefix`.
fn stated_bound(warnings: &[String], prefix: &str) -> f64 {
    warnings
        .iter()
        .find_map(|w| w.strip_prefix(prefix))
        .and_then(|w| w.split(' ').next())
        .and_then(|x| x.parse::<f64>().ok())
        .unwrap_or_else(|| panic!("no warning '{prefix}...' in {warnings:?}"))
}

/// Where the hull needs a joggle (nearly coplanar wrenches), the volume is given only when
/// the joggle's bound on its error is small against it: the bound covers the error on a
/// well-conditioned wrench space (against Qhull's volume of the unjoggled wrenches,
/// 2.0863128480178212, which 40-digit arithmetic confirms), and a wrench space thinner than
/// the joggle (whose joggled volume was 7 times Qhull's 1.04e-9) has none, with a warning.
#[test]
fn a_joggled_hulls_volume_comes_with_its_bound_or_not_at_all() {
    let analyse = |scene: &syngrasp::Scene| {
        let r = syngrasp::analyze(scene).unwrap();
        let w = r.warnings.of("wrench_space").to_vec();
        (r.wrench_space.unwrap(), w)
    };
    // Four contacts on a circle, nearly coplanar (1e-9 mm out of the plane).
    let (s, c) = (17.320508075688767, 2.4492935982947065e-15);
    let well = point_contacts_scene(
        &[
            [20.0, 0.0, -1.220016036283787e-09],
            [-20.0, c, 1.8959087314303692e-09],
            [-10.0, -s, -1.9299265540737478e-09],
            [10.0, -s, -5.062002693110623e-10],
        ],
        &[
            [-1.0, 0.0, 6.100080181418934e-11],
            [1.0, -1.2246467991473532e-16, -9.479543657151846e-11],
            [0.5000000000000004, 0.8660254037844384, 9.649632770368739e-11],
            [-0.5000000000000001, 0.8660254037844386, 2.5310013465553116e-11],
        ],
        [0.0, 0.0, 0.0],
        1.0,
    );
    let (ws, warnings) = analyse(&well);
    assert!(warnings.iter().any(|w| w.contains("joggled")), "{warnings:?}");
    let stated = stated_bound(&warnings, "volume_l1 is the joggled hull's, within ");
    let qhull = 2.0863128480178212;
    assert!(stated < 1e-2, "{stated}");
    assert!((ws.volume_l1 - qhull).abs() <= stated * qhull, "{} against {qhull} within {stated}", ws.volume_l1);
    // Three contacts, two of them 1e-6 mm apart with opposite normals: a thin wrench space.
    let thin = point_contacts_scene(
        &[
            [0.0, 98.71785780445819, -43.39861520686776],
            [0.0, 64.4647329894029, -2.1814738694622613],
            [0.0, 64.46473673251126, -2.181474524549945],
        ],
        &[
            [0.0, -0.639143227484247, 0.7690877289107012],
            [0.0, 0.6391432804402286, -0.7690876849021205],
            [0.0, 0.6391431745282542, -0.7690877729192849],
        ],
        [0.0, 75.88244250879079, -15.920521200293322],
        0.5,
    );
    let (ws, warnings) = analyse(&thin);
    assert!(ws.volume_l1.is_nan(), "{}", ws.volume_l1);
    assert!(warnings.iter().any(|w| w.starts_with("volume_l1 not resolved")), "{warnings:?}");
    assert!(syngrasp::analyze(&thin).unwrap().to_json().contains("\"volume_l1\":null"));
    // Force closure and the L1 epsilon come from the search, unjoggled (Qhull: 8.606948390e-9).
    assert!(ws.force_closure && (ws.epsilon_l1 - 8.60694839011078e-09).abs() <= 1e-6 * ws.epsilon_l1);
}

/// An unjoggled hull drops points up to its coplanarity tolerance above a facet, which
/// bounds its volume's error too: on a wrench space as thin as `mu = 1e-6` makes it the
/// volume was 5.7e-4 off Qhull's (4.5200649352e-27, confirmed with the smallest facet
/// offsets recomputed in exact arithmetic) without a word; now it states a bound that
/// covers that. A regular grasp's bound (~4e-9) is not stated.
#[test]
fn a_thin_unjoggled_hulls_volume_states_its_bound() {
    let thin = point_contacts_scene(
        &[[-69.375, 58.974, -12.063], [-76.407, 51.416, -14.518], [2.197, 82.561, -22.727]],
        &[[0.952, 0.236, -0.194], [0.91, 0.411, -0.061], [-0.933, -0.34, 0.117]],
        [-47.862, 64.317, -16.436],
        1e-6,
    );
    let r = syngrasp::analyze(&thin).unwrap();
    let warnings = r.warnings.of("wrench_space").to_vec();
    assert!(!warnings.iter().any(|w| w.contains("joggled")), "{warnings:?}");
    let stated = stated_bound(&warnings, "volume_l1 is within ");
    let qhull = 4.5200649352225506e-27;
    let volume = r.wrench_space.unwrap().volume_l1;
    assert!(stated < 1e-2, "{stated}");
    assert!((volume - qhull).abs() <= stated * qhull, "{volume} against {qhull} within {stated}");
    let regular = syngrasp::analyze(&syngrasp::bench::reference_scene().unwrap()).unwrap();
    assert!(regular.warnings.of("wrench_space").iter().all(|w| !w.starts_with("volume_l1")));
    assert!(regular.wrench_space.unwrap().volume_l1 > 0.0);
}

/// Six contacts on a planar hexagon (given to 8 digits), pushing towards its centre: the
/// L-infinity search's inner polytope grew by thousands of facets a support query and
/// exhausted the memory (gigabytes, then an abort) long before its 20,000 queries ran out.
/// The facet budget stops it with a bracket, as the query budget does, and says so.
#[test]
fn the_exact_linf_search_on_a_degenerate_sum_stops_at_its_facet_budget_with_a_bracket() {
    let (s, c) = (17.32050808, 0.8660254);
    let scene = point_contacts_scene(
        &[[20.0, 0.0, 0.0], [10.0, s, 0.0], [-10.0, s, 0.0], [-20.0, 0.0, 0.0], [-10.0, -s, 0.0], [10.0, -s, 0.0]],
        &[[-1.0, 0.0, 0.0], [-0.5, -c, 0.0], [0.5, -c, 0.0], [1.0, 0.0, 0.0], [0.5, c, 0.0], [-0.5, c, 0.0]],
        [0.0, 0.0, 0.0],
        1.0,
    );
    let opts = syngrasp::analysis::Options { wrench_space_linf_exact: true, ..Default::default() };
    let r = syngrasp::report::analyze_with(&scene, &opts).unwrap();
    let w = r.wrench_space.as_ref().unwrap();
    let exact = w.epsilon_linf_exact.as_ref().unwrap();
    assert!(exact.value.is_none(), "{exact:?}");
    assert!(w.epsilon_linf.lower <= exact.lower && exact.lower <= exact.upper && exact.upper <= w.epsilon_linf.upper);
    assert!(exact.upper - exact.lower <= 1e-6 * exact.upper, "a tight bracket all the same: {exact:?}");
    let budget = syngrasp::analysis::epsilon_search::EpsilonOptions::default().max_facets;
    let stopped = r.warnings.of("wrench_space").iter().find(|m| m.starts_with("the L-infinity search stopped"));
    let facets: usize = stopped
        .and_then(|m| m.split(" and ").nth(1))
        .and_then(|m| m.split(' ').next())
        .and_then(|n| n.parse().ok())
        .expect("the warning gives the facets");
    assert!(facets <= budget, "{facets} live facets within the budget of {budget} created");
}
