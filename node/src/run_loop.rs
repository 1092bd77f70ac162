//! `pumpsph run`: wires the plant thread, the transports and the recorder together.
//!
//! One loop dispatches plant events: samples go to the publishers and the recorder,
//! command verdicts to the recorder and the log. A shutdown request (SIGINT/SIGTERM in the
//! binary) stops the plant at its next step; the loop then drains the plant's last events,
//! and the recording is finished on every path.

use std::collections::BTreeMap;
use std::future::Future;
use std::path::PathBuf;
use std::sync::atomic::Ordering;
use std::time::Instant;

use pumpsph_scene::Scene;

use crate::config::{NodeConfig, RunMode};
use crate::error::{NodeError, Result};
use crate::measure::SampleMessage;
use crate::plant::{self, PlantEvent, PlantSpec, SpeedCommand, StopReason, Summary};
use crate::plant_card;
use crate::recorder::{self, RecordItem, Recorder, RecorderOptions, RecordingReport};
use crate::topics::{self, Direction, Topic, TopicKind};
use crate::transport::{CommandSink, Ros2Transport, ZenohTransport};

/// Command-line overrides of a config.
#[derive(Clone, Debug, Default)]
pub struct Overrides {
    /// Enable ROS 2.
    pub ros2: bool,
    /// Enable Zenoh.
    pub zenoh: bool,
    /// Disable recording.
    pub no_record: bool,
    /// End time (s).
    pub end_time: Option<f64>,
    /// Lockstep mode.
    pub lockstep: bool,
    /// Explicit recording file.
    pub record_file: Option<PathBuf>,
}

impl Overrides {
    /// Apply to `cfg` and re-validate.
    ///
    /// # Errors
    /// As [`NodeConfig::validate`].
    pub fn apply(&self, cfg: &mut NodeConfig) -> Result<()> {
        cfg.ros2.enabled |= self.ros2;
        cfg.zenoh.enabled |= self.zenoh;
        if self.no_record {
            cfg.record.enabled = false;
        }
        if let Some(t) = self.end_time {
            cfg.run.end_time = Some(t);
        }
        if self.lockstep {
            cfg.run.mode = RunMode::Lockstep;
        }
        if let Some(f) = &self.record_file {
            cfg.record.file = Some(f.clone());
        }
        cfg.validate()
    }
}

/// How a run ended.
#[derive(Debug)]
pub struct RunReport {
    /// Why the plant stopped.
    pub stop: StopReason,
    /// The recording, if any.
    pub recording: Option<RecordingReport>,
    /// Samples published.
    pub samples: u64,
    /// Commands accepted / rejected.
    pub commands: (u64, u64),
    /// Last summary.
    pub last: Summary,
    /// Wall time (s).
    pub wall_s: f64,
    /// Fluid particles.
    pub fluid: usize,
    /// Simulated time and solver steps at the start (0 from rest; a warm start's).
    pub start: (f64, u64),
    /// The plant card, once the plant was built.
    pub card: Option<serde_json::Value>,
}

impl RunReport {
    /// Whether the run ended normally (end time or requested stop) with an intact recording.
    pub fn ok(&self) -> bool {
        matches!(self.stop, StopReason::EndTime | StopReason::Requested) && self.recording.as_ref().is_none_or(|r| r.fault.is_none())
    }
}

/// A loaded, validated plant: config + scene.
pub struct Prepared {
    /// Config (overrides applied).
    pub config: NodeConfig,
    /// Scene.
    pub scene: Scene,
    /// The scene file's text (stored in the recording).
    pub scene_text: String,
    /// The topics of this plant.
    pub topics: Vec<Topic>,
}

/// Load the scene of `config` and check the mapping.
///
/// # Errors
/// Config, scene and I/O errors.
pub fn prepare(config: NodeConfig) -> Result<Prepared> {
    let path = config.scene_path();
    // The scene as the node config amends it; the recording's metadata carries this text.
    let amended_by = format!("scene_set of {}", config.file.display());
    let (scene, scene_text) = crate::tools::scene_with_overrides(&path, &config.scene_set, &amended_by)?;
    config.validate_against(&scene)?;
    let topics = topics::topics(
        &config.topics.namespace,
        config.plant.suction.is_some(),
        config.plant.discharge.is_some(),
        config.plant.shaft.is_some(),
        &config.plant.published_probes(&scene).into_iter().map(|p| p.name).collect::<Vec<_>>(),
    );
    Ok(Prepared { config, scene, scene_text, topics })
}

