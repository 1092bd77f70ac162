//! Parametric 3D centrifugal pump: a closed impeller (blades between a hub shroud and a front
//! shroud with its eye) and a casing (rectangular-section spiral volute with tongue, a diffuser
//! from the throat to the round discharge pipe, and the axial suction pipe), generated directly
//! on the particle lattice from the design parameters of the scene's `[pump3d]` table.
//!
//! Frame: the shaft is the `z` axis through `center`, the outlet mid-plane is `z = center.z`,
//! the suction pipe rises along `+z` from the eye and the impeller turns counter-clockwise
//! seen from `+z` (a body axis of `+z` with positive rpm); the blades are backward-curved for
//! that rotation.
//!
//! - **Blades**: the camber law of [`crate::pump2d`] (blade angle linear in radius
//!   from `beta1` at `d1/2` to `beta2` at `d2/2`), extruded axially between the shrouds; a
//!   lattice node belongs to a blade when its normal distance to a camber surface,
//!   `r |theta - theta_c(r)| sin beta(r)`, is at most `blade_layers dp / 2`.
//! - **Meridional passage**: the hub shroud's wetted face is the plane `z_h = center.z - b2/2`;
//!   the front shroud's is `z_h + b(r)`, with `b = b1` inside the eye (`r < d_eye/2`) and `b`
//!   linear from `b1` at the eye to `b2` at `d2/2` (a conical front shroud). Both shrouds are
//!   `shroud_layers` particles thick and reach `d2/2`; the front one is open inside the eye.
//! - **Casing**: the wetted volume is the passage, the shrouds' envelope widened by
//!   `side_gap` (0: the casing hugs the shrouds, no side chambers, no wear-ring leakage and no
//!   disc friction; > 0: fluid-filled side chambers that carry both), the ring `d2/2 < r < d3/2`
//!   and the spiral `r < R(phi) = d3/2 + (t + w) phi / 2 pi` within
//!   `|z - center.z| <= volute_width/2` (`phi` counter-clockwise from the tongue, `w` =
//!   `throat_width`, `t` = `tongue_thickness`), the discharge channel and the suction pipe. The
//!   tongue is a wall `t` thick: its nose is the flat face at the tongue angle between radii
//!   `d3/2` (the tongue clearance `(d3 - d2)/2` to the impeller) and `d3/2 + t`, and its
//!   channel side is the straight wall `t` outside the base circle's tangent at the tongue
//!   (the spiral's outer wall never crosses it when `t > ((t + w)/2 pi)^2 / d3`, checked). The
//!   discharge channel runs along that tangent: over `diffuser_length` its section blends
//!   (signed-distance interpolation) from the throat rectangle, `w` radially by
//!   `volute_width` axially, to the discharge pipe's circle of diameter `d_discharge`, both
//!   resting on the tongue wall, then the round pipe runs on for `discharge_length`. The
//!   suction pipe, diameter `d_eye`, runs from the eye's top (`z_h + b1`) for
//!   `suction_length`. Both pipe ends are closed: the scene puts its inlet and outlet zones
//!   inside them. Casing particles are the lattice nodes outside the wetted volume and the
//!   impeller within `layers` nodes of them (Chebyshev distance: every axis sees at least
//!   `layers` particles), so walls cost one shell and no particle sits where no fluid goes.
//! - **Resolution limits** (checked against `dp` by [`Pump3d::dp_violation`]): the blades are
//!   `blade_layers dp` thick at every spacing, so the inlet slit between two blades,
//!   `2 pi r1 sin(beta1) / Z - blade_layers dp`, narrows as dp grows; it must stay at least
//!   1.5 dp, or passages close on the lattice. Likewise the tongue clearance and the tongue
//!   must be at least dp and 2 dp, and b2 at least 2 dp.

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

use crate::pump2d::Impeller2d;
use pumpsph_geometry::shapes::Lattice;

/// `[pump3d]`: design parameters of a closed centrifugal impeller and its casing (m, degrees).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pump3d {
    /// Point on the shaft in the outlet mid-plane (m).
    #[serde(default)]
    pub center: [f64; 3],
    /// Number of blades.
    pub blades: usize,
    /// Impeller outlet diameter d2 (m).
    pub d2: f64,
    /// Outlet width b2 between the shrouds (m).
    pub b2: f64,
    /// Blade leading-edge diameter d1 (m).
    pub d1: f64,
    /// Eye diameter = suction pipe diameter (m).
    pub d_eye: f64,
    /// Passage width at the eye b1 (m).
    pub b1: f64,
    /// Blade inlet angle from the tangential direction (degrees).
    pub beta1_deg: f64,
    /// Blade outlet angle from the tangential direction (degrees).
    pub beta2_deg: f64,
    /// Blade thickness in particles; default 2.
    #[serde(default = "pumpsph_core::validate::defaults::two_usize")]
    pub blade_layers: usize,
    /// Shroud thickness in particles; default 2.
    #[serde(default = "pumpsph_core::validate::defaults::two_usize")]
    pub shroud_layers: usize,
    /// Angular position of the first blade's leading edge (degrees).
    #[serde(default)]
    pub phase_deg: f64,
    /// Axial clearance between each shroud and the casing (m); default 0 (no side chambers).
    #[serde(default)]
    pub side_gap: f64,
    /// Place the shrouds' particles on rings about the shaft (at the lattice's axial levels,
    /// radii `d2/2 - (j + 1/2) dp`, about `dp` apart along each ring) instead of on the
    /// lattice, so that the turning shrouds are smooth. Lattice shrouds are staircases whose
    /// steps, turning at the tip speed, paddle the fluid: at dp 6 mm their rims took 38 % of
    /// the shaft torque (docs/2026-12-16-pump-3d-zones-head-budget-drift.md). Default false.
    #[serde(default)]
    pub shroud_rings: bool,
    /// Make the blades sheet walls (`Simulation::add_sheet`, WCSPH only): one layer of
    /// particles on each blade's camber surface, at most `dp` apart along it and across the
    /// passage, wetted on both sides with each side's own pressure, instead of lattice blades
    /// `blade_layers` particles thick. The lattice nodes within half a spacing of the camber
    /// are taken, so a blade is about one spacing thick (its wetted faces half a spacing
    /// either side of the sheet) at every spacing. Default false.
    #[serde(default)]
    pub blade_sheets: bool,
    /// Volute base-circle diameter d3 at the tongue (m), larger than d2.
    pub d3: f64,
    /// Axial width of the volute (m).
    pub volute_width: f64,
    /// Radial growth of the spiral over one turn = radial size of the throat (m).
    pub throat_width: f64,
    /// Angle of the tongue about the shaft (degrees); default -90 (discharge towards +x).
    #[serde(default = "pumpsph_core::validate::defaults::minus_ninety")]
    pub tongue_deg: f64,
    /// Thickness of the tongue wall between the spiral's start and the discharge channel (m).
    pub tongue_thickness: f64,
    /// Length of the throat-to-pipe transition (m).
    pub diffuser_length: f64,
    /// Discharge pipe diameter (m).
    pub d_discharge: f64,
    /// Length of the round discharge pipe after the diffuser (m).
    pub discharge_length: f64,
    /// Length of the suction pipe above the eye (m).
    pub suction_length: f64,
}

