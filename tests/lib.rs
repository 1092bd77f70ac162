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

/// The default node config, recording to `file` (or not at all), transports off.
pub fn default_config(record: Option<&Path>) -> NodeConfig {
    let path = root().join("launch_configs/node_default.toml");
    let mut c = NodeConfig::load(&path).expect("default config");
    c.ros2.enabled = false;
    c.zenoh.enabled = false;
    c.record.enabled = record.is_some();
    c.record.file = record.map(Path::to_path_buf);
    c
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
