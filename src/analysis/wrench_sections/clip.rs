//! A convex polyhedron cut down by halfspaces, for a section of the wrench space: the box
//! that holds the section, cut by every facet's halfspace restricted to the section's
//! three coordinates, tightest first.
//!
//! Each cut decides once per vertex, by its height above the plane: a vertex more than
//! `tol` above goes, one within `tol` of the plane stays where it is (so no vertex ends up
//! beyond a halfspace by more than `tol`), an edge from a vertex below to one above is cut
//! where it crosses the plane (one new vertex per edge, shared by the edge's two faces),
//! and the cut's face runs along the edges the cut faces gained on the plane, the other
//! way (so that the faces agree on every edge whatever the round-off).

use crate::math::{Real, Vec3};

/// A face: its plane `normal . x = offset` (unit normal, outward) and its vertices,
/// counter-clockwise seen from outside.
#[derive(Debug, Clone)]
pub(super) struct Face {
    pub(super) normal: Vec3,
    pub(super) ring: Vec<u32>,
}

/// A convex polyhedron as vertices and faces. A cut leaves the vertices it removes in
/// place (marked dead) until they are many; [`Polyhedron::compact`] drops them.
#[derive(Debug, Clone)]
pub(super) struct Polyhedron {
    pub(super) vertices: Vec<Vec3>,
    pub(super) faces: Vec<Face>,
    alive: Vec<bool>,
    dead: usize,
    /// Scratch of a cut: the vertices' heights above its plane and a face's new ring.
    height: Vec<Real>,
    ring: Vec<u32>,
}

impl Polyhedron {
    /// The cube `[-h, h]^3`.
    pub(super) fn cube(h: Real) -> Polyhedron {
        let sign = |m: usize, bit: usize| if m >> bit & 1 == 1 { h } else { -h };
        let vertices: Vec<Vec3> = (0..8).map(|m| Vec3::new(sign(m, 0), sign(m, 1), sign(m, 2))).collect();
        let mut faces = vec![];
        for axis in 0..3 {
            for up in [false, true] {
                let mut normal = Vec3::zeros();
                normal[axis] = if up { 1.0 } else { -1.0 };
                let mut ring: Vec<u32> = (0..8u32).filter(|&m| (m >> axis & 1 == 1) == up).collect();
                in_turn(&vertices, &mut ring, &normal);
                faces.push(Face { normal, ring });
            }
        }
        Polyhedron { vertices, faces, alive: vec![true; 8], dead: 0, height: vec![], ring: vec![] }
    }

    /// The largest distance of a (live) vertex from the origin.
    pub(super) fn radius(&self) -> Real {
        self.vertices.iter().zip(&self.alive).filter(|v| *v.1).map(|(v, _)| v.norm()).fold(0.0, Real::max)
    }

    /// Drops the dead vertices, renumbering the faces' rings.
    pub(super) fn compact(&mut self) {
        if self.dead == 0 {
            return;
        }
        let mut index = vec![u32::MAX; self.vertices.len()];
        let mut kept = Vec::with_capacity(self.vertices.len() - self.dead);
        for (i, v) in self.vertices.iter().enumerate() {
            if self.alive[i] {
                index[i] = kept.len() as u32;
                kept.push(*v);
            }
        }
        for face in &mut self.faces {
            face.ring.iter_mut().for_each(|v| *v = index[*v as usize]);
        }
        self.alive = vec![true; kept.len()];
        self.vertices = kept;
        self.dead = 0;
    }

