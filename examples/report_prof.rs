//! Profile: the whole report of the benchmark scene (paradigmatic, Santello, five
//! fingertips), `N` times (default 100), printing microseconds per report; run it under
//! `valgrind --tool=callgrind` for where the instructions go.
//!
//! `cargo run --release --example report_prof [N]`

fn main() {
    let reps: usize = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(100);
    let s = syngrasp::bench::reference_scene().unwrap();
    let mut sink = 0.0;
    let t = std::time::Instant::now();
    for _ in 0..reps {
        sink += syngrasp::analyze(&s).unwrap().grasp.nc() as f64;
    }
    println!("{} us/report {sink}", t.elapsed().as_secs_f64() * 1e6 / reps as f64);
}
