//! Random but feasible scenes in a given cell: the project's main workload.
//!
//! [`generate`] takes a base scene for the cell, a [`RandomSpec`] and a seed, and returns a
//! validated scene ([`ValidScene`]): the base's physics, robot, gripper, motion, limits, verdict,
//! perception, perturb and tables, with new cubes (`c1`, `c2`, ...) and one mission,
//! `random`. It also sets `gripper.force_n` (see below) and `limits.mission_timeout_s`:
//! `60 s + verdict.settle_s + tasks x limits.task_timeout_s`, so that the mission budget never
//! ends a run that every task's own budget allows (capped at [`MAX_TIMEOUT_S`], which
//! [`MAX_TASKS`] tasks of the default 60 s stay under). The
//! scene's `source` is `<random seed N in BASE>` (BASE the base scene's source): what its
//! report header and any error then name.
//!
//! The same (base, spec, seed) gives the same scene on every machine and every build: the
//! stream is a hand-written SplitMix64, and every number is made from integer and IEEE-754
//! `+ - * / sqrt` arithmetic only (the sines and logarithms too, computed here rather than
//! by the platform's maths library, whose last bits vary).
//!
//! ```
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! use scene::random::{RandomSpec, generate};
//! let cell = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/default.toml");
//! let base = scene::Scene::load(&cell, &[])?;
//! let spec = RandomSpec::from_toml_str("cubes = [2, 4]\nstack_probability = 0.5")?;
//! let scene = generate(&base, &spec, 17)?;
//! assert!((2..=4).contains(&scene.cubes.len()));
//! assert_eq!(scene.missions.len(), 1);
//! assert_eq!(scene, generate(&base, &spec, 17)?);
//! # Ok(())
//! # }
//! ```
//!
//! # Presets
//!
//! [`RandomSpec::preset`] picks the defaults that the other keys override. `seed_cell`
//! ([`RandomSpec::default`]) is the distribution below in the base scene's own tables,
//! exactly as before presets existed: its stream is pinned (`tests/random/pinned.rs`).
//! `wide` ([`RandomSpec::wide`]) builds the cell first, from the same stream, at each
//! whole-scene draw:
//!
//! - **Work tables** (`work1`, ...): `work_tables` of them (default 3 to 5), each side
//!   uniform in `table_size_m` (0.30 to 0.60 m), top in `table_top_m` (0.60 to 0.80 m),
//!   centre at a uniform bearing and a distance uniform in `table_distance_m` (0.40 to
//!   0.65 m) from the base axis, [`TABLE_GAP_M`] from the robot's table and from each other
//!   (re-drawn up to [`MAX_SPOT_TRIES`] times). The robot's table stays; the base's other
//!   tables go (`tables` is for `seed_cell` only).
//! - **Pillars** (`pillar1`, ...): `pillars` (0 to 2), square of side `pillar_size_m` (0.08 to
//!   0.14 m), top `pillar_top_m` (0.90 to 1.20 m), centred at a uniform bearing within
//!   [`PILLAR_DISTANCE_M`] of the base axis: among and beside the work tables.
//! - **Low walls** (`wall1`, ...): `walls` (0 to 2), along a side of a work table drawn
//!   uniformly, 0.035 m to [`WALL_GAP_MAX_M`] beyond its edge, `wall_thickness_m` (0.04 to
//!   0.08 m) by `wall_length_m` (0.20 to 0.50 m), top `wall_rise_m` (0.03 to 0.15 m) above
//!   that table's: a fence the fingers and the carried cube must clear.
//! - Obstacles are tables (boxes from the floor), [`OBSTACLE_GAP_M`] from every table and
//!   each other, so they overlap nothing, and they are never work tables: no cube starts or
//!   is placed on one.
//!
//! Then the cubes and tasks as below, with these defaults: 2 to 8 cubes and 2 to 8 tasks;
//! masses up to 2 kg (the RG2's force-fit payload; 12.9 N of Coulomb grip at the default pad
//! friction); `force_margin` 1.1 (a grip that falls below it is raised to exactly 1.1 times
//! the bound: about a quarter of the scenes whose heaviest moved cube is 2 kg); spots within
//! 0.30 to 0.70 m of the base axis and `spacing_m` 0.09 m (a 6 cm cube's diagonal and 5 mm),
//! with the finger rule (`fingers.rs`): a pile's fingers must fit on at least one face pair
//! (a start cube: one of its own two; a placed cube, whose yaw the grasp decides: at every
//! yaw one of two perpendicular pairs), the fingers (`finger_m`, the RG2 model's 16 mm by
//! 20 mm, at `gripper.open_width_m`, grown by [`FINGER_GAP_M`]) clear of every other pile's
//! circumscribed circle and of every other table, pillar and wall. A spot is accepted only if
//! every pile keeps that rule with it. `reorder_probability` 0.3: after each task, with that
//! chance, the next task depends on it and the two are given swapped, so that the given order
//! fails and doing them in the drawn order works:
//! - if the task took its cube off another, the next moves that one (given first, its cube
//!   still carries the other);
//! - if it took its cube off a table spot, the next puts another clear cube exactly there
//!   (given first, the spot still holds the first cube).
//!
//! Measured over seeds 0..2000 (`cargo run --release -p scene --example random_distribution
//! 2000 scenes/default.toml wide`): a pillar in 66 % of the scenes, a wall in 66 %, a task
//! given too early in 65 % (18 % of the tasks), 3/4/5 work tables in 39/36/26 %; about
//! 0.16 ms per scene.
//!
//! # The distribution
//!
//! Broad on purpose: these scenes are run against the project by people who did not write
//! them, so a default that avoided hard cases would hide exactly the failures the workload is
//! for. Every default below leans to the hard side of what the cell and the hardware allow.
//!
//! **Start layout.** The cube count is uniform in `cubes` (default 1 to 6: one cube is the
//! simplest mission there is; six, twice the seed's three, fill the default cell's work
//! tables enough that spots are found by search and spacing matters, and leave spare cubes
//! for stacks of 4). Each cube's edge is uniform in `edge_m` (default 4 to 6 cm: the seed's
//! 5 cm ±20 %; 6 cm leaves 2 cm of the default 8 cm opening, 4 cm still covers the whole
//! 30 mm pads), its yaw uniform in ±`yaw_rad` (default pi/4: a square repeats every 90°, so
//! ±45° is every distinct orientation, including the 45° case where the two grasp yaws tie),
//! its mass log-uniform in `mass_kg` (default 0.05 to 1 kg: from half the seed's cube to ten
//! times it, each factor of two equally likely because grip and slip scale with the mass;
//! 1 kg is within the RG2's 2 kg force-fit payload and needs 6.4 N of Coulomb grip at the
//! default pad friction). Its friction is the schema default (0.5), its colour one of [`MAX_CUBES`]
//! distinct colours (Okabe and Ito's colour-blind-safe set). It starts on a work table
//! (`tables`; default every table but the robot's, whose top the base and the inner radius
//! band take) drawn uniformly for each try, at a uniform point of that top such that:
//! - its rotated footprint (a square turned by its yaw) stays `table_margin_m` inside the
//!   top's edges (default 1 cm: twice the verdict's 5 mm tolerance, so a cube placed within
//!   tolerance is still on the top; near the edge is a hard case that should occur);
//! - the point's horizontal distance from the robot base's axis is within `radius_m`
//!   (default 0.30 to 0.74 m, see below);
//! - it is `spacing_m` or more from every other spot in use (default 0.12 m: at the default
//!   8 cm opening the fingers reach 40 + 16 mm = 56 mm from the cube they descend on, a
//!   6 cm cube's half-diagonal is 42 mm, so 0.12 m leaves about 2 cm between a finger and any
//!   neighbour at any yaw for placement error and perception noise).
//!
//! It rests exactly on the top (z = top + edge/2).
//!
//! **Radius band.** The scene crate knows no kinematics; the band is its proxy for reach.
//! In the default cell the work tables lie between 0.30 m (their near edges) and 0.728 m
//! (their far corners) from the base axis, so the default band removes nothing there; in
//! other cells it keeps spots where a top-down pick is plausible. Inside 0.30 m the hanging
//! gripper comes down beside the robot's own base and shoulder. At 0.74 m, with the home
//! wrist configuration, a top-down grasp on the table needs 82 % of the arm's 0.817 m
//! stretch (|a2| + |a3|), the pre-grasp 0.10 m above it 86 %, and the approach over a stack of
//! four 6 cm cubes 98 %: the band's outer edge is where tall stacks run out of reach, and
//! those cases are in the workload on purpose.
//!
//! **Tasks.** The task count is uniform in `tasks` (default 1 to 8: enough to move every one
//! of six cubes, or build a stack of 4 and take it apart again; the mission budget of 8 tasks
//! is 542 s). The tasks are drawn by simulating the mission: the generator keeps which cube
//! rests where (on a table spot, or on which cube). Each task picks a cube with nothing on it
//! uniformly (so a support is never moved from under another cube), then:
//! - with probability `stack_probability` (default 0.35: high enough that every stack height
//!   up to 4 occurs; see the measured table below) it goes on the top cube of another pile,
//!   chosen uniformly among those whose pile then stays at most `stack_max` cubes tall
//!   (default 4: one more than the seed's 3, where reach and the stack's stability get
//!   hard). The cube it is on now is not a top, so no task is a no-op;
//! - otherwise, or if there is no such pile, it goes to a free table spot (`at_m` from the
//!   table's centre) drawn as a start spot is, except that the footprint is its
//!   circumscribed circle (radius edge/sqrt(2)), since the cube's final yaw depends on the
//!   grasp, and "in use" means every pile's spot (the picked cube's own only if it sits
//!   alone on the table: picking it frees that spot). A cube may be moved by several tasks.
//!
//! A stacked cube's spot is its pile's. A cube may go onto a smaller one: centred, it is
//! stable. Tasks release at rest (`release_height_m` 0) with no deliberate offset.
//!
//! Measured over seeds 0..2000 on `scenes/default.toml` (`cargo run -p scene --example
//! random_distribution`): each cube count 1 to 6 in 15-18 % of the scenes and each task
//! count 1 to 8 in 12-14 %; the tallest pile is 1 cube in 37 % of the scenes, 2 in 50 %,
//! 3 in 12 % and 4 in 1.2 %; 27.5 % of the tasks stack (the rest of the 35 % found no pile
//! to go on); the grip was raised above its draw in 2.6 % of the scenes. No seed needed a
//! second whole-scene draw, so the retries do not bias the default distribution.
//!
//! **Grip.** `gripper.force_n` is uniform in `force_n` (default 5 to 40 N: the RG2's rated
//! range, from just above the URCap's 4 N floor), then raised to `force_margin` times
//! Coulomb's bound for the heaviest cube a task moves, m (|g| + `lift_accel_m_s2`) /
//! (2 `gripper.pad_friction`), |g| from the base's gravity (default margin 1.5 and 0.5 m/s²:
//! the lift's acceleration, and half again for the swing, as the project measured the
//! smallest carrying grip within 10 % of that bound). With the defaults the raise only
//! matters for heavy cubes and a low draw (1 kg needs 9.7 N); the force distribution is then
//! no longer uniform, and the low end is still covered by light cubes.
//!
//! # Guaranteed
//!
//! - [`Scene::validate`] passes (checked; a failure is [`RandomError::Generated`], a bug).
//! - Every start cube and every table place obeys the margin, radius and spacing rules
//!   above at the moment of its task (in the drawn order: the given one with each reorder
//!   pair swapped back), and no stack grows beyond `stack_max`; `wide`: and the finger rule.
//! - `gripper.open_width_m` exceeds every edge by at least [`FINGER_CLEARANCE_M`] (else
//!   [`RandomError::GripperTooNarrow`]), and the grip is at least `force_margin` times the
//!   bound above and at most [`MAX_GRIP_FORCE_N`] (masses are re-drawn up to
//!   [`MAX_MASS_DRAWS`] times, else [`RandomError::GripTooWeak`]).
//! - It terminates: a spot is tried [`MAX_SPOT_TRIES`] times, then the whole scene is drawn
//!   again from the same stream, up to [`MAX_SCENE_ATTEMPTS`] times, then
//!   [`RandomError::Crowded`].
//!
//! # Not guaranteed
//!
//! - Reachability: the scene crate knows nothing of kinematics; the radius band is the proxy
//!   and its outer edge is deliberately near the arm's limit for tall stacks. An unreachable
//!   pose is the runner's outcome to report, not something this generator rules out.
//! - Collision-free paths: nothing checks that the arm or the carried cube clears the other
//!   piles, the robot's own base or its table on the way; spacing is about the fingers only.
//! - Stability under the base's `perturb` or perception noise beyond the spacing's 2 cm.
//! - That the mission does something visible: a task may put a cube back near where it was.

