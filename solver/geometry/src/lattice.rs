//! Converting geometry to particles on a regular lattice.
//!
//! Particles sit at `x = origin + dp * (i, j, k)` (length unit of the geometry, normally m)
//! with integer indices `[i64; 3]`. 2D callers work in the x-y plane at z = 0 and use
//! `k = 0` only. Every function returns its nodes sorted ascending (lexicographically by
//! `(i, j, k)`) and without duplicates, so results are deterministic.

use super::mesh::{point_triangle_dist2, MeshIndex, TriMesh};
use pumpsph_core::error::{Result, SolverError};
use std::collections::HashSet;

/// Which side of a closed surface the extra layers of a boundary wall grow to
/// (see [`mesh_surface_points`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Side {
    /// Extra layers inside the closed surface.
    Inside,
    /// Extra layers outside the closed surface.
    Outside,
    /// Extra layers on both sides.
    Both,
}

/// Largest lattice box (nodes) that [`flood_fill`] accepts: its two bitsets then take
/// `2 * 2^34 / 8` bytes = 4 GiB.
pub const MAX_FILL_NODES: u64 = 1 << 34;

fn node_pos(origin: [f64; 3], dp: f64, n: [i64; 3]) -> [f64; 3] {
    [
        origin[0] + dp * n[0] as f64,
        origin[1] + dp * n[1] as f64,
        origin[2] + dp * n[2] as f64,
    ]
}

/// Lattice index range `ceil((lo - origin) / dp) ..= floor((hi - origin) / dp)` along one axis
/// (saturating for absurd inputs; empty when `hi < lo`).
fn index_range(lo: f64, hi: f64, origin: f64, dp: f64) -> (i64, i64) {
    (
        ((lo - origin) / dp).ceil() as i64,
        ((hi - origin) / dp).floor() as i64,
    )
}

fn valid_dp(dp: f64) -> bool {
    dp.is_finite() && dp > 0.0
}

/// Lattice nodes forming a boundary wall of `layers` particle layers that follows the surface
/// of `mesh` (`index` must be `mesh.index()`):
///
/// * layer 1: every node whose distance to the surface is `<= 0.5 dp`, on both sides;
/// * layers 2..: the nodes with `0.5 dp < distance <= (layers - 0.5) dp` on the chosen
///   `side` of the (closed) surface, decided by [`MeshIndex::contains`].
///
/// Each triangle's bounding box, expanded by the band `(layers - 0.5) dp`, is scanned only
/// within the slab around its plane, so the cost is proportional to the surface area times
/// the band thickness over `dp^3`. Returns the nodes sorted, without duplicates; empty when
/// `layers == 0` or `dp` is not positive and finite.
pub fn mesh_surface_points(
    index: &MeshIndex,
    mesh: &TriMesh,
    origin: [f64; 3],
    dp: f64,
    layers: usize,
    side: Side,
) -> Vec<[i64; 3]> {
    if layers == 0 || !valid_dp(dp) {
        return Vec::new();
    }
    let band = (layers as f64 - 0.5) * dp;
    let half = 0.5 * dp;
    let mut cand: Vec<([i64; 3], f64)> = Vec::new();
    for t in &mesh.triangles {
        let (Some(&a), Some(&b), Some(&c)) = (
            mesh.vertices.get(t[0] as usize),
            mesh.vertices.get(t[1] as usize),
            mesh.vertices.get(t[2] as usize),
        ) else {
            continue;
        };
        scan_triangle(a, b, c, origin, dp, band, &mut cand);
    }
    // Per node, the minimum distance over the triangles that found it is its distance to the
    // surface (every triangle within the band of the node finds it).
    cand.sort_unstable_by(|x, y| x.0.cmp(&y.0).then(x.1.total_cmp(&y.1)));
    cand.dedup_by(|later, first| later.0 == first.0);
    cand.into_iter()
        .filter(|&(n, d2)| {
            if d2 <= half * half {
                return true;
            }
            match side {
                Side::Both => true,
                Side::Inside => index.contains(node_pos(origin, dp, n)),
                Side::Outside => !index.contains(node_pos(origin, dp, n)),
            }
        })
        .map(|(n, _)| n)
        .collect()
}

