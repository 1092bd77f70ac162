//! Open boundaries: a fixed-speed inlet and a pressure outlet carry the prescribed flux
//! through a straight 2D channel without gaining or losing fluid; a pressure inlet and a
//! throttled pressure outlet drive the analytic column flow whatever the pressure level, and
//! the density coupling is shown failing on a high level. (The matched inlet is exercised by
//! the 2D pump test.)

use pumpsph_scene::Scene;
use pumpsph_core::D2;

/// Light artificial viscosity (alpha 0.02).
const ARTIFICIAL: &str = r#"{ model = "artificial", alpha = 0.02 }"#;

/// The `[scene]`, `[numerics]` and `[physics]` tables the channels share: 2D, dp 1 cm, no
/// gravity, c0 = 20 `speed_ref`, the given viscosity, density diffusion, and a background
/// pressure (it keeps the start-up expansion wave out of the tensile range).
fn header(name: &str, speed_ref: f64, background: f64, viscosity: &str) -> String {
    format!(
        r#"
[scene]
name = "{name}"
dimensions = 2
[numerics]
dp = 0.01
[physics]
gravity = [0.0, 0.0, 0.0]
speed_ref = {speed_ref}
coefsound = 20.0
viscosity = {viscosity}
density_diffusion = {{ model = "molteni2009", delta = 0.1 }}
background_pressure = {background}
"#
    )
}

fn channel(inlet: &str, outlet: &str) -> Scene {
    Scene::from_toml(&channel_text(inlet, outlet), "channel.toml", std::path::Path::new(".")).expect("scene")
}

fn channel_text(inlet: &str, outlet: &str) -> String {
    format!(
        r#"{}
[domain]
lo = [-0.1, -0.1, 0.0]
hi = [0.7, 0.2, 0.0]
[[bodies]]
name = "walls"
motion = "fixed"
parts = [{{ kind = "tank_walls", lo = [-0.05, -0.03, 0.0], hi = [0.65, 0.13, 0.0], layers = 3, open = ["-x", "+x"] }}]
[[open_boundaries]]
name = "in"
kind = "inlet"
surface = {{ shape = "plane", point = [0.05, 0.05, 0.0], normal = [1.0, 0.0, 0.0], half_width = 0.06 }}
{inlet}
[[open_boundaries]]
name = "out"
kind = "outlet"
surface = {{ shape = "plane", point = [0.55, 0.05, 0.0], normal = [-1.0, 0.0, 0.0], half_width = 0.06 }}
{outlet}
[[fluid]]
shapes = [{{ type = "box", lo = [0.05, 0.0, 0.0], hi = [0.55, 0.1, 0.0] }}]
[[sections]]
name = "mid"
center = [0.3, 0.05, 0.0]
normal = [1.0, 0.0, 0.0]
outline = {{ shape = "rectangle", u = [0.0, 1.0, 0.0], half_u = 0.06 }}
"#,
        header("channel", 1.0, 2.0e4, ARTIFICIAL)
    )
}

/// Run to `t_end`, returning the time-averaged mid-section flow over the second half and the
/// fluid counts at the start and end.
fn run(scene: &Scene, t_end: f64) -> (f64, usize, usize, pumpsph_core::Simulation<D2>) {
    let mut sim = scene.build_into::<D2>().expect("build");
    let n0 = sim.fluid().len();
    let (mut q, mut tw) = (0.0, 0.0);
    while sim.time() < t_end {
        let info = sim.step().unwrap_or_else(|e| panic!("step: {e}"));
        if info.time > 0.5 * t_end {
            let s = pumpsph_core::measure::section(&sim, &scene.sections[0]);
            q += s.flow_rate * info.dt;
            tw += info.dt;
        }
    }
    let n1 = sim.fluid().len();
    (q / tw, n0, n1, sim)
}

