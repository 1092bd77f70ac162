//! The node configuration file (TOML): which scene, how its measurements map to the pump's
//! signals, command limits, pacing, transports and recording.
//!
//! Unknown fields are errors; [`NodeConfig::validate`] checks every value and names the file
//! and field. Every field is documented in `node/README.md` ("Config reference");
//! `launch_configs/node_default.toml` is the documented default (the 2D pump);
//! `launch_configs/node_paddle_loop.toml` the cheap paddle plant.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use pumpsph_core::measure::pump::EulerGeometry;

use crate::error::{NodeError, Result};

/// A whole node config file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NodeConfig {
    /// Scene file, relative to this config file.
    pub scene: PathBuf,
    /// Overrides of the scene's fields, as a study's `set` and `simulate --set` address them
    /// (a dotted path, array elements by index, the value in TOML), applied before the scene is
    /// checked: one scene file serves several plants (a spacing, a start-up, a throttle).
    #[serde(default)]
    pub scene_set: toml::Table,
    /// Measurement mapping.
    #[serde(default)]
    pub plant: PlantConfig,
    /// Speed command limits and source.
    pub command: CommandConfig,
    /// Run length and pacing.
    #[serde(default)]
    pub run: RunConfig,
    /// Topic names.
    #[serde(default)]
    pub topics: TopicsConfig,
    /// ROS 2 (DDS) transport.
    #[serde(default)]
    pub ros2: Ros2Config,
    /// Zenoh transport.
    #[serde(default)]
    pub zenoh: ZenohConfig,
    /// MCAP recording.
    #[serde(default)]
    pub record: RecordConfig,
    /// The config file's path (for errors and relative paths); not part of the file.
    #[serde(skip)]
    pub file: PathBuf,
}

/// `[plant]`: which scene objects are the pump's shaft and flanges.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlantConfig {
    /// Name of the moving body that is the driven shaft (its speed is commanded, its torque
    /// measured). `None`: no shaft; speed commands are rejected.
    #[serde(default)]
    pub shaft: Option<String>,
    /// Name of the scene section that is the suction flange.
    #[serde(default)]
    pub suction: Option<String>,
    /// Name of the scene section that is the discharge flange.
    #[serde(default)]
    pub discharge: Option<String>,
    /// 2D scenes only: depth (m) that turns per-unit-depth flow (m^2/s), torque (N m/m) and
    /// power (W/m) into 3D-equivalent values (m^3/s, N m, W). Pressures and head are
    /// unchanged. Default 1 m; must be left out (or 1) for 3D scenes.
    #[serde(default)]
    pub depth_2d: Option<f64>,
    /// Impeller data for the Euler power estimate; `None` publishes NaN.
    #[serde(default)]
    pub euler: Option<EulerGeometry>,
    /// Gauge reference (Pa) subtracted from the solver's pressure (which is 0 at the rest
    /// density) before publishing; default 0.
    #[serde(default)]
    pub gauge_reference_pa: f64,
    /// Which of the scene's point probes (pressure taps) to publish, each on
    /// `<namespace>/probes/<name>/pressure`. Left out: all of them; `[]`: none.
    #[serde(default)]
    pub probes: Option<Vec<String>>,
    /// How each published sample is taken from the solver steps of its period: `"mean"`
    /// (default) or `"instantaneous"`, see [`Sampling`].
    #[serde(default)]
    pub sampling: Sampling,
    /// The pump's catalogue point, printed beside the run's operating point at its end.
    #[serde(default)]
    pub catalogue: Option<CataloguePoint>,
    /// The operating point this plant's committed study measured, for the plant card
    /// (`/pump/plant_info`, [`crate::plant_card`]).
    #[serde(default)]
    pub fidelity: Option<Fidelity>,
}

