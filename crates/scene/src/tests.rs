//! Unit tests of loading, every validation rule and the overrides, on an inline scene shaped
//! like `scenes/default.toml` (with stand-in URDFs from `tests/data`).

use std::path::{Path, PathBuf};

use super::*;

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

// ---- loading and defaults -------------------------------------------------------------

#[test]
fn base_scene_loads_with_documented_defaults() {
    let scene = ok(BASE, &[]);
    assert_eq!(scene.physics, Physics::default());
    assert_eq!(scene.physics.dt_s, 1.0 / 120.0);
    assert_eq!(scene.physics.solver_iterations, 8);
    assert_eq!(scene.physics.contact_natural_frequency_hz, 120.0);
    assert_eq!(scene.physics.contact_damping_ratio, 5.0);
    assert_eq!(scene.physics.gravity_m_s2, [0.0, 0.0, -9.81]);
    assert_eq!(scene.robot.joint_stiffness_nm_rad, 1e4);
    assert_eq!(scene.robot.joint_damping_nms_rad, 2.0 * 1e5_f64.sqrt());
    assert_eq!(scene.robot.flange_link, "tool0");
    assert_eq!(scene.gripper.force_n, 20.0);
    assert_eq!(scene.gripper.speed_m_s, 0.05);
    assert_eq!(scene.gripper.pad_friction, 0.8);
    assert_eq!(scene.gripper.open_width_m, 0.08);
    assert_eq!(scene.gripper.tcp_link, "rg2_tcp");
    assert_eq!(scene.gripper.tcp_offset_m, [0.0; 3]);
    assert!(scene.gripper.pad_links.is_empty());
    assert_eq!(scene.motion, Motion::default());
    assert_eq!(scene.limits, Limits::default());
    assert_eq!(scene.verdict, VerdictRules::default());
    assert_eq!(scene.perception, Perception::default());
    assert_eq!(scene.perturb, Perturb::default());
    assert_eq!(scene.tables["left"].top_z_m, 0.70);
    assert_eq!(scene.tables["left"].size_m, [0.4, 0.4]);
    assert_eq!(scene.tables["left"].friction, 0.5);
    let red = &scene.cubes["red"];
    assert_eq!((red.size_m, red.mass_kg, red.friction), (0.05, 0.1, 0.5));
    assert_eq!(red.color_rgb, Cube::default_color_rgb("red"));
    assert_ne!(red.color_rgb, scene.cubes["blue"].color_rgb);
    assert_eq!(scene.missions.len(), 2);
    assert_eq!(
        scene.missions[0].tasks[2],
        Task {
            cube: "blue".into(),
            place: Place::Table {
                table: "front".into(),
                at_m: [0.0, 0.0]
            },
            release_height_m: 0.0,
            offset_m: [0.0, 0.0],
        }
    );
    assert_eq!(
        scene.missions[1].tasks[1].place,
        Place::OnCube { on: "red".into() }
    );
    assert_eq!(scene.source.as_deref(), Some(origin().as_path()));
}

#[test]
fn relative_paths_resolve_against_the_scene_folder() {
    let scene = ok(BASE, &[]);
    assert_eq!(scene.robot.urdf, data_dir().join("stub.urdf"));
    assert!(scene.robot.urdf.is_absolute());
    // `..` is removed: tests/data/../data/stub.urdf is tests/data/stub.urdf.
    let scene = ok(BASE, &["gripper.urdf=\"../data/./stub.urdf\""]);
    assert_eq!(scene.gripper.urdf, data_dir().join("stub.urdf"));
    // An absolute path is kept.
    let absolute = data_dir().join("stub.urdf");
    let set = format!("robot.urdf={:?}", absolute.display().to_string());
    let scene = ok(BASE, &[set.as_str()]);
    assert_eq!(scene.robot.urdf, absolute);
}

#[test]
fn relative_is_lexical() {
    let base = Path::new("/a/b");
    assert_eq!(
        relative(base, Path::new("/a/b/c.urdf")),
        PathBuf::from("c.urdf")
    );
    assert_eq!(
        relative(base, Path::new("/a/x/c.urdf")),
        PathBuf::from("../x/c.urdf")
    );
    assert_eq!(relative(base, Path::new("/y")), PathBuf::from("../../y"));
    assert_eq!(
        relative(base, Path::new("rel.urdf")),
        PathBuf::from("rel.urdf")
    );
    assert_eq!(relative(base, Path::new("")), PathBuf::new());
}

#[test]
fn a_scene_written_relative_to_a_folder_loads_from_there_and_names_no_absolute_path() {
    let scene = ok(BASE, &[]);
    let folder = data_dir().join("sub");
    let text = scene.to_toml_string_relative_to(&folder);
    assert!(text.contains("urdf = \"../stub.urdf\""), "{text}");
    let again = Scene::from_toml_str(&text, &folder.join("saved.toml"), &[]);
    assert_eq!(
        again
            .map(|s| (s.robot.urdf.clone(), s.gripper.urdf.clone()))
            .ok(),
        Some((scene.robot.urdf.clone(), scene.gripper.urdf.clone()))
    );
}

