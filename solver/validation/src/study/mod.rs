//! Studies: a matrix of scene variants (resolution x method x numerical settings) run one after
//! another, each recorded with its cost (particles, steps, wall time, particle-steps per second),
//! the error measures of its validation case, and its outcome (completed, degraded, failed);
//! written as CSV, a markdown table, and SVG charts (error against wall time with the Pareto
//! front, error against resolution, and the stability map); and combined studies, the finished
//! runs of several studies' tables in one table and one set of error charts.
//!
//! This is the caller layer of the solver: it reads scene files and writes result files.

mod cases;
mod charts;
mod combine;
mod resume;
mod execute;
mod spec;

pub use cases::{Case, Evaluator};
pub use combine::{combine_studies, read_study_csv, CombineMeta, CombineSpec, CombinedRun, Member};
pub use resume::{resume_dir, RunResume};
pub use execute::{check_study, classify, peek_study, run_study, run_variant, run_variant_resumable, Outcome, Progress, RunRecord, StudyOptions, Tick};
pub use spec::{apply_overrides, AxisSpec, AxisValue, ClassifySpec, StudySpec};
