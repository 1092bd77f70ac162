//! Sheet walls: walls one particle thick, wetted on both sides, placed on a design surface
//! instead of on the lattice (a blade of its design thickness at any spacing).
//!
//! A sheet particle `b` carries the boundary volume of Akinci et al. (2012, ACM TOG 31:62,
//! eq. 4), `psi_b = 1 / sum_k W_bk` over its own body's particles, which makes one layer stand
//! for a wall as deep as the kernel; the loops weigh its pairs by `psi_b / dp^D`, the *sheet
//! weight*, against a lattice particle's `dp^D`. It has no density or pressure of its own:
//! each fluid neighbour `a` sees it at its own density and at the pressure extrapolated to it
//! along the wall's effective gravity, `p_b = p_a + rho_a (g - a_w) . (x_b - x_a)` (the
//! mirrored pressure of Akinci et al. 2012 with the hydrostatic term of Adami, Hu & Adams
//! 2012, eq. 27; `a_w` the wall's centripetal acceleration about its body's axis, the angular
//! acceleration of a spin-up left out). So the fluid on one side never feels the other side's
//! pressure: a dynamic boundary particle takes its density from all the fluid about it, which
//! mixes the two sides of a thin wall. The boundary loop evaluates the same pair with the roles
//! swapped, so the loads on the body are equal and opposite to what it does to the fluid.
//! With `no_slip` the viscous pair uses the mirrored velocity `2 v_w - v_a` (the fluid's own
//! side again), otherwise the wall's velocity.

use super::*;

impl<D: Dim> Simulation<D> {
    /// Add sheet particles of `body` at `positions` (m), after the body's other particles:
    /// each one is weighed (see the module notes) over every particle the body has at this
    /// call, these included. Refused under DFSPH, whose walls are lattices a support deep.
    pub fn add_sheet(&mut self, body: BodyId, positions: &[[f64; 3]]) -> Result<()> {
        if self.is_incompressible() {
            return Err(SolverError::InvalidArgument("sheet walls are not available under DFSPH: its walls are lattices a kernel support deep".into()));
        }
        let first = self.bound.len();
        self.add_boundary(body, positions)?;
        if self.bound.sheet.is_empty() {
            self.bound.sheet = vec![0.0; self.bound.len()];
        }
        let weights = self.sheet_weights(body, first);
        self.bound.sheet[first..].copy_from_slice(&weights);
        Ok(())
    }

    /// The sheet weights of boundary particles `first..` (all of `body`): `1 / (dp^D sum_k W)`
    /// over the body's particles within the support.
    fn sheet_weights(&self, body: BodyId, first: usize) -> Vec<Real> {
        let c = &self.consts;
        let support = c.support as f64;
        let cell = |a: [f64; 3]| [(a[0] / support).floor() as i64, (a[1] / support).floor() as i64, (a[2] / support).floor() as i64];
        let mut buckets: HashMap<[i64; 3], Vec<usize>> = HashMap::new();
        for i in (0..self.bound.len()).filter(|&i| self.bound.body[i] as usize == body) {
            buckets.entry(cell(self.bound.pos64[i].to3())).or_default().push(i);
        }
        let w = |r: Real| match self.setup.numerics.kernel {
            KernelKind::CubicSpline => CubicSpline::new(c.h, D::D).w(r),
            KernelKind::WendlandC2 => WendlandC2::new(c.h, D::D).w(r),
        };
        let cell_volume = (c.dp as f64).powi(D::D as i32);
        let reach: i64 = 1;
        (first..self.bound.len())
            .map(|b| {
                let p = self.bound.pos64[b].to3();
                let q = cell(p);
                let mut sum = 0.0f64;
                for dz in if D::D == 3 { -reach..=reach } else { 0..=0 } {
                    for dy in -reach..=reach {
                        for dx in -reach..=reach {
                            for &k in buckets.get(&[q[0] + dx, q[1] + dy, q[2] + dz]).map_or(&[][..], |v| v.as_slice()) {
                                let o = self.bound.pos64[k].to3();
                                let r = ((p[0] - o[0]).powi(2) + (p[1] - o[1]).powi(2) + (p[2] - o[2]).powi(2)).sqrt();
                                if r < support {
                                    sum += w(r as Real) as f64;
                                }
                            }
                        }
                    }
                }
                (1.0 / (cell_volume * sum)) as Real
            })
            .collect()
    }

    /// The effective gravity `g - a_w` at each active boundary particle for the sheets'
    /// extrapolated pressure (left empty without sheets): `a_w` the centripetal acceleration
    /// of a turning body's particle, `-omega^2` times its distance vector from the axis.
    pub(super) fn set_sheet_gravity(&mut self) {
        if self.bound.sheet.is_empty() {
            self.sheet_g.clear();
            return;
        }
        let g = self.setup.physics.gravity;
        let na = self.grid.bound_active;
        self.sheet_g.resize(na, D::V::ZERO);
        for i in 0..na {
            let body = &self.bodies[self.bound.body[i] as usize];
            let mut e = g;
            if body.kind == BodyMotionKind::Moving && !body.open_boundary && self.bound.sheet[i] > 0.0 {
                let p = self.bound.pos64[i].to3();
                let r = [p[0] - body.center[0], p[1] - body.center[1], p[2] - body.center[2]];
                let k = body.axis;
                let along = r[0] * k[0] + r[1] * k[1] + r[2] * k[2];
                let w2 = body.omega * body.omega;
                for j in 0..3 {
                    e[j] += w2 * (r[j] - along * k[j]);
                }
            }
            self.sheet_g[i] = D::narrow(D::P::from3(e));
        }
    }

    /// After a checkpoint replaced the boundary set: its sheet weights from `fresh` (the
    /// scene's own build), matched by particle id.
    pub(crate) fn restore_sheets(&mut self, fresh: &ParticleSet<D>) {
        if fresh.sheet.is_empty() {
            self.bound.sheet.clear();
            return;
        }
        let by_id: HashMap<u32, Real> = fresh.id.iter().zip(&fresh.sheet).map(|(&i, &w)| (i, w)).collect();
        self.bound.sheet = self.bound.id.iter().map(|i| by_id.get(i).copied().unwrap_or(0.0)).collect();
    }
}
