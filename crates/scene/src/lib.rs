//! The scene file schema and its validation: a TOML file (plus `--set key.path=VALUE`
//! overrides) becomes a validated, immutable [`Scene`] in SI units and radians, with z up and
//! every position in the world frame.
//!
//! This crate owns the scene's schema and defaults, the override syntax, the checks that make a
//! scene runnable (finite numbers, positive sizes and masses, cubes resting on a table top and not
//! overlapping, tasks naming existing cubes and tables, the robot standing on a table, the URDF
//! files existing, and the physics numbers, time step and time budgets within what a 32-bit
//! float simulation survives and a run can finish: [`MIN_DT_S`], [`MAX_GRAVITY_M_S2`], ...)
//! and the error messages, each naming the file and the key path. It reports every problem at
//! once rather than stopping at the first. The loaders return a [`ValidScene`], a scene that
//! says in its type that it passed validation (the simulator and the runner take one and do not
//! check again); [`Scene::validated`] re-checks a scene changed after loading (a perturbed
//! start) and makes it one.
//!
//! It also owns [`random`]: a seeded generator of random but feasible scenes in a given cell
//! (the project's main workload), whose distribution, guarantees and limits its doc states.
//!
//! It knows nothing of rapier, of URDF content (it only checks that the files exist), of
//! kinematics or reachability, or of time: a scene that validates may still describe a mission
//! that fails when it runs.
//!
//! ```
//! # fn main() -> Result<(), scene::SceneError> {
//! # let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data");
//! # let origin = dir.join("doc.toml");
//! let text = r#"
//! [robot]
//! urdf = "stub.urdf"
//! base_position_m = [0.0, 0.0, 0.70]
//! home_q_rad = [0.0, -1.57, 1.57, -1.57, -1.57, 0.0]
//! [gripper]
//! urdf = "stub.urdf"
//! [tables.center]
//! center_m = [0.0, 0.0]
//! [cubes.red]
//! position_m = [0.1, 0.0, 0.725]
//! [[missions]]
//! name = "nudge"
//! tasks = [{ cube = "red", table = "center", at_m = [-0.1, 0.0] }]
//! "#;
//! let scene = scene::Scene::from_toml_str(text, &origin, &["gripper.force_n=5".to_string()])?;
//! assert_eq!(scene.gripper.force_n, 5.0);
//! assert_eq!(scene.physics.dt_s, 1.0 / 120.0);
//! assert_eq!(scene.cubes["red"].size_m, 0.05);
//! # Ok(())
//! # }
//! ```
//!
//! Limitations: `--set` cannot append to arrays (it can replace one, or a value inside an
//! existing element: `missions[1].tasks[0].release_height_m=0.1`); relative paths are joined to
//! the scene file's folder lexically (`..` is removed without following symlinks); a `--set`
//! under `cubes.NAME` or `tables.NAME` with a new NAME adds that item (its other keys then take
//! their defaults or are reported missing).

// First, so that `section!` is in scope for the sections declared below.
#[macro_use]
mod section;

mod error;
mod keys;
mod line;
mod math;
mod mission;
mod overrides;
pub mod random;
mod read;
mod rng;
mod valid;
mod validate;
mod vision;

use std::collections::BTreeMap;
use std::path::{Component, Path, PathBuf};

use serde::Serialize;

pub use error::{Problem, SceneError};
pub use line::{Conveyor, Feeder, Piece};
pub use mission::{Inspect, Mission, Place, Rule, Task};
pub use overrides::split_key_value;
pub use valid::ValidScene;
pub use validate::{MAX_CAMERA_RATE_HZ, MAX_DEPTH_NOISE_M, MAX_DEPTH_RANGE_M, MAX_RESOLUTION_PX};
pub use validate::{
    MAX_CONTACT_DAMPING_RATIO, MAX_CONTACT_FREQUENCY_HZ, MAX_DRIVE_INERTIA_KG, MAX_DT_S,
    MAX_GRAVITY_M_S2, MAX_GRIP_FORCE_N, MAX_JOINT_GAIN, MAX_PREDICTION_DISTANCE_M,
    MAX_TCP_OFFSET_M, MAX_TIMEOUT_S, MIN_DT_S, OVERLAP_EPSILON_M, REST_TOLERANCE_M,
};
pub use vision::{COLOR_WORDS, Camera, color_of_word, color_word};

