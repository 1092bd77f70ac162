//! Package `sensor_msgs`.

use serde::{Deserialize, Serialize};

use crate::ros_message::ros_message;
use crate::std_msgs::Header;

/// `sensor_msgs/msg/FluidPressure`: one pressure reading.
///
/// The ROS definition says "absolute pressure"; pumpsph publishes gauge pressure relative
/// to the scene's reference pressure and says so in its topic documentation.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct FluidPressure {
    /// Time of the measurement; `frame_id` names the sensor location (the flange).
    pub header: Header,
    /// Pressure in Pa.
    pub fluid_pressure: f64,
    /// Variance in Pa^2; 0 means unknown.
    pub variance: f64,
}
ros_message!(
    FluidPressure,
    "sensor_msgs",
    "FluidPressure",
    "std_defs/sensor_msgs/msg/FluidPressure.msg"
);
