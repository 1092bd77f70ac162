//! The fluid-fluid part of the fluid loop in a form the compiler vectorises.
//!
//! The hits of a particle's neighbour search are gathered into struct-of-arrays scratch
//! (relative position, relative velocity, density, 1/density, pressure, SPS stress), padded to a
//! multiple of [`LANES`] with inert entries beyond the support, and evaluated `LANES` pairs at a
//! time into per-lane accumulators that are summed in a fixed order at the end: the same
//! formulas as `pair_momentum`, without branches, so that LLVM emits packed SIMD (SSE2 by
//! default, AVX2 with `-C target-cpu=native`), and still deterministic.

use super::interaction::{tensile_fab, tensile_r, FluidOut, LoopConfig, LoopDelta, LoopViscosity};
use crate::kernels::Kernel;
use crate::math::{Dim, Real, SymTensor, VectorOps};
use crate::particles::ParticleSet;

/// Pairs evaluated together.
pub(crate) const LANES: usize = 8;

/// Scratch for the fluid neighbours of one particle.
#[derive(Default)]
pub(crate) struct Block {
    dr: [Vec<Real>; 3],
    dv: [Vec<Real>; 3],
    rho: Vec<Real>,
    inv: Vec<Real>,
    p: Vec<Real>,
    tau: [Vec<Real>; 6],
    /// Sorted index of each neighbour.
    idx: Vec<u32>,
    /// What each pair gives the neighbour `b` (symmetric evaluation only): acceleration
    /// (SPS included), drho/dt, shifting sums, strain rate. (The viscous dt term and the
    /// neighbour count stay with `a`: only their maximum and total are used.)
    b_ace: [Vec<Real>; 3],
    b_ar: Vec<Real>,
    b_gc: [Vec<Real>; 3],
    b_divr: Vec<Real>,
    b_strain: [Vec<Real>; 6],
    len: usize,
}

/// Sums of the fluid-fluid pairs of one particle.
#[derive(Clone, Copy, Default)]
pub(crate) struct BlockSums {
    pub ace: [Real; 3],
    pub ar: Real,
    pub gradc: [Real; 3],
    pub divr: Real,
    pub visc: Real,
    pub strain: [Real; 6],
    pub sps: [Real; 3],
}

impl Block {
    /// Start a new particle.
    #[inline(always)]
    pub fn clear(&mut self) {
        self.len = 0;
    }

    fn ensure(&mut self, n: usize) {
        if self.rho.len() < n {
            let m = n.next_multiple_of(LANES) + LANES;
            for v in self.dr.iter_mut().chain(self.dv.iter_mut()).chain(self.tau.iter_mut()) {
                v.resize(m, 0.0);
            }
            for v in self.b_ace.iter_mut().chain(self.b_gc.iter_mut()).chain(self.b_strain.iter_mut()) {
                v.resize(m, 0.0);
            }
            for v in [&mut self.rho, &mut self.inv, &mut self.p, &mut self.b_ar, &mut self.b_divr] {
                v.resize(m, 0.0);
            }
            self.idx.resize(m, 0);
        }
    }

