//! The plant thread: the solver on its own `std::thread` (rayon inside), never in tokio.
//!
//! Data path (one direction): [`PlantInput`] on a bounded std channel -> applied between
//! solver steps -> step -> measurements -> [`PlantEvent`] on a bounded tokio channel (the
//! thread blocks when consumers lag: no sample is ever dropped). Commands arrive typed (the
//! transport decoded them, or says why it could not); they are validated here and stamped
//! with the simulated time at which they take effect, so that the recording of a lockstep run
//! depends only on the command sequence. Samples leave typed ([`SampleMessage`]); the run loop
//! encodes them once for every consumer.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError, TryRecvError};
use std::sync::Arc;
use std::time::{Duration, Instant};

use pumpsph_msgs::diagnostic_msgs::DiagnosticStatus;
use pumpsph_msgs::pumpsph_msgs::PumpState;
use pumpsph_msgs::std_msgs::Float64;
use pumpsph_core::DynSimulation;
use pumpsph_scene::Scene;
use pumpsph_core::SolverError;

use crate::command::{Accepted, Governor, GovernorEvent, Rejection};
use crate::config::{NodeConfig, RunMode, Sampling, WatchdogAction};
use crate::error::NodeError;
use crate::measure::{diagnostics, MeasurementSetup, PeriodMean, PeriodStats, Performance, Readings, SampleMessage};
use crate::plant_card::BuiltFacts;
use crate::topics::TopicKind;

/// Capacity of the command channel into the plant.
pub const INPUT_CAPACITY: usize = 256;
/// Capacity of the event channel out of the plant.
pub const EVENT_CAPACITY: usize = 1024;

/// Which transport a command came in on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Via {
    /// ROS 2 (DDS).
    Ros2,
    /// Zenoh.
    Zenoh,
    /// In-process (tests, scripts).
    Local,
}

impl std::fmt::Display for Via {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Via::Ros2 => "ros2",
            Via::Zenoh => "zenoh",
            Via::Local => "local",
        })
    }
}

/// A payload on the speed command topic that is not a `std_msgs/Float64`, as reported by the
/// transport that received it. The plant rejects it with this reason (logged, published on
/// the diagnostics topic); it is not recorded.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{reason}")]
pub struct MalformedCommand {
    /// Why it could not be decoded.
    pub reason: String,
    /// The payload's length in bytes, where the transport saw the bytes (ros2-client
    /// reports a decoding failure without them).
    pub payload_len: Option<usize>,
}

/// A speed command as a transport received it: the decoded `std_msgs/Float64` (rpm, not
/// validated yet: NaN, infinities and absurd values come as sent), or why the payload could
/// not be decoded.
#[derive(Clone, Debug, PartialEq)]
pub struct SpeedCommand {
    /// Where it came from.
    pub via: Via,
    /// The message, or the decoding failure.
    pub message: Result<Float64, MalformedCommand>,
}

impl SpeedCommand {
    /// A command with the value `rpm`.
    pub fn rpm(rpm: f64, via: Via) -> Self {
        Self { via, message: Ok(Float64 { data: rpm }) }
    }

    /// Decodes a CDR payload (4-byte encapsulation header, either byte order) received on
    /// `via`. Never fails: a bad payload becomes a [`MalformedCommand`].
    pub fn decode(payload: &[u8], via: Via) -> Self {
        let message = pumpsph_msgs::decode::<Float64>(payload)
            .map_err(|e| MalformedCommand { reason: e.to_string(), payload_len: Some(payload.len()) });
        Self { via, message }
    }
}

/// Input to the plant.
#[derive(Clone, Debug, PartialEq)]
pub enum PlantInput {
    /// A speed command (rpm).
    SpeedCommand(SpeedCommand),
}

/// The verdict on a received command.
pub type CommandOutcome = Result<Accepted, Rejection>;

