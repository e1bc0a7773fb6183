//! The gripper at run time: its one motor on the driven joint (the rate-limited finger
//! servo, its force limit through the linkage), the `<mimic>` followers, the commands, and the
//! width measured on the simulated pads.

use control::GripperCommand;
use nalgebra::{Isometry3, Point3};
use rapier3d::prelude::*;
use rapier3d_urdf::urdf_rs::Joint;

use super::joint::{JointRef, MotorTarget, ONLY_DOF};
use super::robot::{Finger, LoadedRobot};
use super::width::WidthMap;
use super::{Cell, RefusedCommand};
use crate::SimError;
use crate::convert::{iso_from_pose, na_from_vector, vector_from_na};
use crate::linkage::{self, PlacedPad};

/// The smallest `|dw/dq|` the gripper servo divides by or scales with (m per driver unit): a
/// guard against a linkage at a dead point; the vendor RG2's is 0.023 at its widest.
const MIN_WIDTH_SLOPE: f64 = 1e-4;

/// The finger servo's gains: a stiffness and a damping per pad, along the closing axis.
///
/// The driven joint's motor gets them through the linkage (times `dw/dq` squared over 2, `w`
/// the width and `q` the driver; 2 for two mirrored prismatic fingers), so that a pad
/// displaced by `e` from its target feels `finger_stiffness_n_m * e` whatever the linkage.
/// No scene key sets them: they are the cell's design, not a scenario's.
#[derive(Clone, Debug, PartialEq)]
struct ServoGains {
    /// Finger position-servo stiffness, N/m (default 1e4: 1 mm of error gives 10 N, so any
    /// commanded force up to 40 N saturates within 4 mm of squeeze).
    finger_stiffness_n_m: f64,
    /// Finger servo damping, N s/m (default 100, about critical for a 45 g finger).
    finger_damping_ns_m: f64,
}

impl Default for ServoGains {
    fn default() -> Self {
        Self {
            finger_stiffness_n_m: 1e4,
            finger_damping_ns_m: 100.0,
        }
    }
}

/// A coupled finger: `q = multiplier * q_driver + offset` (`<mimic>`).
#[derive(Clone, Copy, Debug)]
pub(super) struct Follower {
    pub joint: JointRef,
    pub multiplier: f64,
    pub offset: f64,
}

/// The pad separation and its rate, measured on the simulated bodies.
#[derive(Clone, Copy, Debug)]
struct PadSeparation {
    width_m: f64,
    rate_m_s: f64,
}

/// The gripper's joints, pads, width map and servo state.
pub(super) struct Gripper {
    /// The driven joint: the one motor.
    pub driver: JointRef,
    /// The `<mimic>` joints, coupled to the driver.
    pub followers: Vec<Follower>,
    /// The driven joint's limits (m for a prismatic joint, rad for a revolute one).
    pub driver_range: [f64; 2],
    /// How the width follows from the driver.
    pub width: WidthMap,
    /// The last command.
    pub command: GripperCommand,
    /// The rate-limited driver target (m or rad), what the finger servo tracks.
    pub driver_target: f64,
    gains: ServoGains,
    /// `gripper.drive_inertia_kg`: the drive's inertia at each pad, kg.
    drive_inertia_kg: f64,
    /// `1 + sum k^2` over the followers' `<mimic>` multipliers `k`, set once by
    /// [`Self::set_drive_inertia`] ([`Self::spread_drive_inertia`] divides by it every step).
    mimic_ratio_sq: f64,
    /// Every pad collider.
    pub pad_colliders: Vec<ColliderHandle>,
    /// The pad links with their colliders, in URDF order (left, right for the RG2).
    pub fingers: Vec<Finger>,
}

/// The followers of `driver` among `gripper_joints` (each one's `<mimic>` names it; the
/// URDFs were checked).
pub(super) fn followers(
    robot: &LoadedRobot,
    gripper_joints: &[Joint],
) -> Result<Vec<Follower>, SimError> {
    let mut out = Vec::new();
    for joint in gripper_joints {
        let Some(mimic) = &joint.mimic else { continue };
        out.push(Follower {
            joint: robot.joint(&joint.name)?,
            multiplier: mimic.multiplier.unwrap_or(1.0),
            offset: mimic.offset.unwrap_or(0.0),
        });
    }
    Ok(out)
}