#[test]
fn fixed_inlet_and_extrapolated_outlet_carry_the_prescribed_flux() {
    let u = 0.5;
    let scene = channel(&format!("velocity = {{ mode = \"fixed\", speed = {u} }}"), "pressure = 2e4");
    let (q, n0, n1, sim) = run(&scene, 3.0);
    // The channel between the wall particles' surfaces (half a spacing off the last layer).
    let height = 0.11;
    let expected = u * height;
    let states: Vec<_> = sim.open_boundaries().map(|(s, st)| (s.name.clone(), st.clone())).collect();
    println!("mid-section Q = {q:.5} m^2/s (expected {expected:.5}); fluid {n0} -> {n1}; zones {states:?}");
    // Tolerance 4 %: the planar inlet deletes fluid that flows back into it (`backflow`
    // below). Measured 0.2 % low with 11 particles deleted (2026-12-16); 2.4-3.0 % low before
    // the walls beside the zones carried the front density, the spread from rounding alone
    // (same scene, particles summed in another order). A fixed-density inlet delivered 30 %
    // too little and failed this.
    assert!((q - expected).abs() < 0.04 * expected, "flux {q} vs {expected} (tolerance 4 %)");
    assert!((n1 as f64 - n0 as f64).abs() < 0.02 * n0 as f64, "fluid count {n0} -> {n1} (tolerance 2 %)");
    let created = states[0].1.transferred as f64;
    let absorbed = states[1].1.transferred as f64;
    // Every particle is accounted for: created, absorbed, deleted as backflow, or still there.
    let backflow = (states[0].1.backflow + states[1].1.backflow) as f64;
    assert_eq!(n1 as f64, n0 as f64 + created - absorbed - backflow, "particle bookkeeping");
    assert!(created > 0.5 * (3.0 * expected / 1e-4), "too few particles created: {created}");
    assert!((created - absorbed).abs() < 0.05 * created, "created {created} vs absorbed {absorbed}");
}

#[test]
fn each_boundary_particle_keeps_its_load_when_an_outlet_drops_buffer_particles() {
    // The loads that snapshots write (`boundary_load`) must belong to the particle they are
    // written with. An outlet drops the buffer particles that pass its far end after the
    // interaction; before the loads followed that reordering, every particle after the first
    // dropped one carried its neighbour's load, so a snapshot's loads summed per body missed
    // the body loads (in the 3D pump, the impeller's torque read -116 against -89 N m).
    // A sealed, full tank beside the channel stretches the cell grid (it spans the fluid) past
    // the outlet's buffer, so the dropped particles sit among active ones, as in the pump.
    let text = channel_text("velocity = { mode = \"fixed\", speed = 0.5 }", "pressure = 2e4").replace("hi = [0.7, 0.2, 0.0]", "hi = [0.9, 0.4, 0.0]")
        + r#"
[[bodies]]
name = "tank"
motion = "fixed"
parts = [{ kind = "tank_walls", lo = [0.45, 0.2, 0.0], hi = [0.8, 0.3, 0.0], layers = 3 }]
[[fluid]]
shapes = [{ type = "box", lo = [0.48, 0.23, 0.0], hi = [0.77, 0.27, 0.0] }]
"#;
    let scene = Scene::from_toml(&text, "channel_and_tank.toml", std::path::Path::new(".")).expect("scene");
    let mut sim = scene.build_into::<D2>().expect("build");
    let out = sim.body_id("out").expect("outlet body");
    let mut drops = 0;
    for _ in 0..800 {
        let before = sim.bodies()[out].particle_count;
        sim.step().unwrap_or_else(|e| panic!("step: {e}"));
        let dropped = sim.bodies()[out].particle_count < before;
        drops += dropped as usize;
        let mut sums = vec![[0.0f64; 3]; sim.bodies().len()];
        for i in 0..sim.boundary().len() {
            let f = sim.boundary_load(i);
            for k in 0..3 {
                sums[sim.boundary().body[i] as usize][k] += f[k];
            }
        }
        for (b, sum) in sim.bodies().iter().zip(&sums) {
            let scale = b.force.iter().map(|x| x.abs()).fold(1e-3, f64::max);
            for (k, (s, f)) in sum.iter().zip(&b.force).take(2).enumerate() {
                assert!(
                    (s - f).abs() <= 1e-6 * scale,
                    "step {} (outlet dropped buffer particles: {dropped}): body {} component {k}: particles' loads sum to {s:.6}, the body's load is {f:.6}",
                    sim.step_count(), b.name
                );
            }
        }
    }
    assert!(drops > 0, "the outlet never dropped a buffer particle in 800 steps: the test did not exercise the reordering");
}

