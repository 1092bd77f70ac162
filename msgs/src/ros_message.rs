//! The [`RosMessage`] trait and the MCAP `ros2msg` schema texts.

use serde::de::DeserializeOwned;
use serde::Serialize;

/// A Rust mirror of a ROS 2 message type: the same fields in `.msg` order, so that
/// [`encode`](crate::encode) / [`decode`](crate::decode) give the bytes ROS 2 exchanges.
pub trait RosMessage: Serialize + DeserializeOwned {
    /// ROS 2 type name, e.g. `"sensor_msgs/msg/FluidPressure"`.
    const TYPE_NAME: &'static str;
    /// DDS type name, e.g. `"sensor_msgs::msg::dds_::FluidPressure_"`.
    const DDS_TYPE_NAME: &'static str;
    /// The `.msg` definition text of this type alone (embedded from `msgs/ros/`).
    const DEFINITION: &'static str;

    /// The `ros2msg` schema text for MCAP, as rosbag2 and the mcap tools write it: this
    /// type's definition, then for each type it depends on (recursively, each once, in
    /// order of first use) a line of 80 `=`, a line `MSG: pkg/Type` and its definition.
    fn schema_text() -> String {
        crate::definitions::schema_text(Self::TYPE_NAME, Self::DEFINITION)
    }
}

/// Implements [`RosMessage`] for `$ty`, type `$pkg/msg/$name`, definition at
/// `msgs/ros/$path` (embedded with `include_str!`, the single source of truth).
macro_rules! ros_message {
    ($ty:ty, $pkg:literal, $name:literal, $path:literal) => {
        impl $crate::RosMessage for $ty {
            const TYPE_NAME: &'static str = concat!($pkg, "/msg/", $name);
            const DDS_TYPE_NAME: &'static str = concat!($pkg, "::msg::dds_::", $name, "_");
            const DEFINITION: &'static str =
                include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/ros/", $path));
        }
    };
}
pub(crate) use ros_message;
