//! The study file: base scene, axes of variants, validation case, classification thresholds.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::cases::Case;
use pumpsph_core::error::{Result, SolverError};

/// A whole study file.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudySpec {
    /// `[study]`.
    pub study: StudyMeta,
    /// The validation case whose error measures are computed.
    pub case: Case,
    /// Thresholds for "degraded".
    #[serde(default)]
    pub classify: ClassifySpec,
    /// Axes; the runs are their Cartesian product (the first axis varies slowest).
    #[serde(default)]
    pub axes: Vec<AxisSpec>,
    /// Directory of the study file; not part of the file.
    #[serde(skip)]
    pub base_dir: PathBuf,
}

/// `[study]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudyMeta {
    /// Name (output file stem).
    pub name: String,
    /// Base scene, relative to the study file.
    pub scene: PathBuf,
    /// What the study shows.
    #[serde(default)]
    pub description: String,
    /// Simulated end time (s); default the scene's.
    #[serde(default)]
    pub end_time: Option<f64>,
    /// Wall-clock budget per run (s): a run still going after it is stopped and classified
    /// "stopped" (the budget, not the method, ended it); default 3600.
    #[serde(default = "default_budget")]
    pub max_wall_s: f64,
    /// Sampling interval of the case's time series (s, simulated); default 0.005.
    #[serde(default = "default_sample")]
    pub sample_every: f64,
    /// Wall seconds between two saves of a running variant's state, from which `study
    /// --resume` continues a study that was stopped part way; default 600.
    #[serde(default = "default_checkpoint_wall")]
    pub checkpoint_wall_s: f64,
    /// Overrides of the scene applied to every run before its axes' (dotted paths, as in an
    /// axis value's `set`): what the whole study changes in the scene it starts from.
    #[serde(default)]
    pub set: toml::Table,
}

fn default_budget() -> f64 {
    3600.0
}
fn default_sample() -> f64 {
    0.005
}
fn default_checkpoint_wall() -> f64 {
    600.0
}

/// One axis of the matrix.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisSpec {
    /// Axis name (a column of the results).
    pub name: String,
    /// The values along it.
    pub values: Vec<AxisValue>,
}

/// One value of an axis: a label and the scene fields it sets.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisValue {
    /// Label in tables and charts.
    pub label: String,
    /// Scene fields to set, by dotted path (`"numerics.dp" = 0.005`,
    /// `"physics.viscosity" = { model = "laminar", nu = 1e-6, sps = true }`, array elements by
    /// index: `"bodies.1.profile.rpm"`).
    #[serde(default)]
    pub set: toml::Table,
    /// Resolution value for the error-against-resolution chart (m); default `numerics.dp` if
    /// this value sets it.
    #[serde(default)]
    pub dp: Option<f64>,
}

/// When a completed run counts as degraded.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClassifySpec {
    /// Largest acceptable 99th percentile of the particle-scale density noise
    /// `|rho_a - <rho>_a| / rho0` (smooth variations such as hydrostatic compression cancel);
    /// default 0.01.
    #[serde(default = "default_density")]
    pub density_error_max: f64,
    /// Largest acceptable 99th percentile of |rho/rho0 - 1| (default 0.03): beyond it the flow
    /// is no longer weakly compressible (sound speed too low for the flow).
    #[serde(default = "default_compress")]
    pub compression_max: f64,
    /// Largest acceptable pressure noise at the first probe: rms of the second difference of
    /// the sampled pressure over rho0 g H_ref, H_ref = speed_ref^2 / g (default 0.05).
    #[serde(default = "default_noise")]
    pub pressure_noise_max: f64,
    /// Any fluid particle lost counts as degraded (default true).
    #[serde(default = "yes")]
    pub lost_particles_degrade: bool,
}

fn default_density() -> f64 {
    0.01
}
fn default_compress() -> f64 {
    0.03
}
fn default_noise() -> f64 {
    0.05
}
fn yes() -> bool {
    true
}

