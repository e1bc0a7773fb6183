//! The whole control chain on the perfect fake plant: perceive a cube, joint move to the
//! pre-grasp pose, open, straight descent, close until the grasp is detected, straight lift.
//! This is what a mission runner does, without physics.

use control::fake::FakePlant;
use control::{
    CartesianMove, GraspState, GripperCommand, GripperMonitor, JointServo, Perception, Plant,
    PlantError, Trajectory, plan_joint_move_to_pose,
};
use kinematics::{Joints, UrModel};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

/// The brief's line tolerance.
const LINE_TOLERANCE_M: f64 = 1e-4;
const DT_S: f64 = 1.0 / 240.0;
const CUBE_SIZE_M: f64 = 0.05;
const Q_HOME: Joints = [
    0.0,
    -std::f64::consts::FRAC_PI_2,
    std::f64::consts::FRAC_PI_2,
    -std::f64::consts::FRAC_PI_2,
    -std::f64::consts::FRAC_PI_2,
    0.0,
];

/// Any failure of the test (a plan refused, a plant error, a timeout), with its message.
type Failure = Box<dyn std::error::Error>;

/// Runs `trajectory` to its end through the servo; calls `each_step` after every step.
fn execute(
    plant: &mut FakePlant,
    servo: &mut JointServo,
    trajectory: &dyn Trajectory,
    mut each_step: impl FnMut(&FakePlant, f64),
) -> Result<(), PlantError> {
    let t0 = plant.time_s();
    loop {
        let t_next = plant.time_s() - t0 + plant.dt_s();
        let desired = trajectory.sample(t_next);
        let command = servo.step(&desired.q, &desired.qd, &plant.arm_q(), plant.dt_s());
        plant.command_arm(&command);
        plant.step()?;
        each_step(plant, t_next);
        if t_next >= trajectory.duration_s() {
            return Ok(());
        }
    }
}

/// Waits for the gripper monitor to leave `Moving`, holding the arm.
fn wait_for_gripper(
    plant: &mut FakePlant,
    servo: &mut JointServo,
    command: &GripperCommand,
    timeout_s: f64,
) -> Result<GraspState, Failure> {
    let mut monitor = GripperMonitor::default();
    let hold = plant.arm_q();
    plant.command_gripper(command);
    let t_end = plant.time_s() + timeout_s;
    while plant.time_s() < t_end {
        let arm = servo.hold(&hold, &plant.arm_q(), plant.dt_s());
        plant.command_arm(&arm);
        plant.step()?;
        let state = monitor.update_from_width(command, plant.gripper_width_m(), plant.dt_s());
        if state != GraspState::Moving {
            return Ok(state);
        }
    }
    Err("timed out waiting for the gripper".into())
}

fn tcp_down_at(position: Vector3<f64>, yaw_rad: f64) -> Isometry3<f64> {
    // Tool z pointing down (-z of base), x along the cube's yaw.
    let down = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
    Isometry3::from_parts(
        Translation3::from(position),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw_rad) * down,
    )
}

#[test]
fn pick_a_cube_on_the_fake_plant() -> Result<(), Failure> {
    let model = UrModel::ur5().with_tool(Isometry3::translation(0.0, 0.0, 0.2));
    // Base on a 0.75 m pedestal; cube on the table top at the same height, in front of the arm
    // (the DH base's -x is where the arm points at q = 0).
    let world_from_base = Isometry3::translation(0.2, 0.1, 0.75);
    let world_from_cube = Isometry3::from_parts(
        Translation3::new(-0.3, -0.05, 0.75 + CUBE_SIZE_M / 2.0),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.4),
    );
    let mut plant = FakePlant::new(Q_HOME, DT_S)
        .with_world_from_base(world_from_base)
        .with_cube("red", world_from_cube)
        .with_gripper_width(0.02);
    let mut servo = JointServo::default();
    let mut perception = Perception::default();

    // Perceive, convert world -> base.
    let seen = perception
        .observe(&plant, "red", CUBE_SIZE_M)
        .ok_or("no cube named red")?;
    let base_from_cube = plant.world_from_base().inverse() * seen.world_from_cube;
    let yaw = base_from_cube.rotation.euler_angles().2;
    let grasp = tcp_down_at(base_from_cube.translation.vector, yaw);
    let pregrasp = tcp_down_at(
        base_from_cube.translation.vector + Vector3::new(0.0, 0.0, 0.1),
        yaw,
    );

    // Joint move to the pre-grasp pose.
    let to_pregrasp = plan_joint_move_to_pose(&model, plant.arm_q(), pregrasp, 0.5, 1.0)?;
    execute(&mut plant, &mut servo, &to_pregrasp, |_, _| {})?;
    let reached = model.base_from_tcp(&plant.arm_q());
    assert!((reached.translation.vector - pregrasp.translation.vector).norm() < 1e-6);

    // Open, then descend on a straight line; the TCP must stay on it at every step.
    let opened = wait_for_gripper(
        &mut plant,
        &mut servo,
        &GripperCommand::open(0.08, 0.05),
        3.0,
    )?;
    assert_eq!(opened, GraspState::Open);
    let descent = CartesianMove::plan(&model, plant.arm_q(), grasp, 0.05, 0.25)?;
    let mut worst_m: f64 = 0.0;
    execute(&mut plant, &mut servo, &descent, |p, t| {
        let tcp = model.base_from_tcp(&p.arm_q()).translation.vector;
        worst_m = worst_m.max((tcp - descent.base_from_tcp_at(t).translation.vector).norm());
    })?;
    assert!(worst_m < LINE_TOLERANCE_M, "{worst_m}");

    // Close on the cube: the monitor reports a stall at the cube's width.
    plant.set_object_between_fingers(Some(CUBE_SIZE_M));
    let grasped = wait_for_gripper(
        &mut plant,
        &mut servo,
        &GripperCommand::close(20.0, 0.05),
        3.0,
    )?;
    assert_eq!(
        grasped,
        GraspState::Stalled {
            width_m: CUBE_SIZE_M
        }
    );

    // Lift straight up.
    let lift = CartesianMove::plan(&model, plant.arm_q(), pregrasp, 0.05, 0.25)?;
    execute(&mut plant, &mut servo, &lift, |_, _| {})?;
    let lifted = model.base_from_tcp(&plant.arm_q());
    assert!((lifted.translation.vector - pregrasp.translation.vector).norm() < 1e-6);
    // The perfect plant tracks exactly, so the integral never had anything to do.
    assert!(servo.integral_rad().iter().all(|e| e.abs() < 1e-12));
    // Perception never moved the cube.
    assert_eq!(plant.cube_pose("red"), Some(world_from_cube));
    println!(
        "pre-grasp joint move {:.2} s, descent {:.2} s, lift {:.2} s, worst descent deviation {:.2e} m, total {:.2} s",
        to_pregrasp.duration_s(),
        descent.duration_s(),
        lift.duration_s(),
        worst_m,
        plant.time_s()
    );
    Ok(())
}
