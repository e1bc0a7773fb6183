//! The plant interface a mission runner drives: the simulated cell implements it, and so does
//! the perfect kinematic [`crate::fake::FakePlant`] used to test mission logic without physics.

use kinematics::{Joints, UrModel};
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

/// A body of the cell, as contacts name it.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum BodyRef {
    /// A robot link (the gripper's body is part of the link it is bolted to); `finger` for a
    /// finger link (pad and finger bar).
    Link {
        /// The URDF link name.
        link: String,
        /// Whether it is a finger.
        finger: bool,
    },
    /// A cube of the scene.
    Cube(String),
    /// A table of the scene.
    Table(String),
    /// The floor.
    Floor,
}

impl std::fmt::Display for BodyRef {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            BodyRef::Link { link, .. } => write!(f, "{link}"),
            BodyRef::Cube(name) => write!(f, "cube {name}"),
            BodyRef::Table(name) => write!(f, "table {name}"),
            BodyRef::Floor => f.write_str("the floor"),
        }
    }
}

/// Two bodies touching: the solver pushed them apart in the last step.
#[derive(Debug, Clone, PartialEq)]
pub struct Contact {
    /// One body (a robot link whenever one of the two is).
    pub a: BodyRef,
    /// The other.
    pub b: BodyRef,
    /// The normal force between them, N (the contact impulses over dt).
    pub force_n: f64,
    /// Their distance now from a fresh geometric query, m (0 when they touch or overlap):
    /// the solver may push on a pair a few millimetres apart (a speculative contact, or a
    /// contact point recycled from an earlier step), which this tells apart from a touch.
    pub distance_m: f64,
}

/// A contact force on the robot: where it acts and how hard, in the world frame.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactForce {
    /// The robot link it acts on.
    pub link: String,
    /// Whether that link is a finger (pad and finger bar).
    pub finger: bool,
    /// The kinematic frame that link rides on: `i` in 1..=6 is the one joint `i` turns (6 is
    /// `tool0`, which the gripper rides on).
    pub frame: usize,
    /// The point it acts at, m.
    pub point_m: [f64; 3],
    /// The force on the robot (normal and friction), N: the contact impulses of the last
    /// step over dt.
    pub force_n: [f64; 3],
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
    /// Every pair of bodies touching now (the solver applied a force between them in the
    /// last step), pairs of two fixed bodies excepted; empty by default (a plant that cannot
    /// tell).
    fn contacts(&self) -> Vec<Contact> {
        Vec::new()
    }
    /// Every contact force on the robot's links and fingers in the last step (what the
    /// joints feel beyond the arm's own dynamics: a UR's model-based collision detection
    /// estimates exactly these torques); `None` by default (a plant that cannot tell).
    fn robot_contact_forces(&self) -> Option<Vec<ContactForce>> {
        None
    }
    /// The robot's collision shapes on the frames of `model`, the fingers at
    /// `gripper_width_m`, for collision-checked planning; `None` by default (a plant without
    /// geometry: plans are then not checked for collisions).
    fn robot_shapes(
        &self,
        _model: &UrModel,
        _gripper_width_m: f64,
    ) -> Option<geometry::RobotShapes> {
        None
    }
    /// A capture of the scene's camera `camera` now (`None` by default: a plant without
    /// cameras, or no such camera). The camera perception's only input.
    fn capture(&mut self, _camera: &str) -> Option<vision::Capture> {
        None
    }
    /// Starts (`running`) or stops the conveyor `name`; false if the plant has no such
    /// conveyor (the default: a plant without conveyors).
    fn run_conveyor(&mut self, _name: &str, _running: bool) -> bool {
        false
    }
    /// The controller entered `phase` of task `task` (1-based): for recorders and logs. The
    /// default ignores it.
    fn phase(&mut self, _task: usize, _phase: &str) {}
    /// Pose of the robot's DH `base` frame in the world.
    fn world_from_base(&self) -> Isometry3<f64>;
    /// Advance one step of [`Plant::dt_s`].
    fn step(&mut self) -> Result<(), PlantError>;
}
