//! The mission runner: plan, execute, watch and judge a scene's missions on any
//! [`control::Plant`].
//!
//! A mission is a list of tasks from the scene: pick a cube, place it on a table or on another
//! cube. Each task is planned before it moves ([`plan`]: grasp and place poses, IK branches,
//! collision-checked paths), then executed through the joint servo (`execute`: approach,
//! descend, close, lift, carry, place, release, retreat, with the cube re-measured in the hand
//! before the place), while the watch checks every step (`watch`: collisions, the arm's
//! protective stop, following errors, slips, drops, disturbed cubes). At the end, after a
//! settle with the gripper open and withdrawn, every cube is judged against a target computed
//! from the scene (`judge`). Before the first task moves, the whole mission is planned on
//! the start poses, so a mission that cannot be done is refused with the reason
//! (`ik_unreachable`, `singular_path`, `no_path`) before anything moves.
//!
//! It reads cube poses for its decisions only through [`control::Perception`], never writes
//! them, and knows nothing of rapier: the same code runs on the simulated cell and on a fake
//! plant. The watch and the judge read ground truth, as a test rig's sensors would. It
//! returns data and prints nothing (progress goes to `tracing`).

mod clearance;
pub mod episode;
mod execute;
mod failure;
mod inspect;
mod judge;
mod order;
mod perturb;
pub mod plan;
mod report;
mod rules;
mod sight;
mod support;
mod watch;

use std::collections::BTreeMap;

use control::{Plant, PlantError};
use kinematics::UrModel;
use nalgebra::Isometry3;
use scene::{Mission, Scene, ValidScene};

use crate::execute::{Exec, Stop};

pub use episode::{Episode, EpisodeAction, EpisodeObservation, EpisodeStatus};
pub use execute::{ARRIVAL_TOLERANCE_RAD, GRIP_SETTLE_S, GRIPPER_TIMEOUT_S, MOVE_SETTLE_S};
pub use failure::FailureKind;
pub use inspect::STOP_SETTLE_S;
pub use judge::tilt_deg;
pub use perturb::{MAX_PERTURB_DRAWS, perturbed};
pub use plan::{CARTESIAN_ACCEL_M_S2, PLACE_GAP_M, Phase, TaskPlan};
pub use report::{
    CubeResult, Failure, GraspReport, InspectionReport, MissionReport, PerceptionReport,
    PieceResult, TaskReport, TaskStatus, Verdict, short_number,
};
pub use rules::{SPOT_MARGIN_M, SPOT_SPACING_M};
pub use sight::{MATCH_GATE_M, classes_of};
pub use watch::{DROP_THRESHOLD_M, RELEASE_FALL_TOLERANCE_M, SLIP_THRESHOLD_M};

/// Why a mission could not run at all (as opposed to running and failing).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MissionError {
    /// The plant's state became non-finite or unstable.
    #[error("the simulation failed: {0}")]
    Plant(#[from] PlantError),
    /// The scene names something the plant does not have.
    #[error("the plant has no cube '{0}'")]
    UnknownCube(String),
    /// No [`perturbed`] start is valid: every draw of `[perturb]` leaves the layout invalid.
    #[error("{why}: {}{}", problems.first().map_or("", String::as_str), more(problems.len()))]
    InvalidScene {
        /// Why the scene changed, e.g. `no valid start in 100 draws of [perturb] (...)`.
        why: String,
        /// One line per problem, each naming the scene file and the key path.
        problems: Vec<String>,
    },
}

/// ` (and N more problems)` for a message that shows the first of `count` problems.
fn more(count: usize) -> String {
    match count {
        0 | 1 => String::new(),
        2 => " (and 1 more problem)".to_string(),
        n => format!(" (and {} more problems)", n - 1),
    }
}

