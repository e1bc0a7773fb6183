//! Distances from the three singularities of a UR arm, computed from the forward kinematics
//! alone (no DH field is read, so any UR-family model works).
//!
//! The Jacobian determinant of a UR arm factorises as `a2 a3 s3 s5 (a2 c2 + a3 c23 + d5 s234)`:
//! - wrist: `sin q5 = 0`, the wrist 1 and wrist 3 axes are parallel;
//! - elbow: `sin q3 = 0`, the arm is stretched (the workspace boundary) or folded;
//! - shoulder: the wrist centre (where the wrist 2 and wrist 3 axes meet) lies in the plane
//!   spanned by the base axis and the shoulder-lift axis, i.e. its radial distance in the arm
//!   plane, `a2 c2 + a3 c23 + d5 s234`, is 0. There the two shoulder IK solutions merge and
//!   the base joint would have to turn infinitely fast.

use kinematics::{Joints, UrModel};
use nalgebra::Vector3;

/// Which singularity a path came too close to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SingularityKind {
    /// `|sin q5|` below the threshold: wrist 1 and wrist 3 axes nearly parallel.
    Wrist,
    /// `|sin q3|` below the threshold: arm nearly stretched or folded.
    Elbow,
    /// The wrist centre nearly in the plane of the base and shoulder-lift axes.
    Shoulder,
    /// The IK itself reported the pose as degenerate.
    Degenerate,
}

impl std::fmt::Display for SingularityKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Wrist => "wrist",
            Self::Elbow => "elbow",
            Self::Shoulder => "shoulder",
            Self::Degenerate => "IK-degenerate",
        })
    }
}

/// How far a configuration is from each singularity (0 = singular).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SingularityMeasures {
    /// `|sin q5|`.
    pub abs_sin_wrist: f64,
    /// `|sin q3|`.
    pub abs_sin_elbow: f64,
    /// Radial distance of the wrist centre in the arm plane, from the plane of the base and
    /// shoulder-lift axes.
    pub shoulder_distance_m: f64,
}

/// Joint step used to find axes and the wrist centre by finite rotation. Any value away
/// from 0 and pi gives the exact answer (the constructions below are exact for rigid rotations).
const PROBE_RAD: f64 = 0.5;

impl SingularityMeasures {
    /// The measures of configuration `q` of `model`.
    pub fn of(model: &UrModel, q: &Joints) -> Self {
        let base_from_tool0 = model.base_from_tool0(q);
        let p6 = base_from_tool0.translation.vector;
        let z6 = base_from_tool0.rotation * Vector3::z();

        // Wrist centre: the point of the wrist 3 axis (p6 - t z6) that stays put when wrist 2
        // turns (the wrist 2 axis passes through it). Under that rotation p6 - t z6 is fixed,
        // so dp = t dz.
        let mut q5 = *q;
        q5[4] += PROBE_RAD;
        let probed = model.base_from_tool0(&q5);
        let dp = probed.translation.vector - p6;
        let dz = probed.rotation * Vector3::z() - z6;
        let t = dp.dot(&dz) / dz.norm_squared().max(f64::MIN_POSITIVE);
        let wrist_centre = p6 - t * z6;

        // Shoulder-lift axis direction: the rotation that turning joint 2 applies to the tool.
        let mut q2 = *q;
        q2[1] += PROBE_RAD;
        let turn = model.base_from_tool0(&q2).rotation * base_from_tool0.rotation.inverse();
        let lift_axis = turn.scaled_axis() / PROBE_RAD;
        // Radial direction of the arm plane: perpendicular to the base axis and the lift axis.
        let radial = Vector3::z().cross(&lift_axis);
        let shoulder_distance_m = match radial.try_normalize(1e-9) {
            Some(r) => wrist_centre.dot(&r).abs(),
            None => 0.0,
        };
        Self {
            abs_sin_wrist: q[4].sin().abs(),
            abs_sin_elbow: q[2].sin().abs(),
            shoulder_distance_m,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shoulder_distance_matches_the_jacobian_factor_of_the_ur5() {
        // a2 c2 + a3 c23 + d5 s234 with the UR5 (CB3) DH values.
        let (a2, a3, d5) = (-0.425, -0.39225, 0.09465);
        let model = UrModel::ur5();
        for q in [
            [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            [0.3, -1.2, 1.5, -1.9, -1.57, 0.4],
            [-2.0, -2.2, 0.7, 1.0, 1.0, -3.0],
            [1.0, -0.5, -1.5, 0.3, 2.0, 1.0],
        ] {
            let m = SingularityMeasures::of(&model, &q);
            let factor =
                a2 * q[1].cos() + a3 * (q[1] + q[2]).cos() + d5 * (q[1] + q[2] + q[3]).sin();
            assert!(
                (m.shoulder_distance_m - factor.abs()).abs() < 1e-9,
                "{q:?}: {m:?} vs {factor}"
            );
            assert_eq!(m.abs_sin_wrist, q[4].sin().abs());
            assert_eq!(m.abs_sin_elbow, q[2].sin().abs());
        }
    }
}
