//! Diagnostics of the fluid state: density noise, kinetic energy, angular momentum, pressures.

use super::*;

impl<D: Dim> Simulation<D> {
    /// Particle-scale density noise: the `q`-quantile over fluid particles of
    /// `|rho_a - <rho>_a| / rho0`, where `<rho>_a` is the Shepard kernel average of the
    /// neighbours' densities (the particle itself excluded). Hydrostatic and other smooth
    /// density variations cancel; the checkerboard noise that density diffusion removes does
    /// not. Uses the cell grid of the last step (particles have moved less than 0.2 h since).
    pub fn density_noise_quantile(&self, q: f64) -> f64 {
        if self.fluid.is_empty() || self.grid.fluid_cell.len() != self.fluid.len() {
            return 0.0;
        }
        let kernel = CubicSpline::new(self.consts.h, D::D);
        let s2 = self.consts.support * self.consts.support;
        let rho0 = self.consts.rho0 as f64;
        let f = &self.fluid;
        let grid = &self.grid;
        // Under DFSPH the density is a kernel sum, low by geometry wherever the support is not
        // full of fluid (a free surface, a splash): only the particles with a full support
        // (rho >= 0.95 rho0, the divergence solver's interior) and their interior neighbours
        // count.
        let interior = |i: usize| !self.is_incompressible() || f.rho[i] as f64 >= 0.95 * rho0;
        let mut d: Vec<f64> = (0..f.len())
            .into_par_iter()
            .map(|a| {
                if !interior(a) {
                    return 0.0;
                }
                let rows = grid.rows::<D>(grid.fluid_cell[a], &grid.fluid_start);
                let (mut sw, mut sr) = (0.0f64, 0.0f64);
                for r in 0..rows.len {
                    let (s, e) = rows.ranges[r];
                    for b in s as usize..e as usize {
                        if b == a || !interior(b) {
                            continue;
                        }
                        let r2 = (f.pos[a] - (f.pos[b] + rows.shifts[r])).length_squared();
                        if r2 < s2 {
                            let w = kernel.w(r2.sqrt()) as f64 / f.rho[b] as f64;
                            sw += w;
                            sr += w * f.rho[b] as f64;
                        }
                    }
                }
                if sw > 0.0 {
                    (f.rho[a] as f64 - sr / sw).abs() / rho0
                } else {
                    0.0
                }
            })
            .collect();
        let k = ((d.len() - 1) as f64 * q.clamp(0.0, 1.0)).round() as usize;
        let (_, v, _) = d.select_nth_unstable_by(k, |a, b| a.total_cmp(b));
        *v
    }

    /// The mass of a fluid particle (kg; kg/m in 2D): `rho0 dp^D` under WCSPH; under DFSPH the
    /// scheme's, which its kernel sums make the rest density of a lattice (`rho0 dp^D / S`,
    /// `S` the kernel sum over the lattice; see `dfsph.rs`). Before the scheme's first step,
    /// the WCSPH value.
    pub fn fluid_particle_mass(&self) -> f64 {
        if self.dfsph.mass > 0.0 { self.dfsph.mass as f64 } else { self.consts.mass as f64 }
    }

    /// Total kinetic energy of the fluid (J; J/m in 2D).
    pub fn kinetic_energy(&self) -> f64 {
        let m = self.fluid_particle_mass();
        self.fluid.vel.iter().map(|v| 0.5 * m * v.length_squared() as f64).sum()
    }

    /// Angular momentum of the fluid about `c` (kg m^2/s; per metre in 2D), in f64.
    pub fn fluid_angular_momentum(&self, c: [f64; 3]) -> [f64; 3] {
        let m = self.fluid_particle_mass();
        let mut l = [0.0; 3];
        for (p, v) in self.fluid.pos64.iter().zip(&self.fluid.vel) {
            let a = p.to3();
            let r = [a[0] - c[0], a[1] - c[1], a[2] - c[2]];
            let vv = v.to3();
            let t = cross3(r, [vv[0] as f64 * m, vv[1] as f64 * m, vv[2] as f64 * m]);
            for k in 0..3 {
                l[k] += t[k];
            }
        }
        l
    }

    /// Per-particle pressure of the fluid (Pa), in storage order.
    pub fn fluid_pressures(&self) -> Vec<Real> {
        (0..self.fluid.len()).map(|i| self.fluid_pressure(i)).collect()
    }
}
