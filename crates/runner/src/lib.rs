//! The mission runner: plan, execute, check and report a scene's missions on any
//! [`control::Plant`].
//!
//! A mission is a list of tasks from the scene: pick a cube, place it on a table or on another
//! cube. Each task is a top-down grasp: approach above the cube, descend in a straight line,
//! close with the scene's force, lift, carry at a safe height, re-measure the cube in the hand,
//! descend, open, retreat. Every step is watched: a cube that moves in the hand is a `slip`,
//! one that leaves it a `drop`, fingers that close on nothing a `missed_grasp`, an arm that
//! touches a table a `collision`, a budget exceeded a `timeout`. At the end, after a settle
//! with the gripper open and withdrawn, every cube is judged against a target computed from
//! the scene (a stacked cube's target is the top of the cube beneath it).
//!
//! It reads cube poses only through [`control::Perception`], never writes them, and knows
//! nothing of rapier: the same code runs on the simulated cell and on a fake plant. It returns
//! data and prints nothing (progress goes to `tracing`).

mod report;

use std::collections::BTreeMap;

use control::{
    ArmCommand, CartesianMove, GraspState, GripperCommand, GripperMonitor, GripperMonitorOptions,
    JointMove, JointSample, JointServo, Perception, PerceptionOptions, PlanError, Plant,
    PlantError, Trajectory, plan_joint_move_to_pose,
};
use kinematics::{Joints, UrModel};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use scene::{Mission, Place, Scene, Task};

pub use report::{CubeResult, Failure, FailureKind, MissionReport, Verdict};

/// A held cube that moved more than this relative to the TCP has slipped, m.
pub const SLIP_THRESHOLD_M: f64 = 0.005;
/// A held cube farther than this from where it was grasped has been dropped, m.
pub const DROP_THRESHOLD_M: f64 = 0.03;
/// Gap left between a placed cube's bottom and its support when the fingers open, m.
pub const PLACE_GAP_M: f64 = 0.001;
/// Time the fingers squeeze before the lift, so the grip is fully built, s.
pub const GRIP_SETTLE_S: f64 = 0.3;
/// Time the arm holds still after a trajectory ends before the next one starts, s.
pub const MOVE_SETTLE_S: f64 = 0.15;
/// TCP acceleration on straight-line moves, m/s^2.
pub const CARTESIAN_ACCEL_M_S2: f64 = 0.5;
/// Longest the gripper may take to open or close before the task times out, s.
pub const GRIPPER_TIMEOUT_S: f64 = 5.0;

/// Why a mission could not run at all (as opposed to running and failing).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RunError {
    /// The plant's state became non-finite or unstable.
    #[error("the simulation failed: {0}")]
    Plant(#[from] PlantError),
    /// The scene names something the plant does not have.
    #[error("the plant has no cube '{0}'")]
    UnknownCube(String),
    /// The scene given to [`run_mission`] does not validate: it was changed after loading
    /// (a [`perturbed`] start with no valid draw, a sweep's variant).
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
}

/// A task stopped early: a failure to report, or an error that ends the run.
enum Stop {
    Failed(Failure),
    Error(RunError),
}

impl From<PlantError> for Stop {
    fn from(e: PlantError) -> Self {
        Stop::Error(RunError::Plant(e))
    }
}

/// The cube currently in the hand, and how it sat when the grip was made.
#[derive(Clone, Debug)]
struct Held {
    cube: String,
    tcp_from_cube: Isometry3<f64>,
}

/// Validates a scene changed after loading (a [`perturbed`] start, a sweep's variant) before
/// a plant is built from it: [`RunError::InvalidScene`] says why it changed.
pub fn check_scene(scene: &Scene) -> Result<(), RunError> {
    scene.validate().map_err(|e| {
        let p = &scene.perturb;
        let why = if p.position_m != 0.0 || p.yaw_rad != 0.0 {
            format!(
                "no valid start in {MAX_PERTURB_DRAWS} draws of [perturb] \
                 (position_m = {}, yaw_rad = {})",
                p.position_m, p.yaw_rad
            )
        } else {
            "the scene changed after loading is invalid".to_string()
        };
        RunError::InvalidScene {
            why,
            problems: e.lines(),
        }
    })
}

