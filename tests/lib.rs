//! Shared helpers of the end-to-end tests: configs built from the launch configs, in-process
//! runs, recording readers.

use std::path::{Path, PathBuf};

use pumpsph_node::config::{NodeConfig, RunMode};
use pumpsph_node::run_loop::{self, LocalControl, RunOptions, RunReport};

/// The workspace root.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().map(Path::to_path_buf).unwrap_or_default()
}

/// A fresh scratch directory for one test.
pub fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pumpsph-it-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch dir");
    d
}

/// The node config `launch_configs/<name>`, recording to `file` (or not at all), transports off.
pub fn config(name: &str, record: Option<&Path>) -> NodeConfig {
    let path = root().join("launch_configs").join(name);
    let mut c = NodeConfig::load(&path).unwrap_or_else(|e| panic!("{e}"));
    c.ros2.enabled = false;
    c.zenoh.enabled = false;
    c.record.enabled = record.is_some();
    c.record.file = record.map(Path::to_path_buf);
    c
}

/// The paddle-loop node config (`launch_configs/node_paddle_loop.toml`, the cheap plant the
/// tests drive), recording to `file` (or not at all), transports off.
pub fn default_config(record: Option<&Path>) -> NodeConfig {
    config("node_paddle_loop.toml", record)
}

/// A lockstep variant: the controller drives from t = 0, one state per control period.
pub fn lockstep_config(record: Option<&Path>, end_time: f64, period: f64) -> NodeConfig {
    let mut c = default_config(record);
    c.run.mode = RunMode::Lockstep;
    c.run.end_time = Some(end_time);
    c.run.control_period = period;
    c.run.publish_period = period;
    c.run.lockstep_timeout_s = 60.0;
    c.command.scripted_until_command = false;
    c.command.watchdog_s = 0.0;
    c
}

/// Run `cfg` in-process until it ends; `on_start` gets the local control handle.
pub async fn run_with(cfg: NodeConfig, on_start: impl FnOnce(LocalControl)) -> RunReport {
    let text = std::fs::read_to_string(&cfg.file).unwrap_or_default();
    let prepared = run_loop::prepare(cfg).expect("prepare");
    run_loop::run(prepared, &text, RunOptions::default(), std::future::pending(), on_start).await.expect("run")
}

/// A CDR `std_msgs/Float64` payload.
pub fn rpm(v: f64) -> Vec<u8> {
    pumpsph_msgs::encode(&pumpsph_msgs::std_msgs::Float64 { data: v })
}

/// A single-threaded-friendly runtime for in-process runs.
pub fn runtime() -> tokio::runtime::Runtime {
    tokio::runtime::Builder::new_multi_thread().worker_threads(2).enable_all().build().expect("runtime")
}

/// A lockstep controller's patience. A sample lost right after discovery (the peer's
/// subscription not yet known where the sample was published) stalls lockstep: each side
/// waits for the other. After [`Patience::WAIT`] without a state the controller re-sends its
/// current command (a "step" request); [`Patience::TRIES`] re-sends in a row with no state
/// between them fail the test. On a loaded machine a step can outlast `WAIT`; the spurious
/// re-send only lets the plant take one period without waiting.
#[derive(Debug, Default)]
pub struct Patience {
    in_a_row: u32,
    total: u32,
}

impl Patience {
    /// Wall time to wait for a state before re-sending.
    pub const WAIT: std::time::Duration = std::time::Duration::from_secs(3);
    /// Re-sends in a row, with no state between them, before the test fails.
    pub const TRIES: u32 = 10;

    /// No state came within [`Patience::WAIT`]: count a re-send, or panic when none is left.
    pub fn lost(&mut self) {
        assert!(self.in_a_row < Self::TRIES, "no state for {:?}, {} times in a row", Self::WAIT, Self::TRIES + 1);
        self.in_a_row += 1;
        self.total += 1;
        eprintln!("no state for {:?}: re-sending the command ({} in a row, {} in all)", Self::WAIT, self.in_a_row, self.total);
    }

