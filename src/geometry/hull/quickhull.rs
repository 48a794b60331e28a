//! The incremental construction: an initial simplex, then each outside point in turn
//! replaces the facets it sees by the cone from the point to their horizon.

use super::facet::{hyperplane, Facet, Facets, NONE};
use super::{dot, HullError, MAX_HULL_DIM};
use crate::math::Real;

/// What [`build`] gives: the affine dimension of the points, the facets (none when the
/// points are flat) and a point strictly inside (the centroid when flat).
pub(super) type BuildOk = (usize, Vec<Facet>, Vec<Real>);

/// The hull of `points` (`d` coordinates each; `tol` the absolute coplanarity tolerance);
/// [`HullError::Degenerate`] when a facet comes out numerically degenerate or the facet
/// graph does not close (the caller retries on joggled input).
pub(super) fn build(points: &[Vec<Real>], d: usize, tol: Real) -> Result<BuildOk, HullError> {
    let n = points.len();
    let pts: Vec<Real> = points.iter().flat_map(|p| p.iter().copied()).collect();
    let pt = |i: usize| &pts[i * d..(i + 1) * d];
    let centroid: Vec<Real> = (0..d).map(|c| (0..n).map(|i| pt(i)[c]).sum::<Real>() / n.max(1) as Real).collect();
    if n == 0 {
        return Ok((0, vec![], centroid));
    }
    if n >= NONE as usize {
        return Err(HullError::Degenerate { why: "too many points" });
    }
    // Initial simplex: farthest from the centroid, then repeatedly the point farthest
    // from the affine span of those chosen.
    let dist2 = |a: &[Real], b: &[Real]| a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<Real>();
    let first = (0..n).max_by(|&i, &j| dist2(pt(i), &centroid).total_cmp(&dist2(pt(j), &centroid))).unwrap_or(0);
    let mut simplex = vec![first];
    let mut basis: Vec<Vec<Real>> = vec![];
    while simplex.len() < d + 1 {
        let p0 = pt(simplex[0]);
        let mut best = (0.0, usize::MAX, vec![]);
        for i in 0..n {
            let mut r: Vec<Real> = pt(i).iter().zip(p0).map(|(a, b)| a - b).collect();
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
            return Ok((simplex.len() - 1, vec![], centroid));
        }
        let (nr, i, mut r) = best;
        r.iter_mut().for_each(|x| *x /= nr);
        basis.push(r);
        simplex.push(i);
    }
    let interior: Vec<Real> =
        (0..d).map(|c| simplex.iter().map(|&i| pt(i)[c]).sum::<Real>() / (d + 1) as Real).collect();
    let tiny = tol * 1e-3;

    let mut fs =
        Facets { d, verts: vec![], nbr: vec![], normal: vec![], offset: vec![], outside: vec![], alive: vec![] };
    let mut nrm = [0.0; MAX_HULL_DIM];
    // Adds a facet (vertices sorted in place); returns its id.
    // `hint`: a candidate normal (from the two facets of the horizon ridge), used when it
    // fits the vertices to `tiny`; otherwise the normal is computed from the vertices.
    let mut add = |fs: &mut Facets, verts: &mut [u32], hint: Option<&[Real]>| -> Result<usize, HullError> {
        // Insertion sort (d is small).
        for i in 1..verts.len() {
            let mut j = i;
            while j > 0 && verts[j - 1] > verts[j] {
                verts.swap(j - 1, j);
                j -= 1;
            }
        }
        let mut ok = false;
        if let Some(h) = hint {
            let nh = dot(h, h).sqrt();
            if nh.is_finite() && nh > 0.0 {
                nrm[..d].iter_mut().zip(h).for_each(|(a, b)| *a = b / nh);
                let v0 = pt(verts[0] as usize);
                let r0 = dot(&nrm[..d], v0);
                ok = verts[1..].iter().all(|&v| (dot(&nrm[..d], pt(v as usize)) - r0).abs() <= tiny);
            }
        }
        if !ok && !hyperplane(&pts, verts, d, tiny, &mut nrm) {
            return Err(HullError::Degenerate { why: "degenerate facet" });
        }
        let nv = &mut nrm[..d];
        let mut off = dot(nv, pt(verts[0] as usize));
        let side = dot(nv, &interior) - off;
        if side.abs() <= tiny {
            return Err(HullError::Degenerate { why: "interior point on a facet plane" });
        }
        if side > 0.0 {
            nv.iter_mut().for_each(|x| *x = -*x);
            off = -off;
        }
        fs.verts.extend_from_slice(verts);
        fs.nbr.extend(std::iter::repeat_n(NONE, d));
        fs.normal.extend_from_slice(nv);
        fs.offset.push(off);
        fs.outside.push(vec![]);
        fs.alive.push(true);
        Ok(fs.len() - 1)
    };
    // Facet i of the simplex omits simplex[i].
    for i in 0..=d {
        let mut verts: Vec<u32> = simplex.iter().enumerate().filter(|&(j, _)| j != i).map(|(_, &v)| v as u32).collect();
        add(&mut fs, &mut verts, None)?;
    }
    for i in 0..=d {
        for k in 0..d {
            let v = fs.verts[i * d + k] as usize;
            let j = simplex.iter().position(|&s| s == v).ok_or(HullError::Degenerate { why: "simplex" })?;
            fs.nbr[i * d + k] = j as u32;
        }
    }
    let mut in_simplex = vec![false; n];
    simplex.iter().for_each(|&i| in_simplex[i] = true);
    for (i, _) in in_simplex.iter().enumerate().filter(|(_, &inside)| !inside) {
        if let Some(f) = (0..fs.len()).find(|&f| fs.height(f, pt(i)) > tol) {
            fs.outside[f].push(i as u32);
        }
    }
    let mut queue: Vec<usize> = (0..fs.len()).collect();
    let mut visit_mark: Vec<u32> = vec![];
    let mut stamp: u32 = 0;
    let max_facets = 2_000_000usize;
    let mut visible: Vec<usize> = vec![];
    let mut horizon: Vec<(usize, usize)> = vec![];
    let mut new_ids: Vec<usize> = vec![];
    let mut ridge_keys: Vec<u32> = vec![];
    let mut ridge_refs: Vec<(usize, usize)> = vec![];
    let mut packed: Vec<(u128, u32)> = vec![];
    let mut order: Vec<usize> = vec![];
    let mut orphans: Vec<u32> = vec![];
    let mut verts_buf: Vec<u32> = vec![0; d];
    let mut hint = [0.0; MAX_HULL_DIM];
    let rk = d - 2;
    while let Some(f0) = queue.pop() {
        if !fs.alive[f0] || fs.outside[f0].is_empty() {
            continue;
        }
        // Farthest outside point of f0.
        let p = {
            let mut best = (Real::NEG_INFINITY, 0usize);
            for &i in &fs.outside[f0] {
                let h = fs.height(f0, pt(i as usize));
                if h > best.0 {
                    best = (h, i as usize);
                }
            }
            best.1
        };
        let pp = pt(p);
        stamp = stamp.wrapping_add(1);
        visit_mark.resize(fs.len(), 0);
        visible.clear();
        horizon.clear();
        visible.push(f0);
        visit_mark[f0] = stamp;
        let mut s = 0;
        while s < visible.len() {
            let f = visible[s];
            s += 1;
            for k in 0..d {
                let g = fs.nbr(f)[k];
                if g == NONE {
                    return Err(HullError::Degenerate { why: "open facet graph" });
                }
                let g = g as usize;
                if visit_mark[g] == stamp {
                    continue;
                }
                if fs.height(g, pp) > tol {
                    visit_mark[g] = stamp;
                    visible.push(g);
                } else {
                    horizon.push((f, k));
                }
            }
        }
        new_ids.clear();
        for &(f, k) in &horizon {
            let g = fs.nbr(f)[k] as usize;
            verts_buf.copy_from_slice(fs.verts(f));
            verts_buf[k] = p as u32;
            // The new plane contains the ridge and p: hf n_g - hg n_f (outward).
            let (hf, hg) = (fs.height(f, pp), fs.height(g, pp));
            for (i, h) in hint.iter_mut().enumerate().take(d) {
                *h = hf * fs.normal[g * d + i] - hg * fs.normal[f * d + i];
            }
            let id = add(&mut fs, &mut verts_buf, Some(&hint[..d]))?;
            let pos_p =
                fs.verts(id).iter().position(|&v| v == p as u32).ok_or(HullError::Degenerate { why: "apex" })?;
            fs.nbr[id * d + pos_p] = g as u32;
            let slot =
                fs.nbr(g).iter().position(|&x| x == f as u32).ok_or(HullError::Degenerate { why: "neighbour link" })?;
            fs.nbr[g * d + slot] = id as u32;
            new_ids.push(id);
        }
        // Link the new facets among themselves through their ridges containing p: the
        // key of the ridge opposite vertex k is the facet's vertices without k and p
        // (d - 2 sorted indices, packed into a u128 for d <= 6); each key occurs twice.
        ridge_keys.clear();
        packed.clear();
        ridge_refs.clear();
        for &id in &new_ids {
            for k in 0..d {
                let vk = fs.verts(id)[k];
                if vk == p as u32 {
                    continue;
                }
                let before = ridge_keys.len();
                ridge_keys.extend(fs.verts(id).iter().copied().filter(|&v| v != vk && v != p as u32));
                if ridge_keys.len() - before != rk {
                    return Err(HullError::Degenerate { why: "ridge" });
                }
                if rk <= 4 {
                    let key =
                        ridge_keys[before..].iter().enumerate().fold(0u128, |a, (i, &v)| a | (v as u128) << (32 * i));
                    packed.push((key, ridge_refs.len() as u32));
                }
                ridge_refs.push((id, k));
            }
        }
        order.clear();
        if rk <= 4 {
            packed.sort_unstable();
            order.extend(packed.iter().map(|&(_, i)| i as usize));
        } else {
            order.extend(0..ridge_refs.len());
            order.sort_unstable_by(|&a, &b| ridge_keys[a * rk..(a + 1) * rk].cmp(&ridge_keys[b * rk..(b + 1) * rk]));
        }
        if !order.len().is_multiple_of(2) {
            return Err(HullError::Degenerate { why: "unmatched ridge" });
        }
        for pair in order.chunks(2) {
            let (a, b) = (pair[0], pair[1]);
            if ridge_keys[a * rk..(a + 1) * rk] != ridge_keys[b * rk..(b + 1) * rk] {
                return Err(HullError::Degenerate { why: "unmatched ridge" });
            }
            let ((fa, ka), (fb, kb)) = (ridge_refs[a], ridge_refs[b]);
            fs.nbr[fa * d + ka] = fb as u32;
            fs.nbr[fb * d + kb] = fa as u32;
        }
        // Reassign the outside points of the visible facets.
        orphans.clear();
        for &f in &visible {
            fs.alive[f] = false;
            orphans.append(&mut fs.outside[f]);
        }
        for &i in &orphans {
            if i as usize == p {
                continue;
            }
            let q = pt(i as usize);
            if let Some(&id) = new_ids.iter().find(|&&id| fs.height(id, q) > tol) {
                fs.outside[id].push(i);
            }
        }
        queue.extend(new_ids.iter().copied());
        if fs.len() > max_facets {
            return Err(HullError::Degenerate { why: "too many facets" });
        }
    }
    let out: Vec<Facet> = (0..fs.len())
        .filter(|&f| fs.alive[f])
        .map(|f| Facet {
            vertices: fs.verts(f).iter().map(|&v| v as usize).collect(),
            normal: fs.normal[f * d..(f + 1) * d].to_vec(),
            offset: fs.offset[f],
        })
        .collect();
    Ok((d, out, interior))
}
