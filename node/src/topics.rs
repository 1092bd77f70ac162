//! Every topic the node publishes or subscribes to, in one place: name, ROS 2 type, schema
//! text, units and QoS. `node/README.md` ("Topics") repeats this table.

use pumpsph_msgs::{diagnostic_msgs, geometry_msgs, pumpsph_msgs as pm, rosgraph_msgs, sensor_msgs, std_msgs};
use pumpsph_msgs::RosMessage;

/// Delivery guarantee of a topic: DDS QoS; on Zenoh, reliable topics block under congestion
/// and best-effort ones may be dropped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reliability {
    /// Reliable, volatile, keep-last `depth` (matches rclpy's default subscriber).
    Reliable {
        /// History depth.
        depth: i32,
    },
    /// Best effort, volatile, keep-last 1 (the ROS convention for `/clock`).
    BestEffort,
    /// Latched: reliable, transient-local, keep-last 1, as `/robot_description`: a
    /// subscriber that joins later still receives the last message (on Zenoh a `get` on the
    /// key answers with it).
    Latched,
}

/// The type of a topic: ROS 2 names and the MCAP schema.
#[derive(Clone, Copy, Debug)]
pub struct TopicType {
    /// ROS 2 package, e.g. `sensor_msgs`.
    pub package: &'static str,
    /// Type name, e.g. `FluidPressure`.
    pub name: &'static str,
    /// `pkg/msg/Type`.
    pub full_name: &'static str,
    /// Returns the `ros2msg` schema text with dependencies.
    pub schema_text: fn() -> String,
}

impl TopicType {
    /// The type of the Rust mirror `T`.
    pub fn of<T: RosMessage>() -> Self {
        let full = T::TYPE_NAME;
        let mut parts = full.split('/');
        let package = parts.next().unwrap_or(full);
        let name = parts.next_back().unwrap_or(full);
        Self { package, name, full_name: full, schema_text: T::schema_text }
    }
}

/// Direction of a topic seen from the node.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Direction {
    /// The node publishes it.
    Out,
    /// The node subscribes to it.
    In,
}

/// One topic.
#[derive(Clone, Debug)]
pub struct Topic {
    /// Which of the node's signals.
    pub kind: TopicKind,
    /// Full ROS name, e.g. `/pump/state`.
    pub name: String,
    /// Type.
    pub ty: TopicType,
    /// QoS.
    pub qos: Reliability,
    /// Published or subscribed.
    pub direction: Direction,
}

/// The node's signals.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum TopicKind {
    /// `/clock`, `rosgraph_msgs/Clock`, simulated time.
    Clock,
    /// Aggregated `pumpsph_msgs/PumpState`.
    State,
    /// `pumpsph_msgs/PumpStateStats`: each period's statistics over its steps, and the live
    /// real-time factor.
    StateStats,
    /// The plant card, `std_msgs/String` holding a JSON document, latched.
    PlantInfo,
    /// Suction flange pressure, `sensor_msgs/FluidPressure`, Pa gauge.
    SuctionPressure,
    /// Discharge flange pressure, `sensor_msgs/FluidPressure`, Pa gauge.
    DischargePressure,
    /// Flow through the suction section, `pumpsph_msgs/FlowRate`, m^3/s.
    SuctionFlow,
    /// Flow through the discharge section, `pumpsph_msgs/FlowRate`, m^3/s.
    DischargeFlow,
    /// Fluid torque on the shaft, `geometry_msgs/WrenchStamped`, N m about the shaft axis (z
    /// of the shaft frame).
    ShaftWrench,
    /// Measured shaft speed, `std_msgs/Float64`, rpm.
    ShaftSpeed,
    /// Health and solver events, `diagnostic_msgs/DiagnosticArray` (on change).
    Diagnostics,
    /// Speed command (subscribed), `std_msgs/Float64`, rpm.
    SpeedCommand,
    /// Pressure at the scene's point probe with this index among the published ones,
    /// `sensor_msgs/FluidPressure`, Pa gauge.
    ProbePressure(u16),
}

