//! Kernels for the analysis hot path, for matrices of a few to a few tens of rows, where
//! the cost of an analysis is allocation, short loops and structure a general routine
//! cannot see, more than arithmetic:
//! - [`matmul`]: dense products, register-blocked with AVX-512 for up to 24 rows when
//!   the CPU has it (detected at run time), nalgebra's GEMM elsewhere (wasm, older x86);
//! - [`SparseColumns`]: products with the hand Jacobian through its nonzeros (a contact
//!   moves only the joints of its own finger, up to its own link), and
//!   [`PreparedFactor`], which picks between that and dense [`matmul`] per CPU;
//! - [`Cholesky`] solves on transposed, lane-padded right-hand sides, so that every step
//!   is a whole-vector update of all of them (AVX2/FMA on x86-64 when the CPU has it,
//!   detected at run time so that one binary runs everywhere; `simd128` in the page);
//! - [`gram`] (`W' W`, exactly symmetric), [`singular_values_from_gram`] (pivoted
//!   Cholesky of `A A'`, then one-sided Jacobi; declines beyond condition 1e4) and
//!   [`singular_values_jacobi`] (QR with column pivoting, then one-sided Jacobi).
//!
//! The results agree with the textbook formulas to round-off; the `tests` below check each
//! against nalgebra. Shapes are `rows x cols`; every matrix is column-major (nalgebra's
//! layout).

use super::{Mat, Real};

/// Which implementation of the inner loops this CPU gets (checked once).
#[derive(Clone, Copy, PartialEq, Eq)]
enum Isa {
    Portable,
    #[cfg(target_arch = "x86_64")]
    Avx2Fma,
}

fn isa() -> Isa {
    #[cfg(target_arch = "x86_64")]
    {
        use std::sync::OnceLock;
        static ISA: OnceLock<Isa> = OnceLock::new();
        *ISA.get_or_init(|| {
            if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
                Isa::Avx2Fma
            } else {
                Isa::Portable
            }
        })
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        Isa::Portable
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

/// `a * b` (`a` m x k, `b` k x n; panics on mismatched shapes, as nalgebra's product).
/// On x86-64 CPUs with AVX-512 and up to 24 rows, a register-blocked kernel: the result's
/// columns four at a time, all its rows in up to three 8-wide accumulators each, so
/// every entry of `a` is loaded once per four columns and nothing is packed (nalgebra's
/// GEMM packs both factors, which at these sizes costs as much as the arithmetic).
/// Elsewhere nalgebra's product. The sums run over `k` in order, as nalgebra's.
pub fn matmul(a: &Mat, b: &Mat) -> Mat {
    let (m, k, n) = (a.nrows(), a.ncols(), b.ncols());
    assert_eq!(k, b.nrows(), "matmul: {}x{} times {}x{}", m, k, b.nrows(), n);
    #[cfg(target_arch = "x86_64")]
    if (1..=24).contains(&m) && k > 0 && n > 0 && has_avx512() {
        let mut c = Mat::zeros(m, n);
        let (sa, sb, sc) = (a.as_slice(), b.as_slice(), c.as_mut_slice());
        // SAFETY: AVX-512F was detected; the slices are exactly m x k, k x n and m x n.
        unsafe {
            match m.div_ceil(8) {
                1 => avx512::matmul::<1>(m, k, n, sa, sb, sc),
                2 => avx512::matmul::<2>(m, k, n, sa, sb, sc),
                _ => avx512::matmul::<3>(m, k, n, sa, sb, sc),
            }
        }
        return c;
    }
    a * b
}

/// Rows up to which [`matmul`] runs its register-blocked kernel on this CPU (0 where it
/// falls back to nalgebra).
pub fn blocked_matmul_rows() -> usize {
    #[cfg(target_arch = "x86_64")]
    if has_avx512() {
        return 24;
    }
    0
}

/// A matrix (a hand Jacobian) prepared to be a factor of many products, by whichever
/// kernel is faster on this CPU: with the register-blocked [`matmul`] (AVX-512) the dense
/// products beat skipping the structural zeros (J S of the benchmark grasp: 0.19 against
/// 0.50 us), elsewhere (wasm, older x86) [`SparseColumns`] does.
#[derive(Debug, Clone)]
pub enum PreparedFactor<'a> {
    /// The matrix (borrowed) and its transpose.
    Dense {
        a: &'a Mat,
        at: Mat,
    },
    Sparse(SparseColumns),
}