/// `YYYYmmdd-HHMMSS` (UTC) of now.
pub fn utc_timestamp() -> String {
    let secs = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_secs()).unwrap_or(0);
    let days = i64::try_from(secs / 86_400).unwrap_or(0);
    let rem = secs % 86_400;
    // Civil from days (H. Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!("{y:04}{m:02}{d:02}-{:02}{:02}{:02}", rem / 3600, (rem % 3600) / 60, rem % 60)
}

/// Where the recording goes: (mcap file, rosbag2 directory if any).
pub fn recording_path(p: &Prepared) -> (PathBuf, Option<PathBuf>) {
    let r = &p.config.record;
    let stem = format!("{}-{}", p.scene.scene.name, utc_timestamp());
    if r.rosbag2 {
        let dir = r.file.clone().unwrap_or_else(|| r.dir.join(&stem));
        let name = dir.file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or(stem);
        (dir.join(format!("{name}_0.mcap")), Some(dir))
    } else {
        (r.file.clone().unwrap_or_else(|| r.dir.join(format!("{stem}.mcap"))), None)
    }
}

/// The `pumpsph` metadata record.
pub fn metadata(p: &Prepared, config_text: &str) -> BTreeMap<String, String> {
    let mut m = BTreeMap::new();
    m.insert("scene_name".into(), p.scene.scene.name.clone());
    m.insert("scene_file".into(), p.config.scene_path().display().to_string());
    m.insert("scene_toml".into(), p.scene_text.clone());
    m.insert("node_config_toml".into(), config_text.to_string());
    // The solver is a workspace member and shares the workspace version.
    m.insert("solver_version".into(), format!("pumpsph-core {}", env!("CARGO_PKG_VERSION")));
    m.insert("node_version".into(), format!("pumpsph {}", env!("CARGO_PKG_VERSION")));
    m.insert("mode".into(), format!("{:?}", p.config.run.mode).to_lowercase());
    m.insert("topics_namespace".into(), p.config.topics.namespace.clone());
    m
}

/// Options of [`run`].
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Show an indicatif progress bar with the live summary.
    pub progress: bool,
}

/// A running node's handle for in-process use (tests, scripts): local commands and stop.
#[derive(Clone)]
pub struct LocalControl {
    sink: CommandSink,
    stop: std::sync::Arc<std::sync::atomic::AtomicBool>,
}

impl LocalControl {
    /// Send a speed command payload (CDR `std_msgs/Float64`) as if it came from a transport:
    /// decoded here, a bad payload reaches the plant as a malformed command.
    pub fn command_payload(&self, payload: impl AsRef<[u8]>) {
        self.sink.send(SpeedCommand::decode(payload.as_ref(), plant::Via::Local));
    }
    /// Send a speed command (rpm).
    pub fn command_rpm(&self, rpm: f64) {
        self.sink.send(SpeedCommand::rpm(rpm, plant::Via::Local));
    }
    /// Ask the plant to stop.
    pub fn stop(&self) {
        self.stop.store(true, Ordering::Relaxed);
    }
}

/// The live one-line summary.
pub fn summary_line(s: &Summary) -> String {
    format!(
        "t={:.3}s rpm={:.1} T={:.3e}Nm Q={:.3e}m3/s H={:.3e}m {:.0} steps/s",
        s.time, s.rpm, s.perf.torque, s.perf.q_discharge, s.perf.head, s.steps_per_s
    )
}

