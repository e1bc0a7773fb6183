//! Running a case through the `mission` binary and checking what it produced.

use std::path::Path;
use std::process::Command;

use serde_json::Value;

use super::case::{Case, SceneText, default_scene_text, repo, scratch, ur5_text};

/// What one run of the binary produced.
pub struct Run {
    pub code: i32,
    pub stdout: String,
    pub stderr: String,
    pub report: Option<Value>,
}

pub fn run_case(case: &Case, dir: &Path) -> Run {
    let scene_file = dir.join(format!("{}.toml", case.name));
    let urdf_file = dir.join(format!("{}.urdf", case.name));
    let report = dir.join(format!("{}.report.json", case.name));
    let _ = std::fs::remove_file(&report);
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_mission"));
    cmd.current_dir(repo())
        .env_remove("RUST_LOG")
        .arg("--quiet");
    if let SceneText::Edited(edit) = &case.scene {
        std::fs::write(&scene_file, edit(default_scene_text())).expect("write scene");
        cmd.arg("--scene").arg(&scene_file);
    }
    if let Some(edit) = case.urdf {
        let text = edit(ur5_text());
        assert_ne!(
            text,
            ur5_text(),
            "{}: the case must change the URDF",
            case.name
        );
        std::fs::write(&urdf_file, text).expect("write urdf");
        cmd.arg("--set")
            .arg(format!("robot.urdf={:?}", urdf_file.display().to_string()));
    }
    cmd.args(case.args).arg("--report").arg(&report);
    let out = cmd.output().expect("mission runs");
    Run {
        code: out.status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
        report: std::fs::read_to_string(&report)
            .ok()
            .and_then(|s| serde_json::from_str(&s).ok()),
    }
}

/// Everything wrong with one case's run (empty: as expected).
pub fn check(case: &Case, run: &Run) -> Vec<String> {
    let mut wrong = Vec::new();
    if run.code != case.code {
        wrong.push(format!("exit {} (expected {})", run.code, case.code));
    }
    for bad in ["panicked", "RUST_BACKTRACE"] {
        if run.stderr.contains(bad) {
            wrong.push(format!("stderr contains {bad:?}"));
        }
    }
    let lines: Vec<&str> = run.stderr.lines().collect();
    match case.code {
        2 => {
            if !run.stdout.is_empty() {
                wrong.push(format!("stdout is not empty: {:?}", run.stdout));
            }
            if run.report.is_some() {
                wrong.push("a report was written for a run that could not happen".into());
            }
            let scene_name = format!("{}.toml", case.name);
            let urdf_name = format!("{}.urdf", case.name);
            let needles: Vec<String> = case
                .needles
                .iter()
                .map(|n| {
                    n.replace("{scene}", &scene_name)
                        .replace("{urdf}", &urdf_name)
                })
                .collect();
            if case.usage_error {
                // clap's own message: the first line names the argument.
                if !lines
                    .first()
                    .is_some_and(|l| needles.iter().all(|n| l.contains(n.as_str())))
                {
                    wrong.push(format!(
                        "the first stderr line does not contain {needles:?}"
                    ));
                }
            } else {
                if lines.len() != 1 {
                    wrong.push(format!("{} stderr lines (expected one)", lines.len()));
                }
                if !lines
                    .iter()
                    .any(|l| needles.iter().all(|n| l.contains(n.as_str())))
                {
                    wrong.push(format!("no stderr line contains all of {needles:?}"));
                }
                if let Some(l) = lines.iter().find(|l| !l.starts_with("mission: ")) {
                    wrong.push(format!("a line without the program's name: {l:?}"));
                }
            }
        }
        _ => {
            if !run.stdout.trim_end().ends_with("FAIL") {
                wrong.push(format!("stdout does not end in FAIL: {:?}", run.stdout));
            }
            match &run.report {
                None => wrong.push("no report".into()),
                Some(report) => {
                    let first = &report["missions"][0]["failures"][0];
                    if Some(first["kind"].as_str().unwrap_or("")) != case.kind {
                        wrong.push(format!("first failure {first} (expected {:?})", case.kind));
                    }
                    if case.kind == Some("ik_unreachable") && first["time_s"].as_f64() != Some(0.0)
                    {
                        wrong.push(format!("{first}: not found before moving"));
                    }
                    if report["verdict"] != "fail" {
                        wrong.push(format!("verdict {}", report["verdict"]));
                    }
                }
            }
        }
    }
    wrong
}

pub fn run_all(test: &str, cases: &[Case]) {
    let dir = scratch(test);
    let mut failures = Vec::new();
    for case in cases {
        let run = run_case(case, &dir);
        let wrong = check(case, &run);
        if !wrong.is_empty() {
            failures.push(format!(
                "{}:\n    {}\n    stderr: {}",
                case.name,
                wrong.join("\n    "),
                run.stderr.trim_end().replace('\n', "\n            ")
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} cases are wrong:\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n")
    );
    let _ = std::fs::remove_dir_all(&dir);
}
