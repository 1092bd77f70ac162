//! `pumpsph inspect`: topics, counts, time span and pump performance of a recording, with
//! optional CSV and plot output.

use std::fmt::Write as _;
use std::path::Path;

use pumpsph_msgs::pumpsph_msgs::PumpState;

use crate::error::{NodeError, Result};
use crate::reading::Recording;

/// Mean and standard deviation of the finite values of a signal.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Stat {
    /// Mean.
    pub mean: f64,
    /// Population standard deviation.
    pub std: f64,
    /// Finite samples used.
    pub n: usize,
}

impl Stat {
    /// Of the finite values in `v`.
    pub fn of(v: impl IntoIterator<Item = f64>) -> Stat {
        let xs: Vec<f64> = v.into_iter().filter(|x| x.is_finite()).collect();
        let n = xs.len();
        if n == 0 {
            return Stat { mean: f64::NAN, std: f64::NAN, n };
        }
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        Stat { mean, std: var.sqrt(), n }
    }
}

/// One row of the state time series.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// s.
    pub t: f64,
    /// The decoded state.
    pub state: PumpState,
}

/// Performance over a window.
#[derive(Clone, Debug, Default)]
pub struct PerformanceReport {
    /// Window `[t0, t1]` (s).
    pub window: (f64, f64),
    /// States in the window.
    pub samples: usize,
    /// rpm.
    pub speed: Stat,
    /// m.
    pub head: Stat,
    /// m^3/s.
    pub flow: Stat,
    /// N m.
    pub torque: Stat,
    /// W.
    pub hydraulic_power: Stat,
    /// W.
    pub shaft_power: Stat,
    /// -.
    pub efficiency: Stat,
    /// Pa.
    pub suction_pressure: Stat,
    /// Pa.
    pub discharge_pressure: Stat,
}

/// The state topic of a recording (the first channel with the PumpState schema).
pub fn state_topic(rec: &Recording) -> Option<String> {
    rec.channels.values().find(|c| c.schema_name == "pumpsph_msgs/msg/PumpState").map(|c| c.topic.clone())
}

/// The decoded state series (undecodable messages are skipped and counted).
pub fn state_rows(rec: &Recording) -> (Vec<Row>, usize) {
    let Some(topic) = state_topic(rec) else { return (Vec::new(), 0) };
    let mut bad = 0;
    let rows = rec
        .on(&topic)
        .filter_map(|m| match pumpsph_msgs::decode::<PumpState>(&m.data) {
            Ok(s) => Some(Row { t: s.header.stamp.as_secs_f64(), state: s }),
            Err(_) => {
                bad += 1;
                None
            }
        })
        .collect();
    (rows, bad)
}

/// Performance over `[t0, t1]` (defaults: the whole recording).
pub fn performance(rows: &[Row], window: Option<(f64, f64)>) -> PerformanceReport {
    let (t0, t1) = window.unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
    let w: Vec<&PumpState> = rows.iter().filter(|r| r.t >= t0 && r.t <= t1).map(|r| &r.state).collect();
    let stat = |f: fn(&PumpState) -> f64| Stat::of(w.iter().map(|s| f(s)));
    let span = (
        rows.iter().map(|r| r.t).filter(|t| *t >= t0).fold(f64::INFINITY, f64::min),
        rows.iter().map(|r| r.t).filter(|t| *t <= t1).fold(f64::NEG_INFINITY, f64::max),
    );
    PerformanceReport {
        window: span,
        samples: w.len(),
        speed: stat(|s| s.shaft_speed_rpm),
        head: stat(|s| s.head),
        flow: stat(|s| s.flow_rate),
        torque: stat(|s| s.shaft_torque),
        hydraulic_power: stat(|s| s.hydraulic_power),
        shaft_power: stat(|s| s.shaft_power),
        efficiency: stat(|s| s.efficiency),
        suction_pressure: stat(|s| s.suction_pressure),
        discharge_pressure: stat(|s| s.discharge_pressure),
    }
}

