//! The parametric 3D pump (launch_configs/pump/pump_3d.toml): the scene fills exactly the
//! wetted volume, its sections and zones sit in the pipes and its pressure taps in the flow
//! path, bad design values name their field, and at a coarse 6 mm a quick start to 1450 rpm
//! turns the impeller the right way with the fluid torque opposing it, raises the discharge
//! pressure over the suction pressure and starts the flow out of the discharge. That last
//! check covers the start-up's first millisecond at speed, when the pressure wave of the
//! start dominates: it shows that the machine is assembled and turns the right way, not that
//! it pumps. A settled operating point of the 3D pump takes 0.1 s of simulated time, about
//! 2.5 h on 2 cores at 6 mm, which CI cannot run; a test from a committed settled checkpoint
//! is open work.

use crate::common;

use pumpsph_pump::pump3d::Zone;
use pumpsph_geometry::shapes::Lattice;
use pumpsph_core::math::VectorOps;
use pumpsph_scene::{MotionProfile, Scene};
use pumpsph_core::D3;

fn pump_scene(dp: f64) -> Scene {
    let mut s = common::scene("pump/pump_3d.toml");
    s.numerics.dp = dp;
    s
}

#[test]
fn fluid_fills_the_wetted_volume_and_reaches_both_pipes() {
    for dp in [0.006, 0.005] {
        let scene = pump_scene(dp);
        let pm = scene.pump3d.clone().expect("[pump3d]");
        let lat = Lattice { origin: scene.domain.lattice_origin, dp, dim: 3 };
        // Wet nodes, less those behind a zone's buffer (the pipe's closed end beyond it, which
        // no fluid can reach).
        let zones: Vec<([f64; 3], [f64; 3], f64)> = scene
            .open_boundaries
            .iter()
            .filter_map(|z| match &z.surface {
                pumpsph_core::open_boundary::ZoneSurface::Plane { point, normal, .. } => Some((*point, *normal, z.layers as f64 * dp)),
                _ => None,
            })
            .collect();
        let reachable = |q: [f64; 3]| {
            zones.iter().all(|(p, n, depth)| {
                let nn = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
                let behind = -(0..3).map(|k| (q[k] - p[k]) * n[k]).sum::<f64>() / nn;
                behind <= depth + 1e-6 * dp
            })
        };
        let wet_nodes = pm.wet_nodes(&lat);
        let wet = wet_nodes.len();
        let expect = wet_nodes.iter().filter(|n| reachable(lat.point(**n))).count();
        let sim = scene.build_into::<D3>().unwrap_or_else(|e| panic!("dp {dp}: {e}"));
        let buffers: usize = sim.bodies().iter().filter(|b| b.open_boundary).map(|b| b.particle_count).sum();
        let fluid = sim.fluid().len();
        // Every reachable wet node is fluid or buffer, and nothing else is.
        assert_eq!(fluid + buffers, expect, "dp {dp}: {fluid} fluid + {buffers} buffer of {expect} reachable wet nodes ({wet} wet)");
        let camber = pm.blade_profile().camber(400);
        for s in &scene.sections {
            assert_eq!(pm.zone(s.center, dp, &camber), Zone::Wet, "section {} is not in the wetted volume", s.name);
            let near = sim.fluid().pos64.iter().any(|p| {
                let q = p.to3();
                let d: f64 = (0..3).map(|k| (q[k] - s.center[k]).powi(2)).sum();
                d.sqrt() < dp
            });
            assert!(near, "dp {dp}: no fluid at section {}", s.name);
        }
        // The pressure taps sit in the wetted volume and read a full kernel of fluid (a tap
        // whose support reaches into a wall or the blades reads a Shepard mean of fewer
        // particles; one in a wall reads nothing).
        assert!(scene.probes.len() >= 20, "the station budget needs the scene's taps");
        for p in &scene.probes {
            assert_eq!(pm.zone(p.point, dp, &camber), Zone::Wet, "tap {} is not in the wetted volume", p.name);
            let v = pumpsph_core::measure::probe(&sim, p.point);
            assert!(v.kernel_sum > 0.5 && v.pressure.is_finite(), "dp {dp}: tap {} reads kernel sum {}", p.name, v.kernel_sum);
        }
        for z in &scene.open_boundaries {
            if let pumpsph_core::open_boundary::ZoneSurface::Plane { point, .. } = &z.surface {
                assert_eq!(pm.zone(*point, dp, &camber), Zone::Wet, "zone {} is not in the wetted volume", z.name);
            }
        }
        println!("dp {dp}: {fluid} fluid, {} boundary particles, {wet} wet nodes", sim.boundary().len());
    }
}

