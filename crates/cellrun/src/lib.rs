//! Running a whole scene on the simulated cell: every mission in order, each on a freshly
//! built [`sim::Cell`] (the reset between sequences), driven by the `runner`, with the report
//! the `mission` binary writes ([`RunReport`], `docs/report.md`). The binaries, the sweep, the
//! quality suite and the recorder share it, so they all judge runs the same way.
//!
//! It also owns the controller's model of the arm ([`controller_model`]: the DH parameters
//! checked against the URDF that is simulated) and the [`Observer`] through which a recorder
//! watches every step and phase. It returns data and prints nothing: [`text`] writes the
//! report's table and the missions' plans as strings, for the `mission` binary to print.

mod episode;
pub mod text;

pub use episode::start_episode;

use std::time::Instant;

use control::{ArmCommand, GripperCommand, Plant, PlantError};
use kinematics::{Joints, UrModel};
use nalgebra::Isometry3;
use runner::{FailureKind, MissionReport, RunOptions, Verdict};
use scene::{Scene, ValidScene};
use serde::Serialize;
use sim::Cell;

/// The DH model must describe the URDF that is simulated: their flange poses must agree.
pub const MODEL_MISMATCH_M: f64 = 1e-3;

/// Where [`controller_model`] compares the DH model with the URDF, besides the scene's home:
/// poses spread over every joint's range, so that no DH parameter can hide behind a zero.
const CHECK_POSES_RAD: [[f64; 6]; 4] = [
    [0.0; 6],
    [0.3, -1.2, 1.1, -1.4, -1.5, 0.2],
    [-1.9, -0.4, -2.1, 0.9, 1.3, -2.5],
    [2.6, -2.3, 0.5, -2.8, 0.4, 1.7],
];

/// The controller's model of the arm in `cell`: the DH parameters of `robot.model` with the
/// cell's tool (the gripper TCP in the flange frame), checked against the robot URDF's own
/// forward kinematics (`base_link` to `robot.flange_link`) at the home pose and at four
/// poses spread over every joint's range. A disagreement above [`MODEL_MISMATCH_M`] is an
/// error naming both, and the known model the URDF does match, if any.
pub fn controller_model(scene: &Scene, cell: &Cell) -> Result<UrModel, RunError> {
    let chain = sim::urdf_chain::UrdfChain::from_file(
        &scene.robot.urdf,
        "base_link",
        &scene.robot.flange_link,
    )
    .and_then(|chain| {
        // The six arm joints, in order, and nothing else.
        if chain.dof() == 6 {
            Ok(chain)
        } else {
            Err(sim::urdf_chain::UrdfChainError::WrongJointCount {
                expected: 6,
                got: chain.dof(),
            })
        }
    })
    .map_err(|source| RunError::Chain {
        scene: source_path(scene),
        source,
    })?;
    let mut poses = vec![scene.robot.home_q_rad];
    poses.extend(CHECK_POSES_RAD);
    // The worst flange disagreement of `model` over the poses, m, and where.
    let worst = |model: &UrModel| -> Result<(f64, [f64; 6]), RunError> {
        let mut worst = (0.0, poses[0]);
        for q in &poses {
            let urdf = chain.base_from_tip(q).map_err(|source| RunError::Chain {
                scene: source_path(scene),
                source,
            })?;
            // The DH base frame is `base_link` turned by pi about z.
            let dh = kinematics::base_link_from_base() * model.base_from_tool0(q);
            let d = (dh.translation.vector - urdf.translation.vector).norm();
            if d > worst.0 {
                worst = (d, *q);
            }
        }
        Ok(worst)
    };
    let name = scene.robot.model.as_str();
    let model = UrModel::by_name(name).ok_or_else(|| {
        RunError::ModelMismatch(Box::new(ModelMismatch {
            scene: source_path(scene),
            model: name.to_string(),
            urdf: scene.robot.urdf.clone(),
            mismatch_mm: f64::NAN,
            q: poses[0],
            matches: None,
        }))
    })?;
    let (mismatch, q) = worst(&model)?;
    if mismatch > MODEL_MISMATCH_M {
        let mut matches = None;
        for other in kinematics::MODEL_NAMES {
            let Some(m) = UrModel::by_name(other) else {
                continue;
            };
            if worst(&m)?.0 <= MODEL_MISMATCH_M {
                matches = Some(other);
                break;
            }
        }
        return Err(RunError::ModelMismatch(Box::new(ModelMismatch {
            scene: source_path(scene),
            model: name.to_string(),
            urdf: scene.robot.urdf.clone(),
            mismatch_mm: mismatch * 1e3,
            q,
            matches,
        })));
    }
    Ok(model.with_tool(cell.tool0_from_tcp()))
}