/// The operating point a committed study measured for this plant (same scene, spacing,
/// start-up and valve): the plant card reports it and its errors against the catalogue. The
/// integration tests check every shipped config's values against the study's table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fidelity {
    /// The study's table, relative to the repository root (e.g.
    /// `docs/studies/pump_2d_default_plant.csv`).
    pub study: String,
    /// The run's row: its axis labels joined by " / ".
    pub run: String,
    /// The run's outcome as the study classed it (`completed`, or `degraded (...)` with the
    /// check it failed).
    pub outcome: String,
    /// Averaging window (s) of the measurement.
    pub window_s: [f64; 2],
    /// Flow (m^3/h).
    pub flow_m3h: f64,
    /// Head (m).
    pub head_m: f64,
    /// Shaft power (kW).
    pub shaft_power_kw: f64,
    /// Efficiency (fraction).
    pub efficiency: f64,
}

/// A pump's catalogue (duty) point at the plant's rated speed.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CataloguePoint {
    /// Flow (m^3/h).
    pub flow_m3h: f64,
    /// Head (m).
    pub head_m: f64,
    /// Shaft power (kW).
    pub shaft_power_kw: f64,
    /// Efficiency (fraction, 0-1).
    pub efficiency: f64,
}

/// How a published sample of the pressures, flows, loads, speed and probes is taken from the
/// solver steps of its publish period (of its control period in lockstep).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Sampling {
    /// The time-weighted mean over the period of every step's reading, as the anti-aliasing
    /// filter of a data-acquisition system: the acoustic ringing of a weakly compressible
    /// solver (periods of a few steps) averages out instead of aliasing into the sample rate.
    /// Head, powers and efficiency are computed from the mean readings.
    #[default]
    Mean,
    /// The reading of the period's last step alone.
    Instantaneous,
}

impl Default for PlantConfig {
    fn default() -> Self {
        Self {
            shaft: None,
            suction: None,
            discharge: None,
            depth_2d: None,
            euler: None,
            gauge_reference_pa: 0.0,
            probes: None,
            sampling: Sampling::Mean,
            catalogue: None,
            fidelity: None,
        }
    }
}

impl PlantConfig {
    /// The scene probes this plant publishes, in the scene's order (see [`PlantConfig::probes`]).
    pub fn published_probes(&self, scene: &pumpsph_scene::Scene) -> Vec<pumpsph_scene::ProbeSpec> {
        scene.probes.iter().filter(|p| self.probes.as_ref().is_none_or(|names| names.contains(&p.name))).cloned().collect()
    }
}

/// What the watchdog does when no command arrives in time.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WatchdogAction {
    /// Keep the last target.
    Hold,
    /// Ramp (at the slew rate) to `safe_rpm`.
    RampDown,
}

/// `[command]`: validation, limits and source of the shaft speed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CommandConfig {
    /// Lower limit (rpm); accepted commands are clamped into `[min_rpm, max_rpm]`. When
    /// `min_rpm >= 0`, negative commands are rejected (reverse rotation not allowed). Default 0.
    #[serde(default)]
    pub min_rpm: f64,
    /// Upper limit (rpm).
    pub max_rpm: f64,
    /// Commands with `|rpm|` above this are rejected as implausible instead of clamped;
    /// default `10 * max(|min_rpm|, |max_rpm|)`.
    #[serde(default)]
    pub max_plausible_rpm: Option<f64>,
    /// Slew-rate limit (rpm per simulated second) applied to every speed change, scripted or
    /// commanded.
    pub slew_rpm_per_s: f64,
    /// Watchdog timeout (simulated seconds) after the last accepted external command;
    /// 0 disables. Only armed once an external command has arrived.
    #[serde(default)]
    pub watchdog_s: f64,
    /// Watchdog action; default `ramp_down`.
    #[serde(default = "default_watchdog_action")]
    pub watchdog_action: WatchdogAction,
    /// Target of `ramp_down` (rpm); default 0.
    #[serde(default)]
    pub safe_rpm: f64,
    /// Follow the shaft body's scripted `profile` from the scene until the first external
    /// command arrives (default true). When false, the shaft starts at `safe_rpm`.
    #[serde(default = "yes")]
    pub scripted_until_command: bool,
}

