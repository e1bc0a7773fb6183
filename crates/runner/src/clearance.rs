//! Collision checks of planned paths: the robot's shapes (and the cube it holds) swept along
//! a joint-space path against the cell's tables, floor and cubes.
//!
//! A path is a polyline in joint space (a joint move's waypoints, a line's dense joint
//! samples). It is checked by conservative advancement: at a configuration the smallest
//! distance `d` between any checked pair is measured, and since a joint step `dq` moves no
//! point of the robot farther than `sum(rho[i] |dq[i]|)`
//! ([`geometry::RobotShapes::reach_bounds_m`]),
//! the path can advance by that much of `d - clearance` before it must be measured again.
//! Nothing between two measurements can come closer than the clearance, so the check is a
//! true sweep, not a sampling. Each pair's bound counts only the joints that move its two
//! parts relative to each other (against the world, the joints up to the part's frame; the
//! robot against itself, the joints between the two frames), and a pair is measured again
//! only when its bound could fall below its clearance within the next step: on the peers'
//! 50 queries this made planning 7x faster than one bound for everything, remeasured within
//! 0.1 m (task-mode median 41 -> 6 ms with the self-collision pairs). A pair's bound per
//! radian is also only that of the frame its mover rides on
//! ([`geometry::RobotShapes::reach_bounds_by_frame_m`]), not of the whole robot beyond the
//! joint: the forearm and the second wrist link, 12 mm apart in most of the peers' queries,
//! limited most steps by the hand's swing about the wrist (task-mode median 3.2 -> 1.5 ms).
//!
//! The robot is also checked against itself: every pair of links the allowed-collision matrix
//! ([`geometry::SelfCollision`], derived once per mission by [`self_collision`]) says is
//! `checked`, and the held cube against every link the matrix checks it with (not the fingers
//! holding it, not the gripper's body), keeping [`SELF_CLEARANCE_M`] (or the path's own
//! clearance if smaller). Both parts of such a pair move, but their gap closes only by the
//! joints between their frames.

use std::collections::{BTreeMap, BTreeSet};
use std::sync::Arc;

use control::{BodyRef, Joints, Plant};
use geometry::{
    HELD_CUBE, PairRule, PartKind, RobotPart, RobotShapes, SelfCollision, SelfCollisionInput,
    Shape, Solid,
};
use kinematics::UrModel;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use scene::Scene;

/// Farther than this, a pair's distance is not measured exactly (its bounding spheres do).
const FAR_M: f64 = 0.5;
/// Pair distances are exact below twice this (farther, a lower bound: their bounding
/// spheres'), m.
const REFRESH_M: f64 = 0.1;
/// A path is measured again at most this far along the displacement bound, m, however much
/// room there is (keeps the bound's slack from skipping a whole move).
const MAX_ADVANCE_M: f64 = 0.05;
/// Densification of joint paths: no interval's displacement bound exceeds this, m.
const KNOT_SPACING_M: f64 = 0.002;
/// A path this long (in displacement bound) is refused rather than checked, m.
const MAX_PATH_BOUND_M: f64 = 200.0;
/// The clearance the robot keeps from itself (the pairs of its links the matrix checks, the
/// held cube and the arm) when the path's own clearance is larger, m.
pub(crate) const SELF_CLEARANCE_M: f64 = geometry::SELF_CLEARANCE_M;

/// One thing in the cell a plan must keep clear of.
#[derive(Clone, Debug)]
pub(crate) struct Obstacle {
    pub body: BodyRef,
    pub world_from_obstacle: Isometry3<f64>,
    pub solid: Solid,
}

/// The cell as the planner sees it: tables, floor, and every cube where perception says it
/// is (grown by perception's uncertainty).
#[derive(Clone, Debug, Default)]
pub(crate) struct World {
    pub obstacles: Vec<Obstacle>,
}

