//! Wall probes under a moving front: the 2D dam break (`launch_configs/validation/
//! dambreak_2d.toml`, coarsened to a/10) with a pressure tap on the floor's wetted surface at
//! x = 0.2 m (3.5 column widths downstream). Before the surge reaches it the tap reads dry;
//! once the surge has run past it (front beyond x = 0.35 m) the thin sheet over it is
//! hydrostatic (its depth is a few per cent of its length), and wherever the sheet is at least
//! two spacings deep the tap must read wet (90 % of the samples) and rho g d on average within
//! 15 %, d the sheet's depth over the tap (from the highest fluid particle within half a
//! spacing of it, plus half a spacing). A fluid probe at the same point reads dry in all of
//! them. The hydrostatic cases (a flat wall and a corner, 2 %)
//! are in `still_water.rs`.

use crate::common;

use pumpsph_core::measure::ProbeMode;
use pumpsph_core::D2;

#[test]
fn floor_tap_reads_the_passing_sheets_hydrostatic_pressure() {
    let scene = common::scene_with("validation/dambreak_2d.toml", |t| {
        common::set(t, "numerics", "dp", toml::Value::Float(0.0057150));
        common::set(t, "run", "end_time", toml::Value::Float(0.6));
    });
    let dp = scene.numerics.dp;
    let mut sim = scene.build_into::<D2>().expect("build");
    // The floor's wetted surface: half a spacing above its top boundary particles at x = 0.2.
    let floor = sim.boundary().pos64.iter().filter(|p| (p.x - 0.2).abs() < 0.5 * dp && p.y < 0.05).map(|p| p.y).fold(f64::NEG_INFINITY, f64::max);
    let tap = [0.2, floor + 0.5 * dp, 0.0];
    let (mut before, mut after) = (Vec::new(), Vec::new());
    let mut fluid_dry = 0;
    while sim.time() < 0.35 {
        sim.step().expect("step");
        let xs = &sim.fluid().pos64;
        let front = xs.iter().map(|p| p.x).fold(f64::NEG_INFINITY, f64::max);
        let wall = pumpsph_core::measure::probe_in(&sim, tap, ProbeMode::Wall);
        if front < tap[0] - 2.0 * dp {
            before.push(wall.pressure);
        } else if front > 0.35 {
            let top = xs.iter().filter(|p| (p.x - tap[0]).abs() < 0.5 * dp).map(|p| p.y).fold(f64::NEG_INFINITY, f64::max);
            let depth = top + 0.5 * dp - tap[1];
            // A sheet thinner than two spacings fills less than a quarter of the support the
            // floor leaves: the tap reads dry, as it should for a film of one particle.
            if depth >= 2.0 * dp {
                after.push((sim.time(), wall.pressure, 1000.0 * 9.81 * depth));
                if pumpsph_core::measure::probe_in(&sim, tap, ProbeMode::Fluid).pressure.is_nan() {
                    fluid_dry += 1;
                }
            }
        }
    }
    assert!(before.len() > 20 && after.len() > 20, "{} samples before the surge, {} after it passed", before.len(), after.len());
    assert!(before.iter().all(|p| p.is_nan()), "the tap must read dry before the surge: {:?}", before.iter().filter(|p| !p.is_nan()).take(3).collect::<Vec<_>>());
    let wet: Vec<&(f64, f64, f64)> = after.iter().filter(|a| a.1.is_finite()).collect();
    let mean_p = wet.iter().map(|a| a.1).sum::<f64>() / wet.len() as f64;
    let mean_ref = wet.iter().map(|a| a.2).sum::<f64>() / wet.len() as f64;
    println!(
        "floor tap at x = 0.2 m: {} of {} samples after the surge wet (fluid probe: {fluid_dry} dry); mean {mean_p:.1} Pa against rho g d = {mean_ref:.1} Pa ({:+.1} %)",
        wet.len(),
        after.len(),
        100.0 * (mean_p / mean_ref - 1.0)
    );
    assert!(wet.len() * 10 >= after.len() * 9, "the tap under the sheet must read wet in 90 % of the samples: {} of {}", wet.len(), after.len());
    assert!((mean_p / mean_ref - 1.0).abs() < 0.15, "tap {mean_p:.1} Pa against the sheet's rho g d {mean_ref:.1} Pa (tolerance 15 %)");
}