fn source_path(scene: &Scene) -> std::path::PathBuf {
    scene.source.clone().unwrap_or_default()
}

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
    /// How the solver spent those steps ([`sim::SolverLevel`]).
    pub solver: SolverSteps,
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

/// Steps at each solver level over all missions, and the substeps they took: where a run's
/// physics time went (a substep costs about the same at every level).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct SolverSteps {
    /// Steps at [`sim::SolverLevel::Free`].
    pub free: u64,
    /// Steps at [`sim::SolverLevel::Contact`].
    pub contact: u64,
    /// Steps at [`sim::SolverLevel::Stack`].
    pub stack: u64,
    /// Solver substeps over all steps.
    pub substeps: u64,
}

impl SolverSteps {
    fn add(&mut self, cell: &Cell, physics: &scene::Physics) {
        let [free, contact, stack] = cell.level_steps();
        self.free += free;
        self.contact += contact;
        self.stack += stack;
        self.substeps += free * physics.free_solver_iterations as u64
            + (contact + stack) * physics.solver_iterations as u64;
    }
}

impl RunReport {
    /// Every failure's kind, mission by mission in time order.
    pub fn failure_kinds(&self) -> Vec<FailureKind> {
        self.missions
            .iter()
            .flat_map(|m| m.failures.iter().map(|f| f.kind))
            .collect()
    }
}

/// Why a scene could not be run (as opposed to running and failing).
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The cell could not be built (a URDF or start-pose problem); names its file and element.
    #[error(transparent)]
    Sim(#[from] sim::SimError),
    /// The robot URDF is not the arm `robot.model` names: their flange poses disagree.
    #[error(transparent)]
    ModelMismatch(Box<ModelMismatch>),
    /// The robot URDF has no chain from `base_link` to the flange link for the check.
    #[error("{}: robot.urdf: {source}", scene.display())]
    Chain {
        /// The scene file.
        scene: std::path::PathBuf,
        /// What the chain walk found.
        source: sim::urdf_chain::UrdfChainError,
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

/// The robot URDF is not the arm `robot.model` names ([`RunError::ModelMismatch`]).
#[derive(Debug, thiserror::Error)]
#[error(
    "{}: robot.model: the {model} DH model's flange is {mismatch_mm:.1} mm from robot.urdf's ({}) at q = {q:.2?} rad{}",
    scene.display(),
    urdf.display(),
    match matches { Some(m) => format!(": the URDF is a {m}, set robot.model = \"{m}\""), None => String::from(": the URDF matches none of the known UR arms") }
)]
pub struct ModelMismatch {
    /// The scene file.
    pub scene: std::path::PathBuf,
    /// The model `robot.model` names.
    pub model: String,
    /// The robot URDF.
    pub urdf: std::path::PathBuf,
    /// The worst disagreement over the checked poses, mm.
    pub mismatch_mm: f64,
    /// The pose where it is worst.
    pub q: [f64; 6],
    /// The known model the URDF does match, if one does.
    pub matches: Option<&'static str>,
}

