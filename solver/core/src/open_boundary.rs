//! Open boundaries: inlet and outlet buffer zones (after Tafuni et al. 2018, simplified), with
//! the pressure of a pressure outlet imposed as in Zhang et al. (2025).
//!
//! A zone is a layer of *buffer particles* `layers * dp` deep behind a surface whose normal
//! points into the fluid domain: a plane (a pipe end) or, in 2D, a ring (the eye of a 2D
//! impeller, fluid outside the ring). Buffer particles live in the boundary set as a body of
//! their own; their velocity and density are set by the zone every step instead of by the
//! boundary density equation:
//!
//! - **velocity**: along the surface normal, either fixed by the scene, *extrapolated* (the
//!   volume-weighted mean normal velocity of the fluid in the slab of one kernel support in
//!   front of the surface: a plug-flow assumption, so put zones where the flow is pipe-like),
//!   an outlet's *throughput* (the volume flux of the fluid it absorbs, filtered: what a
//!   throttled outlet should use, see [`ZoneVelocity::Throughput`]) or *matched* to an
//!   outlet's flux. Backflow is not modelled: the speed is clamped at zero
//!   in the reverse direction, so a closed valve stops the flow instead of reversing it.
//! - **pressure** (`pressure` set), with the default *gradient* coupling
//!   ([`PressureCoupling`]):
//!   - an outlet's buffer takes no part in the interaction: the fluid ends at the surface, and
//!     each fluid particle with the buffer in its support gets the zone pressure as the
//!     pressure beyond the surface, `+ (2 p_zone / rho_i) sum_j V_j grad W_ij` (Zhang et al.'s
//!     dynamical pressure condition). The zone pressure is `p + zeta rho0 u |u| / 2` with `u`
//!     the outflow speed and `zeta` a throttle loss coefficient: a valve downstream of the
//!     flange.
//!   - an inlet's buffer interacts like fluid at the density of the fluid in front of it, and
//!     its speed is the base speed plus the acoustic velocity of the pressure deficit in front
//!     of it, `(p_zone - p_front) / (rho0 c0)`, plus the integral of that: it fills the domain
//!     until the fluid there is at the zone pressure.
//!
//!   So a pressure inlet and a throttled outlet let the flow rate follow from the pump's head
//!   curve and the system curve, as on a test rig. Without `pressure`, the buffer density is
//!   the fluid's in front (a velocity inlet or outlet: no pressure jump at its interface).
//!
//! Inlet buffer particles that cross the surface become fluid particles (new ids) and the
//! buffer particle is put back by the zone depth; fluid particles that cross an outlet surface
//! become buffer particles and are deleted once they are a zone depth behind it. Created and
//! deleted particles are counted per zone (they are not "lost").
//!
//! Measured (`solver/validation/tests/physics/open_boundaries.rs`): a 10 kPa difference between a pressure
//! inlet and a throttled outlet drives the frictionless column flow to within 2 % of the
//! analytic steady speed on a 20 kPa and on a 60 kPa background with the outlet's throughput
//! speed (within 3 % with the extrapolated one). The older density coupling (the zone
//! pressure carried only by the buffer's density) makes the buffer a dynamic wall that the
//! fluid stands off: the interface held half the drive on the 60 kPa background, and 0.4-0.8
//! bar in the 3D pump (VALIDATION.md section 6).

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::bodies::BodyMotionKind;
use crate::error::Result;
use crate::equations::interaction::FluidOut;
use crate::math::{det_fold, dot3, Dim, Real, VectorOps};
use crate::simulation::{BodyId, Simulation};

