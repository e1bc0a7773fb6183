//! Task planning: where to grasp and place a cube, which IK solution to move through, and a
//! collision-checked path for every motion of the task, computed before the task moves.
//!
//! A task is a top-down pick and place: approach above the cube at the carry height (a joint
//! move), descend (a straight line), close, lift (a line), carry above the target (a joint
//! move), place (a line), release, retreat (a line). The planner chooses:
//! - the grasp yaw among the cube's four face pairs, and the place yaw (aligned with the cube
//!   beneath for a stack; turned with the arm's swing on a table, so the wrist does not have
//!   to turn the cube back);
//! - the IK solution of each key pose among every branch and every 2 pi alternative of the
//!   pan and wrist 3 within the limits, preferring the branch the arm is on (a UR integrator
//!   keeps the shoulder, elbow and wrist configuration for the whole cell: a change of
//!   shoulder branch is what swings the arm over its head into the furniture), then the
//!   shortest move;
//! - for each joint move the first collision-free of: the straight joint-space move, the
//!   pan turned first (at the carry height: lift, then turn), the pan turned last, and both
//!   through a compact posture;
//! - the carry height: above everything in the cell by the carry clearance, raised by 0.1 m
//!   (twice) if nothing is clear at that height.
//!
//! Every motion is checked against the tables, the floor and every cube where perception says
//! it is (`clearance`): joint moves with `motion.clearance_m`, the lines near the
//! cube with `motion.approach_clearance_m`. The fingers may touch the cube they grasp, the
//! held cube may touch its support at the start of the lift and its target at the end of the
//! place. When no candidate is clear, the task is refused with `no_path` naming the body in
//! the way of the best candidate, before anything moves.

use std::collections::BTreeMap;
use std::f64::consts::{FRAC_PI_2, PI, TAU};

use control::{BodyRef, CartesianMove, CartesianOptions, Joints, PlanError};
use geometry::Solid;
use kinematics::{Branch, UrModel};
use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use scene::{Place, Scene, Task};
use serde::Serialize;

use crate::clearance::{
    Allowed, Blocked, Carried, Checker, Clear, RobotGeometry, World, cube_shape, tcp_down,
};
use crate::report::FailureKind;

/// Gap left between a placed cube's bottom and its support when the fingers open, m.
pub const PLACE_GAP_M: f64 = 0.001;
/// TCP acceleration on straight-line moves, m/s^2.
pub const CARTESIAN_ACCEL_M_S2: f64 = 0.5;
/// How many pick and place candidates are checked before a task is refused.
const MAX_PICK_CANDIDATES: usize = 12;
const MAX_PLACE_CANDIDATES: usize = 16;
/// Extra carry heights tried when nothing is clear at the first, m.
const CARRY_RAISES_M: [f64; 3] = [0.0, 0.1, 0.2];
/// Cost of changing IK branch, in radians of joint travel (see [`travel_cost`]).
const SHOULDER_CHANGE_COST: f64 = 6.0;
const ELBOW_CHANGE_COST: f64 = 3.0;
const WRIST_CHANGE_COST: f64 = 1.5;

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

/// A task's plan, computed before it moves.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TaskPlan {
    /// 1-based task index.
    pub task: usize,
    /// The cube.
    pub cube: String,
    /// TCP yaw of the grasp about world z, rad.
    pub grasp_yaw_rad: f64,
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
}

/// Why a task cannot be planned.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PlanFailure {
    pub kind: FailureKind,
    pub detail: String,
}

/// The pick half of a task: approach, descend, lift.
#[derive(Debug, Clone)]
pub(crate) struct PickPlan {
    pub approach: Vec<Joints>,
    pub approach_clear: Option<Clear>,
    pub descend: CartesianMove,
    pub descend_clear: Option<Clear>,
    pub lift: CartesianMove,
    pub lift_clear: Option<Clear>,
    pub grasp_yaw_rad: f64,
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
}

