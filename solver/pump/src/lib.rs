//! # pumpsph-pump
//!
//! The pump designer: parametric centrifugal pumps turned into particles.
//! [`pump2d`] builds the mid-plane of an impeller (blades on a linear blade-angle law) and its
//! spiral volute; [`pump3d`] the full 3D machine (blades, hub, shroud, casing) from the same
//! camber law; [`blade_sweep`] tells whether an impeller mesh's blades lean back for its
//! rotation.

pub mod blade_sweep;
pub mod pump2d;
pub mod pump3d;
