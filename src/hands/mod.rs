//! The six built-in hands of SynGrasp 2.2 and the Santello synergies, embedded as the
//! JSON of `shared/hands` (DH tables `[alpha, a, theta, d]`, bases, limits), and the
//! parser of custom hands in the same layout.

use crate::error::{Error, Result};
use crate::json::{self, index, join};
use crate::kinematics::{Finger, HandModel, Link};
use crate::limits;
use crate::math::{Mat, Real, Vec3};
use serde_json::Value;
use std::f64::consts::FRAC_PI_2;
use std::sync::OnceLock;

/// Names of the built-in hands, in the order the app lists them.
pub const BUILTIN_NAMES: [&str; 6] =
    ["paradigmatic", "human24", "three_fingered", "dlr_hit2", "modular", "underactuated1"];

fn builtin_source(name: &str) -> Option<&'static str> {
    Some(match name {
        "paradigmatic" => include_str!("data/paradigmatic.json"),
        "human24" => include_str!("data/human24.json"),
        "three_fingered" => include_str!("data/three_fingered.json"),
        "dlr_hit2" => include_str!("data/dlr_hit2.json"),
        "modular" => include_str!("data/modular.json"),
        "underactuated1" => include_str!("data/underactuated1.json"),
        _ => return None,
    })
}

/// A built-in hand by name, with its wrist at the identity.
pub fn builtin(name: &str) -> Result<HandModel> {
    // Parsed once per hand and cached: the page re-analyses on every slider move.
    static CACHE: [OnceLock<Result<HandModel>>; 6] = [const { OnceLock::new() }; 6];
    let i = BUILTIN_NAMES.iter().position(|n| *n == name).ok_or_else(|| {
        Error::field("hand.model", format!("unknown hand '{name}' (expected one of: {})", BUILTIN_NAMES.join(", ")))
    })?;
    CACHE[i]
        .get_or_init(|| {
            let src =
                builtin_source(name).ok_or_else(|| Error::field("hand.model", format!("unknown hand '{name}'")))?;
            let v: Value = serde_json::from_str(src).map_err(|e| Error::parse(format!("built-in hand {name}: {e}")))?;
            parse_hand(&v, "hand", false)
        })
        .clone()
}

/// The Santello et al. synergies of the paradigmatic hand: `(qm, S)`, the mean posture
/// (20) and the 20 x 15 synergy matrix (columns by decreasing significance), as
/// `SGsantelloSynergies`.
pub fn santello() -> Result<(Vec<Real>, Mat)> {
    static CACHE: OnceLock<Result<(Vec<Real>, Mat)>> = OnceLock::new();
    CACHE.get_or_init(parse_santello).clone()
}

fn parse_santello() -> Result<(Vec<Real>, Mat)> {
    let v: Value = serde_json::from_str(include_str!("data/santello_synergies.json"))
        .map_err(|e| Error::parse(format!("santello synergies: {e}")))?;
    let s = json::matrix_rc(&v["S"], "santello.S", 20, 15)?;
    let qm_v = &v["qm"];
    // Stored as a 1x20 row or a flat array.
    let qm = match qm_v.as_array().and_then(|a| a.first()) {
        Some(Value::Array(_)) => json::numbers_n(&qm_v[0], "santello.qm[0]", 20)?,
        _ => json::numbers_n(qm_v, "santello.qm", 20)?,
    };
    Ok((qm, s))
}

/// Parses a hand: `{"name", "fingers": [{"dh": [[alpha, a, theta, d], ...], "base": 4x4,
/// "name"?, "axes"?}], "limits"?: [[min, max], ...]}`. `strict` rejects unknown keys
/// (custom hands from users); the embedded files carry documentation keys.
/// DH `theta` is ignored as `SGmoveHand` replaces it by the joint value.
pub fn parse_hand(v: &Value, path: &str, strict: bool) -> Result<HandModel> {
    let obj = json::object(v, path)?;
    if strict {
        json::no_unknown_keys(obj, &["name", "fingers", "limits", "joint_limits", "kind", "hand_type", "units"], path)?;
        for key in ["kind", "hand_type", "units"] {
            if let Some(x) = obj.get(key).filter(|x| !x.is_null()) {
                json::string(x, &join(path, key))?;
            }
        }
        if obj.contains_key("limits") && obj.contains_key("joint_limits") {
            return Err(Error::field(join(path, "joint_limits"), "give limits or joint_limits, not both"));
        }
    }
    let name = match obj.get("name") {
        Some(n) => json::string(n, &join(path, "name"))?.to_string(),
        None => "custom".to_string(),
    };
    if name.len() > limits::MAX_NAME_LEN {
        return Err(Error::field(join(path, "name"), format!("is longer than {} characters", limits::MAX_NAME_LEN)));
    }
    let kind =
        obj.get("hand_type").or_else(|| obj.get("kind")).and_then(|k| k.as_str()).unwrap_or("custom").to_string();
    let fpath = join(path, "fingers");
    let fingers_v = json::array(obj.get("fingers").ok_or_else(|| Error::field(&fpath, "is required"))?, &fpath)?;
    if fingers_v.is_empty() {
        return Err(Error::field(&fpath, "a hand needs at least one finger"));
    }
    if fingers_v.len() > limits::MAX_FINGERS {
        return Err(Error::field(
            &fpath,
            format!("has {} fingers, at most {} allowed", fingers_v.len(), limits::MAX_FINGERS),
        ));
    }
    let mut fingers = Vec::with_capacity(fingers_v.len());
    for (i, fv) in fingers_v.iter().enumerate() {
        fingers.push(parse_finger(fv, &index(&fpath, i), i, strict)?);
    }
    let nq: usize = fingers.iter().map(|f| f.n_joints()).sum();
    if nq > limits::MAX_JOINTS {
        return Err(Error::field(&fpath, format!("has {nq} joints in all, at most {} allowed", limits::MAX_JOINTS)));
    }
    let lim_key = if obj.contains_key("limits") { "limits" } else { "joint_limits" };
    let limits = match obj.get(lim_key) {
        None | Some(Value::Null) => vec![(0.0, FRAC_PI_2); nq],
        Some(lv) => {
            let lpath = join(path, lim_key);
            let m = json::matrix_rc(lv, &lpath, nq, 2)?;
            (0..nq).map(|i| (m[(i, 0)], m[(i, 1)])).collect()
        }
    };
    Ok(HandModel { name, kind, fingers, limits, ..HandModel::default() })
}

