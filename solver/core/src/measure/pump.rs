//! Pump performance from section and shaft readings: head, hydraulic and shaft power,
//! efficiency, and the Euler estimate of shaft power. One definition, used by the node (what it
//! publishes) and by the pump study case (what it compares with the catalogue).
//!
//! Definitions (SI; `G` is the standard gravity 9.81 m/s^2 *by definition of head*, used even
//! in a zero-gravity 2D plant, so that head stays the familiar "metres of water column"):
//! - head `H = (p_d - p_s) / (rho0 G) + (V_d^2 - V_s^2) / (2 G) + (z_d - z_s)`, with `p` the
//!   mean section pressures, `V` the mean normal velocities `Q / A`, `z` the section elevations;
//! - hydraulic power `P_h = rho0 G Q H` (Q: discharge flow);
//! - shaft power `P_s = -T omega` (T: torque of the fluid on the impeller about the shaft
//!   axis, negative when pumping, so P_s > 0 is power delivered to the fluid);
//! - efficiency `P_h / P_s` (NaN when `P_s <= 0`);
//! - Euler power `P_e = rho0 Q u2 c_u2` with `u2 = omega d2 / 2`, `c_m2 = Q / (pi d2 b)`,
//!   `c_u2 = u2 - c_m2 / tan(beta2)`: no inlet swirl, no slip (Gulich, *Centrifugal Pumps*,
//!   ch. 3), the estimate the paper used instead of a simulated torque.

use serde::{Deserialize, Serialize};

/// The `g` in the definition of head, `H = (p_d - p_s) / (rho g) + (v_d^2 - v_s^2) / (2 g) + dz`
/// (m/s^2): 9.81, the gravity of the pump scenes and of DualSPHysics's cases, so that a head
/// and the scene's hydrostatics use one `g`. Not standard gravity (9.80665): with it every
/// head would read 0.03 % above the same pressures' hydrostatic height in the scene.
pub const G_HEAD_DEFINITION: f64 = 9.81;

/// Impeller outlet data for the Euler estimate.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EulerGeometry {
    /// Outlet diameter d2 (m).
    pub d2: f64,
    /// Outlet width b2 (m).
    pub b: f64,
    /// Outlet blade angle beta2 from the tangential direction (degrees, 0 < beta2 < 180).
    pub beta2_deg: f64,
}

impl EulerGeometry {
    /// The first field outside its allowed range, as (field, value, allowed): d2 and b in
    /// (0, 1000] m, beta2 in (0, 180) degrees. Study and node files check it on load.
    pub fn violation(&self) -> Option<(&'static str, f64, String)> {
        for (field, v) in [("d2", self.d2), ("b", self.b)] {
            if let Some(allowed) = crate::validate::range_violation(v, 0.0, 1e3, true) {
                return Some((field, v, allowed));
            }
        }
        if !(self.beta2_deg > 0.0 && self.beta2_deg < 180.0) {
            return Some(("beta2_deg", self.beta2_deg, "must be in (0, 180)".into()));
        }
        None
    }

    /// Euler shaft power (W) at discharge flow `q` (m^3/s) and shaft speed `omega` (rad/s).
    pub fn power(&self, rho0: f64, q: f64, omega: f64) -> f64 {
        let u2 = omega * self.d2 / 2.0;
        let cm2 = q / (std::f64::consts::PI * self.d2 * self.b);
        let cu2 = u2 - cm2 / self.beta2_deg.to_radians().tan();
        rho0 * q * u2 * cu2
    }
}

/// What one sample of a pump plant reads (3D values: 2D ones already times the depth).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PumpReading {
    /// Suction and discharge mean pressures (Pa, same reference).
    pub p_suction: f64,
    pub p_discharge: f64,
    /// Suction and discharge mean normal velocities (m/s).
    pub v_suction: f64,
    pub v_discharge: f64,
    /// Discharge flow rate (m^3/s).
    pub q_discharge: f64,
    /// Torque of the fluid on the impeller about the shaft axis (N m).
    pub torque: f64,
    /// Shaft speed (rad/s).
    pub omega: f64,
    /// Elevation of the discharge flange above the suction flange (m).
    pub dz: f64,
}

/// The derived quantities of one reading.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PumpPoint {
    /// Head (m).
    pub head: f64,
    /// Hydraulic power (W).
    pub hydraulic_power: f64,
    /// Shaft power from the simulated torque (W).
    pub shaft_power: f64,
    /// Hydraulic over shaft power (-), NaN when no power goes in.
    pub efficiency: f64,
    /// Euler estimate of shaft power (W), NaN without outlet geometry.
    pub euler_power: f64,
}

