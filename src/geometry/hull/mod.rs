//! Convex hull of points in `R^d` (`2 <= d <=` [`MAX_HULL_DIM`]): an incremental
//! (beneath–beyond / quickhull) hull with simplicial (triangulated) facets and a relative
//! coplanarity tolerance. When it meets a numerically degenerate facet it retries on
//! joggled input (a [`SplitMix64`] perturbation) and records the joggle it used.
//!
//! - [`ConvexHull`]: the hull, its volume and the depth of the origin inside it;
//! - [`hull_summary`]: the same hull as normals, offsets and volume only (no vectors per
//!   facet), for the wrench space;
//! - `facet`: [`Facet`] and the hyperplane fit;
//! - `quickhull`: the construction;
//! - [`HullError`]: what can go wrong (converted into [`crate::Error`] at the boundary).

mod error;
mod facet;
mod quickhull;

pub use error::HullError;
pub use facet::Facet;
use facet::Pt;

use crate::math::Real;
use crate::rng::SplitMix64;

/// Largest dimension of [`ConvexHull`].
pub const MAX_HULL_DIM: usize = 8;

/// The convex hull of points in `R^d` with simplicial facets (a non-simplicial face
/// comes out triangulated into coplanar simplices).
#[derive(Debug, Clone)]
pub struct ConvexHull {
    pub dim: usize,
    /// Affine dimension of the points; `< dim` means the points are flat and `facets` is
    /// empty.
    pub affine_dim: usize,
    pub facets: Vec<Facet>,
    /// The points used (after a joggle, if any), `dim` coordinates each.
    pub points: Vec<Vec<Real>>,
    /// A point strictly inside (the centroid of the first simplex).
    pub interior: Vec<Real>,
    /// Relative size of the random perturbation applied to the input (0 = none).
    pub joggle: Real,
}

/// What the wrench-space measures need of a hull, without [`ConvexHull`]'s vectors per
/// point and per facet: the facet normals (`dim` leading coordinates, zeros after) and
/// offsets, the volume when asked for, the affine dimension and the joggle used. The same
/// construction as [`ConvexHull::new`], so the same facets in the same order.
#[derive(Debug, Clone)]
pub struct HullSummary {
    pub dim: usize,
    /// Affine dimension of the points; `< dim` means the points are flat and there are no
    /// facets.
    pub affine_dim: usize,
    pub normals: Vec<[Real; MAX_HULL_DIM]>,
    pub offsets: Vec<Real>,
    /// Each facet's `dim` vertices (indices of the input points, increasing; entries
    /// after `dim` unused).
    pub vertices: Vec<[u32; MAX_HULL_DIM]>,
    /// The `dim`-volume (0 when flat, or when not asked for).
    pub volume: Real,
    /// Relative size of the random perturbation applied to the input (0 = none).
    pub joggle: Real,
    /// How far `volume` may be from the exact hull's of the input points, to first order
    /// (Steiner's formula: moving the boundary out by `r` adds at most `r` times its
    /// `(dim-1)`-volume): `r` is the coplanarity tolerance `tol` (a point up to `tol` above
    /// a facet counts as on it) plus, after a joggle, `sqrt(dim) * joggle * scale`, the most
    /// any point moved (`scale` the largest coordinate). 0 without a volume or when flat.
    pub volume_uncertainty: Real,
}

impl HullSummary {
    /// The facet planes `(normal, offset)`, `normal . x <= offset`, with the normals' `N`
    /// leading coordinates (`N` the hull's `dim`; a larger `N` pads with zeros).
    pub fn planes<const N: usize>(&self) -> Vec<([Real; N], Real)> {
        self.normals
            .iter()
            .zip(&self.offsets)
            .map(|(n, &d)| {
                let mut a = [0.0; N];
                let k = N.min(MAX_HULL_DIM);
                a[..k].copy_from_slice(&n[..k]);
                (a, d)
            })
            .collect()
    }