/// Executes one mission on `plant`, which must be freshly built from `scene`.
///
/// The scene is validated first ([`Scene::validate`]): one changed after loading and no
/// longer valid is an error, not a run.
pub fn run_mission<P: Plant>(
    plant: &mut P,
    scene: &Scene,
    mission: &Mission,
    model: &UrModel,
    options: &RunOptions,
) -> Result<MissionReport, RunError> {
    check_scene(scene)?;
    for name in scene.cubes.keys() {
        if plant.cube_pose(name).is_none() {
            return Err(RunError::UnknownCube(name.clone()));
        }
    }
    let mut exec = Exec::new(plant, scene, model, options);
    let mut failures = Vec::new();
    // Tasks that ran to the end; a cube whose task never finished is judged (not ok) but
    // gets no failure of its own: the failure that stopped the mission explains it.
    let mut done = 0;
    match exec.check_reachable(mission) {
        Some(f) => failures.push(f),
        None => {
            for (i, task) in mission.tasks.iter().enumerate() {
                tracing::info!(mission = %mission.name, task = i + 1, cube = %task.cube, "task");
                exec.task_deadline_s = exec.plant.time_s() + scene.limits.task_timeout_s;
                exec.task = i + 1;
                match exec.pick_and_place(task) {
                    Ok(()) => done = i + 1,
                    Err(Stop::Failed(f)) => {
                        tracing::warn!(kind = %f.kind, detail = %f.detail, "task failed");
                        failures.push(f);
                        break;
                    }
                    Err(Stop::Error(e)) => return Err(e),
                }
                if let Some(f) = exec.take_disturbance() {
                    failures.push(f);
                    break;
                }
            }
        }
    }
    // Withdraw (open, retreat happened in the task) and settle before judging; a mission
    // out of time is judged as it stands (settling would only report the timeout again).
    exec.held = None;
    exec.task_deadline_s = f64::INFINITY;
    if exec.plant.time_s() <= exec.mission_deadline_s {
        exec.phase("settle");
        match exec.settle(scene.verdict.settle_s) {
            Ok(()) => {}
            Err(Stop::Failed(f)) => failures.push(f),
            Err(Stop::Error(e)) => return Err(e),
        }
    }
    let cubes = exec.judge(mission, done, &mut failures);
    failures.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
    let verdict = if failures.is_empty() && cubes.iter().all(|c| c.ok) {
        Verdict::Pass
    } else {
        Verdict::Fail
    };
    Ok(MissionReport {
        name: mission.name.clone(),
        verdict,
        cubes,
        failures,
        sim_time_s: exec.plant.time_s() - exec.t0_s,
        steps: exec.steps,
    })
}

/// The execution state of one mission.
struct Exec<'a, P: Plant> {
    plant: &'a mut P,
    scene: &'a Scene,
    model: &'a UrModel,
    servo: JointServo,
    perception: Perception,
    monitor: GripperMonitor,
    gripper: GripperCommand,
    /// The desired joint state the servo tracks when no trajectory runs.
    hold: JointSample,
    held: Option<Held>,
    /// Poses of the cubes not being handled, at the start of the current task.
    watched: BTreeMap<String, Isometry3<f64>>,
    disturbance: Option<Failure>,
    task_deadline_s: f64,
    mission_deadline_s: f64,
    /// The current task, 1-based (0 before the first).
    task: usize,
    t0_s: f64,
    steps: u64,
}

