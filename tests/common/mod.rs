//! Shared helpers of the integration tests: reading the reference cases of
//! `tests/reference` and comparing numbers, matrices and subspaces.
#![allow(dead_code)]

pub mod exports;

use serde_json::Value;
use std::path::PathBuf;
use syngrasp::math::{orth_default_tol, singular_values, Mat};

/// The reference cases made with the original toolbox: `SYNGRASP_REFERENCE` when set
/// (and not empty), else `tests/reference` in the repository (its README says where they
/// come from).
pub fn reference_dir() -> PathBuf {
    match std::env::var_os("SYNGRASP_REFERENCE") {
        Some(dir) if !dir.is_empty() => PathBuf::from(dir),
        _ => PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/reference"),
    }
}

/// Every `cases/*.json`, sorted by name, as `(name, document)`.
pub fn cases() -> Vec<(String, Value)> {
    let dir = reference_dir().join("cases");
    let mut out: Vec<(String, Value)> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| {
            panic!(
                "cannot read the reference cases in {}: {e} (they are in the repository's tests/reference; \
                 SYNGRASP_REFERENCE=DIR points elsewhere)",
                dir.display()
            )
        })
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.extension().map(|x| x == "json").unwrap_or(false))
        .map(|p| {
            let text = std::fs::read_to_string(&p).unwrap();
            (p.file_stem().unwrap().to_string_lossy().to_string(), serde_json::from_str(&text).unwrap())
        })
        .collect();
    out.sort_by(|a, b| a.0.cmp(&b.0));
    assert!(out.len() >= 20, "expected the reference cases in {}", dir.display());
    out
}

/// A paper example document `paper/NAME.json`.
pub fn paper(name: &str) -> Value {
    let p = reference_dir().join("paper").join(format!("{name}.json"));
    serde_json::from_str(&std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))).unwrap()
}

/// A JSON number, array or array of arrays as a matrix (a vector becomes a column).
pub fn to_mat(v: &Value) -> Option<Mat> {
    if let Some(re) = v.get("re") {
        // A complex value of the toolbox: its real part.
        return to_mat(re);
    }
    match v {
        Value::Number(n) => Some(Mat::from_element(1, 1, n.as_f64()?)),
        Value::Array(rows) if rows.is_empty() => Some(Mat::zeros(0, 0)),
        Value::Array(rows) => {
            if rows[0].is_array() {
                let r: Vec<Vec<f64>> = rows
                    .iter()
                    .map(|row| row.as_array().map(|a| a.iter().map(|x| x.as_f64().unwrap_or(f64::NAN)).collect()))
                    .collect::<Option<_>>()?;
                let c = r[0].len();
                if r.iter().any(|row| row.len() != c) {
                    return None;
                }
                Some(Mat::from_fn(r.len(), c, |i, j| r[i][j]))
            } else {
                let x: Vec<f64> = rows.iter().map(|x| x.as_f64().unwrap_or(f64::NAN)).collect();
                Some(Mat::from_column_slice(x.len(), 1, &x))
            }
        }
        _ => None,
    }
}

/// Flattens nested arrays of numbers into one list.
pub fn flatten(v: &Value) -> Vec<f64> {
    match v {
        Value::Number(n) => vec![n.as_f64().unwrap_or(f64::NAN)],
        Value::Array(a) => a.iter().flat_map(flatten).collect(),
        Value::Null => vec![f64::NAN],
        _ => vec![],
    }
}

/// Entry-wise comparison relative to the reference's largest entry:
/// `max |a - b| <= rtol * max(max |b|, floor)`.
pub fn close(ours: &[f64], theirs: &[f64], rtol: f64, floor: f64) -> Result<(), String> {
    if ours.len() != theirs.len() {
        return Err(format!("length {} != reference {}", ours.len(), theirs.len()));
    }
    let scale = theirs.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(floor);
    let mut worst = (0.0, 0);
    for (i, (a, b)) in ours.iter().zip(theirs).enumerate() {
        let d = (a - b).abs();
        if !d.is_finite() {
            return Err(format!("entry {i}: ours {a}, reference {b}"));
        }
        if d > worst.0 {
            worst = (d, i);
        }
    }
    if worst.0 > rtol * scale {
        let i = worst.1;
        return Err(format!(
            "entry {i}: ours {}, reference {} (|diff| {:.3e} > {rtol:.0e} * {scale:.3e})",
            ours[i], theirs[i], worst.0
        ));
    }
    Ok(())
}

/// Compares two JSON values as flattened numbers.
pub fn close_json(ours: &Value, theirs: &Value, rtol: f64) -> Result<(), String> {
    close(&flatten(ours), &flatten(theirs), rtol, 1e-12)
}

/// Column spaces equal: same dimension and every principal angle ~ 0. Both bases are
/// orthonormalised first (the toolbox's bases are not always orthonormal).
pub fn same_subspace(ours: &Mat, theirs: &Mat, tol: f64) -> Result<(), String> {
    same_subspace_rank_rtol(ours, theirs, tol, 0.0)
}

/// As [`same_subspace`], with rank decided by `sigma > rank_rtol * sigma_max` (for bases
/// whose round-off directions, e.g. after the toolbox's `1e-7` entry clipping, are noise).
/// `rank_rtol = 0` uses Octave's default tolerance.
pub fn same_subspace_rank_rtol(ours: &Mat, theirs: &Mat, tol: f64, rank_rtol: f64) -> Result<(), String> {
    let orth = |m: &Mat| -> Option<Mat> {
        if rank_rtol > 0.0 {
            let s = singular_values(m)?;
            // Relative to the largest singular value, and never below rank_rtol itself
            // (the bases compared this way have unit-norm columns).
            syngrasp::math::orth(m, rank_rtol * s.first().copied().unwrap_or(0.0).max(1.0))
        } else {
            orth_default_tol(m)
        }
    };
    if ours.nrows() != theirs.nrows() && ours.ncols() > 0 && theirs.ncols() > 0 {
        return Err(format!("ambient dimension {} != reference {}", ours.nrows(), theirs.nrows()));
    }
    let a = if ours.ncols() == 0 { ours.clone() } else { orth(ours).ok_or("svd failed")? };
    let b = if theirs.ncols() == 0 { theirs.clone() } else { orth(theirs).ok_or("svd failed")? };
    if a.ncols() != b.ncols() {
        return Err(format!("dimension {} != reference {}", a.ncols(), b.ncols()));
    }
    if a.ncols() == 0 {
        return Ok(());
    }
    let cos = singular_values(&(a.transpose() * &b)).ok_or("svd failed")?;
    let worst = cos.iter().fold(1.0f64, |m, &c| m.min(c));
    if 1.0 - worst > tol {
        return Err(format!("subspaces differ: smallest principal cosine {worst:.12}"));
    }
    Ok(())
}

/// Two lists equal as multisets (sorted, then compared entry-wise relative to the largest).
pub fn same_set(ours: &[f64], theirs: &[f64], rtol: f64, floor: f64) -> Result<(), String> {
    let mut a = ours.to_vec();
    let mut b = theirs.to_vec();
    a.sort_by(|x, y| x.partial_cmp(y).unwrap_or(std::cmp::Ordering::Equal));
    b.sort_by(|x, y| x.partial_cmp(y).unwrap_or(std::cmp::Ordering::Equal));
    close(&a, &b, rtol, floor)
}