    /// A state came.
    pub fn heard(&mut self) {
        self.in_a_row = 0;
    }
}

/// Checks the states of a lockstep speed ramp against what the plant must do with the
/// commands it was sent (`sent`, in order): the paddle plant (`launch_configs/node_paddle_loop.toml`:
/// slew limit `slew_rpm_per_s`, paddle wheel in water) started at rest.
///
/// - Every state reports as its target (`commanded_speed_rpm`) 0 (before the first command)
///   or a value that was sent, and the last state the last value sent: the commands reached
///   the plant.
/// - The shaft speed follows the reported targets under the slew limit, state by state: from
///   the previous state's speed, towards the target, by at most `slew * dt` (to within 1 rpm,
///   the rounding of the solver's variable step), and it ends at the last command (the ramp
///   must leave it time to get there).
/// - The fluid resists the moving wheel: while the wheel turns at 60 rpm or more, the mean
///   shaft torque about its axis is negative (against the rotation), and it is larger at the
///   top of the ramp than at the bottom.
///
/// # Panics
/// On any of these, with the offending state.
pub fn check_speed_ramp(states: &[pumpsph_msgs::pumpsph_msgs::PumpState], sent: &[f64], slew_rpm_per_s: f64) {
    let first = states.first().expect("at least one state");
    let last = states.last().expect("at least one state");
    // The controller may miss the state at t = 0 (published just after discovery).
    if first.header.stamp.as_secs_f64() == 0.0 {
        assert_eq!(first.shaft_speed_rpm, 0.0, "the plant starts at rest");
    }
    for s in states {
        assert!(
            s.commanded_speed_rpm == 0.0 || sent.contains(&s.commanded_speed_rpm),
            "target {} rpm at t = {} s was never sent (sent {sent:?})",
            s.commanded_speed_rpm,
            s.header.stamp.as_secs_f64()
        );
    }
    assert_eq!(Some(&last.commanded_speed_rpm), sent.last(), "the last command is the plant's target at the end");
    for pair in states.windows(2) {
        let (a, b) = (&pair[0], &pair[1]);
        let dt = b.header.stamp.as_secs_f64() - a.header.stamp.as_secs_f64();
        let max_change = slew_rpm_per_s * dt;
        let expected = a.shaft_speed_rpm + (b.commanded_speed_rpm - a.shaft_speed_rpm).clamp(-max_change, max_change);
        assert!(
            (b.shaft_speed_rpm - expected).abs() <= 1.0,
            "t = {} s: speed {} rpm, expected {expected} rpm (from {} rpm towards the target {} rpm at {slew_rpm_per_s} rpm/s)",
            b.header.stamp.as_secs_f64(),
            b.shaft_speed_rpm,
            a.shaft_speed_rpm,
            b.commanded_speed_rpm
        );
    }
    assert!(
        (last.shaft_speed_rpm - last.commanded_speed_rpm).abs() <= 1.0,
        "the ramp ends at {} rpm, short of the last command {} rpm",
        last.shaft_speed_rpm,
        last.commanded_speed_rpm
    );
    let mean = |f: &dyn Fn(f64) -> bool| {
        let v: Vec<f64> = states.iter().filter(|s| f(s.shaft_speed_rpm)).map(|s| s.shaft_torque).collect();
        assert!(!v.is_empty(), "no state in the speed range");
        v.iter().sum::<f64>() / v.len() as f64
    };
    let turning = mean(&|rpm| rpm >= 60.0);
    assert!(turning < 0.0, "mean torque {turning} N m at >= 60 rpm: the fluid must resist the rotation");
    let slow = mean(&|rpm| rpm > 0.0 && rpm <= 40.0);
    let fast = mean(&|rpm| rpm >= 100.0);
    eprintln!("mean shaft torque: {slow} N m at (0, 40] rpm, {fast} N m at >= 100 rpm");
    assert!(fast < 0.0 && fast.abs() > slow.abs(), "torque {slow} N m at (0, 40] rpm, {fast} N m at >= 100 rpm: must grow with speed");
}
