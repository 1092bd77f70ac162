//! Loads on bodies are consistent with the momentum equation: in a closed tank the torque on
//! the paddle plus the torque on the walls, both about the paddle's shaft, equals minus the rate
//! of change of the fluid's angular momentum about it (within 1 % over a window), under both
//! schemes. Measured (2026-12-24): WCSPH 0.04 %, DFSPH 0.0 % (per step to 1e-4). The torque a
//! body reports is about its own centre (the tank's is the origin), so the tank's is moved to
//! the shaft with its force: a test that added the two as they are passed WCSPH, whose net
//! force on the tank is small, and missed DFSPH's by 5 %, whose confined pressure rings.

use crate::common;

use pumpsph_core::params::{DfsphParams, Integrator};
use pumpsph_core::D2;
use pumpsph_scene::Scene;

#[test]
fn paddle_torque_balances_fluid_angular_momentum() {
    paddle(|_| {});
}

#[test]
fn dfsph_paddle_torque_balances_fluid_angular_momentum() {
    paddle(|s| {
        s.numerics.integrator = Integrator::Dfsph(DfsphParams::default());
    });
}

/// The paddle as a sheet wall, one particle thick (`simulation::sheets`): its loads are the
/// boundary loop's mirror of the fluid's sheet pairs, at the pressure each fluid particle
/// extrapolates to the sheet.
#[test]
fn sheet_paddle_torque_balances_fluid_angular_momentum() {
    paddle(|s| {
        s.bodies[1].parts = vec![pumpsph_scene::PartSpec::Sheet { corner: [0.075, 0.15, 0.0], edges: vec![[0.15, 0.0, 0.0]] }];
    });
}

/// The paddle scene (edited) over 0.2-0.5 s: the loads' impulse against the fluid's change of
/// angular momentum.
fn paddle(edit: impl Fn(&mut Scene)) {
    let mut scene = common::scene("validation/paddle_torque_2d.toml");
    edit(&mut scene);
    let mut sim = scene.build_into::<D2>().expect("build");
    let c = [0.15, 0.15, 0.0];
    let (t1, t2) = (0.2, 0.5);
    let mut l1 = None;
    let mut impulse_paddle = 0.0;
    let mut impulse_walls = 0.0;
    while sim.time() < t2 {
        let t_before = sim.time();
        scene.apply_profiles(&mut sim, t_before).expect("profile");
        if t_before >= t1 && l1.is_none() {
            l1 = Some((t_before, sim.fluid_angular_momentum(c)[2]));
        }
        let info = sim.step().expect("step");
        // Loads are those of the interaction at the start of the step; they act over dt.
        if l1.is_some() {
            let b = sim.bodies();
            impulse_paddle += torque_about(&b[1], c) * info.dt;
            impulse_walls += torque_about(&b[0], c) * info.dt;
        }
    }
    let (ta, la) = l1.expect("window");
    let lb = sim.fluid_angular_momentum(c)[2];
    let dl = lb - la;
    let loads = impulse_paddle + impulse_walls;
    println!(
        "window {ta:.3}-{:.3} s: dL = {dl:.4e}, -(impulse of paddle + walls) = {:.4e} (paddle {impulse_paddle:.4e}, walls {impulse_walls:.4e})",
        sim.time(),
        -loads
    );
    assert!(dl.abs() > 1e-4, "the paddle must spin the fluid up (dL = {dl})");
    let err = (dl + loads).abs() / dl.abs();
    assert!(err < 0.01, "torque balance off by {:.2} %", err * 100.0);
    // The fluid resists the paddle: torque on the paddle opposes its rotation.
    assert!(impulse_paddle < 0.0);
}

/// A body's torque about the z axis through `c` (its own is about its centre).
fn torque_about(b: &pumpsph_core::bodies::Body, c: [f64; 3]) -> f64 {
    b.torque[2] + (b.center[0] - c[0]) * b.force[1] - (b.center[1] - c[1]) * b.force[0]
}