impl World {
    /// Tables and floor of `scene`, and `cubes` (name, pose) grown by `uncertainty_m`.
    pub fn new(
        scene: &Scene,
        cubes: &std::collections::BTreeMap<String, Isometry3<f64>>,
        uncertainty_m: f64,
    ) -> World {
        let mut obstacles = vec![Obstacle {
            body: BodyRef::Floor,
            world_from_obstacle: Isometry3::translation(0.0, 0.0, -0.05),
            solid: Solid::new(&Shape::Cuboid {
                half_extents_m: [10.0, 10.0, 0.05],
            }),
        }];
        for (name, table) in &scene.tables {
            obstacles.push(Obstacle {
                body: BodyRef::Table(name.clone()),
                world_from_obstacle: Isometry3::translation(
                    table.center_m[0],
                    table.center_m[1],
                    table.top_z_m / 2.0,
                ),
                solid: Solid::new(&Shape::Cuboid {
                    half_extents_m: [
                        table.size_m[0] / 2.0,
                        table.size_m[1] / 2.0,
                        table.top_z_m / 2.0,
                    ],
                }),
            });
        }
        for (name, pose) in cubes {
            let Some(cube) = scene.cubes.get(name) else {
                continue;
            };
            obstacles.push(Obstacle {
                body: BodyRef::Cube(name.clone()),
                world_from_obstacle: *pose,
                solid: Solid::new(&cube_shape(cube.size_m).grown(uncertainty_m)),
            });
        }
        World { obstacles }
    }

    /// Cube `name` at its nominal size (not grown by perception's uncertainty): the cube a
    /// task grasps is where the plan aims, not an obstacle to keep clear of.
    pub fn nominal(&mut self, scene: &Scene, name: &str) {
        let body = BodyRef::Cube(name.to_string());
        if let (Some(o), Some(cube)) = (
            self.obstacles.iter_mut().find(|o| o.body == body),
            scene.cubes.get(name),
        ) {
            o.solid = Solid::new(&cube_shape(cube.size_m));
        }
    }

    /// Takes cube `name` out: the cube in the hand is carried, not an obstacle.
    pub fn remove_cube(&mut self, name: &str) {
        self.obstacles
            .retain(|o| o.body != BodyRef::Cube(name.to_string()));
    }

    /// Moves (or adds) cube `name` to `pose`.
    pub fn set_cube(&mut self, scene: &Scene, name: &str, pose: Isometry3<f64>) {
        let body = BodyRef::Cube(name.to_string());
        if let Some(o) = self.obstacles.iter_mut().find(|o| o.body == body) {
            o.world_from_obstacle = pose;
        } else if let Some(cube) = scene.cubes.get(name) {
            self.obstacles.push(Obstacle {
                body,
                world_from_obstacle: pose,
                solid: Solid::new(&cube_shape(cube.size_m)),
            });
        }
    }
}

/// A cube of edge `size_m` centred on its frame.
pub(crate) fn cube_shape(size_m: f64) -> Shape {
    Shape::Cuboid {
        half_extents_m: [size_m / 2.0; 3],
    }
}

/// The robot's shapes at one gripper width, and the pairs of its links that are checked
/// against each other (shared by every width of one mission).
#[derive(Clone, Debug)]
pub(crate) struct RobotGeometry {
    pub shapes: RobotShapes,
    pub self_collision: Arc<SelfCollision>,
}

/// The robot's shapes with the gripper open and at each cube's grasp width (by cube name),
/// sharing the allowed-collision matrix derived from them once for the mission; `None` and
/// nothing when the plant has no geometry.
pub(crate) fn robot_geometry<P: Plant>(
    plant: &P,
    scene: &Scene,
    model: &UrModel,
    q: &Joints,
) -> (Option<RobotGeometry>, BTreeMap<String, RobotGeometry>) {
    let Some(open) = plant.robot_shapes(model, scene.gripper.open_width_m) else {
        return (None, BTreeMap::new());
    };
    let closed: Vec<(String, RobotShapes)> = scene
        .cubes
        .iter()
        .filter_map(|(name, cube)| Some((name.clone(), plant.robot_shapes(model, cube.size_m)?)))
        .collect();
    let mut variants = vec![open.clone()];
    variants.extend(closed.iter().map(|(_, s)| s.clone()));
    let largest = scene.cubes.values().map(|c| c.size_m).fold(0.0, f64::max);
    let t0 = std::time::Instant::now();
    let acm = Arc::new(self_collision(model, &variants, largest, q));
    tracing::debug!(
        pairs = acm.pairs.len(),
        checked = acm.count(PairRule::Checked),
        ms = t0.elapsed().as_secs_f64() * 1e3,
        "allowed-collision matrix"
    );
    let geometry = |shapes| RobotGeometry {
        shapes,
        self_collision: Arc::clone(&acm),
    };
    let closed = closed
        .into_iter()
        .map(|(name, shapes)| (name, geometry(shapes)))
        .collect();
    (Some(geometry(open)), closed)
}

