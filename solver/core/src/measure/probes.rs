//! Point probes: Shepard-normalised kernel interpolation of fluid pressure and velocity,
//! `f(x) = sum_b f_b W(x - x_b) V_b / sum_b W(x - x_b) V_b`, over fluid particles only.
//!
//! A probe on a wall ([`ProbeMode::Wall`], a pressure tap or a gauge on a structure) has the
//! wall in half of its support or more, so the fluid's kernel sum there lies near 0.5 at a flat
//! wall, 0.25 in a 2D corner and 0.125 in a 3D one: the fluid probe's dry threshold calls it
//! dry although it is under water, and its Shepard mean is the pressure half a support inside
//! the fluid. The wall probe instead (i) counts the boundary particles' share of the
//! normalisation, `S_b = sum_wall W V`, and calls the point wet when the fluid fills at least
//! [`WALL_DRY_THRESHOLD`] of the rest of the support, `S_f >= WALL_DRY_THRESHOLD (1 - S_b)`;
//! and (ii)
//! extrapolates each fluid particle's pressure to the wall point with the body force, as wall
//! pressures are extrapolated for boundary conditions (Adami, Hu & Adams 2012, eq. 27):
//! `p_w = sum_f V_f W_wf (p_f + rho_f g . (x_w - x_f)) / S_f`. Hydrostatic pressure is then
//! exact at a wall and in a corner. The wall's own acceleration (eq. 27's `a_w`) is left out:
//! on a moving wall the reading lacks `rho a_w . r`, a fraction of a support's worth.


use crate::kernels::{CubicSpline, Kernel, KernelKind, WendlandC2};
use crate::math::{det_fold, Dim, VectorOps};
use crate::simulation::Simulation;

/// A probe reading.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProbeValue {
    /// Pressure (Pa), NaN when the probe is dry.
    pub pressure: f64,
    /// Velocity (m/s), NaN when dry.
    pub velocity: [f64; 3],
    /// Kernel sum `sum W V` (-): about 1 inside the fluid, falling to 0 outside.
    pub kernel_sum: f64,
}

/// A probe is "dry" when the kernel sum is below this (less than a quarter of the support
/// filled with fluid; a wall probe: of the support less the wall's share).
pub const DRY_THRESHOLD: f64 = 0.25;

/// A wall probe is dry when the fluid fills less than this of the support the wall leaves
/// (`S_f < WALL_DRY_THRESHOLD (1 - S_b)`). Lower than [`DRY_THRESHOLD`]: dynamic boundary
/// particles keep a moving flow 1.5-2 spacings off the wall, so under a sheet three spacings
/// deep the fluid fills only 0.11-0.13 of the support at a floor tap (2D dam break, a/10).
pub const WALL_DRY_THRESHOLD: f64 = 0.08;

/// Where a probe sits, which sets how it reads (see the module notes).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ProbeMode {
    /// In the fluid: the Shepard mean of the fluid particles in the support (default).
    #[default]
    Fluid,
    /// On a wall: the fluid's pressure extrapolated to the point, wet by the fluid's share of
    /// the support that the wall leaves.
    Wall,
}

/// Interpolate at `point` (m) as a probe of `mode`.
pub fn probe_in<D: Dim>(sim: &Simulation<D>, point: [f64; 3], mode: ProbeMode) -> ProbeValue {
    match mode {
        ProbeMode::Fluid => probe(sim, point),
        ProbeMode::Wall => match sim.setup().numerics.kernel {
            KernelKind::CubicSpline => wall_probe_with(sim, point, &CubicSpline::new(sim.constants().h, D::D)),
            KernelKind::WendlandC2 => wall_probe_with(sim, point, &WendlandC2::new(sim.constants().h, D::D)),
        },
    }
}

