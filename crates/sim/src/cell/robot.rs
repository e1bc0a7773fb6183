//! The robot from its URDFs: the arm and the gripper checked for what the cell needs, the
//! gripper mounted on the flange, one multibody inserted at the scene's base pose, and the
//! lookups of its joints, bodies and frames.

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rapier3d::prelude::*;
use rapier3d_urdf::urdf_rs::{Joint, JointType, Robot};
use rapier3d_urdf::{UrdfLinkHandle, UrdfLoaderOptions, UrdfMultibodyOptions, UrdfRobot};
use scene::Scene;

use super::friction::{Material, Materials, ROBOT_FRICTION};
use super::joint::JointRef;
use super::{ARM_DOF, BASE_LINK, TOOL0_LINK, dyn_err};
use crate::SimError;
use crate::convert::pose_from_iso;
use crate::description::{DEFAULT_LINK_MASS_KG, Description};
use crate::linkage::LinkMotion;

/// The collision group of every robot collider (links and pads) until
/// [`LoadedRobot::enable_self_contacts`] gives each link its own.
const ROBOT_GROUP: Group = Group::GROUP_1;
/// The one group no robot link is a member of: the rest of the world (member of every
/// group) always meets the robot through it.
const WORLD_ONLY_GROUP: Group = Group::GROUP_32;

/// The principal inertia given to a link that has colliders but no mass, kg m^2: its default
/// mass at a 1 cm radius of gyration (a massless link would make the mass matrix singular).
const DEFAULT_LINK_INERTIA_KG_M2: f64 = DEFAULT_LINK_MASS_KG * 1e-4;

/// The arm's and the gripper's URDFs, checked for what the cell needs, the gripper mounted
/// on the arm.
pub(super) struct RobotUrdfs {
    /// The arm with the gripper attached on `robot.flange_link`.
    pub arm: Description,
    /// The gripper alone.
    pub gripper: Description,
    /// The arm's movable joints from the base to `tool0`, [`ARM_DOF`] of them.
    pub arm_chain: Vec<Joint>,
    /// The gripper's movable joints, in URDF order.
    pub gripper_joints: Vec<Joint>,
    /// The one gripper joint without `<mimic>`: the motor's; every other one mimics it.
    pub driver_joint: Joint,
    /// Every link a gripper joint moves (fingers, knuckles); the pads are chosen among them.
    pub moving_links: Vec<String>,
}

fn urdf_err(path: &Path, element: String, message: impl Into<String>) -> SimError {
    SimError::Urdf {
        path: path.to_path_buf(),
        element,
        message: message.into(),
    }
}

impl RobotUrdfs {
    /// Loads both URDFs, checks their frames and joints, and attaches the gripper.
    pub fn load(scene: &Scene, search_path: &[PathBuf]) -> Result<Self, SimError> {
        let mut arm = Description::load(&scene.robot.urdf, search_path)?;
        let gripper = Description::load(&scene.gripper.urdf, search_path)?;
        check_frames(&arm, &gripper, &scene.gripper.tcp_link)?;
        let arm_chain: Vec<Joint> = arm
            .movable_joints_to(TOOL0_LINK)
            .into_iter()
            .cloned()
            .collect();
        if arm_chain.len() != ARM_DOF {
            return Err(urdf_err(
                &arm.path,
                format!("chain to '{TOOL0_LINK}'"),
                format!(
                    "has {} movable joints, a UR arm has {ARM_DOF}",
                    arm_chain.len()
                ),
            ));
        }
        let gripper_joints: Vec<Joint> = gripper
            .robot
            .joints
            .iter()
            .filter(|j| j.joint_type != JointType::Fixed)
            .cloned()
            .collect();
        let driver_joint = driver_joint(&gripper_joints, &gripper.path)?;
        check_mimics(&gripper_joints, &driver_joint, &gripper.path)?;
        let moving_links = gripper_joints
            .iter()
            .map(|j| j.child.link.clone())
            .collect();
        arm.attach(&gripper, &scene.robot.flange_link)?;
        Ok(Self {
            arm,
            gripper,
            arm_chain,
            gripper_joints,
            driver_joint,
            moving_links,
        })
    }
}

