//! Running a study and writing its results.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use super::cases::Evaluator;
use super::resume::{fingerprint, missing_is_ok, resume_dir, Counters, Enc, RunResume};
use super::spec::{apply_overrides, ClassifySpec, StudySpec};
use pumpsph_core::error::{Result, SolverError};
use pumpsph_core::DynSimulation;
use pumpsph_scene::{build, Scene};

/// How a run ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    /// Reached the end time within the thresholds.
    Completed,
    /// Reached the end time but crossed a threshold (the reasons).
    Degraded(Vec<String>),
    /// Stopped early by the method: time (s), step, reason.
    Failed {
        /// Simulated time of the failure (s).
        time: f64,
        /// Step of the failure.
        step: u64,
        /// Why.
        reason: String,
    },
    /// Stopped early by the study's wall budget, not by the method: its measures cover the
    /// simulated time reached, and the degradation checks did not run.
    Stopped {
        /// Simulated time reached (s).
        time: f64,
        /// Steps taken.
        step: u64,
        /// Why.
        reason: String,
    },
}

impl Outcome {
    /// "completed", "degraded", "failed" or "stopped".
    pub fn class(&self) -> &'static str {
        match self {
            Outcome::Completed => "completed",
            Outcome::Degraded(_) => "degraded",
            Outcome::Failed { .. } => "failed",
            Outcome::Stopped { .. } => "stopped",
        }
    }

    /// The class, with the detail in brackets when there is one (the markdown tables' cell).
    pub fn summary(&self) -> String {
        let d = self.detail();
        if d.is_empty() { self.class().to_string() } else { format!("{} ({d})", self.class()) }
    }

    /// Human-readable detail.
    pub fn detail(&self) -> String {
        match self {
            Outcome::Completed => String::new(),
            Outcome::Degraded(r) => r.join("; "),
            Outcome::Failed { time, step, reason } | Outcome::Stopped { time, step, reason } => {
                format!("t = {time:.4} s, step {step}: {reason}")
            }
        }
    }
}

/// One run of a study.
#[derive(Clone, Debug)]
pub struct RunRecord {
    /// Labels along the axes.
    pub labels: Vec<String>,
    /// Resolution (m), if known.
    pub dp: Option<f64>,
    /// Particles (fluid + boundary) at the start.
    pub particles: usize,
    /// Steps taken.
    pub steps: u64,
    /// Simulated time reached (s).
    pub sim_time: f64,
    /// Wall time of the time loop (s).
    pub wall_s: f64,
    /// Particle-steps per second.
    pub particle_steps_per_second: f64,
    /// Error measures of the case.
    pub metrics: Vec<(String, f64)>,
    /// Outcome.
    pub outcome: Outcome,
    /// The case's sampled time series: (time, values), named by `series_columns`.
    pub series: Vec<(f64, [f64; super::cases::SERIES_WIDTH])>,
    /// Names (with units) of the filled columns of `series`.
    pub series_columns: &'static [&'static str],
}

/// The widest set of series columns among the runs (a failed build has none).
pub(crate) fn series_columns(records: &[RunRecord]) -> &'static [&'static str] {
    records.iter().map(|r| r.series_columns).max_by_key(|c| c.len()).unwrap_or(&[])
}

impl RunRecord {
    /// A metric by name.
    pub fn metric(&self, name: &str) -> Option<f64> {
        self.metrics.iter().find(|(n, _)| n == name).map(|(_, v)| *v)
    }
}

/// Classify a run that reached its end from its state, the evaluator's series and the largest
/// compression (99th percentile of |rho/rho0 - 1|) seen at the samples.
pub fn classify(sim: &dyn DynSimulation, eval: &Evaluator, c: &ClassifySpec, max_compression: f64) -> Outcome {
    let mut reasons = Vec::new();
    if c.lost_particles_degrade && sim.particles_lost() > 0 {
        reasons.push(format!("{} particles lost", sim.particles_lost()));
    }
    let dens = sim.density_noise_quantile(0.99);
    if dens > c.density_error_max {
        reasons.push(format!("density noise {:.2} % > {:.2} %", dens * 100.0, c.density_error_max * 100.0));
    }
    let comp = max_compression.max(sim.density_deviation_quantile(0.99));
    if comp > c.compression_max {
        reasons.push(format!("compression {:.1} % > {:.1} %", comp * 100.0, c.compression_max * 100.0));
    }
    if let Some(n) = eval.pressure_noise() {
        if n > c.pressure_noise_max {
            reasons.push(format!("pressure noise {n:.3} > {:.3}", c.pressure_noise_max));
        }
    }
    // The incompressible scheme: a solve that stopped at its iteration cap above its tolerance
    // (but within the failure factor, so the run went on) is not silently accepted.
    if let Some(rep) = sim.solver_report() {
        if rep.unconverged > 0 {
            reasons.push(format!("{} solves in {} steps stopped at the iteration cap above tolerance", rep.unconverged, rep.steps));
        }
    }
    if reasons.is_empty() {
        Outcome::Completed
    } else {
        Outcome::Degraded(reasons)
    }
}

/// Where a running variant stands, reported about once a minute of wall time.
#[derive(Clone, Copy, Debug)]
pub struct Tick {
    /// Simulated time reached and the end time (s).
    pub sim_time: f64,
    pub end_time: f64,
    /// Steps taken and wall seconds spent so far.
    pub steps: u64,
    pub wall_s: f64,
}

impl Tick {
    /// Wall seconds left at the mean pace so far (None before any simulated time).
    pub fn eta_s(&self) -> Option<f64> {
        (self.sim_time > 0.0).then(|| self.wall_s * (self.end_time - self.sim_time).max(0.0) / self.sim_time)
    }
}

