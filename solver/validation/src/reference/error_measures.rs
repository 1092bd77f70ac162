//! Error measures for comparing simulated series with reference (experimental) series.
//!
//! The validation paper (Pirkhalili, Rostami & Dehghan Manshadi 2023, J. Modeling in
//! Engineering 21(73):119-133; see `docs/method.md`) scores a time series over its `ne`
//! experimental samples with
//!
//! ```text
//! N = sqrt( sum_i (sim_i - exp_i)^2 / sum_i exp_i^2 )    (ideal 0)
//! M = sqrt( sum_i sim_i^2          / sum_i exp_i^2 )    (ideal 1)
//! ```
//!
//! Here `sim_i` is the simulated series linearly interpolated at the experimental sample time
//! `t_i`; only samples with `t_i` inside the simulated time range are used (no extrapolation)
//! and the number used is reported.

use std::fmt;

/// Why an error measure could not be computed.
#[derive(Debug, Clone, PartialEq)]
pub enum MeasureError {
    /// An input slice was empty.
    Empty,
    /// Two slices that must pair up have different lengths.
    LengthMismatch { left: usize, right: usize },
    /// The (simulated) abscissae are not non-decreasing; `index` is the first offending one.
    NotSorted { index: usize },
    /// A NaN or infinite value was found.
    NonFinite,
    /// No reference sample lies inside the simulated time range.
    NoOverlap,
    /// `sum exp_i^2 == 0`: the relative measure is undefined.
    ZeroReference,
}

impl fmt::Display for MeasureError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MeasureError::Empty => write!(f, "empty input"),
            MeasureError::LengthMismatch { left, right } => {
                write!(f, "length mismatch: {left} vs {right}")
            }
            MeasureError::NotSorted { index } => {
                write!(f, "abscissae not non-decreasing at index {index}")
            }
            MeasureError::NonFinite => write!(f, "non-finite value in input"),
            MeasureError::NoOverlap => write!(f, "no reference sample inside the simulated range"),
            MeasureError::ZeroReference => write!(f, "reference has zero norm"),
        }
    }
}

impl std::error::Error for MeasureError {}

/// Result of [`n_m_measures`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NmScore {
    /// `N = sqrt(sum (sim-exp)^2 / sum exp^2)`, ideal 0.
    pub n: f64,
    /// `M = sqrt(sum sim^2 / sum exp^2)`, ideal 1.
    pub m: f64,
    /// Experimental samples inside the simulated time range (the `ne` actually used).
    pub samples_used: usize,
    /// All experimental samples given.
    pub samples_total: usize,
}

fn check_sorted(xs: &[f64]) -> Result<(), MeasureError> {
    if xs.iter().any(|v| !v.is_finite()) {
        return Err(MeasureError::NonFinite);
    }
    match xs.windows(2).position(|w| w[1] < w[0]) {
        Some(i) => Err(MeasureError::NotSorted { index: i + 1 }),
        None => Ok(()),
    }
}

/// Linear interpolation of `(xs, ys)` at `x`.
///
/// `xs` must be non-decreasing (repeated abscissae, common in digitised data, are allowed: at a
/// repeated knot the first value is returned). Returns `None` if the slices are empty, of
/// different length, contain non-finite values, are unsorted, or `x` lies outside
/// `[xs[0], xs[last]]` (no extrapolation).
pub fn interp_linear(xs: &[f64], ys: &[f64], x: f64) -> Option<f64> {
    if xs.is_empty() || xs.len() != ys.len() || !x.is_finite() {
        return None;
    }
    if check_sorted(xs).is_err() || ys.iter().any(|v| !v.is_finite()) {
        return None;
    }
    interp_sorted(xs, ys, x)
}

/// Interpolation on already-validated data.
fn interp_sorted(xs: &[f64], ys: &[f64], x: f64) -> Option<f64> {
    let last = xs.len() - 1;
    if x < xs[0] || x > xs[last] {
        return None;
    }
    let i = xs.partition_point(|v| *v < x); // first index with xs[i] >= x
    if xs[i] == x {
        return Some(ys[i]);
    }
    // here xs[i-1] < x < xs[i]
    let (x0, x1, y0, y1) = (xs[i - 1], xs[i], ys[i - 1], ys[i]);
    Some(y0 + (x - x0) / (x1 - x0) * (y1 - y0))
}

/// [`interp_linear`] for a series of `(t, value)` pairs sorted by `t`.
pub fn interp_series(series: &[(f64, f64)], t: f64) -> Option<f64> {
    let (ts, vs): (Vec<f64>, Vec<f64>) = series.iter().copied().unzip();
    interp_linear(&ts, &vs, t)
}

