//! The quasi-static solution of eq. (4) for a synergy reference change (`SGquasistatic`)
//! and its linear input-output maps eqs. (5)-(8) (`SGquasistaticMaps`).

use super::{spd_named, spd_solve, AResult, Options, Prepared, Singular};
use crate::grasp::Grasp;
use crate::math::matmul;
use crate::math::{max_abs, scale_cols, scale_rows, scale_rows_in_place, Mat, Real, Vector};

/// Linear maps from the synergy reference variation `dzr` (nz) to the outputs.
#[derive(Debug, Clone)]
pub struct QuasistaticMaps {
    /// `V` (6 x nz): object motion `du = V dzr` (eq. 5).
    pub v: Mat,
    /// `P` (nl x nz): contact forces `dlambda = P dzr` (eq. 8).
    pub p: Mat,
    /// `Q` (nq x nz): joint displacements `dq = Q dzr = X S Y dzr` (eq. 6).
    pub q: Mat,
    /// `T` (nq x nz): joint torques `dtau = T dzr`.
    pub t: Mat,
    /// `Y` (nz x nz): actual synergy values `dz = Y dzr` (eq. 7).
    pub y: Mat,
    /// `Vq` (6 x nq): object motion per joint reference change.
    pub vq: Mat,
    /// `X` (nq x nq): joint displacement per joint reference change.
    pub x: Mat,
    /// `Pq` (nl x nq): contact forces per joint displacement.
    pub pq: Mat,
    /// `Uq = J' Pq` (nq x nq), the stiffness seen by the joints.
    pub uq: Mat,
}

/// The maps of `SGquasistaticMaps`, with `Ks = Kc` (nl x nl, so soft and complete
/// contacts work; the toolbox sizes it 3nc and fails):
/// `Pq = (I - Kc G'(G Kc G')^-1 G) Kc J`, `Vq = (G Kc G')^-1 G Kc J`, `Uq = J' Pq`,
/// `X = (Uq + Kq)^-1 Kq`, `Z = S' Uq X S`, `Y = (Z + Kz)^-1 Kz`, then
/// `V = Vq X S Y`, `P = Pq X S Y`, `Q = X S Y`, `T = Uq X S Y`.
/// Fails when `G Kc G'` (a singular grasp), `Uq + Kq` or `Z + Kz` is singular.
///
/// With a diagonal `Kq`, `Uq X S` is formed as `Kq (S - X S)` (since `Uq X = (Uq + Kq -
/// Kq)(Uq + Kq)^-1 Kq = Kq - Kq X`), which saves an nq x nq x nz product, unless `Kq`'s
/// largest entry exceeds [`UQX_SHORTCUT_MAX_RATIO`] times `Uq`'s (stiff joints against the
/// contacts' stiffness seen at the joints), where that difference would cancel.
pub fn quasistatic_maps(g: &Grasp, opts: &Options) -> AResult<QuasistaticMaps> {
    quasistatic_maps_of(&Prepared::new(g), opts)
}