    /// The smallest facet offset (see [`ConvexHull::origin_depth`]); `None` when flat.
    pub fn origin_depth(&self) -> Option<Real> {
        if self.affine_dim < self.dim {
            return None;
        }
        Some(self.offsets.iter().copied().fold(Real::INFINITY, Real::min))
    }
}

/// Facets a construction may create (created, not kept: about 180 bytes each, so 360 MB
/// at most) before it stops with [`HullError::TooManyFacets`].
pub const MAX_FACETS: usize = 2_000_000;

/// The hull of `N`-coordinate points (`2 <= N <=` [`MAX_HULL_DIM`]) as a [`HullSummary`];
/// `tol_rel` and `seed` as in [`ConvexHull::new`]. `with_volume`: also the volume.
pub fn hull_summary<const N: usize>(
    points: &[[Real; N]],
    tol_rel: Real,
    seed: u64,
    with_volume: bool,
) -> Result<HullSummary, HullError> {
    hull_summary_within(points, tol_rel, seed, with_volume, MAX_FACETS)
}

/// [`hull_summary`] that stops with [`HullError::TooManyFacets`] once it has created
/// `max_facets` facets (for hulls whose size bounds what their users can afford).
pub fn hull_summary_within<const N: usize>(
    points: &[[Real; N]],
    tol_rel: Real,
    seed: u64,
    with_volume: bool,
    max_facets: usize,
) -> Result<HullSummary, HullError> {
    if !(2..=MAX_HULL_DIM).contains(&N) {
        return Err(HullError::Dimension { dim: N });
    }
    if let Some(i) = points.iter().position(|p| !p.iter().all(|x| x.is_finite())) {
        return Err(HullError::NotFinite { point: i });
    }
    let rows: Vec<Pt> = points
        .iter()
        .map(|p| {
            let mut a = [0.0; MAX_HULL_DIM];
            a[..N].copy_from_slice(p);
            a
        })
        .collect();
    let (built, _, joggle) = construct(&rows, N, tol_rel, seed, max_facets)?;
    let volume = if with_volume { volume_of::<N>(&built) } else { 0.0 };
    let volume_uncertainty = if with_volume && built.affine_dim == N {
        let scale = coordinate_scale(&rows, N);
        (absolute_tol(tol_rel, scale) + (N as Real).sqrt() * joggle * scale) * boundary_volume::<N>(&built)
    } else {
        0.0
    };
    Ok(HullSummary {
        dim: N,
        affine_dim: built.affine_dim,
        normals: built.normal,
        offsets: built.offset,
        vertices: built.verts,
        volume,
        joggle,
        volume_uncertainty,
    })
}

/// The construction with its joggled retries: the facets, the points used and the joggle.
fn construct(
    rows: &[Pt],
    dim: usize,
    tol_rel: Real,
    seed: u64,
    max_facets: usize,
) -> Result<(quickhull::Built, Vec<Pt>, Real), HullError> {
    let scale = coordinate_scale(rows, dim);
    let tol = absolute_tol(tol_rel, scale);
    let mut built = quickhull::build(rows, dim, tol, max_facets);
    let final_error = |b: &Result<quickhull::Built, HullError>| {
        matches!(b, Err(HullError::TooManyFacets { .. } | HullError::OutOfMemory { .. }))
    };
    if built.is_ok() || final_error(&built) {
        return built.map(|b| (b, rows.to_vec(), 0.0));
    }
    let mut rng = SplitMix64::new(seed);
    let mut pts = rows.to_vec();
    let mut joggle = 0.0;
    // Relative joggles tried in turn while the hull meets a degenerate facet.
    for j in [1e-9, 1e-7, 1e-5] {
        if built.is_ok() {
            break;
        }
        joggle = j;
        for (q, p) in pts.iter_mut().zip(rows) {
            for c in 0..dim {
                q[c] = p[c] + joggle * scale * (2.0 * rng.next_f64() - 1.0);
            }
        }
        built = quickhull::build(&pts, dim, tol, max_facets);
        if final_error(&built) {
            break;
        }
    }
    built.map(|b| (b, pts, joggle))
}