impl PumpReading {
    /// Head, powers and efficiency (see the module doc).
    pub fn point(&self, rho0: f64, euler: Option<&EulerGeometry>) -> PumpPoint {
        let head = (self.p_discharge - self.p_suction) / (rho0 * G_HEAD_DEFINITION)
            + (self.v_discharge * self.v_discharge - self.v_suction * self.v_suction) / (2.0 * G_HEAD_DEFINITION)
            + self.dz;
        let hydraulic_power = rho0 * G_HEAD_DEFINITION * self.q_discharge * head;
        let shaft_power = -self.torque * self.omega;
        let efficiency = if shaft_power > 0.0 { hydraulic_power / shaft_power } else { f64::NAN };
        let euler_power = euler.map_or(f64::NAN, |e| e.power(rho0, self.q_discharge, self.omega));
        PumpPoint { head, hydraulic_power, shaft_power, efficiency, euler_power }
    }
}

/// Mean and standard deviation of a series (NaN entries skipped; NaN when none is left).
pub fn mean_sd(v: impl IntoIterator<Item = f64>) -> (f64, f64) {
    let x: Vec<f64> = v.into_iter().filter(|x| x.is_finite()).collect();
    if x.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    let var = x.iter().map(|a| (a - m) * (a - m)).sum::<f64>() / n;
    (m, var.sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Head from a pressure rise of rho G H is H; hydraulic power rho G Q H (13.2 kW at
    /// 143.03 m3/h and 33.865 m); shaft power from the torque; efficiency their ratio.
    #[test]
    fn head_power_efficiency_at_the_catalogue_point() {
        let omega = 1450.0 * 2.0 * std::f64::consts::PI / 60.0;
        let q = 143.03 / 3600.0;
        let r = PumpReading {
            p_suction: 1.0e5,
            p_discharge: 1.0e5 + 1000.0 * G_HEAD_DEFINITION * 33.865,
            v_suction: 2.0,
            v_discharge: 2.0,
            q_discharge: q,
            torque: -17370.0 / omega,
            omega,
            dz: 0.0,
        };
        let p = r.point(1000.0, None);
        assert!((p.head - 33.865).abs() < 1e-9);
        assert!((p.hydraulic_power - 1000.0 * G_HEAD_DEFINITION * q * 33.865).abs() < 1e-6);
        assert!((p.shaft_power - 17370.0).abs() < 1e-6);
        assert!((p.efficiency - p.hydraulic_power / 17370.0).abs() < 1e-12);
        assert!(p.euler_power.is_nan());
        // Velocity head and elevation enter with their signs.
        let r2 = PumpReading { v_discharge: 4.0, dz: 0.5, ..r };
        assert!((r2.point(1000.0, None).head - (33.865 + (16.0 - 4.0) / (2.0 * G_HEAD_DEFINITION) + 0.5)).abs() < 1e-9);
    }

    /// Euler's equation for the catalogue impeller at the catalogue point: u2 = 24.22 m/s,
    /// c_m2 = Q / (pi d2 b) = 2.085 m/s, c_u2 = u2 - c_m2 / tan 22 deg = 19.06 m/s,
    /// P = rho Q u2 c_u2 = 18.3 kW.
    #[test]
    fn euler_power_of_the_catalogue_impeller() {
        let e = EulerGeometry { d2: 0.319, b: 0.019, beta2_deg: 22.0 };
        let omega = 1450.0 * 2.0 * std::f64::consts::PI / 60.0;
        let p = e.power(1000.0, 143.03 / 3600.0, omega);
        let u2: f64 = omega * 0.319 / 2.0;
        let cm2 = 143.03 / 3600.0 / (std::f64::consts::PI * 0.319 * 0.019);
        let expect = 1000.0 * 143.03 / 3600.0 * u2 * (u2 - cm2 / 22f64.to_radians().tan());
        assert!((p - expect).abs() < 1e-6);
        assert!((p / 1000.0 - 18.3).abs() < 0.1, "{p}");
    }

    #[test]
    fn mean_sd_skips_nan() {
        let (m, s) = mean_sd([1.0, f64::NAN, 3.0]);
        assert_eq!((m, s), (2.0, 1.0));
        assert!(mean_sd([f64::NAN]).0.is_nan());
    }
}