impl Planned {
    /// The plan as a value for reports and recordings.
    pub fn to_plan(&self, task: usize, cube: &str) -> TaskPlan {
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

/// The planner of one mission: the robot model and geometry, the scene's motion settings.
pub(crate) struct Planner<'a> {
    pub model: &'a UrModel,
    pub scene: &'a Scene,
    pub world_from_base: Isometry3<f64>,
    /// The robot's shapes with the gripper open, and at each grasp width (by cube name);
    /// `None` when the plant has no geometry (then nothing is collision-checked).
    pub open: Option<RobotGeometry>,
    pub closed: BTreeMap<String, RobotGeometry>,
    /// How much to grow cubes for what perception may get wrong, m.
    pub uncertainty_m: f64,
}

/// A candidate IK solution and what reaching it costs.
#[derive(Debug, Clone, Copy)]
struct Candidate {
    q: Joints,
    branch: Option<Branch>,
    cost: f64,
}

impl Planner<'_> {
    fn checker<'w>(&'w self, world: &'w World) -> Checker<'w> {
        Checker {
            model: self.model,
            world_from_base: self.world_from_base,
            world,
        }
    }

    fn base_from(&self, world_from_tcp: &Isometry3<f64>) -> Isometry3<f64> {
        self.world_from_base.inverse() * world_from_tcp
    }

    /// The world pose of the TCP at `q`.
    pub fn world_from_tcp(&self, q: &Joints) -> Isometry3<f64> {
        self.world_from_base * self.model.base_from_tcp(q)
    }

    /// Every IK solution of `world_from_tcp` within the limits, each joint shifted by 2 pi
    /// nearest `q_ref`, plus the other 2 pi alternatives of the pan and wrist 3.
    fn ik_all(&self, world_from_tcp: &Isometry3<f64>, q_ref: &Joints) -> Vec<(Joints, Branch)> {
        let result = self.model.ik_tcp(&self.base_from(world_from_tcp), q_ref[5]);
        let mut out: Vec<(Joints, Branch)> = Vec::new();
        let limits = &self.model.limits;
        for solution in &result {
            let Some(q) = limits.shift_into_limits(&solution.q, q_ref) else {
                continue;
            };
            for pan in [0.0, TAU, -TAU] {
                for wrist in [0.0, TAU, -TAU] {
                    let mut v = q;
                    v[0] += pan;
                    v[5] += wrist;
                    if limits.contains(&v)
                        && !out
                            .iter()
                            .any(|(w, _)| (0..6).all(|i| (w[i] - v[i]).abs() < 1e-9))
                    {
                        out.push((v, solution.branch));
                    }
                }
            }
        }
        out
    }

    /// The IK branch of configuration `q` (`None` near a singularity, where branches meet).
    pub fn branch_of(&self, q: &Joints) -> Option<Branch> {
        let result = self.model.ik_tcp(&self.model.base_from_tcp(q), q[5]);
        let same = |a: f64, b: f64| kinematics::wrap_to_pi(a - b).abs() < 1e-6;
        let mut found = result
            .iter()
            .filter(|s| (0..6).all(|i| same(s.q[i], q[i])))
            .map(|s| s.branch);
        let first = found.next()?;
        // Two branches at the same joints: a singular configuration, no branch to keep.
        if found.next().is_some() {
            return None;
        }
        Some(first)
    }

    fn candidates(
        &self,
        world_from_tcp: &Isometry3<f64>,
        q_from: &Joints,
        branch_from: Option<Branch>,
    ) -> Vec<Candidate> {
        self.ik_all(world_from_tcp, q_from)
            .into_iter()
            .map(|(q, branch)| Candidate {
                q,
                branch: Some(branch),
                cost: travel_cost(q_from, &q) + branch_cost(branch_from, Some(branch)),
            })
            .collect()
    }

    fn line(
        &self,
        q_start: Joints,
        world_from_goal: &Isometry3<f64>,
    ) -> Result<CartesianMove, PlanError> {
        let options = CartesianOptions {
            speed_m_s: self.scene.motion.cartesian_speed_m_s,
            accel_m_s2: CARTESIAN_ACCEL_M_S2,
            ..CartesianOptions::default()
        };
        CartesianMove::plan_with_options(
            self.model,
            q_start,
            self.base_from(world_from_goal),
            &options,
        )
    }

    /// Checks a path, or says it is clear when there is no geometry.
    fn check(
        &self,
        world: &World,
        path: &[Joints],
        robot: Option<&RobotGeometry>,
        carried: Option<&Carried>,
        allowed: &Allowed,
        clearance_m: f64,
    ) -> Result<Option<Clear>, Blocked> {
        let Some(robot) = robot else { return Ok(None) };
        self.checker(world)
            .check(path, robot, carried, allowed, clearance_m)
            .map(Some)
    }

