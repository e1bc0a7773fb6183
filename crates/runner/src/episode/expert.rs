//! The runner's planner as an expert policy for an [`Episode`]: each task is planned by the
//! runner's own `Planner` from what perception sees when the task begins, and its plan's
//! moves (approach, descend, close, lift, carry, place, release, retreat) are sampled at the
//! end of each control period as joint targets, slowed as the runner slows them while a cube
//! is held. It waits on the episode as the runner waits on the cell: the fingers opened before
//! the descent, the grip made and settled before the lift, the task done before the retreat.
//!
//! It does not re-measure the cube in the hand before the carry and the final descent as the
//! runner's `execute` does (`replan`): with perception noise its placements are those of the
//! first plan. It follows the episode from where it stands, so an agent may hand over to it
//! between tasks; within a task it assumes its own earlier actions were taken.

use std::cell::Cell as Counter;

use control::{HeldLoad, JointMove, JointSpeedLimits, Perception, Plant, Trajectory};
use kinematics::Joints;
use nalgebra::{Point3, Vector3};

use super::{Episode, EpisodeAction};
use crate::clearance::robot_geometry;
use crate::execute::{GRIP_SETTLE_S, MOVE_SETTLE_S};
use crate::plan::{Planned, Planner};

/// Where the expert is in its task.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Stage {
    Plan,
    Approach,
    Descend,
    Close,
    Lift,
    Carry,
    Place,
    Release,
    Retreat,
}

/// A move under way: its trajectory, its time scaling and when it began (plant time, s).
struct Move {
    traj: Box<dyn Trajectory + Send>,
    slowdown: f64,
    start_s: f64,
}

/// The expert's state: its task's plan and how far along it it is.
pub(crate) struct Expert {
    /// Its own eye (seeded as the agent's, drawn apart from it).
    perception: Perception,
    task: Option<usize>,
    plan: Option<Box<Planned>>,
    stage: Stage,
    motion: Option<Move>,
    /// The next waypoint of a path stage.
    waypoint: usize,
    /// Set when its plan failed or its grasp missed: it has no more advice.
    gave_up: bool,
}

impl Expert {
    pub(crate) fn new(perception: Perception) -> Self {
        Self {
            perception,
            task: None,
            plan: None,
            stage: Stage::Plan,
            motion: None,
            waypoint: 1,
            gave_up: false,
        }
    }
}

impl<P: Plant> Episode<P> {
    /// The action the runner's planner would take for the control period of `period_s` that
    /// begins now; `None` once the episode has ended, or when the expert has no advice (its
    /// plan for the task failed, or its grasp closed on nothing).
    pub fn expert_action(&mut self, period_s: f64) -> Option<EpisodeAction> {
        if self.report.is_some() || self.timed_out || self.expert.gave_up {
            return None;
        }
        let open = self.scene.gripper.open_width_m;
        let now = self.plant.time_s();
        // A call moves through the stages that end now, to the first that acts.
        for _ in 0..16 {
            let stage = self.expert.stage;
            let plan = self.expert.plan.as_deref();
            let act = |q: Joints, w: f64| EpisodeAction {
                q_target_rad: q,
                gripper_width_m: w,
            };
            match (stage, plan) {
                (Stage::Plan, _) => {
                    let Some(i) = self.current else {
                        // Every task is done: hold, open, until the episode is judged.
                        return Some(act(self.hold.q, open));
                    };
                    if !self.expert_plan(i) {
                        self.expert.gave_up = true;
                        return None;
                    }
                }
                (Stage::Approach | Stage::Carry, Some(plan)) => {
                    let (path, width) = if stage == Stage::Approach {
                        (plan.pick.approach.clone(), open)
                    } else {
                        (plan.place.carry.clone(), 0.0)
                    };
                    if self.expert.motion.is_none() {
                        let Some(goal) = path.get(self.expert.waypoint) else {
                            self.expert_next(if stage == Stage::Approach {
                                Stage::Descend
                            } else {
                                Stage::Place
                            });
                            continue;
                        };
                        let m = &self.scene.motion;
                        // From where the last move ended: the servo holds its goal.
                        let start = self.hold.q;
                        let Ok(traj) = JointMove::new(
                            start,
                            *goal,
                            m.joint_speed_rad_s,
                            m.joint_accel_rad_s2,
                            &JointSpeedLimits::UR5,
                        ) else {
                            self.expert.gave_up = true;
                            return None;
                        };
                        self.expert_begin(Box::new(traj), now);
                    }
                    match self.expert_sample(now, period_s) {
                        Some(q) => return Some(act(q, width)),
                        None => {
                            self.expert.motion = None;
                            self.expert.waypoint += 1;
                        }
                    }
                }
                (Stage::Descend | Stage::Lift | Stage::Place | Stage::Retreat, Some(plan)) => {
                    let (line, width, next) = match stage {
                        Stage::Descend => (plan.pick.descend.clone(), open, Stage::Close),
                        Stage::Lift => (plan.pick.lift.clone(), 0.0, Stage::Carry),
                        Stage::Place => (plan.place.place.clone(), 0.0, Stage::Release),
                        _ => (plan.place.retreat.clone(), open, Stage::Plan),
                    };
                    // The fingers must be open before the descent.
                    let opening = self.plant.gripper_width_m() < open - 0.002;
                    if stage == Stage::Descend && self.expert.motion.is_none() && opening {
                        return Some(act(line.q_start(), open));
                    }
                    if self.expert.motion.is_none() {
                        self.expert_begin(Box::new(line), now);
                    }
                    match self.expert_sample(now, period_s) {
                        Some(q) => return Some(act(q, width)),
                        None => self.expert_next(next),
                    }
                }
                (Stage::Close, Some(plan)) => {
                    let q = plan.pick.descend.q_goal();
                    match self.gripped {
                        Some((t, _)) if now - t >= GRIP_SETTLE_S => self.expert_next(Stage::Lift),
                        _ if self.plant.gripper_width_m() < 0.001 => {
                            self.expert.gave_up = true;
                            return None;
                        }
                        _ => return Some(act(q, 0.0)),
                    }
                }
                (Stage::Release, Some(plan)) => {
                    if self.current == self.expert.task {
                        return Some(act(plan.place.place.q_goal(), open));
                    }
                    self.expert_next(Stage::Retreat);
                }
                (_, None) => self.expert_next(Stage::Plan),
            }
        }
        None
    }

