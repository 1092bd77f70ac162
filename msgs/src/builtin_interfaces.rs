//! Package `builtin_interfaces`.

use serde::{Deserialize, Serialize};

use crate::ros_message::ros_message;

/// `builtin_interfaces/msg/Time`: a ROS time (here: simulated time).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Time {
    /// Seconds component, valid over all `i32` values.
    pub sec: i32,
    /// Nanoseconds component, in `[0, 1e9)`, added to `sec`.
    pub nanosec: u32,
}
ros_message!(
    Time,
    "builtin_interfaces",
    "Time",
    "std_defs/builtin_interfaces/msg/Time.msg"
);

impl Time {
    /// The time `seconds` after zero, rounded to the nanosecond (floored to `sec`, so that
    /// `nanosec` is in `[0, 1e9)`); saturates outside the `i32` seconds range, NaN gives zero.
    pub fn from_secs_f64(seconds: f64) -> Self {
        if seconds.is_nan() {
            return Self::default();
        }
        let total = (seconds * 1e9).round();
        let min = f64::from(i32::MIN) * 1e9;
        let max = f64::from(i32::MAX) * 1e9 + 999_999_999.0;
        // The clamp keeps the cast in range; `as` from f64 saturates anyway.
        #[allow(clippy::cast_possible_truncation)]
        let total = total.clamp(min, max) as i64;
        let sec = total.div_euclid(1_000_000_000);
        let nanosec = total.rem_euclid(1_000_000_000);
        Self {
            sec: i32::try_from(sec).unwrap_or(if sec < 0 { i32::MIN } else { i32::MAX }),
            nanosec: u32::try_from(nanosec).unwrap_or(0),
        }
    }

    /// This time in seconds.
    pub fn as_secs_f64(&self) -> f64 {
        f64::from(self.sec) + f64::from(self.nanosec) * 1e-9
    }
}

#[cfg(test)]
mod tests {
    use super::Time;

    #[test]
    fn seconds_convert_with_nonnegative_nanoseconds() {
        assert_eq!(
            Time::from_secs_f64(1.7),
            Time {
                sec: 1,
                nanosec: 700_000_000
            }
        );
        assert_eq!(
            Time::from_secs_f64(-1.7),
            Time {
                sec: -2,
                nanosec: 300_000_000
            }
        );
        assert_eq!(Time::from_secs_f64(f64::NAN), Time::default());
        assert_eq!(Time::from_secs_f64(1e300).sec, i32::MAX);
        assert_eq!(
            Time::from_secs_f64(-1e300),
            Time {
                sec: i32::MIN,
                nanosec: 0
            }
        );
        assert!(
            (Time {
                sec: -2,
                nanosec: 300_000_000
            }
            .as_secs_f64()
                + 1.7)
                .abs()
                < 1e-12
        );
    }
}
