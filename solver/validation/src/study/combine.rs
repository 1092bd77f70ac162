//! Combined studies: the finished runs of several studies (their CSV tables) in one table and
//! one set of error charts, without running anything. A resolution or method comparison often
//! grows run by run across studies (one spacing per study, because each finer one costs hours
//! and is decided on after the last); this puts their runs side by side on the same cost and
//! error axes.
//!
//! A combine file (`launch_configs/studies/combined/*.toml`):
//! ```toml
//! [combined]
//! name = "pump_2d_catalogue_resolution"          # output file stem
//! description = "..."
//! metrics = ["shaft_power_error", "head_error"]  # one pair of charts per metric
//!
//! [[members]]
//! csv = "../../../docs/studies/pump_2d_hq.csv"   # relative to the combine file
//! runs = ["fast start / zeta 3"]                 # optional: these runs only (labels joined by " / ")
//! ```
//! Writes `<out>/<name>.csv` (every column of every run, the member study's name first),
//! `<name>.md` (the chosen metrics) and `<name>_<metric>_error_vs_cost.svg` and
//! `_error_vs_dp.svg` for each metric.

use std::io::Write;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::execute::{csv_fields, metric_names, write_file as write, Outcome, RunRecord, CSV_FIXED as FIXED};
use pumpsph_core::error::{Result, SolverError};

/// A whole combine file.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CombineSpec {
    /// `[combined]`.
    pub combined: CombineMeta,
    /// The studies whose runs are combined, in table order.
    pub members: Vec<Member>,
    /// Directory of the combine file; not part of the file.
    #[serde(skip)]
    pub base_dir: PathBuf,
}

/// `[combined]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CombineMeta {
    /// Output file stem.
    pub name: String,
    /// What the combination shows.
    #[serde(default)]
    pub description: String,
    /// Error measures to chart (columns of the members' tables).
    pub metrics: Vec<String>,
}

/// `[[members]]`: one finished study's table.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Member {
    /// The study's CSV table (as a study writes it), relative to the combine file.
    pub csv: PathBuf,
    /// Runs to take, by their labels joined with " / "; default all.
    #[serde(default)]
    pub runs: Vec<String>,
}

/// One combined run: the member study it came from (its CSV's file stem) and its record.
#[derive(Debug)]
pub struct CombinedRun {
    /// The member study's name.
    pub study: String,
    /// Its record as the study's table gave it (no time series).
    pub record: RunRecord,
}

fn bad(file: &Path, field: impl Into<String>, value: impl Into<String>, allowed: impl Into<String>) -> SolverError {
    SolverError::SceneValue { file: file.display().to_string(), field: field.into(), value: value.into(), allowed: allowed.into() }
}

impl CombineSpec {
    /// Reads and checks a combine file.
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| SolverError::io(path, e))?;
        let mut spec: CombineSpec =
            toml::from_str(&text).map_err(|e| SolverError::SceneSyntax { file: path.display().to_string(), message: e.to_string() })?;
        spec.base_dir = path.parent().unwrap_or(Path::new(".")).to_path_buf();
        let name = &spec.combined.name;
        if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-') {
            return Err(bad(path, "combined.name", format!("{name:?}"), "a file stem: letters, digits, '_' and '-'"));
        }
        if spec.combined.metrics.is_empty() {
            return Err(bad(path, "combined.metrics", "[]", "at least one error measure (a column of the members' tables)"));
        }
        if spec.members.is_empty() {
            return Err(bad(path, "members", "none", "at least one [[members]] table"));
        }
        Ok(spec)
    }
}

/// Time, step and reason of a failed or stopped run's detail as [`Outcome::detail`] writes it
/// (`t = 0.1234 s, step 567: reason`), so that writing the record again gives the same text.
fn when_and_why(detail: &str) -> Option<(f64, u64, String)> {
    let rest = detail.strip_prefix("t = ")?;
    let (time, rest) = rest.split_once(" s, step ")?;
    let (step, reason) = rest.split_once(": ")?;
    Some((time.parse().ok()?, step.parse().ok()?, reason.to_string()))
}

