//! The five quality indices of SynGrasp (`SGmanipEllipsoidVolume`, `SGgraspIsotropyIndex`,
//! `SGminSVG`, `SGdistSingularConfiguration`, `SGunifTransf`), computed from `G` and a
//! Jacobian (the hand Jacobian `J`, as the planner and GUI call them, or `J S`).
//!
//! With `Ho = (G^+)' J = (G G')^-1 G J` (6 x nq) and `sigma` the singular values:
//! - `mev  = sqrt(det(Ho Ho')) = prod sigma_i(Ho)` (manipulability ellipsoid volume),
//! - `gii  = sigma_min(G) / sigma_max(G)` (grasp isotropy index),
//! - `msvg = sigma_min(G)`,
//! - `dtsc = sigma_min(Ho)` (distance from singular configurations),
//! - `uot  = sigma_max(Ho) / sigma_min(Ho)` (uniformity of transformation, as the
//!   toolbox and the paper's Table II; the paper's text defines the reciprocal).
//!
//! Differences from the toolbox: singular values come from one-sided Jacobi instead of
//! `eigs`, on the pivoted Cholesky factor of `G G'` (`Ho Ho'`) while its condition is at
//! most 1e4 (relative error ~1e-8 at worst), else on the R of a column-pivoted QR (as
//! accurate as an SVD, so rank decisions are made there); `mev` of a rank-deficient `Ho` is 0 (the toolbox's is a tiny
//! round-off product, or complex from a negative round-off determinant); and a singular
//! `G G'` or `Ho` gives `None` instead of `Inf`/garbage.
use super::ObjectGram;
use super::Options;
use crate::math::{matmul, singular_values_from_gram, PreparedFactor};
use crate::math::{singular_values, Mat, Real};
use std::borrow::Cow;

/// The indices; `None` where undefined (singular grasp or singular `Ho`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct QualityIndices {
    pub mev: Option<Real>,
    pub gii: Option<Real>,
    pub msvg: Option<Real>,
    pub dtsc: Option<Real>,
    pub uot: Option<Real>,
    /// Why some index is `None`.
    pub warnings: Vec<String>,
}

/// Which way an index improves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Better {
    Larger,
    Smaller,
}

/// The quality index names, for the planner and the UI.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum QualityIndex {
    Mev,
    Gii,
    Msvg,
    Dtsc,
    Uot,
}

impl QualityIndex {
    pub const ALL: [QualityIndex; 5] =
        [QualityIndex::Mev, QualityIndex::Gii, QualityIndex::Msvg, QualityIndex::Dtsc, QualityIndex::Uot];

    pub fn name(self) -> &'static str {
        match self {
            QualityIndex::Mev => "mev",
            QualityIndex::Gii => "gii",
            QualityIndex::Msvg => "msvg",
            QualityIndex::Dtsc => "dtsc",
            QualityIndex::Uot => "uot",
        }
    }

    pub fn parse(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|q| q.name() == s.to_ascii_lowercase())
    }

    /// UOT (`sigma_max / sigma_min`) is better when smaller (1 = uniform); all others larger.
    pub fn better(self) -> Better {
        match self {
            QualityIndex::Uot => Better::Smaller,
            _ => Better::Larger,
        }
    }
}

impl QualityIndices {
    pub fn get(&self, q: QualityIndex) -> Option<Real> {
        match q {
            QualityIndex::Mev => self.mev,
            QualityIndex::Gii => self.gii,
            QualityIndex::Msvg => self.msvg,
            QualityIndex::Dtsc => self.dtsc,
            QualityIndex::Uot => self.uot,
        }
    }
}

/// Singular values (descending) by QR and one-sided Jacobi, which is several times faster
/// than a general SVD at these sizes and as accurate; the SVD if Jacobi fails.
fn small_singular_values(a: &Mat) -> Option<Vec<Real>> {
    crate::math::singular_values_jacobi(a).or_else(|| singular_values(a))
}

