//! `syngrasp._native`: the Python binding of the engine. It converts and forwards: a scene
//! (a dict, or JSON text) becomes a `serde_json::Value`, the work runs with the GIL
//! released, and the result's JSON text is read straight into dicts and lists, every
//! matrix (a list of equal rows of floats) as a float64 numpy array of shape (rows, cols). Errors are
//! `syngrasp.SceneError` (a `ValueError`) whose message names the field; its `field`
//! attribute holds the JSON path alone (or `None`).

use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::sync::GILOnceCell;
use pyo3::types::{PyBool, PyByteArray, PyDict, PyFloat, PyInt, PyIterator, PyList, PyString, PyTuple};
use serde_json::{Map, Number, Value};
use std::collections::VecDeque;
use syngrasp::batch::{self as sb, Job, KeyPath, Pool, Record};

mod to_py;
use to_py::Node;

// The engine allocates dozens of small matrices per analysis; the CLI uses mimalloc for
// them, and so does the extension (Python's own objects keep Python's allocator).
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

create_exception!(
    _native,
    SceneError,
    PyValueError,
    "A bad scene or job. The message names the field by its JSON path (contacts[3].link); the `field` attribute holds that path alone (None when the error has no field)."
);

/// Deepest nesting of a converted Python value.
const MAX_DEPTH: usize = 64;

fn scene_error(e: &syngrasp::Error) -> PyErr {
    Python::with_gil(|py| {
        let err = SceneError::new_err(e.to_string());
        // Setting an attribute on a fresh exception object cannot fail in practice; if it
        // does, the message still names the field.
        let _ = err.value(py).setattr("field", e.path());
        err
    })
}

fn field_error(path: &str, message: String) -> PyErr {
    scene_error(&syngrasp::Error::field(path, message))
}

/// A Python value (dict, list, tuple, str, int, float, bool, None, numpy arrays and
/// scalars through `tolist()`) as JSON. Errors name the path.
fn to_value(obj: &Bound<'_, PyAny>, path: &str, depth: usize) -> PyResult<Value> {
    if depth > MAX_DEPTH {
        return Err(field_error(path, format!("nested deeper than {MAX_DEPTH} levels")));
    }
    if obj.is_none() {
        return Ok(Value::Null);
    }
    if obj.is_instance_of::<PyBool>() {
        return Ok(Value::Bool(obj.extract()?));
    }
    if obj.is_instance_of::<PyInt>() {
        if let Ok(i) = obj.extract::<i64>() {
            return Ok(Value::Number(i.into()));
        }
        if let Ok(u) = obj.extract::<u64>() {
            return Ok(Value::Number(u.into()));
        }
        return float_value(obj.extract::<f64>()?, path);
    }
    if obj.is_instance_of::<PyFloat>() {
        return float_value(obj.extract::<f64>()?, path);
    }
    if let Ok(s) = obj.downcast::<PyString>() {
        return Ok(Value::String(s.to_cow()?.into_owned()));
    }
    if let Ok(d) = obj.downcast::<PyDict>() {
        let mut m = Map::new();
        for (k, v) in d.iter() {
            let key = k
                .downcast::<PyString>()
                .map_err(|_| field_error(path, format!("keys must be strings, got {}", type_name(&k))))?
                .to_cow()?
                .into_owned();
            let child = syngrasp::json::join(path, &key);
            let v = to_value(&v, &child, depth + 1)?;
            m.insert(key, v);
        }
        return Ok(Value::Object(m));
    }
    if let Ok(l) = obj.downcast::<PyList>() {
        return l
            .iter()
            .enumerate()
            .map(|(i, v)| to_value(&v, &syngrasp::json::index(path, i), depth + 1))
            .collect::<PyResult<_>>()
            .map(Value::Array);
    }
    if let Ok(t) = obj.downcast::<PyTuple>() {
        return t
            .iter()
            .enumerate()
            .map(|(i, v)| to_value(&v, &syngrasp::json::index(path, i), depth + 1))
            .collect::<PyResult<_>>()
            .map(Value::Array);
    }
    // numpy arrays and scalars (and anything else with the same protocol).
    if obj.hasattr("tolist")? {
        let plain = obj.call_method0("tolist")?;
        if !plain.hasattr("tolist")? {
            return to_value(&plain, path, depth + 1);
        }
    }
    Err(field_error(
        path,
        format!("expected a JSON value (dict, list, str, number, bool, None), got {}", type_name(obj)),
    ))
}

fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type().name().map(|n| n.to_string()).unwrap_or_else(|_| "an unknown type".into())
}

fn float_value(x: f64, path: &str) -> PyResult<Value> {
    Number::from_f64(x).map(Value::Number).ok_or_else(|| field_error(path, format!("must be a finite number, got {x}")))
}

/// The scene argument: JSON text (parsed as the CLI does) or a Python value.
fn scene_value(scene: &Bound<'_, PyAny>) -> PyResult<Value> {
    match scene.downcast::<PyString>() {
        Ok(s) => {
            let text = s.to_cow()?;
            if text.len() > syngrasp::limits::MAX_SCENE_BYTES {
                return Err(scene_error(&syngrasp::Error::parse(format!(
                    "scene is {} bytes, at most {} allowed",
                    text.len(),
                    syngrasp::limits::MAX_SCENE_BYTES
                ))));
            }
            syngrasp::json::parse_text(&text)
                .map_err(|e| scene_error(&syngrasp::Error::parse(format!("scene is not valid JSON: {e}"))))
        }
        Err(_) => to_value(scene, "", 0),
    }
}

/// `numpy.frombuffer`, looked up once.
static FROMBUFFER: GILOnceCell<PyObject> = GILOnceCell::new();

/// Runs a job with the GIL released and returns its result as a Python value.
fn run(py: Python<'_>, job: syngrasp::Result<Job>) -> PyResult<PyObject> {
    let job = job.map_err(|e| scene_error(&e))?;
    let out = match &job {
        // The typed results go straight into Python objects (no JSON text in between).
        Job::Analyze(scene) => {
            let r = py.allow_threads(|| syngrasp::report::analyze(scene)).map_err(|e| scene_error(&e))?;
            to_py::to_py(py, &r)?
        }
        Job::Plan(scene, opts) => {
            let p =
                py.allow_threads(|| syngrasp::synthesis::plan(scene, (**opts).clone())).map_err(|e| scene_error(&e))?;
            to_py::to_py(py, &p)?
        }
        Job::Close { .. } => {
            let out = py.allow_threads(|| sb::run_job(&job)).map_err(|e| scene_error(&e))?;
            text_to_py(py, &out.json)?
        }
    };
    Ok(out.unbind())
}

/// JSON text straight to Python objects (no intermediate `Value`): objects as dicts,
/// matrices (lists of equal rows of floats) as numpy arrays, the rest as lists.
fn text_to_py<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    use serde::de::DeserializeSeed;
    let mut de = serde_json::Deserializer::from_str(text);
    let node = Seed(py)
        .deserialize(&mut de)
        .map_err(|e| scene_error(&syngrasp::Error::numerical("result", format!("cannot read it: {e}"))))?;
    node.into_py(py)
}

struct Seed<'py>(Python<'py>);

impl<'de, 'py> serde::de::DeserializeSeed<'de> for Seed<'py> {
    type Value = Node<'py>;
    fn deserialize<D: serde::Deserializer<'de>>(self, d: D) -> Result<Node<'py>, D::Error> {
        d.deserialize_any(self)
    }
}

fn de_err<E: serde::de::Error>(e: PyErr) -> E {
    E::custom(e.to_string())
}

