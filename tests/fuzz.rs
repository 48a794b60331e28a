//! Fuzz and property tests of every input path: random edits of valid scenes
//! through `Scene::from_value` and `analyze`, random valid (numerically hard) scenes through
//! `analyze`, random and corrupted share links through `share::decode_fragment`, and random
//! custom hands through `hands::parse_hand`. Nothing may panic; every rejection is an
//! error with a message; every accepted scene round-trips.
//!
//! Deterministic (a splitmix64 generator with fixed seeds). `SYNGRASP_FUZZ_ITERS=N` sets the
//! number of scene edits (default 6000); the other fuzzers scale from it: share links x10,
//! custom hands x1, valid scenes /10. `SYNGRASP_FUZZ_SEED=S` changes the seed. Each test
//! prints (eprintln) how many inputs it ran and how many were accepted and rejected; run
//! with `--nocapture` to see them. A larger run is faster in release:
//! `SYNGRASP_FUZZ_ITERS=30000 cargo test --release --test fuzz -- --nocapture`.
// Native only: it reads files, spawns processes or is too slow for the wasm runner.
#![cfg(not(target_arch = "wasm32"))]

mod common;

use serde_json::{json, Map, Value};
use std::cell::{Cell, RefCell};
use std::collections::BTreeMap;
use std::panic::{self, AssertUnwindSafe};
use std::sync::Once;
use std::time::{Duration, Instant};
use syngrasp::rng::SplitMix64;
use syngrasp::{analyze, share, Error, Scene};

// ---------------------------------------------------------------------------------------
// Generator, panic capture, statistics
// ---------------------------------------------------------------------------------------

/// The crate's splitmix64, one stream per fuzzer.
struct Rng(SplitMix64);

impl Rng {
    fn new(stream: u64) -> Self {
        let seed = std::env::var("SYNGRASP_FUZZ_SEED").ok().and_then(|s| s.parse().ok()).unwrap_or(0x5eed_u64);
        Rng(SplitMix64::new(seed ^ stream.wrapping_mul(0x9e37_79b9_7f4a_7c15)))
    }
    fn next_u64(&mut self) -> u64 {
        self.0.next_u64()
    }
    /// Uniform in `0..n` (`n > 0`).
    fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        self.0.next_f64()
    }
    fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }
    fn pick<'a, T>(&mut self, xs: &'a [T]) -> &'a T {
        &xs[self.below(xs.len())]
    }
}

fn iters() -> usize {
    std::env::var("SYNGRASP_FUZZ_ITERS").ok().and_then(|s| s.parse().ok()).unwrap_or(6000)
}

thread_local! {
    static CAPTURING: Cell<bool> = const { Cell::new(false) };
    static LAST_PANIC: RefCell<Option<String>> = const { RefCell::new(None) };
}

/// A panic hook that records panics raised inside [`guarded`] (instead of printing them)
/// and leaves every other panic to the previous hook.
fn install_hook() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let previous = panic::take_hook();
        panic::set_hook(Box::new(move |info| {
            if CAPTURING.with(|c| c.get()) {
                let msg = info
                    .payload()
                    .downcast_ref::<&str>()
                    .map(|s| s.to_string())
                    .or_else(|| info.payload().downcast_ref::<String>().cloned())
                    .unwrap_or_else(|| "(non-string panic)".into());
                let at = info.location().map(|l| format!("{}:{}", l.file(), l.line())).unwrap_or_default();
                // The crate's own frames of the backtrace, to say where the panic comes from.
                let bt = std::backtrace::Backtrace::force_capture().to_string();
                let frames: Vec<&str> = bt
                    .lines()
                    .map(str::trim)
                    .filter(|l| {
                        (l.starts_with("at ") && l.contains("/src/") && !l.contains("/rustc/"))
                            || (l.contains("syngrasp::") && !l.starts_with("at "))
                    })
                    .take(8)
                    .collect();
                LAST_PANIC.with(|p| *p.borrow_mut() = Some(format!("{msg} at {at}; called {}", frames.join(", "))));
            } else {
                previous(info);
            }
        }));
    });
}

/// Runs `f`, turning a panic into `Err(message at file:line)`.
fn guarded<T>(f: impl FnOnce() -> T) -> Result<T, String> {
    install_hook();
    CAPTURING.with(|c| c.set(true));
    let r = panic::catch_unwind(AssertUnwindSafe(f));
    CAPTURING.with(|c| c.set(false));
    r.map_err(|_| LAST_PANIC.with(|p| p.borrow_mut().take()).unwrap_or_else(|| "panic".into()))
}

/// Counts of one fuzz run, and the problems found (with the inputs that caused them).
struct Stats {
    name: &'static str,
    started: Instant,
    ran: usize,
    accepted: usize,
    rejected: usize,
    /// Rejections by the top-level field their error names (`(parse)` for a parse error).
    by_field: BTreeMap<String, usize>,
    problems: Vec<String>,
    slowest: (Duration, String),
}

impl Stats {
    fn new(name: &'static str) -> Self {
        Stats {
            name,
            started: Instant::now(),
            ran: 0,
            accepted: 0,
            rejected: 0,
            by_field: BTreeMap::new(),
            problems: vec![],
            slowest: (Duration::ZERO, String::new()),
        }
    }

    /// Records a problem; the whole input is written to
    /// `target/tmp/fuzz-<test>-<k>.json` (the message shows its start).
    fn problem(&mut self, what: String, input: &str) {
        if self.problems.len() < 20 {
            let file = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!(
                "fuzz-{}-{}.json",
                self.name.replace(' ', "_"),
                self.problems.len()
            ));
            let saved = match std::fs::write(&file, input) {
                Ok(()) => format!(" (whole input in {})", file.display()),
                Err(_) => String::new(),
            };
            let short: String = input.chars().take(1500).collect();
            self.problems.push(format!("{what}{saved}\n    input: {short}"));
        }
    }

    fn rejected(&mut self, e: &Error, input: &str) {
        self.rejected += 1;
        let msg = e.to_string();
        if msg.trim().is_empty() {
            self.problem(format!("an error with an empty message: {e:?}"), input);
        }
        match e {
            Error::Field { path, message } => {
                if message.trim().is_empty() {
                    self.problem(format!("a field error without a message at '{path}'"), input);
                }
                let top = path.split(['.', '[']).next().unwrap_or("").to_string();
                *self.by_field.entry(if top.is_empty() { "(root)".into() } else { top }).or_default() += 1;
            }
            Error::Parse { .. } => *self.by_field.entry("(parse)".into()).or_default() += 1,
            Error::Numerical { .. } => *self.by_field.entry("(numerical)".into()).or_default() += 1,
        }
    }

    fn timed<T>(&mut self, input: &dyn Fn() -> String, f: impl FnOnce() -> T) -> T {
        let t = Instant::now();
        let r = f();
        let dt = t.elapsed();
        if dt > self.slowest.0 {
            self.slowest = (dt, input().chars().take(3000).collect());
        }
        r
    }

    fn finish(self) {
        eprintln!(
            "fuzz {}: {} inputs, {} accepted, {} rejected, {} problems, {:.1} s (slowest input {:.1} ms)",
            self.name,
            self.ran,
            self.accepted,
            self.rejected,
            self.problems.len(),
            self.started.elapsed().as_secs_f64(),
            self.slowest.0.as_secs_f64() * 1e3
        );
        if !self.slowest.1.is_empty() {
            eprintln!("fuzz {}: slowest input: {}", self.name, self.slowest.1);
        }
        if !self.by_field.is_empty() {
            eprintln!("fuzz {}: rejections by field: {:?}", self.name, self.by_field);
        }
        assert!(
            self.problems.is_empty(),
            "fuzz {}: {} problems:\n{}",
            self.name,
            self.problems.len(),
            self.problems.join("\n")
        );
    }
}

// ---------------------------------------------------------------------------------------
// Seeds: the reference scenes and hand-written ones that reach every field
// ---------------------------------------------------------------------------------------

fn reference_scenes() -> Vec<Value> {
    common::cases().into_iter().map(|(_, doc)| doc["scene"].clone()).filter(|s| s.is_object()).collect()
}

fn identity(n: usize) -> Value {
    Value::Array(
        (0..n).map(|i| Value::Array((0..n).map(|j| json!(if i == j { 1.0 } else { 0.0 })).collect())).collect(),
    )
}

