//! Package `std_msgs`.

use serde::{Deserialize, Serialize};

use crate::builtin_interfaces::Time;
use crate::ros_message::ros_message;

/// `std_msgs/msg/Header`: timestamp and frame of stamped data.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Header {
    /// Time of the data (simulated time in pumpsph).
    pub stamp: Time,
    /// Frame the data is associated with.
    pub frame_id: std::string::String,
}
ros_message!(
    Header,
    "std_msgs",
    "Header",
    "std_defs/std_msgs/msg/Header.msg"
);

/// `std_msgs/msg/Float64`: a bare `f64` (pumpsph's speed command, in rpm).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Float64 {
    /// The value.
    pub data: f64,
}
ros_message!(
    Float64,
    "std_msgs",
    "Float64",
    "std_defs/std_msgs/msg/Float64.msg"
);

/// `std_msgs/msg/String`: one UTF-8 string (pumpsph's plant card, a JSON document, as
/// `/robot_description` carries a robot's URDF).
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct String {
    /// The text.
    pub data: std::string::String,
}
ros_message!(
    String,
    "std_msgs",
    "String",
    "std_defs/std_msgs/msg/String.msg"
);
