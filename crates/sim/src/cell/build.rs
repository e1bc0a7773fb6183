//! World assembly: the physics parameters from the scene, the floor, the tables and the cubes,
//! the robot from [`super::robot`], the gripper's width map from [`super::width`], and the
//! start pose, put in before the first step.

use std::collections::HashMap;
use std::path::PathBuf;

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rapier3d::prelude::*;
use scene::Scene;

use super::arm::Arm;
use super::friction::{Material, Materials, PadAnchors, ROBOT_FRICTION};
use super::gripper::{self, Gripper};
use super::joint::JointRef;
use super::robot::{LoadedRobot, RobotCollider, RobotUrdfs};
use super::width::{self, JointSum, WidthInputs};
use super::{ARM_DOF, Cell, dyn_err};
use crate::SimError;
use crate::convert::{pose_from_iso, vector_from_na};
use crate::description::IGNORED_ELEMENTS;

/// Half the floor's side, m: wider than any cell.
const FLOOR_HALF_SIDE_M: f32 = 10.0;
/// Half the floor's thickness, m (its top face is at z = 0).
const FLOOR_HALF_THICKNESS_M: f32 = 0.05;
/// How far past a URDF limit the start pose may put a joint, in rapier's units (m or rad):
/// the `f32` rounding of a value at the limit.
const START_LIMIT_TOLERANCE: f32 = 1e-6;

/// The order the cell's bodies go into rapier's world ([`Cell::with_order`]); the default is
/// the floor, the tables, the cubes in scene order, then the robot.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct BuildOrder {
    /// The robot before the cubes.
    pub robot_first: bool,
    /// The cubes in reverse scene order.
    pub cubes_reversed: bool,
}

/// A dynamic cube.
#[derive(Clone, Debug)]
pub(super) struct CubeBody {
    pub name: String,
    pub body: RigidBodyHandle,
    pub collider: ColliderHandle,
    pub size_m: f64,
}

/// A fixed block the robot may hit: a table or the floor.
#[derive(Clone, Debug)]
pub(super) struct Fixture {
    /// The table's name, or `floor`.
    pub name: String,
    pub collider: ColliderHandle,
}

/// One joint to put in the start pose.
struct StartTarget {
    joint: JointRef,
    /// Its start value, m or rad.
    value: f64,
    /// What it is, for messages: the URDF name of an arm joint, `gripper driver` or
    /// `gripper follower`.
    name: String,
    /// The scene key that sets it.
    key: String,
}

/// The gripper with what its pads decide about the robot's other colliders.
struct GripperParts {
    gripper: Gripper,
    /// The robot's colliders other than the pads.
    robot_colliders: Vec<ColliderHandle>,
    /// Every robot collider, for the planner.
    robot_parts: Vec<RobotCollider>,
}

/// An empty world with the scene's gravity, step and solver settings.
fn physics_world(physics: &scene::Physics) -> PhysicsWorld {
    let mut world = PhysicsWorld::new();
    world.gravity = vector_from_na(&Vector3::from(physics.gravity_m_s2));
    let params = &mut world.integration_parameters;
    params.dt = physics.dt_s as f32;
    params.num_solver_iterations = physics.solver_iterations;
    let softness = SpringCoefficients::new(
        physics.contact_natural_frequency_hz as f32,
        physics.contact_damping_ratio as f32,
    );
    params.contact_softness = softness;
    params.static_contact_softness = softness;
    // One Coulomb friction constraint per contact point, not rapier's default
    // "simplified" model (one per 4 points plus a twist constraint): with the simplified
    // model a cube held at 1.5 N (2.4x Coulomb's bound) crept 4.7 mm down the pads during
    // a 3 s carry; with Coulomb it holds. The step costs about the same.
    params.friction_model = FrictionModel::Coulomb;
    // Speculative contacts within 1 cm instead of rapier's 2 cm: the open pads (1.5 cm from
    // a cube's sides) and a pad over a table no longer make multibody contact constraints
    // that carry no impulse. 1 cm still covers 2.4 m/s of approach per 1/240 s step.
    params.normalized_prediction_distance = physics.prediction_distance_m as f32;
    // No recycled contact points: a pair that moved less than 5 cm keeps its old points in
    // rapier's default, and a finger near a table's edge then kept a stale point that
    // pushed it with 75 N while it was 7 mm above the top. Every pair with a cube has the
    // friction hook and is never recycled anyway, so this changes only the robot's pairs
    // with the tables and the floor.
    params.contact_recycling = false;
    params.num_internal_pgs_iterations = physics.internal_pgs_iterations;
    params.friction_in_bias_pass = physics.friction_in_bias_pass;
    world
}

