//! 2D dam break: surge-front reference tables and Ritter's dry-bed front speed.
//!
//! # Normalisation (one convention for every table)
//! All loaders return `(T*, Z)` with
//!
//! ```text
//! T* = t sqrt(2 g / a)      Z = x_front / a
//! ```
//! where `a` is the initial column **width** (base), the column height is `n^2 a` (n^2 = 2 in
//! every table here), and `x_front` is measured from the back wall. This is Martin & Moyce's
//! own `T = n t sqrt(g/a)` for n^2 = 2 and the convention PySPH uses for both Martin & Moyce
//! and Koshizuka & Oka. Conversion per table (see `data/case3_2d_dambreak/README.md`):
//!
//! | source | file columns | conversion |
//! |---|---|---|
//! | PySPH Martin & Moyce a = 1.125 in, 2.25 in | `T = t sqrt(2g/a)`, `Z = x/a` | none |
//! | PySPH Koshizuka & Oka exp / MPS | `T = t sqrt(2g/L)`, `Z = x/L` | none |
//! | DualSPHysics Koshizuka & Oka | `t` [s], `x` [m] for L = 1 m, H = 2 m | `T* = t sqrt(2 g)`, g = 9.81 |
//! | TrixiParticles Martin & Moyce | time axis ~ `t sqrt(g/a)`, `Z = x/a` | `T* = sqrt(2) t_raw` (*uncertain*) |
//!
//! The TrixiParticles axis is *inferred*: against PySPH's tables of the same figure its
//! time values are smaller by 1.29-1.51 (mean about sqrt 2), consistent with `t sqrt(g/a)`.
//! Its provenance is unverified; do not use it for pass/fail (see
//! [`SurgeFrontSource::is_primary`]).
//!
//! References: J.C. Martin & W.J. Moyce (1952), Phil. Trans. R. Soc. Lond. A 244:312-324,
//! doi:10.1098/rsta.1952.0006; S. Koshizuka & Y. Oka (1996), Nucl. Sci. Eng. 123:421-434;
//! A. Ritter (1892), Z. Ver. Deutsch. Ing. 36:947-954.

use std::path::Path;

use super::timeseries::{parse_two_columns, read_two_columns, ReadError};

/// The gravity (m/s^2) DualSPHysics's Koshizuka & Oka table was made with, to make its
/// dimensional time dimensionless (9.81, not standard gravity).
pub const G_DUALSPHYSICS_TABLE: f64 = 9.81;

/// One surge-front table in `data/case3_2d_dambreak/`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SurgeFrontSource {
    /// Martin & Moyce (1952) experiment, n^2 = 2, a = 1.125 in (PySPH digitisation).
    MartinMoyceA1125,
    /// Martin & Moyce (1952) experiment, n^2 = 2, a = 2.25 in (PySPH digitisation).
    MartinMoyceA225,
    /// Koshizuka & Oka (1996) experiment (PySPH digitisation).
    KoshizukaOkaExperiment,
    /// Koshizuka & Oka (1996) MPS *simulation* (a numerical, not experimental, reference).
    KoshizukaOkaMps,
    /// Koshizuka & Oka (1996) experiment as shipped by DualSPHysics, rescaled to L = 1 m.
    DualSphysicsKoshizukaOka,
    /// Martin & Moyce as shipped by TrixiParticles.jl (time axis inferred; see module docs).
    TrixiMartinMoyce,
}

impl SurgeFrontSource {
    /// Every table.
    pub const ALL: [SurgeFrontSource; 6] = [
        SurgeFrontSource::MartinMoyceA1125,
        SurgeFrontSource::MartinMoyceA225,
        SurgeFrontSource::KoshizukaOkaExperiment,
        SurgeFrontSource::KoshizukaOkaMps,
        SurgeFrontSource::DualSphysicsKoshizukaOka,
        SurgeFrontSource::TrixiMartinMoyce,
    ];