#[test]
fn an_outlet_takes_the_fluid_that_passes_beside_or_behind_its_buffer() {
    // The outlet's lateral extent (half_width 0.035 m about y = 0.05) leaves the channel's
    // outer rows (y = 0.005 and 0.095, 0.045 m off its axis) outside it, as fluid pressed into the
    // wall beside a valve whose extent is the pipe's radius; a block of fluid starts behind
    // the buffer (x 0.60-0.61, its far end at 0.59). Both are cut off from the flow: the
    // outlet must take them (within a kernel support of the buffer), not let them collect
    // beyond it. Before, the rows passed (measured 2026-12-16: 8 fluid particles beyond
    // x = 0.59 at 0.2 s, up to 14 on the way; now none).
    let text = channel("velocity = { mode = \"fixed\", speed = 0.5 }", "pressure = 2e4")

        .to_toml();
    let mut table: toml::Table = toml::from_str(&text).expect("toml");
    table["open_boundaries"][1]["surface"]["half_width"] = toml::Value::Float(0.035);
    let block: toml::Table = toml::from_str("shapes = [{ type = \"box\", lo = [0.6, 0.04, 0.0], hi = [0.61, 0.06, 0.0] }]").expect("toml");
    table["fluid"].as_array_mut().expect("fluid").push(toml::Value::Table(block));
    let scene = Scene::from_toml(&toml::to_string(&table).expect("toml"), "channel.toml", std::path::Path::new(".")).expect("scene");
    let mut sim = scene.build_into::<D2>().expect("build");
    let beyond = |sim: &pumpsph_core::Simulation<D2>| sim.fluid().pos64.iter().filter(|p| p.x > 0.59).count();
    let start = beyond(&sim);
    assert!(start >= 2, "the block behind the buffer was not built ({start} particles)");
    let mut most = 0;
    while sim.time() < 0.2 {
        sim.step().unwrap_or_else(|e| panic!("step: {e}"));
        most = most.max(beyond(&sim));
    }
    let end = beyond(&sim);
    println!("fluid beyond the buffer: {start} at the start, {end} at 0.2 s, at most {most} after the first step");
    assert_eq!(end, 0, "{end} fluid particles collected beyond the outlet's buffer");
}

/// A frictionless pipe flow between a pressure inlet (`p_bg + 10 kPa`) and a throttled
/// pressure outlet (`p_bg`, zeta 4): a 2D channel periodic across, so no walls, 0.5 m between
/// the zone surfaces. The analytic column `rho L dU/dt = dp - zeta rho U^2 / 2` gives
/// `U(t) = U_inf tanh(t / tau)` with `U_inf = sqrt(2 dp / (zeta rho))` = 2.236 m/s and
/// `tau = rho L U_inf / dp` = 0.112 s. With `walls` the channel is closed across by fixed
/// walls 3 layers thick instead, 0.11 m apart, with laminar viscosity (its boundary layers,
/// `sqrt(nu t)` < 1 mm, leave the column's analytic speed within a fraction of a per cent).
fn column(background: f64, coupling: &str, walls: bool, outlet_velocity: &str) -> Scene {
    let (p_in, p_out) = (background + 1.0e4, background);
    let section = |name: &str, x: f64| {
        format!(
            "[[sections]]\nname = \"{name}\"\ncenter = [{x}, 0.05, 0.0]\nnormal = [1.0, 0.0, 0.0]\noutline = {{ shape = \"rectangle\", u = [0.0, 1.0, 0.0], half_u = 0.06 }}\n"
        )
    };
    let text = format!(
        r#"{}
{}
[[open_boundaries]]
name = "in"
kind = "inlet"
surface = {{ shape = "plane", point = [0.05, 0.045, 0.0], normal = [1.0, 0.0, 0.0], half_width = 0.06 }}
pressure = {p_in}
coupling = "{coupling}"
[[open_boundaries]]
name = "out"
kind = "outlet"
surface = {{ shape = "plane", point = [0.55, 0.05, 0.0], normal = [-1.0, 0.0, 0.0], half_width = {} }}
pressure = {p_out}
throttle_zeta = 4.0
relaxation = 0.005
coupling = "{coupling}"
velocity = {{ mode = "{outlet_velocity}" }}
[[fluid]]
shapes = [{{ type = "box", lo = [0.05, 0.0, 0.0], hi = [0.55, {}, 0.0] }}]
{}{}{}"#,
        header("column", 3.0, background, if walls { LAMINAR } else { ARTIFICIAL }),
        if walls { WALLED } else { PERIODIC },
        if walls { 0.055 } else { 0.05 },
        if walls { 0.1 } else { 0.095 },
        section("near_in", 0.1),
        section("mid", 0.3),
        section("near_out", 0.5)
    );
    Scene::from_toml(&text, "column.toml", std::path::Path::new(".")).expect("scene")
}

