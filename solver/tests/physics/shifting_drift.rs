//! Where shifting fails: in a closed loop (the paddle plant, no open boundaries, so the fluid
//! mass is fixed) the mean pressure must level off once the paddle turns at constant speed.
//! Shifting that counts boundary particles in the concentration gradient (modes `full` and
//! `ignore_fixed`) keeps pushing fluid into the gap that dynamic boundaries hold open, the
//! walls push it back, and the continuity density climbs without the fluid being compressed:
//! the mean pressure rises without end. It is part of what drains the 3D pump, where the
//! inlet removes the excess mass to hold its pressure (VALIDATION.md section 6, session 10:
//! `ignore_boundaries` slows that drain by a third but does not stop it).
//!
//! The cure is `shifting.continuity`: a shift moves fixed-mass particles, so it must enter the
//! continuity equation like any other motion. With it, `full` drifts no more than the loop
//! without shifting at all.

use crate::common;

use pumpsph_solver::D2;

/// Mean pressure of the fluid (Pa) at 2 and at 4 s of the paddle loop with shifting `mode`,
/// its displacement entering continuity or not.
fn mean_pressures(mode: &str, continuity: bool) -> (f64, f64) {
    let scene = common::scene_with("plants/paddle_loop_2d.toml", |t| {
        let table = format!("mode = \"{mode}\"\ncoefficient = 2.0\ncontinuity = {continuity}");
        common::set(t, "physics", "shifting", toml::Value::Table(toml::from_str(&table).expect("toml")));
    });
    let mut sim = scene.build_into::<D2>().expect("build");
    let mean = |sim: &pumpsph_solver::Simulation<D2>| {
        let c = sim.constants();
        let f = sim.fluid();
        f.rho.iter().map(|&r| c.pressure(r) as f64).sum::<f64>() / f.len() as f64
    };
    let mut at2 = f64::NAN;
    while sim.time() < 4.0 {
        let now = sim.time();
        scene.apply_profiles(&mut sim, now).expect("profile");
        let info = sim.step().unwrap_or_else(|e| panic!("{mode}: {e}"));
        if at2.is_nan() && info.time >= 2.0 {
            at2 = mean(&sim);
        }
    }
    (at2, mean(&sim))
}

#[test]
fn shifting_across_boundaries_pumps_density_into_a_closed_loop_unless_it_enters_continuity() {
    // Measured 2026-12-16, mean fluid pressure at 2.0 / 4.0 s: ignore_boundaries 1.28 / 1.37
    // kPa, full 1.96 / 3.94 kPa, still rising linearly, full with continuity 0.92 / 1.22 kPa
    // (the upper-leg probe also gives none 0.94 / 1.25 and ignore_fixed 1.72 / 3.32 kPa). The
    // dynamic pressure of the 1 m/s tip speed is 0.5 kPa, rho0 c0^2 = 225 kPa. Thresholds 0.5
    // and 1 kPa.
    let (ib2, ib4) = mean_pressures("ignore_boundaries", false);
    let (full2, full4) = mean_pressures("full", false);
    let (fc2, fc4) = mean_pressures("full", true);
    println!("mean fluid pressure 2 s -> 4 s: ignore_boundaries {ib2:.0} -> {ib4:.0} Pa, full {full2:.0} -> {full4:.0} Pa, full with continuity {fc2:.0} -> {fc4:.0} Pa");
    assert!(ib4 - ib2 < 500.0, "ignore_boundaries: the closed loop's pressure still climbs ({ib2:.0} -> {ib4:.0} Pa)");
    assert!(full4 - full2 > 1000.0, "full shifting no longer pumps density ({full2:.0} -> {full4:.0} Pa): update the scenes' notes and VALIDATION.md");
    assert!(fc4 - fc2 < 500.0, "full shifting with continuity still pumps density ({fc2:.0} -> {fc4:.0} Pa)");
}
