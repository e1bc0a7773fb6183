//! The place half of a task: the place yaw (aligned with the cube beneath on a stack, turned
//! with the arm's swing on a table), the IK solution above the target, and the carry, place
//! descent and retreat checked for collisions.

use std::f64::consts::{FRAC_PI_2, PI};

use control::{BodyRef, Joints};
use geometry::Solid;
use kinematics::Branch;
use nalgebra::{Isometry3, Vector3};

use super::candidates::Candidate;
use super::route::MoveSpec;
use super::{
    PLACE_GAP_M, Phase, PickPlan, PlacePlan, PlanFailure, Planner, no_path, plan_error, wrap,
};
use crate::clearance::{Carried, World, cube_shape, tcp_tilted, untilted_in_hand};
use crate::failure::FailureKind;
use crate::support::yaw_of;

/// How many place candidates are checked before a task is refused.
const MAX_PLACE_CANDIDATES: usize = 16;

/// A place to try: the IK solution above the target, the place yaw and the release pose.
type PlaceCandidate = (Candidate, f64, Isometry3<f64>);

/// What every candidate of one place is checked against.
struct PlaceTry<'a> {
    world: &'a World,
    cube: &'a str,
    tcp_from_cube: &'a Isometry3<f64>,
    q_lift_end: &'a Joints,
    target: Vector3<f64>,
    support: &'a BodyRef,
    carry_z: f64,
    carried: Carried,
}

impl Planner<'_> {
    /// Plans the place half: the cube held at `tcp_from_cube` from the arm at `q_lift_end`
    /// to `target` on `support`, trying the TCP yaws `yaws` with the hand tilted as it
    /// gripped (`tilt_rad`, [`tcp_tilted`]: the cube level), releasing `release_height_m`
    /// above the rest pose, carrying at `carry_z`. `prefer` puts a yaw and branch first (a
    /// re-plan keeps to the plan).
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
        tilt_rad: f64,
        release_height_m: f64,
        carry_z: f64,
        prefer: Option<(f64, Option<Branch>)>,
    ) -> Result<PlacePlan, PlanFailure> {
        let size = self.scene.cubes.get(cube).map_or(0.05, |c| c.size_m);
        let carried = Carried {
            name: cube.to_string(),
            tcp_from_cube: *tcp_from_cube,
            solid: Solid::new(&cube_shape(size)),
        };
        let release = target + Vector3::new(0.0, 0.0, PLACE_GAP_M + release_height_m);
        let (candidates, mut last_error) = self.place_candidates(
            tcp_from_cube,
            q_lift_end,
            release,
            (yaws, tilt_rad),
            carry_z,
            prefer,
        );
        let place = PlaceTry {
            world,
            cube,
            tcp_from_cube,
            q_lift_end,
            target,
            support,
            carry_z,
            carried,
        };
        for candidate in candidates.into_iter().take(MAX_PLACE_CANDIDATES) {
            match self.try_place(&place, candidate) {
                Ok(plan) => return Ok(plan),
                Err(e) => {
                    last_error.get_or_insert(e);
                }
            }
        }
        Err(last_error.unwrap_or(PlanFailure {
            kind: FailureKind::IkUnreachable,
            detail: "no place pose has an IK solution within the joint limits".into(),
        }))
    }

    /// Every place to try, cheapest first (`prefer`'s yaw and branch before all), and the
    /// first pose above the target that had no IK solution.
    fn place_candidates(
        &self,
        tcp_from_cube: &Isometry3<f64>,
        q_lift_end: &Joints,
        release: Vector3<f64>,
        (yaws, tilt_rad): (&[f64], f64),
        carry_z: f64,
        prefer: Option<(f64, Option<Branch>)>,
    ) -> (Vec<PlaceCandidate>, Option<PlanFailure>) {
        let branch_now = self.branch_of(q_lift_end);
        let mut candidates = Vec::new();
        let mut last_error: Option<PlanFailure> = None;
        for &yaw in yaws {
            // The TCP pose that puts the cube's centre at `release`, TCP down at `yaw` (and
            // tilted as it gripped).
            let rotation = tcp_tilted(Vector3::zeros(), yaw, tilt_rad).rotation;
            let position = release - rotation * tcp_from_cube.translation.vector;
            let place = Isometry3::from_parts(position.into(), rotation);
            let mut above = place;
            above.translation.vector.z = carry_z.max(place.translation.z);
            let found = self.candidates(&above, q_lift_end, branch_now);
            if found.is_empty() {
                last_error.get_or_insert(self.unreachable_above(&above, q_lift_end, "the target"));
            }
            for mut c in found {
                if let Some((p_yaw, p_branch)) = prefer
                    && wrap(p_yaw - yaw).abs() < 1e-6
                    && p_branch == c.branch
                {
                    c.cost -= 100.0;
                }
                candidates.push((c, yaw, place));
            }
        }
        candidates.sort_by(|a, b| a.0.cost.total_cmp(&b.0.cost));
        (candidates, last_error)
    }

    /// One place checked: the descent, the release and retreat, and the carry, or the first
    /// that fails.
    fn try_place(
        &self,
        ctx: &PlaceTry<'_>,
        (candidate, yaw, place_pose): PlaceCandidate,
    ) -> Result<PlacePlan, PlanFailure> {
        let (world, cube, near) = (ctx.world, ctx.cube, self.scene.motion.approach_clearance_m);
        let open = self.open.as_ref();
        let closed = self.closed.get(cube).or(open);
        let place = self
            .line(candidate.q, &place_pose)
            .map_err(|e| plan_error(e, "the place descent"))?;
        let mut retreat_goal = place_pose;
        retreat_goal.translation.vector.z = ctx
            .carry_z
            .max(place_pose.translation.z + self.scene.motion.approach_height_m);
        let retreat = self
            .line(place.q_goal(), &retreat_goal)
            .map_err(|e| plan_error(e, "the retreat"))?;
        let mut place_allowed = self.allowed_shoulder();
        place_allowed.carried.insert(ctx.support.clone());
        let place_clear = self
            .check(
                world,
                place.samples_q(),
                closed,
                Some(&ctx.carried),
                &place_allowed,
                near,
            )
            .map_err(|b| no_path(&b, "the place descent"))?;
        // After the release the cube stands at the target: the fingers open around it and
        // withdraw.
        let mut after = world.clone();
        let world_from_cube = self.world_from_tcp(&place.q_goal()) * ctx.tcp_from_cube;
        let mut rest = world_from_cube;
        rest.translation.vector.z = ctx.target.z;
        after.set_cube(self.scene, cube, rest);
        let mut retreat_allowed = self.allowed_shoulder();
        retreat_allowed
            .fingers
            .insert(BodyRef::Cube(cube.to_string()));
        let retreat_clear = self
            .check(
                &after,
                retreat.samples_q(),
                open,
                None,
                &retreat_allowed,
                near,
            )
            .map_err(|b| no_path(&b, "the release and retreat"))?;
        let spec = MoveSpec {
            world,
            robot: closed,
            carried: Some(&ctx.carried),
            phase: Phase::Carry,
            what: "the carry",
            cube,
        };
        let carry = self.route(&spec, ctx.q_lift_end, &candidate.q)?;
        Ok(PlacePlan {
            carry: carry.path,
            carry_clear: carry.clear,
            carry_query: carry.query,
            place,
            place_clear,
            retreat,
            retreat_clear,
            place_yaw_rad: yaw,
            branch: candidate.branch,
            target: ctx.target,
        })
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
        let in_hand = yaw_of(&untilted_in_hand(
            &pick.tcp_from_cube.rotation,
            pick.grasp_tilt_rad,
        ));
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
