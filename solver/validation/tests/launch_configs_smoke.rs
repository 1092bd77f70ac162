//! Every scene file under launch_configs/ parses, builds and runs at least one step.

mod common;

use pumpsph_scene::{build, Scene};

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
        let scene = Scene::load(f).unwrap_or_else(|e| panic!("{e}"));
        let t0 = std::time::Instant::now();
        let mut sim = build(&scene).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        sim.step().unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        assert!(sim.fluid_count() > 0 && sim.dt() > 0.0 && sim.time() > 0.0, "{}: no fluid or no step", f.display());
        println!(
            "{}: {} fluid + {} boundary particles, dt = {:.3e} s, built and stepped in {:.1} s",
            f.display(),
            sim.fluid_count(),
            sim.boundary_count(),
            sim.dt(),
            t0.elapsed().as_secs_f64()
        );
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

/// Every impeller given as a mesh in launch_configs/ turns with its blades swept back: for each
/// moving body of a 3D scene with mesh parts and an rpm profile, the blade sweep of its meshes
/// (`pumpsph_pump::blade_sweep`) about the body's axis, signed by the profile's top speed, is not
/// clearly negative; meshes with no clear sense (|sweep| < 0.5: paddles, stirrers) are not
/// judged. The paper's pump scene once turned its impeller about -y, which runs DualSPHysics
/// 13_Pump's backward-curved blades forward (sweep -0.92).
#[test]
fn every_mesh_impeller_in_launch_configs_turns_with_its_blades_swept_back() {
    use pumpsph_core::bodies::BodyMotionKind;
    let mut files = Vec::new();
    scene_files(&common::config(""), &mut files);
    files.sort();
    let mut checked = 0;
    for f in &files {
        let Ok(scene) = Scene::load(f) else { continue };
        if scene.scene.dimensions != 3 {
            continue; // 2D meshes are sliced first; their bodies turn about +z of the slice
        }
        for b in &scene.bodies {
            let Some(profile) = b.profile.as_ref().filter(|p| b.motion == BodyMotionKind::Moving && !p.rpm.is_empty()) else { continue };
            let top = profile.rpm.iter().map(|r| r[1]).fold(0.0_f64, |m, r| if r.abs() > m.abs() { r } else { m });
            for (k, part) in b.parts.iter().enumerate() {
                let Some(mesh) = part.placed_mesh(&scene.base_dir) else { continue };
                let mesh = mesh.unwrap_or_else(|e| panic!("{}: {e}", f.display()));
                let Some(sweep) = pumpsph_pump::blade_sweep::blade_sweep(&mesh, b.center, b.axis) else { continue };
                let sweep = sweep * top.signum();
                println!("{}: body {} part {k}: blade sweep {sweep:+.3} at {top} rpm", f.display(), b.name);
                if sweep.abs() < 0.5 {
                    continue;
                }
                assert!(sweep > 0.0, "{}: body {}'s mesh part {k} turns its blades forward (sweep {sweep:+.3} for {top} rpm about {:?}): reverse the axis", f.display(), b.name, b.axis);
                checked += 1;
            }
        }
    }
    // The paper's pump (launch_configs/pump/dualsphysics_pump_3d.toml) is one.
    assert!(checked >= 1, "the paper's pump impeller was not checked");
}

/// The `.toml` files directly in `dir`, sorted.
fn toml_files(dir: &std::path::Path) -> Vec<std::path::PathBuf> {
    let mut files: Vec<_> = std::fs::read_dir(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())).flatten().map(|e| e.path()).collect();
    files.retain(|p| p.extension().is_some_and(|x| x == "toml"));
    files.sort();
    files
}

/// Every combined study (`launch_configs/studies/combined/`) reads its members' committed
/// tables and reproduces its own committed table in docs/studies: a member table rerun
/// without redrawing the combination, or a run renamed in it, fails here.
#[test]
fn every_combined_study_matches_its_committed_table() {
    let dir = common::config("studies/combined");
    let files = toml_files(&dir);
    assert!(!files.is_empty(), "no combined studies in {}", dir.display());
    let out = std::env::temp_dir().join(format!("pumpsph-combined-{}", std::process::id()));
    for f in &files {
        let spec = pumpsph_validation::study::CombineSpec::load(f).unwrap_or_else(|e| panic!("{e}"));
        pumpsph_validation::study::combine_studies(f, &out).unwrap_or_else(|e| panic!("{e}"));
        let name = &spec.combined.name;
        let fresh = std::fs::read_to_string(out.join(format!("{name}.csv"))).expect("combined table");
        let committed_path = dir.join("../../../docs/studies").join(format!("{name}.csv"));
        let committed = std::fs::read_to_string(&committed_path).unwrap_or_else(|e| panic!("{}: {e}", committed_path.display()));
        assert_eq!(fresh, committed, "{}: redraw it with `study --combine {} --out docs/studies`", committed_path.display(), f.display());
    }
    let _ = std::fs::remove_dir_all(&out);
}

/// Every study file (`launch_configs/studies/*.toml`) resolves: each variant's overrides reach
/// fields of its scene, the scenes pass their checks, and the case finds what it measures
/// (sections, bodies, probes, a window inside the run). A study otherwise finds a bad `set`
/// path or a window past its end only when it starts, perhaps hours into a batch.
#[test]
fn every_study_file_resolves_every_variant() {
    let files = toml_files(&common::config("studies"));
    assert!(files.len() >= 10, "expected the shipped studies, found {files:?}");
    let mut variants = 0;
    for f in &files {
        variants += pumpsph_validation::study::check_study(f).unwrap_or_else(|e| panic!("{}: {e}", f.display())).len();
    }
    println!("{} study files, {variants} variants", files.len());
}