fn custom_hands() -> Vec<Value> {
    use std::f64::consts::FRAC_PI_2;
    vec![
        json!({
            "name": "gripper", "hand_type": "custom", "units": "mm",
            "fingers": [
                { "name": "left", "n_joints": 2, "dh": [[0, 40, 0, 0], [0.3, 30, 0, 2]],
                  "base": [[1, 0, 0, -20], [0, 0, -1, 0], [0, 1, 0, 0], [0, 0, 0, 1]] },
                { "name": "right", "dh": [[0, 40, 0, 0], [0, 30, 0, 0]], "axes": [[0, 0, 1], [0, 1, 1]],
                  "base": [[-1, 0, 0, 20], [0, 0, 1, 0], [0, 1, 0, 0], [0, 0, 0, 1]] }
            ],
            "limits": [[-1, 1], [0, 1.5], [-1, 1], [0, 1.5]]
        }),
        json!({ "fingers": [{ "dh": [[0, 50, 0, 0]] }] }),
        json!({
            "name": "tripod",
            "fingers": [
                { "dh": [[FRAC_PI_2, 0, 0, 0], [0, 30, 0, 0], [0, 20, 0, 0]],
                  "base": [[1, 0, 0, 0], [0, 1, 0, 25], [0, 0, 1, 0], [0, 0, 0, 1]] },
                { "dh": [[FRAC_PI_2, 0, 0, 0], [0, 30, 0, 0], [0, 20, 0, 0]],
                  "base": [[-0.5, -0.8660254037844386, 0, -21.65], [0.8660254037844386, -0.5, 0, -12.5], [0, 0, 1, 0], [0, 0, 0, 1]] },
                { "dh": [[FRAC_PI_2, 0, 0, 0], [0, 30, 0, 0], [0, 20, 0, 0]],
                  "base": [[-0.5, 0.8660254037844386, 0, 21.65], [-0.8660254037844386, -0.5, 0, -12.5], [0, 0, 1, 0], [0, 0, 0, 1]] }
            ],
            "joint_limits": [[0, 1], [0, 1.5], [0, 1.5], [0, 1], [0, 1.5], [0, 1.5], [0, 1], [0, 1.5], [0, 1.5]]
        }),
    ]
}

fn hand_written_scenes() -> Vec<Value> {
    let tips = |n: usize| -> Value { Value::Array((0..n).map(|f| json!({"finger": f, "tip": true})).collect()) };
    let hands = custom_hands();
    vec![
        json!({
            "version": 1, "name": "santello with everything", "hand": {"model": "paradigmatic"},
            "pose": [[0, -1, 0, 10], [1, 0, 0, -5], [0, 0, 1, 3], [0, 0, 0, 1]],
            "q": (0..20).map(|i| 0.05 * i as f64).collect::<Vec<_>>(),
            "synergies": "santello",
            "contacts": [
                {"finger": 0, "tip": true, "type": "soft_finger"}, {"finger": 1, "tip": true},
                {"finger": 2, "link": 2, "alpha": 0.5, "type": "hard_finger"}, {"finger": 3, "tip": true, "type": "complete"}
            ],
            "object": {"center": [0, 40, 30], "normals": null},
            "stiffness": {"contact": 100, "joint": 10, "synergy": identity(15)},
            "load": [0, 0, -1, 0, 0.5, 0],
            "dzr": (0..15).map(|i| if i == 0 { 1.0 } else { 0.0 }).collect::<Vec<_>>(),
            "friction": {"mu": 0.4, "fmin": 0.5, "fmax": 20}
        }),
        json!({
            "version": 1, "hand": {"model": "three_fingered"}, "q": [0.3, 0.6, 0.2, 0.7, 0.5, 0.2, 0.7, 0.5],
            "contacts": tips(3), "object": {"shape": "sphere", "center": [0, 0, 60], "size": 30},
            "stiffness": {"contact": identity(9), "joint": identity(8), "synergy": 2}
        }),
        json!({
            "version": 1, "hand": {"model": "human24"}, "contacts": tips(5),
            "object": {"center": [10, 40, 20], "normals": [[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 0], [0, 1, 1]]},
            "load": [1, 2, 3, 4, 5, 6]
        }),
        json!({
            "version": 1, "hand": {"model": "underactuated1"}, "q": [0.7, 1.5, 0.7, 1.5, 0.7, 1.5],
            "synergies": [[1, 0], [0.5, 0], [0, 1], [0, 0.5], [1, 1], [0.5, 0.5]],
            "contacts": tips(3), "dzr": [0.1, -0.1],
            "object": {"shape": "cube", "center": [0, 0, 80], "size": [20, 30, 40], "rotation": [[1, 0, 0], [0, 0, -1], [0, 1, 0]]}
        }),
        json!({"version": 1, "hand": {"model": "dlr_hit2"}, "contacts": tips(4),
               "object": {"shape": "cylinder", "center": [0, 0, 100], "size": [15, 60]}}),
        json!({"version": 1, "hand": {"model": "modular"}, "contacts": []}),
        json!({"version": 1, "hand": hands[0], "q": [0.8, 0.6, 0.8, 0.6],
               "contacts": [{"finger": 0, "tip": true}, {"finger": 1, "link": 1, "alpha": 0.3, "type": "soft_finger"}],
               "dzr": [0.1, 0, 0, 0.1]}),
        json!({"version": 1, "hand": hands[1], "q": [0.4], "contacts": [{"finger": 0, "tip": true, "type": "complete"}]}),
        json!({"version": 1, "hand": hands[2], "contacts": tips(3), "stiffness": {"contact": 1e12, "joint": 1e-12}}),
    ]
}

// ---------------------------------------------------------------------------------------
// Random JSON edits
// ---------------------------------------------------------------------------------------

const WORDS: &[&str] = &[
    "",
    "identity",
    "santello",
    "hard_finger",
    "soft_finger",
    "complete",
    "sphere",
    "cube",
    "cylinder",
    "paradigmatic",
    "human24",
    "three_fingered",
    "dlr_hit2",
    "modular",
    "underactuated1",
    "robotiq",
    "version",
    "hand",
    "pose",
    "q",
    "synergies",
    "contacts",
    "object",
    "stiffness",
    "load",
    "dzr",
    "friction",
    "name",
    "model",
    "fingers",
    "dh",
    "base",
    "axes",
    "n_joints",
    "limits",
    "joint_limits",
    "finger",
    "link",
    "alpha",
    "tip",
    "type",
    "center",
    "normals",
    "shape",
    "size",
    "rotation",
    "contact",
    "joint",
    "synergy",
    "mu",
    "fmin",
    "fmax",
    "NaN",
    "Infinity",
    "-1",
    "1e400",
    "\u{0}",
    "é",
    "💥",
    "\u{202e}",
    "0.5",
];

const NUMBERS: &[f64] = &[
    0.0,
    -0.0,
    1.0,
    -1.0,
    0.5,
    2.0,
    3.0,
    4.0,
    5.0,
    6.0,
    8.0,
    9.0,
    15.0,
    19.0,
    20.0,
    21.0,
    24.0,
    63.0,
    64.0,
    65.0,
    1e-300,
    5e-324,
    -1e-300,
    1e-12,
    1e-9,
    1e9,
    1e12,
    1e15,
    -1e15,
    1.0000000001e15,
    1e16,
    1e300,
    -1e300,
    f64::MAX,
    f64::MIN,
    9007199254740993.0,
    0.9999999999,
    1.0000000001,
    std::f64::consts::PI,
    -std::f64::consts::FRAC_PI_2,
    1e6,
    -7.5,
];

fn random_number(rng: &mut Rng) -> Value {
    match rng.below(6) {
        0 => json!(*rng.pick(NUMBERS)),
        1 => json!(rng.below(30)),
        2 => json!(-(rng.below(5) as i64) - 1),
        3 => json!(rng.next_u64()),
        4 => json!((rng.unit() - 0.5) * 10f64.powi(rng.below(40) as i32 - 20)),
        _ => json!(rng.unit() * 2.0 - 0.5),
    }
}

