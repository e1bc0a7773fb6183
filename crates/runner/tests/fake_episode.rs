//! The step-wise episode on the kinematic fake plant, in milliseconds: its expert does the
//! segregation mission to a pass, the phases it reads from the fingers reach the plant, and
//! the runner's watch stops it on a fault as it stops the runner.

use std::path::Path;

use control::BodyRef;
use control::fake::{FakePlant, Fault};
use kinematics::UrModel;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use runner::{Episode, EpisodeStatus, FailureKind, MissionReport, RunOptions, TaskStatus, Verdict};
use scene::{Scene, ValidScene};

/// The RG2's TCP in `tool0`, as the project's URDF gives it.
const TCP_Z_M: f64 = 0.18659;
/// 20 Hz control.
const PERIOD_S: f64 = 0.05;

fn scene() -> ValidScene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/default.toml");
    Scene::load(&path, &[]).expect("the default scene loads")
}

fn model() -> UrModel {
    UrModel::ur5().with_tool(Isometry3::translation(0.0, 0.0, TCP_Z_M))
}

/// The fake plant of a scene: its tables, cubes and robot base.
fn plant(scene: &Scene) -> FakePlant {
    let r = &scene.robot;
    let world_from_base_link = Isometry3::from_parts(
        Translation3::from(Vector3::from(r.base_position_m)),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), r.base_yaw_rad),
    );
    let mut plant = FakePlant::new(r.home_q_rad, scene.physics.dt_s)
        .with_model(model())
        .with_world_from_base(world_from_base_link * kinematics::base_link_from_base())
        .with_gripper_width(scene.gripper.open_width_m);
    for (name, t) in &scene.tables {
        plant = plant.with_table(name, t.center_m, t.size_m, t.top_z_m);
    }
    for (name, c) in &scene.cubes {
        let pose = Isometry3::from_parts(
            Translation3::from(Vector3::from(c.position_m)),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), c.yaw_rad),
        );
        plant = plant.with_cube_sized(name, pose, c.size_m, c.mass_kg);
    }
    plant
}

/// Runs the segregation mission under the expert, with `fault` (if any) injected when task 1
/// enters `phase`: the status, the report and the phases the plant was told.
fn expert(fault: Option<(&str, Fault)>) -> (EpisodeStatus, MissionReport, Vec<(usize, String)>) {
    let scene = scene();
    let mut plant = plant(&scene);
    if let Some((phase, fault)) = fault {
        plant.schedule_on_phase(1, phase, fault);
    }
    let mission = scene.missions[0].clone();
    let mut episode = Episode::new(plant, &scene, &mission, model(), &RunOptions::default())
        .expect("the episode starts");
    let mut status = EpisodeStatus::Running;
    while status == EpisodeStatus::Running {
        let action = episode
            .expert_action(PERIOD_S)
            .expect("advice until the end");
        status = episode.step(&action, PERIOD_S).expect("the step runs");
    }
    let report = episode.report().expect("judged").clone();
    (status, report, episode.plant().phases().to_vec())
}

#[test]
fn the_expert_does_the_mission_and_the_plant_hears_every_grip_phase() {
    let (status, report, phases) = expert(None);
    assert_eq!(status, EpisodeStatus::Finished);
    assert_eq!(report.verdict, Verdict::Pass, "{:?}", report.failures);
    assert!(report.tasks.iter().all(|t| t.status == TaskStatus::Done));
    for c in &report.cubes {
        assert!(c.error_xy_m < 2e-3 && c.error_z_m.abs() < 2e-3, "{c:?}");
    }
    for task in 1..=3 {
        let seen: Vec<&str> = phases
            .iter()
            .filter(|(t, _)| *t == task)
            .map(|(_, p)| p.as_str())
            .collect();
        assert_eq!(
            seen,
            ["approach", "close", "lift", "place", "release"],
            "task {task}"
        );
    }
}

#[test]
fn a_link_touching_a_table_ends_the_episode_as_a_collision() {
    let fault = Fault::Touch {
        link: "forearm_link".into(),
        finger: false,
        other: BodyRef::Table("front".into()),
    };
    let (status, report, _) = expert(Some(("lift", fault)));
    assert_eq!(status, EpisodeStatus::Finished);
    assert_eq!(report.verdict, Verdict::Fail);
    assert_eq!(
        report.failures[0].kind,
        FailureKind::Collision,
        "{:?}",
        report.failures
    );
    assert_eq!(report.tasks[0].status, TaskStatus::Failed);
    assert_eq!(report.tasks[1].status, TaskStatus::NotAttempted);
}

#[test]
fn a_cube_that_moves_in_the_hand_is_a_slip() {
    let fault = Fault::Slip {
        by_m: [0.0, 0.0, 0.008],
    };
    let (_, report, _) = expert(Some(("place", fault)));
    assert_eq!(
        report.failures[0].kind,
        FailureKind::Slip,
        "{:?}",
        report.failures
    );
}
