//! The cell grid.
//!
//! * Cells are anchored to a global lattice (cell `k` along an axis spans
//!   `[anchor + k cs, anchor + (k+1) cs)`), so the order of particles sorted by cell does not
//!   depend on where the grid window currently lies.
//! * The window covers only the fluid's bounding box plus one support radius: boundary
//!   particles outside it are sorted to the end of their set and never looked at, and a
//!   boundary cell with no fluid in its neighbourhood is skipped by the interaction loop.
//!   Cost follows the fluid, not the box.
//! * Cells are half the support (h) wide: a particle's neighbours lie in the 5^D cells around
//!   its own, a volume of 125 h^3 in 3D against 216 h^3 for cells of 2h, so 40 % fewer
//!   candidates are tested (the classic 2h cells of DualSPHysics are `CELL_DIVISION = 1`).
//! * Cells are numbered `c0 + n0 (c1 + n1 c2)` over the grid axes (a permutation of x, y, z
//!   with the slowest being the non-periodic axis with the most cells, see `CellGrid::axes`),
//!   so the cells `c0-2..=c0+2` of one row are one contiguous index range: 5 ranges per
//!   particle in 2D, 25 in 3D, trimmed per particle to the cells its support reaches.
//! * A periodic axis spans its period exactly with `n = floor(L / cell)` cells (at least 5) of
//!   size `L / n`; neighbours across the seam come with a position shift of +-L.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::error::{Result, SolverError};
use crate::math::{Dim, Real, VectorOps};

/// Periodic axes: `Some((lo, hi))` makes that axis periodic with period `hi - lo`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Periodicity {
    /// Per axis (x, y, z).
    pub axes: [Option<(f64, f64)>; 3],
}

/// Cells per kernel support along an axis.
pub const CELL_DIVISION: usize = 2;
/// Reach of the neighbourhood in cells.
const REACH: i64 = CELL_DIVISION as i64;
/// Most ranges one particle can have: (2R+1)^2 rows, each split per cell when x is periodic.
const MAX_RANGES: usize = (2 * CELL_DIVISION + 1) * (2 * CELL_DIVISION + 1) * (2 * CELL_DIVISION + 1);

/// Up to `MAX_RANGES` contiguous index ranges of neighbour candidates, each with the position shift to
/// add to the neighbour's position (non-zero only across a periodic seam).
#[derive(Clone, Copy, Debug)]
pub struct NeighbourRows<V> {
    /// `(start, end)` index ranges into the sorted particle set.
    pub ranges: [(u32, u32); MAX_RANGES],
    /// Shift for each range (m).
    pub shifts: [V; MAX_RANGES],
    /// Number of valid entries.
    pub len: usize,
}

/// One row of candidate cells of a cell's neighbourhood, before trimming to a particle: the
/// cells `dx0..=dx1` (offsets from the particle's cell along the fastest grid axis) of the row
/// at offsets `(dy, dz)` along grid axes 1 and 2, the first of them at window-linear index
/// `cell0`.
#[derive(Clone, Copy, Debug, Default)]
struct Span {
    cell0: u32,
    dx0: i8,
    dx1: i8,
    dy: i8,
    dz: i8,
}

/// The candidate rows of one cell, from which [`CellGrid::trim`] keeps, for one particle, only
/// the cells that intersect its support sphere (84 of the 125 cells on average in 3D, 21 of
/// 25 in 2D). Computed once per cell, trimmed once per particle.
#[derive(Clone, Copy, Debug)]
pub struct CellSpans<V> {
    spans: [Span; MAX_RANGES],
    shifts: [V; MAX_RANGES],
    len: usize,
    /// Lower corner of the cell (m).
    origin: [f32; 3],
}

impl<V: VectorOps<Real>> CellSpans<V> {
    /// No rows yet: a table for [`CellGrid::spans_into`] to fill.
    pub fn empty() -> Self {
        CellSpans { spans: [Span::default(); MAX_RANGES], shifts: [V::ZERO; MAX_RANGES], len: 0, origin: [0.0; 3] }
    }
}

impl<V> CellSpans<V> {
    /// No candidate rows at all (nothing of the set near this cell).
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// No rows (the table's storage is kept, not zeroed).
    pub fn clear(&mut self) {
        self.len = 0;
    }
}

