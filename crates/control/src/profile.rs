//! Trapezoidal time scaling of a path parameter: the one speed profile every move here uses.
//!
//! Why trapezoidal rather than quintic: for a given duration it has the lowest peak
//! acceleration (4 D / T^2 against 5.77 D / T^2 for a quintic, both at the optimum) and peak
//! velocity a move can have, and the peak acceleration is what loads a friction grasp and the
//! joint motors. It is what a UR controller itself does for `movej` / `movel` (a speed and an
//! acceleration). Its acceleration steps (bounded by `max_accel`) are absorbed by the stiff,
//! critically damped joint motors; the velocity, which is fed forward, is continuous.

use crate::error::{PlanError, require_non_negative, require_positive};

/// Path parameter, its rate and its second derivative at one time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProfileSample {
    /// Distance travelled along the path, in the profile's unit (0 to `distance`).
    pub s: f64,
    /// Rate of `s` per second.
    pub sd: f64,
    /// Second derivative of `s` per second squared.
    pub sdd: f64,
}

/// A trapezoidal (or, for short distances, triangular) velocity profile covering `distance`
/// from rest to rest under a speed and an acceleration limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrapezoidalProfile {
    distance: f64,
    peak_speed: f64,
    accel: f64,
    accel_time_s: f64,
    duration_s: f64,
}

impl TrapezoidalProfile {
    /// The fastest rest-to-rest profile over `distance` (>= 0) with speed at most `max_speed`
    /// and acceleration at most `max_accel` (both > 0; `f64::INFINITY` is not allowed).
    pub fn new(distance: f64, max_speed: f64, max_accel: f64) -> Result<Self, PlanError> {
        let distance = require_non_negative("distance", distance)?;
        let max_speed = require_positive("max_speed", max_speed)?;
        let accel = require_positive("max_accel", max_accel)?;
        if distance == 0.0 {
            return Ok(Self::zero());
        }
        let (peak_speed, duration_s) = if max_speed * max_speed / accel <= distance {
            (max_speed, distance / max_speed + max_speed / accel)
        } else {
            let peak = (distance * accel).sqrt();
            (peak, 2.0 * peak / accel)
        };
        Ok(Self {
            distance,
            peak_speed,
            accel,
            accel_time_s: peak_speed / accel,
            duration_s,
        })
    }

    /// The empty profile: zero distance, zero duration.
    pub(crate) fn zero() -> Self {
        Self {
            distance: 0.0,
            peak_speed: 0.0,
            accel: 1.0,
            accel_time_s: 0.0,
            duration_s: 0.0,
        }
    }

    /// Total time from rest to rest.
    pub fn duration_s(&self) -> f64 {
        self.duration_s
    }

    /// The distance covered.
    pub fn distance(&self) -> f64 {
        self.distance
    }

    /// The highest speed reached (the limit, or less on a triangular profile).
    pub fn peak_speed(&self) -> f64 {
        self.peak_speed
    }

    /// Sample at `t_s`, clamped to `[0, duration]`: before the start it is at rest at 0,
    /// after the end at rest at `distance` (exactly).
    pub fn sample(&self, t_s: f64) -> ProfileSample {
        let rest = |s| ProfileSample {
            s,
            sd: 0.0,
            sdd: 0.0,
        };
        if t_s.is_nan() || t_s <= 0.0 {
            return rest(0.0);
        }
        if t_s >= self.duration_s {
            return rest(self.distance);
        }
        let a = self.accel;
        let ta = self.accel_time_s;
        if t_s < ta {
            ProfileSample {
                s: 0.5 * a * t_s * t_s,
                sd: a * t_s,
                sdd: a,
            }
        } else if t_s <= self.duration_s - ta {
            ProfileSample {
                s: 0.5 * a * ta * ta + self.peak_speed * (t_s - ta),
                sd: self.peak_speed,
                sdd: 0.0,
            }
        } else {
            let tau = self.duration_s - t_s;
            ProfileSample {
                s: (self.distance - 0.5 * a * tau * tau).clamp(0.0, self.distance),
                sd: a * tau,
                sdd: -a,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trapezoid_reaches_the_limit_and_the_end() -> Result<(), PlanError> {
        let p = TrapezoidalProfile::new(1.0, 0.5, 1.0)?;
        assert!((p.duration_s() - (1.0 / 0.5 + 0.5 / 1.0)).abs() < 1e-12);
        assert_eq!(p.peak_speed(), 0.5);
        assert_eq!(p.sample(p.duration_s()).s, 1.0);
        assert_eq!(p.sample(-1.0).s, 0.0);
        let mid = p.sample(0.5 * p.duration_s());
        assert!((mid.s - 0.5).abs() < 1e-12 && mid.sd == 0.5 && mid.sdd == 0.0);
        Ok(())
    }

    #[test]
    fn short_distance_gives_a_triangle() -> Result<(), PlanError> {
        let p = TrapezoidalProfile::new(0.01, 0.5, 1.0)?;
        assert!((p.duration_s() - 2.0 * (0.01f64 / 1.0).sqrt()).abs() < 1e-12);
        assert!(p.peak_speed() < 0.5);
        Ok(())
    }

    #[test]
    fn position_is_the_integral_of_speed() -> Result<(), PlanError> {
        let p = TrapezoidalProfile::new(0.3, 0.2, 0.7)?;
        let n = 20_000;
        let dt = p.duration_s() / n as f64;
        let mut s = 0.0;
        for i in 0..n {
            s += p.sample((i as f64 + 0.5) * dt).sd * dt;
        }
        assert!((s - 0.3).abs() < 1e-6, "{s}");
        Ok(())
    }

    #[test]
    fn rejects_bad_limits() {
        assert!(TrapezoidalProfile::new(1.0, 0.0, 1.0).is_err());
        assert!(TrapezoidalProfile::new(1.0, 1.0, f64::NAN).is_err());
        assert!(TrapezoidalProfile::new(-1.0, 1.0, 1.0).is_err());
        assert!(TrapezoidalProfile::new(1.0, f64::INFINITY, 1.0).is_err());
    }
}
