//! The simulated cell: arm + gripper multibody, tables, cubes and floor in one rapier world.
//!
//! [`Cell`] and its step live here; each of its jobs has its own module:
//!
//! - `build`: world assembly (physics parameters, floor, tables, cubes, start pose);
//! - `robot`: the URDFs checked and loaded as one multibody, and its joint and frame lookup;
//! - `joint`: one multibody joint's coordinate, rate and motor;
//! - `arm`: the arm's motors and limits;
//! - `width`: how the gripper's width follows from its driven joint (pads, width table);
//! - `gripper`: the finger servo, the `<mimic>` followers and the measured width;
//! - `friction`: the materials and the contact hook that gives each pair its friction;
//! - `observe`: poses, cubes and the robot's shapes for planning;
//! - `contacts`: pad forces, touching pairs and contact forces on the robot;
//! - `hash`: the state hash;
//! - `line`: the conveyors' belts and the feeders.

mod arm;
mod build;
mod contacts;
mod friction;
mod gripper;
mod hash;
mod joint;
mod line;
mod observe;
mod robot;
mod self_pairs;
mod width;

use std::collections::HashMap;
use std::path::PathBuf;

use rapier3d::prelude::*;
use scene::{Scene, ValidScene};

use crate::SimError;

pub use build::BuildOrder;
pub use contacts::{RobotTableContact, SelfContact};
pub use friction::ROBOT_FRICTION;

/// The name of the arm's flange frame (ROS-Industrial: z out of the flange).
pub const TOOL0_LINK: &str = "tool0";
/// The name of the arm's mounting frame, placed at the scene's base pose.
pub const BASE_LINK: &str = "base_link";
/// The number of arm joints (the UR family).
pub const ARM_DOF: usize = 6;

/// Fastest any body may move before the state counts as unstable, m/s.
pub const MAX_SANE_SPEED_M_S: f64 = 20.0;

/// Millimetres per metre, for messages.
const MM_PER_M: f64 = 1e3;

/// A command refused for a non-finite value, reported by the next step.
#[derive(Clone, Debug)]
struct RefusedCommand {
    /// `arm command` or `gripper command`.
    command: &'static str,
    /// The offending field, e.g. `width_m` or `q_target[1]`.
    field: String,
}

/// The simulated cell. Built from a [`ValidScene`]; all mutable state lives here.
pub struct Cell {
    world: PhysicsWorld,
    materials: friction::Materials,
    /// The solver's sweeps per substep, by what is in contact ([`Cell::solver_sweeps`]).
    sweeps: Sweeps,
    /// Steps taken at each [`SolverLevel`].
    level_steps: [u64; 3],
    step: u64,
    arm: arm::Arm,
    gripper: gripper::Gripper,
    /// Every robot collider, for [`Cell::robot_shapes`] and the contact forces on the robot.
    robot_parts: Vec<robot::RobotCollider>,
    /// The robot's colliders other than the pads.
    robot_colliders: Vec<ColliderHandle>,
    /// The links joined by a movable joint (parent, child), after fixed links were merged.
    adjacent_links: Vec<(String, String)>,
    /// The pairs of links that collide with each other in the physics.
    self_contacts: Vec<(String, String)>,
    /// The floor and the tables.
    fixtures: Vec<build::Fixture>,
    /// The cubes, in scene order.
    cubes: Vec<build::CubeBody>,
    /// Every body's display name (`floor`, `table front`, `cube red`, `link wrist_1_link`).
    body_names: HashMap<RigidBodyHandle, String>,
    frames: robot::Frames,
    warnings: Vec<String>,
    /// The first command refused since the last step.
    refused: Option<RefusedCommand>,
    /// The belts and feeders (`line`).
    line: line::Line,
}

fn dyn_err(body: &str, message: impl Into<String>) -> SimError {
    SimError::Build {
        element: body.to_string(),
        message: message.into(),
    }
}

/// The fingers move slower than this for a step to be [`SolverLevel::Free`], m/s: a grasp
/// closes at full substeps from its first millimetre, so the pads meet the cube the same way
/// whatever the free level is (closing at 2 substeps, a 1 kg cube at 1.07 times Coulomb's
/// bound met the pads differently and slipped).
const FREE_FINGER_RATE_M_S: f64 = 1e-3;