/// Options of a run that are not part of the scene.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RunOptions {
    /// Seed of the perception noise (default 0).
    pub seed: u64,
    /// Cubes the controller itself put where the scene has them (a line's pieces already
    /// sorted): the camera perception believes them there without a look, as the controller
    /// that put them does.
    pub placed: Vec<String>,
}

fn check_cubes<P: Plant>(plant: &P, scene: &Scene) -> Result<(), MissionError> {
    for name in scene.cubes.keys() {
        if plant.cube_pose(name).is_none() {
            return Err(MissionError::UnknownCube(name.clone()));
        }
    }
    Ok(())
}

/// Plans every task of `mission` from the plant's current state, as the run does before
/// anything moves: each task from where the previous one leaves the arm and the cubes (the
/// cubes as perception sees them at the start, then at their planned targets). Nothing is
/// stepped. The plans in the order the tasks are done (see `order`), or the first task that
/// cannot be planned (with `time_s` 0).
pub fn plan_mission<P: Plant>(
    plant: &mut P,
    scene: &ValidScene,
    mission: &Mission,
    model: &UrModel,
    options: &RunOptions,
) -> Result<Result<MissionPlan, Failure>, MissionError> {
    check_cubes(plant, scene)?;
    if mission.inspect.is_some() {
        // An inspection is planned piece by piece, as each is seen.
        return Ok(Ok(MissionPlan {
            order: Vec::new(),
            plans: Vec::new(),
        }));
    }
    let mut exec = Exec::new(plant, scene, model, options);
    let mission = &expanded(&mut exec, mission)?;
    match preplan(&mut exec, mission, 0) {
        Ok(plans) => Ok(Ok(plans)),
        Err(Stop::Failed(f)) => Ok(Err(f)),
        Err(Stop::Error(e)) => Err(e),
    }
}

/// `mission`, its rules (if it has any) made into tasks from a first look.
fn expanded<P: Plant>(exec: &mut Exec<'_, P>, mission: &Mission) -> Result<Mission, MissionError> {
    if mission.rules.is_empty() {
        return Ok(mission.clone());
    }
    Ok(Mission {
        name: mission.name.clone(),
        tasks: next_round(exec, mission, &[])?,
        rules: Vec::new(),
        inspect: None,
    })
}

/// The tasks that the rules of `mission` make of a fresh look: the cubes it finds that none of
/// the tasks `done` moved.
fn next_round<P: Plant>(
    exec: &mut Exec<'_, P>,
    mission: &Mission,
    done: &[scene::Task],
) -> Result<Vec<scene::Task>, MissionError> {
    let (found, believed) = match exec.found_and_believed() {
        Ok(poses) => poses,
        Err(Stop::Error(e)) => return Err(e),
        Err(Stop::Failed(_)) => return Ok(Vec::new()),
    };
    Ok(rules::more_tasks(
        exec.scene, mission, &found, &believed, done,
    ))
}

/// The plans of a mission, in the order it is done.
#[derive(Debug, Clone, PartialEq)]
pub struct MissionPlan {
    /// The task indices (1-based) in the order they are done: the list's order, except
    /// where a task had to wait (`order`).
    pub order: Vec<usize>,
    /// Every task's plan, in that order.
    pub plans: Vec<TaskPlan>,
}

