//! Numerical aliases and helpers shared by the whole core, one room per kernel:
//!
//! - here: the `f64` aliases, `skew`, homogeneous transforms and element-wise helpers;
//! - [`rotation`]: elementary rotations and the page's Euler angles;
//! - `subspace`: the full SVD, `rank`/`null_space`/`orth`/`pinv` with explicit tolerances;
//! - `solve`: LU solves refused when singular, symmetric eigenproblems;
//! - `cholesky`: [`Cholesky`] sweeps over all right-hand sides at once, and [`Spd`];
//!   `cholesky_avx2`: its factorisation in AVX2 vectors (nalgebra's, bit for bit);
//! - `products`: [`matmul`] (register-blocked with AVX-512 or, in `matmul_avx2`,
//!   AVX2/FMA where the CPU has them), [`gram`];
//! - `sparse`: [`SparseColumns`] (products through the Jacobian's nonzeros) and
//!   [`PreparedFactor`];
//! - `singular_values`: one-sided Jacobi singular values;
//! - `isa`: the run-time choice of the vector instructions.
//!
//! Everything is `f64`. Every rank decision takes an explicit tolerance. The hot-path
//! kernels are for matrices of a few to a few tens of rows, where the cost of an analysis
//! is allocation, short loops and structure a general routine cannot see, more than
//! arithmetic; their results agree with the textbook formulas to round-off (each
//! kernel's tests check it against nalgebra). Shapes are `rows x cols`; every matrix is
//! column-major (nalgebra's layout).

mod cholesky;
#[cfg(target_arch = "x86_64")]
mod cholesky_avx2;
mod isa;
#[cfg(target_arch = "x86_64")]
mod matmul_avx2;
mod products;
pub mod rotation;
mod singular_values;
mod solve;
mod sparse;
mod subspace;
#[cfg(test)]
mod testing;

pub use cholesky::{Cholesky, Spd};
#[cfg(target_arch = "x86_64")]
pub(crate) use isa::has_avx2;
pub use products::{blocked_matmul_rows, gram, gram_of_rows, matmul};
pub use rotation::{euler_deg_from_rotation, rot_x, rot_y, rot_z, rotation_from_euler_deg};
pub use singular_values::{singular_values_from_gram, singular_values_jacobi, GRAM_SVD_MAX_CONDITION};
pub use solve::{generalized_symmetric_eigen, inverse, inverse_condition, solve, symmetric_eigen};
pub use sparse::{PreparedFactor, SparseColumns};
pub use subspace::{
    default_tol, full_svd, null_space, null_space_default_tol, null_spaces_default_tol, orth, orth_default_tol, pinv,
    pinv_default_tol, rank, rank_default_tol, singular_values, subspace_cosines, FullSvd,
};

use nalgebra::{DMatrix, DVector, Matrix3, Matrix4, Vector3};

/// The scalar of the core.
pub type Real = f64;
/// A dynamically sized matrix (rows x cols).
pub type Mat = DMatrix<Real>;
/// A dynamically sized column vector.
pub type Vector = DVector<Real>;
/// A 3-vector (points, directions).
pub type Vec3 = Vector3<Real>;
/// A 3x3 matrix (rotations, stiffness blocks).
pub type Mat3 = Matrix3<Real>;
/// A 4x4 homogeneous transform.
pub type Mat4 = Matrix4<Real>;

/// Machine epsilon of `Real`.
pub const EPS: Real = f64::EPSILON;

