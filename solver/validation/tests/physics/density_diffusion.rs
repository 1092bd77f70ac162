//! The delta term smooths density: at the crest of a density bump it is negative, and it
//! matches delta h c0 times the Laplacian of the bump (Molteni & Colagrossi 2009).

use pumpsph_core::bodies::BodyMotionKind;
use pumpsph_geometry::shapes::{Lattice, Region, Shape};
use pumpsph_core::neighbours::Periodicity;
use pumpsph_core::params::{DensityDiffusion, Integrator, TimeStep, Viscosity};
use pumpsph_core::{Setup, Simulation, D2};

/// d rho / dt at the centre of a Gaussian bump in fluid at rest.
fn drho_dt_at_crest(delta: DensityDiffusion) -> (f64, f64) {
    let dp = 0.001;
    let l = 0.06;
    let mut setup = Setup::default();
    setup.numerics.dp = dp;
    setup.numerics.coefh = 1.5;
    setup.numerics.integrator = Integrator::Symplectic;
    setup.numerics.time_step = TimeStep::Fixed { dt: 1e-8 };
    setup.physics.gravity = [0.0; 3];
    setup.physics.speed_ref = 1.0;
    setup.physics.coefsound = 10.0;
    setup.physics.viscosity = Viscosity::Artificial { alpha: 0.0 };
    setup.physics.density_diffusion = delta;
    setup.periodicity = Periodicity { axes: [Some((0.0, l)), Some((0.0, l)), None] };
    setup.domain = ([0.0; 3], [l, l, 0.0]);
    setup.checks.penetration_fraction = 0.0;
    let mut sim = Simulation::<D2>::new(setup).expect("sim");
    let lat = Lattice { origin: [0.5 * dp, 0.5 * dp, 0.0], dp, dim: 2 };
    let nodes = Region { shapes: vec![Shape::Box { lo: [0.0; 3], hi: [l - 0.5 * dp, l - 0.5 * dp, 0.0] }], minus: vec![] }.fill(&lat);
    let pts: Vec<[f64; 3]> = nodes.iter().map(|n| lat.point(*n)).collect();
    sim.add_fluid(&pts, [0.0; 3]);
    // A body is not needed; make sure an empty one does not disturb anything.
    sim.add_body("none", BodyMotionKind::Fixed, [0.0; 3], [0.0, 0.0, 1.0]).expect("body");
    let (amp, sigma) = (1.0, 0.008);
    let c = [0.5 * l, 0.5 * l];
    let rho = move |p: [f64; 3]| 1000.0 + amp * (-((p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2)) / (sigma * sigma)).exp();
    sim.set_fluid_density_with(rho);
    let crest = nodes
        .iter()
        .position(|n| (lat.point(*n)[0] - c[0]).abs() < 0.6 * dp && (lat.point(*n)[1] - c[1]).abs() < 0.6 * dp)
        .expect("crest");
    let id = sim.fluid().id[crest];
    // At rest the continuity term vanishes: what remains is the diffusion term alone.
    let rates = sim.evaluate_rates().expect("rates");
    let rate = rates.iter().find(|r| r.0 == id).expect("crest id").2;
    // Laplacian of the Gaussian at its centre in 2D: -4 A / sigma^2.
    let c0 = sim.constants().c0 as f64;
    let h = sim.constants().h as f64;
    let expect = match delta {
        DensityDiffusion::Molteni2009 { delta } | DensityDiffusion::Fourtakas2019 { delta } => delta * h * c0 * (-4.0 * amp / (sigma * sigma)),
        DensityDiffusion::None => 0.0,
    };
    (rate, expect)
}

#[test]
fn density_bump_decays_under_delta() {
    let (rate, expect) = drho_dt_at_crest(DensityDiffusion::Molteni2009 { delta: 0.1 });
    println!("Molteni: drho/dt at crest = {rate:.4} kg/m^3/s, delta h c0 lap(rho) = {expect:.4}");
    assert!(rate < 0.0, "the crest must lose density (got {rate})");
    assert!((rate - expect).abs() < 0.1 * expect.abs(), "rate {rate} vs {expect}");
    let (none, _) = drho_dt_at_crest(DensityDiffusion::None);
    assert!(none.abs() < 1e-3 * expect.abs(), "without delta and at rest the density must not change: {none}");
    // Fourtakas without gravity is Molteni.
    let (f, _) = drho_dt_at_crest(DensityDiffusion::Fourtakas2019 { delta: 0.1 });
    assert!((f - rate).abs() < 1e-3 * rate.abs(), "{f} vs {rate}");
}
