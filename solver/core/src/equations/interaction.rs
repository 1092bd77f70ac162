//! The fused interaction loops: one pass over fluid particles (neighbours: fluid and
//! boundary) and one over active boundary particles (neighbours: fluid), evaluating
//! continuity, density diffusion, pressure, viscosity, SPS stress and the shifting sums.
//!
//! Each particle gathers its own sums sequentially in sorted order, so results are bit-for-bit
//! independent of the number of threads. The boundary loop evaluates the same pair formulas as
//! the fluid loop with the roles swapped, so the force on a boundary particle is equal and
//! opposite to what it does to the fluid (up to rounding).

use rayon::prelude::*;
use wide::{f32x8, CmpGt, CmpLt};

use super::fluid_block::Block;
use super::{artificial_viscosity, delta, laminar_lo_shao2002};
use crate::kernels::Kernel;
use crate::math::{Dim, Real, SymTensor, VectorOps};
use crate::neighbours::{CellGrid, CellSpans, NeighbourRows};
use crate::particles::ParticleSet;

/// Viscosity as the loops see it.
#[derive(Clone, Copy, Debug)]
pub(crate) enum LoopViscosity {
    /// `alpha c0 h`.
    Artificial(Real),
    /// `4 nu m`.
    Laminar(Real),
}

/// Density diffusion as the loops see it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum LoopDelta {
    None,
    /// `2 delta h c0 m`.
    Molteni(Real),
    /// `2 delta h c0 m`, hydrostatic-corrected, also fluid-boundary.
    Fourtakas(Real),
}

/// Everything the loops need, in f32.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LoopConfig<V> {
    pub mass: Real,
    pub eta2: Real,
    pub h: Real,
    pub rho0: Real,
    pub rho0_over_b: Real,
    pub inv_gamma: Real,
    pub gravity: V,
    pub viscosity: LoopViscosity,
    pub sps: bool,
    pub delta: LoopDelta,
    /// Compute the shifting sums at all.
    pub shifting: bool,
    /// Include fixed / moving boundary particles in the shifting sums.
    pub shift_fixed: bool,
    pub shift_moving: bool,
    /// Track the nearest boundary particle (penetration check).
    pub track_nearest: bool,
    /// Use ghost velocities of boundary particles in the viscous term.
    pub no_slip: bool,
    /// The Fourtakas hydrostatic argument `rho0 |g| 2h / B` stays below 0.02, so its Taylor
    /// form is exact (see `delta::hydrostatic_drho`).
    pub hydro_taylor: bool,
    /// The scene has pressure outlets with gradient coupling: their buffer particles take no
    /// part in the interaction but the shifting sums, and `FluidOut::zone_s` is accumulated
    /// (`shifting` is then on for the sums).
    pub zone_gradient: bool,
    /// Monaghan's tensile correction in the pressure term (`Physics::tensile_correction`).
    pub tensile: bool,
    /// 1 / W(dp), the correction's normalisation.
    pub inv_w_dp: Real,
    /// Some walls are sheets (`simulation::sheets`): their pairs take the sheet path.
    pub sheets: bool,
}

impl<V> LoopConfig<V> {
    /// The tensile correction's pair weight at distance `r` for the scalar (boundary) pair
    /// paths: `(W(r)/W(dp))^4` when the correction is on, 0 (and no kernel evaluation) when off.
    #[inline(always)]
    fn tensile_weight<K: Kernel>(&self, kernel: &K, r: Real) -> Real {
        if self.tensile {
            tensile_fab(kernel.w(r), self.inv_w_dp)
        } else {
            0.0
        }
    }
}

/// The tensile correction's per-particle term `R = P/rho^2 * (0.01 if P > 0, else -0.2)`
/// (Monaghan 2000, as in DualSPHysics's cubic spline).
#[inline(always)]
pub(crate) fn tensile_r(p: Real, inv_rho: Real) -> Real {
    p * inv_rho * inv_rho * if p > 0.0 { 0.01 } else { -0.2 }
}

/// The tensile correction's pair weight `(W_ab / W(dp))^4`.
#[inline(always)]
pub(crate) fn tensile_fab(w: Real, inv_w_dp: Real) -> Real {
    let f = w * inv_w_dp;
    let f2 = f * f;
    f2 * f2
}

/// Read-only views of everything the loops read, for one interaction.
pub(crate) struct Views<'a, D: Dim> {
    pub grid: &'a CellGrid,
    pub fluid: &'a ParticleSet<D>,
    pub bound: &'a ParticleSet<D>,
    pub press_f: &'a [Real],
    pub press_b: &'a [Real],
    pub inv_rho_f: &'a [Real],
    pub inv_rho_b: &'a [Real],
    pub xyz_f: &'a Coords,
    pub xyz_b: &'a Coords,
    /// No-slip ghost velocities of the active boundary particles (empty unless no-slip).
    pub ghost_vel: &'a [D::V],
    /// The effective gravity `g - a_w` at each active boundary particle (empty without sheets).
    pub sheet_g: &'a [D::V],
    /// Whether each body moves.
    pub body_moving: &'a [bool],
    /// Whether each body is the buffer of a pressure outlet with gradient coupling.
    pub body_zone: &'a [bool],
}

impl<D: Dim> Clone for Views<'_, D> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<D: Dim> Copy for Views<'_, D> {}