impl<'a, P: Plant> Exec<'a, P> {
    fn new(plant: &'a mut P, scene: &'a Scene, model: &'a UrModel, options: &RunOptions) -> Self {
        let q = plant.arm_q();
        let t0_s = plant.time_s();
        let gripper = GripperCommand {
            width_m: scene.gripper.open_width_m,
            force_n: scene.gripper.force_n,
            speed_m_s: scene.gripper.speed_m_s,
        };
        plant.command_gripper(&gripper);
        Self {
            plant,
            scene,
            model,
            servo: JointServo::default(),
            perception: Perception::new(PerceptionOptions {
                position_noise_m: scene.perception.position_noise_m,
                yaw_noise_rad: scene.perception.yaw_noise_rad,
                seed: options.seed,
            }),
            monitor: GripperMonitor::new(GripperMonitorOptions::default()),
            gripper,
            hold: JointSample::at_rest(q),
            held: None,
            watched: BTreeMap::new(),
            disturbance: None,
            task_deadline_s: f64::INFINITY,
            mission_deadline_s: t0_s + scene.limits.mission_timeout_s,
            task: 0,
            t0_s,
            steps: 0,
        }
    }

    fn now(&self) -> f64 {
        self.plant.time_s() - self.t0_s
    }

    fn fail(&self, kind: FailureKind, cube: Option<&str>, detail: impl Into<String>) -> Stop {
        Stop::Failed(Failure {
            kind,
            cube: cube.map(str::to_string),
            time_s: self.now(),
            detail: detail.into(),
        })
    }

    /// Where every cube of the scene is now (ground truth: for judging and watching, not for
    /// the controller's decisions, which go through [`Self::observe`]).
    fn cube_poses(&self) -> BTreeMap<String, Isometry3<f64>> {
        self.scene
            .cubes
            .keys()
            .filter_map(|n| Some((n.clone(), self.plant.cube_pose(n)?)))
            .collect()
    }

    /// The controller's view of every cube (through the perception model).
    fn observed_poses(&mut self) -> Result<BTreeMap<String, Isometry3<f64>>, Stop> {
        let names: Vec<String> = self.scene.cubes.keys().cloned().collect();
        let mut out = BTreeMap::new();
        for name in names {
            let pose = self.observe(&name)?;
            out.insert(name, pose);
        }
        Ok(out)
    }

    fn cube_size(&self, name: &str) -> f64 {
        self.scene.cubes.get(name).map(|c| c.size_m).unwrap_or(0.05)
    }

    /// The controller's view of a cube (through the perception model).
    fn observe(&mut self, name: &str) -> Result<Isometry3<f64>, Stop> {
        let truth = self
            .plant
            .cube_pose(name)
            .ok_or_else(|| Stop::Error(RunError::UnknownCube(name.to_string())))?;
        let size = self.cube_size(name);
        Ok(self.perception.observe_pose(&truth, size).world_from_cube)
    }

    fn world_from_tcp(&self, q: &Joints) -> Isometry3<f64> {
        self.plant.world_from_base() * self.model.base_from_tcp(q)
    }

    // --- Planning -------------------------------------------------------------------------

