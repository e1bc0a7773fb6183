//! The plant interface a mission runner drives: the simulated cell implements it, and so does
//! the perfect kinematic [`crate::fake::FakePlant`] used to test mission logic without physics.

use kinematics::Joints;
use nalgebra::Isometry3;

use crate::gripper::GripperCommand;
use crate::servo::ArmCommand;

/// Why a plant could not step. A plant that stepped but did something unwanted (a dropped
/// cube) is not an error: the mission judges that from observations.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlantError {
    /// A body's state became NaN or infinite.
    #[error("non-finite state of {body} at step {step}")]
    NonFinite {
        /// Step index at which it was detected.
        step: u64,
        /// Name of the body (link, cube, "arm command", ...).
        body: String,
    },
    /// A body moves implausibly fast (the simulation is blowing up).
    #[error("{body} unstable at step {step}: {speed_m_s} m/s")]
    Unstable {
        /// Step index at which it was detected.
        step: u64,
        /// Name of the body.
        body: String,
        /// Its speed.
        speed_m_s: f64,
    },
    /// Anything else, described.
    #[error("{0}")]
    Other(String),
}

/// What one finger's pad does to the cubes it touches, summed over its contact points: the
/// force the solver applied in the last step (its impulses over dt).
#[derive(Debug, Clone, PartialEq)]
pub struct PadContact {
    /// The finger's link name (`rg2_left_finger`).
    pub finger: String,
    /// Normal (squeezing) force, N.
    pub normal_n: f64,
    /// Magnitude of the friction force in the contact plane, N.
    pub friction_n: f64,
    /// The cubes it touches.
    pub cubes: Vec<String>,
}

/// What the controller can see and do: a fixed-step plant with a UR arm in position-motor
/// mode, a force-limited two-finger gripper and cubes it can observe.
///
/// Commands take effect at the next [`Plant::step`] and stay in force until replaced.
pub trait Plant {
    /// Simulated time since the start.
    fn time_s(&self) -> f64;
    /// Length of one step.
    fn dt_s(&self) -> f64;
    /// Measured arm joint positions.
    fn arm_q(&self) -> Joints;
    /// Measured arm joint velocities.
    fn arm_qd(&self) -> Joints;
    /// Set the arm's joint motor targets.
    fn command_arm(&mut self, command: &ArmCommand);
    /// Set the gripper's target width, force limit and speed.
    fn command_gripper(&mut self, command: &GripperCommand);
    /// Measured width between the gripper pads.
    fn gripper_width_m(&self) -> f64;
    /// Ground-truth pose of cube `name` (`world_from_cube`), `None` if there is no such cube.
    /// The controller reads it only through [`crate::Perception`].
    fn cube_pose(&self, name: &str) -> Option<Isometry3<f64>>;
    /// Ground-truth linear and angular speed of cube `name` (m/s, rad/s), for judging whether
    /// it is at rest; `None` if the plant cannot tell (the default).
    fn cube_speed(&self, _name: &str) -> Option<(f64, f64)> {
        None
    }
    /// Each finger pad's contact forces on cubes in the last step, one entry per finger (empty
    /// by default: a plant that cannot tell).
    fn pad_contacts(&self) -> Vec<PadContact> {
        Vec::new()
    }
    /// Robot parts touching a table or the floor now, one sentence each (empty by default).
    fn robot_table_contacts(&self) -> Vec<String> {
        Vec::new()
    }
    /// The controller entered `phase` of task `task` (1-based): for recorders and logs. The
    /// default ignores it.
    fn phase(&mut self, _task: usize, _phase: &str) {}
    /// Pose of the robot's DH `base` frame in the world.
    fn world_from_base(&self) -> Isometry3<f64>;
    /// Advance one step of [`Plant::dt_s`].
    fn step(&mut self) -> Result<(), PlantError>;
}
