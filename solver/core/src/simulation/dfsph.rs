//! DFSPH, divergence-free SPH (Bender & Koschier 2015, SCA '15; 2017, IEEE TVCG 23:1193): an
//! incompressible pressure scheme beside the weakly compressible one.
//!
//! A step, in the order of Bender & Koschier (2017, Alg. 1) rotated to start after the
//! neighbour search (as SPlisHSPlasH orders it):
//! 1. cell grid; per fluid particle its fluid and wall neighbours with `W` and `grad W`, per
//!    wall particle its fluid neighbours; the summation density
//!    `rho_a = sum_f m W_af + sum_b m W_ab` (walls are lattices at least a support thick, so
//!    each wall particle weighs as a fluid particle, see `dfsph_frame`); the factor
//!    `alpha_a = 1 / (c |G_a|^2 + c G_a.G_b + c sum_f |m grad W_af|^2)`, the diagonal of
//!    the pressure system, with `G_a` the sum of `m grad W` over all neighbours and `G_b` its
//!    wall part;
//! 2. the divergence solver on the current velocities: projected, relaxed Jacobi iterations
//!    on `beta_a >= 0` (relaxation `omega = 1.5 / lambda_max`, at most 0.5, with
//!    `lambda_max` the pressure system's largest eigenvalue over its diagonal on the lattice:
//!    Ihmsen et al. 2014's 0.5 in 2D, 0.16 in 3D at h = sqrt(3) dp),
//!    `dv_a = -c sum_f m (beta_a + beta_f) grad W_af - c sum_b m (beta_a + beta_b) grad W_ab`,
//!    `beta_a += omega alpha_a Drho_a/Dt`, until the mean compression rate, times the step, is
//!    under `divergence_tolerance` rho0 (particles with less than 0.95 rho0 about them, at a
//!    free surface, are left out); the walls' prescribed velocities enter `Drho/Dt`;
//! 3. the explicit forces (gravity, the scene's viscosity model with the walls as particles)
//!    and the step from the flow: `cfl dp / max|v|`, `cfl sqrt(h / max|a|)`, the viscous limit
//!    `0.125 h^2 / nu` (Monaghan's artificial viscosity as `nu = alpha c0 h / (2 (D + 2))`)
//!    and `max_dt`;
//! 4. the constant-density solver on the predicted velocities: the same iteration with the
//!    rate `(rho*_a - rho0) / dt`, `rho*_a = rho_a + dt Drho_a/Dt`, until the mean predicted
//!    excess is under `density_tolerance` rho0;
//! 5. positions from the corrected velocities; bodies moved.
//!
//! Walls: a wall particle's `beta` (its pressure over rho^2) is extrapolated from the fluid
//! about it after every iteration (Adami, Hu & Adams 2012, eq. 27: a Shepard mean plus the
//! body force's share, without the wall's own acceleration), never below 0.
//!
//! Two lattice calibrations make a fresh column exact: the particle mass is
//! `rho0 dp^D / S` with `S` the kernel sum over the initial lattice, so a lattice is at rest
//! density, and `c = 1 / M`, with `M` the first moment of the kernel gradient over that
//! lattice, so the solved pressure of a column at rest is rho g depth (a first-order kernel
//! gradient correction, Bonet & Lok 1999, taken once for the lattice).
//!
//! Both solvers start from half the last step's solution where the particle is about to
//! compress (SPlisHSPlasH's warm start), which the state carries per particle (`kappa`,
//! `kappa_v`) and checkpoints write. The pressure is `p_a = K_a rho_a^2`, `K_a` the density
//! solver's accumulated `beta` over the step: never negative (no tension). The loads on bodies
//! are what the wall terms of both solvers and of the viscosity did to the fluid, with the
//! sign flipped.
//!
//! Where it fails (measured on still water, dp 1 cm): with the cubic spline at h = sqrt(2) dp
//! the positive pressure drives the pairing instability and the run blows up within a second,
//! so the scheme requires the Wendland C2 kernel (scene validation says so); in 3D at smaller
//! supports than h = sqrt(3) dp the column ends short of its hydrostatic pressure (-2.4 % at
//! h = 1.3 dp, -38 % at 1.04 dp).
//!
//! A solve that reaches `max_iterations` above its tolerance is counted and reported
//! ([`DfsphReport`]); one still above `fail_factor` times its tolerance fails the run
//! ([`FailureKind::SolverNotConverged`]).

use super::*;
use crate::math::det_fold;
use crate::equations::{artificial_viscosity, laminar_lo_shao2002};
use crate::params::DfsphParams;

/// `omega lambda_max` of the relaxed Jacobi iterations, with `lambda_max` the largest
/// eigenvalue of the pressure system over its diagonal on the lattice (see
/// [`lattice_lambda_max`]). The iteration diverges above 2; 1.5 gives Ihmsen et al. (2014)'s
/// relaxation 0.5 in 2D at h = sqrt(2) dp (lambda_max 2.99), where 0.8 and 1.0 diverged in
/// the first step of still water, and 0.16 in 3D at h = sqrt(3) dp (lambda_max 9.4), where
/// 0.5 diverged.
const OMEGA_LAMBDA: f64 = 1.5;

/// Weight of the warm start (both solvers), applied only where the particle is about to
/// compress, as SPlisHSPlasH does. The full last solution (1.0) gave still water +10 % at the
/// bottom and 2.4 % rms speed; 0.5 gives -0.1 % and 0.2 %, at about 64 iterations a step.
const WARM: Real = 0.5;

