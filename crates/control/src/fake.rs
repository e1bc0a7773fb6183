//! A perfect kinematic plant for tests of controller and mission logic without physics.
//!
//! Always compiled (it has no dependencies beyond this crate's): the mission crate's tests use
//! it too. Its arm follows every command exactly at the next step (`q = q_target`,
//! `qd = qd_target`); the gripper width moves toward the commanded width at the commanded
//! speed and stops at an optional object between the pads; cubes never move (a grasped cube
//! is not carried). It knows nothing of forces, contacts or gravity.

use kinematics::Joints;
use nalgebra::Isometry3;

use crate::gripper::{DEFAULT_GRIPPER_OPEN_FORCE_N, GripperCommand};
use crate::plant::{Plant, PlantError};
use crate::servo::ArmCommand;

/// A perfect kinematic plant (see the module documentation).
#[derive(Debug, Clone, PartialEq)]
pub struct FakePlant {
    step: u64,
    dt_s: f64,
    q: Joints,
    qd: Joints,
    arm_command: Option<ArmCommand>,
    gripper_width_m: f64,
    gripper_command: GripperCommand,
    object_width_m: Option<f64>,
    cubes: Vec<(String, Isometry3<f64>)>,
    world_from_base: Isometry3<f64>,
}

impl FakePlant {
    /// An arm at rest at `q`, stepping by `dt_s`, gripper open at 0.08 m, no cubes, base at
    /// the world origin.
    pub fn new(q: Joints, dt_s: f64) -> Self {
        let width = 0.08;
        Self {
            step: 0,
            dt_s,
            q,
            qd: [0.0; 6],
            arm_command: None,
            gripper_width_m: width,
            gripper_command: GripperCommand {
                width_m: width,
                force_n: DEFAULT_GRIPPER_OPEN_FORCE_N,
                speed_m_s: 0.05,
            },
            object_width_m: None,
            cubes: Vec::new(),
            world_from_base: Isometry3::identity(),
        }
    }

    /// Adds (or replaces) a static cube.
    pub fn with_cube(mut self, name: &str, world_from_cube: Isometry3<f64>) -> Self {
        self.cubes.retain(|(n, _)| n != name);
        self.cubes.push((name.to_owned(), world_from_cube));
        self
    }

    /// Places the robot base in the world.
    pub fn with_world_from_base(mut self, world_from_base: Isometry3<f64>) -> Self {
        self.world_from_base = world_from_base;
        self
    }

    /// Sets the gripper's current (and commanded) width.
    pub fn with_gripper_width(mut self, width_m: f64) -> Self {
        self.gripper_width_m = width_m;
        self.gripper_command.width_m = width_m;
        self
    }

    /// Puts an object of `width_m` between the pads (or removes it): closing stops there.
    pub fn set_object_between_fingers(&mut self, width_m: Option<f64>) {
        self.object_width_m = width_m;
    }

    /// The last arm command received, if any.
    pub fn last_arm_command(&self) -> Option<&ArmCommand> {
        self.arm_command.as_ref()
    }

    /// The gripper command in force.
    pub fn gripper_command(&self) -> &GripperCommand {
        &self.gripper_command
    }

    /// Number of steps taken.
    pub fn steps(&self) -> u64 {
        self.step
    }
}

impl Plant for FakePlant {
    fn time_s(&self) -> f64 {
        self.step as f64 * self.dt_s
    }

    fn dt_s(&self) -> f64 {
        self.dt_s
    }

    fn arm_q(&self) -> Joints {
        self.q
    }

    fn arm_qd(&self) -> Joints {
        self.qd
    }

    fn command_arm(&mut self, command: &ArmCommand) {
        self.arm_command = Some(*command);
    }

    fn command_gripper(&mut self, command: &GripperCommand) {
        self.gripper_command = *command;
    }

    fn gripper_width_m(&self) -> f64 {
        self.gripper_width_m
    }

