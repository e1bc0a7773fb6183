//! Unit tests of loading, every validation rule and the overrides, on an inline scene shaped
//! like `scenes/default.toml` (with stand-in URDFs from `tests/data`).

use std::path::{Path, PathBuf};

use super::*;

mod layout;
mod loading;
mod missions;
mod overriding;
mod ranges;
mod syntax;

/// A valid scene: the seed's cell, with the stub URDF next to the (virtual) scene file.
const BASE: &str = r#"
[robot]
urdf = "stub.urdf"
base_position_m = [0.0, 0.0, 0.70]
home_q_rad = [1.5707963267948966, -1.5707963267948966, 1.5707963267948966, -1.5707963267948966, -1.5707963267948966, 0.0]

[gripper]
urdf = "stub.urdf"

[tables.center]
center_m = [0.0, 0.0]
[tables.front]
center_m = [0.0, 0.5]
[tables.left]
center_m = [-0.5, 0.0]
[tables.right]
center_m = [0.5, 0.0]

[cubes.red]
position_m = [-0.10, 0.50, 0.725]
[cubes.blue]
position_m = [0.0, 0.50, 0.725]
[cubes.green]
position_m = [0.10, 0.50, 0.725]

[[missions]]
name = "segregation"
tasks = [
  { cube = "red", table = "left" },
  { cube = "green", table = "right" },
  { cube = "blue", table = "front", at_m = [0.0, 0.0] },
]

[[missions]]
name = "stacking"
tasks = [
  { cube = "red", table = "left" },
  { cube = "blue", on = "red" },
  { cube = "green", on = "blue" },
]
"#;

fn data_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data")
}

fn origin() -> PathBuf {
    data_dir().join("unit.toml")
}

fn load(text: &str, sets: &[&str]) -> Result<ValidScene, SceneError> {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Scene::from_toml_str(text, &origin(), &sets)
}

/// The problems of a scene that must be invalid.
fn problems(text: &str, sets: &[&str]) -> Vec<Problem> {
    match load(text, sets) {
        Ok(_) => panic!("expected problems, the scene loaded (sets: {sets:?})"),
        Err(SceneError::Problems { file, problems }) => {
            assert_eq!(file, origin());
            assert!(!problems.is_empty());
            problems
        }
        Err(other) => panic!("expected Problems, got {other}"),
    }
}

/// The problems of BASE with these overrides.
fn with_sets(sets: &[&str]) -> Vec<Problem> {
    problems(BASE, sets)
}

/// Asserts some problem is at `path` with a message containing `fragment`.
#[track_caller]
fn has(problems: &[Problem], path: &str, fragment: &str) {
    assert!(
        problems
            .iter()
            .any(|p| p.path == path && p.message.contains(fragment)),
        "no problem at {path} containing {fragment:?} in:\n{}",
        render(problems)
    );
}

fn render(problems: &[Problem]) -> String {
    problems
        .iter()
        .map(|p| format!("  {p}\n"))
        .collect::<String>()
}

fn ok(text: &str, sets: &[&str]) -> ValidScene {
    match load(text, sets) {
        Ok(scene) => scene,
        Err(e) => panic!("expected the scene to load, got:\n{e}"),
    }
}
