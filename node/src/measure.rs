//! Pump performance from the solver's raw readings: gauge pressures, flow, torque, head,
//! powers, efficiency and the Euler estimate, and the messages that carry them.
//!
//! The formulas (head, hydraulic and shaft power, efficiency, Euler power) are
//! `pumpsph_core::measure::pump`'s, shared with the pump study case. Here: gauge pressures
//! (minus `gauge_reference_pa`), the section elevations (the scene's `elevation` when both
//! sections give one, else the centres' height along -gravity, 0 without gravity), and in 2D
//! flow, torque and powers per unit depth multiplied by `depth_2d`.

use pumpsph_msgs::builtin_interfaces::Time;
use pumpsph_msgs::diagnostic_msgs::{DiagnosticArray, DiagnosticStatus, KeyValue};
use pumpsph_msgs::geometry_msgs::{Vector3, Wrench, WrenchStamped};
use pumpsph_msgs::pumpsph_msgs::{FlowRate, PeriodStatistics, PumpState, PumpStateStats};
use pumpsph_msgs::rosgraph_msgs::Clock;
use pumpsph_msgs::sensor_msgs::FluidPressure;
use pumpsph_msgs::std_msgs::{Float64, Header, String as RosString};
use pumpsph_msgs::{encode, RosMessage};
use pumpsph_core::measure::pump::{EulerGeometry, PumpReading};
use pumpsph_core::measure::{Section, SectionValue};
use pumpsph_scene::ProbeSpec;

use crate::topics::TopicKind;

pub use pumpsph_core::measure::pump::G_HEAD_DEFINITION;

/// One outgoing message of a sample, typed: the plant produces these, and the run loop
/// encodes each once ([`SampleMessage::encode`]) for every transport and the recorder.
#[derive(Clone, Debug, PartialEq)]
pub enum SampleMessage {
    /// `rosgraph_msgs/msg/Clock`.
    Clock(Clock),
    /// `sensor_msgs/msg/FluidPressure` (flanges, probes).
    FluidPressure(FluidPressure),
    /// `pumpsph_msgs/msg/FlowRate`.
    FlowRate(FlowRate),
    /// `geometry_msgs/msg/WrenchStamped` (shaft load).
    WrenchStamped(WrenchStamped),
    /// `std_msgs/msg/Float64` (shaft speed).
    Float64(Float64),
    /// `pumpsph_msgs/msg/PumpState`.
    PumpState(PumpState),
    /// `diagnostic_msgs/msg/DiagnosticArray`.
    DiagnosticArray(DiagnosticArray),
    /// `pumpsph_msgs/msg/PumpStateStats` (the period's statistics beside each PumpState).
    PumpStateStats(PumpStateStats),
    /// `std_msgs/msg/String` (the plant card, JSON).
    String(RosString),
}

impl SampleMessage {
    /// The ROS 2 type name (`pkg/msg/Type`), as in [`crate::topics::Topic::ty`].
    pub fn type_name(&self) -> &'static str {
        match self {
            Self::Clock(_) => Clock::TYPE_NAME,
            Self::FluidPressure(_) => FluidPressure::TYPE_NAME,
            Self::FlowRate(_) => FlowRate::TYPE_NAME,
            Self::WrenchStamped(_) => WrenchStamped::TYPE_NAME,
            Self::Float64(_) => Float64::TYPE_NAME,
            Self::PumpState(_) => PumpState::TYPE_NAME,
            Self::DiagnosticArray(_) => DiagnosticArray::TYPE_NAME,
            Self::PumpStateStats(_) => PumpStateStats::TYPE_NAME,
            Self::String(_) => RosString::TYPE_NAME,
        }
    }

    /// The CDR payload (little endian, 4-byte encapsulation header included): what is
    /// published on Zenoh and DDS and recorded.
    pub fn encode(&self) -> Vec<u8> {
        match self {
            Self::Clock(m) => encode(m),
            Self::FluidPressure(m) => encode(m),
            Self::FlowRate(m) => encode(m),
            Self::WrenchStamped(m) => encode(m),
            Self::Float64(m) => encode(m),
            Self::PumpState(m) => encode(m),
            Self::DiagnosticArray(m) => encode(m),
            Self::PumpStateStats(m) => encode(m),
            Self::String(m) => encode(m),
        }
    }
}

