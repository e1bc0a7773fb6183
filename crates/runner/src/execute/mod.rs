//! Execution: a task's plan driven through the servo on the plant, step by step, with the
//! watch after every step, and the in-hand re-measurements that refine the place (`replan`).

mod look;
mod replan;
pub(crate) mod step;

use std::collections::BTreeMap;

use control::{
    ArmCommand, BodyRef, CartesianMove, GraspState, GripperCommand, GripperMonitor,
    GripperMonitorOptions, HeldLoad, JointMove, JointSample, JointServo, JointSpeedLimits,
    Perception, PerceptionOptions, Plant, PlantError, TimeScaled, Trajectory, point_accelerations,
};
use kinematics::{Joints, UrModel};
use nalgebra::{Isometry3, Point3, Vector3};
use scene::{Scene, Task};

use crate::clearance::robot_geometry;
use crate::failure::FailureKind;
use crate::plan::{CARTESIAN_ACCEL_M_S2, Phase, PlanFailure, Planner};
use crate::report::{Failure, TaskReport, TaskStatus};
use crate::sight::Sight;
use crate::support::{support_of, target_support};
use crate::watch::{Finding, Watch};
use crate::{MissionError, RunOptions};
use step::Payload;

/// Time the fingers squeeze before the lift, so the grip is fully built, s.
pub const GRIP_SETTLE_S: f64 = 0.3;
/// Time the arm holds still after a trajectory ends before the next one starts, s.
pub const MOVE_SETTLE_S: f64 = 0.15;
/// Longest the gripper may take to open or close before the task times out, s.
pub const GRIPPER_TIMEOUT_S: f64 = 5.0;
/// A move whose joints end farther than this from its goal did not arrive, rad.
pub const ARRIVAL_TOLERANCE_RAD: f64 = 0.005;

/// The cube in the hand as the controller plans with it: what the pads hold, and its centre
/// in the TCP frame as planned (perception's view at the grasp, never ground truth).
#[derive(Debug, Clone, Copy)]
struct HeldMove {
    load: HeldLoad,
    tcp_from_cube_m: Vector3<f64>,
}

/// A task stopped early: a failure to report, or an error that ends the run.
pub(crate) enum Stop {
    Failed(Failure),
    Error(MissionError),
}

impl From<PlantError> for Stop {
    fn from(e: PlantError) -> Self {
        Stop::Error(MissionError::Plant(e))
    }
}

/// The execution state of one mission.
pub(crate) struct Exec<'a, P: Plant> {
    pub plant: &'a mut P,
    pub scene: &'a Scene,
    pub planner: Planner<'a>,
    servo: JointServo,
    perception: Perception,
    /// The camera perception, with `[perception] source = "camera"`.
    sight: Option<Sight>,
    monitor: GripperMonitor,
    gripper: GripperCommand,
    /// The desired joint state the servo tracks.
    hold: JointSample,
    pub watch: Watch,
    /// Set once the arm stopped on a failure: it holds where it stopped.
    stopped: bool,
    /// The payload the servo feeds forward: the gripped cube's weight.
    payload: Payload,
    /// The cube in the hand, whose load times every move until the release.
    held_move: Option<HeldMove>,
    /// Failures seen that did not stop the task (a released cube that fell), for its end.
    pub pending: Vec<Failure>,
    /// What the current task's cube stood on when the task began (ground truth).
    start_support: BodyRef,
    pub task_deadline_s: f64,
    pub mission_deadline_s: f64,
    /// The current task, 1-based (0 before the first).
    pub task: usize,
    pub t0_s: f64,
    pub steps: u64,
}

