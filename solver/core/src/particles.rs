//! Struct-of-arrays particle storage.
//!
//! Fluid and boundary particles live in two [`ParticleSet`]s. Both are reordered by cell every
//! step (see `neighbours`), so every array here is permuted together by [`ParticleSet::permute`].

use serde::{Deserialize, Serialize};

use crate::math::{Dim, Real, VectorOps};

/// What a particle is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum ParticleKind {
    /// Moves by the momentum equation.
    Fluid,
    /// Boundary particle of a body that never moves.
    Fixed,
    /// Boundary particle of a body whose motion the caller prescribes.
    Moving,
}

/// A set of particles in struct-of-arrays form.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(bound = "")]
pub struct ParticleSet<D: Dim> {
    /// Master positions in f64 (m): updated by the integrator and prescribed motion only.
    pub pos64: Vec<D::P>,
    /// f32 copy of the positions read by the interaction loops (m).
    pub pos: Vec<D::V>,
    /// Velocity (m/s).
    pub vel: Vec<D::V>,
    /// Density (kg/m^3).
    pub rho: Vec<Real>,
    /// Velocity at the previous step (Verlet) or at the start of the step (symplectic).
    pub vel_prev: Vec<D::V>,
    /// Density at the previous step (Verlet) or at the start of the step (symplectic).
    pub rho_prev: Vec<Real>,
    /// Original particle id (stable across reorders; used in output and error reports).
    pub id: Vec<u32>,
    /// Body index for boundary particles (index into `Simulation::bodies`); 0 for fluid.
    pub body: Vec<u16>,
    /// SPS stress divided by density, tau/rho (m^2/s^2); fluid only, zero otherwise.
    pub tau: Vec<D::T>,
    /// Boundary sets with sheet walls only (else empty): each particle's sheet weight, its
    /// boundary volume over the lattice's `dp^D` (Akinci et al. 2012), or 0 for a lattice wall
    /// particle. See `Simulation::add_sheet`.
    #[serde(default)]
    pub sheet: Vec<Real>,
}

impl<D: Dim> Default for ParticleSet<D> {
    fn default() -> Self {
        Self {
            pos64: Vec::new(),
            pos: Vec::new(),
            vel: Vec::new(),
            rho: Vec::new(),
            vel_prev: Vec::new(),
            rho_prev: Vec::new(),
            id: Vec::new(),
            body: Vec::new(),
            tau: Vec::new(),
            sheet: Vec::new(),
        }
    }
}

impl<D: Dim> ParticleSet<D> {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// True when there are no particles.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// Append one particle.
    pub fn push(&mut self, pos: D::P, vel: D::V, rho: Real, id: u32, body: u16) {
        self.pos64.push(pos);
        self.pos.push(D::narrow(pos));
        self.vel.push(vel);
        self.rho.push(rho);
        self.vel_prev.push(vel);
        self.rho_prev.push(rho);
        self.id.push(id);
        self.body.push(body);
        self.tau.push(D::T::default());
        if !self.sheet.is_empty() {
            self.sheet.push(0.0);
        }
    }

    /// Reorder every array so that new index `i` holds old index `order[i]`.
    /// `order` may be shorter than `len()`: the particles it omits are dropped.
    pub fn permute(&mut self, order: &[u32]) {
        fn apply<T: Copy>(v: &mut Vec<T>, order: &[u32]) {
            let out: Vec<T> = order.iter().map(|&i| v[i as usize]).collect();
            *v = out;
        }
        apply(&mut self.pos64, order);
        apply(&mut self.pos, order);
        apply(&mut self.vel, order);
        apply(&mut self.rho, order);
        apply(&mut self.vel_prev, order);
        apply(&mut self.rho_prev, order);
        apply(&mut self.id, order);
        apply(&mut self.body, order);
        apply(&mut self.tau, order);
        if !self.sheet.is_empty() {
            apply(&mut self.sheet, order);
        }
    }

    /// Whether particle `i` is a sheet wall's.
    #[inline(always)]
    pub fn is_sheet(&self, i: usize) -> bool {
        self.sheet.get(i).is_some_and(|&w| w > 0.0)
    }

    /// Refresh the f32 positions from the master positions.
    pub fn sync_positions(&mut self) {
        for (p, m) in self.pos.iter_mut().zip(&self.pos64) {
            *p = D::narrow(*m);
        }
    }

    /// Bytes of storage per particle (for the benchmark report).
    pub fn bytes_per_particle() -> usize {
        std::mem::size_of::<D::P>()
            + 3 * std::mem::size_of::<D::V>()
            + 2 * std::mem::size_of::<Real>()
            + std::mem::size_of::<u32>()
            + std::mem::size_of::<u16>()
            + std::mem::size_of::<D::T>()
    }

    /// Bounding box of the f32 positions (None if empty).
    pub fn bounds(&self) -> Option<([f32; 3], [f32; 3])> {
        let first = self.pos.first()?.to3();
        let mut lo = first;
        let mut hi = first;
        for p in &self.pos {
            let a = p.to3();
            for k in 0..D::D {
                lo[k] = lo[k].min(a[k]);
                hi[k] = hi[k].max(a[k]);
            }
        }
        Some((lo, hi))
    }
}