fn random_value(rng: &mut Rng, depth: usize) -> Value {
    let leaf_only = depth >= 3;
    match rng.below(if leaf_only { 5 } else { 9 }) {
        0 => Value::Null,
        1 => json!(rng.chance(0.5)),
        2 | 3 => random_number(rng),
        4 => json!(*rng.pick(WORDS)),
        5 => Value::Array((0..rng.below(8)).map(|_| random_number(rng)).collect()),
        6 => {
            // A matrix of random size.
            let (r, c) = (rng.below(7), rng.below(7));
            Value::Array((0..r).map(|_| Value::Array((0..c).map(|_| random_number(rng)).collect())).collect())
        }
        7 => Value::Array((0..rng.below(4)).map(|_| random_value(rng, depth + 1)).collect()),
        _ => {
            let mut m = Map::new();
            for _ in 0..rng.below(4) {
                m.insert(rng.pick(WORDS).to_string(), random_value(rng, depth + 1));
            }
            Value::Object(m)
        }
    }
}

/// A step in a path from the root of a document.
#[derive(Clone, Debug)]
enum Step {
    Key(String),
    Index(usize),
}

fn all_paths(v: &Value, prefix: &mut Vec<Step>, out: &mut Vec<Vec<Step>>) {
    out.push(prefix.clone());
    match v {
        Value::Object(m) => {
            for (k, x) in m {
                prefix.push(Step::Key(k.clone()));
                all_paths(x, prefix, out);
                prefix.pop();
            }
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                prefix.push(Step::Index(i));
                all_paths(x, prefix, out);
                prefix.pop();
            }
        }
        _ => {}
    }
}

/// A random node: uniform over all nodes, or a random walk down from the root (which
/// favours the top-level fields over the entries of big matrices).
fn random_path(rng: &mut Rng, v: &Value) -> Vec<Step> {
    if rng.chance(0.5) {
        let mut paths = vec![];
        all_paths(v, &mut vec![], &mut paths);
        return rng.pick(&paths).clone();
    }
    let mut path = vec![];
    let mut cur = v;
    loop {
        // Rarely the whole document, often a top-level field or something inside one.
        let stop = if path.is_empty() { 0.02 } else { 0.3 };
        let step = match cur {
            Value::Object(m) if !m.is_empty() && !rng.chance(stop) => {
                let k = m.keys().nth(rng.below(m.len())).unwrap().clone();
                Step::Key(k)
            }
            Value::Array(a) if !a.is_empty() && !rng.chance(stop) => Step::Index(rng.below(a.len())),
            _ => return path,
        };
        cur = match &step {
            Step::Key(k) => &cur[k.as_str()],
            Step::Index(i) => &cur[*i],
        };
        path.push(step);
    }
}

fn node_mut<'a>(v: &'a mut Value, path: &[Step]) -> &'a mut Value {
    path.iter().fold(v, |cur, s| match s {
        Step::Key(k) => &mut cur[k.as_str()],
        Step::Index(i) => &mut cur[*i],
    })
}

/// How many edits an input gets: mostly one, so that many inputs stay valid and reach
/// the analysis.
fn edits(rng: &mut Rng) -> usize {
    match rng.below(20) {
        0..=11 => 1,
        12..=16 => 2,
        _ => 3,
    }
}

/// One random edit of `doc`.
fn mutate(rng: &mut Rng, doc: &mut Value) {
    let path = random_path(rng, doc);
    let donor = {
        let p = random_path(rng, doc);
        node_mut(&mut doc.clone(), &p).clone()
    };
    match rng.below(12) {
        // A small change of a number (often still valid): an index moved by one, a value
        // scaled a little.
        10 | 11 => {
            let n = node_mut(doc, &path);
            if let Some(x) = n.as_f64() {
                *n = if x.fract() == 0.0 && x.abs() < 100.0 {
                    json!(x as i64 + rng.below(3) as i64 - 1)
                } else {
                    json!(x * (0.5 + rng.unit()))
                };
            }
        }
        // Delete the node from its parent.
        0 | 1 => {
            if let Some((last, parent)) = path.split_last() {
                match (node_mut(doc, parent), last) {
                    (Value::Object(m), Step::Key(k)) => {
                        m.remove(k);
                    }
                    (Value::Array(a), Step::Index(i)) => {
                        a.remove(*i);
                    }
                    _ => {}
                }
            }
        }
        // Replace by a random value.
        2 | 3 => *node_mut(doc, &path) = random_value(rng, 0),
        // Perturb a number.
        4 => {
            let n = node_mut(doc, &path);
            if let Some(x) = n.as_f64() {
                *n = match rng.below(6) {
                    0 => json!(-x),
                    1 => json!(x + 1.0),
                    2 => json!(x - 1.0),
                    3 => json!(x * 10f64.powi(rng.below(31) as i32 - 15)),
                    4 => json!(x * (1.0 + 1e-7 * (rng.unit() - 0.5))),
                    _ => json!(x.round()),
                };
            } else {
                *n = random_number(rng);
            }
        }
        // Change the length of an array.
        5 | 6 => {
            let n = node_mut(doc, &path);
            match n {
                Value::Array(a) if !a.is_empty() => match rng.below(5) {
                    0 => a.truncate(rng.below(a.len())),
                    1 => {
                        let x = a[rng.below(a.len())].clone();
                        for _ in 0..1 + rng.below(3) {
                            a.push(x.clone());
                        }
                    }
                    2 => a.push(random_value(rng, 1)),
                    3 => a.reverse(),
                    _ => a.clear(),
                },
                Value::Array(a) => a.push(random_value(rng, 1)),
                other => *other = json!([other.clone()]),
            }
        }
        // Swap a string, or add a key to an object.
        7 => {
            let n = node_mut(doc, &path);
            match n {
                Value::Object(m) => {
                    m.insert(rng.pick(WORDS).to_string(), random_value(rng, 1));
                }
                _ => *n = json!(*rng.pick(WORDS)),
            }
        }
        // Wrap or unwrap.
        8 => {
            let n = node_mut(doc, &path);
            let wrapped = match &*n {
                Value::Array(a) if a.len() == 1 => a[0].clone(),
                other => json!([other.clone()]),
            };
            *n = wrapped;
        }
        // Copy another node of the document here.
        _ => *node_mut(doc, &path) = donor,
    }
}

/// Checks an accepted scene: its JSON round trip and its share link round trip are exact.
fn check_accepted(scene: &Scene) -> Vec<String> {
    let mut problems = vec![];
    match Scene::from_value(&scene.to_value()) {
        Ok(back) if back == *scene => {}
        Ok(_) => problems.push("Scene::to_value does not round-trip".into()),
        Err(e) => problems.push(format!("Scene::to_value is rejected by from_value: {e}")),
    }
    match share::decode_fragment(&share::encode_fragment(scene)) {
        Ok(back) if back == *scene => {}
        Ok(_) => problems.push("the share link does not round-trip".into()),
        Err(e) => problems.push(format!("the share link of an accepted scene is rejected: {e}")),
    }
    problems
}

#[test]
fn fuzz_scenes() {
    let mut seeds = reference_scenes();
    assert!(seeds.len() >= 20, "the reference cases");
    seeds.extend(hand_written_scenes());
    let mut stats = Stats::new("scenes");
    // Every seed is valid as it stands.
    for s in &seeds {
        let scene = Scene::from_value(s).unwrap_or_else(|e| panic!("seed rejected: {e}\n{s}"));
        analyze(&scene).unwrap_or_else(|e| panic!("seed not analysed: {e}\n{s}"));
    }
    let mut rng = Rng::new(1);
    let n = iters();
    for i in 0..n {
        let mut doc = seeds[i % seeds.len()].clone();
        for _ in 0..edits(&mut rng) {
            mutate(&mut rng, &mut doc);
        }
        let text = doc.to_string();
        stats.ran += 1;
        let input = || doc.to_string();
        let outcome =
            stats.timed(&input, || guarded(|| Scene::from_value(&doc).and_then(|s| analyze(&s).map(|r| (s, r)))));
        match outcome {
            Err(p) => stats.problem(format!("panic: {p}"), &text),
            Ok(Err(e)) => stats.rejected(&e, &text),
            Ok(Ok((scene, report))) => {
                stats.accepted += 1;
                let rt = report.to_json();
                if serde_json::from_str::<Value>(&rt).is_err() {
                    stats.problem("the report is not valid JSON".into(), &text);
                }
                match guarded(|| check_accepted(&scene)) {
                    Ok(p) => p.into_iter().for_each(|p| stats.problem(p, &text)),
                    Err(p) => stats.problem(format!("panic while round-tripping: {p}"), &text),
                }
            }
        }
        // The same document as text, through the text parser.
        if let Err(p) = guarded(|| Scene::from_json(&text).map(|_| ())) {
            stats.problem(format!("panic in Scene::from_json: {p}"), &text);
        }
    }
    stats.finish();
}

