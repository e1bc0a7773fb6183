//! The simulated cell: arm + gripper multibody, tables, cubes and floor in one rapier world.

use std::collections::{BTreeMap, HashMap};
use std::path::PathBuf;

use control::GripperCommand;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rapier3d::prelude::*;
use rapier3d_urdf::{UrdfLoaderOptions, UrdfMultibodyOptions, UrdfRobot};
use scene::Scene;

use crate::SimError;
use crate::convert::{iso_from_pose, na_from_vector, pose_from_iso, vector_from_na};
use crate::description::{DEFAULT_LINK_MASS_KG, Description, IGNORED_ELEMENTS};
use crate::linkage::{self, JointMotion, LinkMotion, PlacedPad, WidthTable};

/// The name of the arm's flange frame (ROS-Industrial: z out of the flange).
pub const TOOL0_LINK: &str = "tool0";
/// The name of the arm's mounting frame, placed at the scene's base pose.
pub const BASE_LINK: &str = "base_link";
/// The number of arm joints (the UR family).
pub const ARM_DOF: usize = 6;

/// Arm joint motor gains and the gripper's finger servo, with their defaults.
///
/// The finger gains are per pad, along the closing axis: the driven joint's motor gets them
/// through the linkage (times `dw/dq` squared over 2, `w` the width and `q` the driver; 2 for
/// two mirrored prismatic fingers), so that a pad displaced by `e` from its target feels
/// `finger_stiffness_n_m * e` whatever the linkage.
#[derive(Clone, Debug, PartialEq)]
pub struct ServoGains {
    /// Finger position-servo stiffness, N/m (default 1e4: 1 mm of error gives 10 N, so any
    /// commanded force up to 40 N saturates within 4 mm of squeeze).
    pub finger_stiffness_n_m: f64,
    /// Finger servo damping, N s/m (default 100, about critical for a 45 g finger).
    pub finger_damping_ns_m: f64,
}

impl Default for ServoGains {
    fn default() -> Self {
        Self {
            finger_stiffness_n_m: 1e4,
            finger_damping_ns_m: 100.0,
        }
    }
}

/// Fastest any body may move before the state counts as unstable, m/s.
pub const MAX_SANE_SPEED_M_S: f64 = 20.0;

/// How close to a URDF limit an arm joint's limit constraint is armed, rad. Farther away the
/// constraint cannot act (rapier bounds its impulse to zero until the joint is past the limit)
/// but still costs a mass-matrix solve per substep; a joint at its URDF velocity (pi rad/s)
/// moves 0.013 rad per 1/240 s step, so the constraint is always armed before it can engage.
const LIMIT_ARMING_MARGIN_RAD: f32 = 0.1;

/// The collision group of every robot collider (links and pads).
const ROBOT_GROUP: Group = Group::GROUP_1;

/// Friction between robot links (other than the pads) and anything else.
pub const ROBOT_FRICTION: f64 = 0.5;

/// What a collider is made of; its index in `Materials::kinds` is the collider's user data.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Material {
    Robot,
    Pad,
    Table,
    Cube(usize),
}

/// Exact pairwise friction, applied by a contact-modification hook.
///
/// rapier combines two colliders' coefficients with one rule per pair; no single rule yields
/// the scene's numbers for every pair (pad-cube = `gripper.pad_friction`, cube-table =
/// `cube.friction`, cube-cube = the smaller of the two cubes' `friction`). So every cube
/// collider carries `MODIFY_SOLVER_CONTACTS` and the hook writes the coefficient of the pair.
struct Materials {
    pad_friction: f64,
    cube_friction: Vec<f64>,
}

impl Materials {
    const ROBOT: u128 = 0;
    const PAD: u128 = 1;
    const TABLE: u128 = 2;
    const CUBE0: u128 = 3;

    fn tag(m: Material) -> u128 {
        match m {
            Material::Robot => Self::ROBOT,
            Material::Pad => Self::PAD,
            Material::Table => Self::TABLE,
            Material::Cube(i) => Self::CUBE0 + i as u128,
        }
    }

    fn material(tag: u128) -> Material {
        match tag {
            Self::PAD => Material::Pad,
            Self::TABLE => Material::Table,
            t if t >= Self::CUBE0 => Material::Cube((t - Self::CUBE0) as usize),
            _ => Material::Robot,
        }
    }

    fn friction(&self, a: Material, b: Material) -> f64 {
        use Material::*;
        match (a, b) {
            (Cube(i), Cube(j)) => self.cube_friction[i].min(self.cube_friction[j]),
            (Cube(_), Pad) | (Pad, Cube(_)) => self.pad_friction,
            (Cube(i), _) | (_, Cube(i)) => self.cube_friction[i],
            _ => ROBOT_FRICTION,
        }
    }
}

impl PhysicsHooks for Materials {
    fn modify_solver_contacts(&self, context: &mut ContactModificationContext) {
        let a = Self::material(context.colliders[context.collider1].user_data);
        let b = Self::material(context.colliders[context.collider2].user_data);
        let mu = self.friction(a, b) as f32;
        if let Some(rigid) = context.rigid_mut() {
            *rigid.friction = mu;
        }
    }
}

/// One movable joint of the multibody: its handle and which generalized coordinate it is.
#[derive(Clone, Copy, Debug)]
struct JointRef {
    handle: MultibodyJointHandle,
    /// Index into `MultibodyJoint::coords()`: 0 (LinX) for prismatic, 3 (AngX) for revolute.
    coord: usize,
    axis: JointAxis,
}

/// A coupled finger: `q = multiplier * q_driver + offset` (`<mimic>`).
#[derive(Clone, Copy, Debug)]
struct Follower {
    joint: JointRef,
    multiplier: f64,
    offset: f64,
}

/// A pad link (a finger of the project's RG2, a fingertip of a vendor-style one) and its
/// colliders (for the project's RG2: pad and finger bar).
#[derive(Clone, Debug)]
struct Finger {
    link: String,
    colliders: Vec<ColliderHandle>,
}

/// How the width (the separation of the pads) follows from the driven joint.
#[derive(Clone, Debug)]
enum WidthMap {
    /// The sum of the finger joints: two mirrored prismatic fingers whose inner faces meet at
    /// the centre at q = 0, as the project's RG2 (checked against the pads at build time).
    JointSum,
    /// Measured between two pads along the closing axis, tabulated over the driver's range.
    Pads {
        table: WidthTable,
        /// The closing axis in `tool0`, from pad `pads[0]` to pad `pads[1]`.
        axis_tool0: Vector3<f64>,
        /// Indices into `Cell::fingers`.
        pads: [usize; 2],
    },
}

/// The smallest `|dw/dq|` the gripper servo divides by or scales with (m per driver unit): a
/// guard against a linkage at a dead point; the vendor RG2's is 0.023 at its widest.
const MIN_WIDTH_SLOPE: f64 = 1e-4;

/// A robot collider, for the planner's copy of the robot's shapes.
#[derive(Clone, Debug)]
struct RobotCollider {
    collider: ColliderHandle,
    body: RigidBodyHandle,
    /// The URDF link of its body (after fixed links were merged).
    link: String,
    /// The kinematic frame its body rides on: 0 the base, `i` the one joint `i` turns; the
    /// gripper's links ride on 6 (`tool0`).
    frame: usize,
    /// Set for a moving gripper link's collider: how its link moves with the driver.
    motion: Option<LinkMotion>,
    /// A pad's collider (it may touch the cube it grasps).
    pad: bool,
}

/// A dynamic cube.
#[derive(Clone, Debug)]
struct CubeBody {
    name: String,
    body: RigidBodyHandle,
    collider: ColliderHandle,
    size_m: f64,
}

/// The order the cell's bodies go into rapier's world ([`Cell::with_order`]); the default is
/// the floor, the tables, the cubes in scene order, then the robot.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct BuildOrder {
    /// The robot before the cubes.
    pub robot_first: bool,
    /// The cubes in reverse scene order.
    pub cubes_reversed: bool,
}

/// Inserts the scene's cubes: dynamic boxes whose mass gives the inertia of a uniform cube.
/// Their material index is their scene index, whatever the order of insertion.
fn insert_cubes(
    world: &mut PhysicsWorld,
    scene: &Scene,
    order: &BuildOrder,
    body_names: &mut HashMap<RigidBodyHandle, String>,
) -> Vec<CubeBody> {
    let mut indexed: Vec<(usize, (&String, &scene::Cube))> =
        scene.cubes.iter().enumerate().collect();
    if order.cubes_reversed {
        indexed.reverse();
    }
    let mut cubes = Vec::new();
    for (i, (name, cube)) in indexed {
        let world_from_cube = Isometry3::from_parts(
            Translation3::from(Vector3::from(cube.position_m)),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), cube.yaw_rad),
        );
        let body =
            world.insert_body(RigidBodyBuilder::dynamic().pose(pose_from_iso(&world_from_cube)));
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
    // Kept in scene order for lookups and hashes.
    cubes.sort_by_key(|c| scene.cubes.keys().position(|k| *k == c.name));
    cubes
}