/// Paper's N and M for already paired samples (`sim[i]` belongs to `exp[i]`).
pub fn n_m_from_pairs(sim: &[f64], exp: &[f64]) -> Result<(f64, f64), MeasureError> {
    if sim.is_empty() || exp.is_empty() {
        return Err(MeasureError::Empty);
    }
    if sim.len() != exp.len() {
        return Err(MeasureError::LengthMismatch {
            left: sim.len(),
            right: exp.len(),
        });
    }
    if sim.iter().chain(exp).any(|v| !v.is_finite()) {
        return Err(MeasureError::NonFinite);
    }
    let see: f64 = exp.iter().map(|e| e * e).sum();
    if see == 0.0 {
        return Err(MeasureError::ZeroReference);
    }
    let sdd: f64 = sim.iter().zip(exp).map(|(s, e)| (s - e) * (s - e)).sum();
    let sss: f64 = sim.iter().map(|s| s * s).sum();
    Ok(((sdd / see).sqrt(), (sss / see).sqrt()))
}

/// Paper's N and M of a simulated series against an experimental one.
///
/// `sim` is `(t, value)` sorted by `t` (non-decreasing); `exp` is `(t, value)` in any order
/// (digitised records may be unsorted). The simulated series is linearly interpolated at every
/// experimental time inside `[sim.t_first, sim.t_last]`; the others are skipped and counted.
/// Apply any time-origin shift to `sim` first (see [`shift_time`]).
pub fn n_m_measures(sim: &[(f64, f64)], exp: &[(f64, f64)]) -> Result<NmScore, MeasureError> {
    if sim.is_empty() || exp.is_empty() {
        return Err(MeasureError::Empty);
    }
    let (ts, vs): (Vec<f64>, Vec<f64>) = sim.iter().copied().unzip();
    check_sorted(&ts)?;
    if vs.iter().any(|v| !v.is_finite())
        || exp.iter().any(|(t, v)| !t.is_finite() || !v.is_finite())
    {
        return Err(MeasureError::NonFinite);
    }
    let mut s = Vec::with_capacity(exp.len());
    let mut e = Vec::with_capacity(exp.len());
    for &(t, ev) in exp {
        if let Some(sv) = interp_sorted(&ts, &vs, t) {
            s.push(sv);
            e.push(ev);
        }
    }
    if s.is_empty() {
        return Err(MeasureError::NoOverlap);
    }
    let (n, m) = n_m_from_pairs(&s, &e)?;
    Ok(NmScore {
        n,
        m,
        samples_used: s.len(),
        samples_total: exp.len(),
    })
}

/// Relative L2 error of a profile: `sqrt( sum (sim_i - ref_i)^2 / sum ref_i^2 )`
/// (the same value as the paper's N for paired samples).
pub fn l2_relative_error(sim: &[f64], reference: &[f64]) -> Result<f64, MeasureError> {
    n_m_from_pairs(sim, reference).map(|(n, _)| n)
}

/// Returns the series with `dt` added to every time: `(t + dt, v)`.
/// E.g. `shift_time(sim, -0.238)` reproduces PySPH's Yeh-Petroff velocity alignment.
pub fn shift_time(series: &[(f64, f64)], dt: f64) -> Vec<(f64, f64)> {
    series.iter().map(|&(t, v)| (t + dt, v)).collect()
}

/// First time at which the series reaches `threshold` from below (linear interpolation
/// between the bracketing samples), e.g. bore arrival at a velocity probe. `None` if never
/// reached or the input is empty. A series already at/above the threshold at its first sample
/// returns that sample's time.
pub fn first_crossing_time(series: &[(f64, f64)], threshold: f64) -> Option<f64> {
    let first = series.first()?;
    if first.1 >= threshold {
        return Some(first.0);
    }
    series.windows(2).find_map(|w| {
        let ((t0, v0), (t1, v1)) = (w[0], w[1]);
        (v0 < threshold && v1 >= threshold).then(|| t0 + (threshold - v0) / (v1 - v0) * (t1 - t0))
    })
}

