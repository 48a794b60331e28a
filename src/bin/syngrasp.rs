//! `syngrasp`: the command-line tool. `syngrasp analyze SCENE.json` prints the analysis
//! report as JSON (the same report as the page's `window.syngrasp.report()`).
//! `syngrasp plan` runs the grasp planner and `syngrasp close` closes the hand on the
//! scene's solid object (`syngrasp::synthesis`).
//! Exit codes: 0 success, 2 bad input (the message names the field), 1 other failures.

use std::process::ExitCode;

#[cfg(all(feature = "mimalloc", not(target_arch = "wasm32")))]
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

const USAGE: &str = "usage: syngrasp <command> [args]

commands:
  analyze SCENE.json [--pretty]   print the analysis report of a scene as JSON
                                  (SCENE.json may be - for standard input)
      --exact-cones               also the L1 epsilon of exact circular friction cones
                                  (wrench_space.epsilon_exact_cones, to 1e-6 relative)
      --exact-linf                also the L-infinity epsilon found exactly where
                                  epsilon_linf is a bracket (wrench_space.epsilon_linf_exact)
  plan SCENE.json [options]       grasp planner on the scene's hand and solid object: print
                                  every candidate ranked best first, as JSON
      --pregrasps N               random pregrasps (default 10, at most 10000)
      --quality NAME              mev, gii, msvg, dtsc or uot (default gii)
      --seed S                    seed of the pregrasps (default 1)
      --offset toolbox|none       pregrasp offset (default: the hand's)
      --step RAD                  closing step (default 0.1)
      --distance MM               pregrasp distance D (default: the hand's; 0 for a robot
                                  description, whose object starts at its grasp point)
      --pretty                    indented JSON
  close SCENE.json [options]      close the hand from the scene's pose and q on its solid
                                  object and print the scene with the contacts (format v1;
                                  pipe it into `syngrasp analyze -`)
      --step RAD                  closing step (default 0.1)
      --synergy                   close along the scene's first synergy instead
      --pretty                    indented JSON
  batch [IN.jsonl] [options]      JSON Lines: one scene or job per line (IN or standard
                                  input), one record per line in input order (README:
                                  Batch); all cores
      --keys a,b.c                keep only these keys of each result (at most 16 levels deep)
      --jobs N                    worker threads (default: every core; at most 1024)
      --out FILE                  write to FILE instead of standard output
      --resume FILE               skip the ids already in FILE and append to it
      --window N                  lines in flight (default 32 per thread; at most 4096)
  example NAME                    run one of the paper's examples and print its numbers
                                  (tendon, fourbar, writing, mapping, planner)
  bench [--reps N] [--robot]      time the engine (median over N repetitions) and print JSON
                                  (--robot: import and analysis of a robot hand)
  hands                           list the built-in hands and the bundled robot hands
  export-hand NAME --urdf|--mjcf  print a built-in or bundled hand as URDF or MJCF
  help                            this text";

/// A scene file's text (`-`: standard input), read no further than one byte past
/// `limits::MAX_SCENE_BYTES` (so that `/dev/zero` or an endless pipe is refused by size
/// instead of filling the memory); the scene parser names the size.
fn read_input(path: &str) -> Result<String, String> {
    use std::io::Read;
    let cap = syngrasp::limits::MAX_SCENE_BYTES as u64 + 1;
    let mut bytes = Vec::new();
    let read = if path == "-" {
        std::io::stdin()
            .lock()
            .take(cap)
            .read_to_end(&mut bytes)
            .map_err(|e| format!("cannot read standard input: {e}"))
    } else {
        std::fs::File::open(path)
            .and_then(|f| f.take(cap).read_to_end(&mut bytes))
            .map_err(|e| format!("cannot read {path}: {e}"))
    };
    read?;
    if bytes.len() as u64 >= cap {
        let name = if path == "-" { "standard input" } else { path };
        return Err(format!("{name}: the scene is over {} bytes, the most allowed", syngrasp::limits::MAX_SCENE_BYTES));
    }
    String::from_utf8(bytes).map_err(|e| format!("cannot read {path}: not UTF-8 text ({e})"))
}

/// Whether two paths name the same existing file (a path that does not exist yet is no
/// other file).
fn same_file(a: &str, b: &str) -> bool {
    match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
        (Ok(x), Ok(y)) => x == y,
        _ => false,
    }
}

