//! Reading an input line into a [`Record`]: its id and its [`Job`] (an analysis, a plan or
//! a closing), or the error naming the field of the line that prevents it.

use crate::error::{Error, Result};
use crate::json;
use crate::scene::Scene;
use serde_json::{json, Value};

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

/// Reads one parsed line (see the [`crate::batch`] docs). Never fails: a bad line is a
/// record whose `job` is the error.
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

#[cfg(test)]
mod tests {
    use super::*;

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
}
