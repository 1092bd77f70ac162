//! Closed triangle meshes: loading (STL, legacy VTK), transforming, topology checks, and a
//! grid-accelerated index for unsigned distance and inside/outside queries.
//!
//! Units: coordinates are whatever the file holds (pumpsph scenes use metres); every distance
//! returned here is in the same unit as the coordinates.
//!
//! # Formats
//!
//! * **Binary STL**: 80-byte header, little-endian `u32` triangle count `n`, then `n` records of
//!   50 bytes (normal, three vertices as `f32`, attribute `u16`). A file is binary exactly when
//!   its size is `84 + 50 n`, even if its header starts with `solid`.
//! * **ASCII STL**: `solid name` / `facet normal ..` / `outer loop` / `vertex x y z` ... /
//!   `endloop` / `endfacet` / `endsolid`. Several solids in one file are accepted; loops with
//!   more than three vertices are fan-triangulated.
//! * **Legacy VTK** `DATASET POLYDATA`, `ASCII` or `BINARY` (big-endian): `POINTS n float|double`,
//!   then `POLYGONS` and/or `TRIANGLE_STRIPS` in either the legacy `n id id id` connectivity
//!   or the VTK 5.1 `OFFSETS` / `CONNECTIVITY` form. `VERTICES`, `LINES` and `METADATA` are
//!   skipped; parsing stops at `POINT_DATA`, `CELL_DATA` or any other later section.
//!
//! All formats weld vertices whose coordinates are bit-identical (after `-0.0 -> +0.0`), drop
//! triangles that reference the same vertex twice, and drop unreferenced vertices, so that
//! [`TriMesh::open_edges`] sees the topology the file describes.

use pumpsph_core::math::{add3 as add, cross3 as cross, dot3 as dot, norm3 as norm, scale3 as scale, sub3 as sub};
use pumpsph_core::error::{Result, SolverError};
use std::collections::HashMap;
use std::path::Path;

/// A triangle mesh: shared vertices and triangles given as three vertex indices.
///
/// For the inside/outside queries of [`MeshIndex::contains`] the mesh should be closed
/// (every edge shared by exactly two triangles); the orientation of the triangles is not used.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TriMesh {
    /// Vertex positions `[x, y, z]` (length unit of the file, normally m).
    pub vertices: Vec<[f64; 3]>,
    /// Triangles as indices into [`TriMesh::vertices`].
    pub triangles: Vec<[u32; 3]>,
}

impl TriMesh {
    /// The closed, outward-oriented surface of the axis-aligned box `lo`..`hi`: 8 vertices,
    /// 12 triangles.
    pub fn cuboid(lo: [f64; 3], hi: [f64; 3]) -> TriMesh {
        let c = |x: usize, y: usize, z: usize| [[lo[0], hi[0]][x], [lo[1], hi[1]][y], [lo[2], hi[2]][z]];
        let vertices = vec![c(0, 0, 0), c(1, 0, 0), c(1, 1, 0), c(0, 1, 0), c(0, 0, 1), c(1, 0, 1), c(1, 1, 1), c(0, 1, 1)];
        let triangles = vec![
            [0, 3, 2],
            [0, 2, 1],
            [4, 5, 6],
            [4, 6, 7],
            [0, 1, 5],
            [0, 5, 4],
            [1, 2, 6],
            [1, 6, 5],
            [2, 3, 7],
            [2, 7, 6],
            [3, 0, 4],
            [3, 4, 7],
        ];
        TriMesh { vertices, triangles }
    }
    /// Reads a mesh file, choosing the format from its content (`# vtk DataFile` header, binary
    /// STL size `84 + 50 n`, `solid` keyword) and, failing that, from the extension
    /// (`.stl`, `.vtk`).
    ///
    /// # Errors
    /// [`SolverError::Io`] when the file cannot be read, [`SolverError::Mesh`] when it is
    /// malformed, empty or of an unknown format.
    pub fn load(path: &Path) -> Result<TriMesh> {
        let bytes = std::fs::read(path).map_err(|e| SolverError::io(path, e))?;
        Self::from_bytes(&bytes, path)
    }

    /// Parses a mesh held in memory, detecting the format as [`TriMesh::load`] does;
    /// `path_for_errors` is only used in error messages and for the extension hint.
    ///
    /// # Errors
    /// [`SolverError::Mesh`] when the bytes are malformed, empty or of an unknown format.
    pub fn from_bytes(bytes: &[u8], path_for_errors: &Path) -> Result<TriMesh> {
        let path = path_for_errors;
        let head = trim_start(bytes);
        if head.starts_with(b"# vtk DataFile") {
            return Self::from_vtk_bytes(bytes, path);
        }
        if is_binary_stl_size(bytes) || starts_with_keyword(head, b"solid") {
            return Self::from_stl_bytes(bytes, path);
        }
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase());
        match ext.as_deref() {
            Some("stl") => Self::from_stl_bytes(bytes, path),
            Some("vtk") => Self::from_vtk_bytes(bytes, path),
            _ => Err(SolverError::mesh(
                path,
                format!(
                    "unknown mesh format at byte offset 0 ({} bytes): expected binary or ASCII \
                     STL or legacy VTK POLYDATA",
                    bytes.len()
                ),
            )),
        }
    }

    /// Parses an STL file (binary or ASCII) held in memory. The file is binary when its size
    /// is exactly `84 + 50 n` for the count `n` stored at byte 80; otherwise it must be ASCII
    /// starting with `solid`.
    ///
    /// # Errors
    /// [`SolverError::Mesh`] with a byte offset (binary) or line number (ASCII).
    pub fn from_stl_bytes(bytes: &[u8], path_for_errors: &Path) -> Result<TriMesh> {
        let path = path_for_errors;
        if is_binary_stl_size(bytes) {
            return parse_binary_stl(bytes, path);
        }
        if starts_with_keyword(trim_start(bytes), b"solid") {
            return parse_ascii_stl(bytes, path);
        }
        if bytes.len() < 84 {
            return Err(SolverError::mesh(
                path,
                format!(
                    "truncated binary STL: file ends at byte offset {} but the header and \
                     triangle count need 84 bytes",
                    bytes.len()
                ),
            ));
        }
        let n = read_u32_le(bytes, 80).unwrap_or(0) as u64;
        Err(SolverError::mesh(
            path,
            format!(
                "binary STL declares {n} triangles (count at byte offset 80), which needs {} bytes, \
                 but the file has {} bytes",
                84 + 50 * n,
                bytes.len()
            ),
        ))
    }

    /// Parses a legacy VTK `DATASET POLYDATA` file (ASCII or big-endian BINARY) held in memory.
    ///
    /// # Errors
    /// [`SolverError::Mesh`] with a line number (ASCII parts) or byte offset (binary data).
    pub fn from_vtk_bytes(bytes: &[u8], path_for_errors: &Path) -> Result<TriMesh> {
        VtkParser::new(bytes, path_for_errors).parse()
    }

    /// Axis-aligned bounding box `(min, max)` of the vertices. An empty mesh gives
    /// `([+inf; 3], [-inf; 3])`.
    pub fn bounds(&self) -> ([f64; 3], [f64; 3]) {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for v in &self.vertices {
            for a in 0..3 {
                lo[a] = lo[a].min(v[a]);
                hi[a] = hi[a].max(v[a]);
            }
        }
        (lo, hi)
    }

    /// Returns a copy with every vertex mapped as `x' = R_z R_y R_x (scale * x) + translation`:
    /// uniform scaling about the origin, then rotation about the x axis, then y, then z (angles
    /// in degrees, right-handed), then translation. The triangles are unchanged (a negative
    /// `scale` mirrors the mesh through the origin).
    pub fn transformed(
        &self,
        scale: f64,
        rotation_deg_xyz: [f64; 3],
        translation: [f64; 3],
    ) -> TriMesh {
        let r = rotation_matrix(rotation_deg_xyz);
        let vertices = self
            .vertices
            .iter()
            .map(|v| {
                let s = [v[0] * scale, v[1] * scale, v[2] * scale];
                let mut out = [0.0; 3];
                for (i, o) in out.iter_mut().enumerate() {
                    *o = r[i][0] * s[0] + r[i][1] * s[1] + r[i][2] * s[2] + translation[i];
                }
                out
            })
            .collect();
        TriMesh {
            vertices,
            triangles: self.triangles.clone(),
        }
    }

    /// Appends `other` to `self` (its vertices are appended, its indices shifted). Vertices are
    /// not welded across the two meshes.
    pub fn merge(&mut self, other: &TriMesh) {
        let offset = self.vertices.len() as u32;
        self.vertices.extend_from_slice(&other.vertices);
        self.triangles.extend(
            other
                .triangles
                .iter()
                .map(|t| [t[0] + offset, t[1] + offset, t[2] + offset]),
        );
    }

    /// Number of distinct edges (unordered vertex pairs) not shared by exactly two triangles:
    /// boundary edges (one triangle) and non-manifold edges (three or more).
    pub fn open_edges(&self) -> usize {
        let mut edges: Vec<(u32, u32)> = Vec::with_capacity(self.triangles.len() * 3);
        for t in &self.triangles {
            for e in 0..3 {
                let (a, b) = (t[e], t[(e + 1) % 3]);
                edges.push((a.min(b), a.max(b)));
            }
        }
        edges.sort_unstable();
        let mut open = 0;
        let mut i = 0;
        while i < edges.len() {
            let mut j = i + 1;
            while j < edges.len() && edges[j] == edges[i] {
                j += 1;
            }
            if j - i != 2 {
                open += 1;
            }
            i = j;
        }
        open
    }

    /// `true` when every edge is shared by exactly two triangles ([`TriMesh::open_edges`] is 0)
    /// and the mesh is not empty.
    pub fn is_closed(&self) -> bool {
        !self.triangles.is_empty() && self.open_edges() == 0
    }

    /// Total surface area `sum |(b - a) x (c - a)| / 2` (length unit squared).
    pub fn area(&self) -> f64 {
        self.triangles
            .iter()
            .filter_map(|t| self.triangle(t))
            .map(|[a, b, c]| 0.5 * norm(cross(sub(b, a), sub(c, a))))
            .sum()
    }

    /// Builds the acceleration structure for distance and inside/outside queries.
    /// Triangles with an out-of-range index are ignored.
    pub fn index(&self) -> MeshIndex {
        MeshIndex::build(self)
    }

    /// The mesh as an ASCII STL solid named `name` (vertices in full precision, normals left
    /// to the reader, as STL readers recompute them from the winding). Triangles with an
    /// out-of-range index are skipped.
    pub fn to_ascii_stl(&self, name: &str) -> String {
        let mut s = format!("solid {name}\n");
        for t in self.triangles.iter().filter_map(|t| self.triangle(t)) {
            s += "  facet normal 0 0 0\n    outer loop\n";
            for v in t {
                s += &format!("      vertex {:e} {:e} {:e}\n", v[0], v[1], v[2]);
            }
            s += "    endloop\n  endfacet\n";
        }
        s += &format!("endsolid {name}\n");
        s
    }

    /// The corners of triangle `t`; `None` when an index is out of range.
    pub fn triangle(&self, t: &[u32; 3]) -> Option<[[f64; 3]; 3]> {
        Some([
            *self.vertices.get(t[0] as usize)?,
            *self.vertices.get(t[1] as usize)?,
            *self.vertices.get(t[2] as usize)?,
        ])
    }
}