/// The scene's solver levels (`Cell::solver_level`): substeps and sweeps per substep.
#[derive(Debug, Clone, Copy)]
pub(super) struct Sweeps {
    /// `physics.internal_pgs_iterations`.
    pub base: usize,
    /// `physics.stack_pgs_iterations`.
    pub stack: usize,
    /// `physics.stack_solver_iterations`.
    pub stack_substeps: usize,
    /// `physics.solver_iterations`.
    pub substeps: usize,
    /// `physics.free_solver_iterations`.
    pub free_substeps: usize,
}

/// What the solver spends on a step, chosen by [`Cell::step`] from the state before it: what
/// touches, what sleeps, the fingers' rate and whether a joint limit is armed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SolverLevel {
    /// Every cube asleep and no pad touching one: `free_solver_iterations` substeps.
    Free,
    /// Anything else, but no stack: `solver_iterations` x `internal_pgs_iterations`.
    Contact,
    /// Two cubes touch: `stack_solver_iterations` x `stack_pgs_iterations`, or x
    /// `internal_pgs_iterations` while a pad touches a cube (the grips keep the contact level's
    /// sweeps).
    Stack,
}

impl SolverLevel {
    /// The level's name in reports: `free`, `contact`, `stack`.
    pub fn name(self) -> &'static str {
        match self {
            SolverLevel::Free => "free",
            SolverLevel::Contact => "contact",
            SolverLevel::Stack => "stack",
        }
    }
}

impl Cell {
    /// Builds the cell: floor, tables, cubes, and the arm with the gripper on `tool0`, put in
    /// the scene's home pose before the first step.
    ///
    /// The scene is a [`ValidScene`]: a scene built or edited in code was held to the same
    /// bounds as a scene file when it became one ([`Scene::validated`]), so its numbers cannot
    /// reach rapier out of range, and it is not checked again here.
    pub fn new(scene: &ValidScene) -> Result<Self, SimError> {
        Self::with_search_path(scene, &[])
    }

    /// Like [`Cell::new`], with extra folders to resolve `package://` mesh paths.
    pub fn with_search_path(scene: &ValidScene, search_path: &[PathBuf]) -> Result<Self, SimError> {
        Self::build(scene, search_path, &BuildOrder::default())
    }

    /// Like [`Cell::new`], with the bodies put into rapier's world in `order`: for tests that
    /// a run does not depend on the order rapier keeps its bodies in (it solves their
    /// constraints in that order).
    pub fn with_order(scene: &ValidScene, order: &BuildOrder) -> Result<Self, SimError> {
        Self::build(scene, &[], order)
    }

    /// Like [`Cell::new`] but from a [`Scene`] that need not be valid: for tests of the guards
    /// that stop a run when the state turns non-finite or absurdly fast, which validation
    /// would otherwise keep out of reach. A scene outside validation's bounds may make rapier
    /// panic; use [`Cell::new`].
    pub fn new_unchecked(scene: &Scene) -> Result<Self, SimError> {
        Self::build(scene, &[], &BuildOrder::default())
    }

    /// Advances the world by one fixed step, then checks that the state is finite and sane.
    pub fn step(&mut self) -> Result<(), SimError> {
        if let Some(refused) = self.refused.take() {
            return Err(SimError::NonFiniteCommand {
                step: self.step,
                command: refused.command.to_string(),
                field: refused.field,
            });
        }
        let dt = f64::from(self.world.integration_parameters.dt);
        self.gripper
            .apply_servo(&mut self.world.multibody_joints, dt);
        let limits_armed = self.arm.arm_limits_near(&mut self.world.multibody_joints);
        if let Some(anchors) = &mut self.materials.anchors {
            anchors.step = self.step;
        }
        self.run_line();
        let pads_touch = !self.cubes_touching_pads().is_empty();
        let level = self.solver_level(pads_touch, limits_armed);
        let sweeps = self.sweeps;
        let (substeps, pgs) = match level {
            SolverLevel::Free => (sweeps.free_substeps, sweeps.base),
            SolverLevel::Contact => (sweeps.substeps, sweeps.base),
            SolverLevel::Stack if pads_touch => (sweeps.stack_substeps, sweeps.base),
            SolverLevel::Stack => (sweeps.stack_substeps, sweeps.stack),
        };
        let params = &mut self.world.integration_parameters;
        params.num_solver_iterations = substeps;
        params.num_internal_pgs_iterations = pgs;
        self.world.step_with_events(&self.materials, &());
        self.level_steps[level as usize] += 1;
        self.step += 1;
        self.check_state()
    }

