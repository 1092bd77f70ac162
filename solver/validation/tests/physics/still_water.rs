//! A water column at rest (2D and 3D) stays at rest and its bottom pressure settles to within
//! 3 % of rho g (H - z) (Tait EOS, DBC walls, Fourtakas density diffusion).

use crate::common;

use pumpsph_scene::build;

fn settle(rel: &str, surface: f64, probe_z: f64) {
    let scene = common::scene(rel);
    let mut sim = build(&scene).expect("build");
    let g = 9.81;
    let h = surface;
    let end = scene.run.end_time;
    let mut vmax_late = 0.0f64;
    while sim.time() < end {
        sim.step().expect("step");
        if sim.time() > 0.7 * end {
            // Spurious velocity: rms speed over the fluid.
            let ke = sim.kinetic_energy();
            let m = 1000.0 * scene.numerics.dp.powi(scene.scene.dimensions as i32);
            let vrms = (2.0 * ke / (m * sim.fluid_count() as f64)).sqrt();
            vmax_late = vmax_late.max(vrms);
        }
    }
    let pt = scene.probes[0].point;
    let p = sim.probe(pt).pressure;
    let expect = 1000.0 * g * (h - probe_z);
    let err = (p - expect).abs() / expect;
    let vscale = (g * h).sqrt();
    println!("{rel}: p = {p:.1} Pa, rho g (H - z) = {expect:.1} Pa, error {:.2} %, late rms speed {vmax_late:.2e} m/s ({:.2} % of sqrt(gH))", err * 100.0, 100.0 * vmax_late / vscale);
    assert!(err < 0.03, "bottom pressure off by {:.2} %", err * 100.0);
    assert!(vmax_late < 0.02 * vscale, "spurious rms speed {vmax_late} m/s");
    // The tank carries the weight of the water: vertical force = -m g N (within 3 %).
    let weight = 1000.0 * scene.numerics.dp.powi(scene.scene.dimensions as i32) * sim.fluid_count() as f64 * g;
    let fz = sim.bodies()[0].force[scene.scene.dimensions - 1];
    assert!((fz + weight).abs() / weight < 0.03, "tank force {fz} N vs weight {weight} N");
}

#[test]
fn still_water_2d_bottom_pressure_within_3_percent() {
    settle("validation/still_water_2d.toml", 0.305, 0.02);
}

#[test]
fn still_water_3d_bottom_pressure_within_3_percent() {
    settle("validation/still_water_3d.toml", 0.195, 0.02);
}
