//! Missions by rule (`rules = [{ color = "red", table = "left" }, ...]`): the rules become
//! tasks once the controller has looked, one per cube found of a rule's colour.
//!
//! - The cubes of a rule's colour class (the class nearest each cube's colour), in name order;
//!   a cube seen already on the rule's table is left where it is (with `stack`, the first such
//!   is the stack's base).
//! - Without `stack` each cube gets a free spot of its own on the table; with `stack` the first
//!   gets a free spot and each next goes on the one before.
//! - Free spots: a grid of [`SPOT_SPACING_M`] over the table's top, [`SPOT_MARGIN_M`] in from
//!   its edges, nearest the centre first, none within [`SPOT_SPACING_M`] of a cube seen or of a
//!   spot already given. A cube with no free spot left gets no task (it is logged).
//!
//! Plain geometry on the scene and the poses seen: no plants or plans.

use std::collections::BTreeMap;

use nalgebra::Isometry3;
use scene::{Mission, Place, Scene, Task};

/// The spacing of the free spots, m: the fingers' clearance around 6 cm cubes at any yaw
/// (`scene::random`'s `seed_cell` spacing).
pub const SPOT_SPACING_M: f64 = 0.12;
/// How far inside a table's edge a spot's centre stays, m.
pub const SPOT_MARGIN_M: f64 = 0.05;

/// The mission of tasks that `mission`'s rules make of the cubes `seen` (every cube the
/// controller knows where it is); `mission` itself when it has no rules.
pub fn expand(
    scene: &Scene,
    mission: &Mission,
    seen: &BTreeMap<String, Isometry3<f64>>,
) -> Mission {
    if mission.rules.is_empty() {
        return mission.clone();
    }
    let mut taken: Vec<[f64; 2]> = seen
        .values()
        .map(|p| [p.translation.x, p.translation.y])
        .collect();
    let mut tasks = Vec::new();
    for rule in &mission.rules {
        let Some(table) = scene.tables.get(&rule.table) else {
            continue;
        };
        let on_table = |p: &Isometry3<f64>| {
            (p.translation.x - table.center_m[0]).abs() < table.size_m[0] / 2.0
                && (p.translation.y - table.center_m[1]).abs() < table.size_m[1] / 2.0
        };
        let mut below: Option<String> = None;
        for (name, pose) in seen {
            if scene.class_of_cube(name).as_deref() != Some(rule.color.as_str()) {
                continue;
            }
            if on_table(pose) {
                if rule.stack && below.is_none() {
                    below = Some(name.clone());
                }
                continue;
            }
            let place = match (&below, rule.stack) {
                (Some(under), true) => Place::OnCube { on: under.clone() },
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
            below = Some(name.clone());
            tasks.push(Task {
                cube: name.clone(),
                place,
                release_height_m: 0.0,
                offset_m: [0.0, 0.0],
            });
        }
    }
    Mission {
        name: mission.name.clone(),
        tasks,
        rules: Vec::new(),
        inspect: None,
    }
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
