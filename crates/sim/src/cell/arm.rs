//! The arm at run time: its six position motors (limited by the URDF `effort`), its joint
//! states, and its limit constraints, armed only near a limit.

use rapier3d::prelude::*;
use rapier3d_urdf::urdf_rs::Joint;

use super::joint::{JointRef, MotorTarget};
use super::{ARM_DOF, Cell, RefusedCommand};

/// How close to a URDF limit an arm joint's limit constraint is armed, rad. Farther away the
/// constraint cannot act (rapier bounds its impulse to zero until the joint is past the limit)
/// but still costs a mass-matrix solve per substep; a joint at its URDF velocity (pi rad/s)
/// moves 0.013 rad per 1/240 s step, so the constraint is always armed before it can engage.
const LIMIT_ARMING_MARGIN_RAD: f32 = 0.1;

/// The arm's joints and motor settings.
pub(super) struct Arm {
    /// The joints in chain order (`shoulder_pan_joint` first).
    pub joints: [JointRef; ARM_DOF],
    /// Their URDF names.
    pub names: [String; ARM_DOF],
    /// Their URDF `effort`, N m: each motor's torque limit.
    pub effort_nm: [f64; ARM_DOF],
    /// Their limits (rad) as rapier holds them, armed only near them ([`Arm::arm_limits_near`]).
    pub limits: [Option<[f32; 2]>; ARM_DOF],
    /// `robot.joint_stiffness_nm_rad`.
    pub stiffness_nm_rad: f64,
    /// `robot.joint_damping_nms_rad`.
    pub damping_nms_rad: f64,
}

impl Arm {
    /// The arm on `joints` (`chain`: their URDF joints), with the scene's motor gains; its
    /// limits are read once the start pose is set.
    pub fn new(joints: [JointRef; ARM_DOF], chain: &[Joint], robot: &scene::Robot) -> Self {
        let joint = |i: usize| chain.get(i);
        Self {
            joints,
            names: std::array::from_fn(|i| joint(i).map(|j| j.name.clone()).unwrap_or_default()),
            effort_nm: std::array::from_fn(|i| joint(i).map_or(0.0, |j| j.limit.effort)),
            limits: [None; ARM_DOF],
            stiffness_nm_rad: robot.joint_stiffness_nm_rad,
            damping_nms_rad: robot.joint_damping_nms_rad,
        }
    }

    /// Reads every joint's limits from rapier (before [`Arm::arm_limits_near`] disarms them).
    pub fn read_limits(&mut self, joints: &MultibodyJointSet) {
        self.limits = self.joints.map(|j| j.limits(joints));
    }

    /// Arms each joint's limit constraint only within `LIMIT_ARMING_MARGIN_RAD` of a limit;
    /// true when one is armed.
    pub fn arm_limits_near(&self, joints: &mut MultibodyJointSet) -> bool {
        let mut any = false;
        for (joint, limits) in self.joints.iter().zip(self.limits) {
            let Some([lo, hi]) = limits else { continue };
            if let Some((mb, link_id)) = joints.get_mut(joint.handle)
                && let Some(link) = mb.link_mut(link_id)
            {
                let q = link.joint.coords()[joint.coord()];
                let near = q < lo + LIMIT_ARMING_MARGIN_RAD || q > hi - LIMIT_ARMING_MARGIN_RAD;
                let data = &mut link.joint.data;
                any |= near;
                if near {
                    data.limit_axes.insert(joint.axis.into());
                } else {
                    data.limit_axes.remove(joint.axis.into());
                }
            }
        }
        any
    }
}

impl Cell {
    /// Arm joint positions, rad, in chain order (`shoulder_pan_joint` first).
    pub fn arm_q(&self) -> [f64; ARM_DOF] {
        self.arm
            .joints
            .map(|j| j.position(&self.world.multibody_joints))
    }

    /// Arm joint velocities, rad/s.
    pub fn arm_qd(&self) -> [f64; ARM_DOF] {
        self.arm
            .joints
            .map(|j| j.rate(&self.world.multibody_joints))
    }

    /// The arm joints' URDF names, in chain order.
    pub fn arm_joint_names(&self) -> &[String; ARM_DOF] {
        &self.arm.names
    }

    /// The arm's motor position targets, rad, in chain order: what the controller commanded
    /// (NaN for a joint without a motor).
    pub fn arm_targets(&self) -> [f64; ARM_DOF] {
        self.arm
            .joints
            .map(|j| j.motor_target(&self.world.multibody_joints))
    }

    /// Sets the arm's position-mode motor targets: torque = k (q_target - q) + c (qd_target -
    /// qd), limited to each joint's URDF effort.
    ///
    /// A NaN or infinite value is refused: the targets stay as they were and the next
    /// [`Cell::step`] returns [`crate::SimError::NonFiniteCommand`] (rapier's motor
    /// constraints would panic on it).
    pub fn set_arm_targets(&mut self, q_target: &[f64; ARM_DOF], qd_target: &[f64; ARM_DOF]) {
        let bad = (q_target.iter().position(|x| !x.is_finite()))
            .map(|i| format!("q_target[{i}]"))
            .or_else(|| {
                (qd_target.iter().position(|x| !x.is_finite())).map(|i| format!("qd_target[{i}]"))
            });
        if let Some(field) = bad {
            self.refused.get_or_insert(RefusedCommand {
                command: "arm command",
                field,
            });
            return;
        }
        let arm = &self.arm;
        for i in 0..ARM_DOF {
            let target = MotorTarget {
                position: q_target[i],
                velocity: qd_target[i],
                stiffness: arm.stiffness_nm_rad,
                damping: arm.damping_nms_rad,
                max_force: arm.effort_nm[i],
            };
            arm.joints[i].set_motor(&mut self.world.multibody_joints, target);
        }
    }
}
