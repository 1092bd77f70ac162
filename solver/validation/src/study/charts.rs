//! SVG charts of a study (plotters, SVG backend, the embedded chart font: no system fonts or
//! libraries needed).

use std::path::Path;

use plotters::prelude::*;

use super::execute::RunRecord;
use super::spec::StudySpec;
use pumpsph_core::error::{Result, SolverError};

fn err(path: &Path, e: impl std::fmt::Display) -> SolverError {
    SolverError::io(path, std::io::Error::other(e.to_string()))
}

fn color_of(class: &str) -> RGBColor {
    match class {
        "completed" => RGBColor(30, 130, 60),
        "degraded" => RGBColor(230, 150, 20),
        "stopped" => RGBColor(110, 110, 130),
        _ => RGBColor(200, 30, 30),
    }
}

/// Indices of the Pareto-optimal runs (no other run is both cheaper and more accurate).
pub(crate) fn pareto(points: &[(f64, f64)]) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..points.len()).collect();
    idx.sort_by(|&a, &b| points[a].0.total_cmp(&points[b].0));
    let mut best = f64::INFINITY;
    let mut out = Vec::new();
    for i in idx {
        if points[i].1 < best {
            best = points[i].1;
            out.push(i);
        }
    }
    out
}

fn log_range(v: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = v.filter(|x| x.is_finite() && *x > 0.0).fold((f64::INFINITY, 0.0f64), |(a, b), x| (a.min(x), b.max(x)));
    if lo.is_finite() && hi > 0.0 {
        Some((lo / 1.5, hi * 1.5))
    } else {
        None
    }
}

/// A log-log scatter of `(x, error, record index)` with run labels coloured by outcome, and
/// the Pareto front when asked.
#[allow(clippy::too_many_arguments)]
fn scatter(
    path: &Path,
    title: &str,
    x_desc: &str,
    y_desc: &str,
    pts: &[(f64, f64, usize)],
    records: &[RunRecord],
    with_front: bool,
) -> Result<()> {
    crate::chart_font::register();
    let (x0, x1) = log_range(pts.iter().map(|p| p.0)).unwrap_or((0.1, 10.0));
    let (y0, y1) = log_range(pts.iter().map(|p| p.1)).unwrap_or((1e-3, 1.0));
    let root = SVGBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(path, e))?;
    let mut ch = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
        .map_err(|e| err(path, e))?;
    ch.configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .x_labels(8)
        .y_labels(8)
        .x_label_formatter(&|x| format!("{x:.2e}"))
        .y_label_formatter(&|y| format!("{y:.2e}"))
        .draw()
        .map_err(|e| err(path, e))?;
    if with_front {
        let front = pareto(&pts.iter().map(|p| (p.0, p.1)).collect::<Vec<_>>());
        ch.draw_series(LineSeries::new(front.iter().map(|&i| (pts[i].0, pts[i].1)), BLUE.stroke_width(2)))
            .map_err(|e| err(path, e))?
            .label("Pareto front")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE));
    }
    for (x, e, i) in pts {
        let r = &records[*i];
        ch.draw_series(std::iter::once(Circle::new((*x, *e), 5, color_of(r.outcome.class()).filled())))
            .map_err(|e| err(path, e))?;
        ch.draw_series(std::iter::once(Text::new(r.labels.join(" / "), (*x, *e), ("sans-serif", 11))))
            .map_err(|e| err(path, e))?;
    }
    if with_front {
        ch.configure_series_labels().border_style(BLACK).draw().map_err(|e| err(path, e))?;
    }
    root.present().map_err(|e| err(path, e))
}

