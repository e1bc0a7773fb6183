//! The runner on the kinematic fake plant, in milliseconds: the phase order of every task,
//! and every failure kind the watch and the judge raise, each produced by a fault the fake
//! plant injects (the physics tests in the root package produce them in rapier).

use std::path::Path;

use control::BodyRef;
use control::fake::{FakePlant, Fault};
use kinematics::UrModel;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use runner::{FailureKind, MissionReport, RunOptions, TaskStatus, Verdict, run_mission};
use scene::{Scene, ValidScene};

/// The RG2's TCP in `tool0`, as the project's URDF gives it.
const TCP_Z_M: f64 = 0.18659;

fn scene(sets: &[&str]) -> ValidScene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/default.toml");
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Scene::load(&path, &sets).expect("the default scene loads")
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

fn run(scene: &ValidScene, plant: &mut FakePlant) -> MissionReport {
    run_mission(
        plant,
        scene,
        &scene.missions[0],
        &model(),
        &RunOptions::default(),
    )
    .expect("the mission runs")
}

fn kinds(report: &MissionReport) -> Vec<FailureKind> {
    report.failures.iter().map(|f| f.kind).collect()
}

/// Runs the segregation mission with `fault` injected when task `task` enters `phase`.
fn with_fault(sets: &[&str], task: usize, phase: &str, fault: Fault) -> MissionReport {
    let scene = scene(sets);
    let mut plant = plant(&scene);
    plant.schedule_on_phase(task, phase, fault);
    run(&scene, &mut plant)
}

const PHASES: [&str; 8] = [
    "approach", "descend", "close", "lift", "carry", "place", "release", "retreat",
];

#[test]
fn every_task_runs_its_phases_in_order_and_places_its_cube() {
    let scene = scene(&[]);
    let mut plant = plant(&scene);
    let report = run(&scene, &mut plant);
    assert_eq!(report.verdict, Verdict::Pass, "{:?}", report.failures);
    let mut expected: Vec<(usize, String)> = Vec::new();
    for task in 1..=3 {
        for phase in PHASES {
            expected.push((task, phase.to_string()));
        }
    }
    expected.push((0, "settle".to_string()));
    assert_eq!(plant.phases(), expected.as_slice());
    for c in &report.cubes {
        assert!(c.error_xy_m < 1e-3, "{c:?}");
        assert!(c.error_z_m.abs() < 1e-3, "{c:?}");
    }
    for t in &report.tasks {
        assert_eq!(t.status, TaskStatus::Done);
        let plan = t.plan.as_ref().expect("a plan");
        let phases: Vec<&str> = plan.segments.iter().map(|s| s.phase.as_str()).collect();
        assert_eq!(phases, PHASES);
        let grasp = t.grasp.as_ref().expect("a grasp");
        assert!(grasp.force_margin > 10.0, "{grasp:?}");
        assert!(grasp.in_hand_slip_m < 1e-9, "{grasp:?}");
    }
}

#[test]
fn a_link_touching_a_table_is_a_collision_that_stops_the_arm() {
    let report = with_fault(
        &[],
        1,
        "carry",
        Fault::Touch {
            link: "forearm_link".into(),
            finger: false,
            other: BodyRef::Table("front".into()),
        },
    );
    let kinds = kinds(&report);
    assert_eq!(kinds.first(), Some(&FailureKind::Collision), "{kinds:?}");
    let f = &report.failures[0];
    assert!(
        f.detail.contains("forearm_link") && f.detail.contains("table front"),
        "{f:?}"
    );
    // The tasks after it never began.
    assert!(kinds.contains(&FailureKind::NotAttempted), "{kinds:?}");
    assert_eq!(report.tasks[1].status, TaskStatus::NotAttempted);
}

#[test]
fn a_finger_touching_another_cube_is_a_collision() {
    let report = with_fault(
        &[],
        1,
        "descend",
        Fault::Touch {
            link: "rg2_left_finger".into(),
            finger: true,
            other: BodyRef::Cube("blue".into()),
        },
    );
    assert_eq!(kinds(&report).first(), Some(&FailureKind::Collision));
}

#[test]
fn a_push_on_the_arm_is_a_protective_stop() {
    let report = with_fault(
        &[],
        1,
        "lift",
        Fault::Push {
            frame: 3,
            point_m: [0.0, 0.3, 1.2],
            force_n: [0.0, 0.0, 200.0],
        },
    );
    let kinds = kinds(&report);
    assert_eq!(
        kinds.first(),
        Some(&FailureKind::ProtectiveStop),
        "{kinds:?}"
    );
    assert!(
        report.failures[0].detail.contains("N·m"),
        "{:?}",
        report.failures[0]
    );
}