/// Plans the tasks of `mission` from `first` (0-based) on, from a fresh look (the earlier
/// ones are done).
fn preplan<P: Plant>(
    exec: &mut Exec<'_, P>,
    mission: &Mission,
    first: usize,
) -> Result<MissionPlan, Stop> {
    let mut seen = exec.observed_poses()?;
    exec.check_all_seen(&mission.tasks, first)?;
    let mut q = exec.hold_q();
    let mut plans = Vec::new();
    let mut remaining: Vec<usize> = (first..mission.tasks.len()).collect();
    let mut order = Vec::new();
    while !remaining.is_empty() {
        let i = match order::next_task(exec.scene, &mission.tasks, &remaining, &seen) {
            Ok(i) => i,
            Err(cycle) => {
                let first = cycle.first().map_or(remaining[0], |w| w.task);
                exec.task = first + 1;
                let detail = order::describe_cycle(&mission.tasks, &cycle);
                let cube = mission.tasks[first].cube.clone();
                return Err(Stop::Failed(exec.failure(
                    FailureKind::NoOrder,
                    Some(&cube),
                    detail,
                )));
            }
        };
        remaining.retain(|&j| j != i);
        order.push(i + 1);
        let task = &mission.tasks[i];
        exec.task = i + 1;
        let planned = exec
            .planner
            .plan_task(task, &seen, &q)
            .map_err(|e| Stop::Failed(exec.failure(e.kind, Some(&task.cube), e.detail)))?;
        plans.push(planned.to_plan(i + 1, &task.cube));
        let place_end = planned.place.place.q_goal();
        let tcp_from_cube = planned.pick.tcp_from_cube;
        let mut at_target: Isometry3<f64> = exec.planner.world_from_tcp(&place_end) * tcp_from_cube;
        at_target.translation.vector.z = planned.place.target.z;
        seen.insert(task.cube.clone(), at_target);
        q = planned.place.retreat.q_goal();
    }
    exec.task = 0;
    Ok(MissionPlan { order, plans })
}

/// Executes one mission on `plant`, which must be freshly built from `scene`.
///
/// The scene is a [`ValidScene`], so it is not checked again: one changed after loading
/// must be validated again ([`Scene::validated`]) before it can run.
pub fn run_mission<P: Plant>(
    plant: &mut P,
    scene: &ValidScene,
    mission: &Mission,
    model: &UrModel,
    options: &RunOptions,
) -> Result<MissionReport, MissionError> {
    check_cubes(plant, scene)?;
    if let Some(inspect) = &mission.inspect {
        return inspect::run(plant, scene, mission, inspect, model, options);
    }
    let mut exec = Exec::new(plant, scene, model, options);
    let rules = mission;
    let mut mission = expanded(&mut exec, rules)?;
    let mut failures = Vec::new();
    let mut tasks: Vec<TaskReport> = mission
        .tasks
        .iter()
        .enumerate()
        .map(|(i, t)| TaskReport::not_attempted(i + 1, &t.cube))
        .collect();
    let mut order = Vec::new();
    let mut first = 0;
    // A mission by rule goes on in rounds: after its tasks, a fresh look, and tasks for the
    // cubes found then that no task has moved, until a look finds none.
    while run_round(
        &mut exec,
        &mission,
        first,
        &mut tasks,
        &mut order,
        &mut failures,
    )? {
        if rules.rules.is_empty() {
            break;
        }
        let next = next_round(&mut exec, rules, &mission.tasks)?;
        if next.is_empty() {
            break;
        }
        first = mission.tasks.len();
        for task in next {
            tasks.push(TaskReport::not_attempted(
                mission.tasks.len() + 1,
                &task.cube,
            ));
            mission.tasks.push(task);
        }
    }
    if !rules.rules.is_empty() && failures.is_empty() {
        // The judge's view (the truth), as the report's: cubes of a rule's colour the camera
        // never found, away from their rule's table.
        let truth: BTreeMap<String, Isometry3<f64>> = scene
            .cubes
            .keys()
            .filter_map(|n| Some((n.clone(), exec.plant.cube_pose(n)?)))
            .collect();
        // (A cube the look found but the rules gave no free spot is left, and logged.)
        for cube in rules::never_found(scene, rules, &mission.tasks, &truth) {
            let Some(why) = exec.unseen_why(&cube) else {
                continue;
            };
            let detail = format!("cube {cube} of a rule's colour never seen: {why}");
            failures.push(exec.failure(FailureKind::NotSeen, Some(&cube), detail));
        }
    }
    let mission = &mission;
    // Settle before judging (the gripper was opened and withdrawn by the last task, or the
    // arm stopped where a failure left it); a mission out of time is judged as it stands.
    exec.task_deadline_s = f64::INFINITY;
    exec.task = 0;
    if exec.plant.time_s() <= exec.mission_deadline_s {
        exec.watch.task_cube = None;
        exec.plant.phase(0, "settle");
        match exec.settle(scene.verdict.settle_s) {
            Ok(found) => failures.extend(found),
            Err(Stop::Failed(f)) => failures.push(f),
            Err(Stop::Error(e)) => return Err(e),
        }
        if let Some(f) = exec.watch.disturbance.take() {
            failures.push(exec.failure(f.kind, f.cube.as_deref(), f.detail));
        }
    }
    let now = exec.now();
    let cubes = judge::judge(&*exec.plant, scene, mission, &tasks, now, &mut failures);
    failures.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
    dedup_failures(&mut failures);
    let verdict = if failures.is_empty() && cubes.iter().all(|c| c.ok) {
        Verdict::Pass
    } else {
        Verdict::Fail
    };
    Ok(MissionReport {
        name: mission.name.clone(),
        verdict,
        cubes,
        tasks,
        failures,
        sim_time_s: exec.plant.time_s() - exec.t0_s,
        steps: exec.steps,
        order,
        inspection: None,
    })
}

