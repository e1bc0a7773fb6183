//! `control`: turns targets into joint and gripper commands for the UR5 + RG2 cell.
//!
//! It owns the time parametrisation of joint-space moves ([`JointMove`]), straight-line TCP
//! moves checked against singularities and branch flips before they start ([`CartesianMove`]),
//! the joint servo that turns a desired trajectory sample into position-motor targets with
//! velocity feed-forward and integral action ([`JointServo`], [`ArmCommand`]), gripper commands
//! and grasp detection from the finger width ([`GripperCommand`], [`GripperMonitor`]), a seeded
//! perception model that is the only way the controller reads cube poses ([`Perception`]), and
//! the [`Plant`] interface a mission runner drives (with a perfect kinematic [`fake::FakePlant`]
//! for tests).
//!
//! It does not know rapier, parry, URDF files, scene files, wall-clock time or I/O: the `sim`
//! crate implements [`Plant`] and applies the commands with its own motors. Kinematics (FK,
//! analytic IK, branches, joint limits) come from the `kinematics` crate. Every pose here is in
//! the robot's DH `base` frame unless its name says otherwise; the caller converts
//! `world -> base` with [`Plant::world_from_base`]. SI units and radians throughout.
//!
//! A held cube's inertial load is bounded by a uniform time scaling of the move that carries
//! it ([`HeldLoad`], [`TimeScaled`]).
//!
//! Limitations: joint accelerations are bounded on joint moves but not separately on Cartesian
//! moves (their joint speeds are); moves are rest-to-rest (no blending); the fake plant does not
//! carry grasped cubes.
//!
//! ```
//! use control::{CartesianMove, JointServo, PlanError};
//! use kinematics::UrModel;
//! use nalgebra::{Isometry3, Translation3, Vector3};
//!
//! let model = UrModel::ur5().with_tool(Isometry3::translation(0.0, 0.0, 0.2));
//! let q = [0.0, -1.8, 1.8, -1.57, -1.57, 0.0];
//! let above = model.base_from_tcp(&q);
//! let down = Isometry3::from_parts(
//!     Translation3::from(above.translation.vector - Vector3::new(0.0, 0.0, 0.1)),
//!     above.rotation,
//! );
//! // Checked in full before it starts: singularities, branch flips, joint jumps, reach.
//! let descent = CartesianMove::plan(&model, q, down, 0.05, 0.25)?;
//! let mut servo = JointServo::default();
//! let dt_s = 1.0 / 240.0;
//! let desired = descent.sample(dt_s); // where the joints should be after the next step
//! let command = servo.step(&desired.q, &desired.qd, &q, dt_s);
//! assert_eq!(command.qd_target, desired.qd); // velocity feed-forward
//! # Ok::<(), PlanError>(())
//! ```

mod cartesian;
mod error;
pub mod fake;
mod gripper;
mod held_load;
mod joint_move;
mod perception;
mod plant;
mod profile;
mod servo;
mod singularity;

pub use cartesian::{CartesianMove, CartesianOptions};
pub use error::PlanError;
pub use gripper::{
    DEFAULT_GRIPPER_OPEN_FORCE_N, DEFAULT_GRIPPER_SPEED_M_S, GraspState, GripperCommand,
    GripperMonitor, GripperMonitorOptions, RG2_MAX_FORCE_N, RG2_MAX_WIDTH_M, RG2_MIN_FORCE_N,
};
pub use held_load::{
    ACCEL_SAMPLE_S, GRIP_USAGE_LIMIT, HeldLoad, HeldTiming, MAX_HELD_SLOWDOWN, TimeScaled,
    point_accelerations,
};
pub use joint_move::{
    DEFAULT_JOINT_ACCEL_RAD_S2, DEFAULT_JOINT_SPEED_RAD_S, JointMove, JointSample,
    JointSpeedLimits, Trajectory, UR5_JOINT_SPEED_LIMIT_RAD_S, plan_joint_move_to_pose,
};
pub use perception::{Observation, Perception, PerceptionOptions, SplitMix64};
pub use plant::{BodyRef, Contact, ContactForce, PadContact, Plant, PlantError};
pub use profile::{ProfileSample, TrapezoidalProfile};
pub use servo::{ArmCommand, JointServo, ServoOptions};
pub use singularity::{SingularityKind, SingularityMeasures};

/// Joint positions (or velocities, accelerations) of the six arm joints, base to wrist 3.
pub use kinematics::Joints;

/// ROS names of the six arm joints, in [`Joints`] order (used in messages).
pub const JOINT_NAMES: [&str; 6] = [
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "elbow_joint",
    "wrist_1_joint",
    "wrist_2_joint",
    "wrist_3_joint",
];

/// True when every element of `q` is finite.
pub(crate) fn all_finite(q: &Joints) -> bool {
    q.iter().all(|x| x.is_finite())
}

/// True when every number of `pose` is finite.
pub(crate) fn pose_is_finite(pose: &nalgebra::Isometry3<f64>) -> bool {
    pose.translation.vector.iter().all(|x| x.is_finite())
        && pose.rotation.coords.iter().all(|x| x.is_finite())
}