/// Laminar viscosity with SPS, water's.
const LAMINAR: &str = r#"{ model = "laminar", nu = 1.0e-6, sps = true }"#;

/// The column's domain periodic across (no walls).
const PERIODIC: &str = "[domain]\nlo = [-0.1, 0.0, 0.0]\nhi = [0.7, 0.0999, 0.0]\nperiodic_y = [0.0, 0.1]";

/// The column between walls, open at both ends behind the zones.
const WALLED: &str = r#"[domain]
lo = [-0.1, -0.1, 0.0]
hi = [0.7, 0.2, 0.0]
[[bodies]]
name = "walls"
motion = "fixed"
parts = [{ kind = "tank_walls", lo = [-0.05, -0.03, 0.0], hi = [0.65, 0.13, 0.0], layers = 3, open = ["-x", "+x"] }]"#;

#[derive(Debug, Default)]
struct ColumnRun {
    /// Distance the fluid moved through the mid section by 0.2 s (m).
    displacement: f64,
    /// Mean speed through the mid section over 0.35-0.6 s (m/s).
    speed: f64,
    /// Mean fluid pressure 5 cm in front of the inlet and of the outlet (Pa).
    p_near_in: f64,
    p_near_out: f64,
    /// Mean zone pressures (the outlet's includes the valve).
    p_zone_in: f64,
    p_zone_out: f64,
}

fn run_column(scene: &Scene) -> ColumnRun {
    let mut sim = scene.build_into::<D2>().expect("build");
    let height = 0.1;
    let sec = |name: &str| scene.sections.iter().find(|s| s.name == name).expect("section").clone();
    let (near_in, mid, near_out) = (sec("near_in"), sec("mid"), sec("near_out"));
    let mut r = ColumnRun::default();
    let mut tw = 0.0;
    while sim.time() < 0.6 {
        let info = sim.step().unwrap_or_else(|e| panic!("step: {e}"));
        let q = pumpsph_core::measure::section(&sim, &mid).flow_rate / height;
        if info.time <= 0.2 {
            r.displacement += q * info.dt;
        }
        if info.time > 0.35 {
            let zones: Vec<f64> = sim.open_boundaries().map(|(_, st)| st.pressure).collect();
            r.speed += q * info.dt;
            r.p_near_in += pumpsph_core::measure::section(&sim, &near_in).pressure * info.dt;
            r.p_near_out += pumpsph_core::measure::section(&sim, &near_out).pressure * info.dt;
            r.p_zone_in += zones[0] * info.dt;
            r.p_zone_out += zones[1] * info.dt;
            tw += info.dt;
        }
    }
    r.speed /= tw;
    r.p_near_in /= tw;
    r.p_near_out /= tw;
    r.p_zone_in /= tw;
    r.p_zone_out /= tw;
    r
}