#[test]
fn resolve_is_lexical() {
    let base = Path::new("/a/b");
    assert_eq!(
        resolve(base, Path::new("../c/./d")),
        PathBuf::from("/a/c/d")
    );
    assert_eq!(resolve(base, Path::new("/x/../y")), PathBuf::from("/y"));
    assert_eq!(resolve(base, Path::new("")), PathBuf::new());
}

#[test]
fn resolved_scene_round_trips_through_toml() {
    let scene = ok(BASE, &["missions[1].tasks[2].offset_m=[0.03, 0.0]"]);
    let text = scene.to_toml_string();
    assert!(text.starts_with("# Resolved scene, loaded from "), "{text}");
    let again = ok(&text, &[]);
    assert_eq!(again, scene);
}

#[test]
fn damping_follows_an_overridden_stiffness_unless_given() {
    let scene = ok(BASE, &["robot.joint_stiffness_nm_rad=1e3"]);
    assert_eq!(scene.robot.joint_damping_nms_rad, 200.0);
    let scene = ok(
        BASE,
        &[
            "robot.joint_stiffness_nm_rad=1e3",
            "robot.joint_damping_nms_rad=50",
        ],
    );
    assert_eq!(scene.robot.joint_damping_nms_rad, 50.0);
}

#[test]
fn load_reads_a_file_and_names_it_when_it_cannot() {
    let missing = data_dir().join("no-such-scene.toml");
    match Scene::load(&missing, &[]) {
        Err(e @ SceneError::Io { .. }) => {
            let line = e.lines().join("\n");
            assert!(line.contains("no-such-scene.toml"), "{line}");
            assert!(line.contains("cannot read"), "{line}");
        }
        other => panic!("expected Io, got {other:?}"),
    }
}

// ---- syntax, types, unknown and missing keys ---------------------------------------------

#[test]
fn syntax_errors_give_file_line_and_column() {
    let text = "[robot]\nurdf = \"x\"\nbase_position_m = [0.0, 0.0\n";
    match load(text, &[]) {
        Err(e @ SceneError::Syntax { .. }) => {
            let SceneError::Syntax { line, column, .. } = &e else {
                unreachable!()
            };
            // The end of the unclosed array's line.
            assert_eq!((*line, *column), (3, 28), "{e}");
            let shown = e.to_string();
            assert!(
                shown.starts_with(&format!("{}:3:28: ", origin().display())),
                "{shown}"
            );
            assert!(shown.contains("unclosed array"), "{shown}");
        }
        other => panic!("expected Syntax, got {other:?}"),
    }
    match load("a = 1\na = 2\n", &[]) {
        Err(SceneError::Syntax { line, .. }) => assert_eq!(line, 2),
        other => panic!("expected Syntax for a duplicate key, got {other:?}"),
    }
}

#[test]
fn every_unknown_key_is_reported_with_its_path() {
    let text = "[physics]\ndt = 0.01\nwarp = true\n".to_string()
        + &BASE.replace("[gripper]\n", "[gripper]\nforce = 3\n")
        + "\n[extras]\nx = 1\n";
    let text = text.replace(
        "position_m = [-0.10, 0.50, 0.725]",
        "position_m = [-0.10, 0.50, 0.725]\nmass_kgg = 0.2",
    );
    let text = text.replace(
        "{ cube = \"green\", on = \"blue\" }",
        "{ cube = \"green\", on = \"blue\", colour = \"green\" }",
    );
    let p = problems(&text, &[]);
    has(&p, "gripper.force", "unknown key (did you mean `force_n`?)");
    has(&p, "physics.dt", "unknown key");
    has(&p, "physics.warp", "unknown key (expected one of: ");
    has(&p, "extras", "unknown key");
    has(&p, "cubes.red.mass_kgg", "did you mean `mass_kg`?");
    has(&p, "missions[1].tasks[2].colour", "unknown key");
    assert_eq!(p.len(), 6, "{}", render(&p));
}