/// The allowed-collision matrix of the robot `variants` describe (its shapes at the open
/// width first, then at each grasp width), holding a cube of edge `cube_m` at the TCP, from
/// `start_q`: [`geometry::DEFAULT_SAMPLES`] configurations within `model`'s limits, a pair
/// `never` when it stays [`SELF_CLEARANCE_M`] apart.
pub(crate) fn self_collision(
    model: &UrModel,
    variants: &[RobotShapes],
    cube_m: f64,
    start_q: &Joints,
) -> SelfCollision {
    let input = SelfCollisionInput {
        variants,
        held: (cube_m > 0.0).then(|| (model.tool0_from_tcp, Solid::new(&cube_shape(cube_m)))),
        start_q: *start_q,
        lower_rad: model.limits.lower_rad,
        upper_rad: model.limits.upper_rad,
        samples: geometry::DEFAULT_SAMPLES,
        seed: geometry::DEFAULT_SEED,
        never_m: SELF_CLEARANCE_M,
    };
    SelfCollision::derive(&input, |q| model.base_from_dh_frames(q))
}

/// A cube carried in the hand, for the check.
#[derive(Clone, Debug)]
pub(crate) struct Carried {
    pub name: String,
    pub tcp_from_cube: Isometry3<f64>,
    pub solid: Solid,
}

/// Which contacts a path may make.
#[derive(Clone, Debug, Default)]
pub(crate) struct Allowed {
    /// Bodies the fingers may touch (the cube being grasped).
    pub fingers: BTreeSet<BodyRef>,
    /// Bodies the carried cube may touch (its support at the start of a lift, at the end of a
    /// place).
    pub carried: BTreeSet<BodyRef>,
    /// Bodies frame-1 parts (the shoulder, which only turns about the vertical) may touch:
    /// the table the robot stands on.
    pub shoulder: BTreeSet<BodyRef>,
}

/// Why a path is not clear: the first place where a pair comes closer than the clearance.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Blocked {
    /// The robot part (link name) or `cube NAME` for the carried cube.
    pub part: String,
    /// What it would hit.
    pub body: BodyRef,
    /// Their distance there, m (0: overlapping).
    pub distance_m: f64,
    /// Fraction of the path (0 start, 1 end) where it happens.
    pub at_fraction: f64,
    /// Fraction of the path from its start up to which every pair was verified to keep its
    /// clearance (0 when the start itself is blocked): the last checked knot before
    /// `at_fraction`. For a single straight segment it is also the fraction of the joint
    /// change, so the configuration there is clear, and so is the motion to it.
    pub clear_fraction: f64,
}

impl std::fmt::Display for Blocked {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.distance_m <= 0.0 {
            write!(
                f,
                "{} would hit {} at {:.0} % of the move",
                self.part,
                self.body,
                self.at_fraction * 100.0
            )
        } else {
            write!(
                f,
                "{} would pass {:.1} mm from {} at {:.0} % of the move",
                self.part,
                self.distance_m * 1e3,
                self.body,
                self.at_fraction * 100.0
            )
        }
    }
}

/// What a checked path came closest to.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Clear {
    /// The smallest distance measured, m.
    pub min_distance_m: f64,
    /// Between what (`part` and body).
    pub closest: String,
}

/// Checks clearances for one robot model in one world.
pub(crate) struct Checker<'a> {
    pub model: &'a UrModel,
    pub world_from_base: Isometry3<f64>,
    pub world: &'a World,
}

