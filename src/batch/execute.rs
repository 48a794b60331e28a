//! Running a record: its job's result (whole or kept to some keys) written as the output
//! record `{"id": ID, KEY: RESULT}`, or the error record naming the line and the field.

use super::keys::{filter_keys, options_for_keys, KeyPath};
use super::parse::{Job, Record};
use crate::error::{Error, Result};
use crate::scene::Scene;
use serde_json::{json, Value};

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