#[test]
fn keys_are_read_in_their_read_order() {
    // Problems come in the order the keys are read, and an unknown key lists the keys in it:
    // `[physics]` and `[robot]` read theirs in an order of their own, not in field order.
    let p = with_sets(&[
        "physics.dt_s=\"x\"",
        "physics.internal_pgs_iterations=0",
        "physics.solver_iterations=0",
        "robot.model=1",
        "robot.joint_stiffness_nm_rad=\"x\"",
    ]);
    let paths: Vec<&str> = p.iter().map(|p| p.path.as_str()).collect();
    assert_eq!(
        paths,
        [
            "physics.solver_iterations",
            "physics.internal_pgs_iterations",
            "physics.dt_s",
            "robot.joint_stiffness_nm_rad",
            "robot.model",
        ],
        "{}",
        render(&p)
    );
    has(
        &p,
        "physics.internal_pgs_iterations",
        "must be between 1 and 100, got 0",
    );
    has(
        &with_sets(&["physics.warp=1"]),
        "physics.warp",
        "unknown key (expected one of: solver_iterations, internal_pgs_iterations, dt_s, \
         friction_in_bias_pass, prediction_distance_m, pad_friction_anchors, \
         contact_natural_frequency_hz, \
         contact_damping_ratio, gravity_m_s2)",
    );
    has(
        &with_sets(&["robot.warp=1"]),
        "robot.warp",
        "unknown key (expected one of: joint_stiffness_nm_rad, model, urdf, base_position_m, \
         base_yaw_rad, home_q_rad, joint_damping_nms_rad, flange_link, gravity_compensation, \
         payload_feedforward, protective_stop_torque_nm, following_error_rad, following_error_time_s)",
    );
}

#[test]
fn missing_required_keys_are_reported() {
    let p = problems("", &[]);
    for key in ["robot", "gripper", "tables", "cubes", "missions"] {
        has(&p, key, "missing key");
    }
    let text = BASE.replace("base_position_m = [0.0, 0.0, 0.70]\n", "");
    let text = text.replace(
        "[cubes.blue]\nposition_m = [0.0, 0.50, 0.725]\n",
        "[cubes.blue]\n",
    );
    let text = text.replace("name = \"stacking\"\n", "");
    let p = problems(&text, &[]);
    has(&p, "robot.base_position_m", "missing key");
    has(&p, "cubes.blue.position_m", "missing key");
    has(&p, "missions[1].name", "missing key");
    // No follow-on noise from the placeholders (a robot at the origin, a cube in the floor).
    assert_eq!(p.len(), 3, "{}", render(&p));
}

#[test]
fn non_finite_numbers_are_rejected_with_their_path() {
    let text = BASE
        .replace("[gripper]\n", "[gripper]\nforce_n = nan\nspeed_m_s = inf\n")
        .replace("[0.0, 0.50, 0.725]", "[0.0, -inf, 0.725]");
    let p = problems(&text, &[]);
    has(&p, "gripper.force_n", "must be a finite number, got nan");
    has(&p, "gripper.speed_m_s", "must be a finite number, got inf");
    has(
        &p,
        "cubes.blue.position_m[1]",
        "must be a finite number, got -inf",
    );
    let p = with_sets(&["physics.gravity_m_s2=[0, 0, nan]"]);
    has(&p, "physics.gravity_m_s2[2]", "finite");
}

#[test]
fn wrong_types_and_lengths_are_reported() {
    let text = BASE
        .replace("[gripper]\n", "[gripper]\nforce_n = \"strong\"\ntcp_link = 3\n")
        .replace(
            "home_q_rad = [1.5707963267948966, -1.5707963267948966, 1.5707963267948966, -1.5707963267948966, -1.5707963267948966, 0.0]",
            "home_q_rad = [0.0, 0.0, 0.0, 0.0, 0.0]",
        )
        .replace("center_m = [0.5, 0.0]", "center_m = [0.5, 0.0, 0.0]");
    let p = problems(&text, &[]);
    has(
        &p,
        "gripper.force_n",
        "expected a number, got a string \"strong\"",
    );
    has(
        &p,
        "gripper.tcp_link",
        "expected a string, got the integer 3",
    );
    has(&p, "robot.home_q_rad", "expected 6 numbers, got 5");
    has(&p, "tables.right.center_m", "expected 2 numbers, got 3");
    let p = with_sets(&[
        "cubes.red.position_m=0.5",
        "tables=3",
        "missions[0].tasks=\"all\"",
    ]);
    has(
        &p,
        "cubes.red.position_m",
        "expected an array of 3 numbers, got the number 0.5",
    );
    has(&p, "tables", "expected a table, got the integer 3");
    has(&p, "missions[0].tasks", "expected an array of tables");
}

#[test]
fn every_problem_is_reported_at_once() {
    let text = BASE
        .replace("[gripper]\n", "[gripper]\nforce_n = -1\nspeed_m_s = 0\n")
        .replace(
            "[cubes.red]\n",
            "[cubes.red]\nsize_m = -0.05\nmass_kg = 0\n",
        )
        .replace(
            "{ cube = \"red\", table = \"left\" },\n  { cube = \"green\"",
            "{ cube = \"purple\", table = \"left\" },\n  { cube = \"green\"",
        );
    let p = problems(&text, &[]);
    has(&p, "gripper.force_n", "must be positive, got -1.0");
    has(&p, "gripper.speed_m_s", "must be positive, got 0.0");
    has(&p, "cubes.red.size_m", "must be positive, got -0.05");
    has(&p, "cubes.red.mass_kg", "must be positive, got 0.0");
    has(&p, "missions[0].tasks[0].cube", "unknown cube \"purple\"");
    let shown = SceneError::Problems {
        file: origin(),
        problems: p.clone(),
    }
    .to_string();
    let expected = format!(
        "{}: cubes.red.size_m: must be positive, got -0.05",
        origin().display()
    );
    assert!(shown.lines().any(|l| l == expected), "{shown}");
    assert_eq!(shown.lines().count(), p.len());
}

