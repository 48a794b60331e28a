//! The compliance and friction of a scene: the stiffnesses of the lumped model and the
//! friction and force bounds, with their parsers.

use super::non_null;
use crate::error::{Error, Result};
use crate::json::{self, join};
use crate::limits;
use crate::math::{Mat, Real};
use serde_json::Value;

/// A stiffness: `k * I` or a full matrix.
#[derive(Debug, Clone, PartialEq)]
pub enum Stiffness {
    Scalar(Real),
    Matrix(Mat),
}

impl Stiffness {
    /// The matrix of size `n`, checking a full matrix is `n x n`, symmetric and positive
    /// definite. `path` names the field.
    pub fn matrix(&self, n: usize, path: &str) -> Result<Mat> {
        match self {
            Stiffness::Scalar(k) => Ok(Mat::identity(n, n) * *k),
            Stiffness::Matrix(m) => {
                if m.shape() != (n, n) {
                    return Err(Error::field(
                        path,
                        format!("expected a {n}x{n} matrix, got {}x{}", m.nrows(), m.ncols()),
                    ));
                }
                let scale = m.amax().max(1e-300);
                if crate::math::asymmetry(m) > 1e-9 * scale {
                    return Err(Error::field(path, "must be symmetric"));
                }
                if m.clone().cholesky().is_none() {
                    return Err(Error::field(path, "must be positive definite"));
                }
                Ok(m.clone())
            }
        }
    }
}

/// The three stiffnesses of the lumped compliance model (eqs. 1-3).
#[derive(Debug, Clone, PartialEq)]
pub struct StiffnessSpec {
    /// `Kc` (nl x nl), contact.
    pub contact: Stiffness,
    /// `Kq` (nq x nq), joints.
    pub joint: Stiffness,
    /// `Kz` (nz x nz), synergies.
    pub synergy: Stiffness,
}

/// Friction and force bounds for the friction checks and the best internal forces
/// (an extension of format v1; every field optional).
#[derive(Debug, Clone, PartialEq)]
pub struct FrictionSpec {
    /// Coulomb friction coefficient `mu` (tangential / normal).
    pub mu: Real,
    /// Minimum normal force component.
    pub fmin: Real,
    /// Maximum contact force norm.
    pub fmax: Real,
}

impl Default for FrictionSpec {
    fn default() -> Self {
        FrictionSpec { mu: 0.5, fmin: 1.0, fmax: 30.0 }
    }
}

pub(super) fn parse_stiffness(v: &Value, path: &str) -> Result<Stiffness> {
    match v {
        Value::Array(_) => {
            let m = json::matrix(
                v,
                path,
                limits::MAX_JOINTS.max(6 * limits::MAX_CONTACTS),
                limits::MAX_JOINTS.max(6 * limits::MAX_CONTACTS),
            )?;
            Ok(Stiffness::Matrix(m))
        }
        Value::Number(_) => {
            let k = json::number(v, path)?;
            if k <= 0.0 {
                return Err(Error::field(path, format!("must be positive, got {k}")));
            }
            Ok(Stiffness::Scalar(k))
        }
        other => Err(Error::field(path, format!("expected a positive number or a matrix, got {}", json::kind(other)))),
    }
}

pub(super) fn parse_friction(v: &Value, path: &str) -> Result<FrictionSpec> {
    let o = json::object(v, path)?;
    json::no_unknown_keys(o, &["mu", "fmin", "fmax"], path)?;
    let mut f = FrictionSpec::default();
    if let Some(x) = non_null(o.get("mu")) {
        f.mu = json::number(x, &join(path, "mu"))?;
        if f.mu <= 0.0 {
            return Err(Error::field(join(path, "mu"), "must be positive"));
        }
    }
    if let Some(x) = non_null(o.get("fmin")) {
        f.fmin = json::number(x, &join(path, "fmin"))?;
        if f.fmin < 0.0 {
            return Err(Error::field(join(path, "fmin"), "must not be negative"));
        }
    }
    if let Some(x) = non_null(o.get("fmax")) {
        f.fmax = json::number(x, &join(path, "fmax"))?;
    }
    if f.fmax <= f.fmin {
        return Err(Error::field(join(path, "fmax"), format!("must be greater than fmin ({})", f.fmin)));
    }
    Ok(f)
}