fn default_watchdog_action() -> WatchdogAction {
    WatchdogAction::RampDown
}
fn yes() -> bool {
    true
}

impl CommandConfig {
    /// The rejection threshold in rpm.
    pub fn plausible_limit(&self) -> f64 {
        self.max_plausible_rpm.unwrap_or(10.0 * self.min_rpm.abs().max(self.max_rpm.abs()))
    }
}

/// Pacing mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RunMode {
    /// As fast as the solver goes.
    Free,
    /// Simulated time advances at most `real_time_factor` times wall time.
    Paced,
    /// Publish every `control_period`, then wait for the controller's command.
    Lockstep,
}

/// `[run]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunConfig {
    /// Simulated end time (s); default: the scene's `run.end_time`.
    #[serde(default)]
    pub end_time: Option<f64>,
    /// `free` (default), `paced` or `lockstep`.
    #[serde(default = "default_mode")]
    pub mode: RunMode,
    /// `paced`: simulated seconds per wall second; default 1.
    #[serde(default = "one")]
    pub real_time_factor: f64,
    /// `lockstep`: simulated seconds between controller exchanges; default 0.05.
    #[serde(default = "default_control_period")]
    pub control_period: f64,
    /// `lockstep`: wall seconds to wait for the controller before stopping; default 10.
    #[serde(default = "default_timeout")]
    pub lockstep_timeout_s: f64,
    /// Simulated seconds between published samples; default 0.01. In lockstep, samples are
    /// also published at every control period boundary.
    #[serde(default = "default_publish_period")]
    pub publish_period: f64,
    /// A solver checkpoint (`pumpsph simulate --set output.checkpoint_every=...`, relative to
    /// this file) to start from instead of rest: a warm plant, at the checkpoint's simulated
    /// time and shaft speed, so that a controller test skips the start-up. It must come from
    /// the same scene (physics, numerics, bodies; the throttle may differ); `end_time` must
    /// lie beyond its time.
    #[serde(default)]
    pub initial_state: Option<PathBuf>,
}

fn default_mode() -> RunMode {
    RunMode::Free
}
fn one() -> f64 {
    1.0
}
fn default_control_period() -> f64 {
    0.05
}
fn default_timeout() -> f64 {
    10.0
}
fn default_publish_period() -> f64 {
    0.01
}

impl Default for RunConfig {
    fn default() -> Self {
        Self {
            end_time: None,
            mode: default_mode(),
            real_time_factor: one(),
            control_period: default_control_period(),
            lockstep_timeout_s: default_timeout(),
            publish_period: default_publish_period(),
            initial_state: None,
        }
    }
}

/// `[topics]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TopicsConfig {
    /// Namespace of every topic but `/clock`; default `/pump`.
    #[serde(default = "default_namespace")]
    pub namespace: String,
}

fn default_namespace() -> String {
    "/pump".into()
}

impl Default for TopicsConfig {
    fn default() -> Self {
        Self { namespace: default_namespace() }
    }
}

/// `[ros2]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Ros2Config {
    /// Enable the DDS transport; default false.
    #[serde(default)]
    pub enabled: bool,
    /// DDS domain; default: the `ROS_DOMAIN_ID` environment variable, else 0.
    #[serde(default)]
    pub domain_id: Option<u16>,
    /// Discover and talk on loopback only (default true), like
    /// `ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST` on the rclpy side.
    #[serde(default = "yes")]
    pub localhost_only: bool,
    /// ROS node name; default `pumpsph`.
    #[serde(default = "default_node_name")]
    pub node_name: String,
}

fn default_node_name() -> String {
    "pumpsph".into()
}

impl Default for Ros2Config {
    fn default() -> Self {
        Self { enabled: false, domain_id: None, localhost_only: true, node_name: default_node_name() }
    }
}

