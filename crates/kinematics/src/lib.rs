//! Kinematics of the Universal Robots arm family (UR3/5/10 CB3 and e-Series) from their DH
//! parameters: forward kinematics to the flange (`tool0`) and every DH frame, analytic inverse
//! kinematics returning all real solutions with their branches, the choice of the solution
//! nearest the current joints within the joint limits, and a fixed tool (TCP) on the flange.
//!
//! It owns the DH model, the IK solver and its tolerances, and the joint limits. It uses
//! nalgebra only, in `f64`, and knows nothing of rapier, URDF files, serde, time or I/O; it
//! never allocates while solving and never panics.
//!
//! Frames (poses are named `a_from_b`, so the names cancel in a product):
//! - `base`: the DH base frame (UR controller "Base"); all poses here are expressed in it.
//! - `base_link`: the ROS frame, `base` turned by pi about z: [`base_link_from_base`].
//! - `tool0`: the flange, DH frame 6, z out of the flange.
//! - `tcp`: the tool centre point, [`UrModel::tool0_from_tcp`] away from `tool0`.
//!
//! ```
//! use kinematics::{UrModel, wrap_to_pi};
//! let ur5 = UrModel::ur5();
//! let q = [0.3, -1.2, 1.5, -1.9, -1.6, 0.2];
//! let base_from_tool0 = ur5.base_from_tool0(&q);
//! let result = ur5.ik_tool0(&base_from_tool0, 0.0);
//! assert_eq!(result.len(), 8);
//! let nearest = ur5.nearest_within_limits(&result, &q).expect("q itself is a solution");
//! assert!(nearest.q.iter().zip(q).all(|(a, b)| wrap_to_pi(a - b).abs() < 1e-9));
//! ```

mod angles;
mod dh;
mod fk;
mod ik;
mod model;
mod pose;

pub use angles::wrap_to_pi;
pub use dh::{ALPHA_RAD, DhParams};
pub use fk::dh_step;
pub use ik::{
    BOUNDARY_TOLERANCE_M, Branch, Elbow, IkResult, IkSolution, Shoulder, Unreachable,
    WRIST_SINGULARITY_TOLERANCE, Wrist,
};
pub use model::{JointLimits, LIMIT_SLACK_RAD, MODEL_NAMES, UrModel, base_link_from_base};
pub use pose::{PoseError, pose_error};

/// Joint positions (rad), `shoulder_pan_joint` ..= `wrist_3_joint` (the values the pendant shows).
pub type Joints = [f64; 6];

#[cfg(test)]
mod golden {
    //! Golden values: the seed report's two validation configurations, with the flange poses
    //! worked out by hand from the DH table (robot-facts.md 1.1 gives the q = 0 position).

    use super::*;
    use nalgebra::{Matrix3, Vector3};

    /// Closed-form FK against hand-computed values: only rounding separates them.
    const GOLDEN_POSITION_TOLERANCE_M: f64 = 1e-12;
    /// Same, for the elements of the rotation matrix.
    const GOLDEN_ROTATION_TOLERANCE: f64 = 1e-12;
    /// An IK solution counts as "q itself" when every joint is this close (modulo 2 pi).
    const SAME_JOINTS_TOLERANCE_RAD: f64 = 1e-9;

    fn deg(v: [f64; 6]) -> Joints {
        v.map(f64::to_radians)
    }

    fn check_fk(q: &Joints, position: Vector3<f64>, rotation: Matrix3<f64>) {
        let ur5 = UrModel::ur5();
        for base_from_tool0 in [ur5.base_from_tool0(q), ur5.base_from_dh_frames(q)[6]] {
            let p = base_from_tool0.translation.vector;
            assert!(
                (p - position).abs().max() < GOLDEN_POSITION_TOLERANCE_M,
                "{p} vs {position}"
            );
            let r = base_from_tool0.rotation.to_rotation_matrix().into_inner();
            assert!(
                (r - rotation).abs().max() < GOLDEN_ROTATION_TOLERANCE,
                "{r}"
            );
        }
        let m = ur5.base_from_tool0_matrix(q);
        assert!((m.fixed_view::<3, 1>(0, 3) - position).abs().max() < GOLDEN_POSITION_TOLERANCE_M);
        assert!((m.fixed_view::<3, 3>(0, 0) - rotation).abs().max() < GOLDEN_ROTATION_TOLERANCE);
        assert_eq!(m.row(3), nalgebra::RowVector4::new(0.0, 0.0, 0.0, 1.0));
    }