/// Most repetitions of `syngrasp bench` (the default is 300; a million takes hours).
const MAX_BENCH_REPS: usize = 1_000_000;

/// Most worker threads of `syngrasp batch` (each reserves `limits::STACK_BYTES` of stack).
const MAX_JOBS: usize = 1024;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(cmd) = args.first() else {
        eprintln!("{USAGE}");
        return ExitCode::from(2);
    };
    match cmd.as_str() {
        "analyze" => cli_analyze(&args[1..]),
        "plan" => cli_plan(&args[1..]),
        "close" => cli_close(&args[1..]),
        "batch" => cli_batch(&args[1..]),
        "example" => {
            let Some(name) = args.get(1) else {
                eprintln!("error: example needs a name (one of: {})\n{USAGE}", syngrasp::examples::NAMES.join(", "));
                return ExitCode::from(2);
            };
            match syngrasp::examples::run(name) {
                Ok(v) => emit(&format!("{}\n", serde_json::to_string_pretty(&v).unwrap_or_else(|_| v.to_string()))),
                Err(e) => {
                    eprintln!("error: {e}");
                    ExitCode::from(2)
                }
            }
        }
        "bench" => {
            let mut reps = 300usize;
            let mut robot = false;
            let mut it = args[1..].iter();
            while let Some(a) = it.next() {
                if a == "--robot" {
                    robot = true;
                    continue;
                }
                match (a.as_str(), it.next().map(|v| v.parse::<usize>())) {
                    ("--reps", Some(Ok(n))) if (1..=MAX_BENCH_REPS).contains(&n) => reps = n,
                    _ => {
                        eprintln!("error: bench takes --reps N (a whole number from 1 to {MAX_BENCH_REPS})\n{USAGE}");
                        return ExitCode::from(2);
                    }
                }
            }
            let start = std::time::Instant::now();
            let clock = move || start.elapsed().as_secs_f64() * 1000.0;
            let result = if robot {
                syngrasp::bench::robot_benchmarks(&clock, reps, Some(&syngrasp::robot::files::DirFiles))
            } else {
                syngrasp::bench::analysis_benchmarks(&clock, reps).and_then(|mut v| {
                    let p = syngrasp::bench::planner_benchmarks(&clock, (reps / 200).clamp(3, 21))?;
                    if let (Some(o), Some(po)) = (v.as_object_mut(), p.as_object()) {
                        o.extend(po.clone());
                    }
                    Ok(v)
                })
            };
            match result {
                Ok(mut v) => {
                    v["machine"] = machine();
                    emit(&format!("{}\n", serde_json::to_string_pretty(&v).unwrap_or_else(|_| v.to_string())))
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    ExitCode::from(1)
                }
            }
        }
        "hands" => {
            use std::fmt::Write;
            let mut out = String::new();
            for n in syngrasp::hands::BUILTIN_NAMES {
                let _ = match syngrasp::hands::builtin(n) {
                    Ok(h) => writeln!(out, "{n}\t{} fingers\t{} joints", h.fingers.len(), h.nq()),
                    Err(e) => writeln!(out, "{n}\terror: {e}"),
                };
            }
            for (n, format, path, text) in syngrasp::robot::BUNDLED {
                let opts = syngrasp::robot::ImportOptions { file: path, ..Default::default() };
                let _ = match syngrasp::robot::import(format, text, &opts) {
                    Ok(h) => writeln!(
                        out,
                        "{n}\t{} fingers\t{} joints\t{{\"{}\": \"{path}\"}}",
                        h.model.fingers.len(),
                        h.model.nq(),
                        format.key()
                    ),
                    Err(e) => writeln!(out, "{n}\terror: {e}"),
                };
            }
            emit(&out)
        }
        "export-hand" => cli_export_hand(&args[1..]),
        "help" | "--help" | "-h" => emit(&format!("{USAGE}\n")),
        other => {
            eprintln!("error: unknown command '{other}'\n{USAGE}");
            ExitCode::from(2)
        }
    }
}

