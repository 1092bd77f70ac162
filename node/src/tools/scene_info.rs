//! `pumpsph scene-info`: build a scene and print its particle counts per body and its derived
//! constants.

use std::path::PathBuf;

use clap::Args;
use pumpsph_scene::build;

use crate::error::Result;

/// `pumpsph scene-info` arguments.
#[derive(Debug, Args)]
pub struct SceneInfoArgs {
    /// Scene file.
    pub scene: PathBuf,
    /// Particle spacing (m) instead of the scene's.
    #[arg(long)]
    pub dp: Option<f64>,
}

/// Build and report.
///
/// # Errors
/// The scene cannot be loaded or built.
pub fn run(a: SceneInfoArgs) -> Result<i32> {
    let scene = super::load_scene(&a.scene, a.dp)?;
    let t0 = std::time::Instant::now();
    let sim = build(&scene)?;
    println!("scene {} at dp = {} m, built in {:.2} s", scene.scene.name, scene.numerics.dp, t0.elapsed().as_secs_f64());
    println!("fluid     {}", sim.fluid_count());
    for b in sim.bodies() {
        println!("body      {:<12} {:>9} particles ({:?})", b.name, b.particle_count, b.kind);
    }
    println!("total     {}", sim.fluid_count() + sim.boundary_count());
    let setup = sim.setup();
    let c = &setup.numerics;
    println!(
        "h = {:.5} m, c0 = {:.2} m/s",
        c.coefh * (scene.scene.dimensions as f64).sqrt() * c.dp,
        setup.physics.c0.unwrap_or(setup.physics.coefsound * setup.physics.speed_ref)
    );
    Ok(0)
}