impl Gripper {
    /// A gripper at rest: width target 0, the scene's force and speed, the default gains.
    pub fn new(
        driver: JointRef,
        followers: Vec<Follower>,
        driver_range: [f64; 2],
        width: WidthMap,
        scene: &scene::Gripper,
    ) -> Self {
        Self {
            driver,
            followers,
            driver_range,
            width,
            command: GripperCommand {
                width_m: 0.0,
                force_n: scene.force_n,
                speed_m_s: scene.speed_m_s,
            },
            driver_target: 0.0,
            gains: ServoGains::default(),
            drive_inertia_kg: scene.drive_inertia_kg,
            mimic_ratio_sq: 1.0,
            pad_colliders: Vec::new(),
            fingers: Vec::new(),
        }
    }

    /// The width gained per unit of driver travel: 1 + the followers' `<mimic>` multipliers
    /// (2 for two mirrored prismatic fingers).
    pub fn width_gain(&self) -> f64 {
        1.0 + self.followers.iter().map(|f| f.multiplier).sum::<f64>()
    }

    /// The driver value for `width_m`, within the driver's limits.
    pub fn driver_for_width(&self, width_m: f64) -> f64 {
        self.driver_for_width_unclamped(width_m)
            .clamp(self.driver_range[0], self.driver_range[1])
    }

    /// The driver value for `width_m`, possibly outside the driver's limits.
    pub fn driver_for_width_unclamped(&self, width_m: f64) -> f64 {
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

    /// The driver and its followers.
    fn joints(&self) -> impl Iterator<Item = JointRef> + '_ {
        std::iter::once(self.driver).chain(self.followers.iter().map(|f| f.joint))
    }

