//! The missions' references, targets, release heights and URDF files.

use super::*;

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
