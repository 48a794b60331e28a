//! Cholesky factorisation and solves: [`Cholesky`] sweeps over transposed, lane-padded
//! right-hand sides, so that every step is a whole-vector update of all of them (AVX2/FMA
//! on x86-64 when the CPU has it; `simd128` in the page), and [`Spd`], the factor that
//! refuses numerically singular matrices.

use super::isa::{isa, Isa};
use super::{all_finite, Mat, Real};

/// A Cholesky factorisation of a symmetric positive definite matrix, refused when it is
/// numerically singular: its reciprocal condition number in the 1-norm, estimated as
/// LAPACK's `dpocon` does (Hager and Higham's estimate of `||A^-1||_1` from a few solves
/// with the factor), or the pivots' `(min L_ii / max L_ii)^2` where that is smaller, is at
/// most `rcond_min`. The pivots alone bound the condition from one side only: a 6 x 6
/// `G G'` with an eigenvalue 1e-17 of its largest (two contacts on one link) has pivots
/// within 1.6e-12 of each other.
pub struct Spd {
    factor: Cholesky,
    rcond: Real,
}

impl Spd {
    /// Factorises `a` (symmetric; its lower triangle is used); `None` when it is not
    /// positive definite to a reciprocal condition above `rcond_min`.
    pub fn new(a: &Mat, rcond_min: Real) -> Option<Spd> {
        let factor = Cholesky::new(a)?;
        let rcond = if factor.size() == 0 { 1.0 } else { pivot_rcond(&factor).min(one_norm_rcond(a, &factor)) };
        if factor.size() > 0 && rcond <= rcond_min {
            return None;
        }
        Some(Spd { factor, rcond })
    }

    /// `a^-1 b`; `None` if the result is not finite or `b` has the wrong number of rows.
    pub fn solve(&self, b: &Mat) -> Option<Mat> {
        self.factor.solve(b).filter(all_finite)
    }

    /// `a^-1 diag(d)`; `None` if the result is not finite or `d` has the wrong length.
    pub fn solve_diagonal(&self, d: &[Real]) -> Option<Mat> {
        self.factor.solve_diagonal(d).filter(all_finite)
    }

    /// Order n of the factorised matrix.
    pub fn size(&self) -> usize {
        self.factor.size()
    }

    /// `L^-1 b` with `a = L L'`, so that `b' a^-1 b = (L^-1 b)' (L^-1 b)`.
    pub fn solve_lower(&self, b: &Mat) -> Option<Mat> {
        self.factor.solve_lower(b).filter(all_finite)
    }

    /// The estimate of the reciprocal condition number the factor was accepted with (1
    /// for an empty matrix, 0 when a solve was not finite).
    pub fn rcond_estimate(&self) -> Real {
        self.rcond
    }
}

/// `(min L_ii / max L_ii)^2`: an upper bound of the reciprocal condition number (the
/// pivots lie between the extreme eigenvalues).
fn pivot_rcond(f: &Cholesky) -> Real {
    let (lo, hi) = f.pivots().fold((Real::INFINITY, 0.0f64), |(lo, hi), x| (lo.min(x.abs()), hi.max(x.abs())));
    if hi > 0.0 {
        (lo / hi).powi(2)
    } else {
        0.0
    }
}

