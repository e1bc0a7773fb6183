//! A mission step by step, for a controller outside the runner (a learning agent, a script in
//! Python): the agent chooses the joint targets and the gripper width every control period,
//! and the episode runs the physics for that period through the runner's own servo (with the
//! payload feed-forward), the same watch after every physics step and, at the end, the same
//! settle and judge, giving the [`MissionReport`] the runner gives.
//!
//! What the runner's `execute` knows from its own plan, the episode reads from the commands:
//! the current task is the next in the runner's order (`order`, on the perceived poses); a
//! gripper commanded narrower than the task's cube is closing on it, and the grip is made when
//! the fingers stall on it (the watch then follows the cube in the hand, the payload is fed
//! forward); a gripper commanded wider than the held cube lets it go, and the task is done once
//! the fingers are open. A cube carried up by [`LIFTED_M`] is being placed: it may then touch
//! its target. The mission ends, judged, when every task is done and the hand is withdrawn
//! ([`WITHDRAWN_M`]), or at the first failure the watch finds (the arm stops where it is, as
//! the runner's does); the mission's time limit ends it unjudged ([`EpisodeStatus::TimeLimit`]).
//! The tasks' own time limits do not apply: the agent takes the time it takes.
//!
//! [`Episode::expert_action`] is the runner's planner as an expert (`expert`). Nothing here
//! writes a cube's pose: the agent's commands reach the cell only as joint and finger targets.

mod expert;

use std::collections::BTreeMap;

use control::{
    ArmCommand, BodyRef, GraspState, GripperCommand, GripperMonitor, GripperMonitorOptions,
    JointSample, JointServo, JointSpeedLimits, Perception, PerceptionOptions, Plant, PlantError,
};
use kinematics::{Joints, UrModel};
use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use scene::{Mission, ValidScene};

use crate::execute::GRIP_SETTLE_S;
use crate::execute::step::{self, Payload};
use crate::failure::FailureKind;
use crate::plan::Phase;
use crate::report::{Failure, MissionReport, TaskReport, TaskStatus, Verdict};
use crate::support::{place_target, support_of, target_support};
use crate::watch::{Finding, Watch};
use crate::{MissionError, RunOptions, check_cubes, dedup_failures, judge, order};

/// A held cube whose centre has risen this far above where it was gripped has left its
/// support: it is being carried and placed, and may touch its target, m.
pub const LIFTED_M: f64 = 0.005;
/// The hand is withdrawn when the TCP is farther than this beyond every cube's half edge
/// from the cube's centre: then the mission can be settled and judged, m.
pub const WITHDRAWN_M: f64 = 0.05;
/// A gripper command that differs from the current one by less than this is the same command
/// (the finger monitor restarts on every new command), m.
pub const GRIPPER_DEADBAND_M: f64 = 0.001;

/// What the agent commands for one control period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EpisodeAction {
    /// The joint targets at the period's end, rad, clamped to the model's limits and to what
    /// the UR5's joint speeds (`control::JointSpeedLimits::UR5`) reach in the period; the
    /// servo tracks a straight line in joint space to them over the period.
    pub q_target_rad: Joints,
    /// The fingers' width, m, clamped to `[0, gripper.open_width_m]`; they close with the
    /// scene's `gripper.force_n` and `speed_m_s`.
    pub gripper_width_m: f64,
}

/// Where the episode stands after a step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EpisodeStatus {
    /// Still running.
    Running,
    /// Judged: [`Episode::report`] holds the verdict.
    Finished,
    /// The mission's time limit (`limits.mission_timeout_s`) passed: stopped, not judged.
    TimeLimit,
}

