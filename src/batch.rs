//! Batch processing of JSON Lines: one job per input line, one record per output line, in
//! input order. The logic behind `syngrasp batch` and the Python package's `batch`.
//!
//! **Input lines** (blank lines are skipped but counted):
//! - a scene (`{"version": 1, "hand": ..}`): analysed, `id` = the 1-based line number;
//! - `{"id": ID, "scene": SCENE}`: analysed;
//! - `{"id": ID, "plan": {"scene": SCENE, "pregrasps": N, "quality": "gii", "seed": S,
//!   "offset": "toolbox"|"none", "step": RAD}}`: the grasp planner (every key but `scene`
//!   optional, defaults as `syngrasp plan`);
//! - `{"id": ID, "close": SCENE}` or `{"id": ID, "close": {"scene": SCENE, "step": RAD,
//!   "synergy": BOOL}}`: closing the hand on the scene's solid (as `syngrasp close`).
//!
//! `ID` is a string or a number; without `id` the line number is the id.
//!
//! **Output records**: `{"id": ID, "report": REPORT}` (analysis), `{"id": ID, "plan": PLAN}`,
//! `{"id": ID, "scene": SCENE}` (closing), or `{"id": ID, "error": {"line": N, "field":
//! PATH|null, "kind": "field"|"parse"|"numerical", "message": TEXT}}`. An error names the
//! field by its JSON path within the line (`scene.contacts[3].link`, `plan.pregrasps`).
//! [`KeyPath`]s keep only some keys of the result (`wrench_space.epsilon_l1`); a key the
//! result lacks is `null`.
//!
//! **Memory**: [`windowed`] holds at most `window` lines and their results at a time
//! (read a window, map it in parallel, write it in order, repeat), so an unbounded input
//! runs in constant memory; [`ResumeSet`] keeps 16 bytes per id already written.

use crate::error::{Error, Result};
use crate::json;
use crate::scene::Scene;
use serde_json::{json, Map, Value};
use std::collections::HashSet;
use std::hash::{Hash, Hasher};
use std::io::{self, BufRead, Write};

/// Longest input line (bytes): one scene document plus its record's wrapping.
pub const MAX_LINE_BYTES: usize = crate::limits::MAX_SCENE_BYTES + 4096;

/// Default lines in flight per worker thread.
pub const WINDOW_PER_THREAD: usize = 32;

/// A dotted key path into a result object (`wrench_space.epsilon_l1`; a numeric segment
/// indexes an array: `contacts.0.point`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct KeyPath(pub Vec<String>);

/// Parses `a,b.c` into key paths. Errors name the flag `--keys` (or `keys`).
pub fn parse_keys(text: &str) -> Result<Vec<KeyPath>> {
    let keys: Vec<KeyPath> = text
        .split(',')
        .map(str::trim)
        .filter(|k| !k.is_empty())
        .map(|k| KeyPath(k.split('.').map(str::to_string).collect()))
        .collect();
    if keys.is_empty() {
        return Err(Error::field("keys", "expected a comma-separated list of keys (a,b.c), got none"));
    }
    if let Some(k) = keys.iter().find(|k| k.0.iter().any(|s| s.is_empty())) {
        return Err(Error::field("keys", format!("empty segment in '{}'", k.0.join("."))));
    }
    Ok(keys)
}

/// The value at `path` in `v`, if any.
fn lookup<'a>(v: &'a Value, path: &[String]) -> Option<&'a Value> {
    path.iter().try_fold(v, |v, seg| match v {
        Value::Object(m) => m.get(seg),
        Value::Array(a) => seg.parse::<usize>().ok().and_then(|i| a.get(i)),
        _ => None,
    })
}

/// Keeps the `keys` of `v`: the result has each path (nested objects as in `v`), `null`
/// where `v` lacks it.
pub fn filter_keys(v: &Value, keys: &[KeyPath]) -> Value {
    let mut out = Map::new();
    for k in keys {
        let leaf = lookup(v, &k.0).cloned().unwrap_or(Value::Null);
        let mut slot = &mut out;
        for (i, seg) in k.0.iter().enumerate() {
            if i + 1 == k.0.len() {
                slot.insert(seg.clone(), leaf);
                break;
            }
            let e = slot.entry(seg.clone()).or_insert_with(|| Value::Object(Map::new()));
            if !e.is_object() {
                *e = Value::Object(Map::new());
            }
            match e {
                Value::Object(m) => slot = m,
                _ => break,
            }
        }
    }
    Value::Object(out)
}

/// One job of a batch.
#[derive(Debug, Clone)]
pub enum Job {
    /// `report::analyze`.
    Analyze(Box<Scene>),
    /// `synthesis::plan`.
    Plan(Box<Scene>, Box<crate::synthesis::PlannerOptions>),
    /// `synthesis::close_scene` (joints, or along the first synergy).
    Close { scene: Box<Scene>, opts: crate::synthesis::CloseOptions, synergy: bool },
}

