//! Sampled support functions: the upper bound `min over unit directions of h(u)` found on
//! chosen, random and locally refined directions, and the hull facet normals that seed it
//! (the bounds of the L-infinity and exact-cone epsilons by the hull method).

use crate::math::Real;
use crate::rng::CachedGaussians;

/// The normals of the `m` facets nearest the origin (every facet's when `None`), nearest
/// first when chosen.
pub(super) fn nearest_normals(normals: &[([Real; 6], Real)], m: Option<usize>) -> Vec<[Real; 6]> {
    match m {
        None => normals.iter().map(|n| n.0).collect(),
        Some(m) => {
            // Ordered by offset, then by position: the first `m` of a stable sort, chosen
            // without sorting the rest (a hull has thousands of facets).
            let order = |a: &usize, b: &usize| normals[*a].1.total_cmp(&normals[*b].1).then(a.cmp(b));
            let mut by: Vec<usize> = (0..normals.len()).collect();
            if m < by.len() {
                by.select_nth_unstable_by(m, order);
                by.truncate(m);
            }
            by.sort_unstable_by(order);
            by.iter().map(|&i| normals[i].0).collect()
        }
    }
}

/// The support function of the L-infinity grasp wrench space, `h(u) = sum_i max(0, max_j
/// u . w_ij)`, over primitive wrenches stored in blocks of four edges by coordinate, so
/// that the loop over a block's four products can vectorise. A contact's last block is filled up with
/// its first edge (a repeated edge leaves the maximum unchanged). Each product is summed
/// coordinate after coordinate, as a dot product of a row is, so the values are those of
/// the wrenches row by row.
pub(super) struct LinfSupport {
    blocks: Vec<[[Real; LANES]; 6]>,
    per_contact: usize,
}

const LANES: usize = 4;

impl LinfSupport {
    /// `w`: the `nc k` primitive wrenches, `k` per contact (no edges, `k = 0`: `h = 0`).
    pub(super) fn new(w: &[[Real; 6]], k: usize) -> LinfSupport {
        if k == 0 {
            return LinfSupport { blocks: vec![], per_contact: 1 };
        }
        let per_contact = k.div_ceil(LANES);
        let mut blocks = Vec::with_capacity(w.len().div_ceil(k) * per_contact);
        for edges in w.chunks(k) {
            for b in 0..per_contact {
                let edge = |lane: usize| edges.get(b * LANES + lane).unwrap_or(&edges[0]);
                blocks.push(std::array::from_fn(|c| std::array::from_fn(|lane| edge(lane)[c])));
            }
        }
        LinfSupport { blocks, per_contact }
    }

    pub(super) fn at(&self, u: &[Real; 6]) -> Real {
        #[cfg(target_arch = "x86_64")]
        if crate::math::has_avx2() {
            // SAFETY: the CPU has AVX2 (checked above).
            return unsafe { self.at_avx2(u) };
        }
        self.at_portable(u)
    }

    /// [`Self::at`] compiled for AVX2 (a block's products can share a register; no FMA, so every
    /// product and sum is rounded as in the portable loop).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn at_avx2(&self, u: &[Real; 6]) -> Real {
        self.at_portable(u)
    }

    #[inline(always)]
    fn at_portable(&self, u: &[Real; 6]) -> Real {
        let mut total = 0.0;
        for contact in self.blocks.chunks(self.per_contact) {
            let mut m = [0.0; LANES];
            for block in contact {
                let mut p = [0.0; LANES];
                for (c, (uc, a)) in u.iter().zip(block).enumerate() {
                    for l in 0..LANES {
                        p[l] = if c == 0 { uc * a[l] } else { p[l] + uc * a[l] };
                    }
                }
                // A NaN product is passed over, as `Real::max` passes it over.
                for l in 0..LANES {
                    m[l] = if p[l] > m[l] { p[l] } else { m[l] };
                }
            }
            let best = m.iter().fold(0.0, |a: Real, &b| if b > a { b } else { a });
            total += best;
        }
        total
    }
}