impl Ros2Config {
    /// The domain to use: config, else `ROS_DOMAIN_ID`, else 0.
    pub fn effective_domain(&self) -> Result<u16> {
        if let Some(d) = self.domain_id {
            return Ok(d);
        }
        match std::env::var("ROS_DOMAIN_ID") {
            Ok(s) if !s.trim().is_empty() => s.trim().parse::<u16>().ok().filter(|d| *d <= 232).ok_or_else(|| {
                NodeError::ConfigValue {
                    file: "environment".into(),
                    field: "ROS_DOMAIN_ID".into(),
                    value: s.clone(),
                    allowed: "must be an integer in [0, 232]".into(),
                }
            }),
            _ => Ok(0),
        }
    }
}

/// `[zenoh]`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ZenohConfig {
    /// Enable the Zenoh transport; default false.
    #[serde(default)]
    pub enabled: bool,
    /// Endpoints to listen on, e.g. `["tcp/127.0.0.1:7447"]`.
    #[serde(default)]
    pub listen: Vec<String>,
    /// Endpoints to connect to.
    #[serde(default)]
    pub connect: Vec<String>,
    /// Multicast scouting; default false (no multicast on loopback here).
    #[serde(default)]
    pub multicast_scouting: bool,
    /// Prefix put before every key (like zenoh-bridge-ros2dds's namespace); default none.
    #[serde(default)]
    pub key_prefix: String,
}

/// Chunk compression of the recording.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Compression {
    /// zstd (default).
    Zstd,
    /// Uncompressed chunks.
    None,
}

/// `[record]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RecordConfig {
    /// Record (default true).
    #[serde(default = "yes")]
    pub enabled: bool,
    /// Output directory, relative to the working directory; default `recordings`.
    #[serde(default = "default_record_dir")]
    pub dir: PathBuf,
    /// Explicit output file (overrides `dir`); default `<dir>/<scene>-<UTC timestamp>.mcap`.
    #[serde(default)]
    pub file: Option<PathBuf>,
    /// Write a rosbag2 directory (`metadata.yaml` + the `.mcap`) instead of a bare file.
    #[serde(default)]
    pub rosbag2: bool,
    /// Chunk compression; default zstd.
    #[serde(default = "default_compression")]
    pub compression: Compression,
    /// Close the current chunk (so that it is on disk and survives a hard kill) every this
    /// many simulated seconds; default 0.5.
    #[serde(default = "default_flush")]
    pub flush_every_s: f64,
    /// Stop recording (keeping a valid file of everything before) when the file would grow
    /// past this many bytes; behaves exactly like a full disk. Default: no limit.
    #[serde(default)]
    pub max_bytes: Option<u64>,
}

fn default_record_dir() -> PathBuf {
    PathBuf::from("recordings")
}
fn default_compression() -> Compression {
    Compression::Zstd
}
fn default_flush() -> f64 {
    0.5
}

impl Default for RecordConfig {
    fn default() -> Self {
        Self {
            enabled: true,
            dir: default_record_dir(),
            file: None,
            rosbag2: false,
            compression: default_compression(),
            flush_every_s: default_flush(),
            max_bytes: None,
        }
    }
}

struct Checker<'a> {
    file: &'a str,
}

impl Checker<'_> {
    fn err(&self, field: &str, value: impl std::fmt::Display, allowed: &str) -> NodeError {
        NodeError::ConfigValue {
            file: self.file.to_string(),
            field: field.to_string(),
            value: value.to_string(),
            allowed: allowed.to_string(),
        }
    }

    /// `lo < v <= hi` (open_lo) or `lo <= v <= hi`, finite: the scene files' rule.
    fn range(&self, field: &str, v: f64, lo: f64, hi: f64, open_lo: bool) -> Result<()> {
        match pumpsph_scene::range_violation(v, lo, hi, open_lo) {
            None => Ok(()),
            Some(allowed) => Err(self.err(field, v, &allowed)),
        }
    }
}

impl NodeConfig {
    /// Parse from TOML text; `file` names it in errors and anchors the scene path.
    ///
    /// # Errors
    /// [`NodeError::ConfigSyntax`] or [`NodeError::ConfigValue`].
    pub fn from_toml(text: &str, file: &Path) -> Result<NodeConfig> {
        let mut c: NodeConfig = toml::from_str(text)
            .map_err(|e| NodeError::ConfigSyntax { file: file.display().to_string(), message: e.to_string() })?;
        c.file = file.to_path_buf();
        c.validate()?;
        Ok(c)
    }

