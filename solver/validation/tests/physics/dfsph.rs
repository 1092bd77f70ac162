//! The incompressible scheme (DFSPH) on the WCSPH scheme's cases: still water in 2D and 3D
//! (hydrostatic pressure, a corner tap, spurious speed, the tank carrying the weight), a dam
//! break against Martin & Moyce, and a bit-identical restart.

use pumpsph_core::measure::ProbeMode;
use pumpsph_core::kernels::KernelKind;
use pumpsph_core::params::{DfsphParams, Integrator};
use pumpsph_scene::{build, Scene};

use crate::common;

/// The scene's physics under DFSPH (default settings) with the kernel it requires.
fn dfsph(scene: &mut Scene) {
    scene.numerics.integrator = Integrator::Dfsph(DfsphParams::default());
    scene.numerics.kernel = KernelKind::WendlandC2;
}

/// Still water under DFSPH: `(bottom error, corner tap error, late rms speed / sqrt(gH), mean
/// density iterations, steps)`.
fn still(rel: &str, surface: f64, probe_z: f64, corner: [f64; 3], edit: impl Fn(&mut Scene)) -> (f64, f64, f64, f64, u64) {
    let mut scene = common::scene(rel);
    dfsph(&mut scene);
    edit(&mut scene);
    let mut sim = build(&scene).expect("build");
    let g = 9.81;
    let end = scene.run.end_time;
    let d = scene.scene.dimensions;
    let m = 1000.0 * scene.numerics.dp.powi(d as i32);
    let mut vrms_late = 0.0f64;
    while sim.time() < end {
        sim.step().expect("step");
        if sim.time() > 0.7 * end {
            let vrms = (2.0 * sim.kinetic_energy() / (m * sim.fluid_count() as f64)).sqrt();
            vrms_late = vrms_late.max(vrms);
        }
    }
    let rep = sim.solver_report().expect("a DFSPH report");
    let p = sim.probe(scene.probes[0].point).pressure;
    let expect = 1000.0 * g * (surface - probe_z);
    let err = p / expect - 1.0;
    let up = d - 1;
    let tap = sim.probe_in(corner, ProbeMode::Wall).pressure;
    let tap_err = tap / (1000.0 * g * (surface - corner[up])) - 1.0;
    let weight = m * sim.fluid_count() as f64 * g;
    let fz = sim.bodies()[0].force[up];
    let vscale = (g * surface).sqrt();
    println!(
        "{rel} (DFSPH): p = {p:.1} Pa against {expect:.1} Pa ({:+.2} %), corner tap {:+.2} %, late rms speed {:.2} % of sqrt(gH), \
         tank force {fz:.2} N against the weight {weight:.2} N, {} steps (last dt {:.2e} s), mean iterations {:.2} (density) + {:.2} (divergence), {} unconverged",
        100.0 * err,
        100.0 * tap_err,
        100.0 * vrms_late / vscale,
        rep.steps,
        sim.dt(),
        rep.mean_density_iterations(),
        rep.mean_divergence_iterations(),
        rep.unconverged
    );
    assert!((fz + weight).abs() / weight < 0.01, "tank force {fz} N against the weight {weight} N");
    (err, tap_err, vrms_late / vscale, rep.mean_density_iterations(), rep.steps)
}

#[test]
fn dfsph_still_water_2d_is_hydrostatic_within_1_percent() {
    let (err, tap, v, _, _) = still("validation/still_water_2d.toml", 0.305, 0.02, [-0.005, -0.005, 0.0], |_| {});
    assert!(err.abs() < 0.01, "bottom pressure {:+.2} %", 100.0 * err);
    assert!(tap.abs() < 0.02, "corner tap {:+.2} %", 100.0 * tap);
    assert!(v < 0.01, "late rms speed {:.2} % of sqrt(gH)", 100.0 * v);
}

