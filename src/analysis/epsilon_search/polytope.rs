//! The expanding inner polytope: the initial simplex, the simplicial facets with their
//! neighbours, the horizon repair when a support point is added, and the search loop.

use super::support::SupportFunction;
use super::{add_to, dot, sub, EpsilonOptions, EpsilonResult, Wrench, D};
use crate::error::{Error, Result};
use crate::geometry::kept::{with_kept, KeptSlot};
use crate::geometry::ridges::{pack_ids_but_each, packed_bits, RidgeKey, RidgeTable};
use crate::math::Real;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// The initial simplex: `Ok(indices)` of 7 affinely independent samples, or
/// `Err((affine_dim, normal))` with a unit normal of their affine span when flat.
fn initial_simplex(pts: &[Wrench], tol: Real) -> std::result::Result<[usize; D + 1], (usize, Wrench)> {
    let n = pts.len();
    let unit_normal_of = |basis: &[Wrench]| -> Wrench {
        // The coordinate axis with the largest part outside the span, projected out.
        let mut best = (Real::NEG_INFINITY, [0.0; D]);
        for i in 0..D {
            let mut r = [0.0; D];
            r[i] = 1.0;
            for b in basis {
                let s = dot(&r, b);
                r.iter_mut().zip(b).for_each(|(x, y)| *x -= s * y);
            }
            let nr = dot(&r, &r).sqrt();
            if nr > best.0 {
                best = (nr, r.map(|x| x / nr));
            }
        }
        best.1
    };
    if n == 0 {
        let mut e = [0.0; D];
        e[0] = 1.0;
        return Err((0, e));
    }
    let mut centroid = [0.0; D];
    pts.iter().for_each(|p| add_to(&mut centroid, p));
    centroid.iter_mut().for_each(|x| *x /= n as Real);
    let dist2 = |a: &Wrench| {
        let r = sub(a, &centroid);
        dot(&r, &r)
    };
    // The last of equal maxima, as `Iterator::max_by`.
    let mut first = 0;
    for i in 1..n {
        if dist2(&pts[i]) >= dist2(&pts[first]) {
            first = i;
        }
    }
    let mut simplex = [first; D + 1];
    let mut basis: Vec<Wrench> = Vec::with_capacity(D);
    let p0 = pts[first];
    for (m, slot) in simplex.iter_mut().enumerate().skip(1) {
        let mut best = (0.0, usize::MAX, [0.0; D]);
        for (i, p) in pts.iter().enumerate() {
            let mut r = sub(p, &p0);
            for b in &basis {
                let s = dot(&r, b);
                r.iter_mut().zip(b).for_each(|(x, y)| *x -= s * y);
            }
            let nr = dot(&r, &r).sqrt();
            if nr > best.0 {
                best = (nr, i, r);
            }
        }
        if best.0 <= tol || best.1 == usize::MAX {
            return Err((m - 1, unit_normal_of(&basis)));
        }
        let (nr, i, r) = best;
        basis.push(r.map(|x| x / nr));
        *slot = i;
    }
    Ok(simplex)
}

const NONE: u32 = u32::MAX;

/// A min-heap entry: a facet by its offset.
#[derive(PartialEq)]
struct ByOffset(Real, u32);

impl Eq for ByOffset {}

impl PartialOrd for ByOffset {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for ByOffset {
    fn cmp(&self, other: &Self) -> Ordering {
        // Reversed: the smallest offset on top of the max-heap.
        other.0.total_cmp(&self.0).then(other.1.cmp(&self.1))
    }
}

/// The inner polytope: simplicial facets with sorted vertex ids, the neighbour opposite
/// each vertex, unit outward normal and offset (`{x : normal.x <= offset}`).
#[derive(Default)]
struct Polytope {
    pts: Vec<Wrench>,
    verts: Vec<[u32; D]>,
    nbr: Vec<[u32; D]>,
    normal: Vec<Wrench>,
    offset: Vec<Real>,
    alive: Vec<bool>,
    live: usize,
    interior: Wrench,
    tiny: Real,
}

impl Polytope {
    /// Empties the polytope (keeping its storage) for a search from `interior`.
    fn reset(&mut self, interior: Wrench, tiny: Real) {
        self.pts.clear();
        self.verts.clear();
        self.nbr.clear();
        self.normal.clear();
        self.offset.clear();
        self.alive.clear();
        self.live = 0;
        self.interior = interior;
        self.tiny = tiny;
    }

    fn height(&self, f: usize, p: &Wrench) -> Real {
        dot(&self.normal[f], p) - self.offset[f]
    }