mod cell;
mod draw;
mod error;
mod fingers;
mod layout;
mod spec;

use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;

pub use cell::{OBSTACLE_GAP_M, PILLAR_DISTANCE_M, TABLE_GAP_M, WALL_GAP_MAX_M};
pub use error::RandomError;
pub use fingers::{FINGER_GAP_M, YAW_STEPS};
pub use spec::{MAX_OBSTACLES, MAX_WORK_TABLES, Preset, RandomSpec};

use crate::{math, rng};
use draw::Draw;
use fingers::Fingers;
use layout::{Cell, Rest, WorkTable};
use rng::SplitMix64;

use crate::{
    Cube, MAX_GRIP_FORCE_N, MAX_TIMEOUT_S, Mission, Place, Scene, Table, Task, ValidScene, keys,
};

/// The colours of the cubes `c1`, `c2`, ... in order: Okabe and Ito's colour-blind-safe
/// palette (orange, sky blue, bluish green, yellow, blue, vermillion, reddish purple, black).
pub const PALETTE: [[f64; 3]; 8] = [
    [0.90, 0.60, 0.00],
    [0.35, 0.70, 0.90],
    [0.00, 0.60, 0.50],
    [0.95, 0.90, 0.25],
    [0.00, 0.45, 0.70],
    [0.80, 0.40, 0.00],
    [0.80, 0.60, 0.70],
    [0.00, 0.00, 0.00],
];

