//! The interaction loops against each other and against the equations' definitions.

use super::*;
use crate::equations::interaction;
use crate::math::{SymTensor, D2, D3};
use crate::params::{DensityDiffusion, Shifting, ShiftingMode, Viscosity};

fn lcg(seed: &mut u64) -> f64 {
    *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    (*seed >> 11) as f64 / (1u64 << 53) as f64
}

/// A jittered block of fluid with random velocities and densities on a boundary floor.
fn block<D: Dim>(viscosity: Viscosity, delta: DensityDiffusion) -> Simulation<D> {
    let dp = 0.01;
    let n = if D::D == 3 { [22usize, 18, 16] } else { [90, 70, 1] };
    let mut setup = Setup::default();
    setup.numerics.dp = dp;
    setup.physics.viscosity = viscosity;
    setup.physics.density_diffusion = delta;
    setup.physics.shifting = Shifting { mode: ShiftingMode::Full, coefficient: 2.0, free_surface_threshold: None, free_surface_bulk: None, continuity: false };
    setup.physics.speed_ref = 1.0;
    setup.checks.penetration_fraction = 0.0;
    setup.domain = ([-1.0; 3], [2.0; 3]);
    let mut sim = Simulation::<D>::new(setup).expect("sim");
    let mut seed = 5u64;
    let mut fluid = Vec::new();
    for i in 0..n[0] {
        for j in 0..n[1] {
            for k in 0..n[2] {
                let mut p = [(i as f64 + 0.5) * dp, (j as f64 + 0.5) * dp, if D::D == 3 { (k as f64 + 0.5) * dp } else { 0.0 }];
                for c in p.iter_mut().take(D::D) {
                    *c += 0.2 * dp * (lcg(&mut seed) - 0.5);
                }
                fluid.push(p);
            }
        }
    }
    sim.add_fluid(&fluid, [0.0; 3]);
    let floor = sim.add_body("floor", BodyMotionKind::Fixed, [0.0; 3], [0.0, 0.0, 1.0]).expect("body");
    let up = D::D - 1;
    let mut wall = Vec::new();
    for i in 0..n[0] {
        for k in 0..n[2] {
            for l in 1..3 {
                let mut p = [(i as f64 + 0.5) * dp, 0.0, (k as f64 + 0.5) * dp];
                p[up] = -(l as f64) * dp;
                if D::D == 2 {
                    p[2] = 0.0;
                }
                wall.push(p);
            }
        }
    }
    sim.add_boundary(floor, &wall).expect("wall");
    for i in 0..sim.fluid.len() {
        let mut v = [0.0f64; 3];
        for c in v.iter_mut().take(D::D) {
            *c = lcg(&mut seed) - 0.5;
        }
        sim.fluid.vel[i] = D::V::from3([v[0] as f32, v[1] as f32, v[2] as f32]);
        sim.fluid.rho[i] = (1000.0 + 10.0 * (lcg(&mut seed) - 0.5)) as f32;
    }
    sim
}

