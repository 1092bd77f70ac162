//! Parametric 2D (mid-plane) centrifugal pump: impeller blades and a spiral volute with tongue
//! and straight discharge channel, as polylines rasterised onto the particle lattice.
//!
//! Conventions: the impeller turns counter-clockwise about +z for positive rpm; the blades are
//! backward-curved with respect to that rotation.
//!
//! - **Blade camber law**: the blade angle (from the tangential direction) varies linearly with
//!   radius from `beta1` at the leading-edge radius `r1 = d1/2` to `beta2` at `r2 = d2/2`, so
//!   the wrap follows `d theta / d r = -1 / (r tan beta(r))` (a logarithmic spiral where
//!   `beta1 = beta2`). The blade is `layers` particles thick about its camber line.
//! - **Volute**: the outer wall is the spiral `R(phi) = r3 + w phi / (2 pi)`, `phi` measured
//!   counter-clockwise from the tongue at angle `tongue_deg` about the centre, from the base
//!   circle `r3 = d3/2` (the tongue clearance) to `r3 + w` after one turn (`w` = throat width:
//!   a linear growth of the passage with angle, i.e. a flow that leaves the impeller uniformly
//!   round its circumference). The discharge channel continues straight along the tangent at
//!   the tongue, between the tongue wall (radius `r3` at the tongue) and the outer wall (radius
//!   `r3 + w`), for `discharge_length`. Walls are `layers` thick outside the fluid; near the
//!   tongue, where a wall has fluid on both sides, the layers that would fall into the other
//!   passage are left out, so the tongue tip is one particle thick.

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// A 2D segment.
pub type Segment = [[f64; 2]; 2];

/// Impeller blades (2D).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Impeller2d {
    /// Rotation centre (m).
    #[serde(default)]
    pub center: [f64; 3],
    /// Number of blades.
    pub blades: usize,
    /// Outlet diameter d2 (m).
    pub d2: f64,
    /// Blade leading-edge diameter d1 (m).
    pub d1: f64,
    /// Blade inlet angle from the tangential direction (degrees).
    pub beta1_deg: f64,
    /// Blade outlet angle from the tangential direction (degrees).
    pub beta2_deg: f64,
    /// Blade thickness in particles; default 3.
    #[serde(default = "pumpsph_core::validate::defaults::three_usize")]
    pub layers: usize,
    /// Angular position of the first blade's leading edge (degrees).
    #[serde(default)]
    pub phase_deg: f64,
}

/// Spiral volute with tongue and discharge channel (2D).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Volute2d {
    /// Impeller centre (m).
    #[serde(default)]
    pub center: [f64; 3],
    /// Base-circle diameter d3 at the tongue (m), larger than the impeller's d2.
    pub d3: f64,
    /// Throat width w: radial growth of the spiral over one turn (m); also the discharge
    /// channel width.
    pub throat_width: f64,
    /// Length of the straight discharge channel from the tongue (m).
    pub discharge_length: f64,
    /// Angle of the tongue about the centre (degrees); default -90 (tongue below the centre,
    /// discharge towards +x).
    #[serde(default = "pumpsph_core::validate::defaults::minus_ninety")]
    pub tongue_deg: f64,
    /// Wall thickness in particles; default 3.
    #[serde(default = "pumpsph_core::validate::defaults::three_usize")]
    pub layers: usize,
}

fn polyline(points: &[[f64; 2]]) -> Vec<Segment> {
    points.windows(2).map(|w| [w[0], w[1]]).collect()
}

impl Impeller2d {
    /// Blade angle (radians) at radius `r`.
    pub fn beta_at(&self, r: f64) -> f64 {
        let (r1, r2) = (0.5 * self.d1, 0.5 * self.d2);
        let t = ((r - r1) / (r2 - r1)).clamp(0.0, 1.0);
        (self.beta1_deg + (self.beta2_deg - self.beta1_deg) * t).to_radians()
    }