impl Default for ClassifySpec {
    fn default() -> Self {
        Self {
            density_error_max: default_density(),
            compression_max: default_compress(),
            pressure_noise_max: default_noise(),
            lost_particles_degrade: true,
        }
    }
}

impl StudySpec {
    /// Read a study file. A file whose `[study]` names another in `extends` (a path relative
    /// to it) is that study with this file's tables merged over it: a table merges key by
    /// key (`[case]` changes single fields, or, naming another `kind`, replaces the base's
    /// case; `study.set` adds or replaces the base's overrides one dotted path at a time, each
    /// path's value whole, paths below it included), any other value, `axes` included,
    /// replaces the base's. The base's scene path is taken relative to the base's own file.
    pub fn load(path: &Path) -> Result<StudySpec> {
        let (table, chain, text) = load_extended(path, 0)?;
        let syntax = |message: String| SolverError::SceneSyntax { file: path.display().to_string(), message };
        let mut s: StudySpec = if chain.is_empty() {
            // Parsed from the text, so that an error shows its line and column.
            toml::from_str(&text).map_err(|e| syntax(e.to_string()))?
        } else {
            let bases = chain.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", ");
            StudySpec::deserialize(toml::Value::Table(table)).map_err(|e| syntax(format!("{e} (in this file merged over {bases})")))?
        };
        s.base_dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        if s.axes.iter().any(|a| a.values.is_empty()) {
            return Err(SolverError::SceneValue {
                file: path.display().to_string(),
                field: "axes.values".into(),
                value: "[]".into(),
                allowed: "every axis needs at least one value".into(),
            });
        }
        let positive = [
            ("study.max_wall_s", Some(s.study.max_wall_s)),
            ("study.sample_every", Some(s.study.sample_every)),
            ("study.checkpoint_wall_s", Some(s.study.checkpoint_wall_s)),
            ("study.end_time", s.study.end_time),
        ];
        if let Some((field, v)) = positive.iter().find_map(|(f, v)| v.filter(|x| !(x.is_finite() && *x > 0.0)).map(|x| (f, x))) {
            return Err(SolverError::SceneValue {
                file: path.display().to_string(),
                field: (*field).into(),
                value: v.to_string(),
                allowed: "a finite number of seconds above 0".into(),
            });
        }
        if let Case::WetDambreak2d { toe_depth: Some(d), .. } = &s.case {
            if !(d.is_finite() && *d > 0.0) {
                return Err(SolverError::SceneValue {
                    file: path.display().to_string(),
                    field: "case.toe_depth".into(),
                    value: d.to_string(),
                    allowed: "a finite depth in metres above 0".into(),
                });
            }
        }
        if let Case::Pump { euler: Some(e), .. } = &s.case {
            if let Some((field, v, allowed)) = e.violation() {
                return Err(SolverError::SceneValue {
                    file: path.display().to_string(),
                    field: format!("case.euler.{field}"),
                    value: v.to_string(),
                    allowed,
                });
            }
        }
        Ok(s)
    }

    /// The variants: for each, the labels along the axes and the merged overrides.
    pub fn variants(&self) -> Vec<(Vec<String>, toml::Table, Option<f64>)> {
        let base_dp = self.study.set.get("numerics.dp").and_then(|x| x.as_float());
        let mut out: Vec<(Vec<String>, toml::Table, Option<f64>)> = vec![(Vec::new(), self.study.set.clone(), base_dp)];
        for axis in &self.axes {
            let mut next = Vec::new();
            for (labels, set, dp) in &out {
                for v in &axis.values {
                    let mut l = labels.clone();
                    l.push(v.label.clone());
                    let mut s = set.clone();
                    for (k, val) in &v.set {
                        s.insert(k.clone(), val.clone());
                    }
                    let vdp = v.dp.or_else(|| v.set.get("numerics.dp").and_then(|x| x.as_float())).or(*dp);
                    next.push((l, s, vdp));
                }
            }
            out = next;
        }
        out
    }
}

/// Longest chain of `extends` a study file may start.
const MAX_EXTENDS: usize = 8;