/// The surface of a zone. Its normal points into the fluid domain.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "snake_case", deny_unknown_fields)]
pub enum ZoneSurface {
    /// A plane through `point` with unit `normal` (into the domain), limited laterally to
    /// `half_width` (m) from `point`: a disc of that radius in 3D, a segment in 2D.
    Plane {
        /// A point of the plane, the centre of the section (m).
        point: [f64; 3],
        /// Normal into the fluid domain.
        normal: [f64; 3],
        /// Lateral half-size (m).
        half_width: f64,
    },
    /// 2D only: a circle of `radius` (m) about `center`; fluid outside, normal radially out.
    Ring {
        /// Centre (m).
        center: [f64; 3],
        /// Radius (m).
        radius: f64,
    },
}

fn unit(a: [f64; 3]) -> [f64; 3] {
    let n = dot3(a, a).sqrt();
    if n > 0.0 {
        [a[0] / n, a[1] / n, a[2] / n]
    } else {
        [0.0, 0.0, 0.0]
    }
}

/// Offset of `p` from a plane through `point` with `normal`: (signed normal distance,
/// squared in-plane distance).
fn plane_offset(point: [f64; 3], normal: [f64; 3], p: [f64; 3]) -> (f64, f64) {
    let n = unit(normal);
    let d = [p[0] - point[0], p[1] - point[1], p[2] - point[2]];
    let dn = dot3(d, n);
    let lat = [d[0] - dn * n[0], d[1] - dn * n[1], d[2] - dn * n[2]];
    (dn, dot3(lat, lat))
}

impl ZoneSurface {
    /// Unit normal (into the domain) at `p`.
    pub fn normal_at(&self, p: [f64; 3]) -> [f64; 3] {
        match self {
            ZoneSurface::Plane { normal, .. } => unit(*normal),
            ZoneSurface::Ring { center, .. } => unit([p[0] - center[0], p[1] - center[1], 0.0]),
        }
    }

    /// Signed distance of `p` from the surface (m), positive on the domain side, and whether
    /// `p` lies within the zone's lateral extent.
    pub fn locate(&self, p: [f64; 3]) -> (f64, bool) {
        match self {
            ZoneSurface::Plane { point, normal, half_width } => {
                let (dn, lat2) = plane_offset(*point, *normal, p);
                (dn, lat2 <= half_width * half_width)
            }
            ZoneSurface::Ring { center, radius } => {
                let r = ((p[0] - center[0]).powi(2) + (p[1] - center[1]).powi(2)).sqrt();
                (r - radius, true)
            }
        }
    }

    /// Is `p` within `reach` (m) of the buffer, a layer `depth` (m) deep behind the surface
    /// (laterally as well: walls lie just outside a plane's `half_width`)?
    pub fn near_buffer(&self, p: [f64; 3], depth: f64, reach: f64) -> bool {
        match self {
            ZoneSurface::Plane { point, normal, half_width } => {
                let (dn, lat2) = plane_offset(*point, *normal, p);
                dn >= -depth - reach && dn <= reach && lat2.sqrt() <= half_width + reach
            }
            ZoneSurface::Ring { .. } => {
                let (d, _) = self.locate(p);
                d >= -depth - reach && d <= reach
            }
        }
    }

    /// Is `p` behind the surface (outside the domain) and within `margin` (m) of the buffer,
    /// a layer `depth` (m) deep, behind it or laterally beyond a plane's `half_width`? Fluid
    /// there is cut off from the flow: pressed into the wall beside the buffer, or slipped
    /// past it.
    pub fn behind(&self, p: [f64; 3], depth: f64, margin: f64) -> bool {
        match self {
            ZoneSurface::Plane { point, normal, half_width } => {
                let (dn, lat2) = plane_offset(*point, *normal, p);
                dn < 0.0 && dn >= -depth - margin && lat2.sqrt() <= half_width + margin
            }
            ZoneSurface::Ring { .. } => {
                let (d, _) = self.locate(p);
                d < 0.0 && d >= -depth - margin
            }
        }
    }

    /// `p` moved by `s` (m) along the normal field (negative: away from the domain).
    pub fn displace(&self, p: [f64; 3], s: f64) -> [f64; 3] {
        let n = self.normal_at(p);
        [p[0] + s * n[0], p[1] + s * n[1], p[2] + s * n[2]]
    }