    /// The TCP pose for a top-down grasp of a cube at `world_from_cube`: TCP z down, the
    /// fingers closing along one of the cube's face normals, the one of the four nearest the
    /// current wrist orientation.
    fn grasp_pose(&self, world_from_cube: &Isometry3<f64>, q_ref: &Joints) -> Isometry3<f64> {
        let current = self.world_from_tcp(q_ref).rotation;
        let cube_yaw = yaw_of(&world_from_cube.rotation);
        let down = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
        let best = (0..4)
            .map(|k| {
                let yaw = cube_yaw + f64::from(k) * std::f64::consts::FRAC_PI_2;
                UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw) * down
            })
            .min_by(|a, b| a.angle_to(&current).total_cmp(&b.angle_to(&current)))
            .unwrap_or(down);
        Isometry3::from_parts(Translation3::from(world_from_cube.translation.vector), best)
    }

    /// The target centre of a task's cube, from a map of where cubes are (or will be).
    fn place_target(&self, task: &Task, cubes: &BTreeMap<String, Isometry3<f64>>) -> Vector3<f64> {
        let size = self.cube_size(&task.cube);
        let offset = Vector3::new(task.offset_m[0], task.offset_m[1], 0.0);
        match &task.place {
            Place::Table { table, at_m } => {
                let t = &self.scene.tables[table];
                Vector3::new(
                    t.center_m[0] + at_m[0],
                    t.center_m[1] + at_m[1],
                    t.top_z_m + size / 2.0,
                ) + offset
            }
            Place::OnCube { on } => {
                let below = cubes
                    .get(on)
                    .map(|p| p.translation.vector)
                    .unwrap_or_default();
                below + Vector3::new(0.0, 0.0, (self.cube_size(on) + size) / 2.0) + offset
            }
        }
    }

    /// Height of the TCP while carrying between two poses: above both by the approach height
    /// and above every cube top and table top on the way by the carry clearance.
    fn carry_z(&self, a: &Isometry3<f64>, b: &Isometry3<f64>, held_size: f64) -> f64 {
        let approach = self.scene.motion.approach_height_m;
        let mut z = a.translation.z.max(b.translation.z) + approach;
        let tallest = self
            .scene
            .cubes
            .keys()
            .filter_map(|n| {
                let p = self.plant.cube_pose(n)?;
                Some(p.translation.z + self.cube_size(n) / 2.0)
            })
            .fold(0.0, f64::max);
        // The held cube hangs about half its size below the TCP.
        z = z.max(tallest + self.scene.motion.carry_clearance_m + held_size / 2.0);
        z
    }

    /// Before moving: every grasp and place pose of the mission (using planned targets for
    /// cubes moved earlier) must have an IK solution within the limits.
    fn check_reachable(&self, mission: &Mission) -> Option<Failure> {
        let mut cubes = self.cube_poses();
        let q_home = self.plant.arm_q();
        let world_from_base = self.plant.world_from_base();
        for (i, task) in mission.tasks.iter().enumerate() {
            let pick = cubes
                .get(&task.cube)
                .copied()
                .unwrap_or_else(Isometry3::identity);
            let grasp = self.grasp_pose(&pick, &q_home);
            let target = self.place_target(task, &cubes);
            let mut place = grasp;
            place.translation = Translation3::from(target);
            let approach = Vector3::new(0.0, 0.0, self.scene.motion.approach_height_m);
            for (what, pose) in [
                ("grasp", grasp),
                ("pre-grasp", shifted(&grasp, approach)),
                ("place", place),
                ("pre-place", shifted(&place, approach)),
            ] {
                let base_from_tcp = world_from_base.inverse() * pose;
                let result = self.model.ik_tcp(&base_from_tcp, q_home[5]);
                let ok = self.model.nearest_within_limits(&result, &q_home).is_some();
                if !ok {
                    let reason = result
                        .unreachable()
                        .map(|u| u.to_string())
                        .unwrap_or_else(|| "no solution within the joint limits".into());
                    let p = pose.translation.vector;
                    return Some(Failure {
                        kind: FailureKind::IkUnreachable,
                        cube: Some(task.cube.clone()),
                        time_s: 0.0,
                        detail: format!(
                            "task {} ({}): {what} pose ({:.3}, {:.3}, {:.3}) m is unreachable: {reason}",
                            i + 1,
                            task.cube,
                            p.x,
                            p.y,
                            p.z
                        ),
                    });
                }
            }
            let mut placed = pick;
            placed.translation = Translation3::from(target);
            cubes.insert(task.cube.clone(), placed);
        }
        None
    }

    // --- Execution ------------------------------------------------------------------------

    fn pick_and_place(&mut self, task: &Task) -> Result<(), Stop> {
        let name = task.cube.as_str();
        self.watched = self.cube_poses();
        self.watched.remove(name);
        let size = self.cube_size(name);

        // Approach: above the cube, fingers open.
        let world_from_cube = self.observe(name)?;
        let q = self.hold.q;
        let grasp = self.grasp_pose(&world_from_cube, &q);
        let target = {
            let seen = self.observed_poses()?;
            self.place_target(task, &seen)
        };
        let mut place_guess = grasp;
        place_guess.translation = Translation3::from(target);
        let carry_z = self.carry_z(&grasp, &place_guess, size);
        let above_grasp = at_z(&grasp, carry_z);
        self.phase("approach");
        self.open(self.scene.gripper.open_width_m);
        self.joint_move(&above_grasp, Some(name))?;
        self.wait_gripper(false, name)?;

        // Descend and grasp.
        self.phase("descend");
        self.line(&grasp, Some(name))?;
        self.phase("close");
        self.close(name)?;
        let q = self.plant.arm_q();
        let tcp = self.world_from_tcp(&q);
        let cube_now = self.observe(name)?;
        self.held = Some(Held {
            cube: name.to_string(),
            tcp_from_cube: tcp.inverse() * cube_now,
        });

        // Lift, carry, re-measure in the hand.
        self.phase("lift");
        self.line(&above_grasp, Some(name))?;
        let carry_orientation = self.world_from_tcp(&self.hold.q).rotation;
        let mut above_place = Isometry3::from_parts(Translation3::from(target), carry_orientation);
        above_place.translation.vector.z = carry_z;
        // Where the cube sits in the hand now, so the TCP goal puts the cube (not the TCP)
        // on the target.
        let correction = |exec: &mut Self| -> Result<Vector3<f64>, Stop> {
            let cube = exec.observe(name)?;
            let tcp = exec.world_from_tcp(&exec.plant.arm_q());
            Ok(tcp.translation.vector - cube.translation.vector)
        };
        let c = correction(self)?;
        above_place.translation.vector.x = target.x + c.x;
        above_place.translation.vector.y = target.y + c.y;
        self.phase("carry");
        self.joint_move(&above_place, Some(name))?;

        // Final descent, with the target re-read (the cube beneath may have moved) and the cube
        // re-measured in the hand.
        let target = {
            let seen = self.observed_poses()?;
            self.place_target(task, &seen)
        };
        let c = correction(self)?;
        let release_z = target.z + PLACE_GAP_M + task.release_height_m;
        let place = Isometry3::from_parts(
            Translation3::new(target.x + c.x, target.y + c.y, release_z + c.z),
            carry_orientation,
        );
        self.phase("place");
        self.line(&place, Some(name))?;

        // Release and retreat.
        self.phase("release");
        self.held = None;
        self.open(self.scene.gripper.open_width_m);
        self.wait_gripper(false, name)?;
        let retreat = at_z(
            &place,
            carry_z.max(place.translation.z + self.scene.motion.approach_height_m),
        );
        self.phase("retreat");
        self.line(&retreat, None)?;
        Ok(())
    }

    fn phase(&mut self, phase: &str) {
        tracing::debug!(task = self.task, phase, t = self.now(), "phase");
        self.plant.phase(self.task, phase);
    }

    fn plan_failure(&self, e: PlanError, cube: Option<&str>, what: &str) -> Stop {
        let kind = match e {
            PlanError::Unreachable { .. } => FailureKind::IkUnreachable,
            _ => FailureKind::SingularPath,
        };
        self.fail(kind, cube, format!("{what}: {e}"))
    }

    fn joint_move(
        &mut self,
        world_from_tcp: &Isometry3<f64>,
        cube: Option<&str>,
    ) -> Result<(), Stop> {
        let base_from_tcp = self.plant.world_from_base().inverse() * world_from_tcp;
        let m = &self.scene.motion;
        let traj: JointMove = plan_joint_move_to_pose(
            self.model,
            self.hold.q,
            base_from_tcp,
            m.joint_speed_rad_s,
            m.joint_accel_rad_s2,
        )
        .map_err(|e| self.plan_failure(e, cube, "joint move"))?;
        self.follow(&traj)
    }

    fn line(&mut self, world_from_tcp: &Isometry3<f64>, cube: Option<&str>) -> Result<(), Stop> {
        let base_from_tcp = self.plant.world_from_base().inverse() * world_from_tcp;
        tracing::debug!(
            from = ?self.world_from_tcp(&self.hold.q).translation.vector.as_slice(),
            to = ?world_from_tcp.translation.vector.as_slice(),
            "line"
        );
        let traj = CartesianMove::plan(
            self.model,
            self.hold.q,
            base_from_tcp,
            self.scene.motion.cartesian_speed_m_s,
            CARTESIAN_ACCEL_M_S2,
        )
        .map_err(|e| self.plan_failure(e, cube, "straight-line move"))?;
        self.follow(&traj)
    }

    fn follow(&mut self, traj: &dyn Trajectory) -> Result<(), Stop> {
        let start = self.plant.time_s();
        let duration = traj.duration_s();
        loop {
            let t = self.plant.time_s() - start;
            if t > duration + MOVE_SETTLE_S {
                break;
            }
            self.hold = traj.sample(t + self.plant.dt_s());
            self.tick()?;
        }
        self.hold = JointSample::at_rest(traj.q_goal());
        Ok(())
    }

    fn open(&mut self, width_m: f64) {
        self.gripper = GripperCommand {
            width_m,
            force_n: self.scene.gripper.force_n,
            speed_m_s: self.scene.gripper.speed_m_s,
        };
        self.plant.command_gripper(&self.gripper);
        self.monitor.reset();
    }

    fn close(&mut self, cube: &str) -> Result<(), Stop> {
        self.gripper = GripperCommand {
            width_m: 0.0,
            force_n: self.scene.gripper.force_n,
            speed_m_s: self.scene.gripper.speed_m_s,
        };
        self.plant.command_gripper(&self.gripper);
        self.monitor.reset();
        self.wait_gripper(true, cube)?;
        let until = self.plant.time_s() + GRIP_SETTLE_S;
        while self.plant.time_s() < until {
            self.tick()?;
        }
        Ok(())
    }

    /// Steps until the gripper stalls on an object (`closing`) or reaches its width.
    fn wait_gripper(&mut self, closing: bool, cube: &str) -> Result<(), Stop> {
        let until = self.plant.time_s() + GRIPPER_TIMEOUT_S;
        loop {
            let state = self.monitor.update_from_width(
                &self.gripper,
                self.plant.gripper_width_m(),
                self.plant.dt_s(),
            );
            match (closing, state) {
                (true, GraspState::Stalled { .. }) => return Ok(()),
                (true, GraspState::ClosedFully) => {
                    return Err(self.fail(
                        FailureKind::MissedGrasp,
                        Some(cube),
                        format!(
                            "the fingers closed to {:.1} mm: nothing between them",
                            self.plant.gripper_width_m() * 1e3
                        ),
                    ));
                }
                (false, GraspState::Open) => return Ok(()),
                (false, GraspState::Stalled { width_m }) => {
                    return Err(self.fail(
                        FailureKind::Collision,
                        Some(cube),
                        format!(
                            "the fingers stopped at {:.1} mm while opening",
                            width_m * 1e3
                        ),
                    ));
                }
                _ => {}
            }
            if self.plant.time_s() > until {
                return Err(self.fail(
                    FailureKind::Timeout,
                    Some(cube),
                    format!("the gripper did not finish within {GRIPPER_TIMEOUT_S} s"),
                ));
            }
            self.tick()?;
        }
    }

    fn settle(&mut self, seconds: f64) -> Result<(), Stop> {
        let until = self.plant.time_s() + seconds;
        while self.plant.time_s() < until {
            self.tick()?;
        }
        Ok(())
    }

    /// One control step: servo, step the plant, watch for failures.
    fn tick(&mut self) -> Result<(), Stop> {
        let dt = self.plant.dt_s();
        let q = self.plant.arm_q();
        let command: ArmCommand = self.servo.step(&self.hold.q, &self.hold.qd, &q, dt);
        // Never hand the plant a non-finite target (rapier's motor constraints can panic on
        // one): it means the measured state or the plan went non-finite.
        let finite = |j: &Joints| j.iter().all(|x| x.is_finite());
        if !(finite(&command.q_target) && finite(&command.qd_target)) {
            return Err(Stop::Error(RunError::Plant(PlantError::NonFinite {
                step: self.steps + 1,
                body: "arm command".to_string(),
            })));
        }
        self.plant.command_arm(&command);
        self.plant.step()?;
        self.steps += 1;
        let now = self.plant.time_s();
        if now > self.mission_deadline_s {
            return Err(self.fail(
                FailureKind::Timeout,
                self.held.as_ref().map(|h| h.cube.as_str()),
                format!(
                    "the mission exceeded {} s",
                    self.scene.limits.mission_timeout_s
                ),
            ));
        }
        if now > self.task_deadline_s {
            return Err(self.fail(
                FailureKind::Timeout,
                self.held.as_ref().map(|h| h.cube.as_str()),
                format!("the task exceeded {} s", self.scene.limits.task_timeout_s),
            ));
        }
        if let Some(contact) = self.plant.robot_table_contacts().into_iter().next() {
            return Err(self.fail(FailureKind::Collision, None, contact));
        }
        if let Some(held) = self.held.clone() {
            let cube = self
                .plant
                .cube_pose(&held.cube)
                .unwrap_or_else(Isometry3::identity);
            let tcp = self.world_from_tcp(&self.plant.arm_q());
            let expected = tcp * held.tcp_from_cube;
            let moved = (cube.translation.vector - expected.translation.vector).norm();
            if moved > DROP_THRESHOLD_M {
                return Err(self.fail(
                    FailureKind::Drop,
                    Some(&held.cube),
                    format!(
                        "the cube is {:.1} mm from where the hand holds it",
                        moved * 1e3
                    ),
                ));
            }
            if moved > SLIP_THRESHOLD_M {
                return Err(self.fail(
                    FailureKind::Slip,
                    Some(&held.cube),
                    format!(
                        "the cube moved {:.1} mm in the hand (grip {} N, pad friction {})",
                        moved * 1e3,
                        self.scene.gripper.force_n,
                        self.scene.gripper.pad_friction
                    ),
                ));
            }
        }
        if self.disturbance.is_none() {
            for (name, start) in &self.watched {
                let Some(now_pose) = self.plant.cube_pose(name) else {
                    continue;
                };
                let moved = (now_pose.translation.vector - start.translation.vector).norm();
                if moved > self.scene.verdict.disturb_tolerance_m {
                    self.disturbance = Some(Failure {
                        kind: FailureKind::Disturbed,
                        cube: Some(name.clone()),
                        time_s: self.plant.time_s() - self.t0_s,
                        detail: format!(
                            "moved {:.1} mm while another cube was handled",
                            moved * 1e3
                        ),
                    });
                }
            }
        }
        Ok(())
    }

    fn take_disturbance(&mut self) -> Option<Failure> {
        self.disturbance.take()
    }

    // --- Judging --------------------------------------------------------------------------

    /// Judges every cube against its target: the last task's place for moved cubes (a stacked
    /// cube's target is the top of the cube beneath, where that cube is now), the start pose
    /// for the others.
    fn judge(
        &mut self,
        mission: &Mission,
        done: usize,
        failures: &mut Vec<Failure>,
    ) -> Vec<CubeResult> {
        let finals = self.cube_poses();
        let v = &self.scene.verdict;
        let now = self.now();
        let mut out = Vec::new();
        for (name, cube) in &self.scene.cubes {
            let last_index = mission.tasks.iter().rposition(|t| &t.cube == name);
            let last_task = last_index.map(|i| &mission.tasks[i]);
            let unfinished = last_index.is_some_and(|i| i >= done);
            let target = match last_task {
                Some(task) => {
                    // A deliberate release offset is an experiment, not a target.
                    let mut t = task.clone();
                    t.offset_m = [0.0, 0.0];
                    self.place_target(&t, &finals)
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
            let (lin, _) = self.plant.cube_speed(name).unwrap_or((0.0, 0.0));
            let at_rest = lin < v.rest_speed_m_s;
            let placed = error_xy <= v.tolerance_xy_m && error_z.abs() <= v.tolerance_z_m;
            let upright = tilt <= v.tilt_tolerance_deg;
            let ok = placed && upright && at_rest;
            let fell = last_task.is_some() && error_z < -cube.size_m / 2.0;
            if unfinished {
                // Not placed because the mission stopped earlier (it may still hang in the
                // closed gripper): no failure of its own, the one that stopped it explains.
            } else if !upright || fell {
                failures.push(Failure {
                    kind: FailureKind::Topple,
                    cube: Some(name.clone()),
                    time_s: now,
                    detail: if upright {
                        format!("fell {:.1} mm below its target", -error_z * 1e3)
                    } else {
                        format!("tilted {tilt:.1} deg after the settle")
                    },
                });
            } else if !at_rest {
                failures.push(Failure {
                    kind: FailureKind::NotSettled,
                    cube: Some(name.clone()),
                    time_s: now,
                    detail: format!("still moving at {:.1} mm/s after the settle", lin * 1e3),
                });
            } else if !placed && last_task.is_some() {
                failures.push(Failure {
                    kind: FailureKind::Misplaced,
                    cube: Some(name.clone()),
                    time_s: now,
                    detail: format!(
                        "{:.1} mm from the target in xy, {:+.1} mm in z",
                        error_xy * 1e3,
                        error_z * 1e3
                    ),
                });
            } else if !placed {
                failures.push(Failure {
                    kind: FailureKind::Disturbed,
                    cube: Some(name.clone()),
                    time_s: now,
                    detail: format!("moved {:.1} mm from its start", error_xy * 1e3),
                });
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
            });
        }
        out
    }
}

