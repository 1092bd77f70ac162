//! Shaft speed governance: validation of external commands, clamping, the slew-rate limit,
//! the watchdog, and the scripted profile used until the first external command.
//!
//! Pure logic on simulated time: no I/O, so it is deterministic and unit-tested.

use crate::config::{CommandConfig, WatchdogAction};

/// Why a speed command was rejected.
#[derive(Clone, Debug, PartialEq)]
pub enum Rejection {
    /// The payload is not a CDR `std_msgs/Float64`.
    Malformed(String),
    /// NaN or infinite.
    NotFinite(f64),
    /// Negative while the limits do not allow reverse rotation.
    Negative(f64),
    /// `|rpm|` above the plausibility limit.
    Implausible {
        /// The value.
        rpm: f64,
        /// The limit.
        limit: f64,
    },
    /// The scene has no shaft to drive.
    NoShaft,
}

impl std::fmt::Display for Rejection {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Malformed(e) => write!(f, "malformed payload (expected CDR std_msgs/Float64): {e}"),
            Self::NotFinite(v) => write!(f, "speed {v} rpm is not finite"),
            Self::Negative(v) => write!(f, "speed {v} rpm is negative: reverse rotation is outside the limits"),
            Self::Implausible { rpm, limit } => write!(f, "speed {rpm:e} rpm exceeds the plausibility limit {limit} rpm"),
            Self::NoShaft => write!(f, "the plant has no shaft to drive ([plant] shaft is not set)"),
        }
    }
}

/// The result of an accepted command.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Accepted {
    /// The value sent (rpm).
    pub requested: f64,
    /// The target in force after clamping (rpm).
    pub target: f64,
}

impl Accepted {
    /// Whether the value was clamped.
    pub fn clamped(&self) -> bool {
        self.requested != self.target
    }
}

/// Something the governor reports.
#[derive(Clone, Debug, PartialEq)]
pub enum GovernorEvent {
    /// The watchdog fired at `time` (s) and took `action`.
    WatchdogFired {
        /// Simulated time.
        time: f64,
        /// Action taken.
        action: WatchdogAction,
        /// Target after the action (rpm).
        target: f64,
    },
}

/// Where the target comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Source {
    /// The scene's scripted profile.
    Scripted,
    /// External commands.
    External,
    /// The watchdog took over.
    Watchdog,
}

/// The shaft speed state machine.
#[derive(Clone, Debug)]
pub struct Governor {
    cfg: CommandConfig,
    /// `[[t, rpm], ...]` of the scene (empty: none).
    profile: Vec<[f64; 2]>,
    source: Source,
    target: f64,
    applied: f64,
    last_command_time: f64,
}

impl Governor {
    /// A governor with the scene's scripted profile (`[[t, rpm], ...]`).
    pub fn new(cfg: CommandConfig, profile: Vec<[f64; 2]>) -> Self {
        let scripted = cfg.scripted_until_command && !profile.is_empty();
        let start = if scripted { pumpsph_scene::piecewise_linear(&profile, 0.0) } else { cfg.safe_rpm };
        let start = start.clamp(cfg.min_rpm, cfg.max_rpm);
        Self {
            source: if scripted { Source::Scripted } else { Source::External },
            target: start,
            applied: start,
            last_command_time: 0.0,
            profile,
            cfg,
        }
    }

    /// Continue from a warm plant turning at `rpm` at simulated time `t`: the applied speed
    /// and the target start there (clamped to the limits), so nothing jumps; a scripted
    /// profile takes over from its value at `t`.
    pub fn warm_start(&mut self, rpm: f64, t: f64) {
        let rpm = rpm.clamp(self.cfg.min_rpm, self.cfg.max_rpm);
        self.applied = rpm;
        self.target = rpm;
        self.last_command_time = t;
    }

    /// Validate `rpm`; pure (does not change the state).
    pub fn validate(&self, rpm: f64) -> Result<Accepted, Rejection> {
        if !rpm.is_finite() {
            return Err(Rejection::NotFinite(rpm));
        }
        let limit = self.cfg.plausible_limit();
        if rpm.abs() > limit {
            return Err(Rejection::Implausible { rpm, limit });
        }
        if rpm < 0.0 && self.cfg.min_rpm >= 0.0 {
            return Err(Rejection::Negative(rpm));
        }
        Ok(Accepted { requested: rpm, target: rpm.clamp(self.cfg.min_rpm, self.cfg.max_rpm) })
    }

