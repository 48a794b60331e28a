//! The homogeneous solution of the quasi-static problem (`SGquasistaticHsolution`): a
//! basis `Gamma` of every small change `(dw, dlambda, dtau, dsigma, du, dq, dz, dzr)`
//! compatible with eq. (4) plus an external wrench `dw`, split into the columns that
//! involve an external wrench ("co"), those that only change internal forces ("h") and
//! the rigid-body motions ("rb").
//!
//! The split follows the toolbox's construction (a Basile-Marro `ker`): the kernel basis
//! is built by Gram-Schmidt over the kernel projections of the unit vectors `e_1, e_2,
//! ...` in unknown order, keeping those that add a direction. A column therefore "comes
//! from" the first unknown block whose coordinate it was built from: `dw` gives the co
//! block, `dlambda` the h block, the rest the rb block. Each block is a well-defined
//! subspace (the nested spans do not depend on the algorithm), which is how the golden
//! tests compare them.
//!
//! Difference from the toolbox: its last block row reads `dsigma = -Kz (dz + dzr)`; the
//! paper's eq. (3) is `dsigma = Kz (dzr - dz)`, used here. Only the sign of the `dzr`
//! rows changes; every block's column space is the same.

use super::{Options, Singular};
use crate::grasp::Grasp;
use crate::math::{full_svd, matmul, Mat, EPS};

/// The unknowns of the homogeneous system, in column order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Unknown {
    W,
    Lambda,
    Tau,
    Sigma,
    U,
    Q,
    Z,
    Zr,
}

impl Unknown {
    pub const ALL: [Unknown; 8] =
        [Unknown::W, Unknown::Lambda, Unknown::Tau, Unknown::Sigma, Unknown::U, Unknown::Q, Unknown::Z, Unknown::Zr];
}

/// Which part of `Gamma`'s columns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Part {
    /// Columns that involve an external wrench `dw`.
    Co,
    /// Columns that change internal forces without an external wrench.
    H,
    /// Rigid-body motions: no wrench, no force change.
    Rb,
}

/// `Gamma` and its partition.
#[derive(Debug, Clone)]
pub struct HomogeneousSolution {
    /// The kernel basis (rows: the unknowns in [`Unknown::ALL`] order; columns: co, h, rb),
    /// orthonormal before entries `|x| <= zero_clip` are set to 0.
    pub gamma: Mat,
    /// Row offset and length of each unknown.
    pub rows: [(usize, usize); 8],
    /// Column counts of the co, h and rb parts (`n_co`, `nh`, `nrb`).
    pub n_co: usize,
    pub nh: usize,
    pub nrb: usize,
}

impl HomogeneousSolution {
    /// The block of `Gamma` for one unknown and one part (e.g. `urb` = `(U, Rb)`).
    pub fn block(&self, unknown: Unknown, part: Part) -> Mat {
        let (r0, nr) = self.rows[unknown as usize];
        let (c0, nc) = match part {
            Part::Co => (0, self.n_co),
            Part::H => (self.n_co, self.nh),
            Part::Rb => (self.n_co + self.nh, self.nrb),
        };
        self.gamma.view((r0, c0), (nr, nc)).into_owned()
    }
}