    /// Adds the facet through `verts` (in increasing order), oriented away from the
    /// interior point. `hint`: a candidate normal, used when every vertex lies on its plane
    /// to `tiny` (otherwise, and without one, the plane is fitted to the vertices).
    fn add(&mut self, verts: [u32; D], hint: Option<Wrench>) -> std::result::Result<usize, &'static str> {
        debug_assert!(verts.windows(2).all(|w| w[0] < w[1]));
        let fits = |h: &Wrench| -> Option<Wrench> {
            let n = dot(h, h).sqrt();
            if !(n.is_finite() && n > 0.0) {
                return None;
            }
            let h = h.map(|x| x / n);
            let r0 = dot(&h, &self.pts[verts[0] as usize]);
            verts[1..].iter().all(|&v| (dot(&h, &self.pts[v as usize]) - r0).abs() <= self.tiny).then_some(h)
        };
        let nrm = match hint.as_ref().and_then(fits) {
            Some(h) => h,
            None => hyperplane(&self.pts, &verts, self.tiny).ok_or("degenerate facet")?,
        };
        let mut off = dot(&nrm, &self.pts[verts[0] as usize]);
        let side = dot(&nrm, &self.interior) - off;
        if side.abs() <= self.tiny {
            return Err("interior point on a facet plane");
        }
        let nrm = if side > 0.0 {
            off = -off;
            nrm.map(|x| -x)
        } else {
            nrm
        };
        self.verts.push(verts);
        self.nbr.push([NONE; D]);
        self.normal.push(nrm);
        self.offset.push(off);
        self.alive.push(true);
        self.live += 1;
        Ok(self.offset.len() - 1)
    }
}

/// Unit normal of the hyperplane through the 6 points `verts` (Householder QR of the 6 x 5
/// edge matrix); `None` when they are numerically affinely dependent.
fn hyperplane(pts: &[Wrench], verts: &[u32; D], tiny: Real) -> Option<Wrench> {
    let p0 = pts[verts[0] as usize];
    let mut a = [[0.0; D]; D - 1];
    for (j, col) in a.iter_mut().enumerate() {
        *col = sub(&pts[verts[j + 1] as usize], &p0);
    }
    let mut vs = [[0.0; D]; D - 1];
    for j in 0..D - 1 {
        let nx = (j..D).map(|i| a[j][i] * a[j][i]).sum::<Real>().sqrt();
        if nx <= tiny {
            return None;
        }
        let alpha = if a[j][j] >= 0.0 { -nx } else { nx };
        let mut v = [0.0; D];
        v[j..].copy_from_slice(&a[j][j..]);
        v[j] -= alpha;
        let nv = (j..D).map(|i| v[i] * v[i]).sum::<Real>().sqrt();
        if nv > 0.0 {
            (j..D).for_each(|i| v[i] /= nv);
        }
        for col in a.iter_mut().skip(j) {
            let s: Real = (j..D).map(|i| v[i] * col[i]).sum();
            (j..D).for_each(|i| col[i] -= 2.0 * v[i] * s);
        }
        vs[j] = v;
    }
    let mut y = [0.0; D];
    y[D - 1] = 1.0;
    for v in vs.iter().rev() {
        let s = dot(v, &y);
        y.iter_mut().zip(v).for_each(|(x, vi)| *x -= 2.0 * vi * s);
    }
    let n = dot(&y, &y).sqrt();
    (n.is_finite() && n > 0.0).then(|| y.map(|x| x / n))
}

/// The storage of one search, kept per thread from search to search: a search creates
/// thousands of facets (the L-infinity set's), and fresh vectors for each cost page faults
/// and regrowth.
#[derive(Default)]
struct Scratch {
    poly: Polytope,
    heap: BinaryHeap<ByOffset>,
    visible: Vec<usize>,
    mark: Vec<u32>,
    horizon: Vec<(usize, usize)>,
    new_ids: Vec<usize>,
    /// Ridge keys (a new facet's vertex ids without the apex and one other), packed into a
    /// `u64` while the ids fit, an array beyond.
    packed: RidgeTable<u64>,
    ridges: RidgeTable<[u32; D - 2]>,
}

/// Facets whose storage a thread keeps after a search (a few MB); a larger search's is
/// given back.
const KEPT_FACETS: usize = 1 << 15;

thread_local! {
    static SCRATCH: KeptSlot<Scratch> = const { std::cell::Cell::new(None) };
}

