//! The failure kinds `failure_kinds.rs` could not make rapier produce (`collision`, `topple`,
//! `not_settled`), each from a cell where the physics does it, through the real `sim::Cell`
//! and runner; and the protective stop's view of a held cube driven into something.
//!
//! A collision needs something the planner does not know of: it keeps every motion clear of
//! what it is told. So the cell is built from one scene and the controller is told another,
//! without one fixture: a pole nobody modelled, as in a real cell where someone left a
//! camera stand. The pole is put where the told plan's carry passes (measured from the
//! plan, not assumed), so the test follows the planner if its routes change.

use std::path::Path;

use cellrun::controller_model;
use kinematics::Joints;
use runner::plan::{Motion, Segment};
use runner::{Failure, FailureKind, MissionReport, Phase, RunOptions, TaskStatus};
use scene::{Scene, ValidScene};
use sim::Cell;

/// Only the segregation mission's first task: red from the front table to the left one.
const ONE_TASK: &str =
    "missions=[{ name = \"one\", tasks = [{ cube = \"red\", table = \"left\" }] }]";

fn scene(file: &str, sets: &[String]) -> ValidScene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes")
        .join(file);
    Scene::load(&path, sets).expect("the scene loads")
}

fn strings(sets: &[&str]) -> Vec<String> {
    sets.iter().map(|s| s.to_string()).collect()
}

/// Runs the first mission of `told` on a cell built from `world`.
fn run_in(world: &ValidScene, told: &ValidScene) -> MissionReport {
    let mut cell = Cell::new(world).expect("the cell builds");
    let model = controller_model(told, &cell).expect("the model matches");
    runner::run_mission(
        &mut cell,
        told,
        &told.missions[0],
        &model,
        &RunOptions::default(),
    )
    .expect("the mission runs")
}

fn details(r: &MissionReport) -> Vec<String> {
    r.failures
        .iter()
        .map(|f| format!("{}: {:?} {}", f.kind, f.cube, f.detail))
        .collect()
}

fn first_of(r: &MissionReport, kind: FailureKind) -> &Failure {
    r.failures
        .iter()
        .find(|f| f.kind == kind)
        .unwrap_or_else(|| panic!("no {kind}: {:?}", details(r)))
}

/// The joint positions halfway (in joint-space length) along a planned joint path.
fn halfway(waypoints: &[Joints]) -> Joints {
    let dist = |a: &Joints, b: &Joints| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    let total: f64 = waypoints.windows(2).map(|w| dist(&w[0], &w[1])).sum();
    let mut left = total / 2.0;
    for w in waypoints.windows(2) {
        let d = dist(&w[0], &w[1]);
        if d >= left && d > 0.0 {
            let s = left / d;
            return std::array::from_fn(|i| w[0][i] + s * (w[1][i] - w[0][i]));
        }
        left -= d;
    }
    *waypoints.last().expect("a path")
}

/// Where the TCP is halfway along the told plan's first carry (world x, y, z), m.
fn carry_midpoint(told: &ValidScene) -> [f64; 3] {
    let mut cell = Cell::new(told).expect("the cell builds");
    let model = controller_model(told, &cell).expect("the model matches");
    let plans = runner::plan_mission(
        &mut cell,
        told,
        &told.missions[0],
        &model,
        &RunOptions::default(),
    )
    .expect("plans")
    .expect("the told cell has a plan");
    let carry: Vec<&Segment> = plans.plans[0]
        .segments
        .iter()
        .filter(|s| s.phase == Phase::Carry && s.motion == Motion::Joint)
        .collect();
    let waypoints: Vec<Joints> = carry
        .iter()
        .flat_map(|s| s.waypoints_q.iter().copied())
        .collect();
    let q = halfway(&waypoints);
    let tcp = cell.world_from_base() * model.base_from_tcp(&q);
    tcp.translation.vector.into()
}

/// The default cell with one task, told without a `side` m square pole under the carry's
/// midpoint whose top is `above_tcp_m` above the TCP there; and the cell with it.
fn with_pole(side: f64, above_tcp_m: f64) -> (ValidScene, ValidScene) {
    let told = scene("default.toml", &strings(&[ONE_TASK]));
    let [x, y, z] = carry_midpoint(&told);
    let world = scene(
        "default.toml",
        &strings(&[
            ONE_TASK,
            &format!("tables.pole.center_m=[{x}, {y}]"),
            &format!("tables.pole.top_z_m={}", z + above_tcp_m),
            &format!("tables.pole.size_m=[{side}, {side}]"),
        ]),
    );
    (world, told)
}