/// The arm has `tool0` and `base_link`, the gripper the scene's TCP link.
fn check_frames(arm: &Description, gripper: &Description, tcp_link: &str) -> Result<(), SimError> {
    if !arm.has_link(TOOL0_LINK) {
        return Err(urdf_err(
            &arm.path,
            format!("link '{TOOL0_LINK}'"),
            "missing: the arm needs a flange frame named tool0",
        ));
    }
    if !arm.has_link(BASE_LINK) {
        return Err(urdf_err(
            &arm.path,
            format!("link '{BASE_LINK}'"),
            "missing: the arm is mounted by its base_link",
        ));
    }
    if !gripper.has_link(tcp_link) {
        return Err(urdf_err(
            &gripper.path,
            format!("link '{tcp_link}'"),
            "missing: gripper.tcp_link names the TCP frame",
        ));
    }
    Ok(())
}

/// The gripper's driven joint: the first movable one without `<mimic>`, prismatic or
/// revolute, with limits.
fn driver_joint(gripper_joints: &[Joint], path: &Path) -> Result<Joint, SimError> {
    let driver = gripper_joints
        .iter()
        .find(|j| j.mimic.is_none())
        .cloned()
        .ok_or_else(|| {
            urdf_err(
                path,
                "robot".into(),
                "has no driven finger joint (every movable joint has <mimic>)",
            )
        })?;
    if !matches!(
        driver.joint_type,
        JointType::Prismatic | JointType::Revolute
    ) || driver.limit.lower >= driver.limit.upper
    {
        return Err(urdf_err(
            path,
            format!("joint '{}'", driver.name),
            "the driven finger joint must be prismatic or revolute with limits \
             (the width is tabulated over its range)",
        ));
    }
    Ok(driver)
}

/// Every `<mimic>` names the driven joint (one motor drives the whole linkage).
fn check_mimics(gripper_joints: &[Joint], driver: &Joint, path: &Path) -> Result<(), SimError> {
    for joint in gripper_joints {
        if let Some(mimic) = &joint.mimic
            && mimic.joint != driver.name
        {
            return Err(urdf_err(
                path,
                format!("joint '{}' <mimic>", joint.name),
                format!("must mimic the driven joint '{}'", driver.name),
            ));
        }
    }
    Ok(())
}

/// A body and a frame fixed on it (a frame the loader squeezed away, such as `tool0`).
#[derive(Clone, Copy, Debug)]
pub(super) struct BodyFrame {
    /// The body the frame rides on.
    pub body: RigidBodyHandle,
    /// The frame in the body.
    pub body_from_frame: Isometry3<f64>,
}

/// The robot's fixed frames: the flange and the TCP on their bodies, and the designed ones.
#[derive(Clone, Copy, Debug)]
pub(super) struct Frames {
    /// `tool0` on the body it rides on.
    pub tool0: BodyFrame,
    /// The TCP (`gripper.tcp_link` plus `gripper.tcp_offset_m`) on its body.
    pub tcp: BodyFrame,
    /// The arm's DH `base` frame in the world.
    pub world_from_base: Isometry3<f64>,
    /// `tool0` -> TCP as designed in the URDFs (exact, `f64`).
    pub tool0_from_tcp: Isometry3<f64>,
}

/// One link of the multibody: its URDF name, its body and its colliders.
pub(super) struct RobotLink {
    /// The URDF link (after fixed links were merged).
    pub name: String,
    /// Its body and colliders in the world.
    pub handle: UrdfLinkHandle,
}

/// One joint of the multibody and the URDF joints it stands for.
struct InsertedJoint {
    /// `None` for a joint the loader did not turn into a multibody joint.
    handle: Option<MultibodyJointHandle>,
    /// Indices into the merged description's joints: its own and those merged into it.
    urdf_joints: Vec<usize>,
}

/// A robot collider, for the planner's copy of the robot's shapes and the contact forces on
/// the robot.
#[derive(Clone, Debug)]
pub(super) struct RobotCollider {
    pub collider: ColliderHandle,
    pub body: RigidBodyHandle,
    /// The URDF link of its body (after fixed links were merged).
    pub link: String,
    /// The kinematic frame its body rides on: 0 the base, `i` the one joint `i` turns; the
    /// gripper's links ride on 6 (`tool0`).
    pub frame: usize,
    /// Set for a moving gripper link's collider: how its link moves with the driver.
    pub motion: Option<LinkMotion>,
    /// A pad's collider (it may touch the cube it grasps).
    pub pad: bool,
}