// ---------------------------------------------------------------------------------------
// Random valid scenes (numerically hard ones included)
// ---------------------------------------------------------------------------------------

/// A random symmetric positive definite matrix `B B' + eps I` scaled by `k`.
fn random_spd(rng: &mut Rng, n: usize, k: f64) -> Value {
    let b: Vec<Vec<f64>> = (0..n).map(|_| (0..n).map(|_| rng.unit() - 0.5).collect()).collect();
    let eps = if rng.chance(0.3) { 1e-9 } else { 0.5 };
    Value::Array(
        (0..n)
            .map(|i| {
                Value::Array(
                    (0..n)
                        .map(|j| {
                            let d: f64 = (0..n).map(|m| b[i][m] * b[j][m]).sum();
                            json!(k * (d + if i == j { eps } else { 0.0 }))
                        })
                        .collect(),
                )
            })
            .collect(),
    )
}

fn random_stiffness(rng: &mut Rng, n: usize) -> Value {
    let k: f64 = *rng.pick(&[1.0, 1e-12, 1e12, 1e-6, 1e6, 0.37, 1e15]);
    if n > 0 && rng.chance(0.3) {
        // Entries of B B' + eps I stay below n / 4 + 1: keep them within the limit.
        random_spd(rng, n, k.min(1e12))
    } else {
        json!(k)
    }
}

fn random_unit(rng: &mut Rng) -> [f64; 3] {
    loop {
        let v = [rng.unit() - 0.5, rng.unit() - 0.5, rng.unit() - 0.5];
        let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        if n > 0.05 {
            return [v[0] / n, v[1] / n, v[2] / n];
        }
    }
}

/// A random rotation (from a random unit quaternion), sometimes the identity.
fn random_rotation(rng: &mut Rng) -> [[f64; 3]; 3] {
    if rng.chance(0.2) {
        return [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    }
    let [x, y, z] = random_unit(rng);
    let a = rng.unit() * std::f64::consts::PI;
    let (s, w) = (a.sin(), a.cos());
    let (x, y, z) = (x * s, y * s, z * s);
    [
        [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - z * w), 2.0 * (x * z + y * w)],
        [2.0 * (x * y + z * w), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - x * w)],
        [2.0 * (x * z - y * w), 2.0 * (y * z + x * w), 1.0 - 2.0 * (x * x + y * y)],
    ]
}

fn random_pose(rng: &mut Rng, scale: f64) -> Value {
    let r = random_rotation(rng);
    let t = [(rng.unit() - 0.5) * scale, (rng.unit() - 0.5) * scale, (rng.unit() - 0.5) * scale];
    json!([
        [r[0][0], r[0][1], r[0][2], t[0]],
        [r[1][0], r[1][1], r[1][2], t[1]],
        [r[2][0], r[2][1], r[2][2], t[2]],
        [0, 0, 0, 1]
    ])
}

/// A random custom hand: 1 to 6 fingers of 1 to 5 joints, random DH (zero lengths and
/// twists included), random or reflected bases, sometimes tilted axes.
fn random_custom_hand(rng: &mut Rng) -> Value {
    let fingers: Vec<Value> = (0..1 + rng.below(6))
        .map(|_| {
            let n = 1 + rng.below(5);
            let dh: Vec<Value> = (0..n)
                .map(|_| {
                    let alpha = *rng.pick(&[0.0, std::f64::consts::FRAC_PI_2, -std::f64::consts::FRAC_PI_2, 0.3]);
                    let a = *rng.pick(&[0.0, 10.0, 35.0, 1e-9, 1e4]);
                    let d = *rng.pick(&[0.0, 0.0, 5.0, -3.0]);
                    json!([alpha, a, 0, d])
                })
                .collect();
            let mut base = random_pose(rng, 60.0);
            if rng.chance(0.2) {
                // A reflection, as SynGrasp's own hands use.
                for row in 0..3 {
                    let x = base[row][0].as_f64().unwrap();
                    base[row][0] = json!(-x);
                }
            }
            let mut f = json!({"dh": dh, "base": base});
            if rng.chance(0.2) {
                let axes: Vec<Value> = (0..n).map(|_| json!(random_unit(rng))).collect();
                f["axes"] = json!(axes);
            }
            f
        })
        .collect();
    json!({"name": "random", "fingers": fingers})
}

/// A random scene that the format accepts: every size consistent with the hand.
fn random_valid_scene(rng: &mut Rng) -> Value {
    let hand = if rng.chance(0.7) {
        json!({"model": *rng.pick(&syngrasp::hands::BUILTIN_NAMES)})
    } else {
        random_custom_hand(rng)
    };
    let model =
        syngrasp::grasp::resolve_hand(&Scene::from_value(&json!({"version": 1, "hand": hand})).unwrap().hand).unwrap();
    let nq = model.nq();
    let nf = model.fingers.len();
    let q: Vec<f64> = model
        .limits
        .iter()
        .map(|&(a, b)| match rng.below(6) {
            0 => 0.0,
            1 => a,
            2 => b,
            3 => (rng.unit() - 0.5) * 100.0,
            _ => a + (b - a) * rng.unit(),
        })
        .collect();
    let mut doc = json!({"version": 1, "hand": hand, "q": q});
    if rng.chance(0.3) {
        doc["pose"] = random_pose(rng, 1000.0);
    }
    // Contacts: fingertips, links (alpha 0 and 1 included), repeats, every type.
    let nc = match rng.below(10) {
        0 => 0,
        1 => 1,
        2 => 1 + rng.below(20),
        _ => 2 + rng.below(4),
    };
    let types = ["hard_finger", "soft_finger", "complete"];
    let contacts: Vec<Value> = (0..nc)
        .map(|_| {
            let f = rng.below(nf);
            let t = *rng.pick(&types);
            if rng.chance(0.5) {
                json!({"finger": f, "tip": true, "type": t})
            } else {
                let link = rng.below(model.fingers[f].n_joints());
                let u = rng.unit();
                let alpha = *rng.pick(&[0.0, 1.0, 0.5, u]);
                json!({"finger": f, "link": link, "alpha": alpha, "type": t})
            }
        })
        .collect();
    doc["contacts"] = json!(contacts);
    // The number of distinct contacts (repeats are dropped) and constrained components.
    let scene = Scene::from_value(&doc).unwrap();
    let mut distinct: Vec<syngrasp::scene::ContactSpec> = vec![];
    for c in &scene.contacts {
        let norm = |c: &syngrasp::scene::ContactSpec| match c.place {
            syngrasp::scene::ContactPlace::Tip => (c.finger, model.fingers[c.finger].n_joints() - 1, 1.0, c.kind),
            syngrasp::scene::ContactPlace::Link { link, alpha } => (c.finger, link, alpha, c.kind),
            syngrasp::scene::ContactPlace::Named { .. } => unreachable!("the generator makes finger contacts"),
        };
        if !distinct.iter().any(|d| norm(d) == norm(c)) {
            distinct.push(c.clone());
        }
    }
    let nl: usize = distinct.iter().map(|c| c.kind.components()).sum();
    // Object: through the contacts (centre, normals) or a solid.
    doc["object"] = match rng.below(4) {
        0 => json!({"center": null, "normals": null}),
        1 => json!({"center": [(rng.unit() - 0.5) * 100.0, (rng.unit() - 0.5) * 100.0, rng.unit() * 100.0]}),
        // One normal per listed contact (repeats included).
        2 => json!({"normals": (0..nc).map(|_| json!(random_unit(rng))).collect::<Vec<_>>()}),
        _ => {
            let shape = *rng.pick(&["sphere", "cube", "cylinder"]);
            let size = match shape {
                "sphere" => json!(1.0 + rng.unit() * 50.0),
                "cube" => json!([1.0 + rng.unit() * 50.0, 1.0 + rng.unit() * 50.0, 1e-6 + rng.unit() * 50.0]),
                _ => json!([1.0 + rng.unit() * 50.0, 1e-6 + rng.unit() * 100.0]),
            };
            let center = [(rng.unit() - 0.5) * 100.0, (rng.unit() - 0.5) * 100.0, rng.unit() * 100.0];
            json!({"shape": shape, "center": center, "size": size, "rotation": random_rotation(rng)})
        }
    };
    // Synergies: identity, Santello (paradigmatic), or a random matrix (rank-deficient,
    // zero columns included).
    let nz = match rng.below(3) {
        0 if doc["hand"]["model"] == json!("paradigmatic") => {
            doc["synergies"] = json!("santello");
            15
        }
        1 => {
            let nz = 1 + rng.below(nq.min(6));
            let zero_col = rng.chance(0.2).then(|| rng.below(nz));
            let s: Vec<Value> = (0..nq)
                .map(|_| {
                    json!((0..nz).map(|j| if Some(j) == zero_col { 0.0 } else { rng.unit() - 0.5 }).collect::<Vec<_>>())
                })
                .collect();
            doc["synergies"] = json!(s);
            nz
        }
        _ => nq,
    };
    doc["stiffness"] = json!({
        "contact": random_stiffness(rng, nl),
        "joint": random_stiffness(rng, nq),
        "synergy": random_stiffness(rng, nz),
    });
    if rng.chance(0.5) {
        doc["load"] = json!((0..6).map(|_| (rng.unit() - 0.5) * 10.0).collect::<Vec<_>>());
    }
    if rng.chance(0.5) {
        doc["dzr"] = json!((0..nz).map(|_| (rng.unit() - 0.5) * 0.2).collect::<Vec<_>>());
    }
    if rng.chance(0.3) {
        let fmin = rng.unit() * 2.0;
        doc["friction"] = json!({"mu": 0.05 + rng.unit(), "fmin": fmin, "fmax": fmin + 0.1 + rng.unit() * 50.0});
    }
    doc
}

