//! Loads on bodies are consistent with the momentum equation: in a closed tank the torque on
//! the paddle plus the torque on the walls equals minus the rate of change of the fluid's
//! angular momentum (within 5 % over a window).

use crate::common;

use pumpsph_core::D2;

#[test]
fn paddle_torque_balances_fluid_angular_momentum() {
    let scene = common::scene("validation/paddle_torque_2d.toml");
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
            impulse_paddle += b[1].torque[2] * info.dt;
            impulse_walls += b[0].torque[2] * info.dt;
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
    assert!(err < 0.05, "torque balance off by {:.2} %", err * 100.0);
    // The fluid resists the paddle: torque on the paddle opposes its rotation.
    assert!(impulse_paddle < 0.0);
}