/// A pad link (a finger of the project's RG2, a fingertip of a vendor-style one) and its
/// colliders (for the project's RG2: pad and finger bar).
#[derive(Clone, Debug)]
pub(super) struct Finger {
    pub link: String,
    pub colliders: Vec<ColliderHandle>,
}

/// The robot's colliders sorted by what they are.
pub(super) struct SortedColliders {
    /// The colliders of every link but the pads.
    pub robot: Vec<ColliderHandle>,
    /// The pads' colliders.
    pub pads: Vec<ColliderHandle>,
    /// The pad links with their colliders, in URDF order.
    pub fingers: Vec<Finger>,
}

/// The robot as inserted into the world.
pub(super) struct LoadedRobot {
    /// The description rapier got: fixed links merged into their parents, massless links
    /// with colliders given [`DEFAULT_LINK_MASS_KG`].
    description: Robot,
    /// Every link's pose in the root frame (the unmerged tree), all joints at zero.
    pub root_from_links: BTreeMap<String, Isometry3<f64>>,
    /// The scene's mounting pose of `base_link`.
    world_from_base_link: Isometry3<f64>,
    /// The multibody's links, in the loader's order.
    pub links: Vec<RobotLink>,
    joints: Vec<InsertedJoint>,
    link_body: BTreeMap<String, RigidBodyHandle>,
}

/// The loader's options: fixed root, robot colliders that never meet each other, the links'
/// gravity compensated (or not).
fn loader_options(gravity_compensation: bool) -> UrdfLoaderOptions {
    UrdfLoaderOptions {
        make_roots_fixed: true,
        // Robot colliders do not touch each other until `enable_self_contacts` gives each
        // link its own group: collision groups keep the pairs that may not touch out of the
        // broad phase altogether instead of letting the narrow phase create and filter them
        // every step.
        collider_blueprint: ColliderBuilder::default()
            .density(0.0)
            .friction(ROBOT_FRICTION as f32)
            .collision_groups(InteractionGroups::new(
                ROBOT_GROUP,
                Group::ALL.difference(ROBOT_GROUP),
                InteractionTestMode::And,
            ))
            .user_data(Materials::tag(Material::Robot))
            .active_hooks(ActiveHooks::FILTER_CONTACT_PAIRS),
        // Gravity compensation of the robot's own links (what a UR controller does) is
        // modelled exactly: no gravity on robot links. Held cubes keep their weight. With
        // gravity on the links and 4 solver iterations, a held cube climbed 2.2 mm/s
        // between the pads (solver drift growing with g); compensated, 0.05 mm/s.
        rigid_body_blueprint: RigidBodyBuilder::dynamic()
            .can_sleep(false)
            .gravity_scale(if gravity_compensation { 0.0 } else { 1.0 }),
        ..UrdfLoaderOptions::default()
    }
}

/// Links bolted on by fixed joints (the gripper body, the base) joined to their parent body
/// (fewer multibody links, same tree, same names), and every link with colliders but no mass
/// given a small one.
fn merged_with_masses(arm: &Description) -> Robot {
    let mut description = arm.merged_fixed_links();
    for link in &mut description.links {
        if link.inertial.mass.value == 0.0 && !link.collision.is_empty() {
            link.inertial.mass.value = DEFAULT_LINK_MASS_KG;
            link.inertial.inertia.ixx = DEFAULT_LINK_INERTIA_KG_M2;
            link.inertial.inertia.iyy = DEFAULT_LINK_INERTIA_KG_M2;
            link.inertial.inertia.izz = DEFAULT_LINK_INERTIA_KG_M2;
        }
    }
    description
}

