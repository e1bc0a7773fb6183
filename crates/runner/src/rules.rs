//! Missions by rule (`rules = [{ color = "red", table = "left" }, ...]`): the rules become
//! tasks once the controller has looked, one per cube found of a rule's colour; after the
//! last of them the controller looks again, and the cubes found then that no task has moved
//! yet become the next round of tasks (until a look finds none).
//!
//! - The cubes found of a rule's colour class (the class nearest each cube's colour), in name
//!   order; a cube seen already on the rule's table is left where it is (with `stack`, the
//!   highest such, the first by name among equals, is the stack's top).
//! - Without `stack` each cube gets a free spot of its own on the table; with `stack` the first
//!   gets a free spot (when the table has no stack yet) and each next goes on the one before.
//! - Free spots: a grid of [`SPOT_SPACING_M`] over the table's top, [`SPOT_MARGIN_M`] in from
//!   its edges, nearest the centre first, none within [`SPOT_SPACING_M`] of a cube seen or of a
//!   spot already given. A cube with no free spot left gets no task (it is logged).
//!
//! Plain geometry on the scene and the poses seen: no plants or plans.

use std::collections::BTreeMap;

use nalgebra::Isometry3;
use scene::{Mission, Place, Scene, Task};

use crate::support::over_table;

/// The spacing of the free spots, m: the fingers' clearance around 6 cm cubes at any yaw
/// (`scene::random`'s `seed_cell` spacing).
pub const SPOT_SPACING_M: f64 = 0.12;
/// How far inside a table's edge a spot's centre stays, m.
pub const SPOT_MARGIN_M: f64 = 0.05;

/// The next round of `mission`'s rules: tasks for the cubes `found` (where a look found them)
/// that none of the tasks `done` moves. `believed` is every cube where the controller
/// believes it (the found ones among them): no free spot is given within reach of one.
pub fn more_tasks(
    scene: &Scene,
    mission: &Mission,
    found: &BTreeMap<String, Isometry3<f64>>,
    believed: &BTreeMap<String, Isometry3<f64>>,
    done: &[Task],
) -> Vec<Task> {
    let mut taken: Vec<[f64; 2]> = believed
        .values()
        .map(|p| [p.translation.x, p.translation.y])
        .collect();
    let moved = |name: &str| done.iter().any(|t| t.cube == name);
    let mut tasks = Vec::new();
    for rule in &mission.rules {
        let Some(table) = scene.tables.get(&rule.table) else {
            continue;
        };
        let on_table = |p: &Isometry3<f64>| over_table(table, p);
        let of_rule =
            |name: &str| scene.class_of_cube(name).as_deref() == Some(rule.color.as_str());
        let mut below = if rule.stack {
            let on_stack = believed
                .iter()
                .filter(|(name, pose)| of_rule(name) && on_table(pose));
            stack_top(scene, on_stack)
        } else {
            None
        };
        for (name, pose) in found {
            if !of_rule(name) || moved(name) || on_table(pose) {
                continue;
            }
            let place = match &below {
                Some(under) => Place::OnCube { on: under.clone() },
                _ => match free_spot(table, &taken) {
                    Some(at) => {
                        taken.push([table.center_m[0] + at[0], table.center_m[1] + at[1]]);
                        Place::Table {
                            table: rule.table.clone(),
                            at_m: at,
                        }
                    }
                    None => {
                        tracing::warn!(cube = %name, table = %rule.table, "no free spot left");
                        continue;
                    }
                },
            };
            if rule.stack {
                below = Some(name.clone());
            }
            tasks.push(Task {
                cube: name.clone(),
                place,
                release_height_m: 0.0,
                offset_m: [0.0, 0.0],
            });
        }
    }
    tasks
}

/// The cubes of a rule's colour that no task of `done` moves and that stand off their rule's
/// table in `poses`: the ones the rules left where they were.
pub(crate) fn never_found(
    scene: &Scene,
    mission: &Mission,
    done: &[Task],
    poses: &BTreeMap<String, Isometry3<f64>>,
) -> Vec<String> {
    let mut out = Vec::new();
    for (name, pose) in poses {
        let class = scene.class_of_cube(name);
        let Some(rule) = mission
            .rules
            .iter()
            .find(|r| class.as_deref() == Some(r.color.as_str()))
        else {
            continue;
        };
        let on_table = scene
            .tables
            .get(&rule.table)
            .is_some_and(|t| over_table(t, pose));
        if !on_table && !done.iter().any(|t| &t.cube == name) {
            out.push(name.clone());
        }
    }
    out
}

/// The highest of `cubes` (one more than half an edge above another counts as higher; the
/// first by name among equals): a stack's top.
fn stack_top<'a>(
    scene: &Scene,
    cubes: impl Iterator<Item = (&'a String, &'a Isometry3<f64>)>,
) -> Option<String> {
    let mut top: Option<(&String, f64)> = None;
    for (name, pose) in cubes {
        let z = pose.translation.z;
        let higher = top.is_none_or(|(under, top_z)| {
            z > top_z + scene.cubes.get(under).map_or(0.05, |c| c.size_m) / 2.0
        });
        if higher {
            top = Some((name, z));
        }
    }
    top.map(|(name, _)| name.clone())
}

/// The free spot of `table` nearest its centre, as an offset from it.
pub(crate) fn free_spot(table: &scene::Table, taken: &[[f64; 2]]) -> Option<[f64; 2]> {
    let half = |i: usize| (table.size_m[i] / 2.0 - SPOT_MARGIN_M).max(0.0);
    let steps = |i: usize| (half(i) / SPOT_SPACING_M).floor() as i64;
    let mut spots: Vec<[f64; 2]> = Vec::new();
    for a in -steps(0)..=steps(0) {
        for b in -steps(1)..=steps(1) {
            spots.push([a as f64 * SPOT_SPACING_M, b as f64 * SPOT_SPACING_M]);
        }
    }
    spots.sort_by(|p, q| {
        (p[0].hypot(p[1]))
            .total_cmp(&q[0].hypot(q[1]))
            .then(p[0].total_cmp(&q[0]))
            .then(p[1].total_cmp(&q[1]))
    });
    spots.into_iter().find(|at| {
        let world = [table.center_m[0] + at[0], table.center_m[1] + at[1]];
        taken
            .iter()
            .all(|t| (t[0] - world[0]).hypot(t[1] - world[1]) >= SPOT_SPACING_M - 1e-9)
    })
}