/// Why the plant stopped.
#[derive(Debug)]
pub enum StopReason {
    /// Reached the end time.
    EndTime,
    /// Asked to stop (signal, shutdown).
    Requested,
    /// The solver failed.
    Failed(SolverError),
    /// Lockstep timeout.
    LockstepTimeout(NodeError),
    /// The command channel closed in lockstep (nobody can answer any more).
    InputClosed,
}

/// A live summary for the progress line.
#[derive(Clone, Copy, Debug, Default)]
pub struct Summary {
    /// Simulated time (s).
    pub time: f64,
    /// Applied speed (rpm).
    pub rpm: f64,
    /// Performance.
    pub perf: Performance,
    /// Steps so far.
    pub step: u64,
    /// Steps per wall second since the last sample.
    pub steps_per_s: f64,
}

/// Output of the plant.
#[derive(Debug)]
pub enum PlantEvent {
    /// Built and ready: particle counts, setup and first time step (for the plant card).
    Started(BuiltFacts),
    /// A received command and what was done with it, at simulated `time`.
    Command {
        /// Simulated time at which it takes effect.
        time: f64,
        /// The command as received.
        command: SpeedCommand,
        /// Verdict.
        outcome: CommandOutcome,
    },
    /// One published sample.
    Sample {
        /// Simulated time (s).
        time: f64,
        /// Messages, typed, in publish order.
        messages: Vec<(TopicKind, SampleMessage)>,
        /// For the progress line.
        summary: Summary,
    },
    /// The last event: the plant stopped.
    Stopped(StopReason),
}

/// What the plant needs to run, prepared from the config and scene.
pub struct PlantSpec {
    /// The scene.
    pub scene: Scene,
    /// The node config.
    pub config: NodeConfig,
    /// End time (s).
    pub end_time: f64,
}

/// Handle to the plant thread.
pub struct PlantHandle {
    /// Send commands.
    pub input: std::sync::mpsc::SyncSender<PlantInput>,
    /// Receive events.
    pub events: tokio::sync::mpsc::Receiver<PlantEvent>,
    /// Set to stop the plant at the next step.
    pub stop: Arc<AtomicBool>,
    /// The thread.
    pub thread: std::thread::JoinHandle<()>,
}

/// Start the plant thread. The simulation is built on the thread (building takes a while
/// for big scenes); a build failure arrives as `Stopped(Failed)`.
pub fn spawn(spec: PlantSpec) -> Result<PlantHandle, NodeError> {
    let (in_tx, in_rx) = std::sync::mpsc::sync_channel(INPUT_CAPACITY);
    let (ev_tx, ev_rx) = tokio::sync::mpsc::channel(EVENT_CAPACITY);
    let stop = Arc::new(AtomicBool::new(false));
    let stop2 = stop.clone();
    let thread = std::thread::Builder::new()
        .name("pumpsph-plant".into())
        .spawn(move || {
            let reason = match Plant::new(spec, in_rx, ev_tx.clone(), stop2) {
                Ok(mut p) => p.run(),
                Err(e) => StopReason::Failed(e),
            };
            // The receiver may be gone at shutdown; nothing left to report to then.
            let _ = ev_tx.blocking_send(PlantEvent::Stopped(reason));
        })
        .map_err(|e| NodeError::Internal(format!("cannot start the plant thread: {e}")))?;
    Ok(PlantHandle { input: in_tx, events: ev_rx, stop, thread })
}

struct Plant {
    sim: Box<dyn DynSimulation>,
    geometry: MeasurementSetup,
    governor: Governor,
    shaft: Option<usize>,
    /// Other moving bodies with scripted profiles: (id, profile).
    scripted: Vec<(usize, pumpsph_scene::MotionProfile)>,
    shaft_velocity: [f64; 3],
    cfg: NodeConfig,
    end_time: f64,
    input: Receiver<PlantInput>,
    events: tokio::sync::mpsc::Sender<PlantEvent>,
    stop: Arc<AtomicBool>,
    /// Pending diagnostics for the next sample: (level, message, values).
    pending: Vec<crate::measure::DiagnosticEntry>,
    /// Health of the next sample.
    health: (u8, String),
    input_closed: bool,
    last_wall: Instant,
    last_step: u64,
    lost_reported: usize,
    node_name: String,
    /// Readings of the last sample taken from a valid state: the FAILED sample after a solver
    /// blow-up repeats them (the state at the failure is not a measurement).
    last_good: Option<Readings>,
    /// The running mean of the current sample period ([`Sampling::Mean`]).
    period: PeriodMean,
    /// The statistics of the current sample period over its steps (both samplings).
    stats: PeriodStats,
    /// Simulated time of the last sample.
    last_sample_time: f64,
}