    /// Cuts the polyhedron by `normal . x <= offset` (`normal` a unit vector): vertices
    /// more than `tol` above the plane go, those within it stay. Returns whether anything
    /// changed; `Err` when every vertex goes (nothing is left) or a height is NaN.
    pub(super) fn cut(&mut self, normal: &Vec3, offset: Real, tol: Real) -> Result<bool, &'static str> {
        let mut height = std::mem::take(&mut self.height);
        height.clear();
        height.extend(self.vertices.iter().map(|v| normal.dot(v) - offset));
        // Dead vertices are never beyond (no face uses them).
        height.iter_mut().zip(&self.alive).filter(|(_, a)| !**a).for_each(|(h, _)| *h = Real::NEG_INFINITY);
        if height.iter().any(|h| h.is_nan()) {
            return Err("a halfspace or a vertex is not finite");
        }
        let going = height.iter().filter(|&&h| h > tol).count();
        if going == 0 {
            self.height = height;
            return Ok(false);
        }
        if going == self.vertices.len() - self.dead {
            return Err("a halfspace leaves nothing of the section");
        }
        let beyond = |v: u32| height[v as usize] > tol;
        // The new vertex of each cut edge, keyed by its ends (few per cut: a linear list).
        let mut crossings: Vec<((u32, u32), u32)> = vec![];
        let vertices = &mut self.vertices;
        let mut cross = |a: u32, b: u32| -> u32 {
            let key = (a.min(b), a.max(b));
            if let Some(&(_, id)) = crossings.iter().find(|(k, _)| *k == key) {
                return id;
            }
            // `a` below the plane by more than tol, `b` above it by more: 0 < t < 1.
            let (ha, hb) = (height[a as usize], height[b as usize]);
            let t = ha / (ha - hb);
            let (pa, pb) = (vertices[a as usize], vertices[b as usize]);
            vertices.push(pa + (pb - pa) * t);
            let id = (vertices.len() - 1) as u32;
            crossings.push((key, id));
            id
        };
        // The cut's face, as edges `entry -> exit`: each cut face leaves the plane at `exit`
        // and comes back at `entry` (the same vertices its neighbours meet), and the cut's
        // face runs along that edge the other way.
        let mut cap_edges: Vec<(u32, u32)> = vec![];
        let ring = &mut self.ring;
        for face in &mut self.faces {
            if !face.ring.iter().any(|&v| beyond(v)) {
                continue;
            }
            let n = face.ring.len();
            // Walked from a kept vertex, so that each run beyond has its exit before it.
            let Some(start) = face.ring.iter().position(|&v| !beyond(v)) else {
                face.ring.clear();
                continue;
            };
            ring.clear();
            let mut exit = u32::MAX;
            for k in 0..n {
                let (u, w) = (face.ring[(start + k) % n], face.ring[(start + k + 1) % n]);
                let (bu, bw) = (beyond(u), beyond(w));
                if !bu {
                    ring.push(u);
                }
                if bu != bw {
                    // A kept end on the plane is the crossing itself.
                    let (inside, out) = if bu { (w, u) } else { (u, w) };
                    let on_plane = if height[inside as usize] < -tol {
                        let c = cross(inside, out);
                        ring.push(c);
                        c
                    } else {
                        inside
                    };
                    if bu {
                        // Back from beyond: the face's edge exit -> entry lies on the plane.
                        if exit != on_plane {
                            cap_edges.push((on_plane, exit));
                        }
                    } else {
                        exit = on_plane;
                    }
                }
            }
            face.ring.clear();
            face.ring.extend_from_slice(ring);
        }
        self.faces.retain(|f| f.ring.len() >= 3);
        // A face whose only kept vertices are two on the plane collapses to the edge between
        // them, which it gave both ways: the two cancel.
        let mut k = 0;
        while k < cap_edges.len() {
            let (a, b) = cap_edges[k];
            match cap_edges.iter().position(|&e| e == (b, a)) {
                Some(j) => {
                    cap_edges.swap_remove(k.max(j));
                    cap_edges.swap_remove(k.min(j));
                }
                None => k += 1,
            }
        }
        // The cut's faces: its edges chained into rings (one, unless round-off splits what
        // lies beyond the plane).
        for ring in cycles(&cap_edges).ok_or("the cut's edges do not close")? {
            if ring.len() >= 3 {
                self.faces.push(Face { normal: *normal, ring });
            }
        }
        for (a, h) in self.alive.iter_mut().zip(&height) {
            if *h > tol {
                *a = false;
            }
        }
        self.alive.resize(self.vertices.len(), true);
        self.dead += going;
        if self.dead > self.vertices.len() / 2 {
            self.compact();
        }
        self.height = height;
        Ok(true)
    }
}

/// The directed edges `(a, b)` (`a -> b`) split into cycles, each followed from an unused
/// edge by an unused edge out of the vertex it reached; `None` when some vertex has more
/// edges in than out (the edges do not close).
fn cycles(edges: &[(u32, u32)]) -> Option<Vec<Vec<u32>>> {
    let mut used = vec![false; edges.len()];
    let mut out = vec![];
    for first in 0..edges.len() {
        if used[first] {
            continue;
        }
        used[first] = true;
        let start = edges[first].0;
        let mut ring = vec![start];
        let mut at = edges[first].1;
        while at != start {
            ring.push(at);
            let next = (0..edges.len()).find(|&e| !used[e] && edges[e].0 == at)?;
            used[next] = true;
            at = edges[next].1;
        }
        out.push(ring);
    }
    Some(out)
}