/// The homogeneous system matrix `Mh` (rows `6 + nl + 2nq + 2nz`, columns
/// `12 + nl + 2nq + 3nz`), block rows: `dw + G dlambda = 0`, `dtau = J' dlambda`,
/// `dsigma = S' dtau`, `dlambda = Kc (J dq - G' du)`, `dtau = Kq (S dz - dq)`,
/// `dsigma = Kz (dzr - dz)`.
pub fn system_matrix(g: &Grasp) -> (Mat, [(usize, usize); 8]) {
    let (nl, nq, nz) = (g.nl(), g.nq(), g.nz());
    let rows = unknown_rows(g);
    let ncols = rows[7].0 + rows[7].1;
    let nrows = 6 + nl + 2 * nq + 2 * nz;
    let c = |u: Unknown| rows[u as usize].0;
    let mut m = Mat::zeros(nrows, ncols);
    let mut put = |r0: usize, c0: usize, b: &Mat| m.view_mut((r0, c0), b.shape()).copy_from(b);
    let eye = |n: usize| Mat::identity(n, n);
    let mut r = 0;
    put(r, c(Unknown::W), &eye(6));
    put(r, c(Unknown::Lambda), &g.g);
    r += 6;
    put(r, c(Unknown::Lambda), &(-g.j.transpose()));
    put(r, c(Unknown::Tau), &eye(nq));
    r += nq;
    put(r, c(Unknown::Tau), &(-g.s.transpose()));
    put(r, c(Unknown::Sigma), &eye(nz));
    r += nz;
    put(r, c(Unknown::Lambda), &eye(nl));
    put(r, c(Unknown::U), &(&g.kc * g.g.transpose()));
    put(r, c(Unknown::Q), &(-(&g.kc * &g.j)));
    r += nl;
    put(r, c(Unknown::Tau), &eye(nq));
    put(r, c(Unknown::Q), &g.kq);
    put(r, c(Unknown::Z), &(-(&g.kq * &g.s)));
    r += nq;
    put(r, c(Unknown::Sigma), &eye(nz));
    put(r, c(Unknown::Z), &g.kz);
    put(r, c(Unknown::Zr), &(-&g.kz));
    (m, rows)
}

/// Row offset and length of each unknown block of `Gamma` (the columns of `Mh`).
fn unknown_rows(g: &Grasp) -> [(usize, usize); 8] {
    let (nl, nq, nz) = (g.nl(), g.nq(), g.nz());
    let sizes = [6, nl, nq, nz, 6, nq, nz, nz];
    let mut rows = [(0, 0); 8];
    let mut acc = 0;
    for (i, &s) in sizes.iter().enumerate() {
        rows[i] = (acc, s);
        acc += s;
    }
    rows
}

/// An orthonormal basis of `ker(Mh)` from its parametrisation by `(du, dz)`: rows 2, 4
/// and 5 of the system give `(J' Kc J + Kq) dq = J' Kc G' du + Kq S dz`, then
/// `dlambda = Kc (J dq - G' du)`, `dtau = J' dlambda`, `dsigma = S' dtau`,
/// `dw = -G dlambda` and `dzr = dz + Kz^-1 dsigma`. Every kernel vector is fixed by its
/// `(du, dz)` when `J' Kc J + Kq` and `Kz` are invertible (no condition on `G`: singular
/// grasps included), so the kernel has dimension `6 + nz` and the solutions for unit
/// `du` and unit `dz` span it. Their `du` and `dz` rows hold an identity, so their
/// matrix has singular values `>= 1` and its QR is a well-conditioned orthonormal basis.
/// `None` when one of the two matrices cannot be factorised.
fn kernel_by_parametrisation(g: &Grasp, rows: &[(usize, usize); 8], opts: &Options) -> Option<Mat> {
    let (gm, j, kc, kq, kz, s) = (&g.g, &g.j, &g.kc, &g.kq, &g.kz, &g.s);
    let (nl, nq, nz) = (g.nl(), g.nq(), g.nz());
    let m = 6 + nz;
    // (`matmul`: nalgebra's products, bit for bit, without its packing.)
    let jt = j.transpose();
    let kcj = matmul(kc, j); // nl x nq
    let kcgt = matmul(kc, &gm.transpose()); // nl x 6
    let a = crate::math::Spd::new(&(matmul(&jt, &kcj) + kq), opts.rcond_min)?;
    let kzf = crate::math::Spd::new(kz, opts.rcond_min)?;
    // Right-hand sides [J' Kc G', Kq S] (nq x m), then dq.
    let mut rhs = Mat::zeros(nq, m);
    rhs.view_mut((0, 0), (nq, 6)).copy_from(&matmul(&jt, &kcgt));
    rhs.view_mut((0, 6), (nq, nz)).copy_from(&matmul(kq, s));
    let q = a.solve(&rhs)?;
    let mut lambda = matmul(&kcj, &q);
    {
        let mut v = lambda.view_mut((0, 0), (nl, 6));
        v -= &kcgt;
    }
    let tau = matmul(&jt, &lambda);
    let sigma = matmul(&s.transpose(), &tau);
    let w = -matmul(gm, &lambda);
    let mut zr = kzf.solve(&sigma)?;
    {
        let mut v = zr.view_mut((0, 6), (nz, nz));
        v += Mat::identity(nz, nz);
    }
    let ncols = rows[7].0 + rows[7].1;
    let mut k = Mat::zeros(ncols, m);
    for (b, blk) in [(Unknown::W, &w), (Unknown::Lambda, &lambda), (Unknown::Tau, &tau), (Unknown::Sigma, &sigma)] {
        k.view_mut((rows[b as usize].0, 0), (rows[b as usize].1, m)).copy_from(blk);
    }
    k.view_mut((rows[Unknown::Q as usize].0, 0), (nq, m)).copy_from(&q);
    k.view_mut((rows[Unknown::Zr as usize].0, 0), (nz, m)).copy_from(&zr);
    for i in 0..6 {
        k[(rows[Unknown::U as usize].0 + i, i)] = 1.0;
    }
    for i in 0..nz {
        k[(rows[Unknown::Z as usize].0 + i, 6 + i)] = 1.0;
    }
    if !crate::math::all_finite(&k) {
        return None;
    }
    Some(orthonormal_columns(k))
}

