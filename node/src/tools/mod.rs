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
