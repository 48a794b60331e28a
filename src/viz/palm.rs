//! The palm as a surface: the convex polygon through the finger bases (as the toolbox's
//! `SGplotPalm` draws it), in the plane that fits them best.

use super::Geometry;
use crate::grasp::Grasp;
use crate::math::{Mat3, Vec3};
use crate::objects::Mesh;

/// Settings of [`palm_polygon`]. Lengths in the units of the scene.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PalmOptions {
    /// Points closer than this to one another count as one.
    pub merge: f64,
    /// A polygon whose area is below `flat * extent^2` (extent: the largest distance
    /// between two points) is a line, not a palm.
    pub flat: f64,
}

impl Default for PalmOptions {
    fn default() -> Self {
        PalmOptions { merge: 1e-9, flat: 1e-3 }
    }
}

/// A planar convex polygon: its corners in order (counter-clockwise seen from the tip of
/// `normal`), the unit normal of its plane, and the centroid of the corners.
#[derive(Debug, Clone, PartialEq)]
pub struct Palm {
    pub corners: Vec<Vec3>,
    pub normal: Vec3,
    pub center: Vec3,
}

/// The palm of a grasp's hand: [`palm_polygon`] of its finger bases (the origins of the
/// fingers' base frames `F_0`, world frame). `None` with fewer than three distinct bases
/// or when they lie on a line.
pub fn hand_palm(g: &Grasp) -> Option<Palm> {
    let bases: Vec<Vec3> = g.kin.frames.iter().filter_map(|fr| fr.first()).map(crate::math::translation).collect();
    palm_polygon(&bases, &PalmOptions::default())
}

/// The convex polygon through `points` (world frame, any number): the points projected
/// onto their best-fitting plane (through their centroid, normal along the direction of
/// least spread), then their convex hull in that plane (Andrew's monotone chain), lifted
/// back. The corners are projections, so a point off the plane is moved onto it. `None`
/// with fewer than three distinct points, a non-finite point, or a degenerate (linear)
/// polygon.
pub fn palm_polygon(points: &[Vec3], options: &PalmOptions) -> Option<Palm> {
    if points.iter().any(|p| !p.iter().all(|x| x.is_finite())) {
        return None;
    }
    let mut pts: Vec<Vec3> = vec![];
    for p in points {
        if pts.iter().all(|q| (q - p).norm() > options.merge) {
            pts.push(*p);
        }
    }
    if pts.len() < 3 {
        return None;
    }
    let centroid = pts.iter().sum::<Vec3>() / pts.len() as f64;
    let mut scatter = Mat3::zeros();
    for p in &pts {
        let d = p - centroid;
        scatter += d * d.transpose();
    }
    let eig = scatter.symmetric_eigen();
    let order = {
        let mut k = [0usize, 1, 2];
        k.sort_by(|&a, &b| eig.eigenvalues[b].partial_cmp(&eig.eigenvalues[a]).unwrap_or(std::cmp::Ordering::Equal));
        k
    };
    let u: Vec3 = eig.eigenvectors.column(order[0]).into_owned();
    let mut normal: Vec3 = eig.eigenvectors.column(order[2]).into_owned();
    // A consistent orientation: the normal's largest component positive.
    let big = normal.iamax();
    if normal[big] < 0.0 {
        normal = -normal;
    }
    let v = normal.cross(&u);
    let flat: Vec<[f64; 2]> = pts.iter().map(|p| [(p - centroid).dot(&u), (p - centroid).dot(&v)]).collect();
    let hull = convex_hull_2d(&flat);
    let extent = pts.iter().flat_map(|a| pts.iter().map(move |b| (a - b).norm())).fold(0.0, f64::max);
    if hull.len() < 3
        || polygon_area(&hull.iter().map(|&i| flat[i]).collect::<Vec<_>>()) < options.flat * extent * extent
    {
        return None;
    }
    let corners: Vec<Vec3> = hull.iter().map(|&i| centroid + flat[i][0] * u + flat[i][1] * v).collect();
    let center = corners.iter().sum::<Vec3>() / corners.len() as f64;
    Some(Palm { corners, normal, center })
}