/// What the fluid loop produces per fluid particle.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct FluidOut<D: Dim> {
    /// Acceleration (m/s^2), including gravity.
    pub ace: D::V,
    /// drho/dt (kg/m^3/s).
    pub ar: Real,
    /// grad C (1/m).
    pub gradc: D::V,
    /// div r (-).
    pub divr: Real,
    /// max_b |h v_ab.r_ab / (r^2 + eta^2)| (m/s). Only its maximum over all particles is
    /// meaningful: the symmetric loop keeps each fluid pair's value with one of the two.
    pub visc: Real,
    /// Strain rate S (1/s) for SPS.
    pub strain: D::T,
    /// Squared distance to the nearest boundary particle (m^2).
    pub min_bd2: Real,
    /// Index (sorted) of the nearest boundary particle.
    pub nearest: u32,
    /// Number of neighbours within the support. Only the total is meaningful: the symmetric
    /// loop counts each fluid pair twice for one of the two.
    pub neighbours: u32,
    /// With pressure zones: what makes `gradc + zone_s` the sum `sum_j V_j grad W_ij` over
    /// the fluid and wall neighbours alone (walls the shifting sums leave out are added, zone
    /// buffers they include are taken off).
    pub zone_s: D::V,
    /// With pressure zones: the body of a zone buffer among the neighbours, if any.
    pub zone_body: Option<u16>,
}

/// What the boundary loop produces per active boundary particle.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct BoundOut<D: Dim> {
    /// Acceleration the fluid gives this particle (m/s^2): force = mass * ace.
    pub ace: D::V,
    /// drho/dt (kg/m^3/s).
    pub ar: Real,
    /// Viscous time-step term (m/s).
    pub visc: Real,
}

/// Per-pair contribution shared by both loops: pressure + viscosity acceleration on `a`,
/// continuity, and the viscous dt term. `rdotgrad = r_ab . grad_a W_ab`. Returns
/// `1 / (r^2 + eta^2)` for reuse by the diffusion term. `fab`: the tensile correction's pair
/// weight (used only if `cfg.tensile`).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn pair_momentum<D: Dim>(
    cfg: &LoopConfig<D::V>,
    dr: D::V,
    r2: Real,
    grad: D::V,
    dv: D::V,
    dv_visc: D::V,
    rho_a: Real,
    rho_b: Real,
    inv_a: Real,
    inv_b: Real,
    p_a: Real,
    p_b: Real,
    fab: Real,
    ace: &mut D::V,
    ar: &mut Real,
    visc: &mut Real,
) -> Real {
    // Continuity: drho_a/dt = sum_b m_b v_ab . grad_a W_ab.
    *ar += cfg.mass * dv.dot(grad);
    // Pressure: -sum_b m_b (P_a + P_b)/(rho_a rho_b) grad_a W_ab.
    let mut prs = cfg.mass * (p_a + p_b) * inv_a * inv_b;
    if cfg.tensile {
        prs += cfg.mass * fab * (tensile_r(p_a, inv_a) + tensile_r(p_b, inv_b));
    }
    let inv_r2e = 1.0 / (r2 + cfg.eta2);
    let dvdr = dv_visc.dot(dr);
    let mut f = -prs;
    match cfg.viscosity {
        LoopViscosity::Artificial(alpha_c0_h) => {
            f -= artificial_viscosity::pi_ab(alpha_c0_h, cfg.mass, dvdr, inv_r2e, rho_a, rho_b);
            *ace += grad * f;
        }
        LoopViscosity::Laminar(mass_4nu) => {
            *ace += grad * f;
            *ace += dv_visc * laminar_lo_shao2002::factor(mass_4nu, dr.dot(grad), inv_r2e, rho_a, rho_b);
        }
    }
    let vt = (cfg.h * dvdr * inv_r2e).abs();
    if vt > *visc {
        *visc = vt;
    }
    inv_r2e
}

/// Positions of a sorted particle set as separate coordinate arrays, so that the candidate
/// distance test runs over them with packed SIMD.
#[derive(Clone, Debug, Default)]
pub(crate) struct Coords {
    pub c: [Vec<Real>; 3],
}

/// Candidates tested together.
const GROUP: usize = 8;

impl Coords {
    /// Rebuild from positions.
    pub fn fill<V: VectorOps<Real>>(&mut self, pos: &[V]) {
        for k in 0..V::DIM {
            self.c[k].clear();
            self.c[k].extend(pos.iter().map(|p| p.get(k)));
        }
    }
}

/// For each 8-bit hit mask: the positions of its set bits, in order (padded), and their count.
static COMPACT: [([u8; GROUP], u8); 1 << GROUP] = compact_table();

const fn compact_table() -> [([u8; GROUP], u8); 1 << GROUP] {
    let mut t = [([0u8; GROUP], 0u8); 1 << GROUP];
    let mut m = 0;
    while m < (1 << GROUP) {
        let mut n = 0;
        let mut l = 0;
        while l < GROUP {
            if m & (1 << l) != 0 {
                t[m].0[n] = l as u8;
                n += 1;
            }
            l += 1;
        }
        t[m].1 = n as u8;
        m += 1;
    }
    t
}