impl<'a> PreparedFactor<'a> {
    pub fn of(a: &'a Mat) -> PreparedFactor<'a> {
        let limit = blocked_matmul_rows();
        if a.nrows() <= limit && a.ncols() <= limit {
            PreparedFactor::Dense { a, at: a.transpose() }
        } else {
            PreparedFactor::Sparse(SparseColumns::of(a))
        }
    }

    fn shape(&self) -> (usize, usize) {
        match self {
            PreparedFactor::Dense { a, .. } => a.shape(),
            PreparedFactor::Sparse(s) => s.shape(),
        }
    }

    /// `b * self` (`b` m x nrows); `None` on mismatched shapes.
    pub fn left_mul(&self, b: &Mat) -> Option<Mat> {
        match self {
            PreparedFactor::Dense { a, .. } => (b.ncols() == a.nrows()).then(|| matmul(b, a)),
            PreparedFactor::Sparse(s) => s.left_mul(b),
        }
    }

    /// `self' * b` (`b` nrows x n); `None` on mismatched shapes.
    pub fn transpose_mul(&self, b: &Mat) -> Option<Mat> {
        match self {
            PreparedFactor::Dense { at, .. } => (b.nrows() == at.ncols()).then(|| matmul(at, b)),
            PreparedFactor::Sparse(s) => s.transpose_mul(b),
        }
    }

    /// `self * b` (`b` ncols x n); `None` on mismatched shapes.
    pub fn mul(&self, b: &Mat) -> Option<Mat> {
        match self {
            PreparedFactor::Dense { a, .. } => (b.nrows() == a.ncols()).then(|| matmul(a, b)),
            PreparedFactor::Sparse(s) => s.mul(b),
        }
    }

    /// `self diag(d) self'` (nrows x nrows); `None` when `d`'s length is not ncols.
    pub fn scaled_gram(&self, d: &[Real]) -> Option<Mat> {
        if d.len() != self.shape().1 {
            return None;
        }
        match self {
            PreparedFactor::Dense { a, at } => {
                Some(matmul(&super::scale_cols(a, &nalgebra::DVector::from_column_slice(d)), at))
            }
            PreparedFactor::Sparse(s) => s.scaled_gram(d),
        }
    }
}

#[cfg(target_arch = "x86_64")]
fn has_avx512() -> bool {
    use std::sync::OnceLock;
    static AVX512: OnceLock<bool> = OnceLock::new();
    *AVX512.get_or_init(|| std::arch::is_x86_feature_detected!("avx512f"))
}

#[cfg(target_arch = "x86_64")]
mod avx512 {
    use std::arch::x86_64::*;

    /// `c = a b` with `a` m x k (`RB` = ceil(m / 8) row blocks), `b` k x n, `c` m x n,
    /// column-major and exactly sized.
    #[target_feature(enable = "avx512f")]
    pub(super) unsafe fn matmul<const RB: usize>(m: usize, k: usize, n: usize, a: &[f64], b: &[f64], c: &mut [f64]) {
        debug_assert!(a.len() == m * k && b.len() == k * n && c.len() == m * n && m.div_ceil(8) == RB);
        // The last row block is masked to the rows that exist (masked loads and stores
        // do not touch the lanes beyond them).
        let masks: [__mmask8; RB] =
            std::array::from_fn(|r| if m >= 8 * (r + 1) { 0xff } else { ((1u16 << (m - 8 * r)) - 1) as __mmask8 });
        let mut j = 0;
        while j < n {
            match n - j {
                1 => block::<RB, 1>(m, k, j, &masks, a, b, c),
                2 => block::<RB, 2>(m, k, j, &masks, a, b, c),
                3 => block::<RB, 3>(m, k, j, &masks, a, b, c),
                _ => block::<RB, 4>(m, k, j, &masks, a, b, c),
            }
            j += (n - j).min(4);
        }
    }