/// Particles per chunk of the neighbour-list build (fixed, so the lists do not depend on the
/// thread count).
const CHUNK: usize = 1024;

/// The last step's solves and the run's totals.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct DfsphReport {
    /// Iterations of the constant-density solver in the last step.
    pub density_iterations: u32,
    /// Its final mean density excess, as a fraction of rho0.
    pub density_error: f64,
    /// Iterations of the divergence solver in the last step.
    pub divergence_iterations: u32,
    /// Its final mean compression rate times the step, as a fraction of rho0.
    pub divergence_error: f64,
    /// Steps taken with this scheme.
    pub steps: u64,
    /// Constant-density iterations over all steps.
    pub total_density_iterations: u64,
    /// Divergence iterations over all steps.
    pub total_divergence_iterations: u64,
    /// Solves that stopped at the iteration cap above their tolerance.
    pub unconverged: u64,
}

impl DfsphReport {
    /// Mean constant-density iterations per step.
    pub fn mean_density_iterations(&self) -> f64 {
        self.total_density_iterations as f64 / self.steps.max(1) as f64
    }

    /// Mean divergence iterations per step.
    pub fn mean_divergence_iterations(&self) -> f64 {
        self.total_divergence_iterations as f64 / self.steps.max(1) as f64
    }
}

/// What the scheme carries from step to step, per fluid particle in the fluid's order (the
/// grid's reorder and every removal permute it with the particles).
#[derive(Clone, Debug, Default)]
pub(crate) struct DfsphState {
    /// The constant-density solver's stiffness `K = p / rho^2` of the last step (m^5/(kg s^2)).
    pub kappa: Vec<Real>,
    /// The divergence solver's accumulated `beta` of the last step (m^5/(kg s)).
    pub kappa_v: Vec<Real>,
    /// Pressure `K rho^2` (Pa) of the last step.
    pub pressure: Vec<Real>,
    /// Solver statistics.
    pub report: DfsphReport,
    /// The mass the scheme's sums give each fluid particle (kg, per unit depth in 2D):
    /// `rho0 dp^D / S`, with `S = sum_k W(x_k) dp^D` the kernel sum over the particles'
    /// initial lattice (1.0024 for the cubic spline at h = sqrt(2) dp in 2D), so that a fresh
    /// lattice is at rest density. Without it the lattice starts 0.1-0.4 % compressed, above
    /// the solver's tolerance, and the solver blows the column apart to remove it.
    pub mass: Real,
    /// `1 / M`, with `M = -sum_k V fac(r_k) x_k^2` the pressure gradient's first moment over
    /// the same lattice (`V = mass / rho0`; 1 for an exact gradient; 1.0137 for the cubic
    /// spline at h = sqrt(2) dp in 2D). The pressure push is scaled by it, so that the solved
    /// pressure of a column at rest is rho g depth instead of that over M: a first-order
    /// kernel-gradient correction (Bonet & Lok 1999) taken once, for the lattice, instead of
    /// per particle.
    pub grad_scale: Real,
    /// The Jacobi relaxation, `OMEGA_LAMBDA / lambda_max` of the lattice, at most 0.5.
    pub omega: Real,
}

/// The nodes of a square (cubic) lattice of spacing `dp` in the box of half-width
/// `ceil(support / dp) + 1` spacings about a node (the node included), in z, y, x order: the
/// neighbourhood the lattice calibrations below sum over, as integer offsets.
fn lattice_nodes<K: Kernel>(k: &K, dim: usize, dp: f64) -> Vec<[i64; 3]> {
    let n = (k.support() as f64 / dp).ceil() as i64 + 1;
    let zr = if dim == 3 { -n..=n } else { 0..=0 };
    let mut nodes = Vec::new();
    for z in zr {
        for y in -n..=n {
            for x in -n..=n {
                nodes.push([x, y, z]);
            }
        }
    }
    nodes
}

/// The distance of lattice node `n` from the origin (m).
fn node_distance(n: &[i64; 3], dp: f64) -> f64 {
    ((n[0] * n[0] + n[1] * n[1] + n[2] * n[2]) as f64).sqrt() * dp
}

