//! Contact-force distribution: the force-closure cost `SGVcost`, the friction checks
//! `SGcheckFriction` / `SGcheckAngle`, and the best internal forces. The toolbox leaves
//! the minimisation of `SGVcost` to `fminsearch`; here a quasi-Newton method (BFGS with
//! an Armijo line search on the analytic gradient) finds the internal forces `y` that
//! keep every contact force farthest inside its friction cone and force bounds.
//!
//! Contact forces: `lambda = -G^+ w + E y` (nl), with `E` (nl x nh) a basis of internal
//! forces (`G E = 0`) and `w` the external wrench on the object (`G lambda = -w`, the
//! first row of eq. (4)). Only the three force components of each contact enter the
//! friction model (the moment components of soft-finger and complete contacts are left
//! free).

use crate::math::{pinv_default_tol, Mat, Real, Vec3, Vector};

/// Friction and bounds of the force-closure cost.
#[derive(Debug, Clone, PartialEq)]
pub struct ForceOptions {
    /// Coulomb friction coefficient `mu`; the cone half-angle is `atan(mu)`.
    pub mu: Real,
    /// Minimum normal force component `fmin`.
    pub fmin: Real,
    /// Maximum contact force norm `fmax`.
    pub fmax: Real,
    /// Margin `k` of the barrier (the cost switches from `1/(2 sigma^2)` to its quadratic
    /// extension at `sigma = -k`), in force units.
    pub margin: Real,
    /// Iterations of the optimiser.
    pub max_iter: usize,
    /// Stop when the gradient norm falls below this (relative to the cost).
    pub grad_tol: Real,
}

impl Default for ForceOptions {
    fn default() -> Self {
        ForceOptions { mu: 0.5, fmin: 1.0, fmax: 30.0, margin: 0.01, max_iter: 500, grad_tol: 1e-10 }
    }
}

/// The force of contact `i` (its first three components) from `lambda`.
fn force(lambda: &Vector, i: usize) -> Vec3 {
    Vec3::new(lambda[3 * i], lambda[3 * i + 1], lambda[3 * i + 2])
}

/// The three constraints `sigma_ij <= 0` of contact force `f` with inward unit normal `n`:
/// `fmin - f.n` (enough normal force), `|f| - fmax` (not too large) and
/// `cos(atan mu) |f| - f.n` (inside the friction cone).
pub fn constraints(f: &Vec3, n: &Vec3, o: &ForceOptions) -> [Real; 3] {
    let alpha = 1.0 / (1.0 + o.mu * o.mu).sqrt();
    let fn_ = f.dot(n);
    let norm = f.norm();
    [o.fmin - fn_, norm - o.fmax, alpha * norm - fn_]
}

/// The barrier of `SGVcost` for one constraint value and its derivative.
fn barrier(sigma: Real, k: Real) -> (Real, Real) {
    if sigma < -k {
        (1.0 / (2.0 * sigma * sigma), -1.0 / (sigma * sigma * sigma))
    } else {
        let (a, b, c) = (3.0 / (2.0 * k.powi(4)), 4.0 / k.powi(3), 3.0 / (k * k));
        (a * sigma * sigma + b * sigma + c, 2.0 * a * sigma + b)
    }
}

/// `SGVcost`: the sum over contacts and constraints of the barrier, for
/// `lambda = lambda0 + E y`; also its gradient with respect to `y`.
pub fn cost(lambda0: &Vector, e: &Mat, y: &Vector, normals: &[Vec3], o: &ForceOptions) -> (Real, Vector) {
    let mut c = Cost::new(lambda0, e, normals, o);
    let mut grad = vec![0.0; e.ncols()];
    let f = c.eval(y.as_slice(), &mut grad);
    (f, Vector::from_vec(grad))
}

/// [`cost`] with its work vectors kept between evaluations (the optimiser evaluates it a
/// few hundred times per grasp).
struct Cost<'a> {
    lambda0: &'a Vector,
    e: &'a Mat,
    normals: &'a [Vec3],
    o: &'a ForceOptions,
    lambda: Vec<Real>,
    dl: Vec<Real>,
}