/// Orders `ring` (vertices of a convex polygon in a plane of unit normal `normal`)
/// counter-clockwise about `normal`, by their angles about the polygon's centre.
pub(super) fn in_turn(vertices: &[Vec3], ring: &mut [u32], normal: &Vec3) {
    let centre = ring.iter().map(|&v| vertices[v as usize]).sum::<Vec3>() / ring.len() as Real;
    // The reference direction: the vertex farthest from the centre (well defined).
    let far = ring
        .iter()
        .map(|&v| vertices[v as usize] - centre)
        .max_by(|a, b| a.norm_squared().total_cmp(&b.norm_squared()))
        .unwrap_or_else(Vec3::zeros);
    let u = (far - normal * normal.dot(&far)).normalize();
    let w = normal.cross(&u);
    let mut turns: Vec<(Real, u32)> = ring
        .iter()
        .map(|&v| {
            let r = vertices[v as usize] - centre;
            (r.dot(&w).atan2(r.dot(&u)), v)
        })
        .collect();
    turns.sort_by(|a, b| a.0.total_cmp(&b.0));
    ring.iter_mut().zip(&turns).for_each(|(v, t)| *v = t.1);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn volume(p: &Polyhedron) -> Real {
        let mut p = p.clone();
        p.compact();
        let v = |i: u32| p.vertices[i as usize];
        p.faces
            .iter()
            .map(|f| {
                (1..f.ring.len() - 1).map(|k| v(f.ring[0]).dot(&v(f.ring[k]).cross(&v(f.ring[k + 1])))).sum::<Real>()
            })
            .sum::<Real>()
            / 6.0
    }

    #[test]
    fn a_cube_cut_through_a_corner_and_along_a_face() {
        let mut p = Polyhedron::cube(1.0);
        assert!((volume(&p) - 8.0).abs() < 1e-12);
        // A plane missing the cube changes nothing; one through a corner cuts a tetrahedron
        // of volume 1/6 off (the plane x + y + z = 2 at the corner (1, 1, 1)).
        assert!(!p.cut(&Vec3::x(), 1.0, 1e-12).unwrap());
        let n = Vec3::new(1.0, 1.0, 1.0).normalize();
        assert!(p.cut(&n, 2.0 / 3f64.sqrt(), 1e-12).unwrap());
        assert!((volume(&p) - (8.0 - 1.0 / 6.0)).abs() < 1e-12, "{}", volume(&p));
        p.compact();
        assert_eq!((p.vertices.len(), p.faces.len()), (10, 7));
        // A plane through three vertices on the cut face's plane: nothing goes.
        assert!(!p.cut(&n, 2.0 / 3f64.sqrt() + 1e-14, 1e-12).unwrap());
        // Halving along x: the vertices on x = 0 are new; the cut face is a square.
        assert!(p.cut(&Vec3::x(), 0.0, 1e-12).unwrap());
        assert!((volume(&p) - 4.0).abs() < 1e-12, "{}", volume(&p));
        for f in &p.faces {
            let v0 = p.vertices[f.ring[0] as usize];
            assert!(f.ring.iter().all(|&v| (f.normal.dot(&(p.vertices[v as usize] - v0))).abs() < 1e-12));
        }
        assert!(p.cut(&-Vec3::x(), -2.0, 1e-12).is_err(), "nothing is left beyond x = 2");
    }

    /// Every directed edge of the faces once, and its reverse once.
    fn closed(p: &Polyhedron) -> bool {
        let mut edges = std::collections::HashMap::new();
        for f in &p.faces {
            for k in 0..f.ring.len() {
                *edges.entry((f.ring[k], f.ring[(k + 1) % f.ring.len()])).or_insert(0) += 1;
            }
        }
        edges.iter().all(|(&(a, b), &n)| n == 1 && edges.get(&(b, a)) == Some(&1))
    }

    /// A face kept within the tolerance of its plane (as cuts leave them) whose two opposite
    /// corners lie on the cutting plane and whose other two lie beyond it: the face
    /// collapses to the diagonal between the two, which it gives the cut face both ways;
    /// the two cancel, and the cut face is the square through the corners and the cut edges.
    #[test]
    fn a_face_collapsing_to_an_edge_on_the_plane_leaves_a_closed_polyhedron() {
        let tol = 1e-6;
        let mut cube = Polyhedron::cube(1.0);
        // The top face's corners (1, -1) and (-1, 1) raised beyond z = 1 by 3 tol.
        for v in cube.vertices.iter_mut() {
            if v.z > 0.0 && v.x * v.y < 0.0 {
                v.z += 3.0 * tol;
            }
        }
        // In every order of the faces (the cut face's edges are chained in the order the
        // faces give them).
        for turn in 0..cube.faces.len() {
            for reversed in [false, true] {
                let mut p = cube.clone();
                p.faces.rotate_left(turn);
                if reversed {
                    p.faces.reverse();
                }
                assert!(p.cut(&Vec3::z(), 1.0, tol).unwrap());
                p.compact();
                assert!(closed(&p), "turn {turn} reversed {reversed}: {:?}", p.faces);
                let top: Vec<&Face> = p.faces.iter().filter(|f| f.normal == Vec3::z()).collect();
                assert_eq!(top.len(), 1, "one cut face");
                assert_eq!(top[0].ring.len(), 4, "the square through the two corners and the two cut edges");
                assert!((volume(&p) - 8.0).abs() < 1e-5, "{}", volume(&p));
            }
        }
        // The same on a cube cut many times near its corners: closed after every cut.
        let mut rng = crate::rng::SplitMix64::new(3);
        for _ in 0..200 {
            let mut q = Polyhedron::cube(1.0);
            for _ in 0..12 {
                let n = Vec3::new(rng.gaussian(), rng.gaussian(), rng.gaussian()).normalize();
                let far = q.vertices.iter().map(|v| n.dot(v)).fold(Real::NEG_INFINITY, Real::max);
                let _ = q.cut(&n, far - 1e-6 * rng.next_f64() * 4.0, tol);
                assert!(closed(&q));
            }
        }
    }
}
