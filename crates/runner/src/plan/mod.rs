//! Task planning: where to grasp and place a cube, which IK solution to move through, and a
//! collision-checked path for every motion of the task, computed before the task moves.
//!
//! A task is a pick and place from above: approach above the cube at the carry height (a
//! joint move), descend (a straight line), close, lift (a line), carry above the target (a
//! joint move), place (a line), release, retreat (a line). The hand points straight down,
//! or, when no plan with it is clear, leans about the axis its fingers close along
//! ([`GRASP_TILTS_RAD`]). The planner chooses:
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
//!
//! The modules: `task_plan` the plan as data; `candidates` the IK solutions of a key pose
//! and their costs; `shapes` the fixed joint-move templates; `heights` the carry heights;
//! `grasp` the pick half; `place` the place half. This module holds the planner, its
//! primitives (straight lines, collision checks) and the whole task.

mod candidates;
mod grasp;
mod heights;
mod place;
mod route;
mod search;
mod shapes;
mod single;
mod task_plan;

use std::cell::Cell;
use std::collections::BTreeMap;
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI, TAU};
use std::time::Instant;

use control::{BodyRef, CartesianMove, CartesianOptions, Joints, PlanError};
use kinematics::UrModel;
use nalgebra::{Isometry3, Vector3};
use scene::{Scene, Task};

pub use single::{JointMovePlan, plan_joint_move};
pub use task_plan::{Motion, Phase, Query, Segment, TaskPlan};
pub(crate) use task_plan::{PickPlan, PlacePlan, Planned};

use crate::clearance::{Allowed, Blocked, Carried, Checker, Clear, RobotGeometry, World, tcp_down};
use crate::failure::FailureKind;
use crate::support::{base_table, place_target, support_of, support_yaw, target_support, yaw_of};

/// Gap left between a placed cube's bottom and its support when the fingers open, m.
pub const PLACE_GAP_M: f64 = 0.001;
/// TCP acceleration on straight-line moves, m/s^2.
pub const CARTESIAN_ACCEL_M_S2: f64 = 0.5;

/// Why a task cannot be planned.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PlanFailure {
    pub kind: FailureKind,
    pub detail: String,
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
    /// How many more joint moves may call the search in this planning pass (0: templates
    /// only). [`Planner::plan_task`] sets it per pass; a re-plan sets it for itself.
    pub searches_left: Cell<usize>,
}

/// The hand's tilts tried, in turn, when no task plan has the hand straight down, rad: each
/// set both ways about the axis the fingers close along (with the grasp's four yaws, every
/// way the hand can lean, and both wrist turns of each). A tilted hand moves the wrist off
/// the vertical above the cube by about the hand's length times the tilt's sine (0.27 m x
/// 0.39 = 0.10 m at 0.4 rad), out of the way of a pillar beside the cube or the target
/// that the forearm would meet; the pads stay parallel to the faces they grip.
pub const GRASP_TILTS_RAD: [[f64; 2]; 4] = [[0.4, -0.4], [0.7, -0.7], [1.0, -1.0], [1.3, -1.3]];