fn wall_probe_with<D: Dim, K: Kernel>(sim: &Simulation<D>, point: [f64; 3], k: &K) -> ProbeValue {
    let c = sim.constants();
    // A fluid particle's volume is its mass over its density, with the scheme's mass (under
    // DFSPH the kernel-sum density is made with it; see `Simulation::fluid_particle_mass`).
    let m = sim.fluid_particle_mass() as crate::math::Real;
    let g = sim.setup().physics.gravity;
    let x = D::narrow(D::P::from3(point));
    let xw = point;
    let s2 = k.support() * k.support();
    let f = sim.fluid();
    let (sw, sp, sv) = det_fold(
        f.len(),
        (0.0f64, 0.0f64, [0.0f64; 3]),
        |mut acc, i| {
            let d = x - f.pos[i];
            let r2 = d.length_squared();
            if r2 < s2 {
                let rho = f.rho[i] as f64;
                let w = k.w(r2.sqrt()) as f64 * m as f64 / rho;
                let xf = f.pos64[i].to3();
                let lift: f64 = (0..3).map(|a| g[a] * (xw[a] - xf[a])).sum();
                acc.0 += w;
                acc.1 += w * (sim.fluid_pressure(i) as f64 + rho * lift);
                let v = f.vel[i].to3();
                for (a, vj) in acc.2.iter_mut().zip(v) {
                    *a += w * vj as f64;
                }
            }
            acc
        },
        |a, b| (a.0 + b.0, a.1 + b.1, [a.2[0] + b.2[0], a.2[1] + b.2[1], a.2[2] + b.2[2]]),
    );
    let b = sim.boundary();
    let sb = det_fold(
        b.len(),
        0.0f64,
        |acc, i| {
            let r2 = (x - b.pos[i]).length_squared();
            if r2 < s2 { acc + k.w(r2.sqrt()) as f64 * (c.mass / b.rho[i]) as f64 } else { acc }
        },
        |a, b| a + b,
    );
    if !(sw > 0.0 && sw >= WALL_DRY_THRESHOLD * (1.0 - sb).max(0.0)) {
        return ProbeValue { pressure: f64::NAN, velocity: [f64::NAN; 3], kernel_sum: sw };
    }
    ProbeValue { pressure: sp / sw, velocity: [sv[0] / sw, sv[1] / sw, sv[2] / sw], kernel_sum: sw }
}

/// Interpolate at `point` (m).
pub fn probe<D: Dim>(sim: &Simulation<D>, point: [f64; 3]) -> ProbeValue {
    match sim.setup().numerics.kernel {
        KernelKind::CubicSpline => probe_with(sim, point, &CubicSpline::new(sim.constants().h, D::D)),
        KernelKind::WendlandC2 => probe_with(sim, point, &WendlandC2::new(sim.constants().h, D::D)),
    }
}

fn probe_with<D: Dim, K: Kernel>(sim: &Simulation<D>, point: [f64; 3], k: &K) -> ProbeValue {
    let m = sim.fluid_particle_mass() as crate::math::Real;
    let f = sim.fluid();
    let x = D::narrow(D::P::from3(point));
    let s2 = k.support() * k.support();
    let (sw, sp, sv) = det_fold(
        f.len(),
        (0.0f64, 0.0f64, [0.0f64; 3]),
        |mut acc, i| {
                let d = x - f.pos[i];
                let r2 = d.length_squared();
                if r2 < s2 {
                    let w = k.w(r2.sqrt()) as f64 * (m / f.rho[i]) as f64;
                    acc.0 += w;
                    acc.1 += w * sim.fluid_pressure(i) as f64;
                    let v = f.vel[i].to3();
                    for (a, vj) in acc.2.iter_mut().zip(v) {
                        *a += w * vj as f64;
                    }
                }
                acc
            },
        |a, b| (a.0 + b.0, a.1 + b.1, [a.2[0] + b.2[0], a.2[1] + b.2[1], a.2[2] + b.2[2]]),
    );
    if sw < DRY_THRESHOLD {
        return ProbeValue { pressure: f64::NAN, velocity: [f64::NAN; 3], kernel_sum: sw };
    }
    ProbeValue { pressure: sp / sw, velocity: [sv[0] / sw, sv[1] / sw, sv[2] / sw], kernel_sum: sw }
}
