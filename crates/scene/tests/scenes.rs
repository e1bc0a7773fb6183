//! The repository's scene files: every `scenes/*.toml` is valid and each says what the issues
//! asked for; the bad scenes in `tests/data/bad/` fail with exactly their intended problems.

use std::path::{Path, PathBuf};

use scene::{Place, Problem, Scene, SceneError, ValidScene};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn stub_urdf() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/stub.urdf")
}

/// Overrides that point both URDFs at the stub, to check a scene apart from its assets.
fn stub_sets() -> Vec<String> {
    let stub = stub_urdf().display().to_string();
    vec![
        format!("robot.urdf={stub:?}"),
        format!("gripper.urdf={stub:?}"),
    ]
}

fn repo_scenes() -> Vec<PathBuf> {
    let dir = repo().join("scenes");
    let mut scenes: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("cannot list {}: {e}", dir.display()))
        .filter_map(|entry| entry.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    scenes.sort();
    assert!(
        scenes.len() >= 3,
        "expected the scenes in {}",
        dir.display()
    );
    scenes
}

fn load_with_stubs(name: &str) -> ValidScene {
    let path = repo().join("scenes").join(name);
    Scene::load(&path, &stub_sets()).unwrap_or_else(|e| panic!("{e}"))
}

fn is_missing_asset(p: &Problem) -> bool {
    (p.path == "robot.urdf" || p.path == "gripper.urdf") && p.message.starts_with("file not found")
}

#[test]
fn every_repo_scene_is_valid_apart_from_missing_assets() {
    for path in repo_scenes() {
        match Scene::load(&path, &[]) {
            Ok(_) => {}
            Err(SceneError::Problems { problems, .. }) => {
                let other: Vec<String> = problems
                    .iter()
                    .filter(|p| !is_missing_asset(p))
                    .map(|p| p.to_string())
                    .collect();
                assert!(
                    other.is_empty(),
                    "{}:\n{}",
                    path.display(),
                    other.join("\n")
                );
            }
            Err(e) => panic!("{e}"),
        }
    }
}

/// Fails while `assets/ur5/ur5.urdf` or `assets/rg2/rg2.urdf` does not exist.
#[test]
fn every_repo_scene_loads_with_its_assets() {
    for path in repo_scenes() {
        if let Err(e) = Scene::load(&path, &[]) {
            panic!("{e}");
        }
    }
}

#[test]
fn every_repo_scene_starts_with_a_comment_saying_what_it_shows() {
    for path in repo_scenes() {
        let text = std::fs::read_to_string(&path).unwrap_or_default();
        assert!(
            text.starts_with("# "),
            "{} has no leading comment",
            path.display()
        );
    }
}

#[test]
fn every_repo_scene_round_trips_through_its_resolved_toml() {
    for path in repo_scenes() {
        let scene = Scene::load(&path, &stub_sets()).unwrap_or_else(|e| panic!("{e}"));
        let text = scene.to_toml_string();
        let again =
            Scene::from_toml_str(&text, &path, &[]).unwrap_or_else(|e| panic!("{e}\n{text}"));
        assert_eq!(again.physics, scene.physics);
        assert_eq!(
            Scene {
                source: None,
                ..again.into_scene()
            },
            Scene {
                source: None,
                ..scene.into_scene()
            }
        );
    }
}

