//! Read-only observations of bodies and frames: the flange and TCP poses, the cubes' poses and
//! speeds, the robot's collision shapes on its DH frames for planning, the solver's body order.

use nalgebra::{Isometry3, Vector3};

use super::Cell;
use crate::convert::{iso_from_pose, na_from_vector};

impl Cell {
    /// The DH `base` frame of the arm in the world (`base_link` rotated by pi about z).
    pub fn world_from_base(&self) -> Isometry3<f64> {
        self.frames.world_from_base
    }

    /// The flange frame `tool0` as simulated (read from the rapier bodies).
    pub fn world_from_tool0(&self) -> Isometry3<f64> {
        let tool0 = &self.frames.tool0;
        self.body_pose(tool0.body) * tool0.body_from_frame
    }

    /// The gripper TCP as simulated.
    pub fn world_from_tcp(&self) -> Isometry3<f64> {
        let tcp = &self.frames.tcp;
        self.body_pose(tcp.body) * tcp.body_from_frame
    }

    /// `tool0` -> TCP as designed in the URDFs (exact, `f64`): the kinematic model's tool.
    pub fn tool0_from_tcp(&self) -> Isometry3<f64> {
        self.frames.tool0_from_tcp
    }

    /// A body's pose in the world (identity for a body that is gone).
    pub(super) fn body_pose(&self, handle: rapier3d::prelude::RigidBodyHandle) -> Isometry3<f64> {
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
    /// A feeder's piece not sent yet has none.
    pub fn cube_pose(&self, name: &str) -> Option<Isometry3<f64>> {
        let index = self.cubes.iter().position(|c| c.name == name)?;
        self.cube_present(index)
            .then(|| self.body_pose(self.cubes[index].body))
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

    /// The robot's collision shapes as a planner needs them: each on the frame of `model` it
    /// rides on (measured now, from the simulated bodies and `model`'s forward kinematics at
    /// the current joint positions, so `model` must be the DH model of the simulated arm),
    /// with the fingers placed at `gripper_width_m`, the fixed base's on frame 0. Meshes are
    /// given as their convex hulls. With them, the links a joint joins (for the planner's
    /// allowed-collision matrix).
    pub fn robot_shapes(
        &self,
        model: &kinematics::UrModel,
        gripper_width_m: f64,
    ) -> geometry::RobotShapes {
        let frames = model.base_from_dh_frames(&self.arm_q());
        let world_from_tool0 = self.world_from_tool0();
        let q_driver = self.gripper.driver_for_width(gripper_width_m);
        let mut parts = Vec::new();
        for part in &self.robot_parts {
            let Some(collider) = self.world.colliders.get(part.collider) else {
                continue;
            };
            let world_from_body = match &part.motion {
                Some(motion) => motion.world_from_link(&world_from_tool0, q_driver),
                None => self.body_pose(part.body),
            };
            let world_from_frame = self.frames.world_from_base * frames[part.frame];
            let body_from_collider = collider
                .position_wrt_parent()
                .map(iso_from_pose)
                .unwrap_or_else(Isometry3::identity);
            let frame_from_collider =
                world_from_frame.inverse() * world_from_body * body_from_collider;
            for (collider_from_shape, shape) in
                crate::describe::describe_collider(collider.shape(), true)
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
            adjacent: self.adjacent_links.clone(),
        }
    }

    /// The pairs of robot links that collide with each other in the physics: every pair of
    /// links with colliders but those a joint joins and those both of the hand (the body the
    /// gripper is bolted to and the links its joints move: their contacts are the gripper's
    /// own mechanism). A touch between them is a contact like any other
    /// ([`Cell::contacts`]).
    pub fn self_contact_pairs(&self) -> &[(String, String)] {
        &self.self_contacts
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

    /// What the loader tolerated or ignored (for the report).
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// The world's gravity, m/s^2.
    pub fn gravity_m_s2(&self) -> Vector3<f64> {
        na_from_vector(self.world.gravity)
    }
}
