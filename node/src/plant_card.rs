//! The plant card: what a user needs to judge the plant before trusting its signals. It is
//! published once, when the plant is built, on the latched `<namespace>/plant_info`
//! (`std_msgs/String` holding a JSON document; transient-local on DDS, a queryable on Zenoh)
//! and stored in the recording as the metadata record `pumpsph.plant_info`. At the end of a
//! run the record `pumpsph.run_summary` adds the run's wall time and real-time factor.
//! `pumpsph inspect` prints both.
//!
//! Contents: the scene (name, file, description), the pressure scheme and its numerics
//! (integrator, kernel, viscosity, density diffusion, shifting, time-step rule), the spacing,
//! smoothing length and sound speed, the particle counts, the time step's acoustic bound, how the
//! signals are sampled, the flange and shaft mapping, the catalogue point, and the plant's
//! fidelity: the operating point its committed study measured (`[plant] fidelity` in the node
//! config, checked against the study's table by the integration tests) with its errors
//! against the catalogue. The live real-time factor is in every `<namespace>/state/stats`.

use std::collections::BTreeMap;

use pumpsph_core::params::Constants;
use pumpsph_core::simulation::Setup;
use serde_json::{json, Value};

use crate::config::{CataloguePoint, Fidelity, NodeConfig, RunMode};

/// Name of the card's metadata record.
pub const PLANT_INFO_RECORD: &str = "pumpsph.plant_info";
/// Name of the run summary's metadata record.
pub const RUN_SUMMARY_RECORD: &str = "pumpsph.run_summary";
/// The card's format tag (its first key).
pub const FORMAT: &str = "pumpsph.plant_info/1";

/// What only the built plant knows.
#[derive(Clone, Debug)]
pub struct BuiltFacts {
    /// Dimension (2 or 3).
    pub dim: usize,
    /// The simulation's setup (physics, numerics).
    pub setup: Setup,
    /// Simulated time the run starts at (0, or a warm start's checkpoint time).
    pub start_time: f64,
    /// Shaft speed at the start (rpm).
    pub start_rpm: f64,
    /// Solver steps already taken at the start (a warm start's).
    pub start_step: u64,
    /// Fluid particles.
    pub fluid: usize,
    /// Boundary particles (walls, bodies, open-boundary buffers).
    pub boundary: usize,
    /// The time step in force when the plant was built (s; 0 before the first step).
    pub dt: f64,
}

/// The acoustic bound of the time step, `CFL h / c0` (the variable step at rest; the flow and
/// the forces only shorten it), or the fixed step.
pub fn acoustic_time_step(setup: &Setup, c: &Constants) -> f64 {
    match setup.numerics.time_step {
        pumpsph_core::params::TimeStep::Variable { cfl } => cfl * f64::from(c.h) / f64::from(c.c0),
        pumpsph_core::params::TimeStep::Fixed { dt } => dt,
    }
}

/// Errors of a measured operating point against the catalogue: relative for flow, head and
/// shaft power, in points (percent) for efficiency.
pub fn errors(measured: &Fidelity, catalogue: &CataloguePoint) -> Value {
    json!({
        "flow": (measured.flow_m3h - catalogue.flow_m3h) / catalogue.flow_m3h,
        "head": (measured.head_m - catalogue.head_m) / catalogue.head_m,
        "shaft_power": (measured.shaft_power_kw - catalogue.shaft_power_kw) / catalogue.shaft_power_kw,
        "efficiency_points": 100.0 * (measured.efficiency - catalogue.efficiency),
    })
}

