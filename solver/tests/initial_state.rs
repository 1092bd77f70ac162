//! The scene's initial state: `initial.pressure` on its own and on top of the hydrostatic one.

mod common;

use pumpsph_solver::analytic::{tait_b_coefficient, tait_density_from_pressure};
use pumpsph_solver::scene::build;

#[test]
fn initial_pressure_sets_fluid_and_walls_alone_and_with_the_hydrostatic_column() {
    // Without gravity: every particle at the density of 3 bar.
    let flat = common::scene_with("validation/still_water_2d.toml", |t| {
        common::set(t, "physics", "gravity", toml::Value::try_from([0.0, 0.0, 0.0]).expect("value"));
        t.remove("initial");
        t.insert("initial".into(), toml::toml! { pressure = 3.0e5 }.into());
    });
    let sim = build(&flat).expect("build");
    let ph = &sim.setup().physics;
    let c0 = ph.c0.unwrap_or(ph.coefsound * ph.speed_ref);
    let rho3 = tait_density_from_pressure(3.0e5, ph.rho0, tait_b_coefficient(c0, ph.rho0, ph.gamma), ph.gamma);
    let snap = sim.fluid_snapshot();
    assert!(snap.rho.iter().all(|r| (r - rho3).abs() < 1e-3 * rho3), "fluid not at 3 bar");
    assert!(rho3 > ph.rho0 * 1.001, "3 bar must compress the fluid measurably");
    // With gravity and the surface: the hydrostatic pressure plus 3 bar, checked at the probe.
    let column = common::scene_with("validation/still_water_2d.toml", |t| {
        common::set(t, "initial", "pressure", toml::Value::Float(3.0e5));
    });
    let plain = common::scene("validation/still_water_2d.toml");
    let (a, b) = (build(&column).expect("build"), build(&plain).expect("build"));
    let p = column.probes[0].point;
    let dp_probe = a.probe(p).pressure - b.probe(p).pressure;
    assert!((dp_probe - 3.0e5).abs() < 0.01 * 3.0e5, "probe pressure rises by {dp_probe} Pa, not 3 bar");
    // Bad values are refused with the field named.
    let text = std::fs::read_to_string(common::config("validation/still_water_2d.toml")).expect("read");
    let bad = text.replace("hydrostatic_surface = 0.305", "hydrostatic_surface = 0.305\npressure = -1.0");
    let err = pumpsph_solver::scene::Scene::from_toml(&bad, "bad.toml", std::path::Path::new(".")).expect_err("negative pressure");
    assert!(err.to_string().contains("initial.pressure"), "{err}");
}