/// The skew-symmetric matrix `[v]x`, so that `skew(a) * b = a x b`.
pub fn skew(v: &Vec3) -> Mat3 {
    Mat3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// Rotation part (3x3) of a homogeneous transform.
pub fn rotation(t: &Mat4) -> Mat3 {
    t.fixed_view::<3, 3>(0, 0).into_owned()
}

/// Translation part of a homogeneous transform.
pub fn translation(t: &Mat4) -> Vec3 {
    Vec3::new(t[(0, 3)], t[(1, 3)], t[(2, 3)])
}

/// Homogeneous transform from a rotation and a translation.
pub fn homogeneous(r: &Mat3, p: &Vec3) -> Mat4 {
    let mut t = Mat4::identity();
    t.fixed_view_mut::<3, 3>(0, 0).copy_from(r);
    t[(0, 3)] = p.x;
    t[(1, 3)] = p.y;
    t[(2, 3)] = p.z;
    t
}

/// Rotation by `angle` (rad) about the unit `axis` (Rodrigues).
pub fn axis_angle(axis: &Vec3, angle: Real) -> Mat3 {
    let k = skew(axis);
    Mat3::identity() + k * angle.sin() + k * k * (1.0 - angle.cos())
}

/// The diagonal of `m` when every off-diagonal entry is exactly zero (stiffness given as
/// a scalar or a diagonal), for the fast paths of products and solves.
pub fn exact_diagonal(m: &Mat) -> Option<Vector> {
    if !m.is_square() {
        return None;
    }
    let n = m.nrows();
    let s = m.as_slice();
    let diagonal = Vector::from_iterator(n, (0..n).map(|i| s[i * n + i]));
    // Off-diagonal entries are all zero exactly when the nonzeros are all on the diagonal
    // (a count, which vectorises, instead of a branch per entry).
    let nonzero = |v: &[Real]| v.iter().map(|&x| (x != 0.0) as usize).sum::<usize>();
    (nonzero(s) == nonzero(diagonal.as_slice())).then_some(diagonal)
}

/// `diag(d) a`; `a` unchanged when `d`'s length is not `a`'s number of rows.
pub fn scale_rows(d: &Vector, a: &Mat) -> Mat {
    let mut out = a.clone();
    scale_rows_in_place(d, &mut out);
    out
}

/// `a <- diag(d) a`; `a` unchanged when `d`'s length is not `a`'s number of rows.
pub fn scale_rows_in_place(d: &Vector, a: &mut Mat) {
    if a.nrows() > 0 && d.len() == a.nrows() {
        for col in a.as_mut_slice().chunks_exact_mut(d.len()) {
            for (x, &di) in col.iter_mut().zip(d.as_slice()) {
                *x *= di;
            }
        }
    }
}

/// `a diag(d)`; `a` unchanged when `d`'s length is not `a`'s number of columns.
pub fn scale_cols(a: &Mat, d: &Vector) -> Mat {
    let mut out = a.clone();
    if out.nrows() > 0 && d.len() == out.ncols() {
        for (col, &dj) in out.as_mut_slice().chunks_exact_mut(a.nrows()).zip(d.as_slice()) {
            for x in col.iter_mut() {
                *x *= dj;
            }
        }
    }
    out
}

/// Largest absolute entry (0 for an empty matrix), over the storage slice: nalgebra's
/// `amax` walks a generic iterator, several times slower at these sizes.
pub fn max_abs(a: &[Real]) -> Real {
    a.iter().fold(0.0, |m, &x| m.max(x.abs()))
}

/// Frobenius norm.
pub fn frobenius(a: &Mat) -> Real {
    a.norm()
}

/// True when every entry is finite.
pub fn all_finite(a: &Mat) -> bool {
    // Without the early exit of `all` the check vectorises (it runs on every factorised
    // matrix and every solution of the analysis' hot path).
    a.as_slice().iter().fold(true, |ok, x| ok & x.is_finite())
}

/// Largest absolute entry of `a - a'` (0 for a symmetric matrix).
pub fn asymmetry(a: &Mat) -> Real {
    if !a.is_square() {
        return Real::INFINITY;
    }
    (a - a.transpose()).amax()
}

/// Block-diagonal matrix of the given blocks.
pub fn block_diag(blocks: &[Mat]) -> Mat {
    let r: usize = blocks.iter().map(|b| b.nrows()).sum();
    let c: usize = blocks.iter().map(|b| b.ncols()).sum();
    let mut out = Mat::zeros(r, c);
    let (mut i, mut j) = (0, 0);
    for b in blocks {
        out.view_mut((i, j), b.shape()).copy_from(b);
        i += b.nrows();
        j += b.ncols();
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn skew_is_cross_product() {
        let a = Vec3::new(1.0, -2.0, 0.5);
        let b = Vec3::new(0.3, 0.7, -1.1);
        assert!((skew(&a) * b - a.cross(&b)).norm() < 1e-15);
    }
}
