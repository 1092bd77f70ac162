//! `pumpsph plot`: render a 2D scene (or a one-particle slab of a 3D one) to PNG: boundary
//! particles grey, open-boundary buffers green, fluid coloured by speed (blue slow, red at the
//! run's top speed); optionally after running to a time. A quick look at generated geometry
//! and flow without ParaView.

use std::path::PathBuf;

use clap::Args;
use plotters::prelude::*;
use pumpsph_scene::build;

use crate::error::{NodeError, Result};

/// `pumpsph plot` arguments.
#[derive(Debug, Args)]
pub struct PlotArgs {
    /// Scene file.
    pub scene: PathBuf,
    /// Output PNG.
    pub out: PathBuf,
    /// Particle spacing (m) instead of the scene's.
    #[arg(long)]
    pub dp: Option<f64>,
    /// Run to this simulated time (s) before drawing.
    #[arg(long, default_value_t = 0.0)]
    pub time: f64,
    /// In 3D, draw the particles within dp/2 of the plane AXIS=VALUE (m), in the other two axes.
    #[arg(long, default_value = "z=0", value_parser = parse_slab)]
    pub slab: (usize, f64),
}

fn parse_slab(s: &str) -> std::result::Result<(usize, f64), String> {
    s.split_once('=')
        .and_then(|(a, v)| Some((["x", "y", "z"].iter().position(|n| *n == a)?, v.parse::<f64>().ok().filter(|v| v.is_finite())?)))
        .ok_or_else(|| format!("{s:?}: expected x=VALUE, y=VALUE or z=VALUE (m)"))
}

/// Build (and run), draw, report.
///
/// # Errors
/// The scene cannot be loaded or built, or the picture cannot be written.
pub fn run(a: PlotArgs) -> Result<i32> {
    let scene = super::load_scene(&a.scene, a.dp)?;
    let mut sim = build(&scene)?;
    while sim.time() < a.time {
        let t = sim.time();
        if let Err(e) = scene.apply_profiles_dyn(sim.as_mut(), t).and_then(|_| sim.step().map(|_| ())) {
            eprintln!("stopped at t = {:.4} s: {e}", sim.time());
            break;
        }
    }
    let (axis, value) = a.slab;
    let (axis, ia, ib) = if scene.scene.dimensions == 2 { (2, 0, 1) } else { (axis, [1, 0, 0][axis], [2, 2, 1][axis]) };
    let half = 0.5 * scene.numerics.dp + 1e-9;
    let keep = |p: &[f64; 3]| scene.scene.dimensions == 2 || (p[axis] - value).abs() <= half;
    let (d_lo, d_hi) = (scene.domain.lo, scene.domain.hi);
    let (lo, hi) = ([d_lo[ia], d_lo[ib]], [d_hi[ia], d_hi[ib]]);
    let snap = sim.fluid_snapshot();
    let vmax = snap.vel.iter().map(|v| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()).fold(1e-9, f64::max);
    // The plot area keeps the domain's aspect; title and axes add their margins around it.
    let (w, title_h, x_area, y_area) = (1000u32, 40u32, 45u32, 70u32);
    let plot_w = w - y_area - 20;
    let plot_h = ((hi[1] - lo[1]) / (hi[0] - lo[0]) * plot_w as f64).round().clamp(100.0, 8000.0) as u32;
    let h = plot_h + title_h + x_area + 20;
    let draw_err = |e: String| NodeError::io(&a.out, std::io::Error::other(e));
    pumpsph_validation::chart_font::register();
    let root = BitMapBackend::new(&a.out, (w, h)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| draw_err(e.to_string()))?;
    let names = ["x", "y", "z"];
    let plane = if scene.scene.dimensions == 2 { String::new() } else { format!(", slab {} = {value} m", names[axis]) };
    let title = format!(
        "{} at t = {:.4} s{plane}: walls grey, open boundaries green, fluid by speed (blue 0, red {vmax:.3} m/s)",
        scene.scene.name,
        sim.time()
    );
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 15))
        .margin(10)
        .x_label_area_size(x_area)
        .y_label_area_size(y_area)
        .build_cartesian_2d(lo[0]..hi[0], lo[1]..hi[1])
        .map_err(|e| draw_err(e.to_string()))?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(format!("{} (m)", names[ia]))
        .y_desc(format!("{} (m)", names[ib]))
        .label_style(("sans-serif", 12))
        .draw()
        .map_err(|e| draw_err(e.to_string()))?;
    let px = ((scene.numerics.dp / (hi[0] - lo[0]) * plot_w as f64) * 0.5).ceil().max(1.0) as i32;
    let open: Vec<bool> = sim.bodies().iter().map(|b| b.open_boundary).collect();
    chart
        .draw_series(sim.boundary_positions().into_iter().filter(|(p, _)| keep(p)).map(|(p, b)| {
            let c = if open.get(b as usize).copied().unwrap_or(false) { RGBColor(40, 160, 60) } else { RGBColor(90, 90, 90) };
            Circle::new((p[ia], p[ib]), px, c.filled())
        }))
        .map_err(|e| draw_err(e.to_string()))?;
    chart
        .draw_series(snap.pos.iter().zip(&snap.vel).filter(|(p, _)| keep(p)).map(|(p, v)| {
            let s = ((v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt() / vmax).clamp(0.0, 1.0);
            let c = RGBColor((255.0 * s) as u8, (80.0 * (1.0 - s)) as u8, (255.0 * (1.0 - s)) as u8);
            Circle::new((p[ia], p[ib]), px, c.filled())
        }))
        .map_err(|e| draw_err(e.to_string()))?;
    root.present().map_err(|e| draw_err(e.to_string()))?;
    println!(
        "{}: t = {:.4} s, {} fluid, {} boundary particles, max speed {:.3} m/s",
        a.out.display(),
        sim.time(),
        sim.fluid_count(),
        sim.boundary_count(),
        vmax
    );
    Ok(0)
}