/// The most cubes a scene may have: one distinct colour each ([`PALETTE`]).
pub const MAX_CUBES: usize = PALETTE.len();

/// The most tasks a mission may have: with the default 60 s task budget, 50 tasks still get
/// a mission budget (3062 s) within [`MAX_TIMEOUT_S`].
pub const MAX_TASKS: usize = 50;

/// How much wider than the largest cube the open gripper must be: 0.01 m.
pub const FINGER_CLEARANCE_M: f64 = 0.01;

/// Tries for one spot before the whole scene is drawn again.
pub const MAX_SPOT_TRIES: usize = 100;

/// Whole-scene draws before [`RandomError::Crowded`].
pub const MAX_SCENE_ATTEMPTS: usize = 1000;

/// Re-draws of the masses before [`RandomError::GripTooWeak`].
pub const MAX_MASS_DRAWS: usize = 100;

/// Mission budget beyond the tasks' own and the settle: the move home after the last task.
pub const MISSION_SLACK_S: f64 = 60.0;

/// The name of the one mission a random scene has.
pub const MISSION_NAME: &str = "random";

/// The name of the `i`-th cube (from 0): `c1`, `c2`, ...
pub fn cube_name(i: usize) -> String {
    format!("c{}", i + 1)
}

/// A random scene in the cell of `base` (its cubes and missions are replaced; with the
/// `wide` preset its tables too, all but the robot's) drawn from `spec` with `seed`. See the
/// module doc for the distribution and what it guarantees. The scene is validated before it
/// is returned, so it comes as a [`ValidScene`].
pub fn generate(base: &Scene, spec: &RandomSpec, seed: u64) -> Result<ValidScene, RandomError> {
    spec.validate()?;
    check_cell(base)?;
    let axis_m = [base.robot.base_position_m[0], base.robot.base_position_m[1]];
    let grip = Grip::new(base, spec)?;
    let seed_tables = match spec.preset {
        Preset::SeedCell => Some(work_tables(base, spec)?),
        Preset::Wide => None,
    };
    let mut rng = SplitMix64::new(seed);
    for _ in 0..MAX_SCENE_ATTEMPTS {
        let scene = match &seed_tables {
            Some(tables) => {
                let cell = Cell {
                    tables: tables.clone(),
                    axis_m,
                    spec,
                    fingers: None,
                };
                match Draw::new(&cell, &mut rng) {
                    Some(mut draw) => {
                        let force_n = grip.force_n(&mut draw, &mut rng)?;
                        Some(scene_of(&draw, base, force_n, seed, None))
                    }
                    None => None,
                }
            }
            None => wide_attempt(base, spec, &grip, seed, &mut rng)?,
        };
        if let Some(scene) = scene {
            return scene
                .validated()
                .map_err(|source| RandomError::Generated { seed, source });
        }
    }
    Err(RandomError::Crowded {
        attempts: MAX_SCENE_ATTEMPTS,
        seed,
    })
}