/// Inserts the floor (its top face at z = 0, so anything that falls off a table lands on it)
/// and the tables (solid blocks from the floor to their top).
fn insert_fixtures(
    world: &mut PhysicsWorld,
    scene: &Scene,
    body_names: &mut HashMap<RigidBodyHandle, String>,
) -> Vec<Fixture> {
    let floor = world.insert_body(RigidBodyBuilder::fixed().translation(Vector::new(
        0.0,
        0.0,
        -FLOOR_HALF_THICKNESS_M,
    )));
    let floor_collider = world.insert_collider(
        ColliderBuilder::cuboid(FLOOR_HALF_SIDE_M, FLOOR_HALF_SIDE_M, FLOOR_HALF_THICKNESS_M)
            .friction(ROBOT_FRICTION as f32)
            .user_data(Materials::tag(Material::Floor)),
        Some(floor),
    );
    body_names.insert(floor, "floor".to_string());
    let mut fixtures = vec![Fixture {
        name: "floor".to_string(),
        collider: floor_collider,
    }];
    for (index, (name, table)) in scene.tables.iter().enumerate() {
        let half = [
            table.size_m[0] / 2.0,
            table.size_m[1] / 2.0,
            table.top_z_m / 2.0,
        ];
        let body = world.insert_body(RigidBodyBuilder::fixed().translation(Vector::new(
            table.center_m[0] as f32,
            table.center_m[1] as f32,
            half[2] as f32,
        )));
        let collider = world.insert_collider(
            ColliderBuilder::cuboid(half[0] as f32, half[1] as f32, half[2] as f32)
                // The table's own friction; a pair with a cube is set exactly by the hook,
                // a robot link gets the smaller of the two (`friction::Materials`).
                .friction(table.friction as f32)
                .friction_combine_rule(CoefficientCombineRule::Min)
                .user_data(Materials::tag(Material::Table(index))),
            Some(body),
        );
        body_names.insert(body, format!("table {name}"));
        fixtures.push(Fixture {
            name: name.clone(),
            collider,
        });
    }
    fixtures
}

/// A cube slower than this (and [`CUBE_SLEEP_RATE_RAD_S`]) for rapier's 0.5 s may sleep, m/s
/// (rapier's default: 0.05).
const CUBE_SLEEP_SPEED_M_S: f32 = 1e-3;
/// ... and turning slower than this, rad/s (rapier's default: 0.5).
const CUBE_SLEEP_RATE_RAD_S: f32 = 1e-2;