fn shifted(pose: &Isometry3<f64>, by: Vector3<f64>) -> Isometry3<f64> {
    let mut p = *pose;
    p.translation.vector += by;
    p
}

fn at_z(pose: &Isometry3<f64>, z: f64) -> Isometry3<f64> {
    let mut p = *pose;
    p.translation.vector.z = z;
    p
}

/// Yaw of a rotation about world z, taken from the x axis projected on the ground plane,
/// modulo quarter turns of a cube (any face normal will do).
fn yaw_of(rotation: &UnitQuaternion<f64>) -> f64 {
    let x = rotation * Vector3::x();
    x.y.atan2(x.x)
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

/// How many perturbations [`perturbed`] draws, at most, looking for a valid layout.
pub const MAX_PERTURB_DRAWS: usize = 100;

/// The scene with its cubes' start poses perturbed by `[perturb]` (uniform in
/// `±position_m` in x and y and `±yaw_rad` about z), drawn from `seed`. With no perturbation
/// configured the scene is returned unchanged, whatever the seed.
///
/// A draw that leaves the layout invalid (two cubes overlapping, a cube over no table or cut
/// into another table: what [`Scene::validate`] checks) is discarded and the next numbers of
/// the same seeded stream are drawn, up to [`MAX_PERTURB_DRAWS`] times: the start poses are
/// uniform over the valid layouts, and the same seed always gives the same scene. If no draw
/// is valid (a perturbation too large for the cell) the last one is returned, and
/// [`run_mission`] refuses to run it with [`RunError::InvalidScene`].
pub fn perturbed(scene: &Scene, seed: u64) -> Scene {
    let p = &scene.perturb;
    if p.position_m == 0.0 && p.yaw_rad == 0.0 {
        return scene.clone();
    }
    let mut rng = control::SplitMix64::new(seed ^ 0x05ee_d0fc_0be5);
    let mut out = scene.clone();
    for draw in 1..=MAX_PERTURB_DRAWS {
        out = scene.clone();
        for cube in out.cubes.values_mut() {
            let mut uniform = |half: f64| half * (2.0 * rng.next_f64() - 1.0);
            cube.position_m[0] += uniform(p.position_m);
            cube.position_m[1] += uniform(p.position_m);
            cube.yaw_rad += uniform(p.yaw_rad);
        }
        if out.validate().is_ok() {
            if draw > 1 {
                tracing::debug!(seed, draw, "perturbation re-drawn: earlier layouts invalid");
            }
            return out;
        }
    }
    out
}