/// A scene: the cell (tables, cubes, robot, gripper), the numbers the simulation and
/// controller use, and the missions to run. Its fields are public, so a `Scene` may have been
/// edited past validation; [`ValidScene`] is one that has been validated (what the loaders
/// return and what the simulator and runner take), and it never changes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Scene {
    /// Simulation stepping and contact parameters (`[physics]`, optional).
    pub physics: Physics,
    /// The arm (`[robot]`, required).
    pub robot: Robot,
    /// The gripper mounted on the arm's flange (`[gripper]`, required).
    pub gripper: Gripper,
    /// Motion limits and clearances for planning (`[motion]`, optional).
    pub motion: Motion,
    /// Time limits (`[limits]`, optional).
    pub limits: Limits,
    /// How a placement is judged (`[verdict]`, optional).
    pub verdict: VerdictRules,
    /// Noise on what the controller is told about cube poses (`[perception]`, optional).
    pub perception: Perception,
    /// Random perturbation of the cubes' start poses (`[perturb]`, optional).
    pub perturb: Perturb,
    /// The cameras by name (`[cameras.NAME]`, optional; none by default). Not written when
    /// there are none, so a scene without cameras reads as it always did.
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub cameras: BTreeMap<String, Camera>,
    /// The tables by name (`[tables.NAME]`, required, at least one).
    pub tables: BTreeMap<String, Table>,
    /// The cubes by name (`[cubes.NAME]`; required, unless a feeder sends pieces). Not
    /// written when there are none (a line's scene).
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub cubes: BTreeMap<String, Cube>,
    /// The belt conveyors by name (`[conveyors.NAME]`, optional). Each is also in
    /// [`Scene::tables`] under its name (written only here).
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub conveyors: BTreeMap<String, Conveyor>,
    /// The feeders by name (`[feeders.NAME]`, optional).
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub feeders: BTreeMap<String, Feeder>,
    /// The pieces the feeders send, drawn once from them (`line`); not a scene key.
    #[serde(skip)]
    pub pieces: Vec<Piece>,
    /// The missions, in file order (`[[missions]]`, required, at least one).
    pub missions: Vec<Mission>,
    /// The file the scene came from (the `origin` given to [`Scene::from_toml_str`]).
    /// Not a scene key: it is not written by [`Scene::to_toml_string`].
    #[serde(skip)]
    pub source: Option<PathBuf>,
}

/// The largest `physics.solver_iterations` accepted.
const MAX_SOLVER_ITERATIONS: i64 = 1000;
/// The largest `motion.plan_max_samples`.
const MAX_PLAN_SAMPLES: i64 = 1_000_000;
/// The largest `motion.plan_budget_s`, s.
pub const MAX_PLAN_BUDGET_S: f64 = 60.0;
/// The largest `physics.internal_pgs_iterations` accepted.
const MAX_PGS_ITERATIONS: i64 = 100;