    /// Columns `j..j + COLS` of `c`.
    #[inline(always)]
    unsafe fn block<const RB: usize, const COLS: usize>(
        m: usize,
        k: usize,
        j: usize,
        masks: &[__mmask8; RB],
        a: &[f64],
        b: &[f64],
        c: &mut [f64],
    ) {
        let mut acc = [[_mm512_setzero_pd(); RB]; COLS];
        let (pa, pb) = (a.as_ptr(), b.as_ptr());
        for p in 0..k {
            let av: [__m512d; RB] = std::array::from_fn(|r| _mm512_maskz_loadu_pd(masks[r], pa.add(p * m + 8 * r)));
            for (cc, acc_c) in acc.iter_mut().enumerate() {
                let bv = _mm512_set1_pd(*pb.add((j + cc) * k + p));
                for (acc_cr, &a_r) in acc_c.iter_mut().zip(&av) {
                    *acc_cr = _mm512_fmadd_pd(a_r, bv, *acc_cr);
                }
            }
        }
        let pc = c.as_mut_ptr();
        for (cc, acc_c) in acc.iter().enumerate() {
            for (r, (&acc_cr, &mask)) in acc_c.iter().zip(masks).enumerate() {
                _mm512_mask_storeu_pd(pc.add((j + cc) * m + 8 * r), mask, acc_cr);
            }
        }
    }
}

/// A matrix stored by its nonzero entries, column by column (compressed sparse columns).
/// Hand Jacobians are mostly structural zeros: a contact only moves the joints of its
/// own finger, up to its own link, so `J` of the paradigmatic hand with five fingertip
/// contacts has 60 nonzeros out of 300.
#[derive(Debug, Clone)]
pub struct SparseColumns {
    nrows: usize,
    ncols: usize,
    /// `starts[c]..starts[c + 1]` index the entries of column `c`.
    starts: Vec<usize>,
    rows: Vec<usize>,
    values: Vec<Real>,
}

impl SparseColumns {
    /// The exactly nonzero entries of `a`.
    pub fn of(a: &Mat) -> SparseColumns {
        let (nrows, ncols) = a.shape();
        let mut starts = Vec::with_capacity(ncols + 1);
        let nonzeros = a.as_slice().iter().map(|&x| (x != 0.0) as usize).sum();
        let (mut rows, mut values) = (Vec::with_capacity(nonzeros), Vec::with_capacity(nonzeros));
        starts.push(0);
        if nrows > 0 {
            for col in a.as_slice().chunks_exact(nrows) {
                for (r, &v) in col.iter().enumerate() {
                    if v != 0.0 {
                        rows.push(r);
                        values.push(v);
                    }
                }
                starts.push(rows.len());
            }
        }
        starts.resize(ncols + 1, 0);
        SparseColumns { nrows, ncols, starts, rows, values }
    }

    /// Rows x columns.
    pub fn shape(&self) -> (usize, usize) {
        (self.nrows, self.ncols)
    }

    /// Number of stored (nonzero) entries.
    pub fn nonzeros(&self) -> usize {
        self.values.len()
    }

    fn column(&self, c: usize) -> impl Iterator<Item = (usize, Real)> + '_ {
        let range = self.starts[c]..self.starts[c + 1];
        self.rows[range.clone()].iter().copied().zip(self.values[range].iter().copied())
    }

    /// `a * self` (`a` m x nrows): one `axpy` of a column of `a` per stored entry.
    pub fn left_mul(&self, a: &Mat) -> Option<Mat> {
        let m = a.nrows();
        if a.ncols() != self.nrows {
            return None;
        }
        let mut out = Mat::zeros(m, self.ncols);
        if m == 0 {
            return Some(out);
        }
        let acols = a.as_slice();
        for (c, oc) in out.as_mut_slice().chunks_exact_mut(m).enumerate() {
            for (r, v) in self.column(c) {
                for (o, &x) in oc.iter_mut().zip(&acols[r * m..r * m + m]) {
                    *o += x * v;
                }
            }
        }
        Some(out)
    }

    /// `self' * a` (`a` nrows x n), as `(a' self)'`: whole-column `axpy`s vectorise,
    /// sparse dot products do not.
    pub fn transpose_mul(&self, a: &Mat) -> Option<Mat> {
        Some(self.left_mul(&a.transpose())?.transpose())
    }

