//! Batch runs of a scene: scripted body motion, CSV time series of every probe, section and
//! body, VTK snapshots, periodic checkpoints and restart, progress with an ETA.
//!
//! This is a caller layer (it writes files); the node uses the solver directly instead.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use pumpsph_core::error::{Result, SolverError};
use crate::csv::CsvSeries;
use crate::{build, Scene};
use pumpsph_core::DynSimulation;

/// Where a batch run writes.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// Output directory (created).
    pub out_dir: PathBuf,
    /// Restart from this checkpoint instead of the scene's initial state.
    pub restart: Option<PathBuf>,
    /// Override the scene's end time (s).
    pub end_time: Option<f64>,
}

/// Progress reported after each series sample.
#[derive(Clone, Copy, Debug)]
pub struct Progress {
    /// Simulated time (s).
    pub time: f64,
    /// End time (s).
    pub end_time: f64,
    /// Steps taken.
    pub steps: u64,
    /// Wall seconds so far in this invocation.
    pub wall_s: f64,
    /// Estimated wall seconds left.
    pub eta_s: f64,
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> SolverError + '_ {
    move |e| SolverError::io(path, e)
}

/// The column names of the series CSV for a scene.
pub fn series_columns(scene: &Scene) -> Vec<String> {
    let mut c = vec!["time_s".to_string(), "dt_s".into(), "step".into()];
    for p in &scene.probes {
        for q in ["pressure_Pa", "vx_m_s", "vy_m_s", "vz_m_s"] {
            c.push(format!("probe_{}_{q}", p.name));
        }
    }
    for s in &scene.sections {
        for q in ["flow_rate_m3_s", "pressure_Pa", "mean_velocity_m_s", "wetted_fraction"] {
            c.push(format!("section_{}_{q}", s.name));
        }
    }
    for b in &scene.bodies {
        for q in ["fx_N", "fy_N", "fz_N", "tx_Nm", "ty_Nm", "tz_Nm", "axial_torque_Nm", "rpm"] {
            c.push(format!("body_{}_{q}", b.name));
        }
    }
    for z in &scene.open_boundaries {
        for q in ["speed_m_s", "pressure_Pa", "front_pressure_Pa", "flux_m3_s", "transferred"] {
            c.push(format!("zone_{}_{q}", z.name));
        }
    }
    if !scene.open_boundaries.is_empty() {
        c.push("fluid_particles".into());
    }
    c
}

/// One row of the series CSV.
pub fn series_row(scene: &Scene, sim: &dyn DynSimulation) -> Vec<f64> {
    let mut r = vec![sim.time(), sim.dt(), sim.step_count() as f64];
    for p in &scene.probes {
        let v = sim.probe_in(p.point, p.mode);
        r.extend([v.pressure, v.velocity[0], v.velocity[1], v.velocity[2]]);
    }
    for s in &scene.sections {
        let v = sim.section(s);
        r.extend([v.flow_rate, v.pressure, v.mean_velocity, v.wetted_fraction]);
    }
    // The scene's bodies come first; open-boundary buffer bodies follow and are reported below.
    for b in sim.bodies().iter().take(scene.bodies.len()) {
        r.extend([b.force[0], b.force[1], b.force[2], b.torque[0], b.torque[1], b.torque[2], b.axial_torque(), b.rpm()]);
    }
    for (_, _, z) in sim.open_boundary_states() {
        r.extend([z.speed, z.pressure, z.front_pressure, z.flux, z.transferred as f64]);
    }
    if !scene.open_boundaries.is_empty() {
        r.push(sim.fluid_count() as f64);
    }
    r
}

fn write_atomic(path: &Path, f: impl FnOnce(&mut dyn Write) -> std::io::Result<()>) -> Result<()> {
    let tmp = path.with_extension("tmp");
    {
        let file = std::fs::File::create(&tmp).map_err(io_err(&tmp))?;
        let mut w = std::io::BufWriter::new(file);
        f(&mut w).map_err(io_err(&tmp))?;
        w.flush().map_err(io_err(&tmp))?;
    }
    std::fs::rename(&tmp, path).map_err(io_err(path))
}