    /// Speed of the buffer at `p` relative to the speed at the surface: 1 for a plane,
    /// `R / r` for a ring (the radial source flow `u ~ 1/r`, which also makes the particles
    /// crossing the ring carry exactly the flux `u(R) 2 pi R`).
    pub fn speed_factor(&self, p: [f64; 3]) -> f64 {
        match self {
            ZoneSurface::Plane { .. } => 1.0,
            ZoneSurface::Ring { center, radius } => {
                let r = ((p[0] - center[0]).powi(2) + (p[1] - center[1]).powi(2)).sqrt();
                radius / r.max(1e-3 * radius)
            }
        }
    }

    /// Geometric area of the surface (m^2; m in 2D).
    pub fn area(&self, dim: usize) -> f64 {
        match self {
            ZoneSurface::Plane { half_width, .. } => {
                if dim == 2 {
                    2.0 * half_width
                } else {
                    std::f64::consts::PI * half_width * half_width
                }
            }
            ZoneSurface::Ring { radius, .. } => 2.0 * std::f64::consts::PI * radius,
        }
    }
}

/// Inlet or outlet.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ZoneKind {
    /// Fluid enters the domain through the surface.
    Inlet,
    /// Fluid leaves the domain through the surface.
    Outlet,
}

/// How the zone's normal velocity is set.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "mode", rename_all = "snake_case", deny_unknown_fields)]
pub enum ZoneVelocity {
    /// Mean normal velocity of the fluid in front of the surface.
    Extrapolated,
    /// A fixed speed (m/s) in the flow direction (into the domain for an inlet, out for an
    /// outlet).
    Fixed {
        /// Speed (m/s), >= 0.
        speed: f64,
    },
    /// Inlets: deliver what another zone (an outlet) takes out, as in a closed test loop: the
    /// speed is that zone's flux over this zone's area, plus a correction that returns any
    /// difference in the particle counts transferred by the two zones over `relaxation`
    /// (default 0.02 s), so the fluid mass in the domain is conserved without drift.
    Matched {
        /// Name of the zone whose flux this inlet returns.
        zone: String,
    },
    /// Outlets: the volume flux of the fluid the outlet absorbs (the volumes `m / rho` of
    /// the particles that crossed its surface, per area and time), filtered over
    /// `relaxation` (default 0.02 s). The buffer then moves as fast as the fluid joins it and
    /// stays at the lattice's fill, and a valve's loss follows the flux that passes it.
    /// `extrapolated` measures the speed on the fluid within a kernel support of the
    /// surface, which speeds up into a buffer that runs ahead of it: in the 3D pump that
    /// feedback ran the valve's speed 19 % above the pipe's (VALIDATION.md section 6).
    Throughput,
}

/// How a pressure zone imposes its pressure on the fluid.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PressureCoupling {
    /// Outlets: the zone pressure enters the pressure gradient of the fluid next to the
    /// surface as the pressure beyond it (after Zhang et al. 2025, "dynamical pressure
    /// boundary condition"): a fluid particle with the buffer in its support gets
    /// `a_p = -(1/rho_i) sum_j V_j (p_i + p_j - 2 p_zone) grad W_ij` over its fluid and wall
    /// neighbours, the buffer taking no part in the interaction. A uniform pressure equal to
    /// the zone's then exerts no force whatever the truncation of the kernel, and a higher one
    /// pushes the fluid out. Inlets: the buffer interacts like fluid at the density of the fluid
    /// in front, and its speed adds the acoustic velocity of the pressure deficit in front,
    /// `(p_zone - p_front) / (rho0 c0)`, and its integral over `integral_time`, so the
    /// inlet fills the domain until the fluid there is at the zone pressure.
    #[default]
    Gradient,
    /// The buffer carries the density of the zone pressure, and the pressure reaches the fluid
    /// only through the pressure term across the interface. Kept to show where it fails: the
    /// buffer behaves like a dynamic wall, the fluid stands off it by a gap, and the interface
    /// holds a pressure jump that grows with the absolute pressure level (measured in
    /// `solver/validation/tests/physics/open_boundaries.rs`).
    Density,
}