#[test]
fn fuzz_valid_scenes() {
    let mut stats = Stats::new("valid scenes");
    let mut rng = Rng::new(5);
    let mut unwarned: BTreeMap<String, usize> = BTreeMap::new();
    let mut unwarned_example: BTreeMap<String, String> = BTreeMap::new();
    let n = iters() / 10;
    for _ in 0..n {
        let doc = random_valid_scene(&mut rng);
        let text = doc.to_string();
        stats.ran += 1;
        let show = || text.clone();
        match stats.timed(&show, || guarded(|| Scene::from_value(&doc).and_then(|s| analyze(&s).map(|r| (s, r))))) {
            Err(p) => stats.problem(format!("panic: {p}"), &text),
            Ok(Err(e)) => {
                // The one refusal of a well-formed scene: a soft-finger or complete contact
                // needs its normal, undefined for a contact at the object centre.
                if !e.to_string().contains("needs a defined normal") {
                    stats.problem(format!("a valid scene is rejected: {e}"), &text);
                }
                stats.rejected(&e, &text);
            }
            Ok(Ok((scene, report))) => {
                stats.accepted += 1;
                check_accepted(&scene).into_iter().for_each(|p| stats.problem(p, &text));
                let r: Value = serde_json::from_str(&report.to_json()).unwrap();
                // Undefined values are null with a warning.
                for (k, x) in r.as_object().unwrap() {
                    if k != "warnings" && x.to_string().contains("null") && r["warnings"].get(k).is_none() {
                        *unwarned.entry(k.clone()).or_default() += 1;
                        unwarned_example.entry(k.clone()).or_insert_with(|| text.clone());
                    }
                }
            }
        }
    }
    for (k, count) in &unwarned {
        let e = &unwarned_example[k];
        stats.problem(format!("'{k}' holds a null without a warning in {count} reports"), e);
    }
    stats.finish();
}

// ---------------------------------------------------------------------------------------
// Share links
// ---------------------------------------------------------------------------------------

const B64: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_";

fn random_text(rng: &mut Rng, len: usize) -> String {
    const EXTRA: &[char] = &['#', '.', '=', '+', '/', ' ', '%', '\n', '\0', 'é', '💥', '\u{feff}', 's', '1'];
    (0..len).map(|_| if rng.chance(0.8) { B64[rng.below(64)] as char } else { *rng.pick(EXTRA) }).collect()
}

fn random_bytes(rng: &mut Rng, len: usize) -> Vec<u8> {
    (0..len).map(|_| rng.next_u64() as u8).collect()
}

fn fragment_of(payload: &[u8]) -> String {
    format!("{}{}", share::PREFIX, share::base64url_encode(payload))
}

/// One random edit of a fragment's text (on chars, so the result stays a `str`).
fn mutate_text(rng: &mut Rng, s: &str) -> String {
    let mut c: Vec<char> = s.chars().collect();
    match rng.below(7) {
        0 if !c.is_empty() => {
            let i = rng.below(c.len());
            c[i] = B64[rng.below(64)] as char;
        }
        1 => c.truncate(rng.below(c.len() + 1)),
        2 => {
            let i = rng.below(c.len() + 1);
            c.insert(i, B64[rng.below(64)] as char);
        }
        3 if !c.is_empty() => {
            c.remove(rng.below(c.len()));
        }
        4 => {
            let i = rng.below(c.len() + 1);
            let extra = {
                let len = 1 + rng.below(5);
                random_text(rng, len)
            };
            c.splice(i..i, extra.chars());
        }
        5 if c.len() > 4 => {
            // Duplicate a chunk.
            let a = rng.below(c.len());
            let b = (a + 1 + rng.below(16)).min(c.len());
            let chunk: Vec<char> = c[a..b].to_vec();
            c.splice(b..b, chunk);
        }
        _ => {
            let i = rng.below(c.len() + 1);
            c.insert(i, *rng.pick(&['=', '#', '.', ' ', 'é']));
        }
    }
    c.into_iter().collect()
}

#[test]
fn fuzz_share_links() {
    let mut seeds: Vec<Scene> = reference_scenes().iter().map(|v| Scene::from_value(v).unwrap()).collect();
    seeds.extend(hand_written_scenes().iter().map(|v| Scene::from_value(v).unwrap()));
    let fragments: Vec<String> = seeds.iter().map(share::encode_fragment).collect();
    let texts: Vec<String> = seeds.iter().map(|s| s.to_json()).collect();
    let mut stats = Stats::new("share links");
    let mut rng = Rng::new(2);
    let mut by_kind = [0usize; 7];
    let mut mutated_accepted = 0;
    let n = 10 * iters();
    for i in 0..n {
        let kind = i % 7;
        let input: String = match kind {
            // Random strings, with or without the prefix.
            0 => {
                let body = {
                    let len = rng.below(300);
                    random_text(&mut rng, len)
                };
                match rng.below(4) {
                    0 => body,
                    1 => format!("#{body}"),
                    2 => format!("{}{body}", share::PREFIX),
                    _ => format!("#{}{body}", share::PREFIX),
                }
            }
            // Edits of valid fragments.
            1 => {
                let mut f = rng.pick(&fragments).clone();
                for _ in 0..1 + rng.below(3) {
                    f = mutate_text(&mut rng, &f);
                }
                f
            }
            // Valid base64url of random bytes.
            2 => {
                let len = rng.below(600);
                fragment_of(&random_bytes(&mut rng, len))
            }
            // Valid deflate streams of random bytes or random text.
            3 => {
                let data = if rng.chance(0.5) {
                    let len = rng.below(400);
                    random_bytes(&mut rng, len)
                } else {
                    {
                        let len = rng.below(400);
                        random_text(&mut rng, len)
                    }
                    .into_bytes()
                };
                fragment_of(&miniz_oxide::deflate::compress_to_vec(&data, 1 + rng.below(9) as u8))
            }
            // Valid deflate streams of edited scene JSON (reaching the scene parser).
            4 => {
                let mut t = rng.pick(&texts).clone();
                if rng.chance(0.5) {
                    let mut v: Value = serde_json::from_str(&t).unwrap();
                    mutate(&mut rng, &mut v);
                    t = v.to_string();
                } else {
                    t = mutate_text(&mut rng, &t);
                }
                fragment_of(&miniz_oxide::deflate::compress_to_vec(t.as_bytes(), 6))
            }
            // Bit flips and truncations inside a valid deflate stream.
            5 => {
                let mut packed = miniz_oxide::deflate::compress_to_vec(rng.pick(&texts).as_bytes(), 9);
                for _ in 0..1 + rng.below(3) {
                    match rng.below(3) {
                        0 if !packed.is_empty() => {
                            let i = rng.below(packed.len());
                            packed[i] ^= 1 << rng.below(8);
                        }
                        1 => packed.truncate(rng.below(packed.len() + 1)),
                        _ => {
                            let i = rng.below(packed.len() + 1);
                            packed.insert(i, rng.next_u64() as u8);
                        }
                    }
                }
                fragment_of(&packed)
            }
            // A valid fragment, unchanged.
            _ => rng.pick(&fragments).clone(),
        };
        by_kind[kind] += 1;
        stats.ran += 1;
        let show = || input.clone();
        match stats.timed(&show, || guarded(|| share::decode_fragment(&input))) {
            Err(p) => stats.problem(format!("panic: {p}"), &input),
            Ok(Err(e)) => {
                if kind == 6 {
                    stats.problem(format!("a valid fragment is rejected: {e}"), &input);
                }
                if let Error::Parse { message } = &e {
                    if !message.starts_with("share link:") {
                        stats.problem(format!("a parse error that does not name the share link: {message}"), &input);
                    }
                }
                stats.rejected(&e, &input);
            }
            Ok(Ok(scene)) => {
                stats.accepted += 1;
                if kind != 6 && kind != 4 {
                    mutated_accepted += 1;
                }
                // A decoded scene encodes to a link that decodes to the same scene.
                match guarded(|| share::decode_fragment(&share::encode_fragment(&scene))) {
                    Ok(Ok(back)) if back == scene => {}
                    Ok(Ok(_)) => stats.problem("a decoded scene does not round-trip".into(), &input),
                    Ok(Err(e)) => stats.problem(format!("a decoded scene's own link is rejected: {e}"), &input),
                    Err(p) => stats.problem(format!("panic re-encoding: {p}"), &input),
                }
                // And it can be analysed without a panic (the edited scenes of kind 4 are
                // analysed by fuzz_scenes already, the valid links are the seeds).
                if kind != 4 && kind != 6 {
                    if let Err(p) = guarded(|| analyze(&scene).map(|_| ())) {
                        stats.problem(format!("panic analysing a decoded scene: {p}"), &input);
                    }
                }
            }
        }
    }
    eprintln!(
        "fuzz share links: by kind (random text, edited links, random bytes, random deflate, deflated edited scenes, corrupt deflate, valid): {by_kind:?}; {mutated_accepted} accepted among random/edited/corrupt links"
    );
    stats.finish();
}

