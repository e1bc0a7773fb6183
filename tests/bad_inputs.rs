//! End-to-end: a catalogue of bad inputs to the `mission` binary (issue 8). Every case is a
//! scene, a URDF or a command line that is wrong in one way; each must end with exit code 2
//! (could not run) and one stderr line naming the file and the key or element, or, where the
//! mission could run and fail, exit code 1 with the expected failure kind in the report. No
//! case may panic or print a backtrace hint.
//!
//! Scene cases are written to a temporary folder as `<case>.toml`, derived from the text of
//! `scenes/default.toml` with its URDF paths made absolute; URDF cases are `<case>.urdf`, derived
//! from `assets/ur5/ur5.urdf` and given with `--set robot.urdf=...`.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The folder one test of this process writes its scenes, URDFs and reports to.
fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("bad-inputs-{}-{test}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// `scenes/default.toml` with its relative URDF paths made absolute, so that it can be
/// written anywhere.
fn default_scene_text() -> String {
    let text = std::fs::read_to_string(repo().join("scenes/default.toml")).expect("default scene");
    let assets = repo().join("assets");
    let out = text.replace("\"../assets/", &format!("\"{}/", assets.display()));
    assert_ne!(
        out, text,
        "the default scene names its URDFs relative to scenes/"
    );
    out
}

/// The default scene with only its first mission (a shorter run for the exit-1 cases).
fn one_mission(text: &str) -> String {
    let first = text.find("[[missions]]").expect("a mission");
    let second = text[first + 1..]
        .find("[[missions]]")
        .map_or(text.len(), |i| first + 1 + i);
    text[..second].to_string()
}

/// `text` with `from` replaced (once) by `to`; the case is broken if `from` is not there.
fn edit(text: &str, from: &str, to: &str) -> String {
    assert!(text.contains(from), "the base text has no {from:?}");
    text.replacen(from, to, 1)
}

fn ur5_text() -> String {
    std::fs::read_to_string(repo().join("assets/ur5/ur5.urdf")).expect("ur5 urdf")
}

/// The scene a case runs.
enum SceneText {
    /// `scenes/default.toml` itself (relative paths, run from the repository root).
    Repo,
    /// The default scene's text (absolute URDF paths), edited, written to `<case>.toml`.
    Edited(fn(String) -> String),
}

/// One bad input and what it must produce.
struct Case {
    /// Unique; also the name of the files written for it.
    name: &'static str,
    scene: SceneText,
    /// If set: the UR5 URDF's text edited by this, written to `<case>.urdf` and used as the
    /// robot's URDF.
    urdf: Option<fn(String) -> String>,
    /// More arguments (`--set ...`).
    args: &'static [&'static str],
    /// 2: could not run; 1: ran and failed.
    code: i32,
    /// Substrings one stderr line must all contain (for exit 2). `{scene}` and `{urdf}` stand
    /// for the case's scene and URDF file names.
    needles: &'static [&'static str],
    /// For exit 1: the kind of the first failure of the first mission in the report.
    kind: Option<&'static str>,
    /// The command line itself is malformed: clap's message (a first `error:` line naming the
    /// argument, then a usage hint) instead of one line per problem.
    usage_error: bool,
}

const fn scene_case(
    name: &'static str,
    edit: fn(String) -> String,
    needles: &'static [&'static str],
) -> Case {
    Case {
        name,
        scene: SceneText::Edited(edit),
        urdf: None,
        args: &[],
        code: 2,
        needles,
        kind: None,
        usage_error: false,
    }
}

const fn set_case(
    name: &'static str,
    args: &'static [&'static str],
    needles: &'static [&'static str],
) -> Case {
    Case {
        name,
        scene: SceneText::Edited(|t| t),
        urdf: None,
        args,
        code: 2,
        needles,
        kind: None,
        usage_error: false,
    }
}

