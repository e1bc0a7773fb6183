//! Every failure kind the physics can be made to produce, for real: a scene (the default cell
//! with a few overrides) where the thing happens, and the report saying so. The fake-plant
//! tests in `crates/runner/tests/fake_missions.rs` inject every kind without physics.
//!
//! Three kinds have their scenes in `physics_failures.rs`: `collision`, `topple` and
//! `not_settled`. The planner keeps every motion clear of what perception sees (grown by three
//! standard deviations of its noise), and no scene tried here made rapier put the robot on
//! something it had not planned for (zero clearances, arms 30x softer, 1.2 cm and 0.05 rad of
//! noise on 24 seeds): a collision needs a fixture the controller is not told of. Cubes that
//! fall off a same-sized stack land flat, and a cube at rest has exactly zero speed in rapier:
//! a topple needs a big cube tipping over a small one, a cube still moving a slope.

use std::path::Path;

use cellrun::{RunReport, run_scene};
use runner::FailureKind;
use scene::{Scene, ValidScene};

fn scene(file: &str, sets: &[&str]) -> ValidScene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes")
        .join(file);
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Scene::load(&path, &sets).expect("the scene loads")
}

fn run(file: &str, sets: &[&str], seed: u64) -> RunReport {
    run_scene(&scene(file, sets), seed).expect("the scene runs")
}

fn first(report: &RunReport) -> Option<FailureKind> {
    report
        .missions
        .iter()
        .flat_map(|m| m.failures.first())
        .map(|f| f.kind)
        .next()
}

fn details(report: &RunReport) -> Vec<String> {
    report
        .missions
        .iter()
        .flat_map(|m| {
            m.failures
                .iter()
                .map(|f| format!("{}: {}", f.kind, f.detail))
        })
        .collect()
}

/// Only the segregation mission, with its first task replaced by `task`.
const ONE_TASK: &str =
    "missions=[{ name = \"one\", tasks = [{ cube = \"red\", table = \"left\" }] }]";

#[test]
fn a_target_beyond_reach_is_ik_unreachable_before_anything_moves() {
    let r = run(
        "default.toml",
        &[
            ONE_TASK,
            "tables.far.center_m=[2.0, 0.0]",
            "missions[0].tasks[0].table=\"far\"",
        ],
        0,
    );
    assert_eq!(
        first(&r),
        Some(FailureKind::IkUnreachable),
        "{:?}",
        details(&r)
    );
    assert_eq!(r.missions[0].failures[0].time_s, 0.0);
}

#[test]
fn a_cube_boxed_in_by_its_neighbours_has_no_path() {
    // Neighbours 5.5 cm away on all four sides leave 5 mm gaps: no finger fits.
    let r = run(
        "default.toml",
        &[
            ONE_TASK,
            "cubes.red.position_m=[-0.12, 0.58, 0.725]",
            "cubes.n1.position_m=[-0.175, 0.58, 0.725]",
            "cubes.n2.position_m=[-0.065, 0.58, 0.725]",
            "cubes.n3.position_m=[-0.12, 0.525, 0.725]",
            "cubes.n4.position_m=[-0.12, 0.635, 0.725]",
        ],
        0,
    );
    assert_eq!(first(&r), Some(FailureKind::NoPath), "{:?}", details(&r));
    let f = &r.missions[0].failures[0];
    assert!(
        f.detail.contains("cube n"),
        "names the neighbour: {}",
        f.detail
    );
    assert_eq!(f.time_s, 0.0);
}

#[test]
fn a_line_through_the_shoulder_singularity_is_avoided_by_tilting_the_hand() {
    // A cube 12 cm from the base's axis: with the hand straight down the descent would pass
    // the wrist centre over the shoulder axis (`singular_path`, which refused this task
    // before the planner could tilt the hand). A hand tilted about its closing axis keeps the
    // wrist centre off that axis: the planner tilts only when nothing straight down is clear,
    // and the cube is carried.
    let r = run(
        "default.toml",
        &[ONE_TASK, "cubes.red.position_m=[0.12, 0.0, 0.725]"],
        0,
    );
    assert_eq!(first(&r), None, "{:?}", details(&r));
    let tilt = r.missions[0].tasks[0]
        .plan
        .as_ref()
        .map(|p| p.grasp_tilt_rad)
        .expect("a plan");
    assert!(tilt.abs() > 0.1, "the hand was not tilted: {tilt} rad");
}