/// Indices of the convex hull of `p` in counter-clockwise order (no collinear points).
fn convex_hull_2d(p: &[[f64; 2]]) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..p.len()).collect();
    idx.sort_by(|&a, &b| (p[a][0], p[a][1]).partial_cmp(&(p[b][0], p[b][1])).unwrap_or(std::cmp::Ordering::Equal));
    let cross = |o: usize, a: usize, b: usize| {
        (p[a][0] - p[o][0]) * (p[b][1] - p[o][1]) - (p[a][1] - p[o][1]) * (p[b][0] - p[o][0])
    };
    let mut hull: Vec<usize> = Vec::with_capacity(2 * p.len());
    for pass in 0..2 {
        let start = hull.len();
        let it: Box<dyn Iterator<Item = &usize>> =
            if pass == 0 { Box::new(idx.iter()) } else { Box::new(idx.iter().rev()) };
        for &i in it {
            while hull.len() >= start + 2 && cross(hull[hull.len() - 2], hull[hull.len() - 1], i) <= 0.0 {
                hull.pop();
            }
            hull.push(i);
        }
        hull.pop();
    }
    hull
}

/// The area of a simple polygon (shoelace), positive counter-clockwise.
fn polygon_area(p: &[[f64; 2]]) -> f64 {
    let n = p.len();
    0.5 * (0..n).map(|i| p[i][0] * p[(i + 1) % n][1] - p[(i + 1) % n][0] * p[i][1]).sum::<f64>()
}

/// The palm as a two-sided triangle mesh (a fan around its centre, once with `normal` and
/// once reversed with `-normal`, each face shifted by `offset` along its own normal so that
/// the two sides do not fight for the same depth).
pub fn palm_mesh(palm: &Palm, offset: f64) -> Mesh {
    let mut m = Mesh::default();
    for side in [1.0, -1.0] {
        let n = side * palm.normal;
        let base = m.positions.len() as u32;
        m.positions.push(palm.center + offset * n);
        m.normals.push(n);
        for c in &palm.corners {
            m.positions.push(c + offset * n);
            m.normals.push(n);
        }
        let k = palm.corners.len() as u32;
        for i in 0..k {
            let (a, b) = (base + 1 + i, base + 1 + (i + 1) % k);
            m.triangles.push(if side > 0.0 { [base, a, b] } else { [base, b, a] });
        }
    }
    m
}