/// The card of a plant built from `config` and `scene`.
pub fn card(config: &NodeConfig, scene: &pumpsph_scene::Scene, facts: &BuiltFacts) -> Value {
    let c = Constants::new(facts.dim, &facts.setup.physics, &facts.setup.numerics);
    let n = &facts.setup.numerics;
    let ph = &facts.setup.physics;
    let plant = &config.plant;
    let fidelity = match (&plant.fidelity, &plant.catalogue) {
        (Some(f), Some(cat)) => json!({
            "study": f.study,
            "run": f.run,
            "outcome": f.outcome,
            "window_s": f.window_s,
            "measured": { "flow_m3h": f.flow_m3h, "head_m": f.head_m, "shaft_power_kw": f.shaft_power_kw, "efficiency": f.efficiency },
            "error_vs_catalogue": errors(f, cat),
        }),
        (Some(f), None) => json!({
            "study": f.study,
            "run": f.run,
            "outcome": f.outcome,
            "window_s": f.window_s,
            "measured": { "flow_m3h": f.flow_m3h, "head_m": f.head_m, "shaft_power_kw": f.shaft_power_kw, "efficiency": f.efficiency },
        }),
        (None, _) => json!({ "study": Value::Null, "note": "no committed study of this plant's operating point" }),
    };
    let control_period = if config.run.mode == RunMode::Lockstep { json!(config.run.control_period) } else { Value::Null };
    json!({
        "format": FORMAT,
        "pumpsph_version": env!("CARGO_PKG_VERSION"),
        "node_config": config.file.display().to_string(),
        "scene": {
            "name": scene.scene.name,
            "file": config.scene_path().display().to_string(),
            "description": scene.scene.description,
            "dimensions": facts.dim,
            "amended_by_node_config": config.scene_set.keys().cloned().collect::<Vec<_>>(),
        },
        "scheme": {
            "pressure": "wcsph",
            "equation_of_state": format!("Tait, gamma {}", ph.gamma),
            "integrator": n.integrator,
            "kernel": n.kernel,
            "viscosity": ph.viscosity,
            "density_diffusion": ph.density_diffusion,
            "shifting": ph.shifting,
            "time_step": n.time_step,
        },
        "spacing_m": n.dp,
        "smoothing_length_m": f64::from(c.h),
        "sound_speed_m_s": f64::from(c.c0),
        "particles": { "fluid": facts.fluid, "boundary": facts.boundary },
        "start": {
            "time_s": facts.start_time,
            "shaft_rpm": facts.start_rpm,
            "initial_state": config.initial_state_path().map(|p| p.display().to_string()),
        },
        "acoustic_time_step_s": acoustic_time_step(&facts.setup, &c),
        "time_step_topic": format!("{}/state (dt, live)", config.topics.namespace.trim_end_matches('/')),
        "signals": {
            "sampling": plant.sampling,
            "publish_period_s": config.run.publish_period,
            "control_period_s": control_period,
            "mode": config.run.mode,
            "statistics_topic": format!("{}/state/stats", config.topics.namespace.trim_end_matches('/')),
        },
        "command": {
            "min_rpm": config.command.min_rpm,
            "max_rpm": config.command.max_rpm,
            "slew_rpm_per_s": config.command.slew_rpm_per_s,
            "topic": crate::topics::command_topic(&config.topics.namespace),
        },
        "mapping": {
            "shaft": plant.shaft,
            "suction": plant.suction,
            "discharge": plant.discharge,
            "depth_2d_m": if facts.dim == 2 { json!(config.depth(2)) } else { Value::Null },
        },
        "catalogue": plant.catalogue.map(|k| json!({
            "flow_m3h": k.flow_m3h, "head_m": k.head_m, "shaft_power_kw": k.shaft_power_kw, "efficiency": k.efficiency,
        })),
        "fidelity": fidelity,
    })
}