impl Checker<'_> {
    /// The displacement bounds per radian of each joint, for `robot` carrying `carried`.
    fn reach(&self, robot: &RobotGeometry, carried: Option<&Carried>, q: &Joints) -> Reach {
        let frames = self.model.base_from_dh_frames(q);
        let held = carried.map(|c| {
            let (center, radius) = c.solid.bounding_sphere();
            (self.model.tool0_from_tcp * c.tcp_from_cube * center, radius)
        });
        let extra = held.map_or(0.0, |(c, r)| c.coords.norm() + r);
        Reach {
            rho: robot.shapes.reach_bounds_m(&frames, extra),
            by_frame: robot.shapes.reach_bounds_by_frame_m(&frames, held),
        }
    }

    /// Every pair the check measures: a robot part (or the carried cube) and an obstacle,
    /// those `allowed` left out.
    fn pairs<'r>(
        &self,
        robot: &'r RobotGeometry,
        carried: Option<&'r Carried>,
        allowed: &Allowed,
    ) -> Vec<Pair<'r>> {
        let mut out = Vec::new();
        // The fixed base never moves: what it touches in the cell is its mount.
        for part in robot.shapes.parts.iter().filter(|p| p.frame > 0) {
            for (index, o) in self.world.obstacles.iter().enumerate() {
                if part.kind == PartKind::Finger && allowed.fingers.contains(&o.body) {
                    continue;
                }
                if part.frame == 1 && allowed.shoulder.contains(&o.body) {
                    continue;
                }
                if carried.is_some_and(|c| o.body == BodyRef::Cube(c.name.clone())) {
                    continue; // the carried cube is in the hand, not in the world
                }
                out.push(Pair {
                    mover: Mover::Part(part),
                    other: Other::Obstacle(index),
                    bound_m: 0.0,
                    floor_m: f64::INFINITY,
                    joints: (0, part.frame),
                });
            }
        }
        if let Some(c) = carried {
            for (index, o) in self.world.obstacles.iter().enumerate() {
                if o.body == BodyRef::Cube(c.name.clone()) || allowed.carried.contains(&o.body) {
                    continue;
                }
                out.push(Pair {
                    mover: Mover::Held(c),
                    other: Other::Obstacle(index),
                    bound_m: 0.0,
                    floor_m: f64::INFINITY,
                    joints: (0, 6),
                });
            }
        }
        out.extend(self_pairs(robot, carried));
        out
    }

    /// Refreshes the lower bound of every pair that could come within its clearance before
    /// the step's end (`closing_m`: how much its gap can close by then) at the frames
    /// `world_from_frames`, and scans them: the pair with the least room to advance before it
    /// could come within `clearance_m` ([`Pair::slack_m`]; a pair closer than the clearance
    /// has none, so it is the one returned when there is one), the pair with the least bound,
    /// and the least slack of the pairs each range of joints moves. `None` without pairs.
    fn scan(
        &self,
        pairs: &mut [Pair<'_>],
        world_from_frames: &[Isometry3<f64>; 7],
        clearance_m: f64,
        refresh: bool,
        closing_m: impl Fn(&Pair<'_>) -> f64,
    ) -> Option<Scan> {
        let mut scan = Scan {
            nearest: 0,
            least: 0,
            least_fresh: !refresh,
            slack: [[f64::INFINITY; 7]; 6],
        };
        let mut nearest_slack = f64::INFINITY;
        let mut least = f64::INFINITY;
        for (i, pair) in pairs.iter_mut().enumerate() {
            let measured =
                refresh && pair.bound_m - closing_m(pair) < pair.clearance_m(clearance_m);
            if measured {
                pair.bound_m = self.measure(pair, world_from_frames);
            }
            let slack = pair.slack_m(clearance_m);
            if slack < nearest_slack || i == 0 {
                nearest_slack = slack;
                scan.nearest = i;
            }
            if pair.bound_m < least || i == 0 {
                least = pair.bound_m;
                scan.least = i;
                scan.least_fresh = !refresh || measured;
            }
            let (lo, hi) = pair.joints;
            if lo < hi {
                let s = &mut scan.slack[lo][hi];
                *s = s.min(slack);
            }
        }
        (!pairs.is_empty()).then_some(scan)
    }

    /// The world poses of the DH frames at `q`.
    fn world_from_frames(&self, q: &Joints) -> [Isometry3<f64>; 7] {
        let frames = self.model.base_from_dh_frames(q);
        std::array::from_fn(|i| self.world_from_base * frames[i])
    }

    /// The pair's distance with the robot's frames at `world_from_frames`: exact below
    /// `2 REFRESH_M`, a lower bound of at least that beyond.
    fn measure(&self, pair: &Pair<'_>, world_from_frames: &[Isometry3<f64>; 7]) -> f64 {
        let (pose, solid) = match pair.mover {
            Mover::Part(part) => (
                world_from_frames[part.frame] * part.frame_from_part,
                &part.solid,
            ),
            Mover::Held(c) => (
                world_from_frames[6] * self.model.tool0_from_tcp * c.tcp_from_cube,
                &c.solid,
            ),
        };
        let (other_pose, other_solid) = match pair.other {
            Other::Obstacle(index) => {
                let o = &self.world.obstacles[index];
                (o.world_from_obstacle, &o.solid)
            }
            Other::Part(part) => (
                world_from_frames[part.frame] * part.frame_from_part,
                &part.solid,
            ),
        };
        geometry::distance_at_least(&pose, solid, &other_pose, other_solid, 2.0 * REFRESH_M)
    }

    fn describe(&self, pair: &Pair<'_>) -> (String, BodyRef) {
        let part = match pair.mover {
            Mover::Part(part) => part.link.clone(),
            Mover::Held(c) => format!("the held cube {}", c.name),
        };
        let body = match pair.other {
            Other::Obstacle(index) => self.world.obstacles[index].body.clone(),
            Other::Part(part) => BodyRef::Link {
                link: part.link.clone(),
                finger: part.kind == PartKind::Finger,
            },
        };
        (part, body)
    }

    /// Checks the joint-space polyline `path` (at least one configuration) for `robot`
    /// carrying `carried`, keeping every pair not in `allowed` at least `clearance_m` apart.
    pub fn check(
        &self,
        path: &[Joints],
        robot: &RobotGeometry,
        carried: Option<&Carried>,
        allowed: &Allowed,
        clearance_m: f64,
    ) -> Result<Clear, Blocked> {
        let mut pairs = self.pairs(robot, carried, allowed);
        self.sweep(path, robot, carried, &mut pairs, clearance_m, None)
    }

    /// [`Self::check`] with the pairs (their bounds unset) given, and, with `starts`, what
    /// earlier checks found at their first configuration: a path from one of those starts
    /// takes that knot's frames and measurements from there (the same numbers), and a path
    /// from another start leaves its own.
    fn sweep(
        &self,
        path: &[Joints],
        robot: &RobotGeometry,
        carried: Option<&Carried>,
        pairs: &mut [Pair<'_>],
        clearance_m: f64,
        starts: Option<&mut Starts>,
    ) -> Result<Clear, Blocked> {
        let Some(first) = path.first() else {
            return Ok(Clear {
                min_distance_m: FAR_M,
                closest: String::new(),
            });
        };
        // Every pair is measured at the first knot when there is a clearance to keep (its
        // bound is 0 there): only then is the first knot's scan a function of the start.
        let mut starts = starts.filter(|_| clearance_m > 0.0);
        for pair in pairs.iter_mut() {
            pair.floor_m = f64::INFINITY;
        }
        let known = starts.as_ref().and_then(|s| s.get(first)).cloned();
        let reach = known
            .as_ref()
            .map_or_else(|| self.reach(robot, carried, first), |f| f.reach);
        let Knots {
            q: knots,
            along,
            travel,
        } = Knots::along(path, &reach.rho)?;
        let total = along.last().copied().unwrap_or(0.0).max(f64::MIN_POSITIVE);
        let mut best = Clear {
            min_distance_m: FAR_M,
            closest: String::new(),
        };
        // Each pair's lower bound is carried along the path: a step lowers it by at most the
        // displacement its own joints can cause (`Closing`), so only the pairs that may have
        // come within `REFRESH_M` are measured again.
        let mut k = 0;
        // The last knot every pair was verified clear at (none yet).
        let mut clear_along = None;
        loop {
            // The farthest the step may go: MAX_ADVANCE_M of bound (at least the next knot).
            let limit = (along[k + 1..].partition_point(|&a| a - along[k] <= MAX_ADVANCE_M) + k)
                .max(k + 1)
                .min(knots.len() - 1);
            let to_limit = Closing::between(&reach, &travel[k], &travel[limit]);
            let (world_from_frames, refresh) = match (&known, k) {
                (Some(start), 0) => {
                    for (pair, bound) in pairs.iter_mut().zip(&start.bounds) {
                        pair.bound_m = *bound;
                    }
                    (start.world_from_frames, false)
                }
                _ => (self.world_from_frames(&knots[k]), true),
            };
            let Some(Scan {
                nearest,
                least,
                least_fresh,
                slack,
            }) = self.scan_knot(
                pairs,
                &world_from_frames,
                clearance_m,
                refresh,
                k == 0,
                |p| to_limit.of(p),
            )
            else {
                return Ok(best);
            };
            if k == 0 && known.is_none() {
                if let Some(s) = starts.as_deref_mut() {
                    s.insert(first, reach, world_from_frames, pairs);
                }
            }
            let d = pairs[nearest].bound_m;
            // The least distance met so far, exact (a pair's lower bound measured when it is
            // the least, unless it was just measured; then it is the least exactly or another
            // pair is, below its bound).
            if pairs[least].bound_m < best.min_distance_m {
                let exact = if least_fresh {
                    pairs[least].bound_m
                } else {
                    self.measure(&pairs[least], &world_from_frames)
                };
                pairs[least].bound_m = exact;
                if exact < best.min_distance_m {
                    let (part, body) = self.describe(&pairs[least]);
                    best = Clear {
                        min_distance_m: exact,
                        closest: format!("{part} and {body}"),
                    };
                }
            }
            if d < pairs[nearest].clearance_m(clearance_m) {
                let (part, body) = self.describe(&pairs[nearest]);
                return Err(Blocked {
                    part,
                    body,
                    distance_m: d,
                    at_fraction: along[k] / total,
                    clear_fraction: clear_along.map_or(0.0, |a| a / total),
                });
            }
            clear_along = Some(along[k]);
            if k + 1 == knots.len() {
                return Ok(best);
            }
            let next = farthest_fit(&reach, &travel, k, limit, &slack);
            let step = Closing::between(&reach, &travel[k], &travel[next]);
            for pair in pairs.iter_mut() {
                pair.bound_m -= step.of(pair);
            }
            k = next;
        }
    }
}

/// A path cut into dense knots, at most [`KNOT_SPACING_M`] of displacement bound apart.
struct Knots {
    /// The configurations, the path's first to its last.
    q: Vec<Joints>,
    /// The cumulative displacement bound at each knot, m.
    along: Vec<f64>,
    /// Each joint's cumulative travel (|dq| summed) at each knot, rad.
    travel: Vec<[f64; 6]>,
}

impl Knots {
    /// The knots of the polyline `path` (not empty) with the displacement bounds per radian
    /// `rho`; a path whose bound is not finite or over [`MAX_PATH_BOUND_M`] is refused.
    fn along(path: &[Joints], rho: &[f64; 6]) -> Result<Knots, Blocked> {
        let bound =
            |a: &Joints, b: &Joints| -> f64 { (0..6).map(|i| rho[i] * (b[i] - a[i]).abs()).sum() };
        let mut knots: Vec<Joints> = vec![path[0]];
        let mut along: Vec<f64> = vec![0.0];
        let mut travel: Vec<[f64; 6]> = vec![[0.0; 6]];
        for pair in path.windows(2) {
            let b = bound(&pair[0], &pair[1]);
            if !(b.is_finite() && along.last().copied().unwrap_or(0.0) + b <= MAX_PATH_BOUND_M) {
                return Err(Blocked {
                    part: "the path".into(),
                    body: BodyRef::Floor,
                    distance_m: 0.0,
                    at_fraction: 0.0,
                    clear_fraction: 0.0,
                });
            }
            let pieces = (b / KNOT_SPACING_M).ceil().max(1.0) as usize;
            let last_travel = travel.last().copied().unwrap_or([0.0; 6]);
            for k in 1..=pieces {
                let s = k as f64 / pieces as f64;
                knots.push(std::array::from_fn(|i| {
                    pair[0][i] + (pair[1][i] - pair[0][i]) * s
                }));
                along.push(along.last().copied().unwrap_or(0.0) + b / pieces as f64);
                travel.push(std::array::from_fn(|i| {
                    last_travel[i] + (pair[1][i] - pair[0][i]).abs() * s
                }));
            }
        }
        Ok(Knots {
            q: knots,
            along,
            travel,
        })
    }
}

/// One scan of the pairs at a knot ([`Checker::scan`]).
struct Scan {
    /// The pair with the least slack.
    nearest: usize,
    /// The pair with the least bound.
    least: usize,
    /// Whether that pair's bound was measured at this knot (is its exact distance, or a
    /// bound of at least `2 REFRESH_M`, as [`Checker::measure`] would say again).
    least_fresh: bool,
    /// `slack[lo][hi]`: the least slack of the pairs whose joints are `lo..hi`.
    slack: [[f64; 7]; 6],
}

/// What moves in a checked pair: a robot part, or the cube the robot carries.
#[derive(Clone, Copy)]
enum Mover<'r> {
    Part(&'r geometry::RobotPart),
    Held(&'r Carried),
}

/// What a mover is checked against: an obstacle of the world (by index), or another part of
/// the robot.
#[derive(Clone, Copy)]
enum Other<'r> {
    Obstacle(usize),
    Part(&'r RobotPart),
}

/// A pair a path check measures, with a lower bound of its distance at the current knot.
#[derive(Clone, Copy)]
struct Pair<'r> {
    mover: Mover<'r>,
    other: Other<'r>,
    bound_m: f64,
    /// A clearance below the path's, for a pair that starts within it ([`leave_start`]).
    floor_m: f64,
    /// The joints (0-based, `lo..hi`) whose motion moves the pair's two parts relative to
    /// each other: those between their frames (joint `j` turns frame `j + 1`), all of them up
    /// to the mover's frame against the world. The others move both rigidly together, or
    /// neither.
    joints: (usize, usize),
}

impl Pair<'_> {
    /// The clearance the pair keeps on a path checked with `clearance_m`: that, or
    /// [`SELF_CLEARANCE_M`] if smaller for the robot against itself.
    fn clearance_m(&self, clearance_m: f64) -> f64 {
        let rule = match self.other {
            Other::Obstacle(_) => clearance_m,
            Other::Part(_) => clearance_m.min(SELF_CLEARANCE_M),
        };
        rule.min(self.floor_m)
    }

    /// How far the pair's gap may close before it comes within its clearance, m (negative
    /// when it already is).
    fn slack_m(&self, clearance_m: f64) -> f64 {
        self.bound_m - self.clearance_m(clearance_m)
    }
}

/// The robot's pairs with itself: every two parts of links the matrix checks, and the held
/// cube with every part of a link the matrix checks it with.
fn self_pairs<'r>(robot: &'r RobotGeometry, carried: Option<&'r Carried>) -> Vec<Pair<'r>> {
    let acm = &robot.self_collision;
    let parts = &robot.shapes.parts;
    let mut out = Vec::new();
    for (i, a) in parts.iter().enumerate() {
        for b in &parts[i + 1..] {
            if a.link != b.link && acm.checks(&a.link, &b.link) {
                out.push(Pair {
                    mover: Mover::Part(a),
                    other: Other::Part(b),
                    bound_m: 0.0,
                    floor_m: f64::INFINITY,
                    joints: (a.frame.min(b.frame), a.frame.max(b.frame)),
                });
            }
        }
    }
    if let Some(c) = carried {
        for p in parts {
            if acm.rule(HELD_CUBE, &p.link) == Some(PairRule::Checked) {
                out.push(Pair {
                    mover: Mover::Held(c),
                    other: Other::Part(p),
                    bound_m: 0.0,
                    floor_m: f64::INFINITY,
                    joints: (p.frame, 6),
                });
            }
        }
    }
    out
}

/// A TCP pointing straight down (z = -world z) with its x axis at `yaw_rad` about world z,
/// at `position`.
pub(crate) fn tcp_down(position: Vector3<f64>, yaw_rad: f64) -> Isometry3<f64> {
    let down = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
    Isometry3::from_parts(
        Translation3::from(position),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw_rad) * down,
    )
}