/// The largest absolute coordinate of the points (1 when every one is 0): what the
/// relative tolerance and the joggle are relative to.
fn coordinate_scale(rows: &[Pt], dim: usize) -> Real {
    let scale = rows.iter().flat_map(|p| p[..dim].iter()).fold(0.0, |a: Real, &b| a.max(b.abs()));
    if scale > 0.0 {
        scale
    } else {
        1.0
    }
}

/// The absolute coplanarity tolerance at [`coordinate_scale`] `scale`: a point at most this
/// far above a facet's plane counts as on it.
fn absolute_tol(tol_rel: Real, scale: Real) -> Real {
    tol_rel.max(1e-14) * scale
}

/// The volume of a built hull in dimension `D`: the sum over facets of the simplices
/// spanned by the facet and the interior point, each its facet's size times the point's
/// depth below it over `D!`.
fn volume_of<const D: usize>(b: &quickhull::Built) -> Real {
    if b.affine_dim < D {
        return 0.0;
    }
    let fact: Real = (1..=D).map(|i| i as Real).product();
    let c = &b.interior[..D];
    let total: Real =
        b.size.iter().zip(&b.normal).zip(&b.offset).map(|((s, n), off)| s * (off - dot(&n[..D], c))).sum();
    total / fact
}

/// The `(D-1)`-volume of a built hull's boundary (each facet's size over `(D-1)!`).
fn boundary_volume<const D: usize>(b: &quickhull::Built) -> Real {
    if b.affine_dim < D {
        return 0.0;
    }
    let fact: Real = (1..D).map(|i| i as Real).product();
    b.size.iter().sum::<Real>() / fact
}

/// `|det m|` (`m` destroyed) by Gaussian elimination with partial pivoting, the rows
/// left where they are (a row taken as pivot is marked, not moved: swaps only decide the
/// sign, which a volume does not need), each row updated whole in one fixed-length loop
/// that vectorises (the columns up to the pivot's are never read again). Without ties
/// between candidate pivots its pivots and products are those of the elimination with row
/// swaps, so the value is the same bit for bit; among equal candidates it takes the first
/// row of the matrix where the swaps would take the first of their order, so the value may
/// differ in the last bits. A column left with only NaN gives NaN (with swaps, NaN or 0).
/// [`ConvexHull::volume`] goes through it (the reference the summary's volume, which adds
/// up facet sizes instead, is tested against).
#[allow(clippy::needless_range_loop)]
#[inline(always)]
fn abs_det<const D: usize>(m: &mut [[Real; D]; D]) -> Real {
    let mut used = [false; D];
    let mut prod = 1.0;
    for col in 0..D {
        let mut piv = D;
        let mut largest = -1.0;
        for (r, row) in m.iter().enumerate() {
            if !used[r] && row[col].abs() > largest {
                largest = row[col].abs();
                piv = r;
            }
        }
        if piv == D {
            return Real::NAN;
        }
        let p = m[piv][col];
        if p == 0.0 {
            return 0.0;
        }
        used[piv] = true;
        prod *= p;
        let pr = m[piv];
        for (r, row) in m.iter_mut().enumerate() {
            if !used[r] {
                let f = row[col] / p;
                for c in 0..D {
                    row[c] -= f * pr[c];
                }
            }
        }
    }
    prod.abs()
}