impl Job {
    /// The key of the job's result in its output record.
    pub fn output_key(&self) -> &'static str {
        match self {
            Job::Analyze(_) => "report",
            Job::Plan(..) => "plan",
            Job::Close { .. } => "scene",
        }
    }
}

/// A parsed input line: its id and its job (or why it has none).
#[derive(Debug, Clone)]
pub struct Record {
    /// The record's id (`id` of the line, or its 1-based line number).
    pub id: Value,
    /// The 1-based line number.
    pub line: usize,
    pub job: Result<Job>,
    /// Where the scene sits in the line (`""`, `scene.`, `plan.scene.`, `close.`,
    /// `close.scene.`): the prefix of the paths of errors the job's run finds in it.
    pub scene_path: &'static str,
}

fn parse_scene(v: &Value, prefix: &str) -> Result<Box<Scene>> {
    Scene::from_value(v).map(Box::new).map_err(|e| e.within(prefix))
}

fn parse_plan(v: &Value) -> Result<Job> {
    use crate::analysis::quality::QualityIndex;
    use crate::synthesis::{OffsetMode, PlannerOptions};
    let o = json::object(v, "plan")?;
    json::no_unknown_keys(o, &["scene", "pregrasps", "quality", "seed", "offset", "step"], "plan")?;
    let scene = parse_scene(o.get("scene").ok_or_else(|| Error::field("plan.scene", "is required"))?, "plan.scene.")?;
    let mut opts = PlannerOptions::default();
    if let Some(n) = o.get("pregrasps") {
        let n = json::uint(n, "plan.pregrasps")?;
        if n == 0 || n > crate::limits::MAX_PREGRASPS {
            return Err(Error::field(
                "plan.pregrasps",
                format!("must be in 1..={}, got {n}", crate::limits::MAX_PREGRASPS),
            ));
        }
        opts.pregrasps = n;
    }
    if let Some(q) = o.get("quality") {
        let name = json::string(q, "plan.quality")?;
        opts.quality = QualityIndex::parse(name).ok_or_else(|| {
            Error::field("plan.quality", format!("unknown index '{name}' (expected mev, gii, msvg, dtsc or uot)"))
        })?;
    }
    if let Some(s) = o.get("seed") {
        opts.seed = json::uint(s, "plan.seed")? as u64;
    }
    if let Some(m) = o.get("offset") {
        opts.offset = Some(match json::string(m, "plan.offset")? {
            "toolbox" => OffsetMode::Toolbox,
            "none" => OffsetMode::None,
            other => return Err(Error::field("plan.offset", format!("expected toolbox or none, got '{other}'"))),
        });
    }
    if let Some(s) = o.get("step") {
        opts.close.step = json::number(s, "plan.step")?;
    }
    Ok(Job::Plan(scene, Box::new(opts)))
}

fn parse_close(v: &Value) -> Result<Job> {
    let mut opts = crate::synthesis::CloseOptions::default();
    let mut synergy = false;
    let scene = match v.as_object() {
        Some(o) if o.contains_key("scene") => {
            json::no_unknown_keys(o, &["scene", "step", "synergy"], "close")?;
            if let Some(s) = o.get("step") {
                opts.step = json::number(s, "close.step")?;
            }
            if let Some(s) = o.get("synergy") {
                synergy = json::boolean(s, "close.synergy")?;
            }
            parse_scene(&o["scene"], "close.scene.")?
        }
        _ => parse_scene(v, "close.")?,
    };
    Ok(Job::Close { scene, opts, synergy })
}

/// The job keys of a record line.
const JOB_KEYS: [&str; 3] = ["scene", "plan", "close"];

/// Reads one parsed line (see the module docs). Never fails: a bad line is a record
/// whose `job` is the error.
pub fn record_from_value(v: &Value, line: usize) -> Record {
    let mut id = json!(line);
    let mut scene_path = "";
    let job = (|| {
        let Some(o) = v.as_object() else {
            return Err(Error::field("", format!("expected a scene or a job object, got {}", json::kind(v))));
        };
        if let Some(i) = o.get("id") {
            match i {
                Value::String(_) | Value::Number(_) => id = i.clone(),
                other => {
                    return Err(Error::field("id", format!("expected a string or a number, got {}", json::kind(other))))
                }
            }
        }
        let kinds: Vec<&str> = JOB_KEYS.iter().copied().filter(|k| o.contains_key(*k)).collect();
        match kinds.as_slice() {
            [] if o.contains_key("id") => {
                Err(Error::field("scene", "a record with an id needs one of scene, plan or close"))
            }
            [] => parse_scene(v, "").map(Job::Analyze),
            [kind] => {
                let mut allowed = vec!["id"];
                allowed.push(kind);
                json::no_unknown_keys(o, &allowed, "")?;
                match *kind {
                    "scene" => {
                        scene_path = "scene.";
                        parse_scene(&o["scene"], scene_path).map(Job::Analyze)
                    }
                    "plan" => {
                        scene_path = "plan.scene.";
                        parse_plan(&o["plan"])
                    }
                    _ => {
                        let c = &o["close"];
                        scene_path = if c.get("scene").is_some() { "close.scene." } else { "close." };
                        parse_close(c)
                    }
                }
            }
            many => Err(Error::field(many[1], format!("a record holds one job, got {}", many.join(" and ")))),
        }
    })();
    Record { id, line, job, scene_path }
}