impl<'a, P: Plant> Exec<'a, P> {
    pub fn new(
        plant: &'a mut P,
        scene: &'a Scene,
        model: &'a UrModel,
        options: &RunOptions,
    ) -> Self {
        let q = plant.arm_q();
        let t0_s = plant.time_s();
        let gripper = GripperCommand {
            width_m: scene.gripper.open_width_m,
            force_n: scene.gripper.force_n,
            speed_m_s: scene.gripper.speed_m_s,
        };
        plant.command_gripper(&gripper);
        let (open, closed) = robot_geometry(plant, scene, model, &q);
        let p = &scene.perception;
        let largest = scene.cubes.values().map(|c| c.size_m).fold(0.0, f64::max);
        let uncertainty_m = 3.0 * (p.position_noise_m + p.yaw_noise_rad * largest / 2.0);
        let planner = Planner {
            model,
            scene,
            world_from_base: plant.world_from_base(),
            open,
            closed,
            uncertainty_m,
            searches_left: std::cell::Cell::new(0),
        };
        Self {
            plant,
            scene,
            planner,
            servo: JointServo::default(),
            perception: Perception::new(PerceptionOptions {
                position_noise_m: scene.perception.position_noise_m,
                yaw_noise_rad: scene.perception.yaw_noise_rad,
                seed: options.seed,
            }),
            sight: Sight::new(scene).map(|mut s| {
                s.put(&options.placed);
                s
            }),
            monitor: GripperMonitor::new(GripperMonitorOptions::default()),
            gripper,
            hold: JointSample::at_rest(q),
            watch: Watch::new(scene),
            stopped: false,
            payload: Payload::default(),
            held_move: None,
            pending: Vec::new(),
            start_support: BodyRef::Floor,
            task_deadline_s: f64::INFINITY,
            mission_deadline_s: t0_s + scene.limits.mission_timeout_s,
            task: 0,
            t0_s,
            steps: 0,
        }
    }

    pub fn now(&self) -> f64 {
        self.plant.time_s() - self.t0_s
    }

    /// The arm's commanded (not measured) joint positions at rest.
    pub fn hold_q(&self) -> Joints {
        self.hold.q
    }

    pub fn failure(
        &self,
        kind: FailureKind,
        cube: Option<&str>,
        detail: impl Into<String>,
    ) -> Failure {
        Failure {
            kind,
            cube: cube.map(str::to_string),
            task: (self.task > 0).then_some(self.task),
            time_s: self.now(),
            detail: detail.into(),
        }
    }

    fn fail(&self, kind: FailureKind, cube: Option<&str>, detail: impl Into<String>) -> Stop {
        Stop::Failed(self.failure(kind, cube, detail))
    }

    fn found(&mut self, f: Finding) -> Stop {
        self.stop_arm();
        Stop::Failed(self.failure(f.kind, f.cube.as_deref(), f.detail))
    }

    /// The arm stops where it is and holds there (a UR's protective stop).
    fn stop_arm(&mut self) {
        self.stopped = true;
        self.hold = JointSample::at_rest(self.plant.arm_q());
    }

    /// Where every cube of the scene is now (ground truth: for the watch and the judge).
    pub fn cube_poses(&self) -> BTreeMap<String, Isometry3<f64>> {
        self.scene
            .cubes
            .keys()
            .filter_map(|n| Some((n.clone(), self.plant.cube_pose(n)?)))
            .collect()
    }

    /// The controller's view of every cube (through the perception model).
    pub fn observed_poses(&mut self) -> Result<BTreeMap<String, Isometry3<f64>>, Stop> {
        if let Some(poses) = self.camera_poses() {
            return Ok(poses);
        }
        let names: Vec<String> = self.scene.cubes.keys().cloned().collect();
        let mut out = BTreeMap::new();
        for name in names {
            let pose = self.observe(&name)?;
            out.insert(name, pose);
        }
        Ok(out)
    }

    fn cube_size(&self, name: &str) -> f64 {
        self.scene.cubes.get(name).map_or(0.05, |c| c.size_m)
    }

    /// The controller's view of a cube (through the perception model).
    fn observe(&mut self, name: &str) -> Result<Isometry3<f64>, Stop> {
        if let Some(pose) = self.camera_pose(name) {
            return pose;
        }
        let truth = self
            .plant
            .cube_pose(name)
            .ok_or_else(|| Stop::Error(MissionError::UnknownCube(name.to_string())))?;
        let size = self.cube_size(name);
        Ok(self.perception.observe_pose(&truth, size).world_from_cube)
    }