/// Appends `(node, squared distance)` for every lattice node within `band` of triangle `abc`.
fn scan_triangle(
    a: [f64; 3],
    b: [f64; 3],
    c: [f64; 3],
    origin: [f64; 3],
    dp: f64,
    band: f64,
    out: &mut Vec<([i64; 3], f64)>,
) {
    let band2 = band * band;
    let mut r = [(0i64, 0i64); 3];
    for (ax, range) in r.iter_mut().enumerate() {
        let lo = a[ax].min(b[ax]).min(c[ax]) - band;
        let hi = a[ax].max(b[ax]).max(c[ax]) + band;
        *range = index_range(lo, hi, origin[ax], dp);
    }
    let e1 = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let e2 = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
    let nrm = [
        e1[1] * e2[2] - e1[2] * e2[1],
        e1[2] * e2[0] - e1[0] * e2[2],
        e1[0] * e2[1] - e1[1] * e2[0],
    ];
    let nlen = (nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2]).sqrt();
    // Dominant normal axis w; scan the other two (u, v) and only a slab along w.
    let w = (0..3).fold(0, |m, ax| if nrm[ax].abs() > nrm[m].abs() { ax } else { m });
    let (u, v) = ((w + 1) % 3, (w + 2) % 3);
    let flat = nlen > 0.0 && nlen.is_finite() && nrm[w] != 0.0;
    for iu in r[u].0..=r[u].1 {
        let pu = origin[u] + dp * iu as f64;
        for iv in r[v].0..=r[v].1 {
            let pv = origin[v] + dp * iv as f64;
            let (w_lo, w_hi) = if flat {
                // Plane: nrm . (P - a) = 0  =>  P_w = a_w - (n_u (P_u - a_u) + n_v (P_v - a_v)) / n_w;
                // within `band` of the plane  =>  |P_w - w0| <= band |n| / |n_w|.
                let w0 = a[w] - (nrm[u] * (pu - a[u]) + nrm[v] * (pv - a[v])) / nrm[w];
                let half_w = band * nlen / nrm[w].abs();
                let (l, h) = index_range(w0 - half_w, w0 + half_w, origin[w], dp);
                (l.max(r[w].0), h.min(r[w].1))
            } else {
                r[w]
            };
            for iw in w_lo..=w_hi {
                let mut n = [0i64; 3];
                n[u] = iu;
                n[v] = iv;
                n[w] = iw;
                let p = node_pos(origin, dp, n);
                let d2 = point_triangle_dist2(p, a, b, c);
                if d2 <= band2 {
                    out.push((n, d2));
                }
            }
        }
    }
}

/// A fixed-size bit set over `0..len`.
struct BitSet {
    words: Vec<u64>,
}

impl BitSet {
    fn new(len: u64) -> BitSet {
        BitSet {
            words: vec![0; len.div_ceil(64) as usize],
        }
    }
    fn get(&self, i: u64) -> bool {
        self.words[(i / 64) as usize] >> (i % 64) & 1 == 1
    }
    fn set(&mut self, i: u64) {
        self.words[(i / 64) as usize] |= 1 << (i % 64);
    }
}

/// Lattice nodes reachable from `seed` by face-neighbour steps (`±1` in one index; in 2D only
/// `i` and `j`) without entering a `blocked` node, limited to the inclusive box `lo..=hi`.
///
/// The seed itself is included. Iterative scanline fill over two bitsets spanning the box
/// (`2 * nodes / 8` bytes), so boxes of 10^8 nodes need 25 MB plus the output. In 2D
/// (`dims == 2`) the k index is ignored in `lo`/`hi` and must be 0 in `seed`; blocked nodes
/// with `k != 0` are ignored. Output sorted ascending.
///
/// # Errors
/// [`SolverError::InvalidArgument`] when `dims` is not 2 or 3, the box is empty or larger
/// than [`MAX_FILL_NODES`], or the seed is outside the box or blocked.
pub fn flood_fill(
    blocked: &HashSet<[i64; 3]>,
    seed: [i64; 3],
    lo: [i64; 3],
    hi: [i64; 3],
    dims: usize,
) -> Result<Vec<[i64; 3]>> {
    if dims != 2 && dims != 3 {
        return Err(SolverError::InvalidArgument(format!(
            "flood_fill: dims must be 2 or 3, got {dims}"
        )));
    }
    let (lo, hi) = if dims == 2 {
        ([lo[0], lo[1], 0], [hi[0], hi[1], 0])
    } else {
        (lo, hi)
    };
    let mut n = [0u64; 3];
    for a in 0..3 {
        let len = i128::from(hi[a]) - i128::from(lo[a]) + 1;
        if len <= 0 {
            return Err(SolverError::InvalidArgument(format!(
                "flood_fill: empty box {lo:?}..{hi:?} (lo must be <= hi)"
            )));
        }
        n[a] = u64::try_from(len).unwrap_or(u64::MAX);
    }
    let total = n[0]
        .checked_mul(n[1])
        .and_then(|x| x.checked_mul(n[2]))
        .filter(|&t| t <= MAX_FILL_NODES);
    let Some(total) = total else {
        return Err(SolverError::InvalidArgument(format!(
            "flood_fill: box {lo:?}..{hi:?} has more than {MAX_FILL_NODES} nodes"
        )));
    };
    let inside = |p: [i64; 3]| (0..3).all(|a| p[a] >= lo[a] && p[a] <= hi[a]);
    if !inside(seed) {
        return Err(SolverError::InvalidArgument(format!(
            "flood_fill: seed {seed:?} is outside the box {lo:?}..{hi:?}"
        )));
    }
    if blocked.contains(&seed) {
        return Err(SolverError::InvalidArgument(format!(
            "flood_fill: seed {seed:?} is a blocked node"
        )));
    }
    // Linear index ((i * ny) + j) * nz + k: increasing order == sorted (i, j, k).
    let stride = [n[1] * n[2], n[2], 1];
    let lin = |p: [i64; 3]| -> u64 { (0..3).map(|a| (p[a] - lo[a]) as u64 * stride[a]).sum() };
    let mut wall = BitSet::new(total);
    for &b in blocked {
        if inside(b) {
            wall.set(lin(b));
        }
    }
    let mut filled = BitSet::new(total);
    // Scan along the contiguous axis (k in 3D, j in 2D); step to neighbours along the others.
    let s = if dims == 3 { 2 } else { 1 };
    let others: &[usize] = if dims == 3 { &[0, 1] } else { &[0] };
    let free = |wall: &BitSet, filled: &BitSet, i: u64| !wall.get(i) && !filled.get(i);
    let mut stack: Vec<u64> = vec![lin(seed)];
    while let Some(idx) = stack.pop() {
        if !free(&wall, &filled, idx) {
            continue;
        }
        let cs = (idx / stride[s]) % n[s];
        let base = idx - cs * stride[s];
        let (mut l, mut r) = (cs, cs);
        while l > 0 && free(&wall, &filled, base + (l - 1) * stride[s]) {
            l -= 1;
        }
        while r + 1 < n[s] && free(&wall, &filled, base + (r + 1) * stride[s]) {
            r += 1;
        }
        for t in l..=r {
            filled.set(base + t * stride[s]);
        }
        for &a in others {
            let ca = (base / stride[a]) % n[a];
            let mut neighbours = [None, None];
            if ca > 0 {
                neighbours[0] = Some(base - stride[a]);
            }
            if ca + 1 < n[a] {
                neighbours[1] = Some(base + stride[a]);
            }
            for nb in neighbours.into_iter().flatten() {
                // Push the start of each run of free nodes in the neighbouring row.
                let mut in_run = false;
                for t in l..=r {
                    let i = nb + t * stride[s];
                    let f = free(&wall, &filled, i);
                    if f && !in_run {
                        stack.push(i);
                    }
                    in_run = f;
                }
            }
        }
    }
    let mut out = Vec::new();
    for (w, &word) in filled.words.iter().enumerate() {
        let mut bits = word;
        while bits != 0 {
            let b = u64::from(bits.trailing_zeros());
            bits &= bits - 1;
            let idx = w as u64 * 64 + b;
            out.push([
                lo[0] + (idx / stride[0]) as i64,
                lo[1] + (idx / stride[1] % n[1]) as i64,
                lo[2] + (idx % n[2]) as i64,
            ]);
        }
    }
    Ok(out)
}