/// Watches a run: called after every physics step with the cell, and told the task and phase
/// the runner is in. The default implementation does nothing.
pub trait Observer {
    /// A mission is about to start on `cell`.
    fn mission_start(&mut self, _mission: &str, _cell: &Cell) {}
    /// The cell is about to step (for timing a step alone: `benches/cell.rs`).
    fn stepping(&mut self, _cell: &Cell) {}
    /// The cell has just stepped.
    fn stepped(&mut self, _cell: &Cell) {}
    /// The runner entered a new task (1-based) and phase.
    fn phase(&mut self, _task: usize, _phase: &str) {}
    /// A camera captured (the controller looked, or a camera's `rate_hz` came round);
    /// `wall_s` is what rendering it took.
    fn captured(&mut self, _capture: &vision::Capture, _wall_s: f64) {}
}

/// An observer that watches nothing.
pub struct NoObserver;
impl Observer for NoObserver {}

/// Runs every mission of `scene` (perturbed by `seed` per its `[perturb]`), each on a fresh
/// cell, and returns the report. The scene is valid by its type and is not checked again; a
/// perturbation with no valid draw is [`RunError::Mission`] naming the first mission.
pub fn run_scene(scene: &ValidScene, seed: u64) -> Result<RunReport, RunError> {
    run_scene_observed(scene, seed, &mut NoObserver)
}

/// [`run_scene`] with an observer.
pub fn run_scene_observed(
    scene: &ValidScene,
    seed: u64,
    observer: &mut dyn Observer,
) -> Result<RunReport, RunError> {
    let scene = runner::perturbed(scene, seed).map_err(|source| RunError::Mission {
        mission: scene
            .missions
            .first()
            .map_or_else(String::new, |m| m.name.clone()),
        source,
    })?;
    let wall = Instant::now();
    let mut missions = Vec::new();
    let mut steps = 0;
    let mut solver = SolverSteps::default();
    let mut sim_time_s = 0.0;
    let mut state_hash = 0u64;
    let mut warnings = Vec::new();
    for mission in &scene.missions {
        let cell = Cell::new(&scene)?;
        if warnings.is_empty() {
            warnings = cell.warnings().to_vec();
        }
        let model = controller_model(&scene, &cell)?;
        tracing::info!(mission = %mission.name, tasks = mission.tasks.len(), "mission start");
        observer.mission_start(&mission.name, &cell);
        let mut plant = Observed {
            cell,
            observer,
            scene: &scene,
            seed,
            captures: 0,
            next_capture_s: scene.cameras.keys().map(|_| 0.0).collect(),
        };
        let report = runner::run_mission(
            &mut plant,
            &scene,
            mission,
            &model,
            &RunOptions {
                seed,
                ..RunOptions::default()
            },
        )
        .map_err(|source| RunError::Mission {
            mission: mission.name.clone(),
            source,
        })?;
        let cell = plant.cell;
        tracing::info!(mission = %mission.name, verdict = ?report.verdict, sim_time_s = report.sim_time_s, "mission end");
        steps += cell.steps();
        solver.add(&cell, &scene.physics);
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
        solver,
        dt_s: scene.physics.dt_s,
        seed,
        state_hash: format!("{state_hash:016x}"),
        warnings,
        // Paths relative to the scene file's folder: the report does not depend on where
        // the checkout is (a generated scene without a file keeps them absolute).
        scene: match scene.source_folder() {
            Some(folder) => scene.to_toml_string_relative_to(&folder),
            None => scene.to_toml_string(),
        },
    })
}

/// The cell as a plant, telling an observer about every step, phase and capture.
struct Observed<'a> {
    cell: Cell,
    observer: &'a mut dyn Observer,
    /// The scene the cell was built from: its cameras.
    scene: &'a Scene,
    /// The run's seed, and the captures so far: each capture's noise is seeded by both.
    seed: u64,
    captures: u64,
    /// When each camera with a `rate_hz` captures next, s, in camera-name order.
    next_capture_s: Vec<f64>,
}