/// What the benchmark ran on.
fn machine() -> serde_json::Value {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|c| {
            c.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|s| s.trim().to_string())
        })
        .unwrap_or_else(|| "unknown".into());
    serde_json::json!({
        "cpu": cpu,
        "cores": std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1),
        "os": std::env::consts::OS,
        "arch": std::env::consts::ARCH,
        "profile": if cfg!(debug_assertions) { "debug" } else { "release" },
    })
}

/// A flag's value, or an error naming the flag.
fn flag_value<'a>(it: &mut std::slice::Iter<'a, String>, flag: &str) -> Result<&'a str, String> {
    it.next().map(|s| s.as_str()).ok_or_else(|| format!("{flag}: needs a value"))
}

fn parse_flag<T: std::str::FromStr>(v: &str, flag: &str, what: &str) -> Result<T, String> {
    v.parse::<T>().map_err(|_| format!("{flag}: expected {what}, got '{v}'"))
}

/// Writes `text` to standard output through one locked handle. A reader that closes the
/// pipe early (`syngrasp hands | head -3`) ends the output: exit 0, no message.
fn emit(text: &str) -> ExitCode {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: cannot write the output: {e}");
            ExitCode::from(1)
        }
    }
}

fn print_json(v: &serde_json::Value, pretty: bool) -> ExitCode {
    if pretty {
        emit(&format!("{}\n", serde_json::to_string_pretty(v).unwrap_or_else(|_| v.to_string())))
    } else {
        emit(&format!("{v}\n"))
    }
}

fn bad_input(msg: &str) -> ExitCode {
    eprintln!("error: {msg}");
    ExitCode::from(2)
}