impl<'de, 'py> serde::de::Visitor<'de> for Seed<'py> {
    type Value = Node<'py>;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("any JSON value")
    }
    fn visit_bool<E: serde::de::Error>(self, b: bool) -> Result<Node<'py>, E> {
        Ok(Node::Obj(PyBool::new(self.0, b).to_owned().into_any()))
    }
    fn visit_i64<E: serde::de::Error>(self, i: i64) -> Result<Node<'py>, E> {
        let Ok(o) = i.into_pyobject(self.0);
        Ok(Node::Obj(o.into_any()))
    }
    fn visit_u64<E: serde::de::Error>(self, u: u64) -> Result<Node<'py>, E> {
        let Ok(o) = u.into_pyobject(self.0);
        Ok(Node::Obj(o.into_any()))
    }
    fn visit_f64<E: serde::de::Error>(self, x: f64) -> Result<Node<'py>, E> {
        Ok(Node::Float(x))
    }
    fn visit_str<E: serde::de::Error>(self, s: &str) -> Result<Node<'py>, E> {
        Ok(Node::Obj(PyString::new(self.0, s).into_any()))
    }
    fn visit_unit<E: serde::de::Error>(self) -> Result<Node<'py>, E> {
        Ok(Node::Obj(self.0.None().into_bound(self.0)))
    }
    fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<Node<'py>, A::Error> {
        let py = self.0;
        let mut nodes = Vec::new();
        while let Some(n) = seq.next_element_seed(Seed(py))? {
            nodes.push(n);
        }
        Node::list(py, nodes).map_err(de_err)
    }
    fn visit_map<A: serde::de::MapAccess<'de>>(self, mut map: A) -> Result<Node<'py>, A::Error> {
        let py = self.0;
        let d = PyDict::new(py);
        while let Some(k) = map.next_key::<std::borrow::Cow<'de, str>>()? {
            let v = map.next_value_seed(Seed(py))?;
            d.set_item(k.as_ref(), v.into_py(py).map_err(de_err)?).map_err(de_err)?;
        }
        Ok(Node::Obj(d.into_any()))
    }
}

/// A float64 numpy array of shape (rows, cols) from row-major values.
pub(crate) fn array<'py>(py: Python<'py>, flat: &[f64], rows: usize, cols: usize) -> PyResult<Bound<'py, PyAny>> {
    let mut bytes = Vec::with_capacity(flat.len() * 8);
    for x in flat {
        bytes.extend_from_slice(&x.to_le_bytes());
    }
    let frombuffer = FROMBUFFER
        .get_or_try_init(py, || -> PyResult<PyObject> { Ok(py.import("numpy")?.getattr("frombuffer")?.unbind()) })?;
    // A bytearray, so the array is writable.
    let buf = PyByteArray::new(py, &bytes);
    frombuffer.bind(py).call1((buf, "<f8"))?.call_method1("reshape", ((rows, cols),))
}

fn scene_of(py: Python<'_>, scene: &Bound<'_, PyAny>) -> PyResult<Box<syngrasp::Scene>> {
    let v = scene_value(scene)?;
    py.allow_threads(|| syngrasp::Scene::from_value(&v)).map(Box::new).map_err(|e| scene_error(&e))
}

/// analyze(scene, keys=None) -> dict
///
/// The analysis report of a scene (a dict, or JSON text, in the scene format), as
/// `syngrasp analyze` prints it; every matrix a numpy array of shape (rows, cols).
/// `keys` ("a,b.c" or a list) keeps only those keys, computing only what they show, as
/// `batch` does (a key under `wrench_space.epsilon_linf_exact` or
/// `wrench_space.epsilon_exact_cones` adds that exact epsilon).
/// Raises SceneError naming the field for a bad scene.
#[pyfunction]
#[pyo3(signature = (scene, keys=None))]
fn analyze(py: Python<'_>, scene: &Bound<'_, PyAny>, keys: Option<&Bound<'_, PyAny>>) -> PyResult<PyObject> {
    let keys = key_paths(keys)?;
    let s = scene_of(py, scene)?;
    match keys {
        None => run(py, Ok(Job::Analyze(s))),
        Some(keys) => {
            let job = Job::Analyze(s);
            let out = py.allow_threads(|| sb::run_job_keeping(&job, Some(&keys))).map_err(|e| scene_error(&e))?;
            Ok(text_to_py(py, &out.json)?.unbind())
        }
    }
}