fn parse_finger(v: &Value, path: &str, i: usize, strict: bool) -> Result<Finger> {
    let obj = json::object(v, path)?;
    if strict {
        json::no_unknown_keys(obj, &["name", "dh", "base", "axes", "n_joints"], path)?;
    }
    let name = match obj.get("name") {
        Some(n) => json::string(n, &join(path, "name"))?.chars().take(limits::MAX_NAME_LEN).collect(),
        None => format!("finger{i}"),
    };
    let dpath = join(path, "dh");
    let rows = json::array(obj.get("dh").ok_or_else(|| Error::field(&dpath, "is required"))?, &dpath)?;
    if rows.is_empty() {
        return Err(Error::field(&dpath, "a finger needs at least one joint"));
    }
    if rows.len() > limits::MAX_JOINTS_PER_FINGER {
        return Err(Error::field(
            &dpath,
            format!("has {} rows, at most {} allowed", rows.len(), limits::MAX_JOINTS_PER_FINGER),
        ));
    }
    let mut dh = Mat::zeros(rows.len(), 4);
    for (k, row) in rows.iter().enumerate() {
        let rpath = index(&dpath, k);
        let n = json::array(row, &rpath)?.len();
        if n != 4 {
            return Err(Error::field(rpath, format!("expected 4 values [alpha, a, theta, d], got {n}")));
        }
        for (j, x) in json::numbers_n(row, &rpath, 4)?.into_iter().enumerate() {
            dh[(k, j)] = x;
        }
    }
    if strict {
        if let Some(n) = obj.get("n_joints").filter(|x| !x.is_null()) {
            let npath = join(path, "n_joints");
            let n = json::uint(n, &npath)?;
            if n != dh.nrows() {
                return Err(Error::field(npath, format!("expected {} (the rows of dh), got {n}", dh.nrows())));
            }
        }
    }
    let bpath = join(path, "base");
    let base = match obj.get("base") {
        Some(b) => json::finger_base(b, &bpath)?,
        None => crate::math::Mat4::identity(),
    };
    let axes: Vec<Vec3> = match obj.get("axes") {
        None | Some(Value::Null) => vec![Vec3::z(); dh.nrows()],
        Some(a) => {
            let apath = join(path, "axes");
            let m = json::matrix_rc(a, &apath, dh.nrows(), 3)?;
            (0..dh.nrows())
                .map(|k| {
                    let ax = Vec3::new(m[(k, 0)], m[(k, 1)], m[(k, 2)]);
                    let n = ax.norm();
                    if n < 1e-9 {
                        Err(Error::field(index(&apath, k), "a joint axis must not be zero"))
                    } else {
                        Ok(ax / n)
                    }
                })
                .collect::<Result<_>>()?
        }
    };
    let links =
        (0..dh.nrows()).map(|k| Link { axis: axes[k], ..Link::dh(dh[(k, 0)], dh[(k, 1)], dh[(k, 3)]) }).collect();
    Ok(Finger { name, base, links })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_builtin_parses() {
        for n in BUILTIN_NAMES {
            let h = builtin(n).unwrap();
            assert_eq!(h.limits.len(), h.nq(), "{n}");
        }
        assert_eq!(builtin("paradigmatic").unwrap().nq(), 20);
        assert_eq!(builtin("human24").unwrap().nq(), 24);
        assert_eq!(builtin("three_fingered").unwrap().nq(), 8);
    }

    #[test]
    fn santello_shapes() {
        let (qm, s) = santello().unwrap();
        assert_eq!(qm.len(), 20);
        assert_eq!(s.shape(), (20, 15));
        // Row 9 (middle abduction) is zero in the toolbox's data.
        assert!(s.row(8).amax() == 0.0);
    }

    #[test]
    fn unknown_hand_names_field() {
        let e = builtin("robotiq").unwrap_err();
        assert_eq!(e.path(), Some("hand.model"));
    }
}