/// The cell grid of one step: window, cell starts of both particle sets.
#[derive(Clone, Debug)]
pub struct CellGrid {
    /// Physical axis of each grid axis, fastest-varying first: cells are numbered
    /// `c[a0] + n[a0] (c[a1] + n[a1] c[a2])`. The slowest is the non-periodic axis with the most
    /// cells, so that the slabs of the symmetric fluid loop are as many as possible (in 2D
    /// `a2` is the unused third axis).
    pub axes: [usize; 3],
    /// Cell edge per axis (m).
    pub cell_size: [f64; 3],
    /// Global lattice anchor per axis (m).
    pub anchor: [f64; 3],
    /// Global cell coordinate of the window's first cell.
    pub lo: [i64; 3],
    /// Cells per axis in the window.
    pub n: [usize; 3],
    /// Period per axis (m), 0 if not periodic.
    pub period: [f64; 3],
    /// Cell of each fluid particle (window-linear index), after sorting.
    pub fluid_cell: Vec<u32>,
    /// Cell of each active boundary particle, after sorting.
    pub bound_cell: Vec<u32>,
    /// `fluid_start[c]..fluid_start[c+1]` are the fluid particles of cell c.
    pub fluid_start: Vec<u32>,
    /// Same for boundary particles.
    pub bound_start: Vec<u32>,
    /// Number of boundary particles inside the window (they come first after sorting).
    pub bound_active: usize,
}

impl<V: VectorOps<Real>> NeighbourRows<V> {
    /// No ranges.
    pub fn empty() -> Self {
        NeighbourRows { ranges: [(0, 0); MAX_RANGES], shifts: [V::ZERO; MAX_RANGES], len: 0 }
    }
}

impl Default for CellGrid {
    fn default() -> Self {
        CellGrid {
            axes: [0, 1, 2],
            cell_size: [0.0; 3],
            anchor: [0.0; 3],
            lo: [0; 3],
            n: [0; 3],
            period: [0.0; 3],
            fluid_cell: Vec::new(),
            bound_cell: Vec::new(),
            fluid_start: Vec::new(),
            bound_start: Vec::new(),
            bound_active: 0,
        }
    }
}

impl CellGrid {
    /// The slowest-varying axis in dimension `dim` (physical index).
    pub fn slow_axis(&self, dim: usize) -> usize {
        self.axes[dim - 1]
    }

    /// Cells in one layer across the slowest axis.
    pub fn layer_cells(&self, dim: usize) -> usize {
        self.axes[..dim - 1].iter().map(|&k| self.n[k]).product()
    }

    /// Total cells in the window.
    pub fn cells(&self) -> usize {
        self.n[0] * self.n[1] * self.n[2]
    }

    /// Choose the window for this step from the fluid's bounding box.
    ///
    /// `dim` is 2 or 3; `support` the kernel support 2h (m).
    pub fn plan(
        dim: usize,
        support: f64,
        fluid_lo: [f32; 3],
        fluid_hi: [f32; 3],
        periodic: &Periodicity,
    ) -> Result<Self> {
        let mut g = CellGrid::default();
        // Slightly larger than 2h so that rounding in the cell computation can never hide a
        // neighbour that is just inside the support.
        let cs = support * (1.0 + 1e-4) / CELL_DIVISION as f64;
        for k in 0..3 {
            if k >= dim {
                g.cell_size[k] = cs;
                g.n[k] = 1;
                continue;
            }
            match periodic.axes[k] {
                Some((lo, hi)) => {
                    let l = hi - lo;
                    let n = (l / cs).floor() as usize;
                    if n < 2 * CELL_DIVISION + 1 {
                        return Err(SolverError::InvalidArgument(format!(
                            "periodic axis {k} spans {l} m, less than {} kernel supports ({} m)",
                            (2 * CELL_DIVISION + 1) as f64 / CELL_DIVISION as f64,
                            (2 * CELL_DIVISION + 1) as f64 * cs
                        )));
                    }
                    g.cell_size[k] = l / n as f64;
                    g.anchor[k] = lo;
                    g.lo[k] = 0;
                    g.n[k] = n;
                    g.period[k] = l;
                }
                None => {
                    g.cell_size[k] = cs;
                    let a = ((fluid_lo[k] as f64 - support * 1.0001) / cs).floor() as i64;
                    let b = ((fluid_hi[k] as f64 + support * 1.0001) / cs).floor() as i64;
                    g.lo[k] = a;
                    g.n[k] = (b - a + 1).max(1) as usize;
                }
            }
        }
        // Slowest: the axis with the most cells among the non-periodic ones (among all when
        // every axis is periodic; the lowest-numbered on ties); fastest: a non-periodic one if
        // any (rows stay one range per row).
        let mut order: Vec<usize> = (0..dim).collect();
        let slow = *order.iter().rev().max_by_key(|&&k| (periodic.axes[k].is_none(), g.n[k])).unwrap_or(&(dim - 1));
        order.retain(|&k| k != slow);
        order.sort_by_key(|&k| periodic.axes[k].is_some());
        order.push(slow);
        if dim == 2 {
            order.push(2);
        }
        g.axes = [order[0], order[1], order[2]];
        let cells = g.n[0] as u128 * g.n[1] as u128 * g.n[2] as u128;
        if cells > u32::MAX as u128 / 2 {
            return Err(SolverError::InvalidArgument(format!(
                "cell grid of {}x{}x{} cells is too large: the fluid has spread over an absurd box \
                 (a blow-up?)",
                g.n[0], g.n[1], g.n[2]
            )));
        }
        Ok(g)
    }

