//! Forward kinematics of the UR DH chain: base -> every DH frame, and a closed form for
//! base -> tool0 (the flange, DH frame 6). Owns the DH transform; knows nothing of tools,
//! limits or the `base_link` frame.

use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};

use crate::Joints;
use crate::dh::{ALPHA_RAD, DhParams};

/// One DH step `Rz(theta) * Tz(d) * Tx(a) * Rx(alpha)`: frame `i-1` -> frame `i`.
pub fn dh_step(theta_rad: f64, d_m: f64, a_m: f64, alpha_rad: f64) -> Isometry3<f64> {
    let (s, c) = theta_rad.sin_cos();
    let rotation = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), theta_rad)
        * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), alpha_rad);
    Isometry3::from_parts(Translation3::new(a_m * c, a_m * s, d_m), rotation)
}

/// The twists' rotations `Rx(alpha_i)`, the same for every configuration (and every UR arm).
static TWISTS: std::sync::LazyLock<[UnitQuaternion<f64>; 6]> = std::sync::LazyLock::new(|| {
    ALPHA_RAD.map(|alpha| UnitQuaternion::from_axis_angle(&Vector3::x_axis(), alpha))
});

/// `base_from_frame_i` for i = 0 (identity) ..= 6 (tool0), by composing the DH steps.
///
/// Each step is [`dh_step`] with its twist's rotation computed once (the same numbers: a
/// planner's swept check takes these frames at every knot it visits, and a third of their
/// sines and cosines were the constant twists').
pub(crate) fn base_from_dh_frames(dh: &DhParams, q: &Joints) -> [Isometry3<f64>; 7] {
    let d = dh.d_m();
    let a = dh.a_m();
    let twists = &*TWISTS;
    let mut frames = [Isometry3::identity(); 7];
    for i in 0..6 {
        let (s, c) = q[i].sin_cos();
        let rotation = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), q[i]) * twists[i];
        let step = Isometry3::from_parts(Translation3::new(a[i] * c, a[i] * s, d[i]), rotation);
        frames[i + 1] = frames[i] * step;
    }
    frames
}

/// Rotation matrix and position of tool0 (DH frame 6) in the DH base frame, closed form.
///
/// Works in frame-1 coordinates, where joints 2, 3, 4 are planar: with `x1 = (c1, s1, 0)`,
/// `y1 = z0` and `z1 = (s1, -c1, 0)`, frame 4 has `x4 = (c234, s234, 0)`, `y4 = z1`,
/// `z4 = (s234, -c234, 0)`, and the wrist follows from `Rz(theta5) Rx(-pi/2) Rz(theta6)`.
#[inline]
pub(crate) fn tool0_matrix(dh: &DhParams, q: &Joints) -> (Matrix3<f64>, Vector3<f64>) {
    let (s1, c1) = q[0].sin_cos();
    let (s2, c2) = q[1].sin_cos();
    let (s23, c23) = (q[1] + q[2]).sin_cos();
    let (s234, c234) = (q[1] + q[2] + q[3]).sin_cos();
    let (s5, c5) = q[4].sin_cos();
    let (s6, c6) = q[5].sin_cos();

    // Axes of frames 5 and 6 in frame-1 coordinates.
    let x5 = Vector3::new(c5 * c234, c5 * s234, s5);
    let y5 = Vector3::new(-s234, c234, 0.0);
    let z5 = Vector3::new(-s5 * c234, -s5 * s234, c5);
    let x6 = x5 * c6 + y5 * s6;
    let y6 = y5 * c6 - x5 * s6;

    // Flange position in frame-1 coordinates: planar arm, then d4 along z1, d5 along z4, d6 along z5.
    let p = Vector3::new(
        dh.a2 * c2 + dh.a3 * c23 + dh.d5 * s234,
        dh.a2 * s2 + dh.a3 * s23 - dh.d5 * c234,
        dh.d4,
    ) + z5 * dh.d6;

    // Frame-1 coordinates (u, v, w) -> base: u * x1 + v * z0 + w * z1 (+ d1 z0 for points).
    let to_base = |v: Vector3<f64>| Vector3::new(c1 * v.x + s1 * v.z, s1 * v.x - c1 * v.z, v.y);
    let rotation = Matrix3::from_columns(&[to_base(x6), to_base(y6), to_base(z5)]);
    let mut position = to_base(p);
    position.z += dh.d1;
    (rotation, position)
}

/// `base_from_tool0`, closed form.
#[inline]
pub(crate) fn base_from_tool0(dh: &DhParams, q: &Joints) -> Isometry3<f64> {
    let (rotation, position) = tool0_matrix(dh, q);
    Isometry3::from_parts(
        Translation3::from(position),
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(rotation)),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_frames_are_the_dh_steps_composed() {
        let dh = DhParams::ur5();
        let q = [0.1, -0.7, 1.3, -2.0, 0.4, 2.9];
        let frames = base_from_dh_frames(&dh, &q);
        let (d, a) = (dh.d_m(), dh.a_m());
        let mut chain = Isometry3::identity();
        for i in 0..6 {
            chain *= dh_step(q[i], d[i], a[i], ALPHA_RAD[i]);
            assert_eq!(frames[i + 1], chain, "frame {}", i + 1);
        }
    }

    #[test]
    fn closed_form_matches_chain_product() {
        let dh = DhParams::ur5();
        let samples: [Joints; 4] = [
            [0.0; 6],
            [0.1, -0.7, 1.3, -2.0, 0.4, 2.9],
            [-2.5, 1.1, -0.3, 0.9, -1.7, -0.2],
            [3.0, 3.0, -3.0, 3.0, -3.0, 3.0],
        ];
        for q in samples {
            let chain = base_from_dh_frames(&dh, &q)[6];
            let closed = base_from_tool0(&dh, &q);
            assert!((chain.translation.vector - closed.translation.vector).norm() < 1e-14);
            assert!(chain.rotation.angle_to(&closed.rotation) < 1e-7);
            let m_chain = chain.rotation.to_rotation_matrix().into_inner();
            let m_closed = closed.rotation.to_rotation_matrix().into_inner();
            assert!((m_chain - m_closed).abs().max() < 1e-14);
        }
    }
}
