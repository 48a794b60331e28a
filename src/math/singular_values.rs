//! Singular values of small matrices by one-sided (Hestenes) Jacobi: on the R of a
//! column-pivoted QR ([`singular_values_jacobi`]) or on the pivoted Cholesky factor of
//! `A A'` ([`singular_values_from_gram`], condition up to [`GRAM_SVD_MAX_CONDITION`]).
//! Both agree with nalgebra's SVD to round-off.

use super::{Mat, Real};

/// Singular values of `a` (descending) by Householder QR of the taller orientation
/// followed by one-sided (Hestenes) Jacobi on the small triangular factor. Jacobi
/// computes small singular values to high relative accuracy, so rank decisions against
/// `sigma_min / sigma_max` stay as reliable as with a full SVD. `None` when an entry is
/// not finite or Jacobi has not converged in 60 sweeps (the caller then falls back to
/// the SVD).
pub fn singular_values_jacobi(a: &Mat) -> Option<Vec<Real>> {
    let (qr, _) = PivotedQr::of_taller(a)?;
    qr.singular_values()
}

/// The Householder QR with column pivoting of the taller orientation `t` of a matrix
/// (`t` is `m x n`, `m >= n`): `t P = Q R`, `Q` (m x m) orthogonal, `R` (n x n) upper
/// triangular with rows ordered by size, `P` the column permutation. `t` is first scaled
/// by a power of two into a safe range (the squared norms underflow for entries below
/// ~1e-154), which leaves `Q` as it is and scales `R`.
pub(crate) struct PivotedQr {
    m: usize,
    n: usize,
    /// Column-major `m x n`: `R` on and above the diagonal, each reflector's tail
    /// (entries below the diagonal) below it.
    work: Vec<Real>,
    /// Each reflector's first entry and `v' v` (0: no reflection at that step).
    heads: Vec<(Real, Real)>,
    /// `perm[j]`: the column of `t` at position `j` of `t P`.
    perm: Vec<usize>,
    /// `t = t_scaled 2^scale`.
    scale: i32,
}

impl PivotedQr {
    /// The QR of `a` if it has at least as many rows as columns, else of `a'`; the flag
    /// says whether `a` was transposed. `None` when an entry is not finite.
    pub(crate) fn of_taller(a: &Mat) -> Option<(PivotedQr, bool)> {
        if !super::all_finite(a) {
            return None;
        }
        let transposed = a.nrows() < a.ncols();
        let mut work = if transposed { a.transpose().as_slice().to_vec() } else { a.as_slice().to_vec() };
        let (m, n) = if transposed { (a.ncols(), a.nrows()) } else { a.shape() };
        let scale = normalize_pow2(&mut work);
        let mut heads = vec![(0.0, 0.0); n];
        let mut perm: Vec<usize> = (0..n).collect();
        for j in 0..n {
            // Pivot: the column of largest remaining norm, which orders R's rows by size
            // and makes Jacobi on R' converge in two or three sweeps instead of six or
            // seven (Drmac and Veselic's preconditioning).
            let tail_norm = |c: &[Real]| c[j..m].iter().map(|x| x * x).sum::<Real>();
            let (mut best, mut best_norm) = (j, -1.0);
            for (p, c) in work.chunks_exact(m).enumerate().skip(j) {
                let v = tail_norm(c);
                if v > best_norm {
                    (best, best_norm) = (p, v);
                }
            }
            if best != j {
                let (lo, hi) = work.split_at_mut(best * m);
                lo[j * m..j * m + m].swap_with_slice(&mut hi[..m]);
                perm.swap(j, best);
            }
            let (left, right) = work.split_at_mut((j + 1) * m);
            let col = &mut left[j * m + j..j * m + m];
            // A remainder far below the matrix's largest entry (which the whole-matrix
            // scaling brought near 1) is scaled up by a power of two first: its squares
            // would be subnormal or zero, and the reflector then not orthogonal. The
            // reflector does not change with the scale of `v`; only R's entry is scaled
            // back.
            let cmax = col.iter().fold(0.0, |m: Real, v| m.max(v.abs()));
            if cmax == 0.0 {
                continue;
            }
            let tiny_exponent = cmax.log2().floor() as i32;
            let rescaled = tiny_exponent < -400;
            if rescaled {
                unscale_pow2(col, -tiny_exponent);
            }
            let norm = col.iter().map(|x| x * x).sum::<Real>().sqrt();
            if norm == 0.0 {
                continue;
            }
            let alpha = if col[0] > 0.0 { -norm } else { norm };
            // v = col - alpha e1, stored in col; H = I - 2 v v' / (v' v).
            col[0] -= alpha;
            let vtv = col.iter().map(|x| x * x).sum::<Real>();
            if vtv > 0.0 {
                for c in right.chunks_exact_mut(m) {
                    let cc = &mut c[j..m];
                    let f = 2.0 * col.iter().zip(cc.iter()).map(|(v, x)| v * x).sum::<Real>() / vtv;
                    for (x, v) in cc.iter_mut().zip(col.iter()) {
                        *x -= f * v;
                    }
                }
            }
            heads[j] = (col[0], vtv);
            col[0] = alpha;
            if rescaled {
                unscale_pow2(&mut col[..1], tiny_exponent);
            }
        }
        Some((PivotedQr { m, n, work, heads, perm, scale }, transposed))
    }