    /// The joint path from `a` to `b` that is clear: straight, pan first, pan last, or through
    /// a compact posture; the straight path's obstruction if none is.
    fn joint_path(
        &self,
        world: &World,
        a: &Joints,
        b: &Joints,
        robot: Option<&RobotGeometry>,
        carried: Option<&Carried>,
    ) -> Result<(Vec<Joints>, Option<Clear>), Blocked> {
        let allowed = self.allowed_shoulder();
        let clearance = self.scene.motion.clearance_m;
        let mut pan_first = *a;
        pan_first[0] = b[0];
        let mut pan_last = *b;
        pan_last[0] = a[0];
        // Compact: upper arm up, forearm folded forward and down over the base, wrist as is.
        let compact =
            |q: &Joints| -> Joints { [q[0], -FRAC_PI_2, q[2].signum() * 2.3, q[3], q[4], q[5]] };
        let options: Vec<Vec<Joints>> = vec![
            vec![*a, *b],
            vec![*a, pan_first, *b],
            vec![*a, pan_last, *b],
            vec![*a, compact(a), compact(b), *b],
        ];
        let mut first_block = None;
        for path in options {
            if path.iter().any(|q| !self.model.limits.contains(q)) {
                continue;
            }
            match self.check(world, &path, robot, carried, &allowed, clearance) {
                Ok(clear) => return Ok((dedup(path), clear)),
                Err(blocked) => {
                    first_block.get_or_insert(blocked);
                }
            }
        }
        Err(first_block.unwrap_or(Blocked {
            part: "the arm".into(),
            body: BodyRef::Floor,
            distance_m: 0.0,
            at_fraction: 0.0,
        }))
    }

    fn allowed_shoulder(&self) -> Allowed {
        let mut allowed = Allowed::default();
        if let Some(table) = crate::execute::base_table(self.scene) {
            allowed.shoulder.insert(BodyRef::Table(table));
        }
        allowed
    }

    /// The carry height for moving `cube` between `a` and `b` (TCP z): above both by the
    /// approach height, and above every cube top and table top in the cell by the carry
    /// clearance plus what hangs below the TCP.
    fn carry_z(&self, world: &World, cube: &str, a_z: f64, b_z: f64) -> f64 {
        let size = self.scene.cubes.get(cube).map_or(0.05, |c| c.size_m);
        let approach = self.scene.motion.approach_height_m;
        let tallest = world
            .obstacles
            .iter()
            .filter_map(|o| match &o.body {
                BodyRef::Cube(name) if name != cube => {
                    let s = self.scene.cubes.get(name)?.size_m;
                    Some(o.world_from_obstacle.translation.z + s / 2.0)
                }
                BodyRef::Table(name) => Some(self.scene.tables.get(name)?.top_z_m),
                _ => None,
            })
            .fold(0.0, f64::max);
        (a_z.max(b_z) + approach).max(tallest + self.scene.motion.carry_clearance_m + size / 2.0)
    }