/// Parses one input line (JSON text).
pub fn parse_line(text: &str, line: usize) -> Record {
    match json::parse_text(text) {
        Ok(v) => record_from_value(&v, line),
        Err(e) => Record {
            id: json!(line),
            line,
            job: Err(Error::parse(format!("line is not valid JSON: {e}"))),
            scene_path: "",
        },
    }
}

/// The result of a job: the output key (`report`, `plan`, `scene`) and its JSON text.
#[derive(Debug, Clone)]
pub struct Output {
    pub key: &'static str,
    pub json: String,
}

/// Runs a job.
pub fn run_job(job: &Job) -> Result<Output> {
    match job {
        Job::Analyze(scene) => Ok(Output { key: job.output_key(), json: crate::report::analyze(scene)?.to_json() }),
        Job::Plan(scene, opts) => {
            let p = crate::synthesis::plan(scene, (**opts).clone())?;
            Ok(Output { key: job.output_key(), json: p.to_json().to_string() })
        }
        Job::Close { scene, opts, synergy } => {
            use crate::synthesis::CloseMode;
            let mode = if *synergy {
                let bare = Scene { contacts: vec![], dzr: None, ..(**scene).clone() };
                let nz = crate::grasp::Grasp::from_scene(&bare)?.nz();
                let mut dz = vec![0.0; nz];
                if let Some(first) = dz.first_mut() {
                    *first = opts.step;
                }
                CloseMode::Synergies(dz)
            } else {
                CloseMode::Joints
            };
            let (s, _) = crate::synthesis::close_scene(scene, &mode, opts)?;
            Ok(Output { key: job.output_key(), json: s.to_json() })
        }
    }
}

/// What of the wrench space a result kept to some keys shows ([`wrench_space_shown`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct WrenchSpaceShown {
    /// Any of it: an analysis computes the wrench space (force closure and the L1
    /// epsilon at least).
    pub any: bool,
    /// The L-infinity epsilon (`wrench_space.epsilon_linf...`).
    pub linf: bool,
    /// The volume of the L1 wrench space (`wrench_space.volume_l1`).
    pub volume: bool,
    /// The epsilon of exact circular cones (`wrench_space.epsilon_exact_cones`), which the
    /// whole report leaves out unless asked for: only a key naming it asks for it.
    pub exact_cones: bool,
}

/// What of the wrench space a result kept to `keys` shows: all the whole report has of it
/// for `wrench_space`, `warnings` and `warnings.wrench_space` (the warnings say what was
/// computed); the exact-cone epsilon only for a key under `wrench_space.epsilon_exact_cones`.
pub fn wrench_space_shown(keys: &[KeyPath]) -> WrenchSpaceShown {
    let mut shown = WrenchSpaceShown::default();
    for k in keys {
        let segments: Vec<&str> = k.0.iter().map(String::as_str).collect();
        match segments.as_slice() {
            ["wrench_space"] | ["warnings"] | ["warnings", "wrench_space", ..] => {
                (shown.any, shown.linf, shown.volume) = (true, true, true)
            }
            ["wrench_space", "epsilon_linf", ..] => {
                shown.any = true;
                shown.linf = true;
            }
            ["wrench_space", "volume_l1", ..] => {
                shown.any = true;
                shown.volume = true;
            }
            ["wrench_space", "epsilon_exact_cones", ..] => {
                shown.any = true;
                shown.exact_cones = true;
            }
            ["wrench_space", ..] => shown.any = true,
            _ => {}
        }
    }
    shown
}

/// The analysis options that compute what a report kept to `keys` shows and no more: the
/// parts of the wrench space of [`wrench_space_shown`], and the subspaces, the best internal
/// forces and the homogeneous solution (with the manipulabilities) only when a kept key is
/// in them (`warnings` whole asks for everything, `warnings.K` for `K`'s section). The
/// sections left out are the costly ones no kept key depends on, so the kept numbers are
/// those of the whole report.
pub fn options_for_keys(keys: &[KeyPath]) -> crate::analysis::Options {
    let shown = wrench_space_shown(keys);
    let mut opts = crate::analysis::Options {
        wrench_space: shown.any,
        wrench_space_linf: shown.linf,
        wrench_space_volume: shown.volume,
        wrench_space_exact_cones: shown.exact_cones,
        subspaces: false,
        contact_forces: false,
        homogeneous_solution: false,
        ..Default::default()
    };
    for k in keys {
        let key = match k.0.as_slice() {
            [w] if w == "warnings" => {
                return crate::analysis::Options { wrench_space_exact_cones: shown.exact_cones, ..Default::default() }
            }
            [w, key, ..] if w == "warnings" => key,
            [key, ..] => key,
            [] => continue,
        };
        match key.as_str() {
            "internal_forces" | "grasp_analysis" | "controllable_internal_forces" | "rigid_body_motions" => {
                opts.subspaces = true
            }
            "contact_forces" => opts.contact_forces = true,
            "quasistatic_hsolution" | "kinematic_manipulability" | "force_manipulability" => {
                opts.homogeneous_solution = true
            }
            _ => {}
        }
    }
    opts
}