/// What the agent sees: its own joints and fingers, the cubes through the perception model.
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodeObservation {
    /// Time since the episode began, s.
    pub time_s: f64,
    /// Measured joint positions, rad.
    pub q_rad: Joints,
    /// Measured joint velocities, rad/s.
    pub qd_rad_s: Joints,
    /// Measured finger width, m.
    pub gripper_width_m: f64,
    /// The TCP in the world at the measured joints (the controller's model).
    pub world_from_tcp: Isometry3<f64>,
    /// Every cube of the scene in name order, as perception sees it.
    pub cubes: Vec<(String, Isometry3<f64>)>,
    /// The current task, 1-based, and where its cube is to go (from the perceived poses).
    pub task: Option<(usize, Vector3<f64>)>,
    /// Tasks done so far.
    pub tasks_done: usize,
}

/// One mission of a scene on a plant, advanced one control period at a time.
pub struct Episode<P: Plant> {
    plant: P,
    scene: ValidScene,
    mission: Mission,
    model: UrModel,
    world_from_base: Isometry3<f64>,
    servo: JointServo,
    payload: Payload,
    /// The desired joint state the servo tracks.
    hold: JointSample,
    gripper: GripperCommand,
    monitor: GripperMonitor,
    perception: Perception,
    watch: Watch,
    /// Set once the arm stopped on a failure: it holds where it stopped.
    stopped: bool,
    tasks: Vec<TaskReport>,
    order: Vec<usize>,
    /// The current task's index in the mission's list.
    current: Option<usize>,
    start_support: BodyRef,
    /// When the current grip was made, and the cube's height then (plant time, s; m).
    gripped: Option<(f64, f64)>,
    failures: Vec<Failure>,
    t0_s: f64,
    deadline_s: f64,
    steps: u64,
    report: Option<MissionReport>,
    timed_out: bool,
    expert: expert::Expert,
}

impl<P: Plant> Episode<P> {
    /// Starts `mission` on `plant`, which must be freshly built from `scene`; `model` is the
    /// controller's model of the arm, `options.seed` the perception noise's seed.
    pub fn new(
        mut plant: P,
        scene: &ValidScene,
        mission: &Mission,
        model: UrModel,
        options: &RunOptions,
    ) -> Result<Self, MissionError> {
        check_cubes(&plant, scene)?;
        let q = plant.arm_q();
        let t0_s = plant.time_s();
        let gripper = GripperCommand {
            width_m: scene.gripper.open_width_m,
            force_n: scene.gripper.force_n,
            speed_m_s: scene.gripper.speed_m_s,
        };
        plant.command_gripper(&gripper);
        let perception = || {
            Perception::new(PerceptionOptions {
                position_noise_m: scene.perception.position_noise_m,
                yaw_noise_rad: scene.perception.yaw_noise_rad,
                seed: options.seed,
            })
        };
        let mut episode = Self {
            world_from_base: plant.world_from_base(),
            plant,
            scene: scene.clone(),
            mission: mission.clone(),
            model,
            servo: JointServo::default(),
            payload: Payload::default(),
            hold: JointSample::at_rest(q),
            gripper,
            monitor: GripperMonitor::new(GripperMonitorOptions::default()),
            perception: perception(),
            watch: Watch::new(scene),
            stopped: false,
            tasks: mission
                .tasks
                .iter()
                .enumerate()
                .map(|(i, t)| TaskReport::not_attempted(i + 1, &t.cube))
                .collect(),
            order: Vec::new(),
            current: None,
            start_support: BodyRef::Floor,
            gripped: None,
            failures: Vec::new(),
            t0_s,
            deadline_s: t0_s + scene.limits.mission_timeout_s,
            steps: 0,
            report: None,
            timed_out: false,
            expert: expert::Expert::new(perception()),
        };
        episode.next_task()?;
        Ok(episode)
    }

    /// The plant, read-only (for observers and recorders).
    pub fn plant(&self) -> &P {
        &self.plant
    }

    /// The controller's model of the arm.
    pub fn model(&self) -> &UrModel {
        &self.model
    }

    /// The scene the episode runs.
    pub fn scene(&self) -> &ValidScene {
        &self.scene
    }

    /// The mission the episode runs.
    pub fn mission(&self) -> &Mission {
        &self.mission
    }

    /// The joint targets the servo holds now (the last action's, or where the arm stopped).
    pub fn commanded_q(&self) -> Joints {
        self.hold.q
    }