/// Advances `cursor` over the sorted `crossings` below `x`; returns whether `x` is inside
/// (an odd number of crossings lies below it).
fn parity_at(crossings: &[f64], cursor: &mut usize, x: f64) -> bool {
    while *cursor < crossings.len() && crossings[*cursor] < x {
        *cursor += 1;
    }
    *cursor % 2 == 1
}

/// Lattice nodes in the inclusive index box `lo..=hi` that lie inside the closed mesh behind
/// `index` and at least `min_distance` from its surface (`distance >= min_distance`; pass 0 to
/// keep every inside node).
///
/// Inside/outside is decided per node by majority vote of three axis-parallel lattice lines
/// (x, y and z) through it, each classified by the parity of its surface crossings
/// ([`MeshIndex::row_crossings`]); this costs one grid-row walk per lattice line instead of
/// one per node and tolerates small holes. Memory is `O(ny nz)` crossing lists, independent
/// of the box volume. Output sorted; empty when `dp` is not positive and finite, the box is
/// empty or holds more than [`MAX_FILL_NODES`] nodes.
pub fn inside_points(
    index: &MeshIndex,
    origin: [f64; 3],
    dp: f64,
    lo: [i64; 3],
    hi: [i64; 3],
    min_distance: f64,
) -> Vec<[i64; 3]> {
    let nodes: i128 = (0..3)
        .map(|a| (i128::from(hi[a]) - i128::from(lo[a]) + 1).max(0))
        .product();
    if !valid_dp(dp)
        || nodes == 0
        || nodes > i128::from(MAX_FILL_NODES)
        || index.triangle_count() == 0
    {
        return Vec::new();
    }
    let coord = |a: usize, i: i64| origin[a] + dp * i as f64;
    // Crossing lists of the x-lines, one per (j, k), in CSR form.
    let mut x_cross: Vec<f64> = Vec::new();
    let mut x_start: Vec<usize> = vec![0];
    for j in lo[1]..=hi[1] {
        for k in lo[2]..=hi[2] {
            index.row_crossings(0, [0.0, coord(1, j), coord(2, k)], &mut x_cross);
            x_start.push(x_cross.len());
        }
    }
    let nk = (hi[2] - lo[2] + 1) as usize;
    let nlines = x_start.len() - 1;
    let mut x_cursor = vec![0usize; nlines];
    let mut y_cross: Vec<f64> = Vec::new();
    let mut y_start: Vec<usize> = Vec::with_capacity(nk + 1);
    let mut y_cursor = vec![0usize; nk];
    let mut z_cross: Vec<f64> = Vec::new();
    let mut out = Vec::new();
    for i in lo[0]..=hi[0] {
        let x = coord(0, i);
        // The y-lines of this slab, one per k.
        y_cross.clear();
        y_start.clear();
        y_start.push(0);
        for k in lo[2]..=hi[2] {
            index.row_crossings(1, [x, 0.0, coord(2, k)], &mut y_cross);
            y_start.push(y_cross.len());
        }
        y_cursor.iter_mut().for_each(|c| *c = 0);
        for (jj, j) in (lo[1]..=hi[1]).enumerate() {
            let y = coord(1, j);
            z_cross.clear();
            index.row_crossings(2, [x, y, 0.0], &mut z_cross);
            let mut z_cursor = 0;
            for (kk, k) in (lo[2]..=hi[2]).enumerate() {
                let z = coord(2, k);
                let line = jj * nk + kk;
                let vx = parity_at(
                    &x_cross[x_start[line]..x_start[line + 1]],
                    &mut x_cursor[line],
                    x,
                );
                let vy = parity_at(&y_cross[y_start[kk]..y_start[kk + 1]], &mut y_cursor[kk], y);
                let vz = parity_at(&z_cross, &mut z_cursor, z);
                if u8::from(vx) + u8::from(vy) + u8::from(vz) < 2 {
                    continue;
                }
                if min_distance > 0.0 && index.is_nearer_than([x, y, z], min_distance) {
                    continue;
                }
                out.push([i, j, k]);
            }
        }
    }
    out
}