/// `R = R_z(c) R_y(b) R_x(a)` for angles in degrees.
fn rotation_matrix(deg: [f64; 3]) -> [[f64; 3]; 3] {
    let [a, b, c] = deg.map(f64::to_radians);
    let (sa, ca) = a.sin_cos();
    let (sb, cb) = b.sin_cos();
    let (sc, cc) = c.sin_cos();
    let rx = [[1.0, 0.0, 0.0], [0.0, ca, -sa], [0.0, sa, ca]];
    let ry = [[cb, 0.0, sb], [0.0, 1.0, 0.0], [-sb, 0.0, cb]];
    let rz = [[cc, -sc, 0.0], [sc, cc, 0.0], [0.0, 0.0, 1.0]];
    matmul(rz, matmul(ry, rx))
}

fn matmul(a: [[f64; 3]; 3], b: [[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut m = [[0.0; 3]; 3];
    for (i, row) in m.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    m
}

/// Squared distance from `p` to the triangle `abc` (Ericson, *Real-Time Collision Detection*,
/// 5.1.5 `ClosestPtPointTriangle`); exact for degenerate triangles too.
pub(crate) fn point_triangle_dist2(p: [f64; 3], a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> f64 {
    let ab = sub(b, a);
    let ac = sub(c, a);
    let ap = sub(p, a);
    let d1 = dot(ab, ap);
    let d2 = dot(ac, ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return dot(ap, ap);
    }
    let bp = sub(p, b);
    let d3 = dot(ab, bp);
    let d4 = dot(ac, bp);
    if d3 >= 0.0 && d4 <= d3 {
        return dot(bp, bp);
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let den = d1 - d3;
        let v = if den > 0.0 { d1 / den } else { 0.0 };
        let q = add(a, scale(ab, v));
        let d = sub(p, q);
        return dot(d, d);
    }
    let cp = sub(p, c);
    let d5 = dot(ab, cp);
    let d6 = dot(ac, cp);
    if d6 >= 0.0 && d5 <= d6 {
        return dot(cp, cp);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let den = d2 - d6;
        let w = if den > 0.0 { d2 / den } else { 0.0 };
        let q = add(a, scale(ac, w));
        let d = sub(p, q);
        return dot(d, d);
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let den = (d4 - d3) + (d5 - d6);
        let w = if den > 0.0 { (d4 - d3) / den } else { 0.0 };
        let q = add(b, scale(sub(c, b), w));
        let d = sub(p, q);
        return dot(d, d);
    }
    let den = va + vb + vc;
    if den.abs() <= f64::MIN_POSITIVE || !den.is_finite() {
        // Degenerate (collinear) triangle that slipped through the region tests: fall back to
        // the three edges.
        return seg_dist2(p, a, b)
            .min(seg_dist2(p, b, c))
            .min(seg_dist2(p, c, a));
    }
    let v = vb / den;
    let w = vc / den;
    let q = add(a, add(scale(ab, v), scale(ac, w)));
    let d = sub(p, q);
    dot(d, d)
}

fn seg_dist2(p: [f64; 3], a: [f64; 3], b: [f64; 3]) -> f64 {
    let ab = sub(b, a);
    let l2 = dot(ab, ab);
    let t = if l2 > 0.0 {
        (dot(sub(p, a), ab) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let d = sub(p, add(a, scale(ab, t)));
    dot(d, d)
}

// ---------------------------------------------------------------------------------------------
// Parsing helpers shared by the formats
// ---------------------------------------------------------------------------------------------

fn trim_start(b: &[u8]) -> &[u8] {
    let b = b.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(b);
    let n = b.iter().take_while(|c| c.is_ascii_whitespace()).count();
    &b[n..]
}

fn starts_with_keyword(b: &[u8], kw: &[u8]) -> bool {
    b.len() >= kw.len()
        && b[..kw.len()].eq_ignore_ascii_case(kw)
        && b.get(kw.len()).is_none_or(|c| c.is_ascii_whitespace())
}

fn read_u32_le(b: &[u8], at: usize) -> Option<u32> {
    let s = b.get(at..at.checked_add(4)?)?;
    Some(u32::from_le_bytes([s[0], s[1], s[2], s[3]]))
}

fn read_f32_le(b: &[u8], at: usize) -> Option<f32> {
    read_u32_le(b, at).map(f32::from_bits)
}

fn is_binary_stl_size(bytes: &[u8]) -> bool {
    match read_u32_le(bytes, 80) {
        Some(n) => 84 + 50 * (n as u64) == bytes.len() as u64,
        None => false,
    }
}

/// 1-based line number of byte offset `pos`.
fn line_of(bytes: &[u8], pos: usize) -> usize {
    1 + bytes[..pos.min(bytes.len())]
        .iter()
        .filter(|&&c| c == b'\n')
        .count()
}

/// Welds bit-identical vertices, drops index-degenerate triangles and unused vertices, and
/// checks that the result is not empty. `raw_tris` index into `points`, already range-checked.
fn finish_mesh(
    points: &[[f64; 3]],
    raw_tris: &[[u32; 3]],
    end: usize,
    path: &Path,
) -> Result<TriMesh> {
    let mut map: HashMap<[u64; 3], u32> = HashMap::with_capacity(points.len().min(1 << 20));
    // Old point index -> new vertex index, assigned lazily in order of first use.
    let mut remap: Vec<u32> = vec![u32::MAX; points.len()];
    let mut vertices: Vec<[f64; 3]> = Vec::new();
    let mut triangles: Vec<[u32; 3]> = Vec::with_capacity(raw_tris.len());
    for t in raw_tris {
        let mut nt = [0u32; 3];
        for (slot, &old) in nt.iter_mut().zip(t.iter()) {
            let old = old as usize;
            if remap[old] == u32::MAX {
                // `+ 0.0` maps -0.0 to +0.0 so that both weld together.
                let p = points[old].map(|c| c + 0.0);
                let key = p.map(f64::to_bits);
                let next = vertices.len() as u32;
                let id = *map.entry(key).or_insert(next);
                if id == next {
                    vertices.push(p);
                }
                remap[old] = id;
            }
            *slot = remap[old];
        }
        if nt[0] != nt[1] && nt[1] != nt[2] && nt[0] != nt[2] {
            triangles.push(nt);
        }
    }
    if triangles.is_empty() {
        return Err(SolverError::mesh(
            path,
            format!("empty mesh: no non-degenerate triangles (checked to byte offset {end})"),
        ));
    }
    Ok(TriMesh {
        vertices,
        triangles,
    })
}

fn parse_binary_stl(bytes: &[u8], path: &Path) -> Result<TriMesh> {
    let n = read_u32_le(bytes, 80).unwrap_or(0) as usize;
    if n > (u32::MAX / 3) as usize {
        return Err(SolverError::mesh(
            path,
            format!("binary STL declares too many triangles ({n}) at byte offset 80"),
        ));
    }
    if n == 0 {
        return Err(SolverError::mesh(
            path,
            "empty mesh: binary STL declares 0 triangles (byte offset 80)",
        ));
    }
    let mut points = Vec::with_capacity(n * 3);
    let mut tris = Vec::with_capacity(n);
    for t in 0..n {
        let rec = 84 + 50 * t;
        for v in 0..3 {
            let mut p = [0.0f64; 3];
            for (a, c) in p.iter_mut().enumerate() {
                let at = rec + 12 + 12 * v + 4 * a;
                let x = read_f32_le(bytes, at).ok_or_else(|| {
                    SolverError::mesh(path, format!("truncated binary STL at byte offset {at}"))
                })?;
                if !x.is_finite() {
                    return Err(SolverError::mesh(
                        path,
                        format!(
                            "non-finite vertex coordinate {x} in triangle {t} at byte offset {at}"
                        ),
                    ));
                }
                *c = f64::from(x);
            }
            points.push(p);
        }
        let b = (3 * t) as u32;
        tris.push([b, b + 1, b + 2]);
    }
    finish_mesh(&points, &tris, bytes.len(), path)
}

fn parse_ascii_stl(bytes: &[u8], path: &Path) -> Result<TriMesh> {
    // Tokenise with line numbers.
    let mut toks: Vec<(&[u8], usize)> = Vec::new();
    for (ln, line) in bytes.split(|&c| c == b'\n').enumerate() {
        for tok in line
            .split(|c| c.is_ascii_whitespace())
            .filter(|t| !t.is_empty())
        {
            toks.push((tok, ln + 1));
        }
    }
    let err = |line: usize, msg: String| SolverError::mesh(path, format!("line {line}: {msg}"));
    let last_line = line_of(bytes, bytes.len());
    let mut points: Vec<[f64; 3]> = Vec::new();
    let mut tris: Vec<[u32; 3]> = Vec::new();
    let mut i = 0;
    let kw = |i: usize, k: &[u8]| toks.get(i).is_some_and(|t| t.0.eq_ignore_ascii_case(k));
    let line_at = |i: usize| toks.get(i).map_or(last_line, |t| t.1);
    while i < toks.len() {
        if !kw(i, b"solid") {
            return Err(err(
                line_at(i),
                format!("expected `solid`, found `{}`", show(toks[i].0)),
            ));
        }
        // The solid's name is the rest of its line.
        let solid_line = toks[i].1;
        i += 1;
        while i < toks.len() && toks[i].1 == solid_line {
            i += 1;
        }
        loop {
            if kw(i, b"endsolid") {
                let l = toks[i].1;
                i += 1;
                while i < toks.len() && toks[i].1 == l {
                    i += 1;
                }
                break;
            }
            if !kw(i, b"facet") {
                let found = toks
                    .get(i)
                    .map_or("end of file".to_string(), |t| format!("`{}`", show(t.0)));
                return Err(err(
                    line_at(i),
                    format!("expected `facet` or `endsolid`, found {found}"),
                ));
            }
            i += 1;
            if kw(i, b"normal") {
                i += 4; // `normal nx ny nz`; the stored normal is not used
            }
            if !(kw(i, b"outer") && kw(i + 1, b"loop")) {
                return Err(err(line_at(i), "expected `outer loop`".into()));
            }
            i += 2;
            let first = points.len();
            while kw(i, b"vertex") {
                let mut p = [0.0; 3];
                for (a, c) in p.iter_mut().enumerate() {
                    let t = toks
                        .get(i + 1 + a)
                        .ok_or_else(|| err(last_line, "truncated vertex".into()))?;
                    let x = parse_f64(t.0)
                        .ok_or_else(|| err(t.1, format!("bad number `{}`", show(t.0))))?;
                    if !x.is_finite() {
                        return Err(err(
                            t.1,
                            format!("non-finite vertex coordinate `{}`", show(t.0)),
                        ));
                    }
                    *c = x;
                }
                points.push(p);
                i += 4;
            }
            let nv = points.len() - first;
            if nv < 3 {
                return Err(err(
                    line_at(i),
                    format!("facet has {nv} vertices, need at least 3"),
                ));
            }
            if points.len() > u32::MAX as usize {
                return Err(err(line_at(i), "too many vertices".into()));
            }
            for k in 1..nv - 1 {
                tris.push([first as u32, (first + k) as u32, (first + k + 1) as u32]);
            }
            if !kw(i, b"endloop") {
                return Err(err(line_at(i), "expected `vertex` or `endloop`".into()));
            }
            if !kw(i + 1, b"endfacet") {
                return Err(err(line_at(i + 1), "expected `endfacet`".into()));
            }
            i += 2;
        }
    }
    if tris.is_empty() {
        return Err(err(last_line, "empty mesh: ASCII STL has no facets".into()));
    }
    finish_mesh(&points, &tris, bytes.len(), path)
}

fn parse_f64(t: &[u8]) -> Option<f64> {
    std::str::from_utf8(t).ok()?.parse::<f64>().ok()
}

fn parse_i64(t: &[u8]) -> Option<i64> {
    std::str::from_utf8(t).ok()?.parse::<i64>().ok()
}

/// A token for an error message: lossy UTF-8, at most 40 characters.
fn show(t: &[u8]) -> String {
    String::from_utf8_lossy(t).chars().take(40).collect()
}

// ---------------------------------------------------------------------------------------------
// Legacy VTK
// ---------------------------------------------------------------------------------------------

#[derive(Clone, Copy, PartialEq)]
enum Num {
    F32,
    F64,
    I32,
    I64,
}

impl Num {
    fn size(self) -> usize {
        match self {
            Num::F32 | Num::I32 => 4,
            Num::F64 | Num::I64 => 8,
        }
    }
    fn parse_float_type(t: &[u8]) -> Option<Num> {
        match t.to_ascii_lowercase().as_slice() {
            b"float" | b"vtktypefloat32" => Some(Num::F32),
            b"double" | b"vtktypefloat64" => Some(Num::F64),
            _ => None,
        }
    }
    fn parse_int_type(t: &[u8]) -> Option<Num> {
        match t.to_ascii_lowercase().as_slice() {
            b"int" | b"vtktypeint32" | b"unsigned_int" | b"vtktypeuint32" => Some(Num::I32),
            b"long" | b"vtktypeint64" | b"unsigned_long" | b"vtktypeuint64" | b"vtkidtype" => {
                Some(Num::I64)
            }
            _ => None,
        }
    }
}

struct VtkParser<'a> {
    b: &'a [u8],
    pos: usize,
    binary: bool,
    path: &'a Path,
}

impl<'a> VtkParser<'a> {
    fn new(b: &'a [u8], path: &'a Path) -> Self {
        VtkParser {
            b,
            pos: 0,
            binary: false,
            path,
        }
    }

    fn err_at(&self, pos: usize, msg: impl std::fmt::Display) -> SolverError {
        SolverError::mesh(
            self.path,
            format!("line {} (byte offset {pos}): {msg}", line_of(self.b, pos)),
        )
    }

    fn err_bin(&self, pos: usize, msg: impl std::fmt::Display) -> SolverError {
        SolverError::mesh(self.path, format!("byte offset {pos}: {msg}"))
    }

    /// The next line (without `\r\n`), advancing past it.
    fn line(&mut self) -> Option<&'a [u8]> {
        if self.pos >= self.b.len() {
            return None;
        }
        let rest = &self.b[self.pos..];
        let n = rest.iter().position(|&c| c == b'\n').unwrap_or(rest.len());
        self.pos += (n + 1).min(rest.len());
        let l = &rest[..n];
        Some(l.strip_suffix(b"\r").unwrap_or(l))
    }

    fn skip_ws(&mut self) {
        while self.pos < self.b.len() && self.b[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
    }

    /// The next whitespace-separated token and its start offset.
    fn token(&mut self) -> Option<(&'a [u8], usize)> {
        self.skip_ws();
        let start = self.pos;
        while self.pos < self.b.len() && !self.b[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        (self.pos > start).then(|| (&self.b[start..self.pos], start))
    }

    fn expect_token(&mut self, what: &str) -> Result<(&'a [u8], usize)> {
        let here = self.pos;
        self.token().ok_or_else(|| {
            self.err_at(
                here.min(self.b.len()),
                format!("unexpected end of file, expected {what}"),
            )
        })
    }

    fn count(&mut self, what: &str) -> Result<usize> {
        let (t, at) = self.expect_token(what)?;
        parse_i64(t)
            .filter(|&v| v >= 0)
            .and_then(|v| usize::try_from(v).ok())
            .ok_or_else(|| self.err_at(at, format!("bad {what} `{}`", show(t))))
    }

    /// After a keyword line in a binary file the data starts right after the newline.
    fn end_of_header_line(&mut self) {
        while self.pos < self.b.len() && self.b[self.pos] != b'\n' {
            self.pos += 1;
        }
        self.pos = (self.pos + 1).min(self.b.len());
    }

    /// Reads `n` numbers of type `ty` (ASCII tokens or big-endian binary) as f64. In a binary
    /// file the cursor must stand at the first data byte (see `end_of_header_line`).
    fn numbers(&mut self, n: usize, ty: Num, what: &str) -> Result<Vec<f64>> {
        if self.binary {
            let start = self.pos;
            let need = n
                .checked_mul(ty.size())
                .filter(|&s| s <= self.b.len() - start)
                .ok_or_else(|| {
                    self.err_bin(
                        start,
                        format!(
                            "truncated binary {what}: need {n} values of {} bytes, only {} bytes left",
                            ty.size(),
                            self.b.len() - start
                        ),
                    )
                })?;
            let data = &self.b[start..start + need];
            let out = data
                .chunks_exact(ty.size())
                .map(|c| match ty {
                    Num::F32 => f64::from(f32::from_be_bytes([c[0], c[1], c[2], c[3]])),
                    Num::I32 => f64::from(i32::from_be_bytes([c[0], c[1], c[2], c[3]])),
                    Num::F64 => {
                        f64::from_be_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]])
                    }
                    Num::I64 => {
                        i64::from_be_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]) as f64
                    }
                })
                .collect();
            self.pos = start + need;
            Ok(out)
        } else {
            // Each ASCII value needs at least two bytes (digit + separator).
            let mut out = Vec::with_capacity(n.min((self.b.len() - self.pos) / 2 + 1));
            for _ in 0..n {
                let (t, at) = self.expect_token(what)?;
                let v = parse_f64(t).ok_or_else(|| {
                    self.err_at(at, format!("bad number `{}` in {what}", show(t)))
                })?;
                if matches!(ty, Num::I32 | Num::I64) && v.fract() != 0.0 {
                    return Err(self.err_at(at, format!("non-integer `{}` in {what}", show(t))));
                }
                out.push(v);
            }
            Ok(out)
        }
    }

    fn peek_keyword(&mut self, kw: &[u8]) -> bool {
        let save = self.pos;
        let found = self
            .token()
            .is_some_and(|(t, _)| t.eq_ignore_ascii_case(kw));
        self.pos = save;
        found
    }

    fn parse(mut self) -> Result<TriMesh> {
        let l1 = self.line().unwrap_or_default();
        if !trim_start(l1).starts_with(b"# vtk DataFile") {
            return Err(self.err_at(
                0,
                "not a legacy VTK file (missing `# vtk DataFile Version` header)",
            ));
        }
        let _title = self.line();
        let fmt_pos = self.pos;
        let fmt = self.line().map(|l| l.trim_ascii().to_ascii_uppercase());
        self.binary = match fmt.as_deref() {
            Some(b"ASCII") => false,
            Some(b"BINARY") => true,
            _ => return Err(self.err_at(fmt_pos, "expected `ASCII` or `BINARY` on line 3")),
        };
        let (t, at) = self.expect_token("DATASET")?;
        if !t.eq_ignore_ascii_case(b"DATASET") {
            return Err(self.err_at(at, format!("expected `DATASET`, found `{}`", show(t))));
        }
        let (t, at) = self.expect_token("dataset type")?;
        if !t.eq_ignore_ascii_case(b"POLYDATA") {
            return Err(self.err_at(
                at,
                format!("unsupported dataset type `{}` (only POLYDATA)", show(t)),
            ));
        }

        let mut points: Option<Vec<[f64; 3]>> = None;
        let mut tris: Vec<[u32; 3]> = Vec::new();
        while let Some((kw, at)) = self.token() {
            let kwu = kw.to_ascii_uppercase();
            match kwu.as_slice() {
                b"POINTS" => {
                    if points.is_some() {
                        return Err(self.err_at(at, "second POINTS section"));
                    }
                    let n = self.count("point count")?;
                    if n > u32::MAX as usize {
                        return Err(self.err_at(at, format!("too many points ({n})")));
                    }
                    let (t, tat) = self.expect_token("point data type")?;
                    let ty = Num::parse_float_type(t).ok_or_else(|| {
                        self.err_at(
                            tat,
                            format!("unsupported POINTS type `{}` (float or double)", show(t)),
                        )
                    })?;
                    if self.binary {
                        self.end_of_header_line();
                    }
                    let data_pos = self.pos;
                    let v = self.numbers(n.saturating_mul(3), ty, "POINTS")?;
                    let mut pts = Vec::with_capacity(n);
                    for (i, c) in v.chunks_exact(3).enumerate() {
                        if c.iter().any(|x| !x.is_finite()) {
                            let msg = format!("non-finite coordinate in point {i}");
                            return Err(if self.binary {
                                self.err_bin(data_pos + i * 3 * ty.size(), msg)
                            } else {
                                self.err_at(data_pos, msg)
                            });
                        }
                        pts.push([c[0], c[1], c[2]]);
                    }
                    points = Some(pts);
                }
                b"METADATA" => {
                    // Skip until an empty line.
                    self.end_of_header_line();
                    while let Some(l) = self.line() {
                        if l.trim_ascii().is_empty() {
                            break;
                        }
                    }
                }
                b"POLYGONS" | b"TRIANGLE_STRIPS" | b"VERTICES" | b"LINES" => {
                    let a = self.count("cell count")?;
                    let size = self.count("cell list size")?;
                    let cells = self.cells(a, size, at)?;
                    let Some(pts) = points.as_ref() else {
                        if matches!(kwu.as_slice(), b"POLYGONS" | b"TRIANGLE_STRIPS") {
                            return Err(self.err_at(at, "cells before POINTS"));
                        }
                        continue;
                    };
                    let npts = pts.len();
                    for (ci, (cell, cpos)) in cells.iter().enumerate() {
                        if let Some(&bad) = cell.iter().find(|&&id| id >= npts as u64) {
                            return Err(self.err_at(
                                *cpos,
                                format!(
                                    "{} cell {ci}: point index {bad} out of range (0..{npts})",
                                    show(kw)
                                ),
                            ));
                        }
                        match kwu.as_slice() {
                            b"POLYGONS" => {
                                if cell.len() < 3 {
                                    return Err(self.err_at(
                                        *cpos,
                                        format!(
                                            "polygon {ci} has {} vertices, need at least 3",
                                            cell.len()
                                        ),
                                    ));
                                }
                                for k in 1..cell.len() - 1 {
                                    tris.push([cell[0] as u32, cell[k] as u32, cell[k + 1] as u32]);
                                }
                            }
                            b"TRIANGLE_STRIPS" => {
                                for k in 0..cell.len().saturating_sub(2) {
                                    let (x, y, z) =
                                        (cell[k] as u32, cell[k + 1] as u32, cell[k + 2] as u32);
                                    tris.push(if k % 2 == 0 { [x, y, z] } else { [y, x, z] });
                                }
                            }
                            _ => {}
                        }
                    }
                }
                _ => {
                    if points.is_some() && !tris.is_empty() {
                        break; // POINT_DATA, CELL_DATA, FIELD, ...: attributes are ignored
                    }
                    return Err(self.err_at(
                        at,
                        format!("unsupported or unexpected section `{}`", show(kw)),
                    ));
                }
            }
        }
        let pts = points.ok_or_else(|| self.err_at(self.b.len(), "no POINTS section"))?;
        if tris.is_empty() {
            return Err(self.err_at(self.b.len(), "empty mesh: no POLYGONS or TRIANGLE_STRIPS"));
        }
        finish_mesh(&pts, &tris, self.b.len(), self.path)
    }

    /// Reads a cell section after `KEYWORD a size`; returns each cell's point ids with the
    /// byte offset used for error messages.
    fn cells(&mut self, a: usize, size: usize, kw_pos: usize) -> Result<Vec<(Vec<u64>, usize)>> {
        let new_form = if self.binary {
            self.end_of_header_line();
            let save = self.pos;
            self.skip_ws();
            let f = self.b[self.pos..].starts_with(b"OFFSETS");
            self.pos = if f { self.pos } else { save };
            f
        } else {
            self.peek_keyword(b"OFFSETS")
        };
        let to_id =
            |v: f64| -> Option<u64> { (v >= 0.0 && v <= u32::MAX as f64).then_some(v as u64) };
        let mut cells = Vec::new();
        if new_form {
            // VTK 5.1: `a` offsets, `size` connectivity entries.
            let (_, _) = self.expect_token("OFFSETS")?;
            let (t, tat) = self.expect_token("offsets type")?;
            let ty = Num::parse_int_type(t).ok_or_else(|| {
                self.err_at(tat, format!("unsupported offsets type `{}`", show(t)))
            })?;
            if self.binary {
                self.end_of_header_line();
            }
            let opos = self.pos;
            let offsets = self.numbers(a, ty, "OFFSETS")?;
            let (t, cat) = self.expect_token("CONNECTIVITY")?;
            if !t.eq_ignore_ascii_case(b"CONNECTIVITY") {
                return Err(
                    self.err_at(cat, format!("expected `CONNECTIVITY`, found `{}`", show(t)))
                );
            }
            let (t, tat) = self.expect_token("connectivity type")?;
            let ty = Num::parse_int_type(t).ok_or_else(|| {
                self.err_at(tat, format!("unsupported connectivity type `{}`", show(t)))
            })?;
            if self.binary {
                self.end_of_header_line();
            }
            let cpos = self.pos;
            let conn = self.numbers(size, ty, "CONNECTIVITY")?;
            let conn: Vec<u64> = conn
                .iter()
                .map(|&v| {
                    to_id(v).ok_or_else(|| {
                        self.err_at(cpos, format!("bad point index {v} in CONNECTIVITY"))
                    })
                })
                .collect::<Result<_>>()?;
            if a == 0 {
                return Ok(cells);
            }
            if offsets[0] != 0.0 || offsets[a - 1] != size as f64 {
                return Err(self.err_at(opos, format!("OFFSETS must start at 0 and end at {size}")));
            }
            for w in offsets.windows(2) {
                if !(w[1] >= w[0] && w[1] <= size as f64) {
                    return Err(self.err_at(opos, "OFFSETS are not non-decreasing"));
                }
                cells.push((conn[w[0] as usize..w[1] as usize].to_vec(), cpos));
            }
        } else {
            let pos = self.pos;
            let v = self.numbers(size, Num::I32, "cell list")?;
            let mut i = 0;
            for c in 0..a {
                let n = v.get(i).copied().ok_or_else(|| {
                    self.err_at(
                        kw_pos,
                        format!("cell list of size {size} ends before cell {c} of {a}"),
                    )
                })?;
                let n = to_id(n).map(|n| n as usize).ok_or_else(|| {
                    self.err_at(kw_pos, format!("bad vertex count {n} in cell {c}"))
                })?;
                let ids = v.get(i + 1..i + 1 + n).ok_or_else(|| {
                    self.err_at(
                        kw_pos,
                        format!("cell {c} with {n} vertices overruns the cell list of size {size}"),
                    )
                })?;
                let ids: Vec<u64> = ids
                    .iter()
                    .map(|&x| {
                        to_id(x).ok_or_else(|| {
                            self.err_at(kw_pos, format!("bad point index {x} in cell {c}"))
                        })
                    })
                    .collect::<Result<_>>()?;
                cells.push((ids, if self.binary { pos } else { kw_pos }));
                i += 1 + n;
            }
            if i != size {
                return Err(self.err_at(
                    kw_pos,
                    format!(
                        "cell list size {size} does not match the {i} values used by {a} cells"
                    ),
                ));
            }
        }
        Ok(cells)
    }
}

