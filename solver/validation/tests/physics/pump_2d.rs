//! Coarse 2D pump (launch_configs/pump/pump_2d.toml at dp = 7 mm, 400 then 800 rpm): the
//! impeller turns the right way, water goes from suction to discharge at a real rate (not a
//! leak past a stalled loop), the fluid torque opposes the rotation, the head rises with the
//! square of speed, the flanges' hydraulic power stays below the shaft power, and the
//! closed-loop inlet keeps the fluid mass constant.

use crate::common;

use pumpsph_solver::measure::pump::PumpReading;
use pumpsph_solver::scene::MotionProfile;
use pumpsph_solver::D2;

#[derive(Default, Debug)]
struct Window {
    t: f64,
    torque: f64,
    q_suction: f64,
    q_discharge: f64,
    dp: f64,
    /// Shaft power -T omega (W per metre of depth), time-integrated.
    shaft: f64,
    /// Hydraulic power rho0 g Q_d H (W per metre), time-integrated.
    hydraulic: f64,
}

#[test]
fn coarse_pump_pumps() {
    let mut scene = common::scene("pump/pump_2d.toml");
    // 7 mm, the coarsest spacing of the resolution study (VALIDATION.md section 5), to keep CI
    // under 30 min: 113 s alone on 2 cores against 178 s at 6 mm, and 6 mm's 524 s in the CI of
    // 2026-12-21 (AMD EPYC, sharing the cores with the other tests). The checks below hold at
    // both spacings.
    scene.numerics.dp = 0.007;
    // Sound speed for the highest tip speed of this test (800 rpm).
    scene.physics.speed_ref = std::f64::consts::PI * 0.319 * 800.0 / 60.0;
    let imp = scene.bodies.iter().position(|b| b.name == "impeller").expect("impeller");
    scene.bodies[imp].profile = Some(MotionProfile {
        rpm: vec![[0.0, 0.0], [0.05, 400.0], [0.3, 400.0], [0.35, 800.0]],
        velocity: [0.0; 3],
    });
    let mut sim = scene.build_into::<D2>().expect("build");
    let n0 = sim.fluid().len();
    let rho0 = sim.constants().rho0 as f64;
    let id = sim.body_id("impeller").expect("body");
    let sec = |name: &str| scene.sections.iter().find(|s| s.name == name).expect("section").clone();
    let (suction, discharge) = (sec("suction"), sec("discharge"));
    let windows = [(0.2, 0.3), (0.42, 0.5)];
    let mut w = [Window::default(), Window::default()];
    while sim.time() < windows[1].1 {
        let t = sim.time();
        scene.apply_profiles(&mut sim, t).expect("profile");
        let info = sim.step().unwrap_or_else(|e| panic!("pump blew up: {e}"));
        for (k, (a, b)) in windows.iter().enumerate() {
            if info.time > *a && info.time <= *b {
                let s = pumpsph_solver::measure::section(&sim, &suction);
                let d = pumpsph_solver::measure::section(&sim, &discharge);
                let x = &mut w[k];
                x.t += info.dt;
                let body = &sim.bodies()[id];
                let torque = body.axial_torque();
                x.torque += torque * info.dt;
                x.q_suction += s.flow_rate * info.dt;
                x.q_discharge += d.flow_rate * info.dt;
                x.dp += (d.pressure - s.pressure) * info.dt;
                // The node's and the pump case's definitions (measure::pump), per metre of
                // depth; no flange elevation, as the scene has no gravity.
                let reading = PumpReading {
                    p_suction: s.pressure,
                    p_discharge: d.pressure,
                    v_suction: s.mean_velocity,
                    v_discharge: d.mean_velocity,
                    q_discharge: d.flow_rate,
                    torque,
                    omega: body.omega,
                    dz: 0.0,
                };
                let point = reading.point(rho0, None);
                x.shaft += point.shaft_power * info.dt;
                x.hydraulic += point.hydraulic_power * info.dt;
            }
        }
    }
    for x in w.iter_mut() {
        x.torque /= x.t;
        x.q_suction /= x.t;
        x.q_discharge /= x.t;
        x.dp /= x.t;
    }
    let eta = |x: &Window| x.hydraulic / x.shaft;
    let n1 = sim.fluid().len();
    let angle = sim.bodies()[id].angle;
    println!("400 rpm: {:?}\n800 rpm: {:?}\nfluid {n0} -> {n1}, impeller angle {angle:.2} rad", w[0], w[1]);
    println!("hydraulic efficiency: {:.3} at 400 rpm, {:.3} at 800 rpm", eta(&w[0]), eta(&w[1]));
    assert!(angle > 0.0, "positive rpm must turn the impeller counter-clockwise (angle {angle})");
    // The plant must carry a real flow, not only the sign of a leak. Until session 25 the scene
    // shifted with `ignore_boundaries`, which moved the fluid into the blades, drained the
    // closed loop's pressure and held it near shut-off: 0.002-0.006 m2/s at 400 rpm and
    // 0.014-0.018 at 800 rpm (suction, discharge), where the affinity law from the 1450 rpm
    // point of that time (95 m3/h at 6 mm) says 0.38 and 0.77 m2/s (VALIDATION.md section 5).
    // With `ignore_fixed` and the loop started at the zones' 3 bar (session 26, this test,
    // 2026-12-21): 0.129 / 0.135 m2/s at 400 rpm (still accelerating) and 0.785 / 0.789 at
    // 800 rpm. Bounds: 0.05 and 0.35 m2/s, which the stalled plant fails by a factor of 8 to 20.
    // At 7 mm (this test from 2026-12-21): 0.064 / 0.078 m2/s at 400 rpm, 0.674 / 0.726 at 800.
    for (x, rpm, least) in [(&w[0], 400.0, 0.05), (&w[1], 800.0, 0.35)] {
        assert!(
            x.q_suction > least && x.q_discharge > least,
            "{rpm} rpm: flow must go from suction to discharge at more than {least} m2/s (per metre of depth): {x:?}"
        );
        assert!(x.torque < 0.0, "{rpm} rpm: the fluid torque must oppose the rotation: {x:?}");
        assert!(x.dp > 0.0, "{rpm} rpm: the discharge pressure must exceed the suction pressure: {x:?}");
    }
    let ratio = w[1].dp / w[0].dp;
    // The affinity law says 4 (pressure rise as the square of speed). Measured 2026-12-21 with
    // the scene's shifting `ignore_fixed` from 3 bar: 41.4 -> 118.8 kPa, ratio 2.87, the 400
    // rpm flow still accelerating; fluid count 7 289 -> 7 316. On 2026-12-17 with
    // `ignore_boundaries` (the stalled plant): 26.4 -> 114.8 kPa, ratio 4.35. With shifting
    // `full` (the scene before session 19) it was 17.4 that day and the test failed: that mode
    // makes pressure without work. With today's scene (started at 3 bar) `full` no longer
    // fails here: ratio 2.24 at 6 mm and 2.62 at 7 mm, flows 0.26 / 0.27 and 0.19 / 0.22 m2/s
    // at 400 rpm (measured 2026-12-21), so this test does not catch that fault any more (only
    // the energy budgets of VALIDATION.md sections 5-6, not a test, showed it). At 7 mm (2026-12-21): 34.7 -> 123.3 kPa,
    // ratio 3.55; fluid count 5 226 -> 5 267. Tolerance: 2 to 6.
    assert!(ratio > 2.0 && ratio < 6.0, "head must rise as the square of speed: ratio 800/400 rpm = {ratio:.2}, expected 2 to 6 (4 by the affinity law)");
    assert!((n1 as f64 - n0 as f64).abs() < 0.02 * n0 as f64, "fluid count {n0} -> {n1} (tolerance 2 %)");
    // First law between the flanges: the through-flow cannot gain more power than the shaft
    // gives (rho0 g Q_d H, against -T omega; in both windows the flow is accelerating, which
    // only lowers the ratio). Measured 2026-12-21 at 7 mm: 0.162 at 400 rpm, 0.733 at
    // 800 rpm. It does not catch shifting `full` (0.517 / 0.776): neither does
    // the passages' energy budget in this window (shells at r = 100 and 150 mm, 160 samples
    // over 0.42-0.5 s: energy flux gain / blade work 1.50 with `ignore_fixed`, 1.37 with `full`;
    // VALIDATION.md section 6).
    for (x, rpm) in [(&w[0], 400.0), (&w[1], 800.0)] {
        let e = eta(x);
        assert!(e > 0.0 && e < 1.0, "{rpm} rpm: hydraulic power / shaft power = {e:.3} at the flanges, must lie in (0, 1): {x:?}");
    }
}
