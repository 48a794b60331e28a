//! The camera of a 3-D view, kept apart from any renderer.

use super::Geometry;
use crate::math::Vec3;

/// A camera orbiting a target point: the view state of a 3-D viewer, kept apart from any
/// renderer so that it can be tested natively.
///
/// World up is `+y` (the built-in hands at `q = 0` lie in the `xy` plane with the fingers
/// along `+y`). The eye sits at `target + distance * dir(yaw, pitch)` with
/// `dir = (cos(pitch) sin(yaw), sin(pitch), cos(pitch) cos(yaw))`: `yaw = pitch = 0` looks
/// down the `-z` axis. Angles in radians, lengths in the units of the scene.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrbitView {
    pub target: Vec3,
    pub distance: f64,
    pub yaw: f64,
    pub pitch: f64,
    /// Radius of the framed scene (sets the zoom limits and the clip planes).
    pub radius: f64,
    /// Vertical field of view.
    pub fov_y: f64,
}

impl OrbitView {
    /// Vertical field of view of [`OrbitView::framing`], 45 degrees.
    pub const FOV_Y: f64 = std::f64::consts::FRAC_PI_4;
    /// The pitch stays this far from the poles, so that `+y` remains a valid up vector.
    const PITCH_LIMIT: f64 = std::f64::consts::FRAC_PI_2 - 0.01;

    /// The home view of a scene whose axis-aligned bounds are `lo`..`hi`, enlarged by
    /// `margin` (e.g. the largest ball radius): the whole box fits the vertical field of
    /// view, seen from the `-z` side (the palm of the built-in hands, whose fingers flex
    /// toward `-z`), a little from the side and from above.
    pub fn framing(lo: Vec3, hi: Vec3, margin: f64) -> Self {
        let radius = (0.5 * (hi - lo).norm() + margin.max(0.0)).max(1e-6);
        let fov_y = Self::FOV_Y;
        OrbitView {
            target: 0.5 * (lo + hi),
            distance: 1.1 * radius / (0.5 * fov_y).sin(),
            yaw: std::f64::consts::PI - 0.45,
            pitch: 0.35,
            radius,
            fov_y,
        }
    }

    /// Home view of a geometry (`None` when it is empty).
    pub fn of_geometry(geo: &Geometry) -> Option<Self> {
        let (lo, hi) = geo.bounds()?;
        let margin =
            geo.segments.iter().map(|s| s.radius).chain(geo.balls.iter().map(|b| b.radius)).fold(0.0, f64::max);
        Some(Self::framing(lo, hi, margin))
    }

