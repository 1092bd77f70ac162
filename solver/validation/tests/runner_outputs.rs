//! Batch runs write a CSV series, ParaView-readable VTK snapshots and checkpoints; a run
//! restarted from its checkpoint continues exactly as the uninterrupted one.

mod common;

use pumpsph_scene::batch::{run_scene, RunOptions};

fn tmpdir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("pumpsph-runner-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn series_snapshots_checkpoint_and_restart() {
    let mut scene = common::scene("validation/paddle_torque_2d.toml");
    scene.output.series_every = 0.01;
    scene.output.snapshot_every = 0.05;
    scene.output.checkpoint_every = 0.05;
    // Uninterrupted to 0.1 s.
    let full = tmpdir("full");
    let a = run_scene(&scene, &RunOptions { out_dir: full.clone(), restart: None, end_time: Some(0.1) }, |_| {}).expect("run");
    // Interrupted at 0.05 s, restarted from the checkpoint.
    let part = tmpdir("part");
    run_scene(&scene, &RunOptions { out_dir: part.clone(), restart: None, end_time: Some(0.05) }, |_| {}).expect("first half");
    let ck = part.join("checkpoint.bin");
    assert!(ck.exists());
    let b = run_scene(&scene, &RunOptions { out_dir: part.clone(), restart: Some(ck), end_time: Some(0.1) }, |_| {}).expect("second half");
    assert_eq!(a.step_count(), b.step_count());
    assert_eq!(a.state_hash(), b.state_hash(), "restart must continue bit for bit");
    let sa = std::fs::read_to_string(full.join("series.csv")).expect("series");
    let sb = std::fs::read_to_string(part.join("series.csv")).expect("series");
    assert_eq!(sa.lines().last(), sb.lines().last(), "the last sample must match");
    assert!(sa.lines().next().is_some_and(|h| h.contains("body_paddle_axial_torque_Nm")));
    assert!(sa.lines().count() >= 11, "{} rows", sa.lines().count());
    // The VTK snapshot is legacy binary polydata with one vertex per particle.
    let vtk = std::fs::read(full.join("snapshot_00001.vtk")).expect("snapshot");
    let head = String::from_utf8_lossy(&vtk[..200]);
    assert!(head.starts_with("# vtk DataFile Version 3.0") && head.contains("BINARY") && head.contains("DATASET POLYDATA"));
    let n = a.fluid_count() + a.boundary_count();
    assert!(head.contains(&format!("POINTS {n} float")), "{head}");
    // Points (12 n bytes), vertices (8 n), velocity and force (12 n each), 5 scalars (4 n
    // each), headers.
    assert!(vtk.len() > 64 * n && vtk.len() < 64 * n + 2000, "{} bytes for {n} particles", vtk.len());
    let _ = std::fs::remove_dir_all(&full);
    let _ = std::fs::remove_dir_all(&part);
}