    /// Read and parse a config file.
    ///
    /// # Errors
    /// [`NodeError::Io`], or as [`NodeConfig::from_toml`].
    pub fn load(path: &Path) -> Result<NodeConfig> {
        let text = std::fs::read_to_string(path).map_err(|e| NodeError::io(path, e))?;
        Self::from_toml(&text, path)
    }

    /// The scene file's path (relative to the config file's directory).
    pub fn scene_path(&self) -> PathBuf {
        let base = self.file.parent().map(Path::to_path_buf).unwrap_or_default();
        base.join(&self.scene)
    }

    /// The warm start's checkpoint (`run.initial_state`, relative to this file), if any.
    pub fn initial_state_path(&self) -> Option<PathBuf> {
        let base = self.file.parent().map(Path::to_path_buf).unwrap_or_default();
        self.run.initial_state.as_ref().map(|p| base.join(p))
    }

    fn checker(&self) -> String {
        self.file.display().to_string()
    }

    /// Check every value against its allowed range (scene-independent checks).
    ///
    /// # Errors
    /// [`NodeError::ConfigValue`] naming the field.
    pub fn validate(&self) -> Result<()> {
        let f = self.checker();
        let c = Checker { file: &f };
        let p = &self.plant;
        if let Some(d) = p.depth_2d {
            c.range("plant.depth_2d", d, 0.0, 1e3, true)?;
        }
        if let Some((field, v, allowed)) = p.euler.and_then(|e| e.violation()) {
            return Err(c.err(&format!("plant.euler.{field}"), v, &allowed));
        }
        c.range("plant.gauge_reference_pa", p.gauge_reference_pa, -1e9, 1e9, false)?;
        if let Some(cat) = &p.catalogue {
            c.range("plant.catalogue.flow_m3h", cat.flow_m3h, 0.0, 1e7, true)?;
            c.range("plant.catalogue.head_m", cat.head_m, 0.0, 1e5, true)?;
            c.range("plant.catalogue.shaft_power_kw", cat.shaft_power_kw, 0.0, 1e6, true)?;
            c.range("plant.catalogue.efficiency", cat.efficiency, 0.0, 1.0, true)?;
        }
        if let Some(f) = &p.fidelity {
            c.range("plant.fidelity.flow_m3h", f.flow_m3h, -1e7, 1e7, false)?;
            c.range("plant.fidelity.head_m", f.head_m, -1e5, 1e5, false)?;
            c.range("plant.fidelity.shaft_power_kw", f.shaft_power_kw, -1e6, 1e6, false)?;
            c.range("plant.fidelity.efficiency", f.efficiency, -10.0, 10.0, false)?;
            c.range("plant.fidelity.window_s[0]", f.window_s[0], 0.0, f.window_s[1], false)?;
            c.range("plant.fidelity.window_s[1]", f.window_s[1], f.window_s[0], 1e6, false)?;
        }
        let k = &self.command;
        c.range("command.max_rpm", k.max_rpm, -1e6, 1e6, false)?;
        c.range("command.min_rpm", k.min_rpm, -1e6, k.max_rpm, false)
            .map_err(|_| c.err("command.min_rpm", k.min_rpm, &format!("must be finite and <= command.max_rpm = {}", k.max_rpm)))?;
        if let Some(v) = k.max_plausible_rpm {
            let lim = k.min_rpm.abs().max(k.max_rpm.abs());
            c.range("command.max_plausible_rpm", v, lim, 1e9, false)
                .map_err(|_| c.err("command.max_plausible_rpm", v, &format!("must be in [max(|min_rpm|, |max_rpm|) = {lim}, 1e9]")))?;
        }
        c.range("command.slew_rpm_per_s", k.slew_rpm_per_s, 0.0, 1e9, true)?;
        c.range("command.watchdog_s", k.watchdog_s, 0.0, 1e6, false)?;
        if !(k.safe_rpm >= k.min_rpm && k.safe_rpm <= k.max_rpm) {
            return Err(c.err("command.safe_rpm", k.safe_rpm, &format!("must be in [min_rpm, max_rpm] = [{}, {}]", k.min_rpm, k.max_rpm)));
        }
        let r = &self.run;
        if let Some(t) = r.end_time {
            c.range("run.end_time", t, 0.0, 1e6, true)?;
        }
        c.range("run.real_time_factor", r.real_time_factor, 0.0, 1e6, true)?;
        c.range("run.control_period", r.control_period, 0.0, 1e3, true)?;
        c.range("run.lockstep_timeout_s", r.lockstep_timeout_s, 0.0, 1e6, true)?;
        c.range("run.publish_period", r.publish_period, 0.0, 1e3, true)?;
        if let Some(path) = self.initial_state_path() {
            if !path.is_file() {
                return Err(c.err("run.initial_state", path.display(), "a pumpsph checkpoint file (relative to this config), which does not exist"));
            }
        }
        let ns = &self.topics.namespace;
        let ok_ns = ns.starts_with('/')
            && !ns.contains("//")
            && ns.chars().all(|ch| ch.is_ascii_alphanumeric() || ch == '_' || ch == '/')
            && (ns.len() == 1 || !ns.ends_with('/'));
        if !ok_ns {
            return Err(c.err("topics.namespace", ns, "must be an absolute ROS name like \"/pump\" ([A-Za-z0-9_/], no trailing or double '/')"));
        }
        if self.ros2.node_name.is_empty() || !self.ros2.node_name.chars().all(|ch| ch.is_ascii_alphanumeric() || ch == '_') {
            return Err(c.err("ros2.node_name", &self.ros2.node_name, "must be non-empty [A-Za-z0-9_]"));
        }
        if let Some(d) = self.ros2.domain_id {
            if d > 232 {
                return Err(c.err("ros2.domain_id", d, "must be in [0, 232]"));
            }
        }
        for (i, e) in self.zenoh.listen.iter().chain(&self.zenoh.connect).enumerate() {
            if !e.contains('/') {
                let field = if i < self.zenoh.listen.len() { "zenoh.listen" } else { "zenoh.connect" };
                return Err(c.err(field, e, "endpoints look like \"tcp/127.0.0.1:7447\""));
            }
        }
        if self.zenoh.key_prefix.starts_with('/') || self.zenoh.key_prefix.ends_with('/') {
            return Err(c.err("zenoh.key_prefix", &self.zenoh.key_prefix, "must not start or end with '/'"));
        }
        c.range("record.flush_every_s", self.record.flush_every_s, 0.0, 1e6, true)?;
        if let Some(m) = self.record.max_bytes {
            if m < 1024 {
                return Err(c.err("record.max_bytes", m, "must be at least 1024"));
            }
        }
        Ok(())
    }