    /// The table as shipped in this crate's `data/` folder (embedded at build time, so an
    /// installed binary needs no data directory).
    pub fn embedded(self) -> &'static [u8] {
        match self {
            SurgeFrontSource::MartinMoyceA1125 => include_bytes!("../../data/case3_2d_dambreak/martin_moyce_n2_2_a1.125in.txt"),
            SurgeFrontSource::MartinMoyceA225 => include_bytes!("../../data/case3_2d_dambreak/martin_moyce_n2_2_a2.25in.txt"),
            SurgeFrontSource::KoshizukaOkaExperiment => include_bytes!("../../data/case3_2d_dambreak/koshizuka_oka1996_exp.txt"),
            SurgeFrontSource::KoshizukaOkaMps => include_bytes!("../../data/case3_2d_dambreak/koshizuka_oka1996_mps.txt"),
            SurgeFrontSource::DualSphysicsKoshizukaOka => {
                include_bytes!("../../data/case3_2d_dambreak/dualsphysics_EXP_X-DamTipPosition_Koshizula_Oka1996.txt")
            }
            SurgeFrontSource::TrixiMartinMoyce => include_bytes!("../../data/case3_2d_dambreak/trixiparticles_exp_surge_front.csv"),
        }
    }

    /// Path relative to `solver/validation/data/`.
    pub fn relative_path(self) -> &'static str {
        match self {
            SurgeFrontSource::MartinMoyceA1125 => {
                "case3_2d_dambreak/martin_moyce_n2_2_a1.125in.txt"
            }
            SurgeFrontSource::MartinMoyceA225 => "case3_2d_dambreak/martin_moyce_n2_2_a2.25in.txt",
            SurgeFrontSource::KoshizukaOkaExperiment => {
                "case3_2d_dambreak/koshizuka_oka1996_exp.txt"
            }
            SurgeFrontSource::KoshizukaOkaMps => "case3_2d_dambreak/koshizuka_oka1996_mps.txt",
            SurgeFrontSource::DualSphysicsKoshizukaOka => {
                "case3_2d_dambreak/dualsphysics_EXP_X-DamTipPosition_Koshizula_Oka1996.txt"
            }
            SurgeFrontSource::TrixiMartinMoyce => {
                "case3_2d_dambreak/trixiparticles_exp_surge_front.csv"
            }
        }
    }

    /// Whether the table is a measurement (false for the MPS simulation).
    pub fn is_experiment(self) -> bool {
        !matches!(self, SurgeFrontSource::KoshizukaOkaMps)
    }

    /// Tables suitable for pass/fail checks: experiments with a verified normalisation
    /// (excludes the MPS simulation and the TrixiParticles table with its inferred axis).
    pub fn is_primary(self) -> bool {
        self.is_experiment() && !matches!(self, SurgeFrontSource::TrixiMartinMoyce)
    }

    /// Convert one raw file row to `(T*, Z)` (see the module table).
    pub fn convert_row(self, raw: (f64, f64)) -> (f64, f64) {
        let (c0, c1) = raw;
        match self {
            SurgeFrontSource::DualSphysicsKoshizukaOka => {
                // L = 1 m: T* = t sqrt(2 g / L), Z = x / L
                (
                    dimensionless_time(c0, 1.0, G_DUALSPHYSICS_TABLE),
                    dimensionless_front(c1, 1.0),
                )
            }
            SurgeFrontSource::TrixiMartinMoyce => (std::f64::consts::SQRT_2 * c0, c1),
            _ => (c0, c1),
        }
    }
}

/// `T* = t sqrt(2 g / a)` for time `t` [s], column width `a` [m], gravity `g` [m/s^2].
pub fn dimensionless_time(t: f64, a: f64, g: f64) -> f64 {
    t * (2.0 * g / a).sqrt()
}

/// Inverse of [`dimensionless_time`]: `t = T* sqrt(a / (2 g))` [s].
pub fn dimensional_time(t_star: f64, a: f64, g: f64) -> f64 {
    t_star * (a / (2.0 * g)).sqrt()
}

/// `Z = x_front / a` (x from the back wall, `a` = initial column width).
pub fn dimensionless_front(x_front: f64, a: f64) -> f64 {
    x_front / a
}

/// Ritter (1892) dry-bed dam-break front speed `2 sqrt(g H)` [m/s] for reservoir depth `H`.
/// Shallow-water theory; it over-predicts the early-time front of real collapses.
pub fn ritter_front_speed(g: f64, h: f64) -> f64 {
    2.0 * (g * h).sqrt()
}

/// Ritter front in the common normalisation for a column of height `n2 * a`:
/// `x = a + 2 sqrt(g n^2 a) t`  =>  `Z = 1 + sqrt(2 n^2) T*` (n^2 = 2: `Z = 1 + 2 T*`).
pub fn ritter_front_position_star(t_star: f64, n2: f64) -> f64 {
    1.0 + (2.0 * n2).sqrt() * t_star
}

/// Load a surge-front table from `path` and convert it to `(T*, Z)`.
pub fn load_surge_front(
    path: impl AsRef<Path>,
    source: SurgeFrontSource,
) -> Result<Vec<(f64, f64)>, ReadError> {
    Ok(read_two_columns(path)?
        .into_iter()
        .map(|r| source.convert_row(r))
        .collect())
}

/// Load `source` from its embedded copy, converted to `(T*, Z)`.
pub fn load_surge_front_embedded(source: SurgeFrontSource) -> Result<Vec<(f64, f64)>, ReadError> {
    let name = format!("pumpsph-validation data/{}", source.relative_path());
    Ok(parse_two_columns(&String::from_utf8_lossy(source.embedded()), &name)?.into_iter().map(|r| source.convert_row(r)).collect())
}

/// Load `source` from a data directory laid out as this crate's `data/`, or from the embedded
/// copy when `data_dir` is `None`.
pub fn load_surge_front_from(data_dir: Option<&Path>, source: SurgeFrontSource) -> Result<Vec<(f64, f64)>, ReadError> {
    match data_dir {
        Some(d) => load_surge_front_from_dir(d, source),
        None => load_surge_front_embedded(source),
    }
}