/// Intersects `mesh` with the plane through `plane_point` with normal `plane_normal` and
/// returns the cut as 2D segments `[[x0, y0], [x1, y1]]` in plane coordinates:
/// `x = (q - plane_point) . e1`, `y = (q - plane_point) . e2`, where `e1` is `in_plane_x` made
/// perpendicular to the normal and normalised, and `e2 = n x e1` (right-handed, so with
/// `n = +z` and `in_plane_x = +x` the plane coordinates are the world x and y).
///
/// Vertices exactly on the plane count as lying on its positive side (symbolic
/// perturbation), so an edge or face lying in the plane is reported once or not at all and
/// shared edges give bit-identical end points. Returns an empty list when the normal is zero
/// or not finite; when `in_plane_x` is parallel to the normal, another perpendicular axis is
/// chosen.
pub fn slice_mesh_2d(
    mesh: &TriMesh,
    plane_point: [f64; 3],
    plane_normal: [f64; 3],
    in_plane_x: [f64; 3],
) -> Vec<[[f64; 2]; 2]> {
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let nl = dot(plane_normal, plane_normal).sqrt();
    if !(nl > 0.0 && nl.is_finite()) {
        return Vec::new();
    }
    let n = plane_normal.map(|c| c / nl);
    let perp = |x: [f64; 3]| {
        let d = dot(x, n);
        [x[0] - d * n[0], x[1] - d * n[1], x[2] - d * n[2]]
    };
    let mut e1 = perp(in_plane_x);
    let mut l1 = dot(e1, e1).sqrt();
    if !(l1 > 1e-12 * dot(in_plane_x, in_plane_x).sqrt() && l1.is_finite()) {
        // Fall back to the world axis least aligned with the normal.
        let a = (0..3).fold(0, |m, a| if n[a].abs() < n[m].abs() { a } else { m });
        let mut ax = [0.0; 3];
        ax[a] = 1.0;
        e1 = perp(ax);
        l1 = dot(e1, e1).sqrt();
    }
    let e1 = e1.map(|c| c / l1);
    let e2 = [
        n[1] * e1[2] - n[2] * e1[1],
        n[2] * e1[0] - n[0] * e1[2],
        n[0] * e1[1] - n[1] * e1[0],
    ];
    let to2 = |q: [f64; 3]| {
        let d = [
            q[0] - plane_point[0],
            q[1] - plane_point[1],
            q[2] - plane_point[2],
        ];
        [dot(d, e1), dot(d, e2)]
    };
    let sd: Vec<f64> = mesh
        .vertices
        .iter()
        .map(|v| {
            dot(
                [
                    v[0] - plane_point[0],
                    v[1] - plane_point[1],
                    v[2] - plane_point[2],
                ],
                n,
            )
        })
        .collect();
    let mut out = Vec::new();
    for t in &mesh.triangles {
        if t.iter().any(|&i| i as usize >= mesh.vertices.len()) {
            continue;
        }
        let neg = t.map(|i| sd[i as usize] < 0.0);
        let count = neg.iter().filter(|&&b| b).count();
        if count == 0 || count == 3 {
            continue;
        }
        let mut pts = Vec::with_capacity(2);
        for e in 0..3 {
            let (ia, ib) = (t[e], t[(e + 1) % 3]);
            if neg[e] == neg[(e + 1) % 3] {
                continue;
            }
            // Canonical order so both triangles sharing the edge compute the same point.
            let (ia, ib) = (ia.min(ib), ia.max(ib));
            let (a, b) = (mesh.vertices[ia as usize], mesh.vertices[ib as usize]);
            let (sa, sb) = (sd[ia as usize], sd[ib as usize]);
            let s = sa / (sa - sb);
            let q = [
                a[0] + s * (b[0] - a[0]),
                a[1] + s * (b[1] - a[1]),
                a[2] + s * (b[2] - a[2]),
            ];
            pts.push(to2(q));
        }
        if let [p0, p1] = pts[..] {
            if p0 != p1 {
                out.push([p0, p1]);
            }
        }
    }
    out
}