// ---- number ranges -----------------------------------------------------------------------

#[test]
fn physics_ranges() {
    has(
        &with_sets(&["physics.dt_s=0"]),
        "physics.dt_s",
        "must be between 0.0001 and 0.02",
    );
    has(
        &with_sets(&["physics.dt_s=-0.001"]),
        "physics.dt_s",
        "got -0.001",
    );
    has(
        &with_sets(&["physics.dt_s=0.021"]),
        "physics.dt_s",
        "and 0.02, got 0.021",
    );
    ok(BASE, &["physics.dt_s=0.02"]);
    ok(BASE, &["physics.dt_s=0.0001"]);
    // Rounds to zero in the simulator's f32: the clock would never advance.
    has(
        &with_sets(&["physics.dt_s=1e-50"]),
        "physics.dt_s",
        "must be between 0.0001 and 0.02, got 1e-50",
    );
    let p = with_sets(&["physics.solver_iterations=0"]);
    has(
        &p,
        "physics.solver_iterations",
        "must be between 1 and 1000, got 0",
    );
    has(
        &with_sets(&["physics.solver_iterations=-3"]),
        "physics.solver_iterations",
        "got -3",
    );
    let p = with_sets(&["physics.solver_iterations=4.0"]);
    has(
        &p,
        "physics.solver_iterations",
        "expected an integer, got the number 4.0",
    );
    assert_eq!(
        ok(BASE, &["physics.solver_iterations=1"])
            .physics
            .solver_iterations,
        1
    );
    let p = with_sets(&[
        "physics.contact_natural_frequency_hz=0",
        "physics.contact_damping_ratio=-1",
    ]);
    has(
        &p,
        "physics.contact_natural_frequency_hz",
        "must be positive",
    );
    has(&p, "physics.contact_damping_ratio", "must be positive");
}

#[test]
fn numbers_that_would_overflow_the_simulators_f32_are_bounded() {
    // Each of these panicked inside rapier (a NaN joint-motor bound) or hung the run.
    let p = with_sets(&[
        "physics.gravity_m_s2=[1e30, 0, -1e39]",
        "physics.contact_natural_frequency_hz=1e39",
        "physics.contact_damping_ratio=1e30",
        "robot.joint_stiffness_nm_rad=1e39",
        "robot.joint_damping_nms_rad=1e13",
        "limits.task_timeout_s=1e39",
        "limits.mission_timeout_s=3601",
    ]);
    has(
        &p,
        "physics.gravity_m_s2[0]",
        "must be between -1000.0 and 1000.0",
    );
    has(&p, "physics.gravity_m_s2[2]", "got -1e39");
    assert!(!p.iter().any(|q| q.path == "physics.gravity_m_s2[1]"));
    has(
        &p,
        "physics.contact_natural_frequency_hz",
        "must be at most 10000.0",
    );
    has(
        &p,
        "physics.contact_damping_ratio",
        "must be at most 1000.0",
    );
    has(&p, "robot.joint_stiffness_nm_rad", "must be at most");
    has(&p, "robot.joint_damping_nms_rad", "must be at most");
    has(&p, "limits.task_timeout_s", "must be at most 3600.0");
    has(
        &p,
        "limits.mission_timeout_s",
        "must be at most 3600.0, got 3601",
    );
    assert_eq!(p.len(), 8, "{}", render(&p));
    // The bounds themselves are accepted.
    ok(
        BASE,
        &[
            "physics.gravity_m_s2=[-1000, 1000, -1000]",
            "physics.contact_natural_frequency_hz=1e4",
            "physics.contact_damping_ratio=1e3",
            "robot.joint_stiffness_nm_rad=1e12",
            "robot.joint_damping_nms_rad=1e12",
            "limits.task_timeout_s=3600",
            "limits.mission_timeout_s=3600",
        ],
    );
}