#[test]
fn a_pressure_difference_drives_the_analytic_column_flow_whatever_the_pressure_level() {
    let (dp, zeta, rho, length): (f64, f64, f64, f64) = (1.0e4, 4.0, 1000.0, 0.5);
    let u_inf = (2.0 * dp / (zeta * rho)).sqrt();
    let tau = rho * length * u_inf / dp;
    let displacement = u_inf * tau * (0.2 / tau).cosh().ln();
    // The same drive on a 20 kPa and on a 60 kPa background: the level must not matter. The
    // valve's speed from the flux it absorbs (the 3D pump's) on both, and from the fluid in
    // front of it (`extrapolated`) on the level where it is furthest off.
    for (mode, background) in [("throughput", 2.0e4), ("throughput", 6.0e4), ("extrapolated", 2.0e4)] {
        let r = run_column(&column(background, "gradient", false, mode));
        println!("{mode}, background {background} Pa: {r:?}; analytic U_inf {u_inf:.3} m/s, displacement to 0.2 s {displacement:.4} m");
        // Measured (2026-12-17, throughput on 20 and 60 kPa): steady speed +0.4 % and +1.5 %,
        // displacement +2.0 % and +9.4 %; fluid 5 cm in front of the inlet 0.24 and 0.83 kPa
        // above it, in front of the outlet 0.09 and 0.10 kPa above the valve. Extrapolated
        // (2026-12-16, 20 and 60 kPa): +2.6 % and +0.2 %, displacement +3.9 % and +9.2 %, at
        // most 0.70 kPa off. Tolerances 6 %, 12 %, 10 % of the drive. The density coupling
        // fails all three on 60 kPa (below).
        assert!((r.speed - u_inf).abs() < 0.06 * u_inf, "steady speed {} vs {u_inf} (tolerance 6 %)", r.speed);
        assert!((r.displacement - displacement).abs() < 0.12 * displacement, "displacement {} vs {displacement} (tolerance 12 %)", r.displacement);
        assert!((r.p_near_in - r.p_zone_in).abs() < 0.1 * dp, "inlet jump: fluid {} vs zone {}", r.p_near_in, r.p_zone_in);
        assert!((r.p_near_out - r.p_zone_out).abs() < 0.1 * dp, "outlet jump: fluid {} vs zone {}", r.p_near_out, r.p_zone_out);
    }
}

#[test]
fn density_coupled_zones_hold_a_pressure_jump_on_a_high_background() {
    // Where the density coupling fails: on the 60 kPa background the outlet interface holds
    // a jump of about 5 kPa (half the drive) and the column starts 94 % short (measured
    // 2026-12-16: steady 1.32 m/s of 2.236, displacement 0.018 m of 0.281 m by 0.2 s, fluid in
    // front of the outlet 5.4 kPa above it).
    let r = run_column(&column(6.0e4, "density", false, "extrapolated"));
    println!("density coupling, 60 kPa background: {r:?}");
    assert!(r.speed < 0.7 * 2.236, "the density coupling now carries the column flow ({} m/s): update PressureCoupling's docs", r.speed);
    assert!(r.p_near_out - r.p_zone_out > 0.2e4, "no outlet jump: fluid {} vs zone {}", r.p_near_out, r.p_zone_out);
}

#[test]
fn walls_beside_the_zones_leave_the_column_flow_analytic() {
    // The same column between walls. The wall particles beside a zone's buffer see the fluid
    // on one side only; before they carried the zone's front density, the wall beside the
    // outlet compressed to 500 kPa on the 60 kPa level and the column ran at 1.72 m/s, 23 %
    // short (measured 2026-12-16). With it: 2.274 m/s (+1.7 %), the fluid 5 cm in front of the
    // inlet 0.28 kPa below it and in front of the outlet 0.24 kPa below the valve. Since the
    // zones also take the fluid pressed into the wall beside their buffers: 2.195 m/s
    // (-1.8 %), 0.34 kPa above the inlet and 0.19 kPa below the valve. With the valve's speed
    // from the flux it absorbs (as in the 3D pump): 2.214 m/s (-1.0 %), 0.27 kPa above the
    // inlet and 0.37 kPa below the valve (2026-12-17). Tolerances as for the periodic column:
    // 6 % and 10 % of the drive.
    let u_inf = (2.0 * 1.0e4 / (4.0 * 1000.0_f64)).sqrt();
    let r = run_column(&column(6.0e4, "gradient", true, "throughput"));
    let height = 0.11 / 0.1; // run_column divides the flow by 0.1 m; the walls are 0.11 m apart
    let speed = r.speed / height;
    println!("walled column, 60 kPa background: {r:?}; speed {speed:.3} m/s against {u_inf:.3}");
    assert!((speed - u_inf).abs() < 0.06 * u_inf, "steady speed {speed} vs {u_inf} (tolerance 6 %)");
    assert!((r.p_near_in - r.p_zone_in).abs() < 1.0e3, "inlet jump: fluid {} vs zone {}", r.p_near_in, r.p_zone_in);
    assert!((r.p_near_out - r.p_zone_out).abs() < 1.0e3, "outlet jump: fluid {} vs zone {}", r.p_near_out, r.p_zone_out);
}