fn load_edited(from: &str, to: &str) -> String {
    let path = common::config("pump/pump_3d.toml");
    let text = std::fs::read_to_string(&path).expect("read");
    assert!(text.contains(from), "fixture lacks `{from}`");
    let edited = text.replacen(from, to, 1);
    match Scene::from_toml(&edited, "bad_pump.toml", path.parent().expect("dir")) {
        Ok(_) => panic!("`{to}` was accepted"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_pump_values_name_the_field_and_range() {
    let e = load_edited("d3 = 0.335", "d3 = 0.3");
    assert!(e.contains("bad_pump.toml") && e.contains("pump3d.d3") && e.contains("(0.319, 100]"), "{e}");
    let e = load_edited("volute_width = 0.05", "volute_width = 0.01");
    assert!(e.contains("pump3d.volute_width") && e.contains("b2"), "{e}");
    let e = load_edited("blades = 7", "blades = 0");
    assert!(e.contains("pump3d.blades") && e.contains("[1, 40]"), "{e}");
    let e = load_edited("axis = [0.0, 0.0, 1.0]", "axis = [0.0, 0.0, -1.0]");
    assert!(e.contains("bodies[1].axis") && e.contains("counter-clockwise"), "{e}");
    let e = load_edited("dp = 0.005", "dp = 0.007");
    assert!(e.contains("pump3d.beta1_deg") && e.contains("slit") && e.contains("1.5 dp"), "{e}");
    let e = load_edited("center = [0.0, 0.0, 0.0]\naxis", "center = [0.01, 0.0, 0.0]\naxis");
    assert!(e.contains("bodies[1].center") && e.contains("pump3d.center"), "{e}");
    let e = load_edited("tongue_thickness = 0.012", "tongue_thickness = 0.0004");
    assert!(e.contains("pump3d.tongue_thickness"), "{e}");
    let e = load_edited("integral_time = 0.01", "integral_time = 0.0");
    assert!(e.contains("open_boundaries[0].integral_time") && e.contains("(0, 1000]"), "{e}");
    let e = load_edited("velocity = { mode = \"matched\", zone = \"valve\" }", "velocity = { mode = \"throughput\" }");
    assert!(e.contains("open_boundaries[0].velocity.mode") && e.contains("only an outlet"), "{e}");
    let e = load_edited("[pump3d]", "[pump3d_unused]");
    assert!(e.contains("pump3d_unused"), "{e}");
}

#[test]
fn coarse_3d_pump_starts_with_the_loads_of_a_pump() {
    let mut scene = pump_scene(0.006);
    let imp = scene.bodies.iter().position(|b| b.name == "impeller").expect("impeller");
    // A quick start (2 ms to 1450 rpm) so that a CI-sized run (about 470 steps) sees the
    // impeller work. Measured 2026-12-17 (simulate, 0.1 ms series) over the first ms at full
    // speed: torque -460 to -630 N m, discharge flow 2.6e-3 rising to 1.2e-2 m3/s, p_d - p_s
    // 220-260 kPa (the start-up's pressure wave; it falls to 2 kPa by 5 ms, so the window
    // must not be moved later without a new look). The earlier 5 ms start with a 6-10 ms
    // window took 1 550 steps. With the valve's speed from the flux it absorbs (2026-12-17):
    // -515 N m, 5.3e-3 m3/s and 207 kPa over the window.
    scene.bodies[imp].profile = Some(MotionProfile { rpm: vec![[0.0, 0.0], [0.002, 1450.0]], velocity: [0.0; 3] });
    let mut sim = scene.build_into::<D3>().expect("build");
    let id = sim.body_id("impeller").expect("body");
    let sec = |name: &str| scene.sections.iter().find(|s| s.name == name).expect("section").clone();
    let (suction, discharge) = (sec("suction"), sec("discharge"));
    let (t0, t1) = (0.002, 0.003);
    let (mut t, mut torque, mut q_d, mut dp) = (0.0, 0.0, 0.0, 0.0);
    while sim.time() < t1 {
        let now = sim.time();
        scene.apply_profiles(&mut sim, now).expect("profile");
        let info = sim.step().unwrap_or_else(|e| panic!("3D pump blew up: {e}"));
        if info.time > t0 {
            let s = pumpsph_core::measure::section(&sim, &suction);
            let d = pumpsph_core::measure::section(&sim, &discharge);
            t += info.dt;
            torque += sim.bodies()[id].axial_torque() * info.dt;
            q_d += d.flow_rate * info.dt;
            dp += (d.pressure - s.pressure) * info.dt;
        }
    }
    let (torque, q_d, dp) = (torque / t, q_d / t, dp / t);
    let angle = sim.bodies()[id].angle;
    println!("{} steps; over {t0}-{t1} s: torque {torque:.1} N m, discharge flow {q_d:.2e} m3/s, p_d - p_s {dp:.0} Pa, angle {angle:.3} rad", sim.step_count());
    assert!(angle > 0.0, "positive rpm must turn the impeller counter-clockwise about +z (angle {angle})");
    assert!(torque < 0.0, "the fluid torque must oppose the rotation: {torque} N m");
    assert!(dp > 0.0, "the discharge pressure must exceed the suction pressure: {dp} Pa");
    assert!(q_d > 0.0, "the flow must start out of the discharge: {q_d} m3/s");
}
