//! Other Universal Robots arms drop in: the official ROS 2 descriptions of the UR5, UR10e and
//! UR3 (in `../shared/third_party`, beside the checkout, never copied into the project) run the
//! seed's missions with `robot.model` choosing the controller's DH model, and a URDF that is
//! not the arm `robot.model` names is refused at load, naming both.
//!
//! Without `../shared` these tests say so and skip; `.ci/run` requires it.

use crate::common;
use common::{repo, third_party};

use std::process::Command;

use cellrun::{RunError, run_scene};
use runner::Verdict;
use scene::{Scene, ValidScene};

fn default_with(sets: &[String]) -> ValidScene {
    Scene::load(&repo().join("scenes/default.toml"), sets).expect("the scene loads")
}

fn assert_passes(scene: &ValidScene) {
    let report = run_scene(scene, 0).expect("it runs");
    for m in &report.missions {
        assert_eq!(
            m.verdict,
            Verdict::Pass,
            "mission {}: {:?}",
            m.name,
            m.failures
        );
    }
    for m in &report.missions {
        for c in &m.cubes {
            assert!(c.error_xy_m < 2e-3, "{} {}: {c:?}", m.name, c.name);
        }
    }
}

#[test]
fn the_official_ur5_runs_the_default_missions() {
    let Some(urdf) = third_party("ur5_ros2/ur5.urdf") else {
        return;
    };
    assert_passes(&default_with(&[format!(
        "robot.urdf={:?}",
        urdf.display().to_string()
    )]));
}

#[test]
fn the_official_ur10e_runs_the_default_missions() {
    let Some(urdf) = third_party("ur10e_ros2/ur10e.urdf") else {
        return;
    };
    assert_passes(&default_with(&[
        format!("robot.urdf={:?}", urdf.display().to_string()),
        "robot.model=\"ur10e\"".into(),
    ]));
}

#[test]
fn the_official_ur3_runs_the_cell_scaled_to_its_reach() {
    if third_party("ur3_ros2/ur3.urdf").is_none() {
        return;
    }
    let scene = Scene::load(&repo().join("tests/data/ur3-cell.toml"), &[]).expect("it loads");
    assert_eq!(scene.robot.model, "ur3");
    assert_passes(&scene);
}

#[test]
fn a_urdf_that_is_not_the_named_arm_is_refused_naming_both() {
    let Some(urdf) = third_party("ur10e_ros2/ur10e.urdf") else {
        return;
    };
    // In the library: a typed error with the numbers.
    let scene = default_with(&[format!("robot.urdf={:?}", urdf.display().to_string())]);
    match run_scene(&scene, 0) {
        Err(RunError::ModelMismatch(m)) => {
            assert_eq!(m.model, "ur5");
            assert!(m.mismatch_mm > 100.0, "{} mm", m.mismatch_mm);
            assert_eq!(m.matches, Some("ur10e"));
        }
        other => panic!("expected a model mismatch, got {other:?}"),
    }
    // On the command line: exit 2, one line naming the key, both models and the file.
    let out = Command::new(env!("CARGO_BIN_EXE_mission"))
        .arg("--set")
        .arg(format!("robot.urdf={:?}", urdf.display().to_string()))
        .arg("--set")
        .arg("robot.model=\"ur3\"")
        .output()
        .expect("mission runs");
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    let line = err.lines().last().unwrap_or_default();
    for part in [
        "robot.model",
        "ur3 DH model",
        "ur10e.urdf",
        "robot.model = \"ur10e\"",
    ] {
        assert!(line.contains(part), "{part:?} missing from: {line}");
    }
}

#[test]
fn an_unknown_model_is_a_scene_error_with_a_suggestion() {
    let path = repo().join("scenes/default.toml");
    let err = Scene::load(&path, &["robot.model=\"ur5f\"".into()]).expect_err("refused");
    let text = err.to_string();
    assert!(text.contains("robot.model"), "{text}");
    assert!(text.contains("did you mean `ur5`?"), "{text}");
}