#[test]
fn share_link_bounds() {
    // A zip bomb: 2 MB of spaces compress to a few kB.
    let bomb = miniz_oxide::deflate::compress_to_vec(&vec![b' '; 2 << 20], 9);
    let e = share::decode_fragment(&fragment_of(&bomb)).unwrap_err();
    assert!(e.to_string().contains("larger than"), "{e}");
    // A link longer than the limit is refused before decoding.
    let long = format!("{}{}", share::PREFIX, "A".repeat(syngrasp::limits::MAX_LINK_CHARS + 1));
    let e = share::decode_fragment(&long).unwrap_err();
    assert!(e.to_string().contains("at most"), "{e}");
    // Deeply nested JSON inside a link.
    let deep = format!("{}{}", "[".repeat(100_000), "]".repeat(100_000));
    let e =
        share::decode_fragment(&fragment_of(&miniz_oxide::deflate::compress_to_vec(deep.as_bytes(), 6))).unwrap_err();
    assert!(e.to_string().starts_with("share link:"), "{e}");
    // Not UTF-8.
    let e = share::decode_fragment(&fragment_of(&miniz_oxide::deflate::compress_to_vec(&[0xff, 0xfe, b'{'], 6)))
        .unwrap_err();
    assert!(e.to_string().contains("UTF-8"), "{e}");
    // Empty, prefix only, wrong prefix, padding.
    for f in ["", "#", "s1.", "#s1.", "s2.AAAA", "s1.====", "s1.A", "#s1.%41"] {
        let e = share::decode_fragment(f).unwrap_err();
        assert!(e.to_string().starts_with("share link:"), "{f}: {e}");
    }
}

/// Every double survives a share link exactly (`serde_json` without its `float_roundtrip`
/// feature parses about one random double in eight to a neighbouring one).
#[test]
fn share_link_round_trips_floats_exactly() {
    let mut rng = Rng::new(3);
    let base = Scene::from_value(&json!({"version": 1, "hand": {"model": "paradigmatic"}})).unwrap();
    let mut bad = vec![];
    for _ in 0..200 {
        let mut s = base.clone();
        s.q = Some((0..20).map(|_| rng.unit() * 3.0 - 1.5).collect());
        let back = share::decode_fragment(&share::encode_fragment(&s)).unwrap();
        if back != s {
            let (a, b) = (s.q.as_ref().unwrap(), back.q.as_ref().unwrap());
            let i = (0..20).find(|&i| a[i] != b[i]).unwrap();
            bad.push(format!("{:?} -> {:?}", a[i], b[i]));
        }
    }
    assert!(bad.is_empty(), "{} of 200 scenes changed, e.g. {}", bad.len(), bad[0]);
}

// ---------------------------------------------------------------------------------------
// Custom hands
// ---------------------------------------------------------------------------------------

fn builtin_hand_documents() -> Vec<Value> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src/hands/data");
    syngrasp::hands::BUILTIN_NAMES
        .iter()
        .map(|n| serde_json::from_str(&std::fs::read_to_string(dir.join(format!("{n}.json"))).unwrap()).unwrap())
        .collect()
}

/// The built-in hand documents reduced to the keys a custom hand may have.
fn strict_copy(doc: &Value) -> Value {
    let fingers: Vec<Value> = doc["fingers"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| json!({"name": f["name"], "dh": f["dh"], "base": f["base"]}))
        .collect();
    json!({"name": doc["name"], "fingers": fingers, "joint_limits": doc["joint_limits"]})
}

#[test]
fn fuzz_custom_hands() {
    let builtins = builtin_hand_documents();
    let mut seeds = custom_hands();
    seeds.extend(builtins.iter().map(strict_copy));
    for s in &seeds {
        syngrasp::hands::parse_hand(s, "hand", true).unwrap_or_else(|e| panic!("seed hand rejected: {e}"));
    }
    let mut stats = Stats::new("custom hands");
    let mut analysed = 0;
    let mut rng = Rng::new(4);
    let n = iters();
    for i in 0..n {
        let strict = i % 4 != 3;
        let mut doc = if strict { seeds[i % seeds.len()].clone() } else { builtins[i % builtins.len()].clone() };
        for _ in 0..edits(&mut rng) {
            mutate(&mut rng, &mut doc);
        }
        stats.ran += 1;
        let text = doc.to_string();
        let show = || doc.to_string();
        match stats.timed(&show, || guarded(|| syngrasp::hands::parse_hand(&doc, "hand", strict))) {
            Err(p) => stats.problem(format!("panic: {p}"), &text),
            Ok(Err(e)) => {
                if !e.path().is_some_and(|p| p.starts_with("hand")) {
                    stats.problem(format!("an error that does not name a hand field: {e:?}"), &text);
                }
                stats.rejected(&e, &text);
            }
            Ok(Ok(model)) => {
                stats.accepted += 1;
                if model.limits.len() != model.nq() {
                    stats.problem("limits do not match nq".into(), &text);
                }
                if !strict {
                    continue;
                }
                // Analyse a grasp with the hand: a random posture, a tip contact per finger.
                let q: Vec<f64> = (0..model.nq()).map(|_| rng.unit() * 2.0 - 0.5).collect();
                let contacts: Vec<Value> =
                    (0..model.fingers.len()).map(|f| json!({"finger": f, "tip": true})).collect();
                let scene = json!({"version": 1, "hand": doc, "q": q, "contacts": contacts});
                let outcome = guarded(|| Scene::from_value(&scene).and_then(|s| analyze(&s)).map(|r| r.to_json()));
                match outcome {
                    Err(p) => stats.problem(format!("panic analysing the hand: {p}"), &scene.to_string()),
                    Ok(Err(e)) => stats.problem(format!("an accepted hand fails in a scene: {e}"), &scene.to_string()),
                    Ok(Ok(_)) => analysed += 1,
                }
            }
        }
    }
    eprintln!("fuzz custom hands: {analysed} accepted hands analysed in a grasp");
    stats.finish();
}

// ---------------------------------------------------------------------------------------
// Regressions found by the fuzzers in files outside this test's reach
// ---------------------------------------------------------------------------------------