impl Observed<'_> {
    fn capture_now(&mut self, camera: &str) -> Option<vision::Capture> {
        let wall = Instant::now();
        let seed = self.seed.rotate_left(32) ^ self.captures;
        self.captures += 1;
        let capture = self.cell.capture(self.scene, camera, seed)?;
        self.observer
            .captured(&capture, wall.elapsed().as_secs_f64());
        Some(capture)
    }

    /// The captures that the cameras' `rate_hz` ask for by now.
    fn periodic_captures(&mut self) {
        let now = self.cell.time_s();
        let due: Vec<(usize, String, f64)> = self
            .scene
            .cameras
            .iter()
            .enumerate()
            .filter(|(i, (_, c))| c.rate_hz > 0.0 && now >= self.next_capture_s[*i])
            .map(|(i, (name, c))| (i, name.clone(), c.rate_hz))
            .collect();
        for (i, name, rate_hz) in due {
            self.next_capture_s[i] = now + 1.0 / rate_hz;
            self.capture_now(&name);
        }
    }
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
    fn run_conveyor(&mut self, name: &str, running: bool) -> bool {
        Plant::run_conveyor(&mut self.cell, name, running)
    }
    fn phase(&mut self, task: usize, phase: &str) {
        self.observer.phase(task, phase);
    }
    fn capture(&mut self, camera: &str) -> Option<vision::Capture> {
        self.capture_now(camera)
    }
    fn step(&mut self) -> Result<(), PlantError> {
        self.observer.stepping(&self.cell);
        Plant::step(&mut self.cell)?;
        self.observer.stepped(&self.cell);
        if !self.next_capture_s.is_empty() {
            self.periodic_captures();
        }
        Ok(())
    }
}

/// Plans `mission` on `cell` (freshly built from `scene`) as `runner::plan_mission` does,
/// with the cell's cameras in the loop as in a run (`--plan` of a scene whose perception is
/// the camera looks through it; the run's `seed` seeds the captures' noise).
pub fn plan_on_cell(
    cell: Cell,
    scene: &ValidScene,
    mission: &scene::Mission,
    model: &UrModel,
    seed: u64,
) -> Result<Result<runner::MissionPlan, runner::Failure>, runner::MissionError> {
    let mut observer = NoObserver;
    let mut plant = Observed {
        cell,
        observer: &mut observer,
        scene,
        seed,
        captures: 0,
        next_capture_s: scene.cameras.keys().map(|_| 0.0).collect(),
    };
    runner::plan_mission(
        &mut plant,
        scene,
        mission,
        model,
        &RunOptions {
            seed,
            ..RunOptions::default()
        },
    )
}

/// The robot's allowed-collision matrix as a mission's planner derives it on `cell` (freshly
/// built, at the home pose): its shapes at the open width and at every cube's, the scene's
/// largest cube held at the TCP, [`geometry::DEFAULT_SAMPLES`] configurations within
/// `model`'s limits, a pair `never` when it keeps [`geometry::SELF_CLEARANCE_M`]
/// (docs/self-collision.md). For `mission --plan` and the docs' check.
pub fn self_collision(scene: &Scene, cell: &Cell, model: &UrModel) -> geometry::SelfCollision {
    let mut variants = vec![cell.robot_shapes(model, scene.gripper.open_width_m)];
    for cube in scene.cubes.values() {
        variants.push(cell.robot_shapes(model, cube.size_m));
    }
    let largest = scene.cubes.values().map(|c| c.size_m).fold(0.0, f64::max);
    let input = geometry::SelfCollisionInput {
        variants: &variants,
        held: (largest > 0.0).then(|| {
            (
                model.tool0_from_tcp,
                geometry::Solid::new(&geometry::Shape::Cuboid {
                    half_extents_m: [largest / 2.0; 3],
                }),
            )
        }),
        start_q: Plant::arm_q(cell),
        lower_rad: model.limits.lower_rad,
        upper_rad: model.limits.upper_rad,
        samples: geometry::DEFAULT_SAMPLES,
        seed: geometry::DEFAULT_SEED,
        never_m: geometry::SELF_CLEARANCE_M,
    };
    geometry::SelfCollision::derive(&input, |q| model.base_from_dh_frames(q))
}