/// Static facts about the plant that the measurement needs.
#[derive(Clone, Debug)]
pub struct MeasurementSetup {
    /// Rest density (kg/m^3).
    pub rho0: f64,
    /// 2D depth factor (1 in 3D).
    pub depth: f64,
    /// Gauge reference subtracted from pressures (Pa).
    pub gauge_reference: f64,
    /// Suction section.
    pub suction: Option<Section>,
    /// Discharge section.
    pub discharge: Option<Section>,
    /// Elevation of discharge minus suction (m).
    pub dz: f64,
    /// Shaft body name.
    pub shaft: Option<String>,
    /// Euler data.
    pub euler: Option<EulerGeometry>,
    /// The published point probes (pressure taps), in topic order.
    pub probes: Vec<ProbeSpec>,
}

impl MeasurementSetup {
    /// Elevation difference of two sections (see the module doc).
    pub fn elevation_difference(s: &Section, d: &Section, gravity: [f64; 3]) -> f64 {
        if let (Some(a), Some(b)) = (s.elevation, d.elevation) {
            return b - a;
        }
        let gn = (gravity[0].powi(2) + gravity[1].powi(2) + gravity[2].powi(2)).sqrt();
        if gn == 0.0 {
            return 0.0;
        }
        let up = [-gravity[0] / gn, -gravity[1] / gn, -gravity[2] / gn];
        let h = |c: [f64; 3]| c[0] * up[0] + c[1] * up[1] + c[2] * up[2];
        h(d.center) - h(s.center)
    }
}

/// Raw readings of one sample.
#[derive(Clone, Debug, Default)]
pub struct Readings {
    /// Simulated time (s).
    pub time: f64,
    /// Suction section reading.
    pub suction: Option<SectionValue>,
    /// Discharge section reading.
    pub discharge: Option<SectionValue>,
    /// Fluid force on the shaft body (solver units: N, or N/m in 2D), world frame.
    pub force: [f64; 3],
    /// Fluid torque on the shaft body about its centre (N m, or N m/m in 2D), world frame.
    pub torque: [f64; 3],
    /// Shaft axis (unit).
    pub axis: [f64; 3],
    /// Applied shaft speed (rpm).
    pub rpm: f64,
    /// Target in force (rpm).
    pub commanded_rpm: f64,
    /// Steps so far.
    pub step: u64,
    /// Last step (s).
    pub dt: f64,
    /// Fluid particles.
    pub fluid: usize,
    /// Fluid particles lost.
    pub lost: usize,
    /// Health level and message.
    pub health: (u8, String),
    /// Pressure (Pa, solver's) at each published probe, NaN where it is dry.
    pub probes: Vec<f64>,
}

/// The time-weighted running mean of the readings over one sample period
/// ([`crate::config::Sampling::Mean`]): each step's reading enters with the step's length.
/// Pressures that are dry (NaN) in some steps are averaged over the steps that were wet.
#[derive(Clone, Debug, Default)]
pub struct PeriodMean {
    weight: f64,
    suction: SectionSum,
    discharge: SectionSum,
    force: [f64; 3],
    torque: [f64; 3],
    rpm: f64,
    /// Per probe: (sum of weight x pressure, weight of the wet steps).
    probes: Vec<(f64, f64)>,
}

#[derive(Clone, Copy, Debug, Default)]
struct SectionSum {
    flow_rate: f64,
    mean_velocity: f64,
    wetted_fraction: f64,
    pressure: f64,
    pressure_weight: f64,
}