/// The operating point of `p` (means and standard deviations over its window) as a table, each
/// quantity beside the catalogue's and its error when a catalogue point is given.
pub fn operating_point_table(p: &PerformanceReport, catalogue: Option<&crate::config::CataloguePoint>) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "operating point over {:.3}-{:.3} s of simulated time ({} samples, mean +- sd):", p.window.0, p.window.1, p.samples);
    let _ = writeln!(s, "  {:<18} {:>22} {:>11} {:>12}", "", "simulated", "catalogue", "error");
    let rows: [(&str, Stat, f64, Option<f64>, bool); 5] = [
        ("speed (rpm)", p.speed, 1.0, None, false),
        ("flow (m^3/h)", p.flow, 3600.0, catalogue.map(|c| c.flow_m3h), false),
        ("head (m)", p.head, 1.0, catalogue.map(|c| c.head_m), false),
        ("shaft power (kW)", p.shaft_power, 1e-3, catalogue.map(|c| c.shaft_power_kw), false),
        ("efficiency (%)", p.efficiency, 100.0, catalogue.map(|c| 100.0 * c.efficiency), true),
    ];
    for (name, st, scale, cat, points) in rows {
        let sim = format!("{:.4} +- {:.3}", st.mean * scale, st.std * scale);
        let (cat_s, err_s) = match cat {
            Some(c) if points => (format!("{c:.2}"), format!("{:+.1} points", st.mean * scale - c)),
            Some(c) => (format!("{c:.3}"), format!("{:+.1} %", 100.0 * (st.mean * scale / c - 1.0))),
            None => (String::new(), String::new()),
        };
        let _ = writeln!(s, "  {name:<18} {sim:>22} {cat_s:>11} {err_s:>12}");
    }
    s
}

/// The text report of `pumpsph inspect`.
pub fn report(rec: &Recording, window: Option<(f64, f64)>) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "file: {}", rec.path.display());
    let _ = writeln!(
        s,
        "profile: {:?}, summary: {}, {}",
        rec.profile,
        if rec.has_summary { "yes" } else { "no (closed after a fault, or recovered)" },
        match &rec.damage {
            Some(d) => format!("DAMAGED: {d}"),
            None => "intact".into(),
        }
    );
    if let Some(md) = rec.metadata.get("pumpsph") {
        for k in ["scene_name", "scene_file", "solver_version", "node_version", "mode"] {
            if let Some(v) = md.get(k) {
                let _ = writeln!(s, "{k}: {v}");
            }
        }
    }
    // The plant card (metadata record; else the latched topic's message), and the run summary.
    let card_json = rec
        .metadata
        .get(crate::plant_card::PLANT_INFO_RECORD)
        .and_then(|m| m.get("json").cloned())
        .or_else(|| {
            let ch = rec.channels.values().find(|c| c.topic.ends_with("/plant_info") && c.schema_name == "std_msgs/msg/String")?;
            let m = rec.on(&ch.topic).next()?;
            pumpsph_msgs::decode::<pumpsph_msgs::std_msgs::String>(&m.data).ok().map(|m| m.data)
        });
    match card_json.as_deref().map(serde_json::from_str::<serde_json::Value>) {
        Some(Ok(card)) => {
            for l in crate::plant_card::describe(&card) {
                let _ = writeln!(s, "{l}");
            }
        }
        Some(Err(e)) => {
            let _ = writeln!(s, "plant card: unreadable JSON ({e})");
        }
        None => {
            let _ = writeln!(s, "plant card: none in this recording");
        }
    }
    if let Some(m) = rec.metadata.get(crate::plant_card::RUN_SUMMARY_RECORD) {
        let g = |k: &str| m.get(k).map_or("?", String::as_str);
        let _ = writeln!(
            s,
            "run: {} s simulated in {} s of wall time, {} steps, real-time factor {} ({} simulated s per wall hour), {}",
            g("sim_time_s"),
            g("wall_s"),
            g("steps"),
            g("real_time_factor"),
            g("sim_s_per_wall_h"),
            g("stop")
        );
    }
    let t_min = rec.messages.iter().map(|m| m.log_time).min().unwrap_or(0);
    let t_max = rec.messages.iter().map(|m| m.log_time).max().unwrap_or(0);
    let _ = writeln!(s, "messages: {}, time span: {:.4} s .. {:.4} s (simulated)", rec.messages.len(), t_min as f64 * 1e-9, t_max as f64 * 1e-9);
    let _ = writeln!(s, "{:<28} {:<38} {:>8}", "topic", "type", "count");
    for ch in rec.channels.values() {
        let n = rec.on(&ch.topic).count();
        let _ = writeln!(s, "{:<28} {:<38} {:>8}", ch.topic, ch.schema_name, n);
    }
    let (rows, bad) = state_rows(rec);
    if rows.is_empty() {
        let _ = writeln!(s, "no pump state messages: no performance to report");
        return s;
    }
    if bad > 0 {
        let _ = writeln!(s, "warning: {bad} state messages could not be decoded");
    }
    let p = performance(&rows, window);
    let _ = writeln!(s, "performance over t = {:.4} .. {:.4} s ({} samples), mean ± std:", p.window.0, p.window.1, p.samples);
    let line = |s: &mut String, name: &str, st: Stat, unit: &str| {
        let _ = writeln!(s, "  {name:<20} {:>14.6e} ± {:<12.4e} {unit}  (n = {})", st.mean, st.std, st.n);
    };
    line(&mut s, "speed", p.speed, "rpm");
    line(&mut s, "head", p.head, "m");
    line(&mut s, "flow", p.flow, "m^3/s");
    line(&mut s, "torque", p.torque, "N m");
    line(&mut s, "hydraulic power", p.hydraulic_power, "W");
    line(&mut s, "shaft power", p.shaft_power, "W");
    line(&mut s, "efficiency", p.efficiency, "-");
    line(&mut s, "suction pressure", p.suction_pressure, "Pa (gauge)");
    line(&mut s, "discharge pressure", p.discharge_pressure, "Pa (gauge)");
    s
}