/// The columns of `k` (full column rank) orthonormalised in order by Gram-Schmidt, each
/// column projected out twice ("twice is enough" for orthogonality to round-off).
fn orthonormal_columns(mut k: Mat) -> Mat {
    for c in 0..k.ncols() {
        let (done, mut rest) = k.columns_range_pair_mut(0..c, c..);
        let mut col = rest.column_mut(0);
        for _ in 0..2 {
            for p in 0..c {
                let q = done.column(p);
                let d = q.dot(&col);
                col.axpy(-d, &q, 1.0);
            }
        }
        let n = col.norm();
        if n > 0.0 {
            col /= n;
        }
    }
    k
}

/// `SGquasistaticHsolution`.
pub fn homogeneous_solution(g: &Grasp, opts: &Options) -> Result<HomogeneousSolution, Singular> {
    let rows = unknown_rows(g);
    let ncols = rows[7].0 + rows[7].1;
    let kb = match kernel_by_parametrisation(g, &rows, opts) {
        Some(k) => k,
        None => {
            // `J' Kc J + Kq` or `Kz` singular: the kernel is not parametrised by
            // (du, dz); take it from the SVD of Mh with the Basile-Marro rank criterion.
            let (m, _) = system_matrix(g);
            let svd = full_svd(&m).ok_or_else(|| Singular::new("Mh", "the SVD did not converge (non-finite data)"))?;
            let f = m.norm();
            let rank = svd.sigma.iter().filter(|&&s| s > opts.basile_marro_tol * EPS * f).count();
            svd.v.columns(rank, ncols - rank).into_owned()
        }
    };
    let dim = kb.ncols();
    // Gram-Schmidt of the kernel projections of e_1, e_2, ... (coefficients in kb).
    let tol = opts.basile_marro_tol * EPS * ((1 + ncols) as f64).sqrt();
    // The kept vectors are the columns 0..kept of `basis` (dim x dim).
    let mut basis = Mat::zeros(dim, dim);
    let mut kept = 0usize;
    let mut origin: Vec<usize> = Vec::with_capacity(dim);
    let mut c = crate::math::Vector::zeros(dim);
    for j in 0..ncols {
        if kept == dim {
            break;
        }
        for (ci, x) in c.iter_mut().zip(kb.row(j).iter()) {
            *ci = *x;
        }
        for _ in 0..2 {
            // Twice, for numerical orthogonality.
            for k in 0..kept {
                let col = basis.column(k);
                let d = col.dot(&c);
                c.axpy(-d, &col, 1.0);
            }
        }
        let n = c.norm();
        if n > tol {
            basis.column_mut(kept).axpy(1.0 / n, &c, 0.0);
            kept += 1;
            origin.push(j);
        }
    }
    let block_of = |j: usize| rows.iter().rposition(|&(r0, _)| j >= r0).unwrap_or(0);
    let mut order: Vec<usize> = (0..kept).collect();
    // Stable partition: co (from dw), h (from dlambda), rb (the rest), each in GS order.
    order.sort_by_key(|&i| match block_of(origin[i]) {
        0 => 0,
        1 => 1,
        _ => 2,
    });
    let n_co = origin.iter().filter(|&&j| block_of(j) == 0).count();
    let nh = origin.iter().filter(|&&j| block_of(j) == 1).count();
    let nrb = kept - n_co - nh;
    let mut coeff = Mat::zeros(dim, kept);
    for (c, &i) in order.iter().enumerate() {
        coeff.set_column(c, &basis.column(i));
    }
    let mut gamma = kb * coeff;
    gamma.iter_mut().for_each(|x| {
        if x.abs() <= opts.zero_clip {
            *x = 0.0
        }
    });
    Ok(HomogeneousSolution { gamma, rows, n_co, nh, nrb })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{ContactPlace, ContactSpec, ContactType};

    fn grasp(nc: usize) -> Grasp {
        let mut s = crate::bench::reference_scene().unwrap();
        s.contacts = (0..nc)
            .map(|i| ContactSpec { finger: i, place: ContactPlace::Tip, kind: ContactType::HardFinger })
            .collect();
        Grasp::from_scene(&s).unwrap()
    }

    /// The parametrised kernel is orthonormal, lies in `ker(Mh)` and spans the whole
    /// kernel of the SVD of `Mh`, for regular grasps and for two contacts (rank G = 5).
    #[test]
    fn parametrised_kernel_is_the_kernel_of_mh() {
        let opts = Options::default();
        for nc in [2, 3, 5] {
            let g = grasp(nc);
            let (m, rows) = system_matrix(&g);
            let k = kernel_by_parametrisation(&g, &rows, &opts).unwrap();
            assert_eq!(k.ncols(), 6 + g.nz());
            assert!((k.transpose() * &k - Mat::identity(k.ncols(), k.ncols())).amax() < 1e-12);
            assert!((&m * &k).amax() < 1e-10 * m.amax(), "nc = {nc}");
            let svd = full_svd(&m).unwrap();
            let tol = opts.basile_marro_tol * EPS * m.norm();
            let rank = svd.sigma.iter().filter(|&&s| s > tol).count();
            let kernel = svd.v.columns(rank, m.ncols() - rank).into_owned();
            assert_eq!(kernel.ncols(), k.ncols(), "nc = {nc}");
            // Same subspace: projecting one basis onto the other loses nothing.
            let p = kernel.transpose() * &k;
            let s = p.singular_values();
            assert!(s.iter().all(|&x| (x - 1.0).abs() < 1e-9), "nc = {nc}: {s}");
        }
    }

    /// The partition of two contacts (a singular grasp): the wrenches the contacts can
    /// balance (rank G = 5 "co" columns) and `Gamma` in `ker(Mh)`.
    #[test]
    fn two_contacts_partition() {
        let g = grasp(2);
        let h = homogeneous_solution(&g, &Options::default()).unwrap();
        let (m, _) = system_matrix(&g);
        assert_eq!(h.gamma.ncols(), 6 + g.nz());
        assert_eq!(h.n_co, crate::math::rank_default_tol(&g.g).unwrap());
        assert!((&m * &h.gamma).amax() < 1e-6 * m.amax());
    }
}