const fn urdf_case(
    name: &'static str,
    edit: fn(String) -> String,
    needles: &'static [&'static str],
) -> Case {
    Case {
        name,
        scene: SceneText::Edited(|t| t),
        urdf: Some(edit),
        args: &[],
        code: 2,
        needles,
        kind: None,
        usage_error: false,
    }
}

/// A scene that loads but cannot run: the error comes while running (exit 2).
const fn run_error_case(
    name: &'static str,
    args: &'static [&'static str],
    needles: &'static [&'static str],
) -> Case {
    Case {
        name,
        scene: SceneText::Edited(|t| t),
        urdf: None,
        args,
        code: 2,
        needles,
        kind: None,
        usage_error: false,
    }
}

const fn failing_case(
    name: &'static str,
    args: &'static [&'static str],
    kind: &'static str,
) -> Case {
    Case {
        name,
        scene: SceneText::Edited(|t| one_mission(&t)),
        urdf: None,
        args,
        code: 1,
        needles: &[],
        kind: Some(kind),
        usage_error: false,
    }
}

const fn usage_case(
    name: &'static str,
    args: &'static [&'static str],
    needles: &'static [&'static str],
) -> Case {
    Case {
        name,
        scene: SceneText::Repo,
        urdf: None,
        args,
        code: 2,
        needles,
        kind: None,
        usage_error: true,
    }
}

