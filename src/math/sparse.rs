//! Products with the hand Jacobian through its nonzeros ([`SparseColumns`]: a contact
//! moves only the joints of its own finger, up to its own link), and [`PreparedFactor`],
//! which picks between that and the dense [`matmul`] per CPU (sparse in the page).

use super::{blocked_matmul_rows, matmul, Mat, Real};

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::testing::{close, sample};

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
}
