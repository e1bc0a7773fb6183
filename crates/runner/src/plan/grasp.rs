//! The pick half of a task: the grasp yaw among the cube's four face pairs, the IK solution
//! above the cube, and the approach, descent and lift checked for collisions.

use std::f64::consts::FRAC_PI_2;

use control::{BodyRef, Joints};
use geometry::{PartKind, Solid};
use nalgebra::Isometry3;

use super::candidates::Candidate;
use super::route::MoveSpec;
use super::{Phase, PickPlan, PlanFailure, Planner, no_path, plan_error};
use crate::clearance::{Carried, World, cube_shape, tcp_down, tcp_tilted};
use crate::failure::FailureKind;
use crate::support::yaw_of;

/// How many pick candidates are checked before a task is refused.
const MAX_PICK_CANDIDATES: usize = 12;
/// The room every part of the gripper but its pads keeps from the cube it grips, m.
pub(crate) const GRASP_ROOM_M: f64 = 0.002;
/// The grasp depth is searched in steps of this, m.
const GRASP_DEPTH_STEP_M: f64 = 0.001;
/// The cube's centre may sit at most this fraction of its edge beyond the TCP (the pads then
/// still hold its upper part: with the TCP at the pads' centre, a pad shorter than the cube
/// keeps its whole face on the cube).
const MAX_GRASP_DEPTH_FRACTION: f64 = 0.3;

/// A grasp to try: the IK solution above the cube, the grasp yaw and tilt, the grasp pose and
/// the pose above it.
type PickCandidate = (Candidate, [f64; 2], Isometry3<f64>, Isometry3<f64>);