    /// Physics steps so far.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Time since the episode began, s.
    pub fn time_s(&self) -> f64 {
        self.plant.time_s() - self.t0_s
    }

    /// The judged mission, once [`EpisodeStatus::Finished`].
    pub fn report(&self) -> Option<&MissionReport> {
        self.report.as_ref()
    }

    /// The joint targets that move the commanded TCP by `delta`: `[dx, dy, dz]` m in the
    /// world frame, then `[rx, ry, rz]` a rotation vector (rad) in the world frame about the
    /// TCP; the analytic IK's solution nearest the commanded joints within the limits, `None`
    /// when there is none.
    pub fn cartesian_target(&self, delta: &[f64; 6]) -> Option<Joints> {
        let mut world_from_tcp = self.world_from_base * self.model.base_from_tcp(&self.hold.q);
        world_from_tcp.translation.vector += Vector3::new(delta[0], delta[1], delta[2]);
        let turn = UnitQuaternion::from_scaled_axis(Vector3::new(delta[3], delta[4], delta[5]));
        world_from_tcp.rotation = turn * world_from_tcp.rotation;
        let base_from_tcp = self.world_from_base.inverse() * world_from_tcp;
        self.model
            .ik_tcp_nearest(&base_from_tcp, &self.hold.q)
            .map(|s| s.q)
    }

    /// The TCP motion from the commanded joints to `q`, as [`Self::cartesian_target`] takes
    /// it (the expert's action as a Cartesian delta).
    pub fn cartesian_delta_to(&self, q: &Joints) -> [f64; 6] {
        let from = self.world_from_base * self.model.base_from_tcp(&self.hold.q);
        let to = self.world_from_base * self.model.base_from_tcp(q);
        let d = to.translation.vector - from.translation.vector;
        let r = (to.rotation * from.rotation.inverse()).scaled_axis();
        [d.x, d.y, d.z, r.x, r.y, r.z]
    }

    /// What the agent sees now (each call draws the perception noise afresh).
    pub fn observe(&mut self) -> EpisodeObservation {
        let q = self.plant.arm_q();
        let mut cubes = Vec::new();
        for (name, cube) in &self.scene.cubes {
            if let Some(truth) = self.plant.cube_pose(name) {
                let seen = self.perception.observe_pose(&truth, cube.size_m);
                cubes.push((name.clone(), seen.world_from_cube));
            }
        }
        let seen: BTreeMap<String, Isometry3<f64>> = cubes.iter().cloned().collect();
        let task = self.current.map(|i| {
            (
                i + 1,
                place_target(&self.scene, &self.mission.tasks[i], &seen),
            )
        });
        EpisodeObservation {
            time_s: self.time_s(),
            q_rad: q,
            qd_rad_s: self.plant.arm_qd(),
            gripper_width_m: self.plant.gripper_width_m(),
            world_from_tcp: self.world_from_base * self.model.base_from_tcp(&q),
            cubes,
            task,
            tasks_done: self
                .tasks
                .iter()
                .filter(|t| t.status == TaskStatus::Done)
                .count(),
        }
    }

