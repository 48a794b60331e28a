//! The compliant grasp: the quasi-static maps (eqs. 5-8), the response to `dzr`, and the
//! quality indices of `J` and of `J S`.

use super::ser;
use crate::analysis::{maps, quality};
use crate::math::{Mat, Real, Vector};
use serde::Serialize;

/// The `maps` key: the quasi-static maps of `SGquasistaticMaps` (shapes in
/// [`maps::QuasistaticMaps`]).
#[derive(Debug, Clone, Serialize)]
pub struct MapsReport {
    /// `P` (nl x nz): `dlambda = P dzr`.
    #[serde(rename = "P", serialize_with = "ser::matrix")]
    pub p: Mat,
    /// `Pq` (nl x nq).
    #[serde(rename = "Pq", serialize_with = "ser::matrix")]
    pub pq: Mat,
    /// `Q` (nq x nz): `dq = Q dzr`.
    #[serde(rename = "Q", serialize_with = "ser::matrix")]
    pub q: Mat,
    /// `T` (nq x nz): `dtau = T dzr`.
    #[serde(rename = "T", serialize_with = "ser::matrix")]
    pub t: Mat,
    /// `V` (6 x nz): `du = V dzr`.
    #[serde(rename = "V", serialize_with = "ser::matrix")]
    pub v: Mat,
    /// `Vq` (6 x nq).
    #[serde(rename = "Vq", serialize_with = "ser::matrix")]
    pub vq: Mat,
    /// `X` (nq x nq).
    #[serde(rename = "X", serialize_with = "ser::matrix")]
    pub x: Mat,
    /// `Y` (nz x nz): `dz = Y dzr`.
    #[serde(rename = "Y", serialize_with = "ser::matrix")]
    pub y: Mat,
}

impl MapsReport {
    pub(super) fn of(m: &maps::QuasistaticMaps) -> MapsReport {
        MapsReport {
            p: m.p.clone(),
            pq: m.pq.clone(),
            q: m.q.clone(),
            t: m.t.clone(),
            v: m.v.clone(),
            vq: m.vq.clone(),
            x: m.x.clone(),
            y: m.y.clone(),
        }
    }
}

/// The `quasistatic` key: the response to the scene's `dzr` (eq. 4 through the maps).
#[derive(Debug, Clone, Serialize)]
pub struct QuasistaticResponse {
    /// `dlambda` (nl).
    #[serde(serialize_with = "ser::vector")]
    pub dlambda: Vector,
    /// `dq` (nq).
    #[serde(serialize_with = "ser::vector")]
    pub dq: Vector,
    /// `dqr = S dzr` (nq).
    #[serde(serialize_with = "ser::vector")]
    pub dqr: Vector,
    /// `dsigma` (nz).
    #[serde(serialize_with = "ser::vector")]
    pub dsigma: Vector,
    /// `dtau` (nq).
    #[serde(serialize_with = "ser::vector")]
    pub dtau: Vector,
    /// `du` (6).
    #[serde(serialize_with = "ser::vector")]
    pub du: Vector,
    /// `dz` (nz).
    #[serde(serialize_with = "ser::vector")]
    pub dz: Vector,
    /// The scene's `dzr` (nz).
    #[serde(serialize_with = "ser::numbers")]
    pub dzr: Vec<Real>,
}

impl QuasistaticResponse {
    pub(super) fn of(s: maps::QuasistaticSolution, dzr: &[Real]) -> QuasistaticResponse {
        QuasistaticResponse {
            dlambda: s.dlambda,
            dq: s.dq,
            dqr: s.dqr,
            dsigma: s.dsigma,
            dtau: s.dtau,
            du: s.du,
            dz: s.dz,
            dzr: dzr.to_vec(),
        }
    }
}

/// The `quality` and `quality_JS` keys: the five indices (`None`: undefined, with a
/// warning).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct QualityReport {
    #[serde(serialize_with = "ser::opt_number")]
    pub dtsc: Option<Real>,
    #[serde(serialize_with = "ser::opt_number")]
    pub gii: Option<Real>,
    #[serde(serialize_with = "ser::opt_number")]
    pub mev: Option<Real>,
    #[serde(serialize_with = "ser::opt_number")]
    pub msvg: Option<Real>,
    #[serde(serialize_with = "ser::opt_number")]
    pub uot: Option<Real>,
}

impl QualityReport {
    pub(super) fn of(q: &quality::QualityIndices) -> QualityReport {
        QualityReport { dtsc: q.dtsc, gii: q.gii, mev: q.mev, msvg: q.msvg, uot: q.uot }
    }
}
