//! # pumpsph (node)
//!
//! The pumpsph co-simulation node: the SPH solver as a plant that a controller drives over
//! ROS 2 (DDS, ros2-client) and/or Zenoh, with a simulated `/clock`, MCAP recording, replay
//! and inspection, and the batch tools ([`tools`]: simulate, study, bench, scene-info, plot).
//! See `node/README.md` for topics, config reference and behaviour on faults.
//!
//! Data path (one direction): transport (decodes the command) -> [`plant::PlantInput`] (typed,
//! bounded channel) -> plant thread (solver steps, measurements) -> [`plant::PlantEvent`]
//! (typed samples, bounded channel) -> the run loop ([`run_loop`]), which encodes each message once
//! -> the same CDR bytes to the publishers and the recorder thread.

pub mod cli;
pub mod command;
pub mod config;
pub mod error;
pub mod inspect;
pub mod logging;
pub mod measure;
pub mod plant;
pub mod plant_card;
pub mod reading;
pub mod recorder;
pub mod replay;
pub mod rosbag;
pub mod run_loop;
pub mod tools;
pub mod topics;
pub mod transport;

pub use error::{NodeError, Result};