/// The `keys` argument ("a,b.c", a list of keys, or None) as key paths.
fn key_paths(keys: Option<&Bound<'_, PyAny>>) -> PyResult<Option<Vec<KeyPath>>> {
    match keys {
        None => Ok(None),
        Some(k) if k.is_none() => Ok(None),
        Some(k) => {
            let text = match k.downcast::<PyString>() {
                Ok(s) => s.to_cow()?.into_owned(),
                Err(_) => k.try_iter()?.map(|x| x?.extract::<String>()).collect::<PyResult<Vec<_>>>()?.join(","),
            };
            Ok(Some(sb::parse_keys(&text).map_err(|e| scene_error(&e))?))
        }
    }
}

/// plan(scene, pregrasps=10, quality="gii", seed=1, offset=None, step=0.1) -> dict
///
/// The grasp planner on the scene's hand and solid object (as `syngrasp plan`): every
/// candidate ranked best first. `offset` is "toolbox", "none" or None (the hand's).
#[pyfunction]
#[pyo3(signature = (scene, pregrasps=10, quality="gii", seed=1, offset=None, step=0.1))]
fn plan(
    py: Python<'_>,
    scene: &Bound<'_, PyAny>,
    pregrasps: usize,
    quality: &str,
    seed: u64,
    offset: Option<&str>,
    step: f64,
) -> PyResult<PyObject> {
    use syngrasp::analysis::quality::QualityIndex;
    use syngrasp::synthesis::{OffsetMode, PlannerOptions};
    let s = scene_of(py, scene)?;
    let mut opts = PlannerOptions { pregrasps, seed, ..Default::default() };
    opts.quality = QualityIndex::parse(quality).ok_or_else(|| {
        field_error("quality", format!("unknown index '{quality}' (expected mev, gii, msvg, dtsc or uot)"))
    })?;
    opts.offset = match offset {
        None => None,
        Some("toolbox") => Some(OffsetMode::Toolbox),
        Some("none") => Some(OffsetMode::None),
        Some(o) => return Err(field_error("offset", format!("expected \"toolbox\", \"none\" or None, got '{o}'"))),
    };
    opts.close.step = step;
    run(py, Ok(Job::Plan(s, Box::new(opts))))
}

/// close(scene, step=0.1, synergy=False) -> dict
///
/// Closes the hand from the scene's pose and q on its solid object (as `syngrasp close`)
/// and returns the scene with the contacts found, ready for analyze().
#[pyfunction]
#[pyo3(signature = (scene, step=0.1, synergy=false))]
fn close(py: Python<'_>, scene: &Bound<'_, PyAny>, step: f64, synergy: bool) -> PyResult<PyObject> {
    let s = scene_of(py, scene)?;
    let opts = syngrasp::synthesis::CloseOptions { step, ..Default::default() };
    run(py, Ok(Job::Close { scene: s, opts, synergy }))
}

/// The iterator of batch().
#[pyclass(module = "syngrasp._native")]
struct BatchIter {
    input: Py<PyIterator>,
    keys: Option<Vec<KeyPath>>,
    pool: Pool,
    window: usize,
    ready: VecDeque<String>,
    line: usize,
    done: bool,
}