/// Load `source` from a data directory laid out as this crate's `data/`.
pub fn load_surge_front_from_dir(
    data_dir: impl AsRef<Path>,
    source: SurgeFrontSource,
) -> Result<Vec<(f64, f64)>, ReadError> {
    load_surge_front(data_dir.as_ref().join(source.relative_path()), source)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::reference::error_measures::interp_series;

    fn load(s: SurgeFrontSource) -> Vec<(f64, f64)> {
        let embedded = load_surge_front_embedded(s).unwrap_or_else(|e| panic!("{e}"));
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("data");
        assert_eq!(embedded, load_surge_front_from_dir(dir, s).unwrap_or_else(|e| panic!("{e}")), "embedded copy of {s:?}");
        embedded
    }

    #[test]
    fn all_tables_load_with_expected_row_counts_and_are_monotone() {
        let expected = [10, 15, 9, 18, 15, 10];
        for (s, n) in SurgeFrontSource::ALL.iter().zip(expected) {
            let rows = load(*s);
            assert_eq!(rows.len(), n, "{s:?}");
            for w in rows.windows(2) {
                assert!(
                    w[1].0 > w[0].0 && w[1].1 >= w[0].1,
                    "{s:?} not monotone at {w:?}"
                );
            }
            assert!(rows[0].1 >= 0.99, "{s:?} front starts behind the column");
        }
    }

    #[test]
    fn known_values_after_conversion() {
        let mm = load(SurgeFrontSource::MartinMoyceA1125);
        assert_eq!(mm[0], (0.849, 1.245));
        let ds = load(SurgeFrontSource::DualSphysicsKoshizukaOka);
        // 0.092031603 s * sqrt(2 * 9.81) = 0.4077
        assert!((ds[0].0 - 0.092031603 * (19.62f64).sqrt()).abs() < 1e-12);
        assert!((ds[0].1 - 1.128).abs() < 1e-12);
        let tr = load(SurgeFrontSource::TrixiMartinMoyce);
        assert!((tr[0].0 - 0.43012 * 2f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn converted_tables_agree_with_pysph_within_digitisation_scatter() {
        // DualSPHysics' rescaled K&O vs PySPH's K&O digitisation of the same experiment.
        let ko = load(SurgeFrontSource::KoshizukaOkaExperiment);
        let ds = load(SurgeFrontSource::DualSphysicsKoshizukaOka);
        let mut used = 0;
        for &(t, z) in &ds {
            if let Some(zr) = interp_series(&ko, t) {
                assert!((z - zr).abs() < 0.35, "T*={t}: {z} vs {zr}");
                used += 1;
            }
        }
        assert!(used >= 10);
        // Trixi, converted with sqrt(2), vs PySPH Martin & Moyce (2.25 in covers its range).
        let mm = load(SurgeFrontSource::MartinMoyceA225);
        let tr = load(SurgeFrontSource::TrixiMartinMoyce);
        for &(t, z) in &tr {
            if let Some(zr) = interp_series(&mm, t) {
                assert!((z - zr).abs() < 0.3, "T*={t}: {z} vs {zr}");
            }
        }
        // Without the sqrt(2) factor the Trixi table would be far off at late times.
        let (t_last, z_last) = *tr.last().unwrap();
        let z_wrong = interp_series(&mm, t_last / 2f64.sqrt()).unwrap();
        assert!((z_last - z_wrong).abs() > 0.5);
    }

    #[test]
    fn ritter_bounds_the_experiments_from_above() {
        for s in SurgeFrontSource::ALL
            .into_iter()
            .filter(|s| s.is_experiment())
        {
            for (t, z) in load(s) {
                assert!(ritter_front_position_star(t, 2.0) >= z, "{s:?} at T*={t}");
            }
        }
    }

    #[test]
    fn normalisation_helpers_are_consistent() {
        let (a, g) = (0.057, 9.81);
        let ts = dimensionless_time(0.3, a, g);
        assert!((dimensional_time(ts, a, g) - 0.3).abs() < 1e-15);
        assert!((ritter_front_speed(9.81, 0.3) - 2.0 * (2.943f64).sqrt()).abs() < 1e-12);
        // Ritter in T*: x = a + 2 sqrt(g 2a) t  <=>  Z = 1 + 2 T* for n^2 = 2.
        let t = 0.1;
        let x = a + ritter_front_speed(g, 2.0 * a) * t;
        let z = ritter_front_position_star(dimensionless_time(t, a, g), 2.0);
        assert!((dimensionless_front(x, a) - z).abs() < 1e-12);
    }

    #[test]
    fn missing_file_is_an_error() {
        assert!(
            load_surge_front("/nonexistent/x.txt", SurgeFrontSource::MartinMoyceA1125).is_err()
        );
    }
}