impl LoadedRobot {
    /// Inserts the arm with its gripper as one multibody with a fixed root at the scene's
    /// base pose, every body at its link's pose with all joints at zero.
    pub fn insert(world: &mut PhysicsWorld, scene: &Scene, urdfs: &RobotUrdfs) -> Self {
        let world_from_base_link = Isometry3::from_parts(
            Translation3::from(Vector3::from(scene.robot.base_position_m)),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), scene.robot.base_yaw_rad),
        );
        let root_from_links = urdfs.arm.root_from_links_at_zero();
        let root_from_base_link = root_from_links
            .get(BASE_LINK)
            .copied()
            .unwrap_or_else(Isometry3::identity);
        let world_from_root = world_from_base_link * root_from_base_link.inverse();
        let description = merged_with_masses(&urdfs.arm);
        let options = loader_options(scene.robot.gravity_compensation);
        let mut urdf_robot = UrdfRobot::from_robot(&description, options, Path::new("/"));
        let link_names: Vec<String> = urdf_robot
            .links
            .iter()
            .map(|l| description.links[l.urdf_link_index].name.clone())
            .collect();
        // Place every body at its link's pose with all joints at zero. (When the loader
        // squeezes an empty root link away, the new root loses the dropped joint's origin;
        // placing each body from the URDF tree here does not depend on that.)
        for (link, name) in urdf_robot.links.iter_mut().zip(&link_names) {
            let world_from_link = world_from_root * root_from_links[name];
            link.body
                .set_position(pose_from_iso(&world_from_link), false);
        }
        let urdf_joints: Vec<Vec<usize>> = urdf_robot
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
            // Self-contacts stay enabled: the collision groups choose the pairs
            // (`enable_self_contacts`), and the joints keep rapier's default of no contacts
            // between the two links they join.
            UrdfMultibodyOptions::empty(),
        );
        let joints = urdf_joints
            .into_iter()
            .zip(&handles.joints)
            .map(|(urdf_joints, j)| InsertedJoint {
                handle: j.joint,
                urdf_joints,
            })
            .collect();
        let links: Vec<RobotLink> = link_names
            .into_iter()
            .zip(handles.links)
            .map(|(name, handle)| RobotLink { name, handle })
            .collect();
        let link_body = links
            .iter()
            .map(|l| (l.name.clone(), l.handle.body))
            .collect();
        Self {
            description,
            root_from_links,
            world_from_base_link,
            links,
            joints,
            link_body,
        }
    }

    /// Gives every link's body its display name (`link shoulder_link`).
    pub fn name_bodies(&self, body_names: &mut HashMap<RigidBodyHandle, String>) {
        for link in &self.links {
            body_names.insert(link.handle.body, format!("link {}", link.name));
        }
    }

    /// The multibody joint that stands for the URDF joint `name`.
    pub fn joint(&self, name: &str) -> Result<JointRef, SimError> {
        let missing = || dyn_err(name, "joint was not turned into a multibody joint");
        let index = self
            .description
            .joints
            .iter()
            .position(|j| j.name == name)
            .ok_or_else(missing)?;
        let handle = self
            .joints
            .iter()
            .find(|j| j.urdf_joints.contains(&index))
            .and_then(|j| j.handle)
            .ok_or_else(missing)?;
        let prismatic = self.description.joints[index].joint_type == JointType::Prismatic;
        Ok(JointRef::new(handle, prismatic))
    }

    /// The arm's joints, in chain order.
    pub fn arm_joints(&self, arm_chain: &[Joint]) -> Result<[JointRef; ARM_DOF], SimError> {
        let refs = arm_chain
            .iter()
            .map(|j| self.joint(&j.name))
            .collect::<Result<Vec<_>, _>>()?;
        refs.try_into()
            .map_err(|_| dyn_err("arm", "wrong number of joints"))
    }

    /// Where a frame squeezed away by the loader (`tool0`, the TCP) rides: the nearest
    /// ancestor link that became a body, and the fixed offset from it.
    pub fn frame(&self, name: &str) -> Result<BodyFrame, SimError> {
        let mut cur = name.to_string();
        loop {
            if let Some(body) = self.link_body.get(&cur) {
                let body_from_frame =
                    self.root_from_links[&cur].inverse() * self.root_from_links[name];
                return Ok(BodyFrame {
                    body: *body,
                    body_from_frame,
                });
            }
            let parent = self
                .description
                .joints
                .iter()
                .find(|j| j.child.link == cur)
                .map(|j| j.parent.link.clone())
                .ok_or_else(|| dyn_err(name, "frame has no body above it"))?;
            cur = parent;
        }
    }

    /// The flange and TCP frames on their bodies, the DH base and the designed tool.
    pub fn frames(&self, gripper: &scene::Gripper) -> Result<Frames, SimError> {
        let tool0 = self.frame(TOOL0_LINK)?;
        let mut tcp = self.frame(&gripper.tcp_link)?;
        // DH base = base_link rotated by pi about z (ROS-Industrial convention).
        let world_from_base = self.world_from_base_link * kinematics::base_link_from_base();
        let mut tool0_from_tcp =
            self.root_from_links[TOOL0_LINK].inverse() * self.root_from_links[&gripper.tcp_link];
        // The TCP's offset from its link (the vendor RG2 has no TCP link).
        let offset = Vector3::from(gripper.tcp_offset_m);
        if offset != Vector3::zeros() {
            let link_from_tcp = Isometry3::from_parts(offset.into(), UnitQuaternion::identity());
            tcp.body_from_frame *= link_from_tcp;
            tool0_from_tcp *= link_from_tcp;
        }
        Ok(Frames {
            tool0,
            tcp,
            world_from_base,
            tool0_from_tcp,
        })
    }

    /// The links a gripper joint moves, in the loader's order.
    fn moving<'a>(&'a self, moving_links: &'a [String]) -> impl Iterator<Item = &'a RobotLink> {
        self.links
            .iter()
            .filter(move |l| moving_links.contains(&l.name))
    }

    /// Makes the meshes on moving gripper links (fingertips, knuckles) collide as their
    /// convex hulls.
    ///
    /// rapier3d-urdf loads every collision mesh as a triangle mesh (`TriMeshFlags::all`).
    /// Measured with the vendor-style RG2 (its STL fingers' contact faces are flat, so the
    /// hull keeps them exactly): as triangle meshes the default mission passed but ran 4.3x
    /// slower (12.5 s against 2.9 s wall), the pads used 77-98 % of their friction against
    /// 38-49 % as hulls, and a 1 kg cube at pad friction 0.3 was carried at 0.9x Coulomb's
    /// bound (per-triangle contacts squeeze more than the motor does); as hulls it slips
    /// there and is carried at 1.1x, as with the project's RG2. The gripper body and arm
    /// meshes stay triangle meshes: they are not meant to touch what is grasped.
    pub fn hull_gripper_meshes(
        &self,
        world: &mut PhysicsWorld,
        moving_links: &[String],
        warnings: &mut Vec<String>,
    ) {
        for link in self.moving(moving_links) {
            for c in &link.handle.colliders {
                if let Some(collider) = world.colliders.get_mut(c.handle)
                    && let Some(mesh) = collider.shape().as_trimesh()
                {
                    let n = mesh.vertices().len();
                    match SharedShape::convex_hull(mesh.vertices()) {
                        Some(hull) => collider.set_shape(hull),
                        None => warnings.push(format!(
                            "gripper link '{}': no convex hull of its {n}-vertex mesh; it stays a triangle mesh",
                            link.name
                        )),
                    }
                }
            }
        }
    }

    /// The moving gripper links that have colliders (the candidates for pads).
    pub fn moving_with_colliders(&self, moving_links: &[String]) -> Vec<String> {
        self.moving(moving_links)
            .filter(|l| !l.handle.colliders.is_empty())
            .map(|l| l.name.clone())
            .collect()
    }

    /// Sorts the robot's colliders into pads and the rest, marking the pads' material.
    pub fn sort_colliders(
        &self,
        world: &mut PhysicsWorld,
        pad_links: &[String],
    ) -> SortedColliders {
        let mut sorted = SortedColliders {
            robot: Vec::new(),
            pads: Vec::new(),
            fingers: Vec::new(),
        };
        for link in &self.links {
            let pad = pad_links.contains(&link.name);
            if pad {
                sorted.fingers.push(Finger {
                    link: link.name.clone(),
                    colliders: link.handle.colliders.iter().map(|c| c.handle).collect(),
                });
            }
            for c in &link.handle.colliders {
                if pad {
                    if let Some(collider) = world.colliders.get_mut(c.handle) {
                        collider.user_data = Materials::tag(Material::Pad);
                    }
                    sorted.pads.push(c.handle);
                } else {
                    sorted.robot.push(c.handle);
                }
            }
        }
        sorted
    }

    /// The planner's copy of the robot: which kinematic frame each collider rides on (the
    /// fixed base's on frame 0), and how the gripper's links move with the driver.
    pub fn planner_parts(
        &self,
        urdfs: &RobotUrdfs,
        link_motions: &BTreeMap<String, LinkMotion>,
        pad_links: &[String],
    ) -> Vec<RobotCollider> {
        let arm_joint_names: Vec<&str> = urdfs.arm_chain.iter().map(|j| j.name.as_str()).collect();
        let mut parts = Vec::new();
        for link in &self.links {
            let frame = urdfs
                .arm
                .movable_joints_to(&link.name)
                .iter()
                .filter(|j| arm_joint_names.contains(&j.name.as_str()))
                .count();
            for c in &link.handle.colliders {
                parts.push(RobotCollider {
                    collider: c.handle,
                    body: link.handle.body,
                    link: link.name.clone(),
                    frame,
                    motion: link_motions.get(&link.name).cloned(),
                    pad: pad_links.contains(&link.name),
                });
            }
        }
        parts
    }
}

