//! Start-up plane Poiseuille and Couette flow: series solutions of Morris, Fox & Zhu (1997),
//! "Modeling low Reynolds number incompressible flows using SPH", J. Comput. Phys. 136,
//! 214-226, doi:10.1006/jcph.1997.5776, Sec. 5.
//!
//! Plates at `y = 0` and `y = l`, periodic in x, fluid at rest for `t < 0`, kinematic
//! viscosity `nu`. All quantities SI: `y, l` [m], `t` [s], `nu` [m^2/s], `f` [m/s^2],
//! `v0` [m/s]; results [m/s]. Signs follow the convention "flow along +x for `f > 0`"
//! (Morris writes the same solution with the opposite sign of the series).
//!
//! Convergence: Poiseuille terms fall like `1/(2n+1)^3`, Couette terms only like `1/n` (at
//! small `t`), so prefer the `*_converged` variants, which stop once the term bound (the term
//! without its `sin` factor) drops below [`SERIES_REL_TOL`] times the steady velocity scale,
//! or after [`SERIES_MAX_TERMS`] terms.

use std::f64::consts::PI;

/// Relative size of the last term kept by the `*_converged` functions.
pub const SERIES_REL_TOL: f64 = 1e-12;
/// Hard cap on terms summed by the `*_converged` functions.
pub const SERIES_MAX_TERMS: usize = 1_000_000;

/// Steady Poiseuille profile `u = f/(2 nu) y (l - y)`.
pub fn poiseuille_steady(y: f64, l: f64, nu: f64, f: f64) -> f64 {
    f / (2.0 * nu) * y * (l - y)
}

/// Steady Poiseuille centre-line velocity `u_max = f l^2 / (8 nu)`.
pub fn poiseuille_steady_max(l: f64, nu: f64, f: f64) -> f64 {
    f * l * l / (8.0 * nu)
}

/// Steady Poiseuille mean (bulk) velocity `f l^2 / (12 nu)`.
pub fn poiseuille_steady_mean(l: f64, nu: f64, f: f64) -> f64 {
    f * l * l / (12.0 * nu)
}

/// Steady Couette profile `u = v0 y / l`.
pub fn couette_steady(y: f64, l: f64, v0: f64) -> f64 {
    v0 * y / l
}

/// Poiseuille term `k` (k = 2n+1) without its sine factor.
fn poiseuille_term_amplitude(k: f64, t: f64, l: f64, nu: f64, f: f64) -> f64 {
    4.0 * f * l * l / (nu * PI.powi(3) * k.powi(3)) * (-(k * k) * PI * PI * nu * t / (l * l)).exp()
}

/// Body-force-driven start-up (Poiseuille), `n_terms` terms (n = 0 .. n_terms-1):
///
/// ```text
/// u(y,t) = f/(2 nu) y (l - y)
///        - sum_{n>=0} 4 f l^2 / (nu pi^3 (2n+1)^3) sin((2n+1) pi y / l)
///                     exp(-(2n+1)^2 pi^2 nu t / l^2)
/// ```
/// `u(y, 0) = 0` (the sum is the sine series of the steady profile); `u -> steady` as t grows.
pub fn poiseuille_startup(y: f64, t: f64, l: f64, nu: f64, f: f64, n_terms: usize) -> f64 {
    let mut sum = 0.0;
    for n in 0..n_terms {
        let k = (2 * n + 1) as f64;
        sum += poiseuille_term_amplitude(k, t, l, nu, f) * (k * PI * y / l).sin();
    }
    poiseuille_steady(y, l, nu, f) - sum
}

/// [`poiseuille_startup`] summed to convergence (see module docs). Returns 0 for `t <= 0`.
pub fn poiseuille_startup_converged(y: f64, t: f64, l: f64, nu: f64, f: f64) -> f64 {
    if t <= 0.0 {
        return 0.0;
    }
    let scale = poiseuille_steady_max(l, nu, f).abs();
    let mut sum = 0.0;
    for n in 0..SERIES_MAX_TERMS {
        let k = (2 * n + 1) as f64;
        let amp = poiseuille_term_amplitude(k, t, l, nu, f);
        sum += amp * (k * PI * y / l).sin();
        if amp.abs() <= SERIES_REL_TOL * scale {
            break;
        }
    }
    poiseuille_steady(y, l, nu, f) - sum
}

