//! Neighbour search: a cell-linked list with cells of the kernel support 2h, particles
//! reordered by cell so that the particles of a row of cells are contiguous in memory.

mod grid;

pub use grid::{CellGrid, CellSpans, NeighbourRows, Periodicity};