    /// Append the neighbours `s + hits[j]` of a particle at `pa` moving with `va`, found in a
    /// row whose positions are shifted by `shift`: with `dr = pa - (x_b + shift)` and
    /// `dv = va - v_b`, written range by range without per-entry capacity checks (a gather
    /// one neighbour at a time was a quarter of the fluid loop).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub fn gather<D: Dim>(
        &mut self,
        hits: &[u32],
        s: usize,
        pa: D::V,
        shift: D::V,
        va: D::V,
        set: &ParticleSet<D>,
        inv: &[Real],
        press: &[Real],
        sps: bool,
    ) {
        let n = hits.len();
        let (base, end) = (self.len, self.len + n);
        self.ensure(end);
        let pos = &set.pos[..];
        let vel = &set.vel[..];
        let rho = &set.rho[..];
        let Block { dr, dv, rho: rho_o, inv: inv_o, p: p_o, tau, idx, .. } = self;
        let [dr0, dr1, dr2] = dr;
        let [dv0, dv1, dv2] = dv;
        let (dr0, dr1, dr2) = (&mut dr0[base..end], &mut dr1[base..end], &mut dr2[base..end]);
        let (dv0, dv1, dv2) = (&mut dv0[base..end], &mut dv1[base..end], &mut dv2[base..end]);
        let (rho_o, inv_o, p_o) = (&mut rho_o[base..end], &mut inv_o[base..end], &mut p_o[base..end]);
        let idx = &mut idx[base..end];
        for j in 0..n {
            let b = s + hits[j] as usize;
            idx[j] = b as u32;
            let d = (pa - (pos[b] + shift)).to3();
            let u = (va - vel[b]).to3();
            dr0[j] = d[0];
            dr1[j] = d[1];
            dr2[j] = d[2];
            dv0[j] = u[0];
            dv1[j] = u[1];
            dv2[j] = u[2];
            rho_o[j] = rho[b];
            inv_o[j] = inv[b];
            p_o[j] = press[b];
        }
        if sps {
            for (k, t) in tau.iter_mut().enumerate().take(<D::T as SymTensor>::N) {
                let t = &mut t[base..end];
                for j in 0..n {
                    t[j] = set.tau[s + hits[j] as usize].components()[k];
                }
            }
        }
        self.len = end;
    }

    /// Number of neighbours gathered.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Add the neighbours' shares of the last symmetric [`Block::evaluate`] to `out`, whose
    /// first entry is the particle with sorted index `offset`.
    #[inline(always)]
    pub fn scatter<D: Dim>(&self, out: &mut [FluidOut<D>], offset: usize, shifting: bool, sps: bool) {
        let n = self.len;
        let idx = &self.idx[..n];
        let (a0, a1, a2) = (&self.b_ace[0][..n], &self.b_ace[1][..n], &self.b_ace[2][..n]);
        let ar = &self.b_ar[..n];
        for j in 0..n {
            let o = &mut out[idx[j] as usize - offset];
            o.ace += D::V::from3([a0[j], a1[j], a2[j]]);
            o.ar += ar[j];
        }
        if shifting {
            let (g0, g1, g2, dv) = (&self.b_gc[0][..n], &self.b_gc[1][..n], &self.b_gc[2][..n], &self.b_divr[..n]);
            for j in 0..n {
                let o = &mut out[idx[j] as usize - offset];
                o.gradc += D::V::from3([g0[j], g1[j], g2[j]]);
                o.divr += dv[j];
            }
        }
        if sps {
            let nc = <D::T as SymTensor>::N;
            for j in 0..n {
                let o = &mut out[idx[j] as usize - offset];
                for (k, c) in o.strain.components_mut().iter_mut().enumerate().take(nc) {
                    *c += self.b_strain[k][j];
                }
            }
        }
    }

    /// Evaluate all gathered pairs for particle `a`. `SYM`: also keep what each pair gives
    /// the neighbour (equal and opposite force, its own continuity, diffusion, shifting and
    /// strain terms) for [`Block::scatter`], so that each pair is evaluated once for both.
    /// `TAYLOR`: the Fourtakas hydrostatic term by its Taylor form (branch-free) or by `powf`
    /// (`cfg.hydro_taylor`). `SHIFT`: compute the shifting sums (`cfg.shifting`; a const flag,
    /// not a 0/1 factor: without shifting they would be a sixth of the lane loop's arithmetic
    /// and registers for nothing). `SPS`: the SPS stress terms (`cfg.sps`; as a runtime flag its
    /// nine accumulators stayed live through the lane loop without it, and were unpacked and
    /// repacked every lane group). `TENSILE`: Monaghan's tensile correction in the pressure term
    /// (`cfg.tensile`). The loops choose the variant once per loop, not per particle
    /// (`with_variant!` in `interaction`), so that each loop holds one copy of the lane loop.
    #[allow(clippy::too_many_arguments)]
    pub fn evaluate<D: Dim, K: Kernel, const TAYLOR: bool, const SHIFT: bool, const SPS: bool, const TENSILE: bool, const SYM: bool>(
        &mut self,
        cfg: &LoopConfig<D::V>,
        kernel: &K,
        rho_a: Real,
        inv_a: Real,
        p_a: Real,
        tau_a: &D::T,
    ) -> BlockSums {
        let n = self.len;
        let padded = n.next_multiple_of(LANES);
        self.ensure(padded);
        // Inert padding: beyond the support the kernel gradient is zero, so every term is.
        for i in n..padded {
            self.dr[0][i] = 4.0 * kernel.support();
            for k in 1..3 {
                self.dr[k][i] = 0.0;
            }
            for k in 0..3 {
                self.dv[k][i] = 0.0;
            }
            self.rho[i] = cfg.rho0;
            self.inv[i] = 1.0 / cfg.rho0;
            self.p[i] = 0.0;
            for t in self.tau.iter_mut() {
                t[i] = 0.0;
            }
        }
        let d3 = D::D == 3;
        let m = cfg.mass;
        let (alpha_c0_h, mass_4nu, laminar) = match cfg.viscosity {
            LoopViscosity::Artificial(a) => (a, 0.0, false),
            LoopViscosity::Laminar(l) => (0.0, l, true),
        };
        let (dcoef, fourtakas) = match cfg.delta {
            LoopDelta::None => (0.0, false),
            LoopDelta::Molteni(c) => (c, false),
            LoopDelta::Fourtakas(c) => (c, true),
        };
        let g = cfg.gravity.to3();
        let tau_a = tau_a.components();
        let mut ta = [0.0; 6];
        ta[..tau_a.len()].copy_from_slice(tau_a);
        let c2 = cfg.inv_gamma * (cfg.inv_gamma - 1.0) * 0.5;
        let c3 = c2 * (cfg.inv_gamma - 2.0) * (1.0 / 3.0);

        let mut ace = [[0.0 as Real; LANES]; 3];
        let mut ar = [0.0 as Real; LANES];
        let mut gc = [[0.0 as Real; LANES]; 3];
        let mut divr = [0.0 as Real; LANES];
        let mut visc = [0.0 as Real; LANES];
        let mut strain = [[0.0 as Real; LANES]; 6];
        let mut sps = [[0.0 as Real; LANES]; 3];

        // Feature switches as 0/1 factors keep the lane loop free of branches.
        let k_lam = if laminar { mass_4nu } else { 0.0 };
        let k_av = if laminar { 0.0 } else { alpha_c0_h };
        let k_hyd = if fourtakas { cfg.rho0_over_b } else { 0.0 };
        let support4 = 4.0 * kernel.support();
        let vol_a = m * inv_a;
        let ten_a = tensile_r(p_a, inv_a);
        for c in (0..padded).step_by(LANES) {
            let mut x = [[0.0 as Real; LANES]; 3];
            let mut v = [[0.0 as Real; LANES]; 3];
            for k in 0..3 {
                x[k].copy_from_slice(&self.dr[k][c..c + LANES]);
                v[k].copy_from_slice(&self.dv[k][c..c + LANES]);
            }
            let mut rho_b = [0.0 as Real; LANES];
            let mut inv_b = [0.0 as Real; LANES];
            let mut p_b = [0.0 as Real; LANES];
            rho_b.copy_from_slice(&self.rho[c..c + LANES]);
            inv_b.copy_from_slice(&self.inv[c..c + LANES]);
            p_b.copy_from_slice(&self.p[c..c + LANES]);
            let mut fac = [0.0 as Real; LANES];
            // The neighbours' shares, kept in registers and stored once per lane group, so
            // that the lane loop stays vectorised.
            let mut b_ace = [[0.0 as Real; LANES]; 3];
            let mut b_gc = [[0.0 as Real; LANES]; 3];
            let (mut b_ar, mut b_divr) = ([0.0 as Real; LANES], [0.0 as Real; LANES]);
            let mut b_strain = [[0.0 as Real; LANES]; 6];
            for l in 0..LANES {
                let (dx, dy, dz) = (x[0][l], x[1][l], if d3 { x[2][l] } else { 0.0 });
                let (ux, uy, uz) = (v[0][l], v[1][l], if d3 { v[2][l] } else { 0.0 });
                let r2 = dx * dx + dy * dy + dz * dz;
                let r = r2.sqrt().min(support4);
                // One division for 1/(r^2 + eta^2), 1/(rho_a + rho_b) and (cubic spline) 1/r:
                // vector division is the lane loop's slowest instruction.
                let (den_r2e, den_sum) = (r2 + cfg.eta2, rho_a + rho_b[l]);
                let den_r = if K::USES_INV_R { r } else { 1.0 };
                let inv_all = 1.0 / (den_r2e * den_sum * den_r);
                let inv_r2e_sum = inv_all * den_r; // 1 / ((r^2 + eta^2)(rho_a + rho_b))
                let inv_r2e = inv_r2e_sum * den_sum;
                let f_w = kernel.grad_factor_branchless(r, inv_all * den_r2e * den_sum);
                fac[l] = f_w;
                let (gx, gy, gz) = (dx * f_w, dy * f_w, dz * f_w);
                let dvg = ux * gx + uy * gy + uz * gz;
                let rg = dx * gx + dy * gy + dz * gz;
                let dvdr = ux * dx + uy * dy + uz * dz;
                let mut prs = m * (p_a + p_b[l]) * inv_a * inv_b[l];
                if TENSILE {
                    // The padding's W is zero beyond the support, so it stays inert.
                    let fab = tensile_fab(kernel.w_branchless(r), cfg.inv_w_dp);
                    prs += m * fab * (ten_a + tensile_r(p_b[l], inv_b[l]));
                }
                let pi = 2.0 * m * k_av * (-dvdr.min(0.0)) * inv_r2e_sum;
                let f = -prs - pi;
                let lam = k_lam * rg * inv_r2e_sum;
                ace[0][l] += gx * f + ux * lam;
                ace[1][l] += gy * f + uy * lam;
                ace[2][l] += gz * f + uz * lam;
                visc[l] = visc[l].max((cfg.h * dvdr * inv_r2e).abs());
                let xh = k_hyd * (g[0] * dx + g[1] * dy + g[2] * dz);
                let hyd = if TAYLOR {
                    cfg.rho0 * xh * (cfg.inv_gamma + xh * (c2 + xh * c3))
                } else {
                    super::delta::hydrostatic_drho(cfg.rho0, k_hyd, cfg.inv_gamma, g[0] * dx + g[1] * dy + g[2] * dz)
                };
                let drho = rho_a - rho_b[l] - hyd;
                ar[l] += m * dvg + dcoef * drho * rg * inv_r2e * inv_b[l];
                if SHIFT {
                    let vol_b = m * inv_b[l];
                    gc[0][l] += gx * vol_b;
                    gc[1][l] += gy * vol_b;
                    gc[2][l] += gz * vol_b;
                    divr[l] -= rg * vol_b;
                }
                if SYM {
                    // The same pair seen from b: r_ba = -r_ab, v_ba = -v_ab, grad_b W = -grad_a W.
                    let hyd_b = if TAYLOR {
                        -cfg.rho0 * xh * (cfg.inv_gamma - xh * (c2 - xh * c3))
                    } else {
                        super::delta::hydrostatic_drho(cfg.rho0, k_hyd, cfg.inv_gamma, -(g[0] * dx + g[1] * dy + g[2] * dz))
                    };
                    let drho_b = rho_b[l] - rho_a - hyd_b;
                    b_ace[0][l] = -(gx * f + ux * lam);
                    b_ace[1][l] = -(gy * f + uy * lam);
                    b_ace[2][l] = -(gz * f + uz * lam);
                    b_ar[l] = m * dvg + dcoef * drho_b * rg * inv_r2e * inv_a;
                    if SHIFT {
                        b_gc[0][l] = -gx * vol_a;
                        b_gc[1][l] = -gy * vol_a;
                        b_gc[2][l] = -gz * vol_a;
                        b_divr[l] = -rg * vol_a;
                    }
                }
            }
            if SPS {
                let va = m * inv_a;
                for l in 0..LANES {
                    let i = c + l;
                    let f_w = fac[l];
                    let (gx, gy, gz) = (x[0][l] * f_w, x[1][l] * f_w, if d3 { x[2][l] * f_w } else { 0.0 });
                    let (ux, uy, uz) = (v[0][l], v[1][l], if d3 { v[2][l] } else { 0.0 });
                    let vol_b = m * inv_b[l];
                    if d3 {
                        let tb = [self.tau[0][i], self.tau[1][i], self.tau[2][i], self.tau[3][i], self.tau[4][i], self.tau[5][i]];
                        strain[0][l] -= vol_b * ux * gx;
                        strain[1][l] -= vol_b * 0.5 * (ux * gy + uy * gx);
                        strain[2][l] -= vol_b * 0.5 * (ux * gz + uz * gx);
                        strain[3][l] -= vol_b * uy * gy;
                        strain[4][l] -= vol_b * 0.5 * (uy * gz + uz * gy);
                        strain[5][l] -= vol_b * uz * gz;
                        let s0 = va * (ta[0] * gx + ta[1] * gy + ta[2] * gz) + vol_b * (tb[0] * gx + tb[1] * gy + tb[2] * gz);
                        let s1 = va * (ta[1] * gx + ta[3] * gy + ta[4] * gz) + vol_b * (tb[1] * gx + tb[3] * gy + tb[4] * gz);
                        let s2 = va * (ta[2] * gx + ta[4] * gy + ta[5] * gz) + vol_b * (tb[2] * gx + tb[4] * gy + tb[5] * gz);
                        sps[0][l] += s0;
                        sps[1][l] += s1;
                        sps[2][l] += s2;
                        if SYM {
                            // Strain of b: the same products (both factors change sign), with V_a.
                            b_strain[0][l] = -va * ux * gx;
                            b_strain[1][l] = -va * 0.5 * (ux * gy + uy * gx);
                            b_strain[2][l] = -va * 0.5 * (ux * gz + uz * gx);
                            b_strain[3][l] = -va * uy * gy;
                            b_strain[4][l] = -va * 0.5 * (uy * gz + uz * gy);
                            b_strain[5][l] = -va * uz * gz;
                            b_ace[0][l] -= s0;
                            b_ace[1][l] -= s1;
                            b_ace[2][l] -= s2;
                        }
                    } else {
                        let tb = [self.tau[0][i], self.tau[1][i], self.tau[2][i]];
                        strain[0][l] -= vol_b * ux * gx;
                        strain[1][l] -= vol_b * 0.5 * (ux * gy + uy * gx);
                        strain[2][l] -= vol_b * uy * gy;
                        let s0 = va * (ta[0] * gx + ta[1] * gy) + vol_b * (tb[0] * gx + tb[1] * gy);
                        let s1 = va * (ta[1] * gx + ta[2] * gy) + vol_b * (tb[1] * gx + tb[2] * gy);
                        sps[0][l] += s0;
                        sps[1][l] += s1;
                        if SYM {
                            b_strain[0][l] = -va * ux * gx;
                            b_strain[1][l] = -va * 0.5 * (ux * gy + uy * gx);
                            b_strain[2][l] = -va * uy * gy;
                            b_ace[0][l] -= s0;
                            b_ace[1][l] -= s1;
                        }
                    }
                }
            }
            if SYM {
                let r = c..c + LANES;
                for (dst, src) in self.b_ace.iter_mut().zip(&b_ace) {
                    dst[r.clone()].copy_from_slice(src);
                }
                self.b_ar[r.clone()].copy_from_slice(&b_ar);
                if SHIFT {
                    for (dst, src) in self.b_gc.iter_mut().zip(&b_gc) {
                        dst[r.clone()].copy_from_slice(src);
                    }
                    self.b_divr[r.clone()].copy_from_slice(&b_divr);
                }
                if SPS {
                    for (dst, src) in self.b_strain.iter_mut().zip(&b_strain).take(<D::T as SymTensor>::N) {
                        dst[r.clone()].copy_from_slice(src);
                    }
                }
            }
        }
        let sum = |a: &[Real; LANES]| a.iter().fold(0.0, |s, x| s + x);
        let mut out = BlockSums {
            ace: [sum(&ace[0]), sum(&ace[1]), sum(&ace[2])],
            ar: sum(&ar),
            gradc: [sum(&gc[0]), sum(&gc[1]), sum(&gc[2])],
            divr: sum(&divr),
            visc: visc.iter().fold(0.0, |s: Real, x| s.max(*x)),
            ..Default::default()
        };
        if SPS {
            out.strain = strain.each_ref().map(sum);
            out.sps = sps.each_ref().map(sum);
        }
        out
    }
}
