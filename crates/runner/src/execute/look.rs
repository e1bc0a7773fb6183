//! The camera in the loop: a look before each task (whose figures go into the task's report),
//! the task refused when its cube was not seen, and the held cube carried by belief.

use std::collections::BTreeMap;

use control::Plant;
use nalgebra::Isometry3;
use scene::{Place, Task};

use super::{Exec, Stop};
use crate::MissionError;
use crate::failure::FailureKind;
use crate::report::{PerceptionReport, TaskReport};

/// `yaw` folded into [-45, 45) degrees.
fn quarter_deg(yaw_rad: f64) -> f64 {
    let q = std::f64::consts::FRAC_PI_2;
    ((yaw_rad + q / 2.0).rem_euclid(q) - q / 2.0).to_degrees()
}

/// Cubes by name, with a pose each.
type Poses = BTreeMap<String, Isometry3<f64>>;

fn yaw_of(pose: &Isometry3<f64>) -> f64 {
    let x = pose.rotation * nalgebra::Vector3::x();
    x.y.atan2(x.x)
}

impl<P: Plant> Exec<'_, P> {
    /// Every cube as the camera sees it now (a fresh look), the unseen where they were
    /// believed to be; `None` with the truth as the source.
    pub(super) fn camera_poses(&mut self) -> Option<BTreeMap<String, Isometry3<f64>>> {
        let sight = self.sight.as_mut()?;
        sight.look(&mut *self.plant);
        Some(sight.poses())
    }

    /// A fresh look: the cubes it found (every cube with the truth as the source), and every
    /// cube where the controller believes it (the found ones where they were found).
    pub(crate) fn found_and_believed(&mut self) -> Result<(Poses, Poses), Stop> {
        let believed = self.observed_poses()?;
        let found = match self.sight.as_ref() {
            Some(sight) => believed
                .iter()
                .filter(|(name, _)| sight.last.seen.contains_key(*name))
                .map(|(name, pose)| (name.clone(), *pose))
                .collect(),
            None => believed.clone(),
        };
        Ok((found, believed))
    }

    /// Why the last look did not find `name`; `None` when it did, or with the truth as the
    /// source.
    pub(crate) fn unseen_why(&self, name: &str) -> Option<String> {
        self.sight.as_ref()?.last.unseen.get(name).cloned()
    }

    /// The cube `name` as the camera perception has it: in the hand, where it was gripped;
    /// else where the last look saw it or it was last believed to be.
    pub(super) fn camera_pose(&self, name: &str) -> Option<Result<Isometry3<f64>, Stop>> {
        let sight = self.sight.as_ref()?;
        let world_from_tcp = self.world_from_tcp(&self.plant.arm_q());
        let pose = sight
            .held_pose(name, &world_from_tcp)
            .or_else(|| sight.poses().get(name).copied());
        Some(pose.ok_or_else(|| Stop::Error(MissionError::UnknownCube(name.to_string()))))
    }

    /// After a task's look: its perception figures into `report`, and `not_seen` when its
    /// cube, or the cube it goes on, was not found. Nothing with the truth as the source.
    pub(super) fn check_seen(&mut self, task: &Task, report: &mut TaskReport) -> Result<(), Stop> {
        let Some(sight) = self.sight.as_ref() else {
            return Ok(());
        };
        let name = task.cube.as_str();
        let look = &sight.last;
        let truth = self
            .plant
            .cube_pose(name)
            .ok_or_else(|| Stop::Error(MissionError::UnknownCube(name.to_string())))?;
        let seen = look.seen.get(name);
        let true_yaw = quarter_deg(yaw_of(&truth));
        report.perception = Some(PerceptionReport {
            camera: sight.camera.clone(),
            time_s: look.time_s - self.t0_s,
            seen: seen.is_some(),
            detail: look.unseen.get(name).cloned(),
            perceived_m: seen.map(|(p, _)| p.translation.vector.into()),
            perceived_yaw_deg: seen.map(|(p, _)| quarter_deg(yaw_of(p))),
            perceived_size_m: seen.map(|(_, s)| *s),
            true_m: truth.translation.vector.into(),
            true_yaw_deg: true_yaw,
            position_error_mm: seen
                .map(|(p, _)| (p.translation.vector - truth.translation.vector).norm() * 1e3),
            yaw_error_deg: seen.map(|(p, _)| quarter_deg(yaw_of(p) - yaw_of(&truth)).abs()),
            size_error_mm: seen.map(|(_, s)| (s - self.cube_size(name)).abs() * 1e3),
        });
        let mut needed = vec![name];
        if let Place::OnCube { on } = &task.place {
            if !sight.placed.contains(on) {
                needed.push(on.as_str());
            }
        }
        for cube in needed {
            if let Some(why) = look.unseen.get(cube) {
                let detail = format!("cube {cube} not seen: {why}");
                return Err(self.fail(FailureKind::NotSeen, Some(cube), detail));
            }
        }
        Ok(())
    }

    /// Before planning the tasks from `first` (0-based) on from a look: `not_seen` for the
    /// first of them whose cube (or the cube it goes on) that look did not find, unless an
    /// earlier one of them puts it where it is wanted.
    pub(crate) fn check_all_seen(&mut self, tasks: &[Task], first: usize) -> Result<(), Stop> {
        let Some(sight) = self.sight.as_ref() else {
            return Ok(());
        };
        let mut moved: Vec<&str> = Vec::new();
        for (i, task) in tasks.iter().enumerate().skip(first) {
            let mut needed = vec![task.cube.as_str()];
            if let Place::OnCube { on } = &task.place {
                needed.push(on.as_str());
            }
            for cube in needed {
                if moved.contains(&cube) || sight.placed.contains(cube) {
                    continue;
                }
                if let Some(why) = sight.last.unseen.get(cube) {
                    self.task = i + 1;
                    let detail = format!("cube {cube} not seen: {why}");
                    return Err(self.fail(FailureKind::NotSeen, Some(cube), detail));
                }
            }
            moved.push(task.cube.as_str());
        }
        Ok(())
    }

    /// The grip is made on `name`: perception holds it at the planned grasp from now on.
    pub(super) fn sight_hold(&mut self, name: &str, tcp_from_cube: &Isometry3<f64>) {
        if let Some(sight) = self.sight.as_mut() {
            sight.hold(name, *tcp_from_cube);
        }
    }

    /// `name` was let go with its centre believed at `target_z_m`.
    pub(super) fn sight_release(&mut self, name: &str, target_z_m: f64) {
        let world_from_tcp = self.world_from_tcp(&self.plant.arm_q());
        if let Some(sight) = self.sight.as_mut() {
            if let Some(mut pose) = sight.held_pose(name, &world_from_tcp) {
                pose.translation.vector.z = target_z_m;
                sight.release(name, pose);
            }
        }
    }
}
