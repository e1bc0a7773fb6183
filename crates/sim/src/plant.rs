//! The cell as a [`control::Plant`]: what the mission runner may see and do.

use control::{ArmCommand, GripperCommand, Plant, PlantError};
use kinematics::Joints;
use nalgebra::Isometry3;

use crate::{Cell, SimError};

impl Plant for Cell {
    fn time_s(&self) -> f64 {
        Cell::time_s(self)
    }

    fn dt_s(&self) -> f64 {
        Cell::dt_s(self)
    }

    fn arm_q(&self) -> Joints {
        Cell::arm_q(self)
    }

    fn arm_qd(&self) -> Joints {
        Cell::arm_qd(self)
    }

    fn command_arm(&mut self, command: &ArmCommand) {
        self.set_arm_targets(&command.q_target, &command.qd_target);
    }

    fn command_gripper(&mut self, command: &GripperCommand) {
        Cell::command_gripper(self, command);
    }

    fn gripper_width_m(&self) -> f64 {
        Cell::gripper_width_m(self)
    }

    fn cube_pose(&self, name: &str) -> Option<Isometry3<f64>> {
        Cell::cube_pose(self, name)
    }

    fn cube_speed(&self, name: &str) -> Option<(f64, f64)> {
        Cell::cube_speed(self, name)
    }

    fn pad_contacts(&self) -> Vec<control::PadContact> {
        Cell::pad_contacts(self)
    }

    fn contacts(&self) -> Vec<control::Contact> {
        Cell::contacts(self)
    }

    fn robot_contact_forces(&self) -> Option<Vec<control::ContactForce>> {
        Some(Cell::robot_contact_forces(self))
    }

    fn robot_shapes(
        &self,
        model: &kinematics::UrModel,
        gripper_width_m: f64,
    ) -> Option<geometry::RobotShapes> {
        Some(Cell::robot_shapes(self, model, gripper_width_m))
    }

    fn run_conveyor(&mut self, name: &str, running: bool) -> bool {
        self.set_conveyor(name, running)
    }
    fn world_from_base(&self) -> Isometry3<f64> {
        Cell::world_from_base(self)
    }

    fn step(&mut self) -> Result<(), PlantError> {
        Cell::step(self).map_err(|e| match e {
            SimError::NonFinite { step, body } => PlantError::NonFinite { step, body },
            SimError::NonFiniteCommand { step, command, .. } => PlantError::NonFinite {
                step,
                body: command,
            },
            SimError::Unstable {
                step,
                body,
                speed_m_s,
            } => PlantError::Unstable {
                step,
                body,
                speed_m_s,
            },
            other => PlantError::Other(other.to_string()),
        })
    }
}