section! {
    /// `[physics]`: fixed-step simulation parameters.
    pub struct Physics {
        /// Fixed time step; default 1/120 s. Must be in [1e-4, 0.02] ([`MIN_DT_S`], [`MAX_DT_S`]).
        ///
        /// The default and [`Physics::solver_iterations`] are the cheapest pair measured that
        /// passes the quality suite's checks that any pair passes (`quality`; README,
        /// Performance): at 1/240 s with 4 substeps, a 2 kg cube at pad friction 1.2 slipped at
        /// 1.1 times Coulomb's bound, and 1/120 s with 4 or 6 substeps failed random scenes or the
        /// same cube.
        pub dt_s: f64 = 1.0 / 120.0,
        /// Solver substeps per step (rapier's `num_solver_iterations`); default 8 (960 substeps
        /// per second at the default step). Must be in 1..=1000.
        pub solver_iterations: usize = 8 => ranged(1, MAX_SOLVER_ITERATIONS),
        /// Contact softness natural frequency; default 120 Hz (stiffer than rapier's 30 Hz, which
        /// lets a 20 N grasp sink 11 mm into the cube). Must be in (0, 1e4]
        /// ([`MAX_CONTACT_FREQUENCY_HZ`]).
        pub contact_natural_frequency_hz: f64 = 120.0,
        /// Contact damping ratio; default 5.0 (rapier's default). Must be in (0, 1000]
        /// ([`MAX_CONTACT_DAMPING_RATIO`]).
        pub contact_damping_ratio: f64 = 5.0,
        /// Gravity in the world frame; default [0, 0, -9.81] m/s². Each component must be within
        /// ±1000 m/s² ([`MAX_GRAVITY_M_S2`]).
        pub gravity_m_s2: [f64; 3] = [0.0, 0.0, -9.81],
        /// Projected Gauss-Seidel sweeps per solver substep (rapier's
        /// `num_internal_pgs_iterations`); default 2. Must be in 1..=100.
        ///
        /// Why 2: the UR10e's grips at 1.1 times Coulomb's bound slipped at one sweep (3 of the
        /// `wide` preset's 200 scenes, the pads at 94-99 % of their friction while the planned
        /// load was 90 %), and pass at two; the UR5's 1000 `wide` scenes pass 999 at two (1000
        /// at one). Before the finger drive's inertia (`gripper.drive_inertia_kg`) more sweeps
        /// made the grips worse, not better: the cube rang between two light fingers.
        pub internal_pgs_iterations: usize = 2 => ranged(1, MAX_PGS_ITERATIONS),
        /// Projected Gauss-Seidel sweeps per substep while two cubes touch (a stack, or a cube
        /// leaning on another) and no pad touches a cube; default 8. Must be in 1..=100.
        ///
        /// Why: one sweep does not converge a stack whose cubes' masses differ by 10-30x (a
        /// 1.5 kg cube on a 0.07 kg one): the pair slid on the table at 2-6 mm/s after the
        /// release, the `wide` random preset's commonest failure (12 of 500 scenes; 1 of
        /// them left at 8 sweeps). rapier solves the whole world as one island while a
        /// multibody (the arm) is in it, so more sweeps everywhere would also change the held
        /// grips, where the project's friction figures were measured at one sweep and where
        /// 8 substeps x 4 sweeps measured worse (more slips at 1.1x Coulomb): the extra sweeps
        /// apply only while nothing is held. Set it to `internal_pgs_iterations` to turn it
        /// off.
        pub stack_pgs_iterations: usize = 8 => ranged(1, MAX_PGS_ITERATIONS),
        /// Solver substeps per step while two cubes touch, whether or not a pad holds one;
        /// default 16. Must be in 1..=1000. Equal to `solver_iterations`: off.
        ///
        /// Why: the stack's extra sweeps did not stop every heavy-on-light stack from creeping.
        /// With a 1-1.5 kg cube on a 0.07-0.23 kg one the pair still slid on the table or on
        /// the cube below at 2-5 mm/s, after the release or while another cube was carried
        /// (when the stack's sweeps are off, since a pad holds a cube): 6 of the 7 failures of
        /// the `wide` preset's 1000 scenes, and the `seed_cell` preset's seeds 237 and 411.
        /// rapier's substeps converge such a chain where its sweeps do not; at 16 all of them
        /// pass (docs/planning.md). The cost is paid only while a stack stands.
        pub stack_solver_iterations: usize = 16 => ranged(1, MAX_SOLVER_ITERATIONS),
        /// Solver substeps per step while the arm moves free: every cube asleep (still, so
        /// rapier leaves it out of the solve), the fingers still, no pad touching a cube and
        /// no joint near its limit; default 3. Must be in 1..=1000. Equal to `solver_iterations`: off.
        ///
        /// Why: a sleeping cube is not integrated at all, so no cube's physics depends on this
        /// count, and rapier rebuilds the arm's mass matrix every substep (half a step's cost).
        /// A cube wakes as soon as anything makes a contact with it (speculatively, within
        /// `prediction_distance_m`), and the next step is solved at `solver_iterations`. Why 3:
        /// at 2 the arm arrived at a grasp a little differently, and a 2 kg cube at 1.1x
        /// Coulomb's bound loaded one pad to 95 % of its cone (at 3, 4 and 8: 92-93 %; the
        /// `payload_feedforward` test in tests/suite/grasp.rs).
        pub free_solver_iterations: usize = 3 => ranged(1, MAX_SOLVER_ITERATIONS),
        /// Whether friction is also solved in the biased pass of each substep (rapier's
        /// `friction_in_bias_pass`); default true (rapier's default is false).
        ///
        /// Why: rapier integrates positions with the velocities of the biased pass and then
        /// removes the bias in a second pass. Without friction in the first pass, what a held
        /// cube needs from friction beyond the last step's warm start (its weight as the lift
        /// accelerates, the swing's inertia) is missing from the velocities that move it, so it
        /// creeps down the pads: 1 kg cubes slipped out of a 20 N grasp (friction could hold
        /// 32 N), and no grip up to 100 N carried them. With friction in both passes the
        /// smallest grip that carries them is within 10 % of Coulomb's bound (README, Physics).
        pub friction_in_bias_pass: bool = true,
        /// Distance within which speculative contacts are made; default 0.01 m (rapier's 0.02 m
        /// made empty contact rows for the open pads). Must be in (0, 0.1] m.
        pub prediction_distance_m: f64 = 0.01,
        /// Whether each pad-cube contact keeps its friction anchor from step to step (the
        /// cube's pose in the pad's frame where the contact began), so that static friction
        /// holds the cube there and not merely where the last step left it; default true.
        ///
        /// Why: rapier re-anchors a contact's friction at every narrow-phase update, and for a
        /// pad-cube pair that is every step, so whatever tangential drift a step leaves is
        /// forgiven: a cube held perfectly still crept 0.37 µm per step toward the palm, at any
        /// grip, friction, gravity, pad size or servo stiffness, 0.2-1 mm per carry, and turned
        /// up to 3.7° with the pads' friction wound up to 87 % of mu N. With the anchors kept the
        /// friction is still bounded by mu N per contact, and a slip re-anchors (friction at
        /// 95 % of mu N with 20 µm of drift, or 0.5 mm of drift: the sim crate's
        /// `PAD_ANCHOR_STICK_M` and `PAD_ANCHOR_SLIP_M`; README, Physics).
        pub pad_friction_anchors: bool = true,
    }
    // The order these keys have always been read in, which problems are reported in and an
    // unknown key's message lists them in.
    read_order(
        solver_iterations,
        internal_pgs_iterations,
        dt_s,
        friction_in_bias_pass,
        prediction_distance_m,
        pad_friction_anchors,
        contact_natural_frequency_hz,
        contact_damping_ratio,
        gravity_m_s2,
        stack_pgs_iterations,
        free_solver_iterations,
        stack_solver_iterations,
    );
}