/// CSV of the state series within `window`.
pub fn write_csv(rows: &[Row], window: Option<(f64, f64)>, path: &Path) -> Result<()> {
    let (t0, t1) = window.unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
    let io = |e: csv::Error| NodeError::io(path, std::io::Error::from(e));
    let mut out = csv::Writer::from_path(path).map_err(io)?;
    out.write_record([
        "t_s",
        "speed_rpm",
        "commanded_rpm",
        "suction_pressure_pa",
        "discharge_pressure_pa",
        "flow_m3_s",
        "torque_nm",
        "head_m",
        "hydraulic_power_w",
        "shaft_power_w",
        "efficiency",
        "euler_power_w",
        "step",
        "dt_s",
        "particles",
        "health",
    ])
    .map_err(io)?;
    for r in rows.iter().filter(|r| r.t >= t0 && r.t <= t1) {
        let s = &r.state;
        let reals = [
            r.t,
            s.shaft_speed_rpm,
            s.commanded_speed_rpm,
            s.suction_pressure,
            s.discharge_pressure,
            s.flow_rate,
            s.shaft_torque,
            s.head,
            s.hydraulic_power,
            s.shaft_power,
            s.efficiency,
            s.euler_shaft_power,
        ];
        let mut row: Vec<String> = reals.iter().map(f64::to_string).collect();
        row.extend([s.step.to_string(), s.dt.to_string(), s.particle_count.to_string(), s.health.to_string()]);
        out.write_record(&row).map_err(io)?;
    }
    out.flush().map_err(|e| NodeError::io(path, e))
}

