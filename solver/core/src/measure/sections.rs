//! Planar flow sections.
//!
//! Method ("slab average"): the particles whose centres lie within a slab of thickness `s`
//! centred on the section plane, and whose projection falls inside the section outline, are
//! the sample. With particle volumes `V_a = m / rho_a` and normal `n`,
//! `Q = sum_a V_a (v_a . n) / s` (the volume flux averaged over the slab thickness: exact for a
//! uniform flow, and far less noisy than counting particles that cross the plane, because
//! every particle in the slab contributes every sample), mean pressure
//! `p = sum_a V_a p_a / sum_a V_a`, wetted area `A_w = sum_a V_a / s`, and mean normal velocity
//! `Q / A` over the section's geometric area. The slab should span a few particle spacings
//! (default 2h); a thinner slab is noisier, a thicker one smears along the flow.

use serde::{Deserialize, Serialize};

use crate::math::{cross3, det_fold, dot3, Dim, VectorOps};
use crate::simulation::Simulation;

/// Outline of a section in its plane.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "snake_case", deny_unknown_fields)]
pub enum SectionShape {
    /// A disc of `radius` (m) (a pipe cross-section). In 2D: a segment of length 2 radius.
    Disc {
        /// Radius (m).
        radius: f64,
    },
    /// A rectangle with half-sizes along `u` and along `n x u` (m). In 2D only `half_u` counts.
    Rectangle {
        /// In-plane direction of the first side.
        u: [f64; 3],
        /// Half-size along u (m).
        half_u: f64,
        /// Half-size along n x u (m).
        #[serde(default)]
        half_v: f64,
    },
    /// 2D only: the circle of `radius` (m) about the section centre, normal radially outward
    /// (`normal` is ignored): the flow out of or into a 2D impeller eye.
    Ring {
        /// Radius (m).
        radius: f64,
    },
}

/// A planar section.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Section {
    /// Name (used in outputs and topics).
    pub name: String,
    /// Centre (m).
    pub center: [f64; 3],
    /// Normal: flow along it counts positive.
    pub normal: [f64; 3],
    /// Outline, e.g. `{ shape = "disc", radius = 0.075 }` or
    /// `{ shape = "rectangle", u = [0, 1, 0], half_u = 0.05, half_v = 0.01 }`.
    pub outline: SectionShape,
    /// Slab thickness (m); default 2h.
    #[serde(default)]
    pub thickness: Option<f64>,
    /// Height of the section for the head computation (m, along -gravity); default: centre's.
    #[serde(default)]
    pub elevation: Option<f64>,
}

/// A section reading.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SectionValue {
    /// Volumetric flow rate along the normal (m^3/s; m^2/s in 2D).
    pub flow_rate: f64,
    /// Mean pressure of the sampled fluid (Pa), NaN when dry.
    pub pressure: f64,
    /// Mean normal velocity Q / A (m/s).
    pub mean_velocity: f64,
    /// Wetted fraction A_w / A (-).
    pub wetted_fraction: f64,
    /// Particles in the sample.
    pub samples: usize,
    /// Geometric area (m^2; m in 2D).
    pub area: f64,
}

fn unit(a: [f64; 3]) -> [f64; 3] {
    let n = dot3(a, a).sqrt();
    if n > 0.0 {
        [a[0] / n, a[1] / n, a[2] / n]
    } else {
        a
    }
}

impl Section {
    /// Geometric area (m^2, or m in 2D).
    pub fn area(&self, dim: usize) -> f64 {
        match self.outline {
            SectionShape::Disc { radius } => {
                if dim == 2 {
                    2.0 * radius
                } else {
                    std::f64::consts::PI * radius * radius
                }
            }
            SectionShape::Rectangle { half_u, half_v, .. } => {
                if dim == 2 {
                    2.0 * half_u
                } else {
                    4.0 * half_u * half_v
                }
            }
            SectionShape::Ring { radius } => 2.0 * std::f64::consts::PI * radius,
        }
    }

    /// For a point at offset `d` from the centre: the signed distance from the section
    /// surface along its normal, the local unit normal, and whether it projects inside the
    /// outline.
    fn locate(&self, d: [f64; 3], dim: usize) -> (f64, [f64; 3], bool) {
        if let SectionShape::Ring { radius } = self.outline {
            let r = (d[0] * d[0] + d[1] * d[1]).sqrt();
            let n = if r > 0.0 { [d[0] / r, d[1] / r, 0.0] } else { [1.0, 0.0, 0.0] };
            return (r - radius, n, true);
        }
        let n = unit(self.normal);
        let dn = dot3(d, n);
        let inplane = [d[0] - dn * n[0], d[1] - dn * n[1], d[2] - dn * n[2]];
        (dn, n, self.inside(inplane, n, dim))
    }

    /// Is the in-plane offset `d` (already without its normal component) inside the outline?
    fn inside(&self, d: [f64; 3], n: [f64; 3], dim: usize) -> bool {
        match self.outline {
            SectionShape::Disc { radius } => dot3(d, d) <= radius * radius,
            SectionShape::Rectangle { u, half_u, half_v } => {
                let u = if dim == 2 { unit([-n[1], n[0], 0.0]) } else { unit(u) };
                let v = cross3(n, u);
                let a = dot3(d, u).abs();
                let b = dot3(d, v).abs();
                a <= half_u && (dim == 2 || b <= half_v)
            }
            SectionShape::Ring { .. } => true,
        }
    }
}

/// Evaluate a section on the current fluid.
pub fn section<D: Dim>(sim: &Simulation<D>, s: &Section) -> SectionValue {
    let c = sim.constants();
    // A particle's volume: the scheme's particle mass over its density (`fluid_particle_mass`).
    let m = sim.fluid_particle_mass() as crate::math::Real;
    let f = sim.fluid();
    let thick = s.thickness.unwrap_or(2.0 * c.h as f64);
    let half = 0.5 * thick;
    let (vol, q, pv, count) = det_fold(
        f.len(),
        (0.0f64, 0.0f64, 0.0f64, 0usize),
        |mut acc, i| {
                let p = f.pos64[i].to3();
                let d = [p[0] - s.center[0], p[1] - s.center[1], p[2] - s.center[2]];
                let (dn, n, inside) = s.locate(d, D::D);
                if dn.abs() <= half && inside {
                    let v = f.vel[i].to3();
                    let vol = (m / f.rho[i]) as f64;
                    acc.0 += vol;
                    acc.1 += vol * dot3([v[0] as f64, v[1] as f64, v[2] as f64], n);
                    acc.2 += vol * sim.fluid_pressure(i) as f64;
                    acc.3 += 1;
                }
                acc
            },
        |a, b| (a.0 + b.0, a.1 + b.1, a.2 + b.2, a.3 + b.3),
    );
    let area = s.area(D::D);
    let flow_rate = q / thick;
    SectionValue {
        flow_rate,
        pressure: if vol > 0.0 { pv / vol } else { f64::NAN },
        mean_velocity: flow_rate / area,
        wetted_fraction: vol / thick / area,
        samples: count,
        area,
    }
}
