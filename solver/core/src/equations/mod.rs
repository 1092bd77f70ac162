//! The SPH equations, each in a file named after its source. The fused interaction loop that
//! evaluates them pair by pair is in `interaction.rs`.

pub(crate) mod artificial_viscosity;
pub(crate) mod delta;
pub(crate) mod fluid_block;
pub(crate) mod interaction;
pub(crate) mod laminar_lo_shao2002;
pub(crate) mod sps_dalrymple2006;
