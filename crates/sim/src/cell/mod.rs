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
//! - `hash`: the state hash.

mod arm;
mod build;
mod contacts;
mod friction;
mod gripper;
mod hash;
mod joint;
mod observe;
mod robot;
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
}

fn dyn_err(body: &str, message: impl Into<String>) -> SimError {
    SimError::Build {
        element: body.to_string(),
        message: message.into(),
    }
}

/// The scene's two sweep counts ([`Cell::solver_sweeps`]).
#[derive(Debug, Clone, Copy)]
pub(super) struct Sweeps {
    /// `physics.internal_pgs_iterations`.
    pub base: usize,
    /// `physics.stack_pgs_iterations`.
    pub stack: usize,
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
        self.arm.arm_limits_near(&mut self.world.multibody_joints);
        if let Some(anchors) = &mut self.materials.anchors {
            anchors.step = self.step;
        }
        self.world
            .integration_parameters
            .num_internal_pgs_iterations = self.solver_sweeps();
        self.world.step_with_events(&self.materials, &());
        self.step += 1;
        self.check_state()
    }

    /// The projected Gauss-Seidel sweeps per substep for the next step, from the state:
    /// `physics.stack_pgs_iterations` while two cubes touch and no pad touches a cube,
    /// `physics.internal_pgs_iterations` otherwise (see the scene key's doc for why).
    fn solver_sweeps(&self) -> usize {
        let sweeps = self.sweeps;
        if sweeps.stack == sweeps.base || !self.cubes_touching_pads().is_empty() {
            return sweeps.base;
        }
        let np = &self.world.narrow_phase;
        let stacked = self.cubes.iter().enumerate().any(|(i, a)| {
            self.cubes[i + 1..].iter().any(|b| {
                np.contact_pair(a.collider, b.collider)
                    .is_some_and(|p| p.has_any_active_contact())
            })
        });
        if stacked { sweeps.stack } else { sweeps.base }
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