/// Lattice nodes `[i, j, 0]` at `origin2 + dp * (i, j)` within `0.5 dp` of any of the 2D
/// `segments` (point-segment distance), sorted and without duplicates. Each segment scans,
/// column by column, only the `y` interval its band can reach. Empty when `dp` is not
/// positive and finite.
pub fn segments_to_points(segments: &[[[f64; 2]; 2]], origin2: [f64; 2], dp: f64) -> Vec<[i64; 3]> {
    if !valid_dp(dp) {
        return Vec::new();
    }
    // Half a spacing, widened by a hair: a wall lying exactly midway between two lattice rows
    // (the 2D pump's discharge wall at dp = 5 mm) must give both rows, not neither (rounding
    // put both just outside and the flood fill leaked through the gap).
    let r = 0.5 * dp * (1.0 + 1e-6);
    let mut out = Vec::new();
    for &[a, b] in segments {
        if a.iter().chain(b.iter()).any(|c| !c.is_finite()) {
            continue;
        }
        let (ix0, ix1) = index_range(a[0].min(b[0]) - r, a[0].max(b[0]) + r, origin2[0], dp);
        let d = [b[0] - a[0], b[1] - a[1]];
        let l2 = d[0] * d[0] + d[1] * d[1];
        for i in ix0..=ix1 {
            let x = origin2[0] + dp * i as f64;
            // Part of the segment with |x_seg - x| <= r, then its y span widened by r.
            let (t0, t1) = if d[0] != 0.0 {
                let ta = (x - r - a[0]) / d[0];
                let tb = (x + r - a[0]) / d[0];
                (ta.min(tb).max(0.0), ta.max(tb).min(1.0))
            } else {
                (0.0, 1.0)
            };
            if t0 > t1 {
                continue;
            }
            let (ya, yb) = (a[1] + t0 * d[1], a[1] + t1 * d[1]);
            let (iy0, iy1) = index_range(ya.min(yb) - r, ya.max(yb) + r, origin2[1], dp);
            for j in iy0..=iy1 {
                let y = origin2[1] + dp * j as f64;
                let t = if l2 > 0.0 {
                    (((x - a[0]) * d[0] + (y - a[1]) * d[1]) / l2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                let (ex, ey) = (x - (a[0] + t * d[0]), y - (a[1] + t * d[1]));
                if ex * ex + ey * ey <= r * r {
                    out.push([i, j, 0]);
                }
            }
        }
    }
    out.sort_unstable();
    out.dedup();
    out
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::super::mesh::tests::{cube, icosphere, Lcg};
    use super::*;
    use std::f64::consts::PI;

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    fn is_sorted_unique(v: &[[i64; 3]]) -> bool {
        v.windows(2).all(|w| w[0] < w[1])
    }

    #[test]
    fn cube_wall_single_layer_exact() {
        let c = cube();
        let idx = c.index();
        // Nodes at 0.01 + 0.1 i: within 0.05 of the surface are those in [0.01, 1.01]^3
        // with some coordinate equal to 0.01 or 1.01: 11^3 - 9^3.
        let pts = mesh_surface_points(&idx, &c, [0.01; 3], 0.1, 1, Side::Both);
        assert_eq!(pts.len(), 11 * 11 * 11 - 9 * 9 * 9);
        assert!(is_sorted_unique(&pts));
        assert_eq!(pts[0], [0, 0, 0]);
        for &n in &pts {
            assert!(idx.distance(node_pos([0.01; 3], 0.1, n)) <= 0.05);
        }
        assert!(mesh_surface_points(&idx, &c, [0.0; 3], 0.1, 0, Side::Both).is_empty());
        assert!(mesh_surface_points(&idx, &c, [0.0; 3], -1.0, 1, Side::Both).is_empty());
    }

    #[test]
    fn sphere_wall_counts_match_shell_volumes() {
        let r: f64 = 1.0;
        let s = icosphere(r, 5);
        let idx = s.index();
        let dp: f64 = 0.04;
        let origin = [0.0123, -0.0071, 0.0031];
        let shell = |r0: f64, r1: f64| 4.0 / 3.0 * PI * (r1.powi(3) - r0.powi(3)) / dp.powi(3);
        let one = mesh_surface_points(&idx, &s, origin, dp, 1, Side::Both);
        let want = shell(r - 0.5 * dp, r + 0.5 * dp);
        assert!(
            rel(one.len() as f64, want) < 0.03,
            "{} vs {want}",
            one.len()
        );
        assert!(is_sorted_unique(&one));
        let cases = [
            (Side::Inside, shell(r - 2.5 * dp, r + 0.5 * dp)),
            (Side::Outside, shell(r - 0.5 * dp, r + 2.5 * dp)),
            (Side::Both, shell(r - 2.5 * dp, r + 2.5 * dp)),
        ];
        for (side, want) in cases {
            let pts = mesh_surface_points(&idx, &s, origin, dp, 3, side);
            assert!(
                rel(pts.len() as f64, want) < 0.03,
                "{side:?}: {} vs {want}",
                pts.len()
            );
            assert!(is_sorted_unique(&pts));
            for &n in &pts {
                let p = node_pos(origin, dp, n);
                let rp = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
                match side {
                    Side::Inside => assert!(rp < r + 0.5 * dp + 1e-9 && rp > r - 2.5 * dp - 0.01),
                    Side::Outside => assert!(rp > r - 0.5 * dp - 0.01 && rp < r + 2.5 * dp + 1e-9),
                    Side::Both => assert!((rp - r).abs() < 2.5 * dp + 0.01),
                }
            }
            // Deterministic.
            assert_eq!(pts, mesh_surface_points(&idx, &s, origin, dp, 3, side));
        }
    }

    #[test]
    fn flood_fill_hollow_box() {
        // Walls: the surface of the index cube 0..=10.
        let mut walls = HashSet::new();
        for i in 0..=10i64 {
            for j in 0..=10i64 {
                for k in 0..=10i64 {
                    if [i, j, k].iter().any(|&c| c == 0 || c == 10) {
                        walls.insert([i, j, k]);
                    }
                }
            }
        }
        let inner = flood_fill(&walls, [5, 5, 5], [-2; 3], [12; 3], 3).unwrap();
        assert_eq!(inner.len(), 9 * 9 * 9);
        assert!(is_sorted_unique(&inner));
        assert_eq!(inner[0], [1, 1, 1]);
        assert_eq!(*inner.last().unwrap(), [9, 9, 9]);
        let outer = flood_fill(&walls, [-2, 3, 12], [-2; 3], [12; 3], 3).unwrap();
        assert_eq!(outer.len(), 15 * 15 * 15 - 11 * 11 * 11);
        assert!(is_sorted_unique(&outer));
        // A hole in the wall connects the two.
        let mut leaky = walls.clone();
        leaky.remove(&[10, 5, 5]);
        let all = flood_fill(&leaky, [5, 5, 5], [-2; 3], [12; 3], 3).unwrap();
        assert_eq!(all.len(), 15 * 15 * 15 - walls.len() + 1);
        // The box limits the fill.
        let clipped = flood_fill(&walls, [5, 5, 5], [3; 3], [6; 3], 3).unwrap();
        assert_eq!(clipped.len(), 4 * 4 * 4);
    }

    #[test]
    fn flood_fill_errors_and_2d() {
        let mut walls = HashSet::new();
        walls.insert([1, 1, 0]);
        assert!(matches!(
            flood_fill(&walls, [1, 1, 0], [0; 3], [3; 3], 3),
            Err(SolverError::InvalidArgument(_))
        ));
        assert!(flood_fill(&walls, [9, 1, 0], [0; 3], [3; 3], 3).is_err());
        assert!(flood_fill(&walls, [0, 0, 0], [0; 3], [3; 3], 4).is_err());
        assert!(flood_fill(&walls, [0, 0, 0], [2; 3], [1; 3], 3).is_err());
        assert!(flood_fill(&walls, [0, 0, 0], [i64::MIN; 3], [i64::MAX; 3], 3).is_err());
        assert!(flood_fill(&walls, [0, 0, 1], [0; 3], [3; 3], 2).is_err());
        // 2D: a square ring 0..=6 encloses 5 x 5 nodes; k bounds are ignored.
        let mut ring = HashSet::new();
        for i in 0..=6i64 {
            for j in 0..=6i64 {
                if i == 0 || j == 0 || i == 6 || j == 6 {
                    ring.insert([i, j, 0]);
                }
            }
        }
        let inner = flood_fill(&ring, [3, 3, 0], [-1, -1, -5], [7, 7, 5], 2).unwrap();
        assert_eq!(inner.len(), 25);
        assert!(inner.iter().all(|n| n[2] == 0));
        let outer = flood_fill(&ring, [-1, -1, 0], [-1, -1, 0], [7, 7, 0], 2).unwrap();
        assert_eq!(outer.len(), 81 - 49);
    }

    #[test]
    fn flood_fill_large_box_is_lean() {
        // 200^3 = 8 million nodes, no walls: everything is filled.
        let all = flood_fill(&HashSet::new(), [0, 0, 0], [0; 3], [199; 3], 3).unwrap();
        assert_eq!(all.len(), 8_000_000);
        assert_eq!(all[1], [0, 0, 1]);
    }

    #[test]
    fn inside_points_cube_and_sphere() {
        let c = cube();
        let idx = c.index();
        let o = [0.01; 3];
        let pts = inside_points(&idx, o, 0.1, [-3; 3], [13; 3], 0.0);
        assert_eq!(pts.len(), 1000);
        assert!(is_sorted_unique(&pts));
        assert_eq!(pts[0], [0, 0, 0]);
        let deep = inside_points(&idx, o, 0.1, [-3; 3], [13; 3], 0.15);
        assert_eq!(deep.len(), 343);
        assert!(deep.iter().all(|n| n.iter().all(|&i| (2..=8).contains(&i))));
        // Only part of the cube in the box.
        assert_eq!(
            inside_points(&idx, o, 0.1, [0; 3], [4, 9, 9], 0.0).len(),
            500
        );
        // Rays exactly through the cube's edges and face diagonals (origin at 0).
        let on_grid = inside_points(&idx, [0.0; 3], 0.25, [-2; 3], [6; 3], 0.0);
        // Interior nodes 1..=3 for sure; nodes on the faces may go either way.
        assert!(
            on_grid.len() >= 27 && on_grid.len() <= 125,
            "{}",
            on_grid.len()
        );
        for n in &on_grid {
            assert!(n.iter().all(|&i| (0..=4).contains(&i)));
        }

        let r: f64 = 1.0;
        let s = icosphere(r, 5);
        let si = s.index();
        let dp: f64 = 0.05;
        let origin = [0.013, 0.007, -0.021];
        let pts = inside_points(&si, origin, dp, [-25; 3], [25; 3], 0.0);
        let want = 4.0 / 3.0 * PI * r.powi(3) / dp.powi(3);
        assert!(
            rel(pts.len() as f64, want) < 0.02,
            "{} vs {want}",
            pts.len()
        );
        // Same as per-node contains().
        let direct = (-25..=25i64)
            .flat_map(|i| (-25..=25i64).flat_map(move |j| (-25..=25i64).map(move |k| [i, j, k])))
            .filter(|&n| si.contains(node_pos(origin, dp, n)))
            .count();
        assert_eq!(pts.len(), direct);
        let deep = inside_points(&si, origin, dp, [-25; 3], [25; 3], 0.3);
        let want = 4.0 / 3.0 * PI * 0.7f64.powi(3) / dp.powi(3);
        assert!(
            rel(deep.len() as f64, want) < 0.03,
            "{} vs {want}",
            deep.len()
        );
        assert!(inside_points(&si, origin, 0.0, [-25; 3], [25; 3], 0.0).is_empty());
    }

    #[test]
    fn slice_of_cube_is_a_square() {
        let c = cube();
        let segs = slice_mesh_2d(&c, [0.0, 0.0, 0.5], [0.0, 0.0, 2.0], [1.0, 0.0, 0.0]);
        assert_eq!(segs.len(), 8);
        let len: f64 = segs
            .iter()
            .map(|[a, b]| ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt())
            .sum();
        assert!((len - 4.0).abs() < 1e-12);
        for p in segs.iter().flatten() {
            let on_edge = (p[0].abs() < 1e-12 || (p[0] - 1.0).abs() < 1e-12)
                && (-1e-12..=1.0 + 1e-12).contains(&p[1])
                || (p[1].abs() < 1e-12 || (p[1] - 1.0).abs() < 1e-12)
                    && (-1e-12..=1.0 + 1e-12).contains(&p[0]);
            assert!(on_edge, "{p:?}");
        }
        // Slicing in the y = 0.25 plane with in-plane x along +x: e2 = n x e1 = -z for n = +y.
        let segs = slice_mesh_2d(&c, [0.0, 0.25, 0.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]);
        let len: f64 = segs
            .iter()
            .map(|[a, b]| ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt())
            .sum();
        assert!((len - 4.0).abs() < 1e-12);
        assert!(segs
            .iter()
            .flatten()
            .all(|p| p[1] <= 1e-12 && p[1] >= -1.0 - 1e-12));
        // Degenerate inputs.
        assert!(slice_mesh_2d(&c, [0.0; 3], [0.0; 3], [1.0, 0.0, 0.0]).is_empty());
        let segs = slice_mesh_2d(&c, [0.5; 3], [0.0, 0.0, 1.0], [0.0, 0.0, 1.0]);
        assert_eq!(segs.len(), 8);
        // A plane missing the cube.
        assert!(slice_mesh_2d(&c, [0.0, 0.0, 2.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]).is_empty());
        // Equator of a sphere: a polygon of length close to 2 pi.
        let s = icosphere(1.0, 4);
        let segs = slice_mesh_2d(&s, [0.0, 0.0, 0.1], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]);
        let len: f64 = segs
            .iter()
            .map(|[a, b]| ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt())
            .sum();
        let want = 2.0 * PI * (1.0f64 - 0.01).sqrt();
        assert!(rel(len, want) < 0.01, "{len} vs {want}");
    }

    #[test]
    fn slice_points_and_fill_2d() {
        let c = cube();
        let segs = slice_mesh_2d(&c, [0.0, 0.0, 0.5], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]);
        let o = [0.01, 0.01];
        let wall = segments_to_points(&segs, o, 0.1);
        assert_eq!(wall.len(), 11 * 11 - 9 * 9);
        assert!(is_sorted_unique(&wall));
        assert!(wall.iter().all(|n| n[2] == 0));
        let blocked: HashSet<[i64; 3]> = wall.iter().copied().collect();
        let fluid = flood_fill(&blocked, [5, 5, 0], [-3, -3, 0], [13, 13, 0], 2).unwrap();
        assert_eq!(fluid.len(), 81);
        // A diagonal segment: nodes within 0.5 dp of the line y = x from 0 to 1.
        let diag = segments_to_points(&[[[0.0, 0.0], [1.0, 1.0]]], [0.0, 0.0], 0.1);
        let brute = (-5..=15i64)
            .flat_map(|i| (-5..=15i64).map(move |j| (i, j)))
            .filter(|&(i, j)| {
                let (x, y) = (0.1 * i as f64, 0.1 * j as f64);
                let t = ((x + y) / 2.0).clamp(0.0, 1.0);
                (x - t).powi(2) + (y - t).powi(2) <= 0.05f64.powi(2)
            })
            .count();
        assert_eq!(diag.len(), brute);
        assert!(segments_to_points(&segs, o, f64::NAN).is_empty());
    }

    #[test]
    fn random_boxes_contains_agrees_with_inside_points() {
        // A cube rotated off-axis, checked against per-node contains().
        let m = cube().transformed(1.3, [17.0, 31.0, 5.0], [0.1, -0.2, 0.05]);
        let idx = m.index();
        let mut rng = Lcg(99);
        for _ in 0..3 {
            let origin = [rng.next() * 0.1, rng.next() * 0.1, rng.next() * 0.1];
            let dp: f64 = 0.07 + 0.05 * rng.next();
            let pts = inside_points(&idx, origin, dp, [-40; 3], [40; 3], 0.0);
            let want = 1.3f64.powi(3) / dp.powi(3);
            assert!(rel(pts.len() as f64, want) < 0.1, "{} vs {want}", pts.len());
            for n in pts.iter().step_by(7) {
                assert!(idx.contains(node_pos(origin, dp, *n)));
            }
        }
    }
}

