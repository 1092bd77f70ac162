//! Sample values shared by the integration tests. The same values are written out in
//! `cross_check_rosbags.py`: change both together.
#![allow(dead_code)]

use pumpsph_msgs::builtin_interfaces::Time;
use pumpsph_msgs::diagnostic_msgs::{DiagnosticArray, DiagnosticStatus, KeyValue};
use pumpsph_msgs::geometry_msgs::{Vector3, Wrench, WrenchStamped};
use pumpsph_msgs::pumpsph_msgs::{FlowRate, PeriodStatistics, PumpState, PumpStateStats};
use pumpsph_msgs::rosgraph_msgs::Clock;
use pumpsph_msgs::sensor_msgs::FluidPressure;
use pumpsph_msgs::std_msgs::{Float64, Header, String as RosString};

pub fn time() -> Time {
    Time {
        sec: 12,
        nanosec: 345_000_000,
    }
}
pub fn header() -> Header {
    Header {
        stamp: time(),
        frame_id: "discharge_flange".into(),
    }
}
pub fn float64() -> Float64 {
    Float64 { data: 1450.5 }
}
pub fn fluid_pressure() -> FluidPressure {
    FluidPressure {
        header: header(),
        fluid_pressure: 101_325.25,
        variance: 0.0,
    }
}
pub fn vector3() -> Vector3 {
    Vector3 {
        x: 1.5,
        y: -2.25,
        z: 3.125,
    }
}
pub fn wrench() -> Wrench {
    Wrench {
        force: vector3(),
        torque: Vector3 {
            x: 0.0,
            y: 0.0,
            z: -12.75,
        },
    }
}
pub fn wrench_stamped() -> WrenchStamped {
    WrenchStamped {
        header: Header {
            stamp: time(),
            frame_id: "shaft".into(),
        },
        wrench: wrench(),
    }
}
pub fn clock() -> Clock {
    Clock {
        clock: Time {
            sec: -3,
            nanosec: 999_999_999,
        },
    }
}
pub fn key_value() -> KeyValue {
    KeyValue {
        key: "particles_lost".into(),
        value: "7".into(),
    }
}
pub fn diagnostic_status() -> DiagnosticStatus {
    DiagnosticStatus {
        level: DiagnosticStatus::WARN,
        name: "pumpsph/solver".into(),
        message: "particles lost".into(),
        hardware_id: "".into(),
        values: vec![
            key_value(),
            KeyValue {
                key: "dt".into(),
                value: "1e-5".into(),
            },
        ],
    }
}
pub fn diagnostic_array() -> DiagnosticArray {
    DiagnosticArray {
        header: header(),
        status: vec![
            diagnostic_status(),
            DiagnosticStatus {
                level: DiagnosticStatus::OK,
                name: "ok".into(),
                ..Default::default()
            },
        ],
    }
}
pub fn flow_rate() -> FlowRate {
    FlowRate {
        header: header(),
        flow_rate: 0.0125,
    }
}
pub fn pump_state() -> PumpState {
    PumpState {
        header: Header {
            stamp: time(),
            frame_id: "shaft".into(),
        },
        suction_pressure: -1500.5,
        discharge_pressure: 95_000.25,
        flow_rate: 0.0125,
        shaft_torque: -12.75,
        shaft_speed_rpm: 1449.0,
        commanded_speed_rpm: 1450.0,
        head: 9.84,
        hydraulic_power: 1206.26,
        shaft_power: 1934.6,
        efficiency: 0.6235,
        euler_shaft_power: 1900.0,
        step: 123_456_789_012,
        dt: 1.0e-5,
        particle_count: 250_000,
        particles_lost: 7,
        health: PumpState::HEALTH_DEGRADED,
        health_message: "7 particles lost — ünïcode ok".into(),
    }
}
pub fn string() -> RosString {
    RosString {
        data: "{\"scene\": \"pump_2d\", \"dp_m\": 0.007, \"note\": \"ünïcode\"}".into(),
    }
}
pub fn period_statistics() -> PeriodStatistics {
    PeriodStatistics {
        mean: -118.5,
        stddev: 12.25,
        min: -140.0,
        max: -97.75,
    }
}
pub fn pump_state_stats() -> PumpStateStats {
    PumpStateStats {
        header: Header {
            stamp: time(),
            frame_id: "shaft".into(),
        },
        period: 0.01,
        steps: 1830,
        suction_pressure: PeriodStatistics {
            mean: 95_000.25,
            stddev: 2500.5,
            min: 90_000.0,
            max: 99_000.0,
        },
        discharge_pressure: period_statistics(),
        flow_rate: PeriodStatistics {
            mean: 0.0125,
            stddev: 0.0005,
            min: 0.0115,
            max: 0.013,
        },
        shaft_torque: period_statistics(),
        head: PeriodStatistics {
            mean: 33.5,
            stddev: 1.25,
            min: 31.0,
            max: 36.0,
        },
        shaft_power: period_statistics(),
        wall_time: 4.75,
        real_time_factor: 0.002_105,
    }
}

/// Calls `$f!(name, value)` for every sample of every type.
#[macro_export]
macro_rules! for_each_sample {
    ($f:ident) => {
        $f!("Time", common::time());
        $f!("Header", common::header());
        $f!("Float64", common::float64());
        $f!("FluidPressure", common::fluid_pressure());
        $f!("Vector3", common::vector3());
        $f!("Wrench", common::wrench());
        $f!("WrenchStamped", common::wrench_stamped());
        $f!("Clock", common::clock());
        $f!("KeyValue", common::key_value());
        $f!("DiagnosticStatus", common::diagnostic_status());
        $f!("DiagnosticArray", common::diagnostic_array());
        $f!("FlowRate", common::flow_rate());
        $f!("PumpState", common::pump_state());
        $f!("String", common::string());
        $f!("PeriodStatistics", common::period_statistics());
        $f!("PumpStateStats", common::pump_state_stats());
    };
}