#[test]
fn dfsph_dambreak_2d_front_follows_martin_moyce() {
    // The coarse WCSPH case's run (a/20) under DFSPH: the same evaluator and tolerances, the
    // study's DFSPH row. Artificial viscosity 0.02: the WCSPH case's 0.1 (tuned with its sound
    // speed) holds the DFSPH front back, 10.8 % behind Martin & Moyce on average (0.05: 8.1 %,
    // 0.02: 6.0 %).
    let r = crate::validation_coarse::run_row("studies/dambreak_2d.toml", "a/20 & alpha 0.02 & DFSPH", None);
    // The run completes; at this coarse spacing (2 672 particles) the classifier calls it
    // degraded for its particle-scale density noise (99th percentile 3.7 % against 1 %).
    assert!(matches!(r.outcome, pumpsph_validation::study::Outcome::Completed | pumpsph_validation::study::Outcome::Degraded(_)), "{}", r.outcome.detail());
    let mm = r.metric("front_mm_mean_rel").expect("metric");
    let ko = r.metric("front_ko_mean_rel").expect("metric");
    assert_eq!(r.metric("front_mm_samples"), Some(15.0), "the run must cover the whole measured range");
    assert!(mm < 0.10, "front vs Martin & Moyce: mean relative error {mm:.3} (tolerance 0.10)");
    assert!(ko < 0.12, "front vs Koshizuka & Oka: mean relative error {ko:.3} (tolerance 0.12)");
}

#[test]
fn dfsph_restart_continues_bit_for_bit() {
    // A dam break (moving free surface, warm starts everywhere) stopped at step 40, saved and
    // restored into a fresh build, must reach step 80 with the same state hash as one run.
    let mut scene = common::scene("validation/dambreak_2d.toml");
    dfsph(&mut scene);
    let mut a = build(&scene).expect("build");
    for _ in 0..40 {
        a.step().expect("step");
    }
    let mut ck = Vec::new();
    a.write_checkpoint(&mut ck).expect("checkpoint");
    for _ in 0..40 {
        a.step().expect("step");
    }
    let mut b = build(&scene).expect("build");
    b.read_checkpoint(&ck, std::path::Path::new("memory")).expect("restore");
    for _ in 0..40 {
        b.step().expect("step");
    }
    assert_eq!(a.state_hash(), b.state_hash(), "restart diverged");
    assert_eq!(a.step_count(), 80);
}

#[test]
fn dfsph_still_water_3d_is_hydrostatic_within_1_percent() {
    let (err, tap, v, _, _) = still("validation/still_water_3d.toml", 0.195, 0.02, [-0.005, -0.005, -0.005], |_| {});
    assert!(err.abs() < 0.01, "bottom pressure {:+.2} %", 100.0 * err);
    assert!(tap.abs() < 0.02, "corner tap {:+.2} %", 100.0 * tap);
    assert!(v < 0.01, "late rms speed {:.2} % of sqrt(gH)", 100.0 * v);
}

#[test]
fn dfsph_solves_stopped_at_their_cap_degrade_a_study_run() {
    // The stability map's row "DFSPH at most 5 iterations": solves that stop at the cap above
    // their tolerance (but within the failure factor, so the run goes on) are reported by the
    // study's classifier, not accepted silently (measured over 0.5 s: 88 of 647 steps).
    let r = crate::validation_coarse::run_row("studies/stability_2d.toml", "DFSPH at most 5 iterations", Some(0.2));
    let detail = r.outcome.detail();
    assert!(matches!(r.outcome, pumpsph_validation::study::Outcome::Degraded(_)), "{}", detail);
    assert!(detail.contains("stopped at the iteration cap above tolerance"), "{detail}");
}

#[test]
fn dfsph_stoker_wet_bed_bore_and_plateau_match_the_shallow_water_solution() {
    // Stoker's wet-bed dam break (`studies/stoker_2d_dfsph.toml`, dp 5 mm, 2 layers in the
    // 1 cm bed, laminar viscosity without SPS, 0.5-1.5 s; about 8 s). Stoker: bore 0.982 m/s,
    // plateau 39.6 mm. Measured (2026-12-24): front 0.87 % off on average, bore speed 0.09 %,
    // plateau 1.5 % shallow (WCSPH with the paper's physics: 2.2 %, -4.0 %, -10.5 %). With nu
    // a hundred times water's the front is 3.4 % off and the bore 8.1 % slow: red.
    let r = crate::validation_coarse::run_row("studies/stoker_2d_dfsph.toml", "dp 5 mm (2 bed layers) & DFSPH, laminar (no SPS)", None);
    let [front, speed, depth] = crate::validation_coarse::stoker_errors(&r);
    assert!(front < 0.03, "bore front: mean relative error {front:.3} against Stoker (tolerance 0.03)");
    assert!(speed < 0.03, "bore speed: relative error {speed:.3} against Stoker's 0.982 m/s (tolerance 0.03)");
    assert!(depth < 0.05, "plateau depth: mean relative error {depth:.3} against Stoker's 39.6 mm (tolerance 0.05)");
}