/// Particles on concentric rings filling the annulus `r_in <= r <= r_out` about `center` in the
/// plane `z = center[2]` (2D): rings at `r_in + (k + 1/2) dp`, each with `round(2 pi r / dp)`
/// particles (at least one) evenly spaced, every other ring turned by half a spacing. A
/// circular wall or body built this way is smooth at any spacing, where a lattice circle is a
/// staircase that paddles the fluid when it turns.
pub fn ring_points(center: [f64; 3], r_in: f64, r_out: f64, dp: f64) -> Vec<[f64; 3]> {
    let rings = ((r_out - r_in) / dp + 1e-9).floor().max(0.0) as usize;
    let mut out = Vec::new();
    for k in 0..rings {
        let r = r_in + (k as f64 + 0.5) * dp;
        let n = ((2.0 * std::f64::consts::PI * r / dp).round() as usize).max(1);
        let stagger = if k % 2 == 1 { 0.5 } else { 0.0 };
        for i in 0..n {
            let th = 2.0 * std::f64::consts::PI * (i as f64 + stagger) / n as f64;
            out.push([center[0] + r * th.cos(), center[1] + r * th.sin(), center[2]]);
        }
    }
    out
}

#[cfg(test)]
mod ring_tests {
    use super::ring_points;

    #[test]
    fn rings_fill_the_annulus_at_the_spacing() {
        let (r_in, r_out, dp) = (1.0e-3, 2.0e-3, 5.0e-5);
        let pts = ring_points([0.1, 0.2, 0.0], r_in, r_out, dp);
        // 20 rings; the particle count is the annulus area over dp^2 within the rounding.
        let area = std::f64::consts::PI * (r_out * r_out - r_in * r_in);
        assert!(((pts.len() as f64) / (area / (dp * dp)) - 1.0).abs() < 0.01, "{} particles", pts.len());
        for p in &pts {
            let r = ((p[0] - 0.1).powi(2) + (p[1] - 0.2).powi(2)).sqrt();
            assert!(r > r_in && r < r_out, "r = {r}");
        }
        // A disc from the centre: the first ring at dp/2 has 3 particles.
        assert_eq!(ring_points([0.0; 3], 0.0, 1.0e-3, 1.0e-3).len(), 3);
    }
}

