//! Running a whole scene: every mission in order, each on a freshly built cell (the reset
//! between sequences), with the report the `mission` binary writes. Shared by `mission`,
//! `sweep` and anything else that runs scenes, so they all judge runs the same way.

use std::time::Instant;

use control::{ArmCommand, GripperCommand, Plant, PlantError};
use kinematics::{Joints, UrModel};
use nalgebra::Isometry3;
use runner::{MissionReport, RunOptions, Verdict};
use scene::Scene;
use serde::Serialize;
use sim::Cell;

/// The DH model must describe the URDF that is simulated: their flange poses must agree.
pub const MODEL_MISMATCH_M: f64 = 1e-3;

/// The report format's name and version (`docs/report.md`).
pub const REPORT_FORMAT: &str = "ur5cell-report";
/// Version 2: tasks with plans and grasp figures, the new failure kinds.
pub const REPORT_FORMAT_VERSION: u32 = 2;

/// The report of a whole run: what `mission --report` writes (`docs/report.md`).
#[derive(Debug, Clone, Serialize)]
pub struct RunReport {
    /// Always [`REPORT_FORMAT`].
    pub format: &'static str,
    /// Always [`REPORT_FORMAT_VERSION`].
    pub format_version: u32,
    /// Pass only if every mission passed.
    pub verdict: Verdict,
    /// One report per mission, in scene order.
    pub missions: Vec<MissionReport>,
    /// Simulated time over all missions, s.
    pub sim_time_s: f64,
    /// Wall-clock time of the simulation, s (the only field that differs between identical runs).
    pub wall_time_s: f64,
    /// `sim_time_s / wall_time_s` (also differs between identical runs).
    pub real_time_factor: f64,
    /// Physics steps over all missions.
    pub steps: u64,
    /// The fixed step, s.
    pub dt_s: f64,
    /// The seed of the perturbation and the perception noise.
    pub seed: u64,
    /// A hash of the final state of every mission's cell, hex.
    pub state_hash: String,
    /// What the loaders tolerated (missing visual meshes, ignored URDF elements...).
    pub warnings: Vec<String>,
    /// The resolved scene (after overrides and the seed's perturbation), TOML.
    pub scene: String,
}

/// Why a scene could not be run (as opposed to running and failing).
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The cell could not be built (a URDF or start-pose problem); names its file and element.
    #[error(transparent)]
    Sim(#[from] sim::SimError),
    /// The robot URDF does not match the controller's UR5 model.
    #[error(
        "{}: robot.urdf: its flange is {mismatch_mm:.1} mm from the UR5 DH model's: the controller only knows the UR5",
        scene.display()
    )]
    ModelMismatch {
        /// The scene file.
        scene: std::path::PathBuf,
        /// The disagreement at the home pose, mm.
        mismatch_mm: f64,
    },
    /// The simulation failed during a mission (non-finite or unstable state).
    #[error("mission {mission}: {source}")]
    Mission {
        /// The mission's name.
        mission: String,
        /// What failed.
        source: runner::MissionError,
    },
}

/// Watches a run: called after every physics step with the cell, and told the task and phase
/// the runner is in. The default implementation does nothing.
pub trait Observer {
    /// A mission is about to start on `cell`.
    fn mission_start(&mut self, _mission: &str, _cell: &Cell) {}
    /// The cell has just stepped.
    fn stepped(&mut self, _cell: &Cell) {}
    /// The runner entered a new task (1-based) and phase.
    fn phase(&mut self, _task: usize, _phase: &str) {}
}

/// An observer that watches nothing.
pub struct NoObserver;
impl Observer for NoObserver {}

/// Runs every mission of `scene` (perturbed by `seed` per its `[perturb]`), each on a fresh
/// cell, and returns the report.
pub fn run_scene(scene: &Scene, seed: u64) -> Result<RunReport, RunError> {
    run_scene_observed(scene, seed, &mut NoObserver)
}

