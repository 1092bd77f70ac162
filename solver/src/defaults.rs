//! Default values shared by several serde descriptions (`#[serde(default = "...")]` needs a
//! function per value).

pub(crate) fn one_usize() -> usize {
    1
}

pub(crate) fn two_usize() -> usize {
    2
}

pub(crate) fn three_usize() -> usize {
    3
}

/// The pumps' default tongue angle (deg): tongue below the shaft, discharge towards +x.
pub(crate) fn minus_ninety() -> f64 {
    -90.0
}