    fn contains(result: &IkResult, q: &Joints) -> bool {
        result.iter().any(|s| {
            s.q.iter()
                .zip(q)
                .all(|(a, b)| wrap_to_pi(a - b).abs() < SAME_JOINTS_TOLERANCE_RAD)
        })
    }

    #[test]
    fn seed_case_zero_configuration() {
        // Arm along -x of the DH base: (-(|a2|+|a3|), -(d4+d6), d1-d5); tool z along -y.
        let q = [0.0; 6];
        let rotation = Matrix3::new(1.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 1.0, 0.0);
        check_fk(&q, Vector3::new(-0.81725, -0.19145, -0.005491), rotation);

        // q = 0 is singular twice over: sin q5 = 0 (wrist) and q3 = 0 (arm stretched).
        let ur5 = UrModel::ur5();
        let result = ur5.ik_tool0(&ur5.base_from_tool0(&q), 0.0);
        assert!(result.is_degenerate());
        assert!(result.is_elbow_singular());
        assert!(contains(&result, &q));
        let left_up_up = Branch {
            shoulder: Shoulder::Left,
            elbow: Elbow::Up,
            wrist: Wrist::Up,
        };
        assert!(result.get(left_up_up).is_some());
    }

    #[test]
    fn seed_case_90_0_90_0_90_0_degrees() {
        // theta1 = theta23 = theta234 = theta5 = 90 deg: flange at (d4, a2 + d5, d1 + a3 - d6),
        // tool z pointing down, x along +x.
        let q = deg([90.0, 0.0, 90.0, 0.0, 90.0, 0.0]);
        let rotation = Matrix3::new(1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0);
        check_fk(&q, Vector3::new(0.10915, -0.33035, -0.385391), rotation);

        let ur5 = UrModel::ur5();
        let result = ur5.ik_tool0(&ur5.base_from_tool0(&q), 0.0);
        assert!(!result.is_degenerate());
        assert_eq!(result.len(), 8);
        assert!(contains(&result, &q));
        let nearest = ur5.nearest_within_limits(&result, &q);
        assert!(nearest.is_some_and(|s| s.q.iter().zip(q).all(|(a, b)| (a - b).abs() < 1e-9)));
    }

    #[test]
    fn ready_pose_is_left_up_down() {
        let q = [
            0.0,
            -std::f64::consts::FRAC_PI_2,
            std::f64::consts::FRAC_PI_2,
            -std::f64::consts::FRAC_PI_2,
            -std::f64::consts::FRAC_PI_2,
            0.0,
        ];
        let ur5 = UrModel::ur5();
        let result = ur5.ik_tool0(&ur5.base_from_tool0(&q), 0.0);
        let found = result.iter().find(|s| {
            s.q.iter()
                .zip(q)
                .all(|(a, b)| wrap_to_pi(a - b).abs() < SAME_JOINTS_TOLERANCE_RAD)
        });
        let expected = Branch {
            shoulder: Shoulder::Left,
            elbow: Elbow::Up,
            wrist: Wrist::Down,
        };
        assert_eq!(found.map(|s| s.branch), Some(expected));
        assert_eq!(expected.to_string(), "left/up/down");
    }

    #[test]
    fn every_branch_label_appears_once() {
        let ur5 = UrModel::ur5();
        let result = ur5.ik_tool0(&ur5.base_from_tool0(&[0.4, -1.0, 1.2, -0.8, 1.1, 0.3]), 0.0);
        assert_eq!(result.len(), 8);
        for branch in Branch::ALL {
            assert_eq!(result.iter().filter(|s| s.branch == branch).count(), 1);
        }
        let labels: Vec<Branch> = result.iter().map(|s| s.branch).collect();
        assert_eq!(labels, Branch::ALL.to_vec());
    }
}
