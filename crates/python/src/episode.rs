//! `ur5cell._native.Episode`: `runner::Episode` on a freshly built cell, for the Gymnasium
//! environment (`python/ur5cell/gym.py`). Plain numbers in and out; no logic of its own.

use std::sync::Mutex;

use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use runner::{Episode, EpisodeAction, EpisodeStatus};
use sim::Cell;

use crate::{load_scene, to_py};

/// A pose as `[x, y, z, qx, qy, qz, qw]` (metres; a unit quaternion).
type Pose7 = [f64; 7];

fn pose7(p: &nalgebra::Isometry3<f64>) -> Pose7 {
    let t = p.translation.vector;
    let q = p.rotation.coords;
    [t.x, t.y, t.z, q.x, q.y, q.z, q.w]
}

/// What `observe` returns: time (s), joint positions (rad) and velocities (rad/s), finger
/// width (m), the TCP pose, each cube's perceived pose by name, the current task (1-based)
/// with its target, and the tasks done.
type ObservationTuple = (
    f64,
    [f64; 6],
    [f64; 6],
    f64,
    Pose7,
    Vec<(String, Pose7)>,
    Option<(usize, [f64; 3])>,
    usize,
);

/// One mission of a scene, stepped a control period at a time.
#[pyclass(name = "Episode", module = "ur5cell._native")]
pub struct PyEpisode {
    // A Mutex so the class is Sync (pyo3 asks it) and the GIL can be released around a step.
    inner: Mutex<Episode<Cell>>,
}

impl PyEpisode {
    fn with<T>(&self, f: impl FnOnce(&mut Episode<Cell>) -> T) -> PyResult<T> {
        let mut guard = self
            .inner
            .lock()
            .map_err(|_| PyRuntimeError::new_err("the episode panicked in an earlier call"))?;
        Ok(f(&mut guard))
    }
}

#[pymethods]
impl PyEpisode {
    /// Builds the cell for mission `mission` (its index) of `scene` (a path or TOML) with the
    /// overrides, perturbed and observed with `seed`.
    #[new]
    #[pyo3(signature = (scene, overrides, seed, mission))]
    fn new(
        py: Python<'_>,
        scene: &str,
        overrides: Vec<String>,
        seed: u64,
        mission: usize,
    ) -> PyResult<Self> {
        let episode = py
            .detach(|| -> anyhow::Result<Episode<Cell>> {
                let (valid, _) = load_scene(scene, &overrides)?;
                Ok(cellrun::start_episode(&valid, seed, mission)?)
            })
            .map_err(to_py)?;
        Ok(Self {
            inner: Mutex::new(episode),
        })
    }

