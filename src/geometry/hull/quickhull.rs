//! The incremental construction: an initial simplex, then each outside point in turn
//! replaces the facets it sees by the cone from the point to their horizon.
//!
//! Storage is fixed-size per point and per facet ([`Pt`], `[u32; MAX_HULL_DIM]`) in flat
//! arenas; the outside set of a facet is a linked list through the points (each point is
//! in at most one list, assigned once and moved only when its facet is removed), and the
//! new facets are linked among themselves through a hash table of their ridges
//! ([`crate::geometry::ridges::RidgeTable`]).

use super::facet::{hyperplane, Pt, NONE};
use super::{dot, HullError, MAX_HULL_DIM};
use crate::geometry::kept::{with_kept, KeptSlot};
use crate::geometry::ridges::{pack_ids_but_each, packed_bits, RidgeKey, RidgeTable, NO_VERTEX};
use crate::math::Real;

const M: usize = MAX_HULL_DIM;

/// The facets of a built hull (alive ones only), in flat arrays.
pub(super) struct Built {
    pub(super) affine_dim: usize,
    pub(super) verts: Vec<[u32; M]>,
    pub(super) normal: Vec<Pt>,
    pub(super) offset: Vec<Real>,
    /// Each facet's size: `(d-1)!` times its `(d-1)`-volume (see [`FacetRec::size`]).
    pub(super) size: Vec<Real>,
    pub(super) interior: Pt,
}

/// A facet under construction: its plane, vertices and neighbours (`nbr[k]` across the
/// ridge opposite `verts[k]`), and its outside set (first and last point of the list, and
/// the farthest point, the first of equal heights in list order, with its height). One
/// record a facet, so that what a visibility test reads lies together.
#[derive(Clone, Copy)]
struct FacetRec {
    normal: Pt,
    offset: Real,
    /// `(d-1)!` times the facet's `(d-1)`-volume, so that the `d`-simplex on the facet and
    /// a point at height `h` has `d!` times volume `size * h`: the hull's volume without a
    /// determinant per facet.
    size: Real,
    far: (Real, u32),
    verts: [u32; M],
    nbr: [u32; M],
    head: u32,
    tail: u32,
    alive: bool,
}

/// Facets under construction.
#[derive(Default)]
struct Arena {
    f: Vec<FacetRec>,
}

impl Arena {
    /// The height of `p` above facet `f`'s plane (`D` leading coordinates).
    #[inline]
    fn height<const D: usize>(&self, f: usize, p: &Pt) -> Real {
        let r = &self.f[f];
        dot(&r.normal[..D], &p[..D]) - r.offset
    }

    /// Appends point `i` (at height `h`) to facet `f`'s outside set.
    #[inline]
    fn push_outside(&mut self, f: usize, i: u32, h: Real, next: &mut [u32]) {
        next[i as usize] = NONE;
        let r = &mut self.f[f];
        if r.head == NONE {
            r.head = i;
        } else {
            next[r.tail as usize] = i;
        }
        r.tail = i;
        if h > r.far.0 {
            r.far = (h, i);
        }
    }

    fn clear(&mut self) {
        self.f.clear();
    }

    fn reserve(&mut self, facets: usize) {
        self.f.reserve(facets);
    }
}

/// The storage of one construction, kept per thread from hull to hull: a wrench-space hull
/// of 40-80 points creates thousands of facets, and fresh arenas for each cost page faults
/// and regrowth (a third of the hull's time when the report was profiled).
#[derive(Default)]
struct Scratch {
    fs: Arena,
    next: Vec<u32>,
    in_simplex: Vec<bool>,
    queue: Vec<usize>,
    visit_mark: Vec<u32>,
    visible: Vec<usize>,
    horizon: Vec<(usize, usize)>,
    new_ids: Vec<usize>,
    orphans: Vec<u32>,
    /// Ridge keys: a facet's vertices without the new point and one other (`d - 2 <= M - 2`
    /// ids), packed into a `u64` when they fit, an array otherwise.
    packed: RidgeTable<u64>,
    ridges: RidgeTable<[u32; M - 2]>,
}