/// Events and samples cannot be sent: the consumer is gone. Stop quietly.
struct Disconnected;

impl Plant {
    fn new(
        spec: PlantSpec,
        input: Receiver<PlantInput>,
        events: tokio::sync::mpsc::Sender<PlantEvent>,
        stop: Arc<AtomicBool>,
    ) -> Result<Self, SolverError> {
        let PlantSpec { scene, config, end_time } = spec;
        let mut sim = pumpsph_scene::build(&scene)?;
        if let Some(path) = config.initial_state_path() {
            let bytes = std::fs::read(&path).map_err(|e| SolverError::InvalidArgument(format!("run.initial_state {}: {e}", path.display())))?;
            sim.read_checkpoint(&bytes, &path)?;
            if sim.time() >= end_time {
                return Err(SolverError::InvalidArgument(format!(
                    "run.initial_state {} is at t = {} s, at or after the end time {end_time} s: set run.end_time beyond it",
                    path.display(),
                    sim.time()
                )));
            }
        }
        let dims = scene.scene.dimensions;
        let find = |n: &Option<String>| n.as_ref().and_then(|n| scene.sections.iter().find(|s| &s.name == n).cloned());
        let suction = find(&config.plant.suction);
        let discharge = find(&config.plant.discharge);
        let dz = match (&suction, &discharge) {
            (Some(s), Some(d)) => MeasurementSetup::elevation_difference(s, d, scene.physics.gravity),
            _ => 0.0,
        };
        let geometry = MeasurementSetup {
            rho0: scene.physics.rho0,
            depth: config.depth(dims),
            gauge_reference: config.plant.gauge_reference_pa,
            suction,
            discharge,
            dz,
            shaft: config.plant.shaft.clone(),
            euler: config.plant.euler,
            probes: config.plant.published_probes(&scene),
        };
        let shaft_spec = config.plant.shaft.as_ref().and_then(|n| scene.bodies.iter().find(|b| &b.name == n));
        let profile = shaft_spec.and_then(|b| b.profile.as_ref()).map(|p| p.rpm.clone()).unwrap_or_default();
        let shaft_velocity = shaft_spec.and_then(|b| b.profile.as_ref()).map(|p| p.velocity).unwrap_or_default();
        let shaft = config.plant.shaft.as_ref().and_then(|n| sim.body_id(n));
        let scripted = scene
            .bodies
            .iter()
            .filter(|b| Some(&b.name) != config.plant.shaft.as_ref())
            .filter_map(|b| Some((sim.body_id(&b.name)?, b.profile.clone()?)))
            .collect();
        let mut governor = Governor::new(config.command.clone(), profile);
        if config.run.initial_state.is_some() {
            if let Some(b) = shaft.and_then(|id| sim.bodies().get(id)) {
                governor.warm_start(b.rpm(), sim.time());
            }
        }
        let t0 = sim.time();
        Ok(Self {
            sim,
            geometry,
            governor,
            shaft,
            scripted,
            shaft_velocity,
            node_name: config.ros2.node_name.clone(),
            cfg: config,
            end_time,
            input,
            events,
            stop,
            pending: Vec::new(),
            health: (PumpState::HEALTH_OK, String::new()),
            last_good: None,
            period: PeriodMean::default(),
            stats: PeriodStats::default(),
            last_sample_time: t0,
            input_closed: false,
            last_wall: Instant::now(),
            last_step: 0,
            lost_reported: 0,
        })
    }

