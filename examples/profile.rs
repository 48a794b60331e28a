//! Where the time of one analysis goes: `cargo run --release --example profile`
//! (median microseconds of each step on the benchmark scene; see BENCHMARKS.md).

use syngrasp::analysis::{hsolution, maps, quality, stiffness, subspaces, Options};
use syngrasp::grasp::Grasp;
fn main() {
    let s = syngrasp::bench::reference_scene().unwrap();
    let g = Grasp::from_scene(&s).unwrap();
    let o = Options::default();
    let start = std::time::Instant::now();
    let clock = move || start.elapsed().as_secs_f64() * 1000.0;
    let mut sink = 0.0;
    let m = maps::quasistatic_maps(&g, &o).unwrap();
    let t = |name: &str, f: &mut dyn FnMut()| {
        println!("{name}: {:.1} us", syngrasp::bench::median_ms(&clock, 50, 500, f) * 1000.0)
    };
    // The kernels of the timed work, at its sizes (nl = 15, nq = 20, nz = 15).
    {
        use syngrasp::math::Mat;
        use syngrasp::math::{matmul, singular_values_from_gram, singular_values_jacobi, Cholesky};
        let a20 = g.j.transpose() * &g.j + Mat::identity(20, 20);
        let b = Mat::from_fn(20, 15, |i, j| (i * j) as f64 * 0.1 + 1.0);
        let f20 = Cholesky::new(&a20).unwrap();
        let ggt = &g.g * g.g.transpose();
        t("kernel: matmul 20x20x15", &mut || sink += matmul(&a20, &b)[(0, 0)]);
        t("kernel: nalgebra 20x20x15", &mut || sink += (&a20 * &b)[(0, 0)]);
        t("kernel: cholesky 20", &mut || sink += Cholesky::new(&a20).unwrap().size() as f64);
        t("kernel: solve 20, diagonal rhs", &mut || sink += f20.solve_diagonal(&[1.0; 20]).unwrap()[(0, 0)]);
        t("kernel: singular values of G (QR + Jacobi)", &mut || sink += singular_values_jacobi(&g.g).unwrap()[0]);
        t("kernel: singular values of G (from G G')", &mut || sink += singular_values_from_gram(&ggt).unwrap()[0]);
    }
    t("grasp", &mut || sink += Grasp::from_scene(&s).unwrap().g[(0, 0)]);
    t("maps", &mut || sink += maps::quasistatic_maps(&g, &o).unwrap().p[(0, 0)]);
    t("maps + stiffness + quality (shared preparation)", &mut || {
        sink += syngrasp::bench::maps_stiffness_quality(&g, &o)
    });
    t("stiffness", &mut || sink += stiffness::grasp_stiffness(&g, &o).unwrap()[(0, 0)]);
    t("quality", &mut || sink += quality::quality_indices(&g.g, &g.j, &o).mev.unwrap());
    t("internal_forces", &mut || sink += subspaces::internal_forces(&g, &o).e.ncols() as f64);
    t("rb", &mut || sink += subspaces::rigid_body_motions(&m, &o).zrb.ncols() as f64);
    t("hsolution", &mut || sink += hsolution::homogeneous_solution(&g, &o).unwrap().nh as f64);
    t("report", &mut || sink += syngrasp::analyze(&s).unwrap().grasp.nc() as f64);
    t("report_json", &mut || sink += syngrasp::analyze(&s).unwrap().to_json().len() as f64);
    for (name, wo) in [
        ("wrench default", syngrasp::analysis::wrench_space::WrenchOptions::default()),
        (
            "wrench no exact",
            syngrasp::analysis::wrench_space::WrenchOptions { exact_cones: false, ..Default::default() },
        ),
        (
            "wrench no exact, linf 0",
            syngrasp::analysis::wrench_space::WrenchOptions {
                exact_cones: false,
                linf_max_points: 0,
                support_samples: 0,
                ..Default::default()
            },
        ),
    ] {
        t(name, &mut || {
            sink += syngrasp::analysis::wrench_space::wrench_quality_of_grasp(&g, 0.5, &wo).unwrap().epsilon_l1
        });
    }
    println!("{sink}");
}
