//! Package `pumpsph_msgs`: our own messages, defined in `msgs/ros/pumpsph_msgs/msg/`
//! (a ROS package a ROS user can build with colcon). The `.msg` files are the reference for
//! units and sign conventions; the field docs here repeat them.

use serde::{Deserialize, Serialize};

use crate::ros_message::ros_message;
use crate::std_msgs::Header;

/// `pumpsph_msgs/msg/FlowRate`: volumetric flow rate through a measurement section.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct FlowRate {
    /// Simulated time; `frame_id` names the section.
    pub header: Header,
    /// m^3/s, volumetric, positive in the section's normal direction.
    pub flow_rate: f64,
}
ros_message!(
    FlowRate,
    "pumpsph_msgs",
    "FlowRate",
    "pumpsph_msgs/msg/FlowRate.msg"
);

/// `pumpsph_msgs/msg/PumpState`: the aggregated plant state, one per control period.
///
/// Quantities the scene does not define are NaN.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PumpState {
    /// Simulated time; `frame_id` is the scene's shaft frame.
    pub header: Header,
    /// Pa, gauge (relative to the scene's reference pressure), mean over the suction section.
    pub suction_pressure: f64,
    /// Pa, gauge (relative to the scene's reference pressure), mean over the discharge section.
    pub discharge_pressure: f64,
    /// m^3/s through the discharge section, positive in its normal direction.
    pub flow_rate: f64,
    /// N m, torque of the fluid on the impeller about the shaft axis (negative when pumping).
    pub shaft_torque: f64,
    /// rpm, measured (applied) shaft speed about the shaft axis.
    pub shaft_speed_rpm: f64,
    /// rpm, speed target in force (validated and clamped, before the slew-rate limit).
    pub commanded_speed_rpm: f64,
    /// m, `(discharge_pressure - suction_pressure) / (rho g)`.
    pub head: f64,
    /// W, `flow_rate * (discharge_pressure - suction_pressure)`.
    pub hydraulic_power: f64,
    /// W, power the shaft delivers to the fluid: `-shaft_torque * omega`.
    pub shaft_power: f64,
    /// -, `hydraulic_power / shaft_power` (NaN when `shaft_power <= 0`).
    pub efficiency: f64,
    /// W, shaft power from Euler's turbomachine equation (omega times the angular momentum flux).
    pub euler_shaft_power: f64,
    /// Solver steps since the start of the run.
    pub step: u64,
    /// s, current solver time step.
    pub dt: f64,
    /// Fluid particles in the domain.
    pub particle_count: u32,
    /// Fluid particles removed since the start.
    pub particles_lost: u32,
    /// One of the `HEALTH_*` constants.
    pub health: u8,
    /// Reason for the current health level (empty when OK).
    pub health_message: String,
}
ros_message!(
    PumpState,
    "pumpsph_msgs",
    "PumpState",
    "pumpsph_msgs/msg/PumpState.msg"
);

impl PumpState {
    /// Health: solver stable, all measurements valid.
    pub const HEALTH_OK: u8 = 0;
    /// Health: running, but results are suspect (particles lost, step limited, command rejected).
    pub const HEALTH_DEGRADED: u8 = 1;
    /// Health: the solver failed; values are the last valid ones and no more will follow.
    pub const HEALTH_FAILED: u8 = 2;
    /// Health: the plant is stopped (request, end of run, or watchdog).
    pub const HEALTH_STOPPED: u8 = 3;
}

/// `pumpsph_msgs/msg/PeriodStatistics`: time-weighted statistics of one signal over the
/// solver steps of a period (NaN when no step had a value).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PeriodStatistics {
    /// Time-weighted mean.
    pub mean: f64,
    /// Time-weighted population standard deviation about the mean.
    pub stddev: f64,
    /// Smallest step value.
    pub min: f64,
    /// Largest step value.
    pub max: f64,
}
ros_message!(
    PeriodStatistics,
    "pumpsph_msgs",
    "PeriodStatistics",
    "pumpsph_msgs/msg/PeriodStatistics.msg"
);

impl Default for PeriodStatistics {
    fn default() -> Self {
        Self { mean: f64::NAN, stddev: f64::NAN, min: f64::NAN, max: f64::NAN }
    }
}

/// `pumpsph_msgs/msg/PumpStateStats`: the companion of [`PumpState`], statistics over every
/// solver step of its period, and the period's wall time and real-time factor.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PumpStateStats {
    /// Simulated time at the end of the period (the PumpState's stamp); the shaft frame.
    pub header: Header,
    /// s, simulated time the period covers.
    pub period: f64,
    /// Solver steps in the period (0 for the sample at t = 0).
    pub steps: u32,
    /// Pa, gauge, mean over the suction section.
    pub suction_pressure: PeriodStatistics,
    /// Pa, gauge, mean over the discharge section.
    pub discharge_pressure: PeriodStatistics,
    /// m^3/s through the discharge section.
    pub flow_rate: PeriodStatistics,
    /// N m, fluid on the impeller about the shaft axis.
    pub shaft_torque: PeriodStatistics,
    /// m.
    pub head: PeriodStatistics,
    /// W.
    pub shaft_power: PeriodStatistics,
    /// s, wall-clock time the period took (varies from run to run).
    pub wall_time: f64,
    /// -, simulated s per wall s over the period (varies from run to run).
    pub real_time_factor: f64,
}
ros_message!(
    PumpStateStats,
    "pumpsph_msgs",
    "PumpStateStats",
    "pumpsph_msgs/msg/PumpStateStats.msg"
);