/// The symmetric fluid loop (each pair once, shares scattered) gives what the gather loop
/// (each particle all its pairs) gives, for every output, to float rounding: same pairs,
/// equal and opposite forces, the other side's diffusion, shifting and strain terms.
fn symmetric_equals_gather<D: Dim>(viscosity: Viscosity, delta: DensityDiffusion) {
    let mut sim = block::<D>(viscosity, delta);
    assert!(sim.fluid.len() >= interaction::SYMMETRIC_MIN, "too small for the symmetric loop");
    sim.force_gather = true;
    sim.interact().expect("gather");
    let gather = sim.fluid_out.clone();
    sim.force_gather = false;
    sim.interact().expect("symmetric");
    let sym = &sim.fluid_out;
    let scale = |f: &dyn Fn(&FluidOut<D>) -> f32| gather.iter().map(|o| f(o).abs()).fold(0.0f32, f32::max);
    type Field<D> = (&'static str, Box<dyn Fn(&FluidOut<D>) -> f32>);
    let fields: Vec<Field<D>> = vec![
        ("ace", Box::new(|o: &FluidOut<D>| o.ace.length_squared().sqrt())),
        ("ar", Box::new(|o: &FluidOut<D>| o.ar)),
        ("gradc", Box::new(|o: &FluidOut<D>| o.gradc.length_squared().sqrt())),
        ("divr", Box::new(|o: &FluidOut<D>| o.divr)),
        ("strain", Box::new(|o: &FluidOut<D>| o.strain.components().iter().map(|c| c.abs()).sum())),
        ("min_bd2", Box::new(|o: &FluidOut<D>| o.min_bd2.min(1.0))),
    ];
    let mut compared = 0;
    for (name, f) in &fields {
        let s = scale(f.as_ref());
        for (i, (g, y)) in gather.iter().zip(sym).enumerate() {
            let d = match *name {
                "ace" => (g.ace - y.ace).length_squared().sqrt(),
                "gradc" => (g.gradc - y.gradc).length_squared().sqrt(),
                "strain" => g.strain.components().iter().zip(y.strain.components()).map(|(a, b)| (a - b).abs()).sum(),
                _ => (f(g) - f(y)).abs(),
            };
            assert!(d <= 2e-4 * s.max(1e-12), "{name} of particle {i}: gather {} symmetric {} (scale {s})", f(g), f(y));
            compared += 1;
        }
    }
    for (i, (g, y)) in gather.iter().zip(sym).enumerate() {
        assert_eq!(g.nearest, y.nearest, "nearest boundary particle of {i}");
    }
    // Kept with one particle of each pair: only the total and the maximum count.
    let total = |v: &[FluidOut<D>]| v.iter().map(|o| o.neighbours as u64).sum::<u64>();
    assert_eq!(total(&gather), total(sym), "total neighbour count");
    let vmax = |v: &[FluidOut<D>]| v.iter().map(|o| o.visc).fold(0.0f32, f32::max);
    assert_eq!(vmax(&gather), vmax(sym), "largest viscous dt term");
    assert!(compared > 0);
}

#[test]
fn symmetric_loop_equals_gather_3d_laminar_sps_fourtakas_shifting() {
    symmetric_equals_gather::<D3>(
        Viscosity::Laminar { nu: 1e-3, sps: true, smagorinsky: 0.12, blin: 0.0066, no_slip: false },
        DensityDiffusion::Fourtakas2019 { delta: 0.1 },
    );
}

#[test]
fn symmetric_loop_equals_gather_2d_artificial_molteni_shifting() {
    symmetric_equals_gather::<D2>(Viscosity::Artificial { alpha: 0.1 }, DensityDiffusion::Molteni2009 { delta: 0.1 });
}

/// The tensile correction adds to each particle's acceleration exactly Monaghan's term,
/// `-sum_b m (W_ab/W(dp))^4 (R_a + R_b) grad_a W_ab` with `R = P/rho^2 (0.01 if P > 0,
/// else -0.2)`, over its fluid and wall neighbours (brute force, f64), in the gather and
/// the symmetric loop, and the walls take the reaction. (That it changes nothing when off
/// is what the benchmark's state hashes show.)
fn tensile_term_as_monaghans<D: Dim>(kernel_kind: KernelKind) {
    for gather in [true, false] {
        let mut sim = block::<D>(
            Viscosity::Laminar { nu: 1e-3, sps: true, smagorinsky: 0.12, blin: 0.0066, no_slip: false },
            DensityDiffusion::Molteni2009 { delta: 0.1 },
        );
        sim.setup.numerics.kernel = kernel_kind;
        sim.force_gather = gather;
        sim.interact().expect("off");
        let (off_f, off_b) = (sim.fluid_out.clone(), sim.bound_out.clone());
        sim.setup.physics.tensile_correction = true;
        sim.interact().expect("on");
        let c = sim.consts;
        let (cs, wc) = (CubicSpline::new(c.h, D::D), WendlandC2::new(c.h, D::D));
        let (w, gf) = (
            |r: f64| match kernel_kind {
                KernelKind::CubicSpline => cs.w(r as Real) as f64,
                KernelKind::WendlandC2 => wc.w(r as Real) as f64,
            },
            |r: f64| match kernel_kind {
                KernelKind::CubicSpline => cs.grad_factor(r as Real) as f64,
                KernelKind::WendlandC2 => wc.grad_factor(r as Real) as f64,
            },
        );
        let w_dp = w(c.dp as f64);
        let r_of = |rho: f32| {
            let (p, rho) = (c.pressure(rho) as f64, rho as f64);
            p / (rho * rho) * if p > 0.0 { 0.01 } else { -0.2 }
        };
        let na = sim.grid.bound_active;
        let pts: Vec<([f64; 3], f64)> = (sim.fluid.pos.iter().zip(&sim.fluid.rho))
            .chain(sim.bound.pos[..na].iter().zip(&sim.bound.rho[..na]))
            .map(|(p, rho)| (p.to3().map(|x| x as f64), r_of(*rho)))
            .collect();
        let nf = sim.fluid.len();
        let support = c.support as f64;
        // Expected change for particle a: over fluid neighbours (and walls, for a fluid a).
        let expected = |a: usize| {
            let (pa, ra) = pts[a];
            let mut d = [0.0f64; 3];
            let others = if a < nf { 0..pts.len() } else { 0..nf };
            for b in others {
                let (pb, rb) = pts[b];
                let dr = [pa[0] - pb[0], pa[1] - pb[1], pa[2] - pb[2]];
                let r = (dr[0] * dr[0] + dr[1] * dr[1] + dr[2] * dr[2]).sqrt();
                if b == a || r >= support {
                    continue;
                }
                let fab = (w(r) / w_dp).powi(4);
                for k in 0..3 {
                    d[k] -= c.mass as f64 * fab * (ra + rb) * dr[k] * gf(r);
                }
            }
            d
        };
        let got = |a: usize| {
            let (on, off) = if a < nf { (sim.fluid_out[a].ace, off_f[a].ace) } else { (sim.bound_out[a - nf].ace, off_b[a - nf].ace) };
            let (on, off) = (on.to3(), off.to3());
            [(on[0] - off[0]) as f64, (on[1] - off[1]) as f64, (on[2] - off[2]) as f64]
        };
        let all: Vec<([f64; 3], [f64; 3])> = (0..pts.len()).map(|a| (expected(a), got(a))).collect();
        let norm = |v: [f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        let scale = all.iter().map(|(e, _)| norm(*e)).fold(0.0, f64::max);
        assert!(scale > 1e-4, "the block must have pairs close enough for the term to matter: {scale}");
        for (a, (e, g)) in all.iter().enumerate() {
            let err = norm([e[0] - g[0], e[1] - g[1], e[2] - g[2]]);
            assert!(err <= 0.02 * scale, "{kernel_kind:?} gather={gather} particle {a} (fluid: {}): expected {e:?}, got {g:?}", a < nf);
        }
    }
}

#[test]
fn tensile_correction_adds_monaghans_term_3d_cubic() {
    tensile_term_as_monaghans::<D3>(KernelKind::CubicSpline);
}

#[test]
fn tensile_correction_adds_monaghans_term_2d_wendland() {
    tensile_term_as_monaghans::<D2>(KernelKind::WendlandC2);
}

/// Summation density `sum_b m W_ab` over all fluid and boundary particles (brute force, f64
/// positions) at every fluid and every boundary particle.
fn summation_densities<D: Dim>(sim: &Simulation<D>) -> (Vec<f64>, Vec<f64>) {
    let (c, w) = (CubicSpline::new(sim.consts.h, D::D), WendlandC2::new(sim.consts.h, D::D));
    let kernel = sim.setup.numerics.kernel;
    let k = |r: Real| match kernel {
        KernelKind::CubicSpline => c.w(r),
        KernelKind::WendlandC2 => w.w(r),
    };
    let m = sim.consts.mass as f64;
    let all: Vec<[f64; 3]> = sim.fluid.pos64.iter().chain(&sim.bound.pos64).map(|p| p.to3()).collect();
    let at = |q: [f64; 3]| {
        all.iter()
            .map(|p| {
                let r = ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt();
                m * k(r as Real) as f64
            })
            .sum::<f64>()
    };
    (sim.fluid.pos64.iter().map(|p| at(p.to3())).collect(), sim.bound.pos64.iter().map(|p| at(p.to3())).collect())
}

/// The density change `shift_continuity` gives for small shifts is the change of the
/// summation density that moving the particles by them makes, at fluid and wall particles
/// alike (first order in the shift: shifts of 0.1 % of a spacing, tolerance 2 % of the
/// largest change).
#[test]
fn shifts_in_continuity_change_density_as_the_summation_density_changes() {
    let mut sim = block::<D2>(Viscosity::Artificial { alpha: 0.1 }, DensityDiffusion::None);
    sim.setup.physics.shifting.continuity = true;
    sim.interact().expect("interact");
    let dp = sim.setup.numerics.dp;
    let mut seed = 11u64;
    let shifts: Vec<<D2 as Dim>::V> = (0..sim.fluid.len())
        .map(|_| {
            let (x, y) = (lcg(&mut seed) - 0.5, lcg(&mut seed) - 0.5);
            <D2 as Dim>::V::from3([(2e-3 * dp * x) as f32, (2e-3 * dp * y) as f32, 0.0])
        })
        .collect();
    let (df, db) = sim.shift_densities(&shifts);
    assert_eq!((df.len(), db.len()), (sim.fluid.len(), sim.grid.bound_active));
    let (f0, b0) = summation_densities(&sim);
    for (p, s) in sim.fluid.pos64.iter_mut().zip(&shifts) {
        *p += <D2 as Dim>::widen(*s);
    }
    let (f1, b1) = summation_densities(&sim);
    let scale = df.iter().chain(&db).map(|d| d.abs() as f64).fold(0.0, f64::max);
    assert!(scale > 0.1, "the shifts change no density ({scale})");
    for (i, d) in df.iter().enumerate() {
        let fd = f1[i] - f0[i];
        assert!((fd - *d as f64).abs() < 0.02 * scale, "fluid {i}: summation changes by {fd:.5}, the pass gives {d:.5} (scale {scale:.4})");
    }
    for (i, d) in db.iter().enumerate() {
        let fd = b1[i] - b0[i];
        assert!((fd - *d as f64).abs() < 0.02 * scale, "wall {i}: summation changes by {fd:.5}, the pass gives {d:.5} (scale {scale:.4})");
    }
}

/// The per-particle loads that snapshots write sum to the body loads.
#[test]
fn boundary_loads_sum_to_the_body_force() {
    let mut sim = block::<D2>(Viscosity::Artificial { alpha: 0.1 }, DensityDiffusion::Molteni2009 { delta: 0.1 });
    sim.step().expect("step");
    let mut sum = [0.0f64; 3];
    for i in 0..sim.bound.len() {
        let f = sim.boundary_load(i);
        for k in 0..3 {
            sum[k] += f[k];
        }
    }
    let body = sim.bodies[0].force;
    assert!(body[1].abs() > 1.0, "the floor carries the block ({body:?})");
    for k in 0..3 {
        assert!((sum[k] - body[k]).abs() <= 1e-9 * body[1].abs(), "component {k}: particles {sum:?}, body {body:?}");
    }
}