impl SectionSum {
    fn add(&mut self, v: &SectionValue, w: f64) {
        self.flow_rate += w * v.flow_rate;
        self.mean_velocity += w * v.mean_velocity;
        self.wetted_fraction += w * v.wetted_fraction;
        if v.pressure.is_finite() {
            self.pressure += w * v.pressure;
            self.pressure_weight += w;
        }
    }

    fn mean(&self, weight: f64, latest: &SectionValue) -> SectionValue {
        SectionValue {
            flow_rate: self.flow_rate / weight,
            mean_velocity: self.mean_velocity / weight,
            wetted_fraction: self.wetted_fraction / weight,
            pressure: if self.pressure_weight > 0.0 { self.pressure / self.pressure_weight } else { f64::NAN },
            ..latest.clone()
        }
    }
}

impl PeriodMean {
    /// Add the reading after a step of length `dt` (s).
    pub fn add(&mut self, r: &Readings, dt: f64) {
        if !(dt > 0.0 && dt.is_finite()) {
            return;
        }
        self.weight += dt;
        if let Some(v) = &r.suction {
            self.suction.add(v, dt);
        }
        if let Some(v) = &r.discharge {
            self.discharge.add(v, dt);
        }
        for k in 0..3 {
            self.force[k] += dt * r.force[k];
            self.torque[k] += dt * r.torque[k];
        }
        self.rpm += dt * r.rpm;
        self.probes.resize(r.probes.len(), (0.0, 0.0));
        for (acc, p) in self.probes.iter_mut().zip(&r.probes) {
            if p.is_finite() {
                acc.0 += dt * p;
                acc.1 += dt;
            }
        }
    }

    /// The mean reading of the period, with the time, step, counts and health of `latest`
    /// (the period's last reading), and a fresh period begun; `latest` itself when no step
    /// entered the period (the sample at t = 0).
    pub fn take(&mut self, latest: Readings) -> Readings {
        let p = std::mem::take(self);
        if p.weight <= 0.0 {
            return latest;
        }
        let w = p.weight;
        Readings {
            suction: latest.suction.as_ref().map(|v| p.suction.mean(w, v)),
            discharge: latest.discharge.as_ref().map(|v| p.discharge.mean(w, v)),
            force: p.force.map(|x| x / w),
            torque: p.torque.map(|x| x / w),
            rpm: p.rpm / w,
            probes: p.probes.iter().map(|(s, pw)| if *pw > 0.0 { s / pw } else { f64::NAN }).collect(),
            ..latest
        }
    }
}

/// Time-weighted running statistics of one signal (West 1979's weighted update of the mean
/// and the sum of squared deviations, stable for large means with small spreads, as a
/// 300 kPa flange pressure ringing by a few kPa). Steps whose value is not finite are left
/// out.
#[derive(Clone, Copy, Debug)]
pub struct WeightedStats {
    weight: f64,
    mean: f64,
    m2: f64,
    min: f64,
    max: f64,
}

impl Default for WeightedStats {
    fn default() -> Self {
        Self { weight: 0.0, mean: 0.0, m2: 0.0, min: f64::INFINITY, max: f64::NEG_INFINITY }
    }
}

impl WeightedStats {
    /// Add `x` with weight `w` (> 0).
    pub fn add(&mut self, x: f64, w: f64) {
        if !(x.is_finite() && w > 0.0 && w.is_finite()) {
            return;
        }
        self.weight += w;
        let d = x - self.mean;
        self.mean += d * w / self.weight;
        self.m2 += w * d * (x - self.mean);
        self.min = self.min.min(x);
        self.max = self.max.max(x);
    }

    /// The statistics so far (all NaN before the first value).
    pub fn get(&self) -> PeriodStatistics {
        if self.weight <= 0.0 {
            return PeriodStatistics::default();
        }
        PeriodStatistics { mean: self.mean, stddev: (self.m2.max(0.0) / self.weight).sqrt(), min: self.min, max: self.max }
    }
}

