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

impl ClimbingHull {
    /// The hull of `points`; the error says why there is none (no hull, no volume relative
    /// to the cube of the points' extent, not a closed convex mesh).
    pub fn from_points(points: &[Vector]) -> Result<Self, String> {
        let (points, triangles) =
            parry3d_f64::transformation::try_convex_hull(points).map_err(|e| format!("no convex hull: {e:?}"))?;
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

    #[test]
    fn a_flat_point_set_has_no_climbing_hull() {
        let flat: Vec<Vector> = (0..10).map(|i| Vector::new(i as Real, (i * i) as Real, 0.0)).collect();
        assert!(ClimbingHull::from_points(&flat).unwrap_err().contains("flat"));
    }
}
