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

/// Mean pressure of the fluid (Pa) 0.5 and 1.5 s after the paddle loop's wheel reaches its
/// speed, with shifting `mode`, its displacement entering continuity or not. The scene's
/// scripted start (0.5 s at rest, 1 s ramp to 120 rpm) is replaced by the ramp alone, from
/// rest at t = 0, so nearly the same state is reached 0.5 s sooner (the three settings' mean
/// pressures at 1.5 s lie within 100 Pa of the old start's at 2.0 s): 13 800 steps to 2.5 s
/// per setting, against 22 000 to the 4 s this test ran to before (2026-12-21).
fn mean_pressures(mode: &str, continuity: bool) -> (f64, f64) {
    let mut scene = common::scene_with("plants/paddle_loop_2d.toml", |t| {
        let table = format!("mode = \"{mode}\"\ncoefficient = 2.0\ncontinuity = {continuity}");
        common::set(t, "physics", "shifting", toml::Value::Table(toml::from_str(&table).expect("toml")));
    });
    let wheel = scene.bodies.iter().position(|b| b.name == "wheel").expect("wheel");
    let profile = scene.bodies[wheel].profile.as_mut().expect("the wheel's scripted speed");
    profile.rpm = vec![[0.0, 0.0], [1.0, 120.0]];
    let (t_a, t_b) = (1.5, 2.5);
    let mut sim = scene.build_into::<D2>().expect("build");
    let mean = |sim: &pumpsph_solver::Simulation<D2>| {
        let c = sim.constants();
        let f = sim.fluid();
        f.rho.iter().map(|&r| c.pressure(r) as f64).sum::<f64>() / f.len() as f64
    };
    let mut at_a = f64::NAN;
    while sim.time() < t_b {
        let now = sim.time();
        scene.apply_profiles(&mut sim, now).expect("profile");
        let info = sim.step().unwrap_or_else(|e| panic!("{mode}: {e}"));
        if at_a.is_nan() && info.time >= t_a {
            at_a = mean(&sim);
        }
    }
    (at_a, mean(&sim))
}

#[test]
fn shifting_across_boundaries_pumps_density_into_a_closed_loop_unless_it_enters_continuity() {
    // Measured 2026-12-21, mean fluid pressure at 1.5 / 2.5 s (0.5 / 1.5 s at 120 rpm):
    // ignore_boundaries 1.38 / 1.38 kPa, full 1.95 / 2.99 kPa, still rising linearly (about 1
    // kPa/s, as over 2-4 s of the scene's own start: 1.96 / 3.94 kPa, 2026-12-16), full with
    // continuity 0.91 / 1.11 kPa (the upper-leg probe also gave, with the scene's start, none
    // 0.94 / 1.25 and ignore_fixed 1.72 / 3.32 kPa at 2 / 4 s). The dynamic pressure of the
    // 1 m/s tip speed is 0.5 kPa, rho0 c0^2 = 225 kPa. Thresholds: a rise below 0.5 kPa holds,
    // one above 0.7 kPa pumps.
    let (ib_a, ib_b) = mean_pressures("ignore_boundaries", false);
    let (full_a, full_b) = mean_pressures("full", false);
    let (fc_a, fc_b) = mean_pressures("full", true);
    println!("mean fluid pressure 1.5 s -> 2.5 s: ignore_boundaries {ib_a:.0} -> {ib_b:.0} Pa, full {full_a:.0} -> {full_b:.0} Pa, full with continuity {fc_a:.0} -> {fc_b:.0} Pa");
    assert!(ib_b - ib_a < 500.0, "ignore_boundaries: the closed loop's pressure still climbs ({ib_a:.0} -> {ib_b:.0} Pa)");
    assert!(full_b - full_a > 700.0, "full shifting no longer pumps density ({full_a:.0} -> {full_b:.0} Pa): update the scenes' notes and VALIDATION.md");
    assert!(fc_b - fc_a < 500.0, "full shifting with continuity still pumps density ({fc_a:.0} -> {fc_b:.0} Pa)");
}