/// The statistics of one publish period over every solver step in it: what
/// `pumpsph_msgs/PumpStateStats` carries beside each sample.
#[derive(Clone, Copy, Debug, Default)]
pub struct PeriodStats {
    steps: u32,
    suction_pressure: WeightedStats,
    discharge_pressure: WeightedStats,
    flow_rate: WeightedStats,
    shaft_torque: WeightedStats,
    head: WeightedStats,
    shaft_power: WeightedStats,
}

impl PeriodStats {
    /// Add one step of length `dt` (s) with its performance `p`.
    pub fn add(&mut self, p: &Performance, dt: f64) {
        if !(dt > 0.0 && dt.is_finite()) {
            return;
        }
        self.steps = self.steps.saturating_add(1);
        self.suction_pressure.add(p.p_suction, dt);
        self.discharge_pressure.add(p.p_discharge, dt);
        self.flow_rate.add(p.q_discharge, dt);
        self.shaft_torque.add(p.torque, dt);
        self.head.add(p.head, dt);
        self.shaft_power.add(p.shaft_power, dt);
    }

    /// The period's message (stamped `time`, framed `frame`, covering `period` simulated s in
    /// `wall` wall s), and a fresh period begun.
    pub fn take(&mut self, time: f64, frame: &str, period: f64, wall: f64) -> PumpStateStats {
        let s = std::mem::take(self);
        PumpStateStats {
            header: Header { stamp: Time::from_secs_f64(time), frame_id: frame.to_string() },
            period,
            steps: s.steps,
            suction_pressure: s.suction_pressure.get(),
            discharge_pressure: s.discharge_pressure.get(),
            flow_rate: s.flow_rate.get(),
            shaft_torque: s.shaft_torque.get(),
            head: s.head.get(),
            shaft_power: s.shaft_power.get(),
            wall_time: wall,
            real_time_factor: if wall > 0.0 { period / wall } else { f64::NAN },
        }
    }
}

/// The derived pump quantities.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Performance {
    /// Pa gauge.
    pub p_suction: f64,
    /// Pa gauge.
    pub p_discharge: f64,
    /// m^3/s through suction.
    pub q_suction: f64,
    /// m^3/s through discharge.
    pub q_discharge: f64,
    /// N m about the shaft axis (fluid on impeller).
    pub torque: f64,
    /// m.
    pub head: f64,
    /// W.
    pub hydraulic_power: f64,
    /// W.
    pub shaft_power: f64,
    /// -.
    pub efficiency: f64,
    /// W.
    pub euler_power: f64,
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// An orthonormal frame `(e1, e2, axis)` of the shaft.
fn shaft_frame(axis: [f64; 3]) -> [[f64; 3]; 3] {
    let a = axis;
    let helper = if a[0].abs() < 0.9 { [1.0, 0.0, 0.0] } else { [0.0, 1.0, 0.0] };
    let d = dot(helper, a);
    let mut e1 = [helper[0] - d * a[0], helper[1] - d * a[1], helper[2] - d * a[2]];
    let n = dot(e1, e1).sqrt();
    e1 = [e1[0] / n, e1[1] / n, e1[2] / n];
    let e2 = [a[1] * e1[2] - a[2] * e1[1], a[2] * e1[0] - a[0] * e1[2], a[0] * e1[1] - a[1] * e1[0]];
    [e1, e2, a]
}