/// Facets whose storage a thread keeps after a hull (about 10 MB); a larger hull's is
/// given back.
const KEPT_FACETS: usize = 1 << 16;

thread_local! {
    static SCRATCH: KeptSlot<Scratch> = const { std::cell::Cell::new(None) };
}

impl Scratch {
    /// Empties the kept storage for a new hull.
    fn reset(&mut self) {
        self.fs.clear();
        self.queue.clear();
        // Marks are compared with a stamp that restarts with each hull.
        self.visit_mark.clear();
    }
}

/// The hull of the `points` (`d` leading coordinates each; `tol` the absolute
/// coplanarity tolerance); [`HullError::Degenerate`] when a facet comes out numerically
/// degenerate or the facet graph does not close (the caller retries on joggled input);
/// [`HullError::TooManyFacets`] when more than `max_facets` were created,
/// [`HullError::OutOfMemory`] when the facets' storage could not grow.
/// Flat points give no facets, their affine dimension and their centroid as interior.
pub(super) fn build(pts: &[Pt], d: usize, tol: Real, max_facets: usize) -> Result<Built, HullError> {
    match d {
        2 => build_in::<2>(pts, tol, max_facets),
        3 => build_in::<3>(pts, tol, max_facets),
        4 => build_in::<4>(pts, tol, max_facets),
        5 => build_in::<5>(pts, tol, max_facets),
        6 => build_in::<6>(pts, tol, max_facets),
        7 => build_in::<7>(pts, tol, max_facets),
        8 => build_in::<8>(pts, tol, max_facets),
        _ => Err(HullError::Dimension { dim: d }),
    }
}

/// [`build`] in dimension `D` (a constant, so that the loops over coordinates unroll), in
/// the thread's kept storage.
fn build_in<const D: usize>(pts: &[Pt], tol: Real, max_facets: usize) -> Result<Built, HullError> {
    with_kept(
        &SCRATCH,
        |scratch| {
            scratch.reset();
            build_with::<D>(pts, tol, max_facets, scratch)
        },
        |scratch| scratch.fs.f.capacity() <= KEPT_FACETS,
    )
}