/// What occupies a point of the pump.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Zone {
    /// Wetted space (fluid goes here).
    Wet,
    /// A blade or a shroud (impeller particles).
    Impeller,
    /// Neither: casing material or outside.
    Outside,
}

/// The pump frame at a point: radius, angle, axial position relative to the hub face.
struct Local {
    r: f64,
    theta: f64,
    z: f64,
}

impl Pump3d {
    fn r1(&self) -> f64 {
        0.5 * self.d1
    }
    fn r2(&self) -> f64 {
        0.5 * self.d2
    }
    fn r3(&self) -> f64 {
        0.5 * self.d3
    }
    fn r_eye(&self) -> f64 {
        0.5 * self.d_eye
    }
    /// Height of the hub shroud's wetted face (m).
    pub fn z_hub(&self) -> f64 {
        self.center[2] - 0.5 * self.b2
    }

    /// Passage width between the shrouds at radius `r` (m).
    pub fn width_at(&self, r: f64) -> f64 {
        let (re, r2) = (self.r_eye(), self.r2());
        if r <= re || r2 <= re {
            return self.b1;
        }
        let t = ((r - re) / (r2 - re)).min(1.0);
        self.b1 + (self.b2 - self.b1) * t
    }

    /// The blade camber as the 2D generator defines it.
    pub fn blade_profile(&self) -> Impeller2d {
        Impeller2d {
            center: self.center,
            blades: self.blades,
            d2: self.d2,
            d1: self.d1,
            beta1_deg: self.beta1_deg,
            beta2_deg: self.beta2_deg,
            layers: self.blade_layers,
            phase_deg: self.phase_deg,
        }
    }

    /// Design flow rate for shock-free entry at `rpm` (m^3/s): `Q = 2 pi r1 b(r1) u1 tan beta1`,
    /// blade blockage neglected. Scenes use it to state where their inlet angle comes from.
    pub fn shock_free_flow(&self, rpm: f64) -> f64 {
        let r1 = self.r1();
        let u1 = rpm * 2.0 * PI / 60.0 * r1;
        2.0 * PI * r1 * self.width_at(r1) * u1 * self.beta1_deg.to_radians().tan()
    }

    /// Unit vectors at the tongue: radial `er` and tangential (discharge direction) `et`, in x-y.
    pub fn tongue_frame(&self) -> ([f64; 2], [f64; 2]) {
        let t = self.tongue_deg.to_radians();
        ([t.cos(), t.sin()], [-t.sin(), t.cos()])
    }

    /// Centre of the suction pipe's closed end and the unit direction of the flow into the
    /// pump there (-z).
    pub fn suction_end(&self) -> ([f64; 3], [f64; 3]) {
        let c = self.center;
        ([c[0], c[1], self.z_hub() + self.b1 + self.suction_length], [0.0, 0.0, -1.0])
    }

    /// Centre of the discharge pipe's closed end and the unit direction of the flow out there.
    pub fn discharge_end(&self) -> ([f64; 3], [f64; 3]) {
        let (er, et) = self.tongue_frame();
        let rho = self.r3() + self.tongue_thickness + 0.5 * self.d_discharge;
        let a = self.diffuser_length + self.discharge_length;
        let c = self.center;
        ([c[0] + rho * er[0] + a * et[0], c[1] + rho * er[1] + a * et[1], c[2]], [et[0], et[1], 0.0])
    }

