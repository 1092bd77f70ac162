//! Coarse 2D pump (launch_configs/pump/pump_2d.toml at dp = 7 mm, 1000 then 1450 rpm): the
//! impeller turns the right way, water goes from suction to discharge at a real rate (not a
//! leak past a stalled loop), the fluid torque opposes the rotation, over windows where the
//! flow has settled the head and the flow follow the affinity laws (H as the square of
//! speed, Q as speed), the flanges' hydraulic power stays below the shaft power, and the
//! closed-loop inlet keeps the fluid mass constant.
//!
//! Each window starts from a committed state of this scene and profile
//! (`launch_configs/pump/states/pump_2d_7mm_z6.ckpt` at 0.2 s and `pump_2d_7mm_z6_1450rpm.ckpt`
//! at 0.45 s; README in that folder), so CI pays for neither the start-up nor the speed change.

use crate::common;

use pumpsph_core::measure::pump::PumpReading;
use pumpsph_scene::MotionProfile;
use pumpsph_core::D2;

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
    /// Head (m), time-integrated.
    head: f64,
    /// Discharge flow over the window's first and second halves (m^2/s), time-integrated.
    q_halves: [f64; 2],
}

#[test]
fn coarse_pump_pumps() {
    let mut scene = common::scene("pump/pump_2d.toml");
    // 7 mm, the coarsest spacing of the resolution study (VALIDATION.md, the 2D pump), to
    // keep CI's budget: about 75 s alone on 2 cores for the two 0.1 s windows below.
    scene.numerics.dp = 0.007;
    // Near the design speed, where the plant settles within 0.15 s of a speed change. At low
    // speed it runs left of its curve: at 600 rpm (measured 2026-12-24, settled over
    // 0.25-0.35 s) 9.1 m and 0.44 m2/s where the affinity laws from its 1200 rpm point give
    // 6.1 m and 0.68 m2/s (the low-speed stall: docs/2026-12-21-pump-2d-low-speed-stall.md).
    let imp = scene.bodies.iter().position(|b| b.name == "impeller").expect("impeller");
    scene.bodies[imp].profile = Some(MotionProfile {
        rpm: vec![[0.0, 0.0], [0.05, 1000.0], [0.3, 1000.0], [0.35, 1450.0]],
        velocity: [0.0; 3],
    });
    // Each window is the last 0.1 s of a speed's hold, when the loop has settled at it, and
    // starts from the committed state at its beginning: 0.2 s (1000 rpm since 0.05 s) and
    // 0.45 s (1450 rpm since 0.35 s), both of this scene and profile.
    let windows = [(0.2, 0.3), (0.45, 0.55)];
    let states = ["pump/states/pump_2d_7mm_z6.ckpt", "pump/states/pump_2d_7mm_z6_1450rpm.ckpt"];
    let sec = |name: &str| scene.sections.iter().find(|s| s.name == name).expect("section").clone();
    let (suction, discharge) = (sec("suction"), sec("discharge"));
    let mut w = [Window::default(), Window::default()];
    let mut counts = Vec::new();
    let mut angle = f64::NAN;
    for (k, ((a, b), state)) in windows.iter().zip(states).enumerate() {
        let mut sim = scene.build_into::<D2>().expect("build");
        common::restart(&mut sim, state);
        assert!((sim.time() - a).abs() < 1e-4, "{state} is at {} s, not {a} s", sim.time());
        let n0 = sim.fluid().len();
        let rho0 = sim.constants().rho0 as f64;
        let id = sim.body_id("impeller").expect("body");
        while sim.time() < *b {
        let t = sim.time();
        scene.apply_profiles(&mut sim, t).expect("profile");
        let info = sim.step().unwrap_or_else(|e| panic!("pump blew up: {e}"));
        {
            if info.time > *a && info.time <= *b {
                let s = pumpsph_core::measure::section(&sim, &suction);
                let d = pumpsph_core::measure::section(&sim, &discharge);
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
                x.head += point.head * info.dt;
                x.q_halves[usize::from(info.time > 0.5 * (a + b))] += d.flow_rate * info.dt;
            }
        }
    }
        counts.push((n0, sim.fluid().len()));
        angle = sim.bodies()[id].angle;
    }
    for x in w.iter_mut() {
        x.torque /= x.t;
        x.q_suction /= x.t;
        x.q_discharge /= x.t;
        x.dp /= x.t;
        x.head /= x.t;
        for q in &mut x.q_halves {
            *q /= 0.5 * x.t;
        }
    }
    let eta = |x: &Window| x.hydraulic / x.shaft;
    println!("1000 rpm: {:?}\n1450 rpm: {:?}\nfluid over each window {counts:?}, impeller angle {angle:.2} rad", w[0], w[1]);
    println!("hydraulic efficiency: {:.3} at 1000 rpm, {:.3} at 1450 rpm", eta(&w[0]), eta(&w[1]));
    assert!(angle > 0.0, "positive rpm must turn the impeller counter-clockwise (angle {angle})");
    // The plant must carry a real flow, not only the sign of a leak: a plant stalled near
    // shut-off (shifting that moved fluid into the blades, docs/2026-12-17-pump-2d-energy-source.md)
    // carried under 2 % of its affinity flow. Measured 2026-12-24 from the checkpoint: 1.09
    // (suction 0.97) m2/s at 1000 rpm, 1.72 (1.50) at 1450 rpm, per metre of depth.
    for (x, rpm, least) in [(&w[0], 1000.0, 0.5), (&w[1], 1450.0, 0.8)] {
        assert!(
            x.q_suction > least && x.q_discharge > least,
            "{rpm} rpm: flow must go from suction to discharge at more than {least} m2/s (per metre of depth): {x:?}"
        );
        assert!(x.torque < 0.0, "{rpm} rpm: the fluid torque must oppose the rotation: {x:?}");
        assert!(x.dp > 0.0, "{rpm} rpm: the discharge pressure must exceed the suction pressure: {x:?}");
    }
    // Settled: the discharge flow of the window's two halves within 5 % of each other
    // (measured: 1.095 then 1.090, 1.714 then 1.724 m2/s).
    for (x, rpm) in [(&w[0], 1000.0), (&w[1], 1450.0)] {
        let [q1, q2] = x.q_halves;
        assert!((q2 - q1).abs() < 0.05 * q1.abs().max(q2.abs()), "{rpm} rpm: the flow has not settled over its window ({q1:.4} then {q2:.4} m2/s)");
    }
    // The affinity laws at one throttle: head as the square of speed ((1450/1000)^2 = 2.10),
    // flow as speed (1.45), each within 15 %. Measured 2026-12-24 from the checkpoint: head
    // 17.11 -> 34.10 m (ratio 1.992, -5 %), flow ratio 1.574 (+9 %); from rest the same run
    // gave 16.15 -> 33.88 m (2.098) and 1.554.
    let (n_ratio, ratio) = (1.45, w[1].head / w[0].head);
    let q_ratio = w[1].q_discharge / w[0].q_discharge;
    println!("head {:.3} m at 1000 rpm, {:.3} m at 1450 rpm: ratio {ratio:.3}; flow ratio {q_ratio:.3}", w[0].head, w[1].head);
    assert!((ratio / (n_ratio * n_ratio) - 1.0).abs() < 0.15, "head must rise as the square of speed: ratio 1450/1000 rpm = {ratio:.3}, the affinity law says {:.3} (tolerance 15 %)", n_ratio * n_ratio);
    assert!((q_ratio / n_ratio - 1.0).abs() < 0.15, "flow must rise as speed: ratio 1450/1000 rpm = {q_ratio:.3}, the affinity law says {n_ratio} (tolerance 15 %)");
    for (n0, n1) in &counts {
        assert!((*n1 as f64 - *n0 as f64).abs() < 0.02 * *n0 as f64, "fluid count {n0} -> {n1} over a window (tolerance 2 %)");
    }
    // First law between the flanges: the through-flow cannot gain more power than the shaft
    // gives (rho0 g Q_d H, against -T omega).
    for (x, rpm) in [(&w[0], 1000.0), (&w[1], 1450.0)] {
        let e = eta(x);
        assert!(e > 0.0 && e < 1.0, "{rpm} rpm: hydraulic power / shaft power = {e:.3} at the flanges, must lie in (0, 1): {x:?}");
    }
}