/// Indices (relative to `s`) of the particles `s..e` of `xyz` within the support of `q` (the
/// particle's position minus the row's periodic shift), written to `buf`; returns how many.
/// Distances are computed [`GROUP`] at a time (vectorised), the compaction is branch-free.
/// (Masking the last partial group instead of the scalar tail was measured 3-5 % slower.)
#[inline(always)]
fn collect<const D3: bool>(q: [Real; 3], xyz: &Coords, s: usize, e: usize, support2: Real, buf: &mut Vec<u32>) -> usize {
    const W: usize = GROUP;
    let len = e - s;
    if buf.len() < len + W {
        buf.resize(len + W, 0);
    }
    let out = &mut buf[..len + W];
    let xs = &xyz.c[0][s..e];
    let ys = &xyz.c[1][s..e];
    let zs: &[Real] = if D3 { &xyz.c[2][s..e] } else { &[] };
    let mut n = 0usize;
    let full = len / W * W;
    let (qx, qy, qz) = (f32x8::splat(q[0]), f32x8::splat(q[1]), f32x8::splat(q[2]));
    let (lim, tiny) = (f32x8::splat(support2), f32x8::splat(1e-18));
    for c in (0..full).step_by(W) {
        // The hit mask as one integer: compare, and, movemask. (Written lane by lane, LLVM
        // vectorised half the group and assembled the mask bit by bit: 3-5 % of the step.)
        let load = |v: &[Real]| f32x8::from(<[Real; W]>::try_from(&v[c..c + W]).expect("W entries"));
        let (dx, dy) = (qx - load(xs), qy - load(ys));
        let mut r2 = dx * dx + dy * dy;
        if D3 {
            let dz = qz - load(zs);
            r2 += dz * dz;
        }
        let mask = (r2.cmp_lt(lim) & r2.cmp_gt(tiny)).move_mask() as u32;
        // Left-pack the hit lanes through a table: one vector store instead of a dependent
        // store-and-count per lane.
        let (lanes, count) = &COMPACT[mask as usize];
        let packed: [u32; W] = std::array::from_fn(|l| c as u32 + lanes[l] as u32);
        out[n..n + W].copy_from_slice(&packed);
        n += *count as usize;
    }
    for k in full..len {
        let dx = q[0] - xs[k];
        let dy = q[1] - ys[k];
        let dz = if D3 { q[2] - zs[k] } else { 0.0 };
        let r2 = dx * dx + dy * dy + dz * dz;
        out[n] = k as u32;
        n += ((r2 < support2) & (r2 > 1e-18)) as usize;
    }
    n
}

#[inline(always)]
fn collect_d<D: Dim>(pa: D::V, shift: D::V, xyz: &Coords, s: u32, e: u32, support2: Real, buf: &mut Vec<u32>) -> usize {
    let q = (pa - shift).to3();
    if D::D == 3 {
        collect::<true>(q, xyz, s as usize, e as usize, support2, buf)
    } else {
        collect::<false>(q, xyz, s as usize, e as usize, support2, buf)
    }
}

/// Candidate rows of the current cell in the fluid and (optionally) the boundary set, kept per
/// thread and refilled in place when the particles' cell changes.
struct CellCache<V> {
    /// What the tables hold: (cell, after, with_bound) of the last fill.
    key: Option<(u32, u32, bool)>,
    fluid: CellSpans<V>,
    bound: CellSpans<V>,
}

impl<V: VectorOps<Real>> CellCache<V> {
    fn new() -> Self {
        CellCache { key: None, fluid: CellSpans::empty(), bound: CellSpans::empty() }
    }

    /// The rows of `cell`: the fluid rows that reach particles from index `after` on, and
    /// the boundary rows if `with_bound` (else `bound` is left empty). The tables are
    /// refilled whenever any of the three changes, so a cache may be used with any of them.
    #[inline(always)]
    fn update<D: Dim<V = V>>(&mut self, grid: &CellGrid, cell: u32, after: u32, with_bound: bool) {
        let key = (cell, after, with_bound);
        if self.key != Some(key) {
            self.key = Some(key);
            grid.spans_into::<D>(cell, &grid.fluid_start, after, &mut self.fluid);
            if with_bound {
                grid.spans_into::<D>(cell, &grid.bound_start, 0, &mut self.bound);
            } else {
                self.bound.clear();
            }
        }
    }
}

/// Per-thread state of the fluid loop: the candidate rows of the current cell, those of the
/// current particle, and the gather buffers.
struct Scratch<D: Dim> {
    spans: CellCache<D::V>,
    rows_f: NeighbourRows<D::V>,
    rows_b: NeighbourRows<D::V>,
    buf: Vec<u32>,
    block: Block,
}

impl<D: Dim> Scratch<D> {
    fn new() -> Self {
        Scratch { spans: CellCache::new(), rows_f: NeighbourRows::empty(), rows_b: NeighbourRows::empty(), buf: Vec::new(), block: Block::default() }
    }
}

/// Smallest fluid set for which the symmetric loop is used; below it, the gather loop (the
/// two agree to rounding, see the tests).
pub(crate) const SYMMETRIC_MIN: usize = 4096;

/// Run the fluid loop over all fluid particles.
///
/// Each fluid-fluid pair is evaluated once, by the particle that comes first in sorted order,
/// for both particles ("symmetric"). To stay parallel and deterministic without atomics, the
/// sorted particles are cut into slabs of two cell layers across the slowest grid axis (the
/// non-periodic axis with the most cells, so that the slabs are many): the
/// pairs of a slab reach at most into the next slab, so the even slabs run in parallel, then
/// the odd ones, and every particle's sums are added in an order fixed by the slabs, not by the
/// threads. When the slowest axis is periodic (pairs across its seam would reach back to the
/// first slab) or the set is small, each particle gathers all its pairs itself instead.
pub(crate) fn fluid_loop<D: Dim, K: Kernel>(cfg: &LoopConfig<D::V>, kernel: &K, v: Views<'_, D>, out: &mut [FluidOut<D>]) {
    if v.grid.period[v.grid.slow_axis(D::D)] > 0.0 || out.len() < SYMMETRIC_MIN {
        fluid_loop_gather(cfg, kernel, v, out);
    } else {
        fluid_loop_symmetric(cfg, kernel, v, out);
    }
}