/// A study file's table with its `extends` chain merged in (see [`StudySpec::load`]), the
/// files of that chain (empty when the file extends none) and the file's own text.
fn load_extended(path: &Path, depth: usize) -> Result<(toml::Table, Vec<PathBuf>, String)> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| SolverError::io(path, e))?;
    let mut table: toml::Table = toml::from_str(&text).map_err(|e| SolverError::SceneSyntax { file: file.clone(), message: e.to_string() })?;
    let Some(study) = table.get_mut("study").and_then(toml::Value::as_table_mut) else { return Ok((table, Vec::new(), text)) };
    let Some(base) = study.remove("extends") else { return Ok((table, Vec::new(), text)) };
    let bad = |value: String, allowed: String| SolverError::SceneValue { file: file.clone(), field: "study.extends".into(), value, allowed };
    let Some(rel) = base.as_str().map(PathBuf::from) else {
        return Err(bad(base.to_string(), "the path of another study file, relative to this one".into()));
    };
    if depth >= MAX_EXTENDS {
        return Err(bad(rel.display().to_string(), format!("at most {MAX_EXTENDS} files in a chain of extends (is it a loop?)")));
    }
    let dir = path.parent().unwrap_or(Path::new(""));
    let base_path = dir.join(&rel);
    let (mut merged, mut chain, _) = load_extended(&base_path, depth + 1)?;
    chain.insert(0, base_path);
    // The base's scene path is relative to the base's file: make it relative to this one.
    let base_dir = rel.parent().unwrap_or(Path::new(""));
    if let Some(scene) = merged.get_mut("study").and_then(|s| s.get_mut("scene")) {
        if let Some(p) = scene.as_str().map(PathBuf::from).filter(|p| p.is_relative()) {
            *scene = toml::Value::String(base_dir.join(p).display().to_string());
        }
    }
    // A case of another kind replaces the base's whole: none of its fields would apply.
    let kind = |t: &toml::Table| t.get("case").and_then(|c| c.get("kind")).cloned();
    if kind(&table).is_some_and(|k| Some(k) != kind(&merged)) {
        merged.remove("case");
    }
    merge_tables(&mut merged, table);
    Ok((merged, chain, text))
}

