//! The `<compiler>` settings that change how an MJCF's numbers are read (angle units, the
//! Euler sequence, mesh directories, `autolimits`), and the orientation attributes read
//! with them (`quat`, `axisangle`, `euler`, `xyaxes`, `zaxis`).

use super::R;
use crate::math::{Mat3, Real, Vec3};
use crate::robot::{numbers, quat_wxyz, rot_x, rot_y, rot_z, vec3};
use roxmltree::Node;
use std::f64::consts::PI;

/// The `<compiler>` settings that change how numbers are read.
#[derive(Debug, Clone)]
pub struct Compiler {
    /// Angles in degrees (MuJoCo's default) or radians.
    pub degrees: bool,
    /// Euler sequence, three of `xyzXYZ`.
    pub eulerseq: [u8; 3],
    pub meshdir: Option<String>,
    pub assetdir: Option<String>,
    /// `limited="auto"` is inferred from `range` (MuJoCo's default true); when false, a
    /// joint with a range must say `limited`.
    pub autolimits: bool,
}

impl Default for Compiler {
    fn default() -> Self {
        Compiler { degrees: true, eulerseq: *b"xyz", meshdir: None, assetdir: None, autolimits: true }
    }
}

impl Compiler {
    /// The settings of the document's `<compiler>` elements (later ones override earlier
    /// ones, attribute by attribute); `position` names an element's place in the files.
    pub(super) fn read(root: Node, position: &dyn Fn(Node) -> String) -> R<Compiler> {
        let mut compiler = Compiler::default();
        for c in root.children().filter(|n| n.has_tag_name("compiler")) {
            let at = position(c);
            if let Some(a) = c.attribute("angle") {
                compiler.degrees = match a {
                    "degree" => true,
                    "radian" => false,
                    other => return Err(format!("{at}: <compiler angle='{other}'> (expected degree or radian)")),
                };
            }
            if let Some(s) = c.attribute("coordinate") {
                // MuJoCo reads every position and orientation in the parent's frame and
                // refuses the old global coordinates.
                if s != "local" {
                    return Err(format!(
                        "{at}: <compiler coordinate='{s}'>: only local coordinates are read (MuJoCo no longer supports global ones)"
                    ));
                }
            }
            if let Some(s) = c.attribute("eulerseq") {
                let b = s.as_bytes();
                if b.len() != 3 || !b.iter().all(|c| b"xyzXYZ".contains(c)) {
                    return Err(format!("{at}: <compiler eulerseq='{s}'> (expected three of x y z X Y Z)"));
                }
                compiler.eulerseq = [b[0], b[1], b[2]];
            }
            if let Some(s) = c.attribute("meshdir") {
                compiler.meshdir = Some(s.to_string());
            }
            if let Some(s) = c.attribute("assetdir") {
                compiler.assetdir = Some(s.to_string());
            }
            if let Some(s) = c.attribute("autolimits") {
                compiler.autolimits = match s {
                    "true" => true,
                    "false" => false,
                    other => return Err(format!("{at}: <compiler autolimits='{other}'> (expected true or false)")),
                };
            }
        }
        Ok(compiler)
    }

    /// An angle of the document in radians.
    pub(super) fn angle(&self, a: Real) -> Real {
        if self.degrees {
            a.to_radians()
        } else {
            a
        }
    }

    /// The rotation of orientation attribute `k` with value `s`.
    pub(super) fn orientation(&self, k: &str, s: &str, w: &str) -> R<Mat3> {
        match k {
            "quat" => {
                let v = numbers(s, 4, w)?;
                quat_wxyz(v[0], v[1], v[2], v[3]).ok_or_else(|| format!("{w}: a zero quaternion"))
            }
            "axisangle" => {
                let v = numbers(s, 4, w)?;
                let a = vec3(&v);
                let n = a.norm();
                if n.is_nan() || n <= 1e-12 {
                    return Err(format!("{w}: the axis is zero"));
                }
                Ok(crate::math::axis_angle(&(a / n), self.angle(v[3])))
            }
            "euler" => {
                let v = numbers(s, 3, w)?;
                Ok(euler(&self.eulerseq, [self.angle(v[0]), self.angle(v[1]), self.angle(v[2])]))
            }
            "xyaxes" => {
                let v = numbers(s, 6, w)?;
                xyaxes(Vec3::new(v[0], v[1], v[2]), Vec3::new(v[3], v[4], v[5]))
                    .ok_or_else(|| format!("{w}: the axes are zero or parallel"))
            }
            _ => {
                let v = numbers(s, 3, w)?;
                zaxis(vec3(&v)).ok_or_else(|| format!("{w}: the axis is zero"))
            }
        }
    }
}

/// Euler angles (rad) in MuJoCo's `eulerseq` convention: for each of the three axes in
/// turn, a lowercase letter turns about the rotated (moving) axis, `R = R Rk(a)`, an
/// uppercase one about the fixed axis, `R = Rk(a) R`.
pub fn euler(seq: &[u8; 3], a: [Real; 3]) -> Mat3 {
    let mut r = Mat3::identity();
    for (c, &x) in seq.iter().zip(&a) {
        let rk = match c.to_ascii_lowercase() {
            b'x' => rot_x(x),
            b'y' => rot_y(x),
            _ => rot_z(x),
        };
        r = if c.is_ascii_lowercase() { r * rk } else { rk * r };
    }
    r
}

/// MJCF `xyaxes`: x normalised, y made orthogonal to x and normalised, z = x × y.
pub fn xyaxes(x: Vec3, y: Vec3) -> Option<Mat3> {
    let nx = x.norm();
    if nx.is_nan() || nx <= 1e-12 {
        return None;
    }
    let x = x / nx;
    let y = y - x * x.dot(&y);
    let ny = y.norm();
    if ny.is_nan() || ny <= 1e-12 {
        return None;
    }
    let y = y / ny;
    Some(Mat3::from_columns(&[x, y, x.cross(&y)]))
}

/// MJCF `zaxis`: the smallest rotation taking `(0, 0, 1)` to the given direction.
pub fn zaxis(z: Vec3) -> Option<Mat3> {
    let n = z.norm();
    if n.is_nan() || n <= 1e-12 {
        return None;
    }
    let z = z / n;
    let e = Vec3::z();
    let c = e.cross(&z);
    let s = c.norm();
    let d = e.dot(&z);
    // Parallel below a sine of 1e-7, as MuJoCo's compiler decides (measured against MuJoCo
    // 4.1: `zaxis="1e-7 0 -1"` is the half turn about x, `"1.2e-7 0 -1"` a turn about y).
    if s < 1e-7 {
        // Parallel: identity, or a half turn about x for -z (as MuJoCo).
        return Some(if d > 0.0 { Mat3::identity() } else { rot_x(PI) });
    }
    Some(crate::math::axis_angle(&(c / s), s.atan2(d)))
}
