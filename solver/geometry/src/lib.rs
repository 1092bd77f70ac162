//! Geometry to particles: primitive shapes on a lattice, closed triangle meshes (STL, VTK)
//! and their conversion to boundary and fluid particles.

pub mod lattice;
pub mod mesh;
pub mod pump2d;
pub mod pump3d;
pub mod shapes;