    /// The singular values of `t` (descending), by one-sided Jacobi on `R'`; `None`
    /// when Jacobi has not converged.
    pub(crate) fn singular_values(&self) -> Option<Vec<Real>> {
        let (m, n) = (self.m, self.n);
        if n == 0 {
            return Some(vec![]);
        }
        // Columns of R' (lower triangular): column j is row j of R.
        let mut r = vec![0.0; n * n];
        for j in 0..n {
            for i in j..n {
                r[j * n + i] = self.work[i * m + j];
            }
        }
        let mut s = jacobi_singular_values(&mut r, n)?;
        unscale_pow2(&mut s, self.scale);
        Some(s)
    }

    /// The SVD of `R` by one-sided Jacobi on `R'` ([`jacobi_svd`]): `t`'s singular values
    /// (descending, unscaled), `R`'s left and right singular vectors (`n x n` each, in that
    /// order), `R = U diag(sigma) V'` up to `t`'s power-of-two scale. `None` when Jacobi
    /// has not converged.
    pub(crate) fn svd_of_r(&self) -> Option<(Vec<Real>, Mat, Mat)> {
        // R' = U' diag(sigma) V'', so R = V' diag(sigma) U''.
        let (right, mut sigma, left) = jacobi_svd(&self.r().transpose())?;
        unscale_pow2(&mut sigma, self.scale);
        Some((sigma, left, right))
    }

    /// Whether `t`'s smallest singular value certainly exceeds `rtol` times its largest,
    /// from `R`'s diagonal alone: column pivoting makes `|r_kk|^2 >= sum_{i=k..j} r_ij^2`,
    /// so `sigma_min >= 3 |r_nn| / sqrt(4^n + 6n - 1)` (Faddeev, Kublanovskaya and
    /// Faddeeva; Higham, *Accuracy and Stability*, section 20.2), while
    /// `sigma_max <= ||R||_F <= sqrt(n) |r_11|`. `false` says nothing (the bound is
    /// pessimistic by up to `2^n`): the caller then computes the singular values. A
    /// factor of 2 covers the round-off between the computed `R` and the bound.
    pub(crate) fn full_rank_certified(&self, rtol: Real) -> bool {
        let (m, n) = (self.m, self.n);
        if n == 0 {
            return true;
        }
        let (r11, rnn) = (self.work[0].abs(), self.work[(n - 1) * m + n - 1].abs());
        let nf = n as Real;
        let lower = 3.0 * rnn / (4.0_f64.powi(n as i32) + 6.0 * nf - 1.0).sqrt();
        let upper = nf.sqrt() * r11;
        lower.is_finite() && upper.is_finite() && lower > 2.0 * rtol * upper
    }