/// Every run's time series, one panel per column of the case, one line per run; a reference
/// column (`cases::SERIES_OVERLAYS`: an analytic solution or an experiment) is drawn in black
/// over the column it belongs to, once, from the first run that has it.
fn series_chart(path: &Path, name: &str, records: &[RunRecord]) -> Result<()> {
    crate::chart_font::register();
    let cols = super::execute::series_columns(records);
    let runs: Vec<&RunRecord> = records.iter().filter(|r| !r.series.is_empty()).collect();
    if cols.is_empty() || runs.is_empty() {
        return Ok(());
    }
    let index = |c: &str| cols.iter().position(|x| *x == c);
    let overlays = |k: usize| -> Vec<usize> {
        super::cases::SERIES_OVERLAYS.iter().filter(|(_, over)| index(over) == Some(k)).filter_map(|(r, _)| index(r)).collect()
    };
    // Reference columns whose simulated column is present go into that column's panel.
    let drawn_over: Vec<usize> = (0..cols.len()).flat_map(overlays).collect();
    let panels: Vec<usize> = (0..cols.len()).filter(|k| !drawn_over.contains(k)).collect();
    let root = SVGBackend::new(path, (900, 40 + 300 * panels.len() as u32)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(path, e))?;
    let root = root.titled(&format!("{name}: time series per run"), ("sans-serif", 20)).map_err(|e| err(path, e))?;
    let t1 = runs.iter().flat_map(|r| r.series.last().map(|s| s.0)).fold(0.0f64, f64::max).max(1e-9);
    for (&k, panel) in panels.iter().zip(root.split_evenly((panels.len(), 1)).iter()) {
        let refs = overlays(k);
        let drawn: Vec<usize> = std::iter::once(k).chain(refs.iter().copied()).collect();
        let (lo, hi) = runs
            .iter()
            .flat_map(|r| r.series.iter().flat_map(|s| drawn.iter().map(move |&j| s.1[j])))
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
        let (lo, hi) = if lo < hi { (lo - 0.05 * (hi - lo), hi + 0.05 * (hi - lo)) } else { (lo.min(0.0) - 1.0, hi.max(0.0) + 1.0) };
        let mut ch = ChartBuilder::on(panel)
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..t1, lo..hi)
            .map_err(|e| err(path, e))?;
        ch.configure_mesh().x_desc("simulated time (s)").y_desc(cols[k]).draw().map_err(|e| err(path, e))?;
        for (i, r) in runs.iter().enumerate() {
            let c = Palette99::pick(i).to_rgba();
            ch.draw_series(LineSeries::new(r.series.iter().map(|s| (s.0, s.1[k])).filter(|p| p.1.is_finite()), c.stroke_width(2)))
                .map_err(|e| err(path, e))?
                .label(r.labels.join(" / "))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c));
        }
        for &j in &refs {
            let Some(r) = runs.iter().find(|r| r.series.iter().any(|s| s.1[j].is_finite())) else { continue };
            ch.draw_series(LineSeries::new(r.series.iter().map(|s| (s.0, s.1[j])).filter(|p| p.1.is_finite()), BLACK.stroke_width(1)))
                .map_err(|e| err(path, e))?
                .label(cols[j])
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK));
        }
        ch.configure_series_labels().border_style(BLACK).background_style(WHITE.mix(0.8)).draw().map_err(|e| err(path, e))?;
    }
    root.present().map_err(|e| err(path, e))
}

/// `<out>/<stem>_error_vs_cost.svg` (error `metric` against wall time, the Pareto front marked)
/// and `<out>/<stem>_error_vs_dp.svg` (against resolution), over the runs that have both
/// values (positive: the axes are logarithmic).
pub(crate) fn error_charts(out: &Path, stem: &str, title: &str, records: &[RunRecord], metric: &str) -> Result<()> {
    let points = |x: &dyn Fn(&RunRecord) -> Option<f64>| -> Vec<(f64, f64, usize)> {
        records
            .iter()
            .enumerate()
            .filter_map(|(i, r)| Some((x(r)?, r.metric(metric)?, i)))
            .filter(|(x, e, _)| *x > 0.0 && e.is_finite() && *e > 0.0)
            .collect()
    };
    let pts = points(&|r| Some(r.wall_s));
    if !pts.is_empty() {
        let path = out.join(format!("{stem}_error_vs_cost.svg"));
        scatter(&path, &format!("{title}: {metric} against wall time"), "wall time per run (s)", metric, &pts, records, true)?;
    }
    let pts = points(&|r| r.dp);
    if !pts.is_empty() {
        let path = out.join(format!("{stem}_error_vs_dp.svg"));
        scatter(&path, &format!("{title}: {metric} against particle spacing"), "dp (m)", metric, &pts, records, false)?;
    }
    Ok(())
}