#[test]
fn a_restart_may_change_a_zones_controls_but_not_its_geometry() {
    // A test rig moves its valve from one settled operating point to the next: a checkpoint
    // continues under another throttle, back pressure or velocity mode, but not with the
    // zone's surface moved (its buffer particles sit on the old one).
    let base = channel_text("velocity = { mode = \"fixed\", speed = 0.5 }", "pressure = 2e4\nthrottle_zeta = 4.0");
    let parse = |text: &str| Scene::from_toml(text, "channel.toml", std::path::Path::new(".")).expect("scene");
    let mut a = pumpsph_scene::build(&parse(&base)).expect("build");
    for _ in 0..5 {
        a.step().expect("step");
    }
    let mut ckpt = Vec::new();
    a.write_checkpoint(&mut ckpt).expect("checkpoint");
    let path = std::path::Path::new("rig.ckpt");
    let controls = base.replace("throttle_zeta = 4.0", "throttle_zeta = 9.0\nvelocity = { mode = \"throughput\" }\nrelaxation = 0.01").replace("pressure = 2e4", "pressure = 3e4");
    let mut b = pumpsph_scene::build(&parse(&controls)).expect("build");
    b.read_checkpoint(&ckpt, path).expect("a restart with new zone controls");
    assert_eq!(b.step_count(), 5);
    b.step().expect("step after the restart");
    let moved = base.replace("point = [0.55, 0.05, 0.0]", "point = [0.5, 0.05, 0.0]");
    let e = pumpsph_scene::build(&parse(&moved)).expect("build").read_checkpoint(&ckpt, path).expect_err("moved zone");
    assert!(e.to_string().contains("different"), "{e}");
}

#[test]
fn a_ring_inlet_deletes_the_fluid_that_passed_its_buffer_into_the_disc_inside() {
    // A 2D ring inlet (radius 0.06 m, 4 layers at dp 1 cm: the buffer fills r 0.02-0.06 m)
    // with a block of fluid in the empty disc inside it (r < 0.015 m) and one outside. Fluid
    // that passes the buffer's inner edge has no wall to stop it, gathers in the disc as a
    // free blob under tension and blew up the 2D pump at 7 mm (2026-12-21); the inlet must
    // delete it and count it as backflow, and leave the fluid outside the ring alone.
    let text = format!(
        r#"{}
[domain]
lo = [-0.2, -0.2, 0.0]
hi = [0.2, 0.2, 0.0]
[[open_boundaries]]
name = "eye"
kind = "inlet"
surface = {{ shape = "ring", center = [0.0, 0.0, 0.0], radius = 0.06 }}
layers = 4
velocity = {{ mode = "fixed", speed = 0.1 }}
[[fluid]]
shapes = [{{ type = "box", lo = [-0.01, -0.01, 0.0], hi = [0.01, 0.01, 0.0] }}, {{ type = "box", lo = [0.08, -0.04, 0.0], hi = [0.14, 0.04, 0.0] }}]
"#,
        header("ring", 1.0, 2.0e4, ARTIFICIAL)
    );
    let scene = Scene::from_toml(&text, "ring.toml", std::path::Path::new(".")).expect("scene");
    let mut sim = scene.build_into::<D2>().expect("build");
    let count = |sim: &pumpsph_core::Simulation<D2>, r0: f64, r1: f64| {
        sim.fluid().pos64.iter().filter(|p| (r0..r1).contains(&p.x.hypot(p.y))).count()
    };
    let (disc0, outside0) = (count(&sim, 0.0, 0.02), count(&sim, 0.07, 1.0));
    assert!(disc0 >= 4, "the block inside the ring was not built ({disc0} particles)");
    for _ in 0..20 {
        sim.step().unwrap_or_else(|e| panic!("step: {e}"));
    }
    let backflow = sim.open_boundaries().map(|(_, st)| st.backflow).sum::<u64>();
    let (disc1, outside1) = (count(&sim, 0.0, 0.02), count(&sim, 0.07, 1.0));
    println!("disc {disc0} -> {disc1}, outside the ring {outside0} -> {outside1}, backflow {backflow}");
    assert_eq!(disc1, 0, "{disc1} fluid particles left in the disc inside the ring's buffer");
    assert_eq!(backflow, disc0 as u64, "the deleted fluid is counted as backflow");
    assert!(outside1 >= outside0, "fluid outside the ring was deleted ({outside0} -> {outside1})");
}
