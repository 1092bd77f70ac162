//! Particle shifting (Lind et al. 2012, with the free-surface ramp): the shift of each fluid
//! particle over a step and, optionally, the density change it carries.

use super::*;

impl<D: Dim> Simulation<D> {
    /// Shifting displacement of fluid particle `i` for a step `dt` (m), Lind et al. (2012):
    /// `dr = -A h |u| dt grad C`, scaled by the free-surface factor (Mokos 2014): zero where
    /// div r < A_FST, a linear ramp (div r - A_FST)/(A_FSM - A_FST) up to the bulk value A_FSM.
    pub(super) fn shift_of(&self, i: usize, dt: f64, a_coef: Real, afst: Real, afsm: Real) -> D::V {
        let o = &self.fluid_out[i];
        let fsc = if o.divr < afst {
            0.0
        } else if o.divr < afsm {
            (o.divr - afst) / (afsm - afst)
        } else {
            1.0
        };
        let speed = self.fluid.vel[i].length_squared().sqrt();
        o.gradc * (-a_coef * self.consts.h * speed * dt as Real * fsc)
    }

    /// Shifting displacements of all fluid particles for a step `dt` (empty without shifting).
    pub(super) fn shifts(&self, dt: f64) -> Vec<D::V> {
        match self.shifting_constants() {
            Some((a, fst, fsm)) => (0..self.fluid.len()).into_par_iter().map(|i| self.shift_of(i, dt, a, fst, fsm)).collect(),
            None => Vec::new(),
        }
    }

    /// The density changes the shifts make when they enter continuity (see
    /// `Shifting::continuity`): one per fluid particle and one per active boundary particle;
    /// both empty when off or without shifts.
    pub(super) fn shift_densities(&self, shifts: &[D::V]) -> (Vec<Real>, Vec<Real>) {
        if !self.setup.physics.shifting.continuity || shifts.is_empty() {
            return (Vec::new(), Vec::new());
        }
        let mut df = vec![0.0; self.fluid.len()];
        let mut db = vec![0.0; self.grid.bound_active.min(self.bound_out.len())];
        let body_zone = self.gradient_zone_bodies();
        let views = views!(self, &[], &body_zone);
        let (m, h, zg) = (self.consts.mass, self.consts.h, body_zone.iter().any(|z| *z));
        match self.setup.numerics.kernel {
            KernelKind::CubicSpline => {
                interaction::shift_continuity::<D, _>(&CubicSpline::new(h, D::D), m, views, zg, shifts, &mut df, &mut db)
            }
            KernelKind::WendlandC2 => {
                interaction::shift_continuity::<D, _>(&WendlandC2::new(h, D::D), m, views, zg, shifts, &mut df, &mut db)
            }
        }
        (df, db)
    }

    pub(super) fn shifting_constants(&self) -> Option<(Real, Real, Real)> {
        let s = &self.setup.physics.shifting;
        if s.mode == ShiftingMode::None {
            return None;
        }
        let (dfst, dfsm) = if D::D == 3 { (2.75, 3.0) } else { (1.5, 2.0) };
        Some((
            s.coefficient as Real,
            s.free_surface_threshold.unwrap_or(dfst) as Real,
            s.free_surface_bulk.unwrap_or(dfsm) as Real,
        ))
    }
}
