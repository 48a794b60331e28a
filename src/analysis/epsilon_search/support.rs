//! The convex sets of the wrench space searched by [`super::epsilon_of_support`], each by its
//! support function: the hull of points, the Minkowski sum of the contacts' hulls with the
//! origin, and the same two for the exact circular cones.

use super::{add_to, dot, Wrench, D};
use crate::math::{Real, Vec3};

/// A convex set of the wrench space given by its support function.
pub trait SupportFunction {
    /// `h(u) = max_{w in W} u.w` and a point of `W` where it is attained.
    fn support(&self, u: &Wrench) -> (Real, Wrench);
}

/// The convex hull of points (the L1 set of linearised cones).
pub struct PointHull<'a>(pub &'a [Wrench]);

impl SupportFunction for PointHull<'_> {
    fn support(&self, u: &Wrench) -> (Real, Wrench) {
        let mut best = (Real::NEG_INFINITY, [0.0; D]);
        for w in self.0 {
            let h = dot(u, w);
            if h > best.0 {
                best = (h, *w);
            }
        }
        best
    }
}

/// The Minkowski sum of `conv({0} U group)` over consecutive groups of `per_contact`
/// points (the L-infinity set of linearised cones).
pub struct MinkowskiSum<'a> {
    pub wrenches: &'a [Wrench],
    pub per_contact: usize,
}

impl SupportFunction for MinkowskiSum<'_> {
    fn support(&self, u: &Wrench) -> (Real, Wrench) {
        let mut total = 0.0;
        let mut s = [0.0; D];
        for group in self.wrenches.chunks(self.per_contact.max(1)) {
            let mut best = (0.0, None);
            for w in group {
                let h = dot(u, w);
                if h > best.0 {
                    best = (h, Some(w));
                }
            }
            if let (h, Some(w)) = best {
                total += h;
                add_to(&mut s, w);
            }
        }
        (total, s)
    }
}

/// One exact friction cone in the wrench space: its unit-normal-force section is the
/// ellipse `{normal + a tangent[0] + b tangent[1] : a^2 + b^2 <= 1}` (6 coordinates each,
/// force then torque / `rho`; the tangents carry the friction coefficient).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConeWrench {
    pub normal: Wrench,
    pub tangent: [Wrench; 2],
}

impl ConeWrench {
    /// The cone of a hard-finger contact at `point` with inward `normal` (world frame,
    /// normalised here), friction `mu`, about `center`, torques divided by `rho`: the
    /// wrench of a force `f` is `(f, (point - center) x f / rho)`. Any orthonormal tangent
    /// basis gives the same ellipse.
    pub fn new(point: &Vec3, normal: &Vec3, center: &Vec3, mu: Real, rho: Real) -> ConeWrench {
        let n = normal.normalize();
        let helper = if n.x.abs() <= n.y.abs() && n.x.abs() <= n.z.abs() {
            Vec3::x()
        } else if n.y.abs() <= n.z.abs() {
            Vec3::y()
        } else {
            Vec3::z()
        };
        let t1 = (helper - n * n.dot(&helper)).normalize();
        let t2 = n.cross(&t1);
        let r = point - center;
        let map = |f: Vec3| -> Wrench {
            let t = r.cross(&f) / rho;
            [f.x, f.y, f.z, t.x, t.y, t.z]
        };
        ConeWrench { normal: map(n), tangent: [map(t1 * mu), map(t2 * mu)] }
    }

    /// The ellipse's support value in direction `u` and the point attaining it.
    fn support(&self, u: &Wrench) -> (Real, Wrench) {
        let (a, b) = (dot(u, &self.tangent[0]), dot(u, &self.tangent[1]));
        let r = a.hypot(b);
        let mut p = self.normal;
        if r > 0.0 {
            let (ca, cb) = (a / r, b / r);
            for (i, x) in p.iter_mut().enumerate() {
                *x += ca * self.tangent[0][i] + cb * self.tangent[1][i];
            }
        }
        (dot(u, &self.normal) + r, p)
    }

    /// The point at angle `t` on the ellipse's boundary.
    pub(super) fn at(&self, t: Real) -> Wrench {
        let (s, c) = t.sin_cos();
        let mut p = self.normal;
        for (i, x) in p.iter_mut().enumerate() {
            *x += c * self.tangent[0][i] + s * self.tangent[1][i];
        }
        p
    }

    /// The largest absolute coordinate over the ellipse.
    pub(super) fn max_abs(&self) -> Real {
        (0..D).map(|i| self.normal[i].abs() + self.tangent[0][i].hypot(self.tangent[1][i])).fold(0.0, Real::max)
    }
}

/// The union of exact cones' sections (the L1 set of exact cones: its hull).
pub struct ExactConesL1<'a>(pub &'a [ConeWrench]);

impl SupportFunction for ExactConesL1<'_> {
    fn support(&self, u: &Wrench) -> (Real, Wrench) {
        let mut best = (Real::NEG_INFINITY, [0.0; D]);
        for c in self.0 {
            let s = c.support(u);
            if s.0 > best.0 {
                best = s;
            }
        }
        best
    }
}

/// The Minkowski sum of `conv({0} U section_i)` (the L-infinity set of exact cones).
pub struct ExactConesLinf<'a>(pub &'a [ConeWrench]);

impl SupportFunction for ExactConesLinf<'_> {
    fn support(&self, u: &Wrench) -> (Real, Wrench) {
        let mut total = 0.0;
        let mut p = [0.0; D];
        for c in self.0 {
            let (h, s) = c.support(u);
            if h > 0.0 {
                total += h;
                add_to(&mut p, &s);
            }
        }
        (total, p)
    }
}