    fn world_from_tcp(&self, q: &Joints) -> Isometry3<f64> {
        self.planner.world_from_tcp(q)
    }

    fn phase(&mut self, phase: Phase) {
        self.watch.phase = Some(phase);
        tracing::debug!(
            task = self.task,
            phase = phase.as_str(),
            t = self.now(),
            "phase"
        );
        self.plant.phase(self.task, phase.as_str());
    }

    fn plan_failed(&self, e: PlanFailure, cube: &str) -> Stop {
        self.fail(e.kind, Some(cube), e.detail)
    }

    /// Runs one task: plans it from what perception sees now, then executes the plan.
    pub fn run_task(
        &mut self,
        index: usize,
        task: &Task,
        report: &mut TaskReport,
    ) -> Result<(), Stop> {
        let name = task.cube.as_str();
        self.task = index;
        self.watch.task_cube = Some(name.to_string());
        self.watch.watched = self.cube_poses();
        self.watch.place_support = None;
        self.held_move = None;
        self.start_support = support_of(self.scene, &self.watch.watched, name);
        let seen = self.observed_poses()?;
        self.check_seen(task, report)?;
        let planned = self
            .planner
            .plan_task(task, &seen, &self.hold.q)
            .map_err(|e| self.plan_failed(e, name))?;
        report.plan = Some(planned.to_plan(index, name));

        // Approach above the cube, opening; descend; close.
        self.phase(Phase::Approach);
        self.open(self.scene.gripper.open_width_m);
        self.follow_path(&planned.pick.approach)?;
        self.wait_gripper(false, name)?;
        self.phase(Phase::Descend);
        self.follow_line(&planned.pick.descend)?;
        self.phase(Phase::Close);
        // From here the fingers may move the cube (they centre it between the pads).
        self.watch.watched.remove(name);
        self.close(name)?;
        self.grip(name, &planned.pick.tcp_from_cube, report)?;
        self.sight_hold(name, &planned.pick.tcp_from_cube);

        // Lift, then re-measure the cube in the hand and re-plan the place with it.
        self.phase(Phase::Lift);
        self.follow_line(&planned.pick.lift)?;
        let place = self.replan_place(task, &planned)?;
        self.phase(Phase::Carry);
        self.follow_path(&place.carry)?;

        // Final descent, with the target re-read (the cube beneath may have moved) and the
        // cube re-measured in the hand.
        let line = self.final_place(task)?;
        self.watch.place_support = Some(target_support(task));
        self.phase(Phase::Place);
        self.follow_line(&line)?;

        // Release and retreat.
        self.phase(Phase::Release);
        self.release(name, task, report);
        self.sight_release(name, place.target.z);
        self.open(self.scene.gripper.open_width_m);
        self.wait_gripper(false, name)?;
        self.phase(Phase::Retreat);
        // Straight up from where the place ended, to the planned retreat height.
        let mut up = self.world_from_tcp(&self.hold.q);
        let planned_up = self.planner.world_from_base * place.retreat.base_from_tcp_goal();
        up.translation.vector.z = up.translation.vector.z.max(planned_up.translation.vector.z);
        let retreat = CartesianMove::plan(
            self.planner.model,
            self.hold.q,
            self.planner.world_from_base.inverse() * up,
            self.scene.motion.cartesian_speed_m_s,
            CARTESIAN_ACCEL_M_S2,
        )
        .map_err(|e| {
            self.fail(
                FailureKind::SingularPath,
                Some(name),
                format!("the retreat: {e}"),
            )
        })?;
        self.follow_line(&retreat)?;
        report.status = TaskStatus::Done;
        self.watch.task_cube = None;
        Ok(())
    }

