//! The command line (clap): the node (`run`), its recordings (`inspect`, `replay`, `recover`)
//! and the batch tools (`simulate`, `study`, `bench`, `scene-info`, `plot`, in [`crate::tools`]).

use std::path::PathBuf;

use clap::{Parser, Subcommand};

use crate::config::{NodeConfig, Ros2Config, ZenohConfig};
use crate::error::{NodeError, Result};
use crate::plant::StopReason;
use crate::run_loop::{self, Overrides, RunOptions};

/// The default node config, relative to the working directory.
pub const DEFAULT_CONFIG: &str = "launch_configs/node_default.toml";

/// pumpsph: an SPH pump plant for ROS 2 / Zenoh co-simulation.
#[derive(Debug, Parser)]
#[command(name = "pumpsph", version, about)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run a plant (default: launch_configs/node_default.toml).
    Run {
        /// Node config file.
        config: Option<PathBuf>,
        /// Enable the ROS 2 (DDS) transport.
        #[arg(long)]
        ros2: bool,
        /// Enable the Zenoh transport.
        #[arg(long)]
        zenoh: bool,
        /// Do not record.
        #[arg(long)]
        no_record: bool,
        /// Simulated end time (s).
        #[arg(long)]
        end_time: Option<f64>,
        /// Lockstep with the controller (see [run] control_period).
        #[arg(long)]
        lockstep: bool,
        /// Recording file (default recordings/<scene>-<timestamp>.mcap).
        #[arg(long)]
        record_file: Option<PathBuf>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    },
    /// Print topics, counts, time span and pump performance of a recording.
    Inspect {
        /// The .mcap file.
        file: PathBuf,
        /// Time window (simulated seconds).
        #[arg(long, num_args = 2, value_names = ["T0", "T1"])]
        window: Option<Vec<f64>>,
        /// Write the state series as CSV.
        #[arg(long)]
        csv: Option<PathBuf>,
        /// Plot speed, torque, flow and head (.png or .svg).
        #[arg(long)]
        plot: Option<PathBuf>,
    },
    /// Republish a recording.
    Replay {
        /// The .mcap file.
        file: PathBuf,
        /// Speed-up over recorded simulated time (default 1; inf = as fast as possible).
        #[arg(long, default_value_t = 1.0)]
        rate: f64,
        /// Publish on ROS 2.
        #[arg(long)]
        ros2: bool,
        /// Publish on Zenoh.
        #[arg(long)]
        zenoh: bool,
        /// Zenoh endpoint to listen on (default tcp/127.0.0.1:7448).
        #[arg(long)]
        zenoh_listen: Option<String>,
        /// Zenoh endpoint to connect to (instead of listening).
        #[arg(long)]
        zenoh_connect: Option<String>,
        /// Wait up to this many seconds for a /clock subscriber before replaying.
        #[arg(long)]
        wait_subscriber: Option<f64>,
    },
    /// Batch-run a scene to CSV series, VTK snapshots and checkpoints.
    Simulate(crate::tools::simulate::SimulateArgs),
    /// Run a study: scene variants scored against a reference, with cost and outcome per run.
    Study(crate::tools::study::StudyArgs),
    /// Run a scene for a fixed number of steps and report its cost and state hash.
    Bench(crate::tools::bench::BenchArgs),
    /// Build a scene and print its particle counts and derived constants.
    SceneInfo(crate::tools::scene_info::SceneInfoArgs),
    /// Draw a scene's particles (2D, or a slab of 3D) to PNG.
    Plot(crate::tools::plot::PlotArgs),
    /// Rewrite the intact part of an unfinished recording (e.g. after kill -9) as a finished file.
    Recover {
        /// The damaged .mcap file.
        file: PathBuf,
        /// Output (default FILE with .recovered.mcap).
        #[arg(long, short)]
        output: Option<PathBuf>,
    },
}

/// Exit codes: 0 ok, 1 setup error, 2 solver failure, 3 lockstep timeout, 4 recording fault.
pub fn exit_code(stop: &StopReason, recording_fault: bool) -> i32 {
    match stop {
        StopReason::Failed(_) => 2,
        StopReason::LockstepTimeout(_) => 3,
        _ if recording_fault => 4,
        _ => 0,
    }
}

/// Resolve SIGINT or SIGTERM.
async fn signals() {
    #[cfg(unix)]
    {
        use tokio::signal::unix::{signal, SignalKind};
        match (signal(SignalKind::interrupt()), signal(SignalKind::terminate())) {
            (Ok(mut i), Ok(mut t)) => {
                tokio::select! {
                    _ = i.recv() => {}
                    _ = t.recv() => {}
                }
            }
            _ => {
                let _ = tokio::signal::ctrl_c().await;
            }
        }
    }
    #[cfg(not(unix))]
    {
        let _ = tokio::signal::ctrl_c().await;
    }
}

