//! Profile: the 6-D hull of the primitive wrenches of the benchmark scene (paradigmatic,
//! Santello, five fingertips), as the report builds it for the GWS volume, `N` times
//! (default 100), printing microseconds per hull; run it under `valgrind --tool=callgrind`
//! for instruction counts (`NOVOL=1`: without the volume).
//!
//! `cargo run --release --example hull_prof [N]`

use syngrasp::analysis::wrench_space::{contacts_of_grasp, primitive_wrenches, wrench_quality_of_grasp, WrenchOptions};
use syngrasp::geometry::hull::hull_summary;
use syngrasp::grasp::Grasp;
fn main() {
    let reps: usize = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(100);
    let s = syngrasp::bench::reference_scene().unwrap();
    let g = Grasp::from_scene(&s).unwrap();
    let mu = s.friction.mu;
    let q = wrench_quality_of_grasp(&g, mu, &WrenchOptions { exact_cones: false, ..Default::default() }).unwrap();
    let cs = contacts_of_grasp(&g).unwrap();
    let w = primitive_wrenches(&cs, &g.center, mu, 8, q.torque_scale, 1.0);
    let mut sink = 0.0;
    let t = std::time::Instant::now();
    for _ in 0..reps {
        let h = hull_summary(&w, 1e-10, 1, std::env::var("NOVOL").is_err()).unwrap();
        sink += h.volume + h.offsets.len() as f64;
    }
    println!("{} us/hull {sink}", t.elapsed().as_secs_f64() * 1e6 / reps as f64);
}