impl<'a> Cost<'a> {
    fn new(lambda0: &'a Vector, e: &'a Mat, normals: &'a [Vec3], o: &'a ForceOptions) -> Cost<'a> {
        let nl = lambda0.len();
        Cost { lambda0, e, normals, o, lambda: vec![0.0; nl], dl: vec![0.0; nl] }
    }

    /// The cost at `y` (nh); its gradient is written to `grad` (nh).
    fn eval(&mut self, y: &[Real], grad: &mut [Real]) -> Real {
        let (e, o) = (self.e, self.o);
        self.lambda.copy_from_slice(self.lambda0.as_slice());
        // E's columns as slices (column-major storage): nalgebra's strided column
        // iterators cost more than the arithmetic at these sizes.
        let nl = self.lambda.len();
        let columns = || e.as_slice().chunks_exact(nl.max(1));
        for (col, &yj) in columns().zip(y) {
            self.lambda.iter_mut().zip(col).for_each(|(l, c)| *l += c * yj);
        }
        self.dl.iter_mut().for_each(|x| *x = 0.0);
        let mut total = 0.0;
        let alpha = 1.0 / (1.0 + o.mu * o.mu).sqrt();
        for (i, n) in self.normals.iter().enumerate() {
            let f = Vec3::new(self.lambda[3 * i], self.lambda[3 * i + 1], self.lambda[3 * i + 2]);
            let norm = f.norm();
            let unit = if norm > 0.0 { f / norm } else { Vec3::zeros() };
            let s = constraints(&f, n, o);
            let grads = [-n, unit, unit * alpha - n];
            for (sj, gj) in s.iter().zip(grads.iter()) {
                let (v, dv) = barrier(*sj, o.margin);
                total += v;
                for r in 0..3 {
                    self.dl[3 * i + r] += dv * gj[r];
                }
            }
        }
        for (g, col) in grad.iter_mut().zip(columns()) {
            *g = dot(col, &self.dl);
        }
        total
    }
}