/// Plans and runs the tasks of `mission` from `first` (0-based) on, in the order the plan
/// gives (appended to `order`), each into its report in `tasks`; the failures into
/// `failures`. Whether every one of them ran without a failure or a disturbance.
fn run_round<P: Plant>(
    exec: &mut Exec<'_, P>,
    mission: &Mission,
    first: usize,
    tasks: &mut [TaskReport],
    order: &mut Vec<usize>,
    failures: &mut Vec<Failure>,
) -> Result<bool, MissionError> {
    let plan = match preplan(exec, mission, first) {
        Err(Stop::Failed(f)) => {
            if let Some(t) = f.task.and_then(|i| tasks.get_mut(i - 1)) {
                t.status = TaskStatus::Failed;
            }
            failures.push(f);
            return Ok(false);
        }
        Err(Stop::Error(e)) => return Err(e),
        Ok(plan) => plan,
    };
    order.extend(&plan.order);
    for i in plan.order.iter().map(|n| n - 1) {
        let task = &mission.tasks[i];
        tracing::info!(mission = %mission.name, task = i + 1, cube = %task.cube, "task");
        exec.task_deadline_s = exec.plant.time_s() + exec.scene.limits.task_timeout_s;
        tasks[i].status = TaskStatus::Failed;
        match exec.run_task(i + 1, task, &mut tasks[i]) {
            Ok(()) => {}
            Err(Stop::Failed(f)) => {
                tracing::warn!(kind = %f.kind, detail = %f.detail, "task failed");
                failures.append(&mut exec.pending);
                if let Some(held) = exec.watch.held.as_ref() {
                    tasks[i].grasp = Some(held.grasp.clone());
                }
                failures.push(f);
                return Ok(false);
            }
            Err(Stop::Error(e)) => return Err(e),
        }
        let pending = std::mem::take(&mut exec.pending);
        let disturbed = exec.watch.disturbance.take();
        let stop = !pending.is_empty() || disturbed.is_some();
        failures.extend(pending);
        if let Some(f) = disturbed {
            failures.push(exec.failure(f.kind, f.cube.as_deref(), f.detail));
        }
        if stop {
            return Ok(false);
        }
    }
    Ok(true)
}

/// One failure per kind and cube: a disturbance seen during a task and again after the
/// settle, or a drop during the settle of a cube the judge finds fallen, are one event.
fn dedup_failures(failures: &mut Vec<Failure>) {
    let mut seen = BTreeMap::new();
    failures.retain(|f| seen.insert((f.kind, f.cube.clone()), ()).is_none());
}
