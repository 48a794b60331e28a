//! A convex hull for parry3d-f64's queries whose support function climbs the hull's vertex
//! graph instead of scanning every vertex.
//!
//! GJK and EPA ask a convex shape for its support point (the vertex furthest along a
//! direction) tens of times per query, and a robot hand's convex collision meshes have
//! hundreds of vertices (the Allegro fingertip's hull has 701): parry's own
//! `ConvexPolyhedron` answers by a scan of all of them, which was most of the time of
//! closing such a hand on a triangle mesh. On a convex polyhedron a linear function has no
//! local maximum on the vertex graph that is not global (the simplex method's argument), so
//! walking from vertex to better neighbour ends at the support point after a few dozen dot
//! products. The walk starts from the best of the hull's six axis-extreme vertices: a start
//! inside a flat face whose whole face is the minimum is then impossible unless every
//! axis extreme lies on that face, and an axis extreme on a face's border always has a
//! strictly better neighbour off it.
//!
//! Everything else (bounding volumes, mass properties, ray casts, point features) is the
//! `ConvexPolyhedron` of the same hull; point projection goes through the climbing support.

use parry3d_f64::bounding_volume::{Aabb, BoundingSphere};
use parry3d_f64::mass_properties::MassProperties;
use parry3d_f64::math::{Real, Vector};
use parry3d_f64::query::point::local_point_projection_on_support_map;
use parry3d_f64::query::{PointProjection, PointQuery, Ray, RayCast, RayIntersection};
use parry3d_f64::shape::{ConvexPolyhedron, FeatureId, Shape, ShapeType, SubShapeId, SupportMap, TypedShape};
use std::sync::Arc;

/// The convex hull of a point set with a hill-climbing support function. Cloning and
/// [`Self::scaled`] share the vertex graph.
#[derive(Clone)]
pub struct ClimbingHull {
    points: Vec<Vector>,
    graph: Arc<VertexGraph>,
    polyhedron: ConvexPolyhedron,
}

/// The neighbours of each vertex of a hull and where climbs start.
struct VertexGraph {
    /// Neighbours of vertex `i`: `neighbours[offsets[i]..offsets[i + 1]]`.
    offsets: Vec<u32>,
    neighbours: Vec<u32>,
    /// The vertices furthest along -x, +x, -y, +y, -z, +z.
    starts: [u32; 6],
}

impl PartialEq for ClimbingHull {
    fn eq(&self, other: &Self) -> bool {
        self.points == other.points
    }
}

impl std::fmt::Debug for ClimbingHull {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "ClimbingHull({} vertices)", self.points.len())
    }
}

/// Facets the quickhull of one point set may create (about 70 MB of scratch and a fifth
/// of a second): a hull of about 130,000 triangles, far finer than a collision shape needs.
pub const MAX_HULL_FACETS: usize = 400_000;

/// Points on which parry's hull is the fallback (70 ms for 20,000 points on a sphere).
const PARRY_HULL_MAX_POINTS: usize = 20_000;

/// The convex hull of `points` by [`crate::geometry::hull`]: its vertices (the input points
/// it uses, in the order of first use) and its triangles, counter-clockwise seen from
/// outside; `None` where it would need a joggle, or for flat points; the error when the
/// hull is too fine for [`MAX_HULL_FACETS`].
#[allow(clippy::type_complexity)]
fn quickhull_triangles(points: &[Vector]) -> Result<Option<(Vec<Vector>, Vec<[u32; 3]>)>, String> {
    use crate::geometry::hull::{hull_summary_within, HullError};
    let pts: Vec<[Real; 3]> = points.iter().map(|p| [p.x, p.y, p.z]).collect();
    let hull = match hull_summary_within(&pts, 1e-10, 1, false, MAX_HULL_FACETS) {
        Ok(h) => h,
        Err(HullError::TooManyFacets { limit }) => {
            return Err(format!(
                "its convex hull is too fine: more than {limit} facets ({} points; simplify the mesh)",
                points.len()
            ))
        }
        Err(e @ HullError::OutOfMemory { .. }) => return Err(e.to_string()),
        Err(_) => return Ok(None),
    };
    if hull.affine_dim < 3 || hull.joggle > 0.0 || hull.vertices.is_empty() {
        return Ok(None);
    }
    let mut index = vec![u32::MAX; points.len()];
    let mut used = Vec::new();
    let mut triangles = Vec::with_capacity(hull.vertices.len());
    for (v, n) in hull.vertices.iter().zip(&hull.normals) {
        let mut t = [0u32; 3];
        for (k, &i) in v[..3].iter().enumerate() {
            let Some(slot) = index.get_mut(i as usize) else { return Ok(None) };
            if *slot == u32::MAX {
                *slot = used.len() as u32;
                used.push(points[i as usize]);
            }
            t[k] = *slot;
        }
        let [a, b, c] = t.map(|i| used[i as usize]);
        if (b - a).cross(c - a).dot(Vector::new(n[0], n[1], n[2])) < 0.0 {
            t.swap(1, 2);
        }
        triangles.push(t);
    }
    Ok(Some((used, triangles)))
}

