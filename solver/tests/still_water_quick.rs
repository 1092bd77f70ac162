use pumpsph_solver::bodies::BodyMotionKind;
use pumpsph_solver::geometry::shapes::{tank_walls, Lattice, Region, Shape};
use pumpsph_solver::measure::probe;
use pumpsph_solver::params::*;
use pumpsph_solver::{Setup, Simulation, D2};

#[test]
fn quick_column_2d() {
    let dp = 0.01;
    let hgt = 0.3;
    let mut setup = Setup::default();
    setup.numerics.dp = dp;
    setup.physics.gravity = [0.0, -9.81, 0.0];
    setup.physics.speed_ref = (9.81f64 * hgt).sqrt();
    setup.physics.coefsound = 10.0;
    setup.physics.density_diffusion = DensityDiffusion::Fourtakas2019 { delta: 0.1 };
    setup.domain = ([-0.1, -0.1, -1.0], [0.5, 0.6, 1.0]);
    let mut sim = Simulation::<D2>::new(setup).unwrap();
    let lat = Lattice { origin: [0.0; 3], dp, dim: 2 };
    let walls = tank_walls(&lat, [-0.02, -0.02, 0.0], [0.32, 0.5, 0.0], 3, &["+y".into()]);
    let tank = sim.add_body("tank", BodyMotionKind::Fixed, [0.0; 3], [0.0, 0.0, 1.0]).unwrap();
    let wp: Vec<[f64; 3]> = walls.iter().map(|n| lat.point(*n)).collect();
    sim.add_boundary(tank, &wp).unwrap();
    let fill = Region { shapes: vec![Shape::Box { lo: [0.01, 0.01, 0.0], hi: [0.29, 0.29, 0.0] }], minus: vec![] };
    let fp: Vec<[f64; 3]> = fill.fill(&lat).iter().map(|n| lat.point(*n)).collect();
    sim.add_fluid(&fp, [0.0; 3]);
    sim.set_hydrostatic_density(hgt - 0.005);
    println!("fluid {} bound {}", sim.fluid().len(), sim.boundary().len());
    while sim.time() < 1.0 {
        sim.step().unwrap();
    }
    let p = probe(&sim, [0.15, 0.03, 0.0]);
    let ke = sim.kinetic_energy();
    println!("t={} steps={} p={:?} expect {} ke={}", sim.time(), sim.step_count(), p, 1000.0 * 9.81 * (0.295 - 0.03), ke);
    println!("force on tank {:?}", sim.bodies()[0].force);
}