/// Call `$f::<D, K, TAYLOR, SHIFT, SPS, TENSILE>` with the lane loop's variant that `cfg` asks for: the
/// variant is chosen once per loop, so each loop holds one copy of the lane loop, with no
/// accumulator of a term that is off. Chosen per particle, with SPS a runtime flag, the lane
/// loop's register allocation followed unrelated edits: after the gradient zones, LLVM
/// unpacked and repacked three 8-lane accumulators every lane group (60-65 more instructions
/// in a 290-instruction body, 4 % more instructions over a benchmark step; callgrind).
macro_rules! with_variant {
    ($f:ident, $cfg:expr, $($arg:expr),*) => {
        match ($cfg.hydro_taylor, $cfg.shifting, $cfg.sps, $cfg.tensile) {
            (true, false, false, false) => $f::<D, K, true, false, false, false>($cfg, $($arg),*),
            (true, true, false, false) => $f::<D, K, true, true, false, false>($cfg, $($arg),*),
            (false, false, false, false) => $f::<D, K, false, false, false, false>($cfg, $($arg),*),
            (false, true, false, false) => $f::<D, K, false, true, false, false>($cfg, $($arg),*),
            (true, false, true, false) => $f::<D, K, true, false, true, false>($cfg, $($arg),*),
            (true, true, true, false) => $f::<D, K, true, true, true, false>($cfg, $($arg),*),
            (false, false, true, false) => $f::<D, K, false, false, true, false>($cfg, $($arg),*),
            (false, true, true, false) => $f::<D, K, false, true, true, false>($cfg, $($arg),*),
            (true, false, false, true) => $f::<D, K, true, false, false, true>($cfg, $($arg),*),
            (true, true, false, true) => $f::<D, K, true, true, false, true>($cfg, $($arg),*),
            (false, false, false, true) => $f::<D, K, false, false, false, true>($cfg, $($arg),*),
            (false, true, false, true) => $f::<D, K, false, true, false, true>($cfg, $($arg),*),
            (true, false, true, true) => $f::<D, K, true, false, true, true>($cfg, $($arg),*),
            (true, true, true, true) => $f::<D, K, true, true, true, true>($cfg, $($arg),*),
            (false, false, true, true) => $f::<D, K, false, false, true, true>($cfg, $($arg),*),
            (false, true, true, true) => $f::<D, K, false, true, true, true>($cfg, $($arg),*),
        }
    };
}

/// The gather form: every particle evaluates all its pairs.
pub(crate) fn fluid_loop_gather<D: Dim, K: Kernel>(cfg: &LoopConfig<D::V>, kernel: &K, v: Views<'_, D>, out: &mut [FluidOut<D>]) {
    with_variant!(gather_with, cfg, kernel, v, out)
}

fn gather_with<D: Dim, K: Kernel, const TAYLOR: bool, const SHIFT: bool, const SPS: bool, const TENSILE: bool>(
    cfg: &LoopConfig<D::V>,
    kernel: &K,
    v: Views<'_, D>,
    out: &mut [FluidOut<D>],
) {
    out.par_iter_mut().enumerate().with_min_len(256).for_each_init(Scratch::<D>::new, |scratch, (a, o)| {
        *o = FluidOut { min_bd2: Real::INFINITY, nearest: u32::MAX, ..Default::default() };
        particle::<D, K, false, TAYLOR, SHIFT, SPS, TENSILE>(cfg, kernel, v, a, std::slice::from_mut(o), a, scratch);
        o.ace += cfg.gravity;
    });
}

/// The symmetric form (see [`fluid_loop`]).
pub(crate) fn fluid_loop_symmetric<D: Dim, K: Kernel>(cfg: &LoopConfig<D::V>, kernel: &K, v: Views<'_, D>, out: &mut [FluidOut<D>]) {
    with_variant!(symmetric_with, cfg, kernel, v, out)
}

fn symmetric_with<D: Dim, K: Kernel, const TAYLOR: bool, const SHIFT: bool, const SPS: bool, const TENSILE: bool>(
    cfg: &LoopConfig<D::V>,
    kernel: &K,
    v: Views<'_, D>,
    out: &mut [FluidOut<D>],
) {
    let grid = v.grid;
    let layer_cells = grid.layer_cells(D::D);
    let layers = grid.n[grid.slow_axis(D::D)];
    let start_of = |l: usize| grid.fluid_start[l.min(layers) * layer_cells] as usize;
    out.par_iter_mut().with_min_len(4096).for_each(|o| *o = FluidOut { min_bd2: Real::INFINITY, nearest: u32::MAX, ..Default::default() });
    let slabs = layers.div_ceil(2);
    for parity in 0..2 {
        // Disjoint windows of `out`: a slab's own particles and the next slab, which its
        // pairs reach into.
        let mut windows: Vec<(usize, usize, &mut [FluidOut<D>])> = Vec::new();
        let mut rest: &mut [FluidOut<D>] = &mut out[..];
        let mut offset = 0;
        for k in (parity..slabs).step_by(2) {
            let (s, m, e) = (start_of(2 * k), start_of(2 * k + 2), start_of(2 * k + 4));
            if s == m {
                continue;
            }
            let (_, tail) = std::mem::take(&mut rest).split_at_mut(s - offset);
            let (window, tail) = tail.split_at_mut(e - s);
            windows.push((s, m, window));
            rest = tail;
            offset = e;
        }
        windows.par_iter_mut().with_max_len(1).for_each(|(s, m, window)| {
            let mut scratch = Scratch::<D>::new();
            for a in *s..*m {
                particle::<D, K, true, TAYLOR, SHIFT, SPS, TENSILE>(cfg, kernel, v, a, window, *s, &mut scratch);
            }
        });
    }
    out.par_iter_mut().with_min_len(4096).for_each(|o| o.ace += cfg.gravity);
}

