//! Yeh & Petroff (University of Washington) 3D dam break on a tall square column: reference
//! records in `data/case1_yeh_petroff/` and the constants needed to compare with them.
//!
//! Records (all digitised from published figures, see that folder's README.md):
//! - force: total horizontal force `Fx` [N] on the column vs `t` [s], **time origin = gate
//!   release** (compare with simulated time directly);
//! - velocity: horizontal velocity `u` [m/s] at the probe [`VELOCITY_PROBE_M`] vs `t` [s],
//!   **time origin = bore arrival at the probe** (the record starts at t ~ 0 with u ~ 2.1 m/s).
//!   PySPH aligns it by shifting simulated time by `-`[`PYSPH_VELOCITY_TIME_SHIFT_S`].
//!
//! Experiment cited through Gomez-Gesteira & Dalrymple (2004), J. Waterway Port Coastal Ocean
//! Eng. 130(2):63-69 and Raad & Bidoae (2005), J. Comput. Phys. 203:668-699 (Figs. 17, 18).

use std::path::Path;

use super::timeseries::{parse_two_columns, read_two_columns, ReadError};

/// PySPH's shift of simulated time before comparing with the velocity record [s]:
/// `t_compare = t_sim - 0.238` (pysph/examples/db_3d_yeh.py).
pub const PYSPH_VELOCITY_TIME_SHIFT_S: f64 = 0.238;

/// Velocity probe (x, y, z) [m] of Gomez-Gesteira & Dalrymple (2004) and DualSPHysics, origin
/// at the bottom corner behind the water column: 0.146 m upstream of the column face.
pub const VELOCITY_PROBE_M: [f64; 3] = [0.754, 0.31, 0.026];

/// One record in `data/case1_yeh_petroff/`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum YehPetroffSource {
    /// PySPH digitisation of Raad & Bidoae (2005) Fig. 18: `t` [s], `Fx` [N]; 329 rows.
    PysphForce,
    /// PySPH digitisation of Raad & Bidoae (2005) Fig. 17: `t` [s], `u` [m/s]; 144 rows.
    PysphVelocity,
    /// ANUGA `for_exp.txt`, sorted by time: `t` [s], `Fx` [N]; 416 rows.
    AnugaForceSorted,
}

impl YehPetroffSource {
    /// Path relative to `solver/validation/data/`.
    pub fn relative_path(self) -> &'static str {
        match self {
            YehPetroffSource::PysphForce => "case1_yeh_petroff/pysph_yeh_petroff_force.txt",
            YehPetroffSource::PysphVelocity => "case1_yeh_petroff/pysph_yeh_petroff_velocity.txt",
            YehPetroffSource::AnugaForceSorted => {
                "case1_yeh_petroff/anuga_for_exp_force_sorted.txt"
            }
        }
    }

    /// The record as shipped in this crate's `data/` folder (embedded at build time).
    pub fn embedded(self) -> &'static [u8] {
        match self {
            YehPetroffSource::PysphForce => include_bytes!("../../data/case1_yeh_petroff/pysph_yeh_petroff_force.txt"),
            YehPetroffSource::PysphVelocity => include_bytes!("../../data/case1_yeh_petroff/pysph_yeh_petroff_velocity.txt"),
            YehPetroffSource::AnugaForceSorted => include_bytes!("../../data/case1_yeh_petroff/anuga_for_exp_force_sorted.txt"),
        }
    }

    /// Load the record from its embedded copy.
    pub fn load(self) -> Result<Vec<(f64, f64)>, ReadError> {
        parse_two_columns(&String::from_utf8_lossy(self.embedded()), &format!("pumpsph-validation data/{}", self.relative_path()))
    }

    /// Load the record from a data directory laid out as this crate's `data/`, or from the
    /// embedded copy when `data_dir` is `None`.
    pub fn load_from(self, data_dir: Option<&Path>) -> Result<Vec<(f64, f64)>, ReadError> {
        match data_dir {
            Some(d) => self.load_from_dir(d),
            None => self.load(),
        }
    }

    /// Load the record from a data directory laid out as this crate's `data/`.
    pub fn load_from_dir(self, data_dir: impl AsRef<Path>) -> Result<Vec<(f64, f64)>, ReadError> {
        read_two_columns(data_dir.as_ref().join(self.relative_path()))
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::reference::error_measures::n_m_measures;

    fn load(s: YehPetroffSource) -> Vec<(f64, f64)> {
        let embedded = s.load().unwrap_or_else(|e| panic!("{e}"));
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("data");
        assert_eq!(embedded, s.load_from_dir(dir).unwrap_or_else(|e| panic!("{e}")), "embedded copy of {s:?}");
        embedded
    }

    fn peak(rows: &[(f64, f64)]) -> (f64, f64) {
        rows.iter()
            .copied()
            .fold((0.0, f64::MIN), |a, r| if r.1 > a.1 { r } else { a })
    }

    #[test]
    fn pysph_force_has_33n_peak_near_0_40s_and_reflected_minimum() {
        let f = load(YehPetroffSource::PysphForce);
        assert_eq!(f.len(), 329);
        let (tp, fp) = peak(&f);
        assert!(
            (fp - 33.125).abs() < 1e-9 && (tp - 0.396).abs() < 1e-9,
            "{tp} {fp}"
        );
        let (tm, fm) = f
            .iter()
            .copied()
            .fold((0.0, f64::MAX), |a, r| if r.1 < a.1 { r } else { a });
        assert!(
            (1.4..1.7).contains(&tm) && (-12.5..-10.5).contains(&fm),
            "{tm} {fm}"
        );
        assert!(
            f.windows(2).all(|w| w[1].0 >= w[0].0),
            "force record sorted by time"
        );
    }

    #[test]
    fn velocity_record_starts_at_bore_arrival() {
        let v = load(YehPetroffSource::PysphVelocity);
        assert_eq!(v.len(), 144);
        assert!(
            v[0].0 < 0.02 && v[0].1 > 2.0,
            "record starts with the bore: {:?}",
            v[0]
        );
        let (_, umax) = peak(&v);
        assert!((umax - 2.211).abs() < 1e-9);
        assert!(v.last().unwrap().0 > 1.3);
    }

    #[test]
    fn anuga_force_matches_pysph_force_as_two_digitisations_of_one_figure() {
        let a = load(YehPetroffSource::AnugaForceSorted);
        assert_eq!(a.len(), 416);
        assert!(a.windows(2).all(|w| w[1].0 >= w[0].0));
        let (tp, fp) = peak(&a);
        assert!(
            (0.38..0.42).contains(&tp) && (fp - 33.3).abs() < 1e-9,
            "{tp} {fp}"
        );
        let s = n_m_measures(&a, &load(YehPetroffSource::PysphForce)).unwrap();
        // Both digitise Raad & Bidoae Fig. 18 (PySPH has 329, ANUGA 416 points).
        assert!(s.samples_used > 300, "{s:?}");
        // Measured: N = 0.143, M = 1.003 over 328 samples.
        assert!(s.n < 0.2 && s.n > 0.05 && (s.m - 1.0).abs() < 0.02, "{s:?}");
    }
}
