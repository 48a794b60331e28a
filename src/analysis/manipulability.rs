//! Kinematic and force manipulability (`SGkinManipulability`, `SGforceManipulability`),
//! the synergy-actuated extension of eq. (12): the principal directions that maximise or
//! minimise `R_k = du' Wu du / dz' Wz dz` over the rigid-body motions, and the force
//! analogue `dw' Ww dw / dsigma' Ws dsigma` over the wrench-carrying solutions.
//!
//! Both solve a generalised symmetric eigenproblem `A v = d B v`. Differences from the
//! toolbox: the eigenpairs are sorted (largest first) instead of taken in whatever order
//! `eig` returns them; any number of rigid-body motions works (the toolbox needs >= 3 for
//! its plotting mesh); the force version is callable with its defaults (the toolbox's
//! one-argument form errors) and uses the "co" columns, the solutions with an external
//! wrench.

use super::hsolution::{HomogeneousSolution, Part, Unknown};
use super::Singular;
use crate::math::{generalized_symmetric_eigen, Mat};

/// Principal values and directions, largest value first.
#[derive(Debug, Clone)]
pub struct Manipulability {
    /// Eigenvalues `d_i` (ratios of the weighted squared norms), decreasing; `None` is an
    /// infinite ratio: a task direction that needs no input (e.g. a wrench the structure
    /// resists passively when there are fewer synergies than wrench components).
    pub values: Vec<Option<f64>>,
    /// `V` (k x k): eigenvectors in the coefficient space of the chosen columns,
    /// normalised `V' B V = I` for the finite values (`V' A V = I` for the infinite ones).
    pub v: Mat,
    /// Task-space directions (columns): object motions `ueig` (6 x k) for the kinematic
    /// version, wrenches `weig` for the force version.
    pub task: Mat,
    /// Input-space directions (columns): synergy motions `zeig` (nz x k) or synergy
    /// forces `seig`.
    pub input: Mat,
}

/// Relative size below which an eigenvalue of the reversed pencil counts as zero (its
/// ratio as infinite): the level of the homogeneous solution's own `1e-7` entry clipping.
const INFINITE_RATIO_RTOL: f64 = 1e-14;
/// A metric whose eigenvalues span more than this is treated as singular.
const DEFINITE_RCOND: f64 = 1e-12;

fn is_definite(m: &Mat) -> bool {
    match crate::math::symmetric_eigen(m) {
        Some((vals, _)) if !vals.is_empty() => {
            let max = vals[vals.len() - 1];
            max > 0.0 && vals[0] > DEFINITE_RCOND * max
        }
        _ => false,
    }
}

fn principal(task: &Mat, input: &Mat, w_task: &Mat, w_input: &Mat, what: &str) -> Result<Manipulability, Singular> {
    let a = task.transpose() * w_task * task;
    let b = input.transpose() * w_input * input;
    let k = a.nrows();
    // (value, eigenvector) pairs, unsorted.
    let mut pairs: Vec<(Option<f64>, crate::math::Vector)> = Vec::with_capacity(k);
    if is_definite(&b) {
        let (vals, v) = generalized_symmetric_eigen(&a, &b).ok_or_else(|| Singular::new(what, "Cholesky failed"))?;
        // Through B's Cholesky factor a ratio d is resolved to about eps d_max, so where B
        // is ill-conditioned the small ratios are not (a force pencil of a grasp whose `sco`
        // has a singular value 1e-6 of its largest: the largest 1/d 6% off). The reversed
        // pencil, through A's factor, resolves them: each ratio is taken from the side that
        // resolves it, above the geometric mean of the extremes from B's factor, below it
        // from A's (both ends to their precision, as LAPACK's QZ gives them, which the
        // toolbox's eig(A, B) uses where A and B are not exactly symmetric).
        let reversed = if is_definite(&a) { generalized_symmetric_eigen(&b, &a) } else { None }
            .filter(|(mu, _)| mu.len() == k && k > 0 && mu[k - 1] > 0.0);
        for (i, &d) in vals.iter().enumerate() {
            // The i-th smallest ratio is the i-th largest mu.
            let below = reversed.as_ref().and_then(|(mu, va)| {
                let (m, split) = (mu[k - 1 - i], (vals[k - 1].max(0.0) / mu[k - 1]).sqrt());
                (d < split && m > 0.0).then(|| (1.0 / m, va.column(k - 1 - i) / m.sqrt()))
            });
            pairs.push(match below {
                Some((d, v)) => (Some(d), v),
                None => (Some(d), v.column(i).into_owned()),
            });
        }
    } else if is_definite(&a) {
        // B is singular: solve the reversed pencil B v = mu A v (A definite), d = 1 / mu.
        let (mu, v) = generalized_symmetric_eigen(&b, &a).ok_or_else(|| Singular::new(what, "Cholesky failed"))?;
        let mu_max = mu.iter().fold(0.0f64, |m, &x| m.max(x));
        for (i, &m) in mu.iter().enumerate() {
            if m > INFINITE_RATIO_RTOL * mu_max {
                pairs.push((Some(1.0 / m), v.column(i) / m.sqrt()));
            } else {
                pairs.push((None, v.column(i).into_owned()));
            }
        }
    } else {
        return Err(Singular::new(what, "both the task and the input metrics are singular"));
    }
    // Infinite first, then decreasing.
    pairs.sort_by(|x, y| match (x.0, y.0) {
        (None, None) => std::cmp::Ordering::Equal,
        (None, _) => std::cmp::Ordering::Less,
        (_, None) => std::cmp::Ordering::Greater,
        (Some(p), Some(q)) => q.total_cmp(&p),
    });
    let mut vs = Mat::zeros(k, k);
    for (c, (_, v)) in pairs.iter().enumerate() {
        vs.set_column(c, v);
    }
    // An eigenvector's sign is arbitrary (the eigensolver's, or a last bit's): each is
    // taken with its task direction's largest entry positive (the input direction's when
    // the task direction is zero), so that the directions do not depend on the basis of
    // the columns or on round-off. Entries within 1e-9 of the largest (a symmetric grasp's
    // equal and opposite ones) count as equal, the first of them deciding. Equal
    // eigenvalues still leave a rotation free.
    let (t, u) = (task * &vs, input * &vs);
    for c in 0..k {
        let lead = |m: &Mat| {
            let col = m.column(c);
            let big = col.amax();
            col.iter().copied().find(|x| x.abs() >= (1.0 - 1e-9) * big).unwrap_or(0.0)
        };
        let l = match lead(&t) {
            0.0 => lead(&u),
            l => l,
        };
        if l < 0.0 {
            vs.column_mut(c).neg_mut();
        }
    }
    Ok(Manipulability { values: pairs.iter().map(|p| p.0).collect(), task: task * &vs, input: input * &vs, v: vs })
}