/// Run a scene to its end time, writing `series.csv`, `snapshot_NNNNN.vtk` and
/// `checkpoint.bin` (the latest, replaced atomically) into `opts.out_dir`. On a solver failure
/// the series so far, a last snapshot and the error are written before the error is returned.
pub fn run_scene(scene: &Scene, opts: &RunOptions, mut progress: impl FnMut(&Progress)) -> Result<Box<dyn DynSimulation>> {
    std::fs::create_dir_all(&opts.out_dir).map_err(io_err(&opts.out_dir))?;
    let mut sim = build(scene)?;
    if let Some(ck) = &opts.restart {
        let bytes = std::fs::read(ck).map_err(io_err(ck))?;
        sim.read_checkpoint(&bytes, ck)?;
    }
    let end = opts.end_time.unwrap_or(scene.run.end_time);
    let series_path = opts.out_dir.join("series.csv");
    let appending = opts.restart.is_some() && series_path.exists();
    let file = std::fs::OpenOptions::new()
        .create(true)
        .append(appending)
        .write(true)
        .truncate(!appending)
        .open(&series_path)
        .map_err(io_err(&series_path))?;
    let columns = series_columns(scene);
    let mut csv = if appending {
        CsvSeries::headerless(std::io::BufWriter::new(file), columns.len())
    } else {
        CsvSeries::new(std::io::BufWriter::new(file), &columns).map_err(io_err(&series_path))?
    };
    let o = &scene.output;
    let next_after = |t: f64, every: f64| if every > 0.0 { ((t / every).floor() + 1.0) * every } else { f64::INFINITY };
    let mut next_series = if appending { next_after(sim.time(), o.series_every) } else { sim.time() };
    let mut next_snap = if o.snapshot_every > 0.0 { if appending { next_after(sim.time(), o.snapshot_every) } else { sim.time() } } else { f64::INFINITY };
    let mut next_ckpt = next_after(sim.time(), o.checkpoint_every);
    let mut snap_index = (sim.time() / o.snapshot_every.max(1e-300)).round() as u64;
    let t0 = Instant::now();
    let t_start = sim.time();
    loop {
        let t = sim.time();
        if t >= next_series {
            csv.row(&series_row(scene, sim.as_ref())).map_err(io_err(&series_path))?;
            next_series = next_after(t, o.series_every);
            let wall = t0.elapsed().as_secs_f64();
            let done = (t - t_start).max(1e-12);
            progress(&Progress { time: t, end_time: end, steps: sim.step_count(), wall_s: wall, eta_s: wall / done * (end - t).max(0.0) });
        }
        if t >= next_snap {
            let p = opts.out_dir.join(format!("snapshot_{snap_index:05}.vtk"));
            write_atomic(&p, |w| sim.write_vtk(w))?;
            snap_index += 1;
            next_snap = next_after(t, o.snapshot_every);
        }
        if t >= next_ckpt {
            let p = opts.out_dir.join("checkpoint.bin");
            csv.flush().map_err(io_err(&series_path))?;
            write_atomic(&p, |w| sim.write_checkpoint(w))?;
            next_ckpt = next_after(t, o.checkpoint_every);
        }
        if t >= end {
            break;
        }
        scene.apply_profiles_dyn(sim.as_mut(), t)?;
        if let Err(e) = sim.step() {
            // Keep what the run produced: the series so far and the state at the failure.
            let _ = csv.flush();
            let p = opts.out_dir.join("failure.vtk");
            let _ = write_atomic(&p, |w| sim.write_vtk(w));
            let _ = std::fs::write(opts.out_dir.join("failure.txt"), format!("{e}\n"));
            return Err(e);
        }
    }
    csv.flush().map_err(io_err(&series_path))?;
    Ok(sim)
}
