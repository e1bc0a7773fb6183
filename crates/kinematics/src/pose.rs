//! Distances between poses, for tests and "did it get there" checks. Owns nothing but the
//! metric; knows nothing of robots.

use nalgebra::Isometry3;

/// How far apart two poses of the same frame pair are.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseError {
    /// Distance between the origins (m).
    pub position_m: f64,
    /// Angle of the relative rotation (rad), in [0, pi].
    pub rotation_rad: f64,
}

/// The distance between `a_from_x` and `a_from_y` (two poses expressed in the same frame `a`).
///
/// The angle is `2 atan2(|v|, |w|)` of the relative quaternion, accurate for tiny angles (an
/// `acos` of `w` reads anything below about 1e-8 rad as zero).
pub fn pose_error(a_from_x: &Isometry3<f64>, a_from_y: &Isometry3<f64>) -> PoseError {
    let position_m = (a_from_x.translation.vector - a_from_y.translation.vector).norm();
    let relative = a_from_x.rotation.inverse() * a_from_y.rotation;
    let rotation_rad = 2.0 * relative.imag().norm().atan2(relative.scalar().abs());
    PoseError {
        position_m,
        rotation_rad,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Translation3, UnitQuaternion, Vector3};

    #[test]
    fn small_angles_are_measured() {
        let a = Isometry3::identity();
        let b = Isometry3::from_parts(
            Translation3::new(0.0, 3e-10, 4e-10),
            UnitQuaternion::from_axis_angle(&Vector3::y_axis(), 2e-10),
        );
        let e = pose_error(&a, &b);
        assert!((e.position_m - 5e-10).abs() < 1e-20);
        assert!((e.rotation_rad - 2e-10).abs() < 1e-20);
        let half_turn = Isometry3::rotation(Vector3::z() * std::f64::consts::PI);
        assert!((pose_error(&a, &half_turn).rotation_rad - std::f64::consts::PI).abs() < 1e-12);
    }
}
