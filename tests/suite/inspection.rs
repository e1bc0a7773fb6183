//! End-to-end: the seed's inspection line (issue 25). `scenes/inspection.toml` sorts every
//! piece from the camera's pixels, good and defective (by colour and by size) alike; a belt
//! without friction carries nothing and the line fails; a size tolerance tighter than the
//! camera's error sorts good pieces wrong; and a wrong line key is one line naming the file
//! and key, exit 2.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("inspection-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("a scratch folder");
    dir
}

/// Runs `mission` on the line scene with `sets`: exit code, the report, stderr.
fn line(dir: &Path, tag: &str, sets: &[&str]) -> (i32, Value, String) {
    let report = dir.join(format!("{tag}.json"));
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_mission"));
    cmd.current_dir(repo())
        .args(["--scene", "scenes/inspection.toml", "--quiet", "--report"])
        .arg(&report);
    for s in sets {
        cmd.args(["--set", s]);
    }
    let out = cmd.output().expect("mission runs");
    let text = std::fs::read_to_string(&report).unwrap_or_default();
    (
        out.status.code().unwrap_or(-1),
        serde_json::from_str(&text).unwrap_or(Value::Null),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn inspection(report: &Value) -> &Value {
    &report["missions"][0]["inspection"]
}

fn count(v: &Value) -> u64 {
    v.as_u64().unwrap_or_else(|| panic!("a count, got {v}"))
}

#[test]
fn the_line_sorts_every_piece_from_the_camera_alone() {
    let dir = scratch("sorts");
    let (code, report, stderr) = line(&dir, "line", &[]);
    assert_eq!(code, 0, "{stderr}");
    let line = inspection(&report);
    assert_eq!(count(&line["pieces"]), 6, "{line}");
    assert_eq!(count(&line["fed"]), 6, "{line}");
    assert_eq!(count(&line["sorted_right"]), 6, "{line}");
    let results = line["results"].as_array().expect("results");
    let defects: Vec<&str> = results
        .iter()
        .filter_map(|r| r["defect"].as_str())
        .collect();
    // The scene has a piece defective by colour and one by size: the camera told both.
    assert!(
        defects.iter().any(|d| d.starts_with("colour")),
        "{defects:?}"
    );
    assert!(defects.iter().any(|d| d.starts_with("size")), "{defects:?}");
    for r in results {
        let defective = !r["defect"].is_null();
        assert_eq!(
            r["seen_as"],
            if defective { "defective" } else { "good" },
            "{r}"
        );
        assert_eq!(
            r["ended_on"],
            if defective { "right" } else { "left" },
            "{r}"
        );
        assert_eq!(r["outcome"], "right", "{r}");
    }
    // Each pick's perception is the camera's measurement, not the truth copied.
    for task in report["missions"][0]["tasks"].as_array().expect("tasks") {
        let p = &task["perception"];
        assert_ne!(p["perceived_m"], p["true_m"], "{p}");
        assert!(
            p["position_error_mm"].as_f64().expect("an error") < 2.0,
            "{p}"
        );
        assert!(p["size_error_mm"].as_f64().expect("an error") < 2.0, "{p}");
    }
}

#[test]
fn with_good_stack_the_good_pieces_go_up_one_stack() {
    // The scene's four good pieces: the first on a free spot of the left table, each next on
    // the one before (believed where the controller put it: the belt's camera does not see
    // the stack).
    let dir = scratch("stack");
    let (code, report, stderr) = line(&dir, "stack", &["missions[0].inspect.good_stack=true"]);
    assert_eq!(code, 0, "{stderr}");
    let line = inspection(&report);
    assert_eq!(count(&line["sorted_right"]), 6, "{line}");
    let good: Vec<&str> = line["results"]
        .as_array()
        .expect("results")
        .iter()
        .filter(|r| r["defect"].is_null())
        .map(|r| r["name"].as_str().expect("a name"))
        .collect();
    assert_eq!(good.len(), 4, "{line}");
    let final_of = |name: &str| -> Vec<f64> {
        let cube = report["missions"][0]["cubes"]
            .as_array()
            .expect("cubes")
            .iter()
            .find(|c| c["name"] == name)
            .unwrap_or_else(|| panic!("{name} is judged"));
        cube["final_m"]
            .as_array()
            .expect("final_m")
            .iter()
            .map(|v| v.as_f64().expect("a number"))
            .collect()
    };
    let base = final_of(good[0]);
    for (k, name) in good.iter().enumerate() {
        let at = final_of(name);
        // One 5 cm edge above the one before, within the placement tolerance in x, y.
        assert!(
            (at[0] - base[0]).hypot(at[1] - base[1]) < 0.005,
            "{name}: {at:?}"
        );
        assert!(
            (at[2] - base[2] - 0.05 * k as f64).abs() < 0.003,
            "{name}: {at:?}"
        );
    }
}

#[test]
fn a_belt_without_friction_carries_nothing_and_the_line_fails() {
    let dir = scratch("frictionless");
    let sets = [
        "conveyors.belt.friction=0.0",
        "limits.mission_timeout_s=40.0",
    ];
    let (code, report, stderr) = line(&dir, "line", &sets);
    assert_eq!(code, 1, "{stderr}");
    let line = inspection(&report);
    assert_eq!(count(&line["sorted_right"]), 0, "{line}");
    assert_eq!(count(&line["missed"]), 6, "{line}");
    let failures = report["missions"][0]["failures"]
        .as_array()
        .expect("failures");
    assert!(
        failures.iter().any(|f| f["kind"] == "timeout"),
        "{failures:?}"
    );
    // The one piece sent never left the feeder's spot.
    let first = &line["results"][0];
    let x = first["final_m"][0].as_f64().expect("a position");
    assert!((x - -0.65).abs() < 1e-3, "{first}");
}

#[test]
fn a_size_tolerance_tighter_than_the_camera_sorts_good_pieces_wrong() {
    let dir = scratch("tight");
    let sets = [
        "feeders.infeed.size_tolerance_m=0.00001",
        "feeders.infeed.count=2",
    ];
    let (code, report, stderr) = line(&dir, "line", &sets);
    assert_eq!(code, 1, "{stderr}");
    let line = inspection(&report);
    assert!(count(&line["sorted_wrong"]) >= 1, "{line}");
    let failures = report["missions"][0]["failures"]
        .as_array()
        .expect("failures");
    assert!(
        failures.iter().any(|f| f["kind"] == "misplaced"),
        "{failures:?}"
    );
}

#[test]
fn a_wrong_line_key_is_one_line_naming_the_file_and_key() {
    let dir = scratch("bad");
    let cases: &[(&str, &str, &str)] = &[
        (
            "conveyors.belt.speed_m_s=nan",
            "conveyors.belt.speed_m_s",
            "finite",
        ),
        (
            "conveyors.belt.speed_m_s=-0.1",
            "conveyors.belt.speed_m_s",
            "positive",
        ),
        (
            "conveyors.belt.direction_xy=[0.0, 0.0]",
            "conveyors.belt.direction_xy",
            "non-zero",
        ),
        (
            "conveyors.belt.size_m=[0.0, 0.2]",
            "conveyors.belt.size_m",
            "positive",
        ),
        (
            "conveyors.belt.colour=1",
            "conveyors.belt.colour",
            "unknown key",
        ),
        (
            "tables.belt.center_m=[0.0, 2.0]",
            "conveyors.belt",
            "a table is named belt too",
        ),
        (
            "feeders.infeed.conveyor=\"nope\"",
            "feeders.infeed.conveyor",
            "unknown conveyor",
        ),
        (
            "feeders.infeed.color=\"mauve\"",
            "feeders.infeed.color",
            "unknown colour",
        ),
        (
            "feeders.infeed.at_m=2.0",
            "feeders.infeed.at_m",
            "on the belt",
        ),
        (
            "feeders.infeed.period_s=0.0",
            "feeders.infeed.period_s",
            "positive",
        ),
        (
            "feeders.infeed.count=0",
            "feeders.infeed.count",
            "between 1 and 200",
        ),
        (
            "feeders.infeed.defective_size_m=0.052",
            "feeders.infeed.defective_size_m",
            "good",
        ),
        (
            "missions[0].inspect.good_table=\"nowhere\"",
            "missions[0].inspect.good_table",
            "unknown table",
        ),
        (
            "missions[0].inspect.defective_table=\"belt\"",
            "missions[0].inspect.defective_table",
            "conveyor",
        ),
        (
            "missions[0].inspect.pick_zone_m=5.0",
            "missions[0].inspect.pick_zone_m",
            "on the belt",
        ),
        (
            "missions[0].inspect.feeder=\"outfeed\"",
            "missions[0].inspect.feeder",
            "unknown feeder",
        ),
        (
            "perception.source=\"truth\"",
            "missions[0].inspect",
            "source = \"camera\"",
        ),
        (
            "missions[0].inspect.good_stack=1",
            "missions[0].inspect.good_stack",
            "expected true or false",
        ),
    ];
    for (set, key, words) in cases {
        let (code, _, stderr) = line(&dir, "bad", &[set]);
        assert_eq!(code, 2, "--set {set}: {stderr}");
        let lines: Vec<&str> = stderr.lines().collect();
        assert_eq!(lines.len(), 1, "--set {set}: one line, got {stderr}");
        let l = lines[0];
        assert!(l.contains("scenes/inspection.toml"), "--set {set}: {l}");
        assert!(l.contains(key) && l.contains(words), "--set {set}: {l}");
    }
}