/// The arms `robot.model` may name: the Universal Robots CB3 and e-Series six-axis arms whose
/// DH parameters the controller knows.
pub const ROBOT_MODELS: [&str; 6] = ["ur3", "ur5", "ur10", "ur3e", "ur5e", "ur10e"];

section! {
    /// `[robot]`: the arm and where it stands.
    pub struct Robot {
        /// Which Universal Robots arm the URDF describes, for the controller's DH model: one of
        /// [`ROBOT_MODELS`]; default `"ur5"`. The cell checks it against the URDF's own forward
        /// kinematics when it is built, so a mismatch is an error rather than a wrong answer.
        pub model: String = "ur5".to_string(),
        /// The arm's URDF; required. A relative path in the file is resolved against the scene
        /// file's folder, so the loaded value is absolute.
        pub urdf: PathBuf = PathBuf::new() => required,
        /// World position of the URDF's root link (`base_link`); required. Must be on a table top.
        pub base_position_m: [f64; 3] = [0.0; 3] => required,
        /// Rotation of the base about world z; default 0 rad.
        pub base_yaw_rad: f64 = 0.0,
        /// Joint positions at the start, `shoulder_pan_joint` .. `wrist_3_joint`; required.
        pub home_q_rad: [f64; 6] = [0.0; 6] => required,
        /// Joint position-motor stiffness; default 1e4 N·m/rad. Must be in (0, 1e12]
        /// ([`MAX_JOINT_GAIN`]).
        pub joint_stiffness_nm_rad: f64 = Self::DEFAULT_JOINT_STIFFNESS_NM_RAD,
        /// Joint position-motor damping; default 2·sqrt(`joint_stiffness_nm_rad` · 10 kg·m²)
        /// N·m·s/rad ([`Robot::default_damping_nms_rad`]; computed from the stiffness actually
        /// loaded, overrides included). Must be in [0, 1e12] ([`MAX_JOINT_GAIN`]).
        pub joint_damping_nms_rad: f64 = Self::default_damping_nms_rad(joint_stiffness_nm_rad),
        /// The arm link the gripper's root link is fixed to; default `"tool0"`.
        /// (The tool centre point is [`Gripper::tcp_link`].)
        pub flange_link: String = "tool0".to_string(),
        /// Whether the arm's controller compensates the weight of the robot's own links; default
        /// true, as a UR controller does (it knows its link masses). A carried cube's weight is
        /// not part of it: it acts through the contacts, and the joint servo holds it (see
        /// [`Robot::payload_feedforward`]).
        pub gravity_compensation: bool = true,
        /// Whether the arm's controller feeds a gripped cube's weight (its `mass_kg`) forward to
        /// the joint servo, ramped in while the grip settles and out from the release, as a UR
        /// program sets its payload after a grip; default true. False: the servo's integral
        /// term alone takes the weight, once the lift has begun, and the arm sags and rocks as
        /// it does (2 kg cubes at pad friction 0.8 then need 1.13x Coulomb's bound instead of
        /// 1.09x; README, Physics). The cube is carried by the pads' friction either way.
        pub payload_feedforward: bool = true,
        /// The protective stop: when a joint's measured torque departs from what the arm's model
        /// expects (the held cube's weight through the arm, with the links' own weight
        /// compensated) by more than this, the arm stops where it is and the task fails with
        /// `protective_stop`, as a UR's does when it senses a collision in its joint currents.
        /// Per joint, `shoulder_pan_joint` .. `wrist_3_joint`; default
        /// [`Robot::DEFAULT_PROTECTIVE_STOP_TORQUE_NM`]. Each must be positive.
        pub protective_stop_torque_nm: [f64; 6] = Self::DEFAULT_PROTECTIVE_STOP_TORQUE_NM,
        /// A joint farther than this from where it is commanded ... (`following_error_time_s`);
        /// default 0.05 rad. Must be positive.
        pub following_error_rad: f64 = 0.05,
        /// ... for longer than this is `blocked`; default 0.5 s. Must be positive.
        pub following_error_time_s: f64 = 0.5,
    }
    /// The optional fields at their defaults; the required ones (`urdf`, `base_position_m`,
    /// `home_q_rad`) empty or zero.
    impl Default;
    // The stiffness first, as it has always been read (problems are reported in this order and an
    // unknown key's message lists the keys in it).
    read_order(
        joint_stiffness_nm_rad,
        model,
        urdf,
        base_position_m,
        base_yaw_rad,
        home_q_rad,
        joint_damping_nms_rad,
        flange_link,
        gravity_compensation,
        payload_feedforward,
        protective_stop_torque_nm,
        following_error_rad,
        following_error_time_s,
    );
}