/// Runs a job and keeps only `keys` of its result (all of it when `None`). An analysis
/// computes only what its kept keys show ([`options_for_keys`]: the 6-D hull and the
/// L-infinity bound are most of a report's time, the best internal forces and the
/// homogeneous solution most of the rest), and only the wrench space when every kept key
/// is in it: the kept numbers are those of the whole report.
pub fn run_job_keeping(job: &Job, keys: Option<&[KeyPath]>) -> Result<Output> {
    let Some(keys) = keys else {
        return run_job(job);
    };
    let value = match job {
        Job::Analyze(scene) => {
            let opts = options_for_keys(keys);
            if keys.iter().all(|k| k.0.first().is_some_and(|s| s == "wrench_space")) {
                // Only the wrench space is kept: the rest of the report is not computed.
                let (section, _) = crate::report::wrench_space_only(scene, &opts)?;
                let section = serde_json::to_value(&section)
                    .map_err(|e| Error::numerical("report", format!("cannot write the wrench space: {e}")))?;
                Value::Object(serde_json::Map::from_iter([("wrench_space".to_string(), section)]))
            } else {
                crate::report::analyze_with(scene, &opts)?.to_value()
            }
        }
        _ => {
            let out = run_job(job)?;
            serde_json::from_str::<Value>(&out.json)
                .map_err(|e| Error::numerical("report", format!("cannot re-read the result: {e}")))?
        }
    };
    Ok(Output { key: job.output_key(), json: filter_keys(&value, keys).to_string() })
}

/// Puts the path of an error found while running a job where the field is in the line:
/// under the scene's path, or under `plan.`/`close.` for a planner or closing setting.
fn located(e: Error, rec: &Record) -> Error {
    const SETTINGS: [&str; 4] = ["pregrasps", "quality", "seed", "offset"];
    let head = e.path().map(|p| p.split(['.', '[']).next().unwrap_or("")).unwrap_or("");
    let prefix = match &rec.job {
        Ok(Job::Plan(..)) if SETTINGS.contains(&head) || head == "step" => "plan.",
        Ok(Job::Close { .. }) if head == "step" && rec.scene_path == "close.scene." => "close.",
        _ => rec.scene_path,
    };
    e.within(prefix)
}

/// The `error` object of a record.
pub fn error_value(e: &Error, line: usize) -> Value {
    let kind = match e {
        Error::Field { .. } => "field",
        Error::Parse { .. } => "parse",
        Error::Numerical { .. } => "numerical",
    };
    json!({ "line": line, "field": e.path(), "kind": kind, "message": e.to_string() })
}

/// Runs a record and returns its output record, as JSON text (one line, no newline).
pub fn output_line(rec: &Record, keys: Option<&[KeyPath]>) -> String {
    output(rec, keys).0
}

/// Runs a record: its output line and whether it is an error record.
pub fn output(rec: &Record, keys: Option<&[KeyPath]>) -> (String, bool) {
    let id = rec.id.to_string();
    let result =
        rec.job.as_ref().map_err(Clone::clone).and_then(|job| run_job_keeping(job, keys).map_err(|e| located(e, rec)));
    match result {
        Ok(out) => (format!("{{\"id\":{id},\"{}\":{}}}", out.key, out.json), false),
        Err(e) => (error_line(&id, &e, rec.line), true),
    }
}

fn error_line(id: &str, e: &Error, line: usize) -> String {
    format!("{{\"id\":{id},\"error\":{}}}", error_value(e, line))
}

/// Runs a record and returns its output record as a value (for callers that want values,
/// like the Python package).
pub fn output_value(rec: &Record, keys: Option<&[KeyPath]>) -> Value {
    let line = output_line(rec, keys);
    serde_json::from_str(&line).unwrap_or_else(
        |e| json!({ "id": rec.id, "error": error_value(&Error::numerical("record", e.to_string()), rec.line) }),
    )
}

/// The ids already written to an output, kept as 128-bit hashes of their JSON text
/// (16 bytes each; the string `"5"` and the number `5` are different ids).
#[derive(Debug, Default, Clone)]
pub struct ResumeSet {
    ids: HashSet<u128>,
}

fn id_hash(id: &Value) -> u128 {
    let text = id.to_string();
    let half = |salt: u8| {
        let mut h = std::collections::hash_map::DefaultHasher::new();
        salt.hash(&mut h);
        text.hash(&mut h);
        h.finish()
    };
    (u128::from(half(0x5a)) << 64) | u128::from(half(0xa5))
}