// ---------------------------------------------------------------------------------------------
// Acceleration structure
// ---------------------------------------------------------------------------------------------

/// A uniform grid over the mesh's triangles for fast unsigned-distance and inside/outside
/// queries. Each cell lists the triangles whose plane crosses it within their bounding box.
///
/// Built by [`TriMesh::index`]; it copies the triangle coordinates, so it does not borrow the
/// mesh. Cost: about `16 n` cells for `n` triangles; a distance query near the surface visits a
/// few cells, an inside query walks three grid rows.
#[derive(Debug, Clone)]
pub struct MeshIndex {
    tris: Vec<[[f64; 3]; 3]>,
    /// Bounding box `[min, max]` of each triangle.
    boxes: Vec<[[f64; 3]; 2]>,
    /// Lower corner of the grid.
    lo: [f64; 3],
    /// Cell edge length.
    h: f64,
    n: [usize; 3],
    /// CSR: triangles of cell `c` are `items[start[c]..start[c + 1]]`.
    start: Vec<u32>,
    items: Vec<u32>,
}

/// Grid cells per triangle (over the mesh's bounding box).
const CELLS_PER_TRIANGLE: usize = 16;

impl MeshIndex {
    fn build(mesh: &TriMesh) -> MeshIndex {
        let tris: Vec<[[f64; 3]; 3]> = mesh
            .triangles
            .iter()
            .filter_map(|t| mesh.triangle(t))
            .collect();
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for t in &tris {
            for v in t {
                for a in 0..3 {
                    lo[a] = lo[a].min(v[a]);
                    hi[a] = hi[a].max(v[a]);
                }
            }
        }
        if tris.is_empty() {
            return MeshIndex {
                tris,
                boxes: Vec::new(),
                lo: [0.0; 3],
                h: 1.0,
                n: [1, 1, 1],
                start: vec![0, 0],
                items: Vec::new(),
            };
        }
        let ext = [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]];
        let diag = norm(ext).max(f64::MIN_POSITIVE);
        // Pad so that no vertex sits on the outer faces.
        let pad = 1e-6 * diag;
        for a in 0..3 {
            lo[a] -= pad;
            hi[a] += pad;
        }
        let ext = [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]];
        let target = (CELLS_PER_TRIANGLE * tris.len()).clamp(1, 1 << 24) as f64;
        // Flat meshes: treat tiny extents as one cell thick.
        let floor_ext = diag / 1e3;
        let vol: f64 = ext.iter().map(|&e| e.max(floor_ext)).product();
        let mut h = (vol / target).cbrt();
        // Also do not let the cells get much smaller than the triangles' typical size / 2 for
        // very non-uniform meshes (keeps the per-triangle cell lists short).
        let mean_edge: f64 =
            tris.iter().map(|t| norm(sub(t[1], t[0]))).sum::<f64>() / tris.len() as f64;
        h = h.max(0.25 * mean_edge).max(f64::MIN_POSITIVE);
        let n = ext.map(|e| ((e / h).ceil() as usize).clamp(1, 1 << 10));
        let h = (0..3).map(|a| ext[a] / n[a] as f64).fold(0.0f64, f64::max);
        let ncell = n[0] * n[1] * n[2];

        let boxes = tris
            .iter()
            .map(|t| {
                let mut b = [t[0], t[0]];
                for v in &t[1..] {
                    for a in 0..3 {
                        b[0][a] = b[0][a].min(v[a]);
                        b[1][a] = b[1][a].max(v[a]);
                    }
                }
                b
            })
            .collect();
        let mut idx = MeshIndex {
            tris,
            boxes,
            lo,
            h,
            n,
            start: Vec::new(),
            items: Vec::new(),
        };
        // Two passes (count, fill) over the cells each triangle touches.
        let mut count = vec![0u32; ncell + 1];
        idx.for_each_cell_of_triangles(|c, _| count[c] += 1);
        let mut start = vec![0u32; ncell + 1];
        let mut acc = 0u32;
        for c in 0..ncell {
            start[c] = acc;
            acc += count[c];
        }
        start[ncell] = acc;
        let mut fill = start.clone();
        let mut items = vec![0u32; acc as usize];
        idx.for_each_cell_of_triangles(|c, t| {
            items[fill[c] as usize] = t;
            fill[c] += 1;
        });
        idx.start = start;
        idx.items = items;
        idx
    }

    /// Calls `f(cell, triangle)` for every cell inside a triangle's bounding box whose box
    /// (slightly enlarged) is crossed by the triangle's plane.
    fn for_each_cell_of_triangles(&self, mut f: impl FnMut(usize, u32)) {
        let h = self.h;
        let eps = 1e-9 * h;
        for (ti, t) in self.tris.iter().enumerate() {
            let mut c0 = [0usize; 3];
            let mut c1 = [0usize; 3];
            for a in 0..3 {
                let mn = t[0][a].min(t[1][a]).min(t[2][a]);
                let mx = t[0][a].max(t[1][a]).max(t[2][a]);
                c0[a] = self.cell_coord(mn - eps, a);
                c1[a] = self.cell_coord(mx + eps, a);
            }
            let nrm = cross(sub(t[1], t[0]), sub(t[2], t[0]));
            let d0 = dot(nrm, t[0]);
            // Half-extent projection of a cell onto the normal, enlarged a little.
            let r =
                0.5 * (h + 2.0 * eps) * (nrm[0].abs() + nrm[1].abs() + nrm[2].abs()) * (1.0 + 1e-9);
            for i in c0[0]..=c1[0] {
                for j in c0[1]..=c1[1] {
                    for k in c0[2]..=c1[2] {
                        let centre = [
                            self.lo[0] + (i as f64 + 0.5) * h,
                            self.lo[1] + (j as f64 + 0.5) * h,
                            self.lo[2] + (k as f64 + 0.5) * h,
                        ];
                        if (dot(nrm, centre) - d0).abs() <= r {
                            f(self.cell_id(i, j, k), ti as u32);
                        }
                    }
                }
            }
        }
    }

    fn cell_coord(&self, x: f64, a: usize) -> usize {
        let c = ((x - self.lo[a]) / self.h).floor();
        if c.is_nan() || c <= 0.0 {
            0
        } else {
            (c as usize).min(self.n[a] - 1)
        }
    }

    fn cell_id(&self, i: usize, j: usize, k: usize) -> usize {
        (i * self.n[1] + j) * self.n[2] + k
    }

    fn cell(&self, c: usize) -> &[u32] {
        &self.items[self.start[c] as usize..self.start[c + 1] as usize]
    }

    /// Number of indexed triangles.
    pub fn triangle_count(&self) -> usize {
        self.tris.len()
    }

    /// Unsigned distance from `p` to the surface: `min over triangles of |p - closest point|`
    /// (exact point-triangle distance). `f64::INFINITY` for an empty mesh or non-finite `p`.
    pub fn distance(&self, p: [f64; 3]) -> f64 {
        self.search(p, f64::INFINITY, false)
    }

    /// Like [`MeshIndex::distance`] but stops searching beyond `cap`: returns the exact
    /// distance when it is `<= cap`, otherwise `f64::INFINITY`. Much cheaper far from the
    /// surface.
    pub fn distance_capped(&self, p: [f64; 3], cap: f64) -> f64 {
        let d = self.search(p, cap, false);
        if d <= cap {
            d
        } else {
            f64::INFINITY
        }
    }

    /// `true` when some point of the surface is strictly closer than `r` to `p`.
    pub fn is_nearer_than(&self, p: [f64; 3], r: f64) -> bool {
        r > 0.0 && self.search(p, r, true) < r
    }

    /// Distance from coordinate `x` to the interval of cell `c` along axis `a`.
    fn gap(&self, x: f64, a: usize, c: usize) -> f64 {
        let lo = self.lo[a] + c as f64 * self.h;
        (lo - x).max(x - (lo + self.h)).max(0.0)
    }

    /// Ring search over grid cells around `p`, skipping cells and triangle boxes farther than
    /// the best distance so far. Returns the minimum distance found, which is exact whenever
    /// it is `<= cap`. With `first`, returns as soon as a distance `< cap` is found.
    fn search(&self, p: [f64; 3], cap: f64, first: bool) -> f64 {
        if self.tris.is_empty() || p.iter().any(|x| !x.is_finite()) {
            return f64::INFINITY;
        }
        let c = [
            self.cell_coord(p[0], 0),
            self.cell_coord(p[1], 1),
            self.cell_coord(p[2], 2),
        ];
        let cap2 = if cap.is_finite() {
            cap * cap
        } else {
            f64::INFINITY
        };
        let mut best2 = f64::INFINITY;
        let maxr = self.n.iter().copied().max().unwrap_or(1);
        for r in 0..=maxr {
            let limit2 = best2.min(cap2 * (1.0 + 1e-12));
            // Visit the cells at Chebyshev distance exactly r from c.
            let lo = [0, 1, 2].map(|a| c[a].saturating_sub(r));
            let hi = [0, 1, 2].map(|a| (c[a] + r).min(self.n[a] - 1));
            for i in lo[0]..=hi[0] {
                let gi = self.gap(p[0], 0, i);
                if gi * gi > best2.min(limit2) {
                    continue;
                }
                for j in lo[1]..=hi[1] {
                    let gj = self.gap(p[1], 1, j);
                    let gij = gi * gi + gj * gj;
                    if gij > best2.min(limit2) {
                        continue;
                    }
                    let edge_ij = i.abs_diff(c[0]) == r || j.abs_diff(c[1]) == r;
                    let mut k = lo[2];
                    while k <= hi[2] {
                        if !(edge_ij || k.abs_diff(c[2]) == r) {
                            // Jump to the far side of the ring in k.
                            k = if c[2] + r <= hi[2] && k < c[2] + r {
                                c[2] + r
                            } else {
                                hi[2] + 1
                            };
                            continue;
                        }
                        let gk = self.gap(p[2], 2, k);
                        if gij + gk * gk <= best2.min(limit2) {
                            for &t in self.cell(self.cell_id(i, j, k)) {
                                let bx = &self.boxes[t as usize];
                                let mut b2 = 0.0;
                                for a in 0..3 {
                                    let g = (bx[0][a] - p[a]).max(p[a] - bx[1][a]).max(0.0);
                                    b2 += g * g;
                                }
                                if b2 >= best2 {
                                    continue;
                                }
                                let [ta, tb, tc] = self.tris[t as usize];
                                let d2 = point_triangle_dist2(p, ta, tb, tc);
                                if d2 < best2 {
                                    best2 = d2;
                                    if first && best2 < cap2 {
                                        return best2.sqrt();
                                    }
                                }
                            }
                        }
                        k += 1;
                    }
                }
            }
            // Lower bound on the distance to any cell outside the box lo..hi: along each axis,
            // the distance from p to each box face that is not the grid's outer face.
            let mut bound = f64::INFINITY;
            let mut covered = true;
            for a in 0..3 {
                if lo[a] > 0 {
                    covered = false;
                    let face = self.lo[a] + lo[a] as f64 * self.h;
                    bound = bound.min((p[a] - face).max(0.0));
                }
                if hi[a] < self.n[a] - 1 {
                    covered = false;
                    let face = self.lo[a] + (hi[a] + 1) as f64 * self.h;
                    bound = bound.min((face - p[a]).max(0.0));
                }
            }
            if covered || best2 <= bound * bound || bound * bound > cap2 {
                break;
            }
        }
        best2.sqrt()
    }

    /// `true` when `p` is inside the closed surface. Axis-aligned rays are cast from `p` along
    /// x, y and z (each towards the nearer side of the grid); each counts its crossings with a
    /// consistent edge rule (a ray through an edge or vertex shared by several triangles counts
    /// one crossing), and the majority of the three parities decides, which also tolerates
    /// small holes in a nearly closed mesh. Points on the surface may go either way.
    pub fn contains(&self, p: [f64; 3]) -> bool {
        if self.tris.is_empty() || p.iter().any(|x| !x.is_finite()) {
            return false;
        }
        let mut votes = 0;
        for axis in 0..3 {
            if self.ray_parity(axis, p) {
                votes += 1;
            }
            if votes >= 2 || (axis == 1 && votes == 0) {
                break;
            }
        }
        votes >= 2
    }

    /// Parity of the number of surface crossings of the half-line from `p` along `axis`,
    /// walking towards the nearer end of the grid.
    fn ray_parity(&self, axis: usize, p: [f64; 3]) -> bool {
        let c0 = self.cell_coord(p[axis], axis);
        let last = self.n[axis] - 1;
        let mut n = 0usize;
        if c0 >= last - c0 {
            self.walk_row(axis, p, c0, last, |x| n += usize::from(x > p[axis]));
        } else {
            self.walk_row(axis, p, 0, c0, |x| n += usize::from(x < p[axis]));
        }
        n % 2 == 1
    }

    /// Appends to `out` the coordinates (along `axis`, 0 = x, 1 = y, 2 = z) where the line
    /// through `p` parallel to that axis crosses the surface, sorted ascending. A line through
    /// an edge or vertex shared by several triangles reports that crossing once, with a rule
    /// that is consistent between neighbouring triangles; a line touching the surface
    /// tangentially may report zero or two crossings there. The inside of a closed mesh along the
    /// line is the union of the intervals `[out[0], out[1]], [out[2], out[3]], ...`.
    pub fn row_crossings(&self, axis: usize, p: [f64; 3], out: &mut Vec<f64>) {
        let axis = axis.min(2);
        if self.tris.is_empty() {
            return;
        }
        let begin = out.len();
        self.walk_row(axis, p, 0, self.n[axis] - 1, |x| out.push(x));
        out[begin..].sort_unstable_by(f64::total_cmp);
    }

    /// Calls `f(x)` for each crossing of the axis-parallel line through `p` with the surface
    /// in grid cells `c_from..=c_to` along `axis`.
    fn walk_row(
        &self,
        axis: usize,
        p: [f64; 3],
        c_from: usize,
        c_to: usize,
        mut f: impl FnMut(f64),
    ) {
        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
        if self.tris.is_empty() || !p[u].is_finite() || !p[v].is_finite() {
            return;
        }
        // Outside the grid across the line: no triangle.
        for &b in &[u, v] {
            if p[b] < self.lo[b] || p[b] > self.lo[b] + self.n[b] as f64 * self.h {
                return;
            }
        }
        let cu = self.cell_coord(p[u], u);
        let cv = self.cell_coord(p[v], v);
        let q = [p[u], p[v]];
        for ca in c_from..=c_to.min(self.n[axis] - 1) {
            let mut cidx = [0usize; 3];
            cidx[axis] = ca;
            cidx[u] = cu;
            cidx[v] = cv;
            for &t in self.cell(self.cell_id(cidx[0], cidx[1], cidx[2])) {
                let bx = &self.boxes[t as usize];
                if q[0] < bx[0][u] || q[0] > bx[1][u] || q[1] < bx[0][v] || q[1] > bx[1][v] {
                    continue;
                }
                if let Some(x) = ray_hit(&self.tris[t as usize], axis, u, v, q) {
                    // Count a triangle only in the cell holding its crossing point, so that
                    // triangles listed in several cells of the row count once.
                    if self.cell_coord(x, axis) == ca {
                        f(x);
                    }
                }
            }
        }
    }
}