/// Couette term `n` without its sine factor: `2 v0 / (n pi) (-1)^n exp(-n^2 pi^2 nu t / l^2)`.
fn couette_term_amplitude(n: usize, t: f64, l: f64, nu: f64, v0: f64) -> f64 {
    let nf = n as f64;
    let sign = if n & 1 == 0 { 1.0 } else { -1.0 };
    sign * 2.0 * v0 / (nf * PI) * (-(nf * nf) * PI * PI * nu * t / (l * l)).exp()
}

/// Couette start-up, plate `y = l` moving at `v0` from `t = 0`, plate `y = 0` fixed;
/// `n_terms` terms (n = 1 ..= n_terms):
///
/// ```text
/// u(y,t) = v0 y / l + sum_{n>=1} 2 v0 / (n pi) (-1)^n sin(n pi y / l) exp(-n^2 pi^2 nu t / l^2)
/// ```
/// At `t = 0` the series converges only conditionally (Gibbs oscillation near `y = l`).
pub fn couette_startup(y: f64, t: f64, l: f64, nu: f64, v0: f64, n_terms: usize) -> f64 {
    let mut sum = 0.0;
    for n in 1..=n_terms {
        sum += couette_term_amplitude(n, t, l, nu, v0) * (n as f64 * PI * y / l).sin();
    }
    couette_steady(y, l, v0) + sum
}

