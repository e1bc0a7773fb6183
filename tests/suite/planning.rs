//! The planner end to end (issue 22): a pillar no longer lifts every transfer out of reach,
//! a pillar beside a place is cleared by tilting the hand, tasks given in an impossible order
//! are reordered, a path the search found is driven in the physics without touching anything,
//! and every planned task says how it was planned.

use std::process::Command;

use serde_json::Value;

use crate::common::repo;

/// Runs `mission` with `args` and a JSON report on stdout; (exit code, report).
fn report(args: &[&str]) -> (i32, Value) {
    let out = Command::new(env!("CARGO_BIN_EXE_mission"))
        .current_dir(repo())
        .args(args)
        .args(["--report", "-", "--quiet"])
        .output()
        .expect("mission runs");
    let text = String::from_utf8_lossy(&out.stdout);
    let report = serde_json::from_str(&text).unwrap_or_else(|e| {
        panic!(
            "a JSON report ({e}): {text}\n{}",
            String::from_utf8_lossy(&out.stderr)
        )
    });
    (out.status.code().unwrap_or(-1), report)
}

fn plans(report: &Value) -> Vec<&Value> {
    report["missions"]
        .as_array()
        .into_iter()
        .flatten()
        .flat_map(|m| m["tasks"].as_array().into_iter().flatten())
        .filter_map(|t| t.get("plan").filter(|p| !p.is_null()))
        .collect()
}

#[test]
fn a_pillar_across_the_cell_is_carried_round_at_local_heights() {
    // Above everything in the cell the carry would be at 1.375 m, beyond the UR5's reach.
    let (code, report) = report(&["--scene", "scenes/pillar.toml"]);
    assert_eq!(code, 0, "{report}");
    let plans = plans(&report);
    assert_eq!(plans.len(), 6);
    for p in plans {
        let z = p["carry_z_m"].as_f64().expect("carry_z_m");
        assert!(z < 1.0, "task {} carries at {z} m", p["task"]);
        let queries = p["queries"].as_array().expect("queries");
        assert_eq!(queries.len(), 2, "{p}");
        for q in queries {
            assert!(q["wall_time_s"].as_f64().is_some_and(|t| t >= 0.0), "{q}");
        }
    }
}

#[test]
fn a_pillar_beside_the_place_is_cleared_by_tilting_the_hand() {
    // Straight down above the target, the forearm meets the pillar at every yaw and branch
    // (scenes/pillar-beside.toml): only a hand tilted about its closing axis places the cube.
    let (code, report) = report(&["--scene", "scenes/pillar-beside.toml"]);
    assert_eq!(code, 0, "{}", report["missions"][0]["failures"]);
    let plans = plans(&report);
    assert_eq!(plans.len(), 1);
    let tilt = plans[0]["grasp_tilt_rad"].as_f64().expect("grasp_tilt_rad");
    assert!(tilt.abs() > 0.1, "the hand was not tilted: {tilt} rad");
}

#[test]
fn tasks_given_in_an_impossible_order_are_done_in_one_that_works() {
    let (code, report) = report(&["--scene", "scenes/reorder.toml"]);
    assert_eq!(code, 0, "{report}");
    let orders: Vec<&Value> = report["missions"]
        .as_array()
        .expect("missions")
        .iter()
        .map(|m| &m["order"])
        .collect();
    assert_eq!(orders[0], &serde_json::json!([3, 1, 2]));
    assert_eq!(orders[1], &serde_json::json!([1, 3, 2]));
}

#[test]
fn a_path_the_search_found_is_driven_without_touching_anything() {
    let (code, report) = report(&["--scene", "tests/data/searched-approach.toml"]);
    let searched = plans(&report)
        .iter()
        .flat_map(|p| p["queries"].as_array().into_iter().flatten())
        .filter(|q| q["method"] == "rrt_connect")
        .count();
    assert!(
        searched >= 1,
        "the scene no longer needs the search: {report}"
    );
    assert_eq!(code, 0, "{}", report["missions"][0]["failures"]);
}

#[test]
fn plan_prints_the_order_and_how_each_move_was_found() {
    let out = Command::new(env!("CARGO_BIN_EXE_mission"))
        .current_dir(repo())
        .args(["--scene", "scenes/reorder.toml", "--plan"])
        .output()
        .expect("mission runs");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{text}");
    assert!(
        text.contains("order: 3, 1, 2 (reordered: a task waited for a later one)"),
        "{text}"
    );
    assert!(text.contains("planned in "), "{text}");
    assert!(text.contains(", template ("), "{text}");
}