fn build_with<const D: usize>(
    pts: &[Pt],
    tol: Real,
    max_facets: usize,
    scratch: &mut Scratch,
) -> Result<Built, HullError> {
    let d = D;
    let n = pts.len();
    let mut centroid = [0.0; M];
    for p in pts {
        (0..D).for_each(|c| centroid[c] += p[c]);
    }
    centroid[..D].iter_mut().for_each(|x| *x /= n.max(1) as Real);
    let flat = |affine_dim: usize, interior: Pt| Built {
        affine_dim,
        verts: vec![],
        normal: vec![],
        offset: vec![],
        size: vec![],
        interior,
    };
    if n == 0 {
        return Ok(flat(0, centroid));
    }
    if n >= (NONE as usize) {
        return Err(HullError::Degenerate { why: "too many points" });
    }
    // Initial simplex: farthest from the centroid, then repeatedly the point farthest
    // from the affine span of those chosen.
    let dist2 = |a: &Pt, b: &Pt| (0..D).map(|c| (a[c] - b[c]) * (a[c] - b[c])).sum::<Real>();
    let first = (0..n).max_by(|&i, &j| dist2(&pts[i], &centroid).total_cmp(&dist2(&pts[j], &centroid))).unwrap_or(0);
    let mut simplex = [0usize; M + 1];
    simplex[0] = first;
    let mut basis = [[0.0; M]; M];
    for m in 1..=d {
        let p0 = pts[simplex[0]];
        let mut best = (0.0, usize::MAX, [0.0; M]);
        for (i, p) in pts.iter().enumerate() {
            let mut r = [0.0; M];
            (0..D).for_each(|c| r[c] = p[c] - p0[c]);
            for b in &basis[..m - 1] {
                let s = dot(&r[..D], &b[..D]);
                (0..D).for_each(|c| r[c] -= s * b[c]);
            }
            let nr = dot(&r[..D], &r[..D]).sqrt();
            if nr > best.0 {
                best = (nr, i, r);
            }
        }
        if best.0 <= tol || best.1 == usize::MAX {
            return Ok(flat(m - 1, centroid));
        }
        let (nr, i, mut r) = best;
        r[..D].iter_mut().for_each(|x| *x /= nr);
        basis[m - 1] = r;
        simplex[m] = i;
    }
    let simplex = &simplex[..=d];
    let mut interior = [0.0; M];
    for &i in simplex {
        (0..D).for_each(|c| interior[c] += pts[i][c]);
    }
    interior[..D].iter_mut().for_each(|x| *x /= (d + 1) as Real);
    let tiny = tol * 1e-3;
    // Heights below this (relative to the largest coordinate) make a facet's size from a
    // neighbour's ill-conditioned: it is then measured from the vertices.
    let reach = pts.iter().flat_map(|p| p[..D].iter()).fold(0.0, |a: Real, &b| a.max(b.abs()));
    let wedge_min = 1e-3 * reach;

    let Scratch { fs, next, in_simplex, queue, visit_mark, visible, horizon, new_ids, orphans, packed, ridges } =
        scratch;
    let bits = packed_bits(D.saturating_sub(2), n);
    // A hint (the storage grows as needed), within what the thread keeps.
    fs.reserve((64 * n).min(KEPT_FACETS));
    // Adds a facet (vertices sorted in place); returns its id.
    // `hint`: a candidate normal (from the two facets of the horizon ridge), used when it
    // fits the vertices to `tiny`; otherwise the normal is computed from the vertices. With
    // it, the two wedges that give the facet's size (see `Wedge`).
    let add = |fs: &mut Arena, verts: &mut [u32; M], hint: Option<(&Pt, &[Wedge; 2])>| -> Result<usize, HullError> {
        let vs = &mut verts[..D];
        // Insertion sort (d is small).
        for i in 1..d {
            let mut j = i;
            while j > 0 && vs[j - 1] > vs[j] {
                vs.swap(j - 1, j);
                j -= 1;
            }
        }
        let mut nrm = [0.0; M];
        let mut ok = false;
        if let Some((h, _)) = hint {
            let nh = dot(&h[..D], &h[..D]).sqrt();
            if nh.is_finite() && nh > 0.0 {
                (0..D).for_each(|c| nrm[c] = h[c] / nh);
                let r0 = dot(&nrm[..D], &pts[vs[0] as usize][..D]);
                ok = vs[1..].iter().all(|&v| (dot(&nrm[..D], &pts[v as usize][..D]) - r0).abs() <= tiny);
            }
        }
        let mut size = Real::NAN;
        if !ok {
            size = hyperplane(pts, vs, d, tiny, &mut nrm).ok_or(HullError::Degenerate { why: "degenerate facet" })?;
        }
        let mut off = dot(&nrm[..D], &pts[vs[0] as usize][..D]);
        let side = dot(&nrm[..D], &interior[..D]) - off;
        if side.abs() <= tiny {
            return Err(HullError::Degenerate { why: "interior point on a facet plane" });
        }
        if side > 0.0 {
            nrm[..D].iter_mut().for_each(|x| *x = -*x);
            off = -off;
        }
        if let (true, Some((_, wedges))) = (ok, hint) {
            // The first well-conditioned wedge, else the vertices (a facet that thin has a
            // size near 0; a failed fit gives 0).
            let by_wedge = wedges.iter().find_map(|w| {
                let apex_depth = off - dot(&nrm[..D], &pts[w.apex as usize][..D]);
                // Two comparisons, so that a NaN height is never taken.
                (w.height >= wedge_min && apex_depth >= wedge_min).then(|| w.size * w.height / apex_depth)
            });
            size = match by_wedge {
                Some(s) => s,
                None => hyperplane(pts, vs, d, tiny, &mut [0.0; M]).unwrap_or(0.0),
            };
        }
        if fs.f.len() == fs.f.capacity() {
            // The arena is most of a large hull's memory: growing it may fail (a batch of
            // large hulls under a memory limit), which is an error, not an abort.
            let more = fs.f.capacity().max(64);
            fs.f.try_reserve_exact(more).map_err(|_| HullError::OutOfMemory { facets: fs.f.len() })?;
        }
        fs.f.push(FacetRec {
            normal: nrm,
            offset: off,
            size,
            far: (Real::NEG_INFINITY, NONE),
            verts: *verts,
            nbr: [NONE; M],
            head: NONE,
            tail: NONE,
            alive: true,
        });
        Ok(fs.f.len() - 1)
    };
    // Facet i of the simplex omits simplex[i].
    for i in 0..=d {
        let mut verts = [0u32; M];
        let mut m = 0;
        for (j, &s) in simplex.iter().enumerate() {
            if j != i {
                verts[m] = s as u32;
                m += 1;
            }
        }
        add(fs, &mut verts, None)?;
    }
    for i in 0..=d {
        for k in 0..d {
            let v = fs.f[i].verts[k] as usize;
            let j = simplex.iter().position(|&s| s == v).ok_or(HullError::Degenerate { why: "simplex" })?;
            fs.f[i].nbr[k] = j as u32;
        }
    }
    next.clear();
    next.resize(n, NONE);
    in_simplex.clear();
    in_simplex.resize(n, false);
    simplex.iter().for_each(|&i| in_simplex[i] = true);
    for i in 0..n {
        if in_simplex[i] {
            continue;
        }
        for f in 0..=d {
            let h = fs.height::<D>(f, &pts[i]);
            if h > tol {
                fs.push_outside(f, i as u32, h, next);
                break;
            }
        }
    }
    queue.extend(0..=d);
    let mut stamp: u32 = 0;
    while let Some(f0) = queue.pop() {
        if !fs.f[f0].alive || fs.f[f0].head == NONE {
            continue;
        }
        // Farthest outside point of f0.
        let p = fs.f[f0].far.1 as usize;
        let pp = pts[p];
        stamp = stamp.wrapping_add(1);
        visit_mark.resize(fs.f.len(), 0);
        visible.clear();
        horizon.clear();
        visible.push(f0);
        visit_mark[f0] = stamp;
        let mut s = 0;
        while s < visible.len() {
            let f = visible[s];
            s += 1;
            for k in 0..d {
                let g = fs.f[f].nbr[k];
                if g == NONE {
                    return Err(HullError::Degenerate { why: "open facet graph" });
                }
                let g = g as usize;
                if visit_mark[g] == stamp {
                    continue;
                }
                if fs.height::<D>(g, &pp) > tol {
                    visit_mark[g] = stamp;
                    visible.push(g);
                } else {
                    horizon.push((f, k));
                }
            }
        }
        // One new facet per horizon ridge, linked to the facet beyond the ridge.
        new_ids.clear();
        for &(f, k) in horizon.iter() {
            let g = fs.f[f].nbr[k] as usize;
            let slot = fs.f[g].nbr[..D]
                .iter()
                .position(|&x| x == f as u32)
                .ok_or(HullError::Degenerate { why: "neighbour link" })?;
            let mut verts = fs.f[f].verts;
            verts[k] = p as u32;
            // The new plane contains the ridge and p: hf n_g - hg n_f (outward).
            let (hf, hg) = (fs.height::<D>(f, &pp), fs.height::<D>(g, &pp));
            let mut hint = [0.0; M];
            (0..D).for_each(|i| hint[i] = hf * fs.f[g].normal[i] - hg * fs.f[f].normal[i]);
            let wedges = [
                Wedge { size: fs.f[f].size, height: hf, apex: fs.f[f].verts[k] },
                Wedge { size: fs.f[g].size, height: hg.abs(), apex: fs.f[g].verts[slot] },
            ];
            let id = add(fs, &mut verts, Some((&hint, &wedges)))?;
            let pos_p =
                fs.f[id].verts[..D].iter().position(|&v| v == p as u32).ok_or(HullError::Degenerate { why: "apex" })?;
            fs.f[id].nbr[pos_p] = g as u32;
            fs.f[g].nbr[slot] = id as u32;
            new_ids.push(id);
        }
        // Link the new facets among themselves through their ridges containing p.
        match bits {
            Some(bits) => link_cone::<D, u64>(fs, new_ids, p as u32, packed, |rest, keys| {
                pack_ids_but_each(bits, rest, &mut keys[..rest.len()])
            })?,
            None => link_cone::<D, [u32; M - 2]>(fs, new_ids, p as u32, ridges, |rest, keys| {
                for (k, key) in keys[..rest.len()].iter_mut().enumerate() {
                    *key = [NO_VERTEX; M - 2];
                    key[..k].copy_from_slice(&rest[..k]);
                    key[k..rest.len() - 1].copy_from_slice(&rest[k + 1..]);
                }
            })?,
        }
        if new_ids.iter().any(|&a| fs.f[a].nbr[..D].contains(&NONE)) {
            return Err(HullError::Degenerate { why: "unmatched ridge" });
        }
        // Reassign the outside points of the visible facets.
        orphans.clear();
        for &f in visible.iter() {
            fs.f[f].alive = false;
            let mut i = fs.f[f].head;
            while i != NONE {
                orphans.push(i);
                i = next[i as usize];
            }
            fs.f[f].head = NONE;
        }
        for &i in orphans.iter() {
            if i as usize == p {
                continue;
            }
            let q = &pts[i as usize];
            for &id in new_ids.iter() {
                let h = fs.height::<D>(id, q);
                if h > tol {
                    fs.push_outside(id, i, h, next);
                    break;
                }
            }
        }
        queue.extend(new_ids.iter().copied());
        if fs.f.len() > max_facets {
            return Err(HullError::TooManyFacets { limit: max_facets });
        }
    }
    let mut out = Built {
        affine_dim: d,
        verts: Vec::with_capacity(fs.f.len() / 2),
        normal: Vec::with_capacity(fs.f.len() / 2),
        offset: Vec::with_capacity(fs.f.len() / 2),
        size: Vec::with_capacity(fs.f.len() / 2),
        interior,
    };
    for f in (0..fs.f.len()).filter(|&f| fs.f[f].alive) {
        out.verts.push(fs.f[f].verts);
        out.normal.push(fs.f[f].normal);
        out.offset.push(fs.f[f].offset);
        out.size.push(fs.f[f].size);
    }
    Ok(out)
}

