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
//! round-off product, or complex from a negative round-off determinant); a rank-deficient
//! `G` (one or two contacts) gives `msvg = gii = mev = 0` (`sigma_min(G) = 0` exactly, and
//! `Ho = (G^+)' J`, the paper's `G^+ J`, spans fewer than 6 dimensions) where the
//! toolbox's `eigs` warns and returns garbage and its `inv(G G')` fails; and where `Ho`
//! is rank-deficient (also whenever `G` is) `dtsc` and `uot` are `None` instead of
//! `Inf`/garbage. A zero `G` (no contacts) leaves every index `None`.
use super::ObjectGram;
use super::Options;
use crate::math::{matmul, singular_values_from_gram, PreparedFactor};
use crate::math::{singular_values, Mat, Real};
use std::borrow::Cow;

/// The indices; `None` where undefined (`dtsc`, `uot` for a rank-deficient `Ho`; all of
/// them without contacts).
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
    if sg.first().is_none_or(|&s| s <= 0.0) {
        out.warnings.push("G is zero (no contact constrains the object), so every index is undefined".into());
        return out;
    }
    if sg.len() < 6 || sg[5] / sg[0] <= opts.quality_rcond_min {
        // Rank-deficient G (one or two contacts, collinear contacts): sigma_min(G) is 0
        // (the rank decision says the computed one is round-off), so msvg = gii = 0; and
        // Ho = (G^+)' J maps into range(G), of dimension < 6, so the ellipsoid is flat
        // and mev = 0. dtsc and uot stay undefined, as for any rank-deficient Ho.
        out.msvg = Some(0.0);
        out.gii = Some(0.0);
        out.mev = Some(0.0);
        out.warnings.push(format!(
            "G has rank < 6 ({} contact components cannot resist every wrench): msvg, gii and mev are 0 (sigma_min(G) = 0, a flat ellipsoid); dtsc and uot are undefined",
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{skew, Vec3};

    /// `G` (6 x 3n) of hard-finger contacts at `points` about the origin (eq. of `Gtilde`
    /// with `H` selecting the forces): `[I3 ...; [c_i]x ...]`.
    fn grasp_matrix(points: &[Vec3]) -> Mat {
        let mut g = Mat::zeros(6, 3 * points.len());
        for (i, c) in points.iter().enumerate() {
            g.view_mut((0, 3 * i), (3, 3)).copy_from(&crate::math::Mat3::identity());
            g.view_mut((3, 3 * i), (3, 3)).copy_from(&skew(c));
        }
        g
    }

    /// A full-rank hand Jacobian (3n x nq) with no structure.
    fn jacobian(rows: usize, cols: usize) -> Mat {
        Mat::from_fn(rows, cols, |i, j| ((i * 7 + j * 3) as Real * 0.37).sin() + if i == j { 2.0 } else { 0.0 })
    }

    #[test]
    fn one_or_two_contacts_give_zero_msvg_gii_mev_and_no_dtsc_uot() {
        let opts = Options::default();
        let one = vec![Vec3::new(10.0, 0.0, 0.0)];
        let two = vec![Vec3::new(10.0, 0.0, 0.0), Vec3::new(-10.0, 2.0, 1.0)];
        for points in [one, two] {
            let g = grasp_matrix(&points);
            // G has rank 3 n < 6: its smallest singular value is 0 (to round-off).
            let sv = singular_values(&g).unwrap();
            let sigma_min = if sv.len() < 6 { 0.0 } else { sv[5] };
            assert!(sigma_min <= 1e-12 * sv[0], "sigma_min(G) = {sigma_min}");
            let q = quality_indices(&g, &jacobian(g.ncols(), 8), &opts);
            assert_eq!((q.msvg, q.gii, q.mev), (Some(0.0), Some(0.0), Some(0.0)), "{} contacts", points.len());
            assert_eq!((q.dtsc, q.uot), (None, None));
            assert!(q.warnings.iter().any(|w| w.contains("rank < 6")), "{:?}", q.warnings);
        }
    }

    #[test]
    fn three_contacts_give_every_index_and_no_contacts_none() {
        let opts = Options::default();
        let g = grasp_matrix(&[Vec3::new(10.0, 0.0, 0.0), Vec3::new(-5.0, 8.0, 0.0), Vec3::new(-5.0, -8.0, 3.0)]);
        let q = quality_indices(&g, &jacobian(9, 9), &opts);
        let sv = singular_values(&g).unwrap();
        assert!((q.msvg.unwrap() - sv[5]).abs() <= 1e-9 * sv[0] && q.msvg.unwrap() > 0.0);
        assert!((q.gii.unwrap() - sv[5] / sv[0]).abs() <= 1e-9);
        assert!(q.mev.unwrap() > 0.0 && q.dtsc.unwrap() > 0.0 && q.uot.unwrap() >= 1.0);
        assert!(q.warnings.is_empty(), "{:?}", q.warnings);
        // No contacts: nothing is defined.
        let q = quality_indices(&Mat::zeros(6, 0), &Mat::zeros(0, 4), &opts);
        assert_eq!(q, QualityIndices { warnings: q.warnings.clone(), ..Default::default() });
        assert!(!q.warnings.is_empty());
    }
}