#[test]
fn validate_rechecks_a_scene_changed_after_loading() {
    let scene = ok(BASE, &[]);
    assert!(scene.validate().is_ok());
    let mut moved = Scene::clone(&scene);
    moved.cubes.get_mut("blue").expect("blue").position_m[0] = -0.08;
    let e = moved.validate().expect_err("overlap");
    assert_eq!(
        moved.clone().validated().err().map(|v| v.to_string()),
        Some(e.to_string()),
        "validated() refuses it as validate() does"
    );
    assert_eq!(e.problems().len(), 1, "{e}");
    has(e.problems(), "cubes.blue.position_m", "overlaps cube red");
    assert!(
        e.to_string()
            .starts_with(&format!("{}: ", origin().display())),
        "{e}"
    );
    let mut off = scene.into_scene();
    off.cubes.get_mut("red").expect("red").position_m[1] = 0.8;
    off.source = None;
    let e = off.validate().expect_err("off the table");
    has(e.problems(), "cubes.red.position_m", "over no table");
    assert!(e.to_string().starts_with("<scene>: "), "{e}");
    assert!(ValidScene::try_from(off).is_err(), "TryFrom validates too");
}

#[test]
fn a_valid_scene_edited_and_validated_again_is_valid_again() {
    let scene = ok(BASE, &[]);
    let mut edited = scene.clone().into_scene();
    edited.gripper.force_n = 5.0;
    let again = edited.validated().expect("still valid");
    assert_eq!(again.gripper.force_n, 5.0);
    assert_eq!(Scene::from(again.clone()), again.clone().into_scene());
    let back = ValidScene::try_from(again.into_scene()).expect("valid");
    assert_ne!(back, scene, "the edit is kept");
}

#[test]
fn gripper_tcp_offset_and_pad_links() {
    let p = with_sets(&[
        "gripper.tcp_offset_m=[0.0, 1.5, -0.2]",
        "gripper.pad_links=[\"a\", \"b\", \"a\"]",
    ]);
    has(&p, "gripper.tcp_offset_m[1]", "must be between");
    has(&p, "gripper.pad_links[2]", "names link \"a\" twice");
    assert!(!p.iter().any(|p| p.path == "gripper.tcp_offset_m[2]"));
    let p = with_sets(&[
        "gripper.pad_links=[\"a\", 3]",
        "gripper.tcp_offset_m=[0.0, 0.1]",
    ]);
    has(&p, "gripper.pad_links[1]", "expected");
    has(&p, "gripper.tcp_offset_m", "");
    let scene = ok(
        BASE,
        &[
            "gripper.tcp_offset_m=[0.0, 0.0, 0.2117]",
            "gripper.pad_links=[\"left_inner_finger\", \"right_inner_finger\"]",
        ],
    );
    assert_eq!(scene.gripper.tcp_offset_m, [0.0, 0.0, 0.2117]);
    assert_eq!(
        scene.gripper.pad_links,
        ["left_inner_finger", "right_inner_finger"]
    );
}

#[test]
fn robot_gripper_and_motion_ranges() {
    let p = with_sets(&[
        "robot.joint_stiffness_nm_rad=0",
        "robot.joint_damping_nms_rad=-1",
        "gripper.pad_friction=-0.1",
        "gripper.open_width_m=0",
        "motion.joint_speed_rad_s=0",
        "motion.joint_accel_rad_s2=-1",
        "motion.cartesian_speed_m_s=0",
        "motion.approach_height_m=-0.01",
        "motion.carry_clearance_m=-0.01",
    ]);
    has(&p, "robot.joint_stiffness_nm_rad", "must be positive");
    has(&p, "robot.joint_damping_nms_rad", "must not be negative");
    has(&p, "gripper.pad_friction", "must not be negative");
    has(&p, "gripper.open_width_m", "must be positive");
    has(&p, "motion.joint_speed_rad_s", "must be positive");
    has(&p, "motion.joint_accel_rad_s2", "must be positive");
    has(&p, "motion.cartesian_speed_m_s", "must be positive");
    has(&p, "motion.approach_height_m", "must not be negative");
    has(&p, "motion.carry_clearance_m", "must not be negative");
    // Zero damping and zero clearances are allowed.
    ok(
        BASE,
        &[
            "robot.joint_damping_nms_rad=0",
            "motion.approach_height_m=0",
        ],
    );
}

#[test]
fn limits_verdict_perception_and_perturb_ranges() {
    let p = with_sets(&[
        "limits.task_timeout_s=0",
        "limits.mission_timeout_s=-1",
        "verdict.tolerance_xy_m=0",
        "verdict.tolerance_z_m=-1",
        "verdict.tilt_tolerance_deg=90",
        "verdict.settle_s=-1",
        "verdict.rest_speed_m_s=0",
        "verdict.disturb_tolerance_m=0",
        "perception.position_noise_m=-0.001",
        "perception.yaw_noise_rad=-0.1",
        "perturb.position_m=-0.01",
        "perturb.yaw_rad=-0.1",
    ]);
    for path in [
        "limits.task_timeout_s",
        "limits.mission_timeout_s",
        "verdict.tolerance_xy_m",
        "verdict.tolerance_z_m",
        "verdict.rest_speed_m_s",
        "verdict.disturb_tolerance_m",
    ] {
        has(&p, path, "must be positive");
    }
    has(
        &p,
        "verdict.tilt_tolerance_deg",
        "between 0.0 and 90.0 (exclusive), got 90.0",
    );
    for path in [
        "verdict.settle_s",
        "perception.position_noise_m",
        "perception.yaw_noise_rad",
        "perturb.position_m",
        "perturb.yaw_rad",
    ] {
        has(&p, path, "must not be negative");
    }
    assert_eq!(p.len(), 12, "{}", render(&p));
    ok(BASE, &["verdict.settle_s=0", "perturb.position_m=0.01"]);
}