    /// Runs one control period of `period_s` (rounded to whole physics steps, at least one)
    /// towards `action`'s targets. A non-finite target is an error before anything moves.
    pub fn step(
        &mut self,
        action: &EpisodeAction,
        period_s: f64,
    ) -> Result<EpisodeStatus, MissionError> {
        if self.report.is_some() {
            return Ok(EpisodeStatus::Finished);
        }
        if self.timed_out {
            return Ok(EpisodeStatus::TimeLimit);
        }
        let finite = action.q_target_rad.iter().all(|x| x.is_finite())
            && action.gripper_width_m.is_finite()
            && period_s.is_finite();
        if !finite {
            return Err(MissionError::Plant(PlantError::NonFinite {
                step: self.steps + 1,
                body: "the episode's action".to_string(),
            }));
        }
        self.command_gripper(action.gripper_width_m);
        let dt = self.plant.dt_s();
        let n = ((period_s / dt).round() as u64).max(1);
        let limits = &self.model.limits;
        let start = self.hold.q;
        // Within the joint limits, and no farther than the UR5's joint speeds go in the period
        // (as a UR controller refuses a faster servo target).
        let reach = |i: usize| JointSpeedLimits::UR5.qd_max_rad_s[i] * n as f64 * dt;
        let goal: Joints = std::array::from_fn(|i| {
            let step = (action.q_target_rad[i] - start[i]).clamp(-reach(i), reach(i));
            (start[i] + step).clamp(limits.lower_rad[i], limits.upper_rad[i])
        });
        let qd: Joints = std::array::from_fn(|i| (goal[i] - start[i]) / (n as f64 * dt));
        for k in 1..=n {
            if !self.stopped {
                let s = k as f64 / n as f64;
                self.hold = JointSample {
                    q: std::array::from_fn(|i| start[i] + (goal[i] - start[i]) * s),
                    qd,
                    qdd: [0.0; 6],
                };
            }
            self.physics_step()?;
            if self.plant.time_s() > self.deadline_s {
                self.timed_out = true;
                return Ok(EpisodeStatus::TimeLimit);
            }
            if let Some(finding) = self.after_step()? {
                self.stop_arm();
                self.failures.push(self.failure(finding));
                return self.finish();
            }
        }
        if !self.stopped {
            self.hold = JointSample::at_rest(goal);
        }
        if self.current.is_none() && self.withdrawn() {
            return self.finish();
        }
        Ok(EpisodeStatus::Running)
    }

    fn command_gripper(&mut self, width_m: f64) {
        let width_m = width_m.clamp(0.0, self.scene.gripper.open_width_m);
        if (width_m - self.gripper.width_m).abs() < GRIPPER_DEADBAND_M {
            return;
        }
        self.gripper.width_m = width_m;
        self.plant.command_gripper(&self.gripper);
        self.monitor.reset();
    }

    /// The servo (with the payload's feed-forward) and one physics step, as the runner's.
    fn physics_step(&mut self) -> Result<(), MissionError> {
        let dt = self.plant.dt_s();
        let q = self.plant.arm_q();
        let mut command: ArmCommand = self.servo.step(&self.hold.q, &self.hold.qd, &q, dt);
        let ff = step::payload_offsets(
            &mut self.payload,
            &self.scene,
            &self.model,
            &self.world_from_base,
            &self.watch,
            &q,
            dt,
        );
        for (target, offset) in command.q_target.iter_mut().zip(ff) {
            *target += offset;
        }
        let finite = |j: &Joints| j.iter().all(|x| x.is_finite());
        if !(finite(&command.q_target) && finite(&command.qd_target)) {
            return Err(MissionError::Plant(PlantError::NonFinite {
                step: self.steps + 1,
                body: "arm command".to_string(),
            }));
        }
        self.plant.command_arm(&command);
        self.plant.step()?;
        self.steps += 1;
        Ok(())
    }

    /// The fingers' events, then the watch: the finding that ends the mission, if any.
    fn after_step(&mut self) -> Result<Option<Finding>, MissionError> {
        self.gripper_events()?;
        if self.stopped {
            return Ok(None);
        }
        let hold_q = self.hold.q;
        match step::watch_step(
            &mut self.watch,
            &self.plant,
            &self.model,
            &self.world_from_base,
            &hold_q,
        ) {
            Err(f) | Ok(Some(f)) => Ok(Some(f)),
            Ok(None) => Ok(self.watch.disturbance.take()),
        }
    }