    /// `self * a` (`a` ncols x n), as `(a' self')'`: each stored entry `(r, c, v)` adds
    /// `v` times row `c` of `a` to row `r` of the result, a whole-vector `axpy` in the
    /// transposed layout (a scatter into each column would be three entries long).
    pub fn mul(&self, a: &Mat) -> Option<Mat> {
        if a.nrows() != self.ncols {
            return None;
        }
        let (n, m) = (a.ncols(), self.nrows);
        if n == 0 || m == 0 {
            return Some(Mat::zeros(m, n));
        }
        let at = a.transpose();
        let mut out_t = Mat::zeros(n, m);
        let (src, dst) = (at.as_slice(), out_t.as_mut_slice());
        for (c, row_of_a) in src.chunks_exact(n).enumerate() {
            for (r, v) in self.column(c) {
                for (o, &x) in dst[r * n..r * n + n].iter_mut().zip(row_of_a) {
                    *o += v * x;
                }
            }
        }
        Some(out_t.transpose())
    }

    /// `self diag(d) self'` (nrows x nrows, symmetric): a sum of sparse outer products.
    pub fn scaled_gram(&self, d: &[Real]) -> Option<Mat> {
        if d.len() != self.ncols {
            return None;
        }
        let m = self.nrows;
        let mut out = Mat::zeros(m, m);
        for (c, &dc) in d.iter().enumerate() {
            for (r1, v1) in self.column(c) {
                let s = dc * v1;
                for (r2, v2) in self.column(c) {
                    out[(r2, r1)] += s * v2;
                }
            }
        }
        Some(out)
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
        if a.ncols() != n || !super::all_finite(a) {
            return None;
        }
        // nalgebra's factorisation is already fast at these sizes (a hand-written AVX-512
        // one was not faster: the pivots' square roots and divisions are the critical
        // path); keep its factor.
        let l: Vec<Real> = a.clone().cholesky()?.unpack_dirty().data.into();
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

    /// `L^-1 b` (`b` n x r): with it `b' A^-1 b = (L^-1 b)' (L^-1 b)`, symmetric by
    /// construction.
    pub fn solve_lower(&self, b: &Mat) -> Option<Mat> {
        self.sweeps(b, false, false)
    }
}

/// `w' w` (`w` k x n), exactly symmetric: the upper triangle is computed and mirrored,
/// or, where [`matmul`] is register-blocked, `matmul(w', w)`, whose entries `(i, j)` and
/// `(j, i)` are the same products (`w_pi w_pj`, commuted exactly) summed in the same order.
pub fn gram(w: &Mat) -> Mat {
    let (k, n) = w.shape();
    if n <= blocked_matmul_rows() && k > 0 && n > 0 {
        return matmul(&w.transpose(), w);
    }
    let mut out = Mat::zeros(n, n);
    let cols: Vec<&[Real]> = w.as_slice().chunks_exact(k.max(1)).take(n).collect();
    for j in 0..n {
        for i in 0..=j {
            let s: Real = if k == 0 { 0.0 } else { cols[i].iter().zip(cols[j]).map(|(a, b)| a * b).sum() };
            out[(i, j)] = s;
            out[(j, i)] = s;
        }
    }
    out
}

/// `a a'` (`a` n x k), exactly symmetric: [`gram`] of `a'`, without transposing twice
/// where [`matmul`] is register-blocked.
pub fn gram_of_rows(a: &Mat) -> Mat {
    let (n, k) = a.shape();
    if n <= blocked_matmul_rows() && k > 0 && n > 0 {
        return matmul(a, &a.transpose());
    }
    gram(&a.transpose())
}

/// Singular values of `a` (descending) by Householder QR of the taller orientation
/// followed by one-sided (Hestenes) Jacobi on the small triangular factor. Jacobi
/// computes small singular values to high relative accuracy, so rank decisions against
/// `sigma_min / sigma_max` stay as reliable as with a full SVD. `None` when an entry is
/// not finite or Jacobi has not converged in 60 sweeps (the caller then falls back to
/// the SVD).
pub fn singular_values_jacobi(a: &Mat) -> Option<Vec<Real>> {
    if !super::all_finite(a) {
        return None;
    }
    // Work on the orientation with at least as many rows as columns.
    let t;
    let tall = if a.nrows() >= a.ncols() {
        a
    } else {
        t = a.transpose();
        &t
    };
    let (m, n) = tall.shape();
    if n == 0 {
        return Some(vec![]);
    }
    // Householder QR with column pivoting: R (n x n, upper) has the singular values of
    // `tall`, and its rows come out ordered by size, which makes Jacobi on R' converge in
    // two or three sweeps instead of six or seven (Drmac and Veselic's preconditioning).
    let mut q = tall.as_slice().to_vec();
    // Brought to a safe range first: the squared norms below underflow for entries
    // below ~1e-154 (a skipped reflection, a wrong R).
    let e = normalize_pow2(&mut q);
    for j in 0..n {
        let tail_norm = |c: &[Real]| c[j..m].iter().map(|x| x * x).sum::<Real>();
        let (mut best, mut best_norm) = (j, -1.0);
        for (p, c) in q.chunks_exact(m).enumerate().skip(j) {
            let v = tail_norm(c);
            if v > best_norm {
                (best, best_norm) = (p, v);
            }
        }
        if best != j {
            let (lo, hi) = q.split_at_mut(best * m);
            lo[j * m..j * m + m].swap_with_slice(&mut hi[..m]);
        }
        let (left, right) = q.split_at_mut((j + 1) * m);
        let col = &mut left[j * m + j..j * m + m];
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
        col[0] = alpha;
    }
    // Columns of R' (lower triangular): column j is row j of R.
    let mut r = vec![0.0; n * n];
    for j in 0..n {
        for i in j..n {
            r[j * n + i] = q[i * m + j];
        }
    }
    let mut s = jacobi_singular_values(&mut r, n)?;
    unscale_pow2(&mut s, e);
    Some(s)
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
    // One-sided Jacobi: rotate pairs of columns until all are mutually orthogonal. The
    // squared column norms are refreshed each sweep and updated through each rotation
    // (`a' = a - t g`, `b' = b + t g`), so a pair costs one dot product, not three.
    // The comparisons below square the squared norms, so the matrix is first brought
    // to a range where that neither underflows (singular values below ~1e-77: every
    // rotation skipped, the column norms returned) nor overflows (beyond ~1e77).
    let e = normalize_pow2(r);
    const MAX_SWEEPS: usize = 60;
    let tol = (n as Real).sqrt() * Real::EPSILON;
    let mut converged = false;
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
        for (v, c) in norms.iter_mut().zip(r.chunks_exact(n)) {
            *v = c.iter().map(|x| x * x).sum::<Real>();
        }
        let mut rotated = false;
        for &(p, qi) in pairs {
            {
                let (head, tail) = r.split_at_mut(qi * n);
                let cp = &mut head[p * n..p * n + n];
                let cq = &mut tail[..n];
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
                norms[p] = alpha - tan * gamma;
                norms[qi] = beta + tan * gamma;
            }
        }
        if !rotated {
            converged = true;
            break;
        }
    }
    if !converged {
        return None;
    }
    let mut s: Vec<Real> = r.chunks_exact(n).map(|c| c.iter().map(|x| x * x).sum::<Real>().sqrt()).collect();
    s.sort_by(|a, b| b.total_cmp(a));
    unscale_pow2(&mut s, e);
    Some(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(m: usize, n: usize, seed: u64) -> Mat {
        let mut state = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        Mat::from_fn(m, n, |_, _| {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            let u = (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            // Some exact zeros, as in a hand Jacobian.
            if u.abs() < 0.1 {
                0.0
            } else {
                u
            }
        })
    }

    fn close(a: &Mat, b: &Mat, tol: Real) -> bool {
        a.shape() == b.shape() && (a - b).amax() <= tol * (1.0 + b.amax())
    }

    #[test]
    fn matmul_matches_nalgebra() {
        // Every row-block count and column remainder of the blocked kernel, the fallback
        // beyond 24 rows, and empty factors.
        for (m, k, n) in [(1, 1, 1), (6, 15, 6), (7, 3, 5), (8, 8, 8), (9, 20, 15), (15, 20, 15), (20, 20, 15)]
            .into_iter()
            .chain([(24, 5, 7), (25, 4, 3), (3, 0, 4), (0, 3, 2), (4, 2, 0)])
        {
            let a = sample(m, k, 11);
            let b = sample(k, n, 12);
            assert!(close(&matmul(&a, &b), &(&a * &b), 1e-14), "{m}x{k} * {k}x{n}");
        }
        assert!(blocked_matmul_rows() == 0 || blocked_matmul_rows() == 24);
        for (k, n) in [(15, 6), (20, 6), (3, 9), (30, 24), (2, 25)] {
            let w = sample(k, n, 13);
            let g = gram(&w);
            assert_eq!(g, g.transpose(), "{k}x{n}: W'W is not exactly symmetric");
            assert!(close(&g, &(w.transpose() * &w), 1e-14));
            let r = gram_of_rows(&w.transpose());
            assert_eq!(r, r.transpose(), "{k}x{n}: W'W by rows is not exactly symmetric");
            assert!(close(&r, &g, 1e-14));
        }
    }

    #[test]
    fn prepared_factor_products_match_dense() {
        for (m, k) in [(15, 20), (3, 4), (30, 40)] {
            let j = sample(m, k, 5);
            let f = PreparedFactor::of(&j);
            // Large factors go through their nonzeros on every CPU.
            assert_eq!(matches!(f, PreparedFactor::Sparse(_)), m > blocked_matmul_rows() || k > blocked_matmul_rows());
            for f in [f, PreparedFactor::Sparse(SparseColumns::of(&j))] {
                let (a, b, c) = (sample(6, m, 6), sample(m, 7, 7), sample(k, 5, 8));
                assert!(close(&f.left_mul(&a).unwrap(), &(&a * &j), 1e-14));
                assert!(close(&f.transpose_mul(&b).unwrap(), &(j.transpose() * &b), 1e-14));
                assert!(close(&f.mul(&c).unwrap(), &(&j * &c), 1e-14));
                let d: Vec<Real> = (0..k).map(|i| 1.0 + i as Real).collect();
                let want = &j * Mat::from_diagonal(&nalgebra::DVector::from_vec(d.clone())) * j.transpose();
                assert!(close(&f.scaled_gram(&d).unwrap(), &want, 1e-13));
                assert!(f.left_mul(&sample(2, m + 1, 1)).is_none());
                assert!(f.transpose_mul(&sample(m + 1, 2, 1)).is_none());
                assert!(f.mul(&sample(k + 1, 2, 1)).is_none());
                assert!(f.scaled_gram(&[1.0]).is_none());
            }
        }
    }

    #[test]
    fn sparse_products_match_dense() {
        for (m, k, n) in [(1, 1, 1), (6, 15, 20), (20, 20, 15), (15, 6, 20), (3, 0, 4), (0, 3, 2), (7, 5, 0)] {
            let a = sample(m, k, 1);
            let b = sample(k, n, 2);
            let sb = SparseColumns::of(&b);
            assert_eq!(sb.shape(), (k, n));
            assert!(sb.nonzeros() <= k * n);
            assert!(close(&sb.left_mul(&a).unwrap(), &(&a * &b), 1e-14), "{m}x{k} * {k}x{n}");
            let c = sample(k, m, 3);
            assert!(close(&sb.transpose_mul(&c).unwrap(), &(b.transpose() * &c), 1e-14));
            let e = sample(n, m, 4);
            assert!(close(&sb.mul(&e).unwrap(), &(&b * &e), 1e-14));
            let d: Vec<Real> = (0..n).map(|i| 0.5 + i as Real).collect();
            let want = &b * Mat::from_diagonal(&nalgebra::DVector::from_vec(d.clone())) * b.transpose();
            assert!(close(&sb.scaled_gram(&d).unwrap(), &want, 1e-14));
        }
        let s = SparseColumns::of(&sample(4, 3, 1));
        assert!(s.left_mul(&sample(2, 3, 1)).is_none());
        assert!(s.transpose_mul(&sample(3, 2, 1)).is_none());
        assert!(s.mul(&sample(4, 2, 1)).is_none());
        assert!(s.scaled_gram(&[1.0]).is_none());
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
