//! Writers and readers. Writers take a `Write`; the caller owns files.

pub mod checkpoint;
pub mod vtk;
