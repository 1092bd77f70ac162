//! Open boundaries: a fixed-speed inlet and an extrapolated outlet carry the prescribed flux
//! through a straight 2D channel without gaining or losing fluid. (The matched, closed-loop
//! inlet is exercised by the 2D pump test.)

use pumpsph_solver::scene::Scene;
use pumpsph_solver::D2;

fn channel(inlet: &str, outlet: &str) -> Scene {
    let text = format!(
        r#"
[scene]
name = "channel"
dimensions = 2
[numerics]
dp = 0.01
[physics]
gravity = [0.0, 0.0, 0.0]
speed_ref = 1.0
coefsound = 20.0
viscosity = {{ model = "artificial", alpha = 0.02 }}
density_diffusion = {{ model = "molteni2009", delta = 0.1 }}
# A background pressure keeps the start-up expansion wave out of the tensile range.
background_pressure = 20000.0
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
"#
    );
    Scene::from_toml(&text, "channel.toml", std::path::Path::new(".")).expect("scene")
}

/// Run to `t_end`, returning the time-averaged mid-section flow over the second half and the
/// fluid counts at the start and end.
fn run(scene: &Scene, t_end: f64) -> (f64, usize, usize, pumpsph_solver::Simulation<D2>) {
    let mut sim = scene.build_into::<D2>().expect("build");
    let n0 = sim.fluid().len();
    let (mut q, mut tw) = (0.0, 0.0);
    while sim.time() < t_end {
        let info = sim.step().unwrap_or_else(|e| panic!("step: {e}"));
        if info.time > 0.5 * t_end {
            let s = pumpsph_solver::measure::section(&sim, &scene.sections[0]);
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
    // Tolerance 4 %: the planar inlet deletes fluid that flows back into it (about 3 % of the
    // nominal flux here, `backflow` below), so the channel carries 97 % of u h. Measured
    // 2.4-3.0 % low; the spread comes from rounding alone (same scene, particles summed in
    // another order). A fixed-density inlet delivered 30 % too little and failed this.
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