/// How each moving gripper link sits on `tool0` as a function of the driver (`movable`: the
/// gripper's movable joints, the driver's `<mimic>`-free; `root_from_links` of `arm`, the arm
/// with the gripper attached, at all joints zero).
fn gripper_link_motions(
    arm: &Description,
    gripper: &Description,
    movable: &[rapier3d_urdf::urdf_rs::Joint],
    root_from_links: &BTreeMap<String, Isometry3<f64>>,
    links: &[String],
) -> BTreeMap<String, LinkMotion> {
    let names = gripper
        .robot
        .joints
        .iter()
        .map(|j| j.name.clone())
        .collect();
    let motions = movable
        .iter()
        .map(|j| {
            let (multiplier, offset) = j.mimic.as_ref().map_or((1.0, 0.0), |m| {
                (m.multiplier.unwrap_or(1.0), m.offset.unwrap_or(0.0))
            });
            let motion = JointMotion {
                axis: Vector3::from(*j.axis.xyz).normalize(),
                prismatic: j.joint_type == rapier3d_urdf::urdf_rs::JointType::Prismatic,
                multiplier,
                offset,
            };
            (j.name.clone(), motion)
        })
        .collect();
    let tool0_from_root = root_from_links
        .get(TOOL0_LINK)
        .map(Isometry3::inverse)
        .unwrap_or_else(Isometry3::identity);
    linkage::link_motions(
        &arm.robot.joints,
        &names,
        &motions,
        |link| root_from_links.get(link).map(|p| tool0_from_root * p),
        links,
    )
}

/// The pad links: `named` (`gripper.pad_links`), each checked to be a moving gripper link with
/// colliders, or, when none are named, the moving links with colliders that keep their
/// orientation over the driver's range (a parallel gripper's fingertips: the vendor RG2's
/// inner fingers, not its knuckles), or every moving link with colliders if none does.
fn choose_pads(
    named: &[String],
    moving: &[String],
    with_colliders: &[String],
    motions: &BTreeMap<String, LinkMotion>,
    driver_range: [f64; 2],
    path: &std::path::Path,
) -> Result<Vec<String>, SimError> {
    let err = |element: String, message: String| SimError::Urdf {
        path: path.to_path_buf(),
        element,
        message,
    };
    if named.is_empty() {
        if with_colliders.is_empty() {
            return Err(err(
                "robot".into(),
                "no link moved by the gripper's joints has collision geometry: nothing can grasp"
                    .into(),
            ));
        }
        return Ok(linkage::automatic_pads(
            with_colliders,
            motions,
            driver_range,
        ));
    }
    for link in named {
        if !moving.contains(link) {
            return Err(err(
                format!("link '{link}'"),
                format!(
                    "gripper.pad_links names it, but no gripper joint moves it (the moving links: {})",
                    moving.join(", ")
                ),
            ));
        }
        if !with_colliders.contains(link) {
            return Err(err(
                format!("link '{link}'"),
                "gripper.pad_links names it, but it has no collision geometry".into(),
            ));
        }
    }
    Ok(named.to_vec())
}

/// How the width follows from the driver: the pad separation along the closing axis,
/// tabulated over the driver's range from the pads' motions and collider shapes. For a gripper
/// of prismatic joints only (`joint_sum`: the width gain and offset of the sum of its joints),
/// the sum of the joints is kept when it equals that separation (the project's RG2), as it
/// did before the table existed, and when there are not two pads to measure between.
#[allow(clippy::too_many_arguments)] // one call site; the arguments are the build's state
fn width_map(
    world: &PhysicsWorld,
    fingers: &[Finger],
    motions: &BTreeMap<String, LinkMotion>,
    driver_range: [f64; 2],
    joint_sum: Option<(f64, f64)>,
    driver: &str,
    path: &std::path::Path,
    warnings: &mut Vec<String>,
) -> Result<WidthMap, SimError> {
    let err = |element: String, message: String| SimError::Urdf {
        path: path.to_path_buf(),
        element,
        message,
    };
    let [Some(a), Some(b)] = (match fingers {
        [a, b] => [Some(a), Some(b)],
        _ => [None, None],
    }) else {
        if joint_sum.is_some() {
            return Ok(WidthMap::JointSum);
        }
        let names: Vec<&str> = fingers.iter().map(|f| f.link.as_str()).collect();
        return Err(err(
            "robot".into(),
            format!(
                "the width is measured between two pads, and {} links are pads ({}): name two with gripper.pad_links",
                names.len(),
                names.join(", ")
            ),
        ));
    };
    // Each pad: its motion and its colliders' shapes with their poses on the link.
    let mut pads = Vec::new();
    for finger in [a, b] {
        let motion = motions
            .get(&finger.link)
            .ok_or_else(|| dyn_err(&finger.link, "pad link has no motion"))?;
        let parts: Vec<(Isometry3<f64>, SharedShape)> = finger
            .colliders
            .iter()
            .filter_map(|h| world.colliders.get(*h))
            .map(|c| {
                let link_from_collider = c
                    .position_wrt_parent()
                    .map(iso_from_pose)
                    .unwrap_or_else(Isometry3::identity);
                (link_from_collider, c.shared_shape().clone())
            })
            .collect();
        pads.push((motion, parts));
    }
    let placed = |k: usize, q: f64| -> PlacedPad<'_> {
        let (motion, parts) = &pads[k];
        let tool0_from_link = motion.world_from_link(&Isometry3::identity(), q);
        parts
            .iter()
            .map(|(link_from_collider, shape)| {
                (tool0_from_link * link_from_collider, shape.as_ref())
            })
            .collect()
    };
    let centre = |k: usize, q: f64| {
        let parts = placed(k, q);
        let sum: Vector3<f64> = parts
            .iter()
            .map(|(pose, shape)| {
                let aabb = shape.compute_local_aabb();
                let c = (na_from_vector(aabb.mins) + na_from_vector(aabb.maxs)) / 2.0;
                (pose * nalgebra::Point3::from(c)).coords
            })
            .sum();
        nalgebra::Point3::from(sum / parts.len().max(1) as f64)
    };
    let driver_el = format!("joint '{driver}'");
    let Some(axis_tool0) = linkage::closing_axis(centre, driver_range) else {
        return Err(err(
            driver_el,
            format!(
                "moving it over its range does not move the pads '{}' and '{}' apart",
                a.link, b.link
            ),
        ));
    };
    let separation =
        |q: f64| linkage::pad_separation(&placed(0, q), &placed(1, q), &axis_tool0).map(|s| s.0);
    let table = WidthTable::new(driver_range, linkage::WIDTH_TABLE_INTERVALS, separation);
    let pad_indices = [0, 1];
    match (table, joint_sum) {
        (Ok(table), Some((gain, offset))) => {
            let agrees = table
                .samples()
                .all(|(q, w)| (gain * q + offset - w).abs() < JOINT_SUM_TOLERANCE_M);
            Ok(if agrees {
                WidthMap::JointSum
            } else {
                WidthMap::Pads {
                    table,
                    axis_tool0,
                    pads: pad_indices,
                }
            })
        }
        (Ok(table), None) => Ok(WidthMap::Pads {
            table,
            axis_tool0,
            pads: pad_indices,
        }),
        (Err(e), Some(_)) => {
            warnings.push(format!(
                "{}: the pad separation could not be tabulated ({e:?}); the width is the sum of the finger joints",
                path.display()
            ));
            Ok(WidthMap::JointSum)
        }
        (Err(linkage::TableError::NotMonotonic { q, width_m }), None) => Err(err(
            driver_el,
            format!(
                "the pad separation is not monotonic over the joint's range [{:.4}, {:.4}]: it turns near {q:.4} (width {:.1} mm), so a width would not give one joint value",
                driver_range[0],
                driver_range[1],
                width_m * 1e3
            ),
        )),
        (Err(linkage::TableError::Unmeasurable), None) => Err(err(
            format!("link '{}'", a.link),
            "a pad collider's shape has no support function: the width cannot be measured".into(),
        )),
    }
}

/// How close the pads' measured separation must be to the sum of the finger joints for a
/// prismatic gripper to keep the sum as its width, m (the pads are `f32` shapes).
const JOINT_SUM_TOLERANCE_M: f64 = 1e-6;