fn extrapolated() -> ZoneVelocity {
    ZoneVelocity::Extrapolated
}

fn four() -> usize {
    4
}

/// `[[open_boundaries]]`: one inlet or outlet zone.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OpenBoundarySpec {
    /// Unique name; also the name of the zone's buffer body.
    pub name: String,
    /// `inlet` or `outlet`.
    pub kind: ZoneKind,
    /// The surface, e.g. `{ shape = "plane", point = [..], normal = [..], half_width = 0.06 }`.
    pub surface: ZoneSurface,
    /// Buffer depth in particle spacings (must cover the kernel support); default 4.
    #[serde(default = "four")]
    pub layers: usize,
    /// Static pressure of the zone (Pa, same reference as the equation of state). Omitted:
    /// the density is extrapolated (the mean density of the fluid in front of the surface),
    /// which is what a velocity inlet needs so that no pressure jump forms at its interface.
    #[serde(default)]
    pub pressure: Option<f64>,
    /// Normal velocity: `{ mode = "extrapolated" }` (default) or `{ mode = "fixed", speed = 2.0 }`.
    #[serde(default = "extrapolated")]
    pub velocity: ZoneVelocity,
    /// Outlets: throttle loss coefficient zeta (-): the zone pressure rises by
    /// `zeta rho0 u^2 / 2` with the outflow speed u. 0 = no valve.
    #[serde(default)]
    pub throttle_zeta: f64,
    /// Time constant (s) of a first-order filter on the zone speed; 0 = none (with the
    /// `throughput` velocity, whose raw speed comes in whole particles, 0 means 0.02 s).
    #[serde(default)]
    pub relaxation: f64,
    /// Pressure zones: how the pressure reaches the fluid, `gradient` (default) or `density`
    /// (see [`PressureCoupling`]).
    #[serde(default)]
    pub coupling: PressureCoupling,
    /// Pressure inlets (gradient coupling): time constant (s) of the integral part of the
    /// speed controller; default [`INLET_INTEGRAL_S`]. With the proportional part, the fluid
    /// mass of a closed loop of volume `V` fed through area `A` follows
    /// `s^2 + a s + a / T_I = 0`, `a = c0 A / V`: the slow root is about `1 / T_I`, and the
    /// damping ratio `sqrt(a T_I) / 2` stays at or above 1 for `T_I >= 4 V / (c0 A)`. A
    /// start-up ramp winds the integral up (the fluid in front falls below the zone pressure
    /// while the flow accelerates), and the excess it leaves decays with `T_I`.
    #[serde(default = "default_integral_time")]
    pub integral_time: f64,
}

fn default_integral_time() -> f64 {
    INLET_INTEGRAL_S
}

impl OpenBoundarySpec {
    /// A pressure zone with the gradient coupling.
    pub fn gradient_coupled(&self) -> bool {
        self.pressure.is_some() && self.coupling == PressureCoupling::Gradient
    }

    /// A pressure outlet with the gradient coupling: its buffer leaves the interaction.
    pub fn gradient_outlet(&self) -> bool {
        self.kind == ZoneKind::Outlet && self.gradient_coupled()
    }
}

/// Run-time state of a zone (checkpointed).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct OpenBoundaryState {
    /// The zone's buffer body.
    pub body: BodyId,
    /// Current speed in the flow direction (m/s, >= 0).
    pub speed: f64,
    /// Current zone pressure (Pa).
    pub pressure: f64,
    /// Volume flux in the flow direction, `speed * area` (m^3/s; m^2/s in 2D).
    pub flux: f64,
    /// Fluid particles created (inlet) or absorbed (outlet) so far.
    pub transferred: u64,
    /// Fluid particles that flowed back into an inlet's buffer (a ring inlet: past it, into the
    /// disc inside) and were deleted.
    #[serde(default)]
    pub backflow: u64,
    /// Pressure inlets: the integral part of the speed (m/s).
    #[serde(default)]
    pub bias: f64,
    /// Fluid pressure in the slab of one kernel support in front of the surface (Pa), from
    /// the slab's mean density.
    #[serde(default)]
    pub front_pressure: f64,
    /// Outlets: the speed of the fluid absorbed in the last step, the volume of the particles
    /// that crossed the surface over area and step (m/s; unfiltered).
    #[serde(default)]
    pub absorbed_speed: f64,
}

