//! The parametric 3D pump (launch_configs/pump/pump_3d.toml): the scene fills exactly the
//! wetted volume, its sections and zones sit in the pipes and its pressure taps in the flow
//! path, and bad design values name their field; and at its settled operating point (from a
//! committed checkpoint at 0.08 s: reaching it from rest takes about 40 min alone on 2 cores at
//! 6 mm) it delivers its study's flow, head and torque.

use crate::common;

use pumpsph_pump::pump3d::Zone;
use pumpsph_geometry::shapes::Lattice;
use pumpsph_core::math::VectorOps;
use pumpsph_scene::Scene;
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
            if p.mode == pumpsph_core::measure::ProbeMode::Wall {
                // A flange tap on a pipe wall: within a spacing of the wetted volume, and wet.
                let near = [-1.0, 1.0].iter().any(|s| (0..3).any(|a| {
                    let mut q = p.point;
                    q[a] += s * dp;
                    pm.zone(q, dp, &camber) == Zone::Wet
                }));
                assert!(near, "wall tap {} is not on the wetted volume's surface", p.name);
                let v = pumpsph_core::measure::probe_in(&sim, p.point, p.mode);
                assert!(v.pressure.is_finite(), "dp {dp}: wall tap {} reads dry (fluid kernel sum {})", p.name, v.kernel_sum);
                continue;
            }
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