/// The simulated cell. Built from a validated [`Scene`]; all mutable state lives here.
pub struct Cell {
    world: PhysicsWorld,
    materials: Materials,
    step: u64,
    arm: [JointRef; ARM_DOF],
    arm_names: [String; ARM_DOF],
    arm_effort: [f64; ARM_DOF],
    /// The arm joints' limits (rad), armed in rapier only near them (`arm_limits_near`).
    arm_limits: [Option<[f32; 2]>; ARM_DOF],
    arm_stiffness: f64,
    arm_damping: f64,
    driver: JointRef,
    followers: Vec<Follower>,
    /// The driven joint's limits (m for a prismatic joint, rad for a revolute one).
    driver_range: [f64; 2],
    /// How the width follows from the driver.
    width: WidthMap,
    gripper_command: GripperCommand,
    /// The rate-limited driver target (m or rad), what the finger servo tracks.
    driver_target: f64,
    gains: ServoGains,
    pad_colliders: Vec<ColliderHandle>,
    /// The pad links with their colliders, in URDF order (left, right for the RG2).
    fingers: Vec<Finger>,
    /// Every robot collider but the fixed base's, for [`Cell::robot_shapes`].
    robot_parts: Vec<RobotCollider>,
    robot_colliders: Vec<ColliderHandle>,
    table_colliders: Vec<(String, ColliderHandle)>,
    cubes: Vec<CubeBody>,
    body_names: HashMap<RigidBodyHandle, String>,
    tool0: (RigidBodyHandle, Isometry3<f64>),
    tcp: (RigidBodyHandle, Isometry3<f64>),
    world_from_base: Isometry3<f64>,
    tool0_from_tcp: Isometry3<f64>,
    warnings: Vec<String>,
    /// The first command refused since the last step (what, which field).
    refused: Option<(&'static str, String)>,
}

fn dyn_err(body: &str, message: impl Into<String>) -> SimError {
    SimError::Build {
        element: body.to_string(),
        message: message.into(),
    }
}

impl Cell {
    /// Builds the cell: floor, tables, cubes, and the arm with the gripper on `tool0`, put in
    /// the scene's home pose before the first step.
    ///
    /// The scene is validated first ([`Scene::validate`]): a scene built or edited in code is
    /// held to the same bounds as a scene file, so its numbers cannot reach rapier out of
    /// range ([`SimError::Scene`]).
    pub fn new(scene: &Scene) -> Result<Self, SimError> {
        Self::with_search_path(scene, &[])
    }

    /// Like [`Cell::new`], with extra folders to resolve `package://` mesh paths.
    pub fn with_search_path(scene: &Scene, search_path: &[PathBuf]) -> Result<Self, SimError> {
        scene.validate()?;
        Self::build(scene, search_path, &BuildOrder::default())
    }

    /// Like [`Cell::new`], with the bodies put into rapier's world in `order`: for tests that
    /// a run does not depend on the order rapier keeps its bodies in (it solves their
    /// constraints in that order).
    pub fn with_order(scene: &Scene, order: &BuildOrder) -> Result<Self, SimError> {
        scene.validate()?;
        Self::build(scene, &[], order)
    }

    /// The awake bodies in the order rapier's solver visits them (display names: `link
    /// shoulder_link`, `cube red`): what sleeping bodies and insertion order change.
    pub fn solver_order(&self) -> Vec<String> {
        self.world
            .islands
            .active_bodies()
            .filter_map(|h| self.body_names.get(&h).cloned())
            .collect()
    }

    /// Like [`Cell::new`] but without validating the scene: for tests of the guards that
    /// stop a run when the state turns non-finite or absurdly fast, which validation would
    /// otherwise keep out of reach. A scene outside validation's bounds may make rapier
    /// panic; use [`Cell::new`].
    pub fn new_unchecked(scene: &Scene) -> Result<Self, SimError> {
        Self::build(scene, &[], &BuildOrder::default())
    }

    fn build(scene: &Scene, search_path: &[PathBuf], order: &BuildOrder) -> Result<Self, SimError> {
        let mut arm = Description::load(&scene.robot.urdf, search_path)?;
        let gripper = Description::load(&scene.gripper.urdf, search_path)?;
        if !arm.has_link(TOOL0_LINK) {
            return Err(SimError::Urdf {
                path: arm.path.clone(),
                element: format!("link '{TOOL0_LINK}'"),
                message: "missing: the arm needs a flange frame named tool0".into(),
            });
        }
        if !arm.has_link(BASE_LINK) {
            return Err(SimError::Urdf {
                path: arm.path.clone(),
                element: format!("link '{BASE_LINK}'"),
                message: "missing: the arm is mounted by its base_link".into(),
            });
        }
        if !gripper.has_link(&scene.gripper.tcp_link) {
            return Err(SimError::Urdf {
                path: gripper.path.clone(),
                element: format!("link '{}'", scene.gripper.tcp_link),
                message: "missing: gripper.tcp_link names the TCP frame".into(),
            });
        }
        let arm_chain: Vec<_> = arm
            .movable_joints_to(TOOL0_LINK)
            .into_iter()
            .cloned()
            .collect();
        if arm_chain.len() != ARM_DOF {
            return Err(SimError::Urdf {
                path: arm.path.clone(),
                element: format!("chain to '{TOOL0_LINK}'"),
                message: format!(
                    "has {} movable joints, a UR arm has {ARM_DOF}",
                    arm_chain.len()
                ),
            });
        }
        let gripper_path = gripper.path.clone();
        let gripper_joints: Vec<_> = gripper
            .robot
            .joints
            .iter()
            .filter(|j| j.joint_type != rapier3d_urdf::urdf_rs::JointType::Fixed)
            .cloned()
            .collect();
        let driver_joint = gripper_joints
            .iter()
            .find(|j| j.mimic.is_none())
            .cloned()
            .ok_or_else(|| SimError::Urdf {
                path: gripper_path.clone(),
                element: "robot".into(),
                message: "has no driven finger joint (every movable joint has <mimic>)".into(),
            })?;
        if !matches!(
            driver_joint.joint_type,
            rapier3d_urdf::urdf_rs::JointType::Prismatic
                | rapier3d_urdf::urdf_rs::JointType::Revolute
        ) || driver_joint.limit.lower >= driver_joint.limit.upper
        {
            return Err(SimError::Urdf {
                path: gripper_path.clone(),
                element: format!("joint '{}'", driver_joint.name),
                message: "the driven finger joint must be prismatic or revolute with limits \
                          (the width is tabulated over its range)"
                    .into(),
            });
        }
        // Every link a gripper joint moves (fingers, knuckles); the pads are chosen among them.
        let moving_links: Vec<String> = gripper_joints
            .iter()
            .map(|j| j.child.link.clone())
            .collect();
        arm.attach(&gripper, &scene.robot.flange_link)?;
        let mut warnings = std::mem::take(&mut arm.warnings);
        warnings.push(format!("URDF elements not modelled: {IGNORED_ELEMENTS}"));

        let physics = &scene.physics;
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

        let materials = Materials {
            pad_friction: scene.gripper.pad_friction,
            cube_friction: scene.cubes.values().map(|c| c.friction).collect(),
        };
        let mut body_names = HashMap::new();

        // Floor: the top face at z = 0, so anything that falls off a table lands on it.
        let floor =
            world.insert_body(RigidBodyBuilder::fixed().translation(Vector::new(0.0, 0.0, -0.05)));
        let floor_collider = world.insert_collider(
            ColliderBuilder::cuboid(10.0, 10.0, 0.05)
                .friction(ROBOT_FRICTION as f32)
                .user_data(Materials::tag(Material::Table)),
            Some(floor),
        );
        body_names.insert(floor, "floor".to_string());
        let mut table_colliders = vec![("floor".to_string(), floor_collider)];

        // Tables: solid blocks from the floor to their top.
        for (name, table) in &scene.tables {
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
                    .friction(ROBOT_FRICTION as f32)
                    .user_data(Materials::tag(Material::Table)),
                Some(body),
            );
            body_names.insert(body, format!("table {name}"));
            table_colliders.push((name.clone(), collider));
        }

        // Cubes: before the robot, unless the order says otherwise.
        let mut cubes = Vec::new();
        if !order.robot_first {
            cubes = insert_cubes(&mut world, scene, order, &mut body_names);
        }

