//! Batch-run a scene: CSV series, VTK snapshots, checkpoints, restart, progress with ETA.
//!
//! ```text
//! cargo run --release -p pumpsph-solver --example simulate -- SCENE.toml [--out DIR] [--restart CHECKPOINT] [--end-time T] [--set KEY=VALUE]...
//! ```
//!
//! `--set` overrides one field of the scene, addressed as in a study's `set` tables (dotted
//! path, array elements by index, the value in TOML syntax), for instance
//! `--set numerics.dp=0.006 --set 'bodies.1.profile.rpm=[[0.0, 0.0], [0.05, 1450.0]]'`.
//! The overridden scene is checked like a scene file, and errors name the field.

use std::path::{Path, PathBuf};

use pumpsph_solver::runner::{run_scene, RunOptions};
use pumpsph_solver::scene::Scene;
use pumpsph_solver::study::apply_overrides;

const USAGE: &str = "usage: simulate SCENE.toml [--out DIR] [--restart CHECKPOINT] [--end-time T] [--set KEY=VALUE]...";

/// `KEY=VALUE` with the value in TOML syntax, as one entry of an override table.
fn parse_set(kv: &str, set: &mut toml::Table) -> Result<(), String> {
    let (key, value) = kv.split_once('=').ok_or_else(|| format!("--set {kv}: expected KEY=VALUE"))?;
    let parsed: toml::Table =
        toml::from_str(&format!("v = {value}")).map_err(|e| format!("--set {kv}: the value is not TOML ({})", e.message()))?;
    set.insert(key.trim().to_string(), parsed["v"].clone());
    Ok(())
}

/// The scene file with the overrides applied, checked.
fn load(path: &Path, set: &toml::Table) -> pumpsph_solver::Result<Scene> {
    if set.is_empty() {
        return Scene::load(path);
    }
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| pumpsph_solver::SolverError::io(path, e))?;
    let mut table: toml::Table =
        toml::from_str(&text).map_err(|e| pumpsph_solver::SolverError::SceneSyntax { file: file.clone(), message: e.to_string() })?;
    let label = format!("{file} [with --set]");
    apply_overrides(&mut table, set, &label)?;
    Scene::from_table(&table, &label, path.parent().unwrap_or(Path::new(".")))
}

fn fail(msg: &str) -> ! {
    eprintln!("error: {msg}\n{USAGE}");
    std::process::exit(2);
}

fn main() {
    let mut args = std::env::args().skip(1);
    let mut scene_path = None;
    let mut out = None;
    let mut restart = None;
    let mut end_time = None;
    let mut set = toml::Table::new();
    while let Some(a) = args.next() {
        match a.as_str() {
            "--out" => out = args.next().map(PathBuf::from),
            "--restart" => restart = args.next().map(PathBuf::from),
            "--end-time" => {
                let v = args.next().unwrap_or_default();
                match v.parse::<f64>() {
                    Ok(t) if t.is_finite() && t > 0.0 => end_time = Some(t),
                    _ => fail(&format!("--end-time {v:?}: expected a positive time in seconds")),
                }
            }
            "--set" => {
                let kv = args.next().unwrap_or_default();
                if let Err(e) = parse_set(&kv, &mut set) {
                    fail(&e);
                }
            }
            "-h" | "--help" => {
                println!("{USAGE}");
                return;
            }
            s => scene_path = Some(PathBuf::from(s)),
        }
    }
    let Some(scene_path) = scene_path else { fail("no scene file given") };
    let scene = match load(&scene_path, &set) {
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
