//! Picking: the links as the view draws them, the link a ray from the camera hits, and
//! the point of a robot hand's collision surface it hits.

use super::{hand_geometry, LinkId};
use crate::grasp::Grasp;
use crate::math::{translation, Vec3};
use crate::mesh::shapes::ray_hit;
use crate::synthesis::collide::collision_shape;

/// A link as the view draws it and as a contact runs along it.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkLine {
    pub id: LinkId,
    /// The drawn segment (between consecutive joint positions).
    pub a: Vec3,
    pub b: Vec3,
    pub radius: f64,
    /// The contact line: the points at `alpha = 0` and `alpha = 1` on the link (they
    /// coincide with `a`, `b` when the link's DH offset `d` is zero).
    pub alpha0: Vec3,
    pub alpha1: Vec3,
}

/// Every link of the grasp's hand at its posture, for [`pick_link`].
pub fn link_lines(g: &Grasp) -> Vec<LinkLine> {
    hand_geometry(g)
        .segments
        .into_iter()
        .filter_map(|s| {
            let id = s.link?;
            let p0 = g.kin.link_point_frame(&g.model, id.finger, id.link, 0.0)?;
            let p1 = g.kin.link_point_frame(&g.model, id.finger, id.link, 1.0)?;
            Some(LinkLine { id, a: s.a, b: s.b, radius: s.radius, alpha0: translation(&p0), alpha1: translation(&p1) })
        })
        .collect()
}

/// The closest approach of the ray `origin + s dir` (`s >= 0`, `dir` unit) and the
/// segment `a + t (b - a)` (`t` in [0, 1]): `(s, t, distance)`.
pub fn ray_segment(origin: &Vec3, dir: &Vec3, a: &Vec3, b: &Vec3) -> (f64, f64, f64) {
    let u = b - a;
    let w = origin - a;
    let (uu, ud, uw, dw) = (u.dot(&u), u.dot(dir), u.dot(&w), dir.dot(&w));
    let denom = uu - ud * ud;
    // Closest points of the two lines, then clamped: t to the segment, s to the ray.
    // The closest points of the two lines; f(t) = min_s |ray(s) - seg(t)|^2 is convex, so
    // clamping t to the segment is exact. Then s >= 0: behind the eye, the eye itself is
    // the ray's closest point and t its projection onto the segment.
    let t = if uu <= 1e-300 {
        0.0
    } else if denom > 1e-12 * uu {
        ((uw - ud * dw) / denom).clamp(0.0, 1.0)
    } else {
        (uw / uu).clamp(0.0, 1.0)
    };
    let (s, t) = match (a + t * u - origin).dot(dir) {
        s if s >= 0.0 => (s, t),
        _ => (0.0, if uu <= 1e-300 { 0.0 } else { (uw / uu).clamp(0.0, 1.0) }),
    };
    let d = (origin + s * dir - (a + t * u)).norm();
    (s, t, d)
}

/// A picked link: which link, where along it (`alpha` as a contact's), the point on the
/// link and its distance from the eye along the ray.
#[derive(Debug, Clone, PartialEq)]
pub struct Pick {
    pub id: LinkId,
    pub alpha: f64,
    pub point: Vec3,
    pub depth: f64,
}

/// The link a ray hits: among the links whose drawn segment passes within
/// `tolerance * radius` of the ray, the one nearest the eye. `alpha` is the projection
/// of the hit onto the link's contact line, in [0, 1].
pub fn pick_link(lines: &[LinkLine], origin: &Vec3, dir: &Vec3, tolerance: f64) -> Option<Pick> {
    let n = dir.norm();
    if !(n.is_finite() && n > 0.0) {
        return None;
    }
    let dir = dir / n;
    let mut best: Option<Pick> = None;
    for l in lines {
        let (s, t, d) = ray_segment(origin, &dir, &l.a, &l.b);
        if d > tolerance * l.radius {
            continue;
        }
        let point = l.a + t * (l.b - l.a);
        let c = l.alpha1 - l.alpha0;
        let alpha = if c.norm_squared() > 1e-300 {
            ((point - l.alpha0).dot(&c) / c.norm_squared()).clamp(0.0, 1.0)
        } else {
            1.0
        };
        if best.as_ref().is_none_or(|b| s < b.depth) {
            best = Some(Pick { id: l.id, alpha, point, depth: s });
        }
    }
    best
}