    /// Window-linear cell index of a point, or `None` when outside the window.
    #[inline(always)]
    fn cell_of(&self, p: [f32; 3], dim: usize) -> Option<u32> {
        let mut c = [0i64; 3];
        for k in 0..dim {
            let g = ((p[k] as f64 - self.anchor[k]) / self.cell_size[k]).floor() as i64 - self.lo[k];
            if self.period[k] > 0.0 {
                c[k] = g.clamp(0, self.n[k] as i64 - 1);
            } else {
                if g < 0 || g >= self.n[k] as i64 {
                    return None;
                }
                c[k] = g;
            }
        }
        let [a0, a1, a2] = self.axes;
        Some((c[a0] as usize + self.n[a0] * (c[a1] as usize + self.n[a1] * c[a2] as usize)) as u32)
    }

    /// Counting sort of one particle set by cell. Returns the stable permutation, the cell of
    /// each kept particle, the cell starts, and how many particles are inside the window
    /// (outside ones are placed last, in their original order).
    pub fn sort_set<V: VectorOps<Real>>(&self, pos: &[V], dim: usize) -> (Vec<u32>, Vec<u32>, Vec<u32>, usize) {
        let cells = self.cells();
        let outside = cells as u32;
        let keys: Vec<u32> = pos
            .par_iter()
            .map(|p| self.cell_of(p.to3(), dim).unwrap_or(outside))
            .collect();
        let mut count = vec![0u32; cells + 2];
        for &k in &keys {
            count[k as usize + 1] += 1;
        }
        for c in 1..count.len() {
            count[c] += count[c - 1];
        }
        let start: Vec<u32> = count[..=cells].to_vec();
        let inside = count[cells] as usize;
        let mut next = count;
        let mut order = vec![0u32; pos.len()];
        for (i, &k) in keys.iter().enumerate() {
            let slot = &mut next[k as usize];
            order[*slot as usize] = i as u32;
            *slot += 1;
        }
        let sorted_cells: Vec<u32> = order[..inside].iter().map(|&i| keys[i as usize]).collect();
        (order, sorted_cells, start, inside)
    }

    /// Decompose a window-linear cell index.
    #[inline(always)]
    pub fn coords(&self, c: u32) -> [i64; 3] {
        let [a0, a1, a2] = self.axes;
        let c = c as usize;
        let rest = c / self.n[a0];
        let mut out = [0i64; 3];
        out[a0] = (c % self.n[a0]) as i64;
        out[a1] = (rest % self.n[a1]) as i64;
        out[a2] = (rest / self.n[a1]) as i64;
        out
    }