/// N and M after aligning the rises: both series are timed where they first reach
/// `fraction` of the experiment's peak, the simulated one is moved by the difference, and the
/// measures are recomputed. Returns the lag (simulated rise minus experimental rise, s) and the
/// aligned measures; `None` if either series never rises that far. A diagnostic of how much of
/// N is timing: it is not the paper's measure.
pub fn rise_aligned_n_m(sim: &[(f64, f64)], exp: &[(f64, f64)], fraction: f64) -> Option<(f64, NmScore)> {
    let mut sorted = exp.to_vec();
    sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
    let peak = sorted.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
    let te = first_crossing_time(&sorted, fraction * peak)?;
    let ts = first_crossing_time(sim, fraction * peak)?;
    let score = n_m_measures(&shift_time(sim, te - ts), exp).ok()?;
    Some((ts - te, score))
}

/// [`n_m_measures`] over the experimental samples with `lo <= t < hi` only: which part of a
/// record the error sits in. The two windows of a split add up to the whole, `N^2 sum exp^2`
/// being additive over samples. Same errors as [`n_m_measures`] (`Empty` if the window holds
/// no experimental sample).
pub fn windowed_n_m(sim: &[(f64, f64)], exp: &[(f64, f64)], lo: f64, hi: f64) -> Result<NmScore, MeasureError> {
    let inside: Vec<(f64, f64)> = exp.iter().copied().filter(|&(t, _)| t >= lo && t < hi).collect();
    n_m_measures(sim, &inside)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn rise_alignment_recovers_a_pure_lag() {
        // A pulse 0.05 s early scores badly as it is and perfectly once aligned.
        let pulse = |t: f64| if t > 0.3 { 30.0 * (-(t - 0.3) * 4.0).exp() * (1.0 - (-(t - 0.3) * 40.0).exp()) } else { 0.0 };
        let exp: Vec<(f64, f64)> = (0..400).rev().map(|i| (i as f64 * 0.005, pulse(i as f64 * 0.005))).collect();
        let sim: Vec<(f64, f64)> = (0..4000).map(|i| (i as f64 * 0.0005, pulse(i as f64 * 0.0005 + 0.05))).collect();
        let raw = n_m_measures(&sim, &exp).unwrap();
        assert!(raw.n > 0.3, "{raw:?}");
        let (lag, s) = rise_aligned_n_m(&sim, &exp, 0.25).unwrap();
        assert!((lag + 0.05).abs() < 2e-3, "lag {lag}");
        assert!(s.n < 0.05 && (s.m - 1.0).abs() < 0.05, "{s:?}");
        // A series that never reaches a quarter of the peak has no rise.
        let flat: Vec<(f64, f64)> = sim.iter().map(|&(t, _)| (t, 1.0)).collect();
        assert!(rise_aligned_n_m(&flat, &exp, 0.25).is_none());
    }

    #[test]
    fn windows_split_the_error_where_it_is() {
        // Wrong (doubled) before 1 s, exact after: the early window carries all of N, the late
        // none, and the windows' squared sums add up to the whole record's.
        let exp: Vec<(f64, f64)> = (0..40).map(|i| (i as f64 * 0.05, 1.0 + (i as f64 * 0.2).cos())).collect();
        let sim: Vec<(f64, f64)> = exp.iter().map(|&(t, v)| (t, if t < 1.0 { 2.0 * v } else { v })).collect();
        let all = n_m_measures(&sim, &exp).unwrap();
        let early = windowed_n_m(&sim, &exp, 0.0, 1.0).unwrap();
        let late = windowed_n_m(&sim, &exp, 1.0, f64::INFINITY).unwrap();
        assert_eq!((early.samples_used, late.samples_used), (20, 20));
        assert!((early.n - 1.0).abs() < 1e-12 && (early.m - 2.0).abs() < 1e-12, "{early:?}");
        assert!(late.n.abs() < 1e-12 && (late.m - 1.0).abs() < 1e-12, "{late:?}");
        let e2 = |lo: f64, hi: f64| exp.iter().filter(|p| p.0 >= lo && p.0 < hi).map(|p| p.1 * p.1).sum::<f64>();
        let whole = all.n * all.n * e2(0.0, 9.0);
        assert!((whole - early.n * early.n * e2(0.0, 1.0) - late.n * late.n * e2(1.0, 9.0)).abs() < 1e-9);
        assert_eq!(windowed_n_m(&sim, &exp, 5.0, 6.0), Err(MeasureError::Empty));
    }

    #[test]
    fn interp_linear_hits_knots_midpoints_and_refuses_extrapolation() {
        let xs = [0.0, 1.0, 1.0, 3.0];
        let ys = [0.0, 2.0, 5.0, 9.0];
        assert_eq!(interp_linear(&xs, &ys, 0.5), Some(1.0));
        assert_eq!(interp_linear(&xs, &ys, 1.0), Some(2.0)); // first of repeated knot
        assert_eq!(interp_linear(&xs, &ys, 2.0), Some(7.0)); // from the second of the repeat
        assert_eq!(interp_linear(&xs, &ys, 3.0), Some(9.0));
        assert_eq!(interp_linear(&xs, &ys, 0.0), Some(0.0));
        assert_eq!(interp_linear(&xs, &ys, -0.1), None);
        assert_eq!(interp_linear(&xs, &ys, 3.1), None);
        assert_eq!(interp_linear(&[], &[], 0.0), None);
        assert_eq!(interp_linear(&[0.0, 1.0], &[0.0], 0.5), None);
        assert_eq!(interp_linear(&[1.0, 0.0], &[0.0, 1.0], 0.5), None);
    }

    #[test]
    fn identical_series_give_n0_m1() {
        let exp: Vec<(f64, f64)> = (0..50)
            .map(|i| (i as f64 * 0.1, (i as f64 * 0.3).sin() + 2.0))
            .collect();
        let s = n_m_measures(&exp, &exp).unwrap();
        assert!(s.n.abs() < 1e-14 && (s.m - 1.0).abs() < 1e-14);
        assert_eq!(s.samples_used, 50);
    }

    #[test]
    fn scaled_series_gives_known_n_and_m() {
        // sim = 1.5 * exp exactly -> N = 0.5, M = 1.5
        let exp: Vec<(f64, f64)> = (0..20).map(|i| (i as f64, 1.0 + i as f64)).collect();
        let sim: Vec<(f64, f64)> = exp.iter().map(|&(t, v)| (t, 1.5 * v)).collect();
        let s = n_m_measures(&sim, &exp).unwrap();
        assert!((s.n - 0.5).abs() < 1e-12, "{s:?}");
        assert!((s.m - 1.5).abs() < 1e-12, "{s:?}");
    }

    #[test]
    fn only_samples_inside_sim_range_are_used() {
        let sim = [(1.0, 2.0), (3.0, 2.0)];
        let exp = [(0.0, 1.0), (1.0, 2.0), (2.0, 2.0), (3.5, 9.0), (2.5, 2.0)];
        let s = n_m_measures(&sim, &exp).unwrap();
        assert_eq!((s.samples_used, s.samples_total), (3, 5));
        assert!(s.n.abs() < 1e-15);
        assert_eq!(
            n_m_measures(&sim, &[(5.0, 1.0)]),
            Err(MeasureError::NoOverlap)
        );
    }

    #[test]
    fn bad_inputs_are_errors_not_panics() {
        assert_eq!(n_m_measures(&[], &[(0.0, 1.0)]), Err(MeasureError::Empty));
        assert_eq!(n_m_measures(&[(0.0, 1.0)], &[]), Err(MeasureError::Empty));
        assert_eq!(
            n_m_measures(&[(1.0, 1.0), (0.0, 1.0)], &[(0.5, 1.0)]),
            Err(MeasureError::NotSorted { index: 1 })
        );
        assert_eq!(
            n_m_measures(&[(0.0, 1.0), (1.0, 1.0)], &[(0.5, 0.0)]),
            Err(MeasureError::ZeroReference)
        );
        assert_eq!(
            n_m_measures(&[(0.0, f64::NAN), (1.0, 1.0)], &[(0.5, 1.0)]),
            Err(MeasureError::NonFinite)
        );
        assert_eq!(
            n_m_from_pairs(&[1.0], &[1.0, 2.0]),
            Err(MeasureError::LengthMismatch { left: 1, right: 2 })
        );
        assert_eq!(l2_relative_error(&[], &[]), Err(MeasureError::Empty));
    }

    #[test]
    fn l2_relative_error_of_profile() {
        let r = [1.0, 2.0, 2.0];
        let s = [1.0, 2.0, 5.0]; // diff^2 = 9, ref^2 = 9
        assert!((l2_relative_error(&s, &r).unwrap() - 1.0).abs() < 1e-15);
    }

    #[test]
    fn shift_and_crossing() {
        let s = [(0.0, 0.0), (1.0, 0.0), (2.0, 2.0), (3.0, 1.0)];
        assert_eq!(first_crossing_time(&s, 1.0), Some(1.5));
        assert_eq!(first_crossing_time(&s, 3.0), None);
        assert_eq!(first_crossing_time(&[], 1.0), None);
        let sh = shift_time(&s, -0.5);
        assert_eq!(sh[2], (1.5, 2.0));
        assert_eq!(first_crossing_time(&sh, 1.0), Some(1.0));
    }
}