/// The largest eigenvalue of the pressure system over its diagonal for a periodic lattice of
/// spacing `dp` (the bulk, no walls). For `beta = exp(i k.x)` the system gives
/// `|g(k)|^2 / sum_j |grad W_j|^2` with `g(k) = sum_j sin(k.x_j) grad W_j`; the maximum over a
/// 24^D grid of the Brillouin zone. It grows with the neighbour count: 2.99 in 2D at
/// h = sqrt(2) dp, 9.4 in 3D at h = sqrt(3) dp.
fn lattice_lambda_max<K: Kernel>(k: &K, dim: usize, dp: f64) -> f64 {
    let mut pts: Vec<([f64; 3], f64)> = Vec::new();
    let mut diag = 0.0;
    for n in lattice_nodes(k, dim, dp) {
        let r = [n[0] as f64 * dp, n[1] as f64 * dp, n[2] as f64 * dp];
        let rr = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
        if rr == 0.0 || rr >= k.support() as f64 {
            continue;
        }
        let f = k.grad_factor(rr as Real) as f64;
        diag += f * f * rr * rr;
        pts.push((r, f));
    }
    let m = 24usize;
    let kz = if dim == 3 { m } else { 1 };
    let step = 2.0 * std::f64::consts::PI / (m as f64 * dp);
    let mut best = 0.0f64;
    for iz in 0..kz {
        for iy in 0..m {
            for ix in 0..m {
                let kv = [ix as f64 * step, iy as f64 * step, iz as f64 * step];
                let mut g = [0.0f64; 3];
                for (r, f) in &pts {
                    let s = (kv[0] * r[0] + kv[1] * r[1] + kv[2] * r[2]).sin() * f;
                    for a in 0..3 {
                        g[a] += s * r[a];
                    }
                }
                best = best.max(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
            }
        }
    }
    if diag > 0.0 { best / diag } else { 1.0 }
}

/// The pressure gradient's first moment over the lattice, `-sum_k V fac(r_k) x_k^2` along
/// one axis, with `V = dp^D / S`.
fn lattice_moment<K: Kernel>(k: &K, dim: usize, dp: f64, s: f64) -> f64 {
    let m = lattice_nodes(k, dim, dp).iter().fold(0.0, |m, n| {
        let x = n[0] as f64 * dp;
        m - k.grad_factor(node_distance(n, dp) as Real) as f64 * x * x
    });
    m * dp.powi(dim as i32) / s
}

/// The kernel sum `sum_k W(x_k) dp^D` over a square (cubic) lattice of spacing `dp` around a
/// node, the node included.
fn lattice_sum<K: Kernel>(k: &K, dim: usize, dp: f64) -> f64 {
    let s = lattice_nodes(k, dim, dp).iter().fold(0.0, |s, n| s + k.w(node_distance(n, dp) as Real) as f64);
    s * dp.powi(dim as i32)
}

impl DfsphState {
    /// Reorder like the fluid: new index `i` holds old index `order[i]` (shorter drops).
    pub fn permute(&mut self, order: &[u32]) {
        fn apply(v: &mut Vec<Real>, order: &[u32]) {
            if v.is_empty() {
                return;
            }
            let out: Vec<Real> = order.iter().map(|&i| v.get(i as usize).copied().unwrap_or(0.0)).collect();
            *v = out;
        }
        apply(&mut self.kappa, order);
        apply(&mut self.kappa_v, order);
        apply(&mut self.pressure, order);
    }
}

/// The part of [`DfsphState`] a checkpoint carries.
#[derive(Clone, Debug, Default)]
pub(crate) struct DfsphCheckpoint {
    pub kappa: Vec<Real>,
    pub kappa_v: Vec<Real>,
}

impl<D: Dim> Simulation<D> {
    /// Restore the warm starts from a checkpoint; the pressure follows from them.
    pub(crate) fn restore_dfsph(&mut self, ck: DfsphCheckpoint) {
        let pb = self.consts.p_background;
        self.dfsph.pressure = ck.kappa.iter().zip(&self.fluid.rho).map(|(kk, r)| kk * r * r + pb).collect();
        self.dfsph.kappa = ck.kappa;
        self.dfsph.kappa_v = ck.kappa_v;
    }
}

/// Neighbour lists in compressed rows: the neighbours of particle `a` are
/// `start[a]..start[a + 1]` of `j` (index into the other set), `grad` (`grad_a W`, 1/m^(D+1))
/// and `w` (`W`, 1/m^D).
#[derive(Default)]
struct Pairs<V> {
    start: Vec<u32>,
    j: Vec<u32>,
    grad: Vec<V>,
    w: Vec<Real>,
}

impl<V: Copy> Pairs<V> {
    #[inline(always)]
    fn range(&self, a: usize) -> std::ops::Range<usize> {
        self.start[a] as usize..self.start[a + 1] as usize
    }
}

/// The pairs of every particle of `pos_a` (in cells `cell_a`) with the particles of `pos_b`
/// (cell starts `start_b`) within the support; `skip_self` drops `j == a`.
fn build_pairs<D: Dim, K: Kernel>(
    k: &K,
    grid: &CellGrid,
    pos_a: &[D::V],
    cell_a: &[u32],
    pos_b: &[D::V],
    start_b: &[u32],
    skip_self: bool,
) -> Pairs<D::V> {
    let s2 = k.support() * k.support();
    let n = pos_a.len();
    let chunks: Vec<(Vec<u32>, Vec<u32>, Vec<D::V>, Vec<Real>)> = (0..n.div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| {
            let (lo, hi) = (c * CHUNK, ((c + 1) * CHUNK).min(n));
            let mut counts = Vec::with_capacity(hi - lo);
            let (mut j, mut grad, mut w) = (Vec::new(), Vec::new(), Vec::new());
            let mut last_cell = u32::MAX;
            let mut rows = NeighbourRowsCache::<D>::default();
            for a in lo..hi {
                if cell_a[a] != last_cell {
                    last_cell = cell_a[a];
                    rows.rows = Some(grid.rows::<D>(last_cell, start_b));
                }
                let rows = rows.rows.as_ref().expect("rows of the cell");
                let pa = pos_a[a];
                let before = j.len();
                for r in 0..rows.len {
                    let (s, e) = rows.ranges[r];
                    let shift = rows.shifts[r];
                    for b in s as usize..e as usize {
                        if skip_self && b == a {
                            continue;
                        }
                        let dr = pa - (pos_b[b] + shift);
                        let r2 = dr.length_squared();
                        if r2 < s2 {
                            let rr = r2.sqrt();
                            j.push(b as u32);
                            grad.push(dr * k.grad_factor(rr));
                            w.push(k.w(rr));
                        }
                    }
                }
                counts.push((j.len() - before) as u32);
            }
            (counts, j, grad, w)
        })
        .collect();
    let total: usize = chunks.iter().map(|c| c.1.len()).sum();
    let mut out = Pairs { start: Vec::with_capacity(n + 1), j: Vec::with_capacity(total), grad: Vec::with_capacity(total), w: Vec::with_capacity(total) };
    out.start.push(0);
    for (counts, j, grad, w) in chunks {
        let mut at = *out.start.last().expect("start");
        for c in counts {
            at += c;
            out.start.push(at);
        }
        out.j.extend_from_slice(&j);
        out.grad.extend_from_slice(&grad);
        out.w.extend_from_slice(&w);
    }
    out
}

/// The candidate rows of the current cell (rebuilt when the cell changes).
struct NeighbourRowsCache<D: Dim> {
    rows: Option<crate::neighbours::NeighbourRows<D::V>>,
}

impl<D: Dim> Default for NeighbourRowsCache<D> {
    fn default() -> Self {
        Self { rows: None }
    }
}

/// One step's geometry: the pair lists, the walls' weights and each particle's factor.
struct Frame<D: Dim> {
    ff: Pairs<D::V>,
    fb: Pairs<D::V>,
    /// `alpha_a`, the inverse of the pressure system's diagonal.
    alpha: Vec<Real>,
    /// Whether the divergence solver includes the particle (enough of its support filled).
    interior: Vec<bool>,
    /// Per active boundary particle, its fluid neighbours (`grad` unused).
    bf: Pairs<D::V>,
    /// Per active boundary particle, `sum_f W_bf` (0: no fluid near).
    wsum: Vec<Real>,
    /// Per active boundary particle, the hydrostatic part of its extrapolated pressure as a
    /// stiffness, `g . sum_f (x_b - x_f) W_bf / sum_f W_bf / rho0` (m^2/s^2 per kg/m^3).
    lift: Vec<Real>,
}

impl<D: Dim> Frame<D> {
    /// `Drho_a/Dt` with the fluid at velocities `v` and the walls at `vb`, particles of mass
    /// `m`.
    #[inline]
    fn drho_dt(&self, a: usize, m: Real, v: &[D::V], vb: &[D::V]) -> Real {
        let va = v[a];
        let mut drho = 0.0;
        for q in self.ff.range(a) {
            drho += m * (va - v[self.ff.j[q] as usize]).dot(self.ff.grad[q]);
        }
        for q in self.fb.range(a) {
            let b = self.fb.j[q] as usize;
            drho += m * (va - vb.get(b).copied().unwrap_or(D::V::ZERO)).dot(self.fb.grad[q]);
        }
        drho
    }
}

impl<D: Dim> Simulation<D> {
    /// One DFSPH step (see the module notes).
    pub(super) fn step_dfsph(&mut self, prm: DfsphParams) -> Result<()> {
        self.build_grid()?;
        let t0 = Instant::now();
        self.set_boundary_velocities();
        let h = self.consts.h;
        match self.setup.numerics.kernel {
            KernelKind::CubicSpline => self.dfsph_with(&CubicSpline::new(h, D::D), prm, t0),
            KernelKind::WendlandC2 => self.dfsph_with(&WendlandC2::new(h, D::D), prm, t0),
        }
    }

    fn dfsph_with<K: Kernel>(&mut self, k: &K, prm: DfsphParams, t0: Instant) -> Result<()> {
        let nf = self.fluid.len();
        if self.dfsph.mass == 0.0 {
            let dp = self.consts.dp as f64;
            let sum = lattice_sum(k, D::D, dp);
            self.dfsph.mass = (self.consts.mass as f64 / sum) as Real;
            self.dfsph.grad_scale = (1.0 / lattice_moment(k, D::D, dp, sum)) as Real;
            self.dfsph.omega = (OMEGA_LAMBDA / lattice_lambda_max(k, D::D, dp)).min(0.5) as Real;
        }
        if self.dfsph.kappa.is_empty() {
            // First step: the warm start begins from the initial densities' pressure (a
            // hydrostatic column is set up that way), so a column at rest starts at rest.
            let c = self.consts;
            self.dfsph.kappa = self.fluid.rho.iter().map(|&r| (c.pressure(r) - c.p_background).max(0.0) / (c.rho0 * c.rho0)).collect();
            self.dfsph.kappa_v = vec![0.0; nf];
        }
        // Particles created since (appended at the end) start cold.
        self.dfsph.kappa.resize(nf, 0.0);
        self.dfsph.kappa_v.resize(nf, 0.0);
        let frame = self.dfsph_frame(k);
        self.times.neighbours += t0.elapsed().as_secs_f64();
        let t1 = Instant::now();
        let c = self.consts;
        let rho0 = c.rho0;
        let na = self.grid.bound_active;
        let vb: Vec<D::V> = self.bound.vel[..na].to_vec();
        let mut report = self.dfsph.report;
        // 2. Divergence solver, with the last step's size as the scale of its error.
        let dt_prev = if self.run.dt > 0.0 { self.run.dt } else { prm.max_dt.min(self.flow_dt(&prm, &vec![D::V::ZERO; nf])) };
        let mut beta_v_total = vec![0.0 as Real; nf];
        let mut wall_v_total = vec![0.0 as Real; na];
        if prm.divergence {
            let warm: Vec<Real> = self.dfsph.kappa_v.iter().map(|&kv| WARM * kv).collect();
            let (it, err, total, wall) =
                self.dfsph_solve(&frame, &vb, &warm, prm.divergence_tolerance, prm.max_iterations, |drho, _a| drho, dt_prev as Real, true, 0.0);
            beta_v_total = total;
            wall_v_total = wall;
            report.divergence_iterations = it;
            report.divergence_error = err;
            report.total_divergence_iterations += it as u64;
            if err > prm.divergence_tolerance {
                report.unconverged += 1;
                if err > prm.fail_factor * prm.divergence_tolerance {
                    self.dfsph.report = report;
                    return Err(self.fail(FailureKind::SolverNotConverged { solver: "divergence".into(), iterations: it, error: err, tolerance: prm.divergence_tolerance }));
                }
            }
        } else {
            report.divergence_iterations = 0;
            report.divergence_error = 0.0;
        }
        // 3. Explicit forces and the step.
        let (ace, visc_b) = self.dfsph_explicit(&frame, &vb);
        let dt = match self.setup.numerics.time_step {
            TimeStep::Fixed { dt } => dt,
            TimeStep::Variable { .. } => self.flow_dt(&prm, &ace),
        };
        #[allow(clippy::neg_cmp_op_on_partial_ord)] // a NaN step must fail too
        if !(dt >= self.setup.numerics.dt_min) {
            return Err(self.fail(FailureKind::TimeStepCollapsed { dt, min: self.setup.numerics.dt_min }));
        }
        let dtr = dt as Real;
        self.fluid.vel.par_iter_mut().zip(ace.par_iter()).for_each(|(v, a)| *v += *a * dtr);
        // 4. Constant-density solver: the rate to remove is the predicted excess over the step.
        let rho = self.fluid.rho.clone();
        let warm: Vec<Real> = self.dfsph.kappa.iter().map(|&kk| WARM * kk * dtr).collect();
        let (it, err, beta_total, wall_total) = self.dfsph_solve(
            &frame,
            &vb,
            &warm,
            prm.density_tolerance,
            prm.max_iterations,
            move |drho, a| (rho[a] + dtr * drho - rho0) / dtr,
            dtr,
            false,
            dtr,
        );
        report.density_iterations = it;
        report.density_error = err;
        report.total_density_iterations += it as u64;
        report.steps += 1;
        if err > prm.density_tolerance {
            report.unconverged += 1;
            if err > prm.fail_factor * prm.density_tolerance {
                self.dfsph.report = report;
                return Err(self.fail(FailureKind::SolverNotConverged { solver: "constant density".into(), iterations: it, error: err, tolerance: prm.density_tolerance }));
            }
        }
        // K = (sum beta) / dt; p = K rho^2.
        let inv_dt = 1.0 / dtr;
        self.dfsph.kappa = beta_total.iter().map(|b| b * inv_dt).collect();
        self.dfsph.kappa_v = beta_v_total.clone();
        let pb = c.p_background;
        self.dfsph.pressure = self.dfsph.kappa.iter().zip(&self.fluid.rho).map(|(kk, r)| kk * r * r + pb).collect();
        self.dfsph.report = report;
        // Loads on the walls: minus what the wall terms did to the fluid over the step.
        let wall_sum: Vec<Real> = wall_total.iter().zip(&wall_v_total).map(|(a, b)| a + b).collect();
        self.dfsph_loads(&frame, &beta_total, &beta_v_total, &wall_sum, &visc_b, dtr);
        // Diagnostics the checks and the tools read.
        for (o, a) in self.fluid_out.iter_mut().zip(&ace) {
            o.ace = *a;
        }
        self.accumulate_loads();
        // 5. Positions.
        self.fluid.pos64.par_iter_mut().zip(self.fluid.vel.par_iter()).for_each(|(p, v)| *p += D::widen(*v) * dt);
        self.move_bodies(dt);
        self.finish_step(dt);
        self.times.integration += t1.elapsed().as_secs_f64();
        Ok(())
    }

    /// Pair lists, wall weights, densities and factors at the current positions; also fills
    /// the fluid outputs the checks read (neighbour count, nearest wall).
    fn dfsph_frame<K: Kernel>(&mut self, k: &K) -> Frame<D> {
        let c = self.consts;
        let (m, rho0) = (self.dfsph.mass, c.rho0);
        let grid = &self.grid;
        let na = grid.bound_active;
        let ff = build_pairs::<D, K>(k, grid, &self.fluid.pos, &grid.fluid_cell, &self.fluid.pos, &grid.fluid_start, true);
        let fb = build_pairs::<D, K>(k, grid, &self.fluid.pos, &grid.fluid_cell, &self.bound.pos, &grid.bound_start, false);
        // The walls are lattices of at least a support's thickness (the scenes build them for
        // the dynamic boundary condition), so each wall particle stands for a lattice node,
        // like frozen fluid, and weighs the fluid's mass `m` in every sum. Akinci et al.'s
        // volume `V_b = 1 / sum_k W_bk` is for one-layer walls: on a thick wall it doubles the
        // inner layer's weight (that layer has no wall on its fluid side) and the solver
        // pushes the fluid off every wall (measured: 25 kPa at the bottom of a 0.3 m column).
        // (The wall neighbours are all active: the cell starts cover the window only.)
        let w0 = k.w(0.0);
        let cg = self.dfsph.grad_scale;
        let nf = self.fluid.len();
        let d = D::D as Real;
        // Fullness of the support in the bulk: a particle with less than this share of the
        // lattice's kernel sum is at a free surface and left out of the divergence solver.
        let full = 0.95 * rho0;
        let (rho, alpha, interior): (Vec<Real>, Vec<Real>, Vec<bool>) = {
            let res: Vec<(Real, Real, bool)> = (0..nf)
                .into_par_iter()
                .with_min_len(256)
                .map(|a| {
                    let mut rho_a = m * w0;
                    let mut g = D::V::ZERO;
                    let mut g2 = 0.0;
                    for q in ff.range(a) {
                        rho_a += m * ff.w[q];
                        let gm = ff.grad[q] * m;
                        g += gm;
                        g2 += gm.length_squared();
                    }
                    let mut gb = D::V::ZERO;
                    for q in fb.range(a) {
                        rho_a += m * fb.w[q];
                        gb += fb.grad[q] * m;
                    }
                    g += gb;
                    // The diagonal of the system with the walls' mirrored pressure (their term
                    // counts beta_a twice): (G_f + G_b).(G_f + 2 G_b) + sum |m grad W|^2; the
                    // cross part is kept from going negative (a particle with more wall than
                    // fluid about it), where Jacobi needs a positive diagonal.
                    let den = g.length_squared() + g.dot(gb).max(0.0) + g2;
                    let alpha = if den > 1e-6 * (m * m) { 1.0 / (cg * den) } else { 0.0 };
                    (rho_a, alpha, rho_a >= full)
                })
                .collect();
            let _ = d;
            let mut r = (Vec::with_capacity(nf), Vec::with_capacity(nf), Vec::with_capacity(nf));
            for (x, y, z) in res {
                r.0.push(x);
                r.1.push(y);
                r.2.push(z);
            }
            r
        };
        self.fluid.rho = rho;
        // The fluid outputs the failure checks and `mean_neighbours` read.
        self.fluid_out.resize(nf, FluidOut::default());
        let bposv = &self.bound.pos;
        let fpos = &self.fluid.pos;
        self.fluid_out.par_iter_mut().enumerate().for_each(|(a, o)| {
            *o = FluidOut::default();
            o.neighbours = (ff.range(a).len() + fb.range(a).len()) as u32;
            o.min_bd2 = Real::MAX;
            for q in fb.range(a) {
                let b = fb.j[q] as usize;
                let r2 = (fpos[a] - bposv[b]).length_squared();
                if r2 < o.min_bd2 {
                    o.min_bd2 = r2;
                    o.nearest = b as u32;
                }
            }
        });
        self.bound_out.clear();
        self.bound_out.resize(na, BoundOut::default());
        // The walls' pressure is extrapolated from the fluid about each wall particle (Adami,
        // Hu & Adams 2012, eq. 27, with the fluid at rho0 and the wall's own acceleration left
        // out): a Shepard mean of the fluid's stiffness plus the body force's share.
        let bf = build_pairs::<D, K>(k, grid, &self.bound.pos[..na], &grid.bound_cell[..na], &self.fluid.pos, &grid.fluid_start, false);
        let g = D::narrow(D::P::from3(self.setup.physics.gravity));
        let fpos = &self.fluid.pos;
        let bpos = &self.bound.pos;
        let (wsum, lift): (Vec<Real>, Vec<Real>) = (0..na)
            .into_par_iter()
            .with_min_len(256)
            .map(|b| {
                let (mut sw, mut sl) = (0.0, 0.0);
                for q in bf.range(b) {
                    let w = bf.w[q];
                    sw += w;
                    sl += w * g.dot(bpos[b] - fpos[bf.j[q] as usize]);
                }
                if sw > 0.0 { (sw, sl / (sw * rho0)) } else { (0.0, 0.0) }
            })
            .unzip();
        Frame { ff, fb, alpha, interior, bf, wsum, lift }
    }

    /// The Jacobi iteration both solvers share. `rate(drho_dt, a)` maps particle `a`'s
    /// `Drho/Dt` at the current velocities to the rate the solve removes (kg/m^3/s: the
    /// compression rate, or the predicted density excess over the step divided by the step);
    /// each iteration adds `omega alpha_a rate_a` to `beta_a`, kept >= 0, and the error is the
    /// mean compression rate (the positive part) times `err_dt` as a fraction of rho0. Starts
    /// from `warm` where the particle is about to compress; returns the iterations, the final
    /// error, and the accumulated `beta` of the fluid and of the walls (warm start included).
    /// `lift_dt` scales the walls' body-force term (the step in the density solve, 0 in the
    /// divergence solve).
    #[allow(clippy::too_many_arguments)]
    fn dfsph_solve(
        &mut self,
        fr: &Frame<D>,
        vb: &[D::V],
        warm: &[Real],
        tol: f64,
        max_iter: u32,
        rate: impl Fn(Real, usize) -> Real + Sync,
        err_dt: Real,
        divergence: bool,
        lift_dt: Real,
    ) -> (u32, f64, Vec<Real>, Vec<Real>) {
        let nf = self.fluid.len();
        let m = self.dfsph.mass;
        let rho0 = self.consts.rho0 as f64;
        // The warm start (the caller weights it) is kept only where the particle is about to
        // compress (rate > 0), as SPlisHSPlasH does: kept everywhere, the solution ratchets
        // and drives a slow instability.
        let rates0: Vec<Real> = {
            let v = &self.fluid.vel;
            (0..nf).into_par_iter().with_min_len(256).map(|a| rate(fr.drho_dt(a, m, v, vb), a)).collect()
        };
        let mut total: Vec<Real> =
            warm.iter().zip(&rates0).enumerate().map(|(a, (w, r))| if *r > 0.0 && (!divergence || fr.interior[a]) { *w } else { 0.0 }).collect();
        let warm = total.clone();
        let warm = &warm[..];
        // The walls' accumulated beta: extrapolated from the fluid's after every update, so
        // the push applies the change (`wall_targets - wall_total`).
        let wall_targets = |tot: &[Real]| -> Vec<Real> {
            (0..fr.wsum.len())
                .into_par_iter()
                .with_min_len(256)
                .map(|b| {
                    if fr.wsum[b] == 0.0 {
                        return 0.0;
                    }
                    let mut s = 0.0;
                    for q in fr.bf.range(b) {
                        s += fr.bf.w[q] * tot[fr.bf.j[q] as usize];
                    }
                    (s / fr.wsum[b] + lift_dt * fr.lift[b]).max(0.0)
                })
                .collect()
        };
        let mut wall_total = wall_targets(&total);
        self.dfsph_push(fr, warm, &wall_total);
        // Projected Jacobi: each particle's accumulated beta stays >= 0 (no tension), but an
        // iteration may lower it, so that a warm start that pushed too hard is taken back
        // (clamping each increment at 0 instead leaves the over-push in the flow and feeds an
        // instability: still water blew up within a second).
        let omega = self.dfsph.omega;
        let mut inc = vec![0.0 as Real; nf];
        let mut res = vec![0.0 as Real; nf];
        let mut it = 0u32;
        let mut err;
        loop {
            {
                let v = &self.fluid.vel;
                let tot = &total;
                inc.par_iter_mut().zip(res.par_iter_mut()).enumerate().with_min_len(256).for_each(|(a, (d, r))| {
                    if divergence && !fr.interior[a] {
                        *d = 0.0;
                        *r = 0.0;
                        return;
                    }
                    let al = fr.alpha[a];
                    let x = rate(fr.drho_dt(a, m, v, vb), a);
                    let new_total = (tot[a] + omega * al * x).max(0.0);
                    *d = new_total - tot[a];
                    *r = x.max(0.0);
                });
            }
            let mean = det_fold(nf, 0.0f64, |s, a| s + res[a] as f64, |x, y| x + y) / nf.max(1) as f64;
            err = mean * err_dt as f64 / rho0;

            if (it >= 2 && err <= tol) || it >= max_iter {
                break;
            }
            total.par_iter_mut().zip(inc.par_iter()).for_each(|(t, b)| *t += *b);
            let new_wall = wall_targets(&total);
            let inc_w: Vec<Real> = new_wall.iter().zip(&wall_total).map(|(n, o)| n - o).collect();
            wall_total = new_wall;
            self.dfsph_push(fr, &inc, &inc_w);
            it += 1;
        }
        (it, err, total, wall_total)
    }

    /// Apply `dv_a = -c sum_f m (beta_a + beta_f) grad W_af - c sum_b m (beta_a + beta_b) grad W_ab`.
    fn dfsph_push(&mut self, fr: &Frame<D>, beta: &[Real], beta_w: &[Real]) {
        let m = self.dfsph.mass;
        let cg = self.dfsph.grad_scale;
        let dv: Vec<D::V> = (0..self.fluid.len())
            .into_par_iter()
            .with_min_len(256)
            .map(|a| {
                let ba = beta[a];
                let mut s = D::V::ZERO;
                for q in fr.ff.range(a) {
                    s += fr.ff.grad[q] * (m * (ba + beta[fr.ff.j[q] as usize]));
                }
                for q in fr.fb.range(a) {
                    let b = fr.fb.j[q] as usize;
                    s += fr.fb.grad[q] * (m * (ba + beta_w.get(b).copied().unwrap_or(0.0)));
                }
                s * cg
            })
            .collect();
        self.fluid.vel.par_iter_mut().zip(dv.par_iter()).for_each(|(v, d)| *v -= *d);
    }

    /// Gravity and viscosity per fluid particle (m/s^2), and the viscous acceleration the
    /// fluid gives each wall neighbour pair, summed per active boundary particle (as a force
    /// per fluid mass: multiply by the particle mass).
    fn dfsph_explicit(&self, fr: &Frame<D>, vb: &[D::V]) -> (Vec<D::V>, Vec<D::V>) {
        let cfg = self.loop_config();
        let c = self.consts;
        let (m, m_eos, eta2) = (self.dfsph.mass, c.mass, c.eta2);
        let rho0 = c.rho0;
        let f = &self.fluid;
        let bpos = &self.bound.pos;
        let g = cfg.gravity;
        // No-slip walls (`no_slip`): in the viscous term a wall particle moves with the ghost
        // velocity `2 v_wall - <v_fluid>` (the Shepard mean of the fluid about it, Adami et al.
        // 2012), so the wall's velocity is met at the wall surface, half a spacing in front of
        // the first wall layer, instead of at the wall particles.
        let ghost: Option<Vec<D::V>> = cfg.no_slip.then(|| {
            (0..fr.wsum.len())
                .into_par_iter()
                .with_min_len(256)
                .map(|b| {
                    if fr.wsum[b] == 0.0 {
                        return vb[b];
                    }
                    let mut s = D::V::ZERO;
                    for q in fr.bf.range(b) {
                        s += f.vel[fr.bf.j[q] as usize] * fr.bf.w[q];
                    }
                    vb[b] * 2.0 - s * (1.0 / fr.wsum[b])
                })
                .collect()
        });
        let vb = ghost.as_deref().unwrap_or(vb);
        let pair = |dr: D::V, dv: D::V, grad: D::V, mb: Real, rho_a: Real, rho_b: Real| -> D::V {
            let r2 = dr.length_squared();
            let inv_r2e = 1.0 / (r2 + eta2);
            match cfg.viscosity {
                LoopViscosity::Artificial(ach) => {
                    let pi = artificial_viscosity::pi_ab(ach, mb, dv.dot(dr), inv_r2e, rho_a, rho_b);
                    grad * (-pi)
                }
                LoopViscosity::Laminar(m4nu) => {
                    let fac = laminar_lo_shao2002::factor(m4nu * (mb / m_eos), dr.dot(grad), inv_r2e, rho_a, rho_b);
                    dv * fac
                }
            }
        };
        let ace: Vec<D::V> = (0..f.len())
            .into_par_iter()
            .with_min_len(256)
            .map(|a| {
                let (pa, va, ra) = (f.pos[a], f.vel[a], f.rho[a]);
                let mut acc = g;
                for q in fr.ff.range(a) {
                    let j = fr.ff.j[q] as usize;
                    acc += pair(pa - f.pos[j], va - f.vel[j], fr.ff.grad[q], m, ra, f.rho[j]);
                }
                for q in fr.fb.range(a) {
                    let b = fr.fb.j[q] as usize;
                    acc += pair(pa - bpos[b], va - vb.get(b).copied().unwrap_or(D::V::ZERO), fr.fb.grad[q], m, ra, rho0);
                }
                acc
            })
            .collect();
        // The walls' share: the same pair terms summed per wall particle, sequentially in
        // fluid order (deterministic), as a force over the fluid particle mass.
        let mut visc_b = vec![D::V::ZERO; fr.wsum.len()];
        for a in 0..f.len() {
            let (pa, va, ra) = (f.pos[a], f.vel[a], f.rho[a]);
            for q in fr.fb.range(a) {
                let b = fr.fb.j[q] as usize;
                if b >= visc_b.len() {
                    continue;
                }
                let a_f = pair(pa - bpos[b], va - vb[b], fr.fb.grad[q], m, ra, rho0);
                visc_b[b] -= a_f;
            }
        }
        (ace, visc_b)
    }

    /// The step the flow allows: `cfl dp / max|v + a dt_max|`, `cfl sqrt(h / max|a|)`, the
    /// viscous limit and `max_dt`.
    fn flow_dt(&self, prm: &DfsphParams, ace: &[D::V]) -> f64 {
        let c = self.consts;
        let (vmax2, amax2) = self
            .fluid
            .vel
            .par_iter()
            .zip(ace.par_iter())
            .map(|(v, a)| (v.length_squared(), a.length_squared()))
            .reduce(|| (0.0, 0.0), |x, y| (x.0.max(y.0), x.1.max(y.1)));
        let (vmax, amax) = ((vmax2 as f64).sqrt(), (amax2 as f64).sqrt());
        let dp = c.dp as f64;
        let h = c.h as f64;
        let mut dt = prm.max_dt;
        // Speed after a step of max_dt at most: the step is chosen for the velocity it ends with.
        let v_end = vmax + amax * dt;
        if v_end > 0.0 {
            dt = dt.min(prm.cfl * dp / v_end);
        }
        if amax > 0.0 {
            dt = dt.min(prm.cfl * (h / amax).sqrt());
        }
        let nu = match self.setup.physics.viscosity {
            Viscosity::Laminar { nu, .. } => nu,
            // Monaghan's artificial viscosity acts as nu = alpha c0 h / (2 (D + 2)).
            Viscosity::Artificial { alpha } => alpha * c.c0 as f64 * h / (2.0 * (D::D as f64 + 2.0)),
        };
        if nu > 0.0 {
            dt = dt.min(0.125 * h * h / nu);
        }
        dt
    }

    /// The fluid's loads on the walls over the step, into the boundary outputs (as force per
    /// fluid particle mass, the convention of [`Simulation::boundary_load`]).
    fn dfsph_loads(&mut self, fr: &Frame<D>, beta: &[Real], beta_v: &[Real], beta_w: &[Real], visc_b: &[D::V], dt: Real) {
        let m = self.dfsph.mass;
        let inv_dt = self.dfsph.grad_scale / dt;
        let mut acc = visc_b.to_vec();
        for a in 0..self.fluid.len() {
            let s = beta[a] + beta_v[a];
            for q in fr.fb.range(a) {
                let b = fr.fb.j[q] as usize;
                if b < acc.len() {
                    // The fluid got dv = -c m (beta_a + beta_b) grad W over the step; the wall
                    // the opposite momentum, as a force over the step.
                    acc[b] += fr.fb.grad[q] * (m * (s + beta_w[b]) * inv_dt);
                }
            }
        }
        // `accumulate_loads` multiplies by the WCSPH particle mass; the scheme's is `mass`.
        let scale = self.dfsph.mass / self.consts.mass;
        for (o, a) in self.bound_out.iter_mut().zip(acc) {
            o.ace = a * scale;
        }
    }
}
