//! The grasp does not depend on the order rapier keeps its bodies in.
//!
//! rapier solves a multibody's motor, limit and coupling rows one after another in the order
//! of its awake-body list, and that order changes when a body falls asleep (its slot is
//! filled with the last awake body) or when bodies are inserted in another order. With a
//! motor on each finger, one sleeping cube put the arm's joints between the two finger rows
//! and a single cube turned 18.6 deg and slid 11 mm while the gripper closed (a `slip` at
//! 20 N). The same pick and place is run here under the orders that 0, 1, 2 and 3 sleeping
//! bystanders produce, with the robot inserted first, and with the cubes inserted in reverse:
//! the cube must sit in the hand within 0.1 mm of the same place in every one.

use std::path::{Path, PathBuf};

use kinematics::UrModel;
use runner::{RunOptions, Verdict, run_mission};
use scene::{Scene, ValidScene};
use sim::{BuildOrder, Cell};

/// In-hand poses agree within this, m: the bound. With the pad friction anchors the
/// six orders agree within 0.003 mm; without them, at the default 8 substeps, they differed
/// by up to 0.15 mm against the first (and with a motor on each finger one sleeping cube
/// moved the cube 11 mm in the hand).
const AGREEMENT_M: f64 = 1e-4;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

/// The default cell with the red cube alone at the spot, moved to the left table, and
/// `bystanders` cubes resting on the right table (they fall asleep early).
/// `extra` are further `--set`s (physics settings).
fn scene(bystanders: usize, extra: &[&str]) -> ValidScene {
    let mut sets = vec![
        "missions=[{ name = \"one\", tasks = [{ cube = \"red\", table = \"left\" }] }]".to_string(),
    ];
    sets.extend(extra.iter().map(|s| s.to_string()));
    let spots = [[0.45, -0.1], [0.55, 0.0], [0.45, 0.1]];
    for (i, [x, y]) in spots.iter().take(bystanders).enumerate() {
        sets.push(format!("cubes.s{i}.position_m=[{x}, {y}, 0.725]"));
    }
    let path = repo().join("scenes/default.toml");
    let mut scene = Scene::load(&path, &sets)
        .expect("the scene loads")
        .into_scene();
    scene
        .cubes
        .retain(|name, _| name == "red" || name.starts_with('s'));
    scene.cubes.get_mut("red").expect("red").position_m = [-0.10, 0.50, 0.725];
    scene.validated().expect("still valid")
}

struct Outcome {
    label: String,
    order: Vec<String>,
    at_grip: [f64; 3],
    at_release: [f64; 3],
}

fn run(label: &str, bystanders: usize, order: BuildOrder, extra: &[&str]) -> Outcome {
    let scene = scene(bystanders, extra);
    let mut cell = Cell::with_order(&scene, &order).expect("the cell builds");
    let model = UrModel::ur5().with_tool(cell.tool0_from_tcp());
    let report = run_mission(
        &mut cell,
        &scene,
        &scene.missions[0],
        &model,
        &RunOptions::default(),
    )
    .expect("the mission runs");
    assert_eq!(
        report.verdict,
        Verdict::Pass,
        "{label}: {:?}",
        report.failures
    );
    let grasp = report.tasks[0].grasp.clone().expect("a grasp");
    Outcome {
        label: label.to_string(),
        order: cell.solver_order(),
        at_grip: grasp.in_hand_at_grip_m,
        at_release: grasp.in_hand_at_release_m,
    }
}

fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    (0..3).map(|i| (a[i] - b[i]).powi(2)).sum::<f64>().sqrt()
}

/// The same grasp under the orders that 0-3 sleeping bystanders give, with the robot inserted
/// first and with the cubes reversed; asserts the runs saw at least three distinct orders and
/// that every in-hand pose, at the grip and at the release, is within `bound_m` of the first.
fn agrees_under_every_order(extra: &[&str], bound_m: f64) {
    let mut outcomes = Vec::new();
    for k in 0..=3 {
        outcomes.push(run(
            &format!("{k} sleeping"),
            k,
            BuildOrder::default(),
            extra,
        ));
    }
    let robot_first = BuildOrder {
        robot_first: true,
        cubes_reversed: false,
    };
    outcomes.push(run("robot first, 3 sleeping", 3, robot_first, extra));
    let reversed = BuildOrder {
        robot_first: false,
        cubes_reversed: true,
    };
    outcomes.push(run("cubes reversed, 3 sleeping", 3, reversed, extra));

    // The runs did see different orders (else this test would prove nothing).
    let mut orders: Vec<&Vec<String>> = outcomes.iter().map(|o| &o.order).collect();
    orders.sort();
    orders.dedup();
    assert!(
        orders.len() >= 3,
        "only {} distinct solver orders",
        orders.len()
    );

    let first = &outcomes[0];
    for o in &outcomes {
        let grip = distance(o.at_grip, first.at_grip);
        let release = distance(o.at_release, first.at_release);
        eprintln!(
            "{:>28}: in hand at the grip {:.4?} mm, at the release {:.4?} mm (vs 0 sleeping: {:.4} / {:.4} mm)",
            o.label,
            o.at_grip.map(|x| x * 1e3),
            o.at_release.map(|x| x * 1e3),
            grip * 1e3,
            release * 1e3
        );
        assert!(
            grip < bound_m,
            "{}: grip differs by {:.3} mm",
            o.label,
            grip * 1e3
        );
        assert!(
            release < bound_m,
            "{}: release differs by {:.3} mm",
            o.label,
            release * 1e3
        );
    }
}

#[test]
fn the_grasp_is_the_same_under_every_body_order() {
    agrees_under_every_order(&[], AGREEMENT_M);
}
