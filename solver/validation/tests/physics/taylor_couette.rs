//! Circular Couette flow (`validation/taylor_couette_2d.toml`): an inner cylinder turning
//! inside a fixed outer one, under both schemes, at 10 and 20 particles across the gap. It
//! checks a turning wall's no-slip velocity and the torques the solver reports, against the
//! steady solution `v = A r + B / r` and `T = -4 pi mu omega R1^2 R2^2 / (R2^2 - R1^2)` on the
//! inner cylinder (+T on the outer; Landau & Lifshitz, Fluid Mechanics, section 18).
//!
//! The Lo & Shao viscous term is the divergence of the stress `mu grad v`, not of the Newtonian
//! `mu (grad v + grad v^T)`: the same force in an incompressible flow, but its pair forces act
//! along the velocity difference, not along the pair, and they do not conserve angular
//! momentum. The torque they put on a body differs from the Newtonian one by
//! `mu oint n x v dS`, which on a body turning rigidly at omega is `2 mu omega V` (V the volume,
//! in 2D the area, that its wetted surface encloses), and is zero on a fixed body. So the fixed
//! cylinder takes the Newtonian torque, and the turning one takes it plus `2 pi mu omega R1^2`
//! (37.5 % of T here). For the pumps that difference is about 1e-5 of the shaft torque or less
//! (VALIDATION.md, case 7b). The tests hold the turning cylinder to `T + 2 pi mu omega R1^2`.
//!
//! Measured (2026-12-24), 10 / 20 across:
//! - WCSPH: profile L2 7.84 / 3.68 %; outer torque -3.71 / -1.81 %; inner torque less the
//!   difference -5.9 / -3.0 % of T;
//! - DFSPH: profile L2 7.85 / 3.71 %; outer -3.90 / -2.02 %; inner -5.9 / -3.1 %.
//!
//! Tolerances at 20 across: profile 5 %, outer torque 3 %, inner torque 4 % of T; first order
//! (observed order above 0.8) for the profile.

use crate::common;

use pumpsph_core::params::{DfsphParams, Integrator};
use pumpsph_core::D2;

const R1: f64 = 1.0e-3;
const R2: f64 = 2.0e-3;
const OMEGA: f64 = 0.0125;
const NU: f64 = 1.0e-6;
const RHO: f64 = 1000.0;

/// The steady azimuthal speed at radius `r`.
fn exact_v(r: f64) -> f64 {
    let d = R2 * R2 - R1 * R1;
    -OMEGA * R1 * R1 / d * r + OMEGA * R1 * R1 * R2 * R2 / d / r
}

/// The steady Newtonian torque of the fluid on the inner cylinder per unit depth (N m / m).
fn exact_torque() -> f64 {
    -4.0 * std::f64::consts::PI * RHO * NU * OMEGA * R1 * R1 * R2 * R2 / (R2 * R2 - R1 * R1)
}

/// The difference between the Lo & Shao torque on the turning cylinder and the Newtonian one:
/// `2 mu omega` times the disc's area.
fn lo_shao_difference() -> f64 {
    2.0 * RHO * NU * OMEGA * std::f64::consts::PI * R1 * R1
}

struct Outcome {
    /// L2 error of the ring-averaged azimuthal speed at the end, relative.
    l2: f64,
    /// The inner cylinder's mean torque over the last 20 % less the Lo & Shao difference,
    /// relative to the Newtonian torque, minus 1.
    inner: f64,
    /// The outer cylinder's mean torque over the last 20 %, relative to -T, minus 1.
    outer: f64,
}

/// Run the scene at `n` particles across the gap, under DFSPH with `dfsph`.
fn run(n: usize, dfsph: bool) -> Outcome {
    let dp = (R2 - R1) / n as f64;
    let mut scene = common::scene_with("validation/taylor_couette_2d.toml", |t| {
        common::set(t, "numerics", "dp", toml::Value::Float(dp));
    });
    if dfsph {
        scene.numerics.integrator = Integrator::Dfsph(DfsphParams::default());
    }
    let mut sim = scene.build_into::<D2>().expect("build");
    let end = scene.run.end_time;
    let (mut ti, mut to, mut tw) = (0.0, 0.0, 0.0);
    while sim.time() < end {
        let t = sim.time();
        scene.apply_profiles(&mut sim, t).expect("profile");
        let info = sim.step().unwrap_or_else(|e| panic!("{e}"));
        if t >= 0.8 * end {
            let b = sim.bodies();
            ti += b[0].torque[2] * info.dt;
            to += b[1].torque[2] * info.dt;
            tw += info.dt;
        }
    }
    let mut sum = vec![0.0; n];
    let mut cnt = vec![0usize; n];
    let f = sim.fluid();
    for (p, v) in f.pos64.iter().zip(&f.vel) {
        let r = (p.x * p.x + p.y * p.y).sqrt();
        let k = (((r - R1) / dp).floor().max(0.0) as usize).min(n - 1);
        sum[k] += (p.x * v.y as f64 - p.y * v.x as f64) / r;
        cnt[k] += 1;
    }
    let (mut num, mut den) = (0.0, 0.0);
    for k in 0..n {
        if cnt[k] > 0 {
            let ve = exact_v(R1 + (k as f64 + 0.5) * dp);
            num += (sum[k] / cnt[k] as f64 - ve).powi(2);
            den += ve * ve;
        }
    }
    let (ti, to) = (ti / tw, to / tw);
    let o = Outcome { l2: (num / den).sqrt(), inner: (ti - lo_shao_difference()) / exact_torque() - 1.0, outer: to / -exact_torque() - 1.0 };
    println!(
        "circular Couette ({}), {n} across ({} fluid particles): profile L2 {:.2} %; torque inner {ti:.4e} N m/m, less 2 pi mu omega R1^2 {:+.2} % of T = {:.4e}; outer {to:.4e} ({:+.2} % of -T)",
        if dfsph { "DFSPH" } else { "WCSPH" },
        f.len(),
        100.0 * o.l2,
        100.0 * o.inner,
        exact_torque(),
        100.0 * o.outer,
    );
    o
}

fn check(dfsph: bool) {
    let o: Vec<Outcome> = [10, 20].iter().map(|&n| run(n, dfsph)).collect();
    let order = (o[0].l2 / o[1].l2).log2();
    assert!(order > 0.8, "profile convergence order {order:.2} (10 -> 20 across)");
    assert!(o[1].l2 < 0.05, "profile L2 at 20 across {:.2} % (tolerance 5 %)", 100.0 * o[1].l2);
    assert!(o[1].outer.abs() < 0.03, "fixed cylinder's torque {:+.2} % (tolerance 3 %)", 100.0 * o[1].outer);
    assert!(o[1].inner.abs() < 0.04, "turning cylinder's torque {:+.2} % (tolerance 4 %)", 100.0 * o[1].inner);
}

#[test]
fn circular_couette_torques_and_profile_match_the_steady_solution() {
    check(false);
}

#[test]
fn dfsph_circular_couette_torques_and_profile_match_the_steady_solution() {
    check(true);
}