/// The topics of a plant: `/clock`, state, its statistics, the plant card, diagnostics and
/// the command always; the flange and
/// shaft topics only when the config maps the scene object they measure; one pressure topic per
/// published probe (`probes`: their names, in order).
pub fn topics(namespace: &str, has_suction: bool, has_discharge: bool, has_shaft: bool, probes: &[String]) -> Vec<Topic> {
    let ns = namespace.trim_end_matches('/');
    let reliable = Reliability::Reliable { depth: 10 };
    let t = |kind, suffix: &str, ty, qos, direction| Topic {
        kind,
        name: if kind == TopicKind::Clock { "/clock".to_string() } else { format!("{ns}/{suffix}") },
        ty,
        qos,
        direction,
    };
    let mut v = vec![
        t(TopicKind::Clock, "", TopicType::of::<rosgraph_msgs::Clock>(), Reliability::BestEffort, Direction::Out),
        t(TopicKind::State, "state", TopicType::of::<pm::PumpState>(), reliable, Direction::Out),
        t(TopicKind::StateStats, "state/stats", TopicType::of::<pm::PumpStateStats>(), reliable, Direction::Out),
        t(TopicKind::PlantInfo, "plant_info", TopicType::of::<std_msgs::String>(), Reliability::Latched, Direction::Out),
    ];
    if has_suction {
        v.push(t(TopicKind::SuctionPressure, "suction/pressure", TopicType::of::<sensor_msgs::FluidPressure>(), reliable, Direction::Out));
        v.push(t(TopicKind::SuctionFlow, "suction/flow", TopicType::of::<pm::FlowRate>(), reliable, Direction::Out));
    }
    if has_discharge {
        v.push(t(TopicKind::DischargePressure, "discharge/pressure", TopicType::of::<sensor_msgs::FluidPressure>(), reliable, Direction::Out));
        v.push(t(TopicKind::DischargeFlow, "discharge/flow", TopicType::of::<pm::FlowRate>(), reliable, Direction::Out));
    }
    if has_shaft {
        v.push(t(TopicKind::ShaftWrench, "shaft/wrench", TopicType::of::<geometry_msgs::WrenchStamped>(), reliable, Direction::Out));
        v.push(t(TopicKind::ShaftSpeed, "shaft/speed_rpm", TopicType::of::<std_msgs::Float64>(), reliable, Direction::Out));
    }
    for (i, name) in probes.iter().enumerate() {
        let kind = TopicKind::ProbePressure(u16::try_from(i).unwrap_or(u16::MAX));
        v.push(t(kind, &probe_suffix(name), TopicType::of::<sensor_msgs::FluidPressure>(), reliable, Direction::Out));
    }
    v.push(t(TopicKind::Diagnostics, "diagnostics", TopicType::of::<diagnostic_msgs::DiagnosticArray>(), reliable, Direction::Out));
    v.push(t(TopicKind::SpeedCommand, "cmd/speed_rpm", TopicType::of::<std_msgs::Float64>(), reliable, Direction::In));
    v
}

/// The topic of probe `name` below the namespace.
fn probe_suffix(name: &str) -> String {
    format!("probes/{name}/pressure")
}

/// The probe names of the probe pressure topics among `topic_names` in `namespace`, sorted.
pub fn probe_names<'a>(namespace: &str, topic_names: impl Iterator<Item = &'a str>) -> Vec<String> {
    let prefix = format!("{}/probes/", namespace.trim_end_matches('/'));
    let mut v: Vec<String> = topic_names
        .filter_map(|t| t.strip_prefix(&prefix)?.strip_suffix("/pressure").filter(|n| !n.contains('/')).map(str::to_string))
        .collect();
    v.sort();
    v
}

/// The speed command topic name in `namespace`.
pub fn command_topic(namespace: &str) -> String {
    format!("{}/cmd/speed_rpm", namespace.trim_end_matches('/'))
}

/// The Zenoh key of a ROS topic, zenoh-bridge-ros2dds style: no leading '/', optional prefix.
pub fn zenoh_key(prefix: &str, topic: &str) -> String {
    let t = topic.trim_start_matches('/');
    if prefix.is_empty() {
        t.to_string()
    } else {
        format!("{prefix}/{t}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn topic_table_follows_the_mapping() {
        let all = topics("/pump", true, true, true, &[]);
        assert_eq!(all.len(), 12);
        let taps = topics("/pump/", false, false, false, &["eye_0".into(), "exit_022".into()]);
        assert_eq!(taps.len(), 8);
        assert!(taps.iter().any(|t| t.name == "/pump/probes/exit_022/pressure" && t.kind == TopicKind::ProbePressure(1)));
        let names = probe_names("/pump", taps.iter().map(|t| t.name.as_str()));
        assert_eq!(names, ["exit_022", "eye_0"], "sorted");
        assert!(all.iter().any(|t| t.name == "/clock" && t.qos == Reliability::BestEffort));
        assert!(all.iter().any(|t| t.name == "/pump/cmd/speed_rpm" && t.direction == Direction::In));
        let bare = topics("/pump", false, false, false, &[]);
        assert_eq!(bare.len(), 6);
        assert!(bare.iter().any(|t| t.name == "/pump/plant_info" && t.qos == Reliability::Latched));
        assert_eq!(TopicType::of::<sensor_msgs::FluidPressure>().name, "FluidPressure");
        assert_eq!(zenoh_key("", "/pump/state"), "pump/state");
        assert_eq!(zenoh_key("sim1", "/clock"), "sim1/clock");
    }
}
