//! `pumpsph bench`: run a scene for a fixed number of steps and report its cost.
//!
//! Default scene: `launch_configs/benchmark/dambreak_dualsphysics.toml` (DualSPHysics's
//! CaseDambreak). Threads: rayon's default (all cores) or `RAYON_NUM_THREADS`. It prints
//! particle counts, wall time, seconds per step, particle-steps per second (all particles, as
//! DualSPHysics counts them), simulated seconds per wall hour, mean neighbours, time per phase,
//! bytes per particle and a hash of the final state (an optimisation that claims to keep the
//! physics must keep the hash); the last line is one JSON object for scripts.

use std::path::PathBuf;
use std::time::Instant;

use clap::Args;
use pumpsph_scene::build;

use crate::error::Result;

/// The benchmark scene when none is given, relative to the working directory.
pub const DEFAULT_SCENE: &str = "launch_configs/benchmark/dambreak_dualsphysics.toml";

/// `pumpsph bench` arguments.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Scene file (default launch_configs/benchmark/dambreak_dualsphysics.toml).
    pub scene: Option<PathBuf>,
    /// Timed steps.
    #[arg(long, default_value_t = 200)]
    pub steps: usize,
    /// Untimed steps before them.
    #[arg(long, default_value_t = 10)]
    pub warmup: usize,
}

/// Run the benchmark; prints the report and its JSON line.
///
/// # Errors
/// The scene cannot be loaded or built, or the solver fails.
pub fn run(a: BenchArgs) -> Result<i32> {
    let scene_path = a.scene.unwrap_or_else(|| PathBuf::from(DEFAULT_SCENE));
    let (steps, warmup) = (a.steps.max(1), a.warmup);
    let scene = super::load_scene(&scene_path, None)?;
    let t_build = Instant::now();
    let mut sim = build(&scene)?;
    let build_s = t_build.elapsed().as_secs_f64();
    let (nf, nb) = (sim.fluid_count(), sim.boundary_count());
    let threads = rayon::current_num_threads();
    println!("scene      {} ({})", scene.scene.name, scene_path.display());
    println!("particles  {} ({} fluid, {} boundary), built in {:.2} s", nf + nb, nf, nb, build_s);
    println!("threads    {threads}");
    for _ in 0..warmup {
        sim.step()?;
    }
    let r0 = sim.solver_report();
    let p0 = sim.phase_times();
    let t_sim0 = sim.time();
    let t0 = Instant::now();
    for _ in 0..steps {
        sim.step()?;
    }
    let wall = t0.elapsed().as_secs_f64();
    let p1 = sim.phase_times();
    let r1 = sim.solver_report();
    let n = (sim.fluid_count() + sim.boundary_count()) as f64;
    let sps = wall / steps as f64;
    let pss = n * steps as f64 / wall;
    let sim_dt = sim.time() - t_sim0;
    let per_hour = sim_dt / wall * 3600.0;
    let (ns, is, gs) = (p1.neighbours - p0.neighbours, p1.interactions - p0.interactions, p1.integration - p0.integration);
    println!("steps      {steps} (after {warmup} warm-up), simulated {sim_dt:.5} s, mean dt {:.3e} s", sim_dt / steps as f64);
    println!("wall       {wall:.3} s, {sps:.4} s/step, {pss:.0} particle-steps/s");
    println!("throughput {per_hour:.2} simulated s per wall hour");
    println!("neighbours {:.1} per fluid particle", sim.mean_neighbours());
    let bl = p1.boundary_loop - p0.boundary_loop;
    println!("phases     neighbour search {:.3} s ({:.0} %), interactions {:.3} s ({:.0} %, of which boundary loop {:.3} s), integration {:.3} s ({:.0} %)", ns, 100.0 * ns / wall, is, 100.0 * is / wall, bl, gs, 100.0 * gs / wall);
    println!("memory     {} bytes/particle of state", sim.bytes_per_particle());
    // Same scene, steps and thread count give the same hash: an optimisation that claims
    // to keep the physics must keep it.
    println!("state hash {:016x}", sim.state_hash());
    // The incompressible scheme's solver iterations per timed step.
    let iters = match (r0, r1) {
        (Some(a), Some(b)) => {
            let (d, v) = (
                (b.total_density_iterations - a.total_density_iterations) as f64 / steps as f64,
                (b.total_divergence_iterations - a.total_divergence_iterations) as f64 / steps as f64,
            );
            println!("solver     DFSPH: {d:.2} constant-density + {v:.2} divergence iterations per step, {} solves at the cap", b.unconverged - a.unconverged);
            format!("{{\"density\":{d:.3},\"divergence\":{v:.3}}}")
        }
        _ => "null".to_string(),
    };
    let scheme = if r1.is_some() { "dfsph" } else { "wcsph" };
    println!(
        "{{\"scene\":\"{}\",\"scheme\":\"{scheme}\",\"mean_iterations\":{iters},\"particles\":{},\"fluid\":{nf},\"boundary\":{nb},\"threads\":{threads},\"steps\":{steps},\"wall_s\":{wall:.4},\"seconds_per_step\":{sps:.5},\"particle_steps_per_second\":{pss:.0},\"sim_seconds_per_wall_hour\":{per_hour:.3},\"mean_neighbours\":{:.2},\"neighbour_search_s\":{ns:.4},\"interactions_s\":{is:.4},\"integration_s\":{gs:.4},\"bytes_per_particle\":{},\"state_hash\":\"{:016x}\"}}",
        scene.scene.name,
        nf + nb,
        sim.mean_neighbours(),
        sim.bytes_per_particle(),
        sim.state_hash()
    );
    Ok(0)
}