/// The default cell with the red cube alone and 2 cm of perception noise: the controller
/// aims where it believes the cube is.
fn noisy_single(seed: u64) -> RunReport {
    let mut s = scene(
        "default.toml",
        &[ONE_TASK, "perception.position_noise_m=0.02"],
    )
    .into_scene();
    s.cubes.retain(|name, _| name == "red");
    run_scene(&s.validated().expect("still valid"), seed).expect("the scene runs")
}

#[test]
fn fingers_that_close_beside_a_misperceived_cube_miss_the_grasp() {
    // Seed 1 puts the believed cube 4 cm off along the pads: they close on nothing.
    let r = noisy_single(1);
    assert!(
        r.failure_kinds().contains(&FailureKind::MissedGrasp),
        "{:?}",
        details(&r)
    );
}

#[test]
fn a_pad_landing_on_a_misperceived_cube_is_a_protective_stop() {
    // Seed 3 puts the believed cube 1-2 cm off across the pads: a pad comes down on its top
    // and the arm feels the push.
    let r = noisy_single(3);
    assert_eq!(
        first(&r),
        Some(FailureKind::ProtectiveStop),
        "{:?}",
        details(&r)
    );
    assert!(r.missions[0].failures[0].detail.contains("N·m"));
}

#[test]
fn a_grip_below_coulombs_bound_slips() {
    // 2 x 0.8 x 0.2 N = 0.32 N of friction for a 0.98 N cube: it slides down the pads as the
    // lift starts, and the arm stops.
    let r = run("default.toml", &[ONE_TASK, "gripper.force_n=0.2"], 0);
    assert_eq!(first(&r), Some(FailureKind::Slip), "{:?}", details(&r));
}

#[test]
fn a_cube_released_off_its_stack_drops_and_falls_off() {
    let r = run("stack-offset.toml", &[], 0);
    let k = r.failure_kinds();
    assert!(k.contains(&FailureKind::Drop), "{:?}", details(&r));
    assert!(k.contains(&FailureKind::FellOff), "{:?}", details(&r));
}

#[test]
fn a_joint_too_weak_to_follow_is_blocked() {
    // At 20 N·m/rad the shoulder cannot keep up with the plan.
    let r = run(
        "default.toml",
        &[
            ONE_TASK,
            "robot.joint_stiffness_nm_rad=20",
            "robot.joint_damping_nms_rad=5",
        ],
        0,
    );
    assert_eq!(first(&r), Some(FailureKind::Blocked), "{:?}", details(&r));
}

#[test]
fn a_task_over_its_budget_times_out() {
    let r = run("default.toml", &[ONE_TASK, "limits.task_timeout_s=4"], 0);
    assert_eq!(first(&r), Some(FailureKind::Timeout), "{:?}", details(&r));
}

#[test]
fn the_tasks_after_a_failure_are_not_attempted() {
    let r = run("default.toml", &["gripper.force_n=0.2"], 0);
    let k = r.failure_kinds();
    assert!(k.contains(&FailureKind::NotAttempted), "{:?}", details(&r));
    let seg = &r.missions[0];
    assert!(seg.cubes.iter().any(|c| !c.attempted));
}

#[test]
fn cubes_dropped_on_a_stack_land_misplaced_and_shove_it() {
    // Dropped 15 cm, each lands millimetres off (misplaced), and the impact shoves the cubes
    // beneath by more than a 1 mm disturbance tolerance.
    let r = run(
        "stack-drop.toml",
        &[
            "verdict.tolerance_xy_m=0.002",
            "verdict.disturb_tolerance_m=0.001",
        ],
        0,
    );
    let k = r.failure_kinds();
    assert!(k.contains(&FailureKind::Misplaced), "{:?}", details(&r));
    assert!(k.contains(&FailureKind::Disturbed), "{:?}", details(&r));
}