        // The robot: URDF -> one multibody with a fixed root at the scene's base pose.
        let world_from_base_link = Isometry3::from_parts(
            Translation3::from(Vector3::from(scene.robot.base_position_m)),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), scene.robot.base_yaw_rad),
        );
        let root_from_links = arm.root_from_links_at_zero();
        let root_from_base_link = root_from_links
            .get(BASE_LINK)
            .copied()
            .unwrap_or_else(Isometry3::identity);
        let world_from_root = world_from_base_link * root_from_base_link.inverse();
        let options = UrdfLoaderOptions {
            make_roots_fixed: true,
            // Robot colliders never touch each other (self-contacts are disabled below):
            // collision groups keep those pairs out of the broad phase altogether instead of
            // letting the narrow phase create and filter them every step.
            collider_blueprint: ColliderBuilder::default()
                .density(0.0)
                .friction(ROBOT_FRICTION as f32)
                .collision_groups(InteractionGroups::new(
                    ROBOT_GROUP,
                    Group::ALL.difference(ROBOT_GROUP),
                    InteractionTestMode::And,
                ))
                .user_data(Materials::tag(Material::Robot)),
            // Gravity compensation of the robot's own links (what a UR controller does) is
            // modelled exactly: no gravity on robot links. Held cubes keep their weight. With
            // gravity on the links and 4 solver iterations, a held cube climbed 2.2 mm/s
            // between the pads (solver drift growing with g); compensated, 0.05 mm/s.
            rigid_body_blueprint: RigidBodyBuilder::dynamic().can_sleep(false).gravity_scale(
                if scene.robot.gravity_compensation {
                    0.0
                } else {
                    1.0
                },
            ),
            ..UrdfLoaderOptions::default()
        };
        // Links bolted on by fixed joints (the gripper body, the base) join their parent body:
        // fewer multibody links, same tree, same names and indices.
        let mut robot_description = arm.merged_fixed_links();
        // Links with colliders but no mass would make the mass matrix singular.
        for link in &mut robot_description.links {
            if link.inertial.mass.value == 0.0 && !link.collision.is_empty() {
                let i = DEFAULT_LINK_MASS_KG * 1e-4;
                link.inertial.mass.value = DEFAULT_LINK_MASS_KG;
                link.inertial.inertia.ixx = i;
                link.inertial.inertia.iyy = i;
                link.inertial.inertia.izz = i;
            }
        }
        let mut urdf_robot =
            UrdfRobot::from_robot(&robot_description, options, std::path::Path::new("/"));
        let link_names: Vec<String> = urdf_robot
            .links
            .iter()
            .map(|l| robot_description.links[l.urdf_link_index].name.clone())
            .collect();
        // Place every body at its link's pose with all joints at zero. (When the loader
        // squeezes an empty root link away, the new root loses the dropped joint's origin;
        // placing each body from the URDF tree here does not depend on that.)
        for (link, name) in urdf_robot.links.iter_mut().zip(&link_names) {
            let world_from_link = world_from_root * root_from_links[name];
            link.body
                .set_position(pose_from_iso(&world_from_link), false);
        }
        let joint_sources: Vec<Vec<usize>> = urdf_robot
            .joints
            .iter()
            .map(|j| {
                let mut v = vec![j.urdf_joint_index];
                v.extend(&j.merged_urdf_joint_indices);
                v
            })
            .collect();
        let handles = urdf_robot.insert_using_multibody_joints(
            &mut world.bodies,
            &mut world.colliders,
            &mut world.multibody_joints,
            UrdfMultibodyOptions::DISABLE_SELF_CONTACTS,
        );
        if order.robot_first {
            cubes = insert_cubes(&mut world, scene, order, &mut body_names);
        }
        let mut link_body: BTreeMap<String, RigidBodyHandle> = BTreeMap::new();
        for (name, link) in link_names.iter().zip(&handles.links) {
            link_body.insert(name.clone(), link.body);
            body_names.insert(link.body, format!("link {name}"));
        }
        let find_joint = |name: &str| -> Option<JointRef> {
            let index = robot_description
                .joints
                .iter()
                .position(|j| j.name == name)?;
            let k = joint_sources.iter().position(|s| s.contains(&index))?;
            let handle = handles.joints[k].joint?;
            let prismatic = robot_description.joints[index].joint_type
                == rapier3d_urdf::urdf_rs::JointType::Prismatic;
            Some(JointRef {
                handle,
                coord: if prismatic { 0 } else { 3 },
                axis: if prismatic {
                    JointAxis::LinX
                } else {
                    JointAxis::AngX
                },
            })
        };
        let missing = |name: &str| dyn_err(name, "joint was not turned into a multibody joint");
        let mut arm_refs = Vec::with_capacity(ARM_DOF);
        for joint in &arm_chain {
            arm_refs.push(find_joint(&joint.name).ok_or_else(|| missing(&joint.name))?);
        }
        let arm_joints: [JointRef; ARM_DOF] = arm_refs
            .try_into()
            .map_err(|_| dyn_err("arm", "wrong number of joints"))?;
        let arm_names: [String; ARM_DOF] = std::array::from_fn(|i| arm_chain[i].name.clone());
        let arm_effort: [f64; ARM_DOF] = std::array::from_fn(|i| arm_chain[i].limit.effort);
        let driver = find_joint(&driver_joint.name).ok_or_else(|| missing(&driver_joint.name))?;
        let mut followers = Vec::new();
        for joint in &gripper_joints {
            let Some(mimic) = &joint.mimic else { continue };
            if mimic.joint != driver_joint.name {
                return Err(SimError::Urdf {
                    path: gripper_path.clone(),
                    element: format!("joint '{}' <mimic>", joint.name),
                    message: format!("must mimic the driven joint '{}'", driver_joint.name),
                });
            }
            followers.push(Follower {
                joint: find_joint(&joint.name).ok_or_else(|| missing(&joint.name))?,
                multiplier: mimic.multiplier.unwrap_or(1.0),
                offset: mimic.offset.unwrap_or(0.0),
            });
        }
        let driver_range = [driver_joint.limit.lower, driver_joint.limit.upper];

        // How every moving gripper link sits on tool0 as a function of the driver.
        let link_motions = gripper_link_motions(
            &arm,
            &gripper,
            &gripper_joints,
            &root_from_links,
            &moving_links,
        );
        let mut gripper_bodies: Vec<(String, &rapier3d_urdf::UrdfLinkHandle)> = Vec::new();
        for (name, link) in link_names.iter().zip(&handles.links) {
            if moving_links.contains(name) {
                gripper_bodies.push((name.clone(), link));
            }
        }
        // Meshes on moving gripper links (fingertips, knuckles) collide as their convex hulls.
        // rapier3d-urdf loads every collision mesh as a triangle mesh (`TriMeshFlags::all`).
        // Measured with the vendor-style RG2 (its STL fingers' contact faces are flat, so the
        // hull keeps them exactly): as triangle meshes the default mission passed but ran 4.3x
        // slower (12.5 s against 2.9 s wall), the pads used 77-98 % of their friction against
        // 38-49 % as hulls, and a 1 kg cube at pad friction 0.3 was carried at 0.9x Coulomb's
        // bound (per-triangle contacts squeeze more than the motor does); as hulls it slips
        // there and is carried at 1.1x, as with the project's RG2. The gripper body and arm
        // meshes stay triangle meshes: they are not meant to touch what is grasped.
        for (name, link) in &gripper_bodies {
            for c in &link.colliders {
                if let Some(collider) = world.colliders.get_mut(c.handle)
                    && let Some(mesh) = collider.shape().as_trimesh()
                {
                    let n = mesh.vertices().len();
                    match SharedShape::convex_hull(mesh.vertices()) {
                        Some(hull) => collider.set_shape(hull),
                        None => warnings.push(format!(
                            "gripper link '{name}': no convex hull of its {n}-vertex mesh; it stays a triangle mesh"
                        )),
                    }
                }
            }
        }
        let with_colliders: Vec<String> = gripper_bodies
            .iter()
            .filter(|(_, l)| !l.colliders.is_empty())
            .map(|(n, _)| n.clone())
            .collect();
        let pad_links = choose_pads(
            &scene.gripper.pad_links,
            &moving_links,
            &with_colliders,
            &link_motions,
            driver_range,
            &gripper_path,
        )?;
        let mut robot_colliders = Vec::new();
        let mut pad_colliders = Vec::new();
        let mut fingers = Vec::new();
        for (name, link) in link_names.iter().zip(&handles.links) {
            let pad = pad_links.contains(name);
            if pad {
                fingers.push(Finger {
                    link: name.clone(),
                    colliders: link.colliders.iter().map(|c| c.handle).collect(),
                });
            }
            for c in &link.colliders {
                if pad {
                    if let Some(collider) = world.colliders.get_mut(c.handle) {
                        collider.user_data = Materials::tag(Material::Pad);
                    }
                    pad_colliders.push(c.handle);
                } else {
                    robot_colliders.push(c.handle);
                }
            }
        }
        let width_gain = 1.0 + followers.iter().map(|f| f.multiplier).sum::<f64>();
        let width_offset: f64 = followers.iter().map(|f| f.offset).sum();
        let all_prismatic = gripper_joints
            .iter()
            .all(|j| j.joint_type == rapier3d_urdf::urdf_rs::JointType::Prismatic);
        let width = width_map(
            &world,
            &fingers,
            &link_motions,
            driver_range,
            all_prismatic.then_some((width_gain, width_offset)),
            &driver_joint.name,
            &gripper_path,
            &mut warnings,
        )?;

        // Frames squeezed away by the loader (tool0, the TCP): find the nearest ancestor
        // link that became a body, and the fixed offset from it.
        let frame = |name: &str| -> Result<(RigidBodyHandle, Isometry3<f64>), SimError> {
            let mut cur = name.to_string();
            loop {
                if let Some(body) = link_body.get(&cur) {
                    let offset = root_from_links[&cur].inverse() * root_from_links[name];
                    return Ok((*body, offset));
                }
                let parent = robot_description
                    .joints
                    .iter()
                    .find(|j| j.child.link == cur)
                    .map(|j| j.parent.link.clone())
                    .ok_or_else(|| dyn_err(name, "frame has no body above it"))?;
                cur = parent;
            }
        };
        let tool0 = frame(TOOL0_LINK)?;
        let mut tcp = frame(&scene.gripper.tcp_link)?;
        // DH base = base_link rotated by pi about z (ROS-Industrial convention).
        let world_from_base = world_from_base_link * kinematics::base_link_from_base();
        let mut tool0_from_tcp =
            root_from_links[TOOL0_LINK].inverse() * root_from_links[&scene.gripper.tcp_link];
        // The TCP's offset from its link (the vendor RG2 has no TCP link).
        let offset = Vector3::from(scene.gripper.tcp_offset_m);
        if offset != Vector3::zeros() {
            let link_from_tcp = Isometry3::from_parts(offset.into(), UnitQuaternion::identity());
            tcp.1 *= link_from_tcp;
            tool0_from_tcp *= link_from_tcp;
        }

        // The planner's copy of the robot: which frame each collider rides on, and how the
        // gripper's links move with the driver.
        let arm_joint_names: Vec<&str> = arm_chain.iter().map(|j| j.name.as_str()).collect();
        let mut robot_parts = Vec::new();
        for (name, link) in link_names.iter().zip(&handles.links) {
            let frame = arm
                .movable_joints_to(name)
                .iter()
                .filter(|j| arm_joint_names.contains(&j.name.as_str()))
                .count();
            if frame == 0 {
                continue; // the fixed base: no motion changes what it touches
            }
            for c in &link.colliders {
                robot_parts.push(RobotCollider {
                    collider: c.handle,
                    body: link.body,
                    link: name.clone(),
                    frame,
                    motion: link_motions.get(name).cloned(),
                    pad: pad_links.contains(name),
                });
            }
        }

        let mut cell = Self {
            world,
            materials,
            step: 0,
            arm: arm_joints,
            arm_names,
            arm_effort,
            arm_limits: [None; ARM_DOF],
            arm_stiffness: scene.robot.joint_stiffness_nm_rad,
            arm_damping: scene.robot.joint_damping_nms_rad,
            driver,
            followers,
            driver_range,
            width,
            gripper_command: GripperCommand {
                width_m: 0.0,
                force_n: scene.gripper.force_n,
                speed_m_s: scene.gripper.speed_m_s,
            },
            driver_target: 0.0,
            gains: ServoGains::default(),
            pad_colliders,
            fingers,
            robot_parts,
            robot_colliders,
            table_colliders,
            cubes,
            body_names,
            tool0,
            tcp,
            world_from_base,
            tool0_from_tcp,
            warnings,
            refused: None,
        };
        cell.couple_fingers();
        cell.undamp_gripper_joints();
        cell.set_start_pose(&scene.robot.home_q_rad, scene.gripper.open_width_m)?;
        cell.free_followers();
        cell.arm_limits = std::array::from_fn(|i| {
            let j = cell.arm[i];
            let (mb, link) = cell.world.multibody_joints.get(j.handle)?;
            let l = mb.link(link)?.joint.data.limits(j.axis)?;
            Some([l.min, l.max])
        });
        cell.arm_limits_near();
        Ok(cell)
    }

    /// Removes rapier's default joint damping from the gripper's revolute joints.
    ///
    /// rapier gives every free angular DOF of a multibody a damping of 0.1 N m s/rad (linear
    /// DOFs get none); the URDF asks for none (the loader does not model `<dynamics>`). On
    /// the vendor-style RG2's six coupled revolute joints that summed to 0.6 N m s/rad at the
    /// driver, a viscous brake as strong as the finger servo's own damping: at a 1 N grip
    /// (0.096 N m at the driver) the fingers closed at 12 mm/s instead of the commanded
    /// 50 mm/s, and grips under 0.6 N did not close within the 5 s gripper budget. The
    /// project's RG2 (prismatic fingers) and the arm's joints are not touched.
    fn undamp_gripper_joints(&mut self) {
        let joints: Vec<JointRef> = std::iter::once(self.driver)
            .chain(self.followers.iter().map(|f| f.joint))
            .collect();
        for joint in joints {
            if joint.coord < 3 {
                continue; // a linear DOF: rapier gives it no damping
            }
            if let Some((mb, link_id)) = self.world.multibody_joints.get_mut(joint.handle)
                && let Some(dof) = mb.link(link_id).map(|l| l.assembly_id())
                && let Some(d) = mb.damping_mut().get_mut(dof)
            {
                *d = 0.0;
            }
        }
    }

    /// Adds the `<mimic>` couplings as multibody DOF couplings.
    fn couple_fingers(&mut self) {
        let driver = self.driver;
        let Some((_, driver_link)) = self.world.multibody_joints.get(driver.handle) else {
            return;
        };
        for f in &self.followers {
            let Some((mb, follower_link)) = self.world.multibody_joints.get_mut(f.joint.handle)
            else {
                continue;
            };
            mb.add_dof_coupling(MultibodyDofCoupling {
                link1: driver_link,
                dof1: 0,
                axis1: driver.coord,
                link2: follower_link,
                dof2: 0,
                axis2: f.joint.coord,
                coeff: f.multiplier as f32,
                offset: f.offset as f32,
            });
        }
    }

    /// Puts the arm in `q` and the fingers at `width_m` before the first step (a multibody
    /// is inserted at q = 0; one started outside its limits explodes).
    fn set_start_pose(&mut self, q: &[f64; ARM_DOF], width_m: f64) -> Result<(), SimError> {
        // Not clamped to the stroke: a width the fingers cannot reach is the scene's error.
        let driver_q = self.driver_for_width_unclamped(width_m);
        let mut targets: Vec<(JointRef, f64, String, String)> = self
            .arm
            .iter()
            .zip(q)
            .zip(&self.arm_names)
            .enumerate()
            .map(|(i, ((j, q), n))| (*j, *q, n.clone(), format!("robot.home_q_rad[{i}]")))
            .collect();
        let width_key = "gripper.open_width_m".to_string();
        targets.push((
            self.driver,
            driver_q,
            "gripper driver".into(),
            width_key.clone(),
        ));
        for f in &self.followers {
            targets.push((
                f.joint,
                f.multiplier * driver_q + f.offset,
                "gripper follower".into(),
                width_key.clone(),
            ));
        }
        let Some((mb, _)) = self.world.multibody_joints.get_mut(self.driver.handle) else {
            return Err(dyn_err("robot", "multibody missing"));
        };
        let mut disp = vec![0.0f32; mb.ndofs()];
        for (joint, value, name, key) in &targets {
            let Some((mb, link_id)) = self.world.multibody_joints.get(joint.handle) else {
                return Err(dyn_err(name, "joint missing from the multibody"));
            };
            let Some(link) = mb.link(link_id) else {
                return Err(dyn_err(name, "link missing from the multibody"));
            };
            let limits = link.joint.data.limits(joint.axis).map(|l| [l.min, l.max]);
            if let Some([lo, hi]) = limits {
                let v = *value as f32;
                if v < lo - 1e-6 || v > hi + 1e-6 {
                    return Err(SimError::StartOutsideLimits {
                        key: key.clone(),
                        joint: name.clone(),
                        value: *value,
                        lower: f64::from(lo),
                        upper: f64::from(hi),
                    });
                }
            }
            let current = link.joint.coords()[joint.coord];
            disp[link.assembly_id()] = *value as f32 - current;
        }
        let bodies = &mut self.world.bodies;
        let Some((mb, _)) = self.world.multibody_joints.get_mut(self.driver.handle) else {
            return Err(dyn_err("robot", "multibody missing"));
        };
        mb.apply_displacements(&disp);
        mb.forward_kinematics(bodies, true);
        mb.update_rigid_bodies(bodies, true);
        self.driver_target = driver_q;
        self.gripper_command.width_m = width_m;
        let q_now = self.arm_q();
        self.set_arm_targets(&q_now, &[0.0; ARM_DOF]);
        self.apply_gripper_servo(0.0);
        Ok(())
    }

    fn driver_for_width(&self, width_m: f64) -> f64 {
        self.driver_for_width_unclamped(width_m)
            .clamp(self.driver_range[0], self.driver_range[1])
    }

    fn driver_for_width_unclamped(&self, width_m: f64) -> f64 {
        match &self.width {
            WidthMap::JointSum => {
                // width = q_driver + sum(multiplier * q_driver + offset) for prismatic fingers.
                let gain = self.width_gain();
                let offset: f64 = self.followers.iter().map(|f| f.offset).sum();
                (width_m - offset) / gain
            }
            WidthMap::Pads { table, .. } => table.q_for_width(width_m),
        }
    }

    fn joint_coord(&self, joint: &JointRef) -> f64 {
        self.world
            .multibody_joints
            .get(joint.handle)
            .and_then(|(mb, link)| mb.link(link))
            .map(|l| f64::from(l.joint.coords()[joint.coord]))
            .unwrap_or(f64::NAN)
    }

    fn joint_rate(&self, joint: &JointRef) -> f64 {
        self.world
            .multibody_joints
            .get(joint.handle)
            .and_then(|(mb, link_id)| mb.link(link_id).map(|l| mb.joint_velocity(l)))
            .and_then(|v| v.get(0).copied())
            .map(f64::from)
            .unwrap_or(f64::NAN)
    }

    fn set_motor(&mut self, joint: JointRef, pos: f64, vel: f64, k: f64, c: f64, max: f64) {
        if let Some((mb, link_id)) = self.world.multibody_joints.get_mut(joint.handle)
            && let Some(link) = mb.link_mut(link_id)
        {
            let data = &mut link.joint.data;
            data.set_motor_model(joint.axis, MotorModel::ForceBased);
            data.set_motor(joint.axis, pos as f32, vel as f32, k as f32, c as f32);
            data.set_motor_max_force(joint.axis, max as f32);
        }
    }

    /// Arm joint positions, rad, in chain order (`shoulder_pan_joint` first).
    pub fn arm_q(&self) -> [f64; ARM_DOF] {
        std::array::from_fn(|i| self.joint_coord(&self.arm[i]))
    }

    /// Arm joint velocities, rad/s.
    pub fn arm_qd(&self) -> [f64; ARM_DOF] {
        std::array::from_fn(|i| self.joint_rate(&self.arm[i]))
    }

    /// The arm joints' URDF names, in chain order.
    pub fn arm_joint_names(&self) -> &[String; ARM_DOF] {
        &self.arm_names
    }

    /// Sets the arm's position-mode motor targets: torque = k (q_target - q) + c (qd_target -
    /// qd), limited to each joint's URDF effort.
    ///
    /// A NaN or infinite value is refused: the targets stay as they were and the next
    /// [`Cell::step`] returns [`SimError::NonFiniteCommand`] (rapier's motor constraints
    /// would panic on it).
    pub fn set_arm_targets(&mut self, q_target: &[f64; ARM_DOF], qd_target: &[f64; ARM_DOF]) {
        let bad = (q_target.iter().position(|x| !x.is_finite()))
            .map(|i| format!("q_target[{i}]"))
            .or_else(|| {
                (qd_target.iter().position(|x| !x.is_finite())).map(|i| format!("qd_target[{i}]"))
            });
        if let Some(field) = bad {
            self.refused.get_or_insert(("arm command", field));
            return;
        }
        for i in 0..ARM_DOF {
            let (k, c, max) = (self.arm_stiffness, self.arm_damping, self.arm_effort[i]);
            self.set_motor(self.arm[i], q_target[i], qd_target[i], k, c, max);
        }
    }

    /// Commands the gripper: the fingers move toward `width_m` at `speed_m_s`, each pushing
    /// with at most `force_n`.
    ///
    /// A NaN or infinite value is refused: the command stays as it was and the next
    /// [`Cell::step`] returns [`SimError::NonFiniteCommand`].
    pub fn command_gripper(&mut self, command: &GripperCommand) {
        let fields = [
            ("width_m", command.width_m),
            ("force_n", command.force_n),
            ("speed_m_s", command.speed_m_s),
        ];
        if let Some((field, _)) = fields.iter().find(|(_, v)| !v.is_finite()) {
            self.refused
                .get_or_insert(("gripper command", (*field).to_string()));
            return;
        }
        if command.width_m != self.gripper_command.width_m {
            // A new goal: the ramp starts where the fingers are, not where the last ramp
            // ended (after a grasp that is 0, far inside the object).
            self.driver_target = self.joint_coord(&self.driver);
        }
        self.gripper_command = *command;
    }

    /// The last gripper command.
    pub fn gripper_command(&self) -> GripperCommand {
        self.gripper_command
    }

    /// Width between the pads, m: the separation of their inner faces along the closing
    /// axis, measured on the simulated pad bodies (for the project's RG2, whose fingers are
    /// two mirrored prismatic joints meeting at the centre, the sum of the finger joints).
    pub fn gripper_width_m(&self) -> f64 {
        match self.measured_pads() {
            Some((width, _)) => width,
            None => {
                self.joint_coord(&self.driver)
                    + self
                        .followers
                        .iter()
                        .map(|f| self.joint_coord(&f.joint))
                        .sum::<f64>()
            }
        }
    }

    /// Rate of change of the pad width, m/s.
    pub fn gripper_width_rate_m_s(&self) -> f64 {
        match self.measured_pads() {
            Some((_, rate)) => rate,
            None => {
                self.joint_rate(&self.driver)
                    + self
                        .followers
                        .iter()
                        .map(|f| self.joint_rate(&f.joint))
                        .sum::<f64>()
            }
        }
    }

    /// The pad separation and its rate measured on the simulated bodies, for a width measured
    /// between pads ([`WidthMap::Pads`]); `None` for the sum of the finger joints. The rate is
    /// the two facing points' relative velocity along the closing axis.
    fn measured_pads(&self) -> Option<(f64, f64)> {
        let WidthMap::Pads {
            table,
            axis_tool0,
            pads,
        } = &self.width
        else {
            return None;
        };
        let placed = |k: usize| -> PlacedPad<'_> {
            self.fingers[pads[k]]
                .colliders
                .iter()
                .filter_map(|h| {
                    let c = self.world.colliders.get(*h)?;
                    let body = self.world.bodies.get(c.parent()?)?;
                    let body_from_collider = c.position_wrt_parent().map(iso_from_pose)?;
                    Some((
                        iso_from_pose(body.position()) * body_from_collider,
                        c.shape(),
                    ))
                })
                .collect()
        };
        let axis = self.world_from_tool0().rotation * axis_tool0;
        let fallback = || {
            let q = self.joint_coord(&self.driver);
            (
                table.width(q),
                table.slope(q) * self.joint_rate(&self.driver),
            )
        };
        let Some((width, on_a, on_b)) = linkage::pad_separation(&placed(0), &placed(1), &axis)
        else {
            return Some(fallback());
        };
        let velocity = |k: usize, p: &nalgebra::Point3<f64>| {
            let body = self.fingers[pads[k]]
                .colliders
                .first()
                .and_then(|h| self.world.colliders.get(*h))
                .and_then(|c| c.parent())
                .and_then(|b| self.world.bodies.get(b))?;
            Some(na_from_vector(
                body.velocity_at_point(vector_from_na(&p.coords)),
            ))
        };
        match (velocity(0, &on_a), velocity(1, &on_b)) {
            (Some(va), Some(vb)) => Some((width, (vb - va).dot(&axis))),
            _ => Some((width, fallback().1)),
        }
    }

    /// The width gained per unit of driver travel: 1 + the followers' `<mimic>` multipliers
    /// (2 for two mirrored prismatic fingers).
    fn width_gain(&self) -> f64 {
        1.0 + self.followers.iter().map(|f| f.multiplier).sum::<f64>()
    }

    /// Moves the rate-limited finger target one step and writes the gripper's one motor.
    ///
    /// The gripper has one actuator, on the driven joint, as the RG2 has one motor driving
    /// both fingers through its linkage: the followers carry no motor and no limit, only their
    /// `<mimic>` coupling. By virtual work, a driver force `F_d` squeezes an object between
    /// the pads with `F_d / gain` per pad (`gain` = [`Self::width_gain`]), so the motor's force
    /// limit is `force_n * gain`, and its gains are the per-finger servo gains times `gain`.
    ///
    /// Why one motor and not one per finger (the first design): every motor, limit and
    /// coupling row of the multibody is solved one after another in the order rapier keeps
    /// its awake bodies in, and that order changes whenever a body falls asleep (rapier
    /// moves its last awake body into the sleeper's slot). With a motor on each finger and
    /// the arm's six joints between them in that order, the two finger rows and the coupling
    /// did not converge in 4 substeps: the pad forces alternated 18.9 / 20.8 N and a single
    /// cube turned 18.6 deg and slid 11 mm between the pads while they closed (a `slip` at
    /// 20 N). With the motor and the coupling on the same link both are solved together,
    /// whatever the order: `crates/sim/tests/grasp_order.rs` pins that.
    ///
    /// For a width measured between pads through a linkage ([`WidthMap::Pads`]) the same holds
    /// with the local gain `dw/dq` of the table at the driver's current value: the target
    /// width moves at `speed_m_s` and is mapped to the driver through the table, the force
    /// limit is `force_n * |dw/dq|` (each pad moves `dw/2` for `dq`, so by virtual work a
    /// driver torque `tau` squeezes with `tau / |dw/dq|` per pad), and the gains are the
    /// per-pad ones times `(dw/dq)^2 / 2` (a pad `e` off its target feels the per-pad
    /// stiffness times `e`). For two prismatic fingers `dw/dq` = 2, and these are the
    /// expressions above.
    fn apply_gripper_servo(&mut self, dt: f64) {
        let cmd = self.gripper_command;
        if let WidthMap::Pads { table, .. } = &self.width {
            let [lo, hi] = table.width_range();
            let goal = cmd.width_m.clamp(lo, hi);
            let from = table.width(self.driver_target);
            let max_step = cmd.speed_m_s.max(0.0) * dt;
            let next = from + (goal - from).clamp(-max_step, max_step);
            let target = table
                .q_for_width(next)
                .clamp(self.driver_range[0], self.driver_range[1]);
            let rate = if dt > 0.0 {
                (target - self.driver_target) / dt
            } else {
                0.0
            };
            self.driver_target = target;
            let slope = table
                .slope(self.joint_coord(&self.driver))
                .abs()
                .max(MIN_WIDTH_SLOPE);
            let gain2 = slope * slope / 2.0;
            let (k, c, f) = (
                self.gains.finger_stiffness_n_m * gain2,
                self.gains.finger_damping_ns_m * gain2,
                cmd.force_n.max(0.0) * slope,
            );
            self.set_motor(self.driver, target, rate, k, c, f);
            return;
        }
        let goal = self.driver_for_width(cmd.width_m);
        let gain = self.width_gain();
        let max_step = cmd.speed_m_s.max(0.0) / gain * dt;
        let delta = (goal - self.driver_target).clamp(-max_step, max_step);
        self.driver_target += delta;
        let rate = if dt > 0.0 { delta / dt } else { 0.0 };
        let (k, c, f) = (
            self.gains.finger_stiffness_n_m * gain,
            self.gains.finger_damping_ns_m * gain,
            cmd.force_n.max(0.0) * gain,
        );
        let target = self.driver_target;
        self.set_motor(self.driver, target, rate, k, c, f);
    }

    /// Leaves the followers to their coupling: no limit rows of their own (the driver's limits
    /// and the coupling bound them), so every gripper row lives on the driver's link.
    fn free_followers(&mut self) {
        for follower in &self.followers {
            if let Some((mb, link_id)) = self.world.multibody_joints.get_mut(follower.joint.handle)
                && let Some(link) = mb.link_mut(link_id)
            {
                let data = &mut link.joint.data;
                data.limit_axes.remove(follower.joint.axis.into());
                data.motor_axes.remove(follower.joint.axis.into());
            }
        }
    }

    /// Arms each arm joint's limit constraint only within `LIMIT_ARMING_MARGIN_RAD` of a limit.
    fn arm_limits_near(&mut self) {
        for (joint, limits) in self.arm.iter().zip(self.arm_limits) {
            let Some([lo, hi]) = limits else { continue };
            if let Some((mb, link_id)) = self.world.multibody_joints.get_mut(joint.handle)
                && let Some(link) = mb.link_mut(link_id)
            {
                let q = link.joint.coords()[joint.coord];
                let near = q < lo + LIMIT_ARMING_MARGIN_RAD || q > hi - LIMIT_ARMING_MARGIN_RAD;
                let data = &mut link.joint.data;
                if near {
                    data.limit_axes.insert(joint.axis.into());
                } else {
                    data.limit_axes.remove(joint.axis.into());
                }
            }
        }
    }

    /// Advances the world by one fixed step, then checks that the state is finite and sane.
    pub fn step(&mut self) -> Result<(), SimError> {
        if let Some((command, field)) = self.refused.take() {
            return Err(SimError::NonFiniteCommand {
                step: self.step,
                command: command.to_string(),
                field,
            });
        }
        let dt = f64::from(self.world.integration_parameters.dt);
        self.apply_gripper_servo(dt);
        self.arm_limits_near();
        self.world.step_with_events(&self.materials, &());
        self.step += 1;
        self.check_state()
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

    /// The DH `base` frame of the arm in the world (`base_link` rotated by pi about z).
    pub fn world_from_base(&self) -> Isometry3<f64> {
        self.world_from_base
    }

    /// The flange frame `tool0` as simulated (read from the rapier bodies).
    pub fn world_from_tool0(&self) -> Isometry3<f64> {
        self.body_pose(self.tool0.0) * self.tool0.1
    }

    /// The gripper TCP as simulated.
    pub fn world_from_tcp(&self) -> Isometry3<f64> {
        self.body_pose(self.tcp.0) * self.tcp.1
    }

    /// `tool0` -> TCP as designed in the URDFs (exact, `f64`): the kinematic model's tool.
    pub fn tool0_from_tcp(&self) -> Isometry3<f64> {
        self.tool0_from_tcp
    }

    fn body_pose(&self, handle: RigidBodyHandle) -> Isometry3<f64> {
        self.world
            .bodies
            .get(handle)
            .map(|b| iso_from_pose(b.position()))
            .unwrap_or_else(Isometry3::identity)
    }

    /// Names of the cubes, in scene order.
    pub fn cube_names(&self) -> impl Iterator<Item = &str> {
        self.cubes.iter().map(|c| c.name.as_str())
    }

    /// Ground-truth pose of a cube (`world_from_cube`), if it exists. Read only: nothing in
    /// this crate's public API writes cube state.
    pub fn cube_pose(&self, name: &str) -> Option<Isometry3<f64>> {
        let cube = self.cubes.iter().find(|c| c.name == name)?;
        Some(self.body_pose(cube.body))
    }

    /// A cube's linear and angular speed (m/s, rad/s).
    pub fn cube_speed(&self, name: &str) -> Option<(f64, f64)> {
        let cube = self.cubes.iter().find(|c| c.name == name)?;
        let body = self.world.bodies.get(cube.body)?;
        Some((
            f64::from(body.linvel().length()),
            f64::from(body.angvel().length()),
        ))
    }

    /// A cube's edge length, m.
    pub fn cube_size_m(&self, name: &str) -> Option<f64> {
        self.cubes.iter().find(|c| c.name == name).map(|c| c.size_m)
    }

    /// Normal contact force between the pads and the cubes, per finger, N (the solver's
    /// contact impulses divided by dt): left, right for the RG2.
    pub fn pad_forces_n(&self) -> Vec<f64> {
        self.pad_contacts().iter().map(|p| p.normal_n).collect()
    }

    /// Each finger's contact forces on the cubes in the last step: the normal force (the sum
    /// of its contact points' normal impulses over dt) and the friction force (the magnitude
    /// of the sum, per contact manifold, of the points' tangent impulses over dt; the points of
    /// one manifold share its tangent basis).
    pub fn pad_contacts(&self) -> Vec<control::PadContact> {
        let dt = self.dt_s();
        self.fingers
            .iter()
            .map(|finger| {
                let mut normal = 0.0f64;
                let mut friction = 0.0f64;
                let mut cubes = Vec::new();
                for cube in &self.cubes {
                    let mut touched = false;
                    for pad in &finger.colliders {
                        let Some(pair) = self.world.narrow_phase.contact_pair(*pad, cube.collider)
                        else {
                            continue;
                        };
                        for manifold in pair.solver_manifolds() {
                            let mut t = [0.0f64; 2];
                            for point in &manifold.points {
                                normal += f64::from(point.data.impulse) / dt;
                                t[0] += f64::from(point.data.tangent_impulse[0]);
                                t[1] += f64::from(point.data.tangent_impulse[1]);
                                touched |= point.data.impulse > 0.0;
                            }
                            friction += t[0].hypot(t[1]) / dt;
                        }
                    }
                    if touched {
                        cubes.push(cube.name.clone());
                    }
                }
                control::PadContact {
                    finger: finger.link.clone(),
                    normal_n: normal,
                    friction_n: friction,
                    cubes,
                }
            })
            .collect()
    }

    /// Names of cubes that touch a pad now.
    pub fn cubes_touching_pads(&self) -> Vec<&str> {
        self.cubes
            .iter()
            .filter(|c| {
                self.pad_colliders.iter().any(|pad| {
                    self.world
                        .narrow_phase
                        .contact_pair(*pad, c.collider)
                        .is_some_and(|p| p.has_any_active_contact())
                })
            })
            .map(|c| c.name.as_str())
            .collect()
    }

    /// Every pair of bodies touching now: the solver applied a normal force between them in
    /// the last step (fresh every step, unlike the narrow phase's recycled contact points,
    /// whose distances can be 5 cm stale). Pairs of two fixed bodies (the robot's base on its
    /// table) are left out; a robot link comes first in its pair.
    pub fn contacts(&self) -> Vec<control::Contact> {
        let dt = self.dt_s();
        let mut out = Vec::new();
        for pair in self.world.narrow_phase.contact_pairs() {
            let impulse = pair.total_impulse_magnitude();
            if impulse <= 0.0 {
                continue;
            }
            let body_of = |c: ColliderHandle| self.world.colliders.get(c).and_then(|c| c.parent());
            let (Some(b1), Some(b2)) = (body_of(pair.collider1), body_of(pair.collider2)) else {
                continue;
            };
            let dynamic =
                |b: RigidBodyHandle| self.world.bodies.get(b).is_some_and(|b| b.is_dynamic());
            if !dynamic(b1) && !dynamic(b2) {
                continue;
            }
            let (Some(a), Some(b)) = (self.body_ref(b1), self.body_ref(b2)) else {
                continue;
            };
            let (a, b) = if matches!(b, control::BodyRef::Link { .. })
                && !matches!(a, control::BodyRef::Link { .. })
            {
                (b, a)
            } else {
                (a, b)
            };
            let distance_m = match (
                self.world.colliders.get(pair.collider1),
                self.world.colliders.get(pair.collider2),
            ) {
                (Some(c1), Some(c2)) => rapier3d::parry::query::distance(
                    c1.position(),
                    c1.shape(),
                    c2.position(),
                    c2.shape(),
                )
                .map_or(0.0, |d| f64::from(d.distance)),
                _ => 0.0,
            };
            out.push(control::Contact {
                a,
                b,
                force_n: f64::from(impulse) / dt,
                distance_m,
            });
        }
        out
    }

    /// The [`control::BodyRef`] of a body, from its display name.
    fn body_ref(&self, body: RigidBodyHandle) -> Option<control::BodyRef> {
        let name = self.body_names.get(&body)?;
        Some(if let Some(link) = name.strip_prefix("link ") {
            control::BodyRef::Link {
                link: link.to_string(),
                finger: self.fingers.iter().any(|f| f.link == link),
            }
        } else if let Some(cube) = name.strip_prefix("cube ") {
            control::BodyRef::Cube(cube.to_string())
        } else if let Some(table) = name.strip_prefix("table ") {
            control::BodyRef::Table(table.to_string())
        } else {
            control::BodyRef::Floor
        })
    }

    /// Every contact force on the robot's links and fingers in the last step, in the world:
    /// each contact point's normal impulse along the manifold's normal and its friction
    /// impulse in the manifold's tangent basis, over dt. The basis is the one rapier's solver
    /// builds from the normal for a multibody contact (the robot is one): the orthonormal
    /// vector of Duff et al., "Building an Orthonormal Basis, Revisited" (JCGT 2017), and the
    /// cross product, so the step's total friction impulse, which rapier keeps in those
    /// coordinates, is turned back into a world vector exactly.
    pub fn robot_contact_forces(&self) -> Vec<control::ContactForce> {
        let dt = self.dt_s();
        let mut out = Vec::new();
        let part = |c: ColliderHandle| self.robot_parts.iter().find(|p| p.collider == c);
        for pair in self.world.narrow_phase.contact_pairs() {
            if pair.total_impulse_magnitude() <= 0.0 {
                continue;
            }
            // The robot's side: +1 when it is collider1 (the impulses are on body 1), -1 when
            // it is collider2.
            let (robot, robot_collider, sign) = match (part(pair.collider1), part(pair.collider2)) {
                (Some(p), None) => (p, pair.collider1, 1.0),
                (None, Some(p)) => (p, pair.collider2, -1.0),
                _ => continue,
            };
            let Some(collider) = self.world.colliders.get(robot_collider) else {
                continue;
            };
            let world_from_collider = iso_from_pose(collider.position());
            for manifold in pair.solver_manifolds() {
                let normal = na_from_vector(manifold.data.normal);
                let force_dir1 = -normal;
                let tangent1 = orthonormal_vector(&force_dir1);
                let tangent2 = force_dir1.cross(&tangent1);
                for point in &manifold.points {
                    let n = f64::from(point.data.impulse);
                    let t = point.data.tangent_impulse;
                    let friction = tangent1 * f64::from(t[0]) + tangent2 * f64::from(t[1]);
                    // On body 1: -normal * n (pushed away from body 2) and the friction.
                    let on_body1 = -normal * n + friction;
                    let force = on_body1 * sign / dt;
                    if force.norm() == 0.0 {
                        continue;
                    }
                    let local = if sign > 0.0 {
                        point.local_p1
                    } else {
                        point.local_p2
                    };
                    let p = world_from_collider * nalgebra::Point3::from(na_from_vector(local));
                    out.push(control::ContactForce {
                        link: robot.link.clone(),
                        finger: robot.pad,
                        frame: robot.frame,
                        point_m: [p.x, p.y, p.z],
                        force_n: [force.x, force.y, force.z],
                    });
                }
            }
        }
        out
    }

    /// Robot parts (links, pads) in contact with a table or the floor now, as
    /// `(robot body, table)` names. The base link resting on its table does not count.
    pub fn robot_table_contacts(&self) -> Vec<(String, String)> {
        let mut out = Vec::new();
        for robot in self.robot_colliders.iter().chain(&self.pad_colliders) {
            let Some(collider) = self.world.colliders.get(*robot) else {
                continue;
            };
            let Some(parent) = collider.parent() else {
                continue;
            };
            if self
                .world
                .bodies
                .get(parent)
                .is_some_and(|b| !b.is_dynamic())
            {
                continue;
            }
            for (table, handle) in &self.table_colliders {
                let Some(pair) = self.world.narrow_phase.contact_pair(*robot, *handle) else {
                    continue;
                };
                if let Some((_, contact)) = pair.find_deepest_contact()
                    && contact.dist <= 0.0
                {
                    let body = self.body_names.get(&parent).cloned().unwrap_or_default();
                    let at = self.body_pose(parent).translation.vector;
                    out.push((
                        body,
                        format!(
                            "{table} (depth {:.1} mm, body at ({:.3}, {:.3}, {:.3}))",
                            -contact.dist * 1e3,
                            at.x,
                            at.y,
                            at.z
                        ),
                    ));
                }
            }
        }
        out
    }

    /// The robot's collision shapes as a planner needs them: each on the frame of `model` it
    /// rides on (measured now, from the simulated bodies and `model`'s forward kinematics at
    /// the current joint positions, so `model` must be the DH model of the simulated arm),
    /// with the fingers placed at `gripper_width_m`. Meshes are given as their convex hulls.
    /// The fixed base is left out: no motion changes what it touches.
    pub fn robot_shapes(
        &self,
        model: &kinematics::UrModel,
        gripper_width_m: f64,
    ) -> geometry::RobotShapes {
        let frames = model.base_from_dh_frames(&self.arm_q());
        let world_from_tool0 = self.world_from_tool0();
        let q_driver = self.driver_for_width(gripper_width_m);
        let mut parts = Vec::new();
        for part in &self.robot_parts {
            let Some(collider) = self.world.colliders.get(part.collider) else {
                continue;
            };
            let world_from_body = match &part.motion {
                Some(motion) => motion.world_from_link(&world_from_tool0, q_driver),
                None => self.body_pose(part.body),
            };
            let world_from_frame = self.world_from_base * frames[part.frame];
            let body_from_collider = collider
                .position_wrt_parent()
                .map(iso_from_pose)
                .unwrap_or_else(Isometry3::identity);
            let frame_from_collider =
                world_from_frame.inverse() * world_from_body * body_from_collider;
            for (collider_from_shape, shape) in
                crate::snapshot::describe_collider(collider.shape(), true)
            {
                parts.push(geometry::RobotPart {
                    link: part.link.clone(),
                    kind: if part.pad {
                        geometry::PartKind::Finger
                    } else {
                        geometry::PartKind::Link
                    },
                    frame: part.frame,
                    frame_from_part: frame_from_collider * collider_from_shape,
                    solid: geometry::Solid::new(&shape),
                });
            }
        }
        geometry::RobotShapes {
            parts,
            gripper_width_m,
        }
    }

    /// What the loader tolerated or ignored (for the report).
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// A hash of the whole dynamic state (every body's pose and velocity bits, and the step):
    /// the same scene and binary give the same hash.
    pub fn state_hash(&self) -> u64 {
        let mut h = Fnv64::new();
        h.write(&self.step.to_le_bytes());
        for (_, body) in self.world.bodies.iter() {
            let p = body.position();
            for x in [
                p.translation.x,
                p.translation.y,
                p.translation.z,
                p.rotation.x,
                p.rotation.y,
                p.rotation.z,
                p.rotation.w,
            ] {
                h.write(&x.to_bits().to_le_bytes());
            }
            let v = body.linvel();
            let w = body.angvel();
            for x in [v.x, v.y, v.z, w.x, w.y, w.z] {
                h.write(&x.to_bits().to_le_bytes());
            }
        }
        h.finish()
    }

    /// The world's gravity, m/s^2.
    pub fn gravity_m_s2(&self) -> Vector3<f64> {
        na_from_vector(self.world.gravity)
    }
}

