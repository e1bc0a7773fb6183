//! Scene files and `--set` overrides that are wrong: TOML syntax, unknown keys, wrong types,
//! missing keys, bad numbers, impossible layouts and tasks, physics out of range.

use super::case::{Case, edit, scene_case, set_case};

/// TOML syntax, unknown keys and wrong types.
pub fn syntax_keys_and_types() -> Vec<Case> {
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
    ]
}

/// Missing keys, non-positive masses and sizes, NaN and infinite numbers.
pub fn missing_keys_and_bad_numbers() -> Vec<Case> {
    vec![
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
            "zero-plan-budget",
            &["--set", "motion.plan_budget_s=0"],
            &["{scene}:", "motion.plan_budget_s", "must be positive"],
        ),
        set_case(
            "infinite-plan-budget",
            &["--set", "motion.plan_budget_s=inf"],
            &["{scene}:", "motion.plan_budget_s"],
        ),
        set_case(
            "zero-plan-samples",
            &["--set", "motion.plan_max_samples=0"],
            &["{scene}:", "motion.plan_max_samples"],
        ),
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
    ]
}

/// Cubes inside a table, overlapping or floating; tasks that cannot be.
pub fn layout_and_tasks() -> Vec<Case> {
    vec![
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
    ]
}

/// Physics numbers out of range.
pub fn physics() -> Vec<Case> {
    vec![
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
    ]
}
