//! What the schema crates (scenes, pumps, node configurations) share when they check input:
//! the one range rule every value is checked with, and the serde default functions several
//! descriptions use (`#[serde(default = "...")]` needs a function per value).

/// The range rule every scene and node configuration value is checked with: `v` finite and in
/// `(lo, hi]` (`open_lo`) or `[lo, hi]`. Returns the "allowed" text for the error when it is not.
pub fn range_violation(v: f64, lo: f64, hi: f64, open_lo: bool) -> Option<String> {
    let ok = v.is_finite() && if open_lo { v > lo } else { v >= lo } && v <= hi;
    if ok {
        None
    } else {
        let b = if open_lo { "(" } else { "[" };
        Some(format!("must be in {b}{lo}, {hi}]"))
    }
}

/// `#[serde(default)]` helpers.
pub mod defaults {
    /// 1.
    pub fn one_usize() -> usize {
        1
    }

    /// 2.
    pub fn two_usize() -> usize {
        2
    }

    /// 3.
    pub fn three_usize() -> usize {
        3
    }

    /// The pumps' default tongue angle (deg): tongue below the shaft, discharge towards +x.
    pub fn minus_ninety() -> f64 {
        -90.0
    }
}
