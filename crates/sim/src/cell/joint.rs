//! One movable joint of the robot's multibody: which generalized coordinate it is, reading
//! its position and rate, and writing its motor.

use rapier3d::prelude::*;

/// The one degree of freedom of a prismatic or revolute multibody joint (the link's DOF 0).
pub(super) const ONLY_DOF: usize = 0;

/// One movable joint of the multibody: its handle and the axis it moves along.
#[derive(Clone, Copy, Debug)]
pub(super) struct JointRef {
    pub handle: MultibodyJointHandle,
    /// `LinX` for a prismatic joint, `AngX` for a revolute one (rapier-urdf's joint frames).
    pub axis: JointAxis,
}

/// A force-based position motor's set point: force (or torque) =
/// `stiffness * (position - q) + damping * (velocity - qd)`, at most `max_force`.
#[derive(Clone, Copy, Debug)]
pub(super) struct MotorTarget {
    /// Target position, m or rad.
    pub position: f64,
    /// Target velocity, m/s or rad/s.
    pub velocity: f64,
    /// N/m or N m/rad.
    pub stiffness: f64,
    /// N s/m or N m s/rad.
    pub damping: f64,
    /// N or N m.
    pub max_force: f64,
}

impl JointRef {
    /// A prismatic joint moves along `LinX`, a revolute one turns about `AngX`.
    pub fn new(handle: MultibodyJointHandle, prismatic: bool) -> Self {
        let axis = if prismatic {
            JointAxis::LinX
        } else {
            JointAxis::AngX
        };
        Self { handle, axis }
    }

    /// Its index into `MultibodyJoint::coords()`, which is indexed by [`JointAxis`]: 0 for
    /// a prismatic joint, 3 for a revolute one.
    pub fn coord(&self) -> usize {
        self.axis as usize
    }

    /// Whether it turns (an angular DOF) rather than slides.
    pub fn is_angular(&self) -> bool {
        self.coord() >= JointAxis::AngX as usize
    }

    /// Its position (m or rad); NaN if it is not in `joints`.
    pub fn position(&self, joints: &MultibodyJointSet) -> f64 {
        joints
            .get(self.handle)
            .and_then(|(mb, link)| mb.link(link))
            .map(|l| f64::from(l.joint.coords()[self.coord()]))
            .unwrap_or(f64::NAN)
    }

    /// Its rate (m/s or rad/s); NaN if it is not in `joints`.
    pub fn rate(&self, joints: &MultibodyJointSet) -> f64 {
        joints
            .get(self.handle)
            .and_then(|(mb, link_id)| mb.link(link_id).map(|l| mb.joint_velocity(l)))
            .and_then(|v| v.get(ONLY_DOF).copied())
            .map(f64::from)
            .unwrap_or(f64::NAN)
    }

    /// Its motor's position target (NaN without a motor).
    pub fn motor_target(&self, joints: &MultibodyJointSet) -> f64 {
        joints
            .get(self.handle)
            .and_then(|(mb, link)| mb.link(link))
            .and_then(|l| l.joint.data.motor(self.axis))
            .map(|m| f64::from(m.target_pos))
            .unwrap_or(f64::NAN)
    }

    /// Writes its force-based position motor.
    pub fn set_motor(&self, joints: &mut MultibodyJointSet, target: MotorTarget) {
        if let Some((mb, link_id)) = joints.get_mut(self.handle)
            && let Some(link) = mb.link_mut(link_id)
        {
            let data = &mut link.joint.data;
            data.set_motor_model(self.axis, MotorModel::ForceBased);
            data.set_motor(
                self.axis,
                target.position as f32,
                target.velocity as f32,
                target.stiffness as f32,
                target.damping as f32,
            );
            data.set_motor_max_force(self.axis, target.max_force as f32);
        }
    }

    /// Its limits as rapier holds them, if it has any.
    pub fn limits(&self, joints: &MultibodyJointSet) -> Option<[f32; 2]> {
        let (mb, link) = joints.get(self.handle)?;
        let l = mb.link(link)?.joint.data.limits(self.axis)?;
        Some([l.min, l.max])
    }
}