    /// Plans the pick half of a task: the cube `cube` at `world_from_cube` (perceived) resting
    /// on `support`, from the arm at `q_now`; `place_z` is the TCP height of the release (for
    /// the carry height).
    #[allow(clippy::too_many_arguments)]
    fn plan_pick(
        &self,
        world: &World,
        cube: &str,
        world_from_cube: &Isometry3<f64>,
        support: &BodyRef,
        q_now: &Joints,
        carry_z: f64,
    ) -> Result<PickPlan, PlanFailure> {
        let branch_now = self.branch_of(q_now);
        let cube_yaw = yaw_of(&world_from_cube.rotation);
        let size = self.scene.cubes.get(cube).map_or(0.05, |c| c.size_m);
        let mut candidates = Vec::new();
        let mut last_error: Option<PlanFailure> = None;
        for k in 0..4 {
            let yaw = cube_yaw + f64::from(k) * FRAC_PI_2;
            let grasp = tcp_down(world_from_cube.translation.vector, yaw);
            let mut above = grasp;
            above.translation.vector.z = carry_z;
            let found = self.candidates(&above, q_now, branch_now);
            if found.is_empty() {
                let reason = self
                    .model
                    .ik_tcp(&self.base_from(&above), q_now[5])
                    .unreachable()
                    .map_or("no solution within the joint limits".to_string(), |u| {
                        u.to_string()
                    });
                last_error.get_or_insert(PlanFailure {
                    kind: FailureKind::IkUnreachable,
                    detail: format!(
                        "the pose above the cube {} is unreachable: {reason}",
                        fmt_p(&above)
                    ),
                });
            }
            for c in found {
                candidates.push((c, yaw, grasp, above));
            }
        }
        candidates.sort_by(|a, b| a.0.cost.total_cmp(&b.0.cost));
        let open = self.open.as_ref();
        let closed = self.closed.get(cube).or(open);
        let carried = Carried {
            name: cube.to_string(),
            tcp_from_cube: Isometry3::identity(),
            solid: Solid::new(&cube_shape(size)),
        };
        for (candidate, yaw, grasp, above) in candidates.into_iter().take(MAX_PICK_CANDIDATES) {
            let descend = match self.line(candidate.q, &grasp) {
                Ok(m) => m,
                Err(e) => {
                    last_error.get_or_insert(plan_error(e, "the descent to the cube"));
                    continue;
                }
            };
            let lift = match self.line(descend.q_goal(), &above) {
                Ok(m) => m,
                Err(e) => {
                    last_error.get_or_insert(plan_error(e, "the lift"));
                    continue;
                }
            };
            let tcp_from_cube = grasp.inverse() * world_from_cube;
            let carried = Carried {
                tcp_from_cube,
                ..carried.clone()
            };
            let mut descend_allowed = self.allowed_shoulder();
            descend_allowed
                .fingers
                .insert(BodyRef::Cube(cube.to_string()));
            let near = self.scene.motion.approach_clearance_m;
            let descend_clear = match self.check(
                world,
                descend.samples_q(),
                open,
                None,
                &descend_allowed,
                near,
            ) {
                Ok(c) => c,
                Err(b) => {
                    last_error.get_or_insert(no_path(&b, "the descent to the cube"));
                    continue;
                }
            };
            let mut lift_allowed = self.allowed_shoulder();
            lift_allowed.carried.insert(support.clone());
            let lift_clear = match self.check(
                world,
                lift.samples_q(),
                closed,
                Some(&carried),
                &lift_allowed,
                near,
            ) {
                Ok(c) => c,
                Err(b) => {
                    last_error.get_or_insert(no_path(&b, "the lift"));
                    continue;
                }
            };
            let (approach, approach_clear) =
                match self.joint_path(world, q_now, &candidate.q, open, None) {
                    Ok(p) => p,
                    Err(b) => {
                        last_error.get_or_insert(no_path(&b, "the approach"));
                        continue;
                    }
                };
            return Ok(PickPlan {
                approach,
                approach_clear,
                descend,
                descend_clear,
                lift,
                lift_clear,
                grasp_yaw_rad: yaw,
                branch: candidate.branch,
                carry_z_m: carry_z,
                tcp_from_cube,
            });
        }
        Err(last_error.unwrap_or(PlanFailure {
            kind: FailureKind::IkUnreachable,
            detail: "no grasp pose has an IK solution within the joint limits".into(),
        }))
    }

