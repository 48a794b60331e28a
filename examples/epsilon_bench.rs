//! The Ferrari–Canny epsilon by the support-function search against the full 6-D hull:
//! `cargo run --release --example epsilon_bench` (median microseconds per call on the
//! benchmark scene, then against the number of contacts as in `syngrasp bench`: the
//! paradigmatic hand's tips, then the middle of its middle links).

use syngrasp::analysis::epsilon_search::{
    cone_wrenches, epsilon_l1, epsilon_l1_exact_cones, epsilon_linf, epsilon_linf_exact_cones, EpsilonOptions,
};
use syngrasp::analysis::wrench_space::{contacts_of_grasp, primitive_wrenches, wrench_quality_of_grasp, WrenchOptions};
use syngrasp::geometry::hull::ConvexHull;
use syngrasp::grasp::Grasp;
use syngrasp::scene::{ContactPlace, ContactSpec, ContactType};

fn main() {
    let base = syngrasp::bench::reference_scene().unwrap();
    // The least time per call over many short batches (~0.3 ms each): on a shared machine
    // some batches run without being preempted, and their time is the uncontended one.
    let us = |f: &mut dyn FnMut()| -> f64 {
        let t0 = std::time::Instant::now();
        f();
        let once = t0.elapsed().as_secs_f64();
        let batch = ((3e-4 / once.max(1e-9)) as usize).clamp(1, 100_000);
        let mut best = f64::INFINITY;
        let total = std::time::Instant::now();
        for _ in 0..300 {
            if total.elapsed().as_secs_f64() > 0.4 {
                break;
            }
            let t = std::time::Instant::now();
            for _ in 0..batch {
                f();
            }
            best = best.min(t.elapsed().as_secs_f64() / batch as f64);
        }
        best * 1e6
    };
    let mut sink = 0.0;
    println!(
        "nc | hull L1 (+volume) | search L1 | report's wrench quality | search L-inf | exact bracket (hull) | \
         search exact L1 | search exact L-inf | eps1 hull / search | iterations L1, L-inf, exact | facets"
    );
    for nc in 2..=10usize {
        let mut s = base.clone();
        s.contacts = (0..nc)
            .map(|i| {
                let place = if i < 5 { ContactPlace::Tip } else { ContactPlace::Link { link: 2, alpha: 0.5 } };
                ContactSpec { finger: i % 5, place, kind: ContactType::HardFinger }
            })
            .collect();
        let g = Grasp::from_scene(&s).unwrap();
        let mu = s.friction.mu;
        let report_opts = WrenchOptions { exact_cones: false, linf_max_points: 100, ..Default::default() };
        let q = wrench_quality_of_grasp(&g, mu, &report_opts).unwrap();
        let rho = q.torque_scale;
        let cs = contacts_of_grasp(&g).unwrap();
        let w = primitive_wrenches(&cs, &g.center, mu, 8, rho, 1.0);
        let pts: Vec<Vec<f64>> = w.iter().map(|x| x.to_vec()).collect();
        let pn: Vec<_> = cs.iter().map(|c| (c.point, c.normal)).collect();
        let cones = cone_wrenches(&pn, &g.center, mu, rho).unwrap();
        let o = EpsilonOptions::default();
        let t_hull = us(&mut || {
            let h = ConvexHull::new(&pts, 6, 1e-10, 1).unwrap();
            sink += h.origin_depth().unwrap_or(0.0) + h.volume();
        });
        let t_l1 = us(&mut || sink += epsilon_l1(&w, &o).unwrap().epsilon);
        let t_report = us(&mut || sink += wrench_quality_of_grasp(&g, mu, &report_opts).unwrap().epsilon_l1);
        let t_linf = us(&mut || sink += epsilon_linf(&w, 8, &o).unwrap().epsilon);
        let t_bracket = us(&mut || {
            sink += wrench_quality_of_grasp(&g, mu, &WrenchOptions::default()).unwrap().exact_cones.unwrap().upper
        });
        let t_exact = us(&mut || sink += epsilon_l1_exact_cones(&cones, &o).unwrap().epsilon);
        let t_exact_inf = us(&mut || sink += epsilon_linf_exact_cones(&cones, &o).unwrap().epsilon);
        let (a, b, c) = (
            epsilon_l1(&w, &o).unwrap(),
            epsilon_linf(&w, 8, &o).unwrap(),
            epsilon_l1_exact_cones(&cones, &o).unwrap(),
        );
        println!(
            "{nc} | {t_hull:.1} | {t_l1:.1} | {t_report:.1} | {t_linf:.1} | {t_bracket:.1} | {t_exact:.1} | \
             {t_exact_inf:.1} | {:.6e} / {:.6e} (fc {}) | {}, {}, {} | facets hull {}, search {}",
            q.epsilon_l1,
            a.epsilon,
            a.force_closure,
            a.iterations,
            b.iterations,
            c.iterations,
            ConvexHull::new(&pts, 6, 1e-10, 1).unwrap().facets.len(),
            a.facets
        );
    }
    println!("{sink}");
}
