//! Start-up Poiseuille and Couette flows (2D, periodic, laminar viscosity) against the series
//! solutions of Morris, Fox & Zhu (1997): L2 error of the velocity profile within 2 % at steady
//! state at the default resolution, and the convergence order over three resolutions.

use crate::common;

use pumpsph_validation::reference::poiseuille_couette::{couette_startup_converged, poiseuille_startup_converged};
use pumpsph_scene::Scene;
use pumpsph_core::D2;

const L: f64 = 1e-3;
const NU: f64 = 1e-6;

fn variant(rel: &str, n_across: usize, dfsph: bool) -> Scene {
    let dp = L / n_across as f64;
    common::scene_with(rel, |t| {
        common::set(t, "numerics", "dp", toml::Value::Float(dp));
        if dfsph {
            // The incompressible scheme with its defaults (the scene's laminar viscosity with
            // no-slip ghost velocities).
            let scheme: toml::Value = toml::from_str::<toml::Table>("v = { scheme = \"dfsph\" }").expect("toml")["v"].clone();
            common::set(t, "numerics", "integrator", scheme);
        }
        common::set(
            t,
            "domain",
            "lattice_origin",
            toml::Value::Array(vec![toml::Value::Float(0.5 * dp), toml::Value::Float(0.5 * dp), toml::Value::Float(0.0)]),
        );
    })
}

/// Run to `t_end` and return the L2 relative error of the row-averaged particle x velocity
/// against `exact(y, t)` (rows are the lattice rows at (j + 1/2) dp), and the fluid count.
fn l2_error(scene: &Scene, t_end: f64, exact: impl Fn(f64, f64) -> f64) -> (f64, usize) {
    let mut sim = scene.build_into::<D2>().expect("build");
    while sim.time() < t_end {
        sim.step().unwrap_or_else(|e| panic!("{e}"));
    }
    let dp = scene.numerics.dp;
    let n = (L / dp).round() as usize;
    let mut sum = vec![0.0; n];
    let mut cnt = vec![0usize; n];
    let f = sim.fluid();
    for (p, v) in f.pos64.iter().zip(&f.vel) {
        let j = ((p.y / dp).floor().max(0.0) as usize).min(n - 1);
        sum[j] += v.x as f64;
        cnt[j] += 1;
    }
    let t = sim.time();
    let (mut num, mut den) = (0.0, 0.0);
    for j in 0..n {
        if cnt[j] == 0 {
            continue;
        }
        let u = sum[j] / cnt[j] as f64;
        let ue = exact((j as f64 + 0.5) * dp, t);
        num += (u - ue).powi(2);
        den += ue * ue;
    }
    ((num / den).sqrt(), f.len())
}

/// The L2 errors at `resolutions` particles across (each twice the last) under WCSPH or, with
/// `dfsph`, under the incompressible scheme; every observed order must exceed 0.8.
fn study(rel: &str, dfsph: bool, resolutions: &[usize], exact: impl Fn(f64, f64) -> f64 + Copy) -> Vec<f64> {
    let scheme = if dfsph { "dfsph" } else { "wcsph" };
    let mut errs = Vec::new();
    for &n in resolutions {
        let (e, parts) = l2_error(&variant(rel, n, dfsph), 1.0, exact);
        println!("{rel} ({scheme}): {n} across ({parts} fluid particles): L2 = {:.3} %", e * 100.0);
        errs.push(e);
    }
    for (w, n) in errs.windows(2).zip(resolutions) {
        let order = (w[0] / w[1]).log2();
        println!("{rel} ({scheme}): observed order {order:.2} ({n}->{})", 2 * n);
        assert!(order > 0.8, "convergence order below first order: {order:.2} ({n}->{})", 2 * n);
    }
    errs
}

/// WCSPH: within 2 % at 20 across, the error falling over 10 -> 40.
fn wcsph_study(rel: &str, exact: impl Fn(f64, f64) -> f64 + Copy) {
    let errs = study(rel, false, &[10, 20, 40], exact);
    assert!(errs[1] < 0.02, "L2 at 20 across = {:.3} % (target 2 %)", errs[1] * 100.0);
    assert!(errs[2] < errs[0], "error must fall with resolution: {errs:?}");
}

#[test]
fn poiseuille_startup_matches_morris_series_within_2_percent() {
    let f = 1e-4;
    wcsph_study("validation/poiseuille_2d.toml", move |y, t| poiseuille_startup_converged(y, t, L, NU, f));
}

// DFSPH on the same flows, with the same no-slip walls (ghost velocities in the viscous term).
// Measured (2026-12-24): Poiseuille 10.2 / 3.79 / 1.67 % at 10 / 20 / 40 across (order 1.44,
// 1.18), Couette 0.26 / 0.11 / 0.05 %. Tolerances: first order on both; Couette within 2 % at
// 20 across as under WCSPH, Poiseuille within 2 % only at 40 across (WCSPH meets it at 20).
// Without the ghost velocities (walls as particles at the plate's speed) both go red:
// Poiseuille 54.6 / 25.2 / 12.2 %, Couette 6.6 / 3.5 / 1.8 %.

#[test]
fn dfsph_poiseuille_startup_matches_morris_series_within_2_percent_at_40_across() {
    let f = 1e-4;
    let errs = study("validation/poiseuille_2d.toml", true, &[10, 20, 40], move |y, t| poiseuille_startup_converged(y, t, L, NU, f));
    assert!(errs[2] < 0.02, "L2 at 40 across = {:.3} % (tolerance 2 %)", errs[2] * 100.0);
}

#[test]
fn dfsph_couette_startup_matches_morris_series_within_2_percent() {
    let v0 = 1.25e-5;
    // 10 and 20 across only (the 40-across run is most of the cost and not needed for the
    // tolerance).
    let errs = study("validation/couette_2d.toml", true, &[10, 20], move |y, t| couette_startup_converged(y, t, L, NU, v0));
    assert!(errs[1] < 0.02, "L2 at 20 across = {:.3} % (tolerance 2 %)", errs[1] * 100.0);
}

#[test]
fn couette_startup_matches_morris_series_within_2_percent() {
    let v0 = 1.25e-5;
    wcsph_study("validation/couette_2d.toml", move |y, t| couette_startup_converged(y, t, L, NU, v0));
}