/// Run a prepared plant until its end time, a failure, or `shutdown` resolves.
/// `on_start` receives the local control handle once everything is up.
///
/// # Errors
/// Setup errors (recorder, transports). Failures during the run are in the report.
pub async fn run(
    prepared: Prepared,
    config_text: &str,
    opts: RunOptions,
    shutdown: impl Future<Output = ()>,
    on_start: impl FnOnce(LocalControl),
) -> Result<RunReport> {
    let wall0 = Instant::now();
    let cfg = prepared.config.clone();
    let end_time = cfg.end_time(&prepared.scene);
    // Recorder first: a run that cannot record does not start.
    let mut bag_dir = None;
    let recorder = if cfg.record.enabled {
        let (path, dir) = recording_path(&prepared);
        bag_dir = dir;
        let r = Recorder::create(
            &path,
            &prepared.topics,
            &RecorderOptions { compression: cfg.record.compression, max_bytes: cfg.record.max_bytes, metadata: metadata(&prepared, config_text) },
        )?;
        tracing::info!("recording to {}", path.display());
        let (tx, rx) = tokio::sync::mpsc::channel::<RecordItem>(4096);
        Some((tx, recorder::spawn(r, rx)?))
    } else {
        None
    };
    let names: BTreeMap<TopicKind, String> = prepared.topics.iter().map(|t| (t.kind, t.name.clone())).collect();
    let command_topic = topics::command_topic(&cfg.topics.namespace);
    let card_scene = prepared.scene.clone();
    let mut handle = plant::spawn(PlantSpec { scene: prepared.scene, config: cfg.clone(), end_time })?;
    let sink = CommandSink::new(handle.input.clone());
    let zenoh = if cfg.zenoh.enabled { Some(ZenohTransport::start(&cfg.zenoh, &prepared.topics, sink.clone()).await?) } else { None };
    let ros2 = if cfg.ros2.enabled { Some(Ros2Transport::start(&cfg.ros2, &prepared.topics, sink.clone())?) } else { None };
    on_start(LocalControl { sink: sink.clone(), stop: handle.stop.clone() });
    drop(sink);

    let bar = if opts.progress {
        let b = indicatif::ProgressBar::new((end_time * 1000.0).round().max(1.0) as u64);
        if let Ok(style) = indicatif::ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {percent:>3}% ETA {eta} {msg}") {
            b.set_style(style.progress_chars("=> "));
        }
        Some(b)
    } else {
        None
    };

    let mut samples = 0u64;
    let mut commands = (0u64, 0u64);
    let mut last = Summary::default();
    let mut fluid = 0;
    let mut start = (0.0, 0u64);
    let mut card_seen = None;
    let flush_every = cfg.record.flush_every_s;
    let mut next_checkpoint = flush_every;
    let mut shutdown = std::pin::pin!(shutdown);
    let mut shutdown_seen = false;
    let rec_tx = recorder.as_ref().map(|(tx, _)| tx.clone());
    let record = |item: RecordItem| {
        let tx = rec_tx.clone();
        async move {
            if let Some(tx) = tx {
                // The recorder thread only stops when this sender closes.
                let _ = tx.send(item).await;
            }
        }
    };
    let stop = loop {
        let ev = tokio::select! {
            ev = handle.events.recv() => ev,
            () = &mut shutdown, if !shutdown_seen => {
                shutdown_seen = true;
                tracing::info!("shutdown requested: stopping the plant");
                handle.stop.store(true, Ordering::Relaxed);
                continue;
            }
        };
        let Some(ev) = ev else { break StopReason::Failed(pumpsph_core::SolverError::InvalidArgument("plant thread ended without a report".into())) };
        match ev {
            PlantEvent::Started(facts) => {
                fluid = facts.fluid;
                start = (facts.start_time, facts.start_step);
                tracing::info!(
                    "plant ready: {} fluid + {} boundary particles, end time {end_time} s, mode {:?}",
                    facts.fluid,
                    facts.boundary,
                    cfg.run.mode
                );
                // The plant card: latched on both transports, a metadata record and a message
                // at t = 0 in the recording.
                let card = plant_card::card(&cfg, &card_scene, &facts);
                for line in plant_card::describe(&card) {
                    tracing::debug!("{line}");
                }
                let payload = SampleMessage::String(pumpsph_msgs::std_msgs::String { data: card.to_string() }).encode();
                if let Some(topic) = names.get(&TopicKind::PlantInfo) {
                    if let Some(z) = &zenoh {
                        z.publish(topic, &payload).await;
                    }
                    if let Some(r) = &ros2 {
                        r.publish(topic, &payload).await;
                    }
                    record(RecordItem::Message { topic: topic.clone(), time_ns: 0, payload }).await;
                }
                record(RecordItem::Metadata { name: plant_card::PLANT_INFO_RECORD.into(), entries: plant_card::metadata_entries(&card) }).await;
                card_seen = Some(card);
            }
            PlantEvent::Command { time, command, outcome } => {
                match &outcome {
                    Ok(_) => commands.0 += 1,
                    Err(_) => commands.1 += 1,
                }
                // Only decoded commands are recorded on the command channel (its schema is
                // std_msgs/Float64), in the canonical encoding (little endian, no padding);
                // the rejection of a malformed one is in the diagnostics topic.
                if let Ok(m) = &command.message {
                    let payload = pumpsph_msgs::encode(m);
                    record(RecordItem::Message { topic: command_topic.clone(), time_ns: recorder::to_ns(time), payload }).await;
                }
                tracing::debug!("command via {} at t = {time}: {outcome:?}", command.via);
            }
            PlantEvent::Sample { time, messages, summary } => {
                samples += 1;
                for (kind, message) in messages {
                    let Some(topic) = names.get(&kind) else { continue };
                    // The one encoding stage: the same bytes go to every transport and the
                    // recorder.
                    let payload = message.encode();
                    if let Some(z) = &zenoh {
                        z.publish(topic, &payload).await;
                    }
                    if let Some(r) = &ros2 {
                        r.publish(topic, &payload).await;
                    }
                    record(RecordItem::Message { topic: topic.clone(), time_ns: recorder::to_ns(time), payload }).await;
                }
                if time >= next_checkpoint {
                    next_checkpoint = ((time / flush_every).floor() + 1.0) * flush_every;
                    record(RecordItem::Checkpoint).await;
                }
                if let Some(b) = &bar {
                    b.set_position((time * 1000.0).round() as u64);
                    b.set_message(summary_line(&summary));
                }
                last = summary;
            }
            PlantEvent::Stopped(reason) => break reason,
        }
    };
    // Up to the plant's stop: closing the transports lingers (see `Ros2Transport::close`).
    let wall_s = wall0.elapsed().as_secs_f64();
    record(RecordItem::Metadata {
        name: plant_card::RUN_SUMMARY_RECORD.into(),
        entries: plant_card::run_summary(wall_s, last.time - start.0, last.step.saturating_sub(start.1), &stop_label(&stop)),
    })
    .await;
    if let Some(b) = &bar {
        b.finish_with_message(summary_line(&last));
    }
    if let Some(z) = zenoh {
        z.close().await;
    }
    if let Some(r) = ros2 {
        r.close().await;
    }
    drop(handle.input);
    drop(rec_tx);
    let recording = match recorder {
        Some((tx, join)) => {
            drop(tx);
            let rep = tokio::task::spawn_blocking(move || join.join())
                .await
                .map_err(|e| NodeError::Internal(format!("recorder join: {e}")))?
                .map_err(|_| NodeError::Internal("the recorder thread panicked".into()))??;
            if let Some(dir) = &bag_dir {
                crate::rosbag::write_metadata(dir, &rep.path)?;
            }
            Some(rep)
        }
        None => None,
    };
    let _ = tokio::task::spawn_blocking(move || handle.thread.join()).await;
    Ok(RunReport { stop, recording, samples, commands, last, wall_s, fluid, start, card: card_seen })
}

/// A short label of why the plant stopped (the run summary record's `stop`).
pub fn stop_label(s: &StopReason) -> String {
    match s {
        StopReason::EndTime => "end time".into(),
        StopReason::Requested => "stopped on request".into(),
        StopReason::Failed(e) => format!("solver failure: {e}"),
        StopReason::LockstepTimeout(e) => format!("lockstep timeout: {e}"),
        StopReason::InputClosed => "command input closed".into(),
    }
}

/// Topics of a plant that a replay can publish (all outgoing ones).
pub fn outgoing(topics: &[Topic]) -> impl Iterator<Item = &Topic> {
    topics.iter().filter(|t| t.direction == Direction::Out)
}
