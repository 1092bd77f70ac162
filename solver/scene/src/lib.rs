//! Scene files: TOML descriptions of geometry, physics, numerics, measurements and outputs.
//!
//! Unknown fields are errors (serde `deny_unknown_fields`), methods are chosen by string tags,
//! and [`Scene::validate`] checks every value against its allowed range, naming the field.

mod build;
mod description;
mod dynamic;

pub use build::build;
pub use description::*;
pub use dynamic::{AnySimulation, DynSimulation, FluidSnapshot};
