//! Angle helpers. Owns the project's one definition of "wrapped" (the interval (-pi, pi]);
//! knows nothing of robots.

use std::f64::consts::{PI, TAU};

/// Maps an angle in radians to the interval (-pi, pi].
///
/// `pi` stays `pi` and `-pi` becomes `pi`. A non-finite input gives NaN (callers that must
/// never produce NaN check their inputs first, as the IK solver does).
///
/// ```
/// use kinematics::wrap_to_pi;
/// use std::f64::consts::PI;
/// assert_eq!(wrap_to_pi(-PI), PI);
/// assert!((wrap_to_pi(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-15);
/// ```
#[inline]
pub fn wrap_to_pi(x: f64) -> f64 {
    if x > -PI && x <= PI {
        return x;
    }
    // One turn off (the common case in the IK, where angles are sums of two or three wrapped
    // angles): a subtraction instead of an fmod.
    let y = if x > PI { x - TAU } else { x + TAU };
    if y > -PI && y <= PI {
        return y;
    }
    // rem_euclid gives [0, 2 pi] (2 pi itself only through rounding of tiny negative inputs).
    let y = x.rem_euclid(TAU);
    if y > PI { y - TAU } else { y }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wraps_into_half_open_interval() {
        for k in -5..=5 {
            let shift = f64::from(k) * TAU;
            assert!((wrap_to_pi(0.3 + shift) - 0.3).abs() < 1e-12);
            assert!((wrap_to_pi(-0.3 + shift) + 0.3).abs() < 1e-12);
        }
        assert_eq!(wrap_to_pi(PI), PI);
        assert_eq!(wrap_to_pi(-PI), PI);
        assert_eq!(wrap_to_pi(3.0 * PI), PI);
        assert_eq!(wrap_to_pi(-1e-300), -1e-300);
        let tiny_negative_turn = -TAU - 1e-18;
        let w = wrap_to_pi(tiny_negative_turn);
        assert!(w > -PI && w <= PI && w.abs() < 1e-15);
        assert!(wrap_to_pi(f64::NAN).is_nan());
        assert!(wrap_to_pi(f64::INFINITY).is_nan());
    }
}