/// A flat sheet wall: the segment (2D, one edge) or rectangle (3D, two perpendicular edges)
/// from `corner` along `edges`, one particle thick (see `Simulation::add_sheet`).
#[derive(Clone, Debug, PartialEq)]
pub struct FlatSheet {
    /// One corner (m).
    pub corner: [f64; 3],
    /// The edges from it (m): one in 2D, two perpendicular ones in 3D.
    pub edges: Vec<[f64; 3]>,
}

impl FlatSheet {
    /// Particles on the sheet: a grid of `ceil(|e| / dp)` equal intervals along each edge, the
    /// rims included, so that no two neighbours are more than `dp` apart.
    pub fn points(&self, dp: f64) -> Vec<[f64; 3]> {
        let counts: Vec<usize> = self.edges.iter().map(|e| ((norm(*e) / dp) - 1e-9).ceil().max(1.0) as usize).collect();
        let mut out = vec![self.corner];
        for (e, n) in self.edges.iter().zip(&counts) {
            out = out
                .iter()
                .flat_map(|p| (0..=*n).map(move |i| {
                    let t = i as f64 / *n as f64;
                    [p[0] + t * e[0], p[1] + t * e[1], p[2] + t * e[2]]
                }))
                .collect();
        }
        out
    }

    /// Distance from `p` to the sheet (m).
    pub fn distance(&self, p: [f64; 3]) -> f64 {
        let mut q = self.corner;
        for e in &self.edges {
            let l2 = dot(*e, *e);
            let d = [p[0] - self.corner[0], p[1] - self.corner[1], p[2] - self.corner[2]];
            let t = if l2 > 0.0 { (dot(d, *e) / l2).clamp(0.0, 1.0) } else { 0.0 };
            for k in 0..3 {
                q[k] += t * e[k];
            }
        }
        norm([p[0] - q[0], p[1] - q[1], p[2] - q[2]])
    }

