//! Sheet walls (`simulation::sheets`): a plate one particle thick between two still waters at
//! different levels (`launch_configs/validation/sheet_plate_2d.toml`). Each side keeps its
//! water and its own hydrostatic pressure, and the plate carries the difference of the two
//! thrusts, `rho g (H1^2 - H2^2) / 2`. Measured (2026-12-24, dp 1 cm, after 1 s): thrust
//! +0.8 %, bottom pressures +2.6 % (left) and +1.2 % (right), no particle across, the deep
//! side's fluid resting 1.55 dp off the sheet.

use crate::common;

use pumpsph_core::io::checkpoint;
use pumpsph_core::D2;

const RHO_G: f64 = 1000.0 * 9.81;

#[test]
fn a_sheet_plate_holds_two_waters_at_their_own_pressures() {
    let scene = common::scene("validation/sheet_plate_2d.toml");
    let mut sim = scene.build_into::<D2>().expect("build");
    let x_plate = 0.2;
    let side = |sim: &pumpsph_core::Simulation<D2>| sim.fluid().pos64.iter().filter(|p| p.x < x_plate).count();
    let (left0, total0) = (side(&sim), sim.fluid().len());
    assert!(left0 > 0 && left0 < total0, "water on both sides");
    while sim.time() < scene.run.end_time {
        sim.step().expect("step");
    }
    // The waters' depths from the floor's wetted surface (y = -dp/2) to their surfaces.
    let (h1, h2) = (0.31, 0.11);
    let (left, total) = (side(&sim), sim.fluid().len());
    println!("fluid left of the plate: {left0} -> {left}; total {total0} -> {total}");
    assert_eq!((left, total), (left0, total0), "no particle may cross the plate or leave");
    // The stand-off: the nearest fluid at depth on the deep side rests about 1.55 dp from the
    // sheet, where the Akinci weight balances the pressure force (docs/2026-12-24-sheet-walls.md);
    // a lattice wall's rests about one spacing off.
    let dp = scene.numerics.dp;
    let nearest = sim.fluid().pos64.iter().filter(|p| p.x < x_plate && p.y > 0.05 && p.y < 0.09).map(|p| x_plate - p.x).fold(f64::INFINITY, f64::min);
    println!("stand-off at depth on the deep side: {:.2} dp", nearest / dp);
    assert!(nearest > 1.3 * dp && nearest < 1.8 * dp, "stand-off {:.2} dp", nearest / dp);
    let thrust = 0.5 * RHO_G * (h1 * h1 - h2 * h2);
    let fx = sim.bodies()[1].force[0];
    let err = fx / thrust - 1.0;
    println!("plate thrust {fx:.1} N/m against rho g (H1^2 - H2^2)/2 = {thrust:.1} N/m ({:+.2} %)", 100.0 * err);
    assert!(err.abs() < 0.03, "plate thrust {fx:.1} N/m against {thrust:.1} N/m ({:+.2} %, tolerance 3 %)", 100.0 * err);
    for (probe, surface) in [(&scene.probes[0], h1 - 0.005), (&scene.probes[1], h2 - 0.005)] {
        let p = pumpsph_core::measure::probe(&sim, probe.point).pressure;
        let expect = RHO_G * (surface - probe.point[1]);
        let err = p / expect - 1.0;
        println!("{}: {p:.1} Pa against rho g (H - z) = {expect:.1} Pa ({:+.2} %)", probe.name, 100.0 * err);
        assert!(err.abs() < 0.03, "{}: {p:.1} Pa against {expect:.1} Pa ({:+.2} %, tolerance 3 %)", probe.name, 100.0 * err);
    }
}

/// A restart continues bit for bit: the checkpoint holds no sheet weights, the scene's build
/// gives them back by particle id.
#[test]
fn a_run_with_sheets_restarts_bit_for_bit() {
    let scene = common::scene("validation/sheet_plate_2d.toml");
    let mut sim = scene.build_into::<D2>().expect("build");
    for _ in 0..200 {
        sim.step().expect("step");
    }
    let mut bytes = Vec::new();
    checkpoint::write(&sim, &mut bytes).expect("write");
    let mut again = scene.build_into::<D2>().expect("build");
    checkpoint::read_into(&mut again, &bytes, std::path::Path::new("memory")).expect("read");
    for _ in 0..200 {
        sim.step().expect("step");
        again.step().expect("step");
    }
    assert_eq!(checkpoint::state_hash(&sim), checkpoint::state_hash(&again));
}
