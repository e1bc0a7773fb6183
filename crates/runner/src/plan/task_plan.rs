//! The plan as data: the phases and segments of a task, the pick and place halves the
//! planner fills in, and the [`TaskPlan`] value reports and recordings carry.
//!
//! Plain values: it knows nothing of how they are searched for.

use control::{CartesianMove, Joints};
use kinematics::Branch;
use nalgebra::{Isometry3, Vector3};
use serde::Serialize;

use crate::clearance::Clear;

/// The phases of a task, in order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    /// Joint move to above the cube, opening the gripper.
    Approach,
    /// Straight line down to the grasp pose.
    Descend,
    /// Close on the cube and squeeze.
    Close,
    /// Straight line up to the carry height.
    Lift,
    /// Joint move to above the target.
    Carry,
    /// Straight line down to the release pose.
    Place,
    /// Open the gripper.
    Release,
    /// Straight line up.
    Retreat,
}

impl Phase {
    /// The snake_case name.
    pub fn as_str(self) -> &'static str {
        match self {
            Phase::Approach => "approach",
            Phase::Descend => "descend",
            Phase::Close => "close",
            Phase::Lift => "lift",
            Phase::Carry => "carry",
            Phase::Place => "place",
            Phase::Release => "release",
            Phase::Retreat => "retreat",
        }
    }
}

/// How a segment moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Motion {
    /// Straight in joint space between consecutive waypoints.
    Joint,
    /// A straight TCP line (its waypoints are the start and the goal).
    Line,
    /// The gripper moves; the arm holds.
    Gripper,
}

/// One planned motion.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Segment {
    /// The task phase it belongs to.
    pub phase: Phase,
    /// How it moves.
    pub motion: Motion,
    /// Joint positions it passes through, rad: the start, any via points, the goal.
    pub waypoints_q: Vec<Joints>,
    /// The smallest distance to anything it was checked against, m (`None`: not checked, a
    /// plant without geometry).
    pub clearance_m: Option<f64>,
    /// Between what that distance was measured.
    pub closest: Option<String>,
}

/// How one joint move was found: a planning query, for the report and `--plan`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Query {
    /// The phase the move belongs to.
    pub phase: Phase,
    /// `template` (a fixed shape: straight, pan first, pan last, through a compact posture)
    /// or `rrt_connect` (the search).
    pub method: &'static str,
    /// The search's random samples (0 for a template).
    pub samples: usize,
    /// The search's tree nodes (0 for a template).
    pub nodes: usize,
    /// Wall-clock time of the query, s: the templates tried, and the search if it ran.
    pub wall_time_s: f64,
}

/// A task's plan, computed before it moves.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TaskPlan {
    /// 1-based task index.
    pub task: usize,
    /// The cube.
    pub cube: String,
    /// TCP yaw of the grasp about world z, rad.
    pub grasp_yaw_rad: f64,
    /// The hand's tilt from straight down, about the axis its fingers close along, at the
    /// grasp and so at the release (the cube stays level), rad: 0 unless no straight-down
    /// grasp could be planned (see docs/planning.md).
    pub grasp_tilt_rad: f64,
    /// TCP yaw at the release, rad.
    pub place_yaw_rad: f64,
    /// TCP height while carrying, m.
    pub carry_z_m: f64,
    /// Where the cube's centre is to end (world), m.
    pub target_m: [f64; 3],
    /// The IK branch of the grasp and of the place (`left/up/down`: shoulder, elbow, wrist).
    pub branches: [String; 2],
    /// The motions in order.
    pub segments: Vec<Segment>,
    /// The planning queries of its two joint moves (the approach, the carry): how each was
    /// found and what it took.
    pub queries: Vec<Query>,
    /// Wall-clock time of planning the whole task (every candidate and height tried), s.
    pub wall_time_s: f64,
}

