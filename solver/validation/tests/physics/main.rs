//! The solver's integration tests that step scenes through the generic `Simulation<D>` API,
//! in one test binary. Each test file of its own re-instantiates and optimises the solver's
//! generic step code (opt-level 3, see the workspace Cargo.toml): seven such binaries took
//! about 540 s of compile time on a 2-core VM, this one 105 s (cargo --timings, 2026-12-17).
//! The tests that use only the non-generic API (`scene::build`, `study::run_variant`) cost
//! no extra compile time; the long ones (still water, the coarse validation cases) are here
//! too, because libtest runs the test binaries one after another and each binary's last long
//! test ran alone: in one binary the two test threads stay busy (CI of 2026-12-21: 1 978 s,
//! 1 099 s of it in the three binaries' tests). The short API tests stay in files of their
//! own beside this folder.
//!
//! Run one module with `cargo test -p pumpsph-validation --test physics pump_3d::`.

#[path = "../common/mod.rs"]
mod common;

mod body_loads;
mod density_diffusion;
mod dfsph;
mod open_boundaries;
mod poiseuille_couette;
mod pump_2d;
mod pump_3d;
mod sheet_walls;
mod shifting_drift;
mod still_water;
mod taylor_couette;
mod wall_probes;
pub(crate) mod validation_coarse;
