//! The range of every number.

use super::*;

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
        "gripper.drive_inertia_kg=-0.01",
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
    has(
        &p,
        "gripper.drive_inertia_kg",
        "must be between 0.0 and 10.0",
    );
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
            "gripper.drive_inertia_kg=0",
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