#[pymethods]
impl BatchIter {
    fn __iter__(slf: PyRef<'_, Self>) -> PyRef<'_, Self> {
        slf
    }

    fn __next__(&mut self, py: Python<'_>) -> PyResult<Option<PyObject>> {
        if self.ready.is_empty() && !self.done {
            self.fill(py)?;
        }
        match self.ready.pop_front() {
            Some(line) => Ok(Some(text_to_py(py, &line)?.unbind())),
            None => Ok(None),
        }
    }
}

impl BatchIter {
    /// Reads the next window of items and runs it in parallel with the GIL released.
    fn fill(&mut self, py: Python<'_>) -> PyResult<()> {
        let mut records: Vec<Record> = Vec::with_capacity(self.window);
        let mut input = self.input.bind(py).clone();
        while records.len() < self.window {
            let Some(item) = input.next() else {
                self.done = true;
                break;
            };
            let item = item?;
            self.line += 1;
            let line = self.line;
            let rec = match item.downcast::<PyString>() {
                Ok(s) => sb::parse_line(&s.to_cow()?, line),
                Err(_) => match to_value(&item, "", 0) {
                    Ok(v) => sb::record_from_value(&v, line),
                    Err(e) => {
                        let err = core_error(py, &e);
                        Record { id: line.into(), line, job: Err(err), scene_path: "" }
                    }
                },
            };
            records.push(rec);
        }
        if records.is_empty() {
            return Ok(());
        }
        let keys = self.keys.as_deref();
        let pool = &self.pool;
        let out = py.allow_threads(|| pool.map(records, &|r: Record| sb::output_line(&r, keys)));
        self.ready.extend(out);
        Ok(())
    }
}

/// A conversion error as the core's error (a `SceneError`'s field kept).
fn core_error(py: Python<'_>, e: &PyErr) -> syngrasp::Error {
    let text = e.value(py).to_string();
    let field = e.value(py).getattr("field").ok().and_then(|f| f.extract::<Option<String>>().ok()).flatten();
    match field {
        Some(path) => syngrasp::Error::Field { message: strip_path(&text, &path), path },
        None => syngrasp::Error::parse(text),
    }
}

/// `message` without its leading `path: `.
fn strip_path(message: &str, path: &str) -> String {
    message.strip_prefix(path).and_then(|m| m.strip_prefix(": ")).unwrap_or(message).to_string()
}

/// batch(items, keys=None, jobs=0, window=0) -> iterator of dicts
///
/// Runs every item (a scene dict, a job dict {"id", "scene"|"plan"|"close"}, or a JSON
/// line) on every core, a window of items at a time, and yields one record per item in
/// input order: {"id", "report"} / {"id", "plan"} / {"id", "scene"}, or {"id", "error":
/// {"line", "field", "kind", "message"}} for a bad item (the batch goes on). An item
/// without id gets its 1-based position. `keys` ("a,b.c" or a list) keeps only those
/// keys of each result; `jobs` worker threads (0 = every core); `window` items in flight
/// (0 = 32 per thread; at most 4096).
#[pyfunction]
#[pyo3(signature = (items, keys=None, jobs=0, window=0))]
fn batch(items: &Bound<'_, PyAny>, keys: Option<&Bound<'_, PyAny>>, jobs: usize, window: usize) -> PyResult<BatchIter> {
    let keys = key_paths(keys)?;
    if window > sb::MAX_WINDOW {
        return Err(PyValueError::new_err(format!("window: at most {} items in flight, got {window}", sb::MAX_WINDOW)));
    }
    let pool =
        Pool::new(jobs).map_err(|e| PyValueError::new_err(format!("cannot start {jobs} worker threads: {e}")))?;
    let window = if window > 0 { window } else { (sb::WINDOW_PER_THREAD * pool.threads()).min(sb::MAX_WINDOW) };
    Ok(BatchIter {
        input: items.try_iter()?.unbind(),
        keys,
        pool,
        window,
        ready: VecDeque::new(),
        line: 0,
        done: false,
    })
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("SceneError", m.py().get_type::<SceneError>())?;
    m.add_function(wrap_pyfunction!(analyze, m)?)?;
    m.add_function(wrap_pyfunction!(plan, m)?)?;
    m.add_function(wrap_pyfunction!(close, m)?)?;
    m.add_function(wrap_pyfunction!(batch, m)?)?;
    m.add_class::<BatchIter>()?;
    Ok(())
}