/// `1 / (||a||_1 est(||a^-1||_1))`, the estimate of Hager (1984) with Higham's (1988)
/// safeguards, as LAPACK's `dlacn2`: alternate solves with the sign vector of the last
/// solution and with the unit vector of the largest entry of the next (`a^-1` is
/// symmetric, so `a^-T = a^-1`), at most five, then Higham's alternating vector as a
/// second candidate. The estimate of `||a^-1||_1` is a lower bound, nearly always within
/// a factor 3 of it, so the result is never below the true reciprocal condition. `a` is
/// read as its lower triangle mirrored, as the factor reads it.
fn one_norm_rcond(a: &Mat, f: &Cholesky) -> Real {
    let n = f.size();
    let entry = |i: usize, j: usize| if i >= j { a[(i, j)] } else { a[(j, i)] };
    let a_norm = (0..n).map(|j| (0..n).map(|i| entry(i, j).abs()).sum::<Real>()).fold(0.0, Real::max);
    if a_norm == 0.0 {
        return 0.0;
    }
    let solve = |x: &[Real]| -> Option<Vec<Real>> {
        let mut y = x.to_vec();
        f.solve_vector_in_place(&mut y);
        y.iter().all(|v| v.is_finite()).then_some(y)
    };
    let one_norm = |v: &[Real]| v.iter().map(|x| x.abs()).sum::<Real>();
    let estimate = || -> Option<Real> {
        let mut x = vec![1.0 / n as Real; n];
        let mut est = 0.0;
        let mut last_j = usize::MAX;
        for iteration in 0..5 {
            let y = solve(&x)?;
            let norm = one_norm(&y);
            if iteration > 0 && norm <= est {
                break;
            }
            est = norm;
            let signs: Vec<Real> = y.iter().map(|&v| if v >= 0.0 { 1.0 } else { -1.0 }).collect();
            let z = solve(&signs)?;
            let j = (0..n).fold(0, |b, i| if z[i].abs() > z[b].abs() { i } else { b });
            let zx: Real = z.iter().zip(&x).map(|(a, b)| a * b).sum();
            if iteration > 0 && (z[j].abs() <= zx || j == last_j) {
                break;
            }
            last_j = j;
            x = vec![0.0; n];
            x[j] = 1.0;
        }
        let alternating: Vec<Real> = (0..n)
            .map(|i| {
                let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
                sign * (1.0 + i as Real / (n.max(2) - 1) as Real)
            })
            .collect();
        let higham = 2.0 * one_norm(&solve(&alternating)?) / (3.0 * n as Real);
        Some(est.max(higham))
    };
    match estimate() {
        Some(inv_norm) if inv_norm > 0.0 => 1.0 / (a_norm * inv_norm),
        _ => 0.0,
    }
}

/// A Cholesky factor `L` (lower, `A = L L'`) of a symmetric positive definite matrix.
#[derive(Debug, Clone)]
pub struct Cholesky {
    n: usize,
    /// Column-major n x n; only the lower triangle is meaningful.
    l: Vec<Real>,
}

/// Right-hand sides stored transposed, each row of `b` a column padded to whole
/// [`LANES`] blocks: the triangular sweeps then update all right-hand sides at once with
/// whole-vector `axpy`s instead of one short, dependent loop per column.
struct Transposed {
    n: usize,
    r: usize,
    rp: usize,
    data: Vec<Real>,
}

impl Transposed {
    /// `b` (n x r, n > 0) transposed and padded.
    fn of(b: &Mat) -> Transposed {
        let (n, r) = b.shape();
        let rp = r.div_ceil(LANES).max(1) * LANES;
        let mut data = vec![0.0; rp * n];
        for (j, col) in b.as_slice().chunks_exact(n).enumerate() {
            for (row, &v) in data.chunks_exact_mut(rp).zip(col) {
                row[j] = v;
            }
        }
        Transposed { n, r, rp, data }
    }

    /// `diag(d)` (n x n, n > 0) transposed (itself) and padded.
    fn diagonal(d: &[Real]) -> Transposed {
        let n = d.len();
        let rp = n.div_ceil(LANES).max(1) * LANES;
        let mut data = vec![0.0; rp * n];
        for (k, &v) in d.iter().enumerate() {
            data[k * rp + k] = v;
        }
        Transposed { n, r: n, rp, data }
    }

    fn into_mat(self) -> Mat {
        let mut out = vec![0.0; self.n * self.r];
        for (j, col) in out.chunks_exact_mut(self.n).enumerate() {
            for (v, row) in col.iter_mut().zip(self.data.chunks_exact(self.rp)) {
                *v = row[j];
            }
        }
        Mat::from_vec(self.n, self.r, out)
    }
}

/// Rows per register block of the kernels: two AVX2 vectors, four wasm SIMD ones.
const LANES: usize = 8;