/// The five indices of grasp matrix `g` (6 x nl) and Jacobian `j` (nl x n).
pub fn quality_indices(g: &Mat, j: &Mat, opts: &Options) -> QualityIndices {
    let og = ObjectGram::of(g);
    // J's structural zeros are skipped as the right-hand factor of G J.
    indices(g, &og, || PreparedFactor::of(j).left_mul(g).and_then(|gj| og.solve(&gj)).map(Cow::Owned), opts)
}

/// [`quality_indices`] of a prepared grasp's `G` and hand Jacobian `J`.
pub fn quality_indices_of(prepared: &super::Prepared, opts: &Options) -> QualityIndices {
    indices(&prepared.grasp.g, prepared.object_gram(), || prepared.ho().map(Cow::Borrowed), opts)
}

/// [`quality_indices`] of a prepared grasp's `G` with another Jacobian (`j`, nl x n, e.g.
/// `J S`), sharing the prepared `G G'` and its factor.
pub fn quality_indices_with(prepared: &super::Prepared, j: &Mat, opts: &Options) -> QualityIndices {
    let (g, og) = (&prepared.grasp.g, prepared.object_gram());
    let ho = || (j.nrows() == g.ncols()).then(|| matmul(g, j)).and_then(|gj| og.solve(&gj)).map(Cow::Owned);
    indices(g, og, ho, opts)
}

/// The indices of `g` (6 x nl) from its [`ObjectGram`] and `Ho = (G G')^-1 G J`, which
/// `ho` forms (or lends) only when `G` has rank 6.
fn indices<'a>(g: &Mat, og: &ObjectGram, ho: impl FnOnce() -> Option<Cow<'a, Mat>>, opts: &Options) -> QualityIndices {
    let mut out = QualityIndices::default();
    // G G' serves twice: a pivoted Cholesky factorisation of it gives G's singular values,
    // and its factor inverts it into Ho.
    let Some(sg) = singular_values_from_gram(&og.ggt).or_else(|| small_singular_values(g)) else {
        out.warnings.push("G has non-finite entries".into());
        return out;
    };
    if sg.len() < 6 || sg[0] <= 0.0 || sg[5] / sg[0] <= opts.quality_rcond_min {
        out.warnings.push(format!(
            "G has rank < 6 ({} contact components cannot resist every wrench): G G' is singular, so every index is undefined",
            g.ncols()
        ));
        return out;
    }
    out.msvg = Some(sg[5]);
    out.gii = Some(sg[5] / sg[0]);
    let Some(ho) = ho() else {
        out.warnings.push("G G' could not be inverted".into());
        return out;
    };
    let ho: &Mat = &ho;
    let hht = crate::math::gram_of_rows(ho);
    let Some(sh) = singular_values_from_gram(&hht).or_else(|| small_singular_values(ho)) else {
        out.warnings.push("Ho has non-finite entries".into());
        return out;
    };
    // Ho is 6 x n: with fewer than 6 columns it has rank < 6 and no volume.
    let smax = sh.first().copied().unwrap_or(0.0);
    let smin = if sh.len() >= 6 { sh[5] } else { 0.0 };
    let rank_deficient = smax <= 0.0 || smin / smax <= opts.quality_rcond_min;
    // A rank-deficient Ho spans no volume: its smallest singular value is round-off, and
    // so would be the product (the toolbox's tiny, even complex, value).
    out.mev = Some(if sh.len() >= 6 && !rank_deficient { sh[..6].iter().product() } else { 0.0 });
    if rank_deficient {
        out.warnings.push(format!(
            "Ho = (G^+)' J has rank < 6 (sigma_min / sigma_max = {:.2e}): the hand cannot move the object in every direction, so dtsc and uot are undefined",
            if smax > 0.0 { smin / smax } else { 0.0 }
        ));
        return out;
    }
    out.dtsc = Some(smin);
    out.uot = Some(smax / smin);
    out
}