impl ResumeSet {
    /// Reads the records of an earlier output. Returns the set and the byte length of its
    /// complete lines: a last line without its newline (an interrupted write) is not
    /// counted, and the caller truncates the file there before appending. A complete line
    /// that is not a record with an id is an error naming its line.
    pub fn read(mut r: impl BufRead) -> io::Result<(ResumeSet, u64)> {
        let mut set = ResumeSet::default();
        let mut buf = Vec::new();
        let mut complete = 0u64;
        let mut n = 0usize;
        loop {
            buf.clear();
            let len = r.read_until(b'\n', &mut buf)?;
            if len == 0 || buf.last() != Some(&b'\n') {
                break;
            }
            n += 1;
            complete += len as u64;
            let text = String::from_utf8_lossy(&buf);
            if text.trim().is_empty() {
                continue;
            }
            let id = serde_json::from_str::<Value>(&text).ok().and_then(|v| v.get("id").cloned());
            match id {
                Some(id) => set.insert(&id),
                None => {
                    return Err(io::Error::new(
                        io::ErrorKind::InvalidData,
                        format!("resume file line {n}: not a batch record with an id"),
                    ))
                }
            }
        }
        Ok((set, complete))
    }
    pub fn insert(&mut self, id: &Value) {
        self.ids.insert(id_hash(id));
    }
    pub fn contains(&self, id: &Value) -> bool {
        self.ids.contains(&id_hash(id))
    }
    pub fn len(&self) -> usize {
        self.ids.len()
    }
    pub fn is_empty(&self) -> bool {
        self.ids.is_empty()
    }
}

/// One input line: its 1-based number and its text, or its length when it exceeded the
/// limit (the line is then skipped without being held).
#[derive(Debug, Clone, PartialEq)]
pub enum Line {
    Text(usize, String),
    TooLong(usize, usize),
}

/// Lines of a reader, each at most `max` bytes held (a longer line is consumed and given
/// as [`Line::TooLong`]). Blank lines are skipped (but counted). `bytes` is the number of
/// bytes read so far (for progress).
pub struct Lines<R: BufRead> {
    reader: R,
    max: usize,
    line: usize,
    pub bytes: u64,
}

impl<R: BufRead> Lines<R> {
    pub fn new(reader: R, max: usize) -> Self {
        Lines { reader, max, line: 0, bytes: 0 }
    }

    /// The next non-blank line, `None` at the end.
    pub fn next_line(&mut self) -> io::Result<Option<Line>> {
        loop {
            let mut buf = Vec::new();
            let mut total = 0usize;
            let mut eof = true;
            loop {
                let chunk = self.reader.fill_buf()?;
                if chunk.is_empty() {
                    break;
                }
                eof = false;
                let (take, done) = match chunk.iter().position(|&b| b == b'\n') {
                    Some(i) => (i + 1, true),
                    None => (chunk.len(), false),
                };
                let body = if done { take - 1 } else { take };
                if total + body <= self.max {
                    buf.extend_from_slice(&chunk[..body]);
                }
                total += body;
                self.reader.consume(take);
                self.bytes += take as u64;
                if done {
                    break;
                }
            }
            if eof {
                return Ok(None);
            }
            self.line += 1;
            if total > self.max {
                return Ok(Some(Line::TooLong(self.line, total)));
            }
            let text = String::from_utf8_lossy(&buf);
            if text.trim().is_empty() {
                continue;
            }
            return Ok(Some(Line::Text(self.line, text.into_owned())));
        }
    }
}

impl<R: BufRead> Iterator for Lines<R> {
    type Item = io::Result<Line>;
    fn next(&mut self) -> Option<Self::Item> {
        self.next_line().transpose()
    }
}

/// Maps `f` over `input` a window at a time: takes up to `window` items, maps them in
/// parallel on `pool`, hands the results to `sink`
/// in input order, and repeats. At most `window` items and results are held at once,
/// whatever the length of `input`. Stops at the first error of the input or of `sink`.
pub fn windowed<T, R, E>(
    mut input: impl Iterator<Item = std::result::Result<T, E>>,
    window: usize,
    pool: &Pool,
    f: impl Fn(T) -> R + Sync + Send,
    mut sink: impl FnMut(R) -> std::result::Result<(), E>,
) -> std::result::Result<(), E>
where
    T: Send,
    R: Send,
{
    let window = window.max(1);
    let mut chunk: Vec<T> = Vec::with_capacity(window);
    loop {
        chunk.clear();
        for item in input.by_ref() {
            chunk.push(item?);
            if chunk.len() == window {
                break;
            }
        }
        if chunk.is_empty() {
            return Ok(());
        }
        let last = chunk.len() < window;
        for r in pool.map(std::mem::take(&mut chunk), &f) {
            sink(r)?;
        }
        if last {
            return Ok(());
        }
        chunk = Vec::with_capacity(window);
    }
}