#[test]
fn table_and_cube_ranges() {
    let p = with_sets(&[
        "tables.left.size_m=[0.4, 0.0]",
        "tables.left.friction=-0.5",
        "cubes.red.friction=-0.5",
        "cubes.red.color_rgb=[1.5, 0, 0]",
    ]);
    has(&p, "tables.left.size_m[1]", "must be positive, got 0.0");
    has(&p, "tables.left.friction", "must not be negative");
    has(&p, "cubes.red.friction", "must not be negative");
    has(
        &p,
        "cubes.red.color_rgb[0]",
        "must be between 0.0 and 1.0, got 1.5",
    );
    let p = with_sets(&["tables.right.top_z_m=0"]);
    has(&p, "tables.right.top_z_m", "must be positive");
    assert_eq!(p.len(), 1, "{}", render(&p));
}

#[test]
fn zero_or_negative_mass_or_size_is_rejected() {
    let p = with_sets(&[
        "cubes.red.mass_kg=0",
        "cubes.blue.mass_kg=-0.1",
        "cubes.green.size_m=0",
    ]);
    has(&p, "cubes.red.mass_kg", "must be positive, got 0");
    has(&p, "cubes.blue.mass_kg", "must be positive, got -0.1");
    has(&p, "cubes.green.size_m", "must be positive, got 0");
}

// ---- layout --------------------------------------------------------------------------------

#[test]
fn cubes_must_rest_on_a_table_top() {
    // Floating 1 cm above the front table.
    let p = with_sets(&["cubes.red.position_m=[-0.10, 0.50, 0.735]"]);
    has(&p, "cubes.red.position_m", "is 0.01");
    has(&p, "cubes.red.position_m", "m above the top of table front");
    assert_eq!(p.len(), 1, "{}", render(&p));
    // Sunk 1 cm into it.
    let p = with_sets(&["cubes.red.position_m=[-0.10, 0.50, 0.715]"]);
    has(&p, "cubes.red.position_m", "m below the top of table front");
    // Within the tolerance either way: fine.
    ok(BASE, &["cubes.red.position_m=[-0.10, 0.50, 0.7259]"]);
    ok(BASE, &["cubes.red.position_m=[-0.10, 0.50, 0.7241]"]);
    // Over no table at all (between front and right).
    let p = with_sets(&["cubes.red.position_m=[0.35, 0.35, 0.725]"]);
    has(&p, "cubes.red.position_m", "is over no table");
    // On the floor, under nothing.
    has(
        &with_sets(&["cubes.red.position_m=[1.5, 1.5, 0.025]"]),
        "cubes.red.position_m",
        "over no table",
    );
    // A cube starting on another cube is not resting on a table.
    let p = with_sets(&["cubes.red.position_m=[0.0, 0.50, 0.775]"]);
    has(&p, "cubes.red.position_m", "above the top of table front");
}

#[test]
fn a_cube_cutting_into_a_neighbouring_table_is_reported() {
    // Tables side by side, the right one taller; the cube on the left one hangs over the edge.
    let p = with_sets(&[
        "tables.left.center_m=[-0.4, 0.0]",
        "tables.center.top_z_m=0.75",
        "robot.base_position_m=[0.0, 0.0, 0.75]",
        "cubes.red.position_m=[-0.21, 0.0, 0.725]",
    ]);
    has(
        &p,
        "cubes.red.position_m",
        "the cube is inside table center",
    );
    assert_eq!(p.len(), 1, "{}", render(&p));
}

#[test]
fn cubes_must_not_overlap() {
    let p = with_sets(&["cubes.red.position_m=[-0.03, 0.50, 0.725]"]);
    has(&p, "cubes.blue.position_m", "overlaps cube red");
    assert_eq!(p.len(), 1, "{}", render(&p));
    // Touching is fine.
    ok(BASE, &["cubes.red.position_m=[-0.05, 0.50, 0.725]"]);
    // Yaw is taken into account exactly: 5.5 cm apart is clear when square ...
    ok(BASE, &["cubes.red.position_m=[-0.055, 0.50, 0.725]"]);
    // ... but a cube turned 45 degrees reaches 3.5 cm from its centre.
    let p = with_sets(&[
        "cubes.red.position_m=[-0.055, 0.50, 0.725]",
        "cubes.red.yaw_rad=0.7853981633974483",
    ]);
    has(&p, "cubes.blue.position_m", "overlaps cube red");
}

