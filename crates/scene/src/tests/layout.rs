//! The layout: cubes on tables, no overlaps, the robot on its table.

use super::*;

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
    // A cube may start on another cube (a stack to take apart): its bottom on the other's
    // top, its centre over that top.
    ok(BASE, &["cubes.red.position_m=[0.01, 0.51, 0.775]"]);
    // But not floating 1 cm above it, nor with its centre beyond the other's top.
    let p = with_sets(&["cubes.red.position_m=[0.0, 0.50, 0.785]"]);
    has(&p, "cubes.red.position_m", "above the top of table front");
    let p = with_sets(&["cubes.red.position_m=[0.0, 0.53, 0.775]"]);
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
