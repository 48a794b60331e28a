//! Keeping some keys of a result (`--keys`, the Python `keys`): parsing the key paths,
//! filtering a result to them, and the analysis options that compute what the kept keys
//! show and no more.

use crate::error::{Error, Result};
use serde_json::{Map, Value};

/// A dotted key path into a result object (`wrench_space.epsilon_l1`; a numeric segment
/// indexes an array: `contacts.0.point`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct KeyPath(pub Vec<String>);

/// Most keys of one [`parse_keys`] list.
pub const MAX_KEYS: usize = 4096;

/// Most segments of one key path: the report is nested far less deep, and a record nested
/// as deep as a key must stay within what JSON readers (the batch's own `--resume`
/// included) take.
pub const MAX_KEY_DEPTH: usize = 16;

/// Parses `a,b.c` into key paths (at most [`MAX_KEYS`], each at most [`MAX_KEY_DEPTH`]
/// segments). Errors name the flag `--keys` (or `keys`).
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
    if keys.len() > MAX_KEYS {
        return Err(Error::field("keys", format!("{} keys, at most {MAX_KEYS} allowed", keys.len())));
    }
    if let Some(k) = keys.iter().find(|k| k.0.len() > MAX_KEY_DEPTH) {
        let shown: String = k.0[..3].join(".");
        return Err(Error::field(
            "keys",
            format!("'{shown}...' has {} segments, at most {MAX_KEY_DEPTH} allowed", k.0.len()),
        ));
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
/// where `v` lacks it. A key under another kept key adds nothing: the whole value is kept
/// as it is (a `null` section stays `null`, whatever the order of the keys).
pub fn filter_keys(v: &Value, keys: &[KeyPath]) -> Value {
    let covered = |k: &KeyPath| keys.iter().any(|p| p.0.len() < k.0.len() && k.0.starts_with(&p.0));
    let mut out = Map::new();
    for k in keys.iter().filter(|k| !covered(k)) {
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
    /// The exactly found L-infinity epsilon (`wrench_space.epsilon_linf_exact`), likewise
    /// only for a key naming it.
    pub linf_exact: bool,
}

/// What of the wrench space a result kept to `keys` shows: all the whole report has of it
/// for `wrench_space`, `warnings` and `warnings.wrench_space` (the warnings say what was
/// computed); the exact-cone epsilon only for a key under `wrench_space.epsilon_exact_cones`,
/// the exactly found L-infinity epsilon only for one under `wrench_space.epsilon_linf_exact`.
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
            ["wrench_space", "epsilon_linf_exact", ..] => {
                shown.any = true;
                shown.linf_exact = true;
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
        wrench_space_linf_exact: shown.linf_exact,
        subspaces: false,
        contact_forces: false,
        homogeneous_solution: false,
        ..Default::default()
    };
    for k in keys {
        let key = match k.0.as_slice() {
            [w] if w == "warnings" => {
                return crate::analysis::Options {
                    wrench_space_exact_cones: shown.exact_cones,
                    wrench_space_linf_exact: shown.linf_exact,
                    ..Default::default()
                }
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
#[cfg(test)]
mod tests {
    use super::*;
    use crate::batch::{output, output_line, parse_line, run_job};
    use serde_json::json;

    #[test]
    fn keys_filter_nested_paths_and_null_for_missing() {
        let v = json!({"a": 1, "b": {"c": 2, "d": 3}, "e": [10, 20]});
        let keys = parse_keys("a, b.c,e.1,x.y").unwrap();
        assert_eq!(filter_keys(&v, &keys), json!({"a": 1, "b": {"c": 2}, "e": {"1": 20}, "x": {"y": null}}));
        assert!(parse_keys(" , ").is_err());
        assert_eq!(parse_keys("a..b").unwrap_err().path(), Some("keys"));
        // A key under a kept key adds nothing, in either order: a null section stays null.
        let v = json!({"a": null, "b": {"c": 2, "d": 3}});
        for keys in ["a,a.x,b.c,b", "a.x,a,b,b.c"] {
            assert_eq!(
                filter_keys(&v, &parse_keys(keys).unwrap()),
                json!({"a": null, "b": {"c": 2, "d": 3}}),
                "{keys}"
            );
        }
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
        let exact_linf = |k: &str| options_for_keys(&parse_keys(k).unwrap()).wrench_space_linf_exact;
        assert!(!exact_linf("wrench_space,warnings") && !exact_linf("wrench_space.epsilon_linf"));
        assert!(
            exact_linf("wrench_space.epsilon_linf_exact.value")
                && exact_linf("warnings,wrench_space.epsilon_linf_exact")
        );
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
}