/// A point of a robot hand's surface that a ray hits: the named link
/// (`HandModel::links[link]`), the point in the world frame and in the link's own frame (a
/// contact `{"link": NAME, "point": local}`), the surface's outward normal (world frame)
/// and the distance from the eye along the ray.
#[derive(Debug, Clone, PartialEq)]
pub struct SurfacePick {
    pub link: usize,
    pub point: Vec3,
    pub local: Vec3,
    pub normal: Vec3,
    pub depth: f64,
}

/// The first point of the hand's collision geometry (a robot description's `<collision>`
/// boxes, cylinders, spheres, capsules, ellipsoids and convex meshes, posed at the grasp's
/// posture) that the ray `origin + s dir` (`s >= 0`) hits, or `None`: a hand without
/// collision geometry, a miss, or only shapes that cannot be built (a collision mesh whose
/// file was not read has none; its link is picked by [`pick_link`]).
pub fn pick_surface(g: &Grasp, origin: &Vec3, dir: &Vec3) -> Option<SurfacePick> {
    let n = dir.norm();
    if !(n.is_finite() && n > 0.0 && origin.iter().all(|x| x.is_finite())) {
        return None;
    }
    let dir = dir / n;
    let mut best: Option<SurfacePick> = None;
    for (i, link) in g.model.links.iter().enumerate() {
        if link.collision.is_empty() {
            continue;
        }
        let Some(frame) = g.kin.named_link_frame(&g.model, i) else { continue };
        let Some(link_from_world) = frame.try_inverse() else { continue };
        for geom in &link.collision {
            let Some(shape) = collision_shape(geom) else { continue };
            let max_s = best.as_ref().map_or(f64::MAX, |b| b.depth);
            let Ok(Some((s, point, normal))) = ray_hit(&shape, &(frame * geom.origin), origin, &dir, max_s, &link.name)
            else {
                continue;
            };
            if best.as_ref().is_none_or(|b| s < b.depth) {
                let local = (link_from_world * point.push(1.0)).xyz();
                best = Some(SurfacePick { link: i, point, local, normal, depth: s });
            }
        }
    }
    best
}

/// What a click picks: a point of a robot hand's collision surface or a drawn link.
#[derive(Debug, Clone, PartialEq)]
pub enum Picked {
    Surface(SurfacePick),
    Link(Pick),
}