/// [`run_scene`] with an observer.
pub fn run_scene_observed(
    scene: &Scene,
    seed: u64,
    observer: &mut dyn Observer,
) -> Result<RunReport, RunError> {
    let scene = runner::perturbed(scene, seed);
    let wall = Instant::now();
    let mut missions = Vec::new();
    let mut steps = 0;
    let mut sim_time_s = 0.0;
    let mut state_hash = 0u64;
    let mut warnings = Vec::new();
    // Once for every mission (they share the scene): the runner's check names why the scene
    // changed (a perturbed start with no valid draw), which Cell::new's own could not.
    if let Some(first) = scene.missions.first() {
        runner::check_scene(&scene).map_err(|source| RunError::Mission {
            mission: first.name.clone(),
            source,
        })?;
    }
    for mission in &scene.missions {
        let cell = Cell::new(&scene)?;
        if warnings.is_empty() {
            warnings = cell.warnings().to_vec();
        }
        let model = UrModel::ur5().with_tool(cell.tool0_from_tcp());
        let dh = cell.world_from_base() * model.base_from_tool0(&cell.arm_q());
        let mismatch = (dh.translation.vector - cell.world_from_tool0().translation.vector).norm();
        if mismatch > MODEL_MISMATCH_M {
            return Err(RunError::ModelMismatch {
                scene: scene.source.clone().unwrap_or_default(),
                mismatch_mm: mismatch * 1e3,
            });
        }
        tracing::info!(mission = %mission.name, tasks = mission.tasks.len(), "mission start");
        observer.mission_start(&mission.name, &cell);
        let mut plant = Observed { cell, observer };
        let report = runner::run_mission(&mut plant, &scene, mission, &model, &RunOptions { seed })
            .map_err(|source| RunError::Mission {
                mission: mission.name.clone(),
                source,
            })?;
        let cell = plant.cell;
        tracing::info!(mission = %mission.name, verdict = ?report.verdict, sim_time_s = report.sim_time_s, "mission end");
        steps += cell.steps();
        sim_time_s += cell.time_s();
        state_hash = state_hash.rotate_left(5) ^ cell.state_hash();
        missions.push(report);
    }
    let wall_time_s = wall.elapsed().as_secs_f64();
    let verdict = if missions.iter().all(|m| m.verdict == Verdict::Pass) {
        Verdict::Pass
    } else {
        Verdict::Fail
    };
    Ok(RunReport {
        format: REPORT_FORMAT,
        format_version: REPORT_FORMAT_VERSION,
        verdict,
        missions,
        sim_time_s,
        wall_time_s,
        real_time_factor: if wall_time_s > 0.0 {
            sim_time_s / wall_time_s
        } else {
            0.0
        },
        steps,
        dt_s: scene.physics.dt_s,
        seed,
        state_hash: format!("{state_hash:016x}"),
        warnings,
        scene: scene.to_toml_string(),
    })
}

/// The cell as a plant, telling an observer about every step and phase.
struct Observed<'a> {
    cell: Cell,
    observer: &'a mut dyn Observer,
}

impl Plant for Observed<'_> {
    fn time_s(&self) -> f64 {
        Plant::time_s(&self.cell)
    }
    fn dt_s(&self) -> f64 {
        Plant::dt_s(&self.cell)
    }
    fn arm_q(&self) -> Joints {
        Plant::arm_q(&self.cell)
    }
    fn arm_qd(&self) -> Joints {
        Plant::arm_qd(&self.cell)
    }
    fn command_arm(&mut self, command: &ArmCommand) {
        Plant::command_arm(&mut self.cell, command);
    }
    fn command_gripper(&mut self, command: &GripperCommand) {
        Plant::command_gripper(&mut self.cell, command);
    }
    fn gripper_width_m(&self) -> f64 {
        Plant::gripper_width_m(&self.cell)
    }
    fn cube_pose(&self, name: &str) -> Option<Isometry3<f64>> {
        Plant::cube_pose(&self.cell, name)
    }
    fn cube_speed(&self, name: &str) -> Option<(f64, f64)> {
        Plant::cube_speed(&self.cell, name)
    }
    fn pad_contacts(&self) -> Vec<control::PadContact> {
        Plant::pad_contacts(&self.cell)
    }
    fn contacts(&self) -> Vec<control::Contact> {
        Plant::contacts(&self.cell)
    }
    fn robot_contact_forces(&self) -> Option<Vec<control::ContactForce>> {
        Plant::robot_contact_forces(&self.cell)
    }
    fn robot_shapes(&self, model: &UrModel, gripper_width_m: f64) -> Option<geometry::RobotShapes> {
        Plant::robot_shapes(&self.cell, model, gripper_width_m)
    }
    fn world_from_base(&self) -> Isometry3<f64> {
        Plant::world_from_base(&self.cell)
    }
    fn phase(&mut self, task: usize, phase: &str) {
        self.observer.phase(task, phase);
    }
    fn step(&mut self) -> Result<(), PlantError> {
        Plant::step(&mut self.cell)?;
        self.observer.stepped(&self.cell);
        Ok(())
    }
}