/// The sums of fluid particle `a`, added into `out[a - offset]` (gravity excepted). `SYM`:
/// only the pairs with neighbours after `a` in sorted order, whose shares are added into
/// `out` too (all of them must lie inside it).
#[inline(always)]
fn particle<D: Dim, K: Kernel, const SYM: bool, const TAYLOR: bool, const SHIFT: bool, const SPS: bool, const TENSILE: bool>(
    cfg: &LoopConfig<D::V>,
    kernel: &K,
    v: Views<'_, D>,
    a: usize,
    out: &mut [FluidOut<D>],
    offset: usize,
    scratch: &mut Scratch<D>,
) {
    let Views { grid, fluid, press_f, inv_rho_f, xyz_f, .. } = v;
    let support2 = kernel.support() * kernel.support();
    let cell = grid.fluid_cell[a];
    let after = if SYM { grid.fluid_start[cell as usize] } else { 0 };
    scratch.spans.update::<D>(grid, cell, after, true);
    let Scratch { spans: CellCache { fluid: spans_f, bound: spans_b, .. }, rows_f, rows_b, buf, block } = scratch;
    let pa = fluid.pos[a];
    grid.trim::<D>(spans_f, pa, &grid.fluid_start, support2, rows_f);
    grid.trim::<D>(spans_b, pa, &grid.bound_start, support2, rows_b);
    let va = fluid.vel[a];
    let rho_a = fluid.rho[a];
    let inv_a = inv_rho_f[a];
    let p_a = press_f[a];
    let tau_a = fluid.tau[a];
    // Fluid neighbours: gathered, then evaluated LANES at a time.
    block.clear();
    for r in 0..rows_f.len {
        let (mut s, e) = rows_f.ranges[r];
        if SYM {
            s = s.max(a as u32 + 1);
            if s >= e {
                continue;
            }
        }
        let shift = rows_f.shifts[r];
        let n = collect_d::<D>(pa, shift, xyz_f, s, e, support2, buf);
        block.gather::<D>(&buf[..n], s as usize, pa, shift, va, fluid, inv_rho_f, press_f, SPS);
    }
    let sums = block.evaluate::<D, K, TAYLOR, SHIFT, SPS, TENSILE, SYM>(cfg, kernel, rho_a, inv_a, p_a, &tau_a);
    if SYM {
        block.scatter::<D>(out, offset, SHIFT, SPS);
    }
    let acc = &mut out[a - offset];
    // Symmetric: the pair counts for both, and its viscous dt term is the same for both.
    acc.neighbours += if SYM { 2 } else { 1 } * block.len() as u32;
    acc.ace += D::V::from3(sums.ace);
    acc.ar += sums.ar;
    acc.gradc += D::V::from3(sums.gradc);
    acc.divr += sums.divr;
    acc.visc = acc.visc.max(sums.visc);
    if SPS {
        for (c, x) in acc.strain.components_mut().iter_mut().zip(&sums.strain) {
            *c += *x;
        }
        acc.ace += D::V::from3(sums.sps);
    }
    boundary_neighbours::<D, K>(cfg, kernel, v, pa, va, rho_a, inv_a, p_a, rows_b, buf, acc);
}

/// The boundary-particle pairs of a fluid particle at `pa`, added into `acc`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn boundary_neighbours<D: Dim, K: Kernel>(
    cfg: &LoopConfig<D::V>,
    kernel: &K,
    v: Views<'_, D>,
    pa: D::V,
    va: D::V,
    rho_a: Real,
    inv_a: Real,
    p_a: Real,
    rows_b: &NeighbourRows<D::V>,
    buf: &mut Vec<u32>,
    acc: &mut FluidOut<D>,
) {
    let Views { bound, press_b, inv_rho_b, xyz_b, ghost_vel, sheet_g, body_moving, body_zone, .. } = v;
    let support2 = kernel.support() * kernel.support();
    for r in 0..rows_b.len {
        let (s, e) = rows_b.ranges[r];
        let shift = rows_b.shifts[r];
        let n = collect_d::<D>(pa, shift, xyz_b, s, e, support2, buf);
        acc.neighbours += n as u32;
        for &k in &buf[..n] {
            let b = s as usize + k as usize;
            let dr = pa - (bound.pos[b] + shift);
            let r2 = dr.length_squared();
            let r = r2.sqrt();
            let fac = kernel.grad_factor(r);
            let grad = dr * fac;
            let inv_b = inv_rho_b[b];
            let in_shifting = cfg.shifting && in_shifting_sums(cfg, body_moving, bound.body[b] as usize);
            if cfg.sheets && bound.is_sheet(b) {
                if cfg.track_nearest && r2 < acc.min_bd2 {
                    acc.min_bd2 = r2;
                    acc.nearest = b as u32;
                }
                let pair = SheetPair { dr, r2, grad, dv: va - bound.vel[b], rho: rho_a, inv_rho: inv_a, fab: cfg.tensile_weight(kernel, r) };
                // Seen from the fluid particle: the sheet at the pressure extrapolated to it.
                let p_b = p_a - rho_a * sheet_g[b].dot(dr);
                let ace = pair.eval::<D>(cfg, p_a, p_b, &mut acc.visc);
                let weight = bound.sheet[b];
                acc.ace += ace * weight;
                acc.ar += weight * cfg.mass * pair.dv.dot(grad);
                let vol_b = cfg.mass * weight * inv_a;
                if in_shifting {
                    acc.gradc += grad * vol_b;
                    acc.divr -= dr.dot(grad) * vol_b;
                } else if cfg.zone_gradient {
                    acc.zone_s += grad * vol_b;
                }
                continue;
            }
            if cfg.zone_gradient && zone_pair::<D>(cfg, body_zone, bound.body[b] as usize, in_shifting, dr, grad, inv_b, acc) {
                continue;
            }
            if cfg.track_nearest && r2 < acc.min_bd2 {
                acc.min_bd2 = r2;
                acc.nearest = b as u32;
            }
            let dv = va - bound.vel[b];
            let dv_visc = if cfg.no_slip { va - ghost_vel[b] } else { dv };
            let rho_b = bound.rho[b];
            let inv_r2e = pair_momentum::<D>(
                cfg, dr, r2, grad, dv, dv_visc, rho_a, rho_b, inv_a, inv_b, p_a, press_b[b], cfg.tensile_weight(kernel, r), &mut acc.ace, &mut acc.ar,
                &mut acc.visc,
            );
            if let LoopDelta::Fourtakas(coef) = cfg.delta {
                let h = delta::hydrostatic_drho(cfg.rho0, cfg.rho0_over_b, cfg.inv_gamma, cfg.gravity.dot(dr));
                acc.ar += delta::term(coef, rho_a - rho_b - h, dr.dot(grad), inv_r2e, inv_b);
            }
            if in_shifting {
                let vol_b = cfg.mass * inv_b;
                acc.gradc += grad * vol_b;
                acc.divr -= dr.dot(grad) * vol_b;
            }
        }
    }
}

