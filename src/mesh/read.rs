//! Reading OBJ and STL (ASCII and binary) triangle meshes from bytes, and checking them.
//!
//! The parsing is mesh-loader's (`mesh_loader::obj::from_slice`, `mesh_loader::stl::from_slice`:
//! in memory, no file system, compiles to wasm32; binary STL is told from ASCII by its size,
//! so a binary file whose header starts with `solid` reads correctly; OBJ polygons of more
//! than three vertices become triangle fans; errors in text carry `file:line:column`). On top
//! of it, this module bounds the input before parsing ([`crate::limits::MAX_MESH_BYTES`],
//! [`crate::limits::MAX_MESH_TRIANGLES`], counted from the text so a hostile file cannot
//! allocate first), welds the vertices mesh-loader emits per triangle (bit-identical
//! coordinates become one vertex, so edges are shared), and refuses a mesh with no
//! triangles, a coordinate that is not finite (or beyond [`crate::limits::MAX_MAGNITUDE`])
//! or a degenerate (zero-area) triangle, naming the file and the triangle.

use super::MeshFormat;
use crate::error::{Error, Result};
use crate::limits;
use crate::math::{Real, Vec3};
use std::collections::HashMap;
use std::path::Path;

/// A triangle mesh as read from a file, in the file's units: welded vertices and
/// triangles (indices into `vertices`, in the file's winding order).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RawMesh {
    pub vertices: Vec<Vec3>,
    pub triangles: Vec<[u32; 3]>,
}

/// Reads `bytes` as `format`; `name` (the file name, or `"inline"`) is what errors name.
/// Errors are [`Error::Parse`] messages starting with `name`.
pub fn read_mesh(bytes: &[u8], format: MeshFormat, name: &str) -> Result<RawMesh> {
    let raw = read_triangles(bytes, format, name)?;
    validate(&raw, name)?;
    Ok(raw)
}

/// Reads a mesh to draw (a robot link's visual mesh): as [`read_mesh`], with the same
/// size limits, but zero-area triangles (common in CAD exports, harmless to draw) are
/// kept; only a mesh without triangles is refused.
pub fn read_mesh_to_draw(bytes: &[u8], format: MeshFormat, name: &str) -> Result<RawMesh> {
    let raw = read_triangles(bytes, format, name)?;
    if raw.triangles.is_empty() {
        return Err(Error::parse(format!("{name}: the mesh has no triangles")));
    }
    Ok(raw)
}

/// The triangles of a file, welded, with finite coordinates and indices in range.
fn read_triangles(bytes: &[u8], format: MeshFormat, name: &str) -> Result<RawMesh> {
    let err = |m: String| Error::parse(format!("{name}: {m}"));
    if bytes.len() > limits::MAX_MESH_BYTES {
        return Err(err(format!("the mesh file is {} bytes, at most {} allowed", bytes.len(), limits::MAX_MESH_BYTES)));
    }
    let bound = match format {
        MeshFormat::Obj => obj_triangle_bound(bytes),
        MeshFormat::Stl => stl_triangle_bound(bytes),
    };
    if bound > limits::MAX_MESH_TRIANGLES {
        return Err(too_many(name, bound));
    }
    let path = Path::new(name);
    let scene = match format {
        MeshFormat::Obj => mesh_loader::obj::from_slice(bytes, Some(path), |_| {
            // Materials are not needed (the object is geometry only); never read files.
            Err::<Vec<u8>, _>(std::io::Error::other("materials are not read"))
        }),
        // The loader's entry names the file in ASCII errors (`file:line:column`).
        MeshFormat::Stl => mesh_loader::Loader::default().load_stl_from_slice(bytes, path),
    }
    .map_err(|e| {
        let msg = e.to_string();
        // mesh-loader prefixes errors in text with the path and position; name the others.
        if msg.contains(name) {
            Error::parse(msg)
        } else {
            err(format!("not a valid {} file: {msg}", format.name()))
        }
    })?;
    let mut raw = RawMesh::default();
    let mut index: HashMap<[u64; 3], u32> = HashMap::new();
    let total: usize = scene.meshes.iter().map(|m| m.faces.len()).sum();
    if total > limits::MAX_MESH_TRIANGLES {
        return Err(too_many(name, total));
    }
    raw.triangles.reserve(total);
    for m in &scene.meshes {
        for f in &m.faces {
            let mut t = [0u32; 3];
            for (k, &vi) in f.iter().enumerate() {
                let v = m.vertices.get(vi as usize).ok_or_else(|| {
                    err(format!("triangle {} refers to vertex {vi}, which does not exist", raw.triangles.len()))
                })?;
                // `+ 0.0` makes -0 and 0 one vertex.
                let p = Vec3::new(v[0] as Real + 0.0, v[1] as Real + 0.0, v[2] as Real + 0.0);
                if !p.iter().all(|x| x.is_finite() && x.abs() <= limits::MAX_MAGNITUDE) {
                    return Err(err(format!(
                        "triangle {} has a vertex that is not a finite number of at most {:e}: [{}, {}, {}]",
                        raw.triangles.len(),
                        limits::MAX_MAGNITUDE,
                        v[0],
                        v[1],
                        v[2]
                    )));
                }
                let key = [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()];
                let next = raw.vertices.len() as u32;
                let id = *index.entry(key).or_insert(next);
                if id == next {
                    raw.vertices.push(p);
                }
                t[k] = id;
            }
            raw.triangles.push(t);
        }
    }
    Ok(raw)
}