    /// Keeps the view direction and moves the target and the distance so that `points`
    /// (world frame), each grown by `margin`, fill `fill` (0 < fill <= 1) of the half
    /// extents of a view of aspect `aspect` (width / height): the tightest of the two
    /// directions touches `fill`, every point stays inside. The target ends at the centre
    /// of the points' projected extent (two passes: the perspective shifts it a little).
    /// The radius (zoom limits, clip planes) becomes the points' bounding radius. Nothing
    /// changes without points or with a bad aspect or fill.
    pub fn fit(&mut self, points: &[Vec3], margin: f64, aspect: f64, fill: f64) {
        let ok = |x: f64| x.is_finite() && x > 0.0;
        if points.is_empty()
            || !ok(aspect)
            || !ok(fill)
            || fill > 1.0
            || points.iter().any(|p| !p.iter().all(|x| x.is_finite()))
        {
            return;
        }
        let margin = if margin.is_finite() { margin.max(0.0) } else { 0.0 };
        let (lo, hi) = points.iter().fold((points[0], points[0]), |(lo, hi), p| (lo.inf(p), hi.sup(p)));
        let center = 0.5 * (lo + hi);
        self.radius = (points.iter().map(|p| (p - center).norm()).fold(0.0, f64::max) + margin).max(1e-6);
        self.target = center;
        let t = (0.5 * self.fov_y).tan();
        let (d, r, u) = (self.direction(), self.right(), self.up());
        // Distance: every point's offset within the half extents at its depth.
        let distance_for = |target: &Vec3| {
            let mut distance: f64 = 0.0;
            for p in points {
                let v = p - target;
                let (a, b, c) = (v.dot(&r).abs() + margin, v.dot(&u).abs() + margin, v.dot(&d) + margin);
                distance = distance.max(c + a / (t * aspect * fill)).max(c + b / (t * fill));
            }
            distance.max(2.0 * margin).max(1e-6)
        };
        for _ in 0..3 {
            self.distance = distance_for(&self.target);
            // Recentre on the projected extent (in the target's depth plane).
            let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
            for p in points {
                let v = p - self.target;
                let depth = (self.distance - v.dot(&d)).max(1e-9);
                let (x, y) = (v.dot(&r) * self.distance / depth, v.dot(&u) * self.distance / depth);
                (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
            }
            self.target += 0.5 * (x0 + x1) * r + 0.5 * (y0 + y1) * u;
        }
        self.distance = distance_for(&self.target);
    }

    /// Unit vector from the target to the eye.
    pub fn direction(&self) -> Vec3 {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        Vec3::new(cp * sy, sp, cp * cy)
    }

    /// The eye position.
    pub fn eye(&self) -> Vec3 {
        self.target + self.distance * self.direction()
    }

    /// Unit vector pointing to the right of the screen.
    pub fn right(&self) -> Vec3 {
        let (sy, cy) = self.yaw.sin_cos();
        Vec3::new(cy, 0.0, -sy)
    }

    /// Unit vector pointing up the screen (orthogonal to the view direction).
    pub fn up(&self) -> Vec3 {
        self.direction().cross(&self.right())
    }

    /// Turns the eye around the target by `d_yaw` and `d_pitch` radians; the pitch is
    /// clamped short of the poles.
    pub fn orbit(&mut self, d_yaw: f64, d_pitch: f64) {
        if d_yaw.is_finite() && d_pitch.is_finite() {
            self.yaw = (self.yaw + d_yaw).rem_euclid(std::f64::consts::TAU);
            self.pitch = (self.pitch + d_pitch).clamp(-Self::PITCH_LIMIT, Self::PITCH_LIMIT);
        }
    }

    /// Multiplies the distance to the target by `factor` (< 1 moves closer), kept within
    /// 0.02 and 100 scene radii.
    pub fn zoom(&mut self, factor: f64) {
        if factor.is_finite() && factor > 0.0 {
            self.distance = (self.distance * factor).clamp(0.02 * self.radius, 100.0 * self.radius);
        }
    }

    /// Moves the target in the view plane so that the scene follows a drag of `dx`, `dy`
    /// pixels (`dy` down the screen) on a viewport `height` pixels high.
    pub fn pan(&mut self, dx: f64, dy: f64, height: f64) {
        if dx.is_finite() && dy.is_finite() && height > 0.0 {
            let per_pixel = 2.0 * self.distance * (0.5 * self.fov_y).tan() / height;
            self.target += per_pixel * (dy * self.up() - dx * self.right());
        }
    }

    /// The ray through pixel `(px, py)` (from the top-left corner, in the same pixels as
    /// `width` x `height`) of a perspective view with this camera: `(origin, unit
    /// direction)`, the origin at the eye. The inverse of what the renderer's projection
    /// does (vertical field of view `fov_y`, aspect `width / height`).
    pub fn ray(&self, px: f64, py: f64, width: f64, height: f64) -> (Vec3, Vec3) {
        let (w, h) = (width.max(1.0), height.max(1.0));
        let x = 2.0 * px / w - 1.0;
        let y = 1.0 - 2.0 * py / h;
        let t = (0.5 * self.fov_y).tan();
        let d = -self.direction() + x * t * (w / h) * self.right() + y * t * self.up();
        (self.eye(), d.normalize())
    }

    /// Where a world point appears: pixel `(px, py)` from the top-left corner of a
    /// `width` x `height` view, or `None` behind the eye. The inverse of [`OrbitView::ray`].
    pub fn project(&self, p: &Vec3, width: f64, height: f64) -> Option<(f64, f64)> {
        let (w, h) = (width.max(1.0), height.max(1.0));
        let v = p - self.eye();
        let depth = v.dot(&-self.direction());
        if depth <= 0.0 {
            return None;
        }
        let t = (0.5 * self.fov_y).tan();
        let x = v.dot(&self.right()) / (depth * t * (w / h));
        let y = v.dot(&self.up()) / (depth * t);
        Some(((x + 1.0) * 0.5 * w, (1.0 - y) * 0.5 * h))
    }

    /// Near and far clip distances that keep the framed scene visible.
    pub fn clip(&self) -> (f64, f64) {
        let far = self.distance + 4.0 * self.radius;
        ((self.distance - 4.0 * self.radius).max(far * 1e-4), far)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: Vec3, b: Vec3) -> bool {
        (a - b).norm() < 1e-9
    }

    #[test]
    fn framing_keeps_the_box_in_view_and_the_basis_orthonormal() {
        let v = OrbitView::framing(Vec3::new(-10.0, 0.0, -1.0), Vec3::new(10.0, 100.0, 1.0), 2.0);
        assert!(close(v.target, Vec3::new(0.0, 50.0, 0.0)));
        // The sphere of radius `radius` around the target fits the field of view.
        assert!(v.radius / v.distance < (0.5 * v.fov_y).sin());
        let (d, r, u) = (v.direction(), v.right(), v.up());
        for (a, b) in [(d, r), (d, u), (r, u)] {
            assert!(a.dot(&b).abs() < 1e-12);
        }
        assert!((d.norm() - 1.0).abs() < 1e-12 && (r.norm() - 1.0).abs() < 1e-12 && (u.norm() - 1.0).abs() < 1e-12);
        assert!(u.y > 0.0, "screen up follows world +y");
        let (near, far) = v.clip();
        assert!(near > 0.0 && near < v.distance - v.radius && far > v.distance + v.radius);
    }

    #[test]
    fn fit_fills_the_view_with_the_points_and_keeps_them_inside() {
        // A long thin box, seen from the home direction, in a wide view.
        let pts: Vec<Vec3> = (0..8)
            .map(|k| {
                Vec3::new(
                    if k & 1 == 0 { -10.0 } else { 10.0 },
                    if k & 2 == 0 { 0.0 } else { 120.0 },
                    if k & 4 == 0 { -3.0 } else { 3.0 },
                )
            })
            .collect();
        let mut v = OrbitView::framing(Vec3::new(-10.0, 0.0, -3.0), Vec3::new(10.0, 120.0, 3.0), 0.0);
        let before = v;
        let (w, h) = (1600.0, 900.0);
        v.fit(&pts, 1.0, w / h, 0.9);
        assert!(v.direction() == before.direction(), "the view direction is kept");
        assert!(
            v.distance < before.distance,
            "the box fits closer than its bounding sphere: {} vs {}",
            v.distance,
            before.distance
        );
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for p in &pts {
            let (x, y) = v.project(p, w, h).unwrap();
            (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
        }
        // Inside the 90% box, and touching it in one direction (within the margin's share).
        assert!(
            x0 >= 0.05 * w - 1e-6 && x1 <= 0.95 * w + 1e-6 && y0 >= 0.05 * h - 1e-6 && y1 <= 0.95 * h + 1e-6,
            "{x0} {x1} {y0} {y1}"
        );
        let fill = ((x1 - x0) / w).max((y1 - y0) / h);
        assert!(fill > 0.85, "the points fill {fill} of the view");
        // Centred.
        assert!(((x0 + x1) / 2.0 - w / 2.0).abs() < 0.02 * w && ((y0 + y1) / 2.0 - h / 2.0).abs() < 0.02 * h);
        // Bad input changes nothing.
        let kept = v;
        v.fit(&[], 0.0, 1.0, 0.9);
        v.fit(&pts, 0.0, f64::NAN, 0.9);
        v.fit(&pts, 0.0, 1.0, 0.0);
        v.fit(&[Vec3::new(f64::INFINITY, 0.0, 0.0)], 0.0, 1.0, 0.9);
        assert_eq!(v, kept);
    }

    #[test]
    fn orbit_zoom_and_pan_move_the_eye_as_a_user_expects() {
        let home = OrbitView { target: Vec3::zeros(), distance: 10.0, yaw: 0.0, pitch: 0.0, radius: 1.0, fov_y: 1.0 };
        assert!(close(home.eye(), Vec3::new(0.0, 0.0, 10.0)));
        assert!(close(home.right(), Vec3::x()) && close(home.up(), Vec3::y()));

        let mut v = home;
        v.orbit(std::f64::consts::FRAC_PI_2, 0.0);
        assert!(close(v.eye(), Vec3::new(10.0, 0.0, 0.0)));
        v.orbit(0.0, 10.0);
        assert!(v.pitch < std::f64::consts::FRAC_PI_2 && v.up().norm() > 0.99, "pitch clamped short of the pole");

        let mut v = home;
        v.zoom(0.5);
        assert!((v.distance - 5.0).abs() < 1e-12);
        v.zoom(1e-9);
        assert!((v.distance - 0.02).abs() < 1e-12, "zoom clamped at 0.02 radii");
        v.zoom(f64::NAN);
        v.zoom(-1.0);
        assert!((v.distance - 0.02).abs() < 1e-12, "bad factors are ignored");

        let mut v = home;
        let h = 100.0;
        let per_pixel = 2.0 * 10.0 * 0.5f64.tan() / h;
        v.pan(10.0, 0.0, h);
        assert!(
            close(v.target, Vec3::new(-10.0 * per_pixel, 0.0, 0.0)),
            "drag right: scene follows, target moves left"
        );
        v.pan(-10.0, 20.0, h);
        assert!(close(v.target, Vec3::new(0.0, 20.0 * per_pixel, 0.0)), "drag down: target moves up");
    }
}
