//! Closed-form reference solutions, validation-data loaders and error measures used by the
//! validation tests (see `solver/validation/data/VALIDATION_REFERENCES.md`).

pub mod dambreak;
pub mod error_measures;
pub mod hydrostatic;
pub mod poiseuille_couette;
pub mod stoker;
pub mod timeseries;
pub mod yeh_petroff;

pub use dambreak::{
    dimensional_time, dimensionless_front, dimensionless_time, load_surge_front,
    load_surge_front_from_dir, ritter_front_position_star, ritter_front_speed, SurgeFrontSource,
};
pub use error_measures::{
    first_crossing_time, interp_linear, interp_series, l2_relative_error, n_m_from_pairs,
    n_m_measures, shift_time, MeasureError, NmScore,
};
pub use hydrostatic::{
    hydrostatic_density_tait, hydrostatic_density_tait_exact, hydrostatic_pressure,
    tait_b_coefficient, tait_density_from_pressure, tait_pressure,
};
pub use poiseuille_couette::{
    couette_startup, couette_startup_converged, couette_steady, poiseuille_startup,
    poiseuille_startup_converged, poiseuille_steady, poiseuille_steady_max, poiseuille_steady_mean,
};
pub use stoker::Stoker;
pub use timeseries::{parse_two_columns, read_two_columns, ReadError};
pub use yeh_petroff::{YehPetroffSource, PYSPH_VELOCITY_TIME_SHIFT_S, VELOCITY_PROBE_M};