    /// The lattice nodes within half a spacing of the sheet: no fluid starts there.
    pub fn nodes(&self, lat: &crate::shapes::Lattice) -> Vec<[i64; 3]> {
        let mut lo = self.corner;
        let mut hi = self.corner;
        for e in &self.edges {
            for k in 0..3 {
                let (a, b) = (lo[k] + e[k].min(0.0), hi[k] + e[k].max(0.0));
                (lo[k], hi[k]) = (a, b);
            }
        }
        let (a, b) = lat.range(lo, hi, lat.dp);
        lat.select(a, b, |p| self.distance(p) < 0.5 * lat.dp - 1e-9 * lat.dp)
    }
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

#[cfg(test)]
mod sheet_tests {
    use super::FlatSheet;
    use crate::shapes::Lattice;

    #[test]
    fn a_sheet_is_one_layer_at_most_a_spacing_apart_and_takes_the_nodes_beside_it() {
        let lat = Lattice { origin: [0.0; 3], dp: 0.01, dim: 2 };
        let s = FlatSheet { corner: [0.2, 0.0, 0.0], edges: vec![[0.0, 0.105, 0.0]] };
        let pts = s.points(lat.dp);
        assert_eq!(pts.len(), 12);
        assert!(pts.windows(2).all(|w| (w[1][1] - w[0][1] - 0.105 / 11.0).abs() < 1e-12));
        // The sheet runs through the column of nodes x = 0.2: those are taken, no others.
        let nodes = s.nodes(&lat);
        assert!(nodes.iter().all(|n| n[0] == 20), "{nodes:?}");
        assert_eq!(nodes.len(), 11);
        // A rectangle in 3D: distance to an edge and to the face.
        let r = FlatSheet { corner: [0.0; 3], edges: vec![[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]] };
        assert!((r.distance([0.5, 0.5, 0.3]) - 0.3).abs() < 1e-12);
        assert!((r.distance([1.3, 0.5, 0.4]) - 0.5).abs() < 1e-12);
        assert_eq!(r.points(0.25).len(), 25);
    }
}
