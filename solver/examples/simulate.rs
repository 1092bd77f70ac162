//! Batch-run a scene: CSV series, VTK snapshots, checkpoints, restart, progress with ETA.
//!
//! ```text
//! cargo run --release -p pumpsph-solver --example simulate -- SCENE.toml [--out DIR] [--restart CHECKPOINT] [--end-time T]
//! ```

use std::path::PathBuf;

use pumpsph_solver::runner::{run_scene, RunOptions};
use pumpsph_solver::scene::Scene;

fn main() {
    let mut args = std::env::args().skip(1);
    let mut scene_path = None;
    let mut out = None;
    let mut restart = None;
    let mut end_time = None;
    while let Some(a) = args.next() {
        match a.as_str() {
            "--out" => out = args.next().map(PathBuf::from),
            "--restart" => restart = args.next().map(PathBuf::from),
            "--end-time" => end_time = args.next().and_then(|s| s.parse().ok()),
            "-h" | "--help" => {
                println!("usage: simulate SCENE.toml [--out DIR] [--restart CHECKPOINT] [--end-time T]");
                return;
            }
            s => scene_path = Some(PathBuf::from(s)),
        }
    }
    let Some(scene_path) = scene_path else {
        eprintln!("usage: simulate SCENE.toml [--out DIR] [--restart CHECKPOINT] [--end-time T]");
        std::process::exit(2);
    };
    let scene = match Scene::load(&scene_path) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    };
    let out_dir = out.unwrap_or_else(|| scene.output.dir.clone().unwrap_or_else(|| PathBuf::from("out").join(&scene.scene.name)));
    let opts = RunOptions { out_dir: out_dir.clone(), restart, end_time };
    let res = run_scene(&scene, &opts, |p| {
        eprint!("\rt = {:.4} / {:.3} s, step {}, wall {:.0} s, ETA {:.0} s   ", p.time, p.end_time, p.steps, p.wall_s, p.eta_s);
    });
    eprintln!();
    match res {
        Ok(sim) => println!("done: t = {:.4} s, {} steps; output in {}", sim.time(), sim.step_count(), out_dir.display()),
        Err(e) => {
            eprintln!("error: {e} (series, failure.vtk and failure.txt are in {})", out_dir.display());
            std::process::exit(1);
        }
    }
}