impl Robot {
    /// The default protective-stop torque deviation per joint, N·m: a tenth of each UR5
    /// joint's rated torque (150, 150, 150, 28, 28, 28 N·m, robot-facts 2.4) on the big
    /// joints, a fifth on the wrist. In the seed's missions the largest deviation measured
    /// (inertia of the accelerating links, servo lag) stays below a third of these
    /// (README, Reliability); a hit on a table reaches them within a few steps.
    pub const DEFAULT_PROTECTIVE_STOP_TORQUE_NM: [f64; 6] = [15.0, 15.0, 15.0, 5.6, 5.6, 5.6];

    /// The default stiffness, 1e4 N·m/rad.
    ///
    /// Why not stiffer: with 1e5 N·m/rad (and the old damping of 2·sqrt(k)) the pads shook
    /// a held cube loose (the light wrist links' servo frequency sqrt(k / I) is then several
    /// hundred hertz for I of about 0.01 kg·m², not far below the 960 Hz substep rate): a 0.8 N grip (1.3x Coulomb's bound for the default cube)
    /// let the cube slide 11 mm down the pads during a 0.1 m lift, although the same grip
    /// held it still for 5 s. With 1e4 and the damping below it slides 0.3 mm, and the
    /// mission's smallest passing grip fell from 1.5 N to 0.65 N (Coulomb: 0.61 N, 0.64 N
    /// with the lift's 0.5 m/s² acceleration). Placement stays at 0.3 mm: the servo's
    /// velocity feed-forward and integral term do the tracking, not the stiffness.
    pub const DEFAULT_JOINT_STIFFNESS_NM_RAD: f64 = 1e4;

    /// The inertia for which the default damping is critical, kg·m²: above every UR5 joint's
    /// reflected inertia (the shoulder with the arm stretched out is about 4 kg·m²), so
    /// every joint's servo is overdamped, as a velocity-loop drive is.
    pub const DAMPING_REFERENCE_INERTIA_KG_M2: f64 = 10.0;

    /// The default damping for a stiffness `k`: 2·sqrt(k · 10 kg·m²), critical for
    /// [`Robot::DAMPING_REFERENCE_INERTIA_KG_M2`] (632 N·m·s/rad for the default 1e4
    /// N·m/rad). Measured (0.8 N grip, 0.1 m lift): damping 400 to 2000 holds the cube to
    /// 0.3 mm at k = 1e4; 20 to 200 lets it slide 6 to 13 mm.
    pub fn default_damping_nms_rad(joint_stiffness_nm_rad: f64) -> f64 {
        2.0 * (joint_stiffness_nm_rad.max(0.0) * Self::DAMPING_REFERENCE_INERTIA_KG_M2).sqrt()
    }
}

section! {
    /// `[gripper]`: the two-finger gripper.
    pub struct Gripper {
        /// The gripper's URDF; required, resolved like [`Robot::urdf`].
        pub urdf: PathBuf = PathBuf::new() => required,
        /// Grip force limit; default 20 N (the RG2's nominal maximum is 40 N). Must be in
        /// (0, 100] N ([`MAX_GRIP_FORCE_N`]).
        pub force_n: f64 = 20.0,
        /// Finger closing speed; default 0.05 m/s. Must be positive.
        pub speed_m_s: f64 = 0.05,
        /// Pad friction coefficient; default 0.8. Must be >= 0.
        pub pad_friction: f64 = 0.8,
        /// The finger drive's inertia as each pad feels it along the closing axis (the motor
        /// and gear train reflected through the linkage, MuJoCo's `armature`): added to the
        /// finger joints' inertia, not to their weight. Default 0.1 kg; within [0, 10] kg
        /// ([`MAX_DRIVE_INERTIA_KG`]). Why it matters: `sim`'s gripper.
        pub drive_inertia_kg: f64 = 0.1,
        /// Width the fingers open to before a grasp; default 0.08 m. Must be positive and wider
        /// than every cube a task moves.
        pub open_width_m: f64 = 0.08,
        /// The gripper link the tool centre point is fixed to; default `"rg2_tcp"`.
        pub tcp_link: String = "rg2_tcp".to_string(),
        /// The tool centre point's position in the frame of [`Gripper::tcp_link`] (same axes);
        /// default `[0, 0, 0]` m: the TCP is the link's origin. For a URDF without a TCP link
        /// (the vendor-style RG2 has none) it puts the TCP between the pads. Each component must
        /// be within +-1 m ([`MAX_TCP_OFFSET_M`]).
        pub tcp_offset_m: [f64; 3] = [0.0; 3],
        /// The gripper links whose colliders are the pads: they get `pad_friction`, their contacts
        /// with a cube are the grasp's, and the width is measured between them. Default empty:
        /// chosen by the simulator (the moving links that keep their orientation over the stroke,
        /// as a parallel gripper's fingertips do; every moving link if none does). Names must be
        /// unique; the simulator checks that they are moving links of the gripper.
        pub pad_links: Vec<String> = Vec::new(),
    }
    /// The optional fields at their defaults; `urdf` (required) empty.
    impl Default;
}