/// Searches allowed per carry height in the search pass: a task's two joint moves for the
/// first few candidates (each search is bounded by `motion.plan_max_samples`).
pub(crate) const SEARCHES_PER_HEIGHT: usize = 4;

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

    fn allowed_shoulder(&self) -> Allowed {
        let mut allowed = Allowed::default();
        if let Some(table) = base_table(self.scene) {
            allowed.shoulder.insert(BodyRef::Table(table));
        }
        allowed
    }

    /// The failure of a pose above `what` (the cube, the target) without an IK solution: a
    /// route that is out of reach (`no_path`; a lower carry height may do).
    fn unreachable_above(&self, above: &Isometry3<f64>, q_ref: &Joints, what: &str) -> PlanFailure {
        let reason = self
            .model
            .ik_tcp(&self.base_from(above), q_ref[5])
            .unreachable()
            .map_or("no solution within the joint limits".to_string(), |u| {
                u.to_string()
            });
        PlanFailure {
            kind: FailureKind::NoPath,
            detail: format!(
                "the pose above {what} {} is unreachable: {reason}",
                fmt_p(above)
            ),
        }
    }

    /// Plans a whole task from the arm at `q_now`, the cubes where `seen` says.
    ///
    /// First the cube's and the target's own poses must be reachable (else `ik_unreachable`:
    /// nothing else is named so). Then the hand straight down, and only when that finds
    /// nothing, tilted ([`GRASP_TILTS_RAD`]); each over the carry heights
    /// ([`Self::plan_heights`]). The first plan found is the plan; otherwise the failure of the
    /// hand straight down, which says best what is in the way of the usual grasp.
    pub fn plan_task(
        &self,
        task: &Task,
        seen: &BTreeMap<String, Isometry3<f64>>,
        q_now: &Joints,
    ) -> Result<Planned, PlanFailure> {
        let started = Instant::now();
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
        carried_world.remove_cube(cube);
        let target = place_target(self.scene, task, seen);
        self.reachable(&world_from_cube, target, task, q_now)?;
        let ctx = TaskTry {
            task,
            world: &world,
            carried_world: &carried_world,
            world_from_cube,
            support: support_of(self.scene, seen, cube),
            target,
            target_support: target_support(task),
            support_yaw: support_yaw(task, seen),
            q_now,
        };
        let heights =
            self.carry_heights(&world, cube, &world_from_cube.translation.vector, &target);
        let mut first = None;
        for tilts in std::iter::once(&[0.0][..]).chain(GRASP_TILTS_RAD.iter().map(|t| &t[..])) {
            match self.plan_heights(&ctx, &heights, tilts) {
                Ok((pick, place)) => {
                    return Ok(Planned {
                        pick,
                        place,
                        wall_time_s: started.elapsed().as_secs_f64(),
                    });
                }
                Err(e) => {
                    first.get_or_insert(e);
                }
            }
        }
        Err(first.unwrap_or(PlanFailure {
            kind: FailureKind::NoPath,
            detail: "no carry height to try".into(),
        }))
    }

    /// A task over the carry heights ([`Self::carry_heights`]) with the hand at `tilts`: two
    /// passes, the templates only at every height, then the search allowed
    /// ([`SEARCHES_PER_HEIGHT`] per height) at the heights marked for it. The first plan
    /// found; otherwise the failure at the search pass's last (lowest) height, or the first
    /// pass's first.
    fn plan_heights(
        &self,
        ctx: &TaskTry<'_>,
        heights: &[heights::Height],
        tilts: &[f64],
    ) -> Result<(PickPlan, PlacePlan), PlanFailure> {
        let mut first = None;
        let mut searched = None;
        for search in [false, true] {
            for h in heights.iter().filter(|h| !search || h.search) {
                self.searches_left
                    .set(if search { SEARCHES_PER_HEIGHT } else { 0 });
                match self.plan_at(ctx, h.z, tilts) {
                    Ok(plan) => {
                        self.searches_left.set(0);
                        return Ok(plan);
                    }
                    // The last height of the search pass is the lowest, with the most
                    // room: its failure says best what is in the way.
                    Err(e) if search => searched = Some(e),
                    Err(e) => {
                        first.get_or_insert(e);
                    }
                }
            }
        }
        self.searches_left.set(0);
        Err(searched.or(first).unwrap_or(PlanFailure {
            kind: FailureKind::NoPath,
            detail: "no carry height to try".into(),
        }))
    }

    /// The pick and the place of a task at one carry height, the hand at one of `tilts`.
    fn plan_at(
        &self,
        ctx: &TaskTry<'_>,
        carry_z: f64,
        tilts: &[f64],
    ) -> Result<(PickPlan, PlacePlan), PlanFailure> {
        let cube = ctx.task.cube.as_str();
        let pick = self.plan_pick(
            ctx.world,
            cube,
            &ctx.world_from_cube,
            &ctx.support,
            ctx.q_now,
            carry_z,
            tilts,
        )?;
        let yaws = self.place_yaws(&pick, &ctx.world_from_cube, ctx.target, ctx.support_yaw);
        let place = self.plan_place(
            ctx.carried_world,
            cube,
            &pick.tcp_from_cube,
            &pick.lift.q_goal(),
            ctx.target,
            &ctx.target_support,
            &yaws,
            pick.grasp_tilt_rad,
            ctx.task.release_height_m,
            carry_z,
            None,
        )?;
        Ok((pick, place))
    }

    /// `ik_unreachable` when no grasp pose of the cube (TCP down at any face pair) or no
    /// release pose at the target (TCP down at any of eight yaws) has an IK solution within
    /// the joint limits: the cube's or the target's own pose, not a route to it.
    fn reachable(
        &self,
        world_from_cube: &Isometry3<f64>,
        target: Vector3<f64>,
        task: &Task,
        q_ref: &Joints,
    ) -> Result<(), PlanFailure> {
        let cube_yaw = yaw_of(&world_from_cube.rotation);
        let grasps = (0..4).map(|k| {
            tcp_down(
                world_from_cube.translation.vector,
                cube_yaw + f64::from(k) * FRAC_PI_2,
            )
        });
        self.any_reachable(grasps, q_ref, "the grasp pose of the cube")?;
        let release = target + Vector3::new(0.0, 0.0, PLACE_GAP_M + task.release_height_m);
        let releases = (0..8).map(|k| tcp_down(release, f64::from(k) * FRAC_PI_4));
        self.any_reachable(releases, q_ref, "the release pose at the target")
    }

    fn any_reachable(
        &self,
        poses: impl Iterator<Item = Isometry3<f64>>,
        q_ref: &Joints,
        what: &str,
    ) -> Result<(), PlanFailure> {
        let mut first = None;
        for pose in poses {
            if !self.ik_all(&pose, q_ref).is_empty() {
                return Ok(());
            }
            first.get_or_insert(pose);
        }
        let pose = first.unwrap_or_else(Isometry3::identity);
        let reason = self
            .model
            .ik_tcp(&self.base_from(&pose), q_ref[5])
            .unreachable()
            .map_or("no solution within the joint limits".to_string(), |u| {
                u.to_string()
            });
        Err(PlanFailure {
            kind: FailureKind::IkUnreachable,
            detail: format!(
                "{what} {} is unreachable at any yaw: {reason}",
                fmt_p(&pose)
            ),
        })
    }
}