    /// Runs one control period towards the joint targets and finger width: `"running"`,
    /// `"finished"` (judged: see `report`) or `"time_limit"`.
    fn step(
        &self,
        py: Python<'_>,
        q_target_rad: [f64; 6],
        gripper_width_m: f64,
        period_s: f64,
    ) -> PyResult<&'static str> {
        let action = EpisodeAction {
            q_target_rad,
            gripper_width_m,
        };
        let status = py
            .detach(|| self.with(|e| e.step(&action, period_s)))?
            .map_err(|e| to_py(anyhow::Error::new(e).context("the episode's step")))?;
        Ok(match status {
            EpisodeStatus::Running => "running",
            EpisodeStatus::Finished => "finished",
            EpisodeStatus::TimeLimit => "time_limit",
        })
    }

    /// What the agent sees now (see `ObservationTuple`).
    fn observe(&self) -> PyResult<ObservationTuple> {
        self.with(|e| {
            let o = e.observe();
            (
                o.time_s,
                o.q_rad,
                o.qd_rad_s,
                o.gripper_width_m,
                pose7(&o.world_from_tcp),
                o.cubes.iter().map(|(n, p)| (n.clone(), pose7(p))).collect(),
                o.task.map(|(i, t)| (i, [t.x, t.y, t.z])),
                o.tasks_done,
            )
        })
    }

    /// The runner's planner's action for the period that begins now: `(q_target, width)`, or
    /// `None` when it has no advice (the episode ended, or its plan failed).
    fn expert_action(&self, py: Python<'_>, period_s: f64) -> PyResult<Option<([f64; 6], f64)>> {
        py.detach(|| {
            self.with(|e| {
                e.expert_action(period_s)
                    .map(|a| (a.q_target_rad, a.gripper_width_m))
            })
        })
    }

    /// The joint targets that move the commanded TCP by `[dx, dy, dz, rx, ry, rz]` (world
    /// frame; m and a rotation vector in rad), or `None` when the IK has no solution.
    fn cartesian_target(&self, delta: [f64; 6]) -> PyResult<Option<[f64; 6]>> {
        self.with(|e| e.cartesian_target(&delta))
    }

    /// The TCP motion from the commanded joints to `q`: the inverse of `cartesian_target`.
    fn cartesian_delta_to(&self, q: [f64; 6]) -> PyResult<[f64; 6]> {
        self.with(|e| e.cartesian_delta_to(&q))
    }

    /// The mission's report as JSON once judged (the `missions` entry of `mission --report`).
    fn report_json(&self) -> PyResult<Option<String>> {
        self.with(|e| e.report().map(serde_json::to_string))?
            .transpose()
            .map_err(|e| to_py(e.into()))
    }

    /// The joint targets the servo holds now, rad.
    fn commanded_q(&self) -> PyResult<[f64; 6]> {
        self.with(|e| e.commanded_q())
    }

    /// The controller model's joint limits, rad: `(lower, upper)`.
    fn joint_limits(&self) -> PyResult<([f64; 6], [f64; 6])> {
        self.with(|e| (e.model().limits.lower_rad, e.model().limits.upper_rad))
    }

    /// `gripper.open_width_m`, the widest the fingers are commanded, m.
    fn open_width_m(&self) -> PyResult<f64> {
        self.with(|e| e.scene().gripper.open_width_m)
    }

    /// The scene's cube names, in the order the observation lists them.
    fn cube_names(&self) -> PyResult<Vec<String>> {
        self.with(|e| e.scene().cubes.keys().cloned().collect())
    }

    /// The cube of task `task` (1-based), if the mission has that task.
    fn task_cube(&self, task: usize) -> PyResult<Option<String>> {
        self.with(|e| {
            task.checked_sub(1)
                .and_then(|i| e.mission().tasks.get(i))
                .map(|t| t.cube.clone())
        })
    }

    /// The physics step, s.
    fn dt_s(&self) -> PyResult<f64> {
        self.with(|e| e.scene().physics.dt_s)
    }

    /// `limits.mission_timeout_s`: the time limit, s.
    fn time_limit_s(&self) -> PyResult<f64> {
        self.with(|e| e.scene().limits.mission_timeout_s)
    }

    /// Physics steps so far.
    fn steps(&self) -> PyResult<u64> {
        self.with(|e| e.steps())
    }

    /// The cell's state hash (as the report's, hex).
    fn state_hash(&self) -> PyResult<String> {
        self.with(|e| format!("{:016x}", e.plant().state_hash()))
    }

    /// For the speed figures (docs/python.md): runs this episode to its end under the expert
    /// at `period_s` entirely in Rust: `(control steps, seconds in step, seconds in all)`.
    fn run_expert_in_rust(&self, py: Python<'_>, period_s: f64) -> PyResult<(u64, f64, f64)> {
        py.detach(|| {
            self.with(|e| -> Result<(u64, f64, f64), runner::MissionError> {
                let start = std::time::Instant::now();
                let mut stepping = std::time::Duration::ZERO;
                let mut n = 0;
                while let Some(action) = e.expert_action(period_s) {
                    n += 1;
                    let t = std::time::Instant::now();
                    let status = e.step(&action, period_s)?;
                    stepping += t.elapsed();
                    if status != EpisodeStatus::Running {
                        break;
                    }
                }
                Ok((n, stepping.as_secs_f64(), start.elapsed().as_secs_f64()))
            })
        })?
        .map_err(|e| to_py(e.into()))
    }
}