#[test]
fn tables_must_not_overlap() {
    let p = with_sets(&["tables.left.center_m=[-0.3, 0.0]"]);
    has(&p, "tables.center", "overlaps table left by 0.1");
    // Touching tables are fine.
    ok(BASE, &["tables.left.center_m=[-0.4, 0.0]"]);
}

#[test]
fn the_robot_must_stand_on_a_table_top() {
    let p = with_sets(&["robot.base_position_m=[0.0, 0.0, 0.72]"]);
    has(
        &p,
        "robot.base_position_m",
        "z = 0.72 is not on the top of table center",
    );
    let p = with_sets(&["robot.base_position_m=[0.3, 0.3, 0.70]"]);
    has(&p, "robot.base_position_m", "is over no table");
    ok(BASE, &["robot.base_position_m=[0.05, -0.1, 0.7005]"]);
    // On another table is fine too.
    ok(BASE, &["robot.base_position_m=[0.5, 0.0, 0.70]"]);
}

// ---- missions ---------------------------------------------------------------------------

#[test]
fn tasks_must_name_existing_cubes_and_tables() {
    let p = with_sets(&[
        "missions[0].tasks[0].cube=\"purple\"",
        "missions[0].tasks[1].table=\"back\"",
        "missions[1].tasks[1].on=\"yellow\"",
    ]);
    has(
        &p,
        "missions[0].tasks[0].cube",
        "unknown cube \"purple\" (the scene has: blue, green, red)",
    );
    has(
        &p,
        "missions[0].tasks[1].table",
        "unknown table \"back\" (the scene has: center, front, left, right)",
    );
    has(&p, "missions[1].tasks[1].on", "unknown cube \"yellow\"");
    assert_eq!(p.len(), 3, "{}", render(&p));
}

#[test]
fn a_cube_cannot_be_placed_on_itself() {
    let p = with_sets(&["missions[1].tasks[1].on=\"blue\""]);
    has(
        &p,
        "missions[1].tasks[1].on",
        "cube blue cannot be placed on itself",
    );
}

#[test]
fn a_task_needs_exactly_one_place() {
    let both = BASE.replace(
        "{ cube = \"blue\", on = \"red\" }",
        "{ cube = \"blue\", on = \"red\", table = \"left\" }",
    );
    has(
        &problems(&both, &[]),
        "missions[1].tasks[1]",
        "has both `table` and `on`",
    );
    let neither = BASE.replace("{ cube = \"blue\", on = \"red\" }", "{ cube = \"blue\" }");
    has(
        &problems(&neither, &[]),
        "missions[1].tasks[1]",
        "needs a place",
    );
    let at_on_cube = BASE.replace(
        "{ cube = \"blue\", on = \"red\" }",
        "{ cube = \"blue\", on = \"red\", at_m = [0.0, 0.0] }",
    );
    has(
        &problems(&at_on_cube, &[]),
        "missions[1].tasks[1].at_m",
        "only allowed with `table`",
    );
}

#[test]
fn a_table_target_must_keep_the_cube_on_the_table() {
    let p = with_sets(&["missions[0].tasks[0].at_m=[0.18, 0.0]"]);
    has(
        &p,
        "missions[0].tasks[0].at_m",
        "puts cube red (0.05 m) partly off table left",
    );
    ok(BASE, &["missions[0].tasks[0].at_m=[0.16, -0.16]"]);
}

#[test]
fn release_heights_and_offsets() {
    let p = with_sets(&["missions[1].tasks[2].release_height_m=-0.01"]);
    has(
        &p,
        "missions[1].tasks[2].release_height_m",
        "must not be negative",
    );
    let scene = ok(
        BASE,
        &[
            "missions[1].tasks[2].release_height_m=0.15",
            "missions[1].tasks[2].offset_m=[0.03, 0.0]",
        ],
    );
    let task = &scene.missions[1].tasks[2];
    assert_eq!((task.release_height_m, task.offset_m), (0.15, [0.03, 0.0]));
    let p = with_sets(&["missions[1].tasks[2].offset_m=[0.03]"]);
    has(
        &p,
        "missions[1].tasks[2].offset_m",
        "expected 2 numbers, got 1",
    );
}

#[test]
fn missions_need_unique_names_and_tasks() {
    let p = with_sets(&["missions[1].name=\"segregation\"", "missions[0].tasks=[]"]);
    has(
        &p,
        "missions[1].name",
        "duplicate mission name \"segregation\" (also missions[0])",
    );
    has(&p, "missions[0].tasks", "must list at least one entry");
    has(
        &with_sets(&["missions=[]"]),
        "missions",
        "must list at least one entry",
    );
    has(
        &with_sets(&["missions[0].name=\"\""]),
        "missions[0].name",
        "must not be empty",
    );
    // The same cube twice in one mission is allowed.
    ok(BASE, &["missions[0].tasks[1].cube=\"red\""]);
}

