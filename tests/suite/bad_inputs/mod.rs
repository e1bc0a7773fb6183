//! End-to-end: a catalogue of bad inputs to the `mission` binary (issue 8). Every case is a
//! scene, a URDF or a command line that is wrong in one way; each must end with exit code 2
//! (could not run) and one stderr line naming the file and the key or element, or, where the
//! mission could run and fail, exit code 1 with the expected failure kind in the report. No
//! case may panic or print a backtrace hint.
//!
//! Scene cases are written to a temporary folder as `<case>.toml`, derived from the text of
//! `scenes/default.toml` with its URDF paths made absolute; URDF cases are `<case>.urdf`, derived
//! from `assets/ur5/ur5.urdf` and given with `--set robot.urdf=...`.

mod camera;
mod case;
mod cli;
mod run;
mod runs;
mod scene;
mod urdf;

use serde_json::Value;

use case::{Case, SceneText, default_scene_text, failing_case, scratch};
use run::{check, run_all, run_case};

/// Every bad input, grouped as in the issue.
fn catalogue() -> Vec<Case> {
    [
        scene::syntax_keys_and_types(),
        scene::missing_keys_and_bad_numbers(),
        scene::layout_and_tasks(),
        scene::physics(),
        runs::faults(),
        urdf::files_and_elements(),
        urdf::links_and_limits(),
        cli::command_line(),
        runs::failing(),
        camera::cameras(),
        camera::rules(),
        camera::unseen(),
    ]
    .into_iter()
    .flatten()
    .collect()
}

#[test]
fn the_catalogue_has_at_least_30_distinct_cases() {
    let cases = catalogue();
    assert!(cases.len() >= 30, "{} cases", cases.len());
    let mut names: Vec<&str> = cases.iter().map(|c| c.name).collect();
    names.sort_unstable();
    names.dedup();
    assert_eq!(names.len(), cases.len(), "case names are unique");
}

#[test]
fn every_input_that_cannot_run_exits_2_with_one_line_naming_file_and_key() {
    let cases: Vec<Case> = catalogue().into_iter().filter(|c| c.code == 2).collect();
    run_all("exit-2", &cases);
}

#[test]
fn every_mission_that_runs_and_fails_exits_1_with_its_failure_kind() {
    let cases: Vec<Case> = catalogue().into_iter().filter(|c| c.code == 1).collect();
    assert!(cases.len() >= 4);
    run_all("exit-1", &cases);
}

#[test]
fn syntax_errors_name_line_and_column() {
    // (case, the start of the line the parser stops on, the 1-based column there)
    let expected = [
        // The array is still open at the next line's key, where a comma was expected.
        ("syntax-unclosed-array", "base_yaw_rad = 0.0", 1),
        ("syntax-duplicate-key", "force_n = 30.0", 1),
        ("syntax-bare-string", "tcp_link = rg2_tcp", 12),
    ];
    let dir = scratch("syntax");
    let cases = catalogue();
    for (name, line_start, column) in expected {
        let case = cases.iter().find(|c| c.name == name).expect("case");
        let SceneText::Edited(edit) = &case.scene else {
            panic!("{name} writes a scene");
        };
        let text = edit(default_scene_text());
        let line = 1 + text
            .lines()
            .position(|l| l.starts_with(line_start))
            .expect("the line");
        let run = run_case(case, &dir);
        let position = format!("{name}.toml:{line}:{column}: TOML syntax error: ");
        assert!(
            run.stderr.contains(&position),
            "expected {position:?} in {}",
            run.stderr
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_unstable_simulation_stops_within_a_few_steps_naming_the_step_and_the_body() {
    // Gravity of 100 g pointing up (the scene's bound) throws the cubes off their table
    // faster than any body of the cell may move (20 m/s): the run stops as could-not-run,
    // before any report, naming the step and the body.
    let case = catalogue()
        .into_iter()
        .find(|c| c.name == "unstable-simulation")
        .expect("case");
    let dir = scratch("unstable");
    let run = run_case(&case, &dir);
    let _ = std::fs::remove_dir_all(&dir);
    assert!(check(&case, &run).is_empty(), "{}", run.stderr);
    let first = run.stderr.lines().next().unwrap_or("");
    let step: u64 = first
        .split("unstable at step ")
        .nth(1)
        .and_then(|rest| rest.split(':').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no step in {first:?}"));
    assert!((1..=10).contains(&step), "{first}");
    let speed: f64 = first
        .rsplit(": ")
        .next()
        .and_then(|rest| rest.strip_suffix(" m/s"))
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no speed in {first:?}"));
    assert!(speed > 20.0 && speed < 100.0, "{first}");
}

#[test]
fn time_budgets_end_the_mission_in_one_timeout_failure_without_hanging() {
    let dir = scratch("budgets");
    let dt_s = 1.0 / 240.0;
    let settle_s = 2.0;
    // (case, budget, detail, the longest the mission may then run in simulated time)
    let budgets = [
        (
            failing_case(
                "task-budget",
                &["--set", "limits.task_timeout_s=1"],
                "timeout",
            ),
            1.0,
            "the task exceeded 1",
            1.0 + settle_s + 2.0 * dt_s,
        ),
        (
            failing_case(
                "mission-budget",
                &["--set", "limits.mission_timeout_s=2"],
                "timeout",
            ),
            2.0,
            "the mission exceeded 2",
            2.0 + 2.0 * dt_s,
        ),
    ];
    for (case, budget, detail, longest_s) in budgets {
        let set = case.args[1];
        let run = run_case(&case, &dir);
        let wrong = check(&case, &run);
        assert!(wrong.is_empty(), "{set}: {wrong:?}\n{}", run.stderr);
        let report = run.report.expect("report");
        let mission = &report["missions"][0];
        let timeouts: Vec<&Value> = mission["failures"]
            .as_array()
            .expect("failures")
            .iter()
            .filter(|f| f["kind"] == "timeout")
            .collect();
        assert_eq!(timeouts.len(), 1, "{set}: {timeouts:?}");
        let at = timeouts[0]["time_s"].as_f64().expect("time");
        assert!(
            at >= budget && at <= budget + 2.0 * dt_s,
            "{set}: timed out at {at} s"
        );
        assert!(
            timeouts[0]["detail"]
                .as_str()
                .is_some_and(|d| d.contains(detail)),
            "{set}: {}",
            timeouts[0]
        );
        let sim = mission["sim_time_s"].as_f64().expect("sim time");
        assert!(sim <= longest_s, "{set}: the mission ran {sim} s");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
