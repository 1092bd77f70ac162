//! Package `rosgraph_msgs`.

use serde::{Deserialize, Serialize};

use crate::builtin_interfaces::Time;
use crate::ros_message::ros_message;

/// `rosgraph_msgs/msg/Clock`: the current (simulated) time, published on `/clock`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Clock {
    /// The current time.
    pub clock: Time,
}
ros_message!(
    Clock,
    "rosgraph_msgs",
    "Clock",
    "std_defs/rosgraph_msgs/msg/Clock.msg"
);
