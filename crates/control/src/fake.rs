//! A perfect kinematic plant for tests of controller and mission logic without physics.
//!
//! Always compiled (it has no dependencies beyond this crate's): the runner's tests use it
//! too. Its arm follows every command exactly at the next step (`q = q_target`,
//! `qd = qd_target`); the gripper width moves toward the commanded width at the commanded
//! speed and stops at an object between the pads. Given the arm's model
//! ([`FakePlant::with_model`]) it also carries cubes: closing on a cube between the pads
//! grips it (it then moves with the TCP), opening lets it go, and a released cube drops
//! straight down onto the highest table or cube under it. It knows nothing of forces beyond
//! that: the pads press with the commanded force and the cubes rest with their weight.
//!
//! Faults can be scheduled at a simulated time ([`FakePlant::schedule`], [`Fault`]), so that
//! every failure a mission runner must detect can be produced without a physics engine: a
//! collision, a push on the robot, a blocked joint, a slip or a drop in the hand, a knocked,
//! tipped or still-moving cube.

use kinematics::{Joints, UrModel};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use crate::gripper::{DEFAULT_GRIPPER_OPEN_FORCE_N, GripperCommand};
use crate::plant::{BodyRef, Contact, ContactForce, PadContact, Plant, PlantError};
use crate::servo::ArmCommand;

/// The fake fingers' link names (the RG2's).
pub const FAKE_FINGERS: [&str; 2] = ["rg2_left_finger", "rg2_right_finger"];
/// Half the width of a fake pad across its closing direction, m (the RG2's 20 mm pad).
const PAD_HALF_WIDTH_M: f64 = 0.01;
/// Half the height of a fake pad, m (the RG2's 30 mm pad).
const PAD_HALF_HEIGHT_M: f64 = 0.015;

/// Something that goes wrong at a scheduled time ([`FakePlant::schedule`]).
#[derive(Debug, Clone, PartialEq)]
pub enum Fault {
    /// From now on a robot link touches a body (a collision).
    Touch {
        /// The link.
        link: String,
        /// Whether it is a finger.
        finger: bool,
        /// What it touches.
        other: BodyRef,
    },
    /// From now on a force pushes on the robot at `point_m` on a part of `frame`.
    Push {
        /// The frame the part rides on (1..=6).
        frame: usize,
        /// Where, world, m.
        point_m: [f64; 3],
        /// How hard, world, N.
        force_n: [f64; 3],
    },
    /// From now on the joint stays where it is, whatever it is commanded.
    Block {
        /// Index 0..6.
        joint: usize,
    },
    /// The held cube moves in the hand by this much (TCP frame), m.
    Slip {
        /// The displacement.
        by_m: [f64; 3],
    },
    /// The held cube falls out of the hand (onto what is below it).
    Drop,
    /// A cube is moved by this much (world), m: knocked by something.
    Nudge {
        /// The cube.
        cube: String,
        /// The displacement.
        by_m: [f64; 3],
    },
    /// A cube is tipped by this angle about world x, rad.
    Tip {
        /// The cube.
        cube: String,
        /// The angle.
        angle_rad: f64,
    },
    /// A cube reports this linear speed from now on, m/s (it will not come to rest).
    Spin {
        /// The cube.
        cube: String,
        /// The speed.
        speed_m_s: f64,
    },
}

#[derive(Debug, Clone, PartialEq)]
struct FakeCube {
    name: String,
    pose: Isometry3<f64>,
    size_m: f64,
    mass_kg: f64,
    speed_m_s: f64,
}

#[derive(Debug, Clone, PartialEq)]
struct FakeTable {
    name: String,
    center_m: [f64; 2],
    half_m: [f64; 2],
    top_z_m: f64,
}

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
    cubes: Vec<FakeCube>,
    tables: Vec<FakeTable>,
    world_from_base: Isometry3<f64>,
    model: Option<UrModel>,
    /// The held cube's index and its pose in the TCP frame.
    held: Option<(usize, Isometry3<f64>)>,
    schedule: Vec<(f64, Fault)>,
    /// Faults due when a task (1-based) enters a phase.
    on_phase: Vec<(usize, String, Fault)>,
    /// Every (task, phase) the controller announced, in order.
    phases: Vec<(usize, String)>,
    touches: Vec<Contact>,
    pushes: Vec<ContactForce>,
    blocked: Vec<usize>,
}