/// What [`run_study`] reports while it works.
#[derive(Clone, Copy, Debug)]
pub enum Progress<'a> {
    /// Variant `index` of `total` (1-based) is running.
    Running { index: usize, total: usize, labels: &'a [String], tick: Tick },
    /// Variant `index` of `total` finished (completed, degraded or failed).
    Done { index: usize, total: usize, record: &'a RunRecord },
}

/// Wall seconds between two [`Tick`]s.
const TICK_EVERY_S: f64 = 60.0;

/// Run one variant: build, step to the end (or failure, or the wall budget), evaluate.
/// `tick` is called about every minute of wall time.
pub fn run_variant(spec: &StudySpec, scene: &Scene, labels: Vec<String>, dp: Option<f64>, tick: &mut dyn FnMut(Tick)) -> Result<RunRecord> {
    run_variant_resumable(spec, scene, labels, dp, None, tick)
}

/// [`run_variant`] that saves its state to `resume.state` every `resume.every_wall_s` of wall
/// time and when the wall budget stops it, and, with `resume.restore`, continues from a state
/// file found there (bit for bit: the solver checkpoint, the evaluator's samples and the
/// counters). The wall time, particle-steps and budget then cover every session of the run.
pub fn run_variant_resumable(
    spec: &StudySpec,
    scene: &Scene,
    labels: Vec<String>,
    dp: Option<f64>,
    resume: Option<&RunResume>,
    tick: &mut dyn FnMut(Tick),
) -> Result<RunRecord> {
    let end = spec.study.end_time.unwrap_or(scene.run.end_time);
    let mut eval = Evaluator::new(&spec.case, scene)?;
    if let Some(missing) = eval.missing_inputs(scene, end) {
        return Err(SolverError::InvalidArgument(format!("study case: {missing}")));
    }
    let mut sim = build(scene)?;
    let mut c = Counters { particles: (sim.fluid_count() + sim.boundary_count()) as u64, ..Counters::default() };
    let saved = match resume.filter(|r| r.restore) {
        Some(r) => r.load_state()?.map(|s| (r, s)),
        None => None,
    };
    if let Some((r, saved)) = saved {
        sim.read_checkpoint(&saved.checkpoint, &r.state)?;
        eval.load_state(&mut r.decoder(&saved.eval))?;
        c = saved.counters;
    } else {
        eval.sample(sim.as_ref());
    }
    let save = |sim: &dyn DynSimulation, eval: &Evaluator, c: &Counters| -> Result<()> {
        let Some(r) = resume else { return Ok(()) };
        let mut ev = Enc::default();
        eval.save_state(&mut ev);
        let mut ck = Vec::new();
        sim.write_checkpoint(&mut ck).map_err(|e| SolverError::io(&r.state, e))?;
        r.save_state(c, &ev.0, &ck)
    };
    let t0 = Instant::now();
    let wall0 = c.wall_s;
    let mut outcome = None;
    let mut next_tick = wall0 + TICK_EVERY_S;
    let mut next_save = wall0 + resume.map_or(f64::INFINITY, |r| r.every_wall_s);
    while sim.time() < end {
        let t = sim.time();
        scene.apply_profiles_dyn(sim.as_mut(), t)?;
        let n = (sim.fluid_count() + sim.boundary_count()) as f64;
        match sim.step() {
            Ok(_) => c.p_steps += n,
            Err(SolverError::Blowup { time, step, kind }) => {
                outcome = Some(Outcome::Failed { time, step, reason: kind.to_string() });
                break;
            }
            Err(e) => return Err(e),
        }
        if sim.time() >= c.next_sample {
            c.next_sample += spec.study.sample_every;
            eval.sample(sim.as_ref());
            c.max_compression = c.max_compression.max(sim.density_deviation_quantile(0.99));
        }
        c.wall_s = wall0 + t0.elapsed().as_secs_f64();
        if c.wall_s >= next_tick {
            next_tick += TICK_EVERY_S;
            tick(Tick { sim_time: sim.time(), end_time: end, steps: sim.step_count(), wall_s: c.wall_s });
        }
        if c.wall_s > spec.study.max_wall_s {
            save(sim.as_ref(), &eval, &c)?;
            outcome = Some(Outcome::Stopped {
                time: sim.time(),
                step: sim.step_count(),
                reason: format!("wall budget of {} s exhausted", spec.study.max_wall_s),
            });
            break;
        }
        if c.wall_s >= next_save && sim.time() < end {
            save(sim.as_ref(), &eval, &c)?;
            next_save = c.wall_s + resume.map_or(f64::INFINITY, |r| r.every_wall_s);
        }
    }
    c.wall_s = wall0 + t0.elapsed().as_secs_f64();
    let outcome = outcome.unwrap_or_else(|| classify(sim.as_ref(), &eval, &spec.classify, c.max_compression));
    Ok(record_now(labels, dp, scene, sim.as_ref(), &eval, &c, outcome))
}

/// The record of a run as it stands: its measures evaluated on the simulation's present state
/// (`dp` defaults to the scene's).
fn record_now(labels: Vec<String>, dp: Option<f64>, scene: &Scene, sim: &dyn DynSimulation, eval: &Evaluator, c: &Counters, outcome: Outcome) -> RunRecord {
    RunRecord {
        labels,
        dp: dp.or(Some(scene.numerics.dp)),
        particles: c.particles as usize,
        steps: sim.step_count(),
        sim_time: sim.time(),
        wall_s: c.wall_s,
        particle_steps_per_second: if c.wall_s > 0.0 { c.p_steps / c.wall_s } else { 0.0 },
        metrics: eval.finish(sim),
        outcome,
        series: eval.series().to_vec(),
        series_columns: eval.series_columns(),
    }
}

/// How [`run_study`] treats the state of an earlier, unfinished run of the same study.
#[derive(Clone, Copy, Debug, Default)]
pub struct StudyOptions {
    /// Continue from `<out>/<name>.resume/` (see [`resume_dir`]): finished variants are read
    /// back, an unfinished one continues from its last saved state, the rest run. Without it
    /// the study refuses to start while that directory exists, so that hours of saved work are
    /// not overwritten by mistake.
    pub resume: bool,
}

/// Run every variant of a study file and write `<out>/<name>.csv`, `.md` and the charts.
/// `progress` hears about each run while it runs (about once a minute) and when it ends.
/// The tables (`.csv`, `.md`, `_series.csv`) are rewritten after every run, so a study that is
/// stopped part way (Ctrl-C, a killed job, a crash) keeps every run that finished; the charts
/// are drawn once, at the end. Each run's state is saved every `study.checkpoint_wall_s` into
/// `<out>/<name>.resume/`, so such a study continues with [`StudyOptions::resume`]; the
/// directory is removed once every variant has finished (a run stopped by the wall budget
/// keeps its state, so a larger budget can continue it).
pub fn run_study(path: &Path, out: &Path, opts: StudyOptions, mut progress: impl FnMut(Progress<'_>)) -> Result<Vec<RunRecord>> {
    let spec = StudySpec::load(path)?;
    let (text, scene_path, base) = base_scene(&spec)?;
    let dir = resume_dir(out, &spec);
    if !opts.resume && dir.exists() {
        return Err(SolverError::InvalidArgument(format!(
            "{} holds the saved state of an unfinished run of study `{}`: resume it (study --resume), or remove the \
             directory to start the study afresh",
            dir.display(),
            spec.study.name
        )));
    }
    let variants = prepared_variants(&spec, &scene_path, &base, &dir, opts.resume, true)?;
    let total = variants.len();
    let mut records = Vec::new();
    for Prepared { index, labels, dp, scene, resume } in variants {
        let finished = if opts.resume { resume.load_done(spec.case.series_columns())? } else { None };
        let rec = match finished {
            Some(r) => r,
            None => {
                let mut tick = |tick: Tick| progress(Progress::Running { index, total, labels: &labels, tick });
                let rec = match run_variant_resumable(&spec, &scene, labels.clone(), dp, Some(&resume), &mut tick) {
                    Ok(r) => r,
                    // A state file that cannot be continued stops the study: the user asked to resume.
                    Err(e @ SolverError::Checkpoint { .. }) => return Err(e),
                    // A variant that cannot even be built (e.g. a gap narrower than the lattice) is a
                    // failure of that setting, not of the study.
                    Err(e) => RunRecord {
                        labels,
                        dp,
                        particles: 0,
                        steps: 0,
                        sim_time: 0.0,
                        wall_s: 0.0,
                        particle_steps_per_second: 0.0,
                        metrics: Vec::new(),
                        outcome: Outcome::Failed { time: 0.0, step: 0, reason: e.to_string() },
                        series: Vec::new(),
                        series_columns: &[],
                    },
                };
                if !matches!(rec.outcome, Outcome::Stopped { .. }) {
                    resume.save_done(&rec)?;
                }
                rec
            }
        };
        progress(Progress::Done { index, total, record: &rec });
        records.push(rec);
        write_tables(out, &spec, &records)?;
    }
    // Relative paths in the scene (meshes) are the scene file's, as for the runs.
    let scene_dir = scene_path.parent().unwrap_or(Path::new("."));
    let primary = Evaluator::new(&spec.case, &Scene::from_toml(&text, &scene_path.display().to_string(), scene_dir)?)?.primary;
    super::charts::write_all(out, &spec, &records, primary)?;
    if !records.iter().any(|r| matches!(r.outcome, Outcome::Stopped { .. })) {
        missing_is_ok(std::fs::remove_dir_all(&dir), &dir)?;
    }
    Ok(records)
}


/// Check a study file without running it: read it and its base scene, apply every variant's
/// overrides and check the resulting scene and the case against it (named sections, bodies
/// and probes, a window inside the run) as [`run_study`] does at its start. Returns each
/// variant's labels and scene, in the study's order. Mesh files are read as the scene
/// checks read them; no particles are built.
pub fn check_study(path: &Path) -> Result<Vec<(Vec<String>, Scene)>> {
    let spec = StudySpec::load(path)?;
    let (_, scene_path, base) = base_scene(&spec)?;
    Ok(prepared_variants(&spec, &scene_path, &base, Path::new(""), false, true)?.into_iter().map(|p| (p.labels, p.scene)).collect())
}

/// The study's base scene: its text, its path and its table.
fn base_scene(spec: &StudySpec) -> Result<(String, PathBuf, toml::Table)> {
    let scene_path = spec.base_dir.join(&spec.study.scene);
    let text = std::fs::read_to_string(&scene_path).map_err(|e| SolverError::io(&scene_path, e))?;
    let base: toml::Table = toml::from_str(&text)
        .map_err(|e| SolverError::SceneSyntax { file: scene_path.display().to_string(), message: e.to_string() })?;
    Ok((text, scene_path, base))
}

/// One variant of a study, resolved: its scene and its resume files.
struct Prepared {
    /// 1-based, in the study's order.
    index: usize,
    labels: Vec<String>,
    dp: Option<f64>,
    scene: Scene,
    resume: RunResume,
}

/// Every variant of `spec` with its overrides applied to `base` (errors name the variant).
/// With `check_case`, a case that cannot score a variant's scene is an error (a peek reads
/// the saved state of a study file changed since, and does not check).
fn prepared_variants(spec: &StudySpec, scene_path: &Path, base: &toml::Table, dir: &Path, restore: bool, check_case: bool) -> Result<Vec<Prepared>> {
    let build_id = build_id();
    spec.variants()
        .into_iter()
        .enumerate()
        .map(|(i, (labels, set, dp))| {
            let mut table = base.clone();
            let file = format!("{} [{}]", scene_path.display(), labels.join(", "));
            apply_overrides(&mut table, &set, &file)?;
            let scene = Scene::from_table(&table, &file, scene_path.parent().unwrap_or(Path::new(".")))?;
            let end = spec.study.end_time.unwrap_or(scene.run.end_time);
            if let Some(missing) = Evaluator::new(&spec.case, &scene)?.missing_inputs(&scene, end).filter(|_| check_case) {
                return Err(SolverError::InvalidArgument(format!("study `{}`, scene {file}: {missing}", spec.study.name)));
            }
            let resume = RunResume::new(dir, i + 1, fingerprint(spec, &table) ^ build_id, spec.study.checkpoint_wall_s, restore);
            Ok(Prepared { index: i + 1, labels, dp, scene, resume })
        })
        .collect()
}

/// What a study's saved state holds, read without running anything: the record of every run
/// that finished and, for a run in progress, its measures as if it ended at its last saved
/// state (its solver checkpoint restored into a freshly built scene and evaluated as at the
/// end), with outcome [`Outcome::Stopped`] whose reason says how far it got, what the
/// degradation checks would say so far, and its ETA at the mean pace. Runs not yet started are
/// left out. The files may come from another build or a study file changed since (a state
/// that `--resume` would refuse): they are read all the same and the reason says so.
/// Writes `<out>/<name>.resume/peek.csv`, `peek.md` and `peek_series.csv` (inside the resume
/// directory, which the study removes when it finishes) and returns that directory.
pub fn peek_study(path: &Path, out: &Path) -> Result<(PathBuf, Vec<RunRecord>)> {
    let spec = StudySpec::load(path)?;
    let (_, scene_path, base) = base_scene(&spec)?;
    let dir = resume_dir(out, &spec);
    if !dir.is_dir() {
        return Err(SolverError::InvalidArgument(format!(
            "{} does not exist: study `{}` has no saved state under {} (a finished study keeps none)",
            dir.display(),
            spec.study.name,
            out.display()
        )));
    }
    let mut records = Vec::new();
    let end = spec.study.end_time;
    for Prepared { labels, dp, scene, resume, .. } in prepared_variants(&spec, &scene_path, &base, &dir, true, false)? {
        let other = " (saved by another build or for a study or scene file changed since: --resume would refuse it)";
        if let Some((mut rec, same)) = resume.peek_done(spec.case.series_columns(), false)? {
            if !same {
                rec.outcome = match rec.outcome {
                    Outcome::Completed => Outcome::Degraded(vec![other.trim().to_string()]),
                    Outcome::Degraded(mut r) => {
                        r.push(other.trim().to_string());
                        Outcome::Degraded(r)
                    }
                    Outcome::Failed { time, step, reason } => Outcome::Failed { time, step, reason: format!("{reason}{other}") },
                    Outcome::Stopped { time, step, reason } => Outcome::Stopped { time, step, reason: format!("{reason}{other}") },
                };
            }
            records.push(rec);
            continue;
        }
        let Some((saved, same)) = resume.peek_state(false)? else { continue };
        let mut sim = build(&scene)?;
        sim.read_checkpoint(&saved.checkpoint, &resume.state)?;
        let mut eval = Evaluator::new(&spec.case, &scene)?;
        eval.load_state(&mut resume.decoder(&saved.eval))?;
        let c = saved.counters;
        let so_far = match classify(sim.as_ref(), &eval, &spec.classify, c.max_compression) {
            Outcome::Degraded(r) => r.join("; "),
            _ => "within the thresholds".to_string(),
        };
        let end = end.unwrap_or(scene.run.end_time);
        let tick = Tick { sim_time: sim.time(), end_time: end, steps: sim.step_count(), wall_s: c.wall_s };
        let eta = tick.eta_s().map_or_else(String::new, |s| format!(", ETA {:.0} min at its mean pace", s / 60.0));
        let reason = format!(
            "in progress: state saved at {:.0} s of wall, so far {so_far}{eta}{}",
            c.wall_s,
            if same { "" } else { other }
        );
        let outcome = Outcome::Stopped { time: sim.time(), step: sim.step_count(), reason };
        records.push(record_now(labels, dp, &scene, sim.as_ref(), &eval, &c, outcome));
    }
    write_tables_as(&dir, "peek", &spec, &records)?;
    Ok((dir, records))
}

/// A fingerprint of the running executable, so that a study is resumed only by the build that
/// saved its state (another build need not continue it bit for bit). 0 if it cannot be read.
fn build_id() -> u64 {
    std::env::current_exe().and_then(std::fs::read).map_or(0, |b| pumpsph_core::io::checkpoint::fnv1a(&b))
}

/// The study's tables over the runs so far: `<name>.csv`, `.md` and, when a run kept a time
/// series, `<name>_series.csv`.
fn write_tables(out: &Path, spec: &StudySpec, records: &[RunRecord]) -> Result<()> {
    write_tables_as(out, &spec.study.name, spec, records)
}

/// [`write_tables`] to `<out>/<stem>.csv`, `.md` and `<stem>_series.csv`.
fn write_tables_as(out: &Path, stem: &str, spec: &StudySpec, records: &[RunRecord]) -> Result<()> {
    std::fs::create_dir_all(out).map_err(|e| SolverError::io(out, e))?;
    write_file(&out.join(format!("{stem}.csv")), |w| write_csv(w, spec, records))?;
    write_file(&out.join(format!("{stem}.md")), |w| write_markdown(w, spec, records))?;
    if records.iter().any(|r| !r.series.is_empty()) {
        write_file(&out.join(format!("{stem}_series.csv")), |w| write_series_csv(w, spec, records))?;
    }
    Ok(())
}

/// Writes `path` through `f`, buffered; errors name the file.
pub(crate) fn write_file(path: &Path, f: impl FnOnce(&mut dyn Write) -> std::io::Result<()>) -> Result<()> {
    let mut file = std::io::BufWriter::new(std::fs::File::create(path).map_err(|e| SolverError::io(path, e))?);
    f(&mut file).map_err(|e| SolverError::io(path, e))?;
    file.flush().map_err(|e| SolverError::io(path, e))
}

/// The metric names of `records`, in the order they first appear.
pub(crate) fn metric_names<'a>(records: impl IntoIterator<Item = &'a RunRecord>) -> Vec<String> {
    let mut names: Vec<String> = Vec::new();
    for r in records {
        for (n, _) in &r.metrics {
            if !names.contains(n) {
                names.push(n.clone());
            }
        }
    }
    names
}

/// The columns every study table has, in order, after its axes and before its metrics.
pub(crate) const CSV_FIXED: [&str; 8] = ["dp_m", "particles", "steps", "sim_time_s", "wall_s", "particle_steps_per_s", "outcome", "detail"];

/// A run's CSV fields after its axis labels: the [`CSV_FIXED`] columns, then `names`' values.
pub(crate) fn csv_fields(r: &RunRecord, names: &[String]) -> Vec<String> {
    let mut row = vec![
        r.dp.map(|d| format!("{d:e}")).unwrap_or_default(),
        r.particles.to_string(),
        r.steps.to_string(),
        format!("{:.6}", r.sim_time),
        format!("{:.3}", r.wall_s),
        format!("{:.0}", r.particle_steps_per_second),
        r.outcome.class().into(),
        r.outcome.detail(),
    ];
    row.extend(names.iter().map(|n| r.metric(n).map(|v| format!("{v:.6e}")).unwrap_or_default()));
    row
}

fn write_csv(w: &mut dyn Write, spec: &StudySpec, records: &[RunRecord]) -> std::io::Result<()> {
    let names = metric_names(records);
    let mut head: Vec<String> = spec.axes.iter().map(|a| a.name.clone()).collect();
    head.extend(CSV_FIXED.map(String::from));
    head.extend(names.iter().cloned());
    let mut out = csv::Writer::from_writer(w);
    out.write_record(&head)?;
    for r in records {
        let mut row = r.labels.clone();
        row.extend(csv_fields(r, &names));
        out.write_record(&row)?;
    }
    out.flush()
}

/// Every run's time series in one long-format file: the run's axis labels, then time and the
/// case's columns.
fn write_series_csv(w: &mut dyn Write, spec: &StudySpec, records: &[RunRecord]) -> std::io::Result<()> {
    let cols = series_columns(records);
    let mut head: Vec<String> = spec.axes.iter().map(|a| a.name.clone()).collect();
    head.push("t_s".into());
    head.extend(cols.iter().map(|c| c.to_string()));
    let mut out = csv::Writer::from_writer(w);
    out.write_record(&head)?;
    for r in records {
        for (t, v) in &r.series {
            let mut row = r.labels.clone();
            row.push(format!("{t:.6}"));
            row.extend(v[..cols.len()].iter().map(|x| format!("{x:.6e}")));
            out.write_record(&row)?;
        }
    }
    out.flush()
}

fn write_markdown(w: &mut dyn Write, spec: &StudySpec, records: &[RunRecord]) -> std::io::Result<()> {
    let names = metric_names(records);
    writeln!(w, "# Study `{}`\n\n{}\n", spec.study.name, spec.study.description)?;
    let mut head: Vec<String> = spec.axes.iter().map(|a| a.name.clone()).collect();
    head.extend(["particles", "steps", "wall s", "particle-steps/s", "outcome"].map(String::from));
    head.extend(names.iter().cloned());
    writeln!(w, "| {} |", head.join(" | "))?;
    writeln!(w, "|{}|", vec!["---"; head.len()].join("|"))?;
    for r in records {
        let mut row = r.labels.clone();
        row.push(r.particles.to_string());
        row.push(r.steps.to_string());
        row.push(format!("{:.1}", r.wall_s));
        row.push(format!("{:.0}", r.particle_steps_per_second));
        row.push(r.outcome.summary());
        for n in &names {
            row.push(r.metric(n).map(|v| format!("{v:.4}")).unwrap_or_else(|| "-".into()));
        }
        writeln!(w, "| {} |", row.join(" | "))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eta_follows_the_mean_pace() {
        let t = Tick { sim_time: 0.5, end_time: 2.0, steps: 100, wall_s: 100.0 };
        assert_eq!(t.eta_s(), Some(300.0));
        assert_eq!(Tick { sim_time: 0.0, ..t }.eta_s(), None);
        assert_eq!(Tick { sim_time: 2.5, ..t }.eta_s(), Some(0.0));
    }

    /// A study file for two coarse 2D dam-break runs of `end_time` s with `max_wall_s`.
    fn dambreak_study(dir: &Path, name: &str, end_time: f64, max_wall_s: f64) -> PathBuf {
        std::fs::create_dir_all(dir).expect("a temporary directory");
        let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../launch_configs/validation/dambreak_2d.toml");
        let coarse = r#"set = { "numerics.dp" = 0.01143, "domain.lattice_origin" = [0.005715, 0.005715, 0.0] }"#;
        let study = format!(
            "[study]\nname = \"{name}\"\nscene = '{}'\ndescription = \"two short runs\"\nend_time = {end_time:?}\n\
             sample_every = 0.005\nmax_wall_s = {max_wall_s:?}\n[case]\nkind = \"dambreak2d\"\na = 0.05715\n\
             [[axes]]\nname = \"run\"\nvalues = [{{ label = \"first\", {coarse} }}, {{ label = \"second\", {coarse} }}]\n",
            scene.display()
        );
        let path = dir.join(format!("{name}.toml"));
        std::fs::write(&path, study).expect("the study file");
        path
    }

    #[test]
    fn a_run_cut_by_the_wall_budget_is_stopped_not_failed() {
        let dir = std::env::temp_dir().join(format!("pumpsph-budget-study-{}", std::process::id()));
        // A budget of 1 ns ends each run after its first step.
        let path = dambreak_study(&dir, "budget", 1.0, 1e-9);
        let records = run_study(&path, &dir.join("out"), StudyOptions::default(), |_| {}).expect("the study");
        for r in &records {
            assert!(matches!(r.outcome, Outcome::Stopped { step: 1, .. }), "{:?}", r.outcome);
            assert_eq!(r.outcome.class(), "stopped");
            assert!(r.outcome.detail().contains("wall budget"), "{}", r.outcome.detail());
        }
        let csv = std::fs::read_to_string(dir.join("out/budget.csv")).expect("the table");
        assert_eq!(csv.matches(",stopped,").count(), 2, "{csv}");
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn a_resumed_study_continues_bit_for_bit() {
        let dir = std::env::temp_dir().join(format!("pumpsph-resume-study-{}", std::process::id()));
        let path = dambreak_study(&dir, "resume", 0.05, 60.0);
        let reference = run_study(&path, &dir.join("ref"), StudyOptions::default(), |_| {}).expect("the uninterrupted study");
        let spec = StudySpec::load(&path).expect("the study file");
        assert!(!resume_dir(&dir.join("ref"), &spec).exists(), "a finished study keeps no resume state");

        // A budget of 1 ns stops each run after its first step and saves its state there.
        let out = dir.join("out");
        dambreak_study(&dir, "resume", 0.05, 1e-9);
        let stopped = run_study(&path, &out, StudyOptions::default(), |_| {}).expect("the stopped study");
        assert!(stopped.iter().all(|r| matches!(r.outcome, Outcome::Stopped { step: 1, .. })));
        let saved = resume_dir(&out, &spec);
        assert!(saved.join("run_1.state").exists() && saved.join("run_2.state").exists());

        // Without --resume the saved state is not overwritten.
        dambreak_study(&dir, "resume", 0.05, 60.0);
        let e = run_study(&path, &out, StudyOptions::default(), |_| {}).expect_err("a refusal").to_string();
        assert!(e.contains("--resume") && e.contains("resume.resume"), "{e}");

        // A changed study is not continued from another's state.
        let text = std::fs::read_to_string(&path).expect("the study file");
        std::fs::write(&path, text.replace("sample_every = 0.005", "sample_every = 0.01")).expect("the changed study");
        let e = run_study(&path, &out, StudyOptions { resume: true }, |_| {}).expect_err("a mismatch").to_string();
        assert!(e.contains("run_1.state") && e.contains("different run"), "{e}");
        std::fs::write(&path, &text).expect("the study file");

        // Resumed with the full budget, each run continues from its first step to the same end.
        let resumed = run_study(&path, &out, StudyOptions { resume: true }, |_| {}).expect("the resumed study");
        assert_eq!(resumed.len(), reference.len());
        for (a, b) in reference.iter().zip(&resumed) {
            assert_eq!(a.outcome.class(), b.outcome.class());
            assert_eq!((a.steps, a.sim_time, a.particles), (b.steps, b.sim_time, b.particles));
            assert!(a.series.len() > 5, "{} samples", a.series.len());
            // Bit for bit (the series holds NaN where the experiment has no data).
            let bits = |r: &RunRecord| -> Vec<u64> { r.series.iter().flat_map(|(t, v)| std::iter::once(t).chain(v)).map(|x| x.to_bits()).collect() };
            assert_eq!(bits(a), bits(b), "the sampled series");
            let m = |r: &RunRecord| -> Vec<(String, u64)> { r.metrics.iter().map(|(n, v)| (n.clone(), v.to_bits())).collect() };
            assert_eq!(m(a), m(b), "the error measures");
        }
        assert!(!saved.exists(), "the finished study removed its resume state");
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn a_peek_reads_a_study_part_way_without_running_it() {
        let dir = std::env::temp_dir().join(format!("pumpsph-peek-study-{}", std::process::id()));
        let path = dambreak_study(&dir, "peek", 0.05, 60.0);
        let out = dir.join("out");
        let e = peek_study(&path, &out).expect_err("nothing saved yet").to_string();
        assert!(e.contains("peek.resume") && e.contains("no saved state"), "{e}");

        // A budget of 1 ns stops each run after its first step and saves its state there: the
        // peek restores each state and measures it as the stopped run measured itself.
        dambreak_study(&dir, "peek", 0.05, 1e-9);
        let stopped = run_study(&path, &out, StudyOptions::default(), |_| {}).expect("the stopped study");
        let (at, peeked) = peek_study(&path, &out).expect("the peek");
        assert_eq!(at, resume_dir(&out, &StudySpec::load(&path).expect("the study file")));
        assert_eq!(peeked.len(), 2);
        let bits = |r: &RunRecord| -> Vec<u64> {
            let series = r.series.iter().flat_map(|(t, v)| std::iter::once(t).chain(v));
            series.chain(r.metrics.iter().map(|(_, v)| v)).map(|x| x.to_bits()).collect()
        };
        for (a, b) in stopped.iter().zip(&peeked) {
            assert_eq!((&a.labels, a.particles, a.steps, a.sim_time), (&b.labels, b.particles, b.steps, b.sim_time));
            assert!(!b.metrics.is_empty() && !b.series.is_empty());
            assert_eq!(bits(a), bits(b), "the series and measures of {:?}", b.labels);
            let d = b.outcome.detail();
            assert!(b.outcome.class() == "stopped" && d.contains("in progress") && d.contains("ETA"), "{d}");
            assert!(!d.contains("another build"), "{d}");
        }
        let csv = std::fs::read_to_string(at.join("peek.csv")).expect("the peek's table");
        assert_eq!(csv.matches(",stopped,").count(), 2, "{csv}");

        // Resumed with the full budget and stopped as its first run ends: the peek reads that
        // run's record and the second run's state, and the state still resumes (peeking ran
        // nothing and changed nothing).
        dambreak_study(&dir, "peek", 0.05, 60.0);
        let cut = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            run_study(&path, &out, StudyOptions { resume: true }, |p| {
                if let Progress::Done { index: 1, .. } = p {
                    panic!("study stopped by the test");
                }
            })
        }));
        assert!(cut.is_err(), "the test's stop did not happen");
        let (_, peeked) = peek_study(&path, &out).expect("the second peek");
        assert!(peeked[0].sim_time >= 0.05 && peeked[0].outcome.class() != "stopped", "{:?}", peeked[0].outcome);
        assert_eq!((peeked[1].steps, peeked[1].outcome.class()), (1, "stopped"));

        // A study file changed since is read all the same, and the peek says so.
        let text = std::fs::read_to_string(&path).expect("the study file");
        std::fs::write(&path, text.replace("sample_every = 0.005", "sample_every = 0.01")).expect("the changed study");
        let (_, peeked) = peek_study(&path, &out).expect("a peek of another build's state");
        assert!(peeked.iter().all(|r| r.outcome.detail().contains("another build")), "{:?}", peeked[0].outcome);
        std::fs::write(&path, &text).expect("the study file");
        let done = run_study(&path, &out, StudyOptions { resume: true }, |_| {}).expect("the resumed study");
        assert!(done.iter().all(|r| r.sim_time >= 0.05 && r.outcome.class() != "stopped"));
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn a_finished_run_reads_back_from_its_resume_file() {
        let dir = std::env::temp_dir().join(format!("pumpsph-resume-done-{}", std::process::id()));
        let r = RunResume::new(&dir, 3, 0xfeed, 600.0, true);
        let rec = RunRecord {
            labels: vec!["dp 0.01".into(), "AV".into()],
            dp: None,
            particles: 1234,
            steps: 56,
            sim_time: 0.25,
            wall_s: 7.5,
            particle_steps_per_second: 9.25e3,
            metrics: vec![("force_n".into(), 0.5), ("velocity_n".into(), f64::NAN)],
            outcome: Outcome::Degraded(vec!["density noise 2 %".into()]),
            series: vec![(0.0, [1.0, f64::NAN, 3.0, 0.0, 0.0, 0.0]), (0.005, [4.0, 5.0, -6.0, 0.0, 0.0, 0.0])],
            series_columns: &["force_x_n", "probe_u_m_s", "experiment_force_x_n"],
        };
        r.save_done(&rec).expect("written");
        let back = r.load_done(rec.series_columns).expect("read").expect("present");
        assert_eq!((&back.labels, back.dp, back.particles, back.steps), (&rec.labels, None, 1234, 56));
        assert_eq!((back.sim_time, back.wall_s, back.particle_steps_per_second), (0.25, 7.5, 9.25e3));
        assert_eq!(back.outcome, rec.outcome);
        assert_eq!(back.metrics[0], rec.metrics[0]);
        assert!(back.metrics[1].1.is_nan() && back.series[0].1[1].is_nan());
        assert_eq!(back.series[1], rec.series[1]);
        // Another run's fingerprint, or a damaged file, is an error naming the file.
        let other = RunResume::new(&dir, 3, 0xbeef, 600.0, true);
        let e = other.load_done(&[]).expect_err("a mismatch").to_string();
        assert!(e.contains("run_3.done") && e.contains("different run"), "{e}");
        let mut bytes = std::fs::read(&r.done).expect("the file");
        bytes[40] ^= 1;
        std::fs::write(&r.done, bytes).expect("damaged");
        let e = r.load_done(&[]).expect_err("corrupt").to_string();
        assert!(e.contains("checksum"), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn budgets_and_intervals_must_be_positive() {
        let dir = std::env::temp_dir().join(format!("pumpsph-bad-budget-{}", std::process::id()));
        for (end, budget, field) in [(0.01, 0.0, "study.max_wall_s"), (0.01, -5.0, "study.max_wall_s"), (-1.0, 60.0, "study.end_time")] {
            let path = dambreak_study(&dir, "bad", end, budget);
            let e = StudySpec::load(&path).expect_err("a bad value").to_string();
            assert!(e.contains(field) && e.contains("bad.toml") && e.contains("above 0"), "{e}");
        }
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn a_study_stopped_part_way_keeps_the_runs_that_finished() {
        let dir = std::env::temp_dir().join(format!("pumpsph-partial-study-{}", std::process::id()));
        let path = dambreak_study(&dir, "partial", 0.01, 60.0);
        let out = dir.join("out");
        // Stop the study as its second run ends, before that run is written.
        let stopped = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            run_study(&path, &out, StudyOptions::default(), |p| {
                if let Progress::Done { index: 2, .. } = p {
                    panic!("study stopped by the test");
                }
            })
        }));
        assert!(stopped.is_err(), "the test's stop did not happen");
        let csv = std::fs::read_to_string(out.join("partial.csv")).expect("the first run's table");
        assert_eq!(csv.lines().count(), 2, "a header and the first run:\n{csv}");
        assert!(csv.lines().nth(1).is_some_and(|row| row.contains("first")), "{csv}");
        let md = std::fs::read_to_string(out.join("partial.md")).expect("the first run's markdown");
        assert!(md.contains("| first |") && !md.contains("second"), "{md}");
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn a_study_of_a_scene_with_a_mesh_beside_it_finishes_with_its_charts() {
        // The scene and its mesh in one directory, the study in another, neither the working
        // directory: the mesh path is the scene's (the charts once resolved it from ".").
        let dir = std::env::temp_dir().join(format!("pumpsph-mesh-study-{}", std::process::id()));
        let (scenes, studies) = (dir.join("scenes"), dir.join("studies"));
        std::fs::create_dir_all(&scenes).expect("a temporary directory");
        std::fs::create_dir_all(&studies).expect("a temporary directory");
        // The mesh tests' unit cube as ASCII STL, placed by the part as a 4 cm cube outside
        // the tank.
        let stl = pumpsph_geometry::mesh::TriMesh::cuboid([0.0; 3], [1.0; 3]).to_ascii_stl("cube");
        std::fs::write(scenes.join("cube.stl"), stl).expect("the mesh");
        let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../launch_configs/validation/still_water_3d.toml");
        let text = std::fs::read_to_string(&base).expect("the base scene").replacen(
            "[[fluid]]",
            "[[bodies]]\nname = \"cube\"\nmotion = \"fixed\"\nparts = [{ kind = \"mesh\", path = \"cube.stl\", scale = 0.04, translate = [0.24, 0.24, 0.0] }]\n\n[[fluid]]",
            1,
        );
        std::fs::write(scenes.join("tank.toml"), text).expect("the scene");
        let study = "[study]\nname = \"mesh\"\nscene = \"../scenes/tank.toml\"\ndescription = \"one step\"\nend_time = 0.0005\n\
                     sample_every = 0.0005\nmax_wall_s = 60.0\n[case]\nkind = \"none\"\n\
                     [[axes]]\nname = \"run\"\nvalues = [{ label = \"only\", set = {} }]\n";
        let path = studies.join("mesh.toml");
        std::fs::write(&path, study).expect("the study file");
        let out = dir.join("out");
        let records = run_study(&path, &out, StudyOptions::default(), |_| {}).expect("the study, charts included");
        assert_eq!(records.len(), 1);
        assert!(records[0].particles > 0 && records[0].steps > 0, "{:?}", records[0].outcome);
        assert!(out.join("mesh_stability.svg").exists(), "the charts were drawn");
        let spec = StudySpec::load(&path).expect("the study file");
        assert!(!resume_dir(&out, &spec).exists(), "a finished study keeps no resume state");
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn a_study_whose_case_cannot_score_its_scene_fails_before_any_run() {
        let dir = std::env::temp_dir().join(format!("pumpsph-check-study-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("a temporary directory");
        let configs = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../launch_configs/validation");
        let wet = configs.join("wet_dambreak_2d.toml");
        let dry = configs.join("dambreak_2d.toml");
        // (scene, case, what the error must name): a window past the study's end, a pump case
        // on a scene without sections, a column case on a scene without the column.
        let cases = [
            (&wet, "kind = \"wet_dambreak2d\"\ngate_x = 0.4\nh0 = 0.3\nh1 = 0.01\nwindow = [0.05, 9.0]", "case.window"),
            (&dry, "kind = \"pump\"\nsuction = \"suction\"\ndischarge = \"discharge\"\nshaft = \"impeller\"\nwindow = [0.0, 0.1]", "no section named \"suction\""),
            (&dry, "kind = \"yeh_petroff\"\nbody = \"column\"", "no body named \"column\""),
        ];
        for (scene, case, named) in cases {
            let study = format!(
                "[study]\nname = \"check\"\nscene = '{}'\nend_time = 0.2\nmax_wall_s = 60.0\n[case]\n{case}\n\
                 [[axes]]\nname = \"run\"\nvalues = [{{ label = \"only\", set = {{}} }}]\n",
                scene.display()
            );
            let path = dir.join("check.toml");
            std::fs::write(&path, study).expect("the study file");
            let e = check_study(&path).expect_err("a case the scene cannot serve").to_string();
            assert!(e.contains(named) && e.contains("study `check`") && e.contains("[only]"), "{e}");
            let out = dir.join("out");
            let e = run_study(&path, &out, StudyOptions::default(), |_| {}).expect_err("no run starts").to_string();
            assert!(e.contains(named), "{e}");
            assert!(!out.join("check.csv").exists(), "no run was recorded");
        }
        std::fs::remove_dir_all(&dir).ok();
    }
}