/// What the ray `origin + s dir` picks: the nearer of the hand's collision surface
/// ([`pick_surface`]) and the drawn links ([`pick_link`] within `tolerance` radii), or
/// `None`, also where `object` (the drawn object, if any) is in front of both.
pub fn pick(
    g: &Grasp,
    lines: &[LinkLine],
    origin: &Vec3,
    dir: &Vec3,
    tolerance: f64,
    object: Option<&crate::scene::Solid>,
) -> Option<Picked> {
    let unit = dir.try_normalize(0.0)?;
    // Depths are along the unit ray for all three.
    let front = object.and_then(|s| crate::objects::ray_hit(s, origin, &unit)).map(|(s, _)| s);
    let visible = |depth: f64| front.is_none_or(|s| depth <= s);
    let line = pick_link(lines, origin, &unit, tolerance).filter(|l| visible(l.depth));
    let surface = pick_surface(g, origin, &unit).filter(|p| visible(p.depth));
    match (surface, line) {
        (Some(p), Some(l)) if l.depth < p.depth => Some(Picked::Link(l)),
        (Some(p), _) => Some(Picked::Surface(p)),
        (None, Some(l)) => Some(Picked::Link(l)),
        (None, None) => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::translation;
    use crate::viz::test_scenes::{grasp, TIPS5};
    use crate::viz::{hand_geometry, OrbitView};

    #[test]
    fn ray_segment_and_picking() {
        let (s, t, d) =
            ray_segment(&Vec3::new(5.0, 0.0, 10.0), &-Vec3::z(), &Vec3::zeros(), &Vec3::new(10.0, 0.0, 0.0));
        assert!((s - 10.0).abs() < 1e-12 && (t - 0.5).abs() < 1e-12 && d.abs() < 1e-12);
        // Past the end: clamped to the end point.
        let (_, t, d) =
            ray_segment(&Vec3::new(13.0, 4.0, 10.0), &-Vec3::z(), &Vec3::zeros(), &Vec3::new(10.0, 0.0, 0.0));
        assert!((t - 1.0).abs() < 1e-12 && (d - 5.0).abs() < 1e-12);
        // Behind the eye: the eye is the closest point.
        let (s, _, d) = ray_segment(&Vec3::new(5.0, 0.0, 10.0), &Vec3::z(), &Vec3::zeros(), &Vec3::new(10.0, 0.0, 0.0));
        assert!(s == 0.0 && (d - 10.0).abs() < 1e-12);
        // Parallel to the segment.
        let (_, _, d) = ray_segment(&Vec3::new(0.0, 2.0, 0.0), &Vec3::x(), &Vec3::zeros(), &Vec3::new(10.0, 0.0, 0.0));
        assert!((d - 2.0).abs() < 1e-12);

        let line = |finger, z: f64| LinkLine {
            id: LinkId { finger, link: 1 },
            a: Vec3::new(0.0, 0.0, z),
            b: Vec3::new(10.0, 0.0, z),
            radius: 1.0,
            alpha0: Vec3::new(0.0, 0.0, z),
            alpha1: Vec3::new(10.0, 0.0, z),
        };
        let lines = [line(0, 0.0), line(1, 5.0)];
        let p = pick_link(&lines, &Vec3::new(2.5, 0.5, 20.0), &-Vec3::z(), 1.5).unwrap();
        assert_eq!(p.id, LinkId { finger: 1, link: 1 }, "the nearer link wins");
        assert!((p.alpha - 0.25).abs() < 1e-12 && (p.depth - 15.0).abs() < 1e-12);
        let p = pick_link(&lines, &Vec3::new(2.5, 0.5, -20.0), &Vec3::z(), 1.5).unwrap();
        assert_eq!(p.id.finger, 0, "from the other side the other link is nearer");
        assert!(pick_link(&lines, &Vec3::new(2.5, 3.0, 20.0), &-Vec3::z(), 1.5).is_none(), "a miss");
        assert!(pick_link(&lines, &Vec3::zeros(), &Vec3::zeros(), 1.5).is_none());
    }

    #[test]
    fn picking_through_the_camera_finds_the_link_under_the_pixel() {
        let g = grasp(TIPS5);
        let geo = hand_geometry(&g);
        let view = OrbitView::of_geometry(&geo).unwrap();
        let (w, h) = (800.0, 500.0);
        let lines = link_lines(&g);
        assert!(!lines.is_empty());
        let mut hits = 0;
        for l in &lines {
            let mid = 0.5 * (l.a + l.b);
            let (px, py) = view.project(&mid, w, h).unwrap();
            let (o, d) = view.ray(px, py, w, h);
            assert!((o + (mid - o).dot(&d) * d - mid).norm() < 1e-6, "ray and projection are inverse");
            if let Some(p) = pick_link(&lines, &o, &d, 1.5) {
                // Either this link or one in front of it.
                if p.id == l.id {
                    hits += 1;
                    assert!((0.0..=1.0).contains(&p.alpha));
                } else {
                    assert!(p.depth <= (mid - o).norm() + 1e-6);
                }
            }
        }
        assert!(hits * 2 > lines.len(), "most links are picked at their midpoint ({hits} of {})", lines.len());
        // The centre ray runs through the target.
        let (o, d) = view.ray(w / 2.0, h / 2.0, w, h);
        assert!((o + (view.target - o).dot(&d) * d - view.target).norm() < 1e-9);
    }

    #[test]
    fn picking_gives_the_contact_alpha_of_the_link() {
        let g = grasp(TIPS5);
        let lines = link_lines(&g);
        let l = lines.iter().find(|l| l.id == LinkId { finger: 1, link: 2 }).unwrap();
        let target = l.a + 0.3 * (l.b - l.a);
        let o = target + 100.0 * Vec3::new(0.3, 0.1, -1.0).normalize();
        let p = pick_link(std::slice::from_ref(l), &o, &(target - o), 1.5).unwrap();
        assert!((p.alpha - 0.3).abs() < 1e-6, "alpha {}", p.alpha);
        // The contact at that alpha lies at the picked point (d = 0 for this hand).
        let f = g.kin.link_point_frame(&g.model, 1, 2, p.alpha).unwrap();
        assert!((translation(&f) - p.point).norm() < 1e-6);
    }
}