/// [`couette_startup`] summed to convergence (see module docs). Returns 0 for `t <= 0`
/// (the initial condition; also the value at y = l is then the wall jump, taken as 0).
pub fn couette_startup_converged(y: f64, t: f64, l: f64, nu: f64, v0: f64) -> f64 {
    if t <= 0.0 {
        return 0.0;
    }
    let scale = v0.abs();
    let mut sum = 0.0;
    for n in 1..=SERIES_MAX_TERMS {
        let amp = couette_term_amplitude(n, t, l, nu, v0);
        sum += amp * (n as f64 * PI * y / l).sin();
        if amp.abs() <= SERIES_REL_TOL * scale {
            break;
        }
    }
    couette_steady(y, l, v0) + sum
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    // Morris et al. (1997) parameters as commonly quoted.
    const L: f64 = 1e-3;
    const NU: f64 = 1e-6;
    const F: f64 = 1e-4;
    const V0: f64 = 1.25e-5;
    /// Viscous time l^2 / nu = 1 s.
    const TV: f64 = L * L / NU;

    #[test]
    fn steady_scales_match_readme() {
        assert!((poiseuille_steady_max(L, NU, F) - 1.25e-5).abs() < 1e-18);
        assert!((poiseuille_steady(L / 2.0, L, NU, F) - 1.25e-5).abs() < 1e-18);
        assert!((poiseuille_steady_mean(L, NU, F) - 1e-4 * 1e-6 / 12e-6).abs() < 1e-18);
        assert_eq!(couette_steady(L, L, V0), V0);
    }

    #[test]
    fn poiseuille_starts_at_rest() {
        let umax = poiseuille_steady_max(L, NU, F);
        for i in 0..=20 {
            let y = L * i as f64 / 20.0;
            let u = poiseuille_startup(y, 0.0, L, NU, F, 2000);
            assert!(u.abs() < 1e-7 * umax, "y={y} u={u}");
            assert_eq!(poiseuille_startup_converged(y, 0.0, L, NU, F), 0.0);
        }
    }

    #[test]
    fn couette_starts_at_rest_in_the_interior() {
        for i in 1..20 {
            let y = L * i as f64 / 20.0;
            let u = couette_startup(y, 0.0, L, NU, V0, 100_000);
            assert!(u.abs() < 1e-3 * V0, "y={y} u={u}");
        }
    }

    #[test]
    fn both_reach_their_steady_limits() {
        for i in 0..=10 {
            let y = L * i as f64 / 10.0;
            let up = poiseuille_startup_converged(y, 10.0 * TV, L, NU, F);
            let ss = poiseuille_steady(y, L, NU, F);
            assert!(
                (up - ss).abs() < 1e-12 * poiseuille_steady_max(L, NU, F),
                "y={y}"
            );
            let uc = couette_startup_converged(y, 10.0 * TV, L, NU, V0);
            assert!((uc - couette_steady(y, L, V0)).abs() < 1e-12 * V0, "y={y}");
        }
    }

    #[test]
    fn poiseuille_is_symmetric_about_midplane() {
        for &t in &[1e-3 * TV, 0.01 * TV, 0.1 * TV] {
            for i in 0..=10 {
                let y = L * i as f64 / 20.0;
                let a = poiseuille_startup_converged(y, t, L, NU, F);
                let b = poiseuille_startup_converged(L - y, t, L, NU, F);
                assert!(
                    (a - b).abs() < 1e-12 * poiseuille_steady_max(L, NU, F),
                    "t={t} y={y}"
                );
            }
        }
    }

    #[test]
    fn couette_has_its_wall_values() {
        for &t in &[1e-3 * TV, 0.05 * TV, 0.5 * TV] {
            assert!(couette_startup_converged(0.0, t, L, NU, V0).abs() < 1e-15);
            assert!((couette_startup_converged(L, t, L, NU, V0) - V0).abs() < 1e-15);
        }
    }

    #[test]
    fn velocity_grows_monotonically_in_time() {
        let times: Vec<f64> = (0..=60).map(|i| TV * 1e-4 * 1.2f64.powi(i)).collect();
        for &y in &[0.1 * L, 0.3 * L, 0.5 * L, 0.9 * L] {
            let mut prev_p = 0.0;
            let mut prev_c = 0.0;
            for &t in &times {
                let p = poiseuille_startup_converged(y, t, L, NU, F);
                let c = couette_startup_converged(y, t, L, NU, V0);
                // round-off of the alternating series is ~1e-16 * terms; allow 1e-11 of the scale
                assert!(p >= prev_p - 1e-11 * V0, "poiseuille y={y} t={t}");
                assert!(c >= prev_c - 1e-11 * V0, "couette y={y} t={t}");
                assert!(p <= poiseuille_steady(y, L, NU, F) + 1e-11 * V0);
                assert!(c <= couette_steady(y, L, V0) + 1e-11 * V0);
                prev_p = p;
                prev_c = c;
            }
        }
    }

    #[test]
    fn converged_matches_long_truncated_sum() {
        let t = 0.02 * TV;
        let y = 0.37 * L;
        let a = poiseuille_startup_converged(y, t, L, NU, F);
        let b = poiseuille_startup(y, t, L, NU, F, 200);
        assert!((a - b).abs() < 1e-13 * poiseuille_steady_max(L, NU, F));
        let c = couette_startup_converged(y, t, L, NU, V0);
        let d = couette_startup(y, t, L, NU, V0, 2000);
        assert!((c - d).abs() < 1e-13 * V0);
        // A 10-term Couette sum at early time is visibly wrong: the reason for *_converged.
        let y2 = 0.95 * L;
        let t2 = 1e-4 * TV;
        let e = couette_startup(y2, t2, L, NU, V0, 10);
        let g = couette_startup_converged(y2, t2, L, NU, V0);
        assert!((e - g).abs() > 1e-3 * V0);
    }

    #[test]
    fn early_time_poiseuille_matches_uniform_acceleration_in_core() {
        // For nu t << l^2 the core has not felt the walls: u ~ f t at mid-channel.
        let t = 1e-4 * TV;
        let u = poiseuille_startup_converged(0.5 * L, t, L, NU, F);
        assert!((u - F * t).abs() < 1e-6 * F * t, "u={u} ft={}", F * t);
    }
}