/// The runs of a study's CSV table.
pub fn read_study_csv(path: &Path) -> Result<Vec<RunRecord>> {
    let text = std::fs::read_to_string(path).map_err(|e| SolverError::io(path, e))?;
    let mut reader = csv::ReaderBuilder::new().has_headers(false).flexible(true).from_reader(text.as_bytes());
    let mut lines = Vec::new();
    for rec in reader.records() {
        let rec = rec.map_err(|e| bad(path, e.position().map_or("a line".to_string(), |p| format!("line {}", p.line())), "unreadable CSV", e.to_string()))?;
        let line = rec.position().map_or(0, |p| p.line() as usize - 1);
        lines.push((line, rec.iter().map(String::from).collect::<Vec<String>>()));
    }
    let mut lines = lines.into_iter().filter(|(_, r)| !(r.len() == 1 && r[0].trim().is_empty()));
    let Some((_, head)) = lines.next() else { return Err(bad(path, "header", "empty file", "a study's CSV table")) };
    let axes = head.iter().position(|c| c == FIXED[0]).unwrap_or(head.len());
    if head.len() < axes + FIXED.len() || head[axes..axes + FIXED.len()] != FIXED {
        return Err(bad(path, "header", head.join(","), format!("a study's CSV table: axis columns, then {}, then metrics", FIXED.join(","))));
    }
    let metrics = &head[axes + FIXED.len()..];
    let mut out = Vec::new();
    for (n, row) in lines {
        let at = |k: usize| format!("line {}, column {}", n + 1, head[k]);
        if row.len() != head.len() {
            return Err(bad(path, format!("line {}", n + 1), format!("{} fields", row.len()), format!("{} fields, as the header has", head.len())));
        }
        let num = |k: usize| -> Result<Option<f64>> {
            if row[k].is_empty() {
                return Ok(None);
            }
            row[k].parse::<f64>().map(Some).map_err(|_| bad(path, at(k), row[k].clone(), "a number or empty"))
        };
        let need = |k: usize| -> Result<f64> { num(k)?.ok_or_else(|| bad(path, at(k), "empty", "a number")) };
        let (sim_time, steps) = (need(axes + 3)?, need(axes + 2)?);
        let detail = row[axes + 7].clone();
        let outcome = match row[axes + 6].as_str() {
            "completed" => Outcome::Completed,
            "degraded" => Outcome::Degraded(detail.split("; ").map(String::from).collect()),
            class @ ("failed" | "stopped") => {
                let (time, step, reason) = when_and_why(&detail).unwrap_or((sim_time, steps as u64, detail));
                if class == "failed" { Outcome::Failed { time, step, reason } } else { Outcome::Stopped { time, step, reason } }
            }
            o => return Err(bad(path, at(axes + 6), o, "completed, degraded, failed or stopped")),
        };
        let mut values = Vec::new();
        for (j, m) in metrics.iter().enumerate() {
            if let Some(v) = num(axes + FIXED.len() + j)? {
                values.push((m.clone(), v));
            }
        }
        out.push(RunRecord {
            labels: row[..axes].to_vec(),
            dp: num(axes)?,
            particles: need(axes + 1)? as usize,
            steps: steps as u64,
            sim_time,
            wall_s: need(axes + 4)?,
            particle_steps_per_second: need(axes + 5)?,
            metrics: values,
            outcome,
            series: Vec::new(),
            series_columns: &[],
        });
    }
    Ok(out)
}

/// Reads the combine file at `path`, collects its members' runs and writes the combined table
/// and charts into `out`.
pub fn combine_studies(path: &Path, out: &Path) -> Result<Vec<CombinedRun>> {
    let spec = CombineSpec::load(path)?;
    let mut runs = Vec::new();
    for (i, m) in spec.members.iter().enumerate() {
        let csv = spec.base_dir.join(&m.csv);
        let study = csv.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        let records = read_study_csv(&csv)?;
        if m.runs.is_empty() {
            runs.extend(records.into_iter().map(|record| CombinedRun { study: study.clone(), record }));
            continue;
        }
        let mut records: Vec<Option<RunRecord>> = records.into_iter().map(Some).collect();
        for (j, want) in m.runs.iter().enumerate() {
            let found = records.iter_mut().find(|r| r.as_ref().is_some_and(|r| r.labels.join(" / ") == *want));
            let Some(record) = found.and_then(Option::take) else {
                let have: Vec<String> = records.iter().flatten().map(|r| format!("{:?}", r.labels.join(" / "))).collect();
                return Err(bad(
                    path,
                    format!("members[{i}].runs[{j}]"),
                    format!("{want:?}"),
                    format!("a run of {} not taken yet: {}", csv.display(), if have.is_empty() { "none left".into() } else { have.join(", ") }),
                ));
            };
            runs.push(CombinedRun { study: study.clone(), record });
        }
    }
    for (k, metric) in spec.combined.metrics.iter().enumerate() {
        if !runs.iter().any(|r| r.record.metric(metric).is_some()) {
            return Err(bad(path, format!("combined.metrics[{k}]"), format!("{metric:?}"), "a metric column that some member's run has a value in"));
        }
    }
    std::fs::create_dir_all(out).map_err(|e| SolverError::io(out, e))?;
    let name = &spec.combined.name;
    let csv = out.join(format!("{name}.csv"));
    write(&csv, |w| write_csv(w, &runs))?;
    let md = out.join(format!("{name}.md"));
    write(&md, |w| write_markdown(w, &spec, path, &runs))?;
    // The charts label each run with its study, so runs of two members with the same labels
    // (the same method at two spacings in two studies) stay apart.
    let labelled: Vec<RunRecord> = runs
        .iter()
        .map(|r| {
            let mut rec = r.record.clone();
            rec.labels.insert(0, r.study.clone());
            rec
        })
        .collect();
    for metric in &spec.combined.metrics {
        super::charts::error_charts(out, &format!("{name}_{metric}"), name, &labelled, metric)?;
    }
    Ok(runs)
}