/// Whether the walls of `body` enter the shifting sums (when `cfg.shifting` is on).
#[inline(always)]
fn in_shifting_sums<V>(cfg: &LoopConfig<V>, body_moving: &[bool], body: usize) -> bool {
    let moving = body_moving.get(body).copied().unwrap_or(false);
    (moving && cfg.shift_moving) || (!moving && cfg.shift_fixed)
}

/// A boundary pair in a scene with gradient-coupled pressure zones: accumulates `zone_s`, and
/// returns whether the neighbour is a zone's buffer, which takes no part in the interaction.
/// `in_shifting`: whether the pair enters the shifting sums. Kept out of the pair loop's main
/// path so that scenes without such zones pay nothing for it.
#[inline]
#[allow(clippy::too_many_arguments)]
fn zone_pair<D: Dim>(
    cfg: &LoopConfig<D::V>,
    body_zone: &[bool],
    body: usize,
    in_shifting: bool,
    dr: D::V,
    grad: D::V,
    inv_b: Real,
    acc: &mut FluidOut<D>,
) -> bool {
    let vol_b = cfg.mass * inv_b;
    if body_zone.get(body).copied().unwrap_or(false) {
        // A pressure outlet's buffer takes no part in the interaction: the fluid ends at the
        // zone's surface, and the zone pressure reaches it through `zone_s`. It stays in the
        // shifting sums, which would otherwise push the fluid out through the surface faster
        // than it flows (a mass leak: 20 % of the 2D pump's fluid in 0.3 s).
        acc.zone_body = Some(body as u16);
        if in_shifting {
            acc.gradc += grad * vol_b;
            acc.divr -= dr.dot(grad) * vol_b;
            acc.zone_s -= grad * vol_b;
        }
        return true;
    }
    if !in_shifting {
        acc.zone_s += grad * vol_b;
    }
    false
}

/// Run the boundary loop over the active boundary particles (`out.len() == bound_active`).
pub(crate) fn bound_loop<D: Dim, K: Kernel>(cfg: &LoopConfig<D::V>, kernel: &K, v: Views<'_, D>, out: &mut [BoundOut<D>]) {
    let Views { grid, fluid, bound, press_f, press_b, inv_rho_f, inv_rho_b, xyz_f, ghost_vel, .. } = v;
    let support2 = kernel.support() * kernel.support();
    for_each_boundary::<D, _>(grid, &bound.pos, support2, out, |a, o, rows, buf| {
        let mut acc = BoundOut::<D>::default();
        let Some(rows) = rows else {
            // No fluid anywhere near: this particle costs nothing.
            *o = acc;
            return;
        };
        let pa = bound.pos[a];
        let va = bound.vel[a];
        if cfg.sheets && bound.is_sheet(a) {
            *o = sheet_loads::<D, K>(cfg, kernel, v, a, rows, buf);
            return;
        }
        let va_ghost = if cfg.no_slip { ghost_vel[a] } else { va };
        let rho_a = bound.rho[a];
        let inv_a = inv_rho_b[a];
        let p_a = press_b[a];
        for_each_neighbour::<D>(pa, rows, xyz_f, &fluid.pos, support2, buf, |b, dr| {
            let r2 = dr.length_squared();
            let r = r2.sqrt();
            let fac = kernel.grad_factor(r);
            let grad = dr * fac;
            let dv = va - fluid.vel[b];
            let dv_visc = if cfg.no_slip { va_ghost - fluid.vel[b] } else { dv };
            let rho_b = fluid.rho[b];
            let inv_b = inv_rho_f[b];
            let inv_r2e = pair_momentum::<D>(
                cfg, dr, r2, grad, dv, dv_visc, rho_a, rho_b, inv_a, inv_b, p_a, press_f[b], cfg.tensile_weight(kernel, r), &mut acc.ace, &mut acc.ar,
                &mut acc.visc,
            );
            if let LoopDelta::Fourtakas(coef) = cfg.delta {
                let h = delta::hydrostatic_drho(cfg.rho0, cfg.rho0_over_b, cfg.inv_gamma, cfg.gravity.dot(dr));
                acc.ar += delta::term(coef, rho_a - rho_b - h, dr.dot(grad), inv_r2e, inv_b);
            }
        });
        *o = acc;
    });
}

