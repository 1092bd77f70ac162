//! Dam break onto a wet bed: the shallow-water solution of Stoker (1957).
//!
//! Still water of depth `h0` behind a gate at `x = 0` and `h1 < h0` ahead of it; at `t = 0` the
//! gate vanishes. The solution is self-similar in `xi = x / t`:
//!
//! ```text
//! xi < -c0                 h = h0, u = 0                         (undisturbed reservoir)
//! -c0 <= xi <= u2 - c2     h = (2 c0 - xi)^2 / (9 g)             (rarefaction fan)
//!                          u = 2 (c0 + xi) / 3
//! u2 - c2 < xi < S         h = h2, u = u2                        (the plateau behind the bore)
//! xi > S                   h = h1, u = 0                         (undisturbed bed)
//! ```
//! with `c = sqrt(g h)`. The plateau is where the rarefaction's Riemann invariant
//! `u2 + 2 c2 = 2 c0` meets the bore's Rankine-Hugoniot conditions (mass and momentum):
//! `S = sqrt(g h2 (h2 + h1) / (2 h1))`, `u2 = S (1 - h1 / h2)`.
//!
//! For the Yeh & Petroff tank (h0 = 0.3 m, h1 = 0.01 m) the bore runs at 1.889 m/s with a
//! plateau 80.4 mm deep: it reaches the column face, 0.5 m from the gate, 0.265 s after release.
//!
//! Reference: J.J. Stoker (1957), *Water Waves*, Interscience, ch. 10.8; the same solution is
//! the standard check of shallow-water codes (e.g. Delestre et al. 2013, SWASHES, Int. J.
//! Numer. Meth. Fluids 72:269-300, section 4.1.1).

/// The wet-bed dam-break solution for one pair of depths.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stoker {
    /// Reservoir depth (m).
    pub h0: f64,
    /// Downstream bed depth (m).
    pub h1: f64,
    /// Gravity (m/s^2).
    pub g: f64,
    /// Plateau depth behind the bore (m).
    pub h2: f64,
    /// Plateau velocity (m/s).
    pub u2: f64,
    /// Bore speed (m/s).
    pub bore_speed: f64,
}

impl Stoker {
    /// Solve for the plateau; `None` unless `0 < h1 < h0` and `g > 0`.
    pub fn new(h0: f64, h1: f64, g: f64) -> Option<Self> {
        if !(h1 > 0.0 && h1 < h0 && g > 0.0 && h0.is_finite()) {
            return None;
        }
        let c0 = (g * h0).sqrt();
        let bore = |h2: f64| (g * h2 * (h2 + h1) / (2.0 * h1)).sqrt();
        // Residual of the Riemann invariant across the fan: increasing in h2, negative just
        // above h1 (no bore yet, fan velocity 2(c0 - c1) > 0) and positive at h0.
        let f = |h2: f64| bore(h2) * (1.0 - h1 / h2) + 2.0 * (g * h2).sqrt() - 2.0 * c0;
        let (mut lo, mut hi) = (h1, h0);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if f(mid) > 0.0 {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        let h2 = 0.5 * (lo + hi);
        let s = bore(h2);
        Some(Stoker { h0, h1, g, h2, u2: s * (1.0 - h1 / h2), bore_speed: s })
    }

    /// Depth and velocity at `x` (m from the gate, positive downstream) and `t > 0` (s).
    pub fn state(&self, x: f64, t: f64) -> (f64, f64) {
        let xi = x / t;
        let c0 = (self.g * self.h0).sqrt();
        let c2 = (self.g * self.h2).sqrt();
        if xi <= -c0 {
            (self.h0, 0.0)
        } else if xi <= self.u2 - c2 {
            ((2.0 * c0 - xi).powi(2) / (9.0 * self.g), 2.0 * (c0 + xi) / 3.0)
        } else if xi < self.bore_speed {
            (self.h2, self.u2)
        } else {
            (self.h1, 0.0)
        }
    }

    /// The plateau's extent at time `t`: from the fan's tail to the bore (m from the gate).
    pub fn plateau(&self, t: f64) -> (f64, f64) {
        ((self.u2 - (self.g * self.h2).sqrt()) * t, self.bore_speed * t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn yeh_petroff_depths_give_the_documented_bore() {
        let s = Stoker::new(0.3, 0.01, 9.81).expect("solution");
        assert!((s.bore_speed - 1.889).abs() < 1e-3, "{s:?}");
        assert!((s.h2 - 0.0804).abs() < 1e-4, "{s:?}");
        assert!((0.5 / s.bore_speed - 0.265).abs() < 1e-3);
    }

    #[test]
    fn bore_conserves_mass_and_momentum_and_the_fan_is_continuous() {
        for (h0, h1) in [(0.3, 0.01), (1.0, 0.1), (1.0, 0.5), (2.0, 0.001)] {
            let s = Stoker::new(h0, h1, 9.81).expect("solution");
            let g = s.g;
            // Rankine-Hugoniot in the bore's frame: mass h (u - S), momentum h (u - S)^2 + g h^2 / 2.
            let (m2, m1) = (s.h2 * (s.u2 - s.bore_speed), s.h1 * (0.0 - s.bore_speed));
            assert!((m2 - m1).abs() < 1e-9 * m1.abs(), "mass {m2} {m1}");
            let mom = |h: f64, w: f64| h * w * w + 0.5 * g * h * h;
            let (p2, p1) = (mom(s.h2, s.u2 - s.bore_speed), mom(s.h1, -s.bore_speed));
            assert!((p2 - p1).abs() < 1e-9 * p1, "momentum {p2} {p1}");
            // The fan meets the plateau continuously, and the volume is conserved at t = 1 s.
            let (x_tail, x_bore) = s.plateau(1.0);
            let fan = s.state(x_tail - 1e-9, 1.0);
            assert!((fan.0 - s.h2).abs() < 1e-6 * h0 && (fan.1 - s.u2).abs() < 1e-6, "{fan:?} {s:?}");
            let c0 = (g * h0).sqrt();
            let n = 200_000;
            let (a, b) = (-c0 * 1.01, x_bore * 1.01);
            let dx = (b - a) / n as f64;
            let gained: f64 = (0..n)
                .map(|i| {
                    let x = a + (i as f64 + 0.5) * dx;
                    s.state(x, 1.0).0 - if x < 0.0 { h0 } else { h1 }
                })
                .sum::<f64>()
                * dx;
            assert!(gained.abs() < 1e-4 * h0 * c0, "volume change {gained} for {h0}/{h1}");
        }
    }

    #[test]
    fn rejects_depths_without_a_bore() {
        assert!(Stoker::new(0.3, 0.0, 9.81).is_none());
        assert!(Stoker::new(0.3, 0.3, 9.81).is_none());
        assert!(Stoker::new(0.3, 0.01, 0.0).is_none());
    }
}
