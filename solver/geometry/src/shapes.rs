//! Primitive shapes as signed distance functions, sampled on the particle lattice.
//!
//! All particles of a scene sit on one lattice `origin + dp (i, j, k)` (k = 0 and z = 0 in 2D),
//! as in DualSPHysics's GenCase: boundaries are generated first, then fluid fills the lattice
//! nodes inside its region that no boundary particle occupies.

use serde::{Deserialize, Serialize};

use pumpsph_core::math::{cross3, dot3};

/// A primitive shape. Distances are in metres; `sdf < 0` inside.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum Shape {
    /// Axis-aligned box `[lo, hi]`.
    Box {
        /// Lower corner (m).
        lo: [f64; 3],
        /// Upper corner (m).
        hi: [f64; 3],
    },
    /// Solid cylinder from `base` along `axis` for `length`, of `radius` (in 2D: a disc of that
    /// radius around `base`; axis and length are ignored).
    Cylinder {
        /// Centre of the base (m).
        base: [f64; 3],
        /// Axis direction (any length).
        #[serde(default = "z_axis")]
        axis: [f64; 3],
        /// Radius (m).
        radius: f64,
        /// Length along the axis (m).
        #[serde(default)]
        length: f64,
    },
    /// Annulus (hollow cylinder) between `inner` and `outer` radius.
    Annulus {
        /// Centre of the base (m).
        base: [f64; 3],
        /// Axis direction.
        #[serde(default = "z_axis")]
        axis: [f64; 3],
        /// Inner radius (m).
        inner: f64,
        /// Outer radius (m).
        outer: f64,
        /// Length along the axis (m).
        #[serde(default)]
        length: f64,
    },
    /// Sphere (a disc in 2D).
    Sphere {
        /// Centre (m).
        center: [f64; 3],
        /// Radius (m).
        radius: f64,
    },
}

fn z_axis() -> [f64; 3] {
    [0.0, 0.0, 1.0]
}

fn normalise(a: [f64; 3]) -> [f64; 3] {
    let n = dot3(a, a).sqrt();
    if n > 0.0 {
        [a[0] / n, a[1] / n, a[2] / n]
    } else {
        [0.0, 0.0, 1.0]
    }
}

impl Shape {
    /// Signed distance from `p` (m), negative inside; exact for boxes, spheres and the radial
    /// part of cylinders, a bound elsewhere. In 2D (`dim == 2`) cylinders and annuli are
    /// discs/rings in the x-y plane.
    pub fn sdf(&self, p: [f64; 3], dim: usize) -> f64 {
        match *self {
            Shape::Box { lo, hi } => {
                let mut outside = 0.0f64;
                let mut inside = f64::NEG_INFINITY;
                for k in 0..dim {
                    let c = 0.5 * (lo[k] + hi[k]);
                    let e = 0.5 * (hi[k] - lo[k]);
                    let d = (p[k] - c).abs() - e;
                    outside += d.max(0.0).powi(2);
                    inside = inside.max(d);
                }
                if inside > 0.0 {
                    outside.sqrt()
                } else {
                    inside
                }
            }
            Shape::Sphere { center, radius } => {
                let mut s = 0.0;
                for k in 0..dim {
                    s += (p[k] - center[k]).powi(2);
                }
                s.sqrt() - radius
            }
            Shape::Cylinder { base, axis, radius, length } => {
                let (radial, axial) = cyl_coords(p, base, axis, dim);
                let dr = radial - radius;
                if dim == 2 {
                    return dr;
                }
                let da = (axial - 0.5 * length).abs() - 0.5 * length;
                combine(dr, da)
            }
            Shape::Annulus { base, axis, inner, outer, length } => {
                let (radial, axial) = cyl_coords(p, base, axis, dim);
                let mid = 0.5 * (inner + outer);
                let dr = (radial - mid).abs() - 0.5 * (outer - inner);
                if dim == 2 {
                    return dr;
                }
                let da = (axial - 0.5 * length).abs() - 0.5 * length;
                combine(dr, da)
            }
        }
    }