    /// Checks that need the scene: the mapped bodies and sections exist, `depth_2d` fits
    /// the dimension.
    ///
    /// # Errors
    /// [`NodeError::ConfigValue`] naming the field and the names the scene does define.
    pub fn validate_against(&self, scene: &pumpsph_scene::Scene) -> Result<()> {
        let f = self.checker();
        let c = Checker { file: &f };
        let p = &self.plant;
        if let Some(shaft) = &p.shaft {
            let body = scene.bodies.iter().find(|b| &b.name == shaft);
            let names: Vec<&str> = scene.bodies.iter().map(|b| b.name.as_str()).collect();
            match body {
                None => return Err(c.err("plant.shaft", shaft, &format!("no such body in {} (bodies: {names:?})", scene.file))),
                Some(b) if b.motion != pumpsph_core::bodies::BodyMotionKind::Moving => {
                    return Err(c.err("plant.shaft", shaft, "must name a body with motion = \"moving\""))
                }
                Some(_) => {}
            }
        }
        for (field, name) in [("plant.suction", &p.suction), ("plant.discharge", &p.discharge)] {
            if let Some(n) = name {
                if !scene.sections.iter().any(|s| &s.name == n) {
                    let names: Vec<&str> = scene.sections.iter().map(|s| s.name.as_str()).collect();
                    return Err(c.err(field, n, &format!("no such section in {} (sections: {names:?})", scene.file)));
                }
            }
        }
        for n in p.probes.iter().flatten() {
            if !scene.probes.iter().any(|s| &s.name == n) {
                let names: Vec<&str> = scene.probes.iter().map(|s| s.name.as_str()).collect();
                return Err(c.err("plant.probes", n, &format!("no such probe in {} (probes: {names:?})", scene.file)));
            }
        }
        if let Some(bad) = p.published_probes(scene).into_iter().find(|s| !topic_segment(&s.name)) {
            return Err(c.err(
                "plant.probes",
                &bad.name,
                "a probe published as a topic needs a name of letters, digits and '_', starting with a letter (leaving `probes` out publishes all the scene's probes)",
            ));
        }
        if scene.scene.dimensions == 3 {
            if let Some(d) = p.depth_2d {
                if d != 1.0 {
                    return Err(c.err("plant.depth_2d", d, "applies to 2D scenes only; leave it out for a 3D scene"));
                }
            }
        }
        if let Some(t) = self.run.end_time {
            c.range("run.end_time", t, 0.0, 1e6, true)?;
        }
        Ok(())
    }