    /// The last `m - n` columns of `Q` (m x (m - n)): an orthonormal basis of the
    /// complement of the first `n` columns, i.e. of `N(t')` when `t` has full column rank.
    pub(crate) fn trailing_q(&self) -> Mat {
        let (m, n) = (self.m, self.n);
        let mut e = Mat::zeros(m, m - n);
        for c in 0..m - n {
            e[(n + c, c)] = 1.0;
        }
        self.times_q(e)
    }

    /// `Q x` for the columns of `x` (m x k).
    pub(crate) fn times_q(&self, mut x: Mat) -> Mat {
        let (m, n) = (self.m, self.n);
        if m == 0 {
            return x;
        }
        // The reflectors applied last to first (reflector j touches rows j..).
        for col in x.as_mut_slice().chunks_exact_mut(m) {
            for j in (0..n).rev() {
                let (v0, vtv) = self.heads[j];
                if vtv == 0.0 {
                    continue;
                }
                let tail = &self.work[j * m + j + 1..j * m + m];
                let y = &mut col[j..m];
                let dot = v0 * y[0] + tail.iter().zip(&y[1..]).map(|(v, w)| v * w).sum::<Real>();
                let f = 2.0 * dot / vtv;
                y[0] -= f * v0;
                for (w, v) in y[1..].iter_mut().zip(tail) {
                    *w -= f * v;
                }
            }
        }
        x
    }

    /// `R` (n x n, upper triangular; scaled as `t` was).
    pub(crate) fn r(&self) -> Mat {
        let (m, n) = (self.m, self.n);
        Mat::from_fn(n, n, |i, j| if i <= j { self.work[j * m + i] } else { 0.0 })
    }

    /// `P x` for the rows of `x` (n x k): row `j` of `x` goes to row `perm[j]`.
    pub(crate) fn times_p(&self, x: &Mat) -> Mat {
        let mut out = Mat::zeros(x.nrows(), x.ncols());
        for (j, &p) in self.perm.iter().enumerate() {
            out.row_mut(p).copy_from(&x.row(j));
        }
        out
    }

    /// Rows of `t`.
    pub(crate) fn rows(&self) -> usize {
        self.m
    }
}

/// Magnitudes inside which [`normalize_pow2`] leaves a matrix alone: far enough from
/// both ends of `f64` that the squares and products of squares in QR and Jacobi
/// (`gamma^2`, `alpha beta`, `w^2 + h^2`) neither overflow nor underflow.
const POW2_SAFE: (Real, Real) = (1.0 / 4294967296.0, 4294967296.0); // 2^-32, 2^32

/// `2^e` for `e` in `-1022..=1023`.
fn pow2(e: i32) -> Real {
    Real::from_bits(((e + 1023) as u64) << 52)
}

/// Scales `x` by a power of two (exact, barring entries that become subnormal, so the
/// later arithmetic gives the same bits as it would unscaled, only without underflow
/// or overflow) so that its largest magnitude is in `[1, 2)`,
/// when that magnitude is outside [`POW2_SAFE`] and finite; returns `e` with
/// `x_before = x_after 2^e` (0 when unscaled).
fn normalize_pow2(x: &mut [Real]) -> i32 {
    let big = x.iter().fold(0.0, |m: Real, v| m.max(v.abs()));
    if !(big.is_finite() && big > 0.0) || (POW2_SAFE.0..=POW2_SAFE.1).contains(&big) {
        return 0;
    }
    let e = big.log2().floor() as i32;
    unscale_pow2(x, -e);
    e
}

/// `x <- x 2^e`, undoing [`normalize_pow2`] (in two steps, each a normal power of two:
/// `2^e` alone may not be one).
fn unscale_pow2(x: &mut [Real], e: i32) {
    if e != 0 {
        let (s1, s2) = (pow2(e / 2), pow2(e - e / 2));
        for v in x.iter_mut() {
            *v = *v * s1 * s2;
        }
    }
}

