//! Package `geometry_msgs`.

use serde::{Deserialize, Serialize};

use crate::ros_message::ros_message;
use crate::std_msgs::Header;

/// `geometry_msgs/msg/Vector3`: a free vector.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Vector3 {
    /// x component.
    pub x: f64,
    /// y component.
    pub y: f64,
    /// z component.
    pub z: f64,
}
ros_message!(
    Vector3,
    "geometry_msgs",
    "Vector3",
    "std_defs/geometry_msgs/msg/Vector3.msg"
);

/// `geometry_msgs/msg/Wrench`: force (N) and torque (N m).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Wrench {
    /// Force in N.
    pub force: Vector3,
    /// Torque in N m.
    pub torque: Vector3,
}
ros_message!(
    Wrench,
    "geometry_msgs",
    "Wrench",
    "std_defs/geometry_msgs/msg/Wrench.msg"
);

/// `geometry_msgs/msg/WrenchStamped`: a wrench in a frame at a time.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct WrenchStamped {
    /// Time and frame of the wrench (pumpsph: the shaft frame).
    pub header: Header,
    /// The wrench.
    pub wrench: Wrench,
}
ros_message!(
    WrenchStamped,
    "geometry_msgs",
    "WrenchStamped",
    "std_defs/geometry_msgs/msg/WrenchStamped.msg"
);