    fn send(&self, e: PlantEvent) -> Result<(), Disconnected> {
        self.events.blocking_send(e).map_err(|_| Disconnected)
    }

    fn degrade(&mut self, msg: String, values: Vec<(String, String)>) {
        tracing::warn!("{msg}");
        if self.health.0 == PumpState::HEALTH_OK {
            self.health = (PumpState::HEALTH_DEGRADED, msg.clone());
        }
        self.pending.push((DiagnosticStatus::WARN, msg, values));
    }

    /// Validate and apply one command at the current simulated time. Returns whether it was
    /// a well-formed speed value (the controller's answer in lockstep).
    fn handle(&mut self, input: PlantInput) -> Result<bool, Disconnected> {
        let PlantInput::SpeedCommand(command) = input;
        let via = command.via;
        let time = self.sim.time();
        let outcome = match &command.message {
            Err(e) => Err(Rejection::Malformed(e.reason.clone())),
            Ok(_) if self.shaft.is_none() => Err(Rejection::NoShaft),
            Ok(m) => self.governor.command(m.data, time),
        };
        let well_formed = command.message.is_ok();
        match &outcome {
            Err(r) => {
                let mut values = vec![("transport".to_string(), via.to_string())];
                if let Err(MalformedCommand { payload_len: Some(n), .. }) = &command.message {
                    values.push(("payload_len".into(), n.to_string()));
                }
                self.degrade(format!("speed command rejected ({via}, t = {time:.4} s): {r}"), values);
            }
            Ok(a) if a.clamped() => self.degrade(
                format!("speed command {} rpm clamped to {} rpm ({via})", a.requested, a.target),
                vec![("requested_rpm".into(), a.requested.to_string()), ("target_rpm".into(), a.target.to_string())],
            ),
            Ok(a) => tracing::debug!("speed command {} rpm accepted ({via})", a.target),
        }
        self.send(PlantEvent::Command { time, command, outcome })?;
        Ok(well_formed)
    }

    fn drain(&mut self) -> Result<(), Disconnected> {
        loop {
            match self.input.try_recv() {
                Ok(i) => {
                    self.handle(i)?;
                }
                Err(TryRecvError::Empty) => return Ok(()),
                Err(TryRecvError::Disconnected) => {
                    self.input_closed = true;
                    return Ok(());
                }
            }
        }
    }

    /// Lockstep: wait (wall clock, bounded) for the controller's well-formed command.
    fn wait_for_controller(&mut self) -> Result<Option<StopReason>, Disconnected> {
        let timeout = Duration::from_secs_f64(self.cfg.run.lockstep_timeout_s);
        let deadline = Instant::now() + timeout;
        loop {
            if self.stop.load(Ordering::Relaxed) {
                return Ok(Some(StopReason::Requested));
            }
            let now = Instant::now();
            if now >= deadline {
                let topic = crate::topics::command_topic(&self.cfg.topics.namespace);
                return Ok(Some(StopReason::LockstepTimeout(NodeError::LockstepTimeout {
                    topic,
                    sim_time: self.sim.time(),
                    timeout_s: self.cfg.run.lockstep_timeout_s,
                })));
            }
            // Wake up regularly to notice a stop request.
            let slice = (deadline - now).min(Duration::from_millis(50));
            match self.input.recv_timeout(slice) {
                Ok(i) => {
                    if self.handle(i)? {
                        return Ok(None);
                    }
                }
                Err(RecvTimeoutError::Timeout) => {}
                Err(RecvTimeoutError::Disconnected) => return Ok(Some(StopReason::InputClosed)),
            }
        }
    }