/// Largest condition number `sigma_max / sigma_min` that [`singular_values_from_gram`]
/// accepts. Forming `a a'` squares the condition, so its singular values carry a relative
/// error of about `eps (sigma_max / sigma_i)^2`: at most ~1e-8 here, against the exact
/// ones' ~1e-15 (the toolbox itself goes through `eig(a a')`).
pub const GRAM_SVD_MAX_CONDITION: Real = 1e4;

/// Singular values (descending) of a wide matrix `a` (k x n) from its Gram matrix
/// `g = a a'` (k x k): pivoted Cholesky `P g P' = L L'`, then one-sided Jacobi on `L`,
/// whose singular values are `a`'s (`L = R'` of the column-pivoted QR of `a'`, the
/// factor [`singular_values_jacobi`] rotates, without the Householder passes over all n
/// columns). `None` when `g` is not numerically positive definite or the condition
/// exceeds [`GRAM_SVD_MAX_CONDITION`]: the caller then uses [`singular_values_jacobi`]
/// on `a`, which is accurate at every condition.
pub fn singular_values_from_gram(g: &Mat) -> Option<Vec<Real>> {
    let k = g.nrows();
    if g.ncols() != k || k == 0 {
        return None;
    }
    // A Gram matrix this small may have lost digits to underflow when it was formed (its
    // entries are products): the caller's QR path, which scales first, is accurate.
    if g.diagonal().iter().fold(0.0, |m: Real, &v| m.max(v)) < Real::MIN_POSITIVE.sqrt() {
        return None;
    }
    // The whole symmetric matrix is kept, so that a pivot swaps whole rows and columns
    // (on the stack up to 8 x 8).
    let (mut small, mut large) = ([0.0; 64], Vec::new());
    let w: &mut [Real] = if k <= 8 {
        &mut small[..k * k]
    } else {
        large.resize(k * k, 0.0);
        &mut large
    };
    w.copy_from_slice(g.as_slice());
    for j in 0..k {
        let p = (j..k).max_by(|&a, &b| w[a * k + a].total_cmp(&w[b * k + b]))?;
        if !(w[p * k + p] > 0.0 && w[p * k + p].is_finite()) {
            return None;
        }
        if p != j {
            for c in 0..k {
                w.swap(c * k + j, c * k + p);
            }
            for i in 0..k {
                w.swap(j * k + i, p * k + i);
            }
        }
        let d = w[j * k + j].sqrt();
        w[j * k + j] = d;
        for i in j + 1..k {
            w[j * k + i] /= d;
        }
        for c in j + 1..k {
            let f = w[j * k + c];
            for i in j + 1..k {
                w[c * k + i] -= w[j * k + i] * f;
            }
        }
    }
    for j in 1..k {
        w[j * k..j * k + j].fill(0.0);
    }
    let s = jacobi_singular_values(w, k)?;
    (s[k - 1] > 0.0 && s[0] <= GRAM_SVD_MAX_CONDITION * s[k - 1]).then_some(s)
}

/// Every pair `(p, q)`, `p < q`, of `0..n` once, in round-robin order: each round pairs
/// disjoint columns, so consecutive rotations do not wait on each other's results (in
/// row-cyclic order every rotation of a row reuses column `p`, a chain of divisions and
/// square roots). Parallel orderings converge like the cyclic one.
fn round_robin_pairs(n: usize) -> Vec<(usize, usize)> {
    // The circle method: position 0 stays, the others rotate; with n odd, a phantom
    // column n sits out one round each.
    let m = n + n % 2;
    let mut seats: Vec<usize> = (0..m).collect();
    let mut pairs = Vec::with_capacity(n * n.saturating_sub(1) / 2);
    for _ in 0..m.saturating_sub(1) {
        for i in 0..m / 2 {
            let (a, b) = (seats[i], seats[m - 1 - i]);
            if a < n && b < n {
                pairs.push((a.min(b), a.max(b)));
            }
        }
        seats[1..].rotate_right(1);
    }
    pairs
}