    /// Visit the rows of cell `c`'s neighbourhood: for each offset `(d1, d2)` along grid axes
    /// 1 and 2 (slowest outermost), the cells of the row along the fastest axis as
    /// `(first cell, offset of the first cell along the fastest axis, cell count, d1, d2, shift)`:
    /// one run of up to 5 cells, or one run per cell when the fastest axis is periodic (the
    /// seam may split the row). Cells outside a non-periodic window are left out.
    fn for_each_row<D: Dim>(&self, c: u32, mut f: impl FnMut(usize, i64, i64, i64, i64, [f32; 3])) {
        let [a0, a1, a2] = self.axes;
        let cc = self.coords(c);
        let r2 = if a2 < D::D { REACH } else { 0 };
        for d2 in -r2..=r2 {
            let Some((g2, s2)) = self.wrap(a2, cc[a2] + d2) else { continue };
            for d1 in -REACH..=REACH {
                let Some((g1, s1)) = self.wrap(a1, cc[a1] + d1) else { continue };
                let row = self.n[a0] * (g1 as usize + self.n[a1] * g2 as usize);
                let mut shift3 = [0.0f32; 3];
                shift3[a1] = s1;
                shift3[a2] = s2;
                if self.period[a0] > 0.0 {
                    for d0 in -REACH..=REACH {
                        let Some((g0, s0)) = self.wrap(a0, cc[a0] + d0) else { continue };
                        let mut sh = shift3;
                        sh[a0] = s0;
                        f(row + g0 as usize, d0, 1, d1, d2, sh);
                    }
                } else {
                    let x0 = (cc[a0] - REACH).max(0);
                    let x1 = (cc[a0] + REACH).min(self.n[a0] as i64 - 1);
                    f(row + x0 as usize, x0 - cc[a0], x1 - x0 + 1, d1, d2, shift3);
                }
            }
        }
    }

    /// The neighbour-candidate rows of cell `c` in a set with cell starts `start`.
    pub fn rows<D: Dim>(&self, c: u32, start: &[u32]) -> NeighbourRows<D::V> {
        let mut out = NeighbourRows::empty();
        self.for_each_row::<D>(c, |cell0, _, count, _, _, shift3| {
            let (a, b) = (start[cell0], start[cell0 + count as usize]);
            if a < b {
                out.ranges[out.len] = (a, b);
                out.shifts[out.len] = D::V::from3(shift3);
                out.len += 1;
            }
        });
        out
    }

    /// The candidate rows of cell `c` in a set with cell starts `start`, for [`CellGrid::trim`].
    /// Rows without any particle are left out, and so are rows whose particles all have sorted
    /// indices below `after` (0 keeps every row; the symmetric fluid loop passes the cell's
    /// first particle, which drops the half of the rows that only hold pairs it evaluates from
    /// the other side).
    pub fn spans<D: Dim>(&self, c: u32, start: &[u32], after: u32) -> CellSpans<D::V> {
        let mut out = CellSpans::empty();
        self.spans_into::<D>(c, start, after, &mut out);
        out
    }

    /// [`CellGrid::spans`] written over `out`, which the loops keep per thread and refill when
    /// the cell changes: building the table afresh zeroed and moved two 125-entry arrays per
    /// cell, which cost 17 % of a 2D run's time (cells hold two particles there).
    #[inline]
    pub fn spans_into<D: Dim>(&self, c: u32, start: &[u32], after: u32, out: &mut CellSpans<D::V>) {
        out.len = 0;
        let cc = self.coords(c);
        for (k, o) in out.origin.iter_mut().enumerate().take(D::D) {
            *o = (self.anchor[k] + (self.lo[k] + cc[k]) as f64 * self.cell_size[k]) as f32;
        }
        self.for_each_row::<D>(c, |cell0, d0, count, d1, d2, shift3| {
            let end = start[cell0 + count as usize];
            if start[cell0] < end && end > after {
                out.spans[out.len] = Span { cell0: cell0 as u32, dx0: d0 as i8, dx1: (d0 + count - 1) as i8, dy: d1 as i8, dz: d2 as i8 };
                out.shifts[out.len] = D::V::from3(shift3);
                out.len += 1;
            }
        });
    }