/// Signed 2D orientation `(b - a) x (p - a)`, evaluated with the end points in a canonical
/// (lexicographic) order so that both triangles sharing an edge get bit-identical values.
fn orient_canonical(a: [f64; 2], b: [f64; 2], p: [f64; 2]) -> f64 {
    let (x, y, s) = if (a[0], a[1]) <= (b[0], b[1]) {
        (a, b, 1.0)
    } else {
        (b, a, -1.0)
    };
    s * ((y[0] - x[0]) * (p[1] - x[1]) - (y[1] - x[1]) * (p[0] - x[0]))
}

/// Tie-break for a point exactly on the directed edge `a -> b` (triangle on its left):
/// antisymmetric, so exactly one of the two triangles sharing an edge claims the point.
fn edge_owns(a: [f64; 2], b: [f64; 2]) -> bool {
    b[1] > a[1] || (b[1] == a[1] && b[0] < a[0])
}

/// Where the line `{ (u, v) = q }` parallel to `axis` crosses triangle `tri`, if it does (with
/// the half-open edge rule); returns the coordinate along `axis`.
fn ray_hit(tri: &[[f64; 3]; 3], axis: usize, u: usize, v: usize, q: [f64; 2]) -> Option<f64> {
    let p2 = [
        [tri[0][u], tri[0][v]],
        [tri[1][u], tri[1][v]],
        [tri[2][u], tri[2][v]],
    ];
    // Orientation of the projected triangle; zero area projects to a segment and never counts.
    let e = [
        orient_canonical(p2[1], p2[2], q), // opposite vertex 0
        orient_canonical(p2[2], p2[0], q), // opposite vertex 1
        orient_canonical(p2[0], p2[1], q), // opposite vertex 2
    ];
    let area = (p2[1][0] - p2[0][0]) * (p2[2][1] - p2[0][1])
        - (p2[1][1] - p2[0][1]) * (p2[2][0] - p2[0][0]);
    if area == 0.0 || !area.is_finite() {
        return None;
    }
    let sgn = area.signum();
    // Edge k goes from vertex k+1 to k+2 (counter-clockwise when sgn > 0).
    for k in 0..3 {
        let s = e[k] * sgn;
        if s < 0.0 {
            return None;
        }
        if s == 0.0 {
            let (a, b) = (p2[(k + 1) % 3], p2[(k + 2) % 3]);
            let owns = if sgn > 0.0 {
                edge_owns(a, b)
            } else {
                edge_owns(b, a)
            };
            if !owns {
                return None;
            }
        }
    }
    let sum = e[0] + e[1] + e[2];
    if sum == 0.0 || !sum.is_finite() {
        return None;
    }
    Some((e[0] * tri[0][axis] + e[1] * tri[1][axis] + e[2] * tri[2][axis]) / sum)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
pub(crate) mod tests {
    use super::*;
    use std::path::PathBuf;

    fn p() -> PathBuf {
        PathBuf::from("test.mesh")
    }

    /// Unit cube [0,1]^3, outward-oriented, 8 vertices, 12 triangles.
    pub(crate) fn cube() -> TriMesh {
        TriMesh::cuboid([0.0; 3], [1.0; 3])
    }

    /// Icosphere of radius `r` with `level` subdivisions (20 * 4^level triangles).
    pub(crate) fn icosphere(r: f64, level: usize) -> TriMesh {
        let t = (1.0 + 5f64.sqrt()) / 2.0;
        let mut vs: Vec<[f64; 3]> = vec![
            [-1.0, t, 0.0],
            [1.0, t, 0.0],
            [-1.0, -t, 0.0],
            [1.0, -t, 0.0],
            [0.0, -1.0, t],
            [0.0, 1.0, t],
            [0.0, -1.0, -t],
            [0.0, 1.0, -t],
            [t, 0.0, -1.0],
            [t, 0.0, 1.0],
            [-t, 0.0, -1.0],
            [-t, 0.0, 1.0],
        ];
        let mut fs: Vec<[u32; 3]> = vec![
            [0, 11, 5],
            [0, 5, 1],
            [0, 1, 7],
            [0, 7, 10],
            [0, 10, 11],
            [1, 5, 9],
            [5, 11, 4],
            [11, 10, 2],
            [10, 7, 6],
            [7, 1, 8],
            [3, 9, 4],
            [3, 4, 2],
            [3, 2, 6],
            [3, 6, 8],
            [3, 8, 9],
            [4, 9, 5],
            [2, 4, 11],
            [6, 2, 10],
            [8, 6, 7],
            [9, 8, 1],
        ];
        let normalize = |v: [f64; 3]| scale(v, 1.0 / norm(v));
        for v in vs.iter_mut() {
            *v = normalize(*v);
        }
        for _ in 0..level {
            let mut mid: HashMap<(u32, u32), u32> = HashMap::new();
            let mut nf = Vec::new();
            for f in &fs {
                let mut m = [0u32; 3];
                for e in 0..3 {
                    let (a, b) = (f[e], f[(e + 1) % 3]);
                    let key = (a.min(b), a.max(b));
                    m[e] = *mid.entry(key).or_insert_with(|| {
                        vs.push(normalize(scale(add(vs[a as usize], vs[b as usize]), 0.5)));
                        (vs.len() - 1) as u32
                    });
                }
                nf.push([f[0], m[0], m[2]]);
                nf.push([f[1], m[1], m[0]]);
                nf.push([f[2], m[2], m[1]]);
                nf.push([m[0], m[1], m[2]]);
            }
            fs = nf;
        }
        TriMesh {
            vertices: vs.into_iter().map(|v| scale(v, r)).collect(),
            triangles: fs,
        }
    }

    /// Deterministic pseudo-random numbers in [0, 1).
    pub(crate) struct Lcg(pub u64);
    impl Lcg {
        pub(crate) fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    fn tri_coords(m: &TriMesh, t: &[u32; 3]) -> [[f64; 3]; 3] {
        [
            m.vertices[t[0] as usize],
            m.vertices[t[1] as usize],
            m.vertices[t[2] as usize],
        ]
    }

    /// Canonical form: each triangle's coordinates rotated to start at the smallest vertex,
    /// then all triangles sorted.
    fn canonical(m: &TriMesh) -> Vec<[[u64; 3]; 3]> {
        let mut out: Vec<[[u64; 3]; 3]> = m
            .triangles
            .iter()
            .map(|t| {
                let c = tri_coords(m, t).map(|v| v.map(f64::to_bits));
                let k = (0..3).min_by_key(|&i| c[i]).unwrap_or(0);
                [c[k], c[(k + 1) % 3], c[(k + 2) % 3]]
            })
            .collect();
        out.sort_unstable();
        out
    }

    pub(crate) fn ascii_stl(m: &TriMesh) -> Vec<u8> {
        m.to_ascii_stl("cube").into_bytes()
    }

    pub(crate) fn binary_stl(m: &TriMesh, header: &[u8]) -> Vec<u8> {
        let mut b = vec![0u8; 80];
        b[..header.len().min(80)].copy_from_slice(&header[..header.len().min(80)]);
        b.extend_from_slice(&(m.triangles.len() as u32).to_le_bytes());
        for t in &m.triangles {
            b.extend_from_slice(&[0u8; 12]);
            for v in tri_coords(m, t) {
                for c in v {
                    b.extend_from_slice(&(c as f32).to_le_bytes());
                }
            }
            b.extend_from_slice(&[0u8; 2]);
        }
        b
    }

    pub(crate) fn vtk_ascii(m: &TriMesh) -> Vec<u8> {
        let mut s = format!(
            "# vtk DataFile Version 3.0\ncube\nASCII\nDATASET POLYDATA\nPOINTS {} float\n",
            m.vertices.len()
        );
        for v in &m.vertices {
            s += &format!("{} {} {}\n", v[0], v[1], v[2]);
        }
        s += &format!("POLYGONS {} {}\n", m.triangles.len(), 4 * m.triangles.len());
        for t in &m.triangles {
            s += &format!("3 {} {} {}\n", t[0], t[1], t[2]);
        }
        s += &format!(
            "POINT_DATA {}\nSCALARS d float 1\nLOOKUP_TABLE default\n",
            m.vertices.len()
        );
        for _ in &m.vertices {
            s += "1.5\n";
        }
        s.into_bytes()
    }

    pub(crate) fn vtk_binary(m: &TriMesh, double: bool) -> Vec<u8> {
        let ty = if double { "double" } else { "float" };
        let mut b = format!(
            "# vtk DataFile Version 3.0\ncube\nBINARY\nDATASET POLYDATA\nPOINTS {} {ty}\n",
            m.vertices.len()
        )
        .into_bytes();
        for v in &m.vertices {
            for c in v {
                if double {
                    b.extend_from_slice(&c.to_be_bytes());
                } else {
                    b.extend_from_slice(&(*c as f32).to_be_bytes());
                }
            }
        }
        b.extend_from_slice(
            format!(
                "\nPOLYGONS {} {}\n",
                m.triangles.len(),
                4 * m.triangles.len()
            )
            .as_bytes(),
        );
        for t in &m.triangles {
            for x in [3u32, t[0], t[1], t[2]] {
                b.extend_from_slice(&(x as i32).to_be_bytes());
            }
        }
        b.extend_from_slice(
            format!(
                "\nCELL_DATA {}\nSCALARS c int 1\nLOOKUP_TABLE default\n",
                m.triangles.len()
            )
            .as_bytes(),
        );
        for _ in &m.triangles {
            b.extend_from_slice(&7i32.to_be_bytes());
        }
        b.push(b'\n');
        b
    }

    /// VTK 5.1 OFFSETS/CONNECTIVITY form, with the cube's faces as quads (fan-triangulated).
    fn vtk51_quads(binary: bool) -> Vec<u8> {
        let c = cube();
        // Quads: each pair of cube() triangles [a,b,c],[a,c,d] -> [a,b,c,d].
        let quads: Vec<[u32; 4]> = c
            .triangles
            .chunks(2)
            .map(|p| [p[0][0], p[0][1], p[0][2], p[1][2]])
            .collect();
        let mode = if binary { "BINARY" } else { "ASCII" };
        let mut b =
            format!("# vtk DataFile Version 5.1\nq\n{mode}\nDATASET POLYDATA\nPOINTS 8 float\n")
                .into_bytes();
        if binary {
            for v in &c.vertices {
                for x in v {
                    b.extend_from_slice(&(*x as f32).to_be_bytes());
                }
            }
            b.extend_from_slice(b"\nMETADATA\nINFORMATION 0\n\n");
            b.extend_from_slice(
                format!(
                    "POLYGONS {} {}\nOFFSETS vtktypeint64\n",
                    quads.len() + 1,
                    4 * quads.len()
                )
                .as_bytes(),
            );
            for i in 0..=quads.len() {
                b.extend_from_slice(&(4 * i as i64).to_be_bytes());
            }
            b.extend_from_slice(b"\nCONNECTIVITY vtktypeint64\n");
            for q in &quads {
                for x in q {
                    b.extend_from_slice(&i64::from(*x).to_be_bytes());
                }
            }
            b.push(b'\n');
        } else {
            for v in &c.vertices {
                b.extend_from_slice(format!("{} {} {}\n", v[0], v[1], v[2]).as_bytes());
            }
            b.extend_from_slice(b"METADATA\nINFORMATION 0\n\n");
            b.extend_from_slice(
                format!(
                    "POLYGONS {} {}\nOFFSETS vtktypeint64\n",
                    quads.len() + 1,
                    4 * quads.len()
                )
                .as_bytes(),
            );
            for i in 0..=quads.len() {
                b.extend_from_slice(format!("{} ", 4 * i).as_bytes());
            }
            b.extend_from_slice(b"\nCONNECTIVITY vtktypeint64\n");
            for q in &quads {
                b.extend_from_slice(format!("{} {} {} {}\n", q[0], q[1], q[2], q[3]).as_bytes());
            }
        }
        b
    }

    #[test]
    fn cube_loads_identically_from_every_format() {
        let c = cube();
        let want = canonical(&c);
        let inputs: Vec<(&str, Vec<u8>)> = vec![
            ("ascii.stl", ascii_stl(&c)),
            ("binary.stl", binary_stl(&c, b"binary cube")),
            (
                "solidheader.stl",
                binary_stl(&c, b"solid but actually binary"),
            ),
            ("ascii.vtk", vtk_ascii(&c)),
            ("binary.vtk", vtk_binary(&c, false)),
            ("binary_double.vtk", vtk_binary(&c, true)),
            ("v51.vtk", vtk51_quads(false)),
            ("v51b.vtk", vtk51_quads(true)),
        ];
        for (name, bytes) in inputs {
            let m = TriMesh::from_bytes(&bytes, Path::new(name))
                .unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(m.vertices.len(), 8, "{name}: welded vertex count");
            assert_eq!(m.triangles.len(), 12, "{name}");
            assert!(m.is_closed(), "{name}: open edges {}", m.open_edges());
            assert_eq!(canonical(&m), want, "{name}: triangles differ");
        }
    }

    #[test]
    fn load_from_disk_picks_format() {
        let dir = std::env::temp_dir().join(format!("pumpsph_mesh_test_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let c = cube();
        for (name, bytes) in [
            ("a.stl", ascii_stl(&c)),
            ("b.stl", binary_stl(&c, b"solid x")),
            ("c.vtk", vtk_binary(&c, false)),
            ("d.dat", vtk_ascii(&c)),
        ] {
            let path = dir.join(name);
            std::fs::write(&path, bytes).unwrap();
            let m = TriMesh::load(&path).unwrap();
            assert_eq!(canonical(&m), canonical(&c), "{name}");
        }
        let missing = TriMesh::load(&dir.join("missing.stl"));
        assert!(matches!(missing, Err(SolverError::Io { .. })));
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn triangle_strips_are_expanded() {
        // A strip of 4 points makes 2 triangles (a unit square in z = 0).
        let s = "# vtk DataFile Version 2.0\ns\nASCII\nDATASET POLYDATA\nPOINTS 4 double\n0 0 0 1 0 0 0 1 0 1 1 0\nTRIANGLE_STRIPS 1 5\n4 0 1 2 3\n";
        let m = TriMesh::from_vtk_bytes(s.as_bytes(), &p()).unwrap();
        assert_eq!(m.triangles.len(), 2);
        assert_eq!(m.open_edges(), 4);
        assert!((m.area() - 1.0).abs() < 1e-12);
        // Both triangles with the same orientation (normal +z).
        for t in &m.triangles {
            let [a, b, c] = tri_coords(&m, t);
            assert!(cross(sub(b, a), sub(c, a))[2] > 0.0);
        }
    }

    #[test]
    fn bounds_transform_merge_and_topology() {
        let c = cube();
        assert_eq!(c.bounds(), ([0.0; 3], [1.0; 3]));
        assert!(c.is_closed());
        // Scale 2, rotate 90 deg about z: (x, y) -> (-y, x); then translate.
        let t = c.transformed(2.0, [0.0, 0.0, 90.0], [10.0, 0.0, 0.0]);
        let (lo, hi) = t.bounds();
        let close = |a: [f64; 3], b: [f64; 3]| (0..3).all(|i| (a[i] - b[i]).abs() < 1e-12);
        assert!(close(lo, [8.0, 0.0, 0.0]), "{lo:?}");
        assert!(close(hi, [10.0, 2.0, 2.0]), "{hi:?}");
        // Rotation order: x first then z. Point (0,1,0): Rx(90) -> (0,0,1); Rz(90) keeps it.
        let one = TriMesh {
            vertices: vec![[0.0, 1.0, 0.0]],
            triangles: vec![],
        };
        let r = one.transformed(1.0, [90.0, 0.0, 90.0], [0.0; 3]);
        assert!(close(r.vertices[0], [0.0, 0.0, 1.0]), "{:?}", r.vertices[0]);
        // y then z: (1,0,0) -Ry(90)-> (0,0,-1) -Rz-> (0,0,-1); z then y would give (0,1,0)->...
        let one = TriMesh {
            vertices: vec![[1.0, 0.0, 0.0]],
            triangles: vec![],
        };
        let r = one.transformed(1.0, [0.0, 90.0, 90.0], [0.0; 3]);
        assert!(
            close(r.vertices[0], [0.0, 0.0, -1.0]),
            "{:?}",
            r.vertices[0]
        );

        let mut m = c.clone();
        m.merge(&t);
        assert_eq!(m.vertices.len(), 16);
        assert_eq!(m.triangles.len(), 24);
        assert!(m.is_closed());
        let mut open = c.clone();
        open.triangles.pop();
        assert_eq!(open.open_edges(), 3);
        assert!(!open.is_closed());
        assert!((c.area() - 6.0).abs() < 1e-12);
    }

    fn box_distance(p: [f64; 3]) -> f64 {
        // Distance to the surface of [0,1]^3.
        let out: f64 = (0..3)
            .map(|a| (-p[a]).max(p[a] - 1.0).max(0.0).powi(2))
            .sum::<f64>()
            .sqrt();
        if out > 0.0 {
            out
        } else {
            (0..3)
                .map(|a| p[a].min(1.0 - p[a]))
                .fold(f64::INFINITY, f64::min)
        }
    }

    #[test]
    fn cube_distance_and_contains_match_analytic() {
        let c = cube();
        let idx = c.index();
        let mut rng = Lcg(7);
        for _ in 0..5000 {
            let q = [0, 1, 2].map(|_| rng.next() * 3.0 - 1.0);
            let d = idx.distance(q);
            assert!(
                (d - box_distance(q)).abs() < 1e-12,
                "{q:?}: {d} vs {}",
                box_distance(q)
            );
            let inside = (0..3).all(|a| q[a] > 0.0 && q[a] < 1.0);
            assert_eq!(idx.contains(q), inside, "{q:?}");
        }
        // Rays through face diagonals, edges and vertices of the triangulation.
        for q in [
            [0.5, 0.5, 0.5],
            [0.25, 0.25, 0.25],
            [0.5, 0.25, 0.25],
            [0.75, 0.75, 0.5],
            [1e-9, 1e-9, 1e-9],
            [0.5, 0.0 + 1e-12, 0.5],
        ] {
            assert!(idx.contains(q), "{q:?}");
            for axis in 0..3 {
                let mut xs = Vec::new();
                idx.row_crossings(axis, q, &mut xs);
                assert_eq!(xs.len(), 2, "{q:?} axis {axis}: {xs:?}");
            }
        }
        for q in [
            [-0.5, 0.5, 0.5],
            [1.5, 1.0 - 1e-12, 0.5],
            [0.5, 0.5, 1.0 + 1e-9],
            [-1.0, 0.0 + 1e-12, 1e-12],
        ] {
            assert!(!idx.contains(q), "{q:?}");
        }
        // Far away points, outside the grid.
        assert!((idx.distance([10.0, 0.5, 0.5]) - 9.0).abs() < 1e-12);
        assert!((idx.distance([-3.0, -4.0, 0.5]) - 5.0).abs() < 1e-12);
        assert_eq!(idx.distance_capped([10.0, 0.5, 0.5], 1.0), f64::INFINITY);
        assert!((idx.distance_capped([0.5, 0.5, 0.7], 1.0) - 0.3).abs() < 1e-12);
        assert!(idx.is_nearer_than([0.5, 0.5, 0.7], 0.31));
        assert!(!idx.is_nearer_than([0.5, 0.5, 0.7], 0.29));
        assert!(!idx.contains([f64::NAN, 0.5, 0.5]));
    }

    #[test]
    fn sphere_distance_and_contains() {
        let r = 1.0;
        let s = icosphere(r, 4); // 5120 triangles
        assert!(s.is_closed());
        let idx = s.index();
        // Inscribed polyhedron: between the in-radius and r.
        let rin = s
            .triangles
            .iter()
            .map(|t| {
                let [a, b, c] = tri_coords(&s, t);
                point_triangle_dist2([0.0; 3], a, b, c).sqrt()
            })
            .fold(f64::INFINITY, f64::min);
        assert!(rin > 0.99 && rin < 1.0);
        let mut rng = Lcg(11);
        for _ in 0..3000 {
            let q = [0, 1, 2].map(|_| rng.next() * 4.0 - 2.0);
            let rq = norm(q);
            // Exact against brute force.
            let brute = s
                .triangles
                .iter()
                .map(|t| {
                    let [a, b, c] = tri_coords(&s, t);
                    point_triangle_dist2(q, a, b, c)
                })
                .fold(f64::INFINITY, f64::min)
                .sqrt();
            let d = idx.distance(q);
            assert!(
                (d - brute).abs() <= 1e-12 * (1.0 + brute),
                "{q:?}: {d} vs {brute}"
            );
            // And close to the analytic sphere distance.
            assert!((d - (rq - r).abs()).abs() <= (r - rin) + 1e-12, "{q:?}");
            if rq < rin - 1e-9 {
                assert!(idx.contains(q), "{q:?}");
            } else if rq > r + 1e-9 {
                assert!(!idx.contains(q), "{q:?}");
            }
        }
        // Rays through the sphere's vertices (e.g. the poles of the base icosahedron).
        for v in s.vertices.iter().take(50) {
            let q = scale(*v, 0.5);
            assert!(idx.contains(q), "{q:?}");
        }
    }

    #[test]
    fn specific_errors_name_a_location() {
        let c = cube();
        let cases: Vec<(&str, Vec<u8>, &str)> = vec![
            ("x.bin", b"hello world, not a mesh at all".to_vec(), "unknown mesh format"),
            ("x.stl", b"short".to_vec(), "byte offset"),
            ("x.stl", { let mut b = binary_stl(&c, b""); b.pop(); b }, "byte offset 80"),
            ("x.stl", binary_stl(&TriMesh::default(), b""), "empty"),
            ("x.stl", { let mut b = binary_stl(&c, b""); b[84 + 12..84 + 16].copy_from_slice(&f32::NAN.to_le_bytes()); b }, "byte offset 96"),
            ("x.stl", b"solid a\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\nendfacet\nendsolid\n".to_vec(), "line 6"),
            ("x.stl", b"solid a\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 nan\nvertex 0 1 0\nendloop\nendfacet\nendsolid\n".to_vec(), "line 5"),
            ("x.stl", b"solid a\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 x 0\n".to_vec(), "line 5"),
            ("x.stl", b"solid a\nendsolid a\n".to_vec(), "empty"),
            ("x.vtk", b"# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\nPOINTS 3 float\n0 0 0 1 0 0 0 1 0\nPOLYGONS 1 4\n3 0 1 5\n".to_vec(), "out of range"),
            ("x.vtk", b"# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\nPOINTS 3 float\n0 0 0 1 0 0 0 1\n".to_vec(), "end of file"),
            ("x.vtk", b"# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\nPOINTS 3 float\n0 0 0 1 0 0 0 1 0\nPOLYGONS 1 5\n3 0 1 2\n".to_vec(), "line 8"),
            ("x.vtk", b"# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\nPOINTS 3 float\n0 0 0 1 nan 0 0 1 0\nPOLYGONS 1 4\n3 0 1 2\n".to_vec(), "non-finite"),
            ("x.vtk", b"# vtk DataFile Version 3.0\nt\nASCII\nDATASET UNSTRUCTURED_GRID\n".to_vec(), "line 4"),
            ("x.vtk", b"# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\nPOINTS 3 float\n0 0 0 1 0 0 0 1 0\n".to_vec(), "empty"),
            ("x.vtk", b"# vtk DataFile Version 3.0\nt\nXML\n".to_vec(), "line 3"),
            ("x.vtk", b"# vtk DataFile Version 3.0\nt\nBINARY\nDATASET POLYDATA\nPOINTS 1000 float\n\x00\x00".to_vec(), "byte offset"),
        ];
        for (name, bytes, needle) in cases {
            match TriMesh::from_bytes(&bytes, Path::new(name)) {
                Ok(m) => panic!("{name}: {needle}: accepted {m:?}"),
                Err(e @ SolverError::Mesh { .. }) => {
                    let msg = e.to_string();
                    assert!(msg.contains(needle), "{name}: `{msg}` lacks `{needle}`");
                    assert!(msg.contains("line") || msg.contains("byte"), "{msg}");
                }
                Err(e) => panic!("wrong error kind {e}"),
            }
        }
    }

    #[test]
    fn garbage_never_panics() {
        let c = cube();
        let valid: Vec<Vec<u8>> = vec![
            ascii_stl(&c),
            binary_stl(&c, b"solid"),
            vtk_ascii(&c),
            vtk_binary(&c, false),
            vtk_binary(&c, true),
            vtk51_quads(false),
            vtk51_quads(true),
        ];
        let mut rng = Lcg(3);
        let mut accepted = 0;
        for v in &valid {
            for cut in 0..v.len() {
                for name in ["t.stl", "t.vtk", "t"] {
                    if TriMesh::from_bytes(&v[..cut], Path::new(name)).is_ok() {
                        accepted += 1;
                    }
                }
                let _ = TriMesh::from_stl_bytes(&v[..cut], &p());
                let _ = TriMesh::from_vtk_bytes(&v[..cut], &p());
            }
            for _ in 0..400 {
                let mut g = v.clone();
                for _ in 0..1 + (rng.next() * 4.0) as usize {
                    let at = (rng.next() * g.len() as f64) as usize % g.len();
                    g[at] = match (rng.next() * 4.0) as u32 {
                        0 => (rng.next() * 256.0) as u8,
                        1 => b'9',
                        2 => b'\n',
                        _ => 0xff,
                    };
                }
                let _ = TriMesh::from_bytes(&g, Path::new("g.vtk"));
                let _ = TriMesh::from_stl_bytes(&g, &p());
                let _ = TriMesh::from_vtk_bytes(&g, &p());
            }
        }
        // Some prefixes are valid (e.g. ASCII files cut inside trailing data), most are not.
        assert!(accepted < valid.iter().map(Vec::len).sum::<usize>());
        for n in 0..300 {
            let g: Vec<u8> = (0..n).map(|_| (rng.next() * 256.0) as u8).collect();
            assert!(TriMesh::from_bytes(&g, Path::new("r.bin")).is_err());
            let _ = TriMesh::from_stl_bytes(&g, &p());
            let _ = TriMesh::from_vtk_bytes(&g, &p());
        }
        // Huge declared counts must not allocate or panic.
        let huge = b"# vtk DataFile Version 3.0\nt\nBINARY\nDATASET POLYDATA\nPOINTS 4000000000 double\n\x00";
        assert!(TriMesh::from_vtk_bytes(huge, &p()).is_err());
        let huge = b"# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\nPOINTS 3 float\n0 0 0 1 0 0 0 1 0\nPOLYGONS 99999999999 99999999999\n";
        assert!(TriMesh::from_vtk_bytes(huge, &p()).is_err());
    }

    #[test]
    fn index_of_degenerate_inputs_is_safe() {
        let empty = TriMesh::default().index();
        assert_eq!(empty.distance([0.0; 3]), f64::INFINITY);
        assert!(!empty.contains([0.0; 3]));
        // A flat single triangle.
        let flat = TriMesh {
            vertices: vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            triangles: vec![[0, 1, 2]],
        };
        let i = flat.index();
        assert!((i.distance([0.25, 0.25, 2.0]) - 2.0).abs() < 1e-12);
        assert!((i.distance([-1.0, 0.0, 0.0]) - 1.0).abs() < 1e-12);
        assert!(!i.contains([0.25, 0.25, 0.5]));
    }

    /// The shipped pump meshes (DualSPHysics 13_Pump, `launch_configs/pump/geometry/`) load
    /// with the vertex and triangle counts and the bounding boxes their README gives: a binary
    /// big-endian and an ASCII legacy VTK file from another code.
    #[test]
    fn the_shipped_pump_meshes_load_as_their_readme_describes() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../launch_configs/pump/geometry/dualsphysics_13_pump");
        let fixed = TriMesh::load(&dir.join("pump_fixed.vtk")).unwrap();
        // The file's 118 075 points hold 23 110 distinct positions (counted independently of
        // this reader), which the reader merges; its 45 111 polygons are 43 819 triangles and
        // 1 292 quads (46 403 triangles once split), less those that merging makes degenerate.
        assert_eq!(fixed.vertices.len(), 23_110);
        assert!(fixed.triangles.len() > 45_000 && fixed.triangles.len() <= 46_403, "{} triangles", fixed.triangles.len());
        let (lo, hi) = fixed.bounds();
        for (got, want) in lo.iter().chain(&hi).zip([-0.3187, -0.5343, -1.0131, 0.2363, 0.2594, -0.0696]) {
            assert!((got - want).abs() < 1e-4, "pump_fixed bounds {lo:?}..{hi:?}");
        }
        let moving = TriMesh::load(&dir.join("pump_moving.vtk")).unwrap();
        assert!(moving.vertices.len() <= 6_383 && moving.triangles.len() <= 12_768 && moving.triangles.len() > 12_600, "{} vertices, {} triangles", moving.vertices.len(), moving.triangles.len());
        let (lo, hi) = moving.bounds();
        assert!((lo[1] + 0.4307).abs() < 1e-4 && (hi[1] + 0.3447).abs() < 1e-4, "pump_moving y extent {lo:?}..{hi:?}");
        let r = moving.vertices.iter().map(|v| ((v[0] + 0.0176).powi(2) + (v[2] + 0.7275).powi(2)).sqrt()).fold(0.0, f64::max);
        assert!((r - 0.1616).abs() < 5e-4, "impeller radius {r}");
        // Every vertex lies on the surface the index describes.
        let idx = moving.index();
        assert!(moving.vertices.iter().step_by(97).all(|&v| idx.distance(v) < 1e-9));
    }
}