    fn cube_pose(&self, name: &str) -> Option<Isometry3<f64>> {
        self.cubes.iter().find(|(n, _)| n == name).map(|(_, p)| *p)
    }

    fn world_from_base(&self) -> Isometry3<f64> {
        self.world_from_base
    }

    fn step(&mut self) -> Result<(), PlantError> {
        if let Some(command) = self.arm_command {
            if !(crate::all_finite(&command.q_target) && crate::all_finite(&command.qd_target)) {
                return Err(PlantError::NonFinite {
                    step: self.step,
                    body: "arm command".to_owned(),
                });
            }
            self.q = command.q_target;
            self.qd = command.qd_target;
        } else {
            self.qd = [0.0; 6];
        }
        let c = &self.gripper_command;
        if !(c.width_m.is_finite() && c.speed_m_s.is_finite()) {
            return Err(PlantError::NonFinite {
                step: self.step,
                body: "gripper command".to_owned(),
            });
        }
        // Closing stops at an object that is between the pads.
        let floor = self
            .object_width_m
            .filter(|w| *w <= self.gripper_width_m + 1e-12)
            .unwrap_or(0.0);
        let target = c.width_m.max(floor);
        let max_step = c.speed_m_s.abs() * self.dt_s;
        self.gripper_width_m += (target - self.gripper_width_m).clamp(-max_step, max_step);
        self.step += 1;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Translation3;

    #[test]
    fn arm_follows_commands_exactly_and_time_advances() -> Result<(), PlantError> {
        let mut plant = FakePlant::new([0.0; 6], 0.004);
        plant.step()?;
        assert_eq!(plant.arm_q(), [0.0; 6]);
        let command = ArmCommand {
            q_target: [0.1, 0.2, 0.3, 0.4, 0.5, 0.6],
            qd_target: [1.0; 6],
        };
        plant.command_arm(&command);
        assert_eq!(plant.arm_q(), [0.0; 6], "takes effect at the next step");
        plant.step()?;
        assert_eq!(plant.arm_q(), command.q_target);
        assert_eq!(plant.arm_qd(), command.qd_target);
        assert!((plant.time_s() - 0.008).abs() < 1e-15);
        assert_eq!(plant.steps(), 2);
        Ok(())
    }

    #[test]
    fn gripper_moves_at_speed_and_stops_on_an_object() -> Result<(), PlantError> {
        let mut plant = FakePlant::new([0.0; 6], 0.01).with_gripper_width(0.08);
        plant.set_object_between_fingers(Some(0.05));
        plant.command_gripper(&GripperCommand::close(20.0, 0.05));
        plant.step()?;
        assert!((plant.gripper_width_m() - 0.0795).abs() < 1e-12);
        for _ in 0..200 {
            plant.step()?;
        }
        assert!((plant.gripper_width_m() - 0.05).abs() < 1e-12);
        plant.set_object_between_fingers(None);
        for _ in 0..200 {
            plant.step()?;
        }
        assert_eq!(plant.gripper_width_m(), 0.0);
        Ok(())
    }

    #[test]
    fn cubes_are_static_and_named() {
        let pose = Isometry3::from_parts(Translation3::new(0.4, 0.1, 0.8), Default::default());
        let plant = FakePlant::new([0.0; 6], 0.01)
            .with_cube("red", pose)
            .with_cube("red", pose)
            .with_world_from_base(Isometry3::translation(0.0, 0.0, 0.75));
        assert_eq!(plant.cube_pose("red"), Some(pose));
        assert_eq!(plant.cube_pose("green"), None);
        assert_eq!(plant.world_from_base().translation.z, 0.75);
    }

    #[test]
    fn non_finite_commands_are_plant_errors() {
        let mut plant = FakePlant::new([0.0; 6], 0.01);
        plant.command_arm(&ArmCommand::hold([f64::NAN; 6]));
        assert!(matches!(
            plant.step(),
            Err(PlantError::NonFinite { step: 0, .. })
        ));
    }
}