    /// Camber line of blade 0 as `(r, theta)` samples, `n` intervals.
    pub fn camber(&self, n: usize) -> Vec<(f64, f64)> {
        let (r1, r2) = (0.5 * self.d1, 0.5 * self.d2);
        let dr = (r2 - r1) / n as f64;
        let mut theta = self.phase_deg.to_radians();
        let mut out = vec![(r1, theta)];
        for i in 0..n {
            let r = r1 + dr * (i as f64 + 0.5);
            theta -= dr / (r * self.beta_at(r).tan());
            out.push((r1 + dr * (i + 1) as f64, theta));
        }
        out
    }

    /// Wrap angle of a blade (degrees).
    pub fn wrap_deg(&self) -> f64 {
        let c = self.camber(400);
        (c[0].1 - c[c.len() - 1].1).to_degrees()
    }

    /// Blade segments: `layers` offsets of every blade's camber line, `dp` apart.
    pub fn segments(&self, dp: f64) -> Vec<Segment> {
        let n = (((0.5 * (self.d2 - self.d1)) / (0.25 * dp)).ceil() as usize).max(8);
        let camber = self.camber(n);
        let c = self.center;
        let mut out = Vec::new();
        for b in 0..self.blades {
            let rot = 2.0 * PI * b as f64 / self.blades as f64;
            let pts: Vec<[f64; 2]> = camber.iter().map(|(r, t)| [r * (t + rot).cos(), r * (t + rot).sin()]).collect();
            for l in 0..self.layers {
                let off = (l as f64 - 0.5 * (self.layers as f64 - 1.0)) * dp;
                let shifted: Vec<[f64; 2]> = (0..pts.len())
                    .map(|i| {
                        let a = pts[i.saturating_sub(1)];
                        let e = pts[(i + 1).min(pts.len() - 1)];
                        let (tx, ty) = (e[0] - a[0], e[1] - a[1]);
                        let len = (tx * tx + ty * ty).sqrt().max(1e-12);
                        [c[0] + pts[i][0] - off * ty / len, c[1] + pts[i][1] + off * tx / len]
                    })
                    .collect();
                out.extend(polyline(&shifted));
            }
        }
        out
    }
}

impl Volute2d {
    fn r3(&self) -> f64 {
        0.5 * self.d3
    }

    /// Outer-wall radius at angle `phi` (rad, 0..2 pi) from the tongue.
    pub fn spiral_radius(&self, phi: f64) -> f64 {
        self.r3() + self.throat_width * phi / (2.0 * PI)
    }

    /// Unit vectors at the tongue: radial `er` and tangential (discharge direction) `et`.
    pub fn tongue_frame(&self) -> ([f64; 2], [f64; 2]) {
        let t = self.tongue_deg.to_radians();
        ([t.cos(), t.sin()], [-t.sin(), t.cos()])
    }

    /// Is `p` (absolute, m) inside the spiral passage (`r < R(phi)`)?
    pub fn in_spiral(&self, p: [f64; 2]) -> bool {
        let (x, y) = (p[0] - self.center[0], p[1] - self.center[1]);
        let r = (x * x + y * y).sqrt();
        let phi = (y.atan2(x) - self.tongue_deg.to_radians()).rem_euclid(2.0 * PI);
        r < self.spiral_radius(phi) - 1e-9
    }

    /// Is `p` inside the discharge channel?
    pub fn in_discharge(&self, p: [f64; 2]) -> bool {
        let (er, et) = self.tongue_frame();
        let (x, y) = (p[0] - self.center[0], p[1] - self.center[1]);
        let along = x * et[0] + y * et[1];
        let radial = x * er[0] + y * er[1];
        along > 0.0 && along <= self.discharge_length && radial > self.r3() + 1e-9 && radial < self.r3() + self.throat_width - 1e-9
    }

    /// Centre of the discharge channel's end section, and the unit discharge direction.
    pub fn discharge_end(&self) -> ([f64; 2], [f64; 2]) {
        let (er, et) = self.tongue_frame();
        let rm = self.r3() + 0.5 * self.throat_width;
        let l = self.discharge_length;
        ([self.center[0] + rm * er[0] + l * et[0], self.center[1] + rm * er[1] + l * et[1]], et)
    }

