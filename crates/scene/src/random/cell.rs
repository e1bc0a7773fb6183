//! The `wide` preset's cell: work tables at any bearing around the robot's table, and
//! pillars and low walls between and beside them, all drawn from the scene's stream.
//!
//! Every table here is the scene's kind of table, a box from the floor to `top_z_m`:
//! obstacles are tables named `pillarN` and `wallN` that no cube starts or is placed on.

use super::rng::SplitMix64;
use super::{MAX_SPOT_TRIES, RandomSpec, math};
use crate::Table;

/// The smallest gap between two work tables, or a work table and the robot's: 0.05 m.
pub const TABLE_GAP_M: f64 = 0.05;

/// The smallest gap between an obstacle and any table or other obstacle: 0.03 m, so an
/// obstacle never touches a table a cube could be pushed along.
pub const OBSTACLE_GAP_M: f64 = 0.03;

/// How far beyond a table's edge a wall beside it may stand: 0.08 m.
pub const WALL_GAP_MAX_M: f64 = 0.08;

/// The band a pillar's centre is drawn in, from the base axis: [0.35, 0.75] m, among and
/// beside the work tables (whose centres are 0.40-0.65 m away).
pub const PILLAR_DISTANCE_M: [f64; 2] = [0.35, 0.75];

/// A drawn cell: the work tables, then the obstacles, each with its name.
#[derive(Debug, Clone)]
pub(super) struct Built {
    /// The work tables (`work1`, ...).
    pub work: Vec<(String, Table)>,
    /// The pillars and walls (`pillar1`, ..., `wall1`, ...).
    pub obstacles: Vec<(String, Table)>,
}

/// `prefix` + `i` (from 1), or with a `_` more while it is the robot table's name.
fn name(prefix: &str, i: usize, robot: &str) -> String {
    let mut name = format!("{prefix}{i}");
    while name == robot {
        name.push('_');
    }
    name
}

