//! The toolbox-timed core (`bench::maps_stiffness_quality`: maps, grasp stiffness and the
//! five quality indices on the benchmark scene) timed two ways, for comparisons on a
//! shared machine: `cargo run --release --example core_timing [CALLS] [BATCH]` prints the
//! wall time per call over batches of BATCH calls (minimum, 10th percentile, median: the
//! minimum is the figure least disturbed by other processes) and the process CPU time
//! per call (user + system, from /proc/self/stat, over all CALLS). See BENCHMARKS.md.
#[cfg(all(feature = "mimalloc", not(target_arch = "wasm32")))]
#[global_allocator]
static ALLOC: mimalloc::MiMalloc = mimalloc::MiMalloc;

use syngrasp::analysis::Options;
use syngrasp::grasp::Grasp;

/// User + system CPU seconds of this process (Linux; `None` elsewhere).
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // The fields after the command name (which is in parentheses and may hold spaces).
    let rest = stat.rsplit_once(')')?.1;
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0) // USER_HZ, 100 on Linux
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let arg = |i: usize, default: usize| std::env::args().nth(i).and_then(|s| s.parse().ok()).unwrap_or(default);
    let (calls, batch) = (arg(1, 200_000), arg(2, 50).max(1));
    let g = Grasp::from_scene(&syngrasp::bench::reference_scene()?)?;
    let o = Options::default();
    let mut sink = 0.0;
    let mut wall = vec![];
    let cpu0 = cpu_seconds();
    for _ in 0..(calls / batch).max(1) {
        let t0 = std::time::Instant::now();
        for _ in 0..batch {
            sink += syngrasp::bench::maps_stiffness_quality(&g, &o);
        }
        wall.push(t0.elapsed().as_secs_f64() * 1e6 / batch as f64);
    }
    let cpu = cpu0.zip(cpu_seconds()).map(|(a, b)| (b - a) * 1e6 / (wall.len() * batch) as f64);
    wall.sort_by(|a, b| a.total_cmp(b));
    let q = |f: f64| wall[((wall.len() - 1) as f64 * f) as usize];
    println!(
        "core wall_us min {:.2} p10 {:.2} median {:.2} | cpu_us {} | checksum {sink:.6e}",
        q(0.0),
        q(0.1),
        q(0.5),
        cpu.map_or("n/a".into(), |c| format!("{c:.2}"))
    );
    Ok(())
}