    /// The candidate ranges of a particle at `p` in the cell of `spans`: only cells whose
    /// nearest point lies within the support (`support2` = (2h)^2, widened by 0.1 % so that
    /// rounding never drops a cell that holds a neighbour). The ranges come in the same order,
    /// and hold the same particles in the same order, as those of [`CellGrid::rows`] minus
    /// the cells out of reach, so results do not change by a bit.
    #[inline(always)]
    pub fn trim<D: Dim>(&self, spans: &CellSpans<D::V>, p: D::V, start: &[u32], support2: Real, out: &mut NeighbourRows<D::V>) {
        let lim = support2 * 1.001;
        // Squared distance from p to the cells at offsets -2..=2 along each axis.
        let mut d2 = [[0.0 as Real; 5]; 3];
        for (i, dk) in d2.iter_mut().enumerate() {
            let k = self.axes[i];
            if k >= D::D {
                continue;
            }
            let cs = self.cell_size[k] as Real;
            let f = (p.get(k) - spans.origin[k]).clamp(0.0, cs);
            let (below, above) = (f, cs - f);
            *dk = [(below + cs).powi(2), below * below, 0.0, above * above, (above + cs).powi(2)];
        }
        out.len = 0;
        for i in 0..spans.len {
            let sp = spans.spans[i];
            let r2 = d2[1][(sp.dy + 2) as usize] + d2[2][(sp.dz + 2) as usize];
            if r2 >= lim {
                continue;
            }
            let rem = lim - r2;
            let lo = if d2[0][0] < rem { -2 } else if d2[0][1] < rem { -1 } else { 0 };
            let hi = if d2[0][4] < rem { 2 } else if d2[0][3] < rem { 1 } else { 0 };
            let (lo, hi) = (lo.max(sp.dx0), hi.min(sp.dx1));
            if lo > hi {
                continue;
            }
            let c0 = sp.cell0 as usize + (lo - sp.dx0) as usize;
            let c1 = sp.cell0 as usize + (hi - sp.dx0) as usize + 1;
            let (a, b) = (start[c0], start[c1]);
            if a < b {
                out.ranges[out.len] = (a, b);
                out.shifts[out.len] = spans.shifts[i];
                out.len += 1;
            }
        }
    }

