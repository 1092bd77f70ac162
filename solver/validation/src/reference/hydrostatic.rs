//! Hydrostatic pressure and the matching weakly-compressible (Tait) density field.
//!
//! Tait equation of state (Monaghan 1994; Batchelor 1967), as used by DualSPHysics and
//! `docs/method.md`: `p = B [ (rho/rho0)^gamma - 1 ]`, `B = c0^2 rho0 / gamma`.
//! Vertical coordinate `z` [m] upward, free surface at `z = h` [m], `g` = magnitude of gravity
//! [m/s^2] (> 0), densities [kg/m^3], pressures [Pa], sound speed `c0` [m/s].

/// Tait stiffness `B = c0^2 rho0 / gamma` [Pa].
pub fn tait_b_coefficient(c0: f64, rho0: f64, gamma: f64) -> f64 {
    c0 * c0 * rho0 / gamma
}

/// Tait pressure `p = B [ (rho/rho0)^gamma - 1 ]`.
pub fn tait_pressure(rho: f64, rho0: f64, b: f64, gamma: f64) -> f64 {
    b * ((rho / rho0).powf(gamma) - 1.0)
}

/// Inverse of [`tait_pressure`]: `rho = rho0 (1 + p/B)^(1/gamma)`.
pub fn tait_density_from_pressure(p: f64, rho0: f64, b: f64, gamma: f64) -> f64 {
    rho0 * (1.0 + p / b).powf(1.0 / gamma)
}

/// Hydrostatic pressure of an incompressible column, `p = rho g (h - z)`, zero above the
/// free surface (`z > h`).
pub fn hydrostatic_pressure(z: f64, h: f64, rho: f64, g: f64) -> f64 {
    if z >= h {
        0.0
    } else {
        rho * g * (h - z)
    }
}

/// Tait-consistent initial density (the usual DualSPHysics initialisation):
/// `rho(z) = rho0 (1 + rho0 g (h - z) / B)^(1/gamma)`, `B = c0^2 rho0 / gamma`,
/// so that `tait_pressure(rho(z)) = rho0 g (h - z)` exactly. `rho0` above the surface.
///
/// This uses `rho0` in the weight of the column; the exactly self-consistent compressible
/// column (`dp/dz = -rho(z) g`) is [`hydrostatic_density_tait_exact`]; they differ at
/// O((rho0 g h / B)^2), i.e. below 1e-4 relative for the usual c0 >= 10 sqrt(g h).
pub fn hydrostatic_density_tait(z: f64, h: f64, rho0: f64, g: f64, c0: f64, gamma: f64) -> f64 {
    let b = tait_b_coefficient(c0, rho0, gamma);
    tait_density_from_pressure(hydrostatic_pressure(z, h, rho0, g), rho0, b, gamma)
}

/// Density of a compressible Tait column in exact hydrostatic balance `dp/dz = -rho g`,
/// `p(h) = 0`. Integrating `dp / (1 + p/B)^(1/gamma) = -rho0 g dz` gives
/// `rho(z) = rho0 [1 + (gamma - 1)/gamma * rho0 g (h - z) / B]^(1/(gamma - 1))` (gamma > 1).
pub fn hydrostatic_density_tait_exact(
    z: f64,
    h: f64,
    rho0: f64,
    g: f64,
    c0: f64,
    gamma: f64,
) -> f64 {
    if z >= h {
        return rho0;
    }
    let b = tait_b_coefficient(c0, rho0, gamma);
    rho0 * (1.0 + (gamma - 1.0) / gamma * rho0 * g * (h - z) / b).powf(1.0 / (gamma - 1.0))
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    const RHO0: f64 = 1000.0;
    const G: f64 = 9.81;
    const GAMMA: f64 = 7.0;
    const H: f64 = 0.3;

    fn c0() -> f64 {
        10.0 * (G * H).sqrt() * 2.0 // 20 sqrt(gH): typical 10-20x the max flow speed
    }

    #[test]
    fn pressure_is_linear_in_depth_and_zero_above_surface() {
        assert_eq!(hydrostatic_pressure(H, H, RHO0, G), 0.0);
        assert_eq!(hydrostatic_pressure(H + 0.1, H, RHO0, G), 0.0);
        assert!((hydrostatic_pressure(0.0, H, RHO0, G) - 2943.0).abs() < 1e-9);
        assert!((hydrostatic_pressure(0.1, H, RHO0, G) - RHO0 * G * 0.2).abs() < 1e-9);
    }

    #[test]
    fn tait_density_reproduces_hydrostatic_pressure() {
        let b = tait_b_coefficient(c0(), RHO0, GAMMA);
        for i in 0..=30 {
            let z = H * i as f64 / 30.0;
            let rho = hydrostatic_density_tait(z, H, RHO0, G, c0(), GAMMA);
            let p = tait_pressure(rho, RHO0, b, GAMMA);
            assert!(
                (p - RHO0 * G * (H - z)).abs() < 1e-9 * RHO0 * G * H,
                "z={z}"
            );
            assert!(rho >= RHO0);
        }
        assert_eq!(hydrostatic_density_tait(H, H, RHO0, G, c0(), GAMMA), RHO0);
    }

    #[test]
    fn density_rises_with_depth_but_stays_within_one_percent() {
        let mut prev = RHO0;
        for i in (0..30).rev() {
            let z = H * i as f64 / 30.0;
            let rho = hydrostatic_density_tait(z, H, RHO0, G, c0(), GAMMA);
            assert!(rho > prev);
            prev = rho;
        }
        assert!((prev - RHO0) / RHO0 < 0.01);
    }

    #[test]
    fn b_coefficient_and_inverse() {
        let b = tait_b_coefficient(20.0, RHO0, GAMMA);
        assert!((b - 400.0 * 1000.0 / 7.0).abs() < 1e-9);
        let rho = tait_density_from_pressure(1234.0, RHO0, b, GAMMA);
        assert!((tait_pressure(rho, RHO0, b, GAMMA) - 1234.0).abs() < 1e-9);
    }

    #[test]
    fn exact_column_satisfies_dp_dz_and_is_close_to_linearised_one() {
        let c0 = c0();
        let b = tait_b_coefficient(c0, RHO0, GAMMA);
        let dz = 1e-5;
        for i in 1..30 {
            let z = H * i as f64 / 30.0;
            let p = |z: f64| {
                tait_pressure(
                    hydrostatic_density_tait_exact(z, H, RHO0, G, c0, GAMMA),
                    RHO0,
                    b,
                    GAMMA,
                )
            };
            let dpdz = (p(z + dz) - p(z - dz)) / (2.0 * dz);
            let rho = hydrostatic_density_tait_exact(z, H, RHO0, G, c0, GAMMA);
            assert!((dpdz + rho * G).abs() < 1e-5 * rho * G, "z={z}");
            let lin = hydrostatic_density_tait(z, H, RHO0, G, c0, GAMMA);
            assert!((rho - lin).abs() / RHO0 < 1e-5);
        }
    }
}
