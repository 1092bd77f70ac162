//! Resuming a study: the state of an unfinished run and the records of finished ones, kept in
//! `<out>/<name>.resume/` so that a study stopped part way (a killed job, a reboot, the end of
//! a shift) continues where it was with `study --resume` instead of starting again.
//!
//! Per run `i` (1-based, in the study's order):
//! - `run_<i>.state`: written every `study.checkpoint_wall_s` of wall time while the run goes
//!   and when the wall budget stops it: the solver checkpoint, the evaluator's samples and the
//!   run's counters (particle-steps, wall seconds, largest compression, next sample time);
//! - `run_<i>.done`: the run's record, written when it ends (completed, degraded or failed).
//!
//! Both start with a fingerprint of what the run computes (its resolved scene table, the case,
//! the classification thresholds, end time and sampling, the solver version) combined with a
//! hash of the executable, so a changed study or another build is not resumed from another's
//! state; both end with an FNV-1a checksum. The directory
//! is removed when the whole study has finished. Floats are stored as their bits, so a resumed
//! run continues bit for bit. `study --peek` reads both kinds whatever their fingerprint (it
//! continues nothing) and states a mismatch.

use std::path::{Path, PathBuf};

use super::cases::SERIES_WIDTH;
use super::execute::{Outcome, RunRecord};
use super::spec::StudySpec;
use pumpsph_core::error::{Result, SolverError};
use pumpsph_core::io::checkpoint::{fnv1a, Reader};

const MAGIC: &[u8; 13] = b"PUMPSPH-STUDY";
const VERSION: u32 = 1;
const KIND_STATE: u8 = 1;
const KIND_DONE: u8 = 2;

/// Little-endian encoder.
#[derive(Default)]
pub(crate) struct Enc(pub(crate) Vec<u8>);

impl Enc {
    pub(crate) fn u64(&mut self, v: u64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    pub(crate) fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }
    pub(crate) fn bytes(&mut self, b: &[u8]) {
        self.u64(b.len() as u64);
        self.0.extend_from_slice(b);
    }
    pub(crate) fn str(&mut self, s: &str) {
        self.bytes(s.as_bytes());
    }
    pub(crate) fn f64s(&mut self, v: &[f64]) {
        self.u64(v.len() as u64);
        for x in v {
            self.f64(*x);
        }
    }
    pub(crate) fn named(&mut self, v: &[(String, f64)]) {
        self.u64(v.len() as u64);
        for (n, x) in v {
            self.str(n);
            self.f64(*x);
        }
    }
    /// A case's sampled series: (time, values) rows.
    pub(crate) fn series(&mut self, v: &[(f64, [f64; SERIES_WIDTH])]) {
        self.u64(v.len() as u64);
        for (t, row) in v {
            self.f64(*t);
            row.iter().for_each(|x| self.f64(*x));
        }
    }
}

/// Decoder over a file's bytes; errors name the file.
pub(crate) struct Dec<'a>(Reader<'a>);

impl<'a> Dec<'a> {
    fn new(bytes: &'a [u8], path: &'a Path) -> Self {
        Dec(Reader::new(bytes, path))
    }
    pub(crate) fn err(&self, reason: impl Into<String>) -> SolverError {
        self.0.err(reason)
    }
    fn done(&self) -> Result<()> {
        if self.0.remaining() == 0 { Ok(()) } else { Err(self.err("trailing bytes")) }
    }
    pub(crate) fn u64(&mut self) -> Result<u64> {
        let mut a = [0u8; 8];
        a.copy_from_slice(self.0.take(8)?);
        Ok(u64::from_le_bytes(a))
    }
    pub(crate) fn f64(&mut self) -> Result<f64> {
        self.u64().map(f64::from_bits)
    }
    /// A length that must fit in what is left of the file at `min_size` bytes per element.
    pub(crate) fn len(&mut self, min_size: usize) -> Result<usize> {
        let n = self.u64()?;
        if n.saturating_mul(min_size.max(1) as u64) > self.0.remaining() as u64 {
            return Err(self.err(format!("a length of {n} at byte {} overruns the file", self.0.position())));
        }
        Ok(n as usize)
    }
    pub(crate) fn bytes(&mut self) -> Result<&'a [u8]> {
        self.0.block()
    }
    pub(crate) fn str(&mut self) -> Result<String> {
        let b = self.bytes()?;
        String::from_utf8(b.to_vec()).map_err(|_| self.err("a text field is not UTF-8"))
    }
    pub(crate) fn f64s(&mut self) -> Result<Vec<f64>> {
        let n = self.len(8)?;
        (0..n).map(|_| self.f64()).collect()
    }
    pub(crate) fn named(&mut self) -> Result<Vec<(String, f64)>> {
        let n = self.len(16)?;
        (0..n).map(|_| Ok((self.str()?, self.f64()?))).collect()
    }
    /// What [`Enc::series`] wrote.
    pub(crate) fn series(&mut self) -> Result<Vec<(f64, [f64; SERIES_WIDTH])>> {
        let n = self.len(8 * (1 + SERIES_WIDTH))?;
        (0..n)
            .map(|_| {
                let t = self.f64()?;
                let mut row = [0.0; SERIES_WIDTH];
                for x in &mut row {
                    *x = self.f64()?;
                }
                Ok((t, row))
            })
            .collect()
    }
}

