//! Every scene file under launch_configs/ parses, builds and runs at least one step.

mod common;

use pumpsph_solver::scene::{build, Scene};

fn scene_files(dir: &std::path::Path, out: &mut Vec<std::path::PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            scene_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "toml") {
            let text = std::fs::read_to_string(&p).unwrap_or_default();
            // Scene files have a [scene] table; node configurations are tested by the node.
            if text.lines().any(|l| l.trim() == "[scene]") {
                out.push(p);
            }
        }
    }
}

#[test]
fn every_scene_in_launch_configs_runs_a_step() {
    let mut files = Vec::new();
    scene_files(&common::config(""), &mut files);
    files.sort();
    assert!(files.len() >= 5, "expected the validation scenes, found {files:?}");
    for f in &files {
        let scene = match Scene::load(f) {
            Ok(s) => s,
            // Scenes that use the paper's pump geometry read it from ../shared, which a checkout
            // need not have: they are skipped (not failed) when it is absent.
            Err(e) if e.to_string().contains("shared/data/geometry") && e.to_string().contains("file not found") => {
                println!("skipping {}: {e}", f.display());
                continue;
            }
            Err(e) => panic!("{e}"),
        };
        if scene.fluid.iter().any(|fl| fl.flood.is_some()) && std::env::var_os("PUMPSPH_SMOKE_ALL").is_none() {
            // Mesh-flood scenes with millions of particles are built in their own tests.
            println!("skipping build of {} (set PUMPSPH_SMOKE_ALL=1)", f.display());
            continue;
        }
        let mut sim = build(&scene).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        sim.step().unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        println!("{}: {} fluid + {} boundary particles, dt = {:.3e} s", f.display(), sim.fluid_count(), sim.boundary_count(), sim.dt());
    }
}

/// The 2D pump's flood fill stays inside the casing at every spacing of its resolution study:
/// the fluid count follows the passage area (7 289 particles at 6 mm, scaling as 1/dp^2, within
/// 15 %). At dp = 5 mm a wall lying midway between two lattice rows once rasterised to neither
/// row and the flood filled the whole box (26 072 particles).
#[test]
fn pump_2d_flood_stays_inside_the_casing_at_every_study_spacing() {
    let path = common::config("pump/pump_2d.toml");
    for dp in [0.007, 0.006, 0.005, 0.0045, 0.004] {
        let mut scene = Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
        scene.numerics.dp = dp;
        let sim = build(&scene).unwrap_or_else(|e| panic!("dp {dp}: {e}"));
        let expect = 7289.0 * (0.006 / dp) * (0.006 / dp);
        let n = sim.fluid_count() as f64;
        assert!((n - expect).abs() < 0.15 * expect, "dp {dp}: {n} fluid particles, expected about {expect:.0}");
    }
}
