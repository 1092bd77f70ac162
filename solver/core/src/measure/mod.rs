//! Measurements on a simulation: kernel-interpolated probes, flow sections, body loads.

mod probes;
pub mod pump;
mod sections;

pub use probes::{probe, probe_in, ProbeMode, ProbeValue};
pub use sections::{section, Section, SectionShape, SectionValue};