/// The counters of a run in progress, besides the solver and the evaluator.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Counters {
    /// Particles at the start.
    pub particles: u64,
    /// Particle-steps so far.
    pub p_steps: f64,
    /// Wall seconds of the time loop so far, over every session.
    pub wall_s: f64,
    /// Largest 99th-percentile compression seen at the samples.
    pub max_compression: f64,
    /// Simulated time of the next sample (s).
    pub next_sample: f64,
}

/// A run in progress as its state file holds it.
pub(crate) struct SavedRun {
    pub counters: Counters,
    /// The evaluator's state ([`super::cases::Evaluator::save_state`]).
    pub eval: Vec<u8>,
    /// The solver checkpoint.
    pub checkpoint: Vec<u8>,
}

/// Where one run of a study keeps its resume files.
#[derive(Clone, Debug)]
pub struct RunResume {
    /// `run_<i>.state`.
    pub state: PathBuf,
    /// `run_<i>.done`.
    pub done: PathBuf,
    /// What the run computes (see the module documentation).
    pub fingerprint: u64,
    /// Wall seconds between two state files.
    pub every_wall_s: f64,
    /// Continue from the files found (`--resume`); otherwise they are ignored and replaced.
    pub restore: bool,
}

/// The result of removing `path`, where its being absent already counts as done.
pub(crate) fn missing_is_ok(r: std::io::Result<()>, path: &Path) -> Result<()> {
    match r {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(SolverError::io(path, e)),
        _ => Ok(()),
    }
}

/// The resume directory of a study written to `out`.
pub fn resume_dir(out: &Path, spec: &StudySpec) -> PathBuf {
    out.join(format!("{}.resume", spec.study.name))
}

/// The fingerprint of one run: its resolved scene table and what the study measures.
pub(crate) fn fingerprint(spec: &StudySpec, scene_table: &toml::Table) -> u64 {
    let mut text = toml::to_string(scene_table).unwrap_or_default();
    let what = (&spec.case, &spec.classify, spec.study.end_time, spec.study.sample_every);
    text.push_str(&serde_json::to_string(&what).unwrap_or_default());
    text.push_str(pumpsph_core::VERSION);
    fnv1a(text.as_bytes())
}

impl RunResume {
    /// The files of run `index` (1-based) in `dir`.
    pub fn new(dir: &Path, index: usize, fingerprint: u64, every_wall_s: f64, restore: bool) -> Self {
        Self {
            state: dir.join(format!("run_{index}.state")),
            done: dir.join(format!("run_{index}.done")),
            fingerprint,
            every_wall_s,
            restore,
        }
    }