/// Every bad input, grouped as in the issue.
fn catalogue() -> Vec<Case> {
    vec![
        // --- TOML syntax (line and column) ---------------------------------------------
        scene_case(
            "syntax-unclosed-array",
            |t| {
                edit(
                    &t,
                    "base_position_m = [0.0, 0.0, 0.70]",
                    "base_position_m = [0.0, 0.0, 0.70",
                )
            },
            &["{scene}:", "TOML syntax error"],
        ),
        scene_case(
            "syntax-duplicate-key",
            |t| edit(&t, "force_n = 20.0\n", "force_n = 20.0\nforce_n = 30.0\n"),
            &["{scene}:", "TOML syntax error", "duplicate key"],
        ),
        scene_case(
            "syntax-bare-string",
            |t| edit(&t, "tcp_link = \"rg2_tcp\"", "tcp_link = rg2_tcp"),
            &["{scene}:", "TOML syntax error"],
        ),
        // --- Unknown keys ------------------------------------------------------------------
        scene_case(
            "unknown-key",
            |t| edit(&t, "force_n = 20.0", "forse_n = 20.0"),
            &["{scene}:", "gripper.forse_n", "unknown key", "force_n"],
        ),
        scene_case(
            "unknown-section",
            |t| edit(&t, "[perturb]", "[perturbation]"),
            &["{scene}:", "perturbation", "unknown key"],
        ),
        scene_case(
            "unknown-key-in-task",
            |t| {
                edit(
                    &t,
                    "{ cube = \"green\", table = \"right\" }",
                    "{ cube = \"green\", tabel = \"right\", table = \"right\" }",
                )
            },
            &["{scene}:", "missions[0].tasks[1].tabel", "unknown key"],
        ),
        // --- Wrong types ---------------------------------------------------------------------
        scene_case(
            "wrong-type-string-for-number",
            |t| edit(&t, "force_n = 20.0", "force_n = \"strong\""),
            &["{scene}:", "gripper.force_n", "expected a number"],
        ),
        scene_case(
            "wrong-type-array-length",
            |t| {
                edit(
                    &t,
                    "position_m = [-0.10, 0.50, 0.725]",
                    "position_m = [-0.10, 0.50]",
                )
            },
            &["{scene}:", "cubes.red.position_m", "expected 3 numbers"],
        ),
        set_case(
            "wrong-type-bool",
            &["--set", "robot.gravity_compensation=1"],
            &[
                "{scene}:",
                "robot.gravity_compensation",
                "expected true or false",
            ],
        ),
        set_case(
            "wrong-type-section",
            &["--set", "motion=3"],
            &["{scene}:", "motion", "expected a table"],
        ),
        set_case(
            "wrong-type-float-for-integer",
            &["--set", "physics.solver_iterations=1.5"],
            &[
                "{scene}:",
                "physics.solver_iterations",
                "expected an integer",
            ],
        ),
        // --- Missing required keys -----------------------------------------------------------
        scene_case(
            "missing-home-pose",
            |t| {
                let start = t.find("home_q_rad = ").expect("home_q_rad");
                let end = start + t[start..].find('\n').expect("end of line");
                format!("{}{}", &t[..start], &t[end..])
            },
            &["{scene}:", "robot.home_q_rad", "missing key"],
        ),
        scene_case(
            "missing-gripper",
            |t| {
                let start = t.find("[gripper]").expect("[gripper]");
                let end = t.find("[motion]").expect("[motion]");
                format!("{}{}", &t[..start], &t[end..])
            },
            &["{scene}:", "gripper: missing key"],
        ),
        scene_case(
            "missing-cube-position",
            |t| edit(&t, "position_m = [0.0, 0.50, 0.725]", ""),
            &["{scene}:", "cubes.blue.position_m", "missing key"],
        ),
        // --- Non-positive masses and sizes ---------------------------------------------------
        set_case(
            "negative-mass",
            &["--set", "cubes.red.mass_kg=-0.1"],
            &["{scene}:", "cubes.red.mass_kg", "must be positive", "-0.1"],
        ),
        set_case(
            "zero-mass",
            &["--set", "cubes.red.mass_kg=0"],
            &["{scene}:", "cubes.red.mass_kg", "must be positive"],
        ),
        set_case(
            "zero-cube-size",
            &["--set", "cubes.green.size_m=0.0"],
            &["{scene}:", "cubes.green.size_m", "must be positive"],
        ),
        set_case(
            "negative-table-size",
            &["--set", "tables.left.size_m=[-0.4, 0.4]"],
            &["{scene}:", "tables.left.size_m[0]", "must be positive"],
        ),
        // --- NaN and infinite numbers -------------------------------------------------------
        set_case(
            "nan-force",
            &["--set", "gripper.force_n=nan"],
            &["{scene}:", "gripper.force_n", "finite"],
        ),
        set_case(
            "grip-force-past-what-the-contacts-model",
            &["--set", "gripper.force_n=150"],
            &["{scene}:", "gripper.force_n", "at most 100"],
        ),
        set_case(
            "infinite-gravity",
            &["--set", "physics.gravity_m_s2=[0.0, 0.0, -inf]"],
            &["{scene}:", "physics.gravity_m_s2[2]", "finite"],
        ),
        scene_case(
            "infinite-timeout",
            |t| edit(&t, "task_timeout_s = 60.0", "task_timeout_s = inf"),
            &["{scene}:", "limits.task_timeout_s", "finite"],
        ),
        // --- Layout: inside a table, overlapping, floating ---------------------------------
        set_case(
            "cube-inside-table",
            &["--set", "cubes.red.position_m=[-0.10, 0.50, 0.6]"],
            &[
                "{scene}:",
                "cubes.red.position_m",
                "below the top of table front",
            ],
        ),
        set_case(
            "cube-floating",
            &["--set", "cubes.red.position_m=[-0.10, 0.50, 0.8]"],
            &[
                "{scene}:",
                "cubes.red.position_m",
                "above the top of table front",
            ],
        ),
        set_case(
            "cubes-overlap",
            &["--set", "cubes.blue.position_m=[-0.08, 0.50, 0.725]"],
            &["{scene}:", "cubes.blue.position_m", "overlaps cube red"],
        ),
        set_case(
            "cube-over-no-table",
            &["--set", "cubes.red.position_m=[2.0, 2.0, 0.025]"],
            &["{scene}:", "cubes.red.position_m", "over no table"],
        ),
        set_case(
            "tables-overlap",
            &["--set", "tables.left.center_m=[-0.3, 0.0]"],
            &["{scene}:", "tables.center", "overlaps table left"],
        ),
        set_case(
            "robot-off-its-table",
            &["--set", "robot.base_position_m=[0.0, 0.0, 0.8]"],
            &[
                "{scene}:",
                "robot.base_position_m",
                "not on the top of table center",
            ],
        ),
        // --- Tasks -------------------------------------------------------------------------
        set_case(
            "task-unknown-cube",
            &["--set", "missions[0].tasks[0].cube=\"purple\""],
            &[
                "{scene}:",
                "missions[0].tasks[0].cube",
                "unknown cube \"purple\"",
            ],
        ),
        set_case(
            "task-unknown-table",
            &["--set", "missions[0].tasks[1].table=\"back\""],
            &[
                "{scene}:",
                "missions[0].tasks[1].table",
                "unknown table \"back\"",
            ],
        ),
        set_case(
            "task-on-unknown-cube",
            &["--set", "missions[1].tasks[1].on=\"purple\""],
            &[
                "{scene}:",
                "missions[1].tasks[1].on",
                "unknown cube \"purple\"",
            ],
        ),
        set_case(
            "task-cube-on-itself",
            &["--set", "missions[1].tasks[1].on=\"blue\""],
            &[
                "{scene}:",
                "missions[1].tasks[1].on",
                "cannot be placed on itself",
            ],
        ),
        set_case(
            "task-target-off-the-table",
            &["--set", "missions[0].tasks[0].at_m=[0.3, 0.0]"],
            &[
                "{scene}:",
                "missions[0].tasks[0].at_m",
                "partly off table left",
            ],
        ),
        scene_case(
            "task-table-and-on",
            |t| {
                edit(
                    &t,
                    "{ cube = \"green\", on = \"blue\" }",
                    "{ cube = \"green\", on = \"blue\", table = \"left\" }",
                )
            },
            &["{scene}:", "missions[1].tasks[2]", "both `table` and `on`"],
        ),
        set_case(
            "duplicate-mission-name",
            &["--set", "missions[1].name=\"segregation\""],
            &["{scene}:", "missions[1].name", "duplicate mission name"],
        ),
        // --- Physics numbers out of range ---------------------------------------------------
        set_case(
            "time-step-too-long",
            &["--set", "physics.dt_s=0.5"],
            &["{scene}:", "physics.dt_s", "and 0.02, got 0.5"],
        ),
        set_case(
            "time-step-too-short",
            // Rounds to 0 in rapier's f32: the clock would never advance (it hung).
            &["--set", "physics.dt_s=1e-50"],
            &["{scene}:", "physics.dt_s", "between 0.0001 and 0.02"],
        ),
        set_case(
            "gravity-beyond-f32",
            // Overflowed rapier's f32 and panicked inside its joint-motor solver.
            &["--set", "physics.gravity_m_s2=[0.0, 0.0, -1e39]"],
            &[
                "{scene}:",
                "physics.gravity_m_s2[2]",
                "between -1000.0 and 1000.0",
            ],
        ),
        set_case(
            "contact-frequency-beyond-f32",
            // Overflowed rapier's f32 and panicked inside its joint-motor solver.
            &["--set", "physics.contact_natural_frequency_hz=1e39"],
            &[
                "{scene}:",
                "physics.contact_natural_frequency_hz",
                "at most 10000.0",
            ],
        ),
        set_case(
            "contact-damping-beyond-reason",
            // Made rapier's contact constants non-finite and panicked inside its solver.
            &["--set", "physics.contact_damping_ratio=1e30"],
            &[
                "{scene}:",
                "physics.contact_damping_ratio",
                "at most 1000.0",
            ],
        ),
        set_case(
            "unbounded-time-budget",
            // With a settle of 1e39 s as well, the run would never end.
            &[
                "--set",
                "limits.mission_timeout_s=1e39",
                "--set",
                "verdict.settle_s=1e39",
            ],
            &["{scene}:", "limits.mission_timeout_s", "at most 3600.0"],
        ),
        set_case(
            "no-solver-iterations",
            &["--set", "physics.solver_iterations=0"],
            &["{scene}:", "physics.solver_iterations", "between 1 and"],
        ),
        // --- Faults while running ----------------------------------------------------------
        run_error_case(
            "unstable-simulation",
            // 100 g upwards, the bound: the cubes leave their table faster than 20 m/s.
            &["--set", "physics.gravity_m_s2=[0.0, 0.0, 1000.0]"],
            &["mission segregation", "cube ", "unstable at step "],
        ),
        run_error_case(
            "perturbation-too-large",
            &["--set", "perturb.position_m=1.0"],
            &[
                "mission segregation",
                "no valid start in 100 draws of [perturb]",
                "{scene}: cubes.",
                "over no table",
            ],
        ),
        // --- URDFs ---------------------------------------------------------------------------
        urdf_case(
            "urdf-not-xml",
            |_| "<robot name=".to_string(),
            &["{urdf}:", "robot", "not a valid URDF"],
        ),
        urdf_case(
            "urdf-empty",
            |_| String::new(),
            &["{urdf}:", "not a valid URDF"],
        ),
        urdf_case(
            "urdf-missing-parent-link",
            |t| {
                edit(
                    &t,
                    "<parent link=\"shoulder_link\"/>",
                    "<parent link=\"shoulder_lnk\"/>",
                )
            },
            &[
                "{urdf}:",
                "joint 'shoulder_lift_joint'",
                "'shoulder_lnk' does not exist",
            ],
        ),
        urdf_case(
            "urdf-loop",
            |t| {
                edit(
                    &t,
                    "</robot>",
                    "<joint name=\"back\" type=\"fixed\"><parent link=\"tool0\"/>\
                     <child link=\"shoulder_link\"/></joint></robot>",
                )
            },
            &["{urdf}:", "joint 'back'", "loop"],
        ),
        urdf_case(
            "urdf-no-root",
            |t| {
                edit(
                    &t,
                    "</robot>",
                    "<joint name=\"around\" type=\"fixed\"><parent link=\"tool0\"/>\
                     <child link=\"base_link\"/></joint></robot>",
                )
            },
            &["{urdf}:", "loop"],
        ),
        urdf_case(
            "urdf-missing-mesh",
            |t| {
                edit(
                    &t,
                    "<collision name=\"base_ring\">",
                    "<collision><geometry><mesh filename=\"meshes/none.stl\"/></geometry>\
                     </collision><collision name=\"base_ring\">",
                )
            },
            &[
                "{urdf}:",
                "link '",
                "<collision>",
                "mesh 'meshes/none.stl' not found",
            ],
        ),
        urdf_case(
            "urdf-no-tool0",
            |t| t.replace("\"tool0\"", "\"tool_zero\""),
            &["{urdf}:", "link 'tool0'", "missing"],
        ),
        urdf_case(
            "urdf-duplicate-link",
            |t| {
                edit(
                    &t,
                    "<link name=\"flange\"/>",
                    "<link name=\"flange\"/><link name=\"flange\"/>",
                )
            },
            &["{urdf}:", "link 'flange'", "duplicate link name"],
        ),
        urdf_case(
            "urdf-nan-origin",
            |t| {
                let joint = t.find("<joint name=\"elbow_joint\"").expect("elbow joint");
                let at = joint + t[joint..].find("xyz=\"").expect("origin") + 5;
                let first = at + t[at..].find(' ').expect("three numbers");
                format!("{}nan{}", &t[..at], &t[first..])
            },
            &["{urdf}:", "joint 'elbow_joint'", "non-finite"],
        ),
        set_case(
            "urdf-file-missing",
            &["--set", "robot.urdf=\"/no/such/robot.urdf\""],
            &[
                "{scene}:",
                "robot.urdf",
                "file not found: /no/such/robot.urdf",
            ],
        ),
        set_case(
            "urdf-is-a-folder",
            &["--set", "gripper.urdf=\"/\""],
            &["{scene}:", "gripper.urdf", "not a file"],
        ),
        set_case(
            "gripper-tcp-link-missing",
            &["--set", "gripper.tcp_link=\"nope\""],
            &["rg2.urdf:", "link 'nope'", "gripper.tcp_link"],
        ),
        set_case(
            "flange-link-missing",
            &["--set", "robot.flange_link=\"nope\""],
            &["ur5.urdf:", "link 'nope'", "does not exist"],
        ),
        set_case(
            "start-outside-joint-limits",
            &[
                "--set",
                "robot.home_q_rad=[1.57, -1.57, 3.5, -1.57, -1.57, 0.0]",
            ],
            &[
                "start pose",
                "robot.home_q_rad[2]",
                "elbow_joint",
                "3.5",
                "outside its limits",
            ],
        ),
        set_case(
            "open-width-beyond-the-stroke",
            &["--set", "gripper.open_width_m=0.2"],
            &["start pose", "gripper.open_width_m", "outside its limits"],
        ),
        // --- Command line -----------------------------------------------------------------
        set_case(
            "set-unknown-key",
            &["--set", "gripper.forse_n=5"],
            &[
                "{scene}:",
                "gripper.forse_n",
                "unknown key",
                "--set gripper.forse_n=5",
            ],
        ),
        set_case(
            "set-without-value",
            &["--set", "gripper.force_n"],
            &["{scene}:", "gripper.force_n", "expected KEY=VALUE"],
        ),
        set_case(
            "set-value-not-toml",
            &["--set", "gripper.force_n=strong"],
            &["{scene}:", "gripper.force_n", "not a TOML value"],
        ),
        set_case(
            "set-index-out-of-range",
            &["--set", "missions[5].name=\"x\""],
            &["{scene}:", "missions[5].name", "no [5] to set"],
        ),
        set_case(
            "set-below-a-number",
            &["--set", "gripper.force_n.x=1"],
            &["{scene}:", "gripper.force_n.x", "not a table"],
        ),
        set_case(
            "set-not-a-key-path",
            &["--set", "gripper..force_n=1"],
            &["{scene}:", "not a key path"],
        ),
        usage_case(
            "scene-file-missing",
            &["--scene", "no/such/scene.toml"],
            &["no/such/scene.toml", "cannot read the scene file"],
        ),
        usage_case(
            "scene-is-a-folder",
            &["--scene", "scenes"],
            &["scenes", "cannot read the scene file"],
        ),
        usage_case(
            "seed-not-a-number",
            &["--seed", "abc"],
            &["error:", "'abc'", "--seed"],
        ),
        usage_case("unknown-flag", &["--sede", "3"], &["error:", "'--sede'"]),
        // --- Runs that fail (exit 1) ---------------------------------------------------------
        failing_case(
            "cube-out-of-reach",
            &[
                "--set",
                "tables.far.center_m=[1.5, 0.0]",
                "--set",
                "cubes.red.position_m=[1.5, 0.0, 0.725]",
            ],
            "ik_unreachable",
        ),
        failing_case(
            "target-out-of-reach",
            &["--set", "tables.left.center_m=[-1.5, 0.0]"],
            "ik_unreachable",
        ),
        failing_case(
            "task-timeout",
            &["--set", "limits.task_timeout_s=1"],
            "timeout",
        ),
        failing_case(
            "mission-timeout",
            &["--set", "limits.mission_timeout_s=2"],
            "timeout",
        ),
    ]
}

/// What one run of the binary produced.
struct Run {
    code: i32,
    stdout: String,
    stderr: String,
    report: Option<Value>,
}

fn run_case(case: &Case, dir: &Path) -> Run {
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
fn check(case: &Case, run: &Run) -> Vec<String> {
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

fn run_all(test: &str, cases: &[Case]) {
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
