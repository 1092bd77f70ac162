#![warn(missing_docs)]
//! pumpsph message types for ROS 2 / Zenoh co-simulation.
//!
//! - Rust mirrors of the standard ROS 2 messages the node uses ([`builtin_interfaces`],
//!   [`std_msgs`], [`sensor_msgs`], [`geometry_msgs`], [`rosgraph_msgs`], [`diagnostic_msgs`])
//!   and of our own package [`pumpsph_msgs`], field by field in `.msg` order.
//! - The `.msg` texts live in `msgs/ros/` (our package is a colcon-buildable ROS package,
//!   `msgs/ros/pumpsph_msgs`; the standard ones are copies in `msgs/ros/std_defs`) and are
//!   embedded with `include_str!`: [`RosMessage::DEFINITION`], [`RosMessage::schema_text`]
//!   (the MCAP `ros2msg` schema with dependencies).
//! - CDR encoding and decoding ([`encode`], [`decode`]) producing and accepting what ROS 2
//!   puts on the wire and in MCAP (4-byte encapsulation header included), through the
//!   `cdr-encoding` crate (the codec ros2-client uses) with checks in front of its decoder
//!   that make it safe on hostile input, and the node's speed command decoder
//!   [`decode_speed_command`].

pub mod builtin_interfaces;
mod cdr_guard;
mod codec;
mod definitions;
pub mod diagnostic_msgs;
mod error;
pub mod geometry_msgs;
pub mod pumpsph_msgs;
mod ros_message;
pub mod rosgraph_msgs;
pub mod sensor_msgs;
pub mod std_msgs;

pub use codec::{
    decode, decode_speed_command, encode, try_encode, CDR_BE, CDR_LE, MAX_TRAILING_PADDING,
};
pub use definitions::definition;
pub use error::MsgsError;
pub use ros_message::RosMessage;