/// Inserts the scene's cubes: dynamic boxes whose mass gives the inertia of a uniform cube.
/// Their material index is their scene index, whatever the order of insertion.
fn insert_cubes(
    world: &mut PhysicsWorld,
    scene: &Scene,
    order: &BuildOrder,
    body_names: &mut HashMap<RigidBodyHandle, String>,
) -> Vec<CubeBody> {
    // The feeders' pieces come after the cubes, each disabled (out of the world: no contact,
    // no solve, not seen) until its feeder sends it (`super::line`).
    let pieces = scene.pieces.iter().map(|p| (&p.name, &p.cube));
    let mut indexed: Vec<_> = scene.cubes.iter().chain(pieces).enumerate().collect();
    if order.cubes_reversed {
        indexed.reverse();
    }
    let mut cubes = Vec::new();
    for (i, (name, cube)) in indexed {
        let world_from_cube = Isometry3::from_parts(
            Translation3::from(Vector3::from(cube.position_m)),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), cube.yaw_rad),
        );
        // Asleep only when truly still: rapier puts a body to sleep once it has moved slower
        // than 5 cm/s and 0.5 rad/s for 0.5 s, and a sleeping body feels no gravity. A cube
        // carried slowly had used that up by its release, so it froze the moment the pads let
        // go, mid-slide on a slope steeper than its friction (a real slide, not a rest), and
        // judged `at_rest`. Here a cube sleeps below 1 mm/s and 0.01 rad/s: half the verdict's
        // default rest speed, so whatever the judge would call moving stays awake.
        let present = scene.cubes.contains_key(name);
        let body = world.insert_body(
            RigidBodyBuilder::dynamic()
                .pose(pose_from_iso(&world_from_cube))
                .enabled(present),
        );
        if let Some(b) = world.bodies.get_mut(body) {
            b.activation_mut().normalized_linear_threshold = CUBE_SLEEP_SPEED_M_S;
            b.activation_mut().angular_threshold = CUBE_SLEEP_RATE_RAD_S;
        }
        let h = (cube.size_m / 2.0) as f32;
        let collider = world.insert_collider(
            ColliderBuilder::cuboid(h, h, h)
                .mass(cube.mass_kg as f32)
                .friction(cube.friction as f32)
                .active_hooks(ActiveHooks::MODIFY_SOLVER_CONTACTS)
                .user_data(Materials::tag(Material::Cube(i))),
            Some(body),
        );
        body_names.insert(body, format!("cube {name}"));
        cubes.push(CubeBody {
            name: name.clone(),
            body,
            collider,
            size_m: cube.size_m,
        });
    }
    // Kept in scene order (the pieces last) for lookups and hashes.
    let order: Vec<&String> = scene
        .cubes
        .keys()
        .chain(scene.pieces.iter().map(|p| &p.name))
        .collect();
    cubes.sort_by_key(|c| order.iter().position(|k| **k == c.name));
    cubes
}

/// The gripper: its joints, its pads (meshes on moving links made convex first), its width
/// map, and with the pads known, the robot's other colliders and the planner's parts.
fn gripper_parts(
    world: &mut PhysicsWorld,
    scene: &Scene,
    urdfs: &RobotUrdfs,
    robot: &LoadedRobot,
    warnings: &mut Vec<String>,
) -> Result<GripperParts, SimError> {
    let driver = robot.joint(&urdfs.driver_joint.name)?;
    let followers = gripper::followers(robot, &urdfs.gripper_joints)?;
    let driver_range = [
        urdfs.driver_joint.limit.lower,
        urdfs.driver_joint.limit.upper,
    ];
    let link_motions = width::gripper_link_motions(urdfs, &robot.root_from_links);
    robot.hull_gripper_meshes(world, &urdfs.moving_links, warnings);
    let with_colliders = robot.moving_with_colliders(&urdfs.moving_links);
    let pad_links = width::choose_pads(
        &scene.gripper.pad_links,
        urdfs,
        &with_colliders,
        &link_motions,
    )?;
    let sorted = robot.sort_colliders(world, &pad_links);
    let all_prismatic = urdfs
        .gripper_joints
        .iter()
        .all(|j| j.joint_type == rapier3d_urdf::urdf_rs::JointType::Prismatic);
    let joint_sum = JointSum {
        gain: 1.0 + followers.iter().map(|f| f.multiplier).sum::<f64>(),
        offset: followers.iter().map(|f| f.offset).sum(),
    };
    let inputs = WidthInputs {
        fingers: &sorted.fingers,
        motions: &link_motions,
        driver: &urdfs.driver_joint,
        joint_sum: all_prismatic.then_some(joint_sum),
        path: &urdfs.gripper.path,
    };
    let width = width::width_map(world, &inputs, warnings)?;
    let robot_parts = robot.planner_parts(urdfs, &link_motions, &pad_links);
    let mut gripper = Gripper::new(driver, followers, driver_range, width, &scene.gripper);
    gripper.pad_colliders = sorted.pads;
    gripper.fingers = sorted.fingers;
    Ok(GripperParts {
        gripper,
        robot_colliders: sorted.robot,
        robot_parts,
    })
}

