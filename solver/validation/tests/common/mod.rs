//! Shared helpers for the solver's integration tests.
#![allow(dead_code)]

use std::path::PathBuf;

use pumpsph_scene::Scene;

/// Path of a file under the workspace's `launch_configs/`.
pub fn config(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../launch_configs").join(rel)
}

/// Load a scene from `launch_configs/`.
pub fn scene(rel: &str) -> Scene {
    Scene::load(&config(rel)).unwrap_or_else(|e| panic!("{rel}: {e}"))
}

/// Load a scene and modify its TOML text first (for resolution variants).
pub fn scene_with(rel: &str, edit: impl Fn(&mut toml::Table)) -> Scene {
    let path = config(rel);
    let text = std::fs::read_to_string(&path).expect("read scene");
    let mut table: toml::Table = text.parse().expect("parse scene");
    edit(&mut table);
    let base = path.parent().expect("parent").to_path_buf();
    Scene::from_toml(&toml::to_string(&table).expect("serialise"), &path.display().to_string(), &base)
        .unwrap_or_else(|e| panic!("{rel}: {e}"))
}

/// Set `table[section][key] = value`.
pub fn set(table: &mut toml::Table, section: &str, key: &str, value: toml::Value) {
    table.get_mut(section).and_then(|t| t.as_table_mut()).expect("section").insert(key.into(), value);
}

/// Continue `sim` from the committed checkpoint `launch_configs/<rel>` (zstd-compressed when
/// its name ends in `.zst`). The scene must be the one that wrote it.
pub fn restart<D: pumpsph_core::math::Dim>(sim: &mut pumpsph_core::Simulation<D>, rel: &str) {
    let path = config(rel);
    let raw = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let bytes = if rel.ends_with(".zst") { zstd::decode_all(&raw[..]).unwrap_or_else(|e| panic!("{}: {e}", path.display())) } else { raw };
    pumpsph_core::io::checkpoint::read_into(sim, &bytes, &path).unwrap_or_else(|e| panic!("{e}"));
}
