//! Judging: after the settle, every cube against its target.

use std::collections::BTreeMap;

use control::Plant;
use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use scene::{Mission, Scene};

use crate::failure::FailureKind;
use crate::report::{CubeResult, Failure, TaskReport, TaskStatus};
use crate::support::place_target;

/// Judges every cube of `scene` as it stands in `plant`: a cube a task moved against the
/// target of its last task (a stacked cube's target is the top of the cube beneath, where
/// that cube is now), the others against their start pose. Adds the failures it finds
/// (`time_s` is the judging time) to `failures`.
pub(crate) fn judge<P: Plant>(
    plant: &P,
    scene: &Scene,
    mission: &Mission,
    tasks: &[TaskReport],
    time_s: f64,
    failures: &mut Vec<Failure>,
) -> Vec<CubeResult> {
    let finals: BTreeMap<String, Isometry3<f64>> = scene
        .cubes
        .keys()
        .filter_map(|n| Some((n.clone(), plant.cube_pose(n)?)))
        .collect();
    let v = &scene.verdict;
    let mut out = Vec::new();
    for (name, cube) in &scene.cubes {
        let last_index = mission.tasks.iter().rposition(|t| &t.cube == name);
        let last_task = last_index.map(|i| &mission.tasks[i]);
        let status = last_index.and_then(|i| tasks.get(i)).map(|t| t.status);
        let target = match last_task {
            Some(task) => {
                // A deliberate release offset is an experiment, not a target.
                let mut t = task.clone();
                t.offset_m = [0.0, 0.0];
                place_target(scene, &t, &finals)
            }
            None => Vector3::from(cube.position_m),
        };
        let Some(pose) = finals.get(name) else {
            continue;
        };
        let p = pose.translation.vector;
        let error_xy = ((p.x - target.x).powi(2) + (p.y - target.y).powi(2)).sqrt();
        let error_z = p.z - target.z;
        let tilt = tilt_deg(&pose.rotation);
        let (lin, _) = plant.cube_speed(name).unwrap_or((0.0, 0.0));
        let at_rest = lin < v.rest_speed_m_s;
        let placed = error_xy <= v.tolerance_xy_m && error_z.abs() <= v.tolerance_z_m;
        let upright = tilt <= v.tilt_tolerance_deg;
        let ok = placed && upright && at_rest;
        let fell = error_z < -cube.size_m / 2.0;
        let mut push = |kind: FailureKind, detail: String| {
            failures.push(Failure {
                kind,
                cube: Some(name.clone()),
                task: last_index.map(|i| i + 1),
                time_s,
                detail,
            });
        };
        let attempted = !matches!(status, Some(TaskStatus::NotAttempted));
        match status {
            Some(TaskStatus::NotAttempted) => push(
                FailureKind::NotAttempted,
                format!(
                    "the mission stopped before task {}",
                    last_index.map_or(0, |i| i + 1)
                ),
            ),
            // Not placed because its task stopped (it may still hang in the closed gripper):
            // no failure of its own, the one that stopped the task explains.
            Some(TaskStatus::Failed) => {}
            _ if !upright => push(
                FailureKind::Topple,
                format!("tilted {tilt:.1} deg after the settle"),
            ),
            Some(TaskStatus::Done) if fell => push(
                FailureKind::FellOff,
                format!(
                    "ended {:.1} mm below its target, {:.1} mm from it in xy: it fell off its support",
                    -error_z * 1e3,
                    error_xy * 1e3
                ),
            ),
            _ if !at_rest => push(
                FailureKind::NotSettled,
                format!("still moving at {:.1} mm/s after the settle", lin * 1e3),
            ),
            Some(TaskStatus::Done) if !placed => push(
                FailureKind::Misplaced,
                format!(
                    "{:.1} mm from the target in xy, {:+.1} mm in z",
                    error_xy * 1e3,
                    error_z * 1e3
                ),
            ),
            None if !placed => push(
                FailureKind::Disturbed,
                format!("moved {:.1} mm from its start", error_xy * 1e3),
            ),
            _ => {}
        }
        out.push(CubeResult {
            name: name.clone(),
            target_m: target.into(),
            final_m: p.into(),
            error_xy_m: error_xy,
            error_z_m: error_z,
            tilt_deg: tilt,
            at_rest,
            ok,
            attempted,
        });
    }
    out
}

/// Tilt of a cube: the angle between world z and the nearest of the cube's face normals.
pub fn tilt_deg(rotation: &UnitQuaternion<f64>) -> f64 {
    let z = Vector3::z();
    let best = [Vector3::x(), Vector3::y(), Vector3::z()]
        .iter()
        .map(|a| (rotation * a).dot(&z).abs())
        .fold(0.0, f64::max);
    best.clamp(-1.0, 1.0).acos().to_degrees()
}