/// The search for the facet of the set nearest the origin (see [`super::epsilon_of_support`]),
/// in the thread's kept storage.
pub(super) fn search(
    set: &dyn SupportFunction,
    samples: &[Wrench],
    scale: Real,
    rtol: Option<Real>,
    opts: &EpsilonOptions,
) -> Result<EpsilonResult> {
    with_kept(
        &SCRATCH,
        |scratch| search_in(set, samples, scale, rtol, opts, scratch),
        |scratch| scratch.poly.offset.capacity() <= KEPT_FACETS,
    )
}

fn search_in(
    set: &dyn SupportFunction,
    samples: &[Wrench],
    scale: Real,
    rtol: Option<Real>,
    opts: &EpsilonOptions,
    scratch: &mut Scratch,
) -> Result<EpsilonResult> {
    let tol = opts.coplanar_tol.max(1e-14) * scale;
    let fc_tol = opts.force_closure_tol * scale;
    let not_closure = |affine_dim: usize, u: Wrench, hu: Real, iterations, vertices, facets, converged| EpsilonResult {
        force_closure: false,
        epsilon: 0.0,
        lower: 0.0,
        upper: 0.0,
        direction: u,
        direction_support: hu,
        converged,
        affine_dim,
        scale,
        iterations,
        vertices,
        facets,
    };
    let simplex = match initial_simplex(samples, tol) {
        Ok(s) => s,
        Err((affine_dim, u)) => {
            // Flat: the side of the span's normal with the smaller support.
            let (hp, _) = set.support(&u);
            let v = u.map(|x| -x);
            let (hm, _) = set.support(&v);
            let (dir, h) = if hp <= hm { (u, hp) } else { (v, hm) };
            return Ok(not_closure(affine_dim, dir, h, 2, 0, 0, true));
        }
    };
    let numerical = |why: &str| Error::numerical("epsilon search", format!("the inner polytope failed: {why}"));
    let mut interior = [0.0; D];
    simplex.iter().for_each(|&i| add_to(&mut interior, &samples[i]));
    interior.iter_mut().for_each(|x| *x /= (D + 1) as Real);
    let Scratch { poly, heap, visible, mark, horizon, new_ids, packed, ridges } = scratch;
    poly.reset(interior, tol * 1e-3);
    poly.pts.extend(simplex.iter().map(|&i| samples[i]));
    // Facet i of the simplex omits vertex i; its neighbour opposite vertex v is facet v.
    for i in 0..=D {
        let mut vs = [0u32; D];
        let mut m = 0;
        for v in 0..=D as u32 {
            if v as usize != i {
                vs[m] = v;
                m += 1;
            }
        }
        let id = poly.add(vs, None).map_err(numerical)?;
        poly.nbr[id] = poly.verts[id];
    }
    heap.clear();
    heap.extend((0..=D).map(|f| ByOffset(poly.offset[f], f as u32)));
    let mut best_upper = (Real::INFINITY, [0.0; D]);
    let mut iterations = 0;
    // Marks are compared with a stamp that restarts with each search.
    mark.clear();
    let mut stamp = 0u32;
    loop {
        let Some(ByOffset(d, f)) = heap.pop() else {
            return Err(numerical("no facet left"));
        };
        let f = f as usize;
        if !poly.alive[f] {
            continue;
        }
        let u = poly.normal[f];
        if iterations >= opts.max_iterations || poly.offset.len() > opts.max_facets {
            let fc = d > fc_tol;
            if !fc {
                return Ok(not_closure(D, best_upper.1, best_upper.0, iterations, poly.pts.len(), poly.live, false));
            }
            let upper = best_upper.0.max(d);
            return Ok(EpsilonResult {
                force_closure: true,
                epsilon: 0.5 * (d + upper),
                lower: d,
                upper,
                direction: best_upper.1,
                direction_support: best_upper.0,
                converged: false,
                affine_dim: D,
                scale,
                iterations,
                vertices: poly.pts.len(),
                facets: poly.live,
            });
        }
        let (hu, s) = set.support(&u);
        iterations += 1;
        if !hu.is_finite() {
            return Err(numerical("the support function is not finite"));
        }
        if hu < best_upper.0 {
            best_upper = (hu, u);
        }
        if hu <= fc_tol {
            return Ok(not_closure(D, u, hu, iterations, poly.pts.len(), poly.live, true));
        }
        let touching = hu - d <= tol;
        let closed = rtol.is_some_and(|r| d > 0.0 && best_upper.0 - d <= r * best_upper.0);
        if touching || closed {
            if d <= fc_tol {
                return Ok(not_closure(D, u, hu, iterations, poly.pts.len(), poly.live, true));
            }
            let upper = best_upper.0.max(d);
            return Ok(EpsilonResult {
                force_closure: true,
                epsilon: if rtol.is_some() { 0.5 * (d + upper) } else { d },
                lower: d,
                upper,
                direction: best_upper.1,
                direction_support: best_upper.0,
                converged: true,
                affine_dim: D,
                scale,
                iterations,
                vertices: poly.pts.len(),
                facets: poly.live,
            });
        }
        // Add s: the facets it sees, breadth first from f, and their horizon.
        let p = poly.pts.len() as u32;
        poly.pts.push(s);
        stamp = stamp.wrapping_add(1);
        mark.resize(poly.offset.len(), 0);
        visible.clear();
        horizon.clear();
        visible.push(f);
        mark[f] = stamp;
        let mut at = 0;
        while at < visible.len() {
            let g0 = visible[at];
            at += 1;
            for k in 0..D {
                let g = poly.nbr[g0][k];
                if g == NONE {
                    return Err(numerical("open facet graph"));
                }
                let g = g as usize;
                if mark[g] == stamp {
                    continue;
                }
                if poly.height(g, &s) > tol {
                    mark[g] = stamp;
                    visible.push(g);
                } else {
                    horizon.push((g0, k));
                }
            }
        }
        new_ids.clear();
        for &(g0, k) in horizon.iter() {
            let g = poly.nbr[g0][k] as usize;
            // The ridge's vertices (g0's without vertex k) and p, the largest id, last.
            let old = poly.verts[g0];
            let mut vs = [p; D];
            vs[..k].copy_from_slice(&old[..k]);
            vs[k..D - 1].copy_from_slice(&old[k + 1..]);
            // The plane through the ridge and p: hf n_g - hg n_f vanishes on both facets'
            // common vertices and at p (hf, hg the heights of p above f and g).
            let (hf, hg) = (poly.height(g0, &s), poly.height(g, &s));
            let hint: Wrench = std::array::from_fn(|i| hf * poly.normal[g][i] - hg * poly.normal[g0][i]);
            let id = poly.add(vs, Some(hint)).map_err(numerical)?;
            // p is the largest id: the last vertex after sorting.
            poly.nbr[id][D - 1] = g as u32;
            let slot = poly.nbr[g].iter().position(|&x| x == g0 as u32).ok_or_else(|| numerical("neighbour link"))?;
            poly.nbr[g][slot] = id as u32;
            new_ids.push(id);
        }
        // Link the new facets through their ridges containing p.
        match packed_bits(D - 2, poly.pts.len()) {
            Some(bits) => link_cone(poly, new_ids, packed, |rest, keys| pack_ids_but_each(bits, rest, keys)),
            None => link_cone(poly, new_ids, ridges, |rest, keys| {
                for (k, key) in keys.iter_mut().enumerate() {
                    key[..k].copy_from_slice(&rest[..k]);
                    key[k..].copy_from_slice(&rest[k + 1..]);
                }
            }),
        }
        if new_ids.iter().any(|&id| poly.nbr[id].contains(&NONE)) {
            return Err(numerical("unmatched ridge"));
        }
        for &g in visible.iter() {
            poly.alive[g] = false;
        }
        poly.live -= visible.len();
        heap.extend(new_ids.iter().map(|&id| ByOffset(poly.offset[id], id as u32)));
    }
}

/// Links the new facets `new_ids` (the cone from the newest vertex, the last of each
/// facet's) among themselves: the keys of the ridges opposite vertices `k < D - 1` are made
/// by `keys_of(rest, keys)` from the other vertex ids (`rest`, the first `D - 1`), `keys[k]`
/// without the `k`-th; each key occurs twice (or in pairs, where the horizon touches
/// itself).
fn link_cone<Key: RidgeKey>(
    poly: &mut Polytope,
    new_ids: &[usize],
    ridges: &mut RidgeTable<Key>,
    keys_of: impl Fn(&[u32], &mut [Key; D - 1]),
) {
    ridges.begin(new_ids.len() * (D - 1));
    let mut keys = [Key::default(); D - 1];
    for &id in new_ids {
        keys_of(&poly.verts[id][..D - 1], &mut keys);
        for (k, &key) in keys.iter().enumerate() {
            if let Some((other, slot)) = ridges.meet_in_pairs(key, id as u32, k as u8) {
                poly.nbr[id][k] = other;
                poly.nbr[other as usize][slot as usize] = id as u32;
            }
        }
    }
}