/// Kinematic manipulability over the rigid-body motions `urb`, `zrrb` of `Gamma`, with
/// weights `Wu` (6 x 6) and `Wz` (nz x nz).
pub fn kinematic(gamma: &HomogeneousSolution, wu: &Mat, wz: &Mat) -> Result<Manipulability, Singular> {
    if gamma.nrb == 0 {
        return Err(Singular::new("Gamma.urb", "there are no rigid-body motions (nrb = 0)"));
    }
    principal(&gamma.block(Unknown::U, Part::Rb), &gamma.block(Unknown::Zr, Part::Rb), wu, wz, "zrrb' Wz zrrb")
}

/// Force manipulability over the columns of `Gamma` that carry an external wrench
/// (`wco`, `sco`), with weights `Ww` (6 x 6) and `Ws` (nz x nz).
pub fn force(gamma: &HomogeneousSolution, ww: &Mat, ws: &Mat) -> Result<Manipulability, Singular> {
    principal(&gamma.block(Unknown::W, Part::Co), &gamma.block(Unknown::Sigma, Part::Co), ww, ws, "sco' Ws sco")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::hsolution::homogeneous_solution;
    use crate::analysis::Options;

    /// Every eigenvector comes with its task direction's largest entry positive, whatever
    /// the sign the eigensolver gave: the same directions from `Gamma` and from `Gamma`
    /// with its columns negated.
    /// A pencil whose ratios span 15 decades, with both metrics definite: every ratio to
    /// 1e-6 relative, the round-off of forming the metrics (through B's factor alone the
    /// smallest is resolved only to about eps d_max = 1e-7, a tenth of itself).
    #[test]
    fn both_ends_of_an_ill_conditioned_pencil_are_resolved() {
        let q = Mat::from_fn(3, 3, |i, j| ((i * 5 + j * 7) % 4) as f64 - 1.5 + if i == j { 2.0 } else { 0.0 }).qr().q();
        let (a, b) = ([1.0, 1e-3, 1e-6], [1e-9, 1e-3, 1.0]);
        let root = |d: [f64; 3]| {
            Mat::from_diagonal(&crate::math::Vector::from_column_slice(&d.map(f64::sqrt))) * q.transpose()
        };
        let m = principal(&root(a), &root(b), &Mat::identity(3, 3), &Mat::identity(3, 3), "test").unwrap();
        let want = [1e9, 1.0, 1e-6];
        for (got, want) in m.values.iter().zip(want) {
            let got = got.expect("finite");
            assert!((got - want).abs() <= 1e-6 * want, "{got} vs {want}");
        }
    }

    #[test]
    fn eigenvectors_have_the_canonical_sign() {
        let s = crate::bench::reference_scene().unwrap();
        let g = crate::grasp::Grasp::from_scene(&s).unwrap();
        let h = homogeneous_solution(&g, &Options::default()).unwrap();
        let mut flipped = h.clone();
        flipped.gamma.neg_mut();
        let (wu, wz) = (Mat::identity(6, 6), Mat::identity(g.nz(), g.nz()));
        for (a, b) in [
            (kinematic(&h, &wu, &wz).unwrap(), kinematic(&flipped, &wu, &wz).unwrap()),
            (force(&h, &wu, &wz).unwrap(), force(&flipped, &wu, &wz).unwrap()),
        ] {
            for c in 0..a.task.ncols() {
                let col = a.task.column(c);
                let lead = col.iter().copied().fold(0.0, |m: f64, x| if x.abs() > m.abs() { x } else { m });
                assert!(lead > 0.0, "column {c}: {col}");
            }
            assert!((&a.task - &b.task).amax() <= 1e-9 * a.task.amax());
            assert!((&a.input - &b.input).amax() <= 1e-9 * a.input.amax());
        }
    }

    /// Equal and opposite entries (to round-off) do not let a last bit pick the sign: the
    /// first of them decides.
    #[test]
    fn a_near_tie_keeps_the_first_entrys_sign() {
        let (i2, input) = (Mat::identity(2, 2), Mat::identity(2, 2));
        for d in [0.0, 1e-12, -1e-12] {
            // The first eigenvector is e1 (up to sign), its task direction (1, -1 - d).
            let task = Mat::from_row_slice(2, 2, &[1.0, 0.0, -1.0 - d, 0.0]);
            let m = principal(&task, &input, &i2, &i2, "test").unwrap();
            assert!(m.task[(0, 0)] > 0.0 && m.task[(1, 0)] < 0.0, "d = {d:e}: {}", m.task);
        }
    }
}