/// The hand's links: the body the gripper is bolted to and every link a gripper joint
/// moves. Contacts among them are the gripper's own mechanism (the stroke's limits, fingers
/// closed on nothing), not collisions.
fn hand_links(robot: &LoadedRobot, urdfs: &RobotUrdfs) -> Vec<String> {
    let mut hand: Vec<String> = urdfs.moving_links.clone();
    if let Ok(tool0) = robot.frame(TOOL0_LINK)
        && let Some(link) = robot.links.iter().find(|l| l.handle.body == tool0.body)
    {
        hand.push(link.name.clone());
    }
    hand
}

impl LoadedRobot {
    /// The pairs of links (bodies, after fixed links were merged) joined by a movable joint:
    /// (parent, child).
    pub fn adjacent_links(&self) -> Vec<(String, String)> {
        let body_link = |name: &str| -> Option<String> {
            let body = self.frame(name).ok()?.body;
            self.links
                .iter()
                .find(|l| l.handle.body == body)
                .map(|l| l.name.clone())
        };
        self.description
            .joints
            .iter()
            .filter(|j| j.joint_type != JointType::Fixed)
            .filter_map(|j| Some((body_link(&j.parent.link)?, body_link(&j.child.link)?)))
            .filter(|(a, b)| a != b)
            .collect()
    }

