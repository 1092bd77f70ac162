//! # pumpsph-geometry
//!
//! Geometry to particles: primitive shapes as signed distances on a lattice ([`shapes`]),
//! closed triangle meshes read from STL and legacy VTK ([`mesh`]) and their conversion to
//! boundary and fluid particles ([`lattice`]: surface shells, flood fill, 2D slices).
//! Nothing here knows about pumps or scene files.

pub mod lattice;
pub mod mesh;
pub mod shapes;
