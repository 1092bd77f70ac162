//! # pumpsph-validation
//!
//! The validation lab: analytic solutions and experimental records ([`reference`], with the
//! reference data embedded from `data/`), the error measures the cases are scored by, and the
//! study runner ([`study`]: matrices of scene variants, case evaluators, resumable runs,
//! tables and charts).

pub mod chart_font;
pub mod reference;
pub mod study;