    /// Plans the place half: the cube held at `tcp_from_cube` from the arm at `q_lift_end`
    /// (on `branch_now`) to `target` on `support` (`support_yaw`: the yaw of the cube beneath,
    /// for a stack), releasing `release_height_m` above the rest pose. `prefer` puts a yaw and
    /// branch first (a re-plan keeps to the plan).
    #[allow(clippy::too_many_arguments)]
    pub fn plan_place(
        &self,
        world: &World,
        cube: &str,
        tcp_from_cube: &Isometry3<f64>,
        q_lift_end: &Joints,
        target: Vector3<f64>,
        support: &BodyRef,
        yaws: &[f64],
        release_height_m: f64,
        carry_z: f64,
        prefer: Option<(f64, Option<Branch>)>,
    ) -> Result<PlacePlan, PlanFailure> {
        let branch_now = self.branch_of(q_lift_end);
        let size = self.scene.cubes.get(cube).map_or(0.05, |c| c.size_m);
        let open = self.open.as_ref();
        let closed = self.closed.get(cube).or(open);
        let carried = Carried {
            name: cube.to_string(),
            tcp_from_cube: *tcp_from_cube,
            solid: Solid::new(&cube_shape(size)),
        };
        let release = target + Vector3::new(0.0, 0.0, PLACE_GAP_M + release_height_m);
        let mut candidates = Vec::new();
        let mut last_error: Option<PlanFailure> = None;
        for &yaw in yaws {
            // The TCP pose that puts the cube's centre at `release`, TCP down at `yaw`.
            let rotation = tcp_down(Vector3::zeros(), yaw).rotation;
            let position = release - rotation * tcp_from_cube.translation.vector;
            let place = Isometry3::from_parts(position.into(), rotation);
            let mut above = place;
            above.translation.vector.z = carry_z.max(place.translation.z);
            let found = self.candidates(&above, q_lift_end, branch_now);
            if found.is_empty() {
                let reason = self
                    .model
                    .ik_tcp(&self.base_from(&above), q_lift_end[5])
                    .unreachable()
                    .map_or("no solution within the joint limits".to_string(), |u| {
                        u.to_string()
                    });
                last_error.get_or_insert(PlanFailure {
                    kind: FailureKind::IkUnreachable,
                    detail: format!(
                        "the pose above the target {} is unreachable: {reason}",
                        fmt_p(&above)
                    ),
                });
            }
            for mut c in found {
                if let Some((p_yaw, p_branch)) = prefer
                    && wrap(p_yaw - yaw).abs() < 1e-6
                    && p_branch == c.branch
                {
                    c.cost -= 100.0;
                }
                candidates.push((c, yaw, place, above));
            }
        }
        candidates.sort_by(|a, b| a.0.cost.total_cmp(&b.0.cost));
        let near = self.scene.motion.approach_clearance_m;
        for (candidate, yaw, place_pose, _above) in
            candidates.into_iter().take(MAX_PLACE_CANDIDATES)
        {
            let place = match self.line(candidate.q, &place_pose) {
                Ok(m) => m,
                Err(e) => {
                    last_error.get_or_insert(plan_error(e, "the place descent"));
                    continue;
                }
            };
            let mut retreat_goal = place_pose;
            retreat_goal.translation.vector.z =
                carry_z.max(place_pose.translation.z + self.scene.motion.approach_height_m);
            let retreat = match self.line(place.q_goal(), &retreat_goal) {
                Ok(m) => m,
                Err(e) => {
                    last_error.get_or_insert(plan_error(e, "the retreat"));
                    continue;
                }
            };
            let mut place_allowed = self.allowed_shoulder();
            place_allowed.carried.insert(support.clone());
            let place_clear = match self.check(
                world,
                place.samples_q(),
                closed,
                Some(&carried),
                &place_allowed,
                near,
            ) {
                Ok(c) => c,
                Err(b) => {
                    last_error.get_or_insert(no_path(&b, "the place descent"));
                    continue;
                }
            };
            // After the release the cube stands at the target: the fingers open around it and
            // withdraw.
            let mut after = world.clone();
            let world_from_cube = self.world_from_tcp(&place.q_goal()) * tcp_from_cube;
            let mut rest = world_from_cube;
            rest.translation.vector.z = target.z;
            after.set_cube(self.scene, cube, rest);
            let mut retreat_allowed = self.allowed_shoulder();
            retreat_allowed
                .fingers
                .insert(BodyRef::Cube(cube.to_string()));
            let retreat_clear = match self.check(
                &after,
                retreat.samples_q(),
                open,
                None,
                &retreat_allowed,
                near,
            ) {
                Ok(c) => c,
                Err(b) => {
                    last_error.get_or_insert(no_path(&b, "the release and retreat"));
                    continue;
                }
            };
            let (carry, carry_clear) =
                match self.joint_path(world, q_lift_end, &candidate.q, closed, Some(&carried)) {
                    Ok(p) => p,
                    Err(b) => {
                        last_error.get_or_insert(no_path(&b, "the carry"));
                        continue;
                    }
                };
            return Ok(PlacePlan {
                carry,
                carry_clear,
                place,
                place_clear,
                retreat,
                retreat_clear,
                place_yaw_rad: yaw,
                branch: candidate.branch,
                target,
            });
        }
        Err(last_error.unwrap_or(PlanFailure {
            kind: FailureKind::IkUnreachable,
            detail: "no place pose has an IK solution within the joint limits".into(),
        }))
    }