/// One whole-scene draw of the `wide` preset: the cell, then the cubes and tasks in it;
/// `Ok(None)` if something found no room.
fn wide_attempt(
    base: &Scene,
    spec: &RandomSpec,
    grip: &Grip<'_>,
    seed: u64,
    rng: &mut SplitMix64,
) -> Result<Option<Scene>, RandomError> {
    let axis_m = [base.robot.base_position_m[0], base.robot.base_position_m[1]];
    // `check_cell` passed, so the robot stands on a table.
    let Some((robot_name, robot)) =
        crate::validate::robot_table(base).and_then(|name| base.tables.get_key_value(name))
    else {
        return Err(RandomError::NoWorkTable {
            robot_table: "none".to_string(),
        });
    };
    // The arm's direction at its home pose, in the world: the pan's, turned with the base (a
    // UR's DH base is `base_link` turned by pi and its arm plane points along the DH -x).
    let home = base.robot.base_yaw_rad + base.robot.home_q_rad[0];
    let Some(built) = cell::build(spec, robot_name, robot, (axis_m, home), rng) else {
        return Ok(None);
    };
    let blockers: Vec<(&str, &Table)> = std::iter::once((robot_name.as_str(), robot))
        .chain(
            built
                .work
                .iter()
                .chain(&built.obstacles)
                .map(|(n, t)| (n.as_str(), t)),
        )
        .collect();
    let cell = Cell {
        tables: built
            .work
            .iter()
            .map(|(name, table)| WorkTable { name, table })
            .collect(),
        axis_m,
        spec,
        fingers: Some(Fingers::new(
            base.gripper.open_width_m,
            spec.finger_m,
            blockers,
        )),
    };
    let Some(mut draw) = Draw::new(&cell, rng) else {
        return Ok(None);
    };
    let force_n = grip.force_n(&mut draw, rng)?;
    let tables: BTreeMap<String, Table> = std::iter::once((robot_name.clone(), robot.clone()))
        .chain(built.work.iter().chain(&built.obstacles).cloned())
        .collect();
    Ok(Some(scene_of(&draw, base, force_n, seed, Some(tables))))
}