section! {
    /// `[motion]`: speed limits and clearances for planned motions.
    pub struct Motion {
        /// Joint speed limit; default 0.5 rad/s. Must be positive.
        pub joint_speed_rad_s: f64 = 0.5,
        /// Joint acceleration limit; default 1.0 rad/s². Must be positive.
        pub joint_accel_rad_s2: f64 = 1.0,
        /// Tool speed limit on straight-line moves; default 0.1 m/s. Must be positive.
        pub cartesian_speed_m_s: f64 = 0.1,
        /// Pre-grasp and pre-place height above the grasp/place pose; default 0.10 m. Must be >= 0.
        pub approach_height_m: f64 = 0.10,
        /// Carry height above the highest thing passed over; default 0.10 m. Must be >= 0.
        pub carry_clearance_m: f64 = 0.10,
        /// Smallest distance a planned joint move keeps between the robot (or the cube it holds)
        /// and anything else; default 0.01 m. Must be >= 0.
        pub clearance_m: f64 = 0.01,
        /// Smallest distance the straight lines near a cube (descend, lift, place, retreat) keep;
        /// default 0.002 m. Must be >= 0.
        pub approach_clearance_m: f64 = 0.002,
        /// Wall-clock budget of one sampling-based path search (RRT-Connect, tried when no
        /// template move is clear), s; default 1.0. Must be in (0, 60] ([`MAX_PLAN_BUDGET_S`]).
        /// The sample budget below ends a search first on any machine this project targets, so
        /// a run stays deterministic; this one bounds the worst case.
        pub plan_budget_s: f64 = 1.0,
        /// Sample budget of one path search: it gives up after this many random samples;
        /// default 2000. Must be in 1..=1000000.
        pub plan_max_samples: usize = 2000 => ranged(1, MAX_PLAN_SAMPLES),
    }
}

section! {
    /// `[limits]`: how long a task or mission may take (simulated time).
    pub struct Limits {
        /// Per task; default 60 s. Must be in (0, 3600] ([`MAX_TIMEOUT_S`]).
        pub task_timeout_s: f64 = 60.0,
        /// Per mission; default 400 s. Must be in (0, 3600] ([`MAX_TIMEOUT_S`]): it bounds the
        /// length of every run, settle included.
        pub mission_timeout_s: f64 = 400.0,
    }
}

section! {
    /// `[verdict]`: when a placed cube counts as placed.
    pub struct VerdictRules {
        /// Allowed horizontal distance from the target; default 0.005 m. Must be positive.
        pub tolerance_xy_m: f64 = 0.005,
        /// Allowed vertical distance from the target; default 0.003 m. Must be positive.
        pub tolerance_z_m: f64 = 0.003,
        /// Allowed tilt of the cube's z axis from world z; default 3 deg. Must be in (0, 90).
        pub tilt_tolerance_deg: f64 = 3.0,
        /// Time the cell is left alone before judging; default 2 s. Must be >= 0.
        pub settle_s: f64 = 2.0,
        /// A cube is at rest below this speed; default 0.002 m/s. Must be positive.
        pub rest_speed_m_s: f64 = 0.002,
        /// A cube not handled by a task may move at most this far; default 0.005 m. Must be
        /// positive.
        pub disturb_tolerance_m: f64 = 0.005,
    }
}

section! {
    /// `[perception]`: how the controller learns the cube poses: the truth with noise added
    /// (the default), or a camera's pixels.
    pub struct Perception {
        /// Standard deviation of the position noise in x and y; default 0 m. Must be >= 0.
        /// Only with `source = "truth"`.
        pub position_noise_m: f64 = 0.0,
        /// Standard deviation of the yaw noise; default 0 rad. Must be >= 0. Only with
        /// `source = "truth"`.
        pub yaw_noise_rad: f64 = 0.0,
        /// `"truth"` (default: the simulator's poses plus the noise above) or `"camera"`
        /// (cubes found in the pixels of [`Perception::camera`]; never the truth).
        #[serde(skip_serializing_if = "Perception::is_truth")]
        pub source: String = "truth".to_string(),
        /// The camera perception looks through; default empty: the scene's only camera.
        #[serde(skip_serializing_if = "String::is_empty")]
        pub camera: String = String::new(),
        /// The colour classes a camera's pixels are segmented into, by name, RGB in [0, 1];
        /// default empty: one per distinct cube `color_rgb`, named by the cube's colour word
        /// (`red1` gives `red`) or else the cube's name.
        #[serde(skip_serializing_if = "BTreeMap::is_empty")]
        pub classes: BTreeMap<String, [f64; 3]> = BTreeMap::new(),
    }
}