impl Cell {
    /// Builds the cell from a scene: the world, the fixtures, the cubes and the robot in
    /// `order`, the gripper, then the start pose.
    pub(super) fn build(
        scene: &Scene,
        search_path: &[PathBuf],
        order: &BuildOrder,
    ) -> Result<Self, SimError> {
        let mut urdfs = RobotUrdfs::load(scene, search_path)?;
        let mut warnings = std::mem::take(&mut urdfs.arm.warnings);
        warnings.push(format!("URDF elements not modelled: {IGNORED_ELEMENTS}"));
        let mut world = physics_world(&scene.physics);
        let mut body_names = HashMap::new();
        let fixtures = insert_fixtures(&mut world, scene, &mut body_names);
        let mut cubes = Vec::new();
        if !order.robot_first {
            cubes = insert_cubes(&mut world, scene, order, &mut body_names);
        }
        let robot = LoadedRobot::insert(&mut world, scene, &urdfs);
        if order.robot_first {
            cubes = insert_cubes(&mut world, scene, order, &mut body_names);
        }
        robot.name_bodies(&mut body_names);
        let arm_joints = robot.arm_joints(&urdfs.arm_chain)?;
        let parts = gripper_parts(&mut world, scene, &urdfs, &robot, &mut warnings)?;
        let self_contacts = robot.enable_self_contacts(&mut world, &urdfs, &mut warnings);
        let adjacent_links = robot.adjacent_links();
        let frames = robot.frames(&scene.gripper)?;
        let mut cell = Self {
            world,
            materials: Materials {
                pad_friction: scene.gripper.pad_friction,
                cube_friction: (scene.cubes.values())
                    .chain(scene.pieces.iter().map(|p| &p.cube))
                    .map(|c| c.friction)
                    .collect(),
                table_friction: scene.tables.values().map(|t| t.friction).collect(),
                anchors: scene
                    .physics
                    .pad_friction_anchors
                    .then(|| PadAnchors::new(scene.physics.dt_s)),
                self_pairs: super::self_pairs::SelfPairs::new(scene.physics.prediction_distance_m),
                belt_velocity: vec![None; scene.tables.len()],
            },
            step: 0,
            arm: Arm::new(arm_joints, &urdfs.arm_chain, &scene.robot),
            gripper: parts.gripper,
            robot_parts: parts.robot_parts,
            robot_colliders: parts.robot_colliders,
            adjacent_links,
            self_contacts,
            fixtures,
            cubes,
            body_names,
            frames,
            warnings,
            refused: None,
            sweeps: super::Sweeps {
                base: scene.physics.internal_pgs_iterations,
                stack: scene.physics.stack_pgs_iterations,
                stack_substeps: scene.physics.stack_solver_iterations,
                substeps: scene.physics.solver_iterations,
                free_substeps: scene.physics.free_solver_iterations,
            },
            level_steps: [0; 3],
            line: super::line::Line::default(),
        };
        let fixture = |name: &str| {
            let f = cell.fixtures.iter().find(|f| f.name == name);
            f.map(|f| f.collider)
        };
        let cube = |name: &str| cell.cubes.iter().position(|c| c.name == name);
        cell.line = super::line::Line::new(scene, fixture, cube);
        cell.prepare_multibody(scene)?;
        Ok(cell)
    }