/// The card as a metadata record: the whole document under `json`, and its headline values
/// flattened (`scene`, `spacing_m`, `particles_fluid`, ...) for tools that list metadata.
pub fn metadata_entries(card: &Value) -> BTreeMap<String, String> {
    let mut m = BTreeMap::new();
    m.insert("json".to_string(), card.to_string());
    let s = |v: &Value| match v {
        Value::String(s) => s.clone(),
        Value::Null => String::new(),
        other => other.to_string(),
    };
    m.insert("format".into(), s(&card["format"]));
    m.insert("scene".into(), s(&card["scene"]["name"]));
    m.insert("scheme".into(), s(&card["scheme"]["pressure"]));
    m.insert("spacing_m".into(), s(&card["spacing_m"]));
    m.insert("particles_fluid".into(), s(&card["particles"]["fluid"]));
    m.insert("particles_boundary".into(), s(&card["particles"]["boundary"]));
    m.insert("acoustic_time_step_s".into(), s(&card["acoustic_time_step_s"]));
    if let Some(e) = card["fidelity"].get("error_vs_catalogue") {
        for k in ["flow", "head", "shaft_power", "efficiency_points"] {
            m.insert(format!("error_{k}"), s(&e[k]));
        }
    }
    m
}

/// The card in a few readable lines (for `inspect` and the run's start).
pub fn describe(card: &Value) -> Vec<String> {
    let mut out = Vec::new();
    let num = |v: &Value| v.as_f64().unwrap_or(f64::NAN);
    out.push(format!(
        "plant card: scene {} ({}D, {}), scheme {}, dp {} m, h {:.4} m, c0 {:.1} m/s",
        card["scene"]["name"].as_str().unwrap_or("?"),
        card["scene"]["dimensions"],
        card["scene"]["file"].as_str().unwrap_or("?"),
        card["scheme"]["pressure"].as_str().unwrap_or("?"),
        num(&card["spacing_m"]),
        num(&card["smoothing_length_m"]),
        num(&card["sound_speed_m_s"]),
    ));
    out.push(format!(
        "  particles: {} fluid + {} boundary; time step at most {:.3e} s (CFL h / c0); sampling {} every {} s",
        card["particles"]["fluid"],
        card["particles"]["boundary"],
        num(&card["acoustic_time_step_s"]),
        card["signals"]["sampling"].as_str().unwrap_or("?"),
        num(&card["signals"]["publish_period_s"]),
    ));
    let f = &card["fidelity"];
    match f["study"].as_str() {
        Some(study) => {
            let m = &f["measured"];
            let mut line = format!(
                "  fidelity ({study}, {}, {}): {:.1} m3/h, {:.2} m, {:.2} kW, {:.1} %",
                f["run"].as_str().unwrap_or(""),
                f["outcome"].as_str().unwrap_or(""),
                num(&m["flow_m3h"]),
                num(&m["head_m"]),
                num(&m["shaft_power_kw"]),
                100.0 * num(&m["efficiency"]),
            );
            if let Some(e) = f.get("error_vs_catalogue") {
                line.push_str(&format!(
                    "; against the catalogue {:+.1} %, {:+.1} %, {:+.1} %, {:+.1} points",
                    100.0 * num(&e["flow"]),
                    100.0 * num(&e["head"]),
                    100.0 * num(&e["shaft_power"]),
                    num(&e["efficiency_points"]),
                ));
            }
            out.push(line);
        }
        None => out.push(format!("  fidelity: {}", f["note"].as_str().unwrap_or("not stated"))),
    }
    out
}

/// The run summary record: wall time, the simulated time and steps this run took (from its
/// start, a warm start's time included in neither) and the run's real-time factor.
pub fn run_summary(wall_s: f64, sim_time: f64, steps: u64, stop: &str) -> BTreeMap<String, String> {
    let mut m = BTreeMap::new();
    m.insert("wall_s".into(), format!("{wall_s:.3}"));
    m.insert("sim_time_s".into(), format!("{sim_time:.6}"));
    m.insert("steps".into(), steps.to_string());
    m.insert("real_time_factor".into(), format!("{:.6e}", if wall_s > 0.0 { sim_time / wall_s } else { f64::NAN }));
    m.insert("sim_s_per_wall_h".into(), format!("{:.4}", if wall_s > 0.0 { 3600.0 * sim_time / wall_s } else { f64::NAN }));
    m.insert("stop".into(), stop.to_string());
    m
}