    fn write(&self, path: &Path, kind: u8, body: &[u8]) -> Result<()> {
        let mut e = Enc::default();
        e.0.extend_from_slice(MAGIC);
        e.0.extend_from_slice(&VERSION.to_le_bytes());
        e.0.push(kind);
        e.u64(self.fingerprint);
        e.0.extend_from_slice(body);
        let h = fnv1a(&e.0);
        e.u64(h);
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir).map_err(|err| SolverError::io(dir, err))?;
        }
        let tmp = path.with_extension("tmp");
        std::fs::write(&tmp, &e.0).map_err(|err| SolverError::io(&tmp, err))?;
        std::fs::rename(&tmp, path).map_err(|err| SolverError::io(path, err))
    }

    /// The body of `path` after its header, checked, and whether its fingerprint is this run's;
    /// None when the file does not exist. A different fingerprint is an error when `strict`
    /// (to continue a run), accepted otherwise (to read a study's state without continuing it).
    fn read_any(&self, path: &Path, kind: u8, strict: bool) -> Result<Option<(Vec<u8>, bool)>> {
        let bytes = match std::fs::read(path) {
            Ok(b) => b,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(SolverError::io(path, e)),
        };
        if bytes.len() < MAGIC.len() + 8 || &bytes[..MAGIC.len()] != MAGIC {
            return Err(SolverError::Checkpoint { path: path.to_path_buf(), reason: "not a pumpsph study resume file".into() });
        }
        let (body, tail) = bytes.split_at(bytes.len() - 8);
        let mut d = Dec::new(body, path);
        if fnv1a(body).to_le_bytes() != tail {
            return Err(d.err("checksum mismatch: the file is corrupt or truncated"));
        }
        d.0.take(MAGIC.len())?;
        let version = d.0.u32()?;
        let found = d.0.take(1)?[0];
        if version != VERSION || found != kind {
            return Err(d.err(format!("format version {version} kind {found}, this build reads version {VERSION} kind {kind}")));
        }
        let same = d.u64()? == self.fingerprint;
        if !same && strict {
            return Err(d.err(format!(
                "written for a different run (the study's scene, overrides, case, thresholds, end time or sampling, or the \
                 study executable, changed since); remove {} to start the study afresh",
                path.parent().map_or_else(String::new, |p| p.display().to_string())
            )));
        }
        Ok(Some((body[d.0.position()..].to_vec(), same)))
    }

    /// Save a run in progress: its counters, the evaluator's state and the solver checkpoint.
    pub(crate) fn save_state(&self, c: &Counters, eval: &[u8], checkpoint: &[u8]) -> Result<()> {
        let mut e = Enc::default();
        e.u64(c.particles);
        e.f64(c.p_steps);
        e.f64(c.wall_s);
        e.f64(c.max_compression);
        e.f64(c.next_sample);
        e.bytes(eval);
        e.bytes(checkpoint);
        self.write(&self.state, KIND_STATE, &e.0)
    }

    /// A saved run in progress.
    pub(crate) fn load_state(&self) -> Result<Option<SavedRun>> {
        Ok(self.peek_state(true)?.map(|(s, _)| s))
    }

    /// A saved run in progress and whether it was saved for this run by this build; unless
    /// `strict`, read whatever fingerprint it has.
    pub(crate) fn peek_state(&self, strict: bool) -> Result<Option<(SavedRun, bool)>> {
        let Some((body, same)) = self.read_any(&self.state, KIND_STATE, strict)? else { return Ok(None) };
        let mut d = Dec::new(&body, &self.state);
        let c = Counters { particles: d.u64()?, p_steps: d.f64()?, wall_s: d.f64()?, max_compression: d.f64()?, next_sample: d.f64()? };
        let eval = d.bytes()?.to_vec();
        let ck = d.bytes()?.to_vec();
        d.done()?;
        Ok(Some((SavedRun { counters: c, eval, checkpoint: ck }, same)))
    }

    /// A decoder over evaluator-state bytes read from this run's state file.
    pub(crate) fn decoder<'a>(&'a self, bytes: &'a [u8]) -> Dec<'a> {
        Dec::new(bytes, &self.state)
    }

    /// Save a finished run's record and drop its state file.
    pub(crate) fn save_done(&self, r: &RunRecord) -> Result<()> {
        let mut e = Enc::default();
        e.u64(r.labels.len() as u64);
        for l in &r.labels {
            e.str(l);
        }
        e.f64(r.dp.unwrap_or(f64::NAN));
        e.u64(r.particles as u64);
        e.u64(r.steps);
        e.f64(r.sim_time);
        e.f64(r.wall_s);
        e.f64(r.particle_steps_per_second);
        e.named(&r.metrics);
        match &r.outcome {
            Outcome::Completed => e.u64(0),
            Outcome::Degraded(reasons) => {
                e.u64(1);
                e.u64(reasons.len() as u64);
                for s in reasons {
                    e.str(s);
                }
            }
            Outcome::Failed { time, step, reason } | Outcome::Stopped { time, step, reason } => {
                e.u64(if matches!(r.outcome, Outcome::Failed { .. }) { 2 } else { 3 });
                e.f64(*time);
                e.u64(*step);
                e.str(reason);
            }
        }
        e.series(&r.series);
        self.write(&self.done, KIND_DONE, &e.0)?;
        missing_is_ok(std::fs::remove_file(&self.state), &self.state)
    }

    /// A finished run's record; `columns` names its series (the case's).
    pub(crate) fn load_done(&self, columns: &'static [&'static str]) -> Result<Option<RunRecord>> {
        Ok(self.peek_done(columns, true)?.map(|(r, _)| r))
    }

    /// [`RunResume::load_done`] with whether the record was saved for this run by this build;
    /// unless `strict`, read whatever fingerprint it has.
    pub(crate) fn peek_done(&self, columns: &'static [&'static str], strict: bool) -> Result<Option<(RunRecord, bool)>> {
        let Some((body, same)) = self.read_any(&self.done, KIND_DONE, strict)? else { return Ok(None) };
        let mut d = Dec::new(&body, &self.done);
        let n = d.len(8)?;
        let labels = (0..n).map(|_| d.str()).collect::<Result<Vec<_>>>()?;
        let dp = Some(d.f64()?).filter(|x| !x.is_nan());
        let particles = d.u64()? as usize;
        let steps = d.u64()?;
        let sim_time = d.f64()?;
        let wall_s = d.f64()?;
        let particle_steps_per_second = d.f64()?;
        let metrics = d.named()?;
        let outcome = match d.u64()? {
            0 => Outcome::Completed,
            1 => {
                let n = d.len(8)?;
                Outcome::Degraded((0..n).map(|_| d.str()).collect::<Result<Vec<_>>>()?)
            }
            k @ (2 | 3) => {
                let (time, step, reason) = (d.f64()?, d.u64()?, d.str()?);
                if k == 2 {
                    Outcome::Failed { time, step, reason }
                } else {
                    Outcome::Stopped { time, step, reason }
                }
            }
            k => return Err(d.err(format!("unknown outcome {k}"))),
        };
        let series = d.series()?;
        d.done()?;
        let series_columns = if series.is_empty() { &[][..] } else { columns };
        Ok(Some((RunRecord { labels, dp, particles, steps, sim_time, wall_s, particle_steps_per_second, metrics, outcome, series, series_columns }, same)))
    }
}