#[test]
fn the_default_scene_is_the_seed_cell() {
    let text = std::fs::read_to_string(repo().join("scenes/default.toml")).unwrap_or_default();
    assert!(text.contains("urdf = \"../assets/ur5/ur5.urdf\""));
    assert!(text.contains("urdf = \"../assets/rg2/rg2.urdf\""));
    // Without overrides the URDFs resolve against scenes/, to absolute paths (the assets are
    // in the repository, so the scene as written must load).
    let as_written =
        Scene::load(&repo().join("scenes/default.toml"), &[]).unwrap_or_else(|e| panic!("{e}"));
    let urdf = &as_written.robot.urdf;
    assert!(
        urdf.is_absolute() && urdf.ends_with("assets/ur5/ur5.urdf"),
        "{}",
        urdf.display()
    );
    assert!(
        !urdf
            .components()
            .any(|c| c == std::path::Component::ParentDir),
        "{}",
        urdf.display()
    );

    let scene = load_with_stubs("default.toml");

    assert_eq!(scene.robot.base_position_m, [0.0, 0.0, 0.70]);
    assert_eq!(scene.robot.base_yaw_rad, 0.0);
    let h = std::f64::consts::FRAC_PI_2;
    assert_eq!(scene.robot.home_q_rad, [h, -h, h, -h, -h, 0.0]);
    assert_eq!(
        (
            scene.gripper.force_n,
            scene.gripper.speed_m_s,
            scene.gripper.pad_friction
        ),
        (20.0, 0.05, 0.8)
    );
    assert_eq!(scene.physics.dt_s, 1.0 / 120.0);

    let tables: Vec<(&str, [f64; 2])> = scene
        .tables
        .iter()
        .map(|(n, t)| (n.as_str(), t.center_m))
        .collect();
    assert_eq!(
        tables,
        [
            ("center", [0.0, 0.0]),
            ("front", [0.0, 0.5]),
            ("left", [-0.5, 0.0]),
            ("right", [0.5, 0.0])
        ]
    );
    for t in scene.tables.values() {
        assert_eq!((t.top_z_m, t.size_m), (0.70, [0.4, 0.4]));
    }
    let cubes: Vec<(&str, [f64; 3])> = scene
        .cubes
        .iter()
        .map(|(n, c)| (n.as_str(), c.position_m))
        .collect();
    assert_eq!(
        cubes,
        [
            ("blue", [0.0, 0.50, 0.725]),
            ("green", [0.10, 0.50, 0.725]),
            ("red", [-0.10, 0.50, 0.725])
        ]
    );
    for c in scene.cubes.values() {
        assert_eq!((c.size_m, c.mass_kg, c.friction), (0.05, 0.1, 0.5));
    }

    let missions: Vec<(&str, Vec<String>)> = scene
        .missions
        .iter()
        .map(|m| (m.name.as_str(), m.tasks.iter().map(describe).collect()))
        .collect();
    assert_eq!(
        missions,
        [
            (
                "segregation",
                vec![
                    "red -> table left [0, 0]".to_string(),
                    "green -> table right [0, 0]".to_string(),
                    "blue -> table front [0, 0]".to_string()
                ]
            ),
            (
                "stacking",
                vec![
                    "red -> table left [0, 0]".to_string(),
                    "blue -> on red".to_string(),
                    "green -> on blue".to_string()
                ]
            ),
        ]
    );
    for task in scene.missions.iter().flat_map(|m| &m.tasks) {
        assert_eq!((task.release_height_m, task.offset_m), (0.0, [0.0, 0.0]));
    }
}

fn describe(task: &scene::Task) -> String {
    match &task.place {
        Place::Table { table, at_m } => {
            format!("{} -> table {table} [{}, {}]", task.cube, at_m[0], at_m[1])
        }
        Place::OnCube { on } => format!("{} -> on {on}", task.cube),
    }
}

#[test]
fn the_variants_share_the_default_cell() {
    let default = load_with_stubs("default.toml");
    for name in ["stack-offset.toml", "stack-drop.toml"] {
        let variant = load_with_stubs(name);
        assert_eq!(
            Scene {
                missions: Vec::new(),
                source: None,
                ..variant.into_scene()
            },
            Scene {
                missions: Vec::new(),
                source: None,
                ..default.clone().into_scene()
            },
            "{name}"
        );
    }
}

#[test]
fn stack_offset_misplaces_only_the_top_cube() {
    let scene = load_with_stubs("stack-offset.toml");
    assert_eq!(scene.missions.len(), 1);
    let stacking = &scene.missions[0];
    assert_eq!(stacking.name, "stacking");
    let offsets: Vec<[f64; 2]> = stacking.tasks.iter().map(|t| t.offset_m).collect();
    assert_eq!(offsets, [[0.0, 0.0], [0.0, 0.0], [0.03, 0.0]]);
    assert_eq!(stacking.tasks[2].place, Place::OnCube { on: "blue".into() });
}

#[test]
fn stack_drop_releases_every_cube_15_cm_up() {
    let scene = load_with_stubs("stack-drop.toml");
    assert_eq!(scene.missions.len(), 1);
    let heights: Vec<f64> = scene.missions[0]
        .tasks
        .iter()
        .map(|t| t.release_height_m)
        .collect();
    assert_eq!(heights, [0.15, 0.15, 0.15]);
    let default = load_with_stubs("default.toml");
    let places = |s: &Scene, m: usize| -> Vec<Place> {
        s.missions[m]
            .tasks
            .iter()
            .map(|t| t.place.clone())
            .collect()
    };
    assert_eq!(places(&scene, 0), places(&default, 1));
}