/// The determinant of `m` (destroyed) by Gaussian elimination with partial pivoting and
/// row swaps: the reference [`abs_det`] is tested against.
#[cfg(test)]
fn lu_det<const D: usize>(m: &mut [[Real; D]; D]) -> Real {
    let mut sign = 1.0;
    let mut prod = 1.0;
    for col in 0..D {
        let mut piv = col;
        for r in col + 1..D {
            if m[r][col].abs() > m[piv][col].abs() {
                piv = r;
            }
        }
        let p = m[piv][col];
        if p == 0.0 {
            return 0.0;
        }
        if piv != col {
            m.swap(col, piv);
            sign = -sign;
        }
        prod *= p;
        let pr = m[col];
        for row in m.iter_mut().skip(col + 1) {
            let f = row[col] / p;
            for c in col + 1..D {
                row[c] -= f * pr[c];
            }
        }
    }
    sign * prod
}

impl ConvexHull {
    /// The hull of `points` (each of length `dim`). `tol_rel` is the coplanarity
    /// tolerance relative to the largest absolute coordinate: a point within it of a
    /// facet plane is not "above" that facet. `seed` drives the joggle used if the
    /// plain computation meets a degenerate facet.
    pub fn new(points: &[Vec<Real>], dim: usize, tol_rel: Real, seed: u64) -> Result<ConvexHull, HullError> {
        if !(2..=MAX_HULL_DIM).contains(&dim) {
            return Err(HullError::Dimension { dim });
        }
        for (i, p) in points.iter().enumerate() {
            if p.len() != dim {
                return Err(HullError::PointLength { point: i, expected: dim, got: p.len() });
            }
            if !p.iter().all(|x| x.is_finite()) {
                return Err(HullError::NotFinite { point: i });
            }
        }
        let rows: Vec<Pt> = points
            .iter()
            .map(|p| {
                let mut a = [0.0; MAX_HULL_DIM];
                a[..dim].copy_from_slice(p);
                a
            })
            .collect();
        let (built, pts, joggle) = construct(&rows, dim, tol_rel, seed, MAX_FACETS)?;
        let facets = (0..built.offset.len())
            .map(|f| Facet {
                vertices: built.verts[f][..dim].iter().map(|&v| v as usize).collect(),
                normal: built.normal[f][..dim].to_vec(),
                offset: built.offset[f],
            })
            .collect();
        Ok(ConvexHull {
            dim,
            affine_dim: built.affine_dim,
            facets,
            points: pts.iter().map(|p| p[..dim].to_vec()).collect(),
            interior: built.interior[..dim].to_vec(),
            joggle,
        })
    }

    /// The `dim`-volume of the hull (0 when flat): the sum over facets of the simplices
    /// spanned by the facet and [`Self::interior`].
    pub fn volume(&self) -> Real {
        if self.affine_dim < self.dim {
            return 0.0;
        }
        let d = self.dim;
        let fact: Real = (1..=d).map(|i| i as Real).product();
        let mut total = 0.0;
        for f in &self.facets {
            let mut m = [[0.0; MAX_HULL_DIM]; MAX_HULL_DIM];
            for (row, &vi) in m.iter_mut().zip(&f.vertices) {
                for (x, (p, o)) in row[..d].iter_mut().zip(self.points[vi].iter().zip(&self.interior)) {
                    *x = p - o;
                }
            }
            total += abs_det_of(&m, d);
        }
        total / fact
    }

    /// The smallest facet offset: the distance from the origin to the hull boundary when
    /// the origin is inside (negative when it is outside); `None` for a flat hull.
    pub fn origin_depth(&self) -> Option<Real> {
        if self.affine_dim < self.dim {
            return None;
        }
        Some(self.facets.iter().map(|f| f.offset).fold(Real::INFINITY, Real::min))
    }
}

/// [`abs_det`] of the leading `d x d` block of `m` (`2 <= d <=` [`MAX_HULL_DIM`]), on a
/// copy of the block.
fn abs_det_of(m: &[[Real; MAX_HULL_DIM]; MAX_HULL_DIM], d: usize) -> Real {
    fn leading<const D: usize>(m: &[[Real; MAX_HULL_DIM]; MAX_HULL_DIM]) -> Real {
        let mut block: [[Real; D]; D] = std::array::from_fn(|r| std::array::from_fn(|c| m[r][c]));
        abs_det(&mut block)
    }
    match d {
        2 => leading::<2>(m),
        3 => leading::<3>(m),
        4 => leading::<4>(m),
        5 => leading::<5>(m),
        6 => leading::<6>(m),
        7 => leading::<7>(m),
        _ => leading::<MAX_HULL_DIM>(m),
    }
}