    /// The grip is made: the watch takes the cube's true pose in the hand as its reference.
    fn grip(
        &mut self,
        name: &str,
        planned_tcp_from_cube: &Isometry3<f64>,
        report: &mut TaskReport,
    ) -> Result<(), Stop> {
        let (model, base) = (self.planner.model, self.planner.world_from_base);
        let step::Grip { held, load } = step::grip_of(
            &*self.plant,
            self.scene,
            model,
            &base,
            name,
            &self.start_support,
        )
        .map_err(Stop::Error)?;
        self.held_move = Some(HeldMove {
            load,
            tcp_from_cube_m: planned_tcp_from_cube.translation.vector,
        });
        self.watch.watched.remove(name);
        // A cube released earlier and gripped again is watched in the hand now.
        if self.watch.released.as_ref().is_some_and(|r| r.cube == name) {
            self.watch.released = None;
        }
        self.watch.held = Some(held);
        report.grasp = self.watch.held.as_ref().map(|h| h.grasp.clone());
        Ok(())
    }

    /// The cube is let go: its grasp figures are final, and the watch follows its fall.
    fn release(&mut self, name: &str, task: &Task, report: &mut TaskReport) {
        if let Some(held) = self.watch.held.take() {
            report.grasp = Some(held.grasp);
        }
        self.payload.target = 0.0;
        self.held_move = None;
        self.watch.released = Some(step::released(&*self.plant, name, task));
    }

    fn follow_path(&mut self, waypoints: &[Joints]) -> Result<(), Stop> {
        let m = &self.scene.motion;
        let (speed, accel) = (m.joint_speed_rad_s, m.joint_accel_rad_s2);
        for pair in waypoints.windows(2) {
            let traj = JointMove::new(self.hold.q, pair[1], speed, accel, &JointSpeedLimits::UR5)
                .map_err(|e| {
                self.fail(
                    FailureKind::SingularPath,
                    self.watch.task_cube.clone().as_deref(),
                    format!("joint move: {e}"),
                )
            })?;
            self.follow(&traj)?;
        }
        Ok(())
    }

    fn follow_line(&mut self, line: &CartesianMove) -> Result<(), Stop> {
        // A line is planned from where the previous move was to end; the arm holds exactly
        // there (the servo's goal), so it starts where it was planned to.
        self.follow(line)
    }

    /// Follows `traj`, slowed while a cube is held until its load keeps within the budget.
    fn follow(&mut self, traj: &dyn Trajectory) -> Result<(), Stop> {
        let slowdown = self.held_slowdown(traj);
        self.follow_timed(&TimeScaled::new(traj, slowdown))
    }

    /// The uniform time scaling that keeps the held cube's planned load within its budget
    /// (1 with nothing held), noted in the grasp's figures.
    fn held_slowdown(&mut self, traj: &dyn Trajectory) -> f64 {
        let Some(held) = self.held_move else {
            return 1.0;
        };
        let planner = &self.planner;
        let point = |q: &Joints| planner.world_from_tcp(q) * Point3::from(held.tcp_from_cube_m);
        let accels = point_accelerations(traj, &|q| point(q).coords);
        let timing = held.load.timing(&accels);
        if let Some(h) = self.watch.held.as_mut() {
            let g = &mut h.grasp;
            g.held_slowdown = g.held_slowdown.max(timing.slowdown);
            g.within_budget &= timing.within_budget;
            g.planned_peak_accel_m_s2 = g.planned_peak_accel_m_s2.max(timing.peak_accel_m_s2);
        }
        timing.slowdown
    }