/// [`tcp_down`] turned by `tilt_rad` about the TCP's own y, the axis the fingers close
/// along: the pads stay on the same two vertical faces, parallel to them, and the hand leans
/// in the plane of those faces. 0 is [`tcp_down`] exactly.
pub(crate) fn tcp_tilted(position: Vector3<f64>, yaw_rad: f64, tilt_rad: f64) -> Isometry3<f64> {
    let mut pose = tcp_down(position, yaw_rad);
    if tilt_rad != 0.0 {
        pose.rotation *= UnitQuaternion::from_axis_angle(&Vector3::y_axis(), tilt_rad);
    }
    pose
}

/// A cube's rotation in a hand tilted by `tilt_rad` ([`tcp_tilted`]) as it would be in the
/// same hand untilted: `tcp_from_cube` turned back about the TCP's y. A level cube then
/// turns about the TCP's z only, so its yaw in the hand is read as for a hand pointing down.
pub(crate) fn untilted_in_hand(
    tcp_from_cube: &UnitQuaternion<f64>,
    tilt_rad: f64,
) -> UnitQuaternion<f64> {
    if tilt_rad == 0.0 {
        *tcp_from_cube
    } else {
        UnitQuaternion::from_axis_angle(&Vector3::y_axis(), tilt_rad) * tcp_from_cube
    }
}

#[path = "clearance_edges.rs"]
mod edges;
#[path = "clearance_step.rs"]
mod step;
use edges::Starts;
use step::{Closing, Reach, farthest_fit};

#[cfg(test)]
#[path = "clearance_tests.rs"]
mod tests;
