//! End-to-end: the `mission` binary on every scene in `scenes/` and on deliberately broken
//! inputs. Final cube poses are checked against targets computed here from the scene, not
//! taken from the report.

use std::path::PathBuf;
use std::process::Command;

use scene::{Place, Scene, ValidScene};
use serde_json::Value;

/// The verdict's own tolerances are the scene's; this test re-checks with the defaults.
const TOLERANCE_XY_M: f64 = 0.005;
const TOLERANCE_Z_M: f64 = 0.003;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

struct Run {
    code: i32,
    stdout: String,
    stderr: String,
    report: Option<Value>,
}

fn mission(args: &[&str]) -> Run {
    let dir = std::env::temp_dir().join(format!("mission-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let report = dir.join(format!(
        "report-{}.json",
        args.join("_").replace(['/', ' ', '='], "-")
    ));
    let _ = std::fs::remove_file(&report);
    let out = Command::new(env!("CARGO_BIN_EXE_mission"))
        .current_dir(repo())
        .args(args)
        .arg("--report")
        .arg(&report)
        .arg("--quiet")
        .output()
        .expect("mission runs");
    let report = std::fs::read_to_string(&report)
        .ok()
        .map(|s| serde_json::from_str(&s).expect("the report is JSON"));
    Run {
        code: out.status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
        report,
    }
}

fn f(v: &Value) -> f64 {
    v.as_f64().expect("a number")
}

fn xyz(v: &Value) -> [f64; 3] {
    let a = v.as_array().expect("an array");
    [f(&a[0]), f(&a[1]), f(&a[2])]
}

/// Every mission's cubes, checked against targets computed from the scene: a table task's
/// target is the table centre plus `at_m` (plus nothing for a deliberate `offset_m`), the cube
/// resting on the top; a stacked cube's target is on top of the final pose of the cube beneath;
/// an untouched cube's target is its start. Returns (mission, cube, ok-by-this-test).
fn check_against_scene(scene: &Scene, report: &Value) -> Vec<(String, String, bool)> {
    let mut out = Vec::new();
    for (m, mission) in scene.missions.iter().enumerate() {
        let rep = &report["missions"][m];
        assert_eq!(rep["name"], mission.name.as_str());
        if mission.inspect.is_some() {
            // An inspection's cubes are its picks, judged piece by piece in its own report
            // (tests/suite/inspection.rs checks them against the truth).
            assert!(
                rep["inspection"].is_object(),
                "an inspection reports its pieces"
            );
            continue;
        }
        let finals: std::collections::BTreeMap<String, [f64; 3]> = rep["cubes"]
            .as_array()
            .expect("cubes")
            .iter()
            .map(|c| {
                (
                    c["name"].as_str().unwrap_or("").to_string(),
                    xyz(&c["final_m"]),
                )
            })
            .collect();
        assert_eq!(finals.len(), scene.cubes.len(), "every cube is reported");
        for (name, cube) in &scene.cubes {
            let target = match mission.tasks.iter().rev().find(|t| &t.cube == name) {
                None => cube.position_m,
                Some(task) => match &task.place {
                    Place::Table { table, at_m } => {
                        let t = &scene.tables[table];
                        [
                            t.center_m[0] + at_m[0],
                            t.center_m[1] + at_m[1],
                            t.top_z_m + cube.size_m / 2.0,
                        ]
                    }
                    Place::OnCube { on } => {
                        let below = finals[on];
                        let h = (scene.cubes[on].size_m + cube.size_m) / 2.0;
                        [below[0], below[1], below[2] + h]
                    }
                },
            };
            let p = finals[name];
            let exy = ((p[0] - target[0]).powi(2) + (p[1] - target[1]).powi(2)).sqrt();
            let ez = (p[2] - target[2]).abs();
            out.push((
                mission.name.clone(),
                name.clone(),
                exy <= TOLERANCE_XY_M && ez <= TOLERANCE_Z_M,
            ));
        }
    }
    out
}

fn failure_kinds(report: &Value) -> Vec<String> {
    report["missions"]
        .as_array()
        .expect("missions")
        .iter()
        .flat_map(|m| m["failures"].as_array().cloned().unwrap_or_default())
        .map(|f| f["kind"].as_str().unwrap_or("").to_string())
        .collect()
}

fn load(scene: &str, overrides: &[String]) -> ValidScene {
    Scene::load(&repo().join(scene), overrides).expect("scene loads")
}