    /// Adds the `<mimic>` couplings as multibody DOF couplings.
    pub fn couple_fingers(&self, joints: &mut MultibodyJointSet) {
        let driver = self.driver;
        let Some((_, driver_link)) = joints.get(driver.handle) else {
            return;
        };
        for f in &self.followers {
            let Some((mb, follower_link)) = joints.get_mut(f.joint.handle) else {
                continue;
            };
            mb.add_dof_coupling(MultibodyDofCoupling {
                link1: driver_link,
                dof1: ONLY_DOF,
                axis1: driver.coord(),
                link2: follower_link,
                dof2: ONLY_DOF,
                axis2: f.joint.coord(),
                coeff: f.multiplier as f32,
                offset: f.offset as f32,
            });
        }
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
    pub fn undamp_joints(&self, joints: &mut MultibodyJointSet) {
        for joint in self.joints() {
            if !joint.is_angular() {
                continue; // a linear DOF: rapier gives it no damping
            }
            if let Some((mb, link_id)) = joints.get_mut(joint.handle)
                && let Some(dof) = mb.link(link_id).map(|l| l.assembly_id())
                && let Some(d) = mb.damping_mut().get_mut(dof)
            {
                *d = 0.0;
            }
        }
    }

    /// Gives every gripper joint the drive's inertia as rapier's per-DOF armature, spread
    /// evenly over the driver and its followers so that the width's motion feels `m` at each
    /// pad ([`Self::spread_drive_inertia`]). Two prismatic fingers ([`WidthMap::JointSum`])
    /// get `m` on each finger joint, once; a linkage ([`WidthMap::Pads`]) gets it each step
    /// through the linkage's slope at the driver's value ([`Self::servo_through_table`]).
    ///
    /// Why: a cube between two 45 g fingers is a light-heavy-light chain that rapier's solver,
    /// at the few sweeps per substep it has while a pad touches a cube, does not converge. With the drive's
    /// inertia left out, a 1.7 kg cube in the UR10e's hand (32 N, three times Coulomb's bound)
    /// rang between the pads at half the step rate as the lift started, the pad forces swinging
    /// 10-50 N in opposition, until the protective stop tripped (wide seed 7); the UR5's 1.1x
    /// grips slipped the same way (7.7-16.9 N around 12.3 N). 0.05 kg per pad already holds
    /// it; the default 0.1 kg is the project's choice with a margin, not a datasheet figure
    /// (OnRobot publishes none; a geared drive reflects its rotor's inertia times the square
    /// of its reduction, which dwarfs light finger links). docs/scene.md has the measurements.
    pub fn set_drive_inertia(&mut self, joints: &mut MultibodyJointSet) {
        self.mimic_ratio_sq = 1.0
            + self
                .followers
                .iter()
                .map(|f| f.multiplier.powi(2))
                .sum::<f64>();
        if matches!(self.width, WidthMap::JointSum) {
            self.spread_drive_inertia(joints, self.width_gain());
        }
    }

    /// Puts the same armature `A` on the driver and every follower such that the pads, moving
    /// the width at `slope` = `dw/dq` of the driver, carry the drive's `m` each: each pad moves
    /// `slope / 2` per unit of the driver, and a follower `k` (its `<mimic>` multiplier) times
    /// the driver, so `A (1 + sum k^2) = m slope^2 / 2`. For two mirrored prismatic fingers
    /// (`slope` 2, `k` 1) `A` is `m`. Spread over every joint, not put on the driver alone:
    /// each follower is a DOF of its own, held to the driver only by its coupling row, and a
    /// light one is the same light link beside a heavy cube (the vendor RG2 on wide seeds 91,
    /// 131 and 132: with the driver alone 131's stack was knocked, spread all three pass).
    fn spread_drive_inertia(&self, joints: &mut MultibodyJointSet, slope: f64) {
        let armature = self.drive_inertia_kg * slope * slope / 2.0 / self.mimic_ratio_sq;
        for joint in self.joints() {
            set_armature(joints, joint, armature);
        }
    }

    /// Leaves the followers to their coupling: no limit rows of their own (the driver's limits
    /// and the coupling bound them), so every gripper row lives on the driver's link.
    pub fn free_followers(&self, joints: &mut MultibodyJointSet) {
        for follower in &self.followers {
            if let Some((mb, link_id)) = joints.get_mut(follower.joint.handle)
                && let Some(link) = mb.link_mut(link_id)
            {
                let data = &mut link.joint.data;
                data.limit_axes.remove(follower.joint.axis.into());
                data.motor_axes.remove(follower.joint.axis.into());
            }
        }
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
    /// whatever the order: `tests/suite/grasp_order.rs` pins that.
    ///
    /// For a width measured between pads through a linkage ([`WidthMap::Pads`]) see
    /// [`Self::servo_through_table`].
    pub fn apply_servo(&mut self, joints: &mut MultibodyJointSet, dt: f64) {
        if matches!(self.width, WidthMap::Pads { .. }) {
            self.servo_through_table(joints, dt);
            return;
        }
        let cmd = self.command;
        let goal = self.driver_for_width(cmd.width_m);
        let gain = self.width_gain();
        let max_step = cmd.speed_m_s.max(0.0) / gain * dt;
        let delta = (goal - self.driver_target).clamp(-max_step, max_step);
        self.driver_target += delta;
        let rate = if dt > 0.0 { delta / dt } else { 0.0 };
        let target = MotorTarget {
            position: self.driver_target,
            velocity: rate,
            stiffness: self.gains.finger_stiffness_n_m * gain,
            damping: self.gains.finger_damping_ns_m * gain,
            max_force: cmd.force_n.max(0.0) * gain,
        };
        self.driver.set_motor(joints, target);
    }

    /// The finger servo for a width measured between pads ([`WidthMap::Pads`]): as
    /// [`Self::apply_servo`], with the local gain `dw/dq` of the table at the driver's current
    /// value. The target width moves at `speed_m_s` and is mapped to the driver through the
    /// table, the force limit is `force_n * |dw/dq|` (each pad moves `dw/2` for `dq`, so by
    /// virtual work a driver torque `tau` squeezes with `tau / |dw/dq|` per pad), and the gains
    /// are the per-pad ones times `(dw/dq)^2 / 2` (a pad `e` off its target feels the per-pad
    /// stiffness times `e`). For two prismatic fingers `dw/dq` = 2, and these are the
    /// joint-sum servo's expressions.
    fn servo_through_table(&mut self, joints: &mut MultibodyJointSet, dt: f64) {
        let WidthMap::Pads { table, .. } = &self.width else {
            return;
        };
        let cmd = self.command;
        let [lo, hi] = table.width_range();
        let goal = cmd.width_m.clamp(lo, hi);
        let from = table.width(self.driver_target);
        let max_step = cmd.speed_m_s.max(0.0) * dt;
        let next = from + (goal - from).clamp(-max_step, max_step);
        let position = table
            .q_for_width(next)
            .clamp(self.driver_range[0], self.driver_range[1]);
        let velocity = if dt > 0.0 {
            (position - self.driver_target) / dt
        } else {
            0.0
        };
        let slope = table
            .slope(self.driver.position(joints))
            .abs()
            .max(MIN_WIDTH_SLOPE);
        self.driver_target = position;
        let gain2 = slope * slope / 2.0;
        self.spread_drive_inertia(joints, slope);
        let target = MotorTarget {
            position,
            velocity,
            stiffness: self.gains.finger_stiffness_n_m * gain2,
            damping: self.gains.finger_damping_ns_m * gain2,
            max_force: cmd.force_n.max(0.0) * slope,
        };
        self.driver.set_motor(joints, target);
    }

    /// The pad separation and its rate measured on the simulated bodies, for a width measured
    /// between pads ([`WidthMap::Pads`]); `None` for the sum of the finger joints. The rate is
    /// the two facing points' relative velocity along the closing axis.
    fn measured_pads(
        &self,
        world: &PhysicsWorld,
        world_from_tool0: &Isometry3<f64>,
    ) -> Option<PadSeparation> {
        let WidthMap::Pads {
            table,
            axis_tool0,
            pads,
        } = &self.width
        else {
            return None;
        };
        let fingers = pads.map(|k| self.fingers.get(k));
        let placed = |k: usize| -> PlacedPad<'_> { placed_pad(world, fingers[k]) };
        let axis = world_from_tool0.rotation * axis_tool0;
        let fallback = || {
            let q = self.driver.position(&world.multibody_joints);
            PadSeparation {
                width_m: table.width(q),
                rate_m_s: table.slope(q) * self.driver.rate(&world.multibody_joints),
            }
        };
        let Some((width_m, on_a, on_b)) = linkage::pad_separation(&placed(0), &placed(1), &axis)
        else {
            return Some(fallback());
        };
        let velocity = |k: usize, p: &Point3<f64>| {
            let body = fingers[k]?
                .colliders
                .first()
                .and_then(|h| world.colliders.get(*h))
                .and_then(|c| c.parent())
                .and_then(|b| world.bodies.get(b))?;
            Some(na_from_vector(
                body.velocity_at_point(vector_from_na(&p.coords)),
            ))
        };
        let rate_m_s = match (velocity(0, &on_a), velocity(1, &on_b)) {
            (Some(va), Some(vb)) => (vb - va).dot(&axis),
            _ => fallback().rate_m_s,
        };
        Some(PadSeparation { width_m, rate_m_s })
    }
}

/// A finger's colliders as simulated, placed in the world.
fn placed_pad<'a>(world: &'a PhysicsWorld, finger: Option<&Finger>) -> PlacedPad<'a> {
    finger
        .into_iter()
        .flat_map(|f| &f.colliders)
        .filter_map(|h| {
            let c = world.colliders.get(*h)?;
            let body = world.bodies.get(c.parent()?)?;
            let body_from_collider = c.position_wrt_parent().map(iso_from_pose)?;
            Some((
                iso_from_pose(body.position()) * body_from_collider,
                c.shape(),
            ))
        })
        .collect()
}