/// The points a view of `geo` must show (segment ends and ball centres; their radii come
/// as the largest radius), for [`super::OrbitView::fit`].
pub fn framing_points(geo: &Geometry) -> (Vec<Vec3>, f64) {
    let pts = geo.segments.iter().flat_map(|s| [s.a, s.b]).chain(geo.balls.iter().map(|b| b.center)).collect();
    let margin = geo.segments.iter().map(|s| s.radius).chain(geo.balls.iter().map(|b| b.radius)).fold(0.0, f64::max);
    (pts, margin)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn palm(points: &[[f64; 3]]) -> Option<Palm> {
        let pts: Vec<Vec3> = points.iter().map(|p| Vec3::new(p[0], p[1], p[2])).collect();
        palm_polygon(&pts, &PalmOptions::default())
    }

    #[test]
    fn the_hull_of_a_square_with_an_inner_point_is_the_square_in_order() {
        let p = palm(&[[0.0, 0.0, 5.0], [2.0, 0.0, 5.0], [1.0, 1.0, 5.0], [2.0, 2.0, 5.0], [0.0, 2.0, 5.0]]).unwrap();
        assert_eq!(p.corners.len(), 4, "{:?}", p.corners);
        assert!((p.normal - Vec3::z()).norm() < 1e-12, "normal {:?}", p.normal);
        assert!((p.center - Vec3::new(1.0, 1.0, 5.0)).norm() < 1e-12);
        assert!(p.corners.iter().all(|c| c.x != 1.0 || c.y != 1.0), "the inner point is not a corner");
        // Counter-clockwise about the normal: every consecutive cross product points along it.
        let k = p.corners.len();
        for i in 0..k {
            let (a, b, c) = (p.corners[i], p.corners[(i + 1) % k], p.corners[(i + 2) % k]);
            assert!((b - a).cross(&(c - b)).dot(&p.normal) > 0.0);
        }
    }

    #[test]
    fn a_tilted_noisy_plane_is_fitted_and_points_land_on_it() {
        // A pentagon in a plane turned about x, one corner lifted off it a little.
        let r = crate::math::rot_x(0.7);
        let mut pts: Vec<Vec3> = (0..5)
            .map(|i| {
                let t = std::f64::consts::TAU * i as f64 / 5.0;
                r * Vec3::new(30.0 * t.cos(), 30.0 * t.sin(), 0.0) + Vec3::new(10.0, -4.0, 2.0)
            })
            .collect();
        pts[2] += 0.5 * (r * Vec3::z());
        let p = palm_polygon(&pts, &PalmOptions::default()).unwrap();
        assert_eq!(p.corners.len(), 5);
        let n = r * Vec3::z();
        assert!(p.normal.dot(&n).abs() > 0.999, "normal {:?} vs {:?}", p.normal, n);
        for c in &p.corners {
            assert!((c - p.center).dot(&p.normal).abs() < 1e-9, "corner off the plane");
        }
    }

    #[test]
    fn too_few_repeated_collinear_or_bad_points_give_no_palm() {
        assert!(palm(&[]).is_none());
        assert!(palm(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]).is_none());
        assert!(palm(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 0.0, 0.0]]).is_none(), "repeated point");
        assert!(palm(&[[0.0, 0.0, 0.0], [1.0, 1.0, 1.0], [2.0, 2.0, 2.0], [3.0, 3.0, 3.0]]).is_none(), "collinear");
        assert!(palm(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, f64::NAN, 0.0]]).is_none());
        assert!(palm(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]).is_some(), "a triangle is a palm");
    }

    #[test]
    fn the_mesh_has_two_opposite_faces_of_the_polygon() {
        let p = palm(&[[0.0, 0.0, 0.0], [4.0, 0.0, 0.0], [4.0, 3.0, 0.0], [0.0, 3.0, 0.0]]).unwrap();
        let m = palm_mesh(&p, 0.01);
        assert_eq!(m.positions.len(), 2 * 5);
        assert_eq!(m.triangles.len(), 2 * 4);
        // Each face's winding agrees with its normal, and the faces' areas are the polygon's.
        let mut area = [0.0, 0.0];
        for t in &m.triangles {
            let [a, b, c] = t.map(|i| m.positions[i as usize]);
            let cr = (b - a).cross(&(c - a));
            let n = m.normals[t[0] as usize];
            assert!(cr.dot(&n) > 0.0, "winding against the normal");
            area[usize::from(n.dot(&p.normal) < 0.0)] += 0.5 * cr.norm();
        }
        assert!((area[0] - 12.0).abs() < 1e-9 && (area[1] - 12.0).abs() < 1e-9, "{area:?}");
    }

    #[test]
    fn the_paradigmatic_hand_has_a_palm_through_its_finger_bases() {
        let g = crate::viz::test_scenes::grasp(crate::viz::test_scenes::TIPS5);
        let p = hand_palm(&g).unwrap();
        assert!(p.corners.len() >= 3);
        let bases: Vec<Vec3> = (0..g.model.fingers.len()).map(|f| g.kin.joint_positions(f)[0]).collect();
        // Every corner is (the projection of) a finger base.
        for c in &p.corners {
            assert!(bases.iter().any(|b| (b - c).norm() < 1.0 + (b - p.center).dot(&p.normal).abs()), "corner {c:?}");
        }
    }
}
