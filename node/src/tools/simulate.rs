//! `pumpsph simulate`: batch-run a scene to CSV series, VTK snapshots and checkpoints, with
//! restart and a progress line with ETA.
//!
//! `--set` overrides one field of the scene, addressed as in a study's `set` tables (dotted
//! path, array elements by index, the value in TOML syntax), for instance
//! `--set numerics.dp=0.006 --set 'bodies.1.profile.rpm=[[0.0, 0.0], [0.05, 1450.0]]'`.
//! The overridden scene is checked like a scene file, and errors name the field.

use std::path::PathBuf;

use clap::Args;
use pumpsph_scene::batch::{run_scene, RunOptions};

use crate::error::{NodeError, Result};

/// `pumpsph simulate` arguments.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// Scene file.
    pub scene: PathBuf,
    /// Output directory (default the scene's [output] dir, else out/<scene name>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Continue from a checkpoint written by an earlier run of the same scene.
    #[arg(long)]
    pub restart: Option<PathBuf>,
    /// Simulated end time (s) instead of the scene's.
    #[arg(long, value_parser = positive_seconds)]
    pub end_time: Option<f64>,
    /// Override a scene field: KEY=VALUE, the value in TOML syntax (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
}

fn positive_seconds(s: &str) -> std::result::Result<f64, String> {
    match s.parse::<f64>() {
        Ok(t) if t.is_finite() && t > 0.0 => Ok(t),
        _ => Err(format!("{s:?}: expected a positive time in seconds")),
    }
}

/// `KEY=VALUE` with the value in TOML syntax, as one entry of an override table.
pub fn parse_set(kv: &str, set: &mut toml::Table) -> Result<()> {
    let bad = |allowed: String| NodeError::ConfigValue { file: "--set".into(), field: kv.to_string(), value: kv.to_string(), allowed };
    let (key, value) = kv.split_once('=').ok_or_else(|| bad("expected KEY=VALUE".into()))?;
    let parsed: toml::Table = toml::from_str(&format!("v = {value}")).map_err(|e| bad(format!("the value is not TOML ({})", e.message())))?;
    let v = parsed.get("v").cloned().ok_or_else(|| bad("expected KEY=VALUE".into()))?;
    set.insert(key.trim().to_string(), v);
    Ok(())
}

/// Run the scene. Exit code 0 when it reached its end, 2 when the solver failed (the series,
/// `failure.vtk` and `failure.txt` are in the output directory).
///
/// # Errors
/// Bad arguments or scene, unwritable output.
pub fn run(a: SimulateArgs) -> Result<i32> {
    let mut set = toml::Table::new();
    for kv in &a.set {
        parse_set(kv, &mut set)?;
    }
    let (scene, _) = super::scene_with_overrides(&a.scene, &set, "--set")?;
    let out_dir = a.out.unwrap_or_else(|| scene.output.dir.clone().unwrap_or_else(|| PathBuf::from("out").join(&scene.scene.name)));
    let opts = RunOptions { out_dir: out_dir.clone(), restart: a.restart, end_time: a.end_time };
    let res = run_scene(&scene, &opts, |p| {
        eprint!("\rt = {:.4} / {:.3} s, step {}, wall {:.0} s, ETA {:.0} s   ", p.time, p.end_time, p.steps, p.wall_s, p.eta_s);
    });
    eprintln!();
    match res {
        Ok(sim) => {
            println!("done: t = {:.4} s, {} steps; output in {}", sim.time(), sim.step_count(), out_dir.display());
            Ok(0)
        }
        Err(e @ pumpsph_core::SolverError::Blowup { .. }) => {
            eprintln!("error: {e} (series, failure.vtk and failure.txt are in {})", out_dir.display());
            Ok(2)
        }
        Err(e) => Err(e.into()),
    }
}