/// The base scene's cell, without its cubes and missions, must validate.
fn check_cell(base: &Scene) -> Result<(), RandomError> {
    let mut cell = base.clone();
    cell.cubes.clear();
    cell.missions.clear();
    cell.validate().map_err(RandomError::InvalidBase)
}

/// The spec's work tables, or every table but the robot's.
fn work_tables<'a>(base: &'a Scene, spec: &RandomSpec) -> Result<Vec<WorkTable<'a>>, RandomError> {
    if spec.tables.is_empty() {
        let robot = crate::validate::robot_table(base);
        let tables: Vec<WorkTable<'a>> = base
            .tables
            .iter()
            .filter(|(name, _)| Some(name.as_str()) != robot)
            .map(|(name, table)| WorkTable { name, table })
            .collect();
        if tables.is_empty() {
            return Err(RandomError::NoWorkTable {
                robot_table: robot.unwrap_or("none").to_string(),
            });
        }
        return Ok(tables);
    }
    spec.tables
        .iter()
        .enumerate()
        .map(|(i, name)| match base.tables.get_key_value(name) {
            Some((name, table)) => Ok(WorkTable { name, table }),
            None => Err(RandomError::UnknownTable {
                path: keys::index("random.tables", i),
                name: name.clone(),
                known: base
                    .tables
                    .keys()
                    .map(|k| keys::key(k))
                    .collect::<Vec<_>>()
                    .join(", "),
            }),
        })
        .collect()
}

