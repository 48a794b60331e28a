//! Typed reading of JSON values with errors that name the field by its JSON path.

use crate::error::{Error, Result};
use crate::limits;
use crate::math::{Mat, Mat3, Mat4, Real, Vec3};
use serde_json::{Map, Value};

/// A JSON value together with its path in the document (for error messages).
#[derive(Clone, Copy)]
pub struct At<'a> {
    pub value: &'a Value,
    pub path: &'a str,
}

/// Joins a parent path and a key: `("", "q") -> "q"`, `("object", "center") -> "object.center"`.
pub fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

/// `path[i]`.
pub fn index(path: &str, i: usize) -> String {
    format!("{path}[{i}]")
}

/// A short description of a JSON value's type, for "expected X, got Y" messages.
pub fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

/// The object at `path`, or an error naming it.
pub fn object<'a>(v: &'a Value, path: &str) -> Result<&'a Map<String, Value>> {
    v.as_object().ok_or_else(|| Error::field(path, format!("expected an object, got {}", kind(v))))
}

/// Rejects keys of `obj` not in `allowed` (a typo should not be silently ignored); the
/// message suggests the allowed key nearest to a misspelt one.
pub fn no_unknown_keys(obj: &Map<String, Value>, allowed: &[&str], path: &str) -> Result<()> {
    for k in obj.keys() {
        if !allowed.contains(&k.as_str()) {
            let hint = match suggestion(k, allowed) {
                Some(s) => format!("did you mean '{s}'? "),
                None => String::new(),
            };
            return Err(Error::field(
                join(path, k),
                format!("unknown field ({hint}expected one of: {})", allowed.join(", ")),
            ));
        }
    }
    Ok(())
}

/// The allowed key nearest to `key` (case-insensitive edit distance at most 2 and at most
/// half the allowed key's length; ties go to the longest common prefix), if any.
fn suggestion<'a>(key: &str, allowed: &[&'a str]) -> Option<&'a str> {
    if key.len() > limits::MAX_NAME_LEN {
        return None;
    }
    let key: Vec<char> = key.to_lowercase().chars().collect();
    allowed
        .iter()
        .map(|a| {
            let b: Vec<char> = a.to_lowercase().chars().collect();
            let prefix = key.iter().zip(&b).take_while(|(x, y)| x == y).count();
            (edit_distance(&key, &b), std::cmp::Reverse(prefix), *a)
        })
        .filter(|&(d, _, a)| d <= 2 && d <= a.chars().count() / 2)
        .min_by_key(|&(d, p, _)| (d, p))
        .map(|(_, _, a)| a)
}

/// Levenshtein distance.
pub(crate) fn edit_distance(a: &[char], b: &[char]) -> usize {
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.iter().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for (j, cb) in b.iter().enumerate() {
            cur[j + 1] = (prev[j] + usize::from(ca != cb)).min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}

/// Parses JSON text into a value like `serde_json::from_str`, but rejects an object with
/// a repeated key (which `serde_json` resolves silently by keeping the last one).
pub fn parse_text(text: &str) -> std::result::Result<Value, serde_json::Error> {
    let mut de = serde_json::Deserializer::from_str(text);
    let v = serde::Deserialize::deserialize(&mut de).map(|StrictValue(v)| v)?;
    de.end()?;
    Ok(v)
}

/// A `Value` whose objects have no repeated keys.
struct StrictValue(Value);

impl<'de> serde::Deserialize<'de> for StrictValue {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        d.deserialize_any(StrictVisitor).map(StrictValue)
    }
}

struct StrictVisitor;