/// What every carry height of one task is tried with.
struct TaskTry<'a> {
    task: &'a Task,
    world: &'a World,
    carried_world: &'a World,
    world_from_cube: Isometry3<f64>,
    support: BodyRef,
    target: Vector3<f64>,
    target_support: BodyRef,
    support_yaw: Option<f64>,
    q_now: &'a Joints,
}

pub(super) fn no_path(blocked: &Blocked, what: &str) -> PlanFailure {
    PlanFailure {
        kind: FailureKind::NoPath,
        detail: format!("{what}: {blocked}"),
    }
}

pub(super) fn plan_error(e: PlanError, what: &str) -> PlanFailure {
    PlanFailure {
        kind: match e {
            // A line between reachable poses that leaves the workspace: the route, not a pose.
            PlanError::Unreachable { .. } => FailureKind::NoPath,
            _ => FailureKind::SingularPath,
        },
        detail: format!("{what}: {e}"),
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_through_a_singularity_is_a_singular_path_and_one_out_of_reach_a_route() {
        let singular = PlanError::Singular {
            at_fraction: 0.5,
            kind: control::SingularityKind::Shoulder,
        };
        let f = plan_error(singular, "the descent to the cube");
        assert_eq!(f.kind, FailureKind::SingularPath);
        assert!(
            f.detail.starts_with("the descent to the cube: "),
            "{}",
            f.detail
        );
        let out = PlanError::Unreachable {
            at_fraction: 0.5,
            reason: "out of reach".into(),
        };
        assert_eq!(plan_error(out, "the lift").kind, FailureKind::NoPath);
    }
}