/// A unit vector orthogonal to the unit vector `n`: Duff et al., "Building an Orthonormal
/// Basis, Revisited" (JCGT 6(1), 2017), the construction rapier uses for contact tangents.
fn orthonormal_vector(n: &Vector3<f64>) -> Vector3<f64> {
    let sign = 1.0f64.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    Vector3::new(b, sign + n.y * n.y * a, -n.y)
}

/// FNV-1a, 64 bit: a tiny, stable hash (std's hasher is not guaranteed stable across releases).
struct Fnv64(u64);

impl Fnv64 {
    fn new() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
    fn write(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.0 ^= u64::from(*b);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    fn finish(&self) -> u64 {
        self.0
    }
}

// Read-only access for `crate::snapshot` and the recorder (issue 9).
impl Cell {
    /// The arm's motor position targets, rad, in chain order: what the controller commanded
    /// (NaN for a joint without a motor).
    pub fn arm_targets(&self) -> [f64; ARM_DOF] {
        std::array::from_fn(|i| {
            let joint = &self.arm[i];
            self.world
                .multibody_joints
                .get(joint.handle)
                .and_then(|(mb, link)| mb.link(link))
                .and_then(|l| l.joint.data.motor(joint.axis))
                .map(|m| f64::from(m.target_pos))
                .unwrap_or(f64::NAN)
        })
    }

    /// The rapier world, read only.
    pub(crate) fn world(&self) -> &PhysicsWorld {
        &self.world
    }

    /// Every body's display name (`floor`, `table front`, `cube red`, `link wrist_1_link`).
    pub(crate) fn body_names(&self) -> &HashMap<RigidBodyHandle, String> {
        &self.body_names
    }

    /// The finger pad colliders.
    pub(crate) fn pad_colliders(&self) -> &[ColliderHandle] {
        &self.pad_colliders
    }
}