impl<'de> serde::de::Visitor<'de> for StrictVisitor {
    type Value = Value;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("any JSON value")
    }
    fn visit_bool<E>(self, b: bool) -> std::result::Result<Value, E> {
        Ok(Value::Bool(b))
    }
    fn visit_i64<E>(self, i: i64) -> std::result::Result<Value, E> {
        Ok(Value::Number(i.into()))
    }
    fn visit_u64<E>(self, u: u64) -> std::result::Result<Value, E> {
        Ok(Value::Number(u.into()))
    }
    fn visit_f64<E>(self, x: f64) -> std::result::Result<Value, E> {
        Ok(num(x))
    }
    fn visit_str<E>(self, s: &str) -> std::result::Result<Value, E> {
        Ok(Value::String(s.to_string()))
    }
    fn visit_string<E>(self, s: String) -> std::result::Result<Value, E> {
        Ok(Value::String(s))
    }
    fn visit_unit<E>(self) -> std::result::Result<Value, E> {
        Ok(Value::Null)
    }
    fn visit_none<E>(self) -> std::result::Result<Value, E> {
        Ok(Value::Null)
    }
    fn visit_some<D: serde::Deserializer<'de>>(self, d: D) -> std::result::Result<Value, D::Error> {
        serde::Deserialize::deserialize(d).map(|StrictValue(v)| v)
    }
    fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> std::result::Result<Value, A::Error> {
        let mut out = Vec::new();
        while let Some(StrictValue(v)) = seq.next_element()? {
            out.push(v);
        }
        Ok(Value::Array(out))
    }
    fn visit_map<A: serde::de::MapAccess<'de>>(self, mut map: A) -> std::result::Result<Value, A::Error> {
        let mut out = Map::new();
        while let Some(k) = map.next_key::<String>()? {
            if out.contains_key(&k) {
                return Err(serde::de::Error::custom(format_args!("duplicate field `{k}`")));
            }
            let StrictValue(v) = map.next_value()?;
            out.insert(k, v);
        }
        Ok(Value::Object(out))
    }
}

/// A finite number of magnitude at most [`limits::MAX_MAGNITUDE`] (larger values would
/// overflow the analysis into infinities).
pub fn number(v: &Value, path: &str) -> Result<Real> {
    match v.as_f64() {
        Some(x) if x.is_finite() && x.abs() <= limits::MAX_MAGNITUDE => Ok(x),
        Some(x) if x.is_finite() => Err(Error::field(
            path,
            format!("must be a number of magnitude at most {:e}, got {x:e}", limits::MAX_MAGNITUDE),
        )),
        Some(_) => Err(Error::field(path, "must be a finite number")),
        None => Err(Error::field(path, format!("expected a number, got {}", kind(v)))),
    }
}

/// A non-negative integer.
pub fn uint(v: &Value, path: &str) -> Result<usize> {
    if let Some(u) = v.as_u64() {
        return usize::try_from(u).map_err(|_| Error::field(path, "is too large"));
    }
    match v.as_f64() {
        Some(x) if x.is_finite() && x >= 0.0 && x.fract() == 0.0 && x < 1e15 => Ok(x as usize),
        Some(_) => Err(Error::field(path, "expected a non-negative integer")),
        None => Err(Error::field(path, format!("expected a non-negative integer, got {}", kind(v)))),
    }
}

/// A boolean.
pub fn boolean(v: &Value, path: &str) -> Result<bool> {
    v.as_bool().ok_or_else(|| Error::field(path, format!("expected true or false, got {}", kind(v))))
}

/// A string.
pub fn string<'a>(v: &'a Value, path: &str) -> Result<&'a str> {
    v.as_str().ok_or_else(|| Error::field(path, format!("expected a string, got {}", kind(v))))
}

/// An array of any length.
pub fn array<'a>(v: &'a Value, path: &str) -> Result<&'a Vec<Value>> {
    v.as_array().ok_or_else(|| Error::field(path, format!("expected an array, got {}", kind(v))))
}

/// An array of finite numbers of any length (at most `max`).
pub fn numbers(v: &Value, path: &str, max: usize) -> Result<Vec<Real>> {
    let a = array(v, path)?;
    if a.len() > max {
        return Err(Error::field(path, format!("has {} values, at most {max} allowed", a.len())));
    }
    a.iter().enumerate().map(|(i, x)| number(x, &index(path, i))).collect()
}

/// An array of exactly `n` finite numbers.
pub fn numbers_n(v: &Value, path: &str, n: usize) -> Result<Vec<Real>> {
    let a = array(v, path)?;
    if a.len() != n {
        return Err(Error::field(path, format!("expected {n} values, got {}", a.len())));
    }
    a.iter().enumerate().map(|(i, x)| number(x, &index(path, i))).collect()
}

/// A 3-vector.
pub fn vec3(v: &Value, path: &str) -> Result<Vec3> {
    let x = numbers_n(v, path, 3)?;
    Ok(Vec3::new(x[0], x[1], x[2]))
}