impl ClimbingHull {
    /// The hull of `points`; the error says why there is none (no hull, no volume relative
    /// to the cube of the points' extent, not a closed convex mesh).
    pub fn from_points(points: &[Vector]) -> Result<Self, String> {
        // The engine's quickhull, within a facet budget (parry's hull took 29 s on the
        // 600,000 points of a 200,000-triangle mesh of a sphere, within the mesh limits);
        // parry's where the quickhull would need a joggle, on a point set small enough for it.
        match quickhull_triangles(points) {
            Ok(Some((points, triangles))) => {
                if let Ok(hull) = Self::from_hull(points, triangles) {
                    return Ok(hull);
                }
            }
            Ok(None) => {}
            Err(too_fine) => return Err(too_fine),
        }
        if points.len() > PARRY_HULL_MAX_POINTS {
            return Err(format!(
                "no convex hull: the points are numerically degenerate and too many ({}) for the fallback (at most {PARRY_HULL_MAX_POINTS})",
                points.len()
            ));
        }
        let (points, triangles) =
            parry3d_f64::transformation::try_convex_hull(points).map_err(|e| format!("no convex hull: {e:?}"))?;
        Self::from_hull(points, triangles)
    }

    /// The climbing hull of a convex hull given as its vertices and outward triangles.
    fn from_hull(points: Vec<Vector>, triangles: Vec<[u32; 3]>) -> Result<Self, String> {
        // A flat set's "hull" is two sheets: no volume. Summed about a vertex of the hull
        // and judged against the cube of its bounding box's diagonal, so that a hull far
        // from the origin is judged by its own size.
        let flat = || "the points are flat: their convex hull has no volume".to_string();
        let first = *points.first().ok_or_else(flat)?;
        let volume: Real = triangles
            .iter()
            .filter_map(|t| {
                let [a, b, c] = t.map(|i| points.get(i as usize).map(|p| *p - first));
                Some(a?.dot(b?.cross(c?)) / 6.0)
            })
            .sum();
        let lo = points.iter().fold(first, |m, p| m.min(*p));
        let hi = points.iter().fold(first, |m, p| m.max(*p));
        let solid = volume.abs() > 1e-12 * (hi - lo).length().powi(3);
        if points.len() < 4 || !solid {
            return Err(flat());
        }
        let polyhedron = ConvexPolyhedron::from_convex_mesh(points.clone(), &triangles)
            .ok_or_else(|| "the convex hull is not a closed convex mesh".to_string())?;
        let n = points.len();
        let mut edges: Vec<(u32, u32)> = Vec::with_capacity(triangles.len() * 6);
        for t in &triangles {
            for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
                if (a as usize) < n && (b as usize) < n {
                    edges.push((a, b));
                    edges.push((b, a));
                }
            }
        }
        edges.sort_unstable();
        edges.dedup();
        let mut offsets = vec![0u32; n + 1];
        for &(a, _) in &edges {
            offsets[a as usize + 1] += 1;
        }
        for i in 0..n {
            offsets[i + 1] += offsets[i];
        }
        let neighbours = edges.into_iter().map(|(_, b)| b).collect();
        let mut starts = [0u32; 6];
        for (k, start) in starts.iter_mut().enumerate() {
            let axis = k / 2;
            let sign = if k % 2 == 0 { -1.0 } else { 1.0 };
            let key = |p: &Vector| sign * p[axis];
            *start = (0..n).max_by(|&i, &j| key(&points[i]).total_cmp(&key(&points[j]))).ok_or_else(flat)? as u32;
        }
        let graph = Arc::new(VertexGraph { offsets, neighbours, starts });
        Ok(ClimbingHull { points, graph, polyhedron })
    }

    /// The hull's vertices (parry's vectors).
    pub fn points(&self) -> &[Vector] {
        &self.points
    }

    /// The hull's vertices.
    pub fn vertices(&self) -> impl Iterator<Item = crate::math::Vec3> + Clone + '_ {
        self.points.iter().map(|p| crate::mesh::from_p(*p))
    }

    /// The hull scaled by `factor` (`> 0`) about the origin (`None` for any other factor).
    pub fn scaled(&self, factor: Real) -> Option<Self> {
        if !(factor.is_finite() && factor > 0.0) {
            return None;
        }
        if factor == 1.0 {
            return Some(self.clone());
        }
        let points: Vec<Vector> = self.points.iter().map(|p| *p * factor).collect();
        let polyhedron = self.polyhedron.clone().scaled(Vector::splat(factor))?;
        Some(ClimbingHull { points, graph: self.graph.clone(), polyhedron })
    }

    /// The index of a vertex furthest along `dir`.
    pub fn support_index(&self, dir: Vector) -> usize {
        let g = &*self.graph;
        let mut best = g.starts[0] as usize;
        let mut best_dot = self.points[best].dot(dir);
        for &s in &g.starts[1..] {
            let d = self.points[s as usize].dot(dir);
            if d > best_dot {
                best = s as usize;
                best_dot = d;
            }
        }
        loop {
            let mut moved = false;
            let (lo, hi) = (g.offsets[best] as usize, g.offsets[best + 1] as usize);
            for &j in &g.neighbours[lo..hi] {
                let d = self.points[j as usize].dot(dir);
                if d > best_dot {
                    best = j as usize;
                    best_dot = d;
                    moved = true;
                }
            }
            if !moved {
                return best;
            }
        }
    }
}

