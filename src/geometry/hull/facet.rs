//! Facets of the hull: the public [`Facet`], the fixed-size point of the construction and
//! the hyperplane through a facet's vertices.

use super::{dot, MAX_HULL_DIM};
use crate::math::Real;

/// A facet of a [`ConvexHull`]: `d` vertex indices (into the input points), the unit
/// outward normal and the offset, so the facet hyperplane is `normal . x = offset` and
/// the hull is `{x : normal . x <= offset}` for every facet. `offset` is the signed
/// distance of the origin below the facet (positive when the origin is on the inner side).
#[derive(Debug, Clone, PartialEq)]
pub struct Facet {
    pub vertices: Vec<usize>,
    pub normal: Vec<Real>,
    pub offset: Real,
}

/// A point (or normal) of the construction: `d` leading coordinates, zeros after.
pub(super) type Pt = [Real; MAX_HULL_DIM];

pub(super) const NONE: u32 = u32::MAX;

/// Unit normal of the hyperplane through the `d` points `verts` (Householder QR of the
/// `d x (d-1)` edge matrix, on the stack), written to `out[..d]`, and the facet's size
/// `|det R|`: the `(d-1)`-volume of the parallelotope on its edges from `verts[0]`, which
/// is `(d-1)!` times the simplex's. `None` when the points are (numerically) affinely
/// dependent.
pub(super) fn hyperplane(pts: &[Pt], verts: &[u32], d: usize, tiny: Real, out: &mut [Real]) -> Option<Real> {
    const M: usize = MAX_HULL_DIM;
    let p0 = &pts[verts[0] as usize];
    let m = d - 1;
    // a[j][i]: column j (edge v_{j+1} - v_0), row i.
    let mut a = [[0.0; M]; M];
    for j in 0..m {
        let pj = &pts[verts[j + 1] as usize];
        for i in 0..d {
            a[j][i] = pj[i] - p0[i];
        }
    }
    let mut vs = [[0.0; M]; M];
    let mut size = 1.0;
    for j in 0..m {
        let nx = (j..d).map(|i| a[j][i] * a[j][i]).sum::<Real>().sqrt();
        if nx <= tiny {
            return None;
        }
        // |R_jj|, the column's norm below the rows already reflected.
        size *= nx;
        let alpha = if a[j][j] >= 0.0 { -nx } else { nx };
        let v = &mut vs[j];
        v[j..d].copy_from_slice(&a[j][j..d]);
        v[j] -= alpha;
        let nv = (j..d).map(|i| v[i] * v[i]).sum::<Real>().sqrt();
        if nv > 0.0 {
            (j..d).for_each(|i| v[i] /= nv);
        }
        let v = vs[j];
        for col in a.iter_mut().take(m).skip(j) {
            let s: Real = (j..d).map(|i| v[i] * col[i]).sum();
            (j..d).for_each(|i| col[i] -= 2.0 * v[i] * s);
        }
    }
    let y = &mut out[..d];
    y.iter_mut().for_each(|x| *x = 0.0);
    y[d - 1] = 1.0;
    for j in (0..m).rev() {
        let v = &vs[j];
        let s: Real = (j..d).map(|i| v[i] * y[i]).sum();
        (j..d).for_each(|i| y[i] -= 2.0 * v[i] * s);
    }
    let n = dot(y, y).sqrt();
    if !(n.is_finite() && n > 0.0) {
        return None;
    }
    y.iter_mut().for_each(|t| *t /= n);
    Some(size)
}