    /// Axis-aligned bounding box (m).
    pub fn bounds(&self, dim: usize) -> ([f64; 3], [f64; 3]) {
        let (mut lo, mut hi) = match *self {
            Shape::Box { lo, hi } => (lo, hi),
            Shape::Sphere { center, radius } => (
                [center[0] - radius, center[1] - radius, center[2] - radius],
                [center[0] + radius, center[1] + radius, center[2] + radius],
            ),
            Shape::Cylinder { base, axis, radius: r, length } | Shape::Annulus { base, axis, outer: r, length, .. } => {
                let a = normalise(axis);
                let top = [base[0] + a[0] * length, base[1] + a[1] * length, base[2] + a[2] * length];
                let mut lo = [0.0; 3];
                let mut hi = [0.0; 3];
                for k in 0..3 {
                    lo[k] = base[k].min(top[k]) - r;
                    hi[k] = base[k].max(top[k]) + r;
                }
                (lo, hi)
            }
        };
        if dim == 2 {
            lo[2] = 0.0;
            hi[2] = 0.0;
        }
        (lo, hi)
    }
}

fn combine(dr: f64, da: f64) -> f64 {
    if dr > 0.0 && da > 0.0 {
        (dr * dr + da * da).sqrt()
    } else {
        dr.max(da)
    }
}

/// Radial distance from the axis and coordinate along it.
fn cyl_coords(p: [f64; 3], base: [f64; 3], axis: [f64; 3], dim: usize) -> (f64, f64) {
    if dim == 2 {
        let dx = p[0] - base[0];
        let dy = p[1] - base[1];
        return ((dx * dx + dy * dy).sqrt(), 0.0);
    }
    let a = normalise(axis);
    let d = [p[0] - base[0], p[1] - base[1], p[2] - base[2]];
    let axial = dot3(d, a);
    let c = cross3(d, a);
    (dot3(c, c).sqrt(), axial)
}

/// The particle lattice: nodes at `origin + dp (i, j, k)`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Lattice {
    /// Node (0, 0, 0) (m).
    pub origin: [f64; 3],
    /// Spacing (m).
    pub dp: f64,
    /// 2 or 3.
    pub dim: usize,
}

impl Lattice {
    /// Position of node `n`.
    pub fn point(&self, n: [i64; 3]) -> [f64; 3] {
        let mut p = [0.0; 3];
        for k in 0..self.dim {
            p[k] = self.origin[k] + self.dp * n[k] as f64;
        }
        p
    }

    /// Nearest node of a point.
    pub fn node(&self, p: [f64; 3]) -> [i64; 3] {
        let mut n = [0i64; 3];
        for k in 0..self.dim {
            n[k] = ((p[k] - self.origin[k]) / self.dp).round() as i64;
        }
        n
    }

    /// Index range of nodes covering the box `[lo, hi]` (inclusive), widened by `pad` m.
    pub fn range(&self, lo: [f64; 3], hi: [f64; 3], pad: f64) -> ([i64; 3], [i64; 3]) {
        let mut a = [0i64; 3];
        let mut b = [0i64; 3];
        for k in 0..self.dim {
            a[k] = ((lo[k] - pad - self.origin[k]) / self.dp).floor() as i64;
            b[k] = ((hi[k] + pad - self.origin[k]) / self.dp).ceil() as i64;
        }
        (a, b)
    }

    /// All nodes in the inclusive index box for which `keep(node, point)` holds, in
    /// lexicographic (z, y, x) order.
    pub fn select(&self, a: [i64; 3], b: [i64; 3], mut keep: impl FnMut([f64; 3]) -> bool) -> Vec<[i64; 3]> {
        let mut out = Vec::new();
        for k in a[2]..=b[2] {
            for j in a[1]..=b[1] {
                for i in a[0]..=b[0] {
                    let n = [i, j, k];
                    if keep(self.point(n)) {
                        out.push(n);
                    }
                }
            }
        }
        out
    }
}

/// A region: a union of shapes minus another union, optionally as a shell.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Region {
    /// Shapes whose union is the region.
    pub shapes: Vec<Shape>,
    /// Shapes removed from it.
    #[serde(default)]
    pub minus: Vec<Shape>,
}