    /// The solver level of the next step, from the state (contacts, sleep, the fingers' rate
    /// and the arm's limits only, so a rerun chooses the same): [`SolverLevel::Free`] while
    /// every cube sleeps, the fingers are still, no pad touches a cube and no joint limit is
    /// armed (`limits_armed`: a limit's constraint is as stiff as the substeps make it: at 2,
    /// wrist_3 driven past its limit overshot it by 0.018 rad, at 8 by less than 0.01),
    /// [`SolverLevel::Stack`] while two cubes touch (`pads_touch`: a pad touches a cube),
    /// [`SolverLevel::Contact`] otherwise (the scene keys' docs say why).
    fn solver_level(&self, pads_touch: bool, limits_armed: bool) -> SolverLevel {
        if !pads_touch {
            let bodies = &self.world.bodies;
            let asleep = self.cubes.iter().all(|c| {
                bodies
                    .get(c.body)
                    .is_none_or(|b| b.is_sleeping() || !b.is_enabled())
            });
            let fingers_still = self.gripper_width_rate_m_s().abs() < FREE_FINGER_RATE_M_S;
            if asleep && fingers_still && !limits_armed {
                return SolverLevel::Free;
            }
        }
        let sweeps = self.sweeps;
        let off =
            sweeps.stack_substeps == sweeps.substeps && (pads_touch || sweeps.stack == sweeps.base);
        let np = &self.world.narrow_phase;
        let stacked = !off
            && self.cubes.iter().enumerate().any(|(i, a)| {
                self.cubes[i + 1..].iter().any(|b| {
                    np.contact_pair(a.collider, b.collider)
                        .is_some_and(|p| p.has_any_active_contact())
                })
            });
        if stacked {
            SolverLevel::Stack
        } else {
            SolverLevel::Contact
        }
    }

    /// Steps taken at each [`SolverLevel`], free, contact, stack.
    pub fn level_steps(&self) -> [u64; 3] {
        self.level_steps
    }

    fn check_state(&self) -> Result<(), SimError> {
        for (handle, body) in self.world.bodies.iter() {
            if !body.is_dynamic() {
                continue;
            }
            let p = body.translation();
            let v = body.linvel();
            let w = body.angvel();
            let name = || self.body_names.get(&handle).cloned().unwrap_or_default();
            if !(p.is_finite() && v.is_finite() && w.is_finite()) {
                return Err(SimError::NonFinite {
                    step: self.step,
                    body: name(),
                });
            }
            let speed = f64::from(v.length());
            if speed > MAX_SANE_SPEED_M_S {
                return Err(SimError::Unstable {
                    step: self.step,
                    body: name(),
                    speed_m_s: speed,
                });
            }
        }
        Ok(())
    }

    /// Simulated time, s.
    pub fn time_s(&self) -> f64 {
        self.step as f64 * self.dt_s()
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.step
    }

    /// The fixed step, s.
    pub fn dt_s(&self) -> f64 {
        f64::from(self.world.integration_parameters.dt)
    }

    /// The rapier world, read only (for `crate::snapshot` and the recorder).
    pub(crate) fn world(&self) -> &PhysicsWorld {
        &self.world
    }

    /// Every body's display name (`floor`, `table front`, `cube red`, `link wrist_1_link`).
    pub(crate) fn body_names(&self) -> &HashMap<RigidBodyHandle, String> {
        &self.body_names
    }

    /// The finger pad colliders.
    pub(crate) fn pad_colliders(&self) -> &[ColliderHandle] {
        &self.gripper.pad_colliders
    }
}
