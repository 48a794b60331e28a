//! Profile: the wrench-space sections the page's inset draws (forces at zero torque,
//! torques at zero force) of the page's default scene, `N` times (default 5); run it under
//! `valgrind --tool=callgrind` for instruction counts.
//!
//! `cargo run --release --example sections_prof [N]`

fn main() {
    let scene = syngrasp::bench::reference_scene().unwrap();
    let g = syngrasp::grasp::Grasp::from_scene(&scene).unwrap();
    let n: usize = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(5);
    for _ in 0..n {
        std::hint::black_box(
            syngrasp::analysis::wrench_sections::wrench_sections_of_grasp(
                &g,
                scene.friction.mu,
                &Default::default(),
                &Default::default(),
            )
            .unwrap(),
        );
    }
}