/// nalgebra's `try_symmetric_eigen` can return NaN and infinite eigenvalues for a finite,
/// well-scaled symmetric matrix (dimforge/nalgebra#379): here a 17 x 17 matrix that is
/// zero but for a 5 x 5 positive semi-definite block (entries as bit patterns). It was
/// reduced from `Gamma.urb' Gamma.urb` of a valid human24 scene found by `fuzz_valid_scenes`
/// (`SYNGRASP_FUZZ_ITERS=50000 SYNGRASP_FUZZ_SEED=11`, release). `math::symmetric_eigen`
/// then sorts the NaNs with `partial_cmp(..).unwrap_or(Equal)`, which is not a total
/// order, and the standard sort panics ("user-provided comparison function does not
/// correctly implement a total order"), so `analyze` panics in the kinematic
/// manipulability (`manipulability::principal` -> `is_definite` or
/// `generalized_symmetric_eigen` -> `symmetric_eigen`).
#[test]
fn symmetric_eigen_of_a_finite_matrix_does_not_panic() {
    const BLOCK: [[u64; 5]; 5] = [
        [0x3d22e7ba589cbef9, 0x3e25fa9b5de83646, 0xbe58fe9f8adaf011, 0x3e23fbc1cbd5b6c5, 0x3e84563a46aa9d76],
        [0x3e25fa9b5de83646, 0x3fefd3fa8e699c13, 0x3f829052d75fb208, 0xbf598b04734576fd, 0x3f4ea85f1c144006],
        [0xbe58fe9f8adaf011, 0x3f829052d75fb208, 0x3fed254c01f9359e, 0x3f8db1207a82c978, 0xbfb5c84fd4172579],
        [0x3e23fbc1cbd5b6c5, 0xbf598b04734576fd, 0x3f8db1207a82c978, 0x3fefe6b03fac8cf5, 0x3f86010b1bc9430e],
        [0x3e84563a46aa9d76, 0x3f4ea85f1c144006, 0xbfb5c84fd4172579, 0x3f86010b1bc9430e, 0x3fe7d1667f195614],
    ];
    const POS: [usize; 5] = [0, 14, 16, 3, 1];
    let mut a = syngrasp::math::Mat::zeros(17, 17);
    for i in 0..5 {
        for j in 0..5 {
            a[(POS[i], POS[j])] = f64::from_bits(BLOCK[i][j]);
        }
    }
    let r = guarded(|| syngrasp::math::symmetric_eigen(&a));
    match r {
        Err(p) => panic!("symmetric_eigen panicked: {p}"),
        Ok(Some((vals, _))) => assert!(vals.iter().all(|v| v.is_finite()), "non-finite eigenvalues {vals:?}"),
        Ok(None) => {} // refusing is fine; the report then says the matrix is singular
    }
}