#[test]
fn an_unmodelled_pole_in_the_carry_is_a_collision_naming_the_held_cube_and_the_pole() {
    // The pole's top 1.5 cm above the held cube's bottom (the 5 cm cube's centre is at the
    // TCP): only the cube reaches down that far, the fingertips do not.
    let (world, told) = with_pole(0.06, -0.025 + 0.015);
    let r = run_in(&world, &told);
    let f = first_of(&r, FailureKind::Collision);
    assert_eq!(f.cube.as_deref(), Some("red"), "{}", f.detail);
    assert!(
        f.detail.contains("held cube red touched table pole") && f.detail.contains("carry"),
        "{}",
        f.detail
    );
    // The arm stopped there: the collision is the first failure, and the task failed.
    assert_eq!(
        r.failures[0].kind,
        FailureKind::Collision,
        "{:?}",
        details(&r)
    );
    assert_eq!(r.tasks[0].status, TaskStatus::Failed);
    // The same task in the cell without the pole passes: the pole made the collision.
    let clear = run(&told);
    assert!(clear.failures.is_empty(), "{:?}", details(&clear));
}

#[test]
fn an_unmodelled_pole_taller_than_the_carry_is_a_collision_naming_a_link_and_the_pole() {
    // A pole reaching 30 cm above the TCP: the gripper and wrist sweep into it.
    let (world, told) = with_pole(0.06, 0.3);
    let r = run_in(&world, &told);
    let f = &r.failures[0];
    assert_eq!(f.kind, FailureKind::Collision, "{:?}", details(&r));
    assert!(f.detail.contains("touched table pole"), "{}", f.detail);
    assert!(f.detail.contains("carry"), "{}", f.detail);
    // A link, not the held cube (measured: wrist_2_link, 336 N in the step it touched).
    assert!(!f.detail.starts_with("the held cube"), "{}", f.detail);
}

/// Runs `told` as it is (the cell is the scene): its first mission.
fn run(told: &ValidScene) -> MissionReport {
    run_in(told, told)
}

/// Red, made a 7 cm cube, is stacked on blue, made a 2 cm one on the left table, released
/// `offset_m` off blue's centre in +x.
fn big_on_small(offset_m: f64) -> ValidScene {
    scene(
        "default.toml",
        &strings(&[
            "cubes.red.size_m=0.07",
            "cubes.red.position_m=[-0.10, 0.50, 0.735]",
            "cubes.red.mass_kg=0.2",
            "cubes.blue.size_m=0.02",
            "cubes.blue.position_m=[-0.5, 0.0, 0.71]",
            &format!(
                "missions=[{{ name = \"one\", tasks = [{{ cube = \"red\", on = \"blue\", offset_m = [{offset_m}, 0.0] }}] }}]"
            ),
        ]),
    )
}

#[test]
fn a_big_cube_released_off_a_small_ones_edge_topples_and_leans_on_it() {
    // Released 3 cm off, red's centre is 2 cm beyond blue's edge: it tips over that edge until
    // its far bottom edge meets the table, and rests there leaning on blue (about 21 deg).
    // Measured: 21.3 deg, blue shoved 0.4 mm.
    let r = run(&big_on_small(0.03));
    let f = first_of(&r, FailureKind::Topple);
    assert_eq!(f.cube.as_deref(), Some("red"), "{}", f.detail);
    assert!(f.detail.contains("tilted"), "{}", f.detail);
    let red = r
        .cubes
        .iter()
        .find(|c| c.name == "red")
        .expect("red judged");
    assert!(red.tilt_deg > 15.0 && red.at_rest, "{red:?}");
    // Released centred it stays: the offset made the topple, not the odd sizes.
    let centred = run(&big_on_small(0.0));
    assert!(centred.failures.is_empty(), "{:?}", details(&centred));
}

/// The default cell on a slope of `tan = 0.05` toward -x (gravity tilted: the scene's tables
/// are flat), with the left table's friction `table_mu` and a settle of `settle_s`.
fn on_a_slope(table_mu: f64, settle_s: f64) -> ValidScene {
    scene(
        "default.toml",
        &strings(&[
            ONE_TASK,
            "physics.gravity_m_s2=[-0.48941, 0.0, -9.79778]",
            &format!("tables.left.friction={table_mu}"),
            &format!("verdict.settle_s={settle_s}"),
        ]),
    )
}

#[test]
fn a_cube_placed_on_a_slippery_slope_is_still_sliding_at_the_verdict() {
    // The left table's 0.045 is below the slope's 0.05: once the pads let go, red slides on
    // at about 0.08 m/s^2 (measured: 96 mm/s, 8 cm from the target when judged right after
    // the retreat). It froze 15 mm from the target while cubes could fall asleep
    // (`sim::cell::build`).
    let r = run(&on_a_slope(0.045, 0.0));
    let f = first_of(&r, FailureKind::NotSettled);
    assert_eq!(f.cube.as_deref(), Some("red"), "{}", f.detail);
    assert!(f.detail.contains("still moving"), "{}", f.detail);
    // On the same slope a table above it holds the cube: the slide made the failure.
    let held = run(&on_a_slope(0.5, 0.0));
    assert!(held.failures.is_empty(), "{:?}", details(&held));
}