impl MeasurementSetup {
    /// Derive the pump quantities from readings (definitions in `pumpsph_core::measure::pump`).
    pub fn performance(&self, r: &Readings) -> Performance {
        let nan = f64::NAN;
        let p = |v: &Option<SectionValue>| v.map_or(nan, |v| v.pressure - self.gauge_reference);
        let q = |v: &Option<SectionValue>| v.map_or(nan, |v| v.flow_rate * self.depth);
        let vel = |v: &Option<SectionValue>| v.map_or(nan, |v| v.mean_velocity);
        let torque = if self.shaft.is_some() { dot(r.torque, r.axis) * self.depth } else { nan };
        let reading = PumpReading {
            p_suction: p(&r.suction),
            p_discharge: p(&r.discharge),
            v_suction: vel(&r.suction),
            v_discharge: vel(&r.discharge),
            q_discharge: q(&r.discharge),
            torque,
            omega: r.rpm * 2.0 * std::f64::consts::PI / 60.0,
            dz: self.dz,
        };
        let pt = reading.point(self.rho0, self.euler.as_ref());
        Performance {
            p_suction: reading.p_suction,
            p_discharge: reading.p_discharge,
            q_suction: q(&r.suction),
            q_discharge: reading.q_discharge,
            torque,
            head: pt.head,
            hydraulic_power: pt.hydraulic_power,
            shaft_power: pt.shaft_power,
            efficiency: pt.efficiency,
            euler_power: pt.euler_power,
        }
    }

    /// The messages of one sample, typed, in a fixed order (the publish order).
    pub fn messages(
        &self,
        r: &Readings,
        perf: &Performance,
        stats: Option<PumpStateStats>,
        diagnostics: Option<DiagnosticArray>,
    ) -> Vec<(TopicKind, SampleMessage)> {
        use SampleMessage as M;
        let stamp = Time::from_secs_f64(r.time);
        let header = |frame: &str| Header { stamp, frame_id: frame.to_string() };
        let shaft = self.shaft.clone().unwrap_or_default();
        let mut out = vec![(TopicKind::Clock, M::Clock(Clock { clock: stamp }))];
        if let Some(s) = &self.suction {
            out.push((TopicKind::SuctionPressure, M::FluidPressure(FluidPressure { header: header(&s.name), fluid_pressure: perf.p_suction, variance: 0.0 })));
            out.push((TopicKind::SuctionFlow, M::FlowRate(FlowRate { header: header(&s.name), flow_rate: perf.q_suction })));
        }
        if let Some(d) = &self.discharge {
            out.push((TopicKind::DischargePressure, M::FluidPressure(FluidPressure { header: header(&d.name), fluid_pressure: perf.p_discharge, variance: 0.0 })));
            out.push((TopicKind::DischargeFlow, M::FlowRate(FlowRate { header: header(&d.name), flow_rate: perf.q_discharge })));
        }
        if self.shaft.is_some() {
            let [e1, e2, e3] = shaft_frame(r.axis);
            let proj = |v: [f64; 3]| Vector3 { x: dot(v, e1) * self.depth, y: dot(v, e2) * self.depth, z: dot(v, e3) * self.depth };
            out.push((TopicKind::ShaftWrench, M::WrenchStamped(WrenchStamped { header: header(&shaft), wrench: Wrench { force: proj(r.force), torque: proj(r.torque) } })));
            out.push((TopicKind::ShaftSpeed, M::Float64(Float64 { data: r.rpm })));
        }
        for (i, (spec, p)) in self.probes.iter().zip(&r.probes).enumerate() {
            let kind = TopicKind::ProbePressure(u16::try_from(i).unwrap_or(u16::MAX));
            out.push((kind, M::FluidPressure(FluidPressure { header: header(&spec.name), fluid_pressure: p - self.gauge_reference, variance: 0.0 })));
        }
        let state = PumpState {
            header: header(&shaft),
            suction_pressure: perf.p_suction,
            discharge_pressure: perf.p_discharge,
            flow_rate: perf.q_discharge,
            shaft_torque: perf.torque,
            shaft_speed_rpm: r.rpm,
            commanded_speed_rpm: r.commanded_rpm,
            head: perf.head,
            hydraulic_power: perf.hydraulic_power,
            shaft_power: perf.shaft_power,
            efficiency: perf.efficiency,
            euler_shaft_power: perf.euler_power,
            step: r.step,
            dt: r.dt,
            particle_count: u32::try_from(r.fluid).unwrap_or(u32::MAX),
            particles_lost: u32::try_from(r.lost).unwrap_or(u32::MAX),
            health: r.health.0,
            health_message: r.health.1.clone(),
        };
        out.push((TopicKind::State, M::PumpState(state)));
        if let Some(st) = stats {
            out.push((TopicKind::StateStats, M::PumpStateStats(st)));
        }
        if let Some(d) = diagnostics {
            out.push((TopicKind::Diagnostics, M::DiagnosticArray(d)));
        }
        out
    }
}