    /// Plans a whole task from the arm at `q_now`, the cubes where `seen` says.
    pub fn plan_task(
        &self,
        task: &Task,
        seen: &BTreeMap<String, Isometry3<f64>>,
        q_now: &Joints,
    ) -> Result<Planned, PlanFailure> {
        let cube = task.cube.as_str();
        let Some(world_from_cube) = seen.get(cube).copied() else {
            return Err(PlanFailure {
                kind: FailureKind::NoPath,
                detail: format!("the cube {cube} is not seen"),
            });
        };
        let mut world = World::new(self.scene, seen, self.uncertainty_m);
        world.nominal(self.scene, cube);
        let mut carried_world = world.clone();
        carried_world
            .obstacles
            .retain(|o| o.body != BodyRef::Cube(cube.to_string()));
        let support = support_of(self.scene, seen, cube);
        let target = place_target(self.scene, task, seen);
        let (target_support, support_yaw) = match &task.place {
            Place::Table { table, .. } => (BodyRef::Table(table.clone()), None),
            Place::OnCube { on } => (
                BodyRef::Cube(on.clone()),
                seen.get(on).map(|p| yaw_of(&p.rotation)),
            ),
        };
        let mut last = None;
        for raise in CARRY_RAISES_M {
            let carry_z =
                self.carry_z(&world, cube, world_from_cube.translation.z, target.z) + raise;
            let pick =
                match self.plan_pick(&world, cube, &world_from_cube, &support, q_now, carry_z) {
                    Ok(p) => p,
                    Err(e) => {
                        let retry = e.kind == FailureKind::NoPath;
                        last = Some(e);
                        if retry {
                            continue;
                        }
                        break;
                    }
                };
            let yaws = self.place_yaws(&pick, &world_from_cube, target, support_yaw);
            match self.plan_place(
                &carried_world,
                cube,
                &pick.tcp_from_cube,
                &pick.lift.q_goal(),
                target,
                &target_support,
                &yaws,
                task.release_height_m,
                carry_z,
                None,
            ) {
                Ok(place) => return Ok(Planned { pick, place }),
                Err(e) => {
                    let retry = e.kind == FailureKind::NoPath;
                    last = Some(e);
                    if !retry {
                        break;
                    }
                }
            }
        }
        Err(last.unwrap_or(PlanFailure {
            kind: FailureKind::NoPath,
            detail: "no plan".into(),
        }))
    }

    /// The TCP yaws to try at the release: aligned with the cube beneath (its four faces) on a
    /// stack; on a table the grasp yaw turned with the arm's swing about the base, and its
    /// quarter turns.
    pub fn place_yaws(
        &self,
        pick: &PickPlan,
        world_from_cube: &Isometry3<f64>,
        target: Vector3<f64>,
        support_yaw: Option<f64>,
    ) -> Vec<f64> {
        let in_hand = yaw_of(&pick.tcp_from_cube.rotation);
        let base = self.world_from_base.translation.vector;
        let azimuth = |p: Vector3<f64>| (p.y - base.y).atan2(p.x - base.x);
        let first = match support_yaw {
            // The cube's yaw is the TCP's plus its yaw in the hand (about the TCP's z, which
            // points down: a turn of the world yaw the other way).
            Some(s) => s + in_hand,
            None => {
                pick.grasp_yaw_rad + azimuth(target) - azimuth(world_from_cube.translation.vector)
            }
        };
        [0.0, FRAC_PI_2, -FRAC_PI_2, PI]
            .iter()
            .map(|k| wrap(first + k))
            .collect()
    }
}

