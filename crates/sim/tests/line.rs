//! The inspection line in physics (issue 25): a running belt drags a piece to its own speed by
//! friction alone, a frictionless belt drags nothing, a stopped belt is a table, and a feeder
//! waits for its spot to clear.

use std::path::{Path, PathBuf};

use scene::{Scene, ValidScene};
use sim::Cell;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn line_scene(overrides: &[&str]) -> ValidScene {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    Scene::load(&repo().join("scenes/inspection.toml"), &overrides).expect("the line scene loads")
}

fn run(cell: &mut Cell, seconds: f64) {
    let n = (seconds / cell.dt_s()).round() as usize;
    for _ in 0..n {
        cell.step().expect("a sane step");
    }
}

fn x_of(cell: &Cell, name: &str) -> f64 {
    cell.cube_pose(name)
        .expect("the piece is in the world")
        .translation
        .x
}

#[test]
fn a_running_belt_carries_a_piece_at_its_speed_and_a_stopped_one_holds_it() {
    let scene = line_scene(&[]);
    let speed = scene.conveyors["belt"].speed_m_s;
    let mut cell = Cell::new(&scene).expect("the cell builds");
    assert!(
        cell.cube_pose("infeed_01").is_none(),
        "not sent before its time"
    );
    assert!(cell.set_conveyor("belt", true));
    assert!(!cell.set_conveyor("nope", true));
    run(&mut cell, 1.5); // sent at 1 s
    let start = x_of(&cell, "infeed_01");
    run(&mut cell, 2.0);
    let carried = x_of(&cell, "infeed_01") - start;
    assert!(
        (carried - 2.0 * speed).abs() < 0.05 * 2.0 * speed,
        "carried {carried} m in 2 s at {speed} m/s"
    );
    let (v, _) = cell.cube_speed("infeed_01").expect("a speed");
    assert!((v - speed).abs() < 0.02 * speed, "moves at {v} m/s");
    cell.set_conveyor("belt", false);
    run(&mut cell, 0.5);
    let stopped = x_of(&cell, "infeed_01");
    run(&mut cell, 2.0);
    assert!(
        (x_of(&cell, "infeed_01") - stopped).abs() < 1e-4,
        "a stopped belt holds it"
    );
    cell.set_conveyor("belt", true);
    run(&mut cell, 1.0);
    assert!(
        x_of(&cell, "infeed_01") > stopped + 0.5 * speed,
        "it runs on"
    );
}

#[test]
fn a_belt_without_friction_drags_nothing() {
    let scene = line_scene(&["conveyors.belt.friction=0.0"]);
    let mut cell = Cell::new(&scene).expect("the cell builds");
    cell.set_conveyor("belt", true);
    run(&mut cell, 1.5);
    let start = x_of(&cell, "infeed_01");
    run(&mut cell, 2.0);
    assert!((x_of(&cell, "infeed_01") - start).abs() < 1e-4);
}

#[test]
fn a_feeder_waits_for_its_spot_to_clear() {
    let scene = line_scene(&[]);
    let second_due = scene.pieces[1].due_s;
    let mut cell = Cell::new(&scene).expect("the cell builds");
    // The belt never runs: the first piece stays on the spot, and the second waits.
    run(&mut cell, second_due + 1.0);
    assert!(cell.cube_pose("infeed_01").is_some());
    assert!(cell.cube_pose("infeed_02").is_none(), "sent onto a piece");
    // Once the belt has carried the first away, the second comes.
    cell.set_conveyor("belt", true);
    run(&mut cell, 2.0);
    assert!(cell.cube_pose("infeed_02").is_some());
}