#[test]
fn default_scene_passes_with_every_cube_on_its_target() {
    let run = mission(&[]);
    assert_eq!(
        run.code, 0,
        "stdout:\n{}\nstderr:\n{}",
        run.stdout, run.stderr
    );
    assert!(run.stdout.trim_end().ends_with("PASS"));
    let report = run.report.expect("report written");
    assert_eq!(report["verdict"], "pass");
    let scene = load("scenes/default.toml", &[]);
    for (m, cube, ok) in check_against_scene(&scene, &report) {
        assert!(ok, "{m}: cube {cube} is not on its target");
    }
    assert!(failure_kinds(&report).is_empty());
    // Every pick-carry-place lands within 1 mm (the peers measured 2.75-4.9 mm).
    for m in report["missions"].as_array().expect("missions") {
        for c in m["cubes"].as_array().expect("cubes") {
            assert!(
                f(&c["error_xy_m"]) < 1e-3 && f(&c["error_z_m"]).abs() < 1e-3,
                "{c}"
            );
            assert!(f(&c["tilt_deg"]) < 1.0, "{c}");
        }
    }
    assert!(f(&report["sim_time_s"]) > 0.0 && f(&report["steps"]) > 0.0);
}

#[test]
fn every_scene_in_the_folder_runs_and_its_verdict_matches_the_poses() {
    let mut scenes: Vec<PathBuf> = std::fs::read_dir(repo().join("scenes"))
        .expect("scenes/")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    scenes.sort();
    assert!(scenes.len() >= 3);
    for path in scenes {
        let rel = path
            .strip_prefix(repo())
            .unwrap_or(&path)
            .display()
            .to_string();
        let run = mission(&["--scene", &rel]);
        assert!(
            run.code == 0 || run.code == 1,
            "{rel}: exit {} {}",
            run.code,
            run.stderr
        );
        let report = run.report.expect("report written");
        let scene = load(&rel, &[]);
        let checks = check_against_scene(&scene, &report);
        let all_ok = checks.iter().all(|c| c.2);
        // The verdict may be stricter (tilt, rest, disturbance) but never more lenient.
        if run.code == 0 {
            assert!(all_ok, "{rel}: PASS with a cube off target: {checks:?}");
            assert_eq!(report["verdict"], "pass");
        } else {
            assert_eq!(report["verdict"], "fail");
            assert!(
                !failure_kinds(&report).is_empty(),
                "{rel}: FAIL without a failure"
            );
        }
    }
}

#[test]
fn stack_offset_top_cube_falls_off_and_the_report_says_so() {
    // A 3 cm release offset puts green's centre of mass 5 mm past blue's edge.
    let run = mission(&["--scene", "scenes/stack-offset.toml"]);
    assert_eq!(run.code, 1, "{}", run.stderr);
    let report = run.report.expect("report");
    let failures = report["missions"][0]["failures"]
        .as_array()
        .expect("failures")
        .clone();
    // It falls as it is let go (`drop`: farther than the 1 mm it was released above blue)
    // and ends upright on the table below its target (`fell_off`).
    for kind in ["drop", "fell_off"] {
        assert!(
            failures
                .iter()
                .any(|f| f["kind"] == kind && f["cube"] == "green"),
            "{kind}: {failures:?}"
        );
    }
    let scene = load("scenes/stack-offset.toml", &[]);
    let checks = check_against_scene(&scene, &report);
    for (_, cube, ok) in &checks {
        assert_eq!(*ok, cube != "green", "{checks:?}");
    }
}

#[test]
fn stack_drop_from_15_cm_knocks_the_stack_and_it_stands() {
    let run = mission(&["--scene", "scenes/stack-drop.toml"]);
    assert!(run.code == 0 || run.code == 1, "{}", run.stderr);
    let report = run.report.expect("report");
    let kinds = failure_kinds(&report);
    // Released 15 cm up, each cube lands on the stack and knocks the cube beneath millimetres
    // off: far worse than a cube set down (0.3 mm). The knock is charged as `misplaced` or,
    // when it comes while the dropped cube is let go, `disturbed` (the mission then stops, the
    // next cube `not_attempted`; a cube landing on a shoved one also falls a little farther,
    // `drop`), but nothing is knocked off or over.
    for k in &kinds {
        assert!(
            ["misplaced", "disturbed", "drop", "not_attempted"].contains(&k.as_str()),
            "only knocks, got {kinds:?}"
        );
    }
    assert!(
        kinds.iter().any(|k| k == "misplaced" || k == "disturbed"),
        "a 15 cm drop knocks the stack, got {kinds:?}"
    );
    let stacking = &report["missions"][0];
    assert_eq!(stacking["name"], "stacking");
    let attempted: Vec<_> = stacking["cubes"]
        .as_array()
        .expect("cubes")
        .iter()
        .filter(|c| c["attempted"].as_bool().expect("attempted"))
        .collect();
    assert!(attempted.len() >= 2, "{attempted:?}");
    let worst = attempted
        .iter()
        .map(|c| c["error_xy_m"].as_f64().expect("error"))
        .fold(0.0, f64::max);
    assert!(
        (0.002..0.03).contains(&worst),
        "a dropped stack lands 2-30 mm off, worst {:.2} mm",
        worst * 1e3
    );
    for c in &attempted {
        assert!(c["tilt_deg"].as_f64().expect("tilt") < 3.0, "{c}");
        assert!(c["error_z_m"].as_f64().expect("z").abs() < 0.003, "{c}");
    }
}