/// `y += s x` over equal lengths that are multiples of [`LANES`], so the loop compiles to
/// whole vectors with no remainder.
#[inline(always)]
fn axpy_lanes(y: &mut [Real], x: &[Real], s: Real, fused: bool) {
    for (yc, xc) in y.chunks_exact_mut(LANES).zip(x.chunks_exact(LANES)) {
        // Fixed-size arrays (the conversions cannot fail on exact chunks).
        let (Ok(yc), Ok(xc)) = (<&mut [Real; LANES]>::try_from(yc), <&[Real; LANES]>::try_from(xc)) else {
            continue;
        };
        // Whole-array values, so the vectoriser sees one load, one multiply-add and one
        // store per lane group.
        let (xv, mut yv) = (*xc, *yc);
        for l in 0..LANES {
            yv[l] = if fused { xv[l].mul_add(s, yv[l]) } else { yv[l] + xv[l] * s };
        }
        *yc = yv;
    }
}

/// `y -= s1 x1 + s2 x2` over equal lengths that are multiples of [`LANES`]: two rows of
/// a sweep per pass over `y`, half the loads and stores of two [`axpy_lanes`].
#[inline(always)]
fn axpy2_lanes(y: &mut [Real], x1: &[Real], s1: Real, x2: &[Real], s2: Real, fused: bool) {
    for ((yc, c1), c2) in y.chunks_exact_mut(LANES).zip(x1.chunks_exact(LANES)).zip(x2.chunks_exact(LANES)) {
        let (Ok(yc), Ok(c1), Ok(c2)) =
            (<&mut [Real; LANES]>::try_from(yc), <&[Real; LANES]>::try_from(c1), <&[Real; LANES]>::try_from(c2))
        else {
            continue;
        };
        let (v1, v2, mut yv) = (*c1, *c2, *yc);
        for l in 0..LANES {
            yv[l] = if fused { v2[l].mul_add(-s2, v1[l].mul_add(-s1, yv[l])) } else { yv[l] - v1[l] * s1 - v2[l] * s2 };
        }
        *yc = yv;
    }
}

/// `y -= sum_r s[r] x[r]` over equal lengths that are multiples of [`LANES`].
#[inline(always)]
fn axpy4_lanes(y: &mut [Real], x: [&[Real]; 4], s: [Real; 4], fused: bool) {
    for (c, yc) in y.chunks_exact_mut(LANES).enumerate() {
        let Ok(yc) = <&mut [Real; LANES]>::try_from(yc) else {
            continue;
        };
        let mut yv = *yc;
        for (xr, &sr) in x.iter().zip(&s) {
            let Some(Ok(xv)) = xr.get(c * LANES..c * LANES + LANES).map(<[Real; LANES]>::try_from) else {
                continue;
            };
            for l in 0..LANES {
                yv[l] = if fused { xv[l].mul_add(-sr, yv[l]) } else { yv[l] - xv[l] * sr };
            }
        }
        *yc = yv;
    }
}

fn scale_lanes(x: &mut [Real], s: Real) {
    for v in x.iter_mut() {
        *v *= s;
    }
}