/// Error against wall time (Pareto front marked), error against resolution, stability map,
/// and the runs' time series.
pub fn write_all(out: &Path, spec: &StudySpec, records: &[RunRecord], primary: &str) -> Result<()> {
    series_chart(&out.join(format!("{}_series.svg", spec.study.name)), &spec.study.name, records)?;
    if !primary.is_empty() {
        error_charts(out, &spec.study.name, &spec.study.name, records, primary)?;
    }
    // 3. Stability map: first axis against the second (or against run index).
    if !records.is_empty() {
        let path = out.join(format!("{}_stability.svg", spec.study.name));
        let ax0: Vec<String> = spec.axes.first().map(|a| a.values.iter().map(|v| v.label.clone()).collect()).unwrap_or_default();
        let ax1: Vec<String> = spec.axes.get(1).map(|a| a.values.iter().map(|v| v.label.clone()).collect()).unwrap_or_else(|| vec![String::new()]);
        // Columns wide enough for their labels (about 7 px per character at 12 px).
        let col = ax0.iter().map(|l| 7 * l.len() as i32 + 10).max().unwrap_or(150).max(150);
        let h = 120 + 40 * ax1.len() as u32;
        let w = 260 + col as u32 * ax0.len().max(1) as u32;
        let root = SVGBackend::new(&path, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&path, e))?;
        let title = format!("{}: outcome (green completed, orange degraded, red failed, grey stopped by the wall budget)", spec.study.name);
        root.draw(&Text::new(title, (10, 10), ("sans-serif", 16))).map_err(|e| err(&path, e))?;
        for (j, l) in ax1.iter().enumerate() {
            root.draw(&Text::new(l.clone(), (10, 70 + 40 * j as i32), ("sans-serif", 12))).map_err(|e| err(&path, e))?;
        }
        for (i, l) in ax0.iter().enumerate() {
            root.draw(&Text::new(l.clone(), (250 + col * i as i32, 40), ("sans-serif", 12))).map_err(|e| err(&path, e))?;
        }
        for r in records {
            let i = ax0.iter().position(|l| r.labels.first() == Some(l)).unwrap_or(0) as i32;
            let j = ax1.iter().position(|l| r.labels.get(1) == Some(l)).unwrap_or(0) as i32;
            let (x, y) = (250 + col * i, 60 + 40 * j);
            root.draw(&Rectangle::new([(x, y), (x + col - 10, y + 30)], color_of(r.outcome.class()).filled()))
                .map_err(|e| err(&path, e))?;
            let txt = match &r.outcome {
                super::execute::Outcome::Failed { time, .. } => format!("failed t={time:.3}s"),
                super::execute::Outcome::Stopped { time, .. } => format!("stopped t={time:.3}s"),
                o => o.class().to_string(),
            };
            root.draw(&Text::new(txt, (x + 4, y + 8), ("sans-serif", 11).into_font().color(&WHITE))).map_err(|e| err(&path, e))?;
        }
        root.present().map_err(|e| err(&path, e))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::{pareto, series_chart};
    use crate::study::execute::{Outcome, RunRecord};

    #[test]
    fn pareto_front_keeps_only_undominated_runs() {
        let pts = [(1.0, 0.5), (2.0, 0.6), (3.0, 0.2), (0.5, 0.9), (4.0, 0.25)];
        assert_eq!(pareto(&pts), vec![3, 0, 2]);
    }

    /// A reference column is drawn over its column's panel, not in a panel of its own.
    #[test]
    fn series_chart_draws_the_experiment_over_the_simulated_column() {
        let series = (0..50).map(|i| (i as f64 * 0.01, [i as f64, 0.5, if i > 20 { 30.0 } else { f64::NAN }, 0.0, 0.0, 0.0])).collect();
        let rec = RunRecord {
            labels: vec!["run".into()],
            dp: Some(0.01),
            particles: 1,
            steps: 1,
            sim_time: 0.5,
            wall_s: 1.0,
            particle_steps_per_second: 1.0,
            metrics: Vec::new(),
            outcome: Outcome::Completed,
            series,
            series_columns: &["force_x_n", "probe_u_m_s", "experiment_force_x_n"],
        };
        let path = std::env::temp_dir().join(format!("pumpsph-series-chart-{}.svg", std::process::id()));
        series_chart(&path, "t", &[rec]).expect("chart");
        let svg = std::fs::read_to_string(&path).expect("svg");
        let _ = std::fs::remove_file(&path);
        assert_eq!(svg.matches("simulated time (s)").count(), 2, "two panels for three columns");
        assert_eq!(svg.matches("experiment_force_x_n").count(), 1, "the reference is a legend entry, not a panel");
        assert!(svg.contains("force_x_n") && svg.contains("probe_u_m_s"));
    }
}