/// The grip rule: what a cube of a given mass needs, and the force a draw gets.
struct Grip<'a> {
    spec: &'a RandomSpec,
    /// Newtons of grip per kilogram of cube: margin (|g| + lift) / (2 pad friction).
    n_per_kg: f64,
}

impl<'a> Grip<'a> {
    /// The rule for `base`'s gripper and gravity; an error if the gripper is too narrow for
    /// the largest cube or even the lightest cube needs more than [`MAX_GRIP_FORCE_N`].
    fn new(base: &Scene, spec: &'a RandomSpec) -> Result<Self, RandomError> {
        let open_width_m = base.gripper.open_width_m;
        if open_width_m < spec.edge_m[1] + FINGER_CLEARANCE_M {
            return Err(RandomError::GripperTooNarrow {
                open_width_m,
                edge_m: spec.edge_m[1],
                clearance_m: FINGER_CLEARANCE_M,
            });
        }
        let [gx, gy, gz] = base.physics.gravity_m_s2;
        let g = (gx * gx + gy * gy + gz * gz).sqrt();
        let grip = Self {
            spec,
            n_per_kg: spec.force_margin * (g + spec.lift_accel_m_s2)
                / (2.0 * base.gripper.pad_friction),
        };
        grip.check(spec.mass_kg[0])?;
        Ok(grip)
    }

    /// The grip a cube of `mass_kg` needs, or the error if that is above the limit.
    fn check(&self, mass_kg: f64) -> Result<f64, RandomError> {
        let needed_n = self.n_per_kg * mass_kg;
        if needed_n <= MAX_GRIP_FORCE_N {
            Ok(needed_n)
        } else {
            Err(RandomError::GripTooWeak {
                mass_kg,
                needed_n,
                max_n: MAX_GRIP_FORCE_N,
            })
        }
    }

    /// The grip for `draw`: uniform in `force_n`, raised to what its heaviest moved cube
    /// needs. Re-draws every mass while that is above the limit.
    fn force_n(&self, draw: &mut Draw<'_>, rng: &mut SplitMix64) -> Result<f64, RandomError> {
        let moved: BTreeSet<usize> = draw.tasks.iter().map(|(cube, _)| *cube).collect();
        let mut redraws = 0;
        let needed_n = loop {
            let heaviest = draw
                .cubes
                .iter()
                .enumerate()
                .filter(|(i, _)| moved.contains(i))
                .map(|(_, c)| c.mass_kg)
                .fold(0.0, f64::max);
            match self.check(heaviest) {
                Ok(needed_n) => break needed_n,
                Err(e) if redraws >= MAX_MASS_DRAWS => return Err(e),
                Err(_) => {
                    redraws += 1;
                    for cube in &mut draw.cubes {
                        cube.mass_kg = rng.log_uniform(self.spec.mass_kg);
                    }
                }
            }
        };
        Ok(rng.uniform(self.spec.force_n).max(needed_n))
    }
}