/// The worker threads of [`windowed`]: rayon's global pool, or one of `n` threads.
/// (On wasm32 the work runs on the calling thread.)
#[derive(Default)]
pub struct Pool {
    #[cfg(not(target_arch = "wasm32"))]
    own: Option<rayon::ThreadPool>,
}

impl Pool {
    /// `jobs` threads; 0 = rayon's global pool (every core, or `RAYON_NUM_THREADS`).
    pub fn new(jobs: usize) -> io::Result<Pool> {
        #[cfg(not(target_arch = "wasm32"))]
        {
            if jobs == 0 {
                return Ok(Pool { own: None });
            }
            let p = rayon::ThreadPoolBuilder::new().num_threads(jobs).build().map_err(io::Error::other)?;
            Ok(Pool { own: Some(p) })
        }
        #[cfg(target_arch = "wasm32")]
        {
            let _ = jobs;
            Ok(Pool {})
        }
    }

    /// Its number of threads.
    pub fn threads(&self) -> usize {
        #[cfg(not(target_arch = "wasm32"))]
        {
            self.own.as_ref().map_or_else(rayon::current_num_threads, |p| p.current_num_threads())
        }
        #[cfg(target_arch = "wasm32")]
        {
            1
        }
    }

    /// `f` over `chunk` on the pool, results in order.
    pub fn map<T: Send, R: Send>(&self, chunk: Vec<T>, f: &(impl Fn(T) -> R + Sync + Send)) -> Vec<R> {
        #[cfg(not(target_arch = "wasm32"))]
        {
            use rayon::prelude::*;
            match &self.own {
                Some(p) => p.install(|| chunk.into_par_iter().map(f).collect()),
                None => chunk.into_par_iter().map(f).collect(),
            }
        }
        #[cfg(target_arch = "wasm32")]
        {
            chunk.into_iter().map(f).collect()
        }
    }
}

/// Settings of [`run`].
#[derive(Debug, Clone, Default)]
pub struct BatchOptions {
    /// Keep only these keys of each result (`None` = all).
    pub keys: Option<Vec<KeyPath>>,
    /// Lines in flight (`0` = [`WINDOW_PER_THREAD`] per worker thread).
    pub window: usize,
    /// Ids to skip (already written).
    pub skip: ResumeSet,
    /// Worker threads (`0` = every core).
    pub jobs: usize,
}

/// Counts of a batch run so far.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Progress {
    /// Records written.
    pub written: u64,
    /// Of which errors.
    pub errors: u64,
    /// Lines skipped as already written.
    pub skipped: u64,
    /// Input bytes read.
    pub bytes: u64,
}

