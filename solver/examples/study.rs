//! Run a study: a matrix of scene variants with cost, error and outcome per run.
//!
//! ```text
//! cargo run --release -p pumpsph-solver --example study -- STUDY.toml [--out DIR] [--resume]
//! ```
//! Writes `DIR/<name>.csv`, `.md` and SVG charts (default DIR: `out/studies`). Each running
//! variant's state is saved every `study.checkpoint_wall_s` (600 s) into `DIR/<name>.resume/`;
//! `--resume` continues a study that was stopped part way from there, with the same binary.
//! `--peek` runs nothing: it reads that directory (while the study runs, or after it stopped)
//! and prints each finished run's record and each unfinished run's measures as if it ended at
//! its last saved state, writing them to `DIR/<name>.resume/peek.csv`, `.md`, `_series.csv`.
//! `--check` runs nothing: it applies every variant's overrides and checks the scenes and the
//! case against them, as the study does at its start, and lists the variants.
//! `--combine COMBINE.toml` runs nothing either: it puts the finished runs of several studies'
//! CSV tables into one table and one set of error charts in DIR (see `study::combine_studies`).

use std::path::PathBuf;

use pumpsph_solver::study::{Progress, RunRecord, StudyOptions};

const USAGE: &str = "usage: study STUDY.toml [--out DIR] [--resume | --peek | --check]\n       study --combine COMBINE.toml [--out DIR]";

fn main() {
    let mut args = std::env::args().skip(1);
    let mut study = None;
    let mut out = PathBuf::from("out/studies");
    let mut opts = StudyOptions::default();
    let mut peek = false;
    let mut combine = false;
    let mut check = false;
    while let Some(a) = args.next() {
        match a.as_str() {
            "--out" => match args.next() {
                Some(d) => out = PathBuf::from(d),
                None => {
                    eprintln!("--out needs a directory");
                    std::process::exit(2);
                }
            },
            "--resume" => opts.resume = true,
            "--peek" => peek = true,
            "--combine" => combine = true,
            "--check" => check = true,
            "-h" | "--help" => {
                println!("{USAGE}");
                return;
            }
            s => study = Some(PathBuf::from(s)),
        }
    }
    let Some(study) = study else {
        eprintln!("{USAGE}");
        std::process::exit(2);
    };
    if combine {
        if peek || opts.resume || check {
            eprintln!("--combine reads finished studies' tables: it takes none of --peek, --resume and --check");
            std::process::exit(2);
        }
        match pumpsph_solver::study::combine_studies(&study, &out) {
            Ok(runs) => {
                runs.iter().for_each(|r| print_record(&format!("{}: ", r.study), &r.record));
                println!("{} runs combined; results in {}", runs.len(), out.display());
            }
            Err(e) => {
                eprintln!("error: {e}");
                std::process::exit(2);
            }
        }
        return;
    }
    if check {
        if peek || opts.resume {
            eprintln!("--check runs nothing: it takes neither --peek nor --resume");
            std::process::exit(2);
        }
        match pumpsph_solver::study::check_study(&study) {
            Ok(variants) => {
                for (i, (labels, scene)) in variants.iter().enumerate() {
                    println!("[{}/{}] {:<40} {}D, dp {} m", i + 1, variants.len(), labels.join(" / "), scene.scene.dimensions, scene.numerics.dp);
                }
                println!("{}: {} variants, each resolves and suits the case", study.display(), variants.len());
            }
            Err(e) => {
                eprintln!("error: {e}");
                std::process::exit(2);
            }
        }
        return;
    }
    if peek && opts.resume {
        eprintln!("--peek reads a study's saved state and --resume continues it: give one of them");
        std::process::exit(2);
    }
    if peek {
        match pumpsph_solver::study::peek_study(&study, &out) {
            Ok((dir, records)) => {
                records.iter().for_each(|r| print_record("", r));
                println!("{} runs with saved state; tables in {}/peek.*", records.len(), dir.display());
            }
            Err(e) => {
                eprintln!("error: {e}");
                std::process::exit(2);
            }
        }
        return;
    }
    let started = std::time::Instant::now();
    let res = pumpsph_solver::study::run_study(&study, &out, opts, |p| match p {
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
    });
    match res {
        Ok(r) => println!("{} runs in {:.0} s; results in {}", r.len(), started.elapsed().as_secs_f64(), out.display()),
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    }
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
