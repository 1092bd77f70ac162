//! Render a 2D scene (or a one-particle slab of a 3D one) to PNG: boundary particles grey,
//! open-boundary buffers green, fluid coloured by speed; optionally after running to a time.
//! A quick look at generated geometry and flow without ParaView.
//!
//! ```text
//! cargo run --release -p pumpsph-solver --example plot_scene -- SCENE.toml OUT.png [--dp DP] [--time T] [--slab x|y|z=VALUE]
//! ```
//! In 3D `--slab` picks the particles within dp/2 of the plane AXIS = VALUE (default z = 0) and
//! draws them in the other two axes.

use plotters::prelude::*;
use pumpsph_solver::scene::{build, Scene};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() < 2 {
        eprintln!("usage: plot_scene SCENE.toml OUT.png [--dp DP] [--time T]");
        std::process::exit(2);
    }
    let opt = |name: &str| args.iter().position(|a| a == name).and_then(|i| args.get(i + 1)).and_then(|s| s.parse::<f64>().ok());
    let mut scene = Scene::load(std::path::Path::new(&args[0])).unwrap_or_else(|e| {
        eprintln!("error: {e}");
        std::process::exit(2)
    });
    if let Some(dp) = opt("--dp") {
        scene = scene.with_dp(dp).unwrap_or_else(|e| {
            eprintln!("error (with --dp {dp}): {e}");
            std::process::exit(2)
        });
    }
    let mut sim = build(&scene).unwrap_or_else(|e| {
        eprintln!("error: {e}");
        std::process::exit(2)
    });
    let t_end = opt("--time").unwrap_or(0.0);
    while sim.time() < t_end {
        let t = sim.time();
        if let Err(e) = scene.apply_profiles_dyn(sim.as_mut(), t).and_then(|_| sim.step().map(|_| ())) {
            eprintln!("stopped at t = {:.4} s: {e}", sim.time());
            break;
        }
    }
    // The drawn axes (a, b) and the slab filter.
    let slab = args.iter().position(|a| a == "--slab").and_then(|i| args.get(i + 1)).map(String::as_str).unwrap_or("z=0");
    let Some((axis, value)) = slab.split_once('=').and_then(|(a, v)| Some((["x", "y", "z"].iter().position(|n| *n == a)?, v.parse::<f64>().ok()?)))
    else {
        eprintln!("error: --slab must be x=VALUE, y=VALUE or z=VALUE (m), got {slab}");
        std::process::exit(2)
    };
    let (axis, ia, ib) = if scene.scene.dimensions == 2 { (2, 0, 1) } else { (axis, [1, 0, 0][axis], [2, 2, 1][axis]) };
    let half = 0.5 * scene.numerics.dp + 1e-9;
    let keep = |p: &[f64; 3]| scene.scene.dimensions == 2 || (p[axis] - value).abs() <= half;
    let (d_lo, d_hi) = (scene.domain.lo, scene.domain.hi);
    let (lo, hi) = ([d_lo[ia], d_lo[ib]], [d_hi[ia], d_hi[ib]]);
    let w = 1000u32;
    let h = ((hi[1] - lo[1]) / (hi[0] - lo[0]) * w as f64).round().max(100.0) as u32;
    let root = BitMapBackend::new(&args[1], (w, h)).into_drawing_area();
    root.fill(&WHITE).ok();
    let mut chart = ChartBuilder::on(&root).build_cartesian_2d(lo[0]..hi[0], lo[1]..hi[1]).expect("chart");
    let px = ((scene.numerics.dp / (hi[0] - lo[0]) * w as f64) * 0.5).ceil().max(1.0) as i32;
    let open: Vec<bool> = sim.bodies().iter().map(|b| b.open_boundary).collect();
    chart
        .draw_series(sim.boundary_positions().into_iter().filter(|(p, _)| keep(p)).map(|(p, b)| {
            let c = if open.get(b as usize).copied().unwrap_or(false) { RGBColor(40, 160, 60) } else { RGBColor(90, 90, 90) };
            Circle::new((p[ia], p[ib]), px, c.filled())
        }))
        .ok();
    let snap = sim.fluid_snapshot();
    let vmax = snap.vel.iter().map(|v| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()).fold(1e-9, f64::max);
    chart
        .draw_series(snap.pos.iter().zip(&snap.vel).filter(|(p, _)| keep(p)).map(|(p, v)| {
            let s = ((v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt() / vmax).clamp(0.0, 1.0);
            let c = RGBColor((255.0 * s) as u8, (80.0 * (1.0 - s)) as u8, (255.0 * (1.0 - s)) as u8);
            Circle::new((p[ia], p[ib]), px, c.filled())
        }))
        .ok();
    root.present().ok();
    println!(
        "{}: t = {:.4} s, {} fluid, {} boundary particles, max speed {:.3} m/s",
        args[1],
        sim.time(),
        sim.fluid_count(),
        sim.boundary_count(),
        vmax
    );
}
