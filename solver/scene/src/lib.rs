//! # pumpsph-scene
//!
//! Scene files: TOML descriptions of geometry, physics, numerics, measurements and outputs,
//! and their build into a simulation ([`build`]) and a batch run ([`batch`]).
//!
//! Unknown fields are errors (serde `deny_unknown_fields`), methods are chosen by string tags,
//! and [`Scene::validate`] checks every value against its allowed range, naming the field.

mod build;
mod csv;
mod description;
pub mod batch;

pub use build::build;
pub use description::*;
pub use pumpsph_core::validate::range_violation;