impl Perception {
    /// Whether `source` is the default, `"truth"` (for serde).
    fn is_truth(source: &str) -> bool {
        source == "truth"
    }

    /// Whether the controller looks through a camera (`source = "camera"`).
    pub fn uses_camera(&self) -> bool {
        self.source == "camera"
    }
}

section! {
    /// `[perturb]`: random changes to the cubes' start poses (seeded by the runner).
    pub struct Perturb {
        /// Half-width of the uniform shift in x and y; default 0 m. Must be >= 0.
        pub position_m: f64 = 0.0,
        /// Half-width of the uniform yaw change; default 0 rad. Must be >= 0.
        pub yaw_rad: f64 = 0.0,
    }
}

section! {
    /// `[tables.NAME]`: a table, a solid block from the floor (z = 0) to its top, axis-aligned.
    pub struct Table {
        /// World x, y of the top's centre; required.
        pub center_m: [f64; 2] = [0.0, 0.0] => required,
        /// Height of the top; default 0.70 m. Must be positive.
        pub top_z_m: f64 = 0.70,
        /// Extent of the top in x and y; default [0.4, 0.4] m. Must be positive.
        pub size_m: [f64; 2] = [0.4, 0.4],
        /// Friction coefficient of the top; default 0.5. Must be >= 0.
        pub friction: f64 = 0.5,
    }
    /// The optional fields at their defaults; `center_m` (required) at the origin.
    impl Default;
}

section! {
    /// `[cubes.NAME]`: a cube, which must start resting on a table top.
    pub struct Cube {
        /// World position of the cube's centre at the start; required.
        pub position_m: [f64; 3] = [0.0; 3] => required,
        /// Rotation about world z at the start; default 0 rad.
        pub yaw_rad: f64 = 0.0,
        /// Edge length; default 0.05 m. Must be positive.
        pub size_m: f64 = 0.05,
        /// Mass; default 0.1 kg. Must be positive.
        pub mass_kg: f64 = 0.1,
        /// Friction coefficient against tables and other cubes; default 0.5. Must be >= 0.
        pub friction: f64 = 0.5,
        /// Display colour, each component in [0, 1]; default by the colour word the name starts
        /// with (`red`, `red1`, `green_small`; [`COLOR_WORDS`]), grey for other names.
        pub color_rgb: [f64; 3] = Cube::default_color_rgb(name),
    }
    /// The optional fields at their defaults (grey); `position_m` (required) at the origin.
    impl Default;
    // The colour's default depends on the cube's name, which is the cube's key in `[cubes]`, not
    // one of its fields: `read` takes it, and `Default` (no name) gives grey.
    context(name: &str = "");
}

impl Cube {
    /// The default colour of a cube called `name`: that of the colour word its name starts
    /// with (`red`, `red1`, `green_small`: [`COLOR_WORDS`], [`color_word`]), else grey.
    pub fn default_color_rgb(name: &str) -> [f64; 3] {
        color_word(name)
            .and_then(color_of_word)
            .unwrap_or([0.5, 0.5, 0.5])
    }
}