/// What `cube` rests on in `seen`: the cube right below it, else the table under it, else the
/// floor.
pub(crate) fn support_of(
    scene: &Scene,
    seen: &BTreeMap<String, Isometry3<f64>>,
    cube: &str,
) -> BodyRef {
    let Some(pose) = seen.get(cube) else {
        return BodyRef::Floor;
    };
    let size = scene.cubes.get(cube).map_or(0.05, |c| c.size_m);
    let p = pose.translation.vector;
    for (name, other) in seen {
        if name == cube {
            continue;
        }
        let s = scene.cubes.get(name).map_or(0.05, |c| c.size_m);
        let q = other.translation.vector;
        let horizontal = ((p.x - q.x).powi(2) + (p.y - q.y).powi(2)).sqrt();
        let vertical = p.z - q.z - (size + s) / 2.0;
        if horizontal < s / 2.0 && vertical.abs() < 0.01 {
            return BodyRef::Cube(name.clone());
        }
    }
    for (name, t) in &scene.tables {
        if (p.x - t.center_m[0]).abs() <= t.size_m[0] / 2.0
            && (p.y - t.center_m[1]).abs() <= t.size_m[1] / 2.0
            && (p.z - size / 2.0 - t.top_z_m).abs() < 0.01
        {
            return BodyRef::Table(name.clone());
        }
    }
    BodyRef::Floor
}

/// The target centre of a task's cube, from where the cubes are (or will be).
pub(crate) fn place_target(
    scene: &Scene,
    task: &Task,
    cubes: &BTreeMap<String, Isometry3<f64>>,
) -> Vector3<f64> {
    let size_of = |name: &str| scene.cubes.get(name).map_or(0.05, |c| c.size_m);
    let size = size_of(&task.cube);
    let offset = Vector3::new(task.offset_m[0], task.offset_m[1], 0.0);
    match &task.place {
        Place::Table { table, at_m } => match scene.tables.get(table) {
            Some(t) => {
                Vector3::new(
                    t.center_m[0] + at_m[0],
                    t.center_m[1] + at_m[1],
                    t.top_z_m + size / 2.0,
                ) + offset
            }
            None => Vector3::zeros(),
        },
        Place::OnCube { on } => {
            let below = cubes
                .get(on)
                .map(|p| p.translation.vector)
                .unwrap_or_default();
            below + Vector3::new(0.0, 0.0, (size_of(on) + size) / 2.0) + offset
        }
    }
}

/// Joint travel cost: the largest joint change (the move's duration at a common speed) plus
/// a fifth of the summed changes (how much of the arm swings).
pub(crate) fn travel_cost(a: &Joints, b: &Joints) -> f64 {
    let d: Vec<f64> = (0..6).map(|i| (b[i] - a[i]).abs()).collect();
    d.iter().copied().fold(0.0, f64::max) + 0.2 * d.iter().sum::<f64>()
}

fn branch_cost(from: Option<Branch>, to: Option<Branch>) -> f64 {
    let (Some(a), Some(b)) = (from, to) else {
        return 0.0;
    };
    let mut cost = 0.0;
    if a.shoulder != b.shoulder {
        cost += SHOULDER_CHANGE_COST;
    }
    if a.elbow != b.elbow {
        cost += ELBOW_CHANGE_COST;
    }
    if a.wrist != b.wrist {
        cost += WRIST_CHANGE_COST;
    }
    cost
}

fn no_path(blocked: &Blocked, what: &str) -> PlanFailure {
    PlanFailure {
        kind: FailureKind::NoPath,
        detail: format!("{what}: {blocked}"),
    }
}

fn plan_error(e: PlanError, what: &str) -> PlanFailure {
    PlanFailure {
        kind: match e {
            PlanError::Unreachable { .. } => FailureKind::IkUnreachable,
            _ => FailureKind::SingularPath,
        },
        detail: format!("{what}: {e}"),
    }
}

fn dedup(path: Vec<Joints>) -> Vec<Joints> {
    let mut out: Vec<Joints> = Vec::with_capacity(path.len());
    for q in path {
        if out
            .last()
            .is_none_or(|p| (0..6).any(|i| (p[i] - q[i]).abs() > 1e-12))
        {
            out.push(q);
        }
    }
    out
}

/// Yaw of a rotation about world z, from its x axis projected on the ground plane.
pub(crate) fn yaw_of(rotation: &UnitQuaternion<f64>) -> f64 {
    let x = rotation * Vector3::x();
    x.y.atan2(x.x)
}

/// `x` wrapped to (-pi, pi].
pub(crate) fn wrap(x: f64) -> f64 {
    let y = x.rem_euclid(TAU);
    if y > PI { y - TAU } else { y }
}

fn fmt_p(pose: &Isometry3<f64>) -> String {
    let p = pose.translation.vector;
    format!("({:.3}, {:.3}, {:.3}) m", p.x, p.y, p.z)
}