    /// Lets the robot's links collide with each other as real links do: every pair of links
    /// with colliders except those joined by a joint ([`LoadedRobot::adjacent_links`]) and
    /// those both of the hand (the gripper's mechanism). Each link becomes a member of a
    /// collision group of its own and meets the groups of the links it may touch, so the
    /// other pairs never reach the narrow phase. A robot of more than 31 links with colliders
    /// keeps no self-contacts (a warning says so).
    pub fn enable_self_contacts(
        &self,
        world: &mut PhysicsWorld,
        urdfs: &RobotUrdfs,
        warnings: &mut Vec<String>,
    ) -> Vec<(String, String)> {
        let links: Vec<&RobotLink> = self
            .links
            .iter()
            .filter(|l| !l.handle.colliders.is_empty())
            .collect();
        if links.len() > 31 {
            warnings.push(format!(
                "the robot has {} links with colliders, more than 31 collision groups: its links do not collide with each other",
                links.len()
            ));
            return Vec::new();
        }
        let adjacent = self.adjacent_links();
        let hand = hand_links(self, urdfs);
        let joined = |a: &str, b: &str| {
            adjacent
                .iter()
                .any(|(x, y)| (x == a && y == b) || (x == b && y == a))
        };
        let in_hand = |n: &str| hand.iter().any(|h| h == n);
        let bit = |k: usize| Group::from_bits_truncate(1u32 << k);
        let robot_bits = (0..links.len()).fold(Group::empty(), |g, k| g | bit(k));
        let mut pairs = Vec::new();
        for (i, link) in links.iter().enumerate() {
            let mut filter = Group::ALL.difference(robot_bits) | WORLD_ONLY_GROUP;
            for (j, other) in links.iter().enumerate() {
                let (a, b) = (link.name.as_str(), other.name.as_str());
                if i != j && !joined(a, b) && !(in_hand(a) && in_hand(b)) {
                    filter |= bit(j);
                    if i < j {
                        pairs.push((a.to_string(), b.to_string()));
                    }
                }
            }
            for c in &link.handle.colliders {
                if let Some(collider) = world.colliders.get_mut(c.handle) {
                    collider.set_collision_groups(InteractionGroups::new(
                        bit(i),
                        filter,
                        InteractionTestMode::And,
                    ));
                }
            }
        }
        pairs
    }
}