/// [`quasistatic_maps`] of a prepared grasp (J's nonzeros and the stiffness diagonals
/// already found).
pub fn quasistatic_maps_of(prepared: &Prepared, opts: &Options) -> AResult<QuasistaticMaps> {
    let g = prepared.grasp;
    let (gm, j, kc, kq, kz, s) = (&g.g, &g.j, &g.kc, &g.kq, &g.kz, &g.s);
    let (js, kc_diag, kq_diag) = (&prepared.j, &prepared.kc_diagonal, &prepared.kq_diagonal);
    // Pq = Kc J - Kc G' (G Kc G')^-1 G Kc J = Kc J - (G Kc)' Vq.
    let (vq, pq) = match prepared.scalar_contact_stiffness() {
        Some(k) => {
            // Kc = k I: Vq = (G G')^-1 G J = Ho, shared with the quality indices, and
            // Pq = k (J - G' Vq).
            if prepared.object_gram().factor.as_ref().is_none_or(|f| f.rcond_estimate() <= opts.rcond_min) {
                return Err(super::not_positive_definite("G Kc G'", opts));
            }
            let vq = prepared.ho().cloned().ok_or_else(|| Singular::new("G Kc G'", "the solution is not finite"))?;
            let mut pq = j - matmul(&prepared.gt, &vq);
            pq *= k;
            (vq, pq)
        }
        None => {
            let gk = kc_diag.as_ref().map_or_else(|| matmul(gm, kc), |d| scale_cols(gm, d)); // 6 x nl
            let gkgt = spd_named(&matmul(&gk, &prepared.gt), "G Kc G'", opts)?;
            let vq = spd_solve(&gkgt, &sparse(js.left_mul(&gk), "G Kc J")?, "G Kc G'")?; // 6 x nq
            let mut pq = kc_diag.as_ref().map_or_else(|| matmul(kc, j), |d| scale_rows(d, j));
            pq -= matmul(&gk.transpose(), &vq);
            (vq, pq)
        }
    };
    let uq = sparse(js.transpose_mul(&pq), "J' Pq")?;
    let a = spd_named(&(&uq + kq), "Uq + Kq", opts)?;
    let x = solve_stiffness(&a, kq, kq_diag.as_ref(), "Uq + Kq")?;
    let xs = matmul(&x, s);
    let uqxs = match kq_diag {
        // Uq is symmetric positive semi-definite, so its largest entry is on its diagonal.
        Some(d) if max_abs(d.as_slice()) <= UQX_SHORTCUT_MAX_RATIO * max_abs(uq.diagonal().as_slice()) => {
            let mut t = s - &xs;
            scale_rows_in_place(d, &mut t);
            t
        }
        _ => matmul(&uq, &xs),
    };
    let mut z = matmul(&s.transpose(), &uqxs);
    z += kz;
    let name = "S' Uq X S + Kz";
    let y = solve_stiffness(&spd_named(&z, name, opts)?, kz, prepared.kz_diagonal.as_ref(), name)?;
    let xsy = matmul(&xs, &y);
    Ok(QuasistaticMaps { v: matmul(&vq, &xsy), p: matmul(&pq, &xsy), t: matmul(&uqxs, &y), q: xsy, y, vq, x, pq, uq })
}

/// `Kq / Uq` (largest entries) up to which `Uq X S = Kq (S - X S)` loses at most ~3 of
/// 16 digits to cancellation.
const UQX_SHORTCUT_MAX_RATIO: Real = 1e3;

/// The result of a sparse product, or a [`Singular`] naming `name` on a shape mismatch
/// (which the grasp's construction rules out).
pub(crate) fn sparse(product: Option<Mat>, name: &str) -> AResult<Mat> {
    product.ok_or_else(|| Singular::new(name, "the factors' shapes do not match"))
}

/// `f^-1 k` for a stiffness `k`, exploiting a diagonal `k` (`diagonal`).
fn solve_stiffness(f: &crate::math::Spd, k: &Mat, diagonal: Option<&Vector>, name: &str) -> AResult<Mat> {
    let x = match diagonal {
        Some(d) => f.solve_diagonal(d.as_slice()),
        None => f.solve(k),
    };
    x.ok_or_else(|| Singular::new(name, "the solution is not finite"))
}

/// The response to a synergy reference change `dzr` (`SGquasistatic`), eq. (4).
#[derive(Debug, Clone)]
pub struct QuasistaticSolution {
    /// Object motion `du` (6).
    pub du: Vector,
    /// Joint displacement `dq` (nq).
    pub dq: Vector,
    /// Synergy displacement `dz` (nz).
    pub dz: Vector,
    /// Contact force change `dlambda` (nl).
    pub dlambda: Vector,
    /// Joint torque change `dtau` (nq).
    pub dtau: Vector,
    /// Synergy force change `dsigma = Kz (dzr - dz)` (nz), eq. (3).
    pub dsigma: Vector,
    /// Joint reference change `dqr = S dzr` (nq): the reference the synergies command.
    pub dqr: Vector,
}

