//! Supports and targets: what a cube rests on, what a task puts it on and where its centre
//! is to end, and the table the robot stands on, all from the scene and from where the cubes
//! are (or will be).
//!
//! The planner, the execution and the judge all read these, so they
//! live below all of them. Plain geometry on the scene's numbers: it knows nothing of plans,
//! paths, plants or failures.

use std::collections::BTreeMap;

use control::BodyRef;
use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use scene::{Place, Scene, Task};

/// Whether `pose`'s centre is over `table`'s top (strictly inside its edges).
pub(crate) fn over_table(table: &scene::Table, pose: &Isometry3<f64>) -> bool {
    (pose.translation.x - table.center_m[0]).abs() < table.size_m[0] / 2.0
        && (pose.translation.y - table.center_m[1]).abs() < table.size_m[1] / 2.0
}

/// The edge of cube `name`, m (0.05 for a cube the scene does not have).
pub(crate) fn cube_size(scene: &Scene, name: &str) -> f64 {
    scene.cubes.get(name).map_or(0.05, |c| c.size_m)
}

/// What `cube` rests on in `seen`: the cube right below it, else the table under it, else the
/// floor.
pub(crate) fn support_of(
    scene: &Scene,
    seen: &BTreeMap<String, Isometry3<f64>>,
    cube: &str,
) -> BodyRef {
    let Some(pose) = seen.get(cube) else {
        return BodyRef::Floor;
    };
    let size = cube_size(scene, cube);
    let p = pose.translation.vector;
    for (name, other) in seen {
        if name == cube {
            continue;
        }
        let s = cube_size(scene, name);
        let q = other.translation.vector;
        let horizontal = ((p.x - q.x).powi(2) + (p.y - q.y).powi(2)).sqrt();
        let vertical = p.z - q.z - (size + s) / 2.0;
        if horizontal < s / 2.0 && vertical.abs() < 0.01 {
            return BodyRef::Cube(name.clone());
        }
    }
    for (name, t) in &scene.tables {
        if (p.x - t.center_m[0]).abs() <= t.size_m[0] / 2.0
            && (p.y - t.center_m[1]).abs() <= t.size_m[1] / 2.0
            && (p.z - size / 2.0 - t.top_z_m).abs() < 0.01
        {
            return BodyRef::Table(name.clone());
        }
    }
    BodyRef::Floor
}

/// The target centre of a task's cube, from where the cubes are (or will be).
pub(crate) fn place_target(
    scene: &Scene,
    task: &Task,
    cubes: &BTreeMap<String, Isometry3<f64>>,
) -> Vector3<f64> {
    let size = cube_size(scene, &task.cube);
    let offset = Vector3::new(task.offset_m[0], task.offset_m[1], 0.0);
    match &task.place {
        Place::Table { table, at_m } => match scene.tables.get(table) {
            Some(t) => {
                Vector3::new(
                    t.center_m[0] + at_m[0],
                    t.center_m[1] + at_m[1],
                    t.top_z_m + size / 2.0,
                ) + offset
            }
            None => Vector3::zeros(),
        },
        Place::OnCube { on } => {
            let below = cubes
                .get(on)
                .map(|p| p.translation.vector)
                .unwrap_or_default();
            below + Vector3::new(0.0, 0.0, (cube_size(scene, on) + size) / 2.0) + offset
        }
    }
}

/// What a task puts its cube on.
pub(crate) fn target_support(task: &Task) -> BodyRef {
    match &task.place {
        Place::Table { table, .. } => BodyRef::Table(table.clone()),
        Place::OnCube { on } => BodyRef::Cube(on.clone()),
    }
}

/// The yaw of the cube a task stacks its cube on, where `seen` has it (`None` for a table,
/// or a cube not seen).
pub(crate) fn support_yaw(task: &Task, seen: &BTreeMap<String, Isometry3<f64>>) -> Option<f64> {
    match &task.place {
        Place::OnCube { on } => seen.get(on).map(|p| yaw_of(&p.rotation)),
        Place::Table { .. } => None,
    }
}

/// The table the robot stands on.
pub(crate) fn base_table(scene: &Scene) -> Option<String> {
    let [x, y, _] = scene.robot.base_position_m;
    scene
        .tables
        .iter()
        .find(|(_, t)| {
            (x - t.center_m[0]).abs() <= t.size_m[0] / 2.0
                && (y - t.center_m[1]).abs() <= t.size_m[1] / 2.0
        })
        .map(|(name, _)| name.clone())
}

/// Yaw of a rotation about world z, from its x axis projected on the ground plane.
pub(crate) fn yaw_of(rotation: &UnitQuaternion<f64>) -> f64 {
    let x = rotation * Vector3::x();
    x.y.atan2(x.x)
}
