//! Profile: the whole report of the benchmark scene (paradigmatic, Santello, five
//! fingertips, or `NC` contacts as `syngrasp bench` places them: the tips, then the
//! middles of the middle links), `N` times (default 100), printing microseconds per report;
//! run it under `valgrind --tool=callgrind` for where the instructions go.
//!
//! `NC=10 cargo run --release --example report_prof [N]`

use syngrasp::scene::{ContactPlace, ContactSpec, ContactType};

fn main() {
    let reps: usize = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(100);
    let mut s = syngrasp::bench::reference_scene().unwrap();
    if let Some(nc) = std::env::var("NC").ok().and_then(|v| v.parse::<usize>().ok()) {
        s.contacts = (0..nc)
            .map(|i| {
                let place = if i < 5 { ContactPlace::Tip } else { ContactPlace::Link { link: 2, alpha: 0.5 } };
                ContactSpec { finger: i % 5, place, kind: ContactType::HardFinger }
            })
            .collect();
    }
    let mut sink = 0.0;
    let t = std::time::Instant::now();
    for _ in 0..reps {
        sink += syngrasp::analyze(&s).unwrap().grasp.nc() as f64;
    }
    println!("{} us/report {sink}", t.elapsed().as_secs_f64() * 1e6 / reps as f64);
}
