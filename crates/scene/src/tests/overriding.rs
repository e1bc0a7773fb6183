//! `KEY=VALUE` overrides.

use super::*;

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