impl SupportMap for ClimbingHull {
    fn local_support_point(&self, dir: Vector) -> Vector {
        self.points[self.support_index(dir)]
    }
}

impl PointQuery for ClimbingHull {
    fn project_local_point(&self, point: Vector, solid: bool) -> PointProjection {
        local_point_projection_on_support_map(self, &mut Default::default(), point, solid)
    }

    fn project_local_point_and_get_feature(&self, point: Vector) -> (PointProjection, FeatureId) {
        self.polyhedron.project_local_point_and_get_feature(point)
    }
}

impl RayCast for ClimbingHull {
    fn cast_local_ray_and_get_normal(
        &self,
        ray: &Ray,
        max_time_of_impact: Real,
        solid: bool,
    ) -> Option<RayIntersection> {
        self.polyhedron.cast_local_ray_and_get_normal(ray, max_time_of_impact, solid)
    }
}

impl Shape for ClimbingHull {
    fn compute_local_aabb(&self) -> Aabb {
        self.polyhedron.compute_local_aabb()
    }

    fn compute_local_bounding_sphere(&self) -> BoundingSphere {
        self.polyhedron.compute_local_bounding_sphere()
    }

    fn clone_dyn(&self) -> Box<dyn Shape> {
        Box::new(self.clone())
    }

    fn scale_dyn(&self, scale: Vector, _num_subdivisions: u32) -> Option<Box<dyn Shape>> {
        let points: Vec<Vector> = self.points.iter().map(|p| *p * scale).collect();
        Some(Box::new(ClimbingHull::from_points(&points).ok()?))
    }

    fn mass_properties(&self, density: Real) -> MassProperties {
        self.polyhedron.mass_properties(density)
    }

    fn is_convex(&self) -> bool {
        true
    }

    fn shape_type(&self) -> ShapeType {
        ShapeType::Custom
    }