    /// Reads the fingers after a step: a close on the task's cube, the grip made when they
    /// stall on it, the lift, the release, and the task done once they are open again.
    fn gripper_events(&mut self) -> Result<(), MissionError> {
        let dt = self.plant.dt_s();
        let state = self
            .monitor
            .update_from_width(&self.gripper, self.plant.gripper_width_m(), dt);
        let Some(i) = self.current else {
            return Ok(());
        };
        let cube = self.mission.tasks[i].cube.clone();
        let size = self.scene.cubes.get(&cube).map_or(0.05, |c| c.size_m);
        let closing = self.gripper.width_m < size;
        let now = self.plant.time_s();
        match (self.watch.held.is_some(), closing) {
            (false, true) => {
                if self.watch.phase != Some(Phase::Close) {
                    // From here the fingers may move the cube (they centre it on the pads).
                    self.set_phase(Phase::Close);
                    self.watch.watched.remove(&cube);
                }
                let touching = self
                    .plant
                    .pad_contacts()
                    .iter()
                    .any(|p| p.cubes.contains(&cube));
                if matches!(state, GraspState::Stalled { .. }) && touching {
                    self.grip(i)?;
                }
            }
            (false, false) => match self.watch.phase {
                Some(Phase::Release) if state == GraspState::Open => {
                    self.tasks[i].status = TaskStatus::Done;
                    self.watch.task_cube = None;
                    self.next_task()?;
                }
                Some(Phase::Close) => self.set_phase(Phase::Approach),
                _ => {}
            },
            (true, true) => {
                let (t_grip, z_grip) = self.gripped.unwrap_or((now, 0.0));
                let z = self
                    .plant
                    .cube_pose(&cube)
                    .map_or(z_grip, |p| p.translation.z);
                self.set_phase(if now - t_grip < GRIP_SETTLE_S {
                    Phase::Close
                } else if z - z_grip < LIFTED_M && self.watch.phase != Some(Phase::Place) {
                    Phase::Lift
                } else {
                    Phase::Place
                });
            }
            (true, false) => {
                if let Some(held) = self.watch.held.take() {
                    self.tasks[i].grasp = Some(held.grasp);
                }
                self.payload.target = 0.0;
                self.gripped = None;
                let task = &self.mission.tasks[i];
                self.watch.released = Some(step::released(&self.plant, &cube, task));
                self.set_phase(Phase::Release);
            }
        }
        Ok(())
    }

    /// The watch's phase, told to the plant (its observers, the fake plant's faults) when it
    /// changes, as the runner tells it.
    fn set_phase(&mut self, phase: Phase) {
        if self.watch.phase != Some(phase) {
            self.watch.phase = Some(phase);
            let task = self.current.map_or(0, |i| i + 1);
            self.plant.phase(task, phase.as_str());
        }
    }

    /// The grip on task `i`'s cube is made: the watch takes its true pose in the hand.
    fn grip(&mut self, i: usize) -> Result<(), MissionError> {
        let cube = self.mission.tasks[i].cube.clone();
        let step::Grip { held, .. } = step::grip_of(
            &self.plant,
            &self.scene,
            &self.model,
            &self.world_from_base,
            &cube,
            &self.start_support,
        )?;
        if self.watch.released.as_ref().is_some_and(|r| r.cube == cube) {
            self.watch.released = None;
        }
        self.tasks[i].grasp = Some(held.grasp.clone());
        self.watch.held = Some(held);
        let z = self.plant.cube_pose(&cube).map_or(0.0, |p| p.translation.z);
        self.gripped = Some((self.plant.time_s(), z));
        if self.scene.robot.payload_feedforward {
            self.payload.mass_kg = self.scene.cubes.get(&cube).map_or(0.0, |c| c.mass_kg);
            self.payload.target = 1.0;
        }
        Ok(())
    }