impl FakePlant {
    /// An arm at rest at `q`, stepping by `dt_s`, gripper open at 0.08 m, no cubes, base at
    /// the world origin, no model (cubes are then never carried).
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
            tables: Vec::new(),
            world_from_base: Isometry3::identity(),
            model: None,
            held: None,
            schedule: Vec::new(),
            on_phase: Vec::new(),
            phases: Vec::new(),
            touches: Vec::new(),
            pushes: Vec::new(),
            blocked: Vec::new(),
        }
    }

    /// Adds (or replaces) a 5 cm, 0.1 kg cube.
    pub fn with_cube(self, name: &str, world_from_cube: Isometry3<f64>) -> Self {
        self.with_cube_sized(name, world_from_cube, 0.05, 0.1)
    }

    /// Adds (or replaces) a cube of edge `size_m` and mass `mass_kg`.
    pub fn with_cube_sized(
        mut self,
        name: &str,
        world_from_cube: Isometry3<f64>,
        size_m: f64,
        mass_kg: f64,
    ) -> Self {
        self.cubes.retain(|c| c.name != name);
        self.cubes.push(FakeCube {
            name: name.to_owned(),
            pose: world_from_cube,
            size_m,
            mass_kg,
            speed_m_s: 0.0,
        });
        self
    }

    /// Adds a table: a block whose top of `size_m` is centred at `center_m` at `top_z_m`
    /// (released cubes land on it).
    pub fn with_table(
        mut self,
        name: &str,
        center_m: [f64; 2],
        size_m: [f64; 2],
        top_z_m: f64,
    ) -> Self {
        self.tables.push(FakeTable {
            name: name.to_owned(),
            center_m,
            half_m: [size_m[0] / 2.0, size_m[1] / 2.0],
            top_z_m,
        });
        self
    }

    /// Places the robot base in the world.
    pub fn with_world_from_base(mut self, world_from_base: Isometry3<f64>) -> Self {
        self.world_from_base = world_from_base;
        self
    }

    /// The arm's model (with its tool): the plant then knows where the pads are and carries
    /// the cubes it grips.
    pub fn with_model(mut self, model: UrModel) -> Self {
        self.model = Some(model);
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

    /// Makes `fault` happen at the first step ending at or after `at_s` of simulated time.
    pub fn schedule(&mut self, at_s: f64, fault: Fault) {
        self.schedule.push((at_s, fault));
    }

    /// Makes `fault` happen when the controller says task `task` (1-based) enters `phase`
    /// (see [`Plant::phase`]).
    pub fn schedule_on_phase(&mut self, task: usize, phase: &str, fault: Fault) {
        self.on_phase.push((task, phase.to_owned(), fault));
    }

    /// Every (task, phase) the controller announced, in order.
    pub fn phases(&self) -> &[(usize, String)] {
        &self.phases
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

    /// The name of the cube in the hand, if any.
    pub fn held_cube(&self) -> Option<&str> {
        self.held
            .and_then(|(i, _)| self.cubes.get(i))
            .map(|c| c.name.as_str())
    }

    fn world_from_tcp(&self) -> Option<Isometry3<f64>> {
        self.model
            .map(|m| self.world_from_base * m.base_from_tcp(&self.q))
    }

    /// The cube between the open pads, if one is: its centre within the pads' height and
    /// width, and inside the opening.
    fn cube_between_pads(&self) -> Option<usize> {
        let tcp = self.world_from_tcp()?;
        self.cubes.iter().position(|c| {
            let p = tcp.inverse_transform_point(&nalgebra::Point3::from(c.pose.translation.vector));
            let half = c.size_m / 2.0;
            p.x.abs() < half + PAD_HALF_WIDTH_M
                && p.y.abs() + half <= self.gripper_width_m / 2.0 + 1e-9
                && p.z.abs() < half + PAD_HALF_HEIGHT_M
        })
    }

    /// The height a cube's bottom lands at when dropped at `x`, `y`: the highest table top or
    /// other cube top below `from_z`, else the floor (0).
    fn landing_z(&self, skip: usize, x: f64, y: f64, from_z: f64) -> f64 {
        let mut z: f64 = 0.0;
        for t in &self.tables {
            if (x - t.center_m[0]).abs() <= t.half_m[0]
                && (y - t.center_m[1]).abs() <= t.half_m[1]
                && t.top_z_m <= from_z + 1e-9
            {
                z = z.max(t.top_z_m);
            }
        }
        for (i, c) in self.cubes.iter().enumerate() {
            let p = c.pose.translation.vector;
            let top = p.z + c.size_m / 2.0;
            if i != skip
                && (x - p.x).abs() <= c.size_m / 2.0
                && (y - p.y).abs() <= c.size_m / 2.0
                && top <= from_z + 1e-9
            {
                z = z.max(top);
            }
        }
        z
    }

    fn drop_cube(&mut self, i: usize) {
        let Some(c) = self.cubes.get(i) else { return };
        let p = c.pose.translation.vector;
        let bottom = p.z - c.size_m / 2.0;
        let land = self.landing_z(i, p.x, p.y, bottom);
        let size = c.size_m;
        let yaw = {
            let x = c.pose.rotation * Vector3::x();
            x.y.atan2(x.x)
        };
        if let Some(c) = self.cubes.get_mut(i) {
            c.pose = Isometry3::from_parts(
                Translation3::new(p.x, p.y, land + size / 2.0),
                UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw),
            );
        }
    }

    fn apply(&mut self, fault: Fault) {
        match fault {
            Fault::Touch {
                link,
                finger,
                other,
            } => self.touches.push(Contact {
                a: BodyRef::Link { link, finger },
                b: other,
                force_n: 5.0,
                distance_m: 0.0,
            }),
            Fault::Push {
                frame,
                point_m,
                force_n,
            } => self.pushes.push(ContactForce {
                link: "pushed link".to_owned(),
                finger: false,
                frame,
                point_m,
                force_n,
            }),
            Fault::Block { joint } => self.blocked.push(joint),
            Fault::Slip { by_m } => {
                if let Some((_, tcp_from_cube)) = &mut self.held {
                    tcp_from_cube.translation.vector += Vector3::from(by_m);
                }
            }
            Fault::Drop => {
                if let Some((i, _)) = self.held.take() {
                    self.drop_cube(i);
                }
            }
            Fault::Nudge { cube, by_m } => {
                if let Some(c) = self.cubes.iter_mut().find(|c| c.name == cube) {
                    c.pose.translation.vector += Vector3::from(by_m);
                }
            }
            Fault::Tip { cube, angle_rad } => {
                if let Some(c) = self.cubes.iter_mut().find(|c| c.name == cube) {
                    c.pose.rotation =
                        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), angle_rad)
                            * c.pose.rotation;
                }
            }
            Fault::Spin { cube, speed_m_s } => {
                if let Some(c) = self.cubes.iter_mut().find(|c| c.name == cube) {
                    c.speed_m_s = speed_m_s;
                }
            }
        }
    }

    fn grip_and_release(&mut self) {
        let c = self.gripper_command;
        match self.held {
            None if c.width_m < self.gripper_width_m => {
                if let Some(i) = self.cube_between_pads() {
                    let size = self.cubes[i].size_m;
                    if self.gripper_width_m <= size + 1e-9 {
                        if let Some(tcp) = self.world_from_tcp() {
                            self.held = Some((i, tcp.inverse() * self.cubes[i].pose));
                        }
                    }
                }
            }
            Some((i, tcp_from_cube)) => {
                let size = self.cubes.get(i).map_or(0.0, |c| c.size_m);
                if c.width_m > size && self.gripper_width_m > size + 0.0005 {
                    self.held = None;
                    self.drop_cube(i);
                } else if let Some(tcp) = self.world_from_tcp()
                    && let Some(cube) = self.cubes.get_mut(i)
                {
                    cube.pose = tcp * tcp_from_cube;
                }
            }
            None => {}
        }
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
        self.cubes.iter().find(|c| c.name == name).map(|c| c.pose)
    }

    fn cube_speed(&self, name: &str) -> Option<(f64, f64)> {
        self.cubes
            .iter()
            .find(|c| c.name == name)
            .map(|c| (c.speed_m_s, 0.0))
    }

    fn pad_contacts(&self) -> Vec<PadContact> {
        let held = self.held.and_then(|(i, _)| self.cubes.get(i));
        FAKE_FINGERS
            .iter()
            .map(|finger| PadContact {
                finger: (*finger).to_owned(),
                normal_n: held.map_or(0.0, |_| self.gripper_command.force_n),
                friction_n: held.map_or(0.0, |c| c.mass_kg * 9.81 / 2.0),
                cubes: held.map(|c| vec![c.name.clone()]).unwrap_or_default(),
            })
            .collect()
    }

    fn contacts(&self) -> Vec<Contact> {
        let mut out = self.touches.clone();
        if let Some(c) = self.held.and_then(|(i, _)| self.cubes.get(i)) {
            for finger in FAKE_FINGERS {
                out.push(Contact {
                    a: BodyRef::Link {
                        link: finger.to_owned(),
                        finger: true,
                    },
                    b: BodyRef::Cube(c.name.clone()),
                    force_n: self.gripper_command.force_n,
                    distance_m: 0.0,
                });
            }
        }
        // Every cube resting on what is right below it.
        for (i, c) in self.cubes.iter().enumerate() {
            let p = c.pose.translation.vector;
            let bottom = p.z - c.size_m / 2.0;
            for t in &self.tables {
                if (p.x - t.center_m[0]).abs() <= t.half_m[0]
                    && (p.y - t.center_m[1]).abs() <= t.half_m[1]
                    && (bottom - t.top_z_m).abs() < 1e-4
                {
                    out.push(Contact {
                        a: BodyRef::Cube(c.name.clone()),
                        b: BodyRef::Table(t.name.clone()),
                        force_n: c.mass_kg * 9.81,
                        distance_m: 0.0,
                    });
                }
            }
            for (j, d) in self.cubes.iter().enumerate() {
                let q = d.pose.translation.vector;
                if i != j
                    && (p.x - q.x).abs() <= d.size_m / 2.0
                    && (p.y - q.y).abs() <= d.size_m / 2.0
                    && (bottom - (q.z + d.size_m / 2.0)).abs() < 1e-4
                {
                    out.push(Contact {
                        a: BodyRef::Cube(c.name.clone()),
                        b: BodyRef::Cube(d.name.clone()),
                        force_n: c.mass_kg * 9.81,
                        distance_m: 0.0,
                    });
                }
            }
        }
        out
    }

    fn robot_contact_forces(&self) -> Option<Vec<ContactForce>> {
        self.model.map(|_| self.pushes.clone())
    }

    fn world_from_base(&self) -> Isometry3<f64> {
        self.world_from_base
    }

    fn phase(&mut self, task: usize, phase: &str) {
        self.phases.push((task, phase.to_owned()));
        let due: Vec<Fault> = self
            .on_phase
            .iter()
            .filter(|(t, p, _)| *t == task && p == phase)
            .map(|(_, _, f)| f.clone())
            .collect();
        self.on_phase
            .retain(|(t, p, _)| !(*t == task && p == phase));
        for fault in due {
            self.apply(fault);
        }
    }

    fn step(&mut self) -> Result<(), PlantError> {
        if let Some(command) = self.arm_command {
            if !(crate::all_finite(&command.q_target) && crate::all_finite(&command.qd_target)) {
                return Err(PlantError::NonFinite {
                    step: self.step,
                    body: "arm command".to_owned(),
                });
            }
            for i in 0..6 {
                if !self.blocked.contains(&i) {
                    self.q[i] = command.q_target[i];
                    self.qd[i] = command.qd_target[i];
                } else {
                    self.qd[i] = 0.0;
                }
            }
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
        let between = self
            .held
            .map(|(i, _)| i)
            .or_else(|| self.cube_between_pads())
            .and_then(|i| self.cubes.get(i))
            .map(|c| c.size_m);
        let floor = self
            .object_width_m
            .or(between)
            .filter(|w| *w <= self.gripper_width_m + 1e-12)
            .unwrap_or(0.0);
        let target = c.width_m.max(floor);
        let max_step = c.speed_m_s.abs() * self.dt_s;
        self.gripper_width_m += (target - self.gripper_width_m).clamp(-max_step, max_step);
        self.step += 1;
        self.grip_and_release();
        let now = self.time_s();
        let due: Vec<Fault> = self
            .schedule
            .iter()
            .filter(|(at, _)| *at <= now + 1e-12)
            .map(|(_, f)| f.clone())
            .collect();
        self.schedule.retain(|(at, _)| *at > now + 1e-12);
        for fault in due {
            self.apply(fault);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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

    /// A cube at the TCP of `q` with the pads open around it, on a table right below.
    fn plant_holding_position() -> (FakePlant, Isometry3<f64>) {
        let model = UrModel::ur5().with_tool(Isometry3::translation(0.0, 0.0, 0.2));
        let q = [0.0, -1.8, 1.8, -1.57, -1.57, 0.0];
        let tcp = model.base_from_tcp(&q);
        let cube = Isometry3::from_parts(tcp.translation, UnitQuaternion::identity());
        let top = cube.translation.z - 0.025;
        let c = cube.translation.vector;
        let plant = FakePlant::new(q, 0.01)
            .with_model(model)
            .with_cube("red", cube)
            .with_table("t", [c.x, c.y], [0.4, 0.4], top);
        (plant, cube)
    }

    #[test]
    fn closing_on_a_cube_grips_it_and_opening_drops_it_on_the_table() -> Result<(), PlantError> {
        let (mut plant, cube) = plant_holding_position();
        plant.command_gripper(&GripperCommand::close(20.0, 0.05));
        for _ in 0..100 {
            plant.step()?;
        }
        assert!((plant.gripper_width_m() - 0.05).abs() < 1e-9);
        assert_eq!(plant.held_cube(), Some("red"));
        // Lift the wrist: the cube comes along.
        let mut q = plant.arm_q();
        q[1] -= 0.1;
        plant.command_arm(&ArmCommand::hold(q));
        plant.step()?;
        let lifted = plant
            .cube_pose("red")
            .map(|p| p.translation.z)
            .unwrap_or(0.0);
        assert!(lifted > cube.translation.z + 0.01, "{lifted}");
        assert!(
            plant
                .contacts()
                .iter()
                .any(|c| matches!(&c.a, BodyRef::Link { finger: true, .. }))
        );
        // Open: it falls back onto the table.
        plant.command_gripper(&GripperCommand::open(0.08, 0.05));
        for _ in 0..100 {
            plant.step()?;
        }
        assert_eq!(plant.held_cube(), None);
        let landed = plant
            .cube_pose("red")
            .map(|p| p.translation.z)
            .unwrap_or(0.0);
        assert!((landed - cube.translation.z).abs() < 1e-9, "{landed}");
        Ok(())
    }

    #[test]
    fn scheduled_faults_happen_on_time() -> Result<(), PlantError> {
        let (mut plant, _) = plant_holding_position();
        plant.schedule(0.05, Fault::Block { joint: 2 });
        plant.schedule(
            0.05,
            Fault::Nudge {
                cube: "red".into(),
                by_m: [0.1, 0.0, 0.0],
            },
        );
        let x0 = plant
            .cube_pose("red")
            .map(|p| p.translation.x)
            .unwrap_or(0.0);
        for _ in 0..10 {
            plant.step()?;
        }
        let mut q = plant.arm_q();
        q[2] += 0.1;
        q[1] += 0.1;
        plant.command_arm(&ArmCommand::hold(q));
        plant.step()?;
        assert_eq!(plant.arm_q()[1], q[1]);
        assert!((plant.arm_q()[2] - (q[2] - 0.1)).abs() < 1e-12, "blocked");
        let x1 = plant
            .cube_pose("red")
            .map(|p| p.translation.x)
            .unwrap_or(0.0);
        assert!((x1 - x0 - 0.1).abs() < 1e-12);
        Ok(())
    }
}