/// A fluid-sheet pair as either loop sees it: `dr`, `grad` and `dv` from the particle whose
/// acceleration is wanted; `rho` the fluid particle's density, which the sheet takes too.
struct SheetPair<V> {
    dr: V,
    r2: Real,
    grad: V,
    dv: V,
    rho: Real,
    inv_rho: Real,
    fab: Real,
}

impl<V: VectorOps<Real>> SheetPair<V> {
    /// The pair's acceleration on its first particle per unit sheet weight (pressure `p_a`
    /// there, `p_b` at the other), with the viscous pair at the mirrored velocity under
    /// no-slip; the continuity term is the caller's. Updates the viscous time-step term.
    #[inline(always)]
    fn eval<D: Dim<V = V>>(&self, cfg: &LoopConfig<V>, p_a: Real, p_b: Real, visc: &mut Real) -> V {
        let dv_visc = if cfg.no_slip { self.dv * 2.0 } else { self.dv };
        let (mut ace, mut ar) = (V::ZERO, 0.0);
        pair_momentum::<D>(
            cfg, self.dr, self.r2, self.grad, self.dv, dv_visc, self.rho, self.rho, self.inv_rho, self.inv_rho, p_a, p_b, self.fab, &mut ace, &mut ar,
            visc,
        );
        ace
    }
}

/// The boundary loop's output for sheet particle `a`: the same pairs as the fluid's, with the
/// roles swapped, so that `mass * ace` is minus what the sheet does to its fluid neighbours.
#[inline(never)]
fn sheet_loads<D: Dim, K: Kernel>(cfg: &LoopConfig<D::V>, kernel: &K, v: Views<'_, D>, a: usize, rows: &NeighbourRows<D::V>, buf: &mut Vec<u32>) -> BoundOut<D> {
    let Views { fluid, bound, press_f, inv_rho_f, xyz_f, sheet_g, .. } = v;
    let support2 = kernel.support() * kernel.support();
    let (pa, va, ge) = (bound.pos[a], bound.vel[a], sheet_g[a]);
    let mut acc = BoundOut::<D>::default();
    for_each_neighbour::<D>(pa, rows, xyz_f, &fluid.pos, support2, buf, |b, dr| {
        let r2 = dr.length_squared();
        let r = r2.sqrt();
        let grad = dr * kernel.grad_factor(r);
        let rho = fluid.rho[b];
        let pair = SheetPair { dr, r2, grad, dv: va - fluid.vel[b], rho, inv_rho: inv_rho_f[b], fab: cfg.tensile_weight(kernel, r) };
        let p_a = press_f[b] + rho * ge.dot(dr);
        acc.ace += pair.eval::<D>(cfg, p_a, press_f[b], &mut acc.visc);
    });
    acc.ace = acc.ace * bound.sheet[a];
    acc
}

/// Call `f(a, out[a], rows, buf)` for every active boundary particle `a` at `pos[a]`, with its
/// fluid neighbour rows trimmed to the support (`None`: no fluid anywhere near), the candidate
/// spans cached per cell, in parallel.
#[inline(always)]
fn for_each_boundary<D: Dim, T: Send>(
    grid: &CellGrid,
    pos: &[D::V],
    support2: Real,
    out: &mut [T],
    f: impl Fn(usize, &mut T, Option<&NeighbourRows<D::V>>, &mut Vec<u32>) + Sync,
) {
    out.par_iter_mut().enumerate().with_min_len(256).for_each_init(
        || (CellCache::<D::V>::new(), NeighbourRows::<D::V>::empty(), Vec::<u32>::new()),
        |(cache, rows, buf), (a, o)| {
            cache.update::<D>(grid, grid.bound_cell[a], 0, false);
            let spans = &cache.fluid;
            if spans.is_empty() {
                f(a, o, None, buf);
            } else {
                grid.trim::<D>(spans, pos[a], &grid.fluid_start, support2, rows);
                f(a, o, Some(rows), buf);
            }
        },
    );
}

/// Ghost velocities of the active boundary particles for no-slip walls (Adami, Hu & Adams
/// 2012, J. Comput. Phys. 231:7057): `v_ghost = 2 v_wall - sum_f v_f W / sum_f W` over the
/// fluid neighbours; particles without fluid neighbours keep their own velocity.
pub(crate) fn ghost_velocities<D: Dim, K: Kernel>(
    kernel: &K,
    grid: &CellGrid,
    fluid: &ParticleSet<D>,
    bound: &ParticleSet<D>,
    out: &mut [D::V],
) {
    let support2 = kernel.support() * kernel.support();
    // The trimmed rows hold the same candidates in the same order minus cells out of reach,
    // so the sums are those of the untrimmed rows to the bit.
    for_each_boundary::<D, _>(grid, &bound.pos, support2, out, |a, o, rows, _| {
        let pa = bound.pos[a];
        let mut sw = 0.0;
        let mut sv = D::V::ZERO;
        if let Some(rows) = rows {
            for r in 0..rows.len {
                let (s, e) = rows.ranges[r];
                let shift = rows.shifts[r];
                for b in s as usize..e as usize {
                    let r2 = (pa - (fluid.pos[b] + shift)).length_squared();
                    if r2 < support2 {
                        let w = kernel.w(r2.sqrt());
                        sw += w;
                        sv += fluid.vel[b] * w;
                    }
                }
            }
        }
        let vw = bound.vel[a];
        *o = if sw > 0.0 { vw * 2.0 - sv * (1.0 / sw) } else { vw };
    });
}