    fn follow_timed(&mut self, traj: &dyn Trajectory) -> Result<(), Stop> {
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
        let goal = traj.q_goal();
        self.hold = JointSample::at_rest(goal);
        let q = self.plant.arm_q();
        if let Some((i, error)) = (0..6)
            .map(|i| (i, (goal[i] - q[i]).abs()))
            .find(|(_, e)| *e > ARRIVAL_TOLERANCE_RAD)
        {
            let f = Finding {
                kind: FailureKind::Blocked,
                cube: self.watch.held.as_ref().map(|h| h.cube.clone()),
                detail: format!(
                    "the move did not arrive: {} is {:.2} deg from its goal",
                    control::JOINT_NAMES[i],
                    error.to_degrees()
                ),
            };
            return Err(self.found(f));
        }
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
        if self.scene.robot.payload_feedforward {
            self.payload.mass_kg = self.scene.cubes.get(cube).map_or(0.0, |c| c.mass_kg);
            self.payload.target = 1.0;
        }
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
                    let w = self.plant.gripper_width_m();
                    return Err(self.fail(
                        FailureKind::MissedGrasp,
                        Some(cube),
                        format!(
                            "the fingers closed to {:.1} mm: nothing between them",
                            w * 1e3
                        ),
                    ));
                }
                (false, GraspState::Open) => return Ok(()),
                (false, GraspState::Stalled { width_m }) => {
                    return Err(self.fail(
                        FailureKind::Blocked,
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

    /// Steps for `seconds`, still watching the held and released cubes and the bystanders
    /// (a slipping cube may fall out, a knocked stack may still fall).
    pub fn settle(&mut self, seconds: f64) -> Result<Vec<Failure>, Stop> {
        let until = self.plant.time_s() + seconds;
        let mut found = Vec::new();
        while self.plant.time_s() < until {
            self.step_servo()?;
            let world_from_tcp = self.world_from_tcp(&self.plant.arm_q());
            if let Some(f) = self.watch.held_cube(&*self.plant, &world_from_tcp)
                && f.kind == FailureKind::Drop
            {
                found.push(self.failure(f.kind, f.cube.as_deref(), f.detail));
                self.watch.held = None;
            }
            if let Some(f) = self.watch.released_cube(&*self.plant) {
                found.push(self.failure(f.kind, f.cube.as_deref(), f.detail));
            }
            self.watch.disturbances(&*self.plant);
        }
        Ok(found)
    }

    fn step_servo(&mut self) -> Result<(), Stop> {
        let dt = self.plant.dt_s();
        let q = self.plant.arm_q();
        let mut command: ArmCommand = self.servo.step(&self.hold.q, &self.hold.qd, &q, dt);
        let ff = self.payload_feedforward(&q, dt);
        for (target, offset) in command.q_target.iter_mut().zip(ff) {
            *target += offset;
        }
        // Never hand the plant a non-finite target (rapier's motor constraints can panic on
        // one): it means the measured state or the plan went non-finite.
        let finite = |j: &Joints| j.iter().all(|x| x.is_finite());
        if !(finite(&command.q_target) && finite(&command.qd_target)) {
            return Err(Stop::Error(MissionError::Plant(PlantError::NonFinite {
                step: self.steps + 1,
                body: "arm command".to_string(),
            })));
        }
        self.plant.command_arm(&command);
        self.plant.step()?;
        self.steps += 1;
        Ok(())
    }

    /// The payload's feed-forward offsets now ([`step::payload_offsets`]).
    fn payload_feedforward(&mut self, q: &Joints, dt: f64) -> Joints {
        step::payload_offsets(
            &mut self.payload,
            self.scene,
            self.planner.model,
            &self.planner.world_from_base,
            &self.watch,
            q,
            dt,
        )
    }

    /// One control step: servo, step the plant, watch for failures.
    fn tick(&mut self) -> Result<(), Stop> {
        self.step_servo()?;
        let now = self.plant.time_s();
        if now > self.mission_deadline_s {
            let held = self.watch.held.as_ref().map(|h| h.cube.clone());
            return Err(self.fail(
                FailureKind::Timeout,
                held.as_deref(),
                format!(
                    "the mission exceeded {} s",
                    self.scene.limits.mission_timeout_s
                ),
            ));
        }
        if now > self.task_deadline_s {
            let held = self.watch.held.as_ref().map(|h| h.cube.clone());
            return Err(self.fail(
                FailureKind::Timeout,
                held.as_deref(),
                format!("the task exceeded {} s", self.scene.limits.task_timeout_s),
            ));
        }
        if self.stopped {
            return Ok(());
        }
        let (model, base) = (self.planner.model, self.planner.world_from_base);
        match step::watch_step(&mut self.watch, &*self.plant, model, &base, &self.hold.q) {
            Err(f) => return Err(self.found(f)),
            // A released cube that falls does not stop the arm: the task goes on and the
            // failure is reported when it ends.
            Ok(Some(f)) => {
                let f = self.failure(f.kind, f.cube.as_deref(), f.detail);
                self.pending.push(f);
            }
            Ok(None) => {}
        }
        Ok(())
    }
}