    /// Wrap a cell coordinate on axis `k`: the in-window coordinate and the shift (m) to add to
    /// the positions of particles found there, or None if outside a non-periodic window.
    #[inline(always)]
    fn wrap(&self, k: usize, c: i64) -> Option<(i64, f32)> {
        let n = self.n[k] as i64;
        if c >= 0 && c < n {
            return Some((c, 0.0));
        }
        if self.period[k] > 0.0 {
            if c < 0 {
                Some((c + n, -self.period[k] as f32))
            } else {
                Some((c - n, self.period[k] as f32))
            }
        } else {
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::D2;
    use glam::Vec2;

    fn lcg(seed: &mut u64) -> f32 {
        *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((*seed >> 33) as f64 / (1u64 << 31) as f64) as f32
    }

    /// The trimmed ranges of every particle hold exactly the neighbours of the untrimmed rows,
    /// in the same order, and fewer candidates.
    fn assert_trim_keeps_every_pair<D: Dim>(g: &CellGrid, sorted: &[D::V], support: f64) {
        let s2 = (support * support) as Real;
        let (mut full, mut trimmed) = (0usize, 0usize);
        let mut rows_t = NeighbourRows::<D::V>::empty();
        for (a, &pa) in sorted.iter().enumerate() {
            let cell = g.fluid_cell[a];
            let rows = g.rows::<D>(cell, &g.fluid_start);
            g.trim::<D>(&g.spans::<D>(cell, &g.fluid_start, 0), pa, &g.fluid_start, s2, &mut rows_t);
            let hits = |rows: &NeighbourRows<D::V>, count: &mut usize| {
                let mut v = Vec::new();
                for r in 0..rows.len {
                    let (s, e) = rows.ranges[r];
                    *count += (e - s) as usize;
                    for b in s..e {
                        let d = pa - (sorted[b as usize] + rows.shifts[r]);
                        if b as usize != a && d.length_squared() < s2 {
                            v.push(b);
                        }
                    }
                }
                v
            };
            let all = hits(&rows, &mut full);
            assert_eq!(all, hits(&rows_t, &mut trimmed), "particle {a}");
            // The symmetric loop's rows (those not wholly before the cell) hold every pair
            // with a later particle.
            g.trim::<D>(&g.spans::<D>(cell, &g.fluid_start, g.fluid_start[cell as usize]), pa, &g.fluid_start, s2, &mut rows_t);
            let later = |v: Vec<u32>| v.into_iter().filter(|&b| b as usize > a).collect::<Vec<_>>();
            assert_eq!(later(all), later(hits(&rows_t, &mut 0)), "particle {a}, later neighbours");
        }
        assert!(trimmed < full, "trimming removed no candidate ({trimmed} of {full})");
    }

    /// All pairs within the support found through the grid equal brute force, including pairs
    /// across a periodic seam in x.
    #[test]
    fn grid_neighbours_equal_brute_force_with_periodic_x() {
        let mut seed = 7u64;
        let support = 0.1f64;
        let (lx, ly) = (1.0f32, 0.6f32);
        let pos: Vec<Vec2> = (0..600).map(|_| Vec2::new(lcg(&mut seed) * lx, lcg(&mut seed) * ly)).collect();
        for periodic_x in [false, true] {
            let per = Periodicity { axes: [if periodic_x { Some((0.0, lx as f64)) } else { None }, None, None] };
            let mut g = CellGrid::plan(2, support, [0.0, 0.0, 0.0], [lx, ly, 0.0], &per).expect("plan");
            let (order, cells, start, inside) = g.sort_set(&pos, 2);
            assert_eq!(inside, pos.len());
            g.fluid_start = start;
            g.fluid_cell = cells;
            let sorted: Vec<Vec2> = order.iter().map(|&i| pos[i as usize]).collect();
            let mut via_grid = Vec::new();
            for a in 0..sorted.len() {
                let rows = g.rows::<D2>(g.fluid_cell[a], &g.fluid_start);
                for r in 0..rows.len {
                    let (s, e) = rows.ranges[r];
                    for b in s..e {
                        let d = sorted[a] - (sorted[b as usize] + rows.shifts[r]);
                        if b as usize != a && d.length_squared() < (support * support) as f32 {
                            via_grid.push((order[a], order[b as usize]));
                        }
                    }
                }
            }
            let mut brute = Vec::new();
            for a in 0..pos.len() {
                for b in 0..pos.len() {
                    if a == b {
                        continue;
                    }
                    let mut d = pos[a] - pos[b];
                    if periodic_x {
                        d.x -= lx * (d.x / lx).round();
                    }
                    if d.length_squared() < (support * support) as f32 {
                        brute.push((a as u32, b as u32));
                    }
                }
            }
            via_grid.sort();
            brute.sort();
            assert!(!brute.is_empty());
            assert_eq!(via_grid, brute, "periodic_x = {periodic_x}");
            assert_trim_keeps_every_pair::<D2>(&g, &sorted, support);
        }
    }

    /// The same in 3D with y and z periodic.
    #[test]
    fn grid_neighbours_equal_brute_force_3d_periodic_yz() {
        use crate::math::D3;
        use glam::Vec3;
        let mut seed = 11u64;
        let support = 0.1f64;
        let l = [0.5f32, 0.6, 0.55];
        let pos: Vec<Vec3> = (0..900).map(|_| Vec3::new(lcg(&mut seed) * l[0], lcg(&mut seed) * l[1], lcg(&mut seed) * l[2])).collect();
        let per = Periodicity { axes: [None, Some((0.0, l[1] as f64)), Some((0.0, l[2] as f64))] };
        let mut g = CellGrid::plan(3, support, [0.0; 3], l, &per).expect("plan");
        let (order, cells, start, inside) = g.sort_set(&pos, 3);
        assert_eq!(inside, pos.len());
        g.fluid_start = start;
        g.fluid_cell = cells;
        let sorted: Vec<Vec3> = order.iter().map(|&i| pos[i as usize]).collect();
        let mut via_grid = Vec::new();
        for a in 0..sorted.len() {
            let rows = g.rows::<D3>(g.fluid_cell[a], &g.fluid_start);
            for r in 0..rows.len {
                let (s, e) = rows.ranges[r];
                for b in s..e {
                    let d = sorted[a] - (sorted[b as usize] + rows.shifts[r]);
                    if b as usize != a && d.length_squared() < (support * support) as f32 {
                        via_grid.push((order[a], order[b as usize]));
                    }
                }
            }
        }
        let mut brute = Vec::new();
        for a in 0..pos.len() {
            for b in 0..pos.len() {
                if a == b {
                    continue;
                }
                let mut d = pos[a] - pos[b];
                d.y -= l[1] * (d.y / l[1]).round();
                d.z -= l[2] * (d.z / l[2]).round();
                if d.length_squared() < (support * support) as f32 {
                    brute.push((a as u32, b as u32));
                }
            }
        }
        via_grid.sort();
        brute.sort();
        assert!(brute.len() > 1000);
        assert_eq!(via_grid, brute);
        assert_trim_keeps_every_pair::<D3>(&g, &sorted, support);
    }
}
