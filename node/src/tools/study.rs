//! `pumpsph study`: run a study, a matrix of scene variants with cost, error and outcome per
//! run.
//!
//! Writes `DIR/<name>.csv`, `.md` and SVG charts (default DIR: `out/studies`). Each running
//! variant's state is saved every `study.checkpoint_wall_s` (600 s) into `DIR/<name>.resume/`;
//! `--resume` continues a study that was stopped part way from there, with the same binary.
//! `--peek` runs nothing: it reads that directory (while the study runs, or after it stopped)
//! and prints each finished run's record and each unfinished run's measures as if it ended at
//! its last saved state, writing them to `DIR/<name>.resume/peek.csv`, `.md`, `_series.csv`.
//! `--check` runs nothing: it applies every variant's overrides and checks the scenes and the
//! case against them, as the study does at its start, and lists the variants.
//! `--combine` runs nothing either: it reads a combine file and puts the finished runs of
//! several studies' CSV tables into one table and one set of error charts in DIR.

use std::path::PathBuf;

use clap::Args;
use pumpsph_validation::study::{Progress, RunRecord, StudyOptions};

use crate::error::Result;

/// `pumpsph study` arguments.
#[derive(Debug, Args)]
pub struct StudyArgs {
    /// Study file (with --combine: a combine file).
    pub file: PathBuf,
    /// Output directory.
    #[arg(long, default_value = "out/studies")]
    pub out: PathBuf,
    /// Continue a stopped study from its saved state.
    #[arg(long, conflicts_with_all = ["peek", "check", "combine"])]
    pub resume: bool,
    /// Read a running or stopped study's saved state; run nothing.
    #[arg(long, conflicts_with_all = ["check", "combine"])]
    pub peek: bool,
    /// Check every variant's scene and the case against it; run nothing.
    #[arg(long, conflicts_with = "combine")]
    pub check: bool,
    /// Combine finished studies' tables (FILE is a combine file); run nothing.
    #[arg(long)]
    pub combine: bool,
}

/// Run, resume, peek at, check or combine.
///
/// # Errors
/// A bad study file, a scene that does not resolve, unwritable output, a failed run setup.
pub fn run(a: StudyArgs) -> Result<i32> {
    let study = a.file;
    let out = a.out;
    if a.combine {
        let runs = pumpsph_validation::study::combine_studies(&study, &out)?;
        runs.iter().for_each(|r| print_record(&format!("{}: ", r.study), &r.record));
        println!("{} runs combined; results in {}", runs.len(), out.display());
        return Ok(0);
    }
    if a.check {
        let variants = pumpsph_validation::study::check_study(&study)?;
        for (i, (labels, scene)) in variants.iter().enumerate() {
            println!("[{}/{}] {:<40} {}D, dp {} m", i + 1, variants.len(), labels.join(" / "), scene.scene.dimensions, scene.numerics.dp);
        }
        println!("{}: {} variants, each resolves and suits the case", study.display(), variants.len());
        return Ok(0);
    }
    if a.peek {
        let (dir, records) = pumpsph_validation::study::peek_study(&study, &out)?;
        records.iter().for_each(|r| print_record("", r));
        println!("{} runs with saved state; tables in {}/peek.*", records.len(), dir.display());
        return Ok(0);
    }
    let opts = StudyOptions { resume: a.resume };
    let started = std::time::Instant::now();
    let records = pumpsph_validation::study::run_study(&study, &out, opts, |p| match p {
        Progress::Running { index, total, labels, tick } => {
            let eta = tick.eta_s().map_or("-".to_string(), |s| format!("{:.0} min", s / 60.0));
            eprintln!(
                "[{index}/{total}] {:<40} t = {:.3} of {:.3} s, {} steps, {:.0} s wall, ETA {eta}",
                labels.join(" / "),
                tick.sim_time,
                tick.end_time,
                tick.steps,
                tick.wall_s
            );
        }
        Progress::Done { index, total, record } => print_record(&format!("[{index}/{total}] "), record),
    })?;
    println!("{} runs in {:.0} s; results in {}", records.len(), started.elapsed().as_secs_f64(), out.display());
    Ok(0)
}

/// One line per run: labels, size, how far it got, cost, outcome and measures.
fn print_record(prefix: &str, r: &RunRecord) {
    let m: Vec<String> = r.metrics.iter().map(|(k, v)| format!("{k}={v:.4}")).collect();
    println!(
        "{prefix}{:<40} {:>8} particles {:>7} steps to {:.4} s {:>8.1} s  {} {}  {}",
        r.labels.join(" / "),
        r.particles,
        r.steps,
        r.sim_time,
        r.wall_s,
        r.outcome.class(),
        r.outcome.detail(),
        m.join(" ")
    );
}