impl Region {
    /// Signed distance of the region (union minus union), a bound suitable for banding.
    pub fn sdf(&self, p: [f64; 3], dim: usize) -> f64 {
        let u = self.shapes.iter().map(|s| s.sdf(p, dim)).fold(f64::INFINITY, f64::min);
        let m = self.minus.iter().map(|s| s.sdf(p, dim)).fold(f64::INFINITY, f64::min);
        u.max(-m)
    }

    /// Bounding box of the union (m).
    pub fn bounds(&self, dim: usize) -> ([f64; 3], [f64; 3]) {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for s in &self.shapes {
            let (a, b) = s.bounds(dim);
            for k in 0..3 {
                lo[k] = lo[k].min(a[k]);
                hi[k] = hi[k].max(b[k]);
            }
        }
        (lo, hi)
    }

    /// Lattice nodes inside the region (solid fill). Nodes on the surface count as inside
    /// (tolerance 1e-6 dp), so a box `[0, 0.4]` sampled at dp = 0.1 has 5 nodes per axis.
    pub fn fill(&self, lat: &Lattice) -> Vec<[i64; 3]> {
        let (lo, hi) = self.bounds(lat.dim);
        if !lo.iter().chain(&hi).take(lat.dim).all(|x| x.is_finite()) {
            return Vec::new();
        }
        let (a, b) = lat.range(lo, hi, 0.0);
        let tol = 1e-6 * lat.dp;
        lat.select(a, b, |p| self.sdf(p, lat.dim) <= tol)
    }

    /// Lattice nodes of a wall `layers` particles thick just inside the region's surface:
    /// `-layers dp < sdf <= 0`.
    pub fn shell(&self, lat: &Lattice, layers: usize) -> Vec<[i64; 3]> {
        let (lo, hi) = self.bounds(lat.dim);
        let (a, b) = lat.range(lo, hi, 0.0);
        let tol = 1e-6 * lat.dp;
        let t = layers as f64 * lat.dp - tol;
        lat.select(a, b, |p| {
            let d = self.sdf(p, lat.dim);
            d <= tol && d > -t
        })
    }
}

