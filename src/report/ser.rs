//! `serialize_with` helpers of the report's typed sections: matrices as arrays of rows,
//! vectors as arrays, and every non-finite number as `null` (JSON has no NaN or infinity).
//! `Option` fields need no helper: `None` is `null`.

use crate::math::{Mat, Real, Vec3, Vector};
use serde::ser::{SerializeSeq, Serializer};
use serde::Serialize;

/// A number; non-finite is `null`.
#[derive(Clone, Copy)]
struct Num(Real);

impl Serialize for Num {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        if self.0.is_finite() {
            s.serialize_f64(self.0)
        } else {
            s.serialize_none()
        }
    }
}

/// Row `i` of a matrix.
struct Row<'a>(&'a Mat, usize);

impl Serialize for Row<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut seq = s.serialize_seq(Some(self.0.ncols()))?;
        for j in 0..self.0.ncols() {
            seq.serialize_element(&Num(self.0[(self.1, j)]))?;
        }
        seq.end()
    }
}

/// A list of values serialised one by one.
fn seq<S: Serializer, T: Serialize>(s: S, items: impl ExactSizeIterator<Item = T>) -> Result<S::Ok, S::Error> {
    let mut seq = s.serialize_seq(Some(items.len()))?;
    for x in items {
        seq.serialize_element(&x)?;
    }
    seq.end()
}

/// A number (non-finite: `null`).
pub fn number<S: Serializer>(x: &Real, s: S) -> Result<S::Ok, S::Error> {
    Num(*x).serialize(s)
}

/// An optional number: `None` and non-finite are `null`.
pub fn opt_number<S: Serializer>(x: &Option<Real>, s: S) -> Result<S::Ok, S::Error> {
    Num(x.unwrap_or(Real::NAN)).serialize(s)
}

/// An `r x c` matrix as `r` arrays of `c` numbers (`[]` when `r = 0`).
pub fn matrix<S: Serializer>(m: &Mat, s: S) -> Result<S::Ok, S::Error> {
    seq(s, (0..m.nrows()).map(|i| Row(m, i)))
}

/// An optional matrix (`None`: `null`).
pub fn opt_matrix<S: Serializer>(m: &Option<Mat>, s: S) -> Result<S::Ok, S::Error> {
    match m {
        Some(m) => matrix(m, s),
        None => s.serialize_none(),
    }
}

/// A list of numbers.
pub fn numbers<S: Serializer>(v: &[Real], s: S) -> Result<S::Ok, S::Error> {
    seq(s, v.iter().map(|&x| Num(x)))
}

/// A list of optional numbers (`None` and non-finite: `null`).
pub fn opt_numbers<S: Serializer>(v: &[Option<Real>], s: S) -> Result<S::Ok, S::Error> {
    seq(s, v.iter().map(|&x| Num(x.unwrap_or(Real::NAN))))
}

/// A column vector as a list of numbers.
pub fn vector<S: Serializer>(v: &Vector, s: S) -> Result<S::Ok, S::Error> {
    numbers(v.as_slice(), s)
}

/// A 3-vector as `[x, y, z]`.
pub fn vec3<S: Serializer>(v: &Vec3, s: S) -> Result<S::Ok, S::Error> {
    numbers(v.as_slice(), s)
}

/// An optional 3-vector (`None`: `null`).
pub fn opt_vec3<S: Serializer>(v: &Option<Vec3>, s: S) -> Result<S::Ok, S::Error> {
    match v {
        Some(v) => vec3(v, s),
        None => s.serialize_none(),
    }
}

/// A 3-vector, for `seq`.
struct V3<'a>(&'a Vec3);

impl Serialize for V3<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        vec3(self.0, s)
    }
}

/// A list of 3-vectors as a list of `[x, y, z]`.
pub fn vec3s<S: Serializer>(v: &[Vec3], s: S) -> Result<S::Ok, S::Error> {
    seq(s, v.iter().map(V3))
}

/// Lists of 3-vectors (e.g. the joint positions of every finger).
pub fn vec3_lists<S: Serializer>(v: &[Vec<Vec3>], s: S) -> Result<S::Ok, S::Error> {
    struct L<'a>(&'a [Vec3]);
    impl Serialize for L<'_> {
        fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
            vec3s(self.0, s)
        }
    }
    seq(s, v.iter().map(|l| L(l)))
}

/// A 4 x 4 homogeneous transform as 4 rows of 4 numbers.
pub fn mat4<S: Serializer>(m: &crate::math::Mat4, s: S) -> Result<S::Ok, S::Error> {
    struct R<'a>(&'a crate::math::Mat4, usize);
    impl Serialize for R<'_> {
        fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
            seq(s, (0..4).map(|j| Num(self.0[(self.1, j)])))
        }
    }
    seq(s, (0..4).map(|i| R(m, i)))
}

/// Intervals `[a, b]`.
pub fn pairs<S: Serializer>(v: &[[Real; 2]], s: S) -> Result<S::Ok, S::Error> {
    struct P<'a>(&'a [Real; 2]);
    impl Serialize for P<'_> {
        fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
            numbers(self.0, s)
        }
    }
    seq(s, v.iter().map(P))
}

/// The number of columns a matrix shows in JSON: 0 when it has no rows (it is `[]`).
pub fn json_cols(m: &Mat) -> usize {
    if m.nrows() == 0 {
        0
    } else {
        m.ncols()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Serialize)]
    struct T {
        #[serde(serialize_with = "matrix")]
        m: Mat,
        #[serde(serialize_with = "numbers")]
        v: Vec<Real>,
        #[serde(serialize_with = "opt_matrix")]
        none: Option<Mat>,
        #[serde(serialize_with = "opt_numbers")]
        o: Vec<Option<Real>>,
    }

    #[test]
    fn matrices_are_rows_and_non_finite_is_null() {
        let t = T {
            m: Mat::from_row_slice(2, 2, &[1.0, f64::INFINITY, -0.0, 2.5]),
            v: vec![f64::NAN, 3.0],
            none: None,
            o: vec![None, Some(1.0)],
        };
        let text = serde_json::to_string(&t).unwrap();
        assert_eq!(text, r#"{"m":[[1.0,null],[-0.0,2.5]],"v":[null,3.0],"none":null,"o":[null,1.0]}"#);
        let empty = T { m: Mat::zeros(0, 3), v: vec![], none: Some(Mat::zeros(2, 0)), o: vec![] };
        assert_eq!(serde_json::to_string(&empty).unwrap(), r#"{"m":[],"v":[],"none":[[],[]],"o":[]}"#);
        assert_eq!(json_cols(&Mat::zeros(0, 3)), 0);
        assert_eq!(json_cols(&Mat::zeros(6, 2)), 2);
    }
}