/// The pick half of a task: approach, descend, lift.
#[derive(Debug, Clone)]
pub(crate) struct PickPlan {
    pub approach: Vec<Joints>,
    pub approach_clear: Option<Clear>,
    pub approach_query: Query,
    pub descend: CartesianMove,
    pub descend_clear: Option<Clear>,
    pub lift: CartesianMove,
    pub lift_clear: Option<Clear>,
    pub grasp_yaw_rad: f64,
    /// The hand's tilt about the axis its fingers close along, rad (0: straight down).
    pub grasp_tilt_rad: f64,
    pub branch: Option<Branch>,
    pub carry_z_m: f64,
    /// The cube in the TCP frame as planned (from perception, at the grasp pose).
    pub tcp_from_cube: Isometry3<f64>,
}

/// The place half of a task: carry, place, retreat.
#[derive(Debug, Clone)]
pub(crate) struct PlacePlan {
    pub carry: Vec<Joints>,
    pub carry_clear: Option<Clear>,
    pub carry_query: Query,
    pub place: CartesianMove,
    pub place_clear: Option<Clear>,
    pub retreat: CartesianMove,
    pub retreat_clear: Option<Clear>,
    pub place_yaw_rad: f64,
    pub branch: Option<Branch>,
    pub target: Vector3<f64>,
}

/// Both halves.
#[derive(Debug, Clone)]
pub(crate) struct Planned {
    pub pick: PickPlan,
    pub place: PlacePlan,
    /// Wall-clock time of planning it, s.
    pub wall_time_s: f64,
}

impl Planned {
    /// The plan as a value for reports and recordings.
    pub fn to_plan(&self, task: usize, cube: &str) -> TaskPlan {
        let queries = vec![
            self.pick.approach_query.clone(),
            self.place.carry_query.clone(),
        ];
        let seg = |phase, motion, waypoints_q: Vec<Joints>, clear: &Option<Clear>| Segment {
            phase,
            motion,
            waypoints_q,
            clearance_m: clear.as_ref().map(|c| c.min_distance_m),
            closest: clear.as_ref().map(|c| c.closest.clone()),
        };
        let line = |m: &CartesianMove| vec![m.q_start(), m.q_goal()];
        let p = &self.pick;
        let l = &self.place;
        let at = |q: Joints| vec![q];
        TaskPlan {
            task,
            cube: cube.to_string(),
            grasp_yaw_rad: p.grasp_yaw_rad,
            grasp_tilt_rad: p.grasp_tilt_rad,
            place_yaw_rad: l.place_yaw_rad,
            carry_z_m: p.carry_z_m,
            target_m: l.target.into(),
            branches: [branch_name(p.branch), branch_name(l.branch)],
            segments: vec![
                seg(
                    Phase::Approach,
                    Motion::Joint,
                    p.approach.clone(),
                    &p.approach_clear,
                ),
                seg(
                    Phase::Descend,
                    Motion::Line,
                    line(&p.descend),
                    &p.descend_clear,
                ),
                seg(Phase::Close, Motion::Gripper, at(p.descend.q_goal()), &None),
                seg(Phase::Lift, Motion::Line, line(&p.lift), &p.lift_clear),
                seg(Phase::Carry, Motion::Joint, l.carry.clone(), &l.carry_clear),
                seg(Phase::Place, Motion::Line, line(&l.place), &l.place_clear),
                seg(Phase::Release, Motion::Gripper, at(l.place.q_goal()), &None),
                seg(
                    Phase::Retreat,
                    Motion::Line,
                    line(&l.retreat),
                    &l.retreat_clear,
                ),
            ],
            queries,
            wall_time_s: self.wall_time_s,
        }
    }
}

fn branch_name(branch: Option<Branch>) -> String {
    match branch {
        Some(b) => format!(
            "{}/{}/{}",
            match b.shoulder {
                kinematics::Shoulder::Left => "left",
                kinematics::Shoulder::Right => "right",
            },
            match b.elbow {
                kinematics::Elbow::Up => "up",
                kinematics::Elbow::Down => "down",
            },
            match b.wrist {
                kinematics::Wrist::Up => "up",
                kinematics::Wrist::Down => "down",
            }
        ),
        None => "singular".to_string(),
    }
}