/// The walls of a box-shaped tank: nodes of `[lo, hi]` within `layers` nodes of each face that
/// is not listed in `open` (`"-x"`, `"+x"`, `"-y"`, `"+y"`, `"-z"`, `"+z"`). With `outside`,
/// the `layers` nodes beyond each closed face instead (corners and edges filled), so that the
/// box itself is left to the fluid: its shapes then fill the tank as given, whatever the
/// spacing and the number of layers.
pub fn tank_walls(lat: &Lattice, lo: [f64; 3], hi: [f64; 3], layers: usize, open: &[String], outside: bool) -> Vec<[i64; 3]> {
    let tol = 1e-6 * lat.dp;
    let names = [["-x", "+x"], ["-y", "+y"], ["-z", "+z"]];
    if outside {
        // Closed faces move out by `layers` spacings; a node of that larger box is a wall node
        // if it lies outside `[lo, hi]` (the fluid keeps the nodes on the faces).
        let t = layers as f64 * lat.dp + tol;
        let (mut elo, mut ehi) = (lo, hi);
        for k in 0..lat.dim {
            if !open.iter().any(|o| o == names[k][0]) {
                elo[k] -= t;
            }
            if !open.iter().any(|o| o == names[k][1]) {
                ehi[k] += t;
            }
        }
        let (a, b) = lat.range(elo, ehi, 0.0);
        return lat.select(a, b, |p| {
            let in_larger = (0..lat.dim).all(|k| p[k] >= elo[k] && p[k] <= ehi[k]);
            let in_box = (0..lat.dim).all(|k| p[k] >= lo[k] - tol && p[k] <= hi[k] + tol);
            in_larger && !in_box
        });
    }
    let (a, b) = lat.range(lo, hi, 0.0);
    let t = layers as f64 * lat.dp - tol;
    lat.select(a, b, |p| {
        let mut inside = true;
        let mut near_closed_face = false;
        for k in 0..lat.dim {
            if p[k] < lo[k] - tol || p[k] > hi[k] + tol {
                inside = false;
            }
            let closed_lo = !open.iter().any(|o| o == names[k][0]);
            let closed_hi = !open.iter().any(|o| o == names[k][1]);
            if (closed_lo && p[k] - lo[k] < t) || (closed_hi && hi[k] - p[k] < t) {
                near_closed_face = true;
            }
        }
        inside && near_closed_face
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_fill_counts_nodes_inclusively() {
        let lat = Lattice { origin: [0.0; 3], dp: 0.1, dim: 3 };
        let r = Region { shapes: vec![Shape::Box { lo: [0.0; 3], hi: [0.4, 0.2, 0.1] }], minus: vec![] };
        assert_eq!(r.fill(&lat).len(), 5 * 3 * 2);
    }

    #[test]
    fn cylinder_fill_volume_matches_analytic() {
        let lat = Lattice { origin: [0.0; 3], dp: 0.01, dim: 3 };
        let r = Region {
            shapes: vec![Shape::Cylinder { base: [0.0, 0.0, 0.0], axis: [1.0, 1.0, 0.0], radius: 0.1, length: 0.3 }],
            minus: vec![Shape::Sphere { center: [0.0; 3], radius: 0.05 }],
        };
        let n = r.fill(&lat).len() as f64;
        let v = std::f64::consts::PI * 0.01 * 0.3 - 0.5 * 4.0 / 3.0 * std::f64::consts::PI * 0.05f64.powi(3);
        let vol = n * 1e-6;
        assert!((vol - v).abs() / v < 0.03, "{vol} vs {v}");
    }

    #[test]
    fn annulus_2d_area_matches_analytic() {
        let lat = Lattice { origin: [0.0; 3], dp: 0.002, dim: 2 };
        let r = Region {
            shapes: vec![Shape::Annulus { base: [0.0; 3], axis: [0.0, 0.0, 1.0], inner: 0.05, outer: 0.1, length: 0.0 }],
            minus: vec![],
        };
        let a = r.fill(&lat).len() as f64 * 4e-6;
        let expect = std::f64::consts::PI * (0.01 - 0.0025);
        assert!((a - expect).abs() / expect < 0.02, "{a} vs {expect}");
    }

    #[test]
    fn tank_with_open_top_has_no_lid() {
        let lat = Lattice { origin: [0.0; 3], dp: 0.1, dim: 2 };
        let w = tank_walls(&lat, [0.0; 3], [1.0, 0.5, 0.0], 1, &["+y".to_string()], false);
        // Floor 11 nodes + two side walls of 5 nodes above the floor.
        assert_eq!(w.len(), 11 + 2 * 5);
        assert!(w.iter().all(|n| n[1] < 5 || n[0] == 0 || n[0] == 10));
    }

    #[test]
    fn outside_walls_leave_the_whole_box_to_the_fluid() {
        // Nodes at (i + 1/2) dp: the box [0, 1] x [0, 0.5] holds 10 x 5 of them.
        let lat = Lattice { origin: [0.05, 0.05, 0.0], dp: 0.1, dim: 2 };
        let w = tank_walls(&lat, [0.0; 3], [1.0, 0.5, 0.0], 3, &["+y".to_string()], true);
        let pts: Vec<[f64; 3]> = w.iter().map(|n| lat.point(*n)).collect();
        assert!(pts.iter().all(|p| !(p[0] > 0.0 && p[0] < 1.0 && p[1] > 0.0 && p[1] < 0.5)), "a wall node inside the box");
        // Floor: 3 layers under the box and its two side walls (16 columns: 10 + 2 x 3); side
        // walls: 3 columns each beside the box's 5 rows, none above the open top.
        assert_eq!(w.len(), 16 * 3 + 2 * 3 * 5);
        assert!(pts.iter().all(|p| p[1] < 0.5 && p[0] > -0.31 && p[0] < 1.31 && p[1] > -0.31));
        // The layers nearest the box are half a spacing from its faces: the walls' surface is the box's.
        let near = |f: &dyn Fn(&[f64; 3]) -> f64| pts.iter().map(f).fold(f64::INFINITY, f64::min);
        assert!((near(&|p| (p[1] - 0.0).abs()) - 0.05).abs() < 1e-9);
        assert!((near(&|p| (p[0] - 1.0).abs()) - 0.05).abs() < 1e-9);
    }
}