fn dot(a: &[Real], b: &[Real]) -> Real {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// One contact's force against its friction cone (`SGcheckAngle`, `SGcheckFriction`).
#[derive(Debug, Clone, PartialEq)]
pub struct FrictionCheck {
    /// Angle between the force and the inward normal (rad, in [0, pi]; the toolbox's
    /// `asin` folds angles above 90 degrees).
    pub angle: Real,
    /// Normal component `f . n`.
    pub normal_force: Real,
    /// Tangential magnitude `|f x n|`.
    pub tangential_force: Real,
    /// `cos(atan mu) |f| - f . n`: negative inside the cone.
    pub cone_margin: Real,
    /// Strictly inside the cone by the margin `k` (as `SGcheckFriction`).
    pub inside_cone: bool,
}

/// Friction check of every contact force in `lambda`.
pub fn check_friction(lambda: &Vector, normals: &[Vec3], o: &ForceOptions) -> Vec<FrictionCheck> {
    normals
        .iter()
        .enumerate()
        .map(|(i, n)| {
            let f = force(lambda, i);
            let s = constraints(&f, n, o);
            let t = f.cross(n).norm();
            FrictionCheck {
                angle: t.atan2(f.dot(n)),
                normal_force: f.dot(n),
                tangential_force: t,
                cone_margin: s[2],
                inside_cone: s[2] <= -o.margin,
            }
        })
        .collect()
}

/// The best internal forces.
#[derive(Debug, Clone)]
pub struct ForceDistribution {
    /// Internal-force coordinates `y` (nh).
    pub y: Vector,
    /// Contact forces `lambda = -G^+ w + E y` (nl).
    pub lambda: Vector,
    /// `SGVcost` at the optimum.
    pub cost: Real,
    /// Every contact's check at the optimum.
    pub friction: Vec<FrictionCheck>,
    /// All constraints satisfied: normal force >= fmin, |f| <= fmax, inside the cone.
    pub feasible: bool,
    /// Optimiser iterations used.
    pub iterations: usize,
}

/// Minimises `SGVcost` over `y` from a start that pushes every contact along its normal.
/// `g` is G (6 x nl), `e` an internal-force basis (nl x nh), `w` the external wrench,
/// `normals` the inward unit normals (nc). `None` when there is nothing to optimise
/// (no contacts or `nh = 0` and no load).
pub fn best_internal_forces(
    g: &Mat,
    e: &Mat,
    w: &[Real; 6],
    normals: &[Vec3],
    o: &ForceOptions,
) -> Option<ForceDistribution> {
    let nl = g.ncols();
    if normals.is_empty() || nl < 3 * normals.len() {
        return None;
    }
    let gp = pinv_default_tol(g)?;
    let lambda0 = -(gp * Vector::from_column_slice(w));
    let nh = e.ncols();
    // Start: the internal force closest to pushing every contact with (fmin + fmax)/2
    // along its normal.
    let mut target = Vector::zeros(nl);
    let mid = 0.5 * (o.fmin + o.fmax).max(o.fmin * 2.0);
    for (i, n) in normals.iter().enumerate() {
        for r in 0..3 {
            target[3 * i + r] = mid * n[r];
        }
    }
    let y0 = if nh > 0 { e.transpose() * (&target - &lambda0) } else { Vector::zeros(0) };
    let mut c = Cost::new(&lambda0, e, normals, o);
    let mut y = y0.as_slice().to_vec();
    let mut grad = vec![0.0; nh];
    let mut f = c.eval(&y, &mut grad);
    // The inverse Hessian approximation (nh x nh, row-major) and the step's work vectors.
    let mut h_inv = vec![0.0; nh * nh];
    let scaled_identity = |h: &mut [Real], v: Real| {
        h.iter_mut().for_each(|x| *x = 0.0);
        (0..nh).for_each(|i| h[i * nh + i] = v);
    };
    scaled_identity(&mut h_inv, 1.0 / dot(&grad, &grad).sqrt().max(1.0));
    let [mut dir, mut yn, mut gn, mut hy, mut s, mut yk] = std::array::from_fn(|_| vec![0.0; nh]);
    let times = |h: &[Real], v: &[Real], out: &mut [Real]| {
        for (i, x) in out.iter_mut().enumerate() {
            *x = dot(&h[i * nh..(i + 1) * nh], v);
        }
    };
    let mut it = 0;
    while it < o.max_iter && nh > 0 {
        it += 1;
        let gnorm = dot(&grad, &grad).sqrt();
        if gnorm <= o.grad_tol * f.abs().max(1.0) {
            break;
        }
        times(&h_inv, &grad, &mut dir);
        dir.iter_mut().for_each(|x| *x = -*x);
        if dot(&dir, &grad) >= 0.0 {
            scaled_identity(&mut h_inv, 1.0 / gnorm.max(1e-300));
            times(&h_inv, &grad, &mut dir);
            dir.iter_mut().for_each(|x| *x = -*x);
        }
        let mut t = 1.0;
        let slope = dot(&dir, &grad);
        let mut accepted = None;
        for _ in 0..60 {
            yn.iter_mut().zip(y.iter().zip(&dir)).for_each(|(n, (a, d))| *n = a + d * t);
            let fn_ = c.eval(&yn, &mut gn);
            if fn_.is_finite() && fn_ <= f + 1e-4 * t * slope {
                accepted = Some(fn_);
                break;
            }
            t *= 0.5;
        }
        let Some(fn_) = accepted else { break };
        // The BFGS update of the inverse Hessian, H' = (I - rho s y') H (I - rho y s') +
        // rho s s' with s = yn - y, y = gn - grad, expanded to rank-two terms (O(nh^2)).
        s.iter_mut().zip(yn.iter().zip(&y)).for_each(|(x, (a, b))| *x = a - b);
        yk.iter_mut().zip(gn.iter().zip(&grad)).for_each(|(x, (a, b))| *x = a - b);
        let sy = dot(&s, &yk);
        if sy > 1e-300 {
            let rho = 1.0 / sy;
            times(&h_inv, &yk, &mut hy);
            let yhy = dot(&yk, &hy);
            let ss = rho * rho * yhy + rho;
            for i in 0..nh {
                for j in 0..nh {
                    h_inv[i * nh + j] += ss * s[i] * s[j] - rho * (s[i] * hy[j] + hy[i] * s[j]);
                }
            }
        }
        let done = (f - fn_).abs() <= 1e-15 * f.abs().max(1e-300);
        std::mem::swap(&mut y, &mut yn);
        std::mem::swap(&mut grad, &mut gn);
        f = fn_;
        if done {
            break;
        }
    }
    let y = Vector::from_vec(y);
    let lambda = &lambda0 + e * &y;
    let friction = check_friction(&lambda, normals, o);
    let feasible =
        normals.iter().enumerate().all(|(i, n)| constraints(&force(&lambda, i), n, o).iter().all(|&s| s <= 0.0));
    Some(ForceDistribution { y, lambda, cost: f, friction, feasible, iterations: it })
}

/// `SGCFtau` as the paper means it (the shipped function errors: `Kjoint` is undefined):
/// the joint effort `|W J' lambda|` of contact forces `lambda` (nl), with `W` (nq x nq)
/// a joint weighting (`None` = identity).
pub fn joint_effort(j: &Mat, lambda: &Vector, w: Option<&Mat>) -> Real {
    let tau = j.transpose() * lambda;
    match w {
        Some(w) => (w * tau).norm(),
        None => tau.norm(),
    }
}

/// The internal forces that minimise the joint effort `|J' (lambda0 + E y)|` (least
/// squares, `y = -(J' E)^+ J' lambda0`), `lambda0 = -G^+ w`. Returns `(y, lambda)`.
pub fn min_effort_internal_forces(g: &Mat, j: &Mat, e: &Mat, w: &[Real; 6]) -> Option<(Vector, Vector)> {
    let lambda0 = -(pinv_default_tol(g)? * Vector::from_column_slice(w));
    let jte = j.transpose() * e;
    let y = -(pinv_default_tol(&jte)? * (j.transpose() * &lambda0));
    let lambda = &lambda0 + e * &y;
    Some((y, lambda))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gradient_matches_finite_differences() {
        let e = Mat::from_fn(6, 2, |i, j| ((i * 3 + j * 7) % 5) as f64 - 2.0);
        let l0 = Vector::from_fn(6, |i, _| 0.3 * i as f64);
        let normals = [Vec3::new(0.0, 0.0, 1.0), Vec3::new(0.0, 0.6, -0.8)];
        let o = ForceOptions::default();
        let y = Vector::from_vec(vec![0.7, -0.2]);
        let (_, g) = cost(&l0, &e, &y, &normals, &o);
        for k in 0..2 {
            let mut yp = y.clone();
            let mut ym = y.clone();
            yp[k] += 1e-7;
            ym[k] -= 1e-7;
            let fd = (cost(&l0, &e, &yp, &normals, &o).0 - cost(&l0, &e, &ym, &normals, &o).0) / 2e-7;
            assert!((fd - g[k]).abs() <= 1e-5 * fd.abs().max(1.0), "{fd} vs {}", g[k]);
        }
    }

    #[test]
    fn two_opposed_contacts_squeeze_within_the_cone() {
        // Two contacts on the x axis of a unit sphere, normals inward; G for hard fingers.
        let p = [Vec3::new(1.0, 0.0, 0.0), Vec3::new(-1.0, 0.0, 0.0)];
        let n = [Vec3::new(-1.0, 0.0, 0.0), Vec3::new(1.0, 0.0, 0.0)];
        let mut g = Mat::zeros(6, 6);
        for (i, pi) in p.iter().enumerate() {
            g.view_mut((0, 3 * i), (3, 3)).copy_from(&crate::math::Mat3::identity());
            g.view_mut((3, 3 * i), (3, 3)).copy_from(&crate::math::skew(pi));
        }
        let e = crate::math::null_space_default_tol(&g).unwrap();
        let o = ForceOptions::default();
        let d = best_internal_forces(&g, &e, &[0.0; 6], &n, &o).unwrap();
        assert!(d.feasible, "{d:?}");
        assert!((&g * &d.lambda).amax() < 1e-9);
        for c in &d.friction {
            assert!(c.angle < 1e-6 && c.normal_force >= o.fmin);
        }
        // A load along y must be carried by friction: still feasible for mu = 0.5.
        let d = best_internal_forces(&g, &e, &[0.0, 2.0, 0.0, 0.0, 0.0, 0.0], &n, &o).unwrap();
        assert!(d.feasible);
        assert!((&g * &d.lambda + Vector::from_vec(vec![0.0, 2.0, 0.0, 0.0, 0.0, 0.0])).amax() < 1e-9);
    }

    #[test]
    fn minimum_effort_forces_are_least_squares_optimal() {
        let g = Mat::from_fn(6, 9, |i, j| ((i * 5 + j * 3) % 7) as f64 - 3.0 + if i == j { 4.0 } else { 0.0 });
        let j = Mat::from_fn(9, 5, |i, k| ((i + 2 * k) % 5) as f64 * 0.3 - 0.5);
        let e = crate::math::null_space_default_tol(&g).unwrap();
        let w = [1.0, -2.0, 0.5, 0.1, 0.0, -0.3];
        let (_, lambda) = min_effort_internal_forces(&g, &j, &e, &w).unwrap();
        // Balances the load, and no perturbation within the internal forces does better.
        assert!((&g * &lambda + Vector::from_column_slice(&w)).amax() < 1e-9);
        let best = joint_effort(&j, &lambda, None);
        for k in 0..e.ncols() {
            for step in [-1e-3, 1e-3] {
                let l2 = &lambda + e.column(k) * step;
                assert!(joint_effort(&j, &l2, None) >= best - 1e-12);
            }
        }
    }
}