/// Merge `over` into `base`: tables key by key, any other value replaced. The overrides of a
/// `set` table merge one level deep: each dotted path's value replaces the base's whole,
/// paths below it included (a viscosity model set as a table must not keep the base model's
/// fields).
fn merge_tables(base: &mut toml::Table, over: toml::Table) {
    for (k, v) in over {
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) if k == "set" => {
                for (path, value) in o {
                    // The base's paths below this one would refine the value that replaces it.
                    let below = format!("{path}.");
                    b.retain(|p, _| !p.starts_with(&below));
                    b.insert(path, value);
                }
            }
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge_tables(b, o),
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

/// Set dotted-path fields in a parsed scene table.
pub fn apply_overrides(table: &mut toml::Table, set: &toml::Table, file: &str) -> Result<()> {
    for (path, value) in set {
        let parts: Vec<&str> = path.split('.').collect();
        let mut root = toml::Value::Table(std::mem::take(table));
        let res = set_path(&mut root, &parts, value);
        if let toml::Value::Table(t) = root {
            *table = t;
        }
        res.map_err(|why| SolverError::SceneValue {
            file: file.to_string(),
            field: path.clone(),
            value: value.to_string(),
            allowed: why,
        })?;
    }
    Ok(())
}

fn set_path(node: &mut toml::Value, parts: &[&str], value: &toml::Value) -> std::result::Result<(), String> {
    let Some((first, rest)) = parts.split_first() else {
        *node = value.clone();
        return Ok(());
    };
    match node {
        toml::Value::Table(t) => {
            if rest.is_empty() {
                t.insert((*first).to_string(), value.clone());
                return Ok(());
            }
            let child = t.entry((*first).to_string()).or_insert_with(|| toml::Value::Table(toml::Table::new()));
            set_path(child, rest, value)
        }
        toml::Value::Array(a) => {
            let idx: usize = first.parse().map_err(|_| "array elements are addressed by index".to_string())?;
            let len = a.len();
            // One past the end appends a whole element (a study adds a body or a probe).
            if idx == len && rest.is_empty() {
                a.push(value.clone());
                return Ok(());
            }
            let slot = a.get_mut(idx).ok_or_else(|| format!("index {idx} out of range (length {len})"))?;
            set_path(slot, rest, value)
        }
        _ => Err("the path runs through a value that is neither a table nor an array".into()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overrides_reach_tables_and_array_elements() {
        let mut t: toml::Table = toml::from_str("[numerics]\ndp = 1.0\n[[bodies]]\nname = \"a\"\n[[bodies]]\nname = \"b\"\n").expect("toml");
        let set: toml::Table = toml::from_str("\"numerics.dp\" = 0.5\n\"bodies.1.name\" = \"c\"\n\"physics.viscosity\" = { model = \"laminar\", nu = 1e-6 }\n").expect("toml");
        apply_overrides(&mut t, &set, "x.toml").expect("apply");
        assert_eq!(t["numerics"]["dp"].as_float(), Some(0.5));
        assert_eq!(t["bodies"][1]["name"].as_str(), Some("c"));
        assert_eq!(t["physics"]["viscosity"]["model"].as_str(), Some("laminar"));
        let add: toml::Table = toml::from_str("\"bodies.2\" = { name = \"d\" }").expect("toml");
        apply_overrides(&mut t, &add, "x.toml").expect("append");
        assert_eq!(t["bodies"].as_array().map(Vec::len), Some(3));
        assert_eq!(t["bodies"][2]["name"].as_str(), Some("d"));
        let gap: toml::Table = toml::from_str("\"bodies.4\" = { name = \"e\" }").expect("toml");
        assert!(apply_overrides(&mut t, &gap, "x.toml").is_err(), "only one past the end appends");
        let bad: toml::Table = toml::from_str("\"bodies.7.name\" = \"z\"").expect("toml");
        let e = apply_overrides(&mut t, &bad, "x.toml").expect_err("out of range");
        assert!(e.to_string().contains("bodies.7.name"), "{e}");
    }

    #[test]
    fn the_study_wide_set_reaches_every_run_and_axes_override_it() {
        let text = "[study]\nname = \"x\"\nscene = \"s.toml\"\nset = { \"numerics.dp\" = 0.02, \"bodies.0.layers\" = 2 }\n\
                    [case]\nkind = \"none\"\n[[axes]]\nname = \"a\"\n\
                    values = [{ label = \"p\", set = {} }, { label = \"q\", set = { \"numerics.dp\" = 0.01 } }]\n";
        let spec: StudySpec = toml::from_str(text).expect("study");
        let v = spec.variants();
        assert_eq!(v.len(), 2);
        assert!(v.iter().all(|(_, set, _)| set.get("bodies.0.layers").and_then(|x| x.as_integer()) == Some(2)));
        assert_eq!((v[0].2, v[1].2), (Some(0.02), Some(0.01)), "the axis's dp replaces the study's");
        assert_eq!(v[1].1["numerics.dp"].as_float(), Some(0.01));
    }

    #[test]
    fn pump_case_euler_geometry_is_range_checked() {
        let dir = std::env::temp_dir().join(format!("pumpsph-study-euler-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        let text = |beta: f64| {
            format!(
                "[study]\nname = \"x\"\nscene = \"s.toml\"\n[case]\nkind = \"pump\"\nsuction = \"in\"\ndischarge = \"out\"\nshaft = \"imp\"\n\
                 window = [0.1, 0.2]\neuler = {{ d2 = 0.319, b = 0.019, beta2_deg = {beta} }}\n[[axes]]\nname = \"a\"\nvalues = [{{ label = \"x\", set = {{}} }}]\n"
            )
        };
        let path = dir.join("study.toml");
        std::fs::write(&path, text(22.0)).expect("write");
        StudySpec::load(&path).expect("a valid pump study loads");
        std::fs::write(&path, text(190.0)).expect("write");
        let e = StudySpec::load(&path).expect_err("beta2 of 190 degrees");
        assert!(e.to_string().contains("case.euler.beta2_deg") && e.to_string().contains("190"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_study_extends_another_with_its_own_tables_merged_over() {
        let dir = std::env::temp_dir().join(format!("pumpsph-study-extends-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("sub")).expect("dir");
        let base = "[study]\nname = \"base\"\nscene = \"scenes/s.toml\"\nend_time = 2.0\n\
                    set = { \"numerics.dp\" = 0.02, \"physics.viscosity\" = { model = \"laminar\", nu = 1e-6, sps = true }, \"physics.viscosity.nu\" = 2e-6 }\n\
                    [case]\nkind = \"pump\"\nsuction = \"in\"\ndischarge = \"out\"\nshaft = \"imp\"\nwindow = [1.0, 2.0]\n\
                    [[axes]]\nname = \"a\"\nvalues = [{ label = \"p\", set = {} }, { label = \"q\", set = {} }]\n";
        std::fs::write(dir.join("base.toml"), base).expect("write");
        let child = "[study]\nname = \"child\"\nextends = \"../base.toml\"\n\
                     set = { \"physics.viscosity\" = { model = \"artificial\", alpha = 0.1 }, \"bodies.0.layers\" = 2 }\n\
                     [case]\nwindow = [1.5, 2.0]\n[[axes]]\nname = \"b\"\nvalues = [{ label = \"r\", set = {} }]\n";
        let path = dir.join("sub/child.toml");
        std::fs::write(&path, child).expect("write");
        let s = StudySpec::load(&path).expect("the extended study");
        assert_eq!(s.study.name, "child");
        assert_eq!(s.study.end_time, Some(2.0), "kept from the base");
        assert_eq!(s.base_dir.join(&s.study.scene), dir.join("sub/../scenes/s.toml"), "the base's scene, relative to the base");
        assert_eq!(s.study.set["numerics.dp"].as_float(), Some(0.02));
        assert_eq!(s.study.set["bodies.0.layers"].as_integer(), Some(2));
        let visc = s.study.set["physics.viscosity"].as_table().expect("a table");
        assert_eq!((visc.len(), visc["model"].as_str()), (2, Some("artificial")), "a path's value is replaced whole: {visc:?}");
        assert!(matches!(&s.case, Case::Pump { window, shaft, .. } if *window == [1.5, 2.0] && shaft == "imp"), "{:?}", s.case);
        assert_eq!(s.axes.len(), 1, "the axes are replaced");
        assert!(!s.study.set.contains_key("physics.viscosity.nu"), "a path below a replaced one goes with it");
        assert_eq!(s.variants().len(), 1);
        // A case of another kind replaces the base's (no pump field is left over to refuse).
        std::fs::write(dir.join("other.toml"), "[study]\nname = \"o\"\nextends = \"base.toml\"\n[case]\nkind = \"yeh_petroff\"\nbody = \"column\"\n").expect("write");
        let o = StudySpec::load(&dir.join("other.toml")).expect("a case of another kind");
        assert!(matches!(&o.case, Case::YehPetroff { body, .. } if body == "column"), "{:?}", o.case);
        // A field the merged study does not know names the base it was merged over.
        std::fs::write(dir.join("bad.toml"), "[study]\nname = \"b\"\nextends = \"base.toml\"\ncolour = 1\n").expect("write");
        let e = StudySpec::load(&dir.join("bad.toml")).expect_err("an unknown field").to_string();
        assert!(e.contains("colour") && e.contains("bad.toml") && e.contains("base.toml"), "{e}");
        // A loop is refused with the file and field named.
        std::fs::write(dir.join("loop.toml"), "[study]\nname = \"l\"\nextends = \"loop.toml\"\n").expect("write");
        let e = StudySpec::load(&dir.join("loop.toml")).expect_err("a loop").to_string();
        assert!(e.contains("study.extends") && e.contains("loop.toml"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
