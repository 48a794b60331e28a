//! Profile: closing the bundled Allegro hand by its collision geometry on a 10,000-triangle
//! UV sphere (the scene of `syngrasp bench --robot`), `REPS` times (default 10), or on the
//! analytic sphere with a second argument. Prints the mean time of one closing, the final
//! posture and the contacts (rounded to 1e-6), so two builds can be compared; run it under
//! `valgrind --tool=callgrind` for instruction counts.
//!
//! `cargo run --release --example prof_robot_close [REPS] [analytic]`

use syngrasp::synthesis::{close_scene, CloseMode, CloseOptions};

fn main() {
    let reps: usize = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(10);
    let analytic_only = std::env::args().nth(2).is_some();
    let (analytic, mesh) = syngrasp::bench::allegro_sphere_scenes().unwrap();
    let s = if analytic_only { &analytic } else { &mesh };
    let o = CloseOptions::default();
    let t0 = std::time::Instant::now();
    let mut last = None;
    for _ in 0..reps {
        last = Some(close_scene(s, &CloseMode::Joints, &o).unwrap());
    }
    let (sc, c) = last.unwrap();
    println!(
        "{:.2} ms per closing, {} contacts, q {:?}",
        t0.elapsed().as_secs_f64() * 1e3 / reps as f64,
        c.contacts.len(),
        sc.q.unwrap().iter().map(|x| (x * 1e6).round() / 1e6).collect::<Vec<_>>()
    );
    for c in &c.contacts {
        println!("  {:?}", c.point.iter().map(|x| (x * 1e6).round() / 1e6).collect::<Vec<_>>());
    }
}