impl Planner<'_> {
    /// Plans the pick half of a task: the cube `cube` at `world_from_cube` (perceived) resting
    /// on `support`, from the arm at `q_now`; `carry_z` is the TCP height above the cube;
    /// `tilts` the hand's tilts to try about the axis its fingers close along
    /// ([`tcp_tilted`]; `[0.0]`: straight down).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn plan_pick(
        &self,
        world: &World,
        cube: &str,
        world_from_cube: &Isometry3<f64>,
        support: &BodyRef,
        q_now: &Joints,
        carry_z: f64,
        tilts: &[f64],
    ) -> Result<PickPlan, PlanFailure> {
        let size = self.scene.cubes.get(cube).map_or(0.05, |c| c.size_m);
        let depths: Vec<f64> = tilts
            .iter()
            .map(|&tilt| self.grasp_depth_m(cube, size, tilt))
            .collect();
        let (candidates, mut last_error) =
            self.pick_candidates(world_from_cube, q_now, carry_z, &depths, tilts);
        let carried = Carried {
            name: cube.to_string(),
            tcp_from_cube: Isometry3::identity(),
            solid: Solid::new(&cube_shape(size)),
        };
        let pick = PickTry {
            world,
            cube,
            world_from_cube,
            support,
            q_now,
            carry_z,
            carried: &carried,
        };
        for candidate in candidates.into_iter().take(MAX_PICK_CANDIDATES) {
            match self.try_pick(&pick, candidate) {
                Ok(plan) => return Ok(plan),
                Err(e) => {
                    last_error.get_or_insert(e);
                }
            }
        }
        Err(last_error.unwrap_or(PlanFailure {
            kind: FailureKind::IkUnreachable,
            detail: "no grasp pose has an IK solution within the joint limits".into(),
        }))
    }

    /// How far beyond the TCP (along the tool's z, out of the flange) the cube's centre is
    /// gripped, m: 0 (the TCP at the cube's centre) unless a part of the closed gripper that
    /// is not a pad (a knuckle of a four-bar finger, the gripper's body) would come within
    /// [`GRASP_ROOM_M`] of the cube there; then the least depth, in steps of
    /// [`GRASP_DEPTH_STEP_M`], that keeps them that far apart, at most
    /// [`MAX_GRASP_DEPTH_FRACTION`] of the edge (past that, the depth with the most room).
    /// The gripper's own geometry, at the grip's width, decides: only the pads meet the cube.
    /// With the hand tilted by `tilt_rad` ([`tcp_tilted`]) the level cube is turned the other
    /// way in the hand, and its corners come nearer the knuckles: the room is measured so.
    pub(crate) fn grasp_depth_m(&self, cube: &str, size_m: f64, tilt_rad: f64) -> f64 {
        let Some(closed) = self.closed.get(cube) else {
            return 0.0;
        };
        let solid = Solid::new(&cube_shape(size_m));
        let tool0_from_tcp = self.model.tool0_from_tcp;
        let in_hand =
            nalgebra::UnitQuaternion::from_axis_angle(&nalgebra::Vector3::y_axis(), -tilt_rad);
        let room = |depth: f64| {
            let mut tool0_from_cube = tool0_from_tcp * Isometry3::translation(0.0, 0.0, depth);
            if tilt_rad != 0.0 {
                tool0_from_cube.rotation *= in_hand;
            }
            closed
                .shapes
                .parts
                .iter()
                .filter(|p| p.frame == 6 && p.kind == PartKind::Link)
                .map(|p| {
                    geometry::distance_at_least(
                        &p.frame_from_part,
                        &p.solid,
                        &tool0_from_cube,
                        &solid,
                        GRASP_ROOM_M,
                    )
                })
                .fold(f64::INFINITY, f64::min)
        };
        let steps = (MAX_GRASP_DEPTH_FRACTION * size_m / GRASP_DEPTH_STEP_M).floor() as usize;
        let mut best = (0.0, f64::NEG_INFINITY);
        for k in 0..=steps {
            let depth = k as f64 * GRASP_DEPTH_STEP_M;
            let r = room(depth);
            if r >= GRASP_ROOM_M {
                return depth;
            }
            if r > best.1 {
                best = (depth, r);
            }
        }
        best.0
    }

    /// Every grasp to try, cheapest first, and the first pose above the cube that had no IK
    /// solution. At each of `tilts` the TCP grips the cube's centre that tilt's `depths_m`
    /// beyond it along the tool's axis ([`Self::grasp_depth_m`]).
    fn pick_candidates(
        &self,
        world_from_cube: &Isometry3<f64>,
        q_now: &Joints,
        carry_z: f64,
        depths_m: &[f64],
        tilts: &[f64],
    ) -> (Vec<PickCandidate>, Option<PlanFailure>) {
        let branch_now = self.branch_of(q_now);
        let cube_yaw = yaw_of(&world_from_cube.rotation);
        let mut candidates = Vec::new();
        let mut last_error: Option<PlanFailure> = None;
        for k in 0..4 {
            let yaw = cube_yaw + f64::from(k) * FRAC_PI_2;
            for (&tilt, &depth_m) in tilts.iter().zip(depths_m) {
                let centre = world_from_cube.translation.vector;
                let grasp = if tilt == 0.0 {
                    tcp_down(centre + nalgebra::Vector3::z() * depth_m, yaw)
                } else {
                    // The cube's centre `depth_m` beyond the TCP along the tool's z.
                    let mut pose = tcp_tilted(centre, yaw, tilt);
                    pose.translation.vector -= pose.rotation * nalgebra::Vector3::z() * depth_m;
                    pose
                };
                let mut above = grasp;
                above.translation.vector.z = carry_z;
                let found = self.candidates(&above, q_now, branch_now);
                if found.is_empty() {
                    last_error.get_or_insert(self.unreachable_above(&above, q_now, "the cube"));
                }
                for c in found {
                    candidates.push((c, [yaw, tilt], grasp, above));
                }
            }
        }
        candidates.sort_by(|a, b| a.0.cost.total_cmp(&b.0.cost));
        (candidates, last_error)
    }

    /// One grasp checked: the descent, the lift and the approach, or the first that fails.
    fn try_pick(
        &self,
        pick: &PickTry<'_>,
        candidate: PickCandidate,
    ) -> Result<PickPlan, PlanFailure> {
        let (candidate, [yaw, tilt], grasp, above) = candidate;
        let PickTry {
            world,
            cube,
            world_from_cube,
            support,
            q_now,
            carry_z,
            carried,
        } = *pick;
        let open = self.open.as_ref();
        let closed = self.closed.get(cube).or(open);
        let descend = self
            .line(candidate.q, &grasp)
            .map_err(|e| plan_error(e, "the descent to the cube"))?;
        let lift = self
            .line(descend.q_goal(), &above)
            .map_err(|e| plan_error(e, "the lift"))?;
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
        let descend_clear = self
            .check(
                world,
                descend.samples_q(),
                open,
                None,
                &descend_allowed,
                near,
            )
            .map_err(|b| no_path(&b, "the descent to the cube"))?;
        let mut lift_allowed = self.allowed_shoulder();
        lift_allowed.carried.insert(support.clone());
        let lift_clear = self
            .check(
                world,
                lift.samples_q(),
                closed,
                Some(&carried),
                &lift_allowed,
                near,
            )
            .map_err(|b| no_path(&b, "the lift"))?;
        let spec = MoveSpec {
            world,
            robot: open,
            carried: None,
            phase: Phase::Approach,
            what: "the approach",
            cube,
        };
        let approach = self.route(&spec, q_now, &candidate.q)?;
        Ok(PickPlan {
            approach: approach.path,
            approach_clear: approach.clear,
            approach_query: approach.query,
            descend,
            descend_clear,
            lift,
            lift_clear,
            grasp_yaw_rad: yaw,
            grasp_tilt_rad: tilt,
            branch: candidate.branch,
            carry_z_m: carry_z,
            tcp_from_cube,
        })
    }
}

/// What every grasp of one pick is checked against.
#[derive(Clone, Copy)]
struct PickTry<'a> {
    world: &'a World,
    cube: &'a str,
    world_from_cube: &'a Isometry3<f64>,
    support: &'a BodyRef,
    q_now: &'a Joints,
    carry_z: f64,
    carried: &'a Carried,
}
