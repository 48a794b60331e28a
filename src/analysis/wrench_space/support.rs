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
            let mut by: Vec<&([Real; 6], Real)> = normals.iter().collect();
            by.sort_by(|a, b| a.1.total_cmp(&b.1));
            by.iter().take(m).map(|n| n.0).collect()
        }
    }
}

pub(super) fn dot6(a: &[Real; 6], b: &[Real; 6]) -> Real {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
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