/// Minimum over unit directions of a support function `h`, sampled at the given
/// directions, random ones and a local pattern search from the best `starts`: an upper bound
/// of `min_|u|=1 h(u)`.
pub(super) fn min_support(
    h: &dyn Fn(&[Real; 6]) -> Real,
    seeds: &[[Real; 6]],
    samples: usize,
    starts: usize,
    seed: u64,
) -> Real {
    let mut rng = CachedGaussians::take(seed ^ 0x5eed_5eed);
    let normalize = |u: &mut [Real; 6]| {
        let n = u.iter().map(|x| x * x).sum::<Real>().sqrt();
        if n > 0.0 {
            u.iter_mut().for_each(|x| *x /= n);
        }
    };
    let mut cands: Vec<(Real, [Real; 6])> = Vec::with_capacity(seeds.len() + samples + 12);
    // The coordinate directions (pure forces and pure torques) first.
    for i in 0..12 {
        let mut u = [0.0; 6];
        u[i / 2] = if i % 2 == 0 { 1.0 } else { -1.0 };
        cands.push((h(&u), u));
    }
    for s in seeds {
        let mut u = *s;
        normalize(&mut u);
        cands.push((h(&u), u));
    }
    for _ in 0..samples {
        let mut u = [0.0; 6];
        u.iter_mut().for_each(|x| *x = rng.next());
        normalize(&mut u);
        cands.push((h(&u), u));
    }
    cands.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut best = cands.first().map(|c| c.0).unwrap_or(Real::INFINITY);
    for (v0, u0) in cands.iter().take(starts) {
        let (mut v, mut u) = (*v0, *u0);
        let mut sigma = 0.1;
        while sigma > 1e-7 {
            let mut improved = false;
            for _ in 0..24 {
                let mut t = u;
                t.iter_mut().for_each(|x| *x += sigma * rng.next());
                normalize(&mut t);
                let ht = h(&t);
                if ht < v {
                    v = ht;
                    u = t;
                    improved = true;
                }
            }
            if !improved {
                sigma *= 0.5;
            }
        }
        best = best.min(v);
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    #[test]
    fn the_nearest_normals_are_a_stable_sorts_first() {
        let mut rng = Rng::new(3);
        // Offsets from few values, so that ties are many.
        let normals: Vec<([Real; 6], Real)> =
            (0..200).map(|i| ([i as Real; 6], (rng.next_f64() * 7.0).floor())).collect();
        let mut sorted = normals.clone();
        sorted.sort_by(|a, b| a.1.total_cmp(&b.1));
        for m in [0, 1, 16, 199, 200, 500] {
            let want: Vec<[Real; 6]> = sorted.iter().take(m).map(|n| n.0).collect();
            assert_eq!(nearest_normals(&normals, Some(m)), want, "m = {m}");
        }
        assert_eq!(nearest_normals(&normals, None).len(), 200);
    }

    #[test]
    fn the_blocked_support_function_is_the_rows_exactly() {
        let mut rng = Rng::new(7);
        for (nc, k) in [(0, 8), (1, 1), (1, 3), (2, 4), (2, 8), (5, 8), (3, 17), (4, 40)] {
            let w: Vec<[Real; 6]> = (0..nc * k).map(|_| std::array::from_fn(|_| rng.next_f64() - 0.5)).collect();
            let support = LinfSupport::new(&w, k);
            for _ in 0..50 {
                let u: [Real; 6] = std::array::from_fn(|_| rng.next_f64() - 0.5);
                let rows: Real = (0..nc)
                    .map(|i| {
                        w[i * k..(i + 1) * k]
                            .iter()
                            .map(|x| x.iter().zip(&u).map(|(a, b)| b * a).sum::<Real>())
                            .fold(0.0, Real::max)
                    })
                    .sum();
                assert_eq!(support.at(&u), rows, "nc {nc}, k {k}");
                assert_eq!(support.at_portable(&u), rows, "nc {nc}, k {k}");
            }
        }
        // No edges at all; a NaN edge, whose product `Real::max` passes over.
        assert_eq!(LinfSupport::new(&[], 0).at(&[1.0; 6]), 0.0);
        let w = [[Real::NAN, 0.0, 0.0, 0.0, 0.0, 0.0], [0.0, 2.0, 0.0, 0.0, 0.0, 0.0]];
        assert_eq!(LinfSupport::new(&w, 2).at(&[1.0, 1.0, 0.0, 0.0, 0.0, 0.0]), 2.0);
    }
}