/// The 3D pump at its settled operating point: from the committed checkpoint
/// `launch_configs/pump/states/pump_3d_6mm_z63.ckpt.zst` (this scene at 6 mm, zeta 63, from
/// rest to 1450 rpm at 0.05 s, written at 0.08 s; README in that folder), 3 ms (half a blade
/// passing, 360 steps, about 80 s alone on 2 cores; 5 ms gave 109.3 m3/h, 18.46 m, -94.7 N m). Over that window water goes from
/// suction to discharge at the committed study's rate, the flanges carry the same flow (mass
/// balance), the head rises by the study's amount, the fluid torque opposes the rotation with
/// the study's magnitude, and the flanges' hydraulic power stays below the shaft power.
/// Reference: study `pump_3d_walls_6mm`, run 1 (two casing layers, the scene's), over
/// 0.07-0.085 s: 108.4 m3/h, 18.30 m (sd 0.3-0.6 m between samples), -98.5 N m
/// (docs/2026-12-22-pump-3d-casing-walls.md). An impeller stopped or turned backwards
/// reverses the torque and loses the head within the window; one that pumps half as well
/// misses the flow and head bands. The flange taps on the pipe walls (wall probes) must read
/// the sections' static pressure rise within 5 %.
#[test]
fn settled_pump_delivers_the_studys_operating_point() {
    use pumpsph_core::measure::pump::PumpReading;
    let mut scene = pump_scene(0.006);
    let imp = scene.bodies.iter().position(|b| b.name == "impeller").expect("impeller");
    scene.bodies[imp].profile = Some(pumpsph_scene::MotionProfile { rpm: vec![[0.0, 0.0], [0.05, 1450.0]], velocity: [0.0; 3] });
    let mut sim = scene.build_into::<D3>().expect("build");
    common::restart(&mut sim, "pump/states/pump_3d_6mm_z63.ckpt.zst");
    let t0 = sim.time();
    assert!((t0 - 0.08).abs() < 1e-4, "the checkpoint is at {t0} s");
    let rho0 = sim.constants().rho0 as f64;
    let id = sim.body_id("impeller").expect("body");
    let sec = |name: &str| scene.sections.iter().find(|s| s.name == name).expect("section").clone();
    let (suction, discharge) = (sec("suction"), sec("discharge"));
    let n0 = sim.fluid().len();
    let tap = |name: &str| scene.probes.iter().find(|p| p.name == name).expect("flange tap").point;
    let (suction_tap, discharge_tap) = (tap("suction_tap"), tap("discharge_tap"));
    let wall = pumpsph_core::measure::ProbeMode::Wall;
    let (mut t, mut qs, mut qd, mut head, mut torque, mut shaft, mut hydraulic) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    let (mut dp_sections, mut dp_taps, mut tap_time) = (0.0, 0.0, 0.0);
    while sim.time() < t0 + 0.003 {
        let now = sim.time();
        scene.apply_profiles(&mut sim, now).expect("profile");
        let info = sim.step().unwrap_or_else(|e| panic!("pump blew up: {e}"));
        let s = pumpsph_core::measure::section(&sim, &suction);
        let d = pumpsph_core::measure::section(&sim, &discharge);
        let body = &sim.bodies()[id];
        let r = PumpReading {
            p_suction: s.pressure,
            p_discharge: d.pressure,
            v_suction: s.mean_velocity,
            v_discharge: d.mean_velocity,
            q_discharge: d.flow_rate,
            torque: body.axial_torque(),
            omega: body.omega,
            dz: 0.0,
        };
        let p = r.point(rho0, None);
        t += info.dt;
        qs += s.flow_rate * info.dt;
        qd += d.flow_rate * info.dt;
        head += p.head * info.dt;
        torque += r.torque * info.dt;
        shaft += p.shaft_power * info.dt;
        hydraulic += p.hydraulic_power * info.dt;
        let ts = pumpsph_core::measure::probe_in(&sim, suction_tap, wall).pressure;
        let td = pumpsph_core::measure::probe_in(&sim, discharge_tap, wall).pressure;
        if ts.is_finite() && td.is_finite() {
            dp_taps += (td - ts) * info.dt;
            dp_sections += (d.pressure - s.pressure) * info.dt;
            tap_time += info.dt;
        }
    }
    let (dp_taps, dp_sections) = (dp_taps / tap_time.max(1e-30), dp_sections / tap_time.max(1e-30));
    let (qs, qd, head, torque) = (3600.0 * qs / t, 3600.0 * qd / t, head / t, torque / t);
    let eta = hydraulic / shaft;
    println!("3D pump, {t0:.3}-{:.4} s: suction {qs:.1} m3/h, discharge {qd:.1} m3/h, head {head:.2} m, torque {torque:.1} N m, efficiency {eta:.3}, fluid {n0} -> {}", sim.time(), sim.fluid().len());
    assert!(sim.bodies()[id].omega > 0.0, "the impeller turns counter-clockwise about +z");
    assert!((qd / 108.4 - 1.0).abs() < 0.10, "discharge flow {qd:.1} m3/h: the study's 108.4 within 10 %");
    assert!((qs - qd).abs() < 0.05 * qd, "mass balance: suction {qs:.1} against discharge {qd:.1} m3/h (tolerance 5 %)");
    assert!((head / 18.30 - 1.0).abs() < 0.15, "head {head:.2} m: the study's 18.30 within 15 %");
    assert!(torque < 0.0 && (torque / -98.5 - 1.0).abs() < 0.10, "torque {torque:.1} N m: the study's -98.5 within 10 %");
    assert!(eta > 0.0 && eta < 1.0, "hydraulic / shaft power {eta:.3} must lie in (0, 1)");
    // The flange taps on the pipe walls (wall probes) read the sections' static pressure
    // rise: in a straight pipe the static pressure is uniform across the section.
    println!("flange taps: {:.1} kPa rise against the sections' {:.1} kPa, wet {:.0} % of the window", 1e-3 * dp_taps, 1e-3 * dp_sections, 100.0 * tap_time / t);
    assert!(tap_time >= 0.9 * t, "the flange taps must read wet through the window ({:.0} %)", 100.0 * tap_time / t);
    assert!((dp_taps / dp_sections - 1.0).abs() < 0.05, "flange taps' rise {dp_taps:.0} Pa against the sections' {dp_sections:.0} Pa (tolerance 5 %)");
}
