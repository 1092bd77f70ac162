//! The scene's initial state: `initial.pressure` on its own and on top of the hydrostatic one.

mod common;

use pumpsph_validation::reference::{tait_b_coefficient, tait_density_from_pressure};
use pumpsph_scene::build;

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
    let err = pumpsph_scene::Scene::from_toml(&bad, "bad.toml", std::path::Path::new(".")).expect_err("negative pressure");
    assert!(err.to_string().contains("initial.pressure"), "{err}");
}

#[test]
fn a_wet_bed_and_the_floor_under_it_start_at_the_beds_depth_not_the_reservoirs() {
    use pumpsph_core::math::VectorOps;
    use pumpsph_core::D2;
    // The 2D wet dam break: reservoir 0.4 x 0.3 m, bed 1 cm deep beyond x = 0.4 (fluid[1],
    // which the scene gives its own surface; removed below to show what that changes).
    let with_bed_surface = |z: Option<f64>| {
        common::scene_with("validation/wet_dambreak_2d.toml", |t| {
            let fluid = t.get_mut("fluid").and_then(|v| v.as_array_mut()).expect("fluid");
            let bed = fluid[1].as_table_mut().expect("bed");
            match z {
                Some(z) => bed.insert("hydrostatic_surface".into(), toml::Value::Float(z)),
                None => bed.remove("hydrostatic_surface"),
            };
        })
    };
    let sim = with_bed_surface(Some(0.01)).build_into::<D2>().expect("build");
    let ph = &sim.setup().physics;
    let c0 = ph.c0.unwrap_or(ph.coefsound * ph.speed_ref);
    let b = tait_b_coefficient(c0, ph.rho0, ph.gamma);
    let g = ph.gravity[1].abs();
    let expect = |surface: f64, z: f64| tait_density_from_pressure(ph.rho0 * g * (surface - z).max(0.0), ph.rho0, b, ph.gamma);
    let (mut bed, mut reservoir, mut under_bed, mut under_reservoir) = (0, 0, 0, 0);
    let check = |rho: f64, want: f64, what: &str, at: [f64; 3]| {
        assert!((rho - want).abs() < 1e-5 * want, "{what} at {at:?}: density {rho}, hydrostatic {want}");
    };
    let f = sim.fluid();
    for (i, p) in f.pos64.iter().enumerate() {
        let a = p.to3();
        if a[0] > 0.41 {
            check(f.rho[i] as f64, expect(0.01, a[1]), "bed particle", a);
            bed += 1;
        } else if a[0] < 0.39 {
            check(f.rho[i] as f64, expect(0.3, a[1]), "reservoir particle", a);
            reservoir += 1;
        }
    }
    let w = sim.boundary();
    for (i, p) in w.pos64.iter().enumerate() {
        let a = p.to3();
        // The floor's particles within the kernel's reach of the water (2h = 2 sqrt(2) dp, 14 mm).
        if a[1] < 0.0 && a[1] > -0.012 && a[0] > 0.45 && a[0] < 1.55 {
            check(w.rho[i] as f64, expect(0.01, a[1]), "floor under the bed", a);
            under_bed += 1;
        } else if a[1] < 0.0 && a[1] > -0.012 && a[0] > 0.02 && a[0] < 0.38 {
            check(w.rho[i] as f64, expect(0.3, a[1]), "floor under the reservoir", a);
            under_reservoir += 1;
        }
    }
    assert!(bed > 100 && reservoir > 1000 && under_bed > 100 && under_reservoir > 50, "{bed} {reservoir} {under_bed} {under_reservoir}");
    // Without the bed's own surface it starts at the reservoir's pressure: 2.8 kPa too much.
    let old = with_bed_surface(None).build_into::<D2>().expect("build");
    let i = old.fluid().pos64.iter().position(|p| p.to3()[0] > 0.41).expect("a bed particle");
    let z = old.fluid().pos64[i].to3()[1];
    check(old.fluid().rho[i] as f64, expect(0.3, z), "bed particle without its own surface", old.fluid().pos64[i].to3());
    // A surface that is not a number is refused with its field named.
    let text = std::fs::read_to_string(common::config("validation/wet_dambreak_2d.toml")).expect("read");
    let bad = text.replacen("hydrostatic_surface = 0.01", "hydrostatic_surface = nan", 1);
    assert_ne!(bad, text, "the bed region's surface");
    let err = pumpsph_scene::Scene::from_toml(&bad, "bad.toml", std::path::Path::new(".")).expect_err("NaN surface");
    assert!(err.to_string().contains("fluid[1].hydrostatic_surface"), "{err}");
}
