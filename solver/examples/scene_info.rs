//! Build a scene and print its particle counts per body and its derived constants.
//!
//! ```text
//! cargo run --release -p pumpsph-solver --example scene_info -- SCENE.toml [--dp DP]
//! ```

use pumpsph_solver::scene::{build, Scene};

fn main() {
    let mut args = std::env::args().skip(1);
    let Some(path) = args.next() else {
        eprintln!("usage: scene_info SCENE.toml [--dp DP]");
        std::process::exit(2);
    };
    let mut dp = None;
    while let Some(a) = args.next() {
        if a == "--dp" {
            dp = args.next().and_then(|s| s.parse::<f64>().ok());
            if dp.is_none() {
                eprintln!("error: --dp needs a spacing in metres");
                std::process::exit(2);
            }
        }
    }
    let mut scene = match Scene::load(std::path::Path::new(&path)) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    };
    if let Some(d) = dp {
        scene = scene.with_dp(d).unwrap_or_else(|e| {
            eprintln!("error (with --dp {d}): {e}");
            std::process::exit(2)
        });
    }
    let t0 = std::time::Instant::now();
    let sim = match build(&scene) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    };
    println!("scene {} at dp = {} m, built in {:.2} s", scene.scene.name, scene.numerics.dp, t0.elapsed().as_secs_f64());
    println!("fluid     {}", sim.fluid_count());
    for b in sim.bodies() {
        println!("body      {:<12} {:>9} particles ({:?})", b.name, b.particle_count, b.kind);
    }
    println!("total     {}", sim.fluid_count() + sim.boundary_count());
    let c = &sim.setup().numerics;
    println!("h = {:.5} m, c0 = {:.2} m/s", c.coefh * (scene.scene.dimensions as f64).sqrt() * c.dp, sim.setup().physics.c0.unwrap_or(sim.setup().physics.coefsound * sim.setup().physics.speed_ref));
}