    /// End time: config, else the scene's.
    pub fn end_time(&self, scene: &pumpsph_scene::Scene) -> f64 {
        self.run.end_time.unwrap_or(scene.run.end_time)
    }

    /// The 2D depth factor (1 for 3D).
    pub fn depth(&self, dims: usize) -> f64 {
        if dims == 2 {
            self.plant.depth_2d.unwrap_or(1.0)
        } else {
            1.0
        }
    }
}

/// Whether `s` can be one segment of a ROS 2 topic name.
fn topic_segment(s: &str) -> bool {
    let mut c = s.chars();
    c.next().is_some_and(|f| f.is_ascii_alphabetic()) && c.all(|ch| ch.is_ascii_alphanumeric() || ch == '_')
}

#[cfg(test)]
mod tests {
    use super::*;

    const MIN: &str = "scene = \"s.toml\"\n[command]\nmax_rpm = 100\nslew_rpm_per_s = 50\n";

    #[test]
    fn minimal_config_gets_documented_defaults() {
        let c = NodeConfig::from_toml(MIN, Path::new("/x/node.toml")).expect("minimal config");
        assert_eq!(c.scene_path(), PathBuf::from("/x/s.toml"));
        assert_eq!(c.run.mode, RunMode::Free);
        assert_eq!(c.run.publish_period, 0.01);
        assert_eq!(c.command.plausible_limit(), 1000.0);
        assert!(c.record.enabled && !c.ros2.enabled && !c.zenoh.enabled);
        assert_eq!(c.topics.namespace, "/pump");
    }

    #[test]
    fn unknown_field_is_a_syntax_error_naming_the_file() {
        let e = NodeConfig::from_toml(&format!("{MIN}bogus = 1\n"), Path::new("n.toml")).expect_err("rejected");
        let s = e.to_string();
        assert!(s.contains("n.toml") && s.contains("bogus"), "{s}");
    }

    #[test]
    fn out_of_range_values_name_field_and_range() {
        let text = MIN.replace("slew_rpm_per_s = 50", "slew_rpm_per_s = -1");
        let e = NodeConfig::from_toml(&text, Path::new("n.toml")).expect_err("rejected");
        assert!(e.to_string().contains("command.slew_rpm_per_s"), "{e}");
        let text = format!("{MIN}[run]\nmode = \"lockstep\"\ncontrol_period = 0\n");
        let e = NodeConfig::from_toml(&text, Path::new("n.toml")).expect_err("rejected");
        assert!(e.to_string().contains("run.control_period") && e.to_string().contains("(0,"), "{e}");
    }
}