/// The density change that shifting displacements `shift` (one per fluid particle, m) make when
/// they enter the continuity equation: for fluid particle `a`, `m sum_b (dr_a - dr_b) .
/// grad_a W_ab` over its fluid neighbours and `m sum_b dr_a . grad_a W_ab` over its wall
/// neighbours (walls do not shift; the buffers of gradient-coupled pressure zones take no part,
/// as in the fluid loop); for active boundary particle `a`, `-m sum_b dr_b . grad_a W_ab` over
/// its fluid neighbours. Evaluated at the positions of the last interaction, into `out_f` (one
/// per fluid particle) and `out_b` (one per active boundary particle).
#[allow(clippy::too_many_arguments)]
pub(crate) fn shift_continuity<D: Dim, K: Kernel>(
    kernel: &K,
    mass: Real,
    v: Views<'_, D>,
    zone_gradient: bool,
    shift: &[D::V],
    out_f: &mut [Real],
    out_b: &mut [Real],
) {
    let Views { grid, fluid, bound, xyz_f, xyz_b, body_zone, .. } = v;
    let support2 = kernel.support() * kernel.support();
    out_f.par_iter_mut().enumerate().with_min_len(256).for_each_init(
        || (CellCache::<D::V>::new(), NeighbourRows::<D::V>::empty(), Vec::<u32>::new()),
        |(cache, rows, buf), (a, o)| {
            cache.update::<D>(grid, grid.fluid_cell[a], 0, true);
            let (spans_f, spans_b) = (&cache.fluid, &cache.bound);
            let pa = fluid.pos[a];
            let sa = shift[a];
            grid.trim::<D>(spans_f, pa, &grid.fluid_start, support2, rows);
            let mut acc = neighbour_sum::<D, K>(kernel, pa, rows, xyz_f, &fluid.pos, buf, |b, dr| (sa - shift[b]).dot(dr));
            grid.trim::<D>(spans_b, pa, &grid.bound_start, support2, rows);
            acc += neighbour_sum::<D, K>(kernel, pa, rows, xyz_b, &bound.pos, buf, |b, dr| {
                if zone_gradient && body_zone.get(bound.body[b] as usize).copied().unwrap_or(false) {
                    0.0
                } else {
                    sa.dot(dr)
                }
            });
            *o = mass * acc;
        },
    );
    for_each_boundary::<D, _>(grid, &bound.pos, support2, out_b, |a, o, rows, buf| {
        *o = rows.map_or(0.0, |rows| -mass * neighbour_sum::<D, K>(kernel, bound.pos[a], rows, xyz_f, &fluid.pos, buf, |b, dr| shift[b].dot(dr)));
    });
}

/// The sum of `f(b, dr_ab) |grad W_ab| / r_ab` over the neighbours `b` in `rows` of a particle at
/// `pa` (`pos` and `xyz`: the neighbours' set).
#[inline(always)]
fn neighbour_sum<D: Dim, K: Kernel>(
    kernel: &K,
    pa: D::V,
    rows: &NeighbourRows<D::V>,
    xyz: &Coords,
    pos: &[D::V],
    buf: &mut Vec<u32>,
    f: impl Fn(usize, D::V) -> Real,
) -> Real {
    let support2 = kernel.support() * kernel.support();
    let mut acc = 0.0;
    for_each_neighbour::<D>(pa, rows, xyz, pos, support2, buf, |b, dr| acc += f(b, dr) * kernel.grad_factor(dr.length_squared().sqrt()));
    acc
}

/// Call `f(b, dr)` for every particle `b` of the set (`pos`, its SoA copy `xyz`) within the
/// support of `pa` in `rows`, in row order, `dr = pa - (pos[b] + shift)` with the row's
/// periodic shift.
#[inline(always)]
fn for_each_neighbour<D: Dim>(pa: D::V, rows: &NeighbourRows<D::V>, xyz: &Coords, pos: &[D::V], support2: Real, buf: &mut Vec<u32>, mut f: impl FnMut(usize, D::V)) {
    for r in 0..rows.len {
        let (s, e) = rows.ranges[r];
        let sh = rows.shifts[r];
        let n = collect_d::<D>(pa, sh, xyz, s, e, support2, buf);
        for &k in &buf[..n] {
            let b = s as usize + k as usize;
            f(b, pa - (pos[b] + sh));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::D2;
    use crate::neighbours::Periodicity;
    use glam::Vec2;

    /// A cache first filled without the boundary rows and then asked for them for the same
    /// cell fills them (it once kept the empty table: the cache was keyed by the cell alone).
    #[test]
    fn a_cell_cache_refills_when_asked_for_the_boundary_rows_of_the_same_cell() {
        let per = Periodicity::default();
        let mut g = CellGrid::plan(2, 0.1, [0.0; 3], [1.0, 1.0, 0.0], &per).expect("plan");
        let fluid: Vec<Vec2> = (0..10).map(|i| Vec2::new(0.5 + 0.01 * i as f32, 0.5)).collect();
        let bound: Vec<Vec2> = (0..10).map(|i| Vec2::new(0.5 + 0.01 * i as f32, 0.47)).collect();
        let (_, cells, start, _) = g.sort_set(&fluid, 2);
        (g.fluid_cell, g.fluid_start) = (cells, start);
        let (_, cells, start, _) = g.sort_set(&bound, 2);
        (g.bound_cell, g.bound_start) = (cells, start);
        let cell = g.fluid_cell[0];
        let mut cache = CellCache::<Vec2>::new();
        cache.update::<D2>(&g, cell, 0, false);
        assert!(!cache.fluid.is_empty() && cache.bound.is_empty());
        cache.update::<D2>(&g, cell, 0, true);
        assert!(!cache.bound.is_empty(), "the boundary rows of the same cell were not filled");
        cache.update::<D2>(&g, cell, 0, false);
        assert!(cache.bound.is_empty(), "rows asked not to be filled are left empty");
    }
}