/// Default time constant (s) of the integral part of a pressure inlet's speed
/// ([`OpenBoundarySpec::integral_time`]).
pub const INLET_INTEGRAL_S: f64 = 0.05;

impl<D: Dim> Simulation<D> {
    /// The open-boundary zones' specifications and states.
    pub fn open_boundaries(&self) -> impl Iterator<Item = (&OpenBoundarySpec, &OpenBoundaryState)> {
        self.setup().open_boundaries.iter().zip(self.open.iter())
    }

    /// Create the buffer body of zone `index` (of `Setup::open_boundaries`) with buffer
    /// particles at `positions` (m): the lattice nodes within the zone depth behind its surface.
    pub fn add_open_boundary(&mut self, index: usize, positions: &[[f64; 3]]) -> Result<()> {
        let spec = self.setup().open_boundaries[index].clone();
        let center = match spec.surface {
            ZoneSurface::Plane { point, .. } => point,
            ZoneSurface::Ring { center, .. } => center,
        };
        let body = self.add_body(&spec.name, BodyMotionKind::Fixed, center, [0.0, 0.0, 1.0])?;
        self.bodies[body].open_boundary = true;
        self.add_boundary(body, positions)?;
        let rho = self.constants().density_for_pressure(spec.pressure.unwrap_or(self.constants().p_background as f64)) as Real;
        for (i, b) in self.bound.body.iter().enumerate() {
            if *b as usize == body {
                self.bound.rho[i] = rho;
                self.bound.rho_prev[i] = rho;
            }
        }
        while self.open.len() <= index {
            self.open.push(OpenBoundaryState::default());
        }
        self.open[index] = OpenBoundaryState {
            body,
            speed: 0.0,
            pressure: spec.pressure.unwrap_or(0.0),
            flux: 0.0,
            transferred: 0,
            backflow: 0,
            bias: 0.0,
            front_pressure: 0.0,
            absorbed_speed: 0.0,
        };
        Ok(())
    }

    /// Per body: whether it is the buffer of a pressure zone with gradient coupling.
    pub(crate) fn gradient_zone_bodies(&self) -> Vec<bool> {
        let mut zone = vec![false; self.bodies.len()];
        for (spec, st) in self.open_boundaries() {
            if spec.gradient_outlet() {
                if let Some(z) = zone.get_mut(st.body) {
                    *z = true;
                }
            }
        }
        zone
    }

    /// Gradient coupling: add `(2 p_zone / rho_i) sum_j V_j grad W_ij` (fluid and wall
    /// neighbours) to the acceleration of each fluid particle with a buffer particle of a
    /// pressure zone within its support, the zone pressure standing in for the pressure beyond
    /// the surface (see [`PressureCoupling::Gradient`]). Called after the loops.
    pub(crate) fn apply_zone_pressures(&mut self) {
        let mut pressure: Vec<Option<Real>> = vec![None; self.bodies.len()];
        for (spec, st) in self.open_boundaries() {
            if spec.gradient_outlet() {
                pressure[st.body] = Some(st.pressure as Real);
            }
        }
        let rho = &self.fluid.rho;
        self.fluid_out.par_iter_mut().zip(rho.par_iter()).for_each(|(o, r)| {
            if let Some(pz) = o.zone_body.and_then(|b| pressure.get(b as usize).copied().flatten()) {
                o.ace += (o.gradc + o.zone_s) * (2.0 * pz / r);
            }
        });
    }