fn dot(a: &[Real], b: &[Real]) -> Real {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube_points(d: usize) -> Vec<Vec<Real>> {
        (0..1usize << d).map(|m| (0..d).map(|b| if m >> b & 1 == 1 { 1.0 } else { 0.0 }).collect()).collect()
    }

    #[test]
    fn hull_of_a_hypercube_has_unit_volume() {
        for d in 2..=6 {
            let h = ConvexHull::new(&cube_points(d), d, 1e-10, 1).unwrap();
            assert_eq!(h.affine_dim, d);
            assert!((h.volume() - 1.0).abs() < 1e-9, "d = {d}: volume {}", h.volume());
        }
    }

    #[test]
    fn the_volumes_determinant_is_lu_dets_in_absolute_value() {
        let mut rng = SplitMix64::new(11);
        let lu = |m: &[[Real; 6]; 6]| lu_det(&mut m.clone()).abs();
        for _ in 0..200 {
            let m: [[Real; 6]; 6] = std::array::from_fn(|_| std::array::from_fn(|_| rng.next_f64() - 0.5));
            assert_eq!(abs_det(&mut m.clone()).to_bits(), lu(&m).to_bits(), "no ties: the same bits");
        }
        // Entries from a few values: candidate pivots tie often (as in a cube's hull) and
        // the two eliminations may pivot on different rows of equal size.
        for _ in 0..2000 {
            let m: [[Real; 6]; 6] =
                std::array::from_fn(|_| std::array::from_fn(|_| ((rng.next_f64() * 7.0).floor() - 3.0) / 3.0));
            let (a, b) = (abs_det(&mut m.clone()), lu(&m));
            assert!((a - b).abs() <= 1e-13 * b.max(1.0), "{a} {b} {m:?}");
        }
        assert_eq!(abs_det(&mut [[1.0; 6]; 6]), 0.0);
        // A column of NaN only (what an overflow in the elimination leaves): NaN, and no
        // pivot out of range.
        let mut nan = [[1.0; 6]; 6];
        nan.iter_mut().for_each(|row| row[0] = Real::NAN);
        assert!(abs_det(&mut nan).is_nan());
    }

    /// The summary's volume (each facet's size carried from its neighbours as the hull
    /// grows) against the determinants over the same facets, in every dimension, on random
    /// clouds, on clouds of many coplanar points (a wrench space's contacts each put `k`
    /// edges on one plane), on a cube's lattice and on points near a sphere.
    #[test]
    fn the_summarys_volume_is_the_determinants_volume() {
        let mut rng = SplitMix64::new(5);
        let mut checked = 0;
        fn compare<const N: usize>(pts: &[[Real; N]], tag: &str) -> bool {
            let s = hull_summary(pts, 1e-10, 1, true).unwrap();
            let rows: Vec<Vec<Real>> = pts.iter().map(|p| p.to_vec()).collect();
            let h = ConvexHull::new(&rows, N, 1e-10, 1).unwrap();
            assert_eq!(s.normals.len(), h.facets.len(), "{tag}");
            let (a, b) = (s.volume, h.volume());
            assert!((a - b).abs() <= 1e-12 * b.abs(), "{tag}: {a:e} vs {b:e} ({:e})", (a - b) / b);
            b > 0.0
        }
        for trial in 0..40 {
            let gauss = |rng: &mut SplitMix64| -> [Real; 6] { std::array::from_fn(|_| rng.gaussian()) };
            let cloud: Vec<[Real; 6]> = (0..30 + trial).map(|_| gauss(&mut rng)).collect();
            checked += compare(&cloud, &format!("cloud {trial}")) as usize;
            // Planar octagons in 6-D, as a wrench space's linearised cones.
            let mut octagons: Vec<[Real; 6]> = vec![];
            for _ in 0..5 {
                let (c, u, v) = (gauss(&mut rng), gauss(&mut rng), gauss(&mut rng));
                for j in 0..8 {
                    let t = std::f64::consts::TAU * j as Real / 8.0;
                    octagons.push(std::array::from_fn(|i| c[i] + 0.4 * (t.cos() * u[i] + t.sin() * v[i])));
                }
            }
            checked += compare(&octagons, &format!("octagons {trial}")) as usize;
            let sphere: Vec<[Real; 4]> = (0..60)
                .map(|_| {
                    let p: [Real; 4] = std::array::from_fn(|_| rng.gaussian());
                    let n = dot(&p, &p).sqrt();
                    p.map(|x| x / n * (1.0 + 1e-6 * rng.next_f64()))
                })
                .collect();
            checked += compare(&sphere, &format!("sphere {trial}")) as usize;
            let plane: Vec<[Real; 3]> =
                (0..40).map(|i| [rng.next_f64(), rng.next_f64(), if i % 2 == 0 { 0.0 } else { 1.0 }]).collect();
            checked += compare(&plane, &format!("slab {trial}")) as usize;
        }
        let lattice: Vec<[Real; 5]> =
            (0..243).map(|m| std::array::from_fn(|b| ((m / 3usize.pow(b as u32)) % 3) as Real)).collect();
        checked += compare(&lattice, "lattice") as usize;
        let square: Vec<[Real; 2]> = (0..16).map(|m| [(m % 4) as Real, (m / 4) as Real]).collect();
        checked += compare(&square, "square") as usize;
        assert_eq!(checked, 162);
    }

    #[test]
    fn hull_of_a_cross_polytope() {
        let d = 6;
        let mut pts = vec![];
        for i in 0..d {
            for s in [-1.0, 1.0] {
                let mut p = vec![0.0; d];
                p[i] = s;
                pts.push(p);
            }
        }
        let h = ConvexHull::new(&pts, d, 1e-10, 1).unwrap();
        assert_eq!(h.facets.len(), 64);
        // Volume 2^d / d!, inradius 1 / sqrt(d).
        assert!((h.volume() - 64.0 / 720.0).abs() < 1e-12);
        assert!((h.origin_depth().unwrap() - 1.0 / 6f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn random_points_lie_beneath_every_facet() {
        let mut rng = SplitMix64::new(7);
        let pts: Vec<Vec<Real>> = (0..80).map(|_| (0..6).map(|_| rng.gaussian()).collect()).collect();
        let h = ConvexHull::new(&pts, 6, 1e-10, 1).unwrap();
        for f in &h.facets {
            for p in &pts {
                assert!(dot(&f.normal, p) - f.offset <= 1e-9);
            }
        }
    }

    #[test]
    fn bad_input_is_a_typed_error_that_names_the_field() {
        let e = ConvexHull::new(&[vec![0.0; 9]], 9, 1e-10, 1).unwrap_err();
        assert_eq!(e, HullError::Dimension { dim: 9 });
        assert_eq!(crate::Error::from(e).path(), Some("dim"));
        let e = ConvexHull::new(&[vec![0.0, 1.0], vec![f64::NAN, 0.0]], 2, 1e-10, 1).unwrap_err();
        assert_eq!(e, HullError::NotFinite { point: 1 });
        assert_eq!(e.to_string(), "points[1]: must be finite");
    }

    #[test]
    fn flat_points_are_detected() {
        let pts: Vec<Vec<Real>> = (0..10).map(|i| vec![i as Real, (i * i) as Real, 0.0]).collect();
        let h = ConvexHull::new(&pts, 3, 1e-10, 1).unwrap();
        assert_eq!(h.affine_dim, 2);
        assert_eq!(h.volume(), 0.0);
    }
}
