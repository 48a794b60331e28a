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
    parse_text_at(text).map_err(|e| e.error)
}

/// Parses a whole document (`what` names it in messages, e.g. `"scene"`) as [`parse_text`],
/// with the errors of the core:
///
/// - a number beyond the range of `f64` (`1e400`, valid JSON but no `f64`) is an
///   [`Error::Field`] at the JSON path of the value, like every other bad value
///   (`q[0]: number out of range at line 1 column 57 (...)`);
/// - anything else that is not JSON is an [`Error::Parse`]
///   (`scene is not valid JSON: expected value at line 1 column 3`).
pub fn parse_document(text: &str, what: &str) -> Result<Value> {
    parse_text_at(text).map_err(|e| {
        if e.is_number_out_of_range() && !e.path.is_empty() {
            Error::field(
                e.path,
                format!(
                    "{} (beyond the range of a 64-bit float; a value must be of magnitude at most {:e})",
                    e.error,
                    limits::MAX_MAGNITUDE
                ),
            )
        } else {
            Error::parse(format!("{what} is not valid JSON: {}", e.error))
        }
    })
}

/// A failure of [`parse_text_at`]: `serde_json`'s error and the JSON path of the value
/// being read when it happened (`q[0]`, `contacts[1].alpha`; empty at the top level).
#[derive(Debug)]
pub struct TextError {
    pub error: serde_json::Error,
    pub path: String,
}

impl TextError {
    /// The text is JSON, but a number in it has no `f64` (its magnitude exceeds
    /// `f64::MAX`). `serde_json` reports this as a syntax error; it is recognised by its
    /// message, which `parse_document_names_numbers_out_of_range` pins down.
    pub fn is_number_out_of_range(&self) -> bool {
        self.error.is_syntax() && self.error.to_string().starts_with("number out of range")
    }
}

/// [`parse_text`] that also says where in the document the error happened.
pub fn parse_text_at(text: &str) -> std::result::Result<Value, TextError> {
    let trail = std::cell::RefCell::new(Vec::new());
    let mut de = serde_json::Deserializer::from_str(text);
    let parsed = serde::de::DeserializeSeed::deserialize(StrictSeed { trail: &trail }, &mut de).and_then(|v| {
        de.end()?;
        Ok(v)
    });
    parsed.map_err(|error| {
        // Each level pushed its own step on the way out, innermost first.
        let mut path = String::new();
        for step in trail.into_inner().into_iter().rev() {
            path = match step {
                Step::Index(i) => index(&path, i),
                Step::Key(k) => join(&path, &k),
            };
        }
        TextError { error, path }
    })
}

/// One step of a JSON path.
enum Step {
    Index(usize),
    Key(String),
}

/// Reads one value whose objects have no repeated keys. When reading fails inside an array
/// or object, each enclosing level appends its step to `trail` (innermost first), so the
/// path of the failing value is known without building a path for every value read.
#[derive(Clone, Copy)]
struct StrictSeed<'t> {
    trail: &'t std::cell::RefCell<Vec<Step>>,
}

impl<'de> serde::de::DeserializeSeed<'de> for StrictSeed<'_> {
    type Value = Value;

    fn deserialize<D: serde::Deserializer<'de>>(self, d: D) -> std::result::Result<Value, D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> serde::de::Visitor<'de> for StrictSeed<'_> {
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
        serde::de::DeserializeSeed::deserialize(self, d)
    }
    fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> std::result::Result<Value, A::Error> {
        let mut out = Vec::new();
        loop {
            match seq.next_element_seed(self) {
                Ok(Some(v)) => out.push(v),
                Ok(None) => return Ok(Value::Array(out)),
                Err(e) => {
                    self.trail.borrow_mut().push(Step::Index(out.len()));
                    return Err(e);
                }
            }
        }
    }
    fn visit_map<A: serde::de::MapAccess<'de>>(self, mut map: A) -> std::result::Result<Value, A::Error> {
        let mut out = Map::new();
        while let Some(k) = map.next_key::<String>()? {
            if out.contains_key(&k) {
                return Err(serde::de::Error::custom(format_args!("duplicate field `{k}`")));
            }
            match map.next_value_seed(self) {
                Ok(v) => {
                    out.insert(k, v);
                }
                Err(e) => {
                    self.trail.borrow_mut().push(Step::Key(k));
                    return Err(e);
                }
            }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse_document_names_numbers_out_of_range() {
        let cases = [
            (r#"{"q": [1e400, 0]}"#, "q[0]"),
            (r#"{"q": [0, -1e400]}"#, "q[1]"),
            (r#"{"pose": [[1, 0, 0, 0], [0, 1, 0, 1e999]]}"#, "pose[1][3]"),
            (r#"{"contacts": [{"finger": 0}, {"finger": 1, "alpha": 2e308}]}"#, "contacts[1].alpha"),
            (r#"{"object": {"size": 1e400}}"#, "object.size"),
        ];
        for (text, path) in cases {
            let e = parse_document(text, "scene").unwrap_err();
            assert_eq!(e.path(), Some(path), "{text}: {e}");
            let msg = e.to_string();
            assert!(msg.starts_with(&format!("{path}: number out of range at line 1 column")), "{msg}");
        }
        // At the top level there is no field to name.
        let e = parse_document("1e400", "scene").unwrap_err();
        assert!(matches!(e, Error::Parse { .. }) && e.to_string().contains("number out of range"), "{e}");
        // Syntax errors stay parse errors, also inside a value.
        for text in [r#"{"q": [1, 2,]}"#, r#"{"q": [1"#, r#"{"q": [NaN]}"#, r#"{"a": 1, "a": 2}"#] {
            let e = parse_document(text, "scene").unwrap_err();
            assert!(matches!(e, Error::Parse { .. }), "{text}: {e:?}");
            assert!(e.to_string().starts_with("scene is not valid JSON: "), "{e}");
        }
        // Tiny numbers underflow to zero and large finite ones are read (rejected later by `number`).
        let v = parse_document(r#"{"q": [1e-400, 1e300]}"#, "scene").unwrap();
        assert_eq!(v["q"][0].as_f64(), Some(0.0));
        assert_eq!(v["q"][1].as_f64(), Some(1e300));
    }

    #[test]
    fn parse_text_at_reports_the_path_of_any_failure() {
        let e = parse_text_at(r#"{"a": [0, {"b": [1, 2, tru]}]}"#).unwrap_err();
        assert_eq!(e.path, "a[1].b[2]");
        assert!(!e.is_number_out_of_range());
        let e = parse_text_at(r#"{"a": 1, "a": 2}"#).unwrap_err();
        assert_eq!(e.path, "");
        assert!(e.error.to_string().contains("duplicate field `a`"));
    }
}