/// A matrix as an array of rows, any size up to `max_rows x max_cols`; all rows equal length.
pub fn matrix(v: &Value, path: &str, max_rows: usize, max_cols: usize) -> Result<Mat> {
    let rows = array(v, path)?;
    if rows.len() > max_rows {
        return Err(Error::field(path, format!("has {} rows, at most {max_rows} allowed", rows.len())));
    }
    let mut data: Vec<Vec<Real>> = Vec::with_capacity(rows.len());
    for (i, r) in rows.iter().enumerate() {
        let rp = index(path, i);
        let row = numbers(r, &rp, max_cols)?;
        if let Some(first) = data.first() {
            if row.len() != first.len() {
                return Err(Error::field(rp, format!("expected {} values (as row 0), got {}", first.len(), row.len())));
            }
        }
        data.push(row);
    }
    let c = data.first().map(|r| r.len()).unwrap_or(0);
    Ok(Mat::from_fn(data.len(), c, |i, j| data[i][j]))
}

/// A matrix of exactly `r x c`.
pub fn matrix_rc(v: &Value, path: &str, r: usize, c: usize) -> Result<Mat> {
    let rows = array(v, path)?;
    if rows.len() != r {
        return Err(Error::field(path, format!("expected a {r}x{c} matrix ({r} rows), got {} rows", rows.len())));
    }
    let mut m = Mat::zeros(r, c);
    for (i, row) in rows.iter().enumerate() {
        let vals = numbers_n(row, &index(path, i), c)?;
        for (j, x) in vals.into_iter().enumerate() {
            m[(i, j)] = x;
        }
    }
    Ok(m)
}

/// A homogeneous 4x4 transform: last row `[0 0 0 1]`, rotation block orthonormal with
/// determinant +1 (to `1e-6`).
pub fn pose(v: &Value, path: &str) -> Result<Mat4> {
    pose_with(v, path, false)
}

/// A finger base: as [`pose`] but a reflection (determinant -1) is accepted, because
/// SynGrasp's own hands use some (e.g. fingers 2 and 3 of `SG3Fingered`).
pub fn finger_base(v: &Value, path: &str) -> Result<Mat4> {
    pose_with(v, path, true)
}

fn pose_with(v: &Value, path: &str, allow_reflection: bool) -> Result<Mat4> {
    let m = matrix_rc(v, path, 4, 4)?;
    let t = Mat4::from_fn(|i, j| m[(i, j)]);
    let last = [t[(3, 0)], t[(3, 1)], t[(3, 2)], t[(3, 3)]];
    if (last[0].abs() + last[1].abs() + last[2].abs() + (last[3] - 1.0).abs()) > 1e-9 {
        return Err(Error::field(
            index(path, 3),
            format!("last row of a homogeneous transform must be [0, 0, 0, 1], got {last:?}"),
        ));
    }
    check_rotation(&crate::math::rotation(&t), path, allow_reflection)?;
    Ok(t)
}

/// A 3x3 rotation matrix (orthonormal, determinant +1 to `1e-6`).
pub fn rotation3(v: &Value, path: &str) -> Result<Mat3> {
    let m = matrix_rc(v, path, 3, 3)?;
    let r = Mat3::from_fn(|i, j| m[(i, j)]);
    check_rotation(&r, path, false)?;
    Ok(r)
}

fn check_rotation(r: &Mat3, path: &str, allow_reflection: bool) -> Result<()> {
    let err = (r.transpose() * r - Mat3::identity()).amax();
    let det = r.determinant();
    let det_ok = (det - 1.0).abs() <= 1e-6 || (allow_reflection && (det + 1.0).abs() <= 1e-6);
    if err > 1e-6 || !det_ok {
        return Err(Error::field(
            path,
            format!("rotation part is not a rotation (|R'R - I| = {err:.2e}, det = {:.6})", r.determinant()),
        ));
    }
    Ok(())
}

/// Matrix to JSON rows.
pub fn mat_to_json(m: &Mat) -> Value {
    Value::Array((0..m.nrows()).map(|i| Value::Array((0..m.ncols()).map(|j| num(m[(i, j)])).collect())).collect())
}

/// A number to JSON; non-finite becomes `null` (JSON has no NaN).
pub fn num(x: Real) -> Value {
    serde_json::Number::from_f64(x).map(Value::Number).unwrap_or(Value::Null)
}

/// A vector to JSON.
pub fn vec_to_json(v: &[Real]) -> Value {
    Value::Array(v.iter().map(|&x| num(x)).collect())
}

/// A 3-vector to JSON.
pub fn vec3_to_json(v: &Vec3) -> Value {
    vec_to_json(&[v.x, v.y, v.z])
}

/// A 4x4 transform to JSON rows.
pub fn mat4_to_json(m: &Mat4) -> Value {
    Value::Array((0..4).map(|i| Value::Array((0..4).map(|j| num(m[(i, j)])).collect())).collect())
}