    /// Wall segments: spiral, tongue wall and outer discharge wall, each `layers` thick on
    /// the side away from the fluid. Segments of a layer that would lie in the other passage
    /// are dropped (see the module notes on the tongue).
    pub fn segments(&self, dp: f64) -> Vec<Segment> {
        let c = [self.center[0], self.center[1]];
        let (er, et) = self.tongue_frame();
        let t0 = self.tongue_deg.to_radians();
        let mut out = Vec::new();
        let keep = |s: &Segment, l: usize, other: &dyn Fn([f64; 2]) -> bool| {
            l == 0 || !(other(s[0]) || other(s[1]))
        };
        let rmax = self.r3() + self.throat_width;
        let n = ((2.0 * PI * rmax / (0.25 * dp)).ceil() as usize).max(64);
        for l in 0..self.layers {
            let off = l as f64 * dp;
            let pts: Vec<[f64; 2]> = (0..=n)
                .map(|i| {
                    let phi = 2.0 * PI * i as f64 / n as f64;
                    let r = self.spiral_radius(phi) + off;
                    [c[0] + r * (t0 + phi).cos(), c[1] + r * (t0 + phi).sin()]
                })
                .collect();
            out.extend(polyline(&pts).into_iter().filter(|s| keep(s, l, &|p| self.in_discharge(p))));
            let m = ((self.discharge_length / (0.25 * dp)).ceil() as usize).max(4);
            for (radius, sign) in [(self.r3() - off, -1.0), (rmax + off, 1.0)] {
                let pts: Vec<[f64; 2]> = (0..=m)
                    .map(|i| {
                        let a = self.discharge_length * i as f64 / m as f64;
                        [c[0] + radius * er[0] + a * et[0], c[1] + radius * er[1] + a * et[1]]
                    })
                    .collect();
                let inner = sign < 0.0;
                out.extend(polyline(&pts).into_iter().filter(|s| !inner || keep(s, l, &|p| self.in_spiral(p))));
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn impeller() -> Impeller2d {
        Impeller2d { center: [0.0; 3], blades: 7, d2: 0.319, d1: 0.15, beta1_deg: 22.0, beta2_deg: 22.0, layers: 3, phase_deg: 0.0 }
    }

    #[test]
    fn log_spiral_wrap_matches_closed_form() {
        // beta constant: theta = ln(r2/r1) / tan(beta).
        let w = impeller().wrap_deg();
        let exact = (0.319f64 / 0.15).ln() / 22f64.to_radians().tan();
        assert!((w - exact.to_degrees()).abs() < 0.05, "{w} vs {}", exact.to_degrees());
    }

    #[test]
    fn blades_are_backward_curved_and_reach_d2() {
        let c = impeller().camber(100);
        let last = c[c.len() - 1];
        assert!((last.0 - 0.1595).abs() < 1e-12);
        assert!(last.1 < c[0].1, "theta must fall with radius for ccw rotation");
    }

    #[test]
    fn volute_regions() {
        let v = Volute2d { center: [0.0; 3], d3: 0.335, throat_width: 0.1, discharge_length: 0.3, tongue_deg: -90.0, layers: 3 };
        // Opposite the tongue the passage reaches r3 + w/2.
        assert!(v.in_spiral([0.0, 0.2]));
        assert!(!v.in_spiral([0.0, 0.22]));
        // The discharge channel runs along +x below the tongue.
        assert!(v.in_discharge([0.1, -0.2]));
        assert!(!v.in_discharge([0.1, -0.16]));
        let (end, dir) = v.discharge_end();
        assert!((end[0] - 0.3).abs() < 1e-12 && (end[1] + 0.2175).abs() < 1e-12);
        assert!((dir[0] - 1.0).abs() < 1e-12);
        assert!(!v.segments(0.01).is_empty());
    }
}
