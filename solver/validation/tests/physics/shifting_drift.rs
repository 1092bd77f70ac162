//! Where shifting fails: in a closed loop (the paddle plant, no open boundaries, so the fluid
//! mass is fixed) the mean pressure must level off once the paddle turns at constant speed.
//! Shifting that counts boundary particles in the concentration gradient (modes `full` and
//! `ignore_fixed`) keeps pushing fluid into the gap that dynamic boundaries hold open, the
//! walls push it back, and the continuity density climbs without the fluid being compressed:
//! the mean pressure rises without end. It is part of what drains the 3D pump, where the
//! inlet removes the excess mass to hold its pressure (docs/2026-12-16-pump-3d-zones-head-budget-drift.md:
//! `ignore_boundaries` slows that drain by a third but does not stop it).
//!
//! The cure is `shifting.continuity`: a shift moves fixed-mass particles, so it must enter the
//! continuity equation like any other motion. This test holds the two settings the scenes use
//! to the law (the mean pressure of a closed loop at constant speed levels off); it goes red
//! when a shifting setting starts creating density.

use crate::common;

use pumpsph_core::D2;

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
    let mean = |sim: &pumpsph_core::Simulation<D2>| {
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
fn a_closed_loops_mean_pressure_levels_off_with_shifting_that_keeps_its_mass() {
    // Mass is fixed in the closed loop, so once the wheel turns at constant speed the mean
    // pressure must level off: a rise of more than 0.5 kPa over the second of constant speed
    // (the tip speed's dynamic pressure is 0.5 kPa, rho0 c0^2 = 225 kPa) means the method
    // creates density. Measured 2026-12-21 at 1.5 / 2.5 s: ignore_boundaries 1.38 / 1.38 kPa,
    // full with continuity 0.91 / 1.11 kPa; full without continuity, which the scenes do not
    // use, climbed 1.95 / 2.99 kPa (about 1 kPa/s, docs/2026-12-16-shifting-across-boundaries.md).
    let (ib_a, ib_b) = mean_pressures("ignore_boundaries", false);
    let (fc_a, fc_b) = mean_pressures("full", true);
    println!("mean fluid pressure 1.5 s -> 2.5 s: ignore_boundaries {ib_a:.0} -> {ib_b:.0} Pa, full with continuity {fc_a:.0} -> {fc_b:.0} Pa");
    assert!((ib_b - ib_a).abs() < 500.0, "ignore_boundaries: the closed loop's pressure does not level off ({ib_a:.0} -> {ib_b:.0} Pa)");
    assert!((fc_b - fc_a).abs() < 500.0, "full shifting with continuity: the closed loop's pressure does not level off ({fc_a:.0} -> {fc_b:.0} Pa)");
}