#[test]
fn a_grip_below_coulombs_bound_slips() {
    // 2 * 0.8 * 0.3 N = 0.48 N < 0.98 N, the weight of the 0.1 kg cube.
    let run = mission(&["--set", "gripper.force_n=0.3"]);
    assert_eq!(run.code, 1, "{}", run.stderr);
    let kinds = failure_kinds(&run.report.expect("report"));
    assert!(
        kinds.first().is_some_and(|k| k == "slip" || k == "drop"),
        "{kinds:?}"
    );
}

#[test]
fn a_grip_above_coulombs_bound_holds() {
    // 2 * 0.8 * 1.5 N = 2.4 N > 0.98 N: both sequences still pass.
    let run = mission(&["--set", "gripper.force_n=1.5"]);
    assert_eq!(run.code, 0, "{}\n{}", run.stdout, run.stderr);
}

#[test]
fn a_table_out_of_reach_fails_before_moving() {
    let run = mission(&["--set", "tables.left.center_m=[-1.5, 0.0]"]);
    assert_eq!(run.code, 1, "{}", run.stderr);
    let report = run.report.expect("report");
    let first = &report["missions"][0]["failures"][0];
    assert_eq!(first["kind"], "ik_unreachable", "{first}");
    assert_eq!(f(&first["time_s"]), 0.0);
    // Nothing moved: every cube is where it started.
    let scene = load(
        "scenes/default.toml",
        &["tables.left.center_m=[-1.5, 0.0]".into()],
    );
    for c in report["missions"][0]["cubes"].as_array().expect("cubes") {
        let start = scene.cubes[c["name"].as_str().unwrap_or("")].position_m;
        let p = xyz(&c["final_m"]);
        assert!((p[0] - start[0]).abs() < 1e-3 && (p[1] - start[1]).abs() < 1e-3);
    }
}

#[test]
fn bad_inputs_exit_2_with_one_clear_line_each() {
    let cases: [(&[&str], &str); 4] = [
        (
            &["--scene", "tests/data/bad/unknown-key.toml"],
            "unknown key",
        ),
        (&["--scene", "tests/data/bad/negative-mass.toml"], "mass_kg"),
        (&["--scene", "no/such/scene.toml"], "no/such/scene.toml"),
        (&["--set", "gripper.forse_n=5"], "gripper.forse_n"),
    ];
    for (args, needle) in cases {
        let run = mission(args);
        assert_eq!(run.code, 2, "{args:?}: {}", run.stderr);
        assert!(run.stderr.contains(needle), "{args:?}: {}", run.stderr);
        assert!(!run.stderr.contains("panicked"), "{}", run.stderr);
        assert!(
            run.stdout.is_empty(),
            "{args:?}: nothing on stdout: {}",
            run.stdout
        );
    }
}

#[test]
fn a_broken_urdf_exits_2_naming_the_element() {
    let dir = std::env::temp_dir().join(format!("mission-urdf-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let good = std::fs::read_to_string(repo().join("assets/ur5/ur5.urdf")).expect("urdf");
    let broken = good.replacen(
        "<parent link=\"shoulder_link\"/>",
        "<parent link=\"shoulder_lnk\"/>",
        1,
    );
    assert_ne!(broken, good);
    let path = dir.join("broken.urdf");
    std::fs::write(&path, broken).expect("write");
    let set = format!("robot.urdf={:?}", path.display().to_string());
    let run = mission(&["--set", &set]);
    assert_eq!(run.code, 2, "{}", run.stderr);
    assert!(run.stderr.contains("shoulder_lnk") && run.stderr.contains("broken.urdf"));
    assert_eq!(run.stderr.lines().count(), 1, "{}", run.stderr);
}