/// One diagnostic status: level, message, and key-value pairs.
pub type DiagnosticEntry = (u8, String, Vec<(String, String)>);

/// A diagnostics message with one status per `(level, message)`.
pub fn diagnostics(time: f64, node: &str, entries: &[DiagnosticEntry]) -> DiagnosticArray {
    DiagnosticArray {
        header: Header { stamp: Time::from_secs_f64(time), frame_id: String::new() },
        status: entries
            .iter()
            .map(|(level, msg, kv)| DiagnosticStatus {
                level: *level,
                name: format!("{node}: plant"),
                message: msg.clone(),
                hardware_id: "pumpsph".into(),
                values: kv.iter().map(|(k, v)| KeyValue { key: k.clone(), value: v.clone() }).collect(),
            })
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use pumpsph_core::measure::SectionShape;

    fn section(name: &str, x: f64) -> Section {
        Section {
            name: name.into(),
            center: [x, 0.0, 0.0],
            normal: [1.0, 0.0, 0.0],
            outline: SectionShape::Rectangle { u: [0.0, 1.0, 0.0], half_u: 0.05, half_v: 0.0 },
            thickness: None,
            elevation: None,
        }
    }

    #[test]
    fn head_powers_and_efficiency_follow_their_definitions() {
        let g = MeasurementSetup {
            rho0: 1000.0,
            depth: 0.5,
            gauge_reference: 0.0,
            suction: Some(section("s", 0.0)),
            discharge: Some(section("d", 1.0)),
            dz: 0.0,
            shaft: Some("wheel".into()),
            euler: None,
            probes: vec![ProbeSpec { name: "tap".into(), point: [0.5, 0.0, 0.0], mode: Default::default() }],
        };
        let sv = |p: f64, q: f64| SectionValue { flow_rate: q, pressure: p, mean_velocity: q / 0.1, wetted_fraction: 1.0, samples: 10, area: 0.1 };
        let r = Readings {
            suction: Some(sv(1000.0, 0.02)),
            discharge: Some(sv(10810.0, 0.02)),
            torque: [0.0, 0.0, -2.0],
            axis: [0.0, 0.0, 1.0],
            rpm: 60.0,
            ..Default::default()
        };
        let p = g.performance(&r);
        assert!((p.head - 1.0).abs() < 1e-12, "{}", p.head);
        assert!((p.q_discharge - 0.01).abs() < 1e-15);
        assert!((p.torque + 1.0).abs() < 1e-15);
        let omega = 2.0 * std::f64::consts::PI;
        assert!((p.shaft_power - omega).abs() < 1e-12);
        assert!((p.hydraulic_power - 1000.0 * 9.81 * 0.01).abs() < 1e-9);
        assert!((p.efficiency - p.hydraulic_power / p.shaft_power).abs() < 1e-15);
        assert!(p.euler_power.is_nan());
        // A probe publishes its gauge pressure, framed by its name; one without a reading none.
        let g = MeasurementSetup { gauge_reference: 500.0, ..g };
        let msgs = g.messages(&Readings { probes: vec![1500.0], ..r.clone() }, &p, None, None);
        let (_, tap) = msgs.iter().find(|(k, _)| *k == TopicKind::ProbePressure(0)).expect("probe message");
        let SampleMessage::FluidPressure(tap) = tap else { panic!("probe message {tap:?}") };
        assert_eq!((tap.fluid_pressure, tap.header.frame_id.as_str()), (1000.0, "tap"));
        assert!(!g.messages(&r, &p, None, None).iter().any(|(k, _)| matches!(k, TopicKind::ProbePressure(_))));
        // Every message goes to a topic of its own type, and encodes to what decodes back.
        let names = [String::from("tap")];
        let topics = crate::topics::topics("/pump", g.suction.is_some(), g.discharge.is_some(), g.shaft.is_some(), &names);
        let diag = diagnostics(r.time, "pumpsph", &[(DiagnosticStatus::WARN, "m".into(), Vec::new())]);
        let stats = PeriodStats::default().take(r.time, "wheel", 0.01, 0.5);
        for (kind, m) in g.messages(&Readings { probes: vec![1500.0], ..r.clone() }, &p, Some(stats), Some(diag)) {
            let topic = topics.iter().find(|t| t.kind == kind).unwrap_or_else(|| panic!("no topic for {kind:?}"));
            assert_eq!(m.type_name(), topic.ty.full_name, "{kind:?}");
            if let SampleMessage::PumpState(_) = &m {
                // Bytes, not values: the sample's efficiency and Euler power are NaN.
                let back = pumpsph_msgs::decode::<PumpState>(&m.encode()).map(|st| SampleMessage::PumpState(st).encode());
                assert_eq!(back, Ok(m.encode()));
            }
        }
        let r0 = Readings { rpm: 0.0, ..r };
        assert!(g.performance(&r0).efficiency.is_nan());
    }

    #[test]
    fn period_statistics_are_time_weighted() {
        // Two steps: 1 at 10 for 3 ms, 1 at 20 for 1 ms: mean 12.5, variance
        // (3 x 2.5^2 + 1 x 7.5^2) / 4 = 18.75.
        let mut s = WeightedStats::default();
        assert!(s.get().mean.is_nan());
        s.add(10.0, 0.003);
        s.add(f64::NAN, 0.001);
        s.add(20.0, 0.001);
        let g = s.get();
        assert!((g.mean - 12.5).abs() < 1e-12 && (g.stddev - 18.75f64.sqrt()).abs() < 1e-12, "{g:?}");
        assert_eq!((g.min, g.max), (10.0, 20.0));
        // A large mean with a small spread keeps its spread.
        let mut s = WeightedStats::default();
        for k in 0..1000 {
            s.add(3.0e5 + if k % 2 == 0 { 1.0 } else { -1.0 }, 5e-6);
        }
        assert!((s.get().stddev - 1.0).abs() < 1e-6, "{:?}", s.get());
        // A period's message: steps counted, its real-time factor the period over the wall.
        let mut p = PeriodStats::default();
        let perf = Performance { torque: -100.0, head: f64::NAN, ..Default::default() };
        p.add(&perf, 0.004);
        p.add(&Performance { torque: -120.0, ..perf }, 0.006);
        let m = p.take(0.5, "shaft", 0.01, 2.0);
        assert_eq!(m.steps, 2);
        assert!((m.shaft_torque.mean + 112.0).abs() < 1e-12);
        assert!((m.real_time_factor - 0.005).abs() < 1e-15);
        assert!(m.head.mean.is_nan(), "NaN heads are left out");
        assert_eq!(p.take(0.5, "shaft", 0.0, 0.0).steps, 0, "a fresh period");
    }

    #[test]
    fn elevation_comes_from_sections_or_gravity() {
        let mut s = section("s", 0.0);
        let mut d = section("d", 0.0);
        d.center = [0.0, 2.0, 0.0];
        assert_eq!(MeasurementSetup::elevation_difference(&s, &d, [0.0; 3]), 0.0);
        assert!((MeasurementSetup::elevation_difference(&s, &d, [0.0, -9.81, 0.0]) - 2.0).abs() < 1e-12);
        s.elevation = Some(1.0);
        d.elevation = Some(4.0);
        assert_eq!(MeasurementSetup::elevation_difference(&s, &d, [0.0; 3]), 3.0);
    }
}