    fn readings(&self) -> Readings {
        let body = self.shaft.and_then(|id| self.sim.bodies().get(id));
        Readings {
            time: self.sim.time(),
            suction: self.geometry.suction.as_ref().map(|s| self.sim.section(s)),
            discharge: self.geometry.discharge.as_ref().map(|s| self.sim.section(s)),
            force: body.map_or([0.0; 3], |b| b.force),
            torque: body.map_or([0.0; 3], |b| b.torque),
            axis: body.map_or([0.0, 0.0, 1.0], |b| b.axis),
            rpm: body.map_or(f64::NAN, |b| b.rpm()),
            commanded_rpm: if self.shaft.is_some() { self.governor.target() } else { f64::NAN },
            step: self.sim.step_count(),
            dt: self.sim.dt(),
            fluid: self.sim.fluid_count(),
            lost: self.sim.particles_lost(),
            health: self.health.clone(),
            probes: self.geometry.probes.iter().map(|p| self.sim.probe_in(p.point, p.mode).pressure).collect(),
        }
    }

    fn sample(&mut self) -> Result<(), Disconnected> {
        let lost = self.sim.particles_lost();
        if lost > self.lost_reported {
            let n = lost - self.lost_reported;
            self.lost_reported = lost;
            self.degrade(format!("{n} fluid particles left the domain (total {lost})"), vec![("lost_total".into(), lost.to_string())]);
        }
        let r = if self.health.0 == PumpState::HEALTH_FAILED {
            match self.last_good.clone() {
                Some(mut g) => {
                    g.health = self.health.clone();
                    g
                }
                None => self.readings(),
            }
        } else {
            let r = self.readings();
            let r = if self.cfg.plant.sampling == Sampling::Mean { self.period.take(r) } else { r };
            self.last_good = Some(r.clone());
            r
        };
        let perf = self.geometry.performance(&r);
        let diag = if self.pending.is_empty() {
            None
        } else {
            Some(diagnostics(r.time, &self.node_name, &std::mem::take(&mut self.pending)))
        };
        let now = Instant::now();
        let wall = now.duration_since(self.last_wall).as_secs_f64();
        let period = r.time - self.last_sample_time;
        self.last_sample_time = r.time;
        let frame = self.geometry.shaft.clone().unwrap_or_default();
        let stats = self.stats.take(r.time, &frame, period, wall);
        let messages = self.geometry.messages(&r, &perf, Some(stats), diag);
        let steps = r.step - self.last_step;
        self.last_wall = now;
        self.last_step = r.step;
        let summary = Summary { time: r.time, rpm: r.rpm, perf, step: r.step, steps_per_s: if wall > 0.0 { steps as f64 / wall } else { 0.0 } };
        // Health applies to one sample; degradations are reported again when they recur.
        if self.health.0 == PumpState::HEALTH_DEGRADED {
            self.health = (PumpState::HEALTH_OK, String::new());
        }
        self.send(PlantEvent::Sample { time: r.time, messages, summary })
    }

    fn final_sample(&mut self, level: u8, health: u8, msg: String) -> Result<(), Disconnected> {
        self.health = (health, msg.clone());
        self.pending.push((level, msg, Vec::new()));
        self.sample()
    }

    fn apply_motion(&mut self) -> Result<(), SolverError> {
        let t = self.sim.time();
        let dt = self.sim.dt();
        let (rpm, ev) = self.governor.advance(t, dt);
        if let Some(GovernorEvent::WatchdogFired { time, action, target }) = ev {
            let what = match action {
                WatchdogAction::Hold => format!("holding {target} rpm"),
                WatchdogAction::RampDown => format!("ramping down to {target} rpm"),
            };
            let msg = format!("watchdog: no speed command for {} s (t = {time:.4} s), {what}", self.cfg.command.watchdog_s);
            self.degrade(msg, vec![("target_rpm".into(), target.to_string())]);
        }
        if let Some(id) = self.shaft {
            self.sim.set_body_motion(id, pumpsph_scene::rpm_to_rad_s(rpm), self.shaft_velocity)?;
        }
        for (id, p) in &self.scripted {
            self.sim.set_body_motion(*id, p.omega_at(t), p.velocity)?;
        }
        Ok(())
    }

    fn run(&mut self) -> StopReason {
        match self.run_inner() {
            Ok(r) => r,
            Err(Disconnected) => StopReason::Requested,
        }
    }