#[test]
fn a_joint_that_does_not_follow_is_blocked() {
    let report = with_fault(&[], 1, "carry", Fault::Block { joint: 0 });
    let kinds = kinds(&report);
    assert_eq!(kinds.first(), Some(&FailureKind::Blocked), "{kinds:?}");
    assert!(report.failures[0].detail.contains("shoulder_pan_joint"));
}

#[test]
fn a_cube_that_moves_in_the_hand_is_a_slip_and_one_that_falls_out_a_drop() {
    let report = with_fault(
        &[],
        1,
        "carry",
        Fault::Slip {
            by_m: [0.0, 0.0, 0.008],
        },
    );
    assert_eq!(
        kinds(&report).first(),
        Some(&FailureKind::Slip),
        "{:?}",
        report.failures
    );
    let grasp = report.tasks[0].grasp.as_ref().expect("grasp figures");
    assert!(grasp.in_hand_slip_m > 0.007, "{grasp:?}");
    let report = with_fault(&[], 1, "carry", Fault::Drop);
    assert_eq!(
        kinds(&report).first(),
        Some(&FailureKind::Drop),
        "{:?}",
        report.failures
    );
}

#[test]
fn a_bystander_knocked_during_a_task_is_disturbed() {
    let report = with_fault(
        &[],
        1,
        "carry",
        Fault::Nudge {
            cube: "blue".into(),
            by_m: [0.02, 0.0, 0.0],
        },
    );
    let kinds = kinds(&report);
    assert!(kinds.contains(&FailureKind::Disturbed), "{kinds:?}");
    // It stops the mission after the task that knocked it.
    assert_eq!(report.tasks[0].status, TaskStatus::Done);
    assert_eq!(report.tasks[1].status, TaskStatus::NotAttempted);
}

#[test]
fn closing_on_nothing_is_a_missed_grasp() {
    // The cube is knocked away as the hand comes down.
    let report = with_fault(
        &[],
        1,
        "close",
        Fault::Nudge {
            cube: "red".into(),
            by_m: [0.0, 0.1, 0.0],
        },
    );
    assert!(
        kinds(&report).contains(&FailureKind::MissedGrasp),
        "{:?}",
        report.failures
    );
}

#[test]
fn a_placed_cube_that_ends_tipped_off_low_moving_or_off_target_is_judged_so() {
    for (fault, kind) in [
        (
            Fault::Tip {
                cube: "blue".into(),
                angle_rad: 0.3,
            },
            FailureKind::Topple,
        ),
        (
            Fault::Nudge {
                cube: "blue".into(),
                by_m: [0.0, 0.0, -0.05],
            },
            FailureKind::FellOff,
        ),
        (
            Fault::Spin {
                cube: "blue".into(),
                speed_m_s: 0.05,
            },
            FailureKind::NotSettled,
        ),
        (
            Fault::Nudge {
                cube: "blue".into(),
                by_m: [0.01, 0.0, 0.0],
            },
            FailureKind::Misplaced,
        ),
    ] {
        let report = with_fault(&[], 3, "retreat", fault);
        let mut expected = vec![kind];
        if kind == FailureKind::FellOff {
            // It fell while the watch followed it after the release.
            expected.insert(0, FailureKind::Drop);
        }
        assert_eq!(kinds(&report), expected, "{:?}", report.failures);
        let blue = report
            .cubes
            .iter()
            .find(|c| c.name == "blue")
            .expect("blue");
        assert!(!blue.ok && blue.attempted);
    }
}

#[test]
fn a_task_over_its_budget_is_a_timeout() {
    let report = with_fault(&["limits.task_timeout_s=3"], 1, "approach", Fault::Drop);
    assert_eq!(
        kinds(&report).first(),
        Some(&FailureKind::Timeout),
        "{:?}",
        report.failures
    );
}

#[test]
fn a_target_out_of_reach_is_refused_before_anything_moves() {
    let scene = scene(&[
        "tables.far.center_m=[3.0, 0.0]",
        "missions[0].tasks[0].table=\"far\"",
    ]);
    let mut plant = plant(&scene);
    let report = run(&scene, &mut plant);
    assert_eq!(
        kinds(&report).first(),
        Some(&FailureKind::IkUnreachable),
        "{:?}",
        report.failures
    );
    assert_eq!(report.failures[0].time_s, 0.0);
    assert!(
        plant.phases().iter().all(|(_, p)| p == "settle"),
        "{:?}",
        plant.phases()
    );
    // Nobody attempted: every task's cube is not_attempted or failed, none placed.
    assert!(report.tasks.iter().all(|t| t.status != TaskStatus::Done));
}