/// The forward (`L y = b`) and, when `back`, backward (`L' x = y`) sweeps over `t`, two
/// rows at a time forward and four backward (the block is solved among itself first,
/// then updates every remaining row in one pass; four forward did not pay: the lower
/// right-hand sides' prefixes grow row by row). With `lower_rhs` the right-hand sides are known to be
/// lower triangular (column j zero above row j), so the forward sweep only touches the
/// nonzero prefix of each row.
#[inline(always)]
fn sweeps_body(n: usize, l: &[Real], t: &mut Transposed, back: bool, lower_rhs: bool, fused: bool) {
    let rp = t.rp;
    let prefix = |k: usize| if lower_rhs { (k + 1).div_ceil(LANES) * LANES } else { rp }.min(rp);
    let mut k = 0;
    while k < n {
        let pair = k + 1 < n;
        let rows = if pair { 2 } else { 1 };
        let (head, tail) = t.data.split_at_mut((k + rows) * rp);
        let (xa, xb) = head[k * rp..].split_at_mut(rp);
        let (la, lb) = (prefix(k), prefix(k + 1));
        scale_lanes(&mut xa[..la], 1.0 / l[k * n + k]);
        if pair {
            let f = l[k * n + k + 1];
            if f != 0.0 {
                axpy_lanes(&mut xb[..la], &xa[..la], -f, fused);
            }
            scale_lanes(&mut xb[..lb], 1.0 / l[(k + 1) * n + k + 1]);
            for (i, xi) in (k + 2..n).zip(tail.chunks_exact_mut(rp)) {
                let (fa, fb) = (l[k * n + i], l[(k + 1) * n + i]);
                if fa != 0.0 || fb != 0.0 {
                    axpy2_lanes(&mut xi[..lb], &xa[..lb], fa, &xb[..lb], fb, fused);
                }
            }
        }
        k += rows;
    }
    if !back {
        return;
    }
    let mut k = n;
    // Four rows at a time while there are: the four are solved among themselves, then
    // update every row above in one pass (a quarter of the loads and stores of one row
    // at a time).
    while k >= 4 {
        let a = k - 4;
        let (head, tail) = t.data.split_at_mut(a * rp);
        let (x01, x23) = tail[..4 * rp].split_at_mut(2 * rp);
        let (x0, x1) = x01.split_at_mut(rp);
        let (x2, x3) = x23.split_at_mut(rp);
        let ll = |r: usize, c: usize| l[(a + c) * n + a + r]; // L[a + r, a + c]
        scale_lanes(x3, 1.0 / ll(3, 3));
        axpy_lanes(x2, x3, -ll(3, 2), fused);
        scale_lanes(x2, 1.0 / ll(2, 2));
        axpy2_lanes(x1, x3, ll(3, 1), x2, ll(2, 1), fused);
        scale_lanes(x1, 1.0 / ll(1, 1));
        axpy2_lanes(x0, x3, ll(3, 0), x2, ll(2, 0), fused);
        axpy_lanes(x0, x1, -ll(1, 0), fused);
        scale_lanes(x0, 1.0 / ll(0, 0));
        for (i, xi) in head.chunks_exact_mut(rp).enumerate() {
            let f = [l[i * n + a], l[i * n + a + 1], l[i * n + a + 2], l[i * n + a + 3]];
            if f != [0.0; 4] {
                axpy4_lanes(xi, [&*x0, &*x1, &*x2, &*x3], f, fused);
            }
        }
        k = a;
    }
    while k > 0 {
        let pair = k >= 2;
        let a = if pair { k - 2 } else { k - 1 };
        let (head, tail) = t.data.split_at_mut(a * rp);
        if pair {
            // Rows a < b = a + 1: b first, then a, then both into every row above.
            let b = a + 1;
            let (xa, xb) = tail[..2 * rp].split_at_mut(rp);
            scale_lanes(xb, 1.0 / l[b * n + b]);
            let f = l[a * n + b];
            if f != 0.0 {
                axpy_lanes(xa, xb, -f, fused);
            }
            scale_lanes(xa, 1.0 / l[a * n + a]);
            for (i, xi) in head.chunks_exact_mut(rp).enumerate() {
                let (fa, fb) = (l[i * n + a], l[i * n + b]);
                if fa != 0.0 || fb != 0.0 {
                    axpy2_lanes(xi, xa, fa, xb, fb, fused);
                }
            }
        } else {
            scale_lanes(&mut tail[..rp], 1.0 / l[a * n + a]);
        }
        k = a;
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn sweeps_avx2(n: usize, l: &[Real], t: &mut Transposed, back: bool, lower_rhs: bool) {
    sweeps_body(n, l, t, back, lower_rhs, true)
}

impl Cholesky {
    /// Factorises the square `a` (its lower triangle is read). `None` when `a` is not
    /// square, has a non-finite entry, or is not positive definite.
    pub fn new(a: &Mat) -> Option<Cholesky> {
        let n = a.nrows();
        if a.ncols() != n || !all_finite(a) {
            return None;
        }
        // nalgebra's factorisation, or on x86-64 with AVX2 the same arithmetic with each
        // column's rows in vectors (`cholesky_avx2`: the same factor to the last bit).
        let l: Vec<Real> = match isa() {
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2Fma => {
                let mut l = a.as_slice().to_vec();
                // SAFETY: the CPU was checked to support AVX2; `l` is n x n.
                if !unsafe { super::cholesky_avx2::factor_in_place(n, &mut l) } {
                    return None;
                }
                l
            }
            _ => a.clone().cholesky()?.unpack_dirty().data.into(),
        };
        if (0..n).any(|i| !(l[i * n + i] > 0.0 && l[i * n + i].is_finite())) {
            return None;
        }
        Some(Cholesky { n, l })
    }

    /// Order n of the factorised matrix.
    pub fn size(&self) -> usize {
        self.n
    }

    /// The diagonal of `L` (the pivots' square roots).
    pub fn pivots(&self) -> impl Iterator<Item = Real> + '_ {
        (0..self.n).map(move |i| self.l[i * self.n + i])
    }

    fn sweeps(&self, b: &Mat, back: bool, lower_rhs: bool) -> Option<Mat> {
        if b.nrows() != self.n {
            return None;
        }
        if self.n == 0 || b.ncols() == 0 {
            return Some(b.clone());
        }
        self.sweeps_transposed(Transposed::of(b), back, lower_rhs)
    }

    fn sweeps_transposed(&self, mut t: Transposed, back: bool, lower_rhs: bool) -> Option<Mat> {
        match isa() {
            // SAFETY: the CPU was checked to support AVX2 and FMA.
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2Fma => unsafe { sweeps_avx2(self.n, &self.l, &mut t, back, lower_rhs) },
            Isa::Portable => sweeps_body(self.n, &self.l, &mut t, back, lower_rhs, false),
        }
        Some(t.into_mat())
    }

    /// `A^-1 b` (`b` n x r). `None` when `b` has the wrong number of rows.
    pub fn solve(&self, b: &Mat) -> Option<Mat> {
        self.sweeps(b, true, false)
    }

    /// `A^-1 diag(d)`; the forward sweep skips the zeros above the diagonal.
    pub fn solve_diagonal(&self, d: &[Real]) -> Option<Mat> {
        if d.len() != self.n {
            return None;
        }
        if self.n == 0 {
            return Some(Mat::zeros(0, 0));
        }
        self.sweeps_transposed(Transposed::diagonal(d), true, true)
    }

    /// `A^-1 x` in place for one vector of length n, by the plain sweeps (the condition
    /// estimate's few solves need none of the right-hand sides' packing).
    fn solve_vector_in_place(&self, x: &mut [Real]) {
        let (n, l) = (self.n, &self.l);
        debug_assert_eq!(x.len(), n);
        for j in 0..n {
            x[j] /= l[j * n + j];
            let xj = x[j];
            for i in j + 1..n {
                x[i] -= l[j * n + i] * xj;
            }
        }
        for j in (0..n).rev() {
            let s = (j + 1..n).fold(x[j], |s, i| s - l[j * n + i] * x[i]);
            x[j] = s / l[j * n + j];
        }
    }

    /// `L^-1 b` (`b` n x r): with it `b' A^-1 b = (L^-1 b)' (L^-1 b)`, symmetric by
    /// construction.
    pub fn solve_lower(&self, b: &Mat) -> Option<Mat> {
        self.sweeps(b, false, false)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::gram;
    use crate::math::testing::{close, sample};

    #[test]
    fn a_singular_matrix_whose_pivots_hide_it_is_refused() {
        // a = L L' with L unit lower triangular, -10 below the diagonal: every pivot is 1,
        // yet L^-1 grows like 11^n, so a (12 x 12) has a condition number near 1e26.
        let n = 12;
        let l = Mat::from_fn(n, n, |i, j| match i.cmp(&j) {
            std::cmp::Ordering::Equal => 1.0,
            std::cmp::Ordering::Greater => -10.0,
            std::cmp::Ordering::Less => 0.0,
        });
        let a = &l * l.transpose();
        let f = Cholesky::new(&a).expect("positive pivots");
        assert!(pivot_rcond(&f) > 0.5, "the pivots alone would accept it: {}", pivot_rcond(&f));
        let r = one_norm_rcond(&a, &f);
        assert!(r < 1e-20, "1-norm estimate {r}");
        assert!(Spd::new(&a, 1e-13).is_none());
        // A well-conditioned matrix: the estimate of ||a^-1||_1 is a lower bound, so the
        // reciprocal condition is at least the exact one, and close to it.
        let q =
            Mat::from_fn(6, 6, |i, j| ((i * 7 + j * 3) % 5) as Real - 2.0 + if i == j { 3.0 } else { 0.0 }).qr().q();
        let d = crate::math::Vector::from_column_slice(&[4.0, 3.0, 2.0, 1.0, 0.5, 0.25]);
        let good = &q * Mat::from_diagonal(&d) * q.transpose();
        let good = (&good + good.transpose()) * 0.5;
        let f = Spd::new(&good, 1e-13).expect("well-conditioned");
        let exact = 1.0 / (one_norm(&good) * one_norm(&good.clone().try_inverse().unwrap()));
        let est = f.rcond_estimate();
        assert!(est >= exact * (1.0 - 1e-9) && est <= 3.0 * exact, "{est} vs {exact}");
    }

    #[test]
    fn the_vector_solve_is_the_matrix_solve() {
        for n in [1, 2, 5, 13] {
            let a = gram(&sample(n + 3, n, 7 + n as u64)) + Mat::identity(n, n);
            let f = Cholesky::new(&a).unwrap();
            let b = sample(n, 1, 3);
            let mut x = b.as_slice().to_vec();
            f.solve_vector_in_place(&mut x);
            let y = f.solve(&b).unwrap();
            assert!(close(&Mat::from_column_slice(n, 1, &x), &y, 1e-12), "n = {n}");
        }
    }

    fn one_norm(a: &Mat) -> Real {
        (0..a.ncols()).map(|j| a.column(j).iter().map(|x| x.abs()).sum::<Real>()).fold(0.0, Real::max)
    }

    #[test]
    fn portable_sweeps_match_the_dispatched_ones() {
        // The CPU running the tests takes the AVX2/FMA sweeps; the page (and older x86)
        // the portable ones: both block sizes' remainders, every right-hand-side kind.
        for n in [1usize, 2, 3, 5, 6, 7, 15, 20] {
            let w = sample(n + 3, n, 3 * n as u64);
            let f = Cholesky::new(&(w.transpose() * &w + Mat::identity(n, n) * 0.1)).unwrap();
            let b = sample(n, 11, 4);
            let d: Vec<Real> = (0..n).map(|i| 2.0 + i as Real).collect();
            for (back, lower, rhs) in [
                (true, false, Transposed::of(&b)),
                (false, false, Transposed::of(&b)),
                (true, true, Transposed::diagonal(&d)),
            ] {
                let mut portable = Transposed { data: rhs.data.clone(), ..rhs };
                sweeps_body(n, &f.l, &mut portable, back, lower, false);
                let want = match (back, lower) {
                    (true, false) => f.solve(&b),
                    (false, _) => f.solve_lower(&b),
                    (true, true) => f.solve_diagonal(&d),
                };
                assert!(close(&portable.into_mat(), &want.unwrap(), 1e-13), "n = {n}, back {back}, lower {lower}");
            }
        }
    }

    #[test]
    fn cholesky_solves_and_rejects() {
        for n in [1usize, 2, 6, 15, 20] {
            let w = sample(n + 3, n, n as u64);
            let a = w.transpose() * &w + Mat::identity(n, n) * 0.1;
            let f = Cholesky::new(&a).unwrap();
            let b = sample(n, 7, 9);
            let x = f.solve(&b).unwrap();
            assert!(close(&(&a * &x), &b, 1e-12), "n = {n}");
            let d: Vec<Real> = (0..n).map(|i| 1.0 + i as Real).collect();
            let xd = f.solve_diagonal(&d).unwrap();
            assert!(close(&(&a * &xd), &Mat::from_diagonal(&nalgebra::DVector::from_vec(d)), 1e-12));
            // (L^-1 b)'(L^-1 b) = b' A^-1 b.
            let y = f.solve_lower(&b).unwrap();
            assert!(close(&gram(&y), &(b.transpose() * &x), 1e-12));
            let l = Mat::from_fn(n, n, |i, j| if i >= j { f.l[j * n + i] } else { 0.0 });
            assert!(close(&(&l * l.transpose()), &a, 1e-13));
        }
        let indefinite = Mat::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]);
        assert!(Cholesky::new(&indefinite).is_none());
        assert!(Cholesky::new(&Mat::from_element(2, 2, f64::NAN)).is_none());
        assert!(Cholesky::new(&Mat::zeros(2, 3)).is_none());
    }
}