    /// Couples and frees the gripper's joints, puts the robot in the start pose and arms the
    /// arm's limits near it.
    fn prepare_multibody(&mut self, scene: &Scene) -> Result<(), SimError> {
        let joints = &mut self.world.multibody_joints;
        self.gripper.couple_fingers(joints);
        self.gripper.undamp_joints(joints);
        self.gripper.set_drive_inertia(joints);
        self.set_start_pose(&scene.robot.home_q_rad, scene.gripper.open_width_m)?;
        let joints = &mut self.world.multibody_joints;
        self.gripper.free_followers(joints);
        self.arm.read_limits(joints);
        self.arm.arm_limits_near(joints);
        Ok(())
    }

    /// The start value of every arm and gripper joint, `driver_q` the driver's.
    fn start_targets(&self, q: &[f64; ARM_DOF], driver_q: f64) -> Vec<StartTarget> {
        let arm = &self.arm;
        let mut targets: Vec<StartTarget> = (0..ARM_DOF)
            .map(|i| StartTarget {
                joint: arm.joints[i],
                value: q[i],
                name: arm.names[i].clone(),
                key: format!("robot.home_q_rad[{i}]"),
            })
            .collect();
        let width_key = "gripper.open_width_m";
        targets.push(StartTarget {
            joint: self.gripper.driver,
            value: driver_q,
            name: "gripper driver".into(),
            key: width_key.into(),
        });
        for f in &self.gripper.followers {
            targets.push(StartTarget {
                joint: f.joint,
                value: f.multiplier * driver_q + f.offset,
                name: "gripper follower".into(),
                key: width_key.into(),
            });
        }
        targets
    }

    /// The multibody displacement that takes each target's joint from where it is to its
    /// value, refusing a value outside the joint's limits.
    fn start_displacement(&self, targets: &[StartTarget]) -> Result<Vec<f32>, SimError> {
        let joints = &self.world.multibody_joints;
        let Some((mb, _)) = joints.get(self.gripper.driver.handle) else {
            return Err(dyn_err("robot", "multibody missing"));
        };
        let mut disp = vec![0.0f32; mb.ndofs()];
        for target in targets {
            let Some((mb, link_id)) = joints.get(target.joint.handle) else {
                return Err(dyn_err(&target.name, "joint missing from the multibody"));
            };
            let Some(link) = mb.link(link_id) else {
                return Err(dyn_err(&target.name, "link missing from the multibody"));
            };
            let limits = link.joint.data.limits(target.joint.axis);
            if let Some(l) = limits {
                let v = target.value as f32;
                if v < l.min - START_LIMIT_TOLERANCE || v > l.max + START_LIMIT_TOLERANCE {
                    return Err(SimError::StartOutsideLimits {
                        key: target.key.clone(),
                        joint: target.name.clone(),
                        value: target.value,
                        lower: f64::from(l.min),
                        upper: f64::from(l.max),
                    });
                }
            }
            let current = link.joint.coords()[target.joint.coord()];
            disp[link.assembly_id()] = target.value as f32 - current;
        }
        Ok(disp)
    }

    /// Puts the arm in `q` and the fingers at `width_m` before the first step (a multibody
    /// is inserted at q = 0; one started outside its limits explodes), and holds them there.
    fn set_start_pose(&mut self, q: &[f64; ARM_DOF], width_m: f64) -> Result<(), SimError> {
        // Not clamped to the stroke: a width the fingers cannot reach is the scene's error.
        let driver_q = self.gripper.driver_for_width_unclamped(width_m);
        let targets = self.start_targets(q, driver_q);
        let disp = self.start_displacement(&targets)?;
        let bodies = &mut self.world.bodies;
        let Some((mb, _)) = self
            .world
            .multibody_joints
            .get_mut(self.gripper.driver.handle)
        else {
            return Err(dyn_err("robot", "multibody missing"));
        };
        mb.apply_displacements(&disp);
        mb.forward_kinematics(bodies, true);
        mb.update_rigid_bodies(bodies, true);
        self.gripper.driver_target = driver_q;
        self.gripper.command.width_m = width_m;
        let q_now = self.arm_q();
        self.set_arm_targets(&q_now, &[0.0; ARM_DOF]);
        self.gripper
            .apply_servo(&mut self.world.multibody_joints, 0.0);
        Ok(())
    }
}