/// One of the two `d`-simplices on a horizon ridge and the new apex `p`: the ridge with
/// `apex` (the other vertex of a facet on the ridge, of size `size`) and `p` (at distance
/// `height` from that facet's plane). Its volume is both `size * height / d!` and the new
/// facet's size times `apex`'s depth below the new facet over `d!`, which gives the new
/// facet's size from one dot product.
struct Wedge {
    size: Real,
    height: Real,
    apex: u32,
}

/// Links the new facets `new_ids` (the cone from apex `p`) among themselves: the keys of a
/// facet's ridges opposite its vertices `v != p` are made by `keys_of(rest, keys)` from
/// the facet's vertices without `p` (`rest`, in increasing order, as the facet's), `keys[k]`
/// the ridge without the `k`-th of them; each key occurs twice.
fn link_cone<const D: usize, Key: RidgeKey>(
    fs: &mut Arena,
    new_ids: &[usize],
    p: u32,
    ridges: &mut RidgeTable<Key>,
    keys_of: impl Fn(&[u32], &mut [Key; M]),
) -> Result<(), HullError> {
    ridges.begin(new_ids.len() * (D - 1));
    let mut keys = [Key::default(); M];
    for &a in new_ids {
        let verts = fs.f[a].verts;
        let at_p = verts[..D].iter().position(|&w| w == p).ok_or(HullError::Degenerate { why: "apex" })?;
        let mut rest = [0u32; M];
        rest[..at_p].copy_from_slice(&verts[..at_p]);
        rest[at_p..D - 1].copy_from_slice(&verts[at_p + 1..D]);
        keys_of(&rest[..D - 1], &mut keys);
        for (k, &key) in keys[..D - 1].iter().enumerate() {
            let j = if k < at_p { k } else { k + 1 };
            let met =
                ridges.meet(key, a as u32, j as u8).map_err(|_| HullError::Degenerate { why: "unmatched ridge" })?;
            if let Some((b, sb)) = met {
                fs.f[a].nbr[j] = b;
                fs.f[b as usize].nbr[sb as usize] = a as u32;
            }
        }
    }
    Ok(())
}