fn too_many(name: &str, n: usize) -> Error {
    Error::parse(format!("{name}: the mesh has {n} triangles, at most {} allowed", limits::MAX_MESH_TRIANGLES))
}

/// Checks a mesh built in code or read from a file: at least one triangle, indices in
/// range, finite coordinates, no zero-area triangle (twice its area at most `1e-12` of the
/// squared bounding-box diagonal, which also catches repeated vertices).
pub fn validate(raw: &RawMesh, name: &str) -> Result<()> {
    let err = |m: String| Error::parse(format!("{name}: {m}"));
    if raw.triangles.is_empty() {
        return Err(err("the mesh has no triangles".into()));
    }
    if raw.triangles.len() > limits::MAX_MESH_TRIANGLES {
        return Err(too_many(name, raw.triangles.len()));
    }
    if let Some(i) = raw.vertices.iter().position(|p| !p.iter().all(|x| x.is_finite())) {
        return Err(err(format!("vertex {i} is not finite")));
    }
    let (mut lo, mut hi) = (Vec3::repeat(Real::INFINITY), Vec3::repeat(Real::NEG_INFINITY));
    for p in &raw.vertices {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    let diag2 = (hi - lo).norm_squared();
    for (i, t) in raw.triangles.iter().enumerate() {
        let v = |k: usize| {
            raw.vertices.get(t[k] as usize).ok_or_else(|| {
                err(format!("triangle {i} refers to vertex {}, but the mesh has {} vertices", t[k], raw.vertices.len()))
            })
        };
        let (a, b, c) = (v(0)?, v(1)?, v(2)?);
        let twice_area = (b - a).cross(&(c - a)).norm();
        if twice_area.is_nan() || twice_area <= 1e-12 * diag2 {
            return Err(err(format!(
                "triangle {i} is degenerate (zero area): [{}, {}, {}], [{}, {}, {}], [{}, {}, {}]",
                a.x, a.y, a.z, b.x, b.y, b.z, c.x, c.y, c.z
            )));
        }
    }
    Ok(())
}

/// An upper bound on the triangles of an OBJ text, from its face lines (`f a b c d` is
/// `n - 2` triangles), counted without parsing.
fn obj_triangle_bound(bytes: &[u8]) -> usize {
    bytes
        .split(|&b| b == b'\n' || b == b'\r')
        .filter_map(|line| {
            let line = line.trim_ascii_start();
            let rest = line.strip_prefix(b"f")?;
            if !rest.first().is_some_and(|c| c.is_ascii_whitespace()) {
                return None;
            }
            let n = rest.split(|c| c.is_ascii_whitespace()).filter(|t| !t.is_empty()).count();
            Some(n.saturating_sub(2))
        })
        .fold(0usize, |a, b| a.saturating_add(b))
}

/// An upper bound on the triangles of an STL: a binary file's size gives its count
/// (`(len - 84) / 50`); an ASCII file (it starts with `solid` and has facets; mesh-loader
/// reads it as ASCII first) has at most one per `endfacet`.
fn stl_triangle_bound(bytes: &[u8]) -> usize {
    let binary = bytes.len().saturating_sub(84) / 50;
    if bytes.trim_ascii_start().starts_with(b"solid") {
        let ascii = bytes.windows(8).filter(|w| w == b"endfacet").count();
        // A file that starts with `solid` but has no facet is read as binary (mesh-loader
        // falls back to it).
        if ascii > 0 {
            ascii
        } else {
            binary
        }
    } else {
        binary
    }
}