/// Singular values (descending) of the n x n matrix `r` (column-major), whose columns
/// are rotated in place; `None` when Jacobi has not converged in 60 sweeps.
fn jacobi_singular_values(r: &mut [Real], n: usize) -> Option<Vec<Real>> {
    let e = normalize_pow2(r);
    if !hestenes(r, n, n, None) {
        return None;
    }
    let mut s: Vec<Real> = r.chunks_exact(n).map(|c| c.iter().map(|x| x * x).sum::<Real>().sqrt()).collect();
    s.sort_by(|a, b| b.total_cmp(a));
    unscale_pow2(&mut s, e);
    Some(s)
}

/// One-sided (Hestenes) Jacobi on the `n` columns (each of length `m`, column-major) of
/// `r`, already scaled by [`normalize_pow2`]: pairs of columns are rotated until all are
/// mutually orthogonal, each rotation also applied to the columns of `v` (`n x n`) when
/// given. Returns whether it converged in 60 sweeps.
fn hestenes(r: &mut [Real], m: usize, n: usize, mut v: Option<&mut [Real]>) -> bool {
    // The squared column norms are refreshed each sweep and updated through each rotation
    // (`a' = a - t g`, `b' = b + t g`), so a pair costs one dot product, not three.
    // The comparisons below square the squared norms, so the matrix is first brought
    // to a range where that neither underflows (singular values below ~1e-77: every
    // rotation skipped, the column norms returned) nor overflows (beyond ~1e77).
    const MAX_SWEEPS: usize = 60;
    let tol = (n as Real).sqrt() * Real::EPSILON;
    // (Small orders, the quality indices' 6 x 6, allocate nothing here: the schedule is
    // built once, the norms live on the stack.)
    const SMALL: usize = 8;
    static SCHEDULES: std::sync::OnceLock<Vec<Vec<(usize, usize)>>> = std::sync::OnceLock::new();
    let owned;
    let pairs: &[(usize, usize)] = if n <= SMALL {
        &SCHEDULES.get_or_init(|| (0..=SMALL).map(round_robin_pairs).collect())[n]
    } else {
        owned = round_robin_pairs(n);
        &owned
    };
    let (mut small_norms, mut large_norms) = ([0.0; SMALL], Vec::new());
    let norms: &mut [Real] = if n <= SMALL {
        &mut small_norms[..n]
    } else {
        large_norms.resize(n, 0.0);
        &mut large_norms
    };
    for _ in 0..MAX_SWEEPS {
        for (v, c) in norms.iter_mut().zip(r.chunks_exact(m)) {
            *v = c.iter().map(|x| x * x).sum::<Real>();
        }
        let mut rotated = false;
        for &(p, qi) in pairs {
            let (head, tail) = r.split_at_mut(qi * m);
            let cp = &mut head[p * m..p * m + m];
            let cq = &mut tail[..m];
            let gamma: Real = cp.iter().zip(cq.iter()).map(|(x, y)| x * y).sum();
            let (alpha, beta) = (norms[p], norms[qi]);
            // Orthogonal to working accuracy: the threshold of LAPACK's dgesvj,
            // sqrt(n) eps (plain eps is below the dot product's own round-off, and
            // then a sweep can go on rotating noise).
            // (Compared squared: a square root less per pair; the scaling above
            // keeps the products in range.)
            if gamma == 0.0 || gamma * gamma <= tol * tol * (alpha * beta) {
                continue;
            }
            rotated = true;
            // tan = sign(zeta) / (|zeta| + sqrt(1 + zeta^2)), zeta = (beta - alpha) /
            // (2 gamma), multiplied through by |2 gamma|: one division fewer. The
            // divider is what bounds a 6 x 6 Jacobi.
            let (w, h) = (beta - alpha, 2.0 * gamma);
            let r2 = w * w + h * h;
            let tan = if r2.is_finite() {
                (if w.is_sign_negative() { -h } else { h }) / (w.abs() + r2.sqrt())
            } else {
                let zeta = w / h;
                zeta.signum() / (zeta.abs() + (1.0 + zeta * zeta).sqrt())
            };
            let cos = 1.0 / (1.0 + tan * tan).sqrt();
            let sin = cos * tan;
            for (x, y) in cp.iter_mut().zip(cq.iter_mut()) {
                let (xp, yq) = (*x, *y);
                *x = cos * xp - sin * yq;
                *y = sin * xp + cos * yq;
            }
            if let Some(v) = v.as_deref_mut() {
                let (vh, vt) = v.split_at_mut(qi * n);
                for (x, y) in vh[p * n..p * n + n].iter_mut().zip(vt[..n].iter_mut()) {
                    let (xp, yq) = (*x, *y);
                    *x = cos * xp - sin * yq;
                    *y = sin * xp + cos * yq;
                }
            }
            norms[p] = alpha - tan * gamma;
            norms[qi] = beta + tan * gamma;
        }
        if !rotated {
            return true;
        }
    }
    false
}