impl Cell {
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
            self.refused.get_or_insert(RefusedCommand {
                command: "gripper command",
                field: (*field).to_string(),
            });
            return;
        }
        let gripper = &mut self.gripper;
        if command.width_m != gripper.command.width_m {
            // A new goal: the ramp starts where the fingers are, not where the last ramp
            // ended (after a grasp that is 0, far inside the object).
            gripper.driver_target = gripper.driver.position(&self.world.multibody_joints);
        }
        gripper.command = *command;
    }

    /// The last gripper command.
    pub fn gripper_command(&self) -> GripperCommand {
        self.gripper.command
    }

    /// Width between the pads, m: the separation of their inner faces along the closing
    /// axis, measured on the simulated pad bodies (for the project's RG2, whose fingers are
    /// two mirrored prismatic joints meeting at the centre, the sum of the finger joints).
    pub fn gripper_width_m(&self) -> f64 {
        let joints = &self.world.multibody_joints;
        match self.measured_pads() {
            Some(s) => s.width_m,
            None => {
                self.gripper.driver.position(joints)
                    + self
                        .gripper
                        .followers
                        .iter()
                        .map(|f| f.joint.position(joints))
                        .sum::<f64>()
            }
        }
    }

    /// Rate of change of the pad width, m/s.
    pub fn gripper_width_rate_m_s(&self) -> f64 {
        let joints = &self.world.multibody_joints;
        match self.measured_pads() {
            Some(s) => s.rate_m_s,
            None => {
                self.gripper.driver.rate(joints)
                    + self
                        .gripper
                        .followers
                        .iter()
                        .map(|f| f.joint.rate(joints))
                        .sum::<f64>()
            }
        }
    }

    fn measured_pads(&self) -> Option<PadSeparation> {
        self.gripper
            .measured_pads(&self.world, &self.world_from_tool0())
    }
}

/// Sets `joint`'s armature (rapier's reflected rotor inertia on its DOF), kg or kg m².
fn set_armature(joints: &mut MultibodyJointSet, joint: JointRef, armature: f64) {
    if let Some((mb, link_id)) = joints.get_mut(joint.handle)
        && let Some(dof) = mb.link(link_id).map(|l| l.assembly_id())
        && let Some(a) = mb.armature_mut().get_mut(dof)
    {
        *a = armature as f32;
    }
}