    /// Plans task `i` with the runner's planner from the perceived poses and the commanded
    /// joints; whether a plan was found.
    fn expert_plan(&mut self, i: usize) -> bool {
        let q = self.hold.q;
        let (open, closed) = robot_geometry(&self.plant, &self.scene, &self.model, &q);
        let p = &self.scene.perception;
        let largest = self
            .scene
            .cubes
            .values()
            .map(|c| c.size_m)
            .fold(0.0, f64::max);
        let planner = Planner {
            model: &self.model,
            scene: &self.scene,
            world_from_base: self.world_from_base,
            open,
            closed,
            uncertainty_m: 3.0 * (p.position_noise_m + p.yaw_noise_rad * largest / 2.0),
            searches_left: Counter::new(0),
        };
        let mut seen = std::collections::BTreeMap::new();
        for (name, cube) in &self.scene.cubes {
            if let Some(truth) = self.plant.cube_pose(name) {
                let o = self.expert.perception.observe_pose(&truth, cube.size_m);
                seen.insert(name.clone(), o.world_from_cube);
            }
        }
        let Ok(planned) = planner.plan_task(&self.mission.tasks[i], &seen, &q) else {
            return false;
        };
        self.expert.task = Some(i);
        self.expert.plan = Some(Box::new(planned));
        self.expert_next(Stage::Approach);
        true
    }

    fn expert_next(&mut self, stage: Stage) {
        self.expert.stage = stage;
        self.expert.motion = None;
        self.expert.waypoint = 1;
        if stage == Stage::Plan {
            self.expert.task = None;
            self.expert.plan = None;
        }
    }

    /// Begins a move now, slowed while a cube is held as the runner slows it.
    fn expert_begin(&mut self, traj: Box<dyn Trajectory + Send>, now: f64) {
        let slowdown = self.expert_slowdown(&*traj);
        self.expert.motion = Some(Move {
            traj,
            slowdown,
            start_s: now,
        });
    }

    /// The joint targets at the end of the period that begins now; `None` once the move and
    /// its settle ([`MOVE_SETTLE_S`]) are over.
    fn expert_sample(&self, now: f64, period_s: f64) -> Option<Joints> {
        let m = self.expert.motion.as_ref()?;
        let t = now - m.start_s;
        let duration = m.traj.duration_s() * m.slowdown;
        if t > duration + MOVE_SETTLE_S {
            return None;
        }
        Some(
            m.traj
                .sample(((t + period_s) / m.slowdown).min(m.traj.duration_s()))
                .q,
        )
    }

    /// The runner's uniform time scaling for a move with the held cube (1 with none).
    fn expert_slowdown(&self, traj: &dyn Trajectory) -> f64 {
        let (Some(held), Some(plan)) = (self.watch.held.as_ref(), self.expert.plan.as_deref())
        else {
            return 1.0;
        };
        let load = HeldLoad {
            mass_kg: held.mass_kg,
            grip_force_n: self.scene.gripper.force_n,
            pad_friction: self.scene.gripper.pad_friction,
            gravity_m_s2: Vector3::from(self.scene.physics.gravity_m_s2),
        };
        let tcp_from_cube = plan.pick.tcp_from_cube.translation.vector;
        let point = |q: &Joints| {
            (self.world_from_base * self.model.base_from_tcp(q) * Point3::from(tcp_from_cube))
                .coords
        };
        let accels = control::point_accelerations(traj, &point);
        load.timing(&accels).slowdown
    }
}