/// The SVD `t = U diag(sigma) V'` of a tall `t` (`m x n`, `m >= n`) by one-sided
/// (Hestenes) Jacobi with the rotations accumulated: `U` (`m x n`, orthonormal columns),
/// `sigma` (descending) and `V` (`n x n`, orthogonal). Reliable on the rank-deficient
/// matrices where the bidiagonal SVD's vectors can be wrong: each rotation is exactly
/// orthogonal, so `t V` stays `t`'s image and its columns, once mutually orthogonal to
/// `sqrt(n) eps`, are `U diag(sigma)`. A column left at zero (or below `2^-200` of the
/// largest) gets an orthonormal completion instead. `None` when `t` is not finite,
/// `m < n`, or Jacobi has not converged in 60 sweeps.
pub(crate) fn jacobi_svd(t: &Mat) -> Option<(Mat, Vec<Real>, Mat)> {
    let (m, n) = t.shape();
    if m < n || !super::all_finite(t) {
        return None;
    }
    let mut w = t.as_slice().to_vec();
    let e = normalize_pow2(&mut w);
    let mut v = Mat::identity(n, n);
    if !hestenes(&mut w, m, n, Some(v.as_mut_slice())) {
        return None;
    }
    let w = Mat::from_vec(m, n, w);
    let mut order: Vec<(usize, Real)> = w.as_slice().chunks_exact(m.max(1)).map(scaled_norm).enumerate().collect();
    order.sort_by(|a, b| b.1.total_cmp(&a.1));
    let (mut u, mut vs) = (Mat::zeros(m, n), Mat::zeros(n, n));
    let mut sigma = Vec::with_capacity(n);
    let mut nonzero = 0;
    // A column this far below the largest may have been left unrotated (its products with
    // the others underflow in Jacobi's test): its direction is not trusted, and the
    // completion gives that left singular vector instead.
    let trusted = order.first().map_or(0.0, |&(_, s)| s) * pow2(-200);
    for (c, &(j, s)) in order.iter().enumerate() {
        vs.set_column(c, &v.column(j));
        if s > trusted && nonzero == c {
            u.set_column(c, &(w.column(j) / s));
            nonzero += 1;
        }
        sigma.push(s);
    }
    unscale_pow2(&mut sigma, e);
    let u = orthonormal_completion(&u.columns(0, nonzero).into_owned(), n);
    Some((u, sigma, vs))
}

/// The Euclidean norm of `c`, its squares summed at a scale where they neither underflow
/// nor overflow when they would (a column far below the matrix's largest entry).
fn scaled_norm(c: &[Real]) -> Real {
    let sum = c.iter().map(|x| x * x).sum::<Real>();
    if sum.is_finite() && (sum == 0.0 || sum >= 1e-280) && sum <= 1e280 {
        return sum.sqrt();
    }
    let big = c.iter().fold(0.0, |m: Real, v| m.max(v.abs()));
    if !(big.is_finite() && big > 0.0) {
        return big;
    }
    c.iter().map(|x| (x / big) * (x / big)).sum::<Real>().sqrt() * big
}