    fn run_inner(&mut self) -> Result<StopReason, Disconnected> {
        self.send(PlantEvent::Started(BuiltFacts {
            dim: self.sim.dim(),
            setup: self.sim.setup().clone(),
            start_time: self.sim.time(),
            start_rpm: self.governor.applied(),
            start_step: self.sim.step_count(),
            fluid: self.sim.fluid_count(),
            boundary: self.sim.boundary_count(),
            dt: self.sim.dt(),
        }))?;
        let mode = self.cfg.run.mode;
        let pp = self.cfg.run.publish_period;
        let cp = self.cfg.run.control_period;
        let eps = 1e-12;
        let wall0 = Instant::now();
        // The initial state (t = 0, or a warm start's time), then (lockstep) the controller's
        // first command.
        self.sample()?;
        let t0 = self.sim.time();
        let mut next_publish = ((t0 / pp + 1e-9).floor() + 1.0) * pp;
        let mut next_control = ((t0 / cp + 1e-9).floor() + 1.0) * cp;
        if mode == RunMode::Lockstep {
            if let Some(r) = self.wait_for_controller()? {
                return self.finish(r);
            }
        }
        let mut next_flush_note = 0.0;
        loop {
            if self.stop.load(Ordering::Relaxed) {
                return self.finish(StopReason::Requested);
            }
            if mode != RunMode::Lockstep {
                self.drain()?;
            }
            if let Err(e) = self.apply_motion() {
                return self.finish(StopReason::Failed(e));
            }
            let info = match self.sim.step() {
                Ok(i) => i,
                Err(e) => return self.finish(StopReason::Failed(e)),
            };
            // Every step's reading enters the period's statistics, and its mean when sampling
            // is "mean".
            let r = self.readings();
            self.stats.add(&self.geometry.performance(&r), info.dt);
            if self.cfg.plant.sampling == Sampling::Mean {
                self.period.add(&r, info.dt);
            }
            let t = info.time;
            let at_control = mode == RunMode::Lockstep && t >= next_control - eps;
            let at_end = t >= self.end_time - eps;
            if at_end {
                return self.finish(StopReason::EndTime);
            }
            if t >= next_publish - eps || at_control {
                self.sample()?;
                next_publish = ((t / pp).floor() + 1.0) * pp;
            }
            if at_control {
                next_control = ((t / cp).floor() + 1.0) * cp;
                if let Some(r) = self.wait_for_controller()? {
                    return self.finish(r);
                }
            }
            if mode == RunMode::Paced {
                let ahead = t / self.cfg.run.real_time_factor - wall0.elapsed().as_secs_f64();
                if ahead > 1e-3 {
                    std::thread::sleep(Duration::from_secs_f64(ahead));
                }
            }
            if self.input_closed && mode == RunMode::Lockstep {
                return self.finish(StopReason::InputClosed);
            }
            if t >= next_flush_note {
                next_flush_note = t + 1.0;
                tracing::trace!("t = {t:.3} s, step {}", info.step);
            }
        }
    }

    /// Publish the final sample for `reason` and return it.
    fn finish(&mut self, reason: StopReason) -> Result<StopReason, Disconnected> {
        match &reason {
            StopReason::EndTime => self.final_sample(DiagnosticStatus::OK, PumpState::HEALTH_STOPPED, "end of run".into())?,
            StopReason::Requested => self.final_sample(DiagnosticStatus::OK, PumpState::HEALTH_STOPPED, "stopped on request".into())?,
            StopReason::InputClosed => {
                self.final_sample(DiagnosticStatus::WARN, PumpState::HEALTH_STOPPED, "command input closed".into())?
            }
            StopReason::LockstepTimeout(e) => self.final_sample(DiagnosticStatus::ERROR, PumpState::HEALTH_STOPPED, e.to_string())?,
            StopReason::Failed(e) => {
                tracing::error!("{e}");
                self.final_sample(DiagnosticStatus::ERROR, PumpState::HEALTH_FAILED, e.to_string())?
            }
        }
        Ok(reason)
    }
}