/// The scene: `base` with `draw`'s cubes, mission, grip and mission budget, and
/// `tables` if the draw built its own.
fn scene_of(
    draw: &Draw<'_>,
    base: &Scene,
    force_n: f64,
    seed: u64,
    tables: Option<BTreeMap<String, Table>>,
) -> Scene {
    let mut scene = base.clone();
    if let Some(tables) = tables {
        scene.tables = tables;
    }
    scene.cubes = draw
        .cubes
        .iter()
        .zip(PALETTE)
        .enumerate()
        .map(|(i, (c, color_rgb))| {
            let [x, y] = c.start.world_m();
            let cube = Cube {
                position_m: [x, y, c.start.table.table.top_z_m + c.edge_m / 2.0],
                yaw_rad: c.yaw_rad,
                size_m: c.edge_m,
                mass_kg: c.mass_kg,
                friction: Cube::default().friction,
                color_rgb,
            };
            (cube_name(i), cube)
        })
        .collect();
    let tasks: Vec<Task> = draw
        .tasks
        .iter()
        .map(|(cube, rest)| Task {
            cube: cube_name(*cube),
            place: match rest {
                Rest::Table(spot) => Place::Table {
                    table: spot.table.name.to_string(),
                    at_m: spot.at_m,
                },
                Rest::OnCube(on) => Place::OnCube { on: cube_name(*on) },
            },
            release_height_m: 0.0,
            offset_m: [0.0, 0.0],
        })
        .collect();
    let budget_s =
        MISSION_SLACK_S + base.verdict.settle_s + base.limits.task_timeout_s * tasks.len() as f64;
    scene.limits.mission_timeout_s = budget_s.min(MAX_TIMEOUT_S);
    scene.missions = vec![Mission {
        name: MISSION_NAME.to_string(),
        tasks,
        rules: Vec::new(),
        inspect: None,
    }];
    scene.gripper.force_n = force_n;
    let name = match &base.source {
        Some(path) => format!("<random seed {seed} in {}>", path.display()),
        None => format!("<random seed {seed}>"),
    };
    scene.source = Some(PathBuf::from(name));
    scene
}

#[cfg(test)]
mod tests {
    use super::*;
    use layout::{Piles, Spot};

    #[test]
    fn piles_track_heights_and_spots() {
        let table = crate::Table::default();
        let t = WorkTable {
            name: "t",
            table: &table,
        };
        let spot = |x: f64| Spot {
            table: t,
            at_m: [x, 0.0],
        };
        let mut piles = Piles::new([spot(-0.1), spot(0.0), spot(0.1)]);
        piles.put(1, Rest::OnCube(0));
        piles.put(2, Rest::OnCube(1));
        assert_eq!(piles.height(2), 3);
        assert!(piles.is_clear(2) && !piles.is_clear(0) && !piles.is_clear(1));
        // Cube 0 carries the pile, so its spot stays in use; cube 2 is not on the table.
        assert_eq!(piles.spots_in_use_without(0), vec![[-0.1, 0.0]]);
        assert_eq!(piles.spots_in_use_without(2), vec![[-0.1, 0.0]]);
        piles.put(2, Rest::Table(spot(0.1)));
        // Cube 2 alone on the table: picking it frees its spot.
        assert_eq!(piles.spots_in_use_without(2), vec![[-0.1, 0.0]]);
        assert_eq!(layout::distance([0.0, 0.0], [3.0, 4.0]), 5.0);
    }
}