    /// Advance every zone by `dt`: measure, move buffers, create and absorb particles, and set
    /// buffer velocity and density. Called at the end of each step.
    pub(crate) fn update_open_boundaries(&mut self, dt: f64) {
        // Outlets first, so that matched inlets return this step's outflow.
        let specs = &self.setup().open_boundaries;
        let mut order: Vec<usize> = (0..self.open.len()).filter(|&z| specs[z].kind == ZoneKind::Outlet).collect();
        order.extend((0..self.open.len()).filter(|&z| specs[z].kind == ZoneKind::Inlet));
        for z in order {
            self.update_zone(z, dt);
        }
    }

    fn update_zone(&mut self, z: usize, dt: f64) {
        let spec = self.setup().open_boundaries[z].clone();
        let body = self.open[z].body as u16;
        let c = *self.constants();
        let depth = spec.layers as f64 * c.dp as f64;
        let slab = c.support as f64;
        let sign = match spec.kind {
            ZoneKind::Inlet => 1.0,
            ZoneKind::Outlet => -1.0,
        };
        // Measure the fluid in front of the surface.
        let surf = &spec.surface;
        let f = &self.fluid;
        // Fixed-chunk reduction: the sums are bit-identical whatever the thread count.
        let (vol, vn, count) = det_fold(
            f.len(),
            (0.0f64, 0.0f64, 0usize),
            |mut acc, i| {
                let p = f.pos64[i].to3();
                let (d, lat) = surf.locate(p);
                if lat && d >= 0.0 && d < slab {
                    let v = f.vel[i].to3();
                    let n = surf.normal_at(p);
                    let w = (c.mass / f.rho[i]) as f64;
                    acc.0 += w;
                    acc.1 += w * (v[0] as f64 * n[0] + v[1] as f64 * n[1] + v[2] as f64 * n[2]);
                    acc.2 += 1;
                }
                acc
            },
            |a, b| (a.0 + b.0, a.1 + b.1, a.2 + b.2),
        );
        let gradient = spec.gradient_coupled();
        let matched = match &spec.velocity {
            ZoneVelocity::Matched { zone } => {
                let other = self.setup().open_boundaries.iter().position(|o| &o.name == zone);
                other.map(|o| (self.open[o].flux, self.open[o].transferred))
            }
            _ => None,
        };
        let area = surf.area(D::D);
        let tau = if spec.relaxation > 0.0 { spec.relaxation } else { 0.02 };
        let cell = (c.dp as f64).powi(D::D as i32);
        // The fluid's density and pressure in front of the surface.
        let rho_front = if vol > 0.0 { count as f64 * c.mass as f64 / vol } else { c.rho0 as f64 };
        let p_front = c.pressure(rho_front as Real) as f64;
        let st = &mut self.open[z];
        let base = match spec.velocity {
            ZoneVelocity::Fixed { speed } => speed,
            ZoneVelocity::Matched { .. } => {
                let (flux, out_count) = matched.unwrap_or((0.0, st.transferred));
                // A pressure inlet (gradient coupling) lets its pressure set the fluid mass;
                // only without one does the inlet return the count difference to conserve it.
                let deficit = if gradient { 0.0 } else { out_count as f64 - st.transferred as f64 };
                (flux / area + deficit * cell / (area * tau)).max(0.0)
            }
            ZoneVelocity::Extrapolated => {
                if vol > 0.0 {
                    (sign * vn / vol).max(0.0)
                } else {
                    st.speed
                }
            }
            ZoneVelocity::Throughput => st.absorbed_speed,
        };
        // A pressure inlet (gradient coupling) adds the acoustic velocity of the pressure
        // deficit in front of it, `(p_zone - p_front) / (rho0 c0)`, to its base speed, plus
        // the integral of that over `integral_time`: it fills the domain faster while the
        // fluid there is below the zone pressure, slower while above, and without a steady
        // offset (the proportional part alone left the fluid 9 % of the drive below it).
        let target = match spec.pressure {
            Some(p) if gradient && spec.kind == ZoneKind::Inlet => {
                let mismatch = (p - p_front) / (c.rho0 as f64 * c.c0 as f64);
                let t = base + mismatch + st.bias;
                if t > 0.0 {
                    st.bias += mismatch * dt / spec.integral_time;
                }
                t.max(0.0)
            }
            _ => base,
        };
        // The filter's time constant, if the speed is filtered. The absorbed flux comes in whole
        // particles: always filtered (`tau` is `relaxation`, or its default).
        let filter = match spec.velocity {
            ZoneVelocity::Throughput => Some(tau),
            ZoneVelocity::Extrapolated if spec.relaxation > 0.0 => Some(spec.relaxation),
            _ if spec.relaxation > 0.0 && gradient => Some(spec.relaxation),
            _ => None,
        };
        let speed = filter.map_or(target, |t| st.speed + (target - st.speed) * (dt / t).min(1.0));
        let valve = if spec.kind == ZoneKind::Outlet { 0.5 * spec.throttle_zeta * c.rho0 as f64 * speed * speed } else { 0.0 };
        let zone_pressure = spec.pressure.map(|p| p + valve);
        st.speed = speed;
        st.front_pressure = p_front;
        st.pressure = zone_pressure.unwrap_or(p_front);
        // Only the density coupling gives the buffer the zone pressure's density; otherwise it
        // carries the fluid's own.
        let rho = match zone_pressure {
            Some(pz) if !gradient => c.density_for_pressure(pz),
            _ => rho_front,
        } as Real;
        st.flux = speed * area;
        let un = sign * speed;
        // Buffer velocity at p: along the normal field, scaled for rings (see speed_factor).
        let buffer_vel = |p: [f64; 3]| {
            let n = surf.normal_at(p);
            let u = un * surf.speed_factor(p);
            D::narrow(D::P::from3([u * n[0], u * n[1], u * n[2]]))
        };

        // Fixed-wall particles within a kernel support of the buffer carry the fluid's front
        // density (every zone but the density-coupled ones, whose results rest on the old
        // behaviour: the 2D pump). Without it their continuity sum sees the fluid on one side
        // only (the buffer is not their neighbour), moving towards an outlet's walls or away
        // from an inlet's, so they compress or expand without bound: in a walled 2D channel the
        // wall beside the outlet surface reached 500 kPa on a 60 kPa level and throttled the
        // column flow to 77 % of the analytic speed (test `walls_beside_the_zones_...`).
        let wall_near: Vec<bool> = if spec.coupling == PressureCoupling::Gradient {
            self.bodies.iter().map(|b| !b.open_boundary && b.kind == BodyMotionKind::Fixed).collect()
        } else {
            Vec::new()
        };
        // Move the buffer particles along the normal field, then create or delete.
        let mut new_fluid: Vec<(D::P, D::V)> = Vec::new();
        let mut keep_bound: Vec<u32> = Vec::with_capacity(self.bound.len());
        let b = &mut self.bound;
        for i in 0..b.len() {
            if b.body[i] != body {
                if wall_near.get(b.body[i] as usize).copied().unwrap_or(false) && surf.near_buffer(b.pos64[i].to3(), depth, slab) {
                    b.rho[i] = rho_front as Real;
                    b.rho_prev[i] = rho_front as Real;
                }
                keep_bound.push(i as u32);
                continue;
            }
            let p0 = b.pos64[i].to3();
            let mut p = surf.displace(p0, un * surf.speed_factor(p0) * dt);
            let mut v = buffer_vel(p);
            let (d, _) = surf.locate(p);
            match spec.kind {
                ZoneKind::Inlet if d >= 0.0 => {
                    new_fluid.push((D::P::from3(p), v));
                    p = surf.displace(p, -depth);
                    v = buffer_vel(p);
                }
                ZoneKind::Outlet if d < -depth => continue,
                _ => {}
            }
            b.pos64[i] = D::P::from3(p);
            b.vel[i] = v;
            b.vel_prev[i] = v;
            b.rho[i] = rho;
            b.rho_prev[i] = rho;
            keep_bound.push(i as u32);
        }
        let removed_buffer = b.len() - keep_bound.len();
        if removed_buffer > 0 {
            self.retain_bound(&keep_bound);
        }
        // Outlet: fluid that crossed the surface joins the buffer.
        let mut absorbed = 0usize;
        let mut absorbed_volume = 0.0f64;
        let mut backflow = 0usize;
        // Planar inlets delete fluid that flows back into the buffer or is pressed into the
        // wall beside it (it would sit behind the buffer, unconnected). A ring inlet keeps the
        // fluid in its buffer: in a 2D eye the swirl carries fluid across the ring both ways,
        // and deleting it starves the eye (measured on the pump). It deletes only what passed
        // the buffer's inner edge into the empty disc inside it: that fluid has no wall to
        // stop it, gathers there as a free blob under tension and blew up the 2D pump at
        // 7 mm (0.31 s, density 430 kg/m3 at r = 27 mm inside the 60 mm ring).
        if spec.kind == ZoneKind::Inlet {
            let ring = matches!(spec.surface, ZoneSurface::Ring { .. });
            let f = &self.fluid;
            let gone = |p: [f64; 3]| if ring { surf.locate(p).0 < -depth } else { surf.behind(p, depth, slab) };
            let keep: Vec<u32> = (0..f.len() as u32).filter(|&i| !gone(f.pos64[i as usize].to3())).collect();
            backflow = f.len() - keep.len();
            if backflow > 0 {
                self.retain_fluid(&keep);
            }
        }
        // Outlets take every fluid particle behind the surface within a kernel support of the
        // buffer, behind it or beside it: fluid that slips along the wall just outside the
        // lateral extent, or past the buffer's far end, is cut off from the flow (in the 3D
        // pump, whose valve's extent is the pipe's radius, 235 fluid particles had passed the
        // valve's buffer into the pipe's end cap by 0.08 s when only the extent and depth
        // were tested).
        if spec.kind == ZoneKind::Outlet {
            let f = &self.fluid;
            let crossed: Vec<bool> = (0..f.len()).into_par_iter().map(|i| surf.behind(f.pos64[i].to3(), depth, slab)).collect();
            absorbed = crossed.iter().filter(|x| **x).count();
            if absorbed > 0 {
                let mut keep = Vec::with_capacity(f.len() - absorbed);
                let mut moved = Vec::with_capacity(absorbed);
                for (i, x) in crossed.iter().enumerate() {
                    if *x {
                        moved.push(i);
                    } else {
                        keep.push(i as u32);
                    }
                }
                for &i in &moved {
                    absorbed_volume += (c.mass / self.fluid.rho[i]) as f64;
                    let p = self.fluid.pos64[i];
                    let id = self.fluid.id[i];
                    self.bound.push(p, buffer_vel(p.to3()), rho, id, body);
                }
                self.retain_fluid(&keep);
            }
        }
        // Inlet: new fluid particles.
        for (p, v) in &new_fluid {
            let id = self.run.next_id;
            self.run.next_id += 1;
            self.fluid.push(*p, *v, rho, id, 0);
            self.fluid_out.push(FluidOut::<D> { min_bd2: Real::INFINITY, nearest: u32::MAX, ..Default::default() });
        }
        let st = &mut self.open[z];
        st.transferred += (new_fluid.len() + absorbed) as u64;
        if spec.kind == ZoneKind::Outlet && dt > 0.0 {
            st.absorbed_speed = absorbed_volume / (area * dt);
        }
        st.backflow += backflow as u64;
        let bd = &mut self.bodies[body as usize];
        bd.particle_count = bd.particle_count + absorbed - removed_buffer;
    }
}