/// The gap between two axis-aligned footprints (negative if they overlap): the larger of
/// the two axes' gaps.
pub(super) fn gap(a: &Table, b: &Table) -> f64 {
    (0..2)
        .map(|i| (a.center_m[i] - b.center_m[i]).abs() - (a.size_m[i] + b.size_m[i]) / 2.0)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// A point `distance` from `axis` at a uniform bearing.
fn around(rng: &mut SplitMix64, axis: [f64; 2], distance: f64) -> [f64; 2] {
    let bearing = rng.uniform([-std::f64::consts::PI, std::f64::consts::PI]);
    let (sin, cos) = math::sin_cos(bearing);
    [axis[0] + distance * cos, axis[1] + distance * sin]
}

/// Draws a cell around `robot` (the robot's table, named `robot_name`) with the base axis at
/// `axis`; `None` if some table or obstacle found no room in [`MAX_SPOT_TRIES`] tries.
pub(super) fn build(
    spec: &RandomSpec,
    robot_name: &str,
    robot: &Table,
    (axis, home_rad): ([f64; 2], f64),
    rng: &mut SplitMix64,
) -> Option<Built> {
    let mut work: Vec<(String, Table)> = Vec::new();
    for i in 0..rng.inclusive(spec.work_tables) {
        let table = (0..MAX_SPOT_TRIES).find_map(|_| {
            let size_m = [
                rng.uniform(spec.table_size_m),
                rng.uniform(spec.table_size_m),
            ];
            let top_z_m = rng.uniform(spec.table_top_m);
            let distance = rng.uniform(spec.table_distance_m);
            let t = Table {
                center_m: around(rng, axis, distance),
                top_z_m,
                size_m,
                ..Table::default()
            };
            let apart = gap(&t, robot) >= TABLE_GAP_M
                && work.iter().all(|(_, w)| gap(&t, w) >= TABLE_GAP_M);
            apart.then_some(t)
        })?;
        work.push((name("work", i + 1, robot_name), table));
    }
    let mut obstacles: Vec<(String, Table)> = Vec::new();
    let (home_sin, home_cos) = math::sin_cos(home_rad);
    let clear = |t: &Table, obstacles: &[(String, Table)], work: &[(String, Table)]| {
        off_home(t, axis, [home_cos, home_sin])
            && gap(t, robot) >= OBSTACLE_GAP_M
            && work
                .iter()
                .chain(obstacles)
                .all(|(_, o)| gap(t, o) >= OBSTACLE_GAP_M)
    };
    for i in 0..rng.inclusive(spec.pillars) {
        let pillar = (0..MAX_SPOT_TRIES).find_map(|_| {
            let side = rng.uniform(spec.pillar_size_m);
            let top_z_m = rng.uniform(spec.pillar_top_m);
            let distance = rng.uniform(PILLAR_DISTANCE_M);
            let t = Table {
                center_m: around(rng, axis, distance),
                top_z_m,
                size_m: [side, side],
                ..Table::default()
            };
            clear(&t, &obstacles, &work).then_some(t)
        })?;
        obstacles.push((name("pillar", i + 1, robot_name), pillar));
    }
    for i in 0..rng.inclusive(spec.walls) {
        let wall = (0..MAX_SPOT_TRIES).find_map(|_| {
            let (_, beside) = rng.choose(&work)?;
            let t = wall_beside(spec, beside, rng);
            clear(&t, &obstacles, &work).then_some(t)
        })?;
        obstacles.push((name("wall", i + 1, robot_name), wall));
    }
    Some(Built { work, obstacles })
}

/// Half the width of the corridor along the arm at its home pose that an obstacle keeps out
/// of, m: the arm's links (the UR5's forearm is 0.06 m thick) and room for the clearance. The
/// arm starts at `robot.home_q_rad`, stretched out over it to about 0.5 m.
const HOME_CORRIDOR_HALF_M: f64 = 0.15;
/// How far from the base axis that corridor runs, m (past the UR5's home reach of 0.49 m).
const HOME_CORRIDOR_LENGTH_M: f64 = 0.75;

/// Whether `t` keeps out of the corridor along the arm's home direction `home` (a unit
/// vector) from `axis`: an obstacle there would stand in the arm before anything moved.
fn off_home(t: &Table, axis: [f64; 2], home: [f64; 2]) -> bool {
    let v = [t.center_m[0] - axis[0], t.center_m[1] - axis[1]];
    let along = v[0] * home[0] + v[1] * home[1];
    let across = (v[0] * home[1] - v[1] * home[0]).abs();
    let half = (t.size_m[0] * t.size_m[0] + t.size_m[1] * t.size_m[1]).sqrt() / 2.0;
    along + half < 0.0
        || along - half > HOME_CORRIDOR_LENGTH_M
        || across - half > HOME_CORRIDOR_HALF_M
}

/// A low wall along one side of `table`, parallel to it, a little beyond its edge, its top
/// `wall_rise_m` above the table's, its middle somewhere along that side.
fn wall_beside(spec: &RandomSpec, table: &Table, rng: &mut SplitMix64) -> Table {
    let side = rng.below(4);
    let thickness = rng.uniform(spec.wall_thickness_m);
    let length = rng.uniform(spec.wall_length_m);
    let rise = rng.uniform(spec.wall_rise_m);
    let off = rng.uniform([OBSTACLE_GAP_M + 0.005, WALL_GAP_MAX_M]);
    // Across: the axis the side faces (0 for x, 1 for y); sign: which of its two sides.
    let (across, sign) = (side / 2, if side % 2 == 0 { 1.0 } else { -1.0 });
    let along = 1 - across;
    let half = [table.size_m[0] / 2.0, table.size_m[1] / 2.0];
    let mut center_m = table.center_m;
    center_m[across] += sign * (half[across] + off + thickness / 2.0);
    center_m[along] += rng.uniform([-half[along], half[along]]);
    let mut size_m = [0.0; 2];
    size_m[across] = thickness;
    size_m[along] = length;
    Table {
        center_m,
        top_z_m: table.top_z_m + rise,
        size_m,
        ..Table::default()
    }
}