/// Execute a parsed command line; returns the process exit code.
///
/// # Errors
/// Setup errors (bad config, unreadable files, transports).
pub async fn execute(cli: Cli) -> Result<i32> {
    match cli.command {
        Command::Run { config, ros2, zenoh, no_record, end_time, lockstep, record_file, quiet } => {
            let path = config.unwrap_or_else(|| PathBuf::from(DEFAULT_CONFIG));
            let text = std::fs::read_to_string(&path).map_err(|e| NodeError::io(&path, e))?;
            let mut cfg = NodeConfig::from_toml(&text, &path)?;
            Overrides { ros2, zenoh, no_record, end_time, lockstep, record_file }.apply(&mut cfg)?;
            let catalogue = cfg.plant.catalogue;
            let prepared = run_loop::prepare(cfg)?;
            let progress = !quiet && std::io::IsTerminal::is_terminal(&std::io::stderr());
            let rep = run_loop::run(prepared, &text, RunOptions { progress }, signals(), |_| {}).await?;
            let steps = rep.last.step.saturating_sub(rep.start.1);
            println!(
                "{}: {} samples, {} steps in {:.1} s wall ({:.0} steps/s), {} fluid particles, commands accepted/rejected {}/{}",
                match &rep.stop {
                    StopReason::EndTime => "finished".to_string(),
                    StopReason::Requested => "stopped on request".to_string(),
                    StopReason::InputClosed => "stopped: command input closed".to_string(),
                    StopReason::Failed(e) => format!("SOLVER FAILURE: {e}"),
                    StopReason::LockstepTimeout(e) => format!("LOCKSTEP TIMEOUT: {e}"),
                },
                rep.samples,
                steps,
                rep.wall_s,
                steps as f64 / rep.wall_s.max(1e-9),
                rep.fluid,
                rep.commands.0,
                rep.commands.1
            );
            println!("last: {}", run_loop::summary_line(&rep.last));
            if let Some(card) = &rep.card {
                for line in crate::plant_card::describe(card) {
                    println!("{line}");
                }
            }
            let simulated = rep.last.time - rep.start.0;
            println!(
                "real-time factor {:.4} (simulated {simulated:.3} s from t = {:.3} s in {:.1} s of wall time)",
                simulated / rep.wall_s.max(1e-9),
                rep.start.0,
                rep.wall_s
            );
            let mut fault = false;
            if let Some(r) = &rep.recording {
                // The operating point over the run's last third, beside the catalogue's.
                if let Ok(rec) = crate::reading::Recording::read_lenient(&r.path) {
                    let (rows, _) = crate::inspect::state_rows(&rec);
                    let window = (rep.start.0 + simulated * 2.0 / 3.0, rep.last.time);
                    let p = crate::inspect::performance(&rows, Some(window));
                    if p.samples >= 2 {
                        print!("{}", crate::inspect::operating_point_table(&p, catalogue.as_ref()));
                    }
                }
                println!("recording: {} ({} messages, {} bytes{})", r.path.display(), r.messages, r.bytes, if r.has_summary { "" } else { ", no summary" });
                if let Some(f) = &r.fault {
                    fault = true;
                    eprintln!(
                        "recording stopped on a write fault: {f}; the file is valid and holds the {} messages before it ({} later messages were not recorded)",
                        r.messages, r.dropped_after_fault
                    );
                }
            }
            Ok(exit_code(&rep.stop, fault))
        }
        Command::Inspect { file, window, csv, plot } => {
            let rec = crate::reading::Recording::read_lenient(&file)?;
            let window = window.map(|w| (w[0], w[1]));
            print!("{}", crate::inspect::report(&rec, window));
            let (rows, _) = crate::inspect::state_rows(&rec);
            if let Some(c) = csv {
                crate::inspect::write_csv(&rows, window, &c)?;
                println!("csv: {}", c.display());
            }
            if let Some(p) = plot {
                let legend = crate::inspect::plot(&rows, window, &p)?;
                println!("plot: {}\n{legend}", p.display());
            }
            Ok(if rec.damage.is_some() { 4 } else { 0 })
        }
        Command::Replay { file, rate, ros2, zenoh, zenoh_listen, zenoh_connect, wait_subscriber } => {
            let rec = crate::reading::Recording::read(&file)?;
            let r2 = Ros2Config { enabled: true, ..Default::default() };
            let zc = ZenohConfig {
                enabled: true,
                listen: if zenoh_connect.is_some() { zenoh_listen.into_iter().collect() } else { vec![zenoh_listen.unwrap_or_else(|| "tcp/127.0.0.1:7448".into())] },
                connect: zenoh_connect.into_iter().collect(),
                ..Default::default()
            };
            let wait = wait_subscriber.filter(|w| *w > 0.0 && w.is_finite()).map(std::time::Duration::from_secs_f64);
            let rep = crate::replay::replay(&rec, rate, ros2.then_some(&r2), zenoh.then_some(&zc), wait).await?;
            println!("replayed {} messages ({} skipped) in {:.2} s", rep.published, rep.skipped, rep.wall_s);
            Ok(0)
        }
        Command::Simulate(a) => crate::tools::simulate::run(a),
        Command::Study(a) => crate::tools::study::run(a),
        Command::Bench(a) => crate::tools::bench::run(a),
        Command::SceneInfo(a) => crate::tools::scene_info::run(a),
        Command::Plot(a) => crate::tools::plot::run(a),
        Command::Recover { file, output } => {
            let out = output.unwrap_or_else(|| file.with_extension("recovered.mcap"));
            let (n, damage) = crate::reading::recover(&file, &out)?;
            println!(
                "recovered {n} messages into {} ({})",
                out.display(),
                damage.map_or("the input was intact".to_string(), |d| format!("input ended with: {d}"))
            );
            Ok(0)
        }
    }
}