fn write_csv(w: &mut dyn Write, runs: &[CombinedRun]) -> std::io::Result<()> {
    let names = metric_names(runs.iter().map(|r| &r.record));
    let mut head: Vec<String> = vec!["study".into(), "run".into()];
    head.extend(FIXED.map(String::from));
    head.extend(names.iter().cloned());
    let mut out = csv::Writer::from_writer(w);
    out.write_record(&head)?;
    for CombinedRun { study, record: r } in runs {
        let mut row = vec![study.clone(), r.labels.join(" / ")];
        row.extend(csv_fields(r, &names));
        out.write_record(&row)?;
    }
    out.flush()
}

fn write_markdown(w: &mut dyn Write, spec: &CombineSpec, path: &Path, runs: &[CombinedRun]) -> std::io::Result<()> {
    let name = &spec.combined.name;
    writeln!(w, "# Combined studies `{name}`\n\n{}\n", spec.combined.description)?;
    writeln!(w, "Runs taken from the members' tables (`{}`), not rerun; every column is in `{name}.csv`.\n", path.display())?;
    let mut head: Vec<String> = ["study", "run", "dp (m)", "particles", "steps", "wall s", "particle-steps/s", "outcome"].map(String::from).to_vec();
    head.extend(spec.combined.metrics.iter().cloned());
    writeln!(w, "| {} |", head.join(" | "))?;
    writeln!(w, "|{}|", vec!["---"; head.len()].join("|"))?;
    for CombinedRun { study, record: r } in runs {
        let mut row = vec![
            study.clone(),
            r.labels.join(" / "),
            r.dp.map_or("-".into(), |d| format!("{d}")),
            r.particles.to_string(),
            r.steps.to_string(),
            format!("{:.1}", r.wall_s),
            format!("{:.0}", r.particle_steps_per_second),
            r.outcome.summary(),
        ];
        row.extend(spec.combined.metrics.iter().map(|n| r.metric(n).map_or("-".into(), |v| format!("{v:.4}"))));
        writeln!(w, "| {} |", row.join(" | "))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("pumpsph-combine-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&d).expect("temp dir");
        d
    }

    const A: &str = "dp,correction,dp_m,particles,steps,sim_time_s,wall_s,particle_steps_per_s,outcome,detail,force_n,force_m\n\
\"dp 0.0125\",\"5 delta+shift 1\",1.25e-2,70126,9657,1.000100,989.108,684664,completed,\"\",8.498824e-1,1.446653e0\n\
\"dp 0.0125\",\"1 none\",1.25e-2,70126,9000,1.0,1228.0,600000,degraded,\"density noise 5.66 % > 1.00 %; pressure noise 1.467 > 0.050\",9.49e-1,\n";
    const B: &str = "start,valve,dp_m,particles,steps,sim_time_s,wall_s,particle_steps_per_s,outcome,detail,force_n\n\
\"fast start\",\"zeta 3, dp 3 mm\",3e-3,34749,190671,0.600001,3935.414,1689883,failed,\"t = 0.2500 s, step 5000: blew up, density 2.1 rho0\",2.0e-1\n";

    /// Quoted fields keep their commas; outcomes, empty metrics and the fixed columns come back
    /// as the study wrote them.
    #[test]
    fn a_study_table_reads_back_into_its_records() {
        let d = temp("read");
        std::fs::write(d.join("a.csv"), A).expect("write");
        std::fs::write(d.join("b.csv"), B).expect("write");
        let a = read_study_csv(&d.join("a.csv")).expect("a");
        assert_eq!(a.len(), 2);
        assert_eq!(a[0].labels, ["dp 0.0125", "5 delta+shift 1"]);
        assert_eq!((a[0].dp, a[0].particles, a[0].steps, a[0].wall_s), (Some(0.0125), 70126, 9657, 989.108));
        assert_eq!(a[0].outcome, Outcome::Completed);
        assert_eq!(a[1].outcome, Outcome::Degraded(vec!["density noise 5.66 % > 1.00 %".into(), "pressure noise 1.467 > 0.050".into()]));
        assert_eq!((a[1].metric("force_n"), a[1].metric("force_m")), (Some(0.949), None));
        let b = read_study_csv(&d.join("b.csv")).expect("b");
        assert_eq!(b[0].labels, ["fast start", "zeta 3, dp 3 mm"]);
        assert_eq!(b[0].outcome, Outcome::Failed { time: 0.25, step: 5000, reason: "blew up, density 2.1 rho0".into() });
        assert_eq!(b[0].outcome.detail(), "t = 0.2500 s, step 5000: blew up, density 2.1 rho0", "the detail writes back as it was read");
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn combining_takes_the_named_runs_and_writes_table_and_charts() {
        let d = temp("combine");
        std::fs::write(d.join("a.csv"), A).expect("write");
        std::fs::write(d.join("b.csv"), B).expect("write");
        let spec = "[combined]\nname = \"both\"\nmetrics = [\"force_n\"]\n\n[[members]]\ncsv = \"a.csv\"\nruns = [\"dp 0.0125 / 1 none\"]\n\n[[members]]\ncsv = \"b.csv\"\n";
        std::fs::write(d.join("both.toml"), spec).expect("write");
        let runs = combine_studies(&d.join("both.toml"), &d.join("out")).expect("combine");
        let names: Vec<(&str, String)> = runs.iter().map(|r| (r.study.as_str(), r.record.labels.join(" / "))).collect();
        assert_eq!(names, [("a", "dp 0.0125 / 1 none".to_string()), ("b", "fast start / zeta 3, dp 3 mm".to_string())]);
        let csv = std::fs::read_to_string(d.join("out/both.csv")).expect("csv");
        assert!(csv.starts_with("study,run,dp_m,"), "{csv}");
        assert!(csv.contains("a,dp 0.0125 / 1 none,1.25e-2,70126,9000,"), "{csv}");
        assert!(csv.contains(",\"fast start / zeta 3, dp 3 mm\",3e-3,"), "a label with a comma is quoted: {csv}");
        let back = read_study_csv(&d.join("out/both.csv")).expect("the combined table reads back as a study table");
        assert_eq!(back.len(), 2);
        assert!(std::fs::read_to_string(d.join("out/both.md")).expect("md").contains("| b | fast start / zeta 3, dp 3 mm | 0.003 |"));
        let svg = std::fs::read_to_string(d.join("out/both_force_n_error_vs_cost.svg")).expect("svg");
        assert!(svg.contains("a / dp 0.0125 / 1 none") && svg.contains("Pareto front"), "runs labelled with their study");
        assert!(d.join("out/both_force_n_error_vs_dp.svg").exists());
        let _ = std::fs::remove_dir_all(&d);
    }

    /// A run that is not in its member's table, or a metric no run has, is an error naming the
    /// field and what is allowed, not an empty chart.
    #[test]
    fn a_missing_run_or_metric_names_the_field() {
        let d = temp("errors");
        std::fs::write(d.join("a.csv"), A).expect("write");
        let file = d.join("x.toml");
        std::fs::write(&file, "[combined]\nname = \"x\"\nmetrics = [\"force_n\"]\n[[members]]\ncsv = \"a.csv\"\nruns = [\"dp 0.0125 / 3 delta\"]\n").expect("write");
        let e = combine_studies(&file, &d.join("out")).expect_err("an error").to_string();
        assert!(e.contains("members[0].runs[0]") && e.contains("\"dp 0.0125 / 1 none\""), "{e}");
        std::fs::write(&file, "[combined]\nname = \"x\"\nmetrics = [\"head_error\"]\n[[members]]\ncsv = \"a.csv\"\n").expect("write");
        let e = combine_studies(&file, &d.join("out")).expect_err("an error").to_string();
        assert!(e.contains("combined.metrics[0]"), "{e}");
        std::fs::write(&file, "[combined]\nname = \"x/y\"\nmetrics = [\"force_n\"]\n[[members]]\ncsv = \"a.csv\"\n").expect("write");
        assert!(combine_studies(&file, &d.join("out")).expect_err("an error").to_string().contains("combined.name"));
        std::fs::write(d.join("bad.csv"), "a,b\n1,2\n").expect("write");
        std::fs::write(&file, "[combined]\nname = \"x\"\nmetrics = [\"force_n\"]\n[[members]]\ncsv = \"bad.csv\"\n").expect("write");
        assert!(combine_studies(&file, &d.join("out")).expect_err("an error").to_string().contains("header"));
        let _ = std::fs::remove_dir_all(&d);
    }
}