/// Plot speed, torque, flow and head (four stacked panels, top to bottom) against time,
/// PNG or SVG by extension. The build has no font support, so the panels carry no text:
/// the report printed by `inspect` gives each panel's range.
pub fn plot(rows: &[Row], window: Option<(f64, f64)>, path: &Path) -> Result<String> {
    use plotters::prelude::*;
    pumpsph_validation::chart_font::register();
    let (t0, t1) = window.unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
    let w: Vec<&Row> = rows.iter().filter(|r| r.t >= t0 && r.t <= t1).collect();
    if w.len() < 2 {
        return Err(NodeError::Plot { path: path.to_path_buf(), reason: "fewer than 2 state samples in the window".into() });
    }
    let signals: [Signal; 4] = [
        ("shaft speed", "rpm", |s| s.shaft_speed_rpm, BLUE),
        ("shaft torque (fluid on impeller)", "N m", |s| s.shaft_torque, RED),
        ("discharge flow", "m^3/s", |s| s.flow_rate, GREEN),
        ("head", "m", |s| s.head, MAGENTA),
    ];
    let x0 = w[0].t;
    let x1 = w[w.len() - 1].t;
    let mut legend = String::new();
    let err = |e: String| NodeError::Plot { path: path.to_path_buf(), reason: e };
    let title = format!("pumpsph plant state, {x0:.3} to {x1:.3} s of simulated time ({} samples)", w.len());
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    match ext.as_str() {
        "png" => draw_panels(BitMapBackend::new(path, (1000, 1100)).into_drawing_area(), &title, &w, &signals, &mut legend).map_err(err)?,
        "svg" => draw_panels(SVGBackend::new(path, (1000, 1100)).into_drawing_area(), &title, &w, &signals, &mut legend).map_err(err)?,
        other => return Err(NodeError::Plot { path: path.to_path_buf(), reason: format!("unknown extension {other:?}: use .png or .svg") }),
    }
    Ok(format!("panels, top to bottom, time {x0:.3} .. {x1:.3} s:\n{legend}"))
}

/// A tick value: plain decimals for everyday magnitudes, scientific notation beyond them.
fn tick_label(y: f64) -> String {
    let a = y.abs();
    if a == 0.0 {
        "0".into()
    } else if (1e-2..1e5).contains(&a) {
        let s = format!("{y:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        format!("{y:.2e}")
    }
}

/// A panel: title, unit, the value from a state, colour.
type Signal = (&'static str, &'static str, fn(&PumpState) -> f64, plotters::style::RGBColor);

fn draw_panels<DB: plotters::prelude::DrawingBackend>(
    root: plotters::prelude::DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    w: &[&Row],
    signals: &[Signal],
    legend: &mut String,
) -> std::result::Result<(), String> {
    use plotters::prelude::*;
    let x0 = w[0].t;
    let x1 = w[w.len() - 1].t;
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let root = root.titled(title, ("sans-serif", 22)).map_err(|e| e.to_string())?;
    let panels = root.split_evenly((signals.len(), 1));
    for (panel, (name, unit, f, color)) in panels.iter().zip(signals.iter()) {
        let ys: Vec<f64> = w.iter().map(|r| f(&r.state)).filter(|y| y.is_finite()).collect();
        let (mut lo, mut hi) = ys.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| (a.min(*y), b.max(*y)));
        if !lo.is_finite() {
            (lo, hi) = (0.0, 1.0);
        }
        if hi - lo < 1e-12 {
            (lo, hi) = (lo - 0.5, hi + 0.5);
        }
        let _ = writeln!(legend, "{name} ({unit}): {lo:.4e} .. {hi:.4e}");
        let mut chart = ChartBuilder::on(panel)
            .caption(format!("{name} ({unit})"), ("sans-serif", 16))
            .margin(8)
            .x_label_area_size(36)
            .y_label_area_size(78)
            .build_cartesian_2d(x0..x1, lo..hi)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc("simulated time (s)")
            .y_desc(*unit)
            .x_labels(10)
            .y_labels(6)
            .y_label_formatter(&|y| tick_label(*y))
            .label_style(("sans-serif", 12))
            .axis_desc_style(("sans-serif", 13))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(|e| e.to_string())?;
        if lo < 0.0 && hi > 0.0 {
            chart.draw_series(LineSeries::new([(x0, 0.0), (x1, 0.0)], BLACK.mix(0.3))).map_err(|e| e.to_string())?;
        }
        chart
            .draw_series(LineSeries::new(w.iter().filter(|r| f(&r.state).is_finite()).map(|r| (r.t, f(&r.state))), color.stroke_width(2)))
            .map_err(|e| e.to_string())?;
    }
    root.present().map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::Stat;

    #[test]
    fn stats_ignore_nan() {
        let s = Stat::of([1.0, 3.0, f64::NAN]);
        assert_eq!((s.mean, s.std, s.n), (2.0, 1.0, 2));
        assert!(Stat::of([f64::NAN]).mean.is_nan());
    }
}