/// `q` (`m x r`, orthonormal columns) followed by `cols - r` unit columns orthogonal to
/// it and to each other (`m x cols`, `cols <= m`): each the coordinate vector least in
/// `q`'s span so far, Gram-Schmidt'd twice against the columns before it.
pub(crate) fn orthonormal_completion(q: &Mat, cols: usize) -> Mat {
    let (m, r) = q.shape();
    let mut out = Mat::zeros(m, cols.max(r));
    out.columns_mut(0, r).copy_from(q);
    for c in r..cols {
        let basis = out.columns(0, c);
        let leverage = |i: usize| basis.row(i).norm_squared();
        let i = (0..m).min_by(|&a, &b| leverage(a).total_cmp(&leverage(b))).unwrap_or(0);
        let mut x = crate::math::Vector::zeros(m);
        x[i] = 1.0;
        for _ in 0..2 {
            let coef = basis.transpose() * &x;
            x -= basis * coef;
        }
        let norm = x.norm();
        out.set_column(c, &(x / norm));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::gram;
    use crate::math::testing::sample;

    /// The diagonal certificate of full rank never contradicts the singular values: on
    /// matrices graded from well-conditioned to numerically singular, whenever it
    /// certifies, `sigma_min > rtol sigma_max` (and it does certify the well-conditioned
    /// ones); a rank-deficient or zero matrix is never certified.
    #[test]
    fn the_full_rank_certificate_agrees_with_the_singular_values() {
        let rtol = 16.0 * Real::EPSILON;
        let mut certified = 0;
        for (k, (m, n)) in [(16, 15), (15, 16), (6, 15), (22, 15), (7, 7), (3, 1)].into_iter().enumerate() {
            for (e, decay) in [1.0_f64, 1e-2, 1e-6, 1e-10, 1e-14, 1e-17].into_iter().enumerate() {
                // Columns scaled down geometrically to `decay` at the last.
                let mut a = sample(m, n, (100 * k + e) as u64);
                let cols = a.ncols();
                for (j, mut c) in a.column_iter_mut().enumerate() {
                    c *= decay.powf(j as Real / (cols.max(2) - 1) as Real);
                }
                let (qr, _) = PivotedQr::of_taller(&a).unwrap();
                let s = qr.singular_values().unwrap();
                if qr.full_rank_certified(rtol) {
                    certified += 1;
                    assert!(s.iter().all(|&x| x > rtol * s[0]), "{m}x{n} decay {decay:e}: {s:?}");
                } else if decay == 1.0 {
                    panic!("{m}x{n}: a well-conditioned matrix not certified");
                }
            }
        }
        assert!(certified >= 12, "{certified}");
        let low = sample(6, 3, 1) * sample(3, 9, 2);
        for a in [low.clone(), low.transpose(), Mat::zeros(4, 3)] {
            assert!(!PivotedQr::of_taller(&a).unwrap().0.full_rank_certified(rtol));
        }
    }

    #[test]
    fn gram_singular_values_match_the_svd_or_decline() {
        for (m, n) in [(6, 15), (6, 20), (3, 3), (1, 4), (6, 6)] {
            let a = sample(m, n, (7 * m + n) as u64);
            let want = singular_values_jacobi(&a).unwrap();
            let got = singular_values_from_gram(&gram(&a.transpose())).unwrap();
            for (g, w) in got.iter().zip(&want) {
                // eps kappa^2 relative to each value.
                let kappa = want[0] / w;
                assert!((g - w).abs() <= 1e-15 * kappa * kappa * w * 10.0, "{m}x{n}: {g} vs {w}");
            }
        }
        // Conditioned beyond the limit, or rank-deficient: declined, so the caller uses
        // the QR path.
        let scaled = Mat::from_diagonal(&nalgebra::DVector::from_vec(vec![1.0, 0.5, 2e-5]));
        let a = &scaled * sample(3, 8, 3);
        assert!(
            singular_values_jacobi(&a).unwrap()[0] / singular_values_jacobi(&a).unwrap()[2] > GRAM_SVD_MAX_CONDITION
        );
        assert!(singular_values_from_gram(&gram(&a.transpose())).is_none());
        let low_rank = sample(6, 3, 4) * sample(3, 10, 5);
        assert!(singular_values_from_gram(&gram(&low_rank.transpose())).is_none());
        assert!(singular_values_from_gram(&Mat::from_element(2, 2, f64::NAN)).is_none());
        assert!(singular_values_from_gram(&Mat::zeros(2, 3)).is_none());
        // Pivoting: a Gram matrix whose largest diagonal comes last.
        let a = Mat::from_row_slice(3, 3, &[0.1, 0.0, 0.0, 0.0, 1.0, 0.2, 0.3, 0.0, 5.0]);
        let got = singular_values_from_gram(&gram(&a.transpose())).unwrap();
        let want = singular_values_jacobi(&a).unwrap();
        assert!(got.iter().zip(&want).all(|(g, w)| (g - w).abs() <= 1e-12 * want[0]), "{got:?} vs {want:?}");
    }

    #[test]
    fn singular_values_at_extreme_magnitudes_are_scaled_not_skipped() {
        // Squared comparisons in Jacobi underflowed below ~1e-77 (every rotation
        // skipped: column norms instead of singular values) and overflowed beyond 1e77.
        let a = sample(6, 15, 21);
        let want = singular_values_jacobi(&a).unwrap();
        for scale in [1e-300, 1e-160, 1e-100, 1e-80, 1e80, 1e150, 1e300] {
            let b = &a * scale;
            let got = singular_values_jacobi(&b).unwrap();
            assert!(got.iter().zip(&want).all(|(g, w)| (g / scale - w).abs() <= 1e-13 * w), "{scale:e}: {got:?}");
            if let Some(got) = singular_values_from_gram(&gram(&b.transpose())) {
                assert!(got.iter().zip(&want).all(|(g, w)| (g / scale - w).abs() <= 1e-10 * w), "{scale:e}: {got:?}");
            }
        }
        // Declined where the Gram matrix has underflowed, accepted where it has not.
        assert!(singular_values_from_gram(&gram(&(&a * 1e-100).transpose())).is_none());
        assert!(singular_values_from_gram(&gram(&(&a * 1e100).transpose())).is_some());
    }

    #[test]
    fn round_robin_visits_every_pair_once() {
        for n in 0..9 {
            let mut pairs = round_robin_pairs(n);
            assert_eq!(pairs.len(), n * n.saturating_sub(1) / 2, "n = {n}");
            pairs.sort();
            pairs.dedup();
            assert_eq!(pairs.len(), n * n.saturating_sub(1) / 2, "n = {n}: a pair repeats");
            assert!(pairs.iter().all(|&(p, q)| p < q && q < n));
        }
    }

    #[test]
    fn jacobi_singular_values_match_the_svd() {
        for (m, n) in [(6, 15), (6, 20), (15, 6), (3, 3), (1, 4), (6, 6)] {
            let a = sample(m, n, (m * n) as u64);
            let mut want: Vec<Real> = a.clone().svd(false, false).singular_values.iter().copied().collect();
            want.sort_by(|a, b| b.total_cmp(a));
            let got = singular_values_jacobi(&a).unwrap();
            assert_eq!(got.len(), want.len());
            for (g, w) in got.iter().zip(&want) {
                assert!((g - w).abs() <= 1e-13 * want[0], "{m}x{n}: {g} vs {w}");
            }
        }
        // A rank-deficient matrix: the zero singular value comes out at round-off level.
        let b = sample(6, 3, 4);
        let a = &b * sample(3, 10, 5);
        let s = singular_values_jacobi(&a).unwrap();
        assert!(s[3] <= 1e-14 * s[0] && s[2] > 1e-3 * s[0], "{s:?}");
        // A diagonal matrix needs no rotation: its tiny singular value comes back exactly.
        let d = Mat::from_diagonal(&nalgebra::DVector::from_vec(vec![1.0, 1e-12, 1e-3]));
        let s = singular_values_jacobi(&d).unwrap();
        assert!((s[2] - 1e-12).abs() <= 1e-26, "{s:?}");
        assert!(singular_values_jacobi(&Mat::from_element(2, 2, f64::INFINITY)).is_none());
    }
}
