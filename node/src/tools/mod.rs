//! The batch tools of the `pumpsph` binary, beside the node itself: `simulate` (one scene to
//! CSV, VTK and checkpoints), `study` (a matrix of scene variants scored against a reference),
//! `bench` (a scene's cost and state hash), `scene-info` (particle counts and constants) and
//! `plot` (a picture of a scene). Each takes its arguments as a clap `Args` struct and returns
//! the process exit code.

pub mod bench;
pub mod plot;
pub mod scene_info;
pub mod simulate;
pub mod study;

use std::path::Path;

use pumpsph_scene::Scene;

use crate::error::{NodeError, Result};

/// The scene file at `path` with the field overrides `set` applied (dotted paths, as a study's
/// `set`), checked, and the TOML text it was built from: the file's own when `set` is empty,
/// else the amended table's. `amended_by` names the overrides' origin in errors (`--set`, a
/// node config's `[scene_set]`).
pub fn scene_with_overrides(path: &Path, set: &toml::Table, amended_by: &str) -> Result<(Scene, String)> {
    let text = std::fs::read_to_string(path).map_err(|e| NodeError::io(path, e))?;
    let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let file = path.display().to_string();
    if set.is_empty() {
        let scene = Scene::from_toml(&text, &file, &base)?;
        return Ok((scene, text));
    }
    let mut table: toml::Table = toml::from_str(&text).map_err(|e| NodeError::ConfigSyntax { file: file.clone(), message: e.to_string() })?;
    let label = format!("{file} [with {amended_by}]");
    pumpsph_validation::study::apply_overrides(&mut table, set, &label)?;
    let amended = toml::to_string(&table).map_err(|e| NodeError::ConfigSyntax { file: label.clone(), message: e.to_string() })?;
    Ok((Scene::from_table(&table, &label, &base)?, amended))
}

/// Load a scene file, optionally at another particle spacing (`--dp`).
pub(crate) fn load_scene(path: &Path, dp: Option<f64>) -> Result<Scene> {
    let scene = Scene::load(path)?;
    match dp {
        None => Ok(scene),
        Some(d) => scene.with_dp(d).map_err(|e| NodeError::ConfigValue {
            file: path.display().to_string(),
            field: "--dp".into(),
            value: d.to_string(),
            allowed: e.to_string(),
        }),
    }
}
