//! Point probes: Shepard-normalised kernel interpolation of fluid pressure and velocity,
//! `f(x) = sum_b f_b W(x - x_b) V_b / sum_b W(x - x_b) V_b`, over fluid particles only.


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
/// filled with fluid).
pub const DRY_THRESHOLD: f64 = 0.25;

/// Interpolate at `point` (m).
pub fn probe<D: Dim>(sim: &Simulation<D>, point: [f64; 3]) -> ProbeValue {
    match sim.setup().numerics.kernel {
        KernelKind::CubicSpline => probe_with(sim, point, &CubicSpline::new(sim.constants().h, D::D)),
        KernelKind::WendlandC2 => probe_with(sim, point, &WendlandC2::new(sim.constants().h, D::D)),
    }
}

fn probe_with<D: Dim, K: Kernel>(sim: &Simulation<D>, point: [f64; 3], k: &K) -> ProbeValue {
    let c = sim.constants();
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
                    let w = k.w(r2.sqrt()) as f64 * (c.mass / f.rho[i]) as f64;
                    acc.0 += w;
                    acc.1 += w * c.pressure(f.rho[i]) as f64;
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
