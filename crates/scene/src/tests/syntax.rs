//! Syntax errors, wrong types, unknown and missing keys.

use super::*;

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
         contact_damping_ratio, gravity_m_s2, stack_pgs_iterations, free_solver_iterations, \
         stack_solver_iterations)",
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