    fn as_typed_shape(&self) -> TypedShape<'_> {
        TypedShape::Custom(self)
    }

    fn ccd_thickness(&self) -> Real {
        self.polyhedron.ccd_thickness()
    }

    fn ccd_angular_thickness(&self) -> Real {
        self.polyhedron.ccd_angular_thickness()
    }

    fn as_support_map(&self) -> Option<&dyn SupportMap> {
        Some(self as &dyn SupportMap)
    }

    fn feature_normal_at_point(&self, subshape: SubShapeId, feature: FeatureId, point: Vector) -> Option<Vector> {
        self.polyhedron.feature_normal_at_point(subshape, feature, point)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    fn brute_support(points: &[Vector], dir: Vector) -> Real {
        points.iter().map(|p| p.dot(dir)).fold(Real::NEG_INFINITY, Real::max)
    }

    fn uniform(rng: &mut Rng, lo: Real, hi: Real) -> Real {
        lo + (hi - lo) * rng.next_f64()
    }

    fn random_dir(rng: &mut Rng) -> Vector {
        loop {
            let v = Vector::new(uniform(rng, -1.0, 1.0), uniform(rng, -1.0, 1.0), uniform(rng, -1.0, 1.0));
            if v.length() > 1e-3 {
                return v;
            }
        }
    }

    fn check(points: &[Vector], what: &str) {
        let hull = ClimbingHull::from_points(points).unwrap();
        let mut rng = Rng::new(7);
        let mut dirs: Vec<Vector> = (0..2000).map(|_| random_dir(&mut rng)).collect();
        // Directions along faces' normals, where flat faces tie.
        for k in 0..3 {
            for s in [-1.0, 1.0] {
                let mut v = Vector::ZERO;
                v[k] = s;
                dirs.push(v);
            }
        }
        for dir in dirs {
            let got = hull.local_support_point(dir).dot(dir);
            let want = brute_support(points, dir);
            assert!((got - want).abs() <= 1e-12 * (1.0 + want.abs()), "{what}: along {dir:?} {got} vs {want}");
        }
    }

    #[test]
    fn the_climbing_support_is_the_furthest_point_of_every_hull() {
        let ico: Vec<Vector> = crate::mesh::icosphere(10.0, 3).vertices.iter().map(crate::mesh::to_p).collect();
        check(&ico, "icosphere");
        // A box with a grid of points on its faces: coplanar points and flat faces.
        let mut grid = vec![];
        for i in 0..=4 {
            for j in 0..=4 {
                for k in 0..=4 {
                    if [i, j, k].iter().any(|&c| c == 0 || c == 4) {
                        grid.push(Vector::new(i as Real * 3.0, j as Real * 2.0, k as Real));
                    }
                }
            }
        }
        check(&grid, "gridded box");
        let mut rng = Rng::new(3);
        for round in 0..20 {
            let cloud: Vec<Vector> = (0..200)
                .map(|_| {
                    Vector::new(
                        uniform(&mut rng, -5.0, 5.0),
                        uniform(&mut rng, -1.0, 1.0),
                        uniform(&mut rng, -20.0, 20.0),
                    )
                })
                .collect();
            check(&cloud, &format!("random cloud {round}"));
        }
        // A thin tilted wedge: its apex is within the axis extremes of its base.
        let wedge = [
            Vector::new(0.0, 0.0, 0.0),
            Vector::new(10.0, 0.0, 1.0),
            Vector::new(0.0, 10.0, 1.0),
            Vector::new(10.0, 10.0, 2.0),
            Vector::new(5.0, 5.0, 1.6),
        ];
        check(&wedge, "wedge");
    }

    #[test]
    fn a_scaled_hull_climbs_to_the_scaled_support() {
        let ico: Vec<Vector> = crate::mesh::icosphere(10.0, 2).vertices.iter().map(crate::mesh::to_p).collect();
        let hull = ClimbingHull::from_points(&ico).unwrap();
        let half = hull.scaled(0.5).unwrap();
        let mut rng = Rng::new(11);
        for _ in 0..200 {
            let dir = random_dir(&mut rng);
            let want = 0.5 * brute_support(&ico, dir);
            assert!((half.local_support_point(dir).dot(dir) - want).abs() < 1e-12);
        }
        assert!(hull.scaled(0.0).is_none() && hull.scaled(Real::NAN).is_none());
    }

    /// The engine's quickhull and parry's give the same solid: the same vertices and the
    /// same volume.
    #[test]
    fn the_quickhull_is_parrys_hull() {
        let mut rng = Rng::new(5);
        let ico: Vec<Vector> = crate::mesh::icosphere(10.0, 3).vertices.iter().map(crate::mesh::to_p).collect();
        let cloud: Vec<Vector> = (0..500).map(|_| random_dir(&mut rng) * 7.0).collect();
        for (what, points) in [("icosphere", ico), ("cloud", cloud)] {
            let (qp, qt) = quickhull_triangles(&points).unwrap().expect("no joggle needed");
            let (pp, pt) = parry3d_f64::transformation::try_convex_hull(&points).unwrap();
            let volume = |p: &[Vector], t: &[[u32; 3]]| -> Real {
                t.iter().map(|t| p[t[0] as usize].dot(p[t[1] as usize].cross(p[t[2] as usize])) / 6.0).sum()
            };
            let (vq, vp) = (volume(&qp, &qt), volume(&pp, &pt));
            assert!(vq > 0.0 && (vq - vp).abs() <= 1e-12 * vp, "{what}: {vq} vs {vp}");
            let mut q = qp.clone();
            q.sort_by(|a, b| a.to_array().partial_cmp(&b.to_array()).unwrap());
            let mut p = pp.clone();
            p.sort_by(|a, b| a.to_array().partial_cmp(&b.to_array()).unwrap());
            assert_eq!(q, p, "{what}: the same vertices");
        }
    }

    /// A hull finer than the facet budget is refused at once, saying so (parry's hull of
    /// these 200,000 points on a sphere is 400,000 triangles and seconds).
    #[test]
    fn a_hull_finer_than_the_budget_is_refused() {
        let mut rng = Rng::new(9);
        let sphere: Vec<Vector> = (0..200_000).map(|_| random_dir(&mut rng).normalize() * 20.0).collect();
        let e = ClimbingHull::from_points(&sphere).unwrap_err();
        assert!(e.contains("too fine: more than 400000 facets"), "{e}");
    }

    #[test]
    fn a_flat_point_set_has_no_climbing_hull() {
        let flat: Vec<Vector> = (0..10).map(|i| Vector::new(i as Real, (i * i) as Real, 0.0)).collect();
        assert!(ClimbingHull::from_points(&flat).unwrap_err().contains("flat"));
    }
}