    /// Apply an external command received at simulated time `time`.
    pub fn command(&mut self, rpm: f64, time: f64) -> Result<Accepted, Rejection> {
        let a = self.validate(rpm)?;
        self.target = a.target;
        self.source = Source::External;
        self.last_command_time = time;
        Ok(a)
    }

    /// Advance to time `t` (s) over a step `dt` (s): update the scripted target, check the
    /// watchdog, move the applied speed toward the target at the slew rate. Returns the
    /// applied speed (rpm) and any event.
    pub fn advance(&mut self, t: f64, dt: f64) -> (f64, Option<GovernorEvent>) {
        let mut event = None;
        match self.source {
            Source::Scripted => {
                self.target = pumpsph_scene::piecewise_linear(&self.profile, t).clamp(self.cfg.min_rpm, self.cfg.max_rpm);
            }
            Source::External => {
                let w = self.cfg.watchdog_s;
                if w > 0.0 && t - self.last_command_time > w {
                    if self.cfg.watchdog_action == WatchdogAction::RampDown {
                        self.target = self.cfg.safe_rpm;
                    }
                    self.source = Source::Watchdog;
                    event = Some(GovernorEvent::WatchdogFired { time: t, action: self.cfg.watchdog_action, target: self.target });
                }
            }
            Source::Watchdog => {}
        }
        let max_change = self.cfg.slew_rpm_per_s * dt.max(0.0);
        self.applied += (self.target - self.applied).clamp(-max_change, max_change);
        (self.applied, event)
    }

    /// The target in force (rpm).
    pub fn target(&self) -> f64 {
        self.target
    }

    /// The applied speed (rpm).
    pub fn applied(&self) -> f64 {
        self.applied
    }

    /// Where the target comes from.
    pub fn source(&self) -> Source {
        self.source
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cfg() -> CommandConfig {
        CommandConfig {
            min_rpm: 0.0,
            max_rpm: 200.0,
            max_plausible_rpm: None,
            slew_rpm_per_s: 100.0,
            watchdog_s: 0.5,
            watchdog_action: WatchdogAction::RampDown,
            safe_rpm: 0.0,
            scripted_until_command: true,
        }
    }

    #[test]
    fn bad_values_are_rejected_with_reasons_and_good_ones_clamped() {
        let g = Governor::new(cfg(), vec![]);
        assert!(matches!(g.validate(f64::NAN), Err(Rejection::NotFinite(_))));
        assert!(matches!(g.validate(f64::INFINITY), Err(Rejection::NotFinite(_))));
        assert!(matches!(g.validate(-5.0), Err(Rejection::Negative(_))));
        assert!(matches!(g.validate(1e9), Err(Rejection::Implausible { .. })));
        let a = g.validate(350.0).expect("valid");
        assert_eq!(a.target, 200.0);
        assert!(a.clamped());
        assert!(!g.validate(100.0).expect("valid").clamped());
    }

    #[test]
    fn slew_limit_bounds_the_speed_change_per_step() {
        let mut g = Governor::new(cfg(), vec![]);
        g.command(200.0, 0.0).expect("accepted");
        let (rpm, _) = g.advance(0.1, 0.1);
        assert!((rpm - 10.0).abs() < 1e-12);
        for k in 2..=30 {
            g.command(200.0, k as f64 * 0.1).expect("accepted");
            g.advance(k as f64 * 0.1, 0.1);
        }
        assert!((g.applied() - 200.0).abs() < 1e-9);
    }

    #[test]
    fn scripted_profile_runs_until_the_first_command() {
        let mut g = Governor::new(cfg(), vec![[0.0, 0.0], [1.0, 50.0]]);
        for k in 1..=100 {
            g.advance(k as f64 * 0.01, 0.01);
        }
        assert_eq!(g.source(), Source::Scripted);
        assert!((g.applied() - 50.0).abs() < 1e-9);
        g.command(20.0, 1.0).expect("accepted");
        assert_eq!(g.source(), Source::External);
        assert_eq!(g.target(), 20.0);
    }

    #[test]
    fn watchdog_ramps_down_after_silence() {
        let mut g = Governor::new(cfg(), vec![]);
        g.command(100.0, 0.0).expect("accepted");
        let mut fired = None;
        for k in 1..=200 {
            let (_, e) = g.advance(k as f64 * 0.01, 0.01);
            if e.is_some() && fired.is_none() {
                fired = Some(k);
            }
        }
        assert_eq!(fired, Some(51));
        assert_eq!(g.source(), Source::Watchdog);
        assert!(g.applied().abs() < 1e-9, "ramped down to 0, got {}", g.applied());
    }
}