fn bad(name: &str) -> (PathBuf, Vec<Problem>) {
    let path = repo().join("tests/data/bad").join(name);
    match Scene::load(&path, &[]) {
        Err(SceneError::Problems { file, problems }) => {
            assert_eq!(file, path);
            (path, problems)
        }
        other => panic!("{name}: expected problems, got {other:?}"),
    }
}

#[test]
fn the_unknown_key_scene_reports_each_misspelt_key_and_nothing_else() {
    let (_, problems) = bad("unknown-key.toml");
    let shown: Vec<String> = problems.iter().map(|p| p.to_string()).collect();
    assert_eq!(
        shown,
        [
            "gripper.force: unknown key (did you mean `force_n`?)",
            "cubes.red.mass: unknown key (did you mean `mass_kg`?)",
            "missions[0].tasks[0]: needs a place: `table = \"NAME\"` or `on = \"CUBE\"`",
            "missions[0].tasks[0].tabel: unknown key (did you mean `table`?)",
        ]
    );
}

#[test]
fn the_negative_mass_scene_reports_every_problem_at_once() {
    let (path, problems) = bad("negative-mass.toml");
    let shown: Vec<String> = problems.iter().map(|p| p.to_string()).collect();
    assert_eq!(shown.len(), 3, "{shown:#?}");
    assert!(shown.contains(&"cubes.red.mass_kg: must be positive, got -0.1".to_string()));
    assert!(shown.contains(&"cubes.blue.size_m: must be positive, got 0.0".to_string()));
    assert!(
        shown.iter().any(
            |s| s.starts_with("cubes.green.position_m: the cube's bottom (z = 0.71")
                && s.contains("above the top of table front")
        ),
        "{shown:#?}"
    );
    let err = SceneError::Problems {
        file: path.clone(),
        problems,
    };
    for line in err.to_string().lines() {
        assert!(
            line.starts_with(&format!("{}: cubes.", path.display())),
            "{line}"
        );
    }
}

#[test]
fn the_syntax_error_scene_gives_line_and_column() {
    let path = repo().join("tests/data/bad/syntax-error.toml");
    match Scene::load(&path, &[]) {
        Err(SceneError::Syntax {
            file, line, column, ..
        }) => {
            assert_eq!(file, path);
            assert_eq!((line, column), (5, 34));
        }
        other => panic!("expected a syntax error, got {other:?}"),
    }
}

fn wrist_camera(sets: &[&str]) -> Result<scene::ValidScene, scene::SceneError> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/default.toml");
    let mut all = vec!["cameras.hand.mount=\"wrist\"".to_string()];
    all.extend(sets.iter().map(|s| s.to_string()));
    scene::Scene::load(&path, &all)
}

#[test]
fn a_wrist_camera_is_unturned_by_default_and_takes_a_finite_rpy() {
    let scene = wrist_camera(&[]).expect("the scene loads");
    assert_eq!(scene.cameras["hand"].rpy_rad, [0.0; 3]);
    let scene = wrist_camera(&["cameras.hand.rpy_rad=[0.1, -1.5707963267948966, 3.0]"])
        .expect("the scene loads");
    assert_eq!(
        scene.cameras["hand"].rpy_rad,
        [0.1, -std::f64::consts::FRAC_PI_2, 3.0]
    );
    for (value, index, shown) in [("nan", 0, "nan"), ("inf", 1, "inf"), ("-inf", 2, "-inf")] {
        let mut rpy = ["0.0"; 3];
        rpy[index] = value;
        let set = format!("cameras.hand.rpy_rad=[{}]", rpy.join(", "));
        let Err(scene::SceneError::Problems { problems, .. }) = wrist_camera(&[&set]) else {
            panic!("{set} was accepted");
        };
        let path = format!("cameras.hand.rpy_rad[{index}]");
        assert!(
            problems.iter().any(|p| p.path == path
                && p.message
                    .contains(&format!("must be a finite number, got {shown}"))),
            "{set}: {problems:?}"
        );
    }
    let Err(scene::SceneError::Problems { problems, .. }) =
        wrist_camera(&["cameras.hand.rpy_rad=[0.0, 0.0]"])
    else {
        panic!("two angles were accepted");
    };
    assert!(
        problems
            .iter()
            .any(|p| p.path.starts_with("cameras.hand.rpy_rad")),
        "{problems:?}"
    );
}
