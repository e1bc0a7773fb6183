//! The one place where nalgebra `f64` poses meet rapier's `f32` glam types.
//!
//! Everything outside this crate speaks `nalgebra::Isometry3<f64>`; rapier 0.36 speaks
//! `glamx::Pose3` (`f32`). Converting through components keeps the mapping explicit and
//! independent of which glam version a conversion feature targets.

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
use rapier3d::math::{Pose, Rotation, Vector};

/// rapier pose (`f32`) to a nalgebra isometry (`f64`).
pub fn iso_from_pose(pose: &Pose) -> Isometry3<f64> {
    let t = pose.translation;
    let r = pose.rotation;
    Isometry3::from_parts(
        Translation3::new(f64::from(t.x), f64::from(t.y), f64::from(t.z)),
        UnitQuaternion::new_normalize(Quaternion::new(
            f64::from(r.w),
            f64::from(r.x),
            f64::from(r.y),
            f64::from(r.z),
        )),
    )
}

/// nalgebra isometry (`f64`) to a rapier pose (`f32`).
pub fn pose_from_iso(iso: &Isometry3<f64>) -> Pose {
    let t = iso.translation.vector;
    let q = iso.rotation.quaternion();
    Pose::from_parts(
        vector_from_na(&t),
        Rotation::from_xyzw(q.i as f32, q.j as f32, q.k as f32, q.w as f32).normalize(),
    )
}

/// nalgebra vector (`f64`) to a rapier vector (`f32`).
pub fn vector_from_na(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x as f32, v.y as f32, v.z as f32)
}

/// rapier vector (`f32`) to a nalgebra vector (`f64`).
pub fn na_from_vector(v: Vector) -> Vector3<f64> {
    Vector3::new(f64::from(v.x), f64::from(v.y), f64::from(v.z))
}

/// A URDF `<origin>` (xyz, fixed-axis rpy: R = Rz(y) Ry(p) Rx(r)) as an `f64` isometry.
pub fn iso_from_urdf(xyz: [f64; 3], rpy: [f64; 3]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(xyz[0], xyz[1], xyz[2]),
        UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_keeps_pose_to_f32_precision() {
        let iso = iso_from_urdf([0.1, -0.2, 0.7], [0.3, -1.1, 2.5]);
        let back = iso_from_pose(&pose_from_iso(&iso));
        assert!((back.translation.vector - iso.translation.vector).norm() < 1e-6);
        assert!(back.rotation.angle_to(&iso.rotation) < 1e-6);
    }

    #[test]
    fn urdf_rpy_is_fixed_axis_zyx() {
        // A pure yaw of pi/2 maps x to y.
        let iso = iso_from_urdf([0.0; 3], [0.0, 0.0, std::f64::consts::FRAC_PI_2]);
        let x = iso.rotation * Vector3::x();
        assert!((x - Vector3::y()).norm() < 1e-12);
        // rpy = (r, p, y) is Rz(y) Ry(p) Rx(r).
        let (r, p, y) = (0.2, -0.4, 0.9);
        let expect = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), y)
            * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), p)
            * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), r);
        assert!(
            iso_from_urdf([0.0; 3], [r, p, y])
                .rotation
                .angle_to(&expect)
                < 1e-12
        );
    }
}