/// Reads JSON Lines from `input`, writes one record per line to `out` in input order,
/// each record whole and flushed as its window completes. `progress` is called after
/// every window. Returns the final counts.
pub fn run(
    input: impl BufRead,
    out: &mut impl Write,
    opts: &BatchOptions,
    progress: &mut dyn FnMut(&Progress),
) -> io::Result<Progress> {
    let pool = Pool::new(opts.jobs)?;
    let window = if opts.window > 0 { opts.window } else { WINDOW_PER_THREAD * pool.threads() };
    let mut lines = Lines::new(input, MAX_LINE_BYTES);
    let mut p = Progress::default();
    let keys = opts.keys.as_deref();
    let skip = &opts.skip;
    let mut in_window = 0usize;
    let bytes = std::cell::Cell::new(0u64);
    // The iterator reads lines; `bytes` is copied out after each line for the progress.
    let input = std::iter::from_fn(|| {
        let r = lines.next_line().transpose();
        bytes.set(lines.bytes);
        r
    });
    let result = windowed(
        input,
        window,
        &pool,
        |line| {
            let rec = match line {
                Line::Text(n, text) => parse_line(&text, n),
                Line::TooLong(n, len) => Record {
                    id: json!(n),
                    line: n,
                    job: Err(Error::parse(format!("line is {len} bytes, at most {MAX_LINE_BYTES} allowed"))),
                    scene_path: "",
                },
            };
            if !skip.is_empty() && skip.contains(&rec.id) {
                return None;
            }
            Some(output(&rec, keys))
        },
        |r| {
            match r {
                Some((mut text, err)) => {
                    text.push('\n');
                    out.write_all(text.as_bytes())?;
                    p.written += 1;
                    p.errors += u64::from(err);
                }
                None => p.skipped += 1,
            }
            in_window += 1;
            if in_window == window {
                in_window = 0;
                out.flush()?;
                p.bytes = bytes.get();
                progress(&p);
            }
            Ok(())
        },
    );
    out.flush()?;
    p.bytes = bytes.get();
    progress(&p);
    result.map(|_| p)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::Cell;

    #[test]
    fn window_bounds_the_items_in_flight_on_an_unbounded_input() {
        let pulled = Cell::new(0usize);
        let written = Cell::new(0usize);
        let max_in_flight = Cell::new(0usize);
        let input = (0usize..).map(|i| {
            pulled.set(pulled.get() + 1);
            max_in_flight.set(max_in_flight.get().max(pulled.get() - written.get()));
            Ok::<usize, String>(i)
        });
        let mut seen = vec![];
        let r = windowed(
            input,
            7,
            &Pool::default(),
            |i| i * 2,
            |x| {
                written.set(written.get() + 1);
                seen.push(x);
                if seen.len() == 1000 {
                    Err("enough".to_string())
                } else {
                    Ok(())
                }
            },
        );
        assert_eq!(r, Err("enough".to_string()));
        assert!(max_in_flight.get() <= 7, "{} items in flight", max_in_flight.get());
        assert!(max_in_flight.get() >= 7, "the window is used whole");
        assert!(pulled.get() <= 1000 + 7);
        assert_eq!(seen, (0..1000).map(|i| i * 2).collect::<Vec<_>>());
    }

    #[test]
    fn window_keeps_order_when_later_items_finish_first() {
        let input = (0..40u64).map(Ok::<u64, ()>);
        let mut out = vec![];
        windowed(
            input,
            16,
            &Pool::new(4).unwrap(),
            |i| {
                std::thread::sleep(std::time::Duration::from_micros((40 - i) * 50));
                i
            },
            |x| {
                out.push(x);
                Ok(())
            },
        )
        .unwrap();
        assert_eq!(out, (0..40).collect::<Vec<_>>());
    }

    #[test]
    fn keys_filter_nested_paths_and_null_for_missing() {
        let v = json!({"a": 1, "b": {"c": 2, "d": 3}, "e": [10, 20]});
        let keys = parse_keys("a, b.c,e.1,x.y").unwrap();
        assert_eq!(filter_keys(&v, &keys), json!({"a": 1, "b": {"c": 2}, "e": {"1": 20}, "x": {"y": null}}));
        assert!(parse_keys(" , ").is_err());
        assert_eq!(parse_keys("a..b").unwrap_err().path(), Some("keys"));
    }

    #[test]
    fn keys_that_show_no_wrench_space_skip_it_and_keep_the_whole_reports_numbers() {
        let shown = |k: &str| {
            let s = wrench_space_shown(&parse_keys(k).unwrap());
            (s.any, s.linf, s.volume)
        };
        assert_eq!(shown("quality,wrench_space.epsilon_l1"), (true, false, false));
        assert_eq!(shown("wrench_space.epsilon_l1,wrench_space.epsilon_linf.upper"), (true, true, false));
        assert_eq!(shown("wrench_space.volume_l1"), (true, false, true));
        assert_eq!(shown("wrench_space"), (true, true, true));
        assert_eq!(shown("warnings"), (true, true, true));
        assert_eq!(shown("nc,warnings.wrench_space"), (true, true, true));
        assert_eq!(shown("quality,warnings.maps,contact_forces.lambda,wrench,G.0"), (false, false, false));
        let without = "nc,quality,quality_JS,contact_forces,grasp_stiffness,warnings.maps,warnings.quality";
        let l1 = "wrench_space.force_closure,wrench_space.epsilon_l1,wrench_space.affine_dim,quality";
        let volume = "wrench_space.epsilon_l1,wrench_space.volume_l1";
        let linf = "wrench_space.epsilon_l1,wrench_space.epsilon_linf";
        let only = "wrench_space.force_closure,wrench_space.epsilon_l1";
        // Keys of the subspaces, the best internal forces and the homogeneous solution.
        let subspaces = "nc,internal_forces,rigid_body_motions.Zrb,warnings.controllable_internal_forces";
        let forces = "quality.mev,contact_forces.lambda,warnings.contact_forces";
        let hsolution = "quasistatic_hsolution.nh,force_manipulability.values,warnings.kinematic_manipulability";
        let mixed = "grasp_analysis.E,wrench_space.epsilon_l1,kinematic_manipulability";
        let all_keys =
            [without, l1, volume, linf, only, subspaces, forces, hsolution, mixed].map(|k| parse_keys(k).unwrap());
        let sections = |k: &str| {
            let o = options_for_keys(&parse_keys(k).unwrap());
            (o.subspaces, o.contact_forces, o.homogeneous_solution, o.wrench_space)
        };
        assert_eq!(sections(subspaces), (true, false, false, false));
        assert_eq!(sections(forces), (false, true, false, false));
        assert_eq!(sections(hsolution), (false, false, true, false));
        assert_eq!(sections(mixed), (true, false, true, true));
        assert_eq!(sections("nc,quality,G,maps.P,warnings.maps"), (false, false, false, false));
        assert_eq!(sections("nc,warnings"), (true, true, true, true));
        let exact = |k: &str| options_for_keys(&parse_keys(k).unwrap()).wrench_space_exact_cones;
        assert!(!exact("wrench_space,warnings") && !exact("wrench_space.epsilon_l1"));
        assert!(exact("wrench_space.epsilon_exact_cones.value,wrench_space"));
        assert!(exact("wrench_space,wrench_space.epsilon_exact_cones"));
        // Without the L-infinity epsilon the report keeps the rest and brackets it trivially.
        let reference = crate::bench::reference_scene().unwrap();
        let opts =
            crate::analysis::Options { wrench_space_linf: false, wrench_space_volume: false, ..Default::default() };
        let (part, whole) =
            (crate::report::analyze_with(&reference, &opts).unwrap(), crate::report::analyze(&reference).unwrap());
        let (p, w) = (part.wrench_space.as_ref().unwrap(), whole.wrench_space.as_ref().unwrap());
        assert!(w.force_closure && p.force_closure);
        assert_eq!((p.epsilon_l1, p.affine_dim), (w.epsilon_l1, w.affine_dim));
        assert!(p.volume_l1.is_nan() && w.volume_l1 > 0.0);
        assert_eq!(p.epsilon_linf.method, "NotComputed");
        assert_eq!((p.epsilon_linf.lower, p.epsilon_linf.upper), (w.epsilon_l1, 5.0 * w.epsilon_l1));
        assert!(p.epsilon_linf.lower <= w.epsilon_linf.lower && w.epsilon_linf.upper <= p.epsilon_linf.upper);
        assert_ne!(w.epsilon_linf.method, "NotComputed");
        let scene: Value = serde_json::from_str(&reference.to_json()).unwrap();
        let mut two = scene.clone();
        // Two contacts: a rank-deficient G, warnings in the kept sections.
        two["contacts"].as_array_mut().unwrap().truncate(2);
        // A scene the analysis refuses is the same error record with any keys.
        let bad =
            r#"{"id":"b","scene":{"version":1,"hand":{"model":"paradigmatic"},"contacts":[{"finger":9,"tip":true}]}}"#;
        let rec = parse_line(bad, 4);
        assert!(output(&rec, None).1, "the scene is refused");
        for keys in &all_keys {
            assert_eq!(output_line(&rec, Some(keys)), output_line(&rec, None));
        }
        for scene in [scene, two] {
            let line = json!({ "id": 1, "scene": scene }).to_string();
            let rec = parse_line(&line, 1);
            let job = rec.job.as_ref().unwrap();
            let whole: Value = serde_json::from_str(&run_job(job).unwrap().json).unwrap();
            assert!(whole["wrench_space"].is_object(), "the whole report has the wrench space");
            for keys in &all_keys {
                let kept: Value = serde_json::from_str(&output_line(&rec, Some(keys))).unwrap();
                assert_eq!(kept["report"], filter_keys(&whole, keys), "{line}");
                assert!(kept["report"].as_object().is_some_and(|r| !r.is_empty()));
            }
        }
    }

    #[test]
    fn lines_skip_blank_count_them_and_cap_long_ones() {
        let text = "a\n\n  \nbbbbbbbbbb\nc";
        let lines: Vec<Line> = Lines::new(text.as_bytes(), 5).map(|l| l.unwrap()).collect();
        assert_eq!(lines, vec![Line::Text(1, "a".into()), Line::TooLong(4, 10), Line::Text(5, "c".into())]);
    }

    #[test]
    fn records_name_the_field_within_the_line() {
        let r = parse_line(r#"{"id":"x","scene":{"version":1,"hand":{"model":"paradigmatic"},"q":[1,"a"]}}"#, 3);
        assert_eq!(r.id, json!("x"));
        assert_eq!(r.job.unwrap_err().path(), Some("scene.q[1]"));
        let r =
            parse_line(r#"{"id":7,"plan":{"scene":{"version":1,"hand":{"model":"paradigmatic"}},"pregrasps":0}}"#, 1);
        assert_eq!(r.job.unwrap_err().path(), Some("plan.pregrasps"));
        let r = parse_line(r#"{"version":1,"hand":{"model":"nope"}}"#, 9);
        assert_eq!(r.id, json!(9));
        assert!(r.job.unwrap_err().path().is_some_and(|p| p.starts_with("hand")));
        let r = parse_line(r#"{"id":[1],"scene":{}}"#, 2);
        assert_eq!(r.job.unwrap_err().path(), Some("id"));
        let r = parse_line(r#"{"scene":{},"close":{}}"#, 2);
        assert_eq!(r.job.unwrap_err().path(), Some("close"));
        let r = parse_line("{not json", 4);
        assert!(matches!(r.job, Err(Error::Parse { .. })));
    }

    #[test]
    fn resume_set_reads_complete_lines_only() {
        let text = "{\"id\":1,\"report\":{}}\n{\"id\":\"b\",\"error\":{}}\n{\"id\":3,\"rep";
        let (set, len) = ResumeSet::read(text.as_bytes()).unwrap();
        assert_eq!(set.len(), 2);
        assert!(set.contains(&json!(1)) && set.contains(&json!("b")));
        assert!(!set.contains(&json!("1")) && !set.contains(&json!(3)));
        assert_eq!(len as usize, text.rfind('\n').unwrap() + 1);
        assert!(ResumeSet::read("[1]\n".as_bytes()).is_err());
    }
}