/// Solves eq. (4) for `dzr` through the maps (`dzr` has length nz).
pub fn quasistatic(g: &Grasp, maps: &QuasistaticMaps, dzr: &[Real]) -> QuasistaticSolution {
    let dzr = Vector::from_column_slice(dzr);
    let dz = &maps.y * &dzr;
    QuasistaticSolution {
        du: &maps.v * &dzr,
        dq: &maps.q * &dzr,
        dlambda: &maps.p * &dzr,
        dtau: &maps.t * &dzr,
        dsigma: &g.kz * (&dzr - &dz),
        dqr: &g.s * &dzr,
        dz,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::stiffness::grasp_stiffness;

    /// The maps and the stiffness by the textbook formulas with dense inverses, against
    /// which the structured computation (sparse J, shortcuts, Cholesky sweeps) is checked.
    fn textbook(g: &Grasp) -> (Vec<Mat>, Mat) {
        let inv = |m: &Mat| m.clone().try_inverse().unwrap();
        let (gm, j, kc, kq, kz, s) = (&g.g, &g.j, &g.kc, &g.kq, &g.kz, &g.s);
        let gkgt_inv = inv(&(gm * kc * gm.transpose()));
        let pq = (Mat::identity(kc.nrows(), kc.nrows()) - kc * gm.transpose() * &gkgt_inv * gm) * kc * j;
        let vq = &gkgt_inv * gm * kc * j;
        let uq = j.transpose() * &pq;
        let x = inv(&(&uq + kq)) * kq;
        let z = s.transpose() * &uq * &x * s;
        let y = inv(&(&z + kz)) * kz;
        let xsy = &x * s * &y;
        let maps = vec![&vq * &xsy, &pq * &xsy, xsy.clone(), &uq * &xsy, y, vq, x, pq, uq];
        let c = inv(kc) + j * inv(kq) * j.transpose() + j * s * inv(kz) * s.transpose() * j.transpose();
        (maps, gm * inv(&c) * gm.transpose())
    }

    #[test]
    fn sparse_and_dense_jacobian_products_agree() {
        // On a CPU with AVX-512 the analyses take J's products densely, elsewhere (the
        // page) through its nonzeros: both, on reference grasps with every contact type
        // and a full stiffness, must give the same maps, stiffness and indices (to the
        // textbook test's 1e-9: the two summation orders differ by round-off that the
        // grasps' condition amplifies, up to ~1e-10 here).
        use crate::analysis::quality::quality_indices_of;
        use crate::analysis::stiffness::grasp_stiffness_of;
        use crate::math::{PreparedFactor, SparseColumns};
        use crate::scene::{ContactPlace, ContactSpec, ContactType, HandSpec, Scene};
        // Built-in grasps (no files): the benchmark's, soft and complete contacts on
        // three fingers, and the human hand with two contacts on one finger.
        let base = crate::bench::reference_scene().unwrap();
        let mut scenes = vec![("paradigmatic, 5 hard tips".to_string(), base.clone())];
        for kind in [ContactType::SoftFinger, ContactType::Complete] {
            let mut s = base.clone();
            s.contacts = (0..3).map(|f| ContactSpec { finger: f, place: ContactPlace::Tip, kind }).collect();
            scenes.push((format!("paradigmatic, 3 {kind:?} tips"), s));
        }
        let mut human = Scene::new(HandSpec::Builtin("human24".into()));
        human.contacts = [
            (1, ContactPlace::Tip),
            (1, ContactPlace::Link { link: 1, alpha: 0.5 }),
            (0, ContactPlace::Tip),
            (3, ContactPlace::Tip),
        ]
        .into_iter()
        .map(|(finger, place)| ContactSpec { finger, place, kind: ContactType::HardFinger })
        .collect();
        scenes.push(("human24, two contacts on one finger".to_string(), human));
        for (name, scene) in scenes {
            let g = Grasp::from_scene(&scene).unwrap();
            let dense = Prepared { j: PreparedFactor::Dense { a: &g.j, at: g.j.transpose() }, ..Prepared::new(&g) };
            let sparse = Prepared { j: PreparedFactor::Sparse(SparseColumns::of(&g.j)), ..Prepared::new(&g) };
            let o = Options::default();
            let (a, b) = (quasistatic_maps_of(&dense, &o).unwrap(), quasistatic_maps_of(&sparse, &o).unwrap());
            for (x, y) in
                [(&a.v, &b.v), (&a.p, &b.p), (&a.q, &b.q), (&a.t, &b.t), (&a.y, &b.y), (&a.x, &b.x), (&a.uq, &b.uq)]
            {
                assert!(close(x, y, 1e-9), "{name}: maps differ by {:e} of {:e}", (x - y).amax(), y.amax());
            }
            let (ka, kb) = (grasp_stiffness_of(&dense, &o).unwrap(), grasp_stiffness_of(&sparse, &o).unwrap());
            assert!(close(&ka, &kb, 1e-9), "{name}: stiffness");
            let (qa, qb) = (quality_indices_of(&dense, &o), quality_indices_of(&sparse, &o));
            for q in crate::analysis::quality::QualityIndex::ALL {
                let (x, y) = (qa.get(q), qb.get(q));
                assert_eq!(x.is_some(), y.is_some(), "{name}: {}", q.name());
                if let (Some(x), Some(y)) = (x, y) {
                    assert!((x - y).abs() <= 1e-10 * x.abs().max(1e-300), "{name}: {} {x} vs {y}", q.name());
                }
            }
        }
    }

    fn close(a: &Mat, b: &Mat, rtol: Real) -> bool {
        a.shape() == b.shape() && (a - b).amax() <= rtol * b.amax().max(1e-300)
    }

    #[test]
    fn structured_maps_and_stiffness_match_the_textbook_formulas() {
        let base = Grasp::from_scene(&crate::bench::reference_scene().unwrap()).unwrap();
        let nl = base.kc.nrows();
        // A full, symmetric positive definite contact stiffness (no diagonal shortcut).
        let full_kc = {
            let a = Mat::from_fn(nl, nl, |i, k| ((i * 7 + k * 3) % 5) as Real * 0.05);
            &a * a.transpose() + Mat::identity(nl, nl) * 2.0
        };
        type Edit = Box<dyn Fn(&mut Grasp)>;
        let cases: Vec<(&str, Edit)> = vec![
            ("unit stiffness", Box::new(|_| {})),
            ("Kc = k I, k != 1: Vq through the shared Ho", Box::new(|g| g.kc *= 3.7)),
            (
                "diagonal Kc, not a multiple of I",
                Box::new(|g| {
                    for i in 0..g.kc.nrows() {
                        g.kc[(i, i)] *= 1.0 + 0.1 * i as Real;
                    }
                }),
            ),
            ("stiff joints: Uq X S formed directly", Box::new(|g| g.kq *= 1e9)),
            ("soft joints", Box::new(|g| g.kq *= 1e-3)),
            ("full Kc", Box::new(move |g| g.kc = full_kc.clone())),
            (
                "full Kq and Kz",
                Box::new(|g| {
                    let full = |n: usize, s: Real| {
                        let a = Mat::from_fn(n, n, |i, k| ((i * 5 + k * 11) % 7) as Real * 0.03);
                        (&a * a.transpose() + Mat::identity(n, n)) * s
                    };
                    g.kq = full(g.kq.nrows(), 3.0);
                    g.kz = full(g.kz.nrows(), 0.5);
                }),
            ),
            ("Kq near the shortcut's limit", Box::new(|g| g.kq *= 2e3 * 2500.0)),
            ("scaled synergies", Box::new(|g| g.kz *= 7.0)),
        ];
        for (name, edit) in cases {
            let mut g = base.clone();
            edit(&mut g);
            let m = quasistatic_maps(&g, &Options::default()).unwrap();
            let (want, k) = textbook(&g);
            let got = [&m.v, &m.p, &m.q, &m.t, &m.y, &m.vq, &m.x, &m.pq, &m.uq];
            for (i, (a, b)) in got.iter().zip(&want).enumerate() {
                assert!(close(a, b, 1e-9), "{name}: map {i} differs by {:e}", (*a - b).amax());
            }
            let ks = grasp_stiffness(&g, &Options::default()).unwrap();
            assert!(close(&ks, &k, 1e-9), "{name}: stiffness differs by {:e}", (&ks - &k).amax());
            assert_eq!(ks, ks.transpose(), "{name}: stiffness is not exactly symmetric");
        }
    }
}
