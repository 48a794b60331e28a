//! Convex hull of points in `R^d` (`2 <= d <=` [`MAX_HULL_DIM`]): an incremental
//! (beneath–beyond / quickhull) hull with simplicial (triangulated) facets and a relative
//! coplanarity tolerance. When it meets a numerically degenerate facet it retries on
//! joggled input (a [`SplitMix64`] perturbation) and records the joggle it used.
//!
//! - [`ConvexHull`]: the hull, its volume and the depth of the origin inside it;
//! - `facet`: [`Facet`] and the flat facet storage with its hyperplane fit;
//! - `quickhull`: the construction;
//! - [`HullError`]: what can go wrong (converted into [`crate::Error`] at the boundary).

mod error;
mod facet;
mod quickhull;

pub use error::HullError;
pub use facet::Facet;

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
        let scale = points.iter().flat_map(|p| p.iter()).fold(0.0, |a: Real, &b| a.max(b.abs()));
        let scale = if scale > 0.0 { scale } else { 1.0 };
        let tol = tol_rel.max(1e-14) * scale;
        let mut joggle = 0.0;
        let mut rng = SplitMix64::new(seed);
        let mut pts: Vec<Vec<Real>> = points.to_vec();
        let mut built = quickhull::build(&pts, dim, tol);
        // Relative joggles tried in turn while the hull meets a degenerate facet.
        for j in [1e-9, 1e-7, 1e-5] {
            if built.is_ok() {
                break;
            }
            joggle = j;
            pts = points
                .iter()
                .map(|p| p.iter().map(|x| x + joggle * scale * (2.0 * rng.next_f64() - 1.0)).collect())
                .collect();
            built = quickhull::build(&pts, dim, tol);
        }
        let (affine_dim, facets, interior) = built?;
        Ok(ConvexHull { dim, affine_dim, facets, points: pts, interior, joggle })
    }

    /// The `dim`-volume of the hull (0 when flat): the sum over facets of the simplices
    /// spanned by the facet and [`Self::interior`].
    pub fn volume(&self) -> Real {
        if self.affine_dim < self.dim {
            return 0.0;
        }
        let d = self.dim;
        let fact: Real = (1..=d).map(|i| i as Real).product();
        let mut m = vec![0.0; d * d];
        let mut total = 0.0;
        for f in &self.facets {
            for (r, &vi) in f.vertices.iter().enumerate() {
                for c in 0..d {
                    m[r * d + c] = self.points[vi][c] - self.interior[c];
                }
            }
            total += det(&mut m, d).abs();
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

/// Determinant by Gaussian elimination with partial pivoting (destroys `m`, `d x d`
/// row-major).
fn det(m: &mut [Real], d: usize) -> Real {
    let mut sign = 1.0;
    let mut prod = 1.0;
    for col in 0..d {
        let mut piv = col;
        for r in col + 1..d {
            if m[r * d + col].abs() > m[piv * d + col].abs() {
                piv = r;
            }
        }
        let p = m[piv * d + col];
        if p == 0.0 {
            return 0.0;
        }
        if piv != col {
            for c in 0..d {
                m.swap(col * d + c, piv * d + c);
            }
            sign = -sign;
        }
        prod *= p;
        for r in col + 1..d {
            let f = m[r * d + col] / p;
            if f != 0.0 {
                for c in col..d {
                    m[r * d + c] -= f * m[col * d + c];
                }
            }
        }
    }
    sign * prod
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