#[test]
fn a_moved_cube_must_fit_in_the_open_gripper() {
    let p = with_sets(&["gripper.open_width_m=0.05"]);
    has(
        &p,
        "cubes.red.size_m",
        "does not fit between the open fingers",
    );
    // Reported once per cube, though red is moved by two missions.
    assert_eq!(p.len(), 3, "{}", render(&p));
}

#[test]
fn missing_urdf_files_are_their_own_problem() {
    let p = with_sets(&["robot.urdf=\"nope/ur5.urdf\"", "gripper.urdf=\".\""]);
    let expected = format!(
        "file not found: {}",
        data_dir().join("nope/ur5.urdf").display()
    );
    has(&p, "robot.urdf", &expected);
    has(&p, "gripper.urdf", "not a file: ");
    assert_eq!(p.len(), 2, "{}", render(&p));
}

// ---- overrides -----------------------------------------------------------------------------

#[test]
fn an_override_sets_an_existing_key() {
    let text = BASE.replace("[gripper]\n", "[gripper]\nforce_n = 20\n");
    let scene = ok(&text, &["gripper.force_n=5"]);
    assert_eq!(scene.gripper.force_n, 5.0);
    let scene = ok(BASE, &["cubes.red.position_m=[-0.12,0.48,0.725]"]);
    assert_eq!(scene.cubes["red"].position_m, [-0.12, 0.48, 0.725]);
}

#[test]
fn an_override_sets_a_defaulted_key_absent_from_the_file() {
    assert!(!BASE.contains("[verdict]"));
    let scene = ok(BASE, &["verdict.settle_s=5", "cubes.blue.mass_kg=0.2"]);
    assert_eq!(scene.verdict.settle_s, 5.0);
    assert_eq!(scene.cubes["blue"].mass_kg, 0.2);
}

#[test]
fn later_overrides_win() {
    let scene = ok(BASE, &["gripper.force_n=5", "gripper.force_n=7.5"]);
    assert_eq!(scene.gripper.force_n, 7.5);
}

#[test]
fn an_override_of_an_unknown_key_is_rejected() {
    let p = with_sets(&["gripper.force=5"]);
    has(
        &p,
        "gripper.force",
        "unknown key (did you mean `force_n`?) (from `--set gripper.force=5`)",
    );
    let p = with_sets(&["warp.speed=9"]);
    has(&p, "warp", "unknown key");
    has(&p, "warp", "(from `--set warp.speed=9`)");
}

#[test]
fn an_override_with_bad_value_syntax_names_the_override() {
    let p = with_sets(&["gripper.force_n=strong", "gripper.speed_m_s=[0.1"]);
    has(
        &p,
        "gripper.force_n",
        "in `--set gripper.force_n=strong`: `strong` is not a TOML value",
    );
    has(&p, "gripper.speed_m_s", "in `--set gripper.speed_m_s=[0.1`");
    let p = with_sets(&["gripper.force_n"]);
    has(&p, "gripper.force_n", "expected KEY=VALUE");
}

#[test]
fn an_override_of_the_wrong_type_is_rejected_like_the_file() {
    let p = with_sets(&["gripper.force_n=\"strong\""]);
    has(
        &p,
        "gripper.force_n",
        "expected a number, got a string \"strong\" (from `--set gripper.force_n=\"strong\"`)",
    );
    let p = with_sets(&["cubes.red.size_m=-0.05"]);
    has(
        &p,
        "cubes.red.size_m",
        "must be positive, got -0.05 (from `--set cubes.red.size_m=-0.05`)",
    );
}

#[test]
fn an_override_naming_a_new_cube_adds_it() {
    // Missing its position: reported, not silently placed at the origin.
    let p = with_sets(&["cubes.rd.mass_kg=0.2"]);
    has(&p, "cubes.rd.position_m", "missing key");
    let scene = ok(BASE, &["cubes.yellow.position_m=[0.5, 0.0, 0.725]"]);
    assert_eq!(scene.cubes.len(), 4);
    assert_eq!(
        scene.cubes["yellow"].color_rgb,
        Cube::default_color_rgb("yellow")
    );
}

#[test]
fn overrides_are_reported_with_the_file_problems() {
    let text = BASE.replace("[cubes.red]\n", "[cubes.red]\nmass_kg = -1\n");
    let p = problems(&text, &["gripper.force_n=oops"]);
    has(&p, "cubes.red.mass_kg", "must be positive");
    has(&p, "gripper.force_n", "not a TOML value");
}