    /// The next task in the runner's order, on the perceived poses; none when all are done.
    fn next_task(&mut self) -> Result<(), MissionError> {
        let remaining: Vec<usize> = (0..self.tasks.len())
            .filter(|&i| self.tasks[i].status == TaskStatus::NotAttempted)
            .collect();
        self.current = None;
        if remaining.is_empty() {
            return Ok(());
        }
        let seen: BTreeMap<String, Isometry3<f64>> = self.observe().cubes.into_iter().collect();
        let i = match order::next_task(&self.scene, &self.mission.tasks, &remaining, &seen) {
            Ok(i) => i,
            Err(cycle) => {
                let detail = order::describe_cycle(&self.mission.tasks, &cycle);
                let first = cycle.first().map_or(remaining[0], |w| w.task);
                self.current = Some(first);
                let cube = self.mission.tasks[first].cube.clone();
                let f = Finding {
                    kind: FailureKind::NoOrder,
                    cube: Some(cube),
                    detail,
                };
                self.failures.push(self.failure(f));
                self.finish()?;
                return Ok(());
            }
        };
        let task = &self.mission.tasks[i];
        self.current = Some(i);
        self.order.push(i + 1);
        self.tasks[i].status = TaskStatus::Failed;
        let truth: BTreeMap<String, Isometry3<f64>> = self
            .scene
            .cubes
            .keys()
            .filter_map(|n| Some((n.clone(), self.plant.cube_pose(n)?)))
            .collect();
        self.start_support = support_of(&self.scene, &truth, &task.cube);
        self.watch.task_cube = Some(task.cube.clone());
        self.watch.watched = truth;
        self.watch.place_support = Some(target_support(task));
        self.set_phase(Phase::Approach);
        Ok(())
    }

    /// Every cube's centre is farther from the TCP than its half edge and [`WITHDRAWN_M`].
    fn withdrawn(&self) -> bool {
        let world_from_tcp = self.world_from_base * self.model.base_from_tcp(&self.plant.arm_q());
        let tcp = world_from_tcp.translation.vector;
        self.scene.cubes.iter().all(|(name, cube)| {
            self.plant.cube_pose(name).is_none_or(|p| {
                (p.translation.vector - tcp).norm() > cube.size_m / 2.0 + WITHDRAWN_M
            })
        })
    }

    fn failure(&self, f: Finding) -> Failure {
        Failure {
            kind: f.kind,
            cube: f.cube,
            task: self.current.map(|i| i + 1),
            time_s: self.time_s(),
            detail: f.detail,
        }
    }

    /// The arm stops where it is and holds there (a UR's protective stop).
    fn stop_arm(&mut self) {
        self.stopped = true;
        self.hold = JointSample::at_rest(self.plant.arm_q());
    }

    /// The settle and the judge, as the runner's: the report, and the status `Finished`.
    fn finish(&mut self) -> Result<EpisodeStatus, MissionError> {
        self.watch.task_cube = None;
        self.plant.phase(0, "settle");
        self.hold = JointSample::at_rest(self.hold.q);
        let until = self.plant.time_s() + self.scene.verdict.settle_s;
        if self.plant.time_s() <= self.deadline_s {
            while self.plant.time_s() < until {
                self.physics_step()?;
                let world_from_tcp =
                    self.world_from_base * self.model.base_from_tcp(&self.plant.arm_q());
                if let Some(f) = self.watch.held_cube(&self.plant, &world_from_tcp)
                    && f.kind == FailureKind::Drop
                {
                    self.failures.push(self.failure(f));
                    self.watch.held = None;
                }
                if let Some(f) = self.watch.released_cube(&self.plant) {
                    self.failures.push(self.failure(f));
                }
                self.watch.disturbances(&self.plant);
            }
            if let Some(f) = self.watch.disturbance.take() {
                self.failures.push(self.failure(f));
            }
        }
        let now = self.time_s();
        let mut failures = std::mem::take(&mut self.failures);
        let cubes = judge::judge(
            &self.plant,
            &self.scene,
            &self.mission,
            &self.tasks,
            now,
            &mut failures,
        );
        failures.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
        dedup_failures(&mut failures);
        let verdict = if failures.is_empty() && cubes.iter().all(|c| c.ok) {
            Verdict::Pass
        } else {
            Verdict::Fail
        };
        self.report = Some(MissionReport {
            name: self.mission.name.clone(),
            verdict,
            cubes,
            tasks: self.tasks.clone(),
            failures,
            sim_time_s: now,
            steps: self.steps,
            order: self.order.clone(),
            inspection: None,
        });
        Ok(EpisodeStatus::Finished)
    }
}