    /// The first design parameter outside its allowed range, as (field, value, allowed).
    pub fn violation(&self) -> Option<(&'static str, f64, String)> {
        use pumpsph_core::validate::range_violation;
        let checks: [(&'static str, f64, f64, f64, bool); 17] = [
            ("blades", self.blades as f64, 1.0, 40.0, false),
            ("d2", self.d2, 0.0, 100.0, true),
            ("b2", self.b2, 0.0, self.d2, true),
            ("d1", self.d1, 0.0, 0.99 * self.d2, true),
            ("d_eye", self.d_eye, 0.0, 0.99 * self.d2, true),
            ("b1", self.b1, 0.0, self.d2, true),
            ("beta1_deg", self.beta1_deg, 1.0, 90.0, false),
            ("beta2_deg", self.beta2_deg, 1.0, 90.0, false),
            ("blade_layers", self.blade_layers as f64, 1.0, 10.0, false),
            ("shroud_layers", self.shroud_layers as f64, 1.0, 10.0, false),
            ("side_gap", self.side_gap, 0.0, self.d2, false),
            ("throat_width", self.throat_width, 0.0, 100.0, true),
            ("tongue_thickness", self.tongue_thickness, 0.0, 100.0, true),
            ("diffuser_length", self.diffuser_length, 0.0, 100.0, true),
            ("d_discharge", self.d_discharge, 0.0, 100.0, true),
            ("discharge_length", self.discharge_length, 0.0, 100.0, false),
            ("suction_length", self.suction_length, 0.0, 100.0, true),
        ];
        for (field, v, lo, hi, open) in checks {
            if let Some(allowed) = range_violation(v, lo, hi, open) {
                return Some((field, v, allowed));
            }
        }
        if let Some(allowed) = range_violation(self.d3, self.d2, 100.0, true) {
            return Some(("d3", self.d3, format!("{allowed}: the volute's base circle must clear the impeller (d2 = {})", self.d2)));
        }
        if let Some(allowed) = range_violation(self.volute_width, self.b2, 100.0, true) {
            return Some(("volute_width", self.volute_width, format!("{allowed}: wider than the outlet width b2 = {}", self.b2)));
        }
        let growth = (self.tongue_thickness + self.throat_width) / (2.0 * PI);
        let crossing = growth * growth / self.d3;
        if self.tongue_thickness <= crossing {
            return Some((
                "tongue_thickness",
                self.tongue_thickness,
                format!("must exceed ((t + w)/2 pi)^2 / d3 = {crossing:.2e} m, or the spiral's outer wall crosses the discharge channel's inner wall"),
            ));
        }
        if !(self.phase_deg.is_finite() && self.tongue_deg.is_finite()) {
            let (f, v) = if self.phase_deg.is_finite() { ("tongue_deg", self.tongue_deg) } else { ("phase_deg", self.phase_deg) };
            return Some((f, v, "must be finite".into()));
        }
        if self.center.iter().any(|x| !x.is_finite()) {
            return Some(("center", f64::NAN, "must be finite".into()));
        }
        None
    }

    /// The first dimension too small for the lattice spacing `dp`, as (field, value, allowed):
    /// see the module notes on resolution limits.
    pub fn dp_violation(&self, dp: f64) -> Option<(&'static str, f64, String)> {
        let pitch_normal = 2.0 * PI * self.r1() * self.beta1_deg.to_radians().sin() / self.blades as f64;
        let slit = pitch_normal - self.blade_particles() * dp;
        if slit < 1.5 * dp {
            return Some((
                "beta1_deg",
                self.beta1_deg,
                format!(
                    "leaves an inlet slit of {:.1} mm between blades {} particles thick at dp = {dp} m (2 pi r1 sin beta1 / Z - blade_layers dp, one layer for sheet blades); at least 1.5 dp is needed: raise beta1 or d1, or lower dp",
                    slit * 1e3,
                    self.blade_particles()
                ),
            ));
        }
        let clearance = 0.5 * (self.d3 - self.d2);
        if clearance < dp {
            return Some(("d3", self.d3, format!("leaves a tongue clearance (d3 - d2)/2 = {:.1} mm under dp = {dp} m", clearance * 1e3)));
        }
        if self.tongue_thickness < 2.0 * dp {
            return Some(("tongue_thickness", self.tongue_thickness, format!("must be at least 2 dp = {} m", 2.0 * dp)));
        }
        if self.b2 < 2.0 * dp {
            return Some(("b2", self.b2, format!("must be at least 2 dp = {} m", 2.0 * dp)));
        }
        if self.side_gap > 0.0 {
            if self.side_gap < dp {
                return Some(("side_gap", self.side_gap, format!("must be 0 (no side chambers) or at least dp = {dp} m")));
            }
            let need = self.b2 + 2.0 * (self.shroud_layers as f64 * dp + self.side_gap);
            if self.volute_width < need {
                return Some((
                    "volute_width",
                    self.volute_width,
                    format!("must be at least b2 + 2 (shroud_layers dp + side_gap) = {need} m so that the side chambers open into the volute"),
                ));
            }
        }
        None
    }

    /// A blade's thickness in spacings: `blade_layers`, or 1 for sheet blades.
    fn blade_particles(&self) -> f64 {
        if self.blade_sheets {
            1.0
        } else {
            self.blade_layers as f64
        }
    }

    fn local(&self, p: [f64; 3]) -> Local {
        let (x, y) = (p[0] - self.center[0], p[1] - self.center[1]);
        Local { r: (x * x + y * y).sqrt(), theta: y.atan2(x), z: p[2] - self.z_hub() }
    }

    /// Is the point (pump frame) in the discharge channel?
    fn in_discharge(&self, p: [f64; 3]) -> bool {
        let (er, et) = self.tongue_frame();
        let (x, y) = (p[0] - self.center[0], p[1] - self.center[1]);
        let a = x * et[0] + y * et[1];
        // a = 0 (the throat plane) belongs to the channel: the spiral's radius jumps there from
        // d3/2 + w back to d3/2, so it cannot hold it.
        if a < -1e-9 || a > self.diffuser_length + self.discharge_length {
            return false;
        }
        let u = x * er[0] + y * er[1] - self.r3() - self.tongue_thickness;
        let zeta = p[2] - self.center[2];
        let s = (a / self.diffuser_length).min(1.0);
        let rd = 0.5 * self.d_discharge;
        let circle = ((u - rd).powi(2) + zeta * zeta).sqrt() - rd;
        let sdf = if s < 1.0 {
            let (hx, hz) = (0.5 * self.throat_width, 0.5 * self.volute_width);
            let (dx, dz) = ((u - hx).abs() - hx, zeta.abs() - hz);
            let rect = if dx > 0.0 || dz > 0.0 { (dx.max(0.0).powi(2) + dz.max(0.0).powi(2)).sqrt() } else { dx.max(dz) };
            (1.0 - s) * rect + s * circle
        } else {
            circle
        };
        sdf < 0.0
    }

    /// Is the point in the spiral volute (including the ring between impeller and base circle)?
    fn in_volute(&self, l: &Local, zeta: f64) -> bool {
        if l.r <= self.r2() || zeta.abs() > 0.5 * self.volute_width {
            return false;
        }
        let phi = (l.theta - self.tongue_deg.to_radians()).rem_euclid(2.0 * PI);
        l.r < self.r3() + (self.tongue_thickness + self.throat_width) * phi / (2.0 * PI)
    }

    /// Classify a point. `camber` is blade 0's camber table from [`Impeller2d::camber`] and
    /// `dp` the lattice spacing (shroud and blade thickness).
    pub fn zone(&self, p: [f64; 3], dp: f64, camber: &[(f64, f64)]) -> Zone {
        let l = self.local(p);
        let zeta = p[2] - self.center[2];
        let (r2, re) = (self.r2(), self.r_eye());
        let ts = self.shroud_layers as f64 * dp;
        if l.r <= r2 {
            let b = self.width_at(l.r);
            if l.z >= 0.0 && l.z <= b {
                return if self.in_blade(&l, dp, camber) { Zone::Impeller } else { Zone::Wet };
            }
            if self.in_shroud(l.r, l.z, dp) {
                return Zone::Impeller;
            }
            // Side chambers.
            let g = self.side_gap;
            if g > 0.0 && (l.z < -ts && l.z >= -ts - g || l.r >= re && l.z > b + ts && l.z <= b + ts + g) {
                return Zone::Wet;
            }
            // Suction pipe (inside the eye it starts at the passage's top; above the shroud's
            // inner rim its wall is the shroud, then the casing).
            if l.r < re && l.z > b && l.z <= self.b1 + self.suction_length {
                return Zone::Wet;
            }
        }
        if self.in_volute(&l, zeta) || self.in_discharge(p) {
            return Zone::Wet;
        }
        Zone::Outside
    }

    /// Is the point at radius `r` and height `z` above the hub face in a shroud (`dp` thick
    /// layers)? The hub shroud lies below the passage; the front shroud above it, outside the eye.
    fn in_shroud(&self, r: f64, z: f64, dp: f64) -> bool {
        let ts = self.shroud_layers as f64 * dp;
        let b = self.width_at(r);
        r <= self.r2() && (z < 0.0 && z >= -ts || r >= self.r_eye() && z > b && z <= b + ts)
    }

    /// Is `p` a shroud particle's place (not a blade's)?
    pub fn is_shroud(&self, p: [f64; 3], dp: f64) -> bool {
        let l = self.local(p);
        self.in_shroud(l.r, l.z, dp)
    }

    /// The shrouds as rings about the shaft (see [`Pump3d::shroud_rings`]): at every axial
    /// level of the lattice, rings of radius `d2/2 - (j + 1/2) dp` wherever the shroud is,
    /// each with `round(2 pi r / dp)` particles (at least one), every other ring staggered by
    /// half a spacing.
    pub fn shroud_ring_points(&self, lat: &Lattice) -> Vec<[f64; 3]> {
        let dp = lat.dp;
        let (lo, hi) = self.node_box(lat, 0);
        let mut out = Vec::new();
        for k in lo[2]..=hi[2] {
            let z = lat.point([lo[0], lo[1], k])[2];
            let zl = z - self.z_hub();
            let mut j = 0usize;
            loop {
                let r = self.r2() - (j as f64 + 0.5) * dp;
                if r <= 0.0 {
                    break;
                }
                if self.in_shroud(r, zl, dp) {
                    let n = ((2.0 * PI * r / dp).round() as usize).max(1);
                    let stagger = if j % 2 == 1 { 0.5 } else { 0.0 };
                    for i in 0..n {
                        let th = 2.0 * PI * (i as f64 + stagger) / n as f64 + self.phase_deg.to_radians();
                        out.push([self.center[0] + r * th.cos(), self.center[1] + r * th.sin(), z]);
                    }
                }
                j += 1;
            }
        }
        out
    }

    fn in_blade(&self, l: &Local, dp: f64, camber: &[(f64, f64)]) -> bool {
        let (r1, r2) = (self.r1(), self.r2());
        if l.r < r1 || l.r > r2 || camber.len() < 2 {
            return false;
        }
        // Camber angle at r: the table is uniform in r.
        let n = camber.len() - 1;
        let f = ((l.r - r1) / (r2 - r1) * n as f64).clamp(0.0, n as f64);
        let i = (f.floor() as usize).min(n - 1);
        let t = f - i as f64;
        let theta_c = camber[i].1 * (1.0 - t) + camber[i + 1].1 * t;
        let pitch = 2.0 * PI / self.blades as f64;
        let d = (l.theta - theta_c).rem_euclid(pitch);
        let d = d.min(pitch - d);
        let normal = l.r * d * self.blade_profile().beta_at(l.r).sin();
        if self.blade_sheets {
            normal < 0.5 * dp * (1.0 - 1e-9)
        } else {
            normal <= 0.5 * self.blade_layers as f64 * dp + 1e-12
        }
    }

    /// Is `p` a blade's place (not a shroud's)?
    pub fn is_blade(&self, p: [f64; 3], dp: f64) -> bool {
        let l = self.local(p);
        l.z >= 0.0 && l.z <= self.width_at(l.r) && self.in_blade(&l, dp, &self.camber_table(dp))
    }

    fn camber_table(&self, dp: f64) -> Vec<(f64, f64)> {
        self.blade_profile().camber(((0.5 * (self.d2 - self.d1)) / (0.25 * dp)).ceil().max(8.0) as usize)
    }

    /// The blades as sheets (see [`Pump3d::blade_sheets`]): on each camber surface, points at
    /// equal arc-length steps of at most `dp` from the leading to the trailing edge, and at
    /// each of them equal axial steps of at most `dp` from the hub shroud's wetted face to the
    /// front shroud's, both faces included.
    pub fn blade_sheet_points(&self, dp: f64) -> Vec<[f64; 3]> {
        // The camber line of blade 0, finely, and its arc length.
        let fine = self.blade_profile().camber(2000);
        let mut s = vec![0.0];
        for w in fine.windows(2) {
            let ((ra, ta), (rb, tb)) = (w[0], w[1]);
            let (xa, ya, xb, yb) = (ra * ta.cos(), ra * ta.sin(), rb * tb.cos(), rb * tb.sin());
            s.push(s[s.len() - 1] + ((xb - xa).powi(2) + (yb - ya).powi(2)).sqrt());
        }
        let length = s[s.len() - 1];
        let steps = (length / dp - 1e-9).ceil().max(1.0) as usize;
        let pitch = 2.0 * PI / self.blades as f64;
        let mut out = Vec::new();
        let mut j = 0;
        for i in 0..=steps {
            let target = length * i as f64 / steps as f64;
            while j + 2 < s.len() && s[j + 1] < target {
                j += 1;
            }
            let t = ((target - s[j]) / (s[j + 1] - s[j])).clamp(0.0, 1.0);
            let r = fine[j].0 + t * (fine[j + 1].0 - fine[j].0);
            let theta = fine[j].1 + t * (fine[j + 1].1 - fine[j].1);
            let b = self.width_at(r);
            let levels = (b / dp - 1e-9).ceil().max(1.0) as usize;
            for k in 0..self.blades {
                let th = theta + k as f64 * pitch;
                for m in 0..=levels {
                    let z = self.z_hub() + b * m as f64 / levels as f64;
                    out.push([self.center[0] + r * th.cos(), self.center[1] + r * th.sin(), z]);
                }
            }
        }
        out
    }

    /// The lattice box that holds the pump and its casing walls `layers` thick.
    fn node_box(&self, lat: &Lattice, layers: usize) -> ([i64; 3], [i64; 3]) {
        let c = self.center;
        let rmax = self.r3() + self.tongue_thickness + self.throat_width;
        let ts = self.shroud_layers as f64 * lat.dp;
        let top = self.z_hub() + self.b1.max(self.b2) + ts + self.side_gap;
        let mut lo = [c[0] - rmax, c[1] - rmax, self.z_hub() - ts - self.side_gap];
        let mut hi = [c[0] + rmax, c[1] + rmax, self.suction_end().0[2].max(top)];
        let (er, et) = self.tongue_frame();
        let a = self.diffuser_length + self.discharge_length;
        let half_z = 0.5 * self.volute_width.max(self.d_discharge);
        for rho in [self.r3(), self.r3() + self.tongue_thickness + self.d_discharge.max(self.throat_width)] {
            for along in [0.0, a] {
                let q = [c[0] + rho * er[0] + along * et[0], c[1] + rho * er[1] + along * et[1]];
                for k in 0..2 {
                    lo[k] = lo[k].min(q[k]);
                    hi[k] = hi[k].max(q[k]);
                }
            }
        }
        lo[2] = lo[2].min(c[2] - half_z);
        hi[2] = hi[2].max(c[2] + half_z);
        lat.range(lo, hi, (layers as f64 + 2.0) * lat.dp)
    }

    /// Classify every node of the pump's box: (box lo, box size, zones in x-fastest order).
    fn classify(&self, lat: &Lattice, layers: usize) -> ([i64; 3], [usize; 3], Vec<Zone>) {
        let (lo, hi) = self.node_box(lat, layers);
        let n = [0, 1, 2].map(|k| (hi[k] - lo[k] + 1).max(0) as usize);
        let camber = self.camber_table(lat.dp);
        use rayon::prelude::*;
        let zones: Vec<Zone> = (0..n[2])
            .into_par_iter()
            .flat_map_iter(|k| {
                let camber = &camber;
                (0..n[0] * n[1]).map(move |ij| {
                    let node = [lo[0] + (ij % n[0]) as i64, lo[1] + (ij / n[0]) as i64, lo[2] + k as i64];
                    self.zone(lat.point(node), lat.dp, camber)
                })
            })
            .collect();
        (lo, n, zones)
    }

    /// Impeller particles: blades and shrouds.
    pub fn impeller_nodes(&self, lat: &Lattice) -> Vec<[i64; 3]> {
        let (lo, n, zones) = self.classify(lat, 0);
        nodes_where(lo, n, |c| zones[c] == Zone::Impeller)
    }

    /// Casing particles: nodes outside the wetted volume and the impeller within `layers`
    /// nodes (Chebyshev distance) of them.
    pub fn casing_nodes(&self, lat: &Lattice, layers: usize) -> Vec<[i64; 3]> {
        let (lo, n, zones) = self.classify(lat, layers);
        let mut inside: Vec<bool> = zones.iter().map(|z| *z != Zone::Outside).collect();
        let mut wall = vec![false; inside.len()];
        let idx = |i: usize, j: usize, k: usize| i + n[0] * (j + n[1] * k);
        for _ in 0..layers {
            let mut grown = inside.clone();
            for k in 0..n[2] {
                for j in 0..n[1] {
                    for i in 0..n[0] {
                        let c = idx(i, j, k);
                        if inside[c] {
                            continue;
                        }
                        let near = (k.saturating_sub(1)..=(k + 1).min(n[2] - 1)).any(|kk| {
                            (j.saturating_sub(1)..=(j + 1).min(n[1] - 1))
                                .any(|jj| (i.saturating_sub(1)..=(i + 1).min(n[0] - 1)).any(|ii| inside[idx(ii, jj, kk)]))
                        });
                        if near {
                            grown[c] = true;
                            wall[c] = true;
                        }
                    }
                }
            }
            inside = grown;
        }
        nodes_where(lo, n, |c| wall[c])
    }

    /// Wetted nodes (where the fluid may go), for tests and particle-count estimates.
    pub fn wet_nodes(&self, lat: &Lattice) -> Vec<[i64; 3]> {
        let (lo, n, zones) = self.classify(lat, 0);
        nodes_where(lo, n, |c| zones[c] == Zone::Wet)
    }
}

/// The nodes of the box (lo, size n, x-fastest order) whose index `keep` accepts.
fn nodes_where(lo: [i64; 3], n: [usize; 3], keep: impl Fn(usize) -> bool) -> Vec<[i64; 3]> {
    (0..n[0] * n[1] * n[2])
        .filter(|&c| keep(c))
        .map(|c| {
            let (i, j, k) = (c % n[0], (c / n[0]) % n[1], c / (n[0] * n[1]));
            [lo[0] + i as i64, lo[1] + j as i64, lo[2] + k as i64]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashSet;

    /// The catalogue pump's design parameters (pump.md), as in launch_configs/pump/pump_3d.toml.
    pub(crate) fn catalogue() -> Pump3d {
        Pump3d {
            center: [0.0; 3],
            blades: 7,
            d2: 0.319,
            b2: 0.019,
            d1: 0.15,
            d_eye: 0.15,
            b1: 0.0375,
            beta1_deg: 20.0,
            beta2_deg: 22.0,
            blade_layers: 2,
            shroud_layers: 2,
            phase_deg: 0.0,
            side_gap: 0.0,
            shroud_rings: false,
            blade_sheets: false,
            d3: 0.335,
            volute_width: 0.05,
            throat_width: 0.08,
            tongue_deg: -90.0,
            tongue_thickness: 0.012,
            diffuser_length: 0.2,
            d_discharge: 0.125,
            discharge_length: 0.1,
            suction_length: 0.15,
        }
    }

    fn lat(dp: f64) -> Lattice {
        Lattice { origin: [0.0; 3], dp, dim: 3 }
    }

    #[test]
    fn ring_shrouds_replace_the_lattice_shrouds_with_smooth_rings() {
        let p = Pump3d { shroud_rings: true, ..catalogue() };
        let dp = 0.006;
        let l = lat(dp);
        let lattice_shroud = p.impeller_nodes(&l).into_iter().filter(|n| p.is_shroud(l.point(*n), dp)).count();
        let rings = p.shroud_ring_points(&l);
        // As many particles as the lattice shrouds within 5 %, all in the shrouds.
        let ratio = rings.len() as f64 / lattice_shroud as f64;
        assert!((ratio - 1.0).abs() < 0.05, "{} ring against {lattice_shroud} lattice particles", rings.len());
        assert!(rings.iter().all(|q| p.is_shroud(*q, dp)));
        // The rim is one circle at d2/2 - dp/2 (the lattice's jags by up to a spacing), and
        // neighbours along it are a spacing apart.
        let r = |q: &[f64; 3]| q[0].hypot(q[1]);
        let rim: Vec<&[f64; 3]> = rings.iter().filter(|q| r(q) > 0.5 * p.d2 - dp).collect();
        assert!(!rim.is_empty() && rim.iter().all(|q| (r(q) - (0.5 * p.d2 - 0.5 * dp)).abs() < 1e-9));
        let per_level = rim.iter().filter(|q| (q[2] - rim[0][2]).abs() < 1e-9).count();
        let arc = 2.0 * PI * (0.5 * p.d2 - 0.5 * dp) / per_level as f64;
        assert!((arc / dp - 1.0).abs() < 0.01, "arc spacing {arc}");
    }

    #[test]
    fn zones_at_known_points() {
        let p = catalogue();
        let camber = p.blade_profile().camber(400);
        let dp = 0.005;
        let z = |q: [f64; 3]| p.zone(q, dp, &camber);
        // Eye, suction pipe, volute opposite the tongue, discharge pipe: wet.
        assert_eq!(z([0.0, 0.0, 0.0]), Zone::Wet);
        assert_eq!(z([0.0, 0.0, 0.1]), Zone::Wet);
        assert_eq!(z([0.0, 0.19, 0.0]), Zone::Wet);
        let (end, dir) = p.discharge_end();
        assert_eq!(z([end[0] - 0.01 * dir[0], end[1] - 0.01 * dir[1], end[2]]), Zone::Wet);
        // The throat plane itself, where the spiral ends and the channel starts.
        let (r3, t) = (0.5 * p.d3, p.tongue_thickness);
        assert_eq!(z([0.0, -(r3 + t + 0.5 * p.throat_width), 0.0]), Zone::Wet);
        // The tongue's nose: wall just counter-clockwise of the tongue line, spiral just before it.
        assert_eq!(z([0.01, -(r3 + 0.5 * t), 0.0]), Zone::Outside);
        assert_eq!(z([-0.01, -(r3 + 0.5 * t), 0.0]), Zone::Wet);
        // Beyond the pipe ends, outside the volute's outer wall and above the front shroud's
        // envelope: outside.
        assert_eq!(z([end[0] + 0.01 * dir[0], end[1] + 0.01 * dir[1], end[2]]), Zone::Outside);
        assert_eq!(z([0.0, 0.0, p.suction_end().0[2] + 0.005]), Zone::Outside);
        assert_eq!(z([0.0, 0.23, 0.0]), Zone::Outside);
        assert_eq!(z([0.12, 0.0, 0.04]), Zone::Outside);
        // Under the hub face: the hub shroud; on a blade's camber at mid-span: the impeller.
        assert_eq!(z([0.1, 0.05, p.z_hub() - 0.004]), Zone::Impeller);
        let (r, th) = camber[200];
        assert_eq!(z([r * th.cos(), r * th.sin(), 0.0]), Zone::Impeller);
        // Half a pitch away from it, same radius: the passage.
        let th = th + PI / 7.0;
        assert_eq!(z([r * th.cos(), r * th.sin(), 0.0]), Zone::Wet);
        // The tongue region between the spiral's start and the channel's inner wall, a few cm
        // downstream of the tip: casing material.
        assert_eq!(z([0.06, -r3 + 0.003, 0.0]), Zone::Outside);
    }

    #[test]
    fn discharge_section_blends_from_throat_to_pipe() {
        let p = catalogue();
        let (er, et) = p.tongue_frame();
        let at = |a: f64, u: f64, zeta: f64| {
            let rho = 0.5 * p.d3 + p.tongue_thickness + u;
            p.in_discharge([rho * er[0] + a * et[0], rho * er[1] + a * et[1], zeta])
        };
        // At the throat: the rectangle w x volute_width, corners included.
        assert!(at(1e-3, 0.079, 0.024));
        assert!(!at(1e-3, 0.081, 0.0));
        assert!(!at(1e-3, 0.04, 0.026));
        // In the pipe: the circle of d_discharge resting on the tongue wall.
        assert!(at(0.25, 0.0625, 0.062));
        assert!(at(0.25, 0.124, 0.0));
        assert!(!at(0.25, 0.0625 + 0.045, 0.045));
        assert!(!at(0.25, -0.001, 0.0));
        assert!(!at(0.31, 0.0625, 0.0));
    }

    #[test]
    fn particles_partition_the_lattice_and_the_wetted_volume_is_sealed() {
        // At 5 mm the blade inlets (2 layers at beta1 = 15 deg: 39 mm of the 67 mm pitch at r1)
        // stay open; at 8 mm they close, the price of blades `blade_layers dp` thick.
        let p = catalogue();
        let l = lat(0.005);
        let imp = p.impeller_nodes(&l);
        let casing = p.casing_nodes(&l, 2);
        let wet = p.wet_nodes(&l);
        let imp_set: HashSet<[i64; 3]> = imp.iter().copied().collect();
        let casing_set: HashSet<[i64; 3]> = casing.iter().copied().collect();
        // All 7 blades: impeller nodes in the passage at mid-radius fall in 7 angular groups.
        let r_mid = 0.5 * (0.5 * p.d1 + 0.5 * p.d2);
        let mut angles: Vec<f64> = imp
            .iter()
            .map(|n| l.point(*n))
            .filter(|q| ((q[0].hypot(q[1])) - r_mid).abs() <= 0.0025 + 1e-9 && q[2] > p.z_hub() + 0.003 && q[2] < p.center[2] + 0.005)
            .map(|q| q[1].atan2(q[0]))
            .collect();
        angles.sort_by(f64::total_cmp);
        let gaps = angles.windows(2).filter(|w| w[1] - w[0] > 0.15).count()
            + usize::from(angles.first().zip(angles.last()).is_some_and(|(a, b)| a + 2.0 * PI - b > 0.15));
        assert_eq!(gaps, 7, "{angles:?}");
        // Flood fill from the suction pipe through every free node: reaches the discharge pipe
        // and stays inside the wetted volume (no leak through the walls).
        let mut blocked: HashSet<[i64; 3]> = imp_set.union(&casing_set).copied().collect();
        let (lo, hi) = p.node_box(&l, 4);
        let seed = l.node([0.0, 0.0, 0.1]);
        let filled = pumpsph_geometry::lattice::flood_fill(&blocked, seed, lo, hi, 3).expect("flood");
        let wet_set: HashSet<[i64; 3]> = wet.iter().copied().collect();
        assert!(filled.iter().all(|n| wet_set.contains(n)), "the fill leaked out of the wetted volume");
        let (end, dir) = p.discharge_end();
        let outlet = l.node([end[0] - 0.02 * dir[0], end[1] - 0.02 * dir[1], end[2]]);
        assert!(filled.contains(&outlet), "suction and discharge are not connected");
        // All of the wetted volume is reachable: no pocket is cut off.
        assert_eq!(filled.len(), wet.len());
        // Knocking out the casing wall somewhere lets the fill escape: the test can fail.
        // Opposite the tongue the outer wall starts just beyond R = d3/2 + w/2.
        let hole = l.node([0.0, 0.5 * p.d3 + 0.5 * (p.tongue_thickness + p.throat_width) + 0.5 * l.dp, 0.0]);
        for dz in -3..=3 {
            for dr in 0..5 {
                blocked.remove(&[hole[0], hole[1] + dr, hole[2] + dz]);
            }
        }
        let leaked = pumpsph_geometry::lattice::flood_fill(&blocked, seed, lo, hi, 3).expect("flood");
        assert!(leaked.iter().any(|n| !wet_set.contains(n)));
    }

    #[test]
    fn every_blade_passage_is_open_from_the_eye_where_the_spacing_is_accepted() {
        let p = catalogue();
        for dp in [0.006, 0.005, 0.004] {
            assert_eq!(p.dp_violation(dp), None, "dp {dp}");
            let l = lat(dp);
            // Block the impeller and everything wet beyond d2/2: the fill from the eye must
            // reach the outlet of every passage through the passage itself.
            let (lo, hi) = p.node_box(&l, 2);
            let mut blocked: HashSet<[i64; 3]> = p.impeller_nodes(&l).into_iter().collect();
            blocked.extend(p.casing_nodes(&l, 2));
            blocked.extend(p.wet_nodes(&l).into_iter().filter(|n| {
                let q = l.point(*n);
                q[0].hypot(q[1]) > 0.5 * p.d2 - 0.5 * dp
            }));
            let filled: HashSet<[i64; 3]> =
                pumpsph_geometry::lattice::flood_fill(&blocked, l.node([0.0, 0.0, 0.1]), lo, hi, 3).expect("flood").into_iter().collect();
            let camber = p.blade_profile().camber(400);
            let r = 0.5 * p.d2 - 2.0 * dp;
            let i = ((r - 0.5 * p.d1) / (0.5 * (p.d2 - p.d1)) * 400.0).round() as usize;
            for k in 0..p.blades {
                let th = camber[i].1 + 2.0 * PI * (k as f64 + 0.5) / p.blades as f64;
                let n = l.node([r * th.cos(), r * th.sin(), p.z_hub() + 0.5 * p.width_at(r)]);
                assert!(filled.contains(&n), "dp {dp}: passage {k} is closed between the eye and d2");
            }
        }
        // 7 mm leaves a 9 mm slit (1.3 dp): rejected with the field and the reason.
        let (field, _, why) = p.dp_violation(0.007).expect("7 mm must be rejected");
        assert!(field == "beta1_deg" && why.contains("slit"), "{field}: {why}");
    }

    #[test]
    fn sheet_blades_lie_on_the_camber_and_take_one_spacing_of_the_lattice() {
        let mut p = catalogue();
        p.blade_sheets = true;
        let dp = 0.006;
        let l = lat(dp);
        let pts = p.blade_sheet_points(dp);
        let camber = p.camber_table(dp);
        for q in &pts {
            let loc = p.local(*q);
            // On a camber surface (within a twentieth of a spacing of it), between the
            // shrouds' wetted faces.
            assert!(p.in_blade(&loc, 0.1 * dp, &camber) || loc.r <= p.r1() + 1e-9 || loc.r >= p.r2() - 1e-9, "{q:?} is off the camber");
            assert!(loc.z >= -1e-12 && loc.z <= p.width_at(loc.r) + 1e-12, "{q:?} is outside the passage");
        }
        // Neighbours along a blade's leading edge are at most dp apart, across and along it.
        let mut edge: Vec<[f64; 3]> = pts.iter().copied().filter(|q| (p.local(*q).r - p.r1()).abs() < 1e-9).collect();
        assert_eq!(edge.len() % p.blades, 0);
        edge.truncate(edge.len() / p.blades);
        assert!(edge.windows(2).all(|w| (w[1][2] - w[0][2]).abs() <= dp + 1e-12));
        // The lattice blades take about half the nodes of 2-layer ones (one spacing of the
        // camber's normal against two), and the shrouds' nodes are the same.
        let sheets = p.impeller_nodes(&l).len();
        p.blade_sheets = false;
        let two = p.impeller_nodes(&l).len();
        let shrouds = p.impeller_nodes(&l).iter().filter(|n| p.is_shroud(l.point(**n), dp)).count();
        let ratio = (sheets - shrouds) as f64 / (two - shrouds) as f64;
        assert!((ratio - 0.5).abs() < 0.1, "sheet blades take {ratio} of the 2-layer blades' nodes");
    }

    #[test]
    fn wetted_volume_matches_the_design() {
        // Volume of the wet nodes against the design volume of the passage, volute, channel
        // and pipes, within 3 % at 4 mm (lattice surface error).
        let p = catalogue();
        let dp = 0.004;
        let wet = p.wet_nodes(&lat(dp)).len() as f64 * dp.powi(3);
        let (re, r2, r3) = (0.5 * p.d_eye, 0.5 * p.d2, 0.5 * p.d3);
        let n = 2000;
        let passage: f64 = PI * re * re * p.b1
            + (0..n)
                .map(|i| {
                    let r = re + (r2 - re) * (i as f64 + 0.5) / n as f64;
                    2.0 * PI * r * p.width_at(r) * (r2 - re) / n as f64
                })
                .sum::<f64>();
        let w = p.throat_width;
        let ring = PI * (r3 * r3 - r2 * r2) * p.volute_width;
        // Spiral: integral over phi of (R^2 - r3^2)/2 times the width.
        let spiral: f64 = (0..n)
            .map(|i| {
                let phi = 2.0 * PI * (i as f64 + 0.5) / n as f64;
                let big = r3 + (p.tongue_thickness + w) * phi / (2.0 * PI);
                0.5 * (big * big - r3 * r3) * p.volute_width * 2.0 * PI / n as f64
            })
            .sum();
        let pipe_area = PI * 0.25 * p.d_discharge * p.d_discharge;
        let suction = PI * re * re * (p.suction_length - 0.0);
        let discharge = pipe_area * p.discharge_length;
        // Blades: Z bands `blade_layers dp` wide along the camber (length dr / sin beta).
        let (r1, prof) = (0.5 * p.d1, p.blade_profile());
        let blade_volume: f64 = (0..n)
            .map(|i| {
                let r = r1 + (r2 - r1) * (i as f64 + 0.5) / n as f64;
                p.blades as f64 * p.blade_layers as f64 * dp * p.width_at(r) * (r2 - r1) / n as f64 / prof.beta_at(r).sin()
            })
            .sum();
        // The diffuser's blended section (no closed form): midpoint quadrature of the channel
        // predicate over its length and a (u, zeta) box that holds both ends' sections.
        let (er, et) = p.tongue_frame();
        let (na, nu) = (100, 200);
        let (u_max, z_max) = (p.throat_width.max(p.d_discharge), 0.5 * p.volute_width.max(p.d_discharge));
        let (da, du, dz) = (p.diffuser_length / na as f64, u_max / nu as f64, 2.0 * z_max / nu as f64);
        let mut diffuser = 0.0;
        for i in 0..na {
            let a = (i as f64 + 0.5) * da;
            for j in 0..nu {
                let u = (j as f64 + 0.5) * du + p.r3() + p.tongue_thickness;
                for k in 0..nu {
                    let z = -z_max + (k as f64 + 0.5) * dz;
                    let q = [p.center[0] + a * et[0] + u * er[0], p.center[1] + a * et[1] + u * er[1], p.center[2] + z];
                    if p.in_discharge(q) {
                        diffuser += da * du * dz;
                    }
                }
            }
        }
        // Its section lies between the throat rectangle's and the pipe's areas.
        let (lo, hi) = (w * p.volute_width * p.diffuser_length, pipe_area * p.diffuser_length);
        assert!(diffuser > lo.min(hi) && diffuser < lo.max(hi), "diffuser {diffuser} outside [{lo}, {hi}]");
        let design = passage + ring + spiral + suction + discharge + diffuser - blade_volume;
        let rel = wet / design - 1.0;
        assert!(rel.abs() < 0.03, "wet {wet} against the design's {design}: {:+.2} %", 100.0 * rel);
    }
}