impl Scene {
    /// Reads, overrides and validates the scene file at `path`.
    ///
    /// `overrides` are `key.path=VALUE` strings as given to `--set` (VALUE in TOML syntax),
    /// applied in order before validation. Relative URDF paths are resolved against the
    /// folder of `path`.
    pub fn load(path: &Path, overrides: &[String]) -> Result<ValidScene, SceneError> {
        let text = std::fs::read_to_string(path).map_err(|source| SceneError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_toml_str(&text, path, overrides)
    }

    /// Parses, overrides and validates scene `text`. `origin` is the file name used in
    /// messages, and its folder is the base for relative paths in the scene.
    pub fn from_toml_str(
        text: &str,
        origin: &Path,
        overrides: &[String],
    ) -> Result<ValidScene, SceneError> {
        let mut root: toml::Table = text.parse().map_err(|e: toml::de::Error| {
            let (line, column) = e
                .span()
                .map_or((1, 1), |span| error::line_column(text, span.start));
            SceneError::Syntax {
                file: origin.to_path_buf(),
                line,
                column,
                message: e.message().replace('\n', " "),
            }
        })?;

        let mut problems = Vec::new();
        let applied = overrides::apply(&mut root, overrides, &mut problems);
        let read::Parsed { mut scene, broken } = read::scene(&root, &mut problems);
        let base = base_folder(origin);
        scene.robot.urdf = resolve(&base, &scene.robot.urdf);
        scene.gripper.urdf = resolve(&base, &scene.gripper.urdf);
        scene.source = Some(origin.to_path_buf());
        validate::check(&scene, &broken, &mut problems);
        validate::check_files(&scene, &broken, &mut problems);
        overrides::annotate(&applied, &mut problems);

        if problems.is_empty() {
            Ok(ValidScene::checked(scene))
        } else {
            Err(SceneError::Problems {
                file: origin.to_path_buf(),
                problems,
            })
        }
    }

    /// Checks a scene that was changed after loading (a perturbed start, a sweep's variant)
    /// as the loader checks a file: every number's range, the layout (cubes resting on a table,
    /// inside nothing, overlapping nothing) and the missions' references. The URDF files are
    /// not looked at again. The error names [`Scene::source`] (or `<scene>`).
    /// [`Scene::validated`] does the same and returns the scene as a [`ValidScene`].
    pub fn validate(&self) -> Result<(), SceneError> {
        let mut problems = Vec::new();
        validate::check(self, &read::Broken::default(), &mut problems);
        if problems.is_empty() {
            Ok(())
        } else {
            Err(SceneError::Problems {
                file: self
                    .source
                    .clone()
                    .unwrap_or_else(|| PathBuf::from("<scene>")),
                problems,
            })
        }
    }

    /// The resolved scene as TOML (every default filled in, paths absolute), for reports.
    /// Loading it again gives the same scene (apart from [`Scene::source`]).
    pub fn to_toml_string(&self) -> String {
        let header = match &self.source {
            Some(source) => format!(
                "# Resolved scene, loaded from {}\n",
                source.display().to_string().replace(['\n', '\r'], " ")
            ),
            None => "# Resolved scene\n".to_string(),
        };
        // A conveyor is written once, as a conveyor, not again as the table it also is.
        let mut scene = self.clone();
        scene
            .tables
            .retain(|name, _| !self.conveyors.contains_key(name));
        match toml::to_string(&scene) {
            Ok(body) => header + &body,
            // Only a path that is not UTF-8 can fail here; say so rather than panic.
            Err(e) => format!("{header}# could not write the scene as TOML: {e}\n"),
        }
    }
}

impl Scene {
    /// The resolved scene as TOML like [`Scene::to_toml_string`], but with its file paths
    /// written relative to `folder` (where they can be: a path on another drive stays
    /// absolute), so the text does not depend on where the checkout is: saved into `folder`,
    /// it loads again as the same scene. Reports use the scene file's own folder.
    pub fn to_toml_string_relative_to(&self, folder: &Path) -> String {
        let folder = std::path::absolute(folder).unwrap_or_else(|_| folder.to_path_buf());
        let mut scene = self.clone();
        scene.robot.urdf = relative(&folder, &scene.robot.urdf);
        scene.gripper.urdf = relative(&folder, &scene.gripper.urdf);
        scene.to_toml_string()
    }

    /// The folder of the file the scene came from (the base of its relative paths), if any.
    pub fn source_folder(&self) -> Option<PathBuf> {
        self.source.as_deref().map(base_folder)
    }
}

/// `path` relative to the absolute folder `base`, lexically (both are normalised absolute
/// paths here); `path` itself when they share no root or it is empty.
fn relative(base: &Path, path: &Path) -> PathBuf {
    if path.as_os_str().is_empty() || !path.is_absolute() {
        return path.to_path_buf();
    }
    let base = resolve(Path::new("/"), base);
    let base: Vec<Component> = base.components().collect();
    let target: Vec<Component> = path.components().collect();
    if base.first() != target.first() {
        return path.to_path_buf();
    }
    let common = base.iter().zip(&target).take_while(|(a, b)| a == b).count();
    let mut out = PathBuf::new();
    for _ in common..base.len() {
        out.push("..");
    }
    for component in &target[common..] {
        out.push(component);
    }
    out
}

/// The absolute folder that relative paths in a scene from `origin` are resolved against.
fn base_folder(origin: &Path) -> PathBuf {
    let folder = match origin.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    std::path::absolute(folder).unwrap_or_else(|_| folder.to_path_buf())
}

/// `path` joined to `base` unless absolute, with `.` and `..` removed lexically.
/// An empty path (a missing required key) stays empty.
fn resolve(base: &Path, path: &Path) -> PathBuf {
    if path.as_os_str().is_empty() {
        return PathBuf::new();
    }
    let joined = base.join(path);
    let mut out = PathBuf::new();
    for component in joined.components() {
        match component {
            Component::CurDir => {}
            Component::ParentDir => {
                if !matches!(out.components().next_back(), Some(Component::Normal(_))) || !out.pop()
                {
                    out.push(component);
                }
            }
            other => out.push(other),
        }
    }
    out
}

#[cfg(test)]
mod tests;