/// The scene of a command's file argument, or the exit (code 2, the message naming the
/// field) for a missing argument, an unreadable file or a bad scene.
fn scene_arg(path: Option<String>, cmd: &str) -> Result<syngrasp::Scene, ExitCode> {
    let Some(path) = path else {
        return Err(bad_input(&format!("{cmd} needs a scene file\n{USAGE}")));
    };
    let text = read_input(&path).map_err(|e| bad_input(&e))?;
    let mut scene = syngrasp::Scene::from_json(&text).map_err(|e| bad_input(&e.to_string()))?;
    // Paths in the scene (robot descriptions, mesh objects) are relative to the scene file
    // (standard input: the working directory).
    let dir = match std::path::Path::new(&path).parent() {
        Some(d) if path != "-" => d.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    scene.load_files(&dir).map_err(|e| bad_input(&e.to_string()))?;
    scene.load_meshes_from_dir(&dir).map_err(|e| bad_input(&e.to_string()))?;
    Ok(scene)
}

/// `export-hand NAME --urdf|--mjcf`: a built-in or bundled hand as a description.
fn cli_export_hand(args: &[String]) -> ExitCode {
    let (mut name, mut format) = (None, None);
    for a in args {
        match a.as_str() {
            "--urdf" => format = Some(syngrasp::robot::Format::Urdf),
            "--mjcf" => format = Some(syngrasp::robot::Format::Mjcf),
            other if !other.starts_with("--") && name.is_none() => name = Some(other.to_string()),
            other => return bad_input(&format!("export-hand: unexpected argument {other}\n{USAGE}")),
        }
    }
    let (Some(name), Some(format)) = (name, format) else {
        return bad_input(&format!("export-hand needs a hand name and --urdf or --mjcf\n{USAGE}"));
    };
    let model = match syngrasp::hands::builtin(&name) {
        Ok(m) => m,
        Err(e) => match syngrasp::robot::BUNDLED.iter().find(|b| b.0 == name) {
            Some(&(_, f, path, text)) => {
                let opts = syngrasp::robot::ImportOptions { file: path, ..Default::default() };
                match syngrasp::robot::import(f, text, &opts) {
                    Ok(h) => h.model,
                    Err(e) => return bad_input(&e.to_string()),
                }
            }
            None => return bad_input(&format!("{e} (or a bundled hand: see `syngrasp hands`)")),
        },
    };
    match format {
        syngrasp::robot::Format::Urdf => emit(&syngrasp::robot::export::to_urdf(&model)),
        syngrasp::robot::Format::Mjcf => emit(&syngrasp::robot::export::to_mjcf(&model)),
    }
}

/// A non-flag argument: `cmd`'s one scene file. An unknown `--option` is an error.
fn positional(path: &mut Option<String>, arg: &str, cmd: &str) -> Result<(), String> {
    if arg.starts_with("--") {
        return Err(format!("unknown option {arg}"));
    }
    if path.replace(arg.to_string()).is_some() {
        return Err(format!("{cmd} takes one scene file"));
    }
    Ok(())
}

/// The scene of a parsed command line, or the exit code of the parse error or of reading it.
fn parsed_scene(parsed: Result<(), String>, path: Option<String>, cmd: &str) -> Result<syngrasp::Scene, ExitCode> {
    parsed.map_err(|e| bad_input(&format!("{e} (see `syngrasp help`)")))?;
    scene_arg(path, cmd)
}

/// Prints a command's result, or its error: exit 1 for a numerical failure, 2 for input.
fn finish(result: syngrasp::Result<serde_json::Value>, pretty: bool) -> ExitCode {
    match result {
        Ok(v) => print_json(&v, pretty),
        Err(e @ syngrasp::Error::Numerical { .. }) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
        Err(e) => bad_input(&e.to_string()),
    }
}

/// `syngrasp analyze SCENE.json [--pretty] [--exact-cones] [--exact-linf]`. Every error, the analysis's
/// included, is bad input (exit 2).
fn cli_analyze(args: &[String]) -> ExitCode {
    let mut path = None;
    let mut pretty = false;
    let mut opts = syngrasp::analysis::Options::default();
    let parsed: Result<(), String> = args.iter().try_for_each(|a| match a.as_str() {
        "--pretty" => {
            pretty = true;
            Ok(())
        }
        "--exact-cones" => {
            opts.wrench_space_exact_cones = true;
            Ok(())
        }
        "--exact-linf" => {
            opts.wrench_space_linf_exact = true;
            Ok(())
        }
        s => positional(&mut path, s, "analyze"),
    });
    let scene = match parsed_scene(parsed, path, "analyze") {
        Ok(s) => s,
        Err(code) => return code,
    };
    match syngrasp::report::analyze_with(&scene, &opts) {
        Ok(r) => emit(&format!("{}\n", if pretty { r.to_json_pretty() } else { r.to_json() })),
        Err(e) => bad_input(&e.to_string()),
    }
}

/// `syngrasp plan SCENE.json [--pregrasps N] [--quality NAME] [--seed S] [--offset M] [--step X] [--pretty]`.
fn cli_plan(args: &[String]) -> ExitCode {
    use syngrasp::analysis::quality::QualityIndex;
    use syngrasp::synthesis::{OffsetMode, PlannerOptions};
    let mut opts = PlannerOptions::default();
    let mut path = None;
    let mut pretty = false;
    let mut it = args.iter();
    let parsed: Result<(), String> = (|| {
        while let Some(a) = it.next() {
            match a.as_str() {
                "--pretty" => pretty = true,
                "--pregrasps" => {
                    let n: usize = parse_flag(flag_value(&mut it, a)?, a, "a whole number")?;
                    if n == 0 || n > syngrasp::limits::MAX_PREGRASPS {
                        return Err(format!(
                            "--pregrasps: must be between 1 and {}, got {n}",
                            syngrasp::limits::MAX_PREGRASPS
                        ));
                    }
                    opts.pregrasps = n;
                }
                "--quality" => {
                    let v = flag_value(&mut it, a)?;
                    opts.quality = QualityIndex::parse(v).ok_or_else(|| {
                        format!("--quality: unknown index '{v}' (expected mev, gii, msvg, dtsc or uot)")
                    })?;
                }
                "--seed" => opts.seed = parse_flag(flag_value(&mut it, a)?, a, "a non-negative whole number")?,
                "--offset" => {
                    opts.offset = Some(match flag_value(&mut it, a)? {
                        "toolbox" => OffsetMode::Toolbox,
                        "none" => OffsetMode::None,
                        v => return Err(format!("--offset: expected toolbox or none, got '{v}'")),
                    })
                }
                "--step" => opts.close.step = parse_flag(flag_value(&mut it, a)?, a, "an angle in rad")?,
                "--distance" => opts.distance = Some(parse_flag(flag_value(&mut it, a)?, a, "a length in mm")?),
                s => positional(&mut path, s, "plan")?,
            }
        }
        Ok(())
    })();
    let scene = match parsed_scene(parsed, path, "plan") {
        Ok(s) => s,
        Err(code) => return code,
    };
    finish(syngrasp::synthesis::plan(&scene, opts).map(|p| p.to_json()), pretty)
}

/// `syngrasp close SCENE.json [--step X] [--synergy] [--pretty]`.
fn cli_close(args: &[String]) -> ExitCode {
    use syngrasp::synthesis::{CloseMode, CloseOptions};
    let mut opts = CloseOptions::default();
    let mut synergy = false;
    let mut path = None;
    let mut pretty = false;
    let mut it = args.iter();
    let parsed: Result<(), String> = (|| {
        while let Some(a) = it.next() {
            match a.as_str() {
                "--pretty" => pretty = true,
                "--synergy" => synergy = true,
                "--step" => opts.step = parse_flag(flag_value(&mut it, a)?, a, "an angle in rad")?,
                s => positional(&mut path, s, "close")?,
            }
        }
        Ok(())
    })();
    let s = match parsed_scene(parsed, path, "close") {
        Ok(s) => s,
        Err(code) => return code,
    };
    let result = (|| {
        let mode = if synergy {
            let nz =
                syngrasp::grasp::Grasp::from_scene(&syngrasp::Scene { contacts: vec![], dzr: None, ..s.clone() })?.nz();
            let mut dz = vec![0.0; nz];
            if let Some(first) = dz.first_mut() {
                *first = opts.step;
            }
            CloseMode::Synergies(dz)
        } else {
            CloseMode::Joints
        };
        syngrasp::synthesis::close_scene(&s, &mode, &opts).map(|(scene, _)| scene.to_value())
    })();
    finish(result, pretty)
}

/// `syngrasp batch [IN] [--keys K] [--jobs N] [--out FILE | --resume FILE] [--window N]`.
/// Exit 0 when every line was processed (bad lines are error records), 2 for a bad
/// command line, 1 when reading or writing failed.
fn cli_batch(args: &[String]) -> ExitCode {
    use std::io::IsTerminal;
    let mut opts = syngrasp::batch::BatchOptions::default();
    let mut input: Option<String> = None;
    let mut out: Option<(String, bool)> = None;
    let mut jobs = 0usize;
    let mut it = args.iter();
    let parsed: Result<(), String> = (|| {
        while let Some(a) = it.next() {
            match a.as_str() {
                "--keys" => {
                    opts.keys =
                        Some(syngrasp::batch::parse_keys(flag_value(&mut it, a)?).map_err(|e| format!("--{e}"))?)
                }
                "--jobs" => {
                    jobs = parse_flag(flag_value(&mut it, a)?, a, "a positive whole number")?;
                    if !(1..=MAX_JOBS).contains(&jobs) {
                        return Err(format!("--jobs: must be from 1 to {MAX_JOBS}"));
                    }
                }
                "--window" => {
                    opts.window = parse_flag(flag_value(&mut it, a)?, a, "a positive whole number")?;
                    if !(1..=syngrasp::batch::MAX_WINDOW).contains(&opts.window) {
                        return Err(format!("--window: must be from 1 to {}", syngrasp::batch::MAX_WINDOW));
                    }
                }
                "--out" | "--resume" => {
                    if out.replace((flag_value(&mut it, a)?.to_string(), a == "--resume")).is_some() {
                        return Err("give one of --out and --resume".into());
                    }
                }
                s => positional(&mut input, s, "batch")?,
            }
        }
        Ok(())
    })();
    if let Err(e) = parsed {
        return bad_input(&format!("{e} (see `syngrasp help`)"));
    }
    if let (Some((path, resume)), Some(input)) = (&out, &input) {
        if input != "-" && same_file(path, input) {
            let flag = if *resume { "--resume" } else { "--out" };
            return bad_input(&format!("{flag} {path} is the input file: the output would overwrite it"));
        }
    }
    let fail = |msg: String| {
        eprintln!("error: {msg}");
        ExitCode::from(1)
    };
    // The output: standard output, a new file, or an earlier output resumed.
    let mut sink: Box<dyn std::io::Write> = match &out {
        None => Box::new(std::io::stdout().lock()),
        Some((path, false)) => match std::fs::File::create(path) {
            Ok(f) => Box::new(f),
            Err(e) => return fail(format!("cannot create {path}: {e}")),
        },
        Some((path, true)) => {
            let file = std::fs::OpenOptions::new().read(true).write(true).create(true).truncate(false).open(path);
            let mut f = match file {
                Ok(f) => f,
                Err(e) => return fail(format!("cannot open {path}: {e}")),
            };
            match syngrasp::batch::ResumeSet::read(std::io::BufReader::new(&f)) {
                Ok((set, complete)) => {
                    // An interrupted last line is cut off and written again.
                    if let Err(e) = f
                        .set_len(complete)
                        .and_then(|_| std::io::Seek::seek(&mut f, std::io::SeekFrom::Start(complete)).map(|_| ()))
                    {
                        return fail(format!("cannot truncate {path}: {e}"));
                    }
                    opts.skip = set;
                    Box::new(f)
                }
                Err(e) => return fail(format!("{path}: {e}")),
            }
        }
    };
    let (reader, total): (Box<dyn std::io::BufRead>, Option<u64>) = match input.as_deref() {
        None | Some("-") => (Box::new(std::io::stdin().lock()), None),
        Some(path) => match std::fs::File::open(path) {
            Ok(f) => {
                let len = f.metadata().ok().map(|m| m.len());
                (Box::new(std::io::BufReader::with_capacity(1 << 16, f)), len)
            }
            Err(e) => return bad_input(&format!("cannot read {path}: {e}")),
        },
    };
    opts.jobs = jobs;
    // Progress: rate and ETA on a terminal, nothing otherwise.
    let tty = std::io::stderr().is_terminal();
    let start = std::time::Instant::now();
    let mut last = 0.0f64;
    let mut show = |p: &syngrasp::batch::Progress, done: bool| {
        let t = start.elapsed().as_secs_f64();
        if !tty || (!done && t - last < 0.5) {
            return;
        }
        last = t;
        let rate = p.written as f64 / t.max(1e-9);
        let eta = match total {
            Some(n) if n > 0 && p.bytes > 0 && !done => {
                let left = t * (n.saturating_sub(p.bytes)) as f64 / p.bytes as f64;
                format!(
                    ", {:.0}% ETA {}:{:02}",
                    100.0 * p.bytes as f64 / n as f64,
                    (left / 60.0) as u64,
                    left as u64 % 60
                )
            }
            _ => String::new(),
        };
        let skipped = if p.skipped > 0 { format!(", {} skipped", p.skipped) } else { String::new() };
        eprint!("\r{} records ({} errors{skipped}), {rate:.0}/s{eta}   ", p.written, p.errors);
        if done {
            eprintln!("\n{} records in {t:.1} s", p.written);
        }
    };
    let result = syngrasp::batch::run(reader, &mut sink, &opts, &mut |p| show(p, false));
    match result {
        Ok(p) => {
            show(&p, true);
            ExitCode::SUCCESS
        }
        // A reader that closed the pipe early has all it wanted.
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => ExitCode::SUCCESS,
        Err(e) => fail(format!("batch stopped: {e}")),
    }
}