/// The same NaN eigenvalues reached from a scene: a valid human24 grasp (three contacts,
/// full contact and synergy stiffness matrices) found by `fuzz_valid_scenes`
/// (`SYNGRASP_FUZZ_ITERS=40000 SYNGRASP_FUZZ_SEED=21`, release) and reduced; carried as a
/// share link. `syngrasp analyze` on it panics (exit 101) in
/// `report::analyze -> manipulability::kinematic -> principal -> math::symmetric_eigen`.
#[test]
fn kinematic_manipulability_of_a_valid_scene_does_not_panic() {
    const LINK: &str = concat!(
        "s1.bZrrjh3HDYTfZX9LwvS9W69iGIGirGMl9sqwNgEMw--ejzPkrLpO4At0NGdmusliVZF9_nz6_PXl9dPn129PH3_48-nTL7_9_",
        "Onp4_GhvXv66cvLP59_f_qY3j398uXl3-cfXv_47fnp49O3rz-9_s2v__Xuz_urlW98-e3p4-vv_3m-v_z566-__fL8-nx-01-QP",
        "hxvLyjxgvp_7vnx3dPPn17-8fTxz6dfv_7j-Rcu_vyfXz-95Mrznr7-_V_Pn1_t4ufnl1d72A91fSjH0VZ7l9eHo6ejlXf1Qyq15",
        "PUjt3x7_fLTTy_P376dd12b57Yf0mg599nbPI6D5eVecj5WLen8mI7aW-65zPPj-5yOdPRSVj8_tz7mnL2Mdn7sa43VRunX1bRy4",
        "8uz1-vjSCnXsfL1pprnminVvM6LtVauzyNfL-p1Zu7N83pU77mmWfO4lsVza-0lzWtZrG5yO6-61syyUi1lXI9KmTXXddTzvT---",
        "0H3OGrPKefUD7-hEJGR51GuTS5W1fj_udA8SmtzZiJgbyYacxSedi2ztDKJZ_Mndx5bRj2u8LwveQzbwbi-Xfpqs9TFAu3BxyRCR",
        "2vXl9McYx61zeu7dfDWY6V2rWnk1MYauazIGleLrfl8Ue0zFTbc6rVjTaPsMBU-9DzWchCwQt5di6-bpY1j8Pjk-0gLwNTh--qkj",
        "aeP4WuxSI742JbBK9_Psggt9tFqIKqTqpTKlej3fLePPlue10rPVc6V_eugiVX27kBohCRPshe5Jumt1naFiZ0_IHZP5r7RZA9fg",
        "Mzj8L4c_UiTiykCAbRTWc0Xm2YpreYayJmsuxKK2q6v25XSVvfI1JS6FUgs1r6a-Dt_upUgMKwrR21VIuXPKlwCyMXxwBJzAuLjy",
        "mDPB-AqXojsWypzR-1jQvd9sgF4YdaIQ6NGpyE3WOBoM9VjxrbzaGMmguKPWzyP4jxKsY-TlB-FpDgN5DQOQ-8Vw9mTIa85Sdj-o",
        "IlxvalS4A0Ku2IAPnsh4d0vVmAPnZTqexb6kdpU1GoyZZOGUGC3SvUYwBmWyJW9ZNYgnHX5w2pdvZPp6ptM8Eud9XDYtiNloDHH9",
        "bmRnrwmYbs-wm3cS8lf4QediQJyoszkbfbBC0_QUC-srJfItLCsUNBemw-AlUzqJlsjOaWTsCviEBRkCU_73QQzLZgmXTFAgHJJd",
        "bYg3grDs4_r5bMgRyD6KLauBvVTd83pLbfFswGOy87g22m5KBE--G2xmhmb3rVEiFYo6KEsd7hKKmWTkHNfxLjX4MZ2onXli2ihV",
        "oDoiSSeRyWexTHHoti-4f8K_ipr2acLnwjgQV7reTWzIa4d1QUQam-FNfdA966XqiVKs0I9UpIKV8nktsdEXChXow6PJjQ0OxSd3",
        "tSB_-BtL4VVCvoTZZdO_IBZ_5yX4ZFXzahS0pN68ZWgU6PC4ivUWpzBLpoqJ0KxSj1SlQpYzabsFJkhf2sWj4Tx2MRGlBLJ5to8U",
        "ogsjGvkNONtqaVqRsZRiDOb7NVxZdkwabvCZsolFkj8wYNwipoIzSoDaXEqcjWrslfTITio36Aw6UF164jN481IGdztlGZsTSDvN",
        "BVEPjnfmQW1KyOIfHd7YoXUIuyyKXoiTLtx0F6dO2w1mbI_ontMI17PHiaEtZrCOHEOA0524JTWkynV6MHvedrjYr9iZ8XrqQfaj",
        "cEumKIkwrLKQA-1qZCVLOouB2uaZ6QjybBMa7HuVpJt0t5-UlDCVGBEw5rtrl0crRo99T-7MxDFFDXZiVYJSOpSkCqZlC1yH8rRT",
        "gtxPbtBqyzrvpunDfQ4uQ3fOhNx7eJlxeGJ-dlMgcilSIkyrBDPXosCVc2h7g_HZZCr8ea8ECWKJERLmi_pTNSvi40Vh6feR22Ba",
        "qZqiVCs0I5UpcB1y6RskyhArWQyX3j7keb92x8vz7__84-rwwYgdRm5evnyEEiqxWuB4lqQtyMKh5oNCo6Jzkdq8u4gm_UspZ46T",
        "f3hTEZxV9-M5RComn0DeIIzgNe9NAQwAU8-UzkaFQNsqteX6QZxX17b3NlWST0IG5IAj0cYMszWMkuR3a0gVfRZidbqzBugOagLT",
        "yMA4L5TWQJUnXhSUk4UMFS1W4cDlhwepGZeH6dlASEcJYigI4VUwpXjwyisOU-cnc8WX9PBZsThZAAdmoka6VpboepZao7ww2jWD",
        "IUqwgvUa5_3_ANG6uhedclnz8Xw5tVBaRGRkXq4KgBJJqN5rdZ0k6EQsmzWZlJNblshKfBvNvXaGh4Wgi3eoGTTPPT7FnyKpwDP3",
        "EKhca2E3H0VlUkOzx7ujDnpKhREUL85JDMAM7w7-tpqdxqoMAhCAtDdX0-ouqcVioQ42QN6mBVBsQQ58yfysaIQ8ZIE9lguS6de9",
        "bcxCXq3TH6XB70vMyE2v3D9L6a9WNsIxGGmj2DV62UwHXDoIbbEkAQEJ5QzP1DMqTrA2GxzsD1oWtb43jE2K2nToenYs4xm6xkdq",
        "BMyn2MctyWzbd411aycqLISgjgMRy0ch9mLdHYfHnM8WjrNpqekkI3eIiww9rL6T9198cYUAmQJMRTNTmsK6zq4lRDgIhxprDNZz",
        "d1GuFpv7BSFFvPvnf1sUgk-YmE4L0v2uGm6G9EYvfp1Vn4KTnyfppNsLrc7hMnMJyIdUxjrUql2Bw_RmiYbUb9suhraoh0YOPSb8",
        "o3EBl1_O-52jfTR5EaMU4PJcop-eJz1nWOpRBwmGiPkqqHI1TQ3rJoQsvCFIHmPMkKAheN5YRYIUx02g7m-DY6GtVqtXw77sNeO6",
        "GFxeIs77fP5LNI7Vo15qPXwIN0JtSI2ZhCdtYBoOfuAm5aqTYhLgJ62AJwQ4QsMI1tr2IY_G73GGNtyXDQPK86Ye_AMnlRzyVED3",
        "RoLimB4AE_Oq1671CbVAXK-25WB7x4Ro5NQ7rj9wy54D3z8QBUCZAlxNgfLX5R5p4DKtmbX7UiypaLyXtEUroE0kJ_ySXDRQ1mLV",
        "PCZyUeVxRwa5Rq2CyRW60c9J4Rg0qdEQ2FVD6uWaGuzrbFHjlghoeuWcu_frd-q1VkNp2zkDnfcvhMcmtHwlIIyUppj-tesYnv0u",
        "Tx8WEXdNUMFQ-UtRkriK0T0Hvh4Z4sdxhJh6A5pgV9dCayDRSFrDFsGWrlsNh-E2kzP5rxVya4C5-tNvBUgzeQNNbaSJw3nbkiBt",
        "OebtXCJ4JK_uhIwDTgs63IsZJ7ksXTXWuAOnXUXuNN0sMw2S7gl2gLrF0d4aGJEr3SzEKvOb7YWhkzNEtx8lottNbdTp6N8d27iK",
        "kTuhI2VJxTCEmEA2CjBllOc9yDxtfUVBysmGiVwRV6b9cj9LjdrplmLEwvtcRk1e_WxMpiPtd1tPYYCKsru7QuVan9xm75izBi9Z",
        "WHhpLb6PorJH8wTER822D3L_9oVTdOyJjAkh4TN02y5AV20bSnddnVaG0G_7wFXb6zObbcUD4q3k7GyxA5ijTDpOoExYnSJyWJfp",
        "bo2TvwrT_d2jAVO4z-fUbMLDG0UMtnAEpDLmIXRwFAtb1YHMuSf4BSrIhv8hR1dpnvURI3Ww0b-ViYuhcXsZLkJixhQPsv7UUsAj",
        "FCDRKxXG_RMbvmaTdny7PdwXtoP9cbi2tRTiN4JEStPKIq3EJ9zNEggDEU3tcjfzUhwXDO9VZsdpOBB4mhj4JJNUKZLJ53fQfwdC",
        "N1G7-muHtZrw6ZAvOlQ50U96MsQOd2ws2Si0wxjl7BSt7BAHAdS5jbNCUmHT3jw7G5EZzPX45k1BpfuTjoPNcXi2MRO7DonJKwUI",
        "QCW6OKdjevScA9EWZkNHGEN8X6nZarB4TZ4GXWG88QdmPq7vHei2c2ypejRcZkz-icIhVS0GapnRoJKHReDvLfB8WHuPgKMiRmEu",
        "AWlGEGQE69qoA7t1SN6VlKHS0Uo0z3q2Dto7e6k81BXLJ5N3YRonRLxThOCYQlyNma008EUs0tEDxq4PfCZ_iOI2U4a7Fhhxnk60",
        "e7UQBAa2CJf5QTqWfnpXKcdrnmfmextfbpBo5bMl_jC-zCH2CLB9RxQp1VvorWVtXsUipzTrhHnu_HUOcXWQmt7J52HGGNxbGooR",
        "O2Ei5UoBMkS5GRUiWJFDrI95RqChJ-zviYmX8AA_1eLE70Jq5ko786Bkk1IyJePCnG5EFJzC372S7DDfQ5RCDJlFDM8m-mXGYNFX",
        "k0TCpfXGEM2G_Qf6x5WyyhIphQPLbR0d9p9iC8W1yaWQgRvJ2MlC8GxhNjYb_De-Vbv3IcGeoWZeFY82njzIy2d0IjDeja0TJNie",
        "kgS-H-5d43zat3HL3ZwsOwsKoJMnzNoSqNX4CrXcjjsYeeTdraT4lcM-7xNR0H7mEIaaO3vpPNQYyy27cFV7JKnlPzAFoJkCTPFZ",
        "R3f2Z85Adh3S_IZZgFZyWYo0XrMapp393eQ8rAqrN7e0-dQFO2eU5XzuCLFLBDrm-wM1dWFaq75uz4Gn0YK1-VBLOz7WFMnbjoOk",
        "kmFNtLS4u0NiLpj8W7iLET4lJKFLhTKe4wzQtQNaiEHrD9bD-E_yFg2uG3R_puCQqBv02rD3YwTft5SrjOlyP00a-AeBmvTrKe6X",
        "QcVQwuQV_SdOjeWieY-bZNB0D6meOifpb_T7kO9sVg3cRYqeQ-ErGQhMJYQ23DOzHf8AM2U4YBR1z1XPDAR_dT4i98tnyTZZ3t2t",
        "mWz14AOvbYdiUTHB0fSuc4eDiwbrI4b5Dqd18GxDDVl4KbzIJlTSB-tTZ50IOqQxcGJsxDVU0ZWrtiBrDEGpCZZvX93RmGnDDlmt",
        "6TTfk5VenSz8KDJ3rXSZcNYljuXn2oZ25Z1z_mxHesY6W6G9AREp_M6Odax5sPcTQdCOrCQdnrv9aQTUae8W7jdXajuCSELXyiSN",
        "cpGGJiD8_dG1-l9Mtub_PQxIURQyO2ok3lo3EBA1aq9WK-yrh8zYRym0eZN5_s5k56B7ON5mRzrYFMnbjIRknmFdtPS7Ekvoi75w",
        "cKJuxDZE1YWulAk7zFOyKEZo3sf_GFClTGuwELbbx9weF6i56l79m3iLGn4Lia7zvj3ozw9Zno8AtnH8zI91rHmPnXTmZAMLB476",
        "r3he2hFdpusDk6shUifcLKwxQOQJcjI_Dm2m8c9VLcwlBHqhNrDL_fPfadNEqv17B72_chUDvP0nEnOQGREr7NjHW3K5E3GQjK20",
        "KZa-72HXmS3yeLf1F-o8gkpC1kIkB9izK3Hsh-kxI8qzBLk6M9ZENxb_ed350nFdi6tJ6Z6mKcHTXIQoiP6fYCs402ZvclwSCcXD",
        "z313vBJLyImWTycmIsH5dsZeScLQbEG-Pw11LDfr3onCAMe-buA7yf_eii9n5fqSZ6cNOkZiIzoZYAsw02ZvuloSIcW0lFLs6ddi",
        "Lpk8W_qLUT0hJCVKQTFEmPKjZvrOI3h-buWv949_ff5929fvr48fUx__Q8",
    );
    let scene = share::decode_fragment(LINK).unwrap();
    match guarded(|| analyze(&scene).map(|r| r.to_json())) {
        Err(p) => panic!("analyze panicked: {p}"),
        Ok(r) => {
            r.unwrap();
        }
    }
}
